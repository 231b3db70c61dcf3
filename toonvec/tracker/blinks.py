"""Blinks found in the lid gaps, measured against this person's own open eyes.

dlib's 68 points barely close at a blink (the lid gap falls to about 55-75 %
of open, not to 0), so the cartoon cannot copy the gap; it must know a blink
is happening. Following the eye aspect ratio method of Soukupová and Čech
(2016), a blink is a short, deep dip of the lid-gap/eye-width ratio (both eyes
averaged) against the eye's open level, judged over a window of frames:

* the open level is a high percentile (``OPEN_PERCENTILE``) of the ratio over
  the clip's reliable face frames, so it is this person's, at this distance;
* a run of frames below ``CLOSED_SHARE`` of it is a closure when, within
  ``WINDOW_SECONDS`` on each side, the eyes are open again (at least
  ``REOPEN_SHARE`` of the open level), the run's deepest ratio is at most
  ``DIP_SHARE`` of that local level (see the appearance below), and the run lasts at most
  ``MAX_CLOSED_SECONDS``. A run longer than ``BLINK_SECONDS`` must dip to
  ``LONG_DIP_SHARE``: in a blink the landmarks never see the lids meet (a
  tenth of a second at the bottom), so a short dip is judged by its shape,
  while a long closure shows its depth. A squint, a broad smile or a look
  down narrows the eyes for long and not as deep: it fails these tests;
* the eye's appearance is the second cue (``Observation.eye_contrast``: the
  grey-level spread of iris and sclera, which a lid covers with flat skin): a
  short dip at most ``CLEAR_DIP`` of the local level is a blink on the lids
  alone; a shallower one, up to ``DIP_SHARE``, only when the contrast around
  it falls to ``APPEARANCE_SHARE`` of the clip's median (a track without
  contrasts, an older file, takes every dip up to ``BLIND_DIP``);
* the blink's frames are the run grown while the ratio is below
  ``EDGE_SHARE`` of the local level (the lids' fall and rise), and each gets
  a closure 0..1 proportional to its depth, reaching 1 at ``FULL_SHARE`` of
  the dip: the deepest frames shut, the timing (fast close, slower open) is
  the person's.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from ..contracts import Observation
from .measures import eyes_ratio

OPEN_PERCENTILE = 80.0
CLOSED_SHARE = 0.8
REOPEN_SHARE = 0.85
DIP_SHARE = 0.8
CLEAR_DIP = 0.6
BLIND_DIP = 0.75
APPEARANCE_SHARE = 0.88
EDGE_SHARE = 0.92
FULL_SHARE = 0.75
WINDOW_SECONDS = 0.35
MAX_CLOSED_SECONDS = 1.5
BLINK_SECONDS = 0.4
LONG_DIP_SHARE = 0.5


@dataclass(frozen=True, slots=True)
class Blinks:
    """Detected blinks: their (first, last) frame indices, and each blink frame's closure (0 open .. 1 shut)."""

    ranges: tuple[tuple[int, int], ...] = ()
    closure: Mapping[int, float] = field(default_factory=dict)
    open_level: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "closure", MappingProxyType(dict(self.closure)))

    def during(self, index: int) -> bool:
        """Whether frame ``index`` is inside a blink (its lids falling, shut or rising)."""
        return any(first <= index <= last for first, last in self.ranges)


def detect_blinks(frames: Sequence[Observation], reliable: Sequence[bool]) -> Blinks:
    """Blinks in ``frames`` (see the module docstring); ``reliable`` marks the frames the open level trusts."""
    ratio = {k: eyes_ratio(o.points) for k, o in enumerate(frames) if o.found and _has_eyes(o)}
    trusted = [ratio[k] for k in ratio if reliable[k]] or list(ratio.values())
    if len(trusted) < 3:
        return Blinks()
    level = float(np.percentile(trusted, OPEN_PERCENTILE))
    contrast = {k: frames[k].eye_contrast for k in ratio if frames[k].eye_contrast > 0}
    seen = [contrast[k] for k in contrast if reliable[k]] or list(contrast.values())
    typical = float(np.median(seen)) if len(seen) >= 3 else 0.0
    ranges: list[tuple[int, int]] = []
    closure: dict[int, float] = {}
    for a, b in _runs([k for k in ratio if ratio[k] < CLOSED_SHARE * level]):
        length = frames[b].time - frames[a].time
        if length > MAX_CLOSED_SECONDS:
            continue
        before = _window(frames, ratio, a, -1)
        after = _window(frames, ratio, b, +1)
        sides = [max(side) for side in (before, after) if side]
        if not sides:
            continue
        local = min(sides)
        deepest = min(ratio[k] for k in range(a, b + 1))
        if local < REOPEN_SHARE * level or not _closed(deepest / local, length, contrast, typical, a, b):
            continue
        first, last = _grow(ratio, a, -1, local), _grow(ratio, b, +1, local)
        span = FULL_SHARE * (local - deepest)
        for k in range(first, last + 1):
            closure[frames[k].index] = float(np.clip((local - ratio[k]) / span, 0.0, 1.0))
        ranges.append((frames[first].index, frames[last].index))
    return Blinks(tuple(ranges), closure, level)


def _closed(depth: float, length: float, contrast: dict[int, float], typical: float, a: int, b: int) -> bool:
    """Whether a dip to ``depth`` of the local open level, ``length`` seconds long, is a closure."""
    if length > BLINK_SECONDS:
        return depth <= LONG_DIP_SHARE
    if depth <= CLEAR_DIP:
        return True
    if typical <= 0:
        return depth <= BLIND_DIP
    near = [contrast[k] for k in range(a - 1, b + 2) if k in contrast]
    return depth <= DIP_SHARE and bool(near) and min(near) <= APPEARANCE_SHARE * typical


def _has_eyes(obs: Observation) -> bool:
    return all(n in obs.points for n in ("3.1", "3.2", "3.3", "3.4", "3.7", "3.8", "3.11", "3.12"))


def _runs(positions: list[int]) -> list[tuple[int, int]]:
    """Consecutive positions grouped into (first, last) runs."""
    runs: list[tuple[int, int]] = []
    for k in positions:
        if runs and runs[-1][1] == k - 1:
            runs[-1] = (runs[-1][0], k)
        else:
            runs.append((k, k))
    return runs


def _window(frames: Sequence[Observation], ratio: dict[int, float], edge: int, step: int) -> list[float]:
    """Ratios of the face frames within ``WINDOW_SECONDS`` beyond ``edge`` (one side), up to a gap."""
    out, k = [], edge + step
    while k in ratio and abs(frames[k].time - frames[edge].time) <= WINDOW_SECONDS:
        out.append(ratio[k])
        k += step
    return out


def _grow(ratio: dict[int, float], edge: int, step: int, local: float) -> int:
    """``edge`` moved outward over the frames whose lids are still falling or rising."""
    while edge + step in ratio and ratio[edge + step] < EDGE_SHARE * local:
        edge += step
    return edge
