"""Limits on the work and memory of one run, checked before the work starts.

No equation of the paper is implemented here.  Every long command estimates, at
its entry and in O(1) Python, what it will need -- Runge-Kutta steps of eq 12,
MuJoCo steps, bytes held in memory, video frames -- and refuses with one line
naming the arguments that set the work and the limit when that is more than the
limits below (an :class:`~sleigh_mj.errors.ArgumentError`; the command line names
the flags instead; the README's table "Limits" lists the same numbers).  The limits are far above every
run of the paper (the paper-resolution figure run needs at most about 1e10
Runge-Kutta steps in one chart) and below what would exhaust a workstation.
"""

from __future__ import annotations

from ..errors import ArgumentError

__all__ = [
    "MAX_STEPS",
    "MAX_RK_STEPS",
    "MAX_MUJOCO_STEPS_PER_PERIOD",
    "MAX_MUJOCO_STEPS",
    "MAX_BYTES",
    "MAX_FRAMES",
    "check_work",
    "check_run",
    "check_memory",
    "size_text",
    "segments",
    "step_segments",
    "LABEL_STEPS",
]

#: Runge-Kutta steps per period of the drive for eq 12 (the step policy's upper bound;
#: it allows a friction decay rate up to about 5200).
MAX_STEPS = 65536
#: Runge-Kutta steps of eq 12 (or 18) in one run, all orbits together (about 14 h on one core).
MAX_RK_STEPS = 1e12
#: MuJoCo RK4 steps per period of the drive.
MAX_MUJOCO_STEPS_PER_PERIOD = 1_000_000
#: MuJoCo RK4 steps in one run (several hours).
MAX_MUJOCO_STEPS = 1e10
#: Bytes a run may hold in memory for its results (8 GiB).
MAX_BYTES = 8 * 2**30
#: Frames of one video (9 h at 30 fps).
MAX_FRAMES = 1_000_000
#: Orbit-periods a compiled kernel runs before it returns to Python (under a second), so
#: that Ctrl-C and SIGTERM are handled during long runs.
SEGMENT = 65536
#: Work of labelling one orbit by its attractor (``chaos.identify_attractors``: its regime
#: from its strobe points, then the few candidate attractors it is compared with), counted
#: as Runge-Kutta steps of eq 12: a little more than it costs (measured: two thirds of the
#: 256 periods of its tail at 64 steps a period).  The labelling is linear in the orbits.
LABEL_STEPS = 256 * 64
#: Runge-Kutta steps a single-orbit compiled loop (a trajectory with eq 10, eq 18's RK4)
#: runs before it returns to Python: about 0.4 s of a trajectory with eq 10, the slowest.
STEP_SEGMENT = 2**19


def size_text(nbytes: float) -> str:
    """``nbytes`` as text with a binary unit, e.g. ``"15 TiB"``.

    Parameters
    ----------
    nbytes : float

    Returns
    -------
    str
        The value to three significant digits (``.3g``) in the first unit in which it is
        below 1024, ``EiB`` at most (``"512 B"``, ``"1.5 KiB"``).
    """
    v = float(nbytes)
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"):
        if v < 1024 or unit == "EiB":
            return f"{v:.3g} {unit}"
        v /= 1024
    return f"{v:.3g} EiB"  # pragma: no cover


def _refuse(names, flags, text: str) -> None:
    """Raise the refusal ``"{who}: {text}; lower {who}"``: an :class:`ArgumentError` naming
    the Python arguments ``names`` (a name, ``"a/b"`` or a tuple), or, from a caller that
    still passes ``flags=`` (command-line flags such as ``"--periods"``), a plain
    ``ValueError`` with those flags written as given."""
    if names is None and flags is None:
        names = ("periods",)
    if names is not None:
        names = tuple(names.split("/")) if isinstance(names, str) else tuple(names)
        raise ArgumentError(names, f"{{arg}}: {text}; lower {{arg}}")
    raise ValueError(f"{flags}: {text}; lower {flags}")


def check_work(
    total: float,
    *,
    names=None,
    what: str = "Runge-Kutta steps",
    limit: float = MAX_RK_STEPS,
    detail: str = "",
    flags: str | None = None,
) -> None:
    """Refuse a run that needs more than ``limit`` units of work.

    Parameters
    ----------
    total : float
        The estimate (a float: products of huge counts must not overflow).
    names : str or tuple of str
        The Python arguments that set the work, named in the message (``"periods"``,
        ``("transient", "periods")`` or ``"transient/periods"``); default ``"periods"``.
    what : str
        The unit of work.
    limit : float
        The most work allowed (default :data:`MAX_RK_STEPS`).
    detail : str
        How the estimate is made up, e.g. ``"64 steps a period"``.
    flags : str, optional
        Instead of ``names``: command-line flags (``"--periods"``), for callers that
        name flags themselves; the refusal is then a plain ``ValueError`` with them.

    Raises
    ------
    ArgumentError
        ``"{names}: the run needs N {what} (detail), more than the limit L; lower {names}"``
        (``names`` joined by ``/``; a ``ValueError``).
    """
    if not float(total) <= limit:
        d = f" ({detail})" if detail else ""
        _refuse(
            names,
            flags,
            f"the run needs {float(total):.3g} {what}{d}, more than the limit {limit:.3g}",
        )


def check_memory(
    nbytes: float, *, names=None, limit: float = MAX_BYTES, flags: str | None = None
) -> None:
    """Refuse a run that would hold more than ``limit`` bytes (same message form and
    arguments as :func:`check_work`).

    Parameters
    ----------
    nbytes : float
        The estimate.
    names : str or tuple of str, optional
        As :func:`check_work`.
    limit : float
        The most bytes allowed (default :data:`MAX_BYTES`).
    flags : str, optional
        As :func:`check_work`.

    Raises
    ------
    ArgumentError
        ``"{names}: the run needs SIZE of memory, more than the limit LIMIT; lower
        {names}"`` (a plain ``ValueError`` with ``flags``).
    """
    if not float(nbytes) <= limit:
        _refuse(
            names,
            flags,
            f"the run needs {size_text(nbytes)} of memory, more than the limit {size_text(limit)}",
        )


def check_run(
    periods: float,
    steps: int,
    orbits: float = 1,
    *,
    names=None,
    labelled: bool = False,
    flags: str | None = None,
) -> None:
    """Refuse a run of eq 12 of more than :data:`MAX_RK_STEPS` Runge-Kutta steps
    (``periods*steps*orbits``, and :data:`LABEL_STEPS` an orbit where the orbits are then
    ``labelled`` by their attractors); ``names`` (default ``"periods"``) and ``flags`` as
    for :func:`check_work`.

    Parameters
    ----------
    periods : float
        Periods of each orbit.
    steps : int
        Runge-Kutta steps a period.
    orbits : float
        Orbits.
    names : str or tuple of str, optional
        As :func:`check_work`.
    labelled : bool
        The orbits are then labelled by their attractors (:data:`LABEL_STEPS` each).
    flags : str, optional
        As :func:`check_work`.

    Raises
    ------
    ArgumentError
        As :func:`check_work`.
    """
    total = float(periods) * steps * orbits + (float(LABEL_STEPS) * orbits if labelled else 0.0)
    check_work(
        total,
        names=names,
        flags=flags,
        detail=f"{steps} a period"
        + (f", {orbits:.3g} orbits" if orbits > 1 else "")
        + (f", {LABEL_STEPS} an orbit for its attractor's label" if labelled else ""),
    )


def _pieces(n: int, seg: int):
    """``n`` cut into pieces of ``seg`` (the last one shorter); none for ``n = 0``."""
    done = 0
    while done < n:
        m = min(seg, n - done)
        yield m
        done += m


def segments(n: int, orbits: int = 1):
    """Split ``n`` periods of ``orbits`` orbits into pieces of at most :data:`SEGMENT`
    orbit-periods (at least 16 periods each); yields the lengths (none for ``n = 0``).

    Parameters
    ----------
    n : int
        Periods.
    orbits : int
        Orbits advanced together.

    Returns
    -------
    iterator of int
        The pieces' periods, all ``max(16, SEGMENT // orbits)`` but the last; their sum
        is ``n``.
    """
    return _pieces(n, max(16, SEGMENT // max(1, int(orbits))))


def step_segments(n: int, steps: int):
    """Split ``n`` periods of one orbit at ``steps`` Runge-Kutta steps a period into pieces
    of at most :data:`STEP_SEGMENT` steps (at least one period each); yields the lengths
    (none for ``n = 0``).

    Parameters
    ----------
    n : int
        Periods.
    steps : int
        Runge-Kutta steps a period.

    Returns
    -------
    iterator of int
        The pieces' periods, all ``max(1, STEP_SEGMENT // steps)`` but the last; their
        sum is ``n``.
    """
    return _pieces(n, max(1, STEP_SEGMENT // max(1, int(steps))))
