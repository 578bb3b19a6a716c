"""Hostile input (issue 13): every case of the issue's table, and every flag at and beyond
its range, through the command line (``main`` in this process, or a subprocess where the
process matters: another user, signals) or the library.

Each refused case asserts the exit status, exactly one line on stderr (captured at the
file-descriptor level, so MuJoCo's or ffmpeg's own text would count), nothing on stdout
under ``--json`` and no file or temporary file left.  Filesystem cases run as an
unprivileged user (``os.setuid`` in a child) and on small ``tmpfs`` mounts; where neither
is possible (not root, no mount) they are skipped with the reason.
"""

import contextlib
import json
import math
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

from sleigh_mj import SleighParams, chaos, charts, kernels, limits, preset, reduced
from sleigh_mj.cli import main
from sleigh_mj.params import MUJOCO_LIMITS, PARAM_LIMITS, PARAM_NAMES

PY = [sys.executable, "-m", "sleigh_mj.cli"]


def cli(argv, capfd):
    code = main([str(a) for a in argv])
    out, err = capfd.readouterr()
    return code, out, err


def files(d):
    """Every file and folder under ``d`` (temporary ones included)."""
    return sorted(str(p.relative_to(d)) for p in Path(d).rglob("*"))


def refused(res, *, status=2, match=None, json_out=True):
    code, out, err = res
    assert code == status, (code, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    if json_out:
        assert out == ""
    if match:
        assert re.search(match, lines[0]), lines[0]
    return lines[0]


# --- the sub-commands with the least that reaches their checks ------------------------

def base(cmd, d):
    d = Path(d)
    return {
        "simulate": ["simulate", "--periods", 2, "--out", d / "s.npz"],
        "momentum": ["momentum", "--periods", 2],
        "validate": ["validate", "--periods", 1],
        "lyapunov": ["lyapunov", "--transient", 0, "--periods", 10],
        "monodromy": ["monodromy"],
        "orbit-diagram": ["orbit-diagram", "--vary", "mu:0.1:0.2:2", "--transient", 0,
                          "--keep", 2, "--lyap-periods", 0, "--out", d / "o.npz"],
        "chart": ["chart", "--kind", "lyapunov", "--x", "mu:0.1:0.2:1", "--y", "s:0:1:1",
                  "--transient", 0, "--periods", 2, "--out", d / "c.npz"],
        "render": ["render", "--periods", 1, "--out", d / "v.mp4"],
        "bench": ["bench", "--quick"],
    }[cmd] + ["--json"]


PARAM_COMMANDS = ["simulate", "momentum", "validate", "lyapunov", "monodromy",
                  "orbit-diagram", "chart", "render", "bench"]


def _beyond(name):
    lo, hi, lo_open, hi_open = PARAM_LIMITS[name]
    return [float(lo if lo_open else np.nextafter(lo, -np.inf)),
            float(hi if hi_open else np.nextafter(hi, np.inf))]


# --- row 3: every parameter has a finite range; row 15: negative values --------------

@pytest.mark.parametrize("cmd", PARAM_COMMANDS)
@pytest.mark.parametrize("name", PARAM_NAMES)
def test_each_parameter_just_beyond_its_range_is_refused(tmp_path, capfd, cmd, name):
    for v in _beyond(name) + [1e308, -1e308, "-inf", "nan"]:
        line = refused(cli(base(cmd, tmp_path) + [f"--{name}", repr(v) if isinstance(v, float)
                                                   else v], capfd))
        assert f"--{name} must satisfy" in line and re.search(r"<=? " + name + " <", line)
    assert files(tmp_path) == []


@pytest.mark.parametrize("name", PARAM_NAMES)
def test_each_parameter_at_its_range_is_computed(capfd, name):
    """At the ends of the range (just inside for mu's open ends): finite numbers, or, for
    the frictions at 1e6, the step policy's one-line refusal saying what it would need."""
    lo, hi, lo_open, hi_open = PARAM_LIMITS[name]
    for v in (np.nextafter(lo, hi) if lo_open else lo, np.nextafter(hi, lo) if hi_open else hi):
        SleighParams(**{name: v})  # accepted by the library
        code, out, err = cli(["monodromy", f"--{name}", repr(float(v)), "--json"], capfd)
        if name in ("nu1", "nu3") and v == hi:
            refused((code, out, err), match=r"needs .* Runge-Kutta steps a period, more than "
                    r"the limit 65536")
            continue
        if name == "eps" and v == hi:  # the drive is violent enough to escape at once
            refused((code, out, err), status=1, match=r"escapes .* within the period: no "
                    r"monodromy matrix")
            continue
        assert code == 0, err
        js = json.loads(out)
        assert np.isfinite(js["matrix"]).all() and np.isfinite(js["multipliers_abs"]).all()


def test_overflowing_values_row3(tmp_path, capfd):
    for args, flag in ((["momentum", "--I0", "1e308"], "--I0"), (["momentum", "--a", "1e200"], "--a"),
                       (["momentum", "--s", "1e160"], "--s"), (["momentum", "--nu1", "1e308"], "--nu1"),
                       (["momentum", "--eps", "1e308"], "--eps"),
                       (["orbit-diagram", "--vary", "a:1e308:-1e308:3", "--out",
                         tmp_path / "o.npz"], "--a")):
        line = refused(cli(args + ["--json"], capfd))
        assert flag in line
    assert files(tmp_path) == []
    with pytest.raises(ValueError, match=r"^a must satisfy -1e\+06 <= a <= 1e\+06"):
        SleighParams(a=1e200).J


@pytest.mark.parametrize("v", ["-inf", "-nan", "-Infinity"])
def test_negative_non_finite_values_reach_the_range_check_row15(capfd, v):
    for flag, match in (("--p0", r"--p0 must be a finite number"),
                        ("--a", r"--a must satisfy -1e\+06 <= a <= 1e\+06")):
        line = refused(cli(["monodromy", flag, v, "--json"], capfd), match=match)
        assert "expected one argument" not in line


@pytest.mark.parametrize("v", ["-1e5", "-.5", "-1", "-1E+2", "-0"])
def test_negative_numbers_are_values_row15(capfd, v):
    code, out, err = cli(["monodromy", "--s", v, "--p0", v, "--json"], capfd)
    assert code == 0, err
    assert json.loads(out)["params"]["s"] == float(v)


# --- row 4: the step policy has an upper bound ---------------------------------------

def test_step_policy_bound_row4(capfd):
    # nu1 dominates the decay rate: 64*ceil(2*pi*nu1/32) steps, at most 65536
    ok = 1024 * 32 / (2 * math.pi)
    assert kernels.steps_for(SleighParams(nu1=ok * (1 - 1e-12))) == limits.MAX_STEPS
    with pytest.raises(ValueError, match=r"needs 6\.5\de\+04 Runge-Kutta steps a period"):
        kernels.steps_for(SleighParams(nu1=ok * (1 + 1e-9)))
    for args in (["lyapunov", "--nu1", "1e5"], ["monodromy", "--nu1", "1e6"],
                 ["validate", "--nu1", "1e6"], ["momentum", "--nu3", "1e5", "--I0", "1e-6",
                                                "--a", "0", "--s", "0"]):
        line = refused(cli(args + ["--json"], capfd))
        assert "more than the limit 65536" in line and "--nu1" in line
    refused(cli(["momentum", "--a", "0", "--s", "0", "--I0", "1e-300", "--json"], capfd),
            match=r"--I0 must satisfy 1e-06 <= I0")
    with pytest.raises(ValueError, match=r"^steps must be an integer in 4\.\.65536"):
        reduced.poincare_map(SleighParams(), 0, 0, 1, steps=2**20)


# --- row 5: work and memory estimated first ------------------------------------------

@pytest.mark.parametrize("args,match", [
    (["momentum", "--periods", "1e12"], r"--periods: the run needs 6\.4e\+13 Runge-Kutta steps"),
    (["lyapunov", "--periods", "1e11"], r"--transient/--periods: .* more than the limit 1e\+12"),
    (["simulate", "--periods", "1e9", "--out", "{d}/s.npz"], r"--out .* the output needs about "
                                                             r"1\.4 TiB|--periods: .* of memory"),
    (["simulate", "--engine", "mujoco", "--periods", "1e8", "--out", "{d}/s.npz"],
     r"--periods: .*MuJoCo steps"),
    (["chart", "--kind", "lyapunov", "--x", "mu:0.1:0.9:100000", "--y", "s:0:1:100000",
      "--out", "{d}/c.npz"], r"--x/--y counts: the run needs 1\.09 TiB of memory, more than "
                             r"the limit 8 GiB"),
    (["chart", "--kind", "regime", "--x", "mu:0.1:0.9:1000", "--y", "s:0:1:1000",
      "--periods", "1000000", "--out", "{d}/c.npz"], r"--periods: .*Runge-Kutta steps"),
    (["orbit-diagram", "--vary", "mu:0.1:0.9:1000", "--transient", "1e9", "--out",
      "{d}/o.npz"], r"--transient.*Runge-Kutta steps"),
    (["render", "--periods", "1e308", "--out", "{d}/v.mp4"], r"--periods/--frames-per-period: "
                                                             r"the run needs inf video frames"),
    (["render", "--periods", "40000", "--out", "{d}/v.mp4"], r"more than the limit 1e\+06"),
    (["validate", "--periods", "1e8"], r"--periods.*MuJoCo steps"),
    (["validate", "--statistics", "--periods", "1e8", "--steps-per-period", "1600"],
     r"--periods/--steps-per-period: .*MuJoCo steps"),
])
def test_work_and_memory_refused_up_front_row5(tmp_path, capfd, args, match):
    t = time.perf_counter()
    refused(cli([a.format(d=tmp_path) for a in args] + ["--json"], capfd), match=match)
    assert time.perf_counter() - t < 5  # refused before the work, not after a silent minute
    assert files(tmp_path) == []


def test_limits_at_and_beyond():
    limits.check_work(limits.MAX_RK_STEPS, flags="--periods")
    with pytest.raises(ValueError, match="--periods: the run needs 1e\\+12"):
        limits.check_work(np.nextafter(limits.MAX_RK_STEPS, np.inf), flags="--periods")
    limits.check_memory(limits.MAX_BYTES, flags="--x")
    with pytest.raises(ValueError, match="8 GiB"):
        limits.check_memory(limits.MAX_BYTES + 1, flags="--x")
    with pytest.raises(ValueError, match="--periods"):
        limits.check_work(float("nan"), flags="--periods")


def test_long_runs_stream_row5():
    """The Lyapunov run keeps a thinned history (not one row a period) with the same numbers
    as the running sums; the momentum run's last point equals the full map's."""
    prm = preset("fig10g")
    r = chaos.lyapunov(prm, 0.5, 0.1, transient=20, periods=4000)
    assert len(r.periods_at) <= chaos.HISTORY_POINTS and r.periods_at[-1] == 4000
    assert np.array_equal(r.history[-1], r.exponents)
    # an independent run as long as a kept history point gives that running estimate (the
    # first kept point from 500 periods on that is a whole number of 10 batches: 820)
    i = next(k for k, n in enumerate(r.periods_at) if n >= 500 and n % 10 == 0)
    short = chaos.lyapunov(prm, 0.5, 0.1, transient=20, periods=int(r.periods_at[i]),
                           batches=10)
    assert np.allclose(short.exponents, r.history[i], rtol=0, atol=1e-15)
    full = reduced.poincare_map(preset("fig2"), 0.0, 0.0, 500)
    assert np.array_equal(reduced.final_point(preset("fig2"), 0.0, 0.0, 500), full[-1])


# --- row 6: MuJoCo's own range, one line ---------------------------------------------

def test_mujoco_mass_range_row6(capfd):
    lo, hi = MUJOCO_LIMITS["mu"][:2]
    for v in ("1e-300", repr(float(np.nextafter(lo, 0))), repr(float(np.nextafter(hi, 1)))):
        line = refused(cli(["validate", "--mu", v, "--json"], capfd), match=r"--mu must satisfy "
                       r"1e-06 <= mu <= 0\.999999 for the MuJoCo model")
        assert "mjMINVAL" not in line
    refused(cli(["simulate", "--engine", "mujoco", "--mu", "1e-300", "--periods", "1", "--out",
                 "/nonexistent-dir-x/s.npz"], capfd), match="--out|--mu")
    from sleigh_mj.fullbody import SleighModel, SleighSim

    for v in (lo, hi):  # at the ends: compiles and steps
        sim = SleighSim(SleighModel(SleighParams(mu=v), steps_per_period=80))
        sim.step(80)
        assert np.isfinite(sim.momenta()).all()


# --- row 7: eq 18 integrated stably at strong friction ---------------------------------

@pytest.mark.parametrize("nu1", [8.0, 30.0])
def test_eq18_stable_at_strong_friction_row7(capfd, nu1):
    """Against an independent stiff integrator (scipy's Radau at rtol 1e-12) and the
    steady state, the root of eq 18's right-hand side."""
    from scipy.integrate import solve_ivp
    from scipy.optimize import brentq

    from sleigh_mj import averaging

    prm = preset("fig2").replace(nu1=nu1)
    assert averaging.averaged_steps(prm) > 16  # the step follows the stiffness
    tau = 2 * np.pi * np.array([0.0, 0.25, 1.0, 3.0, 50.0])
    p = averaging.integrate_averaged(prm, tau)
    ref = solve_ivp(lambda t, y: averaging.averaged_rhs(y, prm), (0, tau[-1]), [0.0],
                    method="Radau", t_eval=tau, rtol=1e-12, atol=1e-18).y[0]
    assert np.isfinite(p).all()
    assert np.allclose(p, ref, rtol=1e-6, atol=1e-12)
    root = brentq(lambda x: averaging.averaged_rhs(x, prm), -1, 1, xtol=1e-16)
    assert p[-1] == pytest.approx(root, rel=1e-9)
    code, out, err = cli(["momentum", "--preset", "fig2", "--nu1", repr(nu1), "--periods", "50",
                          "--json"], capfd)
    assert code == 0 and err == ""
    assert json.loads(out)["p_final_averaged"] == pytest.approx(root, rel=1e-9)


def test_eq18_default_step_unchanged_and_streamed():
    """Non-stiff: 16 steps a period, the samples of one long run equal separate runs."""
    from sleigh_mj import averaging

    prm = preset("fig2")
    assert averaging.averaged_steps(prm) == 16
    tau = 2 * np.pi * np.array([0.0, 10.0, 1000.0])
    p = averaging.integrate_averaged(prm, tau)
    assert p[1] == averaging.integrate_averaged(prm, tau[1:2])[0]
    assert p[0] == 0.0 and 0 < p[1] < p[2]
    grow = averaging.integrate_averaged(preset("fig4"), 2 * np.pi * np.array([1.0, 100.0]), 0.1)
    assert np.isfinite(grow[0]) and grow[1] == np.inf  # eq 18 escaping: inf, not overflow



# --- row 10: only the flags a sub-command uses, no empty values -----------------------

@pytest.mark.parametrize("args,match", [
    (["derive", "--check", "--mu", "5"], r"unrecognized arguments: --mu 5"),
    (["figures", "--only", "fig02", "--mu", "5", "--out-dir", "{d}/f"], r"unrecognized"),
    (["presets", "--mu", "2"], r"unrecognized arguments: --mu 2"),
    (["presets", "--preset", "nope"], r"--preset must be one of fig2, .*got 'nope'"),
    (["presets", "--preset", ""], r"--preset must not be empty"),
    (["momentum", "--preset", ""], r"--preset must not be empty"),
    (["chart", "--kind", "lyapunov", "--x", "mu:0.1:0.2:1", "--y", "s:0:1:1", "--out",
      "{d}/c.npz", "--png", ""], r"--png must not be empty"),
    (["orbit-diagram", "--vary", "", "--out", "{d}/o.npz"], r"--vary must not be empty"),
    (["simulate", "--periods", "1", "--out", ""], r"--out must not be empty"),
    (["render", "--periods", "1", "--out", " "], r"--out must not be empty"),
    (["figures", "--out-dir", ""], r"--out-dir must not be empty"),
    (["figures", "--only", "", "--out-dir", "{d}/f"], r"--only must not be empty"),
    (["figures", "--only", "fig99", "--out-dir", "{d}/f"], r"--only must name figures"),
    (["derive"], r"give --check and/or --latex"),
])
def test_flags_of_each_sub_command_row10(tmp_path, capfd, args, match):
    refused(cli([a.format(d=tmp_path) for a in args] + ["--json"], capfd), match=match)
    assert files(tmp_path) == []


def test_presets_one_and_derive_latex_json_row10(capfd):
    code, out, err = cli(["presets", "--preset", "fig10g", "--json"], capfd)
    assert code == 0 and list(json.loads(out)) == ["fig10g"]
    code, out, err = cli(["derive", "--latex", "--json"], capfd)
    assert code == 0 and err == ""
    js = json.loads(out)  # one JSON object, the LaTeX in it
    assert "\\" in js["latex"] and len(out.strip().splitlines()) == 1


# --- rows of our own: the other flags at and beyond their ranges ----------------------

@pytest.mark.parametrize("cmd,flag,bad", [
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
    ("orbit-diagram", "--vary", ["mu:0.1:0.2:0", "mu:0.1:0.2:-2", "mu:0.1:0.2:1.5",
                                 "bogus:0:1:2", "mu:0:1", "mu:nan:1:2", "mu:0.1:inf:2",
                                 "mu:0:0.5:2"]),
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
])
def test_other_flags_beyond_their_range(tmp_path, capfd, cmd, flag, bad):
    for v in bad:
        argv = base(cmd, tmp_path)
        i = argv.index(flag) if flag in argv else None
        if i is not None:
            argv = argv[:i] + argv[i + 2:]
        line = refused(cli(argv + [flag, v], capfd))
        assert flag in line or (flag == "--x" and "--y" in line), line
    assert files(tmp_path) == []


@pytest.mark.parametrize("cmd,flag,ok", [
    ("simulate", "--periods", ["1", "1e6"]), ("simulate", "--samples", ["16", "64"]),
    ("simulate", "--steps-per-period", ["16"]), ("validate", "--workers", ["1", "256"]),
    ("validate", "--transient", ["0"]), ("lyapunov", "--periods", ["2"]),
    ("orbit-diagram", "--keep", ["2"]), ("orbit-diagram", "--lyap-periods", ["0"]),
    ("chart", "--periods", ["2"]), ("chart", "--workers", ["1", "256"]),
    ("render", "--fps", ["1", "240"]), ("render", "--frames-per-period", ["1", "1000"]),
    ("render", "--width", ["16", "3840"]), ("render", "--height", ["16", "3840"]),
    ("render", "--periods", ["1e-3", "1e4"]),
])
def test_other_flags_at_their_range_ends_are_accepted(tmp_path, cmd, flag, ok):
    """Parsed as given (the run itself is tested at the lower ends below)."""
    from sleigh_mj.cli import build_parser

    for v in ok:
        argv = [str(a) for a in base(cmd, tmp_path)]
        if flag in argv:
            i = argv.index(flag)
            argv = argv[:i] + argv[i + 2:]
        args = build_parser().parse_args(argv + [flag, v])
        assert getattr(args, flag[2:].replace("-", "_")) == float(v)


@pytest.mark.parametrize("argv", [
    ["simulate", "--periods", "1", "--samples", "16", "--p0", "-1", "--out", "{d}/s.npz"],
    ["lyapunov", "--transient", "0", "--periods", "2"],
    ["orbit-diagram", "--vary", "mu:0.1:0.2:1", "--transient", "0", "--keep", "2",
     "--lyap-periods", "0", "--out", "{d}/o.npz"],
    ["chart", "--kind", "instability", "--x", "mu:0.1:0.2:1", "--y", "nu1:0:0.1:1",
     "--periods", "2", "--workers", "1", "--out", "{d}/c.npz"],
    ["momentum", "--periods", "1e3"],  # an integer written as a float is an integer
])
def test_flags_at_their_lower_ends_run(tmp_path, capfd, argv):
    code, out, err = cli([a.format(d=tmp_path) for a in argv] + ["--json"], capfd)
    assert code == 0, err
    json.loads(out)
    assert not [f for f in files(tmp_path) if ".tmp" in f or f.endswith(".parts")]


# --- row 1: output paths checked before any work --------------------------------------

def test_out_is_a_folder_or_under_a_file_row1(tmp_path, capfd):
    (tmp_path / "d.npz").mkdir()
    (tmp_path / "v.mp4").mkdir()
    (tmp_path / "p.png").mkdir()
    (tmp_path / "afile").write_text("x")
    before = files(tmp_path)
    cases = [
        (["simulate", "--periods", "2", "--out", tmp_path / "d.npz"], r"--out .* is a folder"),
        (["simulate", "--periods", "2", "--out", tmp_path / "afile/x/s.npz"],
         r"--out .*afile' is a file, not a folder"),
        (["orbit-diagram", "--vary", "mu:0.1:0.2:2", "--out", tmp_path / "d.npz"], "is a folder"),
        (["chart", "--kind", "lyapunov", "--x", "mu:0.1:0.2:1", "--y", "s:0:1:1", "--out",
          tmp_path / "d.npz"], "is a folder"),
        (["chart", "--kind", "lyapunov", "--x", "mu:0.1:0.2:1", "--y", "s:0:1:1", "--out",
          tmp_path / "c.npz", "--png", tmp_path / "p.png"], r"--png .* is a folder"),
        (["orbit-diagram", "--vary", "mu:0.1:0.2:2", "--out", tmp_path / "o.npz", "--png",
          tmp_path / "afile/p.png"], r"--png .* is a file, not a folder"),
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


def _can_mount():
    if os.geteuid() != 0:
        return "not root: cannot mount a small tmpfs"
    d = tempfile.mkdtemp()
    try:
        r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", d],
                           capture_output=True, timeout=20)
        if r.returncode:
            return f"mount -t tmpfs failed: {r.stderr.decode().strip()}"
        subprocess.run(["umount", d], timeout=20)
        return None
    except (OSError, subprocess.SubprocessError) as e:
        return f"no mount: {e}"
    finally:
        os.rmdir(d)


_NO_MOUNT = _can_mount()


@contextlib.contextmanager
def tmpfs(size="64k", *, full=False, leave=0, ro=False):
    """A small tmpfs, optionally filled (leaving ``leave`` bytes) or read-only."""
    d = tempfile.mkdtemp()
    subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", d], check=True,
                   timeout=20)
    try:
        if full or leave:
            with open(os.path.join(d, "filler"), "wb") as f:
                try:
                    while True:
                        st = os.statvfs(d)
                        free = st.f_bavail * st.f_frsize
                        if free <= leave:
                            break
                        f.write(b"\0" * min(4096, max(1, free - leave)))
                        f.flush()
                except OSError:
                    pass
        if ro:
            subprocess.run(["mount", "-o", "remount,ro", d], check=True, timeout=20)
        yield Path(d)
    finally:
        subprocess.run(["umount", "-l", d], timeout=20)
        os.rmdir(d)


OUT_CASES = [
    (["simulate", "--periods", "2", "--out", "{d}/s.npz"], "--out"),
    (["orbit-diagram", "--vary", "mu:0.1:0.2:2", "--out", "{d}/o.npz"], "--out"),
    (["chart", "--kind", "lyapunov", "--x", "mu:0.1:0.2:1", "--y", "s:0:1:1", "--out",
      "{d}/c.npz"], "--out"),
    (["chart", "--kind", "lyapunov", "--x", "mu:0.1:0.2:1", "--y", "s:0:1:1", "--out",
      "/tmp/{n}/c.npz", "--png", "{d}/c.png"], "--png"),
    (["render", "--periods", "1", "--out", "{d}/v.mp4"], "--out"),
    (["figures", "--only", "fig02", "--out-dir", "{d}/figs"], "--out-dir"),
]


@pytest.mark.skipif(_NO_MOUNT is not None, reason=str(_NO_MOUNT))
def test_full_and_read_only_filesystems_refused_before_work_row1(capfd):
    n = f"h13-{os.getpid()}"
    for kind in ("full", "ro"):
        with tmpfs(full=kind == "full", ro=kind == "ro") as d:
            before = files(d)
            for argv, flag in OUT_CASES:
                line = refused(cli([a.format(d=d, n=n) for a in argv] + ["--json"], capfd))
                assert line.split(": ", 1)[1].startswith(flag), line
                assert ("Read-only file system" in line) if kind == "ro" else \
                    ("free in" in line or "No space left" in line), line
            assert files(d) == before
    assert not os.path.exists(f"/tmp/{n}")


@pytest.mark.skipif(_NO_MOUNT is not None, reason=str(_NO_MOUNT))
def test_write_that_fails_at_the_end_exit_1_no_partial_file_row1(capfd, monkeypatch):
    from sleigh_mj import _io

    with tmpfs("256k", leave=48 * 1024) as d:
        before = files(d)
        monkeypatch.setattr(_io, "free_bytes", lambda folder: 10**12)  # the check is fooled
        code, out, err = cli(["simulate", "--periods", "200", "--out", d / "s.npz", "--json"],
                             capfd)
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


@pytest.mark.skipif(os.geteuid() != 0, reason="needs root to os.setuid to an unprivileged "
                    "user (a root process ignores chmod)")
def test_unwritable_folder_as_unprivileged_user_row1():
    top = Path(tempfile.mkdtemp())
    try:
        os.chmod(top, 0o755)  # readable, not writable, by uid 65534
        (top / "sub").mkdir(mode=0o755)
        n = f"h13n-{os.getpid()}"
        argvs = [[a.format(d=top / "sub", n=n) for a in argv] + ["--json"]
                 for argv, _ in OUT_CASES]
        res = _run_as_nobody(argvs, cwd=str(top))
        assert os.getuid() == 0
        for (argv, flag), (code, out, err) in zip(OUT_CASES, res):
            line = refused((code, out, err))
            assert flag in line and "Permission denied" in line, line
        assert files(top) == ["sub"]
    finally:
        subprocess.run(["rm", "-rf", str(top)])


# --- row 2: ffmpeg's failure is an error ----------------------------------------------

def _render_ok():
    try:
        from sleigh_mj import render

        with tempfile.TemporaryDirectory() as d:
            render.render_video(SleighParams(), out=os.path.join(d, "t.mp4"), periods=0.1,
                                frames_per_period=10, width=16, height=16,
                                steps_per_period=400)
        return None
    except Exception as e:  # no GL backend here
        return f"offscreen rendering unavailable: {type(e).__name__}: {e}"


@pytest.mark.skipif(_NO_MOUNT is not None, reason=str(_NO_MOUNT))
def test_render_into_a_full_disk_is_an_error_row2(capfd, monkeypatch):
    why = _render_ok()
    if why:
        pytest.skip(why)
    from sleigh_mj import _io

    with tmpfs("128k", leave=12 * 1024) as d:
        before = files(d)
        monkeypatch.setattr(_io, "free_bytes", lambda folder: 10**12)  # past the pre-check
        code, out, err = cli(["render", "--preset", "fig13b", "--p0", "0.5", "--periods", "2",
                              "--width", "320", "--height", "240", "--out", d / "v.mp4",
                              "--json"], capfd)
        refused((code, out, err), status=1, match=r"error: the video encoder \(ffmpeg\) could not "
                r"write .*no file was written")
        assert files(d) == before


# --- rows 8 and 9: charts in use, damaged parts and manifests --------------------------

CHART = ["chart", "--kind", "lyapunov", "--x", "mu:0.8:0.85:5", "--y", "nu1:0.3:0.4:7",
         "--preset", "fig8", "--transient", "5", "--periods", "10", "--workers", "1"]


def test_chart_in_use_is_refused_naming_the_process_row8(tmp_path, capfd):
    out = tmp_path / "conc.npz"
    parts = Path(str(out) + ".parts")
    parts.mkdir()
    other = subprocess.Popen(["sleep", "60"])
    try:
        (parts / "lock").write_text(f"{other.pid}\n")
        line = refused(cli(CHART + ["--out", out, "--json"], capfd),
                       match=rf"--out .* is in use by process {other.pid} \(lock .*lock\)")
        assert "wait for it" in line
        assert files(tmp_path) == ["conc.npz.parts", "conc.npz.parts/lock"]
    finally:
        other.kill()
        other.wait()
    # a lock left by a process that has ended is taken over
    code, o, err = cli(CHART + ["--out", out, "--json"], capfd)
    assert code == 0, err
    assert files(tmp_path) == ["conc.npz"]


def test_two_identical_charts_at_once_row8(tmp_path):
    """The second of two identical runs is refused, naming the first; the first, stopped by
    SIGTERM, leaves its finished parts and no temporary file or lock."""
    out = tmp_path / "conc.npz"
    args = PY + ["chart", "--kind", "lyapunov", "--x", "mu:0.8:0.85:8", "--y", "nu1:0.3:0.4:16",
                 "--preset", "fig8", "--transient", "10", "--periods", "200000", "--workers",
                 "1", "--out", str(out), "--json"]  # minutes: stopped by SIGTERM below
    a = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        lock = Path(str(out) + ".parts/lock")
        t = time.time()
        while not lock.exists() and a.poll() is None and time.time() - t < 60:
            time.sleep(0.05)
        b = subprocess.run(args, capture_output=True, text=True, timeout=120)
        alive = a.poll() is None
        a.send_signal(signal.SIGTERM)
        ra = a.communicate(timeout=60)
    finally:
        a.kill()
    assert alive, ra[1]
    refused((b.returncode, b.stdout, b.stderr), match=rf"in use by process {a.pid}")
    refused((a.returncode, *ra), status=143, match=r"terminated \(SIGTERM\)")
    left = files(tmp_path)
    assert "conc.npz.parts/manifest.json" in left
    assert not [f for f in left if ".tmp" in f or f.endswith("lock")], left


def _interrupted_chart(tmp_path, interrupt_second_chunk, capfd):
    out = tmp_path / "c.npz"
    with interrupt_second_chunk():
        code, o, err = cli(CHART + ["--out", out], capfd)
    assert code == 130
    return out, Path(str(out) + ".parts")


def test_damaged_part_is_recomputed_with_a_note_row9(tmp_path, capfd, interrupt_second_chunk):
    clean = tmp_path / "clean"
    clean.mkdir()
    assert cli(CHART + ["--out", clean / "c.npz", "--json"], capfd)[0] == 0
    ref = np.load(clean / "c.npz")["L1"]
    for damage in (b"", b"PK\x03\x04garbage"):
        out, parts = _interrupted_chart(tmp_path, interrupt_second_chunk, capfd)
        part = parts / "chunk000000.npz"
        part.write_bytes(damage)
        code, o, err = cli(CHART + ["--out", out, "--json"], capfd)
        assert code == 0, err
        assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
        assert f"chart part {part} was damaged" in err and "recomputing it" in err
        assert np.array_equal(np.load(out)["L1"], ref, equal_nan=True)
        assert files(tmp_path) == sorted(["c.npz", "clean", "clean/c.npz"])
        out.unlink()


def test_damaged_manifest_is_one_line_saying_what_to_do_row9(tmp_path, capfd,
                                                            interrupt_second_chunk):
    out, parts = _interrupted_chart(tmp_path, interrupt_second_chunk, capfd)
    for text in ("{not json", "[1, 2]"):
        (parts / "manifest.json").write_text(text)
        before = files(tmp_path)
        refused(cli(CHART + ["--out", out, "--json"], capfd),
                match=rf"the chart's manifest {parts}/manifest.json is damaged .*remove the "
                      rf"folder {parts}")
        assert files(tmp_path) == before


# --- rows 11 and 12: library ValueErrors ----------------------------------------------

def test_batch_shapes_checked_before_compiled_code_row11():
    with pytest.raises(ValueError, match=r"leading dimension of prms must be 9 .*got shape "
                                         r"\(3, 2\)"):
        reduced.poincare_batch(np.ones((3, 2)), [0, 0], [0, 0], periods=5, steps=64)
    with pytest.raises(ValueError, match=r"leading dimension of prms must be 9 .*\(3, 1\)"):
        chaos.lyapunov_batch(np.ones((3, 1)), [0], [0], transient=0, periods=10)
    prms = kernels.pack_batch([preset("fig2")] * 2)
    with pytest.raises(ValueError, match=r"p0 must have shape \(2,\)"):
        reduced.poincare_batch(prms, [0, 0, 0], [0, 0], periods=5)
    with pytest.raises(ValueError, match=r"q0 must have shape \(2,\)"):
        chaos.lyapunov_batch(prms, [0, 0], [0], transient=0, periods=10)
    with pytest.raises(ValueError, match=r"prms must have 2 dimensions"):
        reduced.poincare_batch(np.ones(9), [0], [0], periods=5)
    with pytest.raises(ValueError, match=r"prms must be a real array"):
        chaos.lyapunov_batch(np.full((9, 1), "x"), [0], [0])
    with pytest.raises(ValueError, match=r"prms must be finite"):
        reduced.poincare_batch(np.full((9, 1), np.nan), [0], [0], periods=5)


def test_library_value_errors_row12(tmp_path):
    from sleigh_mj import crossval

    prm = preset("fig10g")
    prms = kernels.pack(prm)[:, None]
    cases = [
        (lambda: crossval.simulate_fullbody(prm, samples=0), r"^samples must be an integer >= 2"),
        (lambda: crossval.simulate_fullbody(prm, samples=3), r"--samples must be even"),
        (lambda: SleighParams(a=1e200).J, r"^a must satisfy"),
        (lambda: chaos.lyapunov_batch(prms, [0], [0], periods=0), r"^periods must be an integer >= 1"),
        (lambda: chaos.lyapunov_batch(prms, [0], [0], transient=-1), r"^transient must be"),
        (lambda: chaos.lyapunov_batch(prms, [0], [0], batches=1), r"^batches must be"),
        (lambda: chaos.lyapunov(prm, transient=-1), r"^transient must be an integer >= 0"),
        (lambda: reduced.poincare_map(prm, 0, 0, 3, on_escape="bogus"), r"on_escape must be"),
        (lambda: reduced.poincare_batch(prms, [0], [0], periods=-1),
         r"^periods must be an integer >= 0"),
    ]
    for count in (0, -2, 1.5, True):
        cases.append((lambda c=count: charts.orbit_diagram(prm, ("mu", 0.7, 0.8, c)),
                      r"--vary must be NAME:START:STOP:COUNT"))
        cases.append((lambda c=count: charts.chart("lyapunov", prm, ("mu", 0.7, 0.8, c),
                                                   ("s", 0, 1, 2), out=str(tmp_path / "c.npz")),
                      r"--x must be NAME:START:STOP:COUNT"))
    cases += [
        (lambda: charts.orbit_diagram(prm, ("mu", 0.7, 0.8, 2), transient=-1),
         r"^transient must be an integer >= 0"),
        (lambda: charts.orbit_diagram(prm, ("bogus", 0.7, 0.8, 2)), r"--vary must be"),
        (lambda: charts.chart("lyapunov", prm, ("mu", 0.7, 0.8, 2), ("s", 0, 1, 2),
                              out=str(tmp_path / "c.npz"), transient=-1),
         r"^transient must be an integer >= 0"),
        (lambda: charts.chart("bogus", prm, ("mu", 0.7, 0.8, 2), ("s", 0, 1, 2),
                              out=str(tmp_path / "c.npz")), r"--kind must be one of"),
    ]
    for f, match in cases:
        with pytest.raises(ValueError, match=match) as e:
            f()
        assert "\n" not in str(e.value)
    assert files(tmp_path) == []


# --- row 13: the constraint callback must be live -------------------------------------

def test_step_checks_the_constraint_is_live_row13():
    import mujoco

    from sleigh_mj import fullbody

    sim = fullbody.SleighSim(fullbody.SleighModel(preset("fig10g"), steps_per_period=400),
                             p0=0.5)
    sim.step(10)
    mujoco.set_mjcb_control(None)
    try:
        with pytest.raises(fullbody.ConstraintLost, match=r"install_constraint\(\)"):
            sim.step(400)
        assert sim.data.time < 11 * 2 * math.pi / 400  # it did not step unconstrained
    finally:
        fullbody.install_constraint()
    sim.step(400)
    assert abs(sim.platform_velocity()[1]) < 1e-9  # the knife edge holds again


# --- row 14: SIGTERM like SIGINT ------------------------------------------------------

def _sigterm_when(args, cwd, ready, *, timeout=120):
    return _signal_when(args, cwd, ready, signal.SIGTERM, timeout=timeout)


def _default_sigint():  # as from a terminal: a suite run in the background ignores SIGINT,
    signal.signal(signal.SIGINT, signal.SIG_DFL)  # and a child would inherit that


def _signal_when(args, cwd, ready, sig, *, timeout=120):
    p = subprocess.Popen(args, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         preexec_fn=_default_sigint)
    t = time.time()
    try:
        while not ready(p) and p.poll() is None and time.time() - t < timeout:
            time.sleep(0.02)
        if p.poll() is not None:
            out, err = p.communicate()
            pytest.fail(f"finished before the signal: {p.returncode} {err}")
        os.kill(p.pid, sig)
        out, err = p.communicate(timeout=60)
    finally:
        p.kill()
    return p.returncode, out, err


def test_sigterm_during_render_row14(tmp_path):
    why = _render_ok()
    if why:
        pytest.skip(why)
    code, out, err = _sigterm_when(PY + ["render", "--preset", "fig13b", "--p0", "0.5",
                                         "--periods", "200", "--width", "64", "--height", "48",
                                         "--out", "v.mp4", "--json"], tmp_path,
                                   lambda p: any(".tmp-" in f for f in os.listdir(tmp_path)))
    refused((code, out, err), status=143, match=r"terminated \(SIGTERM\); temporary files removed")
    assert files(tmp_path) == []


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


@pytest.mark.parametrize("sig, status, words", [
    (signal.SIGTERM, 143, r"terminated \(SIGTERM\)"),
    (signal.SIGINT, 130, r"interrupted"),
], ids=["SIGTERM", "SIGINT"])
@pytest.mark.parametrize("argv", [
    ["momentum", "--periods", "1e9", "--json"],
    ["lyapunov", "--preset", "fig10g", "--p0", "0.5", "--transient", "0", "--periods", "1e9",
     "--json"],
], ids=["momentum", "lyapunov"])
def test_real_signal_inside_a_long_kernel_run_row14(tmp_path, sig, status, words, argv):
    """One long compiled run (1e9 periods) answers a real SIGINT (Ctrl-C) or SIGTERM sent by
    os.kill within seconds, 1 s into the kernel: the kernels return to Python every segment
    of periods, and the CLI maps the signal to its status and one line."""
    caught = []
    code, out, err = _signal_when(PY + argv, tmp_path, _handler_then(signal.SIGTERM, 1.0, caught),
                                  sig)
    refused((code, out, err), status=status, match=words)
    assert time.time() - caught[0] < 15
    assert files(tmp_path) == []


def test_sigterm_during_chart_keeps_finished_parts_row14(tmp_path):
    parts = tmp_path / "c.npz.parts"
    code, out, err = _sigterm_when(
        PY + ["chart", "--kind", "lyapunov", "--x", "mu:0.8:0.85:8", "--y", "nu1:0.3:0.4:16",
              "--preset", "fig8", "--transient", "10", "--periods", "3000", "--workers", "2",
              "--out", "c.npz", "--json"], tmp_path,
        lambda p: parts.is_dir() and any(f.startswith("chunk") and f.endswith("0.npz")
                                          for f in os.listdir(parts)))
    refused((code, out, err), status=143, match=r"terminated \(SIGTERM\)")
    left = files(tmp_path)
    assert not [f for f in left if ".tmp" in f or f.endswith("/lock")], left
    assert "c.npz.parts/manifest.json" in left and "c.npz" not in left


# --- the README's tables are the code's ----------------------------------------------

def test_readme_tables_match_the_limits():
    from sleigh_mj.params import range_text

    text = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    sec = text.split("## Ranges and limits", 1)[1].split("\n## ", 1)[0]
    rows = {m[0]: m[1:] for m in re.findall(r"^\| `(\w+)` \| `?([^|`]+)`? \| (.*?) \|$", sec,
                                            re.M)}
    for name in PARAM_NAMES:
        assert rows[name][0] == range_text(name)
        mj = rows[name][1]
        assert (range_text(name, MUJOCO_LIMITS) in mj) if name in MUJOCO_LIMITS else mj == "same"
    for key in ("MAX_STEPS", "MAX_RK_STEPS", "MAX_MUJOCO_STEPS_PER_PERIOD", "MAX_MUJOCO_STEPS",
                "MAX_FRAMES"):
        assert float(rows[key][0]) == getattr(limits, key), key
    assert rows["MAX_BYTES"][0] == limits.size_text(limits.MAX_BYTES).replace(".0", "")


@pytest.mark.parametrize("sig, status, words, argv", [
    (signal.SIGINT, 130, r"interrupted", ["simulate", "--periods", "1e6", "--out", "si.npz"]),
    (signal.SIGTERM, 143, r"terminated \(SIGTERM\)",
     ["validate", "--periods", "1e6", "--json"]),
], ids=["simulate-SIGINT", "validate-SIGTERM"])
def test_real_signal_inside_a_long_trajectory_with_eq10(tmp_path, sig, status, words, argv):
    """A trajectory with eq 10 (``simulate``, ``validate``'s reduced leg: 1e6 periods, about a
    minute of compiled loop) answers a real signal sent inside that loop at once, with its
    status and one line, and leaves no file: the loop returns to Python every segment of
    steps.  The handler is in place before MuJoCo's import (about 2 s), so the signal is sent
    4 s after it."""
    caught = []
    code, out, err = _signal_when(PY + argv, tmp_path, _handler_then(signal.SIGTERM, 4.0, caught),
                                  sig)
    refused((code, out, err), status=status, match=words)
    assert time.time() - caught[0] < 4.0 + 10
    assert files(tmp_path) == []
