"""Command line: JSON keys, files written, and bad input (status 2, one line, no file)."""

import contextlib
import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import NO_MOUNT, PY, cli, docs_text, files, refused, signal_when, tmpfs

from sleigh_mj import SleighParams, averaging, limits, preset, reduced
from sleigh_mj.cli import main
from sleigh_mj.params import MUJOCO_LIMITS, PARAM_LIMITS, PARAM_NAMES
from sleigh_mj.runtime import io as _io


def run(args, capsys):
    code = main(args)
    out, err = capsys.readouterr()
    return code, out, err


def test_simulate_reduced_writes_arrays_and_provenance(tmp_path, capsys):
    f = tmp_path / "run.npz"
    code, out, err = run(
        [
            "simulate",
            "--engine",
            "reduced",
            "--preset",
            "fig10g",
            "--p0",
            "1",
            "--q0",
            "0.2",
            "--periods",
            "3",
            "--out",
            str(f),
            "--json",
        ],
        capsys,
    )
    assert code == 0, err
    js = json.loads(out)
    assert js["path"] == str(f)
    d = _io.load_npz(f)
    for k in ("tau", "p", "q", "x", "y", "phi", "F", "poincare_p", "poincare_q"):
        assert k in d
    assert len(d["tau"]) == 3 * 16 + 1
    assert d["params"] == preset("fig10g").as_dict()
    assert "--preset fig10g" in d["command"]
    ref = reduced.poincare_map(preset("fig10g"), 1, 0.2, 3)
    assert np.allclose(d["poincare_p"], ref[:, 0], atol=1e-14)


def test_momentum_keys_and_values(capsys):
    code, out, _ = run(["momentum", "--preset", "fig2", "--periods", "1000", "--json"], capsys)
    assert code == 0
    js = json.loads(out)
    for k in ("p_final_numeric", "p_final_averaged", "p_steady_eq22", "accelerating"):
        assert k in js
    assert js["accelerating"] is True
    assert abs(js["p_final_numeric"] - js["p_final_averaged"]) < 0.02 * js["p_final_averaged"]
    assert js["p_steady_eq22"] == pytest.approx(averaging.steady_momentum(preset("fig2")))


def test_flags_override_preset(capsys):
    code, out, _ = run(
        ["momentum", "--preset", "fig2", "--mu", "0.25", "--periods", "2", "--json"], capsys
    )
    js = json.loads(out)
    assert js["params"]["mu"] == 0.25 and js["params"]["s"] == 3.0


def test_presets_lists_all(capsys):
    code, out, _ = run(["presets", "--json"], capsys)
    js = json.loads(out)
    assert "fig13c" in js and "description" in js["fig5b"]


@pytest.mark.parametrize(
    "args,flag",
    [
        (["--mu", "1.5"], "--mu"),
        (["--mu", "nan"], "--mu"),
        (["--I0", "-1"], "--I0"),
        (["--eps", "inf"], "--eps"),
        (["--nu1", "-0.1"], "--nu1"),
        (["--nu3", "abc"], "--nu3"),
        (["--preset", "nope"], "--preset"),
        (["--periods", "0"], "--periods"),
        (["--periods", "-3"], "--periods"),
    ],
)
def test_bad_input_exit_2_one_line_no_file(tmp_path, capsys, args, flag):
    f = tmp_path / "x.npz"
    base = ["simulate", "--periods", "2", "--out", str(f)]
    code, out, err = run(base + args, capsys)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and flag in lines[0]
    assert "Traceback" not in err
    assert not f.exists() and not list(tmp_path.iterdir())


def test_console_script_bad_input_has_no_traceback(tmp_path):
    r = subprocess.run(
        [sys.executable, "-m", "sleigh_mj.cli", "momentum", "--mu", "2", "--json"],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2
    assert r.stdout == ""
    assert r.stderr.count("\n") == 1 and "0 < mu < 1" in r.stderr


def test_escape_is_a_clear_error(tmp_path, capsys):
    f = tmp_path / "x.npz"
    code, out, err = run(
        [
            "simulate",
            "--preset",
            "fig5a",
            "--p0",
            "0.1",
            "--q0",
            "0.1",
            "--periods",
            "100000",
            "--out",
            str(f),
        ],
        capsys,
    )
    assert code == 1 and "escaped" in err and len(err.strip().splitlines()) == 1
    assert not f.exists()


@pytest.mark.validation
def test_bench_quick_json(capsys):
    code, out, _ = run(["bench", "--quick", "--json"], capsys)
    js = json.loads(out)
    assert js["reduced_periods_per_s"] > 0 and js["scipy_periods_per_s"] > 0
    # matched accuracy: ours is at least as accurate as scipy's rtol=1e-10 run
    assert js["reduced_err"] <= max(js["scipy_err"], 1e-12)
    # and with the tangent dynamics (state and one-period tangent matrix)
    assert js["lyapunov_err"] <= max(js["scipy_lyapunov_err"], 1e-12)
    for key in (
        "lyapunov_periods_per_s",
        "lyapunov_single_orbit_periods_per_s",
        "scipy_lyapunov_periods_per_s",
        "chart_periods_per_s",
        "basins_periods_per_s",
        "basins_100x100_projected_s",
        "chart_dask_local_periods_per_s",
        "chart_dask_local_efficiency",
        "mujoco_rollout_threads_speedup",
        "fullbody_chart_point_s",
    ):
        assert js[key] > 0
    # the same chart on the Dask LocalCluster and the local pool; rollout threads
    assert js["chart_dask_identical"] is True and js["mujoco_rollout_identical"] is True


@pytest.mark.parametrize(
    "args,flags,needs",
    [
        (
            ["lyapunov", "--start-spread", "0.5", "--seed", "5"],
            "--start-spread, --seed",
            "--starts",
        ),
        (["lyapunov", "--start-from", "given"], "--start-from", "--starts"),
        (
            ["validate", "--scheduler", "local:2", "--workers", "3", "--transient", "5"],
            "--transient, --workers, --scheduler",
            "--statistics",
        ),
        (
            [
                "chart",
                "--engine",
                "reduced",
                "--steps-per-period",
                "100",
                "--threads",
                "4",
                "--kind",
                "lyapunov",
                "--x",
                "mu:0.1:0.2:1",
                "--y",
                "s:0:1:1",
                "--out",
                "{d}/c.npz",
            ],
            "--steps-per-period, --threads",
            "--engine mujoco",
        ),
        (
            [
                "chart",
                "--steps-per-period",
                "100",
                "--kind",
                "lyapunov",
                "--x",
                "mu:0.1:0.2:1",
                "--y",
                "s:0:1:1",
                "--out",
                "{d}/c.npz",
            ],
            "--steps-per-period",
            "--engine mujoco",
        ),
        (
            ["simulate", "--steps-per-period", "100", "--periods", "1", "--out", "{d}/s.npz"],
            "--steps-per-period",
            "--engine mujoco",
        ),
    ],
)
def test_flags_unused_in_the_mode_given_are_refused(tmp_path, capsys, args, flags, needs):
    code, out, err = run([a.format(d=tmp_path) for a in args] + ["--json"], capsys)
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1, err
    assert f": {flags} " in err and f"only with {needs}" in err, err
    assert list(tmp_path.iterdir()) == []


def test_defaults_of_mode_flags_are_not_refused(tmp_path, capsys):
    # the same modes with the flags left at their defaults run (and the flags where they
    # are used are accepted)
    code, out, err = run(["lyapunov", "--transient", "0", "--periods", "2", "--json"], capsys)
    assert code == 0, err
    code, out, err = run(
        [
            "lyapunov",
            "--starts",
            "2",
            "--start-spread",
            "0.5",
            "--seed",
            "5",
            "--transient",
            "0",
            "--periods",
            "2",
            "--json",
        ],
        capsys,
    )
    assert code == 0 and json.loads(out)["seed"] == 5, err
    code, out, err = run(
        [
            "chart",
            "--kind",
            "lyapunov",
            "--x",
            "mu:0.1:0.2:1",
            "--y",
            "s:0:1:1",
            "--transient",
            "0",
            "--periods",
            "2",
            "--workers",
            "1",
            "--out",
            str(tmp_path / "c.npz"),
            "--json",
        ],
        capsys,
    )
    assert code == 0, err


def test_a_file_in_the_way_of_the_chart_parts_is_exit_2(tmp_path, capsys):
    (tmp_path / "c.npz.parts").write_text("x")
    code, out, err = run(
        [
            "chart",
            "--kind",
            "lyapunov",
            "--x",
            "mu:0.1:0.2:1",
            "--y",
            "s:0:1:1",
            "--transient",
            "0",
            "--periods",
            "2",
            "--workers",
            "1",
            "--out",
            str(tmp_path / "c.npz"),
            "--json",
        ],
        capsys,
    )
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1, err
    assert "--out" in err and "c.npz.parts" in err and "is a file" in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.npz.parts"]


README = __import__("pathlib").Path(__file__).resolve().parents[2] / "README.md"


def test_version_prints_and_exits_0(capsys):
    import sleigh_mj

    code, out, err = run(["--version"], capsys)
    assert code == 0 and out.strip() == f"sleigh-mj {sleigh_mj.__version__}" and err == ""


def test_samples_message_and_readme_say_it_divides_the_steps(tmp_path, capsys):
    code, out, err = run(
        ["simulate", "--periods", "1", "--samples", "48", "--out", str(tmp_path / "s.npz")], capsys
    )
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert "--samples must divide the 64 Runge-Kutta steps of a period (16, 32 or 64)" in err, err
    assert "(16, 32 or 64 at 64 steps" in docs_text()
    assert list(tmp_path.iterdir()) == []


def test_readme_cites_only_files_of_the_repository():
    import re

    root = README.parent
    for name in set(re.findall(r"`([A-Z][A-Za-z_]*\.md)`", docs_text())):
        assert (root / name).exists(), name


def _helps():
    from sleigh_mj.cli import build_parser

    top = build_parser()
    sub = next(a for a in top._actions if a.__class__.__name__ == "_SubParsersAction")
    return sub.choices


def test_help_of_each_sub_command_shows_every_default():
    import argparse
    import re

    for cmd, p in _helps().items():
        text = p.format_help()
        for a in p._actions:
            if (
                not a.option_strings
                or a.default in (None, False, argparse.SUPPRESS)
                or a.required
                or a.dest == "help"
            ):
                continue
            flag = max(a.option_strings, key=len)
            at = re.search(r"\n  " + re.escape(flag) + r"[ \n]", text)  # its own entry
            part = text[at.end() :].split("\n  -", 1)[0]
            assert "default" in part, (cmd, flag, part)
            assert str(a.default) in part.replace("'", ""), (cmd, flag, part)


def test_regime_codes_named_in_chart_help_and_readme():
    from sleigh_mj import chaos

    text = " ".join(_helps()["chart"].format_help().split())
    readme = docs_text()
    for code, name in chaos.REGIME_NAMES.items():
        if code > 1 and code <= chaos.MAX_PERIOD:
            continue  # period-k, named once as a range
        assert f"{code} {name}" in text, (code, name)
        assert f"`{code}` {name}" in readme, (code, name)
    assert "2..16 period-k" in text and "`2..16` period-k" in readme


# --- hostile input (moved from test_hostile_input.py) ---
# Every flag at and beyond its range through ``main`` (or a subprocess where the process
# matters: another user, signals).  Each refused case asserts the exit status, exactly one
# line on stderr (captured at the file-descriptor level), nothing on stdout under ``--json``
# and no file or temporary file left (``conftest.refused``, ``conftest.files``).  The "rowN"
# ids and docstrings name the row of the hostile-input table that a case came from.

# the sub-commands with the least that reaches their checks


def base(cmd, d):
    d = Path(d)
    return {
        "simulate": ["simulate", "--periods", 2, "--out", d / "s.npz"],
        "momentum": ["momentum", "--periods", 2],
        "validate": ["validate", "--periods", 1],
        "lyapunov": ["lyapunov", "--transient", 0, "--periods", 10],
        "monodromy": ["monodromy"],
        "orbit-diagram": [
            "orbit-diagram",
            "--vary",
            "mu:0.1:0.2:2",
            "--transient",
            0,
            "--keep",
            2,
            "--lyap-periods",
            0,
            "--out",
            d / "o.npz",
        ],
        "chart": [
            "chart",
            "--kind",
            "lyapunov",
            "--x",
            "mu:0.1:0.2:1",
            "--y",
            "s:0:1:1",
            "--transient",
            0,
            "--periods",
            2,
            "--out",
            d / "c.npz",
        ],
        "render": ["render", "--periods", 1, "--out", d / "v.mp4"],
        "bench": ["bench", "--quick"],
    }[cmd] + ["--json"]


PARAM_COMMANDS = [
    "simulate",
    "momentum",
    "validate",
    "lyapunov",
    "monodromy",
    "orbit-diagram",
    "chart",
    "render",
    "bench",
]


def _beyond(name):
    lo, hi, lo_open, hi_open = PARAM_LIMITS[name]
    return [
        float(lo if lo_open else np.nextafter(lo, -np.inf)),
        float(hi if hi_open else np.nextafter(hi, np.inf)),
    ]


# every parameter has a finite range (row 3); negative values are values (row 15)


@pytest.mark.parametrize("cmd", PARAM_COMMANDS)
@pytest.mark.parametrize("name", PARAM_NAMES, ids=[f"row3-{n}" for n in PARAM_NAMES])
def test_each_parameter_just_beyond_its_range_is_refused(tmp_path, capfd, cmd, name):
    for v in _beyond(name) + [1e308, -1e308, "-inf", "nan"]:
        line = refused(
            cli(base(cmd, tmp_path) + [f"--{name}", repr(v) if isinstance(v, float) else v], capfd)
        )
        assert f"--{name} must satisfy" in line and re.search(r"<=? " + name + " <", line)
    assert files(tmp_path) == []


@pytest.mark.parametrize("name", PARAM_NAMES, ids=[f"row3-{n}" for n in PARAM_NAMES])
def test_each_parameter_at_its_range_is_computed(capfd, name):
    """At the ends of the range (just inside for mu's open ends): finite numbers, or, for
    the frictions at 1e6, the step policy's one-line refusal saying what it would need."""
    lo, hi, lo_open, hi_open = PARAM_LIMITS[name]
    for v in (np.nextafter(lo, hi) if lo_open else lo, np.nextafter(hi, lo) if hi_open else hi):
        SleighParams(**{name: v})  # accepted by the library
        code, out, err = cli(["monodromy", f"--{name}", repr(float(v)), "--json"], capfd)
        if name in ("nu1", "nu3") and v == hi:
            refused(
                (code, out, err),
                match=r"needs .* Runge-Kutta steps a period, more than "
                r"the limit 65536",
            )
            continue
        if name == "eps" and v == hi:  # the drive is violent enough to escape at once
            refused(
                (code, out, err),
                status=1,
                match=r"escapes .* within the period: no "
                r"monodromy matrix",
            )
            continue
        assert code == 0, err
        js = json.loads(out)
        assert np.isfinite(js["matrix"]).all() and np.isfinite(js["multipliers_abs"]).all()


def test_overflowing_values_are_refused_naming_the_flag(tmp_path, capfd):
    """Row 3: values whose derived quantities overflow are refused, naming the flag."""
    for args, flag in (
        (["momentum", "--I0", "1e308"], "--I0"),
        (["momentum", "--a", "1e200"], "--a"),
        (["momentum", "--s", "1e160"], "--s"),
        (["momentum", "--nu1", "1e308"], "--nu1"),
        (["momentum", "--eps", "1e308"], "--eps"),
        (["orbit-diagram", "--vary", "a:1e308:-1e308:3", "--out", tmp_path / "o.npz"], "--a"),
    ):
        line = refused(cli(args + ["--json"], capfd))
        assert flag in line
    assert files(tmp_path) == []
    with pytest.raises(ValueError, match=r"^a must satisfy -1e\+06 <= a <= 1e\+06"):
        SleighParams(a=1e200).J


@pytest.mark.parametrize(
    "v", ["-inf", "-nan", "-Infinity"], ids=["row15--inf", "row15--nan", "row15--Infinity"]
)
def test_negative_non_finite_values_reach_the_range_check(capfd, v):
    for flag, match in (
        ("--p0", r"--p0 must be a finite number"),
        ("--a", r"--a must satisfy -1e\+06 <= a <= 1e\+06"),
    ):
        line = refused(cli(["monodromy", flag, v, "--json"], capfd), match=match)
        assert "expected one argument" not in line


@pytest.mark.parametrize(
    "v",
    ["-1e5", "-.5", "-1", "-1E+2", "-0"],
    ids=["row15--1e5", "row15--.5", "row15--1", "row15--1E+2", "row15--0"],
)
def test_negative_numbers_are_values(capfd, v):
    code, out, err = cli(["monodromy", "--s", v, "--p0", v, "--json"], capfd)
    assert code == 0, err
    assert json.loads(out)["params"]["s"] == float(v)


# work and memory estimated first (row 5)


@pytest.mark.parametrize(
    "args,match",
    [
        pytest.param(
            ["momentum", "--periods", "1e12"],
            r"--periods: the run needs 6\.4e\+13 Runge-Kutta steps",
            id="row5-momentum",
        ),
        pytest.param(
            ["lyapunov", "--periods", "1e11"],
            r"--transient/--periods: .* more than the limit 1e\+12",
            id="row5-lyapunov",
        ),
        pytest.param(
            ["simulate", "--periods", "1e9", "--out", "{d}/s.npz"],
            r"--out .* the output needs about 1\.4 TiB|--periods: .* of memory",
            id="row5-simulate-output",
        ),
        pytest.param(
            ["simulate", "--engine", "mujoco", "--periods", "1e8", "--out", "{d}/s.npz"],
            r"--periods: .*MuJoCo steps",
            id="row5-simulate-mujoco",
        ),
        pytest.param(
            [
                "chart",
                "--kind",
                "lyapunov",
                "--x",
                "mu:0.1:0.9:100000",
                "--y",
                "s:0:1:100000",
                "--out",
                "{d}/c.npz",
            ],
            r"--x/--y counts: the run needs 1\.09 TiB of memory, more than the limit 8 GiB",
            id="row5-chart-memory",
        ),
        pytest.param(
            [
                "chart",
                "--kind",
                "regime",
                "--x",
                "mu:0.1:0.9:1000",
                "--y",
                "s:0:1:1000",
                "--periods",
                "1000000",
                "--out",
                "{d}/c.npz",
            ],
            r"--periods: .*Runge-Kutta steps",
            id="row5-chart-steps",
        ),
        pytest.param(
            [
                "orbit-diagram",
                "--vary",
                "mu:0.1:0.9:1000",
                "--transient",
                "1e9",
                "--out",
                "{d}/o.npz",
            ],
            r"--transient.*Runge-Kutta steps",
            id="row5-orbit-diagram",
        ),
        pytest.param(
            ["render", "--periods", "1e308", "--out", "{d}/v.mp4"],
            r"--periods/--frames-per-period: the run needs inf video frames",
            id="row5-render-inf-frames",
        ),
        pytest.param(
            ["render", "--periods", "40000", "--out", "{d}/v.mp4"],
            r"more than the limit 1e\+06",
            id="row5-render-frames",
        ),
        pytest.param(
            ["validate", "--periods", "1e8"], r"--periods.*MuJoCo steps", id="row5-validate"
        ),
        pytest.param(
            ["validate", "--statistics", "--periods", "1e8", "--steps-per-period", "1600"],
            r"--periods/--steps-per-period: .*MuJoCo steps",
            id="row5-validate-statistics",
        ),
    ],
)
def test_work_and_memory_refused_up_front(tmp_path, capfd, args, match):
    t = time.perf_counter()
    refused(cli([a.format(d=tmp_path) for a in args] + ["--json"], capfd), match=match)
    assert time.perf_counter() - t < 5  # refused before the work, not after a silent minute
    assert files(tmp_path) == []


# only the flags a sub-command uses, no empty values (row 10)


@pytest.mark.parametrize(
    "args,match",
    [
        pytest.param(
            ["derive", "--check", "--mu", "5"],
            r"unrecognized arguments: --mu 5",
            id="row10-derive-mu",
        ),
        pytest.param(
            ["figures", "--only", "fig02", "--mu", "5", "--out-dir", "{d}/f"],
            r"unrecognized",
            id="row10-figures-mu",
        ),
        pytest.param(
            ["presets", "--mu", "2"], r"unrecognized arguments: --mu 2", id="row10-presets-mu"
        ),
        pytest.param(
            ["presets", "--preset", "nope"],
            r"--preset must be one of fig2, .*got 'nope'",
            id="row10-presets-unknown",
        ),
        pytest.param(
            ["presets", "--preset", ""], r"--preset must not be empty", id="row10-presets-empty"
        ),
        pytest.param(
            ["momentum", "--preset", ""],
            r"--preset must not be empty",
            id="row10-momentum-preset-empty",
        ),
        pytest.param(
            [
                "chart",
                "--kind",
                "lyapunov",
                "--x",
                "mu:0.1:0.2:1",
                "--y",
                "s:0:1:1",
                "--out",
                "{d}/c.npz",
                "--png",
                "",
            ],
            r"--png must not be empty",
            id="row10-chart-png-empty",
        ),
        pytest.param(
            ["orbit-diagram", "--vary", "", "--out", "{d}/o.npz"],
            r"--vary must not be empty",
            id="row10-orbit-diagram-vary-empty",
        ),
        pytest.param(
            ["simulate", "--periods", "1", "--out", ""],
            r"--out must not be empty",
            id="row10-simulate-out-empty",
        ),
        pytest.param(
            ["render", "--periods", "1", "--out", " "],
            r"--out must not be empty",
            id="row10-render-out-blank",
        ),
        pytest.param(
            ["figures", "--out-dir", ""],
            r"--out-dir must not be empty",
            id="row10-figures-out-dir-empty",
        ),
        pytest.param(
            ["figures", "--only", "", "--out-dir", "{d}/f"],
            r"--only must not be empty",
            id="row10-figures-only-empty",
        ),
        pytest.param(
            ["figures", "--only", "fig99", "--out-dir", "{d}/f"],
            r"--only must name figures",
            id="row10-figures-only-unknown",
        ),
        pytest.param(["derive"], r"give --check and/or --latex", id="row10-derive-nothing"),
    ],
)
def test_only_the_flags_a_sub_command_uses_and_no_empty_values(tmp_path, capfd, args, match):
    refused(cli([a.format(d=tmp_path) for a in args] + ["--json"], capfd), match=match)
    assert files(tmp_path) == []


@pytest.mark.validation
def test_presets_one_and_derive_latex_json(capfd):
    """Row 10: ``presets --preset`` lists that one; ``derive --latex --json`` is one JSON
    object with the LaTeX in it."""
    code, out, err = cli(["presets", "--preset", "fig10g", "--json"], capfd)
    assert code == 0 and list(json.loads(out)) == ["fig10g"]
    code, out, err = cli(["derive", "--latex", "--json"], capfd)
    assert code == 0 and err == ""
    js = json.loads(out)  # one JSON object, the LaTeX in it
    assert "\\" in js["latex"] and len(out.strip().splitlines()) == 1


# the other flags at and beyond their ranges (not rows of the table)

_BEYOND = [
    ("simulate", "--periods", ["0", "-1", "1.5", "nan", "inf", "1e400", ""]),
    ("simulate", "--samples", ["15", "0", "17"]),
    ("simulate", "--engine", ["bogus", ""]),
    ("simulate", "--steps-per-period", ["15", "-inf"]),
    ("simulate", "--p0", ["inf", "-inf", "nan", "x"]),
    ("simulate", "--q0", ["inf", "nan"]),
    ("momentum", "--periods", ["0", "-2", "2.5"]),
    ("validate", "--periods", ["0"]),
    ("validate", "--steps-per-period", ["15", "1e300"]),
    ("validate", "--transient", ["-1"]),
    ("validate", "--workers", ["0", "257"]),
    ("lyapunov", "--transient", ["-1", "1e400"]),
    ("lyapunov", "--periods", ["1", "0"]),
    (
        "orbit-diagram",
        "--vary",
        [
            "mu:0.1:0.2:0",
            "mu:0.1:0.2:-2",
            "mu:0.1:0.2:1.5",
            "bogus:0:1:2",
            "mu:0:1",
            "mu:nan:1:2",
            "mu:0.1:inf:2",
            "mu:0:0.5:2",
        ],
    ),
    ("orbit-diagram", "--keep", ["0", "1"]),
    ("orbit-diagram", "--lyap-periods", ["-1"]),
    ("orbit-diagram", "--transient", ["-1"]),
    ("chart", "--kind", ["bogus"]),
    ("chart", "--x", ["s:0:1:1", "mu:0:1:0", "nu1:-1:1:2"]),
    ("chart", "--periods", ["1"]),
    ("chart", "--workers", ["0", "257"]),
    ("render", "--periods", ["0", "-1", "nan", "inf"]),
    ("render", "--fps", ["0", "241"]),
    ("render", "--frames-per-period", ["0", "1001"]),
    ("render", "--width", ["15", "3841", "17"]),
    ("render", "--height", ["14", "4000"]),
    ("render", "--camera", ["bogus"]),
]


@pytest.mark.parametrize("cmd,flag,bad", _BEYOND, ids=[f"{c}{f}" for c, f, _ in _BEYOND])
def test_other_flags_beyond_their_range(tmp_path, capfd, cmd, flag, bad):
    for v in bad:
        argv = base(cmd, tmp_path)
        i = argv.index(flag) if flag in argv else None
        if i is not None:
            argv = argv[:i] + argv[i + 2 :]
        line = refused(cli(argv + [flag, v], capfd))
        assert flag in line or (flag == "--x" and "--y" in line), line
    assert files(tmp_path) == []


_AT_ENDS = [
    ("simulate", "--periods", ["1", "1e6"]),
    ("simulate", "--samples", ["16", "64"]),
    ("simulate", "--steps-per-period", ["16"]),
    ("validate", "--workers", ["1", "256"]),
    ("validate", "--transient", ["0"]),
    ("lyapunov", "--periods", ["2"]),
    ("orbit-diagram", "--keep", ["2"]),
    ("orbit-diagram", "--lyap-periods", ["0"]),
    ("chart", "--periods", ["2"]),
    ("chart", "--workers", ["1", "256"]),
    ("render", "--fps", ["1", "240"]),
    ("render", "--frames-per-period", ["1", "1000"]),
    ("render", "--width", ["16", "3840"]),
    ("render", "--height", ["16", "3840"]),
    ("render", "--periods", ["1e-3", "1e4"]),
]


@pytest.mark.parametrize("cmd,flag,ok", _AT_ENDS, ids=[f"{c}{f}" for c, f, _ in _AT_ENDS])
def test_other_flags_at_their_range_ends_are_accepted(tmp_path, cmd, flag, ok):
    """Parsed as given (the run itself is tested at the lower ends below)."""
    from sleigh_mj.cli import build_parser

    for v in ok:
        argv = [str(a) for a in base(cmd, tmp_path)]
        if flag in argv:
            i = argv.index(flag)
            argv = argv[:i] + argv[i + 2 :]
        args = build_parser().parse_args(argv + [flag, v])
        assert getattr(args, flag[2:].replace("-", "_")) == float(v)


@pytest.mark.parametrize(
    "argv",
    [
        ["simulate", "--periods", "1", "--samples", "16", "--p0", "-1", "--out", "{d}/s.npz"],
        ["lyapunov", "--transient", "0", "--periods", "2"],
        [
            "orbit-diagram",
            "--vary",
            "mu:0.1:0.2:1",
            "--transient",
            "0",
            "--keep",
            "2",
            "--lyap-periods",
            "0",
            "--out",
            "{d}/o.npz",
        ],
        [
            "chart",
            "--kind",
            "instability",
            "--x",
            "mu:0.1:0.2:1",
            "--y",
            "nu1:0:0.1:1",
            "--periods",
            "2",
            "--workers",
            "1",
            "--out",
            "{d}/c.npz",
        ],
        ["momentum", "--periods", "1e3"],  # an integer written as a float is an integer
    ],
    ids=["simulate", "lyapunov", "orbit-diagram", "chart", "momentum-float-integer"],
)
def test_flags_at_their_lower_ends_run(tmp_path, capfd, argv):
    code, out, err = cli([a.format(d=tmp_path) for a in argv] + ["--json"], capfd)
    assert code == 0, err
    json.loads(out)
    assert not [f for f in files(tmp_path) if ".tmp" in f or f.endswith(".parts")]


# output paths checked before any work (row 1)


def test_out_that_is_a_folder_or_under_a_file_is_refused_before_work(tmp_path, capfd):
    """Row 1: an output that is a folder, or whose folder is a file, is refused at once."""
    (tmp_path / "d.npz").mkdir()
    (tmp_path / "v.mp4").mkdir()
    (tmp_path / "p.png").mkdir()
    (tmp_path / "afile").write_text("x")
    before = files(tmp_path)
    cases = [
        (["simulate", "--periods", "2", "--out", tmp_path / "d.npz"], r"--out .* is a folder"),
        (
            ["simulate", "--periods", "2", "--out", tmp_path / "afile/x/s.npz"],
            r"--out .*afile' is a file, not a folder",
        ),
        (["orbit-diagram", "--vary", "mu:0.1:0.2:2", "--out", tmp_path / "d.npz"], "is a folder"),
        (
            [
                "chart",
                "--kind",
                "lyapunov",
                "--x",
                "mu:0.1:0.2:1",
                "--y",
                "s:0:1:1",
                "--out",
                tmp_path / "d.npz",
            ],
            "is a folder",
        ),
        (
            [
                "chart",
                "--kind",
                "lyapunov",
                "--x",
                "mu:0.1:0.2:1",
                "--y",
                "s:0:1:1",
                "--out",
                tmp_path / "c.npz",
                "--png",
                tmp_path / "p.png",
            ],
            r"--png .* is a folder",
        ),
        (
            [
                "orbit-diagram",
                "--vary",
                "mu:0.1:0.2:2",
                "--out",
                tmp_path / "o.npz",
                "--png",
                tmp_path / "afile/p.png",
            ],
            r"--png .* is a file, not a folder",
        ),
        (["render", "--periods", "1", "--out", tmp_path / "v.mp4"], r"--out .* is a folder"),
        (["render", "--periods", "1", "--out", tmp_path / "afile/v.mp4"], "not a folder"),
        (["figures", "--out-dir", tmp_path / "afile"], r"--out-dir .* is a file, not a folder"),
        (["figures", "--out-dir", tmp_path / "afile/sub"], r"--out-dir .* is a file"),
    ]
    for argv, match in cases:
        t = time.perf_counter()
        refused(cli(argv + ["--json"], capfd), match=match)
        assert time.perf_counter() - t < 5
    assert files(tmp_path) == before


OUT_CASES = [
    (["simulate", "--periods", "2", "--out", "{d}/s.npz"], "--out"),
    (["orbit-diagram", "--vary", "mu:0.1:0.2:2", "--out", "{d}/o.npz"], "--out"),
    (
        [
            "chart",
            "--kind",
            "lyapunov",
            "--x",
            "mu:0.1:0.2:1",
            "--y",
            "s:0:1:1",
            "--out",
            "{d}/c.npz",
        ],
        "--out",
    ),
    (
        [
            "chart",
            "--kind",
            "lyapunov",
            "--x",
            "mu:0.1:0.2:1",
            "--y",
            "s:0:1:1",
            "--out",
            "/tmp/{n}/c.npz",
            "--png",
            "{d}/c.png",
        ],
        "--png",
    ),
    (["render", "--periods", "1", "--out", "{d}/v.mp4"], "--out"),
    (["figures", "--only", "fig02", "--out-dir", "{d}/figs"], "--out-dir"),
]


@pytest.mark.skipif(NO_MOUNT is not None, reason=str(NO_MOUNT))
def test_full_and_read_only_filesystems_refused_before_work(capfd):
    """Row 1: a full or read-only filesystem under every output flag, refused before work."""
    n = f"h13-{os.getpid()}"
    for kind in ("full", "ro"):
        with tmpfs(full=kind == "full", ro=kind == "ro") as d:
            before = files(d)
            for argv, flag in OUT_CASES:
                line = refused(cli([a.format(d=d, n=n) for a in argv] + ["--json"], capfd))
                assert line.split(": ", 1)[1].startswith(flag), line
                assert (
                    ("Read-only file system" in line)
                    if kind == "ro"
                    else ("free in" in line or "No space left" in line)
                ), line
            assert files(d) == before
    assert not os.path.exists(f"/tmp/{n}")


@pytest.mark.skipif(NO_MOUNT is not None, reason=str(NO_MOUNT))
def test_write_that_fails_at_the_end_exit_1_no_partial_file(capfd, monkeypatch):
    """Row 1: a write that fails after the free-space check is exit 1, no partial file."""
    with tmpfs("256k", leave=48 * 1024) as d:
        before = files(d)
        monkeypatch.setattr(_io, "free_bytes", lambda folder: 10**12)  # the check is fooled
        code, out, err = cli(
            ["simulate", "--periods", "200", "--out", d / "s.npz", "--json"], capfd
        )
        line = refused((code, out, err), status=1, match=r"error: cannot write .*No space left")
        assert files(d) == before, line


def _run_as_nobody(argvs, cwd):
    """Run ``main(argv)`` for each argv in a forked child as uid/gid 65534 (no exec: the
    interpreter may live where that user cannot read); returns ``[(code, out, err)]``."""
    import io

    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child
        try:
            os.close(r)
            os.chdir(cwd)
            os.setgid(65534)
            os.setuid(65534)
            res = []
            for a in argvs:
                o, e = io.StringIO(), io.StringIO()
                with contextlib.redirect_stdout(o), contextlib.redirect_stderr(e):
                    c = main(a)
                res.append([c, o.getvalue(), e.getvalue()])
            os.write(w, json.dumps(res).encode())
        finally:
            os._exit(0)
    os.close(w)
    with os.fdopen(r, "rb") as f:
        data = f.read()
    os.waitpid(pid, 0)
    assert data, "the child as uid 65534 failed"
    return json.loads(data)


@pytest.mark.skipif(
    os.geteuid() != 0,
    reason="needs root to os.setuid to an unprivileged user (a root process ignores chmod)",
)
def test_unwritable_folder_as_unprivileged_user():
    """Row 1: a folder the user cannot write, under every output flag: Permission denied."""
    top = Path(tempfile.mkdtemp())
    try:
        os.chmod(top, 0o755)  # readable, not writable, by uid 65534
        (top / "sub").mkdir(mode=0o755)
        n = f"h13n-{os.getpid()}"
        argvs = [[a.format(d=top / "sub", n=n) for a in argv] + ["--json"] for argv, _ in OUT_CASES]
        res = _run_as_nobody(argvs, cwd=str(top))
        assert os.getuid() == 0
        for (_argv, flag), (code, out, err) in zip(OUT_CASES, res):
            line = refused((code, out, err))
            assert flag in line and "Permission denied" in line, line
        assert files(top) == ["sub"]
    finally:
        subprocess.run(["rm", "-rf", str(top)])


# SIGTERM like SIGINT (row 14)


def _handler_then(sig, seconds, caught):
    """A readiness test: ``sig`` is caught in the child (its handler is in place, read from
    /proc), then ``seconds`` more inside the run.  Python catches SIGINT from its start, so
    the CLI's own SIGTERM handler is what says that the command has started."""

    def ready(p):
        try:
            with open(f"/proc/{p.pid}/status") as f:
                mask = int(next(ln for ln in f if ln.startswith("SigCgt:")).split()[1], 16)
        except (OSError, StopIteration):
            return False
        if mask & (1 << (sig - 1)) and not caught:
            caught.append(time.time())
        return bool(caught) and time.time() - caught[0] > seconds

    return ready


@pytest.mark.validation
@pytest.mark.parametrize(
    "sig, status, words",
    [
        (signal.SIGTERM, 143, r"terminated \(SIGTERM\)"),
        (signal.SIGINT, 130, r"interrupted"),
    ],
    ids=["SIGTERM", "SIGINT"],
)
@pytest.mark.parametrize(
    "argv",
    [
        ["momentum", "--periods", "1e9", "--json"],
        [
            "lyapunov",
            "--preset",
            "fig10g",
            "--p0",
            "0.5",
            "--transient",
            "0",
            "--periods",
            "1e9",
            "--json",
        ],
    ],
    ids=["row14-momentum", "row14-lyapunov"],
)
def test_real_signal_inside_a_long_kernel_run(tmp_path, sig, status, words, argv):
    """One long compiled run (1e9 periods) answers a real SIGINT (Ctrl-C) or SIGTERM sent by
    os.kill within seconds, 1 s into the kernel: the kernels return to Python every segment
    of periods, and the CLI maps the signal to its status and one line."""
    caught = []
    code, out, err = signal_when(
        PY + argv, tmp_path, _handler_then(signal.SIGTERM, 1.0, caught), sig
    )
    refused((code, out, err), status=status, match=words)
    assert time.time() - caught[0] < 15
    assert files(tmp_path) == []


@pytest.mark.validation
@pytest.mark.parametrize(
    "sig, status, words, argv",
    [
        (signal.SIGINT, 130, r"interrupted", ["simulate", "--periods", "1e6", "--out", "si.npz"]),
        (
            signal.SIGTERM,
            143,
            r"terminated \(SIGTERM\)",
            ["validate", "--periods", "1e6", "--json"],
        ),
    ],
    ids=["row14-simulate-SIGINT", "row14-validate-SIGTERM"],
)
def test_real_signal_inside_a_long_trajectory_with_eq10(tmp_path, sig, status, words, argv):
    """A trajectory with eq 10 (``simulate``, ``validate``'s reduced leg: 1e6 periods, about a
    minute of compiled loop) answers a real signal sent inside that loop at once, with its
    status and one line, and leaves no file: the loop returns to Python every segment of
    steps.  The handler is in place before MuJoCo's import (about 2 s), so the signal is sent
    4 s after it."""
    caught = []
    code, out, err = signal_when(
        PY + argv, tmp_path, _handler_then(signal.SIGTERM, 4.0, caught), sig
    )
    refused((code, out, err), status=status, match=words)
    assert time.time() - caught[0] < 4.0 + 10
    assert files(tmp_path) == []


# the documentation's tables are the code's: generated at build time (docs/_ext/sleigh_docs.py)
# and included by the reliability guide


def test_readme_tables_match_the_limits():
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "docs" / "_ext"))
    import sleigh_docs

    from sleigh_mj.params import range_text

    guide = (Path(__file__).resolve().parents[2] / "docs" / "guides" / "reliability.md").read_text()
    assert "_generated/params.md" in guide and "_generated/limits.md" in guide
    sec = sleigh_docs.table_params() + sleigh_docs.table_limits()
    rows = {m[0]: m[1:] for m in re.findall(r"^\| `(\w+)` \| `?([^|`]+)`? \| (.*?) \|$", sec, re.M)}
    for name in PARAM_NAMES:
        assert rows[name][0] == range_text(name)
        mj = rows[name][1]
        assert (range_text(name, MUJOCO_LIMITS) in mj) if name in MUJOCO_LIMITS else mj == "same"
    for key in (
        "MAX_STEPS",
        "MAX_RK_STEPS",
        "MAX_MUJOCO_STEPS_PER_PERIOD",
        "MAX_MUJOCO_STEPS",
        "MAX_FRAMES",
    ):
        assert float(rows[key][0]) == getattr(limits, key), key
    assert rows["MAX_BYTES"][0] == limits.size_text(limits.MAX_BYTES).replace(".0", "")


@pytest.mark.parametrize(
    "argv, patch, line",
    [
        (
            ["robust", "--preset", "knife8"],
            "sleigh_mj.claims.sensitivity.robust",
            "no result written",
        ),
        (
            ["chart", "--kind", "lyapunov", "--x", "mu:0.8:0.9:3", "--y", "nu1:0.3:0.4:3"]
            + ["--out", "c.npz"],
            "sleigh_mj.chaos.charts.chart",
            "finished work is kept, rerun to resume",
        ),
        (
            ["validate", "--statistics", "--preset", "fig11c", "--p0", "5", "--out", "v.json"],
            "sleigh_mj.fullbody.statistics.validate_statistics",
            "finished work is kept, rerun to resume",
        ),
        (
            ["validate", "--preset", "fig2"],
            "sleigh_mj.fullbody.crossval.validate",
            "no result written",
        ),
    ],
)
def test_an_interrupted_run_says_what_it_keeps(argv, patch, line, capsys, monkeypatch, tmp_path):
    # "finished work is kept, rerun to resume" only where a rerun does resume (an --out
    # with parts); robust has no --out
    def stop(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(patch, stop)
    code, out, err = run(argv, capsys)
    assert code == 130 and err.count("\n") == 1 and "interrupted; " in err, err
    assert line in err, err


def test_figures_names_its_out_dir_for_a_scripts_output():
    # a figure script's chart or PNG that cannot be written names its out or png: figures
    # has neither flag, and says --out-dir (a full disk mid-run said "out")
    from sleigh_mj.cli import app as cli
    from sleigh_mj.errors import ArgumentError

    for arg in ("out", "png"):
        e = ArgumentError(arg, "{arg} 'f/fig08.npz': only 3 KiB free in 'f'")
        assert cli._message(e, "figures").startswith("--out-dir 'f/fig08.npz': only 3 KiB")


def test_a_signal_whose_interrupt_was_swallowed_still_ends_the_run(capsys, monkeypatch, tmp_path):
    # SIGINT raised inside a finaliser or a weakref callback is printed and ignored by
    # Python, and the run went on to exit 0 (figures, a cluster starting): the signal is
    # recorded, the next chunk stops on it, and the run exits 130 with its one line
    import signal

    from sleigh_mj import charts
    from sleigh_mj import executor as ex
    from sleigh_mj.runtime import io as _io

    seen = []

    def swallowed(*a, **k):
        try:  # as a finaliser does: the handler's exception is lost
            signal.raise_signal(signal.SIGINT)
        except KeyboardInterrupt:
            pass
        seen.append(list(_io.SIGNALLED))
        ex.run_chunks(ex.executor(workers=1), lambda t: t, {0: 1, 1: 2}, lambda i, r: None)
        seen.append("ran on")

    monkeypatch.setattr(charts, "chart", swallowed)
    monkeypatch.chdir(tmp_path)
    argv = ["chart", "--kind", "lyapunov", "--x", "mu:0.8:0.9:3", "--y", "nu1:0.3:0.4:3"]
    code, out, err = run([*argv, "--out", "c.npz"], capsys)
    assert seen == [[signal.SIGINT]] and code == 130, (seen, err)
    assert err.count("\n") == 1 and "interrupted; finished work is kept" in err
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # put back
    assert _io.SIGNALLED == []  # and nothing left to stop a later library call


def test_the_command_table_is_the_parser_and_light_commands_load_no_mujoco():
    import argparse

    from sleigh_mj.cli import app

    p = app.build_parser()
    (sub,) = [a for a in p._actions if isinstance(a, argparse._SubParsersAction)]
    assert list(sub.choices) == list(app.COMMANDS)
    for name, c in app.COMMANDS.items():
        assert sub.choices[name].get_default("func") is c.run, name
    assert {n for n, c in app.COMMANDS.items() if c.renders} == {"render"}
    # a command the table marks as needing no MuJoCo runs without importing it
    code = (
        "import sys; from sleigh_mj.cli import main; "
        "main(['momentum', '--preset', 'fig2', '--periods', '20', '--json']); "
        "print('mujoco' in sys.modules)"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip().splitlines()[-1] == "False"
    assert not app.COMMANDS["momentum"].needs_mujoco


def test_help_prints_for_the_program_and_every_command(capsys):
    # argparse %-formats the help texts: a bare "%" in one breaks --help
    from sleigh_mj.cli import app

    for argv in (["--help"], *([name, "--help"] for name in app.COMMANDS)):
        assert main(argv) == 0, argv
        out = capsys.readouterr().out
        assert out.startswith("usage: sleigh-mj"), argv
    assert "95 % bound" in main_help_text()


def main_help_text() -> str:
    from sleigh_mj.cli import build_parser

    return build_parser().format_help()
