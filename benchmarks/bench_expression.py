"""Expression fidelity on the shared clips, with the real tracker (not a test; issue #12).

    python benchmarks/bench_expression.py [DATA_FOLDER]

Prints, for obama2s.mp4 (a blink at frames 23-26, a fade-in from black over 13-21, the
widest mouth at frame 32) and blink-smile.mp4 (one blink near 0.9 s, then a broad smile),
with both built-in models:

* the cartoon's eye height (mean of both eyes, as a share of the model's open height) on
  the blink's frames, the person's lid-gap/eye-width ratio raw and smoothed, and the eyes'
  contrast (the appearance cue) against the clip's median;
* how far the fade-in frames 13-17 are from the neutral pose (largest point distance as a
  share of the model's inter-ocular distance), without and with the lips' opening;
* the peak mouth opening (inner gap over mouth width) of the cartoon against the person's;
* the Spearman correlation of the cartoon's opening with the tracked inner-lip gap over
  all face frames;
* the blinks found, and those found in a steady clip made from blink-smile's first,
  blink-free 0.6 s played back and forth (it must get none).
"""

from __future__ import annotations

import math
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

from expression import LIPS, distance_from_neutral, eye_share, opening, spearman, steady_clip  # noqa: E402

from toonvec.contracts import Track
from toonvec.model import load_model
from toonvec.tracker import track_clip
from toonvec.tracker.blinks import detect_blinks
from toonvec.tracker.measures import eyes_ratio, mouth_ratio
from toonvec.tracker.reliability import well_exposed
from toonvec.transform import track_poses

DATA = Path(__file__).resolve().parent.parent.parent / "shared" / "data"
def report(name: str, track: Track, raw: Track, frames: dict[str, range]) -> None:
    blinks = detect_blinks(track.frames, well_exposed(track.frames))
    print(f"\n{name}: blinks at frames {list(blinks.ranges)} (open level {blinks.open_level:.3f})")
    found = [o for o in track.frames if o.found]
    for key, span in frames.items():
        if key == "blink":
            line = " ".join(f"{k}:{eyes_ratio(raw.frames[k].points):.3f}/{eyes_ratio(track.frames[k].points):.3f}"
                            for k in span)
            print(f"  person's lid ratio raw/smoothed, blink frames: {line}")
            typical = float(np.median([o.eye_contrast for o in track.frames if o.found]))
            seen = " ".join(f"{k}:{track.frames[k].eye_contrast / typical:.2f}" for k in span)
            print(f"  eye contrast (iris and sclera) over the clip's median, blink frames: {seen}")
    for model_name in ("male", "female"):
        model = load_model(model_name)
        poses = list(track_poses(track, model))
        out = [f"  {model_name}:"]
        for key, span in frames.items():
            if key in ("blink", "smile"):
                shares = [eye_share(poses[k].pose, model) for k in span]
                kind = "eye height, blink" if key == "blink" else "lowest eye height, smile"
                shown = " ".join(f"{s:.0%}" for s in shares) if key == "blink" else f"{min(shares):.0%}"
                out.append(f"{kind} {span.start}-{span.stop - 1}: {shown};")
            elif key == "fade":
                far = max(distance_from_neutral(poses[k].pose, model, LIPS) for k in span)
                lips = max(distance_from_neutral(poses[k].pose, model) for k in span)
                out.append(f"fade-in {span.start}-{span.stop - 1} from neutral: {far:.3f} IOD without the lips' "
                           f"opening, {lips:.3f} with;")
        ours = [opening(p.pose) for p in poses if p.found]
        theirs = [mouth_ratio(o.points) for o in found]
        gaps = [math.dist(o.points["2.2"], o.points["2.3"]) for o in found]
        k = int(np.argmax(theirs))
        out.append(f"peak opening frame {found[k].index}: cartoon {ours[k]:.3f} vs person {theirs[k]:.3f} "
                   f"({ours[k] / theirs[k] - 1:+.0%}); Spearman vs inner gap {spearman(ours, gaps):.3f}")
        print(" ".join(out))


def main() -> None:
    data = Path(sys.argv[1]) if len(sys.argv) > 1 else DATA
    for clip, frames in (
        ("obama2s.mp4", {"blink": range(23, 27), "fade": range(13, 18)}),
        ("blink-smile.mp4", {"blink": range(25, 31), "smile": range(35, 72)}),
    ):
        path = data / clip
        report(clip, track_clip(path), track_clip(path, smoothing=False), frames)
    with tempfile.TemporaryDirectory() as folder:
        steady = track_clip(steady_clip(data / "blink-smile.mp4", Path(folder) / "steady.mp4"))
        blinks = detect_blinks(steady.frames, well_exposed(steady.frames))
        print(f"\nsteady clip ({len(steady.frames)} frames, no blink): {len(blinks.ranges)} blinks found")


if __name__ == "__main__":
    main()
