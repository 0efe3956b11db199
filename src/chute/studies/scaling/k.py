"""Scaling with the spreading-rate constant K at fixed W and v0 (the paper's Eqs. 21-22).

Given a_max and t_max of design 1 (measured or simulated), predict those of design 2 that differs
by its product rho K:

- ``"power_law"``: ``a2 = a1 (rho2 K2/(rho1 K1))^0.332``, ``t2 = t1 (rho1 K1/(rho2 K2))^0.354``;
- ``"simulation"``: the exact IPM ratio, solving both full designs (same W, v0, Sigma0, Sigma_f;
  a change of rho also changes Z0 = rho Sigma0 v0^2/(2W), which the power law ignores), applied to
  design 1's a_max and t_max.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from chute import budget
from chute.core import scaling
from chute.core.constants import G0
from chute.core.records import json_fields
from chute.core.solve import IPMParameters, solve_ipm
from chute.errors import check_positive


@dataclass(frozen=True)
class KScalingResult:
    """Prediction for design 2 from design 1 by one method.

    Attributes
    ----------
    method : str  ``"power_law"`` (Eqs. 21-22) or ``"simulation"``.
    rho_k_ratio : float  (rho2 K2) / (rho1 K1) [-].
    a_max_1_g, t_max_1 : float  Design 1's peak deceleration [g] and time of peak [s].
    a_max_2_g, t_max_2 : float  Predicted design 2 values [g], [s].
    a_max_ratio, t_max_ratio : float  Design 2 over design 1 [-].
    """

    method: str
    rho_k_ratio: float
    a_max_1_g: float
    t_max_1: float
    a_max_2_g: float
    t_max_2: float
    a_max_ratio: float
    t_max_ratio: float

    def to_dict(self) -> dict:
        """Plain dictionary (for JSON)."""
        return dict(self.__dict__)


def k_scaling_power_law(
    a_max_1_g: float, t_max_1: float, rho_1: float, k_1: float, rho_2: float, k_2: float
) -> KScalingResult:
    """Eqs. (21)-(22): design 2's a_max and t_max from design 1's, at fixed W and v0.

    Parameters
    ----------
    a_max_1_g : float  Peak deceleration of design 1 [g].
    t_max_1 : float  Time of the peak of design 1 [s].
    rho_1, rho_2 : float  Air densities [kg/m^3].
    k_1, k_2 : float  Spreading-rate constants [-].
    """
    a1, t1 = check_positive("a_max", a_max_1_g), check_positive("t_max", t_max_1)
    rk1 = check_positive("density", rho_1) * check_positive("k", k_1)
    rk2 = check_positive("density2", rho_2) * check_positive("k2", k_2)
    a2 = float(scaling.a_max_k_scaled(a1, rk1, rk2))
    t2 = float(scaling.t_max_k_scaled(t1, rk1, rk2))
    return KScalingResult("power_law", rk2 / rk1, a1, t1, a2, t2, a2 / a1, t2 / t1)


def k_scaling_simulation(
    params_1: IPMParameters,
    density_2: float | None = None,
    k_2: float | None = None,
    a_max_1_g: float | None = None,
    t_max_1: float | None = None,
    rtol: float = 1e-10,
) -> KScalingResult:
    """Exact K (and rho) scaling by solving both designs; same W, mass, v0, Sigma0, Sigma_f.

    Parameters
    ----------
    params_1 : IPMParameters  Design 1 [SI].
    density_2 : float, optional  Air density of design 2 [kg/m^3] (default: design 1's).
    k_2 : float, optional  K of design 2 [-] (default: design 1's).
    a_max_1_g, t_max_1 : float, optional
        Measured a_max [g] and t_max [s] of design 1; the simulated ratios are applied to them.
        Default: design 1's simulated values.
    """
    rho_2 = params_1.density if density_2 is None else check_positive("density2", density_2)
    kk_2 = params_1.k if k_2 is None else check_positive("k2", k_2)
    params_2 = replace(params_1, density=rho_2, k=kk_2)
    s1 = solve_ipm(params_1, rtol=rtol, n_samples=2, deadline=budget.solve_deadline())
    s2 = solve_ipm(params_2, rtol=rtol, n_samples=2, deadline=budget.solve_deadline())
    ar, tr = s2.a_max / s1.a_max, s2.t_max / s1.t_max
    a1 = s1.a_max / G0 if a_max_1_g is None else check_positive("a_max", a_max_1_g)
    t1 = s1.t_max if t_max_1 is None else check_positive("t_max", t_max_1)
    rkr = (rho_2 * kk_2) / (params_1.density * params_1.k)
    return KScalingResult("simulation", rkr, a1, t1, a1 * ar, t1 * tr, ar, tr)


@dataclass(frozen=True)
class KScalingStudy:
    """Design 2's a_max and t_max from design 1's at another rho K (``chute k-scaling``).

    Attributes
    ----------
    design_1 : str  ``"measured"`` or ``"simulated design 1"``.
    k1, k2 : float  K of designs 1 and 2 [-].
    density1, density2 : float  Air densities [kg/m^3].
    results : tuple of KScalingResult  Power law, then (unless left out) simulation.
    warnings : tuple of str  Inputs outside their usual range.
    """

    design_1: str
    k1: float
    k2: float
    density1: float
    density2: float
    results: tuple[KScalingResult, ...]
    warnings: tuple[str, ...] = ()

    def to_dict(self) -> dict:
        """The JSON of ``chute k-scaling --json``."""
        return json_fields(self)

    def to_frame(self):
        """One row a method (pandas)."""
        import pandas as pd

        return pd.DataFrame([r.to_dict() for r in self.results])


def k_scaling_study(
    a_max_g=None,
    t_max=None,
    k2=None,
    density2=None,
    altitude2=None,
    no_simulation: bool = False,
    **scenario,
) -> KScalingStudy:
    """Predict design 2 (another K and/or density, same W and v0) from design 1.

    Parameters
    ----------
    a_max_g : float, optional  Measured peak deceleration of design 1 [g] (with ``t_max``).
    t_max : quantity, optional  Measured time of that peak [e.g. "0.46 s"].
    k2 : float, optional  K of design 2 [-] (default: design 1's).
    density2, altitude2 : quantity, optional  Air density of design 2, or its ISA altitude.
    no_simulation : bool  The power law (Eqs. 21-22) only.
    **scenario  Design 1: keywords of :func:`chute.scenario.resolve_inputs`; without a
        measured a_max and t_max, design 1 is simulated.
    """
    from chute.core import envelope
    from chute.errors import InputError, ModelError
    from chute.scenario import resolve_inputs
    from chute.units import parse_dimensionless, parse_g, parse_quantity

    inputs = resolve_inputs(**scenario)
    p1 = inputs.params
    kk2 = p1.k if k2 is None else parse_dimensionless(k2, "k2")
    rho2 = p1.density
    if density2 is not None and altitude2 is not None:
        raise InputError("altitude2", "give either density2 or altitude2, not both")
    if density2 is not None:
        rho2 = parse_quantity(density2, "density2", "density")
    elif altitude2 is not None:
        from chute.core.atmosphere import isa_density

        try:
            rho2 = isa_density(parse_quantity(altitude2, "altitude2", "length"))
        except ValueError as exc:
            raise InputError("altitude2", str(exc)) from None
    field2 = "density2" if altitude2 is None else "altitude2"
    warnings = list(inputs.warnings)
    warnings += envelope.check_all({"k": (kk2, "k2"), "density": (rho2, field2)})
    if (a_max_g is None) != (t_max is None):
        raise InputError("a_max_g", "give both a_max_g and t_max (measured), or neither")
    if a_max_g is not None:
        a1 = parse_g(a_max_g, "a_max_g", allow_number=True)  # "4.6 g" is 4.6 g0, not gram
        t1 = parse_quantity(t_max, "t_max", "time")
        source = "measured"
        if not a1 > 0.0:
            raise InputError("a_max_g", f"a peak deceleration must be > 0 g, got {a1:g}")
        if not 0.0 < t1 <= 100.0:
            raise InputError("t_max", f"must be > 0 s and <= 100 s, got {t1:g} s")
    else:
        s1 = solve_ipm(p1, n_samples=2, deadline=budget.solve_deadline())
        a1, t1, source = s1.a_max / G0, s1.t_max, "simulated design 1"
        if s1.accelerating_throughout:
            raise ModelError(
                "design 1 has no opening shock (the payload accelerates throughout slider "
                "descent): nothing to scale"
            )
    results = [k_scaling_power_law(a1, t1, p1.density, p1.k, rho2, kk2)]
    if not no_simulation:
        results.append(k_scaling_simulation(p1, rho2, kk2, a1, t1))
    return KScalingStudy(source, p1.k, kk2, p1.density, rho2, tuple(results), tuple(warnings))
