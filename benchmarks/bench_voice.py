"""The voice's lip sync, measured on speech with known content (issue #27).

Speech: Debian's espeak-ng speaks twelve words one at a time, joined with silences (tests/speech.py),
so every word's window is known. Printed:

* word-shape hit rate: the share of words whose key shape (the closure of "map", the rounding of
  "who", the teeth of "five", the open a of "father") shows inside the word's window, with the
  transcript (``--text``) and without it (phone recognition);
* silence rest rate: the share of the silences' frames at rest (X), 0.1 s in from each end;
* boundary timing: how far the mouth's first shape and its return to rest are from each word's
  start and end, in frames at 30 fps (median and the share within 2 frames);
* speed: a whole ``toonvec export`` (Lottie) of a minute of speech (144 words, 0.15 s pauses) against
  decoding its audio alone, with and without its transcript, and the minute's hit rate per word;
* with ``--clip``: on a clip with a face and a voice (default the shared obama2s), the mouth's
  opening frame by frame, as ``--mouth video``, ``both`` and ``voice`` draw it (the built-in model's
  inner-lip gap over its width), against the tracked opening (the tracked inner-lip gap over the
  mouth's width): Spearman's rank correlation, and for ``both`` how often the voice shut the lips
  where the tracked mouth was open. The issue's bar: ``both`` not worse than ``video``.

    python3 benchmarks/bench_voice.py [--minute] [--clip [CLIP]]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from speech import (
    KEYS,
    WORDS,
    boundary_errors,
    espeak,
    letters_at,
    rest_share,
    speak,
    word_hits,
)

from toonvec.voice.listen import listen


def quality(folder: Path) -> None:
    spoken = speak(WORDS, folder)
    text = folder / "words.txt"
    text.write_text(" ".join(WORDS) + "\n")
    for label, transcript in (("with --text", text), ("without --text", None)):
        heard = listen(spoken.path, text=transcript)
        hits = word_hits(heard.cues, spoken)
        errors = [e * 30 for e in boundary_errors(heard.cues, spoken)]
        missed = [w for w, hit in hits.items() if not hit]
        print(f"{label:15s} words with their key shape {sum(hits.values())}/{len(hits)} "
              f"({sum(hits.values()) / len(hits):.0%}), missed {missed or '-'}")
        print(f"{'':15s} silence at rest {rest_share(heard.cues, spoken):.1%}; boundaries: median "
              f"{statistics.median(errors):.2f} frames, {sum(e <= 2 for e in errors) / len(errors):.0%} within 2 frames")


def speed(folder: Path) -> None:
    """A minute of speech: the words again and again, as one file."""
    words = [w for _ in range(12) for w in WORDS]
    spoken = speak(words, folder, lead=0.3, gap=0.15, name="minute.wav")
    import imageio_ffmpeg

    ffmpeg = imageio_ffmpeg.get_ffmpeg_exe()
    start = time.perf_counter()
    subprocess.run([ffmpeg, "-v", "error", "-i", str(spoken.path), "-ac", "1", "-ar", "16000", "-f", "s16le", "-"],
                   check=True, capture_output=True)
    decode = time.perf_counter() - start
    for label, extra in (("", []), (" --text", ["--text", str(folder / "minute.txt")])):
        (folder / "minute.txt").write_text(" ".join(words) + "\n")
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "toonvec", "export", str(spoken.path), "-o", str(folder / "m.json"),
                        "-f", "-q", *extra], check=True)
        took = time.perf_counter() - start
        print(f"export{label:7s} of {spoken.duration:.1f} s of speech: {took:.2f} s, {spoken.duration / took:.1f}x "
              f"real time (decoding the audio alone: {decode:.3f} s)")
    for label, transcript in (("with --text", folder / "minute.txt"), ("without --text", None)):
        heard = listen(spoken.path, text=transcript)
        hits = [any(x in KEYS[w] for x in letters_at(heard.cues, [a + k / 100 for k in range(int((b - a) * 100))]))
                for w, a, b in spoken.windows]
        print(f"the minute {label:15s} words with their key shape {sum(hits)}/{len(hits)} ({sum(hits) / len(hits):.0%}), "
              f"silence at rest {rest_share(heard.cues, spoken):.1%}, {len(heard.warnings)} stretches left to the phone loop")


def spearman(a, b) -> float:
    """Rank correlation (ties get their mean rank)."""
    from scipy.stats import spearmanr

    return float(spearmanr(a, b).statistic)


def clip_opening(clip: Path) -> None:
    import numpy as np

    from toonvec.model import load_model
    from toonvec.pipeline import load_source
    from toonvec.tracker.measures import mouth_ratio
    from toonvec.transform import TransformSettings, track_poses
    from toonvec.transform.series import pose_series
    from toonvec.voice.poses import voice_poses, voiced_track

    model = load_model("male")
    names = tuple(model.points)
    i22, i23, i83, i84 = (names.index(n) for n in ("2.2", "2.3", "8.3", "8.4"))
    track = load_source(clip)
    heard = listen(clip)
    found = np.array([o.found for o in track.frames])
    tracked = np.array([mouth_ratio(o.points) if o.found else np.nan for o in track.frames])
    start, count = track.frames[0].time, len(track.frames)
    jaw = TransformSettings().jaw_share

    def opening(timed) -> np.ndarray:
        p = pose_series(timed, names, count).points
        return (p[:, i23, 1] - p[:, i22, 1]) / np.maximum(p[:, i83, 0] - p[:, i84, 0], 1e-9)

    video = opening(track_poses(track, model))
    both = opening(voiced_track(track_poses(track, model), model, heard.cues, jaw_share=jaw, start=start))
    fps = track.clip.fps
    voice = opening(voice_poses(model, heard.cues, heard.motion, fps, count, jaw_share=jaw, start=start))
    print(f"{clip.name}: {count} frames at {fps:g} fps, face in {found.sum()}, voice {heard.method}, "
          f"cues {' '.join(c.value for c in heard.cues)}")
    for label, drawn in (("video", video), ("both", both), ("voice", voice)):
        print(f"  --mouth {label:5s} opening against the tracked: Spearman {spearman(drawn[found], tracked[found]):.4f}")
    changed = np.flatnonzero(found & (np.abs(both - video) > 1e-9))
    print(f"  both changed the opening of {len(changed)} frames (tracked median {np.median(tracked[found]):.3f}): "
          + ", ".join(f"{k} tracked {tracked[k]:.3f} video {video[k]:.3f} both {both[k]:.3f}" for k in changed))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minute", action="store_true", help="also time the export of a minute of speech")
    parser.add_argument("--clip", nargs="?", const=Path("/work/shared/data/obama2s.mp4"), type=Path,
                        help="only compare the video's, both's and the voice's mouth opening on a clip")
    args = parser.parse_args()
    if args.clip is not None:
        clip_opening(args.clip)
        return
    if espeak() is None:
        sys.exit("bench_voice: needs Debian's espeak-ng (apt-get install espeak-ng)")
    with tempfile.TemporaryDirectory() as tmp:
        quality(Path(tmp))
        if args.minute:
            speed(Path(tmp))


if __name__ == "__main__":
    main()
