"""Command line ``sleigh-mj``: a thin layer over the public API.

Every sub-command takes only the flags it uses: those that compute with the
sleigh's parameters take the seven parameter flags and ``--preset``; those that
compute numbers take ``--json`` and then print exactly one JSON object.  Bad
input (a value out of range, an empty value, an output path that cannot be
written, a run beyond the limits of :mod:`sleigh_mj.runtime.limits`) exits with status 2
and one line on stderr naming the flag, before any work; no output file is
written.  A failure during the run (escape, MuJoCo instability, a write that
fails at the end) exits with status 1 and one line; SIGINT exits with 130 and
SIGTERM with 143, temporary files removed.  Negative numbers, ``-inf`` and
``-nan`` are taken as values (``--a -inf`` is then refused by the range).

Errors (:mod:`sleigh_mj.errors`): the library names its Python arguments, never flags.
This module alone translates: an argument ``name`` is the flag ``--name`` where the
command has it, and :data:`ARG_FLAGS` holds the renames (per command where one argument
has another flag, e.g. ``spread`` -> ``--start-spread`` in ``lyapunov``); an
:class:`~sleigh_mj.errors.ArgumentError` is printed with its arguments written as those
flags (an argument the command has no flag for keeps its Python name); a ``ValueError``
whose text names flags itself (older library texts start with ``--flag``) is printed as it
is.  :data:`EXIT_STATUS` is the one table from the type of a failure to the exit status (2
bad input, 1 runtime failure, 130/143 the signals) and the form of its line.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
from concurrent.futures.process import BrokenProcessPool

import sleigh_mj

from ..errors import ArgumentError, ModelError, RenderError, SimulationError, WorkersLost
from ..runtime import executor as _executor
from ..runtime import io as _io
from .args import Parser, UsageError
from .commands import COMMANDS

__all__ = ["main"]

#: The flags whose names are not their Python arguments'.  A flag's destination is the
#: library's keyword, so an argument the library's :class:`ArgumentError` names is given by
#: ``--name`` (underscores written as dashes) wherever the command has that flag; this table
#: keeps the renames only: ``name`` for every command, ``(command, name)`` where one command
#: gives the argument by another flag.  An argument a command has no flag for keeps its
#: Python name in the message (tests/cli/test_errors.py checks that the library's names are
#: all flags, renames or library-only).
ARG_FLAGS: dict[str | tuple[str | None, str], str] = {
    "name": "--preset",  # params.preset(name)
    "settings": "--knife-set",
    ("lyapunov", "spread"): "--start-spread",  # chaos.lyapunov_ensemble(spread=)
    ("lyapunov", "origin"): "--start-from",  # chaos.lyapunov_ensemble(origin=)
    ("momentum", "n"): "--periods",  # reduced.final_point(n=periods)
    ("momentum", "tau"): "--periods",  # averaging.integrate_averaged(tau=[2 pi periods])
    ("realize", "knife_k"): "--sweep",  # its k or friction points: knives.NativeModel
    # figures writes every file into --out-dir (a script's chart or PNG names its out, png)
    ("figures", "out"): "--out-dir",
    ("figures", "png"): "--out-dir",
    ("check", "path"): "MODEL",  # user.from_mjcf(path)
}


def build_parser() -> argparse.ArgumentParser:
    """The ``sleigh-mj`` parser, one sub-parser a command of :data:`COMMANDS`.

    Returns
    -------
    argparse.ArgumentParser
        The top-level parser (:class:`.args.Parser`: its errors are one line).
    """
    top = Parser(
        prog="sleigh-mj",
        description="Chaplygin sleigh with friction and an "
        "oscillating internal mass: MuJoCo against the paper's reduced equations.",
    )
    top.add_argument("--version", action="version", version=f"sleigh-mj {sleigh_mj.__version__}")
    sub = top.add_subparsers(dest="command", parser_class=Parser, required=True)
    for name, c in COMMANDS.items():
        p = sub.add_parser(name, help=c.help, **c.parser_options)
        c.arguments(p)
        p.set_defaults(func=c.run)
    return top


#: Flags a sub-command uses only in one mode: (command, is the mode off?, the flags' dests,
#: what turns the mode on).  Given explicitly outside their mode they are refused.
_MODE_FLAGS = (
    (
        "lyapunov",
        lambda a: a.starts is None,
        ("start_spread", "start_from", "seed"),
        "--starts N (an ensemble of orbits)",
    ),
    (
        "validate",
        lambda a: not a.statistics,
        ("transient", "workers", "scheduler", "out", "segment_set", "sensitivity"),
        "--statistics",
    ),
    ("validate", lambda a: not a.sensitivity, ("sets",), "--sensitivity"),
    (
        "check",
        lambda a: not a.statistics,
        ("transient", "workers", "scheduler", "out", "segment_set"),
        "--statistics",
    ),
    (
        "validate",
        lambda a: a.sensitivity,
        ("segment_set",),
        "--statistics alone (--sensitivity runs sets 0, 1, ...)",
    ),
    (
        "scrutinize",
        lambda a: a.list,
        ("radius", "samples", "seed", "starts", "search", "at", "workers", "scheduler", "out"),
        "--claim NAME (--list only lists the claims)",
    ),
    (
        "scrutinize",
        lambda a: a.at is not None,
        ("radius", "samples", "seed", "starts", "search"),
        "the robustness run (with --at only the verdict at the point runs)",
    ),
    ("chart", lambda a: a.engine == "reduced", ("steps_per_period", "threads"), "--engine mujoco"),
    ("simulate", lambda a: a.engine == "reduced", ("steps_per_period",), "--engine mujoco"),
)


def _refuse_unused(args) -> None:
    """Refuse, before any work, flags that the chosen mode of the sub-command ignores."""
    rules = [r for r in _MODE_FLAGS if r[0] == args.command and r[1](args)]
    if not rules:
        return
    given = getattr(args, "given_flags", {})
    for cmd, _, dests, needs in rules:
        bad = [given[d] for d in dests if d in given]
        if bad:
            one = len(bad) == 1
            raise UsageError(
                f"sleigh-mj {cmd}: {', '.join(bad)} {'is' if one else 'are'} "
                f"used only with {needs}; drop {'it' if one else 'them'}"
            )


def _on_sigterm(signum, frame):
    _io.SIGNALLED.append(signum)
    raise _io.Terminated()


def _on_sigint(signum, frame):
    _io.SIGNALLED.append(signum)
    raise KeyboardInterrupt


def main(argv=None, *, console: bool = False) -> int:
    """Run ``sleigh-mj`` with the arguments ``argv`` (default: the process's).

    Parameters
    ----------
    argv : list of str, optional
        The arguments after the program's name.
    console : bool, keyword-only
        Run as the console script (a signal after the command's end is recorded, not raised).

    Returns
    -------
    int
        The exit status (:data:`EXIT_STATUS`).
    """
    parser = build_parser()
    argv = sys.argv[1:] if argv is None else list(argv)
    # SIGTERM like SIGINT: the exception unwinds every writer, which removes its
    # temporary file (only in the main thread: signal handlers cannot be set elsewhere);
    # both are recorded, so that one whose exception Python swallowed (raised in a
    # finaliser) still ends the run at its next chunk, or at its end, with its status
    old = {}
    _io.SIGNALLED.clear()
    for sig, handler in ((signal.SIGTERM, _on_sigterm), (signal.SIGINT, _on_sigint)):
        try:
            old[sig] = signal.signal(sig, handler)
        except ValueError:
            pass
    try:
        return _main(parser, argv)
    finally:
        for sig, h in old.items():  # (the program's exit: signals are only recorded)
            signal.signal(sig, _io.record_signal if console else h)
        _io.SIGNALLED.clear()  # (a library call after this run starts with none)


def _main(parser, argv) -> int:
    name = f"sleigh-mj {argv[0]}" if argv and not argv[0].startswith("-") else "sleigh-mj"
    command = argv[0] if argv and not argv[0].startswith("-") else None
    try:
        args = parser.parse_args(argv)
        _executor.QUIET_DASK_LOGS = True  # (one line: Dask's own logs are not the user's)
        _RUN["resumable"] = getattr(args, "out", None) is not None and (
            command in _RESUMABLE and (command not in ("validate", "check") or args.statistics)
        )
        args.command_line = _io.command_line(["sleigh-mj"] + argv)
        _refuse_unused(args)
        c = COMMANDS[args.command]
        if c.needs_mujoco:  # MuJoCo refuses a bad MUJOCO_GL at import; render sets egl where unset
            from ..fullbody import render as _render

            _render.check_backend(rendering=c.renders)
        if args.command in ("validate", "check") and args.periods is None:
            args.periods = 2000 if args.statistics else 100 if args.command == "validate" else 20
        args.func(args)
        _io.raise_if_signalled()  # a signal whose interrupt was lost: not a success
    except SystemExit as e:  # --version, --help: printed, status 0
        return e.code if isinstance(e.code, int) else 0
    except BaseException as e:
        row = _exit_row(e)
        if row is None:
            raise  # a bug, not a failure the command line knows: the traceback
        status, line = row[1], row[2](e, name, command)
        if line is None:  # BrokenPipeError, e.g. `sleigh-mj presets | head`
            try:
                sys.stdout = open(os.devnull, "w")  # no second error when Python flushes
            except OSError:  # pragma: no cover
                pass
            sys.stderr.close()
        else:
            print(line, file=sys.stderr)
        return status
    return 0


def _flag_table() -> dict:
    """``{command: set of its option strings and its positionals' metavars}`` (built once)."""
    if not _OPTIONS:
        sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
        for cmd, p in sub.choices.items():
            _OPTIONS[cmd] = {o for a in p._actions for o in a.option_strings} | {
                a.metavar for a in p._actions if not a.option_strings and a.metavar
            }
    return _OPTIONS


_OPTIONS: dict = {}


def _knife_set_names() -> set:
    """The settings ``--knife-set`` names (every physical knife's, less the steps)."""
    from ..fullbody import knives

    return {n for st in knives.DEFAULTS.values() for n in st} - {"steps_per_period"}


def flag_of(command: str | None, arg: str) -> str | None:
    """The flag that gives the Python argument ``arg`` in ``command``: its rename
    (:data:`ARG_FLAGS`), ``--knife-set NAME`` for a knife's setting, else ``--arg``
    (underscores as dashes); None where the command has no such flag."""
    flag = ARG_FLAGS.get((command, arg)) or ARG_FLAGS.get(arg)
    if flag is None and arg in _knife_set_names():  # a setting by name: --knife-set solref
        flag = ARG_FLAGS["settings"]
        return f"{flag} {arg}" if flag in _flag_table().get(command, ()) else None
    if flag is None:
        flag = "--" + arg.replace("_", "-")
    return flag if flag in _flag_table().get(command, ()) else None


def _message(e: BaseException, command: str | None) -> str:
    """An error's text as the command line says it: an :class:`ArgumentError`'s arguments
    written as ``command``'s flags; a library text that quotes one (a ``ValueError`` raised
    while handling it, whose text contains it) with the quoted part so written; any other
    text as it is."""
    if isinstance(e, ArgumentError):
        return e.text(lambda arg: flag_of(command, arg))
    text = str(e)
    inner = e.__cause__ or e.__context__
    if isinstance(e, ValueError) and isinstance(inner, ArgumentError) and str(inner) in text:
        return text.replace(str(inner), _message(inner, command))
    return text


def _said(e, name, command):
    return f"{name}: {_one_line_text(_message(e, command), e)}"


def _failed(e, name, command):
    return f"{name}: error: {_one_line_text(_message(e, command), e)}"


def _cannot_write(e, name, command):  # a write that fails at the end: no partial file left
    what = f" {e.filename}" if e.filename else ""
    return f"{name}: error: cannot write{what}: {e.strerror or _one_line(e)}"


#: The one table from the type of a failure to the exit status and its line on stderr
#: (``(type, status, line(error, "sleigh-mj CMD", CMD))``; the first row whose type
#: matches wins; a type written ``"module:Name"`` matches once that module is loaded, so
#: that commands which never run MuJoCo never import it).  Bad input exits 2, a failure
#: during the run 1; an exception of no row is a bug and keeps its traceback.
EXIT_STATUS = (
    (UsageError, 2, lambda e, name, cmd: str(e)),  # argparse and this module's own checks
    (ArgumentError, 2, _said),  # a library argument out of range (SchedulerError too), by flag
    (ValueError, 2, _said),  # older library texts naming the flag
    (SimulationError, 1, _failed),  # an escaping orbit, MuJoCo instability, ConstraintLost
    (RenderError, 1, _failed),
    (WorkersLost, 1, lambda e, name, cmd: f"{name}: error: {e}{_kept(cmd)}"),
    (ModelError, 1, _failed),  # a model the code cannot run as configured
    (
        _io.Terminated,
        143,
        lambda e, name, cmd: f"{name}: terminated (SIGTERM); temporary files removed{_kept(cmd)}",
    ),
    (
        BrokenProcessPool,
        1,
        lambda e, name, cmd: (
            f"{name}: error: a worker process died; "
            "finished chunks are kept, rerun the same command to resume"
        ),
    ),
    (
        KeyboardInterrupt,
        130,
        lambda e, name, cmd: f"{name}: interrupted{_kept(cmd).replace(',', ';', 1)}",
    ),
    (
        MemoryError,
        1,
        lambda e, name, cmd: f"{name}: error: out of memory; lower --periods or the grid's counts",
    ),
    (BrokenPipeError, 0, lambda e, name, cmd: None),  # stdout closed early: not a failure
    (OSError, 1, _cannot_write),  # errors.WriteError and the OSError of a failed write
)

#: The commands whose ``--out`` keeps finished work for a rerun to resume (``validate``
#: with ``--statistics``).
_RESUMABLE = ("chart", "orbit-diagram", "realize", "validate", "check", "scrutinize")

_RUN = {"resumable": False}


def _kept(cmd) -> str:
    """What an interrupted run leaves: resumable work, the figures written, or nothing."""
    if _RUN["resumable"]:
        return ", finished work is kept, rerun to resume"
    if cmd == "figures":
        return ", the figures finished so far are kept (a rerun makes them again)"
    return ", no result written (this run keeps no partial work)"


def _exit_row(e: BaseException):
    """The row of :data:`EXIT_STATUS` for ``e``, or None."""
    for row in EXIT_STATUS:
        kind = row[0]
        if isinstance(kind, str):
            module, _, attr = kind.partition(":")
            kind = getattr(sys.modules.get(module), attr, None)
            if kind is None:
                continue
        if isinstance(e, kind):
            return row
    return None


def _one_line(e) -> str:
    """An exception's message on one line (the first, for multi-line library texts)."""
    return _one_line_text(str(e), e)


def _one_line_text(text: str, e) -> str:
    lines = text.strip().splitlines()
    return " ".join(lines[0].split()) if lines else type(e).__name__


def console() -> None:  # pragma: no cover  (the console script, and python -m)
    """The ``sleigh-mj`` program: :func:`main`, then exit with its status.  Once the
    command has ended, a late signal (one still pending from the end of the run) is
    recorded, not raised: the command's status and line are already given, and an
    interrupt in the interpreter's exit would print a traceback and change the status."""
    code = main(console=True)
    sys.exit(code)


if __name__ == "__main__":  # pragma: no cover
    console()
