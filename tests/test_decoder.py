"""The ffmpeg decoder behind grey clips (#15): OpenCV's frames and times, its failures named, no child left."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import cv2
import numpy as np
import pytest

from toonvec.clip import open_clip
from toonvec.decoder import ffmpeg_executable
from toonvec.errors import ClipError

pytestmark = pytest.mark.skipif(ffmpeg_executable() is None, reason="imageio-ffmpeg's binary is not installed")


def _alive(pid: int) -> bool:
    """Whether a process of that id still exists (a zombie counts: it was never waited for)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


def _small_clip(source: Path, path: Path, seconds: float = 1.0, *extra: str) -> Path:
    """A 320x180 H.264 cut of ``source`` with its index first (so a truncated copy still opens)."""
    subprocess.run([ffmpeg_executable(), "-v", "error", "-y", "-i", str(source), "-t", str(seconds), "-an",
                    "-vf", "scale=320:180", "-c:v", "libx264", "-preset", "veryfast", "-pix_fmt", "yuv420p",
                    "-movflags", "+faststart", *extra, str(path)], check=True)
    return path


def test_grey_frames_are_opencvs_frames_greyed_with_the_same_times(obama_clip: Path) -> None:
    with open_clip(obama_clip) as colour, open_clip(obama_clip, grey=True) as grey:
        assert grey.info == colour.info
        pairs = list(zip(colour, grey, strict=True))
    assert len(pairs) == 60
    differences = []
    for bgr, g in pairs:
        assert (g.index, g.time) == (bgr.index, bgr.time)  # the container's times, to the bit
        assert g.image.shape == bgr.image.shape[:2] and g.image.dtype == np.uint8
        differences.append(g.image.astype(np.int16) - cv2.cvtColor(bgr.image, cv2.COLOR_BGR2GRAY))
    difference = np.stack(differences)
    assert abs(float(difference.mean())) < 0.25  # the level step keeps ffmpeg's grey on OpenCV's
    assert float(np.abs(difference).mean()) < 1.0
    assert np.percentile(np.abs(difference), 99) <= 4


def _ffmpeg_grey(clip: Path, size: str | None = None, *inputs: str) -> np.ndarray:
    """ffmpeg's own ``-pix_fmt gray`` of ``clip`` (what toonvec read before #15's planes), stepped
    down a level as toonvec steps its grey."""
    from toonvec.decoder import _STEP

    grey = subprocess.run([ffmpeg_executable(), "-v", "error", *inputs, "-i", str(clip), "-vf", "format=gray",
                           "-f", "rawvideo", "-pix_fmt", "gray", "pipe:1"], check=True, capture_output=True).stdout
    return np.maximum(np.frombuffer(grey, np.uint8).astype(np.int16) - _STEP, 0)


@pytest.mark.parametrize("full_range", [False, True])
def test_the_luma_table_is_ffmpegs_grey_at_every_level(tmp_path: Path, full_range: bool) -> None:
    """Every luma level 0-255 through ffmpeg's own grey conversion, at video range and at full
    range, against the table the decoder maps the planes with (what spares ffmpeg converting)."""
    from toonvec.decoder import grey_table

    planes = np.concatenate([np.tile(np.arange(256, dtype=np.uint8), (16, 1)).ravel(), np.full(2 * 8 * 128, 128, np.uint8)])
    (tmp_path / "ramp.yuv").write_bytes(planes.tobytes())
    raw = ["-f", "rawvideo", "-pix_fmt", "yuvj420p" if full_range else "yuv420p", "-s", "256x16"]
    levels = _ffmpeg_grey(tmp_path / "ramp.yuv", None, *raw)[:256]
    assert np.array_equal(grey_table(full_range), levels)
    # and the arithmetic the decoder applies instead of the table, at every level and image size
    from toonvec.decoder import to_grey

    rng = np.random.default_rng(3)
    for luma in (np.tile(np.arange(256, dtype=np.uint8), (3, 1)), rng.integers(0, 256, (1080, 1920), dtype=np.uint8),
                 rng.integers(0, 256, (7, 3), dtype=np.uint8)):
        expected = grey_table(full_range)[luma]
        assert np.array_equal(to_grey(luma.copy(), full_range), expected)


@pytest.mark.parametrize(("codec", "pix_fmt", "name", "exact"), [
    ("libx264", "yuvj420p", "full.mp4", True),  # full range, said by the stream
    ("mjpeg", "yuvj422p", "clip.avi", True),  # full range, 4:2:2: ffmpeg subsamples the chroma only
    ("ffv1", "yuv420p", "odd.mkv", True),  # odd sizes, which H.264 cannot hold
    ("png", "rgb24", "clip.mov", False),  # no luma plane at all: ffmpeg converts, within a level
    ("ffv1", "yuv420p10le", "ten.mkv", False),  # ten bits, the same
])
def test_other_planes_and_odd_sizes_give_ffmpegs_own_grey(obama_clip: Path, tmp_path: Path, codec, pix_fmt, name,
                                                          exact) -> None:
    clip = tmp_path / name
    size = "320:180" if codec == "libx264" else "321:181"
    subprocess.run([ffmpeg_executable(), "-v", "error", "-y", "-i", str(obama_clip), "-t", "0.3", "-an",
                    "-vf", f"scale={size}", "-c:v", codec, "-pix_fmt", pix_fmt, str(clip)], check=True)
    with open_clip(clip, grey=True) as grey:
        frames = np.stack([f.image for f in grey]).astype(np.int16)
    width, height = map(int, size.split(":"))
    assert frames.shape[1:] == (height, width) and len(frames) >= 9
    difference = np.abs(frames.ravel() - _ffmpeg_grey(clip)[: frames.size])
    assert difference.max() == 0 if exact else (difference.max() <= 1 and difference.mean() < 0.5)


def test_an_ffmpeg_that_never_states_its_output_range_is_refused_not_waited_for(obama_clip: Path, tmp_path: Path) -> None:
    """The planes' range is read from ffmpeg's log before any frame; a log without it (another
    ffmpeg) is one clear failure, and the decoder is stopped rather than left blocked on its pipe."""
    from toonvec.decoder import GreyDecoder
    from toonvec.native import MAX_PIXELS

    wrapper = tmp_path / "ffmpeg"
    wrapper.write_text(f"""#!{sys.executable}
import subprocess, sys
child = subprocess.Popen([{ffmpeg_executable()!r}, *sys.argv[1:]], stderr=subprocess.PIPE)
for line in child.stderr:
    if b"Video: rawvideo" not in line:
        sys.stderr.buffer.write(line)
        sys.stderr.flush()
sys.exit(child.wait())
""")
    wrapper.chmod(0o755)
    decoder = GreyDecoder(obama_clip, executable=str(wrapper), max_pixels=MAX_PIXELS)
    started = time.monotonic()
    try:
        assert list(decoder) == []
    finally:
        decoder.close()
    assert "not understood" in (decoder.failure or "")
    assert time.monotonic() - started < 60


def test_a_variable_frame_rate_keeps_its_times(obama_clip: Path, tmp_path: Path) -> None:
    """Frames at irregular times (every third one held twice as long) come out once each, at their times."""
    vfr = tmp_path / "vfr.mp4"
    subprocess.run([ffmpeg_executable(), "-v", "error", "-y", "-i", str(obama_clip), "-t", "1", "-an",
                    "-vf", "scale=160:90,setpts='N/30/TB+floor(N/3)/30/TB'", "-fps_mode", "vfr",
                    "-c:v", "libx264", "-preset", "veryfast", str(vfr)], check=True)
    with open_clip(vfr) as colour, open_clip(vfr, grey=True) as grey:
        expected = [(f.index, f.time) for f in colour]
        got = [(f.index, f.time) for f in grey]
    assert got == expected
    steps = np.diff([t for _, t in got])
    assert steps.max() > 1.5 * steps.min()  # it really is irregular


def test_a_truncated_clip_fails_naming_the_frame(obama_clip: Path, tmp_path: Path) -> None:
    whole = _small_clip(obama_clip, tmp_path / "whole.mp4", 2.0).read_bytes()
    cut = tmp_path / "cut.mp4"
    cut.write_bytes(whole[: int(len(whole) * 0.6)])
    with open_clip(cut, grey=True) as clip, pytest.raises(ClipError) as caught:
        for _ in clip:
            pass
    assert caught.value.frame is not None and 0 < caught.value.frame < clip.info.frame_count
    assert str(cut) in str(caught.value) and f"frame {caught.value.frame}" in str(caught.value)


def test_a_killed_decoder_is_reported_with_the_frame_and_partial_keeps_the_rest(obama_clip: Path) -> None:
    with open_clip(obama_clip, grey=True) as clip, pytest.raises(ClipError) as caught:
        for frame in clip:
            if frame.index == 5:
                os.kill(clip._decoder.pid, signal.SIGKILL)
    assert "SIGKILL" in str(caught.value) and caught.value.frame is not None and caught.value.frame >= 6
    with warnings.catch_warnings(record=True) as seen, open_clip(obama_clip, grey=True, partial=True) as clip:
        warnings.simplefilter("always")
        kept = []
        for frame in clip:
            kept.append(frame.index)
            if frame.index == 5:
                os.kill(clip._decoder.pid, signal.SIGKILL)
    assert kept[:6] == list(range(6)) and len(kept) < 60
    assert clip.error is not None and "SIGKILL" in str(clip.error) and any("SIGKILL" in str(w.message) for w in seen)


def test_no_decoder_outlives_its_clip(obama_clip: Path) -> None:
    with open_clip(obama_clip, grey=True) as clip:
        pid = clip._decoder.pid
        frames = iter(clip)
        next(frames)
        assert _alive(pid)
    assert not _alive(pid)  # stopped part-way and waited for: no zombie either
    with pytest.raises(RuntimeError), open_clip(obama_clip, grey=True) as clip:
        pid = clip._decoder.pid
        raise RuntimeError("an error while tracking")
    assert not _alive(pid)


def _decoders(pid: int) -> list[int]:
    """The ffmpeg decoder processes whose parent is ``pid`` (not imageio-ffmpeg's ``-version`` check)."""
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
                command = (entry / "cmdline").read_bytes()
            except OSError:
                continue
            if int(fields[1]) == pid and b"rawvideo" in command:
                found.append(int(entry.name))
    return found


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="finds the child process through /proc")
def test_ctrl_c_mid_track_stops_the_decoder_too(obama_clip: Path, tmp_path: Path) -> None:
    out = tmp_path / "x.track.json"
    proc = subprocess.Popen([sys.executable, "-m", "toonvec", "track", str(obama_clip), "-o", str(out), "-q"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline, decoders = time.monotonic() + 60, []
    while time.monotonic() < deadline and not decoders:
        decoders = _decoders(proc.pid)
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.01)
    assert decoders, "no decoder process was started"
    time.sleep(0.2)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    # 130, also when the signal lands in an import (toonvec.cli.entry; tests/test_cli.py).
    assert proc.returncode == 130, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err and "interrupted" in err
    assert not any(_alive(pid) for pid in decoders)
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_sequences_and_stills_come_grey_from_opencv(obama_clip: Path, tmp_path: Path) -> None:
    capture = cv2.VideoCapture(str(obama_clip))
    pictures = [capture.read()[1] for _ in range(3)]
    capture.release()
    for k, picture in enumerate(pictures):
        cv2.imwrite(str(tmp_path / f"{k:03d}.png"), picture)
    with open_clip(str(tmp_path / "%03d.png"), grey=True) as clip:
        frames = list(clip)
    assert [f.index for f in frames] == [0, 1, 2]
    for frame, picture in zip(frames, pictures):
        assert np.array_equal(frame.image, cv2.cvtColor(picture, cv2.COLOR_BGR2GRAY))
    with open_clip(tmp_path / "001.png", grey=True) as still:
        (only,) = list(still)
    assert np.array_equal(only.image, cv2.cvtColor(pictures[1], cv2.COLOR_BGR2GRAY))


class _Recorder:
    """A backend that finds no face and notes the frames it was shown."""

    history = 0

    def __init__(self, grey: bool | None) -> None:
        if grey is not None:
            self.grey = grey
        self.shapes: list[tuple[int, ...]] = []

    def observe(self, image: np.ndarray):
        self.shapes.append(image.shape)
        return None

    def track_back(self, images):
        return []

    def reset(self) -> None:
        self.shapes.clear()


@pytest.mark.parametrize(("grey", "ndim"), [(None, 3), (False, 3), (True, 2)])
def test_a_backend_gets_grey_frames_only_when_it_says_so(obama_clip: Path, grey, ndim: int) -> None:
    from toonvec.errors import NoFaceError
    from toonvec.tracker import track_clip

    backend = _Recorder(grey)
    with pytest.raises(NoFaceError):
        track_clip(obama_clip, tracker=backend, end=0.5)
    assert backend.shapes and {len(shape) for shape in backend.shapes} == {ndim}
    assert backend.shapes[0][:2] == (1080, 1920)


# --- #26: a picture that changes part-way, a stream that stalls, a reader that leaves -----------------

def _segment(source: Path, path: Path, vf: str, start: float = 0.0) -> Path:
    """A second of ``source`` through the filters ``vf``, as an MPEG-TS segment (what ``cat`` joins)."""
    subprocess.run([ffmpeg_executable(), "-v", "error", "-y", "-ss", str(start), "-i", str(source), "-t", "1", "-an",
                    "-vf", vf, "-c:v", "libx264", "-preset", "veryfast", "-f", "mpegts", str(path)], check=True)
    return path


def _grey(path: Path) -> list[np.ndarray]:
    with open_clip(path, grey=True) as clip:
        return [f.image for f in clip]


def test_a_picture_that_changes_shape_is_letterboxed_into_the_first_frames(obama_clip: Path, tmp_path: Path) -> None:
    """640x360 then 360x360: every frame is 640x360, the square ones centred between black bars,
    their pixels those the square segment gives alone; the change is named at its frame."""
    wide = _segment(obama_clip, tmp_path / "wide.ts", "scale=640:360")
    square = _segment(obama_clip, tmp_path / "square.ts", "scale=360:360", 1.0)
    joined = tmp_path / "joined.ts"
    joined.write_bytes(wide.read_bytes() + square.read_bytes())
    with open_clip(joined, grey=True) as clip:
        frames = [f.image for f in clip]
        assert clip.warnings == (f"{joined} (frame 30): the picture changes from 640x360, yuv420p to 360x360, "
                                 "yuv420p; frames of another size are scaled into the first frame's 640x360, "
                                 "letterboxed where their shape differs",)
    assert len(frames) == 60 and {f.shape for f in frames} == {(360, 640)}
    alone = _grey(square)
    for frame, own in zip(frames[30:], alone, strict=True):
        assert not frame[:, :140].any() and not frame[:, 500:].any()
        assert np.array_equal(frame[:, 140:500], own)
    assert all(np.array_equal(a, b) for a, b in zip(frames[:30], _grey(wide), strict=True))


def test_a_smaller_picture_with_other_pixels_is_fitted_by_its_displayed_shape(tmp_path: Path) -> None:
    """Frame bookkeeping follows ffmpeg's per-frame s:WxH and sar: 320x360 pixels twice as wide as
    tall show as 640x360, so they fill the first frame's 640x360 with no bars."""
    from toonvec.letterbox import Geometry, fitted_size

    assert fitted_size(Geometry(320, 360, 2.0), Geometry(640, 360)) == (640, 360)
    assert fitted_size(Geometry(320, 180), Geometry(640, 360)) == (640, 360)
    assert fitted_size(Geometry(360, 360), Geometry(640, 360)) == (360, 360)
    assert fitted_size(Geometry(1920, 1080), Geometry(360, 360)) == (360, 202)


def test_a_change_of_range_part_way_maps_each_part_at_its_own(obama_clip: Path, tmp_path: Path) -> None:
    video = _segment(obama_clip, tmp_path / "video.ts", "scale=640:360")
    full = _segment(obama_clip, tmp_path / "full.ts", "scale=640:360,format=yuvj420p", 1.0)
    joined = tmp_path / "joined.ts"
    joined.write_bytes(video.read_bytes() + full.read_bytes())
    frames, parts = _grey(joined), _grey(video) + _grey(full)
    assert len(frames) == len(parts) == 60
    # ffmpeg's decoder tags the first part's last two frames (flushed after the new stream's
    # parameters) with the new range; every other frame is the one its part gives alone
    same = [k for k in range(60) if np.array_equal(frames[k], parts[k])]
    assert same == [k for k in range(60) if k not in (28, 29)]


def _decoder(path: Path, stall: float):
    from toonvec.decoder import GreyDecoder
    from toonvec.native import MAX_PIXELS

    return GreyDecoder(path, executable=ffmpeg_executable(), max_pixels=MAX_PIXELS, stall=stall)


def test_a_decoder_that_gives_no_frame_stops_at_the_stall_bound(tmp_path: Path) -> None:
    """ffmpeg opening a FIFO with no writer waits for ever; the decoder gives up after the bound and
    kills it."""
    fifo = tmp_path / "stream.ts"
    os.mkfifo(fifo)
    decoder = _decoder(fifo, 1.0)
    started = time.monotonic()
    try:
        assert list(decoder) == []
        waited = time.monotonic() - started
    finally:
        decoder.close()
    assert decoder.stalled == 1.0 and decoder.failure == "no frame came for 1 s"
    assert 1.0 <= waited < 30 and not _alive(decoder.pid)


def test_interrupt_from_another_thread_ends_a_waiting_decoder_at_once(tmp_path: Path) -> None:
    import threading

    fifo = tmp_path / "stream.ts"
    os.mkfifo(fifo)
    decoder = _decoder(fifo, 600.0)
    ended = []
    reader = threading.Thread(target=lambda: ended.append(list(decoder)))
    reader.start()
    time.sleep(0.5)
    started = time.monotonic()
    decoder.interrupt()
    reader.join(5)
    try:
        assert not reader.is_alive() and ended == [[]] and decoder.failure is None
        assert time.monotonic() - started < 1.0
    finally:
        decoder.close()
    assert not _alive(decoder.pid)


def test_a_stall_bound_that_is_no_number_is_refused(obama_clip: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from toonvec.errors import UsageError

    for text in ("soon", "0", "-3", "nan", "inf"):
        monkeypatch.setenv("TOONVEC_STALL_SECONDS", text)
        with pytest.raises(UsageError, match="TOONVEC_STALL_SECONDS must be a number of seconds above 0"):
            open_clip(obama_clip, grey=True)
    monkeypatch.setenv("TOONVEC_STALL_SECONDS", "0.5")
    from toonvec.waits import stall_seconds

    assert stall_seconds() == 0.5


def test_a_sequence_file_that_is_a_fifo_is_refused_before_opencv_opens_it(obama_clip: Path, tmp_path: Path) -> None:
    capture = cv2.VideoCapture(str(obama_clip))
    for k in range(2):
        cv2.imwrite(str(tmp_path / f"{k:03d}.png"), capture.read()[1])
    capture.release()
    os.mkfifo(tmp_path / "002.png")
    started = time.monotonic()
    with pytest.raises(ClipError) as caught:
        open_clip(str(tmp_path / "%03d.png"))  # OpenCV would open it, and wait for a writer
    assert str(caught.value) == f"{tmp_path / '%03d.png'} (frame 2): the sequence's file 002.png is not a regular file"
    assert time.monotonic() - started < 10
