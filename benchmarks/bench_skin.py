"""Does the photo model's skin keep the lightness order of the photos? (issue #25; not a test)

    python benchmarks/bench_skin.py [--cache DIR] [--only a,b]

For each portrait of ``portrait_set.fetch``: the photo's skin is a robust sample of the lit
cheek in the original photo (both cheek discs, 0.2 eye distances across, under each eye and
halfway down to the nose, placed by toonvec's dlib points in the photo's pixels; pixels with a
clipped channel left out; the 75th percentile of CIELAB L*, so the shadowed side and the
shadows under the eyes weigh little); the cartoon's skin is the L* of the model's skin fill.
Printed: both per photo, their difference, and over the set the rank correlation (Spearman,
ties averaged) and the mean |dL*|.

The photo's raw L* is what the camera recorded, exposure and all: a brightly lit photo
(obama's teeth at L* 90) raises it, a dim one (biden's face) lowers it. So a second order is
printed beside it: ``VIEWER``, the lightness of skin as a person ranks it looking at the
photos (tiers set by looking, like the set's traits, never from the numbers), and the
Spearman of the cartoons' L* against it; and ``BLIND``, the scores of a viewer blind to the project.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import cv2
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import portrait_set

import toonvec
from toonvec.portrait.balance import lab
from toonvec.portrait.colours import colour_lab
from toonvec.portrait.photo import find_face

#: A person's ranking of the skin's lightness in the photos, looking at them (1 darkest): brown
#: skin; tanned, ruddy or mid-grey skin; pale skin. Set by looking at the photos only.
VIEWER = {"obama": 1, "brown-skin": 1,
          "biden": 2, "young-man": 2, "takeo": 2, "bald-older": 2, "bald-glasses": 2,
          "astronaut": 3, "grace-hopper": 3, "long-hair": 3, "bob": 3, "full-beard": 3, "blonde": 3,
          "einstein": 3, "child-girl": 3, "child-boy": 3, "beard-glasses": 3}
#: A second viewer, blind to the project (a fresh helper session shown only the 17 photos, numbered,
#: asked for each person's own skin tone discounting light and exposure, 1 darkest to 10 palest;
#: 2026-12-24). It saw three black-and-white photos and said so: they are left out of its Spearman.
BLIND = {"astronaut": 8, "grace-hopper": 9, "obama": 3, "biden": 9, "long-hair": 8, "bob": 7, "young-man": 6,
         "full-beard": 8, "blonde": 8, "bald-older": 6, "child-girl": 7, "child-boy": 8, "brown-skin": 4,
         "beard-glasses": 8}
#: The cheek discs' radius in eye distances; the percentile of L* taken; a clipped channel.
DISC, LIT, CLIPPED = 0.2, 75, 250


def photo_skin(path: Path) -> float:
    """L* of the lit cheek in the original photo (see the module's docstring)."""
    sitting = find_face(path)
    pts, unit = sitting.points, sitting.eye_distance
    mask = np.zeros(sitting.image.shape[:2], np.uint8)
    for outer, inner in (("3.8", "3.12"), ("3.7", "3.11")):
        cx = 0.6 * pts[outer][0] + 0.4 * pts[inner][0]
        cy = 0.45 * pts[outer][1] + 0.55 * pts["9.15"][1]
        cv2.circle(mask, (round(cx), round(cy)), max(1, round(DISC * unit)), 1, -1)
    pixels = sitting.image[mask > 0]
    pixels = pixels[pixels.max(axis=1) < CLIPPED]
    return float(np.percentile(lab(pixels)[:, 0], LIT))


def ranks(values: list[float]) -> np.ndarray:
    """Ranks from 1, ties given their average rank."""
    values = np.asarray(values, float)
    order = np.argsort(values, kind="stable")
    out = np.empty(len(values))
    out[order] = np.arange(1, len(values) + 1)
    for v in np.unique(values):
        tied = values == v
        out[tied] = out[tied].mean()
    return out


def spearman(a: list[float], b: list[float]) -> float:
    return float(np.corrcoef(ranks(a), ranks(b))[0, 1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cache", type=Path, default=portrait_set.DEFAULT_CACHE)
    parser.add_argument("--only", default="", help="comma-separated labels (default: the whole set)")
    args = parser.parse_args()
    wanted = [w for w in args.only.split(",") if w]
    portraits = [p for p in portrait_set.fetch(args.cache) if not wanted or p.label in wanted]
    print("| photo | viewer tier | photo L* (lit cheek) | cartoon skin | cartoon L* | dL* |")
    print("|---|---|---|---|---|---|")
    photo, cartoon, viewer = [], [], []
    for p in portraits:
        model, _ = toonvec.build_model(p.path)
        fill = model.style["skin"].fill
        seen, drawn = photo_skin(p.path), float(colour_lab(fill)[0])
        photo.append(seen)
        cartoon.append(drawn)
        viewer.append(VIEWER.get(p.label, 0))
        print(f"| {p.label} | {VIEWER.get(p.label, '?')} | {seen:.1f} | {fill} | {drawn:.1f} | {drawn - seen:+.1f} |")
    diff = np.abs(np.subtract(cartoon, photo))
    print(f"\nover {len(photo)} portraits: Spearman (cartoon L* vs photo L*) {spearman(cartoon, photo):.3f}; "
          f"mean |dL*| {diff.mean():.1f} (worst {diff.max():.1f}); "
          f"Spearman (cartoon L* vs the viewer's tiers) {spearman(cartoon, viewer):.3f}, "
          f"(photo L* vs the viewer's tiers) {spearman(photo, viewer):.3f}")
    blind = [(c, ph, BLIND[p.label]) for c, ph, p in zip(cartoon, photo, portraits) if p.label in BLIND]
    if len(blind) > 2:
        c, ph, b = (list(x) for x in zip(*blind))
        print(f"the blind viewer's scores ({len(b)} colour photos): Spearman cartoon L* {spearman(c, b):.3f}, "
              f"photo L* {spearman(ph, b):.3f}")
    dark = [c for c, v in zip(cartoon, viewer) if v == 1]
    others = [c for c, v in zip(cartoon, viewer) if v > 1]
    if dark and others:
        print(f"the viewer's darkest tier drawn at L* {max(dark):.1f} at most; the others at {min(others):.1f} at least "
              f"({sum(c <= max(dark) for c in others)} of {len(others)} others drawn as dark or darker)")


if __name__ == "__main__":
    main()
