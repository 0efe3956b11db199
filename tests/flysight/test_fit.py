"""chute.flysight.fit: the records of a fit (Measured, StagePriors, FitSamples, OpeningFit's
uncertainties) and the priors' residuals, by hand. The fit's recovery of known parameters is in
test_detect.py, the compiled fit against the reference one in test_fit_compiled.py."""

import warnings
from types import SimpleNamespace

import numpy as np
import pytest

from chute.flysight.fit import (
    FitSamples,
    FixedInputs,
    Measured,
    StageHeldIPM,
    StagePriors,
    _FitProblem,
    fit_samples,
    ipm_model,
)


def test_stage_priors_keep_the_residual_order_and_drop_unusable_ones():
    p = StagePriors.from_dict({"v0": (33.0, 0.5), "t_ls": (100.0, 0.0), "t_peak": (102.0, 0.1)})
    # the residuals' order is NAMES' whatever the order given
    assert p.names() == ("t_peak", "t_ls", "v0")
    assert "t_ls" in p and "t_ep" not in p and bool(p) and not StagePriors()
    u = p.usable()  # t_ls has no uncertainty: not a prior
    assert u.names() == ("t_peak", "v0") and u.v0 == Measured(33.0, 0.5)
    assert u.to_dict() == {"t_peak": {"value": 102.0, "sd": 0.1}, "v0": {"value": 33.0, "sd": 0.5}}
    assert StagePriors(t_ep=Measured(1.0, float("nan"))).usable().names() == ()
    with pytest.raises(ValueError, match="unknown prior 'k'"):
        StagePriors.from_dict({"k": (0.1, 0.01)})


def _problem(priors: StagePriors, k=None) -> _FitProblem:
    z = np.empty(0)
    samples = FitSamples(td=z, vd=z, w_v=z, ti=z, fi=z, f_pre=1.0)
    op = SimpleNamespace(t_deploy=100.0, v_ff=50.0)
    c = FixedInputs(845.0, 1.06, 1.9, 28.0)
    return _FitProblem(
        samples, opening=op, canopy=c, k=k, run_model=None, compiled=None, priors=priors,
        bounds=([0.0, 0.0], [3.0, 6.0]),
    )  # fmt: skip


def test_prior_residuals_by_hand():
    # x = (1 + t_ls - t_deploy, 1 + t_ep, log K): t_ls = 100.3, t_ep = 1.5 against the measured
    # 100.2 +/- 0.05 and 1.6 +/- 0.1: residuals (100.3 - 100.2) / 0.05 = 2, (1.5 - 1.6) / 0.1 = -1
    prob = _problem(StagePriors(t_ls=Measured(100.2, 0.05), t_ep=Measured(1.6, 0.1)), k=0.05)
    r = prob.prior_resid(np.array([[1.3, 2.5], [1.0, 2.6]]))
    assert r == pytest.approx(np.array([[2.0, -1.0], [-4.0, 0.0]]))
    assert prob.unpack([1.3, 2.5]) == pytest.approx((100.3, 1.5, 0.05))
    assert _problem(StagePriors()).prior_resid(np.ones((3, 3))).shape == (3, 0)


def test_fit_samples_cut_the_windows():
    # the GNSS speed up to speed_end, the IMU without imu_exclude and up to imu_end
    from chute.io.flysight_records import ImuRecord

    op = SimpleNamespace(t_deploy=10.0, t_end=14.0, v_ff=50.0, duration=4.0)
    t = np.round(np.arange(0.0, 20.0, 0.2), 10)
    ti = np.round(np.arange(0.0, 20.0, 0.1), 10)
    n = ti.size
    imu = ImuRecord(
        path="x", t=ti, t_sensor=ti, ax=np.zeros(n), ay=np.zeros(n), az=np.ones(n),
        clock_offset=0.0, clock_drift_ppm=0.0, clock_residual_max=0.0, n_time_rows=n,
        leap_seconds=0.0, n_rows=n,
    )  # fmt: skip
    s = fit_samples(
        t, np.full(t.size, 40.0), op, s_acc=None, imu=imu, imu_exclude=(10.0, 10.5),
        speed_end=12.0, n_par=3, imu_end=13.0,
    )  # fmt: skip
    assert s.td.max() <= 12.0 and s.ti.max() <= 13.0
    assert not np.any((s.ti >= 10.0) & (s.ti <= 10.5))
    d = s.to_dict()
    assert list(d) == ["td", "vd", "w_v", "ti", "fi", "f_pre"]
    assert d["f_pre"] == s.f_pre and d["td"] == s.td.tolist()


def test_opening_fit_uncertainties_are_sd_with_deprecated_sigma_aliases():
    from chute.flysight.report import analyse_flysight
    from tests.flysight.test_report import FS2

    f = analyse_flysight(FS2 / "TRACK.CSV", FS2 / "SENSOR.CSV").jump.fit
    for old, new in (("sigma_t_ls", "t_ls_sd"), ("sigma_t_ep", "t_ep_sd"), ("sigma_k", "k_sd"),
                     ("sigma_v0", "v0_sd")):  # fmt: skip
        with pytest.warns(DeprecationWarning, match=new):
            assert getattr(f, old) == getattr(f, new)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert f.k_sd > 0
    # held to the measured stages, named in the residuals' order
    assert f.held_to and list(f.held_to) == [n for n in StagePriors.NAMES if n in f.held_to]


def test_stage_held_ipm_is_the_ipm_at_the_held_stages():
    from chute.flysight.report import analyse_flysight
    from tests.flysight.test_report import FS2

    f = analyse_flysight(FS2 / "TRACK.CSV", FS2 / "SENSOR.CSV").jump.fit
    s = FitSamples(
        td=f.t_data, vd=f.v_data, w_v=np.ones(f.t_data.size), ti=np.empty(0), fi=np.empty(0),
        f_pre=f.f_pre,
    )  # fmt: skip
    held = StageHeldIPM(f, s, t_ls=f.t_ls + 0.05, t_ep=f.t_ep + 0.1, t_ls_sd=0.02, t_ep_sd=0.1)
    g = held.at(0.05, ("a note",), k_sd=0.01)
    # the history is ipm_model's at the held t_ep and the given K; the residuals are its own
    ref = ipm_model(f.canopy)(f.v_ff, f.t_ep + 0.1, 0.05)
    assert np.allclose(g.history.speed(s.td - g.t_ls), ref.speed(s.td - (f.t_ls + 0.05)))
    assert (g.t_ls, g.t_ep, g.k, g.k_sd, g.t_ep_sd) == (
        f.t_ls + 0.05,
        f.t_ep + 0.1,
        0.05,
        0.01,
        0.1,
    )
    assert g.v0 == pytest.approx(ref.v0) and g.at_bound == () and g.notes[-1] == "a note"
    assert g.rms == pytest.approx(np.sqrt(np.mean((g.v_model - s.vd) ** 2)))
    assert not any("bound of its search range" in n for n in g.notes)
