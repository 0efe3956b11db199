"""Result types of the riser-load fit and their JSON: JumpComparison and ReferenceFit.

Each ``to_dict`` builds the keys of the ``chute fit --json`` output in one place.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from chute.core.records import frozen_record, json_fields
from chute.core.results import Result, axes_list, one_axes
from chute.core.solve import IPMSolution
from chute.riser.match import MatchMetrics
from chute.riser.stages import Stages


@frozen_record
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
    t: np.ndarray
    a_g_data: np.ndarray
    a_g_trend: np.ndarray
    a_g_model: np.ndarray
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
            "t_f_s_model": self.solution.t_f_s,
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
        return {
            **self.comparison.to_dict(),
            **json_fields(
                self, "k", "k_stderr", "k_stderr_naive", "sigma0_m2", "sigma0_stderr_m2",
                "t_ep_stderr_s", "t_ep_offset_s", "n_residuals", "n_eff", "rms_residual_g",
                "fit_t_ep", "fit_sigma0", "line_frequency_hz",
            ),
        }  # fmt: skip


def _scalars(d: dict) -> dict:
    """The scalar entries of a JSON object (the columns of a per-jump row)."""
    return {k: v for k, v in d.items() if not isinstance(v, dict | list | tuple)}


@dataclass(frozen=True)
class RiserFit(Result):
    """``chute fit`` with the IPM model: K fitted on the reference, the other jumps predicted.

    Attributes
    ----------
    reference : ReferenceFit  The fit on the reference jump.
    predictions : tuple of JumpComparison  The other jumps, predicted with its K and Sigma0.
    warnings : tuple of str  The scenario's envelope warnings.
    """

    reference: ReferenceFit
    predictions: tuple[JumpComparison, ...] = ()
    warnings: tuple[str, ...] = ()

    @property
    def comparisons(self) -> list[JumpComparison]:
        """Every jump, the reference first."""
        return [self.reference.comparison, *self.predictions]

    @property
    def notes(self) -> list[str]:
        """The records' interpolated samples, in words (one note a record that had any)."""
        return [c.interpolated_text for c in self.comparisons if c.interpolated_text]

    def to_dict(self) -> dict:
        """The ``chute fit --json`` object: ``{"reference", "predictions", "warnings"}``."""
        return {
            "reference": self.reference.to_dict(),
            "predictions": [c.to_dict() for c in self.predictions],
            "warnings": list(self.warnings) + self.notes,
        }

    def to_frame(self):
        """One row a jump (the reference first, ``role`` column), the scalar JSON keys."""
        import pandas as pd

        rows = [dict(role="reference", **_scalars(self.reference.to_dict()))]
        rows += [dict(role="prediction", **_scalars(c.to_dict())) for c in self.predictions]
        return pd.DataFrame(rows)

    SAVE_DPI: ClassVar[int] = 110

    def plot(self, ax=None):
        """Model vs measured deceleration (:func:`chute.plotting.jump.plot_jump`).

        ``ax``: one Axes (the reference jump, the main panel), or a sequence of up to one Axes
        a jump (reference first); None: a new Figure with one panel a jump, which is returned.
        Anything else: ``InputError("ax", ...)``.
        """
        from chute.plotting.jump import jump_figure, plot_jump

        if ax is None:
            return jump_figure(self.comparisons)
        axes = axes_list(ax, len(self.comparisons), "the reference jump", "one a jump")
        if len(axes) == 1 and not isinstance(ax, list | tuple):
            return plot_jump(self.reference.comparison, axes[0])
        return [plot_jump(c, a) for c, a in zip(self.comparisons, axes, strict=False)]

    def figure(self):
        """The figure of :meth:`save` and ``chute fit --plot``: one panel a jump."""
        from chute.plotting.jump import jump_figure

        return jump_figure(self.comparisons)


@dataclass(frozen=True)
class SequenceFitResult(Result):
    """``chute fit --model sequence``: the whole-opening model fitted to the reference record.

    Attributes
    ----------
    fit : chute.riser.fit_sequence.SequenceFit  The fit.
    """

    fit: object

    def to_dict(self) -> dict:
        """The ``chute fit --model sequence --json`` object (no predictions)."""
        return {"reference": self.fit.to_dict(), "predictions": []}

    def to_frame(self):
        """One row: the fit's scalar JSON keys."""
        import pandas as pd

        return pd.DataFrame([_scalars(self.fit.to_dict())])

    def plot(self, ax=None):
        """Measured and fitted riser force (:func:`chute.plotting.opening.plot_sequence_fit`)
        on ``ax`` (one Axes; new if None); returns the Axes."""
        from chute.plotting.opening import plot_sequence_fit

        return plot_sequence_fit(self.fit, one_axes(ax, figsize=(8.0, 4.5)))

    def figure(self):
        """The figure of :meth:`save` and ``chute fit --model sequence --plot``, titled."""
        from chute.plotting.opening import sequence_fit_figure

        return sequence_fit_figure(self.fit)
