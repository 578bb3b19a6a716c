"""Eq 12 and its Jacobian, written once: the description every kernel is generated from.

The paper's reduced system in the ``(p, z)`` form (eq 12, ``z = q + p*mu*eps*sin(tau)``)
with the velocities of eq 8, the exact Jacobian for the tangent dynamics, the reaction
force of eq 10a and the configuration quadratures of eq 10.  Each entry is a pair
``(name, expression)`` in plain arithmetic over

* the state ``p, z`` (and ``phi`` for eq 10),
* ``S, C`` (``sin(tau)``, ``cos(tau)``) and ``I = 1/(J + c2*S**2)`` at the stage node,
* the per-orbit parameters of :data:`ORBIT` (``D, nu1, nu3, me, mse, c2``), themselves
  derived from the packed rows of :mod:`.layout`.

:mod:`.codegen` pastes these strings into the batched and single-orbit numba kernels
and into the NumPy evaluators of ``_generated.py``, so the compiled map, the tangent
dynamics, :func:`sleigh_mj.reduced.velocities` and :func:`sleigh_mj.reduced.reaction_force`
all evaluate the same arithmetic, operation for operation.  To add a term to eq 12,
edit it here and run ``python -m sleigh_mj.reduced.kernels.codegen``; ``tests/reduced/test_reduced.py``
fails until the generated file is current.  The order of the operations is part of
the description: the kernels' bit-for-bit reproducibility depends on it.
"""

from __future__ import annotations

__all__ = [
    "ORBIT",
    "INVERSE",
    "VELOCITIES",
    "RHS",
    "EQ7",
    "JACOBIAN",
    "DIVERGENCE",
    "FORCE",
    "CONFIGURATION",
    "Z_OF_Q",
    "Q_OF_Z",
]

#: Per-orbit constants, from the packed rows (names of :data:`.layout.ROWS`).
ORBIT = (
    ("me", "mu * eps"),
    ("mse", "me * s"),
    ("c2", "mu * (1.0 - mu) * eps * eps"),
)
#: ``I``, the inverse of eq 8's denominator at the node (tabulated once per period).
INVERSE = "1.0 / (J + c2 * S * S)"
#: Eq 8: angular velocity ``w`` and longitudinal velocity ``u`` from ``(p, z)``.
VELOCITIES = (
    ("w", "(z - mse * C) * I"),
    ("u", "p + w * me * S"),
)
#: Eq 12: ``dp/dtau``, ``dz/dtau``.
RHS = (
    ("dp", "(D * w + me * C) * w - nu1 * u"),
    ("dz", "-(D * p + nu3) * w - nu1 * u * me * S"),
)
#: Eq 7, the same flow in ``(p, q)``: ``dq/dtau`` (its ``dp/dtau = g*w - nu1*u`` is eq 12's).
EQ7 = (
    ("g", "D * w + me * C"),
    ("dq", "-g * u - nu3 * w"),
)
#: Exact Jacobian of eq 12 in ``(p, z)``: ``dw/dz = I``, ``du/dz = me*S*I``, ``du/dp = 1``.
JACOBIAN = (
    ("j11", "-nu1"),
    ("j12", "(2.0 * D * w + me * C - nu1 * me * S) * I"),
    ("j21", "-D * w - nu1 * me * S"),
    ("j22", "-(D * p + nu3 + nu1 * me * me * S * S) * I"),
)
#: Divergence of the flow (``q = z - p*me*S`` has unit Jacobian, so it is that of eq 7).
DIVERGENCE = "j11 + j22"
#: Eq 10a with ``dw/dtau`` exact (the derivative of eq 8's ``w`` along eq 12).
FORCE = (
    ("wdot", "(dz + mse * S) * I - w * (2.0 * c2 * S * C) * I"),
    ("F", "u * w - me * (1.0 + w * w) * S + D * wdot"),
)
#: Eq 10: velocity of R in the plane and the heading rate.
CONFIGURATION = (
    ("dx", "u * math.cos(phi)"),
    ("dy", "u * math.sin(phi)"),
    ("dphi", "w"),
)
#: The change of variables before eq 12 and its inverse.
Z_OF_Q = "q + p * me * S"
Q_OF_Z = "z - p * me * S"
