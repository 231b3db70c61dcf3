"""A reader of dlib's serialised ``shape_predictor`` file, in numpy: the cascade as plain arrays.

dlib writes every number of the file as a *packed integer*: a header byte (its low four bits the
count of bytes that follow, 1 to 8, its bit 0x80 the sign) and the magnitude, least significant
byte first. A float is two of them, an integer mantissa and a power of two. The shape predictor
is, in this order: a version (1), the initial shape (a column matrix: its rows and columns, then
its values as x0, y0, x1, y1 ...), the forests (per cascade level, per tree: the splits, each
two feature-pixel indices and a threshold, then the leaves, each a column matrix like the
initial shape), the feature pixels' anchor landmarks (per level) and their offsets from them
(per level, an x and a y). Found on ``face_recognition_models``' 68-point file (15 levels of
500 trees of depth 4, 500 feature pixels a level), whose 33.4 M numbers a Python loop reads in
about 27 s; this reader takes 1.9-2.5 s (1.1 s of it finding where the numbers start), every
array equal to the loop's.

The numbers are length-prefixed, so where one starts depends on all those before it. Here the
bytes are cut into chunks and every chunk is walked from its first byte at once, one numpy step
per number for all chunks together. A walk started inside a number falls into step with the
true one within a few numbers (it soon lands on a header the true walk also lands on); so each
chunk's walk is continued into the next chunk until it meets that chunk's own walk, which
fixes the few numbers the next chunk's walk got wrong at its start. Every number's place is then
known, and the values are read in one gather. The layout is regular (every level has as many
trees, every tree as many splits and leaves), so the rest is reshaping, checked throughout: a
file of another layout is refused (:class:`DlibFileError`), never misread.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

#: Bytes per chunk of the parallel walk: fewer chunks mean more numpy steps, each on fewer numbers
#: (16 KB measured fastest: 0.6 s for the 68-point file, against 1.1 s at 4 KB and 64 KB).
CHUNK = 16384
#: Numbers a chunk's walk may go into the next chunk before it must have met that chunk's walk.
MEET_WITHIN = 64


class DlibFileError(ValueError):
    """The file is not a shape predictor as this reader knows dlib to write one."""


@dataclass(frozen=True, slots=True)
class CascadeArrays:
    """A shape predictor's cascade, as dlib holds it, in plain arrays (``L`` levels, ``T`` trees a
    level, ``S`` splits a tree (``S + 1`` leaves), ``P`` feature pixels a level, ``N`` points)."""

    initial_shape: np.ndarray  # (N, 2) float32: the mean face, in the box's unit square
    split_pixels: np.ndarray  # (L, T, S, 2) int16: the two feature pixels a split compares
    thresholds: np.ndarray  # (L, T, S) float32: go left when the first minus the second is above it
    leaves: np.ndarray  # (L, T, S + 1, N, 2) float32: what a leaf adds to the shape
    anchors: np.ndarray  # (L, P) int16: the landmark each feature pixel is placed from
    deltas: np.ndarray  # (L, P, 2) float32: its offset from that landmark, in the initial shape's frame


def read_padded(path: str) -> tuple[np.ndarray, int]:
    """The file's bytes with 16 zero bytes after them (so reads of 8 bytes past a number stay
    inside), read straight into the array; and the file's size."""
    with open(path, "rb", buffering=0) as handle:
        size = os.fstat(handle.fileno()).st_size
        buffer = np.empty(size + 16, np.uint8)
        got = 0
        view = memoryview(buffer)
        while got < size:
            count = handle.readinto(view[got:size])
            if not count:
                raise DlibFileError("the file ended while being read")
            got += count
    buffer[size:] = 0
    return buffer, size


def packed_integers(buffer: np.ndarray, size: int) -> np.ndarray:
    """Every packed integer of ``buffer[:size]`` (which must hold only such numbers), as int64;
    ``buffer`` is padded with 16 zero bytes (:func:`read_padded`)."""
    if size == 0:
        return np.zeros(0, np.int64)
    starts = _number_starts(buffer, size)
    headers = buffer[starts]
    counts = headers & 15
    if (headers & 0x70).any() or (counts == 0).any():
        raise DlibFileError("a number's header byte is not dlib's")
    longest = int(counts.max())
    # The magnitude: four (or eight) bytes read at once through an overlapping view, cut to the
    # number's length by shifting its upper bytes out. dlib writes 32-bit numbers in at most four.
    kind, bits = (np.uint32, 32) if longest <= 4 else (np.uint64, 64)
    words = np.ndarray((size + 8,), dtype=kind, buffer=buffer, offset=0, strides=(1,))
    starts += 1
    magnitudes = words[starts]
    del starts
    shifts = (bits - 8 * counts).astype(np.uint8)
    np.left_shift(magnitudes, shifts, out=magnitudes)
    np.right_shift(magnitudes, shifts, out=magnitudes)
    if longest <= 3:  # below 2**24: the same bits as int32, negated in place
        values = magnitudes.view(np.int32)
    else:
        if longest == 8 and (magnitudes >= np.uint64(1 << 63)).any():
            raise DlibFileError("a number does not fit 63 bits")
        values = magnitudes.astype(np.int64)
    signs = (headers >> 7).view(np.int8)
    signs *= -2
    signs += 1
    values *= signs
    return values


def _number_starts(buffer: np.ndarray, size: int) -> np.ndarray:
    """Where each number of ``buffer[:size]`` starts, found by walking all chunks at once (see above)."""
    steps = (np.arange(256) & 15).astype(np.int32) + 1  # a header's number length, by its byte
    if size < 2 * CHUNK:
        begins = np.zeros(1, np.int64)
    else:
        begins = np.arange(0, size, CHUNK, dtype=np.int64)
    ends = np.append(begins[1:], np.int64(size))
    on_walk = np.zeros(size + 16, dtype=bool)
    position, limit = begins.copy(), ends.copy()
    while position.size:
        for _ in range(32):
            # A walk that reaches its chunk's end stays there: that byte starts the next
            # chunk's walk, marked anyway (and cleared below if it is a false start).
            on_walk[position] = True
            position += steps[buffer[position]]
            np.minimum(position, limit, out=position)
        going = position < limit
        if not going.all():
            position, limit = position[going], limit[going]
    # Where each chunk's walk enters the next chunk: after its last number, one of its last 9 bytes.
    last = ends[:-1, None] + np.arange(-9, 0)
    own = on_walk[last]
    if not own.any(axis=1).all():
        raise DlibFileError("a number is longer than 9 bytes")
    last = last[np.arange(last.shape[0]), 8 - np.argmax(own[:, ::-1], axis=1)]
    follow = last + steps[buffer[last]]
    # Follow it until it meets that chunk's own walk, keeping the numbers it passes on the way
    # (true ones: the walk from the file's first byte is true, and so, by induction, is every
    # chunk's walk after it met its predecessor's).
    sink = size + 15
    met = np.zeros(follow.size, dtype=bool)
    passed = np.full((MEET_WITHIN, follow.size), sink, dtype=np.int64)
    for k in range(MEET_WITHIN):
        met |= on_walk[follow]
        if met.all():
            break
        passed[k] = np.where(met, sink, follow)
        follow = np.where(met, follow, follow + steps[buffer[follow]])
    if not met.all() or (follow >= ends[1:] - 9).any():
        raise DlibFileError("the numbers' lengths do not fall into step (not a file of packed integers)")
    # The next chunk's numbers before the meeting point were false starts.
    lead = follow - begins[1:]
    for offset in range(int(lead.max(initial=0))):
        on_walk[begins[1:][offset < lead] + offset] = False
    on_walk[passed.ravel()] = True
    on_walk[sink] = False
    tail = max(size - 9, 0)
    final = np.flatnonzero(on_walk[tail:size]) + tail
    if final.size == 0 or final[-1] + steps[buffer[final[-1]]] != size:
        raise DlibFileError("the last number runs past the end of the file")
    return np.flatnonzero(on_walk[:size])


def _floats(mantissas: np.ndarray, exponents: np.ndarray) -> np.ndarray:
    """dlib's floats (mantissa times two to the exponent) as float32: exact, as a float's mantissa
    has 24 bits; special values (dlib marks infinities and NaN by huge exponents) are refused."""
    if exponents.size == 0:
        return np.zeros(mantissas.shape, np.float32)
    if np.abs(exponents).max() > 200 or np.abs(mantissas).max() >= 1 << 24:
        raise DlibFileError("a number is not a finite float")
    return np.ldexp(mantissas.astype(np.float32), exponents.astype(np.int32))


class _Cursor:
    """Reads the file's numbers in order: counts one by one, regular blocks as reshaped views."""

    def __init__(self, values: np.ndarray) -> None:
        self.values = values
        self.at = 0

    def integer(self) -> int:
        if self.at >= self.values.size:
            raise DlibFileError("the file ends early")
        self.at += 1
        return int(self.values[self.at - 1])

    def block(self, *shape: int) -> np.ndarray:
        count = int(np.prod(shape))
        if self.at + count > self.values.size:
            raise DlibFileError("the file ends early")
        self.at += count
        return self.values[self.at - count:self.at].reshape(shape)


def _column_size(rows: int, columns: int) -> int:
    """A column matrix's length from its dimensions (dlib may write them negated, a format mark)."""
    if abs(columns) != 1 or rows == 0:
        raise DlibFileError("a shape is not a column of numbers")
    return abs(rows)


def read_cascade(path: str) -> CascadeArrays:
    """The cascade of a dlib ``shape_predictor`` file; :class:`DlibFileError` if it is not one
    (and OSError if it cannot be read)."""
    values = packed_integers(*read_padded(path))
    cursor = _Cursor(values)
    if cursor.integer() != 1:
        raise DlibFileError("not version 1 of dlib's shape predictor")
    length = _column_size(cursor.integer(), cursor.integer())
    if length % 2:
        raise DlibFileError("the initial shape has an odd length")
    initial = cursor.block(length, 2)
    level_count = cursor.integer()
    start = cursor.at
    # The first tree gives the layout; the whole forest is then read as one block and every
    # count in it checked against that layout.
    tree_count = cursor.integer()
    split_count = cursor.integer()
    cursor.block(split_count, 4)
    leaf_count = cursor.integer()
    if level_count < 1 or tree_count < 1 or split_count < 1 or leaf_count != split_count + 1:
        raise DlibFileError("the forests' sizes are not a cascade of regression trees")
    cursor.at = start
    tree_size = 2 + 4 * split_count + leaf_count * (2 + 2 * length)
    forests = cursor.block(level_count, 1 + tree_count * tree_size)
    if (forests[:, 0] != tree_count).any():
        raise DlibFileError("the cascade's levels have different numbers of trees")
    trees = forests[:, 1:].reshape(level_count, tree_count, tree_size)
    splits = trees[:, :, 1:1 + 4 * split_count].reshape(level_count, tree_count, split_count, 4)
    leaves = trees[:, :, 2 + 4 * split_count:].reshape(level_count, tree_count, leaf_count, 2 + 2 * length)
    if ((trees[:, :, 0] != split_count).any() or (trees[:, :, 1 + 4 * split_count] != leaf_count).any()
            or (np.abs(leaves[..., 0]) != length).any() or (np.abs(leaves[..., 1]) != 1).any()):
        raise DlibFileError("the trees have different numbers of splits or leaves")
    if cursor.integer() != level_count:
        raise DlibFileError("the feature pixels' anchors are not one list a level")
    pixel_count = cursor.integer()
    cursor.at -= 1
    anchors = cursor.block(level_count, 1 + pixel_count)
    if cursor.integer() != level_count:
        raise DlibFileError("the feature pixels' offsets are not one list a level")
    deltas = cursor.block(level_count, 1 + 4 * pixel_count)
    if cursor.at != values.size:
        raise DlibFileError("numbers are left over at the end")
    if (anchors[:, 0] != pixel_count).any() or (deltas[:, 0] != pixel_count).any():
        raise DlibFileError("the levels have different numbers of feature pixels")
    pixels = splits[..., :2]
    if pixels.min() < 0 or pixels.max() >= pixel_count or anchors[:, 1:].min() < 0 or anchors[:, 1:].max() >= length // 2:
        raise DlibFileError("a split or an anchor points past its list")
    points = length // 2
    return CascadeArrays(
        initial_shape=_floats(initial[:, 0], initial[:, 1]).reshape(points, 2),
        split_pixels=pixels.astype(np.int16),
        thresholds=_floats(splits[..., 2], splits[..., 3]),
        leaves=_floats(leaves[..., 2::2], leaves[..., 3::2]).reshape(level_count, tree_count, leaf_count, points, 2),
        anchors=anchors[:, 1:].astype(np.int16),
        deltas=_floats(deltas[:, 1::2], deltas[:, 2::2]).reshape(level_count, pixel_count, 2),
    )
