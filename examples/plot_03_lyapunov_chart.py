"""
A Lyapunov chart
================

The largest Lyapunov exponent of the stroboscopic map over two parameters, around Fig 10g:
``mu`` against the friction ``nu1``. Positive values (warm colours) are chaos, negative ones
regular attractors; the paper's Fig 8b draws the same chart at 300 x 300 points. Full size:
40 x 40 points of 300 + 300 periods (about 4 s on one core).
"""

import os
import tempfile

import matplotlib.pyplot as plt
import numpy as np

from sleigh_mj import charts, preset

SMALL = os.environ.get("SLEIGH_MJ_EXAMPLES") == "small"
N, PERIODS = (16, 100) if SMALL else (40, 300)

with tempfile.TemporaryDirectory() as tmp:
    res = charts.chart(
        "lyapunov",
        preset("fig10g"),
        ("mu", 0.7, 0.95, N),
        ("nu1", 0.2, 0.5, N),
        out=os.path.join(tmp, "chart.npz"),
        p0=0.5,
        transient=PERIODS,
        periods=PERIODS,
        workers=1,
    )
L1 = np.where(res["escaped"], np.nan, res["L1"])
print(f"chaotic points (L1 > 0.002): {np.mean(L1 > 0.002):.0%}")

# %%
fig, ax = plt.subplots(figsize=(6.0, 4.4))
im = ax.pcolormesh(res["x"], res["y"], L1, cmap="RdBu_r", vmin=-1.5, vmax=1.5, shading="nearest")
fig.colorbar(im, ax=ax, label=r"largest exponent $L_1$ (per period)")
ax.plot([0.89], [0.35], "k*", ms=12, label="Fig 10g")
ax.set_xlabel(r"$\mu$")
ax.set_ylabel(r"$\nu_1$")
ax.set_title("Lyapunov chart around Fig 10g")
ax.legend(loc="upper left")
fig.tight_layout()
plt.show()
