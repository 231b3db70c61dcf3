"""Hostile input on the command line: one clear line, a distinct exit code, nothing damaged."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import corpus
import pytest
from privileges import unprivileged_prefix

from toonvec.errors import ClipError, NoFaceError, UsageError


def toonvec(*args: str, prefix: list[str] | None = None, timeout: float = 300) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    cmd = [*(prefix or []), sys.executable, "-m", "toonvec", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)


def assert_one_line_failure(result: subprocess.CompletedProcess, code: int, *words: str) -> None:
    lines = result.stderr.strip().splitlines()
    assert result.returncode == code, (result.returncode, result.stderr)
    assert len(lines) == 1, result.stderr
    assert "Traceback" not in result.stderr
    for word in words:
        assert word in lines[0], (word, lines[0])


def no_leftovers(folder: Path, *keep: str) -> None:
    """No output, no temporary file: only what the test itself put there."""
    assert sorted(p.name for p in folder.iterdir()) == sorted(keep)


@pytest.fixture()
def work(tmp_path: Path) -> Path:
    folder = tmp_path / "in"
    folder.mkdir()
    return folder


def _bad_clip(kind: str, folder: Path, clip: Path) -> Path:
    if kind == "empty file":
        (folder / "empty.mp4").write_bytes(b"")
        return folder / "empty.mp4"
    if kind == "random bytes":
        (folder / "noise.mp4").write_bytes(os.urandom(50_000))
        return folder / "noise.mp4"
    if kind == "truncated mp4":
        whole = corpus.write_clip(folder / "whole.mp4", corpus.face_frames(clip, 40))
        cut = corpus.truncated(folder / "cut.mp4", whole)
        whole.unlink()
        return cut
    if kind == "text file":
        (folder / "notes.txt").write_text("not a video\n")
        return folder / "notes.txt"
    if kind == "directory":
        (folder / "frames").mkdir()
        return folder / "frames"
    if kind == "missing path":
        return folder / "absent.mp4"
    raise AssertionError(kind)


BAD_CLIPS = ["empty file", "random bytes", "truncated mp4", "text file", "directory", "missing path"]


@pytest.mark.parametrize("kind", BAD_CLIPS)
def test_bad_clips_fail_cleanly(obama_clip: Path, work: Path, tmp_path: Path, kind: str) -> None:
    bad = _bad_clip(kind, work, obama_clip)
    out = tmp_path / "out"
    out.mkdir()
    before = sorted(p.name for p in work.iterdir())
    result = toonvec("export", str(bad), "-o", str(out / "face.json"), "-q")
    assert_one_line_failure(result, ClipError.exit_code, str(bad))
    no_leftovers(out)
    assert sorted(p.name for p in work.iterdir()) == before  # the input folder is untouched too


def test_a_failed_run_leaves_an_existing_output_byte_for_byte(obama_clip: Path, work: Path) -> None:
    bad = _bad_clip("truncated mp4", work, obama_clip)
    target = work / "face.json"
    target.write_bytes(b"precious\x00bytes")
    result = toonvec("export", str(bad), "-o", str(target), "--force", "-q")
    assert_one_line_failure(result, ClipError.exit_code, str(bad))
    assert target.read_bytes() == b"precious\x00bytes"
    no_leftovers(work, bad.name, "face.json")
    refused = toonvec("export", str(bad), "-o", str(target), "-q")
    assert_one_line_failure(refused, UsageError.exit_code, "--force")


def test_the_input_is_never_the_output(obama_clip: Path, work: Path) -> None:
    clip = corpus.write_clip(work / "talk.mp4", corpus.face_frames(obama_clip, 6))
    data = clip.read_bytes()
    result = toonvec("export", str(clip), "-o", str(clip), "--force", "-q")
    assert_one_line_failure(result, UsageError.exit_code, "input")
    assert clip.read_bytes() == data


def test_an_unreadable_clip(obama_clip: Path, work: Path) -> None:
    clip = corpus.write_clip(work / "secret.mp4", corpus.face_frames(obama_clip, 6))
    clip.chmod(0o000)
    out = work / "out.json"
    result = toonvec("export", str(clip), "-o", str(out), "-q", prefix=unprivileged_prefix())
    assert_one_line_failure(result, ClipError.exit_code, str(clip), "permission")
    assert not out.exists()


def test_a_clip_without_any_face(work: Path) -> None:
    clip = corpus.no_face(work / "empty_room.mp4")
    result = toonvec("export", str(clip), "-o", str(work / "x.json"), "-q")
    assert_one_line_failure(result, NoFaceError.exit_code, "no face", str(clip))
    no_leftovers(work, clip.name)


def test_a_32_pixel_clip_is_a_clear_no_face(obama_clip: Path, work: Path) -> None:
    clip = corpus.tiny(work / "tiny.mp4", obama_clip)
    result = toonvec("export", str(clip), "-o", str(work / "x.json"), "-q")
    assert_one_line_failure(result, NoFaceError.exit_code, "no face")


def _lottie(path: Path) -> dict:
    import json

    return json.loads(path.read_text())


@pytest.mark.parametrize("kind", ["leaves and returns", "4K", "small face", "grayscale", "rotation metadata"])
def test_awkward_clips_export(obama_clip: Path, work: Path, kind: str) -> None:
    make = {
        "leaves and returns": corpus.leaves_and_returns,
        "4K": corpus.four_k,
        "small face": corpus.small_face,
        "grayscale": corpus.grayscale,
        "rotation metadata": corpus.rotated,
    }[kind]
    clip = make(work / "clip.mp4", obama_clip)
    if clip is None:
        pytest.skip("imageio-ffmpeg (a dependency) is needed to write rotation metadata")
    out = work / "clip.json"
    track = work / "clip.track.json"
    result = toonvec("track", str(clip), "-o", str(track), "-q")
    assert result.returncode == 0, result.stderr
    import json

    frames = json.loads(track.read_text())["frames"]
    found = [bool(f.get("found")) for f in frames]
    if kind == "leaves and returns":
        assert found[:8] == [True] * 8 and not any(found[8:16]) and all(found[16:]), found
    else:
        assert all(found), found
    result = toonvec("export", str(track), "-o", str(out), "-q")
    assert result.returncode == 0, result.stderr
    assert _lottie(out)["op"] == len(frames)


def test_two_faces_follow_one_and_face_picks_the_other(obama_clip: Path, work: Path) -> None:
    import json

    clip = corpus.two_faces(work / "two.mp4", obama_clip)
    xs = {}
    for face in (0, 1):
        track = work / f"face{face}.track.json"
        result = toonvec("track", str(clip), "-o", str(track), "--face", str(face), "-q")
        assert result.returncode == 0, result.stderr
        frames = json.loads(track.read_text())["frames"]
        assert all(f["found"] for f in frames)
        xs[face] = [f["points"]["9.3"][0] for f in frames]
    assert max(xs[0]) < 600 <= min(xs[1])  # the larger face is on the left, the smaller one on the right


def test_a_100000_frame_clip_is_refused_at_once(work: Path) -> None:
    import cv2
    import numpy as np

    clip = work / "long.mp4"
    writer = cv2.VideoWriter(str(clip), cv2.VideoWriter_fourcc(*"mp4v"), 30.0, (16, 16))
    blank = np.zeros((16, 16, 3), np.uint8)
    for _ in range(100_000):
        writer.write(blank)
    writer.release()
    started = time.monotonic()
    result = toonvec("export", str(clip), "-o", str(work / "long.json"), "-q")
    assert_one_line_failure(result, UsageError.exit_code, "100000 frames", "--start/--end")
    assert time.monotonic() - started < 30  # refused before decoding, not after
    no_leftovers(work, clip.name)
    tracked = toonvec("track", str(clip), "-o", str(work / "long.track.json"), "-q")  # the tracker too
    assert_one_line_failure(tracked, UsageError.exit_code, "100000 frames", "--start/--end")
    no_leftovers(work, clip.name)
    # A window of it within the limit is not refused for its length (this clip has no face).
    windowed = toonvec("export", str(clip), "-o", str(work / "long.json"), "--start", "0", "--end", "2", "-q")
    assert_one_line_failure(windowed, NoFaceError.exit_code, "no face")


def test_sigint_mid_export_leaves_nothing(obama_clip: Path, work: Path) -> None:
    out = work / "frames"
    proc = subprocess.Popen(
        [sys.executable, "-m", "toonvec", "export", str(obama_clip), "-o", str(out), "--format", "png-frames", "--size", "1024", "-q"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    deadline = time.monotonic() + 120
    # Wait until the export has begun writing frames into its temporary folder.
    while time.monotonic() < deadline and not any(p.name.startswith(".frames.") for p in work.iterdir()):
        time.sleep(0.05)
        assert proc.poll() is None, proc.communicate()
    time.sleep(0.3)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    no_leftovers(work)
