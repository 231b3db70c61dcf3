"""The Python API is the product's front door: the same job as the command line, the same bytes."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import toonvec
from toonvec.contracts import DEFAULT_TOLERANCE
from toonvec.errors import ClipError, ExportError, OptionError, UsageError

SAMPLE = Path(__file__).resolve().parent.parent / "samples" / "talking.mp4"


@pytest.fixture(scope="module")
def sample_track(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("api") / "talking.track.json"
    result = subprocess.run([sys.executable, "-m", "toonvec", "track", str(SAMPLE), "-o", str(out), "-q"],
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    return out


def test_export_writes_what_the_command_writes(tmp_path: Path) -> None:
    """``toonvec.export(clip, out)`` and ``toonvec export clip -o out``: one file, byte for byte."""
    report = toonvec.export(SAMPLE, tmp_path / "api.json", model="female")
    cli = subprocess.run([sys.executable, "-m", "toonvec", "export", str(SAMPLE), "-o", str(tmp_path / "cli.json"),
                          "--model", "female", "-q"], capture_output=True, text=True)
    assert cli.returncode == 0, cli.stderr
    assert (tmp_path / "api.json").read_bytes() == (tmp_path / "cli.json").read_bytes()
    assert isinstance(report, toonvec.ExportReport) and report.format == "lottie" and report.frames == 90
    assert report.bytes == (tmp_path / "api.json").stat().st_size and report.max_error <= DEFAULT_TOLERANCE


def test_every_format_from_a_track_file(sample_track: Path, tmp_path: Path) -> None:
    for name, target, options in (
        ("svg", "a.svg", {"tolerance": 0.5}),
        ("tgs", "a.tgs", {}),
        ("png-frames", "png", {"size": 64, "end": 0.3}),
        ("mp4", "a.mp4", {"side_by_side": True, "end": 0.5}),
    ):
        report = toonvec.export(sample_track, tmp_path / target, format=name, **options)
        assert report.format == name and (tmp_path / target).exists()
    assert toonvec.export(sample_track, tmp_path / "b.svg", tolerance=0.5).tolerance == 0.5


def test_track_and_load_model(sample_track: Path) -> None:
    track = toonvec.track(sample_track, start=1.0, end=2.0)
    assert isinstance(track, toonvec.Track) and all(1.0 - 1e-6 <= o.time <= 2.0 + 1e-6 for o in track.frames)
    assert toonvec.load_model("female").name == "female"


@pytest.mark.parametrize(
    ("options", "option", "words"),
    [
        ({"fps": 500}, "fps", "between 1 and 120"),
        ({"fps": float("nan")}, "fps", "between 1 and 120"),
        ({"size": 8}, "size", "from 16 to 4096"),
        ({"start": float("inf")}, "start", "time in seconds"),
        ({"end": -1.0}, "end", "time in seconds"),
        ({"start": 2.0, "end": 1.0}, "end", "after start"),
        ({"start": 99.0}, "start", "ends at"),
        ({"tolerance": 0}, "tolerance", "from 0.001 to 50"),
        ({"neutral_frame": -3}, "neutral_frame", "frame number"),
        ({"face": 1.5}, "face", "face number"),
        ({"format": "mp4", "tolerance": 0.5}, "tolerance", "does not apply to the mp4 format"),
    ],
)
def test_errors_name_the_option(sample_track: Path, tmp_path: Path, options: dict, option: str, words: str) -> None:
    with pytest.raises(OptionError) as caught:
        toonvec.export(sample_track, tmp_path / ("x.mp4" if options.get("format") == "mp4" else "x.json"), **options)
    message = caught.value.message if caught.value.path is None else str(caught.value).split(': ', 1)[1]
    assert caught.value.option == option and words in message and message.startswith(option)
    assert list(tmp_path.iterdir()) == []


def test_errors_are_the_same_tree(tmp_path: Path) -> None:
    with pytest.raises(ClipError, match="no such file"):
        toonvec.export(tmp_path / "absent.mp4", tmp_path / "x.json")
    (tmp_path / "x.json").write_text("mine")
    with pytest.raises(UsageError, match="already exists"):
        toonvec.export(SAMPLE, tmp_path / "x.json")
    with pytest.raises(UsageError, match="cannot tell the format"):
        toonvec.export(SAMPLE, tmp_path / "x.gif")
    assert issubclass(OptionError, UsageError) and not issubclass(ExportError, UsageError)


def test_another_tracker_plugs_in_through_export(tmp_path: Path) -> None:
    """A backend given to toonvec.export is the one that tracks (here: one that never finds a face)."""
    from toonvec.errors import NoFaceError

    class Blind:
        history = 0
        seen = 0

        def observe(self, image):  # noqa: ANN001, ANN202
            Blind.seen += 1
            return None

        def track_back(self, images):  # noqa: ANN001, ANN202
            return []

        def reset(self) -> None:
            pass

    with pytest.raises(NoFaceError, match="no face"):
        toonvec.export(SAMPLE, tmp_path / "x.json", tracker=Blind(), end=0.5)
    assert Blind.seen >= 15 and list(tmp_path.iterdir()) == []
