"""lottie-web and the animated SVG in headless Chromium, in one browser session.

Every capture is rendered at 2x and averaged down, then compared with the
OpenCV reference raster of the same frame, by filled area (IoU >= 0.97) and
by colour. The file exported at 0.02 px is compared per part and for the
whole face with the exact drawings; the default one (0.5 px) for the whole
face with the geometry it encodes (read back by tests/readers.py; how far
that geometry is from the exact drawings is checked numerically in
test_lottie.py and test_svg_anim.py). The SVG is seeked in document
mode (pauseAnimations + setCurrentTime); inside ``<img>`` it cannot be
seeked, so two captures taken in real time must differ and each must show
one of the animation's frames.
"""

from __future__ import annotations

import json

import pytest
from players import (
    agreement,
    check_capture,
    class_agreement,
    only_part,
    palette_classes,
    png_file,
    run_browser,
    svg_only_part,
)
from readers import lottie_drawing, svg_drawing
from synthetic import CHECK_FRAMES, drawing_at, talking_animation

from toonvec.contracts import DEFAULT_TOLERANCE
from toonvec.formats.lottie import lottie_bytes
from toonvec.formats.plan import plan_keyframes
from toonvec.formats.raster import render_rgba
from toonvec.formats.svg_anim import animated_svg
from toonvec.formats.tracks import read_tracks

FRAMES = 60
FPS = 30
TOLERANCES = {"tight": 0.02, "default": DEFAULT_TOLERANCE}
IMG_WAITS_MS = (150, 1100)
#: Colour agreement of a real-time <img> capture with the nearest of every other frame.
IMG_MATCH = 0.9


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    """Export, then render everything in one Chromium run."""
    folder = tmp_path_factory.mktemp("players")
    tracks = read_tracks(talking_animation(FRAMES, fps=FPS))
    parts = [None, *drawing_at(0, FRAMES).parts]
    files, items = {}, {}
    for name, tol in TOLERANCES.items():
        # Each format as its exporter plans it: Lottie moves rigid shapes through transforms.
        doc = json.loads(lottie_bytes(plan_keyframes(tracks, tol, motion=True, easing=True)))
        svg = animated_svg(plan_keyframes(tracks, tol))
        files[name] = (doc, svg)
        for part in parts if name == "tight" else [None]:
            label = f"{name}-{part or 'all'}"
            (folder / f"{label}.json").write_text(json.dumps(only_part(doc, part)))
            (folder / f"{label}.svg").write_bytes(svg_only_part(svg, part))
            items[f"lottie-{label}"] = {"kind": "lottie", "file": str(folder / f"{label}.json"), "frames": list(CHECK_FRAMES)}
            items[f"svg-{label}"] = {"kind": "svg", "file": str(folder / f"{label}.svg"), "times": [f / FPS for f in CHECK_FRAMES]}
    items["img"] = {"kind": "img", "file": str(folder / "default-all.svg"), "waits": list(IMG_WAITS_MS)}
    run = run_browser(items, folder / "out", 512, 512)
    return run, files, parts


def test_no_page_errors_or_network(session):
    run, _, _ = session
    assert run.errors == []


def _truth(files, name: str, player: str, frame: int):
    if name == "tight":
        return drawing_at(frame, FRAMES)
    doc, svg = files[name]
    return lottie_drawing(doc, frame) if player == "lottie" else svg_drawing(svg, frame / FPS)


@pytest.mark.parametrize("player", ["lottie", "svg"])
@pytest.mark.parametrize("index", range(len(CHECK_FRAMES)), ids=[f"frame{f}" for f in CHECK_FRAMES])
def test_chromium_matches_the_reference(session, player, index):
    run, files, parts = session
    frame = CHECK_FRAMES[index]
    failing: dict = {}
    for name in TOLERANCES:
        truth = _truth(files, name, player, frame)
        for part in parts if name == "tight" else [None]:
            shown = truth if part is None else truth.only(part)
            capture = png_file(run.captures[f"{player}-{name}-{part or 'all'}"][index], 512, 512)
            check_capture(failing, f"{name}/{part or 'all'}", capture, shown, whole=part is None)
    assert not failing, f"{player} frame {frame}: {failing}"


def test_svg_plays_inside_img(session):
    """Captures land at arbitrary times between frames, so the match is looser than for seeks."""
    run, files, _ = session
    first, second = (png_file(p, 512, 512) for p in run.captures["img"])
    assert agreement(first, second) > 0.9  # the face, both times
    assert abs(first - second).max() > 0.5  # but not the same frame: it plays
    _, svg = files["default"]
    palette = drawing_at(0, FRAMES)
    references = [palette_classes(render_rgba(svg_drawing(svg, f / FPS)), palette) for f in range(0, FRAMES, 2)]
    for capture in (first, second):
        shown = palette_classes(capture, palette)
        assert max(class_agreement(shown, ref) for ref in references) >= IMG_MATCH
