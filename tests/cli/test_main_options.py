"""The new user's friction list (issue 18, item 4): one test an item."""

from __future__ import annotations

import pytest

from chute import api
from chute.cli.main import build_parser, main
from chute.errors import InputError


def run(capsys, *argv):
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


@pytest.mark.parametrize(
    "text", ["normal(100 kg, 8 lbf)", "uniform(90 kg, 900 N)", "normal(205 lbf, 15 lbf, lo=60 kg)"]
)
def test_mixed_units_inside_a_distribution_are_refused(text):
    with pytest.raises(InputError) as info:
        api.dispersion(weight=text, n=100, sensitivity_n=0, human_n=0)
    assert info.value.field == "weight"
    assert "mixes kinds of units" in info.value.message
    assert "mass" in info.value.message and "force" in info.value.message


def test_one_kind_of_unit_is_accepted():
    d = api.dispersion(weight="normal(100 kg, 8 lb)", n=100, sensitivity_n=0, human_n=0)
    assert d.counts["samples"] == 100


def test_design_vary_choices_cover_the_scalar_inputs():
    from chute.studies.dispersion.design import VARIABLES

    wanted = {"k", "area", "t_ep", "weight", "v_ff", "altitude", "slider_mass", "slider_area"}
    assert wanted <= set(VARIABLES)


def test_csv_and_plot_say_wrote_file(capsys, tmp_path):
    csv, png = tmp_path / "a.csv", tmp_path / "a.png"
    rc, _, err = run(capsys, "simulate", "--csv", str(csv), "--plot", str(png))
    assert rc == 0
    assert f"chute simulate: wrote {csv}" in err and f"chute simulate: wrote {png}" in err
    rc, _, err = run(capsys, "simulate", "--quiet", "--csv", str(csv))
    assert rc == 0 and err == ""


@pytest.mark.parametrize("cmd", ["dispersion", "sweep", "design", "flysight"])
def test_long_commands_have_progress_and_no_progress(cmd, capsys):
    assert main([cmd, "--help"]) == 0
    out = capsys.readouterr().out
    assert "--progress" in out and "--no-progress" in out


def test_no_progress_bar_off_a_terminal(capsys):
    rc, _, err = run(capsys, "dispersion", "--weight", "normal(205 lbf, 15 lbf)", "--n", "2000")
    assert rc == 0 and "%|" not in err


def test_sweep_warns_before_a_large_output(capsys, tmp_path, monkeypatch):
    from chute.studies import sweep

    assert sweep.output_size(10**8, "parquet") == pytest.approx(1.05e10)
    assert sweep.output_size(10**8, "csv") == pytest.approx(2.1e10)
    monkeypatch.setattr(sweep, "LARGE_OUTPUT", 1000)
    out = tmp_path / "s.csv"
    rc, _, err = run(capsys, "sweep", "--n", "100", "--output", str(out))
    assert rc == 0
    assert "will take about" in err and "GB" in err
    assert err.index("will take about") < err.index("wrote")  # said before the write


def test_version(capsys):
    with pytest.raises(SystemExit) as info:
        build_parser().parse_args(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out.startswith("chute ")


def test_serve_help_lists_the_five_tabs(capsys):
    assert main(["serve", "--help"]) == 0
    out = " ".join(capsys.readouterr().out.split())
    for tab in (
        "Opening explorer",
        "Design map & scaling law",
        "Classical methods",
        "Dispersion",
        "Jump analysis",
    ):
        assert tab in out, tab


def test_flysight_help_opens_with_plain_text(capsys):
    assert main(["flysight", "--help"]) == 0
    out = capsys.readouterr().out
    description = out.split("\n\n")[1]
    assert description.startswith("Find the opening") and "``" not in description
