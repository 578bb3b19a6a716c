"""Scrutiny of claims: the neighbourhood, robustness, the nearest-holding search, misprints.

Synthetic claims (a threshold on a parameter) give known answers: a claim sitting on its
boundary holds on half its neighbourhood and is fragile; a failing claim's search finds
the boundary to the bisection's tolerance.  Real claims: Fig 4's frictionless claim holds
on its whole neighbourhood; Fig 5b's search result reproduces through its own command.
"""

import json
import math

import numpy as np
import pytest
from conftest import cli

from sleigh_mj import claims, scrutiny
from sleigh_mj.params import PRESETS

POINT = PRESETS["fig11b"].as_dict()  # mu = 0.25, s = 0.75, frictionless


def below_half(prms, starts):
    """Holds where mu <= 0.5 (value: mu)."""
    mu = np.array([g.mu for g in prms])
    return mu <= 0.5, mu


def below_line(prms, starts):
    """Holds where mu + s <= 0.8 (value: mu + s)."""
    v = np.array([g.mu + g.s for g in prms])
    return v <= 0.8, v


def below_04(prms, starts):
    """Holds where mu <= 0.4 (value: 10 mu): below_half's run, 4 times as long."""
    mu = np.array([g.mu for g in prms])
    return mu <= 0.4, 10 * mu


def nowhere(prms, starts):
    """Holds nowhere (value: NaN)."""
    return np.zeros(len(prms), bool), np.full(len(prms), np.nan)


CALLS = {"n": 0, "stop": None}


def counting(prms, starts):
    """below_half, counting its calls and interrupted at call number CALLS['stop']."""
    CALLS["n"] += 1
    if CALLS["stop"] is not None and CALLS["n"] == CALLS["stop"]:
        raise KeyboardInterrupt
    return below_half(prms, starts)


def power_law(prms, starts):
    """value = 1e5 (s / 0.01)**-2: 5.3e5 at s = 0.01 / sqrt(5.3)."""
    v = np.array([1e5 * (g.s / 0.01) ** -2 for g in prms])
    return v > 0, v


def undefined_above(prms, starts):
    """below_half, but a ValueError (outside the claim's domain) for mu > 0.7."""
    if any(g.mu > 0.7 for g in prms):
        raise ValueError("mu > 0.7: not defined")
    return below_half(prms, starts)


def synthetic(mu=0.5, test=below_half, **kw):
    base = dict(
        name="synthetic",
        figure="fig11",
        text="synthetic threshold",
        point={**POINT, "mu": mu},
        test=test,
        fixed=("nu1", "nu3"),
        axes=(("mu", 0.02, 0.98),),
    )
    return claims.Claim(**{**base, **kw})


def test_the_neighbourhood_is_a_latin_hypercube_of_the_free_parameters():
    c = synthetic(fixed=("nu3",))
    nb = scrutiny.neighbourhood(c, samples=32, seed=3)
    assert nb["perturbed"] == ["mu", "I0", "a", "s", "eps", "nu1"]
    pts = nb["points"]
    for n in nb["perturbed"]:
        x0, h = POINT[n] if n != "mu" else 0.5, nb["half_width"][n]
        x = np.array([p[n] for p in pts])
        if x0 == 0:  # nu1 = 0, a friction: one-sided [0, 0.01]
            assert h == 0.01 and x.min() >= 0 and x.max() <= h
            strata = np.floor(x / h * 32)
        else:
            assert h == pytest.approx(0.02 * abs(x0), rel=1e-15)
            assert np.abs(x - x0).max() <= h
            strata = np.floor((x - x0 + h) / (2 * h) * 32)
        # a Latin hypercube: every stratum of every parameter used exactly once
        assert sorted(strata.astype(int)) == list(range(32))
    assert all(p["nu3"] == POINT["nu3"] for p in pts)  # a premise stays
    again = scrutiny.neighbourhood(c, samples=32, seed=3)
    assert again["points"] == pts
    assert scrutiny.neighbourhood(c, samples=32, seed=4)["points"] != pts


def test_a_chaos_claims_starts_begin_with_the_caption_start():
    c = synthetic(chaos=True, start=(5.0, 0.0))
    st = scrutiny.neighbourhood(c, samples=8, seed=0, starts=4)["starts"]
    assert st.shape == (8, 4, 2)
    assert (st[:, 0] == [5.0, 0.0]).all()
    assert np.abs(st[:, 1:, 0] - 5.0).max() <= 0.5 and np.abs(st[:, 1:, 1]).max() <= 0.1
    assert synthetic().chaos is False
    assert scrutiny.neighbourhood(synthetic(), samples=8)["starts"].shape == (8, 1, 2)


@pytest.mark.validation
def test_the_numbers_do_not_depend_on_the_workers():
    one = scrutiny.scrutinize("fig05b-chaotic", search=False, workers=1)
    two = scrutiny.scrutinize("fig05b-chaotic", search=False, workers=2)
    assert one["robustness"] == two["robustness"] and one["value"] == two["value"]


def test_a_claim_that_holds_everywhere_has_share_one():
    """Fig 4: without friction there is no parametric growth, whatever the rest."""
    r = scrutiny.scrutinize("fig04-frictionless", workers=1)
    assert r["verdict"] == "reproduced"
    assert r["robustness"]["share"] == 1.0 and r["robustness"]["stderr"] == 0.0
    assert r["robustness"]["samples"] == scrutiny.SAMPLES == 64
    assert r["robustness"]["flip_nearest"] is None and r["fragile"] is False
    assert r["robustness"]["perturbed"] == ["mu", "I0", "eps"]
    assert abs(r["value"] - 1) < 1e-9


def test_a_claim_on_its_boundary_is_fragile_and_the_search_finds_the_boundary():
    c = synthetic(mu=0.5)  # holds at 0.5 exactly; the neighbourhood is mu in [0.49, 0.51]
    r = scrutiny.scrutinize(c, workers=1)
    rob = r["robustness"]
    assert r["verdict"] == "reproduced"
    assert abs(rob["share"] - 0.5) <= 2 * rob["stderr"] + 1e-12
    assert rob["stderr"] == pytest.approx(math.sqrt(rob["share"] * (1 - rob["share"]) / 64))
    assert r["fragile"] is True
    flip = rob["flip_nearest"]
    assert flip["params"]["mu"] > 0.5 and flip["per_parameter"]["mu"] > 0
    # the nearest flip in the hypercube's scaled distance
    assert flip["distance"] == pytest.approx(
        math.sqrt(sum(v * v for v in flip["per_parameter"].values()))
    )
    # the same claim failing at mu = 0.6: the search finds mu = 0.5 within its tolerance
    r = scrutiny.scrutinize(synthetic(mu=0.6), workers=1)
    assert r["robustness"]["share"] == 1.0  # every neighbour fails too: the same verdict
    nh = r["nearest_holding"]
    tol = scrutiny.SEARCH_TOL * (0.98 - 0.02)
    assert r["verdict"] == "not reproduced" and nh["verdict"] == "reproduced"
    assert 0.5 - tol <= nh["params"]["mu"] <= 0.5
    assert nh["distance"] == pytest.approx((0.6 - nh["params"]["mu"]) / 0.96)
    assert nh["per_parameter"] == {"mu": pytest.approx(-nh["distance"])}
    lo, hi = nh["region"]["bounds"]["mu"]
    assert 0.02 <= lo < hi <= 0.5
    # the coarse chart's nearest holding point, 0.02 + 23 * 0.96/47, spans the first finer
    # chart's box around 0.6; the second, around a nearer point, finds none nearer
    coarse = 0.02 + 23 * 0.96 / 47
    assert nh["refined"][0]["box"] == [[pytest.approx(coarse), pytest.approx(1.2 - coarse)]]
    assert len(nh["refined"]) == 2 and nh["refined"][1]["box"][0][0] > coarse


def test_the_search_in_a_plane_ends_on_the_boundary():
    c = synthetic(
        mu=0.6, test=below_line, axes=(("mu", 0.02, 0.98), ("s", 0.0, 1.0)), ticks={}, panels={}
    )
    nh = scrutiny.nearest_holding(c, workers=1)
    p = nh["params"]
    assert p["mu"] + p["s"] <= 0.8  # holds, and within tol of the line along its segment
    assert p["mu"] + p["s"] > 0.8 - 2 * scrutiny.SEARCH_TOL
    assert nh["bisections"] >= 5 and len(nh["chart"]["holds"]) == 16


def test_search_is_deterministic_and_resumes_after_an_interruption(tmp_path):
    c = synthetic(mu=0.6, test=counting)
    CALLS.update(n=0, stop=None)
    whole = scrutiny.scrutinize(c, samples=16, workers=1, out=tmp_path / "a.json")
    n_whole = CALLS["n"]
    again = scrutiny.scrutinize(c, samples=16, workers=1, out=tmp_path / "b.json")
    strip = lambda r: {k: v for k, v in r.items() if k not in ("seconds", "command")}  # noqa: E731
    assert strip(again) == strip(whole)
    # interrupted in the middle of the bisection, then run again
    out = tmp_path / "c.json"
    CALLS.update(n=0, stop=n_whole - 3)
    with pytest.raises(KeyboardInterrupt):
        scrutiny.scrutinize(c, samples=16, workers=1, out=out)
    assert not out.exists() and (tmp_path / "c.json.parts").is_dir()
    CALLS.update(n=0, stop=None)
    resumed = scrutiny.scrutinize(c, samples=16, workers=1, out=out)
    assert CALLS["n"] == 4  # only what was left: the three last bisection steps, hypotheses
    assert strip(resumed) == strip(whole)
    assert json.loads(out.read_text())["nearest_holding"] == whole["nearest_holding"]
    assert not (tmp_path / "c.json.parts").exists()
    # a finished result with the same arguments is returned as it is, without work
    CALLS.update(n=0)
    assert scrutiny.scrutinize(c, samples=16, workers=1, out=out)["seconds"] == resumed["seconds"]
    assert CALLS["n"] == 0


@pytest.mark.validation
def test_the_search_results_command_reproduces_its_row(capfd):
    r = scrutiny.scrutinize("fig05b-chaotic", workers=1)
    nh = r["nearest_holding"]
    assert r["verdict"] == "differs" and nh["verdict"] == "reproduced"
    assert nh["command"].startswith("sleigh-mj scrutinize --claim fig05b-chaotic --at s=")
    argv = nh["command"].split()[1:] + ["--json"]
    code, out, err = cli(argv, capfd)
    assert code == 0, err
    at = json.loads(out)
    assert at["verdict"] == "reproduced" and at["value"] == nh["value"]
    assert at["params"] == nh["params"] and at["robustness"] is None
    # the README's numbers: holds from s = 0.00629 (0.26 of the axis), share 0.83
    assert abs(nh["params"]["s"] - 0.00629) < 1e-4 and abs(nh["distance"] - 0.26) < 0.02
    assert abs(r["robustness"]["share"] - 0.83) <= 2 / 64
    assert [h["change"] for h in r["hypotheses"] if h["verdict"] == "reproduced"] == [
        "the values of fig5c (s = 0.01)"
    ]


def test_the_search_accepts_only_a_point_its_longer_run_confirms():
    # the short run holds for mu <= 0.5, the run 4 times as long only for mu <= 0.4 (an
    # exponent that does not survive the longer run): from the caption's mu = 0.6 the
    # search goes on past 0.5 to 0.4, reports that value, and names the point it passed
    c = synthetic(mu=0.6, confirm=below_04)
    nh = scrutiny.nearest_holding(c, grid=9, workers=1)
    assert nh["confirmed"] is True and nh["verdict"] == "reproduced"
    assert abs(nh["params"]["mu"] - 0.4) <= 2 * scrutiny.SEARCH_TOL * 0.96
    assert nh["value"] == pytest.approx(10 * nh["params"]["mu"])
    assert abs(nh["unconfirmed"]["mu"] - 0.5) <= 2 * scrutiny.SEARCH_TOL * 0.96
    assert nh["confirm_steps"] >= 3
    assert "stable under a run 4 times as long (nearer, mu = 0.5" in scrutiny.holding_text(
        {"nearest_holding": nh}
    )
    # confirmed at once where the longer run agrees; and none where it holds nowhere
    assert (
        scrutiny.nearest_holding(synthetic(mu=0.3, confirm=below_04), grid=9)["unconfirmed"] is None
    )
    nh = scrutiny.nearest_holding(synthetic(mu=0.6, confirm=nowhere), grid=9, workers=1)
    assert nh["params"] is None and nh["confirmed"] is False
    assert nh["verdict"] == "not confirmed"
    assert "under a run 4 times as long" in scrutiny.holding_text({"nearest_holding": nh})
    # a claim without a confirming run: as before
    nh = scrutiny.nearest_holding(synthetic(mu=0.6), grid=9, workers=1)
    assert nh["confirmed"] is None and abs(nh["params"]["mu"] - 0.5) <= 2e-3
    # a misprint hypothesis that holds over the claim's run only is not reproduced
    c = synthetic(mu=0.6, confirm=below_04, ticks={"mu": (0.35, 0.6)})
    hyps = {h["change"]: h for h in scrutiny.scrutinize(c, workers=1)["hypotheses"]}
    short, both = hyps["mu = 0.6 -> 0.5 (digit 6 -> 5)"], hyps["mu = 0.6 -> 0.35 (the tick below)"]
    assert short["confirmed"] is False and short["verdict"].startswith("not reproduced (held over")
    assert both["confirmed"] is True and both["verdict"] == "reproduced" and both["value"] == 3.5


def test_the_misprint_generator_lists_the_documented_variants():
    c = claims.Claim(
        name="caption",
        figure="fig11",
        text="a caption",
        point={**POINT, "I0": 0.05, "a": 0.5, "eps": 1.0},
        test=below_half,
        fixed=("a", "eps", "nu1", "nu3"),
        axes=(("mu", 0.02, 0.98), ("s", 0.0, 1.0)),
        ticks={"mu": (0.0, 0.25, 0.5, 0.75, 1.0), "s": (0.0, 0.5, 1.0)},
        panels={"fig11a": {"s": 0.25}, "fig11c": {"mu": 0.75, "s": 0.25}},
    )
    got = [(h["params"], h["change"]) for h in scrutiny.misprints(c)]
    assert got == [
        ({"mu": 0.15}, "mu = 0.25 -> 0.15 (digit 2 -> 1)"),
        ({"mu": 0.35}, "mu = 0.25 -> 0.35 (digit 2 -> 3)"),
        ({"mu": 0.24}, "mu = 0.25 -> 0.24 (digit 5 -> 4)"),
        ({"mu": 0.26}, "mu = 0.25 -> 0.26 (digit 5 -> 6)"),
        ({"mu": 0.52}, "mu = 0.25 -> 0.52 (digits 25 swapped)"),
        ({"I0": 0.04}, "I0 = 0.05 -> 0.04 (digit 5 -> 4)"),
        ({"I0": 0.06}, "I0 = 0.05 -> 0.06 (digit 5 -> 6)"),
        ({"s": 0.65}, "s = 0.75 -> 0.65 (digit 7 -> 6)"),
        ({"s": 0.85}, "s = 0.75 -> 0.85 (digit 7 -> 8)"),
        ({"s": 0.74}, "s = 0.75 -> 0.74 (digit 5 -> 4)"),
        ({"s": 0.76}, "s = 0.75 -> 0.76 (digit 5 -> 6)"),
        ({"s": 0.57}, "s = 0.75 -> 0.57 (digits 75 swapped)"),
        ({"mu": 0.75, "s": 0.25}, "mu and s exchanged (mu = 0.75, s = 0.25)"),
        # mu = 0, the tick below 0.25, is outside 0 < mu < 1: left out
        ({"mu": 0.5}, "mu = 0.25 -> 0.5 (the tick above)"),
        ({"s": 0.5}, "s = 0.75 -> 0.5 (the tick below)"),
        ({"s": 1.0}, "s = 0.75 -> 1 (the tick above)"),
        ({"s": 0.25}, "the values of fig11a (s = 0.25)"),
        # fig11c's values equal the exchange above: listed once
    ]


def test_a_point_outside_the_claims_domain_is_undefined_not_a_crash():
    c = synthetic(mu=0.6, test=undefined_above, ticks={"mu": (0.4, 0.8)})
    h, v, e = scrutiny.evaluate(
        c, [{**c.point, "mu": m} for m in (0.3, 0.75, 0.6)], with_errors=True
    )
    assert h.tolist() == [True, False, False] and np.isnan(v[1]) and v[0] == 0.3
    assert e == [None, "mu > 0.7: not defined", None]
    hyps = {h["change"]: h["verdict"] for h in scrutiny.scrutinize(c, workers=1)["hypotheses"]}
    assert hyps["mu = 0.6 -> 0.8 (the tick above)"] == "undefined: mu > 0.7: not defined"
    assert hyps["mu = 0.6 -> 0.4 (the tick below)"] == "reproduced"


def test_digit_variants_of_printed_values():
    v = scrutiny._digit_variants
    assert v("0.0011") == [
        ("0.0001", "digit 1 -> 0"),
        ("0.0021", "digit 1 -> 2"),
        ("0.0010", "digit 1 -> 0"),
        ("0.0012", "digit 1 -> 2"),
    ]  # two equal digits: no swap
    assert v("1") == [("0", "digit 1 -> 0"), ("2", "digit 1 -> 2")]
    assert [t for t, _ in v("-0.39")] == ["-0.29", "-0.49", "-0.38", "-0.93"]  # 9 + 1: none
    assert v("0") == []


def test_the_open_parameter_scan_finds_the_target():
    c = synthetic(mu=0.25, test=power_law, point={**POINT, "s": 0.01})
    r = scrutiny.open_parameter(
        c, target=5.3e5, name="s", lo=0.001, hi=0.1, plausible=(0.0011, 0.1), workers=1
    )
    assert r["value"] == pytest.approx(0.01 / math.sqrt(5.3), rel=1e-9)
    assert r["stderr"] < 1e-12 and r["plausible"] is True and len(r["crossings"]) == 1
    assert len(r["scan"]["x"]) == scrutiny.SCAN_POINTS


def test_the_claims_are_named_and_valid():
    names = claims.claim_names()
    assert len(names) == len(set(names)) == 41
    for n in names:
        c = claims.claim(n)
        assert c.name == n and c.figure == n[:5] and c.text
        assert not set(c.fixed) & {a[0] for a in c.axes}
    with pytest.raises(ValueError, match="claim must name a claim"):
        claims.claim("fig99-nothing")


def test_bad_arguments_name_their_range():
    for kw, msg in [
        (dict(radius=0.0), "radius must satisfy 0 < radius <= 0.5"),
        (dict(radius=float("nan")), "radius must satisfy"),
        (dict(samples=1), "samples must be an integer in 2..100000"),
        (dict(seed=-1), "seed must be an integer"),
        (dict(starts=0), "starts must be an integer in 1..64"),
        (dict(at={"bogus": 1.0}), "at names an unknown parameter"),
        (dict(at={"mu": 1.5}), "at: mu must satisfy 0 < mu < 1"),
    ]:
        with pytest.raises(ValueError, match=msg):
            scrutiny.scrutinize("fig04-frictionless", **kw)


def test_cli_scrutinize(tmp_path, capfd):
    code, out, err = cli(["scrutinize", "--list"], capfd)
    assert code == 0 and out.splitlines()[0].split()[0] == "fig02-averaging"
    assert len(out.splitlines()) == len(claims.CLAIMS)
    code, out, err = cli(["scrutinize", "--list", "--json"], capfd)
    assert [r["claim"] for r in json.loads(out)["claims"]] == claims.claim_names()
    f = tmp_path / "r.json"
    code, out, err = cli(
        ["scrutinize", "--claim", "fig04-frictionless", "--samples", "8", "--out", f], capfd
    )
    assert code == 0, err
    assert out.startswith("fig04-frictionless: reproduced at its caption point; same verdict on")
    r = json.loads(f.read_text())
    assert set(r) >= {"claim", "verdict", "robustness", "fragile", "nearest_holding"}
    assert set(r) >= {"hypotheses", "params", "command", "settings"}
    assert set(r["robustness"]) >= {"share", "stderr", "samples", "flip_nearest"}
    assert "scrutinize --claim fig04-frictionless" in r["command"]
    for argv, msg in [
        (["--claim", "nope"], "--claim must name a claim"),
        ([], "--claim NAME is required"),
        (["--list", "--claim", "fig04-mass"], "--list lists the claims"),
        (["--claim", "fig04-mass", "--radius", "0"], "--radius must be a finite number"),
        (["--claim", "fig04-mass", "--samples", "1"], "--samples must be an integer in 2..100000"),
        (["--claim", "fig04-mass", "--at", "mu"], "--at must be NAME=VALUE pairs"),
        (["--claim", "fig04-mass", "--at", "mu=2"], "--at: mu must satisfy 0 < mu < 1"),
        (["--claim", "fig04-mass", "--at", "mu=0.3,mu=0.4"], "--at gives mu twice"),
        # flags the mode does not use
        (["--list", "--samples", "4"], "--samples is used only with --claim NAME"),
        (["--list", "--out", "l.json", "--scheduler", "local:2"], "--scheduler, --out are"),
        (["--claim", "fig04-mass", "--at", "mu=0.2", "--samples", "4"], "--samples is used"),
        (
            ["--claim", "fig04-mass", "--at", "mu=0.2", "--no-search"],
            "--no-search is used only with the robustness run",
        ),
        (["--claim", "fig04-mass", "--out", str(tmp_path / "x.txt")], "--out"),
        # a point inside the parameters' ranges where the claim's test cannot run (the
        # lyapunov command refuses the same friction): refused, not "not reproduced"
        (
            ["--claim", "fig11b-ky", "--at", "nu1=1e5", "--out", str(tmp_path / "y.json")],
            "--at nu1 = 100000: nu1/nu3: friction this strong",
        ),
    ]:
        code, out, err = cli(["scrutinize", *argv], capfd)
        assert code == 2 and msg in err and len(err.strip().splitlines()) == 1, (argv, err)
    assert not (tmp_path / "x.txt").exists() and not list(tmp_path.glob("y.json*"))


# --- the numbers the README states ---------------------------------------------------

#: Robustness shares at the default neighbourhood (64 points, 2 %, seed 0), as the README
#: states them; checked to 2 points of 64.
SHARES = {
    **dict.fromkeys(
        "fig02-averaging fig02-steady fig03-regions fig03-laws fig03-steady fig04-mass "
        "fig04-frictionless fig05a-unbounded fig05b-bounded fig05c-bounded fig06a-unbounded "
        "fig07-sigma2 fig08-regimes fig10a-regime fig10b-regime fig11c-ky fig12-friction".split(),
        1.0,
    ),
    "fig05b-chaotic": 0.83,
    "fig05c-chaotic": 0.64,
    "fig05-rms-order": 0.91,
    "fig06b-bounded": 0.97,
    "fig07-rayleigh": 0.69,
    "fig07-uniform": 0.84,
    "fig09-symmetry-loss": 0.41,
    "fig09-cascade": 0.84,
    "fig10c-regime": 0.69,
    "fig10d-regime": 0.39,
    "fig10e-regime": 0.50,
    "fig10f-regime": 0.41,
    "fig10g-regime": 0.94,
    "fig10h-regime": 0.89,
    "fig10i-regime": 0.92,
    "fig10d-symmetry": 0.58,
    "fig10e-symmetry": 0.625,
    "fig10g-symmetry": 0.95,
    "fig10h-symmetry": 0.11,
    "fig10i-symmetry": 0.92,
    "fig11a-ky": 0.41,
    "fig11b-ky": 1.0,  # 0.98 before the convergence rule
    "fig11b-basins": 0.97,
    "fig13-ky": 0.48,
}
FRAGILE = {n for n, v in SHARES.items() if v < 2 / 3}  # all of them hold at their points


@pytest.mark.slow
def test_report_robustness_shares():
    assert set(SHARES) == set(claims.CLAIMS)
    for name, share in SHARES.items():
        r = scrutiny.scrutinize(name, search=False, workers=2)
        assert abs(r["robustness"]["share"] - share) <= 2 / 64 + 0.005, (name, r["robustness"])
        assert r["fragile"] == (name in FRAGILE), name


@pytest.mark.validation
def test_fig11b_holds_at_the_edge_of_the_chaotic_region():
    r = scrutiny.scrutinize("fig11b-ky", workers=2)
    nh = r["nearest_holding"]
    # a fixed point: no converged chaos, so no D_KY
    assert r["verdict"] == "not reproduced" and (r["value"] is None or math.isnan(r["value"]))
    assert abs(r["robustness"]["share"] - 1.0) <= 2 / 64
    # the convergence rule passes over the invariant curve at mu 0.2621, s 0.7374 (D_KY 1.80
    # there was a ratio of two vanishing exponents); the nearer point mu 0.2552, s 0.7267
    # holds over the claim's 5000 periods but not over 20000, so the search goes on to
    # the nearest point both hold at, D_KY 1.85 over 20000
    assert abs(nh["params"]["mu"] - 0.2159) < 1e-3 and abs(nh["params"]["s"] - 0.6152) < 1e-3
    assert abs(nh["distance"] - 0.139) < 3e-3 and abs(nh["value"] - 1.85) < 0.05
    assert nh["confirmed"] is True
    un = nh["unconfirmed"]
    assert abs(un["mu"] - 0.2552) < 1e-3 and abs(un["s"] - 0.7267) < 1e-3
    # the region's edge as a line across the chart, not only its nearest point
    edge = nh["edge"]
    assert len(edge) >= 2 and all(set(e) == {"mu", "s"} for e in edge)
    assert "the holding region's edge across the chart" in scrutiny.holding_text(r)
    good = [h["change"] for h in r["hypotheses"] if h["verdict"] == "reproduced"]
    assert good == ["s = 0.75 -> 0.65 (digit 7 -> 6)", "s = 0.75 -> 0.5 (the tick below)"]
    assert all(h["confirmed"] for h in r["hypotheses"] if h["verdict"] == "reproduced")
    assert len(r["hypotheses"]) == 21


@pytest.mark.validation
def test_fig7_open_parameter_gives_the_papers_sigma2():
    c = claims.claim("fig07-sigma2")
    r = scrutiny.open_parameter(c, workers=2, **scrutiny._open_of(c))
    assert abs(r["value"] - 0.00316) < 3e-4 and 1e-4 < r["stderr"] < 1e-3
    assert r["plausible"] is True and r["range"] == [0.0011, 0.1]
    # checked at the paper's N = 1000 directly (100 windows): the diffusive scaling holds
    from sleigh_mj import preset, reduced
    from sleigh_mj.chaos import measures

    tr = reduced.trajectory(preset("fig5c").replace(s=0.00316), 0, 0, 100200, samples=2)
    rw = measures.random_walk(tr.x[::2][200:], tr.y[::2][200:], 1000)
    assert abs(rw["sigma2"] - 4.55e5) < 1e4 and abs(rw["sigma2"] / 5.3e5 - 1) < 0.2


@pytest.mark.slow
def test_nearest_holding_points_of_fig3_fig7_and_fig11b_basins():
    r = scrutiny.scrutinize("fig03-regions", workers=2)
    nh = r["nearest_holding"]
    assert abs(nh["params"]["nu1"] - 0.00113) < 1e-4 and abs(nh["params"]["eps"] - 0.296) < 0.01
    assert abs(nh["distance"] - 0.014) < 2e-3
    assert [h["change"] for h in r["hypotheses"] if h["verdict"] == "reproduced"] == [
        "nu1 = 0.001 -> 0.002 (digit 1 -> 2)"
    ]
    r = scrutiny.scrutinize("fig07-sigma2", workers=2)
    nh = r["nearest_holding"]
    assert abs(nh["params"]["s"] - 0.00316) < 1e-4 and abs(nh["distance"] - 0.069) < 2e-3
    assert not [h for h in r["hypotheses"] if h["verdict"] == "reproduced"]
    assert r["open_parameter"]["plausible"] is True
    r = scrutiny.scrutinize("fig11b-basins", workers=2)
    nh = r["nearest_holding"]
    assert abs(nh["params"]["mu"] - 0.2561) < 1e-3 and abs(nh["params"]["s"] - 0.7352) < 1e-3
    assert abs(nh["distance"] - 0.016) < 2e-3 and abs(r["robustness"]["share"] - 0.97) <= 2 / 64
    good = [h["params"] for h in r["hypotheses"] if h["verdict"] == "reproduced"]
    assert good == [
        {"mu": 0.35},
        {"I0": 0.06},
        {"a": 0.6},
        {"s": 0.65},
        {"s": 0.57},
        {"s": 0.5},  # the tick below
        {"s": 0.25},  # Fig 11a's
    ]
    assert len(r["hypotheses"]) == 21


def test_the_edge_is_a_line_of_the_holding_points_nearest_the_caption():
    # a chart over Fig 11's plane where the claim holds below the line s = 0.3 + 0.4 mu: at
    # each mu the edge is the holding s nearest the caption's s = 0.75 (the line itself)
    c = claims.claim("fig11b-ky")
    (_, m0, m1), (_, s0, s1) = c.axes
    xs = [np.linspace(m0, m1, 12), np.linspace(s0, s1, 9)]
    H = xs[1][None, :] <= 0.3 + 0.4 * xs[0][:, None]
    edge = scrutiny._edge(c, xs, H)
    assert [e["mu"] for e in edge] == [float(x) for x in xs[0] if H[list(xs[0]).index(x)].any()]
    for e in edge:
        below = xs[1][xs[1] <= 0.3 + 0.4 * e["mu"]]
        assert e["s"] == float(below.max())
    # one axis: the holding points next to a failing one
    c1 = claims.claim("fig07-sigma2")
    x = [np.linspace(c1.axes[0][1], c1.axes[0][2], 10)]
    h = np.array([0, 0, 1, 1, 1, 0, 0, 1, 1, 1], bool)
    assert [e[c1.axes[0][0]] for e in scrutiny._edge(c1, x, h)] == [
        float(x[0][k]) for k in (2, 4, 7)
    ]


def test_scrutinize_refuses_what_is_not_a_claim():
    from sleigh_mj import scrutiny

    with pytest.raises(ValueError, match="claim must name a claim .* got 5"):
        scrutiny.scrutinize(5)
