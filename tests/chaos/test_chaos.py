"""Chaos analysis: exponents against closed forms, an independent method and paper values."""

import json
import math
import os

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp

from sleigh_mj import SleighParams, chaos, charts, kernels, preset, reduced
from sleigh_mj.cli import main


@pytest.mark.validation
def test_fixed_point_exponents_are_log_multipliers():
    prm = preset("fig10a")  # attractive fixed point of the map (Fig 10a)
    r = chaos.lyapunov(prm, 0.5, 0.0, transient=1000, periods=500)
    m = chaos.monodromy(prm, *r.final_state)
    assert np.allclose(r.exponents, np.log(np.abs(m["multipliers"])), atol=1e-9)
    assert r.regime == "periodic" and r.converged and r.kaplan_yorke is None  # no chaos: no D_KY


def test_sum_of_exponents_is_the_mean_divergence():
    for name, p0 in (("fig10g", 0.5), ("fig11c", 5.0), ("fig13b", 0.5)):
        # Liouville: log|det| of the tangent map is the divergence's integral at any length
        r = chaos.lyapunov(preset(name), p0, 0.0, transient=100, periods=400)
        assert r.exponents.sum() == pytest.approx(r.divergence, abs=1e-9)


def test_linear_case_divergence_closed_form():
    # D = 0 (eq 23): the divergence -nu1 - (nu3 + nu1*mu**2*eps**2*sin**2)/den does not
    # depend on the state, so log|det| of the monodromy is a quadrature (Liouville)
    prm = preset("fig5a")
    mu, eps, J, nu1, nu3 = prm.mu, prm.eps, prm.J, prm.nu1, prm.nu3

    def div(t):
        S = math.sin(t)
        return -nu1 - (nu3 + nu1 * mu**2 * eps**2 * S**2) / (J + mu * (1 - mu) * eps**2 * S**2)

    exact = quad(div, 0, 2 * math.pi, epsabs=1e-13, epsrel=1e-13, limit=200)[0]
    m = chaos.monodromy(prm)
    assert math.log(abs(np.linalg.det(m["matrix"]))) == pytest.approx(exact, abs=1e-11)
    assert m["log_det"] == pytest.approx(exact, abs=1e-11)
    # and the multipliers of the map's linearisation equal eq 24's since the system is linear
    m24 = chaos.monodromy(prm, eq24=True)
    assert np.allclose(m["matrix"], m24["matrix"], atol=1e-13)


def test_strong_friction_exponents_closed_forms():
    # D = 0 (a = s = 0) with nu1 = nu3 = 30: linear and very stiff.  L1 + L2 is the
    # Liouville integral (closed form), L1 the log of the larger multiplier, the smaller
    # multiplier exp(-1257) underflows to 0 (from trace and Liouville's determinant,
    # not from the cancelling entries), and nothing is called an escape
    prm = preset("fig5a").replace(nu1=30.0, nu3=30.0)
    mu, eps, J, nu1, nu3 = prm.mu, prm.eps, prm.J, prm.nu1, prm.nu3

    def div(t):
        S = math.sin(t)
        return -nu1 - (nu3 + nu1 * mu**2 * eps**2 * S**2) / (J + mu * (1 - mu) * eps**2 * S**2)

    exact = quad(div, 0, 2 * math.pi, epsabs=1e-12, epsrel=1e-13, limit=200)[0]
    r = chaos.lyapunov(prm, 0.5, 0.1, transient=20, periods=40)
    m = chaos.monodromy(prm)
    assert not r.escaped
    assert r.exponents.sum() == pytest.approx(exact, rel=1e-9)
    assert m["log_det"] == pytest.approx(exact, rel=1e-12)
    assert r.exponents[0] == pytest.approx(math.log(abs(m["multipliers"][0])), rel=1e-10)
    assert m["multipliers"][1] == 0.0 and not m["unstable"]
    assert chaos.lyapunov(prm, 0.5, 0.1, transient=20, periods=40, steps=64).escaped


def _map_jacobian_exponents(prm, p0, q0, transient, periods, h=1e-6):
    """Lyapunov exponents from central differences of the stroboscopic map along the orbit
    (no JACOBIAN, no tangent kernel: only the map itself), Gram-Schmidt every period from
    the start of the transient, logs summed after it (the tangent kernel's convention)."""
    n = transient + periods
    orb = reduced.poincare_map(prm, p0, q0, n)[:n]
    sc = np.maximum(np.abs(orb), 1.0) * h
    P = np.repeat(orb[:, 0], 4) + np.tile([1, -1, 0, 0], n) * np.repeat(sc[:, 0], 4)
    Q = np.repeat(orb[:, 1], 4) + np.tile([0, 0, 1, -1], n) * np.repeat(sc[:, 1], 4)
    img = reduced.poincare_batch(
        np.repeat(kernels.pack(prm)[:, None], 4 * n, axis=1), P, Q, periods=1
    )[0][-1].reshape(2, n, 4)
    a = ((img[:, :, 0] - img[:, :, 1]) / (2 * sc[:, 0])).T.tolist()  # columns d/dp, d/dq
    b = ((img[:, :, 2] - img[:, :, 3]) / (2 * sc[:, 1])).T.tolist()
    q1, q2, logs = (1.0, 0.0), (0.0, 1.0), [0.0, 0.0]
    for k in range(n):
        (a0, a1), (b0, b1) = a[k], b[k]
        v1 = (a0 * q1[0] + b0 * q1[1], a1 * q1[0] + b1 * q1[1])
        v2 = (a0 * q2[0] + b0 * q2[1], a1 * q2[0] + b1 * q2[1])
        r11 = math.hypot(*v1)
        q1 = (v1[0] / r11, v1[1] / r11)
        c = q1[0] * v2[0] + q1[1] * v2[1]
        v2 = (v2[0] - c * q1[0], v2[1] - c * q1[1])
        r22 = math.hypot(*v2)
        q2 = (v2[0] / r22, v2[1] / r22)
        if k >= transient:
            logs[0] += math.log(r11)
            logs[1] += math.log(r22)
    return np.array(logs) / periods


@pytest.mark.parametrize("name,p0", [("fig10g", 0.5), ("fig11a", 5.0), ("fig11c", 5.0)])
def test_exponents_against_the_map_differentiated_numerically(name, p0):
    # L1 and L2 of the tangent kernel (JACOBIAN) against the same orbit's exponents from
    # central differences of the map; same orbit and same alignment, so the comparison is
    # not limited by sampling.  Measured relative differences: 5e-11 (fig10g), 2.2e-6
    # (fig11a), 2.8e-8 (fig11c): 1e-5 here; a 10 % error in one term of j21 moves L1 by 5 %.
    prm = preset(name)
    r = chaos.lyapunov(prm, p0, 0.0, transient=1000, periods=3000)
    ref = _map_jacobian_exponents(prm, p0, 0.0, 1000, 3000)
    np.testing.assert_allclose(r.exponents, ref, rtol=1e-5, atol=0)


def test_monodromy_against_scipy_variational_equations_with_a_numerical_jacobian():
    # one period of the variational equations integrated by scipy's DOP853, the Jacobian of
    # eq 12 taken by central differences of its right-hand side (independent of JACOBIAN);
    # measured agreement 1e-11 relative: 1e-9 here
    rng = np.random.default_rng(19)
    for name in ("fig10g", "fig11c", "fig13b", "fig5b"):
        prm = preset(name)
        start = reduced.poincare_map(prm, 0.5, 0.1, 20)[-1]
        p0, q0 = start + rng.normal(scale=0.1, size=2)

        def f(t, y):
            h = 1e-6 * max(1.0, abs(y[0]), abs(y[1]))
            jac = np.column_stack(
                [
                    (reduced.rhs_z(t, y[:2] + e, prm) - reduced.rhs_z(t, y[:2] - e, prm)) / (2 * h)
                    for e in (np.array([h, 0.0]), np.array([0.0, h]))
                ]
            )
            return np.concatenate(
                [reduced.rhs_z(t, y[:2], prm), (jac @ y[2:].reshape(2, 2)).ravel()]
            )

        ref = (
            solve_ivp(
                f,
                (0, 2 * np.pi),
                [p0, q0, 1.0, 0.0, 0.0, 1.0],
                method="DOP853",
                rtol=1e-12,
                atol=1e-13,
            )
            .y[2:, -1]
            .reshape(2, 2)
        )
        got = chaos.monodromy(prm, p0, q0)["matrix"]
        assert np.abs(got - ref).max() <= 1e-9 * np.abs(ref).max(), (name, got, ref)


def test_largest_exponent_against_two_nearby_trajectories():
    # the two-trajectory algorithm (a reference and a copy 1e-8 away, renormalised every
    # period) along the tangent kernel's own orbit and alignment: the estimates agree to
    # O(d0) (measured 1e-8 relative); 1e-6 here
    prm = preset("fig10g")
    T, N, d0 = 100, 1000, 1e-8
    r = chaos.lyapunov(prm, 0.5, 0.0, transient=T, periods=N)
    a = np.array([0.5, 0.0])
    b = a + np.array([d0, 0.0])
    logs = 0.0
    for k in range(T + N):
        a = reduced.poincare_map(prm, *a, 1)[-1]
        b = reduced.poincare_map(prm, *b, 1)[-1]
        d = np.linalg.norm(b - a)
        if k >= T:
            logs += math.log(d / d0)
        b = a + (b - a) * (d0 / d)
    assert logs / N == pytest.approx(r.exponents[0], rel=1e-6)


@pytest.mark.validation
def test_tangent_lanes_bit_identical_to_single_orbits_and_to_monodromy_products():
    # 11 orbits = one full chunk of the vectorised kernel and a partial one, mixed
    # parameters, one escaping (s = 0 grows without bound): each lane must give exactly
    # the numbers of its orbit run alone (the scalar kernel)
    names = ["fig10g", "fig11c", "fig13b", "fig5a", "fig10a", "fig11a"]  # fig5a: s = 0
    prms = kernels.pack_batch([preset(n) for n in (names * 2)[:11]])
    p0 = np.linspace(0.2, 0.6, 11)
    z0 = np.linspace(-0.1, 0.1, 11)
    kw = dict(transient=60, periods=100, batches=5, history=True)
    r = chaos.lyapunov_batch(prms, p0, z0, **kw)
    assert list(r["alive"]) == [i % 6 != 3 for i in range(11)]
    for b in range(11):
        one = chaos.lyapunov_batch(prms[:, b : b + 1], p0[b : b + 1], z0[b : b + 1], **kw)
        assert one["alive"][0] == r["alive"][b]
        for key in ("exponents", "stderr", "divergence", "p", "q", "batch_exponents"):
            np.testing.assert_array_equal(one[key][..., 0], r[key][..., b])
        # (escaped orbits: the sums frozen from the period of escape to the end)
        np.testing.assert_array_equal(one["hist"][:, :, 0], r["hist"][:, :, b])
    # the batches' exponents are those the exponent and its error are the mean and the
    # standard error of (in the same descending order)
    B = r["batch_exponents"]
    assert B.shape == (5, 2, 11)
    ok = r["alive"]
    np.testing.assert_allclose(B.mean(axis=0)[:, ok], r["exponents"][:, ok], rtol=1e-12)
    np.testing.assert_allclose(
        B.std(axis=0, ddof=1)[:, ok] / np.sqrt(5), r["stderr"][:, ok], rtol=1e-12
    )
    assert np.isnan(B[:, :, ~ok]).all()
    # independent path: product of one-period monodromy matrices along the orbit (the
    # generic single-orbit stepper over the tangent right-hand side, QR once a period)
    # gives the same exponents
    prm = preset("fig10g")
    pk = kernels.pack(prm)
    tabs = kernels.tables(0.0, kernels.DEFAULT_STEPS, pk)

    def monodromy_generic(p, q):  # z = q at tau = 0
        y = np.array([p, q, 1.0, 0.0, 0.0, 1.0, 0.0])
        kernels.advance(
            y,
            0,
            kernels.DEFAULT_STEPS,
            *tabs,
            pk,
            kernels.MODE_TANGENT,
            np.empty((kernels.NST, 7)),
            np.empty(7),
            kernels.P_ESCAPE,
        )
        return np.array([[y[2], y[4]], [y[3], y[5]]])

    a = reduced.poincare_map(prm, 0.5, 0.0, 200)[-1]
    ours = chaos.lyapunov_batch(pk[:, None], [a[0]], [a[1]], transient=0, periods=200, batches=2)[
        "exponents"
    ][:, 0]
    Q, logs = np.eye(2), np.zeros(2)
    for _ in range(200):
        np.testing.assert_allclose(
            chaos.monodromy(prm, *a)["matrix"], monodromy_generic(*a), rtol=1e-12, atol=1e-12
        )
        Q, R = np.linalg.qr(monodromy_generic(*a) @ Q)
        logs += np.log(np.abs(np.diag(R)))
        a = reduced.poincare_map(prm, *a, 1)[-1]
    np.testing.assert_allclose(ours, logs / 200, rtol=0, atol=1e-10)


def test_kaplan_yorke_paper_values_fig11():
    # Paper: 1.54 (Fig 11a) and 1.17 (Fig 11c), frictionless, from p = 5, q = 0
    a = chaos.lyapunov(preset("fig11a"), 5.0, 0.0, transient=1000, periods=20000)
    c = chaos.lyapunov(preset("fig11c"), 5.0, 0.0, transient=1000, periods=20000)
    assert a.kaplan_yorke == pytest.approx(1.54, abs=0.05)
    assert c.kaplan_yorke == pytest.approx(1.17, abs=0.02)
    assert a.stderr.max() < 0.05 and c.stderr.max() < 0.05


def test_kaplan_yorke_conventions():
    assert chaos.kaplan_yorke([-0.1, -0.5]) == 0.0
    assert chaos.kaplan_yorke([0.2, -0.4]) == pytest.approx(1.5)
    assert chaos.kaplan_yorke([0.0, -1.0]) == 1.0
    assert chaos.kaplan_yorke([0.1, 0.05]) == 2.0
    assert math.isnan(chaos.kaplan_yorke([math.nan, 1.0]))


def test_classify_synthetic_orbits():
    k = np.arange(100)
    fixed = np.tile([[0.3, -0.2]], (100, 1))
    assert chaos.classify(fixed).kind == "fixed point"
    cyc = np.column_stack([np.cos(2 * np.pi * k / 3), np.sin(2 * np.pi * k / 3)])
    assert chaos.classify(cyc).period == 3
    cyc16 = np.column_stack([np.cos(2 * np.pi * k / 16), k % 16])
    assert chaos.classify(cyc16).period == 16
    g = (math.sqrt(5) - 1) / 2
    qp = np.column_stack([np.cos(2 * np.pi * g * k), np.sin(2 * np.pi * g * k)])
    assert chaos.classify(qp, [1e-5, -1e-5]).kind == "quasiperiodic"
    rng = np.random.default_rng(0)
    assert chaos.classify(rng.normal(size=(100, 2)), [0.5, -1.0]).kind == "chaotic"
    assert chaos.classify(np.full((100, 2), np.nan)).kind == "escape"


def test_fig9_symmetry_loss_near_0_765_then_period_doubling():
    od = charts.orbit_diagram(
        preset("fig9"), ("mu", 0.755, 0.775, 21), transient=600, keep=40, lyap_periods=0
    )
    onset = od["values"][np.argmax(od["asymmetry"] > 1e-6)]
    assert 0.762 <= onset <= 0.768
    assert (od["regime"] == 1).all()  # still a fixed point on both sides
    # period doubling further on: 1 -> 2 -> 4
    codes = [
        chaos.classify(
            reduced.poincare_map(preset("fig9").replace(mu=m), 0.5, 0, 3000)[-40:]
        ).period
        for m in (0.79, 0.806, 0.811)
    ]
    assert codes == [1, 2, 4]


def test_fig10_regularity_window_and_chaos():
    f = chaos.lyapunov(preset("fig10f"), 0.5, 0, transient=2000, periods=2000)  # mu = 0.83
    g = chaos.lyapunov(preset("fig10g"), 0.5, 0, transient=2000, periods=2000)  # mu = 0.89
    assert f.exponents[0] < -0.05
    assert g.exponents[0] > 0.5


def test_chart_workers_do_not_change_numbers_and_resume(
    tmp_path, monkeypatch, interrupt_second_chunk
):
    args = ("lyapunov", preset("fig8"), ("mu", 0.78, 0.9, 9), ("nu1", 0.3, 0.4, 8))
    kw = dict(transient=200, periods=200)
    one = charts.chart(*args, out=str(tmp_path / "one.npz"), workers=1, **kw)
    two = charts.chart(*args, out=str(tmp_path / "two.npz"), workers=2, **kw)
    assert np.array_equal(one["L1"], two["L1"], equal_nan=True)
    assert np.array_equal(one["L2"], two["L2"], equal_nan=True)
    # interrupt after the first chunk, then resume: same numbers, finished chunk reused
    out = str(tmp_path / "three.npz")
    real = charts._chunk_work
    with interrupt_second_chunk(), pytest.raises(KeyboardInterrupt):
        charts.chart(*args, out=out, workers=1, **kw)
    assert not os.path.exists(out)
    assert len([f for f in os.listdir(out + ".parts") if f.startswith("chunk")]) == 1
    seen = []
    monkeypatch.setattr(charts, "_chunk_work", lambda t: seen.append(1) or real(t))
    three = charts.chart(*args, out=out, workers=1, **kw)
    assert len(seen) == 2  # 72 points = 3 chunks of 32; one was done before the interrupt
    assert np.array_equal(one["L1"], three["L1"], equal_nan=True)
    assert not os.path.exists(out + ".parts")
    with pytest.raises(ValueError, match="other arguments"):
        other = out[:-4] + "-other.npz"
        os.makedirs(other + ".parts")
        with open(other + ".parts/manifest.json", "w") as f:
            json.dump({"digest": "0"}, f)
        charts.chart(*args, out=other, workers=1, **kw)


def test_chart_escape_is_its_own_category(tmp_path):
    prm = preset("fig5a")
    res = charts.chart(
        "regime",
        prm,
        ("s", 0.0, 0.02, 3),
        ("nu1", 0.35, 0.36, 2),
        out=str(tmp_path / "r.npz"),
        p0=0.1,
        q0=0.1,
        transient=300,
        periods=50,
        workers=1,
    )
    assert res["escaped"][:, 0].all()  # s = 0: unbounded
    assert (res["regime"][:, 0] == chaos.REGIMES["escape"]).all()
    assert not res["escaped"][:, 1:].any()
    assert np.isnan(res["L1"][:, 0]).all() and np.isfinite(res["L1"][:, 1:]).all()
    png = tmp_path / "r.png"
    charts.plot_chart(res, kind="regime", x_name="s", y_name="nu1", path=str(png))
    assert png.stat().st_size > 1000


def test_chart_into_strong_friction_has_no_false_escapes(tmp_path):
    # up to nu1 = nu3 = 30 the attractor stays a fixed point; with 64 steps these points
    # blew up and were charted as escapes.  The grid's step count is stored.
    res = charts.chart(
        "regime",
        preset("fig10a"),
        ("nu1", 0.35, 30.0, 3),
        ("nu3", 0.1, 30.0, 2),
        out=str(tmp_path / "f.npz"),
        transient=100,
        periods=50,
        workers=1,
    )
    assert (res["regime"] == 1).all() and not res["escaped"].any()
    # the fixed point's exponent is the log of the monodromy's larger multiplier there
    strong = preset("fig10a").replace(nu1=30.0, nu3=30.0)
    m = chaos.monodromy(strong, *reduced.poincare_map(strong, 0.5, 0.0, 150)[-1])
    assert res["L1"][1, 2] == pytest.approx(math.log(abs(m["multipliers"][0])), rel=1e-9)
    with np.load(tmp_path / "f.npz") as z:
        assert json.loads(str(z["meta_json"]))["steps"] == 2432


def test_instability_chart_fig4_needs_friction(tmp_path):
    res = charts.chart(
        "instability",
        preset("fig4"),
        ("nu1", 0.0, 0.6, 7),
        ("mu", 0.6, 0.95, 8),
        out=str(tmp_path / "i.npz"),
        workers=2,
    )
    assert not res["unstable"][:, 0].any()  # nu1 = 0: z = const, no parametric growth
    assert res["unstable"].any()
    assert res["multiplier_abs"][0, 0, 0] == pytest.approx(1.0, abs=1e-9)
    # nu1 = 0 has a multiplier of exactly 1 in theory; rounding (1 + 2e-16 at Fig 4's
    # mu = 0.4523, nu3 = 0.1) must not make it unstable
    for mu in np.linspace(0.3, 0.99, 300):
        m = chaos.monodromy(preset("fig4").replace(mu=float(mu), nu1=0.0), eq24=True)
        assert abs(abs(m["multipliers"][0]) - 1.0) < 1e-12 and not m["unstable"]


def test_cli_lyapunov_and_monodromy_keys(capsys):
    assert (
        main(
            [
                "lyapunov",
                "--preset",
                "fig13b",
                "--p0",
                "0.5",
                "--transient",
                "200",
                "--periods",
                "500",
                "--json",
            ]
        )
        == 0
    )
    js = json.loads(capsys.readouterr().out)
    for k in ("exponents", "stderr", "kaplan_yorke", "regime", "final_state"):
        assert k in js
    assert len(js["exponents"]) == 2 and len(js["stderr"]) == 2 and js["regime"] == "chaotic"
    assert js["steps"] == 64
    assert main(["monodromy", "--preset", "fig5a", "--json"]) == 0
    js = json.loads(capsys.readouterr().out)
    assert len(js["matrix"]) == 2 and js["unstable"] is True and len(js["multipliers"]) == 2
    assert main(["monodromy", "--preset", "fig10a", "--nu1", "30", "--nu3", "30", "--json"]) == 0
    js = json.loads(capsys.readouterr().out)  # strong friction: finite, stable, more steps
    assert js["steps"] == 2432 and js["unstable"] is False and js["multipliers_abs"][0] > 0


def test_cli_chart_and_orbit_diagram_write_files(tmp_path, capsys):
    out, png = tmp_path / "c.npz", tmp_path / "c.png"
    assert (
        main(
            [
                "chart",
                "--kind",
                "regime",
                "--preset",
                "fig8",
                "--x",
                "mu:0.8:0.9:4",
                "--y",
                "nu1:0.3:0.4:3",
                "--transient",
                "100",
                "--periods",
                "50",
                "--out",
                str(out),
                "--png",
                str(png),
                "--workers",
                "1",
                "--json",
            ]
        )
        == 0
    )
    assert out.exists() and png.exists()
    od, odpng = tmp_path / "o.npz", tmp_path / "o.png"
    assert (
        main(
            [
                "orbit-diagram",
                "--preset",
                "fig9",
                "--vary",
                "mu:0.8:0.82:3",
                "--transient",
                "100",
                "--keep",
                "10",
                "--lyap-periods",
                "50",
                "--out",
                str(od),
                "--png",
                str(odpng),
                "--json",
            ]
        )
        == 0
    )
    assert od.exists() and odpng.exists()
    capsys.readouterr()
    assert (
        main(
            [
                "chart",
                "--kind",
                "lyapunov",
                "--x",
                "mu:0.8:1.2:4",
                "--y",
                "nu1:0:1:2",
                "--out",
                str(tmp_path / "bad.npz"),
            ]
        )
        == 2
    )
    assert "--x" in capsys.readouterr().err
    assert not (tmp_path / "bad.npz").exists() and not (tmp_path / "bad.npz.parts").exists()


# --- issue 14: correctness fixes ---------------------------------------------------------


def test_kaplan_yorke_follows_the_definition_and_never_exceeds_two():
    # sorted first; D = n = 2 once the sum of all exponents is non-negative
    assert chaos.kaplan_yorke([-0.1, 0.5]) == 2.0
    assert chaos.kaplan_yorke([-0.4, 0.2]) == pytest.approx(1.5)  # order does not matter
    assert chaos.kaplan_yorke([0.3, -0.3]) == 2.0  # partial sum exactly 0: j = 2
    rng = np.random.default_rng(14)
    for L in rng.normal(scale=1.0, size=(2000, 2)):
        d = chaos.kaplan_yorke(L)
        assert 0.0 <= d <= 2.0
        a, b = sorted(L, reverse=True)
        if a >= 0 > a + b:
            assert d == pytest.approx(1 + a / abs(b))


def test_lyapunov_exponents_descending_over_a_short_run():
    # mu = 0.999999 from rest, 10 periods: the kernel's first Gram-Schmidt column carried
    # -0.00635 and the second 0.078 (dimension 13.3 was printed)
    r = chaos.lyapunov(SleighParams(mu=0.999999), 0.0, 0.0, transient=0, periods=10)
    assert r.exponents[0] >= r.exponents[1]
    # the larger one, now first: the map differentiated numerically along the same orbit
    ref = np.sort(_map_jacobian_exponents(SleighParams(mu=0.999999), 0.0, 0.0, 0, 10))[::-1]
    np.testing.assert_allclose(r.exponents, ref, rtol=1e-6)
    assert r.exponents[0] == pytest.approx(0.0781, abs=1e-3)
    assert 1.0 <= r.kaplan_yorke <= 2.0
    assert (r.history[:, 0] >= r.history[:, 1]).all()
    # the stderr follows its exponent: the batch engine returns the same pairs, sorted
    b = chaos.lyapunov_batch(
        kernels.pack(SleighParams(mu=0.999999))[:, None], [0.0], [0.0], transient=0, periods=10
    )
    np.testing.assert_array_equal(b["exponents"][:, 0], r.exponents)
    np.testing.assert_array_equal(b["stderr"][:, 0], r.stderr)


def test_classify_never_calls_two_negative_exponents_chaotic():
    prm = SleighParams(mu=0.999999)
    r = chaos.lyapunov(prm, 0.0, 0.0, transient=1000, periods=1000)
    assert (r.exponents < 0).all()  # about -0.0025 and -0.0038
    tail = reduced.poincare_map(prm, *r.final_state, 33)
    reg = chaos.classify(tail, r.exponents)
    assert reg.kind != "chaotic"
    assert reg.kind == "periodic" and reg.code == chaos.REGIMES["periodic"]
    # synthetic: an unresolved orbit with both exponents negative, in either order
    rng = np.random.default_rng(1)
    noise = rng.normal(size=(100, 2))
    assert chaos.classify(noise, [-0.01, -0.5]).kind == "periodic"
    assert chaos.classify(noise, [-0.5, 0.3]).kind == "chaotic"
    # NaN exponents are an escape, never a regime (even on a fixed point)
    assert chaos.classify(np.zeros((40, 2)), [math.nan, math.nan]).kind == "escape"


def test_non_finite_monodromy_and_exponents_are_errors_not_regimes(capsys):
    # an orbit that leaves the floating-point range within the period: no "stable"
    with pytest.raises(reduced.DivergenceError, match="no monodromy matrix"):
        chaos.monodromy(SleighParams(), 1e308, 0.0)
    assert main(["monodromy", "--p0", "1e308", "--json"]) == 1
    io = capsys.readouterr()
    assert io.out == "" and "error" in io.err and "stable" not in io.err
    assert len(io.err.strip().splitlines()) == 1
    # J = 1e-300 (the issue's --a 0 --s 0 --I0 1e-300, now below the I0 range: exit 2): the
    # orbit sits at rest but the tangent overflows -> in a batch an escape with
    # tangent_failed, never "fixed point"
    assert (
        main(
            [
                "lyapunov",
                "--a",
                "0",
                "--s",
                "0",
                "--I0",
                "1e-300",
                "--transient",
                "10",
                "--periods",
                "10",
                "--json",
            ]
        )
        == 2
    )
    io = capsys.readouterr()
    assert io.out == "" and "--I0" in io.err and "fixed point" not in io.err
    prm = kernels.pack(SleighParams(a=0.0, s=0.0))
    prm[kernels.I0] = prm[kernels.J] = 1e-300
    b = chaos.lyapunov_batch(prm[:, None], [0.0], [0.0], transient=10, periods=10)
    assert not b["alive"][0] and b["tangent_failed"][0] and np.isnan(b["exponents"]).all()
    assert (b["p"][0], b["q"][0]) == (0.0, 0.0)  # the orbit itself stayed at rest
    assert not chaos.monodromy_batch(prm[:, None], 0.0, 0.0)["finite"][0]


def test_instability_chart_marks_non_finite_matrices(tmp_path):
    # every point of a normal chart is finite; a non-finite one (reachable only outside the
    # parameter ranges now) is drawn blank with its own legend entry, never as stable
    res = charts.chart(
        "instability",
        preset("fig4"),
        ("nu1", 0.0, 0.6, 3),
        ("mu", 0.6, 0.9, 2),
        out=str(tmp_path / "i.npz"),
        workers=1,
    )
    assert res["finite"].all() and res["finite"].shape == (2, 3)
    res["multiplier_abs"][:, 0, 0] = np.nan
    res["finite"][0, 0] = False
    png = tmp_path / "i.png"
    charts.plot_chart(res, kind="instability", x_name="nu1", y_name="mu", path=str(png))
    assert png.stat().st_size > 1000


def test_start_spread_is_bounded_so_the_offsets_cannot_overflow(capsys):
    prm = preset("fig2")
    for bad in (1e308, 1.0000001e8, math.inf, -1.0):
        with pytest.raises(
            ValueError,
            match=r"^spread must be a finite number with "
            r"0 < R <= 1e\+08",
        ):
            chaos.lyapunov_ensemble(prm, starts=2, spread=bad, transient=0, periods=2)
    assert (
        main(
            [
                "lyapunov",
                "--starts",
                "2",
                "--start-spread",
                "1e308",
                "--transient",
                "0",
                "--periods",
                "2",
                "--json",
            ]
        )
        == 2
    )
    io = capsys.readouterr()
    assert io.out == "" and "Traceback" not in io.err
    assert io.err.count("\n") == 1 and "--start-spread" in io.err and "1e+08" in io.err
    r = chaos.lyapunov_ensemble(
        prm, starts=2, spread=1e8, origin="given", transient=0, periods=2
    )  # the upper end runs (its offset start escapes)
    assert r.starts == 2


def test_kaplan_yorke_and_identify_attractors_refuse_bad_shapes():
    for bad in ([], [0.5], [0.1, -0.2, -0.3]):
        with pytest.raises(ValueError, match=r"^exponents must be the two exponents"):
            chaos.kaplan_yorke(bad)
    assert chaos.kaplan_yorke([0.1, -0.2]) == 1.5
    tails = np.zeros((chaos.ATTRACTOR_TAIL, 2, 3))
    e, se, esc = np.zeros((2, 3)), np.zeros((2, 3)), np.zeros(3, bool)
    cases = [
        ((tails, e[:, :2], se, esc), r"^exponents must have shape \(2, 3\)"),
        ((tails, e, se[:, :2], esc), r"^stderr must have shape \(2, 3\)"),
        ((tails, e, se, esc[:2]), r"^escaped must have shape \(3,\)"),
        ((tails[:, :1], e, se, esc), r"^tails must have shape \(M, 2, B\)"),
    ]
    for args, match in cases:
        with pytest.raises(ValueError, match=match):
            chaos.identify_attractors(*args)
    with pytest.raises(ValueError, match=r"^codes must have shape \(3,\)"):
        chaos.identify_attractors(tails, e, se, esc, codes=np.zeros(2, int))


def test_result_files_with_regime_codes_name_them(tmp_path):
    from sleigh_mj.runtime import io as _io

    names = chaos.REGIME_NAMES
    assert names[-1] == "escape" and names[0] == "chaotic" and names[1] == "fixed point"
    assert names[5] == "period-5" and names[17] == "quasiperiodic" and names[18] == "periodic"
    out = tmp_path / "r.npz"
    charts.chart(
        "regime",
        preset("fig8"),
        ("mu", 0.8, 0.8, 1),
        ("nu1", 0.3, 0.3, 1),
        out=str(out),
        transient=0,
        periods=2,
        workers=1,
    )
    d = _io.load_npz(out)
    assert {int(k): v for k, v in json.loads(str(d["regime_names"])).items()} == names
    od = tmp_path / "o.npz"
    assert (
        main(
            [
                "orbit-diagram",
                "--vary",
                "mu:0.8:0.81:2",
                "--transient",
                "0",
                "--keep",
                "2",
                "--lyap-periods",
                "0",
                "--out",
                str(od),
                "--json",
            ]
        )
        == 0
    )
    d = _io.load_npz(od)
    assert "regime" in d and json.loads(str(d["regime_names"]))["-1"] == "escape"


# --- hostile input (moved from test_hostile_input.py) ---


def test_long_runs_keep_a_thinned_history_and_stream():
    """Row 5: the Lyapunov run keeps a thinned history (not one row a period) with the same
    numbers as the running sums; the momentum run's last point equals the full map's."""
    prm = preset("fig10g")
    r = chaos.lyapunov(prm, 0.5, 0.1, transient=20, periods=4000)
    assert len(r.periods_at) <= chaos.HISTORY_POINTS and r.periods_at[-1] == 4000
    assert np.array_equal(r.history[-1], r.exponents)
    # an independent run as long as a kept history point gives that running estimate (the
    # first kept point from 500 periods on that is a whole number of 10 batches: 820)
    i = next(k for k, n in enumerate(r.periods_at) if n >= 500 and n % 10 == 0)
    short = chaos.lyapunov(prm, 0.5, 0.1, transient=20, periods=int(r.periods_at[i]), batches=10)
    assert np.allclose(short.exponents, r.history[i], rtol=0, atol=1e-15)
    full = reduced.poincare_map(preset("fig2"), 0.0, 0.0, 500)
    assert np.array_equal(reduced.final_point(preset("fig2"), 0.0, 0.0, 500), full[-1])


# --- the convergence rule (lyapunov_verdicts) ------------------------------------------

#: An invariant curve near Fig 11b (the point scrutinize once took for its holding point):
#: p within +-0.07, q in 0-0.05, both exponents vanishing like 1/T.
QP_CURVE = dict(mu=0.26207, s=0.73743)


def test_a_quasi_periodic_curve_is_not_chaos_and_has_no_dimension():
    prm = preset("fig11b").replace(**QP_CURVE)
    r = chaos.lyapunov(prm, 5.0, 0.0, transient=2000, periods=5000)
    # the finite-time exponent is positive (0.0024 over 5000 periods), the old threshold's
    # "chaotic" (above 0.002); the rule reads the log sums' growth after the first quarter
    assert r.exponents[0] > chaos.ZERO_EXPONENT_TOL
    assert r.regime == "quasiperiodic" and r.converged
    assert abs(r.L1) <= chaos.VERDICT_Z * r.L1_stderr <= chaos.ZERO_RESOLUTION
    assert r.kaplan_yorke is None and "quasiperiodic" in r.kaplan_yorke_reason
    # from 8 starts too: no dimension, the reason given
    e = chaos.lyapunov_ensemble(prm, 5.0, 0.0, starts=8, transient=2000, periods=5000)
    assert e.regime == "quasiperiodic" and e.kaplan_yorke is None
    assert "quasiperiodic" in e.kaplan_yorke_reason


def test_a_single_runs_json_is_the_librarys_result_with_its_cycle_resolved(capsys):
    # Fig 10a contracts to a fixed point: the convergence rule says "periodic" (L1 < 0,
    # no cycle resolved by the rule), the result's kind resolves it from CLASSIFY_TAIL
    # points, and lyapunov --json prints LyapunovResult.to_dict(), number for number
    r = chaos.lyapunov(preset("fig10a"), 0.5, 0.0, transient=200, periods=200)
    assert r.regime == "periodic" and r.kind == "fixed point" and r.settled
    d = r.to_dict()
    assert d["regime"] == "fixed point" and d["converged"] and d["verdict_reason"] == "converged"
    assert d["params"] == preset("fig10a").as_dict() and d["steps"] == kernels.steps_for(
        preset("fig10a")
    )
    assert d["history"][-1] == [200, *r.history[-1]]
    argv = ["lyapunov", "--preset", "fig10a", "--p0", "0.5", "--transient", "200"]
    assert main([*argv, "--periods", "200", "--json"]) == 0
    js = json.loads(capsys.readouterr().out)
    assert set(js) == set(d) | {"mujoco_version"}
    assert js["exponents"] == r.exponents.tolist() and js["regime"] == "fixed point"
    # an escaped orbit is its own kind, and never settled
    e = chaos.lyapunov(preset("fig5a"), 0.1, 0.1, transient=0, periods=200)
    assert e.escaped and e.kind == "escape" and not e.settled


def test_a_chaotic_attractor_stays_chaotic_with_its_dimension():
    r = chaos.lyapunov(preset("fig11c"), 5.0, 0.0, transient=1000, periods=2000)
    assert r.regime == "chaotic" and r.converged and r.checked_periods == 2000
    assert r.kaplan_yorke == pytest.approx(1.165, abs=0.01) and r.kaplan_yorke_reason == ""
    assert r.L1 == pytest.approx(r.exponents[0], abs=3 * r.stderr[0] + 0.02)


def test_a_small_exponent_is_checked_over_4T_and_at_half_the_step():
    # Fig 11b's mu 0.29, s 0.74 from (5, 0): L1 near 0.02 (an independent RK4 reads 0.024;
    # chaos.lyapunov gave 0.016 at 64 steps over 40000 periods, 0.020 at 256)
    prm = preset("fig11b").replace(mu=0.29, s=0.74)
    r = chaos.lyapunov_verdicts(kernels.pack(prm)[:, None], 5.0, 0.0, transient=1000, periods=1000)
    assert r["checked_periods"][0] == 4000 and r["half_step"][0]
    assert r["verdict"][0] == chaos.REGIMES["chaotic"] and r["converged"][0]
    assert 0.015 < r["L1"][0] < 0.03 and r["L1_stderr"][0] < r["L1"][0] / 3
    # the error carries the step's difference (the half-step run redone here, from where the
    # first run ended): above the run's own error, by the difference in quadrature
    c = chaos.lyapunov_batch(
        kernels.pack(prm)[:, None], r["p"], r["q"], transient=50, periods=3000, steps=2 * r["steps"]
    )
    assert r["L1"][0] == c["L1_whole"][0] and r["L1_stderr"][0] > c["L1_whole_stderr"][0]
    # a shorter run does not resolve it from zero: undecided, with the reason
    s = chaos.lyapunov_verdicts(kernels.pack(prm)[:, None], 5.0, 0.0, transient=1000, periods=200)
    assert s["verdict"][0] == chaos.REGIMES["undecided"] and not s["converged"][0]
    assert s["reason"][0] in (2, 3) and np.isnan(s["kaplan_yorke"][0])


def test_a_run_too_short_for_the_rule_is_undecided_not_a_guess():
    r = chaos.lyapunov(preset("fig11c"), 5.0, 0.0, transient=100, periods=5, batches=5)
    assert r.regime == "undecided" and "too short" in r.reason and r.kaplan_yorke is None


def test_the_rule_reads_the_intercept_of_L1_against_1_over_T():
    # blocks whose log sums stay bounded (an invariant curve) and blocks that grow linearly
    # (chaos, 0.3 a period with unit noise), built by hand: the first is zero, the second
    # chaotic, a third decaying like 5/T plus 0.3 chaotic but unsettled in its first quarter
    rng = np.random.default_rng(0)
    at = np.arange(1, 17) * 250.0
    bounded = 5.0 + 2.0 * np.sin(at / 97.0)
    chaotic = 0.3 * at + np.cumsum(rng.normal(0, np.sqrt(250.0), 16))
    # and a third that is still until T/4, then grows at 0.3: not yet settled, so pending
    late = np.where(at <= 1000, 0.0, 0.3 * (at - 1000))
    out = chaos.exponents._blocks_verdict(
        np.column_stack([bounded, chaotic, late + np.cumsum(rng.normal(0, 1, 16))]),
        at,
        np.array([True, True, True]),
    )
    U = chaos.REGIMES["undecided"]
    assert out["verdict"].tolist() == [chaos.REGIMES["quasiperiodic"], chaos.REGIMES["chaotic"], U]
    assert out["reason"][2] == 1 and out["L1"][2] > 0.25 and not out["converged"][2]
    assert abs(out["L1"][0]) < 1e-3
    assert abs(out["L1"][1] - 0.3) <= 3 * out["L1_stderr"][1] < 0.1
    # the first quarter's L1 is 5/1000 = 0.005 above the intercept: the 1/T signature
    assert out["L1_early"][0] > out["L1"][0]


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda P: chaos.lyapunov(P, math.nan, 0.0, periods=20), "p0 must be a finite number"),
        (lambda P: chaos.lyapunov(P, 0.5, math.inf, periods=20), "q0 must be a finite number"),
        (
            lambda P: chaos.lyapunov_ensemble(P, 0.5, 0.0, starts=2.5, periods=20),
            "starts must be an integer >= 1, got 2.5",
        ),
        (
            lambda P: chaos.lyapunov_ensemble(P, 0.5, 0.0, starts=2, seed=1.5, periods=20),
            "seed must be an integer >= 0, got 1.5",
        ),
        (
            lambda P: chaos.lyapunov_ensemble(P, math.nan, 0.0, starts=2, periods=20),
            "p0 must be a finite number",
        ),
        (
            lambda P: chaos.eq24_params(np.zeros(3)),
            r"prms must be packed parameters of shape \(9,\)",
        ),
    ],
)
def test_the_library_refuses_bad_starts_and_counts_naming_the_argument(call, match):
    # a NaN start is no orbit (it gave NaN exponents silently), a count of 2.5 is no count
    # (it ran 2); each is an ArgumentError (a ValueError) naming the Python argument
    with pytest.raises(ValueError, match=match):
        call(preset("fig10g"))
