"""Symbolic derivation: every step against the paper's printed equation and the package."""

import json

import pytest
import sympy as sp

from sleigh_mj import derivation as dv
from sleigh_mj.cli import main


@pytest.mark.validation
def test_every_step_agrees_with_the_paper_and_the_package():
    out = dv.check()
    for k in (
        "eq5_momenta",
        "eq7_8_reduced",
        "eq12_z_form",
        "eq10a_reaction_force",
        "eq18_averaged",
    ):
        assert out[k] is True, (k, out["notes"])


def test_the_comparison_can_fail():
    # a wrong sign in eq 7 must be detected by the rational-point comparison
    d = dv.derive()
    pr = dv.printed()
    assert dv._zero_at_points(d["pdot"] - pr["eq7_pdot"])
    assert not dv._zero_at_points(d["pdot"] - pr["eq7_pdot"].subs(dv.nu1, -dv.nu1))
    # and a wrong reaction force (the w**2 term dropped) too
    wrong = pr["eq10a_F"] + dv.eps * dv.mu * dv.w**2 * dv.Sn
    assert not dv._zero_at_points(d["F"] - wrong)


@pytest.mark.validation
def test_normalisation_finding_is_reported():
    # the paper's nu1 = c1/m makes eq 7 hold only for Omega = 1
    notes = dv.check()["notes"]
    assert any("Omega = 1" in n for n in notes)
    lit = dv.derive(literal_nu=True)
    pr = dv.printed()
    assert dv._zero_at_points((lit["pdot"] - pr["eq7_pdot"]).subs(dv.Om, 1))
    assert not dv._zero_at_points((lit["pdot"] - pr["eq7_pdot"]).subs(dv.Om, sp.Rational(2)))


def test_momenta_are_derivatives_of_T():
    T = dv.kinetic_energy()
    P = T.diff(dv.u1).subs(dv.u2, 0)
    assert sp.expand(P - dv.derive()["P"]) == 0


@pytest.mark.validation
def test_cli_derive(capsys):
    assert main(["derive", "--check", "--json"]) == 0
    js = json.loads(capsys.readouterr().out)
    assert set(js) >= {
        "eq5_momenta",
        "eq7_8_reduced",
        "eq12_z_form",
        "eq10a_reaction_force",
        "eq18_averaged",
        "notes",
    }
    assert main(["derive", "--latex"]) == 0
    tex = capsys.readouterr().out
    assert "% eq 18" in tex and "\\dot p" in tex


def _eq18_numeric():
    """Eq 18 as derived here (eqs 13-17 under the paper's approximations), as a function
    ``f(p, SleighParams)``: the sympy result, not the package's formula."""
    _, _, pdot18 = dv._averaging(dv.derive(), dv.printed())
    f = sp.lambdify(
        (dv.p, dv.mu, dv.I0, dv.a, dv.s, dv.eps, dv.nu1, dv.nu3, dv.Dq, dv.Jq), pdot18, "math"
    )
    return lambda p, prm: f(p, *prm.as_tuple(), prm.D, prm.J)


@pytest.mark.validation
def test_averaged_rhs_is_the_derived_eq18():
    # averaging.averaged_rhs against the sympy-derived eq 18 at random points and
    # parameters (nu3 included): the same rational function, agreement to round-off
    # (measured 2e-16 relative to the terms' size); 1e-12 here
    import numpy as np

    from sleigh_mj import SleighParams, averaging

    f = _eq18_numeric()
    rng = np.random.default_rng(18)
    for _ in range(200):
        prm = SleighParams(
            mu=rng.uniform(0.05, 0.95),
            I0=rng.uniform(0.05, 2),
            a=rng.uniform(-1, 1),
            s=rng.uniform(-1, 3),
            eps=rng.uniform(0, 1.2),
            nu1=rng.uniform(0, 0.5),
            nu3=rng.uniform(0, 0.5),
        )
        p = rng.uniform(-5, 5)
        ref = f(p, prm)
        scale = abs(prm.nu1 * p) + prm.mu**2 * prm.eps**2 * (abs(prm.s) + 1) ** 2 + 1e-300
        assert abs(averaging.averaged_rhs(p, prm) - ref) <= 1e-12 * scale


@pytest.mark.validation
def test_integrated_eq18_against_scipy_on_the_derived_equation():
    # the compiled RK4 of eq 18 (its own copy of the formula) against scipy's DOP853 on the
    # sympy-derived right-hand side, from rest over 1000 periods: measured 1.6e-12 (Fig 2)
    # and 1.5e-10 (Fig 13b's fast early relaxation) relative; 1e-9 here (a 0.4 % change of
    # the forcing moves p by about 4e-3)
    import numpy as np
    from scipy.integrate import solve_ivp

    from sleigh_mj import averaging, preset

    f = _eq18_numeric()
    for name in ("fig2", "fig13b", "fig3"):
        prm = preset(name)
        tau = 2 * np.pi * np.array([10.0, 300.0, 1000.0])
        ours = averaging.integrate_averaged(prm, tau)
        ref = solve_ivp(
            lambda t, y: [f(y[0], prm)],
            (0, tau[-1]),
            [0.0],
            method="DOP853",
            t_eval=tau,
            rtol=1e-13,
            atol=1e-15,
        ).y[0]
        assert np.abs(ours - ref).max() <= 1e-9 * np.abs(ref).max(), (name, ours, ref)


def test_eq22_residual_is_the_neglected_terms_of_eq21():
    # at eq 22's root, eq 21 vanishes, so eq 18 (= eq 20 at nu3 = 0) is left with exactly the
    # terms eq 21 neglects: c*(-nu1*p*(D*s - J) - 2*D*nu1*p*(s - nu1*p))/(J**2 + D**2*p**2),
    # c = mu**2*eps**2/2 (at Fig 2 about 2.5e-4 of nu1*p).  Agreement to round-off: 1e-9
    from sleigh_mj import averaging, preset

    for name in ("fig2", "fig3"):
        prm = preset(name)
        assert prm.nu3 == 0
        p = averaging.steady_momentum(prm)
        D, J, s, nu1 = prm.D, prm.J, prm.s, prm.nu1
        c = 0.5 * prm.mu**2 * prm.eps**2
        neglected = (
            c * (-nu1 * p * (D * s - J) - 2 * D * nu1 * p * (s - nu1 * p)) / (J**2 + D**2 * p**2)
        )
        assert 1e-5 * nu1 * p < abs(neglected) < 1e-2 * nu1 * p
        assert averaging.averaged_rhs(p, prm) == pytest.approx(neglected, rel=1e-9)
