"""Rhubarb's dialog file: the words spoken, as plain text, read into words the aligner can spell.

Words are runs of Latin letters (and apostrophes), lower-cased; digits are read out one by one.
A word the CMU dictionary does not hold is spelled by a few letter-to-sound rules, good enough for
the mouth (which shows few of the differences between phones). A text with no Latin word is in a
script the English aligner cannot spell: refused, as is an empty one.
"""

from __future__ import annotations

import os
import re
import unicodedata
from collections.abc import Callable
from dataclasses import dataclass

from ..errors import UsageError

#: Largest dialog file read (a 20-minute run's words fit in a tiny fraction of it).
MAX_BYTES = 2_000_000
DIGITS = ("zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine")
_WORD = re.compile(r"[a-z]+(?:'[a-z]+)*|[0-9]")
#: Letter groups to ARPAbet, longest first: a rough spelling for a word no dictionary holds.
_GROUPS = (
    ("tch", "CH"), ("sch", "S K"), ("igh", "AY"), ("ough", "OW"),
    ("ch", "CH"), ("sh", "SH"), ("th", "TH"), ("ph", "F"), ("wh", "W"), ("ck", "K"), ("ng", "NG"), ("qu", "K W"),
    ("ee", "IY"), ("ea", "IY"), ("oo", "UW"), ("ou", "AW"), ("ow", "OW"), ("oa", "OW"), ("ai", "EY"), ("ay", "EY"),
    ("oi", "OY"), ("oy", "OY"), ("au", "AO"), ("aw", "AO"), ("er", "ER"), ("ir", "ER"), ("ur", "ER"), ("ar", "AA R"),
    ("or", "AO R"),
    ("a", "AE"), ("b", "B"), ("c", "K"), ("d", "D"), ("e", "EH"), ("f", "F"), ("g", "G"), ("h", "HH"), ("i", "IH"),
    ("j", "JH"), ("k", "K"), ("l", "L"), ("m", "M"), ("n", "N"), ("o", "AA"), ("p", "P"), ("q", "K"), ("r", "R"),
    ("s", "S"), ("t", "T"), ("u", "AH"), ("v", "V"), ("w", "W"), ("x", "K S"), ("y", "Y"), ("z", "Z"),
)


@dataclass(frozen=True, slots=True)
class Transcript:
    """The words in order, and a spelling for each one the dictionary lacks."""

    path: str
    words: tuple[str, ...]
    spelled: dict[str, str]


def spell(word: str) -> str:
    """ARPAbet phones for ``word`` by the letter groups (a final silent e dropped)."""
    text = word.replace("'", "")
    if len(text) > 2 and text.endswith("e") and not text.endswith("ee"):
        text = text[:-1]
    phones, i = [], 0
    while i < len(text):
        for group, sound in _GROUPS:
            if text.startswith(group, i):
                phones.append(sound)
                i += len(group)
                break
        else:
            i += 1
    return " ".join(phones)


def words_of(text: str) -> list[str]:
    """The text's words, accents taken off Latin letters (é is e)."""
    plain = "".join(c for c in unicodedata.normalize("NFKD", text.lower()) if not unicodedata.combining(c))
    return [DIGITS[int(w)] if w.isdigit() else w for w in _WORD.findall(plain.replace("\u2019", "'"))]


def read_transcript(path: str | os.PathLike[str], known: Callable[[str], bool]) -> Transcript:
    """The dialog file's words; ``known`` says whether the dictionary holds a word."""
    try:
        with open(path, "rb") as handle:
            raw = handle.read(MAX_BYTES + 1)
    except OSError as exc:
        raise UsageError(f"cannot read the transcript: {exc.strerror or exc}", path=path) from None
    if len(raw) > MAX_BYTES:
        raise UsageError(f"is over {MAX_BYTES // 1_000_000} MB; a transcript is the words of the speech", path=path)
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise UsageError("is not UTF-8 text; a transcript is the words of the speech as plain text", path=path) from None
    words = words_of(text)
    if not words:
        letters = any(c.isalpha() for c in text)
        why = ("is in a script the English aligner cannot spell; leave --text out (the mouth then follows the "
               "sound alone)") if letters else "holds no words"
        raise UsageError(why, path=path)
    spelled = {w: spell(w) for w in dict.fromkeys(words) if not known(w)}
    return Transcript(os.fspath(path), tuple(words), {w: p for w, p in spelled.items() if p})
