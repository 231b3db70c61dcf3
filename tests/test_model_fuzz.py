"""Property tests: any JSON either loads as a valid face model or raises ModelError, nothing else."""

from __future__ import annotations

import json
import math

from fuzzing import changed, json_values, paths
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from toonvec.draw import draw_face
from toonvec.errors import ModelError
from toonvec.formats.svg import drawing_to_svg
from toonvec.jsonio import parse_json
from toonvec.model import FaceModel, load_model, model_from_dict, model_to_dict

GOOD = model_to_dict(load_model("male"))

JSON = json_values("#ffffff", "#12345g", "hair.1", "3.5")
ALL_PATHS = list(paths(GOOD))


def _check(data) -> None:
    try:
        model = model_from_dict(data, source="fuzz.json")
    except ModelError as exc:
        assert "fuzz.json" in str(exc)
        return
    assert isinstance(model, FaceModel)
    assert all(math.isfinite(v) for p in model.points.values() for v in p)
    drawing_to_svg(draw_face(model))  # a model that loads also draws


@settings(max_examples=800, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(JSON)
def test_arbitrary_json_is_a_model_or_a_model_error(data) -> None:
    _check(data)


@settings(max_examples=1500, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(ALL_PATHS), JSON, st.booleans())
def test_a_valid_model_with_one_part_replaced_or_removed(path, value, remove) -> None:
    _check(changed(GOOD, path, value, remove))


@settings(max_examples=400, deadline=None)
@given(st.text(max_size=64) | st.binary(max_size=64).map(lambda b: b.decode("latin-1")))
def test_arbitrary_text_parses_or_raises_model_error(text) -> None:
    try:
        data = parse_json(text, source="fuzz.json", error=ModelError)
    except ModelError:
        return
    _check(data)


def test_nan_and_infinity_are_refused_in_text() -> None:
    for token in ("NaN", "Infinity", "-Infinity"):
        text = json.dumps(GOOD).replace('"eye_height": 22.0', f'"eye_height": {token}')
        try:
            parse_json(text, source="x.json", error=ModelError)
        except ModelError as exc:
            assert "x.json" in str(exc)
        else:
            raise AssertionError(f"{token} was accepted")
