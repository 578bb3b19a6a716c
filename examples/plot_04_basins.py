"""
A basin chart
=============

Which attractor each start reaches. At Fig 10d the map has two asymmetric chaotic attractors,
mirror images under eq 9's symmetry; a chart over the starts ``(p0, q0)`` labels each start
by the attractor it ends on (:func:`sleigh_mj.chaos.identify_attractors`). Full size: 40 x 40
starts of 300 + 300 periods (about 5 s on one core).
"""

import os
import tempfile

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import ListedColormap

from sleigh_mj import charts, preset

SMALL = os.environ.get("SLEIGH_MJ_EXAMPLES") == "small"
N, PERIODS = (12, 100) if SMALL else (40, 300)

with tempfile.TemporaryDirectory() as tmp:
    bas = charts.basins(
        preset("fig10d"),
        (-2.0, 4.0, N),
        (-2.0, 2.0, N),
        out=os.path.join(tmp, "basins.npz"),
        transient=PERIODS,
        periods=PERIODS,
        workers=1,
    )
print(bas["basin_fractions"])

# %%
# Each colour is one attractor (grey: escape); the legend gives its share of the starts.

atts = bas["attractors"]
colours = ["0.6"] + [f"C{i}" for i in range(len(atts))]
fig, ax = plt.subplots(figsize=(6.0, 4.4))
ax.pcolormesh(
    bas["x"],
    bas["y"],
    np.asarray(bas["basin"]) + 1,
    cmap=ListedColormap(colours),
    vmin=-0.5,
    vmax=len(atts) + 0.5,
    shading="nearest",
)
for i, a in enumerate(atts):
    ax.plot([], [], "s", color=f"C{i}", label=f"{a['label']}: {a['share']:.0%}")
ax.set_xlabel(r"start $p_0$")
ax.set_ylabel(r"start $q_0$")
ax.set_title("Basins at Fig 10d")
ax.legend(loc="upper right", fontsize=8)
fig.tight_layout()
plt.show()
