"""The whole-opening model (chute.core.opening.solve) against independent references.

- Rigid massless lines, zero canopy mass, no payload drag, vertical path, no lift: the model is
  the two-stage model chute.core.two_stage.opening_history (Eq. 8's closed form, then the IPM
  solved by chute.core.solve at rtol 1e-11), to solver tolerance.
- Elastic lines converge to rigid lines as the stiffness grows (quasi-static limit, error ~ 1/k).
- The snatch through an undamped line with no drag: the closed-form spring-mass impact, peak force
  dv sqrt(k m_r) at a quarter period pi/2 sqrt(m_r/k), m_r the reduced mass.
- Energy bookkeeping: kinetic + potential + spring energy + work of drag, damping and air-mass
  acquisition is constant (an identity of the equations of motion; docs/sequence.md).
- Dynamic overshoot of an elastic system under a rising load: above the rigid value, falling to
  it as the line period shrinks relative to the load's rise time.
- Steady glide: with no payload drag, the end state is the steady glide the flying drag area is
  set for (force balance: sink glide_sink, airspeed glide_sink sqrt(1 + GR^2)).
"""

import dataclasses
import math

import numpy as np
import pytest

from chute.core.opening.energy import energy_budget
from chute.core.opening.model import OpeningParameters, stiffness_from_frequency
from chute.core.opening.solve import solve_opening
from chute.core.two_stage import opening_history

M_P, M_C = 90.0, 3.0


@pytest.fixture(scope="module")
def dep(reference_deployment):
    """The paper's Sabre 150 reference deployment, plus t_ep 1.18 s and K (catalog)."""
    from chute.catalog import get_canopy, reference_scenario

    ref = reference_scenario()
    d = dict(reference_deployment)
    d["t_ep"] = ref.t_ep
    d["k"] = get_canopy(ref.canopy).k
    return d


def _params(dep, **kw):
    base = dict(
        m_p=M_P,
        m_c=M_C,
        density=dep["density"],
        v_ff=dep["v_ff"],
        t_ep=dep["t_ep"],
        k=dep["k"],
        sigma0=dep["sigma0"],
        sigma_f=dep["sigma_f"],
    )
    base.update(kw)
    return OpeningParameters(**base)


def _elastic(p, frequency, **kw):
    k_l = stiffness_from_frequency(
        frequency, p.m_p, p.m_c, p.apparent_mass_coeff, p.density, p.sigma_f
    )
    return dataclasses.replace(p, line_stiffness=k_l, **kw)


def test_rigid_massless_vertical_no_lift_is_the_two_stage_model(dep):
    m = dep["weight"] / 9.80665
    p = _params(dep, m_p=m, m_c=0.0, apparent_mass_coeff=0.0, payload_drag_area=0.0)
    s = solve_opening(p, rtol=1e-11)
    h = opening_history(
        dep["v_ff"], dep["t_ep"], dep["weight"], dep["density"], dep["k"], dep["sigma0"],
        dep["sigma_f"], mass=m, rtol=1e-11,
    )  # fmt: skip
    v = s.at(h.t)["speed_p"]
    assert np.max(np.abs(v / h.v - 1.0)) < 1e-8
    assert np.max(np.abs(s.at(h.t)["u_p"])) < 1e-12 * dep["v_ff"]  # vertical throughout
    assert s.t_full == pytest.approx(h.t_end, rel=1e-9)
    assert s.v0 == pytest.approx(h.v0, rel=1e-9)
    sd = s.stage_of("slider_descent")
    assert sd.peak_g == pytest.approx(h.slider_descent.a_max_g, rel=1e-8)
    assert sd.t_peak == pytest.approx(h.t_ep + h.slider_descent.t_max_s, abs=1e-4)
    # early pressurization: its peak is at its start, (1/2 rho Sigma0 v_ff^2 - W) / W in g
    ep = s.stage_of("early_pressurization")
    w = dep["weight"]
    assert ep.peak_g == pytest.approx(
        (0.5 * dep["density"] * dep["sigma0"] * dep["v_ff"] ** 2 - w) / w, rel=1e-9
    )


def test_elastic_lines_converge_to_rigid_lines(dep):
    rigid = _params(dep)
    ref = solve_opening(rigid, rtol=1e-10).stage_of("slider_descent").peak_g
    errs = []
    for f in (16.0, 32.0, 64.0):
        s = solve_opening(_elastic(rigid, f), rtol=1e-10)
        errs.append(abs(s.stage_of("slider_descent").peak_g / ref - 1.0))
    # quasi-static limit: error ~ 1/k ~ 1/f^2, a factor ~4 per doubling of the frequency
    assert errs[0] / errs[1] > 3.0 and errs[1] / errs[2] > 3.0
    assert errs[2] < 5e-4


@pytest.mark.parametrize("frequency,dv", [(4.0, 5.0), (6.0, 10.0), (8.0, 15.0)])
def test_snatch_peak_is_the_spring_mass_impact(dep, frequency, dv):
    # no drag (air density -> 0), no damping, no apparent mass: two masses closing at dv on a spring
    p = _params(dep, density=1e-12, payload_drag_area=0.0, line_damping=0.0, snatch_dv=dv, t_ep=1.0)
    p = _elastic(p, frequency)
    s = solve_opening(p, rtol=1e-11)
    m_r = M_P * M_C / (M_P + M_C)
    ls = s.stage_of("line_stretch")
    assert ls.riser_peak == pytest.approx(dv * math.sqrt(p.line_stiffness * m_r), rel=1e-7)
    # the stage is the pulse: twice the time of maximum stretch, a quarter period
    assert ls.t_end / 2 == pytest.approx(
        0.5 * math.pi * math.sqrt(m_r / p.line_stiffness), rel=1e-7
    )


@pytest.mark.parametrize("path_angle_deg,t_fill", [(90.0, 0.0), (45.0, 0.2)])
def test_energy_is_balanced(dep, path_angle_deg, t_fill):
    p = _elastic(_params(dep, path_angle=math.radians(path_angle_deg), t_fill=t_fill), 6.0)
    s = solve_opening(p, rtol=1e-10)
    e = energy_budget(s)
    dissipated = e["drag_work"][-1] + e["line_work"][-1] + e["mass_work"][-1]
    assert e["line_work"][-1] > 0 and e["mass_work"][-1] > 0  # every term is exercised
    # each dissipation only ever removes energy; for the line this is what ties the tension to
    # k_l (L - L0)+ + c_l dL/dt (the balance alone holds for any tension, the line term absorbing it)
    for key in ("drag_work", "line_work", "mass_work"):
        assert np.all(np.diff(e[key]) >= -1e-9 * dissipated), key
    assert np.max(np.abs(e["residual"])) < 1e-8 * dissipated


def test_main_peak_dynamic_overshoot_falls_with_line_stiffness(dep):
    rigid = _params(dep)
    ref = solve_opening(rigid, rtol=1e-9).stage_of("slider_descent").peak_g
    freqs = (4.0, 6.0, 8.0, 16.0, 32.0)
    over = [
        solve_opening(_elastic(rigid, f), rtol=1e-9).stage_of("slider_descent").peak_g / ref - 1
        for f in freqs
    ]
    assert all(o > 0 for o in over)  # an elastic system overshoots the quasi-static load
    assert all(a > b for a, b in zip(over, over[1:], strict=False))  # and less so when stiffer
    assert over[0] < 1.0  # below the undamped step-load bound (twice the static load; paper)
    assert over[-1] < 1e-3


def test_glide_reaches_the_steady_glide_it_is_set_for(dep):
    p = _params(dep, payload_drag_area=0.0, glide_duration=80.0, glide_ratio=2.5, glide_sink=5.0)
    s = solve_opening(p, rtol=1e-8)
    assert s.w_end == pytest.approx(5.0, rel=1e-3)
    assert s.v_end == pytest.approx(5.0 * math.sqrt(1 + 2.5**2), rel=1e-3)
