"""Fig 10: attractors of the reduced equations along Fig 9's midline, with their exponents."""

import numpy as np

from sleigh_mj import chaos, preset, reduced, statistics
from sleigh_mj.report.figkit import row, save, style, verdict

PANELS = "abcdefghi"  # presets fig10a..fig10i: mu = 0.75 ... 0.92
START = (0.5, 0.0)
TRANSIENT, POINTS, LYAP, CURVE = 2000, 2000, 10000, 40
# exponents: an ensemble of STARTS orbits within SPREAD of the panel's attractor point, each
# decorrelating for ENS_TRANSIENT periods before LYAP are averaged (chaos.lyapunov_ensemble)
STARTS, SPREAD, ENS_TRANSIENT = 16, 0.01, 200
# The paper's text: (a) symmetric loop (fixed point); (b), (c) period doubling; (d) asymmetric
# chaos; (e) merged symmetric chaos; (f) a regularity window; (g), (i) symmetric, (h) asymmetric
PAPER_CHAOTIC = dict(a=False, b=False, c=False, d=True, e=True, f=False, g=True, h=True, i=True)
PAPER_SYMMETRIC = dict(d=False, e=True, g=True, h=False, i=True)
QUICK = dict(TRANSIENT=1000, POINTS=600, LYAP=2000, CURVE=20, STARTS=8)
# symmetric when the mirrored tau = pi section is within 5 floors (+ 1e-3) of the tau = 0
# one; a floor (the tau = 0 section's two halves apart) above 10 x that 1e-3 means the
# section does not sample one distribution yet, so a "symmetric" there decides nothing
# (quick: Fig 10e's 600 points have floor 0.031; the full run's 2000 points 0.0009, and
# they find (e) asymmetric at distance 0.0055)
FLOOR_DECIDES = 1e-2


def main(out_dir, *, quick=False, workers=None):
    c = (
        QUICK
        if quick
        else dict(TRANSIENT=TRANSIENT, POINTS=POINTS, LYAP=LYAP, CURVE=CURVE, STARTS=STARTS)
    )
    plt = style()
    fig, axs = plt.subplots(3, 3, figsize=(10, 9))
    signs_ok, sym_ok, found, errs, undecided = [], [], {}, {}, []
    for ax, k in zip(axs.ravel(), PANELS):
        prm = preset(f"fig10{k}")
        st = reduced.poincare_map(prm, *START, c["TRANSIENT"])[-1]
        both = reduced.trajectory(prm, *st, c["POINTS"], samples=2)
        A = np.column_stack([both.p[0::2], both.q[0::2]])  # section tau = 2 pi n
        H = np.column_stack([both.p[1::2], -both.q[1::2]])  # tau = 2 pi n + pi, mirrored (eq 9)
        tr = reduced.trajectory(prm, *A[-1], c["CURVE"], samples=64)
        ens = chaos.lyapunov_ensemble(
            prm,
            *A[-1],
            starts=c["STARTS"],
            spread=SPREAD,
            origin="given",
            transient=ENS_TRANSIENT,
            periods=c["LYAP"],
        )
        ly = chaos.LyapunovResult(
            ens.exponents,
            ens.stderr,
            np.empty((0, 2)),
            np.empty(0, int),
            ens.divergence,
            ens.final_state,
            ens.members == 0,
            ens.periods,
        )
        found_att = len(ens.attractors)
        ax.plot(tr.p, tr.q, color="#7fc8f8", lw=0.5, label="continuous time")
        ax.plot(A[:, 0], A[:, 1], ".", color="r", ms=1.5, label=r"section $\tau=2\pi n$")
        ax.set_title(
            f"({k}) $\\mu={prm.mu:g}$: $\\Lambda$ = {ly.exponents[0]:.3f}, {ly.exponents[1]:.3f}"
        )
        ax.set_xlabel(r"$p$")
        ax.set_ylabel(r"$q$")
        chaotic = ly.exponents[0] > 0.01
        found[k] = (ly.exponents, chaotic)
        errs[k] = (ly.stderr, found_att, ens.members)
        signs_ok.append(chaotic == PAPER_CHAOTIC[k])
        if k in PAPER_SYMMETRIC:
            # symmetric: the mirrored tau = pi section has the tau = 0 section's distribution;
            # the floor is the distance between the two halves of the tau = 0 section
            scale = A.std(axis=0)
            n = len(A) // 2
            d_sym = statistics.energy_distance(A[:n], H[n:], scale)
            d_floor = statistics.energy_distance(A[:n], A[n:], scale)
            sym = d_sym < 5 * d_floor + 1e-3
            sym_ok.append(sym == PAPER_SYMMETRIC[k])
            found[k] = found[k] + (sym, d_sym, d_floor)
            if sym and d_floor > FLOOR_DECIDES:
                undecided.append(k)
    axs[0, 0].legend(loc="best", fontsize=7)
    fig.suptitle(
        "Fig 10: $I_0=0.15, \\nu_1=0.35, \\nu_3=0.1, \\varepsilon=1, a=0, s=0.1$", fontsize=9
    )
    fig.tight_layout()
    png = save(fig, out_dir, "fig10")
    txt = "; ".join(
        f"({k}) {v[0][0]:.3f} +- {errs[k][0][0]:.3f}, {v[0][1]:.3f} +- "
        f"{errs[k][0][1]:.3f}"
        + (f" ({errs[k][1]} attractors among the starts)" if errs[k][1] > 1 else "")
        for k, v in found.items()
    )
    rows = [
        row(
            "fig10",
            "Lyapunov exponents of the panels: chaos in (d), (e), (g), (h), (i); "
            "regular (a), (b), (c) and the window (f)",
            "values printed in the (missing) figure; regular/chaotic as listed",
            txt,
            verdict(all(signs_ok), differs=True),
            conditions=f"presets fig10a-i, from {START} after {c['TRANSIENT']} periods; "
            f"exponents: ensemble of {c['STARTS']} starts within {SPREAD} of that point, each "
            f"{ENS_TRANSIENT} + {c['LYAP']} periods (chaos.lyapunov_ensemble; +- the larger of "
            f"the between-start and within-orbit errors)",
            value=float(np.mean(signs_ok)),
        ),
        row(
            "fig10",
            "symmetry of the chaotic attractors under eq 9: (d), (h) asymmetric; (e), "
            "(g), (i) symmetric",
            "as listed",
            ", ".join(
                f"({k}) {'symmetric' if found[k][2] else 'asymmetric'} (distance {found[k][3]:.2g}, "
                f"floor {found[k][4]:.2g})"
                for k in PAPER_SYMMETRIC
            ),
            verdict(all(sym_ok), differs=True),
            conditions=f"sections at tau = 0 and tau = pi, {c['POINTS']} periods each after "
            f"{c['TRANSIENT']} from {START}",
            value=float(np.mean(sym_ok)),
            # a panel that fails decides the row; else one whose floor is too high leaves it open
            inconclusive=(
                f"the tau = 0 section's halves of {', '.join(f'({k})' for k in undecided)} "
                f"differ by {', '.join(f'{found[k][4]:.2g}' for k in undecided)} "
                f"(floor above {FLOOR_DECIDES:g}): {c['POINTS']} periods do not yet sample "
                "the attractor, so its symmetry is not decided; the full run's 2000 do"
                if quick and undecided and all(sym_ok)
                else ""
            ),
        ),
    ]
    return {"png": png, "rows": rows}


if __name__ == "__main__":
    import sys

    print(main(sys.argv[1] if len(sys.argv) > 1 else "out", quick="--quick" in sys.argv))
