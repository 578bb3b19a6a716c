"""The full body: the sleigh simulated by MuJoCo.

:mod:`.simulation` the one simulation type every realization is read through;
:mod:`.ideal` the reference model (``models/sleigh.xml``) whose knife edge and drive a
compiled callback imposes exactly, and its API is this package's (loaded on first use); :mod:`.knives` the
physical realizations (damper, skate, wheel, yoke) and the factory; :mod:`.crossval`
point-by-point validation; :mod:`.estimator` the two-trajectory exponent;
:mod:`.statistics` the attractor statistics against the reduced model;
:mod:`.charts` full-body chart points; :mod:`.user` a user's own MJCF sleigh read as the
paper's; :mod:`.render` offscreen video, the only module that touches OpenGL.
"""

#: The reference model's API (:mod:`.ideal`'s ``__all__``; tests/test_architecture.py checks
#: the two agree), loaded on first use: importing :mod:`.render` must not import MuJoCo
#: before it has chosen the OpenGL backend.
__all__ = [
    "SleighModel",
    "SleighSim",
    "MODEL_DIR",
    "MuJoCoWarning",
    "ConstraintLost",
    "check_health",
    "check_params",
    "mujoco_warnings",
    "install_constraint",
    "uninstall_constraint",
]


def __getattr__(name):
    if name in __all__:
        from . import ideal

        return getattr(ideal, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
