"""The stages tied together: clip or track file -> track -> poses -> drawings -> Animation.

Data flows one way. The track is the only thing held for the whole clip
(small: a few dozen points per frame); drawings are made on demand each time
an exporter starts a pass, so frame-sequence outputs stream.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Iterator
from dataclasses import dataclass, replace
from pathlib import Path

from .contracts import Animation, Drawing, Pose, Track
from .draw.face import draw_face
from .errors import UsageError
from .model.facemodel import FaceModel
from .transform import TimedPose, TransformSettings, track_poses

#: Output frame rates toonvec accepts.
MIN_FPS, MAX_FPS = 1.0, 120.0


@dataclass(frozen=True, slots=True)
class Timeline:
    """Which track pose each output frame shows: output frame k is at ``start + k / fps``."""

    fps: float
    start: float
    frame_count: int

    def time(self, k: int) -> float:
        return self.start + k / self.fps


def is_track_file(path: str | Path) -> bool:
    return str(path).lower().endswith(".json")


def load_source(path: str | Path, *, face: int = 0, progress: bool = False, partial: bool = False,
                start: float | None = None, end: float | None = None) -> Track:
    """A clip is tracked; a ``.json`` file is read as a saved track."""
    if is_track_file(path):
        from .track.trackfile import load_track

        track = load_track(path)
        if start is not None or end is not None:
            track = _window(track, start, end)
        return track
    from .track import track_clip

    return track_clip(path, face=face, progress=progress, partial=partial, start=start, end=end)


def _window(track: Track, start: float | None, end: float | None) -> Track:
    lo = -math.inf if start is None else start - 1e-9
    hi = math.inf if end is None else end + 1e-9
    frames = tuple(o for o in track.frames if lo <= o.time <= hi)
    if not frames:
        raise UsageError(f"no frame of the track lies between {start} s and {end} s", path=track.clip.path)
    return replace(track, frames=frames)


def timeline_for(track: Track, fps: float | None) -> Timeline:
    """Output timing: the clip's rate (or ``fps``), covering the track from its first frame to its last."""
    source_fps = track.clip.fps if track.clip.fps > 0 else 30.0
    rate = source_fps if fps is None else fps
    if not (isinstance(rate, (int, float)) and math.isfinite(rate) and MIN_FPS <= rate <= MAX_FPS):
        raise UsageError(f"--fps must be between {MIN_FPS:g} and {MAX_FPS:g}, not {fps}")
    first, last = track.frames[0].time, track.frames[-1].time
    duration = last - first + 1.0 / source_fps
    return Timeline(fps=float(rate), start=first, frame_count=max(1, round(duration * rate)))


def resample(poses: list[TimedPose], timeline: Timeline) -> list[Pose]:
    """For each output frame, the pose of the track frame nearest in time."""
    times = [p.time for p in poses]
    out: list[Pose] = []
    for k in range(timeline.frame_count):
        t = timeline.time(k)
        i = bisect.bisect_left(times, t)
        if i > 0 and (i == len(times) or t - times[i - 1] <= times[i] - t):
            i -= 1
        out.append(poses[i].pose)
    return out


def animation_from_track(
    track: Track,
    model: FaceModel,
    *,
    size: int | None = None,
    fps: float | None = None,
    settings: TransformSettings | None = None,
    neutral_frame: int | None = None,
    with_source: bool = False,
) -> Animation:
    """The cartoon animation of ``track`` drawn with ``model``."""
    timed = list(track_poses(track, model, settings, neutral_frame=neutral_frame))
    timeline = timeline_for(track, fps)
    poses = resample(timed, timeline)
    first = draw_face(model, poses[0], size=size)

    def frames() -> Iterator[Drawing]:
        # The drawer's operations depend on the model alone; the exporters that morph
        # (keyframes, resampling) check every frame against the first themselves.
        for k, pose in enumerate(poses):
            yield first if k == 0 else draw_face(model, pose, size=size)

    source = None
    if with_source and not is_track_file(track.clip.path):
        source = lambda: _source_frames(track, timeline)  # noqa: E731
    return Animation(
        width=first.width,
        height=first.height,
        fps=timeline.fps,
        frame_count=timeline.frame_count,
        frames=frames,
        title=model.name,
        source_frames=source,
    )


def _source_frames(track: Track, timeline: Timeline) -> Iterator[object]:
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
