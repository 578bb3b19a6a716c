"""Fig 13: the thin attractor at mu = 0.6, s = 0.2 for nu1 = 0, 0.05, 0.1; exponents, D_KY."""

import math

import numpy as np

from sleigh_mj import chaos, preset, reduced
from sleigh_mj.report.figkit import row, save, style, verdict

PRESETS = ["fig13a", "fig13b", "fig13c"]  # nu1 = 0, 0.05, 0.1
START = (0.5, 0.0)
TRANSIENT, POINTS, LYAP = 1000, 20000, 50000
QUICK = dict(POINTS=3000, LYAP=20000)


def _ky(ly) -> str:
    """D_KY of a converged chaos, or "none" (the convergence rule found none)."""
    return "none" if ly.kaplan_yorke is None else f"{ly.kaplan_yorke:.3f}"


def main(out_dir, *, quick=False, workers=None):
    n = QUICK["POINTS"] if quick else POINTS
    nl = QUICK["LYAP"] if quick else LYAP
    plt = style()
    fig, axs = plt.subplots(1, 3, figsize=(12, 3.9))
    kys, txt = [], []
    for ax, name in zip(axs, PRESETS):
        prm = preset(name)
        st = reduced.poincare_map(prm, *START, TRANSIENT)[-1]
        pts = reduced.poincare_map(prm, *st, n)
        ly = chaos.lyapunov(prm, *st, transient=0, periods=nl)
        ax.plot(pts[:, 0], pts[:, 1], ".", ms=0.6, color="k")
        ax.set_title(f"$\\nu_1={prm.nu1:g}$")
        ax.text(
            0.02,
            0.02,
            f"$\\Lambda$ = {ly.exponents[0]:.3f}, {ly.exponents[1]:.3f}\n$D_{{KY}}$ = {_ky(ly)}",
            transform=ax.transAxes,
            fontsize=8,
            va="bottom",
        )
        ax.set_xlabel(r"$p$")
        ax.set_ylabel(r"$q$")
        kys.append(math.nan if ly.kaplan_yorke is None else ly.kaplan_yorke)
        txt.append(
            f"nu1 = {prm.nu1:g}: {ly.exponents[0]:.3f}, {ly.exponents[1]:.3f}, D_KY = {_ky(ly)}"
        )
    fig.suptitle(
        "Fig 13: stroboscopic attractors, $\\varepsilon=1, a=0.5, I_0=0.05, s=0.2, "
        "\\mu=0.6, \\nu_3=0$",
        fontsize=9,
    )
    png = save(fig, out_dir, "fig13")
    spread = float(np.max(kys) - np.min(kys))  # NaN where a level has no dimension
    rows = [
        row(
            "fig13",
            "the Kaplan-Yorke dimension hardly changes with friction",
            "almost unchanged (values only in the missing figure)",
            "; ".join(txt) + f"; spread {spread:.3f}",
            verdict(bool(spread < 0.1 and min(kys) > 1), differs=True),
            conditions=f"presets {PRESETS}, from {START} after {TRANSIENT} periods",
            value=spread,
        )
    ]
    return {"png": png, "rows": rows}


if __name__ == "__main__":
    import sys

    print(main(sys.argv[1] if len(sys.argv) > 1 else "out", quick="--quick" in sys.argv))
