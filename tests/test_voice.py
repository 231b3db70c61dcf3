"""The voice drives the face (#27): real pocketsphinx on real speech that espeak-ng makes here.

Words are spoken one at a time and joined with silences (tests/speech.py), so each word's window
is known: its key shape must show there (the closure of "map", the rounding of "who", the teeth
of "five", the open a of "father") and the silences must rest. Cue files are checked against
Rhubarb's layouts line by line; a sound alone exports to Lottie that rlottie plays.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from players import MIN_IOU, agreement, rlottie_frame, schema_errors
from speech import KEYS, WORDS, espeak, rest_share, speak, word_hits

pytest.importorskip("pocketsphinx")
if espeak() is None:  # scripts/test.sh installs it
    pytest.skip("needs Debian's espeak-ng (apt-get install espeak-ng)", allow_module_level=True)

import itertools

from toonvec.voice.listen import listen


def toonvec(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "toonvec", *map(str, args)], capture_output=True, text=True,
                          timeout=600, cwd=cwd, check=False)


@pytest.fixture(scope="module")
def spoken(tmp_path_factory):
    folder = tmp_path_factory.mktemp("speech")
    words = speak(WORDS, folder)
    (folder / "words.txt").write_text(" ".join(WORDS) + "\n")
    return words


def test_the_transcript_puts_every_words_shape_in_its_window(spoken):
    heard = listen(spoken.path, text=spoken.path.with_name("words.txt"))
    assert heard.method == "aligned" and heard.warnings == ()
    hits = word_hits(heard.cues, spoken)
    missed = [w for w, hit in hits.items() if not hit]
    assert len(missed) <= 2, missed  # the benchmark's target: 80 %
    for word in ("map", "bob", "mom", "who", "five", "father"):
        assert hits[word], (word, KEYS[word])
    assert rest_share(heard.cues, spoken) >= 0.9


def test_without_a_transcript_the_phones_still_give_most_shapes_and_rest(spoken):
    heard = listen(spoken.path)
    assert heard.method == "recognised"
    hits = word_hits(heard.cues, spoken)
    assert sum(hits.values()) >= len(hits) // 2, hits
    assert rest_share(heard.cues, spoken) >= 0.9
    assert heard.cues[0].value == "X" and heard.cues[0].start == 0.0 and heard.cues[-1].value == "X"


def test_cue_files_have_rhubarbs_layouts(spoken, tmp_path):
    text = spoken.path.with_name("words.txt")
    tsv, js = tmp_path / "talk.tsv", tmp_path / "talk.json"
    for out, extra in ((tsv, ()), (js, ("--format", "cues-json"))):
        result = toonvec("export", spoken.path, "--text", text, "-o", out, "-q", *extra)
        assert result.returncode == 0 and result.stderr == "", result.stderr
    lines = tsv.read_text().split("\n")
    assert lines[-1] == "" and all(re.fullmatch(r"\d+\.\d\d\t[ABCDEFGHX]", line) for line in lines[:-1]), lines
    starts = [float(line.split("\t")[0]) for line in lines[:-1]]
    assert starts[0] == 0.0 and starts == sorted(starts) and len(set(starts)) == len(starts)
    assert lines[0] == "0.00\tX" and lines[-2].endswith("\tX")
    raw = js.read_text()
    doc = json.loads(raw)
    assert list(doc) == ["metadata", "mouthCues"] and list(doc["metadata"]) == ["soundFile", "duration"]
    assert doc["metadata"]["soundFile"] == str(spoken.path)
    assert doc["metadata"]["duration"] == pytest.approx(spoken.duration, abs=0.05)
    cues = doc["mouthCues"]
    assert all(list(c) == ["start", "end", "value"] and c["value"] in "ABCDEFGHX" for c in cues)
    assert all(a["end"] == b["start"] for a, b in itertools.pairwise(cues))
    assert re.search(r'\n    \{ "start": 0\.00, "end": \d+\.\d\d, "value": "X" \},\n', raw)
    # The two files say the same: the TSV's lines are the JSON's starts (the rest at the end).
    assert [(f"{c['start']:.2f}", c["value"]) for c in cues] == [tuple(line.split("\t")) for line in lines[:-1]]


def test_a_sound_alone_exports_a_lottie_that_rlottie_plays(spoken, tmp_path):
    from toonvec.formats.raster import render_rgba
    from toonvec.model import load_model
    from toonvec.pipeline import animation_from_voice

    out = tmp_path / "talk.json"
    result = toonvec("export", spoken.path, "-o", out, "-q")
    assert result.returncode == 0, result.stderr
    doc = json.loads(out.read_text())
    assert schema_errors(doc) == [] and doc["fr"] == 30 and doc["op"] == round(spoken.duration * 30)
    heard = listen(spoken.path)
    animation = animation_from_voice(heard, load_model("male"))
    frames = list(animation.frames())
    _word, a, b = spoken.windows[4]  # father: the mouth wide open there, shut in the silence before
    open_frame = max(range(int(a * 30), int(b * 30) + 1), key=lambda k: _opening(frames[k]))
    rest_frame = int((a - 0.25) * 30)
    for k in (open_frame, rest_frame):
        assert agreement(rlottie_frame(doc, k, 512, 512), render_rgba(frames[k])) >= MIN_IOU, k
    assert _opening(frames[open_frame]) > 3 * max(_opening(frames[rest_frame]), 1.0)
    # Same file, same bytes: the blinks and head motion are seeded by the sound.
    again = tmp_path / "again.json"
    assert toonvec("export", spoken.path, "-o", again, "-q").returncode == 0
    assert again.read_bytes() == out.read_bytes()


def _opening(drawing) -> float:
    inside = next(s for s in drawing.shapes if s.name == "mouth-inside")
    ys = [p[1] for op in inside.path for p in op.points]
    return max(ys) - min(ys)


def _wav(path: Path, samples: np.ndarray, rate: int = 16000) -> Path:
    import wave

    with wave.open(str(path), "wb") as f:
        f.setnchannels(1)
        f.setsampwidth(2)
        f.setframerate(rate)
        f.writeframes(samples.astype("<i2").tobytes())
    return path


@pytest.mark.parametrize("kind", ["silence", "noise"])
def test_silence_or_noise_rests_with_one_warning(tmp_path, kind):
    rng = np.random.default_rng(1)
    samples = np.zeros(32000) if kind == "silence" else rng.normal(0, 3000, 32000)
    sound = _wav(tmp_path / f"{kind}.wav", samples)
    out = tmp_path / "cues.tsv"
    result = toonvec("export", sound, "-o", out)
    assert result.returncode == 0
    warnings = [line for line in result.stderr.splitlines() if "warning" in line]
    assert warnings == [f"toonvec: warning: no speech heard in {kind}.wav: the mouth rests"], result.stderr
    assert out.read_text() == "0.00\tX\n"


def _refused(result: subprocess.CompletedProcess, code: int, *fragments: str) -> None:
    lines = result.stderr.strip().splitlines()
    assert result.returncode == code and len(lines) == 1, result.stderr
    assert "Traceback" not in result.stderr and all(f in lines[0] for f in fragments), lines[0]


def test_bad_sounds_get_one_line_and_leave_nothing(tmp_path, spoken):
    short = _wav(tmp_path / "short.wav", np.zeros(1600))
    corrupt = tmp_path / "corrupt.mp3"
    corrupt.write_bytes(b"ID3" + bytes(range(256)) * 40)
    damaged = tmp_path / "damaged.mp3"  # a real MP3 whose frames from a third of the way in are garbage
    subprocess.run([_ffmpeg(), "-v", "error", "-f", "lavfi", "-i", "sine=f=220:d=3", "-c:a", "libmp3lame", str(damaged)],
                   check=True)
    data = bytearray(damaged.read_bytes())
    data[len(data) // 3 : -100] = bytes((i * 37) & 255 for i in range(len(data) // 3, len(data) - 100))
    damaged.write_bytes(bytes(data))
    mute = tmp_path / "mute.mp4"
    subprocess.run([_ffmpeg(), "-v", "error", "-f", "lavfi", "-i", "color=c=gray:s=64x64:d=1", "-c:v", "libx264",
                    "-pix_fmt", "yuv420p", str(mute)], check=True)
    long = tmp_path / "three-hours.wav"
    _wav(long, np.zeros(16))
    data = 3 * 3600 * 16000 * 2
    with open(long, "r+b") as f:  # a header that says three hours; the rest a sparse file's zeros
        header = bytearray(f.read(44))
        header[4:8], header[40:44] = (36 + data).to_bytes(4, "little"), data.to_bytes(4, "little")
        f.seek(0)
        f.write(header)
        f.truncate(44 + data)
    cases = [
        (short, (), 3, "lasts 0.10 s"),
        (corrupt, (), 3, "cannot be read as sound"),
        (damaged, (), 3, "its sound does not decode"),
        (mute, ("--mouth", "voice"), 3, "has no audio stream"),
        (long, (), 2, "at most 36000"),
    ]
    for source, extra, code, fragment in cases:
        out = tmp_path / "out.json"
        _refused(toonvec("export", source, "-o", out, *extra), code, str(source.name), fragment)
        assert not out.exists() and not any(p.name.startswith(".") for p in tmp_path.iterdir()), source


def test_a_transcript_that_is_not_the_speech_is_refused(spoken, tmp_path):
    wrong = tmp_path / "wrong.txt"
    wrong.write_text("hello there general\n")
    other = tmp_path / "other.txt"
    other.write_text("Привет, как дела\n")
    for text, fragment in ((wrong, "does not match the speech"), (other, "script")):
        out = tmp_path / "out.json"
        _refused(toonvec("export", spoken.path, "--text", text, "-o", out), 2, text.name, fragment)
        assert not out.exists()


def _ffmpeg() -> str:
    import imageio_ffmpeg

    return imageio_ffmpeg.get_ffmpeg_exe()


def test_a_clip_writes_cues_from_its_tracked_mouth_and_takes_the_voice_with_both(obama_clip, tmp_path):
    video, both = tmp_path / "video.tsv", tmp_path / "both.tsv"
    assert toonvec("export", obama_clip, "-o", video, "-q").returncode == 0
    result = toonvec("export", obama_clip, "--mouth", "both", "-o", both, "-q")
    assert result.returncode == 0, result.stderr
    for path in (video, both):
        lines = path.read_text().splitlines()
        assert lines[0] == "0.00\tX" and all(re.fullmatch(r"\d+\.\d\d\t[ABCDEFGHX]", line) for line in lines)
        assert len({line[-1] for line in lines}) >= 3, lines  # obama speaks: the mouth moves
    # Both: the tracked opening, with the voice's shapes on top; the video's frames and timing.
    lottie = tmp_path / "both.json"
    assert toonvec("export", obama_clip, "--mouth", "both", "-o", lottie, "-q").returncode == 0
    doc = json.loads(lottie.read_text())
    assert schema_errors(doc) == [] and doc["op"] == 60
    _refused(toonvec("export", obama_clip, "--text", lottie, "-o", tmp_path / "x.json"), 2, "--text")


def test_a_long_transcript_is_aligned_in_pieces_cut_at_the_pauses(tmp_path):
    # 45 s, 96 words, pauses of 0.15 s: one grammar search over all of it finds no path (the
    # transcript used to be refused as "word 'map' is not heard"); cut at the pauses, it fits.
    from speech import KEYS, letters_at

    from toonvec.voice.acoustics import measure
    from toonvec.voice.align_chunks import chunks
    from toonvec.voice.sound import read_speech

    words = [w for _ in range(8) for w in WORDS]
    spoken = speak(words, tmp_path, lead=0.3, gap=0.15, name="long.wav")
    text = tmp_path / "long.txt"
    text.write_text(" ".join(words) + "\n")
    assert len(chunks(measure(read_speech(spoken.path)).active)) >= 4
    heard = listen(spoken.path, text=text)
    assert heard.method == "aligned"
    # Where the search loses its way, the rest of that piece follows the phone loop, and says so.
    assert len(heard.warnings) <= 2 and all("follows phone recognition" in w for w in heard.warnings), heard.warnings
    hits = [any(x in KEYS[w] for x in letters_at(heard.cues, np.arange(a, b, 0.01))) for w, a, b in spoken.windows]
    assert sum(hits) >= 0.8 * len(hits), sum(hits)
    assert rest_share(heard.cues, spoken) >= 0.9
    # Words shared out wrong are absorbed, not lost: every repeat of the twelve shows most of its shapes.
    for k in range(8):
        assert sum(hits[12 * k : 12 * k + 12]) >= 7, (k, hits[12 * k : 12 * k + 12])
