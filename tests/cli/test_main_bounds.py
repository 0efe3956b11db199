"""Issue 9: bounded solves, the input envelope, option names in errors, the sweep config schema,
output paths checked before work, signals and ``chute sweep --resume``."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from chute.cli.main import main
from chute.core import solve as solve_mod
from chute.core.batch import solve_batch
from chute.core.dimensionless import solve_dimensionless
from chute.core.solve import solve_ipm, tau_bound
from chute.errors import ModelError


def run(capsys, *argv):
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def error_line(err: str) -> str:
    lines = [x for x in err.splitlines() if ": error: " in x]
    assert len(lines) == 1, err
    assert "Traceback" not in err and "internal error" not in err
    return lines[0]


# 1. every solve is bounded ----------------------------------------------------------------


@settings(max_examples=40, deadline=None)
@given(  # the validated domain (chute.core.envelope.DIMENSIONLESS_USUAL)
    lrp=st.floats(1.0, 6.0),
    lz0=st.floats(-1.7, 1.3),
    lratio=st.floats(0.18, 2.4),
)
def test_end_time_bound_is_an_upper_bound_of_tau_f(lrp, lz0, lratio):
    # tau_bound = 4 tau_l + 1 where tau_l is the time a rigorous lower bound of X(tau) takes to
    # reach X_f, so tau_f <= tau_l must hold (also for Z0 Sigma_f/Sigma0 < 1, issue 13 item 2)
    r_p, z0, ratio = 10.0**lrp, 10.0**lz0, 10.0**lratio
    tb = tau_bound(r_p, z0, ratio)
    s = solve_dimensionless(r_p, z0, ratio, n_samples=2)
    assert s.tau_f <= (tb - 1.0) / 4.0 * (1.0 + 1e-9)


def test_step_limit_fails_with_one_line_naming_the_bound(reference_params, monkeypatch):
    from chute.core.solve import IPMParameters

    p = reference_params
    slow = IPMParameters(p.weight, p.density, p.v0, 1e-6, p.sigma0, p.sigma_f)  # ~1400 steps
    assert solve_ipm(slow).reached_sigma_f
    monkeypatch.setattr(solve_mod, "MAX_STEPS", 200)
    with pytest.raises(ModelError, match="step limit: .* after 200 steps"):
        solve_ipm(slow)


def test_end_time_bound_failure_names_the_bound(reference_params, monkeypatch):
    # a run that reaches its end-time bound before Sigma_f is an error naming that bound
    monkeypatch.setattr(solve_mod, "tau_bound", lambda *a: 0.1)
    with pytest.raises(ModelError, match="end-time bound: .* Sigma = .* < Sigma_f"):
        solve_ipm(reference_params)


@pytest.mark.slow
def test_input_that_used_to_hang_ends_with_a_bound(reference_params):
    # K = 1e-12 (R_p ~ 1e-10): the canopy barely spreads; the solve stops at a bound
    p = reference_params
    from chute.core.solve import IPMParameters

    slow = IPMParameters(p.weight, p.density, p.v0, 1e-12, p.sigma0, p.sigma_f)
    t0 = time.perf_counter()
    with pytest.raises(ModelError, match="step limit|end-time bound"):
        solve_ipm(slow)
    assert time.perf_counter() - t0 < 30.0


def test_batch_kernel_bounds_flag_status_not_hang(reference_params):
    p = reference_params
    res = solve_batch(p.weight, p.density, p.v0, p.sigma0, p.sigma_f, np.array([p.k, 1e-12]))
    assert res.status[0] == 0 and res.status[1] in (1, 3)
    assert math.isnan(res.a_max_g[1])


def test_a_defect_is_still_one_line_not_a_traceback(capsys, monkeypatch):
    # the CLI's last resort: an unexpected exception prints one line, exit 1 (the fuzz tests
    # fail on that line, so a defect is still found)
    from chute.cli import main as cli_main

    def broken(args):
        raise RuntimeError("boom\nsecond line")

    real = cli_main.build_parser

    def patched(only=None):
        parser = real(only)
        parser._subparsers._group_actions[0].choices["simulate"].set_defaults(func=broken)
        return parser

    monkeypatch.setattr(cli_main, "build_parser", patched)
    rc, out, err = run(capsys, "simulate")
    assert rc == 1 and out == "" and err.count("\n") == 1
    assert "internal error: RuntimeError: boom second line (please report)" in err


# 2. the envelope --------------------------------------------------------------------------


@pytest.mark.parametrize(
    "argv, option",
    [
        (["--v0", "1e6 m/s"], "--v0"),
        (["--v0", "1e308 m/s"], "--v0"),
        (["--weight", "1e9 N"], "--weight"),
        (["--weight", "2**1024 N"], "--weight"),
        (["--weight", "9**9**9**9 N"], "--weight"),
        (["--mass", "1 g", "--weight", "205 lbf"], "--mass"),
        (["--k", "1e6"], "--k"),
        (["--density", "1000 kg/m^3"], "--density"),
        (["--density", "1e-300 kg/m^3"], "--density"),
        (["--weight", "1e-12 N"], "--weight"),
        (["--altitude", "90 km"], "--altitude"),
        (["--altitude", "1000 m", "--temperature-offset", "-250 K"], "--temperature-offset"),
        (["--t-ep", "1e6 s"], "--t-ep"),
        (["--v-ff", "1e5 m/s"], "--v-ff"),
        (["--sigma-f", "1e9 m^2"], "--sigma-f"),
        (["--gravity", "0 m/s^2"], "--gravity"),
        (["--cd-final", "50", "--area", "150 ft^2"], "--cd-final"),
    ],
)
def test_impossible_inputs_are_refused_naming_the_option(capsys, argv, option):
    rc, out, err = run(capsys, "simulate", "--json", *argv)
    assert rc == 2 and out == ""
    assert f": error: {option}:" in error_line(err)


@pytest.mark.parametrize(
    "argv, option",
    [
        (["--density", "1e-4 kg/m^3"], "--density"),
        (["--altitude", "80 km"], "--altitude"),
        (["--v-ff", "1 mm/s"], "--v-ff"),
        (["--weight", "5 N"], "--weight"),
        (["--k", "1e-4"], "--k"),
        (["--t-ep", "20 s"], "--t-ep"),
        (["--mass", "95 kg", "--weight", "205 lbf"], "weight / mass"),
        (["--gravity", "3.71 m/s^2", "--weight", "345 N"], "--gravity"),
    ],
)
def test_unusual_inputs_run_with_a_warning(capsys, argv, option):
    rc, out, err = run(capsys, "simulate", "--json", *argv)
    assert rc in (0, 1), err
    assert f"warning: {option}" in err or (option in err and "warning" in err)
    if rc == 0:  # the JSON is chute.api's to_dict(): its warnings name the API field
        field = option.lstrip("-").replace("-", "_")
        assert any(w.startswith(field + " ") for w in json.loads(out)["warnings"])


def test_gravity_relates_weight_and_mass(capsys):
    # on Mars (g = 3.71 m/s^2) a 93 kg jumper weighs 345 N: consistent, no refusal
    rc, out, err = run(capsys, "simulate", "--json", "--gravity", "3.71 m/s^2", "--mass", "93 kg")
    assert rc in (0, 1), err
    if rc == 0:
        d = json.loads(out)["inputs"]
        assert d["weight_n"] == pytest.approx(93 * 3.71, rel=1e-12)
        assert d["mass_kg"] == pytest.approx(93.0, rel=1e-12)


def test_sweep_ranges_are_checked_against_the_envelope(capsys, tmp_path):
    out = tmp_path / "s.csv"
    rc, _, err = run(capsys, "sweep", "--n", "5", "--altitude", "0 ft,1e9 ft", "--output", str(out))
    assert rc == 2 and not out.exists() and ": error: --altitude:" in error_line(err)
    rc, _, err = run(capsys, "sweep", "--n", "5", "--v0", "1 m/s,1e6 m/s", "--output", str(out))
    assert rc == 2 and ": error: --v0:" in error_line(err)
    rc, o, err = run(
        capsys, "sweep", "--n", "5", "--k", "1e-4,0.5", "--output", str(out), "--no-progress"
    )
    assert rc == 0 and "warning: --k" in err and json.loads(o)["warnings"]


# 3. errors name what the user typed -----------------------------------------------------------


@pytest.mark.parametrize(
    "argv, option",
    [
        (["simulate", "--mass", "0 kg"], "--mass"),
        (["simulate", "--slider-area", "-0.3 m^2"], "--slider-area"),
        (["simulate", "--area", "-3 m^2"], "--area"),
        (["simulate", "--sigma0-factor", "-1", "--slider-area", "0.3 m^2"], "--sigma0-factor"),
        (
            [
                "v0",
                "--mass",
                "-3 kg",
                "--v-ff",
                "50 m/s",
                "--t-ep",
                "1 s",
                "--sigma0",
                "2 m^2",
                "--weight",
                "900 N",
                "--density",
                "1 kg/m^3",
            ],
            "--mass",
        ),
        (["synth", "x.csv", "--fluctuation", "-1"], "--fluctuation"),
    ],
)
def test_errors_name_the_option_typed(capsys, tmp_path, monkeypatch, argv, option):
    monkeypatch.chdir(tmp_path)
    rc, _, err = run(capsys, *argv)
    assert rc == 2 and f": error: {option}:" in error_line(err)


def test_api_refuses_values_of_the_wrong_type():
    from chute.errors import InputError
    from chute.simulation import simulate
    from chute.units import ureg

    q = ureg().Quantity
    for kw, field in [
        (dict(canopy=123), "canopy"),
        (dict(weight=q(np.array([900.0, 1000.0]), "N")), "weight"),
        (dict(k=[1, 2]), "k"),
        (dict(weight=912.0), "weight"),
    ]:
        with pytest.raises(InputError) as exc:
            simulate(**kw)
        assert exc.value.field == field
    with pytest.raises(InputError):
        solve_batch([q(900.0, "N"), q(1000.0, "N")], 1.0, 40.0, 2.0, 30.0, 0.08)


# 4. config schema -----------------------------------------------------------------------------


@pytest.mark.parametrize(
    "toml, key",
    [
        ("n = 10.7\n", "--config n"),  # issue 13 item 10: ran 10 designs
        ("n = true\n", "--config n"),  # issue 13 item 10: ran 1 design
        ('n = "10"\n', "--config n"),
        ("n = 10\nfoo = 1\n", "--config foo"),
        ('n = 10\nseed = "1"\n', "--config seed"),
        ("n = 10\nseed = -1\n", "--config seed"),
        ('n = 10\nchunk_size = "5"\n', "--config chunk_size"),
        ("n = 10\nchunk_size = 0\n", "--config chunk_size"),
        ('grid = "weight=3"\n', "--config grid"),
        ("[grid]\nweight = 2.5\n", "--config grid.weight"),
        ("[grid]\nmass = 2\n", "--config grid.mass"),
        ('n = 10\n[ranges]\nmass = ["1 kg", "2 kg"]\n', "--config ranges.mass"),
        ('n = 10\n[ranges]\nweight = ["1 N", "2 N", "3 N"]\n', "--config ranges.weight"),
        ("n = 10\n[ranges]\nweight = true\n", "--config ranges.weight"),
        ('n = 10\nranges = "x"\n', "--config ranges"),
        ("n = 10\nlog = 3\n", "--config log"),
        ("n = 10\n[ranges]\nv0 = ['1e9 m/s']\n", "--config ranges.v0"),
        ("n = [\n", "--config"),
    ],
)
def test_config_schema(capsys, tmp_path, toml, key):
    cfg = tmp_path / "c.toml"
    cfg.write_text(toml)
    out = tmp_path / "o.csv"
    rc, _, err = run(capsys, "sweep", "--config", str(cfg), "--output", str(out))
    assert rc == 2 and not out.exists()
    assert f": error: {key}" in error_line(err)


def test_binary_config_is_refused(capsys, tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_bytes(bytes(range(256)))
    rc, _, err = run(capsys, "sweep", "--config", str(cfg), "--output", str(tmp_path / "o.csv"))
    assert rc == 2 and ": error: --config:" in error_line(err)


# 5. output paths ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "argv, option",
    [
        (["simulate", "--csv", "{dir}"], "--csv"),
        (["simulate", "--csv", ""], "--csv"),
        (["simulate", "--csv", "{dir}/no/such/folder/a.csv"], "--csv"),
        (["simulate", "--csv", "a.txt"], "--csv"),
        (["simulate", "--plot", "a.xyz", "--csv", "{dir}/ok.csv"], "--plot"),
        (["scaling", "--plot", "out.xyz", "--n", "10"], "--plot"),
        (["size-scaling", "--plot", "{dir}"], "--plot"),
        (["sweep", "--n", "3", "--output", "{dir}"], "--output"),
        (["sweep", "--n", "3", "--output", ""], "--output"),
        (["synth", "{dir}"], "OUT.csv"),
    ],
)
def test_output_paths_are_checked_before_work(capsys, tmp_path, argv, option):
    argv = [a.replace("{dir}", str(tmp_path)) for a in argv]
    rc, out, err = run(capsys, *argv)
    assert rc == 2 and out == ""
    assert f": error: {option}:" in error_line(err)
    assert not (tmp_path / "ok.csv").exists()  # nothing was written before the refusal


# 6. signals, stale parts, resume ----------------------------------------------------------------

SWEEP = ["--n", "3000", "--seed", "4", "--chunk-size", "500", "--no-progress"]


def _interrupt_after(monkeypatch, n_chunks: int):
    """Make the sweep raise KeyboardInterrupt when it asks for chunk ``n_chunks``."""
    import chute.studies.sweep as sw

    real = sw.solve_chunk
    calls = {"n": 0}

    def chunk(spec, start, stop, parallel=True):
        if start // 500 >= n_chunks:
            raise KeyboardInterrupt
        calls["n"] += 1
        return real(spec, start, stop, parallel)

    monkeypatch.setattr(sw, "solve_chunk", chunk)
    return calls


@pytest.mark.parametrize("ext", ["csv", "parquet"])
def test_resume_continues_and_matches_an_uninterrupted_run(capsys, tmp_path, monkeypatch, ext):
    from chute.io.sweep_output import read_sweep

    plain = tmp_path / f"plain.{ext}"
    assert main(["sweep", *SWEEP, "--output", str(plain)]) == 0
    target = tmp_path / f"resumed.{ext}"
    with monkeypatch.context() as m:
        _interrupt_after(m, 3)
        assert main(["sweep", *SWEEP, "--output", str(target), "--resume"]) == 130
    assert not target.exists()
    parts = list(tmp_path.glob(f".resumed.{ext}.*.parts"))
    assert len(parts) == 1
    kept = parts[0] / "chunks" if ext == "csv" else None
    n_kept = len(kept.read_text().split()) if kept else len(list(parts[0].glob("*.parquet")))
    assert n_kept == 3  # three complete chunks kept
    calls = _interrupt_after(monkeypatch, 10**9)
    capsys.readouterr()
    assert main(["sweep", *SWEEP, "--output", str(target), "--resume"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert calls["n"] == 3 and summary["resumed_chunks"] == 3  # chunks 3, 4, 5 only
    assert summary["designs"] == 3000 and summary["ok"] == 3000
    assert not list(tmp_path.glob(".resumed*"))  # parts folder removed
    if ext == "csv":
        assert target.read_bytes() == plain.read_bytes()
    else:
        a, b = read_sweep(target), read_sweep(plain)
        assert list(a.columns) == list(b.columns) and len(a) == len(b) == 3000
        assert a.equals(b)  # row for row, NaN in the same places


def test_run_without_resume_removes_abandoned_parts(capsys, tmp_path, monkeypatch):
    target = tmp_path / "a.csv"
    with monkeypatch.context() as m:
        _interrupt_after(m, 2)
        assert main(["sweep", *SWEEP, "--output", str(target), "--resume"]) == 130
    assert list(tmp_path.glob(".a.csv.*.parts"))
    capsys.readouterr()
    assert main(["sweep", *SWEEP, "--output", str(target)]) == 0
    assert "of an interrupted --resume run" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.csv"]


def test_resume_drops_a_chunk_that_was_not_journaled(capsys, tmp_path, monkeypatch):
    # SIGKILL in the middle of appending a chunk: bytes after the last journaled length are
    # cut off by the next run, which recomputes that chunk
    target = tmp_path / "t.csv"
    with monkeypatch.context() as m:
        _interrupt_after(m, 2)
        assert main(["sweep", *SWEEP, "--output", str(target), "--resume"]) == 130
    data = next(tmp_path.glob(".t.csv.*.parts")) / "data.csv"
    with open(data, "ab") as fh:
        fh.write(b"1234.5,6,7\n89,")  # half a chunk
    calls = _interrupt_after(monkeypatch, 10**9)
    assert main(["sweep", *SWEEP, "--output", str(target), "--resume"]) == 0
    assert calls["n"] == 4
    plain = tmp_path / "p.csv"
    assert main(["sweep", *SWEEP, "--output", str(plain)]) == 0
    assert target.read_bytes() == plain.read_bytes()


def test_resume_ignores_the_parts_of_another_sweep(capsys, tmp_path, monkeypatch):
    target = tmp_path / "r.csv"
    with monkeypatch.context() as m:
        _interrupt_after(m, 2)
        assert main(["sweep", *SWEEP, "--output", str(target), "--resume"]) == 130
    other = ["--n", "3000", "--seed", "5", "--chunk-size", "500", "--no-progress"]
    calls = _interrupt_after(monkeypatch, 10**9)
    assert main(["sweep", *other, "--output", str(target), "--resume"]) == 0
    assert calls["n"] == 6  # seed 5 is another sweep: nothing reused
    plain = tmp_path / "p.csv"
    assert main(["sweep", *other, "--output", str(plain)]) == 0
    assert target.read_bytes() == plain.read_bytes()
    assert not list(tmp_path.glob(".r.csv*"))


def test_stale_part_of_a_dead_process_is_removed(capsys, tmp_path):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stale = tmp_path / f".out.csv.{dead.pid}.abc123.part"
    stale.write_text("half")
    live = tmp_path / f".out.csv.{os.getppid()}.xyz789.part"  # a live process: kept
    live.write_text("busy")
    assert main(["simulate", "--csv", str(tmp_path / "out.csv")]) == 0
    assert not stale.exists() and live.exists() and (tmp_path / "out.csv").exists()


def _chute(*argv, cwd):
    code = "import sys; from chute.cli.main import main; sys.exit(main(sys.argv[1:]))"
    return subprocess.Popen(
        [sys.executable, "-c", code, *argv],
        cwd=cwd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _wait_for(pattern: str, folder: Path, proc, timeout: float = 60.0) -> None:
    t0 = time.monotonic()
    while not list(folder.glob(pattern)):
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() - t0 < timeout
        time.sleep(0.02)


BIG = ["--n", "40000000", "--chunk-size", "200000", "--no-progress"]


@pytest.mark.slow
def test_sigterm_removes_temporary_files_and_exits_143(tmp_path):
    proc = _chute("sweep", *BIG, "--output", "big.csv", cwd=tmp_path)
    _wait_for(".big.csv.*.part", tmp_path, proc)
    time.sleep(0.3)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 143, err
    assert "terminated" in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_sigkill_then_resume_finishes_from_the_last_complete_chunk(tmp_path):
    args = ["--n", "1000000", "--chunk-size", "10000", "--seed", "3", "--no-progress"]
    proc = _chute("sweep", *args, "--output", "k.csv", "--resume", cwd=tmp_path)
    _wait_for(".k.csv.*.parts/chunks", tmp_path, proc)
    journal = next(tmp_path.glob(".k.csv.*.parts")) / "chunks"
    while len(journal.read_text().split()) < 2:
        assert proc.poll() is None
        time.sleep(0.01)
    proc.kill()
    proc.wait()
    kept = len(journal.read_text().split())
    assert kept >= 2
    done = _chute("sweep", *args, "--output", "k.csv", "--resume", cwd=tmp_path)
    out, err = done.communicate(timeout=300)
    assert done.returncode == 0, err
    assert json.loads(out)["resumed_chunks"] == kept
    plain = _chute("sweep", *args, "--output", "p.csv", cwd=tmp_path)
    plain.communicate(timeout=300)
    assert (tmp_path / "k.csv").read_bytes() == (tmp_path / "p.csv").read_bytes()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["k.csv", "p.csv"]
