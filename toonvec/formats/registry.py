"""Exporters by format name, found by name or by the output's extension.

Every exporter declares its own options as a frozen dataclass, so an option
reaches only the formats it means something to (``tolerance`` the keyframed
ones, ``side_by_side`` the preview) and :meth:`Exporter.options_from` names the
one that does not apply. Every exporter has the same call:
``write(animation, path, options, progress) -> ExportReport``.

The table is built by a function on each call (no module state), so the CLI
can list it and tests can read it without anything being registered at
import time.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any

from ..contracts import Animation, ExportReport, ProgressCallback
from ..errors import OptionError, UsageError

ExportFunction = Callable[[Animation, Path, Any, ProgressCallback | None], ExportReport]


@dataclass(frozen=True, slots=True)
class Exporter:
    """One output format: its name, the extensions that pick it, its options and the function that writes it."""

    name: str
    extensions: tuple[str, ...]
    write: ExportFunction
    options: type
    description: str
    directory: bool = False

    def option_names(self) -> tuple[str, ...]:
        return tuple(f.name for f in dataclasses.fields(self.options))

    def options_from(self, given: Mapping[str, Any]) -> Any:
        """This format's options from ``given`` (name -> value; ``None`` means the default).

        An option this format does not take is a UsageError naming it, unless it is ``None``.
        """
        known = self.option_names()
        for name, value in given.items():
            if value is not None and value is not False and name not in known:
                raise OptionError(name, f"does not apply to the {self.name} format", applies=False)
        return self.options(**{k: v for k, v in given.items() if k in known and v is not None})

    def export(self, animation: Animation, path: str | Path, options: Any = None,
               progress: ProgressCallback | None = None) -> ExportReport:
        """Write ``animation`` to ``path`` with ``options`` (default: this format's defaults)."""
        return self.write(animation, Path(path), self.options() if options is None else options, progress)


def exporters() -> Mapping[str, Exporter]:
    """Every format, by name, in the order the CLI lists them."""
    from .audio import AudioOptions, export_m4a
    from .cues import CueOptions, export_cues, export_cues_json
    from .dotlottie import export_dotlottie
    from .frames import FrameOptions, export_png_frames, export_svg_frames
    from .html import LottiePageOptions, PageOptions, export_html, export_lottie_html
    from .lottie import export_lottie
    from .plan import KeyframeOptions
    from .svg_anim import export_svg_anim
    from .tgs import StickerOptions, export_tgs
    from .video import PreviewOptions, export_mp4

    table = (
        Exporter("lottie", (".json",), export_lottie, KeyframeOptions, "Lottie JSON (lottie-web, rlottie, LottieFiles)"),
        Exporter("dotlottie", (".lottie",), export_dotlottie, KeyframeOptions,
                 "dotLottie: the Lottie zipped, its colours slotted, with themes (dotlottie-web and LottieFiles' players)"),
        Exporter("svg", (".svg",), export_svg_anim, KeyframeOptions, "one SVG animated with SMIL (browsers, <img>)"),
        Exporter("tgs", (".tgs",), export_tgs, StickerOptions, "Telegram animated sticker (512x512, <= 3 s, <= 64 KB)"),
        Exporter("mp4", (".mp4",), export_mp4, PreviewOptions, "MP4 preview (H.264) of the reference raster, with the sound"),
        Exporter("html", (".html", ".htm"), export_html, PageOptions,
                 "a web page: the animated SVG inline, the clip's sound beside it in sync"),
        Exporter("lottie-html", (".html", ".htm"), export_lottie_html, LottiePageOptions,
                 "a web page playing the Lottie with lottie-web from --player-url, with the sound"),
        Exporter("m4a", (".m4a",), export_m4a, AudioOptions, "the clip's sound (AAC) for the animation's window"),
        Exporter("cues", (".tsv",), export_cues, CueOptions, "the mouth's shapes as Rhubarb Lip Sync's TSV cues (A-H, X)"),
        Exporter("cues-json", (".json",), export_cues_json, CueOptions,
                 "the mouth's shapes as Rhubarb Lip Sync's JSON cues (metadata, mouthCues)"),
        Exporter("svg-frames", (), export_svg_frames, FrameOptions, "a folder of frame_00000.svg ...", directory=True),
        Exporter("png-frames", (), export_png_frames, FrameOptions, "a folder of frame_00000.png ...", directory=True),
    )
    return MappingProxyType({e.name: e for e in table})


def find_exporter(path: str | Path, format: str | None = None) -> Exporter:
    """The exporter named ``format``, else the one the extension of ``path`` picks.

    A format's extension picks it (a folder named ``x.json`` is still Lottie, and refused as
    an output); otherwise an existing folder, or a path with no extension, means a frame
    sequence: ``svg-frames`` unless ``format`` says ``png-frames``.
    """
    table = exporters()
    if format is not None:
        try:
            return table[format]
        except KeyError:
            raise UsageError(f"unknown format {format!r}; choose one of {', '.join(table)}") from None
    path = Path(path)
    suffix = path.suffix.lower()
    for exporter in table.values():
        if suffix in exporter.extensions:
            return exporter
    if path.is_dir() or not suffix:
        return table["svg-frames"]
    known = ", ".join(ext for e in table.values() for ext in e.extensions)
    raise UsageError(f"cannot tell the format from {suffix!r}; use one of {known}, a folder, or name the format", path=path)


def export(
    animation: Animation,
    path: str | Path,
    *,
    format: str | None = None,
    progress: ProgressCallback | None = None,
    **options: Any,
) -> ExportReport:
    """Export ``animation`` to ``path`` in the format named or implied by ``path``, with its ``options``."""
    exporter = find_exporter(path, format)
    return exporter.export(animation, path, exporter.options_from(options), progress)
