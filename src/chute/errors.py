"""Exceptions raised by chute.

Every error a user can cause carries the name of the offending field and a one-line message
stating the accepted range, so that the CLI can print it as a single line and exit with status 2.
"""

from __future__ import annotations


class ChuteError(Exception):
    """Base class of all chute errors."""


class InputError(ChuteError, ValueError):
    """A bad input value: wrong unit, out of range, unreadable file, unknown name.

    Parameters
    ----------
    field : str
        Name of the offending input, as the user spelled it (e.g. ``"--weight"`` or ``"weight"``).
    message : str
        What is wrong and what is accepted, one line.
    """

    def __init__(self, field: str, message: str) -> None:
        self.field = field
        self.message = message
        super().__init__(f"{field}: {message}")


class ModelError(ChuteError, RuntimeError):
    """The model cannot reach its end state (e.g. the canopy never reaches full drag area)."""
