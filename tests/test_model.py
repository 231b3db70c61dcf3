"""Face models: built-ins validate; every class of bad file is a ModelError naming file and field."""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema
import pytest

from toonvec.errors import ModelError
from toonvec.jsonio import load_schema
from toonvec.model import (
    POINT_NAMES,
    builtin_names,
    dump_model,
    load_model,
    model_to_dict,
)


def test_builtins_are_listed_and_validate_against_the_schema(repo_root: Path) -> None:
    assert set(builtin_names()) == {"male", "female", "child"}
    schema = json.loads((repo_root / "schemas" / "face-model.schema.json").read_text())
    for name in builtin_names():
        raw = json.loads((repo_root / "toonvec" / "model" / "builtin" / f"{name}.json").read_text())
        jsonschema.Draft202012Validator(schema).validate(raw)
        model = load_model(name)
        assert len(model.points) == 72 == len(POINT_NAMES)
        assert set(model.points) == set(POINT_NAMES)


def test_schema_names_exactly_the_72_points() -> None:
    schema = load_schema("face-model.schema.json")
    assert schema["properties"]["points"]["required"] == list(POINT_NAMES)
    assert len([n for n in POINT_NAMES if n.startswith("hair.")]) == 23


def test_builtins_differ_clearly() -> None:
    male, female = load_model("male"), load_model("female")
    assert male.style["hair"].fill != female.style["hair"].fill
    assert male.style["lips"].fill != female.style["lips"].fill
    assert male.parameters.eye_height != female.parameters.eye_height
    hair_gap = max(abs(male.points[n][1] - female.points[n][1]) for n in POINT_NAMES if n.startswith("hair."))
    assert hair_gap > 50  # one has short hair, the other long


def test_a_model_round_trips_through_its_file(tmp_path: Path) -> None:
    path = tmp_path / "mine.json"
    path.write_text(dump_model(load_model("female")))
    again = load_model(str(path))
    assert again == load_model("female")


def _write(tmp_path: Path, data: object, name: str = "bad.json") -> Path:
    path = tmp_path / name
    path.write_text(data if isinstance(data, str) else json.dumps(data))
    return path


def _good() -> dict:
    return model_to_dict(load_model("male"))


def _without_point(d: dict) -> dict:
    del d["points"]["3.5"]
    return d


def _nan_text(tmp_path: Path) -> Path:
    text = dump_model(load_model("male")).replace('"eye_height": 22.0', '"eye_height": NaN')
    assert "NaN" in text
    return _write(tmp_path, text)


BAD_MODELS = {
    "missing point": (lambda d: _without_point(d), "points"),
    "wrong type": (lambda d: d["parameters"].update(eye_height="tall") or d, "parameters/eye_height"),
    "unknown field": (lambda d: d.update(extra=1) or d, "extra"),
    "unknown point": (lambda d: d["points"].update({"99.9": [1, 2]}) or d, "99.9"),
    "colour that is not a colour": (lambda d: d["style"]["hair"].update(fill="red; stroke:url(x)") or d, "style/hair/fill"),
    "point far outside the canvas": (lambda d: d["points"].update({"2.1": [256, 90000]}) or d, "points/2.1"),
    "markup in the name": (lambda d: d.update(name='<script>alert(1)</script>') or d, "name"),
    "markup in the description": (lambda d: d.update(description='"/><g onload="x') or d, "description"),
    "point with three numbers": (lambda d: d["points"].update({"3.1": [1, 2, 3]}) or d, "points/3.1"),
}


@pytest.mark.parametrize("case", sorted(BAD_MODELS))
def test_bad_model_files_name_the_file_and_field(tmp_path: Path, case: str) -> None:
    mutate, field = BAD_MODELS[case]
    path = _write(tmp_path, mutate(_good()))
    with pytest.raises(ModelError) as err:
        load_model(str(path))
    message = str(err.value)
    assert str(path) in message and field in message, message


def test_nan_is_refused(tmp_path: Path) -> None:
    with pytest.raises(ModelError, match="not valid JSON.*NaN"):
        load_model(str(_nan_text(tmp_path)))


@pytest.mark.parametrize(
    ("content", "expected"),
    [("", "not valid JSON"), ("{", "not valid JSON"), ("[" * 100_000, "nested too deeply|not valid JSON"), ("[]", "field")],
)
def test_malformed_files(tmp_path: Path, content: str, expected: str) -> None:
    with pytest.raises(ModelError, match=expected):
        load_model(str(_write(tmp_path, content)))


def test_missing_huge_and_unknown(tmp_path: Path) -> None:
    with pytest.raises(ModelError, match="no such"):
        load_model(str(tmp_path / "absent.json"))
    with pytest.raises(ModelError, match="built-in"):
        load_model("martian")
    big = tmp_path / "big.json"
    big.write_text(" " * 2_000_000)
    with pytest.raises(ModelError, match="at most"):
        load_model(str(big))
    with pytest.raises(ModelError, match="directory"):
        load_model(str(tmp_path))
