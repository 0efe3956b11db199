"""Synthetic riser-load records of one opening, generated from known IPM parameters.

The trace is built in five layers, on an internal time grid of at least 5 kHz that is then
point-sampled at the requested rate (no anti-alias filter, as a simple data logger would do):

1. **Model force.** The two-stage opening of :func:`chute.core.two_stage.opening_history`:
   early pressurization at Sigma0 for t_ep from v_ff, then the IPM slider descent from Eq. 8's v0
   to Sigma_f, then a fall at constant Sigma_f (glide onset is not modelled). The force the risers
   carry to the payload of mass ``m_p`` is ``m_p (g + a(t))`` with ``a`` the model deceleration;
   with the default ``m_p`` = total mass (canopy mass neglected) this is the drag
   ``rho Sigma v^2 / 2`` of Eq. 1. The drag builds up over ``ramp_time`` after line stretch.
2. **Drag fluctuation.** The model force is multiplied by ``1 + eps(t)``, with ``eps`` an
   Ornstein-Uhlenbeck process (relative rms ``drag_fluctuation``, correlation time
   ``fluctuation_time``): the stochastic cell filling and canopy rocking of the paper's
   "Sample Riser Loads Curves" that drive the lines axially.
3. **Line/riser spring-damper.** The payload hangs on a spring-damper (natural frequency f_n,
   damping ratio zeta) whose canopy end moves with the model. The stretch ``u`` obeys
   ``m_p u'' + c u' + k_s u = F_in(t)`` and the load cells read ``F = k_s u + c u'``: the 4-8 Hz
   oscillation about the model force, up to twice the applied force for an undamped step.
4. **Snatch.** A half-sine force pulse of ``snatch_amplitude`` and ``snatch_duration`` centred at
   line stretch, added to the load-cell reading (the jerk of bringing the canopy and bag to the
   jumper's speed). Time zero of the model (start of early pressurization) is its peak.
5. **Sensor noise.** Gaussian, standard deviation ``noise`` [N], from a seeded
   ``numpy.random.Generator`` (the same generator drives ``eps``).

The truth of the record (K, v0, t_ep, a_max, t_max, ...) is returned with it and written beside
the CSV as ``<name>.truth.json``.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from chute.core.records import frozen_record
from chute.core.results import Result, one_axes
from chute.core.two_stage import ReferenceDeployment, early_pressurization_speed, opening_history
from chute.errors import InputError
from chute.riser.stages import RiserMasses

#: internal integration rate floor [Hz]
INTERNAL_RATE = 5000.0


@dataclass(frozen=True)
class SynthConfig(ReferenceDeployment, RiserMasses):
    """Parameters of one synthetic jump [SI]: its truth, a
    :class:`~chute.core.two_stage.ReferenceDeployment` (``weight``, ``density``, ``v_ff`` at line
    stretch, ``t_ep`` from the snatch peak to the start of slider descent, ``k``, ``sigma0``
    during early pressurization, ``sigma_f``, ``mass``), and these.

    Attributes
    ----------
    payload_mass : float or None  Mass hanging on the risers m_p [kg]; None means the total mass.
    rate : float  Sample rate of the record [Hz].
    noise : float  Sensor noise standard deviation on the total force [N].
    f_n : float  Natural frequency of the line/riser spring-damper [Hz].
    zeta : float  Damping ratio of the spring-damper [-].
    drag_fluctuation : float  Relative rms of the drag fluctuation eps [-].
    fluctuation_time : float  Correlation time of eps [s].
    snatch_amplitude : float or None  Height of the snatch pulse [N]; None means W.
    snatch_duration : float  Duration of the half-sine snatch pulse [s].
    ramp_time : float  Build-up time of the drag after line stretch [s].
    t_pre : float  Record time before the snatch peak [s].
    t_post : float  Record time after the end of slider descent [s].
    hand_switch : bool  Whether to record a hand-switch channel.
    switch_delay : float  Jumper's reaction delay of the hand switch [s].
    seed : int  Seed of the random generator.
    """

    payload_mass: float | None = None
    rate: float = 1000.0
    noise: float = 20.0
    f_n: float = 6.0
    zeta: float = 0.15
    drag_fluctuation: float = 0.02
    fluctuation_time: float = 0.01
    snatch_amplitude: float | None = None
    snatch_duration: float = 0.05
    ramp_time: float = 0.1
    t_pre: float = 0.5
    t_post: float = 1.0
    hand_switch: bool = False
    switch_delay: float = 0.15
    seed: int = 0

    def __post_init__(self) -> None:
        positive = ("weight", "density", "v_ff", "k", "sigma0", "sigma_f", "rate", "f_n")
        for name in positive:
            v = float(getattr(self, name))
            if not (math.isfinite(v) and v > 0.0):
                raise InputError(name, f"must be a finite number > 0, got {v!r}")
        non_negative = (
            "t_ep",
            "noise",
            "zeta",
            "drag_fluctuation",
            "snatch_duration",
            "ramp_time",
            "t_pre",
            "t_post",
            "switch_delay",
        )
        for name in non_negative:
            v = float(getattr(self, name))
            if not (math.isfinite(v) and v >= 0.0):
                raise InputError(name, f"must be a finite number >= 0, got {v!r}")
        if not (self.fluctuation_time > 0.0):
            raise InputError("fluctuation_time", f"must be > 0, got {self.fluctuation_time!r}")
        self.check_payload_mass()
        if isinstance(self.seed, bool) or not isinstance(self.seed, int | np.integer):
            raise InputError("seed", f"must be an integer, got {self.seed!r}")
        if self.seed < 0:
            raise InputError("seed", f"must be >= 0, got {self.seed}")
        if self.zeta >= 1.0:
            raise InputError("zeta", f"must be in [0, 1) for an oscillating line, got {self.zeta}")
        if self.rate < 10.0 or self.rate > 100_000.0:
            raise InputError("rate", f"must be between 10 Hz and 100 kHz, got {self.rate:g} Hz")
        if self.sigma_f <= self.sigma0:
            raise InputError("sigma_f", "must be greater than sigma0")

    @property
    def snatch_force(self) -> float:
        """Snatch pulse height [N]."""
        return self.weight if self.snatch_amplitude is None else float(self.snatch_amplitude)


@frozen_record
class SyntheticJump:
    """A synthetic riser-load record and its truth.

    Attributes
    ----------
    config : SynthConfig  The inputs.
    t : ndarray  Sample times [s] from the start of the record.
    force : ndarray  Total riser force [N].
    switch : ndarray or None  Hand-switch channel (0/1), when recorded.
    model_force : ndarray  Noise- and oscillation-free force m_p (g + a) at the samples [N].
    t_snatch : float  Time of the snatch peak = start of early pressurization [s].
    t_sd : float  Start of slider descent, t_snatch + t_ep [s].
    t_end : float  End of slider descent, t_sd + t_f [s].
    truth : dict  K, v0, t_ep, a_max_g, t_max_s, ... (what the truth JSON holds).
    """

    config: SynthConfig
    t: np.ndarray
    force: np.ndarray
    switch: np.ndarray | None
    model_force: np.ndarray
    t_snatch: float
    t_sd: float
    t_end: float
    truth: dict = field(repr=False)


def _ou_process(n: int, h: float, rms: float, tau: float, rng: np.random.Generator) -> np.ndarray:
    """Stationary Ornstein-Uhlenbeck samples (exact discretization) of rms ``rms``."""
    phi = math.exp(-h / tau)
    shocks = rng.standard_normal(n) * rms * math.sqrt(1.0 - phi * phi)
    shocks[0] = rng.standard_normal() * rms
    from scipy.signal import lfilter

    return lfilter([1.0], [1.0, -phi], shocks)


def _spring_response(t: np.ndarray, f_in: np.ndarray, f_n: float, zeta: float) -> np.ndarray:
    """Load-cell force k_s u + c u' of the spring-damper driven by f_in, from rest."""
    from scipy.signal import lsim

    w = 2.0 * math.pi * f_n
    num = [2.0 * zeta * w, w * w] if zeta > 0 else [w * w]
    _, y, _ = lsim((num, [1.0, 2.0 * zeta * w, w * w]), f_in, t)
    return np.asarray(y, dtype=float)


def model_force_history(cfg: SynthConfig, t_rel: np.ndarray) -> tuple[np.ndarray, dict]:
    """The model's riser force m_p (g + a) at times since the snatch peak [N], and its truth.

    Before 0 the force is 0 (lines slack); the model force is ramped in over ``ramp_time``.
    """
    hist = opening_history(
        cfg.v_ff,
        cfg.t_ep,
        cfg.weight,
        cfg.density,
        cfg.k,
        cfg.sigma0,
        cfg.sigma_f,
        cfg.mass,
        rtol=1e-11,
        n_samples=4001,
    )
    sd = hist.slider_descent
    m, w = cfg.total_mass, cfg.weight
    g = w / m
    a = np.zeros_like(t_rel)
    ep = (t_rel >= 0.0) & (t_rel < cfg.t_ep)
    v_ep = early_pressurization_speed(t_rel[ep], cfg.v_ff, cfg.sigma0, w, cfg.density, m)
    a[ep] = (0.5 * cfg.density * cfg.sigma0 * v_ep**2 - w) / m
    in_sd = (t_rel >= cfg.t_ep) & (t_rel <= cfg.t_ep + sd.t_f_s)
    a[in_sd] = np.interp(t_rel[in_sd] - cfg.t_ep, sd.t, sd.a)
    after = t_rel > cfg.t_ep + sd.t_f_s
    v_after = early_pressurization_speed(
        t_rel[after] - cfg.t_ep - sd.t_f_s, sd.v_f, cfg.sigma_f, w, cfg.density, m
    )
    a[after] = (0.5 * cfg.density * cfg.sigma_f * v_after**2 - w) / m
    force = cfg.m_p * (g + a)
    force[t_rel < 0.0] = 0.0
    if cfg.ramp_time > 0.0:
        ramp = np.clip(t_rel / cfg.ramp_time, 0.0, 1.0)
        force *= 0.5 - 0.5 * np.cos(math.pi * ramp)
    truth = {
        "k": cfg.k,
        "v0_m_s": hist.v0,
        "v_ff_m_s": cfg.v_ff,
        "t_ep_s": cfg.t_ep,
        "a_max_g": sd.a_max_g,
        "t_max_s": sd.t_max_s,
        "t_f_s": sd.t_f_s,
        "v_f_m_s": sd.v_f,
        "a_max_location": sd.a_max_location,
        "r_p": sd.r_p,
        "z0": sd.z0,
    }
    return force, truth


#: Largest internal record (samples of the internal integration grid, ~10 arrays of 8 bytes).
MAX_INTERNAL_SAMPLES = 20_000_000


def synthesize(cfg: SynthConfig) -> SyntheticJump:
    """Generate one synthetic riser-load record from ``cfg`` (see the module docstring)."""
    rng = np.random.default_rng(cfg.seed)
    step = max(1, math.ceil(INTERNAL_RATE / cfg.rate))
    h = 1.0 / (cfg.rate * step)
    _, truth = model_force_history(cfg, np.zeros(1))
    t_total = cfg.t_pre + cfg.t_ep + truth["t_f_s"] + cfg.t_post
    n_out = int(math.floor(t_total * cfg.rate)) + 1
    n_int = (n_out - 1) * step + 1
    if n_int > MAX_INTERNAL_SAMPLES:
        raise InputError(
            "rate",
            f"the record of {t_total:.4g} s would need {n_int:.3g} samples at {cfg.rate:g} Hz "
            f"(internally {cfg.rate * step:g} Hz); at most {MAX_INTERNAL_SAMPLES:.0e}: lower the "
            "rate or shorten t_ep",
        )
    t_int = np.arange(n_int) * h
    t_rel = t_int - cfg.t_pre
    f_model, truth = model_force_history(cfg, t_rel)
    eps = _ou_process(t_int.size, h, cfg.drag_fluctuation, cfg.fluctuation_time, rng)
    f_in = f_model * (1.0 + eps)
    f_cells = _spring_response(t_int, f_in, cfg.f_n, cfg.zeta)
    if cfg.snatch_duration > 0.0:
        half = 0.5 * cfg.snatch_duration
        pulse = np.abs(t_rel) < half
        f_cells[pulse] += cfg.snatch_force * np.cos(math.pi * t_rel[pulse] / cfg.snatch_duration)
    t = t_int[::step]
    force = (
        f_cells[::step] + rng.normal(0.0, cfg.noise, t.size) if cfg.noise > 0 else f_cells[::step]
    )
    t_snatch = cfg.t_pre
    t_sd = t_snatch + cfg.t_ep
    t_end = t_sd + truth["t_f_s"]
    switch = None
    if cfg.hand_switch:
        switch = ((t >= t_sd + cfg.switch_delay) & (t < t_end + cfg.switch_delay)).astype(int)
    truth.update(
        {
            "t_snatch_s": t_snatch,
            "t_sd_start_s": t_sd,
            "t_end_s": t_end,
            "sigma0_m2": cfg.sigma0,
            "sigma_f_m2": cfg.sigma_f,
            "weight_n": cfg.weight,
            "mass_kg": cfg.total_mass,
            "payload_mass_kg": cfg.m_p,
            "density_kg_m3": cfg.density,
            "seed": cfg.seed,
            "config": asdict(cfg),
        }
    )
    return SyntheticJump(
        cfg,
        t,
        np.asarray(force, float),
        switch,
        f_model[::step].copy(),
        t_snatch,
        t_sd,
        t_end,
        truth,
    )


def to_record(jump: SyntheticJump, name: str = "<synthetic>"):
    """The jump as a :class:`chute.io.riser.RiserLoad` (one total-force channel), in memory."""
    from chute.io.riser import RiserLoad

    return RiserLoad(
        t=jump.t,
        force=jump.force,
        channels=("total",),
        channel_forces=jump.force[None, :],
        switch=None if jump.switch is None else jump.switch.astype(bool),
        source=name,
        units={"time": "s", "total": "N"},
    )


def truth_path(csv_path: str | os.PathLike) -> Path:
    """The truth JSON beside a synthetic CSV: ``jump.csv`` -> ``jump.truth.json``."""
    p = Path(csv_path)
    return p.with_name(p.stem + ".truth.json")


def write_synthetic(
    jump: SyntheticJump, path: str | os.PathLike, units: str = "lbf", field: str = "output"
) -> tuple[Path, Path]:
    """Write the record as a riser-load CSV (four risers sharing the load) and its truth JSON.

    The total force is split over four riser channels LF, RF, LR, RR (rear risers 30 %, front
    20 % each, as the rear risers take most of the load during inflation); a reader sums them.

    Returns
    -------
    (csv_path, truth_path)
    """
    from chute.io.atomic import atomic_open
    from chute.io.riser import write_riser_csv

    shares = {"LF": 0.2, "RF": 0.2, "LR": 0.3, "RR": 0.3}
    channels = {name: share * jump.force for name, share in shares.items()}
    csv_path = Path(path)
    write_riser_csv(csv_path, jump.t, channels, units=units, switch=jump.switch, field=field)
    tp = truth_path(csv_path)
    truth = dict(jump.truth)
    truth["units"] = units
    truth["file"] = csv_path.name
    with atomic_open(tp, "w", field=field) as fh:
        json.dump(truth, fh, indent=2)
        fh.write("\n")
    return csv_path, tp


#: SynthConfig attribute -> the keyword of :func:`synth_record` (and ``chute.api.synth``)
_KEYWORDS = {"drag_fluctuation": "fluctuation", "snatch_amplitude": "snatch"}


@dataclass(frozen=True)
class SynthResult(Result):
    """``chute synth OUT.csv``: the synthetic record written, and its truth.

    Attributes
    ----------
    jump : SyntheticJump  The record and its truth.
    file, truth_file : Path  The CSV and the truth JSON written.
    warnings : tuple of str  The scenario's envelope warnings.
    """

    jump: SyntheticJump = field(repr=False)
    file: Path
    truth_file: Path
    warnings: tuple[str, ...] = ()

    def to_dict(self) -> dict:
        """The ``chute synth --json`` object: the truth, the files written and the warnings."""
        return dict(
            self.jump.truth,
            file=str(self.file),
            truth_file=str(self.truth_file),
            warnings=list(self.warnings),
        )

    def to_frame(self):
        """The record: time [s], total riser force [N], the model force [N] (and the switch)."""
        import pandas as pd

        cols = {
            "t_s": self.jump.t,
            "force_n": self.jump.force,
            "model_force_n": self.jump.model_force,
        }
        if self.jump.switch is not None:
            cols["switch"] = self.jump.switch
        return pd.DataFrame(cols)

    def plot(self, ax=None):
        """The synthetic record: riser force and the noise-free model force [N] vs time, the
        snatch, start and end of slider descent marked, on ``ax`` (one Axes; new if None);
        returns the Axes."""
        j = self.jump
        ax = one_axes(ax, figsize=(8.0, 4.5))
        ax.plot(j.t, j.force, lw=0.5, color="0.5", label="riser force (synthetic record)")
        ax.plot(j.t, j.model_force, color="C3", lw=1.4, label="model force m_p (g + a)")
        for t, text in ((j.t_snatch, "snatch"), (j.t_sd, "slider descent"), (j.t_end, "Sigma_f")):
            ax.axvline(t, color="0.3", lw=0.8, ls="--")
            ax.text(t, 1.0, text, transform=ax.get_xaxis_transform(), fontsize="x-small",
                    ha="center", va="bottom")  # fmt: skip
        ax.set_xlabel("record time [s]")
        ax.set_ylabel("riser force [N]")
        ax.set_title(f"synthetic jump {self.file.name}", fontsize="medium", pad=12)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="x-small", loc="upper right")
        return ax


def synth_record(
    out: str | os.PathLike,
    *,
    scenario: dict,
    rate: object,
    noise: object,
    f_n: object,
    zeta: object,
    fluctuation: object,
    snatch: object,
    payload_mass: object,
    seed: int,
    units: str,
    hand_switch: bool,
    switch_delay: object,
) -> SynthResult:
    """Generate one synthetic riser-load jump and write ``out`` and its truth JSON.

    ``scenario``: keywords of :func:`chute.scenario.resolve_inputs` (quantities with units;
    ``v_ff`` and ``t_ep`` give v0 by Eq. 8). The other inputs are quantities with units (``rate``
    [Hz], ``noise`` and ``snatch`` forces, ``f_n`` [Hz], ``switch_delay`` [s], ``payload_mass``)
    or numbers (``zeta``, ``fluctuation``), as :class:`SynthConfig` documents; their defaults are
    those of :func:`chute.api.synth`. Errors name these keywords (``fluctuation``, not
    ``drag_fluctuation``).
    """
    from chute.io.atomic import check_output
    from chute.scenario import resolve_inputs
    from chute.units import parse_dimensionless, parse_mass, parse_quantity, parse_weight

    check_output(out, "output", (".csv",))
    if units not in ("lbf", "N"):
        raise InputError("units", f"must be 'N' or 'lbf', got {units!r}")
    inp = resolve_inputs(**scenario)
    if inp.v_ff is None or inp.t_ep is None:
        raise InputError("v_ff", "synth needs v_ff and t_ep (it computes v0 by Eq. 8)")
    try:
        cfg = SynthConfig.from_inputs(
            inp,
            parse_mass(payload_mass, "payload_mass") if payload_mass else None,
            **inp.values("t_ep", "k"),
            rate=parse_quantity(rate, "rate", "frequency"),
            noise=parse_weight(noise, "noise"),
            f_n=parse_quantity(f_n, "f_n", "frequency"),
            zeta=parse_dimensionless(zeta, "zeta"),
            drag_fluctuation=parse_dimensionless(fluctuation, "fluctuation"),
            snatch_amplitude=parse_weight(snatch, "snatch") if snatch else None,
            hand_switch=hand_switch,
            switch_delay=parse_quantity(switch_delay, "switch_delay", "time"),
            seed=seed,
        )
    except InputError as exc:
        raise InputError(_KEYWORDS.get(exc.field, exc.field), exc.message) from None
    jump = synthesize(cfg)
    csv_path, truth = write_synthetic(jump, out, units=units, field="output")
    return SynthResult(jump, csv_path, truth, tuple(inp.warnings))
