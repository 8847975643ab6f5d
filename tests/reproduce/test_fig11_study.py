"""The Fig. 11 study (``tapgrowth.reproduce.fig11_study``): its statistics against independent
computations, its outputs on a reduced set, and its central claim.

The claim: on Sec. IV curves fitted with Eq. A11, one Kelvin-Voigt element (constant
parameters) leaves the A11 parameters constant to the linearisation's ~1 % and the residuals
white; a slow second relaxation makes them drift, lowers α below 1 and leaves structured
residuals (the slow regime); the cylinder stiffness makes them drift with residuals still
white — its p is the contact's p times the cylinder's compliance factor 1 + h/Φ at the
plateau height.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import example, given
from hypothesis import strategies as st

from tapgrowth.analysis.fitting import FitResult
from tapgrowth.errors import ParameterError
from tapgrowth.reproduce import ReproduceReport
from tapgrowth.reproduce import fig11_study as m
from tapgrowth.reproduce.base import FigureResult
from tapgrowth.reproduce.checks import COLUMNS

SMALL = m.StudyConfig(
    study_amplitudes=(28e-9, 36e-9, 44e-9),
    posterior_amplitudes=(28e-9, 36e-9, 44e-9),
    n_points=300,
    walkers=16,
    steps=600,
    burn=100,
)
PHI = 20e-9  # the cylinder's diameter, 2R with the default tip radius of 10 nm


@pytest.fixture(scope="module")
def small_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, FigureResult]:
    out = tmp_path_factory.mktemp("fig11_study")
    return out, m.run(out, SMALL)


def _read(path: Path) -> list[dict[str, str]]:
    with path.open(encoding="utf-8", newline="") as fh:
        return list(csv.DictReader(fh))


# ------------------------------------------------------------------- the statistics


@given(
    a=st.floats(1.0, 1e3),
    b=st.floats(-1e-2, 1e-2),
    sig=st.lists(st.floats(0.01, 10.0), min_size=4, max_size=9),
)
@example(a=1.0, b=0.0, sig=[7.0, 0.01, 8.0, 8.5])  # polyfit's covariance 1.2e-9 off
def test_weighted_slope_recovers_a_line_and_matches_numpy(
    a: float, b: float, sig: list[float]
) -> None:
    x = np.arange(len(sig), dtype=float) * 4.0 + 28.0
    s = np.asarray(sig)
    ws = m.weighted_slope(x, a + b * x, s)
    assert ws["slope"] == pytest.approx(b, rel=1e-9, abs=1e-9)
    assert ws["chi2_constant"] == pytest.approx(
        np.sum((b * (x - np.sum(x / s**2) / np.sum(1 / s**2))) ** 2 / s**2), rel=1e-6, abs=1e-9
    )
    # the slope and its standard error against the normal equations solved in exact rational
    # arithmetic (the inputs' doubles taken exactly), and against numpy.polyfit's unscaled
    # covariance (weights 1/σ): polyfit solves a least-squares problem whose conditioning
    # grows with the spread of the weights (σ from 0.01 to 8 put it 1.2e-9 off the exact
    # value), so it is held to 1e-7 and the exact solution to 1e-12
    noisy = a + b * x + s * np.cos(x)
    exact_slope, exact_stderr = _exact_weighted_line(x, noisy, s)
    got = m.weighted_slope(x, noisy, s)
    assert got["slope_stderr"] == pytest.approx(exact_stderr, rel=1e-12)
    assert got["slope"] == pytest.approx(exact_slope, rel=1e-9, abs=1e-12 * exact_stderr)
    _, cov = np.polyfit(x, noisy, 1, w=1.0 / s, cov="unscaled")
    assert got["slope_stderr"] == pytest.approx(math.sqrt(cov[0, 0]), rel=1e-7)
    assert got["slope"] == pytest.approx(np.polyfit(x, noisy, 1, w=1.0 / s)[0], rel=1e-7, abs=1e-9)


def _exact_weighted_line(x: np.ndarray, y: np.ndarray, sigma: np.ndarray) -> tuple[float, float]:
    """Slope and standard error of the weighted line (weights 1/σ²) from the normal equations
    in exact rational arithmetic: b = (S Sxy − Sx Sy)/Δ, σ_b² = S/Δ, Δ = S Sxx − Sx²
    (Bevington & Robinson Eqs. 6.12 and 6.22, written without the means)."""
    from fractions import Fraction

    xs = [Fraction(float(v)) for v in x]
    ys = [Fraction(float(v)) for v in y]
    ws = [1 / Fraction(float(v)) ** 2 for v in sigma]
    s0 = sum(ws)
    sx = sum(w * xi for w, xi in zip(ws, xs, strict=True))
    sy = sum(w * yi for w, yi in zip(ws, ys, strict=True))
    sxx = sum(w * xi * xi for w, xi in zip(ws, xs, strict=True))
    sxy = sum(w * xi * yi for w, xi, yi in zip(ws, xs, ys, strict=True))
    delta = s0 * sxx - sx * sx
    return float((s0 * sxy - sx * sy) / delta), math.sqrt(s0 / delta)


def test_weighted_slope_refuses_bad_input() -> None:
    with pytest.raises(ParameterError, match="≥ 3 points"):
        m.weighted_slope([1.0, 2.0], [1.0, 2.0], [1.0, 1.0])
    with pytest.raises(ParameterError, match="σ must be"):
        m.weighted_slope([1.0, 2.0, 3.0], [1.0, 2.0, 3.0], [1.0, 0.0, 1.0])
    with pytest.raises(ParameterError, match="mean of y is 0"):
        m.weighted_slope([1.0, 2.0, 3.0], [-1.0, 0.0, 1.0], [1.0, 1.0, 1.0])
    with pytest.raises(ParameterError, match="all equal"):
        m.weighted_slope([1.0, 1.0, 1.0], [1.0, 2.0, 3.0], [1.0, 1.0, 1.0])


def _fit_with_residuals(r: np.ndarray, sigma: float = 1e-10) -> FitResult:
    n = r.size
    t = np.linspace(0.0, 1e-2, n)
    z_fit = np.sin(np.pi * t / t[-1]) * 1e-9  # its maximum (the amplitude's minimum) mid-way
    return FitResult(
        model="a11",
        parameters={k: {"value": 1.0, "stderr": 0.1, "vary": True} for k in ("p", "beta", "alpha")},
        reduced_chi2=math.nan,
        n_points=n,
        free_amplitude=30e-9,
        piezo_velocity=400e-9,
        t0=0.0,
        noise=sigma,
        time=t,
        z=z_fit + r * sigma,
        z_fit=z_fit,
    )


def test_residual_statistics_white_noise_and_structure() -> None:
    rng = np.random.default_rng(7)
    n = 4000
    white = m.residual_statistics(_fit_with_residuals(rng.standard_normal(n)))
    # white noise: χ² per point 1 ± √(2/n) on each side, lag-1 autocorrelation 0 ± 1/√n
    assert abs(white["chi2_early"] - 1) < 5 * math.sqrt(2 / (n / 2))
    assert abs(white["chi2_late"] - 1) < 5 * math.sqrt(2 / (n / 2))
    assert abs(white["lag1_sigmas"]) < 4
    r = np.random.default_rng(7).standard_normal(n)
    assert white["reduced_chi2"] == pytest.approx(float(np.sum(r**2)) / (n - 3), rel=1e-12)
    # a slow sine of amplitude √2 (mean square 1): lag-1 autocorrelation cos(2π/period)
    k = np.arange(n)
    slow = m.residual_statistics(_fit_with_residuals(math.sqrt(2) * np.sin(2 * np.pi * k / 400)))
    assert slow["lag1"] == pytest.approx(math.cos(2 * np.pi / 400), abs=2e-3)
    assert slow["chi2_late"] == pytest.approx(1.0, abs=0.02)
    # structure only after the minimum: the late χ² sees it, the early one does not
    late_only = np.where(k > n // 2 + 1, 3.0, 0.0)
    s = m.residual_statistics(_fit_with_residuals(late_only))
    assert s["chi2_early"] == 0.0 and s["chi2_late"] == pytest.approx(9.0, rel=0.01)


# ------------------------------------------------------------------- the polymers


def test_case_parameters_give_the_two_elements() -> None:
    slow = m.CASE_BY_KEY["slow"]
    p = m.case_parameters(slow, 30e-9)
    w, lam, wg = p.polymer.creep_elements()
    total = m.J0_FEXT * (1 + m.SLOW_WEIGHT)
    assert p.polymer.j0_fext == pytest.approx(total)
    # the fast element is the paper's (J0·F_ext, τN), the slow one (w J0·F_ext, r τN)
    assert np.asarray(w) * total == pytest.approx([m.J0_FEXT, m.SLOW_WEIGHT * m.J0_FEXT])
    assert lam == pytest.approx((m.RELAXATION_TIME, m.SLOW_RATIO * m.RELAXATION_TIME))
    assert wg == 0.0
    kv = m.case_parameters(m.CASE_BY_KEY["kv"], 30e-9)
    assert kv.polymer.creep_elements() == ((1.0,), (m.RELAXATION_TIME,), 0.0)
    with pytest.raises(ParameterError, match="slow_ratio"):
        m.case_parameters(m.Case("bad", "bad", 0.5, 0.5), 30e-9)


# ------------------------------------------------------------------- the figure, reduced


def test_reduced_run_writes_its_files(small_run: tuple[Path, FigureResult]) -> None:
    out, res = small_run
    names = {p.name for p in res.data}
    assert names == {
        "fig11_study.csv",
        "fig11_study_residuals.csv",
        "fig11_study_trends.csv",
        "fig11_study_posterior.csv",
        "fig11_study_checks.csv",
    }
    assert res.png.is_file() and res.png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(out.glob(".*.part"))
    study = _read(out / "fig11_study.csv")
    assert len(study) == len(m.CASES) * len(SMALL.study_amplitudes)
    for col in (
        "case",
        "free_amplitude_m",
        "height_max_m",
        "z_max_m",
        "span_s",
        "p",
        "p_stderr",
        "beta",
        "beta_stderr",
        "alpha",
        "alpha_stderr",
        "tau_n",
        "tau_n_stderr",
        "reduced_chi2",
        "chi2_early",
        "chi2_late",
        "lag1",
        "lag1_sigmas",
    ):
        assert col in study[0], col
    post = _read(out / "fig11_study_posterior.csv")
    assert len(post) == len(SMALL.posterior_amplitudes)
    for col in (
        "p_median",
        "p_q16",
        "p_q84",
        "p_q025",
        "p_q975",
        "tau_n_median",
        "converged",
        "aic_a11",
        "aic_kv",
        "bic_a11",
        "bic_kv",
        "delta_aic_kv_minus_a11",
        "preferred",
        "p_lsq",
        "p_lsq_stderr",
        "p_lsq_stderr_onset_held",
    ):
        assert col in post[0], col
    for r in post:  # the quantiles are ordered, τN's those of 1/β
        for n in ("p", "beta", "alpha", "tau_n"):
            q = [float(r[f"{n}_{k}"]) for k in ("q025", "q16", "median", "q84", "q975")]
            assert q == sorted(q)
        assert float(r["tau_n_median"]) == pytest.approx(1 / float(r["beta_median"]), rel=1e-12)
        assert float(r["delta_aic_kv_minus_a11"]) == pytest.approx(
            float(r["aic_kv"]) - float(r["aic_a11"]), abs=1e-4
        )
    trends = _read(out / "fig11_study_trends.csv")
    assert {(t["case"], t["parameter"]) for t in trends} == {
        (c, n) for c in (*(c.key for c in m.CASES), "posterior-kv") for n in ("p", "tau_n", "alpha")
    }
    checks = _read(out / "fig11_study_checks.csv")
    assert tuple(checks[0]) == COLUMNS
    ids = [c["id"] for c in checks]
    assert len(ids) == len(set(ids)) == len(res.checks)
    assert {"fig11s-kv-tauN-slope", "fig11s-posterior-p-trend", "fig11s-comparison"} <= set(ids)
    for c in checks:
        assert c["agrees"] in ("true", "false") and c["note"]
        # the note's first word is the verdict (it once said "agrees" on a failed check)
        assert c["note"].split(" ")[0].startswith("agrees") == (c["agrees"] == "true"), c
    # one Kelvin-Voigt element and the cylinder make no slow regime (docs/paper-notes.md)
    by_id = {c["id"]: c for c in checks}
    for case in ("kv", "cylinder"):
        row = by_id[f"fig11s-{case}-slow-regime"]
        assert row["agrees"] == "false"
        assert row["note"].startswith("disagrees (this polymer makes no slow regime): ≤ 1.5")


def test_study_checks_stay_out_of_paper_checks() -> None:
    from tapgrowth.reproduce import figure_modules

    mods = figure_modules()
    assert "fig11_study" in mods and mods["fig11_study"].SEPARATE_CHECKS is True
    # every other module's checks are paper checks
    assert not any(
        getattr(mod, "SEPARATE_CHECKS", False) for k, mod in mods.items() if k != "fig11_study"
    )


# ------------------------------------------------------------------- the central claim


def _by(out: Path) -> dict[tuple[str, float], dict[str, float]]:
    rows = _read(out / "fig11_study.csv")
    return {
        (r["case"], float(r["free_amplitude_m"])): {
            k: float(v) for k, v in r.items() if k != "case"
        }
        for r in rows
    }


def _trend(out: Path, case: str, name: str) -> dict[str, float]:
    for t in _read(out / "fig11_study_trends.csv"):
        if t["case"] == case and t["parameter"] == name:
            return {k: float(v) for k, v in t.items() if k not in ("case", "parameter")}
    raise KeyError((case, name))


def test_one_element_gives_constant_parameters_and_white_residuals(
    small_run: tuple[Path, FigureResult],
) -> None:
    out, _ = small_run
    rows = _by(out)
    for af in SMALL.study_amplitudes:
        r = rows[("kv", af)]
        # χ² per point within 1 ± 5 √(2/n) for n ≥ 100 points
        assert r["chi2_late"] < 1.0 + 5 * math.sqrt(2 / 100)
        assert abs(r["alpha"] - 1.0) < 0.02
    # Eq. 15's remainder is O(d_c/A_f, (z/A_f)²) ~ 1 %: the drift of p is no larger
    assert abs(_trend(out, "kv", "p")["relative_change"]) < 0.02
    assert abs(_trend(out, "kv", "tau_n")["slope_sigmas"]) < 3.0


def test_slow_element_makes_a_drift_alpha_below_one_and_a_slow_regime(
    small_run: tuple[Path, FigureResult],
) -> None:
    out, _ = small_run
    rows = _by(out)
    af0 = SMALL.study_amplitudes[0]
    assert rows[("slow", af0)]["chi2_late"] > 1.5  # A11 cannot follow the late creep
    assert rows[("slow", af0)]["lag1_sigmas"] > 5  # and the residuals are correlated
    assert all(rows[("slow", af)]["alpha"] < 0.9 for af in SMALL.study_amplitudes)
    tp, tt = _trend(out, "slow", "p"), _trend(out, "slow", "tau_n")
    assert abs(tp["relative_change"]) > 0.03 and abs(tp["slope_sigmas"]) > 3
    assert abs(tt["relative_change"]) > 0.1


def test_cylinder_drifts_by_its_compliance_factor_with_white_residuals(
    small_run: tuple[Path, FigureResult],
) -> None:
    out, _ = small_run
    rows = _by(out)
    for af in SMALL.study_amplitudes:
        cyl, kv = rows[("cylinder", af)], rows[("kv", af)]
        assert cyl["chi2_late"] < 1.0 + 5 * math.sqrt(2 / 100)
        # the compliance at the plateau is J0 (1 + h/Φ) (Sec. IV's contact and column in
        # series): A11's p is the contact's times that factor, on the same noise
        assert cyl["p"] / kv["p"] == pytest.approx(1.0 + cyl["height_max_m"] / PHI, rel=0.01)
    assert _trend(out, "cylinder", "p")["relative_change"] < -0.03


def test_report_shows_the_study_checks_and_paper_checks_csv_does_not(
    full_report: ReproduceReport,
) -> None:
    study_ids = {c.id for c in full_report.checks if c.id.startswith("fig11s-")}
    assert {"fig11s-kv-tauN-slope", "fig11s-posterior-tauN-trend"} <= study_ids
    paper_ids = {r["id"] for r in _read(full_report.checks_csv)}
    assert not paper_ids & study_ids
    assert paper_ids | study_ids == {c.id for c in full_report.checks}
    own = _read(full_report.outdir / "fig11_study_checks.csv")
    assert {r["id"] for r in own} == study_ids
    assert "fig11s-kv-tauN-slope" in full_report.index.read_text(encoding="utf-8")


def test_a_failed_check_says_so() -> None:
    from tapgrowth.reproduce.base import Check

    ok = Check("x", "q", "p", "c", "", "s", True, "agrees: below 2 %")
    assert m._worded(ok) is ok
    bad = m._worded(Check("x", "q", "p", "c", "", "s", False, "agrees: below 2 %"))
    assert bad.note == "disagrees: agreement needs below 2 %" and not bad.agrees
