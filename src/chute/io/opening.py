"""Time-series CSV of a whole-opening solve: one header row, each column's unit in brackets."""

from __future__ import annotations

import os

import numpy as np

from chute.core.atomic import atomic_path

COLUMNS = (
    "t [s]",
    "stage [0=line_stretch 1=early_pressurization 2=slider_descent 3=glide]",
    "payload u [m/s]",
    "payload w [m/s]",
    "payload speed [m/s]",
    "canopy u [m/s]",
    "canopy w [m/s]",
    "canopy speed [m/s]",
    "sigma [m^2]",
    "sigma drag [m^2]",
    "riser force [N]",
    "payload deceleration [g]",
    "payload specific force [g]",
)


def write_opening_csv(solution, path: str | os.PathLike, field: str = "csv") -> None:
    """Write the sampled series of an :class:`OpeningSolution` atomically (u forward, w down).

    Parameters
    ----------
    solution : OpeningSolution  The solve.
    path : path-like  Output CSV file.
    field : str  Option name for error messages.
    """
    with atomic_path(path, field) as tmp:
        np.savetxt(
            tmp,
            opening_columns(solution),
            delimiter=",",
            header=",".join(COLUMNS),
            comments="",
            fmt="%.10g",
        )


def opening_columns(solution) -> np.ndarray:
    """The sampled series of an :class:`OpeningSolution` as one column per entry of COLUMNS."""
    s = solution
    return np.column_stack(
        [
            s.t,
            s.stage,
            s.u_p,
            s.w_p,
            s.speed_p,
            s.u_c,
            s.w_c,
            s.speed_c,
            s.sigma,
            s.sigma_drag,
            s.riser_force,
            s.decel_g,
            s.imu_g,
        ]
    )
