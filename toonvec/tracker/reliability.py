"""How far to trust each frame's expression: dark, unsure and just-found faces draw less of it.

A face that fades in from black is found in the first dark frames, but its
landmarks there are poor: drawn as they are, a calm face scowls for half a
second. The tracker knows: each observation carries the face's exposure and a
confidence. Each face frame gets a weight 0..1, the smallest of

* its exposure against the clip's median face exposure, 0 at or below
  ``exposure_none`` and 1 from ``exposure_full`` (a smoothstep between);
* its confidence, likewise between ``confidence_none`` and ``confidence_full``;
* the time since the face appeared after frames without one, over
  ``appear_seconds``, so the cartoon eases into a face that was just found
  instead of snapping to it (a face in the clip's first frame has nothing to
  ease from).

The sequence draws ``blend(previous pose, this pose, weight)``: a weight of 1
is the frame as measured, 0 holds what was shown (the neutral pose before the
first face). A track without exposures (older track files) is judged on its
confidence alone.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..contracts import Observation


@dataclass(frozen=True, slots=True)
class ReliabilitySettings:
    """The ramps of the module docstring (shares of the median exposure; confidences; seconds)."""

    exposure_none: float = 0.5
    exposure_full: float = 0.9
    confidence_none: float = 0.55
    confidence_full: float = 0.8
    appear_seconds: float = 0.2


def expression_weights(frames: Sequence[Observation], settings: ReliabilitySettings | None = None) -> list[float]:
    """One weight per frame (0 for a frame without a face); see the module docstring."""
    s = settings or ReliabilitySettings()
    exposures = [o.exposure for o in frames if o.found]
    typical = float(np.median(exposures)) if exposures else 0.0
    weights: list[float] = []
    appeared: float | None = None  # when the face came back after missing frames
    for k, obs in enumerate(frames):
        if not obs.found:
            weights.append(0.0)
            appeared = None
            continue
        if k > 0 and not frames[k - 1].found:
            appeared = obs.time
        w = _ramp(obs.confidence, s.confidence_none, s.confidence_full)
        if typical > 0:
            w = min(w, _ramp(obs.exposure / typical, s.exposure_none, s.exposure_full))
        if appeared is not None and s.appear_seconds > 0:
            w = min(w, _ramp(obs.time - appeared, 0.0, s.appear_seconds))
        weights.append(w)
    return weights


def _ramp(value: float, none: float, full: float) -> float:
    """0 at or below ``none``, 1 at or above ``full``, a smoothstep between."""
    if value >= full:
        return 1.0
    if value <= none or full <= none:
        return 0.0
    x = (value - none) / (full - none)
    return x * x * (3.0 - 2.0 * x)

#: A face at least this share of the clip's median face exposure counts as well exposed.
EXPOSED_SHARE = 0.9


def well_exposed(frames: tuple[Observation, ...] | list[Observation]) -> list[bool]:
    """Per frame: a face at least ``EXPOSED_SHARE`` of the clip's median face exposure (False without a face)."""
    faces = [obs.exposure for obs in frames if obs.found]
    typical = float(np.median(faces)) if faces else 0.0
    return [obs.found and obs.exposure >= EXPOSED_SHARE * typical for obs in frames]
