"""The compiled numerics of the reduced model: one owner for eq 12 and its kernels.

* :mod:`.layout`: the packed parameter rows (``MU ... J``), :func:`pack`,
  :func:`pack_batch` and the shape checks every batch entry point runs first;
* :mod:`.tableau`: the DOP853 tableau, from scipy's public class;
* :mod:`.policy`: the step policy (:func:`steps_for`) and the escape bound
  :data:`P_ESCAPE`;
* :mod:`.eq12`: eq 12, its Jacobian, eq 8 and eq 10a written once, as expressions;
* :mod:`.codegen`: writes ``_generated.py`` from that description (the batched map
  ``map_pz``, the tangent kernel ``tangent_pz``, the single-orbit ``rhs`` and
  ``tables``, and the NumPy ``flow``);
* :mod:`.stepper`: the single-orbit stepper and the stage tables of a batch.

Everything else in the package (``reduced``, ``chaos``, ``charts``, ...) reaches the
numerics through the names exported here.  :mod:`._cache` is imported first: the cached
functions' numba caches are keyed on all their sources together, so that a changed
kernel never runs stale machine code.
"""

from . import _cache  # noqa: F401  # (first: before any cached function is decorated)
from ._generated import (
    MODE_CONF,
    MODE_PZ,
    MODE_TANGENT,
    flow,
    inverse,
    map_pz,
    q_of_z,
    rhs,
    tangent_pz,
    z_of_q,
)
from .layout import (
    EPS,
    I0,
    MU,
    NPRM,
    NU1,
    NU3,
    ROWS,
    A,
    D,
    J,
    S,
    check_prms,
    check_starts,
    pack,
    pack_batch,
)
from .policy import (
    DEFAULT_STEPS,
    H_RHO_MAX,
    P_ESCAPE,
    check_count,
    check_finite,
    check_steps,
    check_tau0,
    damping_rate,
    resolve_steps,
    steps_for,
)
from .stepper import Batch, advance, prepare, stage_tables, tables, trajectory_conf
from .tableau import NST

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
    "NST",
    "MODE_PZ",
    "MODE_CONF",
    "MODE_TANGENT",
    "rhs",
    "map_pz",
    "tangent_pz",
    "flow",
    "inverse",
    "z_of_q",
    "q_of_z",
    "advance",
    "tables",
    "stage_tables",
    "trajectory_conf",
    "Batch",
    "prepare",
]
