"""The phone loop over a long sound (#27) hears the same phones however its pieces are shared
between the cores: each piece is heard from a fresh cepstral mean, not from the pieces its
process heard before (which made one piece's phones 53 or 55 by the schedule)."""

from __future__ import annotations

import pytest
from speech import WORDS, espeak, speak

pytest.importorskip("pocketsphinx")
if espeak() is None:  # scripts/test.sh installs it
    pytest.skip("needs Debian's espeak-ng (apt-get install espeak-ng)", allow_module_level=True)

from toonvec.voice import recognise_chunks
from toonvec.voice.acoustics import measure
from toonvec.voice.align_chunks import chunks
from toonvec.voice.phones import FRAMES, decoder, recognise
from toonvec.voice.sound import RATE, Speech, read_speech


def test_pieces_are_heard_alike_in_any_process_and_order(tmp_path, monkeypatch):
    spoken = speak([w for _ in range(5) for w in WORDS], tmp_path, lead=0.3, gap=0.15)
    speech = read_speech(spoken.path)
    active = measure(speech).active
    pieces = chunks(active, recognise_chunks.PIECE_SECONDS)
    assert len(pieces) >= 3
    shared, extra = recognise_chunks.recognise_long(speech, active, lambda: "spectrum")
    assert extra == "spectrum"
    monkeypatch.setattr(recognise_chunks, "cores", lambda: 1)
    alone, _ = recognise_chunks.recognise_long(speech, active, lambda: "spectrum")
    step = RATE // FRAMES
    fresh = tuple(p for a, b in pieces
                  for p in recognise(Speech(speech.path, speech.samples[a * step : b * step], a / FRAMES),
                                     decoder(words=False)))
    assert shared == alone == fresh
