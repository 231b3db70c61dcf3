"""``toonvec draw`` and ``toonvec models``: a model's neutral face, and the built-in models."""

from __future__ import annotations

import argparse


def add_draw_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--model", default="male", help="built-in model name, a model JSON file, or an SVG drawing with named parts (default: male)")
    parser.add_argument("--turn", type=float, default=0.0, help="head turn in degrees of yaw, -30 to 30; positive faces the image's left (default 0)")
    parser.add_argument("--size", type=int, default=None, help="canvas width in pixels (default: the model's)")
    parser.add_argument("--background", default=None, help="PNG background colour #rrggbb (default: transparent)")
    parser.add_argument("-o", "--output", required=True, help="OUT.svg or OUT.png")


def run_models(args: argparse.Namespace) -> int:
    from ..model import builtin_names, load_model

    for name in builtin_names():
        print(f"{name:10} {load_model(name).description}")
    return 0


def run_draw(args: argparse.Namespace) -> int:
    """Draw the model; what an SVG drawing's rig could not use is warned about, as an export does."""
    from ..api import draw_model
    from ..model import load_model
    from . import say

    model = load_model(args.model)
    path = draw_model(args.output, model=model, turn=args.turn, size=args.size, background=args.background,
                      force=args.force)
    if not args.quiet:
        for message in getattr(model, "warnings", ()):
            say("warning: ", message)
        width = model.width if args.size is None else args.size
        height = round(model.height * width / model.width)
        say("", f"wrote {path} ({path.suffix[1:].lower()}, {width}x{height} px)")
    return 0
