"""The compiled IPM fit (the default of chute.flysight.fit.fit_opening) against the fit through
today's model path (solve_ipm histories interpolated, SciPy's finite differences), which
``model=ipm_model(canopy)`` still selects: equal within the fit's own standard errors, on the
shared FS2 sample, one FS1 log and seeded synthetic jumps."""

import math
from pathlib import Path

import pytest

import chute.flysight.jump as jump_module
from chute.flysight.fit import fit_opening, ipm_model
from chute.flysight.report import analyse_flysight
from chute.flysight.synth.config import random_config
from chute.flysight.synth.generate import generate_jump
from chute.io.flysight_write import write_fs2_sensor, write_fs2_track

DATA = Path(__file__).resolve().parents[1] / "data" / "flysight"


def _reference_fit(*args, model=None, **kw):
    canopy = args[3]
    return fit_opening(*args, model=model or ipm_model(canopy), **kw)


def _both(monkeypatch, track, sensor, **options):
    # the fits are compared, without the description's refit (issue 30 item 1): a threshold
    # on each fit's opening g (+/- DESCRIBED_WITHIN), which two fits equal within their errors
    # can straddle (the FS2 sample on the 0.25 s low-pass basis: K 0.016 and 0.020, sd 0.02,
    # model opening g -21 % and -17 %), so that one is refitted and the other not
    monkeypatch.setattr(jump_module, "DESCRIBED_WITHIN", math.inf)
    new = analyse_flysight(track, sensor, **options).jump.fit
    with monkeypatch.context() as m:
        m.setattr(jump_module, "fit_opening", _reference_fit)
        old = analyse_flysight(track, sensor, **options).jump.fit
    return new, old


#: Floor of the t_ls tolerance [s]. The fit's own sigma_t_ls is not a usable yardstick on
#: jumps with an IMU: the model |f| steps at t_ls (from the free-fall level to the drag of
#: Sigma0), so the finite-difference derivative by t_ls only sees whether an IMU sample lies
#: within the 1e-4 s step, and t_ls_sd comes out at 1e-5..1e-4 s while t_ls is uncertain to
#: tens of ms (both implementations; see the report of issue 20).
T_LS_FLOOR = 0.005


def _check(new, old, tol=0.3):
    """t_ep and K within tol x their standard error (the larger of the two fits'); t_ls within
    tol x its own or T_LS_FLOOR, whichever is larger."""
    assert new.at_bound == old.at_bound
    for name, sig in (("t_ls", "t_ls_sd"), ("t_ep", "t_ep_sd"), ("k", "k_sd")):
        a, b = getattr(new, name), getattr(old, name)
        s = max(getattr(new, sig), getattr(old, sig))
        if name == "t_ls":
            s = max(s, T_LS_FLOOR / tol)
        if not math.isfinite(s):  # at a bound or not identifiable: the value must still agree
            assert a == pytest.approx(b, rel=1e-2, abs=1e-3), name
            continue
        assert abs(a - b) <= tol * s, (name, a, b, s)
        if name != "t_ls":
            assert getattr(new, sig) == pytest.approx(getattr(old, sig), rel=0.1), sig
    assert new.rms == pytest.approx(old.rms, rel=1e-2)


def test_fs2_sample_within_standard_errors(monkeypatch):
    d = DATA / "ssscoring-fs2"
    new, old = _both(
        monkeypatch, d / "TRACK.CSV", d / "SENSOR.CSV", weight="190 lbf", area="120 ft^2"
    )
    _check(new, old)


@pytest.mark.slow
def test_fs1_log_within_standard_errors(monkeypatch):
    new, old = _both(monkeypatch, DATA / "ssscoring-fs1" / "R2_11-00-34.csv", None)
    _check(new, old)


@pytest.mark.parametrize("seed", [12, pytest.param(11, marks=pytest.mark.slow)])
def test_synthetic_jumps_within_standard_errors(monkeypatch, tmp_path, seed):
    jump = generate_jump(random_config(seed))
    write_fs2_track(tmp_path / "TRACK.CSV", jump.gnss)
    write_fs2_sensor(tmp_path / "SENSOR.CSV", jump.imu, jump.time_rows)
    cfg = jump.truth.config
    options = {"weight": f"{cfg['weight']} N", "sigma0": f"{cfg['sigma0']} m^2"}
    options["sigma_f"] = f"{cfg['sigma_f']} m^2"
    new, old = _both(monkeypatch, tmp_path / "TRACK.CSV", tmp_path / "SENSOR.CSV", **options)
    _check(new, old)
