"""Result types of the riser-load fit and their JSON: JumpComparison and ReferenceFit.

Each ``to_dict`` builds the keys of the ``chute fit --json`` output in one place.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from chute.core.solve import IPMSolution
from chute.riser.match import MatchMetrics
from chute.riser.stages import Stages


@dataclass(frozen=True)
class JumpComparison:
    """Model vs data on one jump. Times in the file's time base unless stated.

    Attributes
    ----------
    file : str  Record name.
    t_ep_s : float  Early-pressurization time used by the model [s].
    t_ep_detected_s : float  t_ep from stage detection [s].
    v0_m_s : float  v0 from Eq. 8 with t_ep_s [m/s].
    k : float  K used [-].
    sigma0_m2 : float  Sigma0 used [m^2].
    t_snatch_s, t_sd_start_s : float  Snatch peak and model start of slider descent [s].
    window : tuple  Compared time span (start, end) [s].
    metrics : MatchMetrics  a_max, t_max, curve agreement, good_match.
    solution : IPMSolution  The model's slider-descent solve.
    stages : Stages  What detection found.
    t, a_g_data, a_g_trend, a_g_model : ndarray  Series for plots [s], [g].
    """

    file: str
    t_ep_s: float
    t_ep_detected_s: float
    v0_m_s: float
    k: float
    sigma0_m2: float
    t_snatch_s: float
    t_sd_start_s: float
    window: tuple[float, float]
    metrics: MatchMetrics
    solution: IPMSolution = field(repr=False)
    stages: Stages = field(repr=False)
    t: np.ndarray = field(repr=False)
    a_g_data: np.ndarray = field(repr=False)
    a_g_trend: np.ndarray = field(repr=False)
    a_g_model: np.ndarray = field(repr=False)
    interpolated: tuple = ()

    @property
    def interpolated_text(self) -> str | None:
        """The missing or non-finite samples that were interpolated, in words (None if none)."""
        if not self.interpolated:
            return None
        where = ", ".join(f"{c} at t = {t:.6g} s" for c, t in self.interpolated[:5])
        more = f" and {len(self.interpolated) - 5} more" if len(self.interpolated) > 5 else ""
        return (
            f"{self.file}: {len(self.interpolated)} missing or non-finite force samples "
            f"interpolated ({where}{more})"
        )

    def to_dict(self) -> dict:
        """JSON-ready summary (keys of the ``chute fit --json`` output)."""
        m = self.metrics
        return {
            "file": self.file,
            "interpolated_samples": {
                "count": len(self.interpolated),
                "where": [{"column": c, "t_s": t} for c, t in self.interpolated[:1000]],
            },
            "t_ep_s": self.t_ep_s,
            "t_ep_detected_s": self.t_ep_detected_s,
            "v0_m_s": self.v0_m_s,
            "a_max_g_measured": m.a_max_g_measured,
            "a_max_g_model": m.a_max_g_model,
            "t_max_s_measured": m.t_max_s_measured,
            "t_max_s_model": m.t_max_s_model,
            "nrmse": m.nrmse,
            "envelope_fraction": m.envelope_fraction,
            "good_match": m.good_match,
            "match_notes": list(m.notes),
            "t_snatch_s": self.t_snatch_s,
            "t_sd_start_s": self.t_sd_start_s,
            "t_f_s_model": self.solution.t_f,
            "t_end_s_measured": self.stages.t_end - self.t_sd_start_s,
            "stage_source": self.stages.source,
        }


@dataclass(frozen=True)
class ReferenceFit:
    """Result of the fit on the reference jump.

    Attributes
    ----------
    comparison : JumpComparison  The reference jump with the fitted model.
    k, k_stderr, k_stderr_naive : float  Fitted K and its standard errors (autocorrelation
        corrected, and naive) [-].
    sigma0_m2, sigma0_stderr_m2 : float  Sigma0 used and its standard error (nan if not fitted)
        [m^2].
    t_ep_s, t_ep_stderr_s : float  t_ep used and its standard error (nan if not fitted) [s].
    t_ep_offset_s : float  Fitted minus detected t_ep, applied to predictions [s].
    n_residuals : int  Samples in the fit window.
    n_eff : float  Effective number of independent residuals.
    rms_residual_g : float  Rms of the raw residuals [g].
    fit_t_ep, fit_sigma0 : bool  What was fitted besides K.
    nfev : int  Model evaluations.
    line_frequency_hz : float  Line natural frequency used in the fit (nan: none) [Hz].
    """

    comparison: JumpComparison
    k: float
    k_stderr: float
    k_stderr_naive: float
    sigma0_m2: float
    sigma0_stderr_m2: float
    t_ep_s: float
    t_ep_stderr_s: float
    t_ep_offset_s: float
    n_residuals: int
    n_eff: float
    rms_residual_g: float
    fit_t_ep: bool
    fit_sigma0: bool
    nfev: int
    line_frequency_hz: float = math.nan

    def to_dict(self) -> dict:
        """JSON-ready summary: the comparison keys plus k, k_stderr, ..."""
        d = self.comparison.to_dict()
        d.update(
            {
                "k": self.k,
                "k_stderr": self.k_stderr,
                "k_stderr_naive": self.k_stderr_naive,
                "sigma0_m2": self.sigma0_m2,
                "sigma0_stderr_m2": self.sigma0_stderr_m2,
                "t_ep_stderr_s": self.t_ep_stderr_s,
                "t_ep_offset_s": self.t_ep_offset_s,
                "n_residuals": self.n_residuals,
                "n_eff": self.n_eff,
                "rms_residual_g": self.rms_residual_g,
                "fit_t_ep": self.fit_t_ep,
                "fit_sigma0": self.fit_sigma0,
                "line_frequency_hz": self.line_frequency_hz,
            }
        )
        return d
