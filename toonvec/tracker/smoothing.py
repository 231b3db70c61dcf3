"""One Euro smoothing (Casiez, Roussel and Vogel, CHI 2012) for tracked points and head pose.

The One Euro filter is a first-order low-pass filter whose cutoff rises with the signal's
speed: ``cutoff = min_cutoff + beta * |speed|``. A still face is smoothed hard (jitter drops),
while a fast, real motion opens the filter so it passes with little lag. Speeds are measured
in face units per second (the distance between the eye centres for points, degrees for angles),
so one set of parameters works at any resolution.

Points are smoothed in the head's own frame. Each frame's points are split into the head's
rigid motion (a similarity transform fitted to the backend's rigid points, ``Observation.rigid``:
brows, eyes and nose, against the first frame of the run) and the points' shape in that frame.
The motion is estimated from many points, so it is already steady and is filtered lightly
(``head``); the shape, where the landmark model's jitter lives, is filtered hard (``points``). A moving head therefore does not drag its features behind it.

Eyelids and pupils get settings of their own (``eyes``): a blink lasts three or four frames,
and the general point settings would flatten it. Each eye's lids are split into their midpoint,
filtered with the pupils, and their gap (upper to lower lid), filtered on its own with the
filter opened ``LID_GAP_BETA`` times faster: the gap's jitter is small next to a blink's
travel, and a blink is the fastest thing a face does (a third of a second), so the gap's own
speed lets the dip through at nearly its raw depth while the lids' shared position stays calm. The mouth (``mouth``) moves fast in speech
and gets its own too. Each point is one signal (x and y share a
cutoff, driven by the point's speed); each angle is one signal (``pose``). A gap (a frame
without a face) resets the filters, so nothing is carried across a cut. Time steps come from
the frames' own times, so variable-frame-rate clips are filtered correctly. What it returns
holds its points packed (:mod:`toonvec.tracker.packed`): a clip's frames are all kept.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields, replace

import numpy as np

from toonvec.contracts import Observation, Point
from toonvec.errors import UsageError
from toonvec.geometry import as_complex, similarity_gain
from toonvec.tracker.names import EYE_NAMES, MOUTH_NAMES, POINT_NAMES
from toonvec.tracker.packed import POINT_OFFSETS, NamedPoints

GROUPS = ("points", "eyes", "mouth", "head", "pose")
#: The lid gap's filter opens this many times faster with speed than the ``eyes`` group's.
LID_GAP_BETA = 4.0
#: Rows (in POINT_NAMES) of each eye's (upper, lower) lid middles.
_LIDS = tuple((POINT_NAMES.index(u), POINT_NAMES.index(lo)) for u, lo in (("3.2", "3.4"), ("3.1", "3.3")))
_ROWS = {
    "eyes": [i for i, name in enumerate(POINT_NAMES) if name in EYE_NAMES],
    "mouth": [i for i, name in enumerate(POINT_NAMES) if name in MOUTH_NAMES],
    "points": [i for i, name in enumerate(POINT_NAMES) if name not in EYE_NAMES | MOUTH_NAMES],
}


@dataclass(frozen=True, slots=True)
class OneEuroSettings:
    """min_cutoff (Hz) sets smoothing at rest; beta (Hz per unit/s) how fast it opens; d_cutoff (Hz) smooths the speed."""

    min_cutoff: float
    beta: float
    d_cutoff: float = 1.0


@dataclass(frozen=True, slots=True)
class Smoothing:
    """Settings per signal group; ``enabled=False`` leaves the raw tracker output."""

    points: OneEuroSettings = field(default_factory=lambda: OneEuroSettings(0.5, 10.0, 1.0))
    eyes: OneEuroSettings = field(default_factory=lambda: OneEuroSettings(0.5, 10.0, 4.0))
    mouth: OneEuroSettings = field(default_factory=lambda: OneEuroSettings(0.5, 10.0, 4.0))
    head: OneEuroSettings = field(default_factory=lambda: OneEuroSettings(1.0, 40.0, 4.0))
    pose: OneEuroSettings = field(default_factory=lambda: OneEuroSettings(0.6, 0.02, 1.0))
    enabled: bool = True

    def as_mapping(self) -> dict[str, float]:
        """Flat ``group.parameter -> value`` form, as stored in ``Track.smoothing`` and track files."""
        out: dict[str, float] = {"enabled": 1.0 if self.enabled else 0.0}
        for group in GROUPS:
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
            if group not in GROUPS or name not in {f.name for f in fields(OneEuroSettings)}:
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


class TrackSmoother:
    """Smooths a stream of observations (see the module docstring); resets at every gap."""

    def __init__(self, settings: Smoothing) -> None:
        self.settings = settings
        self._template: np.ndarray | None = None  # rigid points (centred) of the run's first frame
        self._filters: dict[str, OneEuroFilter] = {}

    def __call__(self, obs: Observation) -> Observation:
        if not obs.found:
            self._template = None
            return obs
        if not self.settings.enabled:
            return obs
        if len(obs.rigid) < 2:
            raise ValueError(f"frame {obs.index}: smoothing needs the tracker's rigid points (Observation.rigid)")
        rigid = np.asarray(obs.rigid, dtype=np.float64)
        centre = rigid.mean(axis=0)
        if self._template is None:
            self._template = rigid - centre
            unit = max(obs.eye_distance, 1.0)  # speeds in eye distances per second
            s = self.settings
            self._filters = {group: OneEuroFilter(getattr(s, group), unit) for group in _ROWS}
            self._filters.update(centre=OneEuroFilter(s.head, unit), turn=OneEuroFilter(s.head, 1.0),
                                 pose=OneEuroFilter(s.pose, 1.0),
                                 lids=OneEuroFilter(replace(s.eyes, beta=s.eyes.beta * LID_GAP_BETA), unit))
        f = self._filters
        # Similarity (complex gain a, translation centre) taking the template onto this frame.
        gain = similarity_gain(as_complex(self._template), as_complex(rigid - centre))
        table = _table(obs.points)
        z = ((table[:, 0] - centre[0]) + 1j * (table[:, 1] - centre[1])) / gain  # head frame
        local = np.column_stack((z.real, z.imag))
        upper, lower = [u for u, _ in _LIDS], [lo for _, lo in _LIDS]
        half_gap = (local[lower] - local[upper]) / 2.0
        local[upper] = local[lower] = (local[upper] + local[lower]) / 2.0  # lid midpoints
        for group, rows in _ROWS.items():
            local[rows] = f[group](local[rows], obs.time)
        half_gap = f["lids"](half_gap, obs.time)
        local[upper], local[lower] = local[upper] - half_gap, local[lower] + half_gap
        (cx, cy), = f["centre"](centre[None, :], obs.time)
        (gr, gi), = f["turn"](np.array([[gain.real, gain.imag]]), obs.time)
        z = (local[:, 0] + 1j * local[:, 1]) * complex(gr, gi) + complex(cx, cy)
        yaw, pitch, roll = f["pose"](np.array([[obs.yaw], [obs.pitch], [obs.roll]]), obs.time)[:, 0]
        points = NamedPoints.of_array(POINT_OFFSETS, np.column_stack((z.real, z.imag)))
        return replace(obs, points=points, yaw=float(yaw), pitch=float(pitch), roll=float(roll))


def _table(points: Mapping[str, Point]) -> np.ndarray:
    """The (n, 2) array of ``points`` in the order of :data:`POINT_NAMES`."""
    if isinstance(points, NamedPoints) and points.offsets is POINT_OFFSETS:
        return points.table()
    return np.array([points[name] for name in POINT_NAMES], dtype=np.float64)
