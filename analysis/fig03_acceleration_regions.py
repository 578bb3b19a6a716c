"""Fig 3: regions of acceleration on the (s, mu) plane and the momentum reached; eq 22's laws."""

import numpy as np

from sleigh_mj import SleighParams, averaging, kernels, reduced
from sleigh_mj.report.figkit import row, save, style, verdict

BASE = dict(I0=1.0, a=1.0, eps=0.3, nu1=0.001, nu3=0.0)
S_RANGE, MU_RANGE = (-1.0, 6.0), (0.01, 0.99)
GRID = (120, 100)  # (s, mu)
PERIODS = 1000  # "a fairly large time interval (10**3 periods)"
NU1_SWEEP = np.geomspace(1e-6, 1e-1, 11)  # eq 22 laws at the Fig 2 point
QUICK = dict(GRID=(40, 30))


def main(out_dir, *, quick=False, workers=None):
    ns, nm = QUICK["GRID"] if quick else GRID
    s_vals = np.linspace(*S_RANGE, ns)
    mu_vals = np.linspace(*MU_RANGE, nm)
    S, MU = np.meshgrid(s_vals, mu_vals)
    grid = [SleighParams(mu=m, s=s, **BASE) for m, s in zip(MU.ravel(), S.ravel())]
    pts, alive = reduced.poincare_batch(
        kernels.pack_batch(grid), 0.0, 0.0, periods=PERIODS, keep=False
    )
    p_end = pts[0].reshape(S.shape)
    acc = np.array([averaging.accelerating(g) for g in grid]).reshape(S.shape)
    p22 = np.array(
        [averaging.steady_momentum(g) if averaging.accelerating(g) else np.nan for g in grid]
    ).reshape(S.shape)
    Dgrid = np.array([g.D for g in grid]).reshape(S.shape)
    # agreement: where conditions 19 hold p reaches at least half the eq 22 level; where they
    # fail |p| stays below 0.02 (oscillation only)
    ok = np.where(acc, p_end >= 0.5 * p22, np.abs(p_end) <= 0.02)
    agree = float(ok.mean())
    miss = ~ok
    miss_dneg = float((miss & (Dgrid <= 0)).sum() / max(1, miss.sum()))
    plt = style()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4.2))
    a1.contourf(s_vals, mu_vals, (~acc).astype(float), levels=[0.5, 1.5], colors=["0.75"])
    cs = a1.contour(
        s_vals,
        mu_vals,
        np.where(acc, p_end, np.nan),
        levels=[0.05, 0.1, 0.2, 0.3, 0.5],
        colors="k",
        linewidths=0.8,
    )
    a1.clabel(cs, fontsize=7)
    a1.set_xlabel(r"$s$")
    a1.set_ylabel(r"$\mu$")
    a1.set_title(f"acceleration (white, conditions 19) and p after {PERIODS} periods")
    # eq 22: steady momentum against nu1 at the Fig 2 point, with its two laws
    base = SleighParams(mu=0.2, s=3.0, **BASE)
    p22 = np.array([averaging.steady_momentum(base.replace(nu1=v)) for v in NU1_SWEEP])
    lin = np.array(
        [averaging.steady_asymptotes(base.replace(nu1=v))["p_linear"] for v in NU1_SWEEP]
    )
    cub = np.array(
        [averaging.steady_asymptotes(base.replace(nu1=v))["p_cuberoot"] for v in NU1_SWEEP]
    )
    # steady level of the averaged eq 18 (integrated to 8/nu1) and of eq 12 where affordable
    p18 = np.array(
        [averaging.integrate_averaged(base.replace(nu1=v), [8.0 / v])[0] for v in NU1_SWEEP]
    )
    num_nu = [v for v in NU1_SWEEP if v >= 1e-3]
    p12 = [
        reduced.poincare_map(base.replace(nu1=v), 0, 0, int(8.0 / v / (2 * np.pi)) + 1)[-1, 0]
        for v in num_nu
    ]
    a2.loglog(NU1_SWEEP, p22, "k-", label="eq 22 (root)")
    a2.loglog(NU1_SWEEP, lin, "--", label=r"$\nu_1^{-1}$ law")
    a2.loglog(NU1_SWEEP, cub, "--", label=r"$\nu_1^{-1/3}$ law")
    a2.loglog(NU1_SWEEP, p18, "o", ms=4, label="eq 18 at $\\tau = 8/\\nu_1$")
    a2.loglog(num_nu, p12, "s", ms=4, mfc="none", label="eq 12 at $\\tau = 8/\\nu_1$")
    nuc = averaging.steady_asymptotes(base)["nu1_crossover"]
    a2.axvline(nuc, color="gray", lw=0.8, ls=":", label="crossover")
    a2.set_xlabel(r"$\nu_1$")
    a2.set_ylabel(r"steady momentum $p$")
    a2.set_title(r"eq 22 at $s=3, \mu=0.2$")
    a2.legend()
    png = save(fig, out_dir, "fig03")
    slope_hi = np.polyfit(np.log(NU1_SWEEP[-3:]), np.log(p22[-3:]), 1)[0]
    slope_lo = np.polyfit(np.log(NU1_SWEEP[:3]), np.log(p22[:3]), 1)[0]
    err18 = float(np.max(np.abs(p18 - p22) / p22))
    rows = [
        row(
            "fig03",
            "acceleration occurs where conditions 19 hold (white regions)",
            "white = conditions 19",
            f"agreement on {agree:.1%} of a {ns} x {nm} grid (p >= half "
            f"the eq 22 level where 19 holds, |p| <= 0.02 where it fails); {miss_dneg:.0%} of the "
            "mismatches have D <= 0, where eq 12 still builds a sizeable, irregular momentum",
            verdict(agree > 0.97, differs=True),
            conditions=f"{BASE}, s in {S_RANGE}, mu in {MU_RANGE}, from rest",
            value=agree,
        ),
        row(
            "fig03",
            "eq 22: p ~ nu1**-1 above the crossover, nu1**(-1/3) below",
            "exponents -1 and -1/3",
            f"local slopes of eq 22: {slope_hi:.3f} (nu1 = 0.01-0.1), "
            f"{slope_lo:.3f} (nu1 = 1e-6-1e-5); crossover nu1 = {nuc:.2e}",
            verdict(abs(slope_hi + 1) < 0.1 and abs(slope_lo + 1 / 3) < 0.05, differs=True),
            conditions="s=3, mu=0.2, " + str(BASE),
            value=slope_lo,
        ),
        row(
            "fig03",
            "eq 22 is the steady level of the averaged eq 18",
            "p J**2 + D**2 p**3 = mu**2 eps**2 s (Ds - J)/(2 nu1)",
            f"eq 18 integrated to tau = 8/nu1 vs eq 22: largest relative gap {err18:.2%} over "
            f"nu1 = 1e-6..0.1 (eq 21 drops O(nu1 p) terms)",
            verdict(err18 < 0.05, differs=True),
            conditions="s=3, mu=0.2",
            value=err18,
        ),
    ]
    return {"png": png, "rows": rows}


if __name__ == "__main__":
    import sys

    print(main(sys.argv[1] if len(sys.argv) > 1 else "out", quick="--quick" in sys.argv))
