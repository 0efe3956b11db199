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
from typing import ClassVar

from chute import budget
from chute.core import scaling
from chute.core.constants import G0
from chute.core.records import json_fields, with_legacy_keys
from chute.core.results import Renamed, Result, panel_axes
from chute.core.solve import IPMParameters, solve_ipm
from chute.errors import check_positive


@dataclass(frozen=True)
class KScalingResult:
    """Prediction for design 2 from design 1 by one method.

    Attributes
    ----------
    method : str  ``"power_law"`` (Eqs. 21-22) or ``"simulation"``.
    rho_k_ratio : float  (rho2 K2) / (rho1 K1) [-].
    a_max_1_g, t_max_1_s : float  Design 1's peak deceleration [g] and time of peak [s].
    a_max_2_g, t_max_2_s : float  Predicted design 2 values [g], [s].
    a_max_ratio, t_max_ratio : float  Design 2 over design 1 [-].

    ``t_max_1`` and ``t_max_2`` are the deprecated names of ``t_max_1_s`` and ``t_max_2_s`` (and
    their legacy JSON keys, kept beside them).
    """

    method: str
    rho_k_ratio: float
    a_max_1_g: float
    t_max_1_s: float
    a_max_2_g: float
    t_max_2_s: float
    a_max_ratio: float
    t_max_ratio: float

    t_max_1 = Renamed("t_max_1_s")  # the deprecated name, one release

    t_max_2 = Renamed("t_max_2_s")  # the deprecated name, one release

    def to_dict(self) -> dict:
        """Plain dictionary (for JSON), the legacy keys ``t_max_1``, ``t_max_2`` kept."""
        return with_legacy_keys(dict(self.__dict__), Renamed.names(type(self)))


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
    return KScalingResult(
        method="power_law", rho_k_ratio=rk2 / rk1, a_max_1_g=a1, t_max_1_s=t1, a_max_2_g=a2,
        t_max_2_s=t2, a_max_ratio=a2 / a1, t_max_ratio=t2 / t1,
    )  # fmt: skip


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
    ar, tr = s2.a_max / s1.a_max, s2.t_max_s / s1.t_max_s
    a1 = s1.a_max / G0 if a_max_1_g is None else check_positive("a_max", a_max_1_g)
    t1 = s1.t_max_s if t_max_1 is None else check_positive("t_max", t_max_1)
    rkr = (rho_2 * kk_2) / (params_1.density * params_1.k)
    return KScalingResult(
        method="simulation", rho_k_ratio=rkr, a_max_1_g=a1, t_max_1_s=t1, a_max_2_g=a1 * ar,
        t_max_2_s=t1 * tr, a_max_ratio=ar, t_max_ratio=tr,
    )  # fmt: skip


@dataclass(frozen=True)
class KScalingStudy(Result):
    """Design 2's a_max and t_max from design 1's at another rho K (``chute k-scaling``).

    Attributes
    ----------
    design_1 : str  ``"measured"`` or ``"simulated design 1"``.
    k1, k2 : float  K of designs 1 and 2 [-].
    density1_kg_m3, density2_kg_m3 : float  Air densities [kg/m^3] (``density1``,
        ``density2``: their deprecated names and legacy JSON keys, kept beside them).
    results : tuple of KScalingResult  Power law, then (unless left out) simulation.
    warnings : tuple of str  Inputs outside their usual range.
    """

    #: the panels of :meth:`plot`, main first
    PANELS: ClassVar[tuple[str, ...]] = ("a_max", "t_max")

    design_1: str
    k1: float
    k2: float
    density1_kg_m3: float
    density2_kg_m3: float
    results: tuple[KScalingResult, ...]
    warnings: tuple[str, ...] = ()

    density1 = Renamed("density1_kg_m3")  # the deprecated name, one release

    density2 = Renamed("density2_kg_m3")  # the deprecated name, one release

    def to_dict(self) -> dict:
        """The JSON of ``chute k-scaling --json`` (legacy keys ``density1``, ``density2`` kept)."""
        return with_legacy_keys(json_fields(self), Renamed.names(type(self)))

    def to_frame(self):
        """One row a method (pandas)."""
        import pandas as pd

        return pd.DataFrame([r.to_dict() for r in self.results])

    def plot(self, ax=None):
        """Design 1 and design 2 by each method: a_max [g] (main panel) and t_max [s], as bars.

        ``ax``: None (a new figure of both panels), one Axes (the a_max panel) or two Axes
        (:attr:`PANELS`). Returns what was drawn on.
        """
        axs, drawn = panel_axes(ax, self.PANELS, figsize=(9.0, 4.0))
        labels = ["design 1"] + [f"design 2, {r.method.replace('_', ' ')}" for r in self.results]
        r0 = self.results[0]
        values = (
            (axs[0], [r0.a_max_1_g] + [r.a_max_2_g for r in self.results], "a_max [g]"),
            (axs[1], [r0.t_max_1_s] + [r.t_max_2_s for r in self.results], "t_max [s]"),
        )
        rk1, rk2 = self.density1_kg_m3 * self.k1, self.density2_kg_m3 * self.k2
        for a, ys, ylabel in values:
            if a is None:
                continue
            a.bar(range(len(ys)), ys, color=[f"C{i}" for i in range(len(ys))])
            a.set_xticks(range(len(ys)), labels, fontsize="small", rotation=15)
            a.set_ylabel(ylabel)
            a.set_title(f"rho K {rk1:.4g} -> {rk2:.4g} kg/m^3 ({self.design_1})", fontsize=9)
            a.grid(True, axis="y", alpha=0.3)
        return drawn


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
        a1, t1, source = s1.a_max / G0, s1.t_max_s, "simulated design 1"
        if s1.accelerating_throughout:
            raise ModelError(
                "design 1 has no opening shock (the payload accelerates throughout slider "
                "descent): nothing to scale"
            )
    results = [k_scaling_power_law(a1, t1, p1.density, p1.k, rho2, kk2)]
    if not no_simulation:
        results.append(k_scaling_simulation(p1, rho2, kk2, a1, t1))
    return KScalingStudy(
        design_1=source, k1=p1.k, k2=kk2, density1_kg_m3=p1.density, density2_kg_m3=rho2,
        results=tuple(results), warnings=tuple(warnings),
    )  # fmt: skip
