"""Track files: round trip, schema, and refusal of malformed or hostile files."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import jsonschema
import pytest

from toonvec.clip import ClipInfo
from toonvec.errors import ExportError, TrackError
from toonvec.tracker import Observation, Track, load_track, save_track, trackfile
from toonvec.tracker.names import POINT_NAMES
from toonvec.tracker.smoothing import Smoothing


def _track(frames: int = 4) -> Track:
    observations = []
    for i in range(frames):
        if i == 0:
            observations.append(Observation.missing(0, 0.0))
            continue
        points = {name: (100.0 + k + i * 0.5, 200.0 - k * 0.25) for k, name in enumerate(POINT_NAMES)}
        landmarks = tuple((300.0 + k, 400.0 + (k % 7)) for k in range(68))
        observations.append(Observation(i, i / 30, True, points, landmarks, 4.5 - i, -2.25, 1.125, 0.875))
    info = ClipInfo("talk.mp4", 640, 480, 30.0, frames)
    return Track(info, tuple(observations), Smoothing().as_mapping(), ("a note",))


def _write(path: Path, document: Any) -> Path:
    path.write_text(json.dumps(document))
    return path


def _document(tmp_path: Path) -> dict[str, Any]:
    save_track(_track(), tmp_path / "ok.track.json")
    return json.loads((tmp_path / "ok.track.json").read_text())


def test_round_trip(tmp_path: Path) -> None:
    track = _track()
    path = tmp_path / "t.track.json"
    save_track(track, path)
    assert load_track(path) == track
    assert [p.name for p in tmp_path.iterdir()] == ["t.track.json"]  # no temporary left behind


def test_written_file_matches_the_repo_schema(tmp_path: Path, repo_root: Path) -> None:
    schema = json.loads((repo_root / "schemas" / "track.schema.json").read_text())
    jsonschema.Draft202012Validator.check_schema(schema)
    jsonschema.validate(_document(tmp_path), schema)
    packaged = repo_root / "toonvec" / "schemas" / "track.schema.json"
    assert packaged.resolve() == (repo_root / "schemas" / "track.schema.json").resolve()


def test_real_track_round_trips(tmp_path: Path, obama_clip: Path) -> None:
    from toonvec.tracker import track_clip

    track = track_clip(obama_clip, start=1.5, end=1.8)
    save_track(track, tmp_path / "o.json")
    loaded = load_track(tmp_path / "o.json")
    assert loaded.clip == track.clip and len(loaded.frames) == len(track.frames)
    for a, b in zip(track.frames, loaded.frames):
        assert a.found == b.found and a.index == b.index
        assert max(abs(a.points[n][0] - b.points[n][0]) for n in POINT_NAMES) < 1e-3


def _mutated(tmp_path: Path, change) -> Path:
    document = _document(tmp_path)
    change(document)
    return _write(tmp_path / "bad.json", document)


@pytest.mark.parametrize("change, field", [
    (lambda d: d["frames"][1].__setitem__("yaw", "left"), "frames/1/yaw"),
    (lambda d: d["frames"][2]["points"].pop("3.1"), "frames/2/points"),
    (lambda d: d["frames"][1]["landmarks"].append([1.0, 2.0]), "frames/1/landmarks"),
    (lambda d: d["frames"][0].__setitem__("points", {}), "frames/0"),
    (lambda d: d["frames"][3].__setitem__("confidence", 1.5), "frames/3/confidence"),
    (lambda d: d["clip"].__setitem__("width", 0), "clip/width"),
    (lambda d: d.__setitem__("version", 99), "version"),
    (lambda d: d["smoothing"].__setitem__("eyes.speed", 1.0), "smoothing"),
    (lambda d: d.__setitem__("warnings", ["x"] * 101), "warnings"),
    (lambda d: d["frames"][2]["points"]["8.3"].__setitem__(0, 1e300), "frames/2/points/8.3/0"),
])
def test_schema_violations_name_the_field(tmp_path: Path, change, field: str) -> None:
    path = _mutated(tmp_path, change)
    with pytest.raises(TrackError) as info:
        load_track(path)
    assert info.value.path == str(path)
    assert f"field {field}" in str(info.value)


def test_frames_must_be_in_order(tmp_path: Path) -> None:
    path = _mutated(tmp_path, lambda d: d["frames"][2].__setitem__("index", 1))
    with pytest.raises(TrackError, match="frames/2/index"):
        load_track(path)


@pytest.mark.parametrize("literal", ["NaN", "Infinity", "-Infinity", "1e999"])
def test_non_finite_numbers_refused(tmp_path: Path, literal: str) -> None:
    text = json.dumps(_document(tmp_path)).replace('"yaw": 3.5', f'"yaw": {literal}', 1)
    assert literal in text
    path = tmp_path / "nan.json"
    path.write_text(text)
    with pytest.raises(TrackError) as info:
        load_track(path)
    assert info.value.path == str(path)


def test_deep_nesting_refused(tmp_path: Path) -> None:
    path = tmp_path / "deep.json"
    path.write_text("[" * 200_000 + "]" * 200_000)
    with pytest.raises(TrackError, match="nested"):
        load_track(path)


def test_size_bound(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    save_track(_track(), tmp_path / "t.json")
    monkeypatch.setattr(trackfile, "MAX_TRACK_BYTES", 1000)
    with pytest.raises(TrackError, match="at most 1000"):
        load_track(tmp_path / "t.json")


@pytest.mark.parametrize("content", [None, "", "not json at all", "[1, 2, 3]", '{"format": "toonvec-track"}'])
def test_malformed_files(tmp_path: Path, content: str | None) -> None:
    path = tmp_path / "x.json"
    if content is not None:
        path.write_text(content)
    with pytest.raises(TrackError) as info:
        load_track(path)
    assert info.value.path == str(path)


def test_directory_is_track_error(tmp_path: Path) -> None:
    with pytest.raises(TrackError, match="directory"):
        load_track(tmp_path)


def test_failed_save_leaves_the_old_file(tmp_path: Path) -> None:
    path = tmp_path / "t.json"
    save_track(_track(), path)
    before = path.read_bytes()
    broken = _track()
    frames = list(broken.frames)
    frames[1] = Observation(1, 1 / 30, True, frames[1].points, frames[1].landmarks, math.nan, 0.0, 0.0, 0.5)
    with pytest.raises(TrackError):
        save_track(Track(broken.clip, tuple(frames), broken.smoothing), path)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.json"]
    with pytest.raises(ExportError):
        save_track(_track(), tmp_path / "no" / "such" / "dir.json")
