"""Equations of Potvin's Ideal Parachute Model (IPM) of the slider-descent stage.

Sign convention: speeds are **positive downward** (the paper's v is negative). Deceleration
``a`` is positive when the canopy slows the payload, as in the paper's Eq. (1)::

    m a = 1/2 rho Sigma(t) v^2 - W                     (Eq. 1)
    d^2 Sigma / dt^2 = K v^2                           (Eq. 6)

so that with ``v`` positive downward ``dv/dt = -a = W/m - rho Sigma v^2 / (2 m)``.

State vector ``y = (v, Sigma, dSigma/dt)`` in [m/s, m^2, m^2/s]. The right-hand side is a pure
function ``rhs(t, y, p)`` of floats, with ``p = (weight, mass, density, k)``.

Dimensionless form (Eqs. 9-10): with ``g = W/m``, ``tau = t g / v0``, ``V = v / v0`` and the
paper's ``Xi = Sigma g^2 / v0^4``, Eqs. 1 and 6 become::

    dV/dtau = 1 - (R_p / K) Xi V^2,     d^2 Xi / dtau^2 = K V^2,

with ``R_p = rho K v0^6 / (2 W g^2)`` (Eq. 10). Writing the drag area in units of the drag area
that would hold the payload in equilibrium at v0, ``X = (R_p / K) Xi = rho Sigma v0^2 / (2 W)``,
removes K::

    dV/dtau = 1 - X V^2,     d^2 X / dtau^2 = R_p V^2,     a / g = X V^2 - 1,

from ``V(0) = 1``, ``X(0) = Z0 = (v0 / v_T)^2`` and ``dX/dtau(0) = rho v0^3 / (2 W g) dSigma/dt(0)``,
until ``X = Z0 Sigma_f / Sigma0``. The solution is thus a function of R_p, Z0 and the area ratio
(and the initial spreading rate): the paper's statement that a_max and t_max depend on R_p only
holds where the peak does not depend on Z0. Eliminating X gives the paper's Eq. (9).
"""

from __future__ import annotations

import math

import numpy as np

# Parameter tuple index names for the dimensional right-hand side.
P_WEIGHT, P_MASS, P_DENSITY, P_K = range(4)


def rhs(t: float, y: np.ndarray, p: tuple[float, float, float, float]) -> np.ndarray:
    """Right-hand side of the dimensional IPM (Eqs. 1 and 6).

    Parameters
    ----------
    t : float
        Time since the start of slider descent [s] (unused: the system is autonomous).
    y : array of 3 floats
        State ``(v, Sigma, dSigma/dt)``: speed positive downward [m/s], drag area [m^2],
        drag-area rate [m^2/s].
    p : tuple
        ``(weight [N], mass [kg], density [kg/m^3], k [-])``.

    Returns
    -------
    numpy.ndarray
        ``(dv/dt [m/s^2], dSigma/dt [m^2/s], d^2Sigma/dt^2 [m^2/s^2])``.
    """
    weight, mass, density, k = p
    v, sigma, dsigma = y[0], y[1], y[2]
    dv = (weight - 0.5 * density * sigma * v * v) / mass
    return np.array([dv, dsigma, k * v * v])


def deceleration(v, sigma, weight: float, mass: float, density: float):
    """Payload deceleration from Eq. (1) [m/s^2] (positive when slowing down).

    Parameters
    ----------
    v : float or array
        Speed, positive downward [m/s].
    sigma : float or array
        Drag area C_D S [m^2].
    weight : float
        Total suspended weight [N].
    mass : float
        Total mass [kg].
    density : float
        Air density [kg/m^3].
    """
    return (0.5 * density * sigma * v * v - weight) / mass


def deceleration_rate(v, sigma, dsigma, weight: float, mass: float, density: float):
    """Time derivative of the deceleration, da/dt [m/s^3].

    ``da/dt = rho/(2m) (dSigma/dt v^2 + 2 Sigma v dv/dt)``, with dv/dt from Eq. (1). Its zero
    crossing from positive to negative marks a local maximum of the deceleration.
    """
    dv = (weight - 0.5 * density * sigma * v * v) / mass
    return 0.5 * density / mass * (dsigma * v * v + 2.0 * sigma * v * dv)


def rhs_dimensionless(tau: float, y: np.ndarray, r_p: float) -> np.ndarray:
    """Right-hand side of the reduced dimensionless IPM.

    Parameters
    ----------
    tau : float
        Dimensionless time ``t g / v0`` [-] (unused).
    y : array of 3 floats
        ``(V, X, dX/dtau)`` with ``V = v/v0`` and ``X = rho Sigma v0^2 / (2 W)`` [-].
    r_p : float
        The ratio R_p of Eq. (10) [-].
    """
    vv, x, dx = y[0], y[1], y[2]
    return np.array([1.0 - x * vv * vv, dx, r_p * vv * vv])


def r_p(density: float, k: float, v0: float, weight: float, g: float) -> float:
    """Dimensionless ratio R_p of Eq. (10): ``rho K v0^6 / (2 W g^2)`` [-].

    Parameters
    ----------
    density : float  Air density [kg/m^3].
    k : float  Spreading-rate constant K of Eq. (6) [-].
    v0 : float  Speed at the start of slider descent [m/s].
    weight : float  Total weight [N].
    g : float  Acceleration of gravity, W/m [m/s^2].
    """
    return density * k * v0**6 / (2.0 * weight * g * g)


def terminal_speed(weight: float, density: float, sigma: float) -> float:
    """Terminal speed under a fixed drag area, ``v_T = sqrt(2 W / (rho Sigma))`` [m/s]."""
    return math.sqrt(2.0 * weight / (density * sigma))


def z0(v0: float, weight: float, density: float, sigma0: float) -> float:
    """Initial drag-to-weight ratio ``Z0 = (v0 / v_T)^2 = rho Sigma0 v0^2 / (2 W)`` [-].

    ``Z0 - 1`` is the deceleration in g at the first instant of slider descent.
    """
    return density * sigma0 * v0 * v0 / (2.0 * weight)
