"""A frame's points held as one array of doubles: what every Observation of a track keeps.

As Python objects, a frame's 37 named points, 68 landmarks and 31 rigid points were 136 tuples
of two floats and a dict (14.8 KB a frame read from a track file, 530 MB for the 36,000 frames
of one run; 17 KB a frame while a clip was tracked), held by the job for the whole export.
Packed, the same numbers are under 3 KB a frame, and every point reads back as the same
``(x, y)`` tuple of floats, exactly (doubles in, doubles out). The tracker packs what it
observes and the smoother what it computes (:data:`POINT_OFFSETS`); a track file's reader packs
what it parses. ``np.asarray`` of packed points is their (n, 2) array at once.
"""

from __future__ import annotations

from array import array
from collections.abc import (
    ItemsView,
    Iterable,
    Iterator,
    KeysView,
    Mapping,
    Sequence,
    ValuesView,
)
from typing import Any, overload

import numpy as np

from ..contracts import Point
from .names import POINT_NAMES


class PackedPoints(Sequence[Point]):
    """Points as a flat array ``x0, y0, x1, y1, ...``; each item is an ``(x, y)`` tuple."""

    __slots__ = ("_xy",)

    def __init__(self, xy: array) -> None:
        self._xy = xy

    @classmethod
    def of(cls, points: Iterable[Sequence[float]]) -> PackedPoints:
        return cls(array("d", (float(c) for p in points for c in (p[0], p[1]))))

    @classmethod
    def of_array(cls, points: np.ndarray) -> PackedPoints:
        """An (n, 2) array's points (as doubles: a float32 or int array's values widen exactly)."""
        return cls(doubles(points))

    def __array__(self, dtype: Any = None, copy: Any = None) -> np.ndarray:
        """The (n, 2) array of the points (a copy: the packed numbers stay as they are)."""
        return as_table(self._xy, dtype)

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

    @classmethod
    def of_array(cls, offsets: Mapping[str, int], points: np.ndarray) -> NamedPoints:
        """An (n, 2) array whose row k is the k-th name of ``offsets``, packed."""
        if len(points) != len(offsets):
            raise ValueError(f"{len(points)} points for {len(offsets)} names")
        return cls(offsets, doubles(points))

    @property
    def offsets(self) -> Mapping[str, int]:
        return self._offsets

    def table(self) -> np.ndarray:
        """The (n, 2) array of the points in the order of their names (a copy)."""
        return as_table(self._xy, None)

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

    def keys(self) -> KeysView[str]:
        return self._offsets.keys()

    def items(self) -> ItemsView[str, Point]:
        return _Items(self)

    def values(self) -> ValuesView[Point]:
        return _Values(self)

    def __repr__(self) -> str:
        return f"NamedPoints({dict(self)!r})"


class _Items(ItemsView[str, Point]):
    """A NamedPoints' items read straight from its array (the transformer walks them every frame)."""

    _mapping: NamedPoints

    def __iter__(self) -> Iterator[tuple[str, Point]]:
        xy = self._mapping._xy
        return ((name, (xy[k], xy[k + 1])) for name, k in self._mapping._offsets.items())


class _Values(ValuesView[Point]):
    _mapping: NamedPoints

    def __iter__(self) -> Iterator[Point]:
        xy = self._mapping._xy
        return ((xy[k], xy[k + 1]) for k in self._mapping._offsets.values())


def offsets(names: Sequence[str]) -> dict[str, int]:
    """Where each name's x is in a packed array of ``names``' points (make it once, share it)."""
    return {name: 2 * k for k, name in enumerate(names)}


#: Where each of the tracker's points (:data:`POINT_NAMES`) sits in a frame's packed points: one
#: mapping shared by every frame the tracker, the smoother and a track file's reader make.
POINT_OFFSETS = offsets(POINT_NAMES)


def doubles(points: np.ndarray) -> array:
    """An (n, 2) array's numbers as a flat array of doubles, ``x0, y0, x1, y1, ...``."""
    values = np.asarray(points)
    if values.ndim != 2 or values.shape[1] != 2:
        raise ValueError(f"points must be an (n, 2) array, not of shape {values.shape}")
    return array("d", np.ascontiguousarray(values, dtype=np.float64).tobytes())


def as_table(xy: array, dtype: Any) -> np.ndarray:
    """A flat array of doubles as a new (n, 2) array (of ``dtype`` when given)."""
    table = np.frombuffer(xy, dtype=np.float64).reshape(-1, 2) if len(xy) else np.empty((0, 2))
    return table.astype(dtype or np.float64)  # astype copies
