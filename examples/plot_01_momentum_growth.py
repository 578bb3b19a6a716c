"""
Fig 2: momentum growth, full body over reduced
==============================================

From rest, the oscillating mass drives the sleigh forward; friction stops the growth at the
level of eq 22. The MuJoCo full body (a platform, a slide-driven mass, the knife edge as a
velocity equality) runs beside the reduced equation (eq 12) from the same state, and the
averaged equation (eq 18) follows both. Full size: 1000 periods (about 8 s).
"""

import os

import matplotlib.pyplot as plt
import numpy as np

from sleigh_mj import averaging, crossval, preset, reduced

PERIODS = 100 if os.environ.get("SLEIGH_MJ_EXAMPLES") == "small" else 1000

prm = preset("fig2")  # mu=0.2, I0=1, a=1, s=3, eps=0.3, nu1=0.001, nu3=0
tr = reduced.trajectory(prm, 0.0, 0.0, PERIODS, samples=2)
tau = tr.tau[::2]  # the strobe times 2*pi*n
p_avg = averaging.integrate_averaged(prm, tau)
fb = crossval.simulate_fullbody(prm, periods=PERIODS, samples=2, steps_per_period=400)

err = np.abs(fb["poincare_p"] - tr.poincare_p).max() / np.abs(tr.poincare_p).max()
print(f"full body against eq 12 over {PERIODS} periods: {err:.1e} relative")

# %%
# The full body lies on the reduced curve to about 1e-9; eq 18 averages the oscillation
# out, and eq 22 gives the level the momentum tends to.

fig, ax = plt.subplots(figsize=(6.4, 4.0))
ax.plot(tau, tr.poincare_p, lw=2.5, color="0.75", label="reduced, eq 12")
ax.plot(fb["tau"][::2], fb["poincare_p"], "--", color="k", lw=1, label="MuJoCo full body")
ax.plot(
    tau[:: max(1, PERIODS // 25)],
    p_avg[:: max(1, PERIODS // 25)],
    "o",
    ms=3,
    label="averaged, eq 18",
)
ax.axhline(averaging.steady_momentum(prm), ls=":", color="C3", label="steady level, eq 22")
ax.set_xlabel(r"$\tau$")
ax.set_ylabel(r"longitudinal momentum $p$ at $\tau = 2\pi n$")
ax.set_title("Fig 2 point from rest")
ax.legend(loc="lower right")
fig.tight_layout()
plt.show()
