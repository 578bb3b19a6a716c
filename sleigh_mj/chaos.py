"""Chaos analysis of the stroboscopic map (eq 11): Lyapunov spectrum, Kaplan-Yorke
dimension, monodromy (eqs 24-25), attractor classification.

The tangent dynamics use the exact Jacobian of eq 12 (see ``reduced._rhs``),
integrated with the same fixed-step 8th-order scheme and step as the map
itself, so the state and the 2 x 2 tangent matrix advance together.  The
tangent matrix is re-orthonormalised (Gram-Schmidt QR) after every period, and
the exponents are per period of the map (multiply by ``1/(2*pi)`` for per unit
``tau``).  The divergence of the flow is integrated alongside: by Liouville's
formula its integral over a period is ``log|det|`` of the monodromy, and its
average along an orbit is the sum of the exponents.

Charts and orbit diagrams over parameters live in :mod:`sleigh_mj.charts`.
"""

from __future__ import annotations

import dataclasses
import math

import numba as nb
import numpy as np

from . import reduced
from .params import SleighParams
from .reduced import _A, _B, _D, _EPS, _MU, _NST, _NU1, _NU3, _S, P_ESCAPE, _tables, pack

__all__ = ["monodromy", "lyapunov", "LyapunovResult", "kaplan_yorke", "classify", "Regime",
           "REGIMES"]


@nb.njit(cache=True)
def _tangent_periods(p, z, n, tS, tC, tI, prm, T, logs, hist, every):
    """Advance ``(p, z)`` and the tangent matrix ``T`` (2 x 2, columns = vectors) ``n`` periods.

    The columns of ``T`` are orthonormalised (Gram-Schmidt) 16 times per period (so
    also at every period's end); per period, the logarithms of the stretching factors
    are added to ``logs[0:2]`` and the integral of the divergence to ``logs[2]``.  Every ``every`` periods the running sums go to ``hist``
    (if it has rows).  Returns ``(p, z, periods_done)``.
    """
    D, nu1, nu3 = prm[_D], prm[_NU1], prm[_NU3]
    me = prm[_MU] * prm[_EPS]
    mse = me * prm[_S]
    steps = tS.shape[0]
    h = 2.0 * math.pi / steps
    K = np.empty((_NST, 7))
    Ah = _A * h
    Bh = _B * h
    a11, a21, a12, a22 = T[0, 0], T[1, 0], T[0, 1], T[1, 1]
    nh = 0
    sub = max(1, steps // 16)
    for it in range(n):
        div = 0.0
        l1 = 0.0
        l2 = 0.0
        for k in range(steps):
            for i in range(_NST):
                pp = p
                zz = z
                b11 = a11
                b21 = a21
                b12 = a12
                b22 = a22
                for j in range(i):
                    c = Ah[i, j]
                    pp += c * K[j, 0]
                    zz += c * K[j, 1]
                    b11 += c * K[j, 2]
                    b21 += c * K[j, 3]
                    b12 += c * K[j, 4]
                    b22 += c * K[j, 5]
                S = tS[k, i]
                C = tC[k, i]
                I = tI[k, i]
                w = (zz - mse * C) * I
                u = pp + w * me * S
                K[i, 0] = (D * w + me * C) * w - nu1 * u
                K[i, 1] = -(D * pp + nu3) * w - nu1 * u * me * S
                j11 = -nu1
                j12 = (2.0 * D * w + me * C - nu1 * me * S) * I
                j21 = -D * w - nu1 * me * S
                j22 = -(D * pp + nu3 + nu1 * me * me * S * S) * I
                K[i, 2] = j11 * b11 + j12 * b21
                K[i, 3] = j21 * b11 + j22 * b21
                K[i, 4] = j11 * b12 + j12 * b22
                K[i, 5] = j21 * b12 + j22 * b22
                K[i, 6] = j11 + j22
            for i in range(_NST):
                c = Bh[i]
                p += c * K[i, 0]
                z += c * K[i, 1]
                a11 += c * K[i, 2]
                a21 += c * K[i, 3]
                a12 += c * K[i, 4]
                a22 += c * K[i, 5]
                div += c * K[i, 6]
            if (k + 1) % sub == 0:
                # Gram-Schmidt on the columns, several times a period: one period can
                # contract by exp(-40) (frictionless Fig 11), below double precision.
                r11 = math.sqrt(a11 * a11 + a21 * a21)
                if not (r11 > 0.0 and r11 < math.inf):
                    T[0, 0], T[1, 0], T[0, 1], T[1, 1] = a11, a21, a12, a22
                    return p, z, it
                a11 /= r11
                a21 /= r11
                r12 = a11 * a12 + a21 * a22
                a12 -= r12 * a11
                a22 -= r12 * a21
                r22 = math.sqrt(a12 * a12 + a22 * a22)
                if not (r22 > 0.0 and r22 < math.inf):
                    T[0, 0], T[1, 0], T[0, 1], T[1, 1] = a11, a21, a12, a22
                    return p, z, it
                a12 /= r22
                a22 /= r22
                l1 += math.log(r11)
                l2 += math.log(r22)
        if not (abs(p) < P_ESCAPE and abs(z) < P_ESCAPE) or not (div == div):
            T[0, 0], T[1, 0], T[0, 1], T[1, 1] = a11, a21, a12, a22
            return p, z, it
        logs[0] += l1
        logs[1] += l2
        logs[2] += div
        if hist.shape[0] > 0 and (it + 1) % every == 0 and nh < hist.shape[0]:
            hist[nh, 0] = logs[0]
            hist[nh, 1] = logs[1]
            hist[nh, 2] = logs[2]
            nh += 1
    T[0, 0], T[1, 0], T[0, 1], T[1, 1] = a11, a21, a12, a22
    return p, z, n


@nb.njit(cache=True)
def _monodromy_kernel(p, z, tau0, steps, prm):
    tS, tC, tI = _tables(tau0, steps, prm)
    D, nu1, nu3 = prm[_D], prm[_NU1], prm[_NU3]
    # one period without re-orthonormalisation: integrate T from the identity
    me = prm[_MU] * prm[_EPS]
    mse = me * prm[_S]
    h = 2.0 * math.pi / steps
    K = np.empty((_NST, 7))
    y = np.array([p, z, 1.0, 0.0, 0.0, 1.0, 0.0])
    yt = np.empty(7)
    for k in range(steps):
        for i in range(_NST):
            for c in range(7):
                acc = y[c]
                for j in range(i):
                    acc += h * _A[i, j] * K[j, c]
                yt[c] = acc
            S = tS[k, i]
            C = tC[k, i]
            I = tI[k, i]
            w = (yt[1] - mse * C) * I
            u = yt[0] + w * me * S
            K[i, 0] = (D * w + me * C) * w - nu1 * u
            K[i, 1] = -(D * yt[0] + nu3) * w - nu1 * u * me * S
            j11 = -nu1
            j12 = (2.0 * D * w + me * C - nu1 * me * S) * I
            j21 = -D * w - nu1 * me * S
            j22 = -(D * yt[0] + nu3 + nu1 * me * me * S * S) * I
            K[i, 2] = j11 * yt[2] + j12 * yt[3]
            K[i, 3] = j21 * yt[2] + j22 * yt[3]
            K[i, 4] = j11 * yt[4] + j12 * yt[5]
            K[i, 5] = j21 * yt[4] + j22 * yt[5]
            K[i, 6] = j11 + j22
        for c in range(7):
            acc = 0.0
            for i in range(_NST):
                acc += _B[i] * K[i, c]
            y[c] += h * acc
    return y


def monodromy(params: SleighParams, p: float = 0.0, q: float = 0.0, *, tau0: float = 0.0,
              steps: int = reduced.DEFAULT_STEPS) -> dict:
    """Monodromy matrix of the map's linearisation over one period.

    For ``D = 0`` (eq 23) the system is linear and this is the matrix of eq 25,
    computed from the homogeneous eq 24; it does not depend on ``(p, q)`` when
    also ``s = 0``.  Otherwise it is the Jacobian of the map at ``(p, q)``.  The
    matrix acts on ``(p, z)``, which equals ``(p, q)`` at ``tau = 2*pi*n``.  The
    system is forced (periodic in ``tau``), so both multipliers are genuine: none
    is a "flow direction" to discard.

    Returns
    -------
    dict
        ``matrix`` (ndarray, shape (2, 2)), ``multipliers`` (ndarray, shape (2,),
        complex, sorted by decreasing modulus), ``unstable`` (any modulus > 1),
        ``log_det`` (the integrated divergence, Liouville's ``log|det|``).
    """
    prm = pack(params)
    z = float(reduced.pq_to_z(tau0, p, q, params))
    y = _monodromy_kernel(float(p), z, float(tau0), int(steps), prm)
    M = np.array([[y[2], y[4]], [y[3], y[5]]])
    ev = np.linalg.eigvals(M)
    ev = ev[np.argsort(-np.abs(ev))]
    return {"matrix": M, "multipliers": ev, "unstable": bool(np.abs(ev).max() > 1.0),
            "log_det": float(y[6])}


@dataclasses.dataclass
class LyapunovResult:
    """Lyapunov spectrum of the stroboscopic map.

    Attributes
    ----------
    exponents : ndarray, shape (2,)
        ``L1 >= L2``, per period of the map.
    stderr : ndarray, shape (2,)
        Standard errors from batch means (``batches`` batches).
    history : ndarray, shape (k, 2)
        Running estimates after ``periods_at[i]`` averaged periods.
    periods_at : ndarray, shape (k,)
    divergence : float
        Average integrated divergence per period (equals ``L1 + L2``).
    final_state : ndarray, shape (2,)
        ``[p, q]`` at the end.
    escaped : bool
        True if the orbit left every bounded region (exponents then NaN).
    periods : int
    """

    exponents: np.ndarray
    stderr: np.ndarray
    history: np.ndarray
    periods_at: np.ndarray
    divergence: float
    final_state: np.ndarray
    escaped: bool
    periods: int

    @property
    def kaplan_yorke(self) -> float:
        return kaplan_yorke(self.exponents)


def lyapunov(params: SleighParams, p0: float = 0.0, q0: float = 0.0, *, transient: int = 1000,
             periods: int = 1000, batches: int = 10, steps: int = reduced.DEFAULT_STEPS,
             tau0: float = 0.0) -> LyapunovResult:
    """Lyapunov spectrum of the map from the variational equations, with QR every period.

    Parameters
    ----------
    params : SleighParams
    p0, q0 : float
        Start of the orbit.
    transient : int
        Periods discarded first (the tangent vectors are aligned during them).
    periods : int
        Periods averaged; must be a multiple of ``batches`` (rounded up).
    batches : int
        Batches for the batch-means standard error.

    Returns
    -------
    LyapunovResult
    """
    transient, periods, batches = int(transient), int(periods), int(batches)
    if transient < 0:
        raise ValueError(f"--transient must be >= 0, got {transient}")
    if periods <= 0:
        raise ValueError(f"--periods must be > 0, got {periods}")
    if batches < 2:
        batches = 2
    per_batch = -(-periods // batches)
    periods = per_batch * batches
    prm = pack(params)
    tS, tC, tI = _tables(float(tau0), int(steps), prm)
    z = float(reduced.pq_to_z(tau0, p0, q0, params))
    p = float(p0)
    T = np.eye(2)
    logs = np.zeros(3)
    nohist = np.empty((0, 3))
    p, z, done = _tangent_periods(p, z, transient, tS, tC, tI, prm, T, logs, nohist, 1)
    nan2 = np.full(2, np.nan)
    if done < transient:
        return LyapunovResult(nan2, nan2, np.empty((0, 2)), np.empty(0, int), math.nan,
                              np.array([p, math.nan]), True, 0)
    logs[:] = 0.0
    hist = np.empty((periods, 3))
    p, z, done = _tangent_periods(p, z, periods, tS, tC, tI, prm, T, logs, hist, 1)
    if done < periods:
        return LyapunovResult(nan2, nan2, np.empty((0, 2)), np.empty(0, int), math.nan,
                              np.array([p, math.nan]), True, done)
    k = np.arange(1, periods + 1)
    running = hist[:, :2] / k[:, None]
    ends = hist[per_batch - 1::per_batch, :2]
    batch = np.diff(np.vstack([np.zeros(2), ends]), axis=0) / per_batch
    exps = logs[:2] / periods
    se = batch.std(axis=0, ddof=1) / math.sqrt(batches)
    pick = np.unique(np.geomspace(1, periods, min(periods, 200)).astype(int)) - 1
    q = float(reduced.z_to_pq(tau0, p, z, params))
    return LyapunovResult(exponents=exps, stderr=se, history=running[pick],
                          periods_at=pick + 1, divergence=float(logs[2] / periods),
                          final_state=np.array([p, q]), escaped=False, periods=periods)


def kaplan_yorke(exponents) -> float:
    """Kaplan-Yorke dimension of a 2-D map from its exponents ``(L1, L2)``, ``L1 >= L2``.

    ``D_KY = 1 + L1/|L2|`` for ``L1 >= 0 > L2`` (a chaotic attractor, or 1 for an
    invariant curve with ``L1 = 0``); ``0`` when ``L1 < 0`` (a stable fixed point
    or cycle); ``2`` when both are ``>= 0`` (no contraction: area-filling or
    growing); NaN for NaN exponents (escape).
    """
    L1, L2 = sorted((float(exponents[0]), float(exponents[1])), reverse=True)
    if math.isnan(L1) or math.isnan(L2):
        return math.nan
    if L1 < 0:
        return 0.0
    if L2 >= 0:
        return 2.0
    return 1.0 + L1 / abs(L2)


#: Regime codes used in charts (``regime`` arrays hold these integers).
REGIMES = {"escape": -1, "chaotic": 0, "quasiperiodic": 17}
# Codes 1..16: period-k cycle (1 = fixed point).  REGIMES maps the rest.


@dataclasses.dataclass
class Regime:
    """Classification of an attractor of the map.

    Attributes
    ----------
    kind : str
        ``"fixed point"``, ``"period-k"``, ``"quasiperiodic"``, ``"chaotic"`` or ``"escape"``.
    period : int
        The cycle's period (1 for a fixed point), 0 otherwise.
    code : int
        ``period`` for cycles, else :data:`REGIMES` of ``kind``.
    """

    kind: str
    period: int
    code: int


#: Tolerances of :func:`classify`, relative to the orbit's size.
CYCLE_TOL = 1e-6
ZERO_EXPONENT_TOL = 2e-3


def classify(orbit: np.ndarray, exponents=None, *, max_period: int = 16,
             escaped: bool = False) -> Regime:
    """Classify an orbit of the map (after its transient).

    Parameters
    ----------
    orbit : ndarray, shape (n, 2)
        Successive points ``(p, q)`` on the attractor, ``n > 2*max_period``.
    exponents : array_like, shape (2,), optional
        Lyapunov exponents, used to tell quasi-periodic (``|L1| <
        ZERO_EXPONENT_TOL``) from chaotic (``L1 >= ZERO_EXPONENT_TOL``).
    max_period : int
        Longest cycle looked for.
    escaped : bool
        The orbit escaped (unbounded growth).

    Returns
    -------
    Regime
        A period-``k`` cycle when every point returns within ``CYCLE_TOL``
        (relative to ``1 + max|orbit|``) after ``k`` iterations, the smallest
        such ``k``; otherwise quasi-periodic or chaotic by ``L1``; without
        exponents, non-periodic orbits are called chaotic.
    """
    if escaped or not np.isfinite(orbit).all():
        return Regime("escape", 0, REGIMES["escape"])
    tail = orbit[-(2 * max_period + 2):]
    scale = 1.0 + np.abs(orbit).max()
    for k in range(1, max_period + 1):
        if np.abs(tail[k:] - tail[:-k]).max() <= CYCLE_TOL * scale:
            return Regime("fixed point" if k == 1 else f"period-{k}", k, k)
    if exponents is not None and abs(float(np.max(exponents))) < ZERO_EXPONENT_TOL:
        return Regime("quasiperiodic", 0, REGIMES["quasiperiodic"])
    return Regime("chaotic", 0, REGIMES["chaotic"])
