"""``tapgrowth fit --model kv-spectrum --creep-spectrum FILE`` / ``--prony FILE``: the shape of
the file reaches every fit — one curve, batches through the process pool and Dask, posteriors,
profiles, comparisons — and is recorded; a model without a shape refuses the flags; a
resumable store made with one shape is not resumed with another.

The curves are the kv model's for a known three-element creep shape with a glassy part
(:class:`tapgrowth.params.SpectrumPolymer`), sampled with noise: the fit with the file's
shape must recover the amplitude and the time shift, the fit with the registered default
shape (two equal elements a decade apart) must be measurably worse."""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from click.testing import CliRunner, Result
from curve_files import write_retract_csv

from tapgrowth import GrowthParameters
from tapgrowth.analysis.batch import plan_batch, run_batch
from tapgrowth.analysis.fit_models import (
    fit_model,
    spectrum_digest,
    spectrum_record,
    spectrum_shape,
    takes_spectrum,
)
from tapgrowth.analysis.synthetic import curve_from_result
from tapgrowth.cli import main
from tapgrowth.errors import ParameterError
from tapgrowth.growth import simulate
from tapgrowth.io.curves import Curve
from tapgrowth.io.forcevolume import write_force_volume
from tapgrowth.materials import CreepSpectrum

PIB = Path(__file__).parents[1] / "data" / "prony" / "PIB.txt"
AF, VP = 10e-9, 400e-9
#: the truth: λ_i = 1, 10, 100 (any unit: the shape), J_i = 1, 2, 1, J_g = 0.3
SHAPE = CreepSpectrum((1.0, 2.0, 1.0), (1.0, 10.0, 100.0), 0.3)
J0, TAU = 14e-9, 2e-4
COMMON = ("--free-amplitude", "10nm", "--piezo-velocity", "400nm/s")
FIXED = ("--fix", "cutoff_distance=3nm")


def run(*args: object) -> Result:
    return CliRunner().invoke(main, [str(a) for a in args])


def _curve(j0: float, seed: int, duration: float | None = None) -> Curve:
    p = GrowthParameters.from_flat_spectrum(
        SHAPE, material=False, free_amplitude=AF, j0_fext=j0, relaxation_time=TAU
    )
    res = simulate(p, "kv")
    return curve_from_result(
        res,
        n_points=600,
        duration=duration if duration is not None else res.time[-1],
        noise=0.05e-9,
        seed=seed,
        lead=20,
    )


def _write_shape(shape: CreepSpectrum, path: Path) -> Path:
    lines = [f"{t!r} {j!r}" for t, j in zip(shape.times, shape.compliances, strict=True)]
    path.write_text("# lambda_i [s]  J_i [1/Pa]\n" + "\n".join(lines) + "\n")
    return path


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    d = tmp_path_factory.mktemp("spectrum_cli")
    # another shape, for the store: the same times, the weights reversed
    other = CreepSpectrum((1.0, 2.0, 4.0), (1.0, 10.0, 100.0), 0.3)
    # a 1 × 3 map of the three-element polymer, J0·F_ext varied along x
    j0s = (12e-9, 14e-9, 16e-9)
    curves = [_curve(j0, seed=20 + k, duration=0.012) for k, j0 in enumerate(j0s)]
    seg = curves[0].retract
    amp = np.stack([c.retract.amplitude for c in curves])[None, :, :]
    map_path = write_force_volume(
        d / "map.nc",
        amplitude=amp,
        piezo=seg.piezo,
        time=seg.time,
        segment=np.full(seg.piezo.size, "retract"),
        free_amplitude=AF,
        piezo_velocity=VP,
        title="kv model, three-element creep shape",
    )
    return {
        "curve": write_retract_csv(_curve(J0, seed=0), d / "curve.csv"),
        "shape": _write_shape(SHAPE, d / "shape.txt"),
        "other": _write_shape(other, d / "other.txt"),
        "map": Path(map_path),
        "dir": d,
    }


def _shape_args(files: dict[str, Path], key: str = "shape") -> tuple[str, ...]:
    return ("--creep-spectrum", str(files[key]), "--glassy-compliance", "0.3")


def _fit_json(*args: object) -> dict[str, Any]:
    r = run("fit", *args, "--json")
    assert r.exit_code == 0, r.output
    return dict(json.loads(r.output))


# ---------------------------------------------------------------- one curve


def test_file_shape_recovers_the_truth_and_the_default_shape_is_worse(
    files: dict[str, Path],
) -> None:
    d = _fit_json(files["curve"], "--model", "kv-spectrum", *_shape_args(files), *COMMON, *FIXED)
    for name, truth in (("j0_fext", J0), ("relaxation_time", TAU), ("alpha", 1.0)):
        par = d["parameters"][name]
        assert abs(par["value"] - truth) < 3 * par["stderr"], (name, par)
    assert d["reduced_chi2"] < 1.3
    # the record: the shape normalised by J_e = J_g + Σ J_i = 4.3, independently of the code
    sp = d["spectrum"]
    assert sp["elements"] == 3
    assert sp["retardation_times_s"] == [1.0, 10.0, 100.0]
    np.testing.assert_allclose(sp["weights"], [1 / 4.3, 2 / 4.3, 1 / 4.3], rtol=1e-14)
    assert sp["glassy_weight"] == pytest.approx(0.3 / 4.3, rel=1e-14)
    assert sp["mean_retardation_time_s"] == pytest.approx((1 + 20 + 100) / 4, rel=1e-14)
    assert sp["source"]["kind"] == "creep-spectrum"
    assert sp["source"]["sha256"] == hashlib.sha256(files["shape"].read_bytes()).hexdigest()
    assert sp["digest"] == spectrum_digest(SHAPE)
    # the registered default shape on the same curve: a χ² several times larger
    default = _fit_json(files["curve"], "--model", "kv-spectrum", *COMMON, *FIXED)
    assert default["spectrum"]["source"] == "registered default"
    assert default["spectrum"]["elements"] == 2
    assert default["reduced_chi2"] > 2.0 * d["reduced_chi2"]


def test_prony_file_gives_the_exact_creep_shape_of_a_standard_linear_solid(
    files: dict[str, Path],
) -> None:
    """One Maxwell arm G_1, τ beside G_e is a standard linear solid: J_g = 1/(G_e + G_1),
    J_e = 1/G_e, one retardation time λ = τ (G_e + G_1)/G_e (Tschoegl, ch. 3)."""
    g_e, g_1, tau = 1e6, 3e6, 1e-4
    prony = files["dir"] / "sls.txt"
    prony.write_text(f"# tau_i [s]  G_i [Pa]\n{tau!r} {g_1!r}\n")
    d = _fit_json(
        files["curve"],
        "--model",
        "kv-spectrum",
        "--prony",
        prony,
        "--equilibrium-modulus",
        "1MPa",
        *COMMON,
        *FIXED,
    )
    sp = d["spectrum"]
    assert sp["elements"] == 1
    assert sp["retardation_times_s"][0] == pytest.approx(tau * (g_e + g_1) / g_e, rel=1e-12)
    assert sp["glassy_weight"] == pytest.approx(g_e / (g_e + g_1), rel=1e-12)
    assert sp["weights"][0] == pytest.approx(g_1 / (g_e + g_1), rel=1e-12)
    assert sp["source"] == {
        "file": str(prony),
        "sha256": hashlib.sha256(prony.read_bytes()).hexdigest(),
        "kind": "prony",
        "equilibrium_modulus_Pa": g_e,
    }


@pytest.mark.parametrize(
    ("args", "match"),
    [
        (("--model", "a11", "--prony", PIB, "--equilibrium-modulus", "1e5"), "--prony: model a11"),
        (("--model", "kv", "--creep-spectrum", "SHAPE"), "--creep-spectrum: model kv"),
        (("--compare", "a11,kv", "--prony", PIB), "--prony: --compare a11,kv"),
        (("--model", "kv-spectrum", "--equilibrium-modulus", "1e5"), "only with --prony or"),
        (
            ("--model", "kv-spectrum", "--creep-spectrum", "SHAPE", "--equilibrium-modulus", "1"),
            "--equilibrium-modulus: only with --prony",
        ),
        (("--model", "kv-spectrum", "--prony", PIB), "a fluid"),
    ],
)
def test_spectrum_flags_refused_in_one_line(
    files: dict[str, Path], args: tuple[object, ...], match: str
) -> None:
    args = tuple(files["shape"] if a == "SHAPE" else a for a in args)
    r = run("fit", files["curve"], *args, *COMMON)
    assert r.exit_code == 2, r.output
    lines = r.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ")
    assert match in lines[0]
    if "takes no" in lines[0]:
        assert "kv-spectrum" in lines[0]  # the models that take one


def test_posterior_and_profile_use_the_file_shape(files: dict[str, Path]) -> None:
    """With α and d_c fixed the fit has two free parameters; the posterior (a short chain
    from the least-squares optimum) and the profiles are those of the file's shape: τN
    about the truth, where the default shape's optimum lies tens of σ below it."""
    fix = ("--fix", "alpha=1", *FIXED)
    args = (files["curve"], "--model", "kv-spectrum", *_shape_args(files), *COMMON, *fix)
    post = _fit_json(*args, "--method", "mcmc", "--walkers", "8", "--steps", "40", "--burn", "10")
    assert post["spectrum"]["digest"] == spectrum_digest(SHAPE)
    q = post["posterior"]["relaxation_time"]
    half = 0.5 * (q["q84"] - q["q16"])
    default = _fit_json(files["curve"], "--model", "kv-spectrum", *COMMON, *fix)
    tau_default = default["parameters"]["relaxation_time"]["value"]
    assert abs(q["median"] - TAU) < 5 * half + 0.02 * TAU
    assert abs(tau_default - TAU) > 10 * half
    prof = _fit_json(*args, "--profile")
    assert prof["spectrum"]["digest"] == spectrum_digest(SHAPE)
    for name, truth in (("relaxation_time", TAU), ("j0_fext", J0)):
        ident = prof["identifiability"][name]
        assert ident["verdict"] == "determined"
        assert ident["profile_lower"] < truth < ident["profile_upper"], (name, ident)
        # the default shape's optimum lies outside the file shape's 95 % profile interval
        value = default["parameters"][name]["value"]
        assert not ident["profile_lower"] < value < ident["profile_upper"], (name, value)


def test_compare_fits_kv_spectrum_with_the_file_shape(files: dict[str, Path]) -> None:
    args = (files["curve"], "--compare", "kv,kv-spectrum", *COMMON, *FIXED)
    with_file = _fit_json(*args, *_shape_args(files))
    without = _fit_json(*args)

    def chi2(doc: dict[str, Any]) -> dict[str, float]:
        return {m["model"]: m["chi2"] for m in doc["curves"][0]["models"]}

    a, b = chi2(with_file), chi2(without)
    assert a["kv"] == b["kv"]  # the shape touches kv-spectrum only
    assert a["kv-spectrum"] < 0.5 * b["kv-spectrum"]
    assert a["kv-spectrum"] < a["kv"]
    assert with_file["curves"][0]["preferred"] == "kv-spectrum"
    assert with_file["spectra"]["kv-spectrum"]["digest"] == spectrum_digest(SHAPE)
    assert without["spectra"]["kv-spectrum"]["source"] == "registered default"


# ---------------------------------------------------------------- batches


def _rows(doc: dict[str, Any]) -> list[dict[str, Any]]:
    return list(doc["rows"])


def _canon(rows: Any) -> str:
    """Rows as text (NaN of an unsampled column equal to itself)."""
    return json.dumps(rows, sort_keys=True, default=str)


@pytest.fixture(scope="module")
def serial_map(files: dict[str, Path]) -> dict[str, Any]:
    store = files["dir"] / "store"
    return _fit_json(
        files["map"],
        "--model",
        "kv-spectrum",
        *_shape_args(files),
        *COMMON,
        *FIXED,
        "--store",
        store,
    )


def test_map_rows_recover_the_truth_and_the_pool_gives_the_serial_rows(
    files: dict[str, Path], serial_map: dict[str, Any]
) -> None:
    rows = _rows(serial_map)
    assert [r["status"] for r in rows] == ["ok"] * 3
    assert serial_map["spectrum"]["digest"] == spectrum_digest(SHAPE)
    for r, j0 in zip(rows, (12e-9, 14e-9, 16e-9), strict=True):
        for name, truth in (("j0_fext", j0), ("relaxation_time", TAU)):
            par = r["parameters"][name]
            assert abs(par["value"] - truth) < 3 * par["stderr"], (r["curve"], name, par)
    pool = _fit_json(
        files["map"],
        "--model",
        "kv-spectrum",
        *_shape_args(files),
        *COMMON,
        *FIXED,
        "--workers",
        "2",
        "--chunk-size",
        "1",
    )
    assert _canon(_rows(pool)) == _canon(rows)
    # the workers did not fall back on the registered shape: that one fits worse everywhere
    default = _fit_json(
        files["map"],
        "--model",
        "kv-spectrum",
        *COMMON,
        *FIXED,
        "--workers",
        "2",
    )
    for r, rd in zip(rows, _rows(default), strict=True):
        assert rd["reduced_chi2"] > 2.0 * r["reduced_chi2"]


def test_store_made_with_one_shape_is_not_resumed_with_another(
    files: dict[str, Path], serial_map: dict[str, Any]
) -> None:
    store = files["dir"] / "store"
    info = json.loads((store / "store.json").read_text())
    assert info["spectrum"]["digest"] == spectrum_digest(SHAPE)  # the store records its shape
    base = ("fit", files["map"], "--model", "kv-spectrum", *COMMON, *FIXED, "--store", store)
    again = run(*base, *_shape_args(files), "--json")  # the same shape: resumed, the same rows
    assert again.exit_code == 0, again.output
    assert _rows(json.loads(again.output)) == _rows(serial_map)
    text = run(*base, *_shape_args(files))  # the text names the shape
    assert text.exit_code == 0, text.output
    assert f"creep-spectrum shape: 3 element(s) from {files['shape']}" in text.output
    for other in (_shape_args(files, "other"), ()):  # another file's shape, the default shape
        r = run(*base, *other, "--json")
        assert r.exit_code == 2, r.output
        assert "different config" in r.output and "--overwrite" in r.output
    r = run(*base, *_shape_args(files, "other"), "--overwrite", "--json")
    assert r.exit_code == 0, r.output
    fresh = _fit_json(
        files["map"], "--model", "kv-spectrum", *COMMON, *FIXED, *_shape_args(files, "other")
    )
    assert _rows(json.loads(r.output)) == _rows(fresh) != _rows(serial_map)


def test_sampled_batch_through_the_pool_and_dask_uses_the_shape(files: dict[str, Path]) -> None:
    """``run_batch`` with the shape in its options (what the CLI passes): a sampled fit
    (posterior + profile) gives the same rows serially, in a process pool and on Dask."""
    from tapgrowth.batch.execute import DaskExecutor, ProcessExecutor

    plan = plan_batch([files["map"]], curve="0,1")
    opts: dict[str, Any] = {
        "model": "kv-spectrum",
        "free_amplitude": AF,
        "piezo_velocity": VP,
        "t0": "auto",
        "fix": {"cutoff_distance": 3e-9, "alpha": 1.0},
        "method": "mcmc",
        "mcmc": {"walkers": 6, "steps": 20, "burn": 5, "seed": 3, "priors": {}},
        "profile": True,
        "spectrum": SHAPE,
    }
    serial = run_batch(plan, "fit", opts)
    assert serial[0]["status"] == "ok", serial[0]["reason"]
    assert abs(serial[0]["relaxation_time"] - TAU) < 3 * serial[0]["relaxation_time_stderr"]
    with ProcessExecutor(2) as ex:
        assert _canon(run_batch(plan, "fit", opts, executor=ex)) == _canon(serial)
    pytest.importorskip("distributed")
    with DaskExecutor(n_workers=1, processes=True) as ex:
        assert _canon(run_batch(plan, "fit", opts, executor=ex)) == _canon(serial)


# ---------------------------------------------------------------- the API


def test_spectrum_shape_block_rebuilds_only_the_models_that_take_a_shape() -> None:
    registered = fit_model("kv-spectrum")
    assert takes_spectrum("kv-spectrum") and not takes_spectrum("kv")
    with spectrum_shape(SHAPE):
        m = fit_model("kv-spectrum")
        assert m.spectrum == SHAPE and m.names == registered.names
        assert fit_model("kv") is fit_model("kv") and fit_model("kv").spectrum is None
        with spectrum_shape(None):
            assert fit_model("kv-spectrum") is registered
        assert fit_model("kv-spectrum") is m  # built once per shape
    assert fit_model("kv-spectrum") is registered
    rec = spectrum_record(SHAPE)
    assert math.isclose(rec["glassy_weight"] + sum(rec["weights"]), 1.0, rel_tol=1e-15)
    with (
        pytest.raises(ParameterError, match="a fluid"),
        spectrum_shape(CreepSpectrum((1.0,), (1.0,), 0.0, 0.5)),
    ):
        pass


def test_batch_refuses_a_shape_for_a_model_that_takes_none(files: dict[str, Path]) -> None:
    plan = plan_batch([files["curve"]])
    opts = {"model": "a11", "free_amplitude": AF, "piezo_velocity": VP, "spectrum": SHAPE}
    with pytest.raises(ParameterError, match="model a11 takes no creep-spectrum shape"):
        run_batch(plan, "fit", opts)
