"""Result files: atomic ``.npz`` writing with provenance, and progress bars.

Every file stores the parameters (``params_json``) and the command line
(``command``) beside its arrays.  Files are written to a temporary name in the
same folder and renamed into place, so an interrupted run never leaves a
half-written result.
"""

from __future__ import annotations

import json
import os
import shlex
import sys
import tempfile

import numpy as np

__all__ = ["save_npz", "load_npz", "save_png", "command_line", "progress"]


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
    fd, tmp = tempfile.mkstemp(prefix=".tmp-", suffix=".npz", dir=folder)
    try:
        with os.fdopen(fd, "wb") as fh:
            np.savez(fh, **{k: np.asarray(v) for k, v in arrays.items()}, **extra)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def save_png(fig, path, *, description: str = "", **savefig_kw) -> str:
    """Write a matplotlib figure as a PNG atomically (creating its folder) and close it.

    ``description`` (e.g. the command line) goes into the PNG's metadata.
    """
    import matplotlib.pyplot as plt

    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    tmp = os.path.join(folder, f".tmp-{os.getpid()}-{os.path.basename(path)}")
    try:
        fig.savefig(tmp, format="png", metadata={"Software": "sleigh-mj",
                                                 "Description": description}, **savefig_kw)
        os.replace(tmp, path)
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
