"""Speech in another language than English (#27), without --language: heard, one warning naming
the file, and the language-independent mouth (the sound's energy and spectrum). English speech is
not taken for another language (benchmarks/bench_voice.py --language measures the rest).
"""

from __future__ import annotations

import subprocess
import sys

import pytest
from speech import espeak

pytest.importorskip("pocketsphinx")
if espeak() is None:  # scripts/test.sh installs it
    pytest.skip("needs Debian's espeak-ng (apt-get install espeak-ng)", allow_module_level=True)

from toonvec.voice.listen import listen

FRENCH = "Ce matin il faisait beau, alors nous sommes allés au marché acheter du pain frais et des pommes."
PORTUGUESE = "Cinco pessoas da aldeia foram pescar na segunda-feira e voltaram com um barco cheio de peixes."
ENGLISH = "The weather was warm this morning, so we walked to the market and bought fresh bread and apples."


def _said(tmp_path, voice: str, text: str):
    path = tmp_path / f"{voice}.wav"
    subprocess.run([espeak(), "-v", voice, "-w", str(path), text], check=True, capture_output=True)
    return path


@pytest.mark.parametrize(("voice", "text"), [("fr-fr", FRENCH), ("pt", PORTUGUESE)])
def test_other_language_falls_back_with_one_warning(tmp_path, voice, text):
    heard = listen(_said(tmp_path, voice, text))
    assert heard.method == "sound"
    assert len(heard.warnings) == 1 and heard.warnings[0].startswith(f"{voice}.wav: the speech sounds like another "
                                                                      "language than English")
    assert {c.value for c in heard.cues} - {"X"}  # the mouth moves with the sound


@pytest.mark.parametrize("voice", ["en-us", "en-gb-x-rp"])
def test_english_is_heard_as_english(tmp_path, voice):
    heard = listen(_said(tmp_path, voice, ENGLISH))
    assert heard.method == "recognised" and heard.warnings == ()


def test_the_warning_is_one_line_on_stderr(tmp_path):
    sound = _said(tmp_path, "fr-fr", FRENCH)
    result = subprocess.run([sys.executable, "-m", "toonvec", "export", str(sound), "-o", str(tmp_path / "c.tsv")],
                            capture_output=True, text=True, timeout=300, check=False)
    assert result.returncode == 0
    assert [line for line in result.stderr.splitlines() if line.startswith("toonvec: warning")] == [
        ("toonvec: warning: fr-fr.wav: the speech sounds like another language than English (its vowels match the "
         "English model poorly); the mouth follows the sound's energy and spectrum")]
    assert (tmp_path / "c.tsv").read_text().count("\n") > 5
