"""Model selection (issue 21, item 2): the power law against the IPM on the same residuals."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from chute import api
from chute.errors import InputError
from chute.flysight import selection
from chute.methods.power_law import solve_power_law

DATA = Path(__file__).resolve().parents[1] / "data" / "flysight"
FS2_TRACK = DATA / "ssscoring-fs2" / "TRACK.CSV"
FS1 = DATA / "ssscoring-fs1" / "test-data-01.CSV"


@pytest.mark.parametrize("j", [2.0, 0.8, 4.5])
def test_power_law_rk4_matches_solve_power_law(j):
    w, rho, v_s, s0, sf, t_f = 845.0, 1.0, 50.0, 1.9, 27.0, 3.0
    sol = solve_power_law(w, rho, v_s, s0, sf, t_f, j, n_samples=301)
    v, s = selection.power_law_speed(
        sol.t, t_f, j, v_s=v_s, sigma0=s0, sigma_f=sf, weight=w, density=rho
    )
    # the kink of Sigma at t = 0 for j < 1 costs RK4 its order in the first step only
    tol = 2e-3 if j < 1 else 1e-5
    np.testing.assert_allclose(v[0], sol.v, rtol=tol)
    np.testing.assert_allclose(s[0], sol.sigma, rtol=1e-12)


def test_power_law_speed_any_order_and_before_start():
    kw = dict(v_s=40.0, sigma0=2.0, sigma_f=25.0, weight=800.0, density=1.1)
    t = np.array([2.0, -1.0, 0.5, 5.0, 0.0])
    v, s = selection.power_law_speed(t, 2.5, 2.0, **kw)
    v_sorted, _ = selection.power_law_speed(np.sort(t), 2.5, 2.0, **kw)
    np.testing.assert_allclose(np.sort(v[0])[::-1], v_sorted[0])
    assert v[0][1] == 40.0 and s[0][1] == 2.0 and s[0][3] == 25.0


def test_criteria_formula():
    class H:
        def speed(self, t):
            return np.zeros_like(t)

        def force_g(self, t, f_pre):
            return np.ones_like(t)

    from chute.flysight.fit import FitSamples

    rng = np.random.default_rng(1)
    samples = FitSamples(
        td=np.arange(10.0), vd=rng.normal(size=10), w_v=np.full(10, 2.0), ti=np.arange(5.0),
        fi=1 + rng.normal(size=5), f_pre=1.0,
    )  # fmt: skip
    data = selection.CommonData(samples=samples, w_f=3.0)
    c = selection.criteria(data, H(), 0.0, 3)
    r = np.concatenate([-samples.vd * 2.0, (1 - samples.fi) * 3.0])
    n = 15
    assert c.aic == pytest.approx(n * math.log(np.sum(r**2) / n) + 6)
    assert c.bic == pytest.approx(n * math.log(np.sum(r**2) / n) + 3 * math.log(n))
    assert c.rms_speed_m_s == pytest.approx(np.sqrt(np.mean(samples.vd**2)))
    assert c.to_dict()["n_residuals"] == n and c.to_dict()["n_params"] == 3


def test_physical_ranges():
    s0 = 20 * 0.09290304
    assert selection.physical("power_law", {"n_fill": 10, "j": 2}, s0, (0.01, 1))[0]
    assert selection.physical("power_law", {"n_fill": 30, "j": 2}, s0, (0.01, 1))[1] == ["n_fill"]
    assert selection.physical("power_law", {"n_fill": 10, "j": 7}, s0, (0.01, 1))[1] == ["j"]
    assert selection.physical("ipm", {"k": 0.001}, s0, (0.01, 1))[1] == ["k"]
    assert selection.physical("ipm", {"k": 0.1}, 70 * 0.09290304, (0.01, 1))[1] == ["sigma0"]


def _ms(winner, dbic, ipm_ok, pl_ok):
    m = {"peak_height_ok": True, "peak_time_ok": True, "physical": True}
    return {
        "winner": winner,
        "delta_bic_power_law_minus_ipm": dbic,
        "models": {
            "ipm": {**m, "reproduces_main_peak": ipm_ok},
            "power_law": {**m, "reproduces_main_peak": pl_ok},
        },
    }


def test_summary_counts():
    s = selection.summary(
        [_ms("ipm", 3.0, True, False), _ms("power_law", -1.0, True, True), None,
         _ms("ipm", 5.0, False, False), _ms(None, 1.0, False, False)]
    )  # fmt: skip
    assert s["n_compared"] == 4
    assert s["wins"] == {"ipm": 2, "power_law": 1, "none": 1}
    assert s["overall_winner"] == "ipm"
    assert s["median_delta_bic_power_law_minus_ipm"] == pytest.approx(2.0)
    assert s["n_power_law_preferred_by_bic"] == 1
    assert s["reproduces_main_peak"] == {"ipm": 2, "power_law": 1}


@pytest.fixture(scope="module")
def fs2():
    return api.flysight(track=str(FS2_TRACK)).to_dict()


def test_model_selection_in_jump_json(fs2):
    ms = fs2["model_selection"]
    assert set(ms["models"]) == {"ipm", "power_law"}
    for name, m in ms["models"].items():
        assert m["n_params"] == 3
        assert m["bic"] - m["aic"] == pytest.approx(3 * math.log(m["n_residuals"]) - 6)
        assert m["rms_speed_m_s"] > 0 and m["rms_imu_g"] > 0
        assert m["reproduces_main_peak"] == (
            m["peak_height_ok"] and m["peak_time_ok"] and m["physical"]
        )
        assert abs(m["peak_height_error"]) <= 0.2 or not m["peak_height_ok"], name
    # the same residuals: the IPM's speed RMS is the fit's own (same window and data)
    assert ms["models"]["ipm"]["rms_speed_m_s"] == pytest.approx(fs2["fit_rms_m_s"], rel=1e-3)
    assert ms["data_opening_g"] == fs2["opening_g"]
    pl = ms["models"]["power_law"]["parameters"]
    assert 0.2 <= pl["t_f_s"] <= 20 and 0.1 <= pl["j"] <= 15 and pl["n_fill"] > 0
    assert ms["delta_bic_power_law_minus_ipm"] == pytest.approx(
        ms["models"]["power_law"]["bic"] - ms["models"]["ipm"]["bic"]
    )
    physical = [n for n, m in ms["models"].items() if m["physical"]]
    assert ms["winner"] == (
        min(physical, key=lambda n: ms["models"][n]["bic"]) if physical else None
    )
    ipm = ms["models"]["ipm"]
    if not (ipm["peak_height_ok"] and ipm["peak_time_ok"]):
        assert any("cannot match" in n for n in ms["notes"])
    # every earlier key is kept
    for key in ("opening_g", "opening_g_basis", "main_peak_time_error_s", "plausibility"):
        assert key in fs2


def test_model_selection_fs1_gnss_basis():
    d = api.flysight(track=str(FS1)).to_dict()
    ms = d["model_selection"]
    assert ms["data_opening_g_basis"] == "gnss_specific_force"
    assert ms["models"]["ipm"]["rms_imu_g"] is None


def test_compare_models_option():
    assert api.flysight(track=str(FS1), compare_models="none").to_dict()["model_selection"] is None
    with pytest.raises(InputError) as e:
        api.flysight(track=str(FS1), compare_models="most")
    assert e.value.field == "compare_models"


def test_population_summary_has_model_selection():
    d = api.flysight(track=str(DATA / "ssscoring-fs1"), workers=1, progress=False).to_dict()
    s = d["summary"]["model_selection"]
    assert s["n_compared"] == sum(1 for j in d["jumps"] if j.get("model_selection"))
    assert sum(s["wins"].values()) == s["n_compared"]


@pytest.mark.slow
def test_compare_models_all_adds_the_sequence_model():
    d = api.flysight(track=str(FS2_TRACK), compare_models="all").to_dict()
    seq = d["model_selection"]["models"]["sequence"]
    assert "error" in seq or seq["n_params"] == 3


def test_cli_text_prints_model_selection(capsys):
    from chute.cli.main import main

    assert main(["flysight", str(DATA / "ssscoring-fs1")]) == 0
    out = capsys.readouterr().out
    assert "  model selection: winner " in out and "power_law BIC" in out
    assert "model selection over 3 jumps: wins ipm" in out


def _score(bic, h_ok=True, t_ok=True, phys=True):
    crit = selection.Criteria(
        rms_speed_m_s=0.5, rms_imu_g=0.1, n_params=3, n_residuals=100, aic=bic - 8.0, bic=bic
    )
    return selection.ModelScore(
        criteria=crit, parameters={"k": 0.08}, opening_g_model=3.0, peak_height_error=0.05,
        peak_time_error_s=0.1, peak_height_ok=h_ok, peak_time_ok=t_ok, physical=phys,
        outside_physical_ranges=() if phys else ("k",),
    )  # fmt: skip


def test_model_selection_records_and_their_json():
    # a score reproduces the main peak only with height, time and physics all right; its JSON
    # is the criteria's keys then the comparison's; a failure is its error alone
    assert _score(10.0).reproduces_main_peak
    assert not _score(10.0, t_ok=False).reproduces_main_peak
    assert not _score(10.0, phys=False).reproduces_main_peak
    d = _score(10.0).to_dict()
    assert list(d)[:6] == ["rms_speed_m_s", "rms_imu_g", "n_params", "n_residuals", "aic", "bic"]
    assert d["outside_physical_ranges"] == [] and d["reproduces_main_peak"] is True
    fail = selection.ModelFailure("no fit")
    assert fail.to_dict() == {"error": "no fit"} and not fail.physical
    ms = selection.ModelSelection(
        models={"ipm": _score(10.0)}, winner="ipm", delta_bic_power_law_minus_ipm=None,
        data_opening_g=3.1, data_opening_g_basis="imu_raw_main_peak", k_range=(0.01, 1.0),
    )  # fmt: skip
    ms2 = ms.with_model("sequence", fail)
    assert list(ms2.models) == ["ipm", "sequence"] and list(ms.models) == ["ipm"]
    j = ms2.to_dict()
    assert j["models"]["sequence"] == {"error": "no fit"}
    assert j["physical_ranges"]["k"] == [0.01, 1.0] and j["notes"] == []
    assert selection.FitWindows(imu_exclude=(1.0, 2.0)).to_dict() == {
        "imu_exclude": [1.0, 2.0], "speed_end": None, "imu_end": None,
    }  # fmt: skip
