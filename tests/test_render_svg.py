"""The static SVG, rendered by a real SVG renderer (resvg), is the OpenCV reference raster."""

from __future__ import annotations

import pytest
from imaging import PLAYER_ZOOM, downsample, ink_mask, iou, png_to_rgba
from players import THIN_FLOOR, edge_mismatch
from poses import eyes_closed_mouth_open

from toonvec.contracts import Drawing
from toonvec.draw import Pose, draw_face
from toonvec.formats.raster import render_rgba
from toonvec.formats.svg import drawing_to_svg
from toonvec.model import load_model, model_from_dict, model_to_dict

resvg_py = pytest.importorskip("resvg_py", reason="resvg-py is a test dependency (pip install -e .[test])")

MIN_IOU = 0.97


def _resvg(drawing: Drawing, zoom: int) -> object:
    png = resvg_py.svg_to_bytes(
        svg_string=drawing_to_svg(drawing).decode(), width=drawing.width * zoom, height=drawing.height * zoom
    )
    return downsample(png_to_rgba(bytes(png)), drawing.width, drawing.height)


def _model(name: str):
    """A built-in, or ``worn``: the male wearing glasses, a beard and a moustache (extras)."""
    if name != "worn":
        return load_model(name)
    data = model_to_dict(load_model("male"))
    for key, fill in (("glasses", None), ("beard", "#3a2a1e"), ("moustache", "#3a2a1e")):
        data["style"][key] = {"fill": fill, "stroke": "#1e140c", "width": 3.0}
    return model_from_dict(data, source="worn")


def _cases():
    for name in ("male", "female", "child", "worn"):
        for turn in (-8, 0, 8):
            yield name, f"turn {turn}"
        yield name, "eyes closed, mouth open"
        yield name, "rolled 9 degrees"


def _pose(model, case: str) -> Pose:
    if case.startswith("turn"):
        return Pose(model.points, turn=float(case.split()[1]))
    if case.startswith("rolled"):
        return Pose(model.points, turn=5.0, roll=9.0)
    return eyes_closed_mouth_open(model)


@pytest.mark.parametrize(("name", "case"), list(_cases()))
def test_resvg_agrees_with_the_reference_raster(name: str, case: str) -> None:
    model = _model(name)
    drawing = draw_face(model, _pose(model, case))
    assert (drawing.width, drawing.height) == (512, 512)
    whole = iou(ink_mask(render_rgba(drawing)), ink_mask(_resvg(drawing, 1)))
    assert whole >= MIN_IOU, f"whole face IoU {whole:.4f} at 1x"
    worst = {}
    for part in drawing.parts:
        only = drawing.only(part)
        shown, reference = _resvg(only, PLAYER_ZOOM), render_rgba(only)
        worst[part] = iou(ink_mask(reference), ink_mask(shown))
        outside, _, small = edge_mismatch(shown, reference)
        if small and outside == 0 and worst[part] >= THIN_FLOOR:  # the players' bar for a thin part
            worst[part] = 1.0  # (glasses' 3-px rims: every differing pixel on the edge's anti-aliasing)
    assert min(worst.values()) >= MIN_IOU, {k: round(v, 4) for k, v in worst.items()}


def test_the_comparison_can_fail() -> None:
    """A drawing one pixel off, or missing a part, must not pass."""
    model = load_model("male")
    drawing = draw_face(model)
    shifted = draw_face(model, Pose({k: (x + 1.5, y) for k, (x, y) in model.points.items()}))
    nose = iou(ink_mask(render_rgba(drawing.only("nose"))), ink_mask(_resvg(shifted.only("nose"), PLAYER_ZOOM)))
    assert nose < MIN_IOU
    no_eyes = Drawing(512, 512, tuple(s for s in drawing.shapes if "eye" not in s.part))
    eyes = iou(ink_mask(render_rgba(drawing.only("right-eye"))), ink_mask(_resvg(no_eyes.only("right-eye"), 1)))
    assert eyes == 0.0
