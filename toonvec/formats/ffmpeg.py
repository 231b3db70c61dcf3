"""The ffmpeg binary that imageio-ffmpeg ships: what a file holds, and one checked encoding run.

imageio-ffmpeg was chosen over PyAV because its wheel carries one static
ffmpeg with libx264 and the AAC encoder on every platform, and toonvec needs
nothing from it but a command line: frames go in on a pipe, and the exit code
says whether the file was written whole (a full disk, a file-size limit or an
encoder failure all end in a non-zero code or a signal). PyAV binds the
libraries in-process, a far larger surface for two calls.

Every path is handed over as ``file:PATH``, so a name with a colon is never
taken for a protocol and one starting with ``-`` never for an option.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import tempfile
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

from ..errors import ExportError

#: How long a probe may take (it reads the header only).
PROBE_TIMEOUT = 60
_STREAM = re.compile(r"^\s*Stream #\d+:\d+.*?: (Video|Audio): (\w+)(.*)$")
_DURATION = re.compile(r"Duration: (\d+):(\d\d):(\d\d(?:\.\d+)?)")
#: The time ffmpeg has reached, in its progress line.
_TIME = re.compile(r"time=(\d+):(\d\d):(\d\d(?:\.\d+)?)")


@dataclass(frozen=True, slots=True)
class Streams:
    """What ffmpeg finds in a file: the codec of each video and audio stream, and the container's duration."""

    video: tuple[str, ...] = ()
    audio: tuple[str, ...] = ()
    #: Audio layouts as ffmpeg names them (``stereo``, ``mono``), one per audio stream.
    layouts: tuple[str, ...] = ()
    duration: float | None = None


def executable() -> str:
    """The ffmpeg binary of imageio-ffmpeg."""
    try:
        import imageio_ffmpeg

        return imageio_ffmpeg.get_ffmpeg_exe()
    except (ImportError, RuntimeError) as exc:
        raise ExportError(f"no ffmpeg binary to write video and audio with (pip install imageio-ffmpeg): {exc}") from None


def url(path: str | os.PathLike[str]) -> str:
    """``path`` as ffmpeg must read it: a plain file, whatever its name."""
    return "file:" + os.fspath(Path(path).absolute())


def probe(path: str | os.PathLike[str]) -> Streams | None:
    """The streams of ``path``, or None when ffmpeg cannot read it as media (or it is no regular
    file: a FIFO or a device would block the probe)."""
    result = _ask(path, "-i", url(path))
    text = "" if result is None else result.stderr.decode("utf-8", "replace")
    if "Input #0" not in text:
        return None
    video, audio, layouts = [], [], []
    for line in text.splitlines():
        match = _STREAM.match(line)
        if match is None:
            continue
        kind, codec, rest = match.groups()
        if kind == "Video":
            video.append(codec)
        else:
            audio.append(codec)
            fields = [f.strip() for f in rest.split(",")]
            layouts.append(fields[2] if len(fields) > 2 else "")
    found = _DURATION.search(text)
    duration = None if found is None else int(found[1]) * 3600 + int(found[2]) * 60 + float(found[3])
    return Streams(tuple(video), tuple(audio), tuple(layouts), duration)


def audio_seconds(path: str | os.PathLike[str], limit: float) -> float | None:
    """How long the first audio stream of ``path`` plays, read up to ``limit`` seconds (its packets
    copied to nowhere, no decoding), or None when ffmpeg cannot say; the container's duration is
    the longest stream's, so a sound that ends before the picture needs this."""
    result = _ask(path, "-t", f"{limit:.6f}", "-i", url(path), "-map", "0:a:0", "-c", "copy", "-f", "null", "-")
    found = [] if result is None else _TIME.findall(result.stderr.decode("utf-8", "replace"))
    if result is None or result.returncode != 0 or not found:
        return None
    hours, minutes, seconds = found[-1]
    return int(hours) * 3600 + int(minutes) * 60 + float(seconds)


def _ask(path: str | os.PathLike[str], *arguments: str) -> subprocess.CompletedProcess[bytes] | None:
    """ffmpeg's answer about ``path`` (a regular file only: a FIFO or a device would block it),
    or None when it could not be asked in time."""
    if not os.path.isfile(path):
        return None
    try:
        return subprocess.run([executable(), "-hide_banner", "-nostdin", *arguments], stdin=subprocess.DEVNULL,
                              capture_output=True, timeout=PROBE_TIMEOUT, check=False)
    except (OSError, subprocess.TimeoutExpired):
        return None


def encode(arguments: Sequence[str], path: str | os.PathLike[str], frames: Iterable[bytes] | None = None) -> None:
    """Run ffmpeg with ``arguments`` (its output last), feeding ``frames`` on its standard input.

    Anything but a clean exit is an ExportError naming ``path`` with ffmpeg's last line, so a
    file ffmpeg did not finish is never taken for a written one.
    """
    command = [executable(), "-hide_banner", "-nostdin", "-loglevel", "error", "-y", *arguments]
    try:
        # A file, not a pipe: ffmpeg never blocks on its own messages. Closed by the with below.
        log = tempfile.TemporaryFile()  # noqa: SIM115
    except OSError as exc:
        raise ExportError(f"cannot make a temporary file for ffmpeg's messages: {exc.strerror or exc}",
                          path=path) from None
    with log:
        try:
            process = subprocess.Popen(command, stdin=subprocess.PIPE if frames is not None else subprocess.DEVNULL,
                                       stdout=subprocess.DEVNULL, stderr=log)
        except OSError as exc:
            raise ExportError(f"cannot run ffmpeg: {exc.strerror or exc}", path=path) from None
        try:
            if frames is not None:
                assert process.stdin is not None
                try:
                    for frame in frames:
                        process.stdin.write(frame)
                except BrokenPipeError:
                    pass  # ffmpeg stopped reading: its exit code and message say why
                finally:
                    try:
                        process.stdin.close()
                    except BrokenPipeError:
                        pass
            code = process.wait()
        finally:
            if process.poll() is None:  # an error or a signal in toonvec: stop ffmpeg too
                process.kill()
                process.wait()
        if code != 0:
            log.seek(0)
            lines = [line for line in log.read().decode("utf-8", "replace").splitlines() if line.strip()]
            raise ExportError(f"ffmpeg could not write it whole ({_why(code, lines)})", path=path)


def _why(code: int, lines: list[str]) -> str:
    if code < 0:
        try:
            name = signal.Signals(-code).name
        except ValueError:
            name = f"signal {-code}"
        return f"stopped by {name}" + ("; a file-size limit or a full disk" if name == "SIGXFSZ" else "")
    return lines[-1].strip()[:300] if lines else f"exit code {code}"
