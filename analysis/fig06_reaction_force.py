"""Fig 6: reaction force of the knife, unbounded at s = 0 and bounded at s = 0.0011."""

import numpy as np

from sleigh_mj import crossval, kernels, preset, reduced
from sleigh_mj.report.figkit import row, save, style, verdict

CASES = ["fig6a", "fig6b"]
START = (0.1, 0.1)
PERIODS = 300
MUJOCO_PERIODS = 12  # the multiplier overlaid on eq 10a at the start of each run
QUICK = dict(PERIODS=120)


def main(out_dir, *, quick=False, workers=None):
    n = QUICK["PERIODS"] if quick else PERIODS
    plt = style()
    fig, axs = plt.subplots(1, 2, figsize=(11, 3.8))
    rows = []
    for ax, name in zip(axs, CASES):
        prm = preset(name)
        try:
            tr = reduced.trajectory(prm, *START, n, samples=32)
            tau, F = tr.tau, tr.F
        except reduced.DivergenceError:
            m = int(np.log(kernels.P_ESCAPE / 1e3) / np.log(1.17)) // 2
            tr = reduced.trajectory(prm, *START, m, samples=32)
            tau, F = tr.tau, tr.F
        fb = crossval.simulate_fullbody(
            prm, p0=START[0], q0=START[1], periods=MUJOCO_PERIODS, samples=32
        )
        ref = reduced.reaction_force(fb["tau"], fb["p"], fb["q"], prm)
        err = float(np.abs(fb["F"] - ref).max() / np.abs(ref).max())
        ax.plot(tau, F, lw=0.6, label="eq 10a along eq 12")
        ax.plot(fb["tau"], fb["F"], "k.", ms=2, label="MuJoCo multiplier")
        ax.set_xlabel(r"$\tau$")
        ax.set_ylabel(r"$F = \lambda/m\Omega^2$")
        ax.set_title(f"{name}: $s={prm.s:g}$")
        ax.legend(loc="upper left")
        half = len(F) // 2
        grow = float(np.abs(F[half:]).max() / max(np.abs(F[:half]).max(), 1e-300))
        if prm.s == 0:
            ax.set_yscale("symlog", linthresh=1.0)
            rows.append(
                row(
                    "fig06",
                    "s = 0: the reaction force oscillates without bound",
                    "unbounded growth of F",
                    f"max|F| in the second half / first half of tau <= {tau[-1]:.0f}: {grow:.3g}",
                    verdict(grow > 100),
                    fullbody=f"multiplier vs eq 10a: {err:.1e} relative",
                    conditions=f"{name}: {prm.as_dict()}, from {START}",
                    value=grow,
                )
            )
        else:
            rows.append(
                row(
                    "fig06",
                    f"s = {prm.s:g}: the reaction force stays bounded",
                    "bounded F",
                    f"max|F| = {np.abs(F).max():.4g}; second half / first half: {grow:.3g}",
                    verdict(grow < 3),
                    fullbody=f"multiplier vs eq 10a: {err:.1e} relative",
                    conditions=f"{name}: {prm.as_dict()}, from {START}",
                    value=grow,
                )
            )
    fig.suptitle(
        "Fig 6: normalised reaction force, $a=0, I_0=0.15, \\mu=0.85, \\nu_1=0.35, "
        "\\nu_3=0.1, \\varepsilon=1$",
        fontsize=9,
    )
    png = save(fig, out_dir, "fig06")
    return {"png": png, "rows": rows}


if __name__ == "__main__":
    import sys

    print(main(sys.argv[1] if len(sys.argv) > 1 else "out", quick="--quick" in sys.argv))
