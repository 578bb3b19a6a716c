"""Command line ``sleigh-mj``: a thin layer over the public API.

Every sub-command takes only the flags it uses: those that compute with the
sleigh's parameters take the seven parameter flags and ``--preset``; those that
compute numbers take ``--json`` and then print exactly one JSON object.  Bad
input (a value out of range, an empty value, an output path that cannot be
written, a run beyond the limits of :mod:`sleigh_mj.runtime.limits`) exits with status 2
and one line on stderr naming the flag, before any work; no output file is
written.  A failure during the run (escape, MuJoCo instability, a write that
fails at the end) exits with status 1 and one line; SIGINT exits with 130 and
SIGTERM with 143, temporary files removed.  Negative numbers, ``-inf`` and
``-nan`` are taken as values (``--a -inf`` is then refused by the range).

Errors (:mod:`sleigh_mj.errors`): the library names its Python arguments, never flags.
This module alone translates: an argument ``name`` is the flag ``--name`` where the
command has it, and :data:`ARG_FLAGS` holds the renames (per command where one argument
has another flag, e.g. ``spread`` -> ``--start-spread`` in ``lyapunov``); an
:class:`~sleigh_mj.errors.ArgumentError` is printed with its arguments written as those
flags (an argument the command has no flag for keeps its Python name); a ``ValueError``
whose text names flags itself (older library texts start with ``--flag``) is printed as it
is.  :data:`EXIT_STATUS` is the one table from the type of a failure to the exit status (2
bad input, 1 runtime failure, 130/143 the signals) and the form of its line.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import re
import signal
import sys
from collections.abc import Callable
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field

import numpy as np

import sleigh_mj

from ..chaos.attractors import ENSEMBLE_ORIGINS, MAX_START_SPREAD
from ..chaos.charts import CHART_KINDS
from ..errors import ArgumentError, ModelError, RenderError, SimulationError, WorkersLost
from ..params import (
    PARAM_NAMES,
    PARAM_RANGES,
    PRESET_ALIASES,
    PRESET_NOTES,
    PRESETS,
    SleighParams,
    preset,
)
from ..reduced import averaging, kernels
from ..reduced import model as reduced
from ..runtime import executor as _executor
from ..runtime import io as _io
from ..runtime.executor import MAX_WORKERS
from ..runtime.limits import MAX_FRAMES

__all__ = ["main"]


class UsageError(Exception):
    """Bad command-line input: exit status 2, one line."""


#: The flags whose names are not their Python arguments'.  A flag's destination is the
#: library's keyword, so an argument the library's :class:`ArgumentError` names is given by
#: ``--name`` (underscores written as dashes) wherever the command has that flag; this table
#: keeps the renames only: ``name`` for every command, ``(command, name)`` where one command
#: gives the argument by another flag.  An argument a command has no flag for keeps its
#: Python name in the message (tests/cli/test_errors.py checks that the library's names are
#: all flags, renames or library-only).
ARG_FLAGS: dict[str | tuple[str | None, str], str] = {
    "name": "--preset",  # params.preset(name)
    "settings": "--knife-set",
    ("lyapunov", "spread"): "--start-spread",  # chaos.lyapunov_ensemble(spread=)
    ("lyapunov", "origin"): "--start-from",  # chaos.lyapunov_ensemble(origin=)
    ("momentum", "n"): "--periods",  # reduced.final_point(n=periods)
    ("momentum", "tau"): "--periods",  # averaging.integrate_averaged(tau=[2 pi periods])
    ("realize", "knife_k"): "--sweep",  # its k or friction points: knives.NativeModel
    # figures writes every file into --out-dir (a script's chart or PNG names its out, png)
    ("figures", "out"): "--out-dir",
    ("figures", "png"): "--out-dir",
}

#: Samples a period that ``validate`` and ``realize`` compare at (``crossval.validate``'s
#: and ``knives.validate``'s default): their ``--steps-per-period`` must be a multiple.
VALIDATE_SAMPLES = 16


# A value that starts with "-" and reads as a number (-1, -1e5, -.5, -inf, -nan) is a value.
_NEGATIVE = re.compile(
    r"^-(\d+\.?\d*([eE][-+]?\d+)?|\.\d+([eE][-+]?\d+)?|inf(inity)?|nan)$", re.IGNORECASE
)


class _HelpFormatter(argparse.HelpFormatter):
    """Help that shows the default of every flag that has one (unless its text already
    says it)."""

    def _get_help_string(self, action):
        text = action.help or ""
        if (
            action.option_strings
            and not action.required
            and "default" not in text
            and action.default not in (None, False, argparse.SUPPRESS)
        ):
            text += " (default: %(default)s)"
        return text


class _Recorded:
    """Mixin of an option's action: the flag that set it is recorded in the namespace's
    ``given_flags`` (``{dest: its longest option string}``), so what was given on the line is
    known from the one parse (a default never calls the action)."""

    def __call__(self, parser, namespace, values, option_string=None):
        super().__call__(parser, namespace, values, option_string)
        if option_string is not None:
            given = getattr(namespace, "given_flags", None)
            if given is None:
                given = {}
                namespace.given_flags = given
            given[self.dest] = max(self.option_strings, key=len)


_RECORDED: dict = {}


def _record(action: argparse.Action) -> argparse.Action:
    """``action``, made to record its flag when given (its class with :class:`_Recorded`)."""
    if action.option_strings and action.dest != "help":
        cls = type(action)
        if cls not in _RECORDED:
            _RECORDED[cls] = type(f"Recorded{cls.__name__}", (_Recorded, cls), {})
        action.__class__ = _RECORDED[cls]
    return action


class _Parser(argparse.ArgumentParser):
    def __init__(self, *a, **kw):
        kw.setdefault("formatter_class", _HelpFormatter)
        super().__init__(*a, **kw)
        self._negative_number_matcher = _NEGATIVE

    def add_argument(self, *args, **kwargs):
        """argparse's, the option's action recording its flag (:class:`_Recorded`)."""
        return _record(super().add_argument(*args, **kwargs))

    def add_argument_group(self, *args, **kwargs):
        """argparse's, its options recording their flags too."""
        group = super().add_argument_group(*args, **kwargs)
        add = group.add_argument
        group.add_argument = lambda *a, **kw: _record(add(*a, **kw))
        return group

    def error(self, message):  # one line, status 2, no usage dump
        raise UsageError(f"{self.prog}: {message}")


def _text(name):
    """A string flag that must not be empty."""

    def conv(text):
        if text.strip() == "":
            raise argparse.ArgumentTypeError(f"--{name} must not be empty")
        return text

    return conv


def _number(name):
    def conv(text):
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"--{name} must be a number, got {text!r}") from None
        return v

    return conv


def _int_range(name, lo, hi=None):
    def conv(text):
        try:
            v = int(text)
        except ValueError:
            try:  # "1e6" is an integer too
                f = float(text)
                v = int(f) if math.isfinite(f) and f == int(f) else None
            except ValueError:
                v = None
        if v is None or v < lo or (hi is not None and v > hi):
            rng = f">= {lo}" if hi is None else f"in {lo}..{hi}"
            raise argparse.ArgumentTypeError(f"--{name} must be an integer {rng}, got {text!r}")
        return v

    return conv


def _finite(name):
    def conv(text):
        v = _number(name)(text)
        if not math.isfinite(v):
            raise argparse.ArgumentTypeError(f"--{name} must be a finite number, got {text!r}")
        return v

    return conv


def _positive(name, hi=None, symbol="x"):
    """A finite number > 0 (and <= ``hi`` when given)."""

    def conv(text):
        v = _number(name)(text)
        if not (math.isfinite(v) and v > 0 and (hi is None or v <= hi)):
            rng = "> 0" if hi is None else f"with 0 < {symbol} <= {hi:g}"
            raise argparse.ArgumentTypeError(
                f"--{name} must be a finite number {rng}, got {text!r}"
            )
        return v

    return conv


def _open_unit(name):
    """A number with 0 < x < 1."""

    def conv(text):
        v = _number(name)(text)
        if not (math.isfinite(v) and 0 < v < 1):
            raise argparse.ArgumentTypeError(
                f"--{name} must be a number with 0 < {name.upper()} < 1, got {text!r}"
            )
        return v

    return conv


def add_param_flags(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("parameters (override --preset)")
    g.add_argument(
        "--preset", type=_text("preset"), help="named parameter set (see `sleigh-mj presets`)"
    )
    for name in PARAM_NAMES:
        g.add_argument(f"--{name}", type=_number(name), default=None, help=PARAM_RANGES[name])


def params_from(args) -> SleighParams:
    base = preset(args.preset) if args.preset is not None else SleighParams()
    changes = {n: getattr(args, n) for n in PARAM_NAMES if getattr(args, n) is not None}
    return base.replace(**changes) if changes else base


def _periods_flag(p, *, least=1, default=None, required=False, help=None):
    """``--periods``, a whole number of periods ``>= least`` (render's, fractions allowed,
    is its own)."""
    p.add_argument(
        "--periods",
        type=_int_range("periods", least),
        default=default,
        required=required,
        help=help,
    )


def _state_flags(p, p0=0.0, q0=0.0):
    p.add_argument("--p0", type=_finite("p0"), default=p0, help="initial momentum p")
    p.add_argument("--q0", type=_finite("q0"), default=q0, help="initial angular momentum q")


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
    """Print ``obj`` as one line of strict JSON, with the MuJoCo version it ran on
    (``mujoco_version``; not for a listing keyed by name, ``provenance=False``)."""
    if provenance and isinstance(obj, dict) and "mujoco_version" not in obj:
        obj = {**obj, "mujoco_version": _io.mujoco_version()}
    print(json.dumps(_clean(obj), default=_json_default))


def _out_path(path, suffix, name="out", nbytes=0):
    """Check an output path before any work (exit 2, one line, on failure)."""
    return _io.check_writable(path, name, suffix=suffix, nbytes=nbytes)


# --- sub-commands -------------------------------------------------------------------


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
    except ValueError as e:
        note = _message(e, "momentum").split(": ", 1)[-1]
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
            emit(out)
        else:
            print(statistics.summary(out))
        return
    _check_compared_steps(args)
    prm = params_from(args)
    out = crossval.validate(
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
    for k, label in (
        ("p_rel_err", "momentum p (eq 4 vs eq 12)"),
        ("q_rel_err", "angular momentum q"),
        ("F_rel_err", "knife reaction F (multiplier vs eq 10a)"),
        ("xy_rel_err", "path of R (joints vs eq 10)"),
    ):
        print(f"  {label:<42} relative error {out[k]:.2e}")
    print(f"  {'knife edge: largest lateral speed of R':<42} {out['constraint_residual_max']:.2e}")
    print(f"  {'drive: largest |eta - eps sin tau|':<42} {out['drive_residual_max']:.2e}")
    print("  verdict: " + crossval.verdict(out))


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


def _attractor_summary(a):
    return {
        k: a[k]
        for k in (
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
    }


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
    out = {
        k: r[k]
        for k in (
            "exponents",
            "stderr",
            "stderr_within",
            "stderr_between",
            "kaplan_yorke",
            "kaplan_yorke_reason",
            "kaplan_yorke_stderr",
            "kaplan_yorke_stderr_between",
            "kaplan_yorke_stderr_within",
            "regime",
            "final_state",
            "divergence",
            "transient",
            "periods",
            "starts",
            "start_spread",
            "origin",
            "centre",
            "seed",
            "members",
            "escaped",
            "escaped_starts",
        )
    }
    out["history"] = [[int(n), float(a), float(b)] for n, a, b in r["history"]]
    out["per_start"] = r["per_start"]
    out["attractors"] = [_attractor_summary(a) for a in r["attractors"]]
    out.update(p0=args.p0, q0=args.q0, steps=kernels.steps_for(prm), params=prm.as_dict())
    if args.json:
        emit(out)
        return
    if r["members"] == 0:
        print(f"all {r['starts']} orbits escaped (unbounded growth): no exponents")
        return
    L, se = r["exponents"], r["stderr"]
    print(
        f"Lyapunov exponents of the map from {r['starts']} starts ({r['members']} on the "
        f"main attractor, {r['escaped']} escaped): {L[0]:.5f} +- {se[0]:.1e}, "
        f"{L[1]:.5f} +- {se[1]:.1e} (per period; between starts "
        f"{r['stderr_between'][0]:.1e}, {r['stderr_between'][1]:.1e}; within "
        f"{r['stderr_within'][0]:.1e}, {r['stderr_within'][1]:.1e}); Kaplan-Yorke "
        + (
            f"dimension {r['kaplan_yorke']:.4f} +- {r['kaplan_yorke_stderr']:.4f}"
            if r["kaplan_yorke"] is not None
            else f"dimension none ({r['kaplan_yorke_reason']})"
        )
        + f"; regime: {r['regime']}"
    )
    for i, a in enumerate(r["attractors"]):
        print(f"  attractor {i + 1}: {a['label']}, {a['count']} of {r['starts']} starts")


def cmd_lyapunov(args):
    from .. import chaos

    prm = params_from(args)
    if args.starts is not None:
        return cmd_lyapunov_ensemble(args, prm)
    r = chaos.lyapunov(prm, args.p0, args.q0, transient=args.transient, periods=args.periods)
    if r.escaped:
        regime = chaos.Regime("escape", 0, chaos.REGIMES["escape"])
    else:
        tail = reduced.poincare_map(
            prm, *r.final_state, chaos.CLASSIFY_TAIL - 1, on_escape="truncate"
        )
        regime = chaos.classify(
            tail,
            r.exponents,
            escaped=len(tail) < chaos.CLASSIFY_TAIL,
            verdict=chaos.REGIMES[r.regime],
        )
    # a resolved cycle is converged whatever L1's run said
    converged = r.converged or 1 <= regime.code <= chaos.MAX_PERIOD
    out = {
        "exponents": r.exponents,
        "stderr": r.stderr,
        "kaplan_yorke": r.kaplan_yorke,
        "kaplan_yorke_reason": r.kaplan_yorke_reason,
        "regime": regime.kind,
        "converged": converged,
        "verdict_reason": "converged" if converged else r.reason,
        "L1": r.L1,
        "L1_stderr": r.L1_stderr,
        "checked_periods": r.checked_periods,
        "half_step": r.half_step,
        "final_state": r.final_state,
        "divergence": r.divergence,
        "transient": args.transient,
        "periods": r.periods,
        "history": [[int(n), float(a), float(b)] for n, (a, b) in zip(r.periods_at, r.history)],
        "p0": args.p0,
        "q0": args.q0,
        "steps": kernels.steps_for(prm),
        "params": prm.as_dict(),
    }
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
            f"dimension {ky}; regime: {regime.kind}"
            + ("" if converged else f" ({r.reason})")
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
    from ..chaos import charts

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
        summary["attractors"] = [_attractor_summary(a) for a in res["attractors"]]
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


def _executor_flags(p, what="processes"):
    p.add_argument(
        "--workers",
        type=_int_range("workers", 1, MAX_WORKERS),
        default=None,
        help=f"local {what} (default: all cores)",
    )
    p.add_argument(
        "--scheduler",
        type=_text("scheduler"),
        default=None,
        metavar="ADDRESS",
        help="run the chunks on a Dask cluster: tcp://HOST:PORT, HOST:PORT, or "
        f"local:N (a LocalCluster of N worker processes, N in 1..{MAX_WORKERS}); default "
        "$SLEIGH_MJ_SCHEDULER, else a local process pool (needs the `cluster` "
        "extra)",
    )


def _neighbourhood_flags(p, radius: float, most: float, what: str, samples: int = 64) -> None:
    """``--radius`` (default ``radius``, at most ``most``), ``--samples`` (default
    ``samples``), ``--seed``: a Latin-hypercube neighbourhood (``scrutinize``, ``robust``)."""
    p.add_argument("--radius", type=_positive("radius", most, "R"), default=radius, help=what)
    p.add_argument(
        "--samples",
        type=_int_range("samples", 2, 100000),
        default=samples,
        help=f"Latin-hypercube points (default {samples})",
    )
    p.add_argument("--seed", type=_int_range("seed", 0, 2**63 - 1), default=0)


def _regime_text() -> str:
    from ..chaos.exponents import MAX_PERIOD, REGIME_NAMES

    named = [f"{c} {n}" for c, n in REGIME_NAMES.items() if not 1 < c <= MAX_PERIOD]
    i = next(i for i, t in enumerate(named) if t.startswith("1 "))
    named.insert(i + 1, f"2..{MAX_PERIOD} period-k")
    return ", ".join(named)


_REGIME_TEXT = _regime_text()


def _args_presets(p: argparse.ArgumentParser) -> None:
    p.add_argument("--preset", type=_text("preset"), help="only this one")
    p.add_argument("--json", action="store_true")


def _args_simulate(p: argparse.ArgumentParser) -> None:
    add_param_flags(p)
    _state_flags(p)
    p.add_argument(
        "--engine",
        choices=("reduced", "mujoco"),
        default="reduced",
        help="reduced: eqs 7-12; mujoco: the full body",
    )
    _periods_flag(p, required=True)
    p.add_argument(
        "--samples",
        type=_int_range("samples", 16),
        default=16,
        help="samples per period, even and dividing the steps of a period: "
        "16, 32 or 64 at the reduced model's usual 64 steps (default 16)",
    )
    p.add_argument(
        "--steps-per-period",
        type=_int_range("steps-per-period", 16),
        default=None,
        help="MuJoCo RK4 steps per period (mujoco engine; default: chosen from the run)",
    )
    p.add_argument("--out", type=_text("out"), required=True, help="output .npz")
    p.add_argument("--json", action="store_true")


def _args_momentum(p: argparse.ArgumentParser) -> None:
    add_param_flags(p)
    _periods_flag(p, default=1000, help="periods from rest")
    p.add_argument("--json", action="store_true")


def _args_validate(p: argparse.ArgumentParser) -> None:
    add_param_flags(p)
    _state_flags(p)
    _periods_flag(p, help="periods (default 100; 2000 with --statistics)")
    p.add_argument(
        "--steps-per-period",
        type=_int_range("steps-per-period", 16),
        default=None,
        help="MuJoCo steps per period (default: chosen from the run, >= 400 for the ideal "
        "knife, 1600 with --statistics; a physical knife's recommended ones, raised where a "
        "probe of the run's states is unstable)",
    )
    p.add_argument(
        "--statistics",
        action="store_true",
        help="compare attractor statistics instead of trajectories",
    )
    p.add_argument(
        "--transient",
        type=_int_range("transient", 0),
        default=200,
        help="periods discarded before statistics (with --statistics)",
    )
    _executor_flags(p, "processes for --statistics")
    p.add_argument(
        "--out",
        default=None,
        help="with --statistics: result .json (resumable: finished segments beside it)",
    )
    p.add_argument(
        "--segment-set",
        type=_int_range("segment-set", 0, 1000),
        default=0,
        help="with --statistics: which set of segment starts (sets start on disjoint "
        "stretches of the reduced attractor)",
    )
    p.add_argument(
        "--sensitivity",
        action="store_true",
        help="with --statistics: judge the knife against the reduced model's own spread "
        "under +-0.5 %% and +-1 %% changes of each parameter, on --sets segment sets, with the "
        "equivalent parameter change",
    )
    p.add_argument(
        "--sets",
        type=_int_range("sets", 1, 16),
        default=2,
        help="with --sensitivity: independent segment sets that must agree",
    )
    p.add_argument(
        "--knife", default="ideal", help="ideal (exact multiplier), damper, skate, wheel"
    )
    p.add_argument(
        "--knife-k",
        type=_number("knife-k"),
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
        type=_text("knife-set"),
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
    _periods_flag(p, help="periods of the run (default 100 at Fig 2, 5 at Fig 10g)")
    p.add_argument(
        "--drive",
        default=None,
        help="yoke (default) or prescribed (the exact drive, --knife damper only)",
    )
    p.add_argument(
        "--steps-per-period",
        type=_int_range("steps-per-period", 16),
        default=None,
        help="steps per period of every point (default: the knife's recommended "
        "steps, more where the platform turns fast)",
    )
    p.add_argument("--out", default=None, help="result .json (resumable: parts beside it)")
    _executor_flags(p, "processes, one sweep point each")
    p.add_argument("--json", action="store_true")


def _args_lyapunov(p: argparse.ArgumentParser) -> None:
    add_param_flags(p)
    _state_flags(p)
    p.add_argument(
        "--transient", type=_int_range("transient", 0), default=1000, help="periods discarded first"
    )
    _periods_flag(p, least=2, default=10000, help="periods averaged (>= 2)")
    p.add_argument(
        "--starts",
        type=_int_range("starts", 1, 100000),
        default=None,
        help="an ensemble of N orbits run together, with between-start errors",
    )
    p.add_argument(
        "--start-spread",
        type=_positive("start-spread", MAX_START_SPREAD, "R"),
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
        type=_int_range("seed", 0),
        default=0,
        help="seed of the start offsets (default 0)",
    )
    p.add_argument("--json", action="store_true")


def _args_monodromy(p: argparse.ArgumentParser) -> None:
    add_param_flags(p)
    _state_flags(p)
    p.add_argument(
        "--eq24",
        action="store_true",
        help="the homogeneous system of eq 24 (D = 0, no forcing) whatever D, s",
    )
    p.add_argument("--json", action="store_true")


def _args_orbit_diagram(p: argparse.ArgumentParser) -> None:
    add_param_flags(p)
    _state_flags(p)
    p.add_argument("--vary", type=_text("vary"), required=True, help="NAME:START:STOP:COUNT")
    p.add_argument(
        "--transient",
        type=_int_range("transient", 0),
        default=500,
        help="periods discarded at each value",
    )
    p.add_argument(
        "--keep",
        type=_int_range("keep", 2),
        default=100,
        help="periods kept at each value (>= 2: the classification compares points)",
    )
    p.add_argument(
        "--lyap-periods",
        type=_int_range("lyap-periods", 0),
        default=500,
        help="periods averaged for the exponents at each value (0: none)",
    )
    _executor_flags(p, "processes for the exponents")
    p.add_argument("--out", type=_text("out"), required=True)
    p.add_argument("--png", type=_text("png"))
    p.add_argument("--json", action="store_true")


def _args_chart(p: argparse.ArgumentParser) -> None:
    add_param_flags(p)
    _state_flags(p)
    p.add_argument(
        "--kind",
        choices=CHART_KINDS,
        required=True,
        help="lyapunov (largest exponent), regime, instability (eq 24's "
        "multipliers) or basins (the attractor of each start). Regime codes "
        "(the .npz's regime, named in its regime_names): " + _REGIME_TEXT,
    )
    p.add_argument(
        "--x",
        type=_text("x"),
        required=True,
        help="NAME:START:STOP:COUNT (horizontal axis; NAME a parameter, or p0/q0 "
        "for initial conditions)",
    )
    p.add_argument(
        "--y", type=_text("y"), required=True, help="NAME:START:STOP:COUNT (vertical axis)"
    )
    p.add_argument(
        "--transient",
        type=_int_range("transient", 0),
        default=1000,
        help="periods discarded at each point",
    )
    _periods_flag(p, least=2, default=1000, help="periods averaged at each point (>= 2)")
    _executor_flags(p)
    p.add_argument(
        "--engine",
        choices=("reduced", "mujoco"),
        default="reduced",
        help="reduced: eqs 12/24 (default); mujoco: every point from full-body "
        "MuJoCo runs (lyapunov, regime)",
    )
    p.add_argument(
        "--knife",
        type=_text("knife"),
        default="ideal",
        help="knife edge of the full-body model (--engine mujoco): ideal, damper, skate, wheel",
    )
    p.add_argument(
        "--knife-k",
        type=_number("knife-k"),
        default=None,
        help="a physical knife's damping k (damper) or friction (skate, wheel); "
        "default the recommended one",
    )
    p.add_argument(
        "--steps-per-period",
        type=_int_range("steps-per-period", 16),
        default=None,
        help="MuJoCo steps per period (--engine mujoco; default 800 with the ideal "
        "knife, 1600 with a physical one)",
    )
    p.add_argument(
        "--threads",
        type=_int_range("threads", 1, 256),
        default=1,
        help="mujoco.rollout threads inside each full-body chunk (default 1)",
    )
    p.add_argument("--out", type=_text("out"), required=True)
    p.add_argument("--png", type=_text("png"))
    p.add_argument("--json", action="store_true")


def _args_derive(p: argparse.ArgumentParser) -> None:
    p.add_argument("--check", action="store_true", help="compare each step with the paper")
    p.add_argument("--latex", action="store_true", help="print the derived equations")
    p.add_argument("--json", action="store_true")


def _args_render(p: argparse.ArgumentParser) -> None:
    from ..fullbody.render import CAMERAS  # (render sets MUJOCO_GL=egl unless set)

    add_param_flags(p)
    _state_flags(p)
    p.add_argument(
        "--periods",
        type=_positive("periods"),
        required=True,
        help=f"length in periods, any number > 0 (fractions of a period too; at "
        f"most {MAX_FRAMES} frames)",
    )
    p.add_argument("--out", type=_text("out"), required=True, help="output .mp4")
    p.add_argument(
        "--fps",
        type=_int_range("fps", 1, 240),
        default=30,
        help="frames per second of video (1..240)",
    )
    p.add_argument(
        "--frames-per-period",
        type=_int_range("frames-per-period", 1, 1000),
        default=30,
        help="frames per period of the drive (video speed = "
        "fps/frames-per-period periods per second)",
    )
    p.add_argument(
        "--width", type=_int_range("width", 16, 3840), default=640, help="pixels, even, 16..3840"
    )
    p.add_argument(
        "--height", type=_int_range("height", 16, 3840), default=480, help="pixels, even, 16..3840"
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
        "--only", nargs="+", type=_text("only"), metavar="figNN", help="only these figures"
    )
    p.add_argument("--quick", action="store_true", help="coarse grids and short runs")
    p.add_argument(
        "--scrutiny",
        action="store_true",
        help="also scrutinize every claim (robustness, where failing claims hold): three "
        "more report columns, results in OUT_DIR/scrutiny/",
    )
    _executor_flags(p)
    p.add_argument("--out-dir", type=_text("out-dir"), required=True)
    p.add_argument("--json", action="store_true")


def _args_scrutinize(p: argparse.ArgumentParser) -> None:
    p.add_argument("--claim", type=_text("claim"), default=None, help="the claim (see --list)")
    p.add_argument("--list", action="store_true", help="list the claims by name")
    _neighbourhood_flags(
        p,
        0.02,
        0.5,
        "relative radius of the neighbourhood (absolute 0.01 for a parameter that is 0)",
    )
    p.add_argument(
        "--starts",
        type=_int_range("starts", 1, 64),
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
        type=_text("at"),
        default=None,
        metavar="NAME=V,...",
        help="only the verdict, at these parameter values (what a search result's command runs)",
    )
    _executor_flags(p)
    p.add_argument("--out", type=_text("out"), default=None, help="result .json (resumable)")
    p.add_argument("--json", action="store_true")


def _args_robust(p: argparse.ArgumentParser) -> None:
    add_param_flags(p)
    _state_flags(p, p0=0.5)
    _neighbourhood_flags(
        p,
        0.01,
        0.1,
        "relative radius of the neighbourhood (a parameter that is 0 stays 0)",
        samples=300,
    )
    p.add_argument(
        "--level",
        type=_open_unit("level"),
        default=0.01,
        help="robust when the one-sided 95 %% upper bound of the non-chaotic share is below "
        "LEVEL (0 < LEVEL < 1, default 0.01)",
        metavar="LEVEL",
    )
    _executor_flags(p)
    p.add_argument("--json", action="store_true")


def _args_bench(p: argparse.ArgumentParser) -> None:
    add_param_flags(p)
    p.add_argument("--quick", action="store_true", help="short timings (for tests)")
    p.add_argument("--json", action="store_true")


@dataclass(frozen=True)
class Command:
    """One sub-command: its help, its arguments (a function that adds them to its parser),
    its runner, and whether it runs MuJoCo (whose ``MUJOCO_GL`` is then checked before
    MuJoCo is imported; ``renders``: and whether it renders)."""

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
        "how much of a point's neighbourhood is not chaotic (the share, its 95 % bound)",
        _args_robust,
        cmd_robust,
    ),
    "bench": Command(
        "throughput benchmarks (ratios within one run)", _args_bench, cmd_bench, needs_mujoco=True
    ),
}


def build_parser() -> argparse.ArgumentParser:
    """The ``sleigh-mj`` parser, one sub-parser a command of :data:`COMMANDS`."""
    top = _Parser(
        prog="sleigh-mj",
        description="Chaplygin sleigh with friction and an "
        "oscillating internal mass: MuJoCo against the paper's reduced equations.",
    )
    top.add_argument("--version", action="version", version=f"sleigh-mj {sleigh_mj.__version__}")
    sub = top.add_subparsers(dest="command", parser_class=_Parser, required=True)
    for name, c in COMMANDS.items():
        p = sub.add_parser(name, help=c.help, **c.parser_options)
        c.arguments(p)
        p.set_defaults(func=c.run)
    return top


#: Flags a sub-command uses only in one mode: (command, is the mode off?, the flags' dests,
#: what turns the mode on).  Given explicitly outside their mode they are refused.
_MODE_FLAGS = (
    (
        "lyapunov",
        lambda a: a.starts is None,
        ("start_spread", "start_from", "seed"),
        "--starts N (an ensemble of orbits)",
    ),
    (
        "validate",
        lambda a: not a.statistics,
        ("transient", "workers", "scheduler", "out", "segment_set", "sensitivity"),
        "--statistics",
    ),
    ("validate", lambda a: not a.sensitivity, ("sets",), "--sensitivity"),
    (
        "validate",
        lambda a: a.sensitivity,
        ("segment_set",),
        "--statistics alone (--sensitivity runs sets 0, 1, ...)",
    ),
    (
        "scrutinize",
        lambda a: a.list,
        ("radius", "samples", "seed", "starts", "search", "at", "workers", "scheduler", "out"),
        "--claim NAME (--list only lists the claims)",
    ),
    (
        "scrutinize",
        lambda a: a.at is not None,
        ("radius", "samples", "seed", "starts", "search"),
        "the robustness run (with --at only the verdict at the point runs)",
    ),
    ("chart", lambda a: a.engine == "reduced", ("steps_per_period", "threads"), "--engine mujoco"),
    ("simulate", lambda a: a.engine == "reduced", ("steps_per_period",), "--engine mujoco"),
)


def _refuse_unused(args) -> None:
    """Refuse, before any work, flags that the chosen mode of the sub-command ignores."""
    rules = [r for r in _MODE_FLAGS if r[0] == args.command and r[1](args)]
    if not rules:
        return
    given = getattr(args, "given_flags", {})
    for cmd, _, dests, needs in rules:
        bad = [given[d] for d in dests if d in given]
        if bad:
            one = len(bad) == 1
            raise UsageError(
                f"sleigh-mj {cmd}: {', '.join(bad)} {'is' if one else 'are'} "
                f"used only with {needs}; drop {'it' if one else 'them'}"
            )


def _on_sigterm(signum, frame):
    _io.SIGNALLED.append(signum)
    raise _io.Terminated()


def _on_sigint(signum, frame):
    _io.SIGNALLED.append(signum)
    raise KeyboardInterrupt


def main(argv=None, *, console: bool = False) -> int:
    """Run ``sleigh-mj`` with the arguments ``argv`` (default: the process's).

    Parameters
    ----------
    argv : list of str, optional
        The arguments after the program's name.
    console : bool, keyword-only
        Run as the console script (a signal after the command's end is recorded, not raised).

    Returns
    -------
    int
        The exit status (:data:`EXIT_STATUS`).
    """
    parser = build_parser()
    argv = sys.argv[1:] if argv is None else list(argv)
    # SIGTERM like SIGINT: the exception unwinds every writer, which removes its
    # temporary file (only in the main thread: signal handlers cannot be set elsewhere);
    # both are recorded, so that one whose exception Python swallowed (raised in a
    # finaliser) still ends the run at its next chunk, or at its end, with its status
    old = {}
    _io.SIGNALLED.clear()
    for sig, handler in ((signal.SIGTERM, _on_sigterm), (signal.SIGINT, _on_sigint)):
        try:
            old[sig] = signal.signal(sig, handler)
        except ValueError:
            pass
    try:
        return _main(parser, argv)
    finally:
        for sig, h in old.items():  # (the program's exit: signals are only recorded)
            signal.signal(sig, _io.record_signal if console else h)
        _io.SIGNALLED.clear()  # (a library call after this run starts with none)


def _main(parser, argv) -> int:
    name = f"sleigh-mj {argv[0]}" if argv and not argv[0].startswith("-") else "sleigh-mj"
    command = argv[0] if argv and not argv[0].startswith("-") else None
    try:
        args = parser.parse_args(argv)
        _executor.QUIET_DASK_LOGS = True  # (one line: Dask's own logs are not the user's)
        _RUN["resumable"] = getattr(args, "out", None) is not None and (
            command in _RESUMABLE and (command != "validate" or args.statistics)
        )
        args.command_line = _io.command_line(["sleigh-mj"] + argv)
        _refuse_unused(args)
        c = COMMANDS[args.command]
        if c.needs_mujoco:  # MuJoCo refuses a bad MUJOCO_GL at import; render sets egl where unset
            from ..fullbody import render as _render

            _render.check_backend(rendering=c.renders)
        if getattr(args, "func", None) is cmd_validate and args.periods is None:
            args.periods = 2000 if args.statistics else 100
        args.func(args)
        _io.raise_if_signalled()  # a signal whose interrupt was lost: not a success
    except SystemExit as e:  # --version, --help: printed, status 0
        return e.code if isinstance(e.code, int) else 0
    except BaseException as e:
        row = _exit_row(e)
        if row is None:
            raise  # a bug, not a failure the command line knows: the traceback
        status, line = row[1], row[2](e, name, command)
        if line is None:  # BrokenPipeError, e.g. `sleigh-mj presets | head`
            try:
                sys.stdout = open(os.devnull, "w")  # no second error when Python flushes
            except OSError:  # pragma: no cover
                pass
            sys.stderr.close()
        else:
            print(line, file=sys.stderr)
        return status
    return 0


def _flag_table() -> dict:
    """``{command: set of its option strings}`` (built once)."""
    if not _OPTIONS:
        sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
        for cmd, p in sub.choices.items():
            _OPTIONS[cmd] = {o for a in p._actions for o in a.option_strings}
    return _OPTIONS


_OPTIONS: dict = {}


def _knife_set_names() -> set:
    """The settings ``--knife-set`` names (every physical knife's, less the steps)."""
    from ..fullbody import knives

    return {n for st in knives.DEFAULTS.values() for n in st} - {"steps_per_period"}


def flag_of(command: str | None, arg: str) -> str | None:
    """The flag that gives the Python argument ``arg`` in ``command``: its rename
    (:data:`ARG_FLAGS`), ``--knife-set NAME`` for a knife's setting, else ``--arg``
    (underscores as dashes); None where the command has no such flag."""
    flag = ARG_FLAGS.get((command, arg)) or ARG_FLAGS.get(arg)
    if flag is None and arg in _knife_set_names():  # a setting by name: --knife-set solref
        flag = ARG_FLAGS["settings"]
        return f"{flag} {arg}" if flag in _flag_table().get(command, ()) else None
    if flag is None:
        flag = "--" + arg.replace("_", "-")
    return flag if flag in _flag_table().get(command, ()) else None


def _message(e: BaseException, command: str | None) -> str:
    """An error's text as the command line says it: an :class:`ArgumentError`'s arguments
    written as ``command``'s flags; a library text that quotes one (a ``ValueError`` raised
    while handling it, whose text contains it) with the quoted part so written; any other
    text as it is."""
    if isinstance(e, ArgumentError):
        return e.text(lambda arg: flag_of(command, arg))
    text = str(e)
    inner = e.__cause__ or e.__context__
    if isinstance(e, ValueError) and isinstance(inner, ArgumentError) and str(inner) in text:
        return text.replace(str(inner), _message(inner, command))
    return text


def _said(e, name, command):
    return f"{name}: {_one_line_text(_message(e, command), e)}"


def _failed(e, name, command):
    return f"{name}: error: {_one_line_text(_message(e, command), e)}"


def _cannot_write(e, name, command):  # a write that fails at the end: no partial file left
    what = f" {e.filename}" if e.filename else ""
    return f"{name}: error: cannot write{what}: {e.strerror or _one_line(e)}"


#: The one table from the type of a failure to the exit status and its line on stderr
#: (``(type, status, line(error, "sleigh-mj CMD", CMD))``; the first row whose type
#: matches wins; a type written ``"module:Name"`` matches once that module is loaded, so
#: that commands which never run MuJoCo never import it).  Bad input exits 2, a failure
#: during the run 1; an exception of no row is a bug and keeps its traceback.
EXIT_STATUS = (
    (UsageError, 2, lambda e, name, cmd: str(e)),  # argparse and this module's own checks
    (ArgumentError, 2, _said),  # a library argument out of range (SchedulerError too), by flag
    (ValueError, 2, _said),  # older library texts naming the flag
    (SimulationError, 1, _failed),  # an escaping orbit, MuJoCo instability, ConstraintLost
    (RenderError, 1, _failed),
    (WorkersLost, 1, lambda e, name, cmd: f"{name}: error: {e}{_kept(cmd)}"),
    (ModelError, 1, _failed),  # a model the code cannot run as configured
    (
        _io.Terminated,
        143,
        lambda e, name, cmd: f"{name}: terminated (SIGTERM); temporary files removed{_kept(cmd)}",
    ),
    (
        BrokenProcessPool,
        1,
        lambda e, name, cmd: (
            f"{name}: error: a worker process died; "
            "finished chunks are kept, rerun the same command to resume"
        ),
    ),
    (
        KeyboardInterrupt,
        130,
        lambda e, name, cmd: f"{name}: interrupted{_kept(cmd).replace(',', ';', 1)}",
    ),
    (
        MemoryError,
        1,
        lambda e, name, cmd: f"{name}: error: out of memory; lower --periods or the grid's counts",
    ),
    (BrokenPipeError, 0, lambda e, name, cmd: None),  # stdout closed early: not a failure
    (OSError, 1, _cannot_write),  # errors.WriteError and the OSError of a failed write
)


#: The commands whose ``--out`` keeps finished work for a rerun to resume (``validate``
#: with ``--statistics``).
_RESUMABLE = ("chart", "orbit-diagram", "realize", "validate", "scrutinize")
_RUN = {"resumable": False}


def _kept(cmd) -> str:
    """What an interrupted run leaves: resumable work, the figures written, or nothing."""
    if _RUN["resumable"]:
        return ", finished work is kept, rerun to resume"
    if cmd == "figures":
        return ", the figures finished so far are kept (a rerun makes them again)"
    return ", no result written (this run keeps no partial work)"


def _exit_row(e: BaseException):
    """The row of :data:`EXIT_STATUS` for ``e``, or None."""
    for row in EXIT_STATUS:
        kind = row[0]
        if isinstance(kind, str):
            module, _, attr = kind.partition(":")
            kind = getattr(sys.modules.get(module), attr, None)
            if kind is None:
                continue
        if isinstance(e, kind):
            return row
    return None


def _one_line(e) -> str:
    """An exception's message on one line (the first, for multi-line library texts)."""
    return _one_line_text(str(e), e)


def _one_line_text(text: str, e) -> str:
    lines = text.strip().splitlines()
    return " ".join(lines[0].split()) if lines else type(e).__name__


def console() -> None:  # pragma: no cover  (the console script, and python -m)
    """The ``sleigh-mj`` program: :func:`main`, then exit with its status.  Once the
    command has ended, a late signal (one still pending from the end of the run) is
    recorded, not raised: the command's status and line are already given, and an
    interrupt in the interpreter's exit would print a traceback and change the status."""
    code = main(console=True)
    sys.exit(code)


if __name__ == "__main__":  # pragma: no cover
    console()
