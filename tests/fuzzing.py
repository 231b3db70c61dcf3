"""What the loader property tests share: arbitrary JSON, and a valid document with one part changed."""

from __future__ import annotations

import copy
from collections.abc import Iterator, Sequence
from typing import Any

from hypothesis import strategies as st


def json_values(*specials: str) -> st.SearchStrategy[Any]:
    """Any JSON value (no NaN: the text parser refuses it first), with some strings that matter."""
    scalars = st.one_of(
        st.none(),
        st.booleans(),
        st.integers(min_value=-(10**12), max_value=10**12),
        st.floats(allow_nan=False, allow_infinity=False),
        st.text(max_size=12),
        st.sampled_from(["", "<svg/>", "a&b", "NaN", "1e999", *specials]),
    )
    return st.recursive(
        scalars,
        lambda inner: st.one_of(st.lists(inner, max_size=4), st.dictionaries(st.text(max_size=6), inner, max_size=4)),
        max_leaves=12,
    )


def paths(data: Any, prefix: tuple = ()) -> Iterator[tuple]:
    """Every place in a JSON document, as the keys and indices that lead to it."""
    yield prefix
    if isinstance(data, dict):
        for k, v in data.items():
            yield from paths(v, prefix + (k,))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            yield from paths(v, prefix + (i,))


def changed(document: Any, path: Sequence, value: Any, remove: bool) -> Any:
    """A copy of ``document`` with the part at ``path`` removed or replaced by ``value``."""
    if not path:
        return value
    out = copy.deepcopy(document)
    parent = out
    for key in path[:-1]:
        parent = parent[key]
    if remove:
        del parent[path[-1]]
    else:
        parent[path[-1]] = value
    return out
