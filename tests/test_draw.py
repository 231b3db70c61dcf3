"""The face drawer: every step of Algorithms 2.3/2.4, constant topology, backends that agree."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from lxml import etree
from poses import eyes_closed_mouth_open

from toonvec.contracts import Drawing, Op
from toonvec.draw import Pose, check_topology, draw_face
from toonvec.draw.drawing import baked
from toonvec.errors import TopologyError
from toonvec.formats.raster import contours, render_rgba
from toonvec.formats.svg import drawing_to_svg
from toonvec.model import builtin_names, load_model

FEATURES = ("nose", "right-eyebrow", "left-eyebrow", "right-eye", "left-eye", "mouth")
PARTS = {
    "male": ("body", "hair", "right-ear", "left-ear", "face", *FEATURES),
    "female": ("body", "hair", "right-ear", "left-ear", "face", "fringe", *FEATURES),
    "child": ("body", "hair", "right-ear", "left-ear", "face", "fringe", *FEATURES),
}


def _poses(model):
    yield "frontal", Pose(model.points)
    yield "turned left", Pose(model.points, turn=8)
    yield "turned right", Pose(model.points, turn=-8)
    yield "closed eyes, open mouth", eyes_closed_mouth_open(model)
    yield "all at once, rolled", eyes_closed_mouth_open(model, turn=30, gape=60)


@pytest.mark.parametrize("name", ["male", "female", "child"])
def test_every_pose_has_the_same_operations(name: str) -> None:
    model = load_model(name)
    drawings = [draw_face(model, pose) for _, pose in _poses(model)]
    drawings.append(draw_face(model, Pose(model.points, roll=12)))
    for d in drawings[1:]:
        check_topology(drawings[0], d)
    assert drawings[0].parts == PARTS[name]


def test_the_two_models_share_topology_except_their_hair_styles() -> None:
    """The male has a parting, the female a fringe; everything else is drawn with the same operations."""
    male, female = (draw_face(load_model(n)) for n in ("male", "female"))
    rest = lambda d: [s for s in d.signature() if s[0] not in ("hair", "fringe")]
    assert rest(male) == rest(female)


def test_a_different_topology_is_refused() -> None:
    d = draw_face(load_model("male"))
    fewer = Drawing(d.width, d.height, d.shapes[:-1])
    with pytest.raises(TopologyError, match="frame 3"):
        check_topology(d, fewer, frame=3)
    changed = Drawing(d.width, d.height, d.shapes[:-1] + (d.shapes[0].__class__(**{**_fields(d.shapes[-1]), "path": d.shapes[-1].path[:-2] + d.shapes[-1].path[-1:]}),))
    with pytest.raises(TopologyError, match="upper-lip"):
        check_topology(d, changed)


def _fields(shape):
    return {f: getattr(shape, f) for f in ("part", "name", "path", "fill", "stroke", "stroke_width")}


def test_arcs_are_cubics_and_cut_parts_are_polylines() -> None:
    d = draw_face(load_model("female"))
    kinds = {s.name: {op.op for op in s.path[1:-1]} for s in d.shapes}
    for name in ("face-contour", "nose-bridge", "upper-lip", "lower-lip", "mouth-inside", "right-eye-white", "left-ear-outline",
                 "right-eye-iris", "right-eye-catchlight", "neck", "clothes"):
        assert Op.CURVE_TO in kinds[name], name
    for name in ("hair-outline", "right-eyebrow-outline", "left-eyebrow-outline"):
        assert kinds[name] == {Op.LINE_TO}, name
    # Face contour: 4 arcs of 3, 3, 3 and 5 points = 10 cubic segments.
    face = next(s for s in d.shapes if s.name == "face-contour")
    assert sum(op.op == Op.CURVE_TO for op in face.path) == 10


def _mask(drawing: Drawing, shape_name: str, threshold: float = 0.02) -> np.ndarray:
    only = Drawing(drawing.width, drawing.height, tuple(s for s in drawing.shapes if s.name == shape_name))
    return render_rgba(only)[..., 3] > threshold


@pytest.mark.parametrize("name", ["male", "female", "child"])
def test_pupils_stay_inside_the_eye(name: str) -> None:
    model = load_model(name)
    # Gaze pushed far to one side and up: the iris must still be clipped by the lids.
    p = dict(model.points)
    for pupil in ("3.5", "3.6"):
        p[pupil] = (p[pupil][0] + 25, p[pupil][1] - 12)
    for pose in (Pose(p), eyes_closed_mouth_open(model)):
        d = draw_face(model, pose)
        for eye in ("right-eye", "left-eye"):
            white = _mask(d, f"{eye}-white")
            for inner in ("iris", "pupil"):
                m = _mask(d, f"{eye}-{inner}")
                outside = m & ~white
                assert outside.sum() <= 0.02 * max(m.sum(), 1) + 3, (eye, inner, outside.sum())
    closed = draw_face(model, eyes_closed_mouth_open(model))
    iris = next(s for s in closed.shapes if s.name == "left-eye-iris")
    assert [op.op for op in iris.path] == [Op.MOVE_TO] + [Op.CURVE_TO] * 4 + [Op.CLOSE_PATH]  # a circle: four cubic arcs
    pts = np.array([p for op in iris.path for p in op.points])
    x, y = pts[:, 0], pts[:, 1]
    assert abs(np.dot(x, np.roll(y, 1)) - np.dot(y, np.roll(x, 1))) / 2 < 2.0  # a closed eye leaves the iris no area


def test_open_mouth_has_a_dark_inside_and_closed_mouth_none() -> None:
    model = load_model("male")
    closed = _mask(draw_face(model), "mouth-inside", 0.5).sum()
    opened = _mask(draw_face(model, eyes_closed_mouth_open(model)), "mouth-inside", 0.5).sum()
    assert closed == 0 and opened > 1000


def test_turn_shifts_the_face_front_more_than_the_contour() -> None:
    model = load_model("male")
    t = 8.0
    d0, d1 = draw_face(model), draw_face(model, Pose(model.points, turn=t))

    def centroid(d, name):
        pts = np.vstack([p for p, _ in contours(next(s for s in d.shapes if s.name == name).path)])
        return pts.mean(axis=0)

    nose_shift = centroid(d1, "nose-bottom")[0] - centroid(d0, "nose-bottom")[0]
    face_shift = centroid(d1, "face-contour")[0] - centroid(d0, "face-contour")[0]
    assert nose_shift == pytest.approx(-t, abs=0.01)
    assert -0.75 * t < face_shift < -0.4 * t
    # The far half narrows, the near half widens: the nose moves towards the image-left contour.
    right_eye0 = centroid(d0, "right-eye-white")[0] - centroid(d0, "right-ear-outline")[0]
    right_eye1 = centroid(d1, "right-eye-white")[0] - centroid(d1, "right-ear-outline")[0]
    assert right_eye1 < right_eye0


def test_turn_is_clamped_to_the_model_limit() -> None:
    model = load_model("female")
    limit = model.parameters.max_turn
    assert draw_face(model, Pose(model.points, turn=10 * limit)) == draw_face(model, Pose(model.points, turn=limit))


def test_roll_is_a_rotation_about_the_pivot() -> None:
    model = load_model("male")
    flat, rolled = draw_face(model), draw_face(model, Pose(model.points, roll=10.0))
    assert rolled.rotation == 10.0 and rolled.pivot == flat.pivot
    head = lambda d: [s.path for s in d.shapes if s.part != "body"]
    assert head(rolled) == head(flat)  # the head's paths stay upright: the roll is the drawing's rotation
    # The clothes are drawn against the roll, so once it is applied they are where they were.
    clothes = lambda d: np.array([p for op in next(s for s in d.shapes if s.name == "clothes").path for p in op.points])
    assert np.allclose(clothes(baked(rolled)), clothes(flat), atol=1e-6)
    flat_paths = baked(rolled)
    assert flat_paths.rotation == 0.0
    chin = lambda d: max(p[1] for op in next(s for s in d.shapes if s.name == "face-contour").path for p in op.points)
    px, py = flat.pivot
    start = next(s for s in flat.shapes if s.name == "nose-bottom").path[0].points[0]
    moved = next(s for s in flat_paths.shapes if s.name == "nose-bottom").path[0].points[0]
    angle = np.degrees(np.arctan2(moved[1] - py, moved[0] - px) - np.arctan2(start[1] - py, start[0] - px))
    assert angle == pytest.approx(10.0)  # clockwise on screen (y down)
    assert chin(flat_paths) != chin(flat)


def test_size_scales_geometry_and_strokes() -> None:
    model = load_model("male")
    small, big = draw_face(model), draw_face(model, size=1024)
    assert (big.width, big.height) == (1024, 1024)
    for a, b in zip(small.shapes, big.shapes):
        assert b.stroke_width == pytest.approx(2 * a.stroke_width)
        assert np.allclose(np.array(b.path[0].points) / 2, a.path[0].points)


SVG_NS = "{http://www.w3.org/2000/svg}"


def test_svg_is_valid_labelled_and_deterministic() -> None:
    d = draw_face(load_model("female"), Pose(load_model("female").points, turn=8))
    data = drawing_to_svg(d)
    assert data == drawing_to_svg(d)
    root = etree.fromstring(data, etree.XMLParser(resolve_entities=False, no_network=True))
    groups = root.find(f"{SVG_NS}g[@id='head']").findall(f"{SVG_NS}g")
    assert [g.get("id") for g in groups] == list(PARTS["female"])
    assert all(g.get("{http://www.inkscape.org/namespaces/inkscape}label") == g.get("id") for g in groups)
    ids = [el.get("id") for el in root.iter() if el.get("id")]
    assert len(ids) == len(set(ids))
    face = root.find(f".//{SVG_NS}path[@id='face-contour']")
    commands = [c for c in face.get("d") if c.isalpha()]
    assert commands == ["M"] + ["C"] * 10 + ["Z"]
    assert "-0 " not in face.get("d") and "e-" not in face.get("d")


def test_svg_escapes_what_it_is_given() -> None:
    d = draw_face(load_model("male"))
    hostile = Drawing(d.width, d.height, d.shapes, title='"><script>x</script>')
    root = etree.fromstring(drawing_to_svg(hostile))
    assert root.find(f"{SVG_NS}script") is None and root.find(f".//{SVG_NS}script") is None
    assert "<script>" in root.find(f"{SVG_NS}title").text


def test_every_builtin_draws() -> None:
    for name in builtin_names():
        d = draw_face(load_model(name))
        names = [s.name for s in d.shapes]
        assert d.title == name and len(names) == 29 and len(set(names)) == 29
        for optional in ("neck", "clothes", "hair-sheen", "teeth", "left-eye-catchlight", "right-eye-catchlight"):
            assert optional in names, (name, optional)


def _scaled(model, k: float):
    """``model`` with every length times ``k``: the same face on a canvas ``k`` times as large."""
    p = model.parameters
    lengths = ("eye_height", "mouth_width", "mouth_height", "upper_lip_height", "lower_lip_height", "brow_height",
               "brow_height_outer", "ear_offset", "iris_radius", "pupil_radius", "max_turn")
    params = replace(p, **{f: getattr(p, f) * k for f in lengths}, mouth_point=(p.mouth_point[0] * k, p.mouth_point[1] * k))
    return replace(model, width=round(model.width * k), height=round(model.height * k),
                   points={n: (x * k, y * k) for n, (x, y) in model.points.items()}, parameters=params,
                   style={key: replace(s, width=s.width * k) for key, s in model.style.items()})


@pytest.mark.parametrize("name", ["male", "female", "child"])
@pytest.mark.parametrize("share", [0.0, 1.0])
def test_a_model_on_another_scale_draws_the_same_face(name: str, share: float) -> None:
    """No offset is in absolute model units: the fringe and neck once were, so a model drawn on a
    2048 canvas had a fringe a quarter as deep."""
    model = load_model(name)
    big = _scaled(model, 4.0)
    a = draw_face(model, Pose(model.points, turn=share * model.parameters.max_turn), size=big.width)
    b = draw_face(big, Pose(big.points, turn=share * big.parameters.max_turn))
    for sa, sb in zip(a.shapes, b.shapes, strict=True):
        pa = np.array([q for op in sa.path for q in op.points])
        pb = np.array([q for op in sb.path for q in op.points])
        assert np.abs(pa - pb).max() < 1e-6, sa.name
