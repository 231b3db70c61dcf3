"""Exporters by format name, found by name or by the output's extension.

The table is built by a function on each call (no module state), so the CLI
can list it and tests can read it without anything being registered at
import time. Every exporter has the same signature:
``export(animation, path, *, tolerance, progress) -> ExportReport``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType

from ..contracts import Animation, ExportReport, ProgressCallback
from ..errors import UsageError

ExportFunction = Callable[..., ExportReport]


@dataclass(frozen=True, slots=True)
class Exporter:
    """One output format: its name, the extensions that pick it, and the function that writes it."""

    name: str
    extensions: tuple[str, ...]
    export: ExportFunction
    description: str
    directory: bool = False


def exporters() -> Mapping[str, Exporter]:
    """Every format, by name, in the order the CLI lists them."""
    from .frames import export_png_frames, export_svg_frames
    from .lottie import export_lottie
    from .svg_anim import export_svg_anim
    from .tgs import export_tgs
    from .video import export_mp4

    table = (
        Exporter("lottie", (".json",), export_lottie, "Lottie JSON (lottie-web, rlottie, LottieFiles)"),
        Exporter("svg", (".svg",), export_svg_anim, "one SVG animated with SMIL (browsers, <img>)"),
        Exporter("tgs", (".tgs",), export_tgs, "Telegram animated sticker (512x512, <= 3 s, <= 64 KB)"),
        Exporter("mp4", (".mp4",), export_mp4, "MP4 preview of the reference raster"),
        Exporter("svg-frames", (), export_svg_frames, "a folder of frame_00000.svg ...", directory=True),
        Exporter("png-frames", (), export_png_frames, "a folder of frame_00000.png ...", directory=True),
    )
    return MappingProxyType({e.name: e for e in table})


def find_exporter(path: str | Path, format: str | None = None) -> Exporter:
    """The exporter named ``format``, else the one the extension of ``path`` picks.

    An existing folder, or a path with no extension, means a frame sequence:
    ``svg-frames`` unless ``format`` says ``png-frames``.
    """
    table = exporters()
    if format is not None:
        try:
            return table[format]
        except KeyError:
            raise UsageError(f"unknown format {format!r}; choose one of {', '.join(table)}") from None
    path = Path(path)
    suffix = path.suffix.lower()
    if path.is_dir() or not suffix:
        return table["svg-frames"]
    for exporter in table.values():
        if suffix in exporter.extensions:
            return exporter
    known = ", ".join(ext for e in table.values() for ext in e.extensions)
    raise UsageError(f"cannot tell the format from {suffix!r}; use one of {known}, a folder, or name the format", path=path)


def export(
    animation: Animation,
    path: str | Path,
    *,
    format: str | None = None,
    tolerance: float = 0.25,
    progress: ProgressCallback | None = None,
) -> ExportReport:
    """Export ``animation`` to ``path`` in the format named or implied by ``path``."""
    return find_exporter(path, format).export(animation, path, tolerance=tolerance, progress=progress)
