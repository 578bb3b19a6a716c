"""One execution interface for every sweep: a local process pool or a Dask cluster.

Every sweep (charts, orbit-diagram exponents, the segments of ``validate
--statistics``, the figures that call them) cuts its work into fixed chunks and
submits them to the :class:`concurrent.futures.Executor` that :func:`executor`
returns:

* by default a local process pool of ``workers`` processes (all cores; one
  worker runs the chunks in the calling process);
* ``scheduler="ADDRESS"`` (or the environment variable ``SLEIGH_MJ_SCHEDULER``):
  a running Dask distributed scheduler, ``tcp://HOST:PORT`` or ``HOST:PORT``,
  through ``dask.distributed.Client(ADDRESS).get_executor()``;
* ``scheduler="local:N"``: a Dask ``LocalCluster`` of ``N`` worker processes with
  one thread each, started here and closed at the end.

The chunks are what they are whatever runs them, so the numbers do not depend on
the executor or the number of workers.  Dask runs a chunk again when the worker
that had it dies, so a killed worker loses nothing.  Dask is the optional extra
``cluster`` (``pip install -e '.[cluster]'`` in a clone); without it, or when the scheduler does not
answer within :data:`CONNECT_TIMEOUT` seconds, :func:`executor` raises
:class:`SchedulerError` (an :class:`~sleigh_mj.errors.ArgumentError` naming ``scheduler``,
or the variable it came from: exit status 2 on the command line).
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import logging
import multiprocessing as mp
import os
import re
import signal
import threading

from ..errors import ArgumentError, WorkersLost
from . import io as _io

__all__ = [
    "executor",
    "session",
    "run_chunks",
    "SchedulerError",
    "SweepExecutor",
    "parse_scheduler",
    "check_scheduler",
    "check_workers",
    "record_run",
    "ENV",
    "TIMEOUT_ENV",
    "CONNECT_TIMEOUT",
    "LOCAL_POOL",
    "MAX_WORKERS",
]

#: Environment variable naming the default scheduler.
ENV = "SLEIGH_MJ_SCHEDULER"
#: Seconds to wait for a scheduler (and its first worker) before giving up (the
#: environment variable ``SLEIGH_MJ_CONNECT_TIMEOUT`` overrides it).
CONNECT_TIMEOUT = 10.0
TIMEOUT_ENV = "SLEIGH_MJ_CONNECT_TIMEOUT"
#: The longest connect timeout the variable may set (seconds).
MAX_CONNECT_TIMEOUT = 600.0
#: Seconds past the timeout after which a connection that has not answered is given up
#: (the Client's own timeout does not hold against every listener).
_CONNECT_GRACE = 5.0
#: The ``scheduler`` recorded for the local process pool.
LOCAL_POOL = "local-pool"
#: Most local worker processes (``workers``, and the ``N`` of ``local:N``).
MAX_WORKERS = 256

_ADDRESS = re.compile(
    r"^(?:(tcp|tls|ws|wss|ucx)://)?(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.-]+):(\d{1,5})$"
)
_INSTALL = (
    "install the cluster extra: pip install -e '.[cluster]' in a clone of sleigh-mj "
    "(or pip install 'dask[distributed]')"
)


class SchedulerError(ArgumentError):
    """A bad, unreachable or unavailable ``scheduler`` (one line, exit status 2).

    An :class:`ArgumentError` naming ``scheduler``, or :data:`ENV` (or
    :data:`TIMEOUT_ENV`) where the value came from the environment: a variable keeps its
    own name on the command line too.

    Parameters
    ----------
    arg : str
        ``"scheduler"``, :data:`ENV` or :data:`TIMEOUT_ENV`.
    template : str
        The message, as :class:`ArgumentError`'s.
    """


def check_workers(workers) -> int | None:
    """``workers`` as an int (None stays None: all cores).

    Parameters
    ----------
    workers : int or None
        An integral float (``2.0``) is taken too; a bool is not.

    Returns
    -------
    int or None

    Raises
    ------
    ArgumentError
        Unless it is an integer in ``1..MAX_WORKERS``.
    """
    if workers is None:
        return None
    ok = (
        isinstance(workers, int)
        and not isinstance(workers, bool)
        or (isinstance(workers, float) and workers.is_integer())
    )
    if not ok or not 1 <= workers <= MAX_WORKERS:
        raise ArgumentError(
            "workers", f"{{arg}} must be an integer in 1..{MAX_WORKERS}, got {workers!r}"
        )
    return int(workers)


def _name(source: str, value) -> str:
    """How an error names a scheduler (``{arg}`` being ``source``): ``scheduler VALUE`` or
    ``SLEIGH_MJ_SCHEDULER=VALUE``."""
    return f"{{arg}}={value}" if source == ENV else f"{{arg}} {value}"


def parse_scheduler(text: str, *, source: str = "scheduler") -> tuple[str, int | str]:
    """Check a ``scheduler`` value.

    Parameters
    ----------
    text : str
        ``local:N`` (``N`` in ``1..MAX_WORKERS``), ``tcp://HOST:PORT`` or ``HOST:PORT``.
    source : str
        What the messages name: the argument ``scheduler``, or :data:`ENV` for a value
        read from the environment.

    Returns
    -------
    tuple
        ``("local", N)`` or ``("address", "tcp://HOST:PORT")``.

    Raises
    ------
    SchedulerError
        For a malformed value, naming the forms allowed.
    """
    t = str(text).strip()
    if any(c.isspace() for c in t):  # ("local: 2" read as local:2 before)
        raise SchedulerError(
            source,
            f"{{arg}} must be local:N, tcp://HOST:PORT or HOST:PORT with no space in it, "
            f"got {text!r}",
        )
    form = (
        f"{{arg}} must be local:N with N in 1..{MAX_WORKERS}, tcp://HOST:PORT or "
        f"HOST:PORT (port 1..65535), got {text!r}"
    )
    if t.startswith("local:"):
        if not t[6:].isdigit():  # (no sign, no space: int() would take "+2", " 2")
            raise SchedulerError(source, form)
        n = int(t[6:])
        if not 1 <= n <= MAX_WORKERS:
            raise SchedulerError(source, form)
        return "local", n
    m = _ADDRESS.match(t)
    if not m or not 1 <= int(m.group(3)) <= 65535:
        raise SchedulerError(source, form)
    return "address", t if m.group(1) else f"tcp://{t}"


class _Inline(cf.Executor):
    """Runs each submitted call at once in the calling process (one worker)."""

    def submit(self, fn, /, *args, **kwargs):
        f = cf.Future()
        try:
            f.set_result(fn(*args, **kwargs))
        except Exception as e:  # handed to the caller through the future (not Ctrl-C)
            f.set_exception(e)
        return f


class SweepExecutor(cf.Executor):
    """The executor of a sweep, with its provenance.

    Parameters
    ----------
    inner : concurrent.futures.Executor
        The executor the chunks are submitted to.
    scheduler : str
        As the attribute.
    workers : int
        As the attribute.
    threads : int
        As the attribute.
    closers : sequence of callable
        Called, last first and each error ignored, once ``inner`` is shut down (a Dask
        client's and cluster's ``close``).
    owner : bool
        False: :meth:`shutdown` leaves ``inner`` and the closers alone (:meth:`view`).
    address : str, optional
        As the attribute.

    Attributes
    ----------
    scheduler : str
        :data:`LOCAL_POOL`, ``local:N`` or the scheduler's address.
    workers : int
        Worker processes (for Dask: those connected when the sweep started).
    threads : int
        Threads per worker (for Dask: the largest).
    address : str or None
        The Dask scheduler's address (also for ``local:N``); None for the local pool.
    """

    def __init__(
        self,
        inner,
        *,
        scheduler: str,
        workers: int,
        threads: int = 1,
        closers=(),
        owner: bool = True,
        address: str | None = None,
    ):
        self._inner = inner
        self.scheduler, self.workers, self.threads = scheduler, int(workers), int(threads)
        self.address = address
        self._closers = list(closers)
        self._owner = owner

    @property
    def is_dask(self) -> bool:
        return self.scheduler != LOCAL_POOL

    def provenance(self) -> dict:
        """``scheduler``, ``workers``, ``threads_per_worker`` (JSON-ready)."""
        return {
            "scheduler": self.scheduler,
            "workers": self.workers,
            "threads_per_worker": self.threads,
        }

    def submit(self, fn, /, *args, **kwargs):
        return self._inner.submit(fn, *args, **kwargs)

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False):
        if not self._owner:
            return
        try:
            self._inner.shutdown(wait=wait, cancel_futures=cancel_futures)
        except TypeError:  # executors without cancel_futures
            self._inner.shutdown(wait=wait)
        for c in reversed(self._closers):
            with contextlib.suppress(Exception):
                c()
        self._closers = []

    def __exit__(self, exc_type, exc, tb):
        if exc_type is None:
            self.shutdown(wait=True)
        else:  # interrupted or failed: drop queued chunks, stop the local workers at once
            if self.is_dask and self._owner:
                # the client's streams close under chunks still running: Dask and tornado
                # log each as a traceback, which is not the one line the user is owed
                _quiet_dask_logs()
            procs = (
                list((getattr(self._inner, "_processes", None) or {}).values())
                if self._owner
                else []
            )
            manager = getattr(self._inner, "_executor_manager_thread", None)
            with _quiet_pool_manager(manager):
                self.shutdown(wait=False, cancel_futures=True)
                for pr in procs:
                    with contextlib.suppress(Exception):
                        pr.terminate()
                for pr in procs:  # no orphan left behind
                    with contextlib.suppress(Exception):
                        pr.join(timeout=5)
        return False

    def view(self) -> SweepExecutor:
        """The same executor, not closed by the ``with`` of a sweep (see :func:`session`)."""
        return SweepExecutor(
            self._inner,
            scheduler=self.scheduler,
            workers=self.workers,
            threads=self.threads,
            owner=False,
            address=self.address,
        )


@contextlib.contextmanager
def _quiet_pool_manager(manager: threading.Thread | None):
    """While a local pool is stopped under a signal: its manager thread, finding its
    workers gone, sets an error on futures already cancelled, which Python 3.11 raises
    there as ``InvalidStateError`` and prints as an 11-line traceback in the middle of
    the command's one line.  That one error of that thread is not printed; the thread is
    waited for (up to 5 s) before the hook is put back."""
    old = threading.excepthook

    def hook(args):
        if not (args.thread is manager and issubclass(args.exc_type, cf.InvalidStateError)):
            old(args)

    threading.excepthook = hook
    try:
        yield
    finally:
        if manager is not None:
            manager.join(timeout=5)
        if manager is None or not manager.is_alive():
            threading.excepthook = old


_CURRENT: list[SweepExecutor] = []
_lock = threading.Lock()


def check_scheduler(scheduler: str | None = None) -> tuple[str, str] | None:
    """The scheduler a sweep will use, checked before any work: ``(value, source)``.

    ``scheduler`` if given (``source`` ``"scheduler"``), else ``SLEIGH_MJ_SCHEDULER``
    (``source`` :data:`ENV`), else None (the local pool).

    Parameters
    ----------
    scheduler : str, optional
        As :func:`executor`.

    Returns
    -------
    tuple of str, or None
        ``(value, source)``; None where neither is set (an empty variable counts as
        unset).

    Raises
    ------
    SchedulerError
        Naming whichever was malformed (:func:`parse_scheduler`).
    """
    source = "scheduler"
    if scheduler is None:
        scheduler, source = os.environ.get(ENV) or None, ENV
    if scheduler is None:
        return None
    parse_scheduler(scheduler, source=source)
    return scheduler, source


def _distributed(source="scheduler"):
    try:
        import distributed
        from dask import config  # noqa: F401
    except ImportError:
        raise SchedulerError(source, f"{{arg}} needs Dask distributed: {_INSTALL}") from None
    return distributed


#: Silence Dask's and tornado's loggers while a Dask executor runs (the command line sets
#: it: a lost scheduler's reconnect attempts are logged as tracebacks, and the command owes
#: its user one line; a library caller keeps Dask's logs).
QUIET_DASK_LOGS = False


def _quiet_dask_logs() -> None:
    """Dask's, tornado's and asyncio's loggers off (Dask's config gives its child loggers
    levels of their own, so each is set)."""
    names = [n for n in logging.root.manager.loggerDict if n.split(".")[0] in _NOISY]
    for log in [*_NOISY, *names]:
        logging.getLogger(log).setLevel(logging.CRITICAL + 1)


_NOISY = ("distributed", "tornado", "asyncio")


def _dask_executor(kind, value, timeout, source="scheduler"):
    distributed = _distributed(source)
    if QUIET_DASK_LOGS:
        _quiet_dask_logs()

    closers = []
    try:
        if kind == "local":
            # a signal while the cluster starts is recorded, not raised inside Dask's start
            # (an AssertionError traceback), nor ignored (it was lost, and the run went on
            # to exit 0); it is raised once the cluster is up, which then closes cleanly.
            # The workers then ignore SIGINT (_io.worker_init): a terminal's Ctrl-C
            # reaches the whole process group, and the client, not each worker, ends the
            # run (a worker's KeyboardInterrupt was a traceback on the user's terminal)
            main = threading.current_thread() is threading.main_thread()
            prev = (
                {s: signal.signal(s, _io.record_signal) for s in (signal.SIGINT, signal.SIGTERM)}
                if main
                else {}
            )
            try:
                cluster = distributed.LocalCluster(
                    n_workers=value,
                    threads_per_worker=1,
                    processes=True,
                    dashboard_address=":0",
                    silence_logs=logging.CRITICAL,
                )
            except Exception as e:  # e.g. workers that cannot re-import a stdin __main__
                _io.raise_if_signalled()  # (a start that a signal broke: the signal's status)
                raise SchedulerError(
                    source,
                    f"{_name(source, f'local:{value}')}: the "
                    f"LocalCluster did not start ({type(e).__name__}: "
                    f"{e})",
                ) from None
            finally:
                for s, h in prev.items():
                    signal.signal(s, h)
            closers.append(cluster.close)
            client = distributed.Client(cluster, timeout=timeout, set_as_default=False)
            closers.append(client.close)
            with contextlib.suppress(Exception):  # (best effort: each worker's own thread)
                client.run(_io.worker_init)
            _io.raise_if_signalled()
            closers.pop()
            name = f"local:{value}"
        else:
            client = _connect(distributed, value, timeout, source)
            name = value
        closers.append(client.close)
        try:
            client.wait_for_workers(1, timeout=timeout)
        except (OSError, TimeoutError):
            raise SchedulerError(
                source,
                f"{_name(source, name)}: the scheduler has no worker "
                f"after {timeout:g} s; start one with `dask worker ADDRESS "
                "--nworkers N --nthreads 1`",
            ) from None
        info = client.scheduler_info()["workers"]
        threads = max((w.get("nthreads", 1) for w in info.values()), default=1)
        return SweepExecutor(
            client.get_executor(pure=False),
            scheduler=name,
            workers=len(info),
            threads=threads,
            closers=closers,
            address=client.scheduler.address,
        )
    except BaseException:
        for c in reversed(closers):
            with contextlib.suppress(Exception):
                c()
        raise


def _timeout(timeout):
    if timeout is not None:
        return float(timeout)
    text = os.environ.get(TIMEOUT_ENV)
    if not text:
        return CONNECT_TIMEOUT
    try:
        t = float(text)
    except ValueError:
        t = -1.0
    if not 0 < t <= MAX_CONNECT_TIMEOUT:  # (inf and nan too)
        raise SchedulerError(
            TIMEOUT_ENV,
            f"{{arg}} must be a number of seconds with 0 < T <= {MAX_CONNECT_TIMEOUT:g}, "
            f"got {text!r}",
        )
    return t


def _connect(distributed, address, timeout, source="scheduler"):
    """A Client of the scheduler at ``address``, or one SchedulerError line."""
    import gc
    import sys

    # the Client's own timeout does not hold against a listener that accepts and never
    # speaks Dask (an HTTP server): it is given a thread and a hard deadline
    box: dict = {}

    def make():
        try:
            c = distributed.Client(address, timeout=timeout, set_as_default=False)
        except Exception as e:  # refused, timed out, or not a Dask scheduler at all
            box["error"] = e
            return
        with lock:
            if box.get("late"):  # given up on: closed, not left connected
                with contextlib.suppress(Exception):
                    c.close()
            else:
                box["client"] = c

    lock = threading.Lock()
    th = threading.Thread(target=make, name="sleigh-mj-connect", daemon=True)
    th.start()
    th.join(timeout + _CONNECT_GRACE)
    with lock:
        if "client" in box:
            return box["client"]
        box["late"] = True
    why = type(box["error"]).__name__ if "error" in box else "no answer in Dask's protocol"
    # the half-made client's finaliser would print its own failure; keep to one line
    hook, sys.unraisablehook = sys.unraisablehook, lambda *a: None
    try:
        gc.collect()
    finally:
        sys.unraisablehook = hook
    raise SchedulerError(
        source,
        f"{_name(source, address)}: no Dask scheduler answered "
        f"within {timeout:g} s ({why}); start one with `dask scheduler` or "
        "check the address",
    )


def executor(
    *, workers: int | None = None, scheduler: str | None = None, timeout: float | None = None
) -> SweepExecutor:
    """The executor a sweep submits its chunks to.

    Parameters
    ----------
    workers : int, optional
        Local processes, ``1..MAX_WORKERS`` (default: all cores); ignored with a
        scheduler.
    scheduler : str, optional
        ``local:N``, ``tcp://HOST:PORT`` or ``HOST:PORT``; default: the variable
        ``SLEIGH_MJ_SCHEDULER``, else the local pool (or the executor of an open
        :func:`session`).
    timeout : float, optional
        Seconds to wait for the scheduler and its first worker (default
        ``SLEIGH_MJ_CONNECT_TIMEOUT``, else :data:`CONNECT_TIMEOUT`).

    Returns
    -------
    SweepExecutor
        Use it in a ``with`` block (it closes the pool, client and cluster).

    Raises
    ------
    SchedulerError
        Malformed value (``local:0``, ``local:257``; naming ``SLEIGH_MJ_SCHEDULER`` when
        the value came from there), Dask not installed, no scheduler or no worker
        within ``timeout``.
    ArgumentError
        ``workers`` not an integer in ``1..MAX_WORKERS``.
    """
    workers = check_workers(workers)
    if scheduler is None and _CURRENT:
        return _CURRENT[-1].view()
    chosen = check_scheduler(scheduler)
    if chosen is not None:
        kind, value = parse_scheduler(*chosen[:1], source=chosen[1])
        return _dask_executor(kind, value, _timeout(timeout), chosen[1])
    n = min(MAX_WORKERS, workers or os.cpu_count() or 1)
    if n == 1:
        return SweepExecutor(_Inline(), scheduler=LOCAL_POOL, workers=1)
    ctx = mp.get_context("fork") if "fork" in mp.get_all_start_methods() else None
    return SweepExecutor(
        cf.ProcessPoolExecutor(n, mp_context=ctx, initializer=_io.worker_init),
        scheduler=LOCAL_POOL,
        workers=n,
    )


@contextlib.contextmanager
def session(
    *, workers: int | None = None, scheduler: str | None = None, timeout: float | None = None
):
    """Open one executor for several sweeps (e.g. the figures): sweeps started inside
    without a scheduler of their own use it, so a ``LocalCluster`` starts once.

    Parameters
    ----------
    workers, scheduler, timeout
        As :func:`executor`.

    Yields
    ------
    SweepExecutor
        The session's executor, shut down on leaving.
    """
    ex = executor(workers=workers, scheduler=scheduler, timeout=timeout)
    with _lock:
        _CURRENT.append(ex)
    try:
        yield ex
    finally:
        with _lock:
            _CURRENT.remove(ex)
        ex.shutdown()


def run_chunks(ex: cf.Executor, fn, tasks: dict, done, *, bar=None) -> None:
    """Submit ``fn(task)`` for every ``tasks[i]`` and call ``done(i, result)`` as each ends.

    Results are handed over in the order they finish (each chunk is written on its
    own, so the order does not matter); the first failure cancels the rest and is
    raised.

    Parameters
    ----------
    ex : concurrent.futures.Executor
        Where the chunks run; with one worker (an inline executor) they run here, in the
        order of ``tasks``.
    fn : callable
        ``fn(task)``, picklable for a pool or a cluster.
    tasks : dict
        ``{i: task}``.
    done : callable
        ``done(i, result)``, called in this process.
    bar : tqdm, optional
        A progress bar, advanced by one for each chunk done.

    Raises
    ------
    WorkersLost
        Where a chunk was cancelled without being asked (the cluster's scheduler or
        workers went away).
    """
    if not tasks:
        return
    if isinstance(getattr(ex, "_inner", ex), _Inline):  # one worker: one chunk at a time
        for i, t in tasks.items():
            done(i, fn(t))
            if bar is not None:
                bar.update()
            _io.raise_if_signalled()
        return
    futs = {ex.submit(fn, t): i for i, t in tasks.items()}
    try:
        for f in cf.as_completed(futs):
            try:
                r = f.result()
            except cf.CancelledError:  # not asked for here: the cluster went away
                raise WorkersLost(
                    f"the executor ({getattr(ex, 'scheduler', 'a pool')}) lost its scheduler "
                    "or workers in the middle of the run: its running chunks were cancelled"
                ) from None
            done(futs[f], r)
            if bar is not None:
                bar.update()
            _io.raise_if_signalled()  # an interrupt a finaliser swallowed stops it here
    except BaseException:
        for f in futs:
            f.cancel()
        raise


def record_run(
    parts: str, ex: SweepExecutor, *, todo: int, total: int, command: str | None = None
) -> list:
    """Append this run's executor to ``parts/runs.json`` (atomically) and return all runs
    (:func:`.store.record_run`, which the sweep store's parts folders use).

    Each run: ``scheduler``, ``workers``, ``threads_per_worker``, ``chunks_todo``,
    ``chunks``, ``started`` (UTC, ISO 8601), ``command``, ``mujoco_version``.

    Parameters
    ----------
    parts : str
        The parts folder.
    ex : SweepExecutor
        The run's executor (its :meth:`~SweepExecutor.provenance`).
    todo : int
        Chunks this run computes.
    total : int
        Chunks of the sweep.
    command : str, optional
        The command line (default: empty).

    Returns
    -------
    list of dict
        Every run recorded, this one last.
    """
    from . import store

    return store.record_run(parts, ex, todo=todo, total=total, command=command)
