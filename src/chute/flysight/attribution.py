"""Why this opening was hard: a jump's opening g as a percentile of a population, attributed to
its measured stage quantities by the model's own sensitivities (issue 30, item 4).

Method
------
The model is the IPM's slider descent (:func:`chute.core.batch.solve_batch`, dSigma/dt(0) = 0):
its peak specific force ``g_model = 1 + a_max / g`` [g] as a function of six factors of the jump,
each the value the jump's fitted model uses:

- ``v0``: speed at the start of slider descent, the fit's (held to the measured stage's when
  the stages are used) [m/s];
- ``k``: the fitted K [-];
- ``sigma0``: the drag area of early pressurization, jumper included (measured on the stage
  when the stages are used) [m^2];
- ``t_ep``: the early-pressurization time [s]. With v0 a factor of its own, t_ep acts only
  through the drag area it lets grow before slider release: the drag area at the start of
  slider descent is ``Sigma_sd = Sigma0 r^(t_ep / t_ep_jump)``, with ``r`` the jump's own
  ``sigma_sd_model / sigma0_model`` (its relative growth per second, ``ln r / t_ep_jump``, held;
  r = 1, no effect, without a measured ramp);
- ``density`` [kg/m^3] and ``weight`` [N]: the inputs.

Sigma_f and the growth rate stay at the jump's own values (not attributed). The reference point
is the population's median of each factor (for K the median of log K). The difference
``g_model(jump) - g_model(reference)`` is split exactly among the six factors by their Shapley
values: over the 2^6 = 64 combinations of each factor at the jump's or the reference's value
(one vectorized solve for all jumps), factor i gets the mean, over the orders in which the
factors can be switched to the jump's values, of the change when it is switched. The
contributions sum to the model's difference; a factor at the reference value gets 0.

Basis: the measured opening g is on its own basis (raw IMU main peak at the IMU's sample times,
or the GNSS |f|), the IPM peak on the continuous one. The contributions are multiplied by the
jump's ``(model_opening_g - 1) / (g_model(jump) - 1)`` (``model_basis_ratio``: the sampling and
filtering of the basis scale the deceleration, not the 1 g), so that they are in g of the
opening-g basis. ``unexplained_g`` is what is left of ``opening_g - median opening g`` (the
population's, on the same basis), split in two: ``model_misfit_g``, ``opening_g -
model_opening_g`` (the fitted model misses this jump's peak by that much), and
``reference_offset_g``, the model at the reference's factors (on the jump's basis) minus the
population's median opening g (what the six factors at their medians do not carry).

Percentile: mid-rank, ``100 (#{g_i < g} + #{g_i = g} / 2) / n`` over the population's opening g on
the jump's basis (the jump itself among them when it belongs to the population); against the
packaged reference population (:data:`REFERENCE_FILE`), the jump's g interpolated in its
percentiles 0-100.

Population: the analysed jumps that are plausible, not flagged ``usable_for_prediction`` false,
K not at a bound, with the six factors and an opening g. With fewer than
:data:`MIN_POPULATION`, or for a single jump, the reference population is the packaged one (the
usable ones of 200 real-like synthetic jumps of one jumper and canopy,
``scripts/build_reference_population.py``), and the text says so.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources

import numpy as np

from chute.flysight.types import Record

#: The six factors attributed: name -> (unit, what it is).
FACTORS = {
    "v0": ("m/s", "speed at the start of slider descent"),
    "k": ("-", "spreading-rate constant K"),
    "sigma0": ("m^2", "drag area of early pressurization, jumper included"),
    "t_ep": ("s", "early-pressurization time"),
    "density": ("kg/m^3", "air density"),
    "weight": ("N", "exit weight"),
}
NAMES = tuple(FACTORS)
#: Fewest jumps of a folder that make it the jumper's own population.
MIN_POPULATION = 10
#: Contributions smaller than this are left out of the text [g].
TEXT_MIN_G = 0.05
#: Most contributions named in the text.
TEXT_MAX = 3
#: The packaged reference population (package chute.flysight).
REFERENCE_FILE = "reference_population.json"
#: How the attribution is made, in words (the JSON's ``method``).
METHOD = (
    "Shapley values of the IPM slider-descent peak 1 + a_max/g (chute.core.batch.solve_batch) "
    "over six factors (v0, K, Sigma0, t_ep, density, weight), each at the jump's or the "
    "reference's value (the population's medians; K's median of log K), 64 solves per jump; "
    "t_ep acts through the drag area grown before slider release (Sigma_sd = Sigma0 "
    "r^(t_ep / t_ep_jump), r the jump's sigma_sd/sigma0 of its model), Sigma_f held at the "
    "jump's. Contributions multiplied by (model_opening_g - 1)/(g_model - 1) (the opening-g "
    "basis); unexplained = opening g - the population's median opening g - their sum. "
    "Percentile: mid-rank on the jump's opening-g basis."
)


@dataclass(frozen=True)
class Contribution(Record):
    """One factor's share of the opening g's departure from the population's median.

    Attributes
    ----------
    name : str  Factor (:data:`FACTORS`).
    value : float  The jump's value [unit].
    population_median : float  The reference's (the population's median) [unit].
    unit : str  Its unit.
    delta_g : float  Its Shapley contribution on the opening-g basis [g].
    delta_sd_g : float or None  How much the factor's own uncertainty (1 sd ``s``, the fit's
        or the stage's) moves the model's peak: half of ``|g_model(x e^(s/x)) - g_model(x
        e^(-s/x))|`` (the factor alone moved, in log: a K with sd ~ K stays positive) at the
        jump's factors, on the opening-g basis [g] (None: the factor is an input, or its sd is
        not determined).
    """

    name: str
    value: float
    population_median: float
    unit: str
    delta_g: float
    delta_sd_g: float | None = None


def mid_rank_percentile(value: float, values: np.ndarray) -> float:
    """Mid-rank percentile of ``value`` among ``values``: 100 (below + equal / 2) / n [%] (nan
    when there are none)."""
    x = np.asarray(values, float)
    if x.size == 0:
        return math.nan
    return float(100.0 * (np.sum(x < value) + 0.5 * np.sum(x == value)) / x.size)


@dataclass(frozen=True)
class Reference(Record):
    """The population a jump is compared with.

    Attributes
    ----------
    kind : str  ``"own"`` (the folder's jumps) or ``"reference"`` (the packaged one).
    n : int  Jumps in it.
    medians : dict  Opening-g basis -> {factor: its median (K: exp of the median of log K)}
        [SI], over the jumps on that basis (a K fitted to the GNSS alone is not an IMU one's).
    opening_g : dict  Opening-g basis -> sorted opening g values (``"own"``) or its percentiles
        0, 1, ..., 100 (``"reference"``) [g].
    description : str  What it is, in words (the text's "of ..."; ``{n}``: the jumps on the
        jump's basis).
    """

    kind: str
    n: int
    medians: dict
    opening_g: dict = field(repr=False)
    description: str = ""
    counts: dict = field(default_factory=dict)

    def percentile(self, g: float, basis: str) -> float | None:
        """Percentile [%] of opening g ``g`` [g] on ``basis`` (module docstring; None when the
        population has no jump on that basis)."""
        x = np.asarray(self.opening_g.get(basis, ()), float)
        if x.size == 0 or not math.isfinite(g):
            return None
        if self.kind == "reference":
            return float(np.interp(g, x, np.linspace(0.0, 100.0, x.size)))
        return mid_rank_percentile(g, x)

    def medians_for(self, basis: str) -> dict | None:
        """The factors' medians on ``basis`` (None without a jump on it)."""
        return self.medians.get(basis)

    def median_g(self, basis: str) -> float | None:
        """Median opening g on ``basis`` [g] (None without one)."""
        x = np.asarray(self.opening_g.get(basis, ()), float)
        return float(np.median(x)) if x.size else None

    def count(self, basis: str) -> int:
        """Jumps with an opening g on ``basis``."""
        if self.kind == "own":
            return len(self.opening_g.get(basis, ()))
        return int(self.counts.get(basis, self.n))


@dataclass(frozen=True)
class Attribution(Record):
    """Why a jump's opening g was what it was (module docstring).

    Attributes
    ----------
    opening_g : float  The jump's opening g [g].
    opening_g_basis : str  Its basis.
    percentile : float or None  Its percentile in the population [%] (mid-rank).
    n : int  Jumps of the population (on the jump's basis).
    compared_with : str  ``"own"`` (the folder's jumps) or ``"reference"`` (the packaged one).
    population_median_g : float or None  The population's median opening g, same basis [g].
    ipm_peak_g : float or None  The IPM slider-descent peak of the jump's factors [g].
    ipm_reference_peak_g : float or None  The same at the reference's factors [g].
    model_basis_ratio : float or None  ``(model_opening_g - 1) / (ipm_peak_g - 1)`` [-].
    contributions : tuple of Contribution  One a factor, largest |delta_g| first.
    unexplained_g : float or None  Departure from the median not carried by the factors [g]:
        ``model_misfit_g + reference_offset_g``.
    model_misfit_g : float or None  ``opening_g - model_opening_g``: the fit's miss of this
        jump's peak [g].
    reference_offset_g : float or None  The model at the reference's factors, on the jump's
        basis, minus the population's median opening g [g].
    plausible : bool or None  The jump's fit is plausible (an implausible one's attribution is
        indicative only).
    note : str or None  Why there is no attribution, or what to keep in mind.
    text : str  One line (the CLI's).
    """

    opening_g: float
    opening_g_basis: str
    percentile: float | None
    n: int
    compared_with: str
    population_median_g: float | None
    ipm_peak_g: float | None
    ipm_reference_peak_g: float | None
    model_basis_ratio: float | None
    contributions: tuple = ()
    unexplained_g: float | None = None
    model_misfit_g: float | None = None
    reference_offset_g: float | None = None
    plausible: bool | None = None
    note: str | None = None
    text: str = ""

    def to_dict(self) -> dict:
        """JSON object (the contributions each a JSON object)."""
        d = super().to_dict()
        d["contributions"] = [c.to_dict() for c in self.contributions]
        return d


def _get(d: dict | None, key: str):
    v = None if d is None else d.get(key)
    return v if isinstance(v, int | float) and not isinstance(v, bool) else None


def factors(jump: dict) -> dict | None:
    """The six factors of one jump's JSON, and the held inputs (``sigma_f``, ``growth``: its
    ``sigma_sd_model / sigma0_model``) [SI]; None when one is missing or not finite."""
    inp = jump.get("inputs") or {}
    s0 = _get(jump, "sigma0_model_m2")
    s_sd = _get(jump, "sigma_sd_model_m2")
    out = {
        "v0": _get(jump, "v0_m_s"),
        "k": _get(jump, "k"),
        "sigma0": s0,
        "t_ep": _get(jump, "t_ep_s"),
        "density": _get(inp, "density_kg_m3"),
        "weight": _get(inp, "weight_n"),
        "sigma_f": _get(inp, "sigma_f_m2"),
    }
    if s0 is not None and s_sd is None:
        s_sd = s0
    if any(v is None or not math.isfinite(v) or v <= 0 for v in out.values()) or s_sd is None:
        return None
    out["growth"] = s_sd / s0
    return out


def factor_sds(jump: dict) -> dict:
    """The 1-sd uncertainty of each factor of a jump's JSON [SI] (None: an input, or not
    determined): the fit's for v0, K and t_ep, the stage's for a measured Sigma0."""
    st = jump.get("stages") or {}
    measured = str(jump.get("sigma0_source") or "").startswith("measured")
    out = {
        "v0": _get(jump, "v0_sd_m_s"),
        "k": _get(jump, "k_sd"),
        "sigma0": _get(st, "sigma0_total_sd_m2") if measured else None,
        "t_ep": _get(jump, "t_ep_sd_s"),
        "density": None,
        "weight": None,
    }
    return {k: v if v is not None and math.isfinite(v) and v > 0 else None for k, v in out.items()}


def usable(jump: dict) -> bool:
    """The jump belongs to a population: analysed, plausible, not flagged
    ``usable_for_prediction`` false, K not at a bound, its factors and opening g known."""
    from chute.flysight.prediction import usable_for_prediction

    return (
        "error" not in jump
        and jump.get("plausible") is True
        and usable_for_prediction(jump)
        and "k" not in (jump.get("at_bound") or ())
        and _get(jump, "opening_g") is not None
        and bool(jump.get("opening_g_basis"))
        and factors(jump) is not None
    )


def own_reference(jumps: list[dict]) -> Reference:
    """The population of a folder's usable jumps (:func:`usable`)."""
    use = [j for j in jumps if usable(j)]
    g: dict[str, list[float]] = {}
    medians = {}
    for j in use:
        g.setdefault(j["opening_g_basis"], []).append(float(j["opening_g"]))
    for basis in g:
        medians[basis] = factor_medians([j for j in use if j["opening_g_basis"] == basis])
    return Reference("own", len(use), medians, {b: sorted(v) for b, v in g.items()}, "your {n}")


def factor_medians(jumps: list[dict]) -> dict:
    """The medians of the six factors over jumps' JSON (K: exp of the median of log K) [SI]."""
    fs = [f for f in (factors(j) for j in jumps) if f is not None]
    out = {}
    for name in NAMES:
        x = np.array([f[name] for f in fs], float)
        if x.size == 0:
            out[name] = None
        elif name == "k":
            out[name] = float(np.exp(np.median(np.log(x))))
        else:
            out[name] = float(np.median(x))
    return out


@lru_cache(maxsize=1)
def reference_population() -> Reference | None:
    """The packaged reference population (:data:`REFERENCE_FILE`; None when it is not there,
    as while ``scripts/build_reference_population.py`` builds it)."""
    try:
        text = resources.files("chute.flysight").joinpath(REFERENCE_FILE).read_text("utf-8")
    except (FileNotFoundError, OSError):
        return None
    try:
        d = json.loads(text)
        return Reference(
            "reference",
            int(d["n_used"]),
            {b: dict(m) for b, m in d["medians"].items()},
            {b: tuple(q) for b, q in d["opening_g_percentiles"].items()},
            d["text"],
            counts=dict(d["n_by_basis"]),
        )
    except (ValueError, KeyError, TypeError, AttributeError):  # a file of another layout
        return None


def reference_summary(ref: Reference) -> dict:
    """The JSON of a reference (its medians, n, kind and words)."""
    return {
        "compared_with": ref.kind,
        "n": ref.n,
        "n_by_basis": {b: ref.count(b) for b in ref.opening_g},
        "description": ref.description,
        "medians": ref.medians,
        "median_opening_g": {b: ref.median_g(b) for b in ref.opening_g},
    }


def _model_g(xs: np.ndarray, held: np.ndarray, parallel: bool) -> np.ndarray:
    """IPM slider-descent peak [g] at factors ``xs[..., 6]`` (:data:`NAMES` order), held
    ``held[..., 3]`` = (sigma_f, growth r, the jump's t_ep)."""
    from chute.core.batch import solve_batch

    v0, k, s0, t_ep, rho, w = (xs[..., i] for i in range(6))
    s_f, r, t_ep_j = held[..., 0], held[..., 1], held[..., 2]
    s_sd = s0 * r ** (t_ep / t_ep_j)
    res = solve_batch(w, rho, v0, s_sd, s_f, k, parallel=parallel)
    return 1.0 + res.a_max_g


def _shapley_weights(n: int) -> np.ndarray:
    """w[s] = s! (n - s - 1)! / n!: the weight of a coalition of s factors."""
    return np.array(
        [math.factorial(s) * math.factorial(n - s - 1) / math.factorial(n) for s in range(n)]
    )


def shapley(jump_x: np.ndarray, ref_x: np.ndarray, held: np.ndarray, parallel: bool = False):
    """Shapley values of the IPM peak over the factors, for many jumps at once.

    Parameters
    ----------
    jump_x, ref_x : ndarray (J, 6)  The factors of each jump and of its reference [SI].
    held : ndarray (J, 3)  Sigma_f [m^2], growth r [-] and the jump's t_ep [s].
    parallel : bool  Use numba's threads in the solve.

    Returns
    -------
    (phi, g_jump, g_ref) : ndarray (J, 6), (J,), (J,)  Contributions [g] (summing to
        ``g_jump - g_ref``), the model peak at the jump's and at the reference's factors [g].
    """
    n = jump_x.shape[1]
    masks = np.arange(2**n)
    bits = ((masks[:, None] >> np.arange(n)) & 1).astype(bool)  # (64, 6)
    xs = np.where(bits[None], jump_x[:, None, :], ref_x[:, None, :])  # (J, 64, 6)
    g = _model_g(xs, np.broadcast_to(held[:, None, :], (*xs.shape[:2], 3)), parallel)
    w = _shapley_weights(n)
    size = bits.sum(1)
    phi = np.zeros(jump_x.shape, float)
    for i in range(n):
        without = masks[~bits[:, i]]
        phi[:, i] = np.sum(w[size[without]] * (g[:, without | (1 << i)] - g[:, without]), axis=1)
    return phi, g[:, -1], g[:, 0]


def spread(x: np.ndarray, sd: np.ndarray, held: np.ndarray, parallel: bool = False) -> np.ndarray:
    """Half of ``|g_model(x_i e^(s_i/x_i)) - g_model(x_i e^(-s_i/x_i))|`` [g], each factor i
    moved alone by its 1-sd ``sd`` (J, 6) [SI; 0 where unknown] at factors ``x`` (J, 6); one
    batch solve, NaN where a solve fails."""
    n = x.shape[1]
    up = np.exp(np.eye(n)[None] * (sd / x)[:, None, :])  # (J, 6, 6): factor i times e^(s/x)
    xs = np.concatenate([x[:, None, :] * up, x[:, None, :] / up], axis=1)  # (J, 12, 6)
    g = _model_g(xs, np.broadcast_to(held[:, None, :], (*xs.shape[:2], 3)), parallel)
    return 0.5 * np.abs(g[:, :n] - g[:, n:])


def attribute(
    jumps: list[dict], reference: Reference, parallel: bool = False
) -> list[Attribution | None]:
    """The attribution of each jump's JSON against ``reference`` (None: no opening g)."""
    out: list[Attribution | None] = [None] * len(jumps)
    rows, xs, held, refs, sds = [], [], [], [], []
    for i, j in enumerate(jumps):
        if "error" in j or _get(j, "opening_g") is None or not j.get("opening_g_basis"):
            continue
        med = reference.medians_for(j["opening_g_basis"]) or {}
        ref_x = [med.get(n) for n in NAMES]
        ref_ok = all(v is not None and math.isfinite(v) for v in ref_x)
        undescribed = j.get("described") is False
        f = None if undescribed else factors(j)
        bound = "k" in (j.get("at_bound") or ())
        if f is None or bound or not ref_ok:
            why = (
                "the model does not describe this opening (described: false)"
                if undescribed
                else "K at a bound of its fit"
                if bound
                else "no jump of the population on its opening-g basis"
                if not ref_ok
                else "a factor is missing"
            )
            out[i] = _finish(j, reference, None, None, None, why)
            continue
        rows.append(i)
        xs.append([f[n] for n in NAMES])
        held.append([f["sigma_f"], f["growth"], f["t_ep"]])
        refs.append(ref_x)
        sd = factor_sds(j)
        sds.append([sd[n] or 0.0 for n in NAMES])
    if not rows:
        return out
    xs_a, held_a = np.array(xs, float), np.array(held, float)
    phi, g_j, g_r = shapley(xs_a, np.array(refs, float), held_a, parallel)
    half = spread(xs_a, np.array(sds, float), held_a, parallel)
    for r, i in enumerate(rows):
        ok = np.all(np.isfinite(phi[r])) and math.isfinite(g_j[r]) and math.isfinite(g_r[r])
        if not ok:
            out[i] = _finish(jumps[i], reference, None, None, None, "the IPM did not solve")
            continue
        out[i] = _finish(
            jumps[i], reference, phi[r], float(g_j[r]), float(g_r[r]), None, half=half[r]
        )
    return out


def _finish(j: dict, ref: Reference, phi, g_j, g_r, why: str | None, half=None) -> Attribution:
    """The record of one jump (``phi`` None: not attributed, ``why``)."""
    g, basis = float(j["opening_g"]), j["opening_g_basis"]
    pct = ref.percentile(g, basis)
    med = ref.median_g(basis)
    contribs: tuple = ()
    unexplained = ratio = misfit = offset = None
    plausible = j.get("plausible")
    note = why
    if phi is not None:
        m = _get(j, "model_opening_g")
        ratio = (m - 1.0) / (g_j - 1.0) if m is not None and g_j > 1.0 else 1.0
        f, med_x, sds = factors(j), ref.medians_for(basis), factor_sds(j)

        def sd_g(k: int, n: str) -> float | None:
            if half is None or sds[n] is None or not math.isfinite(half[k]):
                return None
            return float(abs(ratio) * half[k])

        contribs = tuple(
            sorted(
                (
                    Contribution(
                        n, f[n], med_x[n], FACTORS[n][0], float(ratio * phi[k]), sd_g(k, n)
                    )
                    for k, n in enumerate(NAMES)
                ),
                key=lambda c: -abs(c.delta_g),
            )
        )
        misfit = g - (1.0 + ratio * (g_j - 1.0))  # = opening_g - model_opening_g
        if med is not None:
            unexplained = g - med - sum(c.delta_g for c in contribs)
            offset = unexplained - misfit
        if plausible is not True:
            note = "the jump's fit is not plausible: the attribution is indicative only"
    rec = Attribution(
        opening_g=g, opening_g_basis=basis, percentile=pct, n=ref.count(basis),
        compared_with=ref.kind, population_median_g=med, ipm_peak_g=g_j,
        ipm_reference_peak_g=g_r, model_basis_ratio=ratio, contributions=contribs,
        unexplained_g=unexplained, model_misfit_g=misfit, reference_offset_g=offset,
        plausible=plausible, note=note,
    )  # fmt: skip
    return _with_text(rec, ref)


def _signed(x: float) -> str:
    """``x`` [g] to 0.1 with its sign (no "-0.0")."""
    return f"{round(x, 1) + 0.0:+.1f}"


def _ordinal(p: float) -> str:
    n = int(min(max(round(p), 0), 100))
    suffix = "th" if 10 <= n % 100 <= 20 else {1: "st", 2: "nd", 3: "rd"}.get(n % 10, "th")
    return f"{n}{suffix}"


def _factor_text(c: Contribution, whose: str) -> str:
    if c.name == "k":
        ratio = c.value / c.population_median
        return f"K x{ratio:.0f}" if ratio >= 100 else f"K x{ratio:.2g}"
    label = {"v0": "v0", "sigma0": "Sigma0", "t_ep": "t_ep", "density": "density",
             "weight": "W"}[c.name]  # fmt: skip
    digits = {"v0": 0, "sigma0": 2, "t_ep": 1, "density": 3, "weight": 0}[c.name]
    return (
        f"{label} {c.value:.{digits}f} {c.unit} ({whose} median {c.population_median:.{digits}f})"
    )


def _with_text(a: Attribution, ref: Reference) -> Attribution:
    """The record with its one-line text."""
    from dataclasses import replace

    of = ref.description.format(n=a.n)
    if ref.kind == "own":
        whose = "your"
    else:
        of, whose = f"the {of}", "its"
    head = f"{a.opening_g:.1f} g"
    if a.percentile is not None:
        head += f", {_ordinal(a.percentile)} percentile of {of}"
    else:
        head += f" (no jump of {of} on its basis, {a.opening_g_basis})"
    if not a.contributions:
        return replace(a, text=f"{head}; not attributed: {a.note}")
    parts = [
        f"{_factor_text(c, whose)} {_signed(c.delta_g)}"
        + (f" +/- {c.delta_sd_g:.1f}" if c.delta_sd_g is not None else "")
        + " g"
        for c in a.contributions[:TEXT_MAX]
        if abs(c.delta_g) >= TEXT_MIN_G
    ]
    if a.unexplained_g is not None:
        parts.append(
            f"unexplained {_signed(a.unexplained_g)} g (the fit's miss of this peak "
            f"{_signed(a.model_misfit_g)} g)"
        )
    text = f"{head}: " + ", ".join(parts) if parts else head
    if a.plausible is not True:
        text += " (fit not plausible: indicative)"
    return replace(a, text=text)


def population_attribution(jumps: list[dict]) -> tuple[dict, list[Attribution | None]]:
    """A folder's attribution: the top-level JSON (method, reference) and each jump's record.

    The folder's usable jumps are the population when there are at least
    :data:`MIN_POPULATION`; else the packaged reference population.
    """
    ref = own_reference(jumps)
    if ref.n < MIN_POPULATION:
        ref = reference_population() or ref
    recs = attribute(jumps, ref)
    head = {"method": METHOD, "reference": reference_summary(ref)}
    return head, recs


def jump_attribution(jump: dict) -> Attribution | None:
    """One jump's attribution against the packaged reference population (None without
    it, or without an opening g)."""
    ref = reference_population()
    return None if ref is None else attribute([jump], ref)[0]
