"""The claims of Figs 8-13 (:mod:`sleigh_mj.claims._chaos`) as tests over parameter points.

Each claim at its caption point gives the verdict of its row in ``sleigh-mj figures
--quick`` and a value within a stated tolerance of the quick figure's value (or of an
independent computation); where the claim can fail, a point where its outcome is the
opposite; and a batch of points gives each point's outcome alone, to the bit.
"""

import ast
import math
import os
import re

import numpy as np
import pytest

from sleigh_mj import claims, preset, reduced
from sleigh_mj.chaos import measures
from sleigh_mj.claims import _chaos as cc
from sleigh_mj.params import PARAM_NAMES, SleighParams

HERE = os.path.dirname(os.path.abspath(__file__))
ANALYSIS = os.path.join(HERE, os.pardir, os.pardir, "analysis")

BY_NAME = {d["name"]: d for d in cc.CLAIMS}

# claim -> (verdict of its row in `figures --quick`, the quick figure's value, tolerance).
# The quick values are the report's (fig10's exponents, fig11's dimensions, fig12's shares
# 2 % / 26 %, fig13's spread); the tolerances cover the tests' shorter runs: fig10's chaotic
# exponents over 1000 periods from one start (the quick ensemble's between-start error is
# 0.002-0.009), Fig 11a's dimension from one start (its per-start spread is 0.04 over 5000
# periods), Fig 12's 12 x 12 chart against 24 x 24.  Fig 10's symmetry ratios are checked
# against an independent computation below instead.
QUICK = {
    "fig08-regimes": ("reproduced", 0.998, 0.02),
    "fig09-symmetry-loss": ("reproduced", 0.7659, 0.001),  # half the diagram's step
    "fig09-cascade": ("reproduced", 0.8053, 0.001),
    "fig10a-regime": ("reproduced", -0.517, 0.005),
    "fig10b-regime": ("reproduced", -1.316, 0.005),
    "fig10c-regime": ("reproduced", -0.112, 0.005),
    "fig10d-regime": ("reproduced", 0.395, 0.03),
    "fig10e-regime": ("reproduced", 0.669, 0.03),
    "fig10f-regime": ("reproduced", -0.919, 0.005),
    "fig10g-regime": ("reproduced", 0.924, 0.03),
    "fig10h-regime": ("reproduced", 0.128, 0.03),
    "fig10i-regime": ("reproduced", 0.961, 0.03),
    "fig10d-symmetry": ("reproduced", None, None),
    "fig10e-symmetry": ("reproduced", None, None),
    "fig10g-symmetry": ("reproduced", None, None),
    "fig10h-symmetry": ("reproduced", None, None),
    "fig10i-symmetry": ("reproduced", None, None),
    "fig11a-ky": ("reproduced", 1.527, 0.05),
    # (5, 0) reaches a fixed point: no converged chaos, so no D_KY (NaN)
    "fig11b-ky": ("not reproduced", math.nan, 0.0),
    "fig11b-basins": ("not reproduced", 0.0, 0.0),  # no start still chaotic
    "fig11c-ky": ("reproduced", 1.165, 0.005),
    "fig12-friction": ("reproduced", 0.08, 0.05),
    "fig13-ky": ("reproduced", 0.037, 0.01),
}


def _starts(d, B=1, S=1, spread=0.05, seed=0):
    """(B, S, 2) starts: the claim's start (or (0, 0)), the others within ``spread``."""
    st = np.tile(np.array(d["start"] or (0.0, 0.0), float), (B, S, 1))
    if S > 1:
        st[:, 1:] += np.random.default_rng(seed).uniform(-spread, spread, (B, S - 1, 2))
    return st


def _run(name, prms, **kw):
    d = BY_NAME[name]
    return d["test"](list(prms), _starts(d, B=len(prms), **kw))


def _strings(path) -> tuple[set, set]:
    """The string constants of a script, and the constant heads of its f-strings."""
    with open(path) as f:
        tree = ast.parse(f.read())
    consts, heads = set(), set()
    for n in ast.walk(tree):
        if isinstance(n, ast.Constant) and isinstance(n.value, str):
            consts.add(n.value)
        elif isinstance(n, ast.JoinedStr) and n.values and isinstance(n.values[0], ast.Constant):
            heads.add(n.values[0].value)
    return consts, heads


def test_the_claims_are_valid_claims_with_the_reports_texts():
    built = [claims.Claim(**d) for d in cc.CLAIMS]
    names = [c.name for c in built]
    assert names == list(QUICK)
    assert len(set(names)) == len(names)
    scripts = {f[:5]: os.path.join(ANALYSIS, f) for f in os.listdir(ANALYSIS) if f[:3] == "fig"}
    for c in built:
        assert re.fullmatch(r"fig(0[89]|1[0-3])[a-i]?-[a-z]+(-[a-z]+)*", c.name), c.name
        assert c.name.startswith(c.figure)
        assert claims.claim(c.name).text == c.text  # registered
        consts, heads = _strings(scripts[c.figure])
        m = re.fullmatch(r"(.*Fig 11)([abc])(.*)", c.text)
        if m:  # fig11's rows are f-strings over the panels
            assert m[1] in heads and m[2] == c.name[5]
        else:
            assert c.text in consts, c.name
        assert set(c.point) == set(PARAM_NAMES)
        for n, lo, hi in c.axes:
            assert lo <= c.point[n] <= hi
            assert all(lo <= t <= hi for t in c.ticks.get(n, ())), (c.name, n)
        for panel, changes in c.panels.items():
            assert changes and set(changes) <= set(PARAM_NAMES), (c.name, panel)
            SleighParams(**{**c.point, **changes})
        assert c.cost > 0
        assert (c.start is None) == (c.name == "fig11b-basins")
    # one text per report row: Fig 10's two rows over the panels they rest on
    assert sum(c.text.startswith("Lyapunov exponents of the panels") for c in built) == 9
    assert sum(c.text.startswith("symmetry of the chaotic attractors") for c in built) == 5
    assert {c.name: c.point for c in built}["fig11b-ky"] == preset("fig11b").as_dict()


@pytest.mark.parametrize("name", list(QUICK))
def test_at_the_caption_point_the_quick_reports_verdict_and_value(name):
    d = BY_NAME[name]
    c = claims.Claim(**d)
    holds, value = _run(name, [c.params])
    assert holds.shape == value.shape == (1,) and holds.dtype == bool
    verdict, quick, tol = QUICK[name]
    assert c.verdict(bool(holds[0])) == verdict
    if quick is not None and math.isnan(quick):
        assert math.isnan(value[0]), value[0]
    elif quick is not None:
        assert abs(value[0] - quick) <= tol, value[0]


def _symmetry_ratio(prm):
    """Fig 10's symmetry criterion from the caption's start, computed independently: one
    trajectory per section (reduced.poincare_map), scipy's energy distance."""
    st = reduced.poincare_map(prm, 0.5, 0.0, cc.FIG10_TRANSIENT)[-1]
    A = reduced.poincare_map(prm, *st, cc.FIG10_POINTS)
    h = reduced.trajectory(prm, *st, 1, samples=2)
    H = reduced.poincare_map(prm, h.p[1], h.q[1], cc.FIG10_POINTS - 1, tau0=math.pi)
    H = H * np.array([1.0, -1.0])
    scale, n = A.std(axis=0), len(A) // 2
    d = measures.energy_distance(A[:n], H[n:], scale)
    floor = measures.energy_distance(A[:n], A[n:], scale)
    return d / (5 * floor + 1e-3)


@pytest.mark.parametrize("panel", list(cc.FIG10_SYMMETRIC))
def test_fig10_symmetry_ratio_against_an_independent_computation(panel):
    name = f"fig10{panel}-symmetry"
    holds, value = _run(name, [preset(f"fig10{panel}")])
    ref = _symmetry_ratio(preset(f"fig10{panel}"))
    assert value[0] == pytest.approx(ref, rel=1e-9)
    # symmetric below 1, the asymmetric panels far above (quick: distance/floor ~ 1e3)
    assert (ref < 1) == cc.FIG10_SYMMETRIC[panel]
    if not cc.FIG10_SYMMETRIC[panel]:
        assert ref > 100


def test_fig11_ky_claims_can_fail_and_hold():
    a, b, c = (preset(f"fig11{k}") for k in "abc")
    # 11a's dimension 1.54 at 11b's point: (5, 0) reaches a fixed point there, no D_KY
    holds, value = _run("fig11a-ky", [b])
    assert not holds[0] and math.isnan(value[0])
    # ... nor at the quasi-periodic curve scrutinize once took for 11b's holding point
    holds, value = _run("fig11b-ky", [b.replace(mu=0.26207, s=0.73743)])
    assert not holds[0] and math.isnan(value[0])
    # 11c's thin 1.17 at 11a's fat attractor (1.50 from one start)
    holds, value = _run("fig11c-ky", [a])
    assert not holds[0] and abs(value[0] - 1.5) < 0.05
    # 11b's 1.84 holds at mu = 0.75 with s = 0.75 (mu's other tick): D_KY 1.838
    holds, value = _run("fig11b-ky", [b.replace(mu=0.75)])
    assert holds[0] and abs(value[0] - 1.84) < 0.01
    # and the ensemble rule: eight starts within 0.05 of (5, 0) at 11a, between-start error
    holds, value = _run("fig11a-ky", [a], S=8)
    assert holds[0] and abs(value[0] - 1.527) < 0.02


def test_fig10_panels_can_fail():
    # the chaotic panel (d) at (c)'s mu = 0.81 (period doubling: L1 < 0), the window (f) at
    # (e)'s mu = 0.825 (chaos), (e)'s symmetry at (d)'s asymmetric attractor
    d = preset("fig10d")
    holds, value = _run("fig10d-regime", [d.replace(mu=0.81)])
    assert not holds[0] and value[0] < -0.05
    holds, value = _run("fig10f-regime", [d.replace(mu=0.825)])
    assert not holds[0] and value[0] > 0.3
    holds, value = _run("fig10e-symmetry", [d], S=3)
    assert not holds[0] and value[0] > 100


def test_other_claims_can_fail():
    # Fig 8 at eps = 0.5: no chaos in the window; Fig 9's onset at nu1 = 0.37 is 0.7793;
    # Fig 12 with nu1 = 0.01 keeps the fat attractors' chaos; Fig 13 at mu = 0.588: a
    # friction level reaches a regular attractor (no converged chaos there: no D_KY, so no
    # spread); Fig 11b's basins at 11a's chaotic sea
    holds, _ = _run("fig08-regimes", [preset("fig8").replace(eps=0.5)])
    assert not holds[0]
    holds, value = _run("fig09-symmetry-loss", [preset("fig9").replace(nu1=0.37)])
    assert not holds[0] and abs(value[0] - 0.7793) < 0.001
    holds, value = _run("fig12-friction", [preset("fig12c").replace(nu1=0.01)])
    assert not holds[0] and value[0] > 0.5
    holds, value = _run("fig13-ky", [preset("fig13c").replace(mu=0.588)])
    assert not holds[0] and math.isnan(value[0])
    holds, value = _run("fig11b-basins", [preset("fig11a")])
    assert holds[0] and value[0] > 0.1


def _three(name):
    """The caption point and two others; Fig 10a's third needs 128 steps a period (nu1 = 6),
    so its batch mixes step counts."""
    d = BY_NAME[name]
    p = claims.Claim(**d).params
    free = [n for n in ("I0", "eps", "a") if n not in d.get("fixed", ()) and getattr(p, n)]
    first = p.replace(**{free[0]: getattr(p, free[0]) * 1.01})
    if name == "fig10a-regime":
        return [p, first, p.replace(nu1=6.0)]
    return [p, first, p.replace(**{free[1]: getattr(p, free[1]) * 0.99})]


@pytest.mark.validation
@pytest.mark.parametrize("name", list(QUICK))
def test_outcome_does_not_depend_on_the_batch(name):
    d = BY_NAME[name]
    prms = _three(name)
    S = 2 if d.get("chaos") else 1
    st = _starts(d, B=3, S=S)
    holds, value = d["test"](prms, st)
    for b in range(3):
        h1, v1 = d["test"]([prms[b]], st[b : b + 1])
        assert h1[0] == holds[b]
        assert np.array_equal(v1, value[b : b + 1], equal_nan=True), (b, v1, value[b])


def test_bad_arguments_are_value_errors():
    prm = preset("fig10a")
    with pytest.raises(ValueError, match="starts must have shape"):
        cc.fig10_regular([prm], np.zeros((2, 1, 2)))
    with pytest.raises(ValueError, match="starts must have shape"):
        cc.fig10_regular([prm], np.zeros((1, 0, 2)))
    with pytest.raises(ValueError, match="finite"):
        cc.fig10_regular([prm], np.full((1, 1, 2), np.nan))
    with pytest.raises(ValueError, match="SleighParams"):
        cc.fig10_regular([prm.as_dict()], np.zeros((1, 1, 2)))
