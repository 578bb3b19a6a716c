"""
Your own MJCF sleigh against the paper's equations
===================================================

A sleigh written in SI units and in its own names (``examples/models/my_sleigh.xml``:
2.5 kg, turned 90 degrees in the world, a sphere as its moving mass) is read as the paper's
system (``user.from_mjcf``): its parameters come from the compiled model, in units of its
total mass, of ``1/omega`` and of its length unit. Its own bodies then run with the exact
knife and drive (``user.exact_model``) against eq 12 at the parameters read. Full size: 40
periods from rest (a few seconds).
"""

import math
import os

import matplotlib.pyplot as plt

from sleigh_mj import crossval, reduced, user

PERIODS = 10 if os.environ.get("SLEIGH_MJ_EXAMPLES") == "small" else 40
# the example's folder (sphinx-gallery runs it there, without __file__)
HERE = os.path.dirname(os.path.abspath(__file__)) if "__file__" in globals() else os.getcwd()
MODEL = os.path.join(HERE, "models", "my_sleigh.xml")

u = user.from_mjcf(MODEL, knife_site="blade_tip", mass_joint="shuttle", eps=0.15, omega=math.pi)
print(u.params)
for row in u.read_from:
    print(f"{row['quantity']:<4} {row['value']:.6g}  {row['element']}")

# %%
# Its bodies with the exact knife at its site, against the reduced model.

full = crossval.simulate_fullbody(u.params, periods=PERIODS, samples=16, model=user.exact_model(u))
red = reduced.trajectory(u.params, 0.0, 0.0, PERIODS, samples=16)
err = abs(full["p"] - red.p).max() / abs(red.p).max()
print(f"p relative error over {PERIODS} periods: {err:.2e}")

fig, ax = plt.subplots(figsize=(6.0, 3.8))
ax.plot(red.tau / (2 * math.pi), red.p, color="C0", lw=2.5, label="reduced model (eq 12)")
ax.plot(
    full["tau"] / (2 * math.pi),
    full["p"],
    "--",
    color="C3",
    label="my_sleigh.xml, exact knife",
)
ax.set_xlabel("periods of the drive")
ax.set_ylabel(r"momentum $p$ (units of $M$, $1/\omega$, m)")
ax.set_title(
    f"my_sleigh.xml: mu={u.params.mu:g}, I0={u.params.I0:g}, a={u.params.a:g}, s={u.params.s:g}"
)
ax.legend()
fig.tight_layout()
plt.show()
