"""Fig 11: Lyapunov chart of the frictionless system on (mu, s) and phase portraits (a)-(c)."""

import numpy as np

from sleigh_mj import SleighParams, chaos, charts, preset, reduced
from sleigh_mj.figkit import row, save, style, verdict

BASE = dict(eps=1.0, a=0.5, I0=0.05, nu1=0.0, nu3=0.0)
MU_RANGE, S_RANGE = (0.02, 0.98), (0.0, 1.0)
GRID = (300, 300)
TRANSIENT, PERIODS = 1000, 1000
START = (5.0, 0.0)  # "identical initial conditions (p = 5, q = 0, tau = 0)"
PORTRAIT_STARTS = [(5.0, 0.0), (1.0, 0.0), (0.3, 0.1), (-0.5, 0.2), (2.0, -0.3), (0.0, 0.4)]
PORTRAIT_POINTS = 1500
KY_PERIODS = 50000
PAPER_KY = {"fig11a": 1.54, "fig11b": 1.84, "fig11c": 1.17}
# other starts tried where the paper's start gives no chaos
SCAN = [(p, q) for p in (-5, -3, -2, -1, -0.5, 0, 0.5, 1, 2, 3) for q in (-0.5, 0, 0.5)]
QUICK = dict(GRID=(24, 24), TRANSIENT=200, PERIODS=200, PORTRAIT_POINTS=400, KY_PERIODS=20000)


def main(out_dir, *, quick=False, workers=None):
    c = QUICK if quick else dict(GRID=GRID, TRANSIENT=TRANSIENT, PERIODS=PERIODS,
                                 PORTRAIT_POINTS=PORTRAIT_POINTS, KY_PERIODS=KY_PERIODS)
    nx, ny = c["GRID"]
    base = SleighParams(mu=0.5, s=0.5, **BASE)
    res = charts.chart("lyapunov", base, ("mu", *MU_RANGE, nx), ("s", *S_RANGE, ny),
                       out=f"{out_dir}/fig11.npz", p0=START[0], q0=START[1],
                       transient=c["TRANSIENT"], periods=c["PERIODS"], workers=workers)
    plt = style()
    fig = plt.figure(figsize=(12, 8.5))
    gs = fig.add_gridspec(2, 3, height_ratios=[1.1, 1])
    ax = fig.add_subplot(gs[0, 0:2])
    axt = fig.add_subplot(gs[0, 2])
    axt.axis("off")
    from matplotlib.colors import TwoSlopeNorm

    L1 = np.ma.masked_invalid(np.where(res["escaped"], np.nan, res["L1"]))
    im = ax.imshow(L1, origin="lower", aspect="auto", cmap="RdYlBu_r",
                   extent=[*MU_RANGE, *S_RANGE], interpolation="nearest",
                   norm=TwoSlopeNorm(0.0, min(-1e-3, float(L1.min())), max(1e-3, float(L1.max()))))
    fig.colorbar(im, ax=ax, label=r"$\Lambda_1$ (per period)")
    ax.set_xlabel(r"$\mu$")
    ax.set_ylabel(r"$s$")
    ax.set_title(r"Lyapunov chart, $\nu_1=\nu_3=0$, from $p=5, q=0$")
    rows = []
    for k, name in enumerate(("fig11a", "fig11b", "fig11c")):
        prm = preset(name)
        ax.plot(prm.mu, prm.s, "k*", ms=9)
        ax.annotate(f"({name[-1]})", (prm.mu, prm.s), textcoords="offset points", xytext=(5, 5))
        axp = fig.add_subplot(gs[1, k])
        for j, st in enumerate(PORTRAIT_STARTS):
            pts = reduced.poincare_map(prm, *st, c["PORTRAIT_POINTS"], on_escape="truncate")
            axp.plot(pts[50:, 0], pts[50:, 1], ".", ms=0.8, color=f"C{j}")
        ly = chaos.lyapunov(prm, *START, transient=1000, periods=c["KY_PERIODS"])
        ky = ly.kaplan_yorke
        axp.set_title(f"({name[-1]}) $\\mu={prm.mu:g}, s={prm.s:g}$\n$\\Lambda$ = "
                      f"{ly.exponents[0]:.3f}, {ly.exponents[1]:.3f}; $D_{{KY}}$ = {ky:.2f}")
        axp.set_xlabel(r"$p$")
        axp.set_ylabel(r"$q$")
        se_ky = (ly.stderr[0] / abs(ly.exponents[1])
                 + ly.exponents[0] * ly.stderr[1] / ly.exponents[1] ** 2) if ky > 0 else 0.0
        good = abs(ky - PAPER_KY[name]) < max(0.05, 2 * se_ky)
        extra = ""
        if ly.exponents[0] <= 0:
            hits = [st for st in SCAN if chaos.lyapunov(prm, *st, transient=500, periods=5000)
                    .exponents[0] > 0.01]
            extra = (f"; of {len(SCAN)} other starts (p0 in -5..3, q0 in -0.5..0.5) "
                     f"{len(hits)} reach a chaotic orbit")
        rows.append(row("fig11", f"Kaplan-Yorke dimension, Fig 11{name[-1]}",
                        f"{PAPER_KY[name]}", f"{ky:.3f} +- {se_ky:.3f} (exponents "
                        f"{ly.exponents[0]:.4f} +- {ly.stderr[0]:.4f}, {ly.exponents[1]:.4f} +- "
                        f"{ly.stderr[1]:.4f})" + ("" if ly.exponents[0] > 0 else
                                                  "; from p = 5, q = 0 the orbit goes to a "
                                                  "regular (non-chaotic) attractor") + extra,
                        verdict(good, differs=ky > 0), conditions=f"{name}: {prm.as_dict()}, "
                        f"from (p, q) = {START}, 1000 + {c['KY_PERIODS']} periods", value=ky))
    axt.text(0.0, 0.9, "Kaplan-Yorke dimension\n(from p = 5, q = 0)\n\n" + "\n".join(
        f"({r['claim'][-1]})  paper {r['paper']},  here {r['value']:.3f}" for r in rows),
        va="top", fontsize=9, family="monospace")
    fig.suptitle("Fig 11: frictionless sleigh, $\\varepsilon=1, a=0.5, I_0=0.05$", fontsize=9)
    fig.subplots_adjust(hspace=0.35, wspace=0.3)
    png = save(fig, out_dir, "fig11")
    return {"png": png, "rows": rows}


if __name__ == "__main__":
    import sys

    print(main(sys.argv[1] if len(sys.argv) > 1 else "out", quick="--quick" in sys.argv))
