"""chute.flysight.attribution: why an opening g was what it was (issue 30, item 4).

(a) The Shapley contributions of the IPM peak sum to the model's difference and give a factor at
the reference's value nothing (exact properties of Shapley values). (b) On synthetic jumps whose
cause is known (a same-canopy real-like population plus one jump with K x3, one with a raised
v0), the attribution names that cause first. (c) The text is one line with the percentile.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from chute.core.batch import solve_batch
from chute.flysight.attribution import (
    NAMES,
    Reference,
    attribute,
    factors,
    jump_attribution,
    own_reference,
    population_attribution,
    reference_population,
    shapley,
)


def _jump(**kw) -> dict:
    """A jump's JSON with the keys the attribution reads (a Sabre-150-like opening)."""
    d = {
        "file": kw.pop("file", "j.CSV"),
        "v0_m_s": 31.0,
        "k": 0.08,
        "sigma0_model_m2": 2.3,
        "sigma_sd_model_m2": 2.8,
        "t_ep_s": 1.8,
        "inputs": {"density_kg_m3": 1.06, "weight_n": 845.0, "sigma_f_m2": 25.0},
        "opening_g": 3.6,
        "opening_g_basis": "imu_lowpass_0.25s",
        "model_opening_g": 3.5,
        "plausible": True,
        "at_bound": [],
    }
    inputs = {k: kw.pop(k) for k in ("density_kg_m3", "weight_n", "sigma_f_m2") if k in kw}
    d["inputs"].update(inputs)
    d.update(kw)
    return d


def _population(n: int = 11) -> list[dict]:
    rng = np.random.default_rng(3)
    return [
        _jump(
            file=f"p{i}.CSV",
            v0_m_s=rng.normal(31.0, 3.0),
            k=0.08 * np.exp(rng.normal(0.0, 0.5)),
            sigma0_model_m2=rng.uniform(2.0, 2.6),
            t_ep_s=rng.uniform(1.2, 2.4),
            density_kg_m3=rng.uniform(1.0, 1.1),
            opening_g=rng.normal(3.6, 0.5),
        )
        for i in range(n)
    ]


def test_shapley_values_sum_to_the_model_difference_and_skip_a_factor_at_the_reference():
    # the jump differs from its reference in every factor but the density (held equal)
    ref_x = np.array([[30.0, 0.08, 2.3, 1.8, 1.06, 845.0]])
    jump_x = np.array([[36.0, 0.2, 2.0, 1.1, 1.06, 900.0]])
    held = np.array([[25.0, 1.2, 1.1]])
    phi, g_j, g_r = shapley(jump_x, ref_x, held)
    assert np.sum(phi) == pytest.approx(g_j[0] - g_r[0], abs=1e-9)
    assert phi[0, NAMES.index("density")] == 0.0
    # g at the reference's factors: the IPM at Sigma_sd = 2.3 x 1.2^(1.8/1.1)
    direct = 1.0 + solve_batch(845.0, 1.06, 30.0, 2.3 * 1.2 ** (1.8 / 1.1), 25.0, 0.08).a_max_g
    assert g_r[0] == pytest.approx(float(direct), rel=1e-12)
    # one factor alone: its contribution is the whole difference
    only_k = ref_x.copy()
    only_k[0, 1] = 0.24
    phi_k, gj, gr = shapley(only_k, ref_x, held)
    assert phi_k[0, 1] == pytest.approx(gj[0] - gr[0], abs=1e-12)
    assert np.count_nonzero(phi_k) == 1 and phi_k[0, 1] > 0  # a larger K: a harder opening


def test_attribution_record_adds_up_and_scales_to_the_opening_g_basis():
    pop = _population()
    ref = own_reference(pop)
    assert ref.kind == "own" and ref.n == len(pop)
    jump = _jump(v0_m_s=38.0, k=0.08 * 2, opening_g=5.1, model_opening_g=4.4)
    a = attribute([jump], ref)[0]
    total = sum(c.delta_g for c in a.contributions)
    # contributions on the opening-g basis: the IPM's difference x (model_opening_g - 1)/(g - 1)
    assert a.model_basis_ratio == pytest.approx((4.4 - 1.0) / (a.ipm_peak_g - 1.0))
    assert total == pytest.approx(a.model_basis_ratio * (a.ipm_peak_g - a.ipm_reference_peak_g))
    assert a.unexplained_g == pytest.approx(5.1 - a.population_median_g - total)
    # split: the fit's miss of this jump (5.1 - 4.4) and the model at the reference's offset
    assert a.model_misfit_g == pytest.approx(5.1 - 4.4)
    offset = 1.0 + a.model_basis_ratio * (a.ipm_reference_peak_g - 1.0) - a.population_median_g
    assert a.reference_offset_g == pytest.approx(offset)
    assert a.population_median_g == pytest.approx(np.median([j["opening_g"] for j in pop]))
    assert [c.name for c in a.contributions[:2]] == ["v0", "k"]
    assert all(c.delta_g > 0 for c in a.contributions[:2])
    # the reference's K is the median of log K, the others the medians
    ks = np.array([j["k"] for j in pop])
    med = ref.medians_for("imu_lowpass_0.25s")
    assert med["k"] == pytest.approx(np.exp(np.median(np.log(ks))))
    assert med["v0"] == pytest.approx(np.median([j["v0_m_s"] for j in pop]))
    # medians are taken on the jump's basis: a GNSS-only jump is compared with GNSS-only fits
    gnss = [{**j, "opening_g_basis": "gnss_specific_force", "k": 0.01} for j in pop[:3]]
    both = own_reference(pop + gnss)
    assert both.medians_for("gnss_specific_force")["k"] == pytest.approx(0.01)
    assert both.medians_for("imu_lowpass_0.25s") == med and both.count("imu_lowpass_0.25s") == 11
    d = a.to_dict()
    assert json.loads(json.dumps(d))["contributions"][0]["name"] == "v0"
    keys = {"name", "value", "population_median", "unit", "delta_g", "delta_sd_g"}
    assert set(d["contributions"][0]) == keys
    # no sd in the JSON: no spread; the inputs (density, weight) never have one
    assert all(c.delta_sd_g is None for c in a.contributions)
    with_sd = {**jump, "k_sd": 0.16 * 0.5, "v0_sd_m_s": 1.0}
    b = {c.name: c for c in attribute([with_sd], ref)[0].contributions}
    assert b["k"].delta_sd_g > 0 and b["v0"].delta_sd_g > 0 and b["weight"].delta_sd_g is None
    # v0 +/- 1 m/s moves the model's peak by about its slope: (g(39) - g(37)) / 2, here by hand
    f, r = factors(jump), 2.8 / 2.3
    s_sd = 2.3 * r ** (f["t_ep"] / f["t_ep"])
    g_hi, g_lo = (
        1.0 + solve_batch(845.0, 1.06, 38.0 * np.exp(s / 38.0), s_sd, 25.0, 0.16).a_max_g
        for s in (1.0, -1.0)
    )
    assert b["v0"].delta_sd_g == pytest.approx(a.model_basis_ratio * abs(g_hi - g_lo) / 2)


def test_percentile_is_the_mid_rank():
    r = Reference("own", 4, {}, {"b": [2.0, 3.0, 3.0, 5.0]}, "your {n}")
    assert r.percentile(3.0, "b") == pytest.approx(100 * (1 + 0.5 * 2) / 4)
    assert r.percentile(6.0, "b") == 100.0 and r.percentile(1.0, "b") == 0.0
    assert r.percentile(3.0, "other") is None and r.median_g("b") == 3.0


def test_text_is_one_line_naming_the_percentile():
    pop = _population()
    head, recs = population_attribution(pop + [_jump(file="hard.CSV", v0_m_s=40.0, opening_g=6.0)])
    assert head["reference"]["compared_with"] == "own" and head["reference"]["n"] == len(pop) + 1
    text = recs[-1].text
    assert "\n" not in text
    assert text.startswith("6.0 g, 96th percentile of your 12: v0 40 m/s (your median ")
    assert "unexplained" in text
    # a jump whose K is at a bound is placed but not attributed
    bound = attribute([_jump(k=10.0, at_bound=["k"])], own_reference(pop))[0]
    assert bound.contributions == () and "not attributed" in bound.text


def test_single_jump_against_the_packaged_reference_population():
    ref = reference_population()
    assert ref is not None and ref.kind == "reference" and ref.n >= 100
    assert set(ref.medians) == {"imu_lowpass_0.25s", "gnss_specific_force"}
    assert all(set(m) == set(NAMES) for m in ref.medians.values())
    q = np.asarray(ref.opening_g["imu_lowpass_0.25s"])
    assert q.size == 101 and np.all(np.diff(q) >= 0)
    a = jump_attribution(_jump(opening_g=float(q[50])))
    assert a.percentile == pytest.approx(50.0)
    assert "of the reference population (" in a.text and "synthetic" in a.text
    # a small folder (under MIN_POPULATION usable jumps) is compared with it too
    _, recs = population_attribution(_population(3))
    assert recs[0].compared_with == "reference"


def test_a_jump_json_the_cli_text_and_the_plot_carry_the_attribution():
    # the shared FlySight 2 sample, one file: compared with the packaged reference population
    from pathlib import Path

    from chute import api
    from chute.cli.flysight import _row

    fs2 = Path(__file__).resolve().parents[1] / "data" / "flysight" / "ssscoring-fs2"
    rep = api.flysight(track=fs2 / "TRACK.CSV", sensor=fs2 / "SENSOR.CSV")
    d = rep.to_dict()
    a = d["attribution"]
    assert a["compared_with"] == "reference" and a["opening_g"] == d["opening_g"]
    assert a["contributions"] and a["text"] == rep.attribution_text()
    assert f"\n  why this opening g: {a['text']}" in _row(d)
    fig = rep.figure()
    assert a["text"][:40] in fig.axes[1].get_title().replace("\n", " ")


# ---------------------------------------------------------------------------------------------
# (b) synthetic jumps whose cause is known
# ---------------------------------------------------------------------------------------------


def _write(folder, cfgs) -> None:
    """Write the configs' jumps as FlySight 2 logs, one sub-folder each (as chute synth)."""
    from chute.flysight.synth.generate import generate_jump
    from chute.io.flysight_write import write_fs2_sensor, write_fs2_track

    for name, cfg in cfgs.items():
        sub = folder / name
        sub.mkdir()
        jump = generate_jump(cfg)
        write_fs2_track(sub / "TRACK.CSV", jump.gnss, "flysight")
        write_fs2_sensor(sub / "SENSOR.CSV", jump.imu, jump.time_rows, "flysight")


#: ``v0_up``'s early pressurization, a fraction of its drawn t_ep: the slider released earlier,
#: at a higher speed (0.6: v0 up by ~3-6 m/s; a shorter one leaves no plateau to measure the
#: stage on, and the fit then puts the cause in K)
V0_UP_T_EP = 0.6


def known_cause_case(
    folder, canopy_seed: int, n: int = 16, population: str = "real", k_factor: float = 3.0
) -> dict:
    """A same-canopy free-fall population of ``n`` jumps (``population`` of
    :func:`random_config`) plus ``k_x3`` (K x ``k_factor``) and ``v0_up`` (t_ep cut to 40 %: the
    slider released at a higher speed); returns the JSON of the two by name."""
    from chute.flysight.population import analyse_flysight_folder
    from chute.flysight.synth.config import random_config

    def cfg(seed):
        return random_config(seed, "free_fall", canopy_seed=canopy_seed, population=population)

    base = canopy_seed * 100
    cfgs = {f"p{i:02d}": cfg(base + i) for i in range(n)}
    c = cfg(base + 90)
    cfgs["k_x3"] = dataclasses.replace(c, k=k_factor * c.k)
    c = cfg(base + 91)
    t_ep = V0_UP_T_EP * c.t_ep  # the drag area grows at the same rate for the shorter time
    cfgs["v0_up"] = dataclasses.replace(c, t_ep=t_ep, ep_growth=c.ep_growth * t_ep / c.t_ep)
    _write(folder, cfgs)
    d = analyse_flysight_folder(folder, workers=1, progress=False).to_dict()
    own = d["attribution"].get("jumps", [])  # against the folder's own usable jumps
    return {name: a for a in own for name in ("k_x3", "v0_up") if f"/{name}/" in a["file"]}


def _top(case: dict, name: str) -> dict:
    a = case.get(name)
    assert a is not None and a["compared_with"] == "own" and a["contributions"], (name, a)
    return a


# Measured with known_cause_case over canopy seeds 1-10 (issue 30's generator, after the merge of
# items 1, 5 and 7), the cause named first with a positive contribution: real-like population,
# v0 raised 7 of 10 (two put on K by a refit that traded v0 for K; one jump not described),
# K x3 2 of 10: the real-like generator's K x3 openings are not hard (their opening g from the
# 3rd to the 91st percentile, 5 of 10 below the median; why the generator's peak follows K so
# little was not investigated), so K is rightly not named; model-like ("default") population, K x3 8 of 10. The tests take seed 1, the first.


@pytest.fixture(scope="module")
def real_case(tmp_path_factory):
    return known_cause_case(tmp_path_factory.mktemp("real"), canopy_seed=1, population="real")


@pytest.mark.slow  # 18 jumps generated and analysed: ~10 s
def test_a_raised_v0_is_named_as_the_cause(real_case):
    a = _top(real_case, "v0_up")
    top = a["contributions"][0]
    assert top["name"] == "v0" and top["delta_g"] > 0, a["text"]
    assert a["percentile"] > 75.0  # a raised v0 makes a hard opening


@pytest.mark.slow  # 18 jumps generated and analysed: ~10 s
def test_a_raised_k_is_named_as_the_cause_on_model_like_jumps(tmp_path):
    case = known_cause_case(tmp_path, canopy_seed=1, population="default")
    a = _top(case, "k_x3")
    top = a["contributions"][0]
    assert top["name"] == "k" and top["delta_g"] > 0, a["text"]
    assert a["contributions"][0]["value"] > a["contributions"][0]["population_median"]
