"""sleigh-mj: the Chaplygin sleigh with friction, MuJoCo against the paper's reduced model.

Public API
----------
SleighParams, PRESETS, preset
    Parameters (:mod:`sleigh_mj.params`).
reduced
    The paper's reduced equations (:mod:`sleigh_mj.reduced`).
"""

from . import reduced
from .params import PRESETS, SleighParams, preset

__all__ = ["SleighParams", "PRESETS", "preset", "reduced"]
__version__ = "0.1.0"
