"""Scrutiny of the paper's claims: how robust each verdict is, and where a failing claim holds.

A claim (:mod:`sleigh_mj.claims`) is checked at its caption point by the report.  Here
it is also checked

* on a **neighbourhood** of the point (:func:`robustness`): every parameter that is not a
  premise of the claim is perturbed within a relative ``radius`` (absolute
  ``zero_radius`` for a parameter that is 0; one-sided where the parameter cannot be
  negative), sampled by a seeded Latin hypercube of ``samples`` points; chaos claims get
  an ensemble of ``starts`` starts at each point (the caption's start, then starts within
  0.1 of it, scaled by ``max(1, |p|)`` in ``p``).  The result is the share of the points
  where the verdict is the point's, with its binomial standard error
  ``sqrt(share (1 - share) / N)``, and the nearest point where it flips; a claim that
  holds at its point and flips on more than a third of the neighbourhood is *fragile*;
* for a claim that fails, on a **coarse chart** over the one or two parameters the
  caption varies (:func:`nearest_holding`), then by **bisection** on the segment from the
  caption point to the nearest holding chart point, down to ``tol`` of the axes' ranges.
  Distances are Euclidean in the axes scaled by their ranges (the parameter's change over
  its axis range), and stated per parameter;
* on the **misprint hypotheses** (:func:`misprints`): every caption value with one
  significant digit changed by one, two adjacent significant digits swapped, the two
  varied parameters' values exchanged, a value moved to a neighbouring tick of the figure's
  grid, and the panel's values replaced by another panel's;
* for a claim with an **open parameter** (Fig 7's sigma**2 depends on Fig 5c's s, which
  the caption leaves open): a scan of that parameter for the value that gives the
  paper's number (:func:`open_parameter`).

Every evaluation runs the claim's own test (:class:`~sleigh_mj.claims.Claim`) in fixed
chunks of points on the one executor (:mod:`sleigh_mj.runtime.executor`: pool or Dask), so the
numbers do not depend on the number of workers; with ``out`` each chunk, bisection step
and hypothesis is a part of a :class:`~sleigh_mj.runtime.store.SweepStore`, and an interrupted
run resumes where it stopped.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import time
from typing import Any

import numpy as np

from ..errors import ArgumentError
from ..params import PARAM_LIMITS, PARAM_NAMES, SleighParams, in_range
from ..runtime import executor as _executor
from ..runtime import io as _io
from ..runtime import store
from . import registry as claims

__all__ = [
    "scrutinize",
    "robustness",
    "nearest_holding",
    "misprints",
    "open_parameter",
    "evaluate",
    "neighbourhood",
    "RADIUS",
    "ZERO_RADIUS",
    "SAMPLES",
    "STARTS",
    "FRAGILE",
    "CHUNK",
]

#: Default relative radius of the neighbourhood.
RADIUS = 0.02
#: Default absolute radius of a parameter that is 0 at the caption point.
ZERO_RADIUS = 0.01
#: Default number of Latin-hypercube points.
SAMPLES = 64
#: Starts per point of a chaos claim.
STARTS = 4
#: A holding claim that flips on more than this share of its neighbourhood is fragile.
FRAGILE = 1 / 3
#: Points per chunk of work (fixed, so the numbers do not depend on the workers).
CHUNK = 8
#: Chart points per axis of the nearest-holding search (one axis, two axes).
SEARCH_GRID = (48, 16)
#: Core-seconds a search chart may cost (by the claim's ``cost``): an expensive test gets a
#: coarser chart, at least 5 points per axis.
SEARCH_BUDGET = 120.0
#: Finer charts around the caption point, each over the box the nearest holding point
#: found so far spans, while they find a nearer one.
REFINE = 2
#: Bisection tolerance, in units of the axes' ranges.
SEARCH_TOL = 1e-3
#: Points of the open-parameter scan.
SCAN_POINTS = 32

_PARTS = {"point": 0, "sample": 1000, "chart": 100000, "bisect": 200000, "hyp": 300000}
_PARTS["scan"] = 400000
_PARTS["refine"] = 20000  # refinement charts: chart + level * refine
_PARTS["confirm"] = 500000  # the confirming run's steps (Claim.confirm)
_PARTS["hyp_confirm"] = 600000  # ... at the hypotheses that hold


# --- the work: one chunk of points through a claim's test ----------------------------


@dataclasses.dataclass(frozen=True)
class PointsTask:
    """A chunk of points of one claim: parameter dicts and their starts (B, S, 2)."""

    claim: claims.Claim
    points: tuple
    starts: tuple

    def __call__(self) -> dict:
        prms = [SleighParams(**p) for p in self.points]
        starts = np.asarray(self.starts, dtype=float)
        errors: list[str | None] = [None] * len(prms)
        try:
            holds, value = self._test(prms, starts)
        except ValueError:  # a point outside the claim's domain: each point on its own
            holds, value = np.zeros(len(prms), dtype=bool), np.full(len(prms), np.nan)
            for i in range(len(prms)):
                try:
                    h, v = self._test(prms[i : i + 1], starts[i : i + 1])
                    holds[i], value[i] = h[0], v[0]
                except ValueError as e:
                    errors[i] = " ".join(str(e).split())
        return {"holds": holds.tolist(), "value": [_num(v) for v in value], "error": errors}

    def _test(self, prms, starts):
        with np.errstate(all="ignore"):  # an escaping orbit is an outcome, not a warning
            holds, value = self.claim.test(prms, starts)
        holds, value = np.asarray(holds, dtype=bool), np.asarray(value, dtype=float)
        if holds.shape != (len(prms),) or value.shape != (len(prms),):
            raise RuntimeError(f"claim {self.claim.name}: its test returned the wrong shapes")
        return holds, value


def _run_task(task: PointsTask) -> dict:
    return task()


def _num(v) -> float | None:
    v = float(v)
    return v if math.isfinite(v) else None


def _starts_of(c: claims.Claim, n: int, rng: np.random.Generator | None, S: int) -> np.ndarray:
    """Starts (n, S, 2): the caption's first, then seeded starts near it."""
    p0, q0 = c.start if c.start is not None else (0.0, 0.0)
    out = np.empty((n, S, 2))
    out[:, :, 0], out[:, :, 1] = p0, q0
    if S > 1 and rng is not None:
        u = rng.uniform(-1.0, 1.0, size=(n, S - 1, 2))
        out[:, 1:, 0] += 0.1 * max(1.0, abs(p0)) * u[..., 0]
        out[:, 1:, 1] += 0.1 * u[..., 1]
    return out


def evaluate(
    c: claims.Claim | str,
    points,
    *,
    starts=None,
    workers: int | None = None,
    st=None,
    base: int = 0,
    bar=None,
    with_errors: bool = False,
) -> tuple:
    """The claim's test at many points, in chunks of :data:`CHUNK` on the executor.

    A point where the test raises ``ValueError`` (outside the claim's domain, e.g. eq 22
    without friction) does not hold, has no value, and keeps the error's text.

    Parameters
    ----------
    c : Claim or str
    points : sequence of dict
        Parameter dicts (all seven parameters).
    starts : ndarray, shape (len(points), S, 2), optional
        Default: the caption's start at every point.
    workers : int, optional
        Processes of the executor (:func:`.executor.executor`); with 1, or one chunk to
        compute, the chunks run in this process.
    st : SweepStore, optional
        Parts ``base + i`` for chunk ``i`` (found ones are not recomputed).
    base : int
        The part number of the first chunk.
    bar : tqdm, optional
        A progress bar, advanced by one for each chunk computed.
    with_errors : bool
        Also return each point's error text.

    Returns
    -------
    holds : ndarray of bool, shape (len(points),)
    value : ndarray, shape (len(points),), NaN where the test gives none
    errors : list of (str or None), only ``with_errors``
    """
    c = claims.claim(c)
    points = [dict(p) for p in points]
    if starts is None:
        starts = _starts_of(c, len(points), None, 1)
    st = st or store.NoStore()
    n = len(points)
    chunks = {
        i: PointsTask(
            c,
            tuple(points[k : k + CHUNK]),
            tuple(map(tuple, np.asarray(starts[k : k + CHUNK]).tolist())),
        )
        for i, k in enumerate(range(0, n, CHUNK))
    }
    got = {}
    for i in chunks:
        part = st.load(base + i, _check_part(len(chunks[i].points)))
        if part is not None:
            got[i] = part
    todo = {i: t for i, t in chunks.items() if i not in got}

    def done(i, res):
        st.save(base + i, res)
        got[i] = res

    if todo:
        if len(todo) == 1 or workers == 1:
            for i, t in todo.items():
                done(i, t())
                if bar is not None:
                    bar.update()
        else:
            with _executor.executor(workers=workers) as ex:
                _executor.run_chunks(ex, _run_task, todo, done, bar=bar)
    holds = np.concatenate([np.asarray(got[i]["holds"], dtype=bool) for i in sorted(got)])
    value = np.concatenate(
        [np.array([np.nan if v is None else v for v in got[i]["value"]]) for i in sorted(got)]
    )
    if with_errors:
        errors = [
            e for i in sorted(got) for e in got[i].get("error", [None] * len(got[i]["holds"]))
        ]
        return holds, value, errors
    return holds, value


def _check_part(n):
    def check(i, part):
        if len(part["holds"]) != n or len(part["value"]) != n:
            raise ValueError(f"{len(part['holds'])} points, expected {n}")

    return check


# --- the neighbourhood ---------------------------------------------------------------


def _check(radius, zero_radius, samples, seed, n_starts):
    if not (isinstance(radius, int | float) and math.isfinite(radius) and 0 < radius <= 0.5):
        raise ArgumentError("radius", f"{{arg}} must satisfy 0 < radius <= 0.5, got {radius!r}")
    if not (
        isinstance(zero_radius, int | float) and math.isfinite(zero_radius) and 0 < zero_radius <= 1
    ):
        raise ArgumentError(
            "zero_radius", f"{{arg}} must satisfy 0 < zero_radius <= 1, got {zero_radius!r}"
        )
    if isinstance(samples, bool) or not isinstance(samples, int) or not 2 <= samples <= 100000:
        raise ArgumentError("samples", f"{{arg}} must be an integer in 2..100000, got {samples!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**63:
        raise ArgumentError("seed", f"{{arg}} must be an integer in 0..2**63-1, got {seed!r}")
    if isinstance(n_starts, bool) or not isinstance(n_starts, int) or not 1 <= n_starts <= 64:
        raise ArgumentError("starts", f"{{arg}} must be an integer in 1..64, got {n_starts!r}")


def neighbourhood(
    c: claims.Claim | str,
    *,
    radius: float = RADIUS,
    zero_radius: float = ZERO_RADIUS,
    samples: int = SAMPLES,
    seed: int = 0,
    starts: int = STARTS,
) -> dict:
    """The Latin-hypercube neighbourhood of a claim's point.

    Each perturbed parameter's interval ``[x0 - h, x0 + h]`` (``h = radius |x0|``, or
    ``zero_radius`` where ``x0 = 0``; ``[0, h]`` where the parameter cannot be negative)
    is cut into ``samples`` strata, each used once, in an order drawn by a
    ``numpy.random.default_rng(seed)``; a value outside the parameter's range is reflected
    into it.

    Parameters
    ----------
    c : Claim or str
    radius : float
        Relative half-width, ``0 < radius <= 0.5``.
    zero_radius : float
        Absolute half-width of a parameter that is 0 at the point, ``0 < zero_radius <= 1``.
    samples : int
        Points, 2 to 100000.
    seed : int
        The generator's seed, ``0 <= seed < 2**63``.
    starts : int
        Starts per point of a chaos claim, 1 to 64: the caption's start, then starts
        within 0.1 of it (scaled by ``max(1, |p|)`` in ``p``); other claims get the
        caption's start alone.

    Returns
    -------
    dict
        ``points`` (list of ``samples`` dicts), ``starts`` (samples, S, 2),
        ``perturbed`` (names), ``half_width`` (name -> h), ``u`` (samples, d) the
        hypercube's coordinates in [-1, 1].

    Raises
    ------
    ArgumentError
        Naming the first argument out of its range.
    """
    c = claims.claim(c)
    _check(radius, zero_radius, samples, seed, starts)
    names = [n for n in PARAM_NAMES if n not in c.fixed]
    rng = np.random.default_rng(seed)
    d = len(names)
    strata = np.array([rng.permutation(samples) for _ in range(d)]).T.reshape(samples, d)
    u = (strata + rng.uniform(size=(samples, d))) / samples * 2 - 1
    x0 = {n: float(c.point[n]) for n in names}
    half = {n: radius * abs(x0[n]) if x0[n] != 0 else zero_radius for n in names}
    pts = []
    for k in range(samples):
        p = dict(c.point)
        for j, n in enumerate(names):
            if x0[n] == 0 and PARAM_LIMITS[n][0] == 0:  # frictions and eps: one-sided
                x = (u[k, j] + 1) / 2 * half[n]
            else:
                x = x0[n] + u[k, j] * half[n]
            if not in_range(n, x):
                x = 2 * x0[n] - x
            p[n] = float(x)
        pts.append(p)
    S = starts if c.chaos else 1
    return {
        "points": pts,
        "starts": _starts_of(c, samples, rng, S),
        "perturbed": names,
        "half_width": half,
        "u": u,
    }


def _scaled(p: dict, p0: dict, scale: dict) -> tuple[float, dict]:
    per = {n: (float(p[n]) - float(p0[n])) / scale[n] for n in scale}
    return float(math.sqrt(sum(v * v for v in per.values()))), per


def robustness(
    c: claims.Claim | str,
    *,
    radius: float = RADIUS,
    zero_radius: float = ZERO_RADIUS,
    samples: int = SAMPLES,
    seed: int = 0,
    starts: int = STARTS,
    workers: int | None = None,
    holds0: bool | None = None,
    st=None,
    bar=None,
) -> dict:
    """The share of a claim's neighbourhood where its verdict is the point's.

    Parameters
    ----------
    c : Claim or str
    radius, zero_radius, samples, seed, starts
        The neighbourhood (:func:`neighbourhood`).
    workers : int, optional
        As :func:`evaluate`.
    holds0 : bool, optional
        The outcome at the point, if already known (else evaluated, part 0 of ``st``).
    st : SweepStore, optional
        Where the chunks are kept (:func:`evaluate`).
    bar : tqdm, optional
        A progress bar, advanced by one for each chunk of the neighbourhood computed.

    Returns
    -------
    dict
        ``share``, ``stderr`` (binomial), ``samples``, ``holds`` (the number of points where
        the claim holds), ``undefined`` (points outside the claim's domain, counted as
        flips), ``flip_nearest`` (None, or ``params``, ``distance`` and
        ``per_parameter``: changes in units of the half-widths, and the test's ``value``),
        ``perturbed``, ``half_width``, ``fragile``.
    """
    c = claims.claim(c)
    nb = neighbourhood(
        c, radius=radius, zero_radius=zero_radius, samples=samples, seed=seed, starts=starts
    )
    if holds0 is None:
        holds0 = bool(evaluate(c, [c.point], st=st, base=_PARTS["point"])[0][0])
    holds, value, errors = evaluate(
        c,
        nb["points"],
        starts=nb["starts"],
        workers=workers,
        st=st,
        base=_PARTS["sample"],
        bar=bar,
        with_errors=True,
    )
    same = holds == holds0
    share = float(same.mean())
    flip = None
    if (~same).any():
        scale = {n: nb["half_width"][n] for n in nb["perturbed"]}
        best = min(np.flatnonzero(~same), key=lambda k: _scaled(nb["points"][k], c.point, scale)[0])
        dist, per = _scaled(nb["points"][best], c.point, scale)
        flip = {
            "params": nb["points"][best],
            "distance": dist,
            "per_parameter": per,
            "value": _num(value[best]),
        }
    return {
        "share": share,
        "stderr": float(math.sqrt(share * (1 - share) / samples)),
        "samples": samples,
        "holds": int(holds.sum()),
        "undefined": sum(e is not None for e in errors),
        "flip_nearest": flip,
        "perturbed": nb["perturbed"],
        "half_width": nb["half_width"],
        "fragile": bool(holds0 and (1 - share) > FRAGILE),
    }


# --- where a failing claim holds -----------------------------------------------------


def _fmt(v: float) -> str:
    return f"{v:.6g}"


def command_at(c: claims.Claim, params: dict) -> str:
    """The command that evaluates the claim at ``params`` (those that differ from the
    caption point)."""
    diff = {n: params[n] for n in PARAM_NAMES if float(params[n]) != float(c.point[n])}
    at = ",".join(f"{n}={float(v)!r}" for n, v in diff.items())
    return f"sleigh-mj scrutinize --claim {c.name}" + (f" --at {at}" if at else " --no-search")


def nearest_holding(
    c: claims.Claim | str,
    *,
    grid: int | None = None,
    tol: float = SEARCH_TOL,
    workers: int | None = None,
    holds0: bool | None = None,
    st=None,
    bar=None,
) -> dict:
    """The nearest point of the caption's plane where a claim holds.

    A chart of ``grid`` points per axis (default :data:`SEARCH_GRID`, fewer where the
    claim's ``cost`` would exceed :data:`SEARCH_BUDGET`) over ``c.axes``; up to
    :data:`REFINE` charts as fine over the box around the caption point that the nearest
    holding point found so far spans, while they find a nearer one; then bisection on the
    segment from the caption point to the nearest holding point, until the bracket is
    shorter than ``tol`` (in the axes scaled by their ranges).  A claim with a confirming
    run (:attr:`Claim.confirm`: the test over 4 times the periods) accepts the point only
    where that run holds too; where it does not, the search goes on to the nearest
    holding chart point both runs hold at and bisects towards it (:func:`_confirmed`), so
    that a dimension is reported only where it is stable under the longer run.

    Parameters
    ----------
    c : Claim or str
    grid : int, optional
        Points per axis of each chart.
    tol : float
        The bisection's tolerance, in units of the axes' ranges.
    workers : int, optional
        As :func:`evaluate`.
    holds0 : bool, optional
        The outcome at the caption point, if already known (else evaluated); where it
        holds there is no bisection and the caption point is the answer.
    st : SweepStore, optional
        Where the charts' chunks and the bisection's steps are kept.
    bar : tqdm, optional
        A progress bar, advanced by one for each chunk of the charts computed.

    Returns
    -------
    dict
        ``params`` (the holding end of the last bracket; None if no chart point holds),
        ``distance`` and ``per_parameter`` (changes over each axis's range), ``verdict``,
        ``value`` (the test's value there), ``command``, ``region`` (the connected set of
        holding chart points it belongs to, in the chart that found it: ``points``, ``of``,
        ``bounds`` per axis), ``chart`` (the coarse chart: ``axes``, ``x`` per axis,
        ``holds`` nested, ``value`` flat), ``refined`` (each finer chart's ``box``,
        ``points``, ``holding``), ``bisections``, and ``edge``: the holding region's edge
        in the coarse chart as a line of points (:func:`_edge`: along the first axis, the
        holding point nearest the caption point at each value; ``[]`` where none holds);
        ``confirmed`` (True where the confirming run holds at ``params``, False where it
        holds nowhere on the segment, then ``verdict`` ``"not confirmed"`` and ``params``
        None; None for a claim without one), ``confirm_steps`` (its runs) and
        ``unconfirmed`` (the bisection's point where the longer run failed there, else
        None).

    Raises
    ------
    ArgumentError
        Naming ``claim`` where its caption varies no parameter (no ``axes``).
    """
    c = claims.claim(c)
    if not c.axes:
        raise ArgumentError(
            "claim", f"{{arg}} {c.name}: its caption varies no parameter; nothing to search"
        )
    d = len(c.axes)
    n = grid or min(SEARCH_GRID[d - 1], max(5, int((SEARCH_BUDGET / c.cost) ** (1 / d))))
    names = [a[0] for a in c.axes]
    scale = {a[0]: a[2] - a[1] for a in c.axes}
    box = [(lo, hi) for _, lo, hi in c.axes]
    xs, pts, holds, value = _search_chart(c, box, n, workers, st, _PARTS["chart"], bar)
    chart = {
        "axes": [list(a) for a in c.axes],
        "x": [x.tolist() for x in xs],
        "holds": holds.reshape((n,) * d).tolist(),
        "value": [_num(v) for v in value],
    }
    res: dict[str, Any] = {
        "params": None,
        "distance": None,
        "per_parameter": None,
        "verdict": "not found",
        "value": None,
        "command": None,
        "region": None,
        "chart": chart,
        "refined": [],
        "bisections": 0,
        "edge": [],
        "confirmed": None,
        "confirm_steps": 0,
        "unconfirmed": None,
    }
    if not holds.any():
        return res
    res["edge"] = _edge(c, xs, holds.reshape((n,) * d))
    best = _nearest(c, pts, holds, value, xs, scale)
    best = _refine(c, best, n, scale, res["refined"], workers, st, bar)
    member, bounds = best["member"], best["bounds"]
    a, b = 0.0, 1.0  # fails at a (the caption point), holds at b
    target = best["params"]
    span = best["distance"]
    step, best_val = 0, best["value"]

    def at(t):
        return {**c.point, **{nm: c.point[nm] + t * (target[nm] - c.point[nm]) for nm in names}}

    if holds0 is None:
        holds0 = bool(evaluate(c, [c.point], st=st, base=_PARTS["point"])[0][0])
    if holds0:  # nothing to bisect: the point itself holds
        a = b = 0.0
    while (b - a) * span > tol:
        m = (a + b) / 2
        h, v = evaluate(c, [at(m)], st=st, base=_PARTS["bisect"] + step)
        step += 1
        if h[0]:
            b, best_val = m, v[0]
        else:
            a = m
    found = at(b)
    conf = None
    if c.confirm is not None:
        conf = _confirm_search(c, found, (pts, holds, xs), scale, tol, st, res)
        if conf["params"] is None:
            return res
        found, best_val = conf["params"], conf["value"]
        member, bounds = conf["region"] or (member, bounds)
    dist, per = _scaled(found, c.point, scale)
    res.update(
        params=found,
        distance=dist,
        per_parameter=per,
        verdict=c.verdict(True),
        value=_num(best_val),
        command=command_at(c, found),
        region={"points": int(member.sum()), "of": int(member.size), "bounds": bounds},
        bisections=step,
        confirmed=None if conf is None else True,
        confirm_steps=0 if conf is None else conf["steps"],
    )
    return res


def _confirm_search(c, found, chart, scale, tol, st, res) -> dict:
    """:func:`_confirmed` over the coarse chart's holding points, nearest first; ``res``
    gets ``unconfirmed`` and, where none is confirmed, ``verdict`` ``"not confirmed"``."""
    pts, holds, _ = chart
    order = np.argsort([_scaled(p, c.point, scale)[0] for p in pts])
    conf = _confirmed(c, found, [pts[i] for i in order if holds[i]], scale, tol, st)
    res["unconfirmed"] = None if conf["params"] == found else found
    if conf["params"] is None:  # no holding point tried is stable under the longer run
        res.update(verdict="not confirmed", confirmed=False, confirm_steps=conf["steps"])
    # the region of the chart point it was found towards (None: the search's own)
    t = conf["target"]
    conf["region"] = None if t is None else _region(c, holds, chart[2], pts.index(t))
    return conf


#: Holding chart points the confirming run tries, nearest first, where the search's own
#: point fails it.
CONFIRM_CANDIDATES = 8


def _confirmed(c, found: dict, candidates: list, scale: dict, tol: float, st) -> dict:
    """The search's point checked by the claim's confirming run (:attr:`Claim.confirm`, 4
    times as long): a point is confirmed where the claim's test and that run both hold.
    Where the point is not, the holding chart points are tried nearest first (up to
    :data:`CONFIRM_CANDIDATES`), and from the first one confirmed, bisection on the
    segment from the caption point to it, on both runs, for the nearest point along it
    that both hold at.  Returns ``params`` (None: no candidate is confirmed), ``value``
    (the longer run's), ``steps`` (the points checked) and ``target`` (the chart point
    bisected towards; None where the search's own point was confirmed)."""
    long = dataclasses.replace(c, test=c.confirm, confirm=None)
    steps = 0

    def holds(p):  # the claim's test and its longer run both hold there
        nonlocal steps
        base = _PARTS["confirm"] + 2 * steps
        steps += 1
        if not evaluate(c, [p], st=st, base=base)[0][0]:
            return False, math.nan
        h, v = evaluate(long, [p], st=st, base=base + 1)
        return bool(h[0]), v[0]

    ok, val = holds(found)
    if ok:
        return {"params": found, "value": val, "steps": steps, "target": None}
    for target in candidates[:CONFIRM_CANDIDATES]:
        ok, best = holds(target)
        if ok:
            break
    else:
        return {"params": None, "value": None, "steps": steps, "target": None}
    names = list(scale)

    def at(t):
        return {**c.point, **{n: c.point[n] + t * (target[n] - c.point[n]) for n in names}}

    span = _scaled(target, c.point, scale)[0]
    lo, hi = 0.0, 1.0  # fails (the longer run) at the caption point, holds at the target
    while (hi - lo) * span > tol:
        m = (lo + hi) / 2
        ok, v = holds(at(m))
        if ok:
            hi, best = m, v
        else:
            lo = m
    return {"params": at(hi), "value": best, "steps": steps, "target": target}


def _edge(c, xs, H) -> list[dict]:
    """The holding region's edge in the coarse chart, as a line of points: along the first
    axis, at each of its values where some point holds, the holding point whose second
    coordinate is nearest the caption point's (for one axis, the holding points next to a
    failing one).  A claim that holds across a chart from some boundary on (Fig
    11b's chaos) so gives the boundary across the chart, not one point of it."""
    names = [a[0] for a in c.axes]
    if H.ndim == 1:
        ks = [
            k
            for k in np.flatnonzero(H)
            if (k > 0 and not H[k - 1]) or (k + 1 < H.size and not H[k + 1])
        ]
        return [{names[0]: float(xs[0][k])} for k in ks]
    out = []
    y0 = c.point[names[1]]
    for i, x in enumerate(xs[0]):
        if not H[i].any():
            continue
        ys = xs[1][np.flatnonzero(H[i])]
        out.append({names[0]: float(x), names[1]: float(ys[np.argmin(np.abs(ys - y0))])})
    return out


def _refine(c, best, n, scale, log, workers, st, bar) -> dict:
    """Finer charts over the box around the caption point that the nearest holding point
    spans, while they find a nearer one (each logged in ``log``)."""
    for level in range(1, REFINE + 1):
        r = best["distance"]
        box = [
            (max(lo, c.point[nm] - r * scale[nm]), min(hi, c.point[nm] + r * scale[nm]))
            for nm, lo, hi in c.axes
        ]
        base = _PARTS["chart"] + level * _PARTS["refine"]
        xs, pts, holds, value = _search_chart(c, box, n, workers, st, base, bar)
        log.append({"box": [list(b) for b in box], "points": len(pts), "holding": int(holds.sum())})
        if not holds.any():
            break
        near = _nearest(c, pts, holds, value, xs, scale)
        if near["distance"] >= best["distance"]:
            break
        best = near
    return best


def _search_chart(c, box, n, workers, st, base, bar):
    """The claim's test on an ``n``-per-axis chart over ``box`` (one (lo, hi) per axis)."""
    names = [a[0] for a in c.axes]
    xs = [np.linspace(lo, hi, n) for lo, hi in box]
    mesh = np.meshgrid(*xs, indexing="ij")
    pts = [
        {**c.point, **{nm: float(m.flat[k]) for nm, m in zip(names, mesh)}}
        for k in range(mesh[0].size)
    ]
    holds, value = evaluate(c, pts, workers=workers, st=st, base=base, bar=bar)
    return xs, pts, holds, value


def _nearest(c, pts, holds, value, xs, scale) -> dict:
    """The holding chart point nearest the caption point, and its connected region."""
    dists = [_scaled(p, c.point, scale)[0] for p in pts]
    k = min(np.flatnonzero(holds), key=lambda i: dists[i])
    member, bounds = _region(c, holds, xs, int(k))
    return {
        "params": pts[k],
        "distance": dists[k],
        "value": value[k],
        "member": member,
        "bounds": bounds,
    }


def _region(c, holds, xs, k: int) -> tuple:
    """The connected set of holding chart points that point ``k`` belongs to, and its
    bounds per axis."""
    from scipy import ndimage

    names = [a[0] for a in c.axes]
    H = holds.reshape(tuple(len(x) for x in xs))
    labels, _ = ndimage.label(H)
    member = labels == labels.flat[k]
    idx = np.nonzero(member)
    bounds = {
        nm: [float(xs[j][idx[j].min()]), float(xs[j][idx[j].max()])] for j, nm in enumerate(names)
    }
    return member, bounds


# --- misprint hypotheses -------------------------------------------------------------


def _digits(v: float) -> str:
    """The value as a caption prints it (shortest round-trip decimal, no exponent)."""
    t = np.format_float_positional(v, trim="-")
    return t


def _digit_variants(t: str) -> list[tuple[str, str]]:
    """(new text, description) for one significant digit changed by one and two adjacent
    significant digits swapped."""
    neg = t.startswith("-")
    body = t[1:] if neg else t
    pos = [i for i, ch in enumerate(body) if ch.isdigit()]
    first = next((i for i in pos if body[i] != "0"), None)
    if first is None:
        return []
    sig = [i for i in pos if i >= first]
    out = []
    for i in sig:
        d = int(body[i])
        for nd in (d - 1, d + 1):
            if 0 <= nd <= 9:
                new = body[:i] + str(nd) + body[i + 1 :]
                out.append((("-" if neg else "") + new, f"digit {body[i]} -> {nd}"))
    for i, j in zip(sig, sig[1:]):
        if body[i] != body[j]:
            chars = list(body)
            chars[i], chars[j] = chars[j], chars[i]
            out.append(
                (("-" if neg else "") + "".join(chars), f"digits {body[i]}{body[j]} swapped")
            )
    return out


def misprints(c: claims.Claim | str) -> list[dict]:
    """The misprint hypotheses of a claim's caption values, in a fixed order.

    For each parameter that is not a premise and is not 0 (in :data:`PARAM_NAMES` order):
    each significant digit changed by -1 and +1, then each pair of adjacent, different
    significant digits swapped; then the values of the caption's two varied parameters
    (``axes``) exchanged; then, for each parameter with ticks, the neighbouring tick below
    and above (the ticks enclosing the value where it lies between two); then each other
    panel's values.  Variants outside a parameter's range, or equal to the caption point, or to an
    earlier variant, are left out.

    Parameters
    ----------
    c : Claim or str

    Returns
    -------
    list of dict
        ``params`` (the changed parameters only), ``change`` (what was changed, in words).
    """
    c = claims.claim(c)
    out: list[dict] = []
    seen = {tuple(float(c.point[n]) for n in PARAM_NAMES)}
    for changes, text in _candidates(c):
        key = tuple(float(changes.get(n, c.point[n])) for n in PARAM_NAMES)
        if key in seen or not all(in_range(n, v) for n, v in changes.items()):
            continue
        seen.add(key)
        out.append({"params": changes, "change": text})
    return out


def _tick_variants(n: str, v: float, ticks):
    t = sorted(float(x) for x in ticks)
    below, above = [x for x in t if x < v], [x for x in t if x > v]
    if below:
        yield {n: below[-1]}, f"{n} = {_fmt(v)} -> {_fmt(below[-1])} (the tick below)"
    if above:
        yield {n: above[0]}, f"{n} = {_fmt(v)} -> {_fmt(above[0])} (the tick above)"


def _candidates(c: claims.Claim):
    """Every misprint hypothesis of :func:`misprints`, in order, before the filter."""
    for n in PARAM_NAMES:
        if n in c.fixed or float(c.point[n]) == 0:
            continue
        t = _digits(float(c.point[n]))
        for new, how in _digit_variants(t):
            yield {n: float(new)}, f"{n} = {t} -> {new} ({how})"
    axes = [a[0] for a in c.axes]
    for i, n in enumerate(axes):
        for m in axes[i + 1 :]:
            vn, vm = float(c.point[n]), float(c.point[m])
            if vn != vm:
                yield {n: vm, m: vn}, f"{n} and {m} exchanged ({n} = {_fmt(vm)}, {m} = {_fmt(vn)})"
    for n, ticks in c.ticks.items():
        yield from _tick_variants(n, float(c.point[n]), ticks)
    for panel, changes in c.panels.items():
        text = ", ".join(f"{k} = {_fmt(v)}" for k, v in changes.items())
        yield {k: float(v) for k, v in changes.items()}, f"the values of {panel} ({text})"


# --- the open parameter --------------------------------------------------------------


def open_parameter(
    c: claims.Claim | str,
    *,
    target: float,
    name: str,
    lo: float,
    hi: float,
    plausible: tuple[float, float],
    points: int = SCAN_POINTS,
    workers: int | None = None,
    st=None,
) -> dict:
    """The value of an open parameter at which the claim's value reaches ``target``.

    A log-spaced scan of ``points`` values of ``name`` over ``[lo, hi]``; where the value
    crosses ``target``, a straight line through the four scan points nearest the crossing
    in ``(log x, log value)`` gives the parameter (kept inside the bracket) and, from the
    residuals, its standard error.  The value may cross ``target`` more than once (it
    need not be monotonic): every crossing is listed, and the one nearest the caption's
    value (in ``log x``) is the answer.

    Parameters
    ----------
    c : Claim or str
    target : float
        The claim's value sought (> 0; the paper's number).
    name : str
        The open parameter.
    lo, hi : float
        The scan's ends (log-spaced between them).
    plausible : tuple of float
        ``(lo, hi)``: the values the caption allows.
    points : int
        Values scanned.
    workers : int, optional
        As :func:`evaluate`.
    st : SweepStore, optional
        Where the scan's chunks are kept.

    Returns
    -------
    dict
        ``name``, ``target``, ``value`` (None if the scan never reaches ``target``),
        ``stderr``, ``crossings`` (each ``value``, ``stderr``, ``bracket``), ``plausible``
        (bool, ``value`` inside ``plausible``), ``range``
        (``plausible``), ``scan`` (``x`` and ``value`` lists).
    """
    c = claims.claim(c)
    xs = np.geomspace(lo, hi, points)
    _, vals = evaluate(
        c, [{**c.point, name: float(x)} for x in xs], workers=workers, st=st, base=_PARTS["scan"]
    )
    res: dict[str, Any] = {
        "name": name,
        "target": target,
        "value": None,
        "stderr": None,
        "plausible": False,
        "range": list(plausible),
        "scan": {"x": xs.tolist(), "value": [_num(v) for v in vals]},
    }
    ok = np.isfinite(vals) & (vals > 0)
    lx, lv = np.log(xs[ok]), np.log(vals[ok])
    sign = np.sign(lv - math.log(target))
    found = []
    for j in np.flatnonzero(sign[1:] != sign[:-1]):
        sel = slice(max(0, j - 1), min(len(lx), j + 3))
        A = np.vstack([lx[sel], np.ones(lx[sel].size)]).T
        (k, b), *_ = np.linalg.lstsq(A, lv[sel], rcond=None)
        x = math.exp((math.log(target) - b) / k)
        x = min(max(x, math.exp(lx[j])), math.exp(lx[j + 1]))  # inside its bracket
        resid = lv[sel] - (k * lx[sel] + b)
        dof = max(1, lx[sel].size - 2)
        se = x * float(np.sqrt((resid**2).sum() / dof)) / abs(k)
        found.append({"value": x, "stderr": se, "bracket": [math.exp(lx[j]), math.exp(lx[j + 1])]})
    res["crossings"] = found
    if not found:
        return res
    x0 = float(c.point[name])
    best = min(found, key=lambda f: abs(math.log(f["value"] / x0)) if x0 > 0 else f["value"])
    res.update(
        value=best["value"],
        stderr=best["stderr"],
        plausible=bool(plausible[0] <= best["value"] <= plausible[1]),
    )
    return res


# --- the whole scrutiny of one claim -------------------------------------------------


def _claims_code() -> str:
    h = hashlib.sha256()
    here = os.path.dirname(os.path.abspath(__file__))
    for f in ("registry.py", "_growth.py", "_chaos.py", "scrutiny.py"):
        with open(os.path.join(here, f), "rb") as fh:
            h.update(fh.read())
    return h.hexdigest()[:16]


def _open_of(c: claims.Claim) -> dict | None:
    if c.name == "fig07-sigma2":
        from ._growth import FIG5_S_RANGE, PAPER_SIGMA2

        return dict(target=PAPER_SIGMA2, name="s", lo=0.001, hi=0.1, plausible=FIG5_S_RANGE)
    return None


def scrutinize(
    c: claims.Claim | str,
    *,
    radius: float = RADIUS,
    zero_radius: float = ZERO_RADIUS,
    samples: int = SAMPLES,
    seed: int = 0,
    starts: int = STARTS,
    search: bool = True,
    at: dict | None = None,
    out=None,
    workers: int | None = None,
    command: str = "",
    quiet: bool = True,
    grid: int | None = None,
) -> dict:
    """Scrutinize one claim: its verdict, robustness and, if it fails, where it holds.

    Parameters
    ----------
    c : Claim or str
        The claim or its name (:func:`sleigh_mj.claims.claim_names`).
    radius, zero_radius, samples, seed, starts
        The neighbourhood (:func:`neighbourhood`).
    search : bool
        For a claim that does not hold: the nearest-holding search, the misprint
        hypotheses and (Fig 7) the open parameter's scan.
    grid : int, optional
        Points per axis of the search's charts (:func:`nearest_holding`; 3..64, default
        its own choice): the quick figures' smaller search.
    at : dict, optional
        Evaluate the claim at these parameter values instead of the caption's (the
        command a search result gives); then only the verdict is computed.
    out : str or PathLike, optional
        A ``.json`` file for the result (written atomically); its parts in
        ``out + ".parts"`` make the run resumable, and a finished result made with the
        same arguments (its ``digest``) is returned as it is.
    workers : int, optional
        As :func:`evaluate`.
    command : str
        Stored in the result's ``command``.
    quiet : bool
        No progress bar (it is shown only where stderr is a terminal).

    Returns
    -------
    dict
        ``claim``, ``figure``, ``text``, ``verdict``, ``value``, ``params``, ``robustness``
        (:func:`robustness`'s ``share``, ``stderr``, ``samples``, ``flip_nearest``,
        ``perturbed``, ``half_width``), ``fragile`` (both None with ``at``),
        ``nearest_holding`` (:func:`nearest_holding`, or None), ``hypotheses``
        (``params``, ``change``, ``verdict``, ``value``, ``command``), ``open_parameter``
        (or None), ``settings``, ``digest`` (of the arguments and the claims' code),
        ``command``, ``mujoco_version``, ``seconds``.
    """
    c = claims.claim(c)
    _check(radius, zero_radius, samples, seed, starts)
    _executor.check_workers(workers)
    if at:
        c = _moved(c, at)
    point = dict(c.point)
    if out is not None:
        store.check_out(out, name="out", suffix=".json", what="scrutiny")
    settings = {
        "radius": radius,
        "zero_radius": zero_radius,
        "samples": samples,
        "seed": seed,
        "starts": starts,
        "search": bool(search),
    }
    if grid is not None:
        if isinstance(grid, bool) or not isinstance(grid, int) or not 3 <= grid <= 64:
            raise ArgumentError("grid", f"{{arg}} must be an integer in 3..64, got {grid!r}")
        settings["grid"] = grid
    signature = {"claim": c.name, "point": point, **settings, "claims_code": _claims_code()}
    digest = store.digest_of(signature)
    if out is not None and not at:
        done = _finished(out, digest)
        if done is not None:
            return done
    t0 = time.perf_counter()
    st = (
        store.SweepStore(out, signature, what="scrutiny", part="part{:07d}.json")
        if out is not None
        else store.NoStore()
    )
    first = _moved_point(c, point, at) if at else None
    with st, _io.progress(0, desc=f"scrutinize {c.name}", quiet=quiet) as bar:
        h, v = first or evaluate(c, [point], st=st, base=_PARTS["point"])
        holds0 = bool(h[0])
        res: dict[str, Any] = {
            "claim": c.name,
            "figure": c.figure,
            "text": c.text,
            "verdict": c.verdict(holds0),
            "value": _num(v[0]),
            "params": point,
            "robustness": None,
            "fragile": None,
            "nearest_holding": None,
            "hypotheses": [],
            "open_parameter": None,
        }
        if not at:
            bar.total = math.ceil(samples / CHUNK)
            rob = robustness(
                c,
                radius=radius,
                zero_radius=zero_radius,
                samples=samples,
                seed=seed,
                starts=starts,
                workers=workers,
                holds0=holds0,
                st=st,
                bar=bar,
            )
            res["robustness"] = {k: rob[k] for k in ("share", "stderr", "samples", "flip_nearest")}
            res["robustness"].update(perturbed=rob["perturbed"], half_width=rob["half_width"])
            res["fragile"] = rob["fragile"]
            if search and not holds0:
                _failing(c, res, workers=workers, st=st, bar=bar, grid=grid)
        res["settings"] = settings
        res["digest"] = digest
        res["command"] = command
        res["mujoco_version"] = _io.mujoco_version()
        res["seconds"] = time.perf_counter() - t0
        if out is not None:
            _io.write_json(os.fspath(out), res, indent=1, default=float)
            st.finish()
    return res


def _moved(c: claims.Claim, at: dict) -> claims.Claim:
    """The claim with its point moved to ``at`` (checked: names, then ranges)."""
    point = dict(c.point)
    for n, v in at.items():
        if n not in PARAM_NAMES:
            raise ArgumentError("at", f"{{arg}} names an unknown parameter {n!r}")
        point[n] = float(v)
    try:
        SleighParams(**point)
    except ArgumentError as e:
        raise ArgumentError("at", "{arg}: " + str(e)) from None
    return dataclasses.replace(c, point=point)


def _moved_point(c: claims.Claim, point: dict, at: dict) -> tuple:
    """The claim's test at the moved point; a point where it cannot run (friction that
    needs more steps than the limit, as ``lyapunov`` refuses it) is refused, before any
    file is written."""
    h, v, errs = evaluate(c, [point], with_errors=True)
    if errs[0]:
        raise ArgumentError("at", f"{{arg}} {_at(point, at)}: {errs[0]}")
    return h, v


def _finished(out, digest: str) -> dict | None:
    """The result already in ``out`` if it was made with the same signature."""
    try:
        with open(out, "rb") as f:
            old = json.loads(f.read().decode("utf-8"))
    except (OSError, ValueError):
        return None
    return old if isinstance(old, dict) and old.get("digest") == digest else None


def _confirm_hypotheses(c, hyps, pts, holds, st) -> None:
    """A holding hypothesis of a claim with a confirming run (:attr:`Claim.confirm`) is
    ``reproduced`` only where that run holds too (its ``confirmed``), else its verdict
    says that it held over the shorter run only."""
    if c.confirm is None:
        return
    long = dataclasses.replace(c, test=c.confirm, confirm=None)
    idx = [i for i, ok in enumerate(holds) if ok]
    if not idx:
        return
    lh, lv = evaluate(long, [pts[i] for i in idx], st=st, base=_PARTS["hyp_confirm"])
    for i, ok, val in zip(idx, lh, lv):
        hyps[i]["confirmed"] = bool(ok)
        if ok:
            hyps[i]["value"] = _num(val)
        else:
            hyps[i]["verdict"] = (
                f"{c.verdict(False)} (held over the claim's run, not over one 4 times as long)"
            )


def _failing(c, res, *, workers, st, bar, grid=None) -> None:
    if c.axes:
        res["nearest_holding"] = nearest_holding(
            c, grid=grid, workers=workers, holds0=False, st=st, bar=bar
        )
    hyps = misprints(c)
    pts = [{**c.point, **h["params"]} for h in hyps]
    if pts:
        hh, hv, he = evaluate(c, pts, workers=workers, st=st, base=_PARTS["hyp"], with_errors=True)
        for h, p, ok, val, err in zip(hyps, pts, hh, hv, he):
            verdict = c.verdict(bool(ok)) if err is None else f"undefined: {err}"
            h.update(verdict=verdict, value=_num(val), command=command_at(c, p))
        _confirm_hypotheses(c, hyps, pts, hh, st)
    res["hypotheses"] = hyps
    spec = _open_of(c)
    if spec is not None:
        res["open_parameter"] = open_parameter(c, workers=workers, st=st, **spec)


# --- words -----------------------------------------------------------------------------


def _at(params: dict, names) -> str:
    return ", ".join(f"{n} = {_fmt(params[n])}" for n in names)


def summary(res: dict) -> str:
    """One paragraph for a scrutiny result (the text of ``scrutinize`` and the report's
    cells): the verdict, the robustness, and where a failing claim holds."""
    c = claims.claim(res["claim"]) if res["claim"] in claims.CLAIMS else None
    axes = [a[0] for a in c.axes] if c is not None and c.axes else []
    where = _at(res["params"], axes) if axes else "its caption point"
    parts = [f"{res['claim']}: {res['verdict']} at {where}"]
    rob = res.get("robustness")
    if rob:
        parts.append(robust_text(res))
    nh = res.get("nearest_holding")
    if nh is not None:
        parts.append(holding_text(res))
    hyps = res.get("hypotheses") or []
    if hyps:
        parts.append(hypotheses_text(hyps))
    if res.get("open_parameter"):
        parts.append(open_parameter_text(res["open_parameter"]))
    return "; ".join(parts)


def open_parameter_text(op: dict) -> str:
    """The open parameter's scan in words (:func:`open_parameter`'s result)."""
    if op["value"] is None:
        return f"no {op['name']} in the scan reaches {op['target']:.3g}"
    return (
        f"{op['name']} = {op['value']:.3g} +- {op['stderr']:.2g} gives {op['target']:.3g} "
        f"({'inside' if op['plausible'] else 'outside'} the plausible range "
        f"{op['range'][0]:g}-{op['range'][1]:g})"
    )


def robust_text(res: dict) -> str:
    """The robustness in words: share, error, and whether it is fragile."""
    rob = res["robustness"]
    text = (
        f"same verdict on {rob['share']:.0%} +- {rob['stderr']:.0%} of {rob['samples']} "
        "neighbouring points"
    )
    return text + (" (fragile)" if res.get("fragile") else "")


def holding_text(res: dict) -> str:
    """Where a failing claim holds, in words (or that the search found no such point)."""
    nh = res["nearest_holding"]
    if nh["params"] is None:
        ax = ", ".join(f"{a[0]} {a[1]:g}-{a[2]:g}" for a in nh["chart"]["axes"])
        n = len(nh["chart"]["x"][0])
        if nh.get("confirmed") is False:
            return (
                f"holds on the {n}-point-per-axis chart over {ax}, but at no point of the "
                "segment to the nearest one under a run 4 times as long"
            )
        return f"holds nowhere on the {n}-point-per-axis chart over {ax}"
    names = list(nh["per_parameter"])
    reg = nh["region"]
    bounds = ", ".join(f"{n} {lo:.4g}-{hi:.4g}" for n, (lo, hi) in reg["bounds"].items())
    edge = nh.get("edge") or []
    line = ""
    if len(edge) > 1:
        first, last = edge[0], edge[-1]
        line = (
            f"; the holding region's edge across the chart: {len(edge)} points from "
            f"{_at(first, list(first))} to {_at(last, list(last))}"
        )
    if nh.get("confirmed"):
        un = nh.get("unconfirmed")
        line += "; stable under a run 4 times as long" + (
            f" (nearer, {_at(un, names)} holds only over the shorter run)" if un else ""
        )
    return (
        f"holds from {_at(nh['params'], names)} at distance {nh['distance']:.3g} "
        f"(the nearest point of the region {bounds}, {reg['points']} of {reg['of']} chart "
        f"points; `{nh['command']}`){line}"
    )


def hypotheses_text(hyps: list) -> str:
    """The misprint hypotheses in words: how many hold, and which."""
    good = [h for h in hyps if h.get("verdict") == "reproduced"]
    if not good:
        return f"none of {len(hyps)} misprint hypotheses holds"
    return f"{len(good)} of {len(hyps)} misprint hypotheses hold: " + "; ".join(
        h["change"] for h in good
    )
