"""Posteriors and profiles on batches and force-volume maps (``fit FILES... --method mcmc``,
``--profile``): one row per curve with the JSON's quantile keys, the same rows from every
executor and from the single-curve command, resumable after a kill; and the compiled
likelihoods the sampler calls (kv/map over many parameter sets, the a11/a9 log posterior)
against the registry's own evaluation."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from click.testing import CliRunner, Result

from tapgrowth.analysis.batch import (
    POSTERIOR_KEYS,
    columns,
    nest_fit_row,
    plan_batch,
    run_batch,
)
from tapgrowth.analysis.fitting import fit_curve, fit_problem, model_z
from tapgrowth.analysis.inference import posterior_problem, prior_bounds
from tapgrowth.analysis.kv_likelihood import nonlinear_chi2
from tapgrowth.analysis.linear_likelihood import linear_chi2, linear_log_posterior
from tapgrowth.analysis.synthetic import curve_from_function, synthetic_force_volume
from tapgrowth.batch.execute import DaskExecutor, ProcessExecutor
from tapgrowth.cli import main
from tapgrowth.cli.common import dump_json
from tapgrowth.io.curves import Curve
from tapgrowth.io.forcevolume import write_force_volume

pytest.importorskip("h5netcdf")

AF, VP = 36e-9, 400e-9
MCMC = {"walkers": 8, "steps": 300, "burn": 100, "seed": 5, "priors": {}}
OPTS: dict[str, Any] = {
    "model": "a11",
    "free_amplitude": None,
    "piezo_velocity": None,
    "t0": "auto",
    "fix": {},
    "method": "mcmc",
    "mcmc": MCMC,
}
FLAT = (0, 0)


def run(*args: object) -> Result:
    return CliRunner().invoke(main, [str(a) for a in args])


def _canon(rows: Any) -> str:
    return json.dumps(rows, sort_keys=True, default=str)


@pytest.fixture(scope="module")
def map_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    m = synthetic_force_volume(2, 3, relaxation_time=(110e-6, 180e-6), seed=11, flat=[FLAT])
    p = tmp_path_factory.mktemp("mcmcmap") / "map.nc"
    return Path(write_force_volume(p, **m.arrays()))


@pytest.fixture(scope="module")
def serial_rows(map_file: Path) -> list[dict[str, Any]]:
    return run_batch(plan_batch([map_file]), "fit", OPTS)


def test_one_row_per_curve_with_the_json_quantile_keys(serial_rows: list[dict[str, Any]]) -> None:
    rows = serial_rows
    assert len(rows) == 6
    assert [(r["y"], r["x"]) for r in rows] == [(y, x) for y in range(2) for x in range(3)]
    cols = columns("fit", "a11", method="mcmc")
    for n in ("p", "beta", "alpha"):
        for q in POSTERIOR_KEYS:
            assert f"{n}_{q}" in cols
    assert {"converged", "acceptance_fraction", "n_effective_min", "rhat_max"} <= set(cols)
    for r in rows:
        assert list(r) == cols
    flat = rows[0]
    assert flat["status"] == "failed" and flat["converged"] is None
    assert math.isnan(flat["p_median"])
    for r in rows[1:]:
        assert r["status"] == "ok", r["reason"]
        assert isinstance(r["converged"], bool)
        for n in ("p", "beta", "alpha"):
            qs = [r[f"{n}_{q}"] for q in ("q025", "q16", "median", "q84", "q975")]
            assert qs == sorted(qs) and qs[0] < qs[-1]
            # a posterior about the least-squares optimum: its median within 3 stderr
            assert abs(r[f"{n}_median"] - r[n]) < 3 * r[f"{n}_stderr"]
    # 250 kept steps are far too few to converge: said so in the row
    assert not any(r["converged"] for r in rows[1:])
    assert all(r["mcmc_message"].startswith("NOT CONVERGED") for r in rows[1:])


def test_a_batch_row_is_the_single_curve_posterior(
    map_file: Path, serial_rows: list[dict[str, Any]]
) -> None:
    """The batch samples each curve as ``fit FILE --curve iy,ix --method mcmc`` does (same
    seed: the same chain)."""
    r = run(
        "fit",
        map_file,
        "--curve",
        "1,2",
        "--method",
        "mcmc",
        "--walkers",
        MCMC["walkers"],
        "--steps",
        MCMC["steps"],
        "--burn",
        MCMC["burn"],
        "--seed",
        MCMC["seed"],
        "--json",
    )
    assert r.exit_code == 0, r.output
    single = json.loads(r.output)
    row = nest_fit_row(serial_rows[5], "a11")
    assert row["posterior"] == single["posterior"]
    assert row["diagnostics"]["converged"] == single["diagnostics"]["converged"]
    assert row["diagnostics"]["message"] == single["diagnostics"]["message"]


def test_process_pool_and_dask_give_the_serial_rows(
    map_file: Path, serial_rows: list[dict[str, Any]]
) -> None:
    plan = plan_batch([map_file])
    with ProcessExecutor(2) as ex:
        pool = run_batch(plan, "fit", OPTS, executor=ex)
    assert _canon(pool) == _canon(serial_rows)
    with DaskExecutor(n_workers=2, processes=True) as ex:
        dask = run_batch(plan, "fit", OPTS, executor=ex)
    assert _canon(dask) == _canon(serial_rows)


MCMC_ARGS = ("--method", "mcmc", "--walkers", "8", "--steps", "800", "--burn", "100", "--json")


def test_killed_batch_resumes_to_the_same_rows(map_file: Path, tmp_path: Path) -> None:
    """Kill ``fit --method mcmc --store`` (a process of its own) once k curves are stored;
    the rerun computes only the others and prints the rows of an uninterrupted run."""
    whole = run("fit", map_file, *MCMC_ARGS)
    assert whole.exit_code == 0, whole.output
    store = tmp_path / "store"
    cmd = [sys.executable, "-m", "tapgrowth", "fit", str(map_file), *MCMC_ARGS, "--store", store]
    proc = subprocess.Popen(
        [str(c) for c in cmd], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    k = 2
    deadline = time.monotonic() + 300
    try:
        while time.monotonic() < deadline and proc.poll() is None:
            if len(list((store / "points").glob("*.json"))) >= k:
                break
            time.sleep(0.005)
    finally:
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
    stored = len(list((store / "points").glob("*.json")))
    assert k <= stored < 6, stored  # killed inside the batch; one file per curve

    class Count:
        todo = -1

        def start(self, total: int, todo: int) -> None:
            self.todo = todo

        def advance(self, results: object) -> None:
            pass

    hook = Count()
    opts = {**OPTS, "mcmc": {**MCMC, "steps": 800, "seed": 0}}
    again = run_batch(plan_batch([map_file]), "fit", opts, store=store, progress=hook)
    assert hook.todo == 6 - stored  # only the missing curves were computed
    assert len(list((store / "points").glob("*.json"))) == 6
    rows = json.loads(whole.stdout)["rows"]
    assert len(again) == len(rows) == 6
    assert json.loads(dump_json([nest_fit_row(r, "a11") for r in again])) == rows
    rerun = run("fit", map_file, *MCMC_ARGS, "--store", store)  # all stored: nothing to do
    assert json.loads(rerun.stdout) == json.loads(whole.stdout)


def test_profile_batch_gives_a_verdict_per_parameter(map_file: Path, tmp_path: Path) -> None:
    out = tmp_path / "o"
    r = run("fit", map_file, "--profile", "--json", "--out", out)
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    rows = d["rows"]
    assert len(rows) == 6
    ok = [row for row in rows if row["status"] == "ok"]
    assert len(ok) == 5
    verdicts = {"determined", "bounded below", "bounded above", "not determined"}
    for row in ok:
        ident = row["identifiability"]
        assert set(ident) == {"p", "beta", "alpha"}
        for v in ident.values():
            assert v["verdict"] in verdicts
            assert v["profile_lower"] < v["profile_upper"]
        # α (the slope over 16 ms of retraction) is always determined, within its interval
        a = ident["alpha"]
        assert a["verdict"] == "determined"
        assert a["profile_lower"] < row["parameters"]["alpha"]["value"] < a["profile_upper"]
    import xarray as xr

    with xr.open_dataset(out / "fits.nc") as ds:
        assert ds["alpha_verdict"].shape == (2, 3)
        assert ds["alpha_profile_lower"].attrs["units"] == "1"
        assert ds["p_profile_upper"].attrs["units"] == "m**1.5"


def test_cli_mcmc_batch_text_csv_and_map(map_file: Path, tmp_path: Path) -> None:
    out = tmp_path / "o"
    r = run(
        "fit",
        map_file,
        "--method",
        "mcmc",
        "--walkers",
        "8",
        "--steps",
        "60",
        "--burn",
        "10",
        "--workers",
        "2",
        "--out",
        out,
    )
    assert r.exit_code == 0, r.output
    assert r.output.count("NOT CONVERGED") == 5
    assert "median [68 %]" in r.output
    import pandas as pd
    import xarray as xr

    table = pd.read_csv(out / "fits.csv")
    assert len(table) == 6
    assert {"p_median", "p_q16", "p_q84", "p_q025", "p_q975", "converged"} <= set(table.columns)
    with xr.open_dataset(out / "fits.nc") as ds:
        assert ds["beta_q975"].attrs["units"] == "1/s"
        assert ds["converged"].dtype == bool
    # a run the sampler cannot make is refused before the batch starts
    r = run("fit", map_file, "--method", "mcmc", "--walkers", "3")
    assert r.exit_code == 2 and "walkers" in r.output


# ---------------------------------------------------------------- compiled likelihoods


def _kv_curve(model: str) -> tuple[Curve, float]:
    from tapgrowth.analysis.synthetic import curve_from_result
    from tapgrowth.growth import simulate
    from tapgrowth.params import GrowthParameters

    p = GrowthParameters().replace(
        j0_fext=20e-9, relaxation_time=143e-6, piezo_velocity=VP, free_amplitude=AF
    )
    opts = {"reading": "elapsed"} if model == "map" else {}
    r = simulate(p, model=model, **opts)
    c = curve_from_result(r, n_points=150, duration=float(r.time[-1]), noise=5e-11, seed=1, lead=8)
    return c, 8 * float(r.time[-1]) / 149


@pytest.mark.parametrize("model", ["kv", "map"])
def test_compiled_nonlinear_chi2_equals_the_registry(model: str) -> None:
    """The compiled loop over parameter sets against the registry's residual, which runs
    :func:`tapgrowth.growth.simulate` for each set; outside the parameters' ranges +∞."""
    c, t0 = _kv_curve(model)
    fit = fit_curve(c, model, t0=t0, fix={"cutoff_distance": 3e-9})
    pr = posterior_problem(fit)
    rng = np.random.default_rng(0)
    best = np.array([fit.value(n) for n in pr.free])
    th = best * (1 + 0.25 * rng.standard_normal((12, 4)))
    th[:, 2] = np.abs(th[:, 2])
    got = nonlinear_chi2(model, th, pr.t, pr.z, pr.sigma, AF, VP)
    np.testing.assert_allclose(got, pr.chi2(th), rtol=1e-12)
    bad = np.array([[20e-6, 143e-6, 3e-9, 1.0], [20e-9, -1e-6, 3e-9, 1.0], [20e-9, 1e-4, 0, 1]])
    assert np.all(np.isinf(nonlinear_chi2(model, bad, pr.t, pr.z, pr.sigma, AF, VP)))


def test_compiled_linear_log_posterior_is_the_prior_box_and_chi2() -> None:
    truth = {"p": 20e-9 / math.pi * math.sqrt(6e-9), "beta": 1 / 143e-6, "alpha": 1.0}
    c = curve_from_function(
        lambda t: model_z("a11", t, truth, AF, VP), AF, VP, 0.0068, n_points=200, seed=2
    )
    for model in ("a11", "a9"):
        pr = fit_problem(c, model, t0=0.0)
        b = prior_bounds(pr)
        rng = np.random.default_rng(1)
        th = np.array(list(truth.values())) * (1 + 0.3 * rng.standard_normal((40, 3)))
        th[:5, 2] = 11.0  # α outside its prior
        got = linear_log_posterior(model, th, b, pr.t, pr.z, pr.sigma, AF, VP)
        inside = np.all((th > b[:, 0]) & (th < b[:, 1]), axis=1)
        assert not inside[:5].any() and inside[5:].any()
        assert np.all(got[~inside] == -np.inf)
        np.testing.assert_allclose(got[inside], -0.5 * pr.chi2(th[inside]), rtol=1e-12)
        np.testing.assert_allclose(
            linear_chi2(model, th, pr.t, pr.z, pr.sigma, AF, VP), pr.chi2(th), rtol=1e-12
        )


#: kv-spectrum's registered shape (two equal elements a decade apart), three elements with a
#: glassy part, one element (Eq. 9)
CREEP_SHAPES = ("registered", "three-glassy", "one")


def _creep_shape(name: str) -> Any:
    from tapgrowth.materials import CreepSpectrum

    if name == "registered":
        return CreepSpectrum((1.0, 1.0), (1.0, 10.0))
    if name == "three-glassy":
        return CreepSpectrum((0.5, 1.0, 2.0), (1e-5, 1e-4, 1e-3), glassy_compliance=0.3)
    return CreepSpectrum((1.0,), (7.0,))


@pytest.mark.parametrize("shape_name", CREEP_SHAPES)
@pytest.mark.parametrize("growth", ["kv", "map"])
def test_compiled_chi2_of_a_creep_shape_equals_the_registry(growth: str, shape_name: str) -> None:
    """The compiled loop for a creep shape (the models of spectrum_fit_model, kv-spectrum
    among them) against the model's own residual through simulate() and SpectrumPolymer;
    the sampler takes the compiled path; a one-element shape is Eq. 9's kv/map model."""
    from tapgrowth.analysis.fit_models import FitProblem, spectrum_fit_model
    from tapgrowth.analysis.inference import _chi2_function

    shape = _creep_shape(shape_name)
    c, t0 = _kv_curve(growth)
    fit = fit_curve(c, growth, t0=t0, fix={"cutoff_distance": 3e-9})
    pr = posterior_problem(fit)
    model = spectrum_fit_model(shape, name=f"{growth}-shape", model=growth)
    problem = FitProblem(model, pr.t, pr.z, pr.sigma, pr.context, {})
    rng = np.random.default_rng(3)
    best = np.array([fit.value(n) for n in pr.free])
    th = best * (1 + 0.25 * rng.standard_normal((12, 4)))
    th[:, 2] = np.abs(th[:, 2])
    got = nonlinear_chi2(growth, th, pr.t, pr.z, pr.sigma, AF, VP, spectrum=shape)
    want = problem.chi2(th)
    assert np.all(np.isfinite(want)) and np.ptp(want) > 0
    np.testing.assert_allclose(got, want, rtol=1e-12)
    fast = _chi2_function(problem)
    assert fast is not problem.chi2
    np.testing.assert_array_equal(fast(th), got)
    if shape_name == "one":
        kv = nonlinear_chi2(growth, th, pr.t, pr.z, pr.sigma, AF, VP)
        np.testing.assert_allclose(got, kv, rtol=1e-12)
    bad = np.array([[20e-6, 143e-6, 3e-9, 1.0], [20e-9, -1e-6, 3e-9, 1.0]])
    assert np.all(
        np.isinf(nonlinear_chi2(growth, bad, pr.t, pr.z, pr.sigma, AF, VP, spectrum=shape))
    )


@pytest.mark.parametrize(("growth", "n"), [("kv", 2), ("kv", 3), ("kv", 1), ("map", 2)])
def test_compiled_chi2_of_an_element_model_equals_the_registry(growth: str, n: int) -> None:
    """The element models (kv2 …: every element's amplitude and time free) through the
    compiled loop, each set's elements from ``creep_sets``, against the model's own residual;
    a set whose ratio is exactly 1 (two elements merged into one) included."""
    from tapgrowth.analysis.fit_models import FitProblem, element_fit_model
    from tapgrowth.analysis.inference import _chi2_function

    c, t0 = _kv_curve(growth)
    fit = fit_curve(c, growth, t0=t0, fix={"cutoff_distance": 3e-9})
    pr = posterior_problem(fit)
    model = element_fit_model(n, growth)
    problem = FitProblem(model, pr.t, pr.z, pr.sigma, pr.context, {})
    kv = {name: fit.value(name) for name in ("j0_fext", "relaxation_time", "alpha")}
    start = {f"j0_fext_{i}": kv["j0_fext"] / n for i in range(1, n + 1)}
    start["relaxation_time_1"] = kv["relaxation_time"] / 3.0
    start.update({f"relaxation_time_ratio_{i}": 4.0 for i in range(2, n + 1)})
    start.update(cutoff_distance=3e-9, alpha=kv["alpha"])
    base = np.array([start[name] for name in model.names])
    rng = np.random.default_rng(4)
    th = base * (1 + 0.2 * rng.standard_normal((10, base.size)))
    ratios = [model.names.index(f"relaxation_time_ratio_{i}") for i in range(2, n + 1)]
    th[:, ratios] = np.maximum(th[:, ratios], 1.0)
    if ratios:
        th[0, ratios[0]] = 1.0  # merged
    want = problem.chi2(th)
    assert np.all(np.isfinite(want)) and np.ptp(want) > 0
    fast = _chi2_function(problem)
    assert fast is not problem.chi2
    np.testing.assert_allclose(fast(th), want, rtol=1e-12)
    if n == 1:  # one element: the kv/map model's own parameters
        kv_th = th[:, [0, 1, 2, 3]]
        np.testing.assert_allclose(
            fast(th), nonlinear_chi2(growth, kv_th, pr.t, pr.z, pr.sigma, AF, VP), rtol=1e-12
        )
    bad = th[:2].copy()
    bad[:, 0] = -1e-9  # a negative amplitude: no model value, rejected
    assert np.all(np.isinf(fast(bad)))
