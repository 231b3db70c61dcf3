"""Mouth cues for other tools, in Rhubarb Lip Sync's two layouts, which its users' importers read.

* ``cues`` (TSV): a line per cue, its start in seconds (two decimals) and its letter, tab
  between; the last line is the rest (X) at the end.
* ``cues-json``: ``{"metadata": {"soundFile": ..., "duration": ...}, "mouthCues": [{"start",
  "end", "value"}, ...]}``, laid out as Rhubarb lays it out.

The cues come with the animation (from the voice, or read off a tracked mouth), on its timeline.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from ..atomic import atomic_path
from ..contracts import Animation, ExportReport, MouthCue, ProgressCallback
from ..errors import ExportError


@dataclass(frozen=True, slots=True)
class CueOptions:
    """Cue files have no options: the letters are Rhubarb's."""


def _cues(animation: Animation, path: Path) -> tuple[MouthCue, ...]:
    if animation.mouth_cues is None:
        raise ExportError("this animation carries no mouth cues to write", path=path)
    cues = [c for c in animation.mouth_cues() if c.end > c.start]
    duration = round(animation.duration, 2)
    if not cues or cues[-1].end < duration:
        cues.append(MouthCue(cues[-1].end if cues else 0.0, duration, "X"))
    return tuple(cues)


def tsv_text(cues: tuple[MouthCue, ...]) -> str:
    lines = [f"{c.start:.2f}\t{c.value}" for c in cues]
    if cues[-1].value != "X":
        lines.append(f"{cues[-1].end:.2f}\tX")
    return "\n".join(lines) + "\n"


def json_text(cues: tuple[MouthCue, ...], sound: str, duration: float) -> str:
    rows = ",\n".join(f'    {{ "start": {c.start:.2f}, "end": {c.end:.2f}, "value": "{c.value}" }}' for c in cues)
    return ("{\n  \"metadata\": {\n    \"soundFile\": " + json.dumps(sound) + f",\n    \"duration\": {duration:.2f}\n"
            "  },\n  \"mouthCues\": [\n" + rows + "\n  ]\n}\n")


def _write(animation: Animation, path: Path, text: str, name: str, progress: ProgressCallback | None) -> ExportReport:
    data = text.encode("utf-8")
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)
    if progress is not None:
        progress(animation.frame_count)
    return ExportReport(format=name, path=str(path), frames=animation.frame_count, duration=animation.duration,
                        bytes=len(data))


def export_cues(animation: Animation, path: Path, options: CueOptions = CueOptions(),
                progress: ProgressCallback | None = None) -> ExportReport:
    """Rhubarb's TSV layout."""
    return _write(animation, path, tsv_text(_cues(animation, path)), "cues", progress)


def export_cues_json(animation: Animation, path: Path, options: CueOptions = CueOptions(),
                     progress: ProgressCallback | None = None) -> ExportReport:
    """Rhubarb's JSON layout; ``soundFile`` is the clip or sound the animation was made from."""
    cues = _cues(animation, path)
    return _write(animation, path, json_text(cues, animation.clip, round(animation.duration, 2)), "cues-json",
                  progress)
