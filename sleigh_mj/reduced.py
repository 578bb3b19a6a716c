"""The paper's reduced model: momenta ``(p, q)`` of the sleigh, without MuJoCo.

Implements, in the paper's numbering:

* eqs 7-8, the right-hand side in ``(p, q)`` with the velocity relations, and
  eq 12, the equivalent ``(p, z)`` form with ``q = z - p*mu*eps*sin(tau)``;
* eq 11, the stroboscopic Poincare map, strobed exactly at ``tau = tau0 + 2*pi*n``;
* eq 10, the configuration quadratures ``x, y, phi``, and eq 10a, the reaction
  force ``F`` of the knife edge, along trajectories;
* eq 18, the averaged equation, and eq 22, the steady momentum with its two
  asymptotic laws (``nu1**-1``, ``nu1**(-1/3)``), their crossover and the
  acceleration conditions 19.

Method: every trajectory is integrated in the ``z`` form (eq 12) with the
8th-order explicit Runge-Kutta scheme of Dormand and Prince (the DOP853
tableau, 12 stages) at a *fixed* step ``h = 2*pi/steps`` (default
``steps = 64`` per period, more where strong friction makes eq 12 stiff: see
:func:`steps_for`).  The map runs in the batched kernels of ``_generated.py``
(written out by ``_kernelgen.py``), which advance many orbits together,
vectorised across orbits and bit-identical to a batch of one.  A period is an
integer number of steps, so the
strobe instants are hit exactly, and ``sin``/``cos`` at the stage nodes are
tabulated once per call (they repeat every period).  Against scipy's adaptive
DOP853 at ``rtol=1e-13`` the default reaches about 1e-13 relative per period
on regular, chaotic and frictionless cases (see ``tests/test_reduced.py``).
The inner loops are compiled with numba.
"""

from __future__ import annotations

import dataclasses
import math

import numba as nb
import numpy as np
from scipy.integrate._ivp import dop853_coefficients as _dop

from . import _generated as _gen
from .params import SleighParams

__all__ = [
    "pack",
    "rhs_pq",
    "rhs_z",
    "pq_to_z",
    "z_to_pq",
    "velocities",
    "reaction_force",
    "poincare_map",
    "trajectory",
    "Trajectory",
    "averaged_rhs",
    "integrate_averaged",
    "steady_momentum",
    "steady_asymptotes",
    "accelerating",
    "DivergenceError",
    "poincare_batch",
    "tables_batch",
    "DEFAULT_STEPS",
    "steps_for",
    "damping_rate",
    "P_ESCAPE",
]

#: Runge-Kutta steps per period of the drive unless friction is stiff (:func:`steps_for`).
DEFAULT_STEPS = 64
#: ``|p|`` or ``|z|`` beyond which a trajectory counts as escaped (unbounded growth).
P_ESCAPE = 1e8

# DOP853, the 8th-order solution: 12 stages.
_A = np.ascontiguousarray(_dop.A[:12, :12])
_B = np.ascontiguousarray(_dop.B)
_C = np.ascontiguousarray(_dop.C[:12])
_NST = 12

# Layout of the packed parameter vector used by the compiled kernels.
_MU, _I0, _A_, _S, _EPS, _NU1, _NU3, _D, _J = range(9)

# Modes of the compiled right-hand side: which components the state carries.
MODE_PZ = 0  # y = [p, z]
MODE_CONF = 1  # y = [p, z, x, y, phi]
MODE_TANGENT = 2  # y = [p, z, dp1, dz1, dp2, dz2, int(trace)]


class DivergenceError(RuntimeError):
    """A trajectory left every bounded region (``|p|`` or ``|z|`` > ``P_ESCAPE``) or became NaN."""


def pack(params: SleighParams) -> np.ndarray:
    """Pack parameters for the compiled kernels.

    Returns
    -------
    ndarray, shape (9,)
        ``[mu, I0, a, s, eps, nu1, nu3, D, J]``.
    """
    return np.array(params.as_tuple() + (params.D, params.J), dtype=np.float64)


@nb.njit(cache=True)
def _rhs(S, C, I, y, dy, prm, mode):
    """Right-hand side of eq 12 (and its extensions) at ``sin(tau)=S``, ``cos(tau)=C``.

    ``I = 1/(J + mu*(1-mu)*eps**2*S**2)``, tabulated by :func:`_tables`.
    """
    D = prm[_D]
    nu1 = prm[_NU1]
    nu3 = prm[_NU3]
    me = prm[_MU] * prm[_EPS]
    p = y[0]
    z = y[1]
    w = (z - me * prm[_S] * C) * I
    u = p + w * me * S
    dy[0] = (D * w + me * C) * w - nu1 * u
    dy[1] = -(D * p + nu3) * w - nu1 * u * me * S
    if mode == MODE_CONF:
        phi = y[4]
        dy[2] = u * math.cos(phi)
        dy[3] = u * math.sin(phi)
        dy[4] = w
    elif mode == MODE_TANGENT:
        # Exact Jacobian of eq 12: dw/dz = 1/den, du/dz = me*S/den, dw/dp = 0, du/dp = 1.
        j11 = -nu1
        j12 = (2.0 * D * w + me * C - nu1 * me * S) * I
        j21 = -D * w - nu1 * me * S
        j22 = -(D * p + nu3 + nu1 * me * me * S * S) * I
        dy[2] = j11 * y[2] + j12 * y[3]
        dy[3] = j21 * y[2] + j22 * y[3]
        dy[4] = j11 * y[4] + j12 * y[5]
        dy[5] = j21 * y[4] + j22 * y[5]
        dy[6] = j11 + j22  # divergence of the flow; q = z - p*me*S has unit Jacobian
    return 0


@nb.njit(cache=True)
def _tables(tau0, steps, prm):
    """``sin``, ``cos`` and ``1/(J + mu*(1-mu)*eps**2*sin**2)`` at every stage node of a period."""
    h = 2.0 * math.pi / steps
    tS = np.empty((steps, _NST))
    tC = np.empty((steps, _NST))
    tI = np.empty((steps, _NST))
    c2 = prm[_MU] * (1.0 - prm[_MU]) * prm[_EPS] * prm[_EPS]
    for k in range(steps):
        for i in range(_NST):
            t = tau0 + (k + _C[i]) * h
            tS[k, i] = math.sin(t)
            tC[k, i] = math.cos(t)
            tI[k, i] = 1.0 / (prm[_J] + c2 * tS[k, i] * tS[k, i])
    return tS, tC, tI


@nb.njit(cache=True)
def _advance(y, k0, nsteps, tS, tC, tI, prm, mode, K, ytmp):
    """Advance ``y`` in place by ``nsteps`` steps starting at step index ``k0`` of the period.

    Returns False if the state escaped or became non-finite.
    """
    steps = tS.shape[0]
    h = 2.0 * math.pi / steps
    n = y.shape[0]
    for st in range(nsteps):
        k = (k0 + st) % steps
        for i in range(_NST):
            for c in range(n):
                acc = y[c]
                for j in range(i):
                    acc += h * _A[i, j] * K[j, c]
                ytmp[c] = acc
            _rhs(tS[k, i], tC[k, i], tI[k, i], ytmp, K[i], prm, mode)
        for c in range(n):
            acc = 0.0
            for i in range(_NST):
                acc += _B[i] * K[i, c]
            y[c] += h * acc
        if not (abs(y[0]) < P_ESCAPE and abs(y[1]) < P_ESCAPE):
            return False
    return True


def tables_batch(prms: np.ndarray, tau0: float, steps: int):
    """Stage tables for a batch: ``tS, tC`` (steps, 12) and ``tI`` (steps, 12, B).

    Parameters
    ----------
    prms : ndarray, shape (9, B)
        Packed parameters (columns from :func:`pack`).
    """
    B = prms.shape[1]
    tI = np.empty((steps, _NST, B))
    for b in range(B):
        tS, tC, tI[:, :, b] = _tables(tau0, steps, np.ascontiguousarray(prms[:, b]))
    if B == 0:
        tS, tC, _ = _tables(tau0, steps, pack(SleighParams()))
    return tS, tC, tI


def poincare_batch(prms: np.ndarray, p0, z0, n: int, *, tau0: float = 0.0,
                   steps: int | None = None, keep: bool = True):
    """Iterate the map for a batch of orbits at once (the engine of charts and diagrams).

    Parameters
    ----------
    prms : ndarray, shape (9, B)
        Packed parameters, one column per orbit.
    p0, z0 : ndarray, shape (B,)
        Start in the ``(p, z)`` variables of eq 12 at ``tau0``.
    n : int
        Periods.
    steps : int, optional
        Runge-Kutta steps per period; default :func:`steps_for` of the batch.
    keep : bool
        Return every strobe point (else only the last).

    Returns
    -------
    points : ndarray, shape (n + 1, 2, B) if ``keep`` else (2, B)
        ``(p, z)`` at ``tau0 + 2*pi*k``; escaped orbits are frozen at their last value.
    alive : ndarray of bool, shape (B,)
        False for orbits that escaped.
    """
    prms = np.ascontiguousarray(prms, dtype=np.float64)
    B = prms.shape[1]
    p = np.array(p0, dtype=np.float64).reshape(B).copy()
    z = np.array(z0, dtype=np.float64).reshape(B).copy()
    alive = np.isfinite(p) & np.isfinite(z)
    steps = _steps_or_auto(steps, prms)
    tS, tC, tI = tables_batch(prms, tau0, steps)
    out = np.empty((n + 1, 2, B) if keep else (0, 2, B))
    _gen.map_pz(p, z, alive, int(n), tS, tC, tI, prms, out)
    return (out if keep else np.vstack([p, z])), alive


@nb.njit(cache=True)
def _trajectory_kernel(y0, periods, samples, tau0, steps, prm):
    per = steps // samples
    m = periods * samples + 1
    out = np.empty((m, 5))
    out[0, :] = y0
    tS, tC, tI = _tables(tau0, steps, prm)
    y = y0.copy()
    K = np.empty((_NST, 5))
    ytmp = np.empty(5)
    for i in range(1, m):
        k0 = ((i - 1) % samples) * per
        if not _advance(y, k0, per, tS, tC, tI, prm, MODE_CONF, K, ytmp):
            return out, i - 1
        out[i, :] = y
    return out, m - 1


def _tau0_check(tau0):
    if not math.isfinite(tau0):
        raise ValueError(f"--tau0 must be a finite number, got {tau0!r}")
    return float(tau0)


def _steps_check(steps, name="steps"):
    if int(steps) != steps or steps < 4:
        raise ValueError(f"--{name} must be an integer >= 4, got {steps!r}")
    return int(steps)


#: Largest ``h*rho`` (step times the friction's decay rate, see :func:`steps_for`).
H_RHO_MAX = 0.5


def damping_rate(params):
    """Largest decay rate ``rho`` of eq 12's friction terms over a period.

    ``max(nu1, (nu3 + nu1*mu**2*eps**2*sin**2)/(J + mu*(1-mu)*eps**2*sin**2))``, the
    diagonal of the Jacobian at ``p = 0`` (monotone in ``sin**2``, so an endpoint).

    Parameters
    ----------
    params : SleighParams or ndarray, shape (9,) or (9, B)
        Parameters, or packed parameters (:func:`pack`).

    Returns
    -------
    float or ndarray, shape (B,)
    """
    prm = pack(params) if isinstance(params, SleighParams) else np.asarray(params, dtype=float)
    me2 = (prm[_MU] * prm[_EPS]) ** 2
    c2 = prm[_MU] * (1.0 - prm[_MU]) * prm[_EPS] ** 2
    return np.maximum(np.maximum(prm[_NU1], prm[_NU3] / prm[_J]),
                      (prm[_NU3] + prm[_NU1] * me2) / (prm[_J] + c2))


def steps_for(params) -> int:
    """Runge-Kutta steps per period for eq 12: :data:`DEFAULT_STEPS`, or a multiple of it
    where strong friction makes the equations stiff.

    The fixed-step DOP853 scheme is stable for decay rates up to ``6.39/h`` and, for
    the 1e-9-per-period accuracy the package promises, needs ``h*rho <=``
    :data:`H_RHO_MAX`, ``rho`` the friction's largest decay rate over the period
    (:func:`damping_rate`).  Every preset of the paper has ``rho <= 1.71``, so 64
    steps (they hold up to ``rho = 5.09``); Fig 10a with ``nu1 = nu3 = 30``
    (``rho = 190``) needs 2432.  The state-dependent term ``D*p/J`` of the Jacobian
    is not included: it matters only for ``|p|`` in the tens and more.

    Parameters
    ----------
    params : SleighParams or ndarray, shape (9,) or (9, B)
        Parameters, or packed parameters (:func:`pack`), a column per orbit; for a
        batch the largest step count of its orbits.
    """
    prm = pack(params) if isinstance(params, SleighParams) else np.asarray(params, dtype=float)
    rho = float(np.max(damping_rate(prm.reshape(9, -1)), initial=0.0))
    k = max(1, math.ceil(2 * math.pi * rho / (H_RHO_MAX * DEFAULT_STEPS)))
    return DEFAULT_STEPS * k


def _steps_or_auto(steps, params):
    return steps_for(params) if steps is None else _steps_check(steps)


def _sc(tau):
    return np.sin(tau), np.cos(tau)


def velocities(tau, p, q, params: SleighParams):
    """Longitudinal velocity ``u`` and angular velocity ``w`` from ``(p, q)`` (eq 8).

    Parameters
    ----------
    tau, p, q : float or ndarray, broadcastable
        Phase and momenta.

    Returns
    -------
    u, w : ndarray, the broadcast shape
    """
    S, C = _sc(np.asarray(tau, dtype=float))
    mu, eps, s, J = params.mu, params.eps, params.s, params.J
    w = (q + p * mu * eps * S - mu * s * eps * C) / (J + mu * (1 - mu) * eps**2 * S**2)
    return p + w * mu * eps * S, w


def pq_to_z(tau, p, q, params: SleighParams):
    """``z = q + p*mu*eps*sin(tau)`` (the change of variables before eq 12)."""
    return q + p * params.mu * params.eps * np.sin(tau)


def z_to_pq(tau, p, z, params: SleighParams):
    """``q = z - p*mu*eps*sin(tau)``; inverse of :func:`pq_to_z`."""
    return z - p * params.mu * params.eps * np.sin(tau)


def rhs_z(tau: float, y, params: SleighParams) -> np.ndarray:
    """Right-hand side of eq 12.

    Parameters
    ----------
    tau : float
    y : array_like, shape (2,)
        ``[p, z]``.

    Returns
    -------
    ndarray, shape (2,)
        ``[dp/dtau, dz/dtau]``.
    """
    dy = np.empty(2)
    S = math.sin(tau)
    inv = 1.0 / (params.J + params.mu * (1 - params.mu) * params.eps**2 * S * S)
    _rhs(S, math.cos(tau), inv, np.asarray(y, dtype=float), dy, pack(params), MODE_PZ)
    return dy


def rhs_pq(tau: float, y, params: SleighParams) -> np.ndarray:
    """Right-hand side of eq 7, with ``u, w`` from eq 8.

    Parameters
    ----------
    tau : float
    y : array_like, shape (2,)
        ``[p, q]``.

    Returns
    -------
    ndarray, shape (2,)
        ``[dp/dtau, dq/dtau]``.
    """
    p, q = float(y[0]), float(y[1])
    u, w = velocities(tau, p, q, params)
    g = params.D * w + params.mu * params.eps * math.cos(tau)
    return np.array([g * w - params.nu1 * u, -g * u - params.nu3 * w])


def reaction_force(tau, p, q, params: SleighParams):
    """Normalised reaction force of the knife edge, eq 10a.

    ``F = u*w - eps*mu*(1 + w**2)*sin(tau) + D*dw/dtau``, with ``dw/dtau`` exact
    (differentiating eq 12's expression for ``w``).

    Parameters
    ----------
    tau, p, q : float or ndarray, broadcastable

    Returns
    -------
    ndarray, the broadcast shape
    """
    tau = np.asarray(tau, dtype=float)
    S, C = _sc(tau)
    mu, eps, s, J, D = params.mu, params.eps, params.s, params.J, params.D
    me = mu * eps
    z = pq_to_z(tau, p, q, params)
    den = J + mu * (1 - mu) * eps**2 * S**2
    w = (z - me * s * C) / den
    u = p + w * me * S
    zdot = -(D * p + params.nu3) * w - params.nu1 * u * me * S
    wdot = (zdot + me * s * S) / den - w * (2 * mu * (1 - mu) * eps**2 * S * C) / den
    return u * w - me * (1 + w**2) * S + D * wdot


def poincare_map(params: SleighParams, p0: float, q0: float, n: int, *, tau0: float = 0.0,
                 steps: int | None = None, on_escape: str = "raise") -> np.ndarray:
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
        Runge-Kutta steps per period; default :func:`steps_for`.
    on_escape : {"raise", "truncate"}
        What to do when ``|p|`` or ``|z|`` exceeds :data:`P_ESCAPE`: raise
        :class:`DivergenceError`, or return the points reached so far.

    Returns
    -------
    ndarray, shape (n + 1, 2)
        ``[p_k, q_k]`` for ``k = 0..n`` (fewer rows if truncated).
    """
    n = int(n)
    if n < 0:
        raise ValueError(f"--periods must be >= 0, got {n}")
    tau0 = _tau0_check(tau0)
    steps = _steps_or_auto(steps, params)
    z0 = float(pq_to_z(tau0, p0, q0, params))
    pts, alive = poincare_batch(pack(params)[:, None], [float(p0)], [z0], n, tau0=tau0,
                                steps=steps)
    out = pts[:, :, 0]
    reached = n
    if not alive[0]:
        bad = ~(np.abs(out) < P_ESCAPE).all(axis=1)
        reached = int(np.argmax(bad)) - 1
    out = out[: reached + 1]
    if reached < n or not np.isfinite(out).all():
        if on_escape == "raise":
            raise DivergenceError(
                f"trajectory escaped (|p| or |z| > {P_ESCAPE:g}) after {reached} periods; "
                "this regime grows without bound (e.g. the parametric case s = 0)")
    out[:, 1] = z_to_pq(tau0, out[:, 0], out[:, 1], params)
    return out


@dataclasses.dataclass
class Trajectory:
    """A reduced-model trajectory on a dense grid.

    Attributes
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


def trajectory(params: SleighParams, p0: float = 0.0, q0: float = 0.0, periods: int = 1, *,
               tau0: float = 0.0, samples: int = 16, steps: int | None = None,
               x0: float = 0.0, y0: float = 0.0, phi0: float = 0.0) -> Trajectory:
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
        Runge-Kutta steps per period; default :func:`steps_for`.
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
    periods = int(periods)
    if periods <= 0:
        raise ValueError(f"--periods must be > 0, got {periods}")
    tau0 = _tau0_check(tau0)
    steps = _steps_or_auto(steps, params)
    if samples < 2 or samples % 2 or steps % samples:
        raise ValueError(f"--samples must be even and divide steps={steps}, got {samples}")
    prm = pack(params)
    z0 = float(pq_to_z(tau0, p0, q0, params))
    Y0 = np.array([p0, z0, x0, y0, phi0], dtype=float)
    out, reached = _trajectory_kernel(Y0, periods, int(samples), tau0, steps, prm)
    if reached < out.shape[0] - 1 or not np.isfinite(out).all():
        raise DivergenceError(
            f"trajectory escaped (|p| or |z| > {P_ESCAPE:g}) at tau = "
            f"{tau0 + 2 * np.pi * reached / samples:.6g}; shorten --periods")
    tau = tau0 + 2 * np.pi * np.arange(out.shape[0]) / samples
    p = out[:, 0]
    q = z_to_pq(tau, p, out[:, 1], params)
    F = reaction_force(tau, p, q, params)
    return Trajectory(tau=tau, p=p, q=q, x=out[:, 2], y=out[:, 3], phi=out[:, 4], F=F,
                      poincare_p=p[::samples].copy(), poincare_q=q[::samples].copy())


# --- Section 2: averaging -------------------------------------------------------------


def averaged_rhs(p, params: SleighParams):
    """Right-hand side of the averaged equation 18, ``dp/dtau`` as a function of ``p``.

    Parameters
    ----------
    p : float or ndarray

    Returns
    -------
    float or ndarray, the shape of ``p``
    """
    mu, eps, s, D, J, nu1, nu3 = (params.mu, params.eps, params.s, params.D, params.J,
                                   params.nu1, params.nu3)
    g = D * p + nu3
    return -nu1 * p + 0.5 * mu**2 * eps**2 * (s - nu1 * p) * (D * s - J - (2 * D * p + nu3) * nu1) / (
        J**2 + g**2)


@nb.njit(cache=True)
def _averaged_kernel(p0, h, n, every, c):
    mu2e2, s, D, J, nu1, nu3 = c[0], c[1], c[2], c[3], c[4], c[5]
    out = np.empty(n // every + 1)
    out[0] = p0
    p = p0
    for i in range(n):
        k = np.empty(4)
        for st in range(4):
            pp = p
            if st == 1 or st == 2:
                pp = p + 0.5 * h * k[st - 1]
            elif st == 3:
                pp = p + h * k[2]
            g = D * pp + nu3
            k[st] = -nu1 * pp + 0.5 * mu2e2 * (s - nu1 * pp) * (D * s - J - (2 * D * pp + nu3) * nu1) / (
                J * J + g * g)
        p += h * (k[0] + 2 * k[1] + 2 * k[2] + k[3]) / 6.0
        if (i + 1) % every == 0:
            out[(i + 1) // every] = p
    return out


def integrate_averaged(params: SleighParams, tau, p0: float = 0.0) -> np.ndarray:
    """Integrate eq 18 from ``p(0) = p0`` and sample it at ``tau``.

    Classical RK4 with 16 steps per period of the drive; eq 18 varies on the
    slow scale ``1/nu1``, so this is converged to round-off.

    Parameters
    ----------
    tau : array_like, shape (m,)
        Non-negative, increasing times; each must be a multiple of ``2*pi/16``
        (as on the grids of :func:`trajectory`), otherwise the nearest is used.

    Returns
    -------
    ndarray, shape (m,)
    """
    tau = np.atleast_1d(np.asarray(tau, dtype=float))
    h = 2 * np.pi / 16
    idx = np.rint(tau / h).astype(np.int64)
    if (idx < 0).any() or (np.diff(idx) < 0).any():
        raise ValueError("tau must be non-negative and increasing")
    c = np.array([params.mu**2 * params.eps**2, params.s, params.D, params.J, params.nu1,
                  params.nu3])
    full = _averaged_kernel(float(p0), h, int(idx[-1]), 1, c)
    return full[idx]


def accelerating(params: SleighParams) -> bool:
    """Conditions 19: ``D > 0`` and ``s*(D*s - J) > 0``."""
    return bool(params.D > 0 and params.s * (params.D * params.s - params.J) > 0)


def steady_momentum(params: SleighParams) -> float:
    """Steady momentum of eq 22: the real root of ``p*J**2 + D**2*p**3 = K/nu1``.

    ``K = mu**2*eps**2*s*(D*s - J)/2``.  The cubic is monotonic, so the root is
    unique; it is computed in closed form (Cardano) and polished by Newton.

    Raises
    ------
    ValueError
        If ``nu1 == 0`` (no friction: the momentum grows without bound).
    """
    if params.nu1 <= 0:
        raise ValueError("--nu1 must be > 0 for a steady momentum (eq 22); without friction "
                         "p grows like tau**(1/3)")
    J2, D2 = params.J**2, params.D**2
    rhs = 0.5 * params.mu**2 * params.eps**2 * params.s * (params.D * params.s - params.J) / params.nu1
    if D2 == 0.0:
        return rhs / J2
    # depressed cubic p**3 + P*p - Q = 0
    P, Q = J2 / D2, rhs / D2
    disc = math.sqrt((Q / 2) ** 2 + (P / 3) ** 3)
    p = math.copysign(abs(Q / 2 + disc) ** (1 / 3), Q / 2 + disc) + \
        math.copysign(abs(Q / 2 - disc) ** (1 / 3), Q / 2 - disc)
    for _ in range(3):
        p -= (D2 * p**3 + J2 * p - rhs) / (3 * D2 * p**2 + J2)
    return p


def steady_asymptotes(params: SleighParams) -> dict[str, float]:
    """The two asymptotic laws of eq 22 and their crossover.

    Returns
    -------
    dict
        ``p_linear`` (``nu1**-1`` law, ``J**2`` term dominant), ``p_cuberoot``
        (``nu1**(-1/3)`` law, ``D**2`` term dominant) and ``nu1_crossover``
        ``= mu**2*eps**2*s*(D*s - J)*D/J**3``.
    """
    K = 0.5 * params.mu**2 * params.eps**2 * params.s * (params.D * params.s - params.J)
    nu1 = params.nu1
    out = {"nu1_crossover": 2 * K * params.D / params.J**3}
    out["p_linear"] = K / (params.J**2 * nu1) if nu1 > 0 else math.inf
    if params.D != 0 and nu1 > 0:
        out["p_cuberoot"] = math.copysign(abs(K / params.D**2) ** (1 / 3), K) * nu1 ** (-1 / 3)
    else:
        out["p_cuberoot"] = math.inf
    return out
