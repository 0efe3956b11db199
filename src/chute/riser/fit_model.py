"""The riser-load fit's model: the fixed inputs of a configuration and the two-stage deceleration.

:class:`Configuration` holds what is fixed across the jumps of one configuration (W, rho, v_ff,
Sigma0, Sigma_f, masses); :func:`two_stage_deceleration` is the model the fit of
:mod:`chute.riser.fit` matches to a record: early pressurization at Sigma0 (closed form), IPM
slider descent from Eq. 8's v0 to Sigma_f, then a fall at constant Sigma_f. The fit's constants
(integrator tolerance, t_ep range, line dynamics) live here too.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from chute.core.inputs import v0_from_early_pressurization
from chute.core.solve import IPMParameters, IPMSolution, solve_ipm
from chute.core.two_stage import early_pressurization_speed
from chute.riser.stages import RiserMasses

#: integrator tolerance inside the fit (a_max, t_max agree with rtol=1e-11 to ~1e-9)
FIT_RTOL = 1e-8
#: how far the fitted t_ep may move from the detected one [s]
T_EP_RANGE_S = 0.3
#: damping ratio assumed for the line dynamics in the fit (the lag depends on f_n mostly)
LINE_ZETA = 0.3
#: line frequency assumed when "auto" finds no spectral peak (middle of the paper's 4-8 Hz)
LINE_FREQUENCY_DEFAULT_HZ = 6.0


@dataclass(frozen=True)
class Configuration(RiserMasses):
    """What is fixed across the jumps of one configuration [SI].

    Attributes
    ----------
    weight : float  Total suspended weight W [N].
    density : float  Air density rho [kg/m^3].
    v_ff : float  Free-fall speed at deployment [m/s].
    sigma0 : float  Drag area during early pressurization [m^2] (a starting value if fitted).
    sigma_f : float  Drag area at the end of slider descent [m^2].
    mass : float or None  Total mass [kg]; None means W / G0.
    payload_mass : float or None  Mass on the risers m_p [kg]; None means the total mass.
    """

    weight: float
    density: float
    v_ff: float
    sigma0: float
    sigma_f: float
    mass: float | None = None
    payload_mass: float | None = None

    def __post_init__(self) -> None:
        self.check_payload_mass()


def two_stage_deceleration(
    t_rel: np.ndarray,
    cfg: Configuration,
    t_ep: float,
    k: float,
    sigma0: float,
    rtol: float = FIT_RTOL,
) -> tuple[np.ndarray, IPMSolution, float]:
    """Model deceleration at times since the snatch peak [m/s^2], with the IPM solve and v0.

    Early pressurization at Sigma0 from v_ff (closed form), IPM slider descent from Eq. 8's v0
    to Sigma_f, then a fall at constant Sigma_f. Before 0 the value is that at 0.
    """
    m, w, rho = cfg.total_mass, cfg.weight, cfg.density
    v0 = v0_from_early_pressurization(cfg.v_ff, t_ep, sigma0, w, rho, m)
    sol = solve_ipm(
        IPMParameters(w, rho, v0, k, sigma0, cfg.sigma_f, mass=m), rtol=rtol, n_samples=801
    )
    t_rel = np.asarray(t_rel, dtype=float)
    a = np.empty_like(t_rel)
    ep = t_rel < t_ep
    v_ep = early_pressurization_speed(np.maximum(t_rel[ep], 0.0), cfg.v_ff, sigma0, w, rho, m)
    a[ep] = (0.5 * rho * sigma0 * v_ep**2 - w) / m
    sd = (t_rel >= t_ep) & (t_rel <= t_ep + sol.t_f_s)
    a[sd] = np.interp(t_rel[sd] - t_ep, sol.t, sol.a)
    after = t_rel > t_ep + sol.t_f_s
    v_af = early_pressurization_speed(
        t_rel[after] - t_ep - sol.t_f_s, sol.v_f, cfg.sigma_f, w, rho, m
    )
    a[after] = (0.5 * rho * cfg.sigma_f * v_af**2 - w) / m
    return a, sol, v0
