"""Measured openings (riser-load records, FlySight logs) on the models' time axis, with their
human-factors metrics, for ``chute compare`` (``riser=`` / ``flysight=`` of :func:`chute.api.compare`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from chute.core.constants import G0
from chute.core.records import json_fields
from chute.errors import InputError
from chute.methods.human import HumanMetrics, HumanSettings, human_metrics, legacy_human_keywords
from chute.scenario import ResolvedInputs


@dataclass(frozen=True)
class MeasuredOpening:
    """A measured opening on the models' time axis (zero at the start of slider descent).

    Attributes
    ----------
    source : str  "riser" or "flysight", and the file.
    t : ndarray  Time since the detected start of slider descent [s].
    a_g : ndarray  Measured deceleration [g].
    a_max_g : float  Peak of the measured deceleration in the opening window [g].
    t_max_s : float  Its time [s].
    opening_time_s : float  Line stretch to the end of the opening on the data [s].
    force_n : float  m (a_max + g) [N].
    human : HumanMetrics  Human-factors metrics of the measured history.
    notes : tuple of str  How the record was read.
    """

    source: str
    t: np.ndarray = field(repr=False)
    a_g: np.ndarray = field(repr=False)
    a_max_g: float
    t_max_s: float
    opening_time_s: float
    force_n: float
    human: HumanMetrics
    notes: tuple[str, ...] = ()
    #: What ``a_max_g`` is (FlySight: the jump's opening g - 1 g, on its basis).
    a_max_g_basis: str = "largest measured deceleration in the opening window"
    #: FlySight: the jump's one opening g [g] (docs/flysight.md) and its basis; None for risers.
    opening_g: float | None = None
    opening_g_basis: str | None = None
    #: FlySight: the largest measured deceleration over the whole opening, the line-stretch
    #: spike included [g] (what ``a_max_g`` was before the opening g).
    a_max_g_incl_spike: float | None = None

    def to_dict(self) -> dict:
        """JSON-ready."""
        return {
            **json_fields(self, "source", "a_max_g", "t_max_s", "opening_time_s", "force_n"),
            "human": self.human.to_dict(),
            "human_details": self.human.details_dict(),
            **json_fields(self, "notes", "a_max_g_basis", "opening_g", "opening_g_basis"),
            "a_max_g_incl_line_stretch_spike": self.a_max_g_incl_spike,
        }


@legacy_human_keywords
def riser_opening(
    path: str,
    inputs: ResolvedInputs,
    *,
    payload_mass: float | None = None,
    human_settings: HumanSettings | None = None,
) -> MeasuredOpening:
    """A riser-load record (:func:`chute.io.riser.read_riser_csv`) as a measured opening.

    Stages by :func:`chute.riser.stages.detect_stages` (as ``chute fit``); a = F/m_p - g;
    time zero at the detected start of slider descent; the opening runs from the snatch peak
    (taken as line stretch, as in chute.core.two_stage) to the detected end of inflation; the
    speed for the altitude loss is v_ff minus the integrated deceleration (vertical descent).
    ``human_settings``: the onset filter and the user's limits (its former keywords still
    work, deprecated).
    """
    from chute.io.riser import read_riser_csv
    from chute.riser.fit_model import Configuration
    from chute.riser.stages import detect_stages, force_to_deceleration

    p = inputs.params
    if inputs.v_ff is None:
        raise InputError("v_ff", "a riser record needs the free-fall speed v_ff (altitude loss)")
    cfg = Configuration.from_inputs(inputs, payload_mass)
    rec = read_riser_csv(path, field="riser")
    st = detect_stages(
        rec.t, rec.force, rec.switch, payload_mass=cfg.m_p, g=cfg.g, field_name="riser"
    )
    a = force_to_deceleration(rec.force, cfg.m_p, cfg.g)
    sel = (rec.t >= st.t_onset) & (rec.t <= st.t_end)
    t, aw = rec.t[sel], a[sel]
    from scipy.integrate import cumulative_trapezoid

    i_s = int(np.searchsorted(t, st.t_snatch))
    dv = cumulative_trapezoid(aw, t, initial=0.0)
    v = inputs.v_ff - (dv - dv[i_s])
    h = human_metrics(
        t,
        aw,
        v=v,
        t_line_stretch=st.t_snatch,
        t_open=st.t_end,
        human_settings=human_settings,
        notes=(
            "riser loads: a = F/m_p - g; line stretch = snatch peak; end = "
            "detected end of inflation; v = v_ff - integral of a",
        ),
    )
    i_pk = int(np.argmax(aw))
    return MeasuredOpening(
        f"riser {path}",
        t - st.t_sd_start,
        aw / G0,
        float(aw[i_pk] / G0),
        float(t[i_pk] - st.t_sd_start),
        float(st.t_end - st.t_snatch),
        float(m_force(p.total_mass, aw[i_pk], p.g)),
        h,
        (
            f"stages from {st.source}: snatch {st.t_snatch:.3f} s, slider descent {st.t_sd_start:.3f} s,"
            f" end {st.t_end:.3f} s (file time)",
        ),
    )


def m_force(mass: float, a: float, g: float) -> float:
    """Drag force m (a + g) for deceleration a [N]."""
    return mass * (a + g)


@legacy_human_keywords
def flysight_opening(
    path: str,
    inputs: ResolvedInputs,
    *,
    sensor: str | Path | None = None,
    human_settings: HumanSettings | None = None,
) -> MeasuredOpening:
    """A FlySight log as a measured opening: the one adapter onto chute's FlySight analysis
    (:func:`chute.flysight.fit.analyse_jump`; re-point here when that API changes).

    The measured deceleration is the IMU's |f| - 1 g when a SENSOR.CSV is given, else minus the
    smoothed derivative of the GNSS speed; time zero at the fitted start of slider descent
    (t_ls + t_ep); opening from the fitted line stretch t_ls to the detected onset of glide;
    altitude loss from hMSL. The measured peak ``a_max_g`` (and its ``t_max_s``) is the jump's
    one opening g minus 1 g, on its basis (:func:`chute.flysight.jump.opening_g`: the IMU |f|'s
    0.25 s moving-mean peak after the line-stretch spike, or the GNSS |dV/dt - g| peak without
    an IMU); the
    largest deceleration including the spike is kept as ``a_max_g_incl_line_stretch_spike``.
    ``human_settings`` as :func:`riser_opening`.
    """
    from chute.flysight.fit import FixedInputs
    from chute.flysight.jump import analyse_jump
    from chute.flysight.report import jump_human, measured_deceleration
    from chute.io.flysight import read_sensor, read_track

    p = inputs.params
    track = read_track(path, "flysight")
    imu = read_sensor(sensor, 0.0, "sensor") if sensor else None
    fixed = FixedInputs(p.weight, p.density, p.sigma0, p.sigma_f, p.mass)
    j = analyse_jump(track, fixed, imu, compare_models="none")
    op, fit = j.opening, j.fit
    t_sd = fit.t_ls + fit.t_ep
    t, a, _ = measured_deceleration(j)
    h = jump_human(j, human_settings=human_settings)
    i_pk = int(np.argmax(a))
    og = j.opening_g
    basis = {
        "imu_lowpass_0.25s": "IMU |f| 0.25 s moving-mean peak (after the line-stretch spike)",
        "imu_raw_main_peak": "raw IMU main peak (after the line-stretch spike)",
        "gnss_specific_force": "GNSS |dV/dt - g| peak",
    }.get(og.basis, og.basis)
    a_pk = (og.g - 1.0) * G0
    return MeasuredOpening(
        f"flysight {path}",
        t - t_sd,
        a / G0,
        float(og.g - 1.0),
        float(og.utc_s - t_sd),
        float(op.t_end - fit.t_ls),
        m_force(p.total_mass, float(a_pk), p.g),
        h,
        (f"fitted t_ep {fit.t_ep:.3f} s, K {fit.k:.4g}, v_ff {fit.v_ff:.2f} m/s",
         f"measured peak = opening g {og.g:.3f} g - 1 g ({basis}); the largest deceleration "
         f"including the line-stretch spike is {a[i_pk] / G0:.3f} g"),
        f"opening g - 1 g ({basis})",
        float(og.g),
        og.basis,
        float(a[i_pk] / G0),
    )  # fmt: skip


def _with_altitude(h: HumanMetrics, loss: float) -> HumanMetrics:
    from dataclasses import replace

    return replace(h, altitude_loss_m=loss)
