"""Fig 8: chart of periodic and chaotic regimes (a) and of the largest exponent (b) on (mu, nu1)."""

import numpy as np

from sleigh_mj import charts, preset
from sleigh_mj.report.figkit import row, verdict

PRESET = "fig8"  # I0=0.15, nu3=0.1, eps=1, a=0, s=0.1
MU_RANGE, NU1_RANGE = (0.7, 0.99), (0.1, 0.6)
GRID = (300, 300)
TRANSIENT, PERIODS = 1000, 1000
START = (0.5, 0.0)
QUICK = dict(GRID=(24, 24), TRANSIENT=200, PERIODS=200)


def main(out_dir, *, quick=False, workers=None):
    nx, ny = QUICK["GRID"] if quick else GRID
    tr = QUICK["TRANSIENT"] if quick else TRANSIENT
    per = QUICK["PERIODS"] if quick else PERIODS
    prm = preset(PRESET)
    res = charts.chart(
        "regime",
        prm,
        ("mu", *MU_RANGE, nx),
        ("nu1", *NU1_RANGE, ny),
        out=f"{out_dir}/fig08.npz",
        p0=START[0],
        q0=START[1],
        transient=tr,
        periods=per,
        workers=workers,
    )
    charts.plot_chart(
        res,
        kind="regime",
        x_name="mu",
        y_name="nu1",
        path=f"{out_dir}/fig08a.png",
        title="Fig 8a: regimes",
    )
    charts.plot_chart(
        res,
        kind="lyapunov",
        x_name="mu",
        y_name="nu1",
        path=f"{out_dir}/fig08b.png",
        title="Fig 8b: largest Lyapunov exponent",
    )
    from PIL import Image

    a, b = Image.open(f"{out_dir}/fig08a.png"), Image.open(f"{out_dir}/fig08b.png")
    both = Image.new("RGB", (a.width + b.width, max(a.height, b.height)), "white")
    both.paste(a, (0, 0))
    both.paste(b, (a.width, 0))
    png = f"{out_dir}/fig08.png"
    both.save(png)
    codes = res["regime"]
    chaos_frac = float((codes == 0).mean())
    periodic = float(((codes >= 1) & (codes <= 16)).mean())
    consistent = float(np.mean((res["L1"] > 0) == (codes == 0)))
    rows = [
        row(
            "fig08",
            "chaos and periodic regimes share the (mu, nu1) plane; L1 > 0 where the "
            "regime chart shows chaos",
            "white (chaos) beside coloured periodic regions",
            f"{chaos_frac:.0%} chaotic, {periodic:.0%} periodic of a {nx} x {ny} grid; sign "
            f"of L1 matches the regime on {consistent:.1%}",
            verdict(chaos_frac > 0.05 and periodic > 0.05 and consistent > 0.95, differs=True),
            conditions=f"{PRESET}: {prm.as_dict()}, from {START}, transient {tr}, {per} periods",
            value=consistent,
        )
    ]
    return {"png": png, "rows": rows}


if __name__ == "__main__":
    import sys

    print(main(sys.argv[1] if len(sys.argv) > 1 else "out", quick="--quick" in sys.argv))
