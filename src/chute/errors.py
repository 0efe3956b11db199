"""Exceptions raised by chute.

Every error a user can cause carries the name of the offending field and a one-line message
stating the accepted range, so that the CLI can print it as a single line and exit with status 2.
"""

from __future__ import annotations

import math


class ChuteError(Exception):
    """Base class of all chute errors.

    ``warnings``: the warnings of the inputs that led to the error (e.g. an unusual weight
    before a solve that could not finish), so that a shell can print them with it.
    """

    warnings: tuple[str, ...] = ()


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


def check_positive(field: str, value: float, allow_zero: bool = False) -> float:
    """``value`` as a float if it is finite and > 0 (>= 0 with ``allow_zero``), else InputError.

    Parameters
    ----------
    field : str  Name of the input, for the message.
    value : float  The value to check.
    allow_zero : bool  Accept 0.
    """
    reject_quantity(field, value)
    value = float(value)
    if not math.isfinite(value):
        raise InputError(field, f"must be a finite number, got {value}")
    if allow_zero and value < 0.0:
        raise InputError(field, f"must be >= 0, got {value:.6g}")
    if not allow_zero and value <= 0.0:
        raise InputError(field, f"must be > 0, got {value:.6g}")
    return value


def reject_quantity(field: str, value) -> None:
    """Refuse a value with units (a pint Quantity) where an SI number is expected.

    The SI core would otherwise strip the unit (``205 lbf`` taken as 205 N); give
    ``q.to("N").magnitude`` or use the unit-aware API (:mod:`chute.simulation`).
    """
    if isinstance(value, list | tuple) and value:
        for item in value[:1000]:
            reject_quantity(field, item)
    if hasattr(value, "units") and hasattr(value, "magnitude"):
        raise InputError(
            field,
            f"got a quantity with units ({value!s:.40}); this SI function takes plain numbers in "
            "SI units: pass e.g. q.to('N').magnitude, or use chute.simulation for quantities",
        )


class ModelError(ChuteError, RuntimeError):
    """The model cannot reach its end state (e.g. the canopy never reaches full drag area)."""
