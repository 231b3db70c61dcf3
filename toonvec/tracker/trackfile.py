"""Track files: a whole track as JSON, validated by ``schemas/track.schema.json`` both ways.

Writing validates what is emitted (one frame of each kind) and goes through a temporary file in
the target folder, renamed into place when complete (:func:`toonvec.atomic.atomic_path`), so no half-written
track is ever left. Reading treats the file as untrusted: its size is bounded before parsing,
NaN/Infinity are refused, deep nesting is caught, the schema bounds every array and number,
and frames must come in order. Every problem is a :class:`TrackError` naming the file and the
field. Each frame is checked and packed as it is parsed (:mod:`toonvec.tracker.packed`), so a
36,000-frame track is held in about 70 MB, never as the 530 MB of its JSON objects.

Numbers are rounded on writing (points to 1/1000 px, angles to 1/1000 degree; times are kept
exactly, they are the container's): far below the
tracker's own precision, and it keeps files small (about 2 kB per face frame).

``blinks`` and ``unreliable`` (frame ranges) report what was detected; files written before
they existed lack them and read back with none.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import replace
from typing import Any

from toonvec.atomic import atomic_path
from toonvec.clip import ClipInfo
from toonvec.contracts import Observation, Track
from toonvec.errors import TrackError
from toonvec.jsonio import check, load_schema, parse_json, read_bounded, validate
from toonvec.tracker.names import POINT_NAMES
from toonvec.tracker.packed import POINT_OFFSETS, NamedPoints, PackedPoints

SCHEMA = "track.schema.json"
FORMAT = "toonvec-track"
VERSION = 1
#: Largest track file read: the longest run toonvec makes (36 000 frames) at about 2 kB per face
#: frame, with room to spare. A bigger file is refused before it is parsed, which costs memory.
MAX_TRACK_BYTES = 100_000_000


def _frame_to_json(obs: Observation) -> dict[str, Any]:
    if not obs.found:
        return {"index": obs.index, "time": obs.time, "found": False}
    return {
        "index": obs.index,
        "time": obs.time,
        "found": True,
        "points": {name: [round(obs.points[name][0], 3), round(obs.points[name][1], 3)] for name in POINT_NAMES},
        "landmarks": [[round(x, 3), round(y, 3)] for x, y in obs.landmarks],
        "yaw": round(obs.yaw, 3),
        "pitch": round(obs.pitch, 3),
        "roll": round(obs.roll, 3),
        "confidence": round(obs.confidence, 4),
        "exposure": round(obs.exposure, 4),
        "eye_contrast": round(obs.eye_contrast, 4),
    }


def track_to_json(track: Track) -> dict[str, Any]:
    """The JSON document of a track (what :func:`save_track` writes)."""
    clip = track.clip
    return {
        "format": FORMAT,
        "version": VERSION,
        "clip": {"path": clip.path, "width": clip.width, "height": clip.height, "fps": clip.fps,
                 "frame_count": clip.frame_count},
        "smoothing": {key: float(value) for key, value in track.smoothing.items()},
        "warnings": list(track.warnings),
        "blinks": [list(r) for r in track.blinks],
        "unreliable": [list(r) for r in track.unreliable],
        "frames": [_frame_to_json(obs) for obs in track.frames],
    }


def save_track(track: Track, path: str | os.PathLike[str]) -> None:
    """Write ``track`` as a validated JSON track file, atomically.

    Every frame is made by one function, so the schema is checked on the document with one
    frame of each kind (the first with a face, the first without): a frame's shape cannot
    differ from its kind's. Checking all of them cost more than tracking (1.6 ms a frame, a
    minute for 36,000); the reader still checks every frame of what it is given, and
    ``json.dumps`` below refuses a NaN or infinity anywhere.
    """
    document = track_to_json(replace(track, frames=()))  # the frames are written one by one
    kinds = {obs.found: obs for obs in reversed(track.frames)}
    sample = {**document, "frames": [_frame_to_json(kinds[found]) for found in (True, False) if found in kinds]}
    validate(sample, SCHEMA, source=os.fspath(path), error=TrackError)
    text = _dumps(document, path)
    if not text.endswith('"frames":[]}'):
        raise AssertionError("the frames must come last in a track document")
    # The text json.dumps(document) would give, made a frame at a time: never the whole
    # document as Python objects (15 KB a frame) nor as one string.
    with atomic_path(path) as tmp, open(tmp, "w", encoding="utf-8") as handle:
        handle.write(text[:-2])
        for k, obs in enumerate(track.frames):
            handle.write(("," if k else "") + _dumps(_frame_to_json(obs), path))
        handle.write("]}\n")


def _dumps(value: Any, path: str | os.PathLike[str]) -> str:
    try:
        return json.dumps(value, allow_nan=False, separators=(",", ":"))
    except ValueError as exc:  # a NaN or infinity slipped into the track
        raise TrackError(f"cannot be written: {exc}", path=path) from None


#: What stands in for a frame already read when the rest of the document is checked.
_READ = {"index": 0, "time": 0, "found": False}


def _observation(item: dict[str, Any]) -> Observation:
    """The Observation of one valid frame, its points packed (:mod:`toonvec.tracker.packed`)."""
    index, time = int(item["index"]), float(item["time"])
    if not item["found"]:
        return Observation.missing(index, time)
    return Observation(
        index, time, True, NamedPoints.of(POINT_OFFSETS, item["points"]), PackedPoints.of(item["landmarks"]),
        float(item["yaw"]), float(item["pitch"]), float(item["roll"]), float(item["confidence"]),
        float(item.get("exposure", 0.0)), eye_contrast=float(item.get("eye_contrast", 0.0)),
    )


def _validate(document: Any, source: str) -> None:
    """Raise a TrackError naming the field if ``document`` is not a valid track (jsonschema explains)."""
    validate(document, SCHEMA, source=source, error=TrackError)


def track_from_json(document: Any, *, source: str) -> Track:
    """A Track from a parsed track document; validates it first."""
    _validate(document, source)
    return _track(document, [_observation(item) for item in document["frames"]], source)


def _track(document: dict[str, Any], frames: list[Observation], source: str) -> Track:
    """The Track of a valid document whose frames have been read into ``frames``; frames must
    come in order."""
    previous_index, previous_time = -1, -math.inf
    for i, obs in enumerate(frames):
        if obs.index <= previous_index:
            raise TrackError(f"field frames/{i}/index: {obs.index} does not follow {previous_index}", path=source)
        if obs.time < previous_time:
            raise TrackError(f"field frames/{i}/time: {obs.time} comes before the previous frame's {previous_time}",
                             path=source)
        previous_index, previous_time = obs.index, obs.time
    clip = document["clip"]
    info = ClipInfo(str(clip["path"]), int(clip["width"]), int(clip["height"]), float(clip["fps"]),
                    int(clip["frame_count"]))
    smoothing = {str(k): float(v) for k, v in document["smoothing"].items()}
    detected = {key: tuple((int(a), int(b)) for a, b in document.get(key, ())) for key in ("blinks", "unreliable")}
    return Track(info, tuple(frames), smoothing, tuple(document.get("warnings", ())), source, **detected)


def load_track(path: str | os.PathLike[str]) -> Track:
    """Read and check a track file; any problem is a TrackError naming the file and field."""
    source = os.fspath(path)
    frame = check(load_schema(SCHEMA)["properties"]["frames"]["items"])

    def read_frame(item: dict[str, Any]) -> Any:
        # Each frame is checked and packed as soon as it is parsed, so the document's frames
        # never exist as JSON lists (15 KB a frame): a frame-like object anywhere else, or an
        # invalid frame, stays as it is and the document's check below names it.
        return _observation(item) if "found" in item and frame(item) else item

    document = parse_json(read_bounded(source, max_bytes=MAX_TRACK_BYTES, error=TrackError, what="track file"),
                          source=source, error=TrackError, object_hook=read_frame)
    items = document.get("frames") if isinstance(document, dict) else None
    if not isinstance(items, list):
        _validate(document, source)  # refuses it, naming what is wrong
        raise TrackError("field frames: not a list of frames", path=source)  # (not reached)
    frames = [item for item in items if isinstance(item, Observation)]
    # The rest of the document is checked with a valid stand-in for each frame already read.
    _validate({**document, "frames": [_READ if isinstance(item, Observation) else item for item in items]}, source)
    if len(frames) != len(items):  # the check passed, so the frames left as objects are valid too
        frames = [item if isinstance(item, Observation) else _observation(item) for item in items]
    return _track(document, frames, source)
