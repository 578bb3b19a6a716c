"""Throughput benchmarks, measured as ratios within one run (``sleigh-mj bench``).

Each function times one workload and returns plain numbers; nothing here
asserts on time.  The reduced-model figures compare this package's compiled
stroboscopic map (eq 11) with ``scipy.integrate.solve_ivp`` (DOP853,
``rtol=1e-10, atol=1e-12``) on the same parameters and start, and report the
accuracy of each against a tight reference so the comparison is at matched
accuracy.
"""

from __future__ import annotations

import time

import numpy as np
from scipy.integrate import solve_ivp

from .params import SleighParams
from .reduced import kernels
from .reduced import model as reduced

__all__ = ["bench_reduced", "bench_dask", "bench_rollout", "bench_fullbody_point", "bench_ensemble"]


def _scipy_map(params, p0, q0, n, rtol, atol):
    prm = params
    z0 = float(reduced.pq_to_z(0.0, p0, q0, prm))

    def f(t, y):
        return reduced.rhs_z(t, y, prm)

    t_eval = 2 * np.pi * np.arange(n + 1)
    sol = solve_ivp(
        f, (0, t_eval[-1]), [p0, z0], method="DOP853", rtol=rtol, atol=atol, t_eval=t_eval
    )
    return np.column_stack([sol.y[0], reduced.z_to_pq(t_eval, sol.y[0], sol.y[1], prm)])


def _one_period_errors(params, starts, steps_list):
    """Largest one-period error, relative to the state's size, of scipy (rtol=1e-10) and of
    this package at each step count, against DOP853 at rtol=1e-13, over ``starts``."""
    err_sp = 0.0
    err = {s: 0.0 for s in steps_list}
    for p0, q0 in starts:
        ref = _scipy_map(params, p0, q0, 1, 1e-13, 1e-14)[-1]
        sc = max(np.abs(ref).max(), 1e-300)
        err_sp = max(
            err_sp, np.abs(_scipy_map(params, p0, q0, 1, 1e-10, 1e-12)[-1] - ref).max() / sc
        )
        for s in steps_list:
            ours = reduced.poincare_map(params, p0, q0, 1, steps=s)[-1]
            err[s] = max(err[s], np.abs(ours - ref).max() / sc)
    return err_sp, err


def bench_reduced(
    params: SleighParams,
    *,
    p0: float = 0.5,
    q0: float = 0.0,
    scipy_periods: int = 20,
    reduced_periods: int = 20000,
) -> dict:
    """Poincare-map periods per second of this package and of scipy's DOP853.

    The orbit is first run 200 periods onto its attractor.  Accuracy is the
    largest one-period error over 10 points of the orbit, against DOP853 at
    ``rtol=1e-13``, relative to the size of the state.

    Parameters
    ----------
    params : SleighParams
    p0, q0 : float
        The start of the 200 periods that lead onto the attractor.
    scipy_periods : int
        Periods timed of ``solve_ivp``.
    reduced_periods : int
        Periods timed of this package's one orbit; the batch of 32 runs
        ``max(1, reduced_periods // 8)`` periods.

    Returns
    -------
    dict
        ``reduced_periods_per_s`` (default 64 steps per period),
        ``scipy_periods_per_s`` (``solve_ivp``, DOP853, ``rtol=1e-10,
        atol=1e-12``), ``reduced_speedup``; ``reduced_err`` and ``scipy_err``;
        ``matched_steps``, the fewest steps per period whose error is at most
        scipy's, with ``reduced_periods_per_s_matched`` and ``speedup_matched``;
        ``reduced_batch_periods_per_s`` and ``reduced_batch_speedup`` for 32 orbits
        advanced together on one core (the way charts and diagrams run).
    """
    start = reduced.poincare_map(params, p0, q0, 200, on_escape="truncate")[-1]
    p0, q0 = float(start[0]), float(start[1])
    starts = reduced.poincare_map(params, p0, q0, 9)
    ladder = (16, 24, 32, 40, 48, kernels.DEFAULT_STEPS)
    err_sp, err = _one_period_errors(params, starts, ladder)
    matched = next((s for s in ladder if err[s] <= err_sp), kernels.DEFAULT_STEPS)

    def rate(steps):
        reduced.poincare_map(params, p0, q0, 2, steps=steps)
        t = time.perf_counter()
        reduced.poincare_map(params, p0, q0, reduced_periods, steps=steps, on_escape="truncate")
        return reduced_periods / (time.perf_counter() - t)

    t = time.perf_counter()
    _scipy_map(params, p0, q0, scipy_periods, 1e-10, 1e-12)
    sp = scipy_periods / (time.perf_counter() - t)
    ours = rate(kernels.DEFAULT_STEPS)
    ours_m = rate(matched)
    # a batch of 32 orbits at once (as charts, diagrams and statistics run them)
    B = 32
    prms = np.repeat(kernels.pack(params)[:, None], B, axis=1)
    nb_periods = max(1, reduced_periods // 8)
    reduced.poincare_batch(prms, p0, q0, periods=2, keep=False)
    t = time.perf_counter()
    reduced.poincare_batch(prms, p0, q0, periods=nb_periods, keep=False)
    batch = B * nb_periods / (time.perf_counter() - t)
    return {
        "reduced_periods_per_s": ours,
        "scipy_periods_per_s": sp,
        "reduced_speedup": ours / sp,
        "reduced_err": float(err[kernels.DEFAULT_STEPS]),
        "scipy_err": float(err_sp),
        "matched_steps": int(matched),
        "reduced_periods_per_s_matched": ours_m,
        "speedup_matched": ours_m / sp,
        "reduced_batch_periods_per_s": batch,
        "reduced_batch_speedup": batch / sp,
    }


def bench_mujoco(params: SleighParams, *, steps: int = 200000) -> dict:
    """MuJoCo RK4 steps per second with and without the knife edge and drive.

    Same compiled model, integrator and timestep (400 steps per period); the bare
    run has MuJoCo's control callback removed, so it is plain ``mj_step``.
    """
    import mujoco

    from .fullbody.ideal import install_constraint, uninstall_constraint
    from .fullbody.knives import make_sim

    sim = make_sim(params, steps_per_period=400, p0=0.5, q0=0.05)
    m, d = sim.model, sim.data
    state0 = (d.time, d.qpos.copy(), d.qvel.copy())

    def timed():
        d.time, d.qpos[:], d.qvel[:] = state0[0], state0[1], state0[2]
        mujoco.mj_step(m, d, nstep=1000)
        t = time.perf_counter()
        mujoco.mj_step(m, d, nstep=steps)
        return steps / (time.perf_counter() - t)

    install_constraint()
    constrained = timed()
    uninstall_constraint()
    try:
        bare = timed()
    finally:
        install_constraint()
    return {
        "mujoco_constrained_steps_per_s": constrained,
        "mujoco_bare_steps_per_s": bare,
        "mujoco_constrained_over_bare": constrained / bare,
    }


def bench_knives(params: SleighParams, *, steps: int = 100000) -> dict:
    """Native steps per second of each physical knife at its recommended settings.

    ``mujoco_<knife>_steps_per_s`` (plain ``mj_step`` on ``models/sleigh_native.xml`` etc.,
    :data:`knives.DEFAULTS`) and ``mujoco_<knife>_over_bare``: against the bare model of
    :func:`bench_mujoco` (``models/sleigh.xml``, RK4, no callback), in this run; also
    ``mujoco_damper_prescribed_*``: the damper with the exact drive
    (``models/sleigh_damper.xml``, ``implicit``, the drive callback).
    """
    import mujoco

    from .fullbody import knives
    from .fullbody.ideal import install_constraint, uninstall_constraint
    from .fullbody.knives import make_sim

    sim = make_sim(params, steps_per_period=400, p0=0.5, q0=0.05)
    uninstall_constraint()
    try:
        mujoco.mj_step(sim.model, sim.data, nstep=1000)
        t = time.perf_counter()
        mujoco.mj_step(sim.model, sim.data, nstep=steps)
        bare = steps / (time.perf_counter() - t)
        out = {}
        for kn in knives.YOKE_SIMS:
            ns = make_sim(params, knife=kn, drive="yoke")
            mujoco.mj_step(ns.model, ns.data, nstep=1000)
            t = time.perf_counter()
            mujoco.mj_step(ns.model, ns.data, nstep=steps)
            r = steps / (time.perf_counter() - t)
            out[f"mujoco_{kn}_steps_per_s"] = r
            out[f"mujoco_{kn}_over_bare"] = r / bare
        # the damper with the exact drive (models/sleigh_damper.xml: implicit, the compiled
        # drive callback solving with the integrator's matrix)
        ps = make_sim(params, knife="damper", drive="prescribed")
        mujoco.mj_step(ps.model, ps.data, nstep=1000)
        t = time.perf_counter()
        mujoco.mj_step(ps.model, ps.data, nstep=steps)
        r = steps / (time.perf_counter() - t)
        out["mujoco_damper_prescribed_steps_per_s"] = r
        out["mujoco_damper_prescribed_over_bare"] = r / bare
    finally:
        install_constraint()
    out["mujoco_knives_bare_steps_per_s"] = bare
    return out


def _tangent_rhs(params):
    prm = kernels.pack(params)

    def f(t, y):
        dy = np.empty(7)
        S = np.sin(t)
        y7 = np.concatenate([y, [0.0]])
        kernels.rhs(S, np.cos(t), kernels.inverse(S, prm), y7, dy, prm, kernels.MODE_TANGENT)
        return dy[:6]

    return f


def _scipy_tangent(params, p, q, periods, rtol, atol):
    """State and tangent matrix (identity at the start) after ``periods`` with scipy."""
    z = float(reduced.pq_to_z(0.0, p, q, params))
    y0 = np.array([p, z, 1.0, 0.0, 0.0, 1.0])
    sol = solve_ivp(
        _tangent_rhs(params), (0, 2 * np.pi * periods), y0, method="DOP853", rtol=rtol, atol=atol
    )
    return sol.y[:, -1]


def bench_lyapunov(params: SleighParams, *, periods: int = 20000, scipy_periods: int = 10) -> dict:
    """Map periods per second with the tangent dynamics, one core, against scipy.

    scipy integrates the same 6-dimensional system (state and two tangent vectors,
    exact Jacobian of eq 12) with DOP853 at ``rtol=1e-10, atol=1e-12``.  This
    package runs 32 orbits on the attractor together on one core (as charts,
    orbit diagrams and the statistics do: the kernel is vectorised across them)
    and, separately, one orbit alone (:func:`chaos.lyapunov`; its speed is bounded
    by the latency of one orbit's arithmetic, not by the core's throughput).

    Accuracy: the largest one-period error of the state and of the tangent matrix
    (:func:`chaos.monodromy`, the same scheme and step), each relative to its largest
    entry, over 10 points of the orbit, against DOP853 at ``rtol=1e-13``.

    Returns
    -------
    dict
        ``lyapunov_periods_per_s`` (32 orbits, one core), ``lyapunov_speedup``;
        ``lyapunov_single_orbit_periods_per_s``, ``lyapunov_single_orbit_speedup``;
        ``scipy_lyapunov_periods_per_s``; ``lyapunov_err``, ``scipy_lyapunov_err``.
    """
    from . import chaos

    start = reduced.poincare_map(params, 0.5, 0.0, 200, on_escape="truncate")[-1]
    orbit = reduced.poincare_map(params, *start, 31)  # type: ignore[call-arg]  # *ndarray: (p, q)
    err, err_sp = 0.0, 0.0
    for p, q in orbit[:10]:
        ref = _scipy_tangent(params, p, q, 1, 1e-13, 1e-14)
        sp_ = _scipy_tangent(params, p, q, 1, 1e-10, 1e-12)
        # z = q at tau = 2*pi*n, so the map's end point is (p, z) there
        ours = np.concatenate(
            [
                reduced.poincare_map(params, p, q, 1)[-1],
                chaos.monodromy(params, p, q)["matrix"].T.ravel(),
            ]
        )
        for a in (ours, sp_):
            d = max(
                np.abs(a[:2] - ref[:2]).max() / np.abs(ref[:2]).max(),
                np.abs(a[2:] - ref[2:]).max() / np.abs(ref[2:]).max(),
            )
            if a is ours:
                err = max(err, d)
            else:
                err_sp = max(err_sp, d)
    # one orbit
    chaos.lyapunov(params, *start, transient=0, periods=20)
    t = time.perf_counter()
    chaos.lyapunov(params, *start, transient=0, periods=periods)
    single = periods / (time.perf_counter() - t)
    # 32 orbits on one core
    B = 32
    prms = np.repeat(kernels.pack(params)[:, None], B, axis=1)
    chaos.lyapunov_batch(prms, orbit[:, 0], orbit[:, 1], transient=0, periods=4)
    nb_periods = max(2, periods // 8)
    t = time.perf_counter()
    chaos.lyapunov_batch(prms, orbit[:, 0], orbit[:, 1], transient=0, periods=nb_periods)
    batch = B * nb_periods / (time.perf_counter() - t)
    t = time.perf_counter()
    _scipy_tangent(params, *start, scipy_periods, 1e-10, 1e-12)  # type: ignore[call-arg]  # (p, q)
    sp = scipy_periods / (time.perf_counter() - t)
    return {
        "lyapunov_periods_per_s": batch,
        "lyapunov_speedup": batch / sp,
        "lyapunov_single_orbit_periods_per_s": single,
        "lyapunov_single_orbit_speedup": single / sp,
        "scipy_lyapunov_periods_per_s": sp,
        "lyapunov_err": float(err),
        "scipy_lyapunov_err": float(err_sp),
    }


def bench_chart(
    params: SleighParams, *, nx: int = 32, ny: int = 16, transient: int = 500, periods: int = 500
) -> dict:
    """Lyapunov-chart throughput on all cores, and the parallel efficiency against one.

    Returns ``chart_periods_per_s`` (all cores), ``chart_periods_per_s_1worker``,
    ``chart_parallel_efficiency`` (speed-up divided by the number of workers) and
    ``chart_100x100_projected_s``: the time of a 100 x 100 chart of 1000 transient
    + 1000 averaged periods per point at the measured rate.
    """
    import os
    import tempfile

    from .chaos import charts

    workers = os.cpu_count() or 1
    x = ("mu", max(params.mu - 0.05, 0.01), min(params.mu + 0.05, 0.99), nx)
    y = ("nu1", params.nu1, params.nu1 + 0.1, ny)
    work = nx * ny * (transient + periods)
    rates = {}
    with tempfile.TemporaryDirectory() as tmp:
        charts.chart(
            "lyapunov",
            params,
            x,
            y,
            out=os.path.join(tmp, "warm.npz"),
            workers=1,
            transient=2,
            periods=2,
        )
        for w in sorted({1, workers}):
            t = time.perf_counter()
            charts.chart(
                "lyapunov",
                params,
                x,
                y,
                out=os.path.join(tmp, f"w{w}.npz"),
                workers=w,
                transient=transient,
                periods=periods,
            )
            rates[w] = work / (time.perf_counter() - t)
    return {
        "chart_periods_per_s": rates[workers],
        "chart_periods_per_s_1worker": rates[1],
        "chart_workers": workers,
        "chart_parallel_efficiency": rates[workers] / rates[1] / workers,
        "chart_100x100_projected_s": 100 * 100 * 2000 / rates[workers],
    }


def bench_basins(
    params: SleighParams, *, nx: int = 32, ny: int = 16, transient: int = 500, periods: int = 500
) -> dict:
    """Basin-chart throughput on all cores (starts over ``p0``, ``q0``), labels included.

    Returns ``basins_periods_per_s`` (transient + averaged periods per second, all
    cores), ``basins_100x100_projected_s`` (a 100 x 100 basin chart of 1000 + 1000
    periods at that rate) and ``basins_over_chart`` (its time over a Lyapunov chart of
    the same size in the same run: the cost of the attractor tails and the labels).
    """
    import os
    import tempfile

    from .chaos import charts

    workers = os.cpu_count() or 1
    work = nx * ny * (transient + periods)
    px, qy = (-1.0, 1.0, nx), (-0.5, 0.5, ny)
    with tempfile.TemporaryDirectory() as tmp:
        charts.basins(
            params, px, qy, out=os.path.join(tmp, "warm.npz"), workers=1, transient=2, periods=2
        )
        t = time.perf_counter()
        charts.basins(
            params,
            px,
            qy,
            out=os.path.join(tmp, "b.npz"),
            workers=workers,
            transient=transient,
            periods=periods,
        )
        tb = time.perf_counter() - t
        t = time.perf_counter()
        charts.chart(
            "lyapunov",
            params,
            ("p0", *px),
            ("q0", *qy),
            out=os.path.join(tmp, "l.npz"),
            workers=workers,
            transient=transient,
            periods=periods,
        )
        tl = time.perf_counter() - t
    return {
        "basins_periods_per_s": work / tb,
        "basins_100x100_projected_s": 100 * 100 * 2000 * tb / work,
        "basins_over_chart": tb / tl,
    }


def bench_ensemble(
    params: SleighParams,
    *,
    small: int = 2000,
    large: int = 20000,
    transient: int = 2,
    periods: int = 2,
) -> dict:
    """``lyapunov --starts N`` at two sizes, short runs, so that the tails and the labels
    dominate.

    Returns ``ensemble_starts_per_s_small`` and ``ensemble_starts_per_s_large`` (starts a
    second of :func:`chaos.lyapunov_ensemble` at ``small`` and ``large`` starts, one core),
    ``ensemble_starts_small``/``_large`` (the sizes) and ``ensemble_scaling`` (the time a
    start at ``large`` over that at ``small``: 1 for a cost linear in the starts).

    Parameters
    ----------
    params : SleighParams
    small, large : int
        The two numbers of starts, each from ``p0 = 5, q0 = 0``.
    transient, periods : int
        Each run's transient and averaged periods.

    Returns
    -------
    dict
        The keys above (processor time, not wall time).
    """
    from . import chaos

    p0 = 5.0
    chaos.lyapunov_ensemble(params, p0, 0.0, starts=16, transient=2, periods=2)  # compile
    rate = {}
    for n in (small, large):
        t = time.process_time()
        chaos.lyapunov_ensemble(params, p0, 0.0, starts=n, transient=transient, periods=periods)
        rate[n] = n / (time.process_time() - t)
    return {
        "ensemble_starts_small": small,
        "ensemble_starts_large": large,
        "ensemble_starts_per_s_small": rate[small],
        "ensemble_starts_per_s_large": rate[large],
        "ensemble_scaling": rate[small] / rate[large],
    }


def bench_dask(
    params: SleighParams,
    *,
    nx: int = 100,
    ny: int = 100,
    transient: int = 100,
    periods: int = 100,
    workers: int = 2,
    repeats: int = 2,
) -> dict:
    """Reduced-chart throughput on a Dask ``LocalCluster`` against the local pool.

    Both run the same ``nx x ny`` Lyapunov chart with ``workers`` processes (the
    cluster's one-thread workers, the pool's forked processes); each is warmed up
    first (the cluster's start-up is not timed) and the best of ``repeats`` runs
    counts.  Returns ``chart_dask_local_periods_per_s``, ``chart_pool_periods_per_s``,
    ``chart_dask_local_efficiency`` (the first over the second; target >= 0.85) and
    ``chart_dask_identical`` (the two charts' arrays equal bit for bit).

    Parameters
    ----------
    params : SleighParams
        The chart's centre: ``mu`` over ``mu +- 0.05`` (within ``[0.01, 0.99]``), ``nu1``
        over ``[nu1, nu1 + 0.1]``.
    nx, ny : int
        The chart's points along ``mu`` and ``nu1``.
    transient, periods : int
        Each point's transient and averaged periods.
    workers : int
        Processes of the pool and workers of the cluster (``local:<workers>``).
    repeats : int
        Timed runs of each.

    Returns
    -------
    dict
        The keys above, with ``chart_dask_workers`` and ``chart_dask_grid``; where
        ``dask[distributed]`` is not installed, ``chart_dask_local_periods_per_s`` None and
        ``chart_dask_note``.
    """
    import os
    import tempfile

    from .chaos import charts
    from .runtime import executor

    try:
        import distributed  # noqa: F401
    except ImportError:
        return {
            "chart_dask_local_periods_per_s": None,
            "chart_dask_note": "dask[distributed] is not installed (the cluster extra)",
        }
    x = ("mu", max(params.mu - 0.05, 0.01), min(params.mu + 0.05, 0.99), nx)
    y = ("nu1", params.nu1, params.nu1 + 0.1, ny)
    work = nx * ny * (transient + periods)
    best, res = {"pool": 0.0, "dask": 0.0}, {}
    with tempfile.TemporaryDirectory() as tmp:

        def run(name, **kw):
            out = os.path.join(tmp, f"{name}.npz")
            t = time.perf_counter()
            r = charts.chart(
                "lyapunov", params, x, y, out=out, transient=transient, periods=periods, **kw
            )
            dt = time.perf_counter() - t
            os.unlink(out)
            return r, work / dt

        charts.chart(
            "lyapunov",
            params,
            x,
            y,
            out=os.path.join(tmp, "w.npz"),
            workers=workers,
            transient=2,
            periods=2,
        )
        with executor.executor(scheduler=f"local:{workers}") as ex:
            kw: dict = {"scheduler": ex.address}
            charts.chart(
                "lyapunov",
                params,
                x,
                y,
                out=os.path.join(tmp, "dw.npz"),
                transient=2,
                periods=2,
                **kw,
            )
            for _ in range(repeats):
                res["pool"], r = run("pool", workers=workers)
                best["pool"] = max(best["pool"], r)
                res["dask"], r = run("dask", **kw)
                best["dask"] = max(best["dask"], r)
    same = all(np.array_equal(res["pool"][k], res["dask"][k], equal_nan=True) for k in res["pool"])
    return {
        "chart_dask_local_periods_per_s": best["dask"],
        "chart_pool_periods_per_s": best["pool"],
        "chart_dask_local_efficiency": best["dask"] / best["pool"],
        "chart_dask_identical": bool(same),
        "chart_dask_workers": workers,
        "chart_dask_grid": f"{nx}x{ny}, {transient}+{periods} periods",
    }


def bench_rollout(
    params: SleighParams, *, points: int = 8, periods: int = 2, steps_per_period: int = 800
) -> dict:
    """``mujoco.rollout`` of a full-body chart chunk on 2 threads against 1.

    ``2 * points`` trajectories (a chunk's pairs), ``periods`` one-period rollouts
    each, as :func:`fullbody_charts.chunk` runs them.  Returns
    ``mujoco_rollout_steps_per_s_1thread``, ``..._2threads`` and
    ``mujoco_rollout_threads_speedup`` (target >= 1.7 on two free cores).

    Parameters
    ----------
    params : SleighParams
        The first point; point ``i`` has ``mu + 0.002*i`` (at most 0.99).
    points : int
        Grid points, each a pair of trajectories.
    periods : int
        Timed rollouts of one period each.
    steps_per_period : int
        RK4 steps a period.

    Returns
    -------
    dict
        The keys above and ``mujoco_rollout_identical`` (the final states on 1 and 2 threads
        equal bit for bit).
    """
    import mujoco
    from mujoco import rollout

    from .fullbody import charts as fullbody_charts

    models, starts = [], []
    for i in range(points):
        prm = params.replace(mu=min(0.99, params.mu + 0.002 * i))
        for dp in (0.0, fullbody_charts.D0):
            sim = fullbody_charts.build_sim(
                prm, steps_per_period=steps_per_period, p0=0.5 + dp, q0=0.05
            )
            models.append(sim.model)
            starts.append(sim.state())
    starts = np.array(starts)
    rates, finals = {}, {}
    for n in (1, 2):
        datas = [mujoco.MjData(models[0]) for _ in range(n)]
        with rollout.Rollout(nthread=n) as pool:
            pool.rollout(models, datas, starts, nstep=10)  # warm-up
            t = time.perf_counter()
            for _ in range(periods):
                out, _ = pool.rollout(models, datas, starts, nstep=steps_per_period)
            rates[n] = len(models) * periods * steps_per_period / (time.perf_counter() - t)
            finals[n] = out[:, -1].copy()
    return {
        "mujoco_rollout_steps_per_s_1thread": rates[1],
        "mujoco_rollout_steps_per_s_2threads": rates[2],
        "mujoco_rollout_threads_speedup": rates[2] / rates[1],
        "mujoco_rollout_identical": bool(np.array_equal(finals[1], finals[2])),
    }


def bench_fullbody_point(
    params: SleighParams,
    *,
    points: int = 2,
    periods: int = 100,
    transient: int = 1000,
    averaged: int = 1000,
    knife: str = "ideal",
) -> dict:
    """Seconds per grid point of a full-body Lyapunov chart (one process, one thread).

    A chunk of ``points`` points runs ``periods`` transient + ``periods`` averaged
    periods at the default 800 RK4 steps a period; the cost is linear in the
    one-period runs (``A`` over transient + averaged periods, ``B`` over the last
    ``min(transient, 50)`` transient periods and the averaged ones), so it is scaled
    to ``transient + averaged`` (the chart's defaults 1000 + 1000).  Returns
    ``fullbody_chart_point_s`` (at those defaults), ``fullbody_chart_point_s_500_500``
    (at Fig 10g's 500 + 500) and ``fullbody_period_run_s`` (one period of one run); with a
    physical ``knife`` (its recommended settings and steps a period) the keys end in
    ``_<knife>``.

    Parameters
    ----------
    params : SleighParams
        The first point; point ``i`` has ``mu + 0.002*i`` (at most 0.99).
    points : int
        Points of the timed chunk.
    periods : int
        The chunk's transient and its averaged periods (each).
    transient, averaged : int
        The chart's periods the time is scaled to (``fullbody_chart_point_s``).
    knife : str
        The knife (:data:`.fullbody.charts.KNIVES`).

    Returns
    -------
    dict
        The three keys above, in seconds.
    """
    from .fullbody import charts as fc
    from .fullbody import knives

    pts = [params.replace(mu=min(0.99, params.mu + 0.002 * i)).as_dict() for i in range(points)]
    opts = dict(
        p0=0.0,
        q0=0.0,
        transient=periods,
        periods=periods,
        steps_per_period=fc.steps_for_knife(knife),
        threads=1,
        knife=knife,
        knife_settings=knives.settings_for(knife),
    )
    fc.chunk("lyapunov", pts[:1], dict(opts, transient=1, periods=2))  # warm-up

    def runs(t, p):
        return t + min(t, fc.WARM) + 2 * p

    t0 = time.perf_counter()
    fc.chunk("lyapunov", pts, opts)
    per_run = (time.perf_counter() - t0) / points / runs(periods, periods)
    end = f"_{knife}" if knives.knife_class(knife).physical else ""
    return {
        f"fullbody_chart_point_s{end}": per_run * runs(transient, averaged),
        f"fullbody_chart_point_s_500_500{end}": per_run * runs(500, 500),
        f"fullbody_period_run_s{end}": per_run,
    }


def bench_render(params: SleighParams, *, frames: int = 60) -> dict:
    """Frames per second of ``sleigh-mj render`` at 640 x 480 (EGL), encoding included."""
    import os
    import tempfile

    from .fullbody import render

    if os.environ.get("MUJOCO_GL", "egl") != "egl":
        return {"render_fps": None, "render_note": "MUJOCO_GL is not egl"}
    with tempfile.TemporaryDirectory() as tmp:
        try:
            t = time.perf_counter()
            r = render.render_video(
                params,
                out=os.path.join(tmp, "b.mp4"),
                p0=0.5,
                q0=0.05,
                periods=frames / 30,
                width=640,
                height=480,
                camera="track",
                trail=True,
                steps_per_period=600,
            )
            dt = time.perf_counter() - t
        except render.RenderError as e:
            return {"render_fps": None, "render_note": str(e)}
    return {"render_fps": r["frames"] / dt}


def bench_scrutiny(*, points: int = 8) -> dict:
    """The cost of the report's robustness (``figures --scrutiny``): every claim's test at
    ``points`` points of its neighbourhood, on one core, projected to the default
    :data:`~sleigh_mj.claims.scrutiny.SAMPLES` points a claim on all cores (the chunks of a claim
    run in parallel)."""
    import os

    from .claims import registry as claims
    from .claims import scrutiny

    claims.clear_caches()  # Fig 7's three claims share a walk: time it once
    per_point = 0.0
    t0 = time.perf_counter()
    for c in claims.CLAIMS.values():
        nb = scrutiny.neighbourhood(c, samples=max(2, points))
        t = time.perf_counter()
        scrutiny.evaluate(c, nb["points"][:points], starts=nb["starts"][:points], workers=1)
        per_point += (time.perf_counter() - t) / points
    total = time.perf_counter() - t0
    cores = os.cpu_count() or 1
    return {
        "scrutiny_claims": len(claims.CLAIMS),
        "scrutiny_point_s_all_claims": per_point,
        "scrutiny_robustness_projected_s": per_point * scrutiny.SAMPLES / cores,
        "scrutiny_bench_s": total,
    }


def run_all(params: SleighParams, *, quick: bool = False) -> dict:
    """Every benchmark of the package, in one run.

    Parameters
    ----------
    params : SleighParams
        Parameters for the reduced-model and MuJoCo timings.
    quick : bool
        Short timings (seconds in all), for tests; the figures are noisier.
    """
    out = bench_reduced(
        params, scipy_periods=5 if quick else 20, reduced_periods=2000 if quick else 20000
    )
    out.update(bench_mujoco(params, steps=20000 if quick else 200000))
    out.update(bench_knives(params, steps=10000 if quick else 100000))
    out.update(
        bench_lyapunov(params, periods=2000 if quick else 20000, scipy_periods=3 if quick else 10)
    )
    out.update(
        bench_chart(
            params,
            nx=8 if quick else 64,
            ny=8 if quick else 32,
            transient=50 if quick else 500,
            periods=50 if quick else 500,
        )
    )
    out.update(
        bench_basins(
            params,
            nx=8 if quick else 64,
            ny=8 if quick else 32,
            transient=50 if quick else 500,
            periods=50 if quick else 500,
        )
    )
    out.update(bench_ensemble(params, small=256 if quick else 2000, large=2048 if quick else 20000))
    out.update(
        bench_dask(
            params,
            nx=12 if quick else 100,
            ny=12 if quick else 100,
            transient=20 if quick else 100,
            periods=20 if quick else 100,
            repeats=1 if quick else 2,
        )
    )
    out.update(
        bench_rollout(
            params,
            points=2 if quick else 8,
            periods=1 if quick else 2,
            steps_per_period=200 if quick else 800,
        )
    )
    out.update(bench_fullbody_point(params, points=1 if quick else 2, periods=5 if quick else 100))
    out.update(bench_fullbody_point(params, points=1, periods=5 if quick else 50, knife="damper"))
    out.update(bench_render(params, frames=15 if quick else 60))
    out.update(bench_scrutiny(points=1 if quick else 8))
    return out
