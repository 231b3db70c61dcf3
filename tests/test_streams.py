"""Never hangs, always stops (#26): streams that change shape, stall or end oddly, through the command.

Each run is a real ``toonvec export`` process: its exit code, its one stderr line (and a change of
picture's warning), no child process left (every child seen while it ran, by pid, is gone after)
and nothing but the inputs and the finished output in its folder.
"""

from __future__ import annotations

import errno
import json
import os
import select
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from toonvec.decoder import ffmpeg_executable

pytestmark = [pytest.mark.skipif(ffmpeg_executable() is None, reason="imageio-ffmpeg's binary is not installed"),
              pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="finds child processes through /proc")]

#: The stall bound the stalling runs are given (TOONVEC_STALL_SECONDS), and the signalled ones.
STALL = 3.0
SIGNALLED_STALL = 60.0
#: What the README promises: a signal ends any run within this long.
SIGNAL_SECONDS = 2.0


def _ffmpeg(*arguments: str) -> None:
    subprocess.run([ffmpeg_executable(), "-v", "error", "-y", *arguments], check=True)


def _cut(source: Path, path: Path, size: str, start: float, seconds: float, *extra: str) -> Path:
    """``seconds`` of ``source`` from ``start``, scaled to ``size``, as H.264 (the container from ``path``)."""
    _ffmpeg("-ss", str(start), "-i", str(source), "-t", str(seconds), "-an", "-vf", f"scale={size}", "-c:v", "libx264",
            "-preset", "veryfast", "-pix_fmt", "yuv420p", *extra, str(path))
    return path


@pytest.fixture(scope="module")
def clips(obama_clip: Path, tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """The shared clip's face, cut into the streams these tests feed toonvec."""
    folder = tmp_path_factory.mktemp("streams")
    made = {
        "big": _cut(obama_clip, folder / "a.ts", "640:360", 0.0, 1.0),
        "small": _cut(obama_clip, folder / "b.ts", "320:180", 1.0, 1.0),
        "face": _cut(obama_clip, folder / "face.ts", "320:180", 0.5, 1.5),
        "one": _cut(obama_clip, folder / "one.mp4", "640:360", 0.7, 0.04, "-frames:v", "1"),
        "whole": _cut(obama_clip, folder / "whole.mp4", "320:180", 0.5, 1.5, "-movflags", "+faststart"),
        "long": folder / "long.ts",
        "last": folder / "last.mp4",
    }
    # ten seconds (the shared clip five times), so that half of it holds enough for OpenCV's header read
    _ffmpeg("-stream_loop", "4", "-i", str(obama_clip), "-t", "10", "-an", "-vf", "scale=320:180", "-c:v", "libx264",
            "-preset", "veryfast", str(made["long"]))
    # 29 black frames, then one with the face
    _ffmpeg("-f", "lavfi", "-i", "color=black:s=640x360:r=30", "-i", str(obama_clip), "-filter_complex",
            "[1:v]scale=640:360,trim=start_frame=20:end_frame=21,setpts=PTS-STARTPTS[f];"
            "[0:v]trim=end_frame=29,setpts=PTS-STARTPTS[b];[b][f]concat=n=2:v=1[v]",
            "-map", "[v]", "-an", "-c:v", "libx264", "-preset", "veryfast", "-pix_fmt", "yuv420p", str(made["last"]))
    return made


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


def _children(pid: int) -> set[int]:
    """The processes whose parent is ``pid``, from /proc."""
    found = set()
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                found.add(int(entry.name))
    return found


class _Run:
    """A toonvec process; the children it had are noted as it runs (every 10 ms)."""

    def __init__(self, arguments: list[str], stall: float) -> None:
        env = {**os.environ, "TOONVEC_STALL_SECONDS": f"{stall:g}"}
        self.started = time.monotonic()
        self.process = subprocess.Popen([sys.executable, "-m", "toonvec", *arguments], stdout=subprocess.DEVNULL,
                                        stderr=subprocess.PIPE, text=True, env=env)
        self.children: set[int] = set()

    def watch_until(self, condition, seconds: float = 60.0) -> None:
        """Note children until ``condition()`` holds (the process must still run)."""
        deadline = time.monotonic() + seconds
        while not condition():
            assert self.process.poll() is None, self.process.communicate()
            assert time.monotonic() < deadline, "the awaited state never came"
            self.children |= _children(self.process.pid)
            time.sleep(0.01)
        self.children |= _children(self.process.pid)

    def finish(self, timeout: float = 300.0) -> tuple[int, list[str], float]:
        """Wait for its end (noting children meanwhile): exit code, stderr lines, seconds it took."""
        deadline = time.monotonic() + timeout
        while self.process.poll() is None:
            self.children |= _children(self.process.pid)
            if time.monotonic() > deadline:
                self.process.kill()
                pytest.fail(f"toonvec {self.process.args[3:]} hung")
            time.sleep(0.01)
        self.ended = time.monotonic()
        seconds = self.ended - self.started
        err = self.process.stderr.read()  # type: ignore[union-attr]
        self.process.stderr.close()  # type: ignore[union-attr]
        time.sleep(0.05)
        left = [pid for pid in self.children if _alive(pid)]
        assert not left, f"child processes left: {left}"
        return self.process.returncode, err.strip().splitlines(), seconds

    def stop(self, number: int = signal.SIGTERM) -> tuple[int, list[str], float]:
        """Signal it; exit code, stderr lines and how long after the signal it ended."""
        self.children |= _children(self.process.pid)
        sent = time.monotonic()
        self.process.send_signal(number)
        code, lines, _ = self.finish(timeout=30)
        return code, lines, self.ended - sent


def _folder_holds(folder: Path, *names: str) -> None:
    assert sorted(p.name for p in folder.iterdir()) == sorted(names)


def _decoder_of(run: _Run) -> bool:
    """Whether the run's ffmpeg decoder has started."""
    for pid in _children(run.process.pid):
        try:
            if b"rawvideo" in Path(f"/proc/{pid}/cmdline").read_bytes():
                return True
        except OSError:
            pass
    return False


def _waits_for_a_writer(run: _Run) -> bool:
    """Whether a thread of the run is blocked opening a FIFO nobody writes to."""
    for task in Path(f"/proc/{run.process.pid}/task").iterdir():
        try:
            if "wait_for_partner" in (task / "wchan").read_text():
                return True
        except OSError:
            pass
    return False


# --- a picture that changes size part-way ---------------------------------------------------------------

@pytest.mark.parametrize(("out", "extra"), [("o.json", []), ("o.mp4", ["--side-by-side"])])
def test_two_ts_segments_of_two_sizes_export_to_the_end(clips: dict[str, Path], tmp_path: Path, out: str,
                                                         extra: list[str]) -> None:
    """``cat a.ts b.ts`` (640x360, then 320x180) hung for ever before, SIGTERM ignored."""
    mixed = tmp_path / "mixed.ts"
    mixed.write_bytes(clips["big"].read_bytes() + clips["small"].read_bytes())
    code, lines, _ = _Run(["export", str(mixed), "-o", str(tmp_path / out), *extra], STALL).finish()
    assert code == 0, lines
    warning, summary = lines  # the change's warning, then the summary: nothing else
    assert warning.startswith(f"toonvec: warning: {mixed} (frame 30): the picture changes from 640x360")
    assert "to 320x180" in warning and "scaled into the first frame's 640x360" in warning
    assert summary.startswith(f"toonvec: wrote {tmp_path / out}") and "60 frames" in summary
    _folder_holds(tmp_path, "mixed.ts", out)
    if out.endswith(".json"):
        assert json.loads((tmp_path / out).read_text())["op"] == 60


# --- FIFOs --------------------------------------------------------------------------------------------

class _Feeder:
    """Serves ``data`` to each reader that opens ``fifo``, then holds the pipe open writing nothing more
    (a stream that stalls) until that reader leaves."""

    def __init__(self, fifo: Path, data: bytes) -> None:
        self.fifo, self.data = fifo, data
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._serve, daemon=True)
        self._thread.start()

    def _serve(self) -> None:
        while not self._stop.is_set():
            try:
                fd = os.open(self.fifo, os.O_WRONLY | os.O_NONBLOCK)
            except OSError as exc:
                if exc.errno != errno.ENXIO:  # ENXIO: no reader yet
                    raise
                time.sleep(0.01)
                continue
            try:
                self._feed(fd)
            finally:
                os.close(fd)

    def _feed(self, fd: int) -> None:
        poll = select.poll()
        poll.register(fd, select.POLLOUT | select.POLLERR)
        sent = 0
        while not self._stop.is_set():
            events = poll.poll(100)
            if any(event & select.POLLERR for _, event in events):
                return  # the reader has gone
            if sent < len(self.data) and events:
                try:
                    sent += os.write(fd, self.data[sent:sent + 65536])
                except BlockingIOError:
                    pass
                except BrokenPipeError:
                    return
            elif sent >= len(self.data):
                poll.modify(fd, select.POLLERR)  # all written: hold the pipe open, silent

    def close(self) -> None:
        self._stop.set()
        self._thread.join(5)


def _playlist(folder: Path) -> tuple[Path, Path]:
    """A clip (an ffconcat playlist, which OpenCV and ffmpeg both read) whose stream is a FIFO."""
    fifo = folder / "stream.ts"
    os.mkfifo(fifo)
    playlist = folder / "clip.ffconcat"
    playlist.write_text("ffconcat version 1.0\nfile stream.ts\n")
    return playlist, fifo


def test_a_fifo_given_as_the_clip_is_refused_at_once(tmp_path: Path) -> None:
    fifo = tmp_path / "c.mp4"
    os.mkfifo(fifo)
    code, lines, seconds = _Run(["export", str(fifo), "-o", str(tmp_path / "o.json")], STALL).finish()
    assert code == 3 and lines == [f"toonvec: error: {fifo}: is not a regular file"]
    assert seconds < STALL + 30  # never waited for a writer (its run is the interpreter's start)
    _folder_holds(tmp_path, "c.mp4")


def test_a_clip_whose_fifo_has_no_writer_fails_at_the_stall_bound(tmp_path: Path) -> None:
    playlist, _ = _playlist(tmp_path)
    code, lines, seconds = _Run(["export", str(playlist), "-o", str(tmp_path / "o.json")], STALL).finish()
    assert code == 3, lines
    (line,) = lines
    assert line.startswith(f"toonvec: error: {playlist}: opening it stalled: OpenCV gave no answer for 3 s")
    assert STALL <= seconds < STALL + 30
    _folder_holds(tmp_path, "clip.ffconcat", "stream.ts")


def test_a_clip_whose_fifo_has_no_writer_stops_at_sigterm(tmp_path: Path) -> None:
    playlist, _ = _playlist(tmp_path)
    run = _Run(["export", str(playlist), "-o", str(tmp_path / "o.json")], SIGNALLED_STALL)
    run.watch_until(lambda: _waits_for_a_writer(run))
    code, lines, latency = run.stop()
    assert code == 143 and lines == ["toonvec: interrupted; no partial output was left"]
    assert latency < SIGNAL_SECONDS
    _folder_holds(tmp_path, "clip.ffconcat", "stream.ts")


def test_a_fifo_that_delivers_half_a_clip_then_stalls_fails_naming_the_last_frame(clips: dict[str, Path],
                                                                                  tmp_path: Path) -> None:
    playlist, fifo = _playlist(tmp_path)
    data = clips["long"].read_bytes()
    feeder = _Feeder(fifo, data[: len(data) // 2])
    try:
        run = _Run(["export", str(playlist), "-o", str(tmp_path / "o.json")], STALL)
        run.watch_until(lambda: _decoder_of(run))  # the header was read: the decoder is what stalls
        code, lines, seconds = run.finish()
    finally:
        feeder.close()
    assert code == 3, lines
    (line,) = lines
    prefix = f"toonvec: error: {playlist} (frame "
    assert line.startswith(prefix) and line.endswith("): decoding stalled after this frame, the last one read: "
                                                     "no frame came for 3 s")
    assert 60 < int(line[len(prefix):].split(")")[0]) < 300  # about half of the 300 frames
    assert run.children and seconds >= STALL
    _folder_holds(tmp_path, "clip.ffconcat", "stream.ts")


@pytest.mark.parametrize(("number", "code"), [(signal.SIGTERM, 143), (signal.SIGINT, 130), (signal.SIGHUP, 129)])
def test_a_fifo_that_delivers_half_a_clip_then_stalls_stops_at_a_signal(clips: dict[str, Path], tmp_path: Path,
                                                                        number: int, code: int) -> None:
    playlist, fifo = _playlist(tmp_path)
    data = clips["long"].read_bytes()
    feeder = _Feeder(fifo, data[: len(data) // 2])
    try:
        run = _Run(["export", str(playlist), "-o", str(tmp_path / "o.json")], SIGNALLED_STALL)
        run.watch_until(lambda: _decoder_of(run))
        time.sleep(2.0)  # past the half: the decoder waits for bytes that never come
        ended, lines, latency = run.stop(number)
    finally:
        feeder.close()
    assert ended == code and lines == ["toonvec: interrupted; no partial output was left"]
    assert latency < SIGNAL_SECONDS
    assert run.children  # the decoder was seen, and is gone (finish checks every child by pid)
    _folder_holds(tmp_path, "clip.ffconcat", "stream.ts")


# --- streams that end oddly ---------------------------------------------------------------------------

def test_a_clip_cut_mid_frame_fails_naming_the_frame(clips: dict[str, Path], tmp_path: Path) -> None:
    whole = clips["whole"].read_bytes()
    cut = tmp_path / "cut.mp4"
    cut.write_bytes(whole[: int(len(whole) * 0.6)])
    code, lines, _ = _Run(["export", str(cut), "-o", str(tmp_path / "o.json")], STALL).finish()
    assert code == 3, lines
    (line,) = lines
    assert line.startswith(f"toonvec: error: {cut} (frame ") and "decoding stopped after" in line
    _folder_holds(tmp_path, "cut.mp4")


def test_a_stream_cut_mid_packet_fails_or_with_partial_keeps_what_came(clips: dict[str, Path], tmp_path: Path) -> None:
    """A transport stream's length is OpenCV's estimate; cut short of it, the clip is broken, and
    ``--partial`` writes the frames that came, saying so."""
    data = clips["face"].read_bytes()
    cut = tmp_path / "cut.ts"
    cut.write_bytes(data[: int(len(data) * 0.6) // 188 * 188 + 100])  # into the middle of a packet
    code, lines, _ = _Run(["export", str(cut), "-o", str(tmp_path / "o.json")], STALL).finish()
    assert code == 3, lines
    (line,) = lines
    assert line.startswith(f"toonvec: error: {cut} (frame ") and "decoding stopped after" in line
    _folder_holds(tmp_path, "cut.ts")
    code, lines, _ = _Run(["export", str(cut), "-o", str(tmp_path / "o.json"), "--partial"], STALL).finish()
    assert code == 0, lines
    warning, summary = lines
    assert warning.startswith(f"toonvec: warning: {cut} (frame ") and "decoding stopped after" in warning
    frames = json.loads((tmp_path / "o.json").read_text())["op"]
    assert summary.startswith(f"toonvec: wrote {tmp_path / 'o.json'}") and 10 < frames < 45
    _folder_holds(tmp_path, "cut.ts", "o.json")


def test_timestamps_that_go_backwards_keep_every_frame_in_order(clips: dict[str, Path], tmp_path: Path) -> None:
    twice = tmp_path / "twice.ts"
    twice.write_bytes(clips["face"].read_bytes() * 2)  # the second copy starts at the first one's times
    code, lines, _ = _Run(["export", str(twice), "-o", str(tmp_path / "o.json")], STALL).finish()
    assert code == 0, lines
    (line,) = lines
    assert "90 frames" in line and "3.00 s" in line
    _folder_holds(tmp_path, "twice.ts", "o.json")


@pytest.mark.parametrize(("clip", "frames"), [("one", 1), ("last", 30)])
def test_one_frame_and_a_face_only_in_the_last_frame_export(clips: dict[str, Path], tmp_path: Path, clip: str,
                                                            frames: int) -> None:
    source = tmp_path / clips[clip].name
    source.write_bytes(clips[clip].read_bytes())
    code, lines, _ = _Run(["export", str(source), "-o", str(tmp_path / "o.json")], STALL).finish()
    assert code == 0, lines
    (line,) = lines
    assert line.startswith(f"toonvec: wrote {tmp_path / 'o.json'}") and f" {frames} frames" in line
    _folder_holds(tmp_path, source.name, "o.json")
