"""Chaos analysis of the stroboscopic map (eq 11): Lyapunov spectrum, Kaplan-Yorke
dimension, monodromy (eqs 24-25), attractor classification.

The tangent dynamics use the exact Jacobian of eq 12 (:mod:`sleigh_mj.reduced.kernels.eq12`),
integrated by one kernel (``kernels.tangent_pz``) with the same fixed-step 8th-order
scheme and step as the map itself, so the state and the 2 x 2 tangent matrix advance
together.  For the Lyapunov spectrum the tangent matrix is re-orthonormalised
(Gram-Schmidt QR) every 4 Runge-Kutta steps (16 times a period at the default 64: a
frictionless period can contract by ``exp(-40)``, and
:func:`sleigh_mj.reduced.kernels.steps_for` keeps a step's contraction near ``exp(-0.5)``);
for the monodromy matrix the same kernel runs one period without QR.  The exponents
are per period of the map (multiply by ``1/(2*pi)`` for per unit ``tau``).  The
divergence of the flow is integrated alongside: by Liouville's formula its integral
over a period is ``log|det|`` of the monodromy, and its average along an orbit is the
sum of the exponents.

Ensembles of starts and the attractors they reach are in :mod:`sleigh_mj.chaos.attractors`.

Charts and orbit diagrams over parameters live in :mod:`sleigh_mj.chaos.charts`.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..errors import ArgumentError
from ..params import SleighParams
from ..reduced import kernels as K
from ..reduced import model as reduced
from ..runtime import limits

__all__ = [
    "monodromy",
    "monodromy_batch",
    "eq24_params",
    "multipliers",
    "lyapunov",
    "lyapunov_batch",
    "lyapunov_verdicts",
    "LyapunovResult",
    "VERDICT_REASONS",
    "VERDICT_Z",
    "SMALL_EXPONENT",
    "ZERO_RESOLUTION",
    "CONFIRM_FACTOR",
    "kaplan_yorke",
    "classify",
    "Regime",
    "REGIMES",
    "UNSTABLE_TOL",
    "ZERO_EXPONENT_TOL",
    "HISTORY_POINTS",
    "CLASSIFY_TAIL",
    "MAX_PERIOD",
    "REGIME_NAMES",
    "regime_names_json",
]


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
    if out.ndim not in (1, 2) or out.shape[0] != K.NPRM:
        raise ArgumentError(
            "prms",
            f"{{arg}} must be packed parameters of shape ({K.NPRM},) or ({K.NPRM}, B) "
            f"(kernels.pack), got shape {out.shape}",
        )
    out[K.D] = 0.0
    out[K.S] = 0.0
    return out


def monodromy_batch(prms, p0=0.0, q0=0.0, *, tau0: float = 0.0, steps: int | None = None) -> dict:
    """Monodromy matrices of a batch of orbits over one period, with their multipliers.

    Parameters
    ----------
    prms : array_like, shape (9, B), or sequence of SleighParams
        Packed parameters (use :func:`eq24_params` for eq 24).
    p0, q0 : float or array_like, shape (B,)
        Points at ``tau0`` where the map is linearised.
    tau0 : float
        The phase of the drive at the start (the map strobes at ``tau0 + 2*pi*n``).
    steps : int, optional
        Runge-Kutta steps per period; default :func:`sleigh_mj.reduced.kernels.steps_for`.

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
    K.tangent_pz(
        b.p, b.z, T, b.alive, 1, b.tS, b.tC, b.tI, b.prms, logs, np.empty((0, 3, B)), False
    )
    M = T.T.reshape(B, 2, 2).transpose(0, 2, 1)
    finite = b.alive & np.isfinite(T).all(axis=0) & np.isfinite(logs[2])
    ev = np.full((B, 2), np.nan, dtype=complex)
    for i in np.flatnonzero(finite):
        ev[i] = multipliers(M[i], float(logs[2, i]))
    return {
        "matrix": M,
        "log_det": np.where(finite, logs[2], np.nan),
        "multipliers": ev,
        "finite": finite,
    }


def monodromy(
    params: SleighParams,
    p: float = 0.0,
    q: float = 0.0,
    *,
    tau0: float = 0.0,
    steps: int | None = None,
    eq24: bool = False,
) -> dict:
    """Monodromy matrix of the map's linearisation over one period.

    For ``D = 0`` (eq 23) the system is linear and this is the matrix of eq 25;
    with ``eq24=True`` the homogeneous system of eq 24 is used whatever ``D`` and
    ``s`` (``J`` as given), which is the matrix of Fig 4.  Otherwise it is the
    Jacobian of the map at ``(p, q)``.  The
    matrix acts on ``(p, z)``, which equals ``(p, q)`` at ``tau = 2*pi*n``.  The
    system is forced (periodic in ``tau``), so both multipliers are genuine: none
    is a "flow direction" to discard.  ``steps`` defaults to
    :func:`sleigh_mj.reduced.kernels.steps_for`.

    Parameters
    ----------
    params : SleighParams
    p, q : float
        The point at ``tau0`` where the map is linearised (ignored with ``eq24``).
    tau0 : float, keyword-only
        The phase of the drive at the start (the map strobes at ``tau0 + 2*pi*n``).
    steps : int, optional, keyword-only
        Runge-Kutta steps a period.
    eq24 : bool, keyword-only
        The homogeneous system of eq 24 (Fig 4's matrix) instead of the map's Jacobian.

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
        If the orbit escapes or overflows within the period: a non-finite matrix is
        never called stable or unstable.
    """
    prm = K.pack(params)
    if eq24:
        prm, p, q = eq24_params(prm), 0.0, 0.0
    steps = K.resolve_steps(steps, prm)
    r = monodromy_batch(prm[:, None], float(p), float(q), tau0=tau0, steps=steps)
    if not r["finite"][0]:  # no matrix to report: an identity or NaN would be nonsense
        raise reduced.DivergenceError(
            f"the orbit escapes (|p| or |z| > {K.P_ESCAPE:g}) or overflows "
            "within the period: no monodromy matrix"
        )
    ev = r["multipliers"][0]
    return {
        "matrix": r["matrix"][0],
        "multipliers": ev,
        "unstable": bool(np.abs(ev).max() > 1.0 + UNSTABLE_TOL),
        "log_det": float(r["log_det"][0]),
    }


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

    Parameters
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
    regime : str
        The convergence rule's verdict (:func:`lyapunov_verdicts`): ``"chaotic"``,
        ``"quasiperiodic"``, ``"periodic"`` (contracting), ``"undecided"`` or
        ``"escape"``.
    converged : bool
    reason : str
        :data:`VERDICT_REASONS`' text.
    L1, L1_stderr : float
        The estimate the verdict rests on, and its error.
    checked_periods : int
        Periods the verdict read (``periods`` or ``4 * periods``).
    half_step : bool
        The verdict was checked at half the step.
    verdict_exponents : ndarray, shape (2,)
        The exponents of the run the verdict read.
    kind : str
        The orbit's regime with its cycle resolved (:func:`classify` of
        :data:`CLASSIFY_TAIL` points from ``final_state``): ``"fixed point"``,
        ``"period-k"``, else ``regime``'s name (``""`` where not classified).
    transient : int
        Periods discarded first.
    p0, q0 : float
        The start.
    steps : int
        Runge-Kutta steps a period (0 where not recorded).
    params : dict
        :meth:`SleighParams.as_dict` (empty where not recorded).
    """

    exponents: np.ndarray
    stderr: np.ndarray
    history: np.ndarray
    periods_at: np.ndarray
    divergence: float
    final_state: np.ndarray
    escaped: bool
    periods: int
    regime: str = "undecided"
    converged: bool = False
    reason: str = ""
    L1: float = math.nan
    L1_stderr: float = math.nan
    checked_periods: int = 0
    half_step: bool = False
    verdict_exponents: np.ndarray = dataclasses.field(default_factory=lambda: np.full(2, np.nan))
    kind: str = ""
    transient: int = 0
    p0: float = math.nan
    q0: float = math.nan
    steps: int = 0
    params: dict = dataclasses.field(default_factory=dict)

    @property
    def settled(self) -> bool:
        """The verdict is converged, or the orbit's cycle is resolved (:attr:`kind` a
        fixed point or ``period-k``): a resolved cycle is converged whatever ``L1``'s run
        said."""
        return self.converged or self.kind == "fixed point" or self.kind.startswith("period-")

    def to_dict(self) -> dict:
        """The JSON's keys and values (``lyapunov --json``).

        Returns
        -------
        dict
            ``exponents``, ``stderr``, ``kaplan_yorke``, ``kaplan_yorke_reason``,
            ``regime`` (:attr:`kind`, the cycle resolved), ``converged``
            (:attr:`settled`), ``verdict_reason`` (``"converged"`` or :attr:`reason`),
            ``L1``, ``L1_stderr``, ``checked_periods``, ``half_step``, ``final_state``,
            ``divergence``, ``transient``, ``periods``, ``history`` (``[periods, L1, L2]``
            rows), ``p0``, ``q0``, ``steps`` and ``params``.
        """
        return {
            "exponents": self.exponents,
            "stderr": self.stderr,
            "kaplan_yorke": self.kaplan_yorke,
            "kaplan_yorke_reason": self.kaplan_yorke_reason,
            "regime": self.kind or self.regime,
            "converged": self.settled,
            "verdict_reason": "converged" if self.settled else self.reason,
            "L1": self.L1,
            "L1_stderr": self.L1_stderr,
            "checked_periods": self.checked_periods,
            "half_step": self.half_step,
            "final_state": self.final_state,
            "divergence": self.divergence,
            "transient": self.transient,
            "periods": self.periods,
            "history": [
                [int(n), float(a), float(b)] for n, (a, b) in zip(self.periods_at, self.history)
            ],
            "p0": self.p0,
            "q0": self.q0,
            "steps": self.steps,
            "params": dict(self.params),
        }

    @property
    def kaplan_yorke(self) -> float | None:
        """``D_KY`` of :attr:`verdict_exponents` where the verdict is a converged chaos
        (:func:`lyapunov_verdicts`), else None (:attr:`kaplan_yorke_reason` says why)."""
        if self.regime == "chaotic" and self.converged:
            return kaplan_yorke(self.verdict_exponents)
        return None

    @property
    def kaplan_yorke_reason(self) -> str:
        """Why :attr:`kaplan_yorke` is None ("" where it is a number)."""
        if self.regime == "chaotic" and self.converged:
            return ""
        if self.regime in ("chaotic", "undecided"):
            return f"L1 is not a converged positive number: {self.reason}"
        return f"no chaos: the orbit is {self.regime}"


#: Errors by which the convergence rule's exponent must clear zero (one-sided, 3 sigma).
VERDICT_Z = 3.0
#: Blocks of a run the rule reads: the first quarter against the rest.
CHECK_BLOCKS = 16
#: A positive ``L1`` below this is near zero: the rule checks it over a run
#: :data:`CONFIRM_FACTOR` times as long and at half the step.
SMALL_EXPONENT = 0.05
#: ``L1`` within :data:`VERDICT_Z` errors of zero, with that bound below this, is zero: the
#: orbit is quasi-periodic (an invariant curve; "an exponent above 0.01 is chaos" is the
#: resolution every verdict here is stated to).
ZERO_RESOLUTION = 0.01
#: The rule's longer run: ``CONFIRM_FACTOR * T`` periods in all (``3 T`` more).
CONFIRM_FACTOR = 4
#: Why an exponent was or was not decided (``reason`` codes of :func:`lyapunov_batch` and
#: :func:`lyapunov_verdicts`).
VERDICT_REASONS = {
    0: "converged",
    1: "pending: L1 near zero or unsettled, to be checked over 4T and at half the step",
    2: "L1 still changing: its estimates over the first T and over T..4T differ by more "
    "than 3 errors",
    3: "L1 not resolved from zero: within 3 errors of zero, but the errors exceed the 0.01 "
    "resolution (run longer)",
    4: "escaped",
    5: "too short: fewer than 8 periods",
}


def _blocks_verdict(blk: np.ndarray, at: np.ndarray, alive: np.ndarray) -> dict:
    """The convergence rule on one run's blocks (stage 1 of :func:`lyapunov_verdicts`).

    ``blk`` (n, B): the largest exponent's running log sums after ``at`` (n,) periods.
    The run's first quarter gives ``L1_early``; the rest gives ``L1_late``, the intercept
    of ``L1(T) = a + b/T`` through ``T/4`` and ``T`` (a quasi-periodic orbit's log sums
    stay bounded, so there ``L1(T)`` falls like ``1/T`` and the intercept is zero).  Its
    error is the blocks' batch means, inflated by the largest ratio of the errors of
    merged blocks (pairs, triples) to the single blocks' (the orbit's long correlations).
    """
    B = blk.shape[1]
    n = len(at)
    out = {
        "L1": np.full(B, np.nan),
        "L1_stderr": np.full(B, np.nan),
        "L1_early": np.full(B, np.nan),
        "L1_late": np.full(B, np.nan),
        "verdict": np.full(B, REGIMES["escape"], np.int16),
        "reason": np.full(B, 4, np.int16),
        "converged": np.zeros(B, bool),
    }
    if n < 8:
        out["verdict"][alive] = REGIMES["undecided"]
        out["reason"][alive] = 5
        return out
    S = np.vstack([np.zeros((1, B)), blk])
    t = np.concatenate([[0.0], at])
    means = np.diff(S, axis=0) / np.diff(t)[:, None]
    q = n // 4
    late = means[q:]
    nl = len(late)
    with np.errstate(invalid="ignore", over="ignore"):
        a = (S[-1] - S[q]) / (t[-1] - t[q])
        e = S[q] / t[q]
        sd = late.std(axis=0, ddof=1)
        se1 = sd / math.sqrt(nl)
        f = np.ones(B)
        for k in (2, 3):
            m = nl // k
            if m >= 2:
                merged = late[: m * k].reshape(m, k, B).mean(axis=1)
                sek = merged.std(axis=0, ddof=1) / math.sqrt(m)
                f = np.fmax(f, np.where(se1 > 0, sek / np.where(se1 > 0, se1, 1.0), 1.0))
        se_a = f * se1
        se_e = f * sd / math.sqrt(q)
        z = VERDICT_Z
        stable = np.abs(e - a) <= z * np.hypot(se_e, se_a)
        chaotic = alive & (a > z * se_a) & (a >= SMALL_EXPONENT) & stable
        contracting = alive & (a < -z * se_a)
        zero = alive & (np.abs(a) <= z * se_a) & (z * se_a <= ZERO_RESOLUTION)
    pending = alive & ~(chaotic | contracting | zero)
    out.update(L1=np.where(alive, a, np.nan), L1_stderr=np.where(alive, se_a, np.nan))
    out["L1_early"] = np.where(alive, e, np.nan)
    out["L1_late"] = out["L1"].copy()
    out["verdict"][chaotic] = REGIMES["chaotic"]
    out["verdict"][contracting] = REGIMES["periodic"]
    out["verdict"][zero] = REGIMES["quasiperiodic"]
    out["verdict"][pending] = REGIMES["undecided"]
    out["reason"][alive] = 0
    out["reason"][pending] = 1
    out["converged"] = chaotic | contracting | zero
    out["L1_whole"] = np.where(alive, S[-1] / t[-1], np.nan)
    out["L1_whole_stderr"] = np.where(alive, f * sd / math.sqrt(n), np.nan)
    return out


def lyapunov_batch(
    prms,
    p0,
    q0,
    *,
    transient: int = 1000,
    periods: int = 1000,
    batches: int = 10,
    steps: int | None = None,
    tau0: float = 0.0,
    history: bool = False,
) -> dict:
    """Lyapunov spectra of a batch of orbits (the engine of charts and diagrams).

    The transient runs on the map alone except for its last ``min(transient, 50)``
    periods, during which the tangent matrices (started at the identity) align with
    the orbit's Lyapunov vectors before averaging starts.

    Parameters
    ----------
    prms : array_like, shape (9, B), or sequence of SleighParams
        Packed parameters (:func:`sleigh_mj.reduced.kernels.pack_batch`), one column per orbit.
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
        :func:`sleigh_mj.reduced.kernels.steps_for` of the batch.
    tau0 : float
        The phase of the drive at the start (the map strobes at ``tau0 + 2*pi*n``).
    history : bool
        Keep the running sums at up to :data:`HISTORY_POINTS` log-spaced periods.

    Returns
    -------
    dict of ndarray
        ``exponents`` (2, B) in descending order (``L1 >= L2``), ``stderr`` (2, B)
        (in the same order), ``batch_exponents`` (batches, 2, B) (each batch's, in the
        same order: the means ``stderr`` is the error of), ``divergence`` (B,), ``p, q`` (B,) at the end, ``alive``
        (B,), ``tangent_failed`` (B,), ``periods`` (int) and, with ``history``,
        ``hist`` (k, 3, B) running sums of the logs (in the kernel's Gram-Schmidt order)
        after ``hist_at`` (k,) periods, at most :data:`HISTORY_POINTS` log-spaced periods
        (the run is streamed: it holds no per-period history).  Escaped orbits have NaN
        exponents; an orbit whose tangent dynamics overflowed (non-finite sums, e.g. at a
        vanishing ``J``) counts as escaped too (``alive`` False, ``tangent_failed``
        True): a non-finite result is never a regime.

    Raises
    ------
    ArgumentError
        For bad counts or shapes, or a run beyond :data:`sleigh_mj.runtime.limits.MAX_RK_STEPS`
        (a ``ValueError`` naming the argument).
    """
    transient = K.check_count(transient, 0, "transient")
    nb_ = K.check_count(batches, 2, "batches")
    per_batch = -(-K.check_count(periods, 1, "periods") // nb_)
    periods = per_batch * nb_
    b = K.prepare(prms, p0, q0, tau0=tau0, steps=steps)
    B, prms, p, z, alive = b.size, b.prms, b.p, b.z, b.alive
    limits.check_run(transient + periods, b.steps, B, names=("transient", "periods"))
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
    # the convergence rule's blocks (:func:`_blocks_verdict`): marks only, so the numbers
    # do not change with them
    nblk = min(CHECK_BLOCKS, periods)
    blk_at = sorted({(i * periods) // nblk for i in range(1, nblk + 1)})
    picks = (
        set(
            np.unique(
                np.geomspace(1, periods, min(periods, HISTORY_POINTS)).astype(np.int64)
            ).tolist()
        )
        if history
        else set()
    )
    none = np.empty((0, 3, B))
    done, end_logs, hist, hist_at, blk_logs = 0, [], [], [], []
    blk_set = set(blk_at)
    for m in sorted(ends | picks | blk_set):
        for seg in limits.segments(m - done, B):
            K.tangent_pz(p, z, T, alive, seg, tS, tC, tI, prms, logs, none)
        done = m
        if m in ends:
            end_logs.append(logs[:2].copy())
        if m in blk_set:
            blk_logs.append(logs[:2].copy())
        if m in picks:
            hist.append(logs.copy())
            hist_at.append(m)
    ends = np.array(end_logs)
    means = np.diff(np.concatenate([np.zeros((1, 2, B)), ends]), axis=0) / per_batch
    exps = logs[:2] / periods
    se = means.std(axis=0, ddof=1) / math.sqrt(nb_)
    # a tangent that overflowed (non-finite sums) is no regime: the orbit counts as escaped
    failed = alive & ~(np.isfinite(logs).all(axis=0) & np.isfinite(se).all(axis=0))
    alive &= ~failed
    # descending order, L1 >= L2 (over short runs the first Gram-Schmidt column need not
    # carry the larger exponent yet); each stderr follows its exponent
    order = np.argsort(-np.where(np.isfinite(exps), exps, 0.0), axis=0, kind="stable")
    exps = np.take_along_axis(exps, order, axis=0)
    se = np.take_along_axis(se, order, axis=0)
    means = np.take_along_axis(means, order[None], axis=1)
    exps[:, ~alive] = np.nan
    se[:, ~alive] = np.nan
    means[:, :, ~alive] = np.nan
    # the first exponent's running sums at the blocks' ends, in the order of ``exps``
    blk = np.take_along_axis(np.array(blk_logs), order[None, :1, :], axis=1)[:, 0, :]
    chk = _blocks_verdict(blk, np.array(blk_at, dtype=np.float64), alive)
    out = {
        "exponents": exps,
        "stderr": se,
        "batch_exponents": means,
        "divergence": np.where(alive, logs[2] / periods, np.nan),
        "p": p,
        "q": b.q(),
        "alive": alive,
        "tangent_failed": failed,
        "periods": periods,
        "steps": int(b.steps),
        **chk,
    }
    if history:
        out["hist"] = np.array(hist).reshape(len(hist), 3, B)
        out["hist_at"] = np.array(hist_at, dtype=np.int64)
    return out


def lyapunov_verdicts(
    prms,
    p0,
    q0,
    *,
    transient: int = 1000,
    periods: int = 1000,
    batches: int = 10,
    steps: int | None = None,
    tau0: float = 0.0,
    history: bool = False,
) -> dict:
    """Lyapunov spectra of a batch of orbits with the convergence rule's verdict on each.

    A finite-time exponent is a claim about an infinite-time limit, so an orbit is called
    chaotic only where its largest exponent is a converged positive number:

    1. **One run** (:func:`lyapunov_batch`, ``T = periods``): ``L1_early`` over the first
       quarter and ``L1_late`` over the rest (the intercept of ``L1(T) = a + b/T``:
       a quasi-periodic orbit's log sums stay bounded, so its ``L1(T)`` falls like
       ``1/T`` and the intercept is zero), with batch-means errors inflated by the
       merged blocks' (long correlations).  *Chaotic*: ``L1_late`` above
       :data:`VERDICT_Z` errors and :data:`SMALL_EXPONENT`, and the two estimates within
       3 combined errors.  *Contracting* (``"periodic"`` when no cycle is resolved):
       below minus 3 errors.  *Quasi-periodic*: within 3 errors of zero, with 3 errors
       below :data:`ZERO_RESOLUTION`.
    2. **The rest** (near zero, unsettled or unresolved) continue for ``3 T`` periods
       more (from where the run ended, 50 periods of tangent alignment first); where
       that estimate is positive and below :data:`SMALL_EXPONENT` the same ``3 T``
       also run at half the step (twice ``steps``), whose value is kept with the
       difference added to its error in quadrature.  The verdict is then chaotic when
       the estimate clears 3 errors and agrees with the first run's ``L1`` within 3
       combined errors (stable under a run 4 times as long), contracting or
       quasi-periodic as above, and otherwise *undecided*, with the reason
       (:data:`VERDICT_REASONS`).

    Parameters
    ----------
    prms, p0, q0, transient, periods, batches, steps, tau0, history
        As :func:`lyapunov_batch` (``periods`` is ``T``).

    Returns
    -------
    dict
        :func:`lyapunov_batch`'s entries (its ``exponents`` and ``stderr`` are those of the
        ``T`` periods asked), and per orbit (B,): ``verdict`` (a :data:`REGIMES` code:
        chaotic, quasiperiodic, periodic (contracting), undecided or escape),
        ``converged`` (bool), ``reason`` (a :data:`VERDICT_REASONS` code), ``L1`` and
        ``L1_stderr`` (the estimate the verdict rests on and its error), ``L1_early``,
        ``L1_late``, ``checked_periods`` (periods the verdict read: ``T`` or ``4 T``) and
        ``half_step`` (bool: checked at half the step), ``verdict_exponents`` (2, B)
        (those of the run the verdict read: the ``3 T`` continuation where there was one,
        at half the step where it ran), and ``kaplan_yorke`` (B,): the dimension of
        ``verdict_exponents`` where the verdict is a converged chaos, NaN elsewhere.
    """
    r = lyapunov_batch(
        prms,
        p0,
        q0,
        transient=transient,
        periods=periods,
        batches=batches,
        steps=steps,
        tau0=tau0,
        history=history,
    )
    B = r["alive"].size
    T = int(r["periods"])
    r["checked_periods"] = np.where(r["alive"], T, 0).astype(np.int64)
    r["half_step"] = np.zeros(B, bool)
    r["verdict_exponents"] = r["exponents"].copy()
    pend = np.flatnonzero(r["verdict"] == REGIMES["undecided"])
    pend = pend[r["reason"][pend] == 1]
    if pend.size:
        _confirm(r, prms, pend, T, tau0)
    ky = np.full(B, np.nan)
    for b in np.flatnonzero((r["verdict"] == REGIMES["chaotic"]) & r["converged"]):
        ky[b] = kaplan_yorke(r["verdict_exponents"][:, b])
    r["kaplan_yorke"] = ky
    return r


def _confirm(r: dict, prms, cols: np.ndarray, T: int, tau0: float) -> None:
    """Stage 2 of :func:`lyapunov_verdicts`, in place on ``r`` for columns ``cols``."""
    packed = K.check_prms(prms)[:, cols]
    steps = int(r["steps"])
    more = (CONFIRM_FACTOR - 1) * T
    p, q = r["p"][cols], r["q"][cols]
    c = lyapunov_batch(packed, p, q, transient=50, periods=more, steps=steps, tau0=tau0)
    val, err = c["L1_whole"].copy(), c["L1_whole_stderr"].copy()
    exps = c["exponents"].copy()
    alive = c["alive"].copy()
    small = alive & (val > VERDICT_Z * err) & (val < SMALL_EXPONENT)
    if small.any():
        k = np.flatnonzero(small)
        h = lyapunov_batch(
            packed[:, k], p[k], q[k], transient=50, periods=more, steps=2 * steps, tau0=tau0
        )
        ok = h["alive"]
        d = np.abs(h["L1_whole"] - val[k])
        val[k] = np.where(ok, h["L1_whole"], val[k])
        exps[:, k] = np.where(ok, h["exponents"], exps[:, k])
        err[k] = np.where(ok, np.hypot(h["L1_whole_stderr"], d), err[k])
        alive[k] &= ok
        r["half_step"][cols[k]] = ok
    z = VERDICT_Z
    first, first_se = r["L1_whole"][cols], r["L1_whole_stderr"][cols]
    with np.errstate(invalid="ignore"):
        stable = np.abs(first - val) <= z * np.hypot(first_se, err)
        pos = alive & (val > z * err)
        chaotic = pos & stable
        changing = pos & ~stable
        contracting = alive & (val < -z * err)
        zero = alive & ~pos & ~contracting & (z * err <= ZERO_RESOLUTION)
    unresolved = alive & ~(pos | contracting | zero)
    v = np.full(cols.size, REGIMES["escape"], np.int16)
    why = np.full(cols.size, 4, np.int16)
    v[chaotic], why[chaotic] = REGIMES["chaotic"], 0
    v[contracting], why[contracting] = REGIMES["periodic"], 0
    v[zero], why[zero] = REGIMES["quasiperiodic"], 0
    v[changing], why[changing] = REGIMES["undecided"], 2
    v[unresolved], why[unresolved] = REGIMES["undecided"], 3
    r["verdict"][cols] = v
    r["reason"][cols] = why
    r["converged"][cols] = chaotic | contracting | zero
    r["L1"][cols] = np.where(alive, val, np.nan)
    r["L1_stderr"][cols] = np.where(alive, err, np.nan)
    r["L1_late"][cols] = np.where(alive, val, np.nan)
    r["checked_periods"][cols] = np.where(alive, CONFIRM_FACTOR * T, T)
    r["verdict_exponents"][:, cols] = np.where(alive, exps, np.nan)


def lyapunov(
    params: SleighParams,
    p0: float = 0.0,
    q0: float = 0.0,
    *,
    transient: int = 1000,
    periods: int = 1000,
    batches: int = 10,
    steps: int | None = None,
    tau0: float = 0.0,
) -> LyapunovResult:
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
        Runge-Kutta steps per period; default :func:`sleigh_mj.reduced.kernels.steps_for`.
    tau0 : float
        The phase of the drive at the start (the map strobes at ``tau0 + 2*pi*n``).

    Returns
    -------
    LyapunovResult
        Exponents in descending order, with the convergence rule's verdict
        (:func:`lyapunov_verdicts`: ``regime``, ``converged``, ``reason``; ``kaplan_yorke``
        is None unless the verdict is a converged chaos).

    Raises
    ------
    reduced.DivergenceError
        When the tangent dynamics overflow while the orbit stays bounded (NaN exponents
        are an error, not a regime).
    """
    transient = K.check_count(transient, 0, "transient")
    periods = K.check_count(periods, 1, "periods")
    p0, q0 = K.check_finite(p0, "p0"), K.check_finite(q0, "q0")
    r = lyapunov_verdicts(
        K.pack(params)[:, None],
        p0,
        q0,
        transient=transient,
        periods=periods,
        batches=batches,
        steps=steps,
        tau0=tau0,
        history=True,
    )
    n = r["periods"]
    p, q = float(r["p"][0]), float(r["q"][0])
    if r["tangent_failed"][0]:
        raise reduced.DivergenceError(
            f"the tangent dynamics overflowed (non-finite exponents) while the orbit stayed "
            f"bounded at (p, q) = ({p:g}, {q:g}): no exponents (parameters too stiff?)"
        )
    run: dict = {
        "transient": transient,
        "p0": p0,
        "q0": q0,
        "steps": int(K.resolve_steps(steps, K.pack(params))),
        "params": params.as_dict(),
    }
    if not r["alive"][0]:
        nan2 = np.full(2, np.nan)
        return LyapunovResult(
            nan2,
            nan2,
            np.empty((0, 2)),
            np.empty(0, int),
            math.nan,
            np.array([p, q]),
            True,
            n,
            regime="escape",
            reason=VERDICT_REASONS[4],
            kind="escape",
            **run,
        )
    k = r["hist_at"]
    running = -np.sort(-(r["hist"][:, :2, 0] / k[:, None]), axis=1)  # each row L1 >= L2
    # the orbit's regime with its cycle resolved: CLASSIFY_TAIL points from where it ended
    tail = reduced.poincare_map(
        params, p, q, CLASSIFY_TAIL - 1, tau0=tau0, steps=steps, on_escape="truncate"
    )
    kind = classify(
        tail,
        r["exponents"][:, 0],
        escaped=len(tail) < CLASSIFY_TAIL,
        verdict=int(r["verdict"][0]),
    ).kind
    return LyapunovResult(
        exponents=r["exponents"][:, 0],
        stderr=r["stderr"][:, 0],
        history=running,
        periods_at=k,
        divergence=float(r["divergence"][0]),
        final_state=np.array([p, q]),
        escaped=False,
        periods=n,
        regime=REGIME_NAMES[int(r["verdict"][0])],
        converged=bool(r["converged"][0]),
        reason=VERDICT_REASONS[int(r["reason"][0])],
        L1=float(r["L1"][0]),
        L1_stderr=float(r["L1_stderr"][0]),
        checked_periods=int(r["checked_periods"][0]),
        half_step=bool(r["half_step"][0]),
        verdict_exponents=r["verdict_exponents"][:, 0].copy(),
        kind=kind,
        **run,
    )


def kaplan_yorke(exponents) -> float:
    """Kaplan-Yorke dimension of a 2-D map from its two exponents (any order).

    The exponents are sorted, ``L1 >= L2``; with ``j`` the largest index whose partial
    sum ``L1 + ... + Lj`` is non-negative, ``D_KY = j + (L1 + ... + Lj)/|L(j+1)|``:
    ``0`` when ``L1 < 0`` (a stable fixed point or cycle), ``1 + L1/|L2|`` when
    ``L1 >= 0 > L1 + L2`` (a chaotic attractor, or 1 for an invariant curve with
    ``L1 = 0``), and ``2`` (the map's dimension, never more) when ``L1 + L2 >= 0`` (no
    contraction of area); NaN for NaN exponents (escape).

    Parameters
    ----------
    exponents : array_like, shape (2,)
        The two exponents, in any order.

    Returns
    -------
    float
        ``D_KY``, in ``[0, 2]`` (NaN for NaN exponents).

    Raises
    ------
    ArgumentError
        Unless ``exponents`` holds exactly two real numbers (a ``ValueError``).
    """
    try:
        e = np.asarray(exponents, dtype=np.float64).ravel()
    except (TypeError, ValueError):
        e = None
    if e is None or e.size != 2 or np.ndim(exponents) != 1:
        raise ArgumentError(
            "exponents",
            f"{{arg}} must be the two exponents (L1, L2) of the 2-D map, got {exponents!r}",
        )
    L1, L2 = sorted((float(e[0]), float(e[1])), reverse=True)
    if math.isnan(L1) or math.isnan(L2):
        return math.nan
    if L1 < 0:
        return 0.0
    if L1 + L2 >= 0:
        return 2.0
    return 1.0 + L1 / abs(L2)


#: Longest cycle :func:`classify` looks for by default.
MAX_PERIOD = 16
#: Strobe points :func:`classify` needs to find every cycle up to :data:`MAX_PERIOD`.
CLASSIFY_TAIL = 2 * MAX_PERIOD + 2

#: Regime codes used in charts (``regime`` arrays hold these integers).
REGIMES = {
    "warning": -2,
    "escape": -1,
    "chaotic": 0,
    "quasiperiodic": 17,
    "periodic": 18,
    "undecided": 19,
}
# Codes 1..16: period-k cycle (1 = fixed point).  REGIMES maps the rest; "periodic" is a
# contracting orbit (L1 < 0) whose cycle was not resolved: longer than max_period, or
# not yet converged to CYCLE_TOL; "warning": a full-body (MuJoCo) run that MuJoCo
# stopped (full-body charts only).

#: Every regime code with its name, from -2 to 18 (what result files store as
#: ``regime_names``).
REGIME_NAMES = dict(
    sorted(
        {
            **{v: k for k, v in REGIMES.items()},
            1: "fixed point",
            **{k: f"period-{k}" for k in range(2, MAX_PERIOD + 1)},
        }.items()
    )
)


def regime_names_json() -> str:
    """:data:`REGIME_NAMES` as a JSON object (code as text -> name), the ``regime_names``
    entry of every result file that stores regime codes.

    Returns
    -------
    str
        The JSON text.
    """
    import json

    return json.dumps({str(k): v for k, v in REGIME_NAMES.items()})


@dataclasses.dataclass
class Regime:
    """Classification of an attractor of the map.

    Parameters
    ----------
    kind : str
        ``"fixed point"``, ``"period-k"``, ``"periodic"`` (contracting, cycle not
        resolved), ``"quasiperiodic"``, ``"chaotic"`` or ``"escape"``.
    period : int
        The cycle's period (1 for a fixed point), 0 otherwise.
    code : int
        ``period`` for cycles, else :data:`REGIMES` of ``kind``.
    """

    kind: str
    period: int
    code: int


#: The regime codes a verdict of :func:`lyapunov_verdicts` can take.
_VERDICT_CODES = frozenset(
    REGIMES[k] for k in ("escape", "chaotic", "quasiperiodic", "periodic", "undecided")
)

#: Tolerances of :func:`classify`, relative to the orbit's size.
CYCLE_TOL = 1e-6
ZERO_EXPONENT_TOL = 2e-3


def classify(
    orbit: np.ndarray,
    exponents=None,
    *,
    max_period: int = MAX_PERIOD,
    escaped: bool = False,
    verdict: int | None = None,
) -> Regime:
    """Classify an orbit of the map (after its transient).

    Parameters
    ----------
    orbit : ndarray, shape (n, 2)
        Successive points ``(p, q)`` on the attractor; cycles up to
        ``min(max_period, (n - 1)//2)`` are looked for.
    exponents : array_like, shape (2,), optional
        Lyapunov exponents (any order; ``L1`` is the larger), used to tell
        quasi-periodic (``|L1| < ZERO_EXPONENT_TOL``) from chaotic (``L1 >=
        ZERO_EXPONENT_TOL``) and from a contracting orbit whose cycle is not resolved
        (``L1 <= -ZERO_EXPONENT_TOL``: ``"periodic"``, never chaotic).  Non-finite
        exponents make the orbit an escape: a NaN is never a regime.
    max_period : int
        Longest cycle looked for.
    escaped : bool
        The orbit escaped (unbounded growth).
    verdict : int, optional
        The convergence rule's regime code for the orbit (:func:`lyapunov_verdicts`'
        ``verdict``): where given, a non-periodic orbit takes it (chaotic,
        quasiperiodic, periodic, undecided or escape) instead of the threshold on
        ``L1``.

    Returns
    -------
    Regime
        A period-``k`` cycle when every point returns within ``CYCLE_TOL``
        (relative to ``1 + max|orbit|``) after ``k`` iterations, the smallest
        such ``k``; otherwise the verdict, or quasi-periodic or chaotic by ``L1``;
        without either, non-periodic orbits are called chaotic.
    """
    if (
        escaped
        or not np.isfinite(orbit).all()
        or (exponents is not None and not np.isfinite(np.asarray(exponents, float)).all())
    ):
        return Regime("escape", 0, REGIMES["escape"])
    max_period = max(1, min(max_period, (len(orbit) - 1) // 2))
    tail = orbit[-(2 * max_period + 2) :]
    scale = 1.0 + np.abs(orbit).max()
    for k in range(1, max_period + 1):
        if np.abs(tail[k:] - tail[:-k]).max() <= CYCLE_TOL * scale:
            return Regime("fixed point" if k == 1 else f"period-{k}", k, k)
    if verdict is not None:
        v = int(verdict)
        if v not in _VERDICT_CODES:
            raise ArgumentError("verdict", f"{{arg}} must be a verdict's regime code, got {v}")
        return Regime(REGIME_NAMES[v], 0, v)
    if exponents is not None:
        L1 = float(np.max(exponents))
        if L1 <= -ZERO_EXPONENT_TOL:  # both exponents negative: contracting, not chaos
            return Regime("periodic", 0, REGIMES["periodic"])
        if L1 < ZERO_EXPONENT_TOL:
            return Regime("quasiperiodic", 0, REGIMES["quasiperiodic"])
    return Regime("chaotic", 0, REGIMES["chaotic"])
