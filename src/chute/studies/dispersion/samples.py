"""Samples of a dispersion study: seeded uniforms, SI inputs per sample, solves per sample.

See :mod:`chute.studies.dispersion.run` for the rules (the same as chute.simulation.resolve_inputs, per
sample), the outputs and the random streams. Functions of a
:class:`~chute.studies.dispersion.run.DispersionSpec`.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

import numpy as np
from scipy.special import ndtr

from chute.core.constants import G0
from chute.studies.dispersion.sampling_kernel import PARALLEL_MIN

#: altitude step of the ISA table used for many altitudes [m]
ISA_STEP_M = 1.0
#: spawn key of the stream of input j: (STREAM_KEY, j)
STREAM_KEY = 3


def uniforms(spec, start: int, stop: int, parallel: bool = True) -> np.ndarray:
    """The uniform numbers (d, stop - start) in [0, 1) of samples start..stop-1, whatever the
    chunking (the kernels that read them keep them inside (0, 1)).

    Input j has its own PCG64 stream, ``SeedSequence(seed, spawn_key=(STREAM_KEY, j))``, whose
    i-th double is sample i's number (PCG64 draws one 64-bit output per double, and
    ``advance(start)`` jumps to sample ``start`` in O(log start)); with ``parallel``, two
    threads draw them (NumPy's generators release the GIL). With a rank correlation the numbers
    are mapped to standard normals (:func:`chute.studies.dispersion.sampling_kernel.ndtri_many`), correlated
    by the copula's Cholesky factor and mapped back (``ndtr``).
    """
    d = len(spec.dists)
    out = np.empty((d, stop - start))
    if d == 0 or stop <= start:
        return out

    def draw(j: int) -> None:
        bits = np.random.PCG64(np.random.SeedSequence(spec.seed, spawn_key=(STREAM_KEY, j)))
        bits.advance(start)
        np.random.Generator(bits).random(out=out[j])

    if parallel and d > 1 and stop - start >= PARALLEL_MIN:
        list(_pool().map(draw, range(d)))
    else:
        for j in range(d):
            draw(j)
    if spec.chol is not None:
        from chute.studies.dispersion.sampling_kernel import ndtri_many

        z = spec.chol @ ndtri_many(np.clip(out, 1e-300, 1.0 - 2.0**-53), parallel)
        ndtr(z, out=out)
    return out


@lru_cache(maxsize=1)
def _pool():
    from concurrent.futures import ThreadPoolExecutor

    return ThreadPoolExecutor(max_workers=2, thread_name_prefix="chute-uniforms")


@lru_cache(maxsize=1)
def _isa_table() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """ICAO atmosphere (ambiance) every ISA_STEP_M: altitude [m], pressure [Pa], its log
    [ln Pa], temperature [K]."""
    from ambiance import Atmosphere

    from chute.core.atmosphere import ALTITUDE_MAX_M, ALTITUDE_MIN_M

    n = round((ALTITUDE_MAX_M - ALTITUDE_MIN_M) / ISA_STEP_M)
    h = ALTITUDE_MIN_M + ISA_STEP_M * np.arange(n + 1)  # uniform, ending on the range's top
    assert h[-1] == ALTITUDE_MAX_M, "the ICAO range must be a whole number of table steps"
    atm = Atmosphere(h)
    return h, atm.pressure, np.log(atm.pressure), atm.temperature


def isa_density_many(alt, d_t) -> np.ndarray:
    """ISA (+ dT) density [kg/m^3] of many altitudes [m]: ambiance's pressure and temperature
    interpolated on a 1 m table (ln p and T linear; relative error < 1e-9, checked by the tests
    against chute.core.atmosphere.isa_density); NaN outside the ICAO range or for T <= 0."""
    from ambiance import CONST

    from chute.studies.dispersion.sampling_kernel import isa_fill

    h, pres, lnp, temp = _isa_table()
    return isa_fill(alt, d_t, h[0], ISA_STEP_M, pres, lnp, temp, CONST.R)


def kernel_args(spec) -> tuple:
    """The spec encoded for :func:`chute.studies.dispersion.scenario_kernel.derive_inputs` (after ``u``)."""
    from ambiance import CONST

    from chute.studies.dispersion.scenario_kernel import ROLES

    nom = spec.nominal
    d = len(spec.dists)
    rows = [dist.kernel_row() for _, dist in spec.dists]
    codes = np.array([r[0] for r in rows], dtype=np.int64)
    dists = np.array([r[1] for r in rows]).reshape(d, 7)
    emp_at = np.cumsum([0] + [r[2].size for r in rows]).astype(np.int64)
    emp = np.concatenate([r[2] for r in rows]) if rows else np.zeros(1)
    slots = np.full(len(ROLES), -1, dtype=np.int64)
    reps = np.full(len(ROLES), np.nan)
    for j, (name, rep) in enumerate(zip(spec.names, spec.reps, strict=True)):
        slots[ROLES.index(name)] = j
        reps[ROLES.index(name)] = rep
    fixed = {
        "weight": nom.weight,
        "mass": nom.mass,
        "density": nom.density,
        "altitude": nom.altitude,
        "temperature_offset": nom.temperature_offset,
        "v0": nom.v0,
        "v_ff": nom.v_ff,
        "t_ep": nom.t_ep,
        "k": nom.k,
        "sigma0": nom.sigma0,
        "sigma_f": nom.sigma_f,
    }
    nominal = np.array([np.nan if fixed.get(r) is None else float(fixed[r]) for r in ROLES])
    has_mass = "mass" in spec.names or nom.mass is not None
    flags = np.array([float(nom.weight_given), float(has_mass), float(nom.v_ff is not None)])
    flags = np.append(flags, float(nom.k_scale))
    # which values follow a dispersed area (the paper's size laws; Nominal.sized)
    flags = np.append(flags, [float(n in nom.sized) for n in ("sigma0", "k", "t_ep")])
    h, pres, lnp, temp = _isa_table()
    isa = np.array([h[0], ISA_STEP_M, CONST.R])
    return codes, dists, emp, emp_at, slots, nominal, reps, flags, isa, pres, lnp, temp, G0


def scenario_arrays(spec, u: np.ndarray) -> dict[str, Any]:
    """SI inputs of the samples whose uniforms are ``u`` (d, m): weight, mass (None when
    neither given nor dispersed: W / g0), density, v0, sigma0, sigma_f, k, v_ff, t_ep (NaN
    when v0 was given), and the early pressurization's fall ``ep_distance`` [m] (0 when v0 was
    given) and load at line stretch ``ep_g`` [g] (NaN when v0 was given); arrays of m values
    (:func:`chute.studies.dispersion.scenario_kernel.derive_inputs`, the rules of resolve_inputs)."""
    from chute.studies.dispersion.scenario_kernel import OUT_ROWS, derive_inputs

    args = kernel_args(spec)
    u = np.ascontiguousarray(u, dtype=np.float64)
    out = derive_inputs(u, *args)
    x = dict(zip(OUT_ROWS, out, strict=True))
    if args[7][1] == 0.0:  # no mass: the solver takes W / g0
        x["mass"] = None
    return x
