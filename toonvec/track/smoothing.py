"""One Euro smoothing (Casiez, Roussel and Vogel, CHI 2012) for tracked points and head pose.

The One Euro filter is a first-order low-pass filter whose cutoff rises with the signal's
speed: ``cutoff = min_cutoff + beta * |speed|``. A still face is smoothed hard (jitter drops),
while a fast, real motion opens the filter so it passes with little lag. Speeds are measured
in face units per second (inter-ocular distances for points, degrees for angles), so one set
of parameters works at any resolution.

Eyelids and pupils get settings of their own: a blink lasts three or four frames, and the
general point settings would flatten it. Each point is one signal (x and y share a cutoff,
driven by the point's speed); each angle is one signal. A gap (a frame without a face) resets
the filters, so nothing is carried across a cut. Time steps come from the frames' own times,
so variable-frame-rate clips are filtered correctly.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields, replace

import numpy as np

from toonvec.errors import UsageError


@dataclass(frozen=True, slots=True)
class OneEuroSettings:
    """min_cutoff (Hz) sets smoothing at rest; beta (Hz per unit/s) how fast it opens; d_cutoff (Hz) smooths the speed."""

    min_cutoff: float
    beta: float
    d_cutoff: float = 1.0


@dataclass(frozen=True, slots=True)
class Smoothing:
    """Settings per signal group; ``enabled=False`` leaves the raw tracker output."""

    points: OneEuroSettings = field(default_factory=lambda: OneEuroSettings(1.0, 2.0, 1.0))
    eyes: OneEuroSettings = field(default_factory=lambda: OneEuroSettings(2.5, 8.0, 4.0))
    pose: OneEuroSettings = field(default_factory=lambda: OneEuroSettings(0.6, 0.02, 1.0))
    enabled: bool = True

    def as_mapping(self) -> dict[str, float]:
        """Flat ``group.parameter -> value`` form, as stored in ``Track.smoothing`` and track files."""
        out: dict[str, float] = {"enabled": 1.0 if self.enabled else 0.0}
        for group in ("points", "eyes", "pose"):
            settings = getattr(self, group)
            for f in fields(OneEuroSettings):
                out[f"{group}.{f.name}"] = float(getattr(settings, f.name))
        return out

    @classmethod
    def from_mapping(cls, values: Mapping[str, float]) -> Smoothing:
        """Defaults overridden by ``values`` (keys as in :meth:`as_mapping`); unknown keys are refused."""
        result = cls()
        for key, value in values.items():
            if not isinstance(value, (int, float)) or isinstance(value, bool) and key != "enabled":
                raise UsageError(f"smoothing {key!r} must be a number, not {value!r}")
            if key == "enabled":
                result = replace(result, enabled=bool(value))
                continue
            group, _, name = key.partition(".")
            if group not in ("points", "eyes", "pose") or name not in {f.name for f in fields(OneEuroSettings)}:
                raise UsageError(f"unknown smoothing setting {key!r}; known: {', '.join(sorted(cls().as_mapping()))}")
            if not math.isfinite(value) or value < 0 or (name != "beta" and value == 0):
                raise UsageError(f"smoothing {key} must be a finite number above 0 (beta may be 0), not {value}")
            result = replace(result, **{group: replace(getattr(result, group), **{name: float(value)})})
        return result


def _alpha(cutoff: np.ndarray | float, dt: float) -> np.ndarray | float:
    """Smoothing factor of a first-order low-pass with this cutoff at this time step."""
    tau = 1.0 / (2.0 * math.pi * cutoff)
    return 1.0 / (1.0 + tau / dt)


class OneEuroFilter:
    """One Euro filter over ``n`` signals of dimension ``d`` at once (values shaped (n, d)).

    ``scale`` divides the speed before ``beta`` applies, so speeds are in face units.
    """

    def __init__(self, settings: OneEuroSettings, scale: float = 1.0) -> None:
        self.settings = settings
        self.scale = scale
        self._value: np.ndarray | None = None
        self._speed: np.ndarray | None = None
        self._time: float | None = None

    def reset(self) -> None:
        """Forget the past (after a gap or a cut)."""
        self._value = None
        self._speed = None
        self._time = None

    def __call__(self, value: np.ndarray, time: float) -> np.ndarray:
        value = np.asarray(value, dtype=np.float64)
        if value.ndim == 1:
            value = value[:, None]
        if self._value is None or self._time is None or time <= self._time:
            # First sample (or a time that does not advance): nothing to filter against.
            self._value = value.copy()
            self._speed = np.zeros(value.shape[0])
            self._time = time
            return value.copy()
        s = self.settings
        dt = time - self._time
        raw_speed = np.linalg.norm(value - self._value, axis=-1) / dt / self.scale
        assert self._speed is not None
        speed = self._speed + _alpha(s.d_cutoff, dt) * (raw_speed - self._speed)
        cutoff = s.min_cutoff + s.beta * np.abs(speed)
        a = _alpha(cutoff, dt)[:, None]
        smoothed = self._value + a * (value - self._value)
        self._value, self._speed, self._time = smoothed, speed, time
        return smoothed.copy()
