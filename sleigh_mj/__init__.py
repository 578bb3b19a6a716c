"""sleigh-mj: the Chaplygin sleigh with friction, MuJoCo against the paper's reduced model.

Public API
----------
SleighParams, PRESETS, preset
    Parameters, the single source of truth (:mod:`sleigh_mj.params`).
reduced, averaging
    The paper's reduced equations: eqs 7-12, the map (11), quadratures (10),
    reaction force (10a); the averaged equation (18) and steady momentum (22).
kernels
    The compiled numerics every engine above runs on: packed layout, step policy,
    eq 12 written once and the kernels generated from it.
chaos, charts
    Lyapunov spectra, Kaplan-Yorke, monodromy, classification; orbit diagrams and
    parameter charts.
fullbody, crossval, statistics
    The MuJoCo model with the knife edge; point-by-point and statistical
    comparison with the reduced model.
claims, scrutiny
    The paper's claims as tests over parameter points; their robustness, the nearest
    point where a failing claim holds, misprint hypotheses.
render, derivation, figures, figkit
    Offscreen videos; the symbolic derivation; the paper's figures and report, and
    the helpers the figure scripts use.

Submodules that need MuJoCo are imported on first use, so ``import sleigh_mj``
stays light and rendering can still choose its OpenGL backend.
"""

import importlib

from . import reduced
from .params import PRESETS, SleighParams, preset
from .reduced import averaging, kernels

__all__ = [
    "SleighParams",
    "PRESETS",
    "preset",
    "kernels",
    "reduced",
    "averaging",
    "chaos",
    "charts",
    "fullbody",
    "crossval",
    "statistics",
    "claims",
    "scrutiny",
    "render",
    "derivation",
    "figures",
    "figkit",
]
__version__ = "0.1.0"

#: The short names of the public modules (``sleigh_mj.knives`` is
#: ``sleigh_mj.fullbody.knives``), as the docs and scripts import them.
ALIASES = {
    "chaos": "chaos",
    "charts": "chaos.charts",
    "fullbody": "fullbody",
    "simulation": "fullbody.simulation",
    "knives": "fullbody.knives",
    "crossval": "fullbody.crossval",
    "estimator": "fullbody.estimator",
    "statistics": "fullbody.statistics",
    "render": "fullbody.render",
    "user": "fullbody.user",
    "claims": "claims",
    "scrutiny": "claims.scrutiny",
    "sensitivity": "claims.sensitivity",
    "derivation": "reduced.derivation",
    "figures": "report.figures",
    "figkit": "report.figkit",
    "executor": "runtime.executor",
    "store": "runtime.store",
    "limits": "runtime.limits",
    "bench": "bench",
    "cli": "cli",
}


def _submodules() -> list[str]:
    """The package's public submodules (every module or subpackage not named ``_...``)."""
    import pkgutil

    return sorted(m.name for m in pkgutil.iter_modules(__path__) if not m.name.startswith("_"))


def __getattr__(name):
    # every public submodule on first use (``sleigh_mj.fullbody.knives``), not only those of __all__
    if name in ALIASES:
        return importlib.import_module(f"{__name__}.{ALIASES[name]}")
    if not name.startswith("_") and name in _submodules():
        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted({*globals(), *_submodules(), *ALIASES})
