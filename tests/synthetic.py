"""A synthetic talking face: the real drawer, driven by a fixed script instead of a clip.

Used by the exporter tests and ``benchmarks/bench_export.py``. The script is
laid out on a 60-frame timeline and stretched to any frame count, so frame
20 (of 60) has the mouth wide open, frame 40 the eyes shut and frame 59 the
head turned with a roll; frame 0 is the neutral face. Frames are drawn on
demand, one at a time, so long animations cost no memory.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from toonvec.contracts import Animation
from toonvec.draw import Drawing, Pose, draw_face
from toonvec.model import load_model

#: Frames of the 60-frame script worth comparing: neutral, mouth open, eyes shut, head turned.
MOUTH_OPEN, EYES_SHUT, TURNED = 20, 40, 59
CHECK_FRAMES = (0, MOUTH_OPEN, EYES_SHUT, TURNED)

_SCRIPT_LENGTH = 59.0
_MOUTH = ((0, 8, 20, 28, 34, 48, 59), (0.0, 0.4, 1.0, 0.3, 0.0, 0.7, 0.2))
_CLOSED = ((0, 34, 38, 42, 46, 59), (0.0, 0.0, 1.0, 1.0, 0.0, 0.0))
_TURN = ((0, 12, 30, 45, 59), (0.0, -14.0, 0.0, 10.0, 20.0))
_ROLL = ((0, 30, 59), (0.0, -3.0, 4.0))
_GAZE = ((0, 15, 30, 59), (0.0, 3.0, -3.0, 1.0))


def script_value(table: tuple[tuple[float, ...], tuple[float, ...]], position: float) -> float:
    return float(np.interp(position, table[0], table[1]))


def pose_at(model, position: float) -> Pose:
    """The pose at ``position`` on the 60-frame script (fractions allowed)."""
    pts = dict(model.points)
    mouth = script_value(_MOUTH, position)
    closed = script_value(_CLOSED, position)
    gaze = script_value(_GAZE, position)

    def move(name: str, dx: float = 0.0, dy: float = 0.0) -> None:
        x, y = pts[name]
        pts[name] = (x + dx, y + dy)

    move("2.3", dy=24.0 * mouth)
    move("8.2", dy=26.0 * mouth)
    move("2.2", dy=-3.0 * mouth)
    for upper, lower, pupil in (("3.2", "3.4", "3.6"), ("3.1", "3.3", "3.5")):
        pupil_y = model.points[pupil][1]
        for lid in (upper, lower):
            x, y = model.points[lid]
            pts[lid] = (x, y + (pupil_y - y) * closed)
        move(pupil, dx=gaze)
    return Pose(pts, turn=script_value(_TURN, position), roll=script_value(_ROLL, position))


def frame_position(index: int, frame_count: int) -> float:
    """Where output frame ``index`` falls on the 60-frame script."""
    if frame_count <= 1:
        return 0.0
    return index * _SCRIPT_LENGTH / (frame_count - 1)


def talking_animation(frame_count: int = 60, fps: float = 30.0, size: int = 512, model_name: str = "male") -> Animation:
    """A streaming Animation of the scripted face."""
    model = load_model(model_name)

    def frames() -> Iterator[Drawing]:
        for k in range(frame_count):
            yield draw_face(model, pose_at(model, frame_position(k, frame_count)), size=size)

    first = draw_face(model, pose_at(model, 0.0), size=size)
    return Animation(first.width, first.height, fps, frame_count, frames, title=f"synthetic-{model_name}")


def drawing_at(index: int, frame_count: int = 60, size: int = 512, model_name: str = "male") -> Drawing:
    """Output frame ``index`` of :func:`talking_animation`, drawn alone."""
    model = load_model(model_name)
    return draw_face(model, pose_at(model, frame_position(index, frame_count)), size=size)


def custom_animation(poses, *, fps: float = 30.0, size: int = 512, model_name: str = "male", title: str = "custom") -> Animation:
    """An Animation of ``poses(model)`` (a function returning the list of poses), drawn on demand."""
    model = load_model(model_name)
    script = poses(model)

    def frames() -> Iterator[Drawing]:
        for pose in script:
            yield draw_face(model, pose, size=size)

    first = draw_face(model, script[0], size=size)
    return Animation(first.width, first.height, fps, len(script), frames, title=title)


def mouth_only(frame_count: int = 30) -> Animation:
    """Only the mouth moves: every other path is static."""

    def poses(model):
        out = []
        for k in range(frame_count):
            pts = dict(model.points)
            x, y = pts["2.3"]
            pts["2.3"] = (x, y + 20.0 * abs(np.sin(np.pi * k / 10)))
            out.append(Pose(pts))
        return out

    return custom_animation(poses, title="mouth-only")


def linear_slide(frame_count: int = 30) -> Animation:
    """The head slides sideways at a constant rate: every point that moves, moves linearly (the
    clothes belong to the body and stay), so two keyframes suffice."""

    def poses(model):
        return [Pose({n: (x - 10.0 + 20.0 * k / (frame_count - 1), y) for n, (x, y) in model.points.items()})
                for k in range(frame_count)]

    return custom_animation(poses, title="linear-slide")
