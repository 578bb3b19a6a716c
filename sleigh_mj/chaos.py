"""Chaos analysis of the stroboscopic map (eq 11): Lyapunov spectrum, Kaplan-Yorke
dimension, monodromy (eqs 24-25), attractor classification.

The tangent dynamics use the exact Jacobian of eq 12 (:mod:`sleigh_mj.kernels.eq12`),
integrated by one kernel (``kernels.tangent_pz``) with the same fixed-step 8th-order
scheme and step as the map itself, so the state and the 2 x 2 tangent matrix advance
together.  For the Lyapunov spectrum the tangent matrix is re-orthonormalised
(Gram-Schmidt QR) every 4 Runge-Kutta steps (16 times a period at the default 64: a
frictionless period can contract by ``exp(-40)``, and
:func:`sleigh_mj.kernels.steps_for` keeps a step's contraction near ``exp(-0.5)``);
for the monodromy matrix the same kernel runs one period without QR.  The exponents
are per period of the map (multiply by ``1/(2*pi)`` for per unit ``tau``).  The
divergence of the flow is integrated alongside: by Liouville's formula its integral
over a period is ``log|det|`` of the monodromy, and its average along an orbit is the
sum of the exponents.

Charts and orbit diagrams over parameters live in :mod:`sleigh_mj.charts`.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from . import kernels as K
from . import limits
from .params import SleighParams

__all__ = ["monodromy", "monodromy_batch", "eq24_params", "multipliers", "lyapunov",
           "lyapunov_batch", "LyapunovResult", "kaplan_yorke", "classify", "Regime",
           "REGIMES", "UNSTABLE_TOL", "CLASSIFY_TAIL", "MAX_PERIOD"]


#: Points of the running estimate kept by :func:`lyapunov` (log-spaced periods): the
#: history is thinned while it runs, so memory does not grow with ``periods``.
HISTORY_POINTS = 200

#: Tolerance of "unstable" (a multiplier's modulus above ``1 + UNSTABLE_TOL``); the
#: one-period integration error is about 1e-11.
UNSTABLE_TOL = 1e-9


def eq24_params(prms: np.ndarray) -> np.ndarray:
    """Packed parameters for the homogeneous linear system of eq 24: ``D = 0`` and the
    forcing ``mu*s*eps*cos(tau)`` removed (``s = 0``), with ``J`` kept.

    Parameters
    ----------
    prms : ndarray, shape (9,) or (9, B)

    Returns
    -------
    ndarray, the shape of ``prms`` (a copy)
    """
    out = np.array(prms, dtype=np.float64)
    out[K.D] = 0.0
    out[K.S] = 0.0
    return out


def monodromy_batch(prms, p0=0.0, q0=0.0, *, tau0: float = 0.0,
                    steps: int | None = None) -> dict:
    """Monodromy matrices of a batch of orbits over one period, with their multipliers.

    Parameters
    ----------
    prms : array_like, shape (9, B), or sequence of SleighParams
        Packed parameters (use :func:`eq24_params` for eq 24).
    p0, q0 : float or array_like, shape (B,)
        Points at ``tau0`` where the map is linearised.
    steps : int, optional
        Runge-Kutta steps per period; default :func:`sleigh_mj.kernels.steps_for`.

    Returns
    -------
    dict
        ``matrix`` (B, 2, 2) acting on ``(p, z)`` (``(p, q)`` at ``tau0 = 0``),
        ``log_det`` (B,), ``multipliers`` (B, 2) complex by decreasing modulus,
        ``finite`` (B,) bool: False where the period overflowed (no multipliers then,
        NaN).
    """
    b = K.prepare(prms, p0, q0, tau0=tau0, steps=steps)
    B = b.size
    T = np.zeros((4, B))
    T[0] = T[3] = 1.0
    logs = np.zeros((3, B))
    K.tangent_pz(b.p, b.z, T, b.alive, 1, b.tS, b.tC, b.tI, b.prms, logs, np.empty((0, 3, B)),
                 False)
    M = T.T.reshape(B, 2, 2).transpose(0, 2, 1)
    finite = b.alive & np.isfinite(T).all(axis=0) & np.isfinite(logs[2])
    ev = np.full((B, 2), np.nan, dtype=complex)
    for i in np.flatnonzero(finite):
        ev[i] = multipliers(M[i], float(logs[2, i]))
    return {"matrix": M, "log_det": np.where(finite, logs[2], np.nan), "multipliers": ev,
            "finite": finite}


def monodromy(params: SleighParams, p: float = 0.0, q: float = 0.0, *, tau0: float = 0.0,
              steps: int | None = None, eq24: bool = False) -> dict:
    """Monodromy matrix of the map's linearisation over one period.

    For ``D = 0`` (eq 23) the system is linear and this is the matrix of eq 25;
    with ``eq24=True`` the homogeneous system of eq 24 is used whatever ``D`` and
    ``s`` (``J`` as given), which is the matrix of Fig 4.  Otherwise it is the
    Jacobian of the map at ``(p, q)``.  The
    matrix acts on ``(p, z)``, which equals ``(p, q)`` at ``tau = 2*pi*n``.  The
    system is forced (periodic in ``tau``), so both multipliers are genuine: none
    is a "flow direction" to discard.  ``steps`` defaults to
    :func:`sleigh_mj.kernels.steps_for`.

    Returns
    -------
    dict
        ``matrix`` (ndarray, shape (2, 2)), ``multipliers`` (ndarray, shape (2,),
        complex, sorted by decreasing modulus), ``unstable`` (a modulus above
        ``1 + UNSTABLE_TOL``: a multiplier that is 1 in theory, as at ``nu1 = 0``, must not
        count through rounding),
        ``log_det`` (the integrated divergence, Liouville's ``log|det|``).

    Raises
    ------
    DivergenceError
        If the orbit escapes or overflows within the period.
    """
    prm = K.pack(params)
    if eq24:
        prm, p, q = eq24_params(prm), 0.0, 0.0
    steps = K.resolve_steps(steps, prm)
    r = monodromy_batch(prm[:, None], float(p), float(q), tau0=tau0, steps=steps)
    if not r["finite"][0]:  # no matrix to report: an identity or NaN would be nonsense
        from .reduced import DivergenceError

        raise DivergenceError(f"the orbit escapes (|p| or |z| > {K.P_ESCAPE:g}) or overflows "
                              "within the period: no monodromy matrix")
    ev = r["multipliers"][0]
    return {"matrix": r["matrix"][0], "multipliers": ev,
            "unstable": bool(np.abs(ev).max() > 1.0 + UNSTABLE_TOL),
            "log_det": float(r["log_det"][0])}


def multipliers(M: np.ndarray, log_det: float) -> np.ndarray:
    """Eigenvalues of a 2 x 2 monodromy matrix, by decreasing modulus.

    The determinant is taken from Liouville's formula, ``exp(log_det)`` (exact for a
    flow, and positive), not from the entries: under strong contraction
    ``M11*M22 - M12*M21`` is all cancellation (at ``nu1 = nu3 = 30``, entries near
    1e-63 and a true determinant of ``exp(-1180)``), and so is an eigen-solver's
    small multiplier.  The small root is ``det/large`` (no cancellation).

    Parameters
    ----------
    M : ndarray, shape (2, 2)
    log_det : float
        The integrated divergence over the period.

    Returns
    -------
    ndarray, shape (2,), complex
    """
    tr = float(M[0, 0] + M[1, 1])
    det = math.exp(log_det)
    disc = tr * tr - 4.0 * det
    if disc >= 0.0:
        big = 0.5 * (tr + math.copysign(math.sqrt(disc), tr))
        small = det / big if big != 0.0 else 0.0
        return np.array([big, small], dtype=complex)
    im = 0.5 * math.sqrt(-disc)
    return np.array([complex(0.5 * tr, im), complex(0.5 * tr, -im)])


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


def lyapunov_batch(prms, p0, q0, *, transient: int = 1000, periods: int = 1000,
                   batches: int = 10, steps: int | None = None, tau0: float = 0.0,
                   history: bool = False) -> dict:
    """Lyapunov spectra of a batch of orbits (the engine of charts and diagrams).

    The transient runs on the map alone except for its last ``min(transient, 50)``
    periods, during which the tangent matrices (started at the identity) align with
    the orbit's Lyapunov vectors before averaging starts.

    Parameters
    ----------
    prms : array_like, shape (9, B), or sequence of SleighParams
        Packed parameters (:func:`sleigh_mj.kernels.pack_batch`), one column per orbit.
    p0, q0 : float or array_like, shape (B,)
        Starts ``(p, q)`` at ``tau0``.
    transient : int
        Periods discarded first, ``>= 0``.
    periods : int
        Periods averaged, ``>= 1``; rounded up to a multiple of ``batches``.
    batches : int
        Batches for the batch-means standard error, ``>= 2``.
    steps : int, optional
        Runge-Kutta steps per period, the same for the whole batch; default
        :func:`sleigh_mj.kernels.steps_for` of the batch.

    Returns
    -------
    dict of ndarray
        ``exponents`` (2, B), ``stderr`` (2, B), ``divergence`` (B,), ``p, q``
        (B,) at the end, ``alive`` (B,), ``periods`` (int) and, with ``history``,
        ``hist`` (k, 3, B) running sums of the logs after ``hist_at`` (k,) periods, at most
        :data:`HISTORY_POINTS` log-spaced periods (the run is streamed: it holds no
        per-period history).  Escaped orbits have NaN exponents.

    Raises
    ------
    ValueError
        For bad counts or shapes, or a run beyond :data:`sleigh_mj.limits.MAX_RK_STEPS`.
    """
    transient = K.check_count(transient, 0, "transient")
    nb_ = K.check_count(batches, 2, "batches")
    per_batch = -(-K.check_count(periods, 1, "periods") // nb_)
    periods = per_batch * nb_
    b = K.prepare(prms, p0, q0, tau0=tau0, steps=steps)
    B, prms, p, z, alive = b.size, b.prms, b.p, b.z, b.alive
    limits.check_run(transient + periods, b.steps, B, flags="--transient/--periods")
    tS, tC, tI = b.tS, b.tC, b.tI
    warm = min(int(transient), 50)
    for m in limits.segments(transient - warm, B):  # segments: signals are handled
        K.map_pz(p, z, alive, m, tS, tC, tI, prms, np.empty((0, 2, B)))
    T = np.zeros((4, B))
    T[0] = T[3] = 1.0
    logs = np.zeros((3, B))
    K.tangent_pz(p, z, T, alive, warm, tS, tC, tI, prms, logs, np.empty((0, 3, B)))
    logs[:] = 0.0
    # run from mark to mark (batch ends and history points): each period is complete in
    # itself (Gram-Schmidt at its end), so the numbers are those of one call
    ends = set(range(per_batch, periods + 1, per_batch))
    picks = set(np.unique(np.geomspace(1, periods, min(periods, HISTORY_POINTS))
                          .astype(np.int64)).tolist()) if history else set()
    none = np.empty((0, 3, B))
    done, end_logs, hist, hist_at = 0, [], [], []
    for m in sorted(ends | picks):
        for seg in limits.segments(m - done, B):
            K.tangent_pz(p, z, T, alive, seg, tS, tC, tI, prms, logs, none)
        done = m
        if m in ends:
            end_logs.append(logs[:2].copy())
        if m in picks:
            hist.append(logs.copy())
            hist_at.append(m)
    ends = np.array(end_logs)
    means = np.diff(np.concatenate([np.zeros((1, 2, B)), ends]), axis=0) / per_batch
    exps = logs[:2] / periods
    se = means.std(axis=0, ddof=1) / math.sqrt(nb_)
    exps[:, ~alive] = np.nan
    se[:, ~alive] = np.nan
    out = {"exponents": exps, "stderr": se, "divergence": np.where(alive, logs[2] / periods,
                                                                   np.nan),
           "p": p, "q": b.q(), "alive": alive, "periods": periods}
    if history:
        out["hist"] = np.array(hist).reshape(len(hist), 3, B)
        out["hist_at"] = np.array(hist_at, dtype=np.int64)
    return out


def lyapunov(params: SleighParams, p0: float = 0.0, q0: float = 0.0, *, transient: int = 1000,
             periods: int = 1000, batches: int = 10, steps: int | None = None,
             tau0: float = 0.0) -> LyapunovResult:
    """Lyapunov spectrum of the map from the variational equations (exact Jacobian of eq 12).

    Parameters
    ----------
    params : SleighParams
    p0, q0 : float
        Start of the orbit at ``tau0``.
    transient : int
        Periods discarded first.
    periods : int
        Periods averaged; rounded up to a multiple of ``batches``.
    batches : int
        Batches for the batch-means standard error (at least 2).
    steps : int, optional
        Runge-Kutta steps per period; default :func:`sleigh_mj.kernels.steps_for`.

    Returns
    -------
    LyapunovResult
    """
    transient = K.check_count(transient, 0, "transient")
    periods = K.check_count(periods, 1, "periods")
    r = lyapunov_batch(K.pack(params)[:, None], float(p0), float(q0), transient=transient,
                       periods=periods, batches=batches, steps=steps, tau0=tau0, history=True)
    n = r["periods"]
    p, q = float(r["p"][0]), float(r["q"][0])
    if not r["alive"][0]:
        nan2 = np.full(2, np.nan)
        return LyapunovResult(nan2, nan2, np.empty((0, 2)), np.empty(0, int), math.nan,
                              np.array([p, q]), True, n)
    k = r["hist_at"]
    running = r["hist"][:, :2, 0] / k[:, None]
    return LyapunovResult(exponents=r["exponents"][:, 0], stderr=r["stderr"][:, 0],
                          history=running, periods_at=k,
                          divergence=float(r["divergence"][0]), final_state=np.array([p, q]),
                          escaped=False, periods=n)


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


#: Longest cycle :func:`classify` looks for by default.
MAX_PERIOD = 16
#: Strobe points :func:`classify` needs to find every cycle up to :data:`MAX_PERIOD`.
CLASSIFY_TAIL = 2 * MAX_PERIOD + 2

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


def classify(orbit: np.ndarray, exponents=None, *, max_period: int = MAX_PERIOD,
             escaped: bool = False) -> Regime:
    """Classify an orbit of the map (after its transient).

    Parameters
    ----------
    orbit : ndarray, shape (n, 2)
        Successive points ``(p, q)`` on the attractor; cycles up to
        ``min(max_period, (n - 1)//2)`` are looked for.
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
    max_period = max(1, min(max_period, (len(orbit) - 1) // 2))
    tail = orbit[-(2 * max_period + 2):]
    scale = 1.0 + np.abs(orbit).max()
    for k in range(1, max_period + 1):
        if np.abs(tail[k:] - tail[:-k]).max() <= CYCLE_TOL * scale:
            return Regime("fixed point" if k == 1 else f"period-{k}", k, k)
    if exponents is not None and abs(float(np.max(exponents))) < ZERO_EXPONENT_TOL:
        return Regime("quasiperiodic", 0, REGIMES["quasiperiodic"])
    return Regime("chaotic", 0, REGIMES["chaotic"])
