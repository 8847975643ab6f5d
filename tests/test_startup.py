"""Start-up cost: importing the package (and its parameters) loads no heavy optional stack,
and a short run does not pay for scipy.linalg through numba's BLAS probe (``tapgrowth._jit``).

``tapgrowth --help`` and short runs start fast only while ``import tapgrowth`` stays light;
scipy.optimize alone costs about 0.4 s, matplotlib more (``benchmarks/bench_startup.py``
measures the wall times).
"""

from __future__ import annotations

import importlib.machinery
import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import pytest

from tapgrowth._jit import EAGER_ENV, blas_is_installed

HEAVY = ("scipy.optimize", "matplotlib", "xarray", "lmfit", "dask", "panel", "pint")


def test_import_tapgrowth_loads_no_heavy_module() -> None:
    code = (
        "import sys, tapgrowth, tapgrowth.params, tapgrowth.materials; "
        f"print(','.join(m for m in {HEAVY!r} if m in sys.modules))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout.strip()
    assert out == "", f"import tapgrowth loaded {out}"


def _fresh(code: str, *, eager: bool = False) -> str:
    """Run ``code`` in a fresh interpreter (``TAPGROWTH_EAGER_BLAS_PROBE`` set if ``eager``)
    and return its standard output, stripped."""
    env = {k: v for k, v in os.environ.items() if k != EAGER_ENV}
    if eager:
        env[EAGER_ENV] = "1"
    return subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env
    ).stdout.strip()


SHORT_RUNS = """
import sys
from tapgrowth import GrowthParameters
from tapgrowth.growth import simulate
from tapgrowth.dynamics import TappingSystem, approach_retract
p = GrowthParameters().replace(duration=1e-3)
simulate(p, "kv")
simulate(p, "map")
approach_retract(TappingSystem(), 12e-9, 10e-9, 1e-9, retrace=False)
print("scipy.linalg" in sys.modules)
"""


@pytest.mark.parametrize("eager", [False, True], ids=["deferred", "numba-as-is"])
def test_short_runs_import_scipy_linalg_only_when_numba_probes_eagerly(eager: bool) -> None:
    """A growth run and an approach-retract curve use nothing of scipy: with the deferral of
    ``tapgrowth._jit`` they do not import ``scipy.linalg`` (0.25 s); numba's own probe does."""
    assert _fresh(SHORT_RUNS, eager=eager) == str(eager)


def test_the_deferred_probe_gives_numbas_own_answer() -> None:
    """``_HAVE_BLAS`` as set through :func:`blas_is_installed` equals what numba's real
    ``ensure_blas`` (then put back) answers when called afterwards."""
    code = (
        "import tapgrowth._jit as j, numba.np.arraymath as am, numba.np.linalg as nl\n"
        "assert nl.ensure_blas is not j.blas_is_installed\n"
        "try:\n    nl.ensure_blas(); real = True\nexcept ImportError:\n    real = False\n"
        "print(j.DEFERRED, am._HAVE_BLAS, real)"
    )
    assert _fresh(code) == "True True True"
    assert _fresh(code, eager=True) == "False True True"


def test_blas_and_lapack_calls_compile_and_agree_with_numpy_after_the_deferral() -> None:
    """np.dot on vectors (the branch ``_HAVE_BLAS`` chooses), a matrix product and a LAPACK
    solve, compiled after the deferral, give numpy's results."""
    code = (
        "import numpy as np\n"
        "from tapgrowth._jit import numba\n"
        "@numba.njit\n"
        "def f(a, m, b):\n"
        "    return np.dot(a, a), m @ m, np.linalg.solve(m, b)\n"
        "rng = np.random.default_rng(7)\n"
        "a, b = rng.normal(size=5), rng.normal(size=5)\n"
        "m = rng.normal(size=(5, 5)) + 5 * np.eye(5)\n"
        "d, mm, x = f(a, m, b)\n"
        "print(np.isclose(d, a @ a, rtol=1e-14) and np.allclose(mm, m @ m, rtol=1e-13)"
        " and np.allclose(m @ x, b, rtol=1e-12, atol=1e-13))"
    )
    assert _fresh(code) == "True"


def test_blas_is_installed_looks_for_scipys_extension(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """It raises ImportError, as numba's probe does, without scipy or without its
    ``linalg/cython_blas`` extension, and passes with it."""
    (tmp_path / "scipy" / "linalg").mkdir(parents=True)
    spec = importlib.machinery.ModuleSpec("scipy", None, is_package=True)
    spec.submodule_search_locations = [str(tmp_path / "scipy")]
    monkeypatch.setattr(importlib.util, "find_spec", lambda name: spec)
    with pytest.raises(ImportError, match="scipy"):
        blas_is_installed()
    (tmp_path / "scipy" / "linalg" / "cython_blas.py").write_text("")  # not an extension
    with pytest.raises(ImportError, match="scipy"):
        blas_is_installed()
    suffix = importlib.machinery.EXTENSION_SUFFIXES[0]
    (tmp_path / "scipy" / "linalg" / f"cython_blas{suffix}").write_bytes(b"")
    blas_is_installed()
    monkeypatch.setattr(importlib.util, "find_spec", lambda name: None)
    with pytest.raises(ImportError, match="scipy"):
        blas_is_installed()
