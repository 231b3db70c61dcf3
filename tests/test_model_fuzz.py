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


@settings(max_examples=500, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(ALL_PATHS), JSON, st.booleans())
def test_the_compiled_model_check_answers_as_jsonschema(path, value, remove) -> None:
    """Valid models pass on the compiled check alone (jsonschema is not imported for them), so it
    must give jsonschema's answer on every model, valid or not: patterns, oneOf, exclusive bounds."""
    import jsonschema

    from toonvec.jsonio import load_schema
    from toonvec.quickschema import compile_schema

    schema = load_schema("face-model.schema.json")
    document = changed(GOOD, path, value, remove)
    assert compile_schema(schema)(document) == jsonschema.Draft202012Validator(schema).is_valid(document)


def test_the_compiled_check_knows_patterns_and_exclusive_bounds() -> None:
    from toonvec.quickschema import compile_schema

    colour = compile_schema({"type": "string", "pattern": "^#[0-9a-f]{6}(?!\\n)$"})
    assert colour("#00ff00") and not colour("#00ff00\n") and not colour("00ff00") and not colour(7)
    assert compile_schema({"pattern": "b"})("abc") and compile_schema({"pattern": "b"})(3)  # searched, strings only
    positive = compile_schema({"type": "number", "exclusiveMinimum": 0, "exclusiveMaximum": 2})
    assert positive(1) and not positive(0) and not positive(2)
    one = compile_schema({"oneOf": [{"type": "integer"}, {"minimum": 5}]})
    assert one(3) and one(5.5) and not one(7) and one("x")  # a string is no integer, and passes minimum
