"""Fig 12: Lyapunov charts on (mu, s) without friction and with nu1 = 0.05, 0.1."""

import numpy as np

from sleigh_mj import SleighParams, charts
from sleigh_mj.report.figkit import row, save, style, verdict

BASE = dict(eps=1.0, a=0.5, I0=0.05, nu3=0.0)
NU1 = [0.0, 0.05, 0.1]
MU_RANGE, S_RANGE = (0.02, 0.98), (0.0, 1.0)
GRID = (300, 300)
TRANSIENT, PERIODS = 1000, 1000
START = (5.0, 0.0)
CHAOS = 0.01  # L1 above this counts as chaos
# Fig 11's two kinds of chaos: fat attractors (mu < 0.5) and thin ones (mu > 0.6, s < 0.4)
FAT = dict(mu=(0.02, 0.5), s=(0.0, 1.0))
THIN = dict(mu=(0.6, 0.98), s=(0.0, 0.4))
QUICK = dict(GRID=(24, 24), TRANSIENT=200, PERIODS=200)


def _frac(res, box):
    M, S = np.meshgrid(res["x"], res["y"])
    sel = (M >= box["mu"][0]) & (M <= box["mu"][1]) & (S >= box["s"][0]) & (S <= box["s"][1])
    return float(np.nanmean(np.where(res["escaped"], 0.0, res["L1"] > CHAOS)[sel]))


def main(out_dir, *, quick=False, workers=None):
    nx, ny = QUICK["GRID"] if quick else GRID
    tr = QUICK["TRANSIENT"] if quick else TRANSIENT
    per = QUICK["PERIODS"] if quick else PERIODS
    plt = style()
    from matplotlib.colors import TwoSlopeNorm

    fig, axs = plt.subplots(1, 3, figsize=(13, 3.9))
    fat, thin = [], []
    for ax, nu1 in zip(axs, NU1):
        base = SleighParams(mu=0.5, s=0.5, nu1=nu1, **BASE)
        res = charts.chart(
            "lyapunov",
            base,
            ("mu", *MU_RANGE, nx),
            ("s", *S_RANGE, ny),
            out=f"{out_dir}/fig12_nu1_{nu1:g}.npz",
            p0=START[0],
            q0=START[1],
            transient=tr,
            periods=per,
            workers=workers,
        )
        L1 = np.ma.masked_invalid(np.where(res["escaped"], np.nan, res["L1"]))
        im = ax.imshow(
            L1,
            origin="lower",
            aspect="auto",
            cmap="RdYlBu_r",
            extent=[*MU_RANGE, *S_RANGE],
            interpolation="nearest",
            norm=TwoSlopeNorm(0.0, -2.0, 1.5),
        )
        ax.set_title(rf"$\nu_1={nu1:g}$")
        ax.set_xlabel(r"$\mu$")
        ax.set_ylabel(r"$s$")
        fat.append(_frac(res, FAT))
        thin.append(_frac(res, THIN))
    fig.colorbar(im, ax=axs, label=r"$\Lambda_1$ (per period)")
    fig.suptitle("Fig 12: $\\varepsilon=1, a=0.5, I_0=0.05, \\nu_3=0$, from $p=5, q=0$", fontsize=9)
    png = save(fig, out_dir, "fig12")
    washed = fat[-1] < 0.5 * fat[0]
    kept = thin[-1] > 0.5 * thin[0] and thin[0] > 0.2
    rows = [
        row(
            "fig12",
            "friction washes out the chaos of fat attractors but keeps the thin ones",
            "fat-attractor chaos replaced by regular motion; thin attractors survive",
            "chaotic share (L1 > 0.01), fat region mu < 0.5: "
            + ", ".join(f"{f:.0%}" for f in fat)
            + "; thin region mu > 0.6, s < 0.4: "
            + ", ".join(f"{t:.0%}" for t in thin)
            + f" (nu1 = {', '.join(map(str, NU1))})",
            verdict(washed and kept, differs=True),
            conditions=f"{BASE}, from {START}, grid {nx} x {ny}, {tr} + {per} periods",
            value=fat[-1] / max(fat[0], 1e-9),
        )
    ]
    return {"png": png, "rows": rows}


if __name__ == "__main__":
    import sys

    print(main(sys.argv[1] if len(sys.argv) > 1 else "out", quick="--quick" in sys.argv))
