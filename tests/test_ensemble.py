"""Ensembles of starts (lyapunov --starts) and basin charts (chart --kind basins), issue 14."""

import json
import math
import os

import numpy as np
import pytest

from sleigh_mj import charts, chaos, kernels, preset, reduced
from sleigh_mj.cli import main


def test_ensemble_spread_agrees_with_independent_runs_fig11a():
    # Target: the per-start spread the ensemble reports (stderr_between * sqrt(N)) agrees
    # within a factor 1.5 with the spread of 8 independent single-start runs of the same
    # length (the starts of the issue), for both exponents
    prm = preset("fig11a")
    n, periods = 32, 20000
    e = chaos.lyapunov_ensemble(prm, 5.0, 0.0, starts=n, transient=1000, periods=periods)
    assert e["escaped"] == 0 and e["regime"] == "chaotic"
    m = e["members"]
    assert m >= 24  # nearly all on the one chaotic attractor
    runs = [chaos.lyapunov(prm, p0, 0.0, transient=1000, periods=periods)
            for p0 in (5, 4, 3, 2, 1, -1, -2, -3)]
    singles = np.array([r.exponents for r in runs])
    # each single run's own batch-means error (README: 0.0016 to 0.0066; most below the
    # spread of 0.0040 between them)
    se_own = [r.stderr[0] for r in runs]
    assert min(se_own) == pytest.approx(0.0016, rel=0.2)
    assert max(se_own) == pytest.approx(0.0066, rel=0.2)
    assert sorted(se_own)[5:7] == pytest.approx([0.0027, 0.0048], rel=0.2)
    spread_singles = singles.std(axis=0, ddof=1)
    spread_ens = e["stderr_between"] * math.sqrt(m)
    ratio = spread_ens / spread_singles
    assert ((1 / 1.5 <= ratio) & (ratio <= 1.5)).all(), (spread_ens, spread_singles)
    # and the means agree within their combined errors; the paper's 1.54 is inside 3 errors
    se_singles = spread_singles / math.sqrt(8)
    assert (np.abs(e["exponents"] - singles.mean(axis=0))
            <= 3 * np.hypot(e["stderr"], se_singles)).all()
    assert abs(e["kaplan_yorke"] - 1.54) <= 3 * e["kaplan_yorke_stderr"] + 0.01
    # the README's numbers for this run (`lyapunov --preset fig11a --p0 5 --starts 32
    # --transient 1000 --periods 20000`), each within its stated error or 10 % of a spread
    assert m == 32
    assert e["exponents"][0] == pytest.approx(0.22907, abs=0.00075)
    assert e["exponents"][1] == pytest.approx(-0.4261, abs=0.0027)
    assert e["kaplan_yorke"] == pytest.approx(1.5376, abs=0.0038)
    assert spread_ens == pytest.approx([0.0042, 0.0142], rel=0.1)
    assert spread_singles == pytest.approx([0.0040, 0.0137], rel=0.1)
    se1 = np.array([s["stderr"][0] for s in e["per_start"]])
    assert np.median(se1) == pytest.approx(0.0026, rel=0.2)
    assert se1.max() == pytest.approx(0.017, rel=0.2)
    assert np.sqrt((se1**2).mean()) == pytest.approx(0.0043, rel=0.2)


def test_ensemble_statistics_follow_their_definitions():
    prm = preset("fig11a")
    e = chaos.lyapunov_ensemble(prm, 5.0, 0.0, starts=12, spread=0.2, transient=300,
                                periods=600, batches=10, seed=3)
    mem = [s for s in e["per_start"] if s["attractor"] == 0]
    E = np.array([s["exponents"] for s in mem])
    SE = np.array([s["stderr"] for s in mem])
    k = len(mem)
    assert e["members"] == k
    np.testing.assert_allclose(e["exponents"], E.mean(axis=0), rtol=1e-14)
    np.testing.assert_allclose(e["stderr_between"], E.std(axis=0, ddof=1) / math.sqrt(k),
                               rtol=1e-12)
    np.testing.assert_allclose(e["stderr_within"], np.sqrt((SE**2).mean(axis=0) / k),
                               rtol=1e-12)
    np.testing.assert_array_equal(e["stderr"], np.maximum(e["stderr_within"],
                                                          e["stderr_between"]))
    ky = np.array([chaos.kaplan_yorke(x) for x in E])
    assert e["kaplan_yorke_stderr_between"] == pytest.approx(ky.std(ddof=1) / math.sqrt(k))
    assert e["kaplan_yorke_stderr"] >= e["kaplan_yorke_stderr_between"]
    assert e["kaplan_yorke"] == chaos.kaplan_yorke(e["exponents"])
    # starts: the attractor point after the transient, offsets up to R, the first exact
    centre = reduced.poincare_map(prm, 5.0, 0.0, 300)[-1]
    np.testing.assert_allclose(e["centre"], centre, rtol=1e-12)
    st = np.array([s["start"] for s in e["per_start"]])
    np.testing.assert_array_equal(st[0], e["centre"])
    assert (np.abs(st - e["centre"]) <= 0.2).all() and np.abs(st[1:] - e["centre"]).min() > 0
    # each start's numbers are those of its orbit run alone; fixed seed: same numbers
    one = chaos.lyapunov(prm, *st[5], transient=300, periods=600)
    np.testing.assert_array_equal(one.exponents, e["per_start"][5]["exponents"])
    again = chaos.lyapunov_ensemble(prm, 5.0, 0.0, starts=12, spread=0.2, transient=300,
                                    periods=600, seed=3)
    np.testing.assert_array_equal(again["exponents"], e["exponents"])
    other = chaos.lyapunov_ensemble(prm, 5.0, 0.0, starts=12, spread=0.2, transient=300,
                                    periods=600, seed=4)
    assert not np.array_equal(other["exponents"], e["exponents"])
    g = chaos.lyapunov_ensemble(prm, 5.0, 0.0, starts=3, origin="given", transient=300,
                                periods=600)
    np.testing.assert_array_equal(g["per_start"][0]["start"], [5.0, 0.0])


def test_ensemble_finds_the_two_coexisting_asymmetric_attractors_fig10d():
    # Fig 10d: asymmetric chaos, so the mirror attractor coexists.  Their point sets,
    # continued 20000 periods, are 0.1 apart at least (measured); the ensemble keeps them
    # apart and averages only the main one
    prm = preset("fig10d")
    e = chaos.lyapunov_ensemble(prm, 0.5, 0.0, starts=32, transient=1000, periods=3000)
    atts = e["attractors"]
    assert len(atts) == 2 and all(a["regime"] == "chaotic" for a in atts)
    assert sum(a["count"] for a in atts) == 32 and sum(a["share"] for a in atts) == 1.0
    assert atts[0]["count"] == atts[1]["count"] == 16  # the README's 16/16 split
    assert np.hypot(*(atts[0]["centre"] - atts[1]["centre"])) > 0.3
    # same exponents within errors: the mirror images of one another
    assert abs(atts[0]["exponents"][0] - atts[1]["exponents"][0]) < 0.02
    mem = [s["exponents"] for s in e["per_start"] if s["attractor"] == 0]
    np.testing.assert_allclose(e["exponents"], np.mean(mem, axis=0), rtol=1e-14)
    assert e["members"] == atts[0]["count"]


def test_escaped_orbits_are_counted_and_named_not_averaged():
    e = chaos.lyapunov_ensemble(preset("fig5a"), 0.1, 0.1, starts=5, origin="given",
                                transient=100, periods=50)  # s = 0: unbounded growth
    assert e["escaped"] == 5 and e["escaped_starts"] == [0, 1, 2, 3, 4]
    assert e["members"] == 0 and e["regime"] == "escape" and np.isnan(e["exponents"]).all()
    assert all(s["escaped"] and s["attractor"] is None for s in e["per_start"])
    with pytest.raises(reduced.DivergenceError, match="escaped during the transient"):
        chaos.lyapunov_ensemble(preset("fig5a"), 0.1, 0.1, starts=5, transient=200,
                                periods=50)  # the orbit escapes after 123 periods
    # synthetic: escaped and non-finite orbits get no label and do not enter any mean
    tails = np.zeros((40, 2, 4))
    tails[:, :, 1] = 1.0
    ex = np.array([[-0.5, -0.5, math.nan, -0.2], [-1.0, -1.0, math.nan, -1.0]])
    labels, atts = chaos.identify_attractors(tails, ex, np.zeros((2, 4)),
                                             np.array([False, False, False, True]))
    assert list(labels) == [0, 1, -1, -1]
    assert [a["share"] for a in atts] == [0.25, 0.25]
    assert atts[0]["exponents"].tolist() == [-0.5, -1.0]


def test_identify_attractors_rules():
    k = np.arange(64)
    rng = np.random.default_rng(2)
    # the same period-3 cycle seen at two phases is one attractor; another cycle is not
    c = np.column_stack([np.cos(2 * np.pi * k / 3), np.sin(2 * np.pi * k / 3)])
    c_shift = np.roll(c, 1, axis=0)
    c_other = c * 1.01
    fixed = np.tile([[0.3, -0.2]], (64, 1))
    # two chaotic clouds with the same exponents, far apart, and one cloud twice
    cloud = rng.normal(size=(64, 2))
    cloud2 = rng.normal(size=(64, 2))
    far = rng.normal(size=(64, 2)) + [10.0, 0.0]
    tails = np.stack([c, fixed, c_shift, cloud, far, cloud2, c_other], axis=2)
    ex = np.array([[-0.1, -0.2, -0.1, 0.3, 0.3, 0.31, -0.1],
                   [-0.3, -0.4, -0.3, -0.6, -0.6, -0.6, -0.3]])
    se = np.full((2, 7), 0.01)
    labels, atts = chaos.identify_attractors(tails, ex, se, np.zeros(7, bool))
    L = labels.tolist()
    assert L[0] == L[2] != L[6] and L[3] == L[5] != L[4] and len(set(L)) == 5
    big = [a for a in atts if a["count"] == 2]
    assert {a["regime"] for a in big} == {"period-3", "chaotic"}
    assert atts[0]["count"] == 2 and atts[-1]["count"] == 1
    cyc = atts[L[0]]
    assert cyc["period"] == 3 and cyc["point"][0] == pytest.approx(-0.5)  # smallest p
    assert atts[L[1]]["label"].startswith("fixed point (0.3, -0.2)")
    # exponents that differ beyond their errors in the same place: another attractor
    ex2 = ex.copy()
    ex2[0, 5] = 0.5
    labels2, _ = chaos.identify_attractors(tails, ex2, se, np.zeros(7, bool))
    assert labels2[5] != labels2[3]


def test_basin_chart_labels_resume_and_workers(tmp_path, interrupt_second_chunk):
    prm = preset("fig10d")
    kw = dict(transient=300, periods=300)
    one = charts.basins(prm, (-3.0, -1.0, 8), (-1.0, 0.5, 5), out=str(tmp_path / "a.npz"),
                        workers=1, **kw)
    two = charts.basins(prm, (-3.0, -1.0, 8), (-1.0, 0.5, 5), out=str(tmp_path / "b.npz"),
                        workers=2, **kw)
    for key in ("basin", "regime", "L1", "escaped"):
        np.testing.assert_array_equal(one[key], two[key])
    assert one["basin"].shape == (5, 8)
    fr = one["basin_fractions"]
    assert sum(fr.values()) == pytest.approx(1.0) and "escape" in fr
    assert fr["escape"] == one["escaped"].mean()
    for i, a in enumerate(one["attractors"]):
        assert a["share"] == pytest.approx((one["basin"] == i).mean())
    # every point's numbers are those of its start run alone (the chart's axes are starts)
    j, i = 2, 3
    r = chaos.lyapunov_batch(kernels.pack(prm)[:, None], [one["x"][i]], [one["y"][j]],
                             batches=5, **kw)
    assert one["L1"][j, i] == r["exponents"][0, 0]
    # resume after an interrupt: same labels
    out = str(tmp_path / "c.npz")
    with interrupt_second_chunk(), pytest.raises(KeyboardInterrupt):
        charts.basins(prm, (-3.0, -1.0, 8), (-1.0, 0.5, 5), out=out, workers=1, **kw)
    three = charts.basins(prm, (-3.0, -1.0, 8), (-1.0, 0.5, 5), out=out, workers=1, **kw)
    np.testing.assert_array_equal(one["basin"], three["basin"])
    with np.load(out) as z:
        meta = json.loads(str(z["meta_json"]))
    assert meta["basin_fractions"] == pytest.approx(fr)
    png = tmp_path / "b.png"
    charts.plot_chart(one, kind="basins", x_name="p0", y_name="q0", path=str(png))
    assert png.stat().st_size > 5000


def test_cli_lyapunov_starts_and_chart_basins(tmp_path, capsys):
    assert main(["lyapunov", "--preset", "fig11a", "--p0", "5", "--starts", "6",
                 "--transient", "200", "--periods", "400", "--json"]) == 0
    js = json.loads(capsys.readouterr().out)
    for k in ("exponents", "stderr", "kaplan_yorke", "regime", "final_state", "history",
              "stderr_within", "stderr_between", "kaplan_yorke_stderr", "per_start",
              "attractors", "escaped", "escaped_starts"):
        assert k in js, k
    assert len(js["per_start"]) == 6 and js["starts"] == 6
    assert {"exponents", "regime", "final_state", "start"} <= set(js["per_start"][0])
    assert {"share", "regime", "exponents", "point"} <= set(js["attractors"][0])
    out, png = tmp_path / "b.npz", tmp_path / "b.png"
    assert main(["chart", "--kind", "basins", "--preset", "fig10a", "--x", "p0:-1:1:4",
                 "--y", "q0:-0.5:0.5:3", "--transient", "100", "--periods", "50",
                 "--out", str(out), "--png", str(png), "--workers", "1", "--json"]) == 0
    js = json.loads(capsys.readouterr().out)
    assert js["shape"] == [3, 4] and out.exists() and png.exists()
    assert sum(js["basin_fractions"].values()) == pytest.approx(1.0)
    # lyapunov and regime charts over initial conditions work too (one axis a parameter)
    assert main(["chart", "--kind", "lyapunov", "--preset", "fig10a", "--x", "p0:-1:1:3",
                 "--y", "mu:0.7:0.8:2", "--transient", "50", "--periods", "20",
                 "--out", str(tmp_path / "l.npz"), "--workers", "1", "--json"]) == 0
    reg = charts.chart("regime", preset("fig10a"), ("p0", -1.0, 1.0, 3), ("q0", -0.2, 0.2, 2),
                       out=str(tmp_path / "r.npz"), transient=300, periods=50, workers=1)
    assert (reg["regime"] == 1).all()  # Fig 10a: every start reaches the fixed point
    capsys.readouterr()
    for argv, flag in ((["--kind", "basins", "--x", "mu:0.7:0.8:3", "--y", "q0:0:1:2"],
                        "--kind basins"),
                       (["--kind", "instability", "--x", "p0:0:1:3", "--y", "mu:0.7:0.8:2"],
                        "--kind instability"),
                       (["--kind", "basins", "--x", "p9:0:1:3", "--y", "q0:0:1:2"], "--x")):
        bad = tmp_path / "bad.npz"
        assert main(["chart", *argv, "--out", str(bad)]) == 2
        err = capsys.readouterr().err
        assert flag in err and len(err.strip().splitlines()) == 1
        assert not bad.exists() and not os.path.exists(str(bad) + ".parts")
    assert main(["lyapunov", "--starts", "4", "--start-spread", "0"]) == 2
    assert "--start-spread" in capsys.readouterr().err


@pytest.mark.slow
def test_fig11b_basin_shares_at_full_size(tmp_path):
    """The README's Fig 11b basin chart (100 x 100 starts, p0 in [-6, 6], q0 in [-2, 2],
    1000 + 1000 periods, about 30 s): 96.93 % on the fixed point (0.2487, 0.0158), 2.77 %
    quasi-periodic, 0.30 % chaotic with L1 = 0.00205, no escape (each share within two
    starts, 0.02 %); the 307 starts off the fixed point, continued 20000 periods, all reach
    it."""
    prm = preset("fig11b")
    bas = charts.basins(prm, (-6.0, 6.0, 100), (-2.0, 2.0, 100), out=str(tmp_path / "b.npz"),
                        transient=1000, periods=1000, workers=2)
    atts = bas["attractors"]
    shares = {a["regime"]: 0.0 for a in atts}
    for a in atts:
        shares[a["regime"]] += a["share"]
    assert not bas["escaped"].any()
    assert atts[0]["regime"] == "fixed point"
    assert atts[0]["point"] == pytest.approx([0.2487, 0.0158], abs=1e-4)
    assert shares["fixed point"] == pytest.approx(0.9693, abs=2e-4)
    assert shares["quasiperiodic"] == pytest.approx(0.0277, abs=2e-4)
    assert shares["chaotic"] == pytest.approx(0.0030, abs=2e-4)
    L1 = [a["exponents"][0] for a in atts if a["regime"] == "chaotic"]
    assert max(L1) == pytest.approx(0.00205, abs=1e-4)
    X, Y = np.meshgrid(bas["x"], bas["y"])
    off = bas["basin"] != 0
    assert int(off.sum()) == 307
    end, alive = reduced.poincare_batch(np.repeat(kernels.pack(prm)[:, None], 307, axis=1),
                                        X[off], Y[off], periods=20000)
    assert alive.all()
    assert np.abs(end[-1] - np.array(atts[0]["point"])[:, None]).max() < 1e-3
