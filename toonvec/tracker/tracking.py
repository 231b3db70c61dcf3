"""Track a whole clip: frames -> backend fixes -> named points and pupils -> smoothed Track.

The stages per frame are: the backend (:class:`~toonvec.tracker.backend.Tracker`, dlib's by
default) gives a named fix (points, eye contours, rigid points, head angles) or nothing;
:mod:`~toonvec.tracker.pupils` finds the pupils in the eye contours;
:mod:`~toonvec.tracker.smoothing` filters points and angles within each run of consecutive
face frames. Frames without a face stay marked missing; nothing is interpolated across them.

A backend that reads grey levels only (``grey = True``, as dlib's does) is given grey frames:
a video is then decoded by an ffmpeg process on the other core, which decodes ahead while the
model loads (:mod:`toonvec.decoder`). A helper thread reads the frames a few ahead of tracking
(the pipe's reads release the interpreter lock); at most ``_PREFETCH`` wait in its queue.
"""

from __future__ import annotations

import os
import queue
import threading
from collections import deque
from collections.abc import Generator, Iterable, Mapping
from contextlib import closing
from dataclasses import replace

import cv2
import numpy as np

from toonvec.clip import Frame, open_clip
from toonvec.contracts import Observation, Point, Track
from toonvec.errors import NoFaceError, UsageError
from toonvec.progress import Progress
from toonvec.tracker.backend import Box, FaceFix, Tracker
from toonvec.tracker.blinks import detect_blinks
from toonvec.tracker.names import LEFT_PUPIL, POINT_NAMES, RIGHT_PUPIL
from toonvec.tracker.packed import POINT_OFFSETS, NamedPoints, PackedPoints
from toonvec.tracker.pupils import locate_pupils
from toonvec.tracker.reliability import (
    ReliabilitySettings,
    expression_weights,
    well_exposed,
)
from toonvec.tracker.smoothing import Smoothing, TrackSmoother
from toonvec.tracker.window import SLACK, check_window

_PREFETCH = 4
#: A backend's named points plus the pupils are packed when they are exactly these (dlib's are).
POINT_SET = frozenset(POINT_NAMES)


def resolve_smoothing(smoothing: Smoothing | Mapping[str, float] | bool | None) -> Smoothing:
    """``None``/``True`` = defaults, ``False`` = off, a mapping = defaults with overrides."""
    if smoothing is None or smoothing is True:
        return Smoothing()
    if smoothing is False:
        return Smoothing(enabled=False)
    if isinstance(smoothing, Smoothing):
        return smoothing
    if isinstance(smoothing, Mapping):
        return Smoothing.from_mapping(smoothing)
    raise UsageError(f"smoothing must be settings, a mapping or a bool, not {type(smoothing).__name__}")


def observe(index: int, time: float, image: np.ndarray, fix: FaceFix | None) -> Observation:
    """The unsmoothed observation for one frame from a backend's fix."""
    if fix is None:
        return Observation.missing(index, time)
    named = dict(fix.points)
    named[LEFT_PUPIL], named[RIGHT_PUPIL], _ = locate_pupils(image, fix.left_eye, fix.right_eye)
    # Packed (:mod:`toonvec.tracker.packed`): a clip's frames are all held until it is smoothed.
    points: Mapping[str, Point] = NamedPoints.of(POINT_OFFSETS, named) if named.keys() == POINT_SET else named
    confidence = float(np.clip(fix.confidence, 0.0, 1.0))
    return Observation(index, time, True, points, PackedPoints.of_array(fix.landmarks), fix.yaw, fix.pitch,
                       fix.roll, confidence, face_exposure(image, fix.box), PackedPoints.of_array(fix.rigid),
                       eye_distance(fix.left_eye, fix.right_eye), eye_contrast(image, fix.left_eye, fix.right_eye))


def eye_contrast(image: np.ndarray, left_eye: np.ndarray, right_eye: np.ndarray) -> float:
    """Grey-level spread in the middle of each eye over the median of the skin below it, averaged.

    An open eye shows dark iris and bright sclera side by side; a lid is skin, and flat. The
    strip is the eye's middle 70 % of width and 44 % of width in height (where iris and sclera
    are); the skin is a band 0.45-0.65 eye widths below the eye's centre.
    """
    height, width = image.shape[:2]
    values = []
    for eye in (left_eye, right_eye):
        (x0, _), (x1, _) = eye.min(axis=0), eye.max(axis=0)
        w = x1 - x0
        _, cy = eye.mean(axis=0)
        if w < 4:
            return 0.0

        def crop(top: float, bottom: float, left: float, right: float) -> np.ndarray:
            t, b = int(max(0, top)), int(min(height, bottom + 1))
            l, r = int(max(0, left)), int(min(width, right + 1))
            if b <= t or r <= l:
                return np.zeros(0)
            return grey_patch(image[t:b, l:r]).astype(np.float64)  # the two small patches only

        strip = crop(cy - 0.22 * w, cy + 0.22 * w, x0 + 0.15 * w, x1 - 0.15 * w)
        skin = crop(cy + 0.45 * w, cy + 0.65 * w, x0, x1)
        if strip.size == 0 or skin.size == 0 or np.median(skin) <= 0:
            return 0.0
        values.append(float(strip.std() / np.median(skin)))
    return float(np.clip(np.mean(values), 0.0, 100.0))


def eye_distance(left_eye: np.ndarray, right_eye: np.ndarray) -> float:
    """Distance between the centres (vertex means) of two eye contours: the face's unit of length."""
    return float(np.hypot(*(left_eye.mean(axis=0) - right_eye.mean(axis=0))))


def face_exposure(image: np.ndarray, box: Box) -> float:
    """Mean grey level (0..1) of the face's box, from a sparse grid of its pixels (cheap)."""
    height, width = image.shape[:2]
    x0, y0 = int(max(0, box[0])), int(max(0, box[1]))
    x1, y1 = int(min(width, box[2])), int(min(height, box[3]))
    if x1 <= x0 or y1 <= y0:
        return 0.0
    step = max(1, min(x1 - x0, y1 - y0) // 24)
    patch = grey_patch(image[y0:y1:step, x0:x1:step])
    return float(np.clip(patch.mean() / 255.0, 0.0, 1.0))


def grey_patch(patch: np.ndarray) -> np.ndarray:
    """A patch's grey levels, the same whether the frame was decoded grey or BGR (luma weights)."""
    if patch.ndim == 2:
        return patch
    return cv2.cvtColor(np.ascontiguousarray(patch), cv2.COLOR_BGR2GRAY)


def _prefetched(frames: Iterable[Frame], depth: int = _PREFETCH) -> Generator[Frame, None, None]:
    """Decode in a helper thread, ``depth`` frames ahead; errors surface in the caller's thread."""
    slots: queue.Queue[tuple[str, object]] = queue.Queue(maxsize=depth)
    stop = threading.Event()

    def produce() -> None:
        try:
            for frame in frames:
                while not stop.is_set():
                    try:
                        slots.put(("frame", frame), timeout=0.1)
                        break
                    except queue.Full:
                        continue
                if stop.is_set():
                    return
            slots.put(("end", None))
        except BaseException as exc:  # noqa: BLE001 - handed to the consumer, which re-raises it
            slots.put(("error", exc))

    worker = threading.Thread(target=produce, name="toonvec-decode", daemon=True)
    worker.start()
    try:
        while True:
            kind, item = slots.get()
            if kind == "frame":
                assert isinstance(item, Frame)
                yield item
            elif kind == "error":
                assert isinstance(item, BaseException)
                raise item
            else:
                return
    finally:
        stop.set()
        interrupt = getattr(frames, "interrupt", None)
        if interrupt is not None and worker.is_alive():
            interrupt()  # a decoder waiting on a stream that stalls lets go now, not at the stall bound
        while worker.is_alive():
            try:
                slots.get_nowait()
            except queue.Empty:
                worker.join(timeout=0.05)


def track_clip(path: str | os.PathLike[str], *, face: int = 0,
               smoothing: Smoothing | Mapping[str, float] | bool | None = None,
               progress: bool = False, partial: bool = False, start: float | None = None,
               end: float | None = None, tracker: Tracker | None = None,
               max_frames: int | None = None) -> Track:
    """Track the face in a clip (optionally only between ``start`` and ``end`` seconds).

    ``max_frames`` stops a clip that holds more frames in the window than that, while it is
    decoded: a container that announces no frame count (or a false one) cannot make a run
    track without end.

    Observation indices are the clip's frame indices. ``Track.clip.frame_count`` is the number
    of frames decoded when the clip was read to its end, else the container's count.

    ``face`` picks which face to follow (0 = the largest at the first detection). Raises
    :class:`ClipError` for a bad clip and :class:`NoFaceError` when no frame has a face.
    """
    settings = resolve_smoothing(smoothing)
    check_window(start, end)
    raw: list[Observation] = []
    decoded, reached_end = 0, True
    # A backend that reads grey levels only (dlib's) gets grey frames: decoded without colour.
    grey = True if tracker is None else bool(getattr(tracker, "grey", False))
    with open_clip(path, partial=partial, grey=grey) as clip, closing(_prefetched(clip)) as frames:
        info = clip.info
        if tracker is None:
            from toonvec.tracker.dlib import DlibTracker

            tracker = DlibTracker.for_clip(info.frame_count, face=face)
        else:
            tracker.reset()
        # Face-less frames the backend may have skipped searching; re-examined when a face appears.
        pending: deque[tuple[int, Frame]] = deque(maxlen=max(tracker.history, 0) or 1)
        with Progress(info.frame_count, progress, "track") as bar:
            for frame in frames:
                decoded += 1
                bar.update()
                if start is not None and frame.time < start - SLACK:
                    continue
                if end is not None and frame.time > end + SLACK:
                    reached_end = False
                    break
                if max_frames is not None and len(raw) >= max_frames:
                    raise UsageError(f"holds more than {max_frames} frames; toonvec makes at most {max_frames} in "
                                     "one run: pick a window with --start/--end", path=path)
                fix = tracker.observe(frame.image)
                if fix is None:
                    raw.append(Observation.missing(frame.index, frame.time))
                    if tracker.history > 0:
                        pending.append((len(raw) - 1, frame))
                    continue
                if pending:
                    earlier = list(reversed(pending))
                    for (position, old), back in zip(earlier, tracker.track_back([f.image for _, f in earlier])):
                        raw[position] = observe(old.index, old.time, old.image, back)
                    pending.clear()
                raw.append(observe(frame.index, frame.time, frame.image, fix))
            search = getattr(tracker, "search", None)
            if pending and search is not None:
                # The frames ended between two searches: the last one is searched too, so a face seen
                # only there is not missed (and is followed back through the frames before it).
                position, last = pending.pop()
                found = search(last.image)
                if found is not None:
                    raw[position] = observe(last.index, last.time, last.image, found)
                    earlier = list(reversed(pending))
                    for (older, old), back in zip(earlier, tracker.track_back([f.image for _, f in earlier])):
                        raw[older] = observe(old.index, old.time, old.image, back)
                pending.clear()
        frames.close()  # stop the decoder thread before the clip is released
        warnings, broken = clip.warnings, clip.error  # where its picture changed; the break a partial read kept
    where = "" if start is None and end is None else f" between {start or 0:g} s and {'the end' if end is None else f'{end:g} s'}"
    if not any(o.found for o in raw):
        which = "" if face == 0 else f" (face {face} was asked for)"
        broke = f"; decoding stopped early: {broken}" if broken is not None else ""
        raise NoFaceError(f"no face found in {len(raw)} frames{where}{which}{broke}", path=path)
    # A clip read to its end reports the frames it really had, not the container's estimate.
    clip_info = replace(info, frame_count=decoded) if reached_end else info
    smoother = TrackSmoother(settings)  # causal, so smoothing after the loop equals streaming it
    raw.reverse()  # each raw frame is let go as soon as it is smoothed (popped from the end)
    smoothed = tuple(smoother(raw.pop()) for _ in range(len(raw)))
    blinks, unreliable = detections(smoothed)
    return Track(clip_info, smoothed, settings.as_mapping(), warnings, blinks=blinks, unreliable=unreliable)


def detections(frames: tuple[Observation, ...]) -> tuple[tuple[tuple[int, int], ...], tuple[tuple[int, int], ...]]:
    """What the track file reports: the blinks, and the face frames too dark or unsure to draw as measured.

    Both are judged the way the transformer judges them (``toonvec.tracker.blinks`` and
    ``reliability``), so the report is what the animation does; the just-found ramp is a
    drawing choice, not a detection, and is left out.
    """
    weights = expression_weights(frames, ReliabilitySettings(appear_seconds=0.0))
    dim = [o.index for o, w in zip(frames, weights) if o.found and w < 1.0]
    ranges: list[tuple[int, int]] = []
    for index in dim:
        if ranges and ranges[-1][1] == index - 1:
            ranges[-1] = (ranges[-1][0], index)
        else:
            ranges.append((index, index))
    return detect_blinks(frames, well_exposed(frames)).ranges, tuple(ranges)
