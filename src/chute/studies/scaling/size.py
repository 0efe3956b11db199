"""Size scaling around a reference deployment (the paper's Eqs. 14-20 and Fig. 10).

All construction lengths of chute 1 are multiplied by sigma to give chute 2. Following the paper
("Size Scaling"): ``Sigma0 -> sigma^2 Sigma0``, ``Sigma_f -> sigma^2 Sigma_f``, ``K -> sigma^3 K``
(Eq. 14), and

- **nominal** openings: ``t_ep -> sigma t_ep`` with the same v_ff, W and rho, v0 from Eq. (8);
- **instant** openings (line dumps): ``v0 = v_ff`` for both chutes.

Two methods: ``"power_law"`` (Eqs. 15-16, or 17-18 for instant openings, with the paper's
exponents; v0 from Eq. 8) and ``"simulation"`` (full IPM solves of both designs). The paper's
reference set states v0 = 125 ft/s, but Eq. (8) with its inputs gives 128.2 ft/s; both chutes'
v0 come from Eq. (8) here so that the ratios are those of one consistent model (a ratio of 1 at
sigma = 1).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from chute import budget
from chute.core import scaling
from chute.core.records import with_legacy_keys
from chute.core.results import Renamed, Result
from chute.core.scaling import check_scale_factor
from chute.core.solve import IPMSolution, solve_ipm
from chute.core.two_stage import ReferenceDeployment
from chute.errors import InputError

OPENINGS = ("nominal", "instant")
METHODS = ("power_law", "simulation")


def default_reference() -> ReferenceDeployment:
    """The catalog's reference deployment (the paper's Sabre 150, standard brakes)."""
    from chute.scenario import resolve_inputs

    return from_resolved(resolve_inputs())


def from_resolved(resolved) -> ReferenceDeployment:
    """A :class:`ReferenceDeployment` from :class:`chute.simulation.ResolvedInputs` (needs v_ff, t_ep)."""
    p = resolved.params
    if resolved.v_ff is None or resolved.t_ep is None:
        raise InputError("v0", "size scaling needs v_ff and t_ep (Eq. 8), not v0 directly")
    return ReferenceDeployment(
        p.weight, p.density, resolved.v_ff, resolved.t_ep, p.k, p.sigma0, p.sigma_f, p.mass
    )


@dataclass(frozen=True)
class SizeScalingPoint:
    """Chute 2 (lengths x sigma) relative to chute 1, by one method.

    Attributes
    ----------
    scale : float  Linear scale factor [-] (the paper's sigma; ``sigma``: its deprecated name,
        and the legacy JSON key beside ``scale``).
    opening : str  ``"nominal"`` or ``"instant"``.
    method : str  ``"power_law"`` (Eqs. 15-18) or ``"simulation"`` (full IPM solves).
    v0_ratio : float  v0 of chute 2 over chute 1 [-].
    a_max_ratio : float  Peak deceleration ratio [-].
    t_max_ratio : float  Time-of-peak ratio [-].
    v0_m_s : float  v0 of chute 2 [m/s] (``v0``: its deprecated name).
    a_max_g : float  Peak deceleration of chute 2 [g] (power law: ratio x simulated chute 1).
    t_max_s : float  Time of the peak of chute 2 [s] (power law: ratio x simulated chute 1;
        ``t_max``: its deprecated name).
    a_max_location : str  Where the simulated peak of chute 2 is (``""`` for the power law).
    """

    scale: float
    opening: str
    method: str
    v0_ratio: float
    a_max_ratio: float
    t_max_ratio: float
    v0_m_s: float
    a_max_g: float
    t_max_s: float
    a_max_location: str = ""

    sigma = Renamed("scale")  # the deprecated name, one release

    v0 = Renamed("v0_m_s")  # the deprecated name, one release

    t_max = Renamed("t_max_s")  # the deprecated name, one release

    def to_dict(self) -> dict:
        """Plain dictionary (for JSON): every field, the legacy keys ``sigma`` (the scale
        factor), ``v0`` [m/s] and ``t_max`` [s] kept before their twins ``scale``, ``v0_m_s``
        and ``t_max_s``."""
        return with_legacy_keys(dict(self.__dict__), Renamed.names(type(self)))


def _solve(ref: ReferenceDeployment, opening: str, rtol: float) -> IPMSolution:
    return solve_ipm(
        ref.parameters(opening), rtol=rtol, n_samples=2, deadline=budget.solve_deadline()
    )


def size_scaling(
    sigmas,
    reference: ReferenceDeployment | None = None,
    openings=OPENINGS,
    methods=METHODS,
    rtol: float = 1e-10,
) -> list[SizeScalingPoint]:
    """Size-scaling ratios of chute 2 (lengths x sigma) to chute 1, for each sigma.

    Parameters
    ----------
    sigmas : float or sequence of float  Length scale factors [-], > 0.
    reference : ReferenceDeployment, optional  Chute 1 (default: :func:`default_reference`).
    openings : sequence of str  Among ``"nominal"``, ``"instant"``.
    methods : sequence of str  Among ``"power_law"``, ``"simulation"``.
    rtol : float  Solver tolerance of the simulations.

    Returns
    -------
    list of SizeScalingPoint  Ordered by sigma, then opening, then method.
    """
    ref = default_reference() if reference is None else reference
    sig = [check_scale_factor(s) for s in np.atleast_1d(np.asarray(sigmas, dtype=float))]
    for o in openings:
        if o not in OPENINGS:
            raise InputError("opening", f"must be one of {', '.join(OPENINGS)}, got {o!r}")
    for m in methods:
        if m not in METHODS:
            raise InputError("method", f"must be one of {', '.join(METHODS)}, got {m!r}")
    base = {o: _solve(ref, o, rtol) for o in openings}
    out: list[SizeScalingPoint] = []
    for s in sig:
        chute2 = ref.scaled(s)
        for o in openings:
            b = base[o]
            v0_1, v0_2 = ref.v0(o), chute2.v0(o)
            for m in methods:
                if m == "power_law":
                    if o == "instant":  # Eqs. 17-18
                        ar = float(scaling.a_max_instant_scaled(1.0, s))
                        tr = float(scaling.t_max_instant_scaled(1.0, s))
                    else:  # Eqs. 15-16
                        ar = float(scaling.a_max_size_scaled(1.0, v0_1, v0_2, s))
                        tr = float(scaling.t_max_size_scaled(1.0, v0_1, v0_2, s))
                    peak = (ar * b.a_max_g, tr * b.t_max_s, "")
                else:
                    sol = _solve(chute2, o, rtol)
                    ar, tr = sol.a_max / b.a_max, sol.t_max_s / b.t_max_s
                    peak = (sol.a_max_g, sol.t_max_s, sol.a_max_location)
                out.append(
                    SizeScalingPoint(
                        scale=s,
                        opening=o,
                        method=m,
                        v0_ratio=v0_2 / v0_1,
                        a_max_ratio=ar,
                        t_max_ratio=tr,
                        v0_m_s=v0_2,
                        a_max_g=peak[0],
                        t_max_s=peak[1],
                        a_max_location=peak[2],
                    )
                )
    return out


def large_sigma_limit(sigmas, reference: ReferenceDeployment | None = None) -> dict:
    """Eqs. (19)-(20): the large-sigma limit of nominal size scaling (v0_2 -> v_T2 = v_T1/sigma).

    Returns
    -------
    dict  ``{"sigma", "a_max_ratio", "t_max_ratio"}`` arrays [-].
    """
    ref = default_reference() if reference is None else reference
    s = np.asarray(sigmas, dtype=float)
    v0_1, v_t = ref.v0("nominal"), ref.v_t
    return {
        "sigma": s,
        "a_max_ratio": scaling.a_max_large_sigma(1.0, v0_1, v_t, s),
        "t_max_ratio": scaling.t_max_large_sigma(1.0, v0_1, v_t, s),
    }


def parse_sigmas(value, field: str = "scale") -> list[float]:
    """Scale factors from ``"0.8,0.89,1.2"``, a number or a list; each finite and > 0."""
    items = value.split(",") if isinstance(value, str) else np.atleast_1d(value).tolist()
    out = []
    for part in items:
        try:
            v = float(part)
        except (TypeError, ValueError):
            raise InputError(
                field, f"expected a number or a comma list like 0.8,0.89,1.2; got {value!r}"
            ) from None
        if not (v > 0 and v < float("inf")):
            raise InputError(field, f"scale factors must be finite and > 0, got {part!r}")
        out.append(v)
    return out


@dataclass(frozen=True)
class SizeScalingResult(Result):
    """The size-scaling study (``chute size-scaling``): chute 2 = chute 1 with lengths x sigma.

    Attributes
    ----------
    points : tuple of SizeScalingPoint  By sigma, then opening, then method.
    reference : ReferenceDeployment  Chute 1 [SI].
    openings : tuple of str  The openings computed (``"nominal"``, ``"instant"``).
    warnings : tuple of str  Unusual inputs, unusual scaled chutes, openings without a shock.

    ``to_dict()`` is ``{"points": [...], "warnings": [...]}``; ``chute size-scaling --json``
    prints the list of points (``JSON_LIST``, :func:`chute.core.results.json_document`).
    """

    JSON_LIST: ClassVar[str | None] = "points"
    SAVE_DPI: ClassVar[int] = 130

    points: tuple[SizeScalingPoint, ...]
    reference: ReferenceDeployment
    openings: tuple[str, ...]
    warnings: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, list]:
        """``{"points": [...], "warnings": [...]}``, one object a point."""
        return {"points": [p.to_dict() for p in self.points], "warnings": list(self.warnings)}

    def to_frame(self):
        """One row a point (pandas)."""
        import pandas as pd

        return pd.DataFrame(self.to_dict()["points"])

    def plot(self, ax=None):
        """Fig. 10 (a_max ratio vs sigma, 41 sizes 0.2-3 and the large-sigma limit) on ``ax``
        (new axes if None); returns the axes."""
        from chute.core.results import one_axes
        from chute.plotting.scaling import plot_fig10

        ax = None if ax is None else one_axes(ax)  # refuse a wrong ax before the solves
        dense = size_scaling(np.geomspace(0.2, 3.0, 41), self.reference, self.openings)
        limit = large_sigma_limit(np.geomspace(1.5, 3.0, 20), self.reference)
        return plot_fig10(dense, limit, ax=ax)


def size_scaling_study(scale="0.89", opening: str = "both", **scenario) -> SizeScalingResult:
    """Size scaling around a scenario (chute 1), by power law and by simulation.

    Parameters
    ----------
    scale : str, float or list  Linear scale factor(s) [-] (the paper's sigma of Eqs. 14-20):
        one value or a comma list.
    opening : str  ``"nominal"``, ``"instant"`` or ``"both"``.
    **scenario  Keywords of :func:`chute.scenario.resolve_inputs` (no v0: it comes from Eq. 8).
    """
    from chute.core import envelope
    from chute.scenario import resolve_inputs

    if opening not in (*OPENINGS, "both"):
        raise InputError("opening", f"must be one of nominal, instant, both, got {opening!r}")
    sigmas = parse_sigmas(scale)
    resolved = resolve_inputs(**scenario)
    ref = from_resolved(resolved)
    warnings = list(resolved.warnings)
    for sg in sigmas:  # the scaled chute 2 must stay a possible parachute
        try:
            unusual = envelope.check_all(
                {
                    "sigma0": (ref.sigma0 * sg * sg, "scale"),
                    "sigma_f": (ref.sigma_f * sg * sg, "scale"),
                    "k": (ref.k * sg * sg * sg, "scale"),
                    "t_ep": (ref.t_ep * sg, "scale"),
                }
            )
        except InputError as exc:
            raise InputError(
                "scale", f"scale factor {sg:g} gives a chute 2 with {exc.message}"
            ) from None
        warnings += [f"scale {sg:g}: {text}" for text in unusual]
    openings = OPENINGS if opening == "both" else (opening,)
    points = size_scaling(sigmas, ref, openings)
    for pt in points:
        if pt.method == "simulation" and not pt.a_max_g > 0.0:
            warnings.append(
                f"scale {pt.scale:g} ({pt.opening}): no opening shock, the payload accelerates "
                "throughout slider descent (a_max <= 0)"
            )
    return SizeScalingResult(tuple(points), ref, tuple(openings), tuple(warnings))
