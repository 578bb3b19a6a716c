"""The sweep store (``sleigh_mj.runtime.store``) and the one atomic writer, through ``realize`` (the
study that used to keep its own checkpoints), the charts and the figures' report.

Each case of the issue's list is a test, named by its case: a study rerun with another
knife, ``--periods`` or ``--preset`` into the same ``--out`` is refused (exit 2, one line)
and never mixed; a damaged or foreign part is recomputed with one note naming it; the
output path is checked before any work (empty, a folder, not ``.json``, read-only); a full
disk leaves no temporary file; two identical runs at once are refused by the lock; the
report's writer leaves no temporary file when a folder is in its way.  The studies are
tiny (two points of one period at 320 steps: about 20 ms a point).
"""

import contextlib
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import NO_MOUNT, tmpfs

from sleigh_mj import charts, knives, store
from sleigh_mj.cli import main
from sleigh_mj.errors import ArgumentError
from sleigh_mj.params import preset
from sleigh_mj.runtime import io as _io

PY = [sys.executable, "-m", "sleigh_mj.cli"]
STUDY = [
    "realize",
    "--knife",
    "damper",
    "--sweep",
    "k:10:100:2",
    "--periods",
    "1",
    "--steps-per-period",
    "320",
    "--preset",
    "fig2",
    "--workers",
    "1",
]
KW = dict(params=preset("fig2"), periods=1, steps_per_period=320, workers=1)


def cli(argv, capfd):
    code = main([str(a) for a in argv])
    out, err = capfd.readouterr()
    return code, out, err


def files(d):
    """Every file and folder under ``d`` (temporary ones included)."""
    return sorted(str(p.relative_to(d)) for p in Path(d).rglob("*"))


def one_line(res, status=2):
    code, out, err = res
    lines = err.strip().splitlines()
    assert code == status and len(lines) == 1 and "Traceback" not in err, (code, err)
    return lines[0]


def one_note(res):
    """A run that succeeded with exactly one line on stderr: that line."""
    code, out, err = res
    lines = err.strip().splitlines()
    assert code == 0 and len(lines) == 1 and "Traceback" not in err, (code, err)
    return lines[0]


def numbers(result):
    """A study's numbers without its timings."""
    return json.dumps(
        [{k: v for k, v in p.items() if not k.endswith("_per_s")} for p in result["points"]]
    )


@pytest.fixture
def interrupted(monkeypatch):
    """``interrupted(out, **kw)``: a study stopped by Ctrl-C at its second point, leaving
    its first point in ``out.parts``; ``realize_point`` is restored after."""
    real = knives.realize_point

    def run(out, knife="damper", sweep="k:10:100:2", **kw):
        calls = []

        def flaky(task):
            calls.append(task.value)
            if len(calls) == 2:
                raise KeyboardInterrupt
            return real(task)

        monkeypatch.setattr(knives, "realize_point", flaky)
        try:
            with pytest.raises(KeyboardInterrupt):
                knives.realize(knife, sweep, out=str(out), **{**KW, **kw})
        finally:
            monkeypatch.setattr(knives, "realize_point", real)
        assert sorted(os.listdir(str(out) + ".parts")) == ["000.json", "manifest.json", "runs.json"]

    return run


@pytest.fixture(scope="module")
def clean():
    """The tiny study computed without any store."""
    return knives.realize("damper", "k:10:100:2", **KW)


# --- another study into the same --out --------------------------------------------------


@pytest.mark.parametrize(
    "change",
    [
        pytest.param(["--knife", "wheel", "--sweep", "friction:1:10:2"], id="foreign-knife"),
        pytest.param(["--periods", "2"], id="foreign-periods"),
        pytest.param(["--preset", "fig10g"], id="foreign-preset"),
        pytest.param(["--steps-per-period", "640"], id="foreign-steps"),
        pytest.param(["--drive", "prescribed"], id="foreign-drive"),
    ],
)
def test_another_study_into_the_same_out_is_refused(tmp_path, capfd, interrupted, change):
    out = tmp_path / "r.json"
    interrupted(out)
    before = files(tmp_path)
    argv = list(STUDY)
    for flag, value in zip(change[::2], change[1::2]):
        i = argv.index(flag) if flag in argv else len(argv)
        argv[i : i + 2] = [flag, value]
    line = one_line(cli(argv + ["--out", out, "--json"], capfd))
    assert "has an unfinished realize study made with other arguments" in line, line
    assert f"{out}.parts" in line and "remove that folder or choose another --out" in line
    assert files(tmp_path) == before  # nothing computed, nothing mixed
    # the same study resumes from its part
    code, o, err = cli(STUDY + ["--out", out, "--json"], capfd)
    assert code == 0, err
    assert files(tmp_path) == ["r.json"]


def test_a_finished_study_then_another_overwrites_it_whole(tmp_path, capfd):
    out = tmp_path / "r.json"
    assert cli(STUDY + ["--out", out, "--json"], capfd)[0] == 0
    assert (
        cli(
            STUDY[:2]
            + ["wheel", "--sweep", "friction:1:10:2"]
            + STUDY[5:]
            + ["--out", out, "--json"],
            capfd,
        )[0]
        == 0
    )
    saved = json.loads(out.read_text())
    assert saved["knife"] == "wheel" and [p["value"] for p in saved["points"]] == [1.0, 10.0]
    assert files(tmp_path) == ["r.json"]


# --- damaged and foreign parts ----------------------------------------------------------


@pytest.mark.parametrize(
    "damage, reason",
    [
        pytest.param(b"", "Expecting value", id="damaged-part-empty"),
        pytest.param(b"{not json", "Expecting property name", id="damaged-part-json"),
        pytest.param(b"[1, 2]", "not a JSON object", id="damaged-part-list"),
        pytest.param(b"\xff\xfe", "codec can't decode", id="damaged-part-bytes"),
        pytest.param(None, "no p_rel_err", id="damaged-part-keys"),
        pytest.param("other-value", "its value 55.0 is not k = 10.0", id="damaged-part-value"),
    ],
)
def test_damaged_part_is_recomputed_with_one_note(
    tmp_path, capfd, interrupted, clean, damage, reason
):
    out = tmp_path / "r.json"
    interrupted(out)
    part = Path(f"{out}.parts/000.json")
    if damage is None or damage == "other-value":  # a JSON object, with this digest
        pt = json.loads(part.read_text())
        if damage is None:
            del pt["p_rel_err"]
        else:
            pt["value"] = 55.0
        part.write_text(json.dumps(pt))
    else:
        part.write_bytes(damage)
    code, o, err = res = cli(STUDY + ["--out", out, "--json"], capfd)
    line = one_note(res)
    assert line.startswith(f"sleigh-mj: note: realize study part {part} was damaged (")
    assert reason in line and line.endswith("recomputing it"), line
    assert numbers(json.loads(o)) == numbers(clean)
    assert files(tmp_path) == ["r.json"]


@pytest.mark.parametrize("source", ["another-study", "no-digest"])
def test_foreign_part_is_recomputed_with_one_note(tmp_path, capfd, interrupted, clean, source):
    """A part of another study (copied in), or one written before parts had digests (the
    old per-point JSON, same value, drive and steps), is not this study's."""
    out = tmp_path / "r.json"
    interrupted(out)
    part = Path(f"{out}.parts/000.json")
    if source == "another-study":
        other = tmp_path / "o.json"
        interrupted(other, periods=2)
        foreign = Path(f"{other}.parts/000.json").read_bytes()
    else:
        pt = json.loads(part.read_text())
        pt.pop(store.DIGEST_KEY)
        foreign = json.dumps(pt).encode()
    part.write_bytes(foreign)
    code, o, err = res = cli(STUDY + ["--out", out, "--json"], capfd)
    line = one_note(res)
    assert (
        f"note: realize study part {part} belongs to another realize study (digest " in line
        and line.endswith("recomputing it")
    ), line
    assert ("digest none," in line) == (source == "no-digest"), line
    assert numbers(json.loads(o)) == numbers(clean)
    assert "r.json" in files(tmp_path) and "r.json.parts" not in files(tmp_path)


def test_damaged_run_record_is_a_note_and_the_study_finishes(tmp_path, capfd, interrupted, clean):
    out = tmp_path / "r.json"
    interrupted(out)
    runs = Path(f"{out}.parts/runs.json")
    runs.write_text("{broken")
    res = cli(STUDY + ["--out", out, "--json"], capfd)
    assert f"run record {runs} was damaged" in one_note(res)
    saved = json.loads(out.read_text())
    assert [r["chunks_todo"] for r in saved["executor_runs"]] == [1]
    assert numbers(saved) == numbers(clean)


# --- the output path, checked before any work -------------------------------------------


@pytest.mark.parametrize(
    "case", ["out-empty", "out-folder", "out-npz", "out-parts-file", "out-missing-folder-file"]
)
def test_bad_out_is_refused_before_any_work(tmp_path, capfd, monkeypatch, case):
    monkeypatch.setattr(knives, "realize_point", lambda t: pytest.fail("work was done"))
    (tmp_path / "adir.json").mkdir()
    (tmp_path / "f").write_text("")
    (tmp_path / "p.json.parts").write_text("")
    out, match = {
        "out-empty": ("", r"--out must not be empty"),
        "out-folder": (tmp_path / "adir.json", r"--out '.*adir\.json' is a folder; name a file"),
        "out-npz": (tmp_path / "r.npz", r"--out must name a \.json file, got '.*r\.npz'"),
        "out-parts-file": (
            tmp_path / "p.json",
            r"--out '.*p\.json': '.*p\.json\.parts' is a file, not a folder",
        ),
        "out-missing-folder-file": (tmp_path / "f" / "r.json", r"'.*f' is a file, not a folder"),
    }[case]
    before = files(tmp_path)
    t = time.perf_counter()
    line = one_line(cli(STUDY + ["--out", out, "--json"], capfd))
    assert time.perf_counter() - t < 5
    import re

    assert re.search(match, line), line
    assert files(tmp_path) == before
    with pytest.raises(ArgumentError, match=match.replace("--out", "out")) as e:
        knives.realize("damper", "k:10:100:2", out=str(out), **KW)
    assert e.value.arg == "out" and "--" not in str(e.value), str(e.value)  # the library's words


def _as_nobody(argv, cwd):
    """``main(argv)`` in a forked child as uid/gid 65534: ``(code, out, err)``."""
    import io

    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:
        try:
            os.close(r)
            os.chdir(cwd)
            os.setgid(65534)
            os.setuid(65534)
            o, e = io.StringIO(), io.StringIO()
            with contextlib.redirect_stdout(o), contextlib.redirect_stderr(e):
                c = main(argv)
            os.write(w, json.dumps([c, o.getvalue(), e.getvalue()]).encode())
        finally:
            os._exit(0)
    os.close(w)
    with os.fdopen(r, "rb") as f:
        data = f.read()
    os.waitpid(pid, 0)
    assert data, "the child as uid 65534 failed"
    return tuple(json.loads(data))


@pytest.mark.skipif(
    os.geteuid() != 0,
    reason="needs root to os.setuid to an unprivileged user (a root process ignores chmod)",
)
def test_out_readonly_is_exit_2_before_any_work():
    top = Path(tempfile.mkdtemp())
    try:
        os.chmod(top, 0o755)  # readable, not writable, by uid 65534
        res = _as_nobody(STUDY + ["--out", str(top / "r.json"), "--json"], cwd=str(top))
        line = one_line(res)
        assert "--out" in line and "cannot write in" in line and "Permission denied" in line
        assert files(top) == []
    finally:
        subprocess.run(["rm", "-rf", str(top)])


def fill(d):
    """Fill the filesystem of ``d`` (a file ``filler``)."""
    with open(os.path.join(d, "filler"), "ab", buffering=0) as f:  # (nothing left to flush)
        try:
            while True:
                f.write(b"\0" * 4096)
        except OSError:
            pass
        try:
            while True:
                f.write(b"\0")
        except OSError:
            pass


@pytest.mark.skipif(NO_MOUNT is not None, reason=str(NO_MOUNT))
def test_out_readonly_filesystem_is_exit_2(capfd):
    with tmpfs(ro=True) as d:
        line = one_line(cli(STUDY + ["--out", d / "r.json", "--json"], capfd))
        assert "--out" in line and "Read-only file system" in line, line
        assert files(d) == []


@pytest.mark.skipif(NO_MOUNT is not None, reason=str(NO_MOUNT))
def test_full_disk_leaves_no_temporary_file_and_keeps_the_parts(capfd, monkeypatch, clean):
    """The disk fills during a point, then (with room again) after the points, before the
    result: each time exit 1 naming the file, no temporary file, the finished points kept;
    with room again the rerun computes nothing and writes the result."""
    real_point, real_fit = knives.realize_point, knives.fit_order
    with tmpfs("512k") as d:
        out = d / "r.json"
        monkeypatch.setattr(knives, "realize_point", lambda t: (real_point(t), fill(d))[0])
        line = one_line(cli(STUDY + ["--out", out, "--json"], capfd), status=1)
        assert line == (
            f"sleigh-mj realize: error: cannot write {out}.parts/000.json: No space left on device"
        )
        assert files(d) == [
            "filler",
            "r.json.parts",
            "r.json.parts/manifest.json",
            "r.json.parts/runs.json",
        ]
        (d / "filler").unlink()
        monkeypatch.setattr(knives, "realize_point", real_point)
        monkeypatch.setattr(knives, "fit_order", lambda *a, **k: (fill(d), real_fit(*a, **k))[1])
        line = one_line(cli(STUDY + ["--out", out, "--json"], capfd), status=1)
        assert line == f"sleigh-mj realize: error: cannot write {out}: No space left on device"
        assert files(d) == [
            "filler",
            "r.json.parts",
            "r.json.parts/000.json",
            "r.json.parts/001.json",
            "r.json.parts/manifest.json",
            "r.json.parts/runs.json",
        ]
        (d / "filler").unlink()
        monkeypatch.setattr(knives, "fit_order", real_fit)
        monkeypatch.setattr(knives, "realize_point", lambda t: pytest.fail("recomputed"))
        code, o, err = cli(STUDY + ["--out", out, "--json"], capfd)
        assert code == 0, err
        assert files(d) == ["r.json"] and numbers(json.loads(o)) == numbers(clean)
        saved = json.loads(out.read_text())
        assert [r["chunks_todo"] for r in saved["executor_runs"]] == [2, 2]


@pytest.mark.skipif(NO_MOUNT is not None, reason=str(NO_MOUNT))
@pytest.mark.parametrize("kind", ["json", "npz", "png", "interrupt"])
def test_the_atomic_writer_removes_its_temporary_file_on_every_failure(kind):
    with tmpfs("64k") as d:
        target = d / f"x.{kind}"
        fill(d)
        if kind == "interrupt":
            (d / "filler").unlink()

            def write(fh):
                fh.write(b"half")
                raise KeyboardInterrupt

            with pytest.raises(KeyboardInterrupt):
                _io.write_atomic(target, write)
        else:
            with pytest.raises(OSError, match="No space left") as e:
                if kind == "json":
                    _io.write_json(target, {"a": list(range(20000))})
                elif kind == "npz":
                    _io.save_npz(target, {"a": np.arange(20000.0)})
                else:
                    import matplotlib

                    matplotlib.use("Agg")
                    import matplotlib.pyplot as plt

                    _io.save_png(plt.figure(), target)
            assert e.value.filename == str(target)
        assert [f for f in files(d) if f != "filler"] == []


def test_the_atomic_writer_gives_the_umask_mode_and_a_unique_name(tmp_path, monkeypatch):
    names = []
    real = tempfile.mkstemp
    monkeypatch.setattr(tempfile, "mkstemp", lambda **kw: names.append(real(**kw)) or names[-1])
    old = os.umask(0o027)
    try:
        _io.write_text(tmp_path / "a.txt", "x")
    finally:
        os.umask(old)
    assert (tmp_path / "a.txt").stat().st_mode & 0o777 == 0o640
    assert os.path.basename(names[0][1]).startswith(f".tmp-{os.getpid()}-")
    assert os.path.dirname(names[0][1]) == str(tmp_path)


# --- two identical runs at once ---------------------------------------------------------


@pytest.mark.validation
def test_two_runs_lock(tmp_path, capfd):
    """The second of two identical studies is refused while the first runs, naming it; the
    first, stopped by SIGTERM, keeps its manifest and leaves no temporary file or lock."""
    # long in MuJoCo steps (which check for signals between samples: 50 periods of 64000
    # steps), short in the reduced run computed first (one compiled call that a signal
    # cannot interrupt: 20000 periods of it outlasted the test's wait)
    out = tmp_path / "r.json"
    argv = (
        STUDY[:5]
        + ["--periods", "50", "--steps-per-period", "64000"]
        + STUDY[9:]
        + ["--out", str(out), "--json"]
    )
    a = subprocess.Popen(PY + argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        lock = Path(str(out) + ".parts/lock")
        t = time.time()
        while not lock.exists() and a.poll() is None and time.time() - t < 60:
            time.sleep(0.05)
        line = one_line(cli(argv, capfd))
        alive = a.poll() is None
        # a SIGTERM that lands while numba compiles is lost (llvmlite's ctypes callback
        # prints the exception and goes on), so it is sent again until the run stops
        for _ in range(6):
            a.send_signal(signal.SIGTERM)
            try:
                ra = a.communicate(timeout=10)
                break
            except subprocess.TimeoutExpired:
                continue
    finally:
        a.kill()
    assert alive, ra[1]
    assert f"is in use by process {a.pid} (lock {lock})" in line and "wait for it" in line
    assert a.returncode == 143 and "terminated (SIGTERM)" in ra[1], ra[1]
    left = files(tmp_path)
    assert "r.json.parts/manifest.json" in left and "r.json" not in left, left
    assert not [f for f in left if ".tmp" in f or f.endswith("lock")], left


# --- the figures' report ----------------------------------------------------------------


def test_a_folder_where_a_figure_writes_is_refused_before_any_figure(tmp_path, capfd):
    (tmp_path / "fig02.png").mkdir()  # fig02's own file
    line = one_line(cli(["figures", "--only", "fig02", "--quick", "--out-dir", tmp_path], capfd))
    assert "--out-dir" in line and "fig02.png there is a folder, where a figure" in line, line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig02.png"]


def test_figures_refuses_a_looping_link_a_figure_named_twice_and_leaves_nothing(
    tmp_path, capfd, monkeypatch
):
    (tmp_path / "loop").symlink_to(tmp_path / "loop")
    for out_dir in (tmp_path / "loop", tmp_path / "loop" / "f"):
        line = one_line(cli(["figures", "--only", "fig02", "--quick", "--out-dir", out_dir], capfd))
        assert "symbolic link that leads nowhere" in line and "--out-dir" in line, line
    argv = ["figures", "--only", "fig02", "fig02", "--quick", "--out-dir", tmp_path / "f"]
    assert "--only names fig02 twice" in one_line(cli(argv, capfd))
    # a scheduler that does not answer: refused, and no empty output folder is left
    argv = ["figures", "--only", "fig02", "--quick", "--out-dir", tmp_path / "g"]
    monkeypatch.setenv("SLEIGH_MJ_CONNECT_TIMEOUT", "1")
    line = one_line(cli([*argv, "--scheduler", "tcp://127.0.0.1:9"], capfd))
    assert "--scheduler" in line, line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["loop"]


def test_report_folder(tmp_path, capfd):
    """A folder where the report goes: refused before any figure (exit 2); the writer
    itself, reached anyway, fails naming the report and leaves no temporary file."""
    from sleigh_mj import figures

    (tmp_path / "reproduction_report.md").mkdir()
    line = one_line(cli(["figures", "--only", "fig02", "--quick", "--out-dir", tmp_path], capfd))
    assert "--out-dir" in line and "reproduction_report.md there is a folder" in line, line
    with pytest.raises(OSError) as e:
        figures._write_report(
            str(tmp_path / "reproduction_report.md"), [], {}, quick=True, command="x"
        )
    assert e.value.filename == str(tmp_path / "reproduction_report.md")
    assert files(tmp_path) == ["reproduction_report.md"]


# --- the store itself, and the charts on it ---------------------------------------------


def test_the_digest_covers_the_kernels_code(tmp_path, monkeypatch):
    sig = {"kind": "lyapunov"}
    a = store.SweepStore(tmp_path / "c.npz", sig)
    code = store.code_version()
    monkeypatch.setattr(store, "_CODE", ["another-kernel"])
    b = store.SweepStore(tmp_path / "c.npz", sig)
    assert a.signature["code"] == code and len(code) == 16
    assert b.signature["code"] == "another-kernel" and a.digest != b.digest
    with a:
        pass
    with pytest.raises(ValueError, match="unfinished chart made by other code"):
        b.open()
    assert not os.path.exists(b.parts + "/lock")


_RESUME_PROBE = """
import sys
from sleigh_mj import store
from sleigh_mj.errors import ArgumentError
st = store.SweepStore(sys.argv[1], {"command": "validate --statistics", "knife": "skate"},
                      what="statistics run")
try:
    st.open()
except ArgumentError as e:
    print("refused:", e)
else:
    st.close()
    print("opened", store.code_version())
"""


@pytest.mark.validation  # (four fresh interpreters importing the package: 6-10 s)
def test_a_resume_after_the_code_or_a_model_changed_is_refused(tmp_path):
    # the digest covers every source and model file: in a copy of the package and its
    # models, an unfinished study is refused, naming the code, once a knife's code or a
    # model file has changed, and resumes again once the file is as it was
    import shutil

    root = Path(__file__).resolve().parents[2]
    ign = shutil.ignore_patterns("__pycache__")
    shutil.copytree(root / "sleigh_mj", tmp_path / "sleigh_mj", ignore=ign)
    shutil.copytree(root / "models", tmp_path / "models", ignore=ign)
    out = str(tmp_path / "run.json")

    def probe():
        r = subprocess.run(
            [sys.executable, "-c", _RESUME_PROBE, out],
            env={**os.environ, "PYTHONPATH": str(tmp_path)},
            cwd=tmp_path,
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert r.returncode == 0, r.stderr
        return r.stdout.strip()

    first = probe()
    assert first.startswith("opened ")
    for edit, note in (
        ("sleigh_mj/fullbody/knives.py", "# edited"),
        ("models/sleigh_skate.xml", "<!---->"),
    ):
        f = tmp_path / edit
        text = f.read_text()
        f.write_text(text + "\n" + note + "\n")
        again = probe()
        assert again.startswith("refused:") and "made by other code" in again, again
        f.write_text(text)
    assert probe() == first  # the same code resumes


ARGS = ("lyapunov", preset("fig8"), ("mu", 0.8, 0.85, 5), ("nu1", 0.3, 0.4, 7))
CKW = dict(transient=5, periods=10, workers=1)


def test_a_chart_of_before_the_store_resumes(tmp_path, interrupt_second_chunk, monkeypatch):
    """A chart interrupted before the store (manifest without ``code``, parts without a
    digest) resumes from its finished part, with the same numbers."""
    ref = charts.chart(*ARGS, out=str(tmp_path / "ref.npz"), **CKW)
    out = str(tmp_path / "c.npz")
    with interrupt_second_chunk(), pytest.raises(KeyboardInterrupt):
        charts.chart(*ARGS, out=out, **CKW)
    parts = Path(out + ".parts")
    man = json.loads((parts / "manifest.json").read_text())
    legacy = {k: v for k, v in man.items() if k not in ("digest", "code")}
    (parts / "manifest.json").write_text(json.dumps({"digest": store.digest_of(legacy), **legacy}))
    with np.load(parts / "chunk000000.npz") as f:
        old = {k: f[k] for k in f.files if k != store.DIGEST_KEY}
    np.savez(parts / "chunk000000.npz", **old)
    seen = []
    real = charts._chunk_work
    monkeypatch.setattr(charts, "_chunk_work", lambda t: seen.append(1) or real(t))
    res = charts.chart(*ARGS, out=out, **CKW)
    assert len(seen) == 1  # 35 points: 2 chunks, the first one resumed
    assert np.array_equal(res["L1"], ref["L1"], equal_nan=True)
    assert not parts.exists()


def test_a_foreign_chart_part_is_recomputed_with_a_note(tmp_path, interrupt_second_chunk, capfd):
    ref = charts.chart(*ARGS, out=str(tmp_path / "ref.npz"), **CKW)
    out = str(tmp_path / "c.npz")
    other = str(tmp_path / "o.npz")
    with interrupt_second_chunk(), pytest.raises(KeyboardInterrupt):
        charts.chart(*ARGS, out=out, **CKW)
    with interrupt_second_chunk(), pytest.raises(KeyboardInterrupt):
        charts.chart(*ARGS[:3], ("nu1", 0.3, 0.5, 7), out=other, **CKW)
    os.replace(other + ".parts/chunk000000.npz", out + ".parts/chunk000000.npz")
    capfd.readouterr()
    res = charts.chart(*ARGS, out=out, **CKW)
    err = capfd.readouterr().err.strip().splitlines()
    assert (
        len(err) == 1
        and f"chart part {out}.parts/chunk000000.npz belongs to another chart" in err[0]
    ), err
    assert np.array_equal(res["L1"], ref["L1"], equal_nan=True)


# --- validate --statistics on the store -------------------------------------------------

STATS = [
    "validate",
    "--statistics",
    "--preset",
    "fig10g",
    "--periods",
    "16",
    "--transient",
    "10",
    "--steps-per-period",
    "160",
    "--workers",
    "1",
]


def test_statistics_resume_from_their_segments_and_refuse_another_run(tmp_path, capfd, monkeypatch):
    from sleigh_mj import statistics

    code, ref, err = cli(STATS + ["--json"], capfd)
    assert code == 0, err
    ref = json.loads(ref)
    out = tmp_path / "s.json"
    real, calls = statistics.fullbody_segment, []

    def flaky(task):
        calls.append(task.p0)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(task)

    monkeypatch.setattr(statistics, "fullbody_segment", flaky)
    assert cli(STATS + ["--out", out, "--json"], capfd)[0] == 130
    assert sorted(os.listdir(f"{out}.parts")) == ["manifest.json", "runs.json", "segment0000.npz"]
    before = files(tmp_path)
    line = one_line(
        cli([a if a != "16" else "24" for a in STATS] + ["--out", out, "--json"], capfd)
    )
    assert "has an unfinished statistics run made with other arguments" in line, line
    assert files(tmp_path) == before
    monkeypatch.setattr(statistics, "fullbody_segment", lambda t: calls.append(t.p0) or real(t))
    code, o, err = cli(STATS + ["--out", out, "--json"], capfd)
    assert code == 0, err
    assert len(calls) == 2 + 7  # 8 segments: the first was kept
    got = json.loads(o)
    assert [r["chunks_todo"] for r in got.pop("executor_runs")] == [8, 7]
    assert json.dumps(got) == json.dumps(ref)  # the same numbers, to the bit
    saved = json.loads(out.read_text())
    saved.pop("executor_runs")
    assert json.dumps(saved) == json.dumps(ref)
    assert files(tmp_path) == ["s.json"]


@pytest.mark.parametrize(
    "argv, match",
    [
        (STATS + ["--out", "{d}/s.npz"], r"--out must name a \.json file"),
        (STATS + ["--out", ""], r"--out must not be empty"),
        (STATS[:1] + STATS[2:6] + ["--out", "{d}/s.json"], r"--out is used only with --statistics"),
    ],
    ids=["stats-out-npz", "stats-out-empty", "out-without-statistics"],
)
def test_statistics_out_is_checked_before_any_work(tmp_path, capfd, argv, match):
    import re

    line = one_line(cli([a.format(d=tmp_path) for a in argv] + ["--json"], capfd))
    assert re.search(match, line), line
    assert files(tmp_path) == []


# --- orbit diagrams ----------------------------------------------------------------------

DIAGRAM = [
    "orbit-diagram",
    "--preset",
    "fig10g",
    "--vary",
    "mu:0.85:0.9:70",
    "--transient",
    "20",
    "--keep",
    "8",
    "--lyap-periods",
    "20",
    "--workers",
    "1",
]


def test_orbit_diagram_resumes_from_its_parts_and_refuses_another(tmp_path, capfd, monkeypatch):
    """An orbit diagram keeps its continuation and each chunk of exponents in the store: a
    run interrupted at its second chunk resumes with the same numbers (computing only the
    chunks it lacked), and a diagram with other arguments into the same --out is refused."""
    ref = tmp_path / "ref.npz"
    assert cli(DIAGRAM + ["--out", ref, "--json"], capfd)[0] == 0
    out = tmp_path / "o.npz"
    real, calls = charts._diagram_exponents, []

    def flaky(task):
        calls.append(task.p.size)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(task)

    monkeypatch.setattr(charts, "_diagram_exponents", flaky)
    assert cli(DIAGRAM + ["--out", out, "--json"], capfd)[0] == 130
    parts = sorted(os.listdir(f"{out}.parts"))
    assert parts == ["manifest.json", "part000000.npz", "part000001.npz", "runs.json"], parts
    line = one_line(cli([a if a != "20" else "21" for a in DIAGRAM] + ["--out", out], capfd))
    assert "has an unfinished orbit diagram made with other arguments" in line, line
    calls.clear()
    monkeypatch.setattr(charts, "_diagram_exponents", lambda t: calls.append(t.p.size) or real(t))
    monkeypatch.setattr(charts, "_continue", lambda *a, **k: pytest.fail("continued again"))
    assert cli(DIAGRAM + ["--out", out, "--json"], capfd)[0] == 0
    assert calls == [32, 6]  # 70 values: chunks of 32, 32 and 6; the first was kept
    assert not os.path.exists(f"{out}.parts")
    a, b = np.load(ref), np.load(out)
    for k in ("values", "p", "q", "exponents", "asymmetry", "regime", "escaped"):
        assert np.array_equal(a[k], b[k], equal_nan=True), k
    meta = json.loads(str(b["meta_json"]))
    assert [r["chunks_todo"] for r in meta["executor_runs"]] == [3, 2]


def test_orbit_diagram_out_is_checked_before_any_work(tmp_path, capfd, monkeypatch):
    monkeypatch.setattr(charts, "_continue", lambda *a, **k: pytest.fail("work was done"))
    line = one_line(cli(DIAGRAM + ["--out", tmp_path], capfd))
    assert "--out" in line, line
    with pytest.raises(ArgumentError, match="^out "):
        charts.orbit_diagram(preset("fig10g"), ("mu", 0.85, 0.9, 3), out=str(tmp_path))
    assert files(tmp_path) == []
