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
from .knives import Comparison
from .simulation import HW_MAX, RK4_H_RHO_MAX, auto_steps, check_fullbody_run, sample

__all__ = [
    "Comparison",
    "verdict",
    "AGREE_REL_ERR",
    "AGREE_RESIDUAL",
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
) -> Comparison:
    """Run the full body and the reduced model from the same state and compare them: the
    realization's run (:func:`knives.make_sim`, ``knife`` and ``drive``) through
    :func:`knives.validate`.

    Parameters
    ----------
    params : SleighParams
    p0, q0 : float, keyword-only
    periods, samples : int, keyword-only
    steps_per_period : int, optional, keyword-only
    quiet : bool, keyword-only
    knife : str, keyword-only
    knife_k : float, optional, keyword-only
    drive : str, optional, keyword-only
    **settings
        As :func:`knives.validate`.

    Returns
    -------
    Comparison
        :func:`knives.validate`'s; :func:`verdict` reads the ideal knife's.
    """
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


#: The ideal knife's run agrees with the reduced model when p, q, F and the path of R are
#: within this relative error ...
AGREE_REL_ERR = 1e-6
#: ... and the knife's and the drive's residuals within this (the compiled callback's).
AGREE_RESIDUAL = 1e-9


def _e(x: float) -> str:
    return f"{x:.0e}".replace("e-0", "e-")  # 1e-6, as the docs write it


def verdict(out: Comparison) -> str:
    """The verdict line of an ideal knife's :func:`validate`: ``agree`` within
    :data:`AGREE_REL_ERR` and :data:`AGREE_RESIDUAL`; else where the runs parted and whether
    chaos parts them (then the attractors' statistics are the comparison to make:
    ``validate --statistics``), or ``DIFFER``.

    Parameters
    ----------
    out : Comparison
        :func:`validate`'s result (its ``*_rel_err``, ``constraint_residual_max``,
        ``drive_residual_max``, ``separation_period``, ``agreement_before_separation`` and
        ``lyapunov_reduced``).

    Returns
    -------
    str
    """
    errs = max(out.p_rel_err, out.q_rel_err, out.F_rel_err, out.xy_rel_err)
    res = max(out.constraint_residual_max, out.drive_residual_max)
    if errs <= AGREE_REL_ERR and res <= AGREE_RESIDUAL:
        return f"agree (errors <= {_e(AGREE_REL_ERR)}, residuals <= {_e(AGREE_RESIDUAL)})"
    at, L1 = out.separation_period, out.lyapunov_reduced
    if at is None or L1 is None or L1 <= 0.0 or out.drive_residual_max > AGREE_RESIDUAL:
        return f"DIFFER beyond {_e(AGREE_REL_ERR)} / {_e(AGREE_RESIDUAL)}; see the numbers above"
    return (
        f"the runs part by chaos, not by the derivation: they agree to "
        f"{out.agreement_before_separation:.1e} over the first {at / 2:.3g} periods, "
        f"p or q first differs by more than {_e(AGREE_REL_ERR)} at period {at:g}, and the "
        f"reduced model's largest exponent is "
        f"{L1:.3g} a period (a Lyapunov time of {1 / L1:.3g} periods: rounding errors grow "
        f"past {_e(AGREE_REL_ERR)} within tens of periods); compare the attractors instead: "
        "validate --statistics"
    )
