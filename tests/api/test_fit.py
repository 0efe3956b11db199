"""chute.api.fit: the library face of ``chute fit``."""

from __future__ import annotations

import json

import pytest

from chute import api
from chute.cli.main import main
from chute.errors import InputError
from chute.io.jsonout import dumps


@pytest.fixture(scope="module")
def jumps(tmp_path_factory):
    """Two small synthetic riser-load jumps (200 Hz)."""
    folder = tmp_path_factory.mktemp("fit")
    ref, other = folder / "ref.csv", folder / "j1.csv"
    api.synth(output=ref, rate="200 Hz", seed=1)
    api.synth(output=other, rate="200 Hz", seed=2, t_ep="0.9 s")
    return ref, other


def as_json(result) -> dict:
    """``result.to_dict()`` as ``--json`` prints it (NaN is null in JSON)."""
    return json.loads(dumps(result.to_dict()))


def _cli_json(capsys, *argv) -> dict:
    capsys.readouterr()
    assert main([*argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_fit_is_the_cli_json(jumps, capsys):
    ref, other = jumps
    want = _cli_json(
        capsys, "fit", str(ref), "--predict", str(other), "--weight", "205 lbf",
        "--line-frequency", "none", "--fit-sigma0",
    )  # fmt: skip
    r = api.fit(
        reference=str(ref),
        predict=[str(other)],
        weight="205 lbf",
        line_frequency="none",
        fit_sigma0=True,
    )
    assert as_json(r) == want
    assert set(want) == {"reference", "predictions", "warnings"}
    frame = r.to_frame()
    assert frame["role"].tolist() == ["reference", "prediction"]
    assert frame["k"].iloc[0] == want["reference"]["k"]
    assert frame["a_max_g_model"].iloc[1] == want["predictions"][0]["a_max_g_model"]


def test_fit_options_translate_as_the_cli(jumps, capsys):
    ref, _ = jumps
    want = _cli_json(
        capsys, "fit", str(ref), "--no-fit-t-ep", "--k", "0.1", "--stage-source", "peak"
    )
    r = api.fit(reference=ref, fit_t_ep=False, k_start=0.1, stage_source="peak")
    assert as_json(r) == want
    assert want["reference"]["fit_t_ep"] is False and want["reference"]["stage_source"] == "peak"


def test_plot(jumps):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ref, other = jumps
    r = api.fit(reference=ref, predict=[other], line_frequency="none")
    fig = r.plot()
    assert len([a for a in fig.axes if a.get_visible()]) == 2
    plt.close(fig)
    _, ax = plt.subplots()
    assert r.plot(ax=ax) is ax
    plt.close("all")


def test_defaults_live_in_the_signature():
    d = api.defaults(api.fit)
    assert d["model"] == "ipm" and d["stage_source"] == "auto"
    assert d["line_frequency"] == "auto" and d["fit_t_ep"] is True and d["predict"] == ()


@pytest.mark.parametrize(
    "kw, field",
    [
        (dict(foo=1), "foo"),
        (dict(t_ep="1 s"), "t_ep"),  # measured, not an input
        (dict(v_ff="176"), "v_ff"),
        (dict(k_start=-1), "k_start"),
        (dict(line_frequency="-3 Hz"), "line_frequency"),
        (dict(line_frequency="x"), "line_frequency"),
        (dict(payload_mass="0 kg"), "payload_mass"),
        (dict(stage_source="switch"), "stage_source"),  # the record has no switch
        (dict(stage_source="hand"), "stage_source"),
        (dict(canopy_mass="3 kg"), "canopy_mass"),  # sequence only
        (dict(fit_fill_time=True), "fit_fill_time"),
        (dict(model="sequence", predict=["x.csv"]), "predict"),
        (dict(model="sequence", payload_mass="80 kg"), "payload_mass"),
        (dict(model="sequence", weight="200"), "weight"),
        (dict(model="x"), "model"),
    ],
)
def test_bad_inputs_name_the_api_field(jumps, kw, field):
    with pytest.raises(InputError) as exc:
        api.fit(reference=jumps[0], **kw)
    assert exc.value.field == field


def test_bad_files_name_reference_or_predict(jumps, tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("a,b\n1,2\n")
    for kw, field, name in (
        (dict(reference=bad), "reference", "bad.csv"),
        (dict(reference=tmp_path / "missing.csv"), "reference", "missing.csv"),
        (dict(reference=jumps[0], predict=[bad]), "predict", "bad.csv"),
    ):
        with pytest.raises(InputError) as exc:
            api.fit(**kw)
        assert exc.value.field == field and name in exc.value.message


def test_cli_keeps_the_option_spelling(jumps, capsys, tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("a,b\n1,2\n")
    capsys.readouterr()
    assert main(["fit", str(bad)]) == 2
    assert capsys.readouterr().err.startswith("chute fit: error: REF.csv: ")
    assert main(["fit", str(jumps[0]), "--t-ep", "1 s"]) == 2
    assert "error: --t-ep: is not an option of fit" in capsys.readouterr().err
    assert main(["fit", str(jumps[0]), "--stage-source", "switch"]) == 2
    assert "error: --stage-source:" in capsys.readouterr().err


def test_k_is_the_deprecated_name_of_k_start(jumps):
    """``fit(k=)`` was the start value of the fitted K; it is ``k_start`` now (``k`` is the
    canopy's K everywhere else), kept for one release with a DeprecationWarning."""
    ref, _ = jumps
    with pytest.warns(DeprecationWarning, match="use k_start="):
        old = api.fit(reference=ref, k=0.1, fit_t_ep=False)
    new = api.fit(reference=ref, k_start=0.1, fit_t_ep=False)
    assert old.to_dict()["reference"]["k"] == new.to_dict()["reference"]["k"]
