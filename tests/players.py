"""Real players for the exporter tests: rlottie, lottie-web and SMIL in headless Chromium.

Every comparison is one method: the player renders at ``SCALE`` times the
canvas, the result is averaged down with INTER_AREA, and its ink mask (alpha
>= 0.5) is held against the OpenCV reference raster of the same frame by IoU.
A missing player skips outside CI and fails in CI (``CI`` set), so a green CI
run means every player really ran.

Chromium is driven by ``tests/js/render.js`` (playwright-core, lottie-web
from ``tests/js/node_modules``; no network), one browser session per call.
"""

from __future__ import annotations

import copy
import json
import os
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import pytest
from imaging import ink_mask, iou, png_to_rgba

JS_DIR = Path(__file__).resolve().parent / "js"
NODE_MODULES = JS_DIR / "node_modules"
CHROMIUM = Path(os.environ.get("TOONVEC_CHROMIUM", "/usr/bin/chromium"))
LOTTIE_SCHEMA = NODE_MODULES / "@lottie-animation-community" / "lottie-specs" / "src" / "data" / "lottie.schema.json"
#: Players render at this multiple of the canvas before averaging down.
SCALE = 2
#: A part is thin when a 3x3 erosion keeps less than this share of its ink (strokes of
#: 2-3 px, a shut eye). One pixel more or less along its edges moves its IoU by
#: several percent: measured at 2x, a shut eye in rlottie reaches IoU 0.876 (0.98 at 8x,
#: same geometry) and the real clip's nose in Chromium 0.965 (0.982 at 3x). A thin part
#: passes instead when no pixel differs farther than 1 px from the reference's edge
#: (a frame off by 2 of 60 leaves ~60-100 such pixels) and its IoU is at least THIN_FLOOR.
THIN_CORE = 0.5
THIN_FLOOR = 0.8
#: A small part, whose 1-px rim is over 30 % of its pixels (core under EDGE_CORE of them), is
#: held to its edges the same way (at THIN_FLOOR): its IoU is mostly the rim's anti-aliasing.
#: A rig's closed mouth (500 px, core 0.57) moves between IoU 0.955 and 0.975 in resvg with a
#: tenth of a pixel of landmark change, every differing pixel within 1 px of the edge; an open
#: one (3,500 px, core 0.92) is held to MIN_IOU.
EDGE_CORE = 0.7
#: Colour agreement of a thin part: its pixels are nearly all anti-aliased edge
#: (a shut eye in rlottie at 2x: 0.73-0.78, measured).
THIN_COLOURS = 0.7
#: The agreement every player must reach with the reference raster.
MIN_IOU = 0.97
#: Colour agreement inside one part: anti-aliased edges of 2-3 px strokes snap to the
#: wrong palette entry more often than they cross the alpha threshold, so this sits
#: below MIN_IOU (a paint-order mistake inside an eye drops it to ~0.2, measured).
MIN_PART_COLOURS = 0.85
#: Longest a browser session may take (it usually takes seconds).
BROWSER_TIMEOUT = 300


def missing(reason: str) -> None:
    """Skip outside CI; fail in CI, where every player must be installed."""
    if os.environ.get("CI"):
        pytest.fail(f"{reason} (CI must install every player: see tests/js/package.json)")
    pytest.skip(reason)


def require_rlottie():
    try:
        import rlottie_python
    except ImportError:
        missing("rlottie-python is not installed (pip install rlottie-python)")
    return rlottie_python


def require_chromium() -> None:
    if shutil.which("node") is None:
        missing("node is not installed (apt-get install nodejs npm)")
    if not CHROMIUM.exists():
        missing(f"{CHROMIUM} is missing (apt-get install chromium)")
    for package in ("playwright-core", "lottie-web"):
        if not (NODE_MODULES / package).is_dir():
            missing(f"tests/js/node_modules/{package} is missing (run 'npm ci' in tests/js)")


def lottie_schema() -> dict:
    if not LOTTIE_SCHEMA.is_file():
        missing(f"{LOTTIE_SCHEMA} is missing (run 'npm ci' in tests/js)")
    return json.loads(LOTTIE_SCHEMA.read_text(encoding="utf-8"))


def schema_errors(document: dict) -> list[str]:
    """Errors of a Lottie document against the lottie-spec 1.0 JSON schema."""
    import jsonschema

    validator = jsonschema.Draft202012Validator(lottie_schema())
    out = []
    for error in validator.iter_errors(document):
        best = jsonschema.exceptions.best_match([error])
        out.append(f"{'/'.join(map(str, best.absolute_path))}: {best.message[:300]}")
    return out


def only_part(document: dict, part: str | None) -> dict:
    """The Lottie document with just one part's group (None: all of it)."""
    if part is None:
        return document
    doc = copy.deepcopy(document)
    for layer in doc["layers"]:
        layer["shapes"] = [g for g in layer["shapes"] if g.get("nm") == part]
    return doc


def svg_only_part(data: bytes, part: str | None) -> bytes:
    """The SVG with just one part's group (None: all of it)."""
    if part is None:
        return data
    from lxml import etree

    root = etree.fromstring(data, etree.XMLParser(resolve_entities=False, no_network=True))
    head = root.find("{http://www.w3.org/2000/svg}g[@id='head']")
    for group in head.findall("{http://www.w3.org/2000/svg}g"):
        if group.get("id") != part:
            head.remove(group)
    return etree.tostring(root, xml_declaration=True, encoding="UTF-8")


def downscale(rgba: np.ndarray, width: int, height: int) -> np.ndarray:
    """Average a player's SCALE-times rendering down to the canvas size."""
    if rgba.shape[:2] == (height, width):
        return rgba
    return cv2.resize(rgba, (width, height), interpolation=cv2.INTER_AREA)


def rlottie_frame(document: dict, frame: int, width: int, height: int, scale: int = SCALE) -> np.ndarray:
    """rlottie's rendering of ``frame``, as float RGBA at the canvas size."""
    rlottie = require_rlottie()
    anim = rlottie.LottieAnimation.from_data(json.dumps(document))
    image = anim.render_pillow_frame(frame_num=frame, width=width * scale, height=height * scale)
    rgba = np.asarray(image.convert("RGBA"), dtype=np.float32) / 255.0
    return downscale(rgba, width, height)


def png_file(path: str | Path, width: int, height: int) -> np.ndarray:
    return downscale(png_to_rgba(Path(path).read_bytes()), width, height)


def agreement(player: np.ndarray, reference: np.ndarray) -> float:
    """IoU of the filled areas of a player's rendering and the reference raster."""
    return iou(ink_mask(player), ink_mask(reference))


@dataclass(frozen=True)
class BrowserRun:
    """PNGs written by one Chromium session, by item name, in capture order."""

    captures: dict[str, list[Path]]
    errors: list[str]


def run_browser(items: dict[str, dict], workdir: Path, width: int, height: int, scale: int = SCALE) -> BrowserRun:
    """Render every item (see tests/js/render.js) in one browser session."""
    require_chromium()
    workdir.mkdir(parents=True, exist_ok=True)
    job_items = []
    for name, item in items.items():
        job_items.append({**item, "out": str(workdir / name)})
    job = workdir / "job.json"
    job.write_text(json.dumps({"width": width, "height": height, "scale": scale, "items": job_items}))
    result = subprocess.run(
        ["node", str(JS_DIR / "render.js"), str(job)],
        cwd=JS_DIR,
        capture_output=True,
        text=True,
        timeout=BROWSER_TIMEOUT,
        check=False,
    )
    if result.returncode != 0:
        raise AssertionError(f"render.js failed ({result.returncode}):\n{result.stderr[-4000:]}")
    report = json.loads(result.stdout.strip().splitlines()[-1])
    written = {Path(p) for p in report["written"]}
    captures = {}
    for name, item in items.items():
        count = len(item.get("frames") or item.get("times") or item.get("waits"))
        files = [workdir / f"{name}_{k}.png" for k in range(count)]
        absent = [f for f in files if f not in written or not f.is_file()]
        assert not absent, f"render.js did not write {absent}"
        captures[name] = files
    return BrowserRun(captures, report["errors"])


def palette_classes(rgba: np.ndarray, drawing) -> np.ndarray:
    """Each pixel (composited on white) snapped to the nearest of white and the drawing's colours."""
    colours = sorted({c for s in drawing.shapes for c in (s.fill, s.stroke) if c})
    palette = np.array([[1.0, 1.0, 1.0]] + [[int(c[i : i + 2], 16) / 255 for i in (1, 3, 5)] for c in colours], np.float32)
    alpha = rgba[..., 3:4]
    rgb = (rgba[..., :3] * alpha + (1.0 - alpha)).reshape(-1, 3)
    dist = (rgb**2).sum(1)[:, None] - 2.0 * rgb @ palette.T + (palette**2).sum(1)[None]
    return dist.argmin(1).reshape(rgba.shape[:2])


def class_agreement(a: np.ndarray, b: np.ndarray) -> float:
    """Share of pixels inked in either class map that got the same colour in both."""
    inked = (a > 0) | (b > 0)
    return float((a == b)[inked].mean()) if inked.any() else 1.0


def colour_agreement(player: np.ndarray, reference: np.ndarray, drawing) -> float:
    """Share of inked pixels given the same colour, each pixel snapped to the drawing's palette.

    Alpha masks cannot see paint order inside a part (an iris under the eye
    white covers the same area); colours can.
    """
    return class_agreement(palette_classes(player, drawing), palette_classes(reference, drawing))


def edge_mismatch(player: np.ndarray, reference: np.ndarray) -> tuple[int, bool, bool]:
    """(pixels inked in one but not the other farther than 1 px from the reference's edge, thin?,
    small?: see THIN_CORE and EDGE_CORE)."""
    a = ink_mask(player)
    b = ink_mask(reference).astype(np.uint8)
    kernel = np.ones((3, 3), np.uint8)
    core = cv2.erode(b, kernel).astype(bool)
    band = cv2.dilate(b, kernel).astype(bool) & ~core
    thin = core.sum() < THIN_CORE * max(1, b.sum())
    small = core.sum() < EDGE_CORE * max(1, b.sum())
    return int(((a ^ b.astype(bool)) & ~band).sum()), bool(thin), bool(small)


def check_capture(failing: dict, label: str, capture: np.ndarray, shown, *, whole: bool) -> float:
    """Record in ``failing`` where a capture misses the reference raster of ``shown``; return the IoU."""
    from toonvec.formats.raster import render_rgba

    reference = render_rgba(shown)
    area = agreement(capture, reference)
    outside, thin, small = edge_mismatch(capture, reference)
    if area < MIN_IOU and not (small and outside == 0 and area >= THIN_FLOOR):
        failing[label] = (round(area, 4), f"{outside} px off the edge", "thin" if thin else "solid")
    colours = colour_agreement(capture, reference, shown)
    if colours < (MIN_IOU if whole else THIN_COLOURS if thin else MIN_PART_COLOURS):
        failing[f"{label}/colours"] = round(colours, 4)
    return area
