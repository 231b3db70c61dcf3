"""Hostile input, round 2: a generated corpus of what a careless or hostile user can type.

Every case builds its own inputs in a fresh folder, runs one real ``toonvec``
process, and must give exactly one line on stderr, the error tree's exit code,
no traceback, nothing left behind, and every input byte for byte as it was.
With the round-1 corpus in ``test_hostile.py`` and ``test_hostile_outputs.py``
the suite holds well over a hundred such cases.
"""

from __future__ import annotations

import copy
import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import corpus
import pytest

from toonvec.errors import (
    ClipError,
    ExportError,
    ModelError,
    NoFaceError,
    TrackError,
    UsageError,
)

USAGE, CLIP, NOFACE, MODEL, TRACK, EXPORT = (e.exit_code for e in (UsageError, ClipError, NoFaceError, ModelError,
                                                                   TrackError, ExportError))


@dataclass(frozen=True)
class Case:
    """One hostile run: ``build(folder, inputs)`` writes the inputs and returns the arguments."""

    name: str
    build: Callable[[Path, Inputs], list[str]]
    code: int
    words: tuple[str, ...] = ()


@dataclass(frozen=True)
class Inputs:
    """Real inputs made once per module: a short clip with a face, its track, a valid model."""

    clip: Path
    track: dict
    model: dict


@pytest.fixture(scope="module")
def inputs(obama_clip: Path, tmp_path_factory: pytest.TempPathFactory) -> Inputs:
    folder = tmp_path_factory.mktemp("corpus")
    clip = corpus.write_clip(folder / "talk.mp4", corpus.face_frames(obama_clip, 6))
    track = folder / "talk.track.json"
    done = subprocess.run([sys.executable, "-m", "toonvec", "track", str(clip), "-o", str(track), "-q"],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    from toonvec.model import dump_model, load_model

    return Inputs(clip, json.loads(track.read_text()), json.loads(dump_model(load_model("female"))))


# ---- helpers that write inputs --------------------------------------------------------------


def _clip(folder: Path, inp: Inputs, name: str = "talk.mp4") -> Path:
    path = folder / name
    path.write_bytes(inp.clip.read_bytes())
    return path


def _track(folder: Path, inp: Inputs, change: Callable[[dict], object] | None = None, name: str = "t.json") -> Path:
    document = copy.deepcopy(inp.track)
    document["clip"]["path"] = str(_clip(folder, inp))
    if change is not None:
        change(document)
    path = folder / name
    path.write_text(json.dumps(document))
    return path


def _model(folder: Path, inp: Inputs, change: Callable[[dict], object] | None = None) -> Path:
    document = copy.deepcopy(inp.model)
    if change is not None:
        change(document)
    path = folder / "mine.json"
    path.write_text(json.dumps(document))
    return path


def _text(folder: Path, name: str, text: str | bytes) -> Path:
    path = folder / name
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    return path


def _export_clip(*extra: str) -> Callable[[Path, Inputs], list[str]]:
    return lambda f, i: ["export", str(_clip(f, i)), "-o", str(f / "out.json"), *extra]


def _export_track(*extra: str, out: str = "out.json") -> Callable[[Path, Inputs], list[str]]:
    return lambda f, i: ["export", str(_track(f, i)), "-o", str(f / out), *extra]


def _bad_track(change: Callable[[dict], object]) -> Callable[[Path, Inputs], list[str]]:
    return lambda f, i: ["export", str(_track(f, i, change)), "-o", str(f / "out.json")]


def _bad_model(change: Callable[[dict], object]) -> Callable[[Path, Inputs], list[str]]:
    return lambda f, i: ["draw", "--model", str(_model(f, i, change)), "-o", str(f / "out.svg")]


def _set(path: str, value: object) -> Callable[[dict], None]:
    def change(document: dict) -> None:
        *parents, last = path.split("/")
        node = document
        for key in parents:
            node = node[int(key)] if isinstance(node, list) else node[key]
        if isinstance(node, list):
            node[int(last)] = value
        else:
            node[last] = value

    return change


def _face_frames_far_apart(document: dict) -> None:
    document["frames"][-1]["time"] = 1e7
    document["frames"][-1]["index"] = 10**7


def _deep(depth: int) -> str:
    return "[" * depth + "]" * depth


# ---- the corpus -----------------------------------------------------------------------------

NUMBERS = [
    Case(f"export {flag} {value}", _export_track(flag, value), USAGE, (flag,))
    for flag, value in [
        ("--start", "nan"), ("--start", "inf"), ("--start", "-1"), ("--start", "1e308"), ("--end", "-inf"),
        ("--end", "1e308"), ("--fps", "0"), ("--fps", "500"), ("--fps", "nan"), ("--fps", "-30"),
        ("--size", "5"), ("--size", "100000"), ("--size", "-1"), ("--tolerance", "0"), ("--tolerance", "nan"),
        ("--tolerance", "51"), ("--tolerance", "-1"), ("--tolerance", "inf"), ("--face", "-1"),
        ("--neutral-frame", "-1"), ("--start", "99"), ("--neutral-frame", "5000"),
    ]
] + [
    Case("export --end before --start", _export_track("--start", "0.3", "--end", "0.1"), USAGE, ("--end",)),
    Case("export --size not a number", _export_track("--size", "big"), USAGE, ("--size",)),
    Case("export --fps not a number", _export_track("--fps", "x"), USAGE, ("--fps",)),
    Case("export --start past a clip's end", _export_clip("--start", "50"), USAGE, ("--start", "ends at")),
    Case("track --start nan", lambda f, i: ["track", str(_clip(f, i)), "-o", str(f / "t.json"), "--start", "nan"],
         USAGE, ("--start",)),
    Case("track --end before --start", lambda f, i: ["track", str(_clip(f, i)), "-o", str(f / "t.json"),
                                                     "--start", "1", "--end", "0.5"], USAGE, ("--end",)),
    Case("track bad smoothing", lambda f, i: ["track", str(_clip(f, i)), "--smoothing", "eyes.beta=x"], USAGE, ()),
    Case("track unknown smoothing", lambda f, i: ["track", str(_clip(f, i)), "-o", str(f / "t.json"),
                                                  "--smoothing", "nose.beta=1"], USAGE, ()),
    Case("draw --turn nan", lambda f, i: ["draw", "--turn", "nan", "-o", str(f / "d.svg")], USAGE, ("--turn",)),
    Case("draw --turn inf", lambda f, i: ["draw", "--turn", "inf", "-o", str(f / "d.svg")], USAGE, ("--turn",)),
    Case("draw --size 5", lambda f, i: ["draw", "--size", "5", "-o", str(f / "d.svg")], USAGE, ("--size",)),
    Case("draw --background red", lambda f, i: ["draw", "--background", "red", "-o", str(f / "d.png")], USAGE,
         ("--background",)),
]

FORMATS = [
    Case("--format svg with .json", _export_track("--format", "svg"), USAGE, (".json", "svg")),
    Case("--size with a sticker", _export_track("--size", "256", out="s.tgs"), USAGE, ("--size", "512")),
    Case("--tolerance with mp4", _export_track("--tolerance", "1", out="p.mp4"), USAGE, ("--tolerance", "mp4")),
    Case("--tolerance with frames", _export_track("--tolerance", "1", "--format", "svg-frames", out="fr"), USAGE,
         ("--tolerance",)),
    Case("--side-by-side with lottie", _export_track("--side-by-side"), USAGE, ("--side-by-side",)),
    Case("unknown extension", _export_track(out="out.gif"), USAGE, (".gif",)),
    Case("unknown --format", _export_track("--format", "gif"), USAGE, ("gif",)),
    Case("a sticker longer than 3 s", lambda f, i: ["export", str(_track(f, i, _set("frames/5/time", 9.0))),
                                                    "-o", str(f / "s.tgs")], EXPORT, ("3 s",)),
    Case("draw to .gif", lambda f, i: ["draw", "-o", str(f / "d.gif")], USAGE, (".svg or .png",)),
    Case("unknown command", lambda f, i: ["frobnicate"], USAGE, ("invalid choice",)),
    Case("no command arguments", lambda f, i: ["export"], USAGE, ("required",)),
]

PATHS = [
    Case("export .", lambda f, i: ["export", "."], CLIP, ("directory",)),
    Case("export /", lambda f, i: ["export", "/"], CLIP, ("directory",)),
    Case("export ./", lambda f, i: ["export", "./"], CLIP, ("directory",)),
    Case("output folder missing", _export_track(out="nowhere/out.json"), EXPORT, ("does not exist",)),
    Case("lottie onto a folder", lambda f, i: ["export", str(_track(f, i)), "-o", str(_mkdir(f / "x.json")),
                                               "--force"], USAGE, ("not a file",)),
    Case("output is the clip", lambda f, i: ["export", str(_clip(f, i)), "-o", str(f / "talk.mp4"), "--force"],
         USAGE, ("input",)),
    Case("output is the track", lambda f, i: ["export", str(_track(f, i, name="t.json")), "-o", str(f / "t.json"),
                                              "--force"], USAGE, ("input",)),
    Case("output is the model file", lambda f, i: ["export", str(_track(f, i)), "--model", str(_model(f, i)),
                                                   "-o", str(f / "mine.json"), "--force"], USAGE, ("input",)),
    Case("draw over its model file", lambda f, i: ["draw", "--model", str(_svg_model(f, i)),
                                                   "-o", str(f / "m.svg"), "--force"], USAGE, ("input",)),
    Case("frames over the clip's folder", lambda f, i: ["export", str(_clip(f, i)), "-o", str(f), "--format",
                                                        "svg-frames", "--force"], USAGE, ("input",)),
    Case("preview over the track's clip", lambda f, i: ["export", str(_track(f, i)), "--side-by-side",
                                                        "-o", str(f / "talk.mp4"), "--force"], USAGE, ("input",)),
    Case("track over its clip", lambda f, i: ["track", str(_clip(f, i)), "-o", str(f / "talk.mp4"), "--force"],
         USAGE, ("input",)),
    Case("existing output without --force", lambda f, i: ["export", str(_track(f, i)), "-o",
                                                          str(_text(f, "out.json", "mine"))], USAGE, ("--force",)),
    Case("dangling symlink output", lambda f, i: ["export", str(_track(f, i)), "-o", str(_dangling(f))], USAGE,
         ("--force",)),
    Case("a folder toonvec did not write", lambda f, i: ["export", str(_track(f, i)), "-o", str(_user_folder(f)),
                                                         "--format", "svg-frames", "--force"], USAGE, ("did not write",)),
    Case("newline in a clip name", lambda f, i: ["export", str(f / "a\nb.mp4"), "-o", str(f / "o.json")], CLIP,
         ("no such file", "a\\nb.mp4")),
    Case("escape in a clip name", lambda f, i: ["export", str(f / "\x1b[31mred.mp4"), "-o", str(f / "o.json")], CLIP,
         ("\\x1b",)),
    Case("non-UTF-8 missing clip", lambda f, i: ["export", os.fsdecode(os.fsencode(str(f)) + b"/caf\xe9.mp4"),
                                                 "-o", str(f / "o.json")], CLIP, ("\\xe9",)),
    Case("side-by-side without the track's clip", lambda f, i: ["export", str(_track(f, i, _set("clip/path",
                                                                str(f / "gone.mp4")))), "--side-by-side", "-o",
                                                                str(f / "p.mp4")], TRACK, ("clip",)),
]

SPECIAL = [
    Case("FIFO as a track", lambda f, i: ["export", str(corpus.fifo(f, "t.json")), "-o", str(f / "o.json")], TRACK,
         ("regular file",)),
    Case("FIFO as a model", lambda f, i: ["draw", "--model", str(corpus.fifo(f, "m.json")), "-o", str(f / "d.svg")], MODEL,
         ("regular file",)),
    Case("FIFO as a clip", lambda f, i: ["export", str(corpus.fifo(f, "c.mp4")), "-o", str(f / "o.json")], CLIP,
         ("regular file",)),
    Case("/dev/zero as a model", lambda f, i: ["draw", "--model", "/dev/zero", "-o", str(f / "d.svg")], MODEL,
         ("regular file",)),
    Case("/dev/null as a clip", lambda f, i: ["export", "/dev/null", "-o", str(f / "o.json")], CLIP, ()),
    Case("a folder as a model", lambda f, i: ["draw", "--model", str(_mkdir(f / "m.json")), "-o", str(f / "d.svg")],
         MODEL, ("directory",)),
    Case("a folder as a track", lambda f, i: ["export", str(_mkdir(f / "t.json")), "-o", str(f / "o.json")], TRACK,
         ("directory",)),
    Case("a sparse 200 MB track", lambda f, i: ["export", str(corpus.sparse(f, "t.json", 200_000_000)), "-o",
                                                str(f / "o.json")], TRACK, ("at most",)),
    Case("a sparse 5 MB model", lambda f, i: ["draw", "--model", str(corpus.sparse(f, "m.json", 5_000_000)), "-o",
                                              str(f / "d.svg")], MODEL, ("at most",)),
]

CLIPS = [
    Case("empty clip", lambda f, i: ["export", str(_text(f, "e.mp4", b"")), "-o", str(f / "o.json")], CLIP, ("empty",)),
    Case("random clip", lambda f, i: ["export", str(_text(f, "r.mp4", os.urandom(20_000))), "-o", str(f / "o.json")],
         CLIP, ()),
    Case("text clip", lambda f, i: ["export", str(_text(f, "t.mp4", "hello\n")), "-o", str(f / "o.json")], CLIP, ()),
    Case("truncated PNG", lambda f, i: ["export", str(_text(f, "p.png", _png_head(i))), "-o", str(f / "o.json")],
         CLIP, ("corrupt",)),
    Case("missing image sequence", lambda f, i: ["export", str(f / "%04d.png"), "-o", str(f / "o.json")], CLIP, ()),
    Case("a clip with no face", lambda f, i: ["export", str(corpus.no_face(f / "room.mp4", 4)), "-o",
                                              str(f / "o.json")], NOFACE, ("no face",)),
    Case("track a clip with no face", lambda f, i: ["track", str(corpus.no_face(f / "room.mp4", 4)), "-o",
                                                    str(f / "t.json")], NOFACE, ("no face",)),
    Case("track a missing clip", lambda f, i: ["track", str(f / "absent.mp4")], CLIP, ("no such file",)),
]

TRACKS = [
    Case("empty track", lambda f, i: ["export", str(_text(f, "t.json", "")), "-o", str(f / "o.json")], TRACK, ()),
    Case("track not JSON", lambda f, i: ["export", str(_text(f, "t.json", "{frames")), "-o", str(f / "o.json")], TRACK,
         ("JSON",)),
    Case("track NaN", lambda f, i: ["export", str(_text(f, "t.json", '{"a": NaN}')), "-o", str(f / "o.json")], TRACK,
         ()),
    Case("track nested deep", lambda f, i: ["export", str(_text(f, "t.json", _deep(100_000))), "-o",
                                            str(f / "o.json")], TRACK, ()),
    Case("track not UTF-8", lambda f, i: ["export", str(_text(f, "t.json", b'{"\xff": 1}')), "-o", str(f / "o.json")],
         TRACK, ()),
    Case("track wrong format", _bad_track(_set("format", "other")), TRACK, ("format",)),
    Case("track frames out of order", _bad_track(_set("frames/3/index", 0)), TRACK, ("index",)),
    Case("track time backwards", _bad_track(_set("frames/4/time", 0.0)), TRACK, ("time",)),
    Case("track point NaN-like string", _bad_track(_set("frames/0/points/3.1", ["x", 1])), TRACK, ()),
    Case("track fps 1000", _bad_track(_set("clip/fps", 1000.0)), TRACK, ("fps",)),
    Case("track fps 0.1", _bad_track(_set("clip/fps", 0.1)), TRACK, ("fps",)),
    Case("track face frames far apart", _bad_track(_face_frames_far_apart), USAGE, ("at most",)),
    Case("track without a face", _bad_track(lambda d: d.update(frames=[{"index": k, "time": k / 15, "found": False}
                                                                       for k in range(3)])), NOFACE, ("no frame",)),
    Case("track clip path with newline, no face", _bad_track(lambda d: d.update(
        frames=[{"index": 0, "time": 0.0, "found": False}], clip={**d["clip"], "path": "x\ny.mp4"})), NOFACE,
         ("t.json",)),
    Case("track huge warning", _bad_track(_set("warnings", ["\x1b[2J" * 50_000])), TRACK, ("warnings",)),
]

MODELS = [
    Case("model empty", lambda f, i: ["draw", "--model", str(_text(f, "m.json", "")), "-o", str(f / "d.svg")], MODEL,
         ()),
    Case("model not JSON", lambda f, i: ["draw", "--model", str(_text(f, "m.json", "{")), "-o", str(f / "d.svg")],
         MODEL, ()),
    Case("model name with newline", _bad_model(_set("name", "mine\n")), MODEL, ("name",)),
    Case("model description with escape", _bad_model(_set("description", "\x1b[31mred")), MODEL, ("description",)),
    Case("model colour with newline", _bad_model(lambda d: d["style"]["hair"].update(fill="#ffffff\n")), MODEL,
         ("fill",)),
    Case("model colour a script", _bad_model(lambda d: d["style"]["hair"].update(fill="<script>")), MODEL, ("fill",)),
    Case("model point far away", _bad_model(lambda d: d["points"].update({"2.1": [1e6, 1e6]})), MODEL, ("2.1",)),
    Case("model point missing", _bad_model(lambda d: d["points"].pop("2.1")), MODEL, ("2.1",)),
    Case("model unknown name", lambda f, i: ["draw", "--model", "martian", "-o", str(f / "d.svg")], MODEL,
         ("built-in",)),
    Case("export with a bad model", lambda f, i: ["export", str(_track(f, i)), "--model", str(_text(f, "m.json", "[]")),
                                                  "-o", str(f / "o.json")], MODEL, ()),
]

REVIEWED = [
    Case("--tolerance below the planner's floor", _export_track("--tolerance", "0.0005"), USAGE, ("--tolerance",)),
    Case("frames onto a symlink to a toonvec folder", lambda f, i: ["export", str(_track(f, i)), "-o",
                                                                    str(_linked_frames(f)), "--format", "svg-frames",
                                                                    "--force"], USAGE, ("symbolic link",)),
    Case("track over the clip its track file names", lambda f, i: ["track", str(_track(f, i)), "-o",
                                                                   str(f / "talk.mp4"), "--force"], USAGE, ("input",)),
    Case("track --start past the clip's end", lambda f, i: ["track", str(_clip(f, i)), "-o", str(f / "t.json"),
                                                            "--start", "99"], USAGE, ("--start", "ends at")),
    Case("a track with 40 000 frames at one time", lambda f, i: ["export", str(_track(f, i, lambda d: d.update(
        frames=[{"index": k, "time": 0.0, "found": False} for k in range(40_000)]))), "-o", str(f / "o.json")],
         USAGE, ("40000",)),
    Case("a sequence pattern that is not UTF-8", lambda f, i: ["export", os.fsdecode(os.fsencode(str(f))
                                                                                    + b"/caf\xe9_%04d.png"),
                                                               "-o", str(f / "o.json")], CLIP, ("UTF-8",)),
    Case("a PNG bomb", lambda f, i: ["export", str(_text(f, "bomb.png", _png_bomb())), "-o", str(f / "o.json")],
         CLIP, ("megapixels",)),
    Case("a folder inside a marked folder", lambda f, i: ["export", str(_track(f, i)), "-o", str(_marked_with_dir(f)),
                                                          "--format", "svg-frames", "--force"], USAGE,
         ("did not write",)),
]

CASES = NUMBERS + FORMATS + PATHS + SPECIAL + CLIPS + TRACKS + MODELS + REVIEWED


def _linked_frames(folder: Path) -> Path:
    real = _mkdir(folder / "real")
    (real / ".toonvec-frames").write_text("{}")
    link = folder / "frames"
    os.symlink(real, link)
    return link


def _marked_with_dir(folder: Path) -> Path:
    marked = _mkdir(folder / "frames")
    (marked / ".toonvec-frames").write_text("{}")
    _mkdir(marked / "frame_00001.png")  # a folder with a frame's name is not a frame
    (marked / "frame_00001.png" / "keep.txt").write_text("mine")
    return marked


def _png_bomb() -> bytes:
    """A few hundred bytes of PNG that claim 30 000 x 30 000 pixels."""
    import struct
    import zlib

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    header = struct.pack(">IIBBBBB", 30_000, 30_000, 8, 0, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(b"\0" * 30_001)) + chunk(b"IEND", b"")


def _mkdir(path: Path) -> Path:
    path.mkdir()
    return path


def _dangling(folder: Path) -> Path:
    link = folder / "out.json"
    os.symlink(folder / "nowhere.json", link)
    return link


def _user_folder(folder: Path) -> Path:
    mine = _mkdir(folder / "frames")
    (mine / "holiday.jpg").write_bytes(b"\xff\xd8 a photo")
    return mine


def _svg_model(folder: Path, inp: Inputs) -> Path:
    """An SVG drawing as the model (what ``toonvec draw`` writes is one): draw must not write over it."""
    import toonvec

    return toonvec.draw_model(folder / "m.svg", model=_model(folder, inp))


def _png_head(inp: Inputs) -> bytes:
    import cv2
    import numpy as np

    ok, data = cv2.imencode(".png", np.random.default_rng(0).integers(0, 255, (90, 160, 3), dtype=np.uint8))
    assert ok
    return data.tobytes()[:300]


def _snapshot(folder: Path) -> dict[str, bytes | str]:
    """Every entry under ``folder``: file bytes, link targets, and the kind of anything else."""
    state: dict[str, bytes | str] = {}
    for root, dirs, files in os.walk(folder):
        for name in dirs + files:
            path = Path(root) / name
            key = os.fsencode(path.relative_to(folder)).hex()
            if path.is_symlink():
                state[key] = "link:" + os.readlink(path)
            elif path.is_file():
                state[key] = path.read_bytes()
            else:
                state[key] = "dir" if path.is_dir() else "special"
    return state


def _run(args: list[str], timeout: float = 120) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    return subprocess.run([sys.executable, "-m", "toonvec", *args], capture_output=True, timeout=timeout, env=env)


def test_the_corpus_is_large() -> None:
    assert len(CASES) > 100 and len({c.name for c in CASES}) == len(CASES)


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_every_hostile_case_fails_cleanly(case: Case, inputs: Inputs, tmp_path: Path) -> None:
    folder = tmp_path / "work"
    folder.mkdir()
    args = case.build(folder, inputs)
    before = _snapshot(folder)
    result = _run(args)
    err = result.stderr.decode("utf-8")
    lines = err.strip().splitlines()
    assert result.returncode == case.code, (result.returncode, err)
    assert len(lines) == 1 and lines[0].startswith("toonvec: error: "), err
    assert "Traceback" not in err and "\x1b" not in err
    for word in case.words:
        assert word in lines[0], (word, lines[0])
    assert _snapshot(folder) == before  # no output, no temporary, every input untouched


def test_a_track_warnings_are_escaped_and_bounded(inputs: Inputs, tmp_path: Path) -> None:
    track = _track(tmp_path, inputs, _set("warnings", ["\x1b[2J" + "x" * 1900]))
    quiet = _run(["export", str(track), "-o", str(tmp_path / "q.json"), "-q"])
    assert quiet.returncode == 0 and quiet.stderr == b""  # -q silences warnings too
    loud = _run(["export", str(track), "-o", str(tmp_path / "l.json")])
    lines = loud.stderr.decode().splitlines()
    assert loud.returncode == 0 and len(lines) == 2 and "\x1b" not in loud.stderr.decode()
    assert lines[0].startswith("toonvec: warning: \\x1b[2J") and len(lines[0]) < 1100


@pytest.mark.parametrize("name", ["SIGTERM", "SIGHUP"])
def test_term_and_hup_mid_export_leave_nothing(obama_clip: Path, tmp_path: Path, name: str) -> None:
    out = tmp_path / "frames"
    proc = subprocess.Popen([sys.executable, "-m", "toonvec", "export", str(obama_clip), "-o", str(out), "--format",
                             "png-frames", "--size", "1024", "-q"], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not any(p.name.startswith(".frames.") for p in tmp_path.iterdir()):
        time.sleep(0.05)
        assert proc.poll() is None, proc.communicate()
    time.sleep(0.3)
    number = getattr(signal, name)
    proc.send_signal(number)
    time.sleep(0.05)
    proc.send_signal(number)  # a second signal, during the clean-up
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 128 + number, err
    assert b"Traceback" not in err and len(err.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


def test_two_runs_to_one_output_never_both_win(inputs: Inputs, tmp_path: Path) -> None:
    """Exclusive creation: of two exports racing to a new file, one writes it, the other is refused."""
    track = _track(tmp_path, inputs)
    out = tmp_path / "race.svg"
    procs = [subprocess.Popen([sys.executable, "-m", "toonvec", "export", str(track), "-o", str(out), "-q"],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE) for _ in range(2)]
    codes = sorted(p.wait(timeout=120) for p in procs)
    assert codes[0] == 0 and codes[1] in (0, USAGE, EXPORT)
    if codes[1] == 0:  # they did not overlap: the second saw the first's file... and must have refused
        pytest.fail("both runs succeeded: the second replaced the first without --force")
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["race.svg", "t.json", "talk.mp4"])


@pytest.mark.parametrize("target", ["x.mp4", "x.json", "x.lottie", "x.svg", "frames"])
def test_a_full_disk_is_an_error_and_leaves_nothing(inputs: Inputs, tmp_path: Path, target: str) -> None:
    """A file-size limit makes every write past 8 kB fail as on a full disk (EFBIG instead of ENOSPC).

    OpenCV's video writer only warns when a write fails; the preview is read back before it is kept.
    """
    import resource

    track = _track(tmp_path, inputs)
    before = _snapshot(tmp_path)

    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (8_000, 8_000))

    extra = ["--format", "png-frames"] if target == "frames" else []
    result = subprocess.run([sys.executable, "-m", "toonvec", "export", str(track), "-o", str(tmp_path / target),
                             "--size", "1024", "-q", *extra], capture_output=True, text=True, preexec_fn=limit,
                            timeout=300)
    lines = result.stderr.strip().splitlines()
    assert result.returncode == EXPORT and len(lines) == 1, result.stderr
    assert str(tmp_path / target) in lines[0]
    assert _snapshot(tmp_path) == before


def test_names_that_are_not_utf8_work_end_to_end(inputs: Inputs, tmp_path: Path) -> None:
    """OpenCV would crash on these names; toonvec reads, tracks and writes through them."""
    folder = Path(os.fsdecode(os.fsencode(str(tmp_path)) + b"/d\xff"))
    folder.mkdir()
    clip = Path(os.fsdecode(os.fsencode(str(folder)) + b"/caf\xe9.mp4"))
    clip.write_bytes(inputs.clip.read_bytes())
    preview = Path(os.fsdecode(os.fsencode(str(folder)) + b"/caf\xe9 preview.mp4"))
    result = _run(["export", str(clip), "-o", str(preview), "--side-by-side"])
    assert result.returncode == 0, result.stderr
    assert b"caf\\xe9" in result.stderr and preview.stat().st_size > 0  # printed escaped, written whole
    assert sorted(os.listdir(os.fsencode(str(folder)))) == sorted([b"caf\xe9.mp4", b"caf\xe9 preview.mp4"])


def test_placing_never_replaces_what_appeared_meanwhile(tmp_path: Path) -> None:
    """The run's own check decides: a new output is created exclusively, even if a file appears during the run."""
    from toonvec.atomic import placed

    target = tmp_path / "a.json"
    with pytest.raises(ExportError, match="appeared"):
        with placed(target, replace=False, directory=False) as private:
            private.write_bytes(b"ours")
            target.write_bytes(b"theirs")
    folder = tmp_path / "frames"
    with pytest.raises(ExportError, match="changed"):
        with placed(folder, replace=False, directory=True) as private:
            (private / "frame_00000.svg").write_text("ours")
            folder.mkdir()
            (folder / "x.txt").write_text("theirs")
    assert target.read_bytes() == b"theirs" and (folder / "x.txt").read_text() == "theirs"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json", "frames"]


def test_nohup_keeps_hangups_ignored(inputs: Inputs, tmp_path: Path) -> None:
    """Started with SIGHUP ignored (nohup), a hang-up does not stop the export."""
    track = _track(tmp_path, inputs)

    def ignore_hup() -> None:
        signal.signal(signal.SIGHUP, signal.SIG_IGN)

    proc = subprocess.Popen([sys.executable, "-m", "toonvec", "export", str(track), "-o", str(tmp_path / "o.svg"),
                             "-q"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, preexec_fn=ignore_hup)
    time.sleep(0.8)
    proc.send_signal(signal.SIGHUP)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    assert (tmp_path / "o.svg").stat().st_size > 0
