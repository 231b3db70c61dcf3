"""The stages tied together: a job in, reports out.

    source -> Track (tracked now, or replayed from a track file)
           -> Pose per frame -> Drawing per output frame (an Animation)
           -> one ExportReport per output

Data flows one way. The track is the only thing held for the whole clip
(small: a few dozen points per frame); drawings are made on demand each time
an exporter starts a pass, so frame-sequence outputs stream. The job was
checked when it was made (:func:`toonvec.job.make_job`); what can only be known
once the clip is decoded (its real timeline) is checked here, before drawing.
"""

from __future__ import annotations

import math
import os
import warnings
from collections.abc import Callable, Iterator, Mapping
from contextlib import ExitStack
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from .atomic import placed
from .contracts import Animation, Drawing, ExportReport, MouthCue, Track
from .draw.face import draw_face
from .errors import OptionError
from .job import (
    MAX_FPS,
    MAX_FRAMES,
    MIN_FPS,
    STILL_FPS,
    Job,
    Source,
    Window,
    open_source,
    refuse_beyond_limit,
)
from .model.facemodel import FaceModel
from .progress import Progress
from .tracker.backend import Tracker
from .tracker.window import window as limit_to
from .transform import TransformSettings, track_poses
from .transform.series import PoseSeries, pose_series

if TYPE_CHECKING:
    from .voice.listen import Heard


@dataclass(frozen=True, slots=True)
class Timeline:
    """Which track pose each output frame shows: output frame k is at ``start + k / fps``."""

    fps: float
    start: float
    frame_count: int

    def time(self, k: int) -> float:
        return self.start + k / self.fps


def track_source(source: Source, window: Window = Window(), *, face: int = 0, partial: bool = False,
                 progress: bool = False, smoothing: Mapping[str, float] | bool | None = None,
                 tracker: Tracker | None = None) -> Track:
    """The source's track within ``window``: a track file's frames, or the clip tracked now.

    ``smoothing`` (see :func:`toonvec.tracker.track_clip`) applies to a clip; a track file keeps its own.
    """
    if source.track is not None:
        return limit_to(source.track, window.start, window.end, source=source.path)
    from .tracker import track_clip

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a partial clip's warning travels in Track.warnings
        return track_clip(source.path, face=face, smoothing=smoothing, progress=progress, partial=partial,
                          start=window.start, end=window.end, tracker=tracker, max_frames=MAX_FRAMES)


def load_source(path: str | os.PathLike[str], **options: Any) -> Track:
    """The track of a clip or track file (``options`` as for :func:`track_source`)."""
    return track_source(open_source(path), **options)


def timeline_for(track: Track, fps: float | None) -> Timeline:
    """Output timing: the clip's rate (or ``fps``), covering the track from its first frame to its last."""
    source_fps = track.clip.fps if track.clip.fps > 0 else STILL_FPS
    rate = source_fps if fps is None else fps
    if not (isinstance(rate, (int, float)) and math.isfinite(rate) and MIN_FPS <= rate <= MAX_FPS):
        raise OptionError("fps", f"between {MIN_FPS:g} and {MAX_FPS:g} frames per second", rate)
    first, last = track.frames[0].time, track.frames[-1].time
    duration = last - first + 1.0 / source_fps
    return Timeline(fps=float(rate), start=first, frame_count=max(1, round(duration * rate)))


def resample(poses: PoseSeries, timeline: Timeline) -> np.ndarray:
    """For each output frame, which pose of the track (the frame nearest in time) it shows."""
    return poses.nearest(timeline.start + np.arange(timeline.frame_count) / timeline.fps)


def animation_from_track(
    track: Track,
    model: FaceModel,
    *,
    size: int | None = None,
    fps: float | None = None,
    settings: TransformSettings | None = None,
    neutral_frame: int | None = None,
    with_source: bool = False,
    voice: Heard | None = None,
) -> Animation:
    """The cartoon animation of ``track`` drawn with ``model``.

    ``with_source`` lets the animation read the input frames again (for a
    side-by-side preview) from the clip the track names. ``voice`` (the clip's sound, heard):
    its closures, rounding and teeth on the tracked mouth (``mouth="both"``).
    """
    timeline = timeline_for(track, fps)
    timed = track_poses(track, model, settings, neutral_frame=neutral_frame)
    if voice is not None:
        from .voice.poses import voiced_track

        timed = voiced_track(timed, model, voice.cues, jaw_share=(settings or TransformSettings()).jaw_share,
                             start=timeline.start)
    # Held as arrays (1.2 KB a frame), not as Pose objects (6 KB): see transform/series.py.
    poses = pose_series(timed, tuple(model.points), len(track.frames))
    shown = resample(poses, timeline).tolist()

    def source_frames() -> Iterator[np.ndarray]:
        return _source_frames(track, timeline)

    return animation_of(poses, shown, model, timeline, size=size, clip=track.clip.path,
                        source_frames=source_frames if with_source else None)


def animation_of(poses: PoseSeries, shown: list[int], model: FaceModel, timeline: Timeline, *, size: int | None,
                 clip: str, source_frames: Callable[[], Iterator[np.ndarray]] | None = None,
                 cues: tuple[MouthCue, ...] | None = None) -> Animation:
    """The animation showing pose ``shown[k]`` of ``poses`` at output frame k; its mouth cues are
    ``cues``, else read off the poses' mouths."""
    first = draw_face(model, poses.pose(shown[0]), size=size)

    def frames() -> Iterator[Drawing]:
        return frame_range(0, len(shown))

    def frame_range(start: int, stop: int) -> Iterator[Drawing]:
        # The drawer's operations depend on the model alone; the exporters that morph
        # (keyframes, resampling) check every frame against the first themselves. A frame
        # showing the same pose as the one before (a higher output rate) is the same drawing.
        drawing, last = first, shown[0]
        for i in shown[max(0, start) : stop]:
            if i != last:
                drawing, last = draw_face(model, poses.pose(i), size=size), i
            yield drawing

    def mouth_cues() -> tuple[MouthCue, ...]:
        if cues is not None:
            return cues
        from .voice.letters import cues_of, mouth_letters

        return cues_of(mouth_letters(poses.points[shown], poses.names, model.points), timeline.fps)

    return Animation(
        width=first.width,
        height=first.height,
        fps=timeline.fps,
        frame_count=timeline.frame_count,
        frames=frames,
        frame_range=frame_range,
        title=model.name,
        source_frames=source_frames,
        clip=clip,
        start=timeline.start,
        mouth_cues=mouth_cues,
    )


def animation_from_voice(heard: Heard, model: FaceModel, *, size: int | None = None, fps: float | None = None,
                         start: float = 0.0, source_fps: float = 0.0,
                         settings: TransformSettings | None = None) -> Animation:
    """The animation of a voice alone: the cues' mouth and the face's motion, ``fps`` frames a second
    (default: the clip's rate, else :data:`STILL_FPS`); frame 0 is ``start`` seconds into the sound."""
    from .voice.poses import voice_poses

    rate = float(fps if fps is not None else source_fps if source_fps > 0 else STILL_FPS)
    timeline = Timeline(rate, start, max(1, round(heard.duration * rate)))
    refuse_beyond_limit(timeline.frame_count, heard.path)
    timed = voice_poses(model, heard.cues, heard.motion, rate, timeline.frame_count,
                        jaw_share=(settings or TransformSettings()).jaw_share, start=start)
    poses = pose_series(timed, tuple(model.points), timeline.frame_count)
    return animation_of(poses, held_poses(poses), model, timeline, size=size, clip=heard.path, cues=heard.cues)


def held_poses(poses: PoseSeries) -> list[int]:
    """Each frame's pose, or the frame before's where the two are the same: a face holding still
    (a pause, with the head between moves) is drawn once, not once a frame (a fifth of a minute's
    speech)."""
    same = ((poses.points[1:] == poses.points[:-1]).all(axis=(1, 2)) & (poses.turn[1:] == poses.turn[:-1])
            & (poses.roll[1:] == poses.roll[:-1]))
    if poses.visemes is not None:
        same &= np.array([a == b for a, b in zip(poses.visemes[1:], poses.visemes[:-1], strict=True)], dtype=bool)
    shown = list(range(len(poses)))
    for k in np.flatnonzero(same).tolist():
        shown[k + 1] = shown[k]
    return shown


def _source_frames(track: Track, timeline: Timeline) -> Iterator[np.ndarray]:
    """The input frame nearest each output frame's time, read again from the clip."""
    from .clip import open_clip

    with open_clip(track.clip.path, partial=True) as clip:
        frames = iter(clip)
        current = next(frames, None)
        if current is None:
            return
        upcoming = next(frames, None)
        for k in range(timeline.frame_count):
            t = timeline.time(k)
            while upcoming is not None and abs(upcoming.time - t) <= abs(current.time - t):
                current, upcoming = upcoming, next(frames, None)
            yield current.image


def hear(job: Job) -> Heard:
    """The voice of the job's source (or of the clip a track file names), within its window."""
    from .voice.listen import listen

    clip = job.source.path if job.source.track is None else job.source.track.clip.path
    return listen(clip, start=job.window.start, end=job.window.end, text=job.text, language=job.language)


def run(job: Job, *, progress: bool = False) -> tuple[ExportReport, ...]:
    """Track (or replay), transform, draw and write every output of ``job``; one report per output."""
    model_warnings = getattr(job.model, "warnings", ())  # a rig's: parts missing, elements not drawn
    if job.mouth == "voice":
        heard = hear(job)
        animation = animation_from_voice(heard, job.model, size=job.size, fps=job.fps,
                                         start=job.window.start or 0.0, source_fps=job.source.clip.fps)
        return write_outputs(job, animation, heard.warnings + model_warnings + job.warnings, (), (), progress)
    heard = hear(job) if job.mouth == "both" else None
    track = track_source(job.source, job.window, face=job.face, partial=job.partial, progress=progress,
                         tracker=job.tracker)
    # A clip's timestamps may stretch its timeline far beyond its frame count: count again.
    refuse_beyond_limit(timeline_for(track, job.fps).frame_count, job.source.path)
    with_source = any(getattr(o.options, "side_by_side", False) for o in job.outputs)
    animation = animation_from_track(track, job.model, size=job.size, fps=job.fps,
                                     neutral_frame=job.neutral_frame, with_source=with_source, voice=heard)
    # The observations (8 KB a frame, 290 MB at 36,000 frames) are not needed past the poses:
    # keep what the reports say and let them go before the outputs are written.
    warnings = track.warnings + model_warnings + job.warnings + (() if heard is None else heard.warnings)
    blinks, unreliable = track.blinks, track.unreliable
    del track
    return write_outputs(job, animation, warnings, blinks, unreliable, progress)


def write_outputs(job: Job, animation: Animation, warnings: tuple[str, ...], blinks: tuple[tuple[int, int], ...],
                  unreliable: tuple[tuple[int, int], ...], progress: bool) -> tuple[ExportReport, ...]:
    """Every output of ``job`` from ``animation``; one report each."""
    reports = []
    # Every output is written under its private name before any is put in place, so a run that
    # fails part-way (the sound beside a Lottie on a full disk) leaves none of them.
    with ExitStack() as outputs:
        for output in job.outputs:
            private = outputs.enter_context(placed(output.path, replace=output.replace,
                                                   directory=output.exporter.directory))
            with Progress(animation.frame_count, progress, output.exporter.name) as bar:
                report = output.exporter.export(animation, private, output.options, bar.update)
            reports.append(replace(report, path=str(output.path), warnings=warnings, blinks=blinks,
                                   unreliable=unreliable))
    return tuple(reports)
