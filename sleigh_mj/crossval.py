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

from . import kernels, limits, reduced
from .fullbody import SleighModel, SleighSim, check_params
from .knives import FOLLOW_TOL, SATURATION
from .params import SleighParams
from .simulation import make_sim, sample

__all__ = ["simulate_fullbody", "validate", "auto_steps", "check_fullbody_run", "default_steps",
           "compare"]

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
        steps_per_period = auto_steps(params, p0, q0, periods, tau0=tau0,
                                      multiple=math.lcm(80, int(samples)))
    if samples < 2 or samples % 2 or steps_per_period % samples:
        raise ValueError(f"--samples must be even and divide the {steps_per_period} MuJoCo steps "
                         f"of a period ({reduced.sample_counts(steps_per_period)}), got {samples}")
    check_fullbody_run(periods, samples, steps_per_period)
    sim = SleighSim(model or SleighModel(params, steps_per_period=steps_per_period), p0=p0,
                    q0=q0, tau0=tau0)
    full = sample(sim, periods=periods, samples=samples, quiet=quiet, desc="mujoco")
    cols = {k: full[k] for k in ("tau", "p", "q", "x", "y", "phi", "F", "drive_force",
                                 "eta_error", "poincare_p", "poincare_q")}
    cols["lateral_speed"] = full["slip"]
    cols["steps_per_period"] = np.array(sim.steps_per_period)
    return cols


def _rel(a, b):
    scale = np.abs(b).max()
    return float(np.abs(a - b).max() / scale) if scale > 0 else float(np.abs(a - b).max())


def compare(full: dict, red, *, contact: bool, force_from_start: bool = False) -> dict:
    """The comparison keys of one full-body run (:func:`.simulation.sample`) against the
    reduced trajectory ``red``.

    ``contact``: the knife is a contact (normal force and friction cone are reported);
    ``force_from_start``: the reaction force is compared from the first sample (an exact
    multiplier) rather than the second (a physical knife's force builds up in the first
    step).
    """
    slip = np.abs(full["slip"])
    late = slice(1, None)  # contact statistics after the first step (the contact loads then)
    tail = max(1, (len(full["poincare_p"]) - 1) // 10)
    out = {
        "p_rel_err": _rel(full["p"], red.p),
        "q_rel_err": _rel(full["q"], red.q),
        # from the second sample on: a physical knife's force builds up from 0 in the first step
        "F_rel_err": _rel(full["F"], red.F) if force_from_start else
        _rel(full["F"][1:], red.F[1:]),
        "xy_rel_err": _rel(np.concatenate([full["x"], full["y"]]), np.concatenate([red.x, red.y])),
        "p_end": float(full["p"][-1]), "p_end_reduced": float(red.p[-1]),
        # the strobed p averaged over the last tenth of the run (the steady level at Fig 2)
        "p_steady": float(full["poincare_p"][-tail:].mean()),
        "p_steady_reduced": float(red.poincare_p[-tail:].mean()),
        "slip_speed_max": float(slip.max()),
        "slip_speed_rms": float(np.sqrt((slip ** 2).mean())),
        "constraint_residual_max": float(slip.max()),
        "drive_residual_max": float(np.abs(full["eta_error"]).max()),
        "crank_lag_max": float(np.abs(full["crank_error"]).max()),
        "normal_force_min": float(np.where(full["ncon"] > 0, full["N"], 0.0)[late].min()) if contact else None,
        "friction_saturated_fraction": float((full["use"][late] >= SATURATION).mean()) if contact else None,
        "friction_use_max": float(np.nanmax(full["use"][late])) if contact else None,
        "steps_per_period": int(full["steps_per_period"]),
        "mujoco_steps_per_s": float(full["mujoco_steps_per_s"]),
    }
    lifted = contact and bool((full["ncon"][late] == 0).any() or out["normal_force_min"] <= 0)
    sliding = contact and out["friction_saturated_fraction"] > 0
    out["lifted_off"] = lifted
    out["sliding"] = sliding
    bad = []
    if sliding:
        bad.append(f"slides (lateral friction saturated in "
                   f"{out['friction_saturated_fraction']:.1%} of samples)")
    if lifted:
        bad.append(f"lifts off (no contact in {(full['ncon'][late] == 0).mean():.1%} of "
                   f"samples, normal force down to {out['normal_force_min']:.3g})")
    if not out["p_rel_err"] <= FOLLOW_TOL:  # nan included
        bad.insert(0, f"does not follow the reduced model (p error {out['p_rel_err']:.3g} > "
                      f"{FOLLOW_TOL:g})")
    out["knife_verdict"] = " and ".join(bad) if bad else "holds"
    return out


def default_steps(params: SleighParams, *, knife: str, p0: float, q0: float, periods: int,
                  samples: int = 16, trajectory=None, multiple: int | None = None) -> int:
    """Steps per period of a run when none are given: :func:`auto_steps` for the ideal
    knife (from the run itself, a multiple of ``multiple``, by default of
    ``lcm(80, samples)``), a physical knife's recommended ones (:data:`knives.DEFAULTS`)."""
    if knife == "ideal":
        return auto_steps(params, p0, q0, periods, multiple=multiple or math.lcm(80, samples),
                          trajectory=trajectory if samples == 16 else None)
    from .knives import DEFAULTS

    return int(DEFAULTS[knife]["steps_per_period"])


def validate(params: SleighParams, *, p0: float = 0.0, q0: float = 0.0, periods: int = 100,
             samples: int = 16, steps_per_period: int | None = None,
             quiet: bool = True, knife: str = "ideal", knife_k: float | None = None,
             drive: str | None = None, **settings) -> dict:
    """Run the full body and the reduced model from the same state and compare them.

    ``knife`` and ``drive`` pick the realization (:func:`.simulation.make_sim`: the
    ``ideal`` knife, the exact multiplier, or the physical ``damper``, ``skate``,
    ``wheel`` of :mod:`.knives`, with ``knife_k`` their damping or friction and
    ``settings`` their other settings; the drive ``prescribed`` for ``ideal``; ``yoke``,
    the default, or for ``damper`` also ``prescribed``).

    Returns
    -------
    dict
        ``p_rel_err, q_rel_err, F_rel_err, xy_rel_err`` (largest absolute
        difference over the run divided by the largest magnitude of that
        quantity in the reduced run), ``constraint_residual_max`` (largest
        lateral speed of R), ``drive_residual_max`` (largest
        ``|eta - eps*sin(tau)|``), ``periods``, ``p0``, ``q0``,
        ``steps_per_period`` (MuJoCo's steps per period; by default
        :func:`default_steps`) and ``params``; also ``knife``, ``drive``,
        ``settings``, ``slip_speed_max``, ``slip_speed_rms`` (lateral speed of R),
        ``normal_force_min``, ``friction_saturated_fraction``, ``friction_use_max``
        (contacts only, else None), ``lifted_off``, ``sliding``, ``knife_verdict``,
        ``crank_lag_max``, ``p_end``, ``p_steady`` (and their ``_reduced``) and
        ``mujoco_steps_per_s`` (steps over the seconds spent stepping).
    """
    from . import knives

    periods, samples = check_fullbody_run(periods, samples, steps_per_period)
    check_params(params)
    drive = knives.check_knife(knife, drive, knife_k)
    steps = settings.pop("steps_per_period", None) or steps_per_period
    if steps is not None:
        knives.check_run(periods, samples, steps)
    red = reduced.trajectory(params, p0, q0, periods, samples=samples)
    if steps is None:  # reuse the reduced run for the step choice
        steps = default_steps(params, knife=knife, p0=p0, q0=q0, periods=periods,
                              samples=samples, trajectory=red)
        knives.check_run(periods, samples, steps)
    sim = make_sim(params, knife=knife, drive=drive, knife_k=knife_k, steps_per_period=steps,
                   p0=p0, q0=q0, **settings)
    if samples < 2 or sim.steps_per_period % samples:
        raise ValueError(f"--samples must divide steps_per_period={sim.steps_per_period}, "
                         f"got {samples}")
    full = sample(sim, periods=periods, samples=samples, quiet=quiet)
    out = compare(full, red, contact=sim.contact_knife,
                           force_from_start=sim.force_from_start)
    out.update(knife=knife, drive=drive, settings=sim.settings, periods=int(periods),
               p0=float(p0), q0=float(q0), params=params.as_dict())
    return out
