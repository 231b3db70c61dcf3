"""One pose per output frame from the voice: the cues' mouth shapes and the face's own motion.

A shape is reached over ``TRANSITION`` after its cue starts (the cues already lead their sounds),
so the mouth moves as drawn, not in jumps. With a clip (``mouth="both"``) the tracked pose keeps
everything but what the voice knows better: the voice's closures close the lips, its rounded
shapes narrow and push them, its f and v tuck the lower lip; how far the mouth opens stays the
video's, so a mumbled m still closes and a shout still opens wide. A closure shuts the lips where
the video's come closest, near the voice's (:mod:`toonvec.voice.closures`).

Each pose carries the letter it shows (``Pose.viseme``), so a rig's viseme layers are chosen by
the cue; in ``both``, only where the voice sets the shape (closures, rounding, teeth).
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence

import numpy as np

from ..contracts import MouthCue, Pose
from ..model.facemodel import MAX_YAW, FaceModel
from ..transform.sequence import TimedPose
from ..transform.transformer import set_opening
from .closures import placed_closures
from .letters import SHUT
from .motion import BROW, FaceMotion
from .shapes import SHAPES, MouthShape, mixed, rest_gap, shape_mouth

#: Time to reach a cue's shape from the one before (seconds).
TRANSITION = 0.06
#: A closure over a clip (``both``) brings the lips this near (share of the mouth's width): under what
#: toonvec reads as shut (``letters.SHUT``; the lips' lines meet); a video's mouth already as shut keeps
#: its own opening, the video's amplitude (shutting it to 0 put obama2s's m below his resting lips).
CLOSED = 0.9 * SHUT
BROWS = ("4.1", "4.2", "4.3", "4.4", "4.3a", "4.4a", "4.5", "4.6")
LIDS = (("3.2", "3.4"), ("3.1", "3.3"))


class CueReader:
    """The mouth shape showing at a time, eased from the cue before."""

    def __init__(self, cues: Sequence[MouthCue], rest: float) -> None:
        self.cues, self.rest = tuple(cues), rest
        self.starts = np.array([c.start for c in cues]) if cues else np.zeros(0)

    def letter(self, t: float) -> str:
        k = int(np.searchsorted(self.starts, t + 1e-9, side="right")) - 1
        return self.cues[k].value if 0 <= k < len(self.cues) and t < self.cues[k].end + 1e-9 else "X"

    def shape(self, t: float) -> MouthShape:
        k = int(np.searchsorted(self.starts, t + 1e-9, side="right")) - 1
        if k < 0 or k >= len(self.cues):
            return SHAPES["X"]
        now = SHAPES[self.cues[k].value]
        if k == 0 or TRANSITION <= 0:
            return now
        into = (t - self.cues[k].start) / TRANSITION
        return now if into >= 1.0 else mixed(SHAPES[self.cues[k - 1].value], now, into, self.rest)


def voice_poses(model: FaceModel, cues: Sequence[MouthCue], motion: FaceMotion, fps: float, count: int, *,
                jaw_share: float, start: float = 0.0) -> Iterator[TimedPose]:
    """``count`` poses, frame k at ``start + k / fps`` seconds of the sound."""
    neutral = model.points
    reader = CueReader(cues, rest_gap(neutral))
    brow = BROW * model.inter_ocular
    for k in range(count):
        t = k / fps
        points = dict(neutral)
        shape_mouth(points, neutral, reader.shape(t), jaw_share)
        closure, rise, roll, turn = motion.at(t)
        for upper, lower in LIDS:
            shut = (neutral[lower][1] - neutral[upper][1]) * closure / 2.0
            points[upper] = (neutral[upper][0], neutral[upper][1] + shut)
            points[lower] = (neutral[lower][0], neutral[lower][1] - shut)
        for name in BROWS:
            points[name] = (neutral[name][0], neutral[name][1] - brow * rise)
        pose = Pose(points, turn=model.turn_for_yaw(turn * MAX_YAW), roll=roll, viseme=reader.letter(t))
        yield TimedPose(k, start + t, pose, True)


def voiced_track(timed: Iterable[TimedPose], model: FaceModel, cues: Sequence[MouthCue], *, jaw_share: float,
                 start: float = 0.0) -> Iterator[TimedPose]:
    """The tracked poses with the voice's closures, rounding and teeth (``mouth="both"``)."""
    neutral = model.points
    reader = CueReader(cues, rest_gap(neutral))
    for item, letter in placed_closures(timed, reader.letter, cues, start):
        if not letter or letter not in "AEFG":
            yield item
            continue
        points = dict(item.pose.points)
        gap = points["2.3"][1] - points["2.2"][1]
        width = max(points["8.3"][0] - points["8.4"][0], 1e-9)
        shape = SHAPES[letter]
        shape_mouth(points, neutral, shape, jaw_share)
        if letter == "A":  # shut: what reads as shut, or the video's opening if it is less
            share = min(gap / width, CLOSED)
        else:  # the video's opening, at least the teeth's for f and v
            share = max(gap / width, shape.gap if letter == "G" else 0.0)
        set_opening(points, share * (points["8.3"][0] - points["8.4"][0]), jaw_share)
        yield TimedPose(item.index, item.time, Pose(points, item.pose.turn, item.pose.roll, viseme=letter), item.found)
