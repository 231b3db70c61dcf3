"""The Lottie exporter: structure FORMATS.md asks for, the spec schema, keyframe reduction, rlottie.

rlottie renders the exported file frame by frame; each frame must cover the
same area as the OpenCV reference raster (IoU >= 0.97, or for thin parts no
pixel off by more than 1 px from the edge: see players.py), part by part and
for the whole face, plus the same colours in the same places. Two files are
checked: one at a tolerance of 0.02 px against the exact drawings (what the
player does with our geometry), and the default one (0.5 px) against the
geometry the file itself encodes, read back independently (the default
tolerance may move a 3 px stroke by half a pixel, which alone costs a
nose up to 8 % of IoU). The numbers in the default file are held against the
exact drawings directly, to within the tolerance.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from players import check_capture, rlottie_frame, schema_errors
from readers import group_transform, lottie_drawing
from synthetic import (
    CHECK_FRAMES,
    drawing_at,
    linear_slide,
    mouth_only,
    talking_animation,
)

from toonvec.contracts import DEFAULT_TOLERANCE, Animation, Drawing, Op, PathOp, Shape
from toonvec.draw.drawing import baked
from toonvec.errors import ExportError, TopologyError
from toonvec.formats.lottie import export_lottie
from toonvec.formats.plan import KeyframeOptions
from toonvec.formats.tracks import contour_points

FRAMES = 60
TIGHT = 0.02


@pytest.fixture(scope="module")
def exported(tmp_path_factory) -> dict:
    folder = tmp_path_factory.mktemp("lottie")
    anim = talking_animation(FRAMES)
    out = {}
    for name, tol in (("default", DEFAULT_TOLERANCE), ("tight", TIGHT)):
        path = folder / f"{name}.json"
        report = export_lottie(anim, path, KeyframeOptions(tolerance=tol))
        out[name] = (report, json.loads(path.read_text()), path)
    return out


@pytest.fixture(scope="module")
def exact() -> dict[int, Drawing]:
    return {f: drawing_at(f, FRAMES) for f in range(FRAMES)}


def _items(doc: dict):
    """Every (part group, shape group) in file order."""
    for part in doc["layers"][0]["shapes"]:
        for sub in part["it"][:-1]:
            yield part, sub


def _paths(doc: dict):
    for _, sub in _items(doc):
        for item in sub["it"]:
            if item["ty"] == "sh":
                yield sub["nm"], item


def _key_times(sub: dict) -> set[float]:
    """The frames at which a shape group's path or transform has a keyframe (frame 0 when static)."""
    props = [item["ks"] for item in sub["it"] if item["ty"] == "sh"]
    props += [sub["it"][-1][key] for key in ("p", "r", "s")]
    return {0.0} | {k["t"] for prop in props if prop["a"] for k in prop["k"]}


def _first_frame_points(doc: dict, name: str, bez: dict, field: str, index: int) -> np.ndarray:
    """Vertex ``index`` plus its tangent ``field`` (``i``/``o``) as drawn at frame 0: through the
    shape group's transform, which carries a shape's rigid motion."""
    (sub,) = [sub for _, sub in _items(doc) if sub["nm"] == name]
    move = group_transform(sub["it"][-1], 0)
    return np.asarray(move(np.asarray(bez["v"][index]) + bez[field][index]))


def _deviation(a: Drawing, b: Drawing) -> float:
    """Largest distance between corresponding control points, as shown (the roll applied)."""
    a, b = baked(a), baked(b)
    worst = 0.0
    assert [s.name for s in a.shapes] == [s.name for s in b.shapes]
    for sa, sb in zip(a.shapes, b.shapes):
        la, pa = contour_points(sa.path)
        lb, pb = contour_points(sb.path)
        assert la == lb
        worst = max(worst, float(np.sqrt(((pa - pb) ** 2).sum(-1)).max()))
    return worst


def test_valid_against_the_lottie_spec_schema(exported, tmp_path):
    docs = [doc for _, doc, _ in exported.values()]
    export_lottie(mouth_only(), tmp_path / "static.json")
    docs.append(json.loads((tmp_path / "static.json").read_text()))
    for doc in docs:
        assert schema_errors(doc) == []


def test_schema_check_can_fail(exported):
    broken = json.loads(json.dumps(exported["default"][1]))
    del broken["layers"][0]["shapes"][0]["it"][-1]["o"]["k"]
    broken["fr"] = "thirty"
    assert schema_errors(broken)


def test_top_level_and_layer_fields(exported):
    report, doc, _ = exported["default"]
    assert doc["v"] == "5.7.0"
    assert (doc["fr"], doc["ip"], doc["op"], doc["w"], doc["h"], doc["ddd"], doc["assets"]) == (30, 0, FRAMES, 512, 512, 0, [])
    (layer,) = doc["layers"]
    assert layer["ty"] == 4
    assert {k: layer[k] for k in ("ind", "ip", "op", "st", "sr", "ao", "bm", "ddd")} == {
        "ind": 1, "ip": 0, "op": FRAMES, "st": 0, "sr": 1, "ao": 0, "bm": 0, "ddd": 0
    }
    assert set(layer["ks"]) == {"a", "p", "s", "r", "o"}
    assert report.frames == FRAMES and report.duration == pytest.approx(2.0)


def test_groups_styles_and_transforms(exported):
    _, doc, _ = exported["default"]
    drawing = drawing_at(0, FRAMES)
    by_name = {s.name: s for s in drawing.shapes}
    for part, sub in _items(doc):
        for group in (part, sub):
            assert group["ty"] == "gr" and group["it"][-1]["ty"] == "tr"
            assert set(group["it"][-1]) == {"ty", "a", "p", "s", "r", "o"}
        shape = by_name[sub["nm"]]
        kinds = [item["ty"] for item in sub["it"]]
        expected = ["sh"] + (["st"] if shape.stroke else []) + (["fl"] if shape.fill else []) + ["tr"]
        assert kinds == expected, sub["nm"]
        for item in sub["it"]:
            if item["ty"] == "fl":
                assert set(item) == {"ty", "c", "o", "r"} and item["r"] == 1
                assert item["c"]["k"] == [round(int(shape.fill[i : i + 2], 16) / 255, 3) for i in (1, 3, 5)] + [1]
            if item["ty"] == "st":
                assert set(item) == {"ty", "c", "o", "w", "lc", "lj", "ml"}
                assert (item["lc"], item["lj"]) == (2, 2)
                assert item["w"]["k"] == pytest.approx(shape.stroke_width, abs=0.005)


def test_paint_order_is_reversed(exported):
    """Lottie draws earlier items on top: groups and shapes come in reverse painting order."""
    _, doc, _ = exported["default"]
    drawing = drawing_at(0, FRAMES)
    assert [g["nm"] for g in doc["layers"][0]["shapes"]] == list(reversed(drawing.parts))
    assert [sub["nm"] for _, sub in _items(doc)] == [s.name for s in reversed(drawing.shapes)]


def test_keyframes_easing_and_constant_vertex_counts(exported):
    for _, doc, _ in exported.values():
        for name, sh in _paths(doc):
            prop = sh["ks"]
            if not prop["a"]:
                continue
            keys = prop["k"]
            assert keys[0]["t"] == 0 and keys[-1]["t"] == FRAMES - 1
            assert [k["t"] for k in keys] == sorted({k["t"] for k in keys})
            for k in keys[:-1]:
                assert set(k["o"]) == set(k["i"]) == {"x", "y"}, name
                assert 0 <= k["o"]["x"] <= 1 and 0 <= k["i"]["x"] <= 1, name  # time stays in the span
                assert "h" not in k
            assert set(keys[-1]) == {"t", "s"}
            counts = {len(k["s"][0][field]) for k in keys for field in "vio"}
            assert len(counts) == 1, f"{name}: vertex counts {counts}"
            assert {k["s"][0]["c"] for k in keys} == {keys[0]["s"][0]["c"]}


def test_spans_are_linear_or_eased(exported):
    """Linear where a line fits; an eased span somewhere in the default file (a mouth that opens
    and settles), each of the timing curves a plain number pair."""
    _, doc, _ = exported["default"]
    easings = {(k["o"]["x"], k["o"]["y"], k["i"]["x"], k["i"]["y"])
               for _, sh in _paths(doc) if sh["ks"]["a"] for k in sh["ks"]["k"][:-1]}
    assert (0, 0, 1, 1) in easings and len(easings) > 1
    assert all(isinstance(v, (int, float)) for e in easings for v in e)


def test_closed_contours_drop_the_repeated_vertex(exported):
    _, doc, _ = exported["tight"]
    drawing = drawing_at(0, FRAMES)
    by_name = {s.name: s for s in drawing.shapes}
    for name, sh in _paths(doc):
        prop = sh["ks"]
        bez = prop["k"][0]["s"][0] if prop["a"] else prop["k"]
        ops = by_name[name].path
        drawn = sum(op.op in (Op.MOVE_TO, Op.LINE_TO, Op.CURVE_TO) for op in ops)
        closed = ops[-1].op == Op.CLOSE_PATH
        assert bez["c"] is closed
        assert len(bez["v"]) == drawn - (1 if closed else 0)
        if closed and ops[-2].op == Op.CURVE_TO:
            c1, c2, _ = ops[-2].points
            assert np.allclose(_first_frame_points(doc, name, bez, "o", -1), c1, atol=TIGHT)
            assert np.allclose(_first_frame_points(doc, name, bez, "i", 0), c2, atol=TIGHT)


def test_tangents_are_relative_and_lines_have_none(exported):
    _, doc, _ = exported["tight"]
    drawing = drawing_at(0, FRAMES)
    hair = next(s for s in drawing.shapes if s.name == "hair-outline")
    assert all(op.op != Op.CURVE_TO for op in hair.path)
    (sh,) = [sh for name, sh in _paths(doc) if name == "hair-outline"]
    bez = sh["ks"]["k"][0]["s"][0] if sh["ks"]["a"] else sh["ks"]["k"]
    assert not np.any(bez["i"]) and not np.any(bez["o"])
    face = next(s for s in drawing.shapes if s.name == "face-contour")
    (sh,) = [sh for name, sh in _paths(doc) if name == "face-contour"]
    bez = sh["ks"]["k"][0]["s"][0]
    c1 = np.asarray(face.path[1].points[0])
    assert np.allclose(_first_frame_points(doc, "face-contour", bez, "o", 0), c1, atol=TIGHT)
    assert np.abs(bez["o"][0]).max() < 60  # an offset, not an absolute point


def test_geometry_stays_within_the_tolerance(exported, exact):
    for name, tol in (("default", DEFAULT_TOLERANCE), ("tight", TIGHT)):
        report, doc, _ = exported[name]
        worst = max(_deviation(exact[f], lottie_drawing(doc, f)) for f in range(FRAMES))
        assert worst <= tol + 1e-9
        # The planner measures against the drawings as held for export (float32: within 3e-5 px).
        assert report.max_error == pytest.approx(worst, abs=1e-4)


def test_keyframes_are_reduced(exported):
    report, doc, path = exported["default"]
    assert report.keyframes_total == FRAMES * sum(1 for _ in _items(doc))
    assert report.keyframes_kept == sum(len(_key_times(sub)) for _, sub in _items(doc))
    assert report.keyframes_kept < report.keyframes_total / 3
    assert report.bytes == path.stat().st_size
    tight = exported["tight"][0]
    assert tight.keyframes_kept > report.keyframes_kept and tight.bytes > report.bytes


def test_unchanging_paths_are_static(tmp_path):
    export_lottie(mouth_only(), tmp_path / "m.json")
    doc = json.loads((tmp_path / "m.json").read_text())
    animated = {name for name, sh in _paths(doc) if sh["ks"]["a"]}
    assert animated == {"mouth-inside", "teeth", "lower-lip"}  # teeth show as the mouth opens
    for name, sh in _paths(doc):
        if not sh["ks"]["a"]:
            assert set(sh["ks"]["k"]) == {"c", "v", "i", "o"}


def test_linear_motion_needs_two_keyframes(tmp_path):
    report = export_lottie(linear_slide(30), tmp_path / "t.json")
    doc = json.loads((tmp_path / "t.json").read_text())
    keys = {sub["nm"]: len(_key_times(sub)) for _, sub in _items(doc)}
    assert keys.pop("clothes") == 1  # the body stays
    assert set(keys.values()) == {2}
    assert report.keyframes_kept == 2 * len(keys) + 1 and report.max_error <= DEFAULT_TOLERANCE


def test_same_input_same_bytes(tmp_path):
    export_lottie(talking_animation(20), tmp_path / "a.json")
    export_lottie(talking_animation(20), tmp_path / "b.json")
    assert (tmp_path / "a.json").read_bytes() == (tmp_path / "b.json").read_bytes()


def _square(size: float, *, curve: bool = False) -> tuple[PathOp, ...]:
    middle = PathOp(Op.CURVE_TO, ((10, 10), (size, 10), (size, size))) if curve else PathOp(Op.LINE_TO, ((size, size),))
    return (PathOp(Op.MOVE_TO, ((10, 10),)), PathOp(Op.LINE_TO, ((size, 10),)), middle, PathOp(Op.LINE_TO, ((10, 10),)), PathOp(Op.CLOSE_PATH))


def _animation(drawings: list[Drawing]) -> Animation:
    return Animation(100, 100, 30, len(drawings), lambda: iter(drawings))


def test_topology_change_names_the_frame(tmp_path):
    shape = lambda path: Shape("p", "s", path, "#ff0000", None, 0.0)
    good = [Drawing(100, 100, (shape(_square(50 + k)),)) for k in range(5)]
    bad = good[:3] + [Drawing(100, 100, (shape(_square(60, curve=True)),))]
    with pytest.raises(TopologyError) as info:
        export_lottie(_animation(bad), tmp_path / "x.json")
    assert info.value.frame == 3
    assert not (tmp_path / "x.json").exists()


def test_style_change_and_bad_tolerance_are_refused(tmp_path):
    a = Drawing(100, 100, (Shape("p", "s", _square(50), "#ff0000", None, 0.0),))
    b = Drawing(100, 100, (Shape("p", "s", _square(60), "#00ff00", None, 0.0),))
    with pytest.raises(ExportError, match="colour"):
        export_lottie(_animation([a, b]), tmp_path / "x.json")
    with pytest.raises(ExportError, match="tolerance"):
        export_lottie(_animation([a]), tmp_path / "x.json", KeyframeOptions(tolerance=0))


# ---- rlottie ---------------------------------------------------------------------------


def _parts() -> list[str | None]:
    return [None, *drawing_at(0, FRAMES).parts]


@pytest.mark.parametrize("frame", CHECK_FRAMES)
def test_rlottie_matches_the_reference(exported, exact, frame):
    from players import only_part

    failing: dict = {}
    for name in ("tight", "default"):
        _, doc, _ = exported[name]
        truth = exact[frame] if name == "tight" else lottie_drawing(doc, frame)
        for part in _parts():
            player = rlottie_frame(only_part(doc, part), frame, 512, 512)
            shown = truth if part is None else truth.only(part)
            check_capture(failing, f"{name}/{part or 'all'}", player, shown, whole=part is None)
    assert not failing, f"frame {frame}: {failing}"
