"""
Fig 10g's attractor: ideal and physical knife
=============================================

The chaotic attractor of the stroboscopic map at Fig 10g (``mu = 0.89, nu1 = 0.35``), as
the reduced model draws it (the ideal knife), with the points of a MuJoCo sleigh whose knife
is a skate: a blade touching the floor with anisotropic friction, at its default normal load
of 4, whose friction cone holds Fig 10g's reaction force. Point by point the two orbits part
within a few periods (chaos), but both fill the same cloud. Full size: 3000 reduced periods,
400 skate periods (about 13 s).
"""

import os

import matplotlib.pyplot as plt

from sleigh_mj import knives, preset, reduced

SMALL = os.environ.get("SLEIGH_MJ_EXAMPLES") == "small"
PERIODS, KNIFE_PERIODS = (500, 60) if SMALL else (3000, 400)

prm = preset("fig10g")
pts = reduced.poincare_map(prm, 0.5, 0.0, PERIODS)[50:]  # (n, 2): p, q at tau = 2*pi*n
skate = knives.simulate(prm, "skate", p0=0.5, q0=0.0, periods=KNIFE_PERIODS)

# %%
fig, ax = plt.subplots(figsize=(6.0, 4.4))
ax.plot(pts[:, 0], pts[:, 1], ".", ms=1.5, color="0.5", label="reduced model (ideal knife)")
ax.plot(
    skate["poincare_p"][5:],
    skate["poincare_q"][5:],
    ".",
    ms=4,
    color="C3",
    label="MuJoCo, skate knife",
)
ax.set_xlabel(r"$p$ at $\tau = 2\pi n$")
ax.set_ylabel(r"$q$ at $\tau = 2\pi n$")
ax.set_title("Fig 10g: the chaotic attractor")
ax.legend(loc="lower right")
fig.tight_layout()
plt.show()
