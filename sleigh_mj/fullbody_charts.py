"""Full-body (MuJoCo) charts: the chart of :mod:`charts` computed from MuJoCo runs.

For each grid point the largest Lyapunov exponent of the stroboscopic map is
measured as :mod:`statistics` does (``validate --statistics``): a reference run
``A`` and a perturbed run ``B`` started ``D0`` apart in ``(p, q)``, both strobed
every period (eq 11); after each period the distance ``d`` in ``(p, q)`` is
read from MuJoCo's own momenta (eq 4), ``log(d / D0)`` is summed, and ``B`` is
rebuilt ``D0`` from ``A`` along the same direction: through eq 8 for the ideal knife,
in the full state (``qpos``, ``qvel``, ``act``: :func:`knives.renormalise`, as
``validate --statistics --knife K`` does) for the physical knives of :mod:`knives`
(``damper``, ``skate``, ``wheel``; native MJCF models run with the Scotch yoke and
MuJoCo's ``implicit`` integrator at their recommended settings, :data:`knives.DEFAULTS`),
whose state is not eq 8's (yoke crank, vertical slide, wheel spin).  The exponent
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
  growing (measured at Fig 5a with ``s = 0``: ``p`` stalled at 38.9, the platform
  turning 0.49 rad a step at 400 steps a period, where the reduced orbit grows past
  1e8).  Bounded attractors stay well below it: across Fig 10g's neighbourhood
  ``|w| <= 12`` on the reduced attractor, 0.094 rad a step at the default 800
  steps a period;
* ``mujoco warning`` (regime code -2, ``warned`` True): MuJoCo stopped the run
  (a warning such as a bad ``qacc``; :func:`mujoco.rollout` then freezes the
  trajectory, seen as its time falling short) or the state is not finite.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from . import chaos, kernels, knives
from .fullbody import SleighModel, SleighSim, mujoco_warnings
from .params import SleighParams

__all__ = ["chunk", "KNIVES", "DEFAULT_STEPS_PER_PERIOD", "BATCHES", "TAIL", "D0",
           "WARNED", "TURN_PER_STEP", "build_model", "steps_for_knife", "run_periods"]

#: Knife edges a full-body chart can use ('ideal': the velocity constraint of
#: :mod:`fullbody`, RK4; the physical knives of :mod:`knives`, implicit).
KNIVES = knives.KNIVES
#: RK4 steps per period of a full-body chart with the ideal knife (see the README for the
#: measured effect); a physical knife's default is its recommended
#: ``knives.DEFAULTS[knife]["steps_per_period"]``.
DEFAULT_STEPS_PER_PERIOD = 800
#: Batches for the standard error of the exponent (as the reduced charts use).
BATCHES = 5
#: Strobe points classified for the regime (cycles up to 16).
TAIL = chaos.CLASSIFY_TAIL
#: Separation of the pair in ``(p, q)`` (that of ``validate --statistics``).
D0 = 1e-6
#: Largest rotation of the platform per RK4 step (rad) before a run counts as an escape.
TURN_PER_STEP = 0.3
#: Regime code of a point whose MuJoCo run stopped on a warning.
WARNED = chaos.REGIMES["warning"]
#: Periods at the end of the transient during which the pair aligns (not averaged),
#: as the reduced charts' tangent vectors do.
WARM = 50

_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS


def run_periods(kind: str, transient: int, periods: int) -> tuple[int, int]:
    """Periods of a chunk's runs: ``(total, reference)``.

    ``total`` is ``transient`` plus ``periods`` rounded up to a multiple of
    :data:`BATCHES` (the pair runs that long); the reference run ``A`` of a ``regime``
    chunk runs at least :data:`TAIL` periods, the points its regime is classified from.
    """
    total = int(transient) + -(-int(periods) // BATCHES) * BATCHES
    return total, max(total, TAIL) if kind == "regime" else total


def steps_for_knife(knife: str) -> int:
    """Default steps per period of a full-body chart with ``knife`` (:data:`KNIVES`)."""
    knives.check_knife(knife)
    return DEFAULT_STEPS_PER_PERIOD if knife == "ideal" else \
        int(knives.DEFAULTS[knife]["steps_per_period"])


def build_model(params: SleighParams, *, steps_per_period: int, knife: str = "ideal",
                settings: dict | None = None):
    """The full-body model of one grid point.

    Parameters
    ----------
    params : SleighParams
    steps_per_period : int
    knife : str
        One of :data:`KNIVES`.
    settings : dict, optional
        A physical knife's settings (:func:`knives.settings_for`; default: recommended).

    Returns
    -------
    SleighModel or knives.NativeModel

    Raises
    ------
    ValueError
        For an unknown knife or settings the model refuses.
    """
    knives.check_knife(knife)
    if knife == "ideal":
        if settings:
            raise ValueError("--knife-k needs a physical knife (damper, skate or wheel)")
        return SleighModel(params, steps_per_period=steps_per_period)
    return knives.NativeModel(params, knife, steps_per_period=steps_per_period,
                              **(settings or {}))


def _sims(models, knife, p0, q0):
    """Reference and (unset) perturbed simulations of each model."""
    if knife == "ideal":
        return [SleighSim(m, p0=p0, q0=q0) for m in models], [SleighSim(m) for m in models]
    return ([knives.NativeSim(m, p0=p0, q0=q0) for m in models],
            [knives.NativeSim(m) for m in models])


def _omega_adr(sim) -> int:
    return sim.sm.dof_adr["phi"] if isinstance(sim, SleighSim) else sim.sm.dadr["phi"]


def _state(sim) -> np.ndarray:
    s = np.empty(mujoco.mj_stateSize(sim.model, _SPEC))
    mujoco.mj_getState(sim.model, sim.data, s, _SPEC)
    return s


def _load(sim, s) -> None:
    mujoco.mj_setState(sim.model, sim.data, s, _SPEC)
    mujoco.mj_forward(sim.model, sim.data)


def chunk(kind: str, params: list, opts: dict) -> dict:
    """One chunk of a full-body chart.

    Parameters
    ----------
    kind : {"lyapunov", "regime"}
    params : list of dict
        The grid points' parameters (:meth:`SleighParams.as_dict`), ``B`` of them.
    opts : dict
        ``p0, q0`` (start of every orbit at ``tau = 0``), ``transient``, ``periods``,
        ``steps_per_period``, ``knife``, ``knife_settings`` (a physical knife's, see
        :func:`knives.settings_for`), ``threads`` (rollout threads; the numbers do not
        depend on it).

    Returns
    -------
    dict of ndarray
        ``exponents`` (2, B): ``L1`` and NaN (the pair measures the largest only);
        ``stderr`` (2, B); ``escaped``, ``warned`` (B,); ``regime`` (B,) codes of
        :func:`chaos.classify` with -1 for escape and :data:`WARNED` for a MuJoCo
        warning; ``tail`` (TAIL, 2, B) the last strobe points ``(p, q)`` of ``A``.
    """
    from mujoco import rollout

    if kind not in ("lyapunov", "regime"):
        raise ValueError(f"--kind must be lyapunov or regime with --engine mujoco, got {kind!r}")
    B = len(params)
    transient, periods = int(opts["transient"]), int(opts["periods"])
    spp, threads = int(opts["steps_per_period"]), max(1, int(opts.get("threads", 1)))
    nb_ = BATCHES
    per_batch = -(-periods // nb_)
    periods = per_batch * nb_
    warm = min(transient, WARM)
    knife = opts.get("knife", "ideal")
    models = [build_model(SleighParams(**p), steps_per_period=spp, knife=knife,
                          settings=opts.get("knife_settings")) for p in params]
    A, Bs = _sims(models, knife, opts["p0"], opts["q0"])
    native = knife != "ideal"
    alive = np.ones(B, bool)
    warned = np.zeros(B, bool)
    escaped = np.zeros(B, bool)
    logs = np.zeros(B)
    batch_logs = np.zeros((nb_, B))
    tail = np.full((TAIL, 2, B), np.nan)
    total, run = run_periods(kind, transient, periods)
    datas = [mujoco.MjData(models[0].model) for _ in range(threads)]
    pool = rollout.Rollout(nthread=threads if threads > 1 else 0)
    try:
        for k in range(run):
            pairs = transient - warm <= k < total  # past total: A alone, for its tail
            idx = np.flatnonzero(alive)
            if idx.size == 0:
                break
            if k == max(0, transient - warm):  # the pair starts D0 from A along p
                for i in idx:
                    if native:  # A's full state, R moved D0 faster along the knife
                        _load(Bs[i], _state(A[i]))
                        d, da = Bs[i].data, Bs[i].sm.dadr
                        phi = d.qpos[Bs[i].sm.qadr["phi"]]
                        d.qvel[da["x"]] += D0 * math.cos(phi)
                        d.qvel[da["y"]] += D0 * math.sin(phi)
                        if "spin" in da:  # rolling
                            d.qvel[da["spin"]] += D0 / knives.WHEEL_RADIUS
                        mujoco.mj_forward(Bs[i].model, d)
                        continue
                    pa, qa = A[i].momenta()
                    x, y, phi = A[i].position()
                    Bs[i].set_state(p0=pa + D0, q0=qa, tau0=A[i].tau, x0=x, y0=y, phi0=phi)
            sims = [A[i] for i in idx] + ([Bs[i] for i in idx] if pairs else [])
            start = np.array([_state(s) for s in sims])
            t_end = start[:, 0] + spp * np.array([s.model.opt.timestep for s in sims])
            kw = {}
            if native:  # the yoke's servo command (not part of the state), and a cold solver
                # start for every run: the same numbers whichever thread's MjData runs it
                kw = dict(control=sims[0].model.key_ctrl[0][None, None, :],
                          initial_warmstart=np.zeros((len(sims), sims[0].model.nv)))
            with mujoco_warnings():  # a warned run is a category: MuJoCo's text not printed
                out, _ = pool.rollout([s.model for s in sims], datas, start, nstep=spp, **kw)
            final = out[:, -1]
            # rollout freezes a run at a MuJoCo warning: its time falls short
            bad = ~np.isfinite(final).all(axis=1) | (final[:, 0] < t_end - 0.5 * np.array(
                [s.model.opt.timestep for s in sims]))
            n = idx.size
            for j, i in enumerate(idx):
                if bad[j] or (pairs and bad[n + j]):
                    alive[i], warned[i] = False, True
                    continue
                _load(A[i], final[j])
                pa, qa = A[i].momenta()
                turn = abs(A[i].data.qvel[_omega_adr(A[i])]) * A[i].model.opt.timestep
                if not (abs(pa) < kernels.P_ESCAPE and abs(qa) < kernels.P_ESCAPE
                        and turn < TURN_PER_STEP):
                    alive[i], escaped[i] = False, True
                    continue
                if k >= run - TAIL:
                    tail[k - (run - TAIL), :, i] = (pa, qa)
                if not pairs:
                    continue
                _load(Bs[i], final[n + j])
                pb, qb = Bs[i].momenta()
                d = math.hypot(pb - pa, qb - qa)
                if not (math.isfinite(d) and d > 0):
                    alive[i], warned[i] = False, True
                    continue
                if k >= transient:
                    lg = math.log(d / D0)
                    logs[i] += lg
                    batch_logs[(k - transient) // per_batch, i] += lg
                if native:  # in the full state (a soft knife is off eq 8's manifold)
                    knives.renormalise(Bs[i].model, A[i].data, Bs[i].data, D0 / d)
                    continue
                x, y, phi = A[i].position()
                Bs[i].set_state(p0=pa + (pb - pa) * D0 / d, q0=qa + (qb - qa) * D0 / d,
                                tau0=A[i].tau, x0=x, y0=y, phi0=phi)
    finally:
        pool.close()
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
    return {"exponents": exps, "stderr": stderr, "escaped": escaped, "warned": warned,
            "regime": codes, "tail": tail}
