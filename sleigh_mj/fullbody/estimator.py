"""The two-trajectory Lyapunov estimator of the full body (ChaosTools' ``lyapunov``).

The largest exponent of a MuJoCo run is measured from a reference run ``A`` and a perturbed
copy ``B`` ``d0`` apart in ``(p, q)``: every period both advance one period, the
separation ``d = |(p, q)_B - (p, q)_A|`` is measured, ``log(d/d0)`` summed, and ``B`` is put
back ``d0`` from ``A`` along the separation *in the full state*
(:meth:`.simulation.Simulation.renormalise`: ``qpos``, ``qvel`` and ``act``).  The exponent
is the mean of ``log(d/d0)`` per period (per period of the drive, as the reduced model's
:func:`.chaos.lyapunov`).  The copy starts as ``A``'s full state with ``p`` raised by
``d0`` (:meth:`.simulation.Simulation.perturb`, the one seeding rule).

:func:`pair_lyapunov` runs any number of such pairs, one per reference simulation (any
realization of :func:`.knives.make_sim`), with a sequential stepper (each run stepped
natively in turn) or a ``mujoco.rollout`` batch stepper (all runs of a period in one
rollout, threads optional; the numbers do not depend on the threads).  It is used by
``validate --statistics`` (:func:`.statistics.fullbody_segment`) and by the full-body
charts (:func:`.fullbody_charts.chunk`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..errors import ArgumentError
from .simulation import MuJoCoWarning, Simulation, mujoco_warnings

__all__ = ["pair_lyapunov", "D0", "STEPPERS"]

#: Separation of the pair in ``(p, q)``.
D0 = 1e-6
#: The steppers of :func:`pair_lyapunov`.
STEPPERS = ("sequential", "rollout")


def _step_sequential(sims, steps, on_warning):
    """Step every run ``steps`` natively; returns the runs that warned."""
    bad = np.zeros(len(sims), bool)
    for j, s in enumerate(sims):
        try:
            s.step(steps)
        except MuJoCoWarning:
            if on_warning == "raise":
                raise
            bad[j] = True
    return bad


class _Rollout:
    """A ``mujoco.rollout`` pool stepping a batch of runs one period at a time."""

    def __init__(self, model, threads):
        import mujoco
        from mujoco import rollout

        self.threads = max(1, int(threads))
        self.datas = [mujoco.MjData(model) for _ in range(self.threads)]
        self.pool = rollout.Rollout(nthread=self.threads if self.threads > 1 else 0)

    def __call__(self, sims, steps, on_warning):
        start = np.array([s.state() for s in sims])
        h = np.array([s.model.opt.timestep for s in sims])
        t_end = start[:, 0] + steps * h
        # each run holds its current controls (the yoke's servo command; the ideal knife's
        # are rewritten by the callback at every step), and a cold solver start for every
        # run: the same numbers whichever thread's MjData runs it
        control = np.array([s.data.ctrl for s in sims])[:, None, :]
        warm = np.zeros((len(sims), sims[0].model.nv))
        with mujoco_warnings():  # a warned run is a category: MuJoCo's text not printed
            out, _ = self.pool.rollout(
                [s.model for s in sims],
                self.datas,
                start,
                nstep=steps,
                control=control,
                initial_warmstart=warm,
            )
        final = out[:, -1]
        # rollout freezes a run at a MuJoCo warning: its time falls short
        bad = ~np.isfinite(final).all(axis=1) | (final[:, 0] < t_end - 0.5 * h)
        for j, s in enumerate(sims):
            if not bad[j]:
                s.load(final[j])
        return bad

    def close(self):
        self.pool.close()


def pair_lyapunov(  # noqa: C901
    refs: list[Simulation],
    *,
    periods: int,
    transient: int = 0,
    warm: int = 0,
    batches: int = 1,
    extra: int = 0,
    d0: float = D0,
    stepper: str = "sequential",
    threads: int = 1,
    on_warning: str = "raise",
    escape=None,
    observe=None,
) -> dict:
    """The largest Lyapunov exponent of each reference run, from a renormalised pair.

    Every reference ``A = refs[i]`` runs ``transient + periods + extra`` periods from its
    state.  Its copy ``B`` (``A.twin()``) starts ``d0`` from it (:meth:`Simulation.perturb`)
    ``warm`` periods before the transient ends (it aligns with the most expanding direction
    meanwhile) and runs with it until ``transient + periods``; ``log(d/d0)`` is summed over
    the ``periods`` after the transient, in ``batches`` consecutive batches.

    Parameters
    ----------
    refs : list of Simulation, length ``B``
        The reference runs, each at its starting state; all step ``steps_per_period`` of
        their own model a period.
    periods : int
        Periods averaged; a multiple of ``batches``.
    transient, warm : int
        Periods before the average, and how many of them the pair already runs
        (``warm <= transient``).
    batches : int
        Batches of ``periods // batches`` periods (for a standard error).
    extra : int
        Periods ``A`` runs alone after the pair (for ``observe``).
    d0 : float
        Separation of the pair in ``(p, q)``.
    stepper : {"sequential", "rollout"}
        Step each run natively in turn, or all runs of a period in one ``mujoco.rollout``
        (``threads`` threads).
    threads : int
        ``mujoco.rollout``'s threads (the numbers do not depend on it).
    on_warning : {"raise", "flag"}
        A MuJoCo warning raises :class:`.fullbody.MuJoCoWarning` or marks the pair
        ``warned`` (and stops it).  ``rollout`` always flags.
    escape : callable, optional
        ``escape(A, p, q) -> bool``: stop and mark the pair ``escaped`` (checked each period).
    observe : callable, optional
        ``observe(k, i, A, p, q)`` after each period ``k`` of ``A = refs[i]`` (not for
        stopped runs); ``(p, q)`` are ``A``'s momenta.

    Returns
    -------
    dict
        ``logs`` (B,): summed ``log(d/d0)``; ``batch_logs`` (batches, B); ``exponent`` (B,):
        ``logs / periods`` (nan for a stopped pair); ``warned``, ``escaped`` (B,) bool.

    Raises
    ------
    ArgumentError
        Bad counts or stepper.
    MuJoCoWarning
        With ``on_warning="raise"`` and the sequential stepper, a run that warned.
    """
    if stepper not in STEPPERS:
        raise ArgumentError(
            "stepper", f"{{arg}} must be one of {', '.join(STEPPERS)}, got {stepper!r}"
        )
    if on_warning not in ("raise", "flag"):
        raise ArgumentError("on_warning", f"{{arg}} must be raise or flag, got {on_warning!r}")
    periods, transient, warm, batches = int(periods), int(transient), int(warm), int(batches)
    if batches < 1 or periods < batches or periods % batches:
        raise ArgumentError(
            ("periods", "batches"),
            f"{{arg0}} must be a positive multiple of {{arg1}}={batches}, got {periods}",
        )
    if not 0 <= warm <= transient:
        raise ArgumentError(
            ("warm", "transient"),
            f"{{arg0}} must satisfy 0 <= {{arg0}} <= {{arg1}}={transient}, got {warm}",
        )
    n = len(refs)
    A = list(refs)
    Bs = [a.twin() for a in A]
    spp = A[0].steps_per_period
    per_batch = periods // batches
    total = transient + periods
    run = total + int(extra)
    alive = np.ones(n, bool)
    warned = np.zeros(n, bool)
    escaped = np.zeros(n, bool)
    logs = np.zeros(n)
    batch_logs = np.zeros((batches, n))
    step: Any = _Rollout(A[0].model, threads) if stepper == "rollout" else _step_sequential
    try:
        for k in range(run):
            pairs = transient - warm <= k < total  # past total: A alone
            idx = np.flatnonzero(alive)
            if idx.size == 0:
                break
            if k == transient - warm:  # the pair starts d0 from A along p
                for i in idx:
                    Bs[i].perturb(A[i], d0)
            sims = [A[i] for i in idx] + ([Bs[i] for i in idx] if pairs else [])
            bad = step(sims, spp, on_warning)
            m = idx.size
            for j, i in enumerate(idx):
                if bad[j] or (pairs and bad[m + j]):
                    alive[i], warned[i] = False, True
                    continue
                pa, qa = A[i].momenta()
                if escape is not None and escape(A[i], pa, qa):
                    alive[i], escaped[i] = False, True
                    continue
                if observe is not None:
                    observe(k, i, A[i], pa, qa)
                if not pairs:
                    continue
                pb, qb = Bs[i].momenta()
                d = math.hypot(pb - pa, qb - qa)
                if not (math.isfinite(d) and d > 0):
                    if on_warning == "raise":
                        raise MuJoCoWarning(
                            f"the pair's separation is {d!r} at tau = "
                            f"{A[i].tau:.6g}: the run is unstable"
                        )
                    alive[i], warned[i] = False, True
                    continue
                if k >= transient:
                    lg = math.log(d / d0)
                    logs[i] += lg
                    batch_logs[(k - transient) // per_batch, i] += lg
                Bs[i].renormalise(A[i], d0 / d)
    finally:
        if stepper == "rollout":
            step.close()
    return {
        "logs": logs,
        "batch_logs": batch_logs,
        "exponent": np.where(alive, logs / periods, np.nan),
        "warned": warned,
        "escaped": escaped,
    }
