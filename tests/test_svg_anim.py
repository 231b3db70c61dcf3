"""The animated SVG: SMIL markup FORMATS.md section 4 asks for, geometry, and static renderers.

Chromium playback (seeking, ``<img>``) is in test_players.py, in one browser
session with lottie-web.
"""

from __future__ import annotations

import json
import os

import numpy as np
import pytest
from lxml import etree
from players import MIN_IOU, agreement, png_to_rgba
from readers import parse_path, svg_drawing
from synthetic import drawing_at, linear_slide, mouth_only, talking_animation

from toonvec.contracts import DEFAULT_TOLERANCE
from toonvec.draw.drawing import baked
from toonvec.formats.lottie import lottie_bytes
from toonvec.formats.plan import plan_keyframes
from toonvec.formats.raster import render_rgba
from toonvec.formats.svg_anim import export_svg_anim
from toonvec.formats.tracks import contour_points, read_tracks

FRAMES = 60
SVG = "{http://www.w3.org/2000/svg}"


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    folder = tmp_path_factory.mktemp("svg")
    report = export_svg_anim(talking_animation(FRAMES), folder / "a.svg")
    data = (folder / "a.svg").read_bytes()
    # The plan both formats share before Lottie moves rigid shapes through transforms.
    plain = plan_keyframes(read_tracks(talking_animation(FRAMES)))
    return report, data, json.loads(lottie_bytes(plain))


def _root(data: bytes):
    return etree.fromstring(data, etree.XMLParser(resolve_entities=False, no_network=True))


def _paths(data: bytes):
    return _root(data).iter(f"{SVG}path")


def test_every_value_has_the_same_absolute_commands(exported):
    _, data, _ = exported
    animated = 0
    for path in _paths(data):
        anim = path.find(f"{SVG}animate")
        if anim is None:
            continue
        animated += 1
        values = anim.get("values").split(";")
        commands = {tuple(cmd for cmd, _ in parse_path(v)) for v in values}
        assert len(commands) == 1, path.get("id")
        (sequence,) = commands
        assert sequence[0] == "M" and set(sequence[1:]) <= {"C", "Z"}
        counts = {tuple(len(n) for _, n in parse_path(v)) for v in values}
        assert len(counts) == 1
        assert not any(c.islower() for v in values for c in v if c.isalpha())
    assert animated > 10


def test_timing_attributes(exported):
    report, data, _ = exported
    for path in _paths(data):
        anim = path.find(f"{SVG}animate")
        if anim is None:
            continue
        assert anim.get("attributeName") == "d"
        assert anim.get("calcMode") == "linear" and anim.get("repeatCount") == "indefinite"
        assert anim.get("dur") == "2s"
        times = [float(t) for t in anim.get("keyTimes").split(";")]
        values = anim.get("values").split(";")
        assert len(times) == len(values)
        assert times[0] == 0 and times[-1] == 1 and times == sorted(times)
        # the last kept frame is 59 of 60: its value is repeated at keyTime 1
        assert times[-2] == pytest.approx(59 / 60, abs=1e-6) and values[-1] == values[-2]
        assert path.get("d") == values[0]
    assert report.duration == 2.0 and report.frames == FRAMES


def test_same_keyframes_as_lottie(exported):
    _, data, doc = exported
    lottie_times = {}
    for part in doc["layers"][0]["shapes"]:
        for sub in part["it"][:-1]:
            ks = sub["it"][0]["ks"]
            lottie_times[sub["nm"]] = [k["t"] for k in ks["k"]] if ks["a"] else [0]
    for path in _paths(data):
        anim = path.find(f"{SVG}animate")
        frames = [0] if anim is None else [round(float(t) * FRAMES) for t in anim.get("keyTimes").split(";")][:-1]
        assert frames == lottie_times[path.get("id")]


def test_geometry_stays_within_the_tolerance(exported):
    report, data, _ = exported
    worst = 0.0
    for f in range(FRAMES):
        shown, exact = baked(svg_drawing(data, f / 30)), baked(drawing_at(f, FRAMES))
        for a, b in zip(shown.shapes, exact.shapes):
            assert a.name == b.name and (a.fill, a.stroke) == (b.fill, b.stroke)
            (la, pa), (lb, pb) = contour_points(a.path), contour_points(b.path)
            assert la == lb
            worst = max(worst, float(np.sqrt(((pa - pb) ** 2).sum(-1)).max()))
    assert worst <= DEFAULT_TOLERANCE
    assert report.max_error == pytest.approx(worst, abs=1e-4)  # keyTimes are written to 6 places


def test_groups_follow_painting_order(exported):
    _, data, _ = exported
    drawing = drawing_at(0, FRAMES)
    root = _root(data)
    (head,) = root.findall(f"{SVG}g")
    assert head.get("id") == "head"
    assert [g.get("id") for g in head.findall(f"{SVG}g")] == list(drawing.parts)
    assert [p.get("id") for p in root.iter(f"{SVG}path")] == [s.name for s in drawing.shapes]
    assert root.find(f"{SVG}script") is None and b"href" not in data


def test_unchanging_paths_have_no_animation(tmp_path):
    export_svg_anim(mouth_only(), tmp_path / "m.svg")
    animated = {p.get("id") for p in _paths((tmp_path / "m.svg").read_bytes()) if p.find(f"{SVG}animate") is not None}
    assert animated == {"mouth-inside", "teeth", "lower-lip"}  # teeth show as the mouth opens


def test_linear_motion_is_two_values_plus_the_repeat(tmp_path):
    export_svg_anim(linear_slide(30), tmp_path / "t.svg")
    paths = _paths((tmp_path / "t.svg").read_bytes())
    still = [p.get("id") for p in paths if p.find(f"{SVG}animate") is None]
    assert still == ["clothes"]  # the body stays
    for path in paths:
        anim = path.find(f"{SVG}animate")
        if anim is not None:
            assert anim.get("keyTimes") == f"0;{29 / 30:.6f}".rstrip("0") + ";1"


def test_same_input_same_bytes(tmp_path):
    export_svg_anim(talking_animation(20), tmp_path / "a.svg")
    export_svg_anim(talking_animation(20), tmp_path / "b.svg")
    assert (tmp_path / "a.svg").read_bytes() == (tmp_path / "b.svg").read_bytes()


def test_static_renderers_show_frame_zero(exported):
    """resvg ignores SMIL and draws the base ``d``: that must be frame 0."""
    try:
        import resvg_py
    except ImportError:
        if os.environ.get("CI"):
            pytest.fail("resvg-py is not installed")
        pytest.skip("resvg-py is not installed (pip install resvg-py)")
    import cv2

    _, data, _ = exported
    png = bytes(resvg_py.svg_to_bytes(svg_string=data.decode(), width=1024, height=1024))
    shown = cv2.resize(png_to_rgba(png), (512, 512), interpolation=cv2.INTER_AREA)
    assert agreement(shown, render_rgba(drawing_at(0, FRAMES))) >= MIN_IOU
