"""A clip's poses held as arrays: what an animation keeps between transforming and drawing.

A :class:`Pose` is a dict of 72 named tuples, about 6 KB of Python objects a frame (216 MB at
36,000 frames); the same numbers as one float64 array are 1.2 KB a frame. The poses are
collected straight from the transformer's stream, so the objects never exist all at once, and a
frame's :class:`Pose` is made again, with the same values, when it is drawn.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from ..contracts import Pose
from .sequence import TimedPose


@dataclass(frozen=True, slots=True)
class PoseSeries:
    """``len(times)`` poses: ``points[i, j]`` is point ``names[j]`` of pose i, shown at ``times[i]`` seconds."""

    names: tuple[str, ...]
    times: np.ndarray
    points: np.ndarray
    turn: np.ndarray
    roll: np.ndarray
    #: Each pose's cued viseme letter ("": none), or None when no pose has one (a clip's).
    visemes: tuple[str, ...] | None = None

    def __len__(self) -> int:
        return len(self.times)

    def pose(self, i: int) -> Pose:
        """Pose ``i`` as the transformer gave it."""
        return Pose(dict(zip(self.names, map(tuple, self.points[i].tolist()))),
                    turn=float(self.turn[i]), roll=float(self.roll[i]),
                    viseme="" if self.visemes is None else self.visemes[i])

    def nearest(self, times: np.ndarray) -> np.ndarray:
        """For each of ``times``, the pose nearest in time (the earlier one on a tie)."""
        i = np.searchsorted(self.times, times, side="left")
        last = len(self.times)
        earlier = (i > 0) & ((i == last) | (times - self.times[np.maximum(i - 1, 0)]
                                            <= self.times[np.minimum(i, last - 1)] - times))
        return np.where(earlier, i - 1, i)


def pose_series(timed: Iterable[TimedPose], names: Sequence[str], count: int) -> PoseSeries:
    """The first ``count`` poses of ``timed`` (a stream), as arrays of the points ``names``."""
    names = tuple(names)
    times, turn, roll = np.empty(count), np.empty(count), np.empty(count)
    points = np.empty((count, len(names), 2))
    visemes = [""] * count
    n = 0
    for n, item in enumerate(timed, start=1):
        if n > count:
            raise ValueError(f"more than the {count} poses announced")
        p = item.pose
        times[n - 1], turn[n - 1], roll[n - 1] = item.time, p.turn, p.roll
        points[n - 1] = [p.points[name] for name in names]
        visemes[n - 1] = p.viseme
    if n != count:
        raise ValueError(f"{n} poses where {count} were announced")
    return PoseSeries(names, times, points, turn, roll, tuple(visemes) if any(visemes) else None)
