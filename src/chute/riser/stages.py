"""Stage detection on a riser-load record: snatch peak, slider descent, t_ep, end of inflation.

Riser force to payload deceleration (positive = slowing, in the sign convention of Eq. 1)::

    m_p dv/dt = m_p g - F        =>        a = F / m_p - g,     a_g = a / G0

with ``m_p`` the mass hanging on the risers (jumper and harness/container) and ``g = W/m``. The
default ``m_p`` is the total mass ``m = W/g``: the canopy mass is neglected, and then ``a`` is the
IPM's ``a = (rho Sigma v^2/2 - W)/m`` exactly in the quasi-static limit.

Rules (see ``docs/riser_loads.md``):

- Smoothing: the "trend" is a zero-phase 2nd-order Butterworth low-pass at ``cutoff`` (2.5 Hz,
  below the 4-8 Hz line oscillation), applied forward and backward; the "light" trace is the same
  at 30 Hz (noise only). A filter whose cutoff is above 0.4 x the Nyquist rate is skipped (10 Hz
  records are used raw).
- Onset: first sample where the light trace exceeds 10 % of the trend's maximum.
- Slider-descent peak: among the trend's peaks after the onset, the most prominent one of those
  at least 80 % as tall as the tallest ("the tallest and most prominent peak").
- Snatch peak: the first peak of the light trace after the onset with a prominence of at least
  5 % of the trend maximum (and 5 noise sigmas), before the slider-descent peak.
- Start of slider descent ("beginning" of that peak): the last local minimum of the trend
  between the snatch peak and the slider-descent peak (the global minimum there if none). With a
  hand-switch channel and ``source="auto"`` or ``"switch"`` its first rising edge after the
  snatch is used instead (``source="peak"`` ignores the switch).
- t_ep = start of slider descent - snatch peak time.
- End of inflation (data): first time after the slider-descent peak at which the trend
  deceleration falls below ``end_fraction`` (0.4) of its peak value, or the end of the record.
"""

from __future__ import annotations

import math

import numpy as np

from chute.core.constants import G0
from chute.core.records import frozen_record
from chute.errors import InputError
from chute.signal import lowpass, noise_sigma

TREND_CUTOFF_HZ = 2.5
LIGHT_CUTOFF_HZ = 30.0
ONSET_FRACTION = 0.1
SNATCH_PROMINENCE = 0.05
PEAK_HEIGHT_FRACTION = 0.8
END_FRACTION = 0.4


class RiserMasses:
    """Masses of a configuration with ``weight`` [N], ``mass`` [kg] or None and ``payload_mass``
    [kg] or None (a mixin for the frozen dataclasses of the synthetic jump and the fit)."""

    @classmethod
    def from_inputs(cls, inputs, payload_mass: float | None = None, **more):
        """The record of a resolved scenario (:class:`chute.scenario.ResolvedInputs`): W, rho,
        v_ff, Sigma0, Sigma_f and the mass from it, ``payload_mass`` [kg] and ``more`` as given."""
        fixed = inputs.values("weight", "density", "v_ff", "sigma0", "sigma_f", "mass")
        return cls(**fixed, payload_mass=payload_mass, **more)

    @property
    def total_mass(self) -> float:
        """Total mass m [kg]: ``mass`` if given, else W / G0."""
        return self.weight / G0 if self.mass is None else float(self.mass)

    @property
    def m_p(self) -> float:
        """Payload mass on the risers [kg]: ``payload_mass`` if given, else the total mass."""
        return self.total_mass if self.payload_mass is None else float(self.payload_mass)

    @property
    def g(self) -> float:
        """W / m [m/s^2]."""
        return self.weight / self.total_mass

    def check_payload_mass(self) -> None:
        """InputError unless ``payload_mass`` is None or in (0, total mass]."""
        if self.payload_mass is None:
            return
        pm, total = float(self.payload_mass), self.total_mass
        if not (math.isfinite(pm) and 0.0 < pm <= total):
            raise InputError(
                "payload_mass",
                f"must be > 0 kg and at most the total mass {total:.6g} kg, got {pm:.6g} kg",
            )


def force_to_deceleration(force, payload_mass: float, g: float = G0):
    """Payload deceleration from the total riser force, ``a = F / m_p - g`` [m/s^2].

    Parameters
    ----------
    force : float or array  Total riser force [N].
    payload_mass : float  Mass hanging on the risers m_p [kg].
    g : float  Acceleration of gravity W/m [m/s^2].
    """
    return np.asarray(force, dtype=float) / payload_mass - g


#: longest early pressurization and opening accepted [s]: the paper's t_ep are ~1 s (up to the
#: Stiletto's 20-30 % speed loss), FlySight-measured ones ~2 s; ten times that is a wrong unit
MAX_T_EP_S = 20.0
MAX_OPENING_S = 60.0


#: smallest peak deceleration of an opening [g]: the paper's slider-descent peaks are 3-6 g, real
#: FlySight openings 2-5 g; a record whose largest force never clearly exceeds the weight holds none
MIN_PEAK_G = 0.5


def _check_deceleration(peak_g: float, field_name: str) -> None:
    """Refuse a record whose largest trend force decelerates the payload by less than
    :data:`MIN_PEAK_G` (noise, a wrong column, or a record without the opening)."""
    if not peak_g >= MIN_PEAK_G:
        raise InputError(
            field_name,
            f"no opening: the largest deceleration in the record is {peak_g:.3g} g (an opening "
            f"peaks above {MIN_PEAK_G:g} g, the paper's at 3-6 g): check the force columns and "
            "their units, and that the record holds the opening",
        )


def _check_durations(t_ep: float, t_open: float, field_name: str) -> None:
    """Refuse stage durations no opening has (a time column in the wrong unit, not a jump)."""
    if t_ep > MAX_T_EP_S or t_open > MAX_OPENING_S:
        raise InputError(
            field_name,
            f"the detected early pressurization lasts {t_ep:.4g} s and the opening {t_open:.4g} s; "
            f"openings take seconds (t_ep at most {MAX_T_EP_S:g} s, the opening at most "
            f"{MAX_OPENING_S:g} s): check the time unit",
        )


@frozen_record
class Stages:
    """Detected stages of one record (times in the file's time base) [s].

    Attributes
    ----------
    t_onset : float  First rise of the force [s].
    t_snatch : float  Snatch peak [s].
    t_sd_start : float  Start of slider descent [s] (from ``source``).
    t_sd_peak : float  Peak of the trend in slider descent [s].
    t_end : float  End of inflation on the data [s].
    t_ep : float  t_sd_start - t_snatch [s].
    source : str  ``"peak"`` or ``"switch"``: what fixed t_sd_start.
    t_sd_start_peak : float  Start of slider descent from the peak rule [s].
    t_switch : float or None  First switch-on after the snatch [s].
    snatch_force : float  Light-trace force at the snatch peak [N].
    peak_force : float  Trend force at the slider-descent peak [N].
    noise : float  Estimated sensor noise [N].
    cutoff_hz : float  Trend cutoff used (nan if not filtered) [Hz].
    trend : ndarray  Low-passed force [N].
    light : ndarray  Noise-filtered force [N].
    """

    t_onset: float
    t_snatch: float
    t_sd_start: float
    t_sd_peak: float
    t_end: float
    t_ep: float
    source: str
    t_sd_start_peak: float
    t_switch: float | None
    snatch_force: float
    peak_force: float
    noise: float
    cutoff_hz: float
    trend: np.ndarray
    light: np.ndarray


def detect_stages(
    t: np.ndarray,
    force: np.ndarray,
    switch: np.ndarray | None = None,
    *,
    source: str = "auto",
    cutoff: float = TREND_CUTOFF_HZ,
    end_fraction: float = END_FRACTION,
    payload_mass: float | None = None,
    g: float = G0,
    field_name: str = "file",
) -> Stages:
    """Detect the opening stages on a riser-force record (rules in the module docstring).

    Parameters
    ----------
    t : ndarray  Sample times [s], strictly increasing.
    force : ndarray  Total riser force [N].
    switch : ndarray of bool, optional  Hand-switch channel.
    source : str  ``"auto"`` (switch if present, else peak), ``"peak"`` or ``"switch"``.
    cutoff : float  Trend low-pass cutoff [Hz].
    end_fraction : float  End of inflation: trend deceleration below this fraction of its peak [-].
    payload_mass : float, optional  m_p [kg] for the end-of-inflation rule; default: the rule is
        applied to the force above the weight m_p g with m_p estimated from the late record.
    g : float  Acceleration of gravity [m/s^2].

    Raises
    ------
    InputError  No opening (no rise, no snatch or no slider-descent peak), bad ``source``.
    """
    from scipy.signal import find_peaks

    if source not in ("auto", "peak", "switch"):
        raise InputError("stage_source", f"must be auto, peak or switch, got {source!r}")
    t = np.asarray(t, dtype=float)
    force = np.asarray(force, dtype=float)
    fs = 1.0 / float(np.median(np.diff(t)))
    trend = lowpass(t, force, cutoff)
    filtered = cutoff < 0.2 * fs
    light = lowpass(t, force, LIGHT_CUTOFF_HZ)
    sigma = noise_sigma(force)
    f_max = float(trend.max())
    if not (f_max > 10.0 * sigma and f_max > 0):
        raise InputError(field_name, "no opening found: the force never rises above the noise")
    onset_idx = np.flatnonzero(light > ONSET_FRACTION * f_max)
    if onset_idx.size == 0:
        raise InputError(field_name, "no opening found: the force never rises")
    i_on = int(onset_idx[0])
    # slider-descent peak on the trend
    pk, props = find_peaks(trend[i_on:], prominence=SNATCH_PROMINENCE * f_max)
    if pk.size == 0:
        raise InputError(field_name, "no opening found: no prominent slider-descent peak")
    pk = pk + i_on
    tall = trend[pk] >= PEAK_HEIGHT_FRACTION * trend[pk].max()
    cand = pk[tall]
    i_pk = int(cand[np.argmax(props["prominences"][tall])])
    # snatch: first prominent light peak after the onset, before the slider-descent peak
    prom = max(SNATCH_PROMINENCE * f_max, 5.0 * sigma)
    sp, _ = find_peaks(light[:i_pk], prominence=prom)
    sp = sp[sp >= i_on]
    if sp.size:
        i_sn = int(sp[0])
    else:  # no separate snatch peak resolved (low sample rate): the first sample of the rise
        i_sn = i_on
    if i_pk - i_sn < 3:
        raise InputError(field_name, "no opening found: the snatch and main peaks coincide")
    # beginning of the slider-descent peak: last local minimum of the trend before it
    seg = trend[i_sn : i_pk + 1]
    mins, _ = find_peaks(-seg)
    i_start = int(i_sn + (mins[-1] if mins.size else np.argmin(seg)))
    t_start_peak = float(t[i_start])
    t_switch = None
    if switch is not None:
        on = np.flatnonzero(np.asarray(switch, bool)[i_sn:])
        t_switch = float(t[i_sn + on[0]]) if on.size else None
    if source == "switch" and t_switch is None:
        raise InputError("stage_source", "switch asked for but the record has no switch-on")
    use_switch = t_switch is not None and source in ("auto", "switch")
    t_start = t_switch if use_switch else t_start_peak
    # end of inflation
    if payload_mass is None:
        w_est = float(np.median(trend[-max(3, trend.size // 20) :]))
        base = min(w_est, float(trend[i_pk:].min()))
        decel = trend - base
    else:
        decel = trend / payload_mass - g
        _check_deceleration(float(decel[i_pk]) / g, field_name)
    below = np.flatnonzero(decel[i_pk:] < end_fraction * decel[i_pk])
    t_end = float(t[i_pk + below[0]]) if below.size else float(t[-1])
    _check_durations(t_start - t[i_sn], t_end - t[i_sn], field_name)
    return Stages(
        t_onset=float(t[i_on]),
        t_snatch=float(t[i_sn]),
        t_sd_start=float(t_start),
        t_sd_peak=float(t[i_pk]),
        t_end=t_end,
        t_ep=float(t_start - t[i_sn]),
        source="switch" if use_switch else "peak",
        t_sd_start_peak=t_start_peak,
        t_switch=t_switch,
        snatch_force=float(light[i_sn]),
        peak_force=float(trend[i_pk]),
        noise=sigma,
        cutoff_hz=cutoff if filtered else math.nan,
        trend=trend,
        light=light,
    )
