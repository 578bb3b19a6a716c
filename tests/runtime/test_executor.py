"""The sweep executor: local pool against a Dask LocalCluster, killed workers and clients,
bad --scheduler values.

One LocalCluster of two single-threaded worker processes serves the whole module (its
start-up takes seconds)."""

import json
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from sleigh_mj import charts, executor, statistics
from sleigh_mj.cli import main
from sleigh_mj.params import preset

distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def cluster():
    import logging

    with (
        distributed.LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            dashboard_address=":0",
            silence_logs=logging.ERROR,
        ) as c,
        distributed.Client(c, set_as_default=False) as client,
    ):
        client.wait_for_workers(2, timeout=60)
        yield c.scheduler_address, client


ARGS = ("regime", preset("fig8"), ("mu", 0.78, 0.9, 10), ("nu1", 0.3, 0.4, 10))
KW = dict(transient=100, periods=100)


def _same(a, b):
    assert a.keys() == b.keys()
    for k in a:
        assert np.array_equal(a[k], b[k], equal_nan=True), k


@pytest.mark.validation
def test_chart_on_dask_equals_local_pool_bit_for_bit(cluster, tmp_path):
    address, _ = cluster
    one = charts.chart(*ARGS, out=str(tmp_path / "one.npz"), workers=1, **KW)
    pool = charts.chart(*ARGS, out=str(tmp_path / "pool.npz"), workers=2, **KW)
    dask = charts.chart(*ARGS, out=str(tmp_path / "dask.npz"), scheduler=address, **KW)
    _same(one, pool)
    _same(one, dask)
    assert np.isfinite(one["L1"]).all() and (one["regime"] >= 0).all()
    # provenance: the executor of each run is stored with the result
    with np.load(tmp_path / "dask.npz") as z:
        runs = json.loads(str(z["meta_json"]))["executor_runs"]
    assert [(r["scheduler"], r["workers"], r["chunks_todo"]) for r in runs] == [(address, 2, 4)]
    with np.load(tmp_path / "pool.npz") as z:
        runs = json.loads(str(z["meta_json"]))["executor_runs"]
    assert [(r["scheduler"], r["workers"]) for r in runs] == [("local-pool", 2)]


def test_environment_variable_names_the_scheduler(cluster, tmp_path, monkeypatch):
    address, _ = cluster
    monkeypatch.setenv("SLEIGH_MJ_SCHEDULER", address)
    out = tmp_path / "env.npz"
    assert (
        main(
            [
                "chart",
                "--kind",
                "lyapunov",
                "--preset",
                "fig8",
                "--x",
                "mu:0.8:0.9:3",
                "--y",
                "nu1:0.3:0.4:2",
                "--transient",
                "50",
                "--periods",
                "50",
                "--out",
                str(out),
                "--json",
            ]
        )
        == 0
    )
    with np.load(out) as z:
        assert json.loads(str(z["meta_json"]))["executor_runs"][0]["scheduler"] == address


@pytest.mark.validation
def test_orbit_diagram_and_statistics_on_dask_are_identical(cluster):
    address, _ = cluster
    vary = ("mu", 0.8, 0.84, 40)  # 40 values: two chunks of exponents
    a = charts.orbit_diagram(
        preset("fig9"), vary, transient=50, keep=10, lyap_periods=40, workers=1
    )
    b = charts.orbit_diagram(
        preset("fig9"), vary, transient=50, keep=10, lyap_periods=40, scheduler=address
    )
    _same(a, b)
    kw = dict(p0=0.5, periods=16, transient=20, steps_per_period=400, segments=4)
    s1 = statistics.validate_statistics(preset("fig13b"), workers=1, **kw)
    s2 = statistics.validate_statistics(preset("fig13b"), scheduler=address, **kw)
    assert s1 == s2


def _worker_pids(client):
    return list(client.run(os.getpid).values())


LONG = ("lyapunov", preset("fig8"), ("mu", 0.78, 0.9, 16), ("nu1", 0.3, 0.4, 16))
LONG_KW = dict(transient=200, periods=3000)  # 8 chunks of about a second each


@pytest.fixture(scope="module")
def long_ref(tmp_path_factory):
    return charts.chart(
        *LONG, out=str(tmp_path_factory.mktemp("ref") / "ref.npz"), workers=2, **LONG_KW
    )


@pytest.mark.validation
def test_killed_worker_loses_nothing(cluster, long_ref, tmp_path):
    address, client = cluster
    args, kw, ref = LONG, LONG_KW, long_ref
    out = str(tmp_path / "kill.npz")
    box = {}
    th = threading.Thread(
        target=lambda: box.update(res=charts.chart(*args, out=out, scheduler=address, **kw))
    )
    th.start()
    deadline = time.time() + 120
    while time.time() < deadline and not any(client.processing().values()):
        time.sleep(0.05)
    busy = [a for a, t in client.processing().items() if t]
    pid = client.run(os.getpid, workers=[busy[0]])[busy[0]]
    os.kill(pid, signal.SIGKILL)  # a worker dies holding a chunk
    killed_midway = th.is_alive()
    th.join(300)
    assert killed_midway and not th.is_alive()
    _same(ref, box["res"])
    client.wait_for_workers(2, timeout=60)  # the nanny restarts it
    assert pid not in _worker_pids(client)


@pytest.mark.validation
def test_killed_client_resumes_from_its_parts(cluster, long_ref, tmp_path):
    address, _ = cluster
    spec = [
        "--kind",
        "lyapunov",
        "--preset",
        "fig8",
        "--x",
        "mu:0.78:0.9:16",
        "--y",
        "nu1:0.3:0.4:16",
        "--transient",
        "200",
        "--periods",
        "3000",
    ]
    out = tmp_path / "client.npz"
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "sleigh_mj.cli",
            "chart",
            *spec,
            "--scheduler",
            address,
            "--out",
            str(out),
            "--json",
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    parts = tmp_path / "client.npz.parts"
    deadline = time.time() + 120
    while (
        time.time() < deadline and proc.poll() is None and len(list(parts.glob("chunk*.npz"))) < 2
    ):
        time.sleep(0.05)
    proc.kill()
    proc.wait()
    done = len(list(parts.glob("chunk*.npz")))
    assert 2 <= done < 8 and not out.exists()
    assert main(["chart", *spec, "--scheduler", address, "--out", str(out), "--json"]) == 0
    with np.load(out) as z:
        res = {k: z[k] for k in ("L1", "L2", "L1_err", "escaped")}
        runs = json.loads(str(z["meta_json"]))["executor_runs"]
    assert [r["chunks_todo"] for r in runs] == [8, 8 - done]
    for k in res:
        assert np.array_equal(long_ref[k], res[k], equal_nan=True), k


@pytest.mark.parametrize(
    "value, words",
    [
        ("nonsense", "--scheduler must be local:N"),
        ("local:0", "--scheduler must be local:N with N in 1..256"),
        ("local:two", "--scheduler must be local:N"),
        ("tcp://127.0.0.1:70000", "port 1..65535"),
        ("http://127.0.0.1:8786", "--scheduler must be"),
        ("local: 2", "with no space in it"),
        ("local:+2", "--scheduler must be local:N"),
    ],
)
def test_bad_scheduler_values_exit_2_with_one_line(value, words, tmp_path, capsys):
    out = tmp_path / "c.npz"
    rc = main(
        [
            "chart",
            "--kind",
            "lyapunov",
            "--x",
            "mu:0.8:0.9:2",
            "--y",
            "nu1:0.3:0.4:2",
            "--scheduler",
            value,
            "--out",
            str(out),
        ]
    )
    err = capsys.readouterr().err
    assert rc == 2 and words in err and len(err.strip().splitlines()) == 1
    assert not out.exists() and not os.path.exists(str(out) + ".parts")


def test_unreachable_scheduler_fails_fast_with_the_address(tmp_path, capsys, monkeypatch):
    import socket

    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    monkeypatch.setenv("SLEIGH_MJ_CONNECT_TIMEOUT", "1.5")
    out = tmp_path / "c.npz"
    t = time.perf_counter()
    rc = main(
        [
            "chart",
            "--kind",
            "lyapunov",
            "--x",
            "mu:0.8:0.9:2",
            "--y",
            "nu1:0.3:0.4:2",
            "--scheduler",
            f"127.0.0.1:{port}",
            "--out",
            str(out),
        ]
    )
    took = time.perf_counter() - t
    err = capsys.readouterr().err
    assert rc == 2 and f"tcp://127.0.0.1:{port}" in err and "1.5 s" in err
    assert len(err.strip().splitlines()) == 1 and took < 30
    assert not out.exists() and not os.path.exists(str(out) + ".parts")


def test_a_service_that_is_not_dask_is_one_line(tmp_path, capsys, monkeypatch):
    import socket

    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(4)
    port = srv.getsockname()[1]

    def answer():  # whatever connects gets bytes that are no Dask handshake
        with srv:
            while True:
                try:
                    c, _ = srv.accept()
                except OSError:
                    return
                with c:
                    c.sendall(b"\xff" * 64)
                    time.sleep(0.2)

    threading.Thread(target=answer, daemon=True).start()
    monkeypatch.setenv("SLEIGH_MJ_CONNECT_TIMEOUT", "1.5")
    rc = main(
        [
            "chart",
            "--kind",
            "lyapunov",
            "--x",
            "mu:0.8:0.9:2",
            "--y",
            "nu1:0.3:0.4:2",
            "--scheduler",
            f"127.0.0.1:{port}",
            "--out",
            str(tmp_path / "c.npz"),
        ]
    )
    err = capsys.readouterr().err
    srv.close()
    assert rc == 2 and f"tcp://127.0.0.1:{port}" in err
    assert len(err.strip().splitlines()) == 1, err


def test_missing_extra_says_what_to_install(monkeypatch, tmp_path, capsys):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import fails
    rc = main(
        [
            "chart",
            "--kind",
            "lyapunov",
            "--x",
            "mu:0.8:0.9:2",
            "--y",
            "nu1:0.3:0.4:2",
            "--scheduler",
            "local:2",
            "--out",
            str(tmp_path / "c.npz"),
        ]
    )
    err = capsys.readouterr().err
    assert rc == 2 and "pip install -e '.[cluster]'" in err
    assert len(err.strip().splitlines()) == 1


def test_local_n_starts_and_closes_a_cluster():
    with executor.executor(scheduler="local:1") as ex:
        assert ex.provenance() == {"scheduler": "local:1", "workers": 1, "threads_per_worker": 1}
        assert ex.submit(pow, 2, 10).result() == 1024
        assert ex.address.startswith("tcp://")
    assert executor.parse_scheduler("host:8786") == ("address", "tcp://host:8786")
    with pytest.raises(ValueError, match="local:N"):
        executor.parse_scheduler("local:-1")


def test_figures_run_their_sweeps_on_the_scheduler(cluster, tmp_path):
    from sleigh_mj import figures

    address, _ = cluster
    res = figures.run_figures(str(tmp_path), only=["fig08"], quick=True, scheduler=address)
    assert os.path.exists(res["pngs"][0]) and res["rows"]
    with np.load(tmp_path / "fig08.npz") as z:
        runs = json.loads(str(z["meta_json"]))["executor_runs"]
    assert [(r["scheduler"], r["workers"]) for r in runs] == [(address, 2)]


def test_realize_on_dask_equals_one_process(cluster, tmp_path):
    from sleigh_mj import knives

    address, _ = cluster
    kw = dict(params=preset("fig2"), periods=3)
    one = knives.realize("damper", "k:10:100:2", workers=1, **kw)
    out = str(tmp_path / "r.json")
    dask = knives.realize("damper", "k:10:100:2", scheduler=address, out=out, **kw)

    def numbers(points):  # the timing of each point is not a result
        return json.dumps(
            [{k: v for k, v in p.items() if not k.endswith("_per_s")} for p in points]
        )

    assert numbers(one["points"]) == numbers(dask["points"])
    assert json.dumps([one["order"], one["floor"]]) == json.dumps([dask["order"], dask["floor"]])
    with open(out) as f:
        runs = json.load(f)["executor_runs"]
    assert [(r["scheduler"], r["chunks_todo"]) for r in runs] == [(address, 2)]


CHART = [
    "chart",
    "--kind",
    "lyapunov",
    "--x",
    "mu:0.8:0.9:2",
    "--y",
    "nu1:0.3:0.4:2",
    "--transient",
    "0",
    "--periods",
    "2",
]


def test_a_bad_environment_scheduler_names_the_variable(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("SLEIGH_MJ_SCHEDULER", "garbage")
    out = tmp_path / "c.npz"
    rc = main(CHART + ["--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 2 and len(err.strip().splitlines()) == 1, err
    assert "SLEIGH_MJ_SCHEDULER must be local:N" in err and "--scheduler" not in err
    assert not out.exists() and not os.path.exists(str(out) + ".parts")
    with pytest.raises(ValueError, match=r"^SLEIGH_MJ_SCHEDULER must be"):
        executor.executor()
    monkeypatch.setenv("SLEIGH_MJ_SCHEDULER", "local:0")
    with pytest.raises(ValueError, match=r"^SLEIGH_MJ_SCHEDULER must be local:N"):
        charts.chart(*ARGS, out=str(out), **KW)
    assert not os.path.exists(str(out) + ".parts")


@pytest.mark.parametrize("value", ["local:0", "local:257", "local:999", "local:-1"])
def test_local_n_is_bounded_like_workers(value, tmp_path, capsys):
    rc = main(CHART + ["--scheduler", value, "--out", str(tmp_path / "c.npz")])
    err = capsys.readouterr().err
    assert rc == 2 and "--scheduler must be local:N with N in 1..256" in err, err
    assert executor.parse_scheduler("local:256") == ("local", 256)


def test_workers_are_checked_by_the_library(tmp_path):
    for bad in (0, -3, 10**6, 2.5, True):
        with pytest.raises(ValueError, match=r"^workers must be an integer in 1\.\.256, got"):
            executor.executor(workers=bad)
    with pytest.raises(ValueError, match=r"^workers must be an integer in 1\.\.256"):
        charts.chart(*ARGS, out=str(tmp_path / "c.npz"), workers=0, **KW)
    with pytest.raises(ValueError, match=r"^workers must be"):
        charts.orbit_diagram(
            preset("fig9"), ("mu", 0.8, 0.81, 2), transient=0, keep=2, lyap_periods=0, workers=0
        )
    assert os.listdir(tmp_path) == []
    with executor.executor(workers=1) as ex:
        assert ex.workers == 1


def test_missing_extra_hint_is_the_readmes(monkeypatch, tmp_path, capsys):
    from conftest import docs_text

    monkeypatch.setitem(sys.modules, "distributed", None)  # import fails
    rc = main(CHART + ["--scheduler", "local:2", "--out", str(tmp_path / "c.npz")])
    err = capsys.readouterr().err
    assert rc == 2 and "pip install -e '.[cluster]'" in err, err
    assert "pip install -e '.[cluster]'" in docs_text()


@pytest.mark.validation
@pytest.mark.parametrize("group", [False, True], ids=["process", "process-group"])
def test_ctrl_c_ends_a_dask_run_at_once(tmp_path, group):
    # a real SIGINT (as Ctrl-C) to a chart on a local Dask cluster once a chunk is done, to
    # the command alone or, as a terminal sends it, to its whole process group (the workers
    # too): status 130 within seconds and one line, the cluster closed (no worker left), the
    # finished part kept
    def default_sigint():
        signal.signal(signal.SIGINT, signal.SIG_DFL)

    p = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "sleigh_mj.cli",
            "chart",
            "--kind",
            "lyapunov",
            "--x",
            "mu:0.8:0.85:8",
            "--y",
            "nu1:0.3:0.4:24",
            "--preset",
            "fig8",
            "--transient",
            "10",
            "--periods",
            "2000",
            "--scheduler",
            "local:2",
            "--out",
            "c.npz",
            "--json",
        ],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=default_sigint,
        start_new_session=group,
    )
    parts = tmp_path / "c.npz.parts"
    try:
        t = time.time()
        while time.time() - t < 180 and p.poll() is None:
            if parts.is_dir() and any(f.startswith("chunk") for f in os.listdir(parts)):
                break
            time.sleep(0.05)
        assert p.poll() is None, p.communicate()
        workers = _descendants(p.pid)
        assert workers  # the cluster's nannies and workers, which ignore SIGINT (the client
        for w in workers:  # ends the run; a worker's KeyboardInterrupt was a traceback)
            with open(f"/proc/{w}/status") as f:
                ign = int(next(ln for ln in f if ln.startswith("SigIgn:")).split()[1], 16)
            assert ign & (1 << (signal.SIGINT - 1)), w
        t = time.time()
        (os.killpg if group else os.kill)(p.pid, signal.SIGINT)
        out, err = p.communicate(timeout=60)
        assert time.time() - t < 15
    finally:
        p.kill()
    assert p.returncode == 130 and "interrupted" in err and len(err.strip().splitlines()) == 1
    left = sorted(os.listdir(parts))
    assert "manifest.json" in left and any(f.startswith("chunk") for f in left), left
    assert not (tmp_path / "c.npz").exists()
    alive = _still_alive(workers)
    assert not alive, alive


def _still_alive(pids, wait: float = 10.0) -> list[int]:
    """Those of ``pids`` still running (not zombies) after up to ``wait`` seconds."""
    t = time.time()
    while time.time() - t < wait and [k for k in pids if os.path.exists(f"/proc/{k}")]:
        time.sleep(0.1)
    return [
        k
        for k in pids
        if os.path.exists(f"/proc/{k}")
        and open(f"/proc/{k}/stat").read().split(")")[-1].split()[0] != "Z"
    ]


def _descendants(pid: int) -> list[int]:
    """Every process below ``pid`` (from /proc)."""
    kids = {}
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                ppid = int(open(f"/proc/{d}/stat").read().split(")")[-1].split()[1])
            except (OSError, ValueError, IndexError):
                continue
            kids.setdefault(ppid, []).append(int(d))
    out, todo = [], [pid]
    while todo:
        for c in kids.get(todo.pop(), []):
            out.append(c)
            todo.append(c)
    return out


@pytest.mark.parametrize("value", ["inf", "nan", "1e9", "0", "-1", "soon"])
def test_a_bad_connect_timeout_is_refused_naming_the_variable(value, tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("SLEIGH_MJ_CONNECT_TIMEOUT", value)
    out = tmp_path / "c.npz"
    argv = ["chart", "--kind", "lyapunov", "--x", "mu:0.8:0.9:2", "--y", "nu1:0.3:0.4:2"]
    rc = main([*argv, "--scheduler", "127.0.0.1:9", "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 2 and len(err.strip().splitlines()) == 1, err
    assert "SLEIGH_MJ_CONNECT_TIMEOUT must be a number of seconds with 0 < T <= 600" in err
    assert not list(tmp_path.iterdir())


def test_a_listener_that_never_speaks_dask_is_given_up_on(tmp_path, capsys, monkeypatch):
    # an HTTP server accepts the connection and waits for a request: Dask's own timeout
    # did not hold (the run hung until killed); the connect is given a hard deadline
    import http.server

    srv = http.server.ThreadingHTTPServer(("127.0.0.1", 0), http.server.BaseHTTPRequestHandler)
    srv.daemon_threads = True  # (a handler waits on Dask's bytes for a request line)
    port = srv.server_address[1]
    threading.Thread(target=srv.serve_forever, daemon=True).start()
    from sleigh_mj import executor as ex

    monkeypatch.setattr(ex, "_CONNECT_GRACE", 0.5)
    monkeypatch.setenv("SLEIGH_MJ_CONNECT_TIMEOUT", "1")
    out = tmp_path / "c.npz"
    argv = ["chart", "--kind", "lyapunov", "--x", "mu:0.8:0.9:2", "--y", "nu1:0.3:0.4:2"]
    t = time.perf_counter()
    try:
        rc = main([*argv, "--scheduler", f"127.0.0.1:{port}", "--out", str(out)])
    finally:
        srv.shutdown()
        srv.server_close()
    took = time.perf_counter() - t
    err = capsys.readouterr().err
    assert rc == 2 and len(err.strip().splitlines()) == 1 and took < 8, (err, took)
    assert f"tcp://127.0.0.1:{port}: no Dask scheduler answered within 1 s" in err
    assert not list(tmp_path.iterdir())


def _signal_run(tmp_path, argv, sig, after):
    """``sleigh-mj ARGV`` in a subprocess, ``sig`` sent after ``after`` seconds: its status,
    stderr, and the processes it had started that are still alive 10 s later."""

    def default_sigint():
        signal.signal(signal.SIGINT, signal.SIG_DFL)

    p = subprocess.Popen(
        [sys.executable, "-m", "sleigh_mj.cli", *argv],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=default_sigint,
    )
    try:
        time.sleep(after)
        kids = _descendants(p.pid)
        p.send_signal(sig)
        _, err = p.communicate(timeout=90)
    finally:
        p.kill()
    return p.returncode, err, _still_alive(kids)


@pytest.mark.validation
@pytest.mark.parametrize("sig, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_to_a_run_on_a_process_pool_is_one_line(tmp_path, sig, status):
    # scrutinize on 2 workers: the pool's manager thread used to print an 11-line
    # InvalidStateError traceback after the one line
    argv = ["scrutinize", "--claim", "fig11b-ky", "--samples", "4", "--workers", "2"]
    code, err, alive = _signal_run(tmp_path, [*argv, "--out", "s.json"], sig, 10)
    assert code == status and len(err.strip().splitlines()) == 1, err
    assert "Traceback" not in err and not alive, (err, alive)


@pytest.mark.validation
@pytest.mark.parametrize("sig, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_while_a_local_cluster_starts_is_not_lost(tmp_path, sig, status):
    # SIGINT while a LocalCluster started was ignored (the run finished and exited 0), and
    # SIGTERM broke Dask's start (an AssertionError traceback): each now ends the run with
    # its status and one line, the cluster closed
    pytest.importorskip("distributed")
    argv = ["robust", "--preset", "knife8", "--samples", "64", "--scheduler", "local:2"]
    code, err, alive = _signal_run(tmp_path, argv, sig, 4)  # (the cluster starts in 3-6 s)
    assert code == status and len(err.strip().splitlines()) == 1, err
    assert "Traceback" not in err and not alive, (err, alive)


def test_chunks_cancelled_under_the_run_are_a_lost_cluster_in_one_line(
    tmp_path, capsys, monkeypatch
):
    # a Dask scheduler killed mid-run cancels the running chunks: the CancelledError was a
    # 51-line traceback (no row of the exit table); it is WorkersLost, exit 1, one line
    import concurrent.futures as cf

    from sleigh_mj import charts
    from sleigh_mj import executor as ex
    from sleigh_mj.errors import WorkersLost

    class Lost(cf.Executor):
        scheduler = "tcp://127.0.0.1:8786"

        def submit(self, fn, /, *a, **k):
            f = cf.Future()
            f.cancel()  # as the client does when its scheduler goes away
            f.set_running_or_notify_cancel()
            return f

    with pytest.raises(WorkersLost, match="lost its scheduler or workers"):
        ex.run_chunks(Lost(), lambda t: t, {0: 1, 1: 2}, lambda i, r: None)

    def lost(*a, **k):
        raise WorkersLost("the executor (tcp://127.0.0.1:8786) lost its scheduler")

    monkeypatch.setattr(charts, "chart", lost)
    out = tmp_path / "c.npz"
    rc = main(CHART + ["--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 1 and len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    assert "error: the executor (tcp://127.0.0.1:8786) lost its scheduler" in err
    assert "finished work is kept, rerun to resume" in err
