"""Write the test characters for artist's rigs (#11) into samples/rigs/, and the README's picture.

* ``inkscape-male.svg``: toonvec's own template (``toonvec draw --model male``) as
  Inkscape saves a redrawn copy: sodipodi and inkscape namespaces, paint in
  ``style=``, layers moved by group transforms (their paths moved back), the
  hair nested in a scaled group, the pupils redrawn as ``<circle>`` elements
  and the nose's bottom redrawn with a quadratic.
* ``animator-face.svg``: drawn from scratch with Adobe Character Animator's
  layer names (``Head``, ``Left Eyeball``, ``Left Pupil``, ``Left Blink``,
  ``Mouth`` with the visemes ``Neutral``, ``Ah``, ``Oh``, ``Ee``, ``M``), a
  ``Background`` that belongs to no part, ellipses, rects and a rotated brow.
* ``gradient-face.svg``: the same face painted with linear and radial gradients.
* ``illustrator-face.svg``: the same face as Illustrator exports it (an internal
  style sheet of classes, names only in escaped ids).
* ``rigs.png``: the Character Animator face as drawn, and deformed for a pose
  with the mouth open and the left eye shut (the blink layer and ``Ah`` shown).

Run: ``python samples/make_rigs.py``.
"""

from __future__ import annotations

import re
from pathlib import Path

HERE = Path(__file__).resolve().parent / "rigs"


def inkscape_template() -> str:
    """The male template, re-dialected the way Inkscape writes a drawing an artist saved."""
    from toonvec import load_model
    from toonvec.draw import draw_face
    from toonvec.draw.pens import transformed
    from toonvec.formats.svg import path_data
    from toonvec.geometry import Affine

    drawing = draw_face(load_model("male"))
    layers: dict[str, list[str]] = {}
    for k, shape in enumerate(drawing.shapes):
        shift = (7.0 + k % 3, -4.0 + k % 2)  # each layer is moved by a group transform
        scale = 2.0 if shape.part == "hair" else 1.0  # the hair sits in a scaled group
        undo = Affine(1 / scale, 0, 0, 1 / scale, -shift[0] / scale, -shift[1] / scale)
        style = [f"fill:{shape.fill or 'none'}"]
        if shape.stroke:
            style += [f"stroke:{shape.stroke}", f"stroke-width:{shape.stroke_width / scale:.4g}",
                      "stroke-linecap:round", "stroke-linejoin:round"]
        body = f'style="{";".join(style)}"'
        if shape.name.endswith("-pupil"):
            pts = [p for op in shape.path for p in op.points]
            cx = (min(p[0] for p in pts) + max(p[0] for p in pts)) / 2
            cy = (min(p[1] for p in pts) + max(p[1] for p in pts)) / 2
            r = (max(p[0] for p in pts) - min(p[0] for p in pts)) / 2
            x, y = undo.apply((cx, cy))
            element = f'<circle id="{shape.name}" cx="{x:.3f}" cy="{y:.3f}" r="{r / scale:.3f}" {body}/>'
        else:
            d = path_data(transformed(shape.path, undo), places=3)
            if shape.name == "nose-bottom":  # redrawn as one quadratic through the same ends
                nums = [float(v) for v in re.findall(r"-?\d+\.?\d*", d)]
                (x0, y0), (x1, y1) = nums[:2], nums[-2:]
                d = f"M {x0:.3f},{y0:.3f} Q {(x0 + x1) / 2:.3f},{max(y0, y1) + 5:.3f} {x1:.3f},{y1:.3f}"
            element = f'<path id="{shape.name}" inkscape:label="{shape.name}" d="{d}" {body}/>'
        transform = f"translate({shift[0]:g},{shift[1]:g})" + (f" scale({scale:g})" if scale != 1 else "")
        layers.setdefault(shape.part, []).append(f'<g transform="{transform}">{element}</g>')
    groups = "\n".join(f'  <g inkscape:groupmode="layer" inkscape:label="{part}" id="layer{i}">\n    '
                       + "\n    ".join(items) + "\n  </g>" for i, (part, items) in enumerate(layers.items()))
    return f"""<?xml version="1.0" encoding="UTF-8" standalone="no"?>
<svg xmlns="http://www.w3.org/2000/svg" xmlns:svg="http://www.w3.org/2000/svg"
   xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape"
   xmlns:sodipodi="http://sodipodi.sourceforge.net/DTD/sodipodi-0.dtd"
   width="{drawing.width}" height="{drawing.height}" viewBox="0 0 {drawing.width} {drawing.height}"
   version="1.1" id="svg1" inkscape:version="1.3 (0e150ed6c4, 2023-07-21)" sodipodi:docname="inkscape-male.svg">
  <sodipodi:namedview id="namedview1" pagecolor="#ffffff" inkscape:zoom="1.4"/>
  <defs id="defs1"/>
{groups}
</svg>
"""


def animator_face(*, gradients: bool = False) -> str:
    """A face drawn from scratch with Character Animator's names (gradients: the same in gradients)."""
    skin = "url(#skin)" if gradients else "#f1c27d"
    hair = "url(#hair)" if gradients else "#4a2c17"
    white = "url(#eyeball)" if gradients else "#ffffff"
    defs = """
  <defs>
    <radialGradient id="skin" cx="0.45" cy="0.4" r="0.7">
      <stop offset="0" stop-color="#ffe0bd"/><stop offset="1" stop-color="#d99a66"/>
    </radialGradient>
    <linearGradient id="hair" x1="0" y1="0" x2="0" y2="1">
      <stop offset="0" style="stop-color:#6b3e1f"/><stop offset="1" style="stop-color:#2b1608"/>
    </linearGradient>
    <radialGradient id="eyeball"><stop offset="0.6" stop-color="#ffffff"/><stop offset="1" stop-color="#dde4ee"/></radialGradient>
  </defs>""" if gradients else ""

    def eye(side: str, cx: float, sign: float) -> str:
        return f"""
    <g id="{side}_Eye" data-name="{side} Eye">
      <ellipse id="{side}_Eyeball" data-name="{side} Eyeball" cx="{cx}" cy="245" rx="30" ry="17" fill="{white}" stroke="#2b1d14" stroke-width="2.5"/>
      <circle id="{side}_Pupil" data-name="+{side} Pupil" cx="{cx + sign * 3}" cy="246" r="9" fill="#2d4f7c"/>
      <path id="{side}_Blink" data-name="{side} Blink" d="M {cx - 31} 246 Q {cx} 262 {cx + 31} 246" fill="none" stroke="#2b1d14" stroke-width="3" stroke-linecap="round"/>
    </g>"""

    return f"""<?xml version="1.0" encoding="UTF-8"?>
<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 512 512" width="512" height="512">{defs}
  <rect id="Background" x="0" y="0" width="512" height="512" fill="#dfeef7"/>
  <g id="Head">
    <path id="Hair" d="M 120 300 C 100 120 200 70 256 72 C 330 70 420 120 392 300 L 360 200 C 300 150 210 150 152 200 Z" fill="{hair}"/>
    <ellipse id="Left_Ear" data-name="Left Ear" cx="386" cy="290" rx="20" ry="32" fill="{skin}" stroke="#8a5a3a" stroke-width="3"/>
    <ellipse id="Right_Ear" data-name="Right Ear" cx="126" cy="290" rx="20" ry="32" fill="{skin}" stroke="#8a5a3a" stroke-width="3"/>
    <ellipse id="Face" cx="256" cy="280" rx="132" ry="160" fill="{skin}" stroke="#8a5a3a" stroke-width="3"/>
    <path id="Nose" d="M 256 270 Q 246 305 256 312 Q 266 314 270 306" fill="none" stroke="#8a5a3a" stroke-width="3" stroke-linecap="round" stroke-linejoin="round"/>
    <rect id="Left_Eyebrow" data-name="Left Eyebrow" x="282" y="200" width="66" height="10" rx="5" fill="#3b2412" transform="rotate(-6 315 205)"/>
    <rect id="Right_Eyebrow" data-name="Right Eyebrow" x="164" y="200" width="66" height="10" rx="5" fill="#3b2412" transform="rotate(6 197 205)"/>{eye("Left", 315, -1)}{eye("Right", 197, 1)}
    <g id="Mouth">
      <g id="Neutral"><path d="M 211 372 Q 256 390 301 372 Q 256 380 211 372 Z" fill="#b5544a" stroke="#7a2e26" stroke-width="2" stroke-linejoin="round"/></g>
      <g id="Ah">
        <ellipse cx="256" cy="378" rx="40" ry="26" fill="#4a1010" stroke="#7a2e26" stroke-width="2"/>
        <rect x="232" y="353" width="48" height="9" rx="3" fill="#fbfaf5"/>
      </g>
      <g id="Oh"><ellipse cx="256" cy="378" rx="20" ry="22" fill="#4a1010" stroke="#7a2e26" stroke-width="4"/></g>
      <g id="Ee"><path d="M 203 372 Q 256 398 309 372 Q 256 384 203 372 Z" fill="#4a1010" stroke="#7a2e26" stroke-width="2"/></g>
      <g id="M"><line x1="216" y1="374" x2="296" y2="374" stroke="#7a2e26" stroke-width="4" stroke-linecap="round"/></g>
    </g>
  </g>
</svg>
"""


def illustrator_face() -> str:
    """The Character Animator face as Illustrator's default export writes it: paint in an internal
    style sheet of ``.cls-N`` classes, layer names only in ids, escaped (``_x2B_`` for ``+``) and
    numbered when repeated (``Left_Eyeball_1_``)."""
    from lxml import etree

    root = etree.fromstring(animator_face().encode())
    paint = ("fill", "stroke", "stroke-width", "stroke-linecap", "stroke-linejoin")
    classes: dict[tuple, str] = {}
    for element in root.iter():
        decl = tuple((k, element.attrib.pop(k)) for k in paint if k in element.attrib)
        if decl:
            element.set("class", classes.setdefault(decl, f"cls-{len(classes) + 1}"))
        name = element.attrib.pop("data-name", None)
        if name:
            ident = name.replace("+", "_x2B_").replace(" ", "_")
            element.set("id", ident + ("_1_" if "Eyeball" in ident else ""))
    sheet = "".join(f".{c}{{{';'.join(f'{k}:{v}' for k, v in d)}}}" for d, c in classes.items())
    style = etree.Element("{http://www.w3.org/2000/svg}style")
    style.text = sheet
    defs = etree.Element("{http://www.w3.org/2000/svg}defs")
    defs.append(style)
    root.insert(0, defs)
    return etree.tostring(root, xml_declaration=True, encoding="UTF-8").decode()


def picture(path: Path) -> None:
    """The Character Animator face as drawn and for a pose (mouth open, left eye shut), side by side."""
    import cv2
    import numpy as np

    from toonvec import load_model
    from toonvec.contracts import Pose
    from toonvec.draw import draw_face
    from toonvec.formats.raster import render_bgr

    model = load_model(HERE / "animator-face.svg")
    p = dict(model.points)
    width = p["8.3"][0] - p["8.4"][0]
    for name in ("2.3", "8.2"):
        p[name] = (p[name][0], p[name][1] + 0.45 * width)
    middle = (p["3.1"][1] + p["3.3"][1]) / 2
    p["3.1"] = (p["3.1"][0], middle)
    p["3.3"] = (p["3.3"][0], middle)
    p["4.1"], p["4.3"] = (p["4.1"][0], p["4.1"][1] - 6), (p["4.3"][0], p["4.3"][1] - 8)
    before = render_bgr(draw_face(model, Pose(model.points), size=256))
    after = render_bgr(draw_face(model, Pose(p, roll=-6.0), size=256))
    cv2.imwrite(str(path), np.hstack([before, after]))


def main() -> None:
    HERE.mkdir(exist_ok=True)
    (HERE / "inkscape-male.svg").write_text(inkscape_template(), encoding="utf-8")
    (HERE / "animator-face.svg").write_text(animator_face(), encoding="utf-8")
    (HERE / "gradient-face.svg").write_text(animator_face(gradients=True), encoding="utf-8")
    (HERE / "illustrator-face.svg").write_text(illustrator_face(), encoding="utf-8")
    picture(HERE / "rigs.png")


if __name__ == "__main__":
    main()
