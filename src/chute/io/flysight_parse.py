"""Line-level parsing of FlySight CSV files: timestamps, header, rows, with skipped-row reports.

What :func:`chute.io.flysight.read_track` and :func:`~chute.io.flysight.read_sensor` share: reading
the file's lines (refusing folders and binary files), detecting FlySight 1 or 2, splitting a
FlySight 2 header into its sensors' columns, and parsing data rows into arrays while recording
every row skipped and why (:class:`~chute.io.flysight_records.SkippedRow`).
"""

from __future__ import annotations

import calendar
import io
import math
import re
from collections.abc import Callable
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from chute.errors import InputError
from chute.io.flysight_records import SkippedRow

#: Columns a track must have to be used by chute (others are optional and read as NaN if absent).
TRACK_REQUIRED = ("time", "hMSL", "velN", "velE", "velD")
TRACK_OPTIONAL = ("lat", "lon", "hAcc", "vAcc", "sAcc", "numSV")
IMU_REQUIRED = ("time", "ax", "ay", "az")
TIME_REQUIRED = ("time", "tow", "week")

_ISO_UTC = re.compile(r"^(\d{4})-(\d{2})-(\d{2})T(\d{2}):(\d{2}):(\d{2})(?:\.(\d{1,9}))?Z$")


def parse_utc(text: str) -> float:
    """Parse a FlySight UTC timestamp ``YYYY-MM-DDThh:mm:ss[.fff]Z`` to POSIX seconds [s].

    Raises
    ------
    ValueError  For anything else, e.g. the malformed ``2024-09-17T18:56:41.-002Z``.
    """
    m = _ISO_UTC.match(text.strip())
    if not m:
        raise ValueError(f"malformed timestamp {text.strip()!r}")
    y, mo, d, hh, mm, ss, frac = m.groups()
    ymdhms = tuple(int(x) for x in (y, mo, d, hh, mm, ss))
    if not (
        1 <= ymdhms[1] <= 12
        and 1 <= ymdhms[2] <= 31
        and ymdhms[3] < 24
        and ymdhms[4] < 60
        and ymdhms[5] <= 60
    ):
        raise ValueError(f"malformed timestamp {text.strip()!r}")
    whole = calendar.timegm(ymdhms + (0, 0, 0))
    return float(whole) + (int(frac) / 10 ** len(frac) if frac else 0.0)


def utc_iso(t_posix: float) -> str:
    """ISO 8601 UTC string with milliseconds, e.g. ``2024-09-17T19:26:01.600Z``."""
    dt = datetime.fromtimestamp(round(t_posix, 3), tz=UTC)
    return dt.strftime("%Y-%m-%dT%H:%M:%S.") + f"{dt.microsecond // 1000:03d}Z"


#: largest FlySight log read [bytes] (env CHUTE_MAX_LOG_MB): a FlySight 2 SENSOR.CSV of a whole
#: jump is ~5-30 MB, a TRACK.CSV ~1-5 MB; a larger file is not one jump's log
MAX_LOG_BYTES = 128 * 2**20


def max_log_bytes() -> int:
    """The size cap of a FlySight log [bytes]: :data:`MAX_LOG_BYTES` or CHUTE_MAX_LOG_MB."""
    import os

    text = os.environ.get("CHUTE_MAX_LOG_MB")
    try:
        return int(float(text) * 2**20) if text else MAX_LOG_BYTES
    except ValueError:
        return MAX_LOG_BYTES


def read_lines(path: str | Path, field_name: str) -> list[str]:
    """The text lines of a FlySight log; refuses folders, devices and FIFOs, binary files and
    files over :func:`max_log_bytes` (with the size and the cap in the message)."""
    p = Path(path)
    if p.is_dir():
        raise InputError(field_name, f"{str(p)!r} is a folder; expected a FlySight CSV file")
    try:
        st = p.stat()
    except OSError as exc:
        raise InputError(field_name, f"cannot read {str(p)!r}: {exc.strerror}") from None
    import stat

    if not stat.S_ISREG(st.st_mode):
        raise InputError(field_name, f"{str(p)!r} is not a regular file")
    cap = max_log_bytes()
    if st.st_size > cap:
        raise InputError(
            field_name,
            f"{str(p)!r} is {st.st_size / 2**20:.3g} MB, more than the {cap / 2**20:.3g} MB a "
            "FlySight log of one jump takes (cut it around the jump, or raise CHUTE_MAX_LOG_MB)",
        )
    try:
        with open(p, "rb") as fh:
            raw = fh.read(cap + 1)
    except OSError as exc:
        raise InputError(field_name, f"cannot read {str(p)!r}: {exc.strerror}") from None
    if b"\x00" in raw[:4096]:
        raise InputError(field_name, f"{str(p)!r} is a binary file, not a FlySight CSV log")
    return raw.decode("utf-8", errors="replace").splitlines()


def _skip(line_no: int, reason: str, text: str) -> SkippedRow:
    return SkippedRow(line_no, reason, text[:120])


def _number(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise ValueError(text)
    return value


def _parse_rows(rows, columns, required, optional, time_parser):
    """Parse ``(line_no, fields, text)`` rows; returns (dict of arrays, n_rows, skipped).

    A row is kept when it has the header's field count, a readable time that increases, and
    finite numbers in every required column; an unreadable optional value becomes NaN.
    """
    index = {name: i for i, name in enumerate(columns)}
    wanted = [c for c in required if c != "time"] + [c for c in optional if c in index]
    out = {c: [] for c in ("time", *wanted)}
    skipped: list[SkippedRow] = []
    last_t = -math.inf
    n = 0
    i_time = index["time"]
    for line_no, fields, text in rows:
        n += 1
        if len(fields) != len(columns):
            skipped.append(_skip(line_no, f"{len(fields)} fields, expected {len(columns)}", text))
            continue
        try:
            t = time_parser(fields[i_time])
        except ValueError:
            skipped.append(_skip(line_no, f"malformed timestamp {fields[i_time]!r}", text))
            continue
        values = []
        bad = None
        for c in wanted:
            try:
                values.append(_number(fields[index[c]]))
            except ValueError:
                if c in required:
                    bad = c
                    break
                values.append(math.nan)
        if bad is not None:
            skipped.append(_skip(line_no, f"bad number {fields[index[bad]]!r} in {bad}", text))
            continue
        if t <= last_t:
            skipped.append(_skip(line_no, "time does not increase", text))
            continue
        last_t = t
        out["time"].append(t)
        for c, v in zip(wanted, values, strict=True):
            out[c].append(v)
    arrays = {c: np.asarray(v, dtype=float) for c, v in out.items()}
    return arrays, n, skipped


def data_lines(
    lines: list[str], start: int, tag: str | None, strict: bool = False
) -> list[tuple[int, str]]:
    """The ``(line number, stripped text)`` of the data lines from ``start``.

    For a FlySight 2 file, those whose first field, less its first character, is ``tag``
    (``$IMU,...`` for ``"IMU"``), or with ``strict`` those that start ``$tag,``; for a FlySight 1
    file (``tag=None``) every non-empty line.
    """
    texts = enumerate((s.strip() for s in lines[start:]), start + 1)
    if tag is None:
        return [(i, s) for i, s in texts if s]
    head, n = tag + ",", len(tag) + 1
    if strict:
        return [(i, s) for i, s in texts if s.startswith("$" + head)]
    return [(i, s) for i, s in texts if s[1 : n + 1] == head or s[1:] == tag]


def parse_data(
    lines: list[str],
    start: int,
    tag: str | None,
    columns: list[str],
    required: tuple[str, ...],
    optional: tuple[str, ...],
    time_parser: Callable[[str], float],
    strict: bool = False,
) -> tuple[dict[str, np.ndarray], int, list[SkippedRow]]:
    """Parse the data lines of :func:`data_lines`; returns (dict of arrays, n_rows, skipped).

    Clean files (every row with the header's field count, readable times that increase, finite
    required numbers) are parsed column by column; any other file row by row by
    :func:`_parse_rows`, with each skipped row reported. Both give the same arrays.
    """
    body = lines[start:]
    if tag is None:
        texts = [s for s in body if s]
    else:
        head = f"${tag},"
        texts = [s for s in body if s.startswith(head)]
        if "\n".join(body).count(tag) != len(texts):  # another line may carry the tag
            texts = []
    fast = _parse_clean(texts, columns, required, optional, time_parser, tag is not None)
    if fast is not None:
        return fast
    rows = [
        (i, s.rstrip(",").split(",")[1:] if tag is not None else s.split(","), s)
        for i, s in data_lines(lines, start, tag, strict)
    ]
    return _parse_rows(rows, columns, required, optional, time_parser)


def _parse_clean(texts, columns, required, optional, time_parser, tagged):
    """:func:`parse_data` on whole arrays, or None where a row needs the row-by-row parse."""
    if not texts or time_parser not in (_number, parse_utc):
        return None
    joined = "\n".join(texts)
    if tagged and (",\n" in joined or joined.endswith(",")):
        joined = "\n".join(s.rstrip(",") for s in texts)
    n_fields = len(columns) + (1 if tagged else 0)
    # every row has the header's field count: commas counted between the line ends
    text = np.frombuffer(joined.encode(), np.uint8)
    commas = np.cumsum(text == ord(","))
    ends = np.flatnonzero(text == ord("\n"))
    per_row = np.diff(np.concatenate(([0], commas[ends], commas[-1:])))
    if per_row.size != len(texts) or (per_row != n_fields - 1).any():
        return None
    skip = 1 if tagged else 0
    index = {name: i + skip for i, name in enumerate(columns)}
    wanted = [c for c in required if c != "time"] + [c for c in optional if c in index]
    numeric = ([] if time_parser is parse_utc else ["time"]) + wanted
    try:
        table = np.loadtxt(
            io.StringIO(joined),
            delimiter=",",
            usecols=[index[c] for c in numeric],
            comments=None,
            ndmin=2,
            dtype=float,
        )
        if time_parser is parse_utc:
            i_time = index["time"]
            t = _utc_array(np.array([s.split(",", i_time + 1)[i_time] for s in texts]))
        else:
            t = table[:, 0].copy()
    except ValueError:
        return None
    if t is None or not np.isfinite(t).all() or not (np.diff(t) > 0).all():
        return None
    out = {"time": t}
    for k, c in enumerate(numeric):
        if c == "time":
            continue
        out[c] = np.ascontiguousarray(table[:, k])
        finite = np.isfinite(out[c])
        if not finite.all():
            if c in required:
                return None
            out[c][~finite] = np.nan
    return out, len(texts), []


def _utc_array(col: np.ndarray) -> np.ndarray | None:
    """:func:`parse_utc` of an array of timestamps of one length with ASCII digits [s], or None
    where any differs (those are left to :func:`parse_utc`, which reports them one by one)."""
    n_char = col.dtype.itemsize // 4
    if n_char < 20 or n_char == 21 or n_char > 30 or (np.char.str_len(col) != n_char).any():
        return None
    code = np.ascontiguousarray(col).view(np.uint32).reshape(-1, n_char).astype(np.int64)
    marks = {4: "-", 7: "-", 10: "T", 13: ":", 16: ":", n_char - 1: "Z"}
    if n_char > 20:
        marks[19] = "."
    for k, ch in marks.items():
        if (code[:, k] != ord(ch)).any():
            return None
    digits = [k for k in range(n_char) if k not in marks]
    d = code[:, digits] - ord("0")
    if ((d < 0) | (d > 9)).any():
        return None

    def number(first: int, n: int) -> np.ndarray:
        value = np.zeros(len(d), np.int64)
        for k in range(first, first + n):
            value = value * 10 + d[:, k]
        return value

    y, mo, day, hh, mm, ss = (number(2 * k + 2 if k else 0, 2 if k else 4) for k in range(6))
    if not (
        (y >= 1).all()
        and ((mo >= 1) & (mo <= 12)).all()
        and ((day >= 1) & (day <= 31)).all()
        and (hh < 24).all()
        and (mm < 60).all()
        and (ss <= 60).all()
    ):
        return None
    # calendar.timegm: the days to the first of the month, then the day of the month added on
    first = (((y - 1970) * 12 + mo - 1).astype("datetime64[M]")).astype("datetime64[D]")
    days = first.astype(np.int64) + day - 1
    whole = (days * 86400 + hh * 3600 + mm * 60 + ss).astype(float)
    n_frac = n_char - 21
    if n_frac <= 0:
        return whole
    return whole + number(14, n_frac) / float(10**n_frac)


def _check_columns(columns, required, what: str, field_name: str) -> None:
    missing = [c for c in required if c not in columns]
    if missing:
        raise InputError(
            field_name,
            f"{what} lacks column(s) {', '.join(missing)}; it needs {', '.join(required)}",
        )


def _fs2_header(lines: list[str], field_name: str, path: str):
    """Split a FlySight 2 file: returns ({sensor: columns}, firmware, index of first data line)."""
    columns: dict[str, list[str]] = {}
    firmware = ""
    for i, line in enumerate(lines):
        parts = line.strip().rstrip(",").split(",")
        if parts[0] == "$DATA":
            return columns, firmware, i + 1
        if parts[0].lstrip("\ufeff") == "$FLYS" and (len(parts) < 2 or parts[1].strip() != "1"):
            version = parts[1].strip() if len(parts) > 1 else ""
            raise InputError(
                field_name,
                f"{path!r}: unknown FlySight 2 format version {version!r} in '$FLYS' "
                "(chute reads version 1)",
            )
        if parts[0] == "$COL" and len(parts) > 2:
            columns[parts[1]] = [p.strip() for p in parts[2:]]
        elif parts[0] == "$VAR" and len(parts) > 2 and parts[1] == "FIRMWARE_VER":
            firmware = parts[2]
    raise InputError(field_name, f"{path!r}: FlySight 2 header has no $DATA line")


def _detect_format(lines: list[str]) -> str | None:
    first = lines[0].strip().lstrip("\ufeff") if lines else ""
    if first.startswith("$FLYS"):
        return "FlySight 2"
    names = [c.strip() for c in first.split(",")]
    units = lines[1].strip() if len(lines) > 1 else ""
    if names and names[0] == "time" and ("velD" in names or units.startswith(",(")):
        return "FlySight 1"
    return None
