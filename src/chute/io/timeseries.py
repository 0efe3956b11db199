"""Time-series CSV of an IPM solve: one header row, each column's unit in brackets."""

from __future__ import annotations

import os

import numpy as np

from chute.io.atomic import atomic_path

COLUMNS = ("t [s]", "v [m/s]", "a [m/s^2]", "a [g]", "sigma [m^2]", "dsigma [m^2/s]")


def write_timeseries_csv(solution, path: str | os.PathLike, field: str = "--csv") -> None:
    """Write t, v, a (m/s^2 and g), Sigma, dSigma/dt of an :class:`IPMSolution` atomically.

    Parameters
    ----------
    solution : IPMSolution  The solve to write.
    path : path-like  Output CSV file.
    field : str  Option name for error messages.
    """
    s = solution
    data = np.column_stack([s.t, s.v, s.a, s.a_g, s.sigma, s.dsigma])
    with atomic_path(path, field) as tmp:
        np.savetxt(tmp, data, delimiter=",", header=",".join(COLUMNS), comments="", fmt="%.10g")
