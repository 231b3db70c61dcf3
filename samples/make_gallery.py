"""Draw the built-in models for the README: frontal and turned (models.png), and a sheet of turns
from the largest yaw one way to the largest the other (turns.png).

Run from the repo root: ``python samples/make_gallery.py`` (writes samples/models.png and samples/turns.png).
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

import cv2
import numpy as np

from toonvec.atomic import write_bytes_atomic
from toonvec.draw import Pose, draw_face
from toonvec.formats.raster import render_bgr
from toonvec.model import builtin_names, load_model
from toonvec.model.facemodel import MAX_YAW

GALLERY_YAWS = (-20.0, 0.0, 20.0)
SHEET_YAWS = tuple(MAX_YAW * k / 3.0 for k in range(-3, 4))


def sheet(yaws: Sequence[float], size: int) -> np.ndarray:
    """One row per model, one column per yaw (degrees), each cell labelled."""
    rows = []
    for name in sorted(builtin_names(), reverse=True):
        model = load_model(name)
        cells = []
        for yaw in yaws:
            cell = render_bgr(draw_face(model, Pose(model.points, turn=model.turn_for_yaw(yaw)), size=size))
            label = f"{name}, {yaw:+.0f} deg"
            cv2.putText(cell, label, (8, 18), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (60, 60, 60), 1, cv2.LINE_AA)
            cells.append(cell)
        rows.append(np.hstack(cells))
    return np.vstack(rows)


def _write(path: str, image: np.ndarray) -> None:
    ok, buf = cv2.imencode(".png", image)
    assert ok
    write_bytes_atomic(path, buf.tobytes())
    print(f"wrote {path}")


def main(argv: Sequence[str] | None = None) -> int:
    here = Path(__file__).parent
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("-o", "--output", default=str(here / "models.png"))
    parser.add_argument("--turns", default=str(here / "turns.png"))
    args = parser.parse_args(argv)
    _write(args.output, sheet(GALLERY_YAWS, 256))
    _write(args.turns, sheet(SHEET_YAWS, 192))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
