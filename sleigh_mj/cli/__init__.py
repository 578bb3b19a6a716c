"""The ``sleigh-mj`` command line, thin over the public API.

:mod:`.commands` holds the table of sub-commands (each one's arguments, its runner and
whether it runs MuJoCo); :mod:`.args` the argument types and the flag groups several
commands share; :mod:`.app` the parser built from the table, the run (:func:`main`) and the
translation of the library's errors into flags and exit statuses.
"""

from .app import build_parser, console, main
from .args import UsageError

__all__ = ["main", "console", "build_parser", "UsageError"]
