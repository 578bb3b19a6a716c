"""The MuJoCo versions sleigh-mj supports (pyproject.toml), and every output naming the one
it ran on (``mujoco_version``)."""

import json
import os
import subprocess
import sys

import mujoco
import pytest
import tomllib
from conftest import ROOT
from packaging.requirements import Requirement
from packaging.version import Version

from sleigh_mj.runtime import io as _io

#: The oldest and the newest release measured (docs/guides/knives.md, "MuJoCo versions").
OLDEST, NEWEST = "4.0.1", "4.2.0"


def _requirement() -> Requirement:
    deps = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["dependencies"]
    (req,) = [Requirement(d) for d in deps if Requirement(d).name == "mujoco"]
    return req


def test_every_supported_version_satisfies_the_requirement():
    # pip keeps an installed MuJoCo that satisfies the requirement: a user's 4.2.0 (or any
    # 4.x from 4.0.1 on) is never downgraded; 4.0.0 and 5.0 are outside
    spec = _requirement().specifier
    for v in (OLDEST, "4.1.0", NEWEST, "4.9.9"):
        assert spec.contains(v), (v, str(spec))
    for v in ("4.0.0", "3.17.0", "5.0.0"):
        assert not spec.contains(v), (v, str(spec))
    assert spec.contains(mujoco.__version__)  # this environment's


def test_the_running_version_is_what_outputs_name():
    assert _io.mujoco_version() == mujoco.__version__
    assert Version(OLDEST) <= Version(mujoco.__version__)


def test_validate_json_and_result_files_name_the_mujoco_version(tmp_path, capsys):
    from sleigh_mj.cli import main

    assert main(["validate", "--periods", "2", "--json"]) == 0
    js = json.loads(capsys.readouterr().out)
    assert js["mujoco_version"] == mujoco.__version__
    f = tmp_path / "run.npz"
    argv = ["simulate", "--engine", "reduced", "--periods", "1", "--out", str(f), "--json"]
    assert main(argv) == 0
    assert json.loads(capsys.readouterr().out)["mujoco_version"] == mujoco.__version__
    assert _io.load_npz(f)["mujoco_version"] == mujoco.__version__


@pytest.mark.validation
def test_pip_keeps_the_installed_mujoco():
    """``pip install --dry-run -e .`` in this environment would install no other MuJoCo
    (skips where the package index cannot be reached)."""
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "install",
            "--dry-run",
            "--report",
            "-",
            "-q",
            "-e",
            str(ROOT),
        ],
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, "PIP_DISABLE_PIP_VERSION_CHECK": "1"},
    )
    if r.returncode:
        pytest.skip(f"pip could not resolve here: {r.stderr.strip().splitlines()[-1:]}")
    report = json.loads(r.stdout)
    names = {i["metadata"]["name"].lower(): i["metadata"]["version"] for i in report["install"]}
    for pkg in ("mujoco", "mujoco-core", "mujoco-studio", "mujoco-studio-wasm"):
        assert pkg not in names, (pkg, names.get(pkg))
