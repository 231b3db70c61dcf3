"""Replay a saved track: the tracker's result read back from a track file, no video, no dlib.

A track file holds everything the later stages need (named points, head angles, exposure),
so exporting from one needs neither the clip nor a landmark backend: this module imports
neither dlib nor the backend code, and a machine without dlib can still export.
"""

from __future__ import annotations

import os

from toonvec.contracts import Track
from toonvec.tracker.trackfile import load_track
from toonvec.tracker.window import window


def replay_track(path: str | os.PathLike[str], *, start: float | None = None, end: float | None = None) -> Track:
    """The track saved in ``path``, limited to ``start``..``end`` seconds when given.

    Raises :class:`TrackError` for a bad file and :class:`UsageError` (naming the file) when
    the window is malformed or holds no frame.
    """
    return window(load_track(path), start, end, source=path)
