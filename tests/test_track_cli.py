"""`toonvec track`: a track file on success; one stderr line and the class's exit code on errors."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest
from test_clip import BAD_KINDS, _bad

from toonvec.cli import main
from toonvec.errors import ClipError, NoFaceError, UsageError
from toonvec.tracker import load_track


@pytest.mark.parametrize("kind", BAD_KINDS)
def test_bad_clip_one_line_and_exit_code(tmp_path: Path, kind: str, capsys: pytest.CaptureFixture[str]) -> None:
    clip = _bad(tmp_path, kind)
    out = tmp_path / "out.track.json"
    code = main(["track", str(clip), "-o", str(out), "-q"])
    err = capsys.readouterr().err
    assert code == ClipError.exit_code
    assert err.count("\n") == 1 and err.startswith("toonvec: error: ") and str(clip) in err
    assert "Traceback" not in err
    assert not out.exists()


def test_bad_clip_in_a_real_process(tmp_path: Path) -> None:
    """The installed entry point as a user runs it: FFmpeg's chatter is silenced too."""
    clip = _bad(tmp_path, "random")
    result = subprocess.run([sys.executable, "-m", "toonvec", "track", str(clip), "-o", str(tmp_path / "o.json")],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == ClipError.exit_code
    assert result.stderr.count("\n") == 1 and "Traceback" not in result.stderr, result.stderr


def test_no_face_exit_code(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    still = tmp_path / "wall.png"
    cv2.imwrite(str(still), np.full((100, 100, 3), 128, np.uint8))
    code = main(["track", str(still), "-q"])
    err = capsys.readouterr().err
    assert code == NoFaceError.exit_code and err.count("\n") == 1 and "no face" in err


def test_usage_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    still = tmp_path / "wall.png"
    cv2.imwrite(str(still), np.full((100, 100, 3), 128, np.uint8))
    for argv in (["track", str(still), "--smoothing", "eyes.min_cutoff"],
                 ["track", str(still), "--smoothing", "lips.beta=3"],
                 ["track", str(still), "--face", "-1"],
                 ["track", str(still), "--no-smoothing", "--smoothing", "eyes.beta=1"]):
        code = main(argv + ["-q"])
        err = capsys.readouterr().err
        assert code == UsageError.exit_code, (argv, err)
        assert err.count("\n") == 1


def test_track_writes_a_loadable_file(tmp_path: Path, obama_clip: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "obama.track.json"
    code = main(["track", str(obama_clip), "-o", str(out), "--start", "1.0", "--end", "1.4",
                 "--smoothing", "eyes.min_cutoff=1.5"])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    track = load_track(out)
    assert all(obs.found for obs in track.frames) and len(track.frames) == 12
    assert track.smoothing["eyes.min_cutoff"] == 1.5
    assert "a face in 12 of 12 frames" in captured.err  # stderr is not a terminal: no progress bar
    assert "\r" not in captured.err
    # An existing output is kept unless --force.
    assert main(["track", str(obama_clip), "-o", str(out), "-q"]) == UsageError.exit_code
    capsys.readouterr()


def test_default_output_name(tmp_path: Path, obama_clip: Path) -> None:
    frame = None
    capture = cv2.VideoCapture(str(obama_clip))
    for _ in range(31):
        ok, frame = capture.read()
    capture.release()
    still = tmp_path / "speaker.png"
    cv2.imwrite(str(still), frame)
    assert main(["track", str(still), "-q"]) == 0
    track = load_track(tmp_path / "speaker.png.track.json")
    assert len(track.frames) == 1 and track.frames[0].found
