"""The ``sleigh-mj`` command line, thin over the public API (:mod:`.app`)."""

from .app import UsageError, build_parser, console, main

__all__ = ["main", "console", "build_parser", "UsageError"]
