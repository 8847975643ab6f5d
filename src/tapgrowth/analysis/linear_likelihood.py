"""χ² of the closed-form fit models (Eqs. A11 and A9) for many parameter sets in one
compiled loop: the log-likelihood a posterior sampler evaluates thousands of times.

The same model as :func:`tapgrowth.analysis.fit_models` evaluates for arrays of parameter
sets (the Appendix's coefficients below Eq. A9: P = p/√A_f, c = P/(2A_f), β_e = β(1 − c),
S_e = Pβ/β_e · (1 + v_p/(2A_f β_e)); Eq. A11: z = S_e[1 − e^{−β_e t}] − α(1 + cβ/β_e) v_p t,
Eq. A9: z = S_e[1 − e^{−β_e t}] − (cβ/β_e + α) v_p t), without the temporaries of
(n_sets × n_points) arrays; 1 − e^{−β_e t} is evaluated as −expm1(−β_e t) where
β_e t ≤ 0.7 and as 1 − exp(−β_e t) beyond (e^{−β_e t} < 1/2: the subtraction loses at
most an ulp, and exp is about twice as fast as expm1); a non-finite residual counts as 1e6 σ, as in
:meth:`~tapgrowth.analysis.fit_models.FitProblem.residual`.  A test checks it against
:meth:`~tapgrowth.analysis.fit_models.FitProblem.chi2`.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from tapgrowth._jit import numba

__all__ = ["LINEAR_MODELS", "linear_chi2", "linear_log_posterior"]

#: model name -> variant flag of :func:`linear_chi2`
LINEAR_MODELS = {"a11": 0, "a9": 1}


@numba.njit(cache=True, inline="always")
def _chi2_one(
    p: float,
    beta: float,
    alpha: float,
    t: NDArray[np.float64],
    z: NDArray[np.float64],
    sigma: float,
    af: float,
    sqrt_af: float,
    vp: float,
    variant: int,
) -> float:  # pragma: no cover - compiled
    P = p / sqrt_af
    c = P / (2.0 * af)
    beta_e = beta * (1.0 - c)
    if beta_e == 0.0:
        s_e = math.inf
    else:
        s_e = P * beta / beta_e * (1.0 + vp / (2.0 * af * beta_e))
    if variant == 0:
        slope = alpha * (1.0 + c * beta / beta_e) * vp
    else:
        slope = (c * beta / beta_e + alpha) * vp
    acc = 0.0
    for j in range(t.size):
        x = -beta_e * t[j]
        # 1 − e^x: from exp where e^x < 1/2 (no cancellation; exp is ~2× faster than expm1)
        g = 1.0 - math.exp(x) if x < -0.7 else -math.expm1(x)
        zm = s_e * g - slope * t[j]
        r = (z[j] - zm) / sigma
        if not math.isfinite(r):
            r = 1e6
        acc += r * r
    return acc


@numba.njit(cache=True)
def _chi2(
    theta: NDArray[np.float64],
    t: NDArray[np.float64],
    z: NDArray[np.float64],
    sigma: float,
    af: float,
    vp: float,
    variant: int,
) -> NDArray[np.float64]:  # pragma: no cover - compiled
    n = theta.shape[0]
    out = np.empty(n)
    sqrt_af = math.sqrt(af)
    for i in range(n):
        out[i] = _chi2_one(
            theta[i, 0], theta[i, 1], theta[i, 2], t, z, sigma, af, sqrt_af, vp, variant
        )
    return out


@numba.njit(cache=True)
def _log_posterior(
    theta: NDArray[np.float64],
    lo: NDArray[np.float64],
    hi: NDArray[np.float64],
    t: NDArray[np.float64],
    z: NDArray[np.float64],
    sigma: float,
    af: float,
    vp: float,
    variant: int,
) -> NDArray[np.float64]:  # pragma: no cover - compiled
    n = theta.shape[0]
    out = np.empty(n)
    sqrt_af = math.sqrt(af)
    for i in range(n):
        inside = True
        for k in range(3):
            v = theta[i, k]
            if not (v > lo[k] and v < hi[k]):
                inside = False
        if inside:
            out[i] = -0.5 * _chi2_one(
                theta[i, 0], theta[i, 1], theta[i, 2], t, z, sigma, af, sqrt_af, vp, variant
            )
        else:
            out[i] = -math.inf
    return out


def linear_chi2(
    model: str,
    theta: NDArray[np.float64],
    t: NDArray[np.float64],
    z: NDArray[np.float64],
    sigma: float,
    free_amplitude: float,
    piezo_velocity: float,
) -> NDArray[np.float64]:
    """χ² of ``model`` (``a11`` or ``a9``) for parameter sets ``theta`` of shape (n, 3)
    (p [m^1.5], β [1/s], α [1]) on the points (t [s], z [m], σ [m]): shape (n,)."""
    th = np.ascontiguousarray(np.atleast_2d(theta), dtype=np.float64)
    return np.asarray(
        _chi2(
            th,
            np.ascontiguousarray(t, dtype=np.float64),
            np.ascontiguousarray(z, dtype=np.float64),
            float(sigma),
            float(free_amplitude),
            float(piezo_velocity),
            LINEAR_MODELS[model],
        )
    )


def linear_log_posterior(
    model: str,
    theta: NDArray[np.float64],
    bounds: NDArray[np.float64],
    t: NDArray[np.float64],
    z: NDArray[np.float64],
    sigma: float,
    free_amplitude: float,
    piezo_velocity: float,
) -> NDArray[np.float64]:
    """ln p(θ | data) up to a constant for parameter sets ``theta`` (n, 3) under the uniform
    prior of ``bounds`` (3, 2) [SI]: −χ²/2 strictly inside the box, −∞ outside; the prior
    test and :func:`linear_chi2` in one compiled call (what a sampler calls every step).
    ``t``, ``z`` must be contiguous float64 arrays."""
    th = np.ascontiguousarray(np.atleast_2d(theta), dtype=np.float64)
    return np.asarray(
        _log_posterior(
            th,
            np.ascontiguousarray(bounds[:, 0]),
            np.ascontiguousarray(bounds[:, 1]),
            t,
            z,
            float(sigma),
            float(free_amplitude),
            float(piezo_velocity),
            LINEAR_MODELS[model],
        )
    )
