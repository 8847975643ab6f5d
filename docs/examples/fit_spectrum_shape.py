"""Fit a curve with a creep-spectrum shape read from a file (docs/polymers.md, "Fits").

Writes into OUTDIR a retract curve of the kv model for a polymer of three retardation
elements and a glassy part (J0·F_ext = 14 nm, τN = 200 µs, A_f = 10 nm, 0.05 nm of noise)
and that shape as a two-column creep file, then runs

    tapgrowth fit curve.csv --model kv-spectrum --creep-spectrum shape.txt \\
        --glassy-compliance 0.3 --free-amplitude 10nm --piezo-velocity 400nm/s \\
        --fix cutoff_distance=3nm

and the same fit with the registered default shape (two equal elements a decade apart):
the file's shape recovers the amplitude and the time shift at a reduced χ² of 1, the
default one does not.  A force-volume map or several files take the same flags
(``--workers 2`` for a process pool, ``--dask``), as do ``--method mcmc``, ``--profile``
and ``--compare kv,kv-spectrum``.

Run:  python docs/examples/fit_spectrum_shape.py [OUTDIR]   (about 10 s)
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


def main(outdir: Path) -> None:
    outdir.mkdir(parents=True, exist_ok=True)
    # the polymer: λ_i = 1, 10, 100 (the shape's own unit), J_i = 1, 2, 1, J_g = 0.3
    shape = CreepSpectrum((1.0, 2.0, 1.0), (1.0, 10.0, 100.0), 0.3)
    (outdir / "shape.txt").write_text("# lambda_i [s]  J_i [1/Pa]\n1 1\n10 2\n100 1\n")
    p = GrowthParameters.from_flat_spectrum(
        shape, material=False, free_amplitude=10e-9, j0_fext=14e-9, relaxation_time=2e-4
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
    base = [sys.executable, "-m", "tapgrowth", "fit", "curve.csv", "--model", "kv-spectrum"]
    common = ["--free-amplitude", "10nm", "--piezo-velocity", "400nm/s"]
    common += ["--fix", "cutoff_distance=3nm", "--json"]
    for label, flags in (
        ("file shape", ["--creep-spectrum", "shape.txt", "--glassy-compliance", "0.3"]),
        ("default shape", []),
    ):
        out = subprocess.run(
            [*base, *flags, *common], cwd=outdir, capture_output=True, text=True, check=True
        ).stdout
        d = json.loads(out)
        pars = d["parameters"]
        sp = d["spectrum"]
        print(
            f"{label:13s}: J0·F_ext = {pars['j0_fext']['value'] * 1e9:.3f} ± "
            f"{pars['j0_fext']['stderr'] * 1e9:.3f} nm (truth 14), τN = "
            f"{pars['relaxation_time']['value'] * 1e6:.1f} ± "
            f"{pars['relaxation_time']['stderr'] * 1e6:.1f} µs (truth 200), reduced chi2 "
            f"{d['reduced_chi2']:.2f}; shape: {sp['elements']} elements, weights "
            f"{[round(w, 3) for w in sp['weights']]}, glassy {sp['glassy_weight']:.3f}"
        )


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("fit_spectrum_shape"))
