"""``toonvec draw`` and ``toonvec models``: a model's neutral face, and the built-in models."""

from __future__ import annotations

import argparse


def add_draw_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--model", default="male", help="built-in model name, a model JSON file, or an SVG drawing with named parts (default: male)")
    parser.add_argument("--turn", type=float, default=0.0, help="head turn in degrees of yaw, -30 to 30; positive faces the image's left (default 0)")
    parser.add_argument("--size", type=int, default=None, help="canvas width in pixels (default: the model's)")
    parser.add_argument("--background", default=None, help="PNG background colour #rrggbb (default: transparent)")
    parser.add_argument("-o", "--output", required=True, help="OUT.svg or OUT.png")
    parser.add_argument("-f", "--force", action="store_true", help="overwrite OUT if it exists")


def run_models(args: argparse.Namespace) -> int:
    from ..model import builtin_names, load_model

    for name in builtin_names():
        print(f"{name:10} {load_model(name).description}")
    return 0


def run_draw(args: argparse.Namespace) -> int:
    from ..api import draw_model

    draw_model(args.output, model=args.model, turn=args.turn, size=args.size, background=args.background,
               force=args.force)
    return 0
