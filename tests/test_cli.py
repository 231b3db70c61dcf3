"""The command line: draw, models, export's defaults, and its one-line answers."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from imaging import png_to_rgba

from toonvec.cli import main
from toonvec.errors import ModelError, UsageError
from toonvec.job import default_output


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "toonvec", *args], capture_output=True, text=True, timeout=300)


def test_models_lists_the_builtins(capsys) -> None:
    assert main(["models"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert [line.split()[0] for line in lines] == ["child", "female", "male"]


def test_draw_svg_and_png(tmp_path: Path, capsys) -> None:
    svg, png = tmp_path / "m.svg", tmp_path / "f.png"
    assert main(["draw", "-o", str(svg), "--turn", "8"]) == 0
    assert svg.read_bytes().startswith(b"<?xml") and b'id="mouth"' in svg.read_bytes()
    assert main(["draw", "--model", "female", "--size", "256", "--background", "#ffffff", "-o", str(png)]) == 0
    image = png_to_rgba(png.read_bytes())
    assert image.shape == (256, 256, 4) and image[..., 3].min() == 1.0
    assert main(["draw", "-o", str(svg)]) == UsageError.exit_code  # exists, no --force
    assert "--force" in capsys.readouterr().err
    assert main(["draw", "-o", str(svg), "--force"]) == 0


def test_draw_takes_a_model_file(tmp_path: Path) -> None:
    from toonvec.model import dump_model, load_model

    mine = tmp_path / "mine.json"
    data = json.loads(dump_model(load_model("female")))
    data["style"]["hair"]["fill"] = "#00ff00"
    mine.write_text(json.dumps(data))
    out = tmp_path / "mine.svg"
    assert main(["draw", "--model", str(mine), "-o", str(out)]) == 0
    assert b"#00ff00" in out.read_bytes()


@pytest.mark.parametrize(
    ("args", "code", "word"),
    [
        (["draw", "-o", "x.gif"], UsageError.exit_code, ".svg or .png"),
        (["draw", "--model", "martian", "-o", "x.svg"], ModelError.exit_code, "built-in"),
        (["draw", "--size", "5", "-o", "x.svg"], UsageError.exit_code, "--size"),
        (["draw", "--background", "red", "-o", "x.png"], UsageError.exit_code, "--background"),
        (["export", "clip.mp4", "--format", "gif"], UsageError.exit_code, "invalid choice"),
        (["export", "clip.mp4", "--tolerance", "0"], UsageError.exit_code, "--tolerance"),
        (["export", "clip.mp4", "-o", "x.mp4", "--format", "lottie", "--side-by-side"], UsageError.exit_code, "side-by-side"),
        (["frobnicate"], UsageError.exit_code, "invalid choice"),
    ],
)
def test_usage_errors_are_one_line(tmp_path: Path, args, code, word) -> None:
    result = subprocess.run([sys.executable, "-m", "toonvec", *args], capture_output=True, text=True, cwd=tmp_path)
    lines = result.stderr.strip().splitlines()
    assert result.returncode == code and len(lines) == 1 and word in lines[0], result.stderr


def test_help_documents_the_exit_codes() -> None:
    result = run("--help")
    assert result.returncode == 0
    for text in ("ClipError", "NoFaceError", "ModelError", "TrackError", "ExportError", "130"):
        assert text in result.stdout


def test_verbose_shows_the_traceback(tmp_path: Path) -> None:
    result = run("-v", "export", str(tmp_path / "absent.mp4"), "-q")
    assert result.returncode == 3 and "Traceback" in result.stderr


def test_default_outputs_sit_beside_the_clip() -> None:
    clip = Path("/videos/talk.mp4")
    assert default_output(clip, (".json",), False) == Path("/videos/talk.json")
    assert default_output(clip, (".mp4",), False) == Path("/videos/talk.toon.mp4")
    assert default_output(clip, (), True) == Path("/videos/talk_frames")
    assert default_output(Path("/videos/talk.mp4.track.json"), (".json",), False) == Path("/videos/talk.json")


def test_export_from_a_track_file_with_default_output(obama_clip: Path, tmp_path: Path) -> None:
    track = tmp_path / "obama.track.json"
    assert run("track", str(obama_clip), "-o", str(track), "-q").returncode == 0
    result = run("export", str(track), "--model", "female", "--format", "tgs")
    assert result.returncode == 0, result.stderr
    out = tmp_path / "obama.tgs"
    assert out.exists() and "wrote" in result.stderr and "max error" in result.stderr
    window = run("export", str(track), "-o", str(tmp_path / "w.json"), "--start", "1.0", "--end", "1.5", "-q")
    assert window.returncode == 0, window.stderr
    doc = json.loads((tmp_path / "w.json").read_text())
    assert 14 <= doc["op"] <= 17 and doc["fr"] == pytest.approx(29.97, abs=0.01)


def test_the_summary_reports_what_was_detected(obama_track, tmp_path: Path) -> None:
    """The blink drawn shut and the fade-in frames eased are in the one-line summary."""
    from toonvec.tracker import save_track

    track = tmp_path / "obama.track.json"
    save_track(obama_track, track)
    result = run("export", str(track), "-o", str(tmp_path / "o.json"))
    assert result.returncode == 0, result.stderr
    line = result.stderr.strip().splitlines()[-1]
    # The lids have risen by 26 or 27, as a level of rounding in decoding decides (test_expression.OBAMA_BLINKS).
    assert any(f"1 blink (frames 23-{last})" in line for last in (26, 27)) and "dark or unsure frames eased" in line


def _command(script: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)


def test_an_interrupt_that_passed_through_string_compiled_code_still_exits_130(tmp_path: Path) -> None:
    """``python -m`` (CPython's Py_RunMain) kills itself by SIGINT at exit once a KeyboardInterrupt
    has left code that exec compiled from a string (a dataclass's methods, as its module is
    imported), even when it was caught: a Ctrl-C landing in an import. The command's entry still
    ends with the code it documents; plain ``sys.exit(main())`` dies by SIGINT (returncode -2)."""
    script = ("import sys\n"
              "import toonvec.cli as cli\n"
              "def main(argv=None):\n"
              "    try:\n"
              "        exec('raise KeyboardInterrupt')\n"
              "    except KeyboardInterrupt:\n"
              "        return 130\n"
              "cli.main = main\n"
              "cli.entry() if sys.argv[1:] == ['entry'] else sys.exit(cli.main())\n")
    (tmp_path / "interrupted_in_exec.py").write_text(script)

    def run_module(*args: str) -> int:
        return subprocess.run([sys.executable, "-m", "interrupted_in_exec", *args], cwd=tmp_path, capture_output=True,
                              timeout=120).returncode

    assert run_module("entry") == 130
    assert run_module() == -2  # the quirk itself, so the test above tests something


def test_whatever_a_signal_turns_into_where_it_lands_is_an_interruption() -> None:
    """numpy's import, interrupted, raises ImportError: after a signal, any error is the interruption."""
    script = ("import os, signal, time\n"
              "import toonvec.cli.draw as draw\n"
              "from toonvec.cli import entry\n"
              "def run(args):\n"
              "    try:\n"
              "        os.kill(os.getpid(), signal.SIGTERM)\n"
              "        time.sleep(5)\n"
              "    except KeyboardInterrupt:\n"
              "        raise ImportError('what a C extension made of it')\n"
              "draw.run_models = run\n"
              "import sys; sys.argv = ['toonvec', 'models']\n"
              "entry()\n")
    done = _command(script)
    assert done.returncode == 143, done.stderr
    assert done.stderr.strip() == "toonvec: interrupted; no partial output was left"


@pytest.fixture(scope="module")
def face_photo(obama_clip: Path, tmp_path_factory) -> Path:
    """A frame of the shared clip with the face in it, as a small PNG: a photo, a still clip."""
    import corpus
    import cv2

    path = tmp_path_factory.mktemp("flags") / "face.png"
    cv2.imwrite(str(path), corpus.face_frames(obama_clip, 1)[0])
    return path


#: Each subcommand: a run that succeeds (OUT is its output) and one that fails.
FLAG_RUNS = {
    "draw": (["draw", "--model", "male", "-o", "OUT.svg"], ["draw", "--model", "martian", "-o", "x.svg"]),
    "track": (["track", "PHOTO", "-o", "OUT.json"], ["track", "absent.png", "-o", "x.json"]),
    "export": (["export", "PHOTO", "-o", "OUT.json"], ["export", "absent.png", "-o", "x.json"]),
    "model": (["model", "PHOTO", "-o", "OUT.json"], ["model", "absent.png", "-o", "x.json"]),
    "models": (["models"], ["models", "extra"]),
}


@pytest.mark.parametrize("command", sorted(FLAG_RUNS))
def test_every_subcommand_takes_quiet_verbose_and_force(command: str, face_photo: Path, tmp_path: Path) -> None:
    """One grammar: -q/--quiet, -v/--verbose and -f/--force on every subcommand (after it, before it,
    grouped), each doing what it says: quiet prints nothing on success, force replaces an output,
    verbose adds the traceback to a failure's line."""
    succeed, fail = FLAG_RUNS[command]
    out = next((tmp_path / ("out" + word[3:]) for word in succeed if word.startswith("OUT")), None)
    args = [str(out) if word.startswith("OUT") else str(face_photo) if word == "PHOTO" else word for word in succeed]

    def toonvec(*words: str) -> subprocess.CompletedProcess:
        return subprocess.run([sys.executable, "-m", "toonvec", *words], capture_output=True, text=True,
                              timeout=300, cwd=tmp_path, check=False)

    loud = toonvec(*args)
    assert loud.returncode == 0, loud.stderr
    if out is not None:
        assert out.stat().st_size > 0 and loud.stderr.strip()  # a summary line without -q
        out.write_bytes(b"mine")
        refused = toonvec(*args)  # no --force: the output is kept
        assert refused.returncode == UsageError.exit_code and "--force" in refused.stderr
        assert out.read_bytes() == b"mine"
    for placed in (args + ["-q", "-f"], ["--quiet", "--force"] + args, args + ["-qf"]):
        if out is not None:
            out.write_bytes(b"mine")
        quiet = toonvec(*placed)
        assert quiet.returncode == 0 and quiet.stderr == "", (placed, quiet.stderr)
        assert quiet.stdout == loud.stdout  # what a command prints on stdout (the models list) stays
        if out is not None:
            assert out.read_bytes() != b"mine" and out.stat().st_size > 0, placed
    plain = toonvec(*fail)
    assert plain.returncode != 0 and len(plain.stderr.strip().splitlines()) == 1 and "Traceback" not in plain.stderr
    for placed in (fail + ["-v"], ["--verbose"] + fail, fail + ["-qv"]):
        verbose = toonvec(*placed)
        assert verbose.returncode == plain.returncode and "Traceback" in verbose.stderr, placed
        assert verbose.stderr.strip().splitlines()[-1] == plain.stderr.strip(), placed
