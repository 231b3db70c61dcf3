"""dotLottie (``.lottie``): the Lottie animation in a zip, with themes that recolour the character.

The container follows dotLottie 2.0 (dotlottie.io/spec/2.0): ``manifest.json`` (version "2",
the generator, one animation and its themes), the animation as ``a/<id>.json`` and each theme as
``t/<id>.json`` (2.0's folders: 1.0's ``animations/`` is read as 1.0, which has no themes), every
entry deflated, with fixed times so the same animation gives the same bytes.

The animation is toonvec's Lottie with slots (lottie-spec 1.0): the colours a person would want
to change carry a ``sid`` and the document a top-level ``slots`` object whose values are the
model's own colours (:mod:`.themes` decides which). A player without slots (rlottie) reads the
colour beside the ``sid``; one with them (lottie-web, dotlottie-web) reads the same colour from
``slots``, until a theme (``rules`` of ``Color`` values) replaces it. The plain ``.json`` Lottie
carries the same slots (:mod:`.slots`); the container adds the themes.
"""

from __future__ import annotations

import dataclasses
import re
import zipfile
from collections.abc import Iterable, Iterator, Mapping
from pathlib import Path
from typing import Any

from ..atomic import atomic_path
from ..contracts import Animation, ExportReport, ProgressCallback
from .lottie import lottie_composition
from .lottie_objects import iter_json
from .plan import KeyframeOptions, plan_keyframes, plan_report
from .slots import slot_plan
from .themes import THEME_NAMES, rgb, themes
from .tracks import read_tracks

#: The dotLottie version written in the manifest.
DOTLOTTIE_VERSION = "2"
#: The folders of dotLottie 2.0 for animations and themes.
ANIMATIONS = "a"
THEMES = "t"
#: Zip entries' time (zip cannot say 1970): fixed, so the bytes depend on the animation only.
ENTRY_TIME = (1980, 1, 1, 0, 0, 0)
#: Characters an animation id may hold (it names a file inside the zip).
_ID_UNSAFE = re.compile(r"[^A-Za-z0-9_-]+")


def animation_id(title: str) -> str:
    """The id of the animation inside the container: its title (the clip's name), made safe for a file name."""
    return _ID_UNSAFE.sub("-", title).strip("-") or "animation"


def theme_document(colours: Mapping[str, str], animation: str) -> dict[str, Any]:
    """A dotLottie theme: one ``Color`` rule per slot, for ``animation``."""
    return {"rules": [{"id": slot_id, "type": "Color", "value": [round(c, 3) for c in rgb(hex_)],
                       "animations": [animation]} for slot_id, hex_ in colours.items()]}


def manifest(animation: str, theme_ids: Iterable[str]) -> dict[str, Any]:
    from .. import __version__

    theme_ids = list(theme_ids)
    return {
        "version": DOTLOTTIE_VERSION,
        "generator": f"toonvec {__version__}",
        "animations": [{"id": animation, "themes": theme_ids}],
        "themes": [{"id": t, "name": THEME_NAMES.get(t, t)} for t in theme_ids],
    }


def _entry(name: str) -> zipfile.ZipInfo:
    info = zipfile.ZipInfo(name, date_time=ENTRY_TIME)
    info.compress_type = zipfile.ZIP_DEFLATED
    info.external_attr = 0o644 << 16
    return info


def _json_text(value: Any) -> bytes:
    import json

    return json.dumps(value, separators=(",", ":"), ensure_ascii=False, allow_nan=False).encode("utf-8")


def write_container(path: Path, animation: str, pieces: Iterator[str], theme_set: Mapping[str, Mapping[str, str]]) -> None:
    """The zip: the manifest, the animation (written as it is made) and the themes, placed atomically."""
    with atomic_path(path) as tmp, zipfile.ZipFile(tmp, "w", compresslevel=9) as archive:
        archive.writestr(_entry("manifest.json"), _json_text(manifest(animation, theme_set)))
        with archive.open(_entry(f"{ANIMATIONS}/{animation}.json"), "w") as handle:
            buffer: list[str] = []
            for piece in pieces:
                buffer.append(piece)
                if len(buffer) >= 256:
                    handle.write("".join(buffer).encode("utf-8"))
                    buffer = []
            handle.write("".join(buffer).encode("utf-8"))
        for theme_id, colours in theme_set.items():
            archive.writestr(_entry(f"{THEMES}/{theme_id}.json"), _json_text(theme_document(colours, animation)))


def export_dotlottie(
    animation: Animation,
    path: str | Path,
    options: KeyframeOptions | None = None,
    progress: ProgressCallback | None = None,
) -> ExportReport:
    """Write ``animation`` as a ``.lottie``: the slotted Lottie and its three themes, deflated."""
    tolerance = (options or KeyframeOptions()).tolerance
    plan = plan_keyframes(read_tracks(animation, progress), tolerance, motion=True, easing=True)
    slots = slot_plan(plan)
    ident = animation_id(animation.title)
    write_container(Path(path), ident, iter_json(lottie_composition(plan, slots=slots)), themes(slots.slots))
    size = Path(path).stat().st_size
    return dataclasses.replace(plan_report("dotlottie", path, plan, size, 0), gzipped_bytes=None)
