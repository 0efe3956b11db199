"""Batch solver of the IPM slider-descent stage: many designs at once, same physics as solve_ipm.

:func:`solve_batch` takes broadcastable SI arrays and returns, per design, the peak
deceleration, its time, the end time of slider descent, the distance fallen in slider descent
and a status code. It solves the
reduced dimensionless IPM (see :mod:`chute.core.ipm`): with ``dSigma/dt(0) = 0`` a design's
solution depends only on ``(R_p, Z0, Sigma_f/Sigma0)``, and the dimensional results follow by
scaling (``a_max = A_max g``, ``t = tau v0 / g``, ``v = V v0`` with ``g = W/m``).

The integrator (:mod:`chute.core.kernels.batch_kernel`) is a Taylor-series method of order 16 whose
coefficients are exact (Cauchy products of the polynomial right-hand side), with the end event
``Sigma = Sigma_f`` and the local maxima of the deceleration root-found on each step's
polynomial. As in :func:`chute.core.solve.solve_ipm`, ``a_max`` is the largest of ``a(0)``,
every interior local maximum and ``a(t_f)``; ``a_max_location`` says which.

Status codes (:data:`STATUS_NAMES`): 0 ok; 1 Sigma_f never reached (K = 0); 2 invalid input
(non-finite or non-positive values, ``sigma_f <= sigma0``, ``k < 0``, booleans, values outside
the possible range of :data:`chute.core.envelope.ENVELOPE`, e.g. a density of 1e-300 or 3 kg/m^3,
v0 above Mach 1, K above 1e3); 3 numerical failure
(step budget exhausted). Every output of a design whose status is not 0 is NaN (``r_p`` and
``z0`` stay defined for status 1 and 3), and a bad design never affects the others.

The kernel is JIT-compiled by numba on first use and cached on disk
(:func:`ensure_cache_dir`), so later processes load the machine code instead of compiling.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

from chute.core.results import Renamed
from chute.errors import InputError, reject_quantity

STATUS_OK = 0
STATUS_NOT_REACHED = 1
STATUS_INVALID = 2
STATUS_FAILED = 3
#: status code -> meaning
STATUS_NAMES = ("ok", "sigma_f_not_reached", "invalid_input", "numerical_failure")
#: a_max_location code -> meaning (-1: no result)
LOCATION_NAMES = ("start", "interior", "end")


@dataclass(frozen=True)
class BatchResult:
    """Results of :func:`solve_batch`, arrays of the broadcast shape of the inputs.

    Attributes
    ----------
    a_max_g : ndarray  Peak deceleration in slider descent [g] (NaN unless status is 0).
    t_max_s : ndarray  Time of the peak since the start of slider descent [s].
    t_f_s : ndarray  End of slider descent, Sigma = Sigma_f [s].
    v_f_m_s : ndarray  Speed at t_f, positive downward [m/s] (``v_f``: its deprecated name).
    r_p : ndarray  R_p of Eq. (10) [-] (NaN for invalid input).
    z0 : ndarray  (v0/v_T)^2 [-] (NaN for invalid input).
    status : ndarray of int8  0 ok, 1 Sigma_f not reached, 2 invalid input, 3 failure.
    a_max_location_code : ndarray of int8  0 start (t = 0), 1 interior, 2 end (t = t_f), -1
        none (what the kernel writes; :attr:`a_max_location` names them).
    distance_m : ndarray or None  Distance fallen from t = 0 to t_f, the integral of the speed
        [m] (``v0^2 / g * int_0^tau_f V dtau``, carried as one more Taylor series of the solve;
        NaN unless status is 0); None unless ``solve_batch(..., distance=True)``.

    ``a_max_location`` (``"start"``, ``"interior"``, ``"end"``, ``"none"`` where no result) and
    ``status_name`` are computed from the codes when first read, not by the solver.
    """

    a_max_g: np.ndarray = field(repr=False)
    t_max_s: np.ndarray = field(repr=False)
    t_f_s: np.ndarray = field(repr=False)
    v_f_m_s: np.ndarray = field(repr=False)
    r_p: np.ndarray = field(repr=False)
    z0: np.ndarray = field(repr=False)
    status: np.ndarray = field(repr=False)
    a_max_location_code: np.ndarray = field(repr=False)
    distance_m: np.ndarray | None = field(repr=False, default=None)

    @property
    def shape(self) -> tuple[int, ...]:
        """Broadcast shape of the inputs."""
        return self.status.shape

    @property
    def ok(self) -> np.ndarray:
        """Boolean mask of the designs solved to Sigma_f (status 0)."""
        return self.status == STATUS_OK

    v_f = Renamed("v_f_m_s")  # the deprecated name, one release

    @cached_property
    def a_max_location(self) -> np.ndarray:
        """Where each peak is, as the other results say it: ``"start"``, ``"interior"``,
        ``"end"``, or ``"none"`` (no result); computed from :attr:`a_max_location_code` on first
        read."""
        return np.asarray((*LOCATION_NAMES, "none"))[self.a_max_location_code]

    @cached_property
    def status_name(self) -> np.ndarray:
        """Each status in words (:data:`STATUS_NAMES`)."""
        return np.asarray(STATUS_NAMES)[self.status]

    def _columns(self) -> dict[str, np.ndarray]:
        cols = {
            "a_max_g": self.a_max_g,
            "t_max_s": self.t_max_s,
            "t_f_s": self.t_f_s,
            "v_f_m_s": self.v_f_m_s,
            "r_p": self.r_p,
            "z0": self.z0,
            "status": self.status,
            "status_name": self.status_name,
            "a_max_location": self.a_max_location,
            "a_max_location_code": self.a_max_location_code,
        }
        if self.distance_m is not None:
            cols["distance_m"] = self.distance_m
        return cols

    def to_dict(self) -> dict[str, list]:
        """JSON-ready: each output as a (nested, in the broadcast shape) list, SI units in the
        key names; NaN stays NaN (:mod:`chute.io.jsonout` prints it null)."""
        return {k: np.asarray(v).tolist() for k, v in self._columns().items()}

    def to_frame(self):
        """One row a design (the broadcast shape flattened in C order), one column an output."""
        import pandas as pd

        return pd.DataFrame({k: np.ravel(v) for k, v in self._columns().items()})


def _user_cache_dir() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "chute" / "numba"


def ensure_cache_dir() -> str:
    """Make sure numba can cache the compiled kernel; return the cache folder used.

    numba caches beside the source (``chute/core/__pycache__``) when that folder is writable.
    When it is not (e.g. a read-only site-packages) and ``NUMBA_CACHE_DIR`` is not set, this
    points numba (and, through the environment, worker processes) at ``~/.cache/chute/numba``
    (``$XDG_CACHE_HOME`` respected). Must run before :mod:`chute.core.kernels.batch_kernel` is
    imported, which :func:`solve_batch` does.
    """
    from numba.core import config

    if config.CACHE_DIR:
        return str(config.CACHE_DIR)
    here = Path(__file__).resolve().parent
    pycache = here / "__pycache__"
    try:
        pycache.mkdir(exist_ok=True)
        writable = os.access(pycache, os.W_OK)
    except OSError:
        writable = False
    if writable:
        return str(pycache)
    folder = _user_cache_dir()
    folder.mkdir(parents=True, exist_ok=True)
    config.CACHE_DIR = str(folder)
    os.environ.setdefault("NUMBA_CACHE_DIR", str(folder))
    return str(folder)


def _kernel():
    ensure_cache_dir()
    from chute.core.kernels import batch_kernel

    return batch_kernel


def _flat(name: str, value, shape: tuple[int, ...]) -> np.ndarray:
    """A C-contiguous float64 1-D array of the broadcast size, or of size 1 for a scalar.

    Values outside the envelope's possible range (:data:`chute.core.envelope.ENVELOPE`) and booleans
    become NaN, which the kernel flags as invalid input (status 2), as it does a non-positive or
    non-finite value.
    """
    reject_quantity(name, value)
    is_bool = isinstance(value, bool | np.bool_) or np.asarray(value).dtype == np.bool_
    if np.iscomplexobj(value):  # numpy would drop the imaginary part with only a warning
        raise InputError(name, f"expected real numbers (an SI array), got complex {value!r:.60}")
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(name, f"expected numbers (an SI array), got {value!r:.60}") from None
    if is_bool:
        a = np.full(a.shape, np.nan)
    a = _outside_envelope_nan(name, a)
    if a.size == 1:
        return np.ascontiguousarray(a.reshape(1))
    if a.shape != shape:
        a = np.broadcast_to(a, shape)
    return np.ascontiguousarray(a).reshape(-1)


def _outside_envelope_nan(name: str, a: np.ndarray) -> np.ndarray:
    """``a`` with NaN where a value is outside the envelope's possible range of ``name``."""
    from chute.core.envelope import ENVELOPE

    lim = ENVELOPE.get(name)
    if lim is None:
        return a
    with np.errstate(invalid="ignore"):
        low = a < lim.low if lim.low_ok else a <= lim.low
        bad = low | (a > lim.high)
    if not bad.any():
        return a
    return np.where(bad, np.nan, a)


def solve_batch(
    weight,
    density,
    v0,
    sigma0,
    sigma_f,
    k,
    mass=None,
    *,
    parallel: bool = True,
    distance: bool = False,
) -> BatchResult:
    """Solve the IPM slider-descent stage for many designs (dSigma/dt(0) = 0).

    Parameters
    ----------
    weight : array_like  Total suspended weight W [N].
    density : array_like  Air density rho [kg/m^3].
    v0 : array_like  Speed at the start of slider descent, positive downward [m/s].
    sigma0 : array_like  Drag area at the start of slider descent [m^2].
    sigma_f : array_like  Drag area at the end of slider descent [m^2].
    k : array_like  Spreading-rate constant K of Eq. (6) [-].
    mass : array_like, optional  Total mass [kg]; default ``weight / G0`` (so g = G0).
    parallel : bool  Use all numba threads (default); False runs on the calling thread only,
        for callers that parallelize themselves (e.g. Dask workers).
    distance : bool  Also integrate the distance fallen in slider descent (``distance_m``),
        as one more Taylor series of the same solve (about 10 % more time); default False
        (``distance_m`` is then None).

    Notes
    -----
    All arrays broadcast together (NumPy rules). Invalid designs are flagged in ``status``,
    never raised, so that one bad design does not stop a sweep.

    Returns
    -------
    BatchResult  Arrays of the broadcast shape.

    Raises
    ------
    InputError  When the inputs are not numeric or do not broadcast.
    """
    names = ("weight", "density", "v0", "sigma0", "sigma_f", "k")
    values = (weight, density, v0, sigma0, sigma_f, k)
    raw = {n: v for n, v in zip(names, values, strict=True)}
    if mass is not None:
        raw["mass"] = mass
    for n, v in raw.items():
        reject_quantity(n, v)
    try:
        shape = np.broadcast_shapes(*(np.shape(v) for v in raw.values()))
    except ValueError:
        shapes = ", ".join(f"{n}{np.shape(v)}" for n, v in raw.items())
        raise InputError("solve_batch", f"inputs do not broadcast together: {shapes}") from None
    flat = {n: _flat(n, v, shape) for n, v in raw.items()}
    has_mass = mass is not None
    m = flat["mass"] if has_mass else np.ones(1)
    n = int(np.prod(shape, dtype=np.int64))
    res = np.empty((7 if distance else 6, n))
    status = np.empty(n, dtype=np.int8)
    loc = np.empty(n, dtype=np.int8)
    if n:
        args = [flat[x] for x in names]
        kernel = _kernel()
        if parallel:
            import numba

            # dynamic scheduling of the chunks: a thread slowed down by other processes does
            # not hold the others back
            with numba.parallel_chunksize(1):
                kernel.solve_designs(*args, m, has_mass, res, status, loc)
        else:
            kernel.solve_designs_serial(*args, m, has_mass, res, status, loc)
    cols = [res[j].reshape(shape) for j in range(res.shape[0])]
    return BatchResult(
        a_max_g=cols[0],
        t_max_s=cols[1],
        t_f_s=cols[2],
        v_f_m_s=cols[3],
        r_p=cols[4],
        z0=cols[5],
        status=status.reshape(shape),
        a_max_location_code=loc.reshape(shape),
        distance_m=cols[6] if distance else None,
    )
