"""Header numbers fuzzed: every reader, given a real or synthetic file of its format with
numbers of its text header replaced (0, −1, 1e308, huge integers, NaN, …), either reads it
(valid curves) or raises a one-line :class:`DataError` naming the file — never another
exception, never a MemoryError, never an allocation the file's size does not justify.

The text header of a file is every long run of printable text in it (the NanoScope, WSxM
and Nanonis headers, an Igor wave note, a table's header and rows); of a JPK archive, its
``.properties`` members (the archive is rewritten with the member changed, so that the zip
layer stays valid and the JPK reader itself meets the numbers).  The address space the read
may add (RLIMIT_AS, so that an oversized array fails at once) is bounded by a budget
of 512 MB + 64 × the file's size: a header value that sizes an array must be checked against
the file before it is used.
"""

from __future__ import annotations

import re
import signal
import sys
import zipfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tapgrowth.errors import DataError, MissingExtraError
from tapgrowth.io import describe, load
from tapgrowth.io.registry import detect

sys.path.insert(0, str(Path(__file__).parent))
from make_jpk import write_ac_force_file
from make_nanoscope import make_nanoscope

DATA = Path(__file__).resolve().parents[1] / "data"

#: what replaces a header number: zero, negative, the largest doubles, integers past 32 and
#: 64 bits, not-a-number, infinity, a fraction where a count is expected
REPLACEMENTS = [
    b"0",
    b"-1",
    b"1e308",
    b"-1e308",
    b"4294967297",
    b"99999999999999999999999",
    b"NaN",
    b"inf",
    b"0.5",
    b"65536",
]
_NUMBER = re.compile(rb"(?<![A-Za-z0-9_.])[-+]?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")
_TEXT_RUN = re.compile(rb"[\x20-\x7e\t\r\n]{40,}")


def _samples(tmp: Path) -> dict[str, Path]:
    out = {
        "wsxm": DATA / "wsxm_dynamic" / "WSxM1DReader_spectrocurve_0001_Amplitude.f.curves",
        "nanonis-small": DATA / "nanonis_z_spectroscopy_small.dat",
        "nanonis-fm": DATA / "nanonis_fm_zspec" / "z.dat",
        "igor-small": DATA / "asylum_amplitude_curve_small.ibw",
        "igor-sin": DATA / "fmt-igor-fd_SiN_FD_plot.ibw",
        "nanoscope-sapphire": DATA
        / "bruker_nanoscope"
        / "BrukerReader_ForceCurve_Sapphire_TAP525.001",
        "nanoscope-gel": DATA / "bruker_nanoscope" / "20200904_Egel4-Z1.0_00025.spm",
        "uff": DATA / "others" / "20200904_Egel4-Z1.0_00025.uff",
        "jpk-spot": DATA / "fmt-jpk-fd_spot3-0192.jpk-force",
        "jpk-qi": DATA / "fmt-jpk-fd_qi-data-2021.04.13.jpk-qi-series",
    }
    ac = tmp / "ac.spm"
    make_nanoscope(ac)
    out["nanoscope-ac"] = ac
    jpk = tmp / "ac.jpk-force"
    write_ac_force_file(jpk)
    out["jpk-ac"] = jpk
    csv = tmp / "curve.csv"
    csv.write_text(
        "# free_amplitude: 20 nm\n# piezo_velocity: 400 nm/s\nz [nm],amplitude [nm]\n"
        + "\n".join(f"{i},{20 - i * 0.1}" for i in range(20))
        + "\n"
    )
    out["tabular"] = csv
    return out


@pytest.fixture(scope="module")
def samples(tmp_path_factory) -> dict[str, Path]:
    out = _samples(tmp_path_factory.mktemp("fuzz-headers"))
    for p in out.values():  # imports (the readers' libraries) before any memory limit
        try:
            load(p)
        except (DataError, MissingExtraError):
            pass
    return out


def _spans(data: bytes) -> list[tuple[int, int]]:
    """Byte spans of the numbers inside the text runs of ``data``."""
    out = []
    for run in _TEXT_RUN.finditer(data):
        for m in _NUMBER.finditer(data, run.start(), run.end()):
            out.append(m.span())
    return out


def _replace(data: bytes, picks: list[tuple[int, int]], spans: list[tuple[int, int]]) -> bytes:
    chosen = sorted({spans[i % len(spans)]: r for i, r in picks}.items(), reverse=True)
    for (a, b), r in chosen:
        data = data[:a] + REPLACEMENTS[r] + data[b:]
    return data


def _mutate(src: Path, dst: Path, picks: list[tuple[int, int]]) -> None:
    raw = src.read_bytes()
    if raw[:4] != b"PK\x03\x04":
        spans = _spans(raw)
        dst.write_bytes(_replace(raw, picks, spans) if spans else raw)
        return
    with zipfile.ZipFile(src) as zi:
        infos = zi.infolist()
        texts = {i.filename: zi.read(i) for i in infos if i.filename.endswith(".properties")}
        # every number of every .properties member, as (member, its k-th number)
        where = [(n, k) for n, t in texts.items() for k in range(len(_spans(t)))]
        by_member: dict[str, list[tuple[int, int]]] = {}
        for i, r in picks:
            if where:
                name, k = where[i % len(where)]
                by_member.setdefault(name, []).append((k, r))
        with zipfile.ZipFile(dst, "w") as zo:
            for info in infos:
                data = zi.read(info)
                if info.filename in by_member:
                    data = _replace(data, by_member[info.filename], _spans(data))
                zo.writestr(info, data)


@contextmanager
def _alarm(seconds: int) -> Iterator[None]:
    """A read that hangs (a loop sized by a header number) fails instead of hanging."""

    def fail(*_: object) -> None:
        raise AssertionError(f"no answer in {seconds} s (a loop sized by a header number?)")

    old = signal.signal(signal.SIGALRM, fail)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def _vm_size() -> int:
    """This process's virtual size [bytes] (Linux VmSize)."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmSize:"):
            return int(line.split()[1]) * 1024
    raise OSError("no VmSize")  # pragma: no cover - Linux only


@contextmanager
def _address_space_limit(extra: float) -> Iterator[None]:
    """No allocation beyond ``extra`` bytes more than the process maps now (RLIMIT_AS): an
    array sized by an unchecked header number fails as a MemoryError instead of taking the
    machine's memory (cheaper than tracing every allocation)."""
    try:
        import resource

        soft, hard = resource.getrlimit(resource.RLIMIT_AS)
        limit = _vm_size() + int(extra)
    except (ImportError, OSError):  # pragma: no cover - not Linux: no limit, still checked
        yield
        return
    resource.setrlimit(resource.RLIMIT_AS, (limit if hard < 0 else min(limit, hard), hard))
    try:
        yield
    finally:
        resource.setrlimit(resource.RLIMIT_AS, (soft, hard))


def _check(p: Path) -> None:
    budget = 512e6 + 64 * p.stat().st_size
    with _alarm(120), _address_space_limit(budget):
        for op in (load, describe):
            try:
                out = op(p)
            except MissingExtraError:
                pytest.skip("the format's extra is not installed")
            except DataError as exc:
                msg = str(exc)
                assert "\n" not in msg and str(p) in msg, msg
                # load() turns a MemoryError into this: a header number sized an allocation
                assert "too large to read whole" not in msg, msg
            else:
                if op is load:
                    assert len(out) >= 1
                    for c in out:
                        c.validate()
                        assert all(np.isfinite(s.piezo).all() for s in c.sweeps)


_PICKS = st.lists(
    st.tuples(st.integers(0, 10_000), st.integers(0, len(REPLACEMENTS) - 1)),
    min_size=1,
    max_size=3,
)


def _fuzz(samples: dict[str, Path], tmp_path: Path, name: str, picks: list[tuple[int, int]]):
    src = samples[name]
    dst = tmp_path / f"fuzz{''.join(src.suffixes[-1:])}"
    _mutate(src, dst, picks)
    _check(dst)


@pytest.mark.parametrize(
    "name",
    [
        "wsxm",
        "igor-small",
        "igor-sin",
        "nanoscope-sapphire",
        "nanoscope-gel",
        "nanoscope-ac",
        "uff",
        "jpk-spot",
        "jpk-qi",
        "jpk-ac",
        "tabular",
    ],
)
@settings(suppress_health_check=[HealthCheck.function_scoped_fixture], max_examples=20)
@given(picks=_PICKS)
def test_header_numbers_fuzzed_read_or_data_error(samples, tmp_path, name, picks):
    if name.startswith("igor"):
        pytest.importorskip("igor2")
    _fuzz(samples, tmp_path, name, picks)


@pytest.mark.parametrize("name", ["nanonis-small", "nanonis-fm"])
@settings(suppress_health_check=[HealthCheck.function_scoped_fixture], max_examples=5)
@given(picks=_PICKS)
def test_nanonis_header_numbers_fuzzed(samples, tmp_path, name, picks):
    """As above, fewer examples: nanonis-xarray takes seconds per file."""
    pytest.importorskip("nanonis_xarray")
    _fuzz(samples, tmp_path, name, picks)


def test_the_samples_read_unmutated(samples):
    """The fuzz starts from files that read: what it finds is the mutation's doing."""
    for name, p in samples.items():
        if name.startswith("uff"):
            continue  # recognised, refused by design
        try:
            cs = load(p)
        except MissingExtraError:
            continue
        except DataError as exc:
            assert "no amplitude channel" in str(exc), (name, exc)
            continue
        assert len(cs) >= 1, name
        assert detect(p).name in name or name.startswith(("tabular",)), name
