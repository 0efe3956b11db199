"""Every result of a chute.api function follows one protocol (chute.core.results):
``to_dict()`` a dict, ``to_frame()`` a DataFrame, ``plot(ax)`` on one Axes (the main panel of a
multi-panel result) or on the documented sequence of Axes, never a bare TypeError, and
``save(path)`` a valid PNG, SVG or PDF (checked by the files' signatures), refusing ``.txt``.

Also: the three results whose JSON is a list print exactly that list, the deprecated names warn
and give the new ones' values, and every ``--plot`` goes through ``save`` (the suffix's format).
"""

from __future__ import annotations

import json
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

from chute import api  # noqa: E402
from chute.catalog import canopies  # noqa: E402
from chute.cli.main import main  # noqa: E402
from chute.core.results import json_document  # noqa: E402
from chute.errors import InputError  # noqa: E402

MAGIC = {
    "png": lambda b: b.startswith(b"\x89PNG\r\n\x1a\n"),
    "pdf": lambda b: b.startswith(b"%PDF-"),
    "svg": lambda b: b.lstrip().startswith(b"<?xml") and b"<svg" in b[:2000],
}

SMALL_DISPERSION = dict(
    weight="normal(205 lbf, 15 lbf)", n=2000, seed=1, sensitivity_n=64, human_n=10, limit="5 g"
)


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    return tmp_path_factory.mktemp("results")


#: name -> how to get the result (a function of the scratch folder)
CALLS = {
    "simulate": lambda d: api.simulate(),
    "simulate_sequence": lambda d: api.simulate(model="sequence"),
    "canopies": lambda d: api.canopies(),
    "compare": lambda d: api.compare(),
    "dispersion": lambda d: api.dispersion(**SMALL_DISPERSION),
    "design": lambda d: api.design(vary="v_ff", range="120 ft/s,220 ft/s", target="a_max <= 4 g"),
    "sweep": lambda d: api.sweep(n=200, seed=1, output=str(d / "s.csv")),
    "scaling": lambda d: api.scaling(n=200),
    "universal": lambda d: api.universal(r_p="1e3,1e4", z0=1, sigma_ratio=15, check=True),
    "design_map": lambda d: api.design_map(
        x="weight", x_range="500 N,1400 N", y="v_ff", y_range="40 m/s,60 m/s", n=8
    ),
    "scaling_view": lambda d: api.scaling_view(),
    "size_scaling": lambda d: api.size_scaling(),
    "k_scaling": lambda d: api.k_scaling(k2=0.1),
    "synth": lambda d: api.synth(output=str(d / "ref.csv"), seed=1),
    "synth_flysight": lambda d: api.synth(output=str(d / "SYN"), format="flysight", n=2, seed=1),
    "fit": lambda d: api.fit(
        reference=str(api.synth(output=str(d / "fitref.csv"), seed=1).file),
        weight="205 lbf",
        altitude="4000 ft",
        v_ff="176 ft/s",
    ),
}

#: results that draw several panels: name -> the number of Axes of the sequence form
MULTI_PANEL = {"dispersion": 3, "scaling": 2, "k_scaling": 2}


@pytest.fixture(scope="module")
def results(workdir):
    cache = {}

    def get(name):
        if name not in cache:
            cache[name] = CALLS[name](workdir)
        return cache[name]

    return get


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def _drew_on(ax) -> bool:
    return bool(ax.lines or ax.patches or ax.collections or ax.images or ax.texts)


@pytest.mark.parametrize("name", list(CALLS))
def test_every_result_follows_the_protocol(name, results, workdir):
    res = results(name)
    assert isinstance(res.to_dict(), dict)
    json.dumps(json_document(res), allow_nan=True)  # the printed document is JSON
    assert isinstance(res.to_frame(), pd.DataFrame)
    fig, ax = plt.subplots()
    drawn = res.plot(ax=ax)
    assert drawn is ax and _drew_on(ax)
    for fmt, ok in MAGIC.items():
        path = workdir / f"{name}.{fmt}"
        res.save(path)
        assert ok(path.read_bytes()), (name, fmt)
    before = set(os.listdir(workdir))
    with pytest.raises(InputError) as exc:
        res.save(workdir / f"{name}.txt")
    assert exc.value.field == "path" and ".png, .pdf, .svg" in exc.value.message
    assert set(os.listdir(workdir)) == before  # nothing written


@pytest.mark.parametrize("name", list(CALLS))
def test_a_wrong_ax_is_an_input_error_naming_ax(name, results):
    res = results(name)
    for bad in ("axes", 3.0, {"ax": 1}):
        with pytest.raises(InputError) as exc:
            res.plot(ax=bad)
        assert exc.value.field == "ax"


@pytest.mark.parametrize("name", sorted(MULTI_PANEL))
def test_multi_panel_results_take_their_documented_sequence(name, results):
    res = results(name)
    n = MULTI_PANEL[name]
    assert len(res.PANELS) == n
    fig, axs = plt.subplots(1, n)
    drawn = res.plot(ax=axs)
    assert list(drawn) == list(axs) and all(_drew_on(a) or not a.axison for a in axs)
    assert _drew_on(axs[0]) and _drew_on(axs[1])
    _, wrong = plt.subplots(1, n + 1)
    with pytest.raises(InputError, match=f"sequence of {n} Axes") as exc:
        res.plot(ax=wrong)
    assert exc.value.field == "ax"
    new = res.plot()
    assert len(new) == n and len({a.figure for a in new}) == 1


def test_the_fit_draws_one_panel_a_jump_on_a_sequence(results):
    res = results("fit")
    _, axs = plt.subplots(1, 2)
    drawn = res.plot(ax=list(axs[:1]))
    assert len(drawn) == 1 and _drew_on(axs[0])
    with pytest.raises(InputError, match="1 to 1 Axes"):
        res.plot(ax=list(axs))


@pytest.mark.parametrize(
    ("command", "name", "key"),
    [
        (["canopies"], "canopies", "canopies"),
        (
            ["universal", "--r-p", "1e3,1e4", "--z0", "1", "--sigma-ratio", "15", "--check"],
            "universal",
            "rows",
        ),
        (["size-scaling"], "size_scaling", "points"),
    ],  # fmt: skip
)
def test_the_list_results_print_their_list(command, name, key, results, capsys):
    res = results(name)
    assert type(res).JSON_LIST == key
    assert main([*command, "--json"]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert isinstance(printed, list) and printed == res.to_dict()[key]


def test_the_catalog_json_lists_the_toml_canopies_in_order(results):
    names = [c["name"] for c in results("canopies").to_dict()["canopies"]]
    assert names == [c.name for c in canopies()]


def test_size_scaling_points_have_suffixed_twins_of_v0_and_t_max(results):
    res = results("size_scaling")
    for p, d in zip(res.points, res.to_dict()["points"], strict=True):
        assert d["v0"] == d["v0_m_s"] == p.v0_m_s
        assert d["t_max"] == d["t_max_s"] == p.t_max_s
        keys = list(d)
        assert keys.index("v0_m_s") == keys.index("v0") + 1
        assert keys.index("t_max_s") == keys.index("t_max") + 1
        with pytest.warns(DeprecationWarning, match="v0_m_s"):
            assert p.v0 == p.v0_m_s
        with pytest.warns(DeprecationWarning, match="t_max_s"):
            assert p.t_max == p.t_max_s


def test_k_scaling_has_suffixed_twins(results):
    res = results("k_scaling")
    d = res.to_dict()
    assert d["density1"] == d["density1_kg_m3"] == res.density1_kg_m3
    assert d["density2"] == d["density2_kg_m3"]
    for r, rd in zip(res.results, d["results"], strict=True):
        assert rd["t_max_1"] == rd["t_max_1_s"] == r.t_max_1_s
        assert rd["t_max_2"] == rd["t_max_2_s"] == r.t_max_2_s
        with pytest.warns(DeprecationWarning, match="t_max_1_s"):
            assert r.t_max_1 == r.t_max_1_s
    # the simulated design 1: its t_max is the single solve's
    assert res.results[0].t_max_1_s == pytest.approx(api.simulate().solution.t_max_s, rel=1e-9)
    with pytest.warns(DeprecationWarning, match="density1_kg_m3"):
        assert res.density1 == res.density1_kg_m3


def test_the_solution_times_have_unit_suffixes_and_the_old_names_warn(results):
    sim = results("simulate")
    s, d = sim.solution, sim.to_dict()
    assert d["t_max_s"] == s.t_max_s and d["t_f_s"] == s.t_f_s
    assert d["v_f_m_s"] == s.v_f_m_s and d["a_max_m_s2"] == s.a_max_m_s2
    assert d["v_t_m_s"] == s.v_t_m_s and d["t_f_estimate_s"] == s.t_f_estimate_s
    with pytest.warns(DeprecationWarning, match="t_max_s"):
        assert s.t_max == s.t_max_s
    with pytest.warns(DeprecationWarning, match="t_f_s"):
        assert s.t_f == s.t_f_s


def test_dispersion_percentile_columns_are_numbers_and_save_figure_is_deprecated(results, workdir):
    res = results("dispersion")
    frame = res.to_frame()
    assert frame.loc["a_max_g", 99] == res.percentiles["a_max_g"]["99"]
    assert frame.loc["a_max_g", 50.0] == res.percentiles["a_max_g"]["50"]
    path = workdir / "old.png"
    with pytest.warns(DeprecationWarning, match="save"):
        res.save_figure(path)
    assert MAGIC["png"](path.read_bytes())


@pytest.mark.parametrize("fmt", ["svg", "pdf"])
def test_cli_plot_is_written_in_the_format_of_its_suffix(fmt, tmp_path, capsys):
    # before, chute simulate --plot x.svg wrote PNG bytes into x.svg
    path = tmp_path / f"x.{fmt}"
    assert main(["simulate", "--plot", str(path)]) == 0
    assert MAGIC[fmt](path.read_bytes())


def test_cli_plot_refuses_another_suffix_before_any_work(tmp_path, capsys):
    assert main(["scaling", "--n", "50", "--plot", str(tmp_path / "x.txt")]) == 2
    err = capsys.readouterr().err
    assert "--plot" in err and ".png, .pdf, .svg" in err
    assert os.listdir(tmp_path) == []
