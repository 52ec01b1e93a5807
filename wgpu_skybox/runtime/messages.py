"""How a path, or any text a user gave, appears in a message: on one line, printable.

Paths are bytes on POSIX; Python hands undecodable bytes over as surrogates, which no
terminal can print and utf-8 cannot encode. A message shows them escaped (``\\xff``),
and control characters too (a newline as ``\\n``), so an ``error:`` line stays one line
naming exactly what was given.
"""

from __future__ import annotations

import os


def printable(text: str) -> str:
    """``text`` with surrogate-escaped bytes and unprintable characters escaped."""
    if text.isprintable():
        return text
    raw = os.fsencode(text).decode("utf-8", "backslashreplace") if _has_surrogates(text) else text
    return "".join(c if c.isprintable() or c == "\\" else repr(c)[1:-1] for c in raw)


def _has_surrogates(text: str) -> bool:
    return any("\udc80" <= c <= "\udcff" for c in text)


def shown_path(path, limit: int | None = None) -> str:
    """A path as a message shows it: printable; beyond ``limit`` characters (if given)
    it keeps its end, where the name is."""
    text = printable(os.fsdecode(path) if isinstance(path, bytes) else str(path))
    return text if limit is None or len(text) <= limit else "..." + text[-(limit - 3) :]


def quoted_path(path, limit: int = 80) -> str:
    """``shown_path`` in quotes, for a path inside a sentence."""
    return f"'{shown_path(path, limit)}'"
