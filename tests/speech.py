"""Speech with known content for the voice's tests and benchmark: Debian's espeak-ng speaks each
word alone, and the words are joined with silences of known length, so every word's window is known.

``KEYS`` holds, for each word, the mouth shapes that show it (the closure of "map", the rounding
of "who", the teeth of "five", the open a of "father"): what a viewer must see inside its window.
"""

from __future__ import annotations

import shutil
import subprocess
import wave
from dataclasses import dataclass
from pathlib import Path

import numpy as np

WORDS = ("map", "bob", "who", "five", "father", "mom", "see", "too", "fee", "oh", "wow", "pop")
KEYS = {"map": "A", "bob": "A", "mom": "A", "pop": "A", "who": "F", "too": "F", "wow": "F", "oh": "EF",
        "five": "G", "fee": "G", "father": "D", "see": "B"}
RATE = 22050


@dataclass(frozen=True)
class Spoken:
    """The file, its words' windows (word, start, end) in seconds, and its silences' windows."""

    path: Path
    windows: tuple[tuple[str, float, float], ...]
    silences: tuple[tuple[float, float], ...]
    duration: float


def espeak() -> str | None:
    return shutil.which("espeak-ng")


def speak(words, folder: Path, *, lead: float = 0.6, gap: float = 0.5, name: str = "words.wav",
          speed: int = 175) -> Spoken:
    """``words`` spoken one at a time by espeak-ng, ``gap`` seconds of silence between them."""
    parts, windows, silences, t = [np.zeros(int(lead * RATE), np.int16)], [], [(0.0, lead)], lead
    for word in words:
        one = folder / "one-word.wav"
        subprocess.run([espeak(), "-z", "-s", str(speed), "-w", str(one), word], check=True, capture_output=True)
        with wave.open(str(one)) as f:
            assert f.getframerate() == RATE
            sound = np.frombuffer(f.readframes(f.getnframes()), np.int16)
        loud = np.flatnonzero(np.abs(sound) > 200)
        sound = sound[loud[0] : loud[-1] + 1]
        parts.append(sound)
        windows.append((word, t, t + len(sound) / RATE))
        t += len(sound) / RATE
        parts.append(np.zeros(int(gap * RATE), np.int16))
        silences.append((t, t + gap))
        t += gap
    path = folder / name
    with wave.open(str(path), "wb") as f:
        f.setnchannels(1)
        f.setsampwidth(2)
        f.setframerate(RATE)
        f.writeframes(np.concatenate(parts).tobytes())
    return Spoken(path, tuple(windows), tuple(silences), t)


def letters_at(cues, times):
    """The cue letter at each time (X outside every cue)."""
    out = []
    for t in times:
        out.append(next((c.value for c in cues if c.start <= t < c.end), "X"))
    return out


def word_hits(cues, spoken: Spoken, fps: float = 100.0) -> dict[str, bool]:
    """Per word: whether one of its key shapes shows inside its window."""
    hits = {}
    for word, a, b in spoken.windows:
        times = np.arange(a, b, 1.0 / fps)
        hits[word] = any(letter in KEYS[word] for letter in letters_at(cues, times))
    return hits


def rest_share(cues, spoken: Spoken, fps: float = 100.0, margin: float = 0.1) -> float:
    """Share of the silences' frames (``margin`` in from each end: a shape may lead its word) at rest."""
    frames = [t for a, b in spoken.silences for t in np.arange(a + margin, b - margin, 1.0 / fps)]
    letters = letters_at(cues, frames)
    return sum(letter == "X" for letter in letters) / max(len(letters), 1)


def boundary_errors(cues, spoken: Spoken) -> list[float]:
    """Per word: seconds between its window's start and the first non-rest cue starting near it,
    and between its end and the next rest."""
    errors = []
    for _, a, b in spoken.windows:
        starts = [c.start for c in cues if c.value != "X" and a - 0.25 <= c.start <= b]
        ends = [c.start for c in cues if c.value == "X" and a <= c.start <= b + 0.25]
        if starts:
            errors.append(abs(min(starts) - a))
        if ends:
            errors.append(abs(min(ends) - b))
    return errors
