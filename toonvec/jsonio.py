"""Reading untrusted JSON safely, and validating it against the project's schemas.

Face models and track files come from strangers: the reader bounds the size,
refuses NaN and Infinity (which ``json`` accepts by default), survives deep
nesting, and reports the first schema violation as the field it is about.
"""

from __future__ import annotations

import json
import os
import stat
from collections.abc import Callable
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

from .errors import ToonvecError
from .quickschema import Unsupported, compile_schema


def _refuse_constant(name: str) -> Any:
    raise ValueError(f"{name} is not a number JSON allows")


def parse_json(text: str | bytes, *, source: str, error: type[ToonvecError],
               object_hook: Callable[[dict[str, Any]], Any] | None = None) -> Any:
    """Parse JSON text, raising ``error`` (naming ``source``) for anything malformed;
    ``object_hook`` (as for :func:`json.loads`) may replace each object as it is parsed."""
    try:
        if isinstance(text, bytes):  # decoded as json.loads does, so the bytes can go before parsing
            text = text.decode(json.detect_encoding(text), "surrogatepass")
        return json.loads(text, parse_constant=_refuse_constant, object_hook=object_hook)
    except RecursionError:
        raise error("nested too deeply to be a valid file", path=source) from None
    except UnicodeDecodeError as exc:
        raise error(f"not UTF-8 text ({exc.reason})", path=source) from None
    except ValueError as exc:  # JSONDecodeError is a ValueError
        raise error(f"not valid JSON: {exc}", path=source) from None


def read_json(path: str | Path, *, max_bytes: int, error: type[ToonvecError], what: str) -> Any:
    """Read and parse a JSON file of at most ``max_bytes``."""
    return parse_json(read_bounded(path, max_bytes=max_bytes, error=error, what=what), source=str(path), error=error)


def read_bounded(path: str | Path, *, max_bytes: int, error: type[ToonvecError], what: str) -> bytes:
    """The bytes of a regular file of at most ``max_bytes`` (``what`` names it in the errors)."""
    p = Path(path)
    try:
        # Opened without blocking and checked on the descriptor: a FIFO swapped in after a check
        # by name would block forever, /dev/zero would never end.
        fd = os.open(p, os.O_RDONLY | os.O_NONBLOCK)
        with os.fdopen(fd, "rb") as fh:
            info = os.fstat(fh.fileno())
            if stat.S_ISDIR(info.st_mode):
                raise error(f"is a directory, not a {what}", path=p)
            if not stat.S_ISREG(info.st_mode):
                raise error(f"is not a regular file, so not a {what}", path=p)
            if info.st_size > max_bytes:
                raise error(f"is {info.st_size} bytes; a {what} is at most {max_bytes}", path=p)
            data = fh.read(max_bytes + 1)
        if len(data) > max_bytes:
            raise error(f"grew past {max_bytes} bytes while it was read; a {what} is at most that", path=p)
    except FileNotFoundError:
        raise error(f"no such {what}", path=p) from None
    except PermissionError:
        raise error("permission denied", path=p) from None
    except OSError as exc:
        raise error(f"cannot read: {exc.strerror or exc}", path=p) from None
    return data


@lru_cache(maxsize=None)
def load_schema(name: str) -> dict[str, Any]:
    """A schema shipped in ``toonvec/schemas`` (also the repo's ``schemas/``)."""
    text = resources.files("toonvec").joinpath(f"schemas/{name}").read_text(encoding="utf-8")
    return json.loads(text)


def check(schema: Any) -> Callable[[Any], bool]:
    """Whether a value satisfies ``schema``: compiled (:mod:`toonvec.quickschema`, 40 us a track
    frame where jsonschema takes 3 ms), or jsonschema's answer if the schema uses more than it
    compiles."""
    try:
        return compile_schema(schema)
    except Unsupported:
        import jsonschema

        return jsonschema.Draft202012Validator(schema).is_valid


@lru_cache(maxsize=None)
def _checks(name: str) -> Callable[[Any], bool]:
    return check(load_schema(name))


def validate(data: Any, schema_name: str, *, source: str, error: type[ToonvecError]) -> None:
    """Raise ``error`` naming the file and the field of the most relevant violation.

    A valid document (nearly all of them) is passed by the compiled check alone: jsonschema,
    a tenth of a second to import, is imported only to explain a refusal."""
    if _checks(schema_name)(data):
        return
    import jsonschema

    validator = jsonschema.Draft202012Validator(load_schema(schema_name))
    problem = jsonschema.exceptions.best_match(validator.iter_errors(data))
    if problem is not None:
        field = "/".join(str(p) for p in problem.absolute_path) or "(top level)"
        message = problem.message
        if len(message) > 200:
            message = message[:200] + "..."
        raise error(f"field {field}: {message}", path=source)
