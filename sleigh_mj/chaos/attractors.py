"""Attractors reached from many starts: ensembles of Lyapunov runs and the rule that tells
which attractor an orbit ended on.

:func:`lyapunov_ensemble` runs the spectrum from many starts (within- and between-start
errors); :func:`attractor_tails` iterates the starts' orbits to their tails and
:func:`classify_batch` classifies them (:func:`.exponents.classify`); and
:func:`identify_attractors` groups orbits into attractors: cycles by their points, other
orbits by regime, location and exponents.  Basin charts over starts
(:func:`sleigh_mj.chaos.charts.basins`) use them.  The map is eq 11, its exponents those of
:mod:`.exponents`.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..errors import ArgumentError
from ..params import SleighParams
from ..reduced import kernels as K
from ..reduced import model as reduced
from ..runtime import limits
from .exponents import MAX_PERIOD, REGIMES, classify, kaplan_yorke, lyapunov_verdicts

__all__ = [
    "lyapunov_ensemble",
    "EnsembleResult",
    "ATTRACTOR_KEYS",
    "identify_attractors",
    "attractor_tails",
    "classify_batch",
    "ATTRACTOR_TAIL",
    "ENSEMBLE_ORIGINS",
    "MAX_START_SPREAD",
    "CYCLE_MATCH_TOL",
    "LOCATION_FRACTION",
    "CLOUD_MEMBERS",
    "EXPONENT_Z",
]


#: Strobe points kept after the averaging to classify an orbit and locate its attractor
#: (cycles up to period 16 need CLASSIFY_TAIL = 34; a chaotic orbit of the frictionless sleigh lingers
#: for tens of periods in parts of its attractor, so its location needs a longer look).
ATTRACTOR_TAIL = 256
#: Two cycles of one period are one attractor when every point of one lies within
#: ``CYCLE_MATCH_TOL * (1 + |point|)`` of a point of the other (cycles are resolved to
#: ``CYCLE_TOL``, a hundred times finer).
CYCLE_MATCH_TOL = 1e-4
#: A non-periodic orbit sits on an attractor when the median distance from its tail's
#: points to the nearest point of the attractor's cloud (the tails of its first
#: ``CLOUD_MEMBERS`` orbits) is at most ``LOCATION_FRACTION`` of the cloud's size (the
#: diagonal of its bounding box).
LOCATION_FRACTION = 0.05
CLOUD_MEMBERS = 8
#: ... and its exponents lie within ``EXPONENT_Z`` combined errors of the attractor's
#: mean (the orbit's batch-means stderr and the attractor's per-start spread, in
#: quadrature).
EXPONENT_Z = 5.0


def _same_cycle(a, b):
    """Every point of cycle ``a`` (k, 2) within tolerance of a point of cycle ``b``, and back."""
    if len(a) != len(b):
        return False
    d = np.hypot(a[:, None, 0] - b[None, :, 0], a[:, None, 1] - b[None, :, 1])
    tol = CYCLE_MATCH_TOL * (1.0 + np.abs(a).max())
    return bool((d.min(axis=1) <= tol).all() and (d.min(axis=0) <= tol).all())


def _median_distance(tree, tail) -> float:
    """Median distance from the points of ``tail`` (M, 2) to the nearest point of the cloud
    held by the k-d tree ``tree`` (the location test of :func:`identify_attractors`)."""
    return float(np.median(tree.query(tail, k=1)[0]))


#: Orbits iterated together by :func:`attractor_tails` (the kernel's working set, about 250
#: bytes an orbit, then fits the cache).
TAIL_BLOCK = 1024
#: Smallest cell of :class:`_BoxIndex` (a power of two): boxes smaller than it share its cells.
_MIN_LEVEL = -40


class _BoxIndex:
    """Axis-aligned boxes in the plane, found by the boxes that may meet a query box.

    A box whose larger side is at most ``2**k`` is kept in the cells of level ``k`` (side
    ``2**k``) that it overlaps, at most 2 x 2 of them.  A query looks, on each level in
    use, at the cells that overlap the query box and their neighbours, or at the level's
    occupied cells where there are fewer of those.  :meth:`candidates` returns a superset
    of the keys whose boxes meet the query box (never fewer): the caller tests them
    exactly.  Keys are the attractors' indices (a key may own several boxes: a cycle's
    points)."""

    def __init__(self):
        self.grid = {}  # level -> {(i, j): set of keys}
        self.spread = set()  # keys with a box that fits no grid (non-finite or huge)
        self.mine = {}  # key -> [(level, cell), ...]

    @staticmethod
    def _cells(lo, hi, W):
        c = np.floor(np.array([lo[0], lo[1], hi[0], hi[1]], dtype=np.float64) / W)
        if not (np.isfinite(c).all() and np.abs(c).max() < 2.0**62):
            return None
        return int(c[0]), int(c[1]), int(c[2]), int(c[3])

    def put(self, key, lo, hi):
        """Add a box ``[lo, hi]`` (each (2,)) for ``key``."""
        side = max(float(hi[0] - lo[0]), float(hi[1] - lo[1]))
        k = max(math.frexp(side)[1], _MIN_LEVEL) if math.isfinite(side) and side > 0 else _MIN_LEVEL
        mine = self.mine.setdefault(key, [])
        c = self._cells(lo, hi, 2.0**k)
        if c is None:
            self.spread.add(key)
            return
        level = self.grid.setdefault(k, {})
        for i in range(c[0], c[2] + 1):
            for j in range(c[1], c[3] + 1):
                level.setdefault((i, j), set()).add(key)
                mine.append((k, (i, j)))

    def drop(self, key):
        """Remove every box of ``key``."""
        for k, cell in self.mine.pop(key, []):
            level = self.grid[k]
            level[cell].discard(key)
            if not level[cell]:
                del level[cell]
        self.spread.discard(key)

    def candidates(self, lo, hi) -> set:  # noqa: C901
        """Keys whose boxes may meet the box ``[lo, hi]``."""
        out = set(self.spread)
        for k, level in self.grid.items():
            if not level:
                continue
            c = self._cells(lo, hi, 2.0**k)
            if c is None:
                for keys in level.values():
                    out |= keys
                continue
            i0, j0, i1, j1 = c[0] - 1, c[1] - 1, c[2] + 1, c[3] + 1
            if (i1 - i0 + 1) * (j1 - j0 + 1) <= len(level):
                for i in range(i0, i1 + 1):
                    for j in range(j0, j1 + 1):
                        got = level.get((i, j))
                        if got:
                            out |= got
            else:
                for (i, j), keys in level.items():
                    if i0 <= i <= i1 and j0 <= j <= j1:
                        out |= keys
        return out


#: Relative margin by which the boxes of :func:`identify_attractors`' candidate search are
#: widened beyond its tolerances (rounding of the distances it bounds).
_BOX_MARGIN = 1e-6


def attractor_tails(prms: np.ndarray, p, q, *, steps: int | None = None) -> tuple:
    """The next ``ATTRACTOR_TAIL`` strobe points of a batch of orbits (at ``tau0 = 0``).

    Parameters
    ----------
    prms : ndarray, shape (9, B)
        Packed parameters (:func:`sleigh_mj.reduced.kernels.pack_batch`).
    p, q : ndarray, shape (B,)
        Where the orbits are (``z = q`` at ``tau = 0``).
    steps : int, optional, keyword-only
        Runge-Kutta steps a period, one count for the batch; default
        :func:`sleigh_mj.reduced.kernels.steps_for`.

    Returns
    -------
    tails : ndarray, shape (ATTRACTOR_TAIL, 2, B)
        NaN for orbits that had escaped already.
    alive : ndarray of bool, shape (B,)
    """
    prms = K.check_prms(prms)
    B = prms.shape[1]
    p, q = K.check_starts(p, B, name="p"), K.check_starts(q, B, name="q")
    # orbits that already escaped (frozen beyond P_ESCAPE, or non-finite) are not iterated
    bad = ~(np.isfinite(p) & np.isfinite(q)) | (np.abs(p) >= K.P_ESCAPE) | (np.abs(q) >= K.P_ESCAPE)
    steps = K.resolve_steps(steps, prms)  # one step count for the whole batch, as before
    limits.check_run(ATTRACTOR_TAIL - 1, steps, B)
    limits.check_memory(16.0 * ATTRACTOR_TAIL * B, names="prms")  # B, its columns
    pts = np.empty((ATTRACTOR_TAIL, 2, B))
    alive = np.empty(B, dtype=bool)
    p0, q0 = np.where(bad, 0.0, p), np.where(bad, 0.0, q)
    # in blocks of TAIL_BLOCK orbits (the same numbers: the orbits are independent), so that
    # the batched kernel's working set stays in the cache: a batch of 20000 cost 2.6 times
    # as much per orbit as one of 2000
    for c0 in range(0, B, TAIL_BLOCK):
        c = slice(c0, c0 + TAIL_BLOCK)
        pts[:, :, c], alive[c] = reduced.poincare_batch(
            prms[:, c], p0[c], q0[c], periods=ATTRACTOR_TAIL - 1, steps=steps
        )
    pts[:, :, bad] = np.nan
    return pts, alive & ~bad & np.isfinite(pts).all(axis=(0, 1))


def classify_batch(
    tails: np.ndarray,
    exponents: np.ndarray,
    escaped: np.ndarray,
    verdicts: np.ndarray | None = None,
) -> np.ndarray:
    """:func:`classify` of each orbit of a batch.

    Parameters
    ----------
    tails : ndarray, shape (M, 2, B)
        Successive strobe points of each orbit (:func:`attractor_tails`).
    exponents : ndarray, shape (2, B)
        Each orbit's exponents.
    escaped : ndarray of bool, shape (B,)
        The orbits that escaped.
    verdicts : ndarray of int, shape (B,), optional
        :func:`lyapunov_verdicts`' regime codes: a non-periodic orbit takes its own.

    Returns
    -------
    ndarray of int16, shape (B,)
        Regime codes (:data:`REGIMES`; ``k`` for a period-``k`` cycle).
    """
    B = tails.shape[2]
    codes = np.empty(B, np.int16)
    for b in range(B):
        v = None if verdicts is None else int(verdicts[b])
        codes[b] = classify(
            tails[:, :, b], exponents[:, b], escaped=bool(escaped[b]), verdict=v
        ).code
    return codes


def _kind(code):
    code = int(code)
    for k, v in REGIMES.items():
        if v == code:
            return k
    return "fixed point" if code == 1 else f"period-{code}"


def identify_attractors(  # noqa: C901
    tails: np.ndarray,
    exponents: np.ndarray,
    stderr: np.ndarray,
    escaped: np.ndarray,
    *,
    codes: np.ndarray | None = None,
) -> tuple[np.ndarray, list]:
    """Label each orbit by the attractor it ended on (the rule of ``lyapunov --starts``
    and of basin charts).

    The rule, in orbit order (so the labels do not depend on how the orbits were split
    into chunks or workers):

    * an escaped orbit (or one with non-finite exponents) is label ``-1``, no attractor;
    * each other orbit is classified by :func:`classify` from its tail and exponents;
      different regimes are different attractors;
    * a cycle (fixed point, period-k) joins an attractor of the same period whose points
      match its points within ``CYCLE_MATCH_TOL`` (relative); its representative point
      is the cycle's point of smallest ``p`` (the canonical point);
    * a non-periodic orbit (quasi-periodic, chaotic, or contracting without a resolved
      cycle) joins an attractor of the same regime when it *sits* there (median distance
      of its tail to the attractor's cloud at most ``LOCATION_FRACTION`` of the cloud's
      size) and both its exponents lie within ``EXPONENT_Z`` combined errors of the
      attractor's mean so far (the orbit's stderr and the attractor's per-start spread,
      the larger of its members' standard deviation and their rms stderr, in
      quadrature); otherwise it starts a new attractor.

    Attractors are then numbered by decreasing number of orbits (ties: first seen).
    Each orbit is tested only against the attractors of its regime that an index of
    boxes (:class:`_BoxIndex`: a cycle's points, a cloud's box widened by the location
    tolerance) names as candidates, in the order above; an attractor it leaves out could
    not pass the tests, so the labels are those of testing every attractor, and the work
    grows about linearly with ``B`` however many attractors there are.

    Parameters
    ----------
    tails : ndarray, shape (M, 2, B)
        ``(p, q)`` after the averaging (:func:`attractor_tails`), ``M >= 34``.
    exponents, stderr : ndarray, shape (2, B)
    escaped : ndarray of bool, shape (B,)
    codes : ndarray of int, shape (B,), optional
        Regime codes if already classified (:func:`classify_batch`).

    Returns
    -------
    labels : ndarray of int, shape (B,)
        Index into ``attractors``, ``-1`` for escaped orbits.
    attractors : list of dict
        ``regime`` (kind), ``code``, ``period``, ``count``, ``share`` (of all ``B``
        orbits, escaped ones included), ``exponents`` (2,) the members' mean,
        ``exponents_spread`` (2,) their standard deviation (NaN for one member),
        ``point`` (2,) a representative point, ``points`` (k, 2) the cycle (cycles
        only, else None), ``centre`` and ``extent`` (2,) the mean and the half-range of
        the attractor's cloud (where it sits), ``first`` (the first orbit's index) and
        ``label`` (a short description).
    """
    from scipy.spatial import cKDTree

    tails = np.asarray(tails)
    if tails.ndim != 3 or tails.shape[1] != 2:
        raise ArgumentError("tails", f"{{arg}} must have shape (M, 2, B), got shape {tails.shape}")
    M, _, B = tails.shape
    exponents, stderr = np.asarray(exponents), np.asarray(stderr)
    escaped = np.asarray(escaped)
    for name, a, shape in (
        ("exponents", exponents, (2, B)),
        ("stderr", stderr, (2, B)),
        ("escaped", escaped, (B,)),
    ) + ((("codes", np.asarray(codes), (B,)),) if codes is not None else ()):
        if a.shape != shape:
            raise ArgumentError(
                name,
                f"{{arg}} must have shape {shape} (B = {B} orbits, "
                f"from tails), got shape {a.shape}",
            )
    if codes is None:
        codes = classify_batch(tails, exponents, escaped)
    labels = np.full(B, -1, dtype=np.int64)
    groups: list[dict] = []
    # Candidate search (the labels are those of testing every attractor in order: an
    # attractor that is not a candidate cannot pass the tests below).  A cycle matches
    # only if its first point lies within tol of a point of the attractor's cycle, and
    # the two tolerances differ by a factor 1 +- 2e-4 at most (their largest coordinates
    # differ by at most tol): each attractor's points are kept as boxes of half-side
    # 1.001 tol.  A non-periodic orbit sits on an attractor only if the median, hence
    # at least one, of its points' distances to the cloud is at most r = 5 % of the
    # cloud's size: its tail's bounding box then meets the cloud's box widened by r.
    index: dict = {}  # regime code -> _BoxIndex
    boxes: dict = {}  # attractor -> (lo, hi) of its widened box (non-periodic attractors)
    for b in range(B):
        e, se = exponents[:, b], stderr[:, b]
        code = int(codes[b])
        if escaped[b] or code == REGIMES["escape"] or not np.isfinite(e).all():
            continue
        tail = np.asarray(tails[:, :, b], dtype=np.float64)
        period = code if 1 <= code <= MAX_PERIOD else 0
        cyc = tail[-period:] if period else None
        idx = index.setdefault(code, _BoxIndex())
        if cyc is not None:
            cands = idx.candidates(cyc[0], cyc[0])
        else:
            tlo, thi = tail.min(axis=0), tail.max(axis=0)
            cands = [
                g
                for g in idx.candidates(tlo, thi)
                if (tlo <= boxes[g][1]).all() and (thi >= boxes[g][0]).all()
            ]
        found = -1
        for g in sorted(cands):
            G: dict = groups[g]
            if cyc is not None:
                if _same_cycle(cyc, G["points"]):
                    found = g
                    break
                continue
            lo, hi = G["lo"], G["hi"]
            size = float(np.hypot(*(hi - lo)))
            d = _median_distance(G["tree"], tail)
            if d > LOCATION_FRACTION * size:
                continue
            n = G["n"]
            mean = G["s1"] / n
            spread = np.sqrt(G["se2"] / n)
            if n >= 3:
                spread = np.maximum(
                    spread, np.sqrt(np.maximum(G["s2"] / n - mean**2, 0.0) * n / (n - 1))
                )
            if (np.abs(e - mean) <= EXPONENT_Z * np.sqrt(se**2 + spread**2)).all():
                found = g
                break
        if found < 0:
            G = {
                "code": code,
                "period": period,
                "first": b,
                "cloud": [tail],
                "n": 0,
                "s1": np.zeros(2),
                "s2": np.zeros(2),
                "se2": np.zeros(2),
            }
            if cyc is not None:
                G["points"] = cyc
            groups.append(G)
            found = len(groups) - 1
            if cyc is not None:
                half = 1.001 * CYCLE_MATCH_TOL * (1.0 + np.abs(cyc).max())
                for pt in cyc:
                    idx.put(found, pt - half, pt + half)
        elif cyc is None and len(groups[found]["cloud"]) < CLOUD_MEMBERS:
            groups[found]["cloud"].append(tail)
        G = groups[found]
        if cyc is None and len(G["cloud"]) != G.get("ncloud"):
            pts = np.concatenate(G["cloud"])
            G["tree"], G["ncloud"] = cKDTree(pts), len(G["cloud"])
            G["lo"], G["hi"] = pts.min(axis=0), pts.max(axis=0)
            r = LOCATION_FRACTION * float(np.hypot(*(G["hi"] - G["lo"]))) * (1 + _BOX_MARGIN)
            r += _BOX_MARGIN * float(np.abs(pts).max())  # (the distances' own rounding)
            boxes[found] = (G["lo"] - r, G["hi"] + r)
            idx.drop(found)
            idx.put(found, *boxes[found])
        G["n"] += 1
        G["s1"] = G["s1"] + e
        G["s2"] = G["s2"] + e * e
        G["se2"] = G["se2"] + np.where(np.isfinite(se), se, 0.0) ** 2
        labels[b] = found
    order = sorted(range(len(groups)), key=lambda g: (-groups[g]["n"], groups[g]["first"]))
    new = np.full(max(len(groups), 1), -1, dtype=np.int64)
    new[order] = np.arange(len(groups))
    labels = np.where(labels >= 0, new[np.maximum(labels, 0)], -1)
    out = []
    for g in order:
        G = groups[g]
        n = G["n"]
        mean = G["s1"] / n
        sd = (
            np.sqrt(np.maximum(G["s2"] / n - mean**2, 0.0) * n / (n - 1))
            if n > 1
            else np.full(2, np.nan)
        )
        cloud = np.concatenate(G["cloud"])
        kind = _kind(G["code"])
        if "points" in G:
            pts = G["points"]
            point = pts[np.lexsort((pts[:, 1], pts[:, 0]))[0]]
            where = f"({point[0]:.4g}, {point[1]:.4g})"
            label = (
                f"fixed point {where}"
                if G["period"] == 1
                else f"period-{G['period']} through {where}"
            )
        else:
            pts = None
            point = G["cloud"][0][-1]
            c = cloud.mean(axis=0)
            label = f"{kind}, L1 = {mean[0]:.3g}, around ({c[0]:.3g}, {c[1]:.3g})"
        out.append(
            {
                "regime": kind,
                "code": int(G["code"]),
                "period": int(G["period"]),
                "count": int(n),
                "share": n / B,
                "exponents": mean,
                "exponents_spread": sd,
                "point": np.array(point, float),
                "points": pts,
                "centre": cloud.mean(axis=0),
                "extent": 0.5 * (cloud.max(axis=0) - cloud.min(axis=0)),
                "first": int(G["first"]),
                "label": label,
            }
        )
    return labels, out


#: Where the starts of :func:`lyapunov_ensemble` are centred.
ENSEMBLE_ORIGINS = ("attractor", "given")
#: Largest ``spread`` of :func:`lyapunov_ensemble`: the escape bound of the map
#: (``|p|, |z| < P_ESCAPE``); a start offset by more has escaped before it begins, and
#: the uniform offsets of a wider (e.g. 1e308) interval overflow.
MAX_START_SPREAD = float(K.P_ESCAPE)


#: The keys of an attractor in :meth:`EnsembleResult.to_dict` (of
#: :func:`identify_attractors`' dict: its description, not its bookkeeping).
ATTRACTOR_KEYS = (
    "label",
    "regime",
    "period",
    "count",
    "share",
    "exponents",
    "exponents_spread",
    "point",
    "points",
    "centre",
    "extent",
)


@dataclasses.dataclass(frozen=True)
class EnsembleResult:
    """Lyapunov spectrum from an ensemble of starts (:func:`lyapunov_ensemble`).

    The headline numbers are those of the attractor most starts reach (``attractors[0]``,
    its ``members`` orbits); :meth:`to_dict` gives the JSON of ``lyapunov --starts N
    --json``.

    Parameters
    ----------
    exponents : ndarray, shape (2,)
        The members' mean, ``L1 >= L2`` (NaN where every start escaped).
    stderr, stderr_within, stderr_between : ndarray, shape (2,)
        The error of the mean: the larger of the members' batch-means error
        ``sqrt(mean(stderr_i**2)/n)`` and their spread ``std(L_i, ddof=1)/sqrt(n)`` (NaN
        for ``n < 2``).
    kaplan_yorke : float or None
        ``D_KY`` of the mean exponents where the main attractor is a converged chaos
        (:func:`.exponents.lyapunov_verdicts`' rule), else None.
    kaplan_yorke_reason : str
        Why ``kaplan_yorke`` is None (``""`` where it is a number).
    kaplan_yorke_stderr, kaplan_yorke_stderr_between, kaplan_yorke_stderr_within : float
        The larger of the between-start error ``std(D_i)/sqrt(n)`` and the within error
        propagated to first order, and the two (NaN without a dimension).
    regime : str
        The main attractor's regime (``"escape"`` where every start escaped).
    final_state : ndarray, shape (2,)
        ``[p, q]`` at the end of the first member's run.
    divergence : float
        The members' mean integrated divergence a period (``L1 + L2``).
    transient, periods : int
        Periods discarded, and averaged (rounded up to a multiple of the batches).
    starts : int
        Orbits ``N``.
    start_spread : float
        ``R``, the largest offset of a start in ``p`` and in ``q``.
    origin : {"attractor", "given"}
        Where the starts are centred.
    centre : ndarray, shape (2,)
        The centre of the starts.
    seed : int
        Seed of the offsets.
    members : int
        Orbits ``n`` on the main attractor.
    escaped : int
        Orbits that escaped.
    escaped_starts : list of int
        Their indices.
    history : ndarray, shape (k, 3)
        ``[periods, L1, L2]``: the running means over the members.
    per_start : list of dict
        ``N`` dicts: ``start`` (2,), ``exponents`` (2,), ``stderr`` (2,),
        ``kaplan_yorke``, ``regime``, ``final_state`` (2,), ``escaped``, ``attractor``
        (index into ``attractors`` or None).
    attractors : list of dict
        :func:`identify_attractors`' attractors, the most visited first.
    p0, q0 : float
        The given start.
    steps : int
        Runge-Kutta steps a period.
    params : dict
        :meth:`SleighParams.as_dict`.
    """

    exponents: np.ndarray
    stderr: np.ndarray
    stderr_within: np.ndarray
    stderr_between: np.ndarray
    kaplan_yorke: float | None
    kaplan_yorke_reason: str
    kaplan_yorke_stderr: float
    kaplan_yorke_stderr_between: float
    kaplan_yorke_stderr_within: float
    regime: str
    final_state: np.ndarray
    divergence: float
    transient: int
    periods: int
    starts: int
    start_spread: float
    origin: str
    centre: np.ndarray
    seed: int
    members: int
    escaped: int
    escaped_starts: list
    history: np.ndarray
    per_start: list
    attractors: list
    p0: float
    q0: float
    steps: int
    params: dict

    def to_dict(self) -> dict:
        """The JSON's keys and values (``lyapunov --starts N --json``).

        Returns
        -------
        dict
            Every field by name; ``history`` as ``[periods, L1, L2]`` lists and each
            attractor by its :data:`ATTRACTOR_KEYS`.
        """
        out = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        out["history"] = [[int(n), float(a), float(b)] for n, a, b in self.history]
        out["attractors"] = [{k: a[k] for k in ATTRACTOR_KEYS} for a in self.attractors]
        out["params"] = dict(self.params)
        return out


def _ky_error(L, se):
    """First-order error of ``1 + L1/|L2|`` from independent errors ``se`` of ``L``."""
    L1, L2 = L
    if not (L1 >= 0 > L1 + L2):
        return 0.0
    return float(math.hypot(se[0] / abs(L2), L1 * se[1] / L2**2))


def lyapunov_ensemble(
    params: SleighParams,
    p0: float = 0.0,
    q0: float = 0.0,
    *,
    starts: int = 32,
    spread: float = 0.1,
    origin: str = "attractor",
    transient: int = 1000,
    periods: int = 1000,
    batches: int = 10,
    steps: int | None = None,
    seed: int = 0,
) -> EnsembleResult:
    """Lyapunov spectrum from an ensemble of starts, with between-start error bars.

    ``starts`` orbits run together in the vectorised kernel (:func:`lyapunov_batch`).
    They start at a centre perturbed by independent uniform offsets in
    ``[-spread, spread]`` in ``p`` and in ``q`` (the first start unperturbed), drawn
    with ``numpy.random.default_rng(seed)``: the centre is ``(p0, q0)`` itself
    (``origin="given"``) or the point the orbit from ``(p0, q0)`` reaches after
    ``transient`` periods (``origin="attractor"``).  Every orbit then discards
    ``transient`` periods and averages ``periods``.  Each orbit is classified and the
    orbits are grouped into attractors by :func:`identify_attractors`; escaped orbits
    are counted and listed, never averaged in.

    The headline statistics are those of the attractor reached by most starts
    (``attractors[0]``; each attractor carries its own mean):

    * ``stderr_within``: the batch-means errors of the ``n`` member orbits,
      ``sqrt(mean(stderr_i**2) / n)`` (their rms, as an error of the mean of ``n``);
    * ``stderr_between``: ``std(L_i, ddof=1) / sqrt(n)``, the spread of the orbits'
      estimates (NaN for ``n < 2``);
    * ``stderr``: the larger of the two.  The between-start spread of independent
      orbits already contains each orbit's own fluctuation, so adding the two in
      quadrature would count that twice; the within estimate misses the slow
      wandering that batch means of one orbit cannot see (it is a lower bound), while
      the between estimate is itself uncertain by ``1/sqrt(2(n-1))``.  Taking the
      larger keeps whichever is more honest; it is never smaller than either.

    Parameters
    ----------
    params : SleighParams
    p0, q0 : float
        The given start (at ``tau = 0``).
    starts : int
        Number of orbits ``N`` (>= 1).
    spread : float
        ``R``, the largest offset in ``p`` and in ``q``: ``0 < R <= MAX_START_SPREAD``
        (1e8, the escape bound; ``0`` is also accepted when ``starts == 1``).
    origin : {"attractor", "given"}
    transient, periods, batches, steps
        As in :func:`lyapunov`.
    seed : int
        Seed of the offsets (fixed: same inputs, same numbers).

    Returns
    -------
    EnsembleResult
        The main attractor's mean exponents and their errors, its dimension, every
        start's numbers and the attractors found.
    """
    starts = K.check_count(starts, 1, "starts")
    transient = K.check_count(transient, 0, "transient")
    periods = K.check_count(periods, 2, "periods")
    seed = K.check_count(seed, 0, "seed")
    p0, q0 = K.check_finite(p0, "p0"), K.check_finite(q0, "q0")
    if not (math.isfinite(spread) and 0.0 <= spread <= MAX_START_SPREAD) or (
        starts > 1 and spread <= 0.0
    ):
        raise ArgumentError(
            "spread",
            f"{{arg}} must be a finite number with 0 < R <= {MAX_START_SPREAD:g}, got {spread}",
        )
    if origin not in ENSEMBLE_ORIGINS:
        raise ArgumentError(
            "origin", f"{{arg}} must be one of {', '.join(ENSEMBLE_ORIGINS)}, got {origin!r}"
        )
    prm = K.pack(params)
    steps = K.resolve_steps(steps, prm)
    # the whole run before any of it: the centre's transient, every start's transient,
    # periods and tail, and the labels
    limits.check_work(float(transient if origin == "attractor" else 0) * steps, names="transient")
    limits.check_run(
        transient + periods + ATTRACTOR_TAIL - 1,
        steps,
        starts,
        names=("starts", "transient", "periods"),
        labelled=True,
    )
    centre = np.array([float(p0), float(q0)])
    if origin == "attractor":
        end, alive = reduced.poincare_batch(
            prm[:, None], [centre[0]], [centre[1]], periods=transient, steps=steps, keep=False
        )
        if not alive[0]:
            raise reduced.DivergenceError(
                f"the orbit from (p0, q0) = ({p0:g}, {q0:g}) escaped during the transient: "
                f"no attractor point to centre the starts on (use --start-from given)"
            )
        centre = end[:, 0].copy()
    rng = np.random.default_rng(seed)
    off = rng.uniform(-spread, spread, size=(starts, 2))
    off[0] = 0.0
    st = centre[None, :] + off
    prms = np.repeat(prm[:, None], starts, axis=1)
    r = lyapunov_verdicts(
        prms,
        st[:, 0],
        st[:, 1],
        transient=transient,
        periods=periods,
        batches=batches,
        steps=steps,
        history=True,
    )
    tails, alive_t = attractor_tails(prms, r["p"], r["q"], steps=steps)
    escaped = ~(r["alive"] & alive_t)
    codes = classify_batch(tails, r["exponents"], escaped, r["verdict"])
    labels, atts = identify_attractors(tails, r["exponents"], r["stderr"], escaped, codes=codes)
    E, SE = r["exponents"], r["stderr"]
    # D_KY only of a converged chaos (the convergence rule); None elsewhere
    ky = np.where(
        codes == REGIMES["chaotic"],
        [kaplan_yorke(E[:, b]) for b in range(starts)],
        np.nan,
    )
    per = []
    for b in range(starts):
        reg = atts[labels[b]]["regime"] if labels[b] >= 0 else "escape"
        per.append(
            {
                "start": st[b],
                "exponents": E[:, b],
                "stderr": SE[:, b],
                "kaplan_yorke": None if math.isnan(ky[b]) else float(ky[b]),
                "regime": reg,
                "final_state": np.array([r["p"][b], r["q"][b]]),
                "escaped": bool(escaped[b]),
                "attractor": int(labels[b]) if labels[b] >= 0 else None,
            }
        )
    nan2 = np.full(2, np.nan)
    out = {
        "p0": p0,
        "q0": q0,
        "steps": int(steps),
        "params": params.as_dict(),
        "starts": starts,
        "start_spread": float(spread),
        "origin": origin,
        "centre": centre,
        "seed": int(seed),
        "periods": r["periods"],
        "transient": transient,
        "escaped": int(escaped.sum()),
        "escaped_starts": np.flatnonzero(escaped).tolist(),
        "per_start": per,
        "attractors": atts,
    }
    m = np.flatnonzero(labels == 0)
    n = m.size
    if n == 0:
        out.update(
            exponents=nan2,
            stderr=nan2,
            stderr_within=nan2,
            stderr_between=nan2,
            kaplan_yorke=None,
            kaplan_yorke_stderr=math.nan,
            kaplan_yorke_stderr_between=math.nan,
            kaplan_yorke_stderr_within=math.nan,
            kaplan_yorke_reason="every start escaped",
            regime="escape",
            divergence=math.nan,
            members=0,
            final_state=np.array([r["p"][0], r["q"][0]]),
            history=np.empty((0, 3)),
        )
        return EnsembleResult(**out)
    mean = E[:, m].mean(axis=1)
    within = np.sqrt((SE[:, m] ** 2).mean(axis=1) / n)
    between = E[:, m].std(axis=1, ddof=1) / math.sqrt(n) if n > 1 else nan2
    chaotic = atts[0]["regime"] == "chaotic"
    ky_mean = kaplan_yorke(mean) if chaotic else None
    ky_b = float(ky[m].std(ddof=1) / math.sqrt(n)) if n > 1 and chaotic else math.nan
    ky_w = _ky_error(mean, within) if chaotic else math.nan
    why = {"undecided": "L1 is not a converged positive number"}.get(
        atts[0]["regime"], f"no chaos: the main attractor is {atts[0]['regime']}"
    )
    k = r["hist_at"]
    running = -np.sort(-(r["hist"][:, :2, m] / k[:, None, None]), axis=1).mean(axis=2)
    out.update(
        exponents=mean,
        stderr_within=within,
        stderr_between=between,
        stderr=np.fmax(within, between),
        kaplan_yorke=ky_mean,
        kaplan_yorke_reason="" if chaotic else why,
        kaplan_yorke_stderr=float(np.fmax(ky_w, ky_b)),
        kaplan_yorke_stderr_between=ky_b,
        kaplan_yorke_stderr_within=ky_w,
        regime=atts[0]["regime"],
        divergence=float(r["divergence"][m].mean()),
        members=int(n),
        final_state=np.array([r["p"][m[0]], r["q"][m[0]]]),
        history=np.column_stack([k, running]),
    )
    return EnsembleResult(**out)
