"""An artist's SVG as the face (#11): the round trip, the rig's parts, and what the art does per frame.

The characters come from ``samples/make_rigs.py``; the round trip starts from
``toonvec draw --model male`` itself. Every check runs the real tracker's
obama2s track through the real transformer and compares the OpenCV
reference raster, or the drawings' geometry, frame by frame.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from imaging import iou

import toonvec
from toonvec.draw import baked, draw_face
from toonvec.formats.raster import render_rgba
from toonvec.pipeline import animation_from_track

RIGS = Path(__file__).resolve().parent.parent / "samples" / "rigs"
#: Frames of obama2s compared: the blink (23-27), the open mouth (about 32), turns and rolls around them.
FRAMES = (0, 8, 16, 20, 23, 24, 25, 26, 27, 30, 32, 36, 40, 44, 50, 56, 59)


def _mask(drawing) -> np.ndarray:
    return render_rgba(drawing)[..., 3] >= 0.5


def _ious(track, reference: str, rig: str | Path) -> list[float]:
    a = animation_from_track(track, toonvec.load_model(reference))
    b = animation_from_track(track, toonvec.load_model(rig))
    return [iou(_mask(da), _mask(db)) for k, (da, db) in enumerate(zip(a.frames(), b.frames())) if k in FRAMES]


def test_the_template_round_trip_matches_the_builtin_model(obama_track, tmp_path: Path) -> None:
    template = toonvec.draw_model(tmp_path / "male.svg", model="male")
    model = toonvec.load_model(template)
    assert model.warnings == ()
    builtin = toonvec.load_model("male")
    # The rig is measured on the art: eye corners, lids, pupils and mouth come back where they were drawn.
    for name in ("3.1", "3.3", "3.5", "3.7", "3.11", "3.2", "3.4", "3.6", "3.8", "3.12", "8.3", "8.4", "8.1", "8.2"):
        assert math.dist(model.points[name], builtin.points[name]) < 0.6, name
    assert model.parameters.eye_height == pytest.approx(builtin.parameters.eye_height, abs=0.5)
    assert model.parameters.mouth_width == pytest.approx(builtin.parameters.mouth_width, abs=0.5)
    ious = _ious(obama_track, "male", template)
    assert min(ious) >= 0.97, ious


def test_an_inkscape_redraw_of_the_template_animates_like_it(obama_track) -> None:
    ious = _ious(obama_track, "male", RIGS / "inkscape-male.svg")
    assert min(ious) >= 0.97, ious


def test_the_neutral_frame_is_the_art_as_drawn() -> None:
    model = toonvec.load_model(RIGS / "animator-face.svg")
    drawing = draw_face(model)
    for shape, rigged in zip(drawing.shapes, model.artwork.shapes):
        got = np.array([p for op in shape.path for p in op.points])
        assert np.allclose(got, rigged.neutral, atol=1e-6), shape.name


def _parts(drawing) -> dict[str, np.ndarray]:
    return {s.name: np.array([p for op in s.path for p in op.points]) for s in baked(drawing).shapes}


def test_character_animator_names_blink_and_visemes(obama_track) -> None:
    model = toonvec.load_model(RIGS / "animator-face.svg")
    assert {s.role for s in model.artwork.shapes if s.shape.part == "mouth"} >= {"viseme:neutral", "viseme:ah"}
    animation = animation_from_track(obama_track, model)
    drawings = list(animation.frames())
    opacity = {k: {s.name: s.opacity for s in d.shapes} for k, d in enumerate(drawings)}
    # The blink layer replaces the open eye during obama2s's blink (frames 23-27), and only then.
    for side in ("Left", "Right"):
        shut = [k for k in opacity if opacity[k][f"{side}_Blink"] == 1.0]
        assert shut and set(shut) <= set(range(22, 29)), (side, shut)
        assert all(opacity[k][f"{side}_Eyeball"] == 0.0 for k in shut)
        assert opacity[0][f"{side}_Blink"] == 0.0 and opacity[0][f"{side}_Eyeball"] == 1.0
    # One mouth shape at a time, the neutral one at rest and the open one when he opens his mouth.
    role_of = {s.shape.name: s.role for s in model.artwork.shapes}
    chosen = []
    for d in drawings:
        roles = {role_of[s.name] for s in d.shapes if s.part == "mouth" and s.opacity > 0}
        assert len(roles) == 1, roles
        chosen.append(roles.pop())
    assert "viseme:neutral" in chosen and "viseme:ah" in chosen, set(chosen)
    # Pupils and brows move with the clip; the background, in no part, stays put on the canvas.
    first, moved = _parts(drawings[0]), [_parts(d) for d in drawings]
    assert max(float(np.abs(m["Left_Pupil"] - first["Left_Pupil"]).max()) for m in moved) > 0.5
    assert max(float(np.abs(m["Left_Eyebrow"] - first["Left_Eyebrow"]).max()) for m in moved) > 0.5
    assert max(float(np.abs(m["Background"] - first["Background"]).max()) for m in moved) < 1e-6


def test_pupils_stay_inside_the_eye_white(obama_track) -> None:
    model = toonvec.load_model(RIGS / "animator-face.svg")
    for k, d in enumerate(animation_from_track(obama_track, model).frames()):
        if k not in FRAMES:
            continue
        white = replace(d, shapes=tuple(s for s in d.shapes if s.name == "Left_Eyeball"), rotation=0.0)
        pupil = replace(d, shapes=tuple(s for s in d.shapes if s.name == "Left_Pupil"), rotation=0.0)
        outside = _mask(pupil) & ~_mask(white)
        assert outside.sum() <= 4, (k, int(outside.sum()))


def test_gradients_are_placed_on_the_canvas_with_their_stops() -> None:
    model = toonvec.load_model(RIGS / "gradient-face.svg")
    shapes = {s.shape.name: s.shape for s in model.artwork.shapes}
    face, hair = shapes["Face"], shapes["Hair"]
    # Radial, in the face ellipse's bounding box (cx 0.45, cy 0.4, r 0.7 of 264 x 320 from (124, 120)).
    assert face.fill_gradient.kind == "radial"
    assert face.fill_gradient.start == pytest.approx((124 + 0.45 * 264, 120 + 0.4 * 320), abs=0.5)
    assert face.fill_gradient.end[0] - face.fill_gradient.start[0] == pytest.approx(0.7 * 264, abs=0.5)
    assert [c for _, c, _ in face.fill_gradient.stops] == ["#ffe0bd", "#d99a66"]
    assert face.fill == "#ecbd92"  # the plain colour is the gradient's mean, for a backend without gradients
    assert hair.fill_gradient.kind == "linear" and hair.fill_gradient.start[1] == pytest.approx(72, abs=0.5)
    # The raster paints them: the face is lighter at the gradient's centre than at its edge.
    rgba = render_rgba(draw_face(model))
    centre, edge = rgba[248, 243, :3], rgba[420, 256, :3]
    assert centre.mean() > edge.mean() + 0.1


def test_an_illustrator_export_reads_like_the_same_drawing() -> None:
    """Classes in an internal style sheet and names only in escaped, numbered ids: the same rig."""
    styled = toonvec.load_model(RIGS / "illustrator-face.svg")
    plain = toonvec.load_model(RIGS / "animator-face.svg")
    assert styled.points == plain.points
    for a, b in zip(styled.artwork.shapes, plain.artwork.shapes):
        assert (a.shape.part, a.role, a.shape.fill, a.shape.stroke, a.shape.stroke_width) == \
               (b.shape.part, b.role, b.shape.fill, b.shape.stroke, b.shape.stroke_width)


def test_the_svg_written_from_a_rig_opens_as_the_same_rig(tmp_path: Path) -> None:
    """Ids, labels and part layers survive: what toonvec writes can be edited and used again."""
    model = toonvec.load_model(RIGS / "animator-face.svg")
    again = toonvec.load_model(toonvec.draw_model(tmp_path / "again.svg", model=model))
    def summary(m):
        return [(s.shape.part, s.role, s.shape.name, s.shape.label) for s in m.artwork.shapes]

    assert summary(again) == summary(model)
    assert max(math.dist(model.points[n], again.points[n]) for n in model.points) < 0.02


def test_swap_layers_hidden_in_the_file_are_still_swapped_in(tmp_path: Path) -> None:
    """Artists keep blink layers and mouth shapes hidden (display:none, visibility); other hidden art stays out."""
    text = (RIGS / "animator-face.svg").read_text()
    text = text.replace('<g id="Ah">', '<g id="Ah" style="display:none">')
    text = text.replace('id="Left_Blink"', 'id="Left_Blink" visibility="hidden"')
    text = text.replace("</svg>", '<circle id="Sketch" cx="9" cy="9" r="5" style="display:none"/></svg>')
    (tmp_path / "hidden.svg").write_text(text)
    model = toonvec.load_model(tmp_path / "hidden.svg")
    shapes = {s.shape.name: s for s in model.artwork.shapes}
    assert "Sketch" not in shapes
    assert shapes["Left_Blink"].role == "blink" and shapes["Left_Blink"].shape.opacity == 1.0
    assert {s.role for s in model.artwork.shapes} >= {"viseme:ah", "blink"}


def test_visibility_is_inherited_from_groups(tmp_path: Path) -> None:
    """visibility:hidden on a layer hides its art (a child may show itself again); it was read on elements only."""
    text = (RIGS / "animator-face.svg").read_text().replace("</svg>", (
        '<g id="Sketches" visibility="hidden"><circle id="Sketch" cx="9" cy="9" r="5"/>'
        '<circle id="Shown" cx="20" cy="9" r="5" visibility="visible"/></g></svg>'))
    (tmp_path / "layers.svg").write_text(text)
    names = {s.shape.name for s in toonvec.load_model(tmp_path / "layers.svg").artwork.shapes}
    assert "Sketch" not in names and "Shown" in names


@pytest.mark.parametrize(("compact", "spaced"), [
    ("M0 0a5 5 0 1110 10", "M0 0 a 5 5 0 1 1 10 10"),
    ("M0 0A5 5 0 0120 0 5 5 0 11.5.5", "M0 0 A 5 5 0 0 1 20 0 A 5 5 0 1 1 .5 .5"),
])
def test_arc_flags_run_together_by_minifiers_are_read(compact: str, spaced: str) -> None:
    """svgo writes flags without separators; '1110' was read as one number (an error, or a wrong arc)."""
    from toonvec.draw.pens import RecordingPen
    from toonvec.geometry import Affine
    from toonvec.rig.pathdata import draw_path_data

    pens = RecordingPen(), RecordingPen()
    for d, pen in zip((compact, spaced), pens, strict=True):
        draw_path_data(d, pen, Affine())
    assert pens[0].recording() == pens[1].recording() and len(pens[0].recording()) > 2


def test_a_zero_length_gradient_paints_its_last_stop(tmp_path: Path) -> None:
    """SVG paints x1 = x2, y1 = y2 in the last stop's colour (browsers do); the raster painted the first."""
    text = (RIGS / "animator-face.svg").read_text().replace("</svg>", (
        '<defs><linearGradient id="flat" x1="0.5" x2="0.5"><stop offset="0" stop-color="#ff0000"/>'
        '<stop offset="1" stop-color="#0000ff"/></linearGradient></defs>'
        '<rect id="Badge" x="10" y="10" width="40" height="40" fill="url(#flat)"/></svg>'))
    (tmp_path / "flat.svg").write_text(text)
    model = toonvec.load_model(tmp_path / "flat.svg")
    badge = next(s.shape for s in model.artwork.shapes if s.shape.name == "Badge")
    assert badge.fill == "#0000ff" and {c for _, c, _ in badge.fill_gradient.stops} == {"#0000ff"}
    image = toonvec.draw_model(tmp_path / "flat.png", model=tmp_path / "flat.svg")
    from PIL import Image

    r, g, b, _ = Image.open(image).convert("RGBA").getpixel((30, 30))
    assert b > 200 and r < 50, (r, g, b)


@pytest.mark.parametrize(("declared", "fill", "warned"), [
    ({"fill": "#ff000080"}, "#ff0000", "alpha is not read"),  # was black, 'not understood'
    ({"fill": "#f008"}, "#ff0000", "alpha is not read"),
    ({"fill": "rgb(255 0 0 / 50%)"}, "#ff0000", "alpha is not read"),  # CSS 4's spaces: was black
    ({"fill": "rgba(255,0,0,0.5)"}, "#ff0000", "alpha is not read"),  # was opaque without a word
    ({"fill": "rgba(255, 0, 0, 1)"}, "#ff0000", ""),
    ({"color": "hsl(1, 2%, 3%)", "fill": "currentColor"}, "#000000", "color 'hsl"),  # was silent
])
def test_colours_editors_write_are_read_or_warned_about(declared: dict, fill: str, warned: str) -> None:
    from toonvec.rig.paint import Paint, inherited_paint

    paint = inherited_paint(Paint(), declared, {})
    assert paint.fill == fill
    assert (warned in " ".join(paint.problems)) if warned else paint.problems == ()


@pytest.mark.parametrize(("size", "box"), [
    ('width="135.4667mm" height="135.4667mm"', 'viewBox="0 0 5.12 5.12"'),  # Inkscape in mm, small units
    ('width="512" height="512"', 'viewBox="-100 0 1024 1024"'),  # a viewBox in other units, offset
    ('width="5.3333in" height="5.3333in"', ""),  # no viewBox: user units are px
])
def test_the_canvas_is_the_documents_size_as_a_browser_shows_it(tmp_path: Path, size: str, box: str) -> None:
    """A viewBox of a few units gave a 5x5 px model (its export kept 29 of 1740 keyframes); mm were px."""
    text = (RIGS / "animator-face.svg").read_text()
    head = text[text.index("<svg"): text.index(">", text.index("<svg")) + 1]
    inner = {'viewBox="0 0 5.12 5.12"': "scale(0.01)", 'viewBox="-100 0 1024 1024"': "translate(-100 0) scale(2 2)"}
    body = text[text.index(">", text.index("<svg")) + 1 : text.rindex("</svg>")]
    if box in inner:
        body = f'<g transform="{inner[box]}">{body}</g>'
    new_head = re.sub(r'\s(width|height|viewBox)="[^"]*"', "", head).replace("<svg", f"<svg {size} {box}")
    (tmp_path / "sized.svg").write_text(text.replace(head, new_head).replace(text[text.index(head) + len(head):
                                        text.rindex("</svg>")], body))
    sized, plain = toonvec.load_model(tmp_path / "sized.svg"), toonvec.load_model(RIGS / "animator-face.svg")
    assert (sized.width, sized.height) == (plain.width, plain.height) == (512, 512)
    for name, p in plain.points.items():
        assert math.dist(p, sized.points[name]) < 0.05, (name, p, sized.points[name])


def test_a_nested_svg_is_placed_in_its_viewport(tmp_path: Path) -> None:
    """Its x, y, width, height and viewBox were ignored, so its art was drawn at the origin, unscaled."""
    text = (RIGS / "animator-face.svg").read_text().replace("</svg>", (
        '<svg x="100" y="100" width="20" height="20" viewBox="0 0 10 10">'
        '<rect id="Badge" width="10" height="10" fill="#f00"/></svg></svg>'))
    (tmp_path / "nested.svg").write_text(text)
    model = toonvec.load_model(tmp_path / "nested.svg")
    badge = next(s.shape for s in model.artwork.shapes if s.shape.name == "Badge")
    points = [p for op in badge.path for p in op.points]
    assert min(points) == pytest.approx((100, 100)) and max(points) == pytest.approx((120, 120))


def test_a_bounding_box_gradient_turns_with_its_element(tmp_path: Path) -> None:
    """objectBoundingBox fractions are in the element's own space: a rect turned 90 degrees has its
    left-to-right gradient running top to bottom (it was taken on the canvas box, so it stayed level)."""
    text = (RIGS / "animator-face.svg").read_text().replace("</svg>", (
        '<defs><linearGradient id="across"><stop offset="0" stop-color="#ff0000"/>'
        '<stop offset="1" stop-color="#0000ff"/></linearGradient></defs>'
        '<rect id="Badge" x="0" y="0" width="40" height="20" fill="url(#across)" '
        'transform="translate(50 10) rotate(90)"/></svg>'))
    (tmp_path / "turned.svg").write_text(text)
    model = toonvec.load_model(tmp_path / "turned.svg")
    g = next(s.shape for s in model.artwork.shapes if s.shape.name == "Badge").fill_gradient
    assert g.start == pytest.approx((50, 10)) and g.end == pytest.approx((50, 50))


def _edge_angle(shape) -> float:
    """Degrees of a rectangle's top edge (its first two points), clockwise on screen."""
    (x0, y0), (x1, y1) = [p for op in shape.path for p in op.points][:2]
    return math.degrees(math.atan2(y1 - y0, x1 - x0))


def test_art_in_no_part_stays_level_and_art_in_head_rolls(obama_track, tmp_path: Path) -> None:
    """Unnamed art outside ``Head`` (a flag, a prop) keeps where and how it was drawn while the face
    rolls (the head never moves on the canvas, it turns and rolls about its pivot); loose art in
    ``Head`` is part of the head and rolls with it. In the drawings, and as rlottie plays the export."""
    from players import rlottie_frame

    from toonvec.formats.lottie import export_lottie

    text = (RIGS / "animator-face.svg").read_text()
    head_end = text.rindex("</g>")  # the band is drawn last in Head, over the hair
    text = text[:head_end] + '<rect id="Band" x="180" y="96" width="152" height="8" fill="#00ffff"/>' + text[head_end:]
    text = text.replace("</svg>", '<g id="Prop"><rect id="Flag" x="150" y="30" width="212" height="16" '
                        'fill="#ff00ff"/></g></svg>')
    (tmp_path / "prop.svg").write_text(text)
    model = toonvec.load_model(tmp_path / "prop.svg")
    assert model.warnings == ("Flag belongs to no face part and stays put",)
    animation = animation_from_track(obama_track, model)
    drawings = list(animation.frames())
    rolls = [d.rotation for d in drawings]
    assert max(map(abs, rolls)) > 3.0  # obama2s rolls about 3 to 5 degrees
    first = {s.name: s for s in baked(drawings[0]).shapes}
    for roll, d in zip(rolls, drawings):
        shapes = {s.name: s for s in baked(d).shapes}
        assert abs(_edge_angle(shapes["Flag"])) < 1e-9, roll
        assert np.allclose([p for op in shapes["Flag"].path for p in op.points],
                           [p for op in first["Flag"].path for p in op.points], atol=1e-9)
        assert abs(_edge_angle(shapes["Band"]) - roll) < 1.0, (roll, _edge_angle(shapes["Band"]))
    export_lottie(animation, tmp_path / "prop.json")
    document = json.loads((tmp_path / "prop.json").read_text())
    frame = int(np.argmax(np.abs(rolls)))
    image = rlottie_frame(document, frame, model.width, model.height)

    def top_edge(colour: tuple[float, float, float]) -> tuple[np.ndarray, np.ndarray]:
        """The top row of a colour's pixels at columns across it (10 px in from its ends)."""
        mask = (np.abs(image[..., :3] - colour).max(axis=2) < 0.1) & (image[..., 3] > 0.9)
        seen = np.flatnonzero(mask.any(axis=0))
        columns = np.arange(seen.min() + 10, seen.max() - 9, 8)
        return columns, np.array([np.flatnonzero(mask[:, x])[0] for x in columns])

    columns, flag = top_edge((1.0, 0.0, 1.0))
    assert columns[-1] - columns[0] > 180 and flag.max() - flag.min() <= 1, flag  # level across its width
    columns, band = top_edge((0.0, 1.0, 1.0))
    slope = math.degrees(math.atan2(band[-1] - band[0], columns[-1] - columns[0]))
    assert abs(slope - rolls[frame]) < 1.5, (slope, rolls[frame])
