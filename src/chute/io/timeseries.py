"""Time-series CSV of an IPM solve: one header row, each column's unit in brackets."""

from __future__ import annotations

import io
import os

import numpy as np

from chute.io.atomic import atomic_open

COLUMNS = ("t [s]", "v [m/s]", "a [m/s^2]", "a [g]", "sigma [m^2]", "dsigma [m^2/s]")


def write_timeseries_csv(solution, path: str | os.PathLike, field: str = "csv") -> None:
    """Write t, v, a (m/s^2 and g), Sigma, dSigma/dt of an :class:`IPMSolution` atomically.

    Parameters
    ----------
    solution : IPMSolution  The solve to write.
    path : path-like  Output CSV file.
    field : str  Option name for error messages.
    """
    text = timeseries_csv_text(solution)
    with atomic_open(path, "w", field, encoding="utf-8", newline="") as fh:
        fh.write(text)


def timeseries_csv_text(solution) -> str:
    """The CSV text written by :func:`write_timeseries_csv` (header row, then one row per time)."""
    data = timeseries_columns(solution)
    buf = io.StringIO()
    np.savetxt(buf, data, delimiter=",", header=",".join(COLUMNS), comments="", fmt="%.10g")
    return buf.getvalue()


def timeseries_columns(solution) -> np.ndarray:
    """t, v, a (m/s^2 and g), Sigma, dSigma/dt of an :class:`IPMSolution`, one column each."""
    s = solution
    return np.column_stack([s.t, s.v, s.a, s.a_g, s.sigma, s.dsigma])
