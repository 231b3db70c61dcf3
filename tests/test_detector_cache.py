"""dlib's face detector is kept in the user's cache as a plain file (#15): the same detector, 0.3 s sooner."""

from __future__ import annotations

from pathlib import Path

import cv2
import pytest

dlib = pytest.importorskip("dlib")

from toonvec.tracker.dlib import models  # noqa: E402
from toonvec.tracker.dlib.models import load_models  # noqa: E402


@pytest.fixture(autouse=True)
def _no_predictor(monkeypatch) -> None:
    """These tests are about the detector: the predictor's own cache is tested with it."""
    monkeypatch.setattr(models, "_predictor", lambda dlib, path: None)


def _search_image(clip: Path):
    capture = cv2.VideoCapture(str(clip))
    for _ in range(30):
        ok, image = capture.read()
    capture.release()
    assert ok
    return cv2.resize(cv2.cvtColor(image, cv2.COLOR_BGR2GRAY), (480, 270), interpolation=cv2.INTER_AREA)


def _boxes(detector, image):
    rects, scores, kinds = detector.run(image, 0, -0.5)
    return [(r.left(), r.top(), r.right(), r.bottom()) for r in rects], list(scores), list(kinds)


def test_the_cached_detector_is_dlibs_and_is_read_back(obama_clip: Path, tmp_path: Path, monkeypatch) -> None:
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    first = load_models().detector
    (cached,) = (tmp_path / "toonvec").iterdir()
    assert cached.name == f"frontal_face_detector-dlib-{dlib.__version__}.svm" and cached.stat().st_size > 0
    image = _search_image(obama_clip)
    expected = _boxes(dlib.get_frontal_face_detector(), image)
    assert expected[0] and _boxes(first, image) == expected

    def built_in():
        raise AssertionError("the built-in copy was decoded although the cache holds it")

    monkeypatch.setattr(dlib, "get_frontal_face_detector", built_in)
    assert _boxes(load_models().detector, image) == expected


def test_a_damaged_or_unwritable_cache_falls_back_to_the_built_in_copy(obama_clip: Path, tmp_path: Path,
                                                                        monkeypatch) -> None:
    image = _search_image(obama_clip)
    expected = _boxes(dlib.get_frontal_face_detector(), image)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    folder = tmp_path / "toonvec"
    folder.mkdir()
    cached = folder / f"frontal_face_detector-dlib-{dlib.__version__}.svm"
    cached.write_bytes(b"not a detector")
    assert _boxes(load_models().detector, image) == expected
    assert cached.stat().st_size > 100  # written again, whole
    blocked = tmp_path / "file"
    blocked.write_text("a file where the cache folder would be")
    monkeypatch.setenv("XDG_CACHE_HOME", str(blocked))
    assert _boxes(load_models().detector, image) == expected
    assert [p.name for p in folder.iterdir()] == [cached.name]  # no temporary file left behind
