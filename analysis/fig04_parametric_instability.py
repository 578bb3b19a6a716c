"""Fig 4: zones of parametric instability (monodromy of eq 24) on the (nu1, mu) plane."""

import numpy as np

from sleigh_mj import chaos, charts, preset
from sleigh_mj.report.figkit import row, save, style, verdict

BASE = preset("fig4")  # a = s = 0: D = 0 and J = I0 = 0.15, eps = 1
NU3_LEVELS = [0.0, 0.1, 0.2, 0.4]
NU1_RANGE, MU_RANGE = (0.0, 1.0), (0.3, 0.99)
GRID = (300, 300)
QUICK = dict(GRID=(40, 40))


def main(out_dir, *, quick=False, workers=None):
    nx, ny = QUICK["GRID"] if quick else GRID
    plt = style()
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    mu_min = {}
    for k, nu3 in enumerate(NU3_LEVELS):
        prm = BASE.replace(nu3=nu3)
        res = charts.chart(
            "instability",
            prm,
            ("nu1", *NU1_RANGE, nx),
            ("mu", *MU_RANGE, ny),
            out=f"{out_dir}/fig04_nu3_{nu3:g}.npz",
            workers=workers,
        )
        lam = np.log(res["multiplier_abs"][0])
        bad = res["unstable"]
        color = f"C{k}"
        if bad.any():
            ax.contourf(
                res["x"], res["y"], bad.astype(float), levels=[0.5, 1.5], colors=[color], alpha=0.18
            )
            cs = ax.contour(res["x"], res["y"], lam, levels=[0.0], colors=[color])
            ax.clabel(cs, fmt={0.0: f"{nu3:g}"}, fontsize=8)
            mu_min[nu3] = float(res["y"][np.nonzero(bad.any(axis=1))[0][0]])
        ax.plot([], [], color=color, label=rf"$\nu_3={nu3:g}$")
        if nu3 == 0.1:
            at_zero = bool(bad[:, 0].any())
    ax.set_xlabel(r"$\nu_1$")
    ax.set_ylabel(r"$\mu$")
    ax.set_title(r"Fig 4: $\max|\lambda|>1$ of the monodromy matrix, $J=0.15, \varepsilon=1$")
    ax.legend(title="instability border", loc="lower right")
    png = save(fig, out_dir, "fig04")
    m0 = chaos.monodromy(BASE.replace(nu1=0.0, nu3=0.0))
    free = float(np.abs(m0["multipliers"]).max())
    rows = [
        row(
            "fig04",
            "parametric instability needs a large oscillating mass",
            "acceleration only when mu is large enough",
            "smallest unstable mu: "
            + ", ".join(
                (f"{mu_min[v]:.3f}" if v in mu_min else f"none up to mu = {MU_RANGE[1]:g}")
                + f" (nu3={v:g})"
                for v in NU3_LEVELS
            ),
            verdict(bool(mu_min) and min(mu_min.values()) > 0.5, differs=True),
            conditions=f"{BASE.as_dict()}, nu1 in {NU1_RANGE}, grid {nx} x {ny}",
            value=min(mu_min.values()) if mu_min else None,
        ),
        row(
            "fig04",
            "without friction there is no parametric growth (z = const)",
            "dissipation is necessary",
            f"max|lambda| at nu1 = nu3 = 0: {free:.12f}; unstable "
            f"points at nu1 = 0 (nu3 = 0.1): {at_zero}",
            verdict(abs(free - 1) < 1e-9 and not at_zero),
            conditions="mu = 0.85",
            value=free,
        ),
    ]
    return {"png": png, "rows": rows}


if __name__ == "__main__":
    import sys

    print(main(sys.argv[1] if len(sys.argv) > 1 else "out", quick="--quick" in sys.argv))
