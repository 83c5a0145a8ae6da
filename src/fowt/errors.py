"""Exception types: one per kind of failure a user can act on.

Every user mistake surfaces as an :class:`InputError` naming the file, the field, the value and what was
expected -- never as a traceback from deep inside numpy.
"""

from __future__ import annotations

from typing import Any


class FowtError(Exception):
    """Base class of every error fowt raises on purpose."""


class InputError(FowtError, ValueError):
    """Bad input: names the file (if any), the field, the offending value and what was expected."""

    def __init__(self, field: str, value: Any = None, expected: str = "", *, file: str | None = None,
                 hint: str = ""):
        self.field = field
        self.value = value
        self.expected = expected
        self.file = None if file is None else str(file)
        self.hint = hint
        where = f"{self.file}: " if self.file else ""
        msg = f"{where}field '{field}'"
        if value is not None:
            msg += f" = {_short(value)}"
        if expected:
            msg += f"; expected {expected}"
        if hint:
            msg += f" ({hint})"
        super().__init__(msg)


class ResultExistsError(FowtError, FileExistsError):
    """An output would replace an existing result: the message says what exists and that ``--overwrite``
    replaces it (fowt never replaces a result silently)."""


class ConvergenceError(FowtError, RuntimeError):
    """An iterative solve did not converge; the message names what was being solved and where."""


class DivergenceError(FowtError, RuntimeError):
    """A time integration blew up (NaN/Inf or runaway); names the channel and the time."""


def _short(value: Any, limit: int = 80) -> str:
    if type(value).__module__ == "numpy" and getattr(value, "ndim", None) == 0:
        value = value.item()   # np.float64(1.5) -> 1.5: numpy scalars read as plain numbers
    text = repr(value)
    if len(text) <= limit:
        return text
    # elide the middle: a long path keeps its file name, a long list its last items
    head = (limit - 3) // 2
    return text[:head] + "..." + text[len(text) - (limit - 3 - head):]
