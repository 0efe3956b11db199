"""Where the files that an input names are read from: a file source.

Some inputs name a file: a dispersion's ``empirical(FILE, COLUMN)`` and ``flysight(JUMPS.json)``
distributions, and its ``config=FILE.toml``. The functions that read them take a ``files``
keyword, a :class:`FileSource`, instead of opening the path themselves:

- :class:`LocalFiles` (the default, ``files=None``) reads the file system, as the CLI and a
  notebook expect;
- :class:`Uploads` gives only the files sent with a web request, by name, and refuses any other
  name: ``chute serve`` passes ``files=Uploads(request_files)`` so that a request never reads the
  server's disk.

A source raises :class:`chute.errors.InputError` with the input's name as ``field`` for a file it
will not or cannot give, so that the error names the input that named the file.
"""

from __future__ import annotations

import types
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

from chute.errors import InputError

#: what :class:`Uploads` says of a file it does not hold (``chute serve``'s refusal)
NO_FILES_NAMED = (
    "this server reads no files named in a request: send the file with the form (POST "
    "multipart/form-data, the uploaded file's name in empirical(NAME, COLUMN) or "
    "flysight(NAME)), or use the CLI"
)


@runtime_checkable
class FileSource(Protocol):
    """Gives the bytes of a file an input names.

    ``read(name, field)``: the bytes of the file ``name``; raises
    :class:`~chute.errors.InputError` ``(field, ...)`` when it will not or cannot give it
    (``field``: the input that named the file, e.g. ``"weight"`` or ``"config"``).
    """

    def read(self, name: str, field: str) -> bytes: ...


@dataclass(frozen=True)
class LocalFiles:
    """The file system: ``read(name, field)`` is the bytes of the file at path ``name``
    (relative paths from the working directory). The default file source."""

    def read(self, name: str, field: str) -> bytes:
        try:
            return Path(name).read_bytes()
        except FileNotFoundError:
            raise InputError(field, f"file {name!r} not found") from None
        except IsADirectoryError:
            raise InputError(field, f"{name!r} is a directory") from None
        except OSError as exc:
            text = " ".join(str(exc.strerror or exc).split())[:120]
            raise InputError(field, f"cannot read {name!r}: {text}") from None

    def to_dict(self) -> dict[str, Any]:
        return {"source": "local"}


@dataclass(frozen=True)
class Uploads:
    """The files of one request, by name (the uploaded file's name, no directory): ``read``
    gives only those; any other name (a path on the server included) is refused with
    :data:`NO_FILES_NAMED`.

    Attributes
    ----------
    files : mapping of str to bytes  File name -> content (held read-only).
    """

    files: Mapping[str, bytes] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "files", types.MappingProxyType(dict(self.files)))

    def read(self, name: str, field: str) -> bytes:
        if name in self.files:
            return self.files[name]
        raise InputError(field, NO_FILES_NAMED)

    def to_dict(self) -> dict[str, Any]:
        """``{"source": "uploads", "files": {name: size in bytes}}`` (not the contents)."""
        return {"source": "uploads", "files": {k: len(v) for k, v in self.files.items()}}


def file_source(files: FileSource | None) -> FileSource:
    """``files``, or :class:`LocalFiles` for None."""
    return LocalFiles() if files is None else files
