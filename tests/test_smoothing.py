"""One Euro smoothing: a blink survives, jitter on a still face drops, gaps reset the filters."""

from __future__ import annotations

import math

import numpy as np
import pytest

from toonvec.contracts import Observation
from toonvec.errors import UsageError
from toonvec.tracker.dlib.layout import RIGID, inter_ocular, named_points
from toonvec.tracker.names import EYE_NAMES, POINT_NAMES
from toonvec.tracker.smoothing import (
    OneEuroFilter,
    OneEuroSettings,
    Smoothing,
    TrackSmoother,
)

FPS = 30.0


def synthetic_face(iod: float = 100.0, centre: tuple[float, float] = (320.0, 240.0)) -> np.ndarray:
    """68 landmarks in dlib's layout drawn from simple curves (no real face needed)."""
    cx, cy = centre
    u = iod
    pts = []
    for t in np.linspace(math.pi, 0, 17):  # jaw 0-16: lower half ellipse from image left
        pts.append((cx + 0.95 * u * math.cos(t), cy + 0.2 * u + 0.95 * u * math.sin(t) * 1.1 - 0.2 * u * (1 - math.sin(t))))
    for side in (-1, 1):  # brows 17-21 (image left, outer->inner), 22-26 (inner->outer)
        xs = np.linspace(-0.85, -0.15, 5) if side < 0 else np.linspace(0.15, 0.85, 5)
        for x in xs:
            pts.append((cx + x * u, cy - 0.45 * u - 0.08 * u * math.cos(2.2 * (abs(x) - 0.5))))
    for k in range(4):  # nose bridge 27-30
        pts.append((cx, cy - 0.25 * u + k * 0.17 * u))
    for x in np.linspace(-0.2, 0.2, 5):  # nose bottom 31-35
        pts.append((cx + x * u, cy + 0.3 * u - 0.05 * u * (1 - abs(x) / 0.2)))
    for ex in (-0.5, 0.5):  # eyes 36-41 and 42-47: corner, 2 upper, corner, 2 lower
        w, h = 0.3 * u, 0.1 * u
        ecx, ecy = cx + ex * u, cy - 0.25 * u
        for t in (math.pi, 2 * math.pi / 3, math.pi / 3):
            pts.append((ecx + w / 2 * math.cos(t), ecy - h / 2 * math.sin(t)))
        for t in (0.0, -math.pi / 3, -2 * math.pi / 3):
            pts.append((ecx + w / 2 * math.cos(t), ecy - h / 2 * math.sin(t)))
    mcx, mcy = cx, cy + 0.55 * u
    for k in range(12):  # outer lip 48-59 from the image-left corner, over the top
        t = math.pi - k * 2 * math.pi / 12
        pts.append((mcx + 0.4 * u * math.cos(t), mcy - 0.12 * u * math.sin(t)))
    for k in range(8):  # inner lip 60-67
        t = math.pi - k * 2 * math.pi / 8
        pts.append((mcx + 0.3 * u * math.cos(t), mcy - 0.03 * u * math.sin(t)))
    face = np.array(pts, dtype=np.float64)
    assert face.shape == (68, 2)
    return face


def _observation(i: int, landmarks: np.ndarray, lid_drop: float = 0.0, time: float | None = None) -> Observation:
    points = named_points(landmarks)
    points["3.5"] = tuple(landmarks[42:48].mean(axis=0))
    points["3.6"] = tuple(landmarks[36:42].mean(axis=0))
    for name in ("3.1", "3.2"):  # upper lids come down in a blink
        x, y = points[name]
        points[name] = (x, y + lid_drop)
    lm = tuple(map(tuple, landmarks))
    rigid = tuple(map(tuple, landmarks[list(RIGID)]))
    return Observation(i, i / FPS if time is None else time, True, points, lm, 0.0, 0.0, 0.0, 1.0,
                       rigid=rigid, eye_distance=inter_ocular(landmarks))


def _noisy_still(frames: int, sigma: float, seed: int, blink_at: int | None = None, depth: float = 0.0) -> list[Observation]:
    rng = np.random.default_rng(seed)
    face = synthetic_face()
    out = []
    for i in range(frames):
        drop = depth if blink_at is not None and blink_at <= i < blink_at + 3 else 0.0
        out.append(_observation(i, face + rng.normal(0, sigma, face.shape), drop))
    return out


def _table(frames: list[Observation], names=POINT_NAMES) -> np.ndarray:
    return np.array([[o.points[n] for n in names] for o in frames])


def _jitter(frames: list[Observation], names=POINT_NAMES) -> float:
    """Mean frame-to-frame movement of the points (pixels), after a settling second."""
    table = _table(frames, names)[30:]
    return float(np.linalg.norm(np.diff(table, axis=0), axis=-1).mean())


def test_still_face_jitter_drops_threefold() -> None:
    raw = _noisy_still(150, sigma=0.5, seed=3)
    smoother = TrackSmoother(Smoothing())
    smoothed = [smoother(o) for o in raw]
    for names in (POINT_NAMES, sorted(EYE_NAMES)):
        assert _jitter(raw, names) >= 3.0 * _jitter(smoothed, names), names
    # ... and the smoothed face stays where the face is.
    assert np.abs(_table(smoothed)[30:].mean(axis=0) - _table(raw)[30:].mean(axis=0)).max() < 0.3


def test_three_frame_blink_keeps_its_depth() -> None:
    depth = 8.0  # pixels at an inter-ocular distance of 100: a full blink's lid travel
    kept = []
    for seed in range(10):
        raw = _noisy_still(60, sigma=0.5, seed=100 + seed, blink_at=40, depth=depth)
        smoother = TrackSmoother(Smoothing())
        smoothed = [smoother(o) for o in raw]
        base = np.mean([o.points["3.2"][1] for o in smoothed[30:40]])
        deepest = max(o.points["3.2"][1] for o in smoothed[40:44])
        kept.append((deepest - base) / depth)
    assert min(kept) >= 0.8, kept


def test_default_point_settings_would_flatten_a_blink() -> None:
    """Why eyelids have settings of their own: with the general ones the blink loses depth."""
    general = Smoothing()
    lids_like_points = Smoothing(eyes=general.points, points=general.points)
    raw = _noisy_still(60, sigma=0.0, seed=0, blink_at=40, depth=8.0)
    depth_of = {}
    for name, chosen in (("eyes", general), ("points", lids_like_points)):
        smoother = TrackSmoother(chosen)
        out = [smoother(o) for o in raw]
        depth_of[name] = max(o.points["3.2"][1] for o in out[40:44]) - out[39].points["3.2"][1]
    assert depth_of["eyes"] > depth_of["points"]


def test_head_motion_does_not_lag() -> None:
    """A head sliding across the frame keeps its features on it (motion is filtered apart)."""
    face = synthetic_face()
    raw = [_observation(i, face + (4.0 * i, 0.0)) for i in range(60)]  # 120 px/s
    smoother = TrackSmoother(Smoothing())
    smoothed = [smoother(o) for o in raw]
    lag = np.abs(_table(smoothed)[20:] - _table(raw)[20:]).max()
    assert lag < 0.05 * 100  # well under 5 % of the inter-ocular distance


def test_gap_resets_and_missing_frames_stay_missing() -> None:
    face = synthetic_face()
    smoother = TrackSmoother(Smoothing())
    first = [smoother(_observation(i, face)) for i in range(10)]
    gap = smoother(Observation.missing(10, 10 / FPS))
    assert not gap.found and gap.points == {} and gap.landmarks == ()
    moved = smoother(_observation(11, face + 50.0))
    # After a gap the first frame is taken as it is, not pulled towards the old position.
    assert moved.points["2.1"] == pytest.approx(tuple(face[8] + 50.0))
    assert first[-1].found


def test_disabled_smoothing_is_identity() -> None:
    raw = _noisy_still(5, sigma=1.0, seed=1)
    smoother = TrackSmoother(Smoothing(enabled=False))
    assert [smoother(o) for o in raw] == raw


def test_variable_frame_times() -> None:
    """Filtering uses the frames' own times: a late frame is followed more closely."""
    f1, f2 = OneEuroFilter(OneEuroSettings(1.0, 0.0)), OneEuroFilter(OneEuroSettings(1.0, 0.0))
    for f in (f1, f2):
        f(np.zeros((1, 1)), 0.0)
    near = f1(np.ones((1, 1)), 1 / 60)[0, 0]
    far = f2(np.ones((1, 1)), 1 / 5)[0, 0]
    assert 0 < near < far < 1


def test_settings_round_trip_and_validation() -> None:
    settings = Smoothing.from_mapping({"eyes.min_cutoff": 2.0, "pose.beta": 0.5, "enabled": 1.0})
    assert settings.eyes.min_cutoff == 2.0 and settings.pose.beta == 0.5
    assert Smoothing.from_mapping(settings.as_mapping()) == settings
    for bad in ({"eyes.speed": 1.0}, {"lips.beta": 1.0}, {"points.min_cutoff": 0.0},
                {"points.beta": -1.0}, {"points.d_cutoff": float("nan")}):
        with pytest.raises(UsageError):
            Smoothing.from_mapping(bad)


from hypothesis import given, settings
from hypothesis import strategies as st


@settings(max_examples=60, deadline=None)
@given(values=st.lists(st.floats(-1e4, 1e4), min_size=1, max_size=40),
       steps=st.lists(st.floats(1e-3, 1.0), min_size=40, max_size=40),
       min_cutoff=st.floats(0.01, 20.0), beta=st.floats(0.0, 100.0), d_cutoff=st.floats(0.01, 20.0))
def test_one_euro_output_stays_within_what_it_saw(values, steps, min_cutoff, beta, d_cutoff) -> None:
    """Each output is a blend of the previous output and the new input: it never overshoots."""
    f = OneEuroFilter(OneEuroSettings(min_cutoff, beta, d_cutoff))
    time, low, high = 0.0, math.inf, -math.inf
    for value, step in zip(values, steps):
        time += step
        low, high = min(low, value), max(high, value)
        out = f(np.array([[value]]), time)[0, 0]
        assert low - 1e-6 <= out <= high + 1e-6


def test_packed_and_plain_observations_smooth_to_the_same_numbers() -> None:
    """The tracker hands the smoother packed points (issue 26): the result is the same doubles."""
    from dataclasses import replace

    from toonvec.tracker.packed import POINT_OFFSETS, NamedPoints, PackedPoints

    frames = _noisy_still(40, 0.8, seed=7, blink_at=20, depth=4.0)
    packed = [replace(o, points=NamedPoints.of(POINT_OFFSETS, o.points), landmarks=PackedPoints.of(o.landmarks),
                      rigid=PackedPoints.of(o.rigid)) for o in frames]
    plain_smoother, packed_smoother = TrackSmoother(Smoothing()), TrackSmoother(Smoothing())
    for a, b in zip(frames, packed):
        left, right = plain_smoother(a), packed_smoother(b)
        assert dict(left.points) == dict(right.points) and isinstance(right.points, NamedPoints)
        assert (left.yaw, left.pitch, left.roll) == (right.yaw, right.pitch, right.roll)
