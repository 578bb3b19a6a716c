"""The command line's argument types and shared flag groups: the parser class (one-line
errors, negative numbers as values, each option recording the flag that set it), the
converters that name their flag in a refusal, and the flags several commands share (the
parameters, the start, the periods, the executor, a neighbourhood)."""

from __future__ import annotations

import argparse
import math
import re

from ..params import (
    PARAM_NAMES,
    PARAM_RANGES,
    SleighParams,
    preset,
)
from ..runtime.executor import MAX_WORKERS

__all__ = [
    "UsageError",
    "Parser",
    "add_param_flags",
    "params_from",
    "periods_flag",
    "state_flags",
    "executor_flags",
    "neighbourhood_flags",
    "nonempty",
    "number",
    "int_range",
    "finite",
    "positive",
    "open_unit",
]


class UsageError(Exception):
    """Bad command-line input: exit status 2, one line."""


# A value that starts with "-" and reads as a number (-1, -1e5, -.5, -inf, -nan) is a value.
_NEGATIVE = re.compile(
    r"^-(\d+\.?\d*([eE][-+]?\d+)?|\.\d+([eE][-+]?\d+)?|inf(inity)?|nan)$", re.IGNORECASE
)


class HelpFormatter(argparse.HelpFormatter):
    """Help that shows the default of every flag that has one (unless its text already
    says it)."""

    def _get_help_string(self, action):
        text = action.help or ""
        if (
            action.option_strings
            and not action.required
            and "default" not in text
            and action.default not in (None, False, argparse.SUPPRESS)
        ):
            text += " (default: %(default)s)"
        return text


class Recorded:
    """Mixin of an option's action: the flag that set it is recorded in the namespace's
    ``given_flags`` (``{dest: its longest option string}``), so what was given on the line is
    known from the one parse (a default never calls the action)."""

    def __call__(self, parser, namespace, values, option_string=None):
        super().__call__(parser, namespace, values, option_string)
        if option_string is not None:
            given = getattr(namespace, "given_flags", None)
            if given is None:
                given = {}
                namespace.given_flags = given
            given[self.dest] = max(self.option_strings, key=len)


_RECORDED: dict = {}


def record_flag(action: argparse.Action) -> argparse.Action:
    """``action``, made to record its flag when given (its class with :class:`Recorded`)."""
    if action.option_strings and action.dest != "help":
        cls = type(action)
        if cls not in _RECORDED:
            _RECORDED[cls] = type(f"Recorded{cls.__name__}", (Recorded, cls), {})
        action.__class__ = _RECORDED[cls]
    return action


class Parser(argparse.ArgumentParser):
    """argparse's parser, its errors one line (:class:`UsageError`), negative numbers taken
    as values, and every option recording the flag that set it (``given_flags``).

    Parameters
    ----------
    *a
        Positional arguments of :class:`argparse.ArgumentParser`.
    **kw
        Its keywords; ``formatter_class`` defaults to a formatter that adds each flag's
        default to its help.
    """

    def __init__(self, *a, **kw):
        kw.setdefault("formatter_class", HelpFormatter)
        super().__init__(*a, **kw)
        self._negative_number_matcher = _NEGATIVE

    def add_argument(self, *args, **kwargs):
        """argparse's, the option's action recording its flag (:class:`Recorded`)."""
        return record_flag(super().add_argument(*args, **kwargs))

    def add_argument_group(self, *args, **kwargs):
        """argparse's, its options recording their flags too."""
        group = super().add_argument_group(*args, **kwargs)
        add = group.add_argument
        group.add_argument = lambda *a, **kw: record_flag(add(*a, **kw))
        return group

    def error(self, message):  # one line, status 2, no usage dump
        raise UsageError(f"{self.prog}: {message}")


def nonempty(name):
    """A string flag that must not be empty.

    Parameters
    ----------
    name : str
        The flag, without ``--``, named in the refusal.

    Returns
    -------
    callable
        ``conv(text)``: ``text`` itself where it is not empty or blank; otherwise an
        :class:`argparse.ArgumentTypeError`.
    """

    def conv(text):
        if text.strip() == "":
            raise argparse.ArgumentTypeError(f"--{name} must not be empty")
        return text

    return conv


def number(name):
    """A float, refused in one line naming ``--name``.

    Parameters
    ----------
    name : str
        The flag, without ``--``, named in the refusal.

    Returns
    -------
    callable
        ``conv(text)``: ``float(text)`` (``inf`` and ``nan`` included); otherwise an
        :class:`argparse.ArgumentTypeError`.
    """

    def conv(text):
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"--{name} must be a number, got {text!r}") from None
        return v

    return conv


def int_range(name, lo, hi=None):
    """An integer ``lo <= n <= hi``, refused in one line naming ``--name``.

    Parameters
    ----------
    name : str
        The flag, without ``--``, named in the refusal.
    lo : int
        The least value.
    hi : int, optional
        The largest value (None: no bound).

    Returns
    -------
    callable
        ``conv(text)``: the integer (``1e6`` is one too); otherwise an
        :class:`argparse.ArgumentTypeError`.
    """

    def conv(text):
        try:
            v = int(text)
        except ValueError:
            try:  # "1e6" is an integer too
                f = float(text)
                v = int(f) if math.isfinite(f) and f == int(f) else None
            except ValueError:
                v = None
        if v is None or v < lo or (hi is not None and v > hi):
            rng = f">= {lo}" if hi is None else f"in {lo}..{hi}"
            raise argparse.ArgumentTypeError(f"--{name} must be an integer {rng}, got {text!r}")
        return v

    return conv


def finite(name):
    """A finite float, refused in one line naming ``--name``.

    Parameters
    ----------
    name : str
        The flag, without ``--``, named in the refusal.

    Returns
    -------
    callable
        ``conv(text)``: ``float(text)``, finite; otherwise an
        :class:`argparse.ArgumentTypeError`.
    """

    def conv(text):
        v = number(name)(text)
        if not math.isfinite(v):
            raise argparse.ArgumentTypeError(f"--{name} must be a finite number, got {text!r}")
        return v

    return conv


def positive(name, hi=None, symbol="x"):
    """A finite number > 0 (and <= ``hi`` when given).

    Parameters
    ----------
    name : str
        The flag, without ``--``, named in the refusal.
    hi : float, optional
        The largest value (None: no bound).
    symbol : str
        The value's symbol in the refusal's range (``0 < R <= 0.5``).

    Returns
    -------
    callable
        ``conv(text)``: ``float(text)``; otherwise an
        :class:`argparse.ArgumentTypeError`.
    """

    def conv(text):
        v = number(name)(text)
        if not (math.isfinite(v) and v > 0 and (hi is None or v <= hi)):
            rng = "> 0" if hi is None else f"with 0 < {symbol} <= {hi:g}"
            raise argparse.ArgumentTypeError(
                f"--{name} must be a finite number {rng}, got {text!r}"
            )
        return v

    return conv


def open_unit(name):
    """A number with 0 < x < 1.

    Parameters
    ----------
    name : str
        The flag, without ``--``, named in the refusal.

    Returns
    -------
    callable
        ``conv(text)``: ``float(text)``; otherwise an
        :class:`argparse.ArgumentTypeError`.
    """

    def conv(text):
        v = number(name)(text)
        if not (math.isfinite(v) and 0 < v < 1):
            raise argparse.ArgumentTypeError(
                f"--{name} must be a number with 0 < {name.upper()} < 1, got {text!r}"
            )
        return v

    return conv


def add_param_flags(p: argparse.ArgumentParser) -> None:
    """``--preset`` and the seven parameter flags (they override the preset).

    Parameters
    ----------
    p : argparse.ArgumentParser
        The parser they are added to, as one group.
    """
    g = p.add_argument_group("parameters (override --preset)")
    g.add_argument(
        "--preset", type=nonempty("preset"), help="named parameter set (see `sleigh-mj presets`)"
    )
    for name in PARAM_NAMES:
        g.add_argument(f"--{name}", type=number(name), default=None, help=PARAM_RANGES[name])


def params_from(args) -> SleighParams:
    """The :class:`SleighParams` of ``--preset`` and the parameter flags given.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed line (:func:`add_param_flags`' flags).

    Returns
    -------
    SleighParams
        The preset (default :class:`SleighParams`) with the flags given replaced.

    Raises
    ------
    ArgumentError
        An unknown preset, or a value out of its range.
    """
    base = preset(args.preset) if args.preset is not None else SleighParams()
    changes = {n: getattr(args, n) for n in PARAM_NAMES if getattr(args, n) is not None}
    return base.replace(**changes) if changes else base


def periods_flag(p, *, least=1, default=None, required=False, help=None):
    """``--periods``, a whole number of periods ``>= least`` (render's, fractions allowed,
    is its own).

    Parameters
    ----------
    p : argparse.ArgumentParser
    least : int
        The fewest periods.
    default : int, optional
    required : bool
    help : str, optional
        As :meth:`argparse.ArgumentParser.add_argument`.
    """
    p.add_argument(
        "--periods",
        type=int_range("periods", least),
        default=default,
        required=required,
        help=help,
    )


def state_flags(p, p0=0.0, q0=0.0):
    """``--p0`` and ``--q0``, the start (defaults ``p0``, ``q0``).

    Parameters
    ----------
    p : argparse.ArgumentParser
    p0, q0 : float
        The flags' defaults.
    """
    p.add_argument("--p0", type=finite("p0"), default=p0, help="initial momentum p")
    p.add_argument("--q0", type=finite("q0"), default=q0, help="initial angular momentum q")


def executor_flags(p, what="processes"):
    """``--workers`` and ``--scheduler`` (``what``: the workers' help).

    Parameters
    ----------
    p : argparse.ArgumentParser
    what : str
        What the workers are, in ``--workers``' help (``"local {what} (default: all
        cores)"``).
    """
    p.add_argument(
        "--workers",
        type=int_range("workers", 1, MAX_WORKERS),
        default=None,
        help=f"local {what} (default: all cores)",
    )
    p.add_argument(
        "--scheduler",
        type=nonempty("scheduler"),
        default=None,
        metavar="ADDRESS",
        help="run the chunks on a Dask cluster: tcp://HOST:PORT, HOST:PORT, or "
        f"local:N (a LocalCluster of N worker processes, N in 1..{MAX_WORKERS}); default "
        "$SLEIGH_MJ_SCHEDULER, else a local process pool (needs the `cluster` "
        "extra)",
    )


def statistics_flags(p) -> None:
    """``--statistics`` and the flags of its run: ``--transient``, ``--workers``,
    ``--scheduler``, ``--out`` and ``--segment-set`` (``validate``, ``check``).

    Parameters
    ----------
    p : argparse.ArgumentParser
    """
    p.add_argument(
        "--statistics",
        action="store_true",
        help="compare attractor statistics instead of trajectories",
    )
    p.add_argument(
        "--transient",
        type=int_range("transient", 0),
        default=200,
        help="periods discarded before statistics (with --statistics)",
    )
    executor_flags(p, "processes for --statistics")
    p.add_argument(
        "--out",
        default=None,
        help="with --statistics: result .json (resumable: finished segments beside it)",
    )
    p.add_argument(
        "--segment-set",
        type=int_range("segment-set", 0, 1000),
        default=0,
        help="with --statistics: which set of segment starts (sets start on disjoint "
        "stretches of the reduced attractor)",
    )


def neighbourhood_flags(p, radius: float, most: float, what: str, samples: int = 64) -> None:
    """``--radius`` (default ``radius``, at most ``most``), ``--samples`` (default
    ``samples``), ``--seed``: a Latin-hypercube neighbourhood (``scrutinize``, ``robust``).

    Parameters
    ----------
    p : argparse.ArgumentParser
    radius : float
        ``--radius``' default.
    most : float
        Its largest value.
    what : str
        Its help.
    samples : int
        ``--samples``' default.
    """
    p.add_argument("--radius", type=positive("radius", most, "R"), default=radius, help=what)
    p.add_argument(
        "--samples",
        type=int_range("samples", 2, 100000),
        default=samples,
        help=f"Latin-hypercube points (default {samples})",
    )
    p.add_argument("--seed", type=int_range("seed", 0, 2**63 - 1), default=0)


def regime_text() -> str:
    from ..chaos.exponents import MAX_PERIOD, REGIME_NAMES

    named = [f"{c} {n}" for c, n in REGIME_NAMES.items() if not 1 < c <= MAX_PERIOD]
    i = next(i for i, t in enumerate(named) if t.startswith("1 "))
    named.insert(i + 1, f"2..{MAX_PERIOD} period-k")
    return ", ".join(named)


REGIME_TEXT = regime_text()
