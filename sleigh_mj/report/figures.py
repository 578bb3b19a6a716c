"""Runner of the paper's figure scripts (``analysis/figNN_*.py``) and the reproduction report.

Each script is thin: constants at the top, the public API of :mod:`sleigh_mj` only,
and a ``main(out_dir, *, quick=False, workers=None)`` that writes its PNG into
``out_dir`` and returns the rows of the report it can fill: one per quantitative
claim of the paper, with the paper's value, the computed value, the full-body
value where there is one, and a verdict (``reproduced``, ``differs`` or ``not
reproduced``; in ``--quick``, ``inconclusive at quick resolution`` with its reason where
the quick settings cannot decide the claim: :func:`sleigh_mj.report.figkit.row`).  This module
finds the scripts, runs them and writes ``reproduction_report.md`` and, from the same
rows and header, ``reproduction_report.html`` (:mod:`sleigh_mj.report.html`: the figures
beside their claims, verdicts coloured and filterable, links to the ``.npz`` results);
both count the inconclusive rows apart from the decided ones.  The scripts' own helpers
(style, saving, rows) are in :mod:`sleigh_mj.report.figkit`, which the scripts import instead of
this runner.
"""

from __future__ import annotations

import contextlib
import datetime
import importlib.util
import os
import re
import shlex
import time

from ..errors import ArgumentError
from ..runtime import io as _io
from . import figkit

__all__ = ["FIGURES", "EXTRAS", "run_figures", "write_reports", "analysis_dir"]


FIGURES = [f"fig{n:02d}" for n in range(2, 14)]
#: Scripts beyond the paper's figures, run after them (``analysis/<name>.py``).
EXTRAS = ["realizations", "scrutiny_fig11b"]


def analysis_dir() -> str:
    """The ``analysis/`` folder of the source checkout.

    Returns
    -------
    str
        ``analysis/`` beside the package's folder.

    Raises
    ------
    ValueError
        Where there is none (the package not installed from a source checkout).
    """
    d = os.path.join(
        os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "analysis"
    )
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
    """Run the figure scripts and write ``out_dir/reproduction_report.md`` and ``.html``.

    With ``scrutiny`` every claim of the figures run is also scrutinized
    (:func:`sleigh_mj.claims.scrutiny.scrutinize`, its result in ``out_dir/scrutiny/NAME.json``,
    resumable; :data:`SCRUTINY_SAMPLES` points, fewer in ``quick``), and the report gets
    three more columns: the robustness share, fragile or not, and where a failing claim
    holds.

    ``workers`` and ``scheduler`` say where the figures' sweeps run (see
    :func:`executor.executor`); with a scheduler (or ``SLEIGH_MJ_SCHEDULER``) one
    Dask client (and ``LocalCluster`` for ``local:N``) serves every figure.

    Parameters
    ----------
    out_dir : str
        The folder for the PNGs, results and reports (checked before any work, created
        once the scheduler has answered).
    only : sequence of str, optional
        The scripts to run, each once, among :data:`FIGURES` and :data:`EXTRAS`
        (default: all, figures first).
    quick : bool
        The scripts' quick settings (coarse grids, short runs).
    workers : int, optional
        Local processes for the scripts and the scrutiny.
    scheduler : str, optional
        A Dask scheduler (default ``SLEIGH_MJ_SCHEDULER``, else the local pool).
    quiet : bool
        No progress bar (it is shown only where stderr is a terminal).
    command : str
        The command line, in the PNGs' metadata, the reports and the scrutiny results.
    scrutiny : bool
        Scrutinize the claims of the figures run.

    Returns
    -------
    dict
        ``pngs`` (paths), ``rows`` (the report's rows), ``report`` (the Markdown's
        path), ``html`` (the page's path), ``seconds`` (per figure, and
        ``scrutiny``), ``scrutiny`` (claim name -> result; empty without ``scrutiny``).
    """
    from ..runtime import executor as _executor
    from ..runtime import io as _io

    _io.check_writable(out_dir, "out_dir", directory=True)
    names = list(only) if only else FIGURES + EXTRAS
    for i, n in enumerate(names):
        if n not in FIGURES + EXTRAS:
            raise ArgumentError(
                "only", f"{{arg}} must name figures among {', '.join(FIGURES + EXTRAS)}, got {n!r}"
            )
        if n in names[:i]:
            raise ArgumentError("only", f"{{arg}} names {n} twice; name each figure once")
    _check_no_folder_in_the_way(out_dir, names)
    # the scheduler given, else SLEIGH_MJ_SCHEDULER (each named as such in its errors)
    sched = _executor.check_scheduler(scheduler)
    _executor.check_workers(workers)
    mods = {n: _load(n) for n in names}
    figkit.PROVENANCE["Description"] = f"made by: {command}" + (" (quick)" if quick else "")
    rows, pngs, secs = [], [], {}
    started = time.time()  # the page shows the files this run wrote, not older ones
    with (
        _executor.session(scheduler=scheduler) if sched else contextlib.nullcontext(),
        _io.progress(len(names), desc="figures", quiet=quiet) as bar,
    ):
        # (made once the scheduler has answered: a refused one leaves no empty folder)
        os.makedirs(out_dir, exist_ok=True)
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
    report, page = write_reports(
        out_dir,
        rows,
        secs,
        scripts=names,
        quick=quick,
        command=command,
        scrutiny=found,
        since=started,
    )
    return {
        "pngs": pngs,
        "rows": rows,
        "report": report,
        "html": page,
        "seconds": secs,
        "scrutiny": found,
    }


def write_reports(
    out_dir,
    rows,
    secs,
    *,
    scripts,
    quick: bool,
    command: str = "",
    scrutiny=None,
    since: float | None = None,
) -> tuple[str, str]:
    """Write ``reproduction_report.md`` and ``reproduction_report.html`` into ``out_dir``.

    Both from the same rows and header lines: the verdict counts (the rows inconclusive
    at quick resolution listed apart, with their reasons), the command, the times.

    Parameters
    ----------
    out_dir : str
        The folder the scripts wrote their PNGs and ``.npz`` results into; the page
        links them relative to itself.
    rows : list of dict
        The scripts' rows (:func:`sleigh_mj.report.figkit.row`).
    secs : dict
        Seconds per script (and ``scrutiny``).
    scripts : list of str
        The scripts run, in order: one section of the page each.
    quick : bool
        The run's resolution.
    command : str
        The command line that made the run.
    scrutiny : dict, optional
        Claim name -> :func:`sleigh_mj.claims.scrutiny.scrutinize` result: three more columns.
    since : float, optional
        A time (``time.time()``): the page shows only the files written since (a stray
        ``fig02_old.png`` in the folder is no figure of the run).

    Returns
    -------
    tuple of str
        The Markdown's and the page's paths.
    """
    report = os.path.join(out_dir, "reproduction_report.md")
    header = _write_report(report, rows, secs, quick=quick, command=command, scrutiny=scrutiny)
    page = os.path.join(out_dir, "reproduction_report.html")
    _write_html(
        page,
        rows,
        header,
        scripts=scripts,
        out_dir=out_dir,
        quick=quick,
        scrutiny=scrutiny,
        since=since,
    )
    return report, page


#: Latin-hypercube points of each claim's neighbourhood in the report (``quick``: 16).
SCRUTINY_SAMPLES = 64


def _check_no_folder_in_the_way(out_dir, names) -> None:
    """Refuse, before any figure, a folder where the run writes a file: the reports, or a
    selected script's ``NAME*.png`` (``.npz``, ``.json``: :func:`_files_of`'s names)."""
    if not os.path.isdir(out_dir):  # (not there yet: nothing in the way)
        return
    mine = ["reproduction_report.md", "reproduction_report.html"] + [
        f for n in names for ext in ("png", "npz", "json") for f in _files_of(out_dir, n, ext)
    ]
    for e in mine:
        if os.path.isdir(os.path.join(out_dir, e)):
            what = "the report" if e.startswith("reproduction_report") else "a figure"
            raise ArgumentError(
                "out_dir",
                f"{{arg}} {os.fspath(out_dir)!r}: {e} there is a folder, where {what} "
                "writes its file; remove it or choose another {arg}",
            )


def _scrutinize(out_dir, names, *, quick, workers, command) -> dict:
    from ..claims import registry as claims
    from ..claims import scrutiny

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
    from ..claims import scrutiny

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


def _counts(rows) -> tuple[dict, list]:
    """The decided verdicts' counts (in :data:`figkit.DECIDED`'s order, zeros left out) and
    the rows inconclusive at quick resolution, which the reports list apart."""
    counts = {v: sum(r["verdict"] == v for r in rows) for v in figkit.DECIDED}
    apart = [r for r in rows if r["verdict"] == figkit.INCONCLUSIVE]
    return {k: v for k, v in counts.items() if v}, apart


def _md_code(text: str) -> str:
    """``text`` as one CommonMark code span, whatever backticks it holds: fenced by one
    more backtick than its longest run (padded where it starts or ends with one), so that
    no part of it is read as Markdown or HTML."""
    longest = max((len(m) for m in re.findall(r"`+", text)), default=0)
    fence = "`" * (longest + 1)
    pad = " " if text.startswith("`") or text.endswith("`") else ""
    return f"{fence}{pad}{text}{pad}{fence}"


def _header(rows, secs, *, quick, command, made, scrutiny, code=_md_code) -> list[str]:
    """The reports' header lines, inline code through ``code`` (the Markdown's code spans;
    the page passes the text as it is)."""
    counts, apart = _counts(rows)
    decided = len(rows) - len(apart)
    lines = [
        f"made: {made}",
        f"command: {code(command)}",
        f"MuJoCo: {_io.mujoco_version()}",
        f"resolution: {'quick (coarse grids, short runs)' if quick else 'paper quality'}",
        "verdicts: "
        + (", ".join(f"{k}: {v}" for k, v in counts.items()) or "none")
        + f" ({decided} of {len(rows)} rows decided)",
    ]
    if apart:
        lines.append(
            f"{figkit.INCONCLUSIVE}: {len(apart)}, not counted above (the quick settings "
            "cannot decide them; the full run does): "
            + "; ".join(f"{r['figure']} {r['claim']!r}: {r['reason']}" for r in apart)
        )
    lines.append("time per figure: " + ", ".join(f"{k} {v:.0f} s" for k, v in secs.items()))
    if scrutiny:
        first = next(iter(scrutiny.values()))["settings"]
        lines.append(
            "scrutiny: each claim's test on a Latin hypercube of "
            f"{first['samples']} points within {first['radius']:.0%} of its parameters "
            "(0.01 where a parameter is 0); robustness: the share with the same verdict, "
            "+- its binomial error; fragile: holds but flips on more than a third; for "
            "failing claims the nearest point where the claim holds and the misprint "
            f"hypotheses ({code('sleigh-mj scrutinize --claim NAME')}; results in "
            f"{code('scrutiny/')})"
        )
    return lines


def _verdict_md(r) -> str:
    cell = f"**{r['verdict']}**"
    if r.get("reason"):
        cell += f": {r['reason']} (the quick numbers alone: {r['quick_verdict']})"
    return cell


_TITLE = "Reproduction report"
_PAPER = (
    "Bizyaev, Borisov, Kuznetsov: *The Chaplygin sleigh with friction moving due to "
    "periodic oscillations of an internal mass*, checked by sleigh-mj."
)


def _write_report(path, rows, secs, *, quick, command, scrutiny=None, made=None):
    """Write the Markdown report at ``path``; returns its header lines as plain text (for
    the HTML page)."""
    made = made or datetime.datetime.now().isoformat(timespec="seconds")
    kw = dict(quick=quick, command=command, made=made, scrutiny=scrutiny)
    header = _header(rows, secs, **kw)
    lines = [f"# {_TITLE}", "", _PAPER, ""] + [f"- {x}" for x in header] + [""]
    head = (
        "| figure | claim | paper | computed (reduced model) | full body (MuJoCo) | "
        "verdict | parameters, initial conditions |"
    )
    if scrutiny:
        head += " robustness | fragile | where a failing claim holds |"
    lines += [head, "|" + " --- |" * (head.count("|") - 1)]
    for r in rows:
        cells = [
            r["figure"],
            r["claim"],
            r["paper"],
            r["computed"],
            r["fullbody"] or "-",
            _verdict_md(r),
            r["conditions"],
        ]
        if scrutiny:
            cells += _scrutiny_cells(r, scrutiny)
        lines.append(
            "| " + " | ".join(str(c).replace("|", "\\|").replace("\n", " ") for c in cells) + " |"
        )
    lines.append("")
    from ..runtime import io as _io

    _io.write_text(path, "\n".join(lines))
    return _header(rows, secs, **kw, code=str)


def _files_of(out_dir, name, ext, since=None) -> list[str]:
    """The files ``NAME*.EXT`` a script wrote in ``out_dir`` (``fig08a.png``,
    ``fig11b_basins.npz``; not ``fig1`` for ``fig10``), its own first; with ``since``,
    only those modified since."""
    pat = re.compile(re.escape(name) + r"(?![0-9])[^/\\]*\." + ext + "$")
    found = sorted(
        f
        for f in os.listdir(out_dir)
        if pat.match(f)
        and (since is None or os.path.getmtime(os.path.join(out_dir, f)) >= since - 1.0)
    )
    return sorted(found, key=lambda f: f != f"{name}.{ext}")


def _row_commands(r, *, quick, out_dir, by_row) -> list[str]:
    """The commands that redo a row (its script) and check it (its claims)."""
    cmd = f"sleigh-mj figures --only {r['figure']}" + (" --quick" if quick else "")
    out = [f"{cmd} --out-dir {shlex.quote(os.fspath(out_dir))}"]
    out += [f"sleigh-mj scrutinize --claim {c}" for c in by_row.get((r["figure"], r["claim"]), [])]
    return out


def _write_html(path, rows, header, *, scripts, out_dir, quick, scrutiny=None, since=None):
    """Write ``reproduction_report.html`` from the same rows and header as the Markdown."""
    from ..claims import registry as claims
    from ..runtime import io as _io
    from . import html as report_html

    by_row: dict = {}
    for c in claims.CLAIMS.values():
        by_row.setdefault((c.figure, c.text), []).append(c.name)
    sections = [
        {
            "name": n,
            "images": _files_of(out_dir, n, "png", since),
            "results": _files_of(out_dir, n, "npz", since),
        }
        for n in scripts
    ]
    links = []
    for r in rows:
        mine = by_row.get((r["figure"], r["claim"]), []) if scrutiny else []
        links.append(
            [
                f"scrutiny/{c}.json"
                for c in mine
                if os.path.isfile(os.path.join(out_dir, "scrutiny", f"{c}.json"))
            ]
        )
    counts, apart = _counts(rows)
    text = report_html.render(
        rows,
        title=_TITLE,
        lines=[_PAPER.replace("*", "")] + list(header),
        sections=sections,
        counts=counts,
        inconclusive=len(apart),
        scrutiny_cells=[_scrutiny_cells(r, scrutiny) for r in rows] if scrutiny else None,
        commands=[_row_commands(r, quick=quick, out_dir=out_dir, by_row=by_row) for r in rows],
        links=links,
    )
    _io.write_text(path, text)
