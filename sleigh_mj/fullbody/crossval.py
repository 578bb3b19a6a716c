"""Cross-validation: the MuJoCo full body against the paper's reduced model.

Runs both engines from the same state (``(p0, q0)`` at ``tau0``, mapped to
platform velocities by eq 8) and compares, on the same grid, the momenta
``p, q`` (MuJoCo's own momenta against eqs 7-8/12), the reaction force ``F``
(the constraint multiplier against eq 10a) and the path ``x, y`` of R
(joints against the quadratures of eq 10); it also reports how well the two
constraints held (largest lateral speed of R, largest ``|eta - eps*sin(tau)|``).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ArgumentError
from ..params import SleighParams
from ..reduced import model as reduced
from . import knives
from .ideal import SleighModel, SleighSim, check_params
from .simulation import HW_MAX, RK4_H_RHO_MAX, auto_steps, check_fullbody_run, sample

__all__ = [
    "simulate_fullbody",
    "validate",
    "auto_steps",
    "check_fullbody_run",
    "default_steps",
    "HW_MAX",
    "RK4_H_RHO_MAX",
]


def simulate_fullbody(
    params: SleighParams,
    *,
    p0: float = 0.0,
    q0: float = 0.0,
    periods: int = 1,
    tau0: float = 0.0,
    samples: int = 16,
    steps_per_period: int | None = None,
    quiet: bool = True,
    model: SleighModel | None = None,
) -> dict:
    """Run the MuJoCo full body with the ideal knife and sample it like
    :func:`reduced.trajectory` (:func:`.simulation.sample`).

    Parameters
    ----------
    params : SleighParams
    p0, q0, tau0 : float, keyword-only
        Initial momenta and phase.
    periods : int
        Length in periods of the drive.
    samples : int
        Samples per period; must divide ``steps_per_period``.
    steps_per_period : int, optional
        RK4 steps per period; by default :func:`auto_steps`.
    quiet : bool
        No progress bar.
    model : SleighModel, optional
        A compiled model to reuse (its parameters must be ``params``).

    Returns
    -------
    dict of ndarray
        ``tau, p, q, x, y, phi, F, drive_force, poincare_p, poincare_q`` and the
        residuals ``lateral_speed, eta_error``, each of shape
        ``(periods*samples + 1,)`` (``poincare_*``: ``(periods + 1,)``), and
        ``steps_per_period`` (0-d).
    """
    periods, samples = check_fullbody_run(periods, samples, steps_per_period)
    check_params(params)
    if model is not None:
        steps_per_period = model.steps_per_period
    elif steps_per_period is None:
        steps_per_period = auto_steps(
            params, p0, q0, periods, tau0=tau0, multiple=math.lcm(80, int(samples))
        )
    if samples < 2 or samples % 2 or steps_per_period % samples:
        raise ArgumentError(
            ("samples", "steps_per_period"),
            f"{{arg0}} must be even and divide "
            f"the {steps_per_period} MuJoCo steps of a period "
            f"({reduced.sample_counts(steps_per_period)}), got {samples}",
        )
    check_fullbody_run(periods, samples, steps_per_period)
    sim = SleighSim(
        model or SleighModel(params, steps_per_period=steps_per_period), p0=p0, q0=q0, tau0=tau0
    )
    full = sample(sim, periods=periods, samples=samples, quiet=quiet, desc="mujoco")
    cols = {
        k: full[k]
        for k in (
            "tau",
            "p",
            "q",
            "x",
            "y",
            "phi",
            "F",
            "drive_force",
            "eta_error",
            "poincare_p",
            "poincare_q",
        )
    }
    cols["lateral_speed"] = full["slip_end_axis"]  # the ideal knife holds it on the end axis
    cols["steps_per_period"] = np.array(sim.steps_per_period)
    return cols


#: Steps per period of a run when none are given (:func:`knives.default_steps`).
default_steps = knives.default_steps


def validate(
    params: SleighParams,
    *,
    p0: float = 0.0,
    q0: float = 0.0,
    periods: int = 100,
    samples: int = 16,
    steps_per_period: int | None = None,
    quiet: bool = True,
    knife: str = "ideal",
    knife_k: float | None = None,
    drive: str | None = None,
    **settings,
) -> dict:
    """Run the full body and the reduced model from the same state and compare them: the
    realization's run (:func:`knives.make_sim`, ``knife`` and ``drive``) through
    :func:`knives.validate`, whose keys it returns."""
    return knives.validate(
        params,
        knife,
        p0=p0,
        q0=q0,
        periods=periods,
        samples=samples,
        steps_per_period=steps_per_period,
        quiet=quiet,
        knife_k=knife_k,
        drive=drive,
        **settings,
    )
