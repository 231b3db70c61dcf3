"""Make ``samples/talking.mp4``, the short talking-face clip that toonvec ships.

Why this exists: toonvec needs a talking-face video for demos and tests, and the
clip must be one we may redistribute. Real footage brings licence and privacy
questions, so we make the clip ourselves from a public-domain still: the NASA
portrait of astronaut Eileen Collins that scikit-image ships as
``skimage.data.astronaut()``. This script is the recipe, so anyone can see how the
clip was made and rebuild it byte-for-byte in spirit (it uses no randomness).

How: dlib finds the 68 facial landmarks on the still once. Each of the 90 frames
(3 s at 30 fps) is then made by one ``cv2.remap`` of the still through smooth,
local displacement fields:

* mouth: below the lower inner lip the jaw is moved down (opening, with a
  Gaussian fall-off across the chin and below it), and the gap that opens under
  the upper teeth is painted as a dark mouth interior; for closures the upper lip
  moves down and the lower lip up until they meet;
* eyes: the upper lid skin is stretched down to the lower lid (blinks), and the
  lid is evened out with a skin tone sampled from the lid itself;
* head: a horizontal warp that moves the face centre more than its edges (a
  yaw-like turn), plus a slight roll about the neck, both fading out so the
  background, suit and hair edge stay still.

Run: ``python samples/make_sample.py [-o samples/talking.mp4]``. Needs the
optional ``sample`` extra (scikit-image) besides dlib, opencv and numpy.
"""

from __future__ import annotations

import argparse
import math
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import numpy.typing as npt

FPS = 30
N_FRAMES = 90
OUT_SIZE = 480
#: The crop is this many face widths wide (face width = landmark 0 to 16).
CROP_FACE_WIDTHS = 2.75
DEFAULT_OUTPUT = Path(__file__).resolve().parent / "talking.mp4"

FloatArray = npt.NDArray[np.float32]
Image = npt.NDArray[np.uint8]

# Mouth keyframes (frame, amount): -1 lips pressed together, 0 the still's smile
# (upper teeth showing), 1 the widest opening. Varied, syllable-like beats.
MOUTH_KEYS: tuple[tuple[int, float], ...] = (
    (0, -0.6), (4, 0.55), (8, -1.0), (13, 0.9), (17, 0.25), (21, 1.0),
    (26, -1.0), (30, 0.45), (34, 0.1), (38, 0.75), (43, -0.9), (47, 0.35),
    (52, 1.0), (56, 0.05), (60, 0.7), (65, -1.0), (69, 0.6), (73, 0.2),
    (78, 0.85), (83, -0.8), (89, -0.6),
)
# Blinks: first frame of each blink, and the lid closure on its frames.
BLINK_STARTS: tuple[int, ...] = (18, 60)
BLINK_SHAPE: tuple[float, ...] = (0.6, 1.0, 1.0, 0.45)


@dataclass(frozen=True)
class Pose:
    """What one frame does: mouth amount, lid closure, turn (px) and roll (rad)."""

    mouth: float
    blink: float
    yaw_px: float
    roll_rad: float


def load_portrait() -> Image:
    """The public-domain astronaut portrait as RGB uint8, 512x512."""
    from skimage import data  # optional 'sample' extra, so imported late

    return np.ascontiguousarray(data.astronaut()[:, :, :3])


def detect_landmarks(rgb: Image) -> npt.NDArray[np.float64]:
    """The 68 dlib landmarks (x, y) of the largest face in ``rgb``."""
    import dlib
    import face_recognition_models

    detector = dlib.get_frontal_face_detector()
    predictor = dlib.shape_predictor(face_recognition_models.pose_predictor_model_location())
    faces = detector(rgb, 1)
    if not faces:
        raise RuntimeError("dlib found no face in the portrait")
    face = max(faces, key=lambda r: r.width() * r.height())
    shape = predictor(rgb, face)
    return np.array([(shape.part(i).x, shape.part(i).y) for i in range(68)], dtype=np.float64)


def crop_box(pts: npt.NDArray[np.float64], shape: tuple[int, ...]) -> tuple[float, float, float]:
    """Square crop (x0, y0, side) in source pixels that puts the face well inside."""
    face_w = float(np.linalg.norm(pts[16] - pts[0]))
    side = min(CROP_FACE_WIDTHS * face_w, float(min(shape[:2])))
    cx = float(pts[[0, 16, 8, 27], 0].mean())
    cy = float(pts[[27, 8], 1].mean()) - 0.1 * face_w  # a little room for the hair
    x0 = min(max(cx - side / 2, 0.0), shape[1] - side)
    y0 = min(max(cy - side / 2, 0.0), shape[0] - side)
    return x0, y0, side


def _smoothstep(u: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    u = np.clip(u, 0.0, 1.0)
    return u * u * (3.0 - 2.0 * u)


def _parabola(pts: npt.NDArray[np.float64], xs: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """Least-squares parabola y(x) through ``pts``, evaluated at ``xs``."""
    return np.polyval(np.polyfit(pts[:, 0], pts[:, 1], 2), xs)


class Animator:
    """Renders frames of the portrait; all geometry is in output pixels."""

    def __init__(self, rgb: Image, pts_src: npt.NDArray[np.float64], size: int = OUT_SIZE) -> None:
        self.src = rgb
        self.size = size
        self.x0, self.y0, side = crop_box(pts_src, rgb.shape)
        self.scale = size / side
        self.pts = (pts_src - (self.x0, self.y0)) * self.scale
        self.xs = np.arange(size, dtype=np.float64)[None, :]  # columns
        self.ys = np.arange(size, dtype=np.float64)[:, None]  # rows
        self.face_w = float(np.linalg.norm(self.pts[16] - self.pts[0]))
        base = self._sample(*np.meshgrid(self.xs[0], self.ys[:, 0]))
        self.lid_tones = [self._lid_tone(base, eye) for eye in (range(36, 42), range(42, 48))]

    # -- sampling -----------------------------------------------------------------
    def _sample(self, mx: npt.NDArray[np.float64], my: npt.NDArray[np.float64]) -> Image:
        """Sample the source at output-pixel coordinates (mx, my)."""
        sx = (self.x0 + (mx + 0.5) / self.scale - 0.5).astype(np.float32)
        sy = (self.y0 + (my + 0.5) / self.scale - 0.5).astype(np.float32)
        out = cv2.remap(self.src, sx, sy, cv2.INTER_CUBIC, borderMode=cv2.BORDER_REFLECT)
        return np.asarray(out, dtype=np.uint8)

    def _lid_tone(self, base: Image, eye: range) -> npt.NDArray[np.float64]:
        """Median skin colour of the upper lid, between brow and lashes."""
        e = self.pts[list(eye)]
        brow = self.pts[17:22] if eye.start == 36 else self.pts[22:27]
        top = float(brow[:, 1].mean())
        lid = float(e[1:3, 1].mean())
        x_lo, x_hi = np.percentile(e[:, 0], [25, 75])
        y_lo, y_hi = top + 0.45 * (lid - top), lid - 0.25 * (lid - top)
        patch = base[int(y_lo) : int(math.ceil(y_hi)) + 1, int(x_lo) : int(math.ceil(x_hi)) + 1]
        return np.median(patch.reshape(-1, 3), axis=0).astype(np.float64)

    # -- expression fields (in output pixels, before the head motion) --------------
    def _mouth(self, amount: float) -> tuple[npt.NDArray[np.float64], ...]:
        """Backward displacement (dx, dy), interior mask and depth for the mouth."""
        p, x, y = self.pts, self.xs, self.ys
        upper = _parabola(p[[60, 61, 62, 63, 64]], x)
        lower = _parabola(p[[64, 65, 66, 67, 60]], x)
        xl, xr = p[60, 0], p[64, 0]
        cx, half = (xl + xr) / 2, (xr - xl) / 2
        t = (x - cx) / half
        inside = np.clip(1.0 - t * t, 0.0, 1.0)
        gap = np.clip(lower - upper, 0.0, None) * (np.abs(t) < 1)
        corner_line = p[48, 1] + (x - p[48, 0]) * (p[54, 1] - p[48, 1]) / (p[54, 0] - p[48, 0])
        split = corner_line + (lower - corner_line) * inside  # lower inner lip, flat outside
        chin = _parabola(p[3:14], x)
        fall_below_chin = np.exp(-np.clip(y - chin, 0.0, None) ** 2 / (2 * (0.12 * self.face_w) ** 2))
        jaw_shape = np.exp(-((x - cx) ** 2) / (2 * (0.28 * self.face_w) ** 2))
        reach = max(float(p[8, 1] - p[66, 1]), 1.0)  # lip-to-chin distance
        w_down = _smoothstep((y - split) / reach)
        up_lip = max(float(p[62, 1] - p[33, 1]), 1.0) + float(gap.max())

        if amount >= 0:  # open: jaw down, a gap opens under the upper teeth
            a = amount * 0.10 * self.face_w
            lower_dy = (a * inside**1.4 * (1 - w_down) + a * jaw_shape * w_down) * fall_below_chin
            upper_dy = np.zeros_like(lower_dy)
            # The corners draw in a little as the jaw drops.
            band = np.exp(-((y - split) ** 2) / (2 * (0.1 * self.face_w) ** 2))
            dx = -0.3 * a * np.clip((x - cx) / (p[54, 0] - cx), -1.2, 1.2) * band * jaw_shape
        else:  # close: upper lip down 35 %, lower lip up 65 %, chin a little up
            c = -amount
            gmax = float(gap.max())
            # Shut a little more than the landmark gap so no tooth edge peeks through.
            shut = gap + 0.2 * gmax * np.sqrt(gap / max(gmax, 1e-6))
            split = split - 0.65 * c * shut
            w_down = _smoothstep((y - split) / reach)
            lower_dy = -c * (0.65 * shut * (1 - w_down) + 0.3 * gmax * jaw_shape * w_down) * fall_below_chin
            upper_dy = 0.35 * c * shut * (1 - _smoothstep((split - y) / up_lip))
            dx = np.zeros_like(lower_dy)
            seam = 0.35 * c * np.clip(shut / max(gmax, 1e-6), 0.0, 1.0)
            seam_mask = seam * np.clip(1.0 - np.abs(y - split + 0.5) / 1.2, 0.0, 1.0)
        below = y >= split
        rel = y - split
        dy = np.where(below, np.minimum(rel, lower_dy), upper_dy)
        # Where rel < lower_dy the jaw has left a gap: that is the open mouth.
        open_px = np.clip(lower_dy, 0.0, None)
        mask = np.clip(rel + 0.5, 0.0, 1.0) * np.clip(open_px - rel + 0.5, 0.0, 1.0) * np.clip(open_px, 0.0, 1.0)
        if amount < 0:  # closed lips: just the dark seam where they meet
            mask = seam_mask
        depth = np.clip(rel / np.maximum(open_px, 1.0), 0.0, 1.0)
        return dx, dy, mask, depth

    def _eye(self, eye: range, closure: float) -> tuple[npt.NDArray[np.float64], ...]:
        """Backward displacement, lid-fill alpha and lid shading for one eye's blink."""
        p, x, y = self.pts, self.xs, self.ys
        i = eye.start
        upper = _parabola(p[[i, i + 1, i + 2, i + 3]], x)
        lower = _parabola(p[[i + 3, i + 4, i + 5, i]], x)
        xl, xr = p[i, 0], p[i + 3, 0]
        gap = np.clip(lower - upper, 0.0, None) * ((x > xl) & (x < xr))
        brow = p[17:22] if i == 36 else p[22:27]
        band = 0.8 * max(float(p[i + 1 : i + 3, 1].mean() - brow[:, 1].mean()), 2.0)
        # Close a little past the lower-lid landmarks so no white shows under the lashes.
        eye_h = float(gap.max())
        drop = closure * np.where(gap > 0, gap + 0.25 * eye_h * np.sqrt(gap / max(eye_h, 1e-6)), 0.0)
        lid = upper + drop  # where the lash line is now
        top = upper - band
        in_band = (y >= top) & (y <= lid)
        src_y = top + (y - top) * band / (band + drop)  # lid skin stretched down
        dy = np.where(in_band, y - src_y, 0.0)
        # Even out the stretched lid with its own skin tone, sparing the lashes.
        lash = 0.18 * eye_h
        alpha = (
            _smoothstep((y - (upper - 0.3 * band)) / (0.3 * band + 1e-6))
            * np.clip((lid - lash - y) / 2.5, 0.0, 1.0)
            * np.clip(drop / max(eye_h, 1e-6) * 1.5, 0.0, 1.0)
        )
        # A closed lid is a little darker towards the lashes.
        shade = 1.0 - 0.12 * _smoothstep((y - upper) / np.maximum(drop, 1.0))
        return dy, 0.6 * alpha * closure, shade

    # -- head motion -----------------------------------------------------------------
    def _head_inverse(self, yaw_px: float, roll: float) -> tuple[npt.NDArray[np.float64], ...]:
        """Backward map (sx, sy) for the head turn and roll, by fixed-point inversion."""
        p, fw = self.pts, self.face_w
        gx, gy = np.meshgrid(self.xs[0], self.ys[:, 0])
        centre = (p[27] + p[30]) / 2
        head = centre - (0.0, 0.3 * fw)
        pivot = p[8] + (0.0, 0.35 * fw)
        cos, sin = math.cos(roll), math.sin(roll)

        def forward(qx: npt.NDArray[np.float64], qy: npt.NDArray[np.float64]) -> tuple[npt.NDArray[np.float64], ...]:
            r2 = (qx - centre[0]) ** 2 + (qy - centre[1]) ** 2
            h2 = (qx - head[0]) ** 2 + (qy - head[1]) ** 2
            yaw = yaw_px * (0.7 * np.exp(-r2 / (2 * (0.33 * fw) ** 2)) + 0.3 * np.exp(-h2 / (2 * (0.8 * fw) ** 2)))
            w = np.exp(-h2 / (2 * (0.9 * fw) ** 2))
            ux, uy = qx - pivot[0], qy - pivot[1]
            return yaw + w * (cos * ux - sin * uy - ux), w * (sin * ux + cos * uy - uy)

        sx, sy = gx.copy(), gy.copy()
        for _ in range(4):
            dx, dy = forward(sx, sy)
            sx, sy = gx - dx, gy - dy
        return sx, sy

    # -- a frame -----------------------------------------------------------------------
    def render(self, pose: Pose) -> Image:
        """One RGB frame for ``pose``."""
        dx, dy, mouth_mask, depth = self._mouth(pose.mouth)
        lid_alpha = np.zeros_like(dy)
        lid_colour = np.zeros((self.size, self.size, 3))
        for eye, tone in zip((range(36, 42), range(42, 48)), self.lid_tones):
            edy, ea, shade = self._eye(eye, pose.blink)
            dy = dy + edy
            lid_alpha = np.maximum(lid_alpha, ea)
            lid_colour += (ea * shade)[:, :, None] * tone
        lid_colour /= np.maximum(lid_alpha, 1e-6)[:, :, None]

        hx, hy = self._head_inverse(pose.yaw_px, pose.roll_rad)
        hx32, hy32 = hx.astype(np.float32), hy.astype(np.float32)

        def follow(field: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
            out = cv2.remap(field.astype(np.float32), hx32, hy32, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
            return np.asarray(out, dtype=np.float64)

        frame = self._sample(hx - follow(dx), hy - follow(dy)).astype(np.float64)
        # Open mouth: dark, a little redder and lighter towards the tongue.
        m = follow(mouth_mask)[:, :, None]
        d = follow(depth)[:, :, None] ** 1.5
        interior = (1 - d) * np.array([34.0, 12.0, 14.0]) + d * np.array([92.0, 38.0, 42.0])
        frame = frame * (1 - m) + interior * m
        la = follow(lid_alpha)[:, :, None]
        lc = np.stack([follow(lid_colour[:, :, k]) for k in range(3)], axis=2)
        frame = frame * (1 - la) + lc * la
        return np.clip(np.rint(frame), 0, 255).astype(np.uint8)


def _ease(keys: tuple[tuple[int, float], ...], frame: int) -> float:
    """Cosine ease between keyframes (still at each key, like syllable beats)."""
    for (f0, v0), (f1, v1) in zip(keys, keys[1:]):
        if f0 <= frame <= f1:
            u = (frame - f0) / (f1 - f0)
            return v0 + (v1 - v0) * (1 - math.cos(math.pi * u)) / 2
    return keys[-1][1]


def pose_at(frame: int) -> Pose:
    """The scripted pose of ``frame`` (0..89); loops smoothly over the 3 s."""
    phase = 2 * math.pi * frame / N_FRAMES
    blink = 0.0
    for start in BLINK_STARTS:
        if 0 <= frame - start < len(BLINK_SHAPE):
            blink = BLINK_SHAPE[frame - start]
    yaw = 7.0 * math.sin(phase) + 1.5 * math.sin(2 * phase + 0.7)
    roll = math.radians(1.6 * math.sin(phase + 1.0) + 0.4 * math.sin(3 * phase))
    return Pose(mouth=_ease(MOUTH_KEYS, frame), blink=blink, yaw_px=yaw, roll_rad=roll)


def write_video(frames: list[Image], path: Path, fps: int = FPS) -> None:
    """Write RGB frames as an mp4 (mp4v) via a temp file, then move it into place."""
    path.parent.mkdir(parents=True, exist_ok=True)
    h, w = frames[0].shape[:2]
    fd, tmp_name = tempfile.mkstemp(suffix=".mp4", prefix=".talking-", dir=path.parent)
    os.close(fd)
    try:
        writer = cv2.VideoWriter(tmp_name, cv2.VideoWriter_fourcc(*"mp4v"), fps, (w, h))
        if not writer.isOpened():
            raise RuntimeError(f"cv2.VideoWriter could not open {tmp_name} for mp4v")
        for rgb in frames:
            writer.write(cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
        writer.release()
        os.chmod(tmp_name, 0o644)
        os.replace(tmp_name, path)
    except BaseException:
        Path(tmp_name).unlink(missing_ok=True)
        raise


def main(argv: list[str] | None = None) -> int:
    """Build the clip and print one summary line."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--output", type=Path, default=DEFAULT_OUTPUT, help="output mp4 (default: %(default)s)")
    args = parser.parse_args(argv)
    rgb = load_portrait()
    animator = Animator(rgb, detect_landmarks(rgb))
    frames = [animator.render(pose_at(i)) for i in range(N_FRAMES)]
    write_video(frames, args.output)
    size = args.output.stat().st_size
    print(f"wrote {args.output}: {len(frames)} frames, {OUT_SIZE}x{OUT_SIZE} @ {FPS} fps, {size} bytes")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
