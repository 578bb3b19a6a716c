"""Chaos analysis of the reduced model: Lyapunov spectra and the convergence rule that
decides them, Kaplan-Yorke dimensions, monodromy and regimes (:mod:`.exponents`);
ensembles of starts and the attractors they reach (:mod:`.attractors`); orbit diagrams,
parameter charts and basins (:mod:`.charts`).

The package's API is that of :mod:`.exponents` and :mod:`.attractors`.  Nothing here
imports :mod:`sleigh_mj.fullbody`: full-body chart points come from the chart engine that
:mod:`.charts` reads by name (:data:`.charts.ENGINE_MODULES`).
"""

from .attractors import *  # noqa: F403
from .attractors import __all__ as _attractors_all
from .exponents import *  # noqa: F403
from .exponents import __all__ as _exponents_all

__all__ = [*_exponents_all, *_attractors_all]
