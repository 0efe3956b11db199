"""Inverse design: the value of one design variable at which a target on a_max is just met.

``design(scenario, vary, lo, hi, target)`` varies one variable over [lo, hi] (SI), holding the
rest of the scenario (fixed values and distributions, with the same seed: common random numbers,
so a percentile is a continuous function of the variable) and finds where the target metric
(``a_max`` of a single scenario, or the q-th percentile of a_max under a dispersion) crosses the
target value:

1. a coarse scan of :data:`SCAN_POINTS` equally spaced values; the metric must be strictly
   monotonic over it, or the target is refused as ambiguous (several crossings possible);
2. if no scanned value meets the target, it is refused (none in the range does, by
   monotonicity); if all do, the end of the range on the far side is returned
   (``limited_by_range``);
3. otherwise ``scipy.optimize.brentq`` on the bracketing scan interval, to
   ``xtol = 1e-9 (hi - lo)``; the bracket and the residual ``metric(value) - target`` are
   reported. At most ``SCAN_POINTS + MAX_BRENT`` dispersion runs.

Variables (:data:`VARIABLES`): ``sigma0`` (Sigma0 directly), ``slider_area`` (Sigma0 =
sigma0_factor x slider area, the rule of chute.simulation.resolve_inputs, factor 6.5 by default),
``slider_mass`` (K = K_ref m_ref / m_slider, Eq. 7's K proportional to 1/m_slider, relative to
a reference slider mass m_ref at which the scenario's K holds: the user states it), ``v_ff``
(v0 by Eq. 8), ``weight`` (mass = weight / G0), ``altitude`` (ISA density, with the
scenario's temperature offset), ``k`` (K directly), ``t_ep`` (v0 by Eq. 8) and ``area`` (the
canopy's planform area S: the canopy resized by the paper's size laws, as
:func:`chute.scenario.resolve_inputs` does for ``area``: Sigma_f and Sigma0 x r, K x r^1.5 and
t_ep x r^0.5 with r = S / S_scenario, each where the scenario does not give it directly).
"""

from __future__ import annotations

import dataclasses
import math
import re
from dataclasses import dataclass
from typing import Any

import numpy as np

from chute.core.results import Result, one_axes
from chute.errors import InputError

#: variable -> dimension of its range
VARIABLES = {
    "sigma0": "area",
    "slider_area": "area",
    "slider_mass": "mass",
    "v_ff": "speed",
    "weight": "force",
    "altitude": "length",
    "k": "dimensionless",
    "t_ep": "time",
    "area": "area",
}
SCAN_POINTS = 9
MAX_BRENT = 30
_TARGET = re.compile(r"^\s*(a_max|p(\d+(?:\.\d+)?)\(\s*a_max\s*\))\s*(<=|<|>=|>)\s*(.+?)\s*$")


@dataclass(frozen=True)
class Target:
    """A target on a_max: ``metric op value_g``; ``percentile`` None for a single scenario."""

    percentile: float | None
    op: str
    value_g: float
    text: str

    @property
    def key(self) -> str:
        """JSON key of the metric: ``a_max_g`` or e.g. ``p99_a_max_g``."""
        return "a_max_g" if self.percentile is None else f"p{self.percentile:g}_a_max_g"

    def met(self, metric: float) -> bool:
        """Whether a metric value [g] meets the target."""
        return metric <= self.value_g if self.op in ("<=", "<") else metric >= self.value_g


def parse_target(text: str) -> Target:
    """``"a_max <= 4 g"`` or ``"p99(a_max) <= 4 g"`` -> :class:`Target`."""
    from chute.studies.dispersion.inputs import parse_acceleration_g

    m = _TARGET.match(str(text))
    if m is None:
        raise InputError("target", f"expected 'a_max <= 4 g' or 'p99(a_max) <= 4 g', got {text!r}")
    q = float(m.group(2)) if m.group(2) else None
    if q is not None and not 0.0 < q < 100.0:
        raise InputError("target", f"percentile must be in (0, 100), got {q:g}")
    return Target(q, m.group(3), parse_acceleration_g(m.group(4), "target"), str(text))


@dataclass(frozen=True)
class DesignResult(Result):
    """Answer of :func:`design`.

    Attributes
    ----------
    variable : str  The varied variable.
    value_si : float  The value at which the target is just met [SI].
    value : str  The same in the unit of the user's range.
    metric_g : float  The target metric at value_si [g].
    target : Target  The target.
    bracket_si : tuple  Scan interval brentq worked in [SI] (None when limited by the range).
    residual : float  metric(value) - target [g].
    feasible_side : str  "below" or "above": where the target is met relative to value.
    limited_by_range : bool  The whole range meets the target; value is the far end.
    scan : tuple of (x [SI], metric [g])  The coarse scan.
    evaluations : int  Dispersion runs made.
    extra : dict  Derived values (sigma0_m2, k, ...).
    """

    variable: str
    value_si: float
    value: str
    metric_g: float
    target: Target
    bracket_si: tuple | None
    residual: float
    feasible_side: str
    limited_by_range: bool
    scan: tuple
    evaluations: int
    n: int
    seed: int
    extra: dict = dataclasses.field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """The JSON of ``chute design``."""
        return {
            "variable": self.variable,
            "value_si": self.value_si,
            "value": self.value,
            self.target.key: self.metric_g,
            "bracket_si": list(self.bracket_si) if self.bracket_si else None,
            "residual": self.residual,
            "target": self.target.text,
            "target_g": self.target.value_g,
            "feasible_side": self.feasible_side,
            "limited_by_range": self.limited_by_range,
            "evaluations": self.evaluations,
            "n": self.n,
            "seed": self.seed,
            "scan": [list(p) for p in self.scan],
            **self.extra,
        }

    def to_frame(self):
        """The coarse scan (pandas): one row a scanned value, columns ``<variable>_si`` [SI]
        and the target metric (``a_max_g`` or e.g. ``p99_a_max_g``) [g]."""
        import pandas as pd

        return pd.DataFrame(list(self.scan), columns=[f"{self.variable}_si", self.target.key])

    def plot(self, ax=None):
        """The coarse scan (the target metric [g] against the varied variable [SI]) on ``ax``
        (one Axes; new if None), the target as a horizontal line, the answer marked and the
        side meeting the target shaded; returns the Axes."""
        ax = one_axes(ax, figsize=(6.5, 4.5))
        xs = [p[0] for p in self.scan]
        ys = [p[1] for p in self.scan]
        name = self.target.key.replace("_g", "")
        ax.plot(xs, ys, "o-", color="C0", ms=4, label=f"{name}, coarse scan")
        ax.axhline(self.target.value_g, color="C3", ls="--", lw=1, label=self.target.text)
        if xs:
            lo, hi = min(xs), max(xs)
            span = (lo, self.value_si) if self.feasible_side == "below" else (self.value_si, hi)
            ax.axvspan(*span, color="C2", alpha=0.1, label="target met")
        ax.plot(
            [self.value_si], [self.metric_g], "k*", ms=11, label=f"{self.variable} {self.value}"
        )
        ax.set_xlabel(f"{self.variable} [SI]")
        ax.set_ylabel(f"{name} [g]")
        ax.set_title(f"design: {self.variable} for {self.target.text}", fontsize="medium")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="small")
        return ax


def _applier(spec, variable: str, slider_mass_ref: float | None, sigma0_factor: float):
    """x [SI] -> the spec with the variable set to x."""
    from chute.studies.dispersion.samples import isa_density_many

    nom = spec.nominal
    names = set(spec.names)
    clash = {
        "sigma0": {"sigma0", "slider_area", "sigma0_factor"},
        "slider_area": {"sigma0", "slider_area", "sigma0_factor"},
        "slider_mass": set(),
        "v_ff": {"v_ff", "v0"},
        "weight": {"weight", "mass"},
        "altitude": {"altitude", "density"},
        "k": {"k"},
        "t_ep": {"t_ep", "v0"},
        "area": {"area", "sigma_f", "cd_final"},
    }[variable] & names
    if clash:
        raise InputError("vary", f"{variable} cannot vary while {sorted(clash)} is dispersed")
    if variable in ("v_ff", "t_ep") and nom.v_ff is None:
        raise InputError("vary", f"{variable} needs the v_ff, t_ep form (Eq. 8), not a given v0")
    if variable == "weight" and nom.mass is not None:
        raise InputError(
            "mass", "cannot be given when weight varies (the mass follows as weight / G0)"
        )
    if variable == "slider_mass" and slider_mass_ref is None:
        raise InputError(
            "slider_mass_ref",
            "needed when slider_mass varies: the slider mass at which the scenario's K holds "
            "(K is proportional to 1/m_slider, Eq. 7)",
        )

    def apply(x: float):
        if variable == "sigma0":
            new = dataclasses.replace(nom, sigma0=x)
        elif variable == "slider_area":
            new = dataclasses.replace(nom, sigma0=sigma0_factor * x)
        elif variable == "slider_mass":
            new = dataclasses.replace(nom, k_scale=slider_mass_ref / x)
        elif variable == "v_ff":
            new = dataclasses.replace(nom, v_ff=x)
        elif variable == "weight":
            new = dataclasses.replace(nom, weight=x, weight_given=True)
        elif variable == "k":
            new = dataclasses.replace(nom, k=x)
        elif variable == "t_ep":
            new = dataclasses.replace(nom, t_ep=x)
        elif variable == "area":
            new = resized(nom, x)
        else:
            rho = float(isa_density_many(np.array([x]), nom.temperature_offset)[0])
            new = dataclasses.replace(nom, density=rho, altitude=x)
        return dataclasses.replace(spec, nominal=new)

    return apply


def resized(nom, area: float):
    """The nominal scenario ``nom`` with its canopy resized to the planform area ``area`` [m^2]
    by the paper's size laws (ratio r = area / nom.area; only the values in ``nom.sized``)."""
    r = area / nom.area
    new = {"area": area}
    for name, power in (("sigma0", 1.0), ("sigma_f", 1.0), ("k", 1.5), ("t_ep", 0.5)):
        if name in nom.sized and getattr(nom, name) is not None:
            new[name] = getattr(nom, name) * r**power
    return dataclasses.replace(nom, **new)


def design(
    spec,
    variable: str,
    lo: float,
    hi: float,
    target: Target,
    *,
    slider_mass_ref: float | None = None,
    sigma0_factor: float = 6.5,
    unit: Any = None,
    chunk_size: int | None = None,
    progress: Any = None,
) -> DesignResult:
    """Find the value of ``variable`` in [lo, hi] (SI) at which ``target`` is just met.

    Parameters
    ----------
    spec : DispersionSpec  The scenario (n = 1 and no distributions for a single scenario).
    variable : str  One of :data:`VARIABLES`.
    lo, hi : float  Range [SI], lo < hi.
    target : Target  From :func:`parse_target`.
    slider_mass_ref : float, optional  Slider mass at which the scenario's K holds [kg].
    sigma0_factor : float  Sigma0 / slider area for ``slider_area`` [-].
    unit : callable, optional  SI value -> string in the user's unit (default: SI).
    chunk_size : int, optional  Samples per chunk of each dispersion run.
    progress : callable, optional  Called with 1 after each evaluation (a dispersion run).

    Raises
    ------
    InputError  Unknown variable, bad range, a target no value meets, or a non-monotonic metric.
    """
    from scipy.optimize import brentq

    from chute.studies.dispersion.run import run_dispersion

    if variable not in VARIABLES:
        raise InputError(
            "vary", f"unknown variable {variable!r}; expected one of {list(VARIABLES)}"
        )
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise InputError("range", f"needs finite LO < HI, got {lo:g}, {hi:g}")
    if variable == "area" and spec.nominal.area is None:
        raise InputError("vary", "area needs a canopy with a known planform area")
    if variable != "altitude" and lo <= 0.0:
        raise InputError("range", f"{variable} needs LO > 0")
    if target.percentile is None and spec.dists:
        raise InputError(
            "target", "under a dispersion, target a percentile, e.g. 'p99(a_max) <= 4 g'"
        )
    q = 100.0 if target.percentile is None else target.percentile
    if target.percentile is None:
        spec = dataclasses.replace(spec, n=1)
    spec = dataclasses.replace(spec, percentiles=(q,), limits_g=(), altitude_loss=False)
    apply = _applier(spec, variable, slider_mass_ref, sigma0_factor)
    count = 0

    def metric(x: float) -> float:
        nonlocal count
        count += 1
        kw = {} if chunk_size is None else {"chunk_size": chunk_size}
        r = run_dispersion(apply(float(x)), sensitivity_n=0, human_n=0, **kw)
        if progress is not None:
            progress(1)
        if r.counts["ok"] < r.counts["samples"] and target.percentile is None:
            raise InputError("range", f"the model has no solution at {variable} = {x:.6g} (SI)")
        return r.percentiles["a_max_g"][f"{q:g}"]

    xs = np.linspace(lo, hi, SCAN_POINTS)
    ms = np.array([metric(x) for x in xs])
    if not np.all(np.isfinite(ms)):
        bad = xs[~np.isfinite(ms)][0]
        raise InputError("range", f"no a_max at {variable} = {bad:.6g} (SI): narrow the range")
    d = np.diff(ms)
    tol = 1e-12 * max(1.0, float(np.max(np.abs(ms))))
    if not (np.all(d > tol) or np.all(d < -tol)):
        raise InputError(
            "target",
            f"ambiguous: {target.key} is not monotonic in {variable} over the range "
            f"(scan {', '.join(f'{m:.4g}' for m in ms)} g); narrow the range",
        )
    met = np.array([target.met(m) for m in ms])
    increasing = bool(d[0] > 0)
    feasible_side = "below" if increasing == (target.op in ("<=", "<")) else "above"
    fmt = unit or (lambda v: f"{v:.6g}")
    scan = tuple((float(x), float(m)) for x, m in zip(xs, ms, strict=True))
    if not met.any():
        raise InputError(
            "target",
            f"no {variable} in the range meets {target.text!r} ({target.key} from {ms.min():.4g} "
            f"to {ms.max():.4g} g)",
        )
    if met.all():
        x = float(hi if feasible_side == "below" else lo)
        m = float(ms[-1] if feasible_side == "below" else ms[0])
        return _design_result(
            spec, variable, x, m, target, None, feasible_side, True, scan, count, fmt,
            slider_mass_ref, sigma0_factor,
        )  # fmt: skip
    i = int(np.flatnonzero(met[:-1] != met[1:])[0])
    a, b = float(xs[i]), float(xs[i + 1])
    root = brentq(
        lambda x: metric(x) - target.value_g, a, b, xtol=1e-9 * (hi - lo), maxiter=MAX_BRENT
    )
    m = metric(root)
    return _design_result(
        spec, variable, root, m, target, (a, b), feasible_side, False, scan, count, fmt,
        slider_mass_ref, sigma0_factor,
    )  # fmt: skip


def _design_result(
    spec,
    variable: str,
    x: float,
    m: float,
    target: Target,
    bracket: tuple[float, float] | None,
    feasible_side: str,
    limited_by_range: bool,
    scan: tuple,
    count: int,
    fmt,
    slider_mass_ref: float | None,
    sigma0_factor: float,
) -> DesignResult:
    """The answer at the design value ``x`` [SI], whose metric is ``m`` [g]: its residual to the
    target [g], ``x`` in the user's unit (``fmt``) and what it implies (:func:`_extra`)."""
    return DesignResult(
        variable,
        float(x),
        fmt(x),
        m,
        target,
        bracket,
        m - target.value_g,
        feasible_side,
        limited_by_range,
        scan,
        count,
        spec.n,
        spec.seed,
        _extra(variable, x, spec, slider_mass_ref, sigma0_factor),
    )


def _extra(variable, x, spec, slider_mass_ref, sigma0_factor) -> dict:
    if variable == "area":
        new = resized(spec.nominal, x)
        out = {"sigma0_m2": new.sigma0, "sigma_f_m2": new.sigma_f, "k": new.k}
        return out | ({"t_ep_s": new.t_ep} if new.t_ep is not None else {})
    if variable == "slider_area":
        return {"sigma0_m2": sigma0_factor * x, "sigma0_factor": sigma0_factor}
    if variable == "slider_mass":
        return {
            "k": spec.nominal.k * slider_mass_ref / x,
            "k_ref": spec.nominal.k,
            "slider_mass_ref_kg": slider_mass_ref,
        }
    return {}


#: a varied variable -> the scenario input that would fix it too (refused together)
_FIXED_BY = {
    "altitude": "density",
    "sigma0": "slider_area",
    "slider_area": "sigma0",
    "area": "sigma_f",
}
#: dimension of a range -> the scenario input whose parser reads its bounds
_RANGE_PARSER = {
    "dimensionless": "k",
    "time": "t_ep",
    "force": "weight",
    "mass": "mass",
    "area": "sigma0",
    "speed": "v_ff",
    "length": "altitude",
}


def range_bounds(value: Any) -> tuple[Any, Any]:
    """``"LO,HI"`` or a pair of quantities -> (lo, hi), unparsed."""
    if isinstance(value, str):
        parts = [s.strip() for s in value.split(",")]
    else:
        try:
            parts = list(value)
        except TypeError:
            parts = [value]
    if len(parts) != 2:
        raise InputError("range", f"expected 'LO,HI' with units, got {value!r}")
    return parts[0], parts[1]


def unit_formatter(bound: Any, dim: str):
    """SI value -> string in the unit the user wrote ``bound`` in (``"220 ft/s"``, a Quantity)."""
    from chute.core.constants import G0
    from chute.units import DIMENSIONS, ureg

    if dim == "dimensionless":
        return lambda v: f"{v:.6g}"
    reg = ureg()
    if isinstance(bound, str):
        q = reg.Quantity(bound.strip())
        text = bound.strip()
        unit_text = text[len(text.split()[0]) :].strip() or format(q.units, "~")
    else:
        q = reg.Quantity(bound.magnitude, str(bound.units))
        unit_text = format(q.units, "~")
    si = DIMENSIONS[dim][0]

    def fmt(v: float) -> str:
        x = (
            reg.Quantity(v / G0, "kg")
            if dim == "force" and q.check("[mass]")
            else reg.Quantity(v, si)
        )
        return f"{x.to(q.units).magnitude:.6g} {unit_text}"

    return fmt


def design_study(
    scenario: dict[str, Any],
    *,
    vary: str,
    range: Any,  # noqa: A002 - the keyword of chute.api.design (``--range``)
    target: str,
    slider_mass_ref: Any = None,
    n: int,
    seed: int = 0,
    rank_correlation=None,
    chunk_size: int | None = None,
    progress: Any = None,
) -> DesignResult:
    """:func:`design` from quantities with units and distribution strings (the inputs of
    ``chute.api.design``; errors name those keywords).

    Parameters
    ----------
    scenario : dict  Keywords of :func:`chute.scenario.resolve_inputs`; any dispersable input
        may hold a distribution string.
    vary : str  One of :data:`VARIABLES`.
    range : str or pair of quantity  ``"LO,HI"`` with units [e.g. "150 ft/s,220 ft/s"].
    target : str  ``"a_max <= 4 g"`` or, under a dispersion, ``"p99(a_max) <= 4 g"``.
    slider_mass_ref : quantity, optional  Slider mass at which the scenario's K holds (with
        ``vary="slider_mass"``) [e.g. "1 lb"].
    n, seed : int  Samples per evaluation (1 without distributions) and seed.
    rank_correlation : sequence of 'A,B=RHO' or dict, optional  Spearman rank correlations.
    chunk_size : int, optional  Samples per chunk of each evaluation.
    progress : bool, optional  A progress bar of the evaluations on stderr (None: only when
        stderr is a terminal and the evaluations hold more than one sample each).
    """
    import sys

    from chute.studies.dispersion.inputs import count_input, spec_from_scenario, value_parser

    spec = spec_from_scenario(scenario, n=n, seed=seed, rank_correlation=rank_correlation)
    if vary not in VARIABLES:
        raise InputError("vary", f"unknown variable {vary!r}; expected one of {list(VARIABLES)}")
    other = _FIXED_BY.get(vary)
    if other and scenario.get(other) is not None:
        raise InputError(other, f"cannot be given when {vary} varies")
    dim = VARIABLES[vary]
    bounds = range_bounds(range)
    parse = value_parser(_RANGE_PARSER[dim])
    lo, hi = (parse(b, "range") for b in bounds)
    goal = parse_target(target)
    ref = None
    if slider_mass_ref is not None:
        ref = value_parser("mass")(slider_mass_ref, "slider_mass_ref")
    if scenario.get("sigma0_factor") is not None:
        from chute.units import parse_dimensionless

        factor = parse_dimensionless(scenario["sigma0_factor"], "sigma0_factor")
    else:
        from chute.catalog import defaults

        factor = defaults()["sigma0_over_slider_area"]
    chunk = None
    if chunk_size is not None:
        chunk = count_input(chunk_size, "chunk_size")
        if chunk < 1:
            raise InputError("chunk_size", f"must be >= 1, got {chunk}")
    if progress is None:
        progress = sys.stderr.isatty() and bool(spec.dists)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=SCAN_POINTS, unit="run", file=sys.stderr, desc="design")
    try:
        return design(
            spec,
            vary,
            lo,
            hi,
            goal,
            slider_mass_ref=ref,
            sigma0_factor=factor,
            unit=unit_formatter(bounds[1], dim),
            chunk_size=chunk,
            progress=None if bar is None else _bar_step(bar),
        )
    finally:
        if bar is not None:
            bar.close()


def _bar_step(bar):
    """A progress callback that grows the bar's total past the scan (the brentq steps)."""

    def step(k: int) -> None:
        if bar.n + k > bar.total:
            bar.total = bar.n + k
        bar.update(k)

    return step
