"""Phones heard in the speech, by pocketsphinx (its wheel ships the English model and dictionary).

Two ways, both offline:

* :func:`recognise`: the phone loop (``allphone`` search with the model's phonetic language
  model), when the words are not known;
* :func:`align`: the transcript's words forced onto the speech (a grammar of exactly those
  words, silences allowed between them), then aligned phone by phone. pocketsphinx's search
  falls back to its best partial path when it cannot reach the grammar's end, which loses the
  last words; the words left over are aligned again on the speech after the last one placed.
  A transcript whose words still do not fit is not this speech's: :class:`Mismatch` (the caller
  also checks that the words cover the speech, see ``listen``).
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from ..errors import UsageError
from .sound import RATE, Speech

#: pocketsphinx's frames a second.
FRAMES = 100
#: Phone loop's language-model weight: low enough that short phones (closures) survive.
PHONE_WEIGHT = 2.0
#: Alignment passes for words the search left over.
PASSES = 4
#: The log base of pocketsphinx's scores (its ``logbase``).
LOG_BASE = math.log(1.0001)


@dataclass(frozen=True, slots=True)
class Phone:
    """One phone (ARPAbet, ``SIL`` for silence) from ``start`` to ``end`` seconds; ``word`` is the
    transcript word it belongs to (-1 when recognised without one); ``fit``: the phone loop's
    acoustic score of it, summed over its frames (log base 1.0001, each frame's best senone 0;
    0 when aligned), which says how well the English model's phone matches the sound."""

    name: str
    start: float
    end: float
    word: int = -1
    fit: float = 0.0


class Mismatch(Exception):
    """The transcript does not fit the speech (a word that cannot be placed, or a poor fit)."""


def _pocketsphinx() -> Any:
    try:
        import pocketsphinx
    except ImportError:
        raise UsageError("the voice needs pocketsphinx: pip install 'toonvec[voice]'") from None
    return pocketsphinx


def _paths() -> tuple[str, str, str]:
    pocketsphinx = _pocketsphinx()

    base = os.path.join(pocketsphinx.get_model_path(), "en-us")
    return os.path.join(base, "en-us"), os.path.join(base, "en-us-phone.lm.bin"), os.path.join(base, "cmudict-en-us.dict")


def decoder(*, words: bool) -> Any:
    """A pocketsphinx decoder: with the dictionary (to align words) or for the phone loop."""
    pocketsphinx = _pocketsphinx()

    hmm, phone_lm, dictionary = _paths()
    if words:
        config = pocketsphinx.Config(hmm=hmm, dict=dictionary, lm=None, loglevel="FATAL")
    else:
        config = pocketsphinx.Config(hmm=hmm, allphone=phone_lm, lw=PHONE_WEIGHT, lm=None, loglevel="FATAL",
                                     topn=2)
    return pocketsphinx.Decoder(config)


def _decode(d: Any, pcm: bytes) -> None:
    d.start_utt()
    d.process_raw(pcm, full_utt=True)
    d.end_utt()


def _name(phone: str) -> str:
    return "SIL" if phone.startswith("+") or phone in ("SIL", "<sil>") else phone


def recognise(speech: Speech, d: Any = None) -> tuple[Phone, ...]:
    """The phones the loop hears (``d``: a phone-loop decoder to reuse; loading one takes 0.2 s)."""
    d = decoder(words=False) if d is None else d
    _decode(d, speech.pcm())
    return tuple(Phone(_name(seg.word), speech.start + seg.start_frame / FRAMES,
                       speech.start + (seg.end_frame + 1) / FRAMES, fit=_log(seg.ascore)) for seg in (d.seg() or ()))


def _log(probability: float) -> float:
    """pocketsphinx's score back in its own units (the binding hands it over as a probability)."""
    return math.log(max(probability, 1e-300)) / LOG_BASE


def align(speech: Speech, words: Sequence[str], pronounce: dict[str, str]) -> tuple[Phone, ...]:
    """The transcript's ``words`` (dictionary words, or spelled in ``pronounce``) aligned phone by phone."""
    d = decoder(words=True)
    for word, phones in pronounce.items():
        d.add_word(word, phones, update=True)
    pcm = speech.pcm()
    out: list[Phone] = []
    placed, offset = 0, 0
    for _ in range(PASSES):
        rest = list(words[placed:])
        piece = pcm[offset * 2 * RATE // FRAMES:]
        if not rest or len(piece) < 2 * RATE // FRAMES * 5:
            break
        fsg = d.create_fsg("text", 0, len(rest), [(i, i + 1, 1.0, w) for i, w in enumerate(rest)])
        d.add_fsg("text", fsg)
        d.activate_search("text")
        _decode(d, piece)
        got = [s for s in (d.seg() or ()) if s.word not in ("<s>", "</s>", "<sil>") and not s.word.startswith("[")]
        if not got:
            break
        d.set_alignment()
        _decode(d, piece)
        alignment = d.get_alignment()
        if alignment is None:
            break
        count = 0
        for w in alignment:
            if w.name in ("<s>", "</s>", "<sil>") or w.name.startswith("["):
                continue
            count += 1
            for p in w:
                out.append(Phone(_name(p.name), speech.start + (offset + p.start) / FRAMES,
                                 speech.start + (offset + p.start + p.duration) / FRAMES, placed + count - 1))
        if count == 0:
            break
        placed += count
        offset = round((out[-1].end - speech.start) * FRAMES)
    if placed < len(words):
        raise Mismatch(f"the word {words[placed]!r} (word {placed + 1} of the transcript) is not heard")
    return tuple(out)
