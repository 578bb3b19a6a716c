"""Fig 11: Lyapunov chart of the frictionless system on (mu, s) and phase portraits (a)-(c)."""

import math

import numpy as np

from sleigh_mj import SleighParams, chaos, charts, kernels, preset, reduced
from sleigh_mj.report.figkit import row, save, style, verdict

BASE = dict(eps=1.0, a=0.5, I0=0.05, nu1=0.0, nu3=0.0)
MU_RANGE, S_RANGE = (0.02, 0.98), (0.0, 1.0)
GRID = (300, 300)
TRANSIENT, PERIODS = 1000, 1000
START = (5.0, 0.0)  # "identical initial conditions (p = 5, q = 0, tau = 0)"
PORTRAIT_STARTS = [(5.0, 0.0), (1.0, 0.0), (0.3, 0.1), (-0.5, 0.2), (2.0, -0.3), (0.0, 0.4)]
PORTRAIT_POINTS = 1500
# Kaplan-Yorke: an ensemble of starts around the attractor point reached from START
# (chaos.lyapunov_ensemble), reported with its between-start error
KY_STARTS, KY_PERIODS = 32, 20000
PAPER_KY = {"fig11a": 1.54, "fig11b": 1.84, "fig11c": 1.17}
# where the paper's start gives no chaos (Fig 11b): basins over initial conditions
BASIN_P0, BASIN_Q0 = (-6.0, 6.0), (-2.0, 2.0)
BASIN_GRID, BASIN_TRANSIENT, BASIN_PERIODS = (100, 100), 1000, 1000
CONTINUE = 20000  # periods the starts not on the main attractor are continued, to check
QUICK = dict(
    GRID=(24, 24),
    TRANSIENT=200,
    PERIODS=200,
    PORTRAIT_POINTS=400,
    KY_STARTS=16,
    KY_PERIODS=5000,
    BASIN_GRID=(30, 30),
    BASIN_TRANSIENT=300,
    BASIN_PERIODS=300,
    CONTINUE=5000,
)


def basin_row(prm, name, out_dir, c, workers):
    """Fig 11b's question, is there a chaotic attractor at all: a basin chart over starts,
    then the starts that did not reach the main attractor continued ``CONTINUE`` periods."""
    nx, ny = c["BASIN_GRID"]
    res = charts.basins(
        prm,
        (*BASIN_P0, nx),
        (*BASIN_Q0, ny),
        out=f"{out_dir}/{name}_basins.npz",
        transient=c["BASIN_TRANSIENT"],
        periods=c["BASIN_PERIODS"],
        workers=workers,
    )
    charts.plot_chart(
        res,
        kind="basins",
        x_name="p0",
        y_name="q0",
        path=f"{out_dir}/{name}_basins.png",
        title=f"({name[-1]}) attractors reached from {nx} x {ny} starts, "
        f"{c['BASIN_TRANSIENT']} + {c['BASIN_PERIODS']} periods",
    )
    atts = res["attractors"]
    chaotic = [a for a in atts if a["regime"] == "chaotic"]
    # continue every start that is not on the main attractor: still chaotic, or in transit?
    X, Y = np.meshgrid(res["x"], res["y"])
    off = (res["basin"] != 0) & ~res["escaped"]
    follow = ""
    if off.any():
        r = chaos.lyapunov_batch(
            np.repeat(kernels.pack(prm)[:, None], int(off.sum()), axis=1),
            X[off],
            Y[off],
            transient=c["CONTINUE"],
            periods=c["BASIN_PERIODS"],
            batches=5,
        )
        tails, alive = chaos.attractor_tails(
            np.repeat(kernels.pack(prm)[:, None], int(off.sum()), axis=1), r["p"], r["q"]
        )
        codes = chaos.classify_batch(tails, r["exponents"], ~(alive & r["alive"]))
        main = atts[0]
        if main["points"] is not None:
            d = np.hypot(tails[-1, 0] - main["point"][0], tails[-1, 1] - main["point"][1])
            onto = int(
                ((codes == main["code"]) & (d < 1e-3 * (1 + np.abs(main["point"]).max()))).sum()
            )
        else:
            onto = 0
        still = int((codes == chaos.REGIMES["chaotic"]).sum())
        follow = (
            f". The {int(off.sum())} starts not on A1 ({main['label']}), run again with "
            f"a {c['CONTINUE']}-period transient: {onto} reach A1 (they were in transit), "
            f"{still} are still chaotic (L1 >= {chaos.ZERO_EXPONENT_TOL}), "
            f"{int(off.sum()) - onto - still} neither"
        )
        n_chaotic_final = still
    else:
        n_chaotic_final = 0
    any_chaos = bool(chaotic) and n_chaotic_final > 0
    shares = "; ".join(
        f"A{i + 1} {a['label']}: {100 * a['share']:.1f} %" for i, a in enumerate(atts)
    ) + (f"; escape: {100 * res['escaped'].mean():.1f} %" if res["escaped"].any() else "")
    quick = " (quick: coarser grid, shorter runs)" if c["BASIN_GRID"] != BASIN_GRID else ""
    computed = (
        f"from {nx * ny} starts, p0 in {list(BASIN_P0)}, q0 in {list(BASIN_Q0)}, "
        f"labels after {c['BASIN_TRANSIENT']} + {c['BASIN_PERIODS']} periods: {shares}"
        + follow
        + ". "
        + (
            "Some starts reach a chaotic attractor"
            if any_chaos
            else "No start reaches a chaotic attractor"
        )
    )
    return row(
        "fig11",
        f"attractors reached from a grid of starts, Fig 11{name[-1]} (basin chart)",
        "a chaotic attractor (Kaplan-Yorke 1.84)",
        computed,
        verdict(any_chaos),
        conditions=f"{name}: {prm.as_dict()}; chaos.basins {nx} x {ny}, "
        f"{c['BASIN_TRANSIENT']} + {c['BASIN_PERIODS']} periods{quick}; "
        f"PNG {name}_basins.png",
        value=n_chaotic_final / (nx * ny),
    )


def main(out_dir, *, quick=False, workers=None):
    c = (
        QUICK
        if quick
        else dict(
            GRID=GRID,
            TRANSIENT=TRANSIENT,
            PERIODS=PERIODS,
            PORTRAIT_POINTS=PORTRAIT_POINTS,
            KY_STARTS=KY_STARTS,
            KY_PERIODS=KY_PERIODS,
            BASIN_GRID=BASIN_GRID,
            BASIN_TRANSIENT=BASIN_TRANSIENT,
            BASIN_PERIODS=BASIN_PERIODS,
            CONTINUE=CONTINUE,
        )
    )
    nx, ny = c["GRID"]
    base = SleighParams(mu=0.5, s=0.5, **BASE)
    res = charts.chart(
        "lyapunov",
        base,
        ("mu", *MU_RANGE, nx),
        ("s", *S_RANGE, ny),
        out=f"{out_dir}/fig11.npz",
        p0=START[0],
        q0=START[1],
        transient=c["TRANSIENT"],
        periods=c["PERIODS"],
        workers=workers,
    )
    plt = style()
    fig = plt.figure(figsize=(12, 8.5))
    gs = fig.add_gridspec(2, 3, height_ratios=[1.1, 1])
    ax = fig.add_subplot(gs[0, 0:2])
    axt = fig.add_subplot(gs[0, 2])
    axt.axis("off")
    from matplotlib.colors import TwoSlopeNorm

    L1 = np.ma.masked_invalid(np.where(res["escaped"], np.nan, res["L1"]))
    im = ax.imshow(
        L1,
        origin="lower",
        aspect="auto",
        cmap="RdYlBu_r",
        extent=[*MU_RANGE, *S_RANGE],
        interpolation="nearest",
        norm=TwoSlopeNorm(0.0, min(-1e-3, float(L1.min())), max(1e-3, float(L1.max()))),
    )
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
        ens = chaos.lyapunov_ensemble(
            prm, *START, starts=c["KY_STARTS"], transient=1000, periods=c["KY_PERIODS"]
        )
        L, se = ens.exponents, ens.stderr
        ky, se_ky = ens.kaplan_yorke, ens.kaplan_yorke_stderr_between
        ky_text = "none" if ky is None else f"{ky:.2f}"  # no converged chaos: no dimension
        axp.set_title(
            f"({name[-1]}) $\\mu={prm.mu:g}, s={prm.s:g}$\n$\\Lambda$ = "
            f"{L[0]:.3f}, {L[1]:.3f}; $D_{{KY}}$ = {ky_text}"
        )
        axp.set_xlabel(r"$p$")
        axp.set_ylabel(r"$q$")
        err = se_ky if np.isfinite(se_ky) else 0.0
        good = ky is not None and abs(ky - PAPER_KY[name]) < max(0.05, 2 * err)
        others = [a for a in ens.attractors[1:]]
        rows.append(
            row(
                "fig11",
                f"Kaplan-Yorke dimension, Fig 11{name[-1]}",
                f"{PAPER_KY[name]}",
                (
                    f"{ky:.3f} +- {err:.3f}"
                    if ky is not None
                    else f"none ({ens.kaplan_yorke_reason})"
                )
                + f" (ensemble of {ens.starts} starts, {ens.members} on "
                f"the main attractor ({ens.regime})"
                + (
                    "; +- is the between-start error, std/sqrt(n); within-orbit batch means "
                    f"give {ens.kaplan_yorke_stderr_within:.3f}"
                    if ky is not None
                    else ""
                )
                + f"; exponents {L[0]:.4f} +- {se[0]:.4f}, {L[1]:.4f} +- {se[1]:.4f}, per-start "
                f"spread of L1 {ens.stderr_between[0] * np.sqrt(ens.members):.4f})"
                + (f"; {ens.escaped} starts escaped" if ens.escaped else "")
                + (
                    "".join(
                        f"; {a['count']} starts on another attractor: {a['label']}" for a in others
                    )
                )
                + (
                    ""
                    if L[0] > 0
                    else "; from p = 5, q = 0 the starts go to a regular (non-chaotic) attractor"
                ),
                verdict(good, differs=ky is not None and ky > 0),
                conditions=f"{name}: {prm.as_dict()}, "
                f"{ens.starts} starts within {ens.start_spread} in p and q of the point "
                f"reached from (p, q) = {START} after 1000 periods, each 1000 + {c['KY_PERIODS']} "
                f"periods (chaos.lyapunov_ensemble, seed 0)",
                value=math.nan if ky is None else ky,
            )
        )
        if L[0] <= 0:
            rows.append(basin_row(prm, name, out_dir, c, workers))
    axt.text(
        0.0,
        0.9,
        "Kaplan-Yorke dimension\n(from p = 5, q = 0)\n\n"
        + "\n".join(
            f"({r['claim'][-1]})  paper {r['paper']},  here {r['value']:.3f}"
            for r in rows
            if r["claim"].startswith("Kaplan-Yorke")
        ),
        va="top",
        fontsize=9,
        family="monospace",
    )
    fig.suptitle("Fig 11: frictionless sleigh, $\\varepsilon=1, a=0.5, I_0=0.05$", fontsize=9)
    fig.subplots_adjust(hspace=0.35, wspace=0.3)
    png = save(fig, out_dir, "fig11")
    return {"png": png, "rows": rows}


if __name__ == "__main__":
    import sys

    print(main(sys.argv[1] if len(sys.argv) > 1 else "out", quick="--quick" in sys.argv))
