"""
The knife's reaction force against eq 10a
=========================================

The knife edge's multiplier in the MuJoCo full body is the lateral force the floor exerts on
the blade. The paper gives it in closed form along an orbit (eq 10a). Here both are drawn at
Fig 6b's parameters from the start ``(p, q) = (0.1, 0.1)``. Full size: 12 periods (a few
seconds).
"""

import os

import matplotlib.pyplot as plt
import numpy as np

from sleigh_mj import crossval, preset, reduced

PERIODS = 3 if os.environ.get("SLEIGH_MJ_EXAMPLES") == "small" else 12

prm = preset("fig6b")
fb = crossval.simulate_fullbody(prm, p0=0.1, q0=0.1, periods=PERIODS, samples=32)
ref = reduced.reaction_force(fb["tau"], fb["p"], fb["q"], prm)  # eq 10a on the full body's p, q
err = np.abs(fb["F"] - ref).max() / np.abs(ref).max()
print(f"multiplier against eq 10a: {err:.1e} relative")

# %%
fig, ax = plt.subplots(figsize=(6.4, 3.8))
ax.plot(fb["tau"], ref, lw=2.5, color="0.75", label="eq 10a")
ax.plot(fb["tau"], fb["F"], "k.", ms=2.5, label="MuJoCo multiplier")
ax.set_xlabel(r"$\tau$")
ax.set_ylabel(r"reaction force $F$")
ax.set_title(f"Fig 6b: $s = {prm.s:g}$, from $(p, q) = (0.1, 0.1)$")
ax.legend(loc="upper left")
fig.tight_layout()
plt.show()
