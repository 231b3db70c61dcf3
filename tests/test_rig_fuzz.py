"""Property tests (#11): any SVG either loads as a rig that draws, or raises ModelError, nothing else.

Documents are generated from the pieces artists' files are made of: part names in ids, labels
and data-names, basic shapes and path data with every command (relative, implicit repeats,
arcs, broken numbers), transforms, paint and style sheets, nesting; and the same documents
with bytes flipped.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from toonvec.draw import draw_face
from toonvec.errors import ModelError
from toonvec.formats.svg import drawing_to_svg
from toonvec.model import load_model

NAMES = ["Head", "Face", "hair", "Left Eye", "Right Eye", "left-eye-white", "Left Pupil", "+Right Pupil",
         "Left Blink", "Right Blink", "Left Eyebrow", "right-eyebrow", "Nose", "Mouth", "upper-lip", "lower-lip",
         "mouth-inside", "teeth", "Neutral", "Ah", "Oh", "X", "Left_x2B_Ear", "Background", "art", "", "1&amp;"]
GOOD_NUMBER = st.integers(100, 420).map(str)
NUMBER = st.one_of(GOOD_NUMBER, GOOD_NUMBER, GOOD_NUMBER, GOOD_NUMBER, GOOD_NUMBER, GOOD_NUMBER,
                   st.floats(-1e3, 1e3, allow_nan=False).map(lambda v: f"{v:.3g}"),
                   st.sampled_from(["1e999", "-0", ".5.5", "1e", "NaN", "inf", "", "-5"]))
COMMANDS = st.sampled_from(list("MmLlHhVvCcSsQqTtAaZz"))
ARGS = {"M": 2, "L": 2, "H": 1, "V": 1, "C": 6, "S": 4, "Q": 4, "T": 2, "A": 7, "Z": 0}
TRANSFORMS = st.sampled_from(["", "", "", "", "", "", "translate(10,5)", "scale(2)", "rotate(30 256 256)", "matrix(1 0 0 1 3 4)",
                              "skewX(20)", "scale(0)", "rotate(1 2)", "translate(", "matrix(1e300 0 0 1e300 0 0)"])
PAINT = st.sampled_from(["", 'fill="#fc9"', 'fill="none" stroke="#000" stroke-width="3"', 'style="fill:red;opacity:.5"',
                         'fill="url(#g)"', 'fill="url(#missing)"', 'class="c1"', 'style="display:none"',
                         'fill="rgb(10%,20,300)"', 'stroke="bogus" stroke-width="-1"', 'filter="url(#f)"'])


@st.composite
def shapes(draw) -> str:
    kind = draw(st.sampled_from(["path", "rect", "circle", "ellipse", "line", "polyline", "polygon", "text", "use"]))
    name = draw(st.sampled_from(NAMES))
    ident = f' id="{name}"' if name and draw(st.booleans()) else f' data-name="{name}"' if name else ""
    nums = " ".join(draw(st.lists(NUMBER, min_size=0, max_size=12)))
    if kind == "path":
        parts = ["M 256 256"] if draw(st.booleans()) else []
        for _ in range(draw(st.integers(0, 6))):
            command = draw(COMMANDS)
            count = ARGS[command.upper()] * draw(st.sampled_from([1, 1, 1, 2])) if draw(st.integers(0, 5)) else \
                draw(st.integers(0, 7))
            parts.append(f"{command} {' '.join(draw(st.lists(NUMBER, min_size=count, max_size=count)))}")
        d = " ".join(parts)
        geometry = f'd="{d}"'
    elif kind in ("polyline", "polygon"):
        geometry = f'points="{nums}"'
    else:
        keys = {"rect": "x y width height rx", "circle": "cx cy r", "ellipse": "cx cy rx ry", "line": "x1 y1 x2 y2",
                "text": "x y", "use": "x y"}[kind].split()
        geometry = " ".join(f'{k}="{draw(NUMBER)}"' for k in keys)
    transform = draw(TRANSFORMS)
    transform = f' transform="{transform}"' if transform else ""
    return f"<{kind}{ident}{transform} {geometry} {draw(PAINT)}/>"


@st.composite
def documents(draw) -> bytes:
    def group(depth: int) -> str:
        items = []
        for _ in range(draw(st.integers(0, 5))):
            if depth < 3 and draw(st.booleans()):
                name = draw(st.sampled_from(NAMES))
                items.append(f'<g inkscape:label="{name}"{" id=" + chr(34) + name + chr(34) if draw(st.booleans()) else ""}'
                             f' transform="{draw(TRANSFORMS)}">{group(depth + 1)}</g>')
            else:
                items.append(draw(shapes()))
        return "".join(items)

    box = draw(st.sampled_from(['viewBox="0 0 512 512"'] * 6 + ['viewBox="0 0 0 0"', 'width="200" height="300"', "",
                                'viewBox="10 10 300 300"', 'viewBox="a b c d"']))
    defs = ('<defs><linearGradient id="g"><stop offset="0" stop-color="#fff"/><stop offset="1" stop-color="#000"/>'
            '</linearGradient><style>.c1{fill:#abc} g > path{fill:red}</style></defs>')
    text = (f'<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" '
            f'{box}>{defs if draw(st.booleans()) else ""}{group(0)}</svg>').encode()
    if draw(st.integers(0, 3)) == 0:
        data = bytearray(text)
        for _ in range(draw(st.integers(1, 4))):
            data[draw(st.integers(0, len(data) - 1))] = draw(st.integers(0, 255))
        text = bytes(data)
    return text


def _check(data: bytes, folder: Path) -> None:
    path = folder / "fuzz.svg"
    path.write_bytes(data)
    try:
        model = load_model(path)
    except ModelError as exc:
        assert str(path) in str(exc) and "\n" not in str(exc)
        event("a model error")
        return
    event("a rig")
    assert all(math.isfinite(v) for p in model.points.values() for v in p)
    drawing_to_svg(draw_face(model))  # a rig that loads also draws


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(documents())
def test_arbitrary_svg_is_a_rig_or_a_model_error(tmp_path: Path, data: bytes) -> None:
    _check(data, tmp_path)


SAMPLES = [(Path(__file__).resolve().parent.parent / "samples" / "rigs" / name).read_text()
           for name in ("animator-face.svg", "gradient-face.svg", "illustrator-face.svg", "inkscape-male.svg")]


@st.composite
def mutated_characters(draw) -> bytes:
    """A test character with numbers changed, names swapped and elements dropped: mostly still a face."""
    text = draw(st.sampled_from(SAMPLES))
    numbers = list(re.finditer(r"-?\d+(?:\.\d+)?", text))
    for match in sorted(draw(st.lists(st.sampled_from(numbers), max_size=8, unique_by=lambda m: m.start())),
                        key=lambda m: -m.start()):
        text = text[: match.start()] + draw(NUMBER) + text[match.end():]
    ids = list(re.finditer(r'(?:id|data-name|inkscape:label)="([^"]*)"', text))
    for match in sorted(draw(st.lists(st.sampled_from(ids), max_size=4, unique_by=lambda m: m.start())),
                        key=lambda m: -m.start()):
        text = text[: match.start(1)] + draw(st.sampled_from(NAMES)) + text[match.end(1):]
    elements = list(re.finditer(r"<(?:path|ellipse|circle|rect|line)\b[^>]*/>", text))
    for match in sorted(draw(st.lists(st.sampled_from(elements), max_size=3, unique_by=lambda m: m.start())),
                        key=lambda m: -m.start()):
        text = text[: match.start()] + text[match.end():]
    return text.encode()


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(mutated_characters())
def test_mutated_characters_are_rigs_or_model_errors(tmp_path: Path, data: bytes) -> None:
    _check(data, tmp_path)
