"""Atomic file writes: write to a temporary file beside the target, then rename (the core of
:mod:`chute.io.atomic`, here so that the core's own writer, :meth:`chute.core.results.Result.save`,
shares it).

Temporary files are named ``.NAME.PID.XXXX.part``; a run removes those of dead processes (a
SIGKILLed run) beside its target before it writes. A reader never sees a half-written file, and
an existing file is replaced only when the new one is complete; on error the temporary file is
removed and the old file is untouched.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

from chute.errors import InputError


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, ValueError):
        return True
    return True


def remove_stale_parts(target: Path) -> list[Path]:
    """Remove the ``.NAME.PID.*.part`` files beside ``target`` left by dead processes (e.g. a
    SIGKILLed run); returns what was removed. Files of live processes are kept."""
    folder = target.parent if str(target.parent) else Path(".")
    removed = []
    prefix = f".{target.name}."
    try:
        entries = list(folder.glob(f".{glob_escape(target.name)}.*.part"))
    except OSError:
        return removed
    for entry in entries:
        pid_text = entry.name[len(prefix) :].split(".", 1)[0]
        if pid_text.isdigit() and int(pid_text) != os.getpid() and not _alive(int(pid_text)):
            with contextlib.suppress(OSError):
                entry.unlink()
                removed.append(entry)
    return removed


def glob_escape(name: str) -> str:
    """``name`` with the glob metacharacters escaped."""
    import glob

    return glob.escape(name)


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike, field: str = "output") -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it onto ``path`` if the block succeeds.

    Parameters
    ----------
    path : path-like  The final file.
    field : str  Name used in the error message when the folder cannot be written.
    """
    target = Path(path)
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        raise InputError(field, f"folder {str(folder)!r} does not exist")
    if target.is_dir():
        raise InputError(field, f"{str(target)!r} is a directory; give a file name")
    remove_stale_parts(target)
    try:
        fd, tmp = tempfile.mkstemp(
            prefix=f".{target.name}.{os.getpid()}.", suffix=".part", dir=folder
        )
    except OSError as exc:
        raise InputError(field, f"cannot write in {str(folder)!r}: {exc.strerror}") from None
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        os.chmod(tmp_path, 0o666 & ~_umask())  # mkstemp makes 0600; give the usual mode
        os.replace(tmp_path, target)
    finally:
        if tmp_path.exists():
            tmp_path.unlink()
