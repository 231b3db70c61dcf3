"""Replaying a saved track: its window, its errors, and an export that never needs dlib."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from toonvec.contracts import Track
from toonvec.errors import UsageError
from toonvec.tracker import load_track, replay_track, save_track

#: Run in a child process: dlib (and its model package) cannot be imported there.
_WITHOUT_DLIB = (
    "import sys; sys.modules['dlib'] = None; sys.modules['face_recognition_models'] = None; "
    "from toonvec.cli import main; sys.exit(main(sys.argv[1:]))"
)


@pytest.fixture
def track_file(tmp_path: Path, obama_track: Track) -> Path:
    path = tmp_path / "obama.track.json"
    save_track(obama_track, path)
    return path


def _env(repo_root: Path) -> dict[str, str]:
    env = dict(os.environ, PYTHONHASHSEED="0")
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(repo_root), env.get("PYTHONPATH")]))
    return env


def test_replay_is_the_saved_track(track_file: Path) -> None:
    assert replay_track(track_file) == load_track(track_file)


def test_window_keeps_the_frames_between_start_and_end(track_file: Path) -> None:
    whole = load_track(track_file)
    part = replay_track(track_file, start=1.0, end=1.5)
    assert part.frames == tuple(o for o in whole.frames if 1.0 <= o.time <= 1.5)
    assert len(part.frames) == 15 and part.frames[0].index == 30
    assert part.clip == whole.clip and part.smoothing == whole.smoothing
    assert replay_track(track_file, start=1.9).frames == whole.frames[-3:]
    assert replay_track(track_file, end=0.05).frames == whole.frames[:2]


def test_an_empty_window_names_the_track_file(track_file: Path) -> None:
    with pytest.raises(UsageError, match="no frame of the track") as info:
        replay_track(track_file, start=5.0, end=6.0)
    assert info.value.path == str(track_file)


@pytest.mark.parametrize(("start", "end"), [(1.5, 1.0), (-1.0, None), (None, float("nan"))])
def test_a_malformed_window_is_refused(track_file: Path, start: float | None, end: float | None) -> None:
    with pytest.raises(UsageError):
        replay_track(track_file, start=start, end=end)


def test_the_tracker_package_and_replay_import_no_backend(repo_root: Path) -> None:
    code = ("import sys; sys.modules['dlib'] = None; import toonvec.tracker, toonvec.tracker.replay; "
            "loaded = [m for m in sys.modules if m.startswith('toonvec.tracker.dlib')]; "
            "assert not loaded, loaded")
    result = subprocess.run([sys.executable, "-c", code], check=False, capture_output=True, text=True, timeout=120,
                            env=_env(repo_root), cwd=repo_root)
    assert result.returncode == 0, result.stderr


def test_export_from_a_track_file_needs_no_dlib(tmp_path: Path, track_file: Path, repo_root: Path) -> None:
    """The same export, byte for byte, in a process where dlib cannot be imported."""
    env = _env(repo_root)
    outputs = {}
    for name, command in (("normal", ["-m", "toonvec"]), ("no-dlib", ["-c", _WITHOUT_DLIB])):
        out = tmp_path / f"{name}.json"
        result = subprocess.run([sys.executable, *command, "export", str(track_file), "-o", str(out), "-q"],
                                check=False, capture_output=True, text=True, timeout=300, env=env, cwd=tmp_path)
        assert result.returncode == 0, (name, result.stderr)
        outputs[name] = out.read_bytes()
    assert outputs["normal"] and outputs["no-dlib"] == outputs["normal"]
