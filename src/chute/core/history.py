"""The speed history that every one-axis opening model returns, and a solved stage's peak.

:class:`SpeedHistory` holds the arrays (time, speed, deceleration, drag area) of the IPM's
slider descent (:class:`chute.core.solve.IPMSolution`), the power-law inflation
(:class:`chute.methods.power_law.PowerLawSolution`) and the two-stage opening
(:class:`chute.core.two_stage.OpeningHistory`); :class:`StageHistory` adds the peak and the end
of a stage run to Sigma_f. The records add their own fields after these (build them by keyword).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from chute.core.records import unit_twin
from chute.core.results import Renamed


@dataclass(frozen=True)
class SpeedHistory:
    """A speed history on one time axis. Speeds positive downward.

    Attributes
    ----------
    t : ndarray  Sample times [s] (zero where the record says).
    v : ndarray  Speed [m/s].
    a : ndarray  Deceleration [m/s^2] (positive = slowing).
    a_g : ndarray  Deceleration in standard g [-].
    sigma : ndarray  Drag area [m^2].
    """

    t: np.ndarray = field(repr=False)
    v: np.ndarray = field(repr=False)
    a: np.ndarray = field(repr=False)
    a_g: np.ndarray = field(repr=False)
    sigma: np.ndarray = field(repr=False)


@dataclass(frozen=True)
class StageHistory(SpeedHistory):
    """A stage run until its drag area reaches Sigma_f, with its peak deceleration.

    Attributes
    ----------
    a_max : float  Peak deceleration [m/s^2] (also as ``a_max_m_s2``).
    a_max_g : float  Peak deceleration [g].
    t_max_s : float  Time of the peak [s] (``t_max``: its deprecated name).
    a_max_location : str  ``"start"`` (t = 0), ``"interior"`` or ``"end"`` (t = t_f_s).
    t_f_s : float  End of the run: time Sigma reaches Sigma_f [s] (``t_f``: deprecated name).
    v_f : float  Speed at t_f_s [m/s] (also as ``v_f_m_s``).
    """

    a_max: float
    a_max_g: float
    t_max_s: float
    a_max_location: str
    t_f_s: float
    v_f: float

    t_max = Renamed("t_max_s")  # the deprecated name, one release

    t_f = Renamed("t_f_s")  # the deprecated name, one release

    a_max_m_s2 = unit_twin("a_max", "m/s^2", "Peak deceleration")
    v_f_m_s = unit_twin("v_f", "m/s", "Speed at the end of the run")
