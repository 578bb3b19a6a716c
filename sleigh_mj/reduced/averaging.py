"""The averaging theory of Section 2: the averaged equation and the steady momentum.

Implements, in the paper's numbering:

* eq 18, the averaged equation for ``p`` (the result of eqs 13-17, derived again
  symbolically in :mod:`sleigh_mj.reduced.derivation`), its right-hand side
  (:func:`averaged_rhs`) and its integration (:func:`integrate_averaged`);
* conditions 19 for acceleration (:func:`accelerating`);
* eq 22, the steady momentum (:func:`steady_momentum`) with its two asymptotic laws
  ``nu1**-1`` and ``nu1**(-1/3)`` and their crossover (:func:`steady_asymptotes`).

Eq 18 is integrated with classical RK4 at ``16*k`` steps a period: ``k = 1`` (the
slow scale ``1/nu1``) unless friction makes it stiff; then, following the step policy of
eq 12 (:mod:`sleigh_mj.reduced.kernels.policy`), ``h*rho <= H_RHO_MAX`` with ``rho`` the larger of
eq 12's decay rate and the largest ``|d(dp/dtau)/dp|`` of eq 18 (:func:`averaged_rate`),
up to :data:`sleigh_mj.runtime.limits.MAX_STEPS` a period.  The run is streamed (only the
requested samples are kept) and stops at ``|p| >= P_ESCAPE`` (unbounded growth).

Nothing here integrates eq 12; the reduced model itself is :mod:`sleigh_mj.reduced`.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..errors import ArgumentError
from ..params import SleighParams
from ..runtime import limits
from . import kernels

__all__ = [
    "averaged_rhs",
    "averaged_rate",
    "averaged_steps",
    "integrate_averaged",
    "accelerating",
    "steady_momentum",
    "steady_asymptotes",
]


def averaged_rate(params: SleighParams) -> float:
    """Stiffness rate of eq 18: the largest ``|f'(p)|`` of its right-hand side ``f``.

    ``f`` is ``-nu1*p`` plus a rational term whose features lie within a few ``J/|D|`` of
    ``p = -nu3/D`` (the Lorentzian ``J**2 + (D*p + nu3)**2``); ``f'`` is evaluated in
    closed form on 401 points over ``+-64 J/|D|`` around it, and at ``p = 0``.

    Parameters
    ----------
    params : SleighParams

    Returns
    -------
    float
    """
    mu, eps, s, D, J, nu1, nu3 = (
        params.mu,
        params.eps,
        params.s,
        params.D,
        params.J,
        params.nu1,
        params.nu3,
    )
    c = 0.5 * mu**2 * eps**2
    A = D * s - J - nu3 * nu1
    if D != 0:
        p = np.append(-nu3 / D + (J / abs(D)) * np.linspace(-64, 64, 401), 0.0)
    else:
        p = np.array([0.0])
    N = (s - nu1 * p) * (A - 2 * D * nu1 * p)
    dN = -nu1 * (A - 2 * D * nu1 * p) - 2 * D * nu1 * (s - nu1 * p)
    Q = J**2 + (D * p + nu3) ** 2
    dQ = 2 * D * (D * p + nu3)
    d = -nu1 + c * (dN * Q - N * dQ) / Q**2
    return float(np.max(np.abs(d)))


def averaged_steps(params: SleighParams) -> int:
    """RK4 steps a period for eq 18: 16, or ``16*k`` where friction makes it stiff.

    ``k`` is the least with ``h*rho <= H_RHO_MAX``, ``rho`` the larger of eq 12's decay
    rate and :func:`averaged_rate`.

    Parameters
    ----------
    params : SleighParams

    Returns
    -------
    int

    Raises
    ------
    ArgumentError
        If that is more than :data:`sleigh_mj.runtime.limits.MAX_STEPS`, saying what it would need
        (a ``ValueError`` naming ``nu1/nu3``).
    """
    rho = max(float(kernels.damping_rate(params)), averaged_rate(params))
    need = 2 * math.pi * rho / (kernels.H_RHO_MAX * 16)
    if not need <= limits.MAX_STEPS // 16:
        raise ArgumentError(
            ("nu1", "nu3"),
            f"{{arg}}: eq 18 is this stiff (rate {rho:.3g} per unit tau): its "
            f"RK4 would need {16 * need:.3g} steps a period, more than the "
            f"limit {limits.MAX_STEPS}; lower {{arg0}} or {{arg1}}",
        )
    return 16 * max(1, math.ceil(need))


def averaged_rhs(p, params: SleighParams):
    """Right-hand side of the averaged equation 18, ``dp/dtau`` as a function of ``p``.

    Parameters
    ----------
    p : float or ndarray
    params : SleighParams

    Returns
    -------
    float or ndarray, the shape of ``p``
    """
    mu, eps, s, D, J, nu1, nu3 = (
        params.mu,
        params.eps,
        params.s,
        params.D,
        params.J,
        params.nu1,
        params.nu3,
    )
    g = D * p + nu3
    return -nu1 * p + 0.5 * mu**2 * eps**2 * (s - nu1 * p) * (
        D * s - J - (2 * D * p + nu3) * nu1
    ) / (J**2 + g**2)


@nb.njit(cache=True)
def _averaged_kernel(p, i, stop, h, idx, j, out, c, p_escape):
    """RK4 of eq 18 at step ``h`` from ``p`` after ``i`` steps on to ``stop`` steps;
    writes ``out[j] = p`` after ``idx[j]`` steps for the ``idx[j]`` (increasing) it passes.
    Returns ``(p, j)``: the state and the next sample to write; ``p`` is no longer below
    ``p_escape`` (or NaN) if eq 18 escaped, and then the caller fills the samples left."""
    mu2e2, s, D, J, nu1, nu3 = c[0], c[1], c[2], c[3], c[4], c[5]
    while j < idx.shape[0] and idx[j] == i:
        out[j] = p
        j += 1
    while i < stop:
        k = np.empty(4)
        for st in range(4):
            pp = p
            if st == 1 or st == 2:
                pp = p + 0.5 * h * k[st - 1]
            elif st == 3:
                pp = p + h * k[2]
            g = D * pp + nu3
            k[st] = -nu1 * pp + 0.5 * mu2e2 * (s - nu1 * pp) * (
                D * s - J - (2 * D * pp + nu3) * nu1
            ) / (J * J + g * g)
        p += h * (k[0] + 2 * k[1] + 2 * k[2] + k[3]) / 6.0
        i += 1
        if not abs(p) < p_escape:
            return p, j
        while j < idx.shape[0] and idx[j] == i:
            out[j] = p
            j += 1
    return p, j


def integrate_averaged(params: SleighParams, tau, p0: float = 0.0) -> np.ndarray:
    """Integrate eq 18 from ``p(0) = p0`` and sample it at ``tau``.

    Classical RK4 with :func:`averaged_steps` steps per period of the drive (16
    unless friction makes eq 18 stiff); eq 18 varies on the slow scale ``1/nu1``, so
    this is converged to round-off.  Only the samples are kept (memory does not grow
    with the length of the run).

    Parameters
    ----------
    params : SleighParams
    tau : array_like, shape (m,)
        Non-negative, increasing times; each must be a multiple of ``2*pi/16``
        (as on the grids of :func:`trajectory`), otherwise the nearest is used.
    p0 : float
        ``p`` at ``tau = 0``.

    Returns
    -------
    ndarray, shape (m,)
        ``p`` at ``tau``; ``+-inf`` after ``|p|`` passed ``P_ESCAPE`` (eq 18 growing
        without bound).

    Raises
    ------
    ArgumentError
        For bad ``tau`` or a run beyond the limits (:mod:`sleigh_mj.runtime.limits`); a
        ``ValueError`` naming ``tau`` (or ``nu1/nu3``, from :func:`averaged_steps`).
    """
    tau = np.atleast_1d(np.asarray(tau, dtype=float))
    if tau.size == 0 or not np.isfinite(tau).all():
        raise ArgumentError("tau", "{arg} must be finite, non-negative and increasing")
    steps = averaged_steps(params)
    sub = steps // 16
    limits.check_work(
        float(tau[-1]) / (2 * np.pi) * steps,
        names="tau",
        what="RK4 steps of eq 18",
        detail=f"{steps} a period",
    )
    idx = np.rint(tau / (2 * np.pi / 16)).astype(np.int64)
    if (idx < 0).any() or (np.diff(idx) < 0).any():
        raise ArgumentError("tau", "{arg} must be non-negative and increasing")
    c = np.array(
        [params.mu**2 * params.eps**2, params.s, params.D, params.J, params.nu1, params.nu3]
    )
    idx = idx * sub
    out = np.empty(idx.shape[0])
    # in segments of at most limits.STEP_SEGMENT steps (the same numbers: each step depends
    # only on p), so that a signal is handled within a segment
    p, j, done, h = float(p0), 0, 0, 2 * np.pi / steps
    while True:
        stop = min(int(idx[-1]), done + limits.STEP_SEGMENT)
        p, j = _averaged_kernel(p, done, stop, h, idx, j, out, c, kernels.P_ESCAPE)
        if not abs(p) < kernels.P_ESCAPE:
            out[j:] = math.copysign(math.inf, p) if p == p else math.nan
            return out
        if stop == idx[-1]:
            return out
        done = stop


def accelerating(params: SleighParams) -> bool:
    """Conditions 19: ``D > 0`` and ``s*(D*s - J) > 0``.

    Parameters
    ----------
    params : SleighParams

    Returns
    -------
    bool
        Whether both hold.
    """
    return bool(params.D > 0 and params.s * (params.D * params.s - params.J) > 0)


def steady_momentum(params: SleighParams) -> float:
    """Steady momentum of eq 22: the real root of ``p*J**2 + D**2*p**3 = K/nu1``.

    ``K = mu**2*eps**2*s*(D*s - J)/2``.  The cubic is monotonic, so the root is
    unique; it is computed in closed form (Cardano) and polished by Newton.

    Parameters
    ----------
    params : SleighParams

    Returns
    -------
    float
        The root (``K / (nu1 J**2)`` where ``D = 0``).

    Raises
    ------
    ArgumentError
        If ``nu1 == 0`` (no friction: the momentum grows without bound; a ``ValueError``
        naming ``nu1``).
    """
    if params.nu1 <= 0:
        raise ArgumentError(
            "nu1",
            "{arg} must be > 0 for a steady momentum (eq 22); without "
            "friction p grows like tau**(1/3)",
        )
    J2, D2 = params.J**2, params.D**2
    rhs = (
        0.5
        * params.mu**2
        * params.eps**2
        * params.s
        * (params.D * params.s - params.J)
        / params.nu1
    )
    if D2 == 0.0:
        return rhs / J2
    # depressed cubic p**3 + P*p - Q = 0
    P, Q = J2 / D2, rhs / D2
    disc = math.sqrt((Q / 2) ** 2 + (P / 3) ** 3)
    p = math.copysign(abs(Q / 2 + disc) ** (1 / 3), Q / 2 + disc) + math.copysign(
        abs(Q / 2 - disc) ** (1 / 3), Q / 2 - disc
    )
    for _ in range(3):
        p -= (D2 * p**3 + J2 * p - rhs) / (3 * D2 * p**2 + J2)
    return p


def steady_asymptotes(params: SleighParams) -> dict[str, float]:
    """The two asymptotic laws of eq 22 and their crossover.

    Parameters
    ----------
    params : SleighParams

    Returns
    -------
    dict
        ``p_linear`` (``nu1**-1`` law, ``J**2`` term dominant), ``p_cuberoot``
        (``nu1**(-1/3)`` law, ``D**2`` term dominant) and ``nu1_crossover``
        ``= mu**2*eps**2*s*(D*s - J)*D/J**3``; a law is ``inf`` where ``nu1 = 0`` (and
        ``p_cuberoot`` where ``D = 0``).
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
