"""The head turn (#16): what a turning head shows, the yaw it maps from, and smooth line work."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from toonvec.cli import main
from toonvec.contracts import Drawing, Op, Pose
from toonvec.draw import draw_face
from toonvec.draw.turn import turned_points
from toonvec.formats.raster import render_rgba
from toonvec.model import builtin_names, load_model
from toonvec.model.facemodel import MAX_YAW

MODELS = builtin_names()
MARK = "#ff00ff"


def _visible(drawing: Drawing, name: str) -> int:
    """Pixels where the shape ``name`` is on top (painted in a colour no other shape uses)."""
    shapes = tuple(replace(s, fill=MARK if s.fill else None, stroke=MARK if s.stroke else None) if s.name == name
                   else s for s in drawing.shapes)
    rgba = render_rgba(replace(drawing, shapes=shapes), background="#ffffff")
    return int((np.abs(rgba[..., :3] - np.array([1.0, 0.0, 1.0])).max(axis=-1) < 0.05).sum())


def _turned(model, share: float) -> Drawing:
    return draw_face(model, Pose(model.points, turn=share * model.parameters.max_turn))


def _points(drawing: Drawing, name: str) -> np.ndarray:
    return np.array([p for op in next(s for s in drawing.shapes if s.name == name).path for p in op.points])


@pytest.mark.parametrize("name", MODELS)
@pytest.mark.parametrize("direction", [1.0, -1.0])
def test_the_far_ear_hides_behind_the_contour_and_the_near_one_opens(name: str, direction: float) -> None:
    model = load_model(name)
    frontal, turned = draw_face(model), _turned(model, direction)
    # Positive turns face the image's left: the image-left ear (the subject's right) is the far one.
    far, near = ("right-ear-outline", "left-ear-outline") if direction > 0 else ("left-ear-outline", "right-ear-outline")
    assert _visible(frontal, far) > 500
    assert _visible(turned, far) < _visible(frontal, far) / 5
    assert _visible(turned, near) > _visible(frontal, near)


@pytest.mark.parametrize("name", MODELS)
def test_the_near_cheek_flattens_and_the_far_cheek_bulges(name: str) -> None:
    model = load_model(name)
    frontal, turned = draw_face(model), _turned(model, 1.0)
    # Measured on the cheek points themselves, against the temple-jaw line of the same drawing.
    def cheek_out(points, cheek, temple, jaw, side):
        (x, y), (xt, yt), (xj, yj) = points[cheek], points[temple], points[jaw]
        on_line = xt + (xj - xt) * (y - yt) / (yj - yt)
        return (x - on_line) * side

    bent = turned_points(model, model.points, model.parameters.max_turn)
    flat = dict(model.points)
    near = ("10.9", "11.3", "2.13", 1.0)  # image right: the near side of a turn to the image's left
    far = ("10.10", "11.2", "2.14", -1.0)
    assert cheek_out(bent, *near) < 0.6 * cheek_out(flat, *near)
    assert cheek_out(bent, *far) > cheek_out(flat, *far)
    # And in the drawing: the far half of the face, nose to outline, is narrower than the near half.
    nose = _points(turned, "nose-bottom")[:, 0].mean()
    outline = _points(turned, "face-contour")[:, 0]
    assert nose - outline.min() < 0.8 * (outline.max() - nose)
    assert frontal.shapes != turned.shapes


@pytest.mark.parametrize("name", MODELS)
def test_a_ten_degree_turn_is_clearly_visible(name: str) -> None:
    """At 10 degrees the nose is off the contour's middle by at least 5 % of the face's width."""
    model = load_model(name)
    assert model.turn_for_yaw(MAX_YAW) == model.parameters.max_turn
    assert model.turn_for_yaw(-2 * MAX_YAW) == -model.parameters.max_turn
    d = draw_face(model, Pose(model.points, turn=model.turn_for_yaw(10.0)))
    outline = _points(d, "face-contour")[:, 0]
    width = outline.max() - outline.min()
    nose = _points(d, "nose-bottom")[:, 0].mean()
    assert (outline.max() + outline.min()) / 2.0 - nose > 0.05 * width


def _joins(shape, skip: tuple[int, ...] = ()) -> list[float]:
    """Angles in degrees between the tangents either side of each join of consecutive cubics."""
    ops = list(shape.path)
    angles = []
    for i in range(1, len(ops) - 1):
        a, b = ops[i], ops[i + 1]
        if i in skip or a.op is not Op.CURVE_TO or b.op is not Op.CURVE_TO:
            continue
        p = np.array(a.points[2])
        t_in, t_out = p - np.array(a.points[1]), np.array(b.points[0]) - p
        if min(np.hypot(*t_in), np.hypot(*t_out)) < 1e-9:
            continue
        cos = float(t_in @ t_out / (np.hypot(*t_in) * np.hypot(*t_out)))
        angles.append(math.degrees(math.acos(max(-1.0, min(1.0, cos)))))
    return angles


@pytest.mark.parametrize("name", MODELS)
@pytest.mark.parametrize("share", [0.0, 1.0])
def test_joins_at_named_points_are_smooth(name: str, share: float) -> None:
    d = _turned(load_model(name), share)
    shapes = {s.name: s for s in d.shapes}
    contour = _joins(shapes["face-contour"])
    assert len(contour) == 9 and max(contour) < 0.5  # every named contour point (the 10th closes the loop)
    for ear in ("right-ear-outline", "left-ear-outline"):
        angles = _joins(shapes[ear])  # crest, top, rim, lobe and where it meets the cheek; A, under the face,
        assert len(angles) == 5 and max(angles) < 0.5, (ear, angles)  # is a corner
    # The nose's bridge runs into its wing at 9.14 without a kink (one side of the tapered line).
    bridge = _joins(shapes["nose-bridge"])
    assert len(bridge) >= 3 and max(bridge[:3]) < 0.5, bridge


@pytest.mark.parametrize("name", MODELS)
def test_round_parts_are_cubic_circles(name: str) -> None:
    d = draw_face(load_model(name))
    for eye in ("left-eye", "right-eye"):
        for part in ("iris", "pupil", "catchlight"):
            shape = next(s for s in d.shapes if s.name == f"{eye}-{part}")
            assert [op.op for op in shape.path] == [Op.MOVE_TO, *[Op.CURVE_TO] * 4, Op.CLOSE_PATH]
            pts = np.array([op.points[-1] for op in shape.path if op.points])
            radius = np.hypot(*(pts[:4] - pts[:4].mean(axis=0)).T)
            assert np.ptp(radius) < 1e-6  # the four arc ends lie on one circle


@pytest.mark.parametrize("value", ["31", "-30.5", "200", "nan", "inf", "-inf"])
def test_draw_refuses_a_turn_outside_the_documented_range(tmp_path, capsys, value: str) -> None:
    out = tmp_path / "d.svg"
    assert main(["draw", "-o", str(out), f"--turn={value}"]) == 2
    assert "--turn" in capsys.readouterr().err and not out.exists()


def test_draw_takes_degrees(tmp_path) -> None:
    a, b = tmp_path / "a.svg", tmp_path / "b.svg"
    assert main(["draw", "-o", str(a), "--turn", "30"]) == 0
    assert main(["draw", "-o", str(b), "--turn", "-30"]) == 0
    assert a.read_bytes() != b.read_bytes()
