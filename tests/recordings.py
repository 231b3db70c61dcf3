"""Real recordings with known transcripts, from the test data pocketsphinx's own source ships.

pocketsphinx's sdist (BSD-2-Clause, Carnegie Mellon University; fetched with pip, never committed)
holds ``test/data``: ``goforward.raw`` ("go forward ten meters"), ``something.raw``, ``numbers.raw``,
five read sentences from LibriVox's public-domain recording of *Sense and Sensibility* (``librivox/``,
with their transcription) and five card names (``cards/``). They are fetched once into a cache
folder (``TOONVEC_SPEECH_CACHE``, default ``~/.cache/toonvec-speech``) and kept as 16 kHz WAV.

``key_letters`` spells a transcript's words with the CMU dictionary and keeps the sounds a viewer
must see, in order: the closure of m, b, p (A), the teeth of f, v (G) and the rounding of w, oo and
the end of o (F, or E for o's start); ``in_order`` counts how many of them the cues show in that order.
"""

from __future__ import annotations

import importlib.metadata
import os
import subprocess
import sys
import tarfile
import wave
from pathlib import Path

import numpy as np

#: The recordings: file in test/data, and its transcript (from the sdist's own transcription files).
RECORDINGS = {
    "goforward": ("goforward.raw", "go forward ten meters"),
    "something": ("something.raw", "go somewhere and do something"),
    "austen-0880": ("librivox/sense_and_sensibility_01_austen_64kb-0880.wav", "he was not an ill disposed young man"),
    "austen-0890": ("librivox/sense_and_sensibility_01_austen_64kb-0890.wav",
                    "unless to be rather cold hearted and rather selfish is to be ill disposed"),
    "austen-0920": ("librivox/sense_and_sensibility_01_austen_64kb-0920.wav",
                    "had he married a more amiable woman he might have been made still more respectable than he was"),
    "austen-0930": ("librivox/sense_and_sensibility_01_austen_64kb-0930.wav", "he might even have been made amiable himself"),
    "austen-0870": ("librivox/sense_and_sensibility_01_austen_64kb-0870.wav",
                    ("and mister john dashwood had then leisure to consider how much there might be prudently in his "
                     "power to do for them")),
}
KEY = {"M": "A", "B": "A", "P": "A", "F": "G", "V": "G", "W": "F", "UW": "F", "OW": "EF"}


def cache() -> Path:
    return Path(os.environ.get("TOONVEC_SPEECH_CACHE", Path.home() / ".cache" / "toonvec-speech"))


def fetch(names=tuple(RECORDINGS)) -> dict[str, Path] | str:
    """The recordings as WAV files in the cache, or why they cannot be had (pip could not fetch the sdist)."""
    version = importlib.metadata.version("pocketsphinx")
    folder = cache() / f"pocketsphinx-{version}"
    wanted = {name: folder / f"{name}.wav" for name in names}
    if all(p.exists() for p in wanted.values()):
        return wanted
    folder.mkdir(parents=True, exist_ok=True)
    done = subprocess.run([sys.executable, "-m", "pip", "download", "--no-deps", "--no-binary", ":all:", "-d",
                           str(folder), f"pocketsphinx=={version}"], capture_output=True, text=True, check=False)
    sdists = sorted(folder.glob("pocketsphinx-*.tar.gz"))
    if done.returncode != 0 or not sdists:
        return f"pip could not fetch pocketsphinx {version}'s sdist: {(done.stderr or done.stdout).strip()[-300:]}"
    with tarfile.open(sdists[0]) as tar:
        for name in names:
            member = tar.extractfile(f"pocketsphinx-{version}/test/data/{RECORDINGS[name][0]}")
            assert member is not None
            raw = member.read()
            samples = np.frombuffer(raw, "<i2") if RECORDINGS[name][0].endswith(".raw") else _wav_samples(raw)
            part = wanted[name].with_suffix(".part")
            with wave.open(str(part), "wb") as out:
                out.setnchannels(1)
                out.setsampwidth(2)
                out.setframerate(16000)
                out.writeframes(samples.astype("<i2").tobytes())
            part.replace(wanted[name])
    sdists[0].unlink()
    return wanted


def _wav_samples(data: bytes) -> np.ndarray:
    import io

    with wave.open(io.BytesIO(data)) as f:
        assert f.getframerate() == 16000 and f.getnchannels() == 1 and f.getsampwidth() == 2
        return np.frombuffer(f.readframes(f.getnframes()), "<i2")


def key_letters(text: str) -> list[str]:
    """The key shapes of the transcript's sounds, in order (each a string of the letters that show it)."""
    from toonvec.voice.phones import decoder

    d = decoder(words=True)
    out = []
    for word in text.split():
        for phone in (d.lookup_word(word) or "").split():
            if phone in KEY and not (out and out[-1] == KEY[phone]):
                out.append(KEY[phone])
    return out


def in_order(cues, keys: list[str]) -> int:
    """How many of ``keys`` the cues' letters show in order (the longest common subsequence)."""
    letters = [c.value for c in cues]
    row = [0] * (len(letters) + 1)
    for key in keys:
        previous = row[:]
        for j, letter in enumerate(letters, start=1):
            row[j] = previous[j - 1] + 1 if letter in key else max(previous[j], row[j - 1])
    return row[-1]
