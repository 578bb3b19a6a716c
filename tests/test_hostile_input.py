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
    with pytest.raises(ValueError, match=r"--steps must be an integer in 4\.\.65536"):
        reduced.poincare_map(SleighParams(), 0, 0, 1, steps=2**20)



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




