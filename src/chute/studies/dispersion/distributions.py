"""Input distributions for dispersion studies: parsing (units at the edge) and inverse CDFs.

A distribution is written as a string, like a quantity, with its units on every dimensional
argument (parsed with pint through :mod:`chute.units`):

- ``normal(mean, sd)``, e.g. ``normal(205 lbf, 15 lbf)``;
- ``uniform(lo, hi)``, e.g. ``uniform(150 ft/s, 190 ft/s)``;
- ``lognormal(median, log_sd)``: ``X = median * exp(log_sd * Z)``, Z standard normal, log_sd
  dimensionless, e.g. ``lognormal(0.08, 0.3)`` for K;
- ``triangular(lo, mode, hi)``;
- ``empirical(FILE, COLUMN[, UNIT])``: resampling (bootstrap) of a CSV or Parquet column; the
  unit comes from the third argument or from a ``[unit]`` in the column header;
- ``flysight(FILE.json)``: the fitted K values of a ``chute flysight DIR --json`` output
  (entries with an ``error`` carry no K and are skipped);

each optionally truncated with ``lo=Q`` and/or ``hi=Q`` keyword arguments, e.g.
``normal(90 kg, 12 kg, lo=55 kg, hi=130 kg)`` (sampled exactly by inverse CDF on the truncated
range, not by rejection).

Every distribution maps numbers ``u`` in (0, 1) to values by its (truncated) inverse CDF
(:meth:`Distribution.ppf`), so that the same uniform numbers serve independent sampling, the
Gaussian copula of rank-correlated inputs and the Sobol' estimator.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy.special import ndtr

from chute.errors import InputError
from chute.io.files import FileSource, file_source

#: distribution name -> number of positional arguments
KINDS = {
    "normal": 2,
    "uniform": 2,
    "lognormal": 2,
    "triangular": 3,
    "empirical": (2, 3),
    "flysight": 1,
}
_CALL = re.compile(r"^\s*([A-Za-z_][A-Za-z_0-9]*)\s*\((.*)\)\s*$", re.S)


@dataclass(frozen=True)
class Distribution:
    """A one-dimensional input distribution in SI units.

    Attributes
    ----------
    kind : str  One of :data:`KINDS`.
    params : tuple of float  Its parameters [SI]: (mean, sd), (lo, hi), (median, log_sd),
        (lo, mode, hi); empty for an empirical sample.
    lo, hi : float  Truncation bounds [SI] (-inf / inf when none).
    sample : ndarray or None  Sorted sample of an empirical distribution [SI].
    text : str  What the user wrote (for messages and the JSON).
    """

    kind: str
    params: tuple[float, ...]
    lo: float = -math.inf
    hi: float = math.inf
    sample: np.ndarray | None = field(default=None, repr=False, compare=False)
    text: str = ""

    def cdf(self, x: np.ndarray) -> np.ndarray:
        """Untruncated CDF (the empirical one as a step function)."""
        x = np.asarray(x, dtype=float)
        k, p = self.kind, self.params
        if k == "normal":
            return ndtr((x - p[0]) / p[1])
        if k == "lognormal":
            with np.errstate(divide="ignore", invalid="ignore"):
                z = (np.log(np.maximum(x, 0.0)) - math.log(p[0])) / p[1]
            return ndtr(z)
        if k == "uniform":
            return np.clip((x - p[0]) / (p[1] - p[0]), 0.0, 1.0)
        if k == "triangular":
            lo, mode, hi = p
            left = (x - lo) ** 2 / ((hi - lo) * (mode - lo)) if mode > lo else np.ones_like(x)
            right = 1.0 - (hi - x) ** 2 / ((hi - lo) * (hi - mode)) if hi > mode else 1.0
            out = np.where(x <= mode, left, right)
            return np.clip(np.where(x <= lo, 0.0, np.where(x >= hi, 1.0, out)), 0.0, 1.0)
        s = self.sample
        return np.searchsorted(s, x, side="right") / s.size

    def kernel_row(self) -> tuple[int, np.ndarray, np.ndarray]:
        """(code, row, sample) of this distribution as the numba kernels read it
        (:func:`chute.studies.dispersion.sampling_kernel.dist_row`): truncation as CDF values at the bounds."""
        from chute.studies.dispersion.sampling_kernel import DIST_CODES, dist_row, sample_array

        row = dist_row(self.params, *self.truncation_cdf(), self.lo, self.hi)
        return DIST_CODES[self.kind], row, sample_array(self.sample)

    def truncation_cdf(self) -> tuple[float, float]:
        """(F(lo), F(hi)) of the untruncated CDF at the truncation bounds: (0, 1) when there are
        none, and for an empirical sample (filtered to lo..hi when parsed)."""
        if self.kind == "empirical":
            return 0.0, 1.0
        f_lo = float(self.cdf(np.array(self.lo))) if self.lo > -math.inf else 0.0
        f_hi = float(self.cdf(np.array(self.hi))) if self.hi < math.inf else 1.0
        return f_lo, f_hi

    def ppf(self, u: np.ndarray) -> np.ndarray:
        """Inverse CDF on the truncated range [SI]: values for numbers ``u`` in (0, 1)
        (:func:`chute.studies.dispersion.sampling_kernel.ppf_row`)."""
        from chute.studies.dispersion.sampling_kernel import ppf_row

        return ppf_row(*self.kernel_row(), u)

    def median(self) -> float:
        """The median of the (truncated) distribution [SI]."""
        return float(self.ppf(np.array([0.5]))[0])

    def support(self) -> tuple[float, float]:
        """Smallest and largest values the sampler can return [SI]."""
        eps = np.array([1e-12, 1.0 - 1e-12])
        a, b = self.ppf(eps)
        return float(a), float(b)


def _split_args(text: str) -> list[str]:
    parts, depth, cur = [], 0, ""
    for ch in text:
        if ch == "(":
            depth += 1
        elif ch == ")":
            depth -= 1
        if ch == "," and depth == 0:
            parts.append(cur.strip())
            cur = ""
        else:
            cur += ch
    if cur.strip():
        parts.append(cur.strip())
    return parts


def looks_like_distribution(value: Any) -> bool:
    """True when a scenario value is written as ``name(...)`` (a distribution)."""
    return isinstance(value, str) and _CALL.match(value) is not None


def parse_distribution(
    text: str,
    field: str,
    parse_value,
    *,
    files: FileSource | None = None,
) -> Distribution:
    """Parse a distribution string into SI (see the module docstring).

    Parameters
    ----------
    text : str  E.g. ``"normal(205 lbf, 15 lbf)"``.
    field : str  The input it came from (``weight``), named in every error.
    parse_value : callable  ``(value, field) -> float [SI]``: the option's own quantity parser
        (refuses a missing unit or a wrong dimension).
    files : chute.io.files.FileSource, optional  Where ``empirical(FILE, ...)`` and
        ``flysight(FILE)`` read FILE: None is the file system (:class:`~chute.io.files.LocalFiles`,
        the CLI and the library); ``chute serve`` passes :class:`~chute.io.files.Uploads`, the
        files sent with the request (a request never reaches the server's files).

    Raises
    ------
    InputError  Unknown name, wrong number of arguments, a missing unit or wrong dimension,
        a negative spread, lo > hi, or an unreadable empirical source.
    """
    m = _CALL.match(text)
    if m is None:
        raise InputError(field, f"expected a distribution like 'normal(MEAN, SD)', got {text!r}")
    kind, inner = m.group(1).lower(), m.group(2)
    if kind not in KINDS:
        raise InputError(
            field, f"unknown distribution {m.group(1)!r}; expected one of {', '.join(KINDS)}"
        )
    args = _split_args(inner)
    positional = [a for a in args if not re.match(r"^(lo|hi)\s*=", a)]
    bounds = {
        a.split("=", 1)[0].strip(): a.split("=", 1)[1].strip()
        for a in args
        if re.match(r"^(lo|hi)\s*=", a)
    }
    want = KINDS[kind]
    counts = want if isinstance(want, tuple) else (want,)
    if len(positional) not in counts:
        raise InputError(
            field,
            f"{kind}() takes {' or '.join(map(str, counts))} arguments, got {len(positional)} "
            f"in {text!r}",
        )
    lo = _part(parse_value, bounds["lo"], field, "lo") if "lo" in bounds else -math.inf
    hi = _part(parse_value, bounds["hi"], field, "hi") if "hi" in bounds else math.inf
    if lo >= hi:
        raise InputError(field, f"truncation needs lo < hi, got {text!r}")
    sample = None
    if kind == "normal":
        params = (parse_value(positional[0], field), _part(parse_value, positional[1], field, "sd"))
        if not params[1] > 0.0:
            raise InputError(field, f"normal() needs sd > 0, got {positional[1]!r}")
    elif kind == "uniform":
        params = tuple(parse_value(a, field) for a in positional)
        if not params[0] < params[1]:
            raise InputError(field, f"uniform(lo, hi) needs lo < hi, got {text!r}")
    elif kind == "lognormal":
        params = (parse_value(positional[0], field), _dimensionless(positional[1], field))
        if not params[0] > 0.0:
            raise InputError(field, f"lognormal() needs a median > 0, got {positional[0]!r}")
        if not params[1] > 0.0:
            raise InputError(field, f"lognormal() needs log_sd > 0, got {positional[1]!r}")
    elif kind == "triangular":
        params = tuple(parse_value(a, field) for a in positional)
        if not (params[0] <= params[1] <= params[2] and params[0] < params[2]):
            raise InputError(
                field, f"triangular(lo, mode, hi) needs lo <= mode <= hi, lo < hi: {text!r}"
            )
    else:
        params = ()
        name = positional[0].strip("'\"")
        source = file_source(files).read(name, field)
        if kind == "flysight":
            raw = _flysight_k(name, field, source)
        else:
            raw = _column(positional, field, parse_value, source)
        raw = raw[(raw >= lo) & (raw <= hi)]
        if raw.size < 2:
            raise InputError(
                field, f"empirical sample needs at least 2 values (in lo..hi), got {raw.size}"
            )
        sample = np.sort(raw)
    if kind != "empirical" and kind != "flysight":
        # each argument passed the option's parser: refuse a mass beside a force (both read)
        dimensional = positional[:1] if kind == "lognormal" else positional
        _one_kind_of_unit([*dimensional, *bounds.values()], field, text)
        d = Distribution(kind, tuple(float(p) for p in params), lo, hi, None, text)
        if lo > -math.inf or hi < math.inf:
            f_lo, f_hi = d.truncation_cdf()
            if not f_hi - f_lo > 1e-12:
                raise InputError(field, f"truncation lo..hi holds no probability in {text!r}")
        return d
    return Distribution("empirical", (), lo, hi, sample, text)


def _one_kind_of_unit(args, field: str, text: str) -> None:
    """Refuse arguments in units of different kinds (``normal(100 kg, 8 lbf)``: a mass and a
    force), which the option's parser would otherwise convert each on its own."""
    from chute.units import DIMENSIONS, ureg

    names = {ureg().get_dimensionality(v[1]): k for k, v in DIMENSIONS.items()}
    kinds: dict[str, str] = {}
    for a in args:
        try:
            q = ureg().Quantity(a.strip())
        except Exception:  # the option's parser reports unreadable arguments
            continue
        if hasattr(q, "dimensionality") and not q.dimensionless:
            dim = q.dimensionality
            kinds.setdefault(names.get(dim, str(dim)), a.strip())
    if len(kinds) > 1:
        seen = ", ".join(f"{a!r} is a {d}" for d, a in kinds.items())
        first = next(iter(kinds))
        raise InputError(
            field,
            f"mixes kinds of units in {text!r}: {seen}; write every argument as a {first}",
        )


def _part(parse_value, text: str, field: str, part: str) -> float:
    """``parse_value(text, field)``, an error saying which argument (``lo``, ``hi``, ``sd``)."""
    try:
        return parse_value(text, field)
    except InputError as exc:
        raise InputError(field, f"{part}: {exc.message}") from None


def _dimensionless(text: str, field: str) -> float:
    from chute.units import parse_dimensionless

    return parse_dimensionless(text, field)


def _column(positional: list[str], field: str, parse_value, source: bytes) -> np.ndarray:
    """The column ``positional[1]`` of the CSV or Parquet file ``positional[0]`` (its bytes:
    ``source``), in SI."""
    import io

    path, column = positional[0].strip("'\""), positional[1].strip("'\"")
    p = Path(path)
    where = io.BytesIO(source)
    try:
        if p.suffix.lower() in (".parquet", ".pq"):
            import pyarrow.parquet as pq

            table = pq.read_table(where)
            names = table.column_names
        else:
            import pandas as pd

            frame = pd.read_csv(where)
            names = list(frame.columns)
    except Exception as exc:
        raise InputError(field, f"cannot read {path!r}: {exc}") from None
    header = next((n for n in names if n == column or n.split("[")[0].strip() == column), None)
    if header is None:
        raise InputError(field, f"column {column!r} not in {path!r}; columns: {names}")
    values = (
        table.column(header).to_numpy()
        if p.suffix.lower() in (".parquet", ".pq")
        else frame[header].to_numpy()
    )
    try:
        values = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise InputError(field, f"column {header!r} of {path!r} is not numeric") from None
    values = values[np.isfinite(values)]
    unit = positional[2].strip("'\"") if len(positional) == 3 else None
    if unit is None and "[" in header and header.endswith("]"):
        unit = header[header.index("[") + 1 : -1].strip()
    if unit in (None, "", "1", "-"):
        scale = parse_value("1", field)  # refuses a missing unit for a dimensional option
    else:
        scale = parse_value(f"1 {unit}", field)
    return values * scale


def _flysight_k(path: str, field: str, source: bytes) -> np.ndarray:
    """The fitted K of a ``chute flysight --json`` output ``path`` (its bytes: ``source``)."""
    import json

    p = Path(path.strip("'\""))
    try:
        data = json.loads(source.decode("utf-8"))
    except ValueError as exc:
        raise InputError(field, f"cannot read {str(p)!r} as JSON: {exc}") from None
    entries: list = []
    if isinstance(data, dict):
        entries += list(data.get("jumps", []))
        if isinstance(data.get("reference"), dict):
            entries.append(data["reference"])
        entries += list(data.get("predictions", []))
    good = [e for e in entries if isinstance(e, dict) and "error" not in e]

    def unusable(e: dict) -> bool:
        return e.get("plausible") is False or e.get("described") is False

    bad = [e for e in good if unusable(e)]
    good = [e for e in good if not unusable(e)]
    if bad and not good:
        raise InputError(
            field,
            f"every K in {str(p)!r} comes from a fit flagged plausible: false or described: "
            f"false ({len(bad)} jumps: K, R_p, Sigma0 or t_ep outside their physical ranges, "
            "or a main peak the model does not reproduce; see each jump's 'plausibility' and "
            "'not_described'): refusing to draw openings from them",
        )
    if bad:
        import warnings

        warnings.warn(
            f"flysight({p}): {len(bad)} of {len(bad) + len(good)} fitted K come from fits "
            "flagged plausible: false or described: false and are left out",
            RuntimeWarning,
            stacklevel=2,
        )
    ks = [e.get("k") for e in good]
    ks = [float(k) for k in ks if isinstance(k, int | float) and math.isfinite(k)]
    if not ks:
        raise InputError(field, f"no fitted K in {str(p)!r} (expected {{'jumps': [{{'k': ...}}]}})")
    return np.asarray(ks)
