"""Where a clip's lips shut for the voice's m, b and p (``mouth="both"``): the voice knows that they
shut, the video knows when.

The recogniser places a phone to within a few frames (on obama2s its closure came three frames
after the tracked lips met), and a closure drawn where the video shows the mouth open is a
visible mistake. So each closure cue (``A``) may move up to ``REACH`` seconds either way, no
further than halfway to the next closure, onto the frames where the tracked mouth is most
nearly shut; the closure keeps its length in frames. The frames it leaves show the video's mouth.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Sequence

from ..contracts import MouthCue
from ..transform.sequence import TimedPose

#: How far (seconds) a closure may move to meet the video's.
REACH = 0.12
CLOSURE = "A"


def _windows(cues: Sequence[MouthCue], reach: float) -> list[tuple[float, float]]:
    """Each closure's span of search (seconds of the sound), no two overlapping."""
    shut = [c for c in cues if c.value == CLOSURE]
    out = []
    for k, c in enumerate(shut):
        lo = max(c.start - reach, (shut[k - 1].end + c.start) / 2 if k else -float("inf"))
        hi = min(c.end + reach, (c.end + shut[k + 1].start) / 2 if k + 1 < len(shut) else float("inf"))
        out.append((lo, hi))
    return out


def _opening(item: TimedPose) -> float:
    p = item.pose.points
    return (p["2.3"][1] - p["2.2"][1]) / max(p["8.3"][0] - p["8.4"][0], 1e-9)


def _placed(held: list[tuple[TimedPose, str]]) -> Iterator[tuple[TimedPose, str]]:
    """One closure's frames, its ``A`` moved onto the run of them shut the most (nearest the voice's on a tie)."""
    letters = [letter for _, letter in held]
    marked = [k for k, letter in enumerate(letters) if letter == CLOSURE]
    n = max(len(marked), 1)
    was = marked[0] if marked else (len(held) - n) // 2
    openings = [_opening(item) if item.found else float("inf") for item, _ in held]
    spans = range(max(len(held) - n + 1, 1))
    best = min(spans, key=lambda j: (sum(openings[j : j + n]), abs(j - was)))
    for k, (item, letter) in enumerate(held):
        yield item, CLOSURE if best <= k < best + n else "" if letter == CLOSURE else letter


def placed_closures(timed: Iterable[TimedPose], letter_at: Callable[[float], str], cues: Sequence[MouthCue],
                    start: float, reach: float = REACH) -> Iterator[tuple[TimedPose, str]]:
    """Each tracked pose with the voice's letter for it (``letter_at`` seconds of the sound, the pose's
    time less ``start``), the closures moved onto the video's ("" where a closure left)."""
    windows = iter(_windows(cues, reach))
    window = next(windows, None)
    held: list[tuple[TimedPose, str]] = []
    for item in timed:
        t = item.time - start
        letter = letter_at(t)
        while window is not None and t >= window[1]:
            yield from _placed(held) if held else ()
            held, window = [], next(windows, None)
        if window is not None and t >= window[0]:
            held.append((item, letter))
        else:
            yield item, letter
    if held:
        yield from _placed(held)
