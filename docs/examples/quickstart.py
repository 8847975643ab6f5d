"""Quickstart: the Fig. 7 family with three models, printed as a table and saved as a plot.

Run:  python docs/examples/quickstart.py [OUTDIR]
"""

from __future__ import annotations

import sys
from pathlib import Path

from tapgrowth import GrowthParameters
from tapgrowth.growth import simulate
from tapgrowth.plotting import pyplot

out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(".")
base = GrowthParameters()  # J0F_ext = 15 nm, tau_N = 143 us, d_c = 3 nm, v_p = 400 nm/s

plt = pyplot()
fig, ax = plt.subplots(figsize=(6, 4))
print(f"{'A_f [nm]':>8s} {'elapsed':>10s} {'kelvin-voigt':>13s} {'kv':>10s}")
for af in (8e-9, 10e-9, 12e-9, 15e-9, 18e-9, 22e-9, 30e-9):
    p = base.replace(free_amplitude=af)
    runs = [
        simulate(p, "map", reading="elapsed"),
        simulate(p, "map", reading="kelvin-voigt"),
        simulate(p, "kv"),
    ]
    cells = [
        "collapse" if r.summary.collapsed else f"{r.summary.min_amplitude * 1e9:.2f}" for r in runs
    ]
    print(f"{af * 1e9:8.0f} {cells[0]:>10s} {cells[1]:>13s} {cells[2]:>10s}")
    runs[2].plot(ax=ax, label=f"A_f = {af * 1e9:.0f} nm")
ax.legend(fontsize=7)
fig.savefig(out / "quickstart_fig7.png", dpi=100)
print(f"plot written to {out / 'quickstart_fig7.png'}")
