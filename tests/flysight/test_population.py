"""chute.flysight.population: a folder of jumps; the reference workflow's skill on the
opening-g basis against its baselines, and the run settings record."""

from pathlib import Path

import numpy as np
import pytest

from chute.errors import InputError


def test_reference_skill_on_the_opening_g_basis():
    # three predicted jumps on the reference's basis (one on another basis is left out): the
    # model's errors, the mean of the others and 1 + (g_ref - 1)(v_ff / v_ff_ref)^2, by hand
    from chute.flysight.population import _opening_g_skill

    b = "imu_raw_main_peak"
    ref = {"file": "r", "opening_g": 3.0, "model_opening_g": 3.3, "opening_g_basis": b}
    ref["v_ff_m_s"] = 40.0
    preds = [
        {"file": "a", "opening_g": 2.0, "model_opening_g": 2.5, "v_ff_m_s": 40.0},
        {"file": "b", "opening_g": 4.0, "model_opening_g": 3.5, "v_ff_m_s": 20.0},
        {"file": "c", "opening_g": 3.0, "model_opening_g": 3.1, "v_ff_m_s": 40.0},
        {"file": "d", "opening_g": 9.0, "model_opening_g": 1.0, "v_ff_m_s": 40.0},
    ]
    for p in preds[:3]:
        p["opening_g_basis"] = b
    preds[3]["opening_g_basis"] = "gnss_specific_force"
    pop = [ref] + preds
    out = _opening_g_skill(ref, preds, pop)
    assert out["n"] == 3 and out["opening_g_basis"] == b
    assert out["model"]["median_abs_error_g"] == pytest.approx(0.5)
    assert out["model"]["mean_error_g"] == pytest.approx((0.5 - 0.5 + 0.1) / 3)
    # others on the basis: a -> mean(3, 4, 3), b -> mean(3, 2, 3), c -> mean(3, 2, 4)
    loo = np.array([10 / 3, 8 / 3, 3.0]) - np.array([2.0, 4.0, 3.0])
    assert out["baseline_mean_of_others"]["median_abs_error_g"] == pytest.approx(
        np.median(np.abs(loo))
    )
    scaled = np.array([3.0, 1.0 + 2.0 * 0.25, 3.0]) - np.array([2.0, 4.0, 3.0])
    assert out["baseline_v_ff_squared"]["mean_abs_error_g"] == pytest.approx(
        np.mean(np.abs(scaled))
    )
    assert out["reference_model_over_measured"] == pytest.approx(1.1)
    # the model's 0.5 g against the mean of the others' 4/3 g and the v_ff^2 scaling's 1.0 g
    assert out["beats_both_baselines"] is True
    worse = [{**p, "model_opening_g": p["opening_g"] + 1.5} for p in preds]
    assert _opening_g_skill(ref, worse, [ref] + worse)["beats_both_baselines"] is False
    assert _opening_g_skill({**ref, "opening_g_basis": None}, preds, pop)["n"] == 0


def test_run_settings_record():
    from chute.flysight.population import RunSettings

    r = RunSettings(workers=2, scheduler="tcp://h:8786")
    assert r.to_dict() == {
        "workers": 2, "progress": False, "scheduler": "tcp://h:8786", "timeout_s": 30.0,
    }  # fmt: skip
    assert RunSettings().to_dict()["scheduler"] is None


def test_run_returns_results_in_job_order_and_reports_each(tmp_path):
    # two jobs on missing files, run here (one worker): each an error naming its file, in order
    from chute.flysight.population import RunSettings, _run

    jobs = [(tmp_path / f"{n}.CSV", None, {}, {}) for n in ("a", "b")]
    seen = []
    out = _run(jobs, "jumps", RunSettings(workers=1), lambda i, r: seen.append(i))
    assert [r[0] for r in out] == ["error", "error"]
    assert [Path(r[1]).name for r in out] == ["a.CSV", "b.CSV"] and seen == [0, 1]
    assert _run([], "jumps", RunSettings()) == []


def _pop_rows(n=20):
    # minimal jump rows: opening g spread 3.0-4.9 g, v_ff 40-59 m/s, K about 0.08
    return [
        {
            "file": f"j{i}", "opening_g": 3.0 + 0.1 * i, "opening_g_basis": "imu_lowpass",
            "v_ff_m_s": 40.0 + i, "k": 0.08 * (1.0 + 0.02 * (i - n / 2)), "plausible": True,
            "described": True, "at_bound": [],
        }
        for i in range(n)
    ]  # fmt: skip


def test_reference_outside_the_population_range_or_implausible_is_warned():
    # The population's 10-90 % of opening g is 3.19-4.71 g (numpy's percentiles of 3.0-4.9):
    # the hardest jump (4.9 g, 97.5th mid-rank percentile) and an implausible fit are warned;
    # a middle one is not.
    from chute.flysight.population import check_reference

    rows = _pop_rows()
    hard = check_reference(rows[-1], rows)
    assert hard.warned and "outside the population's 10-90 %" in hard.warnings[0]
    assert hard.percentile == pytest.approx(97.5)
    assert hard.typical_range_g == pytest.approx((3.19, 4.71))
    assert not check_reference(rows[10], rows).warned
    bad = {**rows[10], "plausible": False, "plausibility": {"notes": ["K 7.7 is 98 x"]}}
    assert check_reference(bad, rows).warned


def test_reference_auto_picks_the_most_typical_usable_jump():
    # The medians are 3.95 g, 49.5 m/s and K 0.08: jumps 9 and 10 are nearest; an unusable
    # jump at the very median is never chosen.
    from chute.flysight.population import choose_reference

    rows = _pop_rows()
    assert choose_reference(rows).file in ("j9", "j10")
    rows[9]["plausible"] = False
    rows[10]["described"] = False
    assert choose_reference(rows).file in ("j8", "j11")
    with pytest.raises(InputError, match="reference"):
        choose_reference([{**r, "plausible": False} for r in rows])


def test_a_warned_reference_widens_the_intervals_to_the_populations():
    # Predictions biased by a factor 1.3-1.326 (a hard reference): the leave-one-out ratio
    # interval takes the bias out; warned, each interval is the hull with the climatology's.
    from chute.flysight.population import check_reference, with_intervals
    from chute.flysight.prediction import interval

    rows = _pop_rows()
    preds = [
        {**r, "model_opening_g": 1.3 * r["opening_g"] * (1.0 + 0.01 * (i % 3))}
        for i, r in enumerate(rows[:-1])
    ]
    warned = with_intervals(preds, rows, check_reference(rows[-1], rows))
    plain = with_intervals(preds, rows, check_reference(rows[10], rows))
    for w, p in zip(warned, plain, strict=True):
        clim = interval(np.array([r["opening_g"] for r in rows if r["file"] != p["file"]]), 0.9)
        assert w["interval_90_g"][0] == pytest.approx(min(p["interval_90_g"][0], clim[0]))
        assert w["interval_90_g"][1] == pytest.approx(max(p["interval_90_g"][1], clim[1]))
        assert w["interval_widened"] and not p["interval_widened"]
        # the plain interval carries the reference's bias: model / 1.326 to model / 1.3
        m = p["model_opening_g"]
        assert m / 1.3 / 1.0201 - 1e-9 <= p["interval_90_g"][0] <= p["interval_90_g"][1]
        assert p["interval_90_g"][1] <= m / 1.3 + 1e-9


def test_a_warned_references_climatology_is_on_its_basis():
    # a GNSS-basis jump of 9 g in the folder (a FlySight 1 log beside the IMU ones) is not a
    # member of the IMU-basis climatology the warned intervals are widened to
    from chute.flysight.population import check_reference, with_intervals

    rows = _pop_rows()
    preds = [{**r, "model_opening_g": 1.3 * r["opening_g"]} for r in rows[:-1]]
    gnss = {"file": "fs1", "opening_g": 9.0, "opening_g_basis": "gnss_specific_force"}
    check = check_reference(rows[-1], rows)
    a = with_intervals(preds, rows, check)
    b = with_intervals(preds, [*rows, gnss], check)
    assert [p["interval_90_g"] for p in a] == [p["interval_90_g"] for p in b]
    assert max(p["interval_90_g"][1] for p in b) < 9.0
