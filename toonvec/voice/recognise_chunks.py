"""The phone loop over a long sound, piece by piece on every core.

The loop's search was a quarter of a minute's export, and it runs alone (nothing is drawn until
the cues are known), so a long sound is cut at the middle of its pauses (the same pieces the
transcript is aligned in, :func:`~toonvec.voice.align_chunks.chunks`) and the pieces are shared
between this process and a forked copy (:mod:`toonvec.forked`). A pause holds no phone to lose,
and each piece is heard by the same code from the same state whichever process takes it (the
decoder's live cepstral mean is reset: carried over from the pieces a process heard before, it
made the phones depend on which process took which piece, 53 or 55 phones in one piece), so the
phones are the same however many cores there are, and from run to run.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Any, TypeVar

from ..forked import cores, forked_map
from .align_chunks import chunks
from .phones import FRAMES, Phone, decoder, recognise
from .sound import RATE, Speech

#: Pieces of about this many seconds: enough for both cores, few enough that each piece's
#: start-up (the decoder, its first frames' normalisation) stays small.
PIECE_SECONDS = 8.0
Extra = TypeVar("Extra")


def recognise_long(speech: Speech, active, also: Callable[[], Extra]) -> tuple[tuple[Phone, ...], Extra]:
    """The phones the loop hears in ``speech``, its pieces (cut where ``active`` pauses) heard apart,
    and what ``also`` gives, worked out beside them (the sound's spectrum, which nothing needs sooner)."""
    pieces = chunks(active, PIECE_SECONDS)
    step = RATE // FRAMES
    made: dict[int, Any] = {}  # one decoder per process (a forked copy makes its own)

    def heard(piece: tuple[int, int] | None) -> Any:
        if piece is None:
            return also()
        a, b = piece
        d = made.get(os.getpid())
        if d is None:
            d = made[os.getpid()] = decoder(words=False)
        d.reinit_feat()  # the cepstral mean starts afresh, not from the pieces this process heard before
        return recognise(Speech(speech.path, speech.samples[a * step : b * step], speech.start + a / FRAMES), d)

    longest = sorted(range(len(pieces)), key=lambda k: pieces[k][0] - pieces[k][1])
    results = forked_map(heard, [*(pieces[k] for k in longest), None], cores())
    by_piece = dict(zip(longest, results, strict=False))
    return tuple(p for k in range(len(pieces)) for p in by_piece[k]), results[-1]
