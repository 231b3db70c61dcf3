"""What the voice says to the face: the mouth's cues and the face's motion, from one file's sound.

The recogniser chosen by what is known: the transcript's words aligned when one is given, the
phone loop otherwise, and the language-independent fallback (the sound's energy and spectrum)
for speech in another language: asked for (``language``), or heard (the phone loop's vowels match
the English model poorly, :mod:`toonvec.voice.language`). Speech is where the acoustics hear it: the loop's phones in
silence or noise are rest, and a sound with no speech at all is a resting mouth and a warning.
A transcript is checked against the speech: its words must cover the speech heard and lie on it.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from ..contracts import MouthCue
from ..errors import UsageError
from .acoustics import (
    MIN_VOICED,
    Acoustics,
    fallback_letters,
    framed,
    loudness,
    spectral,
)
from .align_chunks import align_long
from .language import likely_english
from .motion import FaceMotion, face_motion, seed_of
from .phones import FRAMES, Mismatch, Phone, decoder
from .recognise_chunks import recognise_long
from .sound import read_speech
from .transcript import read_transcript
from .visemes import cues_from_frames, letter_frames

#: Languages the recogniser knows; any other is given the fallback.
KNOWN_LANGUAGES = ("en",)
#: A transcript's words must cover this share of the speech heard, and this share of them lie on it.
COVERED, ON_SPEECH = 0.6, 0.5


@dataclass(frozen=True, slots=True)
class Heard:
    """The cues for ``duration`` seconds of sound, the face's motion, and what the user should know."""

    path: str
    duration: float
    cues: tuple[MouthCue, ...]
    motion: FaceMotion
    method: str
    warnings: tuple[str, ...] = ()


def listen(path: str | os.PathLike[str], *, start: float | None = None, end: float | None = None,
           text: str | os.PathLike[str] | None = None, language: str = "en") -> Heard:
    """The mouth cues and face motion of the sound of ``path`` (from ``start`` to ``end`` seconds)."""
    speech = read_speech(path, start, end)
    frames = framed(speech)
    level, active = loudness(frames)
    name, duration = os.path.basename(os.fspath(path)), speech.duration
    local = type(speech)(speech.path, speech.samples, 0.0)  # times from the window's start
    english = language.lower().split("-")[0] in KNOWN_LANGUAGES
    phones: tuple[Phone, ...] = ()
    failed: tuple[tuple[float, float], ...] = ()
    mismatch = None
    if np.count_nonzero(active) < MIN_VOICED or not english:  # no speech, or no recogniser for it
        spectrum = spectral(frames, active)
    elif text is not None:
        d = decoder(words=True)
        transcript = read_transcript(text, lambda w: d.lookup_word(w) is not None)
        try:  # the spectrum worked out beside the aligner
            aligned, spectrum = align_long(local, active, transcript.words, transcript.spelled, d,
                                           lambda: spectral(frames, active))
            phones, failed = aligned.phones, aligned.failed
        except Mismatch as exc:
            mismatch = exc
            spectrum = spectral(frames, active)
    else:  # the spectrum worked out beside the phone loop's pieces, on another core
        phones, spectrum = recognise_long(local, active, lambda: spectral(frames, active))
    acoustics = Acoustics(level, *spectrum, active)
    motion = face_motion(acoustics, seed_of(speech.samples))
    if not acoustics.has_speech:
        return Heard(speech.path, duration, (MouthCue(0.0, round(duration, 2), "X"),), motion, "silence",
                     (f"no speech heard in {name}: the mouth rests",))
    if not english:
        return _fallback(speech.path, duration, acoustics, motion,
                         f"{name}: toonvec's recogniser knows English only; the mouth follows the sound's energy and "
                         "spectrum")
    if text is not None:
        try:
            if mismatch is not None:
                raise mismatch
            _check_cover(phones, acoustics)
        except Mismatch as exc:
            raise UsageError(f"does not match the speech in {name}: {exc}", path=text) from None
        lost = tuple(f"{name}: the transcript's words are not heard from {a:.2f} to {b:.2f} s; the mouth there "
                     "follows phone recognition" for a, b in failed)
        return Heard(speech.path, duration, cues_from_frames(letter_frames(phones, duration), duration),
                     motion, "aligned", lost)
    if not likely_english(phones, acoustics.active):
        return _fallback(speech.path, duration, acoustics, motion,
                         f"{name}: the speech sounds like another language than English (its vowels match the English "
                         "model poorly); the mouth follows the sound's energy and spectrum")
    return Heard(speech.path, duration, cues_from_frames(letter_frames(phones, duration, acoustics.active), duration),
                 motion, "recognised")


def _fallback(path: str, duration: float, acoustics: Acoustics, motion: FaceMotion, warning: str) -> Heard:
    """The language-independent mouth, from the sound's energy and spectrum, and why."""
    letters = fallback_letters(acoustics)
    return Heard(path, duration, cues_from_frames(letters, duration), motion, "sound", (warning,))


def _check_cover(phones: tuple, acoustics: Acoustics) -> None:
    """The words must cover the speech heard, and lie on speech, or they are another text's."""
    spoken = np.zeros(len(acoustics.active), dtype=bool)
    for p in phones:
        if p.name != "SIL" and p.word >= 0:  # the words placed, not the phone loop where they were lost
            spoken[int(p.start * FRAMES) : int(p.end * FRAMES)] = True
    heard = acoustics.active
    covered = np.count_nonzero(spoken & heard) / max(np.count_nonzero(heard), 1)
    on = np.count_nonzero(spoken & heard) / max(np.count_nonzero(spoken), 1)
    if covered < COVERED or on < ON_SPEECH:
        raise Mismatch(f"its words cover {covered:.0%} of the speech heard and {on:.0%} of them lie on speech")
