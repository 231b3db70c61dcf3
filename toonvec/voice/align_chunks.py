"""A long transcript aligned piece by piece, cut at the silences the acoustics hear.

One grammar search over a minute of speech finds no path to its end (pocketsphinx then gives its
best partial path, and most words are lost), so a long sound is cut into chunks of a few seconds
at the middle of its pauses, and the words are shared out over the chunks by their phone counts
against the speech each chunk holds. Each chunk's grammar is its share of the words, from the
first word not yet placed, with a few words' slack either way (the grammar may end at any word
near the expected last one), so a share that was a little off is absorbed by the next chunk. Where
the search loses its way in a chunk, the rest of the chunk falls back to phone recognition and
its words are given up: the mouth still follows the speech there, and the caller says so.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..forked import cores, forked_map
from .phones import FRAMES, Mismatch, Phone, align, decoder, recognise
from .sound import RATE, Speech

#: Chunks hold about this much sound (seconds); shorter speech is aligned in one piece.
CHUNK_SECONDS = 8.0
#: A pause this long (frames) may end a chunk.
PAUSE = 10
#: Words of slack either way of a chunk's expected last word: at least this many, or this share.
SLACK, SLACK_SHARE = 3, 0.2
#: Searches a chunk may take; the shortest sound searched (frames).
PASSES, MIN_FRAMES = 8, 5
#: A search that finds no path is made again for half as many words, down to this many.
FEWEST = 4
#: Words a chunk may give up before the rest of it is left to the phone loop.
LOSSES = 1
#: More of the sound than this left to the phone loop: the transcript is not this speech's.
LOST = 0.5
#: Speech left after a search's last word (frames) that says the search lost its way.
UNHEARD = 20


@dataclass(frozen=True, slots=True)
class Aligned:
    """The phones (aligned words, recognised phones where a chunk failed) and the failed chunks'
    (start, end) in seconds of the sound."""

    phones: tuple[Phone, ...]
    failed: tuple[tuple[float, float], ...]


def chunks(active: np.ndarray, seconds: float = CHUNK_SECONDS) -> list[tuple[int, int]]:
    """Frame ranges covering the sound, cut at the middle of pauses, each at least ``seconds`` long
    where the pauses allow (the last may be shorter)."""
    count = len(active)
    cuts, start = [], 0
    for a, b in _pauses(active):
        middle = (a + b) // 2
        if middle - start >= seconds * FRAMES and count - middle >= seconds * FRAMES / 2:
            cuts.append(middle)
            start = middle
    edges = [0, *cuts, count]
    return list(itertools.pairwise(edges))


def _pauses(active: np.ndarray) -> list[tuple[int, int]]:
    """Runs of frames without speech, at least ``PAUSE`` long, between speech."""
    out, start = [], None
    for i, on in enumerate(active.tolist()):
        if not on and start is None:
            start = i
        elif on and start is not None:
            if start > 0 and i - start >= PAUSE:
                out.append((start, i))
            start = None
    return out


def shares(active: np.ndarray, pieces: Sequence[tuple[int, int]], phone_counts: Sequence[int]) -> list[int]:
    """For each piece, how many words end in it, if the words' phones were spread evenly over the speech."""
    speech = np.cumsum(active.astype(np.int64))
    total = max(int(speech[-1]), 1)
    ends = np.cumsum(np.asarray(phone_counts, dtype=np.float64))
    middles = (ends - np.asarray(phone_counts) / 2.0) / max(ends[-1], 1.0) * total
    limits = [int(speech[b - 1]) for _, b in pieces]
    out, taken = [], 0
    for limit in limits[:-1]:
        k = int(np.searchsorted(middles, limit, side="right"))
        out.append(max(k - taken, 0))
        taken = max(taken, k)
    out.append(len(phone_counts) - taken)
    return out


def align_long(speech: Speech, active: np.ndarray, words: Sequence[str], pronounce: dict[str, str],
               d: Any = None, also: Callable[[], Any] = lambda: None) -> tuple[Aligned, Any]:
    """The transcript's ``words`` aligned chunk by chunk (one piece when the sound is short), and what
    ``also`` gives, worked out beside them (the sound's spectrum); ``d``: a dictionary decoder to
    reuse (loading one takes 0.2 s). A :class:`Mismatch` is raised once ``also`` is done."""
    pieces = chunks(active)
    if len(pieces) == 1:
        extra = also()
        return Aligned(align(speech, words, pronounce), ()), extra
    d = decoder(words=True) if d is None else d
    for word, spelling in pronounce.items():
        d.add_word(word, spelling, update=True)
    counts = [len((pronounce.get(w) or d.lookup_word(w) or "x").split()) for w in words]
    expected = np.cumsum(shares(active, pieces, counts))

    def run(first: int, stop: int, placed: int) -> tuple[list[Phone], list[tuple[float, float]], int]:
        """Pieces ``first``..``stop - 1``, from word ``placed``: their phones, failed stretches, words placed."""
        out: list[Phone] = []
        failed: list[tuple[float, float]] = []
        for k in range(first, stop):
            a, b = pieces[k]
            last = k == len(pieces) - 1
            want = len(words) - placed if last else int(expected[k]) - placed
            phones, count, lost = _align_piece(d, _piece(speech, a, b), active[a:b], words, placed, want, last)
            out.extend(phones)
            placed += count
            if lost is not None:  # the rest of the piece: recognised, its words given up
                failed.append(((a + lost) / FRAMES, b / FRAMES))
                out.extend(_recognised(_piece(speech, a + lost, b), active[a + lost : b], a + lost))
                placed = max(placed, int(expected[k]))
        return out, failed, placed

    # A piece's alignment depends on the word it starts from alone (every decode starts afresh), so
    # the second half is aligned on the other core from the word its share expects, while the first
    # half is; where the first half ends elsewhere, the second is aligned again from there.
    middle = len(pieces) // 2 if len(pieces) >= 4 and cores() > 1 else len(pieces)
    guess = int(expected[middle - 1])
    split = middle < len(pieces)

    def work(item: int) -> Any:
        return also() if item == 2 else run(0, middle, 0) if item == 0 else run(middle, len(pieces), guess)

    done = forked_map(work, [0, 1, 2] if split else [0, 2], cores())
    out, failed, placed = done[0]
    if split:
        second = done[1] if placed == guess else run(middle, len(pieces), placed)
        out, failed = out + second[0], failed + second[1]
    lost_share = sum(b - a for a, b in failed) * FRAMES / max(len(active), 1)
    if lost_share > LOST:
        raise Mismatch(f"its words are not heard in {lost_share:.0%} of the sound")
    return Aligned(tuple(out), tuple(failed)), done[-1]


def _piece(speech: Speech, a: int, b: int) -> Speech:
    step = RATE // FRAMES
    return Speech(speech.path, speech.samples[a * step : b * step], speech.start + a / FRAMES)


def _align_piece(d: Any, piece: Speech, active: np.ndarray, words: Sequence[str], placed: int, want: int,
                 last: bool) -> tuple[list[Phone], int, int | None]:
    """The words from ``placed`` that this piece holds (about ``want`` of them, all for the last):
    their phones, how many words were used, and the frame of the piece from which its speech
    holds no word (None when the words reach its end).

    The grammar may end within the slack of ``want``. When the search cannot follow a word (it
    then gives its best partial path, which ends before the speech heard does), the words before
    it are kept, that word is given up, and the rest are aligned again on the sound after the
    last word kept; when that is lost too, or no path is found for a few words, the rest of the
    piece is left.
    """
    out: list[Phone] = []
    at, offset, losses, limit = 0, 0, 0, len(words)
    step = RATE // FRAMES
    d.reinit_feat()  # the cepstral mean afresh: a piece's words depend on its sound and first word alone
    for _ in range(PASSES):
        rest = len(words) - placed - at
        left = rest if last else want - at
        if rest <= 0 or left <= 0 or len(piece.samples) - offset * step < MIN_FRAMES * step:
            break
        slack = max(SLACK, round(SLACK_SHARE * left))
        top = min(rest, left + slack, limit)
        low = max(1, min(left, top) - slack)
        candidates = words[placed + at : placed + at + top]
        transitions: list[tuple] = [(i, i + 1, 1.0, w) for i, w in enumerate(candidates)]
        transitions += [(j, top, 1.0) for j in range(low, top)]
        d.add_fsg("chunk", d.create_fsg("chunk", 0, top, transitions))
        d.activate_search("chunk")
        sub = Speech(piece.path, piece.samples[offset * step :], piece.start + offset / FRAMES)
        heard = _words_heard(d, sub)
        if not heard and top > FEWEST:  # no path at all: search for fewer words at a time
            limit = top // 2
            continue
        if not heard:
            break
        for k, phones in enumerate(heard):
            out += [Phone(p.name, p.start, p.end, placed + at + k) for p in phones]
        at += len(heard)
        offset = round((out[-1].end - piece.start) * FRAMES)
        if len(heard) >= low and np.count_nonzero(active[offset:]) < UNHEARD:
            break
        losses += 1
        if losses > LOSSES:
            break
        at += 1  # the word the search could not follow (the path ended before the speech did)
    left_over = offset if np.count_nonzero(active[offset:]) >= UNHEARD else None
    return out, (len(words) - placed if last else at), left_over


def _words_heard(d: Any, piece: Speech) -> list[list[Phone]]:
    """The active grammar's words searched for, then aligned phone by phone."""
    pcm = piece.pcm()
    _decode(d, pcm)
    if not any(_is_word(s.word) for s in (d.seg() or ())):
        return []
    d.set_alignment()
    _decode(d, pcm)
    alignment = d.get_alignment()
    if alignment is None:
        return []
    out = []
    for w in alignment:
        if not _is_word(w.name):
            continue
        phones = []
        for p in w:
            name = "SIL" if p.name.startswith("+") or p.name in ("SIL", "<sil>") else p.name
            phones.append(Phone(name, piece.start + p.start / FRAMES, piece.start + (p.start + p.duration) / FRAMES))
        out.append(phones)
    return out


def _is_word(name: str) -> bool:
    return name not in ("<s>", "</s>", "<sil>") and not name.startswith("[") and not name.startswith("+")


def _decode(d: Any, pcm: bytes) -> None:
    d.start_utt()
    d.process_raw(pcm, full_utt=True)
    d.end_utt()


def _recognised(piece: Speech, active: np.ndarray, first: int) -> list[Phone]:
    """The phone loop's phones over a piece, those mostly outside the speech heard as silence."""
    out = []
    for p in recognise(piece):
        a, b = round(p.start * FRAMES) - first, round(p.end * FRAMES) - first
        a, b = max(0, a), min(len(active), b)
        inside = active[a:b].mean() if b > a else 0.0
        out.append(p if inside >= 0.5 else Phone("SIL", p.start, p.end))
    return out
