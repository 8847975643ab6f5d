"""The rank-normalised split R-hat (analysis.rhat): a hand-computed Gelman-Rubin value, the
invariances of a rank statistic, what it detects (location, scale), its agreement with
ArviZ's implementation, and that sampling a posterior needs no ArviZ."""

from __future__ import annotations

import math
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tapgrowth.analysis.rhat import potential_scale_reduction, rank_normalize, split_rhat_rank


def test_potential_scale_reduction_by_hand() -> None:
    """Chains 0..3 and 4..7: means 1.5 and 5.5, W = var(0, 1, 2, 3) = 5/3, B = 4 × var(1.5,
    5.5) = 4 × 8 = 32; R̂ = √((B/W + N − 1)/N) = √((19.2 + 3)/4) = √5.55."""
    r = potential_scale_reduction([[0.0, 1.0, 2.0, 3.0], [4.0, 5.0, 6.0, 7.0]])
    assert r == pytest.approx(math.sqrt(5.55), rel=1e-14)


def test_rank_normalize_by_hand() -> None:
    """Four distinct draws: ranks 1..4, Φ⁻¹((r − 3/8)/(4 + 1/4)); a tie shares its mean rank."""
    from scipy.stats import norm

    z = rank_normalize([[10.0, -3.0], [7.0, 100.0]])
    want = norm.ppf((np.array([[3.0, 1.0], [2.0, 4.0]]) - 0.375) / 4.25)
    np.testing.assert_allclose(z, want, rtol=1e-14)
    zt = rank_normalize([1.0, 2.0, 2.0, 3.0])
    assert zt[1] == zt[2] == pytest.approx(norm.ppf((2.5 - 0.375) / 4.25), rel=1e-14)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), m=st.integers(2, 6), n=st.integers(4, 60))
def test_rank_invariances(seed: int, m: int, n: int) -> None:
    """Rank statistics: the bulk R̂ is unchanged by any strictly increasing map of the draws
    (here exp), the whole (bulk and folded tail) by a scaling of either sign and by the
    order of the chains."""
    x = np.random.default_rng(seed).standard_normal((m, n))
    r = split_rhat_rank(x)
    assert math.isfinite(r) and r > 0
    half = n // 2
    split = np.vstack((x[:, :half], x[:, n - half :]))
    bulk = potential_scale_reduction(rank_normalize(split))
    assert bulk <= r
    assert potential_scale_reduction(rank_normalize(np.exp(split))) == pytest.approx(bulk)
    # scalings that are exact in floating point: the folding about the median (of an even
    # number of draws, the mean of the middle two) keeps its exact ties
    assert split_rhat_rank(4.0 * x) == pytest.approx(r, rel=1e-12)
    assert split_rhat_rank(-0.5 * x) == pytest.approx(r, rel=1e-12)
    assert split_rhat_rank(x[::-1]) == pytest.approx(r, rel=1e-12)


def test_detects_what_it_should() -> None:
    rng = np.random.default_rng(1)
    iid = rng.standard_normal((4, 4000))
    assert abs(split_rhat_rank(iid) - 1.0) < 0.005  # agreeing chains: 1 + O(1/n), either side
    shifted = iid + np.array([[0.0], [0.0], [0.0], [1.0]])
    assert split_rhat_rank(shifted) > 1.05  # one chain elsewhere: the bulk sees it
    scaled = iid * np.array([[1.0], [1.0], [1.0], [3.0]])
    assert potential_scale_reduction(rank_normalize(scaled)) < 1.01  # same location
    assert split_rhat_rank(scaled) > 1.05  # a wider chain: the folded (tail) part sees it
    trend = iid + np.linspace(0.0, 2.0, 4000)  # each chain drifts: its halves disagree
    assert split_rhat_rank(trend) > 1.1


def test_undefined_cases_are_nan() -> None:
    x = np.random.default_rng(2).standard_normal((4, 20))
    assert math.isnan(split_rhat_rank(x[:1]))  # one chain
    assert math.isnan(split_rhat_rank(x[:, :3]))  # three draws
    assert math.isnan(split_rhat_rank(np.ones((4, 20))))  # nothing moves
    y = x.copy()
    y[2, 5] = math.nan
    assert math.isnan(split_rhat_rank(y))
    with pytest.raises(ValueError, match="shape"):
        split_rhat_rank(x[0])


@pytest.mark.parametrize(("m", "n"), [(2, 4), (4, 1001), (4, 16000), (8, 37)])
def test_agrees_with_arviz(m: int, n: int) -> None:
    """The same computation as arviz.rhat (method="rank"): correlated, skewed, tied draws."""
    az = pytest.importorskip("arviz")
    rng = np.random.default_rng(m * n)
    x = np.cumsum(rng.standard_normal((m, n)), axis=1) * 0.05 + rng.gamma(2.0, size=(m, n))
    x[:, ::7] = np.round(x[:, ::7], 1)  # ties
    want = float(az.rhat(az.convert_to_dataset({"x": x}))["x"].values)
    assert split_rhat_rank(x) == pytest.approx(want, rel=1e-12)


def test_sampling_needs_no_arviz() -> None:
    """With ArviZ absent (an import of it fails), a posterior is sampled and its R-hat
    computed; only the InferenceData (posterior.nc, WAIC/LOO) names the extra."""
    code = textwrap.dedent(
        """
        import math, sys
        sys.modules["arviz"] = None
        from tapgrowth.analysis.fitting import model_z
        from tapgrowth.analysis.inference import sample_posterior
        from tapgrowth.analysis.synthetic import curve_from_function
        from tapgrowth.errors import MissingExtraError
        true = {"p": 20e-9 / math.pi * math.sqrt(6e-9), "beta": 1 / 143e-6, "alpha": 1.0}
        c = curve_from_function(lambda t: model_z("a11", t, true, 36e-9, 4e-7), 36e-9, 4e-7,
                                0.0068, n_points=150, noise=5e-11, seed=1, lead=10)
        post = sample_posterior(c, "a11", t0=10 * 0.0068 / 149, walkers=8, steps=200, burn=50)
        assert all(math.isfinite(v) and v > 0.9 for v in post.rhat.values()), post.rhat
        try:
            post.inference_data()
        except MissingExtraError as exc:
            print("refused:", exc)
        """
    )
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=300, check=False
    )
    assert proc.returncode == 0, proc.stderr
    assert "refused: arviz is required for this feature: pip install 'tapgrowth[mcmc]'" in (
        proc.stdout
    )
