"""The transformer: neutral maps exactly, head motion is not expression, features follow the face."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from toonvec.clip import ClipInfo
from toonvec.contracts import Observation, Track
from toonvec.draw import check_topology, draw_face
from toonvec.model import load_model
from toonvec.transform import FaceTransformer, TransformSettings, calibrate, track_poses


def _moved(obs: Observation, scale: float = 1.0, angle: float = 0.0, shift=(0.0, 0.0), **changes) -> Observation:
    """The observation with the whole image moved by a similarity (as if the head moved)."""
    r = math.radians(angle)
    c, s = math.cos(r) * scale, math.sin(r) * scale

    def f(p):
        return (c * p[0] - s * p[1] + shift[0], s * p[0] + c * p[1] + shift[1])

    pts = {k: f(p) for k, p in obs.points.items()}
    return replace(obs, points=pts, landmarks=tuple(f(p) for p in obs.landmarks), **changes)


def _track(frames, fps: float = 30.0) -> Track:
    frames = tuple(replace(o, index=i, time=i / fps) for i, o in enumerate(frames))
    return Track(ClipInfo("synthetic.mp4", 1920, 1080, fps, len(frames)), frames, {})


def _max_gap(a, b) -> float:
    return max(math.dist(a.points[k], b.points[k]) for k in a.points)


@pytest.fixture(scope="module")
def face_frames(obama_track):
    return [o for o in obama_track.frames if o.found]


@pytest.mark.parametrize("name", ["male", "female"])
def test_the_neutral_frame_maps_exactly_onto_the_model(obama_track, name: str) -> None:
    model = load_model(name)
    poses = list(track_poses(obama_track, model))
    frame = calibrate(obama_track).frame
    # The shot fades in from black over frames 13-21 (passed over); of the well-exposed faces,
    # frame 48 or 49 is the first with the mouth held closed and the eyes open (22 has parted
    # lips): which of the two, a grey level of rounding in decoding decides (OpenCV's BGR frames
    # give 48, ffmpeg's grey frames, which toonvec tracks since #15, give 49).
    assert frame in (48, 49)
    neutral = poses[frame]
    assert neutral.index == frame and neutral.found
    assert set(neutral.pose.points) == set(model.points) and len(neutral.pose.points) == 72
    assert _max_gap(neutral.pose, draw_model_pose(model)) < 1e-9
    assert neutral.pose.turn == pytest.approx(0.0, abs=1e-9) and neutral.pose.roll == pytest.approx(0.0, abs=1e-9)
    # Frames before the first face show the neutral pose too, and the clip keeps its length.
    assert len(poses) == len(obama_track.frames) == 60
    assert all(_max_gap(p.pose, neutral.pose) < 1e-9 for p in poses[:13])
    # A chosen neutral frame maps exactly too.
    chosen = list(track_poses(obama_track, model, neutral_frame=13))[13]
    assert _max_gap(chosen.pose, draw_model_pose(model)) < 1e-9


def test_the_neutral_frame_skips_a_fade_in(face_frames) -> None:
    dark = [replace(o, exposure=0.05 * (k + 1)) for k, o in enumerate(face_frames[:4])]
    lit = [replace(o, exposure=0.4) for o in face_frames[4:12]]
    assert calibrate(_track(dark + lit)).frame == 4
    # Without exposures (an older track file) every face frame is a candidate: the choice is the
    # one made on the mouth and eyes alone, as among the same frames all equally exposed.
    unmeasured = calibrate(_track([replace(o, exposure=0.0) for o in face_frames[:6]])).frame
    assert unmeasured == calibrate(_track([replace(o, exposure=0.4) for o in face_frames[:6]])).frame


def test_the_neutral_frame_has_the_mouth_closed_and_the_eyes_open(face_frames) -> None:
    from toonvec.tracker.measures import eyes_ratio, mouth_ratio

    track = _track(face_frames[9:])  # obama2s frames 22-59, all well exposed
    chosen = track.frames[calibrate(track).frame]
    mouths = [mouth_ratio(o.points) for o in track.frames]
    eyes = [eyes_ratio(o.points) for o in track.frames]
    assert mouth_ratio(chosen.points) <= min(mouths) + 0.01
    assert eyes_ratio(chosen.points) >= 0.9 * float(np.percentile(eyes, 75))
    # Parted lips (frame 22) and the blink (frame 25) are not neutral; the user's choice still wins.
    assert calibrate(track).frame not in (0, 3)
    assert calibrate(track, neutral_frame=3).frame == 3


def draw_model_pose(model):
    from toonvec.draw import Pose

    return Pose(model.points)


@pytest.mark.parametrize(
    ("scale", "angle", "shift"),
    [(0.5, 0.0, (0.0, 0.0)), (1.0, 0.0, (100.0, 0.0)), (1.0, 0.0, (-100.0, 100.0)), (2.0, 0.0, (37.0, -12.0))],
)
def test_scaled_and_translated_clips_give_the_same_control_points(face_frames, scale, angle, shift) -> None:
    model = load_model("male")
    original = list(track_poses(_track(face_frames), model))
    moved = list(track_poses(_track([_moved(o, scale, angle, shift) for o in face_frames]), model))
    worst = max(_max_gap(a.pose, b.pose) for a, b in zip(original, moved))
    assert worst <= 0.01 * model.inter_ocular, worst


def test_rolling_the_head_rolls_the_face_and_nothing_else(face_frames) -> None:
    model = load_model("female")
    neutral = face_frames[0]
    track = _track([neutral] + [_moved(neutral, 1.0, a, (5 * a, 0)) for a in (-10.0, -3.0, 4.0, 12.0)])
    poses = [p.pose for p in track_poses(track, model)]
    for pose, angle in zip(poses[1:], (-10.0, -3.0, 4.0, 12.0)):
        assert pose.roll == pytest.approx(angle, abs=1e-6)
        assert _max_gap(pose, poses[0]) < 1e-6


def test_walking_towards_the_camera_opens_neither_mouth_nor_eyes(face_frames) -> None:
    model = load_model("male")
    neutral = face_frames[0]
    approach = [_moved(neutral, 1.0 + 0.05 * k, 0.0, (-20.0 * k, -11.0 * k)) for k in range(30)]
    poses = [p.pose for p in track_poses(_track(approach), model)]
    assert max(_max_gap(p, poses[0]) for p in poses) < 1e-6


def _ranks(values) -> np.ndarray:
    a = np.asarray(values, dtype=float)
    r = np.empty(len(a))
    r[a.argsort(kind="stable")] = np.arange(len(a))
    for v in np.unique(a):  # ties share their mean rank
        r[a == v] = r[a == v].mean()
    return r


def test_mouth_opening_follows_the_tracked_lips(obama_track) -> None:
    model = load_model("female")
    found = [o for o in obama_track.frames if o.found]
    poses = [p.pose for p in track_poses(obama_track, model) if p.found]
    model_gap = [p.points["2.3"][1] - p.points["2.2"][1] for p in poses]
    image_gap = [math.dist(o.points["2.2"], o.points["2.3"]) for o in found]
    rho = float(np.corrcoef(_ranks(model_gap), _ranks(image_gap))[0, 1])
    assert rho >= 0.9, rho
    assert max(model_gap) > 5.0  # the mouth really opens in the model


def _with_points(obs: Observation, **moves) -> Observation:
    pts = dict(obs.points)
    for key, value in moves.items():
        pts[key.replace("_", ".")] = value
    return replace(obs, points=pts)


def test_a_closed_eye_frame_gives_closed_model_eyes(face_frames) -> None:
    model = load_model("male")
    neutral = face_frames[0]
    p = neutral.points
    # Lids a fifth of their open distance apart: what dlib reports for shut eyes.
    shut = {}
    for upper, lower in (("3.1", "3.3"), ("3.2", "3.4")):
        mid_y = (p[upper][1] + p[lower][1]) / 2
        gap = (p[lower][1] - p[upper][1]) * 0.2
        shut[upper.replace(".", "_")] = (p[upper][0], mid_y - gap / 2)
        shut[lower.replace(".", "_")] = (p[lower][0], mid_y + gap / 2)
    poses = [t.pose for t in track_poses(_track([neutral, _with_points(neutral, **shut)]), model)]
    closed = poses[1].points
    assert closed["3.1"][1] == pytest.approx(closed["3.3"][1]) and closed["3.2"][1] == pytest.approx(closed["3.4"][1])
    opened = poses[0].points
    assert opened["3.3"][1] - opened["3.1"][1] == pytest.approx(model.parameters.eye_height)
    # Half-open eyes are half open, in proportion.
    half = {}
    for upper, lower in (("3.1", "3.3"), ("3.2", "3.4")):
        mid_y = (p[upper][1] + p[lower][1]) / 2
        gap = (p[lower][1] - p[upper][1]) * 0.65
        half[upper.replace(".", "_")] = (p[upper][0], mid_y - gap / 2)
        half[lower.replace(".", "_")] = (p[lower][0], mid_y + gap / 2)
    midway = list(track_poses(_track([neutral, _with_points(neutral, **half)]), model))[1].pose.points
    assert 0.4 * model.parameters.eye_height < midway["3.3"][1] - midway["3.1"][1] < 0.6 * model.parameters.eye_height


def test_head_turn_follows_yaw_and_is_clamped(face_frames) -> None:
    model = load_model("male")
    neutral = face_frames[0]
    yaws = [neutral.yaw + d for d in (0.0, 10.0, -15.0, 90.0)]
    poses = [t.pose for t in track_poses(_track([replace(neutral, yaw=y) for y in yaws]), model)]
    per_degree = model.parameters.max_turn / TransformSettings().degrees_for_max_turn
    assert poses[1].turn == pytest.approx(-10 * per_degree)  # nose to the image right: cartoon's nose too
    assert poses[2].turn == pytest.approx(15 * per_degree)
    assert poses[3].turn == pytest.approx(-model.parameters.max_turn)


def test_brows_rise_with_the_tracked_brows(face_frames) -> None:
    model = load_model("female")
    neutral = face_frames[0]
    raised = _with_points(neutral, **{n.replace(".", "_"): (neutral.points[n][0], neutral.points[n][1] - 10) for n in ("4.1", "4.2", "4.3", "4.4", "4.3a", "4.4a", "4.5", "4.6")})
    poses = [t.pose for t in track_poses(_track([neutral, raised]), model)]
    lift = poses[0].points["4.4"][1] - poses[1].points["4.4"][1]
    calib = calibrate(_track([neutral]))
    assert lift == pytest.approx(10 * model.inter_ocular / calib.inter_ocular)
    assert poses[1].points["3.1"] == poses[0].points["3.1"]  # eyes untouched


def test_missing_frames_hold_then_ease_back_to_neutral(face_frames) -> None:
    model = load_model("male")
    expressive = face_frames[17]  # mouth open in the shared clip
    settings = TransformSettings(hold_seconds=0.2, ease_seconds=0.4)
    gone = [Observation.missing(0, 0.0)] * 30
    track = _track([face_frames[9], expressive] + gone + [expressive] * 8)  # 9: a well-exposed frame
    poses = [t.pose for t in track_poses(track, model, settings)]
    held, neutral = poses[1], poses[0]
    assert _max_gap(poses[2], held) == 0 and _max_gap(poses[1 + 6], held) == 0  # within 0.2 s
    gaps = [_max_gap(p, neutral) for p in poses[7:20]]
    assert all(b <= a + 1e-9 for a, b in zip(gaps, gaps[1:])) and gaps[0] > 0
    assert _max_gap(poses[1 + 19], neutral) < 1e-9  # 0.6 s later: back to neutral
    # The face comes back: eased in from what was shown over 0.2 s (reliability.appear_seconds),
    # not snapped to, then drawn as measured.
    back = [_max_gap(p, held) for p in poses[32:]]
    assert all(b <= a + 1e-9 for a, b in zip(back, back[1:])) and back[0] > 0
    assert back[6] < 1e-9 and _max_gap(poses[-1], held) < 1e-9


def test_every_model_keeps_its_operations_on_every_frame(obama_track) -> None:
    drawings = {
        name: [draw_face(load_model(name), t.pose) for t in track_poses(obama_track, load_model(name))]
        for name in ("male", "female", "child")
    }
    for name, frames in drawings.items():
        for k, d in enumerate(frames):
            check_topology(frames[0], d, frame=k)
    # Apart from their hair (a parting or a fringe), the built-ins are drawn with the same operations.
    face = lambda d: [s for s in d.signature() if s[0] not in ("hair", "fringe")]  # noqa: E731
    assert face(drawings["male"][0]) == face(drawings["female"][0]) == face(drawings["child"][0])


def test_the_transformer_is_a_pure_function(face_frames) -> None:
    model = load_model("male")
    calib = calibrate(_track(face_frames))
    a = FaceTransformer(model, calib).pose(face_frames[20])
    b = FaceTransformer(model, calib).pose(face_frames[20])
    assert a == b


def test_the_head_frame_maps_packed_and_plain_points_as_the_similarity_does(obama_track) -> None:
    """All points at once are the doubles ``Similarity.apply`` gives one at a time, and a track's
    packed points give the poses its points as dicts give."""
    from toonvec.geometry import Similarity
    from toonvec.transform.headframe import mapped

    faces = [obs for obs in obama_track.frames if obs.found]
    fit = Similarity(1.0734, -7.25, -13.5, 401.25)
    for obs in faces[:10]:
        exact = {name: fit.apply(p) for name, p in obs.points.items()}
        assert mapped(obs.points, fit) == exact and mapped(dict(obs.points), fit) == exact
    plain = replace(obama_track, frames=tuple(replace(o, points=dict(o.points)) for o in obama_track.frames))
    model = load_model("male")
    for a, b in zip(track_poses(obama_track, model), track_poses(plain, model), strict=True):
        assert a == b
