"""Comparing renderings: what "the same drawing" means in the tests.

Renderers differ in anti-aliasing, so a mask is taken where a rendering is
at least half opaque, and two masks are compared by IoU (intersection over
union). The OpenCV reference raster is always one side.
"""

from __future__ import annotations

import io

import numpy as np


def png_to_rgba(data: bytes) -> np.ndarray:
    """PNG bytes to float RGBA in [0, 1] (Pillow keeps the alpha channel)."""
    from PIL import Image

    with Image.open(io.BytesIO(data)) as im:
        return np.asarray(im.convert("RGBA"), dtype=np.float32) / 255.0


def ink_mask(rgba: np.ndarray, *, background: tuple[float, float, float] | None = None) -> np.ndarray:
    """Where something is drawn: alpha >= 0.5, or (on an opaque background) colour away from it."""
    if background is None:
        return rgba[..., 3] >= 0.5
    diff = np.abs(rgba[..., :3] - np.asarray(background, dtype=np.float32)).max(axis=-1)
    return diff >= 0.5 * _max_contrast(rgba, background)


def _max_contrast(rgba: np.ndarray, background) -> float:
    diff = np.abs(rgba[..., :3] - np.asarray(background, dtype=np.float32)).max(axis=-1)
    return float(max(diff.max(), 1e-6))


def iou(a: np.ndarray, b: np.ndarray) -> float:
    """Intersection over union of two boolean masks (1.0 when both are empty)."""
    union = np.logical_or(a, b).sum()
    if union == 0:
        return 1.0
    return float(np.logical_and(a, b).sum() / union)


#: Players draw at twice the size and are averaged down to the compared size:
#: resvg samples 4 sub-scanlines per pixel, which flips half-covered edge pixels
#: of a 3-px stroke at the 0.5 threshold; at 2x that noise falls below the
#: geometry that the comparison is about.
PLAYER_ZOOM = 2


def downsample(rgba: np.ndarray, width: int, height: int) -> np.ndarray:
    """Average a larger rendering down to ``width`` x ``height``."""
    import cv2

    if rgba.shape[1] == width and rgba.shape[0] == height:
        return rgba
    return cv2.resize(rgba, (width, height), interpolation=cv2.INTER_AREA)
