"""Fig. 11 revisited: which polymer physics makes the Eq. A11 parameters drift with A_f.

The paper fits Eq. A11 to retract curves at A_f = 28-44 nm (M_w = 1890, Sec. IV), finds its
fitted p = (J0 F_ext/π)√(2d_c) and β = 1/τN varying with A_f while α stays constant (Fig. 11),
and a slow regime after the minimum that its model "cannot explain"; it suggests a stiffness
that changes with the protuberance's height (the cylinder of Fig. 5, GΦ → GΦ²/h) or a
heterogeneous, non-Kelvin-Voigt response.

**The study.**  Synthetic retract curves in the Sec. IV regime (J0·F_ext = 20 nm,
τN = 143 µs, d_c = 3 nm, v_p = 400 nm/s, the constants of
:mod:`tapgrowth.reproduce.fig_fits`), made by the cycle map with the exact Kelvin-Voigt step
per cycle (``reading="kelvin-voigt"``, the one growth model that takes a creep spectrum),
for four polymers (:data:`CASES`):

* ``kv``: the paper's single Kelvin-Voigt element (Eq. 9): constant parameters, the control;
* ``slow``: a two-element creep spectrum (generalized Kelvin-Voigt, Tschoegl Eq. 3.4-15),
  the paper's element plus a slow one of :data:`SLOW_RATIO` × τN and :data:`SLOW_WEIGHT` of
  its compliance (:class:`tapgrowth.params.SpectrumPolymer`);
* ``cylinder``: the Kelvin-Voigt element with the compliance of a cylinder of diameter
  Φ = 2R growing with h, (1 + h/Φ)/(GΦ) (Sec. IV, ``stiffness="cylinder"``);
* ``both``: the slow spectrum and the cylinder.

Each curve is sampled like an instrument (600 points to the return of the amplitude, 20
points of lead-in, white noise) and fitted with Eq. A11 as the paper does (p, β, α free,
the onset fitted).  Per case: the weighted straight-line slope of each parameter against
A_f (:func:`weighted_slope`) and the residual structure (:func:`residual_statistics`: χ²
before and after the minimum of the amplitude, the lag-1 autocorrelation of the residuals).

**Fig. 11 revisited.**  Curves of constant parameters made by the continuous Kelvin-Voigt
model (the ``kv`` of the core), with 0.1 nm of noise, at :data:`POSTERIOR_AMPLITUDES`; for
each, the posterior of the A11 parameters (emcee,
:func:`tapgrowth.analysis.inference.sample_posterior`) and the comparison of a11 with kv (AIC,
BIC: :func:`tapgrowth.analysis.comparison.compare_models`).
A trend is the weighted slope of the posterior medians against A_f, each weighted by its 68 %
half-width.

The study's checks are written to ``fig11_study_checks.csv`` (they are statements of this
study about the paper's Fig. 11, not numbers the paper prints) and shown in the report; they
are kept out of ``paper_checks.csv`` (:data:`SEPARATE_CHECKS`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from tapgrowth.errors import ParameterError
from tapgrowth.fileio import atomic_write_bytes
from tapgrowth.reproduce import write_csv
from tapgrowth.reproduce.base import Check, FigureResult
from tapgrowth.reproduce.fig_fits import CUTOFF, J0_FEXT, PIEZO_VELOCITY, RELAXATION_TIME

if TYPE_CHECKING:  # pragma: no cover
    from tapgrowth.analysis.fitting import FitResult
    from tapgrowth.growth import GrowthResult
    from tapgrowth.io.curves import Curve
    from tapgrowth.params import GrowthParameters

__all__ = [
    "CASES",
    "CASE_BY_KEY",
    "CUTOFF",
    "FULL",
    "ID",
    "J0_FEXT",
    "PIEZO_VELOCITY",
    "POSTERIOR_AMPLITUDES",
    "RELAXATION_TIME",
    "REQUIRES",
    "SEPARATE_CHECKS",
    "SLOW_RATIO",
    "SLOW_WEIGHT",
    "STUDY_AMPLITUDES",
    "TITLE",
    "Case",
    "StudyConfig",
    "StudyResult",
    "case_curve",
    "case_parameters",
    "compute",
    "posterior_rows",
    "posterior_trends",
    "residual_statistics",
    "run",
    "study_rows",
    "trend_rows",
    "weighted_slope",
    "write_outputs",
]

ID = "fig11_study"
TITLE = "Fig. 11 revisited: what makes the A11 parameters drift with A_f"

#: the study's checks go to ``fig11_study_checks.csv``, not to ``paper_checks.csv``
SEPARATE_CHECKS = True
#: built on the regime of the optional ``fig_fits`` module: skipped with it
REQUIRES = ("fig_fits",)

FloatArray = NDArray[np.float64]

#: the slow element's retardation time over τN (the issue's range: 10-100)
SLOW_RATIO = 30.0
#: the slow element's compliance over the fast one's
SLOW_WEIGHT = 0.5
#: free amplitudes of the study [m] (the paper's 28-44 nm)
STUDY_AMPLITUDES = (28e-9, 32e-9, 36e-9, 40e-9, 44e-9)
#: free amplitudes of the posterior part [m] (a posterior costs 2-6 s: five keep the figure
#: within its time budget)
POSTERIOR_AMPLITUDES = STUDY_AMPLITUDES
#: a drift is significant beyond this many standard errors of the slope
SIGNIFICANT = 2.0
#: A11 "cannot follow" the curve when its reduced χ² after the minimum exceeds this
SLOW_REGIME_CHI2 = 1.5
#: bins of the residual curve written to the CSV and drawn
RESIDUAL_BINS = 40


@dataclass(frozen=True)
class Case:
    """One polymer of the study."""

    key: str
    label: str
    slow_ratio: float = 0.0
    """Retardation time of the slow element over τN [1] (0: no slow element)."""
    slow_weight: float = 0.0
    """Compliance of the slow element over the fast one's [1] (0: none)."""
    cylinder: bool = False
    """The compliance of a cylinder of diameter Φ = 2R, (1 + h/Φ)/(GΦ) (Sec. IV)."""


CASES: tuple[Case, ...] = (
    Case("kv", "one Kelvin-Voigt element (control)"),
    Case("slow", f"+ slow element ({SLOW_RATIO:g} τN)", SLOW_RATIO, SLOW_WEIGHT),
    Case("cylinder", "cylinder stiffness (1 + h/Φ)", cylinder=True),
    Case("both", "slow element + cylinder", SLOW_RATIO, SLOW_WEIGHT, True),
)
CASE_BY_KEY = {c.key: c for c in CASES}


@dataclass(frozen=True)
class StudyConfig:
    """What :func:`compute` runs (the full figure: :data:`FULL`; tests use smaller ones)."""

    cases: tuple[Case, ...] = CASES
    study_amplitudes: tuple[float, ...] = STUDY_AMPLITUDES
    """A_f of the study curves [m]."""
    study_noise: float = 0.05e-9
    """Noise of the study curves [m] (that of the fig10_11 figure)."""
    posterior_amplitudes: tuple[float, ...] = POSTERIOR_AMPLITUDES
    """A_f of the posterior curves [m]."""
    posterior_noise: float = 0.1e-9
    """Noise of the posterior curves [m]: an amplitude noise floor of tapping-mode levers."""
    n_points: int = 600
    """Samples of each curve to the return of the amplitude [1]."""
    lead: int = 20
    """Samples at A_f before the growth starts [1]."""
    walkers: int = 32
    """emcee walkers [1]."""
    steps: int = 3000
    """Steps per walker [1]."""
    burn: int = 1000
    """Steps discarded as burn-in [1]."""


FULL = StudyConfig()


# ---------------------------------------------------------------------------------- curves


def case_parameters(case: Case, free_amplitude: float) -> GrowthParameters:
    """The growth parameters of ``case`` at A_f [m]: the fast element is the paper's
    (J0·F_ext, τN); the slow element adds ``slow_weight`` × J0·F_ext at ``slow_ratio`` × τN.

    A :class:`~tapgrowth.params.SpectrumPolymer` is scaled to the equilibrium compliance
    (``j0_fext``) and the mean retardation time Σ J_i λ_i / Σ J_i (``relaxation_time``), so
    J0·F_ext(1 + w) and τN(1 + w r)/(1 + w) give the elements (J0·F_ext, τN) and
    (w J0·F_ext, r τN)."""
    from tapgrowth.materials import CreepSpectrum
    from tapgrowth.params import GrowthParameters, SpectrumPolymer

    p = GrowthParameters().replace(
        j0_fext=J0_FEXT,
        relaxation_time=RELAXATION_TIME,
        cutoff_distance=CUTOFF,
        piezo_velocity=PIEZO_VELOCITY,
        free_amplitude=free_amplitude,
    )
    if case.slow_weight <= 0.0:
        return p
    if case.slow_ratio <= 1.0:
        raise ParameterError(f"slow_ratio = {case.slow_ratio!r}: must be > 1 (a slower element)")
    w, r = case.slow_weight, case.slow_ratio
    polymer = SpectrumPolymer(
        j0_fext=J0_FEXT * (1.0 + w),
        relaxation_time=RELAXATION_TIME * (1.0 + w * r) / (1.0 + w),
        spectrum=CreepSpectrum((1.0, w), (1.0, r)),
    )
    return dataclasses.replace(p, polymer=polymer)


def case_curve(
    case: Case, free_amplitude: float, *, noise: float, seed: int, n_points: int, lead: int
) -> tuple[GrowthResult, Curve]:
    """The map's trajectory for ``case`` at A_f (to the return of the amplitude) and the
    synthetic curve sampled from it."""
    from tapgrowth.analysis.synthetic import curve_from_result
    from tapgrowth.growth import simulate

    r = simulate(
        case_parameters(case, free_amplitude),
        "map",
        reading="kelvin-voigt",
        stiffness="cylinder" if case.cylinder else "contact",
    )
    c = curve_from_result(
        r,
        n_points=n_points,
        duration=float(r.time[-1]),
        noise=noise,
        seed=seed,
        lead=lead,
        label=f"{case.key} A_f={free_amplitude * 1e9:.0f}nm",
    )
    return r, c


# ------------------------------------------------------------------------------ statistics


def weighted_slope(
    x: Sequence[float] | FloatArray,
    y: Sequence[float] | FloatArray,
    sigma: Sequence[float] | FloatArray,
) -> dict[str, float]:
    """The weighted least-squares line y = a + b x, weights 1/σ² (Bevington & Robinson,
    *Data Reduction and Error Analysis*, Eqs. 6.12-6.22):

    b = Σw(x − x̄)(y − ȳ) / Σw(x − x̄)², σ_b = 1/√(Σw(x − x̄)²), x̄, ȳ the weighted means;
    ``chi2_constant`` = Σw(y − ȳ)² is the χ² of a constant (ν = n − 1 degrees of freedom).

    Returns ``slope``, ``slope_stderr``, ``slope_sigmas`` (b/σ_b), ``mean`` (ȳ),
    ``relative_change`` (b (x_max − x_min)/ȳ), ``chi2_constant``, ``dof``.
    """
    xa = np.asarray(x, dtype=np.float64)
    ya = np.asarray(y, dtype=np.float64)
    sa = np.asarray(sigma, dtype=np.float64)
    if not (xa.shape == ya.shape == sa.shape) or xa.size < 3:
        raise ParameterError(f"weighted_slope: need ≥ 3 points of equal shape, got {xa.shape}")
    if not (np.all(np.isfinite(sa)) and np.all(sa > 0)):
        raise ParameterError(f"weighted_slope: σ must be finite and > 0, got {sa.tolist()}")
    w = 1.0 / sa**2
    xm = float(np.sum(w * xa) / np.sum(w))
    ym = float(np.sum(w * ya) / np.sum(w))
    sxx = float(np.sum(w * (xa - xm) ** 2))
    if sxx <= 0.0:
        raise ParameterError("weighted_slope: the x values are all equal")
    if ym == 0.0:
        raise ParameterError("weighted_slope: the weighted mean of y is 0, no relative change")
    b = float(np.sum(w * (xa - xm) * (ya - ym)) / sxx)
    sb = 1.0 / math.sqrt(sxx)
    return {
        "slope": b,
        "slope_stderr": sb,
        "slope_sigmas": b / sb,
        "mean": ym,
        "relative_change": b * float(np.max(xa) - np.min(xa)) / ym,
        "chi2_constant": float(np.sum(w * (ya - ym) ** 2)),
        "dof": float(xa.size - 1),
    }


def residual_statistics(fit: FitResult) -> dict[str, float]:
    """Structure of the normalised residuals r_i = (z_i − z_fit,i)/σ of a fit.

    ``reduced_chi2`` Σr²/(n − k); ``chi2_early`` / ``chi2_late``: the mean r² of the points
    before / after the minimum of the fitted amplitude (its maximum z), each ≈ 1 for a model
    that follows the curve within the noise; ``lag1``: the lag-1 autocorrelation
    Σ r_i r_{i+1} / Σ r_i², ≈ 0 ± 1/√n for white noise (Box & Jenkins, *Time Series
    Analysis*, Sec. 2.1.6), and ``lag1_sigmas`` = lag1 √n."""
    r = np.asarray(fit.residuals / fit.noise, dtype=np.float64)
    k = sum(1 for v in fit.parameters.values() if v["vary"])
    n = r.size
    i_min = int(np.argmax(fit.z_fit))
    early, late = r[: i_min + 1], r[i_min + 1 :]
    lag1 = float(np.sum(r[1:] * r[:-1]) / np.sum(r**2))
    return {
        "reduced_chi2": float(np.sum(r**2) / max(n - k, 1)),
        "chi2_early": float(np.mean(early**2)) if early.size else math.nan,
        "chi2_late": float(np.mean(late**2)) if late.size else math.nan,
        "lag1": lag1,
        "lag1_sigmas": lag1 * math.sqrt(n),
        "time_of_min_s": float(fit.time[i_min]),
    }


def _binned(t: FloatArray, r: FloatArray, bins: int) -> tuple[FloatArray, FloatArray]:
    edges = np.linspace(float(t[0]), float(t[-1]), bins + 1)
    idx = np.clip(np.searchsorted(edges, t, side="right") - 1, 0, bins - 1)
    counts = np.bincount(idx, minlength=bins)
    keep = counts > 0
    tm = np.bincount(idx, weights=t, minlength=bins)[keep] / counts[keep]
    rm = np.bincount(idx, weights=r, minlength=bins)[keep] / counts[keep]
    return tm, rm


# ------------------------------------------------------------------------------- the runs


A11_NAMES = ("p", "beta", "alpha")


def _a11_row(fit: FitResult) -> dict[str, float]:
    out: dict[str, float] = {}
    for n in A11_NAMES:
        out[n] = fit.value(n)
        out[f"{n}_stderr"] = fit.stderr(n)
    out["tau_n"] = 1.0 / out["beta"]
    out["tau_n_stderr"] = out["beta_stderr"] / out["beta"] ** 2
    return out


def study_rows(
    config: StudyConfig = FULL,
) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """The study: per (case, A_f) one row (A11 fit, residual statistics, the trajectory's
    maximum height and z, the curve's span), and the binned residuals of every curve."""
    from tapgrowth.analysis.fitting import fit_curve

    rows: list[dict[str, Any]] = []
    resid: list[dict[str, Any]] = []
    for case in config.cases:
        for k, af in enumerate(config.study_amplitudes):
            r, c = case_curve(
                case,
                af,
                noise=config.study_noise,
                seed=2000 + k,  # the same noise at each A_f in every case
                n_points=config.n_points,
                lead=config.lead,
            )
            fit = fit_curve(c, "a11")
            st = residual_statistics(fit)
            rows.append(
                {
                    "case": case.key,
                    "free_amplitude_m": af,
                    "height_max_m": float(np.max(r.height)),
                    "z_max_m": float(np.max(r.z)),
                    "span_s": float(r.time[-1]),
                    **_a11_row(fit),
                    **st,
                }
            )
            tm, rm = _binned(fit.time, fit.residuals, RESIDUAL_BINS)
            for a, b in zip(tm, rm, strict=True):
                resid.append(
                    {"case": case.key, "free_amplitude_m": af, "time_s": a, "residual_m": b}
                )
    return rows, resid


def trend_rows(
    rows: Sequence[Mapping[str, Any]], x: str = "free_amplitude_m", column: str = "case"
) -> list[dict[str, Any]]:
    """Per group of ``column`` and per A11 parameter (p, τN, α): :func:`weighted_slope` of the
    parameter against A_f with its standard errors as σ."""
    out: list[dict[str, Any]] = []
    groups = list(dict.fromkeys(str(r[column]) for r in rows))
    for g in groups:
        sub = [r for r in rows if str(r[column]) == g]
        for name in ("p", "tau_n", "alpha"):
            ws = weighted_slope(
                [float(r[x]) for r in sub],
                [float(r[name]) for r in sub],
                [float(r[f"{name}_stderr"]) for r in sub],
            )
            out.append({column: g, "parameter": name, **ws})
    return out


def posterior_rows(config: StudyConfig = FULL) -> list[dict[str, Any]]:
    """Fig. 11 revisited: per A_f a continuous Kelvin-Voigt curve of constant parameters, the
    a11/kv comparison (least squares, d_c fixed at its true value) and the A11 posterior."""
    from tapgrowth.analysis.comparison import compare_models
    from tapgrowth.analysis.inference import sample_posterior
    from tapgrowth.analysis.synthetic import curve_from_result
    from tapgrowth.growth import simulate

    base = case_parameters(CASES[0], config.posterior_amplitudes[0])
    out: list[dict[str, Any]] = []
    for k, af in enumerate(config.posterior_amplitudes):
        r = simulate(base.replace(free_amplitude=af), "kv")
        c = curve_from_result(
            r,
            n_points=config.n_points,
            duration=float(r.time[-1]),
            noise=config.posterior_noise,
            seed=3000 + k,
            lead=config.lead,
            label=f"A_f={af * 1e9:.0f}nm",
        )
        cmp = compare_models(c, ("a11", "kv"), fix={"cutoff_distance": CUTOFF})
        fit = cmp.fits["a11"]
        post = sample_posterior(
            c,
            "a11",
            fit=fit,
            walkers=config.walkers,
            steps=config.steps,
            burn=config.burn,
            seed=k,
            # the sampler these rows were made with (issue 18 kept them byte for byte; every
            # run converged with it: τ 28-36 steps, 2000 kept)
            sampler="native",
        )
        q = post.quantiles()
        row: dict[str, Any] = {"free_amplitude_m": af}
        for n in A11_NAMES:
            row[f"{n}_lsq"] = fit.value(n)
            row[f"{n}_lsq_stderr"] = fit.stderr(n)
            for qn in ("q025", "q16", "median", "q84", "q975"):
                row[f"{n}_{qn}"] = q[n][qn]
            row[f"{n}_halfwidth68"] = 0.5 * (q[n]["q84"] - q[n]["q16"])
            row[f"{n}_autocorr_steps"] = post.autocorr_time[n]
            row[f"{n}_rhat"] = post.rhat[n]
        # τN = 1/β is monotonic: its quantiles are those of β inverted, in reverse order
        qb = q["beta"]
        row["tau_n_q025"], row["tau_n_q16"] = 1.0 / qb["q975"], 1.0 / qb["q84"]
        row["tau_n_median"] = 1.0 / qb["median"]
        row["tau_n_q84"], row["tau_n_q975"] = 1.0 / qb["q16"], 1.0 / qb["q025"]
        row["tau_n_halfwidth68"] = 0.5 * (row["tau_n_q84"] - row["tau_n_q16"])
        row["converged"] = bool(post.converged)
        row["acceptance_fraction"] = post.acceptance_fraction
        crit = {str(x["model"]): x for x in cmp.rows}
        row["aic_a11"] = float(crit["a11"]["aic"])
        row["aic_kv"] = float(crit["kv"]["aic"])
        row["bic_a11"] = float(crit["a11"]["bic"])
        row["bic_kv"] = float(crit["kv"]["bic"])
        row["delta_aic_kv_minus_a11"] = row["aic_kv"] - row["aic_a11"]
        row["delta_bic_kv_minus_a11"] = row["bic_kv"] - row["bic_a11"]
        row["preferred"] = cmp.preferred
        row["equivalent"] = "+".join(cmp.equivalent)
        row["reduced_chi2_a11"] = fit.reduced_chi2
        if k == 0:  # the least-squares σ with the onset held (as the posterior conditions on it)
            held = _held_onset_stderr(c, fit)
            for n in A11_NAMES:
                row[f"{n}_lsq_stderr_onset_held"] = held[n]
        else:
            for n in A11_NAMES:
                row[f"{n}_lsq_stderr_onset_held"] = math.nan
        out.append(row)
    return out


def _held_onset_stderr(curve: Curve, fit: FitResult) -> dict[str, float]:
    from tapgrowth.analysis.fitting import fit_curve

    f = fit_curve(curve, "a11", t0=fit.t0, start={n: fit.value(n) for n in A11_NAMES})
    return {n: f.stderr(n) for n in A11_NAMES}


def posterior_trends(rows: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """:func:`weighted_slope` of the posterior medians of p, τN and α against A_f, each
    weighted by its 68 % half-width."""
    out: list[dict[str, Any]] = []
    x = [float(r["free_amplitude_m"]) for r in rows]
    for name in ("p", "tau_n", "alpha"):
        ws = weighted_slope(
            x,
            [float(r[f"{name}_median"]) for r in rows],
            [float(r[f"{name}_halfwidth68"]) for r in rows],
        )
        out.append({"case": "posterior-kv", "parameter": name, **ws})
    return out


@dataclass(frozen=True)
class StudyResult:
    """Everything :func:`compute` made (rows of the CSVs)."""

    study: list[dict[str, Any]]
    residuals: list[dict[str, Any]]
    trends: list[dict[str, Any]]
    posteriors: list[dict[str, Any]]
    posterior_trends: list[dict[str, Any]]
    truth: dict[str, float] = field(default_factory=dict)


def compute(config: StudyConfig = FULL) -> StudyResult:
    """Run the study and the posterior part."""
    study, resid = study_rows(config)
    posts = posterior_rows(config)
    return StudyResult(
        study=study,
        residuals=resid,
        trends=trend_rows(study),
        posteriors=posts,
        posterior_trends=posterior_trends(posts),
        truth={
            "p": J0_FEXT / math.pi * math.sqrt(2.0 * CUTOFF),
            "tau_n": RELAXATION_TIME,
            "beta": 1.0 / RELAXATION_TIME,
            "alpha": 1.0,
        },
    )


# ---------------------------------------------------------------------------------- output


def _columns(rows: Sequence[Mapping[str, Any]]) -> dict[str, list[Any]]:
    names = list(rows[0])
    return {n: [r[n] for r in rows] for n in names}


def _trend(res: StudyResult, case: str, name: str) -> dict[str, Any]:
    for t in (*res.trends, *res.posterior_trends):
        if t["case"] == case and t["parameter"] == name:
            return t
    raise KeyError((case, name))


def _rows(res: StudyResult, case: str) -> list[dict[str, Any]]:
    return [r for r in res.study if r["case"] == case]


def _checks(res: StudyResult) -> tuple[Check, ...]:
    keys = {r["case"] for r in res.study}
    checks: list[Check] = []

    def fmt(t: Mapping[str, Any]) -> str:
        return f"{100 * t['relative_change']:+.1f} % ({t['slope_sigmas']:+.1f} σ)"

    if "kv" in keys:
        tk, pk = _trend(res, "kv", "tau_n"), _trend(res, "kv", "p")
        checks.append(
            Check(
                "fig11s-kv-tauN-slope",
                "constant parameters (one KV element): change of A11 τN over A_f, slope in σ",
                "constant if Eq. A11 holds (Sec. IV); varies in Fig. 11",
                fmt(tk),
                "",
                "Fig. 11(b)",
                abs(tk["slope_sigmas"]) < SIGNIFICANT,
                f"agrees: slope within {SIGNIFICANT:g} σ of 0 (no drift from the linearisation)",
            )
        )
        checks.append(
            Check(
                "fig11s-kv-p-slope",
                "constant parameters (one KV element): change of A11 p over A_f, slope in σ",
                "constant if Eq. A11 holds (Sec. IV); varies in Fig. 11",
                fmt(pk),
                "",
                "Fig. 11(a)",
                abs(pk["relative_change"]) < 0.02,
                "agrees: below 2 % over 28-44 nm (the O(z/A_f) remainder of Eq. 15); "
                "the slope in σ shows whether the linearisation's bias is resolved",
            )
        )
    for c in ("kv", "slow", "cylinder", "both"):
        if c not in keys:
            continue
        rs = _rows(res, c)
        late = max(float(r["chi2_late"]) for r in rs)
        early = max(float(r["chi2_early"]) for r in rs)
        checks.append(
            Check(
                f"fig11s-{c}-slow-regime",
                f"{c}: largest χ² per point of A11 after the minimum (before: smallest)",
                "a slow regime after the minimum the model cannot follow (Sec. IV)",
                f"{late:.2f} (before: {early:.2f})",
                "1",
                "Sec. IV",
                late > SLOW_REGIME_CHI2,
                (
                    f"agrees (this polymer makes a slow regime): > {SLOW_REGIME_CHI2:g}"
                    if late > SLOW_REGIME_CHI2
                    else f"disagrees (this polymer makes no slow regime): ≤ {SLOW_REGIME_CHI2:g}"
                )
                + "; residuals within the noise give 1",
            )
        )
    for c in ("slow", "both"):
        if c not in keys:
            continue
        rs = _rows(res, c)
        alphas = [float(r["alpha"]) for r in rs]
        checks.append(
            Check(
                f"fig11s-{c}-alpha",
                f"{c}: fitted α over A_f (true observed velocity v_p: α = 1)",
                "α constant, < 1: 0.25(2), 0.53(2), 0.50(1)",
                f"{min(alphas):.3f}-{max(alphas):.3f}",
                "1",
                "Fig. 11 caption",
                max(alphas) < 0.95 and max(alphas) - min(alphas) < 0.05,
                "agrees: α < 0.95 and constant within 0.05 although the sample moves at v_p: "
                "a slow relaxation lowers the fitted α",
            )
        )
    for c in ("slow", "cylinder", "both"):
        if c not in keys:
            continue
        tp, tt = _trend(res, c, "p"), _trend(res, c, "tau_n")
        sig = max(abs(tp["slope_sigmas"]), abs(tt["slope_sigmas"]))
        checks.append(
            Check(
                f"fig11s-{c}-drift",
                f"{c}: change of A11 p and τN over A_f",
                "varies with A_f (Fig. 11)",
                f"p {fmt(tp)}, τN {fmt(tt)}",
                "",
                "Fig. 11",
                sig > 3.0 and max(abs(tp["relative_change"]), abs(tt["relative_change"])) > 0.03,
                "agrees: a slope beyond 3 σ and a change above 3 % (three times the "
                "linearisation's own, case kv)",
            )
        )
    if res.posteriors:
        n_conv = sum(1 for r in res.posteriors if r["converged"])
        n = len(res.posteriors)
        tt, tp = _trend(res, "posterior-kv", "tau_n"), _trend(res, "posterior-kv", "p")
        checks.append(
            Check(
                "fig11s-posterior-tauN-trend",
                "constant parameters, 0.1 nm noise: change of the A11 posterior median of τN "
                "over A_f, slope in σ",
                "varies with A_f (Fig. 11(b))",
                f"{fmt(tt)}; {n_conv}/{n} posteriors converged",
                "",
                "Fig. 11(b)",
                abs(tt["slope_sigmas"]) < SIGNIFICANT and n_conv == n,
                f"agrees: no trend (|slope| < {SIGNIFICANT:g} σ of the posterior 68 % "
                "half-widths) and every posterior converged",
            )
        )
        checks.append(
            Check(
                "fig11s-posterior-p-trend",
                "constant parameters, 0.1 nm noise: change of the A11 posterior median of p "
                "over A_f, slope in σ",
                "varies with A_f (Fig. 11(a))",
                f"{fmt(tp)}; {n_conv}/{n} posteriors converged",
                "",
                "Fig. 11(a)",
                abs(tp["relative_change"]) < 0.02 and n_conv == n,
                "agrees: below 2 % over the range, the size of the O(z/A_f) remainder of "
                "Eq. 15; beyond 2 σ it is the linearisation's own trend, resolved by the data",
            )
        )
        kv_wins = sum(1 for r in res.posteriors if r["preferred"] == "kv")
        dmin = min(float(r["delta_aic_kv_minus_a11"]) for r in res.posteriors)
        dmax = max(float(r["delta_aic_kv_minus_a11"]) for r in res.posteriors)
        checks.append(
            Check(
                "fig11s-comparison",
                "constant parameters: curves on which kv is preferred over a11 (AIC)",
                "Eq. A11 fits the curves (Fig. 10)",
                f"{kv_wins}/{n} (AIC_kv − AIC_a11 = {dmin:+.2f} … {dmax:+.2f})",
                "",
                "Fig. 10",
                kv_wins == 0,
                "agrees: a11 preferred or equivalent on every curve (ΔAIC < 2 is no evidence)",
            )
        )
        r0 = res.posteriors[0]
        ratios = [
            float(r0[f"{m}_lsq_stderr_onset_held"]) / float(r0[f"{m}_halfwidth68"])
            for m in A11_NAMES
        ]
        checks.append(
            Check(
                "fig11s-lsq-vs-mcmc",
                f"A_f = {r0['free_amplitude_m'] * 1e9:.0f} nm: least-squares σ (onset held) "
                "over the posterior 68 % half-width, p, β, α",
                "not in paper",
                ", ".join(f"{x:.2f}" for x in ratios),
                "1",
                "Fig. 11",
                all(0.8 < x < 1.25 for x in ratios),
                "agrees: within 0.8-1.25 (the posterior is nearly Gaussian)",
            )
        )
    return tuple(_worded(c) for c in checks)


def _worded(check: Check) -> Check:
    """``check`` with a note that starts with its verdict: a note written as ``"agrees: the
    criterion"`` becomes ``"disagrees: agreement needs the criterion"`` when the check fails
    (the criterion is stated either way)."""
    head = "agrees: "
    if check.agrees or not check.note.startswith(head):
        return check
    return dataclasses.replace(
        check, note="disagrees: agreement needs " + check.note.removeprefix(head)
    )


def _verdict(res: StudyResult) -> str:
    parts = []
    for c in ("kv", "slow", "cylinder", "both"):
        rs = _rows(res, c)
        if not rs:
            continue
        tp, tt = _trend(res, c, "p"), _trend(res, c, "tau_n")
        late = max(float(r["chi2_late"]) for r in rs)
        a = [float(r["alpha"]) for r in rs]
        parts.append(
            f"{c}: p {100 * tp['relative_change']:+.1f} %, "
            f"τN {100 * tt['relative_change']:+.1f} %, "
            f"α {min(a):.2f}-{max(a):.2f}, χ² after the minimum ≤ {late:.1f}"
        )
    return "; ".join(parts)


def _features(checks: Sequence[Check]) -> str:
    """``"kv: none; slow: drift, α < 1, slow regime; ..."`` from the agreeing checks."""
    ok = {c.id for c in checks if c.agrees}
    out = []
    for c in ("kv", "slow", "cylinder", "both"):
        if f"fig11s-{c}-slow-regime" not in {x.id for x in checks}:
            continue
        f = [
            label
            for suffix, label in (
                ("drift", "drift"),
                ("alpha", "α < 1"),
                ("slow-regime", "slow regime"),
            )
            if f"fig11s-{c}-{suffix}" in ok
        ]
        out.append(f"{c}: {', '.join(f) if f else 'none'}")
    return "; ".join(out)


def write_outputs(outdir: Path, res: StudyResult) -> FigureResult:
    """Write the CSVs, the checks and the PNG of ``res`` into ``outdir``."""
    from tapgrowth.plotting import render_png
    from tapgrowth.plotting.fig11 import figure_fig11_study
    from tapgrowth.reproduce.checks import write_checks

    outdir = Path(outdir)
    checks = _checks(res)
    fig = figure_fig11_study(res.study, res.residuals, res.posteriors, res.truth)
    png_bytes = render_png(fig)
    data = [
        write_csv(outdir / f"{ID}.csv", _columns(res.study)),
        write_csv(outdir / f"{ID}_residuals.csv", _columns(res.residuals)),
        write_csv(outdir / f"{ID}_trends.csv", _columns([*res.trends, *res.posterior_trends])),
    ]
    if res.posteriors:
        data.append(write_csv(outdir / f"{ID}_posterior.csv", _columns(res.posteriors)))
    data.append(write_checks(outdir / f"{ID}_checks.csv", checks))
    png = atomic_write_bytes(outdir / f"{ID}.png", png_bytes)
    pt = {t["parameter"]: t for t in res.posterior_trends}
    post_txt = ""
    if pt:
        post_txt = (
            " Bottom: curves of constant parameters from the continuous Kelvin-Voigt model "
            "(0.1 nm noise), A11 posterior medians with 68/95 % intervals: p changes by "
            f"{100 * pt['p']['relative_change']:+.2f} % ({pt['p']['slope_sigmas']:+.1f} σ), "
            f"τN by {100 * pt['tau_n']['relative_change']:+.2f} % "
            f"({pt['tau_n']['slope_sigmas']:+.1f} σ) "
            "over the range; AIC_kv − AIC_a11 per curve (right)."
        )
    caption = (
        "Synthetic Sec. IV curves (J0·F_ext = 20 nm, τN = 143 µs, d_c = 3 nm, v_p = 400 nm/s; "
        "the map with the exact Kelvin-Voigt step) for four polymers, fitted with Eq. A11: "
        f"{_verdict(res)} (changes over the A_f range from the weighted slope; slow element: "
        f"{SLOW_WEIGHT:g} × the compliance at {SLOW_RATIO:g} τN). The paper's three features "
        f"(a drift above 3 %, α < 0.95 and constant, χ² per point above {SLOW_REGIME_CHI2:g} "
        f"after the minimum: a slow regime) by case: {_features(checks)}." + post_txt
    )
    return FigureResult(
        id=ID,
        title=TITLE,
        caption=caption,
        png=png,
        data=tuple(data),
        checks=checks,
        parameters={
            "J0_Fext": "20 nm",
            "tau_N": "143 us",
            "d_c": "3 nm",
            "v_p": "400 nm/s",
            "slow element": f"{SLOW_WEIGHT:g} J0, {SLOW_RATIO:g} tau_N",
            "cylinder": "Phi = 2R = 20 nm",
            "noise": "0.05 nm (study), 0.1 nm (posteriors)",
            "mcmc": f"{FULL.walkers} walkers x {FULL.steps} steps, burn {FULL.burn}",
        },
    )


def run(outdir: Path, config: StudyConfig = FULL) -> FigureResult:
    """Compute (:func:`compute`), then write the PNG and the CSVs atomically."""
    return write_outputs(Path(outdir), compute(config))
