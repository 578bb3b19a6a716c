"""numba's on-disk caches of the package, keyed on every compiled source together.

numba keys a cached function on its own file only (the file's modification time and
size): ``stepper.advance`` calls the generated ``rhs``, and after ``_generated.py``
changes (a ``git pull``, ``python -m sleigh_mj.reduced.kernels.codegen``) its cached machine
code would still run the old ``rhs`` (numba issue 1833).  Here the package's cached
functions get a cache locator whose source stamp is their own file's stamp *and*
:func:`sources_hash`, the SHA-256 of every file that holds a cached function
(:data:`SOURCES`): a change to any of them makes every cached function's index stale,
and numba compiles it again on its first call (and rewrites the cache).

:func:`install` puts the locators in front of numba's own (once, before any of the
package's cached functions is decorated: ``kernels/__init__`` imports this module
first).  They answer only for the package's files and otherwise defer to numba's
locators; where ``NUMBA_CACHE_LOCATOR_CLASSES`` names the locators, numba uses those
and this module does nothing.  Where the caches live is numba's choice as before
(``__pycache__`` beside the file, ``NUMBA_CACHE_DIR``, or the user's cache folder).
"""

from __future__ import annotations

import hashlib
import os

from numba.core import caching as _nc

__all__ = ["SOURCES", "install", "sources_hash"]

_PKG = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

#: The files (relative to the package) whose cached functions call one another: every
#: module of ``kernels`` and ``averaging`` (which calls the generated tables).
SOURCES: tuple[str, ...] = (
    *sorted(
        os.path.join("kernels", f)
        for f in os.listdir(os.path.join(_PKG, "kernels"))
        if f.endswith(".py")
    ),
    "averaging.py",
)

_HASH: list[str] = []


def sources_hash() -> str:
    """16 hex digits of the SHA-256 of :data:`SOURCES` (names and contents), read once."""
    if not _HASH:
        h = hashlib.sha256()
        for rel in SOURCES:
            h.update(rel.encode() + b"\0")
            with open(os.path.join(_PKG, rel), "rb") as f:
                h.update(f.read() + b"\0")
        _HASH.append(h.hexdigest()[:16])
    return _HASH[0]


def _ours(py_file: str) -> bool:
    try:
        return os.path.commonpath([os.path.abspath(py_file), _PKG]) == _PKG
    except ValueError:  # (another drive)
        return False


def _keyed(base: type) -> type:
    class Keyed(base):
        @classmethod
        def from_function(cls, py_func, py_file):
            return super().from_function(py_func, py_file) if _ours(py_file) else None

        def get_source_stamp(self):
            return (super().get_source_stamp(), sources_hash())

    Keyed.__name__ = Keyed.__qualname__ = "SourcesKeyed" + base.__name__
    return Keyed


_LOCATORS: tuple[type, ...] = tuple(
    _keyed(b)
    for b in (_nc.UserProvidedCacheLocator, _nc.InTreeCacheLocator, _nc.UserWideCacheLocator)
)


def install() -> None:
    """Put the keyed locators first in numba's list (idempotent)."""
    classes: list = _nc.CacheImpl._locator_classes
    if classes[: len(_LOCATORS)] != list(_LOCATORS):
        classes[:] = [*_LOCATORS, *(c for c in classes if c not in _LOCATORS)]


install()
