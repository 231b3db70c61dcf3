"""Independent readers of what the exporters write, for the tests.

They decode a Lottie document or an animated SVG the way the formats define
it (linear or eased keyframes, tangents relative to vertices, earlier Lottie items on
top, SMIL keyTimes) back into a :class:`Drawing`, without using the
exporters' code, so the tests can check that the numbers in a file mean the
geometry we claim, and render that geometry with the OpenCV reference.
"""

from __future__ import annotations

import itertools
import re

import numpy as np
from lxml import etree

from toonvec.contracts import Drawing, Op, PathOp, Shape
from toonvec.draw.pens import RecordingPen

SVG = "{http://www.w3.org/2000/svg}"


def _first(value) -> float:
    return float(value[0] if isinstance(value, list) else value)


def eased(key: dict, t: float) -> float:
    """The progress a keyframe's easing (``o`` and ``i``, a cubic Bezier timing curve from (0, 0)
    through (o.x, o.y) and (i.x, i.y) to (1, 1)) gives at time share ``t``: x(u) = t is solved
    for u as a polynomial's real root in 0..1 (numpy's companion-matrix roots), then y(u)."""
    x1, y1, x2, y2 = _first(key["o"]["x"]), _first(key["o"]["y"]), _first(key["i"]["x"]), _first(key["i"]["y"])
    if (x1, y1, x2, y2) == (0.0, 0.0, 1.0, 1.0) or t <= 0.0 or t >= 1.0:
        return t
    # x(u) = 3(1-u)^2 u x1 + 3(1-u) u^2 x2 + u^3, in powers of u.
    roots = np.roots([1 + 3 * x1 - 3 * x2, 3 * x2 - 6 * x1, 3 * x1, -t])
    u = min((r.real for r in roots if abs(r.imag) < 1e-9 and -1e-9 <= r.real <= 1 + 1e-9), key=lambda r: abs(r - t))
    return 3 * (1 - u) ** 2 * u * y1 + 3 * (1 - u) * u**2 * y2 + u**3


def _lerp_keyframes(prop: dict, frame: float):
    """A property's value at ``frame``: static, or eased between keyframes (last value held)."""
    if not prop["a"]:
        return prop["k"]
    keys = prop["k"]
    if frame <= keys[0]["t"]:
        return keys[0]["s"][0]
    for a, b in itertools.pairwise(keys):
        if a["t"] <= frame < b["t"]:
            t = eased(a, (frame - a["t"]) / (b["t"] - a["t"]))
            return {
                "c": a["s"][0]["c"],
                **{k: (1 - t) * np.asarray(a["s"][0][k], float) + t * np.asarray(b["s"][0][k], float) for k in "vio"},
            }
    return keys[-1]["s"][0]


def bezier_ops(bez: dict) -> list[PathOp]:
    """A Lottie Bezier as pen calls: M, one C per segment, the closing C, then Z."""
    v = np.asarray(bez["v"], float)
    i = np.asarray(bez["i"], float) + v
    o = np.asarray(bez["o"], float) + v
    ops = [PathOp(Op.MOVE_TO, (tuple(v[0]),))]
    for k in range(1, len(v)):
        ops.append(PathOp(Op.CURVE_TO, (tuple(o[k - 1]), tuple(i[k]), tuple(v[k]))))
    if bez["c"]:
        ops.append(PathOp(Op.CURVE_TO, (tuple(o[-1]), tuple(i[0]), tuple(v[0]))))
        ops.append(PathOp(Op.CLOSE_PATH))
    return ops


def _hex(colour: list[float]) -> str:
    return "#" + "".join(f"{round(c * 255):02x}" for c in colour[:3])


def _scalar_at(prop: dict, frame: float) -> float:
    """A one-dimensional property (such as rotation) at ``frame``, eased between keyframes."""
    if not prop["a"]:
        value = prop["k"]
        return float(value[0] if isinstance(value, list) else value)
    keys = prop["k"]
    first = lambda k: float(k["s"][0] if isinstance(k["s"], list) else k["s"])
    if frame <= keys[0]["t"]:
        return first(keys[0])
    for a, b in itertools.pairwise(keys):
        if a["t"] <= frame < b["t"]:
            t = eased(a, (frame - a["t"]) / (b["t"] - a["t"]))
            return (1 - t) * first(a) + t * first(b)
    return first(keys[-1])


def _values_at(prop: dict, frame: float) -> np.ndarray:
    """A property of one or more numbers (position, scale, rotation) at ``frame``, eased between keyframes
    (one easing for every number, as toonvec writes it)."""
    if not prop["a"]:
        return np.atleast_1d(np.asarray(prop["k"], float))
    keys = prop["k"]
    value = lambda k: np.atleast_1d(np.asarray(k["s"], float))
    if frame <= keys[0]["t"]:
        return value(keys[0])
    for a, b in itertools.pairwise(keys):
        if a["t"] <= frame < b["t"]:
            t = eased(a, (frame - a["t"]) / (b["t"] - a["t"]))
            return (1 - t) * value(a) + t * value(b)
    return value(keys[-1])


def group_transform(tr: dict, frame: float):
    """A group's ``tr`` at ``frame`` as a map of points: ``p' = position + R(rotation) S(scale) (p - anchor)``."""
    assert tr["ty"] == "tr"
    anchor, position = _values_at(tr["a"], frame)[:2], _values_at(tr["p"], frame)[:2]
    scale = _values_at(tr["s"], frame)[:2] / 100.0
    angle = np.radians(_values_at(tr["r"], frame)[0])
    c, s = np.cos(angle), np.sin(angle)

    def apply(point):
        x, y = (np.asarray(point, float) - anchor) * scale
        return (float(c * x - s * y + position[0]), float(s * x + c * y + position[1]))

    return apply


def _moved(ops: list[PathOp], apply) -> list[PathOp]:
    return [PathOp(op.op, tuple(apply(p) for p in op.points)) for op in ops]


def lottie_drawing(doc: dict, frame: float) -> Drawing:
    """What a Lottie document of toonvec's shape shows at ``frame``, bottom shape first.

    The layer turns about its anchor, which sits on its position: the head's roll about its pivot.
    A shape's group transform (its rigid motion) moves its paths.
    """
    shapes = []
    (layer_doc,) = doc["layers"]
    ks = layer_doc["ks"]
    anchor, position = ks["a"]["k"][:2], ks["p"]["k"][:2]
    assert anchor == position, (anchor, position)
    rotation = _scalar_at(ks["r"], frame)
    for layer in reversed(doc["layers"]):
        for part in reversed(layer["shapes"]):
            assert part["ty"] == "gr" and part["it"][-1]["ty"] == "tr"
            for sub in reversed(part["it"][:-1]):
                assert sub["ty"] == "gr" and sub["it"][-1]["ty"] == "tr"
                ops: list[PathOp] = []
                fill = stroke = None
                width = 0.0
                for item in sub["it"]:
                    if item["ty"] == "sh":
                        ops += bezier_ops(_lerp_keyframes(item["ks"], frame))
                    elif item["ty"] == "fl":
                        fill = _hex(item["c"]["k"])
                    elif item["ty"] == "st":
                        stroke, width = _hex(item["c"]["k"]), float(item["w"]["k"])
                ops = _moved(ops, group_transform(sub["it"][-1], frame))
                shapes.append(Shape(part["nm"], sub["nm"], tuple(ops), fill, stroke, width))
    return Drawing(doc["w"], doc["h"], tuple(shapes), "", rotation, (float(anchor[0]), float(anchor[1])))


_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def parse_path(d: str) -> list[tuple[str, list[float]]]:
    """SVG path data as (command, numbers) pairs (absolute M, L, C, Z only)."""
    out = []
    for m in re.finditer(r"([MLCZ])([^MLCZ]*)", d):
        out.append((m.group(1), [float(x) for x in _NUMBER.findall(m.group(2))]))
    return out


def path_ops(d: str) -> list[PathOp]:
    """SVG path data (absolute M, L, C, Z) as the pen calls it stands for."""
    pen = RecordingPen()
    calls = {"M": pen.move_to, "L": pen.line_to, "C": pen.curve_to, "Z": pen.close_path}
    for cmd, nums in parse_path(d):
        calls[cmd](*(tuple(nums[k : k + 2]) for k in range(0, len(nums), 2)))
    return list(pen.recording())


def _smil_value(path: etree._Element, time: float) -> str:
    """The ``d`` a linear SMIL player shows at ``time`` (seconds), or the base ``d``."""
    anim = path.find(f"{SVG}animate")
    if anim is None:
        return path.get("d")
    dur = float(anim.get("dur").rstrip("s"))
    local = (time % dur) / dur
    times = [float(t) for t in anim.get("keyTimes").split(";")]
    values = anim.get("values").split(";")
    for k in range(len(times) - 1):
        if times[k] <= local < times[k + 1]:
            a, b = parse_path(values[k]), parse_path(values[k + 1])
            t = (local - times[k]) / (times[k + 1] - times[k])
            parts = []
            for (ca, na), (cb, nb) in zip(a, b):
                assert ca == cb
                nums = (1 - t) * np.asarray(na) + t * np.asarray(nb)
                parts.append(ca + " ".join(repr(float(x)) for x in nums))
            return " ".join(parts)
    return values[-1]


def _rotation_at(head: etree._Element, time: float) -> tuple[float, tuple[float, float]]:
    """The head group's rotate(angle cx cy) at ``time``: its animateTransform, else its transform."""
    anim = head.find(f"{SVG}animateTransform")
    text = head.get("transform")
    if anim is None:
        if text is None:
            return 0.0, (0.0, 0.0)
        angle, cx, cy = (float(x) for x in _NUMBER.findall(text))
        return angle, (cx, cy)
    assert anim.get("type") == "rotate"
    dur = float(anim.get("dur").rstrip("s"))
    local = (time % dur) / dur
    times = [float(t) for t in anim.get("keyTimes").split(";")]
    values = [[float(x) for x in _NUMBER.findall(v)] for v in anim.get("values").split(";")]
    for k in range(len(times) - 1):
        if times[k] <= local < times[k + 1]:
            t = (local - times[k]) / (times[k + 1] - times[k])
            a, b = values[k], values[k + 1]
            assert a[1:] == b[1:]
            return (1 - t) * a[0] + t * b[0], (a[1], a[2])
    return values[-1][0], (values[-1][1], values[-1][2])


def svg_drawing(data: bytes, time: float) -> Drawing:
    """What an animated SVG of toonvec's shape shows at ``time`` seconds."""
    root = etree.fromstring(data, etree.XMLParser(resolve_entities=False, no_network=True))
    shapes = []
    (head,) = root.findall(f"{SVG}g")
    assert head.get("id") == "head"
    rotation, pivot = _rotation_at(head, time)
    for group in head.findall(f"{SVG}g"):
        for path in group.findall(f"{SVG}path"):
            fill = path.get("fill")
            stroke = path.get("stroke")
            shapes.append(
                Shape(
                    group.get("id"),
                    path.get("id"),
                    tuple(path_ops(_smil_value(path, time))),
                    None if fill == "none" else fill,
                    stroke,
                    float(path.get("stroke-width", 0)),
                )
            )
    return Drawing(int(root.get("width")), int(root.get("height")), tuple(shapes), "", rotation, pivot)
