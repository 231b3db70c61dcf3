"""dlib's shape predictor (the 68-point model, or any of its layout), evaluated in numpy from its
arrays: the same points as dlib's, without dlib's second of loading.

The predictor is the cascade of regression trees of Kazemi and Sullivan (2014), "One
Millisecond Face Alignment with an Ensemble of Regression Trees". Each level of the cascade
places its feature pixels relative to the current shape (each pixel's offset from its anchor
landmark turned and scaled by the similarity that takes the mean face onto the current shape),
reads their grey levels, walks every tree of the level by pixel differences, and adds the
leaves reached to the shape. Here a level is a handful of numpy operations over all its trees
at once, where dlib walks them one by one.

dlib computes in float32, and a pixel difference against a threshold can flip on its last bit,
so every step that rounds is done as dlib does it: the pixel offsets turned and added in float32,
mapped into the image in float64 and rounded half up, and the leaves summed in float32 in the
trees' order (numpy's reduction along the outer axis adds rows one after another). Measured
against dlib on every frame of the test clips, on boxes shifted, scaled and off the picture, on
other photos: the same integer points, every one. (dlib finds the similarity by an SVD, here it
is in closed form: the two agree to float64 rounding, which the float32 they are rounded to
hides unless a value falls within 1e-16 of a float32 tie.)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from toonvec.tracker.dlib.dlibfile import CascadeArrays

#: A face box as dlib's rectangle: left, top, right, bottom, in whole pixels (right and bottom inside).
Rect = tuple[int, int, int, int]


#: Added to image coordinates before truncating them to integers, so truncation is floor for
#: every point a sane box can put a feature pixel at. A power of two small enough that adding
#: it to a float32 coordinate times a box size (at most 36 significant bits) stays exact.
_OFFSET = 1 << 20


@dataclass(frozen=True, slots=True)
class _Level:
    """One level of the cascade, laid out for evaluating all its trees at once: each tree's
    splits padded to 16 (a padding split compares pixel 0 with itself against a threshold no
    difference passes), so that the decisions of a tree pack into one uint16."""

    pairs: np.ndarray  # (2, T * 16) intp: each split's two feature pixels, tree by tree
    floor_thresholds: np.ndarray  # (T * 16,) int16: a whole pixel difference is above a
    # threshold exactly when it is above the threshold's floor
    leaves: np.ndarray  # (T * (S + 1), N * 2) float32
    anchors: np.ndarray  # (2, P) intp: each feature pixel's anchor's x and y in the flat shape
    offsets: np.ndarray  # (2, 2, P) float32: each pixel's offset (x, y) from its anchor, and
    # the offset turned a quarter (-y, x)


def _leaf_table(depth: int) -> np.ndarray:
    """The leaf a tree reaches (0 .. 2**depth - 1), by its splits' decisions packed as bits
    (bit i set: split i went left, to child 2i + 1, as dlib goes when the difference is above
    the threshold)."""
    splits = (1 << depth) - 1
    codes = np.arange(1 << splits, dtype=np.int64)
    node = np.zeros(codes.size, dtype=np.int64)
    for _ in range(depth):
        left = (codes >> node) & 1
        node = 2 * node + 2 - left
    return (node - splits).astype(np.uint8)


class CascadePredictor:
    """The landmarks for a face box, computed as dlib's ``shape_predictor`` computes them."""

    def __init__(self, arrays: CascadeArrays) -> None:
        self.arrays = arrays
        levels, trees, splits = arrays.thresholds.shape
        if splits != 15:
            raise ValueError(f"trees of {splits} splits, not 15 (depth 4)")
        self._trees = trees
        self._anchor_count = arrays.anchors.shape[1]
        self._leaf_of = _leaf_table(4)
        self._leaf_base = np.arange(trees, dtype=np.intp) * (splits + 1)
        points = arrays.initial_shape.shape[0]
        self._initial = np.ascontiguousarray(arrays.initial_shape, dtype=np.float32).ravel()
        # The least-squares similarity (a, b) = ([[a, -b], [b, a]]) from the mean face onto a
        # shape is linear in the shape: a = sum(r . s) / |r|^2, b = sum(r x s) / |r|^2, with r
        # the mean face centred (the shape needs no centring: r sums to zero). dlib's
        # find_similarity_transform gives the same in float64, then rounds it to float32.
        reference = arrays.initial_shape.astype(np.float64)
        reference -= reference.mean(axis=0)
        norm = float((reference ** 2).sum())
        self._similarity = np.stack([reference.ravel(), np.stack([-reference[:, 1], reference[:, 0]], axis=1).ravel()]) / norm
        self._levels = []
        for level in range(levels):
            anchors = arrays.anchors[level].astype(np.intp)
            deltas = np.ascontiguousarray(arrays.deltas[level].T)
            pairs = np.zeros((2, trees, 16), np.intp)
            pairs[:, :, :splits] = np.moveaxis(arrays.split_pixels[level], -1, 0)
            thresholds = np.full((trees, 16), np.iinfo(np.int16).max, np.int16)
            thresholds[:, :splits] = np.clip(np.floor(arrays.thresholds[level]), -32768, 32767)
            self._levels.append(_Level(
                pairs=pairs.reshape(2, -1), floor_thresholds=thresholds.ravel(),
                leaves=np.ascontiguousarray(arrays.leaves[level].reshape(trees * (splits + 1), points * 2)),
                anchors=np.stack([2 * anchors, 2 * anchors + 1]),
                offsets=np.stack([deltas, np.stack([-deltas[1], deltas[0]])])))

    @property
    def point_count(self) -> int:
        return int(self._initial.size // 2)

    def predict(self, gray: np.ndarray, rect: Rect) -> np.ndarray:
        """The landmarks (N x 2, float64 of whole pixels) in the grey uint8 image ``gray``
        for the face box ``rect``."""
        left, top, right, bottom = (int(v) for v in rect)
        if gray.ndim != 2 or gray.dtype != np.uint8:
            raise ValueError("the landmark predictor reads a grey uint8 image")
        if max(abs(left), abs(top), abs(right), abs(bottom), *gray.shape) >= 1 << 16:
            raise ValueError(f"a face box or an image of more than 65536 pixels: {rect}, {gray.shape}")
        rows, columns = gray.shape
        # The image in a frame of zeros one pixel wide: a feature pixel outside the image is
        # moved onto the frame (it reads 0, as dlib reads it), which costs one clip a level.
        framed = np.zeros((rows + 2, columns + 2), np.uint8)
        framed[1:-1, 1:-1] = gray
        pixels = framed.ravel()
        stride = columns + 2
        # dlib maps the unit square onto the box (0, 0 the top left corner, 1, 1 the bottom
        # right) in float64 and rounds half up: exact here, so this order gives its pixels.
        scale = np.array([[right - left], [bottom - top]], dtype=np.float64)
        offset = np.array([[left + 1.5 + _OFFSET], [top + 1.5 + _OFFSET]])  # 1: the frame
        low = np.intp(_OFFSET)
        high = np.array([[columns + 1 + _OFFSET], [rows + 1 + _OFFSET]], dtype=np.intp)
        origin = _OFFSET * (stride + 1)
        place = np.array([1, stride], dtype=np.intp)  # x, y to the framed image's flat index
        # Row 0: the shape; then each tree's leaf, summed into row 0 in the trees' order, as
        # dlib adds them (numpy reduces the outer axis row after row).
        total = np.empty((self._trees + 1, self._initial.size), np.float32)
        shape = total[0]
        shape[:] = self._initial
        count = self._anchor_count
        terms = np.empty((3, 2, count), np.float32)
        factors = np.ones((2, 1, 1), np.float32)
        position = np.empty((2, count), np.float32)
        where = np.empty((2, count), np.float64)
        whole = np.empty((2, count), np.intp)
        flat = np.empty(count, np.intp)
        values = np.empty(count, np.uint8)
        pair = np.empty((2, self._trees * 16), np.uint8)
        difference = np.empty(self._trees * 16, np.int16)
        above = np.empty(self._trees * 16, np.bool_)
        leaf = np.empty(self._trees, np.intp)
        for level in self._levels:
            factors[:, 0, 0] = self._similarity @ shape
            # The feature pixels: offsets turned into the current shape's frame in float32 as
            # dlib does (a dx - b dy, b dx + a dy), placed from their anchors, then in the image.
            np.multiply(factors, level.offsets, out=terms[:2])
            shape.take(level.anchors, out=terms[2], mode="clip")
            np.add.reduce(terms, axis=0, out=position)
            np.multiply(position, scale, out=where)
            where += offset
            np.copyto(whole, where, casting="unsafe")  # truncation: floor, as all are positive
            np.maximum(whole, low, out=whole)  # off the image: onto the frame (np.clip
            np.minimum(whole, high, out=whole)  # costs three times as much)
            np.matmul(place, whole, out=flat)
            flat -= origin
            pixels.take(flat, out=values, mode="clip")
            # Every split of every tree at once, the decisions packed into a code per tree, which
            # gives the leaf its path reaches.
            values.take(level.pairs, out=pair, mode="clip")
            np.subtract(pair[0], pair[1], out=difference, dtype=np.int16)
            np.greater(difference, level.floor_thresholds, out=above)
            np.add(self._leaf_base, self._leaf_of.take(np.packbits(above, bitorder="little").view("<u2")), out=leaf)
            level.leaves.take(leaf, axis=0, out=total[1:], mode="clip")  # unbuffered: in range
            np.add.reduce(total, axis=0, out=shape)
        where = (shape.reshape(-1, 2).T * scale + offset).astype(np.intp) - (_OFFSET + 1)
        return where.T.astype(np.float64)


class DlibPredictor:
    """dlib's own ``shape_predictor`` behind the same call: for a model file the reader does not know."""

    def __init__(self, predictor: Any) -> None:
        self.predictor = predictor

    def predict(self, gray: np.ndarray, rect: Rect) -> np.ndarray:
        import dlib

        shape = self.predictor(gray, dlib.rectangle(*(int(v) for v in rect)))
        return np.array([(p.x, p.y) for p in shape.parts()], dtype=np.float64).reshape(-1, 2)
