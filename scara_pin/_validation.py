"""Checks shared by every public entry point: shapes, finiteness, positivity.

These run once per public call, so they are on the hot path of anything that calls a public
function in a loop. :func:`as_array` therefore has a fast path for the common case, a float64
``numpy.ndarray`` of the right shape: its entries are finite exactly when their sum is (a NaN or
an infinity makes the sum NaN or infinite), so one sum replaces ``np.all(np.isfinite(...))``.
The sum of finite entries can still overflow to ±inf (two entries of 1e308); then the full check
decides, so a finite huge value is never mistaken for an infinite one. The fast path returns the
array itself, as :func:`numpy.asarray` does; anything else (lists, other dtypes, subclasses,
wrong shapes, non-finite entries) takes the full path, whose errors name the argument.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping, Sequence

import numpy as np

from .exceptions import InvalidInputError, NonFiniteError, NonFiniteResultError, ShapeError


def as_array(name: str, value: object, shape: tuple[int | None, ...]) -> np.ndarray:
    """Convert ``value`` to a finite float array of the given shape, or raise.

    Args:
        name: argument name, used in the error message.
        value: anything :func:`numpy.asarray` accepts.
        shape: expected shape; ``None`` in a position accepts any length there.

    Raises:
        InvalidInputError: not real numbers (complex, text, ragged, an integer beyond float64).
        ShapeError: the shape differs from ``shape``.
        NonFiniteError: an entry is NaN or infinite.
    """
    if type(value) is np.ndarray and value.dtype == _FLOAT and _shape_matches(value.shape, shape):
        if math.isfinite(_sum(value)):
            return value
    arr = real_array(name, value, f"a real array of shape {_fmt(shape)}", copy=False)
    if not _shape_matches(arr.shape, shape):
        raise ShapeError(name, value, f"an array of shape {_fmt(shape)}", f"shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise NonFiniteError(
            name, value, "finite entries", f"first non-finite entry at index {tuple(int(i) for i in bad)}"
        )
    return arr


def as_vector(name: str, value: object, size: int) -> np.ndarray:
    """A finite vector of length ``size`` (see :func:`as_array`, including its fast path)."""
    if is_vector(value, size):
        return value
    return as_array(name, value, (size,))


def is_vector(value: object, size: int) -> bool:
    """Whether ``value`` is already a finite float64 ndarray of shape (size,).

    The fast path of :func:`as_vector` as a predicate, for hot loops that name the argument only
    on failure. False may mean "not sure" (a sum that overflows); then call :func:`as_vector`.

    Args:
        value: the candidate; anything (only a float64 ``numpy.ndarray`` can pass).
        size: the expected length of the vector.

    Returns:
        True when ``value`` is a float64 ndarray of shape (size,) with finite entries.
    """
    return type(value) is np.ndarray and value.dtype == _FLOAT and value.shape == (size,) and math.isfinite(_sum(value))


def is_finite_vector(value: np.ndarray) -> bool:
    """Whether every entry of a short float64 vector is finite; one sum, the full check on overflow.

    For hot loops that already know the array's type and shape (the simulator's state): it
    costs a fraction of ``np.all(np.isfinite(value))`` on short vectors.
    """
    return math.isfinite(sum(value.tolist())) or bool(np.isfinite(value).all())


def finite_result(function: str, result: np.ndarray, names: tuple[str, ...], *inputs: np.ndarray) -> np.ndarray:
    """``result`` itself when every entry is finite; else raise :class:`NonFiniteResultError`.

    The output check of the public model functions, whose inputs were checked finite: a
    non-finite result then means the inputs overflowed the model's arithmetic (an entry near
    1e154 squared). The check is the fast sum of :func:`as_array` (the full check only when the
    sum overflows); the inputs are looked at only to report their magnitude.

    Args:
        function: the public function's name, for the message.
        result: its result, a float64 ndarray of any shape.
        names: the names of its array arguments, for the message.
        inputs: those arguments (checked arrays).

    Returns:
        ``result``.

    Raises:
        NonFiniteResultError: naming ``function``, ``names`` and the largest |entry| of ``inputs``.
    """
    if math.isfinite(_sum(result)) or bool(np.isfinite(result).all()):
        return result
    raise NonFiniteResultError(function, names, max((float(np.abs(x).max()) for x in inputs if x.size), default=0.0))


def finite_product(function: str, a: np.ndarray, b: np.ndarray, name: str, value: np.ndarray) -> np.ndarray:
    """``a @ b`` checked by :func:`finite_result` (numpy's overflow warnings off: the error names it).

    ``name`` and ``value`` are the caller's argument (one of ``a``, ``b``), for the message.
    """
    with np.errstate(over="ignore", invalid="ignore"):
        out = a @ b
    return finite_result(function, out, (name,), value)


def finite_scalar_result(function: str, result: float, names: tuple[str, ...], *inputs: np.ndarray) -> float:
    """:func:`finite_result` for a scalar result."""
    if math.isfinite(result):
        return result
    raise NonFiniteResultError(function, names, max((float(np.abs(x).max()) for x in inputs if x.size), default=0.0))


_FLOAT = np.dtype(np.float64)

#: Above this many entries numpy's sum beats converting to a list.
_LIST_SUM_MAX = 64


def _sum(arr: np.ndarray) -> float:
    if arr.size <= _LIST_SUM_MAX:
        return sum(arr.ravel().tolist())
    with np.errstate(over="ignore", invalid="ignore"):  # an overflow means: do the full check
        return float(arr.sum())


def _shape_matches(actual: tuple[int, ...], shape: tuple[int | None, ...]) -> bool:
    return len(actual) == len(shape) and all(s is None or s == n for s, n in zip(shape, actual))


def integer_at_least(name: str, value: object, low: int, detail: str = "") -> int:
    """An integer ≥ ``low`` (not a bool, not a float), or raise :class:`InvalidInputError`."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < low:
        raise InvalidInputError(name, value, f"an integer ≥ {low}", detail)
    return int(value)


def real_in(name: str, value: object, lo: float, hi: float, detail: str = "") -> float:
    """A real number in [lo, hi] (not a bool, not a string), or raise :class:`InvalidInputError`."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not lo <= value <= hi:
        raise InvalidInputError(name, value, f"a number in [{lo:g}, {hi:g}]", detail)
    return float(value)


def boolean(name: str, value: object) -> bool:
    """``value`` if it is a bool (or numpy's), else :class:`InvalidInputError` naming ``name``.

    A flag is not truthiness: ``mimic="yes"``, ``check="no"`` or ``friction=1`` are refused, not
    read as True (Pinocchio raised its C++ signature error on the first).
    """
    if isinstance(value, bool | np.bool_):
        return bool(value)
    raise InvalidInputError(name, value, "True or False")


def real_mapping(
    name: str,
    value: object,
    *,
    known: Sequence[str] | None = None,
    required: Sequence[str] = (),
    finite: bool = True,
) -> dict[str, float]:
    """A new dict name → float from a mapping of real numbers, else InvalidInputError.

    The check of a mapping argument (base parameters, fractions, an estimate): a mapping (not a
    list, None or a string), string keys, each value one real number (:func:`real_scalar`,
    finite unless ``finite=False``), no key outside ``known``, every key of ``required``. The
    errors name ``name`` or ``name['key']``.

    Args:
        name: the argument's name, for the message.
        value: the candidate.
        known: the keys allowed (None: any string).
        required: the keys that must be present.
        finite: refuse NaN and ±inf values.

    Returns:
        The values as floats, in ``value``'s order.
    """
    if not isinstance(value, Mapping):
        raise InvalidInputError(name, value, "a mapping name → real number")
    out = {}
    for key, x in value.items():
        if not isinstance(key, str) or (known is not None and key not in known):
            expected = "string keys" if known is None else f"keys among {list(known)}"
            raise InvalidInputError(name, key, expected, f"the key {key!r}")
        number = real_scalar(f"{name}[{key!r}]", x, "a real number")
        if finite and not math.isfinite(number):
            raise NonFiniteError(f"{name}[{key!r}]", x, "a finite number")
        out[key] = number
    missing = [k for k in required if k not in out]
    if missing:
        raise InvalidInputError(name, sorted(out), f"every one of {list(required)}", f"missing {missing}")
    return out


def _fmt(shape: tuple[int | None, ...]) -> str:
    return "(" + ", ".join("N" if s is None else str(s) for s in shape) + ("," if len(shape) == 1 else "") + ")"


def real_scalar(
    name: str, value: object, expected: str, *, error: type[InvalidInputError] = InvalidInputError
) -> float:
    """``value`` as a float if it is one real number, else ``error`` naming ``name``.

    Python and numpy integers and floats, and 0-d real numpy arrays, are real numbers here;
    bools, strings (also ``"9/11"`` or ``"0.5"``), complex numbers and arrays with more than
    one entry are not. The value may be non-finite: the caller states the range.

    Args:
        name: the argument name for the error message.
        value: the candidate.
        expected: what was expected, in words, for the error message.
        error: the :class:`~scara_pin.exceptions.InvalidInputError` subclass to raise.

    Raises:
        InvalidInputError: ``value`` is not a real number (as ``error``).
    """
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value[()]
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real):
        raise error(name, value, expected, f"not a real number ({type(value).__name__})")
    try:
        return float(value)
    except OverflowError:  # an integer beyond float64's range
        raise error(name, value, expected, "beyond float64's range") from None


def positive_scalar(name: str, value: object, *, allow_zero: bool = False) -> float:
    """A finite real > 0 (≥ 0 with ``allow_zero``), or InvalidInputError naming ``name``.

    A string (also ``"1e-3"``), a bool, a complex number or an array is not a real number here
    (:func:`real_scalar`).

    Args:
        name: the argument name for the error message.
        value: the candidate.
        allow_zero: accept 0.

    Raises:
        InvalidInputError: ``value`` is not a real number, or out of range.
    """
    x = real_scalar(name, value, "a real number")
    if not (math.isfinite(x) and (x >= 0 if allow_zero else x > 0)):
        raise InvalidInputError(name, value, "a finite number " + ("≥ 0" if allow_zero else "> 0"))
    return x


def real_array(
    name: str,
    value: object,
    expected: str,
    *,
    error: type[InvalidInputError] = InvalidInputError,
    copy: bool = True,
) -> np.ndarray:
    """A new float64 array of the real numbers in ``value`` (any shape), else ``error``.

    Accepts nested lists and tuples, and numpy arrays, of integers and floats; refuses
    strings, bools, complex numbers, other objects and ragged nesting, naming ``name``. A masked
    array (:mod:`numpy.ma`) with a masked entry, or a list holding one or the masked constant,
    is refused (:func:`numpy.asarray` would drop the mask and use the value under it, or NaN);
    one with no entry masked is its data. The
    result is a copy unless ``copy=False`` (a gain kept from it never aliases the caller's array); entries
    may be non-finite (the caller checks).

    Args:
        name: the argument name for the error message.
        value: the candidate.
        expected: what was expected, in words, for the error message.
        error: the :class:`~scara_pin.exceptions.InvalidInputError` subclass to raise.
        copy: always return a new array (the default); False returns a float64 ``value``
            itself, as :func:`numpy.asarray` does.

    Raises:
        InvalidInputError: ``value`` holds something other than real numbers (as ``error``).
    """
    if isinstance(value, str | bytes):
        raise error(name, value, expected, "a string is not a number here")
    masked = _masked_entry(value)
    if masked is not None:
        raise error(name, value, expected, masked)
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError) as exc:  # ragged nesting, objects numpy cannot arrange
        raise error(name, value, expected, str(exc)) from None
    kind = raw.dtype.kind
    if kind == "O":
        flat = raw.ravel().tolist()
        if not all(isinstance(x, numbers.Real) and not isinstance(x, bool | np.bool_) for x in flat):
            raise error(name, value, expected, "entries that are not real numbers")
        try:
            return np.array(flat, dtype=float).reshape(raw.shape)
        except OverflowError:  # integers beyond float64's range
            raise error(name, value, expected, "entries beyond float64's range") from None
    if kind not in "iuf":
        raise error(name, value, expected, f"entries of dtype {raw.dtype} are not real numbers")
    return raw.astype(float, copy=copy)


def _masked_entry(value: object) -> str | None:
    """Why ``value`` cannot be read without losing a :mod:`numpy.ma` mask, or None if it can.

    A masked array with a masked entry, or a list or tuple holding one (or the masked constant
    ``numpy.ma.masked``) at any depth: :func:`numpy.asarray` drops the mask and uses the value
    under it (an array) or NaN with a warning (the constant). The walk is iterative, so a
    deeply nested list cannot exhaust the stack; a plain ndarray is never walked.
    """
    if isinstance(value, np.ma.MaskedArray):
        return _mask_detail(value)
    if not isinstance(value, list | tuple):
        return None
    stack = [value]
    while stack:
        for item in stack.pop():
            if isinstance(item, list | tuple):
                stack.append(item)
            elif isinstance(item, np.ma.MaskedArray) and (why := _mask_detail(item)) is not None:
                return why
    return None


def _mask_detail(arr: np.ma.MaskedArray) -> str | None:
    mask = np.ma.getmaskarray(arr)
    if not mask.any():
        return None
    if arr.ndim == 0:
        return "a masked value (numpy.ma.masked): fill or drop it first"
    where = tuple(int(i) for i in np.argwhere(mask)[0])
    return f"a masked array with masked entries (the first at index {where}): fill or compress it first"
