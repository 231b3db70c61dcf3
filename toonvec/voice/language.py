"""Is the speech English? The phone loop's vowels say: a language-independent fallback otherwise.

The English model's phone loop hears English phones in any speech. Where the speech is another
language's, its vowels (French nasals, Portuguese and Arabic vowels, Vietnamese tones ...) match
the model's English vowels worse than English ones do, so the loop's acoustic score over its vowels,
per frame, is low. Measured with ``benchmarks/bench_voice.py --language`` on espeak-ng sentences in
six English voices and eighteen other languages, and on the English recordings pocketsphinx's
source ships: English voices' vowels scored -4.5 to -17.8 a frame (real recordings -4.1 to -13.5), other
languages -12 to -21; below :data:`VOWEL_FIT` caught 5 of the 18 with none of the English ones.
The consonants and the whole path do not separate them (espeak-ng's English scores as poorly as
its other languages there). So this catches the clearest cases only, and never an English voice
measured: a missed one still gets the English phones' mouth, which follows the sound's openings.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .phones import FRAMES, Phone

VOWELS = frozenset(("AA", "AE", "AH", "AO", "AW", "AY", "EH", "ER", "EY", "IH", "IY", "OW", "OY", "UH", "UW"))
#: Vowel score per frame (log base 1.0001) below which the speech is taken for another language's:
#: 0.7 under the poorest English voice measured (espeak-ng's en-gb-x-rp, -17.8).
VOWEL_FIT = -18.5
#: Fewer vowel frames on speech than this (0.5 s) decide nothing: the speech is taken as English.
MIN_VOWEL_FRAMES = 50


def vowel_fit(phones: Sequence[Phone], active: np.ndarray) -> tuple[float, int]:
    """The loop's mean score per frame over its vowels that lie mostly on speech, and their frames."""
    total, frames = 0.0, 0
    for p in phones:
        a, b = round(p.start * FRAMES), round(p.end * FRAMES)
        a, b = max(0, a), min(len(active), b)
        if p.name in VOWELS and b > a and active[a:b].mean() >= 0.5:
            total += p.fit
            frames += b - a
    return (total / frames if frames else 0.0), frames


def likely_english(phones: Sequence[Phone], active: np.ndarray) -> bool:
    """False when the vowels heard match the English model's too poorly (see the module's note)."""
    fit, frames = vowel_fit(phones, active)
    return frames < MIN_VOWEL_FRAMES or fit >= VOWEL_FIT
