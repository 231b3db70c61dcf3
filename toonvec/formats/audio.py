"""The clip's sound for the animation's window: muxed into the MP4 preview, or written beside it.

The window is the animation's own: from ``Animation.start`` (the clip time of
frame 0) for ``Animation.duration`` seconds, so a Lottie file's ``fr``,
``ip`` and ``op`` (or an SVG's ``dur``) and the sound cover the same span.
A clip's AAC stream is copied when the window starts at the clip's start
(packets cannot be cut finer than 1024 samples, 23 ms at 44.1 kHz: within a
frame) and the clip's sound lasts the window; otherwise it is decoded, cut exactly
and encoded to AAC, padded with silence where the clip's sound ends early.

The file written beside a vector output is ``.m4a``, AAC in MP4: every
browser's ``<audio>`` plays it (Safari does not play Opus in every version),
and it is what most clips already carry, so it is usually copied untouched.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

from ..atomic import atomic_path
from ..contracts import Animation, ExportReport, ProgressCallback
from ..errors import ExportError
from . import ffmpeg

EXTENSION = ".m4a"
MIME = "audio/mp4"
#: AAC bit rate when the sound is encoded: transparent for speech.
BITRATE = "160k"
#: A window starting closer than this to the clip's start starts at it (and may be copied).
AT_START = 1e-6
#: A copied sound may end this much before the window does (a 1024-sample AAC packet at 44.1 kHz
#: is 23 ms; ffmpeg reports a stream's time to 10 ms).
SHORT_BY = 0.03


@dataclass(frozen=True, slots=True)
class AudioOptions:
    """The sound has no options of its own: its window is the animation's."""


@dataclass(frozen=True, slots=True)
class Sound:
    """Where an animation's sound comes from: the clip, its first audio stream's codec, the window."""

    clip: str
    codec: str
    start: float
    duration: float
    #: The clip's sound plays to the window's end (False: it ends early and must be padded).
    covers: bool = True

    @property
    def copyable(self) -> bool:
        """AAC from the clip's start: its packets can go in as they are, if the sound lasts the window."""
        return self.codec == "aac" and self.start <= AT_START and self.covers

    def inputs(self) -> list[str]:
        """ffmpeg arguments that read the window of the clip (as its next input)."""
        seek = ["-ss", f"{self.start:.6f}"] if self.start > AT_START else []
        return [*seek, "-t", f"{self.duration:.6f}", "-i", ffmpeg.url(self.clip)]

    def codec_arguments(self, *, copy: bool = True) -> list[str]:
        """Copy AAC from the clip's start when it lasts the window; otherwise encode AAC, padded to the window's length."""
        if copy and self.copyable:
            return ["-c:a", "copy"]
        return ["-c:a", "aac", "-b:a", BITRATE, "-af", f"apad=whole_dur={self.duration:.6f}"]


def sound_of(animation: Animation) -> Sound | None:
    """The animation's sound, or None when it was made from no clip or from one without sound."""
    if not animation.clip:
        return None
    streams = ffmpeg.probe(animation.clip)
    if streams is None or not streams.audio:
        return None
    sound = Sound(animation.clip, streams.audio[0], max(0.0, animation.start), animation.duration)
    if sound.copyable:  # copied packets are never padded: a sound that stops early must be encoded
        played = ffmpeg.audio_seconds(sound.clip, sound.duration + 1.0)
        sound = replace(sound, covers=played is not None and played >= sound.duration - SHORT_BY)
    return sound


def has_sound(clip: str | Path) -> bool:
    """Whether ``clip`` holds an audio stream ffmpeg can read."""
    streams = ffmpeg.probe(clip)
    return streams is not None and bool(streams.audio)


def write_sound(sound: Sound, path: str | Path, *, output: str | Path | None = None) -> None:
    """The sound's window as an AAC ``.m4a`` at ``path`` (a private name: the caller places it);
    an error names ``output``, the file the user asked for, when the sound is only part of it."""
    arguments = [*sound.inputs(), "-map", "0:a:0", "-vn", *sound.codec_arguments(),
                 "-movflags", "+faststart", "-f", "mp4", ffmpeg.url(path)]
    ffmpeg.encode(arguments, path if output is None else output)


def export_m4a(
    animation: Animation,
    path: str | Path,
    options: AudioOptions = AudioOptions(),
    progress: ProgressCallback | None = None,
) -> ExportReport:
    """Write the clip's sound for the animation's window, to play beside a Lottie, SVG or frame output."""
    sound = sound_of(animation)
    if sound is None:
        where = animation.clip or "the animation"
        raise ExportError(f"{where} has no sound to write (no audio stream)", path=path)
    with atomic_path(path, suffix=EXTENSION) as tmp:
        write_sound(sound, tmp)
        written = tmp.stat().st_size
    if progress is not None:
        progress(animation.frame_count)
    return ExportReport(format="m4a", path=str(path), frames=animation.frame_count, duration=animation.duration,
                        bytes=written)
