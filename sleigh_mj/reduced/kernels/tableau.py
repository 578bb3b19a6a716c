"""The Runge-Kutta tableau of every kernel: Dormand and Prince's DOP853, 8th order.

Taken from scipy's public :class:`scipy.integrate.DOP853` class (its ``A``, ``B``,
``C``); the kernels use the 12 stages of the 8th-order solution at a fixed step,
with no error estimate (``E3``, ``E5`` are not needed).
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import DOP853

__all__ = ["A", "B", "C", "NST"]

#: Stages of the 8th-order solution.
NST = 12
#: Stage coefficients, shape (12, 12), lower triangular.
A = np.ascontiguousarray(DOP853.A[:NST, :NST], dtype=np.float64)
#: Weights of the solution, shape (12,).
B = np.ascontiguousarray(DOP853.B, dtype=np.float64)
#: Nodes, shape (12,).
C = np.ascontiguousarray(DOP853.C[:NST], dtype=np.float64)
