"""chute dispersion / chute design: reproducibility, Dask, refusals, inverse design (through
chute.api), and the CLI's JSON, text, plot, progress bar and one-line refusals."""

import dataclasses
import json

import numpy as np
import pytest

from chute import api
from chute.cli.main import main
from chute.errors import InputError
from chute.simulation import simulate
from chute.studies.dispersion import run as dp
from chute.studies.dispersion.inputs import spec_from_scenario

DIST = [
    "--weight",
    "normal(205 lbf, 15 lbf)",
    "--v-ff",
    "uniform(150 ft/s, 190 ft/s)",
    "--k",
    "lognormal(0.0786, 0.3)",
]


def _run(capsys, *args):
    code = main(list(args))
    out = capsys.readouterr()
    return code, out.out, out.err


def _json(capsys, *args):
    code, out, err = _run(capsys, *args, "--json")
    assert code == 0, err
    return json.loads(out)


def test_json_keys_as_in_the_issue(capsys):
    d = _json(
        capsys,
        "dispersion",
        *DIST,
        "--n",
        "3000",
        "--seed",
        "4",
        "--limit",
        "5 g",
        "--limit",
        "6 g",
        "--sensitivity-n",
        "512",
    )
    assert d["n"] == 3000 and d["seed"] == 4
    assert set(d["percentiles"]) == {
        "a_max_g",
        "t_max_s",
        "t_f_s",
        "opening_time_s",
        "altitude_loss_m",
    }
    for v in d["percentiles"].values():
        assert list(v) == ["50", "90", "99", "99.9"]
        assert v["50"] <= v["90"] <= v["99"] <= v["99.9"]
    assert [e["limit_g"] for e in d["exceedance"]] == [5.0, 6.0]
    for e in d["exceedance"]:
        assert set(e) >= {"limit_g", "p", "ci_low", "ci_high", "count"}
        assert e["ci_low"] <= e["p"] <= e["ci_high"] and e["count"] == round(e["p"] * 3000)
    assert 0.0 <= d["peak_at_line_stretch_fraction"] <= 1.0
    assert set(d["sensitivity"]) == {"weight", "v_ff", "k"}
    for s in d["sensitivity"].values():
        assert {"first_order", "total"} <= set(s)


def _strip(d):
    d = dict(d)
    d.pop("seconds")
    return d


def test_same_seed_same_numbers_whatever_the_chunking():
    scen = {"weight": DIST[1], "v_ff": DIST[3], "k": DIST[5]}
    spec = spec_from_scenario(scen, n=10_000, seed=7, limits=["5 g"])
    ref = _strip(dp.run_dispersion(spec, chunk_size=10_000, sensitivity_n=256).to_dict())
    for chunk in (1000, 4096, 7777):
        got = _strip(dp.run_dispersion(spec, chunk_size=chunk, sensitivity_n=256).to_dict())
        assert got == ref
    other = dp.run_dispersion(dataclasses.replace(spec, seed=8), sensitivity_n=0)
    assert other.percentiles != ref["percentiles"]


def test_binned_mode_is_reproducible_across_chunkings(monkeypatch):
    monkeypatch.setattr(dp, "EXACT_MAX", 100)
    spec = spec_from_scenario({"k": "lognormal(0.0786, 0.3)"}, n=9000, seed=1, limits=["5 g"])
    a = _strip(dp.run_dispersion(spec, chunk_size=1000, sensitivity_n=0).to_dict())
    b = _strip(dp.run_dispersion(spec, chunk_size=4500, sensitivity_n=0).to_dict())
    assert a == b and a["percentile_method"] == "binned"


@pytest.mark.parametrize(
    "cluster_kw",
    [
        dict(n_workers=2, threads_per_worker=1, processes=False),  # in-process workers
        dict(n_workers=1, threads_per_worker=2, processes=True),  # a worker process
    ],
)
def test_dask_local_cluster_gives_the_local_numbers(cluster_kw):
    distributed = pytest.importorskip("distributed")
    spec = spec_from_scenario({"weight": DIST[1], "k": DIST[5]}, n=6000, seed=3, limits=["5 g"])
    local = _strip(dp.run_dispersion(spec, chunk_size=1500, sensitivity_n=0).to_dict())
    with distributed.LocalCluster(**cluster_kw, dashboard_address=None) as cluster:
        remote = dp.run_dispersion(
            spec, chunk_size=2000, scheduler=cluster.scheduler_address, sensitivity_n=0
        )
    assert _strip(remote.to_dict()) == local


def test_text_output_and_plot(tmp_path, capsys):
    png = tmp_path / "d.png"
    code, out, err = _run(
        capsys,
        "dispersion",
        *DIST,
        "--n",
        "2000",
        "--limit",
        "5 g",
        "--sensitivity-n",
        "256",
        "--plot",
        str(png),
    )
    assert code == 0, err
    assert out.startswith("a_max percentiles (g): p50 ") and "P(a_max > 5 g)" in out
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_progress_bar_on_stderr(capsys):
    code, out, err = _run(
        capsys,
        "dispersion",
        "--k",
        "lognormal(0.0786, 0.3)",
        "--n",
        "3000",
        "--chunk-size",
        "1000",
        "--sensitivity-n",
        "0",
        "--progress",
    )
    assert code == 0 and "3.00k/3.00k" in err


@pytest.mark.parametrize(
    "option,value,words",
    [
        ("--weight", "normal(205 lbf, -15 lbf)", "sd > 0"),
        ("--v-ff", "uniform(190 ft/s, 150 ft/s)", "lo < hi"),
        ("--weight", "gauss(205 lbf, 15 lbf)", "unknown distribution"),
        ("--weight", "normal(205, 15)", "needs a unit"),
        ("--weight", "normal(205 m, 15 m)", "not a"),
        ("--v-ff", "uniform(150 ft/s, 190 ft)", "not a speed"),
        ("--k", "lognormal(0.08 m, 0.3)", "dimensionless"),
        ("--weight", "normal(205 lbf, 15 lbf, lo=250 lbf, hi=240 lbf)", "lo < hi"),
        ("--weight", "triangular(150 lbf, 260 lbf, 220 lbf)", "lo <= mode <= hi"),
    ],
)
def test_bad_distributions_one_line_exit_2_nothing_written(tmp_path, capsys, option, value, words):
    png = tmp_path / "x.png"
    code, out, err = _run(capsys, "dispersion", option, value, "--n", "100", "--plot", str(png))
    assert code == 2
    assert err.count("\n") == 1 and option in err and words in err, err
    assert not png.exists() and list(tmp_path.iterdir()) == []


def test_empirical_csv_parquet_and_flysight_samples(tmp_path, capsys):
    import pandas as pd

    w = np.array([180.0, 200.0, 220.0])
    pd.DataFrame({"weight [lbf]": w}).to_csv(tmp_path / "w.csv", index=False)
    pd.DataFrame({"w": w}).to_parquet(tmp_path / "w.parquet")
    (tmp_path / "fly.json").write_text(
        json.dumps({"jumps": [{"k": 0.07}, {"k": 0.09}, {"file": "bad", "error": "no opening"}]})
    )
    for text in (
        f"empirical({tmp_path / 'w.csv'}, weight)",
        f"empirical({tmp_path / 'w.parquet'}, w, lbf)",
    ):
        spec = spec_from_scenario({"weight": text}, n=500, seed=0)
        x = dp.scenario_arrays(spec, dp.uniforms(spec, 0, 500))
        assert set(np.round(x["weight"] / 4.4482216152605, 9)) == set(w)
    spec = spec_from_scenario({"k": f"flysight({tmp_path / 'fly.json'})"}, n=500, seed=0)
    x = dp.scenario_arrays(spec, dp.uniforms(spec, 0, 500))
    assert set(x["k"]) == {0.07, 0.09}
    code, _, err = _run(capsys, "dispersion", "--weight", f"empirical({tmp_path / 'w.parquet'}, w)")
    assert code == 2 and "needs a unit" in err


def test_flysight_samples_leave_out_implausible_and_undescribed_fits(tmp_path):
    # issue 30: a fit the model does not describe gives no K to draw from, as an implausible one
    rows = [
        {"k": 0.07}, {"k": 5.0, "plausible": False}, {"k": 0.6, "described": False},
        {"k": 0.09, "plausible": True, "described": True},
    ]  # fmt: skip
    (tmp_path / "fly.json").write_text(json.dumps({"jumps": rows}))
    with pytest.warns(RuntimeWarning, match="2 of 4 fitted K"):
        spec = spec_from_scenario({"k": f"flysight({tmp_path / 'fly.json'})"}, n=200, seed=0)
    x = dp.scenario_arrays(spec, dp.uniforms(spec, 0, 200))
    assert set(x["k"]) == {0.07, 0.09}
    (tmp_path / "bad.json").write_text(json.dumps({"jumps": rows[1:3]}))
    with pytest.raises(InputError, match="described: false"):
        spec_from_scenario({"k": f"flysight({tmp_path / 'bad.json'})"}, n=200, seed=0)


def test_config_file(tmp_path):
    cfg = tmp_path / "d.toml"
    cfg.write_text(
        'n = 2000\nseed = 5\nlimits = ["5 g"]\nsensitivity_n = 0\n'
        '[scenario]\nweight = "normal(205 lbf, 15 lbf)"\nk = "lognormal(0.0786, 0.3)"\n'
        '[rank_correlation]\n"weight,k" = 0.3\n'
    )
    d = api.dispersion(config=str(cfg)).to_dict()
    assert d["n"] == 2000 and d["seed"] == 5 and d["rank_correlation"] == [["weight", "k", 0.3]]
    assert d["exceedance"][0]["limit_g"] == 5.0


# ---------------------------------------------------------------- inverse design


@pytest.mark.parametrize(
    "vary,rng,back",
    [
        ("v_ff", "120 ft/s,260 ft/s", lambda v: {"v_ff": f"{v!r} m/s"}),
        ("weight", "100 lb,300 lb", lambda v: {"weight": f"{v!r} N"}),
        ("sigma0", "5 ft^2,60 ft^2", lambda v: {"sigma0": f"{v!r} m^2"}),
        ("slider_area", "1 ft^2,9 ft^2", lambda v: {"slider_area": f"{v!r} m^2"}),
        ("altitude", "0 ft,15000 ft", lambda v: {"altitude": f"{v!r} m"}),
    ],
)
def test_design_value_put_back_into_simulate_meets_the_target(vary, rng, back):
    target = "a_max <= 4.5 g" if vary == "altitude" else "a_max <= 4 g"
    d = api.design(vary=vary, range=rng, target=target).to_dict()
    assert d["variable"] == vary and len(d["bracket_si"]) == 2
    lo, hi = d["bracket_si"]
    assert lo <= d["value_si"] <= hi
    a = simulate(**back(d["value_si"])).solution.a_max_g
    # brentq to 1e-9 of the range; batch solver vs solve_ipm agree to ~1e-10
    assert a == pytest.approx(float(target.split()[2]), abs=1e-6)
    assert abs(d["residual"]) < 1e-6 and d["a_max_g"] == pytest.approx(a, abs=1e-8)


def test_design_slider_mass_through_k():
    d = api.design(
        vary="slider_mass", range="0.3 lb,5 lb", slider_mass_ref="1 lb", target="a_max <= 4 g"
    ).to_dict()
    k = 0.0786 * 0.45359237 / d["value_si"]
    assert d["k"] == pytest.approx(k)
    assert simulate(k=k).solution.a_max_g == pytest.approx(4.0, abs=1e-6)
    assert d["value"].endswith(" lb")


def test_design_percentile_under_a_dispersion():
    d = api.design(
        weight=DIST[1],
        k=DIST[5],
        vary="v_ff",
        range="120 ft/s,220 ft/s",
        target="p99(a_max) <= 5 g",
        n=4000,
    ).to_dict()
    assert d["p99_a_max_g"] == pytest.approx(5.0, abs=1e-6) and d["evaluations"] <= 40
    # independent check: p99 of a plain solve_ipm loop would be slow; the same samples through
    # the batch solver at the answer, and the answer +- 1 %, straddle the target
    spec = spec_from_scenario(
        {"weight": DIST[1], "k": DIST[5], "v_ff": f"{d['value_si']!r} m/s"},
        n=4000,
        seed=0,
        percentiles=(99,),
    )
    p = dp.run_dispersion(spec, sensitivity_n=0).percentiles["a_max_g"]["99"]
    assert p == pytest.approx(5.0, abs=1e-6)


@pytest.mark.parametrize(
    "args,words",
    [
        (
            ["--vary", "v_ff", "--range", "120 ft/s,260 ft/s", "--target", "a_max <= 1 g"],
            "no v_ff in the range meets",
        ),
        (
            ["--vary", "weight", "--range", "20 lbf,3000 lbf", "--target", "a_max <= 4 g"],
            "ambiguous",
        ),
        (
            ["--vary", "slider_mass", "--range", "0.3 lb,5 lb", "--target", "a_max <= 4 g"],
            "--slider-mass-ref",
        ),
        (["--vary", "v_ff", "--range", "120 ft/s", "--target", "a_max <= 4 g"], "--range"),
        (
            ["--vary", "v_ff", "--range", "120 ft/s,260 ft/s", "--target", "a_max == 4 g"],
            "--target",
        ),
        (
            [
                "--weight",
                DIST[1],
                "--vary",
                "v_ff",
                "--range",
                "120 ft/s,260 ft/s",
                "--target",
                "a_max <= 4 g",
            ],
            "percentile",
        ),
        (
            ["--density", "1.1 kg/m^3", "--vary", "altitude", "--range", "0 ft,9000 ft"]
            + ["--target", "a_max <= 4 g"],
            "--density",
        ),
        (
            ["--vary", "weight", "--range", "100 lb,300 lb", "--target", "a_max <= 4 m"],
            "not an acceleration",
        ),
    ],
)
def test_design_refusals_exit_2_one_line(capsys, args, words):
    code, out, err = _run(capsys, "design", *args)
    assert code == 2 and out == "" and err.count("\n") == 1 and words in err, err


def test_vectorized_eq8_is_the_core_closed_form():
    from chute.core.constants import G0
    from chute.core.inputs import v0_from_early_pressurization
    from chute.studies.dispersion.kernel import early_pressurization

    rng = np.random.default_rng(0)
    vff, tep = rng.uniform(40, 60, 200), rng.uniform(0.0, 1.5, 200)
    w, rho = rng.uniform(700, 1100, 200), rng.uniform(0.9, 1.2, 200)
    for mass in (None, 95.0):
        got = early_pressurization(vff, tep, 1.86, w, rho, mass, G0)[0]
        ref = [
            v0_from_early_pressurization(*a, 1.86, b, c, mass)
            for a, b, c in zip(zip(vff, tep, strict=True), w, rho, strict=True)
        ]
        np.testing.assert_allclose(got, ref, rtol=1e-14)


def test_given_v0_has_no_opening_time_nor_line_stretch_share():
    d = api.dispersion(v0="uniform(35 m/s, 42 m/s)", n=500, sensitivity_n=64).to_dict()
    assert all(np.isnan(v) for v in d["percentiles"]["opening_time_s"].values())  # JSON null
    assert d["peak_at_line_stretch_fraction"] is None
    assert d["percentiles"]["altitude_loss_m"]["50"] > 0.0  # slider descent only


def test_whole_range_meeting_the_target_returns_the_far_end():
    d = api.design(vary="v_ff", range="120 ft/s,140 ft/s", target="a_max <= 4.5 g").to_dict()
    assert d["limited_by_range"] is True and d["bracket_si"] is None
    assert d["value_si"] == pytest.approx(140 * 0.3048) and d["residual"] < 0


def test_binned_mode_plot_histogram_from_the_fine_bins(monkeypatch, tmp_path):
    from chute.plotting.dispersion import save_dispersion_figure

    monkeypatch.setattr(dp, "EXACT_MAX", 100)
    spec = spec_from_scenario({"k": "lognormal(0.0786, 0.3)"}, n=5000, seed=2, limits=["5 g"])
    res = dp.run_dispersion(spec, chunk_size=2000, sensitivity_n=64, keep_values=True)
    edges, counts = res.values["a_max_hist"]
    assert counts.sum() == res.counts["ok"] and np.all(np.diff(edges) > 0)
    assert edges[0] <= res.percentiles["a_max_g"]["50"] <= edges[-1]
    save_dispersion_figure(res, tmp_path / "b.png")
    assert (tmp_path / "b.png").stat().st_size > 1000


def test_invalid_samples_are_counted_and_left_out():
    # a normal K reaches K < 0 (invalid input for the solver) in ~5 % of samples
    d = api.dispersion(k="normal(0.08, 0.049)", n=4000, limit=["5 g"], sensitivity_n=0).to_dict()
    c = d["counts"]
    assert c["invalid"] > 50 and c["ok"] + c["invalid"] + c["not_reached"] + c["failed"] == 4000
    assert d["exceedance"][0]["n"] == c["ok"]


def test_scenario_kernel_roles_follow_the_dispersable_inputs():
    """ROLES is spec.INPUTS, and the kernel's index constants name the role at that index."""
    from chute.studies.dispersion import scenario_kernel as sk
    from chute.studies.dispersion.spec import INPUTS

    assert sk.ROLES == tuple(INPUTS)
    index = {
        "_W": "weight", "_M": "mass", "_RHO": "density", "_ALT": "altitude",
        "_DT": "temperature_offset", "_V0": "v0", "_VFF": "v_ff", "_TEP": "t_ep", "_K": "k",
        "_S0": "sigma0", "_SF": "sigma_f", "_SLA": "slider_area", "_S0F": "sigma0_factor",
        "_AREA": "area", "_CDF": "cd_final",
    }  # fmt: skip
    assert {c: sk.ROLES[getattr(sk, c)] for c in index} == index


def test_limits_read_g_as_standard_gravity_any_registry_and_refuse_the_rest():
    import pint

    from chute.errors import InputError
    from chute.studies.dispersion.inputs import parse_acceleration_g

    assert parse_acceleration_g("5 g", "limit") == pytest.approx(5.0)  # g0, never gram
    assert parse_acceleration_g("49.03325 m/s^2", "limit") == pytest.approx(5.0)
    user = pint.UnitRegistry().Quantity(9.80665 * 4, "m/s^2")  # a user's own registry
    assert parse_acceleration_g(user, "limit") == pytest.approx(4.0)
    for bad, words in (("5 m", "not an acceleration"), ("0 g", "> 0 g"), (5, "needs a unit")):
        with pytest.raises(InputError, match=words) as exc:
            parse_acceleration_g(bad, "limit")
        assert exc.value.field == "limit"
