"""The per-jump table of ``chute flysight DIR --output FILE.csv|.parquet``, resumable.

One row a jump: ``file``, ``error``, every scalar of the jump's JSON object, and the columns
that let a later run resume (:data:`META_COLUMNS`): the file's size and mtime (the resume key,
with the SENSOR.CSV's), the content hash (duplicates), the options' hash (rows of a run with
other options are not reused) and the whole JSON object (``json``), so that a resumed run prints
the same JSON as an uninterrupted one.

While the folder is analysed each finished row is appended to a journal in a parts folder beside
the target, ``.NAME.parts/rows.jsonl`` (one JSON line a jump, flushed and fsynced before the
next): a run killed at any moment (SIGKILL included) loses at most the jump in progress. At the
end the table is written to a temporary file renamed onto the target
(:func:`chute.core.atomic.atomic_path`) and the parts folder is removed. ``resume`` reuses the rows
of the journal and of an existing target.
"""

from __future__ import annotations

import contextlib
import json
import os
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

from chute.core.atomic import atomic_path
from chute.errors import InputError
from chute.io.atomic import check_output
from chute.io.sweep_output import FORMATS, _owner_alive, _rmtree, output_format

#: Columns added to the JSON's scalars, in file order after them.
META_COLUMNS = (
    "file_size_bytes",
    "file_mtime_ns",
    "sensor_file",
    "content_sha256",
    "duplicates",
    "resume_keys",
    "options_key",
    "json",
)


def check_target(path: str | os.PathLike, field: str = "output") -> Path:
    """Refuse an unusable ``--output`` before any work (extension, folder, writability)."""
    target = check_output(path, field, tuple(FORMATS))
    output_format(target, field)
    return target


def _parts(target: Path) -> Path:
    folder = target.parent if str(target.parent) else Path(".")
    return folder / f".{target.name}.parts"


def read_rows(path: str | os.PathLike) -> list[dict[str, Any]]:
    """The rows of a per-jump table (CSV or Parquet), as dicts (missing values None)."""
    import pandas as pd

    fmt = output_format(path, "path")
    if fmt == "csv":
        frame = pd.read_csv(path, dtype={c: str for c in ("json", "resume_keys")})
    else:
        frame = pd.read_parquet(path)
    frame = frame.astype(object).where(frame.notna(), None)
    return frame.to_dict("records")


class JumpRows:
    """The journal of a folder run's rows (module doc), owned by one live process.

    Parameters
    ----------
    target : path  The output table (.csv or .parquet).
    options_key : str  Hash of the options that fix a jump's result.
    resume : bool  Reuse the rows of an earlier run (journal and target) with the same options.
    field : str  Name used in error messages.

    Attributes
    ----------
    done : dict  Resume key -> row, from the earlier run.
    ignored : int  Rows of the earlier run not reused (other options).
    """

    def __init__(self, target: Path, options_key: str, resume: bool, field: str = "output"):
        self.target, self.fmt, self.field = target, output_format(target, field), field
        self.options_key = options_key
        self.parts = _parts(target)
        pid = _owner_alive(self.parts)
        if pid is not None:
            raise InputError(field, f"another chute process (pid {pid}) is writing {target}")
        self.done: dict[str, dict] = {}
        self.ignored = 0
        self.journal = self.parts / "rows.jsonl"
        if resume:
            if target.is_file():
                try:
                    earlier = read_rows(target)
                except Exception as exc:  # noqa: BLE001 - any unreadable table is an input error
                    raise InputError(
                        field, f"cannot read {str(target)!r} to resume from it: {exc}"
                    ) from None
                self._take(earlier)
            self._take(self._read_journal())
        else:
            _rmtree(self.parts)
        self.parts.mkdir(exist_ok=True)
        (self.parts / "owner.pid").write_text(str(os.getpid()))
        self._fh = open(self.journal, "ab")  # noqa: SIM115 - closed in release()

    def _read_journal(self) -> list[dict]:
        try:
            blob = self.journal.read_bytes()
        except FileNotFoundError:
            return []
        rows, good = [], 0
        for line in blob.split(b"\n")[:-1]:  # only complete lines
            try:
                rows.append(json.loads(line))
            except ValueError:
                break
            good += len(line) + 1
        with open(self.journal, "ab") as fh:  # drop a line cut by a kill
            fh.truncate(good)
        return rows

    def _take(self, rows: Sequence[dict]) -> None:
        for row in rows:
            if row.get("options_key") != self.options_key or not row.get("resume_keys"):
                self.ignored += 1
                continue
            for key in json.loads(row["resume_keys"]):
                self.done[key] = row

    def add(self, row: dict) -> None:
        """Journal one finished row durably."""
        self._fh.write(json.dumps(row, allow_nan=True).encode() + b"\n")
        self._fh.flush()
        os.fsync(self._fh.fileno())

    def finish(self, rows: Sequence[dict]) -> None:
        """Write the table of ``rows`` (in order) onto the target atomically; drop the parts."""
        import pandas as pd

        columns: dict[str, None] = {"file": None, "error": None}
        for row in rows:
            columns.update(dict.fromkeys(k for k in row if k not in META_COLUMNS))
        columns.update(dict.fromkeys(META_COLUMNS))
        frame = pd.DataFrame(list(rows), columns=list(columns))
        with atomic_path(self.target, self.field) as tmp:
            if self.fmt == "csv":
                frame.to_csv(tmp, index=False)
            else:
                frame.to_parquet(tmp, index=False)
        self.release()
        _rmtree(self.parts)

    def release(self) -> None:
        """Close the journal and give up ownership (the parts stay for a later resume)."""
        if not self._fh.closed:
            self._fh.close()
        with contextlib.suppress(OSError):
            (self.parts / "owner.pid").unlink()


@contextlib.contextmanager
def jump_rows(
    path: str | os.PathLike, options_key: str, resume: bool, field: str = "output"
) -> Iterator[JumpRows]:
    """A :class:`JumpRows` on ``path``, released (parts kept) if the block fails."""
    rows = JumpRows(Path(path), options_key, resume, field)
    try:
        yield rows
    finally:
        rows.release()
