"""Design-map tab: a_max (or t_f) over two inputs from :func:`chute.solve_batch`, and the
scaling-law view (a_max vs R_p, the paper's Fig. 9) with the current design on it.

Routes
------
``GET /api/map?x=weight&x_range=500%20N,1400%20N&y=v0&y_range=20%20m/s,60%20m/s&n=100[&z=t_f]``
    plus the scenario fields (the design around which the map is drawn) ->
    ``{"x": [...], "y": [...], "a_max_g": [[...]]}`` (or ``"t_f_s"`` with ``z=t_f``), SI axis
    values, row ``j`` of the grid at ``y[j]``; designs that fail are ``null``. Also ``design``
    (the scenario's own point and value), ``x_name``, ``y_name``, ``units``.
``GET /api/scaling?...`` the scenario -> Eq. 11's law and the exact a_max over R_p at the
    design's Z0 and Sigma_f/Sigma0, and the design's point.
"""

from __future__ import annotations

import numpy as np
from starlette.requests import Request
from starlette.responses import Response
from starlette.routing import Route

from chute.errors import InputError
from chute.web.http import SCENARIO_FIELDS, check_known, json_response, scenario_kwargs


def _axes() -> dict[str, tuple[str, str]]:
    """Map axis -> (dimension for chute.units, SI unit): the sweep's variables, and the inputs
    that set them (altitude -> density, v_ff and t_ep -> v0 by Eq. 8)."""
    from chute.cli.sweep import RANGE_OPTIONS
    from chute.units import DIMENSIONS

    dims = {name: dim for name, (_opt, dim) in RANGE_OPTIONS.items()}
    dims.update(altitude="length", v_ff="speed", t_ep="time")
    return {n: (d, DIMENSIONS[d][0] if d in DIMENSIONS else "1") for n, d in dims.items()}


#: map axis -> (dimension for chute.units, SI unit)
AXES: dict[str, tuple[str, str]] = _axes()
#: what the map shows -> (key of the answer, field of solve_batch's result)
OUTPUTS: dict[str, tuple[str, str]] = {"a_max": ("a_max_g", "a_max_g"), "t_f": ("t_f_s", "t_f_s")}
MAP_N_MAX = 400
MAP_FIELDS = ("x", "x_range", "y", "y_range", "n", "z")


def _axis(params, which: str) -> tuple[str, np.ndarray, int]:
    from chute.cli.sweep import parse_bounds

    name = params.get(which, "")
    if name not in AXES:
        raise InputError(which, f"unknown input {name!r}; expected one of {list(AXES)}")
    rng = params.get(f"{which}_range")
    if rng is None:
        raise InputError(
            f"{which}_range", "missing: give 'MIN,MAX' with units, e.g. '500 N,1400 N'"
        )
    lo, hi = parse_bounds(rng, f"{which}_range", AXES[name][0])
    if not lo < hi:
        raise InputError(f"{which}_range", f"min must be below max, got {rng!r}")
    return name, lo, hi


def _grid_n(params) -> int:
    text = params.get("n", "100")
    try:
        n = int(text)
    except ValueError:
        raise InputError("n", f"must be an integer 2-{MAP_N_MAX}, got {text!r}") from None
    if not 2 <= n <= MAP_N_MAX:
        raise InputError("n", f"must be an integer 2-{MAP_N_MAX}, got {n}")
    return n


def design_grid(
    inputs, axes: dict[str, np.ndarray], temperature_offset: float = 0.0, fields=None
) -> dict[str, np.ndarray]:
    """SI arrays of solve_batch's inputs over a grid: the design's values, ``axes`` varied.

    When the design's v0 comes from Eq. 8 (v_ff and t_ep), v0 is recomputed at every point, so
    that e.g. a heavier jumper gets the v0 Eq. 8 gives him, as in the explorer.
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
            field = (fields or {}).get(name, name)
            raise InputError(field, f"{name} as an axis needs v_ff and t_ep, not a given v0")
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


def design_map(params) -> dict:
    """The answer of ``/api/map`` for a query (see the module docstring)."""
    from chute.core.batch import solve_batch
    from chute.scenario import resolve_inputs
    from chute.units import parse_quantity

    check_known(params, SCENARIO_FIELDS + MAP_FIELDS)
    z = params.get("z", "a_max")
    if z not in OUTPUTS:
        raise InputError("z", f"unknown output {z!r}; expected one of {list(OUTPUTS)}")
    x_name, x_lo, x_hi = _axis(params, "x")
    y_name, y_lo, y_hi = _axis(params, "y")
    if x_name == y_name:
        raise InputError("y", f"must differ from x ({x_name!r})")
    if {x_name, y_name} & {"altitude"} and {x_name, y_name} & {"density"}:
        raise InputError("y", "altitude and density both set the air density: choose one")
    n = _grid_n(params)
    scen = scenario_kwargs(params)
    inputs = resolve_inputs(**scen)
    d_t = 0.0
    if "temperature_offset" in scen:
        d_t = parse_quantity(
            scen["temperature_offset"], "temperature_offset", "temperature_difference"
        )
    xs = np.linspace(x_lo, x_hi, n)
    ys = np.linspace(y_lo, y_hi, n)
    fields = {x_name: "x", y_name: "y"}
    grid = design_grid(inputs, {x_name: xs[None, :], y_name: ys[:, None]}, d_t, fields)
    res = solve_batch(
        grid["weight"],
        grid["density"],
        grid["v0"],
        grid["sigma0"],
        grid["sigma_f"],
        grid["k"],
        grid.get("mass"),
    )
    key, attr = OUTPUTS[z]
    out = getattr(res, attr)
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
        r1 = solve_batch(
            g1["weight"],
            g1["density"],
            g1["v0"],
            g1["sigma0"],
            g1["sigma_f"],
            g1["k"],
            g1.get("mass"),
        )
        design[key] = float(getattr(r1, attr)[0])
    return {
        "x_name": x_name,
        "y_name": y_name,
        "units": {"x": AXES[x_name][1], "y": AXES[y_name][1], key: key.rsplit("_", 1)[-1]},
        "x": xs.tolist(),
        "y": ys.tolist(),
        key: out.tolist(),
        "design": design,
        "failed": int(np.count_nonzero(res.status != 0)),
    }


def scaling_view(params, n: int = 61) -> dict:
    """a_max vs R_p: Eq. 11 (Fig. 9), the exact curve at the design's Z0 and Sigma_f/Sigma0."""
    from chute.core.batch import solve_batch
    from chute.core.scaling import EQ11_A_MAX
    from chute.simulation import simulate

    check_known(params, SCENARIO_FIELDS)
    sim = simulate(**scenario_kwargs(params))
    s, p = sim.solution, sim.inputs.params
    r_p = np.logspace(0, 6, n)
    # R_p = rho K v0^6 / (2 W g^2) is proportional to K: the other inputs (so Z0 and
    # Sigma_f/Sigma0) stay the design's
    res = solve_batch(p.weight, p.density, p.v0, p.sigma0, p.sigma_f, p.k * r_p / s.r_p, p.mass)
    return {
        "r_p": r_p.tolist(),
        "a_max_g_eq11": EQ11_A_MAX(r_p).tolist(),
        "a_max_g_exact": res.a_max_g.tolist(),
        "law": {
            "coefficient": EQ11_A_MAX.coefficient,
            "exponent": EQ11_A_MAX.exponent,
            "equation": EQ11_A_MAX.equation,
            "description": EQ11_A_MAX.description,
        },
        "design": {
            "r_p": s.r_p,
            "z0": s.z0,
            "sigma_ratio": p.sigma_f / p.sigma0,
            "a_max_g": s.a_max_g,
            "a_max_g_eq11": float(EQ11_A_MAX(s.r_p)),
        },
    }


def api_map(request: Request) -> Response:
    return json_response(design_map(request.query_params))


def api_scaling(request: Request) -> Response:
    return json_response(scaling_view(request.query_params))


ROUTES = [Route("/api/map", api_map), Route("/api/scaling", api_scaling)]
