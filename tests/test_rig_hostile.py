"""Hostile SVG rigs (#11): entities, scripts, links, foreign content, bombs and nonsense.

An SVG model is untrusted: it must load into one clear error line naming the
file, or into art from which nothing but geometry and paint reaches an output.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import toonvec
from toonvec.errors import ModelError

FACE = """
  <g id="Left_Eye"><ellipse id="Left_Eyeball" cx="315" cy="245" rx="30" ry="17" fill="#fff"/>
    <circle id="Left_Pupil" cx="315" cy="245" r="8" fill="#000"/></g>
  <g id="Right_Eye"><ellipse id="Right_Eyeball" cx="197" cy="245" rx="30" ry="17" fill="#fff"/>
    <circle id="Right_Pupil" cx="197" cy="245" r="8" fill="#000"/></g>
  <path id="Mouth" d="M 211 372 Q 256 390 301 372 Q 256 380 211 372 Z" fill="#b5544a"/>"""


def _svg(tmp_path: Path, body: str, head: str = "", name: str = "face.svg") -> Path:
    path = tmp_path / name
    path.write_text(f'{head}<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" '
                    f'viewBox="0 0 512 512">{body}</svg>', encoding="utf-8")
    return path


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "toonvec", *args], capture_output=True, text=True, timeout=120, check=False)


@pytest.mark.parametrize("head", [
    '<!DOCTYPE svg [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">]>',
    '<!DOCTYPE svg [<!ENTITY x SYSTEM "file:///etc/passwd">]>',
    '<!DOCTYPE svg [<!ENTITY % p SYSTEM "http://127.0.0.1:9/x.dtd"> %p;]>',
])
def test_entities_are_refused_in_one_line(tmp_path: Path, head: str) -> None:
    path = _svg(tmp_path, FACE + '<text id="t">&b;&x;</text>', head)
    with pytest.raises(ModelError, match="entities"):
        toonvec.load_model(path)
    out = tmp_path / "out.svg"
    result = _cli("draw", "--model", str(path), "-o", str(out))
    assert result.returncode == 5
    assert len(result.stderr.strip().splitlines()) == 1 and str(path) in result.stderr
    assert not out.exists()


def test_entities_are_refused_whatever_the_encoding(tmp_path: Path) -> None:
    """The byte search for '<!ENTITY' cannot see a UTF-16 file's declaration; the parsed DTD can."""
    path = tmp_path / "face.svg"
    text = ('<?xml version="1.0" encoding="UTF-16"?><!DOCTYPE svg [<!ENTITY x "aaaa">]>'
            f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 512 512">{FACE}<text>&x;</text></svg>')
    path.write_bytes(text.encode("utf-16"))
    with pytest.raises(ModelError, match="entities") as caught:
        toonvec.load_model(path)
    assert str(path) in str(caught.value)


def test_scripts_links_and_foreign_content_never_reach_an_output(tmp_path: Path) -> None:
    body = FACE.replace('<ellipse id="Left_Eyeball"', '<ellipse id="Left_Eyeball" onload="alert(1)"') + """
      <script>alert(2)</script>
      <foreignObject id="fo" width="10" height="10"><div xmlns="http://www.w3.org/1999/xhtml">alert(3)</div></foreignObject>
      <a xlink:href="javascript:alert(4)"><rect id="Nose" x="250" y="290" width="12" height="20" fill="#c96"
         onclick="alert(5)"/></a>
      <image id="img" xlink:href="http://127.0.0.1:9/x.png" width="5" height="5"/>
      <text id="words">alert(6)</text>
      <g id="blurred" filter="url(#blur)" style="mask:url(#m)"><path d="M0 0L9 9" stroke="#000"/></g>"""
    path = _svg(tmp_path, body)
    model = toonvec.load_model(path)
    said = " ".join(model.warnings)
    for element in ("<script>", "<foreignObject id='fo'>", "<image id='img'>", "<text id='words'>",
                    "<g id='blurred'>: its filter, mask is not drawn"):
        assert element in said, (element, said)
    assert "Nose" in {s.shape.name for s in model.artwork.shapes}  # the link's content is drawn, not the link
    svg = toonvec.draw_model(tmp_path / "out.svg", model=path).read_bytes()
    lottie = tmp_path / "out.json"
    from toonvec.contracts import Animation
    from toonvec.formats.lottie import export_lottie

    drawing = toonvec.draw_face(model)
    export_lottie(Animation(drawing.width, drawing.height, 30.0, 1, lambda: iter([drawing])), lottie)
    for data in (svg, lottie.read_bytes()):
        for bad in (b"alert", b"script", b"javascript", b"onload", b"onclick", b"foreignObject", b"href"):
            assert bad not in data, bad


def test_a_drawing_without_face_parts_names_what_was_looked_for(tmp_path: Path) -> None:
    path = _svg(tmp_path, '<g id="layer1"><circle cx="10" cy="10" r="5"/></g>')
    with pytest.raises(ModelError) as caught:
        toonvec.load_model(path)
    message = str(caught.value)
    assert "\n" not in message and str(path) in message
    for name in ("left-eye", "mouth", "Left Eye", "Left Blink", "Head"):
        assert name in message


def test_a_missing_part_is_warned_about_and_the_rest_animates(tmp_path: Path) -> None:
    model = toonvec.load_model(_svg(tmp_path, FACE))
    assert any("left-eyebrow" in w and "nose" in w for w in model.warnings), model.warnings
    assert {s.shape.part for s in model.artwork.shapes} == {"left-eye", "right-eye", "mouth"}


@pytest.mark.parametrize(("body", "expected"), [
    ("<g>" * 5 + "<path/>" * 20_001 + "</g>" * 5, "elements"),
    ('<path id="Mouth" d="M 1 2 L 3"/>', "lacks numbers"),
    ('<path id="Mouth" d="M 1 2 L 3 1e999"/>', "not finite"),
    ('<path id="Mouth" d="M 1 2 L 3 4 Z 5 6"/>', "numbers after Z"),  # once an endless loop (found by fuzzing)
    ('<g id="Mouth" transform="rotate(1 2)"><path d="M0 0L1 1"/></g>', "rotate"),
    ("<svg", "well-formed"),
    (FACE.replace('cx="315" cy="245" rx="30"', 'cx="1e9" cy="245" rx="30"'), "far outside the 512x512 canvas"),
    # found by hand (review of #11): each was a traceback, or a Lottie export's 'Out of range float values'
    (FACE + '<path id="arc" d="M10 10 A 1e-300 1e300 45 1 0 20 20"/>', "arc's radii are out of range"),
    (FACE + '<g transform="scale(1e300)"><path id="big" d="M1e10 1e10 L2e10 0"/></g>', "not finite|out of range"),
    (FACE + '<path id="far" d="M1e300 1e300 L-1e300 5 L 0 0 Z" fill="#f00"/>', "far lies far outside the 512x512 canvas"),
    ('<defs><linearGradient id="g" gradientTransform="scale(1e308)"><stop offset="0" stop-color="red"/>'
     '<stop offset="1" stop-color="blue"/></linearGradient></defs>' + FACE.replace('fill="#b5544a"', 'fill="url(#g)"'),
     "Mouth: its gradient's coordinates are out of range"),
    ('<defs><linearGradient id="g" gradientUnits="userSpaceOnUse" x1="-1e300" x2="1e300"><stop offset="0" '
     'stop-color="red"/><stop offset="1" stop-color="blue"/></linearGradient></defs>'
     + FACE.replace('fill="#b5544a"', 'fill="url(#g)"'), "Mouth: its gradient's coordinates are out of range"),
])
def test_malformed_and_oversized_files_are_one_line_model_errors(tmp_path: Path, body: str, expected: str) -> None:
    path = _svg(tmp_path, body)
    if body == "<svg":
        path.write_text("<svg", encoding="utf-8")
    with pytest.raises(ModelError, match=expected) as caught:
        toonvec.load_model(path)
    assert "\n" not in str(caught.value) and str(path) in str(caught.value)


def test_a_file_over_the_size_bound_is_refused_before_parsing(tmp_path: Path) -> None:
    path = _svg(tmp_path, FACE + "<!--" + "x" * 5_100_000 + "-->")
    with pytest.raises(ModelError, match="larger than"):
        toonvec.load_model(path)


def test_element_ids_that_are_part_names_stay_unique_in_the_output(tmp_path: Path) -> None:
    from lxml import etree

    body = FACE.replace('id="Mouth"', 'id="mouth"') + '<path id="head" d="M0 0L5 5" stroke="#000"/>' \
        '<path id="art" d="M0 0L5 5" stroke="#000"/><path id="mouth-shape" d="M1 1L5 5" stroke="#000"/>'
    out = toonvec.draw_model(tmp_path / "out.svg", model=_svg(tmp_path, body))
    ids = [e.get("id") for e in etree.parse(str(out)).iter() if e.get("id")]
    assert len(ids) == len(set(ids)), ids
