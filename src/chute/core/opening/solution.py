"""The result of a whole-opening solve: :class:`OpeningSolution`, its stages and dense output.

:func:`chute.core.opening.solve.solve_opening` integrates the model of :mod:`chute.core.opening.model`
stage by stage into segments (:class:`_Segment`); this module turns them into the sampled series,
the per-stage peaks (:class:`StagePeak`, refined at the parabola's vertex through the sampled
maximum) and the derived quantities at arbitrary times (``OpeningSolution.at``, ``.state``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from chute.core.constants import G0
from chute.core.opening.model import EP, SD, STAGES, OpeningParameters, _elastic, _rigid, aero_areas
from chute.core.records import json_fields, unit_twin


@dataclass(frozen=True)
class StagePeak:
    """One stage of the opening and its peaks. Times since line stretch [s].

    Attributes
    ----------
    name : str  One of :data:`STAGES`.
    t_start, t_end : float  Stage boundaries [s].
    peak_g : float  Largest payload deceleration in the stage [g] (nan for an empty stage).
    t_peak : float  Its time [s].
    imu_peak_g : float  Largest payload specific force |f| in the stage [g].
    t_imu_peak : float  Its time [s].
    riser_peak : float  Largest riser force in the stage [N].
    """

    name: str
    t_start: float
    t_end: float
    peak_g: float
    t_peak: float
    imu_peak_g: float
    t_imu_peak: float
    riser_peak: float

    t_start_s = unit_twin("t_start", "s")
    t_end_s = unit_twin("t_end", "s")
    t_peak_s = unit_twin("t_peak", "s")
    t_imu_peak_s = unit_twin("t_imu_peak", "s")
    riser_peak_n = unit_twin("riser_peak", "N")

    def to_dict(self) -> dict:
        """JSON-ready form: name, t_start_s, t_end_s, peak_g, t_peak_s, imu_peak_g, riser_peak_n."""
        return json_fields(
            self, "name", "t_start_s", "t_end_s", "peak_g", "t_peak_s", "imu_peak_g",
            "t_imu_peak_s", "riser_peak_n",
        )  # fmt: skip


@dataclass(frozen=True)
class _Segment:
    """One integration run: its stage code, span, dense output, rhs parameters, end state."""

    stage: int
    t0: float
    t1: float
    sol: object  # OdeSolution, or None for an empty run
    p: tuple
    y_end: np.ndarray


@dataclass(frozen=True)
class OpeningSolution:
    """Result of :func:`solve_opening`. Times since line stretch, z and speeds positive down.

    Attributes
    ----------
    params : OpeningParameters  The inputs.
    rigid : bool  Rigid lines (one body).
    t : ndarray  Sample times [s].
    stage : ndarray of int  Stage index of each sample (into :data:`STAGES`).
    u_p, w_p : ndarray  Payload horizontal (forward) and vertical (down) velocity [m/s].
    u_c, w_c : ndarray  Canopy velocity [m/s] (equal to the payload's with rigid lines).
    z_p : ndarray  Payload depth below its position at line stretch [m].
    speed_p, speed_c : ndarray  Payload and canopy speeds [m/s].
    sigma : ndarray  Canopy drag-area state Sigma [m^2] (held at Sigma_f in glide).
    sigma_drag : ndarray  Drag area acting on the canopy [m^2] (relaxes to Sigma_g in glide).
    riser_force : ndarray  Line/riser tension on the payload [N].
    decel_g : ndarray  Payload deceleration, rate of loss of its speed [g].
    imu_g : ndarray  Payload specific force |a - g| [g] (1 g in steady flight).
    stages : tuple of StagePeak  The four stages in order.
    a_max_g, t_max : float  Largest payload deceleration over the sequence [g] and its time [s].
    a_max_stage : str  Stage holding it.
    imu_peak_g, t_imu_peak : float  Largest |f| [g] and its time [s].
    v0 : float  Payload speed at the start of slider descent [m/s].
    v0_canopy : float  Canopy airspeed at the start of slider descent [m/s].
    t_full : float  Time Sigma reaches Sigma_f [s].
    v_f : float  Payload speed at Sigma_f [m/s].
    v_end, w_end : float  Payload speed and vertical speed at the end of the run [m/s].
    n_rhs : int  Right-hand-side evaluations.

    The scalars with a unit have a twin with the unit in its name: ``t_max_s``,
    ``t_imu_peak_s``, ``t_full_s``, ``v0_m_s``, ``v0_canopy_m_s``, ``v_f_m_s``, ``v_end_m_s``,
    ``w_end_m_s``.
    """

    params: OpeningParameters
    rigid: bool
    t: np.ndarray = field(repr=False)
    stage: np.ndarray = field(repr=False)
    u_p: np.ndarray = field(repr=False)
    w_p: np.ndarray = field(repr=False)
    u_c: np.ndarray = field(repr=False)
    w_c: np.ndarray = field(repr=False)
    z_p: np.ndarray = field(repr=False)
    speed_p: np.ndarray = field(repr=False)
    speed_c: np.ndarray = field(repr=False)
    sigma: np.ndarray = field(repr=False)
    sigma_drag: np.ndarray = field(repr=False)
    riser_force: np.ndarray = field(repr=False)
    decel_g: np.ndarray = field(repr=False)
    imu_g: np.ndarray = field(repr=False)
    stages: tuple[StagePeak, ...]
    a_max_g: float
    t_max: float
    a_max_stage: str
    imu_peak_g: float
    t_imu_peak: float
    v0: float
    v0_canopy: float
    t_full: float
    v_f: float
    v_end: float
    w_end: float
    n_rhs: int
    segments: tuple = field(repr=False, compare=False, default=())

    t_max_s = unit_twin("t_max", "s")
    t_imu_peak_s = unit_twin("t_imu_peak", "s")
    t_full_s = unit_twin("t_full", "s")
    v0_m_s = unit_twin("v0", "m/s")
    v0_canopy_m_s = unit_twin("v0_canopy", "m/s")
    v_f_m_s = unit_twin("v_f", "m/s")
    v_end_m_s = unit_twin("v_end", "m/s")
    w_end_m_s = unit_twin("w_end", "m/s")

    def stage_of(self, name: str) -> StagePeak:
        """The :class:`StagePeak` named ``name``."""
        return self.stages[STAGES.index(name)]

    def state(self, t) -> np.ndarray:
        """Raw state at times ``t`` [s] from the dense output (columns = times).

        Elastic lines: rows ``(x_p, z_p, u_p, w_p, r_x, r_z, u_c, w_c, Sigma, dSigma/dt)``;
        rigid: ``(x, z, u, w, Sigma, dSigma/dt)``.
        """
        return _evaluate(self.segments, np.atleast_1d(np.asarray(t, float)), self.rigid)[1]

    def at(self, t) -> dict[str, np.ndarray]:
        """Derived quantities at times ``t`` [s]: keys as the attributes of the same names."""
        t = np.atleast_1d(np.asarray(t, float))
        out = _derived(self.segments, t, self.rigid)
        out["stage"] = np.searchsorted([s.t_end for s in self.stages[:-1]], t, side="right")
        return out


def _stage_index(segments, t):
    bounds = np.array([s.t1 for s in segments[:-1]])
    return np.searchsorted(bounds, t, side="right")


def _evaluate(segments, t, rigid):
    """Stage index and raw state at times t (a stage's end belongs to the next stage)."""
    n = 6 if rigid else 10
    idx = _stage_index(segments, t)
    y = np.empty((n, t.size))
    for i, seg in enumerate(segments):
        m = idx == i
        if m.any():
            y[:, m] = seg.sol(t[m]) if seg.sol is not None else seg.y_end[:, None]
    return idx, y


def _derived(segments, t, rigid) -> dict[str, np.ndarray]:
    idx, y = _evaluate(segments, t, rigid)
    out = {
        k: np.empty(t.size)
        for k in ("riser_force", "decel_g", "imu_g", "sigma_drag", "u_c", "w_c", "z_p")
    }
    fn = _rigid if rigid else _elastic
    for i, seg in enumerate(segments):
        m = idx == i
        if not m.any():
            continue
        ym = y[:, m]
        dy, tension, _ = fn(t[m], tuple(ym), seg.p)
        up, wp, dup, dwp = ym[2], ym[3], dy[2], dy[3]
        g = seg.p[10]
        sp = np.hypot(up, wp)
        out["decel_g"][m] = -(dup * up + dwp * wp) / np.where(sp > 0, sp, 1.0) / G0
        out["imu_g"][m] = np.hypot(dup, dwp - g) / G0
        out["riser_force"][m] = tension
        out["sigma_drag"][m] = aero_areas(seg.stage, t[m], ym[-2], seg.p[11])[0]
        out["u_c"][m], out["w_c"][m] = (ym[2], ym[3]) if rigid else (ym[6], ym[7])
        out["z_p"][m] = ym[1]
    out.update(
        u_p=y[2],
        w_p=y[3],
        sigma=y[-2],
        speed_p=np.hypot(y[2], y[3]),
        speed_c=np.hypot(out["u_c"], out["w_c"]),
    )
    return out


_PEAK_KEYS = ("decel_g", "imu_g", "riser_force")


def _vertex(t, v, i, lo, hi):
    """Time of the parabola's vertex through samples i-1, i, i+1 (or t[i]), clipped to [lo, hi]."""
    if 0 < i < v.size - 1:
        den = v[i - 1] - 2.0 * v[i] + v[i + 1]
        if den < 0.0:
            h = t[i + 1] - t[i]
            return float(np.clip(t[i] + 0.5 * h * (v[i - 1] - v[i + 1]) / den, lo, hi))
    return float(t[i])


def _build(p, rigid, segments, bounds, dt, n_rhs) -> OpeningSolution:
    t_end = bounds[-1]
    # the snatch pulse is sampled densely whatever dt (it lasts 2 t_pk, a fraction of a period)
    t_snatch = np.linspace(0.0, bounds[1], 41)
    t = np.unique(np.concatenate([np.arange(0.0, t_end, dt), bounds, t_snatch]))
    d = _derived(segments, t, rigid)
    # sampled maxima per stage window, then one dense evaluation at the parabolic vertices
    picks, t_ref = [], []
    for lo, hi in zip(bounds[:-1], bounds[1:], strict=True):
        if hi <= lo:
            picks.append(None)
            continue
        m = np.flatnonzero((t >= lo) & (t <= hi))
        row = {}
        for key in _PEAK_KEYS:
            v = d[key][m]
            j = int(np.argmax(v))
            row[key] = (float(v[j]), float(t[m][j]), len(t_ref))
            t_ref.append(_vertex(t[m], v, j, lo, hi))
        picks.append(row)
    ref = _derived(segments, np.array(t_ref), rigid) if t_ref else {}
    stages = []
    nan = math.nan
    for i, row in enumerate(picks):
        lo, hi = bounds[i], bounds[i + 1]
        if row is None:
            stages.append(StagePeak(STAGES[i], lo, hi, nan, nan, nan, nan, nan))
            continue
        best = {}
        for key, (v, tv, k) in row.items():
            vr = float(ref[key][k])
            best[key] = (vr, t_ref[k]) if vr > v else (v, tv)
        (pk, tpk), (imu, timu), (rf, _) = (best[k] for k in _PEAK_KEYS)
        stages.append(StagePeak(STAGES[i], lo, hi, pk, tpk, imu, timu, rf))
    live = [s for s in stages if math.isfinite(s.peak_g)]
    best = max(live, key=lambda s: s.peak_g)
    t_imu = max(live, key=lambda s: s.imu_peak_g)
    full_y = segments[SD].y_end
    y_sd0 = segments[EP].y_end
    if rigid:
        v0c = math.hypot(y_sd0[2], y_sd0[3])
    else:
        v0c = math.hypot(y_sd0[6], y_sd0[7])
    y_last = segments[-1].y_end
    return OpeningSolution(
        params=p,
        rigid=rigid,
        t=t,
        stage=np.searchsorted(np.array(bounds[1:-1]), t, side="right"),
        u_p=d["u_p"],
        w_p=d["w_p"],
        u_c=d["u_c"],
        w_c=d["w_c"],
        z_p=d["z_p"],
        speed_p=d["speed_p"],
        speed_c=d["speed_c"],
        sigma=d["sigma"],
        sigma_drag=d["sigma_drag"],
        riser_force=d["riser_force"],
        decel_g=d["decel_g"],
        imu_g=d["imu_g"],
        stages=tuple(stages),
        a_max_g=best.peak_g,
        t_max=best.t_peak,
        a_max_stage=best.name,
        imu_peak_g=t_imu.imu_peak_g,
        t_imu_peak=t_imu.t_imu_peak,
        v0=float(math.hypot(y_sd0[2], y_sd0[3])),
        v0_canopy=float(v0c),
        t_full=float(bounds[3]),
        v_f=float(math.hypot(full_y[2], full_y[3])),
        v_end=float(math.hypot(y_last[2], y_last[3])),
        w_end=float(y_last[3]),
        n_rhs=n_rhs,
        segments=segments,
    )
