"""A drawn mouth read back as Rhubarb's letters, so a tracked clip writes the same cue files.

Each pose's mouth is measured against the model's neutral: the inner-lip opening over the mouth's
width, and the width over the neutral width. Near the neutral is rest (X); shut is a closure (A);
narrowed is rounded (E, then F); otherwise the opening picks B, C or D. A video shows neither the
teeth on the lip (G) nor the tongue (H), so a tracked clip does not use them.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from ..contracts import MouthCue, Point

#: Within these of the neutral's opening (share of width) and width (ratio): at rest.
REST_GAP, REST_WIDTH = 0.03, 0.05
SHUT = 0.02
ROUNDED, PUCKERED = 0.9, 0.8
OPEN, WIDE = 0.18, 0.36


def mouth_letters(points: np.ndarray, names: Sequence[str], neutral: Mapping[str, Point]) -> list[str]:
    """A letter for each pose of ``points`` (poses x names x 2)."""
    index = {n: i for i, n in enumerate(names)}
    width = np.maximum(points[:, index["8.3"], 0] - points[:, index["8.4"], 0], 1e-9)
    gap = (points[:, index["2.3"], 1] - points[:, index["2.2"], 1]) / width
    w0 = max(neutral["8.3"][0] - neutral["8.4"][0], 1e-9)
    g0 = (neutral["2.3"][1] - neutral["2.2"][1]) / w0
    ratio = width / w0
    out = []
    for g, r in zip(gap.tolist(), ratio.tolist()):
        if abs(g - g0) < REST_GAP and abs(r - 1.0) < REST_WIDTH:
            out.append("X")
        elif g < SHUT:
            out.append("A")
        elif r < PUCKERED:
            out.append("F")
        elif r < ROUNDED:
            out.append("E")
        else:
            out.append("D" if g > WIDE else "C" if g > OPEN else "B")
    return out


def cues_of(letters: Sequence[str], fps: float) -> tuple[MouthCue, ...]:
    """Runs of one letter at ``fps`` as cues (times to 0.01 s, as Rhubarb writes them)."""
    cues: list[list] = []
    for k, letter in enumerate(letters):
        if cues and cues[-1][0] == letter:
            cues[-1][2] = k + 1
        else:
            cues.append([letter, k, k + 1])
    return tuple(MouthCue(round(a / fps, 2), round(b / fps, 2), letter) for letter, a, b in cues)
