"""Mutation harness: named mutations of the physics, each of which the default suite must kill.

Each mutation is a small, plausible error in the physics (a coefficient of eq 8, 12, 10a, 18
or 22 or of the Jacobian, the MJCF mapping of a parameter, a physical knife's setting, the
renormalisation of the two-trajectory exponent, Kaplan-Yorke, the exponent's time unit, the
momenta read from MuJoCo, ...).  It is applied to a temporary copy of the project (the
package, its models, tests and figure scripts, with their compiled numba caches); mutations
of ``kernels/eq12.py`` regenerate the kernels in the copy (``python -m
sleigh_mj.reduced.kernels.codegen``).  The copy's test suite then runs as the default run does but
without the ``golden`` bit-pattern tests (``-m "not slow and not golden"``), stopping at the
first failure: first the tests named in the mutation's ``first`` (the quickest to notice it),
then, if they all pass, the whole suite.  A mutation is *killed* when a test fails; one that
survives is a missing test.  Beside the mutations, as one of the jobs, the same suite runs
once on an unmutated copy (or only the mutations' first tests, ``--baseline first``); if it
fails, no kill counts and the exit status is 2, so that a kill is never a failure the code
already had.

Usage::

    python tests/mutations.py [--jobs N] [--only NAME ...] [--list] [--keep]
                              [--baseline suite|first|none]

It prints one line a mutation and ``killed N of N``; the exit status is 0 when every
mutation was killed, 1 when one survived, 2 when the harness itself could not run (a
pattern not found, the baseline failing).  ``--jobs`` (default: the number of cores) runs
that many copies at once.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
COPY = (
    "sleigh_mj",
    "models",
    "tests",
    "analysis",
    "pyproject.toml",
    "README.md",
    "ARCHITECTURE.md",
    "docs",
    "examples",
    "CITATION.cff",  # tests/test_docs.py reads these three
    ".gitignore",
    ".ci",
)
MARKERS = "not slow and not golden"


@dataclass(frozen=True)
class Mutation:
    """One mutation: ``edits`` are ``(path, old, new)``, each ``old`` found exactly once."""

    name: str
    what: str
    edits: tuple[tuple[str, str, str], ...]
    first: tuple[str, ...] = ()
    regen: bool = False
    tags: tuple[str, ...] = field(default=())


def _m(name, what, path, old, new, *, first=(), regen=None, more=()):
    edits = ((path, old, new),) + tuple(more)
    regen = path.endswith("kernels/eq12.py") if regen is None else regen
    return Mutation(name, what, edits, tuple(first), regen)


EQ12 = "sleigh_mj/reduced/kernels/eq12.py"
FB = "sleigh_mj/fullbody/ideal.py"
KN = "sleigh_mj/fullbody/knives.py"
SIM = "sleigh_mj/fullbody/simulation.py"
EST = "sleigh_mj/fullbody/estimator.py"
AV = "sleigh_mj/reduced/averaging.py"
T_RED = "tests/reduced/test_reduced.py"
T_CHAOS = "tests/chaos/test_chaos.py"
T_CV = "tests/fullbody/test_crossval.py"
T_KN = "tests/fullbody/test_knives.py"
T_ST = "tests/fullbody/test_statistics.py"
T_FBC = "tests/fullbody/test_fullbody_charts.py"
T_DER = "tests/reduced/test_derivation.py"
T_MOD = "tests/fullbody/test_model.py"
T_CON = "tests/fullbody/test_constraint.py"
T_SCR = "tests/claims/test_scrutiny.py"
T_SENS = "tests/claims/test_sensitivity.py"
SCR = "sleigh_mj/claims/scrutiny.py"
USER = "sleigh_mj/fullbody/user.py"
T_USER = "tests/fullbody/test_user.py"

MUTATIONS: tuple[Mutation, ...] = (
    # --- eq 8: the velocities from (p, z) ---------------------------------------------
    _m(
        "eq8_w",
        "eq 8: w = (z - 1.001*mu*s*eps*C)*I",
        EQ12,
        '("w", "(z - mse * C) * I")',
        '("w", "(z - 1.001 * mse * C) * I")',
        first=(f"{T_DER}::test_every_step_agrees_with_the_paper_and_the_package", T_CV),
    ),
    _m(
        "eq8_u",
        "eq 8: u = p + 1.001*w*mu*eps*S",
        EQ12,
        '("u", "p + w * me * S")',
        '("u", "p + 1.001 * w * me * S")',
        first=(f"{T_DER}::test_every_step_agrees_with_the_paper_and_the_package", T_CV),
    ),
    _m(
        "eq8_inverse",
        "eq 8's denominator: J + 1.01*mu*(1-mu)*eps**2*S**2",
        EQ12,
        'INVERSE = "1.0 / (J + c2 * S * S)"',
        'INVERSE = "1.0 / (J + 1.01 * c2 * S * S)"',
        first=(f"{T_DER}::test_every_step_agrees_with_the_paper_and_the_package", T_CV),
    ),
    # --- eq 12 ------------------------------------------------------------------------
    _m(
        "eq12_dp_friction",
        "eq 12: dp/dtau with 1.01*nu1",
        EQ12,
        '("dp", "(D * w + me * C) * w - nu1 * u")',
        '("dp", "(D * w + me * C) * w - 1.01 * nu1 * u")',
        first=(f"{T_DER}::test_every_step_agrees_with_the_paper_and_the_package",),
    ),
    _m(
        "eq12_dz_nu3",
        "eq 12: dz/dtau with 0.99*nu3",
        EQ12,
        '("dz", "-(D * p + nu3) * w - nu1 * u * me * S")',
        '("dz", "-(D * p + 0.99 * nu3) * w - nu1 * u * me * S")',
        first=(f"{T_DER}::test_every_step_agrees_with_the_paper_and_the_package",),
    ),
    # --- the Jacobian of eq 12 (tangent dynamics, Lyapunov, monodromy) -----------------
    _m(
        "jac_j21_Dw",
        "Jacobian j21: the D*w term scaled by 0.9",
        EQ12,
        '("j21", "-D * w - nu1 * me * S")',
        '("j21", "-0.9 * D * w - nu1 * me * S")',
        first=(f"{T_RED}::test_jacobian_against_central_differences_of_the_rhs",),
    ),
    _m(
        "jac_j12",
        "Jacobian j12 scaled by 1.01",
        EQ12,
        '("j12", "(2.0 * D * w + me * C - nu1 * me * S) * I")',
        '("j12", "1.01 * (2.0 * D * w + me * C - nu1 * me * S) * I")',
        first=(f"{T_RED}::test_jacobian_against_central_differences_of_the_rhs",),
    ),
    _m(
        "jac_j22_drop",
        "Jacobian j22 without its nu1*(mu*eps*S)**2 term",
        EQ12,
        '("j22", "-(D * p + nu3 + nu1 * me * me * S * S) * I")',
        '("j22", "-(D * p + nu3) * I")',
        first=(f"{T_RED}::test_jacobian_against_central_differences_of_the_rhs",),
    ),
    _m(
        "jac_j11",
        "Jacobian j11 = -1.01*nu1",
        EQ12,
        '("j11", "-nu1")',
        '("j11", "-1.01 * nu1")',
        first=(f"{T_RED}::test_jacobian_against_central_differences_of_the_rhs",),
    ),
    # --- eq 10a: the reaction force ---------------------------------------------------
    _m(
        "eq10a_Dwdot",
        "eq 10a: F with 0.99*D*dw/dtau",
        EQ12,
        '("F", "u * w - me * (1.0 + w * w) * S + D * wdot")',
        '("F", "u * w - me * (1.0 + w * w) * S + 0.99 * D * wdot")',
        first=(f"{T_DER}::test_every_step_agrees_with_the_paper_and_the_package", T_CV),
    ),
    _m(
        "eq10a_wdot",
        "eq 10a: dw/dtau without the derivative of eq 8's denominator",
        EQ12,
        '("wdot", "(dz + mse * S) * I - w * (2.0 * c2 * S * C) * I")',
        '("wdot", "(dz + mse * S) * I")',
        first=(f"{T_RED}::test_reaction_force_matches_finite_difference_of_w", T_CV),
    ),
    # --- eq 18 and eq 22: averaging ---------------------------------------------------
    _m(
        "eq18_forcing",
        "eq 18: forcing coefficient 0.502 (+0.4 %), both copies",
        AV,
        "return -nu1 * p + 0.5 * mu**2 * eps**2 *",
        "return -nu1 * p + 0.502 * mu**2 * eps**2 *",
        more=((AV, "k[st] = -nu1 * pp + 0.5 * mu2e2", "k[st] = -nu1 * pp + 0.502 * mu2e2"),),
        first=(f"{T_DER}::test_averaged_rhs_is_the_derived_eq18",),
    ),
    _m(
        "eq18_kernel",
        "eq 18's compiled RK4 copy: forcing coefficient 0.502",
        AV,
        "k[st] = -nu1 * pp + 0.5 * mu2e2",
        "k[st] = -nu1 * pp + 0.502 * mu2e2",
        first=(f"{T_DER}::test_integrated_eq18_against_scipy_on_the_derived_equation",),
    ),
    _m(
        "eq18_nu3",
        "eq 18: (2*D*p + 1.01*nu3) in the numerator",
        AV,
        "D * s - J - (2 * D * p + nu3) * nu1\n",
        "D * s - J - (2 * D * p + 1.01 * nu3) * nu1\n",
        first=(f"{T_DER}::test_averaged_rhs_is_the_derived_eq18",),
    ),
    _m(
        "eq22_coefficient",
        "eq 22: K with 0.502 in place of 1/2",
        AV,
        "    rhs = (\n        0.5\n        * params.mu**2",
        "    rhs = (\n        0.502\n        * params.mu**2",
        first=(f"{T_DER}::test_eq22_residual_is_the_neglected_terms_of_eq21",),
    ),
    # --- the MJCF mapping of each parameter (models/sleigh.xml through MjSpec) ----------
    _m(
        "mjcf_mu",
        "platform mass 1 - 0.999*mu",
        FB,
        "plat.mass = 1.0 - prm.mu",
        "plat.mass = 1.0 - 0.999 * prm.mu",
        first=(T_MOD, T_CV),
    ),
    _m(
        "mjcf_I0",
        "platform inertia 1.001*I0",
        FB,
        "plat.inertia = [prm.I0 - ip] * 3",
        "plat.inertia = [1.001 * prm.I0 - ip] * 3",
        first=(T_MOD, T_CV),
    ),
    _m(
        "mjcf_a",
        "platform centre of mass at 1.001*a",
        FB,
        "plat.ipos = [prm.a, 0.0, 0.0]",
        "plat.ipos = [1.001 * prm.a, 0.0, 0.0]",
        first=(T_MOD, T_CV),
    ),
    _m(
        "mjcf_s",
        "the mass's rail at 1.001*s",
        FB,
        "part.pos = [prm.s, 0.0, 0.0]",
        "part.pos = [1.001 * prm.s, 0.0, 0.0]",
        first=(T_MOD, T_CV),
    ),
    _m(
        "mjcf_eps",
        "the drive's amplitude 1.001*eps",
        FB,
        "c[_C_EPS] = params.eps",
        "c[_C_EPS] = 1.001 * params.eps",
        first=(T_CV,),
    ),
    _m(
        "mjcf_nu1",
        "slide damping 1.01*nu1",
        FB,
        "spec.joint(j).damping = [prm.nu1, 0.0, 0.0]  # linear term only",
        "spec.joint(j).damping = [1.01 * prm.nu1, 0.0, 0.0]  # linear term only",
        first=(T_MOD, T_CV),
    ),
    _m(
        "mjcf_nu3",
        "hinge damping 1.01*nu3",
        FB,
        'spec.joint("phi").damping = [prm.nu3, 0.0, 0.0]\n        # geometry',
        'spec.joint("phi").damping = [1.01 * prm.nu3, 0.0, 0.0]\n        # geometry',
        first=(T_MOD, T_CV),
    ),
    _m(
        "knife_site",
        "the knife's site 0.01 ahead of R",
        "models/parts/platform.xml",
        '<site name="knife" pos="0 0 0" size="0.02"/>',
        '<site name="knife" pos="0.01 0 0" size="0.02"/>',
        first=(T_CON, T_CV),
    ),
    # --- the physical knives (models/sleigh_native.xml etc. through knives.NativeModel) --
    _m(
        "native_nu1",
        "native models: slide damping 1.01*nu1",
        KN,
        'spec.joint(j).damping = [prm.nu1, 0.0, 0.0]\n        spec.joint("phi")',
        'spec.joint(j).damping = [1.01 * prm.nu1, 0.0, 0.0]\n        spec.joint("phi")',
        first=(f"{T_KN}::test_compiled_model_matches_params",),
    ),
    _m(
        "damper_gain",
        "the damper's gain k/2",
        KN,
        'act.gainprm[0], act.biasprm[2] = st["k"], -st["k"]',
        'act.gainprm[0], act.biasprm[2] = st["k"] / 2, -st["k"] / 2',
        first=(f"{T_KN}::test_damper_converges_at_first_order",),
    ),
    _m(
        "yoke_radius",
        "the yoke's crank radius 1.01*eps",
        KN,
        'spec.site("crank_pin").pos = [eps, 0.0, 0.0]',
        'spec.site("crank_pin").pos = [1.01 * eps, 0.0, 0.0]',
        first=(f"{T_KN}::test_compiled_model_matches_params",),
    ),
    _m(
        "native_momentum",
        "native models' q read without the crank's spin",
        KN,
        'return self.sm.crank_inertia * self._v["theta"][0]',
        "return 0.0",
        first=(f"{T_KN}::test_fig2_twenty_periods_at_the_recommended_settings",),
    ),
    # --- the two-trajectory exponent (statistics, full-body charts) --------------------
    _m(
        "renorm_pair",
        "pair_lyapunov: the perturbed run put back 1.1*D0 away",
        EST,
        "Bs[i].renormalise(A[i], d0 / d)",
        "Bs[i].renormalise(A[i], 1.1 * d0 / d)",
        first=(
            f"{T_ST}::test_chaotic_attractor_fig10g_on_common_segments",
            f"{T_FBC}::test_fullbody_chart_exponents_agree_with_the_reduced_chart",
        ),
    ),
    _m(
        "renorm_full_state",
        "renormalise: b <- a + 1.1*c*(b - a)",
        SIM,
        "y[:] = x + (y - x) * c",
        "y[:] = x + (y - x) * c * 1.1",
        first=(f"{T_KN}::test_renormalise_scales_the_full_state_separation",),
    ),
    _m(
        "renorm_unaligned",
        "Simulation.renormalise: the pair's position and heading not aligned",
        SIM,
        "        self.align(ref)\n        renormalise(",
        "        renormalise(",
        first=(f"{T_ST}::test_periodic_window_same_cycle",),
    ),
    _m(
        "chart_exponent_scale",
        "full-body charts: the exponent scaled by 0.8",
        "sleigh_mj/fullbody/charts.py",
        "L1 = np.where(alive, logs / periods, np.nan)",
        "L1 = np.where(alive, 0.8 * logs / periods, np.nan)",
        first=(f"{T_FBC}::test_fullbody_chart_exponents_agree_with_the_reduced_chart",),
    ),
    _m(
        "chart_time_unit",
        "full-body charts: the exponent per unit tau (2*pi per period)",
        "sleigh_mj/fullbody/charts.py",
        "L1 = np.where(alive, logs / periods, np.nan)",
        "L1 = np.where(alive, logs / (2 * math.pi * periods), np.nan)",
        first=(f"{T_FBC}::test_fullbody_chart_exponents_agree_with_the_reduced_chart",),
    ),
    _m(
        "statistics_cloud",
        "statistics: the full-body p-cloud scaled by 1.03",
        "sleigh_mj/fullbody/statistics.py",
        'F, R, R2 = fb["cloud"], red["cloud"], floors[0]',
        'F, R, R2 = fb["cloud"] * [1.03, 1.0], red["cloud"], floors[0]',
        first=(f"{T_ST}::test_chaotic_attractor_fig10g_on_common_segments",),
    ),
    _m(
        "statistics_time_unit",
        "statistics: the full-body exponent per unit tau",
        "sleigh_mj/fullbody/statistics.py",
        'lf = [r["logs"] / per_seg for r in results]',
        'lf = [r["logs"] / (2 * math.pi * per_seg) for r in results]',
        first=(f"{T_ST}::test_chaotic_attractor_fig10g_on_common_segments",),
    ),
    # --- the reduced exponents and dimensions -----------------------------------------
    _m(
        "lyapunov_time_unit",
        "chaos: exponents per unit tau (2*pi per period)",
        "sleigh_mj/chaos/exponents.py",
        "exps = logs[:2] / periods",
        "exps = logs[:2] / (2 * np.pi * periods)",
        first=(f"{T_CHAOS}::test_fixed_point_exponents_are_log_multipliers",),
    ),
    _m(
        "kaplan_yorke",
        "Kaplan-Yorke: 1 + L1/|L2| read as 1 + L1/|L1 + L2|",
        "sleigh_mj/chaos/exponents.py",
        "return 1.0 + L1 / abs(L2)",
        "return 1.0 + L1 / abs(L1 + L2)",
        first=(f"{T_CHAOS}::test_kaplan_yorke_conventions",),
    ),
    # --- the convergence rule and the robustness bound ----------------------------------
    _m(
        "verdict_whole_run",
        "convergence rule: the intercept read as the whole run's mean (no 1/T check)",
        "sleigh_mj/chaos/exponents.py",
        "a = (S[-1] - S[q]) / (t[-1] - t[q])",
        "a = S[-1] / t[-1]",
        first=(f"{T_CHAOS}::test_the_rule_reads_the_intercept_of_L1_against_1_over_T",),
    ),
    _m(
        "verdict_no_stability",
        "convergence rule: a positive L1 is chaos without agreeing with the first quarter",
        "sleigh_mj/chaos/exponents.py",
        "stable = np.abs(e - a) <= z * np.hypot(se_e, se_a)",
        "stable = np.isfinite(a)",
        first=(f"{T_CHAOS}::test_the_rule_reads_the_intercept_of_L1_against_1_over_T",),
    ),
    _m(
        "verdict_no_half_step",
        "convergence rule: the half-step check's difference left out of the error",
        "sleigh_mj/chaos/exponents.py",
        'err[k] = np.where(ok, np.hypot(h["L1_whole_stderr"], d), err[k])',
        'err[k] = np.where(ok, h["L1_whole_stderr"], err[k])',
        first=(f"{T_CHAOS}::test_a_small_exponent_is_checked_over_4T_and_at_half_the_step",),
    ),
    _m(
        "verdict_loose_zero",
        "convergence rule: quasi-periodic at any error (zero resolution ignored)",
        "sleigh_mj/chaos/exponents.py",
        "zero = alive & ~pos & ~contracting & (z * err <= ZERO_RESOLUTION)",
        "zero = alive & ~pos & ~contracting",
        first=(f"{T_CHAOS}::test_a_small_exponent_is_checked_over_4T_and_at_half_the_step",),
    ),
    _m(
        "segments_overlap",
        "statistics: segment starts START_GAP apart whatever the segments' length (overlap)",
        "sleigh_mj/fullbody/statistics.py",
        "step = length + START_GAP",
        "step = START_GAP",
        first=(f"{T_ST}::test_no_two_segments_share_a_period_of_the_reduced_orbit",),
    ),
    _m(
        "verdict_without_store",
        "sensitivity: a verdict's --out keeps no parts of its own (a foreign study mixes in)",
        "sleigh_mj/claims/sensitivity.py",
        "    if path is not None:\n        import mujoco\n",
        "    if False:\n        import mujoco\n",
        first=(f"{T_SENS}::test_a_verdict_resumes_its_finished_sets_and_refuses_a_foreign_study",),
    ),
    _m(
        "kernel_cache_unkeyed",
        "kernels: numba's caches keyed on each function's own file (a changed rhs runs stale)",
        "sleigh_mj/reduced/kernels/_cache.py",
        "classes[:] = [*_LOCATORS, *(c for c in classes if c not in _LOCATORS)]",
        "pass",
        first=(
            "tests/reduced/test_reduced.py::test_a_changed_kernel_source_never_runs_stale_cached_code",
        ),
    ),
    _m(
        "exponent_errors_unchecked",
        "statistics: the exponent's error from the segments alone, no batch-means check",
        "sleigh_mj/chaos/measures.py",
        "return max(se, be) if math.isfinite(be) else se",
        "return se",
        first=(
            f"{T_ST}::test_exponent_error_takes_the_batch_means_where_the_segments_understate_it",
        ),
    ),
    _m(
        "sigma2_blocks_halved",
        "statistics: sigma2's batch-means check on half the windows' squared displacement",
        "sleigh_mj/chaos/measures.py",
        "w = [0.5 * ((a - c) ** 2).sum(axis=1) for a in d]",
        "w = [0.25 * ((a - c) ** 2).sum(axis=1) for a in d]",
        first=(f"{T_ST}::test_sigma2_error_is_checked_by_batch_means_of_windows",),
    ),
    _m(
        "segment_errors_unchecked",
        "statistics: the batch-means check of the segments' errors left out",
        "sleigh_mj/chaos/measures.py",
        'out[f"{k}_stderr"] = max(se, be)',
        'out[f"{k}_stderr"] = se',
        first=(
            f"{T_ST}::test_cloud_errors_take_the_batch_means_where_the_segments_understate_them",
        ),
    ),
    _m(
        "share_bound_two_sided",
        "robust: the 95 % bound taken two-sided (the 97.5 % quantile)",
        "sleigh_mj/claims/sensitivity.py",
        "return float(beta.ppf(confidence, k + 1, n - k))",
        "return float(beta.ppf(1 - (1 - confidence) / 2, k + 1, n - k))",
        first=(f"{T_SENS}::test_share_bound_is_the_one_sided_binomial_bound",),
    ),
    # --- eq 7, eq 10 and the change of variables before eq 12 --------------------------
    _m(
        "eq7_dq",
        "eq 7: dq/dtau with 1.01*nu3",
        EQ12,
        '("dq", "-g * u - nu3 * w")',
        '("dq", "-g * u - 1.01 * nu3 * w")',
        first=(f"{T_DER}::test_every_step_agrees_with_the_paper_and_the_package",),
    ),
    _m(
        "eq10_heading",
        "eq 10: dx/dtau = 1.001*u*cos(phi)",
        EQ12,
        '("dx", "u * math.cos(phi)")',
        '("dx", "1.001 * u * math.cos(phi)")',
        first=(f"{T_CV}::test_regular_regime_100_periods",),
    ),
    _m(
        "z_of_q",
        "z = q + 1.001*p*mu*eps*S",
        EQ12,
        'Z_OF_Q = "q + p * me * S"',
        'Z_OF_Q = "q + 1.001 * p * me * S"',
        first=(f"{T_RED}::test_pq_and_z_forms_agree",),
    ),
    # --- the comparisons themselves ---------------------------------------------------
    _m(
        "crossval_metric",
        "cross-validation errors divided by 10 (a comparison that reads 0)",
        KN,
        "return float(np.abs(a - b).max() / scale) if scale > 0",
        "return float(np.abs(a - b).max() / scale / 10) if scale > 0",
        first=(f"{T_CV}::test_regular_regime_100_periods",),
    ),
    _m(
        "energy_distance",
        "energy distance 1.9*E|X-Y| - ...",
        "sleigh_mj/chaos/measures.py",
        "return float(2 * cdist(X, Y).mean() - cdist(X, X).mean() - cdist(Y, Y).mean())",
        "return float(1.9 * cdist(X, Y).mean() - cdist(X, X).mean() - cdist(Y, Y).mean())",
        first=(f"{T_ST}::test_energy_distance_properties",),
    ),
    _m(
        "random_walk_sigma2",
        "random walk: sigma**2 = 0.45*(var dx + var dy)",
        "sleigh_mj/chaos/measures.py",
        "s2 = 0.5 * (dx.var(ddof=1) + dy.var(ddof=1))",
        "s2 = 0.45 * (dx.var(ddof=1) + dy.var(ddof=1))",
        first=(f"{T_ST}::test_random_walk_statistics_on_a_known_walk",),
    ),
    _m(
        "eq22_asymptote",
        "eq 22's nu1**-1 law: K/(J**2*nu1) with J**2 -> 1.02*J**2",
        AV,
        'out["p_linear"] = K / (params.J**2 * nu1)',
        'out["p_linear"] = K / (1.02 * params.J**2 * nu1)',
        first=(f"{T_RED}::test_eq22_root_and_asymptotic_laws",),
    ),
    _m(
        "skate_isotropic",
        "the skate's friction isotropic (the blade's 1e-5 lost)",
        KN,
        "return [mujoco.mjMINMU, f, 0, 0, 0]",
        "return [f, f, 0, 0, 0]",
        first=(f"{T_KN}::test_fig2_twenty_periods_at_the_recommended_settings",),
    ),
    _m(
        "skate_noslip_off",
        "the skate without MuJoCo 4.2's noslip (its force back to the solver's noise)",
        KN,
        "SKATE_NOSLIP = 1 if MUJOCO >= NOSLIP_MUJOCO else 0",
        "SKATE_NOSLIP = 0",
        first=(f"{T_KN}::test_the_skate_with_noslip_holds_fig2s_force_to_2_percent",),
    ),
    # --- the momenta read from MuJoCo (cross-validation) ------------------------------
    _m(
        "momentum_lever_arm",
        "Simulation.momenta: angular momentum with r x P reversed",
        SIM,
        "L = d.subtree_angmom[b] + np.cross(d.subtree_com[b] - d.site_xpos[sid], P)",
        "L = d.subtree_angmom[b] + np.cross(P, d.subtree_com[b] - d.site_xpos[sid])",
        first=(T_CV,),
    ),
    _m(
        "momentum_axis",
        "Simulation.momenta: p along the site's y axis mixed in",
        SIM,
        "e_xi = d.site_xmat[sid].reshape(3, 3)[:, 0]",
        "e_xi = d.site_xmat[sid].reshape(3, 3)[:, 0] + 1e-3 * d.site_xmat[sid].reshape(3, 3)[:, 1]",
        first=(T_CV,),
    ),
    _m(
        "slip_end_axis",
        "Simulation.step: the slip's axis saved after mj_forward (the end axis)",
        SIM,
        "            self._e_last = d.site_xmat[self._site].reshape(3, 3)[:, 1].copy()\n"
        "            mujoco.mj_forward(m, d)\n",
        "            mujoco.mj_forward(m, d)\n"
        "            self._e_last = d.site_xmat[self._site].reshape(3, 3)[:, 1].copy()\n",
        first=(f"{T_KN}::test_the_slip_is_read_on_the_axis_of_the_last_steps_start",),
    ),
    # --- scrutiny of the claims ----------------------------------------------------------
    _m(
        "scrutiny_share",
        "robustness: the share of neighbours where the claim holds, not where its verdict "
        "is the point's",
        SCR,
        "same = holds == holds0",
        "same = holds",
        first=(
            f"{T_SCR}::test_a_claim_on_its_boundary_is_fragile_and_the_search_finds_the_boundary",
        ),
    ),
    _m(
        "scrutiny_latin",
        "the neighbourhood drawn uniformly instead of by Latin-hypercube strata",
        SCR,
        "u = (strata + rng.uniform(size=(samples, d))) / samples * 2 - 1",
        "u = rng.uniform(size=(samples, d)) * 2 - 1 + 0 * strata",
        first=(f"{T_SCR}::test_the_neighbourhood_is_a_latin_hypercube_of_the_free_parameters",),
    ),
    _m(
        "scrutiny_bisection",
        "bisection keeps the failing end of the bracket",
        SCR,
        "    found = at(b)\n",
        "    found = at(a)\n",
        first=(
            f"{T_SCR}::test_a_claim_on_its_boundary_is_fragile_and_the_search_finds_the_boundary",
        ),
    ),
    _m(
        "claim_chaos_threshold",
        "Fig 5's chaos claims: L1 > -0.2 counts as chaotic",
        "sleigh_mj/claims/_growth.py",
        "chaotic = np.nan_to_num(L1, nan=-np.inf) > 0.01",
        "chaotic = np.nan_to_num(L1, nan=-np.inf) > -0.2",
        first=(f"{T_SCR}::test_the_search_results_command_reproduces_its_row",),
    ),
    # --- the sensitivity band, the equivalent change, the knives' drive settings --------
    _m(
        "band_change",
        "sensitivity: the band's parameters at x (1 +- rel/10), not x (1 +- rel)",
        "sleigh_mj/claims/sensitivity.py",
        "v = base[n] * (1 + sign * rel)",
        "v = base[n] * (1 + sign * rel / 10)",
        first=(
            f"{T_SENS}::test_band_is_the_spread_of_one_parameter_changes_on_the_comparisons_segments",
        ),
    ),
    _m(
        "equivalent_fit",
        "sensitivity: the least-squares change halved",
        "sleigh_mj/claims/sensitivity.py",
        "d = float((w * g * s).sum()) / gg if gg > 0 else 0.0",
        "d = float((w * g * s).sum()) / (2 * gg) if gg > 0 else 0.0",
        first=(f"{T_SENS}::test_equivalent_change_recovers_a_linear_shift",),
    ),
    _m(
        "energy_floor_factor",
        "statistics: a pass allows 20x the energy distance's floor, not 2x (sensitivity reads it)",
        "sleigh_mj/fullbody/statistics.py",
        "FLOOR_FACTOR = 2.0",
        "FLOOR_FACTOR = 20.0",
        first=(
            f"{T_SENS}::test_judge_passes_inside_the_band_with_the_energy_distance_under_twice_the_floor",
        ),
    ),
    _m(
        "yoke_solref_ignored",
        "knives: the yoke pin's time constant left at 0.008 whatever yoke_solref says",
        "sleigh_mj/fullbody/knives.py",
        'spec.equality("yoke").solref = [st["yoke_solref"], 1.0]',
        'spec.equality("yoke").solref = [0.008, 1.0]',
        first=(
            f"{T_KN}::test_contact_knives_converge_at_first_order_in_the_step_at_a_time_constant_of_2h",
        ),
    ),
    # --- a user's model read as the sleigh (fullbody/user.py) -------------------------
    _m(
        "user_I0_without_the_mass",
        "user: I0 without the moving mass's own inertia",
        USER,
        "I0=(Jp + Jm) / M,",
        "I0=Jp / M,",
        first=(
            f"{T_USER}::test_an_si_model_in_its_own_names_gives_the_parameters_it_was_written_with",
        ),
    ),
    _m(
        "user_nu1_without_omega",
        "user: nu1 = c1/M, the time unit left out",
        USER,
        "nu1=c1 / (M * omega),",
        "nu1=c1 / M,",
        first=(
            f"{T_USER}::test_an_si_model_in_its_own_names_gives_the_parameters_it_was_written_with",
        ),
    ),
    _m(
        "user_exact_unscaled_damping",
        "user.exact_model: the slides' damping not divided by M*omega",
        USER,
        "        j.damping = [j.damping[0] / unit, 0.0, 0.0]",
        "        j.damping = [j.damping[0], 0.0, 0.0]",
        first=(
            f"{T_USER}::test_the_users_model_with_the_exact_knife_agrees_with_the_reduced_model",
        ),
    ),
    _m(
        "user_servo_force_ignored",
        "ideal callback: the exact knife's multiplier leaves out the user's servo force",
        FB,
        "    ud[6 * nv + iev] += g * fs",
        "    ud[6 * nv + iev] += 0.0 * fs",
        first=(f"{T_USER}::test_a_servo_lags_as_a_critically_damped_second_order_system",),
    ),
    _m(
        "user_own_solref_unscaled",
        "user: the own knife's contact time constants left in the model's time",
        USER,
        "    return [r0 * omega, r1] if r0 > 0 else [r0 / omega**2, r1 / omega]",
        "    return [r0, r1]",
        first=(f"{T_USER}::test_the_models_own_contact_knife_in_any_units",),
    ),
    _m(
        "user_own_gravity_unscaled",
        "user: the own knife's gravity over omega, not omega**2",
        USER,
        "    spec.option.gravity = np.asarray(spec.option.gravity) / om**2",
        "    spec.option.gravity = np.asarray(spec.option.gravity) / om",
        first=(f"{T_USER}::test_the_models_own_contact_knife_in_any_units",),
    ),
    _m(
        "user_servo_kv_unscaled",
        "user: an actuator's velocity gain over M*omega**2 (as a force's), not M*omega",
        USER,
        "    scale = np.array([1 / Fs, 1 / Fs, 1 / (M * om)] + [1.0] * 7)",
        "    scale = np.array([1 / Fs, 1 / Fs, 1 / Fs] + [1.0] * 7)",
        first=(f"{T_USER}::test_a_servo_lags_as_a_critically_damped_second_order_system",),
    ),
    _m(
        "user_wheel_spins_backwards",
        "user: the own wheel started spinning against its rolling",
        USER,
        "                out.append((int(m.jnt_dofadr[j]), -1.0 / arm))",
        "                out.append((int(m.jnt_dofadr[j]), 1.0 / arm))",
        first=(f"{T_USER}::test_the_models_own_wheel_starts_rolling_and_holds",),
    ),
    _m(
        "user_damper_force_end_axis",
        "user: the own damper's force read on the step's end axis (off by k*u*w*h)",
        USER,
        "            F += damper_force(m, d, self._site, k, self._e_start) - float(d.actuator_force[k])",
        "            F += 0.0",
        first=(f"{T_USER}::test_the_example_model_with_its_own_knife_and_servo",),
    ),
)


def _copy(dst: str) -> None:
    for name in COPY:
        src = os.path.join(ROOT, name)
        if os.path.isdir(src):
            shutil.copytree(
                src,
                os.path.join(dst, name),
                copy_function=shutil.copy2,
                ignore=shutil.ignore_patterns(
                    ".pytest_cache", "*.egg-info", "_build", "auto_examples"
                ),
            )
        else:
            shutil.copy2(src, os.path.join(dst, name))


def _apply(dst: str, m: Mutation) -> None:
    for path, old, new in m.edits:
        f = os.path.join(dst, path)
        with open(f) as fh:
            text = fh.read()
        n = text.count(old)
        if n != 1:
            raise LookupError(f"mutation {m.name}: {path} holds {n} copies of {old!r} (want 1)")
        with open(f, "w") as fh:
            fh.write(text.replace(old, new))


def _env(dst: str) -> dict:
    env = dict(os.environ, PYTHONPATH=dst, MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"))
    env.pop("PYTEST_ADDOPTS", None)
    return env


def _pytest(dst: str, targets) -> tuple[int, str]:
    cmd = [
        sys.executable,
        "-m",
        "pytest",
        "-q",
        "-x",
        "-p",
        "no:cacheprovider",
        "-m",
        MARKERS,
        *targets,
    ]
    p = subprocess.run(cmd, cwd=dst, env=_env(dst), capture_output=True, text=True)
    return p.returncode, p.stdout + p.stderr


def _failed(out: str) -> str:
    m = re.search(r"^FAILED (\S+)", out, re.M) or re.search(r"^ERROR (\S+)", out, re.M)
    return m.group(1) if m else "?"


def run_one(m: Mutation, *, keep: bool = False) -> dict:
    """Apply ``m`` to a fresh copy and run the tests; returns ``name``, ``killed``, ``by``,
    ``stage`` (``first`` or ``suite``), ``seconds``."""
    t = time.time()
    dst = tempfile.mkdtemp(prefix=f"sleigh-mut-{m.name}-")
    try:
        _copy(dst)
        _apply(dst, m)
        if m.regen:
            p = subprocess.run(
                [sys.executable, "-m", "sleigh_mj.reduced.kernels.codegen"],
                cwd=dst,
                env=_env(dst),
                capture_output=True,
                text=True,
            )
            if p.returncode:
                return dict(
                    name=m.name,
                    killed=True,
                    by="codegen failed",
                    stage="codegen",
                    seconds=time.time() - t,
                )
        for stage, targets in (("first", m.first), ("suite", ())):
            if stage == "first" and not targets:
                continue
            code, out = _pytest(dst, targets)
            if code == 1:
                return dict(
                    name=m.name, killed=True, by=_failed(out), stage=stage, seconds=time.time() - t
                )
            if code != 0:
                return dict(
                    name=m.name,
                    killed=False,
                    by=f"pytest exit {code}: " + out.strip()[-300:],
                    stage=stage,
                    seconds=time.time() - t,
                    error=True,
                )
        return dict(name=m.name, killed=False, by="", stage="suite", seconds=time.time() - t)
    finally:
        if not keep:
            shutil.rmtree(dst, ignore_errors=True)


def baseline(mutations, *, whole: bool) -> tuple[int, str]:
    """The whole suite (``whole``) or the union of the mutations' ``first`` tests on an
    unmutated copy."""
    targets = () if whole else sorted({t for m in mutations for t in m.first})
    dst = tempfile.mkdtemp(prefix="sleigh-mut-baseline-")
    try:
        _copy(dst)
        return _pytest(dst, targets)
    finally:
        shutil.rmtree(dst, ignore_errors=True)


def _selected(a) -> list | None:
    """The mutations ``--only`` names (all without it); ``None``, with one line on stderr,
    for an unknown name or ``--jobs`` out of range."""
    muts = list(MUTATIONS)
    if a.only:
        unknown = sorted(set(a.only) - {m.name for m in muts})
        if unknown:
            print(f"mutations: --only: unknown {', '.join(unknown)}", file=sys.stderr)
            return None
        muts = [m for m in muts if m.name in a.only]
    if not 1 <= a.jobs <= 64:
        print(f"mutations: --jobs must satisfy 1 <= jobs <= 64, got {a.jobs}", file=sys.stderr)
        return None
    return muts


def _baseline_passed(base, whole: bool) -> bool:
    """Wait for the unmutated copy's check; print its verdict (its failure on stderr, with the
    tail of its output: no kill counts then)."""
    code, out = base.result()
    if code != 0:
        print(
            f"mutations: the unmutated copy fails its tests ({_failed(out)}), "
            "so no kill above counts:\n" + out[-2000:],
            file=sys.stderr,
        )
        return False
    what = "the suite passes" if whole else "the first tests pass"
    print(f"baseline: {what} unmutated", flush=True)
    return True


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument(
        "--jobs",
        type=int,
        default=os.cpu_count() or 1,
        help="copies tested at once (default: the number of cores)",
    )
    ap.add_argument("--only", nargs="+", metavar="NAME", help="run these mutations only")
    ap.add_argument("--list", action="store_true", help="list the mutations and exit")
    ap.add_argument("--keep", action="store_true", help="keep the mutated copies")
    ap.add_argument(
        "--baseline",
        choices=("suite", "first", "none"),
        default="suite",
        help="what runs first on an unmutated copy: the whole suite (default), "
        "the mutations' first tests, or nothing",
    )
    a = ap.parse_args(argv)
    if a.list:
        for m in MUTATIONS:
            print(f"{m.name:24s} {m.what}")
        return 0
    muts = _selected(a)
    if muts is None:
        return 2
    t0 = time.time()
    results = []
    try:
        with ThreadPoolExecutor(max_workers=a.jobs) as ex:
            # the unmutated copy's check takes one job beside the mutations, not a step
            # before them; its failure voids every kill, so it is read before the verdict
            base = None
            if a.baseline != "none":
                base = ex.submit(baseline, muts, whole=a.baseline == "suite")
            for r in ex.map(lambda m: run_one(m, keep=a.keep), muts):
                results.append(r)
                mark = "killed  " if r["killed"] else ("ERROR   " if r.get("error") else "SURVIVED")
                print(
                    f"{mark} {r['name']:24s} {r['seconds']:6.1f} s  {r['stage']:5s} {r['by']}",
                    flush=True,
                )
            if base is not None and not _baseline_passed(base, a.baseline == "suite"):
                return 2
    except LookupError as e:
        print(f"mutations: {e}", file=sys.stderr)
        return 2
    killed = sum(r["killed"] for r in results)
    print(f"killed {killed} of {len(results)} ({time.time() - t0:.0f} s, {a.jobs} jobs)")
    if any(r.get("error") for r in results):
        return 2
    return 0 if killed == len(results) else 1


if __name__ == "__main__":
    sys.exit(main())
