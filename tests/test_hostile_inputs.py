"""Hostile input, round 3 (#26): photos for ``toonvec model`` and SVG rigs for ``export``/``draw``.

Every input is generated here, in the case's own folder (no binary is committed): a face is a
frame of the shared clip, a rig is the Character Animator test face changed one way. A refused
case must give one stderr line, the error tree's exit code, no traceback, nothing written and
every input byte for byte as it was; an accepted one (a valid but unusual file: a palette PNG, an
animated WebP, a gradient that links to itself) only warnings and the summary, and a whole output.
The rig cases ``tests/test_rig_hostile.py`` holds (entity bombs through ``draw``, scripts,
oversized files) are not repeated, only taken through ``export``.
"""

from __future__ import annotations

import gzip
import hashlib
import json
import os
import re
import struct
import subprocess
import sys
import time
import zlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import corpus
import cv2
import numpy as np
import pytest
from privileges import unprivileged_prefix

from toonvec.errors import ClipError, ModelError, NoFaceError, UsageError

USAGE, CLIP, NOFACE, MODEL = (e.exit_code for e in (UsageError, ClipError, NoFaceError, ModelError))
RIGS = Path(__file__).resolve().parent.parent / "samples" / "rigs"
#: Peak memory (kB) of a refused 100-megapixel photo: under its 300 MB of pixels.
PEAK_KB = 250_000


@dataclass(frozen=True)
class Case:
    """One run: ``build(folder, inputs)`` writes the inputs and returns the arguments.

    ``code`` 0 is an accepted input: ``words`` must then be in its warnings."""

    name: str
    build: Callable[[Path, Inputs], list[str]]
    code: int
    words: tuple[str, ...] = ()
    unprivileged: bool = False


@dataclass(frozen=True)
class Inputs:
    """Made once per module: four frames with a face, the rig's text, a track file of the face."""

    frames: tuple[np.ndarray, ...]
    rig: str
    track: Path


@pytest.fixture(scope="module")
def inputs(obama_clip: Path, tmp_path_factory: pytest.TempPathFactory) -> Inputs:
    folder = tmp_path_factory.mktemp("inputs")
    frames = tuple(corpus.face_frames(obama_clip, 4))
    photo = folder / "face.png"
    cv2.imwrite(str(photo), frames[0])
    track = folder / "face.track.json"
    done = subprocess.run([sys.executable, "-m", "toonvec", "track", str(photo), "-o", str(track), "-q"],
                          capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr
    return Inputs(frames, (RIGS / "animator-face.svg").read_text(), track)


# ---- photos ---------------------------------------------------------------------------------


def _write(folder: Path, name: str, data: bytes) -> Path:
    path = folder / name
    path.write_bytes(data)
    return path


def _encoded(image: np.ndarray, ext: str) -> bytes:
    ok, data = cv2.imencode(ext, image)
    assert ok
    return data.tobytes()


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)


def _flat_png(width: int, height: int) -> bytes:
    """A grey PNG of any size, a few kB for 100 megapixels: its rows compress to almost nothing."""
    row = b"\0" + b"\x80" * width
    packer = zlib.compressobj(1)
    block = row * max(1, 4_000_000 // len(row))
    rows_per_block = len(block) // len(row)
    body = [packer.compress(block) for _ in range(height // rows_per_block)]
    body += [packer.compress(row * (height % rows_per_block)), packer.flush()]
    header = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + _chunk(b"IHDR", header) + _chunk(b"IDAT", b"".join(body)) + _chunk(b"IEND", b"")


def _pil(inp: Inputs, count: int = 1):
    from PIL import Image

    return [Image.fromarray(cv2.cvtColor(f, cv2.COLOR_BGR2RGB)) for f in inp.frames[:count]]


def _saved(folder: Path, name: str, image, **options) -> Path:
    path = folder / name
    image.save(path, **options)
    return path


def _animated(folder: Path, inp: Inputs, name: str) -> Path:
    first, *rest = _pil(inp, 4)
    return _saved(folder, name, first, save_all=True, append_images=rest, duration=100, loop=0)


def _bad_exif(inp: Inputs) -> bytes:
    """A JPEG whose APP1 EXIF block points its first directory far past its end."""
    jpg = _encoded(inp.frames[0], ".jpg")
    exif = b"Exif\0\0MM\0\x2a" + struct.pack(">I", 0xFFFFFFF0) + bytes(range(64))
    return jpg[:2] + b"\xff\xe1" + struct.pack(">H", len(exif) + 2) + exif + jpg[2:]


def _claimed_size(inp: Inputs, width: int, height: int) -> bytes:
    """A JPEG whose frame header claims another size than its data holds."""
    jpg = _encoded(inp.frames[0], ".jpg")
    at = jpg.index(b"\xff\xc0")
    return jpg[: at + 5] + struct.pack(">HH", height, width) + jpg[at + 9 :]


def _bad_crc(inp: Inputs) -> bytes:
    png = _encoded(inp.frames[0], ".png")
    return png[:29] + b"\0\0\0\0" + png[33:]


def _mkdir(path: Path) -> Path:
    path.mkdir()
    return path


def _loop(folder: Path, name: str) -> Path:
    path = folder / name
    os.symlink(name, path)
    return path


def _unreadable(folder: Path, inp: Inputs, name: str, data: bytes | None = None) -> Path:
    path = _write(folder, name, _encoded(inp.frames[0], ".jpg") if data is None else data)
    path.chmod(0)
    return path


def _photo(make: Callable[[Path, Inputs], Path], *extra: str) -> Callable[[Path, Inputs], list[str]]:
    return lambda f, i: ["model", str(make(f, i)), "-o", str(f / "me.json"), *extra]


def _file(name: str, data: Callable[[Inputs], bytes]) -> Callable[[Path, Inputs], Path]:
    return lambda f, i: _write(f, name, data(i))


def _jpeg(i: Inputs) -> bytes:
    return _encoded(i.frames[0], ".jpg")


def _png(i: Inputs) -> bytes:
    return _encoded(i.frames[0], ".png")


PHOTOS = [
    Case("photo: zero-byte JPEG", _photo(_file("p.jpg", lambda i: b"")), CLIP, ("empty",)),
    Case("photo: zero-byte PNG", _photo(_file("p.png", lambda i: b"")), CLIP, ("empty",)),
    Case("photo: truncated JPEG", _photo(_file("p.jpg", lambda i: _jpeg(i)[: len(_jpeg(i)) // 3])), CLIP,
         ("cannot be decoded",)),
    Case("photo: truncated PNG", _photo(_file("p.png", lambda i: _png(i)[: len(_png(i)) // 3])), CLIP,
         ("cannot be decoded",)),
    Case("photo: JPEG cut in its header", _photo(_file("p.jpg", lambda i: _jpeg(i)[:200])), CLIP, ("p.jpg",)),
    Case("photo: PNG cut in its header", _photo(_file("p.png", lambda i: _png(i)[:40])), CLIP, ("p.png",)),
    Case("photo: 1x1 PNG", _photo(_file("p.png", lambda i: _encoded(np.zeros((1, 1, 3), np.uint8), ".png"))), NOFACE,
         ("no face",)),
    Case("photo: 1x1 JPEG", _photo(_file("p.jpg", lambda i: _encoded(np.zeros((1, 1, 3), np.uint8), ".jpg"))), NOFACE,
         ("no face",)),
    Case("photo: 100 megapixels", _photo(_file("p.png", lambda i: _flat_png(10_000, 10_000))), CLIP, ("megapixels",)),
    Case("photo: a 100000x1 strip", _photo(_file("p.png", lambda i: _flat_png(100_000, 1))), NOFACE, ("no face",)),
    Case("photo: PNG of width 0", _photo(_file("p.png", lambda i: b"\x89PNG\r\n\x1a\n" + _chunk(
        b"IHDR", struct.pack(">IIBBBBB", 0, 10, 8, 0, 0, 0, 0)) + _chunk(b"IEND", b""))), CLIP, ("p.png",)),
    Case("photo: JPEG claiming 65000x65000", _photo(_file("p.jpg", lambda i: _claimed_size(i, 65000, 65000))), CLIP,
         ("p.jpg",)),
    Case("photo: PNG with a bad checksum", _photo(_file("p.png", _bad_crc)), CLIP, ("cannot be decoded",)),
    Case("photo: random bytes", _photo(_file("p.png", lambda i: np.random.default_rng(1).bytes(5000))), CLIP,
         ("p.png",)),
    Case("photo: text named .jpg", _photo(_file("p.jpg", lambda i: b"not a picture\n")), CLIP, ("p.jpg",)),
    Case("photo: an SVG named .png", _photo(_file("p.png", lambda i: b'<svg xmlns="http://www.w3.org/2000/svg"/>')),
         CLIP, ("p.png",)),
    Case("photo: JPEG of SOI and EOI only", _photo(_file("p.jpg", lambda i: b"\xff\xd8\xff\xd9")), CLIP, ("p.jpg",)),
    Case("photo: truncated TIFF", _photo(_file("p.tif", lambda i: _encoded(i.frames[0], ".tif")[:5000])), CLIP,
         ("p.tif",)),
    Case("photo: truncated BMP", _photo(_file("p.bmp", lambda i: _encoded(i.frames[0], ".bmp")[:1000])), CLIP,
         ("p.bmp",)),
    Case("photo: a directory", _photo(lambda f, i: _mkdir(f / "p.jpg")), CLIP, ("directory",)),
    Case("photo: a FIFO", _photo(lambda f, i: corpus.fifo(f, "p.jpg")), CLIP, ("regular file",)),
    Case("photo: /dev/zero", lambda f, i: ["model", "/dev/zero", "-o", str(f / "me.json")], CLIP, ("regular file",)),
    Case("photo: a symlink to itself", _photo(lambda f, i: _loop(f, "p.jpg")), CLIP, ("p.jpg",)),
    Case("photo: 2 GB of zeros", _photo(lambda f, i: corpus.sparse(f, "p.jpg", 2_000_000_000)), CLIP, ("p.jpg",)),
    Case("photo: unreadable", _photo(lambda f, i: _unreadable(f, i, "p.jpg")), CLIP, ("permission denied",),
         unprivileged=True),
    Case("photo: a video with no face named .jpg", _photo(lambda f, i: _write(
        f, "p.jpg", corpus.no_face(f / "room.mp4", 4).read_bytes())), NOFACE, ("no face",)),
    Case("photo: a still's frame 5", _photo(_file("p.png", _png), "--frame", "5"), CLIP, ("has no frame 5",)),
    Case("photo: the model over the photo", lambda f, i: ["model", str(_write(f, "p.json", _png(i))), "-o",
                                                          str(f / "p.json"), "--force"], USAGE, ("input",)),
    Case("photo: the preview over the photo", lambda f, i: ["model", str(_write(f, "p.png", _png(i))), "-o",
                                                            str(f / "me.json"), "--preview", str(f / "p.png"),
                                                            "--force"], USAGE, ("input",)),
]

#: Unusual photos that are still photos of a face: each builds a model.
GOOD_PHOTOS = [
    Case("photo ok: palette PNG", _photo(lambda f, i: _saved(f, "p.png", _pil(i)[0].quantize(256))), 0),
    Case("photo ok: 16-bit PNG", _photo(_file("p.png", lambda i: _encoded(i.frames[0].astype(np.uint16) * 257,
                                                                           ".png"))), 0),
    Case("photo ok: 16-bit grey PNG", _photo(_file("p.png", lambda i: _encoded(
        cv2.cvtColor(i.frames[0], cv2.COLOR_BGR2GRAY).astype(np.uint16) * 257, ".png"))), 0),
    Case("photo ok: animated GIF", _photo(lambda f, i: _animated(f, i, "p.gif")), 0),
    Case("photo ok: animated WebP", _photo(lambda f, i: _animated(f, i, "p.webp")), 0),
    Case("photo ok: JPEG with a corrupt EXIF block", _photo(_file("p.jpg", _bad_exif)), 0),
    Case("photo ok: CMYK JPEG", _photo(lambda f, i: _saved(f, "p.jpg", _pil(i)[0].convert("CMYK"))), 0),
    Case("photo ok: a clip named .jpg", _photo(lambda f, i: _write(f, "p.jpg", corpus.write_clip(
        f / "c.mp4", list(i.frames)).read_bytes())), 0),
]

# ---- SVG rigs -------------------------------------------------------------------------------

def _rig(inp: Inputs, change: Callable[[str], str] = lambda t: t) -> str:
    return change(inp.rig)


def _sub(old: str, new: str, count: int = 1) -> Callable[[str], str]:
    def change(text: str) -> str:
        assert old in text, old
        return text.replace(old, new, count)
    return change


def _root(attrs: str) -> Callable[[str], str]:
    """The rig's root with other size attributes."""
    return lambda t: re.sub(r'viewBox="[^"]*" width="512" height="512"', attrs, t, count=1)


def _inner(before: str, after: str) -> Callable[[str], str]:
    """Everything inside the root wrapped in ``before`` ... ``after``."""
    def change(text: str) -> str:
        start = text.index(">", text.index("<svg")) + 1
        end = text.rindex("</svg>")
        return text[:start] + before + text[start:end] + after + text[end:]
    return change


def _add(markup: str) -> Callable[[str], str]:
    return _sub("</svg>", markup + "</svg>")


def _rig_file(folder: Path, inp: Inputs, change: Callable[[str], str] | bytes, name: str = "rig.svg") -> Path:
    data = change if isinstance(change, bytes) else _rig(inp, change).encode("utf-8")
    return _write(folder, name, data)


def _draw(change: Callable[[str], str] | bytes, out: str = "d.svg") -> Callable[[Path, Inputs], list[str]]:
    return lambda f, i: ["draw", "--model", str(_rig_file(f, i, change)), "-o", str(f / out)]


def _export(change: Callable[[str], str] | bytes, out: str = "x.json") -> Callable[[Path, Inputs], list[str]]:
    def build(f: Path, i: Inputs) -> list[str]:
        track = _write(f, "t.json", i.track.read_bytes())
        return ["export", str(track), "--model", str(_rig_file(f, i, change)), "-o", str(f / out)]
    return build


def _export_clip(change: Callable[[str], str]) -> Callable[[Path, Inputs], list[str]]:
    """From a clip, not a track: the model is refused before the clip is tracked."""
    def build(f: Path, i: Inputs) -> list[str]:
        clip = _write(f, "face.png", _png(i))
        return ["export", str(clip), "--model", str(_rig_file(f, i, change)), "-o", str(f / "x.json")]
    return build


def _on_face(definitions: str) -> Callable[[str], str]:
    """The face filled with gradient ``g`` of ``definitions``."""
    face = _sub('id="Face" cx="256" cy="280" rx="132" ry="160" fill="#f1c27d"',
                'id="Face" cx="256" cy="280" rx="132" ry="160" fill="url(#g)"')
    defs = _add(f'<defs xmlns:xlink="http://www.w3.org/1999/xlink">{definitions}</defs>')
    return lambda t: defs(face(t))


def _everything(attrs: str) -> Callable[[str], str]:
    return _inner(f"<g {attrs}>", "</g>")


MILLION = _add('<path id="Nose-2" d="M0 0' + " L1 1" * 250_000 + '"/>')
SVGNS = 'xmlns="http://www.w3.org/2000/svg"'

RIG_CASES = [
    Case("rig: 10 000 nested groups", _export(_inner("<g>" * 10_000, "</g>" * 10_000)), MODEL, ("nested",)),
    Case("rig: a path of a million numbers", _export(MILLION), MODEL, ("numbers",)),
    Case("rig: a million numbers, from a clip", _export_clip(MILLION), MODEL, ("numbers",)),
    Case("rig: scale(0) on everything", _export(_everything('transform="scale(0)"')), MODEL, ("nothing drawn",)),
    Case("rig: a rank-1 matrix on everything", _draw(_everything('transform="matrix(1 2 2 4 0 0)"')), MODEL,
         ("nothing drawn",)),
    Case("rig: every part empty", _draw(lambda t: f'<svg {SVGNS} viewBox="0 0 512 512"><g id="Head"><g id="Left Eye"/>'
                                        '<g id="Right Eye"/><g id="Mouth"/></g><path id="Nose" d=""/></svg>'),
         MODEL, ("nothing drawn", "Mouth")),
    Case("rig: both pupils at one point", _draw(lambda t: f'<svg {SVGNS} viewBox="0 0 512 512"><g id="Left_Eye">'
                                                '<circle id="Left_Eyeball" cx="5" cy="5" r="1"/></g><g id="Right_Eye">'
                                                '<circle id="Right_Eyeball" cx="5" cy="5" r="1"/></g></svg>'),
         MODEL, ("coincide",)),
    Case("rig: NaN in path data", _export(_sub('d="M 256 270', 'd="M NaN 270')), MODEL, ("Nose", "numbers")),
    Case("rig: NaN in a matrix", _draw(_everything('transform="matrix(nan 0 0 1 0 0)"')), MODEL, ("numbers",)),
    Case("rig: rotate(NaN)", _export(_everything('transform="rotate(NaN)"')), MODEL, ("numbers",)),
    Case("rig: a centre at 1e308", _draw(_sub('cx="315" cy="245"', 'cx="1e308" cy="245"')), MODEL,
         ("Left_Eyeball", "far outside")),
    Case("rig: a radius of 1e308", _export(_sub('r="9"', 'r="1e308"')), MODEL, ("Left_Pupil", "far outside")),
    Case("rig: translate(1e308)", _export(_everything('transform="translate(1e308 0)"')), MODEL, ("far outside",)),
    Case("rig: 1e308 in path data", _draw(_sub('d="M 256 270', 'd="M 1e308 270')), MODEL, ("Nose", "far outside")),
    Case("rig: a zero-size viewBox", _export(_root('viewBox="0 0 0 0"')), MODEL, ("viewBox has no area",)),
    Case("rig: a negative viewBox", _draw(_root('viewBox="0 0 -512 512"')), MODEL, ("viewBox has no area",)),
    Case("rig: a viewBox of 1e308", _export(_root('viewBox="0 0 1e308 1e308"')), MODEL, ("canvas", "4096")),
    Case("rig: a viewBox of 1e-300", _draw(_root('viewBox="0 0 1e-300 1e-300"')), MODEL, ("canvas", "16")),
    Case("rig: width and height of 1e308", _export(_root('width="1e308" height="1e308"')), MODEL, ("canvas",)),
    Case("rig: width and height of 0", _draw(_root('width="0" height="0"')), MODEL, ("neither a viewBox",)),
    Case("rig: a stroke 1e308 wide, to PNG", _draw(_sub('stroke-width="3"', 'stroke-width="1e308"'), "d.png"), MODEL,
         ("stroke width",)),
    Case("rig: a stroke 1e308 wide, to Lottie", _export(_sub('stroke-width="3"', 'stroke-width="1e308"')), MODEL,
         ("stroke width",)),
    Case("rig: not UTF-8", lambda f, i: _export(i.rig.replace('id="Nose"', 'id="Nos\xe9"').encode("latin-1"))(f, i),
         MODEL, ("well-formed",)),
    Case("rig: an unknown encoding", _draw(lambda t: t.replace('encoding="UTF-8"', 'encoding="X-NOPE"')), MODEL,
         ("encoding",)),
    Case("rig: empty", _export(b""), MODEL, ("empty",)),
    Case("rig: a byte-order mark only", _draw(b"\xef\xbb\xbf"), MODEL, ("well-formed",)),
    Case("rig: gzipped (svgz) as .svg", lambda f, i: _draw(gzip.compress(i.rig.encode()))(f, i), MODEL,
         ("well-formed",)),
    Case("rig: an HTML page", _export(b"<html><body><svg/></body></html>"), MODEL, ("root",)),
    Case("rig: an entity bomb, exported", _export(lambda t: t.replace(
        "<svg", '<!DOCTYPE svg [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;">]><svg', 1)),
         MODEL, ("entities",)),
    Case("rig: an external entity, exported", _export(lambda t: t.replace(
        "<svg", '<!DOCTYPE svg [<!ENTITY x SYSTEM "file:///etc/passwd">]><svg', 1)), MODEL, ("entities",)),
    Case("rig: a FIFO", lambda f, i: ["draw", "--model", str(corpus.fifo(f, "rig.svg")), "-o", str(f / "d.svg")], MODEL,
         ("regular file",)),
    Case("rig: a FIFO, exported", lambda f, i: ["export", str(_write(f, "t.json", i.track.read_bytes())), "--model",
                                                str(corpus.fifo(f, "rig.svg")), "-o", str(f / "x.json")], MODEL,
         ("regular file",)),
    Case("rig: a directory", lambda f, i: ["draw", "--model", str(_mkdir(f / "rig.svg")), "-o", str(f / "d.svg")],
         MODEL, ("directory",)),
    Case("rig: 6 MB of zeros", lambda f, i: ["draw", "--model", str(corpus.sparse(f, "rig.svg", 6_000_000)), "-o",
                                             str(f / "d.svg")], MODEL, ("larger than",)),
    Case("rig: unreadable", lambda f, i: ["draw", "--model", str(_unreadable(f, i, "rig.svg", i.rig.encode())), "-o",
                                          str(f / "d.svg")], MODEL, ("ermission denied",), unprivileged=True),
]

#: Unusual drawings that are still drawings: each is drawn (what cannot be is warned about).
GOOD_RIGS = [
    Case("rig ok: scale(0) on one part", _export(_sub('<path id="Nose"', '<path id="Nose" transform="scale(0)"')), 0,
         ("<path id='Nose'> is not drawn", "singular", "no nose")),
    Case("rig ok: gradients linked in a cycle", _export(_on_face('<linearGradient id="g" xlink:href="#h"/>'
                                                             '<linearGradient id="h" xlink:href="#g"/>')), 0,
         ("Face: fill refers to a paint server",)),
    Case("rig ok: a gradient linked to itself", _draw(_on_face('<radialGradient id="g" xlink:href="#g"/>')), 0,
         ("Face: fill refers to a paint server",)),
    Case("rig ok: a part named twice", _export(_add('<path id="Nose" d="M 250 330 L 262 330" stroke="#000"/>')), 0),
    Case("rig ok: NaN stroke width and opacity", _export(_sub('stroke-width="3"', 'stroke-width="NaN" opacity="nan"')),
         0),
    Case("rig ok: NaN gradient stops", _draw(_on_face('<linearGradient id="g" x1="nan"><stop offset="nan" '
                                                      'stop-color="red"/><stop offset="1" stop-color="blue" '
                                                      'stop-opacity="nan"/></linearGradient>')), 0),
    Case("rig ok: an XInclude of /etc/passwd", _export(_add('<xi:include xmlns:xi="http://www.w3.org/2001/XInclude" '
                                                            'href="/etc/passwd" parse="text"/>')), 0, ("not drawn",)),
    Case("rig ok: 200 nested svg elements", _draw(_inner("<svg>" * 200, "</svg>" * 200)), 0),
    Case("rig ok: a nested svg with a zero-size viewBox", _export(_inner('<svg viewBox="0 0 0 0" width="512" '
                                                                        'height="512">', "</svg>")), 0),
    Case("rig ok: an arc of radius 0", _draw(_add('<path id="Mole" d="M 300 330 A 0 0 0 0 1 304 334" stroke="#000"/>')),
         0, ("Mole belongs to no face part",)),
]

CASES = PHOTOS + GOOD_PHOTOS + RIG_CASES + GOOD_RIGS


def _snapshot(folder: Path) -> dict[str, str]:
    """Every entry under ``folder``: a digest of each file's bytes (a 2 GB one is read in pieces,
    never held), link targets, and the kind of anything else."""
    state: dict[str, str] = {}
    for root, dirs, files in os.walk(folder):
        for name in dirs + files:
            path = Path(root) / name
            key = os.fsencode(path.relative_to(folder)).hex()
            if path.is_symlink():
                state[key] = "link:" + os.readlink(path)
            elif path.is_file():
                with open(path, "rb") as handle:
                    state[key] = hashlib.file_digest(handle, "sha256").hexdigest()
            else:
                state[key] = "dir" if path.is_dir() else "special"
    return state


def _run(args: list[str], *, unprivileged: bool = False) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    prefix = unprivileged_prefix() if unprivileged else []
    return subprocess.run([*prefix, sys.executable, "-m", "toonvec", *args], capture_output=True, timeout=300, env=env,
                          check=False)


def test_the_corpus_is_large() -> None:
    assert len(CASES) >= 45 and len({c.name for c in CASES}) == len(CASES)


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_every_hostile_input_is_refused_or_read_cleanly(case: Case, inputs: Inputs, tmp_path: Path) -> None:
    folder = _mkdir(tmp_path / "work")
    args = case.build(folder, inputs)
    before = _snapshot(folder)
    result = _run(args, unprivileged=case.unprivileged)
    err = result.stderr.decode("utf-8")
    lines = err.strip().splitlines()
    assert result.returncode == case.code, (result.returncode, err)
    assert "Traceback" not in err and "\x1b" not in err, err
    if case.code:
        assert len(lines) == 1 and lines[0].startswith("toonvec: error: "), err
        for word in case.words:
            assert word in lines[0], (word, lines[0])
        assert _snapshot(folder) == before  # no output, no temporary, every input untouched
        return
    *warnings, summary = lines
    assert summary.startswith(("toonvec: wrote ", "toonvec: face at ")), err
    assert all(line.startswith("toonvec: warning: ") for line in warnings), err
    for word in case.words:
        assert any(word in line for line in warnings), (word, err)
    output = Path(args[args.index("-o") + 1])
    after = _snapshot(folder)
    written = {k for k in after if k not in before}
    assert written == {os.fsencode(output.relative_to(folder)).hex()}, written  # the output alone, no temporary
    assert {k: v for k, v in after.items() if k in before} == before  # every input untouched
    _check_whole(output)


def _check_whole(output: Path) -> None:
    """The output is a whole file of its kind, with finite numbers and nothing read from outside."""
    from lxml import etree

    import toonvec

    data = output.read_bytes()
    assert b"root:" not in data and not re.search(rb"\b(nan|inf|infinity)\b", data, re.IGNORECASE)
    if output.suffix == ".svg":
        ids = [e.get("id") for e in etree.fromstring(data).iter() if e.get("id")]
        assert len(ids) == len(set(ids)), ids
    elif output.name == "me.json":
        assert toonvec.load_model(output).points
    else:
        assert json.loads(data)["layers"]


def test_a_100_megapixel_photo_is_refused_from_its_header(inputs: Inputs, tmp_path: Path) -> None:
    """OpenCV reads its pixel bound once, as it loads: set any later, the picture was decoded
    (300 MB, 6.7 s) and searched for a face. The refusal must not decode it."""
    photo = _write(tmp_path, "p.png", _flat_png(10_000, 10_000))
    # Measured by a small parent: a child starts with the peak of the process it was forked from
    # (Linux keeps ru_maxrss across fork and exec), and pytest's own is unrelated.
    parent = ("import resource, subprocess, sys\n"
              "done = subprocess.run(sys.argv[1:], capture_output=True)\n"
              "sys.stderr.buffer.write(done.stderr)\n"
              "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)\n"
              "sys.exit(done.returncode)\n")
    started = time.monotonic()
    done = subprocess.run([sys.executable, "-c", parent, sys.executable, "-m", "toonvec", "model", str(photo), "-o",
                           str(tmp_path / "me.json")], capture_output=True, timeout=120, check=False)
    elapsed = time.monotonic() - started
    assert done.returncode == CLIP and b"megapixels" in done.stderr, done.stderr
    peak = int(done.stdout)  # kB
    print(f"refused in {elapsed:.2f} s, peak {peak / 1024:.0f} MB")  # the picture alone is 300 MB decoded
    assert peak < PEAK_KB, peak
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.png"]
