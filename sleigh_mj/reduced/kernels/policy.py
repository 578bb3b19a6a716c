"""Step policy and escape bound of the reduced-model kernels.

Every trajectory of eq 12 is integrated at a fixed step ``h = 2*pi/steps`` so that
the strobe instants of the map (eq 11) are hit exactly.  ``steps`` is
:data:`DEFAULT_STEPS` unless the friction terms of eq 12 make the equations stiff;
then it rises to keep ``h*rho <= H_RHO_MAX``, ``rho`` the friction's largest decay
rate (:func:`damping_rate`), up to :data:`~sleigh_mj.runtime.limits.MAX_STEPS`: a stiffer case
is refused, saying how many steps it would need.  An orbit whose ``|p|`` or ``|z|`` passes
:data:`P_ESCAPE` has escaped (unbounded growth) and is frozen by the kernels.
"""

from __future__ import annotations

import math

import numpy as np

from ...errors import ArgumentError
from ...params import SleighParams
from ...runtime.limits import MAX_STEPS
from .layout import EPS, MU, NPRM, NU1, NU3, J, pack

__all__ = [
    "DEFAULT_STEPS",
    "H_RHO_MAX",
    "P_ESCAPE",
    "damping_rate",
    "steps_for",
    "check_steps",
    "check_count",
    "check_finite",
    "check_tau0",
    "resolve_steps",
]

#: Runge-Kutta steps per period of the drive unless friction is stiff (:func:`steps_for`).
DEFAULT_STEPS = 64
#: Largest ``h*rho`` (step times the friction's decay rate, see :func:`steps_for`).
H_RHO_MAX = 0.5
#: ``|p|`` or ``|z|`` beyond which a trajectory counts as escaped (unbounded growth).
P_ESCAPE = 1e8


def _packed(params) -> np.ndarray:
    if isinstance(params, SleighParams):
        return pack(params)
    return np.asarray(params, dtype=float)


def damping_rate(params):
    """Largest decay rate ``rho`` of eq 12's friction terms over a period.

    ``max(nu1, (nu3 + nu1*mu**2*eps**2*sin**2)/(J + mu*(1-mu)*eps**2*sin**2))``, the
    diagonal of the Jacobian at ``p = 0`` (monotone in ``sin**2``, so an endpoint).

    Parameters
    ----------
    params : SleighParams or ndarray, shape (9,) or (9, B)
        Parameters, or packed parameters (:func:`~.layout.pack`).

    Returns
    -------
    float or ndarray, shape (B,)
    """
    prm = _packed(params)
    me2 = (prm[MU] * prm[EPS]) ** 2
    c2 = prm[MU] * (1.0 - prm[MU]) * prm[EPS] ** 2
    return np.maximum(
        np.maximum(prm[NU1], prm[NU3] / prm[J]), (prm[NU3] + prm[NU1] * me2) / (prm[J] + c2)
    )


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
        Parameters, or packed parameters, a column per orbit; for a batch the
        largest step count of its orbits.

    Returns
    -------
    int

    Raises
    ------
    ArgumentError
        If the friction needs more than :data:`~sleigh_mj.runtime.limits.MAX_STEPS` steps a
        period (a decay rate above about 5200); the message names ``nu1/nu3`` and says
        how many.
    """
    prm = _packed(params)
    rho = float(np.max(damping_rate(prm.reshape(NPRM, -1)), initial=0.0))
    need = 2 * math.pi * rho / (H_RHO_MAX * DEFAULT_STEPS)
    if not need <= MAX_STEPS // DEFAULT_STEPS:
        raise ArgumentError(
            ("nu1", "nu3"),
            f"{{arg}}: friction this strong (decay rate {rho:.3g} per unit "
            f"tau) needs {DEFAULT_STEPS * need:.3g} Runge-Kutta steps a period, "
            f"more than the limit {MAX_STEPS}; lower {{arg0}} or {{arg1}} "
            "(or raise I0, a, s)",
        )
    k = max(1, math.ceil(need))
    return DEFAULT_STEPS * k


def _arg(name: str) -> str:
    """A Python argument's name (``"lyap-periods"`` from an older caller: ``lyap_periods``)."""
    return name.replace("-", "_")


def check_steps(steps, name: str = "steps") -> int:
    """``steps`` as an int, or :class:`~sleigh_mj.errors.ArgumentError` naming the argument
    ``name`` unless it is an integer in ``4..MAX_STEPS``.

    Parameters
    ----------
    steps : int
        Runge-Kutta steps a period.
    name : str
        The argument named in a refusal (``-`` read as ``_``).

    Returns
    -------
    int

    Raises
    ------
    ArgumentError
        Unless ``steps`` is an integer in ``4..MAX_STEPS``.
    """
    try:
        ok = int(steps) == steps and 4 <= steps <= MAX_STEPS
    except (TypeError, ValueError, OverflowError):
        ok = False
    if not ok:
        raise ArgumentError(
            _arg(name), f"{{arg}} must be an integer in 4..{MAX_STEPS}, got {steps!r}"
        )
    return int(steps)


def check_tau0(tau0) -> float:
    """``tau0`` as a float, or :class:`~sleigh_mj.errors.ArgumentError` naming ``tau0``
    unless it is finite.

    Parameters
    ----------
    tau0 : float
        The start time.

    Returns
    -------
    float

    Raises
    ------
    ArgumentError
        If ``tau0`` is not a finite real number (a string or None included).
    """
    try:
        ok = math.isfinite(tau0)
    except TypeError:
        ok = False
    if not ok:
        raise ArgumentError("tau0", f"{{arg}} must be a finite number, got {tau0!r}")
    return float(tau0)


def check_count(n, lo: int, name: str) -> int:
    """``n`` as an int, or :class:`~sleigh_mj.errors.ArgumentError` naming the argument
    ``name`` (``-`` read as ``_``) unless it is an integer >= ``lo``.

    Parameters
    ----------
    n : int
        The count.
    lo : int
        Its least value.
    name : str
        The argument named in a refusal.

    Returns
    -------
    int

    Raises
    ------
    ArgumentError
        Unless ``n`` is an integer >= ``lo``.
    """
    try:
        ok = int(n) == n and n >= lo
    except (TypeError, ValueError, OverflowError):
        ok = False
    if not ok:
        raise ArgumentError(_arg(name), f"{{arg}} must be an integer >= {lo}, got {n!r}")
    return int(n)


def check_finite(v, name: str) -> float:
    """``v`` as a float, or :class:`~sleigh_mj.errors.ArgumentError` naming the argument
    ``name`` unless it is a finite real number (a start ``p0`` of NaN is no orbit).

    Parameters
    ----------
    v : float
    name : str
        The argument named in a refusal (``-`` read as ``_``).

    Returns
    -------
    float

    Raises
    ------
    ArgumentError
        Unless ``v`` is a finite real number (a bool is refused).
    """
    try:
        x = float(v)
        ok = math.isfinite(x) and not isinstance(v, bool)
    except (TypeError, ValueError, OverflowError):
        ok = False
    if not ok:
        raise ArgumentError(_arg(name), f"{{arg}} must be a finite number, got {v!r}")
    return x


def resolve_steps(steps, params) -> int:
    """``steps`` checked, or :func:`steps_for` of ``params`` when it is None.

    Parameters
    ----------
    steps : int or None
        Runge-Kutta steps a period (:func:`check_steps`).
    params : SleighParams or ndarray, shape (9,) or (9, B)
        As :func:`steps_for`.

    Returns
    -------
    int

    Raises
    ------
    ArgumentError
        As :func:`check_steps` or :func:`steps_for`.
    """
    return steps_for(params) if steps is None else check_steps(steps)
