"""The claims of the paper's Figs 8-13 (regimes, bifurcations, attractors, Kaplan-Yorke
dimensions, friction) as tests over parameter points, for :mod:`sleigh_mj.claims`.

Each report row of ``analysis/fig08_regime_charts.py`` ... ``fig13_friction_attractors.py``
is one entry of :data:`CLAIMS` (the keyword arguments of :class:`sleigh_mj.claims.Claim`);
Fig 10's two rows over panels (a)-(i) are one entry per panel they rest on, with the row's
text.  Each test applies its script's criterion, with the script's thresholds, to a batch of
parameter points, at a smaller size (fewer periods, coarser inner grids), and all of them
iterate the stroboscopic map of eq 11 (eq 12 integrated over a period):

* Fig 8 (``fig08-regimes``): a coarse regime chart over the figure's (mu, nu1) window with
  the point's other parameters; chaos and periodic regimes each above 5 % of it, the sign of
  L1 matching the regime on more than 95 %.
* Fig 9 (``fig09-symmetry-loss``, ``fig09-cascade``): the figure's orbit diagram over
  mu in [0.74, 0.93] by continuation, at the point's nu1 (and other parameters), stopped
  once the claim is decided: the first value whose orbit is asymmetric under eq 9 within
  0.005 of mu = 0.765; period 2 and then period 4 after it.
* Fig 10 (``fig10a-regime`` ... ``fig10i-regime``, ``fig10d-symmetry`` ...): each panel's
  largest exponent above or below 0.01 as the paper lists it; the tau = 0 and mirrored
  tau = pi sections of the chaotic ones at the same energy distance as the tau = 0
  section's halves (symmetric under eq 9) or not.
* Fig 11 (``fig11a-ky``, ``fig11b-ky``, ``fig11c-ky``, ``fig11b-basins``): the
  Kaplan-Yorke dimension ``D_KY = 1 + L1/|L2|`` of the frictionless attractor reached
  from ``(p, q) = (5, 0)`` within ``max(0.05, 2 * error)`` of the paper's; for Fig 11b
  also a coarse basin chart over starts, a chaotic attractor reached from some start.
* Fig 12 (``fig12-friction``): coarse Lyapunov charts on (mu, s) without friction and at
  the point's nu1: chaos in the fat-attractor region (mu < 0.5) below half, in the
  thin-attractor region (mu > 0.6, s < 0.4) above half of the frictionless share.
* Fig 13 (``fig13-ky``): the Kaplan-Yorke dimension at nu1 = 0, nu1/2 and nu1 (the
  point's), spread below 0.1 and every dimension above 1.

Attractor claims (``chaos=True``) get an ensemble of starts per point and decide by the
rule of :func:`sleigh_mj.chaos.lyapunov_ensemble`: the orbits are grouped into attractors
by :func:`sleigh_mj.chaos.identify_attractors` and the attractor reached by most starts
(ties: the one reached first in start order, the caption's start first) gives the mean
exponents; the symmetry claims take the verdict of most starts (ties: the caption's
start's).  Every
orbit runs at its own point's step count (:func:`sleigh_mj.reduced.kernels.steps_for`), so a
point's outcome does not depend on the other points of its batch.  The tests are
module-level functions, deterministic, and call the public batch API (``lyapunov_batch``,
``poincare_batch``, ``attractor_tails``) once per stage over all points and starts (once per
mu value in Fig 9's continuation); only the half-period images of eq 9's test
(``reduced.trajectory`` over one period) and the labels run orbit by orbit.
"""

from __future__ import annotations

import math

import numpy as np

from .. import chaos
from ..params import SleighParams, preset
from ..reduced import kernels as K
from ..reduced import model as reduced

__all__ = ["CLAIMS"]


# --- shared machinery ------------------------------------------------------------------


def _check(prms, starts) -> tuple[list, np.ndarray]:
    """The test's arguments checked: ``prms`` B SleighParams, ``starts`` (B, S, 2) finite."""
    prms = list(prms)
    if not all(isinstance(p, SleighParams) for p in prms):
        raise ValueError("prms must be a sequence of SleighParams")
    st = np.asarray(starts, dtype=float)
    if st.ndim != 3 or st.shape[0] != len(prms) or st.shape[1] < 1 or st.shape[2] != 2:
        raise ValueError(
            f"starts must have shape (B, S, 2) with B = {len(prms)} points and S >= 1, "
            f"got shape {st.shape}"
        )
    if not np.isfinite(st).all():
        raise ValueError("starts must be finite")
    return prms, st


def _steps(packed: np.ndarray) -> np.ndarray:
    """Each column's own step count (not the batch's largest)."""
    return np.array([K.steps_for(packed[:, i]) for i in range(packed.shape[1])], dtype=np.int64)


def _lyapunov(packed, p0, q0, *, transient, periods, batches=10, tails=False, steps=None):
    """:func:`chaos.lyapunov_verdicts` (and :func:`chaos.attractor_tails`) over columns run
    at their own step counts (``steps`` (N,), default each column's): one call per distinct
    count.  Returns ``exponents``, ``stderr`` (2, N), ``p``, ``q`` (N,), ``escaped`` (N,),
    the convergence rule's ``verdict``, ``converged`` and ``ky`` (N,) (``D_KY`` of a
    converged chaos, NaN elsewhere) and, with ``tails``, ``tails`` (ATTRACTOR_TAIL, 2, N)."""
    N = packed.shape[1]
    p0 = np.broadcast_to(np.asarray(p0, float), (N,))
    q0 = np.broadcast_to(np.asarray(q0, float), (N,))
    steps = _steps(packed) if steps is None else np.asarray(steps)
    out = {
        "exponents": np.full((2, N), np.nan),
        "stderr": np.full((2, N), np.nan),
        "p": np.full(N, np.nan),
        "q": np.full(N, np.nan),
        "escaped": np.ones(N, bool),
        "verdict": np.full(N, chaos.REGIMES["escape"], np.int16),
        "converged": np.zeros(N, bool),
        "ky": np.full(N, np.nan),
    }
    if tails:
        out["tails"] = np.full((chaos.ATTRACTOR_TAIL, 2, N), np.nan)
    for s in np.unique(steps):
        c = np.flatnonzero(steps == s)
        r = chaos.lyapunov_verdicts(
            packed[:, c],
            p0[c],
            q0[c],
            transient=transient,
            periods=periods,
            batches=batches,
            steps=int(s),
        )
        out["exponents"][:, c] = r["exponents"]
        out["stderr"][:, c] = r["stderr"]
        out["p"][c], out["q"][c] = r["p"], r["q"]
        out["verdict"][c], out["converged"][c] = r["verdict"], r["converged"]
        out["ky"][c] = r["kaplan_yorke"]
        esc = ~r["alive"]
        if tails:
            t, alive = chaos.attractor_tails(packed[:, c], r["p"], r["q"], steps=int(s))
            out["tails"][:, :, c] = t
            esc |= ~alive
        out["escaped"][c] = esc
    return out


def _poincare(packed, p0, q0, *, periods, tau0=0.0, steps=None):
    """:func:`reduced.poincare_batch` at each column's own step count: points
    (periods + 1, 2, N) and ``alive`` (N,)."""
    N = packed.shape[1]
    steps = _steps(packed) if steps is None else np.asarray(steps)
    pts = np.full((periods + 1, 2, N), np.nan)
    alive = np.zeros(N, bool)
    for s in np.unique(steps):
        c = np.flatnonzero(steps == s)
        pts[:, :, c], alive[c] = reduced.poincare_batch(
            packed[:, c], p0[c], q0[c], periods=periods, tau0=tau0, steps=int(s)
        )
    return pts, alive


def _ensembles(prms, starts, *, transient, periods) -> dict:
    """Per point, the attractor most of its starts reach (the rule of
    :func:`chaos.lyapunov_ensemble`): ``exponents`` (2, B) its members' mean, ``ky`` (B,) the
    Kaplan-Yorke dimension of that mean, ``ky_between`` (B,) ``std(D_i)/sqrt(n)`` of the
    members (NaN for n < 2), ``members`` (B,).  One ``lyapunov_batch`` over all B x S
    starts; NaN where every start escaped."""
    B, S = starts.shape[:2]
    packed = np.repeat(K.pack_batch(prms), S, axis=1)
    r = _lyapunov(
        packed,
        starts[:, :, 0].ravel(),
        starts[:, :, 1].ravel(),
        transient=transient,
        periods=periods,
        tails=True,
    )
    E, SE, T, esc = r["exponents"], r["stderr"], r["tails"], r["escaped"]
    out = {
        "exponents": np.full((2, B), np.nan),
        "ky": np.full(B, np.nan),
        "ky_between": np.full(B, np.nan),
        "members": np.zeros(B, np.int64),
    }
    codes = chaos.classify_batch(T, E, esc, r["verdict"])
    for b in range(B):
        c = slice(b * S, (b + 1) * S)
        labels, atts = chaos.identify_attractors(
            T[:, :, c], E[:, c], SE[:, c], esc[c], codes=codes[c]
        )
        m = np.flatnonzero(labels == 0)
        if m.size == 0:
            continue
        e = E[:, c][:, m]
        mean = e.mean(axis=1)
        out["exponents"][:, b] = mean
        conv = bool(r["converged"][c][m].all()) or atts[0]["period"] > 0
        # D_KY only of a converged chaos (the convergence rule), NaN elsewhere
        if atts[0]["regime"] == "chaotic" and conv:
            out["ky"][b] = chaos.kaplan_yorke(mean)
            if m.size > 1:
                kys = np.array([chaos.kaplan_yorke(e[:, i]) for i in range(m.size)])
                out["ky_between"][b] = kys.std(ddof=1) / math.sqrt(m.size)
        out["members"][b] = m.size
    return out


# --- Fig 8: regime chart on (mu, nu1) ---------------------------------------------------

#: The figure's window (``fig08_regime_charts.MU_RANGE``, ``NU1_RANGE``).
FIG8_MU, FIG8_NU1 = (0.7, 0.99), (0.1, 0.6)
#: The test's chart: 12 x 12 (the quick figure's 24 x 24), the quick 200 + 200 periods.
FIG8_GRID, FIG8_TRANSIENT, FIG8_PERIODS = (12, 12), 200, 200


def fig08_regimes(prms, starts):
    """Fig 8: chaos and periodic regimes share the (mu, nu1) window, and L1 > 0 exactly
    where the regime chart shows chaos.

    At each point a 12 x 12 regime chart over the figure's window mu in [0.7, 0.99],
    nu1 in [0.1, 0.6] (``np.linspace``, as :func:`sleigh_mj.chaos.charts.chart`), with the
    point's I0, a, s, eps, nu3 (its own mu and nu1 are the chart's axes and do not
    enter), from ``starts[:, 0]``, 200 + 200 periods, each orbit classified by
    :func:`chaos.classify` on its next ``CLASSIFY_TAIL`` strobe points (the chart's
    ``regime`` kind).  Holds when the chaotic share and the periodic share (codes 1-16)
    both exceed 0.05 and the sign of L1 matches "chaotic" on more than 0.95 of the chart
    (the script's thresholds).  Value: that matching share.
    """
    prms, st = _check(prms, starts)
    nx, ny = FIG8_GRID
    X, Y = np.meshgrid(np.linspace(*FIG8_MU, nx), np.linspace(*FIG8_NU1, ny))
    G = X.size
    grid = [
        p.replace(mu=float(m), nu1=float(n)) for p in prms for m, n in zip(X.ravel(), Y.ravel())
    ]
    packed = K.pack_batch(grid)
    steps = _steps(packed)
    r = _lyapunov(
        packed,
        np.repeat(st[:, 0, 0], G),
        np.repeat(st[:, 0, 1], G),
        transient=FIG8_TRANSIENT,
        periods=FIG8_PERIODS,
        batches=5,
        steps=steps,
    )
    pts, alive = _poincare(packed, r["p"], r["q"], periods=chaos.CLASSIFY_TAIL - 1, steps=steps)
    codes = chaos.classify_batch(pts, r["exponents"], r["escaped"] | ~alive, r["verdict"]).reshape(
        len(prms), G
    )
    L1 = r["exponents"][0].reshape(len(prms), G)
    chaos_frac = (codes == 0).mean(axis=1)
    periodic = ((codes >= 1) & (codes <= 16)).mean(axis=1)
    consistent = ((L1 > 0) == (codes == 0)).mean(axis=1)
    return (chaos_frac > 0.05) & (periodic > 0.05) & (consistent > 0.95), consistent


# --- Fig 9: orbit diagram over mu -------------------------------------------------------

#: The figure's diagram (``fig09_orbit_diagram``): mu values, the quick transient and kept
#: points at each value, the paper's onset and the script's tolerance.
FIG9_MU = np.linspace(0.74, 0.93, 100)
FIG9_TRANSIENT, FIG9_KEEP = 300, 64
FIG9_ONSET, FIG9_ONSET_TOL = 0.765, 0.005
#: Asymmetry under eq 9 above which the orbit has lost the symmetry (the script's 1e-6).
FIG9_ASYMMETRY = 1e-6


def _asymmetric(prm, p, q, steps) -> bool:
    """The strobe point ``(p, q)`` and the mirror ``(p, -q)`` of its half-period image differ
    by more than :data:`FIG9_ASYMMETRY` (the orbit diagram's ``asymmetry``)."""
    half = reduced.trajectory(prm, p, q, 1, samples=2, steps=int(steps))
    return math.hypot(half.p[1] - p, half.q[1] + q) > FIG9_ASYMMETRY


def _diagram(prms, starts, *, cascade: bool):
    """Fig 9's continuation over :data:`FIG9_MU` for every point at once (the mu values in
    order, each from where the previous ended, from the start again after an escape, as
    :func:`sleigh_mj.chaos.charts.orbit_diagram`), a point dropped once its claim is decided.

    Returns ``onset`` (B,) (the midpoint before the first asymmetric value, NaN if none or
    the first), ``p2``, ``p4`` (B,): the first values after the onset with a period-2 and a
    period-4 cycle (NaN if none).  Cycles are :func:`chaos.classify`'s without exponents:
    its cycle test comes first, so codes 2 and 4 are those of the figure's diagram."""
    B = len(prms)
    diag = [[p.replace(mu=float(v)) for v in FIG9_MU] for p in prms]
    packed = [K.pack_batch(d) for d in diag]
    # the diagram's step: one for all its values (kernels.steps_for of the diagram)
    steps = np.array([K.steps_for(P) for P in packed], dtype=np.int64)
    p, q = starts[:, 0, 0].copy(), starts[:, 0, 1].copy()
    first = np.full(B, -1)
    cyc = {2: np.full(B, np.nan), 4: np.full(B, np.nan)}  # first period-2, period-4 values
    active = np.ones(B, bool)
    for i, v in enumerate(FIG9_MU):
        a = np.flatnonzero(active)
        col = np.stack([packed[b][:, i] for b in a], axis=1)
        pts, alive = _poincare(col, p[a], q[a], periods=FIG9_TRANSIENT + FIG9_KEEP, steps=steps[a])
        for j, b in enumerate(a):
            if not (alive[j] and np.isfinite(pts[:, :, j]).all()):
                p[b], q[b] = starts[b, 0]  # restart the continuation from the start
                continue
            p[b], q[b] = pts[-1, :, j]
            if first[b] < 0:
                if not _asymmetric(diag[b][i], p[b], q[b], steps[b]):
                    continue
                first[b] = i
                active[b] = cascade and i > 0
            code = chaos.classify(pts[-FIG9_KEEP:, :, j]).code
            if code in cyc and np.isnan(cyc[code][b]):
                cyc[code][b] = v
            active[b] &= not (np.isfinite(cyc[2][b]) and np.isfinite(cyc[4][b]))
        if not active.any():
            break
    lo, hi = FIG9_MU[np.maximum(first - 1, 0)], FIG9_MU[np.maximum(first, 0)]
    onset = np.where(first > 0, 0.5 * (lo + hi), np.nan)
    # values "after the onset" are those above the midpoint: from the first asymmetric one
    return onset, np.where(first > 0, cyc[2], np.nan), np.where(first > 0, cyc[4], np.nan)


def fig09_symmetry_loss(prms, starts):
    """Fig 9: the fixed point loses its symmetry at mu ~ 0.765.

    At each point (its nu1, I0, a, s, eps, nu3; its own mu is the diagram's axis and does
    not enter) the figure's orbit diagram over 100 values of mu in [0.74, 0.93], continued
    from ``starts[:, 0]`` with the quick figure's 300 + 64 periods a value, up to the first
    value whose last strobe point and the mirror ``(p, -q)`` of its half-period image differ
    by more than 1e-6 (asymmetric under eq 9).  The onset is the midpoint before that value
    (NaN if the first value is already asymmetric or none is); holds when it lies within
    0.005 of 0.765 (the script's criterion).  Value: the onset.
    """
    prms, st = _check(prms, starts)
    onset, _, _ = _diagram(prms, st, cascade=False)
    return np.abs(onset - FIG9_ONSET) < FIG9_ONSET_TOL, onset


def fig09_cascade(prms, starts):
    """Fig 9: period doubling after the symmetry loss (period 2, then period 4).

    The diagram of :func:`fig09_symmetry_loss` continued beyond the onset until both a
    period-2 and a period-4 value have appeared (or the range ends); holds when both exist
    after the onset and the first period-4 value lies above the first period-2 value (the
    script's criterion).  Value: the first period-2 value (NaN if none).
    """
    prms, st = _check(prms, starts)
    _, p2, p4 = _diagram(prms, st, cascade=True)
    return np.isfinite(p2) & np.isfinite(p4) & (p4 > p2), p2


# --- Fig 10: the panels' attractors -----------------------------------------------------

#: The paper's regular/chaotic panels and symmetric/asymmetric chaotic ones
#: (``fig10_attractors.PAPER_CHAOTIC``, ``PAPER_SYMMETRIC``).
FIG10_CHAOTIC = dict(a=False, b=False, c=False, d=True, e=True, f=False, g=True, h=True, i=True)
FIG10_SYMMETRIC = dict(d=False, e=True, g=True, h=False, i=True)
#: L1 above this is chaos (the script's 0.01).
FIG10_CHAOS = 0.01
#: The test's runs: each start 1000 periods of transient (the script's), 1000 averaged
#: (the quick ensemble's 200 + 2000 from the attractor point); sections of 600 periods
#: (the quick figure's POINTS).
FIG10_TRANSIENT, FIG10_PERIODS, FIG10_POINTS = 1000, 1000, 600


def _fig10_regime(prms, starts, chaotic: bool):
    prms, st = _check(prms, starts)
    ens = _ensembles(prms, st, transient=FIG10_TRANSIENT, periods=FIG10_PERIODS)
    L1 = ens["exponents"][0]
    return np.isfinite(L1) & ((L1 > FIG10_CHAOS) == chaotic), L1


def fig10_chaotic(prms, starts):
    """Fig 10 (d), (e), (g), (h), (i): the attractor is chaotic, L1 > 0.01 (the script's
    threshold).

    Each start runs 1000 periods of transient and 1000 averaged periods
    (:func:`chaos.lyapunov_batch`) and 256 strobe points more for its label; the attractor
    most starts reach (ties: the caption's start's) gives the mean exponents
    (:func:`chaos.lyapunov_ensemble`'s rule).  Holds when its L1 exceeds 0.01.  Value: L1.
    """
    return _fig10_regime(prms, starts, True)


def fig10_regular(prms, starts):
    """Fig 10 (a), (b), (c) and the window (f): the attractor is regular, L1 <= 0.01.

    As :func:`fig10_chaotic`; holds when the L1 of the attractor most starts reach is at
    most 0.01 (and finite: an escape is no regular attractor).  Value: L1.
    """
    return _fig10_regime(prms, starts, False)


def _energy_distance(X, Y) -> float:
    """``2E|X-Y| - E|X-X'| - E|Y-Y'|`` (as :func:`sleigh_mj.chaos.measures.energy_distance`)."""

    def mean_dist(U, V):
        return float(np.hypot(U[:, None, 0] - V[None, :, 0], U[:, None, 1] - V[None, :, 1]).mean())

    return 2 * mean_dist(X, Y) - mean_dist(X, X) - mean_dist(Y, Y)


def _fig10_symmetry(prms, starts, symmetric: bool):
    prms, st = _check(prms, starts)
    B, S = st.shape[:2]
    pl = [p for p in prms for _ in range(S)]
    packed = K.pack_batch(pl)
    steps = _steps(packed)
    end, alive0 = _poincare(
        packed, st[:, :, 0].ravel(), st[:, :, 1].ravel(), periods=FIG10_TRANSIENT, steps=steps
    )
    p0, q0 = end[-1, 0], end[-1, 1]
    ok = alive0 & np.isfinite(p0) & np.isfinite(q0)
    # the same orbits half a period on (tau = pi): one period of reduced.trajectory each,
    # then both sections over all orbits at once (the script samples one trajectory)
    ph, qh = np.zeros_like(p0), np.zeros_like(q0)
    for k in np.flatnonzero(ok):
        try:
            h = reduced.trajectory(pl[k], p0[k], q0[k], 1, samples=2, steps=int(steps[k]))
        except reduced.DivergenceError:
            ok[k] = False
            continue
        ph[k], qh[k] = h.p[1], h.q[1]
    p0, q0 = np.where(ok, p0, 0.0), np.where(ok, q0, 0.0)
    A, alive_a = _poincare(packed, p0, q0, periods=FIG10_POINTS, steps=steps)
    H, alive_h = _poincare(packed, ph, qh, periods=FIG10_POINTS - 1, tau0=math.pi, steps=steps)
    ok &= alive_a & alive_h & np.isfinite(A).all(axis=(0, 1)) & np.isfinite(H).all(axis=(0, 1))
    ratio = np.full(B * S, np.nan)
    n = (FIG10_POINTS + 1) // 2  # A has FIG10_POINTS + 1 points, H FIG10_POINTS
    for k in np.flatnonzero(ok):
        a, h = A[:, :, k], H[:, :, k] * np.array([1.0, -1.0])  # H mirrored (eq 9)
        scale = a.std(axis=0)
        d_sym = _energy_distance(a[:n] / scale, h[n:] / scale)
        d_floor = _energy_distance(a[:n] / scale, a[n:] / scale)
        ratio[k] = d_sym / (5 * d_floor + 1e-3)
    ratio = ratio.reshape(B, S)
    verdict = np.where(np.isfinite(ratio), ratio < 1.0, ~symmetric)  # an escape: not as claimed
    agree = (verdict == symmetric).sum(axis=1)
    holds = (2 * agree > S) | ((2 * agree == S) & (verdict[:, 0] == symmetric))
    return holds, np.nanmedian(np.where(np.isfinite(ratio), ratio, np.inf), axis=1)


def fig10_symmetric(prms, starts):
    """Fig 10 (e), (g), (i): the chaotic attractor is symmetric under eq 9.

    Each start runs 1000 periods of transient; then its tau = 0 section A (601 points) and
    its tau = pi section H (600 points, mirrored ``q -> -q``) over 600 periods, scaled by
    A's standard deviations.  The orbit is symmetric when the energy distance between A's
    first half and H's second half is below ``5 * floor + 1e-3``, ``floor`` the distance
    between A's two halves (the script's criterion).  Holds when most starts are
    symmetric (ties: the caption's start decides); an escaped start counts against.
    Value: the median over the starts of ``distance / (5 * floor + 1e-3)`` (below 1:
    symmetric).
    """
    return _fig10_symmetry(prms, starts, True)


def fig10_asymmetric(prms, starts):
    """Fig 10 (d), (h): the chaotic attractor is asymmetric under eq 9.

    As :func:`fig10_symmetric`; holds when most starts are asymmetric (ratio >= 1).
    Value: the median ratio.
    """
    return _fig10_symmetry(prms, starts, False)


# --- Fig 11: the frictionless chart's attractors ----------------------------------------

#: The paper's dimensions (``fig11_frictionless_chart.PAPER_KY``).
PAPER_KY = {"a": 1.54, "b": 1.84, "c": 1.17}
#: Each start: 2000 periods of transient (the script's 1000 to the attractor point and
#: 1000 more), the quick ensemble's 5000 averaged (a fat attractor's L2 needs them: over
#: 2000 periods one start's D_KY wanders by 0.2).
FIG11_TRANSIENT, FIG11_PERIODS = 2000, 5000


#: The confirming run of the Fig 11 dimensions (:attr:`Claim.confirm`): 4 times the periods.
FIG11_CONFIRM = 4


def _fig11_ky(prms, starts, paper: float, periods: int = FIG11_PERIODS):
    prms, st = _check(prms, starts)
    ens = _ensembles(prms, st, transient=FIG11_TRANSIENT, periods=periods)
    ky, err = ens["ky"], ens["ky_between"]
    err = np.where(np.isfinite(err), err, 0.0)
    return np.abs(ky - paper) < np.maximum(0.05, 2 * err), ky


def fig11a_ky(prms, starts):
    """Fig 11a: Kaplan-Yorke dimension 1.54 of the attractor reached from (5, 0).

    Each start runs 2000 periods of transient and 5000 averaged; the attractor most starts
    reach (ties: the caption's start's) gives the mean exponents and ``D_KY`` of that mean
    (:func:`chaos.lyapunov_ensemble`'s rule), with ``err`` the members' between-start
    error ``std(D_i)/sqrt(n)`` (0 for one member).  ``D_KY`` is a number only where that
    attractor is a converged chaos (every member's :func:`chaos.lyapunov_verdicts` verdict:
    a quasi-periodic curve's exponents both vanish, and their ratio is noise).  Holds when
    ``|D_KY - 1.54| < max(0.05, 2 * err)`` (the script's criterion).  Value: ``D_KY``
    (NaN where it is not a converged chaos: a cycle, a quasi-periodic curve, an undecided
    exponent, or every start escaped).
    """
    return _fig11_ky(prms, starts, PAPER_KY["a"])


def fig11b_ky(prms, starts):
    """Fig 11b: Kaplan-Yorke dimension 1.84 (as :func:`fig11a_ky`, against 1.84)."""
    return _fig11_ky(prms, starts, PAPER_KY["b"])


def fig11c_ky(prms, starts):
    """Fig 11c: Kaplan-Yorke dimension 1.17 (as :func:`fig11a_ky`, against 1.17)."""
    return _fig11_ky(prms, starts, PAPER_KY["c"])


def fig11a_ky_long(prms, starts):
    """:func:`fig11a_ky` over :data:`FIG11_CONFIRM` times the periods (its confirmation)."""
    return _fig11_ky(prms, starts, PAPER_KY["a"], FIG11_CONFIRM * FIG11_PERIODS)


def fig11b_ky_long(prms, starts):
    """:func:`fig11b_ky` over :data:`FIG11_CONFIRM` times the periods (its confirmation)."""
    return _fig11_ky(prms, starts, PAPER_KY["b"], FIG11_CONFIRM * FIG11_PERIODS)


def fig11c_ky_long(prms, starts):
    """:func:`fig11c_ky` over :data:`FIG11_CONFIRM` times the periods (its confirmation)."""
    return _fig11_ky(prms, starts, PAPER_KY["c"], FIG11_CONFIRM * FIG11_PERIODS)


#: The basin chart's starts (``fig11_frictionless_chart.BASIN_P0``, ``BASIN_Q0``) on
#: an 8 x 8 grid (the quick figure's 30 x 30), the quick 300 + 300 periods; the starts not
#: on the main attractor are run again with the quick figure's 5000-period
#: transient (with 2000, starts in transit at the caption point still look chaotic).
BASIN_P0, BASIN_Q0 = (-6.0, 6.0), (-2.0, 2.0)
BASIN_GRID, BASIN_TRANSIENT, BASIN_PERIODS, BASIN_CONTINUE = (8, 8), 300, 300, 5000


def fig11b_basins(prms, starts):
    """Fig 11b: a chaotic attractor is reached from some start of a grid.

    At each point an 8 x 8 basin chart over starts p0 in [-6, 6], q0 in [-2, 2]
    (:func:`sleigh_mj.chaos.charts.basins`' procedure: 300 + 300 periods, ``ATTRACTOR_TAIL``
    strobe points, :func:`chaos.identify_attractors` over the grid in point order on the
    tails rounded to float32 as the chart stores them); the starts not on the main
    attractor (not escaped) are run again from their grid start with a 5000-period
    transient and 300 periods, and classified.  Holds when the chart has a chaotic
    attractor and some continued start is still chaotic (the script's criterion; the
    caption's start is not used: ``starts`` is ignored).  Value: the share of the grid's
    starts still chaotic.
    """
    prms, _ = _check(prms, starts)
    B = len(prms)
    nx, ny = BASIN_GRID
    X, Y = np.meshgrid(np.linspace(*BASIN_P0, nx), np.linspace(*BASIN_Q0, ny))
    G = X.size
    packed = np.repeat(K.pack_batch(prms), G, axis=1)
    steps = _steps(packed)
    P0, Q0 = np.tile(X.ravel(), B), np.tile(Y.ravel(), B)
    r = _lyapunov(
        packed,
        P0,
        Q0,
        transient=BASIN_TRANSIENT,
        periods=BASIN_PERIODS,
        batches=5,
        tails=True,
        steps=steps,
    )
    codes = chaos.classify_batch(r["tails"], r["exponents"], r["escaped"], r["verdict"])
    escaped = codes == chaos.REGIMES["escape"]
    off = np.zeros(B * G, bool)
    any_chaotic = np.zeros(B, bool)
    for b in range(B):
        c = slice(b * G, (b + 1) * G)
        labels, atts = chaos.identify_attractors(
            r["tails"][:, :, c].astype(np.float32),
            r["exponents"][:, c],
            r["stderr"][:, c],
            escaped[c],
            codes=codes[c],
        )
        any_chaotic[b] = any(a["regime"] == "chaotic" for a in atts)
        off[c] = (labels != 0) & ~escaped[c]
    still = np.zeros(B)
    k = np.flatnonzero(off)
    if k.size:
        r2 = _lyapunov(
            packed[:, k],
            P0[k],
            Q0[k],
            transient=BASIN_CONTINUE,
            periods=BASIN_PERIODS,
            batches=5,
            tails=True,
            steps=steps[k],
        )
        codes2 = chaos.classify_batch(r2["tails"], r2["exponents"], r2["escaped"], r2["verdict"])
        np.add.at(still, k // G, codes2 == chaos.REGIMES["chaotic"])
    return any_chaotic & (still > 0), still / G


# --- Fig 12: friction on the (mu, s) chart ----------------------------------------------

#: The figure's chart (``fig12_friction_charts``): window, the fat- and thin-attractor
#: regions, the chaos threshold; the test's grid 12 x 12 (the quick 24 x 24), of which only
#: the points in the two regions are run, the quick 200 + 200 periods.
FIG12_MU, FIG12_S = (0.02, 0.98), (0.0, 1.0)
FAT = dict(mu=(0.02, 0.5), s=(0.0, 1.0))
THIN = dict(mu=(0.6, 0.98), s=(0.0, 0.4))
FIG12_CHAOS = 0.01
FIG12_GRID, FIG12_TRANSIENT, FIG12_PERIODS = (12, 12), 200, 200


def _in(box, M, S):
    return (M >= box["mu"][0]) & (M <= box["mu"][1]) & (S >= box["s"][0]) & (S <= box["s"][1])


def fig12_friction(prms, starts):
    """Fig 12: friction washes out the chaos of fat attractors but keeps the thin ones.

    At each point two coarse Lyapunov charts on the figure's (mu, s) window from
    ``starts[:, 0]``: without friction (nu1 = 0, the figure's panel a) and at the point's
    nu1 (the claimed friction; its mu and s are the charts' axes and do not enter), 200 +
    200 periods, on the points of a 12 x 12 grid inside the fat region (mu <= 0.5) and the
    thin region (mu >= 0.6, s <= 0.4).  The chaotic share (L1 > 0.01, escapes not chaotic)
    of each region: holds when the fat share with friction is below half the frictionless
    one, the thin share with friction above half the frictionless one, and the
    frictionless thin share above 0.2 (the script's criterion, its nu1 = 0.1 panel against
    nu1 = 0).  Value: fat share with friction / frictionless fat share.
    """
    prms, st = _check(prms, starts)
    B = len(prms)
    nx, ny = FIG12_GRID
    M, S = np.meshgrid(np.linspace(*FIG12_MU, nx), np.linspace(*FIG12_S, ny))
    M, S = M.ravel(), S.ravel()
    fat, thin = _in(FAT, M, S), _in(THIN, M, S)
    use = fat | thin
    m, s = M[use], S[use]
    G = m.size
    grid = [
        p.replace(mu=float(a), s=float(b), nu1=nu1)
        for p in prms
        for nu1 in (0.0, p.nu1)
        for a, b in zip(m, s)
    ]
    r = _lyapunov(
        K.pack_batch(grid),
        np.repeat(st[:, 0, 0], 2 * G),
        np.repeat(st[:, 0, 1], 2 * G),
        transient=FIG12_TRANSIENT,
        periods=FIG12_PERIODS,
        batches=5,
    )
    chaotic = (~r["escaped"] & (r["exponents"][0] > FIG12_CHAOS)).reshape(B, 2, G)
    f = chaotic[:, :, fat[use]].mean(axis=2)  # (B, 2): nu1 = 0, nu1
    t = chaotic[:, :, thin[use]].mean(axis=2)
    washed = f[:, 1] < 0.5 * f[:, 0]
    kept = (t[:, 1] > 0.5 * t[:, 0]) & (t[:, 0] > 0.2)
    return washed & kept, f[:, 1] / np.maximum(f[:, 0], 1e-9)


# --- Fig 13: the thin attractor with friction -------------------------------------------

#: Each start: the script's 1000 periods of transient, 2000 averaged (the quick 20000).
FIG13_TRANSIENT, FIG13_PERIODS = 1000, 2000


def fig13_ky(prms, starts):
    """Fig 13: the Kaplan-Yorke dimension hardly changes with friction.

    At each point the Kaplan-Yorke dimension at nu1 = 0, nu1/2 and nu1 (the point's nu1 is
    the figure's largest friction; the levels keep the panels' ratios 0 : 0.05 : 0.1), each
    from an ensemble of the starts (1000 periods of transient, 2000 averaged; the attractor
    most starts reach, ties the caption's start's, as :func:`fig11a_ky`).  Holds when the
    spread (largest minus smallest) is below 0.1 and every dimension exceeds 1 (the
    script's criterion).  Value: the spread (NaN where a level is not a converged chaos:
    its dimension is then no number, :func:`fig11a_ky`).
    """
    prms, st = _check(prms, starts)
    levels = [p.replace(nu1=f * p.nu1) for p in prms for f in (0.0, 0.5, 1.0)]
    ens = _ensembles(
        levels, np.repeat(st, 3, axis=0), transient=FIG13_TRANSIENT, periods=FIG13_PERIODS
    )
    ky = ens["ky"].reshape(len(prms), 3)
    spread = ky.max(axis=1) - ky.min(axis=1)
    return (spread < 0.1) & (ky.min(axis=1) > 1), spread


# --- the claims ---------------------------------------------------------------------------

# Ticks: the paper's figures are missing, so each axis gets the round values a plot of its
# range would label: steps of 0.05 on Fig 8's mu (0.7-0.99) and Fig 9's (0.74-0.93: 0.75 to
# 0.9), 0.1 on nu1 (0.1-0.6), quarters on Fig 11's mu (0.02-0.98) and s (0-1, where the
# panels sit), and the panels' own friction levels on Fig 12/13's nu1.
_TICKS_FIG8 = {"mu": (0.7, 0.75, 0.8, 0.85, 0.9, 0.95), "nu1": (0.1, 0.2, 0.3, 0.4, 0.5, 0.6)}
_TICKS_FIG9_MU = (0.75, 0.8, 0.85, 0.9)
_TICKS_FIG11 = {"mu": (0.25, 0.5, 0.75), "s": (0.0, 0.25, 0.5, 0.75, 1.0)}
_TICKS_NU1 = {"nu1": (0.0, 0.05, 0.1)}

_FIG10_REGIME_TEXT = (
    "Lyapunov exponents of the panels: chaos in (d), (e), (g), (h), (i); "
    "regular (a), (b), (c) and the window (f)"
)
_FIG10_SYMMETRY_TEXT = (
    "symmetry of the chaotic attractors under eq 9: (d), (h) asymmetric; (e), (g), (i) symmetric"
)
_FIG10_MU = {k: preset(f"fig10{k}").mu for k in FIG10_CHAOTIC}


def _fig10_panels(k: str) -> dict:
    return {f"fig10{j}": {"mu": mu} for j, mu in _FIG10_MU.items() if j != k}


def _fig11_panels(k: str) -> dict:
    here = preset(f"fig11{k}")
    out = {}
    for j in "abc":
        if j != k:
            other = preset(f"fig11{j}")
            out[f"fig11{j}"] = {
                n: getattr(other, n) for n in ("mu", "s") if getattr(other, n) != getattr(here, n)
            }
    return out


def _claims() -> list[dict]:
    # cost: seconds a point, measured over 64 points of the claim's neighbourhood on one core
    # of a loaded machine, the attractor claims with 4 starts a point (scrutiny's STARTS;
    # their cost grows with the starts)
    fig8 = preset("fig8").as_dict()
    fig9 = preset("fig9").as_dict()
    out = [
        dict(
            name="fig08-regimes",
            figure="fig08",
            text="chaos and periodic regimes share the (mu, nu1) plane; L1 > 0 where the "
            "regime chart shows chaos",
            point=fig8,
            test=fig08_regimes,
            differs=True,
            start=(0.5, 0.0),
            # the figure's plane; the test charts it itself (the point's mu, nu1 do not enter)
            axes=(("mu", *FIG8_MU), ("nu1", *FIG8_NU1)),
            ticks=_TICKS_FIG8,
            cost=0.2,  # a 12 x 12 inner chart: 13 s per 64 points
        ),
        dict(
            name="fig09-symmetry-loss",
            figure="fig09",
            text="symmetry-loss bifurcation of the fixed point",
            point=fig9,
            test=fig09_symmetry_loss,
            differs=True,
            start=(0.5, 0.0),
            # Fig 9 is the nu1 = 0.35 line of Fig 8's plane: the test spans mu itself, so the
            # search runs along nu1 (the level the diagram is drawn at)
            axes=(("nu1", *FIG8_NU1),),
            ticks={"nu1": _TICKS_FIG8["nu1"]},
            cost=0.01,
        ),
        dict(
            name="fig09-cascade",
            figure="fig09",
            text="period-doubling cascade after the symmetry loss, then chaos",
            point=fig9,
            test=fig09_cascade,
            differs=False,
            start=(0.5, 0.0),
            axes=(("nu1", *FIG8_NU1),),
            ticks={"nu1": _TICKS_FIG8["nu1"]},
            cost=0.03,
        ),
    ]
    for k, chaotic in FIG10_CHAOTIC.items():
        out.append(
            dict(
                name=f"fig10{k}-regime",
                figure="fig10",
                text=_FIG10_REGIME_TEXT,
                point=preset(f"fig10{k}").as_dict(),
                test=fig10_chaotic if chaotic else fig10_regular,
                differs=True,
                start=(0.5, 0.0),
                chaos=True,
                axes=(("mu", 0.74, 0.93),),
                ticks={"mu": _TICKS_FIG9_MU},
                panels=_fig10_panels(k),
                cost=0.02,
            )
        )
    for k, symmetric in FIG10_SYMMETRIC.items():
        out.append(
            dict(
                name=f"fig10{k}-symmetry",
                figure="fig10",
                text=_FIG10_SYMMETRY_TEXT,
                point=preset(f"fig10{k}").as_dict(),
                test=fig10_symmetric if symmetric else fig10_asymmetric,
                differs=True,
                start=(0.5, 0.0),
                chaos=True,
                axes=(("mu", 0.74, 0.93),),
                ticks={"mu": _TICKS_FIG9_MU},
                panels={n: v for n, v in _fig10_panels(k).items() if n[-1] in FIG10_SYMMETRIC},
                cost=0.035,
            )
        )
    for k, test, long in (
        ("a", fig11a_ky, fig11a_ky_long),
        ("b", fig11b_ky, fig11b_ky_long),
        ("c", fig11c_ky, fig11c_ky_long),
    ):
        out.append(
            dict(
                name=f"fig11{k}-ky",
                figure="fig11",
                text=f"Kaplan-Yorke dimension, Fig 11{k}",
                point=preset(f"fig11{k}").as_dict(),
                test=test,
                confirm=long,
                # the script's differs is ky > 0: "differs" where a chaotic attractor has
                # another dimension; at 11b, where (5, 0) reaches a fixed point, not reproduced
                differs=k != "b",
                fixed=("nu1", "nu3"),
                start=(5.0, 0.0),
                chaos=True,
                axes=(("mu", 0.02, 0.98), ("s", 0.0, 1.0)),
                ticks=_TICKS_FIG11,
                panels=_fig11_panels(k),
                cost=0.07,
            )
        )
        if k == "b":
            out.append(
                dict(
                    name="fig11b-basins",
                    figure="fig11",
                    text="attractors reached from a grid of starts, Fig 11b (basin chart)",
                    point=preset("fig11b").as_dict(),
                    test=fig11b_basins,
                    differs=False,
                    fixed=("nu1", "nu3"),
                    start=None,
                    axes=(("mu", 0.02, 0.98), ("s", 0.0, 1.0)),
                    ticks=_TICKS_FIG11,
                    panels=_fig11_panels("b"),
                    cost=0.44,  # an 8 x 8 inner basin chart: 28 s per 64 points
                )
            )
    out += [
        dict(
            name="fig12-friction",
            figure="fig12",
            text="friction washes out the chaos of fat attractors but keeps the thin ones",
            point=preset("fig12c").as_dict(),
            test=fig12_friction,
            differs=True,
            fixed=("nu3",),
            start=(5.0, 0.0),
            # the claimed friction level (the frictionless reference stays nu1 = 0); the test
            # charts the (mu, s) plane itself (the point's mu, s do not enter)
            axes=(("nu1", 0.0, 0.1),),
            ticks=_TICKS_NU1,
            panels={"fig12b": {"nu1": 0.05}},
            cost=0.22,  # two inner charts of 70 points: 14 s per 64 points
        ),
        dict(
            name="fig13-ky",
            figure="fig13",
            text="the Kaplan-Yorke dimension hardly changes with friction",
            point=preset("fig13c").as_dict(),
            test=fig13_ky,
            differs=True,
            fixed=("nu3",),
            start=(0.5, 0.0),
            chaos=True,
            # the largest friction level (the levels are 0, nu1/2, nu1)
            axes=(("nu1", 0.0, 0.1),),
            ticks=_TICKS_NU1,
            panels={"fig13b": {"nu1": 0.05}},
            cost=0.11,  # three ensembles a point
        ),
    ]
    return out


#: The claims of Figs 8-13, in report order: the keyword arguments of
#: :class:`sleigh_mj.claims.Claim` each.
CLAIMS: list[dict] = _claims()
