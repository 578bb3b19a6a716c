"""
The damper's convergence against k
==================================

A physical knife edge: a lateral damper at R (force ``-k*v_lat``) instead of the ideal
constraint, the mass driven by a Scotch yoke. As ``k`` grows the sleigh converges to the
nonholonomic one, roughly like ``1/k`` (Eldering 2016), down to the floor of the time step.
Each point is ``knives.validate`` at Fig 2 from rest. Full size: 20 periods at 7 values of
``k`` (about 3 s).
"""

import os

import matplotlib.pyplot as plt
import numpy as np

from sleigh_mj import knives, preset

SMALL = os.environ.get("SLEIGH_MJ_EXAMPLES") == "small"
PERIODS = 4 if SMALL else 20
KS = [3.0, 10.0, 30.0, 100.0, 1000.0] if SMALL else [3.0, 10.0, 30.0, 100.0, 300.0, 1000.0, 10000.0]

prm = preset("fig2")
err = []
for k in KS:
    out = knives.validate(prm, "damper", periods=PERIODS, knife_k=k)
    err.append(out.p_rel_err)
    print(f"k = {k:7g}: p_rel_err {out.p_rel_err:.2e}, verdict: {out.knife_verdict}")

# %%
ks = np.array(KS)
fig, ax = plt.subplots(figsize=(6.0, 4.0))
ax.loglog(ks, err, "o-", label=f"damper + yoke, {PERIODS} periods")
ax.loglog(ks, err[0] * ks[0] / ks, "k:", label=r"slope $1/k$")
ax.set_xlabel(r"damping $k$")
ax.set_ylabel(r"$p$ error against the reduced model")
ax.set_title("Fig 2 from rest: a physical knife converging")
ax.legend()
fig.tight_layout()
plt.show()
