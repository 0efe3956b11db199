"""The whole-opening model: interface, bounds, input errors and the `--model sequence` CLI."""

import csv
import dataclasses
import json
import math

import numpy as np
import pytest

from chute.cli.main import main
from chute.core.opening.model import (
    STAGES,
    OpeningParameters,
    rhs,
    stage_args,
    stiffness_from_frequency,
)
from chute.core.opening.solve import solve_opening
from chute.errors import InputError, ModelError
from chute.opening_scenario import simulate_opening


def _p(**kw):
    base = dict(
        m_p=90.0, m_c=3.0, density=1.087, v_ff=53.6, t_ep=1.18, k=0.0786, sigma0=1.86,
        sigma_f=32.5, line_stiffness=stiffness_from_frequency(6.0, 90.0, 3.0, 0.02, 1.087, 32.5),
    )  # fmt: skip
    base.update(kw)
    return OpeningParameters(**base)


def run(capsys, *argv):
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def test_stages_partition_the_run_and_peaks_are_consistent():
    s = solve_opening(_p())
    assert [st.name for st in s.stages] == list(STAGES)
    assert s.stages[0].t_start == 0.0
    for a, b in zip(s.stages, s.stages[1:], strict=False):
        assert a.t_end == b.t_start
    assert s.stage_of("early_pressurization").t_end == pytest.approx(1.18)
    assert s.a_max_g == max(st.peak_g for st in s.stages)
    assert s.imu_peak_g >= np.max(s.imu_g) - 1e-9
    assert s.sigma[-1] == pytest.approx(32.5)
    # the sampled deceleration never exceeds the refined stage peaks
    assert np.max(s.decel_g) <= s.a_max_g + 1e-9


def test_rhs_is_a_pure_function_of_t_y_p():
    p = _p()
    args = stage_args(p, 0)
    drag_p = 0.5 * 1.087 * 0.5 * 53.6 * 53.6  # payload drag, Sigma_p 0.5 m^2
    # slack lines (canopy 2.9 m above, rest length 3 m): gravity and drag only
    y = np.array([0, 0, 0, 53.6, 0, -2.9, 0, 43.6, 1.86, 0.0])
    d1, d2 = rhs(0.0, y, args), rhs(0.0, y.copy(), args)
    assert np.array_equal(d1, d2) and d1.shape == (10,)
    assert d1[3] == pytest.approx(9.80665 - drag_p / 90.0)
    # stretched 0.1 m, no relative speed: the spring pulls the payload up with k_l x 0.1 m
    y = np.array([0, 0, 0, 53.6, 0, -3.1, 0, 53.6, 1.86, 0.0])
    d = rhs(0.0, y, args)
    assert d[3] == pytest.approx(9.80665 - (drag_p + p.line_stiffness * 0.1) / 90.0)


def test_step_limit_raises_model_error_naming_the_bound():
    with pytest.raises(ModelError, match="step limit"):
        solve_opening(_p(), max_evals=50)


@pytest.mark.parametrize(
    "kw,field",
    [
        (dict(m_c=0.0), "m_c"),
        (dict(sigma_f=1.0), "sigma_f"),
        (dict(path_angle=2.0), "path_angle"),
        (dict(snatch_dv=60.0), "snatch_dv"),
        (dict(k=0.0), "k"),
        (dict(density=-1.0), "density"),
    ],
)
def test_bad_parameters_name_the_field(kw, field):
    with pytest.raises(InputError) as e:
        _p(**kw)
    assert e.value.field == field


def test_imperial_inputs_give_the_same_solve():
    a = simulate_opening(canopy_mass="3 kg", line_length="3 m", snatch_speed="10 m/s")
    b = simulate_opening(
        canopy_mass=f"{3 / 0.45359237} lb", line_length=f"{3 / 0.3048} ft",
        snatch_speed=f"{10 / 0.3048} ft/s",
    )  # fmt: skip
    assert a.solution.a_max_g == pytest.approx(b.solution.a_max_g, rel=1e-9)


def test_cli_sequence_json_keys(capsys):
    rc, out, err = run(capsys, "simulate", "--json")
    ipm_keys = set(json.loads(out))
    rc, out, err = run(capsys, "simulate", "--model", "sequence", "--json")
    assert rc == 0 and err == ""
    d = json.loads(out)
    assert ipm_keys <= set(d)
    assert set(json.loads(run(capsys, "simulate", "--json")[1])["inputs"]) <= set(d["inputs"])
    assert [st["name"] for st in d["stages"]] == list(STAGES)
    for st in d["stages"]:
        assert {"name", "t_start_s", "t_end_s", "peak_g"} <= set(st)
    assert d["a_max_g"] == max(st["peak_g"] for st in d["stages"] if st["peak_g"] is not None)
    assert d["imu_peak_g"] >= d["a_max_g"]


def test_cli_ipm_default_unchanged_by_the_new_options(capsys):
    from chute.simulation import simulate

    rc, out, _ = run(capsys, "simulate", "--model", "ipm", "--json")
    assert json.loads(out)["a_max_g"] == pytest.approx(simulate().solution.a_max_g, rel=1e-12)


def test_cli_sequence_options_are_parsed_with_units(capsys):
    rc, out, _ = run(
        capsys, "simulate", "--model", "sequence", "--canopy-mass", "7 lb",
        "--line-frequency", "5 Hz", "--line-damping", "0.2", "--path-angle", "60 deg",
        "--glide-ratio", "2.8", "--json",
    )  # fmt: skip
    d = json.loads(out)["inputs"]
    assert d["canopy_mass_kg"] == pytest.approx(7 * 0.45359237)
    assert d["line_frequency_hz"] == 5.0 and d["line_damping"] == 0.2
    assert d["path_angle_deg"] == pytest.approx(60.0) and d["glide_ratio"] == 2.8


@pytest.mark.parametrize(
    "argv,option",
    [
        (["--model", "sequence", "--canopy-mass", "3"], "--canopy-mass"),
        (["--model", "sequence", "--path-angle", "90"], "--path-angle"),
        (["--model", "sequence", "--line-frequency", "6 m"], "--line-frequency"),
        (["--model", "sequence", "--canopy-mass", "300 kg"], "--canopy-mass"),
        (["--canopy-mass", "3 kg"], "--canopy-mass"),  # a sequence option with --model ipm
        (["--model", "sequence", "--v0", "38 m/s"], "--v0"),
        (["--model", "sequence", "--fill-time", "2 s"], "--fill-time"),
        (["--model", "sequence", "--snatch-speed", "60 m/s"], "--snatch-speed"),
    ],
)
def test_cli_bad_sequence_input_is_one_line_exit_2(capsys, argv, option):
    rc, out, err = run(capsys, "simulate", *argv)
    assert rc == 2
    assert err.strip().count("\n") == 0 and option in err


def test_cli_sequence_csv_and_plot(tmp_path, capsys):
    f_csv, f_png = tmp_path / "o.csv", tmp_path / "o.png"
    rc, out, _ = run(
        capsys, "simulate", "--model", "sequence", "--csv", str(f_csv), "--plot", str(f_png)
    )
    assert rc == 0 and out.startswith("a_max ")
    rows = list(csv.reader(f_csv.open()))
    assert rows[0][0] == "t [s]" and len(rows) > 1000
    assert f_png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plot_functions_take_and_return_axes():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from chute.plotting.opening import plot_opening_areas, plot_opening_loads, plot_opening_speeds

    s = solve_opening(_p())
    fig, ax = plt.subplots()
    for fn in (plot_opening_loads, plot_opening_speeds, plot_opening_areas):
        assert fn(s, ax) is ax
    plt.close(fig)


def test_rigid_lines_and_lift_turn_the_path():
    s = solve_opening(dataclasses.replace(_p(), line_stiffness=None))
    assert s.stages[0].t_end == 0.0 and math.isnan(s.stages[0].peak_g)
    assert s.u_p[-1] > 5.0  # flying forward in glide


def test_fill_time_softens_the_snatch():
    peaks = [solve_opening(_p(t_fill=tf)).stage_of("line_stretch").imu_peak_g for tf in (0, 0.1)]
    assert peaks[1] < peaks[0]
    s = solve_opening(_p(t_fill=0.1))
    i = np.searchsorted(s.t, 0.05)
    assert s.sigma_drag[i] == pytest.approx(1.86 * s.t[i] / 0.1, rel=1e-9)  # linear growth


def test_the_solution_scalars_have_twins_with_their_unit_in_the_name():
    # the attribute of the same name as the JSON key (simulate --model sequence --json)
    sim = simulate_opening()
    s, d = sim.solution, sim.to_dict()
    assert s.t_max_s == s.t_max == d["t_max_s"]
    assert s.v0_m_s == s.v0 == d["v0_m_s"] and s.v_f_m_s == d["v_f_m_s"]
    assert s.t_imu_peak_s == d["t_imu_peak_s"] and s.t_full_s == s.t_full
    assert (s.v0_canopy_m_s, s.v_end_m_s, s.w_end_m_s) == (s.v0_canopy, s.v_end, s.w_end)
    for stage in s.stages:
        sd = stage.to_dict()
        for key in ("t_start_s", "t_end_s", "t_peak_s", "t_imu_peak_s", "riser_peak_n"):
            assert getattr(stage, key) == sd[key] or math.isnan(sd[key])
