"""Result files: the one atomic writer, ``.npz``/PNG with provenance, output checks, progress.

:func:`write_atomic` is the only way the package writes a file it keeps (results,
PNGs, reports, the parts, manifests and ``runs.json`` of :mod:`.store`): the
content goes to a temporary file made by :func:`tempfile.mkstemp` in the target's
folder (``.tmp-PID-XXXXXXXX``, unique to the process and the call), which gets the
mode the umask gives a new file and is renamed into place; on every failure
(a full disk, the target a folder, Ctrl-C, SIGTERM as :class:`Terminated`) the
temporary file is removed and an :class:`~sleigh_mj.errors.WriteError` (an ``OSError``)
names the target.  So an interrupted
or failed run never leaves a half-written result or a temporary file.
:func:`write_json` and :func:`write_text` are its JSON and text forms.

Every ``.npz`` stores the parameters (``params_json``) and the command line
(``command``) beside its arrays.  :func:`check_writable` checks an output path
before any work: not empty, not a folder, its folder creatable and writable, with
room for the result.
"""

from __future__ import annotations

import contextlib
import errno
import functools
import json
import os
import shlex
import signal
import sys
import tempfile

import numpy as np

from ..errors import ArgumentError, WriteError

__all__ = [
    "save_npz",
    "load_npz",
    "save_png",
    "command_line",
    "progress",
    "check_writable",
    "free_bytes",
    "MIN_FREE",
    "Terminated",
    "worker_init",
    "note",
    "write_atomic",
    "write_json",
    "write_text",
]

#: Free space an output's folder must have, at least, before a run starts (bytes).
MIN_FREE = 256 * 1024


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised like an interrupt so that every temporary file is removed."""


#: The signal the command line received (``SIGINT``, ``SIGTERM``), if any: an interrupt
#: raised where Python ignores exceptions (a finaliser, a weakref callback) is otherwise
#: lost, and the run would go on and exit 0.
SIGNALLED: list[int] = []


def record_signal(signum, frame) -> None:
    """A signal handler that only records the signal in :data:`SIGNALLED` (raised later by
    :func:`raise_if_signalled`: while a LocalCluster starts, or once a command has ended)."""
    SIGNALLED.append(signum)


def raise_if_signalled() -> None:
    """Raise the interrupt of a signal received earlier whose exception was lost (once:
    the record is cleared)."""
    if SIGNALLED:
        import signal

        first = SIGNALLED[0]
        SIGNALLED.clear()
        raise Terminated() if first == signal.SIGTERM else KeyboardInterrupt()


def worker_init() -> None:
    """Initializer of worker processes: SIGTERM kills them (the parent, which handles it,
    terminates the pool) and SIGINT is left to the parent (no traceback from each worker)."""
    import signal

    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def note(text: str) -> None:
    """One line on stderr about something done on the user's behalf (e.g. a part recomputed).

    Parameters
    ----------
    text : str
        Printed after ``sleigh-mj: note:``.
    """
    print(f"sleigh-mj: note: {text}", file=sys.stderr)


def free_bytes(folder: str) -> int:
    """Bytes available to this user in the filesystem of ``folder``.

    Parameters
    ----------
    folder : str
        An existing path (:func:`os.statvfs`).

    Returns
    -------
    int
        ``f_bavail * f_frsize``.
    """
    st = os.statvfs(folder)
    return st.f_bavail * st.f_frsize


def check_writable(
    path, name: str, *, suffix: str | None = None, nbytes: float = 0, directory: bool = False
) -> str:
    """Check, before any work, that ``path`` can be written.

    Parameters
    ----------
    path : str or PathLike
        The output file (or, with ``directory``, the output folder).
    name : str
        The argument that gave it, named in the message (``"out"``, ``"png"``,
        ``"out_dir"``).
    suffix : str, optional
        The required ending (``".npz"``).
    nbytes : float
        Estimated size of the output; the folder must have this much free, and at
        least :data:`MIN_FREE`.
    directory : bool
        ``path`` is a folder to create or write into.

    Returns
    -------
    str
        ``path``.

    Raises
    ------
    ArgumentError
        One line naming ``name`` and the reason: empty, a folder (or a file where a
        folder is wanted), a file in the way of its folder, a folder that cannot be
        written (permissions, read-only filesystem), or too little free space.
    """
    p = os.fspath(path)
    if p == "":
        raise ArgumentError(name, "{arg} must not be empty")
    if suffix and not p.endswith(suffix):
        raise ArgumentError(name, f"{{arg}} must name a {suffix} file, got {p!r}")
    ap = os.path.abspath(p)
    _check_links(ap, p, name, directory)
    if directory:
        if os.path.exists(ap) and not os.path.isdir(ap):
            raise ArgumentError(name, f"{{arg}} {p!r} is a file, not a folder")
        d = ap
    else:
        if os.path.isdir(ap):
            raise ArgumentError(name, f"{{arg}} {p!r} is a folder; name a file")
        d = os.path.dirname(ap)
    while not os.path.exists(d):  # the first folder that exists: it must hold the rest
        d = os.path.dirname(d)
    if not os.path.isdir(d):
        raise ArgumentError(name, f"{{arg}} {p!r}: {d!r} is a file, not a folder")
    try:
        fd, probe = tempfile.mkstemp(prefix=".tmp-probe-", dir=d)
        os.close(fd)
        os.unlink(probe)
    except OSError as e:
        raise ArgumentError(name, f"{{arg}} {p!r}: cannot write in {d!r} ({e.strerror})") from None
    free = free_bytes(d)
    need = max(float(nbytes), MIN_FREE)
    if free < need:
        from .limits import size_text

        raise ArgumentError(
            name,
            f"{{arg}} {p!r}: only {size_text(free)} free in {d!r}, "
            f"the output needs about {size_text(need)}",
        )
    return p


def _check_links(ap: str, p: str, name: str, directory: bool) -> None:
    """Refuse a path through a symbolic link that leads nowhere (:func:`check_writable`)."""
    # a symbolic link that leads nowhere (a loop, or a target that is gone) on the way, or
    # a looping one or a folder's dangling one here: writing through it fails with a
    # misleading "File exists" (a file's dangling link is replaced by the file)
    up = ap
    while up != os.path.dirname(up):
        if os.path.islink(up) and not os.path.exists(up) and (up != ap or directory or _loops(up)):
            where = "" if up == ap else f": {up!r} on its way"
            raise ArgumentError(
                name,
                f"{{arg}} {p!r}{where} is a symbolic link that leads nowhere (a loop, or "
                "its target is gone); name another path",
            )
        up = os.path.dirname(up)


def _loops(path: str) -> bool:
    try:
        os.stat(path)
    except OSError as e:
        return e.errno == errno.ELOOP
    return False


@functools.lru_cache(maxsize=1)
def mujoco_version() -> str:
    """The installed MuJoCo's version (``"4.2.0"``), read from the package's metadata
    without importing it; ``"not installed"`` where it is absent.  Every result file names
    it (``mujoco_version``), as every JSON line the command line prints does."""
    from importlib import metadata

    try:
        return metadata.version("mujoco")
    except metadata.PackageNotFoundError:
        return "not installed"


def command_line(argv=None) -> str:
    """The command line that made this process's output, shell-quoted.

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments, the program's name first (default :data:`sys.argv`); the name is
        written ``sleigh-mj``.

    Returns
    -------
    str
    """
    argv = sys.argv if argv is None else argv
    return " ".join(shlex.quote(a) for a in ["sleigh-mj"] + list(argv[1:]))


@contextlib.contextmanager
def _signals_held():
    """Hold SIGINT and SIGTERM (delivered on leaving) where the platform can."""
    held = {signal.SIGINT, signal.SIGTERM}
    try:
        old = signal.pthread_sigmask(signal.SIG_BLOCK, held)
    except (AttributeError, ValueError, OSError):  # no pthread_sigmask here
        yield
        return
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def write_atomic(path, write) -> str:
    """Write a file atomically: ``write(fh)`` fills a temporary file, renamed to ``path``.

    Parameters
    ----------
    path : str or PathLike
        The file to write; its folder is created if missing.
    write : callable
        Called with the temporary file open for binary writing.

    Returns
    -------
    str
        ``path``.

    Raises
    ------
    WriteError
        When writing or renaming fails (disk full, ``path`` a folder, no permission),
        naming ``path`` (an ``OSError`` with the cause's ``errno`` and ``strerror``); the
        temporary file is removed first, as it is on every other
        exception (``KeyboardInterrupt`` and :class:`Terminated` included).
    """
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    tmp = None
    try:
        os.makedirs(folder, exist_ok=True)
        # SIGINT and SIGTERM held while the temporary is created and named here: one that
        # landed between mkstemp's return and the assignment would leave it behind
        with _signals_held():
            fd, tmp = tempfile.mkstemp(
                prefix=f".tmp-{os.getpid()}-", suffix=os.path.splitext(path)[1], dir=folder
            )
        with os.fdopen(fd, "wb") as fh:
            write(fh)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
        tmp = None
    except BaseException as e:
        if tmp is not None:
            try:
                os.unlink(tmp)
            except OSError:
                pass
        if isinstance(e, OSError) and not (isinstance(e, WriteError) and e.filename == path):
            # the target named, not the temporary
            raise WriteError(e.errno, e.strerror or str(e), path) from None
        raise
    return path


def write_text(path, text: str) -> str:
    """Write ``text`` (UTF-8) to ``path`` with :func:`write_atomic`.

    Parameters
    ----------
    path : str or PathLike
    text : str

    Returns
    -------
    str
        ``path``.
    """
    data = text.encode("utf-8")
    return write_atomic(path, lambda fh: fh.write(data))


def plain(o):
    """``json.dumps``' ``default`` for NumPy values: arrays as lists, scalars as floats."""
    return o.tolist() if hasattr(o, "tolist") else float(o)


def write_json(path, obj, **dump_kw) -> str:
    """Write ``obj`` as JSON to ``path`` with :func:`write_atomic` (``dump_kw`` to
    :func:`json.dumps`); the text is made before the file is opened.

    Parameters
    ----------
    path : str or PathLike
    obj : object
        JSON-serialisable (with ``dump_kw``'s ``default``, if any).
    **dump_kw
        Keywords of :func:`json.dumps`.

    Returns
    -------
    str
        ``path``.
    """
    return write_text(path, json.dumps(obj, **dump_kw))


def save_npz(path, arrays: dict, *, params=None, command: str | None = None, meta=None) -> str:
    """Write ``arrays`` to ``path`` atomically (:func:`write_atomic`), with provenance.

    Parameters
    ----------
    path : str or PathLike
    arrays : dict of str to array_like
    params : SleighParams or dict, optional
        Stored as JSON in ``params_json``.
    command : str, optional
        Stored in ``command``; defaults to this process's command line.
    meta : dict, optional
        Extra JSON-serialisable information, stored in ``meta_json``.

    Returns
    -------
    str
        The path written.
    """
    if params is not None and hasattr(params, "as_dict"):
        params = params.as_dict()
    extra = {
        "params_json": np.array(json.dumps(params or {})),
        "command": np.array(command if command is not None else command_line()),
        "mujoco_version": np.array(mujoco_version()),
        "meta_json": np.array(json.dumps(meta or {})),
    }
    data = {k: np.asarray(v) for k, v in arrays.items()}
    data.update(extra)

    def write(fh):
        np.savez(fh, **data)

    return write_atomic(path, write)


def save_png(fig, path, *, description: str = "", **savefig_kw) -> str:
    """Write a matplotlib figure as a PNG atomically (creating its folder) and close it.

    ``description`` (e.g. the command line) goes into the PNG's metadata.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        Closed afterwards, whether the write succeeds or not.
    path : str or PathLike
    description : str
        The metadata's ``Description`` (its ``Software`` is ``sleigh-mj``).
    **savefig_kw
        Further keywords of :meth:`matplotlib.figure.Figure.savefig`.

    Returns
    -------
    str
        ``path``.
    """
    import matplotlib.pyplot as plt

    try:
        return write_atomic(
            path,
            lambda fh: fig.savefig(
                fh,
                format="png",
                metadata={"Software": "sleigh-mj", "Description": description},
                **savefig_kw,
            ),
        )
    finally:
        plt.close(fig)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def load_npz(path) -> dict:
    """Read a result file: arrays plus decoded ``params``, ``command`` and ``meta``.

    Parameters
    ----------
    path : str or PathLike
        A ``.npz`` written by :func:`save_npz` (read without pickles).

    Returns
    -------
    dict
        Every array by name, but ``params`` (a dict, from ``params_json``), ``meta`` (a
        dict, from ``meta_json``), ``command`` (str) and ``mujoco_version`` (str, where
        stored); ``{}`` and ``""`` for those missing.
    """
    with np.load(path, allow_pickle=False) as f:
        out = {k: f[k] for k in f.files}
    out["params"] = json.loads(str(out.pop("params_json", "{}")))
    out["meta"] = json.loads(str(out.pop("meta_json", "{}")))
    out["command"] = str(out.get("command", ""))
    if "mujoco_version" in out:
        out["mujoco_version"] = str(out["mujoco_version"])
    return out


def progress(total: int, *, desc: str = "", quiet: bool = False):
    """A progress bar on stderr, silent when ``quiet`` or stderr is not a terminal.

    Parameters
    ----------
    total : int
        Steps of the bar.
    desc : str
        Its label.
    quiet : bool
        No bar.

    Returns
    -------
    tqdm.tqdm
        The bar (a context manager; disabled where silent), not left on screen when done.
    """
    from tqdm import tqdm

    disable = quiet or not sys.stderr.isatty()
    return tqdm(total=total, desc=desc, disable=disable, leave=False, file=sys.stderr)
