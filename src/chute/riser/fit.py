"""Fit K on a reference jump and predict the other jumps of a configuration.

The paper's procedure ("Input Parameters", "Theory Meets Experiment"): on the reference jump,
measure t_ep between the snatch peak and the beginning of the slider-descent peak, take v0 from
Eq. 8, and match the IPM to the slider-descent part of the record to fix K (optionally Sigma0).
Every other jump of the configuration is then predicted with the same K, Sigma0, Sigma_f, W and
rho, changing v0 alone (from its own t_ep by Eq. 8).

Least squares (``scipy.optimize.least_squares``) on the raw payload deceleration
``a_g = (F/m_p - g)/G0`` over the fit window (start of slider descent to end of inflation, as
detected by :mod:`chute.riser.stages`); the 4-8 Hz line oscillation is zero-mean about the
model force, so the model passes through it at mid-amplitude. With ``fit_t_ep`` (default) the
early-pressurization time is fitted too (v0 follows from it by Eq. 8): the low-pass "beginning
of the peak" is biased early by a few tens of ms, and the offset found on the reference jump is
applied to the detected t_ep of every predicted jump of the configuration.

Standard errors: ``sqrt(diag(s^2 (J^T J)^-1))`` with ``s^2`` the residual variance, inflated by
``n / n_eff`` where ``n_eff = n / tau_int`` and ``tau_int = 1 + 2 sum rho_k`` is the integrated
autocorrelation time of the residuals (sum over the initial positive sequence): residuals at
1000 Hz are strongly correlated (line oscillation, drag fluctuation), and the naive standard
error would be too small by ``sqrt(tau_int)``. Both are reported.

Match criterion: :mod:`chute.riser.match`. The model and the fixed inputs are in
:mod:`chute.riser.fit_model`, the result types and their JSON in
:mod:`chute.riser.fit_results`, the residual autocorrelation in :mod:`chute.signal`;
they are re-exported here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from chute.core.constants import G0
from chute.core.records import JsonRecord, legacy_keywords
from chute.errors import InputError, ModelError
from chute.riser.fit_model import (
    LINE_FREQUENCY_DEFAULT_HZ,
    LINE_ZETA,
    T_EP_RANGE_S,
    Configuration,
    two_stage_deceleration,
)
from chute.riser.fit_results import JumpComparison, ReferenceFit, RiserFit, SequenceFitResult
from chute.riser.match import estimate_line_frequency, line_filter, match_metrics
from chute.riser.stages import Stages, detect_stages, force_to_deceleration
from chute.signal import inflated_standard_errors


def _data_g(force: np.ndarray, cfg: Configuration) -> np.ndarray:
    return force_to_deceleration(force, cfg.m_p, cfg.g) / G0


def _window(t: np.ndarray, stages: Stages) -> np.ndarray:
    sel = (t >= stages.t_sd_start) & (t <= stages.t_end)
    if sel.sum() < 3:
        raise InputError("file", "slider-descent window holds fewer than 3 samples")
    return sel


def compare(
    record, cfg: Configuration, k: float, sigma0: float, t_ep: float, stages: Stages
) -> JumpComparison:
    """Compare the model with given K, Sigma0, t_ep to one record (see :mod:`.match`)."""
    t, force = record.t, record.force
    a_model, sol, v0 = two_stage_deceleration(t - stages.t_snatch, cfg, t_ep, k, sigma0)
    a_model[t < stages.t_snatch] = np.nan
    a_data = _data_g(force, cfg)
    trend = _data_g(stages.trend, cfg)
    light = _data_g(stages.light, cfg)
    sel = _window(t, stages)
    t_sd = stages.t_snatch + t_ep
    metrics = match_metrics(t, a_model / G0, trend, light, sel, t_sd, sol, stages.cutoff_hz)
    return JumpComparison(
        file=record.source,
        t_ep_s=float(t_ep),
        t_ep_detected_s=stages.t_ep,
        v0_m_s=v0,
        k=float(k),
        sigma0_m2=float(sigma0),
        t_snatch_s=stages.t_snatch,
        t_sd_start_s=t_sd,
        window=(float(t[sel][0]), float(t[sel][-1])),
        metrics=metrics,
        solution=sol,
        stages=stages,
        t=t,
        a_g_data=a_data,
        a_g_trend=trend,
        a_g_model=a_model / G0,
        interpolated=tuple(getattr(record, "interpolated", ())),
    )


def _stages(record, cfg: Configuration, source: str) -> Stages:
    return detect_stages(
        record.t,
        record.force,
        record.switch,
        source=source,
        payload_mass=cfg.m_p,
        g=cfg.g,
        field_name=f"file {record.source}",
    )


def fit_reference(
    record,
    cfg: Configuration,
    *,
    k0: float = 0.08,
    fit_t_ep: bool = True,
    fit_sigma0: bool = False,
    source: str = "auto",
    lead_s: float = 0.2,
    line_frequency: float | str | None = "auto",
    line_zeta: float = LINE_ZETA,
) -> ReferenceFit:
    """Fit K (and t_ep, optionally Sigma0) to the slider-descent part of a reference record.

    Parameters
    ----------
    record : RiserLoad  The reference jump (``t`` [s], ``force`` [N], ``switch``, ``source``).
    cfg : Configuration  Fixed inputs; ``cfg.sigma0`` is the start value when fitted.
    k0 : float  Starting value of K [-].
    fit_t_ep : bool  Fit t_ep too (within +/- 0.3 s of the detected value).
    fit_sigma0 : bool  Fit Sigma0 too.
    source : str  Stage source: ``"auto"``, ``"peak"`` or ``"switch"``.
    lead_s : float  The fit window starts this long before the detected start of slider
        descent (in early pressurization, where the model does not depend on K) [s].
    line_frequency : "auto", float or None
        Natural frequency of the line/riser spring-damper [Hz] through which the model force is
        passed before comparison ("auto": the spectral peak of the record in 3-10 Hz; None: no
        line dynamics). Without it K is biased high by a few percent (second-order lag
        ``-F''/w^2`` of the spring: about +3 % at 6 Hz, +9 % at 4 Hz on the reference jump).
    line_zeta : float  Damping ratio assumed for the line dynamics [-].
    """
    from scipy.optimize import least_squares

    if not (k0 > 0 and math.isfinite(k0)):
        raise InputError("k_start", f"start value of K must be > 0, got {k0!r}")
    st = _stages(record, cfg, source)
    t = record.t
    sel = _window(t, st) | (
        (t >= st.t_sd_start - lead_s) & (t >= st.t_snatch + 0.1 * st.t_ep) & (t <= st.t_end)
    )
    tw, yw = t[sel] - st.t_snatch, _data_g(record.force, cfg)[sel]
    names, x0, lo, hi = _free_parameters(st, cfg, k0, fit_t_ep, fit_sigma0)

    def unpack(x):
        d = dict(zip(names, x, strict=True))
        return (
            math.exp(d["log_k"]),
            d.get("t_ep", st.t_ep),
            math.exp(d["log_sigma0"]) if "log_sigma0" in d else cfg.sigma0,
        )

    f_line = _line_frequency(record, st, line_frequency)
    if math.isfinite(f_line):
        dt_f = min(1e-3, float(np.median(np.diff(t))))
        t_fine = np.arange(0.0, tw.max() + 2 * dt_f, dt_f)

    def resid(x):
        k, t_ep, s0 = unpack(x)
        try:
            if math.isfinite(f_line):
                a, _, _ = two_stage_deceleration(t_fine, cfg, t_ep, k, s0)
                f = line_filter(t_fine, cfg.m_p * (cfg.g + a), f_line, line_zeta)
                a = np.interp(tw, t_fine, f / cfg.m_p - cfg.g)
            else:
                a, _, _ = two_stage_deceleration(tw, cfg, t_ep, k, s0)
        except (ModelError, InputError):
            return np.full(yw.size, 1e3)
        return a / G0 - yw

    res = least_squares(resid, x0, bounds=(lo, hi), diff_step=1e-5, x_scale="jac")
    if not res.success:
        raise ModelError(f"the K fit did not converge: {res.message}")
    k, t_ep, s0 = unpack(res.x)
    r = res.fun
    n = r.size
    sd, sd_naive, tau = inflated_standard_errors(res, len(names))
    # the parameters are log K and log Sigma0: d(exp x) = exp(x) dx
    k_sd, k_sd_naive = k * sd[0], k * sd_naive[0]
    t_sd = float(sd[names.index("t_ep")]) if fit_t_ep else math.nan
    s0_sd = float(s0 * sd[names.index("log_sigma0")]) if fit_sigma0 else math.nan
    comp = compare(record, cfg, k, s0, t_ep, st)
    return ReferenceFit(
        comparison=comp,
        k=k,
        k_stderr=float(k_sd),
        k_stderr_naive=float(k_sd_naive),
        sigma0_m2=s0,
        sigma0_stderr_m2=s0_sd,
        t_ep_s=float(t_ep),
        t_ep_stderr_s=t_sd,
        t_ep_offset_s=float(t_ep - st.t_ep),
        n_residuals=n,
        n_eff=n / tau,
        rms_residual_g=float(np.sqrt(np.mean(r * r))),
        fit_t_ep=fit_t_ep,
        fit_sigma0=fit_sigma0,
        nfev=int(res.nfev),
        line_frequency_hz=float(f_line),
    )


def _free_parameters(
    st: Stages, cfg: Configuration, k0: float, fit_t_ep: bool, fit_sigma0: bool
) -> tuple[list[str], list[float], list[float], list[float]]:
    """The fitted parameters with their start values and bounds.

    Returns ``(names, x0, lo, hi)``: ``log_k`` (start log ``k0``, unbounded), then ``t_ep`` [s]
    (the detected one +/- T_EP_RANGE_S) and ``log_sigma0`` (Sigma0 / 4 to
    min(4 Sigma0, 0.9 Sigma_f)) when fitted; the start values are moved inside the bounds.
    """
    names = ["log_k"] + (["t_ep"] if fit_t_ep else []) + (["log_sigma0"] if fit_sigma0 else [])
    x0 = (
        [math.log(k0)]
        + ([st.t_ep] if fit_t_ep else [])
        + ([math.log(cfg.sigma0)] if fit_sigma0 else [])
    )
    lo = (
        [-math.inf]
        + ([max(0.0, st.t_ep - T_EP_RANGE_S)] if fit_t_ep else [])
        + ([math.log(cfg.sigma0 / 4)] if fit_sigma0 else [])
    )
    hi = (
        [math.inf]
        + ([st.t_ep + T_EP_RANGE_S] if fit_t_ep else [])
        + ([math.log(min(4 * cfg.sigma0, 0.9 * cfg.sigma_f))] if fit_sigma0 else [])
    )
    x0[1:] = [
        min(max(x, a + 1e-9), b - 1e-9) for x, a, b in zip(x0[1:], lo[1:], hi[1:], strict=True)
    ]
    return names, x0, lo, hi


def _line_frequency(record, st: Stages, line_frequency) -> float:
    if line_frequency is None:
        return math.nan
    if isinstance(line_frequency, str):
        if line_frequency != "auto":
            raise InputError(
                "line_frequency", f"must be auto, none or a frequency, got {line_frequency!r}"
            )
        f = estimate_line_frequency(record.t, record.force, st.trend, st.t_snatch, st.t_end)
        fs = 1.0 / float(np.median(np.diff(record.t)))
        return f if math.isfinite(f) else (LINE_FREQUENCY_DEFAULT_HZ if fs >= 30.0 else math.nan)
    f = float(line_frequency)
    if not (f > 0 and math.isfinite(f)):
        raise InputError("line_frequency", f"must be > 0, got {f!r}")
    return f


def predict_jump(
    record, cfg: Configuration, ref: ReferenceFit, *, source: str = "auto"
) -> JumpComparison:
    """Predict one jump with the reference's K, Sigma0 and its own v0 (Eq. 8 from its t_ep).

    Its t_ep is the detected one plus the reference's offset ``ref.t_ep_offset_s`` (zero when
    t_ep was not fitted on the reference), using the same stage source.
    """
    st = _stages(record, cfg, source)
    t_ep = st.t_ep + (ref.t_ep_offset_s if st.source == ref.comparison.stages.source else 0.0)
    if t_ep < 0.0:
        t_ep = 0.0
    return compare(record, cfg, ref.k, ref.sigma0_m2, t_ep, st)


def _record(path, field: str):
    """Read one riser-load CSV; its errors name ``field`` (``reference``/``predict``)."""
    from chute.io.riser import read_riser_csv

    return read_riser_csv(path, field=field)


def _on_file(field: str, path, run):
    """Run ``run()``; an error of the record (not of an input) names ``field`` and the file."""
    try:
        return run()
    except InputError as exc:
        if exc.field == field or exc.field == "file" or exc.field.startswith("file "):
            raise InputError(field, f"{str(path)!r}: {exc.message}") from None
        raise


def parse_line_frequency(value: Any, field: str = "line_frequency") -> float | str | None:
    """``"auto"``, ``"none"`` (None) or a frequency (a quantity) -> "auto", None or [Hz]."""
    from chute.units import parse_quantity

    if isinstance(value, str) and value.strip().lower() in ("auto", "none"):
        return None if value.strip().lower() == "none" else "auto"
    if value is None:
        return None
    return parse_quantity(value, field, "frequency")


@dataclass(frozen=True)
class FitSettings(JsonRecord):
    """What the riser fit fits and how it reads the record (``chute fit``'s own options).

    Attributes
    ----------
    fit_t_ep : bool  Fit t_ep besides K (default).
    fit_sigma0 : bool  Fit Sigma0 besides K.
    stage_source : str  Start of slider descent: ``"auto"``, ``"peak"`` or ``"switch"``
        (:func:`chute.riser.stages.detect_stages`).
    line_frequency_hz : "auto", float or None  Line natural frequency in the fit [Hz]
        (``"auto"``: the record's spectral peak; None: no line dynamics, rigid lines with the
        whole-opening model; with ``fit_line_frequency``, the start value).
    """

    fit_t_ep: bool = True
    fit_sigma0: bool = False
    stage_source: str = "auto"
    line_frequency_hz: float | str | None = "auto"

    @classmethod
    def parse(
        cls,
        *,
        fit_t_ep: bool = True,
        fit_sigma0: bool = False,
        stage_source: str = "auto",
        line_frequency: Any = "auto",
    ) -> FitSettings:
        """The settings of :func:`chute.api.fit`'s keywords (``line_frequency``: ``"auto"``,
        ``"none"`` or a quantity, :func:`parse_line_frequency`)."""
        return cls(fit_t_ep, fit_sigma0, stage_source, parse_line_frequency(line_frequency))

    def fit_keywords(self) -> dict[str, Any]:
        """The keywords of :func:`fit_reference` and
        :func:`chute.riser.fit_sequence.fit_sequence` that these settings give."""
        return {
            "fit_t_ep": self.fit_t_ep,
            "fit_sigma0": self.fit_sigma0,
            "source": self.stage_source,
            "line_frequency": self.line_frequency_hz,
        }


#: Lets a function taking ``fit_settings`` accept its former keywords ``fit_t_ep``,
#: ``fit_sigma0``, ``stage_source`` and ``line_frequency`` (a quantity, "auto" or "none") for
#: one release (deprecated).
legacy_fit_keywords = legacy_keywords(
    "fit_settings",
    FitSettings,
    {
        "fit_t_ep": "fit_t_ep",
        "fit_sigma0": "fit_sigma0",
        "stage_source": "stage_source",
        "line_frequency": "line_frequency_hz",
    },
    read={"line_frequency": parse_line_frequency},
)


@legacy_fit_keywords
def fit_jumps(
    reference,
    predict=(),
    *,
    scenario: dict[str, Any],
    payload_mass: Any = None,
    k: Any = None,
    fit_settings: FitSettings | None = None,
) -> RiserFit:
    """IPM model: fit K on the reference jump's record, predict the others (``chute fit``).

    Parameters
    ----------
    reference : path  The reference jump (riser-load CSV).
    predict : sequence of path  Other jumps of the configuration.
    scenario : dict  Keywords of :func:`chute.scenario.resolve_inputs` (quantities with units;
        ``v_ff`` needed, ``t_ep`` refused: it is measured).
    payload_mass : quantity, optional  Mass on the risers m_p (default the total mass).
    k : number, optional  Start value of K (default that of :func:`fit_reference`).
    fit_settings : FitSettings, optional  What is fitted besides K, the stage source and the
        line frequency (default :class:`FitSettings`; its former keywords ``fit_t_ep``,
        ``fit_sigma0``, ``stage_source`` and ``line_frequency`` still work, deprecated).
    """
    fs = FitSettings() if fit_settings is None else fit_settings
    from chute.riser.fit_model import Configuration
    from chute.scenario import resolve_inputs
    from chute.units import parse_dimensionless, parse_mass

    if scenario.get("t_ep") is not None:
        raise InputError("t_ep", "is not an input of fit: t_ep is measured on the record")
    if k is not None:
        scenario = dict(scenario, k=k)
    inp = resolve_inputs(**scenario)
    if inp.v_ff is None:
        raise InputError("v_ff", "fit needs the free-fall speed v_ff for Eq. 8")
    cfg = Configuration.from_inputs(
        inp, parse_mass(payload_mass, "payload_mass") if payload_mass else None
    )
    start: dict[str, Any] = {"k0": parse_dimensionless(k, "k_start")} if k is not None else {}
    ref = _on_file(
        "reference",
        reference,
        lambda: fit_reference(
            _record(reference, "reference"),
            cfg,
            **fs.fit_keywords(),
            **start,
        ),
    )
    preds = [
        _on_file(
            "predict",
            path,
            lambda path=path: predict_jump(
                _record(path, "predict"), cfg, ref, source=fs.stage_source
            ),
        )
        for path in predict
    ]
    return RiserFit(ref, tuple(preds), tuple(inp.warnings))


@legacy_fit_keywords
def fit_whole_opening(
    reference,
    *,
    scenario: dict[str, Any],
    sequence: dict[str, Any],
    fit_settings: FitSettings | None = None,
    fit_line_frequency: bool = False,
    fit_fill_time: bool = False,
) -> SequenceFitResult:
    """The whole-opening model fitted to a riser-load record (``chute fit --model sequence``).

    ``scenario`` and ``sequence``: keywords of :func:`chute.opening_scenario.resolve_opening`
    (the line frequency apart: ``fit_settings.line_frequency_hz``, None for rigid lines, the
    start value when ``fit_line_frequency``). The other inputs as :func:`fit_jumps` (and its
    deprecated keywords) and :func:`chute.riser.fit_sequence.fit_sequence`.
    """
    fs = FitSettings() if fit_settings is None else fit_settings
    from chute.opening_scenario import resolve_opening
    from chute.riser.fit_sequence import fit_sequence

    kw = {**scenario, **sequence}
    if fs.line_frequency_hz is None:
        kw["rigid_lines"] = True
    _, base, _, _ = resolve_opening(**kw)
    fit = _on_file(
        "reference",
        reference,
        lambda: fit_sequence(
            _record(reference, "reference"),
            base,
            **fs.fit_keywords(),
            fit_line_frequency=fit_line_frequency,
            fit_fill_time=fit_fill_time,
        ),
    )
    return SequenceFitResult(fit)
