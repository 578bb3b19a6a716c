"""Runner of the paper's figure scripts (``analysis/figNN_*.py``) and the reproduction report.

Each script is thin: constants at the top, the public API of :mod:`sleigh_mj` only,
and a ``main(out_dir, *, quick=False, workers=None)`` that writes its PNG into
``out_dir`` and returns the rows of the report it can fill: one per quantitative
claim of the paper, with the paper's value, the computed value, the full-body
value where there is one, and a verdict (``reproduced``, ``differs`` or ``not
reproduced``).  This module finds the scripts, runs them and writes
``reproduction_report.md``; the scripts' own helpers (style, saving, rows) are in
:mod:`sleigh_mj.figkit`, which the scripts import instead of this runner.
"""

from __future__ import annotations

import contextlib
import datetime
import importlib.util
import os
import time

from . import figkit
from .errors import ArgumentError

__all__ = ["FIGURES", "EXTRAS", "run_figures", "analysis_dir"]


FIGURES = [f"fig{n:02d}" for n in range(2, 14)]
#: Scripts beyond the paper's figures, run after them (``analysis/<name>.py``).
EXTRAS = ["realizations", "scrutiny_fig11b"]


def analysis_dir() -> str:
    """The ``analysis/`` folder of the source checkout."""
    d = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "analysis")
    if not os.path.isdir(d):
        raise ValueError(
            "analysis/ not found beside the package: install from a source "
            "checkout with `pip install -e .`"
        )
    return d


def _load(name: str):
    d = analysis_dir()
    files = [
        f
        for f in os.listdir(d)
        if f.endswith(".py") and (f.startswith(name + "_") or f == name + ".py")
    ]
    if not files:
        raise ArgumentError("only", f"{{arg}}: no script analysis/{name}_*.py")
    spec = importlib.util.spec_from_file_location(f"analysis_{name}", os.path.join(d, files[0]))
    assert spec is not None and spec.loader is not None  # a .py file always has a loader
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def run_figures(
    out_dir: str,
    *,
    only=None,
    quick: bool = False,
    workers=None,
    scheduler: str | None = None,
    quiet: bool = True,
    command: str = "",
    scrutiny: bool = False,
) -> dict:
    """Run the figure scripts and write ``out_dir/reproduction_report.md``.

    With ``scrutiny`` every claim of the figures run is also scrutinized
    (:func:`sleigh_mj.scrutiny.scrutinize`, its result in ``out_dir/scrutiny/NAME.json``,
    resumable; :data:`SCRUTINY_SAMPLES` points, fewer in ``quick``), and the report gets
    three more columns: the robustness share, fragile or not, and where a failing claim
    holds.

    ``workers`` and ``scheduler`` say where the figures' sweeps run (see
    :func:`executor.executor`); with a scheduler (or ``SLEIGH_MJ_SCHEDULER``) one
    Dask client (and ``LocalCluster`` for ``local:N``) serves every figure.

    Returns
    -------
    dict
        ``pngs`` (paths), ``rows`` (the report's rows), ``report`` (its path),
        ``seconds`` (per figure, and ``scrutiny``), ``scrutiny`` (claim name -> result;
        empty without ``scrutiny``).
    """
    from . import _io
    from . import executor as _executor

    _io.check_writable(out_dir, "out_dir", directory=True)
    if os.path.isdir(os.path.join(out_dir, "reproduction_report.md")):  # before any figure
        raise ArgumentError(
            "out_dir",
            f"{{arg}} {os.fspath(out_dir)!r}: reproduction_report.md "
            "there is a folder; remove it or choose another {arg}",
        )
    names = list(only) if only else FIGURES + EXTRAS
    for n in names:
        if n not in FIGURES + EXTRAS:
            raise ArgumentError(
                "only", f"{{arg}} must name figures among {', '.join(FIGURES + EXTRAS)}, got {n!r}"
            )
    # the scheduler given, else SLEIGH_MJ_SCHEDULER (each named as such in its errors)
    sched = _executor.check_scheduler(scheduler)
    _executor.check_workers(workers)
    mods = {n: _load(n) for n in names}
    os.makedirs(out_dir, exist_ok=True)
    figkit.PROVENANCE["Description"] = f"made by: {command}" + (" (quick)" if quick else "")
    rows, pngs, secs = [], [], {}
    with (
        _executor.session(scheduler=scheduler) if sched else contextlib.nullcontext(),
        _io.progress(len(names), desc="figures", quiet=quiet) as bar,
    ):
        for n in names:
            t = time.perf_counter()
            res = mods[n].main(out_dir, quick=quick, workers=workers)
            secs[n] = time.perf_counter() - t
            pngs.append(res["png"])
            rows.extend(res["rows"])
            bar.update()
        if scrutiny:
            t = time.perf_counter()
            found = _scrutinize(out_dir, names, quick=quick, workers=workers, command=command)
            secs["scrutiny"] = time.perf_counter() - t
        else:
            found = {}
    report = os.path.join(out_dir, "reproduction_report.md")
    _write_report(report, rows, secs, quick=quick, command=command, scrutiny=found)
    return {"pngs": pngs, "rows": rows, "report": report, "seconds": secs, "scrutiny": found}


#: Latin-hypercube points of each claim's neighbourhood in the report (``quick``: 16).
SCRUTINY_SAMPLES = 64


def _scrutinize(out_dir, names, *, quick, workers, command) -> dict:
    from . import claims, scrutiny

    folder = os.path.join(out_dir, "scrutiny")
    os.makedirs(folder, exist_ok=True)
    todo = [c for c in claims.CLAIMS.values() if c.figure in names]
    found = {}
    for c in todo:
        found[c.name] = scrutiny.scrutinize(
            c,
            samples=16 if quick else SCRUTINY_SAMPLES,
            out=os.path.join(folder, f"{c.name}.json"),
            workers=workers,
            command=command,
        )
    return found


def _scrutiny_cells(row, found) -> list[str]:
    """The three scrutiny cells of a row: robustness, fragile, where a failing claim holds."""
    from . import scrutiny

    mine = [r for r in found.values() if r["figure"] == row["figure"] and r["text"] == row["claim"]]
    if not mine:
        return ["-", "-", "-"]
    worst = min(mine, key=lambda r: r["robustness"]["share"])
    rob = worst["robustness"]
    share = f"{rob['share']:.0%} +- {rob['stderr']:.0%}" + (
        f" of {rob['samples']}"
        if len(mine) == 1
        else f" (lowest of {len(mine)} claims: {worst['claim']})"
    )
    fragile = [r["claim"] for r in mine if r["fragile"]]
    frag = (
        ("yes: " + ", ".join(fragile))
        if len(mine) > 1 and fragile
        else ("yes" if fragile else "no")
    )
    where = []
    for r in mine:
        if r["verdict"] == "reproduced":
            continue
        bits = []
        if r.get("nearest_holding") is not None:
            bits.append(scrutiny.holding_text(r))
        if r.get("hypotheses"):
            bits.append(scrutiny.hypotheses_text(r["hypotheses"]))
        if r.get("open_parameter"):
            bits.append(scrutiny.open_parameter_text(r["open_parameter"]))
        where.append(f"{r['claim']}: " + ("; ".join(bits) if bits else "no search"))
    return [share, frag, " / ".join(where) or "-"]


def _write_report(path, rows, secs, *, quick, command, scrutiny=None):
    counts = {}
    for r in rows:
        counts[r["verdict"]] = counts.get(r["verdict"], 0) + 1
    lines = [
        "# Reproduction report",
        "",
        "Bizyaev, Borisov, Kuznetsov: *The Chaplygin sleigh with friction moving due to "
        "periodic oscillations of an internal mass*, checked by sleigh-mj.",
        "",
        f"- made: {datetime.datetime.now().isoformat(timespec='seconds')}",
        f"- command: `{command}`",
        f"- resolution: {'quick (coarse grids, short runs)' if quick else 'paper quality'}",
        "- verdicts: " + ", ".join(f"{k}: {v}" for k, v in sorted(counts.items())),
        "- time per figure: " + ", ".join(f"{k} {v:.0f} s" for k, v in secs.items()),
        "",
    ]
    head = (
        "| figure | claim | paper | computed (reduced model) | full body (MuJoCo) | "
        "verdict | parameters, initial conditions |"
    )
    if scrutiny:
        first = next(iter(scrutiny.values()))["settings"]
        lines[-1:-1] = [
            "- scrutiny: each claim's test on a Latin hypercube of "
            f"{first['samples']} points within {first['radius']:.0%} of its parameters "
            "(0.01 where a parameter is 0); robustness: the share with the same verdict, "
            "+- its binomial error; fragile: holds but flips on more than a third; for "
            "failing claims the nearest point where the claim holds and the misprint "
            "hypotheses (`sleigh-mj scrutinize --claim NAME`; results in `scrutiny/`)",
        ]
        head += " robustness | fragile | where a failing claim holds |"
    lines += [head, "|" + " --- |" * (head.count("|") - 1)]
    for r in rows:
        cells = [
            r["figure"],
            r["claim"],
            r["paper"],
            r["computed"],
            r["fullbody"] or "-",
            f"**{r['verdict']}**",
            r["conditions"],
        ]
        if scrutiny:
            cells += _scrutiny_cells(r, scrutiny)
        lines.append(
            "| " + " | ".join(str(c).replace("|", "\\|").replace("\n", " ") for c in cells) + " |"
        )
    lines.append("")
    from . import _io

    _io.write_text(path, "\n".join(lines))
