"""The notebook-facing API: quantities with units in, IPM results out.

>>> from chute.simulation import simulate
>>> sim = simulate(weight="205 lbf", altitude="4000 ft", v_ff="176 ft/s", t_ep="1.18 s",
...                canopy="Sabre 150")
>>> round(sim.solution.a_max_g, 2)  # doctest: +SKIP
4.65

Every dimensional input is a string with a unit or a pint Quantity (bare numbers are refused);
K is dimensionless. Inputs not given come from the canopy (``canopy=``) or, failing that, from the
paper's reference deployment (Sabre 150, standard brakes): see :mod:`chute.catalog`.

Parsing and defaulting the inputs (:func:`resolve_inputs`, :class:`ResolvedInputs`) live in
:mod:`chute.scenario` and are re-exported here; this module solves and diagnoses them
(:func:`simulate`, :func:`diagnose`, :class:`Simulation` and its JSON).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from chute.core.constants import G0
from chute.core.results import Result, one_axes
from chute.core.solve import IPMSolution, solve_ipm
from chute.errors import ModelError
from chute.methods.human import (
    HumanMetrics,
    HumanSettings,
    legacy_human_keywords,
    model_opening_human,
)
from chute.scenario import ResolvedInputs, resolve_inputs

#: Eq. 3 ratio below which the slow-opening, quick-deceleration approximation is taken to hold.
EQ3_HOLDS_BELOW = 0.1


@dataclass(frozen=True)
class Simulation(Result):
    """One IPM scenario: its inputs, the slider-descent solution and the validity diagnostics.

    Attributes
    ----------
    inputs : ResolvedInputs  What was solved, with the source of each value.
    solution : IPMSolution  The slider-descent solve.
    early_pressurization_a_g : float or None  Deceleration at the start of early pressurization,
        (1/2 rho Sigma0 v_ff^2 - W) / (m G0) [g] — the largest load of that stage under Eq. 8's
        constant-Sigma0 assumption; None when v_ff is unknown.
    eq3_status : str  "holds" (Eq. 3 ratio < 0.1), "marginal" (0.1-1) or "violated" (> 1).
    warnings : tuple of str  Validity warnings in words.
    eq3 : Eq3Sensitivity or None  When Eq. 3 does not hold: a_max with Sigma(t) kept in the
        slider equation (:mod:`chute.core.eq3`), what the violated ratio means for a_max.
    """

    inputs: ResolvedInputs
    solution: IPMSolution
    early_pressurization_a_g: float | None
    eq3_status: str
    warnings: tuple[str, ...]
    eq3: Any = None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary, SI units in the key names.

        When the payload accelerates throughout slider descent (``accelerating_throughout``),
        there is no opening shock: ``a_max_g``, ``a_max_m_s2`` and ``t_max_s`` are None and
        ``a_max_location`` is ``"none"``.
        """
        s, p = self.solution, self.inputs.params
        acc = s.accelerating_throughout
        return {
            "a_max_g": None if acc else s.a_max_g,
            "a_max_m_s2": None if acc else s.a_max,
            "t_max_s": None if acc else s.t_max_s,
            "a_max_location": "none" if acc else s.a_max_location,
            "accelerating_throughout": acc,
            "t_f_s": s.t_f_s,
            "t_f_estimate_s": s.t_f_estimate,
            "v0_m_s": p.v0,
            "v_f_m_s": s.v_f,
            "v_t_m_s": s.v_t,
            "r_p": s.r_p,
            "z0": s.z0,
            "eq3_ratio": s.eq3_ratio,
            "eq3_status": self.eq3_status,
            "eq3_sensitivity": None if self.eq3 is None else self.eq3.to_dict(),
            "early_pressurization_a_g": self.early_pressurization_a_g,
            "status": s.status,
            "message": s.message,
            "warnings": list(self.warnings),
            "canopy": self.inputs.label,
            "label": self.inputs.label,
            "inputs": {
                "weight_n": p.weight,
                "mass_kg": p.total_mass,
                "density_kg_m3": p.density,
                "v0_m_s": p.v0,
                "k": p.k,
                "sigma0_m2": p.sigma0,
                "sigma_f_m2": p.sigma_f,
                "dsigma0_m2_s": p.dsigma0,
                "v_ff_m_s": self.inputs.v_ff,
                "t_ep_s": self.inputs.t_ep,
                "altitude_m": self.inputs.altitude,
                "area_m2": self.inputs.area,
            },
            "sources": dict(self.inputs.sources),
            "human": self.human().to_dict(),
        }

    def to_frame(self):
        """The slider-descent time series (the ``--csv`` columns, units in the names)."""
        import pandas as pd

        from chute.io.timeseries import COLUMNS, timeseries_columns

        return pd.DataFrame(timeseries_columns(self.solution), columns=list(COLUMNS))

    def plot(self, ax=None, **kw):
        """a(t) [g] of the slider descent on ``ax`` (one Axes; new if None); returns the Axes
        (``kw``: matplotlib line keywords)."""
        from chute.plotting.timeseries import plot_deceleration

        return plot_deceleration(self.solution, ax=one_axes(ax), **kw)

    def figure(self):
        """The figure of :meth:`save` and ``chute simulate --plot``: a(t) [g], v(t), Sigma(t)
        stacked, the inputs in a footer."""
        from chute.plotting.timeseries import solution_figure

        return solution_figure(self.solution, title=f"IPM slider descent: {self.inputs.label}")

    @legacy_human_keywords
    def human(
        self, *, fill_fraction: float = 1.0, human_settings: HumanSettings | None = None
    ) -> HumanMetrics:
        """Human-factors metrics of this opening (:func:`chute.methods.human.model_opening_human`;
        its former keywords of ``human_settings`` still work, deprecated)."""
        s, i = self.solution, self.inputs
        return model_opening_human(
            i.params, i.v_ff, i.t_ep, t=s.t, v=s.v, a=s.a, sigma=s.sigma,
            fill_fraction=fill_fraction, human_settings=human_settings,
        )  # fmt: skip


def diagnose(inputs: ResolvedInputs, solution: IPMSolution) -> Simulation:
    """Attach the IPM's own validity diagnostics to a solve (paper: Eq. 3, early pressurization)."""
    s, p = solution, inputs.params
    warnings: list[str] = list(inputs.warnings)
    r3 = s.eq3_ratio
    eq3 = "holds" if r3 < EQ3_HOLDS_BELOW else ("marginal" if r3 <= 1.0 else "violated")
    sens = None
    if eq3 != "holds":
        text = (
            f"Eq. 3 ratio {r3:.3g} ({eq3}): the slow-opening, quick-deceleration approximation "
            "behind Eq. 6 needs it << 1"
        )
        if not s.accelerating_throughout:
            from chute.core.eq3 import eq3_sensitivity

            try:
                sens = eq3_sensitivity(p, s.a_max_g)
                text += "; " + sens.sentence(p.sigma0, p.sigma_f)
            except (ValueError, ArithmeticError, IndexError):  # the variant failed: say less
                sens = None
        warnings.append(text)
    ep_g = None
    if inputs.v_ff is not None:
        ep_g = (0.5 * p.density * p.sigma0 * inputs.v_ff**2 - p.weight) / (p.total_mass * G0)
        if ep_g > s.a_max_g and not s.accelerating_throughout:
            warnings.append(
                f"early-pressurization load ({ep_g:.3g} g at 1/2 rho Sigma0 v_ff^2) exceeds the "
                f"slider-descent peak ({s.a_max_g:.3g} g): the IPM does not give this opening shock"
            )
    if s.accelerating_throughout:
        warnings.append(
            "no opening shock: the payload accelerates throughout slider descent (the deceleration "
            f"never exceeds {s.a_max_g:.3g} g), so no a_max is reported"
        )
    elif s.a_max_location == "start":
        warnings.append("the peak is at the start of slider descent (t = 0): a(0) = (Z0 - 1) g")
    elif s.a_max_location == "end":
        warnings.append("the peak is at the end of slider descent (t = t_f): it depends on Sigma_f")
    return Simulation(inputs, s, ep_g, eq3, tuple(warnings), sens)


def simulate(**kwargs: Any) -> Simulation:
    """Resolve the inputs (see :func:`resolve_inputs`), solve the IPM and diagnose it.

    Raises
    ------
    InputError  For a bad input (the message names the field).
    ModelError  When the canopy never reaches Sigma_f.
    """
    inputs = resolve_inputs(**kwargs)
    from chute import budget

    try:
        solution = solve_ipm(inputs.params, deadline=budget.solve_deadline())
        if solution.t_f_s > SLIDER_DESCENT_MAX:
            raise ModelError(
                f"the canopy takes {solution.t_f_s:.3g} s to reach full drag area (slider descent "
                f"longer than {SLIDER_DESCENT_MAX:g} s, R_p = {solution.r_p:.3g}): that is not an "
                "opening; check K, the weight and the drag areas"
            )
    except ModelError as exc:  # the unusual inputs behind a failed solve go with it
        exc.warnings = tuple(inputs.warnings)
        raise
    return diagnose(inputs, solution)


#: A slider descent longer than this is refused [s]: real ones last ~0.5-5 s (the paper); the
#: IPM solved for K 1e-9 gives hours, a number that describes no opening.
SLIDER_DESCENT_MAX = 600.0
