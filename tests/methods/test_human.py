"""HumanSettings (chute.methods.human): the one record of the human-factors settings (the onset
filter's cutoff and the user's limits), and the deprecated keywords it replaces."""

import dataclasses

import numpy as np
import pytest

from chute.core.constants import G0
from chute.methods.human import HumanSettings, human_metrics, model_opening_human


def _ramp():
    """A 0-10 g ramp over 1 s, then a plateau; a fill at constant 50 m/s ending at t = 2 s."""
    t = np.linspace(0.0, 3.0, 3001)
    a = np.clip(t, 0.0, 1.0) * 10.0 * G0
    v = np.full_like(t, 50.0)
    sigma = np.clip(t / 2, 0.0, 1.0) * 10.0
    return t, a, v, sigma


def test_fields_defaults_and_to_dict():
    s = HumanSettings()
    assert (s.onset_filter_hz, s.limit_opening_time_s, s.limit_altitude_loss_m) == (3.0, None, None)
    s = HumanSettings(onset_filter_hz=5.0, limit_opening_time_s=2.5, limit_altitude_loss_m=91.44)
    assert s.to_dict() == {
        "onset_filter_hz": 5.0,
        "limit_opening_time_s": 2.5,
        "limit_altitude_loss_m": 91.44,
    }
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.onset_filter_hz = 1.0  # type: ignore[misc]


def test_settings_reach_the_metrics():
    t, a, v, sigma = _ramp()
    hs = HumanSettings(onset_filter_hz=5.0, limit_opening_time_s=1.5, limit_altitude_loss_m=150.0)
    h = human_metrics(t, a, v=v, sigma=sigma, sigma_f=10.0, human_settings=hs)
    assert h.onset_filter_hz == 5.0
    # opening 2 s at 50 m/s: 100 m lost; the time limit is missed, the altitude limit met
    assert h.limits_dict() == {
        "opening_time_s": {"value": pytest.approx(2.0), "limit": 1.5, "within": False},
        "altitude_loss_m": {"value": pytest.approx(100.0), "limit": 150.0, "within": True},
    }
    # the cutoff is used: a 50 ms rise to 10 g (200 g/s) is smoothed less at 5 Hz than at 3 Hz
    step = np.clip((t - 1.0) / 0.05, 0.0, 1.0) * 10.0 * G0
    h3 = human_metrics(t, step, human_settings=HumanSettings())
    h5 = human_metrics(t, step, human_settings=HumanSettings(onset_filter_hz=5.0))
    assert h3.onset_filter_hz == 3.0
    assert h3.onset_rate_g_s < h5.onset_rate_g_s / 1.3 < 200.0


def test_old_keywords_still_work_with_a_warning():
    t, a, v, sigma = _ramp()
    new = human_metrics(t, a, v=v, sigma=sigma, human_settings=HumanSettings(5.0, 1.5, 150.0))
    with pytest.warns(DeprecationWarning, match="limit_opening_time") as rec:
        old = human_metrics(
            t, a, v=v, sigma=sigma, onset_filter_hz=5.0, limit_opening_time=1.5,
            limit_altitude_loss=150.0,
        )  # fmt: skip
    assert rec[0].filename == __file__  # the warning points at the caller
    assert old == new
    # an old keyword over a record: the keyword wins
    with pytest.warns(DeprecationWarning):
        over = human_metrics(t, a, human_settings=HumanSettings(5.0), limit_opening_time=1.5)
    assert (over.onset_filter_hz, over.limit_opening_time_s) == (5.0, 1.5)
    with pytest.raises(TypeError, match="limit_opening"):
        human_metrics(t, a, limit_opening=1.5)


def test_model_opening_human_and_results_take_the_record():
    from chute.simulation import simulate

    sim = simulate()
    hs = HumanSettings(limit_opening_time_s=0.1)
    h = sim.human(human_settings=hs)
    assert h.limit_opening_time_s == 0.1
    assert h.limits_dict()["opening_time_s"]["within"] is False
    with pytest.warns(DeprecationWarning):
        assert sim.human(limit_opening_time=0.1) == h
    i, s = sim.inputs, sim.solution
    direct = model_opening_human(
        i.params, i.v_ff, i.t_ep, s.t, s.v, s.a, s.sigma, human_settings=hs
    )
    assert direct == h
    with pytest.warns(DeprecationWarning):
        assert (
            model_opening_human(
                i.params, i.v_ff, i.t_ep, s.t, s.v, s.a, s.sigma, limit_opening_time=0.1
            )
            == h
        )


def test_study_compare_takes_the_record_and_the_old_keywords():
    from chute.scenario import resolve_inputs
    from chute.studies.compare import compare

    inputs = resolve_inputs()
    c = compare(
        inputs, human_settings=HumanSettings(onset_filter_hz=5.0, limit_altitude_loss_m=1.0)
    )
    assert c.human.onset_filter_hz == 5.0
    assert c.human.limits_dict()["altitude_loss_m"]["within"] is False
    with pytest.warns(DeprecationWarning, match="compare"):
        old = compare(inputs, onset_filter_hz=5.0, limit_altitude_loss=1.0)
    assert old.human == c.human
