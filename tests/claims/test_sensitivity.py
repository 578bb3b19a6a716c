"""Robust test points, the reduced model's sensitivity band, the equivalent parameter change."""

import json
import math
import os
from types import SimpleNamespace

import numpy as np
import pytest

from sleigh_mj import preset
from sleigh_mj import sensitivity as sn
from sleigh_mj import statistics as st
from sleigh_mj.cli import main

SLOPES = {  # made-up slopes per 1 % (exponent, RMS p, RMS q, sigma^2)
    "mu": {"lyap": 0.03, "p_rms": 0.03, "q_rms": 0.01, "sigma2": -40.0},
    "eps": {"lyap": -0.02, "p_rms": 0.04, "q_rms": 0.0, "sigma2": 10.0},
    "s": {"lyap": 0.0, "p_rms": -0.03, "q_rms": 0.0, "sigma2": 25.0},
}
ERR = {"lyap": 0.01, "p_rms": 0.003, "q_rms": 0.002, "sigma2": 2.0}


def test_equivalent_change_recovers_a_linear_shift():
    # the shift of mu +0.5 % exactly: mu at 0.5 % with chi2 0; eps and s do not reproduce it
    shift = {k: 0.5 * v for k, v in SLOPES["mu"].items()}
    eq = sn.equivalent_change(shift, ERR, SLOPES)
    assert eq["param"] == "mu" and eq["reproduces"]
    assert eq["percent"] == pytest.approx(0.5, rel=1e-12) and eq["chi2"] == pytest.approx(
        0, abs=1e-20
    )
    w = 1 / np.array([ERR[k] for k in sn.STATS]) ** 2
    g = np.array([SLOPES["mu"][k] for k in sn.STATS])
    assert eq["percent_stderr"] == pytest.approx(1 / np.sqrt((w * g * g).sum()), rel=1e-12)
    assert eq["fits"]["eps"]["chi2"] > sn.CHI2_OK and eq["fits"]["s"]["chi2"] > sn.CHI2_OK
    # a parameter twice as sensitive in the same direction reproduces it with half the change:
    # the smallest change is the equivalent one
    two = dict(SLOPES, nu1={k: 2 * v for k, v in SLOPES["mu"].items()})
    eq = sn.equivalent_change(shift, ERR, two)
    assert eq["param"] == "nu1" and eq["percent"] == pytest.approx(0.25, rel=1e-12)
    # a shift no one-parameter change reproduces: the best fit, flagged
    odd = {"lyap": 0.5, "p_rms": -0.5, "q_rms": 0.3, "sigma2": 300.0}
    eq = sn.equivalent_change(odd, ERR, SLOPES)
    assert not eq["reproduces"] and eq["chi2"] == min(f["chi2"] for f in eq["fits"].values())
    # roughness widens the errors: a rough statistic weighs less
    rough = {n: {k: 10 * ERR[k] if k == "lyap" else 0.0 for k in sn.STATS} for n in SLOPES}
    shift2 = dict(shift, lyap=shift["lyap"] + 0.05)  # 5 sigma off in the exponent alone
    assert sn.equivalent_change(shift2, ERR, SLOPES)["fits"]["mu"]["chi2"] > 20
    assert sn.equivalent_change(shift2, ERR, SLOPES, rough)["fits"]["mu"]["chi2"] < 1
    with pytest.raises(ValueError, match="errors positive"):
        sn.equivalent_change(shift, dict(ERR, lyap=0.0), SLOPES)


@pytest.mark.validation
def test_equivalent_parameter_search_recovers_a_known_change():
    # the reduced model at mu (1 +- 0.5 %) on segment set 1, compared with the reduced model at
    # mu on the same starts as if it were a knife.  At knife8 the exponent is not monotonic
    # in mu (0.617, 0.682, 0.694, 0.695, 0.658 at -1 .. +1 %: both +1 % and -1 % lower it), so
    # a line through it misstates the response: the fit along mu gives the change within 3 of
    # its errors (measured +0.20 +- 0.17 and -0.74 +- 0.17), and the equivalent change is not
    # one number: several parameters reproduce the shift (mu, eps and s are nearly collinear
    # there), and it is reported as their range, "not unique"
    prm = preset("knife8")
    resp = sn.response(prm, periods=16000, segments=16)
    assert set(resp["slopes"]) == {"mu", "I0", "s", "eps", "nu1", "nu3"}  # a = 0 stays 0
    L = resp["values"]["mu"]["lyap"]
    assert resp["values"]["mu"]["percent"] == [-1.0, -0.5, 0.0, 0.5, 1.0]
    assert L[0] < L[2] - 3 * resp["stderr"]["lyap"] and L[4] < L[2] - 3 * resp["stderr"]["lyap"]
    assert not resp["monotonic"]["mu"]["lyap"] and resp["monotonic"]["mu"]["p_rms"]
    starts = st.segment_starts(
        prm, 0.5, 0.0, transient=200, segments=16, length=2000, segment_set=1
    )[:16]
    nom = st.reduced_statistics(prm, starts, 2000, window=20)
    for f in (1.005, 0.995):
        kn = st.reduced_statistics(prm.replace(mu=prm.mu * f), starts, 2000, window=20)
        shift = {k: kn[k] - nom[k] for k in sn.STATS}
        err = {k: float(np.hypot(kn[f"{k}_stderr"], nom[f"{k}_stderr"])) for k in sn.STATS}
        eq = sn.equivalent_change(shift, err, resp["slopes"], resp["roughness"], resp["monotonic"])
        mu = eq["fits"]["mu"]
        assert abs(mu["percent"] - 100 * (f - 1)) <= 3 * mu["percent_stderr"] < 0.6
        assert mu["chi2"] <= sn.CHI2_OK and "mu" in eq["reproducing"]
        assert eq["reproduces"] and not eq["unique"] and "mu" in eq["not_monotonic"]
        assert eq["range"][0] <= mu["percent"] <= eq["range"][1]


@pytest.mark.validation
def test_robust_reports_the_nonchaotic_share_with_its_bound():
    # knife8 (Fig 8's chart, mu 0.93, nu1 0.30) at 300 samples: 4 are not chaotic (1.3 %,
    # upper bound 3.0 %: not robust at 1 %), periodic windows of period 18, 21 and 342;
    # Fig 11c: 0 of 300, bound 0.99 %, robust; the knives guide's table
    r = sn.robust(preset("knife8"), start=(0.5, 0.0), workers=2)
    assert r["samples"] == 300 and r["nonchaotic"] == 4 and not r["robust"]
    assert (
        r["nonchaotic_upper95"]
        == pytest.approx(sn.share_bound(4, 300))
        == pytest.approx(0.0303, abs=5e-4)
    )
    assert sorted(p["period"] for p in r["periodic"]) == [18, 18, 21, 342]
    assert all(p["L1"] < 0 for p in r["periodic"]) and r["point_regime"] == ["chaotic"] * 2
    assert "a" not in r["perturbed"] and r["axes"][:2] == [("mu", -1.0), ("mu", 1.0)]
    c = sn.robust(preset("fig11c"), start=(5.0, 0.0), workers=2)
    assert c["nonchaotic"] == 0 and c["robust"] and c["nonchaotic_upper95"] < 0.01
    assert c["steady"] and c["min"] > 0.8
    # the same numbers whatever the workers
    r1 = sn.robust(preset("knife8"), start=(0.5, 0.0), samples=32, workers=1)
    r2 = sn.robust(preset("knife8"), start=(0.5, 0.0), samples=32, workers=2)
    np.testing.assert_array_equal(r1["exponents"], r2["exponents"])
    assert r1["nonchaotic"] == r2["nonchaotic"]


@pytest.mark.validation
def test_fig10g_and_fig11a_have_periodic_windows_in_their_boxes():
    # Fig 10g: 19 of 300 samples not chaotic (its window at mu 0.8889-0.8895 lies 0.06 %
    # below it); Fig 11a: 4 of 300 (a period-35 cycle among them)
    g = sn.robust(preset("fig10g"), start=(0.5, 0.0), workers=2)
    assert g["nonchaotic"] == 19 and not g["robust"] and g["min"] < 0
    a = sn.robust(preset("fig11a"), start=(5.0, 0.0), workers=2)
    assert a["nonchaotic"] == 4 and 35 in [p["period"] for p in a["periodic"]]


def test_share_bound_is_the_one_sided_binomial_bound():
    # an independent route: the share p at which P(X <= k) = 5 % for X ~ Binomial(n, p)
    from scipy.optimize import brentq
    from scipy.stats import binom

    for k, n in ((0, 300), (1, 300), (4, 300), (7, 1000), (19, 300), (0, 2)):
        b = sn.share_bound(k, n)
        want = brentq(lambda p: binom.cdf(k, n, p) - 0.05, 1e-12, 1 - 1e-12, xtol=1e-14)
        assert b == pytest.approx(want, rel=1e-9), (k, n)
    assert sn.share_bound(0, 300) == pytest.approx(1 - 0.05 ** (1 / 300))
    assert sn.share_bound(0, 300) < 3 / 300
    assert sn.share_bound(5, 5) == 1.0
    for bad, msg in (((-1, 5), "k must be"), ((6, 5), "k must be"), ((0, 0), "n must be")):
        with pytest.raises(ValueError, match=msg):
            sn.share_bound(*bad)
    with pytest.raises(ValueError, match="confidence must satisfy"):
        sn.share_bound(0, 5, confidence=1.0)


def test_a_planted_periodic_window_is_measured_within_its_error():
    # robust's sampler (scrutiny.neighbourhood's Latin hypercube over the +-1 % box) and its
    # bound, on a window of known share planted in the box: mu in its top 20 % and s in its
    # bottom 10 %, 2 % of the box; measured within 3 binomial errors
    from sleigh_mj import claims, scrutiny

    base = preset("knife8").as_dict()
    c = claims.Claim(
        name="planted", figure="", text="", point=base, test=None, fixed=("a",), start=(0.5, 0)
    )
    share = 0.2 * 0.1
    for seed in range(3):
        nb = scrutiny.neighbourhood(c, radius=0.01, samples=3000, seed=seed, starts=1)
        u = nb["u"][:, nb["perturbed"].index("mu")], nb["u"][:, nb["perturbed"].index("s")]
        inside = (u[0] > 0.6) & (u[1] < -0.8)
        n, k = len(inside), int(inside.sum())
        assert abs(k / n - share) <= 3 * math.sqrt(share * (1 - share) / n), (seed, k)
        # the planted window's points are where the box says: mu above x0 (1 + 0.6 %)
        mus = np.array([p["mu"] for p in nb["points"]])[inside]
        assert (mus > base["mu"] * (1 + 0.006) - 1e-12).all()


def test_robust_refuses_a_level_outside_0_1():
    with pytest.raises(ValueError, match="level must satisfy 0 < level < 1"):
        sn.robust(preset("fig11c"), start=(5.0, 0.0), samples=4, level=1.0)


def test_band_is_the_spread_of_one_parameter_changes_on_the_comparisons_segments():
    prm = preset("knife8")
    b = sn.band(prm, periods=160, segments=8)
    starts = st.segment_starts(prm, 0.5, 0.0, transient=200, segments=8, length=20)[:8]
    nom = st.reduced_statistics(prm, starts, 20, window=20)
    assert b["nominal"] == {k: nom[k] for k in sn.STATS}
    # both sides of each non-zero parameter, at half and at the whole 1 %
    assert {(r["param"], r["sign"]) for r in b["shifts"]} == {
        (n, s) for n in ("mu", "I0", "s", "eps", "nu1", "nu3") for s in (-1.0, -0.5, 0.5, 1.0)
    }
    up = next(r for r in b["shifts"] if (r["param"], r["sign"]) == ("mu", 1.0))
    at = st.reduced_statistics(prm.replace(mu=prm.mu * 1.01), starts, 20, window=20)
    assert up["p_rms"] == pytest.approx(at["p_rms"] - nom["p_rms"], rel=1e-12)
    for k in (*sn.STATS, "energy_distance"):
        assert b["band"][k] == max(abs(r[k]) for r in b["shifts"])
    with pytest.raises(ValueError, match="rel must satisfy 0 < rel <= 0.1"):
        sn.band(prm, rel=0.5)


def test_monotonic_tells_a_response_that_rises_and_falls():
    assert sn._monotonic([0.0, 0.1, 0.2, 0.3, 0.4], 0.01)
    assert sn._monotonic([0.0, 0.1, 0.095, 0.3, 0.4], 0.01)  # a dip within the noise
    # knife8's L1 along mu: both +1 % and -1 % lower it
    assert not sn._monotonic([0.60, 0.66, 0.68, 0.65, 0.61], 0.01)


def test_equivalent_change_is_a_range_where_it_is_not_unique():
    stats = sn.STATS
    err = {k: 0.01 for k in stats}
    shift = {k: 0.05 for k in stats}
    # two parameters whose slopes both reproduce the shift (parallel responses)
    slopes = {"mu": {k: 0.1 for k in stats}, "eps": {k: -0.05 for k in stats}}
    eq = sn.equivalent_change(shift, err, slopes)
    assert eq["reproduces"] and not eq["unique"] and eq["reproducing"] == ["eps", "mu"]
    assert eq["range"] == pytest.approx([-1.0, 0.5])
    # one parameter alone: unique, unless its response is not monotonic
    one = {"mu": slopes["mu"], "eps": {k: 0.0 for k in stats}}
    assert sn.equivalent_change(shift, err, one)["unique"]
    bent = {"mu": {k: k != "lyap" for k in stats}, "eps": {k: True for k in stats}}
    eq = sn.equivalent_change(shift, err, one, monotonic=bent)
    assert not eq["unique"] and eq["not_monotonic"] == ["mu"]
    text = sn.summary(
        {
            "knife": "k",
            "steps_per_period": 1,
            "passes": False,
            "agree": True,
            "sets": [],
            "equivalent": sn.equivalent_change(shift, err, slopes),
        }
    )
    assert "not unique (eps -1.00 %, mu +0.50 %; range -1.00 to +0.50 %)" in text


def _stats(shift, *, ed=0.01, floor=0.01, se=0.01):
    out = {"segment_set": 0, "periods": 2000, "energy_distance": ed, "energy_distance_floor": floor}
    for k in sn.STATS:
        out[f"{k}_reduced"] = 1.0
        out[f"{k}_fullbody"] = 1.0 + shift.get(k, 0.0)
        for e in ("fullbody", "reduced"):
            out[f"{k}_{e}_stderr"] = se
    return out


def test_judge_passes_inside_the_band_with_the_energy_distance_under_twice_the_floor():
    bnd = {
        "segment_set": 0,
        "periods": 2000,
        "band": {k: 0.1 for k in (*sn.STATS, "energy_distance")},
    }
    assert sn.judge(_stats({"p_rms": 0.09}), bnd)["passes"]
    j = sn.judge(_stats({"p_rms": 0.11}), bnd)
    assert not j["passes"] and not j["inside"]["p_rms"] and j["inside"]["lyap"]
    assert not sn.judge(_stats({}, ed=0.021, floor=0.01), bnd)["passes"]
    assert sn.judge(_stats({}, ed=0.0199, floor=0.01), bnd)["passes"]
    assert sn.judge(_stats({}), bnd)["error"]["lyap"] == pytest.approx(np.hypot(0.01, 0.01))
    with pytest.raises(ValueError, match="same segments"):
        sn.judge(_stats({}), dict(bnd, segment_set=1))


@pytest.mark.validation
def test_ideal_knife_passes_on_two_sets_through_the_cli(tmp_path, capsys):
    # the exact multiplier is the reduced model to 1e-9: its shifts are the comparison's
    # sampling noise, inside the band of +-1 % changes, on both sets
    out = tmp_path / "v.json"
    argv = ["validate", "--statistics", "--sensitivity", "--preset", "knife8", "--p0", "0.5"]
    assert main([*argv, "--periods", "160", "--workers", "2", "--out", str(out), "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["passes"] and res["agree"] and len(res["sets"]) == 2
    assert (
        res["steps_per_period"] == 1600 and res["equivalent"]["param"] in res["response"]["slopes"]
    )
    saved = json.loads(out.read_text())
    assert saved["passes"] and saved["command"].startswith("sleigh-mj validate")
    assert (tmp_path / "v.set0.json").exists() and (tmp_path / "v.set1.json").exists()


@pytest.mark.parametrize(
    "argv, msg",
    [
        (["validate", "--statistics", "--sensitivity", "--sets", "0"], "--sets"),
        (
            ["validate", "--statistics", "--sensitivity", "--periods", "16"],
            "--periods must be at least 24 for a verdict",
        ),
        (["validate", "--statistics", "--sets", "3"], "--sets is used only with --sensitivity"),
        (
            ["validate", "--statistics", "--sensitivity", "--segment-set", "1"],
            "--segment-set is used only with --statistics alone",
        ),
        (["validate", "--segment-set", "1"], "--segment-set is used only with --statistics"),
        (["robust", "--radius", "0.5"], "--radius"),
        (["robust", "--level", "1"], "--level must be a number with 0 < LEVEL < 1"),
    ],
)
def test_bad_input_is_one_line_naming_the_flag(argv, msg, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and msg in err[0], err


def test_cli_robust_json(capsys):
    argv = ["robust", "--preset", "fig11c", "--p0", "5", "--samples", "8", "--json"]
    assert main([*argv, "--level", "0.5"]) == 0
    r = json.loads(capsys.readouterr().out)
    for k in ("samples", "nonchaotic", "nonchaotic_share", "nonchaotic_upper95", "level"):
        assert isinstance(r[k], int | float), k
    assert r["samples"] == 8 and r["nonchaotic"] == 0 and r["level"] == 0.5
    # 0 of 8 bound the share by 1 - 0.05**(1/8) = 31 %: robust at 50 %, not at the 1 % default
    assert r["nonchaotic_upper95"] == pytest.approx(1 - 0.05 ** (1 / 8)) and r["robust"] is True
    assert r["periodic"] == [] and len(r["exponents"]) == 8 + 2 * 5 and r["radius"] == 0.01
    assert main(argv) == 0 and json.loads(capsys.readouterr().out)["robust"] is False


@pytest.mark.slow
def test_damper_verdicts_over_2000_periods():
    # the damper at its recommended k = 1000 (the knives guide's table): at Fig 11c (1600
    # steps) every shift inside the band and the energy distance under twice the floor on both
    # sets; at knife8 (4800 steps, chosen by the probe) the energy distance is 34 and 72 times
    # the floor and the sets' RMS q shifts leave the band
    tp = sn.TEST_POINTS["fig11c"]
    r = sn.knife_verdict(
        preset("fig11c"), knife="damper", p0=tp.start[0], q0=tp.start[1], workers=2
    )
    assert r["passes"] and r["agree"] and r["steps_per_period"] == 1600
    r = sn.knife_verdict(preset("knife8"), knife="damper", workers=2)
    assert not r["passes"] and r["agree"] and r["steps_per_period"] == 4800
    for s in r["sets"]:
        assert s["energy_distance"] > 10 * s["energy_distance_floor"] and not s["inside"]["q_rms"]


#: The knives guide's settings that pass at knife8 and Fig 11c (2000 periods on each of two
#: sets; "2h", a time constant of two steps, the floor): knife, drive (None: the yoke),
#: point, steps a period, settings, and each set's energy distance in units of its floor as
#: measured.
PASSING = [
    ("wheel", None, "fig11c", 1600, {"load": 4.0}, (1.1, 0.5)),
    (
        "wheel",
        None,
        "knife8",
        25600,
        {"load": 4.0, "solref": "2h", "yoke_solref": "2h"},
        (1.26, 0.96),
    ),
    (
        "skate",
        None,
        "fig11c",
        12800,
        {"load": 1.0, "solref": "2h", "yoke_solref": "2h"},
        (0.60, 0.32),
    ),
    ("damper", "prescribed", "knife8", 51200, {"k": 1e5}, (0.84, 0.86)),
]


@pytest.mark.slow
@pytest.mark.parametrize("knife, drive, point, steps, settings, energy", PASSING)
def test_the_settings_that_pass_at_the_test_points(knife, drive, point, steps, settings, energy):
    # each row: every shift inside the band and the energy distance under twice the floor, on
    # both sets, the energies within 30 % of the measured ones (Fig 11c from p = 5)
    h2 = 4 * np.pi / steps
    tp = sn.TEST_POINTS[point]
    r = sn.knife_verdict(
        preset(point),
        knife=knife,
        drive=drive,
        settings={k: (h2 if v == "2h" else v) for k, v in settings.items()},
        steps_per_period=steps,
        p0=tp.start[0],
        q0=tp.start[1],
        workers=2,
    )
    assert r["passes"] and r["agree"], [(s["inside"], s["energy_distance"]) for s in r["sets"]]
    for s, want in zip(r["sets"], energy):
        ratio = s["energy_distance"] / s["energy_distance_floor"]
        assert ratio == pytest.approx(want, rel=0.3), (ratio, want)


def _fake_verdict_parts(monkeypatch, calls, stop_at=None):
    """knife_verdict with its statistics, band and response replaced by stand-ins: what is
    tested is which sets run and which files are refused, not the numbers."""

    def fake_statistics(params, *, segment_set, out, **kw):
        if segment_set == stop_at:
            raise KeyboardInterrupt
        calls.append((kw["knife"], segment_set))
        with open(out, "w") as f:  # the statistics run's own result file
            f.write("{}")
        return SimpleNamespace(
            to_dict=lambda: {
                "steps_per_period": 1600,
                "segment_set": segment_set,
                "energy_distance": 0.1,
                "knife_settings": {},
            }
        )

    monkeypatch.setattr(sn._stats, "validate_statistics", fake_statistics)
    monkeypatch.setattr(sn, "band", lambda *a, segment_set, **k: {"segment_set": segment_set})
    monkeypatch.setattr(
        sn,
        "judge",
        lambda s, b: {
            "passes": True,
            "shift": dict.fromkeys(sn.STATS, 0.0),
            "error": dict.fromkeys(sn.STATS, 1.0),
        },
    )
    monkeypatch.setattr(
        sn, "response", lambda *a, **k: {"slopes": {}, "roughness": {}, "monotonic": {}}
    )
    monkeypatch.setattr(sn, "equivalent_change", lambda *a: {})


def test_a_verdict_resumes_its_finished_sets_and_refuses_a_foreign_study(tmp_path, monkeypatch):
    from sleigh_mj.errors import ArgumentError

    prm, out = preset("knife8"), str(tmp_path / "v.json")
    calls: list = []
    _fake_verdict_parts(monkeypatch, calls, stop_at=1)
    with pytest.raises(KeyboardInterrupt):  # stopped in set 1: set 0 is kept
        sn.knife_verdict(prm, knife="damper", out=out)
    assert calls == [("damper", 0)] and os.path.exists(out + ".parts/set0.json")
    # another knife, or a plain statistics run, into the unfinished out: refused, one line
    # naming out, before any work
    with pytest.raises(ArgumentError, match="unfinished verdict made with other arguments"):
        sn.knife_verdict(prm, knife="wheel", out=out)
    monkeypatch.undo()
    with pytest.raises(ArgumentError, match="unfinished statistics run") as e:
        st.validate_statistics(prm, periods=160, out=out)
    assert e.value.arg == "out" and "\n" not in str(e.value)
    assert "a 'validate --statistics --sensitivity' study" in str(e.value)
    assert calls == [("damper", 0)] and not os.path.exists(out)
    # the same verdict resumes: set 0 from its part, set 1 run; the folder goes, the sets'
    # statistics and the verdict stay
    _fake_verdict_parts(monkeypatch, calls)
    res = sn.knife_verdict(prm, knife="damper", out=out)
    assert calls == [("damper", 0), ("damper", 1)] and res["passes"]
    assert sorted(os.listdir(tmp_path)) == ["v.json", "v.set0.json", "v.set1.json"]
    assert json.load(open(tmp_path / "v.set0.json"))["segment_set"] == 0


def test_a_plain_statistics_run_in_progress_refuses_a_verdict_into_its_out(tmp_path):
    from sleigh_mj import store
    from sleigh_mj.errors import ArgumentError

    out = str(tmp_path / "mix.json")
    with store.SweepStore(out, {"command": "validate --statistics"}, what="statistics run"):
        pass  # an interrupted statistics run leaves its parts folder
    with pytest.raises(ArgumentError, match="unfinished verdict made with other arguments"):
        sn.knife_verdict(preset("fig11c"), knife="damper", p0=5.0, out=out)
    assert sorted(os.listdir(tmp_path)) == ["mix.json.parts"]


def test_robust_refuses_too_few_segments_by_name():
    with pytest.raises(ValueError, match="segments must be an integer >= 2, got 0"):
        sn.robust(preset("fig10g"), start=(0.5, 0.0), segments=0, samples=4)


def test_the_knife_verdicts_point_is_not_called_robust():
    # the preset the knife verdicts use was called robust8 while `robust` finds it not
    # robust at the 1 % level; its name and description now say what the tool measures,
    # and the old name is still accepted (not listed)
    from sleigh_mj.params import PRESET_NOTES, PRESETS

    assert preset("robust8") == preset("knife8") and "robust8" not in PRESETS
    note = PRESET_NOTES["knife8"]
    assert "not robust at the 1 % level" in note and "4 of 300" in note
