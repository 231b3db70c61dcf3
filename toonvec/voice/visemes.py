"""Phones to Rhubarb's mouth shapes, with co-articulation, as timed cues.

The shapes (Rhubarb Lip Sync's letters, which its users' importers read):
``A`` closed (m, b, p), ``B`` teeth together, slightly open (most consonants, ee), ``C`` open
(e, a as in cat), ``D`` wide open (a as in father), ``E`` slightly rounded (aw, er, r),
``F`` puckered (oo, w, o's end), ``G`` upper teeth on the lower lip (f, v), ``H`` tongue up (l),
``X`` at rest (silence).

Co-articulation, as an animator would draw it: an ``h`` has no shape of its own and takes the
next vowel's (the lips round through "who"); a diphthong moves between two shapes; every shape
starts ``LEAD`` before its sound, so the mouth is ready when the sound comes; a closure lasts
long enough to be seen, and the lips close ahead of a word that starts with one after a pause.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..contracts import MouthCue
from .phones import FRAMES, Phone

LETTERS = "ABCDEFGHX"
SHAPE = {
    **dict.fromkeys(("M", "B", "P"), "A"),
    **dict.fromkeys(("S", "Z", "T", "D", "N", "K", "G", "NG", "Y", "CH", "JH", "SH", "ZH", "TH", "DH", "IY"), "B"),
    **dict.fromkeys(("EH", "AE", "AH", "IH"), "C"),
    "AA": "D",
    **dict.fromkeys(("AO", "ER", "R", "UH"), "E"),
    **dict.fromkeys(("UW", "W"), "F"),
    **dict.fromkeys(("F", "V"), "G"),
    "L": "H",
    "SIL": "X",
}
#: Diphthongs: the shape of their start and of their end.
GLIDES = {"AY": "DB", "AW": "DF", "OW": "EF", "OY": "EB", "EY": "CB"}
#: Phones that take the next phone's shape.
TRANSPARENT = ("HH",)
#: How far a shape leads its sound, and the shortest closure shown (seconds).
LEAD = 0.04
MIN_CLOSURE = 0.07
#: How far the rest after a word leads the sound's end: half a shape's lead. With the full lead
#: the mouth rested 1.7 frames (median) before espeak-ng's words ended, 58-62 % of boundaries
#: within 2 frames; with half, 1.2 and 71 %; with none, 0.9 and 71-75 %, but the voice-only
#: opening on obama2s then follows the tracked one less (Spearman 0.37, 0.34, 0.30): a speaker's
#: lips start to close as the sound fades (benchmarks/bench_voice.py, with and without --clip).
REST_LEAD = 0.02
#: The lips close this long before a word that starts with a closure after a pause.
PRE_CLOSE = 0.08
#: Cues shorter than this join a neighbour (seconds).
SHORTEST = 0.04


def letter_frames(phones: Sequence[Phone], duration: float, active: np.ndarray | None = None) -> list[str]:
    """A letter per 10 ms frame: each phone's shape (a glide's two halves), ``h`` taking the next
    shape; ``active`` (where the acoustics hear speech), when given, rests the frames outside it."""
    count = max(1, round(duration * FRAMES))
    out = ["X"] * count
    spans = []
    for p in phones:
        a, b = round(p.start * FRAMES), round(p.end * FRAMES)
        a, b = max(0, min(a, count)), max(0, min(b, count))
        if b > a:
            spans.append((p.name, a, b))
    following = "X"
    for name, a, b in reversed(spans):
        if name in TRANSPARENT:
            letters = following
        elif name in GLIDES:
            letters = GLIDES[name]
        else:
            letters = SHAPE.get(name, "B")
        half = a + max(1, (b - a) // 2) if len(letters) == 2 else b
        out[a:half] = [letters[0]] * (half - a)
        out[half:b] = [letters[-1]] * (b - half)
        following = letters[0] if name != "SIL" else "X"
    if active is not None:
        for i in range(min(count, len(active))):
            if not active[i] and out[i] != "A":
                out[i] = "X"
    return out


def cues_from_frames(letters: Sequence[str], duration: float) -> tuple[MouthCue, ...]:
    """Runs of one letter as cues, led, closures held, pauses closed ahead of a closure, short ones merged."""
    runs: list[list] = []
    for i, letter in enumerate(letters):
        if runs and runs[-1][0] == letter:
            runs[-1][2] = i + 1
        else:
            runs.append([letter, i, i + 1])
    step = 1.0 / FRAMES
    cues = [[letter, a * step, b * step] for letter, a, b in runs]
    for k in range(1, len(cues)):  # lead: each shape starts before its sound, taking it from the one before
        letter, start, _ = cues[k]
        previous = cues[k - 1]
        lead = PRE_CLOSE if letter == "A" and previous[0] == "X" else REST_LEAD if letter == "X" else LEAD
        cut = max(previous[1] + (SHORTEST if previous[0] != "A" else MIN_CLOSURE), start - lead)
        if cut < start:
            previous[2] = cues[k][1] = cut
    for k, cue in enumerate(cues):  # a closure is seen: it takes from the shape after it if short
        if cue[0] == "A" and cue[2] - cue[1] < MIN_CLOSURE and k + 1 < len(cues):
            end = min(cue[1] + MIN_CLOSURE, cues[k + 1][2] - step)
            if end > cue[2]:
                cue[2] = cues[k + 1][1] = end
    merged: list[list] = []
    for cue in cues:
        if cue[2] - cue[1] <= 1e-9:
            continue
        if merged and (merged[-1][0] == cue[0] or (cue[2] - cue[1] < SHORTEST and cue[0] not in "AX")):
            merged[-1][2] = cue[2]
        else:
            merged.append(cue)
    if merged:
        merged[-1][2] = max(merged[-1][2], duration)
    return tuple(MouthCue(round(a, 2), round(b, 2), letter) for letter, a, b in merged)


def letter_at(cues: Sequence[MouthCue], times: np.ndarray) -> list[str]:
    """The cue showing at each of ``times`` (rest before the first and after the last)."""
    starts = np.array([c.start for c in cues])
    out = []
    for t in times:
        k = int(np.searchsorted(starts, t + 1e-9, side="right")) - 1
        out.append(cues[k].value if 0 <= k < len(cues) and t < cues[k].end + 1e-9 else "X")
    return out
