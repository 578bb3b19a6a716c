"""Fig 7: the sleigh's random walk on the chaotic attractor of Fig 5c; Rayleigh and uniform laws."""

import numpy as np

from sleigh_mj import crossval, preset, reduced
from sleigh_mj.chaos import measures
from sleigh_mj.report.figkit import row, save, style, verdict

PRESET = "fig5c"  # the paper's Fig 5c parameters (its s is our choice, see `sleigh-mj presets`)
WINDOW = 1000  # N, periods per window
WINDOWS = 400  # the paper uses 1e4
R_MAX = 100.0  # fragments restart at the origin beyond this distance
MUJOCO_PERIODS = 300
MUJOCO_STEPS = 4000  # RK4 steps per period for the path (w reaches ~10 here)
PAPER_SIGMA2 = 5.3e5
QUICK = dict(WINDOW=50, WINDOWS=200, MUJOCO_PERIODS=40)


def _fragments(x, y, r_max):
    """Split a path into fragments that restart at the origin beyond r_max (as in Fig 7a)."""
    out, x0, y0, start = [], x[0], y[0], 0
    for i in range(len(x)):
        if np.hypot(x[i] - x0, y[i] - y0) > r_max:
            out.append((x[start : i + 1] - x0, y[start : i + 1] - y0))
            x0, y0, start = x[i], y[i], i
    out.append((x[start:] - x0, y[start:] - y0))
    return out


def main(out_dir, *, quick=False, workers=None):
    N = QUICK["WINDOW"] if quick else WINDOW
    K = QUICK["WINDOWS"] if quick else WINDOWS
    n_mj = QUICK["MUJOCO_PERIODS"] if quick else MUJOCO_PERIODS
    prm = preset(PRESET)
    tr = reduced.trajectory(prm, 0.0, 0.0, N * K + 200, samples=2)
    x, y = tr.x[::2][200:], tr.y[::2][200:]
    rw = measures.random_walk(x, y, N)
    fb = crossval.simulate_fullbody(
        prm, p0=0.0, q0=0.0, periods=n_mj, samples=2, steps_per_period=MUJOCO_STEPS
    )
    plt = style()
    fig, (a, b, c) = plt.subplots(1, 3, figsize=(12, 3.8))
    for fx, fy in _fragments(fb["x"], fb["y"], R_MAX):
        a.plot(fx, fy, lw=0.6)
    a.set_aspect("equal", "datalim")
    a.set_xlabel(r"$x$")
    a.set_ylabel(r"$y$")
    a.set_title(f"MuJoCo path of R, {n_mj} periods (fragments restart beyond r = {R_MAX:g})")
    r = np.sort(rw["r"])
    b.plot(r, np.arange(1, len(r) + 1) / len(r), label=f"eq 12, N = {N}")
    b.plot(
        r,
        1 - np.exp(-(r**2) / (2 * rw["sigma2"])),
        ".",
        ms=3,
        label=rf"Rayleigh, $\sigma^2={rw['sigma2']:.3g}$",
    )
    b.set_xlabel(r"distance $r$ over $N$ periods")
    b.set_ylabel("cumulative distribution")
    b.legend()
    th = np.sort(rw["theta"])
    c.plot(th, np.arange(1, len(th) + 1) / len(th), label="eq 12")
    c.plot([-np.pi, np.pi], [0, 1], "k--", lw=0.8, label="uniform")
    c.set_xlabel(r"azimuth $\theta$")
    c.set_ylabel("cumulative distribution")
    c.legend()
    fig.suptitle(f"Fig 7: random walk, {PRESET} ({prm.as_dict()})", fontsize=8)
    png = save(fig, out_dir, "fig07")
    s2_1000 = rw["sigma2"] * 1000 / N  # diffusive scaling when N differs from 1000
    mj = measures.random_walk(fb["x"][::2], fb["y"][::2], max(1, n_mj // 8))
    rows = [
        row(
            "fig07",
            "distances over N periods follow the Rayleigh law",
            "Rayleigh (dots on the line)",
            f"KS p = {rw['ks_rayleigh_p']:.3g} ({K} windows of N = {N})",
            verdict(rw["ks_rayleigh_p"] > 0.01),
            conditions=f"{PRESET}, from rest",
            value=rw["ks_rayleigh_p"],
        ),
        row(
            "fig07",
            "azimuths are uniform on [0, 2 pi)",
            "uniform",
            f"KS p = {rw['ks_angle_p']:.3g}",
            verdict(rw["ks_angle_p"] > 0.01),
            fullbody=f"KS p = {mj['ks_angle_p']:.3g} (8 windows of {max(1, n_mj // 8)} periods)",
            conditions=f"{PRESET}, from rest",
            value=rw["ks_angle_p"],
        ),
        row(
            "fig07",
            "sigma**2 for N = 1000",
            f"{PAPER_SIGMA2:.2g}",
            f"{s2_1000:.3g}"
            + ("" if N == 1000 else f" (sigma^2 = {rw['sigma2']:.3g} at N = {N}, scaled by 1000/N)")
            + "; the paper's s for Fig 5c is not given, "
            f"s = {prm.s:g} is our choice",
            verdict(abs(s2_1000 / PAPER_SIGMA2 - 1) < 0.2, differs=True),
            conditions=f"{PRESET}: {prm.as_dict()}",
            value=s2_1000,
        ),
    ]
    return {"png": png, "rows": rows}


if __name__ == "__main__":
    import sys

    print(main(sys.argv[1] if len(sys.argv) > 1 else "out", quick="--quick" in sys.argv))
