"""Issue 13: one test per defect found by the bad-input corpus (items 1 and 9, FlySight, are
tested with the FlySight code). Each test failed before its fix."""

from __future__ import annotations

import json

import numpy as np
import pytest

from chute.cli.main import main
from chute.core.batch import solve_batch
from chute.core.solve import IPMParameters, solve_ipm
from chute.errors import InputError, ModelError


def run(capsys, *argv):
    """``chute ARGV`` in-process: (exit status, stdout, stderr)."""
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def one_line_error(err: str, option: str) -> None:
    """stderr is one error line naming ``option`` (warnings may precede it), no traceback."""
    lines = [x for x in err.splitlines() if ": error: " in x]
    assert len(lines) == 1 and f": error: {option}" in lines[0], err
    assert "Traceback" not in err and "internal error" not in err


def test_item2_single_solve_reaches_sigma_f_below_final_terminal_speed(capsys):
    # v0 = 40 m/s is below the terminal speed under Sigma_f at rho = 1e-4 (~63 m/s): the speed
    # rises, and the old bound (which assumed v >= v_T(Sigma_f)) stopped the run at 2.4 s
    rc, out, err = run(
        capsys, "simulate", "--density", "1e-4 kg/m^3", "--v0", "40 m/s", "--k", "0.001", "--json"
    )
    assert rc == 0, err
    d = json.loads(out)
    p = d["inputs"]
    ref = solve_batch(
        p["weight_n"], p["density_kg_m3"], p["v0_m_s"], p["sigma0_m2"], p["sigma_f_m2"], p["k"]
    )
    assert int(ref.status) == 0
    assert d["t_f_s"] == pytest.approx(float(ref.t_f_s), rel=1e-7)  # two independent solvers
    assert d["v_f_m_s"] > p["v0_m_s"]  # it did start below and speed up


def test_item2_message_does_not_say_k_zero_when_k_is_not(reference_params):
    p = reference_params
    huge = IPMParameters(p.weight, p.density, p.v0, p.k, p.sigma0, 1e308)
    with pytest.raises(ModelError) as exc:
        solve_ipm(huge)
    assert "K = 0" not in str(exc.value) and "overflow" in str(exc.value)
    zero = IPMParameters(p.weight, p.density, p.v0, 0.0, p.sigma0, p.sigma_f)
    with pytest.raises(ModelError, match="K = 0"):
        solve_ipm(zero)


def test_item3_payload_accelerating_throughout_is_said_not_a_negative_shock(capsys):
    rc, out, err = run(capsys, "simulate", "--weight", "1e6 N", "--json")
    assert rc == 0
    d = json.loads(out)
    assert d["accelerating_throughout"] is True
    assert d["a_max_g"] is None and d["t_max_s"] is None and d["a_max_location"] == "none"
    assert any("no opening shock" in w for w in d["warnings"])
    # independent check on the series: the deceleration is never positive
    p = d["inputs"]
    sol = solve_ipm(
        IPMParameters(
            p["weight_n"], p["density_kg_m3"], p["v0_m_s"], p["k"], p["sigma0_m2"], p["sigma_f_m2"]
        )
    )
    assert sol.a.max() <= 0.0 and sol.accelerating_throughout
    rc, out, err = run(capsys, "simulate", "--weight", "1e6 N")
    assert out.startswith("no opening shock")
    # the 1e9 N is beyond the envelope: refused, naming the option
    rc, out, err = run(capsys, "simulate", "--weight", "1e9 N", "--json")
    assert rc == 2 and out == ""
    one_line_error(err, "--weight")


def test_item4_si_array_api_refuses_quantities(reference_params):
    from chute.core.universal import universal_lookup
    from chute.units import ureg

    p, q = reference_params, ureg().Quantity
    with pytest.raises(InputError) as exc:
        solve_batch(q(205.0, "lbf"), p.density, p.v0, p.sigma0, p.sigma_f, p.k)
    assert exc.value.field == "weight" and "units" in exc.value.message
    with pytest.raises(InputError) as exc:
        solve_batch(p.weight, p.density, q(np.array([39.0, 40.0]), "m/s"), p.sigma0, p.sigma_f, p.k)
    assert exc.value.field == "v0"
    with pytest.raises(InputError):
        IPMParameters(q(205.0, "lbf"), p.density, p.v0, p.k, p.sigma0, p.sigma_f)
    with pytest.raises(InputError):
        universal_lookup(q(100.0, "m"), 1.0, 10.0)
    # the converted magnitude is accepted and agrees with the single solve
    w = q(205.0, "lbf").to("N").magnitude
    res = solve_batch(w, p.density, p.v0, p.sigma0, p.sigma_f, p.k)
    ref = solve_ipm(IPMParameters(w, p.density, p.v0, p.k, p.sigma0, p.sigma_f))
    assert float(res.a_max_g) == pytest.approx(ref.a_max_g, rel=1e-8)


def test_item5_grid_overflow_and_all_invalid_sweep_are_errors(capsys, tmp_path):
    out = tmp_path / "g.csv"
    rc, _, err = run(
        capsys, "sweep", "--grid", "weight=4294967296,v0=2147483648", "--output", str(out)
    )
    assert rc == 2 and not out.exists()
    one_line_error(err, "--grid")
    rc, _, err = run(
        capsys,
        "sweep",
        "--n",
        "10",
        "--sigma0",
        "3 m^2,4 m^2",
        "--sigma-f",
        "1 m^2,2 m^2",
        "--output",
        str(out),
    )
    assert rc == 2 and not out.exists()
    one_line_error(err, "--sigma-f")
    assert "every design is invalid" in err


def test_item5_sweep_with_no_solved_design_leaves_no_file(capsys, tmp_path, monkeypatch):
    # designs that all fail in the solver (not detectable from the ranges): exit 1, no file
    import chute.studies.sweep as sw

    real = sw.solve_chunk

    def failing(spec, start, stop, parallel=True):
        cols = real(spec, start, stop, parallel)
        cols["status"] = np.full_like(cols["status"], 3)
        return cols

    monkeypatch.setattr(sw, "solve_chunk", failing)
    out = tmp_path / "none.csv"
    rc, _, err = run(capsys, "sweep", "--n", "20", "--output", str(out), "--no-progress")
    assert rc == 1 and not out.exists()
    assert "no design of the sweep was solved" in err and "step limit" in err


def test_item6_synth_refuses_negative_mass_negative_seed_and_huge_records(
    capsys, tmp_path, reference_deployment
):
    from chute.riser.synth import SynthConfig, synthesize

    out = tmp_path / "s.csv"
    rc, _, err = run(capsys, "synth", str(out), "--payload-mass", "-1 kg")
    assert rc == 2 and not out.exists()
    one_line_error(err, "--payload-mass")
    rc, _, err = run(capsys, "synth", str(out), "--seed", "-1")
    assert rc == 2 and not out.exists()
    one_line_error(err, "--seed")
    rc, _, err = run(capsys, "synth", str(out), "--t-ep", "1e5 s")
    assert rc == 2 and not out.exists()
    one_line_error(err, "--t-ep")
    # the library bounds the record length before allocating it (1e5 s at 1 kHz ~ 1e9 samples)
    cfg = SynthConfig(**reference_deployment, t_ep=1e5, k=0.0786)
    with pytest.raises(InputError, match="samples"):
        synthesize(cfg)


@pytest.mark.parametrize(
    "argv, option",
    [
        (["universal", "--r-p", "1,2", "--z0", "1,2,3", "--sigma-ratio", "10"], "--r-p"),
        (["size-scaling", "--sigma", "1e308"], "--sigma"),
    ],
)
def test_item7_former_tracebacks_are_one_line_errors(capsys, argv, option):
    rc, _, err = run(capsys, *argv)
    assert rc == 2
    one_line_error(err, option)


def test_item7_fit_with_zero_payload_mass(capsys, tmp_path):
    ref = tmp_path / "ref.csv"
    assert main(["synth", str(ref), "--rate", "200 Hz", "--seed", "1"]) == 0
    capsys.readouterr()
    rc, _, err = run(capsys, "fit", str(ref), "--payload-mass", "0 kg")
    assert rc == 2
    one_line_error(err, "--payload-mass")


def test_item7_scaling_input_with_missing_or_text_columns(capsys, tmp_path):
    missing = tmp_path / "missing.csv"
    missing.write_text("v0_m_s,r_p\n1,2\n")
    text = tmp_path / "text.csv"
    text.write_text("v0_m_s,r_p,a_max_g,t_max_s,t_f_s,status\nx,1,2,3,4,0\n")
    for path in (missing, text):
        rc, _, err = run(capsys, "scaling", "--input", str(path))
        assert rc == 2
        one_line_error(err, "--input")


def test_item8_nan_and_inf_riser_samples_are_reported(capsys, tmp_path):
    from chute.io.riser import read_riser_csv

    ref = tmp_path / "ref.csv"
    assert main(["synth", str(ref), "--rate", "200 Hz", "--seed", "1"]) == 0
    capsys.readouterr()
    lines = ref.read_text().splitlines()
    for row, col, bad in ((100, 1, "nan"), (150, 2, "inf")):
        cells = lines[row].split(",")
        cells[col] = bad
        lines[row] = ",".join(cells)
    ref.write_text("\n".join(lines) + "\n")
    rec = read_riser_csv(ref)
    assert len(rec.interpolated) == 2
    (c1, t1), (c2, t2) = sorted(rec.interpolated, key=lambda x: x[1])
    assert c1.startswith("LF") and t1 == pytest.approx(99 * 0.005)
    assert c2.startswith("RF") and t2 == pytest.approx(149 * 0.005)
    rc, out, err = run(capsys, "fit", str(ref), "--json")
    assert rc == 0, err
    d = json.loads(out)["reference"]["interpolated_samples"]
    assert d["count"] == 2 and {w["column"] for w in d["where"]} == {c1, c2}
    assert "2 missing or non-finite force samples interpolated" in err


# item 10's config values (n = 10.7, n = true) are cases of tests/cli/test_main_bounds.py::
# test_config_schema, with the rest of the schema


def test_item10_duplicate_grid_variable_and_empty_csv_path(capsys, tmp_path):
    out = tmp_path / "o.csv"
    rc, _, err = run(capsys, "sweep", "--grid", "weight=3,weight=4", "--output", str(out))
    assert rc == 2 and not out.exists()
    one_line_error(err, "--grid")
    rc, out_text, err = run(capsys, "simulate", "--csv", "")
    assert rc == 2 and out_text == ""
    one_line_error(err, "--csv")
