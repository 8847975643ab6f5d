"""Atomic writes: a failure at any point leaves neither a file nor a temporary file."""

from __future__ import annotations

import os
import stat
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tapgrowth.fileio import (
    atomic_path,
    atomic_write,
    atomic_write_bytes,
    atomic_write_text,
    is_temporary,
    temporary_name,
)


class Boom(Exception):
    pass


def _names(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


def test_round_trip_text_bytes_and_mode(tmp_path: Path) -> None:
    p = atomic_write_text(tmp_path / "sub" / "a.csv", "x,y\n1,2\n")
    assert p.read_text(encoding="utf-8") == "x,y\n1,2\n"
    atomic_write_bytes(tmp_path / "b.png", b"\x89PNG")
    assert (tmp_path / "b.png").read_bytes() == b"\x89PNG"
    atomic_write(tmp_path / "c.txt", "µ")
    assert (tmp_path / "c.txt").read_bytes() == "µ".encode()
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(p.stat().st_mode) == 0o666 & ~umask  # what open() would give


@pytest.mark.parametrize("where", ["write", "fsync", "replace"])
def test_failure_mid_write_leaves_no_file_and_no_temporary(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, where: str
) -> None:
    real_fdopen = os.fdopen

    def failing_fdopen(fd: int, mode: str = "r", *args: object, **kw: object):  # type: ignore[no-untyped-def]
        fh = real_fdopen(fd, mode, *args, **kw)  # type: ignore[call-overload]
        orig = fh.write

        def write(data: bytes) -> int:
            orig(data[: len(data) // 2])  # half of it is on disk, then the failure
            fh.flush()
            raise Boom("disk full")

        fh.write = write
        return fh

    def fail(*args: object, **kw: object) -> None:
        raise Boom(where)

    if where == "write":
        monkeypatch.setattr(os, "fdopen", failing_fdopen)
    else:
        monkeypatch.setattr(os, where, fail)
    with pytest.raises(Boom):
        atomic_write_bytes(tmp_path / "out.csv", b"a,b\n" * 1000)
    assert _names(tmp_path) == []


def test_interrupted_rewrite_keeps_the_old_content(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    p = atomic_write_text(tmp_path / "out.json", "{}\n")

    def interrupt(*args: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(os, "replace", interrupt)
    with pytest.raises(KeyboardInterrupt):
        atomic_write_text(p, "[" * 10_000)
    assert p.read_text() == "{}\n" and _names(tmp_path) == ["out.json"]


@pytest.mark.parametrize("kind", ["file", "directory"])
def test_atomic_path_failure_removes_file_or_directory(tmp_path: Path, kind: str) -> None:
    with pytest.raises(Boom), atomic_path(tmp_path / "ds.nc") as tmp:
        if kind == "file":
            tmp.write_bytes(b"half")
        else:
            (tmp / "x").mkdir(parents=True)
        raise Boom
    assert _names(tmp_path) == []


def test_atomic_path_replaces_a_file_or_a_directory(tmp_path: Path) -> None:
    target = tmp_path / "ds.zarr"
    with atomic_path(target) as tmp:
        (tmp / "a").mkdir(parents=True)
    assert (target / "a").is_dir()
    with atomic_path(target) as tmp:  # a new directory over the old one
        (tmp / "b").mkdir(parents=True)
    assert _names(target) == ["b"] and _names(tmp_path) == ["ds.zarr"]
    with atomic_path(tmp_path / "f.nc") as tmp:
        tmp.write_bytes(b"1")
    with atomic_path(tmp_path / "f.nc") as tmp:
        tmp.write_bytes(b"2")
    assert (tmp_path / "f.nc").read_bytes() == b"2"
    with pytest.raises(FileNotFoundError), atomic_path(tmp_path / "none.nc"):
        pass  # the writer wrote nothing


@settings(max_examples=40)
@given(st.text(alphabet=st.characters(blacklist_characters="/\0"), min_size=1, max_size=40))
def test_temporary_names_are_unique_hidden_and_recognised(name: str) -> None:
    if name in (".", ".."):
        return
    a, b = temporary_name(Path("/x") / name), temporary_name(Path("/x") / name)
    assert a != b and a.parent == Path("/x")
    assert is_temporary(a) and a.name.startswith(".") and a.name.endswith(".part")
    assert not is_temporary(Path("/x") / f"{name}.json")


def test_file_sha256_is_the_standard_digest(tmp_path: Path) -> None:
    """FIPS 180-2's test vector: SHA-256("abc")."""
    from tapgrowth.fileio import file_sha256

    (tmp_path / "abc").write_bytes(b"abc")
    assert file_sha256(tmp_path / "abc") == (
        "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
    )
    with pytest.raises(OSError):
        file_sha256(tmp_path / "missing")
