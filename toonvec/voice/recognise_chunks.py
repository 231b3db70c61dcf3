"""The phone loop over a long sound, piece by piece on every core.

The loop's search was a quarter of a minute's export, and it runs alone (nothing is drawn until
the cues are known), so a long sound is cut at the middle of its pauses (the same pieces the
transcript is aligned in, :func:`~toonvec.voice.align_chunks.chunks`) and the pieces are shared
between this process and a forked copy (:mod:`toonvec.forked`). A pause holds no phone to lose,
and each piece is heard by the same code whichever process takes it, so the phones are the same
however many cores there are.
"""

from __future__ import annotations

import os
from typing import Any

from ..forked import cores, forked_map
from .align_chunks import chunks
from .phones import FRAMES, Phone, decoder, recognise
from .sound import RATE, Speech

#: Pieces of about this many seconds: enough for both cores, few enough that each piece's
#: start-up (the decoder, its first frames' normalisation) stays small.
PIECE_SECONDS = 8.0


def recognise_long(speech: Speech, active) -> tuple[Phone, ...]:
    """The phones the loop hears in ``speech``, its pieces (cut where ``active`` pauses) heard apart."""
    pieces = chunks(active, PIECE_SECONDS)
    if len(pieces) == 1:
        return recognise(speech)
    step = RATE // FRAMES
    made: dict[int, Any] = {}  # one decoder per process (a forked copy makes its own)

    def heard(piece: tuple[int, int]) -> tuple[Phone, ...]:
        a, b = piece
        d = made.get(os.getpid())
        if d is None:
            d = made[os.getpid()] = decoder(words=False)
        return recognise(Speech(speech.path, speech.samples[a * step : b * step], speech.start + a / FRAMES), d)

    longest = sorted(range(len(pieces)), key=lambda k: pieces[k][0] - pieces[k][1])
    results = forked_map(heard, [pieces[k] for k in longest], cores())
    by_piece = dict(zip(longest, results, strict=True))
    return tuple(p for k in range(len(pieces)) for p in by_piece[k])
