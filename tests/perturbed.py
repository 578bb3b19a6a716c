"""The contact-knife tests from perturbed starts: do they pin physics, or one start's rounding?

The skate's and the wheel's contacts are solved by MuJoCo's constraint solver; a test of
them that passes for one start but not for a start shifted by ``1e-13`` pins the rounding of
that start (and of the MuJoCo version), not the physics.  This runs the contact-knife tests
(the test functions of :data:`FILES` whose source or decorators name the ``skate`` or the
``wheel``, both the default and the ``validation`` tier) once for each shift ``k * 1e-13``,
``k = 1 .. --starts``, with ``SLEIGH_MJ_PERTURB=k`` (``tests/conftest.py`` adds it to every
physical knife's start ``p0``), and fails unless every run passes.  ``.ci/run`` runs it on
the oldest and on the newest supported MuJoCo.

Usage::

    python tests/perturbed.py [--starts N] [--jobs N] [-- PYTEST ARGS ...]

It prints one line a start and ``N of N starts passed``; the exit status is 0 when every
start passed, 1 otherwise.
"""

from __future__ import annotations

import argparse
import ast
import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
#: The test modules that run the skate or the wheel.
FILES = (
    "tests/fullbody/test_knives.py",
    "tests/fullbody/test_fullbody_charts.py",
    "tests/fullbody/test_simulation.py",
    "tests/runtime/test_store.py",
    "tests/fullbody/test_render.py",
)
WORDS = ("skate", "wheel")
MARKERS = "not slow"


def contact_tests() -> list[str]:
    """The node ids (``file::function``) of the tests in :data:`FILES` that name a contact
    knife in their source or decorators."""
    ids = []
    for f in FILES:
        src = open(os.path.join(ROOT, f)).read()
        for node in ast.parse(src).body:
            if isinstance(node, ast.FunctionDef) and node.name.startswith("test"):
                parts = [node, *node.decorator_list]
                text = "".join(ast.get_source_segment(src, n) or "" for n in parts)
                if any(w in text for w in WORDS):
                    ids.append(f"{f}::{node.name}")
    return ids


def run(k: int, tests: list[str]) -> tuple[int, str, float]:
    """The pytest run of ``tests`` (node ids and further arguments) from the start shifted
    by ``k * 1e-13``: ``(status, output, seconds)``."""
    t = time.perf_counter()
    env = {**os.environ, "SLEIGH_MJ_PERTURB": str(k), "SLEIGH_MJ_TIME_CAPS": "off"}
    cmd = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-m", MARKERS, *tests]
    r = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
    return r.returncode, r.stdout + r.stderr, time.perf_counter() - t


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--starts", type=int, default=5, help="shifts k*1e-13, k = 1..N (5)")
    ap.add_argument("--jobs", type=int, default=2, help="starts run at once (2)")
    ap.add_argument("pytest_args", nargs="*", help="more arguments to pytest")
    a = ap.parse_args(argv)
    if a.starts < 1 or a.jobs < 1:
        ap.error("--starts and --jobs must be >= 1")
    tests = [*contact_tests(), *a.pytest_args]
    with ThreadPoolExecutor(a.jobs) as pool:
        done = list(pool.map(lambda k: (k, *run(k, tests)), range(1, a.starts + 1)))
    passed = 0
    for k, code, out, secs in done:
        tail = [ln for ln in out.strip().splitlines() if ln.strip()][-1:] or ["(no output)"]
        print(f"start p0 + {k}e-13: {'passed' if code == 0 else 'FAILED'} ({secs:.0f} s) {tail[0]}")
        if code:
            print("\n".join("    " + ln for ln in out.strip().splitlines()[-40:]))
        passed += code == 0
    print(f"{passed} of {a.starts} starts passed")
    return 0 if passed == a.starts else 1


if __name__ == "__main__":
    sys.exit(main())
