"""The design map: a_max (or t_f) over a grid of two inputs around a design, solved with
:func:`chute.core.batch.solve_batch`, and the scaling-law view (a_max vs R_p, the paper's
Fig. 9) with the design on it. The web page's design-map tab shows both.

The axes are the sweep's variables (:data:`chute.studies.sweep.VARIABLES`) and the inputs that
set them: ``altitude`` (ISA density), ``v_ff`` and ``t_ep`` (v0 by Eq. 8). When the design's
v0 comes from Eq. 8, v0 is recomputed at every point, so that e.g. a heavier jumper gets the
v0 Eq. 8 gives him, as in the explorer.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from chute.core.results import Result, finish_log_axes, one_axes
from chute.errors import InputError


def _axes() -> dict[str, tuple[str, str]]:
    from chute.studies.sweep import VARIABLES
    from chute.units import DIMENSIONS

    dims = {name: dim for name, (dim, _col) in VARIABLES.items()}
    dims.update(altitude="length", v_ff="speed", t_ep="time")
    return {n: (d, DIMENSIONS[d][0] if d in DIMENSIONS else "1") for n, d in dims.items()}


#: map axis -> (dimension for chute.units, SI unit)
AXES: dict[str, tuple[str, str]] = _axes()
#: what the map shows -> (key of the answer, field of solve_batch's result)
OUTPUTS: dict[str, tuple[str, str]] = {"a_max": ("a_max_g", "a_max_g"), "t_f": ("t_f_s", "t_f_s")}
#: Most points along one axis.
MAP_N_MAX = 400


def _axis(name: Any, value: Any, which: str) -> tuple[str, float, float]:
    from chute.studies.sweep_config import parse_bounds

    name = "" if name is None else name
    if name not in AXES:
        raise InputError(which, f"unknown input {name!r}; expected one of {list(AXES)}")
    if value is None:
        raise InputError(
            f"{which}_range", "missing: give 'MIN,MAX' with units, e.g. '500 N,1400 N'"
        )
    lo, hi = parse_bounds(value, f"{which}_range", AXES[name][0])
    if not lo < hi:
        raise InputError(f"{which}_range", f"min must be below max, got {value!r}")
    return name, lo, hi


def _in_envelope(name: str, lo: float, hi: float, which: str) -> None:
    """The map honours the envelope, as a single solve does: InputError naming the range."""
    from chute.core import envelope

    if name in envelope.ENVELOPE:
        for bound in (lo, hi):
            envelope.check(name, bound, f"{which}_range")


def _grid_n(value: Any) -> int:
    try:
        n = int(value)
    except (TypeError, ValueError):
        raise InputError("n", f"must be an integer 2-{MAP_N_MAX}, got {value!r}") from None
    if not 2 <= n <= MAP_N_MAX:
        raise InputError("n", f"must be an integer 2-{MAP_N_MAX}, got {n}")
    return n


def design_grid(
    inputs, axes: dict[str, np.ndarray], temperature_offset: float = 0.0, fields=None
) -> dict[str, np.ndarray]:
    """SI arrays of solve_batch's inputs over a grid: the design's values, ``axes`` varied.

    Parameters
    ----------
    inputs : chute.scenario.ResolvedInputs  The design.
    axes : dict name -> ndarray  The varied inputs [SI], broadcast together.
    temperature_offset : float  ISA temperature deviation for an altitude axis [K].
    fields : dict, optional  Axis name -> the input named in errors (default the name).
    """
    from chute.core.atmosphere import isa_density
    from chute.core.inputs import v0_from_early_pressurization

    p = inputs.params
    if p.dsigma0 != 0.0:
        raise InputError("dsigma0", "the design map solves dSigma/dt(0) = 0 designs only")
    shape = np.broadcast_shapes(*(np.shape(a) for a in axes.values()))
    vals = {
        "weight": p.weight,
        "density": p.density,
        "v0": p.v0,
        "k": p.k,
        "sigma0": p.sigma0,
        "sigma_f": p.sigma_f,
        "v_ff": inputs.v_ff,
        "t_ep": inputs.t_ep,
    }
    eq8 = inputs.v_ff is not None
    for name, a in axes.items():
        if name in ("v_ff", "t_ep") and not eq8:
            where = (fields or {}).get(name, name)
            raise InputError(where, f"{name} as an axis needs v_ff and t_ep, not a given v0")
        if name == "v0" and eq8:
            eq8 = False  # v0 itself is varied
        if name == "altitude":
            vals["density"] = np.vectorize(lambda h: isa_density(h, temperature_offset))(a)
        else:
            vals[name] = a
    if eq8:
        vals["v0"] = np.vectorize(v0_from_early_pressurization)(
            vals["v_ff"], vals["t_ep"], vals["sigma0"], vals["weight"], vals["density"], p.mass
        )
    grid = {k: np.broadcast_to(np.asarray(v, dtype=float), shape) for k, v in vals.items()}
    if p.mass is not None:
        grid["mass"] = np.full(shape, p.mass)
    return grid


def _solve(grid: dict[str, np.ndarray]):
    from chute.core.batch import solve_batch

    names = ("weight", "density", "v0", "sigma0", "sigma_f", "k")
    return solve_batch(*(grid[k] for k in names), grid.get("mass"))


@dataclass(frozen=True, eq=False)
class DesignMap(Result):
    """a_max/g (or t_f) over a grid of two inputs around a design.

    Attributes
    ----------
    x_name, y_name : str  The inputs along x and y.
    key : str  ``"a_max_g"`` [g] or ``"t_f_s"`` [s]: what the map holds.
    x, y : ndarray  The axis values [SI].
    values : ndarray  ``values[j, i]`` at ``(x[i], y[j])``; NaN where a design failed.
    design : dict  The design's own point ``{"x", "y", key}`` (value None off the axes).
    failed : int  Designs not solved (status != 0).
    """

    x_name: str
    y_name: str
    key: str
    x: np.ndarray = field(repr=False)
    y: np.ndarray = field(repr=False)
    values: np.ndarray = field(repr=False)
    design: dict
    failed: int

    def to_dict(self) -> dict:
        """The JSON of the web page's ``/api/map`` (failed designs as NaN, printed null)."""
        return {
            "x_name": self.x_name,
            "y_name": self.y_name,
            "units": {
                "x": AXES[self.x_name][1],
                "y": AXES[self.y_name][1],
                self.key: self.key.rsplit("_", 1)[-1],
            },
            "x": self.x.tolist(),
            "y": self.y.tolist(),
            self.key: self.values.tolist(),
            "design": dict(self.design),
            "failed": self.failed,
        }

    def to_frame(self):
        """One row a grid point: the two inputs [SI] and the value (pandas)."""
        import pandas as pd

        xx, yy = np.meshgrid(self.x, self.y)
        return pd.DataFrame(
            {self.x_name: xx.ravel(), self.y_name: yy.ravel(), self.key: self.values.ravel()}
        )

    def plot(self, ax=None):
        """The map as filled contours on ``ax`` (one Axes; new if None), the design marked;
        returns the Axes."""
        ax = one_axes(ax, figsize=(6.5, 5.0))
        cs = ax.contourf(self.x, self.y, self.values, levels=20)
        ax.figure.colorbar(cs, ax=ax, label=self.key)
        if self.design.get(self.key) is not None:
            ax.plot([self.design["x"]], [self.design["y"]], "k*", ms=10)
        ax.set_xlabel(f"{self.x_name} [{AXES[self.x_name][1]}]")
        ax.set_ylabel(f"{self.y_name} [{AXES[self.y_name][1]}]")
        return ax


def design_map(
    *,
    x: Any,
    x_range: Any,
    y: Any,
    y_range: Any,
    n: Any = 100,
    z: str = "a_max",
    **scenario: Any,
) -> DesignMap:
    """The map of ``z`` over ``x`` and ``y`` around the scenario's design.

    Parameters
    ----------
    x, y : str  Inputs along the axes (keys of :data:`AXES`), different.
    x_range, y_range : str  ``"MIN,MAX"`` with units [e.g. "500 N,1400 N"].
    n : int  Points along each axis, 2 to :data:`MAP_N_MAX`.
    z : str  ``"a_max"`` (a_max/g) or ``"t_f"`` (t_f [s]).
    **scenario  The design: keywords of :func:`chute.scenario.resolve_inputs`.
    """
    from chute.scenario import resolve_inputs
    from chute.units import parse_quantity

    if z not in OUTPUTS:
        raise InputError("z", f"unknown output {z!r}; expected one of {list(OUTPUTS)}")
    x_name, x_lo, x_hi = _axis(x, x_range, "x")
    y_name, y_lo, y_hi = _axis(y, y_range, "y")
    if x_name == y_name:
        raise InputError("y", f"must differ from x ({x_name!r})")
    if {x_name, y_name} & {"altitude"} and {x_name, y_name} & {"density"}:
        raise InputError("y", "altitude and density both set the air density: choose one")
    _in_envelope(x_name, x_lo, x_hi, "x")
    _in_envelope(y_name, y_lo, y_hi, "y")
    n = _grid_n(n)
    inputs = resolve_inputs(**scenario)
    d_t = 0.0
    if scenario.get("temperature_offset") is not None:
        d_t = parse_quantity(
            scenario["temperature_offset"], "temperature_offset", "temperature_difference"
        )
    xs = np.linspace(x_lo, x_hi, n)
    ys = np.linspace(y_lo, y_hi, n)
    fields = {x_name: "x", y_name: "y"}
    res = _solve(design_grid(inputs, {x_name: xs[None, :], y_name: ys[:, None]}, d_t, fields))
    key, attr = OUTPUTS[z]
    # the design's own point, solved the same way
    here = {}
    for name in (x_name, y_name):
        if name == "altitude":
            here[name] = inputs.altitude
        elif name in ("v_ff", "t_ep"):
            here[name] = getattr(inputs, name)
        else:
            here[name] = getattr(inputs.params, name)
    design = {"x": here[x_name], "y": here[y_name], key: None}
    if None not in here.values():
        g1 = design_grid(inputs, {k: np.array([v]) for k, v in here.items()}, d_t, fields)
        design[key] = float(getattr(_solve(g1), attr)[0])
    failed = int(np.count_nonzero(res.status != 0))
    return DesignMap(x_name, y_name, key, xs, ys, getattr(res, attr), design, failed)


@dataclass(frozen=True, eq=False)
class ScalingView(Result):
    """a_max/g vs R_p at the design's Z0 and Sigma_f/Sigma0: Eq. 11 and the exact curve.

    Attributes
    ----------
    r_p : ndarray  R_p [-] (1 to 1e6, log-spaced).
    a_max_g_eq11, a_max_g_exact : ndarray  Eq. 11 and the IPM solved with K varied [g].
    design : dict  The design's R_p, Z0, Sigma_f/Sigma0, a_max/g and Eq. 11's a_max/g.
    warnings : tuple of str  The design's warnings (those of ``/api/simulate``: unusual inputs).
    """

    r_p: np.ndarray = field(repr=False)
    a_max_g_eq11: np.ndarray = field(repr=False)
    a_max_g_exact: np.ndarray = field(repr=False)
    design: dict
    warnings: tuple[str, ...] = ()

    def to_dict(self) -> dict:
        """The JSON of the web page's ``/api/scaling``."""
        from chute.core.scaling import EQ11_A_MAX

        return {
            "r_p": self.r_p.tolist(),
            "a_max_g_eq11": self.a_max_g_eq11.tolist(),
            "a_max_g_exact": self.a_max_g_exact.tolist(),
            "law": {
                "coefficient": EQ11_A_MAX.coefficient,
                "exponent": EQ11_A_MAX.exponent,
                "equation": EQ11_A_MAX.equation,
                "description": EQ11_A_MAX.description,
            },
            "design": dict(self.design),
            "warnings": list(self.warnings),
        }

    def to_frame(self):
        """One row an R_p (pandas)."""
        import pandas as pd

        return pd.DataFrame(
            {
                "r_p": self.r_p,
                "a_max_g_eq11": self.a_max_g_eq11,
                "a_max_g_exact": self.a_max_g_exact,
            }
        )

    def plot(self, ax=None):
        """a_max/g vs R_p (log-log) on ``ax`` (one Axes; new if None): Eq. 11 and the exact
        curve at the design's Z0 and Sigma_f/Sigma0, the design marked; returns the Axes."""
        ax = one_axes(ax, figsize=(6.5, 4.5))
        d = self.design
        ax.loglog(self.r_p, self.a_max_g_exact, color="C3", lw=1.8, label="IPM, K varied (exact)")
        ax.loglog(self.r_p, self.a_max_g_eq11, "--", color="C0", lw=1.4, label="Eq. 11")
        ax.loglog([d["r_p"]], [d["a_max_g"]], "k*", ms=10, label="the design")
        title = f"Z0 {d['z0']:.3g}, Sigma_f/Sigma0 {d['sigma_ratio']:.3g}"
        return finish_log_axes(
            ax, "$R_p = \\rho K v_0^6 / (2 W g^2)$", "$a_{max}/g$", (title, "medium")
        )


def scaling_view(n: int = 61, **scenario: Any) -> ScalingView:
    """a_max vs R_p: Eq. 11 (Fig. 9) and the exact curve at the design's Z0 and Sigma_f/Sigma0.

    Parameters
    ----------
    n : int  Points from R_p = 1 to 1e6.
    **scenario  The design: keywords of :func:`chute.scenario.resolve_inputs`.
    """
    from chute.core.batch import solve_batch
    from chute.core.scaling import EQ11_A_MAX
    from chute.simulation import simulate

    sim = simulate(**scenario)
    s, p = sim.solution, sim.inputs.params
    r_p = np.logspace(0, 6, n)
    # R_p = rho K v0^6 / (2 W g^2) is proportional to K: the other inputs (so Z0 and
    # Sigma_f/Sigma0) stay the design's
    res = solve_batch(p.weight, p.density, p.v0, p.sigma0, p.sigma_f, p.k * r_p / s.r_p, p.mass)
    design = {
        "r_p": s.r_p,
        "z0": s.z0,
        "sigma_ratio": p.sigma_f / p.sigma0,
        "a_max_g": s.a_max_g,
        "a_max_g_eq11": float(EQ11_A_MAX(s.r_p)),
    }
    return ScalingView(r_p, EQ11_A_MAX(r_p), res.a_max_g, design, tuple(sim.warnings))
