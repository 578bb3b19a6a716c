"""The paper's reduced model, with no MuJoCo anywhere below it.

:mod:`.model` holds the stroboscopic map (eq 11), the trajectories and quadratures
(eq 10), the velocities (eq 8) and the reaction force (eq 10a), and its API is this
package's; :mod:`.averaging` the averaged equation (eqs 13-22); :mod:`.derivation` the
symbolic derivation of eqs 7-12 from the Lagrangian; :mod:`.kernels` the compiled
numerics (eq 12 written once, the kernels generated from it) every engine runs on.
"""

from . import kernels
from .model import *  # noqa: F403
from .model import __all__ as _model_all

__all__ = ["kernels", *_model_all]
