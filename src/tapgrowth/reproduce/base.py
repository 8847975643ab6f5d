"""The contract every figure module of ``tapgrowth reproduce`` meets."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

__all__ = ["Check", "FigureResult", "atomic_write_bytes", "atomic_write_text"]


@dataclass(frozen=True)
class Check:
    """One number the paper states, against the package's value (a row of paper_checks.csv)."""

    id: str
    quantity: str
    paper_value: float | str
    computed_value: float | str
    unit: str
    source: str
    agrees: bool
    note: str = ""


@dataclass(frozen=True)
class FigureResult:
    """What a figure module produced: a PNG, its data files, its caption, its checks."""

    id: str
    title: str
    caption: str
    png: Path
    data: tuple[Path, ...] = ()
    checks: tuple[Check, ...] = ()
    parameters: dict[str, str] = field(default_factory=dict)


# A figure module exposes:  ID: str, TITLE: str, and  run(outdir: Path) -> FigureResult
FigureRunner = Callable[[Path], FigureResult]


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write to a temporary name in the same folder, then rename: never a half-written file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        # mkstemp creates 0600; give the file the mode an ordinary open() would (umask)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def atomic_write_text(path: Path, text: str) -> None:
    """Text variant of :func:`atomic_write_bytes` (UTF-8, '\\n' line ends)."""
    atomic_write_bytes(path, text.encode("utf-8"))
