"""Physical knife edges: convergence as they stiffen, Fig 2's p(tau), Fig 10g's Poincare cloud,
and the chaos comparison at the robust test points.

Each realization of :mod:`sleigh_mj.fullbody.knives` (lateral damper, skate, wheel; all with the
Scotch-yoke drive) against the reduced model: error against stiffness (log-log, with the
1/k slope of Eldering's theorem drawn in), the momentum growth of Fig 2, the
stroboscopic cloud of Fig 10g, and at each test point of :data:`sleigh_mj.claims.sensitivity.TEST_POINTS`
the attractor statistics judged against the reduced model's own spread under +-1 % parameter
changes (:func:`sleigh_mj.claims.sensitivity.knife_verdict`: two segment sets, the equivalent
parameter change), one row per realization and point.
"""

import os

import numpy as np

from sleigh_mj import knives, preset, reduced, sensitivity
from sleigh_mj.report.figkit import row, save, style, verdict

KNIVES = ["damper", "skate", "wheel"]
# the contacts' stiffness is their time constant (friction is a capacity: README)
SWEEPS = {"damper": "k:1:10000:9", "skate": "solref:0.008:0.128:5", "wheel": "solref:0.008:0.128:5"}
SWEEP_PERIODS = 100
FIG2_PERIODS = 1500  # Fig 2's steady level needs ~1000 periods at nu1 = 0.001
FIG10_TRANSIENT = 300
# the skate at Fig 2 at the load 0.01, where it stays down too: its default 4 (for Fig 10g)
# drags along the blade by 1e-5 * 4, which makes Fig 2's steady p 16 % low (README)
FIG2_SETTINGS = {"skate": dict(load=0.01)}
FIG10_PERIODS = 300
FIG10_SETTINGS = {
    "damper": dict(k=1000.0, steps_per_period=4000),
    "skate": dict(friction=1e4, steps_per_period=4000),
    "wheel": dict(friction=1e3, steps_per_period=4000),
}
# the chaos comparison: periods of each segment set (8 segments), at each test point; the
# wheel at the skate's load (its default N = 0.1 holds 1 across the axle: off the floor at
# the chaos points)
VERDICT_PERIODS = 2000
VERDICT_POINTS = ["knife8", "fig11c", "fig10g"]
VERDICT_SETTINGS = {"wheel": dict(load=4.0)}
QUICK = dict(
    SWEEPS={
        "damper": "k:10:1000:3",
        "skate": "solref:0.008:0.032:2",
        "wheel": "solref:0.008:0.032:2",
    },
    SWEEP_PERIODS=5,
    FIG2_PERIODS=20,
    FIG10_TRANSIENT=50,
    FIG10_PERIODS=20,
    VERDICT_PERIODS=40,
    VERDICT_POINTS=["knife8"],
)


def main(out_dir, *, quick=False, workers=None):
    sweeps = QUICK["SWEEPS"] if quick else SWEEPS
    sp = QUICK["SWEEP_PERIODS"] if quick else SWEEP_PERIODS
    n2 = QUICK["FIG2_PERIODS"] if quick else FIG2_PERIODS
    tr10 = QUICK["FIG10_TRANSIENT"] if quick else FIG10_TRANSIENT
    n10 = QUICK["FIG10_PERIODS"] if quick else FIG10_PERIODS
    plt = style()
    fig, axs = plt.subplots(1, 3, figsize=(16, 4.6))
    rows = []
    fig2 = preset("fig2")
    # error against stiffness
    ax = axs[0]
    for kn in KNIVES:
        r = knives.realize(kn, sweeps[kn], params=fig2, periods=sp)
        v = np.array(r["sweep"]["values"])
        e = np.array([p["p_rel_err"] for p in r["points"]])
        solref = r["sweep"]["name"] == "solref"
        x, order = (1 / v if solref else v), r["order"]  # realize fits against 1/solref
        fit = f"order {order:.2f}" if np.isfinite(order) else "no order (too few points)"
        ax.loglog(x, e, "o-", label=f"{kn} ({'1/solref' if solref else 'k'}), {fit}")
        if kn == "damper":
            ax.loglog(v, e[0] * v[0] / v, "k--", lw=0.8, label="1/k")
            rows.append(
                row(
                    "realizations",
                    "damper: momentum error falls like 1/k (Eldering)",
                    "order 1 (Eldering 2016)",
                    "reference (exact knife edge)",
                    verdict(
                        0.8 <= r["order"] <= 1.2 if np.isfinite(r["order"]) else None, differs=True
                    ),
                    fullbody=(
                        f"order {r['order']:.2f} over {r['order_points']} points"
                        if np.isfinite(r["order"])
                        else f"no order: {r['order_points']} point(s) above the floor"
                    )
                    + f", floor {r['floor']:.1e}",
                    conditions=f"fig2 from rest, {sp} periods, {sweeps[kn]}",
                    value=r["order"],
                    inconclusive=(
                        f"{sp} periods at {len(v)} stiffnesses leave {r['order_points']} "
                        "point(s) more than 3x above MuJoCo's floor: no slope to fit (the full "
                        f"run: {SWEEPS[kn]}, {SWEEP_PERIODS} periods)"
                        if quick and not np.isfinite(r["order"])
                        else ""
                    ),
                )
            )
    ax.set_xlabel("stiffness: k (damper), 1/contact time constant (skate, wheel)")
    ax.set_ylabel("relative error of p at Fig 2")
    ax.set_title(f"convergence, Fig 2, {sp} periods from rest")
    ax.legend(fontsize=7)
    # Fig 2: p(tau)
    ax = axs[1]
    red = reduced.trajectory(fig2, 0.0, 0.0, n2, samples=16)
    ax.plot(red.tau[::16], red.poincare_p, "k-", lw=2, label="reduced (eq 12)")
    for kn in KNIVES:
        out = knives.simulate(fig2, kn, periods=n2, **FIG2_SETTINGS.get(kn, {}))
        tail = max(1, n2 // 10)
        ps, pr = out["poincare_p"][-tail:].mean(), red.poincare_p[-tail:].mean()
        ferr = float(np.abs(out["F"] - red.F).max() / np.abs(red.F).max())
        ax.plot(out["tau"][::16], out["poincare_p"], lw=0.9, label=kn)
        rows.append(
            row(
                "realizations",
                f"{kn}: acceleration to the steady level (Fig 2), and F of eq 10a",
                "p grows to eq 22's level; F of eq 10a",
                f"p = {pr:.4f} (mean of the last {tail} periods)",
                verdict(
                    abs(ps - pr) <= 0.01 * abs(pr) and ferr <= 0.01,
                    differs=abs(ps - pr) <= 0.05 * abs(pr),
                ),
                fullbody=f"p = {ps:.4f} ({(ps - pr) / pr:+.2%}); F error {ferr:.1%} of max |F|",
                conditions=f"fig2, from rest, {n2} periods, "
                f"{ {**knives.DEFAULTS[kn], **FIG2_SETTINGS.get(kn, {})} }",
                value=float((ps - pr) / pr),
            )
        )
    ax.set_xlabel(r"$\tau$")
    ax.set_ylabel("p (strobed)")
    ax.set_title(f"Fig 2: {n2} periods from rest")
    ax.legend(fontsize=8)
    # Fig 10g: Poincare cloud
    ax = axs[2]
    g = preset("fig10g")
    start = reduced.poincare_map(g, 0.5, 0.0, tr10)[-1]
    cloud = reduced.poincare_map(g, *start, n10)[1:]
    ax.plot(cloud[:, 1], cloud[:, 0], "k.", ms=3, label="reduced")
    rr = np.sqrt((cloud**2).mean(axis=0))
    # what quick's n10 periods resolve: the reduced cloud's own RMS over 100 windows of n10
    spread = np.zeros(2)
    if quick:
        win = reduced.poincare_map(g, *cloud[-1], 100 * n10)[1:].reshape(100, n10, 2)
        spread = np.sqrt((win**2).mean(axis=1)).std(axis=0) / rr

    def cloud_verdict(rel):
        return verdict(bool((rel <= 0.02).all()), differs=bool((rel <= 0.1).all()))

    for kn in KNIVES:
        try:
            out = knives.simulate(
                g, kn, p0=float(start[0]), q0=float(start[1]), periods=n10, **FIG10_SETTINGS[kn]
            )
        except knives.MuJoCoWarning as e:
            rows.append(
                row(
                    "realizations",
                    f"{kn}: Fig 10g attractor",
                    "chaotic",
                    f"RMS p, q {rr[0]:.3f}, {rr[1]:.3f}",
                    verdict(False),
                    fullbody=f"unstable: {e}",
                    conditions=f"fig10g, {FIG10_SETTINGS[kn]}",
                )
            )
            continue
        pq = np.column_stack([out["poincare_p"], out["poincare_q"]])[1:]
        ax.plot(pq[:, 1], pq[:, 0], ".", ms=3, label=kn)
        rk = np.sqrt((pq**2).mean(axis=0))
        rel = np.abs(rk - rr) / rr
        rows.append(
            row(
                "realizations",
                f"{kn}: Fig 10g attractor (RMS p, q of the cloud)",
                "chaotic attractor",
                f"RMS p, q {rr[0]:.3f}, {rr[1]:.3f}",
                cloud_verdict(rel),
                fullbody=f"{rk[0]:.3f}, {rk[1]:.3f} ({rel[0]:+.1%}, {rel[1]:+.1%}); "
                f"drive error {np.abs(out['eta_error']).max():.2g}",
                conditions=f"fig10g, {n10} periods after {tr10} from p=0.5, q=0, "
                f"{FIG10_SETTINGS[kn]}",
                value=float(rel.max()),
                # undecided where the verdict changes within two window spreads of rel
                inconclusive=(
                    f"the reduced model's own RMS p, q over {n10}-period windows vary by "
                    f"{spread[0]:.0%}, {spread[1]:.0%} (100 windows): the verdict changes "
                    f"within two of them (the full run: {FIG10_PERIODS} periods)"
                    if quick
                    and cloud_verdict(np.maximum(rel - 2 * spread, 0))
                    != cloud_verdict(rel + 2 * spread)
                    else ""
                ),
            )
        )
    ax.set_xlabel("q")
    ax.set_ylabel("p")
    ax.set_title(f"Fig 10g: {n10} periods on the attractor")
    ax.legend(fontsize=8)
    nv = QUICK["VERDICT_PERIODS"] if quick else VERDICT_PERIODS
    pts = QUICK["VERDICT_POINTS"] if quick else VERDICT_POINTS
    rows += [verdict_row(kn, pt, nv, out_dir, quick, workers) for pt in pts for kn in KNIVES]
    return {"png": save(fig, out_dir, "realizations"), "rows": rows}


def verdict_row(kn, point, periods, out_dir, quick, workers):
    """One realization at one test point against the reduced model's +-1 % band."""
    tp = sensitivity.TEST_POINTS[point]
    prm = preset(tp.preset)
    os.makedirs(os.path.join(out_dir, "verdicts"), exist_ok=True)
    what = f"{kn} at {point}: attractor statistics inside the reduced model's +-1 % band"
    cond = f"{point} from p={tp.start[0]:g}, q={tp.start[1]:g}, {periods} periods a set"
    try:
        r = sensitivity.knife_verdict(
            prm,
            knife=kn,
            settings=VERDICT_SETTINGS.get(kn),
            p0=tp.start[0],
            q0=tp.start[1],
            periods=periods,
            workers=workers,
            out=os.path.join(out_dir, "verdicts", f"{kn}_{point}.json"),
        )
    except knives.MuJoCoWarning as e:
        return row(
            "realizations",
            what,
            tp.note,
            "",
            verdict(False),
            fullbody=f"unstable: {e}",
            conditions=cond,
        )
    s0 = r["sets"][0]["statistics"]
    eq = r["equivalent"]
    out = "; ".join(
        f"set {j}: "
        + ", ".join(
            f"{k} {s['shift'][k]:+.3g} ({'in' if s['inside'][k] else 'out'} +-{s['band'][k]:.2g})"
            for k in sensitivity.STATS
        )
        + f", energy {s['energy_distance']:.3g} (floor {s['energy_distance_floor']:.2g})"
        for j, s in enumerate(r["sets"])
    )
    out += f"; equivalent change {eq['param']} {eq['percent']:+.2f} % (chi2 {eq['chi2']:.1f})"
    if s0.get("knife_verdict") not in (None, "holds"):
        out += f"; the knife {s0['knife_verdict']}"
    if not r["agree"]:
        out += "; the two sets disagree: no pass reported"
    why = (
        f"{periods} periods a set ({periods // 8} a segment) leave the band and the floor "
        f"to the sampling noise (the full run: {VERDICT_PERIODS})"
        if quick
        else ""
    )
    return row(
        "realizations",
        what,
        tp.note,
        f"exponent {s0['lyap_reduced']:.3f}, RMS p {s0['p_rms_reduced']:.3f}, "
        f"RMS q {s0['q_rms_reduced']:.3f}",
        verdict(r["passes"] and r["agree"], differs=True),
        fullbody=out,
        conditions=cond + f", {r['steps_per_period']} steps a period, {s0['knife_settings']}",
        value=float(r["passes"]),
        inconclusive=why,
    )


if __name__ == "__main__":
    import sys

    print(main(sys.argv[1] if len(sys.argv) > 1 else "out", quick="--quick" in sys.argv))
