"""Robust test points of the chaos comparison, and the reduced model's own sensitivity.

A physical knife edge (:mod:`.knives`) has a small systematic error, and on a chaotic
attractor a small error acts like a small change of the parameters.  Where the attractor
is fragile (Fig 10g sits 0.06 % above a periodic window in ``mu``) such a change moves the
statistics past any fixed target through no fault of the knife.  This module gives the
comparison of :func:`.statistics.validate_statistics` a scale of its own:

* :func:`robust`: the share of a +-1 % Latin-hypercube neighbourhood of the parameters
  (:func:`.scrutiny.neighbourhood`'s rule; parameters that are zero stay zero) that is not
  chaotic, each sample decided by :func:`.chaos.lyapunov_verdicts` (the convergence rule on
  the variational equations of eq 14) after two transients, with the share's one-sided
  95 % binomial upper bound (:func:`share_bound`); a point is robust when the bound is
  below a level (1 %).  Beside it, whether the exponent varies over the chaotic samples by
  less than its sampling error in the comparison (``steady``).
* :func:`band`: the reduced model's statistics (exponent, RMS ``p``, RMS ``q``, the
  random walk's ``sigma**2`` of Fig 7, and the energy distance of the section clouds)
  at ``x (1 +- 1 %)`` of each non-zero parameter, from the comparison's own segment
  starts and lengths, as shifts from the unperturbed values: the spread a +-1 % change
  of one parameter causes, seen through the comparison's sampling noise.
* :func:`response`: the same statistics' slopes per 1 % of each parameter, from long
  runs (the sampling noise small against the slope).
* :func:`equivalent_change`: the smallest change of one parameter whose slopes reproduce
  a knife's shifts (a weighted least-squares fit per parameter, chi-squared against the
  shifts' standard errors).
* :func:`judge` and :func:`knife_verdict`: a knife passes a point when each shift lies
  inside the band and its energy distance is within twice the noise floor, on two
  independent sets of segments (:func:`.statistics.segment_starts`' ``segment_set``),
  which must agree.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

from .. import chaos
from ..errors import ArgumentError
from ..fullbody import statistics as _stats
from ..params import PARAM_NAMES, SleighParams, in_range
from ..reduced import kernels
from ..reduced import model as reduced
from ..runtime import executor as _executor
from ..runtime import io as _io

__all__ = [
    "STATS",
    "REL",
    "TEST_POINTS",
    "robust",
    "share_bound",
    "band",
    "response",
    "equivalent_change",
    "judge",
    "knife_verdict",
    "summary",
    "robust_summary",
]

#: The statistics compared (keys of :func:`.statistics.reduced_statistics`).
STATS = ("lyap", "p_rms", "q_rms", "sigma2")
#: The neighbourhood's and the band's relative change of each parameter.
REL = 0.01
#: chi-squared at which a one-parameter change still reproduces the shifts (95 % for the
#: three degrees of freedom of four statistics less one fitted change).
CHI2_OK = 7.81
#: A knife passes when its energy distance is at most this times the noise floor.
FLOOR_FACTOR = _stats.FLOOR_FACTOR


@dataclass(frozen=True)
class TestPoint:
    """A point of the chaos comparison.

    Attributes
    ----------
    preset : str
        Its :data:`.params.PRESETS` name.
    start : tuple of float
        ``(p0, q0)`` of the reduced transient that finds the attractor.
    note : str
        Why this point.
    """

    preset: str
    start: tuple[float, float]
    note: str


#: The knife verdicts' test points, each with :func:`robust`'s measured non-chaotic share
#: of its +-1 % neighbourhood (300 samples, seed 0; the knives guide's table).
TEST_POINTS = {
    "knife8": TestPoint(
        "knife8",
        (0.5, 0.0),
        "the friction point on the Fig 8 chart near Fig 10g: 4 of 300 samples not chaotic "
        "(1.3 %, bound 3.0 %): not robust at 1 %",
    ),
    "fig11a": TestPoint(
        "fig11a", (5.0, 0.0), "Fig 11a: frictionless, fat attractor; 4 of 300 not chaotic"
    ),
    "fig11c": TestPoint(
        "fig11c",
        (5.0, 0.0),
        "Fig 11c: frictionless, thin attractor; 0 of 300 not chaotic (bound 0.99 %): robust",
    ),
    "fig10g": TestPoint(
        "fig10g", (0.5, 0.0), "Fig 10g: the paper's panel, fragile; 19 of 300 not chaotic"
    ),
}


def _check_rel(rel: float, name: str = "rel") -> float:
    if not (isinstance(rel, (int, float)) and 0 < rel <= 0.1):
        raise ArgumentError(name, f"{{arg}} must satisfy 0 < {{arg}} <= 0.1, got {rel!r}")
    return float(rel)


def _perturbed(
    params: SleighParams, rel: float, fractions=(1.0,)
) -> list[tuple[str, float, SleighParams]]:
    """``(name, sign, params)`` for each non-zero parameter at ``x (1 + sign f rel)``, ``f``
    in ``fractions`` (``sign`` is then ``+-f``; a change that leaves a parameter's range is
    left out)."""
    base = params.as_dict()
    out = []
    for n in PARAM_NAMES:
        if base[n] == 0:
            continue
        for f in fractions:
            for sign in (-f, f):
                v = base[n] * (1 + sign * rel)
                if in_range(n, v):
                    out.append((n, sign, SleighParams(**dict(base, **{n: v}))))
    return out


#: The band's changes, in units of ``rel``: both sides of each parameter at half and at the
#: whole ``rel`` (a response that is not monotonic can be largest inside the interval).
BAND_FRACTIONS = (0.5, 1.0)


@dataclass(frozen=True)
class _ExponentTask:
    """A chunk of :func:`robust`'s samples: each sample's verdict after two transients."""

    packed: np.ndarray  # (9, B)
    p0: float
    q0: float
    transient: int
    periods: int

    def __call__(self) -> dict:
        B = self.packed.shape[1]
        # first transient, then the averaged periods; the second transient is the first's
        # plus those periods, and the same periods again from there
        a = chaos.lyapunov_verdicts(
            self.packed,
            np.full(B, self.p0),
            np.full(B, self.q0),
            transient=self.transient,
            periods=self.periods,
        )
        b = chaos.lyapunov_verdicts(self.packed, a["p"], a["q"], transient=50, periods=self.periods)
        tails, alive = reduced.poincare_batch(
            self.packed, b["p"], b["q"], periods=chaos.CLASSIFY_TAIL - 1
        )
        esc = ~(b["alive"] & alive)
        codes = [
            chaos.classify_batch(tails, r["exponents"], esc | ~r["alive"], r["verdict"])
            for r in (a, b)
        ]
        return {
            "exponents": a["exponents"][0],
            "stderr": a["stderr"][0],
            "L1": np.vstack([a["L1"], b["L1"]]),
            "L1_stderr": np.vstack([a["L1_stderr"], b["L1_stderr"]]),
            "codes": np.vstack(codes),
            "end": np.vstack([b["p"], b["q"]]),
        }


def _run(task):
    return task()


#: :func:`robust`'s one-sided confidence of the non-chaotic share's upper bound.
CONFIDENCE = 0.95
#: :func:`robust`'s default level: a point is robust when the upper bound of its
#: neighbourhood's non-chaotic share is below it.
LEVEL = 0.01
#: :func:`robust`'s samples: zero non-chaotic samples of 300 bound the share by 0.99 %
#: (``1 - 0.05**(1/300)``), so the default can resolve :data:`LEVEL`.
SAMPLES = 300
#: Periods averaged by each sample's verdicts, after each of the two transients.
ROBUST_PERIODS = 2000
#: Longest cycle :func:`robust` looks for at a non-chaotic sample (a weakly contracting
#: orbit of the friction chart can be a cycle of period 18 or 21, beyond the charts' 16).
WINDOW_MAX_PERIOD = 512


def _period(prm: SleighParams, p: float, q: float) -> int:
    """The period of the cycle at ``(p, q)`` (up to :data:`WINDOW_MAX_PERIOD`), 0 if none."""
    pts = reduced.poincare_map(prm, p, q, 2 * WINDOW_MAX_PERIOD + 1, on_escape="truncate")
    if len(pts) < 2 * WINDOW_MAX_PERIOD + 2:
        return 0
    return chaos.classify(pts, max_period=WINDOW_MAX_PERIOD).period


def share_bound(k: int, n: int, *, confidence: float = CONFIDENCE) -> float:
    """One-sided upper confidence bound of a binomial share: ``k`` of ``n`` samples.

    The exact (Clopper-Pearson) bound: the share ``p`` at which ``P(X <= k) = 1 -
    confidence`` for ``X ~ Binomial(n, p)``, i.e. the ``confidence`` quantile of
    ``Beta(k + 1, n - k)``; ``1 - (1 - confidence)**(1/n)`` (about ``3/n`` at 95 %) for
    ``k = 0``, and 1 for ``k = n``.

    Parameters
    ----------
    k : int
        The samples counted.
    n : int
        The samples in all.
    confidence : float
        The bound's one-sided confidence.

    Returns
    -------
    float
        The upper bound of the share.

    Raises
    ------
    ArgumentError
        Unless ``0 <= k <= n``, ``n >= 1`` and ``0 < confidence < 1``.
    """
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
        raise ArgumentError("n", f"{{arg}} must be an integer >= 1, got {n!r}")
    if isinstance(k, bool) or not isinstance(k, int | np.integer) or not 0 <= k <= n:
        raise ArgumentError("k", f"{{arg}} must be an integer in 0..n = {n}, got {k!r}")
    if not (isinstance(confidence, int | float) and 0 < confidence < 1):
        raise ArgumentError(
            "confidence", f"{{arg}} must satisfy 0 < confidence < 1, got {confidence!r}"
        )
    if k == n:
        return 1.0
    from scipy.stats import beta

    return float(beta.ppf(confidence, k + 1, n - k))


def _check_level(level) -> float:
    if not (isinstance(level, int | float) and math.isfinite(level) and 0 < level < 1):
        raise ArgumentError("level", f"{{arg}} must satisfy 0 < level < 1, got {level!r}")
    return float(level)


def robust(
    params: SleighParams,
    *,
    start: tuple[float, float],
    radius: float = REL,
    samples: int = SAMPLES,
    seed: int = 0,
    periods: int = ROBUST_PERIODS,
    transient: int = 1000,
    level: float = LEVEL,
    test_periods: int = 2000,
    segments: int = _stats.SEGMENTS,
    workers: int | None = None,
    scheduler: str | None = None,
) -> dict:
    """How much of a point's neighbourhood is not chaotic, with its confidence.

    Each of ``samples`` Latin-hypercube samples of the ``+-radius`` box
    (:func:`.scrutiny.neighbourhood`, uniform: every stratum of every parameter once;
    parameters that are zero stay zero) runs from ``start``: ``transient`` periods, then
    :func:`.chaos.lyapunov_verdicts` over ``periods`` (the convergence rule, checked over
    4 times as long where it is near zero), then 50 + ``periods`` more, the second
    transient (``transient + periods``) checked the same way.  A sample is chaotic only
    where both verdicts are a converged chaos (a chaotic transient that ends within the
    second transient is not); otherwise it is non-chaotic: a cycle, a contracting or
    quasi-periodic orbit, an undecided exponent, or an escape, and its cycle, if it is
    one, is looked for up to period :data:`WINDOW_MAX_PERIOD` (a periodic window's period
    and parameters are reported).  The share of non-chaotic samples bounds
    the box's non-chaotic volume by :func:`share_bound` (one-sided 95 %); the point is
    *robust* when that bound is below ``level``.

    The same is reported at each non-zero parameter's two extremes (``x (1 +- radius)``,
    not counted in the share: they are not uniform samples), and the spread of the
    exponent over the samples against its sampling error in the comparison
    (:func:`.statistics.reduced_statistics` over ``segments`` segments of
    ``test_periods``): ``steady``.

    Parameters
    ----------
    params : SleighParams
    start : (float, float)
        ``(p0, q0)`` of every sample's transient.
    radius : float
        Relative half-width of the neighbourhood (``0 < radius <= 0.1``).
    samples, seed : int
        The Latin hypercube (:func:`.scrutiny.neighbourhood`).
    periods, transient : int
        Each verdict's periods, and the first transient.
    level : float
        Robust when the bound is below it (``0 < level < 1``, default 1 %).
    test_periods, segments : int
        The comparison whose sampling error the spread is held against.
    workers : int, optional
        Processes (default: all cores); the numbers do not depend on it.
    scheduler : str, optional
        Run the chunks on a Dask cluster (see :func:`.executor.executor`).

    Returns
    -------
    dict
        ``samples`` (n), ``nonchaotic`` (count), ``nonchaotic_share``,
        ``nonchaotic_upper95`` (:func:`share_bound`), ``level``, ``robust`` (bound <
        level), ``periodic`` (the non-chaotic samples that are cycles, up to period
        :data:`WINDOW_MAX_PERIOD`: ``params``, ``period``, ``L1``, ``sample``),
        ``nonchaotic_samples`` (every non-chaotic one: ``params``, ``regime`` after each
        transient, ``L1`` after each, ``period`` or 0), ``undecided`` (count),
        ``transients`` (the two lengths), ``periods``, ``axes`` and ``axes_regimes`` (the
        extremes and their regimes), ``exponent``, ``exponent_stderr`` (the point's),
        ``exponents``, ``stderr`` (samples + 2 d, after the first transient), ``min``,
        ``spread`` (the exponent's standard deviation over the chaotic samples less in
        quadrature their mean standard error; ``spread_raw`` without), ``range``, ``test_stderr``, ``steady``
        (``spread < test_stderr``), ``perturbed``, ``radius``, ``seed``, ``confidence``.
    """
    from . import registry as claims
    from . import scrutiny

    radius = _check_rel(radius, "radius")
    level = _check_level(level)
    periods = kernels.check_count(periods, 8, "periods")
    transient = kernels.check_count(transient, 0, "transient")
    segments = kernels.check_count(segments, 2, "segments")
    test_periods = kernels.check_count(test_periods, 4 * segments, "test_periods")
    p0, q0 = (float(v) for v in start)
    base = params.as_dict()
    zero = tuple(n for n in PARAM_NAMES if base[n] == 0)
    c = claims.Claim(
        name="robust",
        figure="",
        text="",
        point=base,
        test=_noop_test,
        fixed=zero,
        start=(p0, q0),
    )
    nb = scrutiny.neighbourhood(c, radius=radius, samples=samples, seed=seed, starts=1)
    axes = _perturbed(params, radius)  # the one-parameter extremes, beside the hypercube
    prms = [params] + [SleighParams(**p) for p in nb["points"]] + [a[2] for a in axes]
    packed = kernels.pack_batch(prms)
    # fixed chunks (not one per worker): the numbers do not depend on the workers
    cols = [np.arange(i, min(i + 32, len(prms))) for i in range(0, len(prms), 32)]
    tasks = {
        i: _ExponentTask(packed[:, c_], p0, q0, int(transient), int(periods))
        for i, c_ in enumerate(cols)
    }
    got: dict = {}
    _executor.check_scheduler(scheduler)
    with _executor.executor(workers=workers, scheduler=scheduler) as ex:
        _executor.run_chunks(ex, _run, tasks, lambda i, r: got.__setitem__(i, r))

    def cat(k, axis=0):
        return np.concatenate([got[i][k] for i in range(len(cols))], axis=axis)

    E, SE, L, codes = cat("exponents"), cat("stderr"), cat("L1", 1), cat("codes", 1)
    end = cat("end", 1)
    chaotic = (codes == chaos.REGIMES["chaotic"]).all(axis=0)
    test = _on_segments(params, p0, q0, test_periods, segments, 200, 20, 0)[0](params)
    hyp = np.arange(1, samples + 1)
    non = hyp[~chaotic[hyp]]
    k = int(non.size)
    periodic, nonchaotic = [], []
    for i in non:
        regs = [chaos.REGIME_NAMES[int(v)] for v in codes[:, i]]
        row = {"sample": int(i - 1), "params": prms[i].as_dict(), "regime": regs, "L1": L[:, i]}
        nonchaotic.append(row)
        period = _period(prms[i], float(end[0, i]), float(end[1, i]))
        row["period"] = period
        if period:
            periodic.append({**row, "period": period, "L1": float(L[-1, i])})
    e, se = E[1:], SE[1:]
    # over the chaotic samples (a window's negative exponents are counted in the share),
    # less their own sampling noise: the spread the parameters cause to the chaos
    ch = chaotic[hyp]
    raw = float(e[:samples][ch].std(ddof=1)) if ch.sum() > 1 else math.nan
    spread = math.sqrt(max(raw**2 - float(np.mean(se[:samples][ch] ** 2)), 0.0))
    bound = share_bound(k, samples)
    undecided = int((codes[:, hyp] == chaos.REGIMES["undecided"]).any(axis=0).sum())
    return {
        "samples": int(samples),
        "nonchaotic": k,
        "nonchaotic_share": k / samples,
        "nonchaotic_upper95": bound,
        "level": level,
        "confidence": CONFIDENCE,
        "robust": bound < level,
        "periodic": periodic,
        "nonchaotic_samples": nonchaotic,
        "undecided": undecided,
        "transients": [int(transient), int(transient) + int(periods) + 50],
        "periods": int(periods),
        "point_regime": [chaos.REGIME_NAMES[int(v)] for v in codes[:, 0]],
        "axes": [(n, sign) for n, sign, _ in axes],
        "axes_regimes": [
            [chaos.REGIME_NAMES[int(v)] for v in codes[:, samples + 1 + j]]
            for j in range(len(axes))
        ],
        "exponent": float(E[0]),
        "exponent_stderr": float(SE[0]),
        "exponents": e,
        "stderr": se,
        "min": float(e.min()),
        "spread": spread,
        "spread_raw": raw,
        "range": float(e.max() - e.min()),
        "test_stderr": test["lyap_stderr"],
        "steady": spread < test["lyap_stderr"],
        "perturbed": nb["perturbed"],
        "radius": radius,
        "seed": seed,
    }


def _noop_test(prms, starts):  # robust() only draws the neighbourhood of a claim
    raise NotImplementedError  # pragma: no cover


def _on_segments(params, p0, q0, periods, segments, transient, window, segment_set):
    """The comparison's segments (:func:`.statistics.segment_starts` of ``params``):
    ``(on, periods a segment)``, ``on(prm)`` the reduced statistics of ``prm`` on them."""
    per_seg = int(periods) // int(segments)
    starts = _stats.segment_starts(
        params,
        p0,
        q0,
        transient=transient,
        segments=segments,
        length=per_seg,
        segment_set=segment_set,
    )[:segments]
    return (lambda prm: _stats.reduced_statistics(prm, starts, per_seg, window=window)), per_seg


def _row(st: dict, nominal: dict) -> dict:
    return {k: float(st[k] - nominal[k]) for k in STATS}


def band(
    params: SleighParams,
    *,
    p0: float = 0.5,
    q0: float = 0.0,
    periods: int = 2000,
    transient: int = 200,
    segments: int = _stats.SEGMENTS,
    window: int = 20,
    segment_set: int = 0,
    rel: float = REL,
) -> dict:
    """The reduced model's own spread under changes of each parameter by +-``rel`` and
    +-``rel``/2 (:data:`BAND_FRACTIONS`).

    The segments are :func:`.statistics.validate_statistics`' (the same starts and
    lengths for the same arguments), so the band holds the comparison's sampling noise as
    a knife's shift does.

    Parameters
    ----------
    params : SleighParams
    p0, q0 : float
        Start of the reduced transient that finds the attractor.
    periods : int
        Periods in all, split over ``segments`` (each ``periods // segments``).
    transient : int
        Periods of the reduced model before the first segment.
    segments : int
        Segments.
    window : int
        Periods per random-walk window.
    segment_set : int
        Which set of segment starts (:func:`.statistics.segment_starts`).
    rel : float
        The relative change, ``0 < rel <= 0.1``.

    Returns
    -------
    dict
        ``nominal`` (the unperturbed statistics, :data:`STATS`),
        ``shifts`` (list of ``{"param", "sign", STATS..., "energy_distance"}``; ``sign`` is
        the change in units of ``rel``: +-0.5 and +-1), ``band``
        (per statistic the largest ``|shift|``, and the largest energy distance),
        ``rel``, ``periods``, ``segments``, ``segment_set``.
    """
    rel = _check_rel(rel)
    on, per_seg = _on_segments(params, p0, q0, periods, segments, transient, window, segment_set)
    nom = on(params)
    rows = []
    for n, sign, prm in _perturbed(params, rel, BAND_FRACTIONS):
        st = on(prm)
        r = {"param": n, "sign": sign, **_row(st, nom)}
        r["energy_distance"] = _stats.energy_distance(st["cloud"], nom["cloud"], nom["scale"])
        rows.append(r)
    keys = (*STATS, "energy_distance")
    return {
        "nominal": {k: nom[k] for k in STATS},
        "shifts": rows,
        "band": {k: max(abs(r[k]) for r in rows) for k in keys},
        "rel": rel,
        "periods": per_seg * int(segments),
        "segments": int(segments),
        "segment_set": int(segment_set),
    }


#: :func:`knife_verdict`'s response runs this many times the comparison's periods.
RESPONSE_FACTOR = 16
#: The changes (in units of ``rel``) at which :func:`response` runs each parameter.
RESPONSE_STEPS = (-1.0, -0.5, 0.0, 0.5, 1.0)


def response(
    params: SleighParams,
    *,
    p0: float = 0.5,
    q0: float = 0.0,
    periods: int = 32000,
    segments: int = 16,
    transient: int = 200,
    window: int = 20,
    rel: float = REL,
) -> dict:
    """Slopes of the statistics per 1 % change of each non-zero parameter.

    Each parameter runs at ``x (1 + t rel)`` for ``t`` in :data:`RESPONSE_STEPS` (long
    runs from common starts); the slope is the least-squares line through them, and the
    ``roughness`` the scatter about it (a chaotic attractor's statistics are not smooth
    in the parameters: this scatter, not only the sampling error, limits how well a shift
    names a parameter).

    Parameters
    ----------
    params : SleighParams
    p0, q0 : float
        Start of the reduced transient that finds the attractor.
    periods : int
        Periods of each run in all, split over ``segments`` (segment set 0 of
        :func:`.statistics.segment_starts`, common to every run).
    segments : int
        Segments of each run.
    transient : int
        Periods of the reduced model before the first segment.
    window : int
        Periods per random-walk window.
    rel : float
        The relative change at ``t = 1``, ``0 < rel <= 0.1``.

    Returns
    -------
    dict
        ``slopes`` and ``roughness``: ``{param: {stat: ...}}`` (slope per 1 %; scatter in
        the statistic's units); ``values``: ``{param: {"percent": [...], stat: [...]}}``
        the statistics at each change; ``monotonic``: ``{param: {stat: bool}}`` (False
        where the statistic rises and falls along the parameter, each step by more than
        :data:`MONOTONIC_Z` errors: ``+-1 %`` can then both lower it); ``stderr``: the
        unperturbed run's standard errors (``{stat: ...}``); ``nominal``.
    """
    rel = _check_rel(rel)
    on, _ = _on_segments(params, p0, q0, periods, segments, transient, window, 0)
    nom = on(params)
    base = params.as_dict()
    slopes: dict = {}
    rough: dict = {}
    values: dict = {}
    mono: dict = {}
    for n in PARAM_NAMES:
        if base[n] == 0:
            continue
        ts, ys = [], []
        for t in RESPONSE_STEPS:
            v = base[n] * (1 + t * rel)
            if not in_range(n, v):
                continue
            st = nom if t == 0 else on(SleighParams(**dict(base, **{n: v})))
            ts.append(100 * t * rel)
            ys.append([st[k] for k in STATS])
        if len(ts) < 3:
            continue
        T, Y = np.array(ts), np.array(ys)
        A = np.column_stack([np.ones_like(T), T])
        coef, *_ = np.linalg.lstsq(A, Y, rcond=None)
        res = Y - A @ coef
        sd = np.sqrt((res**2).sum(axis=0) / (len(T) - 2))
        slopes[n] = {k: float(coef[1, i]) for i, k in enumerate(STATS)}
        rough[n] = {k: float(sd[i]) for i, k in enumerate(STATS)}
        values[n] = {"percent": T.tolist(), **{k: Y[:, i].tolist() for i, k in enumerate(STATS)}}
        mono[n] = {
            k: _monotonic(Y[:, i], MONOTONIC_Z * math.sqrt(2) * nom[f"{k}_stderr"])
            for i, k in enumerate(STATS)
        }
    return {
        "slopes": slopes,
        "roughness": rough,
        "values": values,
        "monotonic": mono,
        "stderr": {k: nom[f"{k}_stderr"] for k in STATS},
        "nominal": {k: nom[k] for k in STATS},
    }


#: Two successive changes of a statistic along a parameter are of opposite sign (the
#: response is not monotonic) when both exceed this many of their errors.
MONOTONIC_Z = 2.0


def _monotonic(y, tol: float) -> bool:
    """``y`` (at increasing changes) never rises and falls by more than ``tol`` each."""
    d = np.diff(np.asarray(y, float))
    if not math.isfinite(tol):
        tol = 0.0
    return not ((d > tol).any() and (d < -tol).any())


def equivalent_change(
    shift: dict,
    error: dict,
    slopes: dict,
    roughness: dict | None = None,
    monotonic: dict | None = None,
) -> dict:
    """The smallest change of one parameter that reproduces a knife's shifts.

    For each parameter the change ``d`` (in %) minimising
    ``chi2 = sum_k ((shift_k - d * slope_k) / e_k)**2`` over :data:`STATS`, with
    ``e_k**2 = error_k**2 + roughness_k**2``; among the
    parameters whose ``chi2 <= CHI2_OK`` the one with the smallest ``|d|``, otherwise the
    one with the smallest ``chi2`` (``reproduces`` False).

    Parameters
    ----------
    shift, error : dict
        Per statistic of :data:`STATS`: the knife's shift from the reduced model and its
        standard error.
    slopes, roughness, monotonic : dict
        :func:`response`'s ``slopes``, ``roughness`` (none: smooth) and ``monotonic``
        (none: not checked).

    Returns
    -------
    dict
        ``param``, ``percent`` (the change), ``percent_stderr``, ``chi2``, ``reproduces``,
        ``unique`` (one parameter reproduces and its response is monotonic: only then is
        the change one number), ``reproducing`` (the parameters with ``chi2 <= CHI2_OK``),
        ``range`` (their changes' smallest and largest, or None), ``not_monotonic`` (those
        of them, or the best, whose response is not monotonic in some statistic), and
        ``fits``: every parameter's ``{"percent", "percent_stderr", "chi2"}``.
    """
    s = np.array([shift[k] for k in STATS], float)
    e = np.array([error[k] for k in STATS], float)
    if not (np.isfinite(s).all() and np.isfinite(e).all() and (e > 0).all()):
        raise ValueError("shift and error must be finite and the errors positive")
    fits = {}
    for n, sl in slopes.items():
        g = np.array([sl[k] for k in STATS], float)
        r = np.array([(roughness or {}).get(n, {}).get(k, 0.0) for k in STATS], float)
        w = 1.0 / (e**2 + r**2)
        gg = float((w * g * g).sum())
        d = float((w * g * s).sum()) / gg if gg > 0 else 0.0
        fits[n] = {
            "percent": d,
            "percent_stderr": 1 / math.sqrt(gg) if gg > 0 else math.inf,
            "chi2": float((w * (s - d * g) ** 2).sum()),
        }
    ok = [n for n in fits if fits[n]["chi2"] <= CHI2_OK]
    best = (
        min(ok, key=lambda n: abs(fits[n]["percent"]))
        if ok
        else min(fits, key=lambda n: fits[n]["chi2"])
    )
    # a single number only where one parameter reproduces the shifts and its response is
    # monotonic in every statistic; otherwise the range of the changes that reproduce
    bent = sorted(n for n in (ok or [best]) if monotonic and not all(monotonic.get(n, {}).values()))
    unique = len(ok) == 1 and not bent
    span = [fits[n]["percent"] for n in ok]
    return {
        "param": best,
        **fits[best],
        "reproduces": bool(ok),
        "unique": unique,
        "reproducing": sorted(ok),
        "range": [min(span), max(span)] if span else None,
        "not_monotonic": bent,
        "fits": fits,
    }


def _shift_and_error(stats: dict) -> tuple[dict, dict]:
    """A :func:`.statistics.validate_statistics` result's shifts and their errors (its
    JSON, :meth:`.statistics.Statistics.to_dict`)."""
    shift, err = {}, {}
    for k in STATS:
        shift[k] = float(stats[f"{k}_fullbody"] - stats[f"{k}_reduced"])
        se = (stats[f"{k}_{e}_stderr"] for e in ("fullbody", "reduced"))
        err[k] = float(math.hypot(*(math.nan if v is None else v for v in se)))
    return shift, err


def judge(stats: dict, bnd: dict) -> dict:
    """One segment set's verdict: each shift inside the band, the energy distance within
    :data:`FLOOR_FACTOR` times the floor.

    Parameters
    ----------
    stats : dict
        :func:`.statistics.validate_statistics`' result as its JSON (``to_dict()``, or
        the file a verdict's set was saved to).
    bnd : dict
        :func:`band` of the same point and segments.

    Returns
    -------
    dict
        ``shift``, ``error`` and ``inside`` (per statistic), ``band``, ``energy_distance``,
        ``energy_distance_floor``, ``energy_ok``, ``passes``.
    """
    if stats["segment_set"] != bnd["segment_set"] or stats["periods"] != bnd["periods"]:
        raise ValueError("the band must come from the same segments as the statistics")
    shift, err = _shift_and_error(stats)
    inside = {k: abs(shift[k]) <= bnd["band"][k] for k in STATS}
    energy_ok = stats["energy_distance"] <= FLOOR_FACTOR * stats["energy_distance_floor"]
    return {
        "shift": shift,
        "error": err,
        "inside": inside,
        "band": bnd["band"],
        "energy_distance": stats["energy_distance"],
        "energy_distance_floor": stats["energy_distance_floor"],
        "energy_ok": bool(energy_ok),
        "passes": bool(all(inside.values()) and energy_ok),
    }


def knife_verdict(
    params: SleighParams,
    *,
    knife: str,
    knife_k: float | None = None,
    drive: str | None = None,
    settings: dict | None = None,
    steps_per_period: int | None = None,
    p0: float = 0.5,
    q0: float = 0.0,
    periods: int = 2000,
    transient: int = 200,
    sets: int = 2,
    workers: int | None = None,
    scheduler: str | None = None,
    out: str | None = None,
    quiet: bool = True,
    command: str = "",
) -> dict:
    """A knife at a point, against the reduced model's own sensitivity.

    Runs :func:`.statistics.validate_statistics` on ``sets`` independent segment sets, the
    :func:`band` of each, and the :func:`equivalent_change` of the sets' mean shift (the
    :func:`response` over :data:`RESPONSE_FACTOR` times ``periods``).

    Parameters
    ----------
    params : SleighParams
    knife, knife_k, drive, settings, p0, q0, periods, transient, workers, scheduler
        As :func:`.statistics.validate_statistics`.
    steps_per_period : int, optional
        Default: set 0's automatic choice, then the same for every set.
    sets : int
        Independent segment sets (``segment_set`` 0 .. sets - 1).
    out : str, optional
        A ``.json`` result; each set's statistics are written beside it
        (``out[:-5] + f".set{j}.json"``).  Resumable: the finished sets and the running
        set's segments are kept in ``out + ".parts/"`` (:class:`.store.SweepStore`, under
        a digest of every argument: another study into an unfinished ``out`` is refused
        with one line naming ``out``).
    quiet : bool
        No progress bars (as :func:`.statistics.validate_statistics`).
    command : str
        The command line, recorded with each run and in the result.

    Returns
    -------
    dict
        ``sets`` (each :func:`judge`'s dict and its ``statistics``), ``agree`` (the sets'
        verdicts agree), ``passes`` (every set passes), ``shift`` and ``error`` (the sets'
        mean shift and its error), ``equivalent`` (:func:`equivalent_change`),
        ``response``, ``knife``, ``knife_k``, ``knife_settings``, ``steps_per_period``,
        ``params``, ``command``, ``mujoco_version``.
    """
    from ..runtime import store

    sets = kernels.check_count(sets, 1, "sets")
    least = 3 * _stats.SEGMENTS  # each segment's sigma**2 needs 3 random-walk windows
    if kernels.check_count(periods, 1, "periods") < least:
        raise ArgumentError(
            "periods",
            f"{{arg}} must be at least {least} for a verdict (3 periods, the fewest random-walk "
            f"windows a sigma**2 needs, in each of {_stats.SEGMENTS} segments), got {periods}",
        )
    path = None if out is None else store.check_out(out, suffix=".json", what="verdict")
    # the verdict keeps its finished sets in its own parts folder, under a digest of all
    # its arguments: a foreign study into an unfinished ``out`` (a plain statistics run,
    # another knife) is refused before any work, and a finished set is not run again
    vst: store.SweepStore | store.NoStore = store.NoStore()
    if path is not None:
        import mujoco

        vst = store.SweepStore(
            path,
            {
                "command": "validate --statistics --sensitivity",
                "params": params.as_dict(),
                "p0": float(p0),
                "q0": float(q0),
                "periods": int(periods),
                "transient": int(transient),
                "steps_per_period": steps_per_period,
                "sets": sets,
                "knife": knife,
                "knife_k": knife_k,
                "drive": drive,
                "settings": settings,
                "mujoco": mujoco.__version__,
            },
            what="verdict",
            part="set{:d}.json",
        )
    judged = []
    with vst:
        finished = vst.done(sets, _check_set)
        for j in range(sets):
            st = finished.get(j)
            if st is None:
                st = _jsonable(
                    _stats.validate_statistics(
                        params,
                        p0=p0,
                        q0=q0,
                        periods=periods,
                        transient=transient,
                        steps_per_period=steps_per_period,
                        segment_set=j,
                        workers=workers,
                        scheduler=scheduler,
                        knife=knife,
                        knife_k=knife_k,
                        drive=drive,
                        settings=settings,
                        quiet=quiet,
                        out=None
                        if path is None
                        else os.path.join(path + ".parts", f"statistics{j}.json"),
                        command=command,
                    ).to_dict()
                )
                vst.save(j, st)
            steps_per_period = st["steps_per_period"]
            bnd = band(params, p0=p0, q0=q0, periods=periods, transient=transient, segment_set=j)
            judged.append({**judge(st, bnd), "statistics": st})
    resp = response(params, p0=p0, q0=q0, periods=RESPONSE_FACTOR * periods, transient=transient)
    shift = {k: float(np.mean([s["shift"][k] for s in judged])) for k in STATS}
    err = {k: float(np.sqrt(np.mean([s["error"][k] ** 2 for s in judged]) / sets)) for k in STATS}
    res = {
        "sets": judged,
        "agree": len({s["passes"] for s in judged}) == 1,
        "passes": all(s["passes"] for s in judged),
        "shift": shift,
        "error": err,
        "equivalent": equivalent_change(
            shift, err, resp["slopes"], resp["roughness"], resp["monotonic"]
        ),
        "response": resp,
        "knife": knife,
        "knife_k": knife_k,
        "knife_settings": judged[0]["statistics"]["knife_settings"],
        "steps_per_period": int(judged[0]["statistics"]["steps_per_period"]),
        "params": params.as_dict(),
        "command": command,
        "mujoco_version": _io.mujoco_version(),
    }
    if path is not None:
        for j, s in enumerate(judged):  # each set's statistics beside the verdict
            _io.write_json(f"{path[:-5]}.set{j}.json", s["statistics"], default=_io.plain)
        _io.write_json(path, res, default=_io.plain)
        vst.finish()
    return res


def _jsonable(d: dict) -> dict:
    """``d`` as its JSON file holds it (arrays as lists), so that a set read back from the
    verdict's parts is the set as it was computed."""
    import json

    return json.loads(json.dumps(d, default=_io.plain))


def _check_set(i, part) -> None:
    missing = [k for k in ("steps_per_period", "segment_set", "energy_distance") if k not in part]
    if missing or part["segment_set"] != i:
        raise ValueError(f"not set {i}'s statistics (missing {missing or 'its segment_set'})")


_LABELS = {"lyap": "exponent", "p_rms": "RMS p", "q_rms": "RMS q", "sigma2": "sigma^2"}


def robust_summary(r: dict) -> str:
    """A short human-readable report of :func:`robust`.

    Parameters
    ----------
    r : dict
        :func:`robust`'s result.

    Returns
    -------
    str
        Lines: the verdict and the share, the point and the spread, then each periodic
        window, each other non-chaotic sample and each extreme that does not end chaotic.
    """
    n, k = r["samples"], r["nonchaotic"]
    verdict = "robust" if r["robust"] else "not robust"
    rows = [
        f"{verdict} at level {r['level']:.2%}: {k} of {n} samples of the +-{r['radius']:.0%} "
        f"neighbourhood not chaotic ({r['nonchaotic_share']:.2%}; one-sided "
        f"{r['confidence']:.0%} upper bound {r['nonchaotic_upper95']:.2%}), each decided by "
        f"the convergence rule after transients of {r['transients'][0]} and "
        f"{r['transients'][1]} periods ({r['periods']} periods each; Latin hypercube, seed "
        f"{r['seed']})",
        f"  the point: {' then '.join(r['point_regime'])}, exponent {r['exponent']:.4g} "
        f"+- {r['exponent_stderr']:.2g}; over the samples min {r['min']:.4g}, spread "
        f"{r['spread']:.3g} ("
        + ("below" if r["steady"] else "above")
        + f" its sampling error {r['test_stderr']:.3g} in the comparison)",
    ]
    for p in r["periodic"]:
        at = ", ".join(f"{n} {p['params'][n]:.6g}" for n in r["perturbed"])
        rows.append(f"  period-{p['period']} window: {at} (L1 {p['L1']:.3g})")
    cycles = {p["sample"] for p in r["periodic"]}
    others = [x for x in r["nonchaotic_samples"] if x["sample"] not in cycles]
    for x in others:
        at = ", ".join(f"{n} {x['params'][n]:.6g}" for n in r["perturbed"])
        rows.append(f"  {' then '.join(x['regime'])}: {at}")
    bad = [(a, g) for a, g in zip(r["axes"], r["axes_regimes"]) if "chaotic" not in g[-1:]]
    for (name, sign), g in bad:
        rows.append(
            f"  {name} x (1 {'+' if sign > 0 else '-'} {r['radius']:.0%}): {' then '.join(g)}"
            " (an extreme, not counted in the share)"
        )
    return "\n".join(rows)


def summary(res: dict) -> str:
    """A short human-readable report of :func:`knife_verdict`.

    Parameters
    ----------
    res : dict
        :func:`knife_verdict`'s result.

    Returns
    -------
    str
        Lines: the verdict, each set's shifts against the band and its energy distance,
        and the equivalent parameter change.
    """
    rows = [
        f"{res['knife']} at {res['steps_per_period']} steps a period: "
        + ("passes" if res["passes"] else "fails")
        + f" against the reduced model's +-{REL:.0%} band on {len(res['sets'])} segment sets"
        + ("" if res["agree"] else " (the sets disagree: no pass reported)")
    ]
    for j, s in enumerate(res["sets"]):
        cells = ", ".join(
            f"{_LABELS[k]} {s['shift'][k]:+.3g} ({'in' if s['inside'][k] else 'OUT'} "
            f"+-{s['band'][k]:.3g})"
            for k in STATS
        )
        rows.append(
            f"  set {j}: {cells}; energy distance {s['energy_distance']:.3g} "
            f"(floor {s['energy_distance_floor']:.3g}, "
            f"{'ok' if s['energy_ok'] else 'OVER'} 2x)"
        )
    eq = res["equivalent"]
    if eq.get("unique", True) or not eq["reproduces"]:
        rows.append(
            f"  equivalent parameter change: {eq['param']} {eq['percent']:+.2f} % "
            f"+- {eq['percent_stderr']:.2f} (chi2 {eq['chi2']:.2f}"
            + (
                ""
                if eq["reproduces"]
                else f"; no one-parameter change reproduces it within {CHI2_OK}"
            )
            + ")"
        )
    else:
        each = ", ".join(f"{n} {eq['fits'][n]['percent']:+.2f} %" for n in eq["reproducing"])
        bent = eq.get("not_monotonic") or []
        rows.append(
            f"  equivalent parameter change: not unique ({each}; range "
            f"{eq['range'][0]:+.2f} to {eq['range'][1]:+.2f} %)"
            + (f"; not monotonic along {', '.join(bent)}" if bent else "")
        )
    return "\n".join(rows)
