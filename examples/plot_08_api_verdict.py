"""
From parameters to a verdict, in Python
=======================================

The reproduction report's rows rest on claims (``sleigh_mj.claims``): each is a test that
runs at any parameter point. Here the claim that eq 18 follows the numerics of eq 12 (Fig 2)
is tested at its caption point and along a line of ``mu``, and its verdict read at each. Full
size: 9 points (a few seconds).
"""

import os

import matplotlib.pyplot as plt
import numpy as np

from sleigh_mj import claims

N = 4 if os.environ.get("SLEIGH_MJ_EXAMPLES") == "small" else 9

c = claims.claim("fig02-averaging")
print(c.text)
holds, value = c.test([c.params], np.zeros((1, 1, 2)))
print(f"at the caption point {c.point}: value {value[0]:.3g}, verdict {c.verdict(bool(holds[0]))}")

# %%
# The same test along ``mu`` (the other parameters at the caption's values).

mus = np.linspace(0.1, 0.3, N)
prms = [c.params.replace(mu=m) for m in mus]
holds, value = c.test(prms, np.zeros((N, 1, 2)))
for m, h, v in zip(mus, holds, value):
    print(f"mu = {m:.3f}: {v:.3g} -> {c.verdict(bool(h))}")

fig, ax = plt.subplots(figsize=(6.0, 3.8))
ax.plot(mus[holds], value[holds], "o", color="C2", label="reproduced")
ax.plot(mus[~holds], value[~holds], "x", color="C3", label=c.verdict(False))
ax.axvline(c.point["mu"], ls=":", color="k", label="caption point")
ax.set_xlabel(r"$\mu$")
ax.set_ylabel("the claim's value (relative difference)")
ax.set_title(c.name)
ax.legend()
fig.tight_layout()
plt.show()
