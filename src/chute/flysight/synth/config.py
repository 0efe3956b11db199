"""Configuration of a synthetic FlySight jump: FlysightJumpConfig and random_config.

The parameters of one jump (jumper, canopy, opening stages, GNSS and IMU artefacts, clocks) and
the seeded draw of them from ranges typical of sport openings. What each parameter does is in
:mod:`chute.flysight.synth.generate` (the generator).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: Start of the generated log (UTC POSIX): 2025-06-01T15:00:00Z (an arbitrary date).
LOG_START_POSIX = 1748790000.0

#: FlySight 2 IMU period [s] (about 13 Hz, as on the shared SENSOR.CSV: older firmware).
IMU_PERIOD = 0.0769
#: The default IMU rate [Hz] (1 / IMU_PERIOD, 13.0 Hz); newer FlySight 2 firmware logs 416 Hz.
IMU_RATE = 1.0 / IMU_PERIOD
#: IMU rates the generator accepts [Hz].
IMU_RATE_RANGE = (5.0, 2000.0)


@dataclass(frozen=True)
class FlysightJumpConfig:
    """Parameters of one synthetic FlySight jump [SI]. Build it with :func:`random_config`.

    Attributes
    ----------
    kind : str  ``"free_fall"`` or ``"hop_and_pop"``.
    weight : float  Exit weight [N].
    sigma0, sigma_f : float  Drag areas of early pressurization and full inflation [m^2].
    k : float  Spreading-rate constant K of Eq. 6 [-].
    t_ep : float  Early-pressurization time [s].
    cda_jumper : float  Jumper's drag area in free fall [m^2].
    cda_pc : float  Pilot chute and bag drag area before line stretch [m^2].
    pc_jerk_g : float  Height of the three jerks of pilot-chute inflation and bag lift [g]
        (real logs show |f| bumps of 0.5-1.5 g in the second before line stretch).
    t_pc : float  Pilot-chute throw to line stretch [s].
    delay : float  Exit to line stretch [s].
    airspeed_exit : float  Aircraft airspeed at exit [m/s].
    wind : float  Horizontal wind along the track [m/s].
    heading : float  Track heading [rad] (splits x into north and east).
    exit_altitude : float  Exit altitude MSL [m].
    snatch_g : float  Height of the snatch spike [g].
    snatch_duration : float  Its duration [s].
    hdip : float  Depth of the horizontal-speed dip at line stretch [m/s].
    dip_depth : float  Fraction of Sigma0 lost in the mid-opening dip [-].
    dip_at, dip_width : float  Its centre after line stretch and its width [s].
    osc_rel, osc_freq : float  Line oscillation: relative amplitude [-] and frequency [Hz].
    sigma_glide, glide_ratio, tau_glide : float  Flying canopy drag area [m^2], L/D [-] and the
        time constant of the surge [s].
    gnss_rate : float  GNSS rate [Hz] (5 or 10).
    gnss_tau : float  Receiver filter time constant [s].
    s_acc : float  GNSS speed accuracy in steady flight [m/s].
    n_startup : int  Poor-accuracy rows at the start of the log.
    n_malformed : int  Rows with a malformed timestamp.
    imu_noise : float  IMU noise per axis [g].
    imu_motion : float  RMS of the jumper's own body motion seen by the IMU per axis [g]
        (correlated over ~0.2 s; real free-fall logs scatter by 0.1-0.3 g about 1 g).
    clock_offset : float  UTC minus sensor time [s].
    clock_drift_ppm : float  Sensor clock rate error [ppm].
    time_outlier : float  Error of the outlying $TIME row [s].
    ride : float  Log time in the aircraft before exit [s].
    seed : int  Seed of the noise generator.
    ep_growth : float  Relative growth of the canopy's drag area over early pressurization [-]:
        Sigma rises linearly from ``sigma0`` at line stretch to ``sigma0 (1 + ep_growth)`` at
        the start of slider descent, which goes on from there at that rate (0: the IPM's
        constant Sigma0, the default population's).
    tau_cd : float  Time constant of the canopy's drag coefficient falling from its value at
        full inflation (the paper's C_D(t_f) = 2-3) to the flying canopy's, as it starts to
        glide [s]; 0 (the default population's): the drag area relaxes from Sigma_f to
        ``sigma_glide`` with ``tau_glide`` instead.
    surge_frac : float  With ``tau_cd`` > 0: the flying canopy's drag and lift right after that
        fall, relative to the steady glide's [-] (the canopy surges ahead, pitched down, the
        jumper swinging under it); they settle to the glide's over ``tau_glide`` (a smooth
        step, 3x^2 - 2x^3: brakes set, the swing damped), so the speed approaches the steady
        glide over several seconds.
    body_g, body_freq, body_phase : float  The jumper's body swinging up under the canopy from
        the start of slider descent, as the sensor sees it: an extra specific force along the
        canopy's pull of ``body_g sin(2 pi body_freq t' + body_phase) exp(-body_freq t')``
        [g, Hz, rad] (t' from the start of slider descent), the tangential and centripetal
        acceleration of a sensor ~0.5 m from the harness' pivot; the flight itself (the GNSS)
        is unchanged. 0 (the default population's): none.
    imu_rate : float  IMU sample rate [Hz] (default :data:`IMU_RATE`, 13 Hz, the older FlySight 2
        firmware's; newer firmware logs 416 Hz). The rate changes only how the sensor samples the
        jump: the same configuration is the same physical jump at every rate.
    vib_rel, vib_freq, vib_phase : float  Line and riser vibration at the sensor (an assumption:
        no real 416 Hz log was at hand to measure it): from line stretch on, an extra specific
        force along the canopy's pull of ``vib_rel |f| sin(2 pi vib_freq t' + vib_phase)``
        [-, Hz, rad] (``|f|`` the canopy's load at the sensor, t' from line stretch), so it is
        strongest at the main peak; plus the lines ringing after the snatch, ``vib_ls_g
        exp(-t'/vib_tau) sin(2 pi vib_freq t' + vib_phase)`` [g, s]. A 13 Hz sampler sees it
        too, aliased (no anti-alias filter is modelled). 0 (the default population's): none.
    vib_ls_g, vib_tau : float  See ``vib_rel``.
    """

    kind: str
    weight: float
    sigma0: float
    sigma_f: float
    k: float
    t_ep: float
    cda_jumper: float
    cda_pc: float
    pc_jerk_g: float
    t_pc: float
    delay: float
    airspeed_exit: float
    wind: float
    heading: float
    exit_altitude: float
    snatch_g: float
    snatch_duration: float
    hdip: float
    dip_depth: float
    dip_at: float
    dip_width: float
    osc_rel: float
    osc_freq: float
    sigma_glide: float
    glide_ratio: float
    tau_glide: float
    gnss_rate: float
    gnss_tau: float
    s_acc: float
    n_startup: int
    n_malformed: int
    imu_noise: float
    imu_motion: float
    clock_offset: float
    clock_drift_ppm: float
    time_outlier: float
    ride: float
    seed: int
    ep_growth: float = 0.0
    tau_cd: float = 0.0
    surge_frac: float = 1.0
    body_g: float = 0.0
    body_freq: float = 1.0
    body_phase: float = 0.0
    imu_rate: float = IMU_RATE
    vib_rel: float = 0.0
    vib_freq: float = 20.0
    vib_phase: float = 0.0
    vib_ls_g: float = 0.0
    vib_tau: float = 0.2


#: Named populations of :func:`random_config`.
POPULATIONS = ("default", "real")


def random_config(
    seed: int,
    kind: str | None = None,
    canopy_seed: int | None = None,
    population: str = "default",
) -> FlysightJumpConfig:
    """A jump drawn from ranges typical of sport openings (9-cell 120 ft^2, ~190 lbf).

    Parameters
    ----------
    seed : int  Seed of the ``numpy.random.Generator`` that draws the parameters (and, through
        ``FlysightJumpConfig.seed``, the noise).
    kind : str, optional  Force ``"free_fall"`` or ``"hop_and_pop"`` (default: 60/40 at random).
    canopy_seed : int, optional  Draw the jumper and canopy (weight, S, Sigma0, Sigma_f, K) from
        this seed instead: jumps with the same ``canopy_seed`` are one jumper on one canopy
        (a population to predict from a reference jump), differing in everything else.
    population : str  ``"default"`` (the ranges above, the IPM's constant Sigma0) or
        ``"real"`` (:func:`real_config`: built to issue 21's statistics of 49 real free falls).
    """
    if population == "real":
        return real_config(seed, kind, canopy_seed)
    if population != "default":
        raise ValueError(f"unknown population {population!r}; choose one of {POPULATIONS}")
    rng = np.random.default_rng(seed)
    if kind is None:
        kind = "free_fall" if rng.random() < 0.6 else "hop_and_pop"
    crng = rng if canopy_seed is None else np.random.default_rng([canopy_seed, 7])
    area = 120.0 * 0.09290304 * crng.uniform(0.9, 1.1)  # S [m^2]
    weight = crng.uniform(160.0, 220.0) * 4.4482216152605
    rho_ref = 1.06
    v_term = rng.uniform(47.0, 57.0)  # free-fall speed at about 1.5 km
    sigma0 = area * crng.uniform(0.09, 0.14)
    sigma_f = area * crng.uniform(2.2, 2.8)
    k = float(np.exp(crng.uniform(np.log(0.005), np.log(0.06))))
    return FlysightJumpConfig(
        kind=kind,
        weight=weight,
        sigma0=sigma0,
        sigma_f=sigma_f,
        k=k,
        t_ep=rng.uniform(0.3, 1.8),
        cda_jumper=2.0 * weight / (rho_ref * v_term**2),
        **_exit_draws(rng, kind),
        snatch_g=rng.uniform(0.3, 1.5),
        snatch_duration=rng.uniform(0.08, 0.2),
        hdip=rng.uniform(1.0, 4.0),
        dip_depth=rng.uniform(0.0, 0.9),
        dip_at=rng.uniform(0.2, 0.6),
        dip_width=rng.uniform(0.15, 0.4),
        osc_rel=rng.uniform(0.05, 0.25),
        osc_freq=rng.uniform(4.0, 8.0),
        sigma_glide=rng.uniform(3.0, 4.5),
        glide_ratio=rng.uniform(2.0, 3.0),
        tau_glide=rng.uniform(0.6, 1.5),
        **_log_draws(rng),
    )


FT2 = 0.09290304
LBF = 4.4482216152605


def _exit_draws(rng: np.random.Generator, kind: str) -> dict:
    """The exit of a jump, drawn alike in every population (and in this order): the pilot
    chute, the delay, the aircraft's airspeed, the wind, the heading and the exit altitude."""
    return dict(
        cda_pc=rng.uniform(0.02, 0.12),
        pc_jerk_g=rng.uniform(0.3, 1.5),
        t_pc=rng.uniform(0.4, 1.0),
        delay=rng.uniform(25.0, 55.0) if kind == "free_fall" else rng.uniform(1.5, 5.0),
        airspeed_exit=rng.uniform(35.0, 45.0),
        wind=rng.uniform(-8.0, 8.0),
        heading=rng.uniform(0.0, 2.0 * math.pi),
        exit_altitude=rng.uniform(3500.0, 4200.0)
        if kind == "free_fall"
        else rng.uniform(1200.0, 1800.0),
    )


def _log_draws(rng: np.random.Generator) -> dict:
    """The logger's artefacts, drawn alike in every population (and in this order): GNSS rate,
    filter and accuracy, start-up and malformed rows, IMU noise and motion, the sensor clock, the
    ride to altitude and the noise seed."""
    return dict(
        gnss_rate=5.0 if rng.random() < 0.5 else 10.0,
        gnss_tau=rng.uniform(0.05, 0.2),
        s_acc=rng.uniform(0.2, 0.5),
        n_startup=int(rng.integers(5, 40)),
        n_malformed=int(rng.integers(0, 4)),
        imu_noise=rng.uniform(0.01, 0.04),
        imu_motion=rng.uniform(0.03, 0.15),
        clock_offset=LOG_START_POSIX - rng.uniform(10.0, 30000.0),
        clock_drift_ppm=rng.uniform(-30.0, 30.0),
        time_outlier=rng.choice([-1.0, 1.0]) * rng.uniform(0.8, 1.2),
        ride=rng.uniform(15.0, 40.0),
        seed=int(rng.integers(0, 2**31)),
    )


def real_config(
    seed: int, kind: str | None = None, canopy_seed: int | None = None
) -> FlysightJumpConfig:
    """A jump of the "real-like" population: issue 21's 49 real FlySight 2 free falls, and issue
    30's statistics of one jumper on one canopy.

    What differs from :func:`random_config` is which physical parameters scatter from jump to
    jump, and by how much, and the parts of the forward model that only this population
    switches on, so that the jumps measured by the detection and
    :func:`chute.flysight.stages.measure_stages` reproduce the issues' distributions (median,
    p10-p90, correlations; tests/flysight/test_synth_real_population.py):

    - **early pressurization ends at a speed, not after a time**: the slider, held up at the
      canopy by the relative wind on it, starts down once the airspeed has fallen to a release
      speed, and not before the cells have had 0.6-1.0 s to pressurize (at most 3.2 s): t_ep is
      computed from it (:func:`_release_time`). The issue's speed just before the main peak,
      29-35 m/s across v_ff of 36-52 m/s, is what says so (a t_ep drawn on its own carries
      v_ff's scatter into v0); it also makes the peak follow v_ff only weakly;
    - **the release speed follows the line-stretch speed in part** (issue 30: r(v0, v_ff) =
      0.66, v0 30 +/- 4.7 m/s on one canopy): ``RELEASE_SPEED + RELEASE_SLOPE (v_ls -
      RELEASE_V_REF)`` (32 m/s at 48 m/s, slope 0.25) with a pack job's scatter (sd 3.6 m/s,
      slider position, grommets, how the cells were folded), clipped to 18-45 m/s. Physically
      the slider starts down once the cells have filled enough to spread it, and filling takes a
      filling distance as much as a time: over a fixed distance under a drag ~ V^2 the speed
      falls by a fixed *fraction* (slope 1, v0/v_ff fixed), while a slider released by the wind
      load alone would release at one speed (slope 0); the data sit in between;
    - **the slider regulates the opening** (issue 30: r(smoothed main peak, v0) = 0.30 only,
      r(smoothed peak, log K) = 0.03): a slider released at a higher airspeed is held up harder
      by the wind on it, so the canopy spreads more slowly for the speed it sees, K x
      ``(v_sd / 32 m/s)^-2.5``, and the canopy starts to fly (C_D falls) at a smaller
      spread, Sigma_f x ``(v_sd / 32 m/s)^-2`` x ``exp(-0.2 z)`` (v_sd the speed the slider
      does start down at; z the pack job's part of the release speed, in sd): what a slider is for, an opening load that depends on
      the speed much less than v^2 would. On top, the pack job scatters K by x/÷ 1.35 and
      Sigma_f by x/÷ 1.1 from jump to jump on one canopy (Sigma_f kept within 0.35-1.2 S).
      These exponents are assumptions chosen to reproduce the issue's correlations, not
      measured on a canopy;
    - the early-pressurization drag area *grows* as the canopy pressurizes, from 3.9-6.1 % of
      S at line stretch, by 0.5-1.1 of it per second x (v_term / 49.5): the inflow that fills
      the cells grows with the speed (a constant filling distance, as round canopies show); it
      holds |f| on a plateau near 1.7 g while the speed falls almost linearly (a constant
      Sigma0 would make |f| fall with v^2);
    - **K** of the canopy is the catalog's Sabre 150 value (0.08) at the median and scatters
      log-normally across canopies (x/÷ 1.8 at one sigma: slider, fabric); the slider descent
      ends (the canopy starts to fly) at Sigma_f = 0.55-0.8 S at the median release speed, the
      drag of a canopy spread but not yet flying (C_D well under the paper's round canopies'
      2-3): a short, sharp main rise (0.2-0.6 s);
    - **surge to glide** (``tau_cd``, ``surge_frac``): C_D falls within 0.25-0.5 s of full
      inflation (the canopy pitching forward to fly; the issue's main peak is ~0.5 s wide), the
      canopy surges at 15-30 % of the glide's force and settles to a braked glide (drag area
      5-7 m^2) over 8-14 s: the speed drifts down for seconds after the peak;
    - **body swing** at the sensor (``body_g`` 0-1.2 g, 1-2 Hz, random phase): the load the
      IMU's |f| sees at the narrow peak is not the canopy's alone;
    - **line and riser vibration** at the sensor (``vib_*``, an assumption: 10-40 Hz, 2-8 % of
      the load, a 0.1-0.4 g ring after the snatch decaying in 0.1-0.3 s): what a 416 Hz IMU
      (``FlysightJumpConfig.imu_rate``) adds to the raw maximum; the 13 Hz IMU sees it aliased;
    - **body position**: most jumpers fall at 46-54 m/s, a quarter slower (30-45 m/s: a flatter,
      wider position, a bigger suit), the issue's left tail of v_ff;
    - the line oscillation is larger than the default population's (10-30 %): the main peak's
      raw height over its smoothed one (the issue's 3.78 g raw over 2.76 g smoothed).

    Every draw of round 2 comes in its order (the release speed's scatter as a standard normal
    where round 2 drew the release speed); the draws added since come after them.

    Measured. Round 2's ranges were chosen on seeds 5000-5599; issue 30's (the release speed's
    slope and scatter, the slider's regulation, the pack job's scatter, the vibration, Sigma0's
    range lowered by 13 %, t_ep at most 3.2 s) on the same seeds 5000-5599 for issue 21's
    statistics and on the canopies 5000, 5100, ..., 5500 (80 jumps each, the kind at random)
    for issue 30's. Tuning: issue 21's nine within the test's tolerances; one canopy (mean of
    six) r(opening g, v_ff) 0.30, r(v0, v_ff) 0.68, v0 29.8 m/s (sd 4.0), r(smoothed peak, v0)
    0.22, r(smoothed peak, log K) -0.03. Held out, measured afterwards, unchanged: on seeds
    1000-1059 issue 21's plateau level runs low (median 1.61 g vs 1.73), on 3000-3119 the raw
    peak's and the peak-after-drop's p90 run high (4.97 g vs 4.54, 3.57 s vs 3.12), the rest
    within; the canopies 7000-7200 and 8000-8200 give r(opening g, v_ff) 0.38, r(v0, v_ff) 0.71,
    v0 29.6 m/s (sd 4.0), r(smoothed peak, v0) 0.27, r(smoothed peak, log K) -0.07.

    Parameters as :func:`random_config` (``canopy_seed``: jumper and canopy shared).
    """
    rng = np.random.default_rng([seed, 21])
    if kind is None:
        kind = "free_fall" if rng.random() < 0.6 else "hop_and_pop"
    crng = rng if canopy_seed is None else np.random.default_rng([canopy_seed, 21, 7])
    area = 150.0 * FT2 * crng.uniform(0.9, 1.1)  # S [m^2]
    weight = crng.uniform(165.0, 215.0) * LBF
    rho_ref = 1.06
    slow = rng.random() < 0.25
    v_term = rng.uniform(30.0, 45.0) if slow else float(np.clip(rng.normal(49.5, 2.0), 46.0, 56.0))
    k_canopy = float(np.exp(crng.normal(np.log(0.08), 0.6)))
    sigma0 = area * rng.uniform(0.039, 0.061)
    sigma_f = area * crng.uniform(0.55, 0.8)
    # the pack job's part of the airspeed at which the slider starts down [-]
    z_release = float(rng.normal(0.0, 1.0))
    cda_jumper = 2.0 * weight / (rho_ref * v_term**2)
    d = dict(
        **_exit_draws(rng, kind),
        snatch_g=rng.uniform(0.2, 1.6),
        snatch_duration=rng.uniform(0.08, 0.25),
        hdip=rng.uniform(1.0, 4.0),
        dip_depth=rng.uniform(0.0, 0.6),
        dip_at=rng.uniform(0.2, 0.6),
        dip_width=rng.uniform(0.1, 0.3),
        osc_rel=rng.uniform(0.1, 0.3),
        osc_freq=rng.uniform(4.0, 8.0),
        sigma_glide=rng.uniform(5.0, 7.0),
        glide_ratio=rng.uniform(2.0, 3.0),
        tau_glide=rng.uniform(8.0, 14.0),
        **_log_draws(rng),
    )
    # a faster jumper's canopy fills faster (the inflow grows with the speed): the relative
    # growth of the drag area per second of early pressurization [1/s]
    growth_rate = 0.5 * rng.uniform(1.0, 2.2) * (v_term / 49.5)
    late = dict(
        tau_cd=rng.uniform(0.25, 0.5),
        surge_frac=rng.uniform(0.15, 0.3),
        body_g=rng.uniform(0.0, 1.2),
        body_freq=rng.uniform(1.0, 2.0),
        body_phase=rng.uniform(0.0, 2.0 * math.pi),
    )
    # the cells need 0.6-1.0 s to pressurize, however fast the speed falls [s]
    t_min = rng.uniform(0.6, 1.0)
    # drawn last, so that every earlier draw of a seed is what it was in round 2
    z_pack_k = float(rng.normal(0.0, 1.0))
    z_pack_f = float(rng.normal(0.0, 1.0))
    # line and riser vibration (an assumption, FlysightJumpConfig's vib_*): 10-40 Hz, a few
    # percent of the load along the pull, and a ring of 0.1-0.4 g after the snatch
    vib = dict(
        vib_rel=rng.uniform(0.02, 0.08),
        vib_freq=rng.uniform(10.0, 40.0),
        vib_phase=rng.uniform(0.0, 2.0 * math.pi),
        vib_ls_g=rng.uniform(0.1, 0.4),
        vib_tau=rng.uniform(0.1, 0.3),
    )
    v_ls = _line_stretch_speed(d, kind, v_term)
    v_release = float(
        np.clip(
            RELEASE_SPEED + RELEASE_SLOPE * (v_ls - RELEASE_V_REF) + RELEASE_SPEED_SD * z_release,
            RELEASE_RANGE[0],
            RELEASE_RANGE[1],
        )
    )
    t_ep, v_sd = _release_time(
        d, kind, weight, v_term, cda_jumper, sigma0, growth_rate=growth_rate,
        v_release=v_release, t_min=t_min, t_max=T_EP_MAX,
    )  # fmt: skip
    # the slider regulates: released faster, it is held up harder by the wind on it and the
    # canopy spreads more slowly for the speed it sees (Eq. 6's K falls with the release speed)
    # (v_sd: the speed the slider does start down at, v_release unless t_min or t_max binds)
    k = k_canopy * (v_sd / RELEASE_SPEED) ** -K_RELEASE_EXPONENT
    k = float(k * math.exp(K_PACK_SD * z_pack_k))
    # how far this canopy spreads before it flies scatters from jump to jump (pack job)
    sigma_f = sigma_f * (v_sd / RELEASE_SPEED) ** -SIGMA_F_RELEASE_EXPONENT
    sigma_f = sigma_f * math.exp(SIGMA_F_PACK_SD * z_pack_f - SIGMA_F_SLIDER * z_release)
    sigma_f = float(np.clip(sigma_f, SIGMA_F_RANGE[0] * area, SIGMA_F_RANGE[1] * area))
    return FlysightJumpConfig(
        kind=kind,
        weight=weight,
        sigma0=sigma0,
        sigma_f=sigma_f,
        k=k,
        t_ep=t_ep,
        cda_jumper=cda_jumper,
        ep_growth=growth_rate * t_ep,
        **d,
        **late,
        **vib,
    )


#: Median airspeed at which the real-like population's slider starts down [m/s] (issue 21: ~32
#: m/s just before the main peak), and its jump-to-jump spread (slider, grommets, pack job)
#: [m/s].
RELEASE_SPEED = 32.0
RELEASE_SPEED_SD = 3.6
#: The longest early pressurization of the real-like population [s] (the cells are pressurized
#: by then, whatever the speed).
T_EP_MAX = 3.2
#: How the release speed follows the speed at line stretch [-] (1: the speed falls by a fixed
#: fraction before release, a fixed filling distance; 0: a fixed release speed), about the
#: line-stretch speed RELEASE_V_REF [m/s], and the range it is clipped to [m/s].
RELEASE_SLOPE = 0.25
RELEASE_V_REF = 48.0
RELEASE_RANGE = (18.0, 45.0)
#: The slider's regulation of the spreading: K ~ (v_release / RELEASE_SPEED)^-K_RELEASE_EXPONENT
#: [-], and the pack job's jump-to-jump scatter of K about it (log-normal sd) [-].
K_RELEASE_EXPONENT = 2.5
K_PACK_SD = 0.3
#: The pack job's jump-to-jump scatter of Sigma_f on one canopy (log-normal sd) [-].
SIGMA_F_PACK_SD = 0.1
SIGMA_F_RELEASE_EXPONENT = 2.0
SIGMA_F_SLIDER = 0.2
#: The range Sigma_f is clipped to, as fractions of the canopy's area S [-].
SIGMA_F_RANGE = (0.35, 1.2)


def _line_stretch_speed(d: dict, kind: str, v_term: float) -> float:
    """The airspeed at line stretch that :func:`_release_time` starts from [m/s] (free fall: the
    terminal speed ``v_term`` [m/s] at the density of the deployment altitude, estimated from
    the exit altitude and the delay; hop-and-pop: the speed after the delay)."""
    from chute.core.atmosphere import isa_density

    g = 9.80665
    if kind == "free_fall":
        h_ls = d["exit_altitude"] - v_term * max(d["delay"] - 5.0, 0.0)
        return v_term * math.sqrt(1.06 / float(isa_density(max(h_ls, 0.0))))
    v_z = v_term * math.tanh(g * d["delay"] / v_term)
    return math.hypot(v_z, d["airspeed_exit"] * math.exp(-d["delay"] / 3.0))


def _release_time(
    d: dict,
    kind: str,
    weight: float,
    v_term: float,
    cda_jumper: float,
    sigma0: float,
    *,
    growth_rate: float,
    v_release: float,
    t_min: float,
    t_max: float,
) -> tuple[float, float]:
    """The early-pressurization time of a real-like jump [s], and the airspeed then [m/s]
    (``v_release``, or more or less when ``t_min`` or ``t_max`` binds): from line stretch until the
    airspeed has fallen to ``v_release`` [m/s] (the slider, held up by the relative wind on
    it, starts down), at least ``t_min`` and at most ``t_max`` [s].

    The speed is integrated (5 ms Euler steps) along a vertical path under the jumper's drag
    area ``cda_jumper`` plus the canopy's, ``sigma0 (1 + growth_rate t)`` [m^2, 1/s] less the
    mid-opening dip of ``d``, from the free-fall speed ``v_term`` [m/s] at the ISA density of
    the deployment altitude (estimated from the exit altitude and the delay; a hop-and-pop
    starts from its speed after the delay). The generator's flight differs a little (path
    angle, snatch, line oscillation): the truth's v0 is within ~1 m/s of ``v_release``.
    """
    from chute.core.atmosphere import isa_density

    g = 9.80665
    if kind == "free_fall":
        h_ls = d["exit_altitude"] - v_term * max(d["delay"] - 5.0, 0.0)
        rho = float(isa_density(max(h_ls, 0.0)))
        v = v_term * math.sqrt(1.06 / rho)
    else:
        rho = float(isa_density(d["exit_altitude"]))
        v_z = v_term * math.tanh(g * d["delay"] / v_term)
        v = math.hypot(v_z, d["airspeed_exit"] * math.exp(-d["delay"] / 3.0))
    q = 0.5 * rho / (weight / g)
    dt, t = 0.005, 0.0
    while t < t_max:
        if v <= v_release and t >= t_min:
            return t, v
        x = (t - d["dip_at"]) / d["dip_width"]
        dip = 1.0 - d["dip_depth"] * math.exp(-0.5 * x * x)
        v += (g - q * (cda_jumper + sigma0 * (1.0 + growth_rate * t) * dip) * v * v) * dt
        t += dt
    return t_max, v
