"""The rank-normalised split R-hat of Vehtari et al. (Bayesian Analysis 16, 667 (2021)).

The convergence diagnostic of :func:`~tapgrowth.analysis.inference.sample_posterior`, written
here (numpy and scipy only) so that sampling a posterior needs no ArviZ: ArviZ is the
``mcmc`` extra, for the netCDF InferenceData and WAIC/PSIS-LOO only.  It is the computation
of :func:`arviz.rhat` with its default ``method="rank"`` (``tests/analysis/test_rhat.py``
checks the two against each other, and against the closed forms below).

For ``m`` chains of ``n`` draws (Vehtari et al., Sec. 4.1 and 4.2, their Eqs. 1-4):

* split: each chain is cut into its first and last ⌊n/2⌋ draws (the middle one dropped when
  n is odd), 2m chains of N = ⌊n/2⌋ draws, so that a trend within a chain shows as
  disagreement between its halves;
* rank-normalise: the S = 2mN draws, pooled, are replaced by z = Φ⁻¹((r − 3/8)/(S + 1/4)),
  r their average rank (Blom's offset 3/8), which makes the diagnostic work for heavy tails
  and infinite variance;
* R-hat of the z: W the mean of the chains' variances (ddof 1), B = N × the variance of the
  chain means (ddof 1), R̂ = √(((N − 1)/N · W + B/N) / W) (Gelman and Rubin's potential
  scale reduction, their Eq. 3-4);
* bulk and tail: R̂ of the draws (bulk) and of the draws folded about their pooled median,
  the absolute deviations abs(x − median) (tail: it sees chains of equal location and
  different scale); the diagnostic is the larger.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["potential_scale_reduction", "rank_normalize", "split_rhat_rank"]

FloatArray = NDArray[np.float64]

#: Blom's fractional offset of the rank back-transform (Vehtari et al., Sec. 4.1)
BLOM_OFFSET = 3.0 / 8.0


def rank_normalize(x: ArrayLike) -> FloatArray:
    """Φ⁻¹((r − 3/8)/(S − 2·3/8 + 1)) of each draw, r its average rank among all S draws
    (ties share their mean rank); same shape as ``x``."""
    from scipy.special import ndtri
    from scipy.stats import rankdata

    a = np.asarray(x, dtype=np.float64)
    r = rankdata(a, method="average").reshape(a.shape)
    return np.asarray(ndtri((r - BLOM_OFFSET) / (a.size - 2.0 * BLOM_OFFSET + 1.0)))


def potential_scale_reduction(chains: ArrayLike) -> float:
    """Gelman-Rubin R̂ = √(((N − 1)/N · W + B/N)/W) of ``chains`` (shape ``(m, N)``, m ≥ 2
    chains of N ≥ 2 draws), W the mean within-chain variance and B = N × the variance of
    the chain means (both with ddof 1); NaN when W = 0 (every chain constant)."""
    a = np.asarray(chains, dtype=np.float64)
    n = a.shape[1]
    w = float(np.mean(np.var(a, axis=1, ddof=1)))
    b = n * float(np.var(np.mean(a, axis=1), ddof=1))
    if not w > 0.0:
        return math.nan
    return math.sqrt((b / w + n - 1) / n)


def split_rhat_rank(chains: ArrayLike) -> float:
    """The rank-normalised split R-hat (module doc) of ``chains``, shape ``(m, n)``: m ≥ 2
    chains of n ≥ 4 draws; NaN when a draw is not finite, there are too few chains or draws,
    or every chain is constant."""
    a = np.asarray(chains, dtype=np.float64)
    if a.ndim != 2:
        raise ValueError(f"chains: expected shape (m, n), got {a.shape}")
    m, n = a.shape
    if m < 2 or n < 4 or not np.all(np.isfinite(a)):
        return math.nan
    half = n // 2
    split = np.vstack((a[:, :half], a[:, n - half :]))
    bulk = potential_scale_reduction(rank_normalize(split))
    tail = potential_scale_reduction(rank_normalize(np.abs(split - np.median(split))))
    if math.isnan(bulk) or math.isnan(tail):
        return math.nan
    return max(bulk, tail)
