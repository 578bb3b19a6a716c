"""Fig 5: unbounded acceleration at s = 0, bounded (chaotic attractor) for s != 0."""

import numpy as np

from sleigh_mj import chaos, crossval, preset, reduced
from sleigh_mj.report.figkit import row, save, style, verdict

CASES = ["fig5a", "fig5b", "fig5c"]  # s = 0, 0.0011, 0.01 (see `sleigh-mj presets`)
START = (0.1, 0.1)
PERIODS = 3000
MUJOCO_PERIODS = 20  # MuJoCo overlay for s = 0 (its growth rate per period)
QUICK = dict(PERIODS=600)


def main(out_dir, *, quick=False, workers=None):
    n = QUICK["PERIODS"] if quick else PERIODS
    plt = style()
    fig, axs = plt.subplots(1, 3, figsize=(12, 3.6))
    rows = []
    lam = chaos.monodromy(preset("fig5a"))["multipliers"][0].real
    for ax, name in zip(axs, CASES):
        prm = preset(name)
        pts = reduced.poincare_map(prm, *START, n, on_escape="truncate")
        k = np.arange(len(pts))
        ax.plot(2 * np.pi * k, pts[:, 0], lw=0.8, label="eq 12, stroboscopic")
        if name == "fig5a":
            ax.set_yscale("symlog", linthresh=1.0)
            fb = crossval.simulate_fullbody(
                prm, p0=START[0], q0=START[1], periods=MUJOCO_PERIODS, samples=2
            )
            ax.plot(fb["tau"][::2], fb["poincare_p"], "k.", ms=3, label="MuJoCo full body")
            rate = float(np.median(pts[5:40, 0][1:] / pts[5:40, 0][:-1]))
            rate_fb = float(np.median(fb["poincare_p"][5:][1:] / fb["poincare_p"][5:][:-1]))
            escaped = len(pts) < n + 1
            rows.append(
                row(
                    "fig05",
                    "s = 0: unbounded acceleration (linear eq 23)",
                    "p grows without bound",
                    f"escaped after {len(pts) - 1} periods; growth "
                    f"per period {rate:.6f} vs monodromy multiplier {lam:.6f}",
                    verdict(escaped and abs(rate - lam) < 1e-6 * lam),
                    fullbody=f"growth per period {rate_fb:.6f}",
                    conditions=f"{name}: {prm.as_dict()}, from (p, q) = {START}",
                    value=rate,
                )
            )
        else:
            bounded = len(pts) == n + 1
            pmax = float(np.abs(pts[:, 0]).max())
            rms = float(np.sqrt((pts[n // 2 :, 0] ** 2).mean()))
            rows.append(
                row(
                    "fig05",
                    f"s = {prm.s:g}: bounded acceleration (attractor)",
                    "bounded, growing as s -> 0",
                    f"max|p| = {pmax:.4g}, RMS p on the attractor = {rms:.4g} over {n} periods",
                    verdict(bounded),
                    conditions=f"{name}: {prm.as_dict()}, from (p, q) = {START}",
                    value=rms,
                )
            )
            ly = chaos.lyapunov(prm, *pts[-1], transient=0, periods=2000)
            rows.append(
                row(
                    "fig05",
                    f"s = {prm.s:g}: the attractor is chaotic",
                    "a chaotic attractor is approached",
                    f"Lyapunov exponents "
                    f"{ly.exponents[0]:.4f}, {ly.exponents[1]:.4f}"
                    + ("" if ly.exponents[0] > 0.01 else " (a regular attractor from this start)"),
                    verdict(ly.exponents[0] > 0.01, differs=True),
                    conditions=f"{name}, from (p, q) = {START}, after {n} periods",
                    value=float(ly.exponents[0]),
                )
            )
        ax.set_title(f"{name}: $s={prm.s:g}$")
        ax.set_xlabel(r"$\tau$")
        ax.set_ylabel(r"$p$")
        ax.legend(loc="best")
    rms_b, rms_c = rows[1]["value"], rows[3]["value"]
    rows.append(
        row(
            "fig05",
            "the RMS momentum grows as s approaches the degenerate s = 0",
            "bounded, increasing towards s = 0",
            f"RMS p: {rms_b:.4g} (s = 0.0011) vs {rms_c:.4g} (s = 0.01)",
            verdict(rms_b > rms_c),
            conditions="as above",
        )
    )
    fig.suptitle(
        "Fig 5: $a=0, I_0=0.15, \\mu=0.85, \\nu_1=0.35, \\nu_3=0.1, \\varepsilon=1$", fontsize=9
    )
    png = save(fig, out_dir, "fig05")
    return {"png": png, "rows": rows}


if __name__ == "__main__":
    import sys

    print(main(sys.argv[1] if len(sys.argv) > 1 else "out", quick="--quick" in sys.argv))
