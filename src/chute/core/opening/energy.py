"""Energy bookkeeping of a whole-opening solve (elastic lines): a check of the integration.

With z downward, the mechanical energy of payload, canopy and lines is::

    E = 1/2 m_p |v_p|^2 + 1/2 (m_c + m_a) |v_c|^2 - g (m_p z_p + m_c z_c) + 1/2 k_l (L - L0)_+^2

and it decreases at the rate of the dissipations::

    D_drag  = 1/2 rho (Sigma_p |v_p|^3 + Sigma_D |v_c|^3)        (lift does no work)
    D_line  = (T - k_l (L - L0)_+) dL/dt      (= c_l (dL/dt)^2 while the tension is not clipped)
    D_mass  = 1/2 (dm_a/dt) |v_c|^2            (air mass set in motion inelastically)

so ``E(t) + integral_0^t (D_drag + D_line + D_mass) dt = E(0)``. :func:`energy_budget` returns
each term on a fine grid, the dissipations integrated by the composite Simpson rule stage by stage.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import cumulative_simpson

from chute.core.opening.model import _elastic, aero_areas
from chute.core.opening.solution import OpeningSolution


def energy_budget(solution: OpeningSolution, n_per_stage: int = 20001) -> dict[str, np.ndarray]:
    """Energy terms of an elastic-line solve [J] on a fine grid of ``t`` [s].

    Returns a dict with ``t``, ``kinetic``, ``potential``, ``spring``, ``drag_work``,
    ``line_work``, ``mass_work`` (cumulative dissipated energies) and ``residual``
    (E(t) + dissipated - E(0)).

    Raises
    ------
    ValueError  For a rigid-line solve (the snatch there is an inelastic impact at t = 0).
    """
    if solution.rigid:
        raise ValueError("energy_budget needs an elastic-line solve")
    out: dict[str, list] = {
        k: [] for k in ("t", "kinetic", "potential", "spring", "drag", "line", "mass")
    }
    offset = np.zeros(3)
    for seg in solution.segments:
        if seg.sol is None:
            continue
        t = np.linspace(seg.t0, seg.t1, n_per_stage)
        y = seg.sol(t)
        args = seg.p
        _stage, mp, mc, rho, _k, sp, ca, kl, _cl, l0, g, q = args
        dy, tension, ldot = _elastic(t, tuple(y), args)
        _, zp, up, wp, rx, rz, uc, wc, s, ds = y
        vp2, vc2 = up * up + wp * wp, uc * uc + wc * wc
        stretch = np.maximum(np.hypot(rx, rz) - l0, 0.0)
        ma = ca * rho * s**1.5
        sd = aero_areas(seg.stage, t, s, q)[0]
        rates = (
            0.5 * rho * (sp * vp2**1.5 + sd * vc2**1.5),
            (tension - kl * stretch) * ldot,
            0.5 * (1.5 * ca * rho * np.sqrt(s) * ds) * vc2,
        )
        for name, r, i in zip(("drag", "line", "mass"), rates, range(3), strict=True):
            w = offset[i] + cumulative_simpson(r, x=t, initial=0.0)
            out[name].append(w)
            offset[i] = w[-1]
        out["t"].append(t)
        out["kinetic"].append(0.5 * mp * vp2 + 0.5 * (mc + ma) * vc2)
        out["potential"].append(-g * (mp * zp + mc * (zp + rz)))
        out["spring"].append(0.5 * kl * stretch * stretch)
    res = {k: np.concatenate(v) for k, v in out.items()}
    energy = res["kinetic"] + res["potential"] + res["spring"]
    dissipated = res["drag"] + res["line"] + res["mass"]
    return {
        "t": res["t"],
        "kinetic": res["kinetic"],
        "potential": res["potential"],
        "spring": res["spring"],
        "drag_work": res["drag"],
        "line_work": res["line"],
        "mass_work": res["mass"],
        "residual": energy + dissipated - energy[0],
    }
