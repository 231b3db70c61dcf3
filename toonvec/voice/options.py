"""The voice's options, checked when a run is described (``toonvec.job.make_job``), before any decoding."""

from __future__ import annotations

import math
import os
from typing import Any

from ..clip import open_clip
from ..contracts import ClipInfo
from ..errors import OptionError
from ..formats import ffmpeg
from .sound import is_sound_file, sound_duration

#: What may drive the mouth.
MOUTHS = ("video", "voice", "both")


def check_voice(mouth: Any, text: Any, language: Any, source: str | os.PathLike[str]) -> None:
    """A known mouth, a language code, a transcript only where the voice is heard."""
    if mouth not in MOUTHS:
        raise OptionError("mouth", f"one of {', '.join(MOUTHS)}", mouth)
    if not (isinstance(language, str) and language.strip()):
        raise OptionError("language", "a language code (en, fr, ...)", language)
    sound = is_sound_file(source)
    if sound and mouth == "both":
        raise OptionError("mouth", "both needs a clip with a face; a sound file has only the voice", mouth)
    if text is not None and mouth == "video" and not sound:
        raise OptionError("text", "is the voice's transcript: give it with --mouth voice or both, or a sound file",
                          applies=False)


def sound_info(path: str | os.PathLike[str], default_fps: float) -> ClipInfo:
    """A sound's header as a clip's: no picture, its length in frames at the video's rate (if it is a
    video's sound) or ``default_fps``; a file without an audio stream is refused here."""
    duration = sound_duration(path)
    fps = 0.0
    if not is_sound_file(path):
        streams = ffmpeg.probe(path)
        if streams is not None and streams.video:
            with open_clip(path) as clip:
                fps = clip.info.fps
    rate = fps if fps > 0 else default_fps
    return ClipInfo(os.fspath(path), 0, 0, fps, max(1, math.ceil(duration * rate)))
