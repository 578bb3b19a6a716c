"""Pages and tables of the sleigh-mj documentation generated from the code at build time.

On ``builder-inited`` this writes

- ``docs/cli/commands/<command>.md``: one page per sub-command of ``sleigh-mj``, from the
  argparse parser (:func:`sleigh_mj.cli.build_parser`): its usage, and every flag with its
  value, its default and its help, so that the pages follow the code;
- ``docs/_generated/*.md``: the tables of parameter ranges (``params.PARAM_LIMITS``,
  ``MUJOCO_LIMITS``), run limits (``sleigh_mj.runtime.limits``), presets (``params.PRESETS``),
  regime codes (``chaos.REGIME_NAMES``), exit statuses (``cli.EXIT_STATUS``) and the
  physical knives' recommended settings (``knives.DEFAULTS``), included by the guides.

Both folders are build outputs (ignored by git).  ``tests/test_docs.py`` runs the same
functions without Sphinx.
"""

from __future__ import annotations

import argparse
from pathlib import Path

DOCS = Path(__file__).resolve().parents[1]

#: the guide section that explains each command (linked from its page)
GUIDE = {
    "presets": ("getting_started", "the named parameter sets"),
    "simulate": ("guides/derivation", "one trajectory of either engine"),
    "momentum": ("guides/derivation", "momentum growth: eq 12, eq 18, eq 22"),
    "validate": ("guides/derivation", "the full body against the reduced model"),
    "realize": ("guides/knives", "physical knife edges"),
    "lyapunov": ("guides/chaos", "Lyapunov spectra and ensembles"),
    "monodromy": ("guides/chaos", "the monodromy matrix"),
    "orbit-diagram": ("guides/chaos", "orbit diagrams"),
    "chart": ("guides/chaos", "parameter charts and basins"),
    "derive": ("guides/derivation", "the symbolic derivation"),
    "render": ("guides/figures", "videos"),
    "figures": ("guides/figures", "the paper's figures and the report"),
    "scrutinize": ("guides/chaos", "the scrutiny of claims"),
    "bench": ("guides/performance", "what each benchmark measures"),
}

#: what each run limit bounds (the values come from ``sleigh_mj.runtime.limits``)
LIMITS = {
    "MAX_STEPS": "Runge-Kutta steps a period of eq 12 (and of eq 18): the step policy's upper "
    "bound, a friction decay rate up to about 5200",
    "MAX_RK_STEPS": "Runge-Kutta steps of one run, all orbits together (`--periods`, "
    "`--transient`, grid counts)",
    "MAX_MUJOCO_STEPS_PER_PERIOD": "MuJoCo steps a period (`--steps-per-period`, or the "
    "automatic choice)",
    "MAX_MUJOCO_STEPS": "MuJoCo steps of one run",
    "MAX_BYTES": "memory a run holds for its results (`--periods` of `simulate`, grid counts)",
    "MAX_FRAMES": "frames of one video (`render --periods` times `--frames-per-period`)",
}


def subcommands() -> dict[str, argparse.ArgumentParser]:
    """The sub-command parsers of ``sleigh-mj``, by name, in the order ``--help`` lists them."""
    from sleigh_mj.cli import build_parser

    top = build_parser()
    sub = next(a for a in top._actions if isinstance(a, argparse._SubParsersAction))
    return dict(sub.choices)


def _help_of(top_help: dict[str, str], name: str) -> str:
    return top_help.get(name, "")


def _cell(text) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _value(action: argparse.Action) -> str:
    if action.choices is not None:
        return ", ".join(f"`{c}`" for c in action.choices)
    if action.nargs == 0:
        return "(switch)"
    name = action.metavar or action.dest.upper()
    if isinstance(name, tuple):
        name = " ".join(name)
    if action.nargs in ("+", "*"):
        return f"`{name} ...`"
    return f"`{name}`"


def _default(action: argparse.Action) -> str:
    if action.required:
        return "required"
    if action.nargs == 0 or action.default in (None, argparse.SUPPRESS):
        return "-"
    return f"`{action.default}`"


def flags(parser: argparse.ArgumentParser) -> list[argparse.Action]:
    """The optional arguments of a sub-command, ``--help`` excluded."""
    return [a for a in parser._actions if a.option_strings and a.dest != "help"]


def cli_page(name: str, parser: argparse.ArgumentParser, summary: str) -> str:
    """The Markdown page of one sub-command: usage and a table of every flag."""
    fmt = parser._get_formatter()
    lines = [
        f"# `sleigh-mj {name}`",
        "",
        summary[:1].upper() + summary[1:] + "." if summary else "",
        "",
    ]
    if name in GUIDE:
        doc, what = GUIDE[name]
        lines += [f"What it computes and how to read it: [{what}](/{doc}.md).", ""]
    usage = parser.format_usage().strip().removeprefix("usage: ")
    lines += ["```text", usage, "```", ""]
    positional = [a for a in parser._actions if not a.option_strings]
    if positional:
        lines += ["| argument | help |", "| --- | --- |"]
        for a in positional:
            lines.append(f"| `{a.dest}` | {_cell(fmt._expand_help(a) if a.help else '')} |")
        lines.append("")
    lines += ["| flag | value | default | help |", "| --- | --- | --- | --- |"]
    for a in flags(parser):
        names = ", ".join(f"`{o}`" for o in a.option_strings)
        text = fmt._expand_help(a) if a.help else ""
        lines.append(f"| {names} | {_cell(_value(a))} | {_cell(_default(a))} | {_cell(text)} |")
    lines += ["", "Every command also takes `-h`, `--help`."]
    return "\n".join(lines) + "\n"


def cli_pages() -> dict[str, str]:
    """Every sub-command's page, by name."""
    from sleigh_mj.cli import build_parser

    top = build_parser()
    sub = next(a for a in top._actions if isinstance(a, argparse._SubParsersAction))
    summaries = {c.dest: c.help or "" for c in sub._choices_actions}
    return {n: cli_page(n, p, summaries.get(n, "")) for n, p in sub.choices.items()}


def _table(head: list[str], rows: list[list[str]]) -> str:
    out = ["| " + " | ".join(head) + " |", "|" + " --- |" * len(head)]
    out += ["| " + " | ".join(_cell(c) for c in r) + " |" for r in rows]
    return "\n".join(out) + "\n"


#: why the MuJoCo full body narrows a parameter's range
MUJOCO_NOTES = {
    "mu": "the compiler needs every moving mass above `mjMINVAL`",
    "I0": "the particle body carries an inertia of 1e-6",
}


def table_params() -> str:
    from sleigh_mj.params import MUJOCO_LIMITS, PARAM_NAMES, range_text

    rows = []
    for n in PARAM_NAMES:
        mj = f"`{range_text(n, MUJOCO_LIMITS)}`" if n in MUJOCO_LIMITS else "same"
        if n in MUJOCO_NOTES:
            mj += f" ({MUJOCO_NOTES[n]})"
        rows.append([f"`{n}`", f"`{range_text(n)}`", mj])
    return _table(["parameter", "range", "MuJoCo full body (`params.MUJOCO_LIMITS`)"], rows)


def table_limits() -> str:
    from sleigh_mj import limits

    rows = []
    for n, what in LIMITS.items():
        v = getattr(limits, n)
        text = limits.size_text(v).replace(".0", "") if n == "MAX_BYTES" else f"{v:g}"
        rows.append([f"`{n}`", text, what])
    return _table(["limit", "value", "what it bounds"], rows)


def table_presets() -> str:
    from sleigh_mj.params import PARAM_NAMES, PRESET_NOTES, PRESETS

    rows = []
    for n, p in PRESETS.items():
        vals = ", ".join(f"{k}={getattr(p, k):g}" for k in PARAM_NAMES)
        rows.append([f"`{n}`", vals, PRESET_NOTES.get(n, "")])
    return _table(["preset", "values", "what the caption gives and what was chosen"], rows)


def table_regimes() -> str:
    from sleigh_mj.chaos import MAX_PERIOD, REGIME_NAMES

    rows = []
    for c, n in REGIME_NAMES.items():
        if 2 < c <= MAX_PERIOD:
            continue
        if c == 2:
            rows.append([f"`2..{MAX_PERIOD}`", "period-k"])
        else:
            rows.append([f"`{c}`", n])
    return _table(["code", "regime"], rows)


def table_exit() -> str:
    from sleigh_mj.cli.app import EXIT_STATUS

    rows = []
    for typ, status, _ in EXIT_STATUS:
        rows.append([f"`{typ.__module__}.{typ.__qualname__}`", str(status)])
    return _table(["failure type (the first row that matches)", "exit status"], rows)


def _k_range(knife: str, lim: tuple[float, float]) -> str:
    name = "k" if knife == "damper" else "friction"
    # the damper's k is positive; a friction may be its least value
    low = "<" if knife == "damper" else "<="
    return f"{lim[0]:g} {low} {name} <= {lim[1]:g}"


def table_knives() -> str:
    from sleigh_mj.fullbody.knives import DEFAULTS, KNIFE_K_LIMITS, SWEEPS

    rows = []
    for k, s in DEFAULTS.items():
        rows.append(
            [
                f"`{k}`",
                ", ".join(f"{n}={v:g}" for n, v in s.items()),
                _k_range(k, KNIFE_K_LIMITS[k]),
                ", ".join(f"`{w}`" for w in SWEEPS[k]),
            ]
        )
    return _table(
        [
            "knife",
            "recommended settings (`knives.DEFAULTS`)",
            "`--knife-k` range",
            "`realize --sweep`",
        ],
        rows,
    )


TABLES = {
    "params": table_params,
    "limits": table_limits,
    "presets": table_presets,
    "regimes": table_regimes,
    "exit_status": table_exit,
    "knives": table_knives,
}


def _write(path: Path, text: str) -> None:
    # leave an unchanged file alone, so Sphinx does not rebuild the pages that include it
    if not path.exists() or path.read_text() != text:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)


def generate(docs: Path = DOCS) -> None:
    """Write the command pages and the tables under ``docs``."""
    for name, text in cli_pages().items():
        _write(docs / "cli" / "commands" / f"{name}.md", text)
    for name, fn in TABLES.items():
        _write(docs / "_generated" / f"{name}.md", fn())


def _on_init(app) -> None:
    generate(Path(app.srcdir))


def fully_documented() -> list[str]:
    """The modules whose every public function and class must document every parameter
    and return (numpydoc's PR01 and RT01, beyond conf.py's checks for the whole API): every
    public module (:func:`apigen.public_modules`).  A module's own objects are held
    (those its ``__all__`` names and whose ``__module__`` it is); the compiled kernels of
    ``reduced/kernels/_generated.py`` are numba dispatchers, generated with one-line
    docstrings, and are not.

    Returns
    -------
    list of str
        Dotted module names.
    """
    import apigen

    return apigen.public_modules()


def _check_fully_documented(app) -> None:
    """Warn (an error under -W) for each PR01 or RT01 of :func:`fully_documented`."""
    import importlib
    import inspect

    from numpydoc.validate import validate
    from sphinx.util import logging

    log = logging.getLogger(__name__)
    for mod in fully_documented():
        m = importlib.import_module(mod)
        for name in getattr(m, "__all__", ()):
            obj = getattr(m, name)
            if getattr(obj, "__module__", None) != mod or not (
                inspect.isfunction(obj) or inspect.isclass(obj)
            ):
                continue
            for code, msg in validate(f"{mod}.{name}")["errors"]:
                if code in ("PR01", "RT01"):
                    log.warning(f"[numpydoc] {mod}.{name}: {code} {msg}")


def setup(app):
    app.connect("builder-inited", _on_init)
    app.connect("builder-inited", _check_fully_documented)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
