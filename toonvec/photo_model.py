"""``toonvec.build_model``: a face model from one photo, written like every other output.

The checks come before any work, as for an export: the output must end in ``.json`` (the
preview in ``.png`` or ``.svg``), neither may be the photo or each other, and nothing existing
is replaced without ``force``. Files appear whole (``atomic.placed``) or not at all.
"""

from __future__ import annotations

import os
from contextlib import ExitStack
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

from .model import FaceModel

if TYPE_CHECKING:  # the portrait package loads OpenCV; importing toonvec must not
    from .portrait import PortraitReport


def build_model(
    photo: str | os.PathLike[str],
    output: str | os.PathLike[str] | None = None,
    *,
    face: int | None = None,
    base: str = "male",
    frame: int = 0,
    preview: str | os.PathLike[str] | None = None,
    strict: bool = False,
    exaggerate: float = 1.0,
    glasses: bool = True,
    force: bool = False,
) -> tuple[FaceModel, PortraitReport]:
    """Build the face model of the person in ``photo`` (a still, or frame ``frame`` of a clip).

    ``face`` picks a face by size (0 the largest; required when the photo shows several),
    ``base`` the built-in whose canvas, drawing style and oblique weights the model takes
    (any built-in: ``male``, ``female``, ...). With ``output`` the model JSON is written there, with
    ``preview`` its neutral drawing (``.png`` or ``.svg``). ``strict`` refuses a photo that
    draws warnings (not neutral, turned, glasses, hair or ears uncertain). Returns the model
    and a :class:`~toonvec.portrait.PortraitReport` (``report.summary()`` is one line).
    ``exaggerate`` K > 1 makes a caricature (each point's offset from the mean face times K).
    ``glasses=False`` leaves glasses the sitter wears out of the model.
    """
    from .atomic import check_output_path, placed
    from .errors import UsageError
    from .model import dump_model
    from .portrait import build_portrait

    targets = [(Path(p), kinds) for p, kinds in ((output, (".json",)), (preview, (".png", ".svg"))) if p is not None]
    for target, kinds in targets:
        if target.suffix.lower() not in kinds:
            raise UsageError(f"the output must end in {' or '.join(kinds)}", path=target)
    if len(targets) == 2 and os.path.realpath(targets[0][0]) == os.path.realpath(targets[1][0]):
        raise UsageError("the model and its preview must be different files", path=targets[0][0])
    replace_existing = {}
    for target, _ in targets:
        check_output_path(target, force=force, inputs=[Path(photo)])
        replace_existing[target] = os.path.lexists(target)  # allowed by the check; else created exclusively
    model, report = build_portrait(os.fspath(photo), face=face, base=base, frame=frame, strict=strict,
                                   exaggerate=exaggerate, glasses=glasses)
    # Both are written under private names before either is placed: a preview that cannot be
    # written (a full disk) leaves no model file either.
    with ExitStack() as outputs:
        if output is not None:
            target = Path(output)
            private = outputs.enter_context(placed(target, replace=replace_existing[target], directory=False))
            private.write_text(dump_model(model) + "\n", encoding="utf-8")
            model = replace(model, source=str(target))
        if preview is not None:
            target = Path(preview)
            private = outputs.enter_context(placed(target, replace=replace_existing[target], directory=False))
            _write_preview(model, private, svg=target.suffix.lower() == ".svg")
    return model, report


def _write_preview(model: FaceModel, private: Path, *, svg: bool) -> None:
    from .draw import draw_face
    from .formats.raster import write_png
    from .formats.svg import write_svg

    drawing = draw_face(model)
    if svg:
        write_svg(drawing, private)
    else:
        write_png(drawing, private, background="#ffffff")


__all__ = ["build_model"]
