"""Statistics of attractors and of the series measured on them, for any engine.

The energy distance of two clouds of points (:func:`energy_distance`, Szekely and
Rizzo's statistic), the random walk of the position of R under the strobe (Fig 7:
:func:`random_walk`, ``sigma**2`` and the angle and step-length tests), the statistics of
a cloud of strobe points from independent segments with their errors
(:func:`cloud_statistics`), and the batch means that check an error against the series'
own autocorrelation (:func:`batch_means_stderr`, :func:`checked_stderr`,
:func:`subblock_means`).  :mod:`sleigh_mj.fullbody.statistics` runs them on the full body
and the reduced model alike.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import stats as _st
from scipy.spatial.distance import cdist

__all__ = [
    "energy_distance",
    "random_walk",
    "walk_increments",
    "same_cycle",
    "cloud_statistics",
    "SUBBLOCKS",
    "batch_means_stderr",
    "checked_stderr",
    "subblock_means",
]


def energy_distance(X: np.ndarray, Y: np.ndarray, scale=None) -> float:
    """Energy distance ``2E|X-Y| - E|X-X'| - E|Y-Y'|`` between two clouds.

    Parameters
    ----------
    X, Y : ndarray, shape (n, d) and (m, d)
    scale : array_like, shape (d,), optional
        Coordinates are divided by it first (e.g. the reference cloud's std).

    Returns
    -------
    float
        The distance (the V-statistic: each mean over all pairs, a point with itself
        included).
    """
    X = np.asarray(X, float)
    Y = np.asarray(Y, float)
    if scale is not None:
        X, Y = X / scale, Y / scale
    return float(2 * cdist(X, Y).mean() - cdist(X, X).mean() - cdist(Y, Y).mean())


def random_walk(x: np.ndarray, y: np.ndarray, window: int) -> dict:
    """Displacements over consecutive windows of a strobed path (Fig 7).

    Parameters
    ----------
    x, y : ndarray, shape (n,)
        Position of R at the strobe instants.
    window : int
        Periods per window ``N``.

    Returns
    -------
    dict
        ``r`` and ``theta`` (the windows' distances and angles), ``sigma2``
        (half the sum of the variances of the two displacement components),
        ``ks_rayleigh_p`` and ``ks_angle_p`` (Kolmogorov-Smirnov p-values against
        the Rayleigh law with that ``sigma`` and the uniform law on ``(-pi, pi]``).
    """
    idx = np.arange(0, len(x), window)
    return walk_increments(np.diff(x[idx]), np.diff(y[idx]))


def walk_increments(dx, dy) -> dict:
    """The statistics of a walk's increments (:func:`random_walk`'s, from the steps).

    Parameters
    ----------
    dx, dy : ndarray, shape (n,)
        The steps along x and y.

    Returns
    -------
    dict
        As :func:`random_walk`.
    """
    r, th = np.hypot(dx, dy), np.arctan2(dy, dx)
    if len(dx) < 3:
        return {
            "r": r,
            "theta": th,
            "sigma2": math.nan,
            "ks_rayleigh_p": math.nan,
            "ks_angle_p": math.nan,
        }
    s2 = 0.5 * (dx.var(ddof=1) + dy.var(ddof=1))
    if s2 > 0:
        ks_r = _st.kstest(r, _st.rayleigh(scale=math.sqrt(s2)).cdf).pvalue
        ks_t = _st.kstest(th, _st.uniform(loc=-math.pi, scale=2 * math.pi).cdf).pvalue
    else:
        ks_r = ks_t = math.nan
    return {
        "r": r,
        "theta": th,
        "sigma2": float(s2),
        "ks_rayleigh_p": float(ks_r),
        "ks_angle_p": float(ks_t),
    }


def same_cycle(a: np.ndarray, b: np.ndarray) -> float:
    """Largest distance from a point of cloud ``a`` to the nearest point of ``b`` (and back).

    Parameters
    ----------
    a, b : ndarray, shape (n, d) and (m, d)
        The two clouds.

    Returns
    -------
    float
        The symmetric Hausdorff distance of the two clouds.
    """
    d = cdist(a, b)
    return float(max(d.min(axis=1).max(), d.min(axis=0).max()))


def cloud_statistics(segs, *, window: int) -> dict:
    """Statistics of a set of strobed segments (either engine's).

    Parameters
    ----------
    segs : sequence of ndarray, shape (periods + 1, 4)
        Each segment's ``p, q, x, y`` at the strobe instants (its start first).
    window : int
        Periods per random-walk window.

    Returns
    -------
    dict
        ``cloud`` (n, 2) the section points (starts left out), ``p_rms``, ``q_rms``,
        ``p_mean``, ``q_mean``, ``sigma2`` and their standard errors over the segments
        (``*_stderr``; NaN for one segment: the larger of the segments' error,
        ``*_stderr_segments``, and a batch-means one over :data:`SUBBLOCKS` blocks of each
        segment, ``*_stderr_batch``; ``sigma2``'s blocks are of windows, NaN with fewer
        than :data:`SUBBLOCKS` windows a segment), ``walk`` (:func:`random_walk`'s dict,
        the windows of every segment pooled).
    """
    segs = [np.asarray(x, float) for x in segs]
    C = np.vstack([x[1:, :2] for x in segs])
    d = [np.diff(x[::window, 2:], axis=0) for x in segs]
    walk = walk_increments(
        np.concatenate([a[:, 0] for a in d]), np.concatenate([a[:, 1] for a in d])
    )
    out = {
        "cloud": C,
        "p_rms": float(np.sqrt((C[:, 0] ** 2).mean())),
        "q_rms": float(np.sqrt((C[:, 1] ** 2).mean())),
        "p_mean": float(C[:, 0].mean()),
        "q_mean": float(C[:, 1].mean()),
        "sigma2": walk["sigma2"],
        "walk": walk,
    }
    per = {
        "p_rms": [np.sqrt((x[1:, 0] ** 2).mean()) for x in segs],
        "q_rms": [np.sqrt((x[1:, 1] ** 2).mean()) for x in segs],
        "p_mean": [x[1:, 0].mean() for x in segs],
        "q_mean": [x[1:, 1].mean() for x in segs],
        "sigma2": [walk_increments(a[:, 0], a[:, 1])["sigma2"] for a in d],
    }
    n = len(segs)
    for k, v in per.items():
        out[f"{k}_stderr"] = float(np.std(v, ddof=1) / math.sqrt(n)) if n > 1 else math.nan
    # the check of those errors: batch means over SUBBLOCKS blocks of each segment, in orbit
    # order, at batch sizes 1, 2 and SUBBLOCKS blocks (the largest: the autocorrelation
    # within a segment taken into account); the reported error is the larger of the two
    # (sigma2's blocks are of windows: none where a segment has fewer than SUBBLOCKS)
    blk = subblock_means(segs, window)
    for k in per:
        be = batch_means_stderr(blk[k][0]) * blk[k][1] if k in blk else math.nan
        out[f"{k}_stderr_batch"] = be
        se = out[f"{k}_stderr"]
        out[f"{k}_stderr_segments"] = se
        if math.isfinite(be) and math.isfinite(se):
            out[f"{k}_stderr"] = max(se, be)
    return out


#: Blocks of each segment for the batch-means check of :func:`cloud_statistics`' errors.
SUBBLOCKS = 5


def checked_stderr(v, blocks: np.ndarray) -> float:
    """The segments' error of the mean of ``v`` (segments,), or the batch-means one of its
    ``blocks`` (segments, b) where that is larger (NaN for one segment).

    Parameters
    ----------
    v : array_like, shape (S,)
        One value a segment.
    blocks : ndarray, shape (S, b)
        The blocks' means of each segment (:func:`subblock_means`); with ``b = 1`` the
        segments' error alone.

    Returns
    -------
    float
        ``std(v, ddof=1) / sqrt(S)``, or :func:`batch_means_stderr` of ``blocks`` where
        finite and larger; NaN for ``S < 2``.
    """
    if len(v) < 2:
        return math.nan
    se = float(np.std(v, ddof=1) / math.sqrt(len(v)))
    be = batch_means_stderr(blocks) if blocks.shape[1] > 1 else math.nan
    return max(se, be) if math.isfinite(be) else se


def subblock_means(segs, window=None) -> dict:
    """Per statistic, the blocks' means (segments, SUBBLOCKS) of the quantity whose mean it
    is (``p**2`` for RMS ``p``, half a window's squared displacement for ``sigma2`` given
    the ``window``) and the factor from that mean's error to the statistic's (``1 / (2
    rms)`` for an RMS, the delta method; 1 for a mean).

    Parameters
    ----------
    segs : sequence of ndarray, shape (periods + 1, 4)
        As :func:`cloud_statistics` (the start of each left out).
    window : int, optional
        Periods per random-walk window; None: no ``sigma2``.

    Returns
    -------
    dict
        ``{name: (means, factor)}`` for ``p_rms``, ``q_rms``, ``p_mean``, ``q_mean`` and,
        where every segment has at least :data:`SUBBLOCKS` windows, ``sigma2``; ``means``
        an ndarray, shape (segments, SUBBLOCKS), ``factor`` a float (NaN for an RMS of 0).
        Empty where a segment has fewer than :data:`SUBBLOCKS` points.
    """
    out: dict = {}
    pts = [x[1:, :2] for x in segs]
    if min(len(x) for x in pts) < SUBBLOCKS:
        return out
    if window is not None:
        # sigma2: each window's squared displacement about the pooled mean, halved (the
        # mean of which is sigma2 but for the ddof), in blocks of consecutive windows
        d = [np.diff(x[::window, 2:], axis=0) for x in segs]
        if min(len(a) for a in d) >= SUBBLOCKS:
            c = np.concatenate(d).mean(axis=0)
            w = [0.5 * ((a - c) ** 2).sum(axis=1) for a in d]
            out["sigma2"] = (
                np.array([[b.mean() for b in np.array_split(x, SUBBLOCKS)] for x in w]),
                1.0,
            )
    for k, col, sq in (
        ("p_rms", 0, True),
        ("q_rms", 1, True),
        ("p_mean", 0, False),
        ("q_mean", 1, False),
    ):
        m = np.array(
            [
                [(b**2 if sq else b).mean() for b in np.array_split(x[:, col], SUBBLOCKS)]
                for x in pts
            ]
        )
        if sq:
            rms = math.sqrt(float(np.mean([(x[:, col] ** 2).mean() for x in pts])))
            f = 1.0 / (2.0 * rms) if rms > 0 else math.nan
        else:
            f = 1.0
        out[k] = (m, f)
    return out


def batch_means_stderr(m: np.ndarray) -> float:
    """Batch-means error of the mean of blocks ``m`` (segments, b): the largest over batch
    sizes 1, 2 and b blocks (merged within a segment), NaN for fewer than 2 batches.

    Parameters
    ----------
    m : ndarray, shape (S, b)
        The blocks' means of each of ``S`` segments.

    Returns
    -------
    float
        The largest ``std(batches, ddof=1) / sqrt(number of batches)`` over the batch
        sizes (the blocks past a whole number of batches dropped); NaN where ``S * b < 2``.
    """
    S, b = m.shape
    best = math.nan
    for size in sorted({1, 2, b}):
        k = b // size
        if k < 1 or S * k < 2:
            continue
        batches = m[:, : k * size].reshape(S, k, size).mean(axis=2).ravel()
        se = float(batches.std(ddof=1) / math.sqrt(batches.size))
        best = se if math.isnan(best) else max(best, se)
    return best
