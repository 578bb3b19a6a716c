"""Attractor statistics of the full body against the reduced model.

On a chaotic attractor two simulations part after a few periods, so agreement is
measured on statistics instead of points:

* the largest Lyapunov exponent of the stroboscopic map, on MuJoCo from two
  full-body states ``d0`` apart in ``(p, q)``, renormalised every period in the full
  state (:func:`.estimator.pair_lyapunov`), and on the reduced model from its
  variational equations (:func:`chaos.lyapunov`);
* the Poincare-section clouds: mean and RMS of ``p`` and ``q``, histograms, and the
  energy distance between the clouds (each scaled by the reduced cloud's standard
  deviations), with its mean and spread over four independent reduced runs as the
  noise floor;
* the random walk of Fig 7: displacements of R over windows of ``window`` periods,
  ``sigma**2`` (half the summed variances of the two components), and
  Kolmogorov-Smirnov tests of the distances against the Rayleigh law with that
  ``sigma`` and of the angles against the uniform law.

The run is cut into a fixed number of independent segments, each started at a
point of the reduced attractor (the same for both engines); segments run on the
sweep executor (:mod:`executor`: local processes or a Dask cluster), and the
numbers do not depend on the executor or the number of workers.  With an output
file the finished segments are kept in a :class:`.store.SweepStore` beside it (a
lock, a digest of the segments' tasks and the code, one part a segment), so an
interrupted run resumes and a run with other arguments into the same file is refused.
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .. import chaos
from ..chaos.measures import (
    SUBBLOCKS,
    batch_means_stderr,
    checked_stderr,
    cloud_statistics,
    energy_distance,
    same_cycle,
)
from ..errors import ArgumentError
from ..params import SleighParams
from ..reduced import kernels
from ..reduced import model as reduced
from ..runtime import executor as _executor
from ..runtime import io as _io
from ..runtime import limits

__all__ = [
    "validate_statistics",
    "Statistics",
    "segment_starts",
    "reduced_statistics",
    "fullbody_segment",
    "SegmentTask",
    "summary",
]

SEGMENTS = 8
D0 = 1e-6  # the separation of the pair (estimator.D0)


@dataclass(frozen=True)
class SegmentTask:
    """One full-body segment of :func:`validate_statistics` (a chunk of the sweep executor).

    Parameters
    ----------
    params : dict
        :meth:`SleighParams.as_dict`.
    p0, q0 : float
        Start at ``tau = 0``, on the attractor already.
    periods, steps_per_period : int
    knife, drive : str
        The realization (:func:`.knives.make_sim`).
    settings : dict
        A physical knife's settings (``k``, ``friction``, ...).
    model : dict, optional
        A user's model as recorded: :func:`.user.from_mjcf`'s arguments and its file's
        ``sha256``.
    factory : callable, optional
        Its simulation's builder (:func:`.user.statistics`).
    """

    params: dict
    p0: float
    q0: float
    periods: int
    steps_per_period: int
    knife: str = "ideal"
    drive: str = "prescribed"
    settings: dict = field(default_factory=dict)
    #: A user's own model, as recorded (:func:`.user.statistics`: its reading's
    #: arguments and its file's ``sha256``); None: the project's.
    model: dict | None = None
    #: Its simulation's builder, ``factory(steps_per_period=, p0=, q0=)`` (picklable; not
    #: part of the task's digest, which ``model`` stands for).
    factory: Callable | None = None


def fullbody_segment(task: SegmentTask) -> dict:
    """One full-body segment: a reference and a perturbed run of the task's realization,
    renormalised every period in the full state (:func:`.estimator.pair_lyapunov`, the
    sequential stepper; a MuJoCo warning stops the command).

    Parameters
    ----------
    task : SegmentTask

    Returns
    -------
    dict
        ``pqxy`` (periods + 1, 4): the strobed ``p, q, x, y`` of the reference run;
        ``logs``: the summed ``log(d/d0)``; ``batch_logs`` (:data:`SUBBLOCKS`,): its
        sums over consecutive blocks (one block where ``periods`` is no multiple of
        :data:`SUBBLOCKS`); for a contact knife also ``use`` and ``ncon``
        (periods,): the share of the lateral friction cone in use and the number of
        contacts, once a period.
    """
    from .estimator import pair_lyapunov
    from .knives import make_sim

    if task.factory is not None:
        A = task.factory(steps_per_period=task.steps_per_period, p0=task.p0, q0=task.q0)
    else:
        A = make_sim(
            SleighParams(**task.params),
            knife=task.knife,
            drive=task.drive,
            steps_per_period=task.steps_per_period,
            p0=task.p0,
            q0=task.q0,
            **task.settings,
        )
    periods = int(task.periods)
    out = np.empty((periods + 1, 4))
    out[0] = (*A.momenta(), *A.position()[:2])
    use, ncon = np.full(periods, np.nan), np.zeros(periods, int)

    def observe(k, i, a, p, q):
        x, y, _ = a.position()
        out[k + 1] = (p, q, x, y)
        if a.contact_knife:
            _, _, use[k], ncon[k] = a.contact()

    nb = SUBBLOCKS if periods % SUBBLOCKS == 0 else 1
    r = pair_lyapunov([A], periods=periods, batches=nb, d0=D0, observe=observe)
    res = {"pqxy": out, "logs": float(r["logs"][0]), "batch_logs": r["batch_logs"][:, 0]}
    if A.contact_knife:
        res.update(use=use, ncon=ncon)
    return res


def _reduced_segment(prm, p0, q0, periods):
    tr = reduced.trajectory(prm, p0, q0, periods, samples=2)
    return np.column_stack([tr.poincare_p, tr.poincare_q, tr.x[::2], tr.y[::2]])


#: Statistics whose standard errors over the segments are reported (``*_fullbody_stderr``).
_SE = ("p_rms", "q_rms", "sigma2")
#: Independent reduced runs for the energy distance's noise floor.
NFLOOR = 4
#: Periods of the reduced orbit left out between the end of one segment and the start of
#: the next (a decorrelation gap: the section's autocorrelation at the test points has
#: fallen below 0.05 after a few periods).
START_GAP = 37

#: How far (relative to ``max(1, |p|)``) the twin that checks the segments' orbit is an
#: attractor starts from it (:func:`segment_starts`).
TWIN_OFFSET = 1e-9


def segment_starts(
    params: SleighParams,
    p0: float,
    q0: float,
    *,
    transient: int,
    segments: int,
    length: int,
    segment_set: int = 0,
) -> np.ndarray:
    """Starts of :func:`validate_statistics`' segments: points of the reduced attractor.

    The reduced model runs ``transient`` periods from ``(p0, q0)``; from there the starts
    are taken ``length + START_GAP`` periods apart along that one orbit, so each segment
    (``length`` periods from its start) ends :data:`START_GAP` periods before the next
    begins and no two segments share a period of the reduced orbit: ``segments`` for the
    engines, then ``NFLOOR * segments`` for the energy distance's noise floor.  Set ``j``
    takes the ``j``-th such stretch (set 0 the first), so the segments of different sets,
    and the floor's, are disjoint stretches too.

    Parameters
    ----------
    params : SleighParams
    p0, q0 : float
        The reduced orbit's start.
    transient : int
        Periods before the first start.
    segments : int
        Starts a set.
    length : int
        Periods of each segment (``>= 1``).
    segment_set : int
        Which set (sets and the floor's clouds come from disjoint stretches).

    Returns
    -------
    ndarray, shape ((1 + NFLOOR) * segments, 2)
        ``(p, q)`` at ``tau = 0``.

    Raises
    ------
    reduced.DivergenceError
        When the orbit escapes during the transient, or it is no attractor: a start
        :data:`TWIN_OFFSET` off it escapes within the stretch.
    """
    length = kernels.check_count(length, 1, "length")
    n = (1 + NFLOOR) * segments
    step = length + START_GAP
    start = reduced.poincare_map(params, p0, q0, transient, on_escape="truncate")
    if len(start) < transient + 1:
        raise reduced.DivergenceError("the orbit escapes: no attractor to take statistics of")
    m = step * n * (segment_set + 1)
    along = reduced.poincare_map(params, *start[-1], m)  # type: ignore[call-arg]  # *ndarray: (p, q)
    # an attractor attracts: a start TWIN_OFFSET away stays bounded over the same stretch
    # (an orbit that sits on an unstable fixed point, Fig 5a's s = 0 from p = q = 0, does
    # not: any start off it grows without bound)
    p, q = start[-1]
    twin = reduced.poincare_map(
        params, p + TWIN_OFFSET * max(1.0, abs(p)), q, m, on_escape="truncate"
    )
    if len(twin) < m + 1:
        raise reduced.DivergenceError(
            f"there is no attractor: the orbit from (p0, q0) = ({p0:g}, {q0:g}) stays on an "
            f"unstable invariant set, and a start {TWIN_OFFSET:g} off it grows without bound "
            f"(it escapes after {len(twin) - 1} periods); start elsewhere"
        )
    return along[::step][segment_set * n : (segment_set + 1) * n]


def reduced_statistics(
    params: SleighParams, starts: np.ndarray, periods: int, *, window: int
) -> dict:
    """The reduced model's side of :func:`validate_statistics` from given segment starts.

    Parameters
    ----------
    params : SleighParams
    starts : ndarray, shape (segments, 2)
        ``(p, q)`` at ``tau = 0`` (:func:`segment_starts`' first rows).
    periods : int
        Periods of each segment.
    window : int
        Periods per random-walk window (at most a quarter of a segment: clipped).

    Returns
    -------
    dict
        :func:`cloud_statistics`' keys, and ``lyap`` (the largest Lyapunov exponent from the
        variational equations, the segments' mean), ``lyap_stderr`` (the larger of
        ``lyap_stderr_segments`` and ``lyap_stderr_batch``, batch means over each segment's
        batches), ``lyap_segments``,
        ``verdict`` (the convergence rule's regime code: chaotic when every segment's
        verdict is, else the first other one), ``scale`` (the cloud's standard deviations, the energy distance's unit),
        ``segments_pqxy`` (the segments), ``window`` (the one used).
    """
    starts = np.asarray(starts, float)
    segments = len(starts)
    window = max(1, min(int(window), periods // 4))
    red = [_reduced_segment(params, s[0], s[1], periods) for s in starts]
    # reduced Lyapunov exponent: variational equations, same segments and the same number
    # of periods (lyapunov_batch rounds its periods up to a multiple of the batch count)
    # (one batch: the numbers of chaos.lyapunov run on each segment alone)
    nbatch = next((b for b in (5, 4, 3, 2) if periods % b == 0), periods)
    ly = chaos.lyapunov_verdicts(
        np.repeat(kernels.pack(params)[:, None], segments, axis=1),
        starts[:, 0],
        starts[:, 1],
        transient=0,
        periods=periods,
        batches=nbatch,
    )
    lr = list(ly["exponents"][0])
    lr_se = float(np.std(lr, ddof=1) / math.sqrt(segments)) if segments > 1 else math.nan
    # checked, as the cloud's errors are, by batch means over the segments' batches
    lr_be = batch_means_stderr(ly["batch_exponents"][:, 0, :].T)
    # the segments' chaos by the convergence rule: chaotic when every segment is
    verdicts = ly["verdict"]
    bad = verdicts[verdicts != chaos.REGIMES["chaotic"]]
    verdict = int(bad[0]) if bad.size else chaos.REGIMES["chaotic"]
    out = cloud_statistics(red, window=window)
    scale = out["cloud"].std(axis=0)
    scale[scale == 0] = 1.0
    out.update(
        lyap=float(np.mean(lr)),
        lyap_stderr=max(lr_se, lr_be) if math.isfinite(lr_be) else lr_se,
        lyap_stderr_segments=lr_se,
        lyap_stderr_batch=lr_be,
        lyap_segments=lr,
        verdict=verdict,
        scale=scale,
        segments_pqxy=red,
        window=window,
    )
    return out


#: The keys of a contact knife in :class:`Statistics` (None for the others).
CONTACT_KEYS = (
    "friction_saturated_fraction",
    "friction_use_max",
    "lifted_off_fraction",
    "sliding",
    "lifted_off",
    "knife_verdict",
)


@dataclass(frozen=True)
class Statistics:
    """The full body's attractor against the reduced model's (:func:`validate_statistics`).

    ``*`` is ``fullbody`` or ``reduced``; the standard errors are over the segments (None
    where too few segments or windows give one).  :meth:`to_dict` is the JSON of
    ``validate --statistics --json`` and of the ``--out`` file.

    Parameters
    ----------
    lyap_fullbody, lyap_fullbody_stderr, lyap_reduced, lyap_reduced_stderr : float
        The largest Lyapunov exponent a period, the segments' mean, and its error.
    p_rms_fullbody, p_rms_reduced, q_rms_fullbody, q_rms_reduced : float
        RMS ``p`` and ``q`` over the strobed clouds.
    p_mean_fullbody, p_mean_reduced, q_mean_fullbody, q_mean_reduced : float
        Their means.
    p_rms_fullbody_stderr, p_rms_reduced_stderr : float or None
        The errors of RMS ``p``.
    q_rms_fullbody_stderr, q_rms_reduced_stderr : float or None
        The errors of RMS ``q``.
    sigma2_fullbody_stderr, sigma2_reduced_stderr : float or None
        The errors of ``sigma**2``.
    energy_distance, energy_distance_floor, energy_distance_floor_sd : float
        The energy distance between the two clouds (scaled), and the mean and standard
        deviation of that of :data:`NFLOOR` independent reduced clouds (the noise floor).
    sigma2_fullbody, sigma2_reduced : float
        ``sigma**2`` of the random walk of R.
    ks_angle_p, ks_angle_p_reduced : float
        Kolmogorov-Smirnov p-values of uniform walk angles (full body, reduced).
    ks_rayleigh_p_fullbody, ks_rayleigh_p_reduced : float
        The same for Rayleigh-distributed step lengths.
    cycle_distance : float or None
        For a periodic attractor, how far apart the two engines' cycles are.
    regime : str
        The reduced attractor's regime (:func:`sleigh_mj.chaos.classify`).
    window : int
        Periods a step of the walk.
    periods, segment_set, segments, steps_per_period : int
        Periods per engine, the independent set of starts, segments, MuJoCo steps a
        period.
    params : dict
        :meth:`SleighParams.as_dict`.
    knife, drive : str
        The realization.
    knife_settings : dict
        Its settings as used.
    friction_saturated_fraction, friction_use_max, lifted_off_fraction : float or None
        Contacts only: the share of the periods with the lateral friction saturated, the
        largest use of the cone, the share with no contact.
    sliding, lifted_off : bool or None
        Contacts only: whether it slid, whether it left the floor.
    knife_verdict : str or None
        Contacts only: ``"holds"`` or how the blade failed.
    clouds : dict or None
        With ``keep_clouds``: ``cloud_*`` (n, 2), ``cloud_reduced2``, the histograms
        ``hist_{p,q}_edges``, ``hist_{p,q}_*``, ``path_fullbody``, ``walk_{r,theta}_*``.
    mujoco_version : str
        The MuJoCo the full body ran on.
    executor_runs : list or None
        With ``out``: each run's provenance (:meth:`.runtime.store.SweepStore.record_run`).
    """

    lyap_fullbody: float
    lyap_fullbody_stderr: float
    lyap_reduced: float
    lyap_reduced_stderr: float
    p_rms_fullbody: float
    p_rms_reduced: float
    q_rms_fullbody: float
    q_rms_reduced: float
    p_mean_fullbody: float
    p_mean_reduced: float
    q_mean_fullbody: float
    q_mean_reduced: float
    p_rms_fullbody_stderr: float | None
    p_rms_reduced_stderr: float | None
    q_rms_fullbody_stderr: float | None
    q_rms_reduced_stderr: float | None
    sigma2_fullbody_stderr: float | None
    sigma2_reduced_stderr: float | None
    energy_distance: float
    energy_distance_floor: float
    energy_distance_floor_sd: float
    sigma2_fullbody: float
    sigma2_reduced: float
    ks_angle_p: float
    ks_angle_p_reduced: float
    ks_rayleigh_p_fullbody: float
    ks_rayleigh_p_reduced: float
    cycle_distance: float | None
    regime: str
    window: int
    periods: int
    segment_set: int
    segments: int
    steps_per_period: int
    params: dict
    knife: str
    drive: str
    knife_settings: dict
    friction_saturated_fraction: float | None = None
    friction_use_max: float | None = None
    lifted_off_fraction: float | None = None
    sliding: bool | None = None
    lifted_off: bool | None = None
    knife_verdict: str | None = None
    clouds: dict | None = None
    mujoco_version: str = ""
    executor_runs: list | None = None

    @property
    def contact(self) -> bool:
        """The knife is a contact (its :data:`CONTACT_KEYS` are numbers)."""
        return self.knife_verdict is not None

    def to_dict(self) -> dict:
        """The JSON's keys and values.

        Returns
        -------
        dict
            Every field by name, but the contact's keys only for a contact knife, the
            clouds' keys (flat) only with ``keep_clouds`` and ``executor_runs`` only with
            ``out``.
        """
        skip = {"clouds", "executor_runs", *(() if self.contact else CONTACT_KEYS)}
        out = {
            f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name not in skip
        }
        out["params"], out["knife_settings"] = dict(self.params), dict(self.knife_settings)
        out.update(self.clouds or {})
        if self.executor_runs is not None:
            out["executor_runs"] = self.executor_runs
        return out


#: The statistics both engines are compared on: key to (short label, the summary's label).
COMPARED = {
    "lyap": ("exponent", "largest Lyapunov exponent"),
    "p_rms": ("RMS p", "RMS p"),
    "q_rms": ("RMS q", "RMS q"),
    "sigma2": ("sigma**2", "random-walk sigma^2"),
}
#: The engines' attractors agree (:func:`verdict`) when the energy distance is at most
#: this times its noise floor.
FLOOR_FACTOR = 2.0
#: ... and exponent, RMS ``p``, RMS ``q`` and ``sigma**2`` within this many combined errors.
AGREE_Z = 3.0


def verdict(res: Statistics | dict) -> str:
    """The verdict line of :func:`validate_statistics`: the engines' attractors agree when
    the largest exponent, RMS ``p``, RMS ``q`` and ``sigma**2`` each lie within
    :data:`AGREE_Z` combined standard errors of the segments and the energy distance is at
    most :data:`FLOOR_FACTOR` times its noise floor; else which do not (a knife that slid
    or lifted off is named first).

    Parameters
    ----------
    res : Statistics or dict
        Its result or its JSON.

    Returns
    -------
    str
    """
    out = res.to_dict() if isinstance(res, Statistics) else res
    bad = []
    if out.get("knife_verdict") not in (None, "holds"):
        bad.append(f"the knife {out['knife_verdict']}")
    for k, (lab, _) in COMPARED.items():
        a, b = out[f"{k}_fullbody"], out[f"{k}_reduced"]
        ea, eb = out.get(f"{k}_fullbody_stderr"), out.get(f"{k}_reduced_stderr")
        if ea is None or eb is None or not (math.isfinite(ea) and math.isfinite(eb)):
            continue  # too few segments for an error: not judged
        z = abs(a - b) / math.hypot(ea, eb) if ea or eb else math.inf * abs(a - b)
        if not z <= AGREE_Z:
            bad.append(f"{lab} {a:.4g} against {b:.4g} ({z:.1f} combined errors)")
    ratio = out["energy_distance"] / out["energy_distance_floor"]
    if not ratio <= FLOOR_FACTOR:
        bad.append(f"energy distance {ratio:.2g} times its noise floor")
    if bad:
        return "DIFFER: " + "; ".join(bad)
    return (
        f"agree (exponent, RMS p, RMS q and sigma**2 within {AGREE_Z:g} combined errors, "
        f"energy distance {ratio:.2g} times its noise floor, at most {FLOOR_FACTOR:g})"
    )


def _realization(knife, knife_k, drive, settings, factory, model, steps) -> tuple:
    """The drive and the settings checked: a project's knife's (its recommended settings,
    ``knife_k`` and the given ones applied), or a user's model's (recorded as given)."""
    from . import knives

    if factory is None:
        drive = knives.check_knife(knife, drive, knife_k)
        return drive, knives.settings_for(knife, knife_k, settings)
    if steps is None or model is None:
        raise ValueError("factory= needs model= and steps_per_period= (user.statistics)")
    return drive, {}


def _default_steps(params, knife, drive, settings, starts) -> int:
    """The ideal knife's ``statistics`` steps (``steps_by_use``); a physical knife's stable
    ones from the segments' starts."""
    from . import knives

    cls = knives.knife_class(knife)
    if cls.steps_by_use is not None:
        return cls.steps_by_use["statistics"]
    return knives.stable_steps(params, knife=knife, starts=starts, drive=drive, settings=settings)


def validate_statistics(
    params: SleighParams,
    *,
    p0: float = 0.5,
    q0: float = 0.0,
    periods: int = 2000,
    transient: int = 200,
    steps_per_period: int | None = None,
    window: int = 20,
    segments: int = SEGMENTS,
    segment_set: int = 0,
    workers: int | None = None,
    scheduler: str | None = None,
    quiet: bool = True,
    keep_clouds: bool = False,
    knife: str = "ideal",
    knife_k: float | None = None,
    drive: str | None = None,
    settings: dict | None = None,
    out: str | None = None,
    command: str = "",
    model: dict | None = None,
    factory: Callable | None = None,
) -> Statistics:
    """Compare the attractor statistics of both engines.

    Parameters
    ----------
    params : SleighParams
    p0, q0 : float
        Start of the reduced transient that finds the attractor.
    periods : int
        Periods of each engine in all (split over ``segments``).
    transient : int
        Periods of the reduced model discarded before the first segment.
    steps_per_period : int, optional
        MuJoCo steps per period.  Default: 1600 for the ideal knife (RK4, ~1e-7 per
        period at Fig 10's ``eps = 1``); for a physical knife its recommended ones, raised
        where they are unstable from the segments' starts (:func:`.knives.stable_steps`).
    window : int
        Periods per random-walk window (at most a quarter of a segment).
    segments : int
        Independent segments (fixed, so the numbers do not depend on ``workers``).
    segment_set : int
        Which set of segment starts (:func:`segment_starts`): sets 0, 1, ... start on
        disjoint stretches of the reduced attractor, so two sets are independent samples.
    workers : int, optional
        Processes (default: all cores).
    knife, knife_k : str, float, optional
        The knife edge's realization (:data:`knives.KNIVES`) and its damping or
        friction coefficient.
    drive : str, optional
        ``prescribed`` (the exact drive: ``ideal``, and ``damper`` on
        ``models/sleigh_damper.xml``) or ``yoke`` (the Scotch yoke, the physical knives'
        default).
    settings : dict, optional
        A physical knife's other settings (:class:`.knives.NativeModel`'s keywords:
        ``load``, ``solref``, ``servo``, ...) over its recommended ones.
    scheduler : str, optional
        Run the segments on a Dask cluster (see :func:`executor.executor`).
    out : str, optional
        A ``.json`` file for the result (checked before any work); the finished segments
        are kept in ``out + ".parts/"`` (:class:`.store.SweepStore`: locked, with a digest
        of every segment's task, the kernels' code and MuJoCo's version) until it is
        written, so a rerun resumes; the result then has ``executor_runs``.
    command : str
        The command line, recorded with each run.
    model, factory : dict, callable, optional
        A user's own model (:func:`.user.statistics` gives both): its record (stored with
        the result and in the resumable parts' digest) and its simulation's builder,
        ``factory(steps_per_period=, p0=, q0=)``; ``knife``, ``drive`` are then only
        recorded, ``params`` are those read and ``steps_per_period`` must be given.
    quiet : bool
        No progress bar.
    keep_clouds : bool
        Keep the clouds and histograms in the result.

    Returns
    -------
    Statistics
        The two attractors' exponents, RMS and means with their errors over the
        segments, the energy distance against its noise floor, the random walk's
        statistics, the regime and the run; for a contact knife whether it held; with
        ``keep_clouds`` also the clouds and histograms.
    """
    from . import crossval, knives
    from . import ideal as fullbody

    drive, settings = _realization(
        knife, knife_k, drive, settings, factory, model, steps_per_period
    )
    periods = kernels.check_count(periods, 1, "periods")
    transient = kernels.check_count(transient, 0, "transient")
    segments = kernels.check_count(segments, 1, "segments")
    segment_set = kernels.check_count(segment_set, 0, "segment_set")
    workers = _executor.check_workers(workers)
    _executor.check_scheduler(scheduler)
    if periods < 2 * segments:
        raise ArgumentError("periods", f"{{arg}} must be >= {2 * segments}, got {periods}")
    crossval.check_fullbody_run(periods, 16, steps_per_period)
    fullbody.check_params(params)
    # the reduced transient below (reduced.poincare_map's own check, in this call's words)
    limits.check_run(transient, kernels.steps_for(params), names="transient")
    limits.check_memory(16.0 * (transient + 1), names="transient")
    from ..runtime import store

    path = None if out is None else store.check_out(out, suffix=".json", what="statistics run")
    # another study's unfinished parts (a verdict's) are refused before the probe
    store.refuse_other_command(path, "validate --statistics", what="statistics run")
    per_seg = periods // segments
    starts = segment_starts(
        params,
        p0,
        q0,
        transient=transient,
        segments=segments,
        length=per_seg,
        segment_set=segment_set,
    )
    steps_per_period = steps_per_period or _default_steps(
        params, knife, drive, settings, starts[:segments]
    )
    crossval.check_fullbody_run(periods, 16, steps_per_period)
    fb_tasks = [
        SegmentTask(
            params.as_dict(),
            float(s[0]),
            float(s[1]),
            per_seg,
            int(steps_per_period),
            knife,
            drive,
            settings,
            model,
            factory,
        )
        for s in starts[:segments]
    ]
    workers = max(1, min(int(workers or os.cpu_count() or 1), segments))
    st: store.SweepStore | store.NoStore = store.NoStore()
    if path is not None:
        import mujoco

        st = store.SweepStore(
            path,
            {
                "command": "validate --statistics",
                "tasks": [
                    {
                        f.name: getattr(t, f.name)
                        for f in dataclasses.fields(t)
                        if f.name != "factory"
                    }
                    for t in fb_tasks
                ],
                "mujoco": mujoco.__version__,
            },
            what="statistics run",
            part="segment{:04d}.npz",
        )

    def check(i, r):  # a segment of per_seg periods
        if r["pqxy"].shape != (per_seg + 1, 4) or r["logs"].shape != ():
            raise ValueError(f"its p, q, x, y are {r['pqxy'].shape}, not {(per_seg + 1, 4)}")
        if r.get("batch_logs") is None or r["batch_logs"].ndim != 1:
            raise ValueError("it holds no batch sums of its exponent (an older version's)")

    got: dict = {}
    # the executor opens first: a bad or unreachable scheduler leaves nothing behind
    with (
        _executor.executor(workers=workers, scheduler=scheduler) as ex,
        st,
        _io.progress(segments, desc="full body", quiet=quiet) as bar,
    ):
        got.update(  # 0-d arrays back to the numbers they were
            {
                i: {k: v.item() if v.ndim == 0 else v for k, v in r.items()}
                for i, r in st.done(segments, check).items()
            }
        )
        bar.update(len(got))
        todo = {i: t for i, t in enumerate(fb_tasks) if i not in got}
        runs = (
            st.record_run(ex, todo=len(todo), total=segments, command=command) if todo else st.runs
        )

        def done(i, r):
            st.save(i, r)
            got[i] = r

        _executor.run_chunks(ex, fullbody_segment, todo, done, bar=bar)
    results = [got[i] for i in range(segments)]
    full = [r["pqxy"] for r in results]
    red = reduced_statistics(params, starts[:segments], per_seg, window=window)
    floors = [
        np.vstack(
            [
                _reduced_segment(params, s[0], s[1], per_seg)[1:, :2]
                for s in starts[segments * (j + 1) : segments * (j + 2)]
            ]
        )
        for j in range(NFLOOR)
    ]
    lr = red["lyap_segments"]
    lf = [r["logs"] / per_seg for r in results]
    lf_blocks = np.array([r["batch_logs"] * (r["batch_logs"].size / per_seg) for r in results])
    fb = cloud_statistics(full, window=red["window"])
    F, R, R2 = fb["cloud"], red["cloud"], floors[0]
    scale = red["scale"]
    wf, wr = fb["walk"], red["walk"]
    tail_f = full[0][-chaos.CLASSIFY_TAIL :, :2]
    tail_r = red["segments_pqxy"][0][-chaos.CLASSIFY_TAIL :, :2]
    regime = chaos.classify(tail_r, [float(np.mean(lr)), -1.0], verdict=red["verdict"])
    d: dict = {
        "lyap_fullbody": float(np.mean(lf)),
        "lyap_fullbody_stderr": checked_stderr(lf, lf_blocks),
        "lyap_reduced": float(np.mean(lr)),
        "lyap_reduced_stderr": red["lyap_stderr"],
        "p_rms_fullbody": float(np.sqrt((F[:, 0] ** 2).mean())),
        "p_rms_reduced": float(np.sqrt((R[:, 0] ** 2).mean())),
        "q_rms_fullbody": float(np.sqrt((F[:, 1] ** 2).mean())),
        "q_rms_reduced": float(np.sqrt((R[:, 1] ** 2).mean())),
        "p_mean_fullbody": float(F[:, 0].mean()),
        "p_mean_reduced": float(R[:, 0].mean()),
        "q_mean_fullbody": float(F[:, 1].mean()),
        "q_mean_reduced": float(R[:, 1].mean()),
        **{
            # None where too few segments or windows give none (as JSON writes it)
            f"{k}_{e}_stderr": d[f"{k}_stderr"] if math.isfinite(d[f"{k}_stderr"]) else None
            for k in _SE
            for e, d in (("fullbody", fb), ("reduced", red))
        },
        "energy_distance": energy_distance(F, R, scale),
        "energy_distance_floor": float(
            np.mean(fl := [energy_distance(X, R, scale) for X in floors])
        ),
        "energy_distance_floor_sd": float(np.std(fl, ddof=1)),
        "sigma2_fullbody": wf["sigma2"],
        "sigma2_reduced": wr["sigma2"],
        "ks_angle_p": wf["ks_angle_p"],
        "ks_angle_p_reduced": wr["ks_angle_p"],
        "ks_rayleigh_p_fullbody": wf["ks_rayleigh_p"],
        "ks_rayleigh_p_reduced": wr["ks_rayleigh_p"],
        "cycle_distance": same_cycle(tail_f, tail_r) if regime.period else None,
        "regime": regime.kind,
        "window": red["window"],
        "periods": per_seg * segments,
        "segment_set": int(segment_set),
        "segments": segments,
        "steps_per_period": int(steps_per_period),
        "params": params.as_dict(),
        "knife": knife,
        "drive": drive,
        "knife_settings": settings,
    }
    if "use" in results[0]:
        # a blade that slides or lifts off is reported as such, not as a small error
        use = np.concatenate([r["use"] for r in results])
        ncon = np.concatenate([r["ncon"] for r in results])
        sat = float((use >= knives.SATURATION).mean())
        d.update(
            friction_saturated_fraction=sat,
            friction_use_max=float(np.nanmax(use)),
            lifted_off_fraction=float((ncon == 0).mean()),
            sliding=sat > 0,
            lifted_off=bool((ncon == 0).any()),
        )
        bad = [f"slides (lateral friction saturated in {sat:.1%} of the periods)"] if sat else []
        bad += [f"lifts off ({(ncon == 0).mean():.1%} of the periods)"] if (ncon == 0).any() else []
        d["knife_verdict"] = "; ".join(bad) if bad else "holds"
    if keep_clouds:
        edges_p = np.histogram_bin_edges(np.concatenate([F[:, 0], R[:, 0]]), 40)
        edges_q = np.histogram_bin_edges(np.concatenate([F[:, 1], R[:, 1]]), 40)
        d["clouds"] = dict(
            cloud_fullbody=F,
            cloud_reduced=R,
            cloud_reduced2=R2,
            hist_p_edges=edges_p,
            hist_q_edges=edges_q,
            hist_p_fullbody=np.histogram(F[:, 0], edges_p)[0],
            hist_p_reduced=np.histogram(R[:, 0], edges_p)[0],
            hist_q_fullbody=np.histogram(F[:, 1], edges_q)[0],
            hist_q_reduced=np.histogram(R[:, 1], edges_q)[0],
            path_fullbody=np.vstack([f[:, 2:] for f in full]),
            walk_r_fullbody=wf["r"],
            walk_theta_fullbody=wf["theta"],
            walk_r_reduced=wr["r"],
            walk_theta_reduced=wr["theta"],
        )
    d["mujoco_version"] = _io.mujoco_version()
    # with a file: the segments' provenance, then the file; the parts go
    res = Statistics(**d, executor_runs=None if path is None else runs)
    if path is not None:
        _io.write_json(path, res.to_dict(), default=_io.plain)
        st.finish()
    return res


def summary(res: Statistics | dict) -> str:
    """A short human-readable report of :func:`validate_statistics`.

    Parameters
    ----------
    res : Statistics or dict
        Its result, or the result's JSON (:meth:`Statistics.to_dict`, e.g. a saved
        ``--out`` file read back).

    Returns
    -------
    str
    """
    from . import knives

    out = res.to_dict() if isinstance(res, Statistics) else res

    knife = out.get("knife", knives.KNIVES[0])
    if knife in knives.KNIVES:
        how = (
            f"the {knife} knife, drive {out.get('drive')}, implicit"
            if knives.knife_class(knife).physical
            else f"the {knife} knife, RK4"
        )
    else:  # a user's model (user.statistics): its knife and drive as given
        which = "the exact knife" if knife == "exact" else "the model's own knife"
        how = f"{which}, drive {out.get('drive')}"
    rows = [
        f"attractor statistics, {out['periods']} periods per engine in {out['segments']} "
        f"segments (MuJoCo, {how}, {out['steps_per_period']} steps/period); "
        f"regime: {out['regime']}"
    ]
    if out.get("knife_settings"):
        rows.append(
            "  knife settings: "
            + ", ".join(f"{k}={v:g}" for k, v in sorted(out["knife_settings"].items()))
        )
    if "knife_verdict" in out:  # a contact knife: whether it held
        rows.append(
            f"  the knife {out['knife_verdict']} (lateral friction saturated in "
            f"{out['friction_saturated_fraction']:.1%} of the periods, off the floor in "
            f"{out['lifted_off_fraction']:.1%})"
        )
    for k, (_, lab) in COMPARED.items():
        a, b = out[f"{k}_fullbody"], out[f"{k}_reduced"]
        rel = abs(a - b) / abs(b) if b else math.nan
        rows.append(f"  {lab:<28} full body {a: .5g}   reduced {b: .5g}   (rel. diff {rel:.1%})")
    rows.append(
        f"  energy distance {out['energy_distance']:.3g} (noise floor "
        f"{out['energy_distance_floor']:.3g} +- {out['energy_distance_floor_sd']:.2g})"
    )
    rows.append(
        f"  uniform angles: KS p = {out['ks_angle_p']:.3g} (full body), "
        f"{out['ks_angle_p_reduced']:.3g} (reduced)"
    )
    if out.get("cycle_distance") is not None:
        rows.append(f"  distance between the two engines' cycles: {out['cycle_distance']:.2e}")
    return "\n".join(rows)
