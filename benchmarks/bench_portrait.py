"""What ``toonvec model`` costs and how close it lands, on the public-domain portraits (not a test).

    python benchmarks/bench_portrait.py [--repeat N]

Per photo: the wall time of the whole build (best of ``--repeat``, default 3) against finding the
face alone (the tracker's search and landmarks, the part a clip's first frame also pays), as a
ratio; the worst distance, in eye distances, between a measured model point mapped back into the
photo and the tracker's own landmark; and the Lab distances of the model's skin and hair fills to
the photo's cheeks and crown. Needs ``pip install -e '.[test]'`` (scikit-image and matplotlib
ship two of the photos); the third is ../shared/data/portrait-obama.jpg when present.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "samples"))
from make_portraits import photos  # noqa: E402  (the README's photos, fetched the same way)

from toonvec.portrait import build_portrait  # noqa: E402
from toonvec.portrait.photo import find_face  # noqa: E402

MEASURED = ("3.8", "3.12", "3.7", "3.11", "4.2", "4.4", "4.6", "4.1", "4.3", "4.5", "9.3", "9.15",
            "8.3", "8.4", "8.1", "10.9", "10.10")


def best(repeat: int, work) -> tuple[float, object]:
    times, result = [], None
    for _ in range(repeat):
        started = time.perf_counter()
        result = work()
        times.append(time.perf_counter() - started)
    return min(times), result


def lab(bgr) -> np.ndarray:
    return cv2.cvtColor(np.uint8([[bgr]]), cv2.COLOR_BGR2LAB)[0, 0].astype(float) * (100 / 255, 1, 1)


def hex_bgr(colour: str) -> list[int]:
    return [int(colour[5:7], 16), int(colour[3:5], 16), int(colour[1:3], 16)]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    print("| photo | find face | whole build | ratio | points back on the landmarks (worst, IOD) | skin dLab | hair dLab | warnings |")
    print("|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for label, photo in photos(Path(tmp)):
            detect, sitting = best(args.repeat, lambda: find_face(str(photo)))
            whole, (model, report) = best(args.repeat, lambda: build_portrait(str(photo)))
            a = np.array(report.photo_to_canvas)
            back = {n: np.linalg.solve(a[:, :2], np.asarray(model.points[n]) - a[:, 2]) for n in MEASURED}
            worst = max(np.hypot(*(back[n] - sitting.points[n])) for n in MEASURED) / sitting.eye_distance
            image = cv2.imread(str(photo))
            r = max(2, round(0.08 * sitting.eye_distance))

            def patch(xy) -> np.ndarray:
                x, y = (round(v) for v in xy)
                return np.median(image[y - r:y + r, x - r:x + r].reshape(-1, 3), axis=0)

            p = sitting.points
            cheek = np.mean([p["3.8"], p["8.4"]], axis=0)
            p_model = model.points
            crown_model = (p_model["11.1"][0], p_model["11.1"][1] + 0.35 * (p_model["hair.9"][1] - p_model["11.1"][1]))
            crown = np.linalg.solve(a[:, :2], np.asarray(crown_model) - a[:, 2])
            skin = np.linalg.norm(lab(patch(cheek)) - lab(hex_bgr(model.style["skin"].fill)))
            hair = np.linalg.norm(lab(patch(crown)) - lab(hex_bgr(model.style["hair"].fill)))
            print(f"| {label} | {detect:.2f} s | {whole:.2f} s | {whole / detect:.2f}x | {worst:.3f} | "
                  f"{skin:.1f} | {hair:.1f} | {'; '.join(w.split(' (')[0] for w in report.warnings) or '-'} |")


if __name__ == "__main__":
    main()
