"""Where the app may read files: uploads, and regular files under ``--data-dir`` only.

A path is resolved (symlinks followed) and must stay inside the resolved data directory: no
``..``, no absolute path elsewhere, no symlink pointing out of it.  Uploads are size-limited
and kept in a private temporary directory of the session (the readers take paths), removed
when the session ends.
"""

from __future__ import annotations

import os
import re
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from tapgrowth.errors import DataError, ParameterError

__all__ = [
    "DEFAULT_MAX_UPLOAD",
    "AppConfig",
    "UploadStore",
    "list_data_files",
    "relative_paths",
    "resolve_data_file",
]

#: default upload size limit [bytes]
DEFAULT_MAX_UPLOAD = 50 * 1024 * 1024

#: at most this many files are listed from the data directory
MAX_LISTED = 2000


@dataclass(frozen=True)
class AppConfig:
    """Settings of one app server.

    ``data_dir``: the directory whose files may be opened (None: uploads only);
    ``max_upload``: largest upload accepted [bytes].
    """

    data_dir: Path | None = None
    max_upload: int = DEFAULT_MAX_UPLOAD

    def __post_init__(self) -> None:
        if self.max_upload <= 0:
            raise ParameterError(f"max_upload = {self.max_upload!r} bytes: must be > 0")
        if self.data_dir is not None:
            d = Path(self.data_dir).expanduser()
            if not d.is_dir():
                raise ParameterError(f"--data-dir {d}: not a directory")
            object.__setattr__(self, "data_dir", d.resolve())


def resolve_data_file(data_dir: Path | None, relative: str) -> Path:
    """The file ``relative`` (a path relative to ``data_dir``) resolved, if it is a regular
    file inside ``data_dir``; :class:`DataError` otherwise (outside, symlink escape, missing)."""
    if data_dir is None:
        raise DataError(f"{relative}: no --data-dir was given; upload the file instead")
    root = Path(data_dir).resolve()
    if not relative or Path(relative).is_absolute():
        raise DataError(f"{relative}: not a path relative to the data directory")
    target = (root / relative).resolve()
    if not target.is_relative_to(root):
        raise DataError(f"{relative}: outside the data directory")
    if not target.exists():
        raise DataError(f"{relative}: no such file in the data directory")
    if not target.is_file():
        raise DataError(f"{relative}: not a regular file")
    return target


def list_data_files(data_dir: Path | None) -> list[str]:
    """Relative paths of the regular files under ``data_dir`` (those
    :func:`resolve_data_file` accepts: symlinks out of it are left out), sorted."""
    if data_dir is None:
        return []
    root = Path(data_dir).resolve()
    out: list[str] = []
    for p in sorted(root.rglob("*")):
        rel = p.relative_to(root).as_posix()
        if any(part.startswith(".") for part in p.relative_to(root).parts):
            continue
        try:
            resolve_data_file(root, rel)
        except DataError:
            continue
        out.append(rel)
        if len(out) >= MAX_LISTED:
            break
    return out


@dataclass
class UploadStore:
    """Uploaded files of one session in a private temporary directory."""

    max_upload: int = DEFAULT_MAX_UPLOAD
    _dir: Path | None = field(default=None, init=False)

    def save(self, filename: str, data: bytes) -> Path:
        """Keep an upload; the name's suffix is kept (the readers use it).  DataError when
        it is empty or larger than ``max_upload``."""
        name = Path(filename or "upload").name or "upload"
        if len(data) == 0:  # the readers' words (tapgrowth inspect on an empty file)
            raise DataError(f"{name}: empty file (0 bytes)")
        if len(data) > self.max_upload:
            raise DataError(
                f"{name}: {len(data)} bytes is larger than the upload limit of "
                f"{self.max_upload} bytes (tapgrowth app --max-upload)"
            )
        if self._dir is None:
            self._dir = Path(tempfile.mkdtemp(prefix="tapgrowth-app-"))
        sub = Path(tempfile.mkdtemp(dir=self._dir))
        path = sub / name
        path.write_bytes(data)
        return path

    @property
    def directory(self) -> Path | None:
        """The session's upload directory (None before the first upload)."""
        return self._dir

    def cleanup(self) -> None:
        """Remove every upload of the session."""
        if self._dir is not None:
            shutil.rmtree(self._dir, ignore_errors=True)
            self._dir = None


def relative_paths(text: str, data_dir: Path | None, uploads: Path | None = None) -> str:
    """``text`` (a message for the page) without the server's folders: a path under
    ``data_dir`` relative to it (the path the page lists), an upload by its file name."""
    if uploads is not None:
        up = str(uploads)
        sep = re.escape(os.sep)
        text = re.sub(re.escape(up) + sep + r"[^" + sep + r"]+" + sep, "", text)
        text = text.replace(up, "(uploads)")
    if data_dir is not None:
        root = str(data_dir)
        text = text.replace(root + os.sep, "").replace(root, "--data-dir")
    return text
