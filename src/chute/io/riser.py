"""Riser-load CSV files: read and write.

Format (see ``docs/riser_loads.md``): comma-separated, one header row, every column's unit in
square brackets after its name, then one row per sample::

    time [s],LF [lbf],RF [lbf],LR [lbf],RR [lbf],switch [1]
    0.000,1.2,0.8,2.1,1.9,0

Column rules, by unit (parsed with pint through :mod:`chute.units`):

- **time**: the column whose unit is a time (``s``, ``ms``). If several columns carry a time
  unit, the one named ``time`` or ``t`` is taken. Strictly increasing; the sampling may be
  irregular (nothing is resampled).
- **force**: every column whose unit is a force (``N``, ``kN``, ``lbf``, ``kgf``) or a mass used as
  a force (``lb``, ``kg``: times standard gravity, as "a 500 lb load" means lbf). Their sum is the
  total riser force.
- **hand switch**: a column with unit ``[1]``, ``[-]`` or ``[bool]``, or named ``switch`` /
  ``hand_switch`` / ``hand switch``; values 0 or 1 (1 = slider descent seen by the jumper).
- A unit pint cannot read is an error; a readable unit of another dimension (e.g. an altitude
  in ``ft``) makes the column ignored, and it is listed in :attr:`RiserLoad.ignored`.

Missing values (empty cells or ``nan``): a run of at most ``max_nan_run`` consecutive missing
values in a force column (default 1, an isolated sample) is filled by linear interpolation in
time and reported in :attr:`RiserLoad.interpolated`; a longer run is an
:class:`~chute.errors.InputError` naming the column and the time it starts. A missing time or
switch value is always an error.
"""

from __future__ import annotations

import csv
import math
import os
import re
from dataclasses import field
from pathlib import Path

import numpy as np

from chute.core.constants import G0
from chute.core.records import frozen_record
from chute.errors import InputError
from chute.units import from_si

#: default limit of consecutive missing values that are interpolated
MAX_NAN_RUN = 1
SWITCH_NAMES = {"switch", "hand_switch", "hand switch", "handswitch", "hand-switch"}
SWITCH_UNITS = {"1", "-", "bool", ""}
_HEADER = re.compile(r"^\s*(?P<name>[^\[\]]*?)\s*\[(?P<unit>[^\[\]]*)\]\s*$")


@frozen_record
class RiserLoad:
    """One riser-load record, in SI.

    Attributes
    ----------
    t : ndarray  Sample times [s] as in the file (not shifted).
    force : ndarray  Total riser force, sum of the force columns [N].
    channels : tuple of str  Names of the force columns.
    channel_forces : ndarray  Force of each column, shape (n_channels, n) [N].
    switch : ndarray of bool or None  Hand-switch channel, when present.
    source : str  File name (or "<memory>").
    units : dict  Column name -> unit as written in the header.
    interpolated : tuple  ``(column, time [s])`` of every filled missing value.
    ignored : tuple of str  Columns of another dimension that were skipped.
    """

    t: np.ndarray
    force: np.ndarray
    channels: tuple[str, ...]
    channel_forces: np.ndarray
    switch: np.ndarray | None
    source: str = "<memory>"
    units: dict = field(default_factory=dict)
    interpolated: tuple = ()
    ignored: tuple[str, ...] = ()

    @property
    def sample_rate(self) -> float:
        """Median sample rate [Hz]."""
        return float(1.0 / np.median(np.diff(self.t)))

    @property
    def has_switch(self) -> bool:
        """Whether the record has a hand-switch channel."""
        return self.switch is not None


def _parse_header(cells: list[str], field_name: str) -> list[tuple[str, str]]:
    out = []
    for i, cell in enumerate(cells):
        m = _HEADER.match(cell)
        if not m:
            raise InputError(
                field_name,
                f"header column {i + 1} {cell.strip()!r} has no unit in brackets; expected e.g. "
                "'time [s]', 'LF [lbf]', 'switch [1]'",
            )
        out.append((m.group("name").strip(), m.group("unit").strip()))
    return out


def _classify(name: str, unit: str, field_name: str):
    """Return (kind, factor to SI) with kind in time/force/switch/other."""
    from chute.units import ureg

    if name.lower() in SWITCH_NAMES or unit.lower() in SWITCH_UNITS:
        return "switch", 1.0
    reg = ureg()
    try:
        q = reg.Quantity(1.0, reg.Unit(unit))
    except Exception:
        raise InputError(
            field_name,
            f"column {name!r}: unknown unit [{unit}]; accepted: a time ([s], [ms]), a force "
            "([N], [kN], [lbf], [kgf], or [lb]/[kg] as force), or [1] for a hand switch",
        ) from None
    if q.check("[time]"):
        return "time", float(q.to("s").magnitude)
    if q.check("[force]"):
        return "force", float(q.to("N").magnitude)
    if q.check("[mass]"):
        return "force", float(q.to("kg").magnitude) * G0
    return "other", 1.0


def _to_float(text: str, column: str, row: int, field_name: str) -> float:
    s = text.strip()
    if s == "" or s.lower() in ("nan", "na", "null"):
        return math.nan
    try:
        return float(s)
    except ValueError:
        raise InputError(
            field_name, f"row {row}, column {column!r}: {s!r} is not a number"
        ) from None


#: largest riser force accepted [N]: ~100 t, two orders above any manned opening shock
MAX_FORCE_N = 1.0e6


def _check_force_range(raw: np.ndarray, factor: float, column: tuple[str, str], field_name: str):
    """Refuse finite force values beyond any opening (a wrong unit or a corrupt file); returns
    the column in newtons. Missing values (empty, nan, inf) are left to :func:`_fill_nans`."""
    with np.errstate(over="ignore", invalid="ignore"):
        y = raw * factor
        big = np.isfinite(raw) & ~(np.abs(y) <= MAX_FORCE_N)
    if big.any():
        name, unit = column
        raise InputError(
            field_name,
            f"column {name!r} [{unit}]: a force of {raw[big][0]:.3g} {unit}; riser forces are at "
            f"most {MAX_FORCE_N:g} N: check the unit",
        )
    return y


def _fill_nans(
    t: np.ndarray, y: np.ndarray, column: str, max_run: int, field_name: str
) -> tuple[np.ndarray, list]:
    bad = ~np.isfinite(y)
    if not bad.any():
        return y, []
    if bad.all():
        raise InputError(field_name, f"column {column!r} has no values")
    edges = np.diff(np.concatenate([[0], bad.astype(np.int8), [0]]))
    starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    for a, b in zip(starts, stops, strict=True):
        if b - a > max_run:
            raise InputError(
                field_name,
                f"column {column!r} has {b - a} missing values in a row from t = {t[a]:.6g} s "
                f"(at most {max_run} consecutive missing values are interpolated)",
            )
    y = y.copy()
    y[bad] = np.interp(t[bad], t[~bad], y[~bad])
    return y, [(column, float(tt)) for tt in t[bad]]


def read_riser_csv(
    path: str | os.PathLike, *, max_nan_run: int = MAX_NAN_RUN, field: str = "file"
) -> RiserLoad:
    """Read a riser-load CSV (format in the module docstring).

    Parameters
    ----------
    path : path-like  The CSV file.
    max_nan_run : int  Longest run of missing force values that is interpolated [samples].
    field : str  Name of the input in error messages (e.g. the CLI argument).

    Raises
    ------
    InputError
        Unreadable file, header without units, unknown unit, no time or no force column,
        non-numeric cell, missing time, non-increasing time, a long run of missing values,
        switch values other than 0/1, fewer than 3 samples.
    """
    p = Path(path)
    label = f"{field} {p.name}" if field == "file" else field
    try:
        with open(p, newline="", encoding="utf-8-sig") as fh:
            rows = list(csv.reader(fh))
    except OSError as exc:
        raise InputError(label, f"cannot read {str(p)!r}: {exc.strerror}") from None
    except UnicodeDecodeError:
        raise InputError(label, "is not a text CSV file") from None
    rows = [r for r in rows if any(c.strip() for c in r)]
    if not rows:
        raise InputError(label, "is empty; expected a header row such as 'time [s],LF [lbf]'")
    header = _parse_header(rows[0], label)
    kinds = [_classify(n, u, label) for n, u in header]
    time_cols = [i for i, (k, _) in enumerate(kinds) if k == "time"]
    if len(time_cols) > 1:
        named = [i for i in time_cols if header[i][0].lower() in ("time", "t")]
        if len(named) != 1:
            raise InputError(label, "several time columns; name the time axis 'time'")
        time_cols = named
    if not time_cols:
        raise InputError(
            label, "no time column: expected a column with a time unit, e.g. 'time [s]'"
        )
    force_cols = [i for i, (k, _) in enumerate(kinds) if k == "force"]
    if not force_cols:
        raise InputError(label, "no force column: expected e.g. 'LF [lbf]' or 'total [N]'")
    switch_cols = [i for i, (k, _) in enumerate(kinds) if k == "switch"]
    if len(switch_cols) > 1:
        raise InputError(label, "more than one hand-switch column")
    width = len(header)
    data = np.empty((len(rows) - 1, width))
    for r, row in enumerate(rows[1:], start=2):
        if len(row) != width:
            raise InputError(label, f"row {r} has {len(row)} values, the header has {width}")
        for c in range(width):
            if kinds[c][0] != "other":
                data[r - 2, c] = _to_float(row[c], header[c][0], r, label)
    if data.shape[0] < 3:
        raise InputError(label, f"has {data.shape[0]} data rows; at least 3 are needed")
    it = time_cols[0]
    t = data[:, it] * kinds[it][1]
    if not np.isfinite(t).all():
        i = int(np.flatnonzero(~np.isfinite(t))[0])
        raise InputError(label, f"row {i + 2}: missing time value")
    dt = np.diff(t)
    if (dt <= 0).any():
        i = int(np.flatnonzero(dt <= 0)[0])
        raise InputError(
            label,
            f"time is not strictly increasing at row {i + 3} (t = {t[i + 1]:.6g} s after "
            f"{t[i]:.6g} s); sort the rows and remove duplicates",
        )
    interpolated: list = []
    forces = []
    for c in force_cols:
        y = _check_force_range(data[:, c], kinds[c][1], header[c], label)
        y, filled = _fill_nans(t, y, header[c][0], max_nan_run, label)
        forces.append(y)
        interpolated.extend(filled)
    switch = None
    if switch_cols:
        s = data[:, switch_cols[0]]
        name = header[switch_cols[0]][0]
        if not np.isfinite(s).all():
            i = int(np.flatnonzero(~np.isfinite(s))[0])
            raise InputError(label, f"column {name!r}: missing switch value at t = {t[i]:.6g} s")
        if not np.isin(s, (0.0, 1.0)).all():
            i = int(np.flatnonzero(~np.isin(s, (0.0, 1.0)))[0])
            raise InputError(
                label,
                f"column {name!r}: switch values must be 0 or 1, got {s[i]:g} at t = {t[i]:.6g} s",
            )
        switch = s.astype(bool)
    channel_forces = np.vstack(forces)
    return RiserLoad(
        t=t,
        force=channel_forces.sum(axis=0),
        channels=tuple(header[c][0] for c in force_cols),
        channel_forces=channel_forces,
        switch=switch,
        source=p.name,
        units={n: u for n, u in header},
        interpolated=tuple(interpolated),
        ignored=tuple(header[i][0] for i, (k, _) in enumerate(kinds) if k == "other"),
    )


def write_riser_csv(
    path: str | os.PathLike,
    t: np.ndarray,
    channels: dict[str, np.ndarray],
    *,
    units: str = "N",
    switch: np.ndarray | None = None,
    field: str = "output",
) -> Path:
    """Write a riser-load CSV atomically.

    Parameters
    ----------
    path : path-like  Output file.
    t : ndarray  Sample times [s].
    channels : dict  Column name -> force [N] (converted to ``units`` on writing).
    units : str  ``"N"`` or ``"lbf"``.
    switch : ndarray, optional  Hand-switch channel (0/1), written as ``switch [1]``.
    """
    from chute.io.atomic import atomic_open

    if units not in ("N", "lbf"):
        raise InputError("units", f"must be 'N' or 'lbf', got {units!r}")
    names = list(channels)
    force = [from_si(np.asarray(channels[n], float), "force", units) for n in names]
    cols = [np.asarray(t, float)] + force
    header = ["time [s]"] + [f"{n} [{units}]" for n in names]
    fmts = ["%.6f"] + ["%.3f"] * len(names)
    if switch is not None:
        cols.append(np.asarray(switch).astype(int))
        header.append("switch [1]")
        fmts.append("%d")
    table = np.column_stack(cols)
    with atomic_open(path, "w", field=field, newline="") as fh:
        fh.write(",".join(header) + "\n")
        np.savetxt(fh, table, fmt=fmts, delimiter=",")
    return Path(path)
