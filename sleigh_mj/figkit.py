"""Helpers of the figure scripts (``analysis/figNN_*.py``): style, saving, report rows.

The scripts import this module, never the runner :mod:`sleigh_mj.figures`, so the
runner can load them by path without a loop: :mod:`sleigh_mj.figures` imports
``figkit`` and the scripts, the scripts import ``figkit`` and the public API.
"""

from __future__ import annotations

import os

from .params import PARAM_SYMBOLS

__all__ = ["style", "save", "SYMBOL", "row", "verdict", "PROVENANCE"]

#: Axis symbols: the parameters' (:data:`sleigh_mj.params.PARAM_SYMBOLS`) and the state's.
SYMBOL = {
    **PARAM_SYMBOLS,
    "p": r"$p$",
    "q": r"$q$",
    "tau": r"$\tau$",
    "F": r"$F$",
    "x": r"$x$",
    "y": r"$y$",
}


def style():
    """The figures' common matplotlib style (headless Agg backend)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams.update(
        {
            "figure.dpi": 110,
            "savefig.dpi": 150,
            "font.size": 9,
            "axes.titlesize": 9,
            "axes.labelsize": 10,
            "legend.fontsize": 8,
            "axes.grid": True,
            "grid.alpha": 0.25,
            "lines.linewidth": 1.2,
        }
    )
    return plt


#: Text stored in every PNG's metadata (the command line; set by :func:`sleigh_mj.figures.run_figures`).
PROVENANCE = {"Description": ""}


def save(fig, out_dir: str, name: str) -> str:
    """Save ``fig`` as ``out_dir/name.png`` atomically (with :data:`PROVENANCE`) and close it."""
    from . import _io

    return _io.save_png(
        fig,
        os.path.join(out_dir, f"{name}.png"),
        description=PROVENANCE["Description"],
        bbox_inches="tight",
    )


def verdict(ok: bool | None, *, differs: bool = False) -> str:
    """``reproduced`` if ``ok``; else ``differs`` (numbers given) or ``not reproduced``."""
    if ok:
        return "reproduced"
    return "differs" if differs else "not reproduced"


def row(
    figure: str,
    claim: str,
    paper: str,
    computed: str,
    verdict: str,
    *,
    fullbody: str = "",
    conditions: str = "",
    value: float | None = None,
) -> dict:
    """One row of the reproduction report (``value``: the number tests check)."""
    return {
        "figure": figure,
        "claim": claim,
        "paper": paper,
        "computed": computed,
        "fullbody": fullbody,
        "verdict": verdict,
        "conditions": conditions,
        "value": value,
    }
