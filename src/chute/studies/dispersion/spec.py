"""The specification of a dispersion study: dispersable inputs, nominal scenario, validated spec.

:func:`make_spec` checks a study (inputs, N, seed, limits, the rank-correlation matrix) and
returns a :class:`DispersionSpec`, which :func:`chute.studies.dispersion.run.run_dispersion` runs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from chute.errors import InputError
from chute.studies.dispersion.distributions import Distribution

#: dispersable inputs (the keywords of chute.simulation.resolve_inputs) -> dimension for chute.units
INPUTS: dict[str, str] = {
    "weight": "force",
    "mass": "mass",
    "density": "density",
    "altitude": "length",
    "temperature_offset": "temperature_difference",
    "v0": "speed",
    "v_ff": "speed",
    "t_ep": "time",
    "k": "dimensionless",
    "sigma0": "area",
    "sigma_f": "area",
    "slider_area": "area",
    "sigma0_factor": "dimensionless",
    "area": "area",
    "cd_final": "dimensionless",
}
DEFAULT_CHUNK = 1 << 20
DEFAULT_PERCENTILES = (50.0, 90.0, 99.0, 99.9)
DEFAULT_SENSITIVITY_N = 1 << 14


@dataclass(frozen=True)
class Nominal:
    """The scenario's fixed values [SI] (what resolve_inputs gave; see ResolvedInputs).

    weight [N], mass [kg] or None (weight/G0), density [kg/m^3], v0 [m/s], v_ff [m/s] or None,
    t_ep [s] or None, k [-], sigma0 [m^2], sigma_f [m^2], altitude [m] or None,
    temperature_offset [K]; ``weight_given``: the weight was an option (else from mass x G0);
    ``k_scale``: factor on every K (fixed or sampled), e.g. a slider-mass change (Eq. 7).
    ``area``: the canopy's planform area S [m^2] (given, or the catalog canopy's);
    ``sized``: the values among sigma0, sigma_f, k, t_ep that follow the canopy's size (not given
    directly): when the area changes by a factor r, each is scaled by the paper's size laws
    (Sigma0, Sigma_f x r, K x r^1.5, t_ep x r^0.5; :class:`chute.scenario.SizeScaling`).
    """

    weight: float
    mass: float | None
    density: float
    v0: float
    v_ff: float | None
    t_ep: float | None
    k: float
    sigma0: float
    sigma_f: float
    altitude: float | None = None
    temperature_offset: float = 0.0
    weight_given: bool = True
    k_scale: float = 1.0
    area: float | None = None
    sized: tuple[str, ...] = ()


@dataclass(frozen=True)
class DispersionSpec:
    """A dispersion study [SI]. Picklable: a Dask worker rebuilds any chunk from it.

    Attributes
    ----------
    nominal : Nominal  Fixed values.
    dists : tuple of (name, Distribution)  The dispersed inputs, in :data:`INPUTS` order.
    reps : tuple of float  Each dispersed input's value in ``nominal`` (its median).
    chol : ndarray or None  Cholesky factor of the copula correlation (None: independent).
    rank_correlation : tuple  ((a, b, rho_S), ...) as asked.
    n, seed : int  Samples, seed.
    limits_g : tuple of float  Exceedance limits [g].
    percentiles : tuple of float  Percentiles reported [0-100].
    altitude_loss : bool  Compute the altitude lost (the distance series of the batch solve,
        about 10 % of the solve's time); False reports it as NaN.
    """

    nominal: Nominal
    dists: tuple[tuple[str, Distribution], ...]
    reps: tuple[float, ...]
    chol: np.ndarray | None
    rank_correlation: tuple
    n: int
    seed: int
    limits_g: tuple[float, ...] = ()
    percentiles: tuple[float, ...] = DEFAULT_PERCENTILES
    altitude_loss: bool = True

    @property
    def names(self) -> tuple[str, ...]:
        """Names of the dispersed inputs."""
        return tuple(n for n, _ in self.dists)


def make_spec(
    nominal: Nominal,
    dists: dict[str, Distribution],
    *,
    n: int,
    seed: int = 0,
    limits_g: tuple[float, ...] = (),
    rank_correlation: dict[tuple[str, str], float] | None = None,
    percentiles: tuple[float, ...] = DEFAULT_PERCENTILES,
    altitude_loss: bool = True,
) -> DispersionSpec:
    """A validated :class:`DispersionSpec` (SI inputs; see the module docstring).

    Parameters
    ----------
    nominal : Nominal  Fixed scenario values [SI]; a dispersed input's value there is its median.
    dists : dict name -> Distribution  Dispersed inputs (names of :data:`INPUTS`).
    n : int  Number of samples (>= 1).
    seed : int  Seed (>= 0).
    limits_g : tuple of float  Exceedance limits on a_max [g].
    rank_correlation : dict (name_a, name_b) -> Spearman rho, optional.
    percentiles : tuple of float  Percentiles reported [0-100].
    """
    for name in dists:
        if name not in INPUTS:
            raise InputError(name, f"cannot be dispersed; dispersable inputs: {list(INPUTS)}")
    if n is None or int(n) < 1:
        raise InputError("n", f"needs a number of samples >= 1, got {n}")
    if seed < 0:
        raise InputError("seed", f"must be >= 0, got {seed}")
    if "v0" in dists and nominal.v_ff is not None:
        raise InputError(
            "v0", "a dispersed v0 replaces v_ff and t_ep (Eq. 8): give one or the other"
        )
    if nominal.v_ff is None and ({"v_ff", "t_ep"} & set(dists)):
        raise InputError("v_ff", "v_ff and t_ep cannot be dispersed when v0 is given")
    ordered = tuple((name, dists[name]) for name in INPUTS if name in dists)
    names = [nm for nm, _ in ordered]
    chol, rc = None, ()
    if rank_correlation:
        c = np.eye(len(names))
        for (a, b), rho in rank_correlation.items():
            for x in (a, b):
                if x not in names:
                    raise InputError(
                        "rank_correlation", f"{x!r} is not a dispersed input ({names})"
                    )
            if a == b or not -1.0 < rho < 1.0:
                raise InputError(
                    "rank_correlation", f"needs two inputs and -1 < rho < 1, got {a},{b}={rho}"
                )
            i, j = names.index(a), names.index(b)
            c[i, j] = c[j, i] = 2.0 * math.sin(math.pi * rho / 6.0)
        try:
            chol = np.linalg.cholesky(c)
        except np.linalg.LinAlgError:
            raise InputError(
                "rank_correlation", "the rank-correlation matrix is not positive definite"
            ) from None
        rc = tuple((a, b, float(r)) for (a, b), r in rank_correlation.items())
    reps = tuple(d.median() for _, d in ordered)
    for q in percentiles:
        if not 0.0 <= q <= 100.0:
            raise InputError("percentile", f"must be in 0-100, got {q}")
    return DispersionSpec(
        nominal,
        ordered,
        reps,
        chol,
        rc,
        int(n),
        int(seed),
        tuple(map(float, limits_g)),
        tuple(map(float, percentiles)),
        bool(altitude_loss),
    )
