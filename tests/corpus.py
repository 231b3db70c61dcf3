"""The hostile-input corpus: bad and awkward clips, made on the fly from the shared clip.

Nothing here is committed as data; every clip is written into the test's tmp folder.
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import cv2
import numpy as np

FPS = 15.0
#: First frame of the shared clip used: 13 is the cut from the title card, 15 is the face steady.
FIRST = 15


def face_frames(clip: Path, count: int, size: tuple[int, int] = (640, 360)) -> list[np.ndarray]:
    """``count`` frames with a face (from frame FIRST of the shared clip on, looping), resized."""
    cap = cv2.VideoCapture(str(clip))
    frames: list[np.ndarray] = []
    index = 0
    while len(frames) < count:
        ok, image = cap.read()
        if not ok:
            cap.set(cv2.CAP_PROP_POS_FRAMES, FIRST)
            index = FIRST
            continue
        if index >= FIRST:
            frames.append(cv2.resize(image, size, interpolation=cv2.INTER_AREA))
        index += 1
    cap.release()
    return frames


def write_clip(path: Path, frames: list[np.ndarray], *, fps: float = FPS, color: bool = True) -> Path:
    h, w = frames[0].shape[:2]
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"mp4v"), fps, (w, h), isColor=color)
    assert writer.isOpened(), path
    for f in frames:
        writer.write(f)
    writer.release()
    return path


def truncated(path: Path, source: Path, keep: float = 0.6) -> Path:
    data = source.read_bytes()
    path.write_bytes(data[: int(len(data) * keep)])
    return path


def no_face(path: Path, count: int = 12) -> Path:
    """A gradient that drifts: a video, but nobody in it."""
    ramp = np.linspace(0, 255, 320, dtype=np.uint8)
    frames = [np.dstack([np.tile(np.roll(ramp, 9 * k), (180, 1))] * 3) for k in range(count)]
    return write_clip(path, frames)


def leaves_and_returns(path: Path, clip: Path) -> Path:
    frames = face_frames(clip, 24)
    blank = np.full_like(frames[0], 90)
    return write_clip(path, frames[:8] + [blank] * 8 + frames[8:16])


def two_faces(path: Path, clip: Path) -> Path:
    """The speaker twice: larger on the left, smaller on the right (both wider than a sixth of the frame)."""
    frames = []
    for f in face_frames(clip, 10, (1920, 1080)):
        head = f[120:720, 610:1210]  # a 600 px square around the face (x 725-1102, y 228-614)
        canvas = np.full((600, 1080, 3), 60, np.uint8)
        canvas[:, :600] = head
        canvas[60:540, 600:1080] = cv2.resize(head, (480, 480), interpolation=cv2.INTER_AREA)
        frames.append(canvas)
    return write_clip(path, frames)


def tiny(path: Path, clip: Path) -> Path:
    return write_clip(path, face_frames(clip, 8, (32, 32)))


def four_k(path: Path, clip: Path) -> Path:
    return write_clip(path, face_frames(clip, 4, (3840, 2160)))


def small_face(path: Path, clip: Path) -> Path:
    """A 4K frame with the 1080p picture in its middle: the face is a fifteenth of the width."""
    frames = []
    for f in face_frames(clip, 20, (1920, 1080)):
        canvas = np.full((2160, 3840, 3), 80, np.uint8)
        canvas[540:1620, 960:2880] = f
        frames.append(canvas)
    return write_clip(path, frames)


def grayscale(path: Path, clip: Path) -> Path:
    frames = [cv2.cvtColor(f, cv2.COLOR_BGR2GRAY) for f in face_frames(clip, 10)]
    return write_clip(path, frames, color=False)


def rotated(path: Path, clip: Path) -> Path | None:
    """Pixels turned a quarter clockwise, with display-rotation metadata that turns them back (a phone clip)."""
    try:
        import imageio_ffmpeg
    except ImportError:
        return None
    raw = path.with_name("raw_" + path.name)
    write_clip(raw, [cv2.rotate(f, cv2.ROTATE_90_CLOCKWISE) for f in face_frames(clip, 10)])
    ffmpeg = imageio_ffmpeg.get_ffmpeg_exe()
    cmd = [ffmpeg, "-y", "-loglevel", "error", "-display_rotation", "90", "-i", str(raw), "-c", "copy", str(path)]
    subprocess.run(cmd, check=True, capture_output=True)
    return path


def sparse(folder: Path, name: str, size: int) -> Path:
    """A file of ``size`` zero bytes that takes no disk (a hole)."""
    path = folder / name
    with open(path, "wb") as handle:
        handle.truncate(size)
    return path


def fifo(folder: Path, name: str) -> Path:
    """A named pipe with no writer, where a file is expected."""
    path = folder / name
    os.mkfifo(path)
    return path
