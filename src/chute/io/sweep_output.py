"""Chunked, atomic writers of sweep results: CSV or Parquet, chosen by the file extension.

A writer is a context manager: chunks (dicts of equal-length column arrays) are appended as
they come, to a temporary file beside the target, which replaces the target only when the block
ends without error (:func:`chute.core.atomic.atomic_path`). An interrupted sweep leaves no
partial output. Both formats are written with pyarrow's streaming writers: CSV floats in the
shortest repr that round-trips (so CSV and Parquet hold the same numbers), Parquet with one
row group per chunk.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator, Sequence
from pathlib import Path

import numpy as np

from chute.core.atomic import _umask, atomic_path
from chute.errors import InputError

FORMATS = {".csv": "csv", ".parquet": "parquet", ".pq": "parquet"}


def output_format(path: str | os.PathLike, field: str = "output") -> str:
    """``"csv"`` or ``"parquet"`` from the extension of ``path``."""
    ext = Path(path).suffix.lower()
    if ext not in FORMATS:
        raise InputError(field, f"unknown extension {ext or '(none)'!r}; use .csv or .parquet")
    return FORMATS[ext]


class _Writer:
    """Appends chunks to an open pyarrow writer (schema fixed by the first chunk's columns)."""

    def __init__(self, tmp: Path, fmt: str, columns: Sequence[str]) -> None:
        self._tmp = tmp
        self._fmt = fmt
        self._columns = tuple(columns)
        self._writer = None
        self.rows = 0

    def _table(self, chunk: dict[str, np.ndarray]):
        import pyarrow as pa

        missing = [c for c in self._columns if c not in chunk]
        if missing:
            raise ValueError(f"chunk lacks columns {missing}")
        arrays = [pa.array(np.asarray(chunk[c])) for c in self._columns]
        return pa.Table.from_arrays(arrays, names=list(self._columns))

    def write(self, chunk: dict[str, np.ndarray]) -> None:
        """Append one chunk (a dict of equal-length 1-D arrays)."""
        table = self._table(chunk)
        if self._writer is None:
            if self._fmt == "csv":
                import pyarrow.csv as pacsv

                options = pacsv.WriteOptions(quoting_style="none")
                self._writer = pacsv.CSVWriter(str(self._tmp), table.schema, write_options=options)
            else:
                import pyarrow.parquet as pq

                self._writer = pq.ParquetWriter(str(self._tmp), table.schema)
        self._writer.write_table(table)
        self.rows += table.num_rows

    def close(self) -> None:
        if self._writer is not None:
            self._writer.close()
            self._writer = None


@contextlib.contextmanager
def sweep_writer(
    path: str | os.PathLike, columns: Sequence[str], field: str = "output"
) -> Iterator[_Writer]:
    """Open a chunked writer on ``path`` (.csv or .parquet); the file appears only on success.

    Parameters
    ----------
    path : path-like  The output file; its extension picks the format.
    columns : sequence of str  Column names, in file order.
    field : str  Name used in error messages.
    """
    fmt = output_format(path, field)
    with atomic_path(path, field) as tmp:
        writer = _Writer(tmp, fmt, columns)
        try:
            yield writer
            if writer.rows == 0:  # an empty sweep still gets a header / schema
                writer.write({c: np.empty(0) for c in columns})
        finally:
            writer.close()


def read_sweep(path: str | os.PathLike):
    """Read a sweep file back as a pandas DataFrame (CSV or Parquet by extension)."""
    fmt = output_format(path, "path")
    if fmt == "csv":
        import pyarrow.csv as pacsv

        return pacsv.read_csv(str(path)).to_pandas()
    import pyarrow.parquet as pq

    return pq.read_table(str(path)).to_pandas()


def _owner_alive(folder: Path) -> int | None:
    """The pid of the live process that owns a parts folder, or None."""
    from chute.core.atomic import _alive

    try:
        pid = int((folder / "owner.pid").read_text().strip())
    except (OSError, ValueError):
        return None
    return pid if pid != os.getpid() and _alive(pid) else None


class ResumableWriter:
    """A sweep writer whose complete chunks survive an interruption (Ctrl-C, SIGTERM, SIGKILL,
    a crash), so that a later run of the same sweep (same ``key``) continues after the last one.

    Everything lives in a parts folder beside the target, ``.NAME.KEY.parts/``:

    - CSV: one partial file ``data.csv`` to which each chunk is appended, and a journal
      ``chunks`` with the byte length of the file after each complete chunk (written after the
      chunk is flushed to disk). A resumed run truncates the partial file to the last journaled
      length and appends from there; the finished file is renamed onto the target (no copy);
    - Parquet (a file that cannot be appended to once closed): each chunk is its own complete
      file ``000000007.parquet``; the target is assembled from them at the end, one row group
      per chunk as in an uninterrupted run.

    Attributes
    ----------
    done : int  Complete chunks found from an earlier run (they are not computed again).
    """

    def __init__(self, target: Path, fmt: str, columns: Sequence[str], key: str, field: str):
        self.target, self.fmt, self.columns, self.field = target, fmt, tuple(columns), field
        folder = target.parent if str(target.parent) else Path(".")
        self.parts = folder / f".{target.name}.{key}.parts"
        for other in folder.glob(f".{_glob(target.name)}.*.parts"):
            if other != self.parts and _owner_alive(other) is None:
                _rmtree(other)  # a stale partial of another sweep on the same target
        self.parts.mkdir(exist_ok=True)
        pid = _owner_alive(self.parts)
        if pid is not None:
            raise InputError(field, f"another chute process (pid {pid}) is writing this sweep")
        (self.parts / "owner.pid").write_text(str(os.getpid()))
        self.data = self.parts / "data.csv"
        self.journal = self.parts / "chunks"
        if fmt == "csv":
            self._offsets = self._read_journal()
            self.done = len(self._offsets)
            size = self._offsets[-1] if self._offsets else 0
            with open(self.data, "ab") as fh:  # drop a chunk that was not journaled
                fh.truncate(size)
        else:
            self.done = 0
            while self._chunk(self.done).exists():
                self.done += 1
        self.index = self.done

    def _read_journal(self) -> list[int]:
        try:
            text = self.journal.read_text()
        except FileNotFoundError:
            return []
        offsets = []
        for line in text.split("\n")[:-1]:  # only complete lines
            if not line.isdigit():
                break
            offsets.append(int(line))
        return offsets

    def _chunk(self, i: int) -> Path:
        return self.parts / f"{i:09d}.parquet"

    def previous_status(self) -> np.ndarray:
        """The status column of the chunks of the earlier run."""
        if self.done == 0:
            return np.empty(0, dtype=np.int64)
        if self.fmt == "csv":
            import pyarrow as pa
            import pyarrow.csv as pacsv

            with open(self.data, "rb") as fh:
                blob = fh.read(self._offsets[-1])
            opts = pacsv.ConvertOptions(include_columns=["status"])
            t = pacsv.read_csv(pa.BufferReader(blob), convert_options=opts)
            return t.column("status").to_numpy().astype(np.int64)
        import pyarrow.parquet as pq

        cols = [
            pq.read_table(str(self._chunk(i)), columns=["status"]).column("status").to_numpy()
            for i in range(self.done)
        ]
        return np.concatenate(cols).astype(np.int64)

    def write(self, chunk: dict[str, np.ndarray]) -> None:
        """Write the next chunk durably (appended and journaled, or as its own file)."""
        if self.fmt == "csv":
            self._append_csv(chunk)
        else:
            with atomic_path(self._chunk(self.index), self.field) as tmp:
                w = _Writer(tmp, self.fmt, self.columns)
                try:
                    w.write(chunk)
                finally:
                    w.close()
        self.index += 1

    def _append_csv(self, chunk: dict[str, np.ndarray]) -> None:
        import pyarrow as pa
        import pyarrow.csv as pacsv

        table = _Writer(self.data, "csv", self.columns)._table(chunk)
        sink = pa.BufferOutputStream()
        options = pacsv.WriteOptions(quoting_style="none", include_header=self.index == 0)
        with pacsv.CSVWriter(sink, table.schema, write_options=options) as w:
            w.write_table(table)
        with open(self.data, "ab") as fh:
            fh.write(sink.getvalue().to_pybytes())
            fh.flush()
            os.fsync(fh.fileno())
            size = fh.tell()
        with open(self.journal, "a") as fh:
            fh.write(f"{size}\n")
            fh.flush()
            os.fsync(fh.fileno())

    def assemble(self) -> None:
        """Put the complete file at the target (atomically) and remove the parts folder."""
        if self.fmt == "csv":
            os.chmod(self.data, 0o666 & ~_umask())
            os.replace(self.data, self.target)
        else:
            import pyarrow.parquet as pq

            with atomic_path(self.target, self.field) as tmp:
                writer = None
                try:
                    for i in range(self.index):
                        table = pq.read_table(str(self._chunk(i)))
                        if writer is None:
                            writer = pq.ParquetWriter(str(tmp), table.schema)
                        writer.write_table(table)
                finally:
                    if writer is not None:
                        writer.close()
        _rmtree(self.parts)

    def release(self) -> None:
        """Give up ownership (the parts stay for a later ``--resume``)."""
        with contextlib.suppress(OSError):
            (self.parts / "owner.pid").unlink()


def remove_resume_parts(path: str | os.PathLike) -> list[Path]:
    """Remove the ``--resume`` parts folders of dead runs beside ``path`` (a run without
    ``--resume`` on the same target gives them up); returns what was removed."""
    target = Path(path)
    folder = target.parent if str(target.parent) else Path(".")
    removed = []
    for other in folder.glob(f".{_glob(target.name)}.*.parts"):
        if _owner_alive(other) is None:
            _rmtree(other)
            removed.append(other)
    return removed


def _glob(name: str) -> str:
    import glob

    return glob.escape(name)


def _rmtree(folder: Path) -> None:
    import shutil

    shutil.rmtree(folder, ignore_errors=True)


@contextlib.contextmanager
def resumable_sweep_writer(
    path: str | os.PathLike, columns: Sequence[str], key: str, field: str = "output"
) -> Iterator[ResumableWriter]:
    """A :class:`ResumableWriter` on ``path``; the target is assembled when the block succeeds.

    Parameters
    ----------
    path : path-like  The output file (.csv or .parquet).
    columns : sequence of str  Column names, in file order.
    key : str  Identifies the sweep (spec, chunk size, format): only its own parts are resumed.
    field : str  Name used in error messages.
    """
    fmt = output_format(path, field)
    writer = ResumableWriter(Path(path), fmt, columns, key, field)
    try:
        yield writer
        if writer.index == 0:
            writer.write({c: np.empty(0) for c in columns})
        writer.assemble()
    finally:
        writer.release()
