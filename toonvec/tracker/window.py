"""The time window a track is limited to (``--start``/``--end``), checked the same everywhere."""

from __future__ import annotations

import math
import os
from dataclasses import replace

from toonvec.contracts import Track
from toonvec.errors import OptionError, UsageError

#: Frame times within this of a window's edge count as inside it (container times are rounded).
SLACK = 1e-9
#: Latest time a window may name (about 31 years): past it, a number is a typo, not a time.
MAX_SECONDS = 1e9


def check_window(start: float | None, end: float | None) -> None:
    """Refuse a window that is not two times in seconds, 0 or more, in order (naming the option)."""
    for name, value in (("start", start), ("end", end)):
        if value is not None and not (isinstance(value, (int, float)) and not isinstance(value, bool)
                                      and math.isfinite(value) and 0 <= value <= MAX_SECONDS):
            raise OptionError(name, f"a time in seconds from 0 to {MAX_SECONDS:g}", value)
    if start is not None and end is not None and end < start:
        raise OptionError("end", f"after start ({start:g} s)", end)


def window(track: Track, start: float | None, end: float | None, *, source: str | os.PathLike[str]) -> Track:
    """The frames of ``track`` from ``start`` to ``end`` seconds (either may be open).

    A window with no frame in it is a :class:`UsageError` naming ``source``, the track's file.
    """
    check_window(start, end)
    if start is None and end is None:
        return track
    lo = -math.inf if start is None else start - SLACK
    hi = math.inf if end is None else end + SLACK
    frames = tuple(o for o in track.frames if lo <= o.time <= hi)
    if not frames:
        raise UsageError(f"no frame of the track lies between {start} s and {end} s", path=source)
    return replace(track, frames=frames)
