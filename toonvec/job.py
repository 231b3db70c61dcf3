"""A run described once: what to read, what to write, every option, checked in one place.

:func:`make_job` turns what a user asked for (from Python or the command line)
into a frozen :class:`Job`, or raises the first problem as a ToonvecError that
names the value (``OptionError`` names the option as the library spells it;
the command line shows it as its flag). Everything a run can refuse up front
is refused here, before any decoding: bad numbers, an unreadable source or
model, an output that would destroy an input, and more work than one run may
do (counted on the timeline the run will produce, not on the frames decoded).
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .atomic import check_output_path, is_toonvec_folder, sequence_files
from .clip import is_sequence_pattern, open_clip
from .contracts import ClipInfo, Track
from .errors import ClipError, OptionError, TrackError, UsageError
from .formats.registry import Exporter, exporters, find_exporter
from .model import FaceModel, builtin_names, load_model
from .model.loader import builtin_path
from .tracker.backend import Tracker
from .tracker.window import check_window as validate_window

#: Longest animation one run makes: 20 minutes at 30 fps. A longer one is refused before any
#: work, so a runaway input cannot exhaust memory or disk; a window of it may still be exported.
MAX_FRAMES = 36_000
#: Output frame rates toonvec writes.
MIN_FPS, MAX_FPS = 1.0, 120.0
#: Rate used for a source that has none (a still image).
STILL_FPS = 30.0
#: Canvas widths toonvec draws.
MIN_SIZE, MAX_SIZE = 16, 4096
#: Telegram stickers are this many pixels square.
STICKER_SIZE = 512
#: Largest keyframe tolerance, in pixels: past it a face visibly wobbles.
MAX_TOLERANCE = 50.0


@dataclass(frozen=True, slots=True)
class Window:
    """The part of the source to use, in seconds (``None``: from the start, to the end)."""

    start: float | None = None
    end: float | None = None


@dataclass(frozen=True, slots=True)
class Source:
    """What a run reads: a clip to track, or a track file already read."""

    path: Path
    clip: ClipInfo
    track: Track | None = None
    #: A sound file (or a clip read for its sound alone): no picture to track.
    sound_only: bool = False

    @property
    def fps(self) -> float:
        """The source's own rate (a still image has none and plays at :data:`STILL_FPS`)."""
        return self.clip.fps if self.clip.fps > 0 else STILL_FPS


@dataclass(frozen=True, slots=True)
class Output:
    """One file (or folder) to write, in one format, with that format's options.

    ``replace`` records what the check found: the output existed and ``force``
    allowed replacing it. Otherwise it is created exclusively when written.
    """

    path: Path
    exporter: Exporter
    options: Any
    replace: bool = False


@dataclass(frozen=True, slots=True)
class Job:
    """Everything one export run needs, already checked."""

    source: Source
    model: FaceModel
    outputs: tuple[Output, ...]
    window: Window = Window()
    size: int | None = None
    fps: float | None = None
    face: int = 0
    neutral_frame: int | None = None
    partial: bool = False
    #: Frames the animation will have, as far as can be known before tracking.
    planned_frames: int = field(default=0, compare=False)
    #: The landmark backend for a clip (None: dlib); any ``tracker.backend.Tracker``.
    tracker: Tracker | None = field(default=None, compare=False)
    #: What the run should say it could not do as asked (a page whose clip's sound is gone).
    warnings: tuple[str, ...] = field(default=(), compare=False)
    #: What drives the mouth: the tracked ``video``, the ``voice`` alone, or ``both`` (see ``toonvec.voice``).
    mouth: str = "video"
    #: The words spoken (Rhubarb's dialog file), aligned to the voice; and the voice's language.
    text: Path | None = None
    language: str = "en"


def is_track_file(path: str | os.PathLike[str]) -> bool:
    return os.fspath(path).lower().endswith(".json")


def _number(option: str, value: Any, requirement: str, low: float, high: float, *, integer: bool = False) -> None:
    if value is None:
        return
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    if ok and integer and not float(value).is_integer():
        ok = False
    if not ok or not low <= value <= high:
        raise OptionError(option, requirement, value)


def check_window(start: float | None, end: float | None) -> Window:
    """Times in seconds, finite, not negative, in order."""
    validate_window(start, end)
    return Window(start, end)


def check_size(size: Any) -> None:
    """A canvas width toonvec draws (None: the model's own)."""
    _number("size", size, f"a whole number of pixels from {MIN_SIZE} to {MAX_SIZE}", MIN_SIZE, MAX_SIZE, integer=True)


def _check_numbers(size: Any, fps: Any, face: Any, neutral_frame: Any, options: Mapping[str, Any]) -> None:
    check_size(size)
    _number("fps", fps, f"between {MIN_FPS:g} and {MAX_FPS:g} frames per second", MIN_FPS, MAX_FPS)
    _number("face", face, "a face number, 0 or more", 0, 1000, integer=True)
    _number("neutral_frame", neutral_frame, "a frame number, 0 or more", 0, 2**40, integer=True)
    tolerance = options.get("tolerance")
    from .formats.plan import MIN_TOLERANCE  # here: the planner's imports are no part of `toonvec track`

    if tolerance is not None and not (isinstance(tolerance, (int, float)) and math.isfinite(tolerance)
                                      and MIN_TOLERANCE <= tolerance <= MAX_TOLERANCE):
        raise OptionError("tolerance", f"from {MIN_TOLERANCE:g} to {MAX_TOLERANCE:g} pixels", tolerance)


def open_source(source: str | os.PathLike[str], *, sound_only: bool = False) -> Source:
    """Read what the source is: a track file (read whole, it is small), a clip (its header only), or
    a sound (``sound_only``, or a sound file's extension: its length, from its header)."""
    path = Path(source)
    from .voice.sound import is_sound_file

    if (sound_only or is_sound_file(path)) and not is_track_file(path):
        return open_sound(path)
    if is_track_file(path):
        from .tracker import load_track

        track = load_track(path)
        # A track's frames are all transformed, whatever their times: bound them as well as its span.
        refuse_beyond_limit(len(track.frames), path)
        return Source(path, track.clip, track)
    with open_clip(path) as clip:
        return Source(path, clip.info)


def open_sound(path: Path) -> Source:
    """A sound to animate from its voice: as long as its sound, at the video's rate if it has one."""
    from .voice.options import sound_info

    return Source(path, sound_info(path, STILL_FPS), sound_only=True)


def source_inputs(source: Source) -> list[Path]:
    """Every file a run reads: the clip, an image sequence's frames, or a track file and the
    clip it names (which a side-by-side preview reads again)."""
    text = os.fspath(source.path)
    if is_sequence_pattern(text):
        return [source.path, *sequence_files(text)]
    if source.track is None:
        return [source.path]
    clip = Path(source.track.clip.path)
    return [source.path, clip, source.path.parent / clip, *sequence_files(os.fspath(clip))]


def _source_span(source: Source, window: Window) -> tuple[float, float]:
    """The first and last second of the source the window keeps."""
    if source.track is not None:
        first, last = source.track.frames[0].time, source.track.frames[-1].time
    else:
        first, last = 0.0, max(source.clip.frame_count - 1, 0) / source.fps
    start = first if window.start is None else max(first, window.start)
    end = last if window.end is None else min(last, window.end)
    return start, end


def check_span(source: Source, window: Window) -> tuple[float, float]:
    start, end = _source_span(source, window)
    known = source.track is not None or source.clip.frame_count > 0
    if known and end < start - 1e-9:
        first, last = _source_span(source, Window())
        if window.start is not None and window.start > last:
            raise OptionError("start", f"within the source, which ends at {last:.3f} s", window.start, path=source.path)
        raise OptionError("end", f"at or after the source's first frame ({first:.3f} s)", window.end, path=source.path)
    return start, max(start, end)


def model_inputs(model: FaceModel) -> list[Path]:
    """The file a model was read from, a built-in's packaged file included (an editable install
    keeps it in the checkout, where an output could reach it)."""
    if not model.source:
        return []
    if model.source in builtin_names():
        return [Path(os.fspath(builtin_path(model.source)))]
    return [Path(model.source)]


def planned_frames(source: Source, window: Window, fps: float | None) -> int:
    """Frames the animation will have on its timeline, from what is known before tracking."""
    start, end = _source_span(source, window)
    rate = source.fps if fps is None else fps
    return max(1, round((max(end - start, 0.0) + 1.0 / source.fps) * rate))


def refuse_beyond_limit(count: int, path: Path | str, unit: str = "frames") -> None:
    if count > MAX_FRAMES:
        raise UsageError(
            f"would make {count} {unit}; toonvec makes at most {MAX_FRAMES} in one run: pick a window with --start/--end",
            path=path,
        )


def default_output(source: Path, extensions: tuple[str, ...], directory: bool) -> Path:
    """Beside the clip: ``talk.mp4`` -> ``talk.json``; a track ``talk.mp4.track.json`` -> ``talk.json``."""
    name = source.name
    for ending in (".track.json", ".json"):
        if name.lower().endswith(ending):
            name = name[: -len(ending)]
            break
    stem = Path(name).stem if Path(name).suffix else name
    if directory:
        return source.with_name(f"{stem}_frames")
    extension = extensions[0]
    candidate = source.with_name(stem + extension)
    if os.path.realpath(candidate) == os.path.realpath(source):
        candidate = source.with_name(f"{stem}.toon{extension}")
    return candidate


def choose_format(output: str | os.PathLike[str] | None, source: str | os.PathLike[str],
                  format: str | None, options: Mapping[str, Any]) -> tuple[Path, Exporter, Any]:
    """Where to write, in which format, with which of its options (nothing is opened yet)."""
    if output is None:
        exporter = exporters()[format or "lottie"]
        path = default_output(Path(source), exporter.extensions, exporter.directory)
    else:
        path = Path(output)
        exporter = find_exporter(path, format)
        exporter.options_from(options)  # an option the format does not take is the first thing to say
        implied = path.suffix.lower()
        owner = next((e for e in exporters().values() if implied in e.extensions), None)
        if format is not None and owner is not None and implied not in exporter.extensions:
            raise UsageError(f"ends in {implied}, which is {owner.name}, but the format asked for is {exporter.name}; "
                             "make them agree", path=path)
    return path, exporter, exporter.options_from(options)


def check_output(path: Path, exporter: Exporter, options: Any, *, source: Source, inputs: list[Path],
                 force: bool) -> Output:
    """An output that is safe to write: it destroys no input, and replaces only what ``force`` allows."""
    check_output_path(path, force=force, inputs=inputs)
    if exporter.directory and path.is_symlink():
        raise UsageError("is a symbolic link; a frame folder is written as a real folder, choose another output",
                         path=path)
    if os.path.lexists(path) and path.is_dir() != exporter.directory:
        kind = "a folder" if exporter.directory else "a file"
        raise UsageError(f"exists and is not {kind}; choose another output", path=path)
    if exporter.directory and path.is_dir() and not is_toonvec_folder(path):
        raise UsageError("is a folder toonvec did not write; it is never replaced, choose another output", path=path)
    if getattr(options, "side_by_side", False) and source.track is not None:
        clip = Path(source.track.clip.path)
        if not (clip.exists() or is_sequence_pattern(os.fspath(clip))):
            raise TrackError("names a clip that is not there; a side-by-side preview needs it", path=source.path)
    return Output(path, exporter, options, replace=os.path.lexists(path))


def make_job(
    source: str | os.PathLike[str],
    output: str | os.PathLike[str] | None = None,
    *,
    format: str | None = None,
    model: str | os.PathLike[str] | FaceModel = "male",
    size: int | None = None,
    fps: float | None = None,
    start: float | None = None,
    end: float | None = None,
    face: int = 0,
    neutral_frame: int | None = None,
    partial: bool = False,
    force: bool = False,
    tracker: Tracker | None = None,
    audio: bool | None = None,
    mouth: str = "video",
    text: str | os.PathLike[str] | None = None,
    language: str = "en",
    **options: Any,
) -> Job:
    """Check everything a run will need and describe it; raises the first problem found.

    ``options`` are the format's own (``tolerance`` for Lottie, SVG and TGS,
    ``side_by_side`` for the MP4 preview, ``limit`` for TGS); one the format
    does not take is refused. ``audio``: see :func:`plan_sound`. Cheap checks come first: numbers, the format and
    its options, then the source's header, the model, and the output path. ``mouth``, ``text`` and
    ``language``: what drives the mouth (see :mod:`toonvec.voice`); a sound file is voice alone.
    """
    _check_numbers(size, fps, face, neutral_frame, options)
    window = check_window(start, end)
    from .voice.options import check_voice

    check_voice(mouth, text, language, source)
    sound_only = mouth == "voice"
    # A named output that exists is refused before the source is read; a default one comes from the source.
    opened = open_source(source, sound_only=sound_only) if output is None else None
    path, exporter, chosen = choose_format(output, source, format, options)
    if exporter.name == "tgs" and size not in (None, STICKER_SIZE):
        raise OptionError("size", f"{STICKER_SIZE} for a Telegram sticker (or left out)", size)
    if exporter.name == "lottie-html" and not (isinstance(chosen.player_url, str) and chosen.player_url.strip()):
        raise OptionError("player_url", "is needed by a lottie-html page: the URL of lottie-web's player script",
                          applies=False)
    if opened is None:
        check_output_path(path, force=force)
        opened = open_source(source, sound_only=sound_only)
    if opened.sound_only and getattr(chosen, "side_by_side", False):
        raise OptionError("side_by_side", "needs a video to show beside the cartoon; the voice alone has none",
                          applies=False)
    if text is not None and not Path(text).is_file():
        raise UsageError("is not there; --text names the transcript, a text file of the words spoken", path=text)
    if fps is None and opened.clip.fps > 0 and not MIN_FPS <= opened.clip.fps <= MAX_FPS:
        error = TrackError if opened.track is not None else ClipError
        raise error(f"plays at {opened.clip.fps:g} fps; toonvec writes {MIN_FPS:g}-{MAX_FPS:g} fps, so choose a rate "
                    "with --fps", path=opened.path)
    check_span(opened, window)
    count = planned_frames(opened, window, fps)
    refuse_beyond_limit(count, opened.path)
    face_model = model if isinstance(model, FaceModel) else load_model(model)
    inputs = [*source_inputs(opened), *model_inputs(face_model), *([] if text is None else [Path(text)])]
    chosen, sidecar = plan_sound(path, exporter, chosen, audio, opened)
    written = check_output(path, exporter, chosen, source=opened, inputs=inputs, force=force)
    beside = () if sidecar is None else (check_output(sidecar, exporters()["m4a"], exporters()["m4a"].options(),
                                                      source=opened, inputs=inputs, force=force),)
    return Job(opened, face_model, (written, *beside), window, size, fps, face, neutral_frame, partial, count,
               tracker, lost_sound(path, exporter, audio, opened), "voice" if opened.sound_only else mouth,
               None if text is None else Path(text), language)


def sound_clip(source: Source) -> Path | None:
    """The clip a run's sound comes from: the source clip, or the clip a track file names."""
    clip = source.path if source.track is None else Path(source.track.clip.path)
    return None if is_sequence_pattern(os.fspath(clip)) else clip


def lost_sound(path: Path, exporter: Exporter, audio: bool | None, source: Source) -> tuple[str, ...]:
    """A warning when an output that carries the sound by default (the preview, the page) will be
    silent because the clip a track file names is no longer there."""
    if audio is not None or "audio" not in exporter.option_names() or source.track is None:
        return ()
    clip = sound_clip(source)
    if clip is None or clip.is_file():
        return ()
    return (f"{path.name} has no sound: the clip the track file names ({clip}) is not there",)


def plan_sound(path: Path, exporter: Exporter, options: Any, audio: bool | None,
               source: Source) -> tuple[Any, Path | None]:
    """The format's options with the run's ``audio`` choice, and where the sound goes beside the output.

    ``audio`` None is each format's default: the MP4 preview and the page carry the clip's sound
    when it has one; nothing else does. True asks for it (beside a Lottie, SVG or frame output,
    as ``NAME.m4a``), and a clip without sound is then refused; False leaves it out.
    """
    from .formats.audio import EXTENSION, has_sound

    if audio is not None and not isinstance(audio, bool):
        raise OptionError("audio", "on or off (True or False)", audio)
    if exporter.name == "m4a" and audio is False:
        raise OptionError("audio", "cannot be off when the output is the sound itself", applies=False)
    if audio or exporter.name == "m4a":
        clip = sound_clip(source)
        if clip is None or not has_sound(clip):
            raise OptionError("audio", f"needs a clip with sound; {clip or source.path} has none", applies=False)
    names = exporter.option_names()
    sidecar = None
    if audio and exporter.name not in ("mp4", "m4a"):
        sidecar = path.with_name(path.name + EXTENSION) if exporter.directory else path.with_suffix(EXTENSION)
    if "audio" in names and audio is False:
        options = dataclasses.replace(options, audio=False)
    if "audio_file" in names:  # a page names the sound beside it only when this run writes it
        options = dataclasses.replace(options, audio_file="" if sidecar is None else sidecar.name)
    return options, sidecar
