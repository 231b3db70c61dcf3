"""Reading a track file frame by frame: the compiled schema check agrees with jsonschema, the
streamed reader with the whole-document one, and packed points read back as the JSON's numbers."""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema
import numpy as np
import pytest
from fuzzing import changed, json_values, paths
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_track_fuzz import GOOD

from toonvec.errors import TrackError
from toonvec.jsonio import load_schema
from toonvec.quickschema import Unsupported, compile_schema
from toonvec.tracker import load_track
from toonvec.tracker.names import POINT_NAMES
from toonvec.tracker.packed import POINT_OFFSETS, NamedPoints, PackedPoints
from toonvec.tracker.trackfile import track_from_json

SCHEMA = load_schema("track.schema.json")
FRAME = SCHEMA["properties"]["frames"]["items"]
JSON = json_values("3.1", "found", "index", "toonvec-track")
ALL_PATHS = list(paths(GOOD))
FUZZ = settings(max_examples=600, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                       HealthCheck.function_scoped_fixture])


def _valid(schema, value) -> bool:
    return jsonschema.Draft202012Validator(schema).is_valid(value)


@FUZZ
@given(st.sampled_from(ALL_PATHS), JSON, st.booleans())
def test_the_compiled_check_answers_as_jsonschema(path, value, remove) -> None:
    document = changed(GOOD, path, value, remove)
    assert compile_schema(SCHEMA)(document) == _valid(SCHEMA, document)
    for frame in (document.get("frames") if isinstance(document, dict) else None) or []:
        assert compile_schema(FRAME)(frame) == _valid(FRAME, frame)


@FUZZ
@given(JSON)
def test_the_compiled_check_answers_as_jsonschema_on_any_frame(value) -> None:
    assert compile_schema(FRAME)(value) == _valid(FRAME, value)


def test_the_compiled_check_knows_json_types() -> None:
    number = compile_schema({"type": "integer", "minimum": 0})
    assert number(2) and number(2.0) and not number(2.5) and not number(True) and not number(-1)
    assert compile_schema({"const": 1})(1.0) and not compile_schema({"const": 1})(True)
    assert not compile_schema({"enum": [True]})(1)
    with pytest.raises(Unsupported):
        compile_schema({"patternProperties": {"a": True}})
    with pytest.raises(Unsupported):
        compile_schema({"$ref": "#/x"})


def _outcome(document, path: Path):
    """(the track, None) or (None, the error's message) of reading ``document`` both ways."""
    path.write_text(json.dumps(document))
    try:
        streamed = (load_track(path), None)
    except TrackError as exc:
        streamed = (None, str(exc).replace(str(path), "FILE"))
    try:
        whole = (track_from_json(json.loads(json.dumps(document)), source=str(path)), None)
    except TrackError as exc:
        whole = (None, str(exc).replace(str(path), "FILE"))
    return streamed, whole


@FUZZ
@given(st.sampled_from(ALL_PATHS), JSON, st.booleans())
def test_reading_frame_by_frame_agrees_with_reading_the_whole_document(tmp_path_factory, path, value, remove) -> None:
    file = tmp_path_factory.mktemp("packed") / "t.track.json"
    (streamed, streamed_error), (whole, whole_error) = _outcome(changed(GOOD, path, value, remove), file)
    assert (streamed is None) == (whole is None), (streamed_error, whole_error)
    if streamed is None:
        assert "FILE" in streamed_error
    else:
        assert streamed == whole


def test_a_frame_like_object_out_of_place_is_refused(tmp_path: Path) -> None:
    for where in ("clip", "smoothing"):
        document = {**GOOD, where: {"index": 0, "time": 0, "found": False}}
        (track, error), (_, whole_error) = _outcome(document, tmp_path / "t.track.json")
        assert track is None and f"field {where}" in error and whole_error


def test_packed_points_read_back_the_numbers_written(tmp_path: Path) -> None:
    path = tmp_path / "t.track.json"
    path.write_text(json.dumps(GOOD))
    track = load_track(path)
    for obs, frame in zip(track.frames, GOOD["frames"]):
        if not frame["found"]:
            assert not obs.found and obs.points == {} and obs.landmarks == ()
            continue
        assert list(obs.points) == list(POINT_NAMES) and len(obs.points) == len(POINT_NAMES)
        assert dict(obs.points) == {name: (float(x), float(y)) for name, (x, y) in frame["points"].items()}
        assert all(type(c) is float for p in obs.points.values() for c in p)
        assert "3.5" in obs.points and "nose" not in obs.points
        landmarks = [(float(x), float(y)) for x, y in frame["landmarks"]]
        assert list(obs.landmarks) == landmarks and obs.landmarks == tuple(landmarks)
        assert obs.landmarks[-1] == landmarks[-1] and obs.landmarks[2:4] == tuple(landmarks[2:4])
        assert np.array(obs.landmarks).shape == (68, 2)
        with pytest.raises(IndexError):
            obs.landmarks[68]
    assert PackedPoints.of([(1, 2)]) != PackedPoints.of([(1, 3)]) and PackedPoints.of([]) == ()


def test_a_tracked_clip_holds_its_points_packed(obama_track) -> None:
    """What the tracker and the smoother keep per frame is packed (issue 26), and reads back as
    the points it holds: by name, as items and values, and as one array."""
    faces = [obs for obs in obama_track.frames if obs.found]
    assert faces
    for obs in faces:
        assert isinstance(obs.points, NamedPoints) and obs.points.offsets is POINT_OFFSETS
        assert isinstance(obs.landmarks, PackedPoints) and isinstance(obs.rigid, PackedPoints)
        plain = {name: obs.points[name] for name in POINT_NAMES}
        assert dict(obs.points.items()) == plain and list(obs.points.values()) == list(plain.values())
        assert list(obs.points.keys()) == list(POINT_NAMES) and dict(obs.points) == plain
        assert np.array_equal(obs.points.table(), np.array(list(plain.values())))
        assert np.array_equal(np.asarray(obs.rigid), np.array([tuple(p) for p in obs.rigid]))
        assert np.asarray(obs.landmarks).shape == (68, 2) and np.asarray(obs.landmarks, dtype=np.float32).dtype == np.float32


def test_packing_an_array_keeps_its_numbers_and_refuses_a_wrong_shape() -> None:
    values = np.array([[0.1, -2.5], [1e-300, 3.0]])
    assert list(PackedPoints.of_array(values)) == [(0.1, -2.5), (1e-300, 3.0)]
    assert list(PackedPoints.of_array(values.astype(np.float32))) == [tuple(map(float, p)) for p in
                                                                     values.astype(np.float32)]
    named = NamedPoints.of_array({"a": 0, "b": 2}, values)
    assert dict(named) == {"a": (0.1, -2.5), "b": (1e-300, 3.0)}
    table = named.table()
    table[0, 0] = 9.0  # a copy: the packed numbers stay
    assert named["a"] == (0.1, -2.5)
    with pytest.raises(ValueError, match="2 points for 3 names"):
        NamedPoints.of_array({"a": 0, "b": 2, "c": 4}, values)
    with pytest.raises(ValueError, match=r"\(n, 2\)"):
        PackedPoints.of_array(np.zeros((2, 3)))
