"""The sweep store: resumable, locked, digest-checked parts of every sweep that writes a file.

Charts and basin charts (:func:`.charts.chart`), orbit diagrams (:func:`.charts.orbit_diagram`),
the convergence study of a physical knife (:func:`.knives.realize`) and the attractor
statistics (:func:`.statistics.validate_statistics`) keep their finished chunks in one kind
of folder, ``OUT.parts/`` beside their output ``OUT``, through :class:`SweepStore`:

* ``lock``: the id of the process that works on it.  A second run on the same ``OUT``
  while that process is alive is refused with one line naming it (an
  :class:`~sleigh_mj.errors.ArgumentError` naming ``out``: exit status 2); a lock whose
  process has ended is taken over.
* ``manifest.json``: the *signature* of the sweep (everything that changes its numbers:
  the command, the parameters, the grid or sweep, the knife and its settings, the drive,
  the periods, the steps, the cases or preset, and the code: :func:`code_version`, a hash
  of the package's sources and models, and MuJoCo's version where MuJoCo runs) and its
  ``digest`` (16 hex digits of its SHA-256).  A rerun whose digest differs is refused
  with one line saying to remove the folder or choose another ``OUT``, before any work:
  studies are never mixed.  A manifest that cannot be read is refused the same way,
  saying what is lost.
* the parts (``chunk000000.npz`` for a chart, ``000.json`` for a study, ...), each
  written atomically with the digest inside (``store_digest``).  A part that cannot be
  read, fails the sweep's own check (wrong keys or sizes) or carries another digest
  (a *foreign* part: another study's, or one made before parts had digests) is removed
  and recomputed, with one note on stderr naming its file.
* ``runs.json``: the provenance of every run that computed parts (scheduler, workers,
  threads, chunks to do and in all, start time, command line); the finished result keeps
  the list.

Once the result is written the folder is removed.  :func:`check_out` checks an output
path and its parts folder before any work (with :func:`._io.check_writable`, as every
other output).  Every file goes through the package's one atomic writer
(:func:`._io.write_atomic`): a temporary name unique to the process, removed on every
failure.

Charts keep the digests they had before the store (their signature had no code version):
a manifest written then, with no ``code`` entry, is accepted when its digest is the old
formula's, and so are its parts without a digest, so an unfinished chart resumes.
"""

from __future__ import annotations

import contextlib
import datetime
import hashlib
import json
import os
import shutil
import zipfile

import numpy as np

from ..errors import ArgumentError, WriteError
from . import io as _io

__all__ = [
    "SweepStore",
    "NoStore",
    "check_out",
    "refuse_other_command",
    "code_version",
    "digest_of",
    "take_lock",
    "release_lock",
    "record_run",
    "DIGEST_KEY",
]

#: The key of the digest inside each part.
DIGEST_KEY = "store_digest"

_CODE: list[str] = []


def code_version() -> str:
    """16 hex digits of the SHA-256 of the code and the models every sweep's numbers can
    depend on: each ``.py`` file of the package (the kernels, the knives, the statistics,
    ...) and each file of ``models/`` (the MJCF files and their parts), names and contents
    in sorted order, read once a process.  Any change to them (a ``git pull``, an edited
    knife or model) so makes an unfinished sweep's parts foreign: a resume is refused
    rather than mix old and new numbers.

    Returns
    -------
    str
        The 16 hex digits.
    """
    if not _CODE:
        pkg = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
        h = hashlib.sha256()
        for top, keep in ((pkg, (".py",)), (os.path.join(os.path.dirname(pkg), "models"), None)):
            files = []
            for folder, dirs, names in os.walk(top):
                dirs[:] = sorted(d for d in dirs if d != "__pycache__")
                files += [
                    os.path.join(folder, n) for n in names if keep is None or n.endswith(keep)
                ]
            for path in sorted(files):
                h.update(os.path.relpath(path, os.path.dirname(pkg)).encode() + b"\0")
                with open(path, "rb") as f:
                    h.update(f.read() + b"\0")
        _CODE.append(h.hexdigest()[:16])
    return _CODE[0]


def digest_of(signature: dict) -> str:
    """16 hex digits of the SHA-256 of ``signature`` as sorted JSON.

    Parameters
    ----------
    signature : dict
        JSON-ready.

    Returns
    -------
    str
    """
    return hashlib.sha256(json.dumps(signature, sort_keys=True).encode()).hexdigest()[:16]


def check_out(
    out, *, name: str = "out", suffix: str | None = None, nbytes: float = 0, what: str = "chart"
) -> str:
    """Check, before any work, an output path of a sweep and its parts folder.

    :func:`._io.check_writable` (not empty, not a folder, the ``suffix``, a writable
    folder with room), and ``OUT.parts`` not a file.

    Parameters
    ----------
    out : str or PathLike
        The sweep's output file.
    name : str
        The argument that gave ``out``, named in a refusal.
    suffix : str, optional
        The required ending (``".npz"``).
    nbytes : float
        Estimated size of the output (:func:`._io.check_writable`).
    what : str
        What the refusal calls the sweep.

    Returns
    -------
    str
        ``out``.

    Raises
    ------
    ArgumentError
        One line naming ``name`` (the argument that gave ``out``).
    """
    _io.check_writable(out, name, suffix=suffix, nbytes=nbytes)
    parts = os.fspath(out) + ".parts"
    if os.path.lexists(parts) and not os.path.isdir(parts):
        raise ArgumentError(
            name,
            f"{{arg}} {os.fspath(out)!r}: {parts!r} is a file, not a "
            f"folder (the {what} keeps its finished parts there); remove it "
            "or choose another {arg}",
        )
    return os.fspath(out)


def refuse_other_command(out, command: str, *, what: str, name: str = "out") -> None:
    """Refuse, before any work, an ``out`` whose unfinished parts belong to another kind of
    study (their manifest's ``command`` is not ``command``): the cheap first half of
    :class:`SweepStore`'s manifest check, for sweeps whose full signature is known only
    after some work (a probe of the step).  Nothing to check for ``out`` None.

    Parameters
    ----------
    out : str or PathLike or None
        The sweep's output file.
    command : str
        The study's ``command`` in its signature.
    what : str
        What the refusal calls the sweep.
    name : str
        The argument that gave ``out``.

    Raises
    ------
    ArgumentError
        One line naming ``name``, the folder and the study it holds.
    """
    if out is None:
        return
    path = os.path.join(os.fspath(out) + ".parts", "manifest.json")
    try:
        with open(path) as f:
            old = json.load(f)
    except (OSError, ValueError):  # none, or damaged: SweepStore says so in its own words
        return
    if isinstance(old, dict) and old.get("command", command) != command:
        raise ArgumentError(
            name,
            f"{{arg}} {os.fspath(out)!r} has an unfinished {what} made with other "
            f"arguments (a {old['command']!r} study, in {os.fspath(out)}.parts); remove "
            "that folder or choose another {arg}",
        )


# --- the lock ------------------------------------------------------------------------


def take_lock(parts: str, out, name: str = "out") -> str:
    """Take the lock file of a parts folder (creating the folder), holding this process's id.

    A lock whose process has ended (or one that cannot be read) is taken over.

    Parameters
    ----------
    parts : str
        The parts folder; the lock is ``parts/lock``.
    out : str or PathLike
        The sweep's output file, quoted in a refusal.
    name : str
        The argument that gave ``out``.

    Returns
    -------
    str
        The lock's path.

    Raises
    ------
    ArgumentError
        If another live process holds it: one line naming ``name`` (the argument that
        gave ``out``) and that process.
    WriteError
        The lock cannot be written (a full disk, a read-only folder), naming it.
    """
    path = os.path.join(parts, "lock")
    try:
        return _take_lock(parts, out, name, path)
    except OSError as e:  # (a full disk, a read-only folder): name the lock
        if not isinstance(e, WriteError):
            raise WriteError(e.errno, e.strerror or str(e), e.filename or path) from None
        raise


def _take_lock(parts, out, name, path):
    for _ in range(3):
        os.makedirs(parts, exist_ok=True)
        try:
            fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileNotFoundError:  # the other run just finished and removed the folder
            continue
        except FileExistsError:
            try:
                with open(path) as f:
                    pid = int(f.read().strip() or 0)
            except (OSError, ValueError):
                pid = 0
            if pid > 0 and pid != os.getpid() and _alive(pid):
                raise ArgumentError(
                    name,
                    f"{{arg}} {os.fspath(out)!r} is in use by process "
                    f"{pid} (lock {path}); wait for it to finish, or remove "
                    "the lock if that process is gone",
                ) from None
            try:  # a stale lock (its process has ended): take it over
                os.unlink(path)
            except FileNotFoundError:
                pass
            continue
        try:
            with os.fdopen(fd, "w") as f:
                f.write(f"{os.getpid()}\n")
        except BaseException:  # (a full disk): no lock without our id in it
            release_lock(path, force=True)
            raise
        return path
    raise ArgumentError(
        name,
        f"{{arg}} {os.fspath(out)!r}: could not take the lock {path}; "
        "another run is starting on it, retry",
    )


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's process
        return True
    return True


def release_lock(path: str, *, force: bool = False) -> None:
    """Remove the lock at ``path`` if this process holds it (or ``force``).

    Parameters
    ----------
    path : str
        The lock file (:func:`take_lock`'s).
    force : bool
        Remove it whoever holds it.

    Notes
    -----
    A lock that is gone or cannot be read or removed is left as it is, silently.
    """
    try:
        if not force:
            with open(path) as f:
                if f.read().strip() != str(os.getpid()):
                    return
        os.unlink(path)
    except OSError:
        pass


# --- the store -----------------------------------------------------------------------


class NoStore(contextlib.nullcontext):
    """A sweep without an output file: :class:`SweepStore`'s calls, keeping nothing (no
    part is ever found, saved, or recorded).

    Parameters
    ----------
    enter_result : object, optional
        What its ``with`` gives (:class:`contextlib.nullcontext`'s; default None).
    """

    runs: list = []

    def load(self, i, check=None):
        return None

    def done(self, n, check=None) -> dict:
        return {}

    def save(self, i, result):
        return None

    def record_run(self, ex, **kw) -> list:
        return []

    def finish(self) -> None:
        return None


class SweepStore:
    """The parts folder of one sweep: lock, manifest and digest, parts, ``runs.json``.

    Parameters
    ----------
    out : str or PathLike
        The sweep's output file; the parts live in ``out + ".parts"``.
    signature : dict
        JSON-ready description of everything that changes the sweep's numbers; the
        store adds ``code`` (:func:`code_version`).
    what : str
        What the messages call the sweep (``"chart"``, ``"realize study"``).
    part : str
        File name of part ``i``, a format string (``"chunk{:06d}.npz"``); ``.npz`` parts
        are dicts of arrays, ``.json`` parts dicts of JSON values.
    name : str
        The argument that gave ``out``, named in messages (``"out"``).
    legacy_digest : str, optional
        The digest a manifest written before the store had (no ``code`` entry), accepted
        with its parts that have no digest.

    Notes
    -----
    Use it as a context manager (:meth:`open` on entry, :meth:`close` on exit); call
    :meth:`finish` once the result is written.
    """

    def __init__(
        self,
        out,
        signature: dict,
        *,
        what: str = "chart",
        part: str = "chunk{:06d}.npz",
        name: str = "out",
        legacy_digest: str | None = None,
    ):
        self.out = os.fspath(out)
        self.parts = self.out + ".parts"
        self.what, self.name, self._part = what, name, part
        self.signature = {**signature, "code": code_version()}
        self.digest = digest_of(self.signature)
        self._legacy_digest = legacy_digest
        self._accept: set[str | None] = {self.digest}
        self._lock: str | None = None

    # -- opening and closing

    def __enter__(self) -> SweepStore:
        self.open()
        return self

    def __exit__(self, exc_type, exc, tb):
        self.close()
        return False

    def open(self) -> SweepStore:
        """Take the lock, then read the manifest (refusing another sweep's) or write it.

        Raises
        ------
        ArgumentError
            The folder is in use, its manifest is damaged or made by another sweep (one
            line naming ``name``, nothing changed).
        """
        created = not os.path.isdir(self.parts)
        try:
            self._lock = take_lock(self.parts, self.out, self.name)
            self._manifest()
        except BaseException:
            self.close()
            if created:  # a folder made for nothing (a full disk): not left behind, if empty
                try:
                    os.rmdir(self.parts)
                except OSError:
                    pass
            raise
        return self

    def close(self) -> None:
        """Release the lock (the parts stay)."""
        if self._lock is not None:
            release_lock(self._lock)
            self._lock = None

    def finish(self) -> None:
        """Remove the parts folder (the result is written), lock included."""
        shutil.rmtree(self.parts, ignore_errors=True)
        self._lock = None

    def _manifest(self) -> None:
        path = os.path.join(self.parts, "manifest.json")
        if not os.path.lexists(path):
            _io.write_json(path, {"digest": self.digest, **self.signature})
            return
        try:
            with open(path) as f:
                old = json.load(f)
            if not isinstance(old, dict):
                raise ValueError("not a JSON object")
        except (OSError, ValueError) as e:  # JSONDecodeError and UnicodeDecodeError too
            reason = " ".join(str(e).split()) or type(e).__name__
            raise ArgumentError(
                self.name,
                f"{{arg}} {self.out!r}: the {self.what}'s manifest "
                f"{path} is damaged ({reason}); remove the folder "
                f"{self.parts} (its finished parts are lost) and run "
                "again",
            ) from None
        if old.get("digest") == self.digest:
            return
        if (
            self._legacy_digest is not None
            and "code" not in old
            and old.get("digest") == self._legacy_digest
        ):
            self._accept.add(None)  # its parts, written before parts had a digest
            return
        why = (
            "made by other code (sleigh_mj's sources or models have changed since)"
            if old.get("code") not in (None, self.signature["code"])
            and {k: v for k, v in old.items() if k not in ("digest", "code")}
            == {k: v for k, v in self.signature.items() if k != "code"}
            else "made with other arguments"
        )
        raise ArgumentError(
            self.name,
            f"{{arg}} {self.out!r} has an unfinished {self.what} "
            f"{why} (in {self.parts}); remove that folder "
            "or choose another {arg}",
        )

    # -- parts

    def path(self, i: int) -> str:
        """The file of part ``i``."""
        return os.path.join(self.parts, self._part.format(i))

    def load(self, i: int, check=None):
        """Part ``i``, or None when it is missing, damaged or foreign (then removed, with a
        note naming it, to be recomputed).

        ``check(i, part)`` is the sweep's own test of a part read; it raises
        ``ValueError`` or ``KeyError`` with the reason when the part is damaged.
        """
        path = self.path(i)
        if not os.path.lexists(path):
            return None
        try:
            part = self._read(path)
            digest = part.pop(DIGEST_KEY, None)
            if digest not in self._accept:
                _io.note(
                    f"{self.what} part {path} belongs to another {self.what} (digest "
                    f"{digest or 'none'}, this one's {self.digest}); recomputing it"
                )
                _remove(path)
                return None
            if check is not None:
                check(i, part)
        except (OSError, ValueError, EOFError, KeyError, TypeError, zipfile.BadZipFile) as e:
            reason = " ".join(str(e).split()) or type(e).__name__
            _io.note(f"{self.what} part {path} was damaged ({reason}); recomputing it")
            _remove(path)
            return None
        return part

    def done(self, n: int, check=None) -> dict:
        """Every part ``0 <= i < n`` that :meth:`load` accepts, by index."""
        got = {}
        for i in range(n):
            part = self.load(i, check)
            if part is not None:
                got[i] = part
        return got

    def save(self, i: int, result: dict) -> str:
        """Write part ``i`` atomically, with the digest inside."""
        path = self.path(i)
        if path.endswith(".npz"):
            arrays = {**result, DIGEST_KEY: np.array(self.digest)}
            return _io.write_atomic(path, lambda fh: np.savez(fh, **arrays))
        return _io.write_json(path, {**result, DIGEST_KEY: self.digest}, default=float)

    @staticmethod
    def _read(path):
        if path.endswith(".npz"):
            with np.load(path, allow_pickle=False) as f:
                part = {k: f[k] for k in f.files}
            if DIGEST_KEY in part:
                part[DIGEST_KEY] = str(part[DIGEST_KEY])
            return part
        with open(path, "rb") as f:
            part = json.loads(f.read().decode("utf-8"))
        if not isinstance(part, dict):
            raise ValueError("not a JSON object")
        return part

    # -- provenance

    @property
    def runs(self) -> list:
        """The runs recorded in ``runs.json`` (a damaged file: a note, and none)."""
        path = os.path.join(self.parts, "runs.json")
        if not os.path.lexists(path):
            return []
        try:
            with open(path, "rb") as f:
                runs = json.loads(f.read().decode("utf-8"))
            if not isinstance(runs, list):
                raise ValueError("not a JSON list")
            return runs
        except (OSError, ValueError) as e:
            reason = " ".join(str(e).split()) or type(e).__name__
            _io.note(f"{self.what}'s run record {path} was damaged ({reason}); starting it again")
            return []

    def record_run(self, ex, *, todo: int, total: int, command: str | None = None) -> list:
        """Append this run's executor to ``runs.json`` (atomically) and return all runs.

        Each run: ``ex.provenance()`` (``scheduler``, ``workers``, ``threads_per_worker``),
        ``chunks_todo``, ``chunks``, ``started`` (UTC, ISO 8601), ``command``.
        """
        return record_run(self.parts, ex, todo=todo, total=total, command=command, runs=self.runs)


def record_run(
    parts: str, ex, *, todo: int, total: int, command: str | None = None, runs: list | None = None
) -> list:
    """Append ``ex``'s provenance to ``parts/runs.json`` (atomically); returns all runs.

    Parameters
    ----------
    parts : str
        The parts folder.
    ex : SweepExecutor
        The run's executor (:meth:`.executor.SweepExecutor.provenance`).
    todo : int
        Chunks this run computes.
    total : int
        Chunks of the sweep.
    command : str, optional
        The command line (default: empty).
    runs : list of dict, optional
        The runs recorded so far (default: those of ``parts/runs.json``, none where it is
        absent).

    Returns
    -------
    list of dict
        ``runs`` and this run: ``ex``'s provenance, ``chunks_todo``, ``chunks``,
        ``started`` (UTC, ISO 8601), ``command``, ``mujoco_version``.
    """
    path = os.path.join(parts, "runs.json")
    if runs is None:
        runs = []
        if os.path.exists(path):
            with open(path) as f:
                runs = json.load(f)
    runs = list(runs) + [
        {
            **ex.provenance(),
            "chunks_todo": int(todo),
            "chunks": int(total),
            "started": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
            "command": command or "",
            "mujoco_version": _io.mujoco_version(),
        }
    ]
    _io.write_json(path, runs, indent=1)
    return runs


def _remove(path: str) -> None:
    """Remove a part (a folder in its place too)."""
    if os.path.isdir(path) and not os.path.islink(path):
        shutil.rmtree(path, ignore_errors=True)
    else:
        try:
            os.unlink(path)
        except FileNotFoundError:
            pass
