"""Writing output files atomically: a reader sees the old file or the new one, never half.

Every output (the plan JSON, a generated day, a Gantt chart, the PDDL files) is
written to a temporary file in the target's own directory (so the rename stays
on one file system), flushed to disk, given the permissions a plain
``open(path, "w")`` would give (``0o666`` minus the umask; ``mkstemp`` alone
leaves ``0o600``) and renamed over the target.  On any failure the temporary
file is removed and the target is left as it was.  Text is encoded as given:
no newline translation.
"""

from __future__ import annotations

import os
from collections.abc import Mapping

__all__ = ["MissingDirectoryError", "write_all_atomic", "write_atomic"]

PathLike = str | os.PathLike[str]


class MissingDirectoryError(FileNotFoundError):
    """The directory a file is to be written into does not exist."""


def write_atomic(path: PathLike, data: str | bytes, *, encoding: str = "utf-8") -> None:
    """Write ``data`` (text, encoded with ``encoding``, or bytes) to ``path`` atomically.

    Raises :class:`MissingDirectoryError` (naming the directory) when the
    directory does not exist; it is never created here.
    """
    write_all_atomic({path: data}, encoding=encoding)


def write_all_atomic(files: Mapping[PathLike, str | bytes], *, encoding: str = "utf-8") -> None:
    """Write several files, renaming them into place only once every one is complete.

    If any file cannot be written, none of them is touched.  (The renames
    themselves follow one another: a crash between two leaves the first new.)
    """
    staged: list[tuple[str, str]] = []
    try:
        for path, data in files.items():
            target = os.fspath(path)
            raw = data.encode(encoding) if isinstance(data, str) else data
            staged.append((_stage(target, raw), target))
        while staged:
            tmp, target = staged[0]
            os.replace(tmp, target)
            staged.pop(0)
            _sync_directory(target)
    finally:
        for tmp, _ in staged:
            _remove(tmp)


def _stage(target: str, data: bytes) -> str:
    """``data`` in a fresh, synced temporary file beside ``target``; returns its path."""
    folder = os.path.dirname(target) or "."
    if not os.path.isdir(folder):
        raise MissingDirectoryError(f"{target}: directory {folder} does not exist; create it first")
    import tempfile  # here: every command imports this module, --help included

    name = os.path.basename(target)
    handle, tmp = tempfile.mkstemp(dir=folder, prefix=f".{name}.", suffix=".tmp")
    try:
        with os.fdopen(handle, "wb") as out:
            out.write(data)
            out.flush()
            os.fsync(out.fileno())
        os.chmod(tmp, 0o666 & ~_umask())
    except BaseException:
        _remove(tmp)
        raise
    return tmp


def _umask() -> int:
    """The process's umask (reading it means setting it: put it straight back)."""
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _sync_directory(target: str) -> None:
    """Make the rename itself durable where the platform allows (best effort)."""
    try:
        fd = os.open(os.path.dirname(os.path.abspath(target)), os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _remove(tmp: str) -> None:
    """Delete a temporary file if it is still there."""
    try:
        os.unlink(tmp)
    except FileNotFoundError:
        pass
