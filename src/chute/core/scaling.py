"""The paper's scaling laws as pure functions of SI floats/arrays (Eqs. 11-22).

Published laws (fits by Potvin to thousands of IPM solves, Ref. 18 of the paper)::

    a_max / g       = 0.360 R_p^0.332                        (Eq. 11)
    t_max g / v0    = 1.532 R_p^-0.354                       (Eq. 12)
    v0              = 1.81 R_p^0.022 a_max t_max  (~2.2 a_max t_max)   (Eq. 13)

Size scaling (all construction lengths times sigma; chute 1 -> chute 2)::

    K2 = sigma^3 K1                                          (Eq. 14)
    (a_max / v0^1.992)_2 = sigma (a_max / v0^1.992)_1        (Eq. 15)
    (t_max / v0^-1.124)_2 = sigma^-1.06 (t_max / v0^-1.124)_1  (Eq. 16)
    instant openings (v0 = v_ff): a2 = sigma a1, t2 = sigma^-1.06 t1   (Eqs. 17-18)
    large sigma (v0 -> v_T): a2 = (1/sigma) (v_T/v0)^1.992 a1,
                             t2 = sigma^0.062 (v0/v_T)^1.12 t1          (Eqs. 19-20)

Spreading-rate scaling at fixed W and v0::

    a2 = a1 (rho2 K2 / (rho1 K1))^0.332,   t2 = t1 (rho1 K1 / (rho2 K2))^0.354   (Eqs. 21-22)

The exponents of Eqs. 15-22 follow from Eqs. 11-12 and R_p = rho K v0^6 / (2 W g^2) (Eq. 10):
``1.992 = 6 x 0.332``, ``1.124 = 6 x 0.354 - 1``, ``sigma^(3 x 0.332) = sigma^0.996 ~ sigma``,
``sigma^(3 x 0.354) = sigma^1.062 ~ sigma^1.06``. The functions below use the paper's printed
(rounded) values; :func:`size_scaling_exponents` gives the unrounded ones for any pair of fitted
exponents. Speeds are magnitudes here (the paper's v0 and v_T signs do not matter in ratios).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from chute.errors import InputError


@dataclass(frozen=True)
class PowerLaw:
    """A power law ``y = coefficient * x^exponent``.

    Attributes
    ----------
    coefficient : float  Prefactor [units of y].
    exponent : float  Exponent [-].
    equation : str  Where the law comes from (e.g. ``"Eq. 11"``).
    description : str  What x and y are.
    """

    coefficient: float
    exponent: float
    equation: str
    description: str

    def __call__(self, x):
        """Evaluate the law at ``x`` (float or array)."""
        return self.coefficient * np.power(x, self.exponent)


#: Eq. (11): a_max / g = 0.360 R_p^0.332 (paper's fit over ~2000 IPM designs, Fig. 9).
EQ11_A_MAX = PowerLaw(0.360, 0.332, "Eq. 11", "a_max/g [-] vs R_p [-]")
#: Eq. (12): t_max g / v0 = 1.532 R_p^-0.354.
EQ12_T_MAX = PowerLaw(1.532, -0.354, "Eq. 12", "t_max g/v0 [-] vs R_p [-]")
#: Eq. (13): v0 / (a_max t_max) = 1.81 R_p^0.022 ("IPM scaling").
EQ13_IPM = PowerLaw(1.81, 0.022, "Eq. 13", "v0/(a_max t_max) [-] vs R_p [-]")
#: Eq. (13), second form: v0 ~ 2.2 a_max t_max for R_p ~ 1e3..1e4.
EQ13_IPM_APPROX = 2.2

#: Exponents printed in Eqs. 15-16 (and 17-18): a_max ~ sigma v0^1.992, t_max ~ sigma^-1.06 v0^-1.124.
EQ15_V0_EXPONENT = 1.992
EQ15_SIGMA_EXPONENT = 1.0
EQ16_V0_EXPONENT = -1.124
EQ16_SIGMA_EXPONENT = -1.06
#: Exponents printed in Eqs. 19-20 (large-sigma limit).
EQ19_SIGMA_EXPONENT = -1.0
EQ19_VT_EXPONENT = 1.992
EQ20_SIGMA_EXPONENT = 0.062
EQ20_V0_EXPONENT = 1.12
#: Exponents printed in Eqs. 21-22.
EQ21_EXPONENT = 0.332
EQ22_EXPONENT = 0.354


def a_max_power_law(r_p, law: PowerLaw = EQ11_A_MAX):
    """Peak deceleration in g from R_p, Eq. (11) by default [-]."""
    return law(r_p)


def t_max_power_law(r_p, law: PowerLaw = EQ12_T_MAX):
    """Dimensionless time of the peak, t_max g / v0, Eq. (12) by default [-]."""
    return law(r_p)


def v0_ipm_scaling(a_max, t_max, r_p, law: PowerLaw = EQ13_IPM):
    """Speed at the start of slider descent from a measured peak, Eq. (13) [m/s].

    Parameters
    ----------
    a_max : float or array  Peak deceleration [m/s^2].
    t_max : float or array  Time of the peak from the start of slider descent [s].
    r_p : float or array  R_p of Eq. (10) [-].
    law : PowerLaw  ``v0 / (a_max t_max)`` vs R_p (default: the paper's Eq. 13).
    """
    return law(r_p) * np.asarray(a_max) * np.asarray(t_max)


def combined_ipm_law(a_law: PowerLaw, t_law: PowerLaw, equation: str = "Eq. 13") -> PowerLaw:
    """Eq. (13) from a pair of laws (11)-(12): ``c'' = 1/(c c')``, ``e'' = -(e + e')``.

    Since ``a_max t_max / v0 = (a_max/g)(t_max g/v0) = c c' R_p^(e+e')``.
    """
    return PowerLaw(
        1.0 / (a_law.coefficient * t_law.coefficient),
        -(a_law.exponent + t_law.exponent),
        equation,
        "v0/(a_max t_max) [-] vs R_p [-]",
    )


def size_scaling_exponents(a_exponent: float = 0.332, t_exponent: float = -0.354) -> dict:
    """Unrounded exponents of Eqs. 15-20 implied by Eqs. 11-12 with the given R_p exponents.

    With ``a/g = c R_p^e``, ``t g/v0 = c' R_p^e'`` and ``R_p ~ K v0^6``, ``K ~ sigma^3``:
    ``a ~ sigma^(3e) v0^(6e)`` and ``t ~ sigma^(3e') v0^(1+6e')``; in the large-sigma limit
    ``v0_2 = v_T1 / sigma``.

    Returns
    -------
    dict  Keys ``a_sigma, a_v0, t_sigma, t_v0, a_sigma_large, t_sigma_large`` [-].
    """
    e, ep = a_exponent, t_exponent
    return {
        "a_sigma": 3.0 * e,
        "a_v0": 6.0 * e,
        "t_sigma": 3.0 * ep,
        "t_v0": 1.0 + 6.0 * ep,
        "a_sigma_large": 3.0 * e - 6.0 * e,
        "t_sigma_large": 3.0 * ep - (1.0 + 6.0 * ep),
    }


def check_scale_factor(sigma: float) -> float:
    """The size scale factor sigma as a float; InputError unless finite and > 0."""
    sigma = float(sigma)
    if not (np.isfinite(sigma) and sigma > 0.0):
        raise InputError("sigma", f"the scale factor must be a finite number > 0, got {sigma!r}")
    return sigma


def k_size_scaled(k, sigma):
    """Spreading-rate constant of a design scaled by sigma, Eq. (14): ``sigma^3 K`` [-]."""
    return np.power(sigma, 3.0) * np.asarray(k)


def a_max_size_scaled(a_max_1, v0_1, v0_2, sigma):
    """Peak deceleration of the scaled design, Eq. (15) [units of a_max_1].

    ``a2 = sigma a1 (v0_2 / v0_1)^1.992``.

    Parameters
    ----------
    a_max_1 : float or array  Peak deceleration of chute 1 [m/s^2 or g].
    v0_1, v0_2 : float or array  Speeds at the start of slider descent of chutes 1 and 2 [m/s].
    sigma : float or array  Length scale factor chute 2 / chute 1 [-].
    """
    ratio = np.asarray(v0_2) / np.asarray(v0_1)
    return np.power(sigma, EQ15_SIGMA_EXPONENT) * np.power(ratio, EQ15_V0_EXPONENT) * a_max_1


def t_max_size_scaled(t_max_1, v0_1, v0_2, sigma):
    """Time of the peak of the scaled design, Eq. (16) [units of t_max_1].

    ``t2 = sigma^-1.06 t1 (v0_2 / v0_1)^-1.124``.
    """
    ratio = np.asarray(v0_2) / np.asarray(v0_1)
    return np.power(sigma, EQ16_SIGMA_EXPONENT) * np.power(ratio, EQ16_V0_EXPONENT) * t_max_1


def a_max_instant_scaled(a_max_1, sigma):
    """Peak deceleration of the scaled design for instant openings (v0 = v_ff), Eq. (17)."""
    return np.power(sigma, EQ15_SIGMA_EXPONENT) * np.asarray(a_max_1)


def t_max_instant_scaled(t_max_1, sigma):
    """Time of the peak of the scaled design for instant openings, Eq. (18)."""
    return np.power(sigma, EQ16_SIGMA_EXPONENT) * np.asarray(t_max_1)


def a_max_large_sigma(a_max_1, v0_1, v_t_1, sigma):
    """Large-sigma limit of nominal size scaling, Eq. (19) [units of a_max_1].

    ``a2 = (1/sigma) (v_T1 / v0_1)^1.992 a1``: for a large canopy early pressurization brings
    the payload to its terminal speed under Sigma0, ``v0_2 -> v_T2 = v_T1 / sigma``.

    Parameters
    ----------
    v_t_1 : float  Terminal speed of chute 1 under its Sigma0 [m/s].
    """
    return (
        np.power(sigma, EQ19_SIGMA_EXPONENT)
        * np.power(np.asarray(v_t_1) / np.asarray(v0_1), EQ19_VT_EXPONENT)
        * a_max_1
    )


def t_max_large_sigma(t_max_1, v0_1, v_t_1, sigma):
    """Large-sigma limit for t_max, Eq. (20): ``t2 = sigma^0.062 (v0_1/v_T1)^1.12 t1``."""
    return (
        np.power(sigma, EQ20_SIGMA_EXPONENT)
        * np.power(np.asarray(v0_1) / np.asarray(v_t_1), EQ20_V0_EXPONENT)
        * t_max_1
    )


def a_max_k_scaled(a_max_1, rho_k_1, rho_k_2, exponent: float = EQ21_EXPONENT):
    """Peak deceleration of a design with another rho K at the same W and v0, Eq. (21).

    ``a2 = a1 (rho2 K2 / (rho1 K1))^0.332``.

    Parameters
    ----------
    a_max_1 : float or array  Peak deceleration of design 1 [m/s^2 or g].
    rho_k_1, rho_k_2 : float or array  Products density x K of designs 1 and 2 [kg/m^3].
    exponent : float  The a_max exponent of R_p (default: Eq. 11's 0.332).
    """
    return np.asarray(a_max_1) * np.power(np.asarray(rho_k_2) / np.asarray(rho_k_1), exponent)


def t_max_k_scaled(t_max_1, rho_k_1, rho_k_2, exponent: float = EQ22_EXPONENT):
    """Time of the peak of a design with another rho K at the same W and v0, Eq. (22).

    ``t2 = t1 (rho1 K1 / (rho2 K2))^0.354``.
    """
    return np.asarray(t_max_1) * np.power(np.asarray(rho_k_1) / np.asarray(rho_k_2), exponent)
