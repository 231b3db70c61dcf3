"""toonvec from Python: the same jobs as the command line, with the same defaults and bytes.

``toonvec.export("talk.mp4", "talk.json")`` writes what ``toonvec export talk.mp4
-o talk.json`` writes. Errors are the same ToonvecError tree; options are
named as the library spells them (``neutral_frame``, ``side_by_side``).
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable, Iterator, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .contracts import ExportReport, Track
from .model import FaceModel

if TYPE_CHECKING:  # the tracker package loads OpenCV; importing toonvec must not
    from concurrent.futures import Executor

    from .batch import ExportJob, ExportResult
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
    format unless ``format`` names one (``lottie``, ``svg``, ``tgs``, ``mp4``, ``html``,
    ``lottie-html``, ``m4a``, ``svg-frames``, ``png-frames``). ``options``: ``size``, ``fps``,
    ``start``, ``end``, ``face``, ``neutral_frame``, ``partial``, ``force``, ``tracker`` (a
    landmark backend other than dlib), ``audio`` (the clip's sound: True also writes it beside a
    vector output as ``.m4a``, False leaves it out of the MP4 and the page), and the format's own
    (``tolerance``; ``side_by_side`` for mp4; ``limit`` for tgs; ``player_url`` for lottie-html).
    ``progress`` draws a bar on stderr when it is a terminal.
    """
    from .job import make_job
    from .pipeline import run

    job = make_job(source, output, format=format, model=model, **options)
    return run(job, progress=progress)[0]


def export_many(
    jobs: Iterable[ExportJob | str | os.PathLike[str]],
    *,
    executor: Executor | None = None,
    workers: int | None = None,
) -> Iterator[ExportResult]:
    """Export many clips at once; yields each :class:`~toonvec.batch.ExportResult` (its report, or
    the error that stopped it) as it completes, a bad clip failing alone.

    A job is an :class:`~toonvec.batch.ExportJob` (``toonvec.export``'s arguments) or just a
    source. ``executor`` is any ``concurrent.futures.Executor``, such as a Dask cluster's
    ``Client.get_executor()``; by default a pool of ``workers`` processes (one per core) that
    each load the tracker once (``toonvec.batch.start_worker`` is that initializer, for a pool of
    one's own). A script that uses the default pool needs the usual
    ``if __name__ == "__main__":`` guard: its workers start as fresh processes.
    """
    from .batch import export_many as run_many

    return run_many(jobs, executor=executor, workers=workers)


def track(
    source: str | os.PathLike[str],
    output: str | os.PathLike[str] | None = None,
    *,
    force: bool = False,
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
    With ``output`` the track is also written there as a track file (what
    ``toonvec track`` writes), checked before any tracking like an export's output.
    """
    from .atomic import check_output_path, placed
    from .job import (
        check_span,
        check_window,
        open_source,
        planned_frames,
        refuse_beyond_limit,
        source_inputs,
    )
    from .pipeline import track_source
    from .tracker import save_track

    window = check_window(start, end)
    opened = open_source(source)
    check_span(opened, window)
    refuse_beyond_limit(planned_frames(opened, window, None), opened.path)
    target = None if output is None else Path(output)
    if target is not None:
        check_output_path(target, force=force, inputs=source_inputs(opened))
    replace = target is not None and os.path.lexists(target)  # allowed by the check; else created exclusively
    result = track_source(opened, window, face=face, partial=partial, progress=progress, smoothing=smoothing,
                          tracker=tracker)
    if target is not None:
        with placed(target, replace=replace, directory=False) as private:
            save_track(result, private)
    return result


def draw_model(
    output: str | os.PathLike[str],
    *,
    model: str | os.PathLike[str] | FaceModel = "male",
    turn: float = 0.0,
    size: int | None = None,
    background: str | None = None,
    force: bool = False,
) -> Path:
    """Draw a model's neutral face, frontal or turned by ``turn`` degrees of yaw, as SVG or PNG.

    A positive ``turn`` faces the image's left (the subject's right); ``MAX_YAW`` (30)
    reaches the model's largest turn.

    The extension of ``output`` picks the format; ``background`` (``#rrggbb``) fills a PNG.
    """
    from .atomic import check_output_path, placed
    from .contracts import Pose
    from .draw import draw_face
    from .errors import OptionError, UsageError
    from .formats.raster import write_png
    from .formats.svg import write_svg
    from .job import check_size, model_inputs
    from .model.facemodel import MAX_YAW

    check_size(size)
    if not (isinstance(turn, (int, float)) and math.isfinite(turn) and abs(turn) <= MAX_YAW):
        raise OptionError("turn", f"degrees of head yaw from {-MAX_YAW:g} to {MAX_YAW:g}", turn)
    if background is not None and not _is_colour(background):
        raise OptionError("background", "a colour like #ffffff", background)
    target = Path(output)
    suffix = target.suffix.lower()
    if suffix not in (".svg", ".png"):
        raise UsageError("the output must end in .svg or .png", path=target)
    face_model = model if isinstance(model, FaceModel) else load_model(model)
    check_output_path(target, force=force, inputs=model_inputs(face_model))
    replace = os.path.lexists(target)  # allowed by the check; otherwise created exclusively
    drawing = draw_face(face_model, Pose(face_model.points, turn=face_model.turn_for_yaw(turn)), size=size)
    with placed(target, replace=replace, directory=False) as private:
        if suffix == ".svg":
            write_svg(drawing, private)
        else:
            write_png(drawing, private, background=background)
    return target


def _is_colour(text: str) -> bool:
    return len(text) == 7 and text[0] == "#" and all(c in "0123456789abcdefABCDEF" for c in text[1:])


def load_model(name_or_path: str | os.PathLike[str]) -> FaceModel:
    """A built-in face model by name (``male``, ``female``) or a model JSON file, validated."""
    from .model import load_model as load

    return load(name_or_path)


__all__ = ["draw_model", "export", "export_many", "load_model", "track"]
