"""Argument checks for every public entry point: one rule per kind of value.

Each check returns the value in its canonical form or raises ``TypeError`` (the
wrong kind of value) or ``ValueError`` (the right kind, out of range), naming the
argument. Error messages quote at most a short excerpt of the value, so a huge
bad input never turns into a huge error message.
"""

from __future__ import annotations

import math
import numbers
import sys
from collections.abc import Sequence

EXCERPT_CHARACTERS = 60

# The shapes of values the public API takes, for type hints.
Vector3 = Sequence[float]  # three finite numbers: a tuple, a list or a 1-d array
Size = tuple[int, int]  # (width, height) in pixels
Material = str | Sequence[float]  # a preset name, "cycle", or (r, g, b, reflectivity)


def excerpt(value, limit: int = EXCERPT_CHARACTERS) -> str:
    """``repr(value)``, cut to about ``limit`` characters."""
    if isinstance(value, (list, tuple)) and len(value) > 8:
        value = type(value)(value[:8])  # never build the repr of a huge list
        text = repr(value)[:-1] + ", ...]" if isinstance(value, list) else repr(value)
    elif isinstance(value, (str, bytes)) and len(value) > limit:
        text = repr(value[:limit])
    else:
        try:
            text = repr(value)
        except Exception:  # noqa: BLE001 - a repr that fails still gets a name
            text = f"<{type(value).__name__}>"
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _range(low, high) -> str:
    def show(x):
        return str(x) if isinstance(x, int) else f"{x:g}"

    if low is None:
        return f"be at most {show(high)}"
    if high is None:
        return f"be at least {show(low)}"
    return f"lie in {show(low)}..{show(high)}"


def _numpy():
    """numpy if it is imported already, else None: a value cannot be a numpy one before
    numpy is, so the checks need not import it (the command line's help stays light)."""
    return sys.modules.get("numpy")


def _is_bool(value) -> bool:
    np = _numpy()
    return isinstance(value, bool) or (np is not None and isinstance(value, np.bool_))


def _is_real(value) -> bool:
    if type(value) is float or type(value) is int:  # the common case, without ABC checks
        return True
    return isinstance(value, numbers.Real) and not _is_bool(value)


def check_number(value, name: str, low: float | None = None, high: float | None = None) -> float:
    """A finite real number within [low, high], as a float."""
    if not _is_real(value):
        raise TypeError(f"{name} must be a number, not {excerpt(value)}")
    try:
        number = float(value)
    except OverflowError:  # an int too large for a float
        raise ValueError(f"{name} must be a finite number, not {excerpt(value)}") from None
    if not math.isfinite(number):
        raise ValueError(f"{name} must be a finite number, not {excerpt(value)}")
    if (low is not None and number < low) or (high is not None and number > high):
        raise ValueError(f"{name} must {_range(low, high)}, not {excerpt(value)}")
    return number


def check_integer(value, name: str, low: int | None = None, high: int | None = None) -> int:
    """A whole number (int or numpy integer, not bool or float) within [low, high]."""
    if _is_bool(value) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} must be a whole number (int), not {excerpt(value)}")
    number = int(value)
    if (low is not None and number < low) or (high is not None and number > high):
        raise ValueError(f"{name} must {_range(low, high)}, not {excerpt(value)}")
    return number


def _sequence(value, name: str, length: int, what: str):
    np = _numpy()
    if np is not None and isinstance(value, np.ndarray):
        if value.ndim != 1:  # said by its shape and first values: its repr spans lines
            first = ", ".join(excerpt(v, 16) for v in value.reshape(-1)[:4].tolist())
            shown = f"[{first}{', ...' if value.size > 4 else ''}]"
            raise TypeError(f"{name} must be {what}, not an array of shape {value.shape}: {shown}")
        value = value.tolist()
    if isinstance(value, (str, bytes, bytearray)) or not isinstance(value, Sequence):
        raise TypeError(f"{name} must be {what}, not {excerpt(value)}")
    if len(value) != length:
        raise ValueError(f"{name} must have {length} components, not {excerpt(value)}")
    return value


def check_vector(value, name: str, length: int = 3, limit: float | None = None) -> tuple:
    """``length`` finite numbers (a tuple, list or 1-d array), each within +-limit."""
    items = _sequence(value, name, length, f"{length} numbers")
    low, high = (None, None) if limit is None else (-limit, limit)
    try:
        return tuple(check_number(v, name, low, high) for v in items)
    except ValueError:
        raise ValueError(
            f"{name} must be {length} finite numbers"
            + ("" if limit is None else f" within +-{limit:g}")
            + f", not {excerpt(value)}"
        ) from None


def check_size(value, name: str = "size") -> tuple[int, int]:
    """(width, height): two whole numbers of at least 1."""
    items = _sequence(value, name, 2, "(width, height)")
    width, height = (check_integer(v, name) for v in items)
    if width < 1 or height < 1:
        raise ValueError(f"{name}: width and height must be at least 1, not {excerpt(value)}")
    return width, height


def check_choice(value, name: str, choices):
    """One of ``choices`` (strings, or whole numbers)."""
    if all(isinstance(c, str) for c in choices):
        if not isinstance(value, str):
            raise TypeError(f"{name} must be a string, not {excerpt(value)}")
    else:
        value = check_integer(value, name)
    if value not in choices:
        raise ValueError(
            f"{name} must be one of {', '.join(map(str, choices))}, not {excerpt(value)}"
        )
    return value


def check_instance(value, name: str, kind: type):
    """``value`` itself when it is a ``kind``."""
    if not isinstance(value, kind):
        article = "an" if kind.__name__[:1].lower() in "aeiou" else "a"
        raise TypeError(f"{name} must be {article} {kind.__name__}, not {excerpt(value)}")
    return value


def check_directions(value, name: str = "directions"):
    """Finite numbers of shape (..., 3), as an array of floats (ints become float64)."""
    import numpy as np

    try:
        array = np.asarray(value)
    except ValueError:  # ragged nesting
        raise ValueError(f"{name} must be an array of shape (..., 3)") from None
    if array.dtype.kind not in "iuf":
        raise TypeError(f"{name} must be numbers, not {array.dtype} values")
    if array.shape[-1:] != (3,):
        raise ValueError(f"{name} must have shape (..., 3), not {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite")
    return array if array.dtype.kind == "f" else array.astype(np.float64)
