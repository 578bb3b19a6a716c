"""Result files: atomic ``.npz`` writing with provenance, output checks, progress bars.

Every file stores the parameters (``params_json``) and the command line
(``command``) beside its arrays.  Files are written to a temporary name, unique
to the process and the call, in the same folder and renamed into place, so an
interrupted or failed run (disk full) never leaves a half-written result.
:func:`check_writable` checks an output path before any work: not empty, not a
folder, its folder creatable and writable, with room for the result.
"""

from __future__ import annotations

import json
import os
import shlex
import sys
import tempfile

import numpy as np

__all__ = ["save_npz", "load_npz", "save_png", "command_line", "progress", "check_writable",
           "free_bytes", "MIN_FREE", "Terminated", "worker_init", "note"]

#: Free space an output's folder must have, at least, before a run starts (bytes).
MIN_FREE = 256 * 1024


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised like an interrupt so that every temporary file is removed."""


def worker_init() -> None:
    """Initializer of worker processes: SIGTERM kills them (the parent, which handles it,
    terminates the pool) and SIGINT is left to the parent (no traceback from each worker)."""
    import signal

    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def note(text: str) -> None:
    """One line on stderr about something done on the user's behalf (e.g. a part recomputed)."""
    print(f"sleigh-mj: note: {text}", file=sys.stderr)


def free_bytes(folder: str) -> int:
    """Bytes available to this user in the filesystem of ``folder``."""
    st = os.statvfs(folder)
    return st.f_bavail * st.f_frsize


def check_writable(path, flag: str, *, suffix: str | None = None, nbytes: float = 0,
                   directory: bool = False) -> str:
    """Check, before any work, that ``path`` can be written.

    Parameters
    ----------
    path : str or PathLike
        The output file (or, with ``directory``, the output folder).
    flag : str
        The flag that gave it, named in the message (``"--out"``).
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
    ValueError
        One line naming ``flag`` and the reason: empty, a folder (or a file where a
        folder is wanted), a file in the way of its folder, a folder that cannot be
        written (permissions, read-only filesystem), or too little free space.
    """
    p = os.fspath(path)
    if p == "":
        raise ValueError(f"{flag} must not be empty")
    if suffix and not p.endswith(suffix):
        raise ValueError(f"{flag} must name a {suffix} file, got {p!r}")
    ap = os.path.abspath(p)
    if directory:
        if os.path.exists(ap) and not os.path.isdir(ap):
            raise ValueError(f"{flag} {p!r} is a file, not a folder")
        d = ap
    else:
        if os.path.isdir(ap):
            raise ValueError(f"{flag} {p!r} is a folder; name a file")
        d = os.path.dirname(ap)
    while not os.path.exists(d):  # the first folder that exists: it must hold the rest
        d = os.path.dirname(d)
    if not os.path.isdir(d):
        raise ValueError(f"{flag} {p!r}: {d!r} is a file, not a folder")
    try:
        fd, probe = tempfile.mkstemp(prefix=".tmp-probe-", dir=d)
        os.close(fd)
        os.unlink(probe)
    except OSError as e:
        raise ValueError(f"{flag} {p!r}: cannot write in {d!r} ({e.strerror})") from None
    free = free_bytes(d)
    need = max(float(nbytes), MIN_FREE)
    if free < need:
        from .limits import size_text

        raise ValueError(f"{flag} {p!r}: only {size_text(free)} free in {d!r}, the output "
                         f"needs about {size_text(need)}")
    return p


def command_line(argv=None) -> str:
    """The command line that made this process's output, shell-quoted."""
    argv = sys.argv if argv is None else argv
    return " ".join(shlex.quote(a) for a in ["sleigh-mj"] + list(argv[1:]))


def save_npz(path, arrays: dict, *, params=None, command: str | None = None, meta=None) -> str:
    """Write ``arrays`` to ``path`` atomically, with provenance.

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
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    if params is not None and hasattr(params, "as_dict"):
        params = params.as_dict()
    extra = {
        "params_json": np.array(json.dumps(params or {})),
        "command": np.array(command if command is not None else command_line()),
        "meta_json": np.array(json.dumps(meta or {})),
    }
    fd, tmp = tempfile.mkstemp(prefix=f".tmp-{os.getpid()}-", suffix=".npz", dir=folder)
    try:
        with os.fdopen(fd, "wb") as fh:
            np.savez(fh, **{k: np.asarray(v) for k, v in arrays.items()}, **extra)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException as e:
        if os.path.exists(tmp):
            os.unlink(tmp)
        if isinstance(e, OSError) and e.filename is None:  # name the file in the message
            raise OSError(e.errno, e.strerror, path) from None
        raise
    return path


def save_png(fig, path, *, description: str = "", **savefig_kw) -> str:
    """Write a matplotlib figure as a PNG atomically (creating its folder) and close it.

    ``description`` (e.g. the command line) goes into the PNG's metadata.
    """
    import matplotlib.pyplot as plt

    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".tmp-{os.getpid()}-", suffix=".png", dir=folder)
    os.close(fd)
    try:
        fig.savefig(tmp, format="png", metadata={"Software": "sleigh-mj",
                                                 "Description": description}, **savefig_kw)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except OSError as e:
        if e.filename is None:
            raise OSError(e.errno, e.strerror, path) from None
        raise
    finally:
        plt.close(fig)
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def load_npz(path) -> dict:
    """Read a result file: arrays plus decoded ``params``, ``command`` and ``meta``."""
    with np.load(path, allow_pickle=False) as f:
        out = {k: f[k] for k in f.files}
    out["params"] = json.loads(str(out.pop("params_json", "{}")))
    out["meta"] = json.loads(str(out.pop("meta_json", "{}")))
    out["command"] = str(out.get("command", ""))
    return out


def progress(total: int, *, desc: str = "", quiet: bool = False):
    """A progress bar on stderr, silent when ``quiet`` or stderr is not a terminal."""
    from tqdm import tqdm

    disable = quiet or not sys.stderr.isatty()
    return tqdm(total=total, desc=desc, disable=disable, leave=False, file=sys.stderr)
