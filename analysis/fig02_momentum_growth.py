"""Fig 2: longitudinal momentum p(tau) from rest: eq 12 (lines), eq 18 (dots), MuJoCo."""

import numpy as np

from sleigh_mj import SleighParams, averaging, crossval, reduced
from sleigh_mj.report.figkit import row, save, style, verdict

BASE = dict(I0=1.0, a=1.0, eps=0.3, nu1=0.001, nu3=0.0)
CASES = [(3.0, 0.2), (4.0, 0.2), (4.0, 0.3), (3.0, 0.1)]  # (s, mu), all satisfy conditions 19
PERIODS = 1000
MUJOCO_PERIODS = 1000  # MuJoCo run of the first case, overlaid
QUICK = dict(MUJOCO_PERIODS=200)
TOL = 0.02  # "very good agreement": within 2 % at the end


def main(out_dir, *, quick=False, workers=None):
    mj_periods = QUICK["MUJOCO_PERIODS"] if quick else MUJOCO_PERIODS
    plt = style()
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    rows, worst, worst22 = [], 0.0, 0.0
    for k, (s, mu) in enumerate(CASES):
        prm = SleighParams(mu=mu, s=s, **BASE)
        tr = reduced.trajectory(prm, 0.0, 0.0, PERIODS, samples=2)
        tau = tr.tau[::2]
        p_num = tr.poincare_p
        p_avg = averaging.integrate_averaged(prm, tau)
        (line,) = ax.plot(tau, p_num, label=f"$s={s:g},\\ \\mu={mu:g}$ (eq 12)")
        ax.plot(tau[::40], p_avg[::40], "o", ms=3, color=line.get_color())
        rel = abs(p_num[-1] - p_avg[-1]) / abs(p_avg[-1])
        worst = max(worst, rel)
        worst22 = max(
            worst22,
            abs(p_num[-1] - averaging.steady_momentum(prm)) / averaging.steady_momentum(prm),
        )
        ax.axhline(averaging.steady_momentum(prm), color=line.get_color(), lw=0.6, ls=":")
        if k == 0:
            fb = crossval.simulate_fullbody(
                prm, periods=mj_periods, samples=2, steps_per_period=400
            )
            ax.plot(
                fb["tau"][::2],
                fb["poincare_p"],
                "--",
                color="k",
                lw=0.9,
                label="MuJoCo full body (first case)",
            )
            n = mj_periods
            fb_rel = abs(fb["poincare_p"][-1] - p_num[n]) / abs(p_num[n])
    ax.plot([], [], "o", ms=3, color="gray", label="averaged eq 18")
    ax.plot([], [], ":", color="gray", label="steady level, eq 22")
    ax.set_xlabel(r"$\tau$")
    ax.set_ylabel(r"longitudinal momentum $p$")
    ax.set_title("Fig 2: acceleration from rest, $I_0=1, a=1, \\varepsilon=0.3, \\nu_1=0.001$")
    ax.legend(loc="lower right")
    png = save(fig, out_dir, "fig02")
    rows.append(
        row(
            "fig02",
            "eq 18 agrees with the numerics of eq 12 (Fig 2)",
            "very good agreement",
            f"largest relative difference at tau = 2*pi*{PERIODS}: {worst:.2%}",
            verdict(worst < TOL, differs=True),
            fullbody=f"MuJoCo p vs eq 12 after {mj_periods} periods: {fb_rel:.1e} relative",
            conditions=f"{BASE}, (s, mu) in {CASES}, p = q = 0 at tau = 0",
            value=worst,
        )
    )
    rows.append(
        row(
            "fig02",
            "the momentum stabilises at the level of eq 22",
            "p tends to the root of eq 22",
            f"p after {PERIODS} periods vs eq 22: largest "
            f"relative gap {worst22:.2%} (relaxation exp(-nu1*tau) = "
            f"{np.exp(-0.001 * 2 * np.pi * PERIODS):.1%} left)",
            verdict(worst22 < 0.03, differs=True),
            conditions="as above",
            value=worst22,
        )
    )
    return {"png": png, "rows": rows}


if __name__ == "__main__":
    import sys

    print(main(sys.argv[1] if len(sys.argv) > 1 else "out", quick="--quick" in sys.argv))
