"""Fig 11b under scrutiny: where on the (mu, s) plane of Fig 11 the paper's D_KY = 1.84 holds.

The claim's nearest-holding search (``sleigh-mj scrutinize --claim fig11b-ky``: a chart over
Fig 11's plane, then bisection towards the caption point) gives the nearest point where the
attractor reached from (p, q) = (5, 0) has D_KY within the claim's tolerance of 1.84.  This
script draws the Kaplan-Yorke dimension of a chart around the caption's point and that
point, at a resolution that resolves the boundary, with both points marked.
"""

import numpy as np

from sleigh_mj import chaos, charts, claims, scrutiny
from sleigh_mj.report.figkit import save, style

CLAIM = "fig11b-ky"
PAPER_KY = 1.84
TOL = 0.05  # the claim's tolerance on D_KY (the larger of 0.05 and twice its error)
GRID = (80, 80)  # (mu, s)
TRANSIENT, PERIODS = 1000, 1000
PAD = 0.3  # the window: the two points' box, widened by this share (at least 0.1 wide)
# the quick run's nearest-holding search: 8 x 8 charts (the full run's 16 x 16; near the
# edge of chaos the convergence rule runs 4 times as long, so the search costs most)
QUICK = dict(GRID=(24, 24), TRANSIENT=300, PERIODS=300, SAMPLES=16, SEARCH_GRID=8)


def _window(a, b, lo, hi):
    x0, x1 = min(a, b), max(a, b)
    w = max(0.1, (x1 - x0) * (1 + 2 * PAD))
    mid = (x0 + x1) / 2
    return max(lo, mid - w / 2), min(hi, mid + w / 2)


def main(out_dir, *, quick=False, workers=None):
    grid = QUICK["GRID"] if quick else GRID
    transient = QUICK["TRANSIENT"] if quick else TRANSIENT
    periods = QUICK["PERIODS"] if quick else PERIODS
    c = claims.claim(CLAIM)
    res = scrutiny.scrutinize(
        c,
        samples=QUICK["SAMPLES"] if quick else scrutiny.SAMPLES,
        out=f"{out_dir}/scrutiny/{CLAIM}.json",
        workers=workers,
        grid=QUICK["SEARCH_GRID"] if quick else None,
    )
    nh = res["nearest_holding"]
    (mu_name, mu_lo, mu_hi), (s_name, s_lo, s_hi) = c.axes
    p0 = c.point
    p1 = nh["params"] if nh and nh["params"] else p0
    mu_w = _window(p0["mu"], p1["mu"], mu_lo, mu_hi)
    s_w = _window(p0["s"], p1["s"], s_lo, s_hi)
    ch = charts.chart(
        "lyapunov",
        c.params,
        ("mu", *mu_w, grid[0]),
        ("s", *s_w, grid[1]),
        out=f"{out_dir}/scrutiny_fig11b.npz",
        p0=c.start[0],
        q0=c.start[1],
        transient=transient,
        periods=periods,
        workers=workers,
    )
    L1, L2, v = ch["L1"], ch["L2"], ch["verdict"]
    # D_KY of a 2-d map (L1 + L2 < 0): 1 + L1/|L2| where the convergence rule finds a
    # converged chaos, 0 where it finds none (a cycle, a contracting or quasi-periodic
    # orbit), blank where it is undecided or the orbit escaped
    ky = np.where(v == chaos.REGIMES["chaotic"], 1 + L1 / np.abs(L2), 0.0)
    blank = ch["escaped"] | (v == chaos.REGIMES["undecided"])
    ky = np.ma.masked_invalid(np.where(blank, np.nan, ky))
    plt = style()
    fig, ax = plt.subplots(figsize=(7.2, 5.4))
    im = ax.pcolormesh(ch["x"], ch["y"], ky, cmap="viridis", shading="nearest", vmin=0, vmax=2)
    fig.colorbar(im, ax=ax, label=r"$D_{KY}$ from $p=5, q=0$ (0: no chaos; blank: undecided)")
    near = np.abs(ky.filled(np.nan) - PAPER_KY) < TOL
    if near.any():
        ax.contour(ch["x"], ch["y"], near.astype(float), levels=[0.5], colors="w", linewidths=1)
    ax.plot([], [], "w-", label=rf"$|D_{{KY}} - {PAPER_KY}| < {TOL}$ (one start)")
    caption = "none" if res["value"] is None or np.isnan(res["value"]) else f"{res['value']:.2f}"
    ax.plot(p0["mu"], p0["s"], "rX", ms=11, label=f"caption (b): D_KY = {caption}")
    if nh and nh["params"]:
        ax.plot(
            p1["mu"],
            p1["s"],
            "w*",
            ms=14,
            mec="k",
            label=f"nearest holding point: D_KY = {nh['value']:.2f} "
            f"(mu = {p1['mu']:.4f}, s = {p1['s']:.4f}, distance {nh['distance']:.3f})",
        )
    ax.set_xlabel(r"$\mu$")
    ax.set_ylabel(r"$s$")
    ax.set_title(
        f"Fig 11b under scrutiny: where D_KY = {PAPER_KY} holds ({grid[0]} x {grid[1]}, "
        f"{transient} + {periods} periods)"
    )
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), fontsize=7, ncol=1)
    png = save(fig, out_dir, "scrutiny_fig11b")
    return {"png": png, "rows": []}


if __name__ == "__main__":
    import sys

    print(main(sys.argv[1] if len(sys.argv) > 1 else "out", quick="--quick" in sys.argv))
