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
import time

import numpy as np

from . import _io, kernels, limits, reduced
from .fullbody import SleighModel, SleighSim, check_params
from .params import SleighParams

__all__ = ["simulate_fullbody", "validate", "auto_steps", "check_fullbody_run"]

#: Largest ``h*|w|`` (timestep times angular speed) allowed by :func:`auto_steps`.
HW_MAX = 0.005

#: Largest ``h*rho`` (timestep times the friction's decay rate) allowed by :func:`auto_steps`.
H_RHO_MAX = 0.05

def auto_steps(params: SleighParams, p0: float, q0: float, periods: int, *,
               tau0: float = 0.0, minimum: int = 400, multiple: int = 80,
               trajectory: reduced.Trajectory | None = None) -> int:
    """RK4 steps per period for the full body, from the platform's angular speed.

    MuJoCo integrates world-frame velocities, which turn with the platform, so
    RK4's error scales with ``(h*w)**4`` (measured: 400 steps give 1e-5 over 5
    periods at Fig 10g, where ``|w|`` reaches 6.7, against 2e-9 at Fig 2, where it
    stays below 0.07).  The reduced model is run first (it is cheap) to find
    ``max |w|``, and the step is chosen so that ``h*max|w| <= HW_MAX``.  The
    drive's own RK4 error grows like ``eps*h**4`` (measured 1.3e-9 at ``eps = 1``
    and 400 steps), so the step is also kept below the one that gives 5e-10.  Strong
    friction makes the equations stiff: ``h*rho <= H_RHO_MAX`` too, ``rho`` the
    friction's decay rate (:func:`sleigh_mj.kernels.damping_rate`; every preset has ``rho <= 1.71``,
    which needs fewer than 400 steps; at ``nu1 = nu3 = 30``, 24000).

    ``trajectory``, if given, is that reduced run (16 samples per period) and is
    not computed again.

    Returns
    -------
    int
        A multiple of ``multiple``, at least ``minimum``.

    Raises
    ------
    ValueError
        If that is more than :data:`limits.MAX_MUJOCO_STEPS_PER_PERIOD` (checked for the
        friction before the reduced run, and again after it).
    """
    rho = float(kernels.damping_rate(params))
    _check_steps(max(2 * math.pi * rho / H_RHO_MAX, 400 * (params.eps * 2.63) ** 0.25),
                 f"friction decay rate {rho:.3g}; lower --nu1 or --nu3")
    pts = trajectory or reduced.trajectory(params, p0, q0, periods, tau0=tau0, samples=16)
    _, w = reduced.velocities(pts.tau, pts.p, pts.q, params)
    wmax = float(np.abs(w).max())
    need = max(2 * math.pi * wmax / HW_MAX,
               400 * (params.eps * 2.63) ** 0.25, 2 * math.pi * rho / H_RHO_MAX, minimum)
    _check_steps(need, f"angular speed up to {wmax:.3g}; lower --eps or start slower")
    return int(multiple * math.ceil(need / multiple))


def _check_steps(need, why):
    if not need <= limits.MAX_MUJOCO_STEPS_PER_PERIOD:
        raise ValueError(f"--steps-per-period: the MuJoCo run would need {need:.3g} RK4 steps a "
                         f"period ({why}), more than the limit "
                         f"{limits.MAX_MUJOCO_STEPS_PER_PERIOD}")


def check_fullbody_run(periods, samples, steps_per_period=None):
    """Refuse a full-body run beyond the limits, before any work (O(1)).

    Raises
    ------
    ValueError
        For ``periods < 1``, ``samples`` not even and ``>= 2``, ``steps_per_period`` out of
        ``8..MAX_MUJOCO_STEPS_PER_PERIOD``, more than :data:`limits.MAX_MUJOCO_STEPS` steps or
        more memory than :data:`limits.MAX_BYTES`.
    """
    periods = kernels.check_count(periods, 1, "periods")
    samples = kernels.check_count(samples, 2, "samples")
    if samples % 2:
        raise ValueError(f"--samples must be even, got {samples}")
    if steps_per_period is not None:
        spp = kernels.check_count(steps_per_period, 8, "steps-per-period")
        if spp > limits.MAX_MUJOCO_STEPS_PER_PERIOD:
            raise ValueError(f"--steps-per-period must be <= "
                             f"{limits.MAX_MUJOCO_STEPS_PER_PERIOD}, got {spp}")
        limits.check_work(float(periods) * spp, flags="--periods/--steps-per-period",
                          what="MuJoCo steps", limit=limits.MAX_MUJOCO_STEPS,
                          detail=f"{spp} a period")
    else:  # at least the default 400 a period
        limits.check_work(float(periods) * 400, flags="--periods", what="MuJoCo steps",
                          limit=limits.MAX_MUJOCO_STEPS, detail="at least 400 a period")
    # eleven sampled columns, and the reduced run beside them
    limits.check_memory(8.0 * 25 * (float(periods) * samples + 1), flags="--periods")
    return periods, samples


def simulate_fullbody(params: SleighParams, *, p0: float = 0.0, q0: float = 0.0,
                      periods: int = 1, tau0: float = 0.0, samples: int = 16,
                      steps_per_period: int | None = None, quiet: bool = True,
                      model: SleighModel | None = None) -> dict:
    """Run the MuJoCo full body and sample it like :func:`reduced.trajectory`.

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
        steps_per_period = auto_steps(params, p0, q0, periods, tau0=tau0,
                                      multiple=math.lcm(80, int(samples)))
    if samples < 2 or samples % 2 or steps_per_period % samples:
        raise ValueError(f"--samples must be even and divide the {steps_per_period} MuJoCo steps "
                         f"of a period ({reduced.sample_counts(steps_per_period)}), got {samples}")
    check_fullbody_run(periods, samples, steps_per_period)
    sm = model or SleighModel(params, steps_per_period=steps_per_period)
    sim = SleighSim(sm, p0=p0, q0=q0, tau0=tau0)
    n = periods * samples + 1
    cols = {k: np.empty(n) for k in ("p", "q", "x", "y", "phi", "F", "drive_force",
                                     "lateral_speed", "eta_error")}
    per = sm.steps_per_period // samples

    def record(i):
        cols["p"][i], cols["q"][i] = sim.momenta()
        cols["x"][i], cols["y"][i], cols["phi"][i] = sim.position()
        cols["F"][i] = sim.knife_force()
        cols["drive_force"][i] = sim.drive_force()
        cols["lateral_speed"][i] = sim.platform_velocity()[1]
        cols["eta_error"][i] = sim.eta() - params.eps * math.sin(sim.tau)

    record(0)
    with _io.progress(n - 1, desc="mujoco", quiet=quiet) as bar:
        for i in range(1, n):
            sim.step(per)
            record(i)
            bar.update()
    cols["tau"] = tau0 + 2 * np.pi * np.arange(n) / samples
    cols["poincare_p"] = cols["p"][::samples].copy()
    cols["poincare_q"] = cols["q"][::samples].copy()
    cols["steps_per_period"] = np.array(sm.steps_per_period)
    return cols


def _rel(a, b):
    scale = np.abs(b).max()
    return float(np.abs(a - b).max() / scale) if scale > 0 else float(np.abs(a - b).max())


def validate(params: SleighParams, *, p0: float = 0.0, q0: float = 0.0, periods: int = 100,
             samples: int = 16, steps_per_period: int | None = None,
             quiet: bool = True, knife: str = "ideal", knife_k: float | None = None,
             drive: str | None = None) -> dict:
    """Run both engines from the same state and compare them.

    ``knife`` picks the realization of the knife edge (:data:`knives.KNIVES`:
    ``ideal``, the exact multiplier, or the physical ``damper``, ``skate``,
    ``wheel`` of :mod:`.knives`, with ``knife_k`` their damping or friction), and
    ``drive`` that of the drive (``prescribed`` for ``ideal``; ``yoke``, the default,
    or for ``damper`` also ``prescribed``); a physical knife's run is
    :func:`knives.validate`.

    Returns
    -------
    dict
        ``p_rel_err, q_rel_err, F_rel_err, xy_rel_err`` (largest absolute
        difference over the run divided by the largest magnitude of that
        quantity in the reduced run), ``constraint_residual_max`` (largest
        lateral speed of R), ``drive_residual_max`` (largest
        ``|eta - eps*sin(tau)|``), ``periods``, ``p0``, ``q0``,
        ``steps_per_period`` (MuJoCo's RK4 steps per period; by default
        :func:`auto_steps`) and ``params``; also ``knife``, ``drive``,
        ``slip_speed_max``, ``slip_speed_rms`` (lateral speed of R),
        ``normal_force_min`` and ``friction_saturated_fraction`` (contacts only,
        else None) and ``mujoco_steps_per_s``.
    """
    periods, samples = check_fullbody_run(periods, samples, steps_per_period)
    check_params(params)
    from . import knives

    drive = knives.check_knife(knife, drive, knife_k)
    if knife != "ideal":
        kw = {} if steps_per_period is None else {"steps_per_period": steps_per_period}
        return knives.validate(params, knife, p0=p0, q0=q0, periods=periods, samples=samples,
                               quiet=quiet, knife_k=knife_k, drive=drive, **kw)
    red = reduced.trajectory(params, p0, q0, periods, samples=samples)
    if steps_per_period is None:  # reuse the reduced run for the step choice
        steps_per_period = auto_steps(params, p0, q0, periods, multiple=math.lcm(80, samples),
                                      trajectory=red if samples == 16 else None)
    t0 = time.perf_counter()
    full = simulate_fullbody(params, p0=p0, q0=q0, periods=periods, samples=samples,
                             steps_per_period=steps_per_period, quiet=quiet)
    spent = time.perf_counter() - t0
    slip = np.abs(full["lateral_speed"])
    xy_full = np.concatenate([full["x"], full["y"]])
    xy_red = np.concatenate([red.x, red.y])
    return {
        "p_rel_err": _rel(full["p"], red.p),
        "q_rel_err": _rel(full["q"], red.q),
        "F_rel_err": _rel(full["F"], red.F),
        "xy_rel_err": _rel(xy_full, xy_red),
        "constraint_residual_max": float(np.abs(full["lateral_speed"]).max()),
        "drive_residual_max": float(np.abs(full["eta_error"]).max()),
        "periods": int(periods),
        "p0": float(p0),
        "q0": float(q0),
        "steps_per_period": int(full["steps_per_period"]),
        "params": params.as_dict(),
        "knife": "ideal", "drive": "prescribed",
        "slip_speed_max": float(slip.max()), "slip_speed_rms": float(np.sqrt((slip**2).mean())),
        "normal_force_min": None, "friction_saturated_fraction": None,
        # whole loop (stepping, forward evaluations, sampling): a lower bound of the step rate
        "mujoco_steps_per_s": periods * int(full["steps_per_period"]) / spent,
    }
