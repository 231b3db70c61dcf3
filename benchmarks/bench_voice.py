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
  where the tracked mouth was open. The issue's bar: ``both`` not worse than ``video``;
* with ``--language``: whether speech in another language is heard as such without ``--language``
  (toonvec.voice.language: the phone loop's vowels' score per frame), on espeak-ng sentences in six
  English voices and eighteen other languages and on the English recordings pocketsphinx's sdist
  ships: how many other languages are caught, and that no English input is;
* with ``--real``: pocketsphinx's own test recordings (its sdist, fetched with pip into a cache:
  tests/recordings.py; BSD-2-Clause, the LibriVox sentences public domain): the transcript's key
  shapes (closures of m b p, teeth of f v, rounding of w oo o) shown in order, with the transcript
  and without it.

    python3 benchmarks/bench_voice.py [--minute] [--clip [CLIP]] [--language] [--real]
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


#: One sentence a voice (written for this benchmark): six English voices, eighteen other languages.
SENTENCES = {
    "en-us": "The weather was warm this morning, so we walked to the market and bought fresh bread and apples.",
    "en-gb": "My brother fixed the old bicycle in the garden before the rain started again in the afternoon.",
    "en-gb-scotland": "Please remember to close the window when you leave the office tonight, because it gets cold.",
    "en-us-nyc": "We watched a movie about a family who moved to a farm and learned to grow their own food.",
    "en-029": "Five people from the village went fishing on Monday and came back with a boat full of fish.",
    "en-gb-x-rp": "Would you mind passing me the book on the top shelf, the blue one next to the map of Paris.",
    "fr-fr": "Ce matin il faisait beau, alors nous sommes allés au marché acheter du pain frais et des pommes.",
    "de": "Mein Bruder hat gestern das alte Fahrrad im Garten repariert, bevor es wieder zu regnen begann.",
    "es": "Por favor, recuerda cerrar la ventana cuando salgas de la oficina esta noche, porque hace frío.",
    "it": "Abbiamo visto un film su una famiglia che si è trasferita in campagna per coltivare il proprio cibo.",
    "pt": "Cinco pessoas da aldeia foram pescar na segunda-feira e voltaram com um barco cheio de peixes.",
    "nl": "Zou je mij het boek op de bovenste plank willen geven, het blauwe naast de kaart van Parijs.",
    "pl": "Dzisiaj rano było ciepło, więc poszliśmy na targ kupić świeży chleb i kilka jabłek.",
    "ru": "Сегодня утром было тепло, поэтому мы пошли на рынок и купили свежий хлеб и яблоки.",
    "cmn": "今天早上天气很暖和，所以我们走到市场买了新鲜的面包和苹果。",
    "ja": "今朝は暖かかったので、市場まで歩いて新しいパンとりんごを買いました。",
    "hi": "आज सुबह मौसम गर्म था, इसलिए हम बाज़ार गए और ताज़ी रोटी और सेब खरीदे।",
    "ar": "كان الجو دافئا هذا الصباح فذهبنا إلى السوق واشترينا خبزا طازجا وتفاحا.",
    "tr": "Bu sabah hava sıcaktı, bu yüzden pazara yürüdük ve taze ekmek ile elma aldık.",
    "fi": "Tänä aamuna oli lämmintä, joten kävelimme torille ja ostimme tuoretta leipää ja omenoita.",
    "sv": "I morse var det varmt, så vi gick till torget och köpte färskt bröd och äpplen.",
    "sw": "Asubuhi ya leo hali ya hewa ilikuwa ya joto, kwa hiyo tulitembea sokoni na kununua mkate na matunda.",
    "vi": "Sáng nay trời ấm, nên chúng tôi đi bộ ra chợ và mua bánh mì tươi với táo.",
    "ko": "오늘 아침은 날씨가 따뜻해서 시장에 걸어가서 신선한 빵과 사과를 샀어요.",
}


def languages(folder: Path) -> None:
    from recordings import fetch

    from toonvec.voice.acoustics import measure
    from toonvec.voice.language import likely_english, vowel_fit
    from toonvec.voice.recognise_chunks import recognise_long
    from toonvec.voice.sound import read_speech

    inputs = []
    for voice, text in SENTENCES.items():
        path = folder / f"say-{voice}.wav"
        subprocess.run([espeak(), "-v", voice, "-w", str(path), text], check=True, capture_output=True)
        inputs.append((voice, voice.startswith("en"), path))
    inputs += [("12 words", True, speak(WORDS, folder).path)]
    real = fetch()
    inputs += [] if isinstance(real, str) else [(name, True, path) for name, path in real.items()]
    if isinstance(real, str):
        print(f"(no real recordings: {real})")
    caught = {True: 0, False: 0}
    for label, english, path in inputs:
        speech = read_speech(path)
        active = measure(speech).active
        phones, _ = recognise_long(speech, active, lambda: None)
        fit, frames = vowel_fit(phones, active)
        other = not likely_english(phones, active)
        caught[english] += other
        print(f"  {label:16s} {'English' if english else 'other':7s} vowels {fit:6.1f} a frame over {frames:4d} frames: "
              f"{'taken for another language' if other else 'English'}")
    others = sum(not e for _, e, _ in inputs)
    print(f"other languages caught {caught[False]}/{others}; English inputs taken for another language "
          f"{caught[True]}/{len(inputs) - others}")


def real_speech(folder: Path) -> None:
    from recordings import RECORDINGS, fetch, in_order, key_letters

    got = fetch()
    if isinstance(got, str):
        sys.exit(f"bench_voice: {got}")
    totals = {"with --text": [0, 0], "without --text": [0, 0]}
    for name, path in got.items():
        text = RECORDINGS[name][1]
        keys = key_letters(text)
        transcript = folder / f"{name}.txt"
        transcript.write_text(text + "\n")
        row = []
        for label, given in (("with --text", transcript), ("without --text", None)):
            heard = listen(path, text=given)
            shown = in_order(heard.cues, keys)
            totals[label][0] += shown
            totals[label][1] += len(keys)
            row.append(f"{label} {shown}/{len(keys)} ({heard.method})")
        print(f"  {name:12s} {''.join(k[0] for k in keys):10s} " + ", ".join(row) + f"   '{text[:40]}'")
    for label, (shown, count) in totals.items():
        print(f"key shapes in transcript order {label}: {shown}/{count} ({shown / count:.0%})")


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
    parser.add_argument("--language", action="store_true", help="only check which speech is taken for another language")
    parser.add_argument("--real", action="store_true", help="only check pocketsphinx's recordings' key shapes")
    args = parser.parse_args()
    if args.clip is not None:
        clip_opening(args.clip)
        return
    if args.real:
        with tempfile.TemporaryDirectory() as tmp:
            real_speech(Path(tmp))
        return
    if espeak() is None:
        sys.exit("bench_voice: needs Debian's espeak-ng (apt-get install espeak-ng)")
    with tempfile.TemporaryDirectory() as tmp:
        if args.language:
            languages(Path(tmp))
            return
        quality(Path(tmp))
        if args.minute:
            speed(Path(tmp))


if __name__ == "__main__":
    main()
