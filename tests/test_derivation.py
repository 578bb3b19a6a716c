"""Symbolic derivation: every step against the paper's printed equation and the package."""

import json

import sympy as sp

from sleigh_mj import derivation as dv
from sleigh_mj.cli import main


def test_every_step_agrees_with_the_paper_and_the_package():
    out = dv.check()
    for k in ("eq5_momenta", "eq7_8_reduced", "eq12_z_form", "eq10a_reaction_force",
              "eq18_averaged"):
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


def test_cli_derive(capsys):
    assert main(["derive", "--check", "--json"]) == 0
    js = json.loads(capsys.readouterr().out)
    assert set(js) >= {"eq5_momenta", "eq7_8_reduced", "eq12_z_form", "eq10a_reaction_force",
                       "eq18_averaged", "notes"}
    assert main(["derive", "--latex"]) == 0
    tex = capsys.readouterr().out
    assert "% eq 18" in tex and "\\dot p" in tex
