"""``toonvec draw`` and ``toonvec models``: a model's neutral face, and the built-in models."""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path

from ..errors import OptionError, UsageError


def add_draw_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--model", default="male", help="built-in model name or a model JSON file (default: male)")
    parser.add_argument("--turn", type=float, default=0.0, help="head turn t of Algorithm 2.4, in model units (default 0)")
    parser.add_argument("--size", type=int, default=None, help="canvas width in pixels (default: the model's)")
    parser.add_argument("--background", default=None, help="PNG background colour #rrggbb (default: transparent)")
    parser.add_argument("-o", "--output", required=True, help="OUT.svg or OUT.png")
    parser.add_argument("-f", "--force", action="store_true", help="overwrite OUT if it exists")


def run_models(args: argparse.Namespace) -> int:
    from ..model import builtin_names, load_model

    for name in builtin_names():
        print(f"{name:10} {load_model(name).description}")
    return 0


def _is_colour(text: str) -> bool:
    return len(text) == 7 and text[0] == "#" and all(c in "0123456789abcdefABCDEF" for c in text[1:])


def run_draw(args: argparse.Namespace) -> int:
    from ..atomic import check_output_path, placed
    from ..contracts import Pose
    from ..draw import draw_face
    from ..formats.raster import write_png
    from ..formats.svg import write_svg
    from ..job import MAX_SIZE, MIN_SIZE, model_inputs
    from ..model import load_model

    if args.size is not None and not MIN_SIZE <= args.size <= MAX_SIZE:
        raise OptionError("size", f"a whole number of pixels from {MIN_SIZE} to {MAX_SIZE}", args.size)
    if not math.isfinite(args.turn):
        raise OptionError("turn", "a finite number of model units", args.turn)
    output = Path(args.output)
    suffix = output.suffix.lower()
    if suffix not in (".svg", ".png"):
        raise UsageError("the output must end in .svg or .png", path=output)
    if args.background is not None and not _is_colour(args.background):
        raise OptionError("background", "a colour like #ffffff", args.background)
    model = load_model(args.model)
    check_output_path(output, force=args.force, inputs=model_inputs(model))
    replace = os.path.lexists(output)  # with --force: the check allowed it; otherwise created exclusively
    drawing = draw_face(model, Pose(model.points, turn=args.turn), size=args.size)
    with placed(output, replace=replace, directory=False) as private:
        if suffix == ".svg":
            write_svg(drawing, private)
        else:
            write_png(drawing, private, background=args.background)
    return 0
