"""``toonvec export --model face.svg`` (#11): every format from an artist's rig, on the command line."""

from __future__ import annotations

import gzip
import json
import subprocess
import sys
from pathlib import Path

import pytest

from toonvec.tracker import save_track

RIGS = Path(__file__).resolve().parent.parent / "samples" / "rigs"
OUTPUTS = {"lottie": "out.json", "svg": "out.svg", "tgs": "out.tgs", "svg-frames": "svg", "png-frames": "png",
           "mp4": "out.mp4"}


@pytest.fixture(scope="module")
def track_file(obama_track, tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("rig-cli") / "obama.track.json"
    save_track(obama_track, path)
    return path


@pytest.mark.parametrize("fmt", sorted(OUTPUTS))
def test_every_format_exports_from_an_svg_model(track_file: Path, tmp_path: Path, fmt: str) -> None:
    out = tmp_path / OUTPUTS[fmt]
    model = tmp_path / "face.svg"  # the Character Animator face and a shape in no part
    model.write_text((RIGS / "animator-face.svg").read_text().replace(
        "</svg>", '<circle id="Mole" cx="300" cy="330" r="3" fill="#6b3e1f"/></svg>'))
    extra = ["--end", "1.5"] if fmt == "tgs" else ["--no-audio"] if fmt == "mp4" else []
    result = subprocess.run([sys.executable, "-m", "toonvec", "export", str(track_file), "--model",
                             str(model), "--format", fmt, "-o", str(out), *extra],
                            capture_output=True, text=True, timeout=300, check=False)
    assert result.returncode == 0, result.stderr
    assert "Mole belongs to no face part and stays put" in result.stderr  # the rig's warning reaches the user
    assert out.exists()
    if fmt == "lottie":
        doc = json.loads(out.read_text())
        names = {g["nm"] for g in doc["layers"][0]["shapes"]}
        assert {"left-eye", "right-eye", "mouth", "face", "art"} <= names
    if fmt in ("lottie", "tgs"):  # the blink layer is shown and hidden by a keyframed opacity
        data = out.read_bytes()
        doc = json.loads(gzip.decompress(data) if fmt == "tgs" else data)
        groups = {g["nm"]: g for part in doc["layers"][0]["shapes"] for g in part["it"] if g["ty"] == "gr"}
        assert groups["Left_Blink"]["it"][-1]["o"]["a"] == 1 and groups["Left_Eyeball"]["it"][-1]["o"]["a"] == 1
    if fmt == "svg-frames":
        frames = sorted(out.glob("frame_*.svg"))
        assert len(frames) == 60 and b'id="Left_Blink"' in frames[24].read_bytes()


def test_the_svg_model_is_an_input_that_force_never_replaces(tmp_path: Path, track_file: Path) -> None:
    model = tmp_path / "face.svg"
    model.write_bytes((RIGS / "animator-face.svg").read_bytes())
    before = model.read_bytes()
    result = subprocess.run([sys.executable, "-m", "toonvec", "export", str(track_file), "--model", str(model),
                             "--format", "svg", "-o", str(model), "--force"], capture_output=True, text=True, timeout=120,
                            check=False)
    assert result.returncode != 0 and len(result.stderr.strip().splitlines()) == 1
    assert model.read_bytes() == before
