"""The packed parameter layout shared by every compiled kernel, and its checks.

A kernel never sees a :class:`~sleigh_mj.params.SleighParams`: it reads a float64
array whose rows are the seven parameters of the paper followed by the two derived
ones of eq 7, ``D = a - mu*a + mu*s`` and ``J = I0 + a**2 + mu*(s**2 - a**2)``.
One orbit is a column, so a batch of ``B`` orbits is an array of shape ``(9, B)``.
The row numbers below are the only place the layout is written down; the kernel
generator (:mod:`.codegen`) emits them as literals.
"""

from __future__ import annotations

import numpy as np

from ...errors import ArgumentError
from ...params import SleighParams

__all__ = [
    "ROWS",
    "NPRM",
    "MU",
    "I0",
    "A",
    "S",
    "EPS",
    "NU1",
    "NU3",
    "D",
    "J",
    "pack",
    "pack_batch",
    "check_prms",
    "check_starts",
]

#: Names of the rows of a packed parameter array, in order.
ROWS = ("mu", "I0", "a", "s", "eps", "nu1", "nu3", "D", "J")
#: Number of rows.
NPRM = len(ROWS)
MU, I0, A, S, EPS, NU1, NU3, D, J = range(NPRM)


def pack(params: SleighParams) -> np.ndarray:
    """Pack one parameter set for the kernels.

    Parameters
    ----------
    params : SleighParams

    Returns
    -------
    ndarray, shape (9,)
        ``[mu, I0, a, s, eps, nu1, nu3, D, J]`` (:data:`ROWS`).
    """
    return np.array(params.as_tuple() + (params.D, params.J), dtype=np.float64)


def pack_batch(params) -> np.ndarray:
    """Pack many parameter sets, one column each.

    Parameters
    ----------
    params : sequence of SleighParams, length B

    Returns
    -------
    ndarray, shape (9, B)
    """
    params = list(params)
    if not params:
        return np.empty((NPRM, 0))
    return np.stack([pack(p) for p in params], axis=1)


def check_prms(prms, *, name: str = "prms") -> np.ndarray:
    """Check a packed parameter batch before any compiled code reads it.

    Parameters
    ----------
    prms : array_like, shape (9, B), or sequence of SleighParams
        Packed parameters (:func:`pack_batch`), one column per orbit.
    name : str
        The argument named in a refusal.

    Returns
    -------
    ndarray, shape (9, B), float64, C-contiguous
        An array the kernels may read without bounds checks: ``prms`` itself where it
        already is one (:func:`numpy.ascontiguousarray`), else a copy.

    Raises
    ------
    ArgumentError
        If the leading dimension is not 9, the array is not 2-D or not real, or an
        entry is not finite (a ``ValueError`` naming ``name``).
    """
    if isinstance(prms, (list, tuple)) and prms and isinstance(prms[0], SleighParams):
        prms = pack_batch(prms)
    a = np.asarray(prms)
    if a.dtype.kind not in "fiu":
        raise ArgumentError(name, f"{{arg}} must be a real array, got dtype {a.dtype}")
    if a.ndim != 2:
        raise ArgumentError(name, f"{{arg}} must have 2 dimensions (9, B), got shape {a.shape}")
    if a.shape[0] != NPRM:
        raise ArgumentError(
            name,
            f"leading dimension of {{arg}} must be {NPRM} "
            f"(rows {', '.join(ROWS)}), got shape {a.shape}",
        )
    a = np.ascontiguousarray(a, dtype=np.float64)
    if not np.isfinite(a).all():
        raise ArgumentError(name, "{arg} must be finite (pack it from SleighParams)")
    return a


def check_starts(x, B: int, *, name: str) -> np.ndarray:
    """One start value per orbit.

    Parameters
    ----------
    x : float or array_like, shape (B,)
        A scalar is repeated for every orbit.
    B : int
        Orbits in the batch.
    name : str
        The argument named in a refusal.

    Returns
    -------
    ndarray, shape (B,), float64 (a fresh copy, safe to advance in place)

    Raises
    ------
    ArgumentError
        If ``x`` is not real, or not a scalar or of shape ``(B,)`` (naming ``name``).
    """
    a = np.asarray(x)
    if a.dtype.kind not in "fiu":
        raise ArgumentError(name, f"{{arg}} must be real numbers, got dtype {a.dtype}")
    if a.ndim == 0:
        return np.full(B, float(a))
    if a.shape != (B,):
        raise ArgumentError(
            name, f"{{arg}} must have shape ({B},) (one per column of prms), got shape {a.shape}"
        )
    return np.array(a, dtype=np.float64)
