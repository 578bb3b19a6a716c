"""Reduced model (eqs 7-22): physics and accuracy, each against a stated tolerance."""

import json
import math
import os
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest
from conftest import cli, refused
from scipy.integrate import solve_ivp

from sleigh_mj import SleighParams, averaging, kernels, limits, preset, reduced
from sleigh_mj.params import PRESETS

REGULAR = SleighParams(mu=0.2, I0=1, a=1, s=3, eps=0.3, nu1=0.001, nu3=0)
CHAOTIC = preset("fig10g")  # mu = 0.89: chaotic attractor (Fig 10g)


def test_pq_and_z_forms_agree():
    # eq 7 with eq 8 and eq 12 describe the same flow: dq/dtau = dz/dtau - d(p*mu*eps*sin)/dtau
    rng = np.random.default_rng(1)
    for prm in (REGULAR, CHAOTIC, preset("fig11c")):
        for _ in range(20):
            tau, p, q = rng.uniform(-3, 3, 3)
            z = reduced.pq_to_z(tau, p, q, prm)
            dp, dq = reduced.rhs_pq(tau, [p, q], prm)
            dp2, dz = reduced.rhs_z(tau, [p, z], prm)
            me = prm.mu * prm.eps
            dq_from_z = dz - dp2 * me * math.sin(tau) - p * me * math.cos(tau)
            assert dp == pytest.approx(dp2, rel=1e-12, abs=1e-12)
            assert dq == pytest.approx(dq_from_z, rel=1e-12, abs=1e-12)
            assert reduced.z_to_pq(tau, p, z, prm) == pytest.approx(q, abs=1e-13)


def test_jacobian_against_central_differences_of_the_rhs():
    # the JACOBIAN strings (as compiled into the tangent mode of kernels.rhs) against
    # central differences of eq 12's right-hand side at random states, phases and
    # parameters; measured 3.6e-11 relative to the largest entry (the differences' own error
    # at h = 1e-5): 3e-10 here.  The divergence
    # (the tangent mode's last entry) is the trace of the numerical Jacobian too.
    rng = np.random.default_rng(12)
    worst = 0.0
    for _ in range(300):
        prm = SleighParams(
            mu=rng.uniform(0.05, 0.95),
            I0=rng.uniform(0.05, 2),
            a=rng.uniform(-1, 1),
            s=rng.uniform(-1, 3),
            eps=rng.uniform(0, 1.2),
            nu1=rng.uniform(0, 0.5),
            nu3=rng.uniform(0, 0.5),
        )
        pk = kernels.pack(prm)
        tau, p, z = rng.uniform(-4, 4), rng.uniform(-3, 3), rng.uniform(-3, 3)
        S, C = math.sin(tau), math.cos(tau)
        I = float(kernels.inverse(S, pk))
        dy = np.empty(7)
        kernels.rhs(
            S, C, I, np.array([p, z, 1.0, 0.0, 0.0, 1.0, 0.0]), dy, pk, kernels.MODE_TANGENT
        )
        jac = np.array([[dy[2], dy[4]], [dy[3], dy[5]]])

        def f(y):
            out = np.empty(2)
            kernels.rhs(S, C, I, np.asarray(y, float), out, pk, kernels.MODE_PZ)
            return out

        h = 1e-5
        num = np.column_stack(
            [(f([p + h, z]) - f([p - h, z])) / (2 * h), (f([p, z + h]) - f([p, z - h])) / (2 * h)]
        )
        err = np.abs(jac - num).max() / max(1.0, np.abs(num).max())
        worst = max(worst, err)
        assert dy[6] == pytest.approx(np.trace(num), abs=3e-10 * max(1.0, np.abs(num).max()))
    assert worst < 3e-10, worst


def test_velocities_solve_eq8():
    prm = CHAOTIC
    tau, p, q = 0.7, 1.3, -0.4
    u, w = reduced.velocities(tau, p, q, prm)
    S, C = math.sin(tau), math.cos(tau)
    me = prm.mu * prm.eps
    assert u - w * me * S == pytest.approx(p, abs=1e-14)
    assert -u * me * S + (prm.J + prm.mu * prm.eps**2 * S**2) * w == pytest.approx(
        q - prm.mu * prm.s * prm.eps * C, abs=1e-14
    )


@pytest.mark.parametrize(
    "prm,start", [(REGULAR, (0.1, 0.0)), (CHAOTIC, (3.0, 0.2)), (preset("fig11c"), (5.0, 0.0))]
)
def test_accuracy_against_dop853_reference(prm, start):
    # one period against DOP853 at rtol=1e-12 (itself converged: rtol 1e-14 gives the same
    # difference): measured 2.3e-14, 3.6e-12, 1.7e-12 relative; 4e-11 here
    pts = reduced.poincare_map(prm, *start, 50)  # go onto the attractor
    p0, q0 = pts[-1]
    z0 = reduced.pq_to_z(0.0, p0, q0, prm)
    ref = solve_ivp(
        lambda t, y: reduced.rhs_z(t, y, prm),
        (0, 2 * np.pi),
        [p0, z0],
        method="DOP853",
        rtol=1e-12,
        atol=1e-14,
    )
    p1, z1 = ref.y[:, -1]
    ours = reduced.poincare_map(prm, p0, q0, 1)[-1]
    refpq = np.array([p1, reduced.z_to_pq(2 * np.pi, p1, z1, prm)])
    err = np.abs(ours - refpq).max() / np.abs(refpq).max()
    assert err < 4e-11


@pytest.mark.validation
def test_strong_friction_gets_more_steps_and_stays_accurate():
    # nu1 = nu3 = 30 (decay rate rho = 190): 64 fixed steps blow up (h*rho = 18.7, beyond
    # DOP853's stability interval 6.39) and would be reported as an escape; steps_for
    # picks 2432, and one period then agrees with a Radau reference to 1e-9
    assert {kernels.steps_for(p) for p in PRESETS.values()} == {kernels.DEFAULT_STEPS}
    prm = preset("fig10a").replace(nu1=30.0, nu3=30.0)
    assert kernels.steps_for(prm) == 2432
    with pytest.raises(reduced.DivergenceError):
        reduced.poincare_map(prm, 0.5, 0.1, 3, steps=64)
    p0, q0 = 0.5, 0.1
    ref = solve_ivp(
        lambda t, y: reduced.rhs_z(t, y, prm),
        (0, 2 * np.pi),
        [p0, reduced.pq_to_z(0.0, p0, q0, prm)],
        method="Radau",
        rtol=1e-13,
        atol=1e-15,
    )
    ours = reduced.poincare_map(prm, p0, q0, 1)[-1]
    assert np.abs(ours - ref.y[:, -1]).max() < 1e-9 * np.abs(ref.y[:, -1]).max() + 1e-15


def test_fig2_numerics_averaged_and_eq22_agree():
    # Fig 2: numerical p and eq 18 within 2 % after 1000 periods; both approach eq 22.
    prm = preset("fig2")
    assert averaging.accelerating(prm)
    n = 1000
    p_num = reduced.poincare_map(prm, 0.0, 0.0, n)[-1, 0]
    p_avg = averaging.integrate_averaged(prm, [2 * np.pi * n])[0]
    p22 = averaging.steady_momentum(prm)
    assert abs(p_num - p_avg) / abs(p_avg) < 0.02
    # relaxation time ~ 1/nu1 = 1000: after 2*pi*1000 the gap is a few e-3 of p22
    assert abs(p_avg - p22) / p22 < 0.02
    assert abs(p_num - p22) / p22 < 0.03
    # the README's levels: 0.2452 after 1000 periods, 0.24558 after 2000-3000, eq 22 0.24770
    assert p_num == pytest.approx(0.24517, abs=5e-6)
    steady = reduced.poincare_map(prm, 0.0, 0.0, 3000)[[2000, 3000], 0]
    assert steady == pytest.approx([0.24558, 0.24558], abs=5e-6)
    assert p22 == pytest.approx(0.24770, abs=5e-6)


def test_eq22_root_and_asymptotic_laws():
    prm = preset("fig2")
    p = averaging.steady_momentum(prm)
    K = 0.5 * prm.mu**2 * prm.eps**2 * prm.s * (prm.D * prm.s - prm.J)
    assert p * prm.J**2 + prm.D**2 * p**3 == pytest.approx(K / prm.nu1, rel=1e-13)
    nuc = averaging.steady_asymptotes(prm)["nu1_crossover"]
    big, small = prm.replace(nu1=100 * nuc), prm.replace(nu1=1e-5 * nuc)
    # far above the crossover the nu1**-1 law holds, far below the nu1**(-1/3) law: the
    # laws' relative errors there are 2.5e-5 (100x above) and 2.5e-4 (1e-5 below)
    assert averaging.steady_momentum(big) == pytest.approx(
        averaging.steady_asymptotes(big)["p_linear"], rel=2.5e-4
    )
    assert averaging.steady_momentum(small) == pytest.approx(
        averaging.steady_asymptotes(small)["p_cuberoot"], rel=2.5e-3
    )
    # and eq 22 is the fixed point of the leading-order eq 21, close to eq 18's zero
    # (the neglected terms of eq 21 are O(nu1*p) relative: here 2.5e-4)
    assert abs(averaging.averaged_rhs(p, prm)) < 5e-3 * prm.nu1 * p


@pytest.mark.validation
def test_frictionless_growth_is_tau_one_third():
    # nu1 = nu3 = 0, small eps: eq 18 integrates to D**2*p**3/3 + J**2*p = c*tau with
    # c = mu**2*s*eps**2*(D*s - J)/2, so p ~ tau**(1/3) once the cubic term dominates.
    prm = SleighParams(mu=0.2, I0=1, a=1, s=3, eps=0.3, nu1=0, nu3=0)
    n = 200000
    pts = reduced.poincare_map(prm, 0.0, 0.0, n)
    k = np.unique(np.geomspace(n // 10, n, 30).astype(int))
    slope = np.polyfit(np.log(k), np.log(pts[k, 0]), 1)[0]
    c = 0.5 * prm.mu**2 * prm.s * prm.eps**2 * (prm.D * prm.s - prm.J)
    # The law's own exponent over this window, (X + Y)/(3X + Y) with X = D**2 p**3/3 and
    # Y = J**2 p, is about 0.36: it tends to 1/3 only as p grows.
    law = [np.roots([prm.D**2 / 3, 0, prm.J**2, -c * 2 * np.pi * kk]) for kk in k]
    law = np.array([r[np.abs(r.imag) < 1e-9].real.max() for r in law])
    slope_law = np.polyfit(np.log(k), np.log(law), 1)[0]
    assert slope == pytest.approx(slope_law, abs=0.01)
    assert slope == pytest.approx(1 / 3, abs=0.04)
    p = pts[k, 0]
    invariant = prm.D**2 * p**3 / 3 + prm.J**2 * p
    rate = np.polyfit(2 * np.pi * k, invariant, 1)[0]
    assert rate == pytest.approx(c, rel=0.05)


def test_d_zero_frictionless_z_is_constant():
    prm = SleighParams(mu=0.85, I0=0.15, a=0, s=0, eps=1, nu1=0, nu3=0)
    assert prm.D == 0
    tr = reduced.trajectory(prm, 0.7, 0.3, 20)
    z = reduced.pq_to_z(tr.tau, tr.p, tr.q, prm)
    assert np.ptp(z) < 1e-13
    assert np.ptp(tr.p) > 1e-2  # p itself does move


def test_symmetry_eq9_half_period_shift():
    # tau -> tau + pi, q -> -q, p -> p maps solutions onto solutions
    prm = CHAOTIC
    a = reduced.trajectory(prm, 1.2, 0.4, 3, tau0=0.0)
    b = reduced.trajectory(prm, 1.2, -0.4, 3, tau0=np.pi)
    assert np.abs(a.p - b.p).max() < 1e-11
    assert np.abs(a.q + b.q).max() < 1e-11


def test_time_reversal_eq27_without_friction():
    # forward to T, apply the involution (p -> -p, q -> q, tau -> -tau) and run forward
    # again from -T: the trajectory comes back to the involuted start.
    # The reversed run lies on the repeller (q relaxes forward by a factor ~16 per period in
    # this regular frictionless regime, the Fig 2 point with nu1 = 0), so round-off grows by
    # that factor each period: 4 periods keep the error near 1e-10.
    prm = SleighParams(mu=0.2, I0=1, a=1, s=3, eps=0.3, nu1=0, nu3=0)
    T = 4
    fwd = reduced.poincare_map(prm, 1.5, 0.2, T)
    back = reduced.poincare_map(prm, -fwd[-1, 0], fwd[-1, 1], T, tau0=-2 * np.pi * T)
    assert back[-1, 0] == pytest.approx(-1.5, abs=1e-9)
    assert back[-1, 1] == pytest.approx(0.2, abs=1e-9)
    # with friction the symmetry is broken
    prm_f = prm.replace(nu1=0.05, nu3=0.05)
    fwd = reduced.poincare_map(prm_f, 1.5, 0.2, T)
    back = reduced.poincare_map(prm_f, -fwd[-1, 0], fwd[-1, 1], T, tau0=-2 * np.pi * T)
    assert abs(back[-1, 0] + 1.5) > 1e-3


def test_nu3_shift_for_nu1_zero():
    # nu1 = 0: p = p' - nu3/D maps the nu3 system onto the nu3 = 0 one (same z)
    prm = SleighParams(mu=0.6, I0=0.05, a=0.5, s=0.2, eps=1, nu1=0, nu3=0.07)
    prm0 = prm.replace(nu3=0.0)
    p0, q0 = 0.4, 0.1
    z0 = reduced.pq_to_z(0, p0, q0, prm)
    # 6 periods: this frictionless regime is chaotic and amplifies round-off beyond that
    a = reduced.poincare_map(prm, p0, q0, 6)
    shift = prm.nu3 / prm.D
    b = reduced.poincare_map(prm0, p0 + shift, reduced.z_to_pq(0, p0 + shift, z0, prm0), 6)
    za = reduced.pq_to_z(0, a[:, 0], a[:, 1], prm)
    zb = reduced.pq_to_z(0, b[:, 0], b[:, 1], prm0)
    assert np.abs(a[:, 0] - (b[:, 0] - shift)).max() < 1e-11
    assert np.abs(za - zb).max() < 1e-11


def test_reaction_force_matches_finite_difference_of_w():
    # eq 10a uses dw/dtau: compare the exact form with a central difference along a run
    prm = CHAOTIC
    tr = reduced.trajectory(prm, 1.0, 0.3, 2, samples=64, steps=256)
    u, w = reduced.velocities(tr.tau, tr.p, tr.q, prm)
    h = tr.tau[1] - tr.tau[0]
    wdot = np.gradient(w, h, edge_order=2)
    S = np.sin(tr.tau)
    F_fd = u * w - prm.eps * prm.mu * (1 + w**2) * S + prm.D * wdot
    assert np.abs(F_fd - tr.F)[2:-2].max() / np.abs(tr.F).max() < 2e-3


def test_configuration_quadratures():
    # eq 10 for a frictionless, no-drive sleigh: straight line at speed p
    prm = SleighParams(mu=0.3, I0=0.5, a=0.2, s=0.4, eps=0.0, nu1=0, nu3=0)
    tr = reduced.trajectory(prm, 2.0, 0.0, 3, phi0=0.3)
    assert np.allclose(tr.x, 2.0 * tr.tau * math.cos(0.3), atol=1e-11)
    assert np.allclose(tr.y, 2.0 * tr.tau * math.sin(0.3), atol=1e-11)
    assert np.allclose(tr.phi, 0.3, atol=1e-14)


def test_grid_contains_strobe_and_half_period():
    tr = reduced.trajectory(REGULAR, 0.0, 0.0, 3, samples=16)
    assert len(tr.tau) == 49
    for n in range(4):
        assert np.isclose(tr.tau, 2 * np.pi * n, atol=1e-12).any()
    for n in range(3):
        assert np.isclose(tr.tau, 2 * np.pi * n + np.pi, atol=1e-12).any()
    pm = reduced.poincare_map(REGULAR, 0.0, 0.0, 3)
    assert np.allclose(pm[:, 0], tr.poincare_p, atol=1e-14)
    assert np.allclose(pm[:, 1], tr.poincare_q, atol=1e-14)


def test_parametric_case_escapes_with_clear_error():
    prm = preset("fig5a")
    with pytest.raises(reduced.DivergenceError, match="escaped"):
        reduced.poincare_map(prm, 0.1, 0.1, 100000)
    part = reduced.poincare_map(prm, 0.1, 0.1, 100000, on_escape="truncate")
    assert np.isfinite(part).all() and len(part) < 100001


def test_params_validation_messages():
    with pytest.raises(ValueError, match=r"^mu must satisfy 0 < mu < 1"):
        SleighParams(mu=1.0)
    with pytest.raises(ValueError, match=r"^I0 must satisfy 1e-06 <= I0 <= 1e\+06"):
        SleighParams(I0=0)
    with pytest.raises(ValueError, match=r"^eps must satisfy"):
        SleighParams(eps=-1)
    with pytest.raises(ValueError, match=r"^nu1 must satisfy"):
        SleighParams(nu1=float("nan"))
    with pytest.raises(ValueError, match=r"^a must satisfy"):
        SleighParams(a=float("inf"))
    with pytest.raises(ValueError, match=r"^name must be one of fig2, "):
        preset("fig99")
    p = SleighParams(mu=0.5, I0=0.1, a=0.3, s=0.7)
    assert p.D == pytest.approx(0.3 - 0.15 + 0.35)
    assert p.J == pytest.approx(0.1 + 0.09 + 0.5 * (0.49 - 0.09))


def test_every_caption_has_a_preset():
    from sleigh_mj.params import PRESETS

    names = ["fig2", "fig3", "fig4", "fig5a", "fig5b", "fig5c", "fig6a", "fig6b", "fig8", "fig9"]
    names += [f"fig10{c}" for c in "abcdefghi"] + [f"fig11{c}" for c in "abc"]
    names += [f"fig12{c}" for c in "abc"] + [f"fig13{c}" for c in "abc"]
    assert set(names) <= set(PRESETS)
    assert preset("fig4").J == pytest.approx(0.15)


def test_generated_kernels_are_current():
    # kernels/_generated.py is written by kernels/codegen.py from kernels/eq12.py; the
    # committed file must match it
    from sleigh_mj.reduced.kernels import codegen

    with open(codegen.PATH) as f:
        assert f.read() == codegen.source()


def test_batch_is_bit_identical_to_single_orbits():
    from sleigh_mj.reduced import poincare_batch
    from sleigh_mj.reduced.kernels import pack, pack_batch

    prms = [preset("fig10g"), preset("fig13b"), preset("fig2"), preset("fig11c")]
    P = pack_batch(prms)
    pts, alive = poincare_batch(P, [0.5, 0.5, 0.1, 5.0], [0.0, 0.1, 0.0, 0.0], periods=200)
    for b, prm in enumerate(prms):
        one, _ = poincare_batch(pack(prm)[:, None], [pts[0, 0, b]], [pts[0, 1, b]], periods=200)
        assert np.array_equal(one[:, :, 0], pts[:, :, b])


# Outputs of the kernels as they were before the numerics moved into sleigh_mj.reduced.kernels
# (commit 5562e5b): the batched map after 30 periods (11 orbits, mixed presets), the
# Lyapunov batch (20 + 40 periods, 4 batches) and a sampled trajectory.  The generated
# kernels must keep giving these bits.
_GOLD_MAP = [
    "-0x1.f66023fa993f8p-2",
    "0x1.d20ce78b14b7fp-2",
    "-0x1.47c12b7ee7e5dp-2",
    "0x1.4e17580c3e7c4p+4",
    "-0x1.25837f37cd355p+1",
    "0x1.e21858cabd743p-2",
    "-0x1.9fc251e0e1b32p-1",
    "-0x1.e7b45873074a2p-2",
    "0x1.b1da3be225887p-3",
    "0x1.181cec26ea6ddp+6",
    "-0x1.25837f3cef1afp+1",
    "0x1.c2af0d76a3897p-5",
    "0x1.28a60538bc350p-2",
    "0x1.2ecdba9503acbp-3",
    "0x1.3713924d7c09ap+1",
    "-0x1.ea039b1440668p-2",
    "0x1.317ae84c3a0f3p-6",
    "-0x1.eb6ada9d50202p-5",
    "-0x1.224c7832d9b39p-3",
    "0x1.39de40380f2f9p-6",
    "0x1.04d1115848606p+3",
    "-0x1.ea039b372f78dp-2",
]
_GOLD_L = [
    "0x1.cde136d5fbd73p-1",
    "0x1.991feb6d56e11p-1",
    "0x1.d3e3c0fbaa402p-2",
    "0x1.465601fda103ep-3",
    "-0x1.08e7b56343319p-1",
    "0x1.ee9ce6653aa60p-3",
    "0x1.6b7a62583b25dp-1",
    "0x1.8a1325252e5bep-1",
    "0x1.f6ed0558204dep-2",
    "0x1.465601fda103ep-3",
    "-0x1.08e7afba500e7p-1",
    "-0x1.8ed137b497135p+2",
    "-0x1.640cce60e893ep+2",
    "-0x1.96a50cbfe3381p+0",
    "-0x1.179be7983a7cbp+3",
    "-0x1.18adfc3e09e34p+1",
    "-0x1.a5f0696e31195p-1",
    "-0x1.82434f57380cep+2",
    "-0x1.4465b31568d65p+2",
    "-0x1.02704d4b49cd9p+1",
    "-0x1.179be7983a7cbp+3",
    "-0x1.18adfda1d4262p+1",
]
_GOLD_DIV = [
    "-0x1.551510d9d68f3p+2",
    "-0x1.30e8d0f33d44bp+2",
    "-0x1.21ac1c80f0d31p+0",
    "-0x1.12828f9043f1dp+3",
    "-0x1.5ae7e996da9e6p+1",
    "-0x1.2a492fd4e2362p-1",
    "-0x1.54d4030c2f928p+2",
    "-0x1.13234e70bed02p+2",
    "-0x1.872559407f7f4p+0",
    "-0x1.12828f9043f1dp+3",
    "-0x1.5ae7e99068186p+1",
]
_GOLD_TRAJ = [
    "-0x1.50f4927d5d370p+1",
    "-0x1.545e242d7e646p-1",
    "-0x1.3dea2603e4b1dp-2",
    "-0x1.7cbe641e2b960p+0",
    "-0x1.589c71ca2d2e0p+0",
    "0x1.8430901434779p+3",
]


def _hex(v):
    return np.array([float.fromhex(x) for x in v])


@pytest.mark.golden
def test_kernels_bit_identical_to_before_the_restructure():
    from sleigh_mj import chaos

    names = ["fig10g", "fig11c", "fig13b", "fig5a", "fig10a", "fig11a"]
    prms = kernels.pack_batch([preset(n) for n in (names * 2)[:11]])
    p0, q0 = np.linspace(0.2, 0.6, 11), np.linspace(-0.1, 0.1, 11)
    pts, alive = reduced.poincare_batch(prms, p0, q0, periods=30)
    assert alive.all()  # fig5a (s = 0) grows, but has not escaped yet
    assert np.array_equal(pts[-1].ravel(), _hex(_GOLD_MAP), equal_nan=True)
    r = chaos.lyapunov_batch(prms, p0, q0, transient=20, periods=40, batches=4)
    assert np.array_equal(r["exponents"].ravel(), _hex(_GOLD_L), equal_nan=True)
    assert np.array_equal(r["divergence"], _hex(_GOLD_DIV), equal_nan=True)
    tr = reduced.trajectory(preset("fig10g"), 0.5, 0.1, 3)
    assert np.array_equal(
        [tr.p[-1], tr.q[-1], tr.x[-1], tr.y[-1], tr.phi[-1], tr.F[-1]], _hex(_GOLD_TRAJ)
    )


def test_numpy_formulas_and_compiled_rhs_are_the_same_arithmetic():
    # reduced.velocities / reaction_force / rhs_z evaluate the generated NumPy code and the
    # kernels the generated numba code, both from kernels/eq12.py: they agree to the bit
    rng = np.random.default_rng(7)
    for name in ("fig2", "fig10g", "fig11c", "fig13b"):
        prm = preset(name)
        pk = kernels.pack(prm)
        for tau, p, z in rng.uniform(-3, 3, size=(20, 3)):
            S, C = math.sin(tau), math.cos(tau)
            dy = np.empty(5)
            kernels.rhs(
                S,
                C,
                kernels.inverse(S, pk),
                np.array([p, z, 0.0, 0.0, 0.3]),
                dy,
                pk,
                kernels.MODE_CONF,
            )
            u, w, dp, dz, dq, F = kernels.flow(S, C, p, z, pk)
            assert (dy[0], dy[1], dy[4]) == (dp, dz, w)
            assert dy[2] == u * math.cos(0.3)
            assert tuple(reduced.rhs_z(tau, [p, z], prm)) == (dp, dz)
        tS, tC, tI = kernels.tables(0.0, 64, pk)
        assert np.array_equal(tI, kernels.inverse(tS, pk))


def test_batch_api_checks_shapes_before_compiled_code():
    good = kernels.pack_batch([preset("fig2")] * 2)
    cases = [
        (
            lambda: reduced.poincare_batch(np.ones((3, 2)), [0, 0], [0, 0], periods=5),
            "leading dimension of prms must be 9",
        ),
        (lambda: reduced.poincare_batch(np.ones(9), 0, 0, periods=5), "2 dimensions"),
        (
            lambda: reduced.poincare_batch(good, [0, 0, 0], [0, 0], periods=5),
            "p0 must have shape (2,)",
        ),
        (
            lambda: reduced.poincare_batch(good, [0, 0], [[0, 0]], periods=5),
            "q0 must have shape (2,)",
        ),
        (lambda: reduced.poincare_batch(good.astype(complex), 0, 0, periods=5), "real array"),
        (lambda: reduced.poincare_batch(good, 0, 0, periods=-1), "periods must be an integer >= 0"),
        (lambda: reduced.poincare_batch(np.full((9, 1), np.nan), 0, 0, periods=1), "finite"),
    ]
    from sleigh_mj import chaos

    cases += [
        (lambda: chaos.lyapunov_batch(np.ones((3, 1)), [0], [0]), "leading dimension of prms"),
        (lambda: chaos.lyapunov_batch(good, 0, 0, periods=0), "periods must be an integer >= 1"),
        (
            lambda: chaos.lyapunov_batch(good, 0, 0, transient=-1),
            "transient must be an integer >= 0",
        ),
        (lambda: chaos.monodromy_batch(np.ones((2, 9))), "leading dimension of prms"),
    ]
    for call, msg in cases:
        with pytest.raises(ValueError, match=re.escape(msg)):
            call()
    # a sequence of SleighParams is packed for the caller; scalar starts are broadcast
    a, _ = reduced.poincare_batch([preset("fig2")] * 2, 0.1, 0.0, periods=3)
    b, _ = reduced.poincare_batch(good, [0.1, 0.1], [0.0, 0.0], periods=3)
    assert np.array_equal(a, b)


def test_batch_api_takes_p_q_at_any_phase():
    prm = preset("fig10g")
    one = reduced.poincare_map(prm, 0.4, 0.2, 5, tau0=0.9)
    pts, _ = reduced.poincare_batch([prm], 0.4, 0.2, periods=5, tau0=0.9)
    np.testing.assert_array_equal(pts[:, :, 0], one)
    ref = solve_ivp(
        lambda t, y: reduced.rhs_pq(t, y, prm),
        (0.9, 0.9 + 10 * np.pi),
        [0.4, 0.2],
        method="DOP853",
        rtol=1e-12,
        atol=1e-13,
    ).y[:, -1]
    np.testing.assert_allclose(one[-1], ref, rtol=0, atol=1e-9)


def test_rhs_pq_needs_two_real_numbers():
    prm = SleighParams()
    for bad in ([1.0, 2.0, 3.0], [1.0], [1 + 1j, 2.0], [[1.0, 2.0]], "ab"):
        with pytest.raises(ValueError, match=r"^y must be \[p, q\], two real numbers"):
            reduced.rhs_pq(0.0, bad, prm)
    assert reduced.rhs_pq(0.0, np.array([1.0, 2.0]), prm).shape == (2,)


def test_trajectory_and_eq18_return_to_python_every_step_segment(monkeypatch):
    """Trajectories with eq 10 (``simulate``, ``validate``'s reduced leg, the statistics) and
    eq 18's RK4 (``momentum``) run their compiled loops in segments of at most
    ``limits.STEP_SEGMENT`` Runge-Kutta steps, so that a signal is acted on within one; the
    numbers are bit for bit those of one uninterrupted loop (an escape included)."""
    from sleigh_mj import limits
    from sleigh_mj.reduced.kernels import stepper

    cases = [
        (REGULAR, 0.0, 0.0, 40, 16),
        (CHAOTIC, 1.0, 0.2, 40, 16),
        (CHAOTIC, 0.5, 0.0, 41, 2),
        (preset("fig5a"), 0.1, 0.1, 130, 16),
    ]  # fig5a escapes after 123 periods
    tau = 2 * np.pi * np.arange(0, 16 * 300 + 1) / 16

    def run():
        out = []
        for prm, p0, q0, n, samples in cases:
            try:
                tr = reduced.trajectory(prm, p0, q0, n, samples=samples)
                out.append(np.vstack([tr.p, tr.q, tr.x, tr.y, tr.phi, tr.F]))
            except reduced.DivergenceError as e:
                out.append(str(e))
            out.append(averaging.integrate_averaged(prm, tau))
        return out

    whole = run()  # 130 periods of 64 steps are one segment
    calls = []
    real = stepper._trajectory

    def counted(y, out, i0, i1, samples, tS, *rest):
        calls.append((i1 - i0) // samples * tS.shape[0])
        return real(y, out, i0, i1, samples, tS, *rest)

    real_avg = averaging._averaged_kernel

    def counted_avg(p, i, stop, *rest):
        calls.append(stop - i)
        return real_avg(p, i, stop, *rest)

    monkeypatch.setattr(stepper, "_trajectory", counted)
    monkeypatch.setattr(averaging, "_averaged_kernel", counted_avg)
    monkeypatch.setattr(limits, "STEP_SEGMENT", 3 * 64 + 5)
    cut = run()
    # trajectories: 14 + 14 + 14 + 42 segments of 3 periods; eq 18: 25 + 49 + 49 + 25 (4800
    # steps at 16 a period, 9600 at Fig 10g's 32)
    assert len(calls) == 84 + 148 and max(calls) <= limits.STEP_SEGMENT
    assert "escaped" in whole[-2] and whole[-2] == cut[-2]
    for a, b in zip(whole, cut):
        if not isinstance(a, str):
            assert a.tobytes() == b.tobytes()
    assert list(limits.step_segments(10, 64)) == [3, 3, 3, 1]
    assert list(limits.step_segments(2, 10**6)) == [1, 1]  # at least one period each


# --- hostile input (moved from test_hostile_input.py) ---
# The step policy's and the work limits' bounds, eq 18 at strong friction, and the batch
# API's checks.  Docstrings name the row of the hostile-input table.


def test_step_policy_has_an_upper_bound(capfd):
    """Row 4: ``steps_for`` refuses more than ``MAX_STEPS`` steps a period in one line naming
    the flag that causes it, in the library and through the command line."""
    # nu1 dominates the decay rate: 64*ceil(2*pi*nu1/32) steps, at most 65536
    ok = 1024 * 32 / (2 * math.pi)
    assert kernels.steps_for(SleighParams(nu1=ok * (1 - 1e-12))) == limits.MAX_STEPS
    with pytest.raises(ValueError, match=r"needs 6\.5\de\+04 Runge-Kutta steps a period"):
        kernels.steps_for(SleighParams(nu1=ok * (1 + 1e-9)))
    for args in (
        ["lyapunov", "--nu1", "1e5"],
        ["monodromy", "--nu1", "1e6"],
        ["validate", "--nu1", "1e6"],
        ["momentum", "--nu3", "1e5", "--I0", "1e-6", "--a", "0", "--s", "0"],
    ):
        line = refused(cli(args + ["--json"], capfd))
        assert "more than the limit 65536" in line and "--nu1" in line
    refused(
        cli(["momentum", "--a", "0", "--s", "0", "--I0", "1e-300", "--json"], capfd),
        match=r"--I0 must satisfy 1e-06 <= I0",
    )
    with pytest.raises(ValueError, match=r"^steps must be an integer in 4\.\.65536"):
        reduced.poincare_map(SleighParams(), 0, 0, 1, steps=2**20)


def test_limits_at_and_beyond():
    limits.check_work(limits.MAX_RK_STEPS, flags="--periods")
    with pytest.raises(ValueError, match="--periods: the run needs 1e\\+12"):
        limits.check_work(np.nextafter(limits.MAX_RK_STEPS, np.inf), flags="--periods")
    limits.check_memory(limits.MAX_BYTES, flags="--x")
    with pytest.raises(ValueError, match="8 GiB"):
        limits.check_memory(limits.MAX_BYTES + 1, flags="--x")
    with pytest.raises(ValueError, match="--periods"):
        limits.check_work(float("nan"), flags="--periods")


@pytest.mark.parametrize("nu1", [8.0, 30.0], ids=["row7-nu1=8", "row7-nu1=30"])
def test_eq18_stable_at_strong_friction(capfd, nu1):
    """Against an independent stiff integrator (scipy's Radau at rtol 1e-12) and the
    steady state, the root of eq 18's right-hand side."""
    from scipy.optimize import brentq

    prm = preset("fig2").replace(nu1=nu1)
    assert averaging.averaged_steps(prm) > 16  # the step follows the stiffness
    tau = 2 * np.pi * np.array([0.0, 0.25, 1.0, 3.0, 50.0])
    p = averaging.integrate_averaged(prm, tau)
    ref = solve_ivp(
        lambda t, y: averaging.averaged_rhs(y, prm),
        (0, tau[-1]),
        [0.0],
        method="Radau",
        t_eval=tau,
        rtol=1e-12,
        atol=1e-18,
    ).y[0]
    assert np.isfinite(p).all()
    assert np.allclose(p, ref, rtol=1e-6, atol=1e-12)
    root = brentq(lambda x: averaging.averaged_rhs(x, prm), -1, 1, xtol=1e-16)
    assert p[-1] == pytest.approx(root, rel=1e-9)
    code, out, err = cli(
        ["momentum", "--preset", "fig2", "--nu1", repr(nu1), "--periods", "50", "--json"], capfd
    )
    assert code == 0 and err == ""
    assert json.loads(out)["p_final_averaged"] == pytest.approx(root, rel=1e-9)


def test_eq18_default_step_unchanged_and_streamed():
    """Row 7, non-stiff: 16 steps a period, the samples of one long run equal separate
    runs."""
    prm = preset("fig2")
    assert averaging.averaged_steps(prm) == 16
    tau = 2 * np.pi * np.array([0.0, 10.0, 1000.0])
    p = averaging.integrate_averaged(prm, tau)
    assert p[1] == averaging.integrate_averaged(prm, tau[1:2])[0]
    assert p[0] == 0.0 and 0 < p[1] < p[2]
    grow = averaging.integrate_averaged(preset("fig4"), 2 * np.pi * np.array([1.0, 100.0]), 0.1)
    assert np.isfinite(grow[0]) and grow[1] == np.inf  # eq 18 escaping: inf, not overflow


def test_batch_shapes_and_values_checked_before_compiled_code():
    """Row 11: the map's and the exponents' batch entry points name the bad shape, type or
    value of ``prms`` and the starts before any compiled code runs."""
    from sleigh_mj import chaos

    with pytest.raises(
        ValueError,
        match=r"leading dimension of prms must be 9 .*got shape "
        r"\(3, 2\)",
    ):
        reduced.poincare_batch(np.ones((3, 2)), [0, 0], [0, 0], periods=5, steps=64)
    with pytest.raises(ValueError, match=r"leading dimension of prms must be 9 .*\(3, 1\)"):
        chaos.lyapunov_batch(np.ones((3, 1)), [0], [0], transient=0, periods=10)
    prms = kernels.pack_batch([preset("fig2")] * 2)
    with pytest.raises(ValueError, match=r"p0 must have shape \(2,\)"):
        reduced.poincare_batch(prms, [0, 0, 0], [0, 0], periods=5)
    with pytest.raises(ValueError, match=r"q0 must have shape \(2,\)"):
        chaos.lyapunov_batch(prms, [0, 0], [0], transient=0, periods=10)
    with pytest.raises(ValueError, match=r"prms must have 2 dimensions"):
        reduced.poincare_batch(np.ones(9), [0], [0], periods=5)
    with pytest.raises(ValueError, match=r"prms must be a real array"):
        chaos.lyapunov_batch(np.full((9, 1), "x"), [0], [0])
    with pytest.raises(ValueError, match=r"prms must be finite"):
        reduced.poincare_batch(np.full((9, 1), np.nan), [0], [0], periods=5)


ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

_STALE_PROBE = """
import numpy as np
from sleigh_mj.reduced.kernels import stepper
rng = np.random.default_rng(0)
tS, tC, tI = (rng.uniform(0.1, 1.0, (8, 12)) for _ in range(3))
prm = rng.uniform(0.1, 0.9, 12)

def run(f):
    y = np.array([0.3, 0.2])
    f(y, 0, 3, tS, tC, tI, prm, 0, np.zeros((12, 2)), np.zeros(2), 1e9)
    return float(y[0])

print(repr(run(stepper.advance)), repr(run(stepper.advance.py_func)))
"""


@pytest.mark.validation  # (two cold compiles of advance: 5-10 s)
def test_a_changed_kernel_source_never_runs_stale_cached_code(tmp_path):
    # stepper.advance is cached by numba and calls the generated rhs; numba keys a cache on
    # the function's own file, so after _generated.py changes its cached machine code would
    # run the old rhs.  The package's locators key it on every compiled source: in a copy
    # of the package, compile and cache advance, change rhs, and the cached advance must
    # give the new rhs's numbers (those of advance's Python source over the new rhs)
    pkg = tmp_path / "sleigh_mj"
    shutil.copytree(
        os.path.join(ROOT, "sleigh_mj"), pkg, ignore=shutil.ignore_patterns("__pycache__")
    )
    env = {**os.environ, "PYTHONPATH": str(tmp_path)}
    env.pop("NUMBA_CACHE_DIR", None)
    env.pop("NUMBA_DISABLE_JIT", None)

    def probe():
        out = subprocess.run(
            [sys.executable, "-c", _STALE_PROBE],
            env=env,
            cwd=tmp_path,
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert out.returncode == 0, out.stderr
        return [float(v) for v in out.stdout.split()]

    jit1, py1 = probe()
    assert jit1 == pytest.approx(py1, rel=1e-12)
    assert list((pkg / "reduced" / "kernels" / "__pycache__").glob("stepper.advance-*.nbi"))
    gen = pkg / "reduced" / "kernels" / "_generated.py"
    src = gen.read_text()
    line = "    dy[0] = (D * w + me * C) * w - nu1 * u\n"
    assert src.count(line) == 1
    gen.write_text(src.replace(line, "    dy[0] = 2.0 * ((D * w + me * C) * w - nu1 * u)\n"))
    jit2, py2 = probe()
    assert py2 != pytest.approx(py1, rel=1e-6)  # the change matters
    assert jit2 == pytest.approx(py2, rel=1e-12)  # and the cached advance sees it


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda P: reduced.rhs_z(0.0, np.zeros((2, 2)), P), r"y must be \[p, z\], shape \(2,\)"),
        (lambda P: reduced.poincare_map(P, math.nan, 0.0, 10), "p0 must be a finite number"),
        (lambda P: reduced.trajectory(P, 0.5, math.nan, 10), "q0 must be a finite number"),
    ],
)
def test_reduced_refuses_a_bad_state_naming_the_argument(call, match):
    with pytest.raises(ValueError, match=match):
        call(preset("fig10g"))


def test_a_start_time_that_is_not_a_finite_number_is_refused_naming_tau0():
    # a NaN, an infinity, a string or None: one ValueError naming tau0, never a TypeError
    prm = SleighParams()
    for bad in (math.nan, math.inf, "x", None):
        with pytest.raises(ValueError, match=r"^tau0 must be a finite number, got "):
            reduced.poincare_map(prm, 0.4, 0.2, 2, tau0=bad)
