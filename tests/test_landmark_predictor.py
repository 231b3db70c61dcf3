"""dlib's landmark predictor run in numpy from its converted, cached arrays (#15): dlib's points."""

from __future__ import annotations

from dataclasses import fields, replace
from pathlib import Path

import cv2
import numpy as np
import pytest

dlib = pytest.importorskip("dlib")

from toonvec.errors import ToonvecError  # noqa: E402
from toonvec.tracker.dlib import cascade_cache, models  # noqa: E402
from toonvec.tracker.dlib.cascade_cache import cache_file, load_cascade, read_cache, write_cache  # noqa: E402
from toonvec.tracker.dlib.dlibfile import CascadeArrays, DlibFileError, packed_integers, read_cascade  # noqa: E402
from toonvec.tracker.dlib.framing import GreyCrop  # noqa: E402
from toonvec.tracker.dlib.predictor import CascadePredictor, DlibPredictor  # noqa: E402


@pytest.fixture(scope="module")
def model() -> str:
    return models.predictor_location()


@pytest.fixture(scope="module")
def converted(model: str, tmp_path_factory) -> tuple[Path, CascadeArrays]:
    """The 68-point model converted once (about 2 s) into a cache folder of its own."""
    folder = tmp_path_factory.mktemp("cache") / "toonvec"
    return folder, load_cascade(model, folder)


@pytest.fixture(scope="module")
def dlibs(model: str) -> DlibPredictor:
    return DlibPredictor(dlib.shape_predictor(model))


@pytest.fixture(scope="module")
def faces(obama_clip: Path) -> list[tuple[np.ndarray, tuple[int, int, int, int]]]:
    """A few grey frames of the clip with the detector's box on each."""
    capture = cv2.VideoCapture(str(obama_clip))
    detector = dlib.get_frontal_face_detector()
    found = []
    for index in range(60):
        ok, image = capture.read()
        assert ok
        if index not in (15, 30, 45, 59):
            continue
        gray = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
        small = cv2.resize(gray, (480, 270), interpolation=cv2.INTER_AREA)
        (box,) = detector(small, 0)
        scale = gray.shape[1] / 480
        found.append((gray, (round(box.left() * scale), round(box.top() * scale),
                             round(box.right() * scale), round(box.bottom() * scale))))
    capture.release()
    return found


def test_the_numpy_predictor_gives_dlibs_points(converted, dlibs, faces) -> None:
    ours = CascadePredictor(converted[1])
    for gray, (left, top, right, bottom) in faces:
        width, height = right - left, bottom - top
        crop = GreyCrop(gray, (left, top, right, bottom), 0.15)  # what the tracker hands over
        cases = [
            (gray, (left, top, right, bottom)),
            (crop.gray, (left - crop.x0, top - crop.y0, right - crop.x0, bottom - crop.y0)),
            (gray, (left + width // 7, top - height // 9, left + width // 7 + width * 6 // 5, bottom)),
            # partly and wholly off the picture: the pixels outside read 0
            (crop.gray, (-width // 2, -height // 3, width // 2, height * 2 // 3)),
            (gray, (gray.shape[1] - width // 3, 5, gray.shape[1] - width // 3 + width, 5 + height)),
            (gray, (-3 * width, -3 * height, -2 * width, -2 * height)),
        ]
        for image, rect in cases:
            points = ours.predict(image, rect)
            assert points.shape == (68, 2) and points.dtype == np.float64
            np.testing.assert_array_equal(points, dlibs.predict(image, rect), err_msg=str(rect))


def _packed(value: int) -> bytes:
    """One number as dlib packs it (as described in dlibfile), written plainly for the test."""
    size = max(1, (abs(value).bit_length() + 7) // 8)
    return bytes([size | (0x80 if value < 0 else 0)]) + abs(value).to_bytes(size, "little")


@pytest.mark.parametrize("count, bits", [(0, 8), (1, 8), (7, 20), (3000, 31), (120_000, 31), (50_000, 62)])
def test_packed_integers_are_found_across_chunks(count: int, bits: int) -> None:
    rng = np.random.default_rng(count)
    values = [int(v) >> int(s) for v, s in zip(rng.integers(-(1 << bits), 1 << bits, count), rng.integers(0, bits, count))]
    data = b"".join(_packed(v) for v in values)
    buffer = np.zeros(len(data) + 16, np.uint8)
    buffer[:len(data)] = np.frombuffer(data, np.uint8)
    assert packed_integers(buffer, len(data)).tolist() == values


def test_the_conversion_reads_every_number(converted, model: str) -> None:
    arrays = converted[1]
    assert arrays.leaves.shape == (15, 500, 16, 68, 2) and arrays.deltas.shape == (15, 500, 2)
    # Spot checks against a plain reading of the file's first numbers: the version, the initial
    # shape's dimensions (written negated) and its first float, then the first tree's first split.
    data = Path(model).read_bytes()[:64]
    assert data[:6] == bytes([1, 1, 0x81, 136, 0x81, 1])
    mantissa = int.from_bytes(data[7:10], "little")
    assert data[6] == 3 and data[10] == 0x81
    assert arrays.initial_shape[0, 0] == np.float32(mantissa * 2.0 ** -data[11])


def test_the_cache_round_trips_and_is_used(converted, model: str, monkeypatch) -> None:
    folder, arrays = converted
    (cached,) = folder.iterdir()
    assert cached == cache_file(model, folder)
    again = read_cache(cached)
    assert again is not None
    for field in fields(CascadeArrays):
        kept = getattr(again, field.name)
        assert kept.dtype == getattr(arrays, field.name).dtype
        np.testing.assert_array_equal(kept, getattr(arrays, field.name))

    def convert(path: str) -> CascadeArrays:
        raise AssertionError("converted again although the cache holds the arrays")

    monkeypatch.setattr(cascade_cache, "read_cascade", convert)
    np.testing.assert_array_equal(load_cascade(model, folder).leaves, arrays.leaves)
    monkeypatch.setenv("XDG_CACHE_HOME", str(folder.parent))
    monkeypatch.setattr(models, "_detector", lambda dlib: None)
    assert isinstance(models.load_models().predictor, CascadePredictor)


def test_a_damaged_cache_is_made_again(converted, model: str, tmp_path: Path, monkeypatch) -> None:
    source, arrays = converted
    folder = tmp_path / "toonvec"
    folder.mkdir()
    cached = cache_file(model, folder)
    whole = (source / cached.name).read_bytes()
    conversions = []

    def convert(path: str) -> CascadeArrays:
        conversions.append(path)
        return arrays

    monkeypatch.setattr(cascade_cache, "read_cascade", convert)
    bad_pixels = replace(arrays, split_pixels=arrays.split_pixels + np.int16(1000))
    write_cache(bad_pixels, folder / "bad.npz")
    for damaged in (whole[: len(whole) // 2], b"not a cache", whole[:-100], (folder / "bad.npz").read_bytes()):
        cached.write_bytes(damaged)
        assert read_cache(cached) is None
        np.testing.assert_array_equal(load_cascade(model, folder).anchors, arrays.anchors)
        rewritten = read_cache(cached)  # written again, whole
        assert rewritten is not None and cached.stat().st_size == len(whole)
        np.testing.assert_array_equal(rewritten.split_pixels, arrays.split_pixels)
    assert len(conversions) == 4
    assert sorted(p.name for p in folder.iterdir()) == sorted(["bad.npz", cached.name])  # no temporary left


def test_an_unwritable_cache_converts_in_memory(converted, model: str, tmp_path: Path, monkeypatch) -> None:
    arrays = converted[1]
    monkeypatch.setattr(cascade_cache, "read_cascade", lambda path: arrays)
    blocked = tmp_path / "file"
    blocked.write_text("a file where the cache folder would be")
    assert load_cascade(model, blocked / "toonvec") is arrays
    assert load_cascade(model, None) is arrays
    monkeypatch.setenv("XDG_CACHE_HOME", str(blocked))
    monkeypatch.setattr(models, "_detector", lambda dlib: None)
    assert isinstance(models.load_models().predictor, CascadePredictor)


def test_a_model_the_reader_does_not_know_is_left_to_dlib(model: str, dlibs, faces, tmp_path: Path,
                                                          monkeypatch) -> None:
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.setattr(models, "_detector", lambda dlib: None)

    def unknown(path: str, folder: Path | None) -> CascadeArrays:
        raise DlibFileError("a layout this reader does not know")

    monkeypatch.setattr(cascade_cache, "load_cascade", unknown)
    predictor = models.load_models(model).predictor
    assert isinstance(predictor, DlibPredictor)
    gray, rect = faces[0]
    np.testing.assert_array_equal(predictor.predict(gray, rect), dlibs.predict(gray, rect))


def test_a_damaged_model_file_is_refused_in_one_line(model: str, tmp_path: Path, monkeypatch) -> None:
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.setattr(models, "_detector", lambda dlib: None)
    cut = tmp_path / "cut.dat"
    with open(model, "rb") as handle:
        cut.write_bytes(handle.read(5_000_000))
    with pytest.raises(DlibFileError):
        read_cascade(str(cut))
    for bad in (cut, tmp_path / "missing.dat", tmp_path / "empty.dat"):
        if bad.name == "empty.dat":
            bad.write_bytes(b"")
        with pytest.raises(ToonvecError) as caught:
            models.load_models(str(bad))
        assert str(bad) in str(caught.value) and "\n" not in str(caught.value)
    assert not (tmp_path / "cache" / "toonvec").exists() or not any(
        p.name.startswith(".") for p in (tmp_path / "cache" / "toonvec").iterdir())
