"""The whole-opening model (``--model sequence``) from quantities with units.

>>> from chute.opening_scenario import simulate_opening
>>> sim = simulate_opening(canopy_mass="3 kg", line_frequency="6 Hz")  # doctest: +SKIP
>>> sim.to_dict()["stages"][0]["name"]  # doctest: +SKIP
'line_stretch'

The scenario (weight, density, v_ff, t_ep, K, Sigma0, Sigma_f, canopy) is resolved exactly as for
``chute simulate`` (:func:`chute.simulation.resolve_inputs`); the options below add the two-body, line
and glide inputs. Defaults and their sources: docs/sequence.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from chute.core import ipm
from chute.core.constants import G0
from chute.core.inputs import t_f_estimate
from chute.core.opening.model import OpeningParameters, stiffness_from_ea, stiffness_from_frequency
from chute.core.opening.solution import OpeningSolution
from chute.core.opening.solve import solve_opening
from chute.core.results import Result, one_axes
from chute.errors import InputError, check_positive
from chute.methods.human import HumanMetrics, HumanSettings, human_metrics, legacy_human_keywords
from chute.units import parse_angle, parse_dimensionless, parse_mass, parse_quantity

#: Defaults of the sequence-only inputs: (value in SI, source). docs/sequence.md explains each.
DEFAULTS: dict[str, tuple[Any, str]] = {
    "canopy_mass": (3.0, "assumed: a ~150 ft^2 sport main with lines and slider"),
    "line_frequency": (6.0, "paper: riser loads carry 4-8 Hz fluctuations (mid-range)"),
    "line_damping": (0.15, "assumed"),
    "path_angle": (math.pi / 2, "paper: vertical descent through the opening (1st approximation)"),
    "glide_ratio": (2.5, "assumed: typical sport canopy"),
    "snatch_speed": (10.0, "assumed"),
    "line_length": (3.0, "assumed: sport main lines plus risers"),
    "apparent_mass_coeff": (0.02, "paper: included air rho S_f L_thick (200 ft^2, 1 ft cells)"),
    "payload_drag_area": (0.5, "assumed: below the 0.58 m^2 implied by the paper's 176 ft/s"),
    "glide_sink": (5.0, "issue 8: steady vertical speed under canopy ~5 m/s"),
    "glide_tau": (1.0, "assumed"),
    "glide_duration": (4.0, "assumed: long enough for the surge"),
    "fill_time": (0.0, "paper, Eq. 8: Sigma0 from the start of early pressurization"),
}

#: keyword -> (dimension for chute.units, or "dimensionless"/"angle"/"mass")
_KINDS = {
    "canopy_mass": "mass",
    "line_frequency": "frequency",
    "line_ea": "force",
    "line_damping": "dimensionless",
    "path_angle": "angle",
    "glide_ratio": "dimensionless",
    "snatch_speed": "speed",
    "line_length": "length",
    "apparent_mass_coeff": "dimensionless",
    "payload_drag_area": "area",
    "glide_sink": "speed",
    "glide_tau": "time",
    "glide_duration": "time",
    "fill_time": "time",
}
SEQUENCE_OPTIONS = tuple(_KINDS) + ("rigid_lines",)


def _parse(name: str, value: Any) -> float:
    kind = _KINDS[name]
    if kind == "dimensionless":
        return parse_dimensionless(value, name)
    if kind == "angle":
        return parse_angle(value, name)
    if kind == "mass":
        return parse_mass(value, name)
    return parse_quantity(value, name, kind)


@dataclass(frozen=True)
class OpeningSimulation(Result):
    """One whole-opening scenario: inputs, the solve and its diagnostics.

    Attributes
    ----------
    inputs : chute.simulation.ResolvedInputs  The common scenario (weight, density, K, Sigma0, ...).
    params : OpeningParameters  What was solved [SI].
    solution : OpeningSolution  The solve.
    line_frequency : float or None  Line-mode frequency [Hz] (None: rigid lines).
    v0_eq8 : float  Eq. 8's v0 (constant Sigma0, one body, no payload drag) for comparison [m/s].
    warnings : tuple of str  Diagnostics in words.
    sources : dict  Sequence input -> where its value came from.
    """

    inputs: Any
    params: OpeningParameters
    solution: OpeningSolution
    line_frequency: float | None
    v0_eq8: float
    warnings: tuple[str, ...]
    sources: dict = field(default_factory=dict, compare=False)

    def to_frame(self):
        """The whole-opening time series (the ``--csv`` columns, units in the names)."""
        import pandas as pd

        from chute.io.opening import COLUMNS, opening_columns

        return pd.DataFrame(opening_columns(self.solution), columns=list(COLUMNS))

    def plot(self, ax=None, **kw):
        """The payload's deceleration and specific force [g] on ``ax`` (one Axes; new if None);
        returns the Axes (``kw``: matplotlib line keywords)."""
        from chute.plotting.opening import plot_opening_loads

        return plot_opening_loads(self.solution, ax=one_axes(ax), **kw)

    def figure(self):
        """The figure of :meth:`save` and ``chute simulate --model sequence --plot``: loads,
        speeds and drag areas stacked (stages marked), the inputs in a footer."""
        from chute.plotting.opening import opening_figure

        return opening_figure(self.solution, title=f"whole opening: {self.inputs.label}")

    @legacy_human_keywords
    def human(
        self, *, fill_fraction: float = 1.0, human_settings: HumanSettings | None = None
    ) -> HumanMetrics:
        """Human-factors metrics (:func:`chute.methods.human.human_metrics`, whose deprecated
        keywords work here too) of the payload's deceleration along its path, from line
        stretch; the opening ends when Sigma reaches Sigma_f (``fill_fraction`` of it)."""
        s = self.solution
        return human_metrics(
            s.t, s.decel_g * G0, v=s.w_p, sigma=s.sigma, sigma_f=self.params.sigma_f,
            fill_fraction=fill_fraction, t_line_stretch=0.0, human_settings=human_settings,
            notes=("sequence model: payload deceleration along its path",),
        )  # fmt: skip

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary: the keys of ``chute simulate --json`` plus the sequence's own.

        Times are since line stretch, except ``t_f_s`` (slider-descent duration, as in the IPM).
        ``a_max_location`` is the stage holding the largest payload deceleration.
        """
        from chute.simulation import EQ3_HOLDS_BELOW

        s, p, i = self.solution, self.params, self.inputs
        w = p.weight
        sd = s.stage_of("slider_descent")
        t_f = sd.t_end - sd.t_start
        lhs = (p.sigma_f - p.sigma0) / p.sigma0
        rhs3 = (s.v0**2 - s.v_f**2) / s.v_f**2
        eq3 = lhs / rhs3 if rhs3 > 0 else math.inf
        status3 = "holds" if eq3 < EQ3_HOLDS_BELOW else ("marginal" if eq3 <= 1.0 else "violated")
        d = {
            "model": "sequence",
            "time_origin": "line_stretch",
            "a_max_g": s.a_max_g,
            "a_max_m_s2": s.a_max_g * G0,
            "t_max_s": s.t_max,
            "a_max_location": s.a_max_stage,
            "accelerating_throughout": bool(s.a_max_g <= 0.0),
            "t_f_s": t_f,
            "t_f_estimate_s": t_f_estimate(s.v0, p.k, p.sigma0, p.sigma_f, p.g),
            "v0_m_s": s.v0,
            "v0_eq8_m_s": self.v0_eq8,
            "v_f_m_s": s.v_f,
            "v_t_m_s": ipm.terminal_speed(w, p.density, p.sigma0),
            "r_p": ipm.r_p(p.density, p.k, s.v0, w, p.g),
            "z0": ipm.z0(s.v0, w, p.density, p.sigma0),
            "eq3_ratio": eq3,
            "eq3_status": status3,
            "eq3_sensitivity": None,  # the IPM's Eq. 4 is not this model's slider equation
            "early_pressurization_a_g": s.stage_of("early_pressurization").peak_g,
            "status": "complete",
            "message": (
                f"line stretch to glide: Sigma_f reached at {s.t_full:.4g} s, then "
                f"{p.glide_duration:.3g} s of glide"
            ),
            "human": self.human().to_dict(),
            "warnings": list(self.warnings),
            "canopy": i.label,
            "label": i.label,
            "imu_peak_g": s.imu_peak_g,
            "t_imu_peak_s": s.t_imu_peak,
            "riser_peak_n": max(st.riser_peak for st in s.stages if math.isfinite(st.riser_peak)),
            "t_full_inflation_s": s.t_full,
            "v_end_m_s": s.v_end,
            "vertical_speed_end_m_s": s.w_end,
            "stages": [st.to_dict() for st in s.stages],
            "inputs": {
                "weight_n": w,
                "mass_kg": p.m_p + p.m_c,
                "density_kg_m3": p.density,
                "v0_m_s": None,
                "k": p.k,
                "sigma0_m2": p.sigma0,
                "sigma_f_m2": p.sigma_f,
                "dsigma0_m2_s": 0.0,
                "v_ff_m_s": p.v_ff,
                "t_ep_s": p.t_ep,
                "altitude_m": i.altitude,
                "area_m2": i.area,
                "payload_mass_kg": p.m_p,
                "canopy_mass_kg": p.m_c,
                "line_frequency_hz": self.line_frequency,
                "line_stiffness_n_m": p.line_stiffness,
                "line_damping": p.line_damping,
                "line_length_m": p.line_length,
                "path_angle_deg": math.degrees(p.path_angle),
                "snatch_speed_m_s": p.snatch_dv,
                "apparent_mass_coeff": p.apparent_mass_coeff,
                "payload_drag_area_m2": p.payload_drag_area,
                "glide_ratio": p.glide_ratio,
                "glide_sink_m_s": p.glide_sink,
                "glide_tau_s": p.glide_tau,
                "glide_duration_s": p.glide_duration,
                "fill_time_s": p.t_fill,
                "sigma_glide_m2": p.sigma_glide,
            },
            "sources": {**i.sources, **self.sources},
        }
        return d


def resolve_opening(**kwargs: Any) -> tuple[Any, OpeningParameters, float | None, dict]:
    """Resolve the scenario and the sequence inputs into :class:`OpeningParameters`.

    Keywords: those of :func:`chute.simulation.resolve_inputs` (except v0 and dsigma0: the sequence starts
    at line stretch from v_ff) plus ``canopy_mass``, ``line_frequency`` or ``line_ea``,
    ``line_damping``, ``path_angle``, ``glide_ratio``, ``snatch_speed``, ``line_length``,
    ``apparent_mass_coeff``, ``payload_drag_area``, ``glide_sink``, ``glide_tau``,
    ``glide_duration``, ``fill_time`` (quantities with units) and ``rigid_lines`` (bool).

    Returns ``(ResolvedInputs, OpeningParameters, line frequency [Hz] or None, sources)``.
    """
    from chute.scenario import resolve_inputs

    seq = {k: kwargs.pop(k) for k in list(kwargs) if k in SEQUENCE_OPTIONS}
    for name in ("v0", "dsigma0"):
        if kwargs.get(name) is not None:
            raise InputError(
                name, "not used by the sequence model (it starts at line stretch from v_ff, t_ep)"
            )
    inputs = resolve_inputs(**kwargs)
    ip = inputs.params
    rigid = bool(seq.pop("rigid_lines", False))
    if rigid and (seq.get("line_frequency") is not None or seq.get("line_ea") is not None):
        raise InputError("rigid_lines", "give rigid_lines or line_frequency/line_ea, not both")
    if seq.get("line_frequency") is not None and seq.get("line_ea") is not None:
        raise InputError("line_ea", "give line_frequency or line_ea, not both")
    val: dict[str, float] = {}
    sources: dict[str, str] = {}
    for name in _KINDS:
        given = seq.get(name)
        if given is not None:
            val[name] = _parse(name, given)
            sources[name] = "option"
        elif name in DEFAULTS:
            val[name], sources[name] = DEFAULTS[name]
    m_total = ip.total_mass
    m_c = check_positive("canopy_mass", val["canopy_mass"], allow_zero=rigid)
    if m_c >= m_total:
        raise InputError(
            "canopy_mass", f"must be below the total mass {m_total:.6g} kg (weight / g)"
        )
    g = ip.weight / m_total
    m_p = m_total - m_c
    c_a = check_positive("apparent_mass_coeff", val["apparent_mass_coeff"], allow_zero=True)
    freq = None
    if rigid:
        k_l = None
        sources["line_frequency"] = "rigid lines (option)"
    elif "line_ea" in sources:
        k_l = stiffness_from_ea(val["line_ea"], val["line_length"])
    else:
        freq = check_positive("line_frequency", val["line_frequency"])
        k_l = stiffness_from_frequency(freq, m_p, m_c, c_a, ip.density, ip.sigma_f)
    if inputs.v_ff is None or inputs.t_ep is None:
        raise InputError("v_ff", "the sequence model needs v_ff and t_ep")
    try:
        params = _parameters(inputs, m_p, m_c, k_l, c_a, g, val)
    except InputError as exc:  # name the option the user gave, not the core's field
        field_name = _PARAM_FIELD.get(exc.field, exc.field)
        raise InputError(field_name, exc.message) from None
    return inputs, params, freq, sources


#: core field -> keyword of resolve_opening, for error messages
_PARAM_FIELD = {
    "t_fill": "fill_time",
    "snatch_dv": "snatch_speed",
    "m_c": "canopy_mass",
    "m_p": "canopy_mass",
    "line_stiffness": "line_frequency",
    "t_ep": "t_ep",
}


def _parameters(inputs, m_p, m_c, k_l, c_a, g, val) -> OpeningParameters:
    return OpeningParameters(
        m_p=m_p,
        m_c=m_c,
        **inputs.values("density", "v_ff", "t_ep", "k", "sigma0", "sigma_f"),
        path_angle=val["path_angle"],
        snatch_dv=val["snatch_speed"],
        line_length=val["line_length"],
        line_stiffness=k_l,
        line_damping=val["line_damping"],
        apparent_mass_coeff=c_a,
        payload_drag_area=val["payload_drag_area"],
        glide_ratio=val["glide_ratio"],
        glide_sink=val["glide_sink"],
        glide_tau=val["glide_tau"],
        glide_duration=val["glide_duration"],
        t_fill=check_positive("fill_time", val["fill_time"], allow_zero=True),
        g=g,
    )


def simulate_opening(**kwargs: Any) -> OpeningSimulation:
    """Resolve the inputs (see :func:`resolve_opening`), solve the whole opening, diagnose it.

    Raises
    ------
    InputError  For a bad input (the message names the field).
    ModelError  When a stage cannot reach its end within its bounds.
    """
    inputs, params, freq, sources = resolve_opening(**kwargs)
    sol = solve_opening(params)
    warnings = []
    if sol.a_max_stage in ("line_stretch", "early_pressurization"):
        warnings.append(
            f"the largest deceleration ({sol.a_max_g:.3g} g) is in {sol.a_max_stage}, before slider "
            "descent: the IPM alone does not give this opening shock"
        )
    if not sol.rigid:
        slack = np.flatnonzero((sol.riser_force <= 0.0) & (sol.t > 0.0))
        if slack.size:
            warnings.append(
                f"the lines went slack (no riser force) at {sol.t[slack[0]]:.3g} s after line "
                "stretch: the canopy overran the jumper"
            )
    if abs(sol.w_end - params.glide_sink) > 0.2 * params.glide_sink:
        warnings.append(
            f"vertical speed at the end ({sol.w_end:.3g} m/s) is not yet the steady glide's "
            f"{params.glide_sink:.3g} m/s: lengthen glide_duration"
        )
    return OpeningSimulation(inputs, params, sol, freq, inputs.params.v0, tuple(warnings), sources)
