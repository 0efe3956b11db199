"""Catalog contents against the paper, and the ISA density."""

import math

import pytest

from chute.catalog import canopies, get_canopy, reference_scenario
from chute.core.atmosphere import isa_density
from chute.core.constants import G0
from chute.core.inputs import v0_from_early_pressurization
from chute.core.ipm import r_p

FT2 = 0.3048**2

# paper, Table 1: model, cells, area [ft^2], manufacturer
TABLE_1 = [
    ("Goliath/MC-4", 9, 360, "Para-flite"),
    ("Cruislite 220", 7, 220, "Para-flite"),
    ("Evolution 240", 23, 240, "Para-flite"),
    ("Stiletto 150", 9, 150, "Performance Designs"),
    ("Sabre 120", 9, 120, "Performance Designs"),
    ("Sabre 150", 9, 150, "Performance Designs"),
    ("Sabre 230", 9, 230, "Performance Designs"),
    ("Trilobe 320", 7, 320, "Quantum Parachutes"),
]


@pytest.mark.parametrize("name, cells, area_ft2, maker", TABLE_1)
def test_table_1(name, cells, area_ft2, maker):
    c = get_canopy(name)
    assert (c.cells, c.manufacturer) == (cells, maker)
    assert c.area_m2 == pytest.approx(area_ft2 * FT2, rel=1e-12)
    assert all(c.provenance.get(f) for f in ("area", "sigma0", "k", "sigma_f"))


def test_assumed_values_follow_their_stated_rules():
    # the header of canopies.toml: Sigma0 = 20 ft^2 S/150 and K = K_150 (S/150)^1.5 where the
    # paper gives nothing; sigma_f = 2.5 S
    k150 = get_canopy("Sabre 150").k
    for c in canopies():
        ratio = c.area_m2 / (150 * FT2)
        assert c.sigma_f_m2 == pytest.approx(2.5 * c.area_m2, rel=1e-12)
        if c.provenance["k"].startswith("assumed: 0.0786"):
            assert c.k == pytest.approx(k150 * ratio**1.5, rel=5e-3)  # stored to 3 digits
        if c.provenance["sigma0"].startswith("assumed: 20 ft^2"):
            assert c.sigma0_m2 == pytest.approx(20 * FT2 * ratio, rel=5e-3)


def test_default_k_gives_the_stated_r_p():
    # paper, Review of Basic IPM Scaling: R_p 1000-3000 for the manned canopies tested; the
    # default K puts the reference deployment at the geometric centre sqrt(1000 * 3000)
    ref = reference_scenario()
    v0 = v0_from_early_pressurization(ref.v_ff, ref.t_ep, ref.sigma0, ref.weight, ref.density)
    rp = r_p(ref.density, get_canopy(ref.canopy).k, v0, ref.weight, G0)
    assert rp == pytest.approx(math.sqrt(1000 * 3000), rel=1e-3)


def test_reference_v0_vs_paper():
    # paper, Size Scaling: v0 = 125 ft/s is stated for this set; Eq. 8 gives 128.2 ft/s (2.5 % off)
    ref = reference_scenario()
    v0 = v0_from_early_pressurization(ref.v_ff, ref.t_ep, ref.sigma0, ref.weight, ref.density)
    assert v0 / 0.3048 == pytest.approx(125.0, rel=0.03)


def test_isa_density_4000_ft_is_the_papers_value():
    # paper: rho = 0.00211 slug/ft^3 at 4000 ft MSL (1 slug/ft^3 = 515.3788 kg/m^3)
    assert isa_density(4000 * 0.3048) / 515.378818 == pytest.approx(0.00211, abs=5e-6)
    assert isa_density(0.0) == pytest.approx(1.225, rel=1e-6)  # ISA sea level


def test_isa_temperature_offset_uses_ideal_gas_at_standard_pressure():
    h = 1219.2
    warm = isa_density(h, 15.0)
    std = isa_density(h)
    t_std = 288.15 - 0.0065 * 1219.2 * 6356766 / (6356766 + 1219.2)  # geopotential altitude
    assert warm / std == pytest.approx(t_std / (t_std + 15.0), rel=1e-6)
    with pytest.raises(ValueError):
        isa_density(1e6)
