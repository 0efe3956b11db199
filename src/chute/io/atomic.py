"""Atomic file writes: write to a temporary file beside the target, then rename.

Temporary files are named ``.NAME.PID.XXXX.part``; a run removes those of dead processes (a
SIGKILLed run) beside its target before it writes. A reader never sees a half-written file, and
an existing file is replaced only when the new one is complete; on error the temporary file is
removed and the old file is untouched. :func:`atomic_path` and the clean-up live in
:mod:`chute.core.atomic` (the core writes figures through them) and are imported here too.
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path

from chute.core.atomic import atomic_path
from chute.errors import InputError

#: file extensions matplotlib can write (checked before any work: no plot is lost at the end)
PLOT_EXTENSIONS = (
    ".png",
    ".pdf",
    ".svg",
    ".svgz",
    ".eps",
    ".ps",
    ".jpg",
    ".jpeg",
    ".tif",
    ".tiff",
    ".webp",
    ".pgf",
)


def check_output(path, field: str, extensions: tuple[str, ...] | None = None) -> Path:
    """Check an output path before any work is done; returns it as a Path.

    Refuses (InputError naming ``field``) an empty path, a directory, a folder that does not
    exist or cannot be written, an existing file that cannot be replaced, and (with
    ``extensions``) an unknown extension.
    """
    text = os.fspath(path) if path is not None else ""
    if not str(text).strip():
        raise InputError(field, "needs a file name, got an empty string")
    target = Path(text)
    if target.is_dir() or str(text).endswith(os.sep):
        raise InputError(field, f"{text!r} is a directory; give a file name")
    if extensions is not None and target.suffix.lower() not in extensions:
        raise InputError(
            field,
            f"unknown extension {target.suffix or '(none)'!r} of {text!r}; use one of "
            f"{', '.join(extensions)}",
        )
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        raise InputError(field, f"folder {str(folder)!r} does not exist")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise InputError(field, f"cannot write in folder {str(folder)!r}")
    if target.exists() and not target.is_file():
        raise InputError(field, f"{text!r} exists and is not a regular file")
    return target


@contextlib.contextmanager
def atomic_open(path: str | os.PathLike, mode: str = "w", field: str = "output", **kw):
    """Open a temporary file for writing; it replaces ``path`` only when the block succeeds."""
    with atomic_path(path, field) as tmp, open(tmp, mode, **kw) as fh:
        yield fh
