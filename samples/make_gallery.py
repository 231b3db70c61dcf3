"""Draw both built-in models, frontal and turned both ways, into one PNG for the README.

Run from the repo root: ``python samples/make_gallery.py`` (writes samples/models.png).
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

TURNS = (-24.0, 0.0, 24.0)


def gallery(size: int = 256) -> np.ndarray:
    """One row per model, one column per turn, each cell labelled with its t."""
    rows = []
    for name in sorted(builtin_names(), reverse=True):
        model = load_model(name)
        cells = []
        for t in TURNS:
            cell = render_bgr(draw_face(model, Pose(model.points, turn=t), size=size))
            label = f"{name}, t = {t:+g}"
            cv2.putText(cell, label, (8, size - 10), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (60, 60, 60), 1, cv2.LINE_AA)
            cells.append(cell)
        rows.append(np.hstack(cells))
    return np.vstack(rows)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("-o", "--output", default=str(Path(__file__).with_name("models.png")))
    args = parser.parse_args(argv)
    ok, buf = cv2.imencode(".png", gallery())
    assert ok
    write_bytes_atomic(args.output, buf.tobytes())
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
