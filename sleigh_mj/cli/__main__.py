"""``python -m sleigh_mj.cli``: the console script."""

from .app import console

console()
