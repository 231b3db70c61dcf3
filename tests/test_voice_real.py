"""Real speech (#27): a recording pocketsphinx's source ships, with its transcript, gives the
transcript's key mouth shapes in order (tests/recordings.py fetches it with pip, into a cache).

Outside CI a recording that cannot be had skips, with pip's reason; in CI its absence fails.
"""

from __future__ import annotations

import os

import pytest
from recordings import RECORDINGS, fetch, in_order, key_letters

pytest.importorskip("pocketsphinx")

from toonvec.voice.listen import listen


@pytest.fixture(scope="module")
def recordings():
    got = fetch(("something", "goforward"))
    if isinstance(got, str):
        if os.environ.get("CI"):
            pytest.fail(f"CI must have pocketsphinx's test recordings: {got}")
        pytest.skip(got)
    return got


@pytest.mark.parametrize("with_text", [True, False])
def test_go_somewhere_and_do_something_shows_its_key_shapes_in_order(recordings, tmp_path, with_text):
    text = RECORDINGS["something"][1]
    keys = key_letters(text)
    assert keys == ["EF", "A", "F", "A"]  # go (rounding), soMewhere, soMeWhere's w, soMething
    transcript = tmp_path / "something.txt"
    transcript.write_text(text + "\n")
    heard = listen(recordings["something"], text=transcript if with_text else None)
    assert heard.method == ("aligned" if with_text else "recognised") and heard.warnings == ()
    assert in_order(heard.cues, keys) == len(keys), [c.value for c in heard.cues]
    assert heard.cues[0].value == "X" and heard.cues[-1].value == "X"  # rests before and after the words
    # The shapes lie on the speech (0.39-2.08 s), in the transcript's order: the o of "go" rounds first.
    rounded = next(c for c in heard.cues if c.value in "EF")
    closed = [c for c in heard.cues if c.value == "A"]
    assert 0.3 < rounded.start < 0.7 and len(closed) >= 2 and closed[0].start > rounded.start


def test_go_forward_with_its_transcript_rounds_shows_teeth_then_closes(recordings, tmp_path):
    transcript = tmp_path / "goforward.txt"
    transcript.write_text(RECORDINGS["goforward"][1] + "\n")
    heard = listen(recordings["goforward"], text=transcript)
    keys = key_letters(RECORDINGS["goforward"][1])
    assert keys == ["EF", "G", "F", "A"]  # gO, Forward, forWard, Meters
    assert in_order(heard.cues, keys) == len(keys), [c.value for c in heard.cues]
