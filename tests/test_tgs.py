"""TGS stickers: Telegram's limits, python-lottie's validator, and the stricter checks of FORMATS.md §2."""

from __future__ import annotations

import gzip
import json
import os

import numpy as np
import pytest
from players import MIN_IOU, agreement, rlottie_frame, schema_errors
from readers import lottie_drawing
from synthetic import custom_animation, pose_at, talking_animation

from toonvec.contracts import DEFAULT_TOLERANCE
from toonvec.errors import ExportError
from toonvec.formats.raster import render_rgba
from toonvec.formats.tgs import MAX_BYTES, StickerOptions, export_tgs

#: Keys behind Telegram's forbidden features (FORMATS.md §2).
FORBIDDEN_KEYS = {"masksProperties", "ef", "tt", "mm", "tm"}
FORBIDDEN_SHAPES = {"mm", "sr", "gs", "rp"}
FORBIDDEN_LAYERS = {1, 2, 5}


def tgs_validator_errors(path) -> list[str]:
    try:
        from lottie.exporters.tgs_validator import TgsValidator
    except ImportError:
        if os.environ.get("CI"):
            pytest.fail("python-lottie is not installed")
        pytest.skip("python-lottie is not installed (pip install lottie)")
    validator = TgsValidator()
    validator.check_file(str(path))
    return [str(e) for e in validator.errors]


def stricter_problems(doc: dict) -> list[str]:
    """python-lottie's errors plus duration and a scan for every forbidden feature."""
    problems = []
    if doc.get("fr") not in (30, 60):
        problems.append(f"fr {doc.get('fr')}")
    if (doc.get("w"), doc.get("h")) != (512, 512):
        problems.append("not 512x512")
    if (doc["op"] - doc["ip"]) / doc["fr"] > 3 + 1e-9:
        problems.append("longer than 3 s")

    def walk(node, where):
        if isinstance(node, dict):
            for key in FORBIDDEN_KEYS & node.keys():
                problems.append(f"{where}: {key}")
            if isinstance(node.get("x"), str):  # an expression (easing handles have numeric x)
                problems.append(f"{where}: expression")
            if node.get("ao") == 1 or node.get("ddd") == 1:
                problems.append(f"{where}: ao/ddd")
            if "sr" in node and node.get("ty") == 4 and node["sr"] != 1:
                problems.append(f"{where}: time stretch")
            if node.get("ty") in FORBIDDEN_SHAPES or (node.get("ty") in FORBIDDEN_LAYERS and "ks" in node and "shapes" not in node):
                problems.append(f"{where}: ty {node['ty']}")
            for key, value in node.items():
                walk(value, f"{where}/{key}")
        elif isinstance(node, list):
            for k, value in enumerate(node):
                walk(value, f"{where}/{k}")

    walk(doc, "")
    return problems


def _read(path) -> dict:
    return json.loads(gzip.decompress(path.read_bytes()))


@pytest.fixture(scope="module")
def sticker(tmp_path_factory):
    path = tmp_path_factory.mktemp("tgs") / "face.tgs"
    report = export_tgs(talking_animation(90), path)
    return report, path, _read(path)


def test_a_3_s_clip_fits_and_validates(sticker):
    report, path, doc = sticker
    assert path.read_bytes()[:2] == b"\x1f\x8b"
    assert doc["tgs"] == 1 and (doc["w"], doc["h"], doc["fr"], doc["ip"], doc["op"]) == (512, 512, 30, 0, 90)
    assert report.bytes == path.stat().st_size <= MAX_BYTES
    assert report.tolerance == DEFAULT_TOLERANCE and report.max_error <= DEFAULT_TOLERANCE
    assert tgs_validator_errors(path) == []
    assert stricter_problems(doc) == []
    assert schema_errors(doc) == []


def test_stricter_check_can_fail(sticker):
    _, _, doc = sticker
    bad = json.loads(json.dumps(doc))
    bad["layers"][0]["ao"] = 1
    bad["layers"][0]["shapes"][0]["it"].insert(0, {"ty": "rp"})
    bad["op"] = 120
    bad["layers"][0]["ks"]["o"]["x"] = "value * 2"
    assert len(stricter_problems(bad)) == 4


def test_rlottie_plays_the_sticker(sticker):
    _, _, doc = sticker
    for frame in (0, 30, 60, 89):
        truth = lottie_drawing(doc, frame)
        assert agreement(rlottie_frame(doc, frame, 512, 512), render_rgba(truth)) >= MIN_IOU


def test_other_rates_are_resampled(tmp_path):
    report = export_tgs(talking_animation(72, fps=24), tmp_path / "a.tgs")
    doc = _read(tmp_path / "a.tgs")
    assert (doc["fr"], doc["op"], report.frames) == (30, 90, 90)
    assert tgs_validator_errors(tmp_path / "a.tgs") == []
    fast = export_tgs(talking_animation(100, fps=50), tmp_path / "b.tgs")
    assert (_read(tmp_path / "b.tgs")["fr"], fast.frames) == (60, 120)


def test_resampling_interpolates_between_frames(tmp_path):
    """At 15 fps -> 30 fps every other output frame lies halfway between two input frames."""
    export_tgs(talking_animation(30, fps=15), tmp_path / "a.tgs")
    doc = _read(tmp_path / "a.tgs")
    from synthetic import drawing_at

    a, b = drawing_at(4, 30), drawing_at(5, 30)
    middle = lottie_drawing(doc, 9)
    mouth = lambda d: np.array([p for op in d.only("mouth").shapes[0].path for p in op.points])
    assert np.allclose(mouth(middle), (mouth(a) + mouth(b)) / 2, atol=DEFAULT_TOLERANCE + 0.05)


def test_longer_than_3_s_is_refused(tmp_path):
    with pytest.raises(ExportError, match=r"3 s.*--start/--end"):
        export_tgs(talking_animation(91), tmp_path / "long.tgs")
    assert not (tmp_path / "long.tgs").exists()


def test_three_seconds_of_an_ntsc_clip_fit(tmp_path):
    """``--end 3`` on a 29.97 fps clip gives 90 frames, 3.003 s: within half a sticker frame of 3 s,
    so it is written as a 3 s sticker (it used to be refused as lasting "3.00 s")."""
    report = export_tgs(talking_animation(90, fps=30000 / 1001), tmp_path / "ntsc.tgs")
    assert report.frames == 90 and report.duration == pytest.approx(3.0)
    with pytest.raises(ExportError, match=r"3\.036 s \(91 frames at 29\.97 fps\)"):
        export_tgs(talking_animation(91, fps=30000 / 1001), tmp_path / "long.tgs")


def test_tolerance_is_raised_to_fit(tmp_path):
    full = export_tgs(talking_animation(90), tmp_path / "a.tgs")
    small = export_tgs(talking_animation(90), tmp_path / "b.tgs", StickerOptions(limit=full.bytes * 2 // 3))
    assert small.bytes <= full.bytes * 2 // 3
    assert small.tolerance > full.tolerance and small.max_error <= small.tolerance
    assert tgs_validator_errors(tmp_path / "b.tgs") == []


def test_impossible_size_fails_clearly(tmp_path):
    with pytest.raises(ExportError, match="KB"):
        export_tgs(talking_animation(90), tmp_path / "c.tgs", StickerOptions(limit=1024))
    assert not (tmp_path / "c.tgs").exists()


def test_other_canvases_are_fitted_inside(tmp_path):
    anim = custom_animation(lambda m: [pose_at(m, k * 2.0) for k in range(30)], size=300)
    wide = type(anim)(anim.width, anim.height // 2, anim.fps, anim.frame_count, lambda: (
        type(d)(d.width, d.height // 2, d.shapes, d.title) for d in anim.frames()))
    export_tgs(wide, tmp_path / "w.tgs")
    doc = _read(tmp_path / "w.tgs")
    assert (doc["w"], doc["h"]) == (512, 512)
    pts = np.array([p for s in lottie_drawing(doc, 0).shapes for op in s.path for p in op.points])
    assert pts[:, 0].min() >= 0 and pts[:, 0].max() <= 512
