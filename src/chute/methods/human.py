"""What an opening does to the jumper: human-factors metrics of a deceleration history.

One function, :func:`human_metrics`, for any history a(t) (a model solve, a riser-load record, a
FlySight log): the deceleration is taken to act **along the spine** (the jumper upright under the
canopy at opening, an assumption), ``a`` being the deceleration with gravity removed
(``a = F/m - g``: zero in steady flight), as everywhere in chute.

Metrics
-------
- **peak g** and the **time above 3 g and above 5 g** (linear interpolation between samples).
- **onset rate** [g/s]: the largest da/dt, on the raw samples (first differences) and on a
  filtered signal: the history resampled uniformly at its median step and low-passed by a
  zero-phase 2nd-order Butterworth at ``onset_filter_hz`` (default 3 Hz, run forward and back:
  4th-order magnitude response; :func:`chute.signal.lowpass`), then differentiated by
  central differences. Why 3 Hz: on the reference deployment it keeps the IPM's own onset within
  4 % (13.6 vs 14.2 g/s raw) while attenuating the 4-8 Hz line/riser oscillation of a riser
  record by 0.24-0.01 in power (on a synthetic riser record of the same jump: 18.6 g/s filtered
  vs 154 g/s raw; at 5 Hz 33.7 g/s). The raw value is reported beside it.
- **Dynamic Response Index (DRI)** of the lumbar-spine single-degree-of-freedom model:
  ``d^2 delta/dt^2 + 2 zeta omega_n d delta/dt + omega_n^2 delta = a(t)``, omega_n = 52.9 rad/s,
  zeta = 0.224, ``DRI = omega_n^2 delta_max / g``. Source: Stech and Payne, "Dynamic models of
  the human body", AMRL-TR-66-157 (1969), adopted in MIL-S-9479 (ejection seats) and in
  Brinkley and Shaffer's AGARD work on the DRI; parameters as restated in the public secondary
  sources found in this session (omega_n = 52.90 rad/s, zeta = 0.224, g = 9.806 m/s^2 there;
  chute uses the standard 9.80665). The ODE is integrated exactly for a piecewise-linear input
  (first-order hold, matrix exponential per step). The spine starts in static equilibrium with
  the first sample (``delta(0) = a(0)/omega_n^2``): a history that starts at a = 0 starts at rest;
  a model history that starts loaded (the IPM's constant-Sigma0 early pressurization steps the
  load at line stretch, an idealization of snatch and bag strip it does not model) is treated as
  loaded quasi-statically.
- **opening time** and **altitude lost** from line stretch to the instant the drag area reaches
  ``fill_fraction`` of its final value (or an explicit end time), vertical descent assumed.

Certification-style limits are the user's (:class:`HumanSettings`: ``limit_opening_time_s``,
``limit_altitude_loss_m``). The formula of the current technical standard (FAA TSO-C23f,
functional tests) could **not** be confirmed from its own text in this session and is not
implemented. A secondary source (a
dropzone.com forum post, "300 ft openings", quoting TSO-C23f) gives, for a maximum operating
weight below 250 lb, ``max opening time = (MPOS/150)^2 x 3.00 s`` and ``max altitude loss =
(MPOS/150)^2 x 300 ft`` (MPOS the maximum permitted operating speed), timed from pack opening,
with "functionally open" meaning 75 % of the steady-state drag area; these are quoted in
docs/methods.md for the user to apply through the limits, not applied by chute.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from chute.core.constants import G0
from chute.core.records import JsonRecord, json_fields, legacy_keywords
from chute.errors import InputError

#: Lumbar-spine SDOF model of the DRI (Stech and Payne 1969; MIL-S-9479).
DRI_OMEGA_N = 52.9
DRI_ZETA = 0.224
#: Default low-pass cutoff for the filtered onset rate [Hz].
ONSET_FILTER_HZ = 3.0
#: Thresholds of the time-above metrics [g].
G_LEVELS = (3.0, 5.0)
#: The keys of the ``human`` JSON object (issue 11), in its order.
HUMAN_KEYS = (
    "peak_g",
    "time_above_3g_s",
    "time_above_5g_s",
    "onset_rate_g_s",
    "dri",
    "opening_time_s",
    "altitude_loss_m",
)


@dataclass(frozen=True)
class HumanSettings(JsonRecord):
    """The user's settings of the human-factors metrics, SI (what travels with a history to
    :func:`human_metrics`); ``to_dict()``: the three fields.

    Attributes
    ----------
    onset_filter_hz : float  Low-pass cutoff of the filtered onset rate [Hz].
    limit_opening_time_s : float or None  The user's limit on the opening time [s].
    limit_altitude_loss_m : float or None  The user's limit on the altitude lost [m].
    """

    onset_filter_hz: float = ONSET_FILTER_HZ
    limit_opening_time_s: float | None = None
    limit_altitude_loss_m: float | None = None


@dataclass(frozen=True)
class HumanMetrics:
    """Human-factors metrics of one opening (see the module docstring for the definitions).

    Attributes
    ----------
    peak_g : float  Peak deceleration [g].
    t_peak_s : float  Its time on the history's axis [s].
    time_above_3g_s, time_above_5g_s : float  Time with a > 3 g, > 5 g [s].
    onset_rate_g_s : float  Largest onset rate of the filtered signal [g/s].
    onset_rate_raw_g_s : float  Largest onset rate of the raw samples [g/s].
    onset_filter_hz : float  Low-pass cutoff of the filtered signal [Hz].
    dri : float  Dynamic Response Index [-].
    delta_max_m : float  Largest spinal compression of the DRI model [m].
    opening_time_s : float or None  Line stretch to the end of opening [s].
    altitude_loss_m : float or None  Altitude lost over the same interval [m].
    limit_opening_time_s, limit_altitude_loss_m : float or None  The user's limits.
    notes : tuple of str  What the numbers assume for this history.
    """

    peak_g: float
    t_peak_s: float
    time_above_3g_s: float
    time_above_5g_s: float
    onset_rate_g_s: float
    onset_rate_raw_g_s: float
    onset_filter_hz: float
    dri: float
    delta_max_m: float
    opening_time_s: float | None
    altitude_loss_m: float | None
    limit_opening_time_s: float | None = None
    limit_altitude_loss_m: float | None = None
    notes: tuple[str, ...] = ()

    def to_dict(self) -> dict:
        """The ``human`` JSON object (exactly the keys of issue 11)."""
        return json_fields(self, *HUMAN_KEYS)

    def limits_dict(self) -> dict:
        """The user's limits beside the values: {name: {value, limit, within}}."""
        out = {}
        for name, value, limit in (
            ("opening_time_s", self.opening_time_s, self.limit_opening_time_s),
            ("altitude_loss_m", self.altitude_loss_m, self.limit_altitude_loss_m),
        ):
            if limit is not None:
                within = None if value is None else bool(value <= limit)
                out[name] = {"value": value, "limit": limit, "within": within}
        return out

    def details_dict(self) -> dict:
        """Everything: the ``human`` keys plus raw onset, filter, delta_max, t_peak and notes."""
        d = self.to_dict()
        d.update(
            t_peak_s=self.t_peak_s,
            onset_rate_raw_g_s=self.onset_rate_raw_g_s,
            onset_filter_hz=self.onset_filter_hz,
            delta_max_m=self.delta_max_m,
            limits=self.limits_dict(),
            notes=list(self.notes),
        )
        return d


#: Lets a function taking ``human_settings`` accept its former keywords ``onset_filter_hz``,
#: ``limit_opening_time`` [s] and ``limit_altitude_loss`` [m] for one release (deprecated).
legacy_human_keywords = legacy_keywords(
    "human_settings",
    HumanSettings,
    {
        "onset_filter_hz": "onset_filter_hz",
        "limit_opening_time": "limit_opening_time_s",
        "limit_altitude_loss": "limit_altitude_loss_m",
    },
)


def _foh_matrices(h: float, omega: float, zeta: float):
    """First-order-hold matrices of the SDOF model over a step h [s]: (Phi, G0, G1) with
    ``x(h) = Phi x(0) + G0 u(0) + G1 u'``, i.e. the blocks of ``expm([[A, B, 0], [0, 0, 1],
    [0, 0, 0]] h)`` (A = [[0, 1], [-omega^2, -2 zeta omega]], B = [0, 1]).

    Closed form for the underdamped model (zeta < 1): ``Phi = e^(-zeta omega h) [cos(w_d h) I +
    sin(w_d h)/w_d (A + zeta omega I)]``, ``G0 = A^-1 (Phi - I) B``, ``G1 = A^-1 (G0 - h B)``;
    for omega h < 0.5, where those differences cancel, the series ``G_j = sum_k A^k B
    h^(k+1+j) / (k+1+j)!``. (scipy's expm gives the same to 1e-13 but takes ~10 ms per call
    when OpenBLAS threads compete for the cores; this takes ~30 us.)
    """
    if not 0.0 <= zeta < 1.0:
        from scipy.linalg import expm

        m = np.zeros((4, 4))
        m[0, 1] = 1.0
        m[1, 0] = -omega * omega
        m[1, 1] = -2.0 * zeta * omega
        m[1, 2] = 1.0
        m[2, 3] = 1.0
        e = expm(m * h)
        return e[:2, :2], e[:2, 2], e[:2, 3]
    w2, c2 = omega * omega, 2.0 * zeta * omega
    wd = omega * math.sqrt(1.0 - zeta * zeta)
    decay = math.exp(-zeta * omega * h)
    cos_, sin_ = math.cos(wd * h), math.sin(wd * h) / wd
    phi = decay * np.array(
        [[cos_ + zeta * omega * sin_, sin_], [-w2 * sin_, cos_ - zeta * omega * sin_]]
    )
    if omega * h >= 0.5:
        # A^-1 = [[-2 zeta / omega, -1 / omega^2], [1, 0]]
        def solve(y0, y1):
            return np.array([-c2 / w2 * y0 - y1 / w2, y0])

        g0 = solve(phi[0, 1], phi[1, 1] - 1.0)
        g1 = solve(g0[0], g0[1] - h)
        return phi, g0, g1
    g = [np.zeros(2), np.zeros(2)]
    y0, y1 = 0.0, 1.0  # A^k B
    fact = [h, 0.5 * h * h]  # h^(k+1+j) / (k+1+j)!
    for k in range(40):
        for j in (0, 1):
            g[j] += fact[j] * np.array([y0, y1])
            fact[j] *= h / (k + 2 + j)
        y0, y1 = y1, -w2 * y0 - c2 * y1
    return phi, g[0], g[1]


def spine_compression(
    t, a, omega_n: float = DRI_OMEGA_N, zeta: float = DRI_ZETA, initial: str = "static"
) -> np.ndarray:
    """Spinal compression delta(t) of the SDOF model driven by a(t) [m].

    Exact for a(t) linear between samples. ``initial``: "static" (delta(0) = a(0)/omega_n^2,
    at rest) or "rest" (delta(0) = 0).
    """
    t = np.asarray(t, dtype=float)
    u = np.asarray(a, dtype=float)
    x0 = u[0] / omega_n**2 if initial == "static" else 0.0
    x1 = 0.0
    out = np.empty(t.size)
    out[0] = x0
    cache: dict[float, tuple] = {}
    tl, ul = t.tolist(), u.tolist()  # Python floats: the 2-state step costs ~1 us, not ~10
    for k in range(t.size - 1):
        h = tl[k + 1] - tl[k]
        key = float(f"{h:.12g}")
        if key not in cache:
            phi, g0, g1 = _foh_matrices(h, omega_n, zeta)
            cache[key] = (*phi.ravel().tolist(), *g0.tolist(), *g1.tolist())
        p00, p01, p10, p11, g00, g01, g10, g11 = cache[key]
        uk, r = ul[k], (ul[k + 1] - ul[k]) / h
        x0, x1 = (
            p00 * x0 + p01 * x1 + g00 * uk + g10 * r,
            p10 * x0 + p11 * x1 + g01 * uk + g11 * r,
        )
        out[k + 1] = x0
    return out


def dri(t, a, omega_n: float = DRI_OMEGA_N, zeta: float = DRI_ZETA, initial: str = "static"):
    """Dynamic Response Index omega_n^2 delta_max / g of a(t) [m/s^2] (returns (DRI, delta_max))."""
    delta = spine_compression(t, a, omega_n, zeta, initial)
    d_max = float(np.max(delta))
    return omega_n**2 * d_max / G0, d_max


def time_above(t, y, level: float) -> float:
    """Total time with y > level, y linear between samples [units of t]."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float) - level
    y0, y1, dt = y[:-1], y[1:], np.diff(t)
    both = (y0 > 0) & (y1 > 0)
    total = float(np.sum(dt[both]))
    cross = (y0 > 0) != (y1 > 0)
    frac = np.where(y0[cross] > 0, y0[cross], y1[cross]) / np.abs(y1[cross] - y0[cross])
    return total + float(np.sum(dt[cross] * frac))


def onset_rates(t, a_g, cutoff_hz: float = ONSET_FILTER_HZ) -> tuple[float, float]:
    """Largest onset rate [g/s] of the raw samples and of the filtered signal: (raw, filtered)."""
    from chute.signal import lowpass

    t = np.asarray(t, dtype=float)
    a_g = np.asarray(a_g, dtype=float)
    dt = np.diff(t)
    raw = float(np.max(np.diff(a_g) / dt))
    h = float(np.median(dt))
    tu = np.arange(t[0], t[-1] + 0.5 * h, h)
    au = np.interp(tu, t, a_g)
    if tu.size < 8:
        return raw, raw
    filt = lowpass(tu, au, cutoff_hz)
    return raw, float(np.max(np.gradient(filt, tu)))


def _first_crossing(t, y, level):
    idx = np.nonzero(y >= level)[0]
    if idx.size == 0:
        return None
    i = int(idx[0])
    if i == 0:
        return float(t[0])
    f = (level - y[i - 1]) / (y[i] - y[i - 1])
    return float(t[i - 1] + f * (t[i] - t[i - 1]))


@legacy_human_keywords
def human_metrics(
    t,
    a,
    *,
    v=None,
    sigma=None,
    sigma_f: float | None = None,
    fill_fraction: float = 1.0,
    t_line_stretch: float | None = None,
    t_open: float | None = None,
    human_settings: HumanSettings | None = None,
    notes: tuple[str, ...] = (),
) -> HumanMetrics:
    """Human-factors metrics of a deceleration history.

    Parameters
    ----------
    t : array  Times, increasing [s].
    a : array  Deceleration along the spine, gravity removed (a = F/m - g) [m/s^2].
    v : array, optional  Descent speed, positive downward [m/s] (for the altitude loss).
    sigma : array, optional  Drag area [m^2] (for the end of opening).
    sigma_f : float, optional  Final drag area [m^2] (default: sigma's last value).
    fill_fraction : float  The opening ends when sigma first reaches this fraction of sigma_f [-].
    t_line_stretch : float, optional  Line stretch on the time axis [s] (default t[0]).
    t_open : float, optional  End of opening [s], instead of sigma.
    human_settings : HumanSettings, optional  The onset filter and the user's limits (default
        :class:`HumanSettings`: 3 Hz, no limits).
    notes : tuple of str  Notes to carry (assumptions of the history).

    The former keywords ``onset_filter_hz``, ``limit_opening_time`` and ``limit_altitude_loss``
    still work for one release, with a DeprecationWarning (:data:`legacy_human_keywords`).
    """
    hs = HumanSettings() if human_settings is None else human_settings
    t = np.asarray(t, dtype=float)
    a = np.asarray(a, dtype=float)
    if t.ndim != 1 or t.size < 2 or a.shape != t.shape:
        raise InputError("a", "needs at least two samples, on the same grid as t")
    if np.any(np.diff(t) <= 0):
        raise InputError("t", "times must increase strictly")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(a))):
        raise InputError("a", "the history holds non-finite values (NaN or inf)")
    if not 0.0 < fill_fraction <= 1.0:
        raise InputError("fill_fraction", f"must be in (0, 1], got {fill_fraction:g}")
    a_g = a / G0
    i_pk = int(np.argmax(a_g))
    raw, filt = onset_rates(t, a_g, hs.onset_filter_hz)
    d, d_max = dri(t, a)
    t_ls = float(t[0]) if t_line_stretch is None else float(t_line_stretch)
    end = t_open
    if end is None and sigma is not None:
        s = np.asarray(sigma, dtype=float)
        s_f = float(s[-1]) if sigma_f is None else float(sigma_f)
        end = _first_crossing(t, s, fill_fraction * s_f * (1.0 - 1e-12))
    opening = loss = None
    if end is not None:
        opening = end - t_ls
        if v is not None:
            v = np.asarray(v, dtype=float)
            grid = np.concatenate([[t_ls], t[(t > t_ls) & (t < end)], [end]])
            loss = float(np.trapezoid(np.interp(grid, t, v), grid))
    return HumanMetrics(
        peak_g=float(a_g[i_pk]),
        t_peak_s=float(t[i_pk]),
        time_above_3g_s=time_above(t, a_g, G_LEVELS[0]),
        time_above_5g_s=time_above(t, a_g, G_LEVELS[1]),
        onset_rate_g_s=filt,
        onset_rate_raw_g_s=raw,
        onset_filter_hz=float(hs.onset_filter_hz),
        dri=float(d),
        delta_max_m=d_max,
        opening_time_s=None if opening is None else float(opening),
        altitude_loss_m=loss,
        limit_opening_time_s=hs.limit_opening_time_s,
        limit_altitude_loss_m=hs.limit_altitude_loss_m,
        notes=tuple(notes),
    )


def with_early_pressurization(p, v_ff, t_ep, t, v, a, sigma, n_ep: int = 200):
    """Prepend the early-pressurization stage (constant Sigma0, closed form behind Eq. 8) to a
    slider-descent history whose t = 0 is the start of slider descent.

    ``p`` has weight, density, sigma0 and total_mass (an :class:`chute.core.solve.IPMParameters`).
    Returns ``(t, v, a, sigma, t_line_stretch)``, line stretch at -t_ep; without v_ff and t_ep
    the history is returned as is (line stretch unknown: t[0]).
    """
    from chute.core.two_stage import early_pressurization_speed

    t, v, a, sigma = (np.asarray(x, dtype=float) for x in (t, v, a, sigma))
    if v_ff is None or t_ep is None or t_ep <= 0:
        return t, v, a, sigma, float(t[0])
    m = p.total_mass
    t_grid = np.linspace(0.0, t_ep, n_ep, endpoint=False)
    v_ep = early_pressurization_speed(t_grid, v_ff, p.sigma0, p.weight, p.density, m)
    a_ep = 0.5 * p.density * p.sigma0 * v_ep**2 / m - p.weight / m
    return (
        np.concatenate([t_grid - t_ep, t]),
        np.concatenate([v_ep, v]),
        np.concatenate([a_ep, a]),
        np.concatenate([np.full(n_ep, p.sigma0), sigma]),
        -float(t_ep),
    )


@legacy_human_keywords
def model_opening_human(
    p,
    v_ff,
    t_ep,
    t,
    v,
    a,
    sigma,
    *,
    fill_fraction: float = 1.0,
    human_settings: HumanSettings | None = None,
) -> HumanMetrics:
    """Human metrics of a modelled slider-descent history (IPM or power law), from line stretch
    when v_ff and t_ep are known (early pressurization prepended), else from the start of slider
    descent. ``fill_fraction`` and ``human_settings`` (and its deprecated keywords) as
    :func:`human_metrics`."""
    tt, vv, aa, ss, t_ls = with_early_pressurization(p, v_ff, t_ep, t=t, v=v, a=a, sigma=sigma)
    if v_ff is not None and t_ep is not None:
        note = (
            "from line stretch: early pressurization at constant Sigma0 for t_ep (Eq. 8), then "
            "slider descent; the load step at line stretch is taken as quasi-static by the DRI"
        )
    else:
        note = "v0 given directly: opening time and altitude loss from the start of slider descent"
    return human_metrics(
        tt,
        aa,
        v=vv,
        sigma=ss,
        sigma_f=p.sigma_f,
        fill_fraction=fill_fraction,
        t_line_stretch=t_ls,
        human_settings=human_settings,
        notes=(note,),
    )
