"""Errors in the library's own words (sleigh_mj.errors) and the command line's translation.

The library names Python arguments (``spread``, ``periods``, ``nu1/nu3``); the CLI alone
maps them to flags (``cli.ARG_FLAGS``) and failure types to exit statuses
(``cli.EXIT_STATUS``: 2 bad input, 1 a failure during the run).
"""

import argparse
import ast
import inspect
import json
import os
import pickle

import pytest

from sleigh_mj import averaging, chaos, errors, kernels, limits, reduced
from sleigh_mj.cli import app as cli
from sleigh_mj.cli import commands, main
from sleigh_mj.errors import ArgumentError
from sleigh_mj.params import PARAM_NAMES, SleighParams, preset

PKG = os.path.join(
    os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "sleigh_mj"
)

#: Arguments the library names that no command gives (the CLI never passes them, or
#: passes fixed values): they need no flag.
#: Flags whose destination is not their name (a flag's dest is its library keyword): a
#: negation, ``--no-search`` for ``search=False``.
RENAMED_DESTS = {"search"}

LIBRARY_ONLY = {
    "y",
    "minimum",  # crossval.auto_steps: the commands pass their own
    "multiple",
    "test_periods",  # sensitivity.robust: the CLI keeps its default 2000
    "zero_radius",  # scrutiny: the CLI keeps its default 0.01
    "on_escape",
    "prms",
    "steps",
    "tau0",
    "exponents",
    "stderr",
    "escaped",
    "codes",
    "tails",
    "batches",
    "p",
    "q",
    "segments",
    "stepper",
    "warm",
    "on_warning",  # estimator.pair_lyapunov: set by its callers
    "rel",  # sensitivity.band/response: the CLI keeps the +-1 % of the verdict
    # a native knife's settings by name: validate's --knife-set NAME (cli.flag_of), realize's
    # --sweep checks its own range
    "solref",
    "impratio",
    "load",
    "noslip",
    "servo",
    "yoke_solref",
    "verdict",  # chaos.classify: the callers pass lyapunov_verdicts' codes
    "k",  # sensitivity.share_bound(k, n): robust passes its counts
    "confidence",  # sensitivity.share_bound: robust keeps its 95 %
    "length",  # statistics.segment_starts: validate passes --periods / 8
    "grid",  # scrutiny.scrutinize: the quick figures' smaller search
}

#: Call sites whose argument name is a variable, and the names it takes there.
VARIABLE_NAMES = {
    ("params.py", "_check"): set(PARAM_NAMES),
    ("reduced/kernels/policy.py", "check_steps"): {"steps"},  # the callers' literal names, scanned
    ("reduced/kernels/policy.py", "check_count"): set(),  # the callers' literal names, scanned
    ("reduced/kernels/policy.py", "check_finite"): set(),  # the callers' literal names, scanned
    ("runtime/store.py", "refuse_other_command"): {"out"},
    ("reduced/kernels/layout.py", "check_prms"): {"prms"},
    ("reduced/kernels/layout.py", "check_starts"): set(),  # the callers' name= literals, scanned
    ("chaos/attractors.py", "identify_attractors"): {"exponents", "stderr", "escaped", "codes"},
    ("fullbody/render.py", "_check_size"): {"width", "height"},
    ("runtime/limits.py", "_refuse"): set(),  # the callers' names= literals, scanned
    ("runtime/limits.py", "check_run"): set(),  # passes its names= on to check_work
    ("fullbody/ideal.py", "check_params"): set(PARAM_NAMES),  # the MuJoCo model's narrower ranges
    ("fullbody/knives.py", "_positive"): {
        "steps_per_period",
        "solref",
        "impratio",
        "load",
        "noslip",
        "servo",
        "yoke_solref",
    },
    ("fullbody/knives.py", "_native_misfit"): {"I0", "a", "s"},  # the lengths and inertia that fit
    ("claims/sensitivity.py", "_check_rel"): {"rel", "radius"},
    ("fullbody/knives.py", "build"): {"servo", "yoke_solref"},  # DamperSim.build: YOKE_SETTINGS
    ("fullbody/knives.py", "check_run"): {"periods"},  # its default; no caller passes names=
    ("fullbody/simulation.py", "_check_steps"): set(),  # the callers' names= literals, scanned
    ("runtime/io.py", "check_writable"): {"out", "png", "out_dir"},  # the callers' names
    ("runtime/io.py", "_check_links"): {"out", "png", "out_dir"},  # check_writable's name
    ("runtime/store.py", "check_out"): {"out"},  # its name= default; no caller passes another
    ("runtime/store.py", "_take_lock"): {"out"},
    ("fullbody/user.py", "_id"): {"knife_site", "mass_joint", "platform"},  # its callers'
    ("fullbody/user.py", "_check_positive"): {"eps", "omega"},  # its callers'
    ("runtime/store.py", "_manifest"): {"out"},
    ("chaos/charts.py", "parse_range"): {"vary", "x", "y"},  # the range's argument (cli's literals)
    ("chaos/charts.py", "_check_range"): {"vary", "x", "y"},
    # a value's refusal quoted
    ("chaos/charts.py", "_within"): {"vary", "x", "y"} | set(PARAM_NAMES),
    ("chaos/charts.py", "_counts"): {
        "vary",
        "transient",
        "keep",
        "lyap_periods",
        "x",
        "y",
        "periods",
        "steps_per_period",
    },  # a grid's counts and runs
}


def _literal_names(node):
    """The argument names a literal gives: ``"a"``, ``"a/b"``, ``("a", "b")``."""
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return {n.replace("-", "_") for n in node.value.split("/")}
    if isinstance(node, (ast.Tuple, ast.List)) and all(
        isinstance(e, ast.Constant) and isinstance(e.value, str) for e in node.elts
    ):
        return {e.value for e in node.elts}
    return None


def _scan():  # noqa: C901
    """Every argument name the package's ArgumentErrors can carry: ``({name: [site]},
    {(file, function) of a call whose name is a variable})``."""
    names, variable = {}, set()
    checks = {"check_count": 2, "check_steps": 1, "check_finite": 1}  # the name's position
    for dp, _, files in os.walk(PKG):
        for f in files:
            if not f.endswith(".py") or f == "_generated.py":
                continue
            path = os.path.join(dp, f)
            rel = os.path.relpath(path, PKG).replace(os.sep, "/")
            tree = ast.parse(open(path).read())
            for fn in ast.walk(tree):
                if not isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    continue
                for node in ast.walk(fn):
                    if not isinstance(node, ast.Call):
                        continue
                    callee = (
                        node.func.attr
                        if isinstance(node.func, ast.Attribute)
                        else getattr(node.func, "id", None)
                    )
                    found = []
                    if callee == "ArgumentError" and node.args:
                        found.append(node.args[0])
                    elif callee in checks and len(node.args) > checks[callee]:
                        found.append(node.args[checks[callee]])
                    found += [
                        k.value
                        for k in node.keywords
                        if k.arg == "names"
                        or (
                            k.arg == "name"
                            and callee
                            in (
                                "check_starts",
                                "check_prms",
                                "check_count",
                                "check_steps",
                                "check_finite",
                            )
                        )
                    ]
                    for arg in found:
                        got = _literal_names(arg)
                        if got is None:
                            if not (isinstance(arg, ast.Constant) and arg.value is None):
                                variable.add((rel, fn.name))
                            continue
                        for n in got:
                            names.setdefault(n, []).append(f"{rel}:{node.lineno}")
    return names, variable


def test_the_flag_table_covers_every_argument_the_library_names():
    names, variable = _scan()
    assert variable == set(VARIABLE_NAMES), (
        "a call site names its argument through a variable: list it in VARIABLE_NAMES",
        variable ^ set(VARIABLE_NAMES),
    )
    for taken in VARIABLE_NAMES.values():
        for n in taken:
            names.setdefault(n, []).append("(variable)")
    # the scan sees the conversions (a scan that found nothing could not fail)
    assert {
        "spread",
        "origin",
        "starts",
        "periods",
        "transient",
        "samples",
        "nu1",
        "nu3",
        "tau",
        "n",
        "fps",
        "frames_per_period",
        "camera",
        "lyap_periods",
        "steps_per_period",
    } <= set(names)
    # a flag's destination is its library keyword: every name is a flag's dest somewhere,
    # a rename of ARG_FLAGS, or library-only
    parser = cli.build_parser()
    (sub,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    dests = {a.dest for p in sub.choices.values() for a in p._actions if a.option_strings}
    assert {"periods", "steps_per_period", "knife_k", "segment_set"} <= dests
    for p in sub.choices.values():  # and the flag is the dest's name, or a rename
        for a in p._actions:
            if a.option_strings and a.dest not in ("help", "version"):
                flag = "--" + a.dest.replace("_", "-")
                assert flag in a.option_strings or a.dest in RENAMED_DESTS, (a.dest, a)
    mapped = dests | {k if isinstance(k, str) else k[1] for k in cli.ARG_FLAGS}
    missing = {n: sites for n, sites in names.items() if n not in mapped and n not in LIBRARY_ONLY}
    assert not missing, f"arguments with no flag, in no rename of cli.ARG_FLAGS: {missing}"
    # one list or the other (``y`` is reduced.rhs's state and, in ``chart``, an axis)
    assert not LIBRARY_ONLY & {k for k in cli.ARG_FLAGS if isinstance(k, str)}


def test_every_flag_of_the_table_is_a_flag_of_a_command():
    options = cli._flag_table()
    every = set().union(*options.values())
    for key, flag in cli.ARG_FLAGS.items():
        if isinstance(key, tuple):
            assert flag in options[key[0]], (key, flag)
        else:
            assert flag in every, (key, flag)
    assert cli.flag_of("lyapunov", "spread") == "--start-spread"
    assert cli.flag_of("lyapunov", "origin") == "--start-from"
    assert cli.flag_of("momentum", "n") == "--periods"
    assert cli.flag_of("chart", "x") == "--x"
    assert cli.flag_of("validate", "samples") is None  # validate has no --samples
    assert cli.flag_of("presets", "spread") is None
    assert cli.flag_of("simulate", "mu") == "--mu"


def test_argument_error_keeps_names_and_renders_other_names():
    e = ArgumentError(("transient", "periods"), "{arg}: too long; lower {arg0} or {arg1}")
    assert isinstance(e, ValueError)
    assert (e.arg, e.names) == ("transient", ("transient", "periods"))
    assert str(e) == "transient/periods: too long; lower transient or periods"
    assert (
        e.text({"transient": "--transient"}.get)
        == "--transient/periods: too long; lower --transient or periods"
    )
    odd = ArgumentError("name", "{arg} must be a preset, got '{x}' and '{arg9}' {0}")
    assert str(odd) == "name must be a preset, got '{x}' and '{arg9}' {0}"
    back = pickle.loads(pickle.dumps(e))  # crosses worker processes whole
    assert type(back) is ArgumentError and back.names == e.names and str(back) == str(e)
    with pytest.raises(TypeError):
        ArgumentError("x", "no name in this text")
    with pytest.raises(TypeError):
        ArgumentError((), "{arg} must be")


def test_library_messages_name_python_arguments(tmp_path):
    prm = preset("fig2")
    cases = [
        (
            lambda: chaos.lyapunov_ensemble(prm, starts=2, spread=-1, transient=0, periods=2),
            "spread",
            "spread must be a finite number with 0 < R <= 1e+08, got -1",
        ),
        (
            lambda: chaos.lyapunov_ensemble(prm, starts=2, origin="here", transient=0, periods=2),
            "origin",
            "origin must be one of",
        ),
        (lambda: chaos.lyapunov_ensemble(prm, starts=0), "starts", "starts must be an integer"),
        (
            lambda: chaos.lyapunov(prm, periods=1e11, transient=0),
            "transient",
            "transient/periods: the run needs 6.4e+12 Runge-Kutta steps (64 a period), more than "
            "the limit 1e+12; lower transient/periods",
        ),
        (lambda: SleighParams(mu=2), "mu", "mu must satisfy 0 < mu < 1, got 2"),
        (lambda: preset("fig99"), "name", "name must be one of fig2, "),
        (
            lambda: reduced.trajectory(prm, 0, 0, 1, samples=48),
            "samples",
            "samples must divide the 64 Runge-Kutta steps of a period (16, 32 or 64), got 48",
        ),
        (lambda: reduced.poincare_map(prm, 0, 0, 1e12), "n", "n: the run needs 6.4e+13"),
        (lambda: kernels.steps_for(SleighParams(nu1=1e6)), "nu1", "nu1/nu3: friction this strong"),
        (
            lambda: averaging.averaged_steps(SleighParams(nu1=5000)),
            "nu1",
            "nu1/nu3: eq 18 is this stiff",
        ),
        (lambda: averaging.steady_momentum(SleighParams(nu1=0)), "nu1", "nu1 must be > 0"),
        (lambda: averaging.integrate_averaged(prm, [2e12]), "tau", "tau: the run needs"),
        (lambda: limits.check_memory(2.0**40, names="prms"), "prms", "prms: the run needs 1 TiB"),
    ]
    for call, arg, start in cases:
        with pytest.raises(ArgumentError) as e:
            call()
        assert e.value.arg == arg and str(e.value).startswith(start), (arg, str(e.value))
        assert "--" not in str(e.value), str(e.value)
    # a caller that still names flags gets its own text back, a plain ValueError
    with pytest.raises(ValueError) as e:
        limits.check_work(2e12, flags="--x/--y counts")
    assert type(e.value) is ValueError and str(e.value) == (
        "--x/--y counts: the run needs 2e+12 Runge-Kutta steps, more than the limit 1e+12; "
        "lower --x/--y counts"
    )


def test_render_names_its_arguments(tmp_path):
    from sleigh_mj import render

    for kw, start in (
        ({"width": 17}, "width must be an even integer"),
        ({"camera": "side"}, "camera must be one of"),
        ({"fps": 0}, "fps must be an integer in 1..240"),
        ({"frames_per_period": 0}, "frames_per_period must be an integer"),
        ({"periods": 1e308}, "periods/frames_per_period: the run needs inf"),
    ):
        with pytest.raises(ArgumentError, match="^" + start.replace("(", r"\(")):
            render.render_video(SleighParams(), out=str(tmp_path / "v.mp4"), **kw)
    assert os.listdir(tmp_path) == []


def _run(argv, capsys):
    code = main(argv)
    cap = capsys.readouterr()
    return code, cap.out, cap.err


def test_start_spread_refused_by_the_library_is_named_by_its_flag(monkeypatch, capsys):
    # the flag's own range is the library's; with the library's bound lowered the library
    # refuses, and the CLI names the flag the user gave
    monkeypatch.setattr(chaos.attractors, "MAX_START_SPREAD", 0.05)
    code, out, err = _run(
        [
            "lyapunov",
            "--starts",
            "2",
            "--start-spread",
            "0.1",
            "--transient",
            "0",
            "--periods",
            "2",
            "--json",
        ],
        capsys,
    )
    assert code == 2 and out == ""
    assert err == (
        "sleigh-mj lyapunov: --start-spread must be a finite number with 0 < R <= 0.05, got 0.1\n"
    ), err


@pytest.mark.parametrize(
    "command",
    [["validate", "--periods", "1"], ["realize", "--knife", "damper", "--sweep", "k:1:10:2"]],
)
def test_steps_per_period_17_is_named_as_given(command, capsys):
    code, out, err = _run(command + ["--steps-per-period", "17", "--json"], capsys)
    assert code == 2 and out == ""
    assert err == (
        f"sleigh-mj {command[0]}: --steps-per-period must be a multiple of 16 (the "
        "samples a period the comparison records), got 17\n"
    ), err
    assert "--samples" not in err


def test_the_compared_samples_are_the_libraries_defaults():
    from sleigh_mj import crossval, knives

    for fn in (crossval.validate, knives.validate):
        assert inspect.signature(fn).parameters["samples"].default == commands.VALIDATE_SAMPLES


def test_a_quoted_argument_error_is_named_by_its_flag(tmp_path, capsys):
    # charts quotes the parameter's refusal after the axis's flag
    code, _, err = _run(
        [
            "chart",
            "--kind",
            "lyapunov",
            "--x",
            "mu:0.5:1.5:3",
            "--y",
            "s:1:2:2",
            "--out",
            str(tmp_path / "c.npz"),
        ],
        capsys,
    )
    assert code == 2 and err == "sleigh-mj chart: --x: --mu must satisfy 0 < mu < 1, got 1.5\n"
    assert os.listdir(tmp_path) == []


def test_a_quoted_refusal_keeps_every_argument(tmp_path):
    # the axis and the parameter its value broke, each renamed by the command line's table
    from sleigh_mj import charts

    with pytest.raises(ArgumentError) as e:
        charts.chart(
            "lyapunov",
            preset("fig2"),
            ("mu", 0.5, 1.5, 3),
            ("s", 1, 2, 2),
            out=str(tmp_path / "c.npz"),
        )
    assert e.value.names == ("x", "mu") and str(e.value) == "x: mu must satisfy 0 < mu < 1, got 1.5"
    back = pickle.loads(pickle.dumps(e.value))
    assert back.text({"x": "--x", "mu": "--mu"}.get) == "--x: --mu must satisfy 0 < mu < 1, got 1.5"
    with pytest.raises(ArgumentError) as e:  # a grid's counts: the label keeps "counts"
        charts.chart(
            "instability",
            preset("fig2"),
            ("mu", 0.1, 0.2, 2 * 10**6),
            ("s", 1, 2, 2 * 10**6),
            out=str(tmp_path / "c.npz"),
        )
    assert e.value.names == ("x", "y") and str(e.value) == (
        "x/y counts: the run needs 437 TiB of memory, more than the limit 8 GiB; lower x/y counts"
    )
    assert os.listdir(tmp_path) == []


def test_momentum_note_names_the_flags(capsys):
    code, out, err = _run(["momentum", "--nu1", "5000", "--periods", "1", "--json"], capsys)
    assert code == 0, err
    note = json.loads(out)["averaged_note"]
    assert note.startswith("eq 18 is this stiff") and note.endswith("lower --nu1 or --nu3"), note


class _Lost(RuntimeError):
    pass


def _patch_run(monkeypatch, command, run):
    """The command table's runner of ``command`` replaced by ``run``, for this test."""
    import dataclasses

    c = dataclasses.replace(commands.COMMANDS[command], run=run)
    monkeypatch.setitem(commands.COMMANDS, command, c)


@pytest.mark.parametrize(
    "exc,status,line",
    [
        (
            ArgumentError("spread", "{arg} must be > 0, got -1"),
            2,
            "sleigh-mj lyapunov: --start-spread must be > 0, got -1",
        ),
        (
            ArgumentError("frames_per_period", "{arg} must be > 0"),
            2,
            "sleigh-mj lyapunov: frames_per_period must be > 0",
        ),  # no such flag: the Python name
        (
            ValueError("--knife must be one of damper, skate, wheel"),
            2,
            "sleigh-mj lyapunov: --knife must be one of damper, skate, wheel",
        ),  # older text as it is
        (
            reduced.DivergenceError("the orbit escaped\nmore"),
            1,
            "sleigh-mj lyapunov: error: the orbit escaped",
        ),
        (errors.SimulationError("unstable"), 1, "sleigh-mj lyapunov: error: unstable"),
        (
            errors.ModelError("set opt.integrator to implicit"),
            1,
            "sleigh-mj lyapunov: error: set opt.integrator to implicit",
        ),
        (errors.RenderError("no OpenGL"), 1, "sleigh-mj lyapunov: error: no OpenGL"),
        (
            errors.WriteError(28, "No space left on device", "x.npz"),
            1,
            "sleigh-mj lyapunov: error: cannot write x.npz: No space left on device",
        ),
        (
            MemoryError(),
            1,
            "sleigh-mj lyapunov: error: out of memory; lower --periods or the grid's counts",
        ),
    ],
)
def test_exit_status_by_type(monkeypatch, capsys, exc, status, line):
    def fail(args):
        raise exc

    _patch_run(monkeypatch, "lyapunov", fail)
    code, out, err = _run(["lyapunov", "--json"], capsys)
    assert (code, err) == (status, line + "\n")


def test_mujoco_instability_exits_1_and_a_bug_keeps_its_traceback(monkeypatch, capsys):
    from sleigh_mj import fullbody

    for exc in (
        fullbody.MuJoCoWarning("MuJoCo warning mjWARN_BADQACC"),
        fullbody.ConstraintLost("the knife edge is off"),
    ):
        _patch_run(monkeypatch, "monodromy", lambda args, exc=exc: (_ for _ in ()).throw(exc))
        code, _, err = _run(["monodromy"], capsys)
        assert (
            code == 1 and err.startswith("sleigh-mj monodromy: error: ") and err.count("\n") == 1
        ), err
    _patch_run(monkeypatch, "monodromy", lambda args: (_ for _ in ()).throw(_Lost("bug")))
    with pytest.raises(_Lost):
        main(["monodromy"])


def test_a_real_runtime_failure_exits_1_with_one_line(capsys):
    code, out, err = _run(["monodromy", "--p0", "2e8", "--json"], capsys)
    assert code == 1 and out == ""
    assert err == (
        "sleigh-mj monodromy: error: the orbit escapes (|p| or |z| > 1e+08) or "
        "overflows within the period: no monodromy matrix\n"
    ), err
