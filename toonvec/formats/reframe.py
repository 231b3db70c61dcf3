"""Animations made from animations: fitted to another canvas, or played at another rate.

Both stream: a fitted animation maps one drawing at a time through a
transform pen; a resampled one keeps two neighbouring drawings and
interpolates between them, which is possible because every frame has the
same topology.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import replace

from ..contracts import Animation, Drawing, PathOp
from ..draw.drawing import check_topology
from ..draw.pens import transformed
from ..errors import ExportError
from ..geometry import Affine


def transform_drawing(drawing: Drawing, transform: Affine, width: int, height: int) -> Drawing:
    """The drawing mapped through ``transform`` onto a ``width`` x ``height`` canvas."""
    shapes = [replace(s, path=transformed(s.path, transform), stroke_width=s.stroke_width * transform.mean_scale,
                      fill_gradient=s.fill_gradient and s.fill_gradient.mapped(transform.apply),
                      stroke_gradient=s.stroke_gradient and s.stroke_gradient.mapped(transform.apply))
              for s in drawing.shapes]
    # A uniform scale and shift commute with a rotation about the moved pivot.
    return Drawing(width, height, tuple(shapes), drawing.title, drawing.rotation, transform.apply(drawing.pivot))


def fit_canvas(animation: Animation, width: int, height: int) -> Animation:
    """Scale uniformly and centre, so the whole canvas fits ``width`` x ``height``."""
    if (animation.width, animation.height) == (width, height):
        return animation
    scale = min(width / animation.width, height / animation.height)
    offset_x = (width - animation.width * scale) / 2
    offset_y = (height - animation.height * scale) / 2
    transform = Affine(scale, 0.0, 0.0, scale, offset_x, offset_y)

    def frames() -> Iterator[Drawing]:
        for drawing in animation.frames():
            yield transform_drawing(drawing, transform, width, height)

    return Animation(width, height, animation.fps, animation.frame_count, frames, animation.title, animation.source_frames)


def lerp_drawing(a: Drawing, b: Drawing, t: float) -> Drawing:
    """The drawing a fraction ``t`` of the way from ``a`` to ``b`` (same topology)."""
    if t == 0.0:
        return a
    shapes = []
    for sa, sb in zip(a.shapes, b.shapes):
        ops = tuple(
            PathOp(
                pa.op,
                tuple((xa + (xb - xa) * t, ya + (yb - ya) * t) for (xa, ya), (xb, yb) in zip(pa.points, pb.points)),
            )
            for pa, pb in zip(sa.path, sb.path)
        )
        # A shape shown or hidden between the two (an artist's swap layer) takes the nearer one's opacity.
        shapes.append(replace(sa, path=ops, opacity=sa.opacity if t < 0.5 else sb.opacity))
    rotation = a.rotation + (b.rotation - a.rotation) * t
    return Drawing(a.width, a.height, tuple(shapes), a.title, rotation, a.pivot)


def resampled_count(animation: Animation, fps: float) -> int:
    """Frames at ``fps`` covering the same duration."""
    return max(1, round(animation.frame_count * fps / animation.fps))


def resample(animation: Animation, fps: float) -> Animation:
    """The same motion at ``fps``: output frame j shows time j / fps, interpolated linearly."""
    if math.isclose(fps, animation.fps):
        return animation
    count = resampled_count(animation, fps)
    ratio = animation.fps / fps

    def frames() -> Iterator[Drawing]:
        source = iter(animation.frames())
        current = next(source, None)
        if current is None:
            raise ExportError("the animation has no frames")
        following = next(source, None)
        index = 0
        for j in range(count):
            position = min(j * ratio, animation.frame_count - 1)
            while following is not None and position >= index + 1 - 1e-9:
                current, following, index = following, next(source, None), index + 1
            t = position - index
            if t <= 1e-9 or following is None:
                yield current
            else:
                check_topology(current, following, frame=index + 1)
                yield lerp_drawing(current, following, t)

    return Animation(animation.width, animation.height, fps, count, frames, animation.title)
