"""The paper's reduced model: momenta ``(p, q)`` of the sleigh, without MuJoCo.

Implements, in the paper's numbering:

* eqs 7-8, the right-hand side in ``(p, q)`` with the velocity relations, and
  eq 12, the equivalent ``(p, z)`` form with ``q = z - p*mu*eps*sin(tau)``;
* eq 11, the stroboscopic Poincare map, strobed exactly at ``tau = tau0 + 2*pi*n``,
  for one orbit (:func:`poincare_map`) or a batch (:func:`poincare_batch`);
* eq 10, the configuration quadratures ``x, y, phi``, and eq 10a, the reaction
  force ``F`` of the knife edge, along trajectories (:func:`trajectory`).

The averaging theory of Section 2 (eqs 13-22) is in :mod:`sleigh_mj.reduced.averaging`.

Every function here takes and returns the paper's ``(p, q)``; the ``z`` of eq 12
is internal to the kernels (at ``tau0 = 0`` the two are the same numbers).  The
arithmetic of eqs 8, 10a and 12 is written once, in :mod:`sleigh_mj.reduced.kernels.eq12`,
and the compiled kernels and the NumPy formulas here are generated from it.

Method: every trajectory is integrated in the ``z`` form with the 8th-order explicit
Runge-Kutta scheme of Dormand and Prince (the DOP853 tableau, 12 stages) at a *fixed*
step ``h = 2*pi/steps`` (default 64 per period, more where strong friction makes
eq 12 stiff: :func:`sleigh_mj.reduced.kernels.steps_for`).  A period is an integer number of
steps, so the strobe instants are hit exactly, and ``sin``/``cos`` at the stage nodes
are tabulated once per call.  The map runs in the batched kernels, vectorised across
orbits and bit-identical to a batch of one.  Against scipy's adaptive DOP853 at
``rtol=1e-13`` the default reaches about 1e-13 relative per period on regular,
chaotic and frictionless cases (see ``tests/reduced/test_reduced.py``).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..errors import ArgumentError, DivergenceError
from ..params import SleighParams
from ..runtime import limits
from . import kernels as K

__all__ = [
    "rhs_pq",
    "sample_counts",
    "rhs_z",
    "pq_to_z",
    "z_to_pq",
    "velocities",
    "reaction_force",
    "poincare_map",
    "final_point",
    "poincare_batch",
    "trajectory",
    "Trajectory",
    "DivergenceError",
]


def _flow(tau, p, q, params: SleighParams):
    tau = np.asarray(tau, dtype=float)
    S, C = np.sin(tau), np.cos(tau)
    prm = K.pack(params)
    return K.flow(S, C, p, K.z_of_q(S, p, q, prm), prm)


def velocities(tau, p, q, params: SleighParams):
    """Longitudinal velocity ``u`` and angular velocity ``w`` from ``(p, q)`` (eq 8).

    Parameters
    ----------
    tau, p, q : float or ndarray, broadcastable
        Phase and momenta.
    params : SleighParams

    Returns
    -------
    u : ndarray
        The longitudinal speed of R, of the inputs' broadcast shape.
    w : ndarray
        The angular velocity, of the same shape.
    """
    u, w = _flow(tau, p, q, params)[:2]
    return u, w


def pq_to_z(tau, p, q, params: SleighParams):
    """``z = q + p*mu*eps*sin(tau)`` (the change of variables before eq 12).

    Parameters
    ----------
    tau, p, q : float or ndarray, broadcastable
        Phase and momenta.
    params : SleighParams

    Returns
    -------
    float or ndarray
        ``z``, of the inputs' broadcast shape.
    """
    return K.z_of_q(np.sin(tau), p, q, K.pack(params))


def z_to_pq(tau, p, z, params: SleighParams):
    """``q = z - p*mu*eps*sin(tau)``; inverse of :func:`pq_to_z`.

    Parameters
    ----------
    tau, p, z : float or ndarray, broadcastable
        Phase, ``p`` and eq 12's ``z``.
    params : SleighParams

    Returns
    -------
    float or ndarray
        ``q``, of the inputs' broadcast shape.
    """
    return K.q_of_z(np.sin(tau), p, z, K.pack(params))


def rhs_z(tau: float, y, params: SleighParams) -> np.ndarray:
    """Right-hand side of eq 12.

    Parameters
    ----------
    tau : float
    y : array_like, shape (2,)
        ``[p, z]``.
    params : SleighParams

    Returns
    -------
    ndarray, shape (2,)
        ``[dp/dtau, dz/dtau]``.

    Raises
    ------
    ArgumentError
        Unless ``y`` has shape (2,) and ``tau`` is finite.
    """
    prm = K.pack(params)
    # the compiled single-orbit rhs (the same arithmetic as K.flow, tested), so that
    # reference integrations through scipy run at compiled speed
    y = np.asarray(y, dtype=np.float64)
    if y.shape != (2,):
        raise ArgumentError("y", f"{{arg}} must be [p, z], shape (2,), got shape {y.shape}")
    S = math.sin(K.check_finite(tau, "tau"))
    dy = np.empty(2)
    K.rhs(S, math.cos(tau), K.inverse(S, prm), y, dy, prm, K.MODE_PZ)
    return dy


def sample_counts(steps: int, least: int = 16) -> str:
    """The sample counts a period of ``steps`` steps allows, as text: its even divisors
    ``>= least`` (``"16, 32 or 64"`` at 64 steps; the first six, then "...").

    Parameters
    ----------
    steps : int
        Runge-Kutta steps a period.
    least : int
        The fewest samples.

    Returns
    -------
    str
        The counts, or ``"none >= least"`` where there is none.
    """
    ok = [n for n in range(max(2, least), int(steps) + 1, 2) if steps % n == 0]
    if not ok:
        return f"none >= {least}"
    if len(ok) > 6:
        return ", ".join(map(str, ok[:6])) + ", ..."
    return ", ".join(map(str, ok[:-1])) + (" or " if len(ok) > 1 else "") + str(ok[-1])


def rhs_pq(tau: float, y, params: SleighParams) -> np.ndarray:
    """Right-hand side of eq 7, with ``u, w`` from eq 8.

    Parameters
    ----------
    tau : float
    y : array_like, shape (2,)
        ``[p, q]``.
    params : SleighParams

    Returns
    -------
    ndarray, shape (2,)
        ``[dp/dtau, dq/dtau]``.

    Raises
    ------
    ArgumentError
        Unless ``y`` is two real numbers (a ``ValueError``).
    """
    try:
        a = None if np.iscomplexobj(y) else np.asarray(y, dtype=np.float64)
    except (TypeError, ValueError):
        a = None
    if a is None or a.shape != (2,):
        raise ArgumentError(
            "y", f"{{arg}} must be [p, q], two real numbers (shape (2,)), got {y!r}"
        )
    f = _flow(tau, float(a[0]), float(a[1]), params)
    return np.array([float(f[2]), float(f[4])])


def reaction_force(tau, p, q, params: SleighParams):
    """Normalised reaction force of the knife edge, eq 10a.

    ``F = u*w - eps*mu*(1 + w**2)*sin(tau) + D*dw/dtau``, with ``dw/dtau`` exact
    (differentiating eq 12's expression for ``w``).

    Parameters
    ----------
    tau, p, q : float or ndarray, broadcastable
    params : SleighParams

    Returns
    -------
    ndarray, the broadcast shape
    """
    return _flow(tau, p, q, params)[5]


def poincare_batch(
    prms, p0, q0, *, periods: int, tau0: float = 0.0, steps: int | None = None, keep: bool = True
):
    """Iterate the map for a batch of orbits at once (the engine of charts and diagrams).

    Parameters
    ----------
    prms : array_like, shape (9, B), or sequence of SleighParams
        Packed parameters (:func:`sleigh_mj.reduced.kernels.pack_batch`), one column per orbit.
    p0, q0 : float or array_like, shape (B,)
        Starts ``(p, q)`` at ``tau0``.
    periods : int
        Periods, ``>= 0``.
    tau0 : float
        Phase of the strobe.
    steps : int, optional
        Runge-Kutta steps per period; default :func:`sleigh_mj.reduced.kernels.steps_for` of the batch.
    keep : bool
        Return every strobe point (else only the last).

    Returns
    -------
    points : ndarray, shape (periods + 1, 2, B) if ``keep`` else (2, B)
        ``(p, q)`` at ``tau0 + 2*pi*k``; escaped orbits are frozen at their last value.
    alive : ndarray of bool, shape (B,)
        False for orbits that escaped.
    """
    n = K.check_count(periods, 0, "periods")
    b = K.prepare(prms, p0, q0, tau0=tau0, steps=steps)
    limits.check_run(n, b.steps, b.size)
    if keep:
        limits.check_memory(16.0 * (n + 1) * b.size, names="periods")
    out = np.empty((n + 1, 2, b.size) if keep else (0, 2, b.size))
    # in segments (the same numbers: each period is complete in itself), so that a
    # signal is handled within a segment
    K.map_pz(b.p, b.z, b.alive, 0, b.tS, b.tC, b.tI, b.prms, out)
    done = 0
    for m in limits.segments(n, b.size):
        K.map_pz(
            b.p,
            b.z,
            b.alive,
            m,
            b.tS,
            b.tC,
            b.tI,
            b.prms,
            out[done : done + m + 1] if keep else out,
        )
        done += m
        if not b.alive.any():
            break
    if keep:
        out[:, 1, :] = b.q(out[:, 0, :], out[:, 1, :])
        return out, b.alive
    return np.vstack([b.p, b.q()]), b.alive


def poincare_map(
    params: SleighParams,
    p0: float,
    q0: float,
    n: int,
    *,
    tau0: float = 0.0,
    steps: int | None = None,
    on_escape: str = "raise",
) -> np.ndarray:
    """Iterate the stroboscopic map of eq 11.

    Parameters
    ----------
    params : SleighParams
    p0, q0 : float
        State at ``tau = tau0``.
    n : int
        Number of periods.
    tau0 : float, optional
        Phase of the strobe; the points are at ``tau0 + 2*pi*k``.
    steps : int, optional
        Runge-Kutta steps per period; default :func:`sleigh_mj.reduced.kernels.steps_for`.
    on_escape : {"raise", "truncate"}
        What to do when ``|p|`` or ``|z|`` exceeds ``P_ESCAPE``: raise
        :class:`DivergenceError`, or return the points reached so far.

    Returns
    -------
    ndarray, shape (n + 1, 2)
        ``[p_k, q_k]`` for ``k = 0..n`` (fewer rows if truncated).
    """
    n = K.check_count(n, 0, "n")
    p0, q0 = K.check_finite(p0, "p0"), K.check_finite(q0, "q0")
    if on_escape not in ("raise", "truncate"):
        raise ArgumentError(
            "on_escape", f"{{arg}} must be 'raise' or 'truncate', got {on_escape!r}"
        )
    steps = K.resolve_steps(steps, params)
    limits.check_run(n, steps, names="n")
    limits.check_memory(16.0 * (n + 1), names="n")
    pts, alive = poincare_batch(
        K.pack(params)[:, None], float(p0), float(q0), periods=int(n), tau0=tau0, steps=steps
    )
    out = pts[:, :, 0]
    reached = int(n)
    if not alive[0]:
        z = K.z_of_q(math.sin(tau0), out[:, 0], out[:, 1], K.pack(params))
        bad = ~((np.abs(out[:, 0]) < K.P_ESCAPE) & (np.abs(z) < K.P_ESCAPE))
        reached = int(np.argmax(bad)) - 1
    out = out[: reached + 1]
    if reached < n or not np.isfinite(out).all():
        if on_escape == "raise":
            raise DivergenceError(
                f"trajectory escaped (|p| or |z| > {K.P_ESCAPE:g}) after {reached} periods; "
                "this regime grows without bound (e.g. the parametric case s = 0)"
            )
    return out


def final_point(
    params: SleighParams,
    p0: float,
    q0: float,
    n: int,
    *,
    tau0: float = 0.0,
    steps: int | None = None,
) -> np.ndarray:
    """The map's ``n``-th point only (:func:`poincare_map`'s last row, the same numbers),
    streamed: memory does not grow with ``n``.

    Parameters
    ----------
    params : SleighParams
    p0, q0 : float
        State at ``tau = tau0``.
    n : int
        Number of periods (``>= 0``).
    tau0 : float
        Phase of the strobe.
    steps : int, optional
        Runge-Kutta steps per period; default :func:`sleigh_mj.reduced.kernels.steps_for`.

    Returns
    -------
    ndarray, shape (2,)
        ``[p_n, q_n]``.

    Raises
    ------
    DivergenceError
        If the orbit escapes.
    """
    n = K.check_count(n, 0, "n")
    pq, alive = poincare_batch(
        K.pack(params)[:, None], float(p0), float(q0), periods=n, tau0=tau0, steps=steps, keep=False
    )
    p, q = float(pq[0, 0]), float(pq[1, 0])
    z = float(K.z_of_q(math.sin(tau0), p, q, K.pack(params)))
    if not (alive[0] and abs(p) < K.P_ESCAPE and abs(z) < K.P_ESCAPE):
        raise DivergenceError(
            f"trajectory escaped (|p| or |z| > {K.P_ESCAPE:g}) within {n} periods; "
            "this regime grows without bound (e.g. the parametric case s = 0)"
        )
    return np.array([p, q])


@dataclasses.dataclass
class Trajectory:
    """A reduced-model trajectory on a dense grid.

    Parameters
    ----------
    tau, p, q, x, y, phi, F : ndarray, shape (m,)
        Phase, momenta, position of R, heading and reaction force (eq 10a).
    poincare_p, poincare_q : ndarray, shape (periods + 1,)
        The momenta at ``tau = tau0 + 2*pi*k``.
    """

    tau: np.ndarray
    p: np.ndarray
    q: np.ndarray
    x: np.ndarray
    y: np.ndarray
    phi: np.ndarray
    F: np.ndarray
    poincare_p: np.ndarray
    poincare_q: np.ndarray

    def arrays(self) -> dict[str, np.ndarray]:
        """All arrays by name, as saved to ``.npz``."""
        return dataclasses.asdict(self)


def trajectory(
    params: SleighParams,
    p0: float = 0.0,
    q0: float = 0.0,
    periods: int = 1,
    *,
    tau0: float = 0.0,
    samples: int = 16,
    steps: int | None = None,
    x0: float = 0.0,
    y0: float = 0.0,
    phi0: float = 0.0,
) -> Trajectory:
    """Integrate eqs 12 and 10 together and sample the result.

    Parameters
    ----------
    params : SleighParams
    p0, q0 : float
        Momenta at ``tau0``.
    periods : int
        Length of the run in periods of the drive (``> 0``).
    tau0 : float, optional
        Initial phase.
    samples : int, optional
        Samples per period; must be even and divide ``steps``, so every
        ``tau0 + 2*pi*n`` and ``tau0 + 2*pi*n + pi`` is on the grid.
    steps : int, optional
        Runge-Kutta steps per period; default :func:`sleigh_mj.reduced.kernels.steps_for`.
    x0, y0, phi0 : float, optional
        Initial configuration.

    Returns
    -------
    Trajectory
        Arrays of shape ``(periods*samples + 1,)``.

    Raises
    ------
    DivergenceError
        If the trajectory escapes.
    """
    periods = K.check_count(periods, 1, "periods")
    p0, q0 = K.check_finite(p0, "p0"), K.check_finite(q0, "q0")
    tau0 = K.check_tau0(tau0)
    steps = K.resolve_steps(steps, params)
    if int(samples) != samples or samples < 2 or samples % 2 or steps % samples:
        raise ArgumentError(
            "samples",
            f"{{arg}} must divide the {steps} Runge-Kutta steps "
            f"of a period ({sample_counts(steps)}), got {samples}",
        )
    limits.check_run(periods, steps)
    # the kernel's (m, 5) array and the nine result columns
    limits.check_memory(8.0 * 14 * (periods * samples + 1), names="periods")
    prm = K.pack(params)
    z0 = float(K.z_of_q(math.sin(tau0), p0, q0, prm))
    Y0 = np.array([p0, z0, x0, y0, phi0], dtype=float)
    out, reached = K.trajectory_conf(Y0, periods, int(samples), tau0, steps, prm)
    if reached < out.shape[0] - 1 or not np.isfinite(out).all():
        raise DivergenceError(
            f"trajectory escaped (|p| or |z| > {K.P_ESCAPE:g}) at tau = "
            f"{tau0 + 2 * np.pi * reached / samples:.6g}; shorten --periods"
        )
    tau = tau0 + 2 * np.pi * np.arange(out.shape[0]) / samples
    p = out[:, 0]
    S, C = np.sin(tau), np.cos(tau)
    q = K.q_of_z(S, p, out[:, 1], prm)
    F = K.flow(S, C, p, out[:, 1], prm)[5]
    return Trajectory(
        tau=tau,
        p=p,
        q=q,
        x=out[:, 2],
        y=out[:, 3],
        phi=out[:, 4],
        F=F,
        poincare_p=p[::samples].copy(),
        poincare_q=q[::samples].copy(),
    )
