"""Tests of the design sweeps (chute.studies.sweep), their writers and ``chute sweep``."""

from __future__ import annotations

import os

import numpy as np
import pytest

from chute.cli.main import main
from chute.core.batch import solve_batch
from chute.core.solve import IPMParameters, solve_ipm
from chute.io.sweep_output import read_sweep, sweep_writer
from chute.studies import sweep as sw

LBF_N = 4.4482216152605  # 1 lbf in N (exact definition: 0.45359237 kg * 9.80665 m/s^2)


def _sweep(tmp_path, name, *extra):
    out = tmp_path / name
    assert main(["sweep", "--output", str(out), "--no-progress", *extra]) == 0
    return out


def test_designs_independent_of_chunking():
    # design i depends only on (seed, i): any split into chunks gives the same designs
    spec = sw.make_spec(n=3 * sw.BLOCK + 123, seed=7)
    whole = sw.designs(spec, 0, spec.n)
    cuts = [0, 1, 999, sw.BLOCK, sw.BLOCK + 1, 2 * sw.BLOCK + 17, spec.n]
    parts = [sw.designs(spec, a, b) for a, b in zip(cuts[:-1], cuts[1:], strict=True)]
    for name in sw.VARIABLES:
        np.testing.assert_array_equal(whole[name], np.concatenate([p[name] for p in parts]))
        r = spec.range_of(name)
        assert np.all((whole[name] >= r.low) & (whole[name] <= r.high))
    other = sw.designs(sw.make_spec(n=100, seed=8), 0, 100)
    assert not np.any(other["weight"] == whole["weight"][:100])


def test_grid_designs():
    spec = sw.make_spec(grid={"weight": 3, "k": 4})
    d = sw.designs(spec, 0, spec.n)
    assert spec.n == 12
    assert sorted(set(d["weight"])) == pytest.approx([500.0, 950.0, 1400.0])
    # k is log-spaced by default: endpoints and a constant ratio
    ks = np.array(sorted(set(d["k"])))
    assert ks[0] == pytest.approx(0.01) and ks[-1] == pytest.approx(0.5)
    assert np.allclose(ks[1:] / ks[:-1], (0.5 / 0.01) ** (1 / 3))
    # a variable with 1 point sits in the middle of its range
    assert np.all(d["v0"] == 40.0)
    # the last variable runs fastest
    assert list(d["k"][:4]) == pytest.approx(list(ks))


def test_sweep_file_identical_for_one_or_many_chunks(tmp_path):
    args = ["--n", "5000", "--seed", "3"]
    one = _sweep(tmp_path, "one.csv", *args, "--chunk-size", "5000")
    many = _sweep(tmp_path, "many.csv", *args, "--chunk-size", "777")
    assert one.read_bytes() == many.read_bytes()
    df = read_sweep(one)
    assert list(df.columns) == list(sw.COLUMNS)
    assert len(df) == 5000
    # complete: the rows are the designs 0..n-1 in order, solved by solve_batch
    d = sw.designs(sw.make_spec(n=5000, seed=3), 0, 5000)
    for name, (_dim, col) in sw.VARIABLES.items():
        np.testing.assert_array_equal(df[col].to_numpy(), d[name])
    res = solve_batch(*(d[c] for c in ("weight", "density", "v0", "sigma0", "sigma_f", "k")))
    np.testing.assert_array_equal(df["a_max_g"].to_numpy(), res.a_max_g)
    assert (df["status"] == 0).all()
    # spot check against the independent single solve (rtol 1e-13), issue-3 tolerances
    for i in (0, 1234, 4999):
        row = df.iloc[i]
        p = IPMParameters(
            weight=row.weight_n,
            density=row.density_kg_m3,
            v0=row.v0_m_s,
            k=row.k,
            sigma0=row.sigma0_m2,
            sigma_f=row.sigma_f_m2,
        )
        ref = solve_ipm(p, rtol=1e-13, n_samples=2)
        assert row.a_max_g == pytest.approx(ref.a_max_g, rel=1e-7)
        assert row.t_f_s == pytest.approx(ref.t_f_s, rel=1e-6)


def test_csv_and_parquet_hold_the_same_values(tmp_path):
    args = ["--n", "3000", "--seed", "5", "--chunk-size", "1000"]
    csv = read_sweep(_sweep(tmp_path, "s.csv", *args))
    pq = read_sweep(_sweep(tmp_path, "s.parquet", *args))
    assert list(csv.columns) == list(pq.columns) == list(sw.COLUMNS)
    np.testing.assert_array_equal(csv.to_numpy(), pq.to_numpy())


def test_ranges_with_imperial_units_and_config(tmp_path):
    out = _sweep(
        tmp_path,
        "imp.csv",
        "--n",
        "500",
        "--weight",
        "110 lbf,315 lbf",
        "--v0",
        "100 ft/s,150 ft/s",
    )
    df = read_sweep(out)
    assert df.weight_n.min() >= 110 * LBF_N and df.weight_n.max() <= 315 * LBF_N
    assert df.v0_m_s.min() >= 30.48 and df.v0_m_s.max() <= 45.72  # 1 ft = 0.3048 m
    cfg = tmp_path / "sweep.toml"
    cfg.write_text(
        'n = 500\nseed = 0\n[ranges]\nweight = ["110 lbf", "315 lbf"]\n'
        'v0 = ["100 ft/s", "150 ft/s"]\n'
    )
    from_cfg = _sweep(tmp_path, "cfg.csv", "--config", str(cfg))
    assert from_cfg.read_bytes() == out.read_bytes()


@pytest.mark.parametrize(
    "extra",
    [
        ["--n", "10", "--weight", "500,1400"],  # bare numbers for a force
        ["--n", "10", "--weight", "1400 N,500 N"],  # min > max
        ["--n", "10", "--v0", "20 kg,30 kg"],  # wrong dimension
        ["--grid", "weight=0"],
        ["--grid", "mass=3"],
        ["--n", "0"],
        ["--n", "10", "--chunk-size", "0"],
    ],
)
def test_bad_options_exit_2_without_output(tmp_path, capsys, extra):
    out = tmp_path / "bad.csv"
    assert main(["sweep", "--output", str(out), "--no-progress", *extra]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1
    assert not out.exists()
    assert os.listdir(tmp_path) == []


def test_failed_sweep_leaves_existing_file_untouched(tmp_path, monkeypatch):
    out = tmp_path / "keep.csv"
    out.write_text("old\n")
    real = sw.solve_chunk
    calls = []

    def flaky(spec, start, stop, parallel=True):
        calls.append(start)
        if len(calls) == 2:
            raise RuntimeError("worker lost")
        return real(spec, start, stop, parallel)

    monkeypatch.setattr(sw, "solve_chunk", flaky)
    with pytest.raises(RuntimeError):
        with sweep_writer(out, sw.COLUMNS) as w:
            sw.run_sweep(sw.make_spec(n=300, seed=1), w, chunk_size=100)
    assert out.read_text() == "old\n"
    assert sorted(os.listdir(tmp_path)) == ["keep.csv"]


def test_chunks_bounded_and_progress(tmp_path):
    sizes = []

    class Recorder:
        def write(self, cols):
            sizes.append(len(cols["status"]))

    seen = []
    counts = sw.run_sweep(
        sw.make_spec(n=2500, seed=2), Recorder(), chunk_size=1000, progress=seen.append
    )
    assert sizes == [1000, 1000, 500] == seen
    assert counts["designs"] == counts["ok"] == 2500


def test_invalid_designs_are_flagged_in_the_file(tmp_path, capsys):
    # overlapping ranges: the designs with sigma_f <= sigma0 get status 2 and NaN results, the
    # others are solved; stderr says how many were not (an all-invalid sweep: tests/cli/test_main_errors.py)
    out = _sweep(
        tmp_path, "inv.csv", "--n", "200", "--sigma0", "3 m^2,4 m^2", "--sigma-f", "1 m^2,5 m^2"
    )
    df = read_sweep(out)
    bad = df.sigma_f_m2 <= df.sigma0_m2
    assert 0 < bad.sum() < len(df)
    assert (df.status[bad] == 2).all() and df.a_max_g[bad].isna().all()
    assert (df.status[~bad] == 0).all()
    assert f"{int(bad.sum())} of 200 designs not solved" in capsys.readouterr().err


@pytest.mark.parametrize(
    "cluster_kw",
    [
        dict(n_workers=2, threads_per_worker=1, processes=False),  # in-process workers
        dict(n_workers=1, threads_per_worker=2, processes=True),  # a worker process, 2 threads
    ],
)
def test_dask_sweep_identical_to_local(tmp_path, cluster_kw):
    distributed = pytest.importorskip("distributed")
    args = ["--n", "6000", "--seed", "9", "--chunk-size", "1000"]
    local_csv = _sweep(tmp_path, "local.csv", *args)
    local_pq = _sweep(tmp_path, "local.parquet", *args)
    with distributed.LocalCluster(**cluster_kw, dashboard_address=None) as cluster:
        addr = cluster.scheduler_address
        dask_csv = _sweep(tmp_path, "dask.csv", *args, "--scheduler", addr)
        dask_pq = _sweep(tmp_path, "dask.parquet", *args, "--scheduler", addr)
    assert dask_csv.read_bytes() == local_csv.read_bytes()
    assert dask_pq.read_bytes() == local_pq.read_bytes()


def test_progress_bar_on_request(tmp_path, capsys):
    _sweep(tmp_path, "p.csv", "--n", "3000", "--chunk-size", "1000", "--progress")
    captured = capsys.readouterr()
    assert "3.00k/3.00k" in captured.err
    assert '"designs": 3000' in captured.out


def test_unreachable_scheduler_is_an_input_error(tmp_path, capsys):
    out = tmp_path / "x.csv"
    bad = ["--scheduler", "tcp://127.0.0.1:1", "--scheduler-timeout", "1 s"]
    code = main(["sweep", "--n", "10", "--output", str(out), *bad])
    assert code == 2 and not out.exists()
    assert "--scheduler" in capsys.readouterr().err


def test_config_grid_log_linear_and_altitude(tmp_path):
    from chute.core.atmosphere import isa_density

    cfg = tmp_path / "grid.toml"
    cfg.write_text(
        'log = ["weight"]\nlinear = ["k"]\n[ranges]\nweight = ["150 lb", "250 lb"]\n'
        'altitude = ["0 ft", "10000 ft"]\nk = [0.05, 0.1]\n[grid]\nweight = 3\nk = 3\n'
    )
    df = read_sweep(_sweep(tmp_path, "g.csv", "--config", str(cfg)))
    assert len(df) == 9
    lb = 0.45359237 * 9.80665  # N per lb of mass under standard gravity (parse_weight)
    w = np.sort(df.weight_n.unique())
    assert w[0] == pytest.approx(150 * lb, rel=1e-12) and w[-1] == pytest.approx(
        250 * lb, rel=1e-12
    )
    assert w[1] == pytest.approx(np.sqrt(w[0] * w[2]), rel=1e-12)  # log spacing
    assert np.sort(df.k.unique()) == pytest.approx([0.05, 0.075, 0.1])  # linear spacing
    # one density: the middle of the ISA densities at 10000 ft and sea level
    rho = 0.5 * (isa_density(0.0) + isa_density(3048.0))
    assert np.allclose(df.density_kg_m3, rho, rtol=1e-12)


def test_a_callable_progress_hears_what_happens_and_no_bar_is_drawn(tmp_path, capsys):
    # the parts folder of a dead --resume run (no owner.pid) beside the target: removed
    (tmp_path / ".s.csv.abc123.parts").mkdir()
    # overlapping sigma ranges: some designs are invalid (sigma_f <= sigma0), a warning at the end
    spec = sw.make_spec({"sigma0": sw.Range(3.0, 4.0), "sigma_f": sw.Range(1.0, 5.0)}, n=2500)
    events = []
    res = sw.sweep_file(
        spec,
        str(tmp_path / "s.csv"),
        chunk_size=1000,
        warnings=["weight is heavy"],
        progress=lambda kind, text: events.append((kind, text)),
    )
    bad = res.to_dict()["designs"] - res.to_dict()["ok"]
    assert 0 < bad < 2500
    assert events[:5] == [
        ("warning", "weight is heavy"),
        ("removed", ".s.csv.abc123.parts"),
        ("total", "2500"),
        ("designs", "1000"),
        ("designs", "1000"),
    ]
    assert events[5] == ("designs", "500") and len(events) == 7
    assert events[6][0] == "warning" and events[6][1].startswith(f"{bad} of 2500 designs")
    assert set(sw.PROGRESS_KINDS) == {kind for kind, _ in events}
    assert capsys.readouterr().err == ""  # no bar
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.csv"]


def test_a_callable_progress_counts_the_resumed_designs(tmp_path, monkeypatch):
    real, spec, out = sw.solve_chunk, sw.make_spec(n=2000, seed=4), str(tmp_path / "r.csv")

    def stop_at_the_third(spec, start, stop, parallel=True):
        if start >= 1000:
            raise KeyboardInterrupt
        return real(spec, start, stop, parallel)

    with monkeypatch.context() as m:
        m.setattr(sw, "solve_chunk", stop_at_the_third)
        with pytest.raises(KeyboardInterrupt):
            sw.sweep_file(spec, out, chunk_size=500, resume=True, progress=False)
    events = []
    sw.sweep_file(spec, out, chunk_size=500, resume=True, progress=lambda *e: events.append(e))
    counts = [("designs", "1000"), ("designs", "500"), ("designs", "500")]
    assert events == [("total", "2000"), *counts]  # 2 chunks resumed, 2 solved
