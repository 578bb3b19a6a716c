"""Test set-up: headless rendering (must be set before MuJoCo is first imported), and the
helpers that the hostile-input cases of several modules share.

The helpers check the command line's refusal contract: exactly one line on stderr (captured
at the file-descriptor level, so MuJoCo's or ffmpeg's own text would count), nothing on
stdout under ``--json``, and no file or temporary file left.  Filesystem cases run on small
``tmpfs`` mounts; where that is not possible (not root, no mount) they are skipped with the
reason (``NO_MOUNT``).  Test modules import them with ``from conftest import ...``.
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")


import contextlib
import ctypes.util
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

PY = [sys.executable, "-m", "sleigh_mj.cli"]

ROOT = Path(__file__).resolve().parents[1]


def doc_pages() -> list[Path]:
    """The documentation's own Markdown sources: the README and ``docs/**/*.md``, without
    the build's outputs (``_build``, ``_generated``, the gallery, the command pages)."""
    docs = ROOT / "docs"
    built = ("_build", "_generated", "auto_examples", "commands")
    pages = [p for p in docs.rglob("*.md") if not set(p.relative_to(docs).parts) & set(built)]
    return [ROOT / "README.md"] + sorted(pages)


def docs_text() -> str:
    """What the README and the guides state, whitespace collapsed to single spaces."""
    return " ".join(" ".join(p.read_text().split()) for p in doc_pages())


# --- system packages: skip with the package named, or fail where CI requires them ------

#: Set (to 1) by ``.ci/run``, which installs the system packages: a test that would skip
#: for want of one fails instead, so that CI never passes on a skipped test.
REQUIRE_SYSTEM = os.environ.get("SLEIGH_MJ_REQUIRE_SYSTEM", "") not in ("", "0")

#: The names a Chromium binary goes by.
BROWSERS = ("chromium", "chromium-browser", "google-chrome", "chrome")
#: The Debian package that provides each system library or program the tests use.
SYSTEM_PACKAGES = {
    "osmesa": ("libosmesa6", lambda: ctypes.util.find_library("OSMesa")),
    "egl": ("libegl1", lambda: ctypes.util.find_library("EGL")),
    "chromium": (
        "chromium",
        lambda: next(filter(None, map(shutil.which, BROWSERS)), None),
    ),
}


def needs_system(what: str):
    """What ``SYSTEM_PACKAGES[what]`` finds (a path or library name); where it is absent,
    skip the test with one line naming the Debian package, or fail under
    ``SLEIGH_MJ_REQUIRE_SYSTEM=1`` (``.ci/run``)."""
    package, find = SYSTEM_PACKAGES[what]
    found = find()
    if found:
        return found
    why = f"needs Debian's {package} (apt-get install {package}), which is not installed"
    if REQUIRE_SYSTEM:
        pytest.fail(f"{why}; SLEIGH_MJ_REQUIRE_SYSTEM is set, so this may not skip")
    pytest.skip(why)


# --- perturbed starts (tests/perturbed.py runs the contact-knife tests under these) -----

#: ``SLEIGH_MJ_PERTURB=k`` shifts every physical knife's start ``p0`` by ``k * 1e-13``
#: (:class:`sleigh_mj.fullbody.knives.NativeSim`), so that a test of a contact knife can be checked to
#: pin physics, not the rounding of one start (``tests/perturbed.py``).
PERTURB = float(os.environ.get("SLEIGH_MJ_PERTURB", "0") or 0)


@pytest.fixture(autouse=True, scope="session")
def _perturbed_starts():
    if not PERTURB:
        yield
        return
    from sleigh_mj import knives

    real = knives.NativeSim.set_state

    def shifted(self, *, p0, **kw):
        return real(self, p0=p0 + PERTURB * 1e-13, **kw)

    knives.NativeSim.set_state = shifted
    try:
        yield
    finally:
        knives.NativeSim.set_state = real


# --- the default tier's time budget ---------------------------------------------------

#: The default tier (``python -m pytest -q``, the README's command) must finish within
#: ``SUITE_CAP_S`` seconds on 2 cores, and no test's set-up or call may take longer than
#: ``TEST_CAP_S``: longer runs belong to the ``validation`` tier.  Enforced here where the
#: default marker expression is in force; ``SLEIGH_MJ_TIME_CAPS=off`` lifts both (a loaded
#: machine, a debugger).
SUITE_CAP_S = 240.0
TEST_CAP_S = 10.0
_CAPS_OFF = os.environ.get("SLEIGH_MJ_TIME_CAPS", "").lower() in ("off", "0", "no")
_T0 = time.monotonic()


def _default_tier(config) -> str:
    """The marker expression of pyproject.toml's ``addopts`` (``-m '...'``): the default tier."""
    args = config.getini("addopts")  # already split, as a shell would
    return next((b for a, b in zip(args, args[1:]) if a == "-m"), "")


def _capped(config) -> bool:
    return not _CAPS_OFF and config.getoption("markexpr", "") == _default_tier(config)


def _warm_up():
    """One tiny call of each compiled path: the reduced map and trajectories, the tangent
    kernel, the ideal knife's callback and a physical knife's model."""
    import numpy as np

    from sleigh_mj import SleighParams, averaging, chaos, crossval, knives, reduced

    # the eight-lane tangent kernel and the map, the longest to compile (about 35 s on a
    # clean clone), compile into numba's cache in a second process on the second core
    child = subprocess.Popen([sys.executable, "-c", _OTHER_CORE], cwd=ROOT)
    prm = SleighParams()
    reduced.trajectory(prm, 0.0, 0.0, 1, samples=4)
    averaging.integrate_averaged(prm, np.linspace(0.0, 6.0, 3))
    chaos.lyapunov(prm, 0.5, 0.0, periods=2, transient=0)
    chaos.lyapunov_batch([prm], 0.5, 0.0, periods=2, transient=0, batches=2)
    crossval.validate(prm, periods=1)
    knives.validate(prm, "damper", drive="prescribed", periods=1)
    child.wait()
    chaos.lyapunov_batch([prm] * 9, 0.5, 0.0, periods=2, transient=60, batches=2)
    reduced.poincare_map(prm, 0.5, 0.0, 2)


_OTHER_CORE = (
    "from sleigh_mj import SleighParams as P, chaos, reduced; "
    "reduced.poincare_map(P(), 0.5, 0.0, 2); "
    "chaos.lyapunov_batch([P()] * 8, 0.5, 0.0, periods=2, transient=60, batches=2)"
)


def pytest_sessionstart(session):
    """Compile the numba kernels once before the first test, so that no test's time holds
    the compilation (it is counted in the suite's time)."""
    global _T0
    _T0 = time.monotonic()
    if _capped(session.config):
        _warm_up()


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    rep = outcome.get_result()
    if (
        rep.when in ("setup", "call")
        and rep.passed
        and _capped(item.config)
        and call.duration > TEST_CAP_S
    ):
        rep.outcome = "failed"
        rep.longrepr = (
            f"{rep.when} took {call.duration:.1f} s, over the default tier's cap of "
            f"{TEST_CAP_S:g} s a test: mark it validation (or make it smaller); "
            "SLEIGH_MJ_TIME_CAPS=off lifts the cap"
        )


def pytest_sessionfinish(session, exitstatus):
    took = time.monotonic() - _T0
    if _capped(session.config) and took > SUITE_CAP_S and exitstatus == 0:
        tr = session.config.pluginmanager.get_plugin("terminalreporter")
        if tr is not None:
            tr.write_line(
                f"the default tier took {took:.0f} s, over its cap of {SUITE_CAP_S:g} s on "
                "2 cores: move the longest tests to the validation tier "
                "(SLEIGH_MJ_TIME_CAPS=off lifts the cap)",
                red=True,
            )
        session.exitstatus = pytest.ExitCode.TESTS_FAILED


@pytest.fixture
def interrupt_second_chunk(monkeypatch):
    """A context manager inside which a chart's second chunk raises KeyboardInterrupt (Ctrl-C
    after one finished chunk); the chunk worker is restored on leaving it."""
    from sleigh_mj import charts

    real = charts._chunk_work

    @contextlib.contextmanager
    def interrupted():
        calls = {"n": 0}

        def flaky(task):
            calls["n"] += 1
            if calls["n"] == 2:
                raise KeyboardInterrupt
            return real(task)

        monkeypatch.setattr(charts, "_chunk_work", flaky)
        try:
            yield
        finally:
            monkeypatch.setattr(charts, "_chunk_work", real)

    return interrupted


# --- the command line's refusal contract ----------------------------------------------


def cli(argv, capfd):
    """``main(argv)`` in this process; returns ``(status, stdout, stderr)``."""
    from sleigh_mj.cli import main

    code = main([str(a) for a in argv])
    out, err = capfd.readouterr()
    return code, out, err


def files(d):
    """Every file and folder under ``d`` (temporary ones included)."""
    return sorted(str(p.relative_to(d)) for p in Path(d).rglob("*"))


def refused(res, *, status=2, match=None, json_out=True):
    """Assert that ``res = (status, stdout, stderr)`` is a refusal: the status, one line on
    stderr and no traceback, nothing on stdout (``json_out``), the line matching ``match``;
    returns the line."""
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


# --- small filesystems ----------------------------------------------------------------


def _can_mount():
    if os.geteuid() != 0:
        return "not root: cannot mount a small tmpfs"
    d = tempfile.mkdtemp()
    try:
        r = subprocess.run(
            ["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", d], capture_output=True, timeout=20
        )
        if r.returncode:
            return f"mount -t tmpfs failed: {r.stderr.decode().strip()}"
        subprocess.run(["umount", d], timeout=20)
        return None
    except (OSError, subprocess.SubprocessError) as e:
        return f"no mount: {e}"
    finally:
        os.rmdir(d)


NO_MOUNT = _can_mount()  # None, or why no tmpfs can be mounted here


@contextlib.contextmanager
def tmpfs(size="64k", *, full=False, leave=0, ro=False):
    """A small tmpfs, optionally filled (leaving ``leave`` bytes) or read-only."""
    d = tempfile.mkdtemp()
    subprocess.run(
        ["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", d], check=True, timeout=20
    )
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


# --- real signals to a command in a subprocess ----------------------------------------


def _default_sigint():  # as from a terminal: a suite run in the background ignores SIGINT,
    signal.signal(signal.SIGINT, signal.SIG_DFL)  # and a child would inherit that


def signal_when(args, cwd, ready, sig, *, timeout=120):
    """Start ``args`` in ``cwd``, wait until ``ready(process)`` (at most ``timeout`` s), send
    ``sig``; returns ``(status, stdout, stderr)``.  Fails if the command ends first."""
    p = subprocess.Popen(
        args,
        cwd=cwd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=_default_sigint,
    )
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


def sigterm_when(args, cwd, ready, *, timeout=120):
    """:func:`signal_when` with SIGTERM."""
    return signal_when(args, cwd, ready, signal.SIGTERM, timeout=timeout)
