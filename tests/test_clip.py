"""Reading clips: the real clip, stills, sequences, and every class of bad clip."""

from __future__ import annotations

import io
import subprocess
import sys
import warnings
from pathlib import Path

import cv2
import numpy as np
import pytest
from privileges import unprivileged_prefix

from toonvec.clip import ClipInfo, Frame, open_clip
from toonvec.errors import ClipError
from toonvec.progress import Progress


def _write_clip(path: Path, frames: int = 30, size: tuple[int, int] = (160, 120), fourcc: str = "mp4v",
                color: bool = True) -> Path:
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*fourcc), 30.0, size, color)
    assert writer.isOpened(), f"cannot write {path} with {fourcc}"
    width, height = size
    for i in range(frames):
        image = np.full((height, width, 3) if color else (height, width), (i * 7) % 256, np.uint8)
        cv2.circle(image, (width // 2, height // 2), 10 + i % 10, (0, 0, 255) if color else 255, -1)
        writer.write(image)
    writer.release()
    return path


def test_real_clip_info_and_times(obama_clip: Path) -> None:
    with open_clip(obama_clip) as clip:
        assert clip.info == ClipInfo(str(obama_clip), 1920, 1080, pytest.approx(29.97), 60)
        frames = [(f.index, f.time, f.image.shape, f.image.dtype) for f in clip]
    assert [f[0] for f in frames] == list(range(60))
    assert all(shape == (1080, 1920, 3) and dtype == np.uint8 for _, _, shape, dtype in frames)
    times = np.array([f[1] for f in frames])
    assert times[0] == 0.0
    assert np.allclose(np.diff(times), 1 / 29.97, atol=1e-4)


def test_iterates_once_and_streams(tmp_path: Path) -> None:
    path = _write_clip(tmp_path / "c.mp4", frames=5)
    with open_clip(path) as clip:
        it = iter(clip)
        first = next(it)
        assert isinstance(first, Frame) and first.index == 0
        assert len(list(it)) == 4
        with pytest.raises(ClipError, match="only once"):
            iter(clip)


def test_still_image_is_one_frame_clip(tmp_path: Path) -> None:
    path = tmp_path / "face.png"
    cv2.imwrite(str(path), np.full((30, 40), 128, np.uint8))  # grayscale on disk
    with open_clip(path) as clip:
        frames = list(clip)
    assert clip.info == ClipInfo(str(path), 40, 30, 0.0, 1)
    assert len(frames) == 1 and frames[0].time == 0.0
    assert frames[0].image.shape == (30, 40, 3) and frames[0].image.dtype == np.uint8


def test_grayscale_video_becomes_bgr(tmp_path: Path) -> None:
    path = _write_clip(tmp_path / "gray.avi", frames=4, fourcc="MJPG", color=False)
    with open_clip(path) as clip:
        shapes = {f.image.shape for f in clip}
    assert shapes == {(120, 160, 3)}


def test_image_sequence(tmp_path: Path) -> None:
    for i in range(4):
        cv2.imwrite(str(tmp_path / f"f{i:03d}.png"), np.full((20, 24, 3), i * 50, np.uint8))
    with open_clip(tmp_path / "f%03d.png", fps=10) as clip:
        frames = list(clip)
    assert clip.info.frame_count == 4 and clip.info.fps == 10.0
    assert [f.time for f in frames] == pytest.approx([0.0, 0.1, 0.2, 0.3])
    assert [int(f.image[0, 0, 0]) for f in frames] == [0, 50, 100, 150]


# --- bad clips: each gives a ClipError naming the file ------------------------------------

def _bad(tmp_path: Path, kind: str) -> Path:
    if kind == "empty":
        path = tmp_path / "empty.mp4"
        path.write_bytes(b"")
    elif kind == "random":
        path = tmp_path / "random.mp4"
        path.write_bytes(np.random.default_rng(1).integers(0, 256, 50_000, dtype=np.uint8).tobytes())
    elif kind == "truncated":
        whole = _write_clip(tmp_path / "whole.mp4").read_bytes()
        path = tmp_path / "truncated.mp4"
        path.write_bytes(whole[: len(whole) // 2])
    elif kind == "text":
        path = tmp_path / "notes.txt"
        path.write_text("this is not a video\n")
    elif kind == "directory":
        path = tmp_path / "a_dir.mp4"
        path.mkdir()
    elif kind == "missing":
        path = tmp_path / "missing.mp4"
    else:  # pragma: no cover
        raise AssertionError(kind)
    return path


BAD_KINDS = ["empty", "random", "truncated", "text", "directory", "missing"]


@pytest.mark.parametrize("kind", BAD_KINDS)
def test_bad_clip_is_clip_error(tmp_path: Path, kind: str) -> None:
    path = _bad(tmp_path, kind)
    with pytest.raises(ClipError) as info:
        with open_clip(path) as clip:
            list(clip)
    assert info.value.path == str(path)
    assert str(path) in str(info.value)


def test_unreadable_permission(tmp_path: Path) -> None:
    path = _write_clip(tmp_path / "locked.mp4", frames=2)
    path.chmod(0)
    # In a child process, so that as root it can run without the capability to read any file.
    code = (
        "import sys\nfrom toonvec.clip import open_clip\nfrom toonvec.errors import ClipError\n"
        "try:\n    open_clip(sys.argv[1])\nexcept ClipError as exc:\n    print(exc)\n    sys.exit(3)\n"
    )
    result = subprocess.run([*unprivileged_prefix(), sys.executable, "-c", code, str(path)], capture_output=True, text=True)
    assert result.returncode == 3, result.stderr
    assert "permission" in result.stdout and str(path) in result.stdout


def _truncated_mid_clip(tmp_path: Path) -> Path:
    """An AVI keeps its header in front, so a cut one opens and then breaks mid-clip."""
    whole = _write_clip(tmp_path / "whole.avi", frames=30, fourcc="MJPG").read_bytes()
    path = tmp_path / "cut.avi"
    path.write_bytes(whole[: len(whole) // 2])
    return path


def test_mid_clip_break_names_the_frame(tmp_path: Path) -> None:
    path = _truncated_mid_clip(tmp_path)
    seen = []
    with pytest.raises(ClipError) as info:
        with open_clip(path) as clip:
            for frame in clip:
                seen.append(frame.index)
    assert info.value.path == str(path)
    assert info.value.frame == len(seen) and 0 < len(seen) < 30


def test_partial_keeps_frames_and_warns(tmp_path: Path) -> None:
    path = _truncated_mid_clip(tmp_path)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with open_clip(path, partial=True) as clip:
            frames = list(clip)
    assert 0 < len(frames) < 30
    assert clip.error is not None and clip.error.frame == len(frames)
    assert any(str(path) in str(w.message) for w in caught)


def test_complete_clip_has_no_error(tmp_path: Path) -> None:
    path = _write_clip(tmp_path / "ok.avi", frames=30, fourcc="MJPG")
    with open_clip(path, partial=True) as clip:
        assert len(list(clip)) == 30
    assert clip.error is None


# --- progress bar ---------------------------------------------------------------------------

class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_draws_only_on_a_terminal() -> None:
    tty = _Terminal()
    with Progress(4, True, "track", stream=tty) as bar:
        for _ in range(4):
            bar.update()
    assert "track [" in tty.getvalue() and "4/4" in tty.getvalue() and tty.getvalue().endswith("\n")
    pipe = io.StringIO()
    with Progress(4, True, "track", stream=pipe) as bar:
        bar.update(4)
    assert pipe.getvalue() == ""
    quiet = _Terminal()
    with Progress(4, False, "track", stream=quiet) as bar:
        bar.update(4)
    assert quiet.getvalue() == ""
