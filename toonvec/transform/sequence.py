"""From a track to one pose per frame, including the frames without a face.

A frame without a face holds the last pose for ``hold_seconds``, then eases
back to neutral (smoothstep) over ``ease_seconds``; frames before the first
face show the neutral pose. The animation keeps the clip's length and timing.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

from ..contracts import Pose, Track
from ..model.facemodel import FaceModel
from .calibration import calibrate
from .transformer import FaceTransformer, TransformSettings, blend


@dataclass(frozen=True, slots=True)
class TimedPose:
    """A pose and the clip time (seconds) and frame index it belongs to."""

    index: int
    time: float
    pose: Pose
    found: bool


def track_poses(
    track: Track,
    model: FaceModel,
    settings: TransformSettings | None = None,
    *,
    neutral_frame: int | None = None,
) -> Iterator[TimedPose]:
    """One pose per observation of ``track``, in order."""
    settings = settings or TransformSettings()
    transformer = FaceTransformer(model, calibrate(track, neutral_frame=neutral_frame), settings)
    neutral = transformer.neutral()
    last: Pose | None = None
    last_time = 0.0
    for obs in track.frames:
        if obs.found:
            last, last_time = transformer.pose(obs), obs.time
            yield TimedPose(obs.index, obs.time, last, True)
            continue
        if last is None:
            yield TimedPose(obs.index, obs.time, neutral, False)
            continue
        gap = obs.time - last_time - settings.hold_seconds
        if gap <= 0:
            pose = last
        else:
            x = min(gap / settings.ease_seconds, 1.0) if settings.ease_seconds > 0 else 1.0
            pose = blend(last, neutral, x * x * (3.0 - 2.0 * x))
        yield TimedPose(obs.index, obs.time, pose, False)
