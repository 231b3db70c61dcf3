"""The shipped sample clip really is a talking face.

``samples/talking.mp4`` is made by ``samples/make_sample.py`` from a public-domain
still. These tests decode the committed clip and run dlib on every frame, so a
regenerated clip that lost the face, the speech, the blinks or the head turn is
caught here rather than in a demo.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import pytest

SAMPLES = Path(__file__).resolve().parent.parent / "samples"
CLIP = SAMPLES / "talking.mp4"
N_FRAMES = 90
FPS = 30


@dataclass(frozen=True)
class ClipMeasures:
    """What dlib sees on each decoded frame (None where no face was found)."""

    n_frames: int
    size: tuple[int, int]
    fps: float
    lip_gap: list[float | None]  # inner lips, points 62-66
    eye_open: list[float | None]  # mean of 37-41, 38-40, 43-47, 44-46
    nose_offset: list[float | None]  # nose tip x minus the middle of points 0 and 16


def _measure(path: Path) -> ClipMeasures:
    import dlib
    import face_recognition_models

    detector = dlib.get_frontal_face_detector()
    predictor = dlib.shape_predictor(face_recognition_models.pose_predictor_model_location())
    cap = cv2.VideoCapture(str(path))
    assert cap.isOpened(), f"cannot open {path}"
    fps = float(cap.get(cv2.CAP_PROP_FPS))
    lip: list[float | None] = []
    eye: list[float | None] = []
    nose: list[float | None] = []
    size = (0, 0)
    try:
        while True:
            ok, bgr = cap.read()
            if not ok:
                break
            size = (bgr.shape[1], bgr.shape[0])
            rgb = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
            faces = detector(rgb, 0)
            if not faces:
                lip.append(None)
                eye.append(None)
                nose.append(None)
                continue
            shape = predictor(rgb, max(faces, key=lambda r: r.area()))
            p = np.array([(shape.part(i).x, shape.part(i).y) for i in range(68)], dtype=np.float64)

            def dist(a: int, b: int) -> float:
                return float(np.linalg.norm(p[a] - p[b]))

            lip.append(dist(62, 66))
            eye.append((dist(37, 41) + dist(38, 40) + dist(43, 47) + dist(44, 46)) / 4)
            nose.append(float(p[30, 0] - (p[0, 0] + p[16, 0]) / 2))
    finally:
        cap.release()
    return ClipMeasures(len(lip), size, fps, lip, eye, nose)


@pytest.fixture(scope="session")
def clip() -> ClipMeasures:
    if not CLIP.is_file():
        pytest.fail(f"{CLIP} is missing: run python samples/make_sample.py and commit it")
    return _measure(CLIP)


def _found(values: list[float | None]) -> np.ndarray:
    return np.array([v for v in values if v is not None], dtype=np.float64)


def test_file_is_small() -> None:
    assert CLIP.is_file()
    assert CLIP.stat().st_size < 1_500_000


def test_format(clip: ClipMeasures) -> None:
    assert clip.n_frames == N_FRAMES
    assert clip.fps == pytest.approx(FPS, abs=0.01)
    assert 400 <= clip.size[0] <= 640 and clip.size[0] == clip.size[1]


def test_face_on_every_frame(clip: ClipMeasures) -> None:
    missing = [i for i, v in enumerate(clip.lip_gap) if v is None]
    assert not missing, f"no face on frames {missing}"


def test_mouth_opens_and_closes(clip: ClipMeasures) -> None:
    gap = _found(clip.lip_gap)
    assert gap.max() >= 3 * gap.min() + 4, (gap.min(), gap.max())
    # Several syllables: count openings above the midpoint, separated by closings.
    mid = (gap.max() + gap.min()) / 2
    above = gap > mid
    openings = int(above[0]) + int(np.count_nonzero(above[1:] & ~above[:-1]))
    assert openings >= 5, openings
    # Varied amounts: the peaks are not all the same height.
    peaks = [gap[i] for i in range(1, len(gap) - 1) if gap[i] >= gap[i - 1] and gap[i] > gap[i + 1] and gap[i] > mid]
    assert max(peaks) - min(peaks) >= 3, peaks


def test_eyes_blink_at_least_twice(clip: ClipMeasures) -> None:
    eye = _found(clip.eye_open)
    open_ = float(np.median(eye))
    shut = eye < 0.4 * open_
    assert shut.any(), (eye.min(), open_)
    blinks = int(shut[0]) + int(np.count_nonzero(shut[1:] & ~shut[:-1]))
    assert blinks >= 2, blinks
    # Blinks are brief; the eyes are open most of the clip.
    assert np.count_nonzero(eye < 0.8 * open_) <= 16


def test_head_turns(clip: ClipMeasures) -> None:
    nose = _found(clip.nose_offset)
    span = float(nose.max() - nose.min())
    assert 3 <= span <= 25, span
