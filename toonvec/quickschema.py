"""A JSON schema compiled into one plain Python predicate, for checking many values fast.

jsonschema walks its validator machinery for every value: 2.9 ms for one track-file frame
(105 points), 100 s for the 36,000 frames of one run. The predicate compiled here gives
the same answer (valid or not) for the keywords the project's schemas use, at a fraction of
the cost, for values as :mod:`json` parses them (dict, list, str, int, float, bool, None);
jsonschema stays the authority that explains a refusal. A schema using any keyword
not written here is not compiled (:class:`Unsupported`), so the predicate never guesses.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping
from typing import Any

Check = Callable[[Any], bool]
#: The types ``json`` parses numbers into (``type(v) in``: a bool is not a number).
_NUMBERS = frozenset({int, float})

#: Keywords that only annotate: they never make a value invalid (``format`` asserts nothing in
#: draft 2020-12 unless a format checker is asked for, and toonvec asks for none).
ANNOTATIONS = frozenset({"description", "title", "$comment", "$schema", "$id", "default", "examples", "format"})


class Unsupported(ValueError):
    """The schema uses a keyword (or a form of one) the compiler does not write."""


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


TYPES: Mapping[str, Check] = {
    "object": lambda v: isinstance(v, dict),
    "array": lambda v: isinstance(v, list),
    "string": lambda v: isinstance(v, str),
    "boolean": lambda v: isinstance(v, bool),
    "null": lambda v: v is None,
    "number": _is_number,
    # JSON Schema counts 2.0 as an integer, as jsonschema does.
    "integer": lambda v: (isinstance(v, int) and not isinstance(v, bool)) or (isinstance(v, float) and v.is_integer()),
}


def _scalar_equal(a: Any, b: Any) -> bool:
    """JSON equality of scalars: true is not 1, 1 is 1.0."""
    if isinstance(a, bool) or isinstance(b, bool):
        return isinstance(a, bool) and isinstance(b, bool) and a == b
    if _is_number(a) and _is_number(b):
        return a == b
    return type(a) is type(b) and a == b


def _constant(value: Any) -> Any:
    if isinstance(value, (dict, list)):
        raise Unsupported("a const or enum of objects or arrays")
    return value


def compile_schema(schema: Any) -> Check:
    """The predicate of ``schema`` (a dict or a boolean schema); raises :class:`Unsupported`."""
    if schema is True:
        return lambda v: True
    if schema is False:
        return lambda v: False
    if not isinstance(schema, dict):
        raise Unsupported(f"a schema that is a {type(schema).__name__}")
    keys = set(schema) - ANNOTATIONS
    unknown = keys - set(_KEYWORDS)
    if unknown:
        raise Unsupported(f"keywords {sorted(unknown)}")
    fused = _fused(schema, keys)
    if fused is not None:
        return fused
    checks = [c for c in (_KEYWORDS[key](schema[key], schema) for key in keys) if c is not None]
    if len(checks) == 1:
        return checks[0]
    return lambda v: all(c(v) for c in checks)


def _fused(schema: dict, keys: set[str]) -> Check | None:
    """One closure for the two shapes most values have (a bounded number, an array of a bounded
    length), which is most of the time saved: a track frame is 105 arrays of two numbers."""
    kind = schema.get("type")
    if kind == "number" and keys <= {"type", "minimum", "maximum"}:
        low, high = schema.get("minimum", -math.inf), schema.get("maximum", math.inf)
        return lambda v: type(v) in _NUMBERS and low <= v <= high
    if kind == "array" and keys <= {"type", "items", "minItems", "maxItems"}:
        item = compile_schema(schema.get("items", True))
        shortest, longest = schema.get("minItems", 0), schema.get("maxItems", math.inf)
        return lambda v: type(v) is list and shortest <= len(v) <= longest and all(map(item, v))
    return None


def _type(names: Any, _: dict) -> Check:
    kinds = [TYPES[n] for n in ([names] if isinstance(names, str) else names)]
    return kinds[0] if len(kinds) == 1 else lambda v: any(k(v) for k in kinds)


def _bound(test: Callable[[Any, Any], bool]) -> Callable[[Any, dict], Check]:
    return lambda limit, _: (lambda v: not _is_number(v) or test(v, limit))


def _length(of: type, test: Callable[[int, int], bool]) -> Callable[[Any, dict], Check]:
    return lambda limit, _: (lambda v: not isinstance(v, of) or test(len(v), limit))


def _pattern(expression: Any, _: dict) -> Check:
    """A string matching the regular expression anywhere, searched as jsonschema searches (``re``)."""
    if not isinstance(expression, str):
        raise Unsupported("a pattern that is not a string")
    search = re.compile(expression).search
    return lambda v: not isinstance(v, str) or search(v) is not None


def _const(value: Any, _: dict) -> Check:
    c = _constant(value)
    return lambda v: _scalar_equal(v, c)


def _enum(values: Any, _: dict) -> Check:
    options = [_constant(x) for x in values]
    return lambda v: any(_scalar_equal(v, o) for o in options)


def _items(schema: Any, _: dict) -> Check:
    item = compile_schema(schema)
    return lambda v: not isinstance(v, list) or all(item(x) for x in v)


def _required(names: Any, _: dict) -> Check:
    return lambda v: not isinstance(v, dict) or all(n in v for n in names)


def _properties(props: Any, _: dict) -> Check:
    compiled = {name: compile_schema(s) for name, s in props.items()}
    return lambda v: not isinstance(v, dict) or all(compiled[k](x) for k, x in v.items() if k in compiled)


def _additional(schema: Any, parent: dict) -> Check:
    known = set(parent.get("properties", {}))
    extra = compile_schema(schema)
    return lambda v: not isinstance(v, dict) or all(extra(x) for k, x in v.items() if k not in known)


def _names(schema: Any, _: dict) -> Check:
    name = compile_schema(schema)
    return lambda v: not isinstance(v, dict) or all(name(k) for k in v)


def _if(schema: Any, parent: dict) -> Check:
    test, then, otherwise = (compile_schema(s) for s in (schema, parent.get("then", True), parent.get("else", True)))
    return lambda v: then(v) if test(v) else otherwise(v)


def _one_of(schemas: Any, _: dict) -> Check:
    options = [compile_schema(s) for s in schemas]
    return lambda v: sum(1 for option in options if option(v)) == 1


def _ignored(_: Any, __: dict) -> None:
    """``then`` and ``else`` mean nothing without ``if``, which reads them."""
    return None


_KEYWORDS: Mapping[str, Callable[[Any, dict], Check | None]] = {
    "type": _type,
    "minimum": _bound(lambda v, m: v >= m),
    "maximum": _bound(lambda v, m: v <= m),
    "exclusiveMinimum": _bound(lambda v, m: v > m),
    "exclusiveMaximum": _bound(lambda v, m: v < m),
    "minItems": _length(list, lambda n, m: n >= m),
    "maxItems": _length(list, lambda n, m: n <= m),
    "minLength": _length(str, lambda n, m: n >= m),
    "maxLength": _length(str, lambda n, m: n <= m),
    "pattern": _pattern,
    "const": _const,
    "enum": _enum,
    "items": _items,
    "required": _required,
    "properties": _properties,
    "additionalProperties": _additional,
    "propertyNames": _names,
    "if": _if,
    "oneOf": _one_of,
    "then": _ignored,
    "else": _ignored,
}
