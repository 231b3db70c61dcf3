"""Outputs never destroy inputs: with or without --force, whatever the spelling of the path.

Each case is a run a careless (or hostile) user can type; every one must be refused with one
line, the usage exit code, and every input byte for byte as it was.
"""

from __future__ import annotations

import os
from pathlib import Path

import corpus
import pytest
from test_hostile import assert_one_line_failure, toonvec

from toonvec.errors import ExportError, UsageError


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.fixture(scope="module")
def small_clip(obama_clip: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("clip")
    return corpus.write_clip(folder / "talk.mp4", corpus.face_frames(obama_clip, 6))


@pytest.fixture(scope="module")
def small_track(small_clip: Path) -> Path:
    track = small_clip.with_name("talk.track.json")
    result = toonvec("track", str(small_clip), "-o", str(track), "-q")
    assert result.returncode == 0, result.stderr
    return track


def test_a_frame_folder_over_the_clips_folder_is_refused(small_clip: Path, tmp_path: Path) -> None:
    project = tmp_path / "p"
    project.mkdir()
    clip = project / "talk.mp4"
    clip.write_bytes(small_clip.read_bytes())
    (project / "notes.txt").write_text("mine\n")
    before = _snapshot(project)
    result = toonvec("export", str(clip), "-o", str(project), "--format", "svg-frames", "--force", "-q")
    assert_one_line_failure(result, UsageError.exit_code, "input")
    assert _snapshot(project) == before


def test_a_frame_folder_over_an_ancestor_of_the_clip_is_refused(small_clip: Path, tmp_path: Path) -> None:
    (tmp_path / "p" / "deep").mkdir(parents=True)
    clip = tmp_path / "p" / "deep" / "talk.mp4"
    clip.write_bytes(small_clip.read_bytes())
    before = _snapshot(tmp_path)
    result = toonvec("export", str(clip), "-o", str(tmp_path / "p"), "--format", "png-frames", "--force", "-q")
    assert_one_line_failure(result, UsageError.exit_code, "input")
    assert _snapshot(tmp_path) == before


def test_a_frame_folder_over_an_image_sequence_is_refused(obama_clip: Path, tmp_path: Path) -> None:
    import cv2

    frames = tmp_path / "seq"
    frames.mkdir()
    for k, image in enumerate(corpus.face_frames(obama_clip, 4, size=(320, 180))):
        cv2.imwrite(str(frames / f"{k:04d}.png"), image)
    before = _snapshot(frames)
    pattern = str(frames / "%04d.png")
    for output in (frames, frames / "0002.png"):
        result = toonvec("export", pattern, "-o", str(output), "--format", "svg-frames", "--force", "-q")
        assert_one_line_failure(result, UsageError.exit_code, "input")
    result = toonvec("track", pattern, "-o", str(frames / "0001.png"), "--force", "-q")
    assert_one_line_failure(result, UsageError.exit_code, "input")
    assert _snapshot(frames) == before


def test_a_preview_over_the_clip_a_track_names_is_refused(small_track: Path, small_clip: Path) -> None:
    before = small_clip.read_bytes()
    result = toonvec("export", str(small_track), "--side-by-side", "-o", str(small_clip), "--force", "-q")
    assert_one_line_failure(result, UsageError.exit_code, "input")
    assert small_clip.read_bytes() == before


def test_a_hard_link_or_symlink_to_the_clip_is_the_clip(small_clip: Path, tmp_path: Path) -> None:
    clip = tmp_path / "talk.mp4"
    clip.write_bytes(small_clip.read_bytes())
    os.link(clip, tmp_path / "hard.json")
    os.symlink(clip, tmp_path / "soft.json")
    for name in ("hard.json", "soft.json"):
        result = toonvec("export", str(clip), "-o", str(tmp_path / name), "--force", "-q")
        assert_one_line_failure(result, UsageError.exit_code, "input")
    assert clip.read_bytes() == small_clip.read_bytes()


def test_a_folder_toonvec_did_not_write_is_never_replaced(small_track: Path, tmp_path: Path) -> None:
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "frame_00000.svg").write_text("<svg/>")  # looks like ours, but carries no mark
    (mine / "holiday.jpg").write_bytes(b"\xff\xd8 a photo")
    before = _snapshot(mine)
    result = toonvec("export", str(small_track), "-o", str(mine), "--format", "svg-frames", "--force", "-q")
    assert_one_line_failure(result, UsageError.exit_code, "did not write")
    assert _snapshot(mine) == before


def test_a_folder_toonvec_wrote_is_replaced_with_force(small_track: Path, tmp_path: Path) -> None:
    out = tmp_path / "frames"
    first = toonvec("export", str(small_track), "-o", str(out), "--format", "svg-frames", "-q")
    assert first.returncode == 0, first.stderr
    assert (out / ".toonvec-frames").is_file()
    again = toonvec("export", str(small_track), "-o", str(out), "--format", "png-frames", "--size", "64", "-q")
    assert_one_line_failure(again, UsageError.exit_code, "--force")
    forced = toonvec("export", str(small_track), "-o", str(out), "--format", "png-frames", "--size", "64", "--force", "-q")
    assert forced.returncode == 0, forced.stderr
    assert {p.suffix for p in out.iterdir() if p.name != ".toonvec-frames"} == {".png"}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["frames"]  # no temporary or old folder left


def test_a_dangling_symlink_is_not_replaced_without_force(small_track: Path, tmp_path: Path) -> None:
    link = tmp_path / "out.json"
    os.symlink(tmp_path / "nowhere.json", link)
    result = toonvec("export", str(small_track), "-o", str(link), "-q")
    assert_one_line_failure(result, UsageError.exit_code, "--force")
    assert link.is_symlink() and not (tmp_path / "nowhere.json").exists()


def test_creation_is_exclusive(tmp_path: Path) -> None:
    """A file that appears while an output is written (another run) is never replaced."""
    from toonvec.atomic import atomic_dir, atomic_path

    target = tmp_path / "a.json"
    with pytest.raises(ExportError, match="appeared"):
        with atomic_path(target) as tmp:
            tmp.write_bytes(b"ours")
            target.write_bytes(b"theirs")
    assert target.read_bytes() == b"theirs"
    folder = tmp_path / "frames"
    with pytest.raises(ExportError, match="changed"):
        with atomic_dir(folder):
            folder.mkdir()
            (folder / "x.txt").write_text("theirs")
    assert (folder / "x.txt").read_text() == "theirs"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json", "frames"]
