"""toonvec from Python: the same jobs as the command line, with the same defaults and bytes.

``toonvec.export("talk.mp4", "talk.json")`` writes what ``toonvec export talk.mp4
-o talk.json`` writes. Errors are the same ToonvecError tree; options are
named as the library spells them (``neutral_frame``, ``side_by_side``).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from .contracts import ExportReport, Track
from .model import FaceModel

if TYPE_CHECKING:  # the tracker package loads OpenCV; importing toonvec must not
    from .tracker.backend import Tracker


def export(
    source: str | os.PathLike[str],
    output: str | os.PathLike[str] | None = None,
    *,
    format: str | None = None,
    model: str | os.PathLike[str] | FaceModel = "male",
    progress: bool = False,
    **options: Any,
) -> ExportReport:
    """Turn a clip, a still image or a track file into a cartoon animation; returns what was written.

    ``output`` defaults to a file beside the source; its extension picks the
    format unless ``format`` names one (``lottie``, ``svg``, ``tgs``, ``mp4``,
    ``svg-frames``, ``png-frames``). ``options``: ``size``, ``fps``, ``start``,
    ``end``, ``face``, ``neutral_frame``, ``partial``, ``force``, ``tracker`` (a
    landmark backend other than dlib), and the format's own (``tolerance``; ``side_by_side`` for mp4; ``limit`` for tgs).
    ``progress`` draws a bar on stderr when it is a terminal.
    """
    from .job import make_job
    from .pipeline import run

    job = make_job(source, output, format=format, model=model, **options)
    return run(job, progress=progress)[0]


def track(
    source: str | os.PathLike[str],
    *,
    face: int = 0,
    smoothing: Mapping[str, float] | bool | None = None,
    start: float | None = None,
    end: float | None = None,
    partial: bool = False,
    progress: bool = False,
    tracker: Tracker | None = None,
) -> Track:
    """Track the face in a clip (or read a track file): named points, head pose and confidence per frame.

    ``smoothing``: ``None`` for the defaults, ``False`` for the raw tracker
    output, or One Euro settings such as ``{"eyes.min_cutoff": 1.0}``. ``tracker``
    is the landmark backend (any ``toonvec.tracker.backend.Tracker``; dlib by default).
    """
    from .job import check_span, check_window, open_source, planned_frames, refuse_beyond_limit
    from .pipeline import track_source

    window = check_window(start, end)
    opened = open_source(source)
    check_span(opened, window)
    refuse_beyond_limit(planned_frames(opened, window, None), opened.path)
    return track_source(opened, window, face=face, partial=partial, progress=progress, smoothing=smoothing,
                        tracker=tracker)


def load_model(name_or_path: str | os.PathLike[str]) -> FaceModel:
    """A built-in face model by name (``male``, ``female``) or a model JSON file, validated."""
    from .model import load_model as load

    return load(name_or_path)


__all__ = ["export", "load_model", "track"]
