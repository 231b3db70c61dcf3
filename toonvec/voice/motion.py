"""The rest of a talking face, from the voice: blinks, a little head motion, brows on stress.

All of it is seeded by the sound itself (a checksum of its samples), so one file always gives
the same animation, byte for byte, and two files do not blink in step.

* Blinks come at natural intervals (2-6 s apart, about one every 4 s), each shutting the lids
  for about 0.15 s; a pause after speech is a likelier moment, so one falls there when it can.
* The head sways and turns slowly (a few slow sines of seeded phases), a little more while
  speaking.
* The brows rise on stressed syllables (the loudest voiced peaks) and settle again.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass

import numpy as np

from .acoustics import Acoustics, stressed
from .phones import FRAMES

BLINK_EVERY = (2.0, 6.0)
BLINK_SECONDS = 0.16
#: Head motion: largest roll (degrees) and turn (share of the model's largest).
ROLL, TURN = 2.5, 0.12
#: Brow rise (share of the eye distance), its attack and its decay (seconds).
BROW, BROW_UP, BROW_DOWN = 0.06, 0.08, 0.35


@dataclass(frozen=True, slots=True)
class FaceMotion:
    """Per 10 ms frame: lid closure (0..1), brow rise (0..1), roll (degrees) and turn (-1..1 of the largest)."""

    closure: np.ndarray
    brows: np.ndarray
    roll: np.ndarray
    turn: np.ndarray

    def at(self, t: float) -> tuple[float, float, float, float]:
        i = min(max(round(t * FRAMES), 0), len(self.closure) - 1)
        return float(self.closure[i]), float(self.brows[i]), float(self.roll[i]), float(self.turn[i])


def seed_of(samples: np.ndarray) -> int:
    return zlib.crc32(samples.tobytes())


def face_motion(acoustics: Acoustics, seed: int) -> FaceMotion:
    rng = np.random.default_rng(seed)
    count = len(acoustics.level)
    t = np.arange(count) / FRAMES
    return FaceMotion(_blinks(acoustics, rng), _brows(acoustics, count), *_head(acoustics, rng, t))


def _blinks(acoustics: Acoustics, rng: np.random.Generator) -> np.ndarray:
    count = len(acoustics.level)
    closure = np.zeros(count)
    half = BLINK_SECONDS * FRAMES / 2.0
    at = rng.uniform(0.8, 2.5) * FRAMES
    while at < count:
        i = int(at)
        # Prefer the pause after speech, if one begins within half a second.
        ahead = acoustics.active[i : i + FRAMES // 2]
        pause = np.flatnonzero(~ahead[1:] & ahead[:-1]) if ahead.size > 1 else np.array([], dtype=int)
        if pause.size:
            i += int(pause[0]) + 2
        k = np.arange(max(0, int(i - half)), min(count, int(i + half) + 1))
        closure[k] = np.maximum(closure[k], np.clip(1.0 - np.abs(k - i) / half, 0.0, 1.0) ** 0.5)
        at = i + rng.uniform(*BLINK_EVERY) * FRAMES
    return closure


def _brows(acoustics: Acoustics, count: int) -> np.ndarray:
    rise = np.zeros(count)
    up, down = BROW_UP * FRAMES, BROW_DOWN * FRAMES
    for peak in stressed(acoustics):
        k = np.arange(max(0, int(peak - up)), min(count, int(peak + 3 * down)))
        shape = np.where(k <= peak, 1.0 - (peak - k) / up, np.exp(-(k - peak) / down))
        rise[k] = np.maximum(rise[k], np.clip(shape, 0.0, 1.0))
    return rise


def _head(acoustics: Acoustics, rng: np.random.Generator, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    talking = np.convolve(acoustics.active.astype(float), np.ones(FRAMES) / FRAMES, mode="same")
    out = []
    for _ in range(2):
        periods, phases = rng.uniform(2.5, 7.0, 3), rng.uniform(0, 2 * np.pi, 3)
        wave = sum(np.sin(2 * np.pi * t / p + f) for p, f in zip(periods, phases)) / 3.0
        out.append(wave * (0.5 + 0.5 * talking))
    return out[0] * ROLL, out[1] * TURN
