"""Extras: shapes beyond the 72 points, bound to the points they follow, in every frame and format.

A built-in wears glasses, a beard, a moustache, a goatee or stubble through a style key; a model
file lists its own extras (a photo model's traced hair). Each is checked where it must sit: on the
eyes, riding the upper lip, stretching with the chin, turning with the head, with the same path
operations in every frame; and through the Lottie and animated SVG writers into real players.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from players import MIN_IOU, agreement, only_part, rlottie_frame, schema_errors

from toonvec.contracts import Animation, Pose
from toonvec.draw import draw_face
from toonvec.draw.face import neutral_pose
from toonvec.errors import ModelError
from toonvec.formats.lottie import lottie_bytes
from toonvec.formats.plan import plan_keyframes
from toonvec.formats.raster import render_rgba
from toonvec.formats.tracks import read_tracks
from toonvec.model import load_model, model_from_dict, model_to_dict

WORN = {"glasses": (None, "#202020"), "beard": ("#3a2a1e", "#1e140c"), "moustache": ("#3a2a1e", "#1e140c")}


def _wearing(base: str = "male", parts=WORN):
    data = model_to_dict(load_model(base))
    for key, (fill, stroke) in parts.items():
        data["style"][key] = {"fill": fill, "stroke": stroke, "width": 3.0}
    return model_from_dict(data, source="test")


def _shape(drawing, name):
    return next(s for s in drawing.shapes if s.name == name)


def _vertices(shape) -> np.ndarray:
    return np.array([op.points[-1] for op in shape.path if op.points])


def _moved(model, **moves) -> Pose:
    pts = dict(model.points)
    for name, (dx, dy) in moves.items():
        pts[name.replace("_", ".")] = (pts[name.replace("_", ".")][0] + dx, pts[name.replace("_", ".")][1] + dy)
    return Pose(pts)


def test_a_style_key_dresses_a_builtin_and_nothing_else_changes():
    plain, worn = load_model("male"), _wearing()
    assert plain.extras == ()
    parts = draw_face(worn).parts
    for part in ("glasses", "beard", "moustache"):
        assert part in parts
    # paint order: the beard over the face and under the mouth; glasses and moustache on top
    assert parts.index("face") < parts.index("beard") < parts.index("mouth") < parts.index("glasses")
    plain_shapes = draw_face(plain).shapes
    assert tuple(s for s in draw_face(worn).shapes if s.part not in WORN) == plain_shapes


def test_glasses_sit_on_the_eyes_and_keep_still_when_the_mouth_opens():
    model = _wearing()
    lens = _vertices(_shape(draw_face(model), "glasses-right-lens"))
    (x8, y8), (x12, _) = model.points["3.8"], model.points["3.12"]
    assert lens[:, 0].min() < x8 and lens[:, 0].max() > x12  # round the whole eye
    assert lens[:, 1].min() < y8 < lens[:, 1].max()
    opened = draw_face(model, _moved(model, **{"2_3": (0, 30), "8_2": (0, 30), "2_1": (0, 20)}))
    assert np.allclose(_vertices(_shape(opened, "glasses-right-lens")), lens)


def test_the_moustache_rides_the_upper_lip_and_the_beard_stretches_with_the_chin():
    model = _wearing()
    neutral = draw_face(model)
    lifted = draw_face(model, _moved(model, **{"8_1": (0, -8), "8_3": (0, -8), "8_4": (0, -8)}))
    shift = _vertices(_shape(lifted, "moustache")) - _vertices(_shape(neutral, "moustache"))
    assert np.median(shift[:, 1]) < -4.0  # follows the lip up
    beard = _vertices(_shape(neutral, "beard"))
    dropped = _vertices(_shape(draw_face(model, _moved(model, **{"2_1": (0, 24), "8_2": (0, 24)})), "beard"))
    low = beard[:, 1] > np.percentile(beard[:, 1], 80)  # the chin's part of the beard
    assert np.mean(dropped[low, 1] - beard[low, 1]) > 12.0
    top = beard[:, 1] < np.percentile(beard[:, 1], 20)  # beside the ears: barely moves
    assert np.abs(dropped[top, 1] - beard[top, 1]).max() < 6.0


def test_extras_turn_with_the_head_with_the_same_operations_in_every_frame():
    model = _wearing()
    limit = model.parameters.max_turn
    drawings = [draw_face(model, neutral_pose(model, turn=t)) for t in (-limit, -0.4 * limit, 0.0, limit)]
    assert len({d.signature() for d in drawings}) == 1
    a, b = (_vertices(_shape(d, "glasses-left-lens")) for d in (drawings[2], drawings[3]))
    assert np.mean(b[:, 0] - a[:, 0]) < -0.3 * model.inter_ocular * 0.5  # moved with the turn


def _extra(**over):
    e = {"part": "glasses", "name": "glasses-x", "style": "glasses", "kind": "fill", "layer": "front",
         "follow": "eyes", "points": [[200, 230], [230, 220], [230, 250]]}
    return e | over


@pytest.mark.parametrize("change, message", [
    ({"style": "nope"}, "style has no 'nope'"),
    ({"part": "face", "name": "face-x"}, "cannot be an extra"),
    ({"part": "hair", "name": "hair-x"}, "cannot be an extra"),
    ({"name": "beard-x"}, "named after its part"),
    ({"points": [[1e6, 0], [1, 1], [2, 2]]}, "far outside"),
    ({"points": [[1, 1], [2, 2]]}, "at least 3 points"),
    ({"follow": "elbow"}, "follow"),
    ({"follow": "body"}, "'body' layer and the 'body' points go together"),
    ({"layer": "body"}, "'body' layer and the 'body' points go together"),
])
def test_bad_extras_are_refused_naming_the_field(change, message):
    data = model_to_dict(load_model("male"))
    data["style"]["glasses"] = {"fill": None, "stroke": "#000000", "width": 2.0}
    data["extras"] = [_extra(**change)]
    with pytest.raises(ModelError, match=message):
        model_from_dict(data, source="bad.json")


def test_the_shapes_of_one_part_go_together():
    data = model_to_dict(load_model("male"))
    data["style"]["glasses"] = {"fill": None, "stroke": "#000000", "width": 2.0}
    data["style"]["moustache"] = {"fill": "#000000", "stroke": "#000000", "width": 2.0}
    data["extras"] = [_extra(), _extra(part="moustache", name="moustache", style="moustache", follow="upper-lip"),
                      _extra(name="glasses-y")]
    with pytest.raises(ModelError, match="listed together"):
        model_from_dict(data, source="bad.json")
    data["extras"] = [data["extras"][0], data["extras"][2], data["extras"][1]]
    model = model_from_dict(data, source="ok.json")
    assert [e.name for e in model.extras] == ["glasses-x", "glasses-y", "moustache"]


def test_a_model_file_round_trips_its_extras():
    model = _wearing()
    again = model_from_dict(json.loads(json.dumps(model_to_dict(model))), source="again")
    assert again.extras == model.extras
    assert draw_face(again).shapes == draw_face(model).shapes


def _animation(model, frames: int = 30) -> Animation:
    limit = model.parameters.max_turn

    def pose(k: int) -> Pose:
        phase = k / (frames - 1)
        base = _moved(model, **{"2_1": (0, 18 * np.sin(np.pi * phase)), "8_2": (0, 18 * np.sin(np.pi * phase))})
        return Pose(base.points, turn=limit * np.sin(2 * np.pi * phase), roll=6.0 * np.sin(2 * np.pi * phase))

    def make():
        for k in range(frames):
            yield draw_face(model, pose(k), size=512)

    first = draw_face(model, pose(0), size=512)
    return Animation(first.width, first.height, 30.0, frames, make, title="worn")


def test_extras_play_in_rlottie_as_drawn():
    model = _wearing()
    animation = _animation(model)
    tracks = read_tracks(animation)
    doc = json.loads(lottie_bytes(plan_keyframes(tracks, 0.5, motion=True, easing=True)))
    tight = json.loads(lottie_bytes(plan_keyframes(tracks, 0.02, motion=True, easing=True)))
    assert schema_errors(doc) == []
    frames = list(animation.frames())
    for k in (0, 9, 17, 29):
        reference = render_rgba(frames[k])
        assert agreement(rlottie_frame(doc, k, 512, 512), reference) >= MIN_IOU, k
        for part in WORN:  # each worn part on its own (thin rims: as exported at 0.02 px)
            shown = rlottie_frame(only_part(tight, part), k, 512, 512)
            assert agreement(shown, render_rgba(frames[k].only(part))) >= MIN_IOU, (k, part)


def test_worn_parts_are_labelled_layers_an_svg_rig_drives(tmp_path):
    """``toonvec draw`` writes each extra's part as a layer; loaded back as a rig, the layers are
    recognised and follow the same points (the glasses turn with the eyes, not left behind)."""
    import subprocess
    import sys

    model_file, svg = tmp_path / "worn.json", tmp_path / "worn.svg"
    model_file.write_text(json.dumps(model_to_dict(_wearing())))
    done = subprocess.run([sys.executable, "-m", "toonvec", "draw", "--model", str(model_file), "-o", str(svg)],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    import re
    from collections import Counter

    ids = Counter(re.findall(r' id="([^"]+)"', svg.read_text()))
    assert [i for i, n in ids.items() if n > 1] == []  # the beard shape is not id'd like its layer
    rig = load_model(svg)
    assert rig.warnings == ()
    neutral, turned = draw_face(rig), draw_face(rig, neutral_pose(rig, turn=rig.parameters.max_turn))
    for part in WORN:
        assert part in neutral.parts
    lens = [np.array([op.points[-1] for s in d.shapes if s.part == "glasses" for op in s.path if op.points])
            for d in (neutral, turned)]
    eyes = [np.mean([d for s in dd.shapes if s.part == "left-eye" for op in s.path if op.points
                     for d in [op.points[-1]]], axis=0) for dd in (neutral, turned)]
    assert abs((lens[1].mean(0) - lens[0].mean(0))[0] - (eyes[1] - eyes[0])[0]) < 0.1 * rig.inter_ocular


def test_extras_play_in_chromium_as_drawn(tmp_path):
    """lottie-web and the animated SVG in headless Chromium, whole and part by part, at the players'
    bar (check_capture: filled area and colour) against the exact drawings, as test_players holds
    the built-ins (exported at 0.02 px so the parts' thin rims are the drawings')."""
    from players import check_capture, png_file, run_browser, svg_only_part

    from toonvec.formats.svg_anim import animated_svg

    animation = _animation(_wearing())
    tracks = read_tracks(animation)
    doc = json.loads(lottie_bytes(plan_keyframes(tracks, 0.02, motion=True, easing=True)))
    svg = animated_svg(plan_keyframes(tracks, 0.02))
    frames = list(animation.frames())
    checked = (0, 9, 17, 29)
    items = {}
    for part in (None, *WORN):
        label = part or "all"
        (tmp_path / f"{label}.json").write_text(json.dumps(only_part(doc, part)))
        (tmp_path / f"{label}.svg").write_bytes(svg_only_part(svg, part))
        items[f"lottie-{label}"] = {"kind": "lottie", "file": str(tmp_path / f"{label}.json"), "frames": list(checked)}
        items[f"svg-{label}"] = {"kind": "svg", "file": str(tmp_path / f"{label}.svg"), "times": [k / 30 for k in checked]}
    run = run_browser(items, tmp_path / "out", 512, 512)
    assert run.errors == []
    failing: dict = {}
    for player in ("lottie", "svg"):
        for part in (None, *WORN):
            for i, k in enumerate(checked):
                shown = frames[k] if part is None else frames[k].only(part)
                capture = png_file(run.captures[f"{player}-{part or 'all'}"][i], 512, 512)
                check_capture(failing, f"{player}/{part or 'all'}/{k}", capture, shown, whole=part is None)
    assert not failing, failing


SUITED = {"hat": ("#20304a", "#101828"), "shirt": ("#f2f4f7", "#9aa0a8"), "tie": ("#8a1c2a", "#4a0e16"),
          "collar": ("#f2f4f7", "#9aa0a8")}


def test_a_builtin_wears_a_hat_a_shirt_and_a_tie_by_style_keys():
    """The photo model's cut of a cap and of a shirt with its collar and tie, on a built-in: the hat
    over the hair above the brows, turning with the head; the shirt under its tie under its collar,
    over the clothes and under the face, level whatever the head does."""
    plain, worn = load_model("male"), _wearing(parts=SUITED)
    neutral = draw_face(worn)
    parts = neutral.parts
    assert parts.index("body") < parts.index("shirt") < parts.index("tie") < parts.index("collar") < parts.index("face")
    assert parts.index("hair") < parts.index("hat")
    brows = min(worn.points[n][1] for n in ("4.1", "4.2", "4.3", "4.4", "4.5", "4.6"))
    assert _vertices(_shape(neutral, "hat-crown"))[:, 1].max() < brows
    assert tuple(s for s in neutral.shapes if s.part not in SUITED) == draw_face(plain).shapes
    turned = draw_face(worn, neutral_pose(worn, turn=worn.parameters.max_turn))
    for name in ("shirt", "tie", "collar-left", "collar-right"):
        assert np.allclose(_vertices(_shape(turned, name)), _vertices(_shape(neutral, name))), name
    assert np.abs(_vertices(_shape(turned, "hat-crown")) - _vertices(_shape(neutral, "hat-crown"))).max() > 5.0
    no_tie = draw_face(_wearing(parts={k: v for k, v in SUITED.items() if k != "tie"}))
    assert "shirt" in no_tie.parts and "tie" not in no_tie.parts and "collar" in no_tie.parts
    assert "shirt" not in draw_face(_wearing(parts={"tie": SUITED["tie"]})).parts  # a tie is worn on a shirt


def test_the_hat_and_the_suit_play_in_rlottie_as_drawn():
    model = _wearing(parts=SUITED)
    animation = _animation(model)
    tight = json.loads(lottie_bytes(plan_keyframes(read_tracks(animation), 0.02, motion=True, easing=True)))
    assert schema_errors(tight) == []
    frames = list(animation.frames())
    for k in (0, 17, 29):
        assert agreement(rlottie_frame(tight, k, 512, 512), render_rgba(frames[k])) >= MIN_IOU, k
        for part in SUITED:
            shown = rlottie_frame(only_part(tight, part), k, 512, 512)
            assert agreement(shown, render_rgba(frames[k].only(part))) >= MIN_IOU, (k, part)


def test_a_model_wearing_its_own_tie_keeps_it_and_gets_no_second_suit():
    """A ``shirt`` key dresses a model in the whole suit only when it wears none of it: a model
    with its own tie (and the keys a photo model has) keeps that tie alone, loads, and round-trips."""
    data = model_to_dict(_wearing(parts=SUITED))
    data["extras"] = [_extra(part="tie", name="tie", style="tie", layer="body", follow="body",
                             points=[[250, 470], [262, 470], [256, 510]])]
    model = model_from_dict(data, source="own-tie.json")
    names = [e.name for e in model.extras]
    assert names.count("tie") == 1 and "shirt" not in names and "hat-crown" in names
    again = model_from_dict(model_to_dict(model), source="again.json")
    assert [e.name for e in again.extras] == names


def test_a_tapered_line_in_the_body_layer_stays_level_with_the_body():
    """The body's layer is drawn against the head's roll: a tapered ``line`` there (a seam) moves
    exactly as the built-in clothes do, not with the head."""
    data = model_to_dict(_wearing(parts=SUITED))
    data["extras"] = [_extra(part="shirt", name="shirt-seam", style="shirt", kind="line", layer="body",
                             follow="body", points=[[256, 470], [258, 490], [256, 510]])]
    model = model_from_dict(data, source="seam.json")
    neutral = draw_face(model)
    rolled = draw_face(model, Pose(dict(model.points), roll=10.0))
    before, after = _vertices(_shape(neutral, "clothes")), _vertices(_shape(rolled, "clothes"))
    fit = np.linalg.lstsq(np.c_[before, np.ones(len(before))], after, rcond=None)[0]  # the body's level map
    seam_before, seam_after = _vertices(_shape(neutral, "shirt-seam")), _vertices(_shape(rolled, "shirt-seam"))
    assert np.abs(seam_after - seam_before).max() > 1.0  # it did move (against the roll)
    assert np.allclose(np.c_[seam_before, np.ones(len(seam_before))] @ fit, seam_after, atol=1e-6)
