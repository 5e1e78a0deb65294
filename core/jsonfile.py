"""Reading a JSON file a user hands stx (limits, a CAN config, a trajectory).

:func:`read_json` turns every way such a file can fail to load into an
:class:`~stx.core.errors.InputError` naming the file: bytes that are not
UTF-8, a syntax error (with its line), nesting deeper than Python's parser
recurses, or a number it refuses to convert. A UTF-8 byte order mark is
accepted, as the CSV readers accept it. :func:`kind` and :func:`describe`
word a decoded value for the one-line messages of the callers.
"""

from __future__ import annotations

import json
from pathlib import Path

from .errors import InputError

_KINDS = ((bool, "a boolean"), (dict, "an object"), (list, "an array"), (str, "a string"),
          ((int, float), "a number"))


def read_json(path):
    """The decoded JSON document in the file at ``path`` (any JSON value)."""
    path = Path(path)
    try:
        text = path.read_bytes().decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputError(f"not a text file ({exc.reason} at byte {exc.start})",
                         source=path) from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(f"not valid JSON: {exc.msg} (column {exc.colno})", source=path,
                         line=exc.lineno) from None
    except RecursionError:
        raise InputError("JSON nested too deeply to read", source=path) from None
    except ValueError as exc:  # an integer beyond Python's int/str conversion limit
        raise InputError(f"not JSON stx can read: {' '.join(str(exc).split())}",
                         source=path) from None


def kind(value) -> str:
    """``value``'s JSON type in words: "an object", "an array", "null", ..."""
    if value is None:
        return "null"
    return next((name for types, name in _KINDS if isinstance(value, types)), type(value).__name__)


def describe(value, width: int = 40) -> str:
    """``repr(value)`` cut to about ``width`` characters, for an error message."""
    try:
        text = repr(value)
    except (RecursionError, ValueError):  # deep nesting, an int of thousands of digits
        return kind(value)
    return text if len(text) <= width else text[:width] + "..."
