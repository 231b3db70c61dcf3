"""Expression that reads like the person (#12): blinks shut, the mouth opens as wide, no scowl from a dark frame."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import pytest
from conftest import _shared_file

from expression import LIPS, eye_share, opening, spearman, steady_clip

from toonvec.clip import ClipInfo
from toonvec.contracts import Observation, Track
from toonvec.model import load_model
from toonvec.tracker import track_clip
from toonvec.tracker.blinks import detect_blinks
from toonvec.tracker.measures import mouth_ratio
from toonvec.tracker.reliability import well_exposed
from toonvec.transform import track_poses

MODELS = ("male", "female")
#: The obama blink: the lids fall at 23 and have risen by 26 or 27, which a level of rounding in
#: decoding decides (OpenCV's BGR frames give 27; the same frames two grey levels brighter, or
#: ffmpeg's grey frames, which toonvec tracks, give 26: measured for #15).
OBAMA_BLINKS = (((23, 26),), ((23, 27),))
def blinks_of(track: Track):
    return detect_blinks(track.frames, well_exposed(track.frames))


@pytest.fixture(scope="module")
def smile_track() -> Track:
    return track_clip(_shared_file("blink-smile.mp4"))


@pytest.fixture(scope="module")
def steady_track(tmp_path_factory) -> Track:
    """blink-smile's first 18 frames (a still face, no blink) played forwards and back, 2 s."""
    return track_clip(steady_clip(_shared_file("blink-smile.mp4"), Path(tmp_path_factory.mktemp("steady")) / "s.mp4"))


@pytest.mark.parametrize("name", MODELS)
def test_the_obama_blink_shuts_the_eyes(obama_track, name: str) -> None:
    model = load_model(name)
    ranges = blinks_of(obama_track).ranges
    assert ranges in OBAMA_BLINKS
    poses = list(track_poses(obama_track, model))
    shares = {k: eye_share(poses[k].pose, model) for k in range(20, 30)}
    assert sorted(shares[k] for k in range(23, 27))[:2] <= [0.35, 0.35], shares  # the deepest frames
    assert shares[25] < 0.05 and shares[21] > 0.9 and shares[29] > 0.85, shares
    # Gaze holds through the blink: the pupils do not slide towards the nose.
    for pupil in ("3.5", "3.6"):
        xs = [poses[k].pose.points[pupil][0] for k in range(22, ranges[0][1] + 1)]
        assert max(xs) - min(xs) < 1e-9, (pupil, xs)


@pytest.mark.parametrize("name", MODELS)
def test_the_fade_in_is_near_neutral_and_the_peak_mouth_as_wide(obama_track, name: str) -> None:
    model = load_model(name)
    poses = list(track_poses(obama_track, model))
    for k in range(13, 18):  # dark frames: no scowl (brows, lids, pupils, corners), lips parted as measured
        far = max(math.dist(poses[k].pose.points[n], model.points[n]) for n in model.points if n not in LIPS)
        assert far < 0.02 * model.inter_ocular, (k, far)
        assert opening(poses[k].pose) == pytest.approx(mouth_ratio(obama_track.frames[k].points), abs=0.03)
    person = mouth_ratio(obama_track.frames[32].points)
    assert person > 0.35  # the widest mouth of the clip
    assert opening(poses[32].pose) == pytest.approx(person, rel=0.2)


@pytest.mark.parametrize("clip", ["obama", "smile"])
@pytest.mark.parametrize("name", MODELS)
def test_the_mouth_opening_follows_the_inner_lips(request, clip: str, name: str) -> None:
    track = request.getfixturevalue(f"{clip}_track")
    model = load_model(name)
    ours = [opening(p.pose) for p in track_poses(track, model) if p.found]
    gaps = [math.dist(o.points["2.2"], o.points["2.3"]) for o in track.frames if o.found]
    assert spearman(ours, gaps) >= 0.9


@pytest.mark.parametrize("name", MODELS)
def test_the_blink_closes_and_the_smile_does_not(smile_track, name: str) -> None:
    model = load_model(name)
    blinks = blinks_of(smile_track)
    assert len(blinks.ranges) == 1
    first, last = blinks.ranges[0]
    assert 0.75 <= smile_track.frames[first].time and smile_track.frames[last].time <= 1.05
    poses = list(track_poses(smile_track, model))
    assert min(eye_share(poses[k].pose, model) for k in range(first, last + 1)) < 0.05
    assert min(eye_share(poses[k].pose, model) for k in range(last + 3, len(poses))) > 0.5  # the smile


def test_a_steady_face_gets_no_blink(steady_track) -> None:
    assert blinks_of(steady_track).ranges == ()
    model = load_model("male")
    assert min(eye_share(p.pose, model) for p in track_poses(steady_track, model)) > 0.8


def _track(frames, fps: float = 30.0) -> Track:
    frames = tuple(replace(o, index=i, time=i / fps) for i, o in enumerate(frames))
    return Track(ClipInfo("synthetic.mp4", 1920, 1080, fps, len(frames)), frames, {})


def _lids(obs: Observation, share: float) -> Observation:
    """The observation with both eyes' lid gaps scaled by ``share`` about their middles."""
    pts = dict(obs.points)
    for upper, lower in (("3.1", "3.3"), ("3.2", "3.4")):
        mid = (pts[upper][1] + pts[lower][1]) / 2
        half = (pts[lower][1] - pts[upper][1]) / 2 * share
        pts[upper], pts[lower] = (pts[upper][0], mid - half), (pts[lower][0], mid + half)
    return replace(obs, points=pts)


@pytest.fixture(scope="module")
def still(obama_track) -> Observation:
    return obama_track.frames[48]  # eyes open, mouth closed


def test_squinting_or_looking_down_is_no_blink(still) -> None:
    # Narrowed eyes for a second, eased in over a few frames, as in a squint, a smile or a look down.
    shares = [1.0] * 20 + [0.9, 0.8, 0.7] + [0.65] * 30 + [0.7, 0.8, 0.9] + [1.0] * 20
    assert blinks_of(_track([_lids(still, s) for s in shares])).ranges == ()


def test_a_long_closure_is_drawn_shut_with_its_timing(still) -> None:
    model = load_model("female")
    shares = [1.0] * 20 + [0.7, 0.45] + [0.35] * 15 + [0.5, 0.7, 0.85] + [1.0] * 20  # half a second shut
    track = _track([_lids(still, s) for s in shares])
    assert blinks_of(track).ranges == ((20, 39),)
    poses = [eye_share(p.pose, model) for p in track_poses(track, model)]
    assert all(p < 0.05 for p in poses[22:37]) and poses[10] > 0.95 and poses[-1] > 0.95
    assert poses[19] > poses[20] > poses[21] and poses[37] < poses[38] < poses[39] < poses[40]  # falls, rises


def test_smoothing_lets_the_blink_through(obama_clip, obama_track) -> None:
    """The lids' gap is filtered apart from their position: the blink keeps its depth."""
    from toonvec.tracker.measures import eyes_ratio

    raw = track_clip(obama_clip, smoothing=False)
    open_level = blinks_of(obama_track).open_level
    raw_dip = 1 - min(eyes_ratio(raw.frames[k].points) for k in range(23, 27)) / open_level
    smoothed_dip = 1 - min(eyes_ratio(obama_track.frames[k].points) for k in range(23, 27)) / open_level
    # 0.84-0.96 of the raw dip as the decoder's rounding varies (the frames a level or two
    # brighter or darker, measured for #15); filtered with the lids' position it would be far less.
    assert smoothed_dip >= 0.8 * raw_dip, (raw_dip, smoothed_dip)


def test_the_track_file_reports_blinks_and_dark_frames(obama_track, tmp_path) -> None:
    from toonvec.tracker import load_track, save_track
    from toonvec.tracker.trackfile import track_from_json, track_to_json

    assert obama_track.blinks in OBAMA_BLINKS and obama_track.unreliable == ((13, 21),)
    save_track(obama_track, tmp_path / "t.json")
    loaded = load_track(tmp_path / "t.json")
    assert loaded.blinks == obama_track.blinks and loaded.unreliable == obama_track.unreliable
    assert all(abs(a.eye_contrast - b.eye_contrast) < 1e-4 for a, b in zip(loaded.frames, obama_track.frames))
    # A file written before these fields existed still reads, with nothing detected.
    old = track_to_json(obama_track)
    del old["blinks"], old["unreliable"]
    for frame in old["frames"]:
        frame.pop("eye_contrast", None)
    older = track_from_json(old, source="old.json")
    assert older.blinks == () and older.unreliable == () and len(older.frames) == 60
    assert all(o.eye_contrast == 0.0 for o in older.frames)


@pytest.mark.parametrize("name", MODELS)
def test_teeth_show_when_the_mouth_opens(obama_track, name: str) -> None:
    from toonvec.draw import draw_face
    from toonvec.draw.features import teeth_depth

    model = load_model(name)
    poses = list(track_poses(obama_track, model))
    assert teeth_depth(poses[48].pose.points) == 0.0  # closed: a flat shape, same operations
    wide = poses[32].pose.points
    assert 0 < teeth_depth(wide) < wide["2.3"][1] - wide["2.2"][1]  # inside the open mouth
    names = [s.name for s in draw_face(model, poses[32].pose).shapes]
    assert names.index("mouth-inside") < names.index("teeth") < names.index("lower-lip")
    # A model without a teeth style draws none.
    plain = replace(model, style={k: v for k, v in model.style.items() if k != "teeth"})
    assert "teeth" not in [s.name for s in draw_face(plain, poses[32].pose).shapes]


def test_the_eyes_appearance_decides_a_shallow_dip(still, obama_track) -> None:
    """A short dip to 70 % of open is a blink only if the iris and sclera vanish (their contrast falls)."""
    shares = [1.0] * 20 + [0.85, 0.7, 0.7, 0.85] + [1.0] * 20
    seen = [_lids(still, s) for s in shares]
    assert blinks_of(_track(seen)).ranges == ()  # eyes narrowed, iris still in view: a glance, a twitch
    covered = [replace(o, eye_contrast=still.eye_contrast * (0.75 if 21 <= k <= 22 else 1.0))
               for k, o in enumerate(seen)]
    assert blinks_of(_track(covered)).ranges == ((20, 23),)
    # Without the appearance (older track files) the obama blink is still found on the lids alone.
    blind = replace(obama_track, frames=tuple(replace(o, eye_contrast=0.0) for o in obama_track.frames))
    assert blinks_of(blind).ranges in OBAMA_BLINKS
    assert still.eye_contrast > 0 and all(o.eye_contrast > 0 for o in obama_track.frames if o.found)
