"""Fit a creep spectrum element by element (docs/polymers.md, "Fits").

Writes into OUTDIR a retract curve of the kv model for a polymer of two Kelvin-Voigt
elements, a fast small one and a slow large one (J_1·F_ext = 5 nm at λ_1 = 80 µs, J_2·F_ext
= 9 nm at λ_2 = 15 λ_1 = 1.2 ms; A_f = 10 nm, 0.05 nm of noise), then runs

    tapgrowth fit curve.csv --model kv2 --free-amplitude 10nm --piezo-velocity 400nm/s \\
        --fix cutoff_distance=3nm --json

and ``--compare kv,kv2`` on it: kv2 recovers each element's amplitude and time, the
one-element kv fit cannot follow the two time scales (AIC and BIC prefer kv2 by thousands).

Run:  python docs/examples/fit_elements.py [OUTDIR]   (about 10 s)
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from tapgrowth import GrowthParameters
from tapgrowth.analysis.synthetic import curve_from_result
from tapgrowth.growth import simulate
from tapgrowth.materials import CreepSpectrum

J1, LAM1, J2, RATIO = 5e-9, 80e-6, 9e-9, 15.0


def main(outdir: Path) -> None:
    outdir.mkdir(parents=True, exist_ok=True)
    shape = CreepSpectrum((J1, J2), (LAM1, RATIO * LAM1))  # J_i·F_ext [m], λ_i [s]
    p = GrowthParameters.from_flat_spectrum(
        shape,
        material=False,
        free_amplitude=10e-9,
        j0_fext=J1 + J2,  # the amplitude and mean time of this very shape: no rescaling
        relaxation_time=(J1 * LAM1 + J2 * RATIO * LAM1) / (J1 + J2),
    )
    res = simulate(p, "kv")
    c = curve_from_result(res, n_points=600, duration=res.time[-1], noise=0.05e-9, lead=20)
    seg = c.retract
    assert seg.time is not None
    rows = "\n".join(
        f"{t * 1e3:.12g},{z * 1e9:.12g},{a * 1e9:.12g}"
        for t, z, a in zip(seg.time, seg.piezo, seg.amplitude, strict=True)
    )
    (outdir / "curve.csv").write_text(
        "# segment: retract\ntime [ms],z [nm],amplitude [nm]\n" + rows + "\n"
    )
    common = ["--free-amplitude", "10nm", "--piezo-velocity", "400nm/s"]
    common += ["--fix", "cutoff_distance=3nm", "--json"]
    fit = [sys.executable, "-m", "tapgrowth", "fit", "curve.csv"]

    def run(*args: str) -> dict[str, object]:
        out = subprocess.run(
            [*fit, *args, *common], cwd=outdir, capture_output=True, text=True, check=True
        )
        return dict(json.loads(out.stdout))

    d = run("--model", "kv2")
    pars = d["parameters"]
    assert isinstance(pars, dict)
    for name, truth, unit, factor in (
        ("j0_fext_1", J1, "nm", 1e9),
        ("relaxation_time_1", LAM1, "µs", 1e6),
        ("j0_fext_2", J2, "nm", 1e9),
        ("relaxation_time_ratio_2", RATIO, "", 1.0),
        ("alpha", 1.0, "", 1.0),
    ):
        v = pars[name]
        print(
            f"{name:24s} = {v['value'] * factor:9.4g} ± {v['stderr'] * factor:.2g} {unit:3s}"
            f"(truth {truth * factor:g})"
        )
    print(f"reduced chi2 {d['reduced_chi2']:.3f}")
    cmp = run("--compare", "kv,kv2")
    curves = cmp["curves"]
    assert isinstance(curves, list)
    for m in curves[0]["models"]:
        print(
            f"{m['model']:4s}: reduced chi2 {m['reduced_chi2']:6.3f}, AIC {m['aic']:.1f}, "
            f"BIC {m['bic']:.1f}"
        )
    print("preferred:", curves[0]["preferred"])


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("fit_elements"))
