"""The paper's claims as tests that can be run anywhere in parameter space.

Each row of the reproduction report (:mod:`sleigh_mj.report.figures`) states one claim of
the paper checked at one parameter point.  Here the same claim is a :class:`Claim`:
its caption point, the premises that define it (parameters kept as they are), the
caption's varied parameters with the figure's ranges, the figure's grid ticks and
its other panels, and a *test*: a function of a batch of parameter points (and of
starts, for chaos claims) that says, for each point, whether the claim holds there
and the number it rests on.  :mod:`sleigh_mj.claims.scrutiny` evaluates the test on a
neighbourhood of the point (robustness), searches for the nearest point where a
failing claim holds and lists the misprint hypotheses.

A test is deliberately smaller than the figure's full-resolution run (fewer periods,
coarser inner grids), so that a neighbourhood of 64 points costs seconds; its
verdict at the caption point is the quick report's (``figures --quick``), which a
test of the suite checks claim by claim.  Tests are module-level functions (they
run in worker processes) and deterministic.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np

from ..errors import ArgumentError
from ..params import PARAM_NAMES, SleighParams

__all__ = ["Claim", "CLAIMS", "claim", "claim_names", "clear_caches", "Outcome"]

#: What a test returns: ``holds`` (B,) bool and ``value`` (B,) float, one per point.
Outcome = tuple[np.ndarray, np.ndarray]


@dataclasses.dataclass(frozen=True)
class Claim:
    """One claim of the paper, testable at any parameter point.

    Parameters
    ----------
    name : str
        Short name, ``figNN[letter]-word`` (``"fig11b-ky"``), used by ``scrutinize
        --claim``.
    figure : str
        The report's figure key (``"fig11"``).
    text : str
        The claim as the report's row states it (its ``claim`` cell, exactly).
    point : dict
        The caption's parameters: all seven :data:`~sleigh_mj.params.PARAM_NAMES`.
    test : callable
        ``test(prms, starts) -> (holds, value)``: ``prms`` a list of B
        :class:`~sleigh_mj.params.SleighParams`, ``starts`` an array (B, S, 2) of
        starts ``(p, q)`` at ``tau = 0`` per point (S = 1 unless ``chaos``);
        ``holds`` (B,) bool, ``value`` (B,) float (NaN where there is none).
    differs : bool
        The verdict where the claim does not hold: ``differs`` (numbers given) if
        True, else ``not reproduced`` (as the figure's row).
    fixed : tuple of str
        Premises of the claim, never perturbed (``nu1``, ``nu3`` of a frictionless
        claim; ``s`` of an ``s = 0`` claim).
    start : tuple of float, optional
        The caption's start ``(p, q)``; None where the test does not use starts.
    chaos : bool
        A claim about an attractor: at each point the test gets an ensemble of
        starts around ``start`` (the caption's start first).
    axes : tuple of (str, float, float)
        The caption's varied parameters with the figure's ranges: the plane of the
        nearest-holding search (one or two entries; none for claims that vary none).
    ticks : dict
        The figure's grid ticks per parameter, for the "neighbouring tick" misprint
        hypothesis.
    panels : dict
        Other panels of the same figure: panel name -> the parameters that differ from
        ``point`` (the "panel exchange" hypothesis).
    cost : float
        Rough seconds of one test point on one core (for chunking).
    confirm : callable, optional
        The same test over a run 4 times as long (``test``'s signature): a point the
        nearest-holding search accepts must pass it too, so that a claim about a
        finite-time exponent holds where its quantity is stable under the longer run
        (issue 33's rule 1); None where the test has no run length.
    """

    name: str
    figure: str
    text: str
    point: dict
    test: Callable[..., Outcome]
    differs: bool = False
    fixed: tuple[str, ...] = ()
    start: tuple[float, float] | None = None
    chaos: bool = False
    axes: tuple[tuple[str, float, float], ...] = ()
    ticks: dict = dataclasses.field(default_factory=dict)
    panels: dict = dataclasses.field(default_factory=dict)
    cost: float = 0.01
    confirm: Callable[..., Outcome] | None = None

    def __post_init__(self) -> None:
        missing = [n for n in PARAM_NAMES if n not in self.point]
        if missing:
            raise ValueError(f"claim {self.name}: point lacks {', '.join(missing)}")
        for n in self.fixed:
            if n not in PARAM_NAMES:
                raise ValueError(f"claim {self.name}: fixed names an unknown parameter {n!r}")
        for n, lo, hi in self.axes:
            if n not in PARAM_NAMES or not lo < hi:
                raise ValueError(f"claim {self.name}: bad axis {(n, lo, hi)!r}")

    @property
    def params(self) -> SleighParams:
        """The caption point as :class:`~sleigh_mj.params.SleighParams`."""
        return SleighParams(**self.point)

    def verdict(self, holds: bool) -> str:
        """The report's verdict for a test's outcome."""
        if holds:
            return "reproduced"
        return "differs" if self.differs else "not reproduced"


def _build() -> dict[str, Claim]:
    from . import _chaos as _claims_chaos
    from . import _growth as _claims_growth

    out: dict[str, Claim] = {}
    for d in _claims_growth.CLAIMS + _claims_chaos.CLAIMS:
        c = Claim(**d)
        if c.name in out:
            raise ValueError(f"claim {c.name} defined twice")
        out[c.name] = c
    return out


#: Every claim, by name, in report order (figures 2-7 from :mod:`._claims_growth`, 8-13
#: from :mod:`._claims_chaos`).
CLAIMS: dict[str, Claim] = _build()


def claim_names() -> list[str]:
    """The claims' names, in report order.

    Returns
    -------
    list of str
        The keys of :data:`CLAIMS`.
    """
    return list(CLAIMS)


def claim(name: str | Claim) -> Claim:
    """The claim called ``name`` (a :class:`Claim` is returned as it is).

    Parameters
    ----------
    name : str or Claim
        A key of :data:`CLAIMS`, or a claim.

    Returns
    -------
    Claim

    Raises
    ------
    ArgumentError
        An unknown name, or neither a name nor a claim; the message lists the names
        (``scrutinize --list``).
    """
    if isinstance(name, Claim):
        return name
    try:
        if not isinstance(name, str):
            raise KeyError(name)
        return CLAIMS[name]
    except KeyError:
        raise ArgumentError(
            "claim",
            f"{{arg}} must name a claim ({', '.join(CLAIMS)}; see scrutinize --list), got {name!r}",
        ) from None


def clear_caches() -> None:
    """Forget the results the tests share within a process (Fig 7's random walk), so that a
    timing measures the work."""
    from . import _growth as _claims_growth

    _claims_growth.walk.cache_clear()
