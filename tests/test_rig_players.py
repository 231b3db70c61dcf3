"""Artist's rigs (#11) in the real players: rlottie for Lottie, resvg for the per-frame SVG,
Chromium for the animated SVG and lottie-web, each held against the OpenCV reference raster.

The characters are animated with obama2s: frame 25 is inside the blink (the
Character Animator face shows its blink layers at frames 25-26 from the grey frames toonvec
decodes, 24-26 from OpenCV's colour ones), frame 32 has the mouth open
(its ``Ah`` shape), 45 is turned. Whole face and the moving parts are compared
by area and colour like the built-ins (tests/players.py; parts on exports at
0.02 px); for the Character
Animator face the swapped parts must also show exactly the shape the drawing
shows, which an ignored opacity would break.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from imaging import PLAYER_ZOOM, downsample, png_to_rgba
from players import (
    check_capture,
    only_part,
    png_file,
    rlottie_frame,
    run_browser,
    svg_only_part,
)

import toonvec
from toonvec.formats.lottie import export_lottie
from toonvec.formats.plan import KeyframeOptions
from toonvec.formats.svg import drawing_to_svg
from toonvec.formats.svg_anim import export_svg_anim
from toonvec.pipeline import animation_from_track

RIGS = Path(__file__).resolve().parent.parent / "samples" / "rigs"
#: A frame inside the blink, whichever decoding the landmarks ran on.
BLINK = 25
CHECK = (0, BLINK, 32, 45)
PARTS = ("face", "left-eye", "right-eye", "mouth", "left-eyebrow")
CHARACTERS = ("animator-face.svg", "inkscape-male.svg", "gradient-face.svg")
#: Parts are compared on exports this close to the drawings, as tests/test_players.py does.
TIGHT = KeyframeOptions(tolerance=0.02)


@pytest.fixture(scope="module")
def animations(obama_track):
    return {name: animation_from_track(obama_track, toonvec.load_model(RIGS / name)) for name in CHARACTERS}


def _cases(animations):
    for name, animation in animations.items():
        drawings = list(animation.frames())
        for frame in CHECK:
            yield name, frame, drawings[frame]


@pytest.mark.parametrize("name", CHARACTERS)
def test_rlottie_plays_the_rig_like_the_reference(animations, tmp_path: Path, name: str) -> None:
    animation = animations[name]
    export_lottie(animation, tmp_path / "rig.json")
    export_lottie(animation, tmp_path / "tight.json", TIGHT)
    document = json.loads((tmp_path / "rig.json").read_text())
    tight = json.loads((tmp_path / "tight.json").read_text())
    drawings = list(animation.frames())
    failing: dict = {}
    for frame in CHECK:
        shown = drawings[frame]
        check_capture(failing, f"{frame}", rlottie_frame(document, frame, shown.width, shown.height), shown, whole=True)
        for part in PARTS:
            capture = rlottie_frame(only_part(tight, part), frame, shown.width, shown.height)
            check_capture(failing, f"{frame}/{part}", capture, shown.only(part), whole=False)
    assert not _beyond_blink_edges(failing), sorted(failing.items())


@pytest.mark.parametrize("name", CHARACTERS)
def test_resvg_draws_every_frame_like_the_reference(animations, name: str) -> None:
    resvg_py = pytest.importorskip("resvg_py", reason="resvg-py is a test dependency (pip install -e .[test])")
    drawings = list(animations[name].frames())
    failing: dict = {}
    for frame in CHECK:
        shown = drawings[frame]
        for part in (None, *PARTS):
            drawing = shown if part is None else shown.only(part)
            png = resvg_py.svg_to_bytes(svg_string=drawing_to_svg(drawing).decode(),
                                        width=drawing.width * PLAYER_ZOOM, height=drawing.height * PLAYER_ZOOM)
            capture = downsample(png_to_rgba(bytes(png)), drawing.width, drawing.height)
            check_capture(failing, f"{frame}/{part}", capture, drawing, whole=part is None)
    assert not failing, sorted(failing.items())


def test_chromium_plays_the_rig_in_lottie_web_and_smil(animations, tmp_path: Path) -> None:
    """The swap layers (whole face, mouth, eye) and the gradients (whole face) in one browser session."""
    cases = {"swap": ("animator-face.svg", (None, "mouth", "left-eye")), "gradient": ("gradient-face.svg", (None,))}
    items, shown_by = {}, {}
    for case, (name, parts) in cases.items():
        animation = animations[name]
        export_lottie(animation, tmp_path / f"{case}.json", TIGHT)
        export_svg_anim(animation, tmp_path / f"{case}.svg", TIGHT)
        document = json.loads((tmp_path / f"{case}.json").read_text())
        svg = (tmp_path / f"{case}.svg").read_bytes()
        drawings = list(animation.frames())
        for part in parts:
            label = f"{case}_{part or 'whole'}"
            (tmp_path / f"{label}.json").write_text(json.dumps(only_part(document, part)))
            (tmp_path / f"{label}.svg").write_bytes(svg_only_part(svg, part))
            items[f"lottie-{label}"] = {"kind": "lottie", "file": str(tmp_path / f"{label}.json"), "frames": list(CHECK)}
            items[f"svg-{label}"] = {"kind": "svg", "file": str(tmp_path / f"{label}.svg"),
                                     "times": [f / animation.fps for f in CHECK]}
            for player in ("lottie", "svg"):
                shown_by[f"{player}-{label}"] = [d if part is None else d.only(part) for d in
                                                 (drawings[f] for f in CHECK)]
    run = run_browser(items, tmp_path / "out", 512, 512)
    assert run.errors == []
    failing: dict = {}
    for key, paths in run.captures.items():
        for frame, path, shown in zip(CHECK, paths, shown_by[key]):
            check_capture(failing, f"{key}/{frame}", png_file(path, shown.width, shown.height), shown,
                          whole=key.endswith("whole"))
    assert not failing, sorted(failing.items())


def _beyond_blink_edges(failing: dict) -> dict:
    """The failures left once an eye during the blink (frame BLINK) is held, as the built-ins' shut
    eyes are, to the reference's edges (every differing pixel within 1 px of them) instead of its
    area and its colours: a shut eye is all anti-aliased rim (rlottie at 2x: colours 0.65-0.78)."""
    def edges_only(key: str, value) -> bool:
        if not (key.startswith(f"{BLINK}/") and "eye" in key):
            return False
        return key.endswith("/colours") or (isinstance(value, tuple) and value[1] == "0 px off the edge")

    return {k: v for k, v in failing.items() if not edges_only(k, v)}
