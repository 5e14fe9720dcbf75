"""Strict JSON (RFC 8259) for every file and stream scara-pin writes.

Python's :func:`json.dumps` writes ``NaN``, ``Infinity`` and ``-Infinity`` by default, which
browsers' ``JSON.parse``, jq and most languages reject. Data meant for JSON holds ``None``
(→ ``null``) where a number does not exist, with the reason in a field beside it;
:func:`dumps` refuses anything else, naming where the offending value sits.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from typing import Any, TypeVar

from .exceptions import InvalidInputError

_T = TypeVar("_T")

#: A parsed strict-JSON value: objects, arrays, strings, numbers, booleans and null.
JSONValue = dict[str, "JSONValue"] | list["JSONValue"] | str | int | float | bool | None


def _find_non_finite(obj: object, path: str) -> tuple[str, float] | None:
    """(path, value) of the first non-finite float in nested dicts, lists and tuples."""
    if isinstance(obj, float):
        return None if math.isfinite(obj) else (path, obj)
    if isinstance(obj, Mapping):
        for key, value in obj.items():
            found = _find_non_finite(value, f"{path}[{key!r}]")
            if found:
                return found
    elif isinstance(obj, (list, tuple)):
        for i, value in enumerate(obj):
            found = _find_non_finite(value, f"{path}[{i}]")
            if found:
                return found
    return None


def check(obj: _T, name: str = "data") -> _T:
    """Return ``obj`` unchanged, or raise if a NaN or infinite number sits in it.

    Args:
        obj: plain data: nested dicts, lists and tuples of str, int, float, bool and None.
        name: what ``obj`` is, the root of the path in the error (e.g. ``"results.json"``).

    Returns:
        ``obj`` itself, so that a function can ``return check(data, "name")``.

    Raises:
        InvalidInputError: ``argument`` is the value's path, e.g. ``data['runs'][3]['rho']``.
    """
    found = _find_non_finite(obj, name)
    if found:
        path, value = found
        raise InvalidInputError(path, value, "a finite number, or None with the reason beside it (strict JSON)")
    return obj


def dumps(obj: object, *, name: str = "data", **kwargs: Any) -> str:
    """``json.dumps(obj, allow_nan=False, **kwargs)``, with an error that says where.

    Args:
        obj: plain data (dicts, lists, str, int, float, bool, None); numpy scalars are not
            plain data (convert them with ``float``/``int`` or ``.tolist()``).
        name: what ``obj`` is, for the error message (e.g. ``"results.json"``).
        kwargs: passed to :func:`json.dumps` (``indent``, ``sort_keys``, …).

    Raises:
        InvalidInputError: a NaN or infinite number (``argument`` is its path, e.g.
            ``data['runs'][3]['settling_time']``), or a value JSON cannot hold.
    """
    check(obj, name)
    try:
        return json.dumps(obj, allow_nan=False, **kwargs)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(name, obj, "plain data strict JSON can hold", str(exc)) from None


def _refuse_constant(token: str) -> float:
    raise ValueError(f"not strict JSON: {token}")


def loads(text: str) -> JSONValue:
    """Parse strict JSON: ``NaN``, ``Infinity`` and ``-Infinity`` raise :class:`ValueError`.

    That is what a browser's ``JSON.parse`` does.

    Args:
        text: a JSON document.

    Returns:
        The parsed value (dicts, lists, str, int, float, bool, None).

    Raises:
        ValueError: ``text`` is not JSON, or holds a non-finite constant.
    """
    return json.loads(text, parse_constant=_refuse_constant)
