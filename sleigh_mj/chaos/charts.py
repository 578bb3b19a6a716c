"""Orbit diagrams and parameter charts of the stroboscopic map (Figs 4, 8, 9, 11, 12).

* :func:`orbit_diagram`: ``q`` on the attractor against one parameter, the
  attractor continued from each value to the next (Fig 9), with the largest
  Lyapunov exponent and the asymmetry of the orbit under eq 9 beside it.
* :func:`chart`: a grid over two parameters of the largest Lyapunov exponent
  (Figs 8b, 11, 12), the regime by period (Fig 8a) or the parametric
  instability of eq 24 from its monodromy multipliers (Fig 4).  Axes may also
  run over the initial conditions ``p0``, ``q0``; every other point starts from
  the same state.  Points are computed in fixed chunks of
  :data:`CHUNK` (a batch for the vectorised kernels), the chunks are spread
  over the sweep executor (:mod:`executor`: local processes or a Dask
  cluster), and each finished chunk is written to disk at once (atomically,
  under a name unique to the process) beside the output, so an interrupted run
  resumes where it stopped.  The numbers do not depend on the executor or the
  number of workers.  With ``engine="mujoco"`` the lyapunov and regime charts
  are computed from full-body MuJoCo runs instead (:mod:`sleigh_mj.fullbody.charts`).
  The folder of parts is a :class:`.store.SweepStore`: a lock file with the
  process id (a second run on the same ``out`` while the first is alive is
  refused with one line naming it), a manifest whose digest covers the chart's
  arguments and the kernels' code (another chart's folder is refused), parts
  with that digest inside (a damaged or foreign part is recomputed, with a note
  on stderr naming it).  The work and memory of a grid are estimated first and
  refused beyond :mod:`sleigh_mj.runtime.limits`.

* :func:`basins`: a grid over starts ``(p0, q0)`` labelled by the attractor each
  reaches (:func:`chaos.identify_attractors`), with ``basin_fractions`` (Fig 11b).

Escaped points (unbounded growth) are a category of their own (regime code
-1, exponent NaN with ``escaped`` True), never a colour of the exponent map;
so are full-body runs that MuJoCo stopped (regime code -2, ``warned``).
"""

from __future__ import annotations

import math
import os
import re
import sys
from dataclasses import dataclass

import numpy as np

from .. import chaos
from ..errors import ArgumentError
from ..params import PARAM_NAMES, PARAM_SYMBOLS, SleighParams
from ..reduced import kernels
from ..reduced import model as reduced
from ..runtime import io as _io
from ..runtime import limits, store

__all__ = [
    "counts",
    "orbit_diagram",
    "chart",
    "basins",
    "parse_range",
    "CHART_KINDS",
    "CHUNK",
    "FULLBODY_CHUNK",
    "ENGINES",
    "START_NAMES",
    "plot_chart",
    "plot_orbit_diagram",
]

CHUNK = 32
#: Points per chunk of a full-body chart (each point costs seconds; see the README).
FULLBODY_CHUNK = 8
#: Chart engines other than the reduced model: the module that computes each one's points,
#: imported by name on first use.  Such a module provides ``VERSION``, ``WARM``,
#: ``check_knife``, ``knife_settings``, ``steps_for_knife``, ``run_periods``,
#: ``build_model`` and ``chunk`` (:mod:`sleigh_mj.fullbody.charts` is the one); this
#: package never imports it itself (``tests/test_architecture.py``'s ``PLUGINS``).
ENGINE_MODULES = {"mujoco": "sleigh_mj.fullbody.charts"}
ENGINES = ("reduced", *ENGINE_MODULES)
#: The knife edge of the reduced model, its only one (a chart with another needs a full-body
#: engine).
REDUCED_KNIFE = "ideal"


def _engine(name: str):
    """The module of the chart engine ``name`` (:data:`ENGINE_MODULES`)."""
    import importlib

    return importlib.import_module(ENGINE_MODULES[name])


CHART_KINDS = ("lyapunov", "regime", "instability", "basins")
#: Axes over initial conditions (at ``tau = 0``) rather than parameters.
START_NAMES = ("p0", "q0")
_AXIS_LABELS = {
    **PARAM_SYMBOLS,
    "p0": r"$p_0$ (initial momentum)",
    "q0": r"$q_0$ (initial angular momentum)",
}


def parse_range(text: str, name: str) -> tuple[str, float, float, int]:
    """Parse ``NAME:START:STOP:COUNT`` (``COUNT >= 1``; ``NAME`` one of the seven parameters,
    or ``p0``/``q0`` for an axis over initial conditions).

    Parameters
    ----------
    text : str
    name : str
        The argument the range is given for (``"vary"``, ``"x"``, ``"y"``), named in a
        refusal.

    Returns
    -------
    tuple of (str, float, float, int)
        ``(NAME, START, STOP, COUNT)``.

    Raises
    ------
    ArgumentError
        Naming ``name`` and the expected form.
    """
    parts = str(text).split(":")
    if len(parts) != 4:
        raise ArgumentError(name, f"{_FORM}, got {text!r}")
    try:
        n = float(parts[3])
        n = int(n) if math.isfinite(n) and n == int(n) else parts[3]
        rng = (parts[0], float(parts[1]), float(parts[2]), n)
    except ValueError:
        raise ArgumentError(name, f"{_FORM}, got {text!r}") from None
    return _check_range(rng, name, text)


#: The form of a range, for a refusal naming its argument (``{arg}``).
_FORM = (
    f"{{arg}} must be NAME:START:STOP:COUNT with NAME in "
    f"{', '.join(PARAM_NAMES + START_NAMES)} and COUNT an integer >= 1"
)


def _within(name, e: ValueError) -> ArgumentError:
    """The refusal ``e`` of a value of the range ``name`` quoted after it (``"x: mu must
    satisfy ..."``), its own arguments kept (renumbered after ``name``) so that each is
    written with the caller's names."""
    if not isinstance(e, ArgumentError):
        return ArgumentError(name, f"{{arg}}: {e}")
    k = len(e.names)

    def renumber(m):
        if m.group(1) == "":
            return "/".join(f"{{arg{i + 1}}}" for i in range(k))
        i = int(m.group(1))
        return f"{{arg{i + 1}}}" if i < k else m.group(0)

    return ArgumentError(
        (name, *e.names), "{arg0}: " + re.sub(r"\{arg(\d*)\}", renumber, e.template)
    )


def _counts(label: str, names, check, *args, **kw) -> None:
    """``check(*args, names=names, **kw)`` (a :mod:`.limits` check) with its refusal naming
    the arguments as ``label`` (``"{arg0}/{arg1} counts/{arg2}"``: a grid's counts)."""
    try:
        check(*args, names=names, **kw)
    except ArgumentError as e:
        raise ArgumentError(e.names, e.template.replace("{arg}", label)) from None


def _check_range(rng, name, text=None):
    """Validate a ``(name, start, stop, count)`` tuple (from the command line or a caller)."""
    shown = repr(text if text is not None else rng)
    try:
        axis, a, b, n = rng
        a, b = float(a), float(b)
        ok = (
            axis in PARAM_NAMES + START_NAMES
            and math.isfinite(a)
            and math.isfinite(b)
            and not isinstance(n, bool)
            and int(n) == n
            and n >= 1
        )
    except (TypeError, ValueError, OverflowError):
        ok = False
    if not ok:
        raise ArgumentError(name, f"{_FORM}, got {shown}")
    # the grid's step would overflow (values inf and NaN); a parameter's own range, checked
    # next (_check_grid), keeps its ends far closer and names the parameter
    if axis in START_NAMES and not math.isfinite(b - a):
        raise ArgumentError(
            name,
            f"{{arg}}: START and STOP must be less than "
            f"{sys.float_info.max:.3g} apart (STOP - START finite), "
            f"got {a:g} and {b:g}",
        )
    return axis, a, b, int(n)


def _values(rng):
    name, a, b, n = rng
    return np.linspace(a, b, n) if n > 1 else np.array([a])


def _check_grid(params, rngs, names):
    """Validate every parameter value of the grid before any work (clear message, no file);
    ``names``: the arguments that give the ranges (``"x"``, ``"y"``), named in a refusal.

    Returns the ranges as checked tuples."""
    out = []
    for rng, name in zip(rngs, names):
        rng = _check_range(rng, name)
        for v in (rng[1], rng[2]) if rng[0] not in START_NAMES else ():  # the ends first
            try:
                params.replace(**{rng[0]: float(v)})
            except ValueError as e:
                raise _within(name, e) from None
        out.append(rng)
    return out


# --- orbit diagram -------------------------------------------------------------------


def orbit_diagram(
    params: SleighParams,
    vary: tuple,
    *,
    p0: float = 0.0,
    q0: float = 0.0,
    transient: int = 500,
    keep: int = 100,
    lyap_periods: int = 500,
    workers: int | None = None,
    scheduler: str | None = None,
    quiet: bool = True,
    out: str | None = None,
    command: str | None = None,
) -> dict:
    """``q`` on the attractor of the map against one parameter, by continuation.

    Parameters
    ----------
    params : SleighParams
        The fixed parameters.
    vary : tuple
        ``(name, start, stop, count)`` (see :func:`parse_range`).
    p0, q0 : float
        Start at the first value; each later value starts where the previous ended.
    transient, keep : int
        Periods discarded and kept (``>= 2``) at each value.
    lyap_periods : int
        Periods averaged for the exponents at each value (0: none).
    workers, scheduler
        Where the exponents' chunks run (see :func:`chart`); the continuation
        itself is sequential.
    quiet : bool
        No progress bars (they are shown only where stderr is a terminal).
    out : str, optional
        Write the diagram there (``.npz``, checked before any work) and keep the work
        in a sweep store (:class:`.store.SweepStore`, ``out + ".parts"``): the
        continuation is part 0 and each chunk of exponents a part after it, so an
        interrupted diagram resumes where it stopped, with the same numbers; a diagram
        with other arguments into the same ``out`` is refused.
    command : str, optional
        The command line stored in ``out`` (default: this process's).

    Returns
    -------
    dict of ndarray
        ``values`` (n,), ``p``, ``q`` (n, keep), ``exponents`` (n, 2),
        ``asymmetry`` (n,): the distance between the half-period image of the last
        strobe point and its mirror ``(p, -q)`` (zero for orbits symmetric under eq 9),
        ``regime`` (n,) codes of :func:`chaos.classify`, ``escaped`` (n,).
    """
    (vary,) = _check_grid(params, [vary], ["vary"])
    if vary[0] in START_NAMES:
        raise ArgumentError(
            "vary", f"{{arg}} must name a parameter among {', '.join(PARAM_NAMES)}, got {vary[0]!r}"
        )
    transient = kernels.check_count(transient, 0, "transient")
    keep = kernels.check_count(keep, 2, "keep")
    from ..runtime import executor as _ex

    workers = _ex.check_workers(workers)
    _ex.check_scheduler(scheduler)
    lyap_periods = kernels.check_count(lyap_periods, 0, "lyap-periods")
    if out is not None:
        out = store.check_out(out, suffix=".npz", what="orbit diagram")
    name, n = vary[0], vary[3]
    names = ("vary", "transient", "keep", "lyap_periods")
    label = "{arg0} count/{arg1}/{arg2}/{arg3}"
    _counts(label, names, limits.check_memory, 8.0 * n * (2 * keep + 12))
    per_value = transient + keep + 1 + (-(-lyap_periods // 5) * 5 if lyap_periods else 0)
    _counts(label, names, limits.check_run, per_value, kernels.DEFAULT_STEPS, n)  # at least
    vals = _values(vary)
    P = np.full((n, keep), np.nan)
    Q = np.full((n, keep), np.nan)
    ex = np.full((n, 3), np.nan)  # L1, L2 and the verdict's code
    asym = np.full(n, np.nan)
    escaped = np.zeros(n, bool)
    prm_at = [params.replace(**{name: float(v)}) for v in vals]
    packed = kernels.pack_batch(prm_at)
    steps = kernels.steps_for(packed)  # one step for the whole diagram
    _counts(label, names, limits.check_run, per_value, steps, n)
    vlist = [vary[0], *map(float, vary[1:3]), int(vary[3])]
    st: store.SweepStore | store.NoStore = store.NoStore()
    if out is not None:
        sig = {
            "command": "orbit-diagram",
            "params": params.as_dict(),
            "vary": vlist,
            "p0": float(p0),
            "q0": float(q0),
            "transient": transient,
            "keep": keep,
            "lyap_periods": lyap_periods,
            "steps": int(steps),
            "chunk": CHUNK,
        }
        st = store.SweepStore(out, sig, what="orbit diagram", part="part{:06d}.npz")
    # opened first, so a bad or unreachable scheduler fails before any work
    pool = _ex.executor(workers=workers if n > CHUNK else 1, scheduler=scheduler)
    try:
        with st:
            cont = st.load(
                0, _shapes({"p": (n, keep), "q": (n, keep), "asymmetry": (n,), "escaped": (n,)})
            )
            if cont is not None:
                P, Q, asym = cont["p"], cont["q"], cont["asymmetry"]
                escaped = cont["escaped"].astype(bool)
            else:
                _continue(prm_at, p0, q0, transient, keep, steps, P, Q, asym, escaped, quiet)
                st.save(0, {"p": P, "q": Q, "asymmetry": asym, "escaped": escaped})
            runs = st.runs
            if lyap_periods > 0:
                runs = _diagram_exponent_chunks(
                    pool,
                    st,
                    np.flatnonzero(~escaped),
                    packed,
                    P,
                    Q,
                    ex,
                    lyap_periods,
                    steps,
                    quiet,
                    command,
                )
            res = _diagram_result(vals, P, Q, ex, asym, escaped, lyap_periods)
            if out is not None:
                meta = {
                    "vary": vlist,
                    "transient": transient,
                    "keep": keep,
                    "lyap_periods": lyap_periods,
                    "steps": int(steps),
                    "executor_runs": runs,
                }
                _io.save_npz(
                    out,
                    {**res, "regime_names": np.array(chaos.regime_names_json())},
                    params=params,
                    meta=meta,
                    command=command,
                )
    finally:
        pool.shutdown()
    st.finish()
    return res


def _shapes(want: dict):
    """A store's part check: every key of ``want`` there, with its shape."""

    def check(i, part):
        for k, shape in want.items():
            if k not in part or part[k].shape != shape:
                raise ValueError(f"no {k!r} of shape {shape}")

    return check


def _diagram_exponent_chunks(pool, st, ok, packed, P, Q, ex, periods, steps, quiet, command):
    """The exponents of an orbit diagram's continued points ``ok``, in place in ``ex``:
    CHUNK values a chunk through the vectorised kernel (the numbers of chaos.lyapunov run
    on each value alone) on the executor, each chunk a part of the store ``st`` (part
    ``j + 1``) kept or loaded.  Returns the store's executor runs."""
    from ..runtime import executor as _ex

    tasks = {
        c // CHUNK: DiagramTask(
            packed[:, ok[c : c + CHUNK]],
            P[ok[c : c + CHUNK], -1],
            Q[ok[c : c + CHUNK], -1],
            int(periods),
            int(steps),
        )
        for c in range(0, ok.size, CHUNK)
    }
    total = len(tasks)
    for j in list(tasks):
        m = min(CHUNK, ok.size - j * CHUNK)
        part = st.load(j + 1, _shapes({"exponents": (3, m)}))
        if part is not None:
            ex[ok[j * CHUNK : (j + 1) * CHUNK]] = part["exponents"].T
            del tasks[j]
    runs = st.runs
    if tasks:
        runs = st.record_run(pool, todo=len(tasks), total=total, command=command)

    def done(j, e):
        ex[ok[j * CHUNK : (j + 1) * CHUNK]] = e.T
        st.save(j + 1, {"exponents": e})

    with _io.progress(len(tasks), desc="exponents", quiet=quiet) as bar:
        _ex.run_chunks(pool, _diagram_exponents, tasks, done, bar=bar)
    return runs


def _continue(prm_at, p0, q0, transient, keep, steps, P, Q, asym, escaped, quiet):
    """The continuation of :func:`orbit_diagram`, in place: each value starts where the
    previous one ended (from ``(p0, q0)`` again after an escape)."""
    p, q = float(p0), float(q0)
    with _io.progress(len(prm_at), desc="orbit diagram", quiet=quiet) as bar:
        for i, prm in enumerate(prm_at):
            pts = reduced.poincare_map(
                prm, p, q, transient + keep, on_escape="truncate", steps=steps
            )
            if len(pts) < transient + keep + 1:
                escaped[i] = True
                p, q = float(p0), float(q0)  # restart the continuation from the start
                bar.update()
                continue
            P[i], Q[i] = pts[-keep:, 0], pts[-keep:, 1]
            p, q = float(pts[-1, 0]), float(pts[-1, 1])
            half = reduced.trajectory(prm, p, q, 1, samples=2, steps=steps)
            asym[i] = math.hypot(half.p[1] - p, half.q[1] + q)
            bar.update()


def _diagram_result(vals, P, Q, ex, asym, escaped, lyap_periods) -> dict:
    regime = np.full(len(vals), chaos.REGIMES["escape"], dtype=np.int16)
    ok = np.flatnonzero(~escaped)
    for i in ok:
        regime[i] = chaos.classify(
            np.column_stack([P[i], Q[i]]),
            ex[i, :2] if lyap_periods > 0 else None,
            verdict=int(ex[i, 2]) if lyap_periods > 0 else None,
        ).code
    return {
        "values": vals,
        "p": P,
        "q": Q,
        "exponents": ex[:, :2],
        "asymmetry": asym,
        "regime": regime,
        "escaped": escaped,
    }


@dataclass(frozen=True)
class DiagramTask:
    """One chunk of an orbit diagram's exponents: ``prms`` (9, B) packed parameters, ``p``,
    ``q`` (B,) the continued points at ``tau = 0``, ``periods`` and ``steps`` a period."""

    prms: np.ndarray
    p: np.ndarray
    q: np.ndarray
    periods: int
    steps: int


@dataclass(frozen=True)
class ChartTask:
    """One chunk of a reduced chart: ``kind``, ``prms`` (9, B) the packed parameters of its
    points, ``starts`` (2, B) their ``(p0, q0)``, ``opts`` (``transient``, ``periods``,
    ``steps``)."""

    kind: str
    prms: np.ndarray
    starts: np.ndarray
    opts: dict


@dataclass(frozen=True)
class FullbodyChartTask:
    """One chunk of a full-body chart: ``kind``, the points' parameters
    (:meth:`SleighParams.as_dict` each), the chunk's options
    (:class:`sleigh_mj.fullbody.charts.ChunkOptions` fields) and the engine's name
    (:data:`ENGINE_MODULES`)."""

    kind: str
    params: list
    opts: dict
    engine: str = "mujoco"


def _diagram_exponents(task: DiagramTask):
    """Exponents of one chunk of an orbit diagram (:class:`DiagramTask`) with the
    convergence rule's verdicts (:func:`chaos.lyapunov_verdicts`): (3, B), ``L1``,
    ``L2`` and the verdict's regime code."""
    # z = q at tau = 0
    r = chaos.lyapunov_verdicts(
        task.prms, task.p, task.q, transient=0, periods=task.periods, batches=5, steps=task.steps
    )
    return np.vstack([r["exponents"], r["verdict"][None, :].astype(np.float64)])


# --- charts --------------------------------------------------------------------------


def _chunk_work(task: ChartTask):
    """Compute one chunk of a chart (:class:`ChartTask`)."""
    kind, prms, starts, opts = task.kind, task.prms, task.starts, task.opts
    B = prms.shape[1]
    steps = opts["steps"]
    p0, q0 = starts[0], starts[1]
    out = {}
    if kind == "instability":
        m = chaos.monodromy_batch(chaos.eq24_params(prms), 0.0, 0.0, steps=steps)
        mods = np.abs(m["multipliers"]).T
        out["multiplier_abs"] = mods
        out["unstable"] = mods[0] > 1.0 + chaos.UNSTABLE_TOL
        out["finite"] = m["finite"]  # a non-finite matrix is neither stable nor unstable
        return out
    r = chaos.lyapunov_verdicts(
        prms, p0, q0, transient=opts["transient"], periods=opts["periods"], batches=5, steps=steps
    )
    out["exponents"] = r["exponents"]
    out["verdict"] = r["verdict"]
    out["stderr"] = r["stderr"]
    out["escaped"] = ~r["alive"]
    if kind == "basins":
        tails, alive = chaos.attractor_tails(prms, r["p"], r["q"], steps=steps)
        escaped = ~(alive & r["alive"])
        codes = chaos.classify_batch(tails, r["exponents"], escaped, r["verdict"])
        out["stderr"] = r["stderr"]
        out["regime"] = codes
        out["escaped"] = codes == chaos.REGIMES["escape"]
        out["tails"] = tails.astype(np.float32)  # where each orbit sits (for the labels)
        return out
    if kind == "regime":
        pts, alive = reduced.poincare_batch(
            prms, r["p"], r["q"], periods=chaos.CLASSIFY_TAIL - 1, steps=steps
        )
        codes = np.empty(B, np.int16)
        for b in range(B):
            orbit = pts[:, :, b]
            codes[b] = chaos.classify(
                orbit,
                r["exponents"][:, b],
                escaped=not (alive[b] and r["alive"][b]),
                verdict=int(r["verdict"][b]),
            ).code
        out["regime"] = codes
        out["escaped"] = codes == chaos.REGIMES["escape"]
    return out


def _signature(kind, params, x, y, opts, steps, engine="reduced"):
    d = {
        "kind": kind,
        "params": params.as_dict(),
        "x": list(x),
        "y": list(y),
        "opts": opts,
        "chunk": FULLBODY_CHUNK if engine == "mujoco" else CHUNK,
        "steps": int(steps),
    }
    if kind == "basins":
        d["tail"] = chaos.ATTRACTOR_TAIL
    if engine != "reduced":  # (keeps the digests of unfinished reduced charts valid)
        d["engine"] = engine
        total, ref = _engine(engine).run_periods(kind, opts["transient"], opts["periods"])
        if ref > total:  # the reference runs on for its regime's tail (parts of before: NaN)
            d["reference_periods"] = ref
    return d, store.digest_of(d)


def _fullbody_chunk_work(task: FullbodyChartTask):
    """One chunk of a full-body chart (:class:`FullbodyChartTask`)."""
    return _engine(task.engine).chunk(task.kind, task.params, task.opts)


def _check_knife(engine: str, knife: str, knife_k) -> None:
    """The knife a full-body engine checks (naming the argument and the allowed knives);
    the reduced engine's ideal knife needs no check."""
    if engine != "reduced" or knife != REDUCED_KNIFE or knife_k is not None:
        _engine("mujoco" if engine == "reduced" else engine).check_knife(knife, knife_k)


def _corners(params: SleighParams, x, y) -> list:
    """The chart's four corners and centre (the parameters a full-body chart's step choice
    probes)."""
    xs, ys = _values(x), _values(y)
    pick = [(0, 0), (-1, 0), (0, -1), (-1, -1), (len(xs) // 2, len(ys) // 2)]
    return [params.replace(**{x[0]: float(xs[i]), y[0]: float(ys[j])}) for i, j in pick]


def chart(  # noqa: C901
    kind: str,
    params: SleighParams,
    x: tuple,
    y: tuple,
    *,
    out: str,
    p0: float = 0.0,
    q0: float = 0.0,
    transient: int = 1000,
    periods: int = 1000,
    workers: int | None = None,
    scheduler: str | None = None,
    engine: str = "reduced",
    knife: str = "ideal",
    knife_k: float | None = None,
    steps_per_period: int | None = None,
    threads: int = 1,
    quiet: bool = True,
    command: str | None = None,
) -> dict:
    """Compute a chart over two parameters, resumable, on all cores or a Dask cluster.

    Parameters
    ----------
    kind : {"lyapunov", "regime", "instability", "basins"}
        ``basins``: the attractor each start reaches (see :func:`basins`).
    params : SleighParams
        The fixed parameters.
    x, y : tuple
        ``(name, start, stop, count)`` for the horizontal and vertical axes; ``name``
        a parameter, or ``p0``/``q0`` for an axis over initial conditions (then that
        coordinate of the start varies and ``p0``/``q0`` below is ignored for it).
        ``basins`` needs both axes over initial conditions; ``instability`` none.
    out : str
        The ``.npz`` to write; finished chunks are kept in ``out + ".parts/"`` until
        the chart is complete, and a rerun with the same arguments resumes from them
        (whatever executor runs it).  ``parts/runs.json`` records the executor of
        each run (scheduler address, workers).
    p0, q0 : float
        Start of every orbit (at ``tau = 0``) where an axis does not vary it.
    transient, periods : int
        Periods discarded, and averaged for the exponents.
    workers : int, optional
        Local processes (default: all cores).  The result does not depend on it.
    scheduler : str, optional
        A Dask scheduler (``local:N``, ``tcp://HOST:PORT``; see
        :func:`executor.executor`); default ``SLEIGH_MJ_SCHEDULER`` or the local pool.
    engine : {"reduced", "mujoco"}
        ``mujoco``: every point from full-body MuJoCo runs (:mod:`sleigh_mj.fullbody.charts`;
        ``lyapunov`` and ``regime`` over parameter axes), :data:`FULLBODY_CHUNK`
        points a chunk, in one :mod:`mujoco.rollout` batch.
    knife : str
        Knife edge of the full-body model (:data:`sleigh_mj.fullbody.charts.KNIVES`): ``ideal``
        (the exact multiplier, RK4) or a physical knife of :mod:`sleigh_mj.fullbody.knives` (``damper``,
        ``skate``, ``wheel``; implicit, at its recommended settings).
    knife_k : float, optional
        A physical knife's damping ``k`` (damper) or friction coefficient (contacts);
        default the recommended one (:data:`sleigh_mj.fullbody.knives.DEFAULTS`).
    steps_per_period : int, optional
        MuJoCo RK4 steps per period (default
        :data:`sleigh_mj.fullbody.charts.DEFAULT_STEPS_PER_PERIOD`).
    threads : int
        Rollout threads inside each full-body chunk (the numbers do not depend on it).
    quiet : bool
        No progress bar (it is shown only where stderr is a terminal).
    command : str, optional
        The command line stored in ``out`` and in ``parts/runs.json`` (default: this
        process's).

    Returns
    -------
    dict of ndarray
        ``x``, ``y`` (the axis values); ``L1``, ``L2``, ``L1_err`` (the standard
        error of ``L1`` from batch means) (ny, nx) or, for
        ``instability``, ``multiplier_abs`` (2, ny, nx), ``unstable`` and ``finite``
        (False where the one-period matrix overflowed: neither stable nor unstable);
        ``regime`` (ny, nx) for ``regime`` and ``basins``; ``escaped`` (ny, nx) (not
        for ``instability``); for ``basins`` also ``basin`` (ny, nx) the attractor's
        index (-1: escape), ``attractors`` (list of dict, :func:`chaos.identify_attractors`)
        and ``basin_fractions`` (dict: label -> share of the starts, ``escape`` included);
        for the ``mujoco`` engine also ``warned`` (ny, nx) (MuJoCo stopped the run;
        regime code -2) and ``L2`` all NaN (the pair measures the largest exponent only).
    """
    from ..runtime import executor as _ex

    if kind not in CHART_KINDS:
        raise ArgumentError(
            "kind", f"{{arg}} must be one of {', '.join(CHART_KINDS)}, got {kind!r}"
        )
    if engine not in ENGINES:
        raise ArgumentError(
            "engine", f"{{arg}} must be one of {', '.join(ENGINES)}, got {engine!r}"
        )
    _check_knife(engine, knife, knife_k)
    if engine == "reduced" and knife != REDUCED_KNIFE:
        raise ArgumentError(
            ("knife", "engine"),
            f"{{arg0}} {knife} needs {{arg1}} mujoco (the "
            "reduced model has the ideal knife edge only)",
        )
    if engine == "mujoco" and kind not in ("lyapunov", "regime"):
        raise ArgumentError(
            ("kind", "engine"),
            f"{{arg0}} {kind} is a reduced-model chart; "
            "with {arg1} mujoco use lyapunov or regime",
        )
    x, y = _check_grid(params, [x, y], ["x", "y"])
    if engine == "mujoco" and (x[0] in START_NAMES or y[0] in START_NAMES):
        raise ArgumentError("engine", "{arg} mujoco charts run over parameters, not p0 or q0")
    if x[0] == y[0]:
        raise ArgumentError(
            ("x", "y"), f"{{arg0}} and {{arg1}} must vary different parameters, both are {x[0]!r}"
        )
    if kind == "basins" and not (x[0] in START_NAMES and y[0] in START_NAMES):
        raise ArgumentError(
            ("kind", "x", "y"),
            f"{{arg0}} basins needs {{arg1}} and {{arg2}} "
            f"over the starts p0 and q0, got {x[0]!r} and {y[0]!r}",
        )
    if kind == "instability" and (x[0] in START_NAMES or y[0] in START_NAMES):
        raise ArgumentError(
            "kind", "{arg} instability (eq 24, no state) needs parameter axes, not p0 or q0"
        )
    transient = kernels.check_count(transient, 0, "transient")
    periods = kernels.check_count(periods, 2, "periods")
    threads = kernels.check_count(threads, 1, "threads")
    if not (math.isfinite(p0) and math.isfinite(q0)):
        raise ArgumentError(
            ("p0", "q0"), f"{{arg0}} and {{arg1}} must be finite numbers, got {p0!r}, {q0!r}"
        )
    # a malformed scheduler (given or from SLEIGH_MJ_SCHEDULER) fails before anything else
    _ex.check_scheduler(scheduler)
    workers = _ex.check_workers(workers)
    opts: dict = {"p0": float(p0), "q0": float(q0), "transient": transient, "periods": periods}
    points = float(x[3]) * y[3]
    names = ("x", "y") if kind == "instability" else ("x", "y", "transient", "periods")
    label = "{arg0}/{arg1} counts" + "".join(f"/{{arg{i}}}" for i in range(2, len(names)))
    # the packed grid (9 rows), the axes' mesh and the results: about 120 bytes a point
    # basins also keep each point's tail of ATTRACTOR_TAIL (p, q) points in float32
    _counts(
        "{arg0}/{arg1} counts",
        ("x", "y"),
        limits.check_memory,
        (120.0 + (8.0 * chaos.ATTRACTOR_TAIL if kind == "basins" else 0.0)) * points,
    )
    tail = {"regime": chaos.CLASSIFY_TAIL - 1, "basins": chaos.ATTRACTOR_TAIL - 1}.get(kind, 0)
    per_point = 1 if kind == "instability" else transient + -(-periods // 5) * 5 + tail
    if engine != "reduced":
        eng = _engine(engine)
        spp = (
            eng.steps_for_knife(
                knife,
                points=_corners(params, x, y),
                p0=p0,
                q0=q0,
                periods=transient + periods,
                settings=eng.knife_settings(knife, knife_k),
            )
            if steps_per_period is None
            else kernels.check_count(steps_per_period, 16, "steps_per_period")
        )
        if spp > limits.MAX_MUJOCO_STEPS_PER_PERIOD:
            raise ArgumentError(
                "steps_per_period",
                f"{{arg}} must be <= {limits.MAX_MUJOCO_STEPS_PER_PERIOD}, got {spp}",
            )
        total, ref = eng.run_periods(kind, transient, periods)
        # the reference run (ref periods, total or more) and the pair's partner
        runs = ref + min(transient, eng.WARM) + (total - transient)
        if scheduler is None and not os.environ.get(_ex.ENV):  # a cluster has no such limit
            _counts(
                label + f"/{{arg{len(names)}}}",
                names + ("steps_per_period",),
                limits.check_work,
                float(runs) * spp * points,
                what="MuJoCo RK4 steps",
                limit=limits.MAX_MUJOCO_STEPS,
                detail=f"{spp} a period, {points:.3g} points",
            )
        opts.update(steps_per_period=spp, knife=knife)
        settings = eng.knife_settings(knife, knife_k)
        if settings:  # (none for the ideal knife: the digests of its unfinished charts hold)
            opts["knife_settings"] = settings
    else:
        _counts(
            label,
            names,
            limits.check_run,
            per_point,
            kernels.DEFAULT_STEPS,
            points,
            labelled=kind == "basins",
        )  # at least
    store.check_out(out, suffix=".npz", what="chart")
    xs, ys = _values(x), _values(y)
    X, Y = np.meshgrid(xs, ys)
    fx, fy = X.ravel(), Y.ravel()
    starts = np.empty((2, fx.size))
    starts[0], starts[1] = float(p0), float(q0)
    changes = []
    for (name, *_), vals in ((x, fx), (y, fy)):
        if name in START_NAMES:
            starts[START_NAMES.index(name)] = vals
        else:
            changes.append((name, vals))
    if engine == "mujoco":
        packed = None
    elif changes:
        packed = kernels.pack_batch(
            params.replace(**{n: float(v[i]) for n, v in changes}) for i in range(fx.size)
        )
    else:  # both axes over starts: one parameter set
        packed = np.repeat(kernels.pack(params)[:, None], fx.size, axis=1)
    if engine == "mujoco":
        grid = [params.replace(**{n: float(v[i]) for n, v in changes}) for i in range(fx.size)]
        for prm in (grid[0], grid[-1]):  # the model builder's own checks, before any work
            eng.build_model(
                prm, steps_per_period=spp, knife=knife, settings=opts.get("knife_settings")
            )
        work, steps, size = [prm.as_dict() for prm in grid], spp, FULLBODY_CHUNK
    else:
        # one Runge-Kutta step for the whole grid (kernels.steps_for: 64 unless friction
        # is stiff)
        work, steps, size = packed, kernels.steps_for(packed), CHUNK
        _counts(label, names, limits.check_run, per_point, steps, points, labelled=kind == "basins")
    sig, legacy = _signature(kind, params, x, y, opts, steps, engine)
    if engine == "mujoco":  # (the digest of before, legacy, had no MuJoCo version)
        sig = {**sig, "mujoco": _engine(engine).VERSION}
    nchunks = -(-fx.size // size)
    keys = _PART_KEYS[kind] + (("warned",) if engine == "mujoco" else ())

    def check(i, part):  # every key of the chunk, with its number of points
        n = min(size, fx.size - i * size)
        for k in keys:
            if k not in part or part[k].shape[-1] != n:
                raise ValueError(f"no {k!r} of {n} points")

    # the executor opens before the parts folder exists: a bad or unreachable scheduler
    # leaves nothing behind
    with (
        _ex.executor(workers=workers, scheduler=scheduler) as ex,
        store.SweepStore(out, sig, what="chart", legacy_digest=legacy) as st,
    ):
        chunks = st.done(nchunks, check)
        runs = _compute(
            chunks,
            st,
            kind,
            engine,
            work,
            starts,
            opts,
            steps,
            size,
            nchunks,
            ex,
            threads,
            quiet,
            command,
        )
        res = _assemble(kind, engine, [chunks[i] for i in range(nchunks)], xs, ys, X.shape)
        meta = {
            "kind": kind,
            "engine": engine,
            "x_name": x[0],
            "y_name": y[0],
            **opts,
            "steps": int(steps),
            "executor_runs": runs,
        }
        extra = {}
        if kind == "basins":
            extra = _label_basins(res, [chunks[i] for i in range(nchunks)], X.shape)
            meta.update(
                basin_fractions=extra["basin_fractions"],
                attractors=[_jsonable(a) for a in extra["attractors"]],
            )
        _io.save_npz(out, _with_regime_names(res), params=params, meta=meta, command=command)
        res.update(extra)
    st.finish()
    return res


def counts(res: dict, kind: str) -> dict:
    """Points of a Lyapunov or regime chart by category: ``chaotic``, ``regular``,
    ``escaped`` and ``warned`` (a MuJoCo run stopped by a warning); ``{}`` for other kinds.
    A regime chart counts its codes (chaotic: 0); a reduced Lyapunov chart its convergence
    rule's verdicts (:func:`chaos.lyapunov_verdicts`; ``undecided`` beside the others); a
    full-body one its largest exponent (chaotic above :data:`chaos.ZERO_EXPONENT_TOL`).

    Parameters
    ----------
    res : dict
        :func:`chart`'s result.
    kind : str
        The chart's kind.

    Returns
    -------
    dict
        ``{category: number of points}``.
    """
    if kind not in ("regime", "lyapunov"):
        return {}
    warned = np.asarray(res.get("warned", np.zeros(np.shape(res["escaped"]), bool)))
    escaped = np.asarray(res["escaped"]) & ~warned
    undecided = np.zeros(np.shape(escaped), bool)
    if kind == "regime" or "verdict" in res:
        codes = np.asarray(res["regime"] if kind == "regime" else res["verdict"])
        chaotic = codes == chaos.REGIMES["chaotic"]
        undecided = codes == chaos.REGIMES["undecided"]
    else:
        L1 = np.asarray(res["L1"])
        chaotic = np.isfinite(L1) & (L1 > chaos.ZERO_EXPONENT_TOL) & ~escaped & ~warned
    regular = ~(chaotic | undecided | escaped | warned)
    return {
        "chaotic": int(chaotic.sum()),
        "regular": int(regular.sum()),
        "undecided": int(undecided.sum()),
        "escaped": int(escaped.sum()),
        "warned": int(warned.sum()),
    }


_PART_KEYS = {
    "instability": ("multiplier_abs", "unstable", "finite"),
    "lyapunov": ("exponents", "stderr", "escaped"),
    "regime": ("exponents", "stderr", "escaped", "regime"),
    "basins": ("exponents", "escaped", "regime", "stderr", "tails"),
}


def _with_regime_names(arrays: dict) -> dict:
    """``arrays`` plus ``regime_names`` (code -> name, JSON) when they hold regime codes."""
    if "regime" not in arrays:
        return arrays
    return {**arrays, "regime_names": np.array(chaos.regime_names_json())}


def _compute(
    chunks, st, kind, engine, work, starts, opts, steps, size, nchunks, ex, threads, quiet, command
) -> list:
    """Compute the missing chunks on the executor ``ex``, writing each at once in the
    store ``st``; fills ``chunks`` in place.  Returns the executor runs recorded in its
    ``runs.json``."""
    from ..runtime import executor as _ex

    todo = [i for i in range(nchunks) if i not in chunks]
    if engine != "reduced":
        fn = _fullbody_chunk_work
        tasks = {
            i: FullbodyChartTask(
                kind, work[i * size : (i + 1) * size], dict(opts, threads=threads), engine
            )
            for i in todo
        }
    else:
        fn = _chunk_work
        tasks = {
            i: ChartTask(
                kind,
                work[:, i * size : (i + 1) * size],
                starts[:, i * size : (i + 1) * size],
                dict(opts, steps=steps),
            )
            for i in todo
        }
    if not todo:
        return st.runs
    if len(todo) == 1 and not ex.is_dask:  # one chunk: in this process
        ex = _ex.executor(workers=1)
    with _io.progress(nchunks, desc=f"{kind} chart", quiet=quiet) as bar:
        bar.update(nchunks - len(todo))

        def save(i, res):
            st.save(i, _with_regime_names(res))
            chunks[i] = res

        runs = st.record_run(ex, todo=len(todo), total=nchunks, command=command)
        _ex.run_chunks(ex, fn, tasks, save, bar=bar)
    return runs


def _assemble(kind, engine, chunks, xs, ys, shape) -> dict:
    res = {"x": xs, "y": ys}
    if kind == "instability":
        mods = np.concatenate([c["multiplier_abs"] for c in chunks], axis=1)
        res["multiplier_abs"] = mods.reshape(2, *shape)
        res["unstable"] = res["multiplier_abs"][0] > 1.0 + chaos.UNSTABLE_TOL
        res["finite"] = np.concatenate([c["finite"] for c in chunks]).reshape(shape)
    else:
        e = np.concatenate([c["exponents"] for c in chunks], axis=1)
        res["L1"], res["L2"] = e[0].reshape(shape), e[1].reshape(shape)
        res["L1_err"] = np.concatenate([c["stderr"][0] for c in chunks]).reshape(shape)
        res["escaped"] = np.concatenate([c["escaped"] for c in chunks]).reshape(shape)
        if engine == "mujoco":
            res["warned"] = np.concatenate([c["warned"] for c in chunks]).reshape(shape)
        if kind in ("regime", "basins"):
            res["regime"] = np.concatenate([c["regime"] for c in chunks]).reshape(shape)
        if all("verdict" in c for c in chunks):  # the reduced engine's convergence rule
            res["verdict"] = np.concatenate([c["verdict"] for c in chunks]).reshape(shape)
    return res


def _label_basins(res, chunks, shape) -> dict:
    """The attractor of every point of a basin chart, in point order (workers-independent)."""
    tails = np.concatenate([c["tails"] for c in chunks], axis=2)
    se = np.concatenate([c["stderr"] for c in chunks], axis=1)
    e = np.concatenate([c["exponents"] for c in chunks], axis=1)
    flat_esc = res["escaped"].ravel()
    labels, atts = chaos.identify_attractors(tails, e, se, flat_esc, codes=res["regime"].ravel())
    res["basin"] = labels.reshape(shape).astype(np.int32)
    fr = {"escape": float(flat_esc.mean())}
    for i, a in enumerate(atts):
        fr[f"A{i + 1}: {a['label']}"] = a["share"]
    return {"attractors": atts, "basin_fractions": fr}


def _jsonable(o):
    if isinstance(o, dict):
        return {k: _jsonable(v) for k, v in o.items()}
    if isinstance(o, np.ndarray):
        return _jsonable(o.tolist())
    if isinstance(o, (list, tuple)):
        return [_jsonable(v) for v in o]
    if isinstance(o, (float, np.floating)):
        return float(o) if math.isfinite(o) else None
    if isinstance(o, np.integer):
        return int(o)
    return o


def basins(
    params: SleighParams,
    p0: tuple,
    q0: tuple,
    *,
    out: str,
    transient: int = 1000,
    periods: int = 1000,
    workers: int | None = None,
    quiet: bool = True,
    command: str | None = None,
) -> dict:
    """Basins of attraction: which attractor each start ``(p0, q0)`` of a grid reaches.

    Every start runs ``transient`` periods, then ``periods`` with the tangent dynamics
    (exponents and their batch-means errors), then ``chaos.ATTRACTOR_TAIL`` strobe
    points; it is labelled escape, fixed point or period-k (identified by its points),
    quasi-periodic, contracting without a resolved cycle, or chaotic (identified by its
    exponents and where it sits), by the rule of :func:`chaos.identify_attractors`,
    applied over the whole grid in point order after every chunk is done (so the labels
    do not depend on the workers).  Same chunks, resume and files as :func:`chart`.

    Parameters
    ----------
    params : SleighParams
    p0, q0 : tuple
        ``(start, stop, count)`` of the horizontal (``p0``) and vertical (``q0``) axes.
    out : str
        The ``.npz`` (resumable as in :func:`chart`).
    transient, periods : int
        Periods discarded, and averaged for the exponents.
    workers : int, optional
        Local processes (default: all cores).
    quiet : bool
        No progress bar (as :func:`chart`).
    command : str, optional
        The command line stored in ``out`` (as :func:`chart`).

    Returns
    -------
    dict
        ``x`` (nx,), ``y`` (ny,), ``basin`` (ny, nx) attractor index (-1 escape),
        ``regime`` (ny, nx) codes, ``L1``, ``L2``, ``escaped`` (ny, nx),
        ``attractors`` (list of dict) and ``basin_fractions`` (dict label -> share).
    """
    return chart(
        "basins",
        params,
        ("p0", *p0),
        ("q0", *q0),
        out=out,
        transient=transient,
        periods=periods,
        workers=workers,
        quiet=quiet,
        command=command,
    )


# --- plots ---------------------------------------------------------------------------


def plot_chart(  # noqa: C901
    res: dict,
    *,
    kind: str,
    x_name: str,
    y_name: str,
    path: str,
    title: str = "",
    description: str = "",
):
    """Write a chart as a PNG: labelled axes, colour bar or legend, escape as its own colour.

    Parameters
    ----------
    res : dict
        The chart (:func:`chart`, or its ``.npz`` read by :func:`.io.load_npz`).
    kind : {"lyapunov", "regime", "instability", "basins"}
        What is drawn: ``L1`` (escapes and MuJoCo warnings in colours of their own), the
        regime codes, the log of the largest multiplier with its border ``|lambda| = 1``,
        or the basins.
    x_name, y_name : str
        The axes' parameters (``p0``/``q0`` included), for the axis labels.
    path : str
        The PNG to write (its folder is created).
    title : str
        Drawn above the chart where not empty.
    description : str
        Goes into the PNG's metadata (e.g. the command line).

    Returns
    -------
    str
        ``path``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import BoundaryNorm, ListedColormap, TwoSlopeNorm
    from matplotlib.patches import Patch

    (xs, xunit), (ys, yunit) = _in_units(res["x"]), _in_units(res["y"])
    (x0, x1), (y0, y1) = _span(xs), _span(ys)
    ext = (x0, x1, y0, y1)
    tall = kind == "basins" and len(res.get("attractors", ())) > 3
    fig, ax = plt.subplots(
        figsize=(6.4, 6.4 if tall else 5.6 if kind == "basins" else 4.8), dpi=120
    )
    handles = []
    if kind == "lyapunov":
        gone = res["escaped"] | res.get("warned", np.zeros_like(res["escaped"]))
        L1 = np.ma.masked_invalid(np.where(gone, np.nan, res["L1"]))
        lo, hi = (
            float(np.nanmin(L1)) if L1.count() else -1,
            float(np.nanmax(L1)) if L1.count() else 1,
        )
        norm = TwoSlopeNorm(vcenter=0.0, vmin=min(lo, -1e-3), vmax=max(hi, 1e-3))
        im = ax.imshow(
            L1,
            origin="lower",
            extent=ext,
            aspect="auto",
            cmap="RdYlBu_r",
            norm=norm,
            interpolation="nearest",
        )
        fig.colorbar(im, ax=ax, label=r"largest Lyapunov exponent $\Lambda_1$ (per period)")
    elif kind == "regime":
        codes = res["regime"]
        labels = {
            chaos.REGIMES["warning"]: "MuJoCo warning",
            chaos.REGIMES["escape"]: "escape",
            chaos.REGIMES["chaotic"]: "chaos",
            chaos.REGIMES["quasiperiodic"]: "quasi-periodic",
            chaos.REGIMES["periodic"]: "periodic (k > 16 or unconverged)",
            chaos.REGIMES["undecided"]: "undecided (L1 not converged)",
        }
        present = sorted(set(np.unique(codes).tolist()))
        colors = plt.get_cmap("tab20")
        cmap_list, names = [], []
        fixed_colours = {
            chaos.REGIMES["warning"]: (0.8, 0.1, 0.1, 1),
            chaos.REGIMES["escape"]: (0.35, 0.35, 0.35, 1),
            chaos.REGIMES["chaotic"]: (1, 1, 1, 1),
            chaos.REGIMES["quasiperiodic"]: (0.95, 0.85, 0.3, 1),
            chaos.REGIMES["periodic"]: (0.6, 0.8, 0.6, 1),
            chaos.REGIMES["undecided"]: (0.75, 0.6, 0.85, 1),
        }
        for c in present:
            cmap_list.append(fixed_colours.get(c, colors((c - 1) % 20)))
            names.append(labels.get(c, "fixed point" if c == 1 else f"period {c}"))
        idx = np.searchsorted(present, codes)
        cmap = ListedColormap(cmap_list)
        norm = BoundaryNorm(np.arange(len(present) + 1) - 0.5, len(present))
        ax.imshow(
            idx,
            origin="lower",
            extent=ext,
            aspect="auto",
            cmap=cmap,
            norm=norm,
            interpolation="nearest",
        )
        handles = [Patch(facecolor=c, edgecolor="k", label=n) for c, n in zip(cmap_list, names)]
        ax.legend(
            handles=handles,
            loc="center left",
            bbox_to_anchor=(1.01, 0.5),
            fontsize=8,
            title="regime",
        )
    elif kind == "basins":
        handles = _plot_basins(ax, res, ext)
    else:
        m = np.ma.masked_invalid(np.log(res["multiplier_abs"][0]))
        lo, hi = (float(m.min()), float(m.max())) if m.count() else (-1e-3, 1e-3)
        norm = TwoSlopeNorm(vcenter=0.0, vmin=min(lo, -1e-3), vmax=max(hi, 1e-3))
        im = ax.imshow(
            m,
            origin="lower",
            extent=ext,
            aspect="auto",
            cmap="PuOr_r",
            norm=norm,
            interpolation="nearest",
        )
        fig.colorbar(im, ax=ax, label=r"$\ln\max|\lambda|$ of the monodromy matrix (eq 25)")
        if lo < 0 < hi and not np.ma.is_masked(m) and min(m.shape) >= 2:  # (a contour needs
            ax.contour(xs, ys, m, levels=[0.0], colors="k", linewidths=1.0)  # a 2 x 2 grid)
        handles = [
            Patch(facecolor="none", edgecolor="k", label=r"$|\lambda|=1$: instability border")
        ]
        if np.ma.is_masked(m):  # non-finite matrices: blank, neither stable nor unstable
            handles.append(Patch(facecolor="white", edgecolor="k", label="no finite matrix"))
        ax.legend(handles=handles, loc="upper right", fontsize=8)
    if kind == "lyapunov":
        cats = [(res["escaped"], (0.35, 0.35, 0.35, 1), "escape (unbounded)")]
        if "warned" in res:
            cats.append((res["warned"], (0.8, 0.1, 0.1, 1), "MuJoCo warning (run stopped)"))
        handles = []
        for mask, col, lab in cats:
            if mask.any():
                ax.imshow(
                    np.ma.masked_where(~mask, np.ones(mask.shape)),
                    origin="lower",
                    extent=ext,
                    aspect="auto",
                    cmap=ListedColormap([col]),
                    interpolation="nearest",
                )
                handles.append(Patch(facecolor=col, label=lab))
        if handles:
            ax.legend(handles=handles, loc="upper right", fontsize=8)
    for vals, (lo, hi), ticks in ((xs, (x0, x1), ax.set_xticks), (ys, (y0, y1), ax.set_yticks)):
        if lo != vals[0] or hi != vals[-1]:  # one value on this axis: its tick, in the middle
            ticks([float(vals[0])])
    ax.set_xlabel(_AXIS_LABELS.get(x_name, x_name) + xunit)
    ax.set_ylabel(_AXIS_LABELS.get(y_name, y_name) + yunit)
    if title:
        ax.set_title(title, fontsize=10)
    fig.tight_layout()
    return _io.save_png(fig, path, description=description)


def _in_units(vals):
    """An axis's values as drawn, and the unit for its label: themselves, or where they
    reach 1e300 (``p0``/``q0`` axes may run to the largest float, where matplotlib's tick
    arithmetic overflows) in units of a power of ten, e.g. ``" (x 1e+308)"``."""
    vals = np.asarray(vals, dtype=float)
    top = float(np.abs(vals).max())
    if not top >= 1e300:
        return vals, ""
    unit = 10.0 ** math.floor(math.log10(top))
    return vals / unit, f" (x {unit:.0e})"


def _span(vals) -> tuple[float, float]:
    """The drawn extent of an axis: its first and last value, or, where they are one value
    (``COUNT`` 1, or ``START == STOP``), a band of 1/8 of it (1 at 0 or where 1/8 of it
    underflows) around it, so that a one-row or one-column chart is drawn as such."""
    lo, hi = float(vals[0]), float(vals[-1])
    if lo != hi:
        return lo, hi
    half = abs(lo) / 16 or 0.5
    a, b = lo - half, lo + half
    return (a if math.isfinite(a) else lo), (b if math.isfinite(b) else lo)


#: Attractors drawn in colours of their own in a basin chart; the rest share one.
BASIN_COLOURS = 12


def _plot_basins(ax, res, ext):
    import matplotlib.pyplot as plt
    from matplotlib.colors import BoundaryNorm, ListedColormap
    from matplotlib.patches import Patch

    basin = res["basin"]
    atts = res["attractors"]
    n = basin.size
    pal = plt.get_cmap("tab20")
    cols = [(0.35, 0.35, 0.35, 1)]  # index 0: escape
    names = [f"escape ({100 * (basin < 0).sum() / n:.1f} %)"]
    shown = min(len(atts), BASIN_COLOURS)
    tab = [c for j, c in enumerate(pal.colors) if j not in (14, 15)]  # no greys
    for i in range(shown):
        cols.append(tuple(tab[i % len(tab)]) + (1,))
        names.append(f"A{i + 1}: {atts[i]['label']} ({100 * atts[i]['share']:.1f} %)")
    rest = sum(a["share"] for a in atts[shown:])
    if len(atts) > shown:
        cols.append((0, 0, 0, 1))
        names.append(f"{len(atts) - shown} other attractors ({100 * rest:.1f} %)")
    idx = np.where(basin < 0, 0, np.minimum(basin, shown) + 1)
    ax.imshow(
        idx,
        origin="lower",
        extent=ext,
        aspect="auto",
        cmap=ListedColormap(cols),
        norm=BoundaryNorm(np.arange(len(cols) + 1) - 0.5, len(cols)),
        interpolation="nearest",
    )
    keep = [j for j in range(len(cols)) if (idx == j).any()]
    handles = [Patch(facecolor=cols[j], edgecolor="k", label=names[j]) for j in keep]
    ax.legend(
        handles=handles,
        loc="upper center",
        bbox_to_anchor=(0.5, -0.15),
        fontsize=7,
        title="attractor (share of starts)",
        ncol=1,
    )
    return handles


def plot_orbit_diagram(res: dict, *, name: str, path: str, title: str = "", description: str = ""):
    """Write an orbit diagram with the exponents below it as a PNG.

    Parameters
    ----------
    res : dict
        The diagram (:func:`orbit_diagram`, or its ``.npz``): ``values``, ``q``,
        ``exponents``, ``escaped``.
    name : str
        The varied parameter, for the axis label.
    path : str
        The PNG to write (its folder is created).
    title : str
        Drawn above the diagram where not empty.
    description : str
        Goes into the PNG's metadata (e.g. the command line).

    Returns
    -------
    str
        ``path``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    v = res["values"]
    fig, (a1, a2) = plt.subplots(
        2, 1, figsize=(6.4, 6), dpi=120, sharex=True, gridspec_kw={"height_ratios": [2, 1]}
    )
    keep = res["q"].shape[1]
    a1.plot(np.repeat(v, keep), res["q"].ravel(), ",", color="k", alpha=0.6)
    if res["escaped"].any():
        a1.plot(
            v[res["escaped"]],
            np.zeros(res["escaped"].sum()),
            "x",
            color="r",
            label="escape (unbounded)",
        )
        a1.legend(fontsize=8)
    a1.set_ylabel(r"$q$ on the attractor (stroboscopic map)")
    line = "-" if len(v) > 1 else "o"  # one value: a line of one point would not show
    a2.plot(v, res["exponents"][:, 0], line, lw=1, label=r"$\Lambda_1$")
    a2.plot(v, res["exponents"][:, 1], line, lw=1, label=r"$\Lambda_2$", alpha=0.6)
    a2.axhline(0, color="k", lw=0.6)
    a2.set_ylabel("Lyapunov exponents\n(per period)")
    a2.set_xlabel(PARAM_SYMBOLS.get(name, name))
    a2.legend(fontsize=8)
    if title:
        a1.set_title(title, fontsize=10)
    fig.tight_layout()
    return _io.save_png(fig, path, description=description)
