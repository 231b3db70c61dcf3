"""What every animated exporter receives: a re-playable stream of drawings at a fixed rate."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass

from ..draw.drawing import Drawing


@dataclass(frozen=True, slots=True)
class Animation:
    """``frame_count`` drawings at ``fps``, all on a ``width`` x ``height`` canvas.

    ``frames()`` starts a fresh stream each time it is called, so an exporter
    that needs two passes (or a size-bounded retry) never holds every frame in
    memory unless it chooses to. Frame k is shown at time k / fps. Every
    drawing has the same topology (same shapes, same path operations).
    ``source_frames``, when given, yields the input video frame (BGR) shown
    at each output frame, for side-by-side previews.
    """

    width: int
    height: int
    fps: float
    frame_count: int
    frames: Callable[[], Iterator[Drawing]]
    title: str = "toonvec"
    source_frames: Callable[[], Iterator[object]] | None = None

    @property
    def duration(self) -> float:
        return self.frame_count / self.fps
