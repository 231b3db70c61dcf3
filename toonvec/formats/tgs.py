"""Telegram animated stickers: the Lottie JSON, gzipped, within Telegram's limits.

Telegram's rules (core.telegram.org/animated_stickers, see FORMATS.md
section 2): 512x512, 30 or 60 fps, at most 3 s, at most 64 KB compressed, and
none of a list of After Effects features (toonvec's Lottie uses none of them:
one shape layer of groups, paths, fills, strokes and transforms). The
animation is fitted to the canvas, resampled to 30 fps (60 when it runs
faster than 45 fps), and its tolerance raised step by step until the file
fits; if it never does, the export fails and nothing is written.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from itertools import islice
from pathlib import Path

from ..atomic import write_bytes_atomic
from ..contracts import DEFAULT_TOLERANCE, Animation, ExportReport, ProgressCallback
from ..errors import ExportError
from .lottie import lottie_bytes
from .plan import gzip_bytes, plan_keyframes, plan_report
from .reframe import fit_canvas, resample
from .tracks import read_tracks

SIZE = 512
MAX_SECONDS = 3.0
MAX_BYTES = 64 * 1024
RATES = (30, 60)
#: Each retry multiplies the tolerance by this...
TOLERANCE_STEP = 1.5
#: ...up to this many pixels (on the 512 px canvas), past which the face would visibly wobble.
MAX_TOLERANCE = 4.0


def sticker_rate(fps: float) -> int:
    """Telegram's rate nearest in spirit: 30 fps, or 60 fps for anything faster than 45."""
    return 60 if fps > 45 else 30


@dataclass(frozen=True, slots=True)
class StickerOptions:
    """Options of a Telegram sticker: the starting tolerance, and the largest file in bytes."""

    #: Where the tolerance starts; it is raised step by step until the sticker fits.
    tolerance: float = DEFAULT_TOLERANCE
    #: Telegram's 64 KB unless a smaller file is wanted.
    limit: int = MAX_BYTES


def export_tgs(
    animation: Animation,
    path: str | Path,
    options: StickerOptions = StickerOptions(),
    progress: ProgressCallback | None = None,
) -> ExportReport:
    """Write ``animation`` as a ``.tgs`` sticker, or raise ExportError saying which limit it breaks."""
    tolerance, limit = options.tolerance, options.limit
    fps = sticker_rate(animation.fps)
    # Half a sticker frame of slack: 3 s of a 29.97 fps clip is 90 frames, 3.003 s, and resamples
    # to the 90 frames of a 3 s sticker.
    if animation.duration > MAX_SECONDS + 0.5 / fps:
        raise ExportError(
            f"a Telegram sticker lasts at most {MAX_SECONDS:g} s and this animation lasts "
            f"{animation.duration:.3f} s ({animation.frame_count} frames at {animation.fps:g} fps); "
            f"pick at most 3 s of the clip with --start/--end",
            path=path,
        )
    sticker = resample(fit_canvas(animation, SIZE, SIZE), fps)
    most = round(MAX_SECONDS * fps)
    if sticker.frame_count > most:  # within the slack: drop the frame past 3 s
        frames = sticker.frames
        sticker = replace(sticker, frame_count=most, frames=lambda: islice(frames(), most))
    tracks = read_tracks(sticker, progress)
    tried = tolerance
    while True:
        plan = plan_keyframes(tracks, tried, motion=True, easing=True)
        data = gzip_bytes(lottie_bytes(plan, tgs=True))
        if len(data) <= limit:
            break
        if tried >= MAX_TOLERANCE:
            raise ExportError(
                f"the sticker is {len(data) / 1024:.1f} KB even at a tolerance of {tried:.2g} px, over "
                f"the {limit / 1024:g} KB limit; export a shorter part with --start/--end",
                path=path,
            )
        tried = min(MAX_TOLERANCE, tried * TOLERANCE_STEP)
    write_bytes_atomic(path, data)
    return plan_report("tgs", path, plan, len(data), len(data))
