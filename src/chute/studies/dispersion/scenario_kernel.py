"""numba kernel of the per-sample scenario rules: dispersed inputs -> the batch solver's inputs.

:func:`derive_inputs` (and :func:`_derive_block`, which the fused dispersion kernel
:func:`chute.studies.dispersion.kernel.disperse` calls per block) draws each dispersed input by its
inverse CDF (:mod:`chute.studies.dispersion.sampling_kernel`) and applies the rules of
:func:`chute.simulation.resolve_inputs` per sample: weight and mass, density (given, or the ISA at the
altitude), the drag areas (given, or scaled by a dispersed factor over its median), K, and v0
(given, or by Eq. 8 from v_ff and t_ep, with the early pressurization's fall and its load at
line stretch: :func:`_ep_block`).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from chute.studies.dispersion.sampling_kernel import CHUNK, _isa_block, _isa_range, _ppf_block
from chute.studies.dispersion.spec import INPUTS
from chute.studies.dispersion.vmath import exp_v, log_v

#: the inputs a scenario may disperse, in the order of the ``slots`` and ``nominal`` arrays
#: (:data:`chute.studies.dispersion.spec.INPUTS`; the indices below follow it)
ROLES = tuple(INPUTS)
(_W, _M, _RHO, _ALT, _DT, _V0, _VFF, _TEP, _K, _S0, _SF, _SLA, _S0F, _AREA, _CDF) = range(15)
#: rows of the output of :func:`derive_inputs`
OUT_ROWS = (
    "weight",
    "mass",
    "density",
    "v0",
    "sigma0",
    "sigma_f",
    "k",
    "v_ff",
    "t_ep",
    "ep_distance",
    "ep_g",
)


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _ep_block(w, m, rho, s0, vf, te, g0, v0, d_ep, ep_g):
    """Eq. (8) and the early pressurization's fall and load over a block (a loop of plain
    arithmetic, exp_v and log_v: it vectorizes)."""
    for i in range(w.size):
        # v_T [t + 2 tau ln((1 - A e) / (1 - A))], tau = m / (rho Sigma0 v_T): the fall of
        # m dv/dt = W - rho Sigma0 v^2 / 2 from v_ff over t_ep (v_T 2 tau = 2 m / (rho Sigma0));
        # written with five divisions (the loop's cost)
        r = rho[i] * s0[i]
        inv_r = 1.0 / r
        inv_m = 1.0 / m[i]
        v_t = math.sqrt(2.0 * w[i] * inv_r)
        aa = (vf[i] - v_t) / (vf[i] + v_t)
        ex = exp_v(-v_t * te[i] * (r * inv_m))
        den = 1.0 - aa * ex
        v0[i] = v_t * (1.0 + aa * ex) / den
        d_ep[i] = v_t * te[i] + 2.0 * m[i] * inv_r * log_v(den / (1.0 - aa))
        ep_g[i] = (0.5 * r * vf[i] * vf[i] - w[i]) * inv_m * (1.0 / g0)


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _derive_block(start, stop, u, codes, dists, emp, emp_at, slots, nominal, reps, flags, isa,
                  pres, lnp, temp, g0, out):  # fmt: skip
    """Samples start..stop-1 (one block) into columns 0..stop-start-1 of ``out``: inverse CDFs,
    then the scenario rules."""
    n = stop - start
    d = codes.size
    vals = np.empty((d, n))
    for j in range(d):
        _ppf_block(codes[j], dists[j], emp[emp_at[j] : emp_at[j + 1]], u[j, start:stop], vals[j])
    weight_given, has_mass, v_ff_mode, k_scale = flags[0], flags[1], flags[2], flags[3]
    sl = slots
    w_r, m_r, rho_r, v0_r, s0_r, sf_r = (
        out[0, :n],
        out[1, :n],
        out[2, :n],
        out[3, :n],
        out[4, :n],
        out[5, :n],
    )
    k_r, vf_r, te_r = out[6, :n], out[7, :n], out[8, :n]
    dep_r, epg_r = out[9, :n], out[10, :n]
    # row by row (each a plain loop that vectorizes): W, then m
    if sl[_W] >= 0:
        w_r[:] = vals[sl[_W]]
    elif sl[_M] >= 0 and weight_given == 0.0:
        w_r[:] = vals[sl[_M]] * g0
    else:
        w_r[:] = nominal[_W]
    if has_mass == 0.0:
        m_r[:] = w_r / g0
    elif sl[_M] >= 0:
        m_r[:] = vals[sl[_M]]
    else:
        m_r[:] = nominal[_M]
    # density: given, else the ISA (+ dT) at the altitude
    if sl[_RHO] >= 0:
        rho_r[:] = vals[sl[_RHO]]
    elif sl[_ALT] >= 0 or sl[_DT] >= 0:
        alt = vals[sl[_ALT]] if sl[_ALT] >= 0 else np.full(1, nominal[_ALT])
        if sl[_DT] < 0 and alt.size == n:  # the common case: one temperature offset
            _isa_block(alt, nominal[_DT], isa[0], isa[1], pres, lnp, temp, isa[2], rho_r)
        else:
            d_t = vals[sl[_DT]] if sl[_DT] >= 0 else np.full(1, nominal[_DT])
            _isa_range(0, n, alt, d_t, isa[0], isa[1], pres, lnp, temp, isa[2], rho_r)
    else:
        rho_r[:] = nominal[_RHO]
    # drag areas: given, or scaled by the sampled factor over its median
    s0_r[:] = vals[sl[_S0]] if sl[_S0] >= 0 else np.full(n, nominal[_S0])
    if sl[_SLA] >= 0:
        s0_r[:] = s0_r * (vals[sl[_SLA]] / reps[_SLA])
    if sl[_S0F] >= 0:
        s0_r[:] = s0_r * (vals[sl[_S0F]] / reps[_S0F])
    sf_r[:] = vals[sl[_SF]] if sl[_SF] >= 0 else np.full(n, nominal[_SF])
    size_r = np.ones(1)
    if sl[_AREA] >= 0:  # a canopy resized (Size Scaling): Sigma_f and Sigma0 ~ S
        size_r = vals[sl[_AREA]] / reps[_AREA]
        sf_r[:] = sf_r * size_r
        if flags[4] != 0.0:
            s0_r[:] = s0_r * size_r
    if sl[_CDF] >= 0:
        sf_r[:] = sf_r * (vals[sl[_CDF]] / reps[_CDF])
    k_r[:] = (vals[sl[_K]] if sl[_K] >= 0 else np.full(n, nominal[_K])) * k_scale
    if sl[_AREA] >= 0 and flags[5] != 0.0:  # K ~ sigma^3 = (S / S_median)^1.5 (Eq. 14)
        k_r[:] = k_r * (size_r * np.sqrt(size_r))
    if v_ff_mode != 0.0:
        vf_r[:] = vals[sl[_VFF]] if sl[_VFF] >= 0 else np.full(n, nominal[_VFF])
        te_r[:] = vals[sl[_TEP]] if sl[_TEP] >= 0 else np.full(n, nominal[_TEP])
        if sl[_AREA] >= 0 and flags[6] != 0.0:  # t_ep ~ chord ~ sigma
            te_r[:] = te_r * np.sqrt(size_r)
        _ep_block(w_r, m_r, rho_r, s0_r, vf_r, te_r, g0, v0_r, dep_r, epg_r)
    else:
        v0_r[:] = vals[sl[_V0]] if sl[_V0] >= 0 else np.full(n, nominal[_V0])
        vf_r[:] = math.nan
        te_r[:] = math.nan
        epg_r[:] = math.nan
        dep_r[:] = 0.0


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _derive_range(start, stop, u, codes, dists, emp, emp_at, slots, nominal, reps, flags, isa,
                  pres, lnp, temp, g0, out):  # fmt: skip
    """Samples start..stop-1 into out[:, start:stop], block by block (so that a block's values
    stay in cache)."""
    for b in range(start, stop, CHUNK):
        e = min(stop, b + CHUNK)
        _derive_block(b, e, u, codes, dists, emp, emp_at, slots, nominal, reps, flags, isa,
                      pres, lnp, temp, g0, out[:, b:e])  # fmt: skip


def derive_inputs(
    u: np.ndarray,
    codes: np.ndarray,
    dists: np.ndarray,
    emp: np.ndarray,
    emp_at: np.ndarray,
    slots: np.ndarray,
    nominal: np.ndarray,
    reps: np.ndarray,
    flags: np.ndarray,
    isa: np.ndarray,
    pressure: np.ndarray,
    ln_pressure: np.ndarray,
    temperature: np.ndarray,
    g0: float,
) -> np.ndarray:
    """Solver inputs of many samples from their uniform numbers, in one pass over each block.

    Per sample, the dispersed inputs are drawn by their inverse CDFs (:func:`ppf_many`'s), then
    the scenario rules of :func:`chute.simulation.resolve_inputs` apply: W from ``weight``, else
    ``mass g0`` when only the mass was given; m from ``mass``, else W / g0; rho from
    ``density``, else the ISA (+ dT) at ``altitude`` (as :func:`isa_fill`); Sigma0 from
    ``sigma0`` times ``slider_area`` and ``sigma0_factor`` over their medians; Sigma_f from
    ``sigma_f`` times ``area`` and ``cd_final`` over their medians; a dispersed ``area`` also
    scales the Sigma0, K and t_ep that were not given (``flags[4:7]``: x r, x r^1.5, x r^0.5
    with r the area over its median, the paper's size laws); K times ``k_scale``; v0
    from ``v0``, or by Eq. (8) from v_ff and t_ep, with the early pressurization's fall and
    its load at line stretch.

    Parameters
    ----------
    u : ndarray (d, n)  Uniform numbers in (0, 1) of the d dispersed inputs.
    codes : int64 (d,)  :data:`DIST_CODES` of each; ``dists`` (d, 7): their :func:`dist_row`.
    emp, emp_at : the empirical samples concatenated, and the offsets (d + 1) of each.
    slots : int64 (15,)  Row of u of each of :data:`ROLES`, -1 when not dispersed.
    nominal : (15,)  Fixed value of each role [SI] (NaN when not given).
    reps : (15,)  Median of each dispersed role [SI] (the factors' reference).
    flags : (7,)  weight_given, has_mass, v_ff_mode (1.0 / 0.0), k_scale, and whether Sigma0,
        K and t_ep follow a dispersed area (1.0 / 0.0).
    isa : (3,)  First altitude [m], step [m] and gas constant [J/(kg K)] of the ISA table;
        pressure [Pa], ln_pressure, temperature [K]: the table.
    g0 : float  Standard gravity [m/s^2].

    Returns
    -------
    ndarray (11, n)  Rows :data:`OUT_ROWS` [SI]: v_ff, t_ep and ep_g are NaN and ep_distance
    0 when v0 is given; the mass row is W / g0 when no mass was given.
    """
    n = u.shape[1]
    out = np.empty((len(OUT_ROWS), n))
    args = (codes, dists, emp, emp_at, slots, nominal, reps, flags, isa)
    args = (*args, pressure, ln_pressure, temperature, float(g0), out)
    _derive_range(0, n, u, *args)
    return out
