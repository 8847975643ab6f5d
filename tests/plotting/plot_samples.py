"""One small, real input for every ``plot_*`` function of :mod:`tapgrowth.plotting`.

``SAMPLES[name]()`` returns ``(args, kwargs)`` for the call ``plot_<name>(*args, ax=...,
**kwargs)``.  The inputs are the package's own objects (a simulated growth result, a fitted
curve, a time-domain approach-retract curve, a sampled posterior...), made as small as they
can be; the reproduce panels get arrays of the shape their figures pass.  A new ``plot_*``
function without an entry here fails ``test_every_plot_function_has_a_sample``: add one.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import cache
from typing import Any

import numpy as np

Call = tuple[tuple[Any, ...], dict[str, Any]]

AF, VP = 36e-9, 400e-9
TRUE = {"p": 20e-9 / math.pi * math.sqrt(2 * 3e-9), "beta": 1 / 143e-6, "alpha": 1.0}
DURATION, N_POINTS, LEAD = 0.0068, 200, 10
T0 = LEAD * DURATION / (N_POINTS - 1)


@cache
def curve() -> Any:
    """A synthetic Eq. A11 retraction curve (the paper's Sec. IV regime), with noise."""
    from tapgrowth.analysis.fitting import model_z
    from tapgrowth.analysis.synthetic import curve_from_function

    return curve_from_function(
        lambda t: model_z("a11", t, TRUE, AF, VP),
        AF,
        VP,
        DURATION,
        n_points=N_POINTS,
        noise=0.05e-9,
        seed=1,
        lead=LEAD,
    )


@cache
def fit() -> Any:
    from tapgrowth.analysis.fitting import fit_curve

    return fit_curve(curve(), "a11")


@cache
def posterior() -> Any:
    from tapgrowth.analysis.inference import sample_posterior

    return sample_posterior(curve(), "a11", t0=T0, walkers=8, steps=40, burn=10, seed=1)


@cache
def system() -> Any:
    from tapgrowth.dynamics import Numerics, TappingSystem

    return TappingSystem(
        free_amplitude=10e-9, numerics=Numerics(steps_per_period=64, periods_per_point=100)
    )


@cache
def approach_retract_curve() -> Any:
    from tapgrowth.dynamics import approach_retract

    return approach_retract(system(), 14e-9, 8e-9, 1e-9)


def _fit_table() -> Any:
    import pandas as pd

    return pd.DataFrame(
        {
            "free_amplitude": [28e-9, 32e-9, 36e-9],
            "p": [5.0e-13, 4.9e-13, 4.95e-13],
            "p_stderr": [1e-15, 1e-15, 2e-15],
            "model": ["a11", "a11", "a11"],
            "status": ["ok", "ok", "ok"],
        }
    )


def _fig10_11_table() -> Any:
    import pandas as pd

    af = np.array([28e-9, 32e-9, 36e-9])
    cols: dict[str, Any] = {"free_amplitude_m": af}
    for model in ("a11", "kv"):
        for name, col, value in (
            ("p", "p_m1.5", 4.9e-13),
            ("beta", "beta_per_s", 7.0e3),
            ("alpha", "alpha", 1.0),
        ):
            cols[f"{model}_{col}"] = value * (1 + 0.01 * np.arange(3))
            cols[f"{model}_{name}_stderr"] = value * 0.005 * np.ones(3)
    return pd.DataFrame(cols)


def _batch_map() -> Any:
    import xarray as xr

    x, y = np.array([0.0, 50e-9, 100e-9]), np.array([0.0, 50e-9])
    values = np.array([[1.0, 2.0, np.nan], [3.0, 4.0, 5.0]]) * 1e-13
    return xr.Dataset(
        {"p": (("y", "x"), values, {"units": "m^1.5"})},
        coords={"x": ("x", x, {"units": "m"}), "y": ("y", y, {"units": "m"})},
    )


def _sweep() -> Any:
    import xarray as xr

    af = np.array([8e-9, 10e-9, 12e-9])
    j0f = np.array([5e-9, 15e-9])
    return xr.Dataset(
        {
            "min_amplitude": (
                ("free_amplitude", "j0_fext"),
                np.outer(af, [0.8, 0.4]),
                {"units": "m"},
            ),
            "collapsed": (("free_amplitude", "j0_fext"), np.array([[0, 1], [0, 1], [0, 0]], bool)),
        },
        coords={
            "free_amplitude": ("free_amplitude", af, {"units": "m"}),
            "j0_fext": ("j0_fext", j0f, {"units": "m"}),
        },
    )


def _model_curves() -> Call:
    from tapgrowth.plotting.panels import ModelCurve

    x = np.linspace(0.0, 10e-9, 50)
    y = 10e-9 - 4e-9 * np.exp(-x / 1e-9)
    return (
        [ModelCurve(x, y, "kv", "continuous KV"), ModelCurve(x, y / 2, "map-literal", None, True)],
    ), {}


def _rates() -> Call:
    from tapgrowth.plotting.panels import RateSeries

    af = np.linspace(5e-9, 44e-9, 10)
    col = af < 10e-9
    return (
        [
            RateSeries(af, 1e-4 * (5e-9 / af), "kv", "continuous KV", col),
            RateSeries(af, 2e-5 * (5e-9 / af), "map-elapsed", "map", col, marker="o"),
        ],
    ), {"band": (3e-6, 15e-6, "paper")}


def _collapse() -> Any:
    from tapgrowth.plotting.panels import CollapseMaps

    af = np.linspace(4e-9, 44e-9, 6)
    j0f = np.linspace(1e-9, 40e-9, 5)
    jj, aa = np.meshgrid(j0f, af, indexing="ij")
    return CollapseMaps(
        af,
        j0f,
        {"kv": jj > aa, "map-literal": np.ones(jj.shape, bool), "linear": jj > 2 * aa},
        [("kv", "continuous KV"), ("map-literal", "literal"), ("linear", "linearized")],
        (af[:2], 6 * af[:2]),
        [(10e-9, 15e-9, "Fig. 7"), (15e-9, 14e-9, "")],
    )


@cache
def _fig6() -> dict[str, Any]:
    """The entries of ``tapgrowth.reproduce.fig6.compute()`` that its panels read, small."""
    period = 1 / 292.57e3
    t = np.linspace(-1.5, 1.5, 301) * period
    phase = 2 * np.pi * t / period
    f_contact = 3.1e-9
    force = f_contact / (1 + 40 * (1 - np.cos(phase))) ** 2
    pulse = (np.cos(phase) > np.cos(np.pi * 0.25)).astype(float)
    d: dict[str, Any] = {
        "t": t,
        "period": period,
        "force_exact": force,
        "pulse": pulse,
        "f_contact": f_contact,
        "static_rect": 0.25 * f_contact,
        "static_exact": float(np.mean(force)),
        "n_terms_shown": (10, 100),
        "conv_n": np.array([1, 10, 100]),
        "conv_centred": np.array([0.6, 0.2, 0.06]),
        "conv_printed": np.array([0.6, 0.7, 0.7]),
        "coef_n": np.arange(5),
        "coef_centred": np.array([0.25, 0.45, 0.32, 0.15, 0.0]),
        "coef_printed": np.array([0.25, 0.32, 0.0, -0.1, 0.0]),
        "coef_exact": np.array([0.05, 0.09, 0.08, 0.07, 0.06]),
        "static_runs": {
            "kv": (np.linspace(0, 1.5e-3, 20), np.linspace(0.78e-9, 1.1e-9, 20), "continuous KV")
        },
    }
    for key in ("centred", "printed"):
        for n in (10, 100):
            d[f"series_{key}_{n}"] = pulse * (0.5 if key == "printed" else 1.0)
    return d


def _fits() -> Call:
    t = np.linspace(0, 5e-3, 40)
    a = AF - 2e-9 * np.exp(-t / 1e-3)
    return ([(AF, t, a + 1e-11 * np.sin(t * 1e4), a)],), {}


def _dip_depth() -> Call:
    af = np.array([8e-9, 10e-9, 15e-9])
    summary = {
        "free_amplitude_m": af,
        "sim_min_amplitude_m": af * 0.4,
        "kv_rectangular_min_amplitude_m": af * 0.5,
        "map_elapsed_min_amplitude_m": af * 0.6,
    }
    return (summary,), {}


def _growth_result() -> Call:
    from tapgrowth import GrowthParameters
    from tapgrowth.growth import simulate

    return (simulate(GrowthParameters.from_flat(free_amplitude=8e-9), "linear"),), {}


def _ramp() -> Call:
    from tapgrowth.dynamics import ramp

    s = system()
    return (ramp(s, 100e-9, 1e-3, 30 * s.cantilever.period),), {}


def _branches() -> Call:
    from tapgrowth.dynamics.harmonic_balance import trace_branches
    from tapgrowth.params import Cantilever, Tip

    return (trace_branches(Cantilever(), Tip(), 10e-9, n=60),), {}


def _growth_comparison() -> Call:
    from tapgrowth.dynamics.growth_comparison import compare_growth, fig7_system

    return (compare_growth(fig7_system(10e-9, steps_per_period=64), duration=1e-3),), {}


@cache
def _fig11_study() -> Any:
    """The Fig. 11 study's rows (``tapgrowth.reproduce.fig11_study``), small: two polymers,
    three amplitudes, short posteriors."""
    from tapgrowth.reproduce import fig11_study as m

    cfg = m.StudyConfig(
        cases=m.CASES[:2],
        study_amplitudes=(28e-9, 36e-9, 44e-9),
        posterior_amplitudes=(28e-9, 36e-9, 44e-9),
        n_points=100,
        walkers=8,
        steps=40,
        burn=10,
    )
    study, residuals = m.study_rows(cfg)
    return study, residuals, m.posterior_rows(cfg)


SAMPLES: dict[str, Callable[[], Call]] = {
    # tapgrowth.plotting.curves
    "plot_measured_curve": lambda: ((curve(),), {}),
    "plot_fit": lambda: ((fit(),), {}),
    "plot_fit_residuals": lambda: ((fit(),), {}),
    "plot_fit_parameter": lambda: ((_fit_table(),), {"name": "p", "truth": 4.9e-13}),
    "plot_batch_map": lambda: ((_batch_map(),), {"quantity": "p"}),
    # tapgrowth.plotting.growth
    "plot_growth": _growth_result,
    # tapgrowth.plotting.dynamics
    "plot_curve": lambda: ((approach_retract_curve(),), {}),
    "plot_ramp": _ramp,
    "plot_branches": _branches,
    "plot_growth_comparison": _growth_comparison,
    # tapgrowth.plotting.sweep
    "plot_sweep_map": lambda: ((_sweep(), "min_amplitude"), {}),
    # tapgrowth.plotting.inference
    "plot_band": lambda: ((posterior(),), {}),
    # tapgrowth.plotting.panels
    "plot_model_curves": _model_curves,
    "plot_rates": _rates,
    "plot_collapse_map": lambda: ((_collapse(),), {"key": "kv"}),
    "plot_collapse_boundaries": lambda: ((_collapse(),), {}),
    "plot_periodic_force": lambda: ((_fig6(),), {}),
    "plot_fourier_series": lambda: ((_fig6(),), {"key": "printed"}),
    "plot_series_convergence": lambda: ((_fig6(),), {}),
    "plot_cosine_coefficients": lambda: ((_fig6(),), {}),
    "plot_static_force": lambda: ((_fig6()["static_runs"],), {}),
    "plot_fitted_curves": _fits,
    "plot_model_parameter": lambda: (
        (_fig10_11_table(),),
        {"name": "beta", "ylabel": "β [1/ms]", "scale": 1e-3, "truth": 7e3},
    ),
    "plot_approach_retract_normalised": lambda: (
        (approach_retract_curve(),),
        {"free_amplitude": 10e-9, "branches": _branches()[0][0], "window": (8e-9, 14e-9)},
    ),
    "plot_dip_depth": _dip_depth,
    # tapgrowth.plotting.fig11
    "plot_study_parameter": lambda: ((_fig11_study()[0],), {"name": "p", "truth": TRUE["p"]}),
    "plot_study_fit_quality": lambda: ((_fig11_study()[0],), {}),
    "plot_study_residuals": lambda: ((_fig11_study()[1],), {}),
    "plot_posterior_parameter": lambda: ((_fig11_study()[2],), {"name": "tau_n"}),
    "plot_model_comparison": lambda: ((_fig11_study()[2],), {}),
}
