"""The CLI contract of `chute simulate`, `chute v0` and `chute canopies`."""

import json
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from chute.cli.main import main
from chute.core.solve import IPMParameters, solve_ipm


def run(capsys, *argv):
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def test_default_summary(capsys):
    rc, out, err = run(capsys, "simulate")
    assert rc == 0 and err == ""
    assert out.splitlines()[0].startswith("a_max ")
    assert "Sabre 150" in out


JSON_KEYS = {
    "a_max_g",
    "t_max_s",
    "t_f_s",
    "t_f_estimate_s",
    "v0_m_s",
    "v_f_m_s",
    "r_p",
    "z0",
    "inputs",
}
INPUT_KEYS = {"weight_n", "mass_kg", "density_kg_m3", "v0_m_s", "k", "sigma0_m2", "sigma_f_m2"}


@pytest.mark.parametrize(
    "argv",
    [
        [],
        [
            "--weight",
            "93 kg",
            "--altitude",
            "1500 m",
            "--v0",
            "38 m/s",
            "--k",
            "0.12",
            "--sigma0",
            "1.5 m^2",
            "--sigma-f",
            "30 m^2",
        ],
        ["--canopy", "Sabre 120", "--weight", "180 lbf", "--v-ff", "160 ft/s", "--t-ep", "0.9 s"],
        ["--mass", "6 slug", "--density", "0.0020 slug/ft^3", "--v0", "140 ft/s", "--k", "0.3"],
    ],
)
def test_json_matches_reference_solve(capsys, argv):
    rc, out, _ = run(capsys, "simulate", "--json", *argv)
    assert rc == 0
    d = json.loads(out)
    assert JSON_KEYS <= d.keys() and INPUT_KEYS <= d["inputs"].keys()
    i = d["inputs"]
    ref = solve_ipm(
        IPMParameters(
            i["weight_n"],
            i["density_kg_m3"],
            i["v0_m_s"],
            i["k"],
            i["sigma0_m2"],
            i["sigma_f_m2"],
            mass=i["mass_kg"],
        ),
        rtol=1e-13,
    )
    for key, attr in (("a_max_g", "a_max_g"), ("t_max_s", "t_max_s"), ("t_f_s", "t_f_s")):
        assert d[key] == pytest.approx(getattr(ref, attr), rel=1e-6)


def test_csv_and_plot_files(capsys, tmp_path):
    csv, png = tmp_path / "ts.csv", tmp_path / "fig.png"
    rc, _, _ = run(capsys, "simulate", "--csv", str(csv), "--plot", str(png))
    assert rc == 0
    header = csv.read_text().splitlines()[0]
    assert header == "t [s],v [m/s],a [m/s^2],a [g],sigma [m^2],dsigma [m^2/s]"
    data = np.loadtxt(csv, delimiter=",", skiprows=1)
    assert data.shape[1] == 6 and data[0, 0] == 0.0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(tmp_path.glob("*.part"))


def test_v0_command(capsys):
    rc, out, _ = run(
        capsys,
        "v0",
        "--v-ff",
        "176 ft/s",
        "--t-ep",
        "1.18 s",
        "--sigma0",
        "20 ft^2",
        "--weight",
        "205 lbf",
        "--density",
        "0.00211 slug/ft^3",
        "--json",
    )
    d = json.loads(out)
    assert rc == 0 and {"v0_m_s", "v_t_m_s"} <= d.keys()
    assert d["v_t_m_s"] == pytest.approx(
        (2 * 911.8854311 / (1.0874493 * 1.8580608)) ** 0.5, rel=1e-6
    )


def test_canopies_command(capsys):
    rc, out, _ = run(capsys, "canopies")
    assert rc == 0 and "Trilobe 320" in out
    rc, out, _ = run(capsys, "canopies", "--json")
    assert len(json.loads(out)) == 8


BAD = [
    (["--weight", "205"], "--weight"),  # missing unit
    (["--weight", "205 m/s"], "--weight"),  # wrong dimension
    (["--weight=-205 lbf"], "--weight"),  # negative
    (["--sigma0", "0 ft^2"], "--sigma0"),  # zero
    (["--v0", "nan m/s"], "--v0"),  # NaN
    (["--sigma-f", "15 ft^2"], "--sigma-f"),  # sigma_f <= sigma0
    (["--canopy", "Sabre 999"], "--canopy"),  # unknown canopy
    (["--k", "fast"], "--k"),  # not a number
    (["--k", "0"], "--k"),  # zero where it must be positive
    (["--altitude", "90 km"], "--altitude"),  # outside the atmosphere
    (["--csv", "/no/such/dir/out.csv"], "--csv"),  # unwritable file
    (["--density", "1 kg/m^3", "--altitude", "0 m"], "--altitude"),  # exclusive options
    (["--bogus"], "unrecognized"),
]


@pytest.mark.parametrize("argv, field", BAD)
def test_bad_input_one_line_exit_2(capsys, argv, field):
    rc, out, err = run(capsys, "simulate", *argv)
    assert rc == 2
    assert out == ""
    assert len(err.strip().splitlines()) == 1 and field in err


def test_bad_input_through_the_real_entry_point(tmp_path):
    target = tmp_path / "keep.csv"
    target.write_text("precious")
    p = subprocess.run(
        [
            sys.executable,
            "-m",
            "chute.cli.main",
            "simulate",
            "--weight",
            "205",
            "--csv",
            str(target),
        ],
        capture_output=True,
        text=True,
    )
    assert p.returncode == 2
    assert "Traceback" not in p.stderr and len(p.stderr.strip().splitlines()) == 1
    assert target.read_text() == "precious"  # nothing already written is lost


@settings(max_examples=25, deadline=None, derandomize=True)
@given(
    w=st.floats(400, 1500),
    rho=st.floats(0.6, 1.3),
    v0=st.floats(15, 80),
    k=st.floats(0.005, 1.0),
    s0=st.floats(0.3, 5.0),
    ratio=st.floats(1.2, 60),
)
def test_json_matches_reference_for_any_valid_inputs(w, rho, v0, k, s0, ratio):
    # `chute simulate --json` (default tolerance) against solve_ipm at rtol 1e-13, <= 1e-6 relative
    import contextlib
    import io

    argv = [
        "simulate",
        "--json",
        "--weight",
        f"{w!r} N",
        "--density",
        f"{rho!r} kg/m^3",
        "--v0",
        f"{v0!r} m/s",
        "--k",
        repr(k),
        "--sigma0",
        f"{s0!r} m^2",
        "--sigma-f",
        f"{s0 * ratio!r} m^2",
    ]
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(argv) == 0
    d = json.loads(buf.getvalue())
    ref = solve_ipm(IPMParameters(w, rho, v0, k, s0, s0 * ratio), rtol=1e-13)
    assert d["accelerating_throughout"] == ref.accelerating_throughout
    assert d["t_f_s"] == pytest.approx(ref.t_f_s, rel=1e-6)
    if ref.accelerating_throughout:  # no opening shock: documented nulls (issue 13 item 3)
        assert d["a_max_g"] is None and d["a_max_location"] == "none"
        return
    assert d["a_max_location"] == ref.a_max_location
    assert d["a_max_g"] == pytest.approx(ref.a_max_g, rel=1e-6)
    assert d["t_f_s"] == pytest.approx(ref.t_f_s, rel=1e-6)
    # (t_max is exactly 0 when the peak is at the start: compare on the scale of t_f there)
    assert d["t_max_s"] == pytest.approx(ref.t_max_s, rel=1e-6, abs=1e-6 * ref.t_f_s)
