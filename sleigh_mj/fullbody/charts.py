"""Full-body (MuJoCo) charts: the chart of :mod:`charts` computed from MuJoCo runs.

For each grid point the largest Lyapunov exponent of the stroboscopic map is
measured as :mod:`statistics` does (``validate --statistics``): a reference run
``A`` and a perturbed run ``B`` started ``D0`` apart in ``(p, q)``, both strobed
every period (eq 11); after each period the distance ``d`` in ``(p, q)`` is
read from MuJoCo's own momenta (eq 4), ``log(d / D0)`` is summed, and ``B`` is
put back ``D0`` from ``A`` along the same direction in the full state (``qpos``,
``qvel``, ``act``), for every knife: the estimator is :func:`.estimator.pair_lyapunov`
(its ``mujoco.rollout`` stepper), the one ``validate --statistics`` uses, on the
simulation of :func:`.knives.make_sim` (the ideal knife, or the physical knives of
:mod:`knives`: ``damper``, ``skate``, ``wheel``; native MJCF models run with the Scotch
yoke and MuJoCo's ``implicit`` integrator at their recommended settings,
:data:`knives.DEFAULTS`).  The exponent
is the mean of the logs over ``periods`` periods; its standard error comes from
batch means (``BATCHES`` batches), as in :func:`chaos.lyapunov_batch`.  The
regime is classified from the last :data:`TAIL` strobe points of ``A``
(:func:`chaos.classify`, cycles up to period 16; :data:`chaos.CLASSIFY_TAIL`); a regime
chunk whose ``transient + periods`` is shorter runs ``A`` alone on to :data:`TAIL` periods
(:func:`run_periods`), so that its regime is the orbit's, never a tail of NaN.

A chunk's grid points are one batch of :func:`mujoco.rollout.Rollout.rollout`
calls, one period per call (``2B`` trajectories: ``A`` and ``B`` of each
point), stepped natively by MuJoCo's thread pool; Python only touches the
state between periods.  The numbers do not depend on the number of threads.

Categories, never colours of the exponent map:

* ``escape`` (regime code -1): ``|p|`` or ``|q|`` above :data:`kernels.P_ESCAPE`, or
  the platform turning by more than :data:`TURN_PER_STEP` radians a step.  A
  growing orbit reaches the second first: past it MuJoCo's fixed RK4 step no longer
  resolves the rotation, and the run settles on a spurious cycle instead of
  growing, while bounded attractors stay well below it (docs/guides/chaos.md,
  "Full-body charts: --engine mujoco");
* ``mujoco warning`` (regime code -2, ``warned`` True): MuJoCo stopped the run
  (a warning such as a bad ``qacc``; :func:`mujoco.rollout` then freezes the
  trajectory, seen as its time falling short) or the state is not finite.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np

from .. import chaos
from ..errors import ArgumentError
from ..params import SleighParams
from ..reduced import kernels
from . import knives
from .estimator import D0, pair_lyapunov
from .ideal import SleighSim
from .knives import make_sim
from .simulation import Simulation

__all__ = [
    "chunk",
    "VERSION",
    "check_knife",
    "knife_settings",
    "KNIVES",
    "DEFAULT_STEPS_PER_PERIOD",
    "BATCHES",
    "TAIL",
    "D0",
    "WARNED",
    "TURN_PER_STEP",
    "build_model",
    "build_sim",
    "steps_for_knife",
    "run_periods",
    "ChunkOptions",
]

#: The engine's version, stored in a chart's digest (:mod:`sleigh_mj.chaos.charts` reads
#: this module as its ``mujoco`` engine: ``ENGINE_MODULES``).
VERSION = mujoco.__version__

#: Knife edges a full-body chart can use ('ideal': the velocity constraint of
#: :mod:`fullbody`, RK4; the physical knives of :mod:`knives`, implicit).
KNIVES = knives.KNIVES
#: RK4 steps per period of a full-body chart with the ideal knife (its class's
#: ``steps_by_use["chart"]``; the README has the measured effect); a physical knife's
#: default is its recommended ``knives.DEFAULTS[knife]["steps_per_period"]``.
DEFAULT_STEPS_PER_PERIOD = SleighSim.steps_by_use["chart"]
#: Batches for the standard error of the exponent (as the reduced charts use).
BATCHES = 5
#: Strobe points classified for the regime (cycles up to 16).
TAIL = chaos.CLASSIFY_TAIL
#: Largest rotation of the platform per RK4 step (rad) before a run counts as an escape.
TURN_PER_STEP = 0.3
#: Regime code of a point whose MuJoCo run stopped on a warning.
WARNED = chaos.REGIMES["warning"]
#: Periods at the end of the transient during which the pair aligns (not averaged),
#: as the reduced charts' tangent vectors do.
WARM = 50


def check_knife(knife: str, knife_k: float | None = None) -> None:
    """Validate a chart's ``knife`` and ``knife_k`` (:func:`.knives.check_knife`).

    Parameters
    ----------
    knife : str
    knife_k : float, optional

    Raises
    ------
    ArgumentError
        Naming the argument and the allowed values.
    """
    knives.check_knife(knife, None, knife_k)


def knife_settings(knife: str, knife_k: float | None = None) -> dict:
    """The settings a chart's ``knife`` runs with (:func:`.knives.settings_for`).

    Parameters
    ----------
    knife : str
    knife_k : float, optional

    Returns
    -------
    dict
        ``{}`` for the ideal knife.
    """
    return knives.settings_for(knife, knife_k)


def run_periods(kind: str, transient: int, periods: int) -> tuple[int, int]:
    """Periods of a chunk's runs: ``(total, reference)``.

    Parameters
    ----------
    kind : str
        The chart's kind.
    transient, periods : int

    Returns
    -------
    total : int
        ``transient`` plus ``periods`` rounded up to a multiple of :data:`BATCHES` (the
        pair runs that long).
    reference : int
        The reference run ``A``'s: of a ``regime`` chunk at least :data:`TAIL` periods, the
        points its regime is classified from.
    """
    total = int(transient) + -(-int(periods) // BATCHES) * BATCHES
    return total, max(total, TAIL) if kind == "regime" else total


def steps_for_knife(
    knife: str,
    *,
    points=(),
    p0: float = 0.0,
    q0: float = 0.0,
    periods: int = 1,
    settings: dict | None = None,
) -> int:
    """Default steps per period of a full-body chart with ``knife`` (:data:`KNIVES`).

    The ideal knife: :data:`DEFAULT_STEPS_PER_PERIOD`.  A physical knife: its recommended
    ones, raised by :func:`.knives.stable_steps` where a probe from ``(p0, q0)`` and along
    the reduced orbit of ``periods`` periods is unstable at any of ``points``; the largest
    over them.

    Parameters
    ----------
    knife : str
    points : sequence of SleighParams, keyword-only
        E.g. the chart's corners and centre.
    p0, q0 : float, keyword-only
    periods : int, keyword-only
    settings : dict, optional, keyword-only

    Returns
    -------
    int
    """
    cls = knives.knife_class(knife)
    if cls.steps_by_use is not None:
        return cls.steps_by_use["chart"]
    base = int(cls.defaults["steps_per_period"])
    return max(
        [base]
        + [
            knives.stable_steps(
                prm,
                knife=knife,
                starts=knives.probe_states(prm, p0, q0, periods),
                settings=settings,
            )
            for prm in points
        ]
    )


def build_sim(
    params: SleighParams,
    *,
    steps_per_period: int,
    knife: str = "ideal",
    settings: dict | None = None,
    p0: float = 0.0,
    q0: float = 0.0,
) -> Simulation:
    """The full-body simulation of one grid point (:func:`.knives.make_sim`, the knife's
    drive by default: the exact one for ``ideal``, the yoke for a physical knife).

    Parameters
    ----------
    params : SleighParams
    steps_per_period : int
    knife : str
        One of :data:`KNIVES`.
    settings : dict, optional
        A physical knife's settings (:func:`knives.settings_for`; default: recommended).
    p0, q0 : float
        Start at ``tau = 0``.

    Returns
    -------
    Simulation

    Raises
    ------
    ValueError
        For an unknown knife or settings the model refuses.
    """
    return make_sim(
        params, knife=knife, steps_per_period=steps_per_period, p0=p0, q0=q0, **(settings or {})
    )


def build_model(
    params: SleighParams,
    *,
    steps_per_period: int,
    knife: str = "ideal",
    settings: dict | None = None,
):
    """The compiled model of one grid point (:func:`build_sim`'s).

    Parameters
    ----------
    params : SleighParams
    steps_per_period : int, keyword-only
    knife : str, keyword-only
    settings : dict, optional, keyword-only

    Returns
    -------
    SleighModel or NativeModel
    """
    return build_sim(params, steps_per_period=steps_per_period, knife=knife, settings=settings).sm


@dataclass(frozen=True)
class ChunkOptions:
    """What every point of a full-body chart chunk shares.

    Parameters
    ----------
    p0, q0 : float
        Start of every orbit at ``tau = 0``.
    transient, periods, steps_per_period : int
    knife : str
    knife_settings : dict
        A physical knife's settings (:func:`knives.settings_for`).
    threads : int
        ``mujoco.rollout`` threads (the numbers do not depend on it).
    """

    p0: float
    q0: float
    transient: int
    periods: int
    steps_per_period: int
    knife: str = "ideal"
    knife_settings: dict = field(default_factory=dict)
    threads: int = 1

    @classmethod
    def of(cls, opts) -> ChunkOptions:
        """From a :class:`ChunkOptions` or a dict with its fields."""
        if isinstance(opts, cls):
            return opts
        return cls(
            p0=float(opts["p0"]),
            q0=float(opts["q0"]),
            transient=int(opts["transient"]),
            periods=int(opts["periods"]),
            steps_per_period=int(opts["steps_per_period"]),
            knife=opts.get("knife", "ideal"),
            knife_settings=dict(opts.get("knife_settings") or {}),
            threads=max(1, int(opts.get("threads", 1))),
        )


def _escaped(sim: Simulation, p: float, q: float) -> bool:
    turn = abs(sim.angular_velocity()) * sim.model.opt.timestep
    return not (abs(p) < kernels.P_ESCAPE and abs(q) < kernels.P_ESCAPE and turn < TURN_PER_STEP)


def chunk(kind: str, params: list, opts) -> dict:
    """One chunk of a full-body chart.

    Parameters
    ----------
    kind : {"lyapunov", "regime"}
    params : list of dict
        The grid points' parameters (:meth:`SleighParams.as_dict`), ``B`` of them.
    opts : ChunkOptions or dict
        ``p0, q0``, ``transient``, ``periods``, ``steps_per_period``, ``knife``,
        ``knife_settings``, ``threads`` (:class:`ChunkOptions`).

    Returns
    -------
    dict of ndarray
        ``exponents`` (2, B): ``L1`` and NaN (the pair measures the largest only);
        ``stderr`` (2, B); ``escaped``, ``warned`` (B,); ``regime`` (B,) codes of
        :func:`chaos.classify` with -1 for escape and :data:`WARNED` for a MuJoCo
        warning; ``tail`` (TAIL, 2, B) the last strobe points ``(p, q)`` of ``A``.
    """
    if kind not in ("lyapunov", "regime"):
        raise ArgumentError(
            ("kind", "engine"),
            f"{{arg0}} must be lyapunov or regime with {{arg1}} mujoco, got {kind!r}",
        )
    o = ChunkOptions.of(opts)
    B = len(params)
    nb_ = BATCHES
    per_batch = -(-o.periods // nb_)
    periods = per_batch * nb_
    warm = min(o.transient, WARM)
    A = [
        build_sim(
            SleighParams(**p),
            steps_per_period=o.steps_per_period,
            knife=o.knife,
            settings=o.knife_settings,
            p0=o.p0,
            q0=o.q0,
        )
        for p in params
    ]
    total, run = run_periods(kind, o.transient, periods)
    tail = np.full((TAIL, 2, B), np.nan)

    def observe(k, i, a, p, q):
        if k >= run - TAIL:
            tail[k - (run - TAIL), :, i] = (p, q)

    r = pair_lyapunov(
        A,
        periods=periods,
        transient=o.transient,
        warm=warm,
        batches=nb_,
        extra=run - total,
        d0=D0,
        stepper="rollout",
        threads=o.threads,
        on_warning="flag",
        escape=_escaped,
        observe=observe,
    )
    alive = ~(r["warned"] | r["escaped"])
    logs, batch_logs, warned, escaped = r["logs"], r["batch_logs"], r["warned"], r["escaped"]
    L1 = np.where(alive, logs / periods, np.nan)
    se = np.where(alive, (batch_logs / per_batch).std(axis=0, ddof=1) / math.sqrt(nb_), np.nan)
    exps = np.vstack([L1, np.full(B, np.nan)])
    stderr = np.vstack([se, np.full(B, np.nan)])
    codes = np.empty(B, np.int16)
    for b in range(B):
        if warned[b]:
            codes[b] = WARNED
        elif escaped[b]:
            codes[b] = chaos.REGIMES["escape"]
        else:
            codes[b] = chaos.classify(tail[:, :, b], [L1[b]]).code
    return {
        "exponents": exps,
        "stderr": stderr,
        "escaped": escaped,
        "warned": warned,
        "regime": codes,
        "tail": tail,
    }
