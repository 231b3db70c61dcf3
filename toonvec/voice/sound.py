"""The speech of a file, decoded once to 16 kHz mono 16-bit samples: what the recogniser hears.

ffmpeg (imageio-ffmpeg's binary) decodes any container and codec it reads, video files' sound
included, and resamples; the samples come back on a pipe. A file without an audio stream, or one
whose stream does not decode, is a :class:`~toonvec.errors.ClipError` naming it.
"""

from __future__ import annotations

import os
import subprocess
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ClipError
from ..formats import ffmpeg

#: What pocketsphinx's English model was trained on.
RATE = 16_000
#: Shortest sound worth animating: below it there is no syllable to show.
MIN_SECONDS = 0.25
#: Extensions read as sound alone (any video's sound is read with ``mouth="voice"``).
SOUND_EXTENSIONS = (".wav", ".mp3", ".m4a", ".flac", ".ogg", ".opus", ".aac", ".wma")


@dataclass(frozen=True, slots=True)
class Speech:
    """``samples`` (int16, mono, ``RATE`` Hz) of ``path`` from ``start`` seconds of it."""

    path: str
    samples: np.ndarray
    start: float = 0.0

    @property
    def duration(self) -> float:
        return len(self.samples) / RATE

    def pcm(self) -> bytes:
        """The samples as the recogniser takes them."""
        return self.samples.astype("<i2", copy=False).tobytes()


def is_sound_file(path: str | os.PathLike[str]) -> bool:
    return Path(path).suffix.lower() in SOUND_EXTENSIONS


def sound_duration(path: str | os.PathLike[str]) -> float:
    """How long the file's sound lasts (its header's word), refused when it has no audio stream."""
    streams = ffmpeg.probe(path)
    if streams is None:
        why = "is not there" if not os.path.exists(path) else "cannot be read as sound"
        raise ClipError(why, path=path)
    if not streams.audio:
        raise ClipError("has no audio stream; the voice needs one", path=path)
    return streams.duration or 0.0


def read_speech(path: str | os.PathLike[str], start: float | None = None, end: float | None = None) -> Speech:
    """The file's first audio stream from ``start`` to ``end`` seconds, decoded whole."""
    sound_duration(path)
    first = max(0.0, start or 0.0)
    window = ["-ss", f"{first:.6f}"] if first > 0 else []
    if end is not None:
        window += ["-t", f"{max(end - first, 0.0):.6f}"]
    command = [ffmpeg.executable(), "-hide_banner", "-nostdin", "-loglevel", "error", *window,
               "-i", ffmpeg.url(path), "-map", "0:a:0", "-vn", "-ac", "1", "-ar", str(RATE), "-f", "s16le",
               "-xerror", "pipe:1"]
    try:
        done = subprocess.run(command, stdin=subprocess.DEVNULL, capture_output=True, check=False)
    except OSError as exc:
        raise ClipError(f"cannot run ffmpeg to read its sound: {exc.strerror or exc}", path=path) from None
    lines = [line.strip() for line in done.stderr.decode("utf-8", "replace").splitlines() if line.strip()]
    if done.returncode != 0 or (lines and not done.stdout):
        raise ClipError(f"its sound does not decode ({lines[-1][:200] if lines else f'ffmpeg exit {done.returncode}'})",
                        path=path)
    samples = np.frombuffer(done.stdout[: len(done.stdout) // 2 * 2], dtype="<i2")
    if len(samples) < MIN_SECONDS * RATE:
        raise ClipError(f"its sound lasts {len(samples) / RATE:.2f} s; the voice needs at least {MIN_SECONDS:g} s",
                        path=path)
    return Speech(os.fspath(path), samples, first)
