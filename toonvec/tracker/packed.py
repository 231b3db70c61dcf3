"""A frame's points held as one array of doubles: what a track file's Observations keep.

Read back as Python objects, a frame's 37 named points and 68 landmarks were 105 tuples of
two floats and a dict (14.8 KB a frame, 530 MB for the 36,000 frames of one run, held by the job
for the whole export). Packed, the same numbers are 1.7 KB a frame, and every point reads back
as the same ``(x, y)`` tuple of floats, exactly (doubles in, doubles out).
"""

from __future__ import annotations

from array import array
from collections.abc import Iterable, Iterator, Mapping, Sequence
from typing import Any, overload

from ..contracts import Point


class PackedPoints(Sequence[Point]):
    """Points as a flat array ``x0, y0, x1, y1, ...``; each item is an ``(x, y)`` tuple."""

    __slots__ = ("_xy",)

    def __init__(self, xy: array) -> None:
        self._xy = xy

    @classmethod
    def of(cls, points: Iterable[Sequence[float]]) -> PackedPoints:
        return cls(array("d", (float(c) for p in points for c in (p[0], p[1]))))

    def __len__(self) -> int:
        return len(self._xy) // 2

    @overload
    def __getitem__(self, i: int) -> Point: ...
    @overload
    def __getitem__(self, i: slice) -> tuple[Point, ...]: ...
    def __getitem__(self, i: int | slice) -> Point | tuple[Point, ...]:
        if isinstance(i, slice):
            return tuple(self[k] for k in range(*i.indices(len(self))))
        if i < 0:
            i += len(self)
        if not 0 <= i < len(self):
            raise IndexError("point index out of range")
        xy = self._xy
        return (xy[2 * i], xy[2 * i + 1])

    def __iter__(self) -> Iterator[Point]:
        xy = self._xy
        return ((xy[k], xy[k + 1]) for k in range(0, len(xy), 2))

    def __eq__(self, other: object) -> bool:
        if isinstance(other, PackedPoints):
            return self._xy == other._xy
        if isinstance(other, (tuple, list)):
            return len(other) == len(self) and all(tuple(a) == b for a, b in zip(other, self))
        return NotImplemented

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"PackedPoints({list(self)!r})"


class NamedPoints(Mapping[str, Point]):
    """Named points packed in a fixed order of names: ``offsets`` maps a name to where its x is
    in ``xy`` (one mapping shared by every frame, not copied)."""

    __slots__ = ("_offsets", "_xy")

    def __init__(self, offsets: Mapping[str, int], xy: array) -> None:
        self._offsets = offsets
        self._xy = xy

    @classmethod
    def of(cls, offsets: Mapping[str, int], points: Mapping[str, Sequence[float]]) -> NamedPoints:
        """``points`` (one for every name of ``offsets``, made by :func:`offsets`) packed."""
        return cls(offsets, PackedPoints.of(points[name] for name in offsets)._xy)

    def __getitem__(self, name: str) -> Point:
        k = self._offsets[name]
        xy = self._xy
        return (xy[k], xy[k + 1])

    def __contains__(self, name: Any) -> bool:
        return name in self._offsets

    def __iter__(self) -> Iterator[str]:
        return iter(self._offsets)

    def __len__(self) -> int:
        return len(self._offsets)

    def __repr__(self) -> str:
        return f"NamedPoints({dict(self)!r})"


def offsets(names: Sequence[str]) -> dict[str, int]:
    """Where each name's x is in a packed array of ``names``' points (make it once, share it)."""
    return {name: 2 * k for k, name in enumerate(names)}
