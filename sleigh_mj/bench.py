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

from . import reduced
from .params import SleighParams

__all__ = ["bench_reduced"]


def _scipy_map(params, p0, q0, n, rtol, atol):
    prm = params
    z0 = float(reduced.pq_to_z(0.0, p0, q0, prm))

    def f(t, y):
        return reduced.rhs_z(t, y, prm)

    t_eval = 2 * np.pi * np.arange(n + 1)
    sol = solve_ivp(f, (0, t_eval[-1]), [p0, z0], method="DOP853", rtol=rtol, atol=atol,
                    t_eval=t_eval)
    return np.column_stack([sol.y[0], reduced.z_to_pq(t_eval, sol.y[0], sol.y[1], prm)])


def bench_reduced(params: SleighParams, *, p0: float = 0.1, q0: float = 0.0,
                  scipy_periods: int = 20, reduced_periods: int = 20000) -> dict:
    """Poincare-map periods per second of this package and of scipy's DOP853.

    Returns
    -------
    dict
        ``reduced_periods_per_s``, ``scipy_periods_per_s``, ``reduced_speedup``
        and ``reduced_err``/``scipy_err``: the largest error over
        ``scipy_periods`` periods against DOP853 at ``rtol=1e-13``, relative
        to the largest ``|p|, |q|``.
    """
    reduced.poincare_map(params, p0, q0, 2)  # compile
    t = time.perf_counter()
    reduced.poincare_map(params, p0, q0, reduced_periods)
    t_red = time.perf_counter() - t
    t = time.perf_counter()
    sp = _scipy_map(params, p0, q0, scipy_periods, 1e-10, 1e-12)
    t_sp = time.perf_counter() - t
    ref = _scipy_map(params, p0, q0, scipy_periods, 1e-13, 1e-14)
    ours = reduced.poincare_map(params, p0, q0, scipy_periods)
    scale = np.abs(ref).max()
    out = {
        "reduced_periods_per_s": reduced_periods / t_red,
        "scipy_periods_per_s": scipy_periods / t_sp,
        "reduced_err": float(np.abs(ours - ref).max() / scale),
        "scipy_err": float(np.abs(sp - ref).max() / scale),
    }
    out["reduced_speedup"] = out["reduced_periods_per_s"] / out["scipy_periods_per_s"]
    return out


def run_all(params: SleighParams, *, quick: bool = False, quiet: bool = False) -> dict:
    """Every benchmark of the package, in one run.

    Parameters
    ----------
    params : SleighParams
        Parameters for the reduced-model and MuJoCo timings.
    quick : bool
        Short timings (seconds in all), for tests; the figures are noisier.
    """
    out = bench_reduced(params, scipy_periods=5 if quick else 20,
                        reduced_periods=2000 if quick else 20000)
    for name in _EXTRA:
        out.update(name(params, quick=quick, quiet=quiet))
    return out


#: Further benchmark functions ``f(params, *, quick, quiet) -> dict`` (added by other modules).
_EXTRA: list = []
