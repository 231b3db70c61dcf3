"""The SVG writers serialise by themselves (the animated SVG streams, a shape at a time): what
they write must be what lxml's pretty printer writes for the same tree, with the plan's values,
and every string escaped (checked by parsing back with lxml, an independent reader)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from lxml import etree
from readers import path_ops
from synthetic import talking_animation

import toonvec
from toonvec.contracts import Animation
from toonvec.draw.face import draw_face
from toonvec.formats.plan import plan_keyframes, write_text_atomic
from toonvec.formats.svg import drawing_to_svg
from toonvec.formats.svg_anim import animated_svg, animated_svg_text, export_svg_anim
from toonvec.formats.tracks import contour_points, read_tracks
from toonvec.pipeline import animation_from_track

SVG = "{http://www.w3.org/2000/svg}"
RIGS = Path(__file__).resolve().parent.parent / "samples" / "rigs"
HOSTILE = 'a&b<c>d"e\'f\ng\rh\ti é 😀 ]]>'


def _as_lxml_writes_it(data: bytes) -> bytes:
    """``data`` parsed (indentation dropped) and written again by lxml's pretty printer."""
    parser = etree.XMLParser(resolve_entities=False, no_network=True, huge_tree=True, remove_blank_text=True)
    return etree.tostring(etree.fromstring(data, parser), xml_declaration=True, encoding="UTF-8", pretty_print=True)


@pytest.fixture(scope="module")
def rigged(obama_track):
    """obama2s drawn by rigs with gradients (gradient-face) and swapped layers (animator-face: opacity steps)."""
    return {name: animation_from_track(obama_track, toonvec.load_model(RIGS / name))
            for name in ("gradient-face.svg", "animator-face.svg")}


def _cases(rigged) -> dict[str, Animation]:
    return {"talking": talking_animation(40), **rigged}


def test_the_streamed_svg_is_what_lxml_writes_with_the_plans_values(rigged, tmp_path: Path) -> None:
    seen = {"gradient": 0, "fade": 0}
    for name, animation in _cases(rigged).items():
        export_svg_anim(animation, tmp_path / "a.svg")
        data = (tmp_path / "a.svg").read_bytes()
        assert data == _as_lxml_writes_it(data), name
        plan = plan_keyframes(read_tracks(animation))
        assert data == animated_svg(plan)  # the page inlines the same document
        root = etree.fromstring(data)
        paths = {p.get("id"): p for p in root.iter(f"{SVG}path")}
        assert list(paths) == [k.track.shape.name for k in plan.shapes]
        for keys in plan.shapes:
            path, shape = paths[keys.track.shape.name], keys.track.shape
            morph = path.find(f"{SVG}animate[@attributeName='d']")
            values = [path.get("d")] if morph is None else morph.get("values").split(";")[: len(keys.frames)]
            assert (morph is None) == keys.static and len(values) == len(keys.frames)
            for text, exact in zip(values, keys.values):
                layout, numbers = contour_points(path_ops(text))
                assert layout == keys.track.layout
                assert np.abs(numbers - exact).max() <= 0.5 * 10.0 ** -plan.places + 1e-9
            steps = keys.track.opacity_steps()
            fade = path.find(f"{SVG}animate[@attributeName='opacity']")
            assert (fade is not None) == (len(steps) > 1)
            if fade is not None:
                seen["fade"] += 1
                assert [float(v) for v in fade.get("values").split(";")[: len(steps)]] == pytest.approx(
                    [v for _, v in steps], abs=5e-4)
            if shape.fill_gradient is not None and shape.fill:
                server = root.find(f".//*[@id='{shape.name}-fill-gradient']")
                colours = [s.get("stop-color") for s in server.iter(f"{SVG}stop")]
                assert colours == [c for _, c, _ in shape.fill_gradient.stops]
                seen["gradient"] += 1
    assert seen["gradient"] and seen["fade"], seen  # the rigs paint gradients and swap layers


def test_the_static_svg_is_what_lxml_writes(rigged) -> None:
    for animation in _cases(rigged).values():
        for k, drawing in enumerate(animation.frames()):
            if k % 9 == 0:
                data = drawing_to_svg(drawing)
                assert data == _as_lxml_writes_it(data)


def _hostile(animation: Animation) -> Animation:
    """``animation`` with a title, a shape name and a label holding markup, quotes and line breaks."""
    def frames():
        for d in animation.frames():
            first = replace(d.shapes[0], name=HOSTILE, label=HOSTILE)
            yield replace(d, title=HOSTILE, shapes=(first, *d.shapes[1:]))
    return replace(animation, frames=frames, title=HOSTILE)


def test_every_string_is_escaped(tmp_path: Path) -> None:
    animation = _hostile(talking_animation(10))
    export_svg_anim(animation, tmp_path / "h.svg")
    for data in ((tmp_path / "h.svg").read_bytes(), drawing_to_svg(next(animation.frames()))):
        root = etree.fromstring(data)
        assert root.find(f"{SVG}title").text == f"toonvec: {HOSTILE}"
        first = next(root.iter(f"{SVG}path"))
        assert first.get("id") == HOSTILE and first.get("{http://www.inkscape.org/namespaces/inkscape}label") == HOSTILE
        assert data == _as_lxml_writes_it(data)


def test_a_string_xml_cannot_hold_is_refused_and_nothing_is_left(tmp_path: Path) -> None:
    drawing = draw_face(toonvec.load_model("male"))
    with pytest.raises(ValueError, match="XML compatible"):
        drawing_to_svg(replace(drawing, title="bell\x07"))
    plan = plan_keyframes(read_tracks(_hostile(talking_animation(5))))
    bad = replace(plan, tracks=replace(plan.tracks, title="form\x0cfeed"))
    with pytest.raises(ValueError, match="XML compatible"):
        write_text_atomic(tmp_path / "x.svg", animated_svg_text(bad))
    assert list(tmp_path.iterdir()) == []
