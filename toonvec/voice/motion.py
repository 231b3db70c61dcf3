"""The rest of a talking face, from the voice: blinks, a little head motion, brows on stress.

All of it is seeded by the sound itself (a checksum of its samples), so one file always gives
the same animation, byte for byte, and two files do not blink in step.

* Blinks come at natural intervals (2-6 s apart, about one every 4 s), each shutting the lids
  for about 0.15 s; a pause after speech is a likelier moment, so one falls there when it can.
* The head holds a pose for 1-3 s, then moves to another over 0.8-1.2 s (eased in and out),
  farther while speaking.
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
#: The head's holds and each step of its moves, in tenths of a second (numpy's low, high), and
#: how far each of a move's steps goes.
HOLD, STEP = (8, 31), (2, 4)
STEPS = (1.0, 2.0, 2.0, 1.0)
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
        """The lids and brows of the nearest frame; the head between the two nearest (its moves are
        straight steps that keyframes follow exactly only if read at the output frame's time)."""
        last = len(self.closure) - 1
        i = min(max(round(t * FRAMES), 0), last)
        f = min(max(t * FRAMES, 0.0), float(last))
        j = min(int(f), max(last - 1, 0))
        w = f - j if last > 0 else 0.0
        k = min(j + 1, last)
        roll = self.roll[j] + (self.roll[k] - self.roll[j]) * w
        turn = self.turn[j] + (self.turn[k] - self.turn[j]) * w
        return float(self.closure[i]), float(self.brows[i]), float(roll), float(turn)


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
    """Roll and turn: the head holds a pose, then moves to the next, and holds.

    A move is four straight steps, slow, fast, fast, slow (an ease in and out drawn with four
    lines), each lasting a whole number of tenths of a second (whole frames at 30, 60 or 10 fps),
    so the keyframe reducer (straight spans, for a group's transform) keeps five keys a move and
    two a hold, where a head that swayed all the time kept one every two or three frames (three
    quarters of a minute's keyframe planning). Poses are farther apart while speaking.
    """
    # How much of the last second or two was speech, through a smooth window.
    window = np.hanning(2 * FRAMES + 1)
    talking = np.convolve(acoustics.active.astype(float), window / window.sum(), mode="same")
    count = len(t)
    steps = np.cumsum((0.0, *STEPS)) / sum(STEPS)
    out = []
    for _ in range(2):
        wave = np.zeros(count)
        value, at = float(rng.uniform(-0.3, 0.3)), 0
        while at < count:
            hold = int(rng.integers(*HOLD)) * FRAMES // 10
            step = int(rng.integers(*STEP)) * FRAMES // 10
            start = at + hold
            target = float(rng.uniform(-1.0, 1.0)) * (0.5 + 0.5 * talking[min(start, count - 1)])
            frames = np.arange(start, start + len(STEPS) * step)
            moved = np.interp(frames, start + step * np.arange(len(STEPS) + 1), value + (target - value) * steps)
            wave[at:start] = value
            wave[start : start + len(frames)] = moved[: max(0, count - start)]
            value, at = target, start + len(frames)
        out.append(wave)
    return out[0] * ROLL, out[1] * TURN
