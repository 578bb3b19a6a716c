"""Single-orbit stepping and the stage tables of a batch.

:func:`advance` is the generic fixed-step DOP853 stepper of one orbit over the
generated right-hand side ``rhs`` (eq 12, optionally with the configuration
quadratures of eq 10); :func:`trajectory_conf` samples eqs 12 and 10 on a dense
grid with it.  :func:`prepare` is the common front of every batch entry point: it
checks shapes and values, converts ``q`` to ``z`` and tabulates the period.
:func:`stage_tables` tabulates ``sin``, ``cos`` and ``I`` at the
stage nodes of one period for a batch (they repeat every period), as the batched
kernels ``map_pz`` and ``tangent_pz`` read them.
"""

from __future__ import annotations

import dataclasses
import math

import numba as nb
import numpy as np

from ...runtime.limits import step_segments
from . import _generated as gen
from .layout import NPRM, check_prms, check_starts
from .policy import check_tau0, resolve_steps
from .tableau import NST, A, B, C

__all__ = ["advance", "trajectory_conf", "tables", "stage_tables", "Batch", "prepare"]

_A, _B, _C = A, B, C


def tables(tau0: float, steps: int, prm: np.ndarray):
    """Stage tables of one orbit.

    Parameters
    ----------
    tau0 : float
        The period's start: the nodes are at ``tau0 + (k + c_i) h``, ``h = 2 pi / steps``,
        for step ``k`` and the tableau's node ``c_i``.
    steps : int
        Runge-Kutta steps a period.
    prm : ndarray, shape (9,)

    Returns
    -------
    tS : ndarray
        Shape (steps, 12): the sines at the stage nodes.
    tC : ndarray
        Shape (steps, 12): the cosines.
    tI : ndarray
        Shape (steps, 12): the inverse of ``J + mu*(1-mu)*eps**2*sin**2``.
    """
    return gen.tables(float(tau0), int(steps), prm, _C)


def stage_tables(prms: np.ndarray, tau0: float, steps: int):
    """Stage tables for a batch: ``tS, tC`` (steps, 12) and ``tI`` (steps, 12, B).

    Parameters
    ----------
    prms : ndarray, shape (9, B)
        Packed parameters, already checked (:func:`~.layout.check_prms`).
    tau0 : float
        The period's start (as :func:`tables`).
    steps : int
        Runge-Kutta steps a period.

    Returns
    -------
    tS, tC : ndarray, shape (steps, 12)
        The sines and cosines at the stage nodes (common to the batch).
    tI : ndarray, shape (steps, 12, B)
        Each orbit's inverse of ``J + mu*(1-mu)*eps**2*sin**2``.
    """
    Bn = prms.shape[1]
    tI = np.empty((steps, NST, Bn))
    if Bn == 0:
        tS, tC, _ = gen.tables(float(tau0), int(steps), np.ones(NPRM), _C)
    for b in range(Bn):
        tS, tC, tI[:, :, b] = gen.tables(
            float(tau0), int(steps), np.ascontiguousarray(prms[:, b]), _C
        )
    return tS, tC, tI


@dataclasses.dataclass
class Batch:
    """Checked inputs of a batch, ready for ``map_pz`` and ``tangent_pz``.

    Parameters
    ----------
    prms : ndarray, shape (9, B)
        Packed parameters (:func:`~.layout.check_prms`).
    p, z : ndarray, shape (B,)
        Fresh copies of the starts (``z`` of eq 12), which the kernels advance in place.
    alive : ndarray of bool, shape (B,)
        The orbits not escaped (:func:`prepare`: the starts whose ``p`` and ``z`` are
        finite).
    steps : int
        Runge-Kutta steps a period.
    S : float
        ``sin(tau0)``, for :func:`q` (``z`` back to ``q``).
    tS, tC, tI : ndarray
        The stage tables (:func:`stage_tables`).
    """

    prms: np.ndarray
    p: np.ndarray
    z: np.ndarray
    alive: np.ndarray
    steps: int
    S: float
    tS: np.ndarray
    tC: np.ndarray
    tI: np.ndarray

    @property
    def size(self) -> int:
        return self.prms.shape[1]

    def q(self, p=None, z=None) -> np.ndarray:
        """``q`` from ``(p, z)`` (default: the batch's current state).  An escaped orbit's
        frozen state may be infinite; its ``q`` is then NaN or infinite, without a warning
        (``alive`` says the orbit escaped)."""
        with np.errstate(invalid="ignore", over="ignore"):
            return gen.q_of_z(
                self.S, self.p if p is None else p, self.z if z is None else z, self.prms
            )


def prepare(prms, p0, q0, *, tau0: float = 0.0, steps=None) -> Batch:
    """Check a batch's inputs before any compiled code runs, and tabulate its period.

    Parameters
    ----------
    prms : array_like, shape (9, B), or sequence of SleighParams
    p0, q0 : float or array_like, shape (B,)
        Starts ``(p, q)`` at ``tau0``.
    tau0 : float
    steps : int, optional
        Default :func:`~.policy.steps_for` of the batch.

    Returns
    -------
    Batch
    """
    prms = check_prms(prms)
    Bn = prms.shape[1]
    p = check_starts(p0, Bn, name="p0")
    q = check_starts(q0, Bn, name="q0")
    tau0 = check_tau0(tau0)
    S = math.sin(tau0)
    z = gen.z_of_q(S, p, q, prms)
    steps = resolve_steps(steps, prms)
    tS, tC, tI = stage_tables(prms, tau0, steps)
    return Batch(prms, p, z, np.isfinite(p) & np.isfinite(z), steps, S, tS, tC, tI)


@nb.njit(cache=True)
def advance(y, k0, nsteps, tS, tC, tI, prm, mode, K, ytmp, p_escape):
    """Advance ``y`` in place by ``nsteps`` steps starting at step index ``k0`` of the period.

    ``K`` (12, n) and ``ytmp`` (n,) are scratch.  Returns False if the state escaped
    (``|p|`` or ``|z|`` >= ``p_escape``) or became non-finite.
    """
    steps = tS.shape[0]
    h = 2.0 * math.pi / steps
    n = y.shape[0]
    for st in range(nsteps):
        k = (k0 + st) % steps
        for i in range(12):
            for c in range(n):
                acc = y[c]
                for j in range(i):
                    acc += h * _A[i, j] * K[j, c]
                ytmp[c] = acc
            gen.rhs(tS[k, i], tC[k, i], tI[k, i], ytmp, K[i], prm, mode)
        for c in range(n):
            acc = 0.0
            for i in range(12):
                acc += _B[i] * K[i, c]
            y[c] += h * acc
        if not (abs(y[0]) < p_escape and abs(y[1]) < p_escape):
            return False
    return True


@nb.njit(cache=True)
def _trajectory(y, out, i0, i1, samples, tS, tC, tI, prm, p_escape, K, ytmp):
    """Advance ``y`` in place and write rows ``i0 + 1 .. i1`` of ``out`` (``samples`` a
    period; row ``i`` is the state after ``i`` sample intervals).  Returns the index of
    the last good row (less than ``i1`` if the orbit escaped).  Writes in place and
    returns one integer, so that a signal that arrived during the call is raised by
    Python when it returns."""
    steps = tS.shape[0]
    per = steps // samples
    for i in range(i0 + 1, i1 + 1):
        k0 = ((i - 1) % samples) * per
        if not advance(y, k0, per, tS, tC, tI, prm, gen.MODE_CONF, K, ytmp, p_escape):
            return i - 1
        out[i, :] = y
    return i1


def trajectory_conf(
    y0: np.ndarray, periods: int, samples: int, tau0: float, steps: int, prm: np.ndarray
):
    """Eqs 12 and 10 of one orbit, sampled ``samples`` times a period.

    The compiled loop runs in segments of whole periods, at most
    :data:`~sleigh_mj.runtime.limits.STEP_SEGMENT` Runge-Kutta steps each, and returns to Python
    between them, so that Ctrl-C and SIGTERM act within a segment (under a second); the
    numbers are those of one uninterrupted loop (each step depends only on the state).

    Parameters
    ----------
    y0 : ndarray, shape (5,)
        ``[p, z, x, y, phi]`` at ``tau0``.
    periods : int
        Periods run.
    samples : int
        Samples a period (a divisor of ``steps``).
    tau0 : float
        The start time.
    steps : int
        Runge-Kutta steps a period.
    prm : ndarray, shape (9,)

    Returns
    -------
    out : ndarray, shape (periods*samples + 1, 5)
    reached : int
        Index of the last good sample (less than the last row if the orbit escaped; the
        rows after it are not set).
    """
    tS, tC, tI = tables(tau0, steps, prm)
    periods, samples = int(periods), int(samples)
    out = np.empty((periods * samples + 1, 5))
    y = np.array(y0, dtype=np.float64)
    out[0, :] = y
    K = np.empty((12, 5))
    ytmp = np.empty(5)
    done = 0
    for m in step_segments(periods, steps):
        i0, i1 = done * samples, (done + m) * samples
        reached = _trajectory(y, out, i0, i1, samples, tS, tC, tI, prm, gen.P_ESCAPE, K, ytmp)
        if reached < i1:
            return out, int(reached)
        done += m
    return out, periods * samples
