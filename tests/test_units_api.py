"""Units at the API edge: SI and imperial give identical results; bare numbers are refused."""

import pytest

from chute.errors import InputError
from chute.scenario import resolve_inputs
from chute.simulation import simulate
from chute.units import parse_quantity, parse_weight, ureg


def test_imperial_and_si_inputs_give_identical_results():
    imp = simulate(
        weight="205 lbf",
        density="0.00211 slug/ft^3",
        v_ff="176 ft/s",
        t_ep="1.18 s",
        sigma0="20 ft^2",
        sigma_f="375 ft^2",
        k=0.0786,
    )
    # the same quantities written in SI (exact conversion factors: 1 lbf = 4.4482216152605 N,
    # 1 ft = 0.3048 m, 1 slug = 14.59390294 kg)
    si = simulate(
        weight=f"{205 * 4.4482216152605!r} N",
        density=f"{0.00211 * 14.5939029372 / 0.3048**3!r} kg/m^3",
        v_ff=f"{176 * 0.3048!r} m/s",
        t_ep="1180 ms",
        sigma0=f"{20 * 0.3048**2!r} m^2",
        sigma_f=f"{375 * 0.3048**2!r} m^2",
        k=0.0786,
    )
    a, b = imp.solution, si.solution
    for name in ("a_max_g", "t_max_s", "t_f_s", "v_f_m_s", "r_p", "z0"):
        assert getattr(a, name) == pytest.approx(getattr(b, name), rel=1e-9)


def test_pint_quantities_accepted():
    q = ureg().Quantity
    s = simulate(weight=q(93, "kg"), v0=q(38, "m/s"), density=q(1.1, "kg/m^3"))
    assert s.inputs.params.weight == pytest.approx(93 * 9.80665)
    assert s.inputs.params.v0 == 38.0


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"weight": 205}, "weight"),
        ({"weight": "205"}, "weight"),
        ({"weight": "205 m/s"}, "weight"),
        ({"v0": "38"}, "v0"),
        ({"v0": "-38 m/s"}, "v0"),
        ({"v0": "nan m/s"}, "v0"),
        ({"sigma0": "0 ft^2"}, "sigma0"),
        ({"sigma_f": "10 ft^2"}, "sigma_f"),
        ({"density": "1 kg/m^3", "altitude": "0 m"}, "density"),
        ({"altitude": "200 km"}, "altitude"),
        ({"k": "0.1 m"}, "k"),
        ({"k": 0}, "k"),
        ({"canopy": "Nope 99"}, "canopy"),
        ({"v0": "38 m/s", "t_ep": "1 s"}, "v0"),
        ({"t_ep": "-1 s"}, "t_ep"),
        ({"temperature_offset": "5 K"}, "temperature_offset"),
    ],
)
def test_bad_inputs_name_their_field(kwargs, field):
    with pytest.raises(InputError) as info:
        resolve_inputs(**kwargs)
    assert info.value.field == field
    assert "\n" not in str(info.value)


def test_weight_accepts_mass_via_standard_gravity():
    assert parse_weight("205 lb") == pytest.approx(parse_weight("205 lbf"), rel=1e-12)
    assert parse_quantity("4000 ft", "altitude", "length") == pytest.approx(1219.2)


def test_catalog_canopy_fills_the_gaps():
    i = resolve_inputs(canopy="sabre 120")
    assert i.label == "Sabre 120"
    assert i.sources["k"] == "catalog Sabre 120"
    assert i.params.sigma_f == pytest.approx(2.5 * 120 * 0.3048**2)


def test_sigma_from_areas_and_coefficients():
    i = resolve_inputs(area="150 ft^2", cd_final=2.0, slider_area="3 ft^2", sigma0_factor=6)
    assert i.params.sigma_f == pytest.approx(2.0 * 150 * 0.3048**2, rel=1e-12)
    assert i.params.sigma0 == pytest.approx(6 * 3 * 0.3048**2, rel=1e-12)
    with pytest.raises(InputError) as info:
        resolve_inputs(area="150 ft^2", sigma_f="300 ft^2")
    assert info.value.field == "area"
    with pytest.raises(InputError) as info:
        resolve_inputs(cd_final=2.0)
    assert info.value.field == "cd_final"


def test_eq7_estimate_is_dimensionless():
    # Eq. 7 must give the same K whatever consistent units its inputs are in (SI vs imperial)
    from chute.core.inputs import k_estimate

    ft, slug = 0.3048, 14.5939029372
    si = k_estimate(2.0, 1.0874, 2.5, 5.6, 1.858, 0.25, 3.0)
    imp = k_estimate(
        2.0, 1.0874 / slug * ft**3, 2.5 / ft, 5.6 / ft, 1.858 / ft**2, 0.25 / slug, 3.0 / ft
    )
    assert si == pytest.approx(imp, rel=1e-12)
    # and F_K divides it (the paper's empirical factor, default 50)
    assert k_estimate(2.0, 1.0874, 2.5, 5.6, 1.858, 0.25, 3.0, f_k=25.0) == pytest.approx(2 * si)
