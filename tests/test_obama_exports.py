"""The real clip end to end: obama2s.mp4 -> toonvec.pipeline -> every animated exporter -> real players.

The same checks as on the synthetic face (spec schema, TgsValidator, geometry
within the tolerance, rlottie, lottie-web and SMIL in Chromium against the
OpenCV raster at frames 0, 20, 40, 59), on the tracker's real, noisy motion.
Skips outside CI without ../shared/data (conftest.obama_clip); fails in CI.
"""

from __future__ import annotations

import gzip
import json

import numpy as np
import pytest
from players import (
    check_capture,
    only_part,
    png_file,
    rlottie_frame,
    run_browser,
    schema_errors,
    svg_only_part,
)
from readers import lottie_drawing, svg_drawing
from test_tgs import stricter_problems, tgs_validator_errors

from toonvec.contracts import DEFAULT_TOLERANCE
from toonvec.draw.drawing import baked
from toonvec.formats.lottie import export_lottie, lottie_bytes
from toonvec.formats.plan import plan_keyframes
from toonvec.formats.svg_anim import animated_svg, export_svg_anim
from toonvec.formats.tgs import export_tgs
from toonvec.formats.tracks import contour_points, read_tracks

CHECK_FRAMES = (0, 20, 40, 59)
TIGHT = 0.02


@pytest.fixture(scope="module")
def clip(obama_clip, tmp_path_factory):
    from toonvec.model import load_model
    from toonvec.pipeline import animation_from_track, load_source

    anim = animation_from_track(load_source(obama_clip), load_model("male"), size=512)
    drawings = list(anim.frames())
    folder = tmp_path_factory.mktemp("obama")
    reports = {
        "lottie": export_lottie(anim, folder / "a.json"),
        "svg": export_svg_anim(anim, folder / "a.svg"),
        "tgs": export_tgs(anim, folder / "a.tgs"),
    }
    return anim, drawings, folder, reports


def test_files_are_valid(clip):
    _, _, folder, reports = clip
    doc = json.loads((folder / "a.json").read_text())
    assert schema_errors(doc) == []
    sticker = json.loads(gzip.decompress((folder / "a.tgs").read_bytes()))
    assert schema_errors(sticker) == [] and stricter_problems(sticker) == []
    assert tgs_validator_errors(folder / "a.tgs") == []
    assert reports["tgs"].bytes <= 64 * 1024
    for part in doc["layers"][0]["shapes"]:
        for sub in part["it"][:-1]:
            ks = sub["it"][0]["ks"]
            if ks["a"]:
                assert len({len(k["s"][0]["v"]) for k in ks["k"]}) == 1


def test_geometry_within_the_tolerance(clip):
    anim, drawings, folder, reports = clip
    doc = json.loads((folder / "a.json").read_text())
    svg = (folder / "a.svg").read_bytes()
    worst = {"lottie": 0.0, "svg": 0.0}
    for f, exact in enumerate(drawings):
        for kind, shown in (("lottie", lottie_drawing(doc, f)), ("svg", svg_drawing(svg, f / anim.fps))):
            for a, b in zip(baked(shown).shapes, baked(exact).shapes):
                pa, pb = contour_points(a.path)[1], contour_points(b.path)[1]
                worst[kind] = max(worst[kind], float(np.sqrt(((pa - pb) ** 2).sum(-1)).max()))
    for kind in worst:  # each format's own plan (Lottie moves rigid shapes through transforms)
        assert worst[kind] <= DEFAULT_TOLERANCE
        assert reports[kind].max_error == pytest.approx(worst[kind], abs=1e-4)  # SMIL keyTimes: 6 places


@pytest.fixture(scope="module")
def tight(clip):
    anim = clip[0]
    tracks = read_tracks(anim)
    return json.loads(lottie_bytes(plan_keyframes(tracks, TIGHT, motion=True, easing=True))), animated_svg(plan_keyframes(tracks, TIGHT))


def test_rlottie_matches_the_reference(clip, tight):
    _, drawings, folder, _ = clip
    doc = json.loads((folder / "a.json").read_text())
    failing: dict = {}
    for frame in CHECK_FRAMES:
        for part in [None, *drawings[0].parts]:
            exact = drawings[frame] if part is None else drawings[frame].only(part)
            capture = rlottie_frame(only_part(tight[0], part), frame, 512, 512)
            check_capture(failing, f"{frame}/tight/{part or 'all'}", capture, exact, whole=part is None)
        check_capture(failing, f"{frame}/default", rlottie_frame(doc, frame, 512, 512), lottie_drawing(doc, frame), whole=True)
    assert not failing


def test_chromium_matches_the_reference(clip, tight):
    anim, drawings, folder, _ = clip
    doc, svg = tight
    items = {}
    parts = [None, *drawings[0].parts]
    for part in parts:
        label = part or "all"
        (folder / f"t-{label}.json").write_text(json.dumps(only_part(doc, part)))
        (folder / f"t-{label}.svg").write_bytes(svg_only_part(svg, part))
        items[f"lottie-{label}"] = {"kind": "lottie", "file": str(folder / f"t-{label}.json"), "frames": list(CHECK_FRAMES)}
        items[f"svg-{label}"] = {"kind": "svg", "file": str(folder / f"t-{label}.svg"), "times": [f / anim.fps for f in CHECK_FRAMES]}
    items["default-svg"] = {"kind": "svg", "file": str(folder / "a.svg"), "times": [f / anim.fps for f in CHECK_FRAMES]}
    items["default-lottie"] = {"kind": "lottie", "file": str(folder / "a.json"), "frames": list(CHECK_FRAMES)}
    run = run_browser(items, folder / "out", 512, 512)
    assert run.errors == []
    default_doc = json.loads((folder / "a.json").read_text())
    default_svg = (folder / "a.svg").read_bytes()
    failing: dict = {}
    for k, frame in enumerate(CHECK_FRAMES):
        for part in parts:
            exact = drawings[frame] if part is None else drawings[frame].only(part)
            for player in ("lottie", "svg"):
                capture = png_file(run.captures[f"{player}-{part or 'all'}"][k], 512, 512)
                check_capture(failing, f"{player}/{frame}/{part or 'all'}", capture, exact, whole=part is None)
        check_capture(failing, f"lottie/{frame}/default", png_file(run.captures["default-lottie"][k], 512, 512),
                      lottie_drawing(default_doc, frame), whole=True)
        check_capture(failing, f"svg/{frame}/default", png_file(run.captures["default-svg"][k], 512, 512),
                      svg_drawing(default_svg, frame / anim.fps), whole=True)
    assert not failing
