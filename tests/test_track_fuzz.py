"""Property tests: any JSON either loads as a valid track or raises TrackError, nothing else."""

from __future__ import annotations

import copy
import math

from fuzzing import changed, json_values, paths
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from toonvec.clip import ClipInfo
from toonvec.contracts import Observation, Track
from toonvec.errors import TrackError
from toonvec.jsonio import parse_json
from toonvec.tracker.names import POINT_NAMES
from toonvec.tracker.trackfile import track_from_json, track_to_json


def _good_document() -> dict:
    """A small track with a face in two frames and none in one."""
    points = {name: (10.0 + k, 20.0 + 0.5 * k) for k, name in enumerate(POINT_NAMES)}
    frames = (
        Observation(0, 0.0, True, points, tuple((float(i), float(i)) for i in range(68)), 1.0, -2.0, 3.0, 0.9),
        Observation.missing(1, 1 / 30),
        Observation(2, 2 / 30, True, points, tuple((float(i), 2.0 * i) for i in range(68)), 0.0, 0.0, 0.0, 0.5),
    )
    track = Track(ClipInfo("clip.mp4", 640, 360, 30.0, 3), frames, {"points.min_cutoff": 1.0})
    return track_to_json(track)


GOOD = _good_document()

JSON = json_values("3.1", "toonvec-track/1", "found")
ALL_PATHS = list(paths(GOOD))


def _check(document) -> None:
    try:
        track = track_from_json(document, source="fuzz.track.json")
    except TrackError as exc:
        assert "fuzz.track.json" in str(exc)
        return
    assert isinstance(track, Track)
    for obs in track.frames:
        assert all(math.isfinite(v) for p in obs.points.values() for v in p)
        assert all(math.isfinite(v) for v in (obs.time, obs.yaw, obs.pitch, obs.roll, obs.confidence))
    times = [obs.time for obs in track.frames]
    assert times == sorted(times)


def test_the_good_document_loads() -> None:
    track = track_from_json(copy.deepcopy(GOOD), source="good.json")
    assert [o.found for o in track.frames] == [True, False, True]


@settings(max_examples=500, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(JSON)
def test_arbitrary_json_is_a_track_or_a_track_error(document) -> None:
    _check(document)


@settings(max_examples=1000, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(ALL_PATHS), JSON, st.booleans())
def test_a_valid_track_with_one_part_replaced_or_removed(path, value, remove) -> None:
    _check(changed(GOOD, path, value, remove))


@settings(max_examples=400, deadline=None)
@given(st.text(max_size=64))
def test_arbitrary_text_parses_or_raises_track_error(text) -> None:
    try:
        document = parse_json(text, source="fuzz.track.json", error=TrackError)
    except TrackError:
        return
    _check(document)
