"""The claims of Figs 2-7 (acceleration, its regions and laws, the reaction force, the random
walk) as tests over parameter points, for :mod:`sleigh_mj.claims`.

Each test applies the criterion of its report row (``analysis/fig02_*.py`` ...
``fig07_*.py``: same thresholds) at the quick report's size or smaller:

* Fig 2: eq 12 (the stroboscopic map, eq 11) against the averaged eq 18 and the steady
  level of eq 22 after 1000 periods from rest;
* Fig 3: conditions 19 against eq 12 on a coarse (s, mu) grid; eq 22's two laws in nu1;
  eq 18 integrated to ``tau = 8/nu1`` against eq 22;
* Fig 4: the monodromy of eq 24 (parametric instability) on a (nu1, mu) grid and at
  ``nu1 = nu3 = 0``;
* Fig 5: escape and growth per period against the monodromy multiplier at ``s = 0``,
  boundedness, the largest Lyapunov exponent of the attractor, the RMS momentum;
* Fig 6: eq 10a's reaction force along eq 12, its growth from the first half of the run to
  the second;
* Fig 7: the random walk of the sleigh (eq 10's path): Kolmogorov-Smirnov tests of the
  Rayleigh and uniform laws, and ``sigma**2`` scaled to ``N = 1000``.

The module imports only the reduced model and the chaos tools; :mod:`sleigh_mj.claims`
turns each dict of :data:`CLAIMS` into a :class:`~sleigh_mj.claims.Claim`.
"""

from __future__ import annotations

import functools

import numpy as np

from .. import chaos
from ..chaos import measures
from ..params import PRESETS, SleighParams
from ..reduced import averaging, kernels
from ..reduced import model as reduced

__all__ = ["CLAIMS", "FIG5_S_RANGE", "PAPER_SIGMA2", "walk", "sigma2_1000"]

_FIG2 = PRESETS["fig2"].as_dict()  # I0 = 1, a = 1, eps = 0.3, nu1 = 0.001; s = 3, mu = 0.2
_FIG2_PANELS = {  # the other three curves of Fig 2, (s, mu)
    "fig02 s=4, mu=0.2": {"s": 4.0},
    "fig02 s=4, mu=0.3": {"s": 4.0, "mu": 0.3},
    "fig02 s=3, mu=0.1": {"mu": 0.1},
}
_FIG3_S, _FIG3_MU = (-1.0, 6.0), (0.01, 0.99)
_FIG3_GRID = (40, 30)  # (s, mu), the quick report's
_NU1_LAWS = np.geomspace(1e-6, 1e-1, 11)  # the figure's sweep for the two laws
_NU1_STEADY = np.geomspace(1e-5, 1e-1, 9)  # eq 18 vs eq 22 (1e-6 costs 1.2 s a point)
_FIG4 = PRESETS["fig4"].as_dict()  # a = s = 0, I0 = 0.15, eps = 1, mu = 0.85, nu1 = 0.35
_FIG4_NU3 = (0.0, 0.1, 0.2, 0.4)
_FIG4_GRID = (20, 40)  # (nu1, mu) over (0, 1) x (0.3, 0.99)
_FIG5 = {k: PRESETS[k].as_dict() for k in ("fig5a", "fig5b", "fig5c")}
_FIG5_START = (0.1, 0.1)
_FIG5_PERIODS = 600  # the quick report's
_LYAP = dict(transient=_FIG5_PERIODS, periods=1000, batches=5)
_FIG6_PERIODS = 120
_WALK_N, _WALK_K = 50, 200  # the quick report's windows
#: The paper's sigma**2 of Fig 7 (N = 1000).
PAPER_SIGMA2 = 5.3e5
#: Offsets s the paper uses with Fig 5's parameters (0.0011 in Fig 6b, 0.1 in Figs 8-10):
#: where the open s of Fig 5c is plausible.
FIG5_S_RANGE = (0.0011, 0.1)
# Fig 3's axis ticks (s from -1 to 6 by 1, mu by 0.2) and Fig 2's curve values
_TICKS_S = tuple(float(v) for v in range(-1, 7))
_TICKS_MU = (0.0, 0.2, 0.4, 0.6, 0.8, 1.0)


def _out(holds, value):
    return np.asarray(holds, dtype=bool), np.asarray(value, dtype=float)


# --- Fig 2 ------------------------------------------------------------------------------


def _fig2_end(prms):
    """p after 1000 periods from rest (eq 11) and the averaged eq 18 there, per point."""
    pts, _ = reduced.poincare_batch(kernels.pack_batch(prms), 0.0, 0.0, periods=1000, keep=False)
    tau = 2 * np.pi * 1000
    avg = np.array([averaging.integrate_averaged(g, [tau])[0] for g in prms])
    return pts[0], avg


def fig02_averaging(prms, starts):
    """Eq 18 within 2 % of eq 12 after 1000 periods from rest (value: the relative gap)."""
    p, avg = _fig2_end(prms)
    rel = np.abs(p - avg) / np.abs(avg)
    return _out(rel < 0.02, rel)


def fig02_steady(prms, starts):
    """p after 1000 periods within 3 % of eq 22's root (value: the relative gap)."""
    p, _ = _fig2_end(prms)
    p22 = np.array([averaging.steady_momentum(g) for g in prms])
    rel = np.abs(p - p22) / p22
    return _out(rel < 0.03, rel)


# --- Fig 3 ------------------------------------------------------------------------------


def fig03_regions(prms, starts):
    """Conditions 19 against eq 12 on a 40 x 30 (s, mu) grid from rest, 1000 periods:
    where they hold p reaches half eq 22's level, where they fail ``|p| <= 0.02``; holds on
    more than 97 % of the grid (value: the share)."""
    s_vals = np.linspace(*_FIG3_S, _FIG3_GRID[0])
    mu_vals = np.linspace(*_FIG3_MU, _FIG3_GRID[1])
    S, MU = np.meshgrid(s_vals, mu_vals)
    out = []
    for g0 in prms:
        grid = [g0.replace(mu=m, s=s) for m, s in zip(MU.ravel(), S.ravel())]
        pts, _ = reduced.poincare_batch(
            kernels.pack_batch(grid), 0.0, 0.0, periods=1000, keep=False
        )
        acc = np.array([averaging.accelerating(g) for g in grid])
        p22 = np.array([averaging.steady_momentum(g) if a else np.nan for g, a in zip(grid, acc)])
        ok = np.where(acc, pts[0] >= 0.5 * p22, np.abs(pts[0]) <= 0.02)
        out.append(float(ok.mean()))
    share = np.array(out)
    return _out(share > 0.97, share)


def fig03_laws(prms, starts):
    """Local slopes of eq 22 in nu1: -1 within 0.1 at nu1 = 0.01-0.1, -1/3 within 0.05 at
    1e-6-1e-5 (value: the low slope)."""
    holds, lo = [], []
    x = np.log(_NU1_LAWS)
    for g in prms:
        p22 = np.log([averaging.steady_momentum(g.replace(nu1=v)) for v in _NU1_LAWS])
        hi_s = np.polyfit(x[-3:], p22[-3:], 1)[0]
        lo_s = np.polyfit(x[:3], p22[:3], 1)[0]
        holds.append(abs(hi_s + 1) < 0.1 and abs(lo_s + 1 / 3) < 0.05)
        lo.append(lo_s)
    return _out(holds, lo)


def fig03_steady(prms, starts):
    """Eq 18 integrated to ``tau = 8/nu1`` within 5 % of eq 22 for nu1 = 1e-5..0.1
    (value: the largest relative gap)."""
    gaps = []
    for g in prms:
        gap = 0.0
        for v in _NU1_STEADY:
            h = g.replace(nu1=float(v))
            p18 = averaging.integrate_averaged(h, [8.0 / v])[0]
            p22 = averaging.steady_momentum(h)
            gap = max(gap, abs(p18 - p22) / p22)
        gaps.append(gap)
    gaps_a = np.array(gaps)
    return _out(gaps_a < 0.05, gaps_a)


# --- Fig 4 ------------------------------------------------------------------------------


def _unstable(grid):
    m = chaos.monodromy_batch(chaos.eq24_params(kernels.pack_batch(grid)), 0.0, 0.0)
    return np.abs(m["multipliers"][:, 0]) > 1.0 + chaos.UNSTABLE_TOL


def fig04_mass(prms, starts):
    """The smallest unstable mu of eq 24 on a 20 x 40 (nu1, mu) grid over (0, 1) x
    (0.3, 0.99), for nu3 = 0, 0.1, 0.2, 0.4, is above 0.5 (value: the smallest)."""
    nu1 = np.linspace(0.0, 1.0, _FIG4_GRID[0])
    mu = np.linspace(0.3, 0.99, _FIG4_GRID[1])
    N1, MU = np.meshgrid(nu1, mu)
    lows = []
    for g in prms:
        low = np.inf
        for nu3 in _FIG4_NU3:
            grid = [g.replace(nu1=n, mu=m, nu3=nu3) for n, m in zip(N1.ravel(), MU.ravel())]
            bad = _unstable(grid).reshape(N1.shape)
            if bad.any():
                low = min(low, float(mu[np.nonzero(bad.any(axis=1))[0][0]]))
        lows.append(low)
    low_a = np.array(lows)
    return _out(np.isfinite(low_a) & (low_a > 0.5), np.where(np.isfinite(low_a), low_a, np.nan))


def fig04_frictionless(prms, starts):
    """At nu1 = nu3 = 0 the largest multiplier's modulus is 1 within 1e-9, and at nu1 = 0,
    nu3 = 0.1 no mu of (0.3, 0.99) is unstable (value: the modulus)."""
    free = chaos.monodromy_batch(kernels.pack_batch([g.replace(nu1=0, nu3=0) for g in prms]))
    mods = np.abs(free["multipliers"][:, 0])
    mu = np.linspace(0.3, 0.99, _FIG4_GRID[1])
    holds = []
    for g, m0 in zip(prms, mods):
        at_zero = _unstable([g.replace(nu1=0.0, nu3=0.1, mu=m) for m in mu]).any()
        holds.append(abs(m0 - 1) < 1e-9 and not at_zero)
    return _out(holds, mods)


# --- Fig 5 ------------------------------------------------------------------------------


def fig05_unbounded(prms, starts):
    """From (0.1, 0.1) at s = 0 the orbit escapes within 600 periods, growing per period by
    the monodromy multiplier within 1e-6 of it (value: the growth per period)."""
    holds, rates = [], []
    for g in prms:
        pts = reduced.poincare_map(g, *_FIG5_START, _FIG5_PERIODS, on_escape="truncate")
        lam = chaos.monodromy(g)["multipliers"][0].real
        seg = pts[5:40, 0]
        rate = float(np.median(seg[1:] / seg[:-1])) if len(seg) > 2 else np.nan
        holds.append(len(pts) < _FIG5_PERIODS + 1 and abs(rate - lam) < 1e-6 * abs(lam))
        rates.append(rate)
    return _out(holds, rates)


def _fig5_run(prms):
    pts, alive = reduced.poincare_batch(
        kernels.pack_batch(prms), *_FIG5_START, periods=_FIG5_PERIODS, keep=True
    )
    rms = np.sqrt((pts[_FIG5_PERIODS // 2 :, 0] ** 2).mean(axis=0))
    return alive, rms


def fig05_bounded(prms, starts):
    """From (0.1, 0.1) the orbit stays bounded for 600 periods (value: RMS p over the second
    half)."""
    alive, rms = _fig5_run(prms)
    return _out(alive, np.where(alive, rms, np.nan))


def fig05_chaotic(prms, starts):
    """The attractor reached after 600 periods has its largest exponent above 0.01 (1000
    periods averaged); with several starts, the claim holds where more than half of them
    do (an escaped start counts against it). Value: the median exponent."""
    B, S = starts.shape[:2]
    packed = np.repeat(kernels.pack_batch(prms), S, axis=1)
    r = chaos.lyapunov_batch(packed, starts[..., 0].ravel(), starts[..., 1].ravel(), **_LYAP)
    L1 = np.where(r["alive"], r["exponents"][0], np.nan).reshape(B, S)
    chaotic = np.nan_to_num(L1, nan=-np.inf) > 0.01
    return _out(chaotic.sum(axis=1) * 2 > S, np.nanmedian(np.where(np.isnan(L1), -1.0, L1), 1))


_S_RATIO = _FIG5["fig5c"]["s"] / _FIG5["fig5b"]["s"]


def fig05_rms_order(prms, starts):
    """RMS p on the attractor at the point's s above that at ``s * 0.01/0.0011`` (panel c at
    the same relative change), both from (0.1, 0.1), 600 periods (value: the ratio b/c)."""
    alive_b, rms_b = _fig5_run(prms)
    alive_c, rms_c = _fig5_run([g.replace(s=g.s * _S_RATIO) for g in prms])
    ratio = np.where(alive_b & alive_c, rms_b / rms_c, np.nan)
    return _out(alive_b & alive_c & (rms_b > rms_c), ratio)


# --- Fig 6 ------------------------------------------------------------------------------


def _force_growth(g):
    try:
        tr = reduced.trajectory(g, *_FIG5_START, _FIG6_PERIODS, samples=32)
    except reduced.DivergenceError:
        m = int(np.log(kernels.P_ESCAPE / 1e3) / np.log(1.17)) // 2
        tr = reduced.trajectory(g, *_FIG5_START, m, samples=32)
    F = np.abs(tr.F)
    half = len(F) // 2
    return float(F[half:].max() / max(F[:half].max(), 1e-300))


def fig06_unbounded(prms, starts):
    """max|F| of eq 10a over the second half of the run above 100 x the first half's
    (value: the ratio)."""
    g = np.array([_force_growth(p) for p in prms])
    return _out(g > 100, g)


def fig06_bounded(prms, starts):
    """max|F| of eq 10a over the second half of 120 periods below 3 x the first half's
    (value: the ratio)."""
    g = np.array([_force_growth(p) for p in prms])
    return _out(g < 3, g)


# --- Fig 7 ------------------------------------------------------------------------------


@functools.lru_cache(maxsize=256)
def walk(values: tuple) -> dict:
    """The random walk of eq 10 from rest at one point (cached: three claims share it)."""
    prm = SleighParams(*values)
    tr = reduced.trajectory(prm, 0.0, 0.0, _WALK_N * _WALK_K + 200, samples=2)
    x, y = tr.x[::2][200:], tr.y[::2][200:]
    return measures.random_walk(x, y, _WALK_N)


def fig07_rayleigh(prms, starts):
    """Distances over N = 50 periods (200 windows, from rest after 200 periods) pass the
    Kolmogorov-Smirnov test of the Rayleigh law at p > 0.01 (value: its p)."""
    p = np.array([walk(g.as_tuple()[:7])["ks_rayleigh_p"] for g in prms])
    return _out(p > 0.01, p)


def fig07_uniform(prms, starts):
    """Azimuths over N = 50 periods pass the Kolmogorov-Smirnov test of the uniform law at
    p > 0.01 (value: its p)."""
    p = np.array([walk(g.as_tuple()[:7])["ks_angle_p"] for g in prms])
    return _out(p > 0.01, p)


def sigma2_1000(prm: SleighParams) -> tuple[float, float]:
    """``sigma**2`` of the walk scaled diffusively to N = 1000, and its standard error
    (``sigma**2 / sqrt(K)`` for K windows: ``r**2`` of a Rayleigh law has the standard
    deviation of its mean ``2 sigma**2``)."""
    rw = walk(prm.as_tuple()[:7])
    s2 = float(rw["sigma2"]) * 1000 / _WALK_N
    return s2, s2 / np.sqrt(_WALK_K)


def fig07_sigma2(prms, starts):
    """sigma**2 at N = 1000 (scaled from N = 50) within 20 % of the paper's 5.3e5
    (value: sigma**2)."""
    s2 = np.array([sigma2_1000(g)[0] for g in prms])
    return _out(np.abs(s2 / PAPER_SIGMA2 - 1) < 0.2, s2)


# --- the claims ------------------------------------------------------------------------

_FIG2_AXES = (("s", -1.0, 6.0), ("mu", 0.01, 0.99))
_FIG5_PANELS = {
    "fig5a": {"s": 0.0},
    "fig5b": {"s": _FIG5["fig5b"]["s"]},
    "fig5c": {"s": _FIG5["fig5c"]["s"]},
}


def _panels(own: str) -> dict:
    return {k: v for k, v in _FIG5_PANELS.items() if k != own}


CLAIMS: list[dict] = [
    dict(
        name="fig02-averaging",
        figure="fig02",
        text="eq 18 agrees with the numerics of eq 12 (Fig 2)",
        point=_FIG2,
        test=fig02_averaging,
        differs=True,
        fixed=("nu3",),
        axes=_FIG2_AXES,
        ticks={"s": _TICKS_S, "mu": _TICKS_MU},
        panels=_FIG2_PANELS,
        cost=0.01,
    ),
    dict(
        name="fig02-steady",
        figure="fig02",
        text="the momentum stabilises at the level of eq 22",
        point=_FIG2,
        test=fig02_steady,
        differs=True,
        fixed=("nu3",),
        axes=_FIG2_AXES,
        ticks={"s": _TICKS_S, "mu": _TICKS_MU},
        panels=_FIG2_PANELS,
        cost=0.01,
    ),
    dict(
        name="fig03-regions",
        figure="fig03",
        text="acceleration occurs where conditions 19 hold (white regions)",
        point=_FIG2,
        test=fig03_regions,
        differs=True,
        # s and mu are the chart's axes, nu3 = 0 a premise of conditions 19
        fixed=("s", "mu", "nu3"),
        axes=(("nu1", 1e-4, 0.01), ("eps", 0.05, 1.0)),
        ticks={"nu1": (0.0, 0.001, 0.002, 0.005, 0.01), "eps": (0.1, 0.2, 0.3, 0.4, 0.5)},
        cost=1.4,
    ),
    dict(
        name="fig03-laws",
        figure="fig03",
        text="eq 22: p ~ nu1**-1 above the crossover, nu1**(-1/3) below",
        point=_FIG2,
        test=fig03_laws,
        differs=True,
        fixed=("nu1", "nu3"),  # nu1 is swept
        cost=0.002,
    ),
    dict(
        name="fig03-steady",
        figure="fig03",
        text="eq 22 is the steady level of the averaged eq 18",
        point=_FIG2,
        test=fig03_steady,
        differs=True,
        fixed=("nu1", "nu3"),
        cost=0.15,
    ),
    dict(
        name="fig04-mass",
        figure="fig04",
        text="parametric instability needs a large oscillating mass",
        point=_FIG4,
        test=fig04_mass,
        differs=True,
        # D = 0 (a = s = 0) is eq 24's premise; mu, nu1 are the chart's axes, nu3 its levels
        fixed=("a", "s", "mu", "nu1", "nu3"),
        cost=0.15,
    ),
    dict(
        name="fig04-frictionless",
        figure="fig04",
        text="without friction there is no parametric growth (z = const)",
        point={**_FIG4, "nu1": 0.0, "nu3": 0.0},
        test=fig04_frictionless,
        fixed=("a", "s", "nu1", "nu3"),
        cost=0.01,
    ),
    dict(
        name="fig05a-unbounded",
        figure="fig05",
        text="s = 0: unbounded acceleration (linear eq 23)",
        point=_FIG5["fig5a"],
        test=fig05_unbounded,
        fixed=("a", "s"),  # eq 23 is linear at D = 0
        start=_FIG5_START,
        panels=_panels("fig5a"),
        cost=0.01,
    ),
    dict(
        name="fig05b-bounded",
        figure="fig05",
        text="s = 0.0011: bounded acceleration (attractor)",
        point=_FIG5["fig5b"],
        test=fig05_bounded,
        start=_FIG5_START,
        axes=(("s", 0.0, 0.02),),
        panels=_panels("fig5b"),
        cost=0.01,
    ),
    dict(
        name="fig05b-chaotic",
        figure="fig05",
        text="s = 0.0011: the attractor is chaotic",
        point=_FIG5["fig5b"],
        test=fig05_chaotic,
        differs=True,
        start=_FIG5_START,
        chaos=True,
        axes=(("s", 0.0002, 0.02),),
        panels=_panels("fig5b"),
        cost=0.01,
    ),
    dict(
        name="fig05c-bounded",
        figure="fig05",
        text="s = 0.01: bounded acceleration (attractor)",
        point=_FIG5["fig5c"],
        test=fig05_bounded,
        start=_FIG5_START,
        axes=(("s", 0.0, 0.02),),
        panels=_panels("fig5c"),
        cost=0.01,
    ),
    dict(
        name="fig05c-chaotic",
        figure="fig05",
        text="s = 0.01: the attractor is chaotic",
        point=_FIG5["fig5c"],
        test=fig05_chaotic,
        differs=True,
        start=_FIG5_START,
        chaos=True,
        axes=(("s", 0.0002, 0.02),),
        panels=_panels("fig5c"),
        cost=0.01,
    ),
    dict(
        name="fig05-rms-order",
        figure="fig05",
        text="the RMS momentum grows as s approaches the degenerate s = 0",
        point=_FIG5["fig5b"],
        test=fig05_rms_order,
        start=_FIG5_START,
        cost=0.02,
    ),
    dict(
        name="fig06a-unbounded",
        figure="fig06",
        text="s = 0: the reaction force oscillates without bound",
        point=PRESETS["fig6a"].as_dict(),
        test=fig06_unbounded,
        fixed=("a", "s"),
        start=_FIG5_START,
        panels={"fig6b": {"s": PRESETS["fig6b"].s}},
        cost=0.01,
    ),
    dict(
        name="fig06b-bounded",
        figure="fig06",
        text="s = 0.0011: the reaction force stays bounded",
        point=PRESETS["fig6b"].as_dict(),
        test=fig06_bounded,
        start=_FIG5_START,
        axes=(("s", 0.0, 0.02),),
        panels={"fig6a": {"s": 0.0}},
        cost=0.01,
    ),
    dict(
        name="fig07-rayleigh",
        figure="fig07",
        text="distances over N periods follow the Rayleigh law",
        point=_FIG5["fig5c"],
        test=fig07_rayleigh,
        start=(0.0, 0.0),
        cost=0.5,
    ),
    dict(
        name="fig07-uniform",
        figure="fig07",
        text="azimuths are uniform on [0, 2 pi)",
        point=_FIG5["fig5c"],
        test=fig07_uniform,
        start=(0.0, 0.0),
        cost=0.5,
    ),
    dict(
        name="fig07-sigma2",
        figure="fig07",
        text="sigma**2 for N = 1000",
        point=_FIG5["fig5c"],
        test=fig07_sigma2,
        differs=True,
        start=(0.0, 0.0),
        axes=(("s", 0.001, 0.1),),  # the open parameter (Fig 5c's s)
        cost=0.5,
    ),
]
