"""Synthetic FlySight 2 jumps: a seeded generator of TRACK + SENSOR data with real-log artefacts.

What is simulated
-----------------
A point-mass jumper in the vertical plane of the aircraft's track (x forward, z down), with a
constant horizontal wind along x, integrated by a fixed-step RK4 (1 ms, numba) from exit to 20 s
after full inflation. The specific force (non-gravitational force per unit mass, what an IMU
reads) is

- **free fall / hop-and-pop**: the jumper's drag ``1/2 rho CdA_j |V|^2 / m`` along ``-V/|V|``
  (``V`` the air velocity), from an exit at the aircraft's airspeed, horizontal. A free fall
  lasts long enough to reach a steady speed; a hop-and-pop deploys 1.5-5 s after exit;
- **pilot chute and bag** (``t_pc`` to line stretch): an extra drag area ``cda_pc`` and three
  short jerks of ``pc_jerk_g`` (pilot-chute inflation, pin, bag lift);
- **line stretch** (``t_ls``, the truth of the deployment time): a half-sine **snatch spike**
  along ``-V`` (amplitude ``snatch_g``, ``snatch_duration`` long) and a sideways doublet that
  makes the **horizontal speed dip and recover** (``hdip``, as real logs show at line stretch);
- **early pressurization** at ``Sigma0`` for ``t_ep``, with a **mid-opening dip** of the drag
  (``dip_depth`` of Sigma0 removed over ``dip_width`` s, ``dip_at`` s after line stretch: the
  deceleration falls below 0.5 g there, as on real openings between the snatch and the main peak);
- **slider descent** by Eq. 6, ``d2Sigma/dt2 = K |V|^2``, from Sigma0 at rest to Sigma_f;
- **surge to glide** after full inflation: the drag area relaxes from Sigma_f to the flying
  canopy's ``sigma_glide`` and lift ``glide_ratio x sigma_glide`` perpendicular to ``V`` builds
  up, both with time constant ``tau_glide``: the path turns toward a steady glide;
- a **4-8 Hz line/riser oscillation**: the canopy drag times ``1 + osc_rel sin(2 pi f t)`` from
  line stretch to the end of the surge.

The air density follows the ISA troposphere with altitude. The GNSS sees the ground velocity
through a first-order receiver filter (time constant ``gnss_tau``) plus white noise of
``s_acc / sqrt(3)`` per axis, at 5 or 10 Hz; the log starts with **poor-accuracy start-up rows**
(large sAcc, few satellites, wild velocities, among them a fake fast-fall-then-stop excursion) and
carries a few **malformed timestamps** (``...:20.-002Z``). The IMU (about 13 Hz by default, as
older FlySight 2 firmware logs it, or ``imu_rate``, e.g. 416 Hz as newer firmware does; jittered)
reads the specific force plus white noise in a slowly turning sensor frame, on a sensor clock with
an offset and a drift, tied to GPS time by 1 Hz ``$TIME`` rows of which one is **an outlier**
(about 1 s off). The real-like population adds, at the sensor, the jumper's body swing and a
**line and riser vibration** (10-40 Hz, along the canopy's pull; point-sampled, so a 13 Hz IMU
sees it aliased). The IMU rate changes the sampling only: the same configuration is the same
physical jump (GNSS, flight, vibration, the frame's turning and the body motion) at every rate.

Truth (:class:`FlysightTruth`): the deployment (line stretch) time and speed, the kind of jump, the
raw IMU peak over the opening, the parameters.

This module holds the generator (:func:`generate_jump`) and its result types; the configuration
and its random draw are in :mod:`chute.flysight.synth.config`, writing the files in
:mod:`chute.flysight.synth.write` (all re-exported here).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from chute.core.constants import G0
from chute.flysight.synth.config import (
    IMU_PERIOD,
    IMU_RATE,
    LOG_START_POSIX,
    FlysightJumpConfig,
)

DT = 1e-3  # integration step [s]


@dataclass(frozen=True)
class FlysightTruth:
    """What the generator put in, on the UTC POSIX clock [s] and in SI.

    Attributes
    ----------
    kind : str  ``"free_fall"`` or ``"hop_and_pop"``.
    t_exit, t_line_stretch, t_full : float  Exit, line stretch (= deployment), full inflation [s].
    t_speed_floor : float  Time of the lowest 3-D ground speed after line stretch [s].
    v_ff : float  3-D ground speed at line stretch [m/s].
    v_ff_air : float  Airspeed at line stretch [m/s].
    density : float  Air density at line stretch [kg/m^3].
    altitude_m : float  Altitude MSL at line stretch [m].
    imu_peak_g : float  Largest recorded |f| from line stretch - 0.5 s to the speed floor [g].
    imu_main_peak_g : float  The same after the snatch spike (from line stretch + 0.35 s) [g].
    spike_peak_g : float  Largest recorded |f| within 0.35 s of line stretch [g].
    config : dict  The :class:`FlysightJumpConfig`.
    t_slider_descent : float  Start of slider descent, line stretch + t_ep [s].
    v0 : float  3-D ground speed at the start of slider descent [m/s].
    v0_air : float  Airspeed then [m/s] (the IPM's v0).
    sigma_ep_mean : float  Mean canopy drag area over early pressurization, dip and growth
        included, line oscillation not [m^2] (:func:`ep_drag_area`).
    imu_rate_hz : float  The IMU's sample rate [Hz] (``FlysightJumpConfig.imu_rate``).
    """

    kind: str
    t_exit: float
    t_line_stretch: float
    t_full: float
    t_speed_floor: float
    v_ff: float
    v_ff_air: float
    density: float
    altitude_m: float
    imu_peak_g: float
    imu_main_peak_g: float
    spike_peak_g: float
    config: dict = field(repr=False)
    t_slider_descent: float = math.nan
    v0: float = math.nan
    v0_air: float = math.nan
    sigma_ep_mean: float = math.nan
    imu_rate_hz: float = IMU_RATE


@dataclass(frozen=True)
class SyntheticFlysight:
    """Arrays of one synthetic log (before formatting as text).

    Attributes
    ----------
    gnss : dict  ``t`` (UTC POSIX), ``vel_n``, ``vel_e``, ``vel_d``, ``h_msl``, ``lat``, ``lon``,
        ``h_acc``, ``v_acc``, ``s_acc``, ``num_sv`` arrays; ``malformed`` row indices.
    imu : dict  ``t_sensor``, ``ax``, ``ay``, ``az``, ``wx``, ``wy``, ``wz``, ``temperature``.
    time_rows : dict  ``t_sensor``, ``tow``, ``week`` of the $TIME rows.
    truth : FlysightTruth
    flight : _Flight or None  The simulated flight at 1 ms (noise-free specific force, speeds).
    """

    gnss: dict = field(repr=False)
    imu: dict = field(repr=False)
    time_rows: dict = field(repr=False)
    truth: FlysightTruth
    flight: _Flight | None = field(default=None, repr=False)

    def true_specific_force_g(self, t) -> np.ndarray:
        """The noise-free |f| the generator applied at UTC POSIX times ``t`` [g]."""
        f = self.flight
        i = np.clip(np.searchsorted(f.tt, np.asarray(t, float)), 0, f.tt.size - 1)
        return np.hypot(f.fx[i], f.fz[i]) / G0


def _isa_density(h: float) -> float:
    """ISA troposphere density [kg/m^3] at altitude h [m] (valid below 11 km)."""
    return 1.225 * (1.0 - 2.25577e-5 * h) ** 4.2559


def generate_jump(cfg: FlysightJumpConfig) -> SyntheticFlysight:
    """Simulate one jump and sample it as a FlySight 2 would (see the module docstring)."""
    rng = np.random.default_rng(cfg.seed)
    t_exit = LOG_START_POSIX + cfg.ride
    t_ls = t_exit + cfg.delay
    flight = _fly(cfg, t_exit, t_ls)
    # the draws from rng come in this order: GNSS, then IMU, $TIME rows and gyro
    gnss = _sample_gnss(cfg, rng, flight)
    imu, time_rows, t_imu_utc, f_s = _sample_sensor(cfg, rng, flight)
    truth = _truth(cfg, flight, t_exit, t_ls, t_imu_utc, f_s)
    return SyntheticFlysight(gnss, imu, time_rows, truth, flight)


@dataclass(frozen=True)
class _Flight:
    """The simulated jump on the UTC POSIX clock, 1 ms steps.

    Attributes
    ----------
    tt : ndarray  Time from the log start (aircraft ride, then the jump) [s].
    ug, wg : ndarray  Ground velocity along x and z (down) at ``tt`` [m/s].
    hh : ndarray  Altitude MSL at ``tt`` [m].
    fx, fz : ndarray  Specific force along x and z at ``tt`` [m/s^2].
    ts : ndarray  Time from exit on [s].
    us, ws : ndarray  Air velocity along x and z at ``ts`` [m/s].
    t_full : float  Time of full inflation [s].
    """

    tt: np.ndarray
    ug: np.ndarray
    wg: np.ndarray
    hh: np.ndarray
    fx: np.ndarray
    fz: np.ndarray
    ts: np.ndarray
    us: np.ndarray
    ws: np.ndarray
    t_full: float


def _kernel_parameters(cfg: FlysightJumpConfig, t_exit: float, t_ls: float) -> np.ndarray:
    """The integrator's parameter vector (times relative to exit [s], SI); entry 9 (t_full)
    is -1 until the integrator sets it."""
    mass = cfg.weight / G0
    return np.array(
        [
            mass,
            cfg.cda_jumper,
            cfg.cda_pc,
            t_ls - cfg.t_pc - t_exit,
            t_ls - t_exit,
            cfg.t_ep,
            cfg.sigma0,
            cfg.k,
            cfg.sigma_f,
            -1.0,  # t_full, set by the integrator
            cfg.snatch_g * G0,
            cfg.snatch_duration,
            2.0 * cfg.hdip / 0.6,  # doublet amplitude for a dip of ~hdip over 0.6 s
            0.6,
            cfg.dip_depth,
            cfg.dip_at,
            cfg.dip_width,
            cfg.osc_rel,
            cfg.osc_freq,
            cfg.sigma_glide,
            cfg.glide_ratio,
            cfg.tau_glide,
            cfg.pc_jerk_g * G0,
            cfg.ep_growth,
            cfg.tau_cd,
            cfg.surge_frac,
        ]
    )


def _fly(cfg: FlysightJumpConfig, t_exit: float, t_ls: float) -> _Flight:
    """Integrate the jump from exit [s] and put the aircraft ride before it.

    Raises
    ------
    RuntimeError  The canopy does not reach Sigma_f within 30 s.
    """
    p = _kernel_parameters(cfg, t_exit, t_ls)
    # Relative times inside the kernel keep float resolution at 1 ms steps.
    t_end = cfg.delay + cfg.t_ep + 30.0
    from chute.flysight.synth.kernel import integrator

    integrate = integrator()
    ts, us, ws, hs, fxs, fzs, _ = integrate(
        p, cfg.airspeed_exit, 0.0, cfg.exit_altitude, 0.0, t_end, DT, cfg.k, cfg.sigma_f, G0
    )
    if p[9] < 0.0:
        raise RuntimeError("synthetic jump never reached Sigma_f (K too small for 30 s)")
    t_full = t_exit + p[9]
    ts = ts + t_exit
    ug = us + cfg.wind  # ground velocity along x
    # Aircraft ride before exit: constant ground velocity, climbing slowly.
    t_ride = np.arange(LOG_START_POSIX, t_exit, DT)
    ug = np.concatenate([np.full(t_ride.size, cfg.airspeed_exit + cfg.wind), ug])
    wg = np.concatenate([np.full(t_ride.size, -1.0), ws])
    hh = np.concatenate([cfg.exit_altitude - 1.0 * (t_exit - t_ride), hs])
    fx = np.concatenate([np.zeros(t_ride.size), fxs])
    fz = np.concatenate([np.full(t_ride.size, -G0), fzs])
    tt = np.concatenate([t_ride, ts])
    return _Flight(tt=tt, ug=ug, wg=wg, hh=hh, fx=fx, fz=fz, ts=ts, us=us, ws=ws, t_full=t_full)


def _sample_gnss(cfg: FlysightJumpConfig, rng: np.random.Generator, flight: _Flight) -> dict:
    """The TRACK.CSV arrays: the receiver-filtered ground velocity sampled at ``gnss_rate``
    [Hz] with noise, start-up rows, positions [deg, m] and malformed row indices
    (:attr:`SyntheticFlysight.gnss`)."""
    tt, ug, wg, hh = flight.tt, flight.ug, flight.wg, flight.hh
    # GNSS: first-order receiver filter of the ground velocity, then sampling and noise.
    from scipy.signal import lfilter

    alpha = DT / (cfg.gnss_tau + DT)

    def filt(x):
        return lfilter([alpha], [1.0, alpha - 1.0], x, zi=[x[0] * (1 - alpha)])[0]

    uf, wf = filt(ug), filt(wg)
    step = 1.0 / cfg.gnss_rate
    tg = np.arange(LOG_START_POSIX, tt[-1], step)
    idx = np.minimum(np.searchsorted(tt, tg), tt.size - 1)
    speed = np.hypot(ug, wg)
    dyn = np.abs(np.gradient(speed[idx], tg))  # sAcc grows with the dynamics, as on real logs
    s_acc = cfg.s_acc + 0.03 * dyn + 0.05 * rng.random(tg.size)
    sig_c = s_acc / math.sqrt(3.0)
    n = tg.size
    vx = uf[idx] + sig_c * rng.standard_normal(n)
    vy = sig_c * rng.standard_normal(n)
    vd = wf[idx] + sig_c * rng.standard_normal(n)
    ch, sh = math.cos(cfg.heading), math.sin(cfg.heading)
    vel_n, vel_e = vx * ch - vy * sh, vx * sh + vy * ch
    h_msl = hh[idx] + 1.0 * rng.standard_normal(n)
    num_sv = np.clip(np.round(14 + 2 * rng.standard_normal(n)), 8, 22)
    h_acc = 2.0 + rng.random(n)
    v_acc = 3.0 + rng.random(n)
    # Start-up rows: poor accuracy and wild values, among them a fast-fall-then-stop excursion.
    m = min(cfg.n_startup, n // 4)
    s_acc[:m] = rng.uniform(3.0, 40.0, m)
    num_sv[:m] = rng.integers(3, 6, m)
    h_acc[:m] = rng.uniform(50.0, 600.0, m)
    v_acc[:m] = rng.uniform(50.0, 600.0, m)
    vel_n[:m] = rng.normal(0.0, 10.0, m)
    vel_e[:m] = rng.normal(0.0, 10.0, m)
    vd_junk = rng.normal(0.0, 3.0, m)
    vd_junk[: m // 2] += 45.0
    vel_d = vd.copy()
    vel_d[:m] = vd_junk
    h_msl[:m] += rng.normal(0.0, 80.0, m)
    lat0, lon0 = 41.4, -88.8
    north = np.cumsum(vel_n) * step
    east = np.cumsum(vel_e) * step
    lat = lat0 + north / 111_320.0
    lon = lon0 + east / (111_320.0 * math.cos(math.radians(lat0)))
    candidates = np.arange(m + 1, n - 1)
    malformed = np.sort(rng.choice(candidates, size=cfg.n_malformed, replace=False))
    return dict(
        t=tg,
        lat=lat,
        lon=lon,
        h_msl=h_msl,
        vel_n=vel_n,
        vel_e=vel_e,
        vel_d=vel_d,
        h_acc=h_acc,
        v_acc=v_acc,
        s_acc=s_acc,
        num_sv=num_sv,
        malformed=malformed,
    )


def _sample_sensor(
    cfg: FlysightJumpConfig, rng: np.random.Generator, flight: _Flight
) -> tuple[dict, dict, np.ndarray, np.ndarray]:
    """The SENSOR.CSV arrays: jittered IMU samples (``cfg.imu_rate``, ~13 Hz by default) of the
    specific force [g] in a slowly turning sensor frame, on the drifting sensor clock, and the
    1 Hz $TIME rows (one an outlier).

    The draws from ``rng`` are those of the 13 Hz sampler at every rate (its jitter, the sensor
    frame's turning, the body motion, the noise, the outlying $TIME row, the gyro), so that the
    frame's turning, the body motion and the $TIME rows are the same jump's at every rate; at
    another rate the turning and the motion are interpolated to its samples, and its own jitter,
    noise [g per sample, ``imu_noise`` at every rate] and gyro come from a generator of their
    own (seeded by ``cfg.seed`` and the rate). At the default rate the samples are the 13 Hz
    sampler's, draw for draw.

    Returns
    -------
    imu : dict  :attr:`SyntheticFlysight.imu`.
    time_rows : dict  :attr:`SyntheticFlysight.time_rows`.
    t_imu_utc : ndarray  UTC POSIX time of the IMU samples [s].
    f_s : ndarray  Recorded specific force, 3 x n [g].
    """
    tt = flight.tt
    from scipy.signal import lfilter as _lf

    # the 13 Hz sampler: jittered samples, the turning frame, the body motion, the noise
    t13 = np.cumsum(np.full(int((tt[-1] - tt[0]) / IMU_PERIOD), IMU_PERIOD))
    t13 = tt[0] + t13 + rng.uniform(-0.003, 0.003, t13.size)
    t13 = t13[t13 < tt[-1]]
    n13 = t13.size
    ang = np.cumsum(rng.normal(0.0, 0.05, (3, n13)), axis=1)
    beta = IMU_PERIOD / 0.2  # body motion: first-order noise with a 0.2 s correlation time
    motion = _lf([math.sqrt(2 * beta)], [1.0, beta - 1.0], rng.standard_normal((3, n13)))
    noise = rng.standard_normal((3, n13))
    rate = 1.0 + cfg.clock_drift_ppm * 1e-6
    t_time_utc = np.arange(math.ceil(tt[0]), tt[-1], 1.0)
    gps = t_time_utc - 315964800.0  # no leap seconds, as chute reads it by default
    week = np.floor(gps / 604800.0)
    tow = gps - week * 604800.0
    t_sensor_time = (t_time_utc - cfg.clock_offset) / rate
    k_out = int(rng.integers(1, max(2, t_time_utc.size - 1)))
    tow[k_out] += cfg.time_outlier
    gyro = rng.normal(0.0, 2.0, (3, n13))
    if cfg.imu_rate == IMU_RATE:
        t_imu_utc = t13
    else:
        srng = np.random.default_rng([cfg.seed, int(round(cfg.imu_rate * 1000.0))])
        period = 1.0 / cfg.imu_rate
        jitter = min(0.003, 0.25 * period)
        t_imu_utc = np.cumsum(np.full(int((tt[-1] - tt[0]) / period), period))
        t_imu_utc = tt[0] + t_imu_utc + srng.uniform(-jitter, jitter, t_imu_utc.size)
        t_imu_utc = t_imu_utc[t_imu_utc < tt[-1]]
        n = t_imu_utc.size
        ang = np.stack([np.interp(t_imu_utc, t13, a) for a in ang])
        motion = np.stack([np.interp(t_imu_utc, t13, m) for m in motion])
        noise = srng.standard_normal((3, n))
        gyro = srng.normal(0.0, 2.0, (3, n))
    j = np.minimum(np.searchsorted(tt, t_imu_utc), tt.size - 1)
    f_vec = np.stack([flight.fx[j], np.zeros(j.size), flight.fz[j]]) / G0  # [g], x-y-z frame
    extra = 0.0
    if cfg.body_g != 0.0:
        extra = extra + _body_swing_g(cfg, flight, t_imu_utc)
    if cfg.vib_rel != 0.0 or cfg.vib_ls_g != 0.0:
        extra = extra + _vibration_g(cfg, flight, t_imu_utc, np.hypot(f_vec[0], f_vec[2]))
    if cfg.body_g != 0.0 or cfg.vib_rel != 0.0 or cfg.vib_ls_g != 0.0:
        f_vec = f_vec + extra * f_vec / np.maximum(np.hypot(f_vec[0], f_vec[2]), 1e-6)
    f_s = _rotate(f_vec, ang) + cfg.imu_motion * motion + cfg.imu_noise * noise
    t_sensor = (t_imu_utc - cfg.clock_offset) / rate
    imu = dict(
        t_sensor=t_sensor,
        **dict(zip(("ax", "ay", "az"), f_s, strict=True)),
        **dict(zip(("wx", "wy", "wz"), gyro, strict=True)),
        temperature=np.full(j.size, 25.0),
    )
    return imu, dict(t_sensor=t_sensor_time, tow=tow, week=week), t_imu_utc, f_s


def _vibration_g(
    cfg: FlysightJumpConfig, flight: _Flight, t_utc: np.ndarray, load_g: np.ndarray
) -> np.ndarray:
    """Line and riser vibration at the sensor, along the canopy's pull [g]
    (:class:`FlysightJumpConfig` ``vib_*``): ``vib_rel`` times the load ``load_g`` [g] plus
    the snatch's ring, at ``vib_freq`` from line stretch on, 0 before."""
    t_ls = flight.ts[0] + cfg.delay  # exit + delay
    x = np.asarray(t_utc, float) - t_ls
    after = x >= 0.0
    x = np.clip(x, 0.0, None)
    wave = np.sin(2.0 * math.pi * cfg.vib_freq * x + cfg.vib_phase)
    amp = cfg.vib_rel * load_g + cfg.vib_ls_g * np.exp(-x / cfg.vib_tau)
    return np.where(after, amp * wave, 0.0)


def _truth(
    cfg: FlysightJumpConfig,
    flight: _Flight,
    t_exit: float,
    t_ls: float,
    t_imu_utc: np.ndarray,
    f_s: np.ndarray,
) -> FlysightTruth:
    """What the generator put in: exit and line-stretch times [s], the speeds, air and altitude
    at line stretch, and the recorded IMU peaks [g] about the opening."""
    tt, ug, wg, hh = flight.tt, flight.ug, flight.wg, flight.hh
    i_ls = int(np.searchsorted(tt, t_ls))
    after = (tt >= t_ls) & (tt <= flight.t_full + 10.0)
    sp_g = np.hypot(ug, wg)
    i_floor = int(np.flatnonzero(after)[np.argmin(sp_g[after])])
    fmag = np.sqrt(np.sum(f_s**2, axis=0))
    win = (t_imu_utc >= t_ls - 0.5) & (t_imu_utc <= tt[i_floor])
    spike = (t_imu_utc >= t_ls - 0.5) & (t_imu_utc < t_ls + 0.35)
    main = (t_imu_utc >= t_ls + 0.35) & (t_imu_utc <= tt[i_floor])
    t_sd = t_ls + cfg.t_ep
    i_sd = int(np.searchsorted(tt, t_sd))
    return FlysightTruth(
        t_slider_descent=float(t_sd),
        v0=float(sp_g[i_sd]),
        v0_air=float(np.hypot(flight.us, flight.ws)[int(np.searchsorted(flight.ts, t_sd))]),
        sigma_ep_mean=float(np.mean(ep_drag_area(cfg, np.linspace(0.0, cfg.t_ep, 401)))),
        kind=cfg.kind,
        t_exit=float(t_exit),
        t_line_stretch=float(t_ls),
        t_full=float(flight.t_full),
        t_speed_floor=float(tt[i_floor]),
        v_ff=float(sp_g[i_ls]),
        v_ff_air=float(np.hypot(flight.us, flight.ws)[int(np.searchsorted(flight.ts, t_ls))]),
        density=_isa_density(float(hh[i_ls])),
        altitude_m=float(hh[i_ls]),
        imu_peak_g=float(np.max(fmag[win])),
        imu_main_peak_g=float(np.max(fmag[main])),
        spike_peak_g=float(np.max(fmag[spike])),
        config=_config_dict(cfg),
        imu_rate_hz=float(cfg.imu_rate),
    )


#: Configuration fields added after the default population's truth.json was frozen, with the
#: value that switches each off: left out of the truth when off, so that the default
#: population's files stay byte for byte what they were.
_LATE_FIELDS = {"tau_cd": 0.0, "surge_frac": 1.0, "body_g": 0.0, "body_freq": 1.0,
                "body_phase": 0.0, "imu_rate": IMU_RATE, "vib_rel": 0.0, "vib_freq": 20.0,
                "vib_phase": 0.0, "vib_ls_g": 0.0, "vib_tau": 0.2}  # fmt: skip


def _config_dict(cfg: FlysightJumpConfig) -> dict:
    """The configuration as the truth records it (:data:`_LATE_FIELDS` only when used)."""
    d = asdict(cfg)
    if all(d.get(k, off) == off for k, off in _LATE_FIELDS.items()):
        for k in _LATE_FIELDS:
            d.pop(k, None)
    return d


def _body_swing_g(cfg: FlysightJumpConfig, flight: _Flight, t_utc: np.ndarray) -> np.ndarray:
    """The body swing's extra specific force at the sensor, along the canopy's pull [g]
    (:class:`FlysightJumpConfig` ``body_g``): from the start of slider descent on, 0 before."""
    t_sd = flight.ts[0] + (cfg.delay + cfg.t_ep)  # exit + delay = line stretch
    x = np.clip(np.asarray(t_utc, float) - t_sd, 0.0, None)
    wave = np.sin(2.0 * math.pi * cfg.body_freq * x + cfg.body_phase) - math.sin(cfg.body_phase)
    return cfg.body_g * wave * np.exp(-cfg.body_freq * x)


def ep_drag_area(cfg: FlysightJumpConfig, t_rel) -> np.ndarray:
    """The canopy's drag area during early pressurization at ``t_rel`` s after line stretch
    [m^2]: ``sigma0 (1 + ep_growth t/t_ep)`` less the mid-opening dip (the kernel's, without
    the line oscillation); nan outside [0, t_ep]."""
    t_rel = np.asarray(t_rel, float)
    x = (t_rel - cfg.dip_at) / cfg.dip_width
    grow = 1.0 + cfg.ep_growth * t_rel / cfg.t_ep
    area = cfg.sigma0 * grow * (1.0 - cfg.dip_depth * np.exp(-0.5 * x * x))
    return np.where((t_rel >= 0.0) & (t_rel <= cfg.t_ep), area, np.nan)


def _rotate(v: np.ndarray, ang: np.ndarray) -> np.ndarray:
    """Rotate each column of v (3 x n) by the Euler angles in ang (3 x n) [rad]."""
    a, b, c = ang
    ca, sa, cb, sb, cc, sc = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(c), np.sin(c)
    x, y, z = v
    # rotation about x by a, then y by b, then z by c
    y, z = ca * y - sa * z, sa * y + ca * z
    x, z = cb * x + sb * z, -sb * x + cb * z
    x, y = cc * x - sc * y, sc * x + cc * y
    return np.stack([x, y, z])
