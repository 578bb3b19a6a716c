"""Helpers of the figure scripts (``analysis/figNN_*.py``): style, saving, report rows.

The scripts import this module, never the runner :mod:`sleigh_mj.report.figures`, so the
runner can load them by path without a loop: :mod:`sleigh_mj.report.figures` imports
``figkit`` and the scripts, the scripts import ``figkit`` and the public API.

A row's verdict is one of :data:`VERDICTS`: :func:`verdict` gives the three that decide
(``reproduced``, ``differs``, ``not reproduced``); a claim that a script's ``--quick``
settings cannot decide (too few periods, too coarse a grid) gets
:data:`INCONCLUSIVE` through ``row(..., inconclusive=reason)``, which keeps the reason
and the verdict the quick numbers alone would give, and the report counts it apart.
"""

from __future__ import annotations

import os

from ..params import PARAM_SYMBOLS

__all__ = [
    "style",
    "save",
    "SYMBOL",
    "row",
    "verdict",
    "PROVENANCE",
    "INCONCLUSIVE",
    "DECIDED",
    "VERDICTS",
]

#: The verdict of a claim that the ``--quick`` settings cannot decide (``row(inconclusive=)``).
INCONCLUSIVE = "inconclusive at quick resolution"
#: The verdicts that decide a claim (:func:`verdict`'s).
DECIDED = ("reproduced", "differs", "not reproduced")
#: Every verdict a report row can have, in the reports' order.
VERDICTS = DECIDED + (INCONCLUSIVE,)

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
    """The figures' common matplotlib style (headless Agg backend).

    Returns
    -------
    module
        :mod:`matplotlib.pyplot`, its ``rcParams`` updated.
    """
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


#: Text stored in every PNG's metadata (the command line; set by :func:`sleigh_mj.report.figures.run_figures`).
PROVENANCE = {"Description": ""}


def save(fig, out_dir: str, name: str) -> str:
    """Save ``fig`` as ``out_dir/name.png`` atomically (with :data:`PROVENANCE`) and close it.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    out_dir : str
        The folder (created if missing).
    name : str
        The file's name without ``.png``.

    Returns
    -------
    str
        The path written.
    """
    from ..runtime import io as _io

    return _io.save_png(
        fig,
        os.path.join(out_dir, f"{name}.png"),
        description=PROVENANCE["Description"],
        bbox_inches="tight",
    )


def verdict(ok: bool | None, *, differs: bool = False) -> str:
    """``reproduced`` if ``ok``; else ``differs`` (numbers given) or ``not reproduced``.

    Parameters
    ----------
    ok : bool or None
        Whether the claim holds (None counts as False).
    differs : bool
        The numbers are there but differ from the paper's.

    Returns
    -------
    str
        One of :data:`DECIDED`.
    """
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
    inconclusive: str = "",
) -> dict:
    """One row of the reproduction report.

    Parameters
    ----------
    figure, claim, paper, computed, fullbody, conditions : str
        The report's cells: the script's name, the paper's claim, the paper's value,
        the reduced model's value, the full body's (empty: none) and the parameters
        and initial conditions.
    verdict : str
        What the numbers computed give, one of :data:`DECIDED` (see :func:`verdict`).
    value : float, optional
        The number the tests check.
    inconclusive : str
        Empty (the default) where the run decides the claim. Otherwise why the run's
        settings cannot decide it (only ever passed in ``--quick``, e.g.
        ``"a 5-period sweep leaves 1 point above MuJoCo's floor; the full run fits
        9"``): the row's verdict becomes :data:`INCONCLUSIVE`, its ``reason`` this text
        and its ``quick_verdict`` the ``verdict`` given.

    Returns
    -------
    dict
        The keys above, plus ``reason`` and ``quick_verdict`` (empty where decided).

    Raises
    ------
    ValueError
        ``verdict`` not one of :data:`DECIDED`, or ``inconclusive`` not a string.
    """
    if verdict not in DECIDED:
        raise ValueError(
            f"verdict must be one of {', '.join(DECIDED)} (an undecided claim passes "
            f"inconclusive=REASON), got {verdict!r}"
        )
    if not isinstance(inconclusive, str):
        raise ValueError(
            f"inconclusive must be the reason (a string; empty: decided), got {inconclusive!r}"
        )
    reason = inconclusive.strip()
    return {
        "figure": figure,
        "claim": claim,
        "paper": paper,
        "computed": computed,
        "fullbody": fullbody,
        "verdict": INCONCLUSIVE if reason else verdict,
        "conditions": conditions,
        "value": value,
        "reason": reason,
        "quick_verdict": verdict if reason else "",
    }
