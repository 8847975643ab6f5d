"""Atomic file writes: the one way tapgrowth writes a file.

Every output (CSV, JSON, PNG, netCDF, Zarr, a store's point file) is written under a temporary
name in its destination folder, flushed to disk (``fsync`` of the file), renamed over the
destination (``os.replace``: atomic on POSIX and Windows), and the folder is synced so that the
rename itself survives a crash.  A failure at any point, including ``KeyboardInterrupt``,
removes the temporary file: the destination holds either its old content or the complete new
one, never a half-written file, and no temporary file is left behind.

Temporary names are ``.<name>.<32 hex digits>.part``: unique (two writers of the same file
never share a temporary), hidden, and never matched by a glob of finished files (``*.json``,
``*.csv``).  The final file gets the mode an ordinary ``open()`` would give (``0o666`` less the
umask), not the ``0o600`` of :func:`tempfile.mkstemp`.

:func:`file_sha256` is the other side: the digest by which a result records (and a cache or a
resumable store keys) the content of a file it read.

This module imports nothing of the package: every layer may use it.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import shutil
import uuid
from collections.abc import Iterator
from pathlib import Path

__all__ = [
    "TEMP_SUFFIX",
    "atomic_path",
    "atomic_write",
    "atomic_write_bytes",
    "atomic_write_text",
    "file_sha256",
    "is_temporary",
    "temporary_name",
]

#: every temporary name ends with this
TEMP_SUFFIX = ".part"


def temporary_name(path: str | Path) -> Path:
    """A fresh temporary path next to ``path``: ``.<name>.<uuid hex>.part``."""
    p = Path(path)
    return p.with_name(f".{p.name}.{uuid.uuid4().hex}{TEMP_SUFFIX}")


def is_temporary(path: str | Path) -> bool:
    """Whether ``path`` is a temporary of :func:`temporary_name` (for globs of finished files)."""
    name = Path(path).name
    return name.startswith(".") and name.endswith(TEMP_SUFFIX)


def _umask_mode() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def _fsync_dir(folder: Path) -> None:
    """Sync a directory so that a rename in it is durable (a no-op where not supported)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:  # pragma: no cover - Windows cannot open a directory
        return
    try:
        os.fsync(fd)
    except OSError:  # pragma: no cover - some file systems refuse
        pass
    finally:
        os.close(fd)


def _remove(path: Path) -> None:
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path, ignore_errors=True)
    else:
        path.unlink(missing_ok=True)


def _fsync_tree(path: Path) -> None:
    if path.is_dir():
        for root, _, files in os.walk(path):
            for f in files:
                fd = os.open(os.path.join(root, f), os.O_RDONLY)
                try:
                    os.fsync(fd)
                finally:
                    os.close(fd)
            _fsync_dir(Path(root))
    else:
        fd = os.open(path, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def atomic_write_bytes(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (module docstring); the parent folder is created.

    Returns the path written.
    """
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    tmp = temporary_name(p)
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, _umask_mode())
        os.replace(tmp, p)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    _fsync_dir(p.parent)
    return p


def atomic_write_text(path: str | Path, text: str) -> Path:
    """Text variant of :func:`atomic_write_bytes` (UTF-8; line ends written as given)."""
    return atomic_write_bytes(path, text.encode("utf-8"))


def atomic_write(path: str | Path, data: bytes | str) -> Path:
    """:func:`atomic_write_bytes` or :func:`atomic_write_text` by the type of ``data``."""
    if isinstance(data, str):
        return atomic_write_text(path, data)
    return atomic_write_bytes(path, data)


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """A temporary path for a writer that needs a file name (netCDF, a Zarr directory).

    The caller writes to the yielded path; on a normal exit it is synced and renamed over
    ``path`` (an existing directory at ``path`` is replaced), on an exception it is removed::

        with atomic_path("map.nc") as tmp:
            ds.to_netcdf(tmp)
    """
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    tmp = temporary_name(p)
    try:
        yield tmp
        if not tmp.exists():
            raise FileNotFoundError(f"{p}: the writer created no file")
        _fsync_tree(tmp)
        if not tmp.is_dir():
            os.chmod(tmp, _umask_mode())
        if p.is_dir() and not p.is_symlink():
            # a directory cannot be replaced by a rename: move it aside first
            old = temporary_name(p)
            os.replace(p, old)
            os.replace(tmp, p)
            shutil.rmtree(old, ignore_errors=True)
        else:
            if tmp.is_dir() and p.exists():
                p.unlink()
            os.replace(tmp, p)
    except BaseException:
        _remove(tmp)
        raise
    _fsync_dir(p.parent)


def file_sha256(path: str | os.PathLike[str]) -> str:
    """SHA-256 (64 hex digits) of the bytes of the file at ``path``; OSError if unreadable."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()
