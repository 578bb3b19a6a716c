"""Independent symbolic derivation of the reduced equations (sympy).

Starts only from the paper's kinetic energy (eq 1), Rayleigh function (eq 2), the
constraint ``u2 = 0`` and the Lagrange equations in quasi-velocities (eq 3), and
derives in turn

* the momenta (eq 4) and the equations of motion (eq 5), with the linear
  relations (eq 6);
* with ``xi_p = s``, ``eta_p = eps*sin(Omega*t)`` and the normalisation
  ``m = 1, tau = Omega*t``: the reduced system (eqs 7-8);
* with ``q = z - p*mu*eps*sin(tau)``: the ``z`` form (eq 12);
* from the second Lagrange equation: the reaction force (eq 10a);
* under the averaging approximations of Section 2 (``eps**2`` neglected in the
  denominator, ``p`` constant over a period): eqs 14-18.

Each step is compared with the paper's printed equation and with the package's
numerical right-hand side.  Comparisons never rely on ``simplify``: expressions
are evaluated exactly at random rational points (``sin``/``cos`` replaced by a
rational point of the unit circle), which proves an identity of rational
functions with overwhelming probability in milliseconds; the numerical check
lambdifies the derived expressions at random admissible parameters.
"""

from __future__ import annotations

import random

import numpy as np
import sympy as sp

__all__ = ["derive", "check", "latex"]

t = sp.Symbol("t", real=True)
tau = sp.Symbol("tau", real=True)
m0, mp, J0, a, c1, c2, c3, lam = sp.symbols("m_0 m_p J_0 a c_1 c_2 c_3 lambda", real=True)
u1, u2, om = sp.symbols("u_1 u_2 omega", real=True)
m, mu, I0, s, eps, Om, nu1, nu3 = sp.symbols("m mu I_0 s varepsilon Omega nu_1 nu_3", real=True)
p, q, z, u, w, wdot = sp.symbols("p q z u w wdot", real=True)
Sn, Cs = sp.symbols("S C", real=True)  # sin(tau), cos(tau)
xi = sp.Function("xi_p")(t)
eta = sp.Function("eta_p")(t)
U1, Om_t = sp.Function("u_1")(t), sp.Function("omega")(t)

D = a - mu * a + mu * s
J = I0 + a**2 + mu * (s**2 - a**2)
#: D and J as opaque symbols, for Section 2 (whose algebra never needs their insides)
Dq, Jq = sp.symbols("D J", real=True)


def kinetic_energy(u1_=u1, u2_=u2, om_=om):
    """Eq 1."""
    return (
        sp.Rational(1, 2) * m0 * u1_**2
        + sp.Rational(1, 2) * m0 * (u2_ + a * om_) ** 2
        + sp.Rational(1, 2) * J0 * om_**2
        + sp.Rational(1, 2) * mp * (u1_ + xi.diff(t) - eta * om_) ** 2
        + sp.Rational(1, 2) * mp * (u2_ + eta.diff(t) + xi * om_) ** 2
    )


def rayleigh():
    """Eq 2."""
    return sp.Rational(1, 2) * (c1 * u1**2 + c2 * u2**2 + c3 * om**2)


def derive(*, literal_nu: bool = False) -> dict:
    """Carry out the derivation; returns the derived expressions by name.

    ``nu1 = c1/(m*Omega)`` and ``nu3 = c3/(m*Omega)`` make eq 7 free of ``Omega``;
    with ``literal_nu=True`` the paper's definitions ``nu1 = c1/m``, ``nu3 = c3/m``
    are used instead (then eq 7 holds only for ``Omega = 1``, the units of the paper).

    Parameters
    ----------
    literal_nu : bool
        Use the paper's definitions of ``nu1`` and ``nu3``.

    Returns
    -------
    dict
        SymPy expressions: ``T`` (kinetic energy), ``R`` (Rayleigh function), ``P``,
        ``M`` (eq 4's momenta at ``u2 = 0``), ``Pdot``, ``Mdot`` (eq 3), ``lambda`` (the
        multiplier, from eq 3's second equation), ``p``, ``q`` (the dimensionless
        momenta), ``pdot``, ``qdot`` (eq 7), ``F`` (the reaction, eq 10a), ``uw`` (eq 8
        solved for ``u, w``: a dict) and ``zdot`` (eq 12).
    """
    T = kinetic_energy()
    R = rayleigh()
    at0 = {u2: 0}
    # eq 4: momenta at u2 = 0
    P = sp.expand(T.diff(u1).subs(at0))
    M = sp.expand(T.diff(om).subs(at0))
    # eq 3 (first and third) at u2 = 0: dP/dt and dM/dt
    Pdot = sp.expand((om * T.diff(u2) - R.diff(u1)).subs(at0))
    Mdot = sp.expand((u2 * T.diff(u1) - u1 * T.diff(u2) - R.diff(om)).subs(at0))
    # second of eq 3 gives lambda: d/dt(dT/du2) + omega*dT/du1 + dR/du2, along u2 = 0
    Tt = kinetic_energy(U1, 0, Om_t)
    dTdu2 = sp.expand(T.diff(u2).subs(at0).subs({u1: U1, om: Om_t}))
    lam_expr = sp.expand(
        dTdu2.diff(t)
        + (Om_t * T.diff(u1)).subs(at0).subs({u1: U1, om: Om_t})
        + R.diff(u2).subs(at0)
    )
    del Tt
    # substitution xi = s, eta = eps sin(Omega t); m0 = (1-mu) m, mp = mu m, J0 = I0 m
    drive = {xi: s, eta: eps * sp.sin(Om * t)}
    f = 1 if literal_nu else Om
    masses = {m0: (1 - mu) * m, mp: mu * m, J0: I0 * m, c1: nu1 * m * f, c3: nu3 * m * f}

    def norm(expr, scale):
        e = expr.subs(drive).doit().subs(masses)
        e = e.subs({U1: Om * u, Om_t: Om * w}).subs({u1: Om * u, om: Om * w})
        e = e.subs(t, tau / Om)
        return sp.expand(e / scale)

    p_expr = norm(P, m * Om)
    q_expr = norm(M, m * Om)
    # dP/dt = m Omega^2 dp/dtau
    pdot = norm(Pdot, m * Om**2)
    qdot = norm(Mdot, m * Om**2)
    # lambda: du1/dt -> Omega^2 du/dtau, domega/dt -> Omega^2 dw/dtau
    lam_n = lam_expr.subs(drive).doit().subs(masses)
    lam_n = lam_n.subs(
        {sp.Derivative(U1, t): Om**2 * sp.Symbol("udot"), sp.Derivative(Om_t, t): Om**2 * wdot}
    )
    lam_n = lam_n.subs({U1: Om * u, Om_t: Om * w}).subs(t, tau / Om)
    F = sp.expand(lam_n / (m * Om**2))
    trig = {sp.sin(tau): Sn, sp.cos(tau): Cs}
    p_expr, q_expr, pdot, qdot, F = (e.subs(trig) for e in (p_expr, q_expr, pdot, qdot, F))
    # eq 8 solved for (u, w)
    sol = sp.solve([sp.Eq(p_expr, p), sp.Eq(q_expr, q)], [u, w], dict=True)[0]
    # eq 12: z = q + p mu eps sin(tau); dz/dtau = dq/dtau + d(p mu eps S)/dtau
    zdot = qdot + pdot * mu * eps * Sn + p * mu * eps * Cs
    return {
        "T": T,
        "R": R,
        "P": P,
        "M": M,
        "Pdot": Pdot,
        "Mdot": Mdot,
        "lambda": lam_expr,
        "p": p_expr,
        "q": q_expr,
        "pdot": pdot,
        "qdot": qdot,
        "F": F,
        "uw": sol,
        "zdot": zdot,
    }


# --- the paper's printed equations --------------------------------------------------


def printed(D=D, J=J) -> dict:
    """The paper's equations as printed (eqs 4, 5, 7, 8, 10a, 12, 15-18), with ``D``, ``J``
    given (expressions by default, or symbols)."""
    xid, etad = xi.diff(t), eta.diff(t)
    mm = m0 + mp
    muu = mp / mm
    return {
        "eq4_P": m0 * u1 + mp * (u1 + xid - eta * om),
        "eq4_M": (m0 * a**2 + J0 + mp * (xi**2 + eta**2)) * om
        - mp * u1 * eta
        + mp * (xi * etad - xid * eta),
        "eq5_Pdot": mm * (a * om + muu * (etad + (xi - a) * om)) * om - c1 * u1,
        "eq5_Mdot": -mm * (a * om + muu * (etad + (xi - a) * om)) * u1 - c3 * om,
        "eq7_pdot": (D * w + mu * eps * Cs) * w - nu1 * u,
        "eq7_qdot": -(D * w + mu * eps * Cs) * u - nu3 * w,
        "eq8_1": u - w * mu * eps * Sn - p,
        "eq8_2": -u * mu * eps * Sn + (J + mu * eps**2 * Sn**2) * w - (q - mu * s * eps * Cs),
        "eq10a_F": u * w - eps * mu * (1 + w**2) * Sn + D * wdot,
        "eq12_pdot": (D * w + mu * eps * Cs) * w - nu1 * u,
        "eq12_zdot": -(D * p + nu3) * w - nu1 * u * mu * eps * Sn,
        "eq12_w": (z - mu * s * eps * Cs) / (J + mu * (1 - mu) * eps**2 * Sn**2),
        "eq15_z": mu
        * eps
        * ((D * p + nu3) ** 2 * s + nu1 * p * J**2)
        / (J**2 + (D * p + nu3) ** 2)
        * Cs
        + mu * eps * J * (D * p + nu3) * (s - nu1 * p) / (J**2 + (D * p + nu3) ** 2) * Sn,
        "eq17_w2": sp.Rational(1, 2)
        * mu**2
        * eps**2
        * (s - nu1 * p) ** 2
        / (J**2 + (D * p + nu3) ** 2),
        "eq17_u": p
        + sp.Rational(1, 2)
        * mu**2
        * eps**2
        * (D * p + nu3)
        * (s - nu1 * p)
        / (J**2 + (D * p + nu3) ** 2),
        "eq17_wcos": sp.Rational(1, 2) * mu * eps * J * (nu1 * p - s) / (J**2 + (D * p + nu3) ** 2),
        "eq18_pdot": -nu1 * p
        + sp.Rational(1, 2)
        * mu**2
        * eps**2
        * (s - nu1 * p)
        * (D * s - J - (2 * D * p + nu3) * nu1)
        / (J**2 + (D * p + nu3) ** 2),
    }


# --- comparisons ---------------------------------------------------------------------


def _rational_point(rng, names):
    """Random rationals for ``names``; S, C on the unit circle; mu in (0, 1)."""
    vals = {}
    for n in names:
        vals[n] = sp.Rational(rng.randint(1, 97), rng.randint(2, 53))
    k = sp.Rational(rng.randint(-40, 40), rng.randint(1, 30))
    vals[Sn], vals[Cs] = 2 * k / (1 + k**2), (1 - k**2) / (1 + k**2)
    if mu in vals:
        vals[mu] = sp.Rational(rng.randint(1, 98), 99)
    return vals


def _zero_at_points(expr, n=6, seed=1) -> bool:
    """True if ``expr`` vanishes exactly at ``n`` random rational points."""
    rng = random.Random(seed)
    expr = sp.sympify(expr)
    syms = sorted(expr.free_symbols - {Sn, Cs}, key=str)
    for _ in range(n):
        v = expr.subs(_rational_point(rng, syms))
        if sp.nsimplify(sp.together(v)) != 0:
            return False
    return True


def _functions_zero(expr, n=6, seed=2) -> bool:
    """Identity in t of expressions with xi_p(t), eta_p(t) and derivatives: replace each by
    an independent random rational (valid since they enter polynomially)."""
    rng = random.Random(seed)
    derivs = sorted(expr.atoms(sp.Derivative), key=str)
    funcs = [xi, eta]
    for _ in range(n):
        e = expr
        for d in derivs:
            e = e.subs(d, sp.Rational(rng.randint(-50, 50), rng.randint(1, 20)))
        for f in funcs:
            e = e.subs(f, sp.Rational(rng.randint(-50, 50), rng.randint(1, 20)))
        syms = sorted(e.free_symbols, key=str)
        e = e.subs({x: sp.Rational(rng.randint(1, 60), rng.randint(1, 20)) for x in syms})
        if sp.nsimplify(sp.together(e)) != 0:
            return False
    return True


def _averaging(deriv, pr):
    """Eqs 14-18 under the paper's approximations; returns (ok, notes, derived eq 18)."""
    notes = []
    D, J = Dq, Jq  # the paper's names
    pr = printed(Dq, Jq)
    # eq 14: w = (z - mu s eps C)/J, u = p + mu eps S w/J-form, in eq 12's second line
    w14 = (z - mu * s * eps * Cs) / J
    u14 = p + mu * eps * Sn * w14
    zdot14 = -(D * p + nu3) * w14 - nu1 * u14 * mu * eps * Sn
    # eq 14 as printed: the explicit eps**2 term (nu1*mu**2*eps**2*S**2*w) dropped
    zdot14_lin = sp.Add(
        *[tm for tm in sp.Add.make_args(sp.expand(zdot14)) if sp.degree(tm, eps) < 2]
    )
    printed14 = (D * p + nu3) / J * (-z + mu * s * eps * Cs) - nu1 * p * mu * eps * Sn
    ok14 = _zero_at_points(zdot14_lin - printed14)
    if not ok14:
        notes.append("eq 14 differs from the first-order expansion of eq 12")
    # periodic solution of eq 14 with p constant: z = A cos + B sin
    A, B = sp.symbols("A B")
    zt = A * sp.cos(tau) + B * sp.sin(tau)
    res = sp.expand(zt.diff(tau) - printed14.subs({Cs: sp.cos(tau), Sn: sp.sin(tau), z: zt}))
    eqs = [res.coeff(sp.cos(tau)), res.coeff(sp.sin(tau))]
    solAB = sp.solve(eqs, [A, B], dict=True)[0]
    z15 = solAB[A] * Cs + solAB[B] * Sn
    ok15 = _zero_at_points(z15 - pr["eq15_z"])
    if not ok15:
        notes.append(f"eq 15: derived z = {sp.simplify(z15)}")
    # averages over a period, eq 17: <C**i S**j> over a period, exactly
    w16 = (z15 - mu * s * eps * Cs) / J

    def avg(expr):
        poly = sp.Poly(sp.expand(expr), Cs, Sn)
        total = 0
        for (i, j), coef in poly.terms():
            if i % 2 == 0 and j % 2 == 0:
                total += coef * sp.factorial2(i - 1) * sp.factorial2(j - 1) / sp.factorial2(i + j)
        return total

    w2 = avg(w16**2)
    wcos = avg(w16 * Cs)
    ubar = p + mu * eps * avg(w16 * Sn)
    ok17 = all(
        _zero_at_points(x - y)
        for x, y in ((w2, pr["eq17_w2"]), (wcos, pr["eq17_wcos"]), (ubar, pr["eq17_u"]))
    )
    if not ok17:
        notes.append("eq 17 averages differ from the printed ones")
    pdot18 = D * w2 + mu * eps * wcos - nu1 * ubar  # eq 13
    ok18 = _zero_at_points(pdot18 - pr["eq18_pdot"])
    if not ok18:
        notes.append(f"eq 18: derived dp/dtau = {sp.factor(pdot18)}")
    return ok14 and ok15 and ok17 and ok18, notes, pdot18


def _numeric(deriv, rng_seed=3, n=20) -> tuple[bool, list]:
    """Derived right-hand sides against the package's compiled ones at random points."""
    from ..params import SleighParams
    from . import model as reduced

    notes = []
    rng = np.random.default_rng(rng_seed)
    sol = deriv["uw"]
    pd = deriv["pdot"].subs(sol)
    qd = deriv["qdot"].subs(sol)
    zd = deriv["zdot"].subs(sol)
    args = (mu, I0, a, s, eps, nu1, nu3, p, q, Sn, Cs)
    fp, fq, fz = (sp.lambdify(args, e, "math") for e in (pd, qd, zd))
    worst = 0.0
    for _ in range(n):
        prm = SleighParams(
            mu=rng.uniform(0.05, 0.95),
            I0=rng.uniform(0.05, 2),
            a=rng.uniform(-1, 1),
            s=rng.uniform(-1, 3),
            eps=rng.uniform(0, 1.2),
            nu1=rng.uniform(0, 0.5),
            nu3=rng.uniform(0, 0.5),
        )
        th, pv, qv = rng.uniform(-4, 4), rng.uniform(-3, 3), rng.uniform(-3, 3)
        vals = prm.as_tuple() + (pv, qv, np.sin(th), np.cos(th))
        num = reduced.rhs_pq(th, [pv, qv], prm)
        zv = reduced.pq_to_z(th, pv, qv, prm)
        numz = reduced.rhs_z(th, [pv, zv], prm)
        got = np.array([fp(*vals), fq(*vals), fz(*vals)])
        ref = np.array([num[0], num[1], numz[1]])
        worst = max(worst, float(np.abs(got - ref).max() / max(1.0, np.abs(ref).max())))
    ok = worst < 1e-12
    if not ok:
        notes.append(f"derived right-hand side differs from reduced.rhs_pq/rhs_z by {worst:.2e}")
    return ok, notes


def check() -> dict:
    """Compare every derived step with the printed equation and with the package.

    Returns
    -------
    dict
        ``eq5_momenta`` (eqs 4-6), ``eq7_8_reduced``, ``eq12_z_form``,
        ``eq10a_reaction_force``, ``eq18_averaged`` (each bool) and ``notes``
        (list of str, one per mismatch, with the expression).
    """
    d = derive()
    pr = printed()
    notes = []
    ok4 = _functions_zero(d["P"] - pr["eq4_P"]) and _functions_zero(d["M"] - pr["eq4_M"])
    ok5 = _functions_zero(d["Pdot"] - pr["eq5_Pdot"]) and _functions_zero(
        d["Mdot"] - pr["eq5_Mdot"]
    )
    # eq 6 is eq 4 divided by m: P/m and M/m in terms of (u1, omega)
    mm = m0 + mp
    lhs1 = u1 + mp / mm * (xi.diff(t) - eta * om) - d["P"] / mm
    lhs2 = (
        ((m0 / mm) * a**2 + J0 / mm + mp / mm * (xi**2 + eta**2)) * om
        - mp / mm * eta * u1
        - (d["M"] / mm - mp / mm * (xi * eta.diff(t) - xi.diff(t) * eta))
    )
    ok6 = _functions_zero(lhs1) and _functions_zero(lhs2)
    if not ok4:
        notes.append(f"eq 4: derived P = {d['P']}, M = {d['M']}")
    if not ok5:
        notes.append(f"eq 5: derived dP/dt = {d['Pdot']}, dM/dt = {d['Mdot']}")
    if not ok6:
        notes.append("eq 6 does not follow from eq 4")
    # eqs 7-8
    ok7 = _zero_at_points(d["pdot"] - pr["eq7_pdot"]) and _zero_at_points(
        d["qdot"] - pr["eq7_qdot"]
    )
    ok8 = (
        _zero_at_points(d["p"] - p + pr["eq8_1"] * 0 - (d["p"] - p))
        and _zero_at_points((d["p"] - p) - pr["eq8_1"])
        and _zero_at_points((d["q"] - q) - pr["eq8_2"])
    )
    if not ok7:
        notes.append(f"eq 7: derived dp = {d['pdot']}, dq = {d['qdot']}")
    if not ok8:
        notes.append(f"eq 8: derived p = {d['p']}, q = {d['q']}")
    okn, nn = _numeric(d)
    notes += nn
    # eq 12: substitute q = z - p mu eps S and (u, w) from eq 8
    sol = d["uw"]
    zsub = {q: z - p * mu * eps * Sn}
    w_der = sol[w].subs(zsub)
    u_der = sol[u].subs(zsub)
    ok12 = _zero_at_points(w_der - pr["eq12_w"])
    ok12 &= _zero_at_points(u_der - (p + pr["eq12_w"] * mu * eps * Sn))
    ok12 &= _zero_at_points(
        d["zdot"].subs(sol).subs(zsub) - pr["eq12_zdot"].subs({w: w_der, u: u_der})
    )
    ok12 &= _zero_at_points(
        d["pdot"].subs(sol).subs(zsub) - pr["eq12_pdot"].subs({w: w_der, u: u_der})
    )
    if not ok12:
        notes.append("eq 12 does not follow from eqs 7-8 with q = z - p*mu*eps*sin(tau)")
    # eq 10a (the u-derivative drops out at u2 = 0 only if its coefficient vanishes)
    F = d["F"]
    udot = sp.Symbol("udot")
    okF = sp.expand(F).coeff(udot) == 0 and _zero_at_points(F - pr["eq10a_F"])
    if not okF:
        notes.append(f"eq 10a: derived F = {sp.collect(sp.expand(F), [wdot, udot])}")
    okav, nav, _ = _averaging(d, pr)
    notes += nav
    lit = derive(literal_nu=True)
    if not _zero_at_points((lit["pdot"] - pr["eq7_pdot"]).subs(Om, sp.Rational(3, 2))):
        if _zero_at_points((lit["pdot"] - pr["eq7_pdot"]).subs(Om, 1)):
            notes.append(
                "eq 7 holds with the paper's nu1 = c1/m, nu3 = c3/m only when "
                "Omega = 1; for general Omega the friction terms need nu1 = c1/(m*Omega), "
                "nu3 = c3/(m*Omega) (derived dp/dtau friction term: "
                f"{sp.expand(lit['pdot']).coeff(nu1)}*nu1)"
            )
    return {
        "eq5_momenta": bool(ok4 and ok5 and ok6),
        "eq7_8_reduced": bool(ok7 and ok8 and okn),
        "eq12_z_form": bool(ok12 and okn),
        "eq10a_reaction_force": bool(okF),
        "eq18_averaged": bool(okav),
        "notes": notes,
    }


def latex() -> str:
    """The derived equations in LaTeX, one per line, labelled with the paper's numbers.

    Returns
    -------
    str
        For each of eqs 4, 5, 7, 8, 10a, 12 and 18, a line ``% eq N`` and the equation.
    """
    d = derive()
    sol = d["uw"]
    pr = printed()
    _, _, pdot18 = _averaging(d, pr)
    rows = [
        ("4", r"P = " + sp.latex(sp.collect(d["P"], u1))),
        ("4", r"M = " + sp.latex(sp.collect(d["M"], om))),
        ("5", r"\dot P = " + sp.latex(sp.factor_terms(d["Pdot"]))),
        ("5", r"\dot M = " + sp.latex(sp.factor_terms(d["Mdot"]))),
        ("7", r"\dot p = " + sp.latex(sp.collect(d["pdot"], w))),
        ("7", r"\dot q = " + sp.latex(sp.collect(d["qdot"], [u, w]))),
        ("8", r"w = " + sp.latex(sp.factor(sol[w]))),
        ("8", r"u = " + sp.latex(sp.factor(sol[u]))),
        ("10a", r"F = " + sp.latex(sp.collect(d["F"], [wdot]))),
        (
            "12",
            r"\dot z = "
            + sp.latex(sp.collect(sp.expand(d["zdot"].subs(u, p + w * mu * eps * Sn)), [w, nu1]))
            + r",\quad u = p + w\mu\varepsilon S,\quad w = "
            + sp.latex(sp.factor(sol[w].subs({q: z - p * mu * eps * Sn}))),
        ),
        ("18", r"\dot p = " + sp.latex(sp.factor(pdot18))),
    ]
    return "\n".join(f"% eq {n}\n{r}" for n, r in rows)
