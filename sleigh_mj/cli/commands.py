"""The sub-commands of ``sleigh-mj``: for each, the function that declares its arguments and
its runner over the public API, and :data:`COMMANDS`, the table that holds them."""

from __future__ import annotations

import argparse
import contextlib
import json
import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..chaos.attractors import ENSEMBLE_ORIGINS, MAX_START_SPREAD
from ..chaos.charts import CHART_KINDS
from ..errors import ArgumentError
from ..params import (
    PARAM_NAMES,
    PARAM_RANGES,
    PRESET_ALIASES,
    PRESET_NOTES,
    PRESETS,
    preset,
)
from ..reduced import averaging, kernels
from ..reduced import model as reduced
from ..runtime import executor as _executor
from ..runtime import io as _io
from ..runtime.limits import MAX_FRAMES
from .args import (
    REGIME_TEXT,
    UsageError,
    add_param_flags,
    executor_flags,
    int_range,
    neighbourhood_flags,
    nonempty,
    number,
    open_unit,
    params_from,
    periods_flag,
    positive,
    state_flags,
    statistics_flags,
)

__all__ = [
    "COMMANDS",
    "Command",
    "emit",
    "VALIDATE_SAMPLES",
]

#: Samples a period that ``validate`` and ``realize`` compare at (``crossval.validate``'s
#: and ``knives.validate``'s default): their ``--steps-per-period`` must be a multiple.
VALIDATE_SAMPLES = 16


def _json_default(o):
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(type(o))


def _clean(o):
    """Replace non-finite floats by None so the output is strict JSON."""
    if isinstance(o, dict):
        return {k: _clean(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_clean(v) for v in o]
    if isinstance(o, (float, np.floating)):
        return float(o) if math.isfinite(o) else None
    if isinstance(o, np.ndarray):
        return _clean(o.tolist())
    return o


def emit(obj: dict, *, provenance: bool = True) -> None:
    """Print ``obj`` as one line of strict JSON, with the MuJoCo version it ran on.

    Parameters
    ----------
    obj : dict
        The result: arrays are written as lists, non-finite numbers as null.
    provenance : bool, keyword-only
        Add ``mujoco_version`` (not for a listing keyed by name).
    """
    if provenance and isinstance(obj, dict) and "mujoco_version" not in obj:
        obj = {**obj, "mujoco_version": _io.mujoco_version()}
    print(json.dumps(_clean(obj), default=_json_default))


def _out_path(path, suffix, name="out", nbytes=0):
    """Check an output path before any work (exit 2, one line, on failure)."""
    return _io.check_writable(path, name, suffix=suffix, nbytes=nbytes)


def cmd_presets(args):
    names = list(PRESETS) if args.preset is None else [PRESET_ALIASES.get(args.preset, args.preset)]
    for n in names:
        preset(n)  # an unknown name: one line naming --preset and the choices
    rows = {
        name: {
            **PRESETS[name].as_dict(),
            "D": PRESETS[name].D,
            "J": PRESETS[name].J,
            "description": PRESET_NOTES[name],
        }
        for name in names
    }
    if args.json:
        emit(rows, provenance=False)  # the presets by name: no run, no MuJoCo
        return
    head = "".join(f"{n:>8}" for n in PARAM_NAMES)
    print(f"{'preset':<8}{head}  description")
    for name in names:
        prm = PRESETS[name]
        vals = "".join(f"{v:>8.4g}" for v in prm.as_tuple())
        print(f"{name:<8}{vals}  {PRESET_NOTES[name]}")


def cmd_simulate(args):
    prm = params_from(args)
    if args.engine == "mujoco":  # its step and work limits first: they are what matters
        from ..fullbody import crossval

        crossval.check_fullbody_run(args.periods, args.samples, args.steps_per_period)
    # at most 12 float64 columns of periods*samples + 1 rows (np.savez, uncompressed)
    _out_path(args.out, ".npz", nbytes=12 * 8 * (float(args.periods) * args.samples + 1))
    if args.engine == "reduced":
        tr = reduced.trajectory(prm, args.p0, args.q0, args.periods, samples=args.samples)
        arrays = tr.arrays()
    else:
        from ..fullbody import crossval

        arrays = crossval.simulate_fullbody(
            prm,
            p0=args.p0,
            q0=args.q0,
            periods=args.periods,
            samples=args.samples,
            quiet=args.json,
            steps_per_period=args.steps_per_period,
        )
    meta = {
        "engine": args.engine,
        "p0": args.p0,
        "q0": args.q0,
        "periods": args.periods,
        "samples_per_period": args.samples,
    }
    if "steps_per_period" in arrays:
        meta["steps_per_period"] = int(arrays["steps_per_period"])
    _io.save_npz(args.out, arrays, params=prm, meta=meta, command=args.command_line)
    summary = {
        "path": args.out,
        "engine": args.engine,
        "periods": args.periods,
        "p_final": float(arrays["p"][-1]),
        "q_final": float(arrays["q"][-1]),
        "params": prm.as_dict(),
    }
    if args.json:
        emit(summary)
    else:
        print(
            f"wrote {args.out}: {args.engine} engine, {args.periods} periods, "
            f"p = {summary['p_final']:.6g}, q = {summary['q_final']:.6g} at the end"
        )


def cmd_momentum(args):
    prm = params_from(args)
    tau_end = 2 * np.pi * args.periods
    try:  # eq 18 beyond its step limit is reported, not a reason to drop eq 12's answer
        averaging.averaged_steps(prm)
        note = None
    except ArgumentError as e:  # it names nu1 and nu3, momentum's flags --nu1 and --nu3
        note = e.text(lambda n: f"--{n}").split(": ", 1)[-1]
    p_num = reduced.final_point(prm, 0.0, 0.0, args.periods)[0]  # streams: holds no history
    p_avg = math.nan if note else float(averaging.integrate_averaged(prm, [tau_end])[0])
    if note is None and not math.isfinite(p_avg):
        note = f"eq 18 grows without bound (|p| > {kernels.P_ESCAPE:g})"
    try:
        p22 = averaging.steady_momentum(prm)
    except ValueError:
        p22 = math.inf
    out = {
        "p_final_numeric": float(p_num),
        "p_final_averaged": p_avg,
        "p_steady_eq22": p22,
        "accelerating": averaging.accelerating(prm),
        **{k: v for k, v in averaging.steady_asymptotes(prm).items()},
        "periods": args.periods,
        "params": prm.as_dict(),
    }
    if note:
        out["averaged_note"] = note
    if args.json:
        emit(out)
    else:
        avg = f"{p_avg:.6g}" if not note else f"none: {note}"
        print(
            f"after {args.periods} periods from rest: p = {out['p_final_numeric']:.6g} (eq 12), "
            f"{avg} (averaged eq 18); steady eq 22: {p22:.6g}; "
            f"conditions 19 {'hold' if out['accelerating'] else 'fail'}"
        )


def _check_compared_steps(args) -> None:
    """``--steps-per-period`` of ``validate`` and ``realize``: a multiple of the
    :data:`VALIDATE_SAMPLES` samples a period they compare at (the library would refuse it
    naming its ``samples``, which these commands take no flag for)."""
    n = args.steps_per_period
    if n is not None and n % VALIDATE_SAMPLES:
        raise UsageError(
            f"sleigh-mj {args.command}: --steps-per-period must be a multiple of "
            f"{VALIDATE_SAMPLES} (the samples a period the comparison records), "
            f"got {n}"
        )


def _knife_set(args) -> dict:
    """``--knife-set``'s settings (:func:`.knives.parse_settings`)."""
    from ..fullbody import knives

    return knives.parse_settings(
        args.knife_set,
        knife=args.knife,
        drive=args.drive,
        knife_k=args.knife_k,
        steps_per_period=args.steps_per_period,
    )


def _validate_sensitivity(args):
    from ..claims import sensitivity

    settings = _knife_set(args)
    res = sensitivity.knife_verdict(
        params_from(args),
        knife=args.knife,
        knife_k=args.knife_k,
        drive=args.drive,
        settings=settings,
        steps_per_period=args.steps_per_period,
        p0=args.p0,
        q0=args.q0,
        periods=args.periods,
        transient=args.transient,
        sets=args.sets,
        workers=args.workers,
        scheduler=args.scheduler,
        out=args.out,
        quiet=args.json,
        command=args.command_line,
    )
    if args.json:
        emit(
            {k: v for k, v in res.items() if k != "sets"}
            | {"sets": [{k: v for k, v in s.items() if k != "statistics"} for s in res["sets"]]}
        )
    else:
        print(sensitivity.summary(res))


def cmd_robust(args):
    from ..claims import sensitivity

    r = sensitivity.robust(
        params_from(args),
        start=(args.p0, args.q0),
        radius=args.radius,
        samples=args.samples,
        seed=args.seed,
        level=args.level,
        workers=args.workers,
        scheduler=args.scheduler,
    )
    if args.json:
        emit(r)
    else:
        print(sensitivity.robust_summary(r))


def cmd_validate(args):
    from ..fullbody import crossval

    if args.statistics and args.sensitivity:
        _validate_sensitivity(args)
        return
    settings = _knife_set(args)
    if args.statistics:
        from ..fullbody import statistics

        prm = params_from(args)
        out = statistics.validate_statistics(
            prm,
            p0=args.p0,
            q0=args.q0,
            periods=args.periods,
            transient=args.transient,
            workers=args.workers,
            scheduler=args.scheduler,
            steps_per_period=args.steps_per_period,
            segment_set=args.segment_set,
            quiet=args.json,
            knife=args.knife,
            knife_k=args.knife_k,
            drive=args.drive,
            settings=settings,
            out=args.out,
            command=args.command_line,
        )
        if args.json:
            emit(out.to_dict())
        else:
            print(statistics.summary(out))
        return
    _check_compared_steps(args)
    prm = params_from(args)
    res = crossval.validate(
        prm,
        p0=args.p0,
        q0=args.q0,
        periods=args.periods,
        steps_per_period=args.steps_per_period,
        quiet=args.json,
        knife=args.knife,
        knife_k=args.knife_k,
        drive=args.drive,
        **settings,
    )
    out = res.to_dict()
    if args.json:
        emit(out)
        return
    from ..fullbody import knives

    if knives.knife_class(out["knife"]).physical:
        _print_knife(out)
        return
    print(
        f"MuJoCo full body against the reduced model, {out['periods']} periods from "
        f"p0={out['p0']:g}, q0={out['q0']:g} (RK4, {out['steps_per_period']} steps/period)"
    )
    print("  parameters: " + ", ".join(f"{k}={v:g}" for k, v in out["params"].items()))
    _print_errors(out)
    print(f"  {'knife edge: largest lateral speed of R':<42} {out['constraint_residual_max']:.2e}")
    print(f"  {'drive: largest |eta - eps sin tau|':<42} {out['drive_residual_max']:.2e}")
    print("  verdict: " + crossval.verdict(res))


#: The comparison as ``validate`` and ``check`` print it; ``{force}`` is what gives F (the
#: exact knife's multiplier, or a physical knife's own force: its contact's or actuator's).
ERROR_LABELS = (
    ("p_rel_err", "momentum p (eq 4 vs eq 12)"),
    ("q_rel_err", "angular momentum q"),
    ("F_rel_err", "knife reaction F ({force} vs eq 10a)"),
    ("xy_rel_err", "path of R (joints vs eq 10)"),
)


def _print_errors(out: dict, *, force: str = "multiplier") -> None:
    for k, label in ERROR_LABELS:
        print(f"  {label.format(force=force):<42} relative error {out[k]:.2e}")


def _print_knife(out):
    print(
        f"MuJoCo physical knife '{out['knife']}' with drive '{out['drive']}' against the "
        f"reduced model, {out['periods']} periods from p0={out['p0']:g}, q0={out['q0']:g} "
        f"(implicit, {out['steps_per_period']} steps/period, "
        f"{out['mujoco_steps_per_s']:.3g} steps/s)"
    )
    print("  settings: " + ", ".join(f"{k}={v:g}" for k, v in out["settings"].items()))
    for k in ("p_rel_err", "q_rel_err", "F_rel_err", "xy_rel_err"):
        print(f"  {k:<28} {out[k]:.2e}")
    print(
        f"  {'lateral slip speed of R':<28} max {out['slip_speed_max']:.2e}, "
        f"rms {out['slip_speed_rms']:.2e} (on the axis at the step's start; "
        f"at its end max {out['slip_end_axis_max']:.2e})"
    )
    if out.get("slip_force_consistency") is not None:
        print(
            f"  {'slip against eq 10a F/k':<28} max|slip + F/k| / max|F/k| "
            f"{out['slip_force_consistency']:.2e}"
        )
    if out["normal_force_min"] is not None:
        print(
            f"  {'normal force':<28} min {out['normal_force_min']:.3g}; lateral friction "
            f"saturated in {out['friction_saturated_fraction']:.1%} of samples "
            f"(largest use of the cone {out['friction_use_max']:.2f})"
        )
    print(
        f"  {'drive: |eta - eps sin tau|':<28} {out['drive_residual_max']:.2e}"
        + (
            f" (crank lag {out['crank_lag_max']:.2e})"
            if out["drive"] == "yoke"
            else " (exact drive, solved with the implicit integrator's matrix)"
        )
    )
    print(f"  knife: {out['knife_verdict']}")


def cmd_realize(args):
    from ..fullbody import knives

    _check_compared_steps(args)
    prm = (
        params_from(args)
        if (args.preset or any(getattr(args, n) is not None for n in PARAM_NAMES))
        else None
    )
    out = knives.realize(
        args.knife,
        args.sweep,
        params=prm,
        periods=args.periods,
        out=args.out,
        quiet=args.json,
        command=args.command_line,
        workers=args.workers,
        scheduler=args.scheduler,
        drive=args.drive,
        steps_per_period=args.steps_per_period,
    )
    if args.json:
        emit(out)
        return
    name = out["sweep"]["name"]
    print(
        f"convergence of knife '{out['knife']}' (drive '{out['drive']}') in {name} "
        f"(order {out['order']:.3g} against {out['order_against']}, positive where the error "
        f"falls as the knife stiffens, over {out['order_points']} points above the floor)"
    )
    for case, spec in out["cases"].items():
        print(f"  {case}: {spec['periods']} periods from p = {spec['p0']:g}, q = {spec['q0']:g}")
        for v, pt in zip(out["sweep"]["values"], out["points"]):
            r = pt if case in ("fig2", "run") else pt[case]
            head = f"    {name}={v:<10.4g}"
            if not math.isfinite(r["p_rel_err"]):
                print(f"{head} {r['knife_verdict']}")
                continue
            sat = r["friction_saturated_fraction"]
            verdict = "" if r["knife_verdict"] == "holds" else f"  ({r['knife_verdict']})"
            print(
                f"{head} p {r['p_rel_err']:.2e}  q {r['q_rel_err']:.2e}"
                f"  F {r['F_rel_err']:.2e}  slip {r['slip_speed_max']:.2e}"
                + ("" if sat is None else f"  saturated {sat:.1%}")
                + verdict
            )


def cmd_lyapunov_ensemble(args, prm):
    from .. import chaos

    r = chaos.lyapunov_ensemble(
        prm,
        args.p0,
        args.q0,
        starts=args.starts,
        spread=args.start_spread,
        origin=args.start_from,
        transient=args.transient,
        periods=args.periods,
        seed=args.seed,
    )
    out = r.to_dict()
    if args.json:
        emit(out)
        return
    if r.members == 0:
        print(f"all {r.starts} orbits escaped (unbounded growth): no exponents")
        return
    L, se = r.exponents, r.stderr
    print(
        f"Lyapunov exponents of the map from {r.starts} starts ({r.members} on the "
        f"main attractor, {r.escaped} escaped): {L[0]:.5f} +- {se[0]:.1e}, "
        f"{L[1]:.5f} +- {se[1]:.1e} (per period; between starts "
        f"{r.stderr_between[0]:.1e}, {r.stderr_between[1]:.1e}; within "
        f"{r.stderr_within[0]:.1e}, {r.stderr_within[1]:.1e}); Kaplan-Yorke "
        + (
            f"dimension {r.kaplan_yorke:.4f} +- {r.kaplan_yorke_stderr:.4f}"
            if r.kaplan_yorke is not None
            else f"dimension none ({r.kaplan_yorke_reason})"
        )
        + f"; regime: {r.regime}"
    )
    for i, a in enumerate(r.attractors):
        print(f"  attractor {i + 1}: {a['label']}, {a['count']} of {r.starts} starts")


def cmd_lyapunov(args):
    from .. import chaos

    prm = params_from(args)
    if args.starts is not None:
        return cmd_lyapunov_ensemble(args, prm)
    r = chaos.lyapunov(prm, args.p0, args.q0, transient=args.transient, periods=args.periods)
    out = r.to_dict()
    if args.json:
        emit(out)
    elif r.escaped:
        print("the orbit escaped (unbounded growth): no exponents")
    else:
        ky = "none" if r.kaplan_yorke is None else f"{r.kaplan_yorke:.4f}"
        how = f"L1 {r.L1:.5f} +- {r.L1_stderr:.1e} over {r.checked_periods} periods" + (
            ", checked at half the step" if r.half_step else ""
        )
        print(
            f"Lyapunov exponents of the map: {r.exponents[0]:.5f} +- {r.stderr[0]:.1e}, "
            f"{r.exponents[1]:.5f} +- {r.stderr[1]:.1e} (per period); Kaplan-Yorke "
            f"dimension {ky}; regime: {r.kind}"
            + ("" if r.settled else f" ({r.reason})")
            + f"; decided on {how}"
        )


def cmd_monodromy(args):
    from .. import chaos

    prm = params_from(args)
    eq24 = args.eq24 or prm.D == 0
    r = chaos.monodromy(prm, args.p0, args.q0, eq24=args.eq24)
    out = {
        "matrix": r["matrix"],
        "multipliers": [[z.real, z.imag] for z in r["multipliers"]],
        "multipliers_abs": np.abs(r["multipliers"]),
        "unstable": r["unstable"],
        "log_det": r["log_det"],
        "system": "eq24" if eq24 else "linearisation",
        "steps": kernels.steps_for(prm),
        "params": prm.as_dict(),
    }
    if args.json:
        emit(out)
    else:
        m = r["matrix"]
        print(
            f"monodromy ({out['system']}): [[{m[0, 0]:.6g}, {m[0, 1]:.6g}], [{m[1, 0]:.6g}, "
            f"{m[1, 1]:.6g}]]; |multipliers| = {out['multipliers_abs'][0]:.6g}, "
            f"{out['multipliers_abs'][1]:.6g}: {'unstable' if r['unstable'] else 'stable'}"
        )


def cmd_orbit_diagram(args):
    from ..chaos import charts

    prm = params_from(args)
    vary = charts.parse_range(args.vary, "vary")
    _out_path(args.out, ".npz")
    if args.png is not None:
        _out_path(args.png, ".png", "png")
    res = charts.orbit_diagram(
        prm,
        vary,
        p0=args.p0,
        q0=args.q0,
        transient=args.transient,
        keep=args.keep,
        lyap_periods=args.lyap_periods,
        workers=args.workers,
        scheduler=args.scheduler,
        quiet=args.json,
        out=args.out,
        command=args.command_line,
    )
    if args.png:
        charts.plot_orbit_diagram(
            res,
            name=vary[0],
            path=args.png,
            title=f"orbit diagram over {vary[0]}",
            description=args.command_line,
        )
    summary = {
        "path": args.out,
        "png": args.png,
        "values": len(res["values"]),
        "escaped": int(res["escaped"].sum()),
        "params": prm.as_dict(),
    }
    if args.json:
        emit(summary)
    else:
        print(f"wrote {args.out}" + (f" and {args.png}" if args.png else ""))


def cmd_chart(args):  # noqa: C901
    from ..chaos import ATTRACTOR_KEYS, charts

    prm = params_from(args)
    x = charts.parse_range(args.x, "x")
    y = charts.parse_range(args.y, "y")
    _out_path(args.out, ".npz")
    if args.png is not None:
        _out_path(args.png, ".png", "png")
    res = charts.chart(
        args.kind,
        prm,
        x,
        y,
        out=args.out,
        p0=args.p0,
        q0=args.q0,
        transient=args.transient,
        periods=args.periods,
        workers=args.workers,
        scheduler=args.scheduler,
        engine=args.engine,
        knife=args.knife,
        knife_k=args.knife_k,
        steps_per_period=args.steps_per_period,
        threads=args.threads,
        quiet=args.json,
        command=args.command_line,
    )
    if args.png:
        charts.plot_chart(
            res,
            kind=args.kind,
            x_name=x[0],
            y_name=y[0],
            path=args.png,
            title=f"{args.kind} chart",
            description=args.command_line,
        )
    summary = {
        "path": args.out,
        "png": args.png,
        "kind": args.kind,
        "engine": args.engine,
        "shape": [len(res["y"]), len(res["x"])],
        "params": prm.as_dict(),
    }
    if "escaped" in res:
        summary["escaped"] = int(res["escaped"].sum())
    if "finite" in res:
        summary["non_finite"] = int((~res["finite"]).sum())
    if args.kind == "basins":
        summary["basin_fractions"] = res["basin_fractions"]
        summary["attractors"] = [{k: a[k] for k in ATTRACTOR_KEYS} for a in res["attractors"]]
    if "warned" in res:
        summary["warned"] = int(res["warned"].sum())
    counts = charts.counts(res, args.kind)
    if counts:
        summary["counts"] = counts
    if args.json:
        emit(summary)
    else:
        print(f"wrote {args.out}" + (f" and {args.png}" if args.png else ""))
        if counts:
            print("  points: " + ", ".join(f"{v} {k}" for k, v in counts.items()))
        for k, v in summary.get("basin_fractions", {}).items():
            print(f"  {100 * v:6.2f} %  {k}")


def cmd_check(args):
    from ..fullbody import user

    u = user.from_mjcf(
        args.path,
        knife_site=args.knife_site,
        mass_joint=args.mass_joint,
        eps=args.eps,
        omega=args.omega,
        platform=args.platform,
        **({} if args.knife_axis is None else {"knife_axis": args.knife_axis}),
    )
    if args.statistics:
        from ..fullbody import statistics

        st = user.statistics(
            u,
            knife=args.knife,
            drive=args.drive,
            p0=args.p0,
            q0=args.q0,
            periods=args.periods,
            transient=args.transient,
            steps_per_period=args.steps_per_period,
            segment_set=args.segment_set,
            workers=args.workers,
            scheduler=args.scheduler,
            out=args.out,
            command=args.command_line,
            quiet=args.json,
        )
        verdict = statistics.verdict(st)
        if args.json:
            emit({**st.to_dict(), **u.to_dict(), "verdict": verdict})
            return
        _print_reading(args, u)
        print(statistics.summary(st))
        print("  verdict: " + verdict)
        return
    res = user.validate(
        u,
        p0=args.p0,
        q0=args.q0,
        periods=args.periods,
        steps_per_period=args.steps_per_period,
        knife=args.knife,
        drive=args.drive,
        quiet=args.json,
    )
    verdict = _check_verdict(res, args.knife)
    if args.json:
        emit({**res.to_dict(), **u.to_dict(), "verdict": verdict})
        return
    _print_reading(args, u)
    knife = (
        f"the exact knife at {args.knife_site!r}"
        if args.knife == "exact"
        else "the model's own knife"
    )
    drive = (
        f"the exact drive of {args.mass_joint!r}"
        if args.drive == "exact"
        else f"its actuator {args.drive[9:]!r} given eta = eps*sin(omega*t)"
    )
    print(
        f"with {knife} and {drive}, {res.periods} periods from p0={res.p0:g}, q0={res.q0:g} "
        f"({res.steps_per_period} steps/period):"
    )
    out = res.to_dict()
    _print_errors(out, force="its force" if args.knife == "model" else "multiplier")
    print(f"  {'knife: largest lateral speed of R':<42} {out['slip_speed_max']:.2e}")
    if out.get("normal_force_min") is not None:
        print(
            f"  {'knife: normal force':<42} min {out['normal_force_min']:.3g}; lateral "
            f"friction saturated in {out['friction_saturated_fraction']:.1%} of samples"
        )
    print(f"  {'drive: largest |eta - eps sin tau|':<42} {out['drive_residual_max']:.2e}")
    print("  verdict: " + verdict)


def _check_verdict(res, knife: str) -> str:
    """The exact knife and drive's :func:`.crossval.verdict`; else whether the model's own
    knife held, how far its servo lags and the largest error they make."""
    from ..fullbody import crossval

    if knife == "exact" and res.drive == "exact":
        return crossval.verdict(res)
    errs = max(res.p_rel_err, res.q_rel_err, res.F_rel_err, res.xy_rel_err)
    parts = [f"the model's knife {res.knife_verdict}"] if knife == "model" else []
    if res.drive != "exact":
        parts.append(
            f"its servo misses eta = eps*sin(omega*t) by up to {res.drive_residual_max:.2g}"
        )
    return (
        "; ".join(parts) + f"; the largest relative error against eq 12 is {errs:.2g} (a "
        "physical part's error, falling as it stiffens; over long runs compare the "
        "attractors: --statistics)"
    )


def _print_reading(args, u) -> None:
    un = u.units
    print(
        f"{args.path} read as the Chaplygin sleigh (units: mass {un['mass']:.6g}, time "
        f"{un['time']:.6g}, length {un['length']:g} of the model's)"
    )
    for r in u.read_from:
        print(f"  {r['quantity']:<4} {r['value']:<14.9g} {r['element']}")
    for part in u.parts["mechanism"]:
        print(
            f"  part {part['part']} {part['body']!r} (joint {part['joint']!r}, mass "
            f"{part['mass']:.3g}): counted {part['counted']}"
        )


def cmd_derive(args):
    from ..reduced import derivation

    if not (args.check or args.latex):
        raise UsageError("sleigh-mj derive: give --check and/or --latex")
    if args.json:
        out = derivation.check() if args.check else {}
        if args.latex:
            out["latex"] = derivation.latex()
        emit(out)
        return
    if args.latex:
        print(derivation.latex())
    if args.check:
        out = derivation.check()
        for k, v in out.items():
            if k != "notes":
                print(f"{k:<22} {'agrees' if v else 'DIFFERS'}")
        for n in out["notes"]:
            print(f"note: {n}")


def cmd_render(args):
    prm = params_from(args)
    _out_path(args.out, ".mp4")
    from ..fullbody import render as _render

    res = _render.render_video(
        prm,
        out=args.out,
        p0=args.p0,
        q0=args.q0,
        periods=args.periods,
        fps=args.fps,
        frames_per_period=args.frames_per_period,
        width=args.width,
        height=args.height,
        camera=args.camera,
        trail=args.trail,
        quiet=args.json,
        command=args.command_line,
        knife=args.knife,
    )
    if args.json:
        emit(
            {
                k: res[k]
                for k in (
                    "frames",
                    "seconds",
                    "fps",
                    "path",
                    "periods",
                    "periods_per_second",
                    "backend",
                    "camera",
                )
            }
        )
    else:
        print(
            f"wrote {res['path']}: {res['frames']} frames, {res['seconds']:.2f} s at "
            f"{res['fps']} fps ({res['periods_per_second']:g} periods per second of video)"
        )


def cmd_figures(args):
    from ..report import figures

    _io.check_writable(args.out_dir, "out_dir", directory=True)
    res = figures.run_figures(
        args.out_dir,
        only=args.only,
        quick=args.quick,
        workers=args.workers,
        scheduler=args.scheduler,
        quiet=args.json,
        command=args.command_line,
        scrutiny=args.scrutiny,
    )
    counts = {}
    for r in res["rows"]:
        counts[r["verdict"]] = counts.get(r["verdict"], 0) + 1
    if args.json:
        emit(
            {
                "pngs": res["pngs"],
                "report": res["report"],
                "verdicts": counts,
                "seconds": res["seconds"],
            }
        )
    else:
        from ..report.figkit import DECIDED, INCONCLUSIVE

        line = ", ".join(f"{counts[k]} {k}" for k in DECIDED if k in counts)
        if counts.get(INCONCLUSIVE):
            line += f"; {counts[INCONCLUSIVE]} {INCONCLUSIVE} (counted apart)"
        print(f"wrote {len(res['pngs'])} figures and {res['report']} (and its .html): {line}")


def _parse_at(text):
    """``--at mu=0.3,s=0.7`` -> {"mu": 0.3, "s": 0.7}."""
    out = {}
    for item in text.split(","):
        name, eq, value = item.partition("=")
        name = name.strip()
        if not eq or name not in PARAM_NAMES:
            raise ArgumentError(
                "at",
                f"{{arg}} must be NAME=VALUE pairs separated by commas, NAME one of "
                f"{', '.join(PARAM_NAMES)}; got {item!r}",
            )
        if name in out:
            raise ArgumentError("at", f"{{arg}} gives {name} twice ({text!r}); give it once")
        try:
            out[name] = float(value)
        except ValueError:
            raise ArgumentError(
                "at", f"{{arg}}: {name} must be a number ({PARAM_RANGES[name]}), got {value!r}"
            ) from None
    return out


def cmd_scrutinize(args):
    from ..claims import registry as claims
    from ..claims import scrutiny

    if args.list:
        if args.claim is not None:
            raise ArgumentError("list", "{arg} lists the claims; give it without --claim")
        rows = [
            {"claim": c.name, "figure": c.figure, "text": c.text, "chaos": c.chaos}
            for c in claims.CLAIMS.values()
        ]
        if args.json:
            emit({"claims": rows})
        else:
            for r in rows:
                print(f"{r['claim']:<22} {r['text']}")
        return
    if args.claim is None:
        raise ArgumentError("claim", "{arg} NAME is required (or --list to see the names)")
    c = claims.claim(args.claim)
    at = _parse_at(args.at) if args.at is not None else None
    if args.out is not None:
        _out_path(args.out, ".json")
    with (
        _executor.session(workers=args.workers, scheduler=args.scheduler)
        if _executor.check_scheduler(args.scheduler)
        else contextlib.nullcontext()
    ):
        res = scrutiny.scrutinize(
            c,
            radius=args.radius,
            samples=args.samples,
            seed=args.seed,
            starts=args.starts,
            search=args.search,
            at=at,
            out=args.out,
            workers=args.workers,
            command=args.command_line,
            quiet=args.json,
        )
    if args.json:
        emit(res)
    else:
        print(scrutiny.summary(res))
        if args.out:
            print(f"wrote {args.out}")


def cmd_bench(args):
    from .. import bench

    if args.preset is None and all(getattr(args, n) is None for n in PARAM_NAMES):
        args.preset = "fig10g"  # the bench's default: a chaotic attractor (Fig 10g)
    prm = params_from(args)
    out = bench.run_all(prm, quick=args.quick)
    if args.json:
        emit(out)
    else:
        for k, v in out.items():
            print(f"{k:>34}: {v:.6g}" if isinstance(v, float) else f"{k:>34}: {v}")


def _args_presets(p: argparse.ArgumentParser) -> None:
    p.add_argument("--preset", type=nonempty("preset"), help="only this one")
    p.add_argument("--json", action="store_true")


def _args_simulate(p: argparse.ArgumentParser) -> None:
    add_param_flags(p)
    state_flags(p)
    p.add_argument(
        "--engine",
        choices=("reduced", "mujoco"),
        default="reduced",
        help="reduced: eqs 7-12; mujoco: the full body",
    )
    periods_flag(p, required=True)
    p.add_argument(
        "--samples",
        type=int_range("samples", 16),
        default=16,
        help="samples per period, even and dividing the steps of a period: "
        "16, 32 or 64 at the reduced model's usual 64 steps (default 16)",
    )
    p.add_argument(
        "--steps-per-period",
        type=int_range("steps-per-period", 16),
        default=None,
        help="MuJoCo RK4 steps per period (mujoco engine; default: chosen from the run)",
    )
    p.add_argument("--out", type=nonempty("out"), required=True, help="output .npz")
    p.add_argument("--json", action="store_true")


def _args_momentum(p: argparse.ArgumentParser) -> None:
    add_param_flags(p)
    periods_flag(p, default=1000, help="periods from rest")
    p.add_argument("--json", action="store_true")


def _args_check(p: argparse.ArgumentParser) -> None:
    p.add_argument("path", metavar="MODEL", help="the MJCF file of your sleigh")
    p.add_argument(
        "--knife-site",
        required=True,
        type=nonempty("knife-site"),
        help="the site at the knife point R",
    )
    p.add_argument(
        "--mass-joint",
        required=True,
        type=nonempty("mass-joint"),
        help="the slide of the moving mass across the platform",
    )
    p.add_argument(
        "--eps",
        required=True,
        type=positive("eps"),
        help="the drive's amplitude, in the model's length unit",
    )
    p.add_argument(
        "--omega",
        required=True,
        type=positive("omega"),
        help="the drive's angular frequency, in the model's inverse time unit",
    )
    p.add_argument(
        "--platform",
        type=nonempty("platform"),
        default=None,
        help="the platform's body (default: found from the mass's slide)",
    )
    p.add_argument(
        "--knife-axis",
        type=axis_flag,
        metavar="X,Y,Z",
        help="the knife's direction in the site's frame (default: the site's x axis, 1,0,0)",
    )
    p.add_argument(
        "--knife",
        choices=user_knives(),
        default="exact",
        help="exact: the project's velocity-equality knife at the site; model: the model's "
        "own (its contact, wheel or damper actuator) (default exact)",
    )
    p.add_argument(
        "--drive",
        type=drive_flag,
        default="exact",
        metavar="exact|actuator:NAME",
        help="exact: eta = eps*sin(omega*t) prescribed; actuator:NAME: the model's actuator "
        "NAME on the mass's slide, given that control (default exact)",
    )
    state_flags(p)
    periods_flag(p, help="periods (default 20; 2000 with --statistics)")
    p.add_argument(
        "--steps-per-period",
        type=int_range("steps-per-period", 16),
        default=None,
        help="steps per period (default: chosen from the run, >= 400 for the exact knife, "
        "1600 with --statistics; the model's own timestep for its own knife)",
    )
    statistics_flags(p)
    p.add_argument("--json", action="store_true")


def user_knives() -> tuple:
    """``check --knife``'s choices (:data:`.fullbody.user.KNIVES`, without importing
    MuJoCo)."""
    return ("exact", "model")


def axis_flag(text: str) -> tuple:
    """``check --knife-axis``: three finite numbers, not all zero, ``X,Y,Z``."""
    try:
        v = tuple(float(x) for x in text.split(","))
    except ValueError:
        v = ()
    if len(v) != 3 or not all(math.isfinite(x) for x in v) or not any(v):
        raise argparse.ArgumentTypeError(
            f"--knife-axis must be three finite numbers X,Y,Z, not all 0, got {text!r}"
        )
    return v


def drive_flag(text: str) -> str:
    """``check --drive``: ``exact`` or ``actuator:NAME``."""
    if text == "exact" or (text.startswith("actuator:") and text[9:].strip()):
        return text
    raise argparse.ArgumentTypeError(
        f"--drive must be exact or actuator:NAME (the model's actuator on the mass's slide), "
        f"got {text!r}"
    )


def _args_validate(p: argparse.ArgumentParser) -> None:
    add_param_flags(p)
    state_flags(p)
    periods_flag(p, help="periods (default 100; 2000 with --statistics)")
    p.add_argument(
        "--steps-per-period",
        type=int_range("steps-per-period", 16),
        default=None,
        help="MuJoCo steps per period (default: chosen from the run, >= 400 for the ideal "
        "knife, 1600 with --statistics; a physical knife's recommended ones, raised where a "
        "probe of the run's states is unstable)",
    )
    statistics_flags(p)
    p.add_argument(
        "--sensitivity",
        action="store_true",
        help="with --statistics: judge the knife against the reduced model's own spread "
        "under +-0.5 %% and +-1 %% changes of each parameter, on --sets segment sets, with the "
        "equivalent parameter change",
    )
    p.add_argument(
        "--sets",
        type=int_range("sets", 1, 16),
        default=2,
        help="with --sensitivity: independent segment sets that must agree",
    )
    p.add_argument(
        "--knife", default="ideal", help="ideal (exact multiplier), damper, skate, wheel"
    )
    p.add_argument(
        "--knife-k",
        type=number("knife-k"),
        default=None,
        help="damper: lateral damping k; skate, wheel: friction coefficient (> 0)",
    )
    p.add_argument(
        "--drive",
        default=None,
        help="prescribed (exact; --knife ideal or damper) or yoke (physical knives' default)",
    )
    p.add_argument(
        "--knife-set",
        type=nonempty("knife-set"),
        default=None,
        metavar="NAME=V,...",
        help="a physical knife's other settings by name (knives.DEFAULTS: solref, "
        "yoke_solref, servo, load, impratio), a time constant also in steps: "
        "solref=2h,yoke_solref=2h is two steps of --steps-per-period",
    )
    p.add_argument("--json", action="store_true")


def _args_realize(p: argparse.ArgumentParser) -> None:
    add_param_flags(p)
    p.add_argument("--knife", required=True, help="damper, skate or wheel")
    p.add_argument(
        "--sweep",
        required=True,
        help="NAME:LO:HI:N, a log grid (damper: k; skate: friction, solref, "
        "impratio; wheel: friction, solref); the fitted order is "
        "against the stiffness (1/solref for solref, the value otherwise), "
        "positive where the error falls as the knife stiffens",
    )
    periods_flag(p, help="periods of the run (default 100 at Fig 2, 5 at Fig 10g)")
    p.add_argument(
        "--drive",
        default=None,
        help="yoke (default) or prescribed (the exact drive, --knife damper only)",
    )
    p.add_argument(
        "--steps-per-period",
        type=int_range("steps-per-period", 16),
        default=None,
        help="steps per period of every point (default: the knife's recommended "
        "steps, more where the platform turns fast)",
    )
    p.add_argument("--out", default=None, help="result .json (resumable: parts beside it)")
    executor_flags(p, "processes, one sweep point each")
    p.add_argument("--json", action="store_true")


def _args_lyapunov(p: argparse.ArgumentParser) -> None:
    add_param_flags(p)
    state_flags(p)
    p.add_argument(
        "--transient", type=int_range("transient", 0), default=1000, help="periods discarded first"
    )
    periods_flag(p, least=2, default=10000, help="periods averaged (>= 2)")
    p.add_argument(
        "--starts",
        type=int_range("starts", 1, 100000),
        default=None,
        help="an ensemble of N orbits run together, with between-start errors",
    )
    p.add_argument(
        "--start-spread",
        type=positive("start-spread", MAX_START_SPREAD, "R"),
        default=0.1,
        help=f"largest offset R of the starts in p and in q, "
        f"0 < R <= {MAX_START_SPREAD:g} (default 0.1)",
    )
    p.add_argument(
        "--start-from",
        choices=ENSEMBLE_ORIGINS,
        default="attractor",
        help="centre of the starts: attractor, the point reached after the "
        "transient (default), or given, --p0 --q0 themselves",
    )
    p.add_argument(
        "--seed",
        type=int_range("seed", 0),
        default=0,
        help="seed of the start offsets (default 0)",
    )
    p.add_argument("--json", action="store_true")


def _args_monodromy(p: argparse.ArgumentParser) -> None:
    add_param_flags(p)
    state_flags(p)
    p.add_argument(
        "--eq24",
        action="store_true",
        help="the homogeneous system of eq 24 (D = 0, no forcing) whatever D, s",
    )
    p.add_argument("--json", action="store_true")


def _args_orbit_diagram(p: argparse.ArgumentParser) -> None:
    add_param_flags(p)
    state_flags(p)
    p.add_argument("--vary", type=nonempty("vary"), required=True, help="NAME:START:STOP:COUNT")
    p.add_argument(
        "--transient",
        type=int_range("transient", 0),
        default=500,
        help="periods discarded at each value",
    )
    p.add_argument(
        "--keep",
        type=int_range("keep", 2),
        default=100,
        help="periods kept at each value (>= 2: the classification compares points)",
    )
    p.add_argument(
        "--lyap-periods",
        type=int_range("lyap-periods", 0),
        default=500,
        help="periods averaged for the exponents at each value (0: none)",
    )
    executor_flags(p, "processes for the exponents")
    p.add_argument("--out", type=nonempty("out"), required=True)
    p.add_argument("--png", type=nonempty("png"))
    p.add_argument("--json", action="store_true")


def _args_chart(p: argparse.ArgumentParser) -> None:
    add_param_flags(p)
    state_flags(p)
    p.add_argument(
        "--kind",
        choices=CHART_KINDS,
        required=True,
        help="lyapunov (largest exponent), regime, instability (eq 24's "
        "multipliers) or basins (the attractor of each start). Regime codes "
        "(the .npz's regime, named in its regime_names): " + REGIME_TEXT,
    )
    p.add_argument(
        "--x",
        type=nonempty("x"),
        required=True,
        help="NAME:START:STOP:COUNT (horizontal axis; NAME a parameter, or p0/q0 "
        "for initial conditions)",
    )
    p.add_argument(
        "--y", type=nonempty("y"), required=True, help="NAME:START:STOP:COUNT (vertical axis)"
    )
    p.add_argument(
        "--transient",
        type=int_range("transient", 0),
        default=1000,
        help="periods discarded at each point",
    )
    periods_flag(p, least=2, default=1000, help="periods averaged at each point (>= 2)")
    executor_flags(p)
    p.add_argument(
        "--engine",
        choices=("reduced", "mujoco"),
        default="reduced",
        help="reduced: eqs 12/24 (default); mujoco: every point from full-body "
        "MuJoCo runs (lyapunov, regime)",
    )
    p.add_argument(
        "--knife",
        type=nonempty("knife"),
        default="ideal",
        help="knife edge of the full-body model (--engine mujoco): ideal, damper, skate, wheel",
    )
    p.add_argument(
        "--knife-k",
        type=number("knife-k"),
        default=None,
        help="a physical knife's damping k (damper) or friction (skate, wheel); "
        "default the recommended one",
    )
    p.add_argument(
        "--steps-per-period",
        type=int_range("steps-per-period", 16),
        default=None,
        help="MuJoCo steps per period (--engine mujoco; default 800 with the ideal "
        "knife, 1600 with a physical one)",
    )
    p.add_argument(
        "--threads",
        type=int_range("threads", 1, 256),
        default=1,
        help="mujoco.rollout threads inside each full-body chunk (default 1)",
    )
    p.add_argument("--out", type=nonempty("out"), required=True)
    p.add_argument("--png", type=nonempty("png"))
    p.add_argument("--json", action="store_true")


def _args_derive(p: argparse.ArgumentParser) -> None:
    p.add_argument("--check", action="store_true", help="compare each step with the paper")
    p.add_argument("--latex", action="store_true", help="print the derived equations")
    p.add_argument("--json", action="store_true")


def _args_render(p: argparse.ArgumentParser) -> None:
    from ..fullbody.render import CAMERAS  # (render sets MUJOCO_GL=egl unless set)

    add_param_flags(p)
    state_flags(p)
    p.add_argument(
        "--periods",
        type=positive("periods"),
        required=True,
        help=f"length in periods, any number > 0 (fractions of a period too; at "
        f"most {MAX_FRAMES} frames)",
    )
    p.add_argument("--out", type=nonempty("out"), required=True, help="output .mp4")
    p.add_argument(
        "--fps",
        type=int_range("fps", 1, 240),
        default=30,
        help="frames per second of video (1..240)",
    )
    p.add_argument(
        "--frames-per-period",
        type=int_range("frames-per-period", 1, 1000),
        default=30,
        help="frames per period of the drive (video speed = "
        "fps/frames-per-period periods per second)",
    )
    p.add_argument(
        "--width", type=int_range("width", 16, 3840), default=640, help="pixels, even, 16..3840"
    )
    p.add_argument(
        "--height", type=int_range("height", 16, 3840), default=480, help="pixels, even, 16..3840"
    )
    p.add_argument(
        "--camera",
        choices=CAMERAS,
        default="track",
        help="track follows the platform, top looks down on the whole path, "
        "fixed is the scene's camera",
    )
    p.add_argument("--trail", action="store_true", help="draw the path of R on the floor")
    p.add_argument(
        "--knife",
        default="ideal",
        help="ideal, or a physical knife (damper, skate, wheel: contacts drawn)",
    )
    p.add_argument("--json", action="store_true")


def _args_figures(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--only", nargs="+", type=nonempty("only"), metavar="figNN", help="only these figures"
    )
    p.add_argument("--quick", action="store_true", help="coarse grids and short runs")
    p.add_argument(
        "--scrutiny",
        action="store_true",
        help="also scrutinize every claim (robustness, where failing claims hold): three "
        "more report columns, results in OUT_DIR/scrutiny/",
    )
    executor_flags(p)
    p.add_argument("--out-dir", type=nonempty("out-dir"), required=True)
    p.add_argument("--json", action="store_true")


def _args_scrutinize(p: argparse.ArgumentParser) -> None:
    p.add_argument("--claim", type=nonempty("claim"), default=None, help="the claim (see --list)")
    p.add_argument("--list", action="store_true", help="list the claims by name")
    neighbourhood_flags(
        p,
        0.02,
        0.5,
        "relative radius of the neighbourhood (absolute 0.01 for a parameter that is 0)",
    )
    p.add_argument(
        "--starts",
        type=int_range("starts", 1, 64),
        default=4,
        help="starts at each point of a chaos claim",
    )
    p.add_argument(
        "--search",
        action="store_true",
        default=True,
        help="for a failing claim: the nearest holding point, the misprint hypotheses",
    )
    p.add_argument("--no-search", dest="search", action="store_false", help="robustness only")
    p.add_argument(
        "--at",
        type=nonempty("at"),
        default=None,
        metavar="NAME=V,...",
        help="only the verdict, at these parameter values (what a search result's command runs)",
    )
    executor_flags(p)
    p.add_argument("--out", type=nonempty("out"), default=None, help="result .json (resumable)")
    p.add_argument("--json", action="store_true")


def _args_robust(p: argparse.ArgumentParser) -> None:
    add_param_flags(p)
    state_flags(p, p0=0.5)
    neighbourhood_flags(
        p,
        0.01,
        0.1,
        "relative radius of the neighbourhood (a parameter that is 0 stays 0)",
        samples=300,
    )
    p.add_argument(
        "--level",
        type=open_unit("level"),
        default=0.01,
        help="robust when the one-sided 95 %% upper bound of the non-chaotic share is below "
        "LEVEL (0 < LEVEL < 1, default 0.01)",
        metavar="LEVEL",
    )
    executor_flags(p)
    p.add_argument("--json", action="store_true")


def _args_bench(p: argparse.ArgumentParser) -> None:
    add_param_flags(p)
    p.add_argument("--quick", action="store_true", help="short timings (for tests)")
    p.add_argument("--json", action="store_true")


@dataclass(frozen=True)
class Command:
    """One sub-command of ``sleigh-mj`` (a row of :data:`COMMANDS`).

    Parameters
    ----------
    help : str
        The one line of ``sleigh-mj --help``.
    arguments : callable
        ``arguments(parser)`` adds the command's flags to its parser.
    run : callable
        ``run(args)`` runs it on the parsed namespace.
    needs_mujoco : bool
        It runs MuJoCo: ``MUJOCO_GL`` is checked before MuJoCo is imported.
    renders : bool
        It renders (offscreen, :mod:`sleigh_mj.fullbody.render`).
    parser_options : dict
        Further keywords of its parser (``add_parser``); none by default.
    """

    help: str
    arguments: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], None]
    needs_mujoco: bool = False
    renders: bool = False
    parser_options: dict = field(default_factory=dict)


#: The command table: every sub-command of ``sleigh-mj``, in the order of its help.
COMMANDS: dict[str, Command] = {
    "presets": Command("list the named parameter sets", _args_presets, cmd_presets),
    "simulate": Command(
        "integrate one trajectory and write it to .npz",
        _args_simulate,
        cmd_simulate,
        needs_mujoco=True,
    ),
    "momentum": Command(
        "momentum growth from rest: numerics, eq 18, eq 22", _args_momentum, cmd_momentum
    ),
    "validate": Command(
        "MuJoCo full body against the reduced model",
        _args_validate,
        cmd_validate,
        needs_mujoco=True,
    ),
    "check": Command(
        "your own MJCF sleigh: its parameters, and its bodies with the exact knife or its own",
        _args_check,
        cmd_check,
        needs_mujoco=True,
    ),
    "realize": Command(
        "convergence of a physical knife edge as it stiffens",
        _args_realize,
        cmd_realize,
        needs_mujoco=True,
    ),
    "lyapunov": Command("Lyapunov spectrum of the stroboscopic map", _args_lyapunov, cmd_lyapunov),
    "monodromy": Command(
        "monodromy matrix over one period (eqs 24-25)", _args_monodromy, cmd_monodromy
    ),
    "orbit-diagram": Command(
        "q on the attractor against one parameter", _args_orbit_diagram, cmd_orbit_diagram
    ),
    "chart": Command(
        "chart over two parameters (resumable, all cores)",
        _args_chart,
        cmd_chart,
        needs_mujoco=True,
    ),
    "derive": Command("independent symbolic derivation of the equations", _args_derive, cmd_derive),
    "render": Command(
        "offscreen MP4 video of the full-body run",
        _args_render,
        cmd_render,
        needs_mujoco=True,
        renders=True,
    ),
    "figures": Command(
        "the paper's figures 2-13 and the reproduction report",
        _args_figures,
        cmd_figures,
        needs_mujoco=True,
    ),
    "scrutinize": Command(
        "a claim's robustness, and where a failing claim holds", _args_scrutinize, cmd_scrutinize
    ),
    "robust": Command(
        "how much of a point's neighbourhood is not chaotic (the share, its 95 %% bound)",
        _args_robust,
        cmd_robust,
    ),
    "bench": Command(
        "throughput benchmarks (ratios within one run)", _args_bench, cmd_bench, needs_mujoco=True
    ),
}
