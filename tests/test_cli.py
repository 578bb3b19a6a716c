"""Command line: JSON keys, files written, and bad input (status 2, one line, no file)."""

import json
import subprocess
import sys

import numpy as np
import pytest

from sleigh_mj import _io, averaging, preset, reduced
from sleigh_mj.cli import main


def run(args, capsys):
    code = main(args)
    out, err = capsys.readouterr()
    return code, out, err


def test_simulate_reduced_writes_arrays_and_provenance(tmp_path, capsys):
    f = tmp_path / "run.npz"
    code, out, err = run(["simulate", "--engine", "reduced", "--preset", "fig10g", "--p0", "1",
                          "--q0", "0.2", "--periods", "3", "--out", str(f), "--json"], capsys)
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
    code, out, _ = run(["momentum", "--preset", "fig2", "--mu", "0.25", "--periods", "2",
                        "--json"], capsys)
    js = json.loads(out)
    assert js["params"]["mu"] == 0.25 and js["params"]["s"] == 3.0


def test_presets_lists_all(capsys):
    code, out, _ = run(["presets", "--json"], capsys)
    js = json.loads(out)
    assert "fig13c" in js and "description" in js["fig5b"]


@pytest.mark.parametrize("args,flag", [
    (["--mu", "1.5"], "--mu"),
    (["--mu", "nan"], "--mu"),
    (["--I0", "-1"], "--I0"),
    (["--eps", "inf"], "--eps"),
    (["--nu1", "-0.1"], "--nu1"),
    (["--nu3", "abc"], "--nu3"),
    (["--preset", "nope"], "--preset"),
    (["--periods", "0"], "--periods"),
    (["--periods", "-3"], "--periods"),
])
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
    r = subprocess.run([sys.executable, "-m", "sleigh_mj.cli", "momentum", "--mu", "2",
                        "--json"], capture_output=True, text=True)
    assert r.returncode == 2
    assert r.stdout == ""
    assert r.stderr.count("\n") == 1 and "0 < mu < 1" in r.stderr


def test_escape_is_a_clear_error(tmp_path, capsys):
    f = tmp_path / "x.npz"
    code, out, err = run(["simulate", "--preset", "fig5a", "--p0", "0.1", "--q0", "0.1",
                          "--periods", "100000", "--out", str(f)], capsys)
    assert code == 1 and "escaped" in err and len(err.strip().splitlines()) == 1
    assert not f.exists()


def test_bench_quick_json(capsys):
    code, out, _ = run(["bench", "--quick", "--json"], capsys)
    js = json.loads(out)
    assert js["reduced_periods_per_s"] > 0 and js["scipy_periods_per_s"] > 0
    # matched accuracy: ours is at least as accurate as scipy's rtol=1e-10 run
    assert js["reduced_err"] <= max(js["scipy_err"], 1e-12)
    # and with the tangent dynamics (state and one-period tangent matrix)
    assert js["lyapunov_err"] <= max(js["scipy_lyapunov_err"], 1e-12)
    for key in ("lyapunov_periods_per_s", "lyapunov_single_orbit_periods_per_s",
                "scipy_lyapunov_periods_per_s", "chart_periods_per_s", "basins_periods_per_s",
                "basins_100x100_projected_s", "chart_dask_local_periods_per_s",
                "chart_dask_local_efficiency", "mujoco_rollout_threads_speedup",
                "fullbody_chart_point_s"):
        assert js[key] > 0
    # the same chart on the Dask LocalCluster and the local pool; rollout threads
    assert js["chart_dask_identical"] is True and js["mujoco_rollout_identical"] is True


@pytest.mark.parametrize("args,flags,needs", [
    (["lyapunov", "--start-spread", "0.5", "--seed", "5"], "--start-spread, --seed", "--starts"),
    (["lyapunov", "--start-from", "given"], "--start-from", "--starts"),
    (["validate", "--scheduler", "local:2", "--workers", "3", "--transient", "5"],
     "--transient, --workers, --scheduler", "--statistics"),
    (["chart", "--engine", "reduced", "--steps-per-period", "100", "--threads", "4", "--kind",
      "lyapunov", "--x", "mu:0.1:0.2:1", "--y", "s:0:1:1", "--out", "{d}/c.npz"],
     "--steps-per-period, --threads", "--engine mujoco"),
    (["chart", "--steps-per-period", "100", "--kind", "lyapunov", "--x", "mu:0.1:0.2:1", "--y",
      "s:0:1:1", "--out", "{d}/c.npz"], "--steps-per-period", "--engine mujoco"),
    (["simulate", "--steps-per-period", "100", "--periods", "1", "--out", "{d}/s.npz"],
     "--steps-per-period", "--engine mujoco"),
])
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
    code, out, err = run(["lyapunov", "--starts", "2", "--start-spread", "0.5", "--seed", "5",
                          "--transient", "0", "--periods", "2", "--json"], capsys)
    assert code == 0 and json.loads(out)["seed"] == 5, err
    code, out, err = run(["chart", "--kind", "lyapunov", "--x", "mu:0.1:0.2:1", "--y",
                          "s:0:1:1", "--transient", "0", "--periods", "2", "--workers", "1",
                          "--out", str(tmp_path / "c.npz"), "--json"], capsys)
    assert code == 0, err


def test_a_file_in_the_way_of_the_chart_parts_is_exit_2(tmp_path, capsys):
    (tmp_path / "c.npz.parts").write_text("x")
    code, out, err = run(["chart", "--kind", "lyapunov", "--x", "mu:0.1:0.2:1", "--y",
                          "s:0:1:1", "--transient", "0", "--periods", "2", "--workers", "1",
                          "--out", str(tmp_path / "c.npz"), "--json"], capsys)
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1, err
    assert "--out" in err and "c.npz.parts" in err and "is a file" in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.npz.parts"]


README = __import__("pathlib").Path(__file__).resolve().parents[1] / "README.md"


def test_version_prints_and_exits_0(capsys):
    import sleigh_mj

    code, out, err = run(["--version"], capsys)
    assert code == 0 and out.strip() == f"sleigh-mj {sleigh_mj.__version__}" and err == ""


def test_samples_message_and_readme_say_it_divides_the_steps(tmp_path, capsys):
    code, out, err = run(["simulate", "--periods", "1", "--samples", "48", "--out",
                          str(tmp_path / "s.npz")], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert "--samples must divide the 64 Runge-Kutta steps of a period (16, 32 or 64)" in err, err
    assert "(16, 32 or 64 at 64 steps" in " ".join(README.read_text().split())
    assert list(tmp_path.iterdir()) == []


def test_readme_cites_only_files_of_the_repository():
    import re

    root = README.parent
    for name in set(re.findall(r"`([A-Z][A-Za-z_]*\.md)`", README.read_text())):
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
            if not a.option_strings or a.default in (None, False, argparse.SUPPRESS) \
                    or a.required or a.dest == "help":
                continue
            flag = max(a.option_strings, key=len)
            at = re.search(r"\n  " + re.escape(flag) + r"[ \n]", text)  # its own entry
            part = text[at.end():].split("\n  -", 1)[0]
            assert "default" in part, (cmd, flag, part)
            assert str(a.default) in part.replace("'", ""), (cmd, flag, part)


def test_regime_codes_named_in_chart_help_and_readme():
    from sleigh_mj import chaos

    text = " ".join(_helps()["chart"].format_help().split())
    readme = " ".join(README.read_text().split())
    for code, name in chaos.REGIME_NAMES.items():
        if code > 1 and code <= chaos.MAX_PERIOD:
            continue  # period-k, named once as a range
        assert f"{code} {name}" in text, (code, name)
        assert f"`{code}` {name}" in readme, (code, name)
    assert "2..16 period-k" in text and "`2..16` period-k" in readme
