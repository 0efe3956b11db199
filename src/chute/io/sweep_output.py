"""Chunked, atomic writers of sweep results: CSV or Parquet, chosen by the file extension.

A writer is a context manager: chunks (dicts of equal-length column arrays) are appended as
they come, to a temporary file beside the target, which replaces the target only when the block
ends without error (:func:`chute.io.atomic.atomic_path`). An interrupted sweep leaves no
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

from chute.errors import InputError
from chute.io.atomic import atomic_path

FORMATS = {".csv": "csv", ".parquet": "parquet", ".pq": "parquet"}


def output_format(path: str | os.PathLike, field: str = "--output") -> str:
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
    path: str | os.PathLike, columns: Sequence[str], field: str = "--output"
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
