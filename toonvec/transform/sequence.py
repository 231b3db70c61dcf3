"""From a track to one pose per frame, including the frames without a face.

A frame without a face holds the last pose for ``hold_seconds``, then eases
back to neutral (smoothstep) over ``ease_seconds``; frames before the first
face show the neutral pose. The animation keeps the clip's length and timing.

On a face frame the sequence adds what one frame cannot know: the blinks
(``blinks``: the lids shut however little the landmarks close), a gaze that
holds its last reliable position while an eye is in a blink or nearly shut
(the pupil finder then sees lid, not iris), and the frame's reliability
(``reliability``: a dark, unsure or just-found face eases from the pose shown
before instead of drawing noise). The lips' opening is the exception: the
inner lips are the face's largest, highest-contrast gap and dlib finds them in
a dark frame (obama2s frames 13-21 really show parted lips and teeth), while
brows, lids and mouth corners are where its dark-frame noise draws a scowl;
an eased frame keeps the measured opening.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

from ..contracts import Observation, Pose, Track
from ..model.facemodel import FaceModel
from ..tracker.blinks import Blinks, detect_blinks
from ..tracker.measures import eye_ratio
from ..tracker.reliability import expression_weights, well_exposed
from .calibration import calibrate
from .transformer import FaceTransformer, TransformSettings, blend, set_opening

#: An eye below this share of the open level is nearly shut: its pupil is not trusted.
NEARLY_SHUT = 0.6
PUPILS = ("3.6", "3.5")  # right, left: the order of measures.EYES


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
    blinks = detect_blinks(track.frames, well_exposed(track.frames))
    weights = expression_weights(track.frames, settings.reliability)
    shown, gaze = neutral, {name: neutral.points[name] for name in PUPILS}
    last: Pose | None = None
    last_time = 0.0
    for obs, weight in zip(track.frames, weights):
        if obs.found:
            pose = transformer.pose(obs, blinks.closure.get(obs.index, 0.0))
            held = _gaze_held(obs, blinks)
            pose = Pose({**pose.points, **{n: gaze[n] for n in PUPILS if held[n]}}, pose.turn, pose.roll)
            if weight < 1.0:
                eased = blend(shown, pose, weight)
                points = dict(eased.points)
                set_opening(points, pose.points["2.3"][1] - pose.points["2.2"][1], settings.jaw_share)
                pose = Pose(points, eased.turn, eased.roll)
            gaze.update({n: pose.points[n] for n in PUPILS if not held[n]})
            shown, last, last_time = pose, pose, obs.time
            yield TimedPose(obs.index, obs.time, pose, True)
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
        shown = pose
        yield TimedPose(obs.index, obs.time, pose, False)


def _gaze_held(obs: Observation, blinks: Blinks) -> dict[str, bool]:
    """Per pupil: hold the last reliable gaze (in a blink, or the eye nearly shut)."""
    blinking = blinks.during(obs.index)
    return {name: blinking or (blinks.open_level > 0 and eye_ratio(obs.points, eye) < NEARLY_SHUT * blinks.open_level)
            for eye, name in enumerate(PUPILS)}
