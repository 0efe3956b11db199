"""The IPM side by side with the classical opening-load methods, and what the opening does to
the jumper (issue 11). Library entry point of ``chute compare``: :func:`compare`.

For one scenario (the inputs of ``chute simulate``):

- **ipm**: the IPM slider-descent solve (Eqs. 1 and 6);
- **pflanz**: Pflanz's X1 (no gravity, drag area from zero as (t/t_f)^j), F = X1 q_s (CdS)_0;
- **knacke**: F = C_x X1 q_s (CdS)_0 with Knacke's C_x of the chosen canopy type;
- **power_law**: Sigma(t) = Sigma0 + (Sigma_f - Sigma0)(t/t_f)^j solved with gravity.

The classical methods start where the IPM starts (start of slider descent, speed v_s = v0, from
Sigma0 for the power law) and use (CdS)_0 = Sigma_f, the IPM's drag area at the end of slider
descent, as the full-open drag area; the fill time is Knacke's ``t_f = n D_0 / v_s`` with D_0 the
nominal diameter of the canopy area. ``opening_time_s`` of each method is the duration of the
inflation it models (start of slider descent to full drag area); the ``human`` opening time is
from line stretch (adds t_ep when the scenario gives v_ff and t_ep).

**Equivalent classical constants of the IPM solution**: ``n_fill = t_f,IPM v0 / D_0`` (the fill
constant giving the IPM's fill time), ``j`` such that the power-law ODE with that fill time peaks
at the IPM's t_max, and ``c_x`` such that Knacke's formula with X1(A, j) gives the IPM's peak force.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from chute.core.constants import G0
from chute.core.solve import IPMSolution, solve_ipm
from chute.errors import InputError
from chute.methods.human import ONSET_FILTER_HZ, HumanMetrics, model_opening_human
from chute.methods.knacke import (
    RAM_AIR_ENTRY,
    RAM_AIR_J,
    CanopyEntry,
    canopy_entry,
    fill_time,
    knacke_force,
    nominal_diameter,
)
from chute.methods.pflanz import mass_ratio, opening_load_factor, pflanz_force, tau_peak
from chute.methods.power_law import PowerLawSolution, solve_power_law
from chute.scenario import ResolvedInputs
from chute.studies.measured import MeasuredOpening

METHOD_NAMES = ("ipm", "pflanz", "knacke", "power_law")


@dataclass(frozen=True)
class MethodResult:
    """One method's answer for the scenario.

    Attributes
    ----------
    name : str  "ipm", "pflanz", "knacke" or "power_law".
    a_max_g : float  Peak deceleration [g].
    t_max_s : float  Time of the peak since the start of slider descent [s].
    opening_time_s : float  Duration of the modelled inflation (start of slider descent to full
        drag area) [s].
    force_n : float  Peak drag force m (a_max + g) [N].
    assumptions : tuple of str  What the method assumes here.
    human : HumanMetrics or None  Human-factors metrics (methods with a time history).
    t : ndarray or None  Time since the start of slider descent [s] (history methods).
    a_g : ndarray or None  Deceleration [g].
    """

    name: str
    a_max_g: float
    t_max_s: float
    opening_time_s: float
    force_n: float
    assumptions: tuple[str, ...]
    human: HumanMetrics | None = None
    t: np.ndarray | None = field(default=None, repr=False)
    a_g: np.ndarray | None = field(default=None, repr=False)

    def to_dict(self) -> dict:
        """JSON-ready: the issue's keys plus ``human`` (null without a history)."""
        return {
            "name": self.name,
            "a_max_g": self.a_max_g,
            "t_max_s": self.t_max_s,
            "opening_time_s": self.opening_time_s,
            "force_n": self.force_n,
            "assumptions": list(self.assumptions),
            "human": None if self.human is None else self.human.to_dict(),
        }


@dataclass(frozen=True)
class EquivalentConstants:
    """Classical constants that reproduce the IPM's fill time, t_max and peak force.

    Attributes
    ----------
    n_fill : float  Fill constant n = t_f v0 / D_0 [-].
    c_x : float  Opening-force coefficient reproducing the IPM's peak force with X1(A, j) [-].
    j : float  Growth exponent whose power-law solve peaks at the IPM's t_max [-] (nan if none).
    mass_ratio : float  Pflanz's A at the IPM's fill time [-].
    x1 : float  X1(A, j) [-].
    power_law_a_max_g : float  Peak of the power-law solve with (n_fill, j) [g].
    notes : tuple of str  Why a value is missing, if one is.
    """

    n_fill: float
    c_x: float
    j: float
    mass_ratio: float
    x1: float
    power_law_a_max_g: float
    notes: tuple[str, ...] = ()

    def to_dict(self) -> dict:
        """JSON-ready."""
        return {
            "n_fill": self.n_fill,
            "c_x": self.c_x,
            "j": self.j,
            "mass_ratio": self.mass_ratio,
            "x1": self.x1,
            "power_law_a_max_g": self.power_law_a_max_g,
            "notes": list(self.notes),
        }


@dataclass(frozen=True)
class Comparison:
    """Result of :func:`compare`.

    Attributes
    ----------
    inputs : ResolvedInputs  The scenario.
    solution : IPMSolution  The IPM solve.
    methods : tuple of MethodResult  ipm, pflanz, knacke, power_law (in that order).
    equivalent : EquivalentConstants  The IPM's classical constants.
    human : HumanMetrics  Human-factors metrics of the IPM opening.
    classical : dict  The classical inputs used (D_0, n, C_x, j, t_f, A, X1, ...).
    power_law : PowerLawSolution  The power-law solve.
    measured : MeasuredOpening or None  The measured opening, when a file was given.
    """

    inputs: ResolvedInputs
    solution: IPMSolution
    methods: tuple[MethodResult, ...]
    equivalent: EquivalentConstants
    human: HumanMetrics
    classical: dict
    power_law: PowerLawSolution = field(repr=False)
    measured: MeasuredOpening | None = None

    def method(self, name: str) -> MethodResult:
        """The result of one method by name."""
        return next(m for m in self.methods if m.name == name)

    def to_dict(self) -> dict:
        """The ``chute compare --json`` object."""
        return {
            "canopy": self.inputs.canopy,
            "methods": [m.to_dict() for m in self.methods],
            "equivalent": self.equivalent.to_dict(),
            "human": self.human.to_dict(),
            "human_details": self.human.details_dict(),
            "classical_inputs": dict(self.classical),
            "measured": None if self.measured is None else self.measured.to_dict(),
        }


def history_human(inputs: ResolvedInputs, t, v, a, sigma, **kwargs) -> HumanMetrics:
    """Human metrics of a modelled slider-descent history of this scenario (see
    :func:`chute.methods.human.model_opening_human`)."""
    return model_opening_human(inputs.params, inputs.v_ff, inputs.t_ep, t, v, a, sigma, **kwargs)


def equivalent_j(inputs: ResolvedInputs, t_f: float, t_max: float) -> float:
    """Growth exponent j whose power-law solve (fill time t_f) peaks at t_max; nan if none in
    [0.2, 20]."""
    from scipy.optimize import brentq

    p = inputs.params

    def gap(j):
        s = solve_power_law(
            p.weight, p.density, p.v0, p.sigma0, p.sigma_f, t_f, j, p.mass, rtol=1e-10, n_samples=2
        )
        return s.t_max / t_f - t_max / t_f

    lo, hi = 0.2, 20.0
    g_lo, g_hi = gap(lo), gap(hi)
    if not (g_lo < 0.0 < g_hi):
        return math.nan
    return float(brentq(gap, lo, hi, xtol=1e-10, rtol=1e-12))


def compare(
    inputs: ResolvedInputs,
    *,
    area: float | None = None,
    canopy_type: str = "ram-air",
    n_fill: float | None = None,
    j: float | None = None,
    c_x: float | None = None,
    fill_fraction: float = 1.0,
    onset_filter_hz: float = ONSET_FILTER_HZ,
    limit_opening_time: float | None = None,
    limit_altitude_loss: float | None = None,
    measured: MeasuredOpening | None = None,
) -> Comparison:
    """Solve the scenario with every method, find the IPM's equivalent constants.

    Parameters
    ----------
    inputs : ResolvedInputs  The scenario (:func:`chute.simulation.resolve_inputs`).
    area : float, optional  Canopy area S_0 for D_0 [m^2] (default: the catalog canopy's area).
    canopy_type : str  Knacke table entry ("ram-air" uses the flat circular entry, an assumption).
    n_fill : float, optional  Fill constant n [-] (default: the table's).
    j : float, optional  Growth exponent [-] (default: the table's; 2 for ram-air).
    c_x : float, optional  Opening-force coefficient [-] (default: the table's).
    fill_fraction : float  End of opening for the human metrics: Sigma = fraction x Sigma_f [-].
    onset_filter_hz : float  Cutoff of the filtered onset rate [Hz].
    limit_opening_time, limit_altitude_loss : float, optional  User limits [s], [m].
    measured : MeasuredOpening, optional  A measured opening to put beside the models.
    """
    from chute.catalog import get_canopy

    p = inputs.params
    m, g = p.total_mass, p.g
    entry: CanopyEntry = canopy_entry(canopy_type)
    ram_air = canopy_type.strip().lower() in ("ram-air", "ram air", "ramair")
    s_area = get_canopy(inputs.canopy).area_m2 if area is None else float(area)
    d0 = nominal_diameter(s_area)
    n_used = entry.n_fill if n_fill is None else float(n_fill)
    if n_used is None:
        raise InputError("--n-fill", f"the table has no fill constant for {entry.name}: give one")
    j_used = (RAM_AIR_J if ram_air else entry.j) if j is None else float(j)
    cx_used = entry.c_x if c_x is None else float(c_x)
    v_s, q_s, cds = p.v0, 0.5 * p.density * p.v0**2, p.sigma_f
    t_f = fill_time(n_used, d0, v_s)
    a_ratio = mass_ratio(m, p.density, cds, v_s, t_f)
    x1 = opening_load_factor(a_ratio, j_used)
    t_pk = tau_peak(a_ratio, j_used) * t_f

    common = (
        f"starts at the start of slider descent: v_s = v0 = {v_s:.4g} m/s, q_s = {q_s:.5g} Pa",
        f"(CdS)_0 = Sigma_f = {cds:.4g} m^2 (the IPM's drag area at the end of slider descent, "
        "which already holds the C_D(t_f) overshoot)",
        f"t_f = n D_0 / v_s = {n_used:g} x {d0:.4g} m / {v_s:.4g} m/s = {t_f:.4g} s "
        f"(D_0 = sqrt(4 S_0/pi), S_0 = {s_area:.4g} m^2)",
    )
    table = (
        f"Knacke table entry '{entry.name}'"
        + (" used for a ram-air canopy (assumption)" if ram_air else "")
        + f": C_x {entry.c_x:g}, n {entry.n_fill}; {entry.source}"
    )
    n_note = "n from --n-fill" if n_fill is not None else f"n = {n_used:g} from the table"

    sol = solve_ipm(p)
    ipm_h = history_human(
        inputs,
        sol.t,
        sol.v,
        sol.a,
        sol.sigma,
        fill_fraction=fill_fraction,
        onset_filter_hz=onset_filter_hz,
        limit_opening_time=limit_opening_time,
        limit_altitude_loss=limit_altitude_loss,
    )
    ipm = MethodResult(
        "ipm",
        sol.a_max_g,
        sol.t_max,
        sol.t_f,
        m * (sol.a_max + g),
        (
            "Potvin's IPM slider-descent stage (Eqs. 1 and 6), vertical descent, no added mass",
            f"K = {p.k:.5g}, Sigma0 = {p.sigma0:.4g} m^2 -> Sigma_f = {p.sigma_f:.4g} m^2",
        ),
        ipm_h,
        sol.t,
        sol.a_g,
    )
    f_pf = pflanz_force(x1, p.density, v_s, cds)
    pflanz = MethodResult(
        "pflanz",
        (f_pf / m - g) / G0,
        t_pk,
        t_f,
        f_pf,
        (
            f"Pflanz: no gravity during the fill, drag area from zero as (t/t_f)^j, j = {j_used:g}",
            f"A = 2m/(rho (CdS)_0 v_s t_f) = {a_ratio:.4g}, X1 = {x1:.4g}; C_x = 1",
            "a_max = F/m - g; t_max = Pflanz's tau* t_f",
            "X1 from the closed form of these assumptions; Knacke's Fig. 5-51 chart reads lower "
            "(up to ~40 % for j = 2; see docs/methods.md)",
            *common,
            n_note,
        ),
    )
    f_kn = knacke_force(cx_used, x1, p.density, v_s, cds)
    knacke = MethodResult(
        "knacke",
        (f_kn / m - g) / G0,
        t_pk,
        t_f,
        f_kn,
        (
            f"Knacke: F = C_x X1 q_s (CdS)_0, C_x = {cx_used:g}"
            + (" (from --c-x)" if c_x is not None else ""),
            table,
            f"X1 = {x1:.4g} from Pflanz (A = {a_ratio:.4g}, j = {j_used:g}); t_max as Pflanz",
            *common,
            n_note,
        ),
    )
    pl = solve_power_law(p.weight, p.density, v_s, p.sigma0, p.sigma_f, t_f, j_used, p.mass)
    pl_h = history_human(
        inputs,
        pl.t,
        pl.v,
        pl.a,
        pl.sigma,
        fill_fraction=fill_fraction,
        onset_filter_hz=onset_filter_hz,
        limit_opening_time=limit_opening_time,
        limit_altitude_loss=limit_altitude_loss,
    )
    power = MethodResult(
        "power_law",
        pl.a_max_g,
        pl.t_max,
        pl.t_f,
        m * (pl.a_max + g),
        (
            f"Sigma(t) = Sigma0 + (Sigma_f - Sigma0)(t/t_f)^j, j = {j_used:g}, solved with gravity",
            f"Sigma0 = {p.sigma0:.4g} m^2 (the IPM's), vertical descent, no added mass",
            *common,
            n_note,
        ),
        pl_h,
        pl.t,
        pl.a_g,
    )
    equivalent = _equivalent(inputs, sol, d0)
    classical = {
        "canopy_type": entry.name if not ram_air else f"ram-air (as {RAM_AIR_ENTRY})",
        "area_m2": s_area,
        "d0_m": d0,
        "n_fill": n_used,
        "c_x": cx_used,
        "j": j_used,
        "t_f_s": t_f,
        "v_s_m_s": v_s,
        "q_s_pa": q_s,
        "cds_full_m2": cds,
        "mass_ratio": a_ratio,
        "x1": x1,
        "table_source": entry.source,
    }
    return Comparison(
        inputs, sol, (ipm, pflanz, knacke, power), equivalent, ipm_h, classical, pl, measured
    )


def _equivalent(inputs: ResolvedInputs, sol: IPMSolution, d0: float) -> EquivalentConstants:
    p = inputs.params
    m = p.total_mass
    notes = []
    n_eq = sol.t_f * p.v0 / d0
    j_eq = equivalent_j(inputs, sol.t_f, sol.t_max)
    if math.isnan(j_eq):
        notes.append(
            f"no j in [0.2, 20] puts the power-law peak at the IPM's t_max/t_f = "
            f"{sol.t_max / sol.t_f:.4g} (peak at the {sol.a_max_location})"
        )
        return EquivalentConstants(
            n_eq, math.nan, math.nan, math.nan, math.nan, math.nan, tuple(notes)
        )
    a_eq = mass_ratio(m, p.density, p.sigma_f, p.v0, sol.t_f)
    x1 = opening_load_factor(a_eq, j_eq)
    f_ipm = m * (sol.a_max + p.g)
    cx_eq = f_ipm / (x1 * 0.5 * p.density * p.v0**2 * p.sigma_f)
    pl = solve_power_law(p.weight, p.density, p.v0, p.sigma0, p.sigma_f, sol.t_f, j_eq, p.mass)
    return EquivalentConstants(n_eq, cx_eq, j_eq, a_eq, x1, pl.a_max_g, tuple(notes))
