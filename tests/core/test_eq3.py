"""Eq. 3 in words (issue 18, item 3): what a violated ratio means for the printed a_max."""

from __future__ import annotations

import pytest

from chute import api
from chute.catalog import canopies
from chute.core.eq3 import eq3_sensitivity


def test_the_variant_integrator_reproduces_eq6():
    p = api.simulate().inputs.params
    e = eq3_sensitivity(p)
    assert e.a_max_eq6_g == pytest.approx(api.simulate().solution.a_max_g, rel=1e-6)


@pytest.mark.parametrize("canopy", [c.name for c in canopies()])
def test_on_the_papers_designs_eq6_is_the_upper_side(canopy):
    # keeping Sigma(t) in the slider equation (line forces pulling the slider down) lowers a_max;
    # an equal split with the slider's own drag lies between
    e = api.simulate(canopy=canopy).eq3
    assert e is not None
    assert e.a_max_kept_g < e.a_max_half_g < e.a_max_eq6_g
    assert -0.6 < e.relative < -0.4  # measured: -45 % to -54 % on the catalog's designs


def test_the_default_run_says_it_once_in_words():
    sim = api.simulate()
    eq3 = [w for w in sim.warnings if w.startswith("Eq. 3 ratio")]
    assert len(eq3) == 1
    assert "upper estimate" in eq3[0] and "-49%" in eq3[0] and "Eq. 4" in eq3[0]
    assert sim.to_dict()["eq3_sensitivity"]["a_max_sigma_kept_g"] == pytest.approx(2.388, abs=2e-3)


def test_no_sentence_when_eq3_holds():
    sim = api.simulate(sigma0="20 ft^2", sigma_f="21 ft^2", v0="60 m/s")
    if sim.eq3_status == "holds":
        assert sim.eq3 is None and sim.to_dict()["eq3_sensitivity"] is None
