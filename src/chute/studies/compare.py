"""The IPM side by side with the classical opening-load methods, and what the opening does to
the jumper (issue 11). Library entry points of ``chute compare``: :func:`compare` (SI inputs)
and :func:`comparison` (quantities with units; the work of :func:`chute.api.compare`).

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
from typing import Any, TypedDict

import numpy as np

from chute.core.constants import G0
from chute.core.records import JsonRecord
from chute.core.results import Result, one_axes
from chute.core.solve import IPMSolution, solve_ipm
from chute.errors import InputError, check_positive
from chute.methods.human import (
    HumanMetrics,
    HumanSettings,
    legacy_human_keywords,
    model_opening_human,
)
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
from chute.units import parse_dimensionless, parse_mass, parse_quantity

METHOD_NAMES = ("ipm", "pflanz", "knacke", "power_law")


@dataclass(frozen=True)
class MethodResult(JsonRecord):
    """One method's answer for the scenario; ``to_dict()``: the issue's keys plus ``human``
    (null without a history).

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


@dataclass(frozen=True)
class EquivalentConstants(JsonRecord):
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


@dataclass(frozen=True)
class Comparison(Result):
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
            "canopy": self.inputs.label,
            "label": self.inputs.label,
            "methods": [m.to_dict() for m in self.methods],
            "equivalent": self.equivalent.to_dict(),
            "human": self.human.to_dict(),
            "human_details": self.human.details_dict(),
            "classical_inputs": dict(self.classical),
            "measured": None if self.measured is None else self.measured.to_dict(),
        }

    def to_frame(self):
        """One row a method (ipm, pflanz, knacke, power_law, then ``measured`` when a record was
        given), indexed by name: a_max_g [g], t_max_s [s], opening_time_s [s], force_n [N]."""
        import pandas as pd

        rows = [(m.name, m.a_max_g, m.t_max_s, m.opening_time_s, m.force_n) for m in self.methods]
        if self.measured is not None:
            mm = self.measured
            rows.append(("measured", mm.a_max_g, mm.t_max_s, mm.opening_time_s, mm.force_n))
        columns = ["method", "a_max_g", "t_max_s", "opening_time_s", "force_n"]
        return pd.DataFrame(rows, columns=columns).set_index("method")

    def plot(self, ax=None):
        """a(t) [g] of the IPM and the power law, the Pflanz and Knacke peaks and the measured
        opening on ``ax`` (one Axes; new if None); returns the Axes
        (:func:`chute.plotting.compare.plot_comparison`)."""
        from chute.plotting.compare import plot_comparison

        return plot_comparison(self, ax=one_axes(ax, figsize=(8.0, 5.0)))

    def figure(self):
        """The figure of :meth:`save` and ``chute compare --plot``: :meth:`plot` with the IPM's
        human-factors metrics in a footer."""
        from chute.plotting.compare import comparison_figure

        return comparison_figure(self)


@legacy_human_keywords
def history_human(
    inputs: ResolvedInputs,
    t,
    v,
    a,
    sigma,
    *,
    fill_fraction: float = 1.0,
    human_settings: HumanSettings | None = None,
) -> HumanMetrics:
    """Human metrics of a modelled slider-descent history of this scenario (see
    :func:`chute.methods.human.model_opening_human`, whose deprecated keywords work here too)."""
    return model_opening_human(
        inputs.params, inputs.v_ff, inputs.t_ep, t=t, v=v, a=a, sigma=sigma,
        fill_fraction=fill_fraction, human_settings=human_settings,
    )  # fmt: skip


def equivalent_j(inputs: ResolvedInputs, t_f: float, t_max: float) -> float:
    """Growth exponent j whose power-law solve (fill time t_f) peaks at t_max; nan if none in
    [0.2, 20]."""
    from scipy.optimize import brentq

    p = inputs.params

    def gap(j):
        s = solve_power_law(
            p.weight, p.density, p.v0, p.sigma0, p.sigma_f, t_f, j, p.mass, rtol=1e-10, n_samples=2
        )
        return s.t_max_s / t_f - t_max / t_f

    lo, hi = 0.2, 20.0
    g_lo, g_hi = gap(lo), gap(hi)
    if not (g_lo < 0.0 < g_hi):
        return math.nan
    return float(brentq(gap, lo, hi, xtol=1e-10, rtol=1e-12))


@dataclass(frozen=True)
class _Classical:
    """The classical methods' inputs for one scenario (see :func:`_classical`)."""

    entry: CanopyEntry
    ram_air: bool
    area: float
    d0: float
    n_fill: float
    c_x: float
    j: float
    t_f: float
    v_s: float
    q_s: float
    cds: float
    mass_ratio: float
    x1: float
    t_peak: float
    n_given: bool
    c_x_given: bool

    def to_dict(self) -> dict:
        """The ``classical_inputs`` object of ``chute compare --json``."""
        entry = self.entry
        return {
            "canopy_type": entry.name if not self.ram_air else f"ram-air (as {RAM_AIR_ENTRY})",
            "area_m2": self.area,
            "d0_m": self.d0,
            "n_fill": self.n_fill,
            "c_x": self.c_x,
            "j": self.j,
            "t_f_s": self.t_f,
            "v_s_m_s": self.v_s,
            "q_s_pa": self.q_s,
            "cds_full_m2": self.cds,
            "mass_ratio": self.mass_ratio,
            "x1": self.x1,
            "table_source": entry.source,
        }

    def shared_assumptions(self) -> tuple[str, ...]:
        """What every classical method assumes here (the last lines of their assumptions)."""
        n_note = "n from --n-fill" if self.n_given else f"n = {self.n_fill:g} from the table"
        return (
            f"starts at the start of slider descent: v_s = v0 = {self.v_s:.4g} m/s, "
            f"q_s = {self.q_s:.5g} Pa",
            f"(CdS)_0 = Sigma_f = {self.cds:.4g} m^2 (the IPM's drag area at the end of slider "
            "descent, which already holds the C_D(t_f) overshoot)",
            f"t_f = n D_0 / v_s = {self.n_fill:g} x {self.d0:.4g} m / {self.v_s:.4g} m/s = "
            f"{self.t_f:.4g} s (D_0 = sqrt(4 S_0/pi), S_0 = {self.area:.4g} m^2)",
            n_note,
        )

    def table_note(self) -> str:
        """Which Knacke table entry the methods use."""
        entry = self.entry
        return (
            f"Knacke table entry '{entry.name}'"
            + (" used for a ram-air canopy (assumption)" if self.ram_air else "")
            + f": C_x {entry.c_x:g}, n {entry.n_fill}; {entry.source}"
        )


def _classical(
    inputs: ResolvedInputs,
    area: float | None,
    canopy_type: str,
    n_fill: float | None,
    j: float | None,
    c_x: float | None,
) -> _Classical:
    """The Knacke table entry, D_0, n, j, C_x, t_f, A, X1 and tau* t_f of the scenario."""
    p = inputs.params
    entry: CanopyEntry = canopy_entry(canopy_type)
    ram_air = canopy_type.strip().lower() in ("ram-air", "ram air", "ramair")
    # the canopy's planform area S: given (area), scaled, or the catalog canopy's
    s_area = float(area) if area is not None else inputs.area
    if s_area is None:
        from chute.catalog import get_canopy

        s_area = get_canopy(inputs.reference or inputs.label).area_m2
    d0 = nominal_diameter(s_area)
    n_used = entry.n_fill if n_fill is None else float(n_fill)
    if n_used is None:
        raise InputError("n_fill", f"the table has no fill constant for {entry.name}: give one")
    j_used = (RAM_AIR_J if ram_air else entry.j) if j is None else float(j)
    cx_used = entry.c_x if c_x is None else float(c_x)
    v_s, q_s, cds = p.v0, 0.5 * p.density * p.v0**2, p.sigma_f
    t_f = fill_time(n_used, d0, v_s)
    if not (math.isfinite(t_f) and t_f > 0.0):
        raise InputError(
            "n_fill",
            f"gives a fill time t_f = n D_0 / v_s = {t_f:g} s (n = {n_used:g}), not a finite "
            "positive time",
        )
    a_ratio = mass_ratio(p.total_mass, p.density, cds, v_s, t_f)
    x1 = opening_load_factor(a_ratio, j_used)
    t_pk = tau_peak(a_ratio, j_used) * t_f
    return _Classical(
        entry,
        ram_air,
        s_area,
        d0,
        n_used,
        cx_used,
        j_used,
        t_f,
        v_s,
        q_s,
        cds,
        a_ratio,
        x1,
        t_pk,
        n_fill is not None,
        c_x is not None,
    )


def _ipm_method(inputs: ResolvedInputs, sol: IPMSolution, human: HumanMetrics) -> MethodResult:
    """The IPM row: the slider-descent solve itself."""
    p = inputs.params
    return MethodResult(
        "ipm",
        sol.a_max_g,
        sol.t_max_s,
        sol.t_f_s,
        p.total_mass * (sol.a_max + p.g),
        (
            "Potvin's IPM slider-descent stage (Eqs. 1 and 6), vertical descent, no added mass",
            f"K = {p.k:.5g}, Sigma0 = {p.sigma0:.4g} m^2 -> Sigma_f = {p.sigma_f:.4g} m^2",
        ),
        human,
        sol.t,
        sol.a_g,
    )


def _peak_method(
    name: str, inputs: ResolvedInputs, cl: _Classical, force: float, notes: tuple[str, ...]
) -> MethodResult:
    """The row of a classical peak formula (no history): a_max = F/m - g at Pflanz's t_max, the
    fill time as the opening time, ``notes`` then the assumptions the methods share."""
    p = inputs.params
    return MethodResult(
        name,
        (force / p.total_mass - p.g) / G0,
        cl.t_peak,
        cl.t_f,
        force,
        (*notes, *cl.shared_assumptions()),
    )


def _pflanz_method(inputs: ResolvedInputs, cl: _Classical) -> MethodResult:
    """Pflanz's X1 row (a peak, no history)."""
    force = pflanz_force(cl.x1, inputs.params.density, cl.v_s, cl.cds)
    notes = (
        f"Pflanz: no gravity during the fill, drag area from zero as (t/t_f)^j, j = {cl.j:g}",
        f"A = 2m/(rho (CdS)_0 v_s t_f) = {cl.mass_ratio:.4g}, X1 = {cl.x1:.4g}; C_x = 1",
        "a_max = F/m - g; t_max = Pflanz's tau* t_f",
        "X1 from the closed form of these assumptions; Knacke's Fig. 5-51 chart reads lower "
        "(up to ~40 % for j = 2; see docs/methods.md)",
    )
    return _peak_method("pflanz", inputs, cl, force, notes)


def _knacke_method(inputs: ResolvedInputs, cl: _Classical) -> MethodResult:
    """Knacke's C_x X1 row (a peak, no history)."""
    force = knacke_force(cl.c_x, cl.x1, inputs.params.density, cl.v_s, cl.cds)
    notes = (
        f"Knacke: F = C_x X1 q_s (CdS)_0, C_x = {cl.c_x:g}"
        + (" (from --c-x)" if cl.c_x_given else ""),
        cl.table_note(),
        f"X1 = {cl.x1:.4g} from Pflanz (A = {cl.mass_ratio:.4g}, j = {cl.j:g}); t_max as Pflanz",
    )
    return _peak_method("knacke", inputs, cl, force, notes)


def _power_law_method(
    inputs: ResolvedInputs, cl: _Classical, *, fill_fraction: float, human_settings: HumanSettings
) -> tuple[MethodResult, PowerLawSolution]:
    """The power-law drag-area growth solved with gravity: its row and its solve."""
    p = inputs.params
    pl = solve_power_law(p.weight, p.density, cl.v_s, p.sigma0, p.sigma_f, cl.t_f, cl.j, p.mass)
    human = history_human(
        inputs, pl.t, pl.v, pl.a, pl.sigma, fill_fraction=fill_fraction,
        human_settings=human_settings,
    )  # fmt: skip
    row = MethodResult(
        "power_law",
        pl.a_max_g,
        pl.t_max_s,
        pl.t_f_s,
        p.total_mass * (pl.a_max + p.g),
        (
            f"Sigma(t) = Sigma0 + (Sigma_f - Sigma0)(t/t_f)^j, j = {cl.j:g}, solved with gravity",
            f"Sigma0 = {p.sigma0:.4g} m^2 (the IPM's), vertical descent, no added mass",
            *cl.shared_assumptions(),
        ),
        human,
        pl.t,
        pl.a_g,
    )
    return row, pl


@legacy_human_keywords
def compare(
    inputs: ResolvedInputs,
    *,
    area: float | None = None,
    canopy_type: str = "ram-air",
    n_fill: float | None = None,
    j: float | None = None,
    c_x: float | None = None,
    fill_fraction: float = 1.0,
    human_settings: HumanSettings | None = None,
    measured: MeasuredOpening | None = None,
) -> Comparison:
    """Solve the scenario with every method, find the IPM's equivalent constants (SI inputs).

    Parameters
    ----------
    inputs : ResolvedInputs  The scenario (:func:`chute.scenario.resolve_inputs`).
    area : float, optional  Canopy area S_0 for D_0 [m^2] (default: the catalog canopy's area).
    canopy_type : str  Knacke table entry ("ram-air" uses the flat circular entry, an assumption).
    n_fill : float, optional  Fill constant n [-] (default: the table's).
    j : float, optional  Growth exponent [-] (default: the table's; 2 for ram-air).
    c_x : float, optional  Opening-force coefficient [-] (default: the table's).
    fill_fraction : float  End of opening for the human metrics: Sigma = fraction x Sigma_f [-].
    human_settings : HumanSettings, optional  The onset filter's cutoff and the user's limits
        (default 3 Hz, no limits).
    measured : MeasuredOpening, optional  A measured opening to put beside the models.

    Returns
    -------
    Comparison  The four methods, the equivalent constants and the human-factors metrics.

    The former keywords ``onset_filter_hz``, ``limit_opening_time`` and ``limit_altitude_loss``
    still work for one release, with a DeprecationWarning
    (:data:`chute.methods.human.legacy_human_keywords`).
    """
    hs = HumanSettings() if human_settings is None else human_settings
    cl = _classical(inputs, area, canopy_type, n_fill, j, c_x)
    from chute import budget

    sol = solve_ipm(inputs.params, deadline=budget.solve_deadline())
    ipm_h = history_human(
        inputs, sol.t, sol.v, sol.a, sol.sigma, fill_fraction=fill_fraction, human_settings=hs
    )
    ipm = _ipm_method(inputs, sol, ipm_h)
    pflanz = _pflanz_method(inputs, cl)
    knacke = _knacke_method(inputs, cl)
    power, pl = _power_law_method(inputs, cl, fill_fraction=fill_fraction, human_settings=hs)
    equivalent = _equivalent(inputs, sol, cl.d0)
    return Comparison(
        inputs,
        sol,
        (ipm, pflanz, knacke, power),
        equivalent,
        ipm_h,
        cl.to_dict(),
        pl,
        measured,
    )


def _equivalent(inputs: ResolvedInputs, sol: IPMSolution, d0: float) -> EquivalentConstants:
    p = inputs.params
    m = p.total_mass
    notes = []
    n_eq = sol.t_f_s * p.v0 / d0
    j_eq = equivalent_j(inputs, sol.t_f_s, sol.t_max_s)
    if math.isnan(j_eq):
        notes.append(
            f"no j in [0.2, 20] puts the power-law peak at the IPM's t_max/t_f = "
            f"{sol.t_max_s / sol.t_f_s:.4g} (peak at the {sol.a_max_location})"
        )
        return EquivalentConstants(
            n_eq, math.nan, math.nan, math.nan, math.nan, math.nan, tuple(notes)
        )
    a_eq = mass_ratio(m, p.density, p.sigma_f, p.v0, sol.t_f_s)
    x1 = opening_load_factor(a_eq, j_eq)
    f_ipm = m * (sol.a_max + p.g)
    cx_eq = f_ipm / (x1 * 0.5 * p.density * p.v0**2 * p.sigma_f)
    pl = solve_power_law(p.weight, p.density, p.v0, p.sigma0, p.sigma_f, sol.t_f_s, j_eq, p.mass)
    return EquivalentConstants(n_eq, cx_eq, j_eq, a_eq, x1, pl.a_max_g, tuple(notes))


def comparison(
    *,
    scenario: dict[str, Any],
    n_fill: Any,
    j: Any,
    c_x: Any,
    canopy_type: Any,
    fill_fraction: Any,
    onset_filter: Any,
    limit_opening_time: Any,
    limit_altitude_loss: Any,
    riser: Any,
    flysight: Any,
    sensor: Any,
    payload_mass: Any,
) -> Comparison:
    """:func:`compare` of a scenario and options given as quantities (the work of
    :func:`chute.api.compare`, where the defaults and the meaning of each keyword live).

    Every keyword is required here (``None``: not given). ``scenario`` holds the keywords of
    :func:`chute.scenario.resolve_inputs`; its ``area`` is also the S_0 of the classical D_0.
    Errors name the keyword (``InputError("n_fill", ...)``).
    """
    from chute.scenario import resolve_inputs

    inputs = resolve_inputs(**scenario)
    opts = _options(n_fill, j, c_x, fill_fraction)
    hs = _human_settings(onset_filter, limit_opening_time, limit_altitude_loss)
    area = scenario.get("area")
    s_area = parse_quantity(area, "area", "area") if area is not None else None
    if not isinstance(canopy_type, str):
        raise InputError(
            "canopy_type", f"expected a name such as 'ram-air', got {canopy_type!r:.60}"
        )
    measured = _measured(inputs, riser, flysight, sensor, payload_mass, hs)
    return compare(
        inputs, area=s_area, canopy_type=canopy_type, human_settings=hs, measured=measured, **opts
    )


def _qty(value: Any, name: str, dim: str) -> float | None:
    """A positive quantity of dimension ``dim`` in SI, or None."""
    return None if value is None else check_positive(name, parse_quantity(value, name, dim))


def _human_settings(
    onset_filter: Any, limit_opening_time: Any, limit_altitude_loss: Any
) -> HumanSettings:
    """The human-factors settings of :func:`chute.api.compare`'s keywords (quantities), in SI,
    checked (errors name the keyword)."""
    onset = _qty(onset_filter, "onset_filter", "frequency")
    if onset is None:
        raise InputError("onset_filter", "must be a frequency, e.g. '3 Hz', got None")
    return HumanSettings(
        onset_filter_hz=onset,
        limit_opening_time_s=_qty(limit_opening_time, "limit_opening_time", "time"),
        limit_altitude_loss_m=_qty(limit_altitude_loss, "limit_altitude_loss", "length"),
    )


def _num(value: Any, name: str) -> float | None:
    """A positive number, or None."""
    return None if value is None else check_positive(name, parse_dimensionless(value, name))


class _Options(TypedDict):
    """The classical options and the fill fraction of :func:`compare`, in SI."""

    n_fill: float | None
    j: float | None
    c_x: float | None
    fill_fraction: float


def _options(n_fill, j, c_x, fill_fraction) -> _Options:
    """The classical options and the fill fraction in SI, checked (keywords of :func:`compare`)."""
    ff = _num(fill_fraction, "fill_fraction")
    if ff is None:
        raise InputError("fill_fraction", "must be a number in (0, 1], got None")
    if ff > 1.0:
        raise InputError("fill_fraction", f"must be in (0, 1], got {ff:g}")
    return _Options(
        n_fill=_at_most(_num(n_fill, "n_fill"), "n_fill", 1e3, "Knacke's n are ~4-15"),
        j=_at_most(_num(j, "j"), "j", 100.0, "j is 1-6 (ram-air 2)"),
        c_x=_at_most(_num(c_x, "c_x"), "c_x", 100.0, "Knacke's C_x are ~0.5-2"),
        fill_fraction=ff,
    )


def _at_most(value: float | None, name: str, high: float, why: str) -> float | None:
    """``value`` if it is at most ``high`` (a classical constant far outside its tables makes
    the method's numbers overflow to null), else InputError naming ``name``."""
    if value is not None and value > high:
        raise InputError(name, f"must be <= {high:g}, got {value:g} ({why})")
    return value


def _measured(
    inputs, riser, flysight, sensor, payload_mass, hs: HumanSettings
) -> MeasuredOpening | None:
    """The measured opening of a riser-load record or a FlySight log, if one was given."""
    from chute.studies.measured import flysight_opening, riser_opening

    if riser is not None and flysight is not None:
        raise InputError("flysight", "give a riser record or a FlySight log, not both")
    if riser is not None:
        pm = parse_mass(payload_mass, "payload_mass") if payload_mass is not None else None
        return riser_opening(riser, inputs, payload_mass=pm, human_settings=hs)
    if flysight is not None:
        return flysight_opening(flysight, inputs, sensor=sensor, human_settings=hs)
    return None
