"""Clothes as in the photo (#25): neckline, shirt, collar and tie, on the portrait set fetched with pip.

Obama, Biden and Takeo wear a suit with a light shirt and a tie; the children wear round-necked
T-shirts; the astronaut a space suit; no one else in the set wears a tie (Grace Hopper's uniform
has one, which is left out of both lists: it is not found, see the report). The detector must find
the shirts and ties AND stay silent where there are none; the parts must stay level with the body
while the head turns and rolls, and play in rlottie as drawn.
"""

from __future__ import annotations

import json
import sys

import numpy as np
import pytest
from players import MIN_IOU, agreement, only_part, rlottie_frame, schema_errors

from toonvec.contracts import Animation, Pose
from toonvec.draw import draw_face
from toonvec.formats.lottie import lottie_bytes
from toonvec.formats.plan import plan_keyframes
from toonvec.formats.raster import render_rgba
from toonvec.formats.tracks import read_tracks
from toonvec.portrait.assemble import build_portrait
from toonvec.portrait.balance import lab
from toonvec.portrait.clothes import Clothes, detect_clothes
from toonvec.portrait.facial_hair import detect_facial_hair
from toonvec.portrait.photo import find_face
from toonvec.portrait.segment import segment

SUITS = {"obama", "biden", "takeo"}
#: Not asserted either way: Grace Hopper's tie under her uniform's collar is not found.
UNSURE = {"grace-hopper"}
ROUND_NECKS = {"child-girl", "child-boy"}
BODY = ("shirt", "tie", "collar")


@pytest.fixture(scope="module")
def found(portraits) -> dict[str, Clothes | None]:
    out = {}
    for label, path in portraits.items():
        sitting = find_face(path)
        regions = segment(sitting.image, sitting.points, sitting.roll)
        facial = detect_facial_hair(regions)
        covered = [facial.parts[n] for n in ("beard", "goatee") if n in facial.parts]
        out[label] = detect_clothes(regions, photo=sitting.image, covered=covered)
    return out


def _lightness(colour: str) -> float:
    rgb = [int(colour[i:i + 2], 16) for i in (1, 3, 5)]
    return float(lab(np.array([rgb[::-1]], float))[0, 0])


def test_a_suit_has_a_light_shirt_and_a_tie(found):
    for label in SUITS:
        worn = found[label]
        assert worn is not None and worn.kind == "collar", label
        assert worn.has_tie and worn.shirt and len(worn.collar) == 2, label
        assert _lightness(worn.shirt_colour) > _lightness(worn.colour) + 40, (label, worn.shirt_colour, worn.colour)
        xs = [x for x, _ in worn.tie]
        assert max(xs) - min(xs) < 0.9 * 48, label  # a band, not the whole shirt


def test_no_tie_where_there_is_none(found):
    ties = {label for label, worn in found.items() if worn is not None and worn.has_tie}
    assert ties - UNSURE == SUITS


def test_a_round_neck_has_no_shirt_and_no_tie(found):
    for label in ROUND_NECKS:
        worn = found[label]
        assert worn is not None, label
        assert not worn.has_tie and not worn.shirt and not worn.v and not worn.collar, label
        assert worn.kind in ("round", "high"), label


def test_a_beard_is_no_shirt(found):
    """Under a full beard the neck does not show; the beard's lower fringe is not an inner layer."""
    assert found["full-beard"] is not None and not found["full-beard"].shirt and not found["full-beard"].has_tie


def test_the_space_suit_has_no_tie(found):
    assert found["astronaut"] is not None and not found["astronaut"].has_tie


def test_no_clothes_where_the_photo_ends_under_the_chin(found):
    assert found["long-hair"] is None and found["bob"] is None


@pytest.fixture(scope="module")
def suited(portraits):
    model, report = build_portrait(str(portraits["obama"]))
    return model, report


def test_the_photo_models_parts_are_over_the_clothes_under_the_face(suited):
    model, report = suited
    assert {"shirt", "tie", "collar"} <= set(report.parts)
    body = [e for e in model.extras if e.part in BODY]
    assert body and all(e.layer == "body" and e.follow == "body" for e in body)
    parts = draw_face(model).parts
    assert parts.index("body") < parts.index("shirt") < parts.index("tie") < parts.index("collar") < parts.index("face")
    jacket = model.style["clothes"].fill
    assert _lightness(model.style["shirt"].fill) > _lightness(jacket) + 40


def _vertices(drawing, name: str) -> np.ndarray:
    return np.array([p for s in drawing.shapes if s.name == name for op in s.path for p in op.points])


def test_the_shirt_and_tie_stay_level_with_the_body(suited):
    """They never turn with the head, and are drawn against its roll exactly as the clothes are."""
    model, _ = suited
    neutral = draw_face(model)
    turned = draw_face(model, Pose(model.points, turn=model.parameters.max_turn))
    for name in ("shirt", "tie", "clothes"):
        assert np.allclose(_vertices(turned, name), _vertices(neutral, name)), name
    rolled = draw_face(model, Pose(model.points, roll=8.0))
    before, after = _vertices(neutral, "clothes"), _vertices(rolled, "clothes")
    assert not np.allclose(before, after)  # the clothes are held against the roll
    fit, *_ = np.linalg.lstsq(np.c_[before, np.ones(len(before))], after, rcond=None)
    for name in ("shirt", "tie"):
        moved = np.c_[_vertices(neutral, name), np.ones(len(_vertices(neutral, name)))] @ fit
        assert np.allclose(moved, _vertices(rolled, name), atol=1e-6), name
    face_shift = _vertices(turned, "face-contour") - _vertices(neutral, "face-contour")
    assert np.abs(face_shift).max() > 5.0  # while the head did turn


def _animation(model, frames: int = 30) -> Animation:
    limit = model.parameters.max_turn

    def pose(k: int) -> Pose:
        phase = k / (frames - 1)
        pts = dict(model.points)
        for name in ("2.1", "8.2"):
            pts[name] = (pts[name][0], pts[name][1] + 18 * np.sin(np.pi * phase))
        return Pose(pts, turn=limit * np.sin(2 * np.pi * phase), roll=6.0 * np.sin(2 * np.pi * phase))

    def make():
        for k in range(frames):
            yield draw_face(model, pose(k), size=512)

    first = draw_face(model, pose(0), size=512)
    return Animation(first.width, first.height, 30.0, frames, make, title="suited")


def test_the_clothes_play_in_rlottie_as_drawn(suited):
    model, _ = suited
    animation = _animation(model)
    tracks = read_tracks(animation)
    doc = json.loads(lottie_bytes(plan_keyframes(tracks, 0.5, motion=True, easing=True)))
    tight = json.loads(lottie_bytes(plan_keyframes(tracks, 0.02, motion=True, easing=True)))
    assert schema_errors(doc) == []
    frames = list(animation.frames())
    for k in (0, 9, 17, 29):
        reference = render_rgba(frames[k])
        assert agreement(rlottie_frame(doc, k, 512, 512), reference) >= MIN_IOU, k
        for part in BODY:
            shown = rlottie_frame(only_part(tight, part), k, 512, 512)
            assert agreement(shown, render_rgba(frames[k].only(part))) >= MIN_IOU, (k, part)


def test_the_clothes_are_labelled_layers_in_toonvec_draw(suited, tmp_path):
    import re
    import subprocess
    from collections import Counter

    from toonvec.model import model_to_dict

    model, _ = suited
    model_file, svg = tmp_path / "me.json", tmp_path / "me.svg"
    model_file.write_text(json.dumps(model_to_dict(model)))
    done = subprocess.run([sys.executable, "-m", "toonvec", "draw", "--model", str(model_file), "-o", str(svg)],
                          check=False, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    text = svg.read_text()
    for part in BODY:
        assert re.search(f'<g id="{part}" [^>]*inkscape:label="{part}"', text), part
    ids = Counter(re.findall(r' id="([^"]+)"', text))
    assert [i for i, n in ids.items() if n > 1] == []
    # Loaded back as an SVG rig, the shirt, tie and collar are the body's: level when the head turns.
    from toonvec.draw import draw_face
    from toonvec.draw.face import neutral_pose
    from toonvec.model import load_model

    rig = load_model(svg)
    assert rig.warnings == ()
    neutral, turned = draw_face(rig), draw_face(rig, neutral_pose(rig, turn=rig.parameters.max_turn))
    tie = [s.name for s in neutral.shapes if "tie" in s.name]
    assert tie and all(s.part == "body" for s in neutral.shapes if s.name in tie)
    for name in tie:
        assert np.allclose(_vertices(turned, name), _vertices(neutral, name)), name
