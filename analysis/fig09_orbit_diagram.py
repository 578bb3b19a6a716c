"""Fig 9: orbit diagram over mu (q on the attractor) and the largest exponent; symmetry loss."""

import numpy as np

from sleigh_mj import charts, preset
from sleigh_mj.report.figkit import row, verdict

PRESET = "fig9"  # I0=0.15, nu3=0.1, eps=1, a=0, s=0.1, nu1=0.35
MU_RANGE = (0.74, 0.93)
COUNT = 800
TRANSIENT, KEEP, LYAP = 1000, 200, 1000
START = (0.5, 0.0)
PAPER_ONSET = 0.765
QUICK = dict(COUNT=100, TRANSIENT=300, KEEP=64, LYAP=300)


def main(out_dir, *, quick=False, workers=None):
    c = QUICK if quick else dict(COUNT=COUNT, TRANSIENT=TRANSIENT, KEEP=KEEP, LYAP=LYAP)
    prm = preset(PRESET)
    od = charts.orbit_diagram(
        prm,
        ("mu", *MU_RANGE, c["COUNT"]),
        p0=START[0],
        q0=START[1],
        transient=c["TRANSIENT"],
        keep=c["KEEP"],
        lyap_periods=c["LYAP"],
        workers=workers,
    )
    png = f"{out_dir}/fig09.png"
    charts.plot_orbit_diagram(
        od,
        name="mu",
        path=png,
        title="Fig 9: $I_0=0.15, \\nu_1=0.35, \\nu_3=0.1, \\varepsilon=1, a=0, s=0.1$",
    )
    v = od["values"]
    i = int(np.argmax(od["asymmetry"] > 1e-6))
    onset = 0.5 * (v[i - 1] + v[i]) if i > 0 else float("nan")
    step = v[1] - v[0]
    # the cascade after the symmetry loss: the first values with period 2 and period 4
    reg = od["regime"]
    after = v > onset
    p2 = v[after & (reg == 2)]
    p4 = v[after & (reg == 4)]
    rows = [
        row(
            "fig09",
            "symmetry-loss bifurcation of the fixed point",
            f"mu ~ {PAPER_ONSET}",
            f"mu = {onset:.4f} +- {step / 2:.4f} (orbit asymmetry under eq 9 leaves 0)",
            verdict(abs(onset - PAPER_ONSET) < 0.005, differs=True),
            conditions=f"{PRESET}: {prm.as_dict()}, continuation from {START}",
            value=onset,
        ),
        row(
            "fig09",
            "period-doubling cascade after the symmetry loss, then chaos",
            "period doubling (Fig 10b, c), chaos",
            f"period 2 from mu = {p2.min() if len(p2) else float('nan'):.4f}, period 4 from "
            f"mu = {p4.min() if len(p4) else float('nan'):.4f}; L1 > 0 on "
            f"{np.mean(od['exponents'][:, 0] > 0):.0%} of the range",
            verdict(len(p2) > 0 and len(p4) > 0 and p4.min() > p2.min()),
            conditions="as above",
            value=float(p2.min()) if len(p2) else None,
        ),
    ]
    return {"png": png, "rows": rows}


if __name__ == "__main__":
    import sys

    print(main(sys.argv[1] if len(sys.argv) > 1 else "out", quick="--quick" in sys.argv))
