"""``toonvec model PHOTO -o me.json``: a personal face model from one photo."""

from __future__ import annotations

import argparse


def add_model_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("photo", metavar="PHOTO", help="a frontal photo (JPEG, PNG, WebP, BMP, TIFF) or a clip")
    parser.add_argument("-o", "--output", required=True, help="the model file to write (.json)")
    parser.add_argument("--face", type=int, default=None,
                        help="which face, by size (0 is the largest); needed when the photo shows several")
    from ..model import builtin_names

    parser.add_argument("--base", choices=builtin_names(), default="male",
                        help="built-in model whose drawing style and canvas to use (default: male)")
    parser.add_argument("--frame", type=int, default=0, help="for a clip: the frame to build from (default 0)")
    parser.add_argument("--preview", default=None, help="also draw the model's neutral face here (.png or .svg)")
    parser.add_argument("--strict", action="store_true",
                        help="refuse a photo that draws warnings (not neutral, turned, glasses, hair uncertain)")
    parser.add_argument("--exaggerate", type=float, default=1.0, metavar="K",
                        help="a caricature: each point's offset from the average face times K (default 1)")
    parser.add_argument("--no-glasses", dest="glasses", action="store_false",
                        help="leave the glasses the sitter wears out of the model")


def run_model(args: argparse.Namespace) -> int:
    from ..photo_model import build_model
    from . import say

    _, report = build_model(args.photo, args.output, face=args.face, base=args.base, frame=args.frame,
                            preview=args.preview, strict=args.strict, exaggerate=args.exaggerate,
                            glasses=args.glasses, force=args.force)
    if not args.quiet:
        say("", f"{report.summary()} -> {args.output}")
    return 0
