"""numba, as every compiled module of tapgrowth imports it: ``from tapgrowth._jit import numba``.

One thing is done here before the first compiled call of the process: numba's search for a
BLAS is made without importing ``scipy.linalg``.

Why. The first time a process calls a compiled function, even one loaded from numba's on-disk
cache, numba builds its typing and lowering registries. One of them, ``numba.np.arraymath``,
sets ``_HAVE_BLAS`` at import by calling ``numba.np.linalg.ensure_blas()``, which imports
``scipy.linalg.cython_blas`` and with it the whole of ``scipy.linalg`` (and, through scipy's
array-API layer, ``numpy.f2py``): about 0.25 s of a 0.9 s ``tapgrowth simulate --duration 1ms``
(numba 0.68, scipy 1.17; ``python benchmarks/bench_startup.py`` measures it both ways). Nothing
in a growth or dynamics run uses scipy.

What. While ``numba.np.arraymath`` is imported, ``numba.np.linalg.ensure_blas`` is swapped for
:func:`blas_is_installed`, which answers the same question (is ``scipy.linalg.cython_blas``
there?) by looking for the extension file next to scipy's ``linalg`` package without importing
it; the real function is put back at once. ``_HAVE_BLAS`` only chooses, when a function that
calls ``np.dot``/``np.vdot`` on 1-D arrays is *compiled*, between BLAS and a loop; the compile
of any BLAS or LAPACK call still goes through the real ``ensure_blas`` (with its check of
scipy's Fortran integer width), and compiled code finds scipy's BLAS when it first calls it.
So only the moment scipy is imported changes, never which code numba builds.

When it does nothing. If ``numba.np.arraymath`` is already imported (the caller used numba
before importing tapgrowth), if numba's internals no longer have this shape (another numba
version), or with ``TAPGROWTH_EAGER_BLAS_PROBE=1`` in the environment (to compare, or should
the deferral ever misbehave), numba is left exactly as it is.

Keep ``import numba`` out of the other modules (``tests/test_architecture.py`` checks): a module
that imported numba itself could be the first to compile, before this has run.
"""

from __future__ import annotations

import importlib.machinery
import importlib.util
import os
import sys
from pathlib import Path

import numba as numba

__all__ = ["blas_is_installed", "numba"]

EAGER_ENV = "TAPGROWTH_EAGER_BLAS_PROBE"
"""Environment variable: ``1`` leaves numba's BLAS probe as numba has it (imports scipy.linalg)."""


def blas_is_installed() -> None:
    """Raise ImportError unless scipy's ``linalg/cython_blas`` extension module is installed.

    The question ``numba.np.linalg.ensure_blas`` asks (can ``scipy.linalg.cython_blas`` be
    imported?), answered from the file system: scipy is found with
    :func:`importlib.util.find_spec` (which does not import it) and its ``linalg`` directory is
    searched for ``cython_blas`` with one of this interpreter's extension suffixes.
    """
    spec = importlib.util.find_spec("scipy")
    locations = spec.submodule_search_locations if spec is not None else None
    if not locations:
        raise ImportError("scipy 0.16+ is required for linear algebra")
    for root in locations:
        linalg = Path(root) / "linalg"
        if any(
            (linalg / f"cython_blas{suffix}").is_file()
            for suffix in importlib.machinery.EXTENSION_SUFFIXES
        ):
            return
    raise ImportError("scipy 0.16+ is required for linear algebra")


def _defer_blas_probe() -> bool:
    """Import ``numba.np.arraymath`` with :func:`blas_is_installed` as its BLAS probe.

    Returns True if it did, False if it left numba alone (see the module's docstring).
    """
    if os.environ.get(EAGER_ENV, "") not in ("", "0"):
        return False
    if "numba.np.arraymath" in sys.modules:
        return False
    try:
        import numba.np.linalg as linalg
    except ImportError:  # pragma: no cover - another numba layout
        return False
    real = getattr(linalg, "ensure_blas", None)
    if real is None:  # pragma: no cover - another numba layout
        return False
    linalg.ensure_blas = blas_is_installed
    try:
        import numba.np.arraymath  # noqa: F401  (its import runs the probe)
    finally:
        linalg.ensure_blas = real
    return True


DEFERRED = _defer_blas_probe()
"""Whether this process's BLAS probe was made without importing scipy.linalg."""
