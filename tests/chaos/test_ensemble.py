"""Ensembles of starts (lyapunov --starts) and basin charts (chart --kind basins), issue 14."""

import dataclasses
import json
import math
import os

import numpy as np
import pytest

from sleigh_mj import chaos, charts, kernels, limits, preset, reduced
from sleigh_mj.cli import main


@pytest.mark.validation
def test_ensemble_spread_agrees_with_independent_runs_fig11a():
    # Target: the per-start spread the ensemble reports (stderr_between * sqrt(N)) agrees
    # within a factor 1.5 with the spread of 8 independent single-start runs of the same
    # length (the starts of the issue), for both exponents
    prm = preset("fig11a")
    n, periods = 32, 20000
    e = chaos.lyapunov_ensemble(prm, 5.0, 0.0, starts=n, transient=1000, periods=periods)
    assert e.escaped == 0 and e.regime == "chaotic"
    m = e.members
    assert m >= 24  # nearly all on the one chaotic attractor
    runs = [
        chaos.lyapunov(prm, p0, 0.0, transient=1000, periods=periods)
        for p0 in (5, 4, 3, 2, 1, -1, -2, -3)
    ]
    singles = np.array([r.exponents for r in runs])
    # each single run's own batch-means error (README: 0.0016 to 0.0066; most below the
    # spread of 0.0040 between them)
    se_own = [r.stderr[0] for r in runs]
    assert min(se_own) == pytest.approx(0.0016, rel=0.2)
    assert max(se_own) == pytest.approx(0.0066, rel=0.2)
    assert sorted(se_own)[5:7] == pytest.approx([0.0027, 0.0048], rel=0.2)
    spread_singles = singles.std(axis=0, ddof=1)
    spread_ens = e.stderr_between * math.sqrt(m)
    ratio = spread_ens / spread_singles
    assert ((1 / 1.5 <= ratio) & (ratio <= 1.5)).all(), (spread_ens, spread_singles)
    # and the means agree within their combined errors; the paper's 1.54 is inside 3 errors
    se_singles = spread_singles / math.sqrt(8)
    assert (np.abs(e.exponents - singles.mean(axis=0)) <= 3 * np.hypot(e.stderr, se_singles)).all()
    assert abs(e.kaplan_yorke - 1.54) <= 3 * e.kaplan_yorke_stderr + 0.01
    # the README's numbers for this run (`lyapunov --preset fig11a --p0 5 --starts 32
    # --transient 1000 --periods 20000`), each within its stated error or 10 % of a spread
    assert m == 32
    assert e.exponents[0] == pytest.approx(0.22907, abs=0.00075)
    assert e.exponents[1] == pytest.approx(-0.4261, abs=0.0027)
    assert e.kaplan_yorke == pytest.approx(1.5376, abs=0.0038)
    assert spread_ens == pytest.approx([0.0042, 0.0142], rel=0.1)
    assert spread_singles == pytest.approx([0.0040, 0.0137], rel=0.1)
    se1 = np.array([s["stderr"][0] for s in e.per_start])
    assert np.median(se1) == pytest.approx(0.0026, rel=0.2)
    assert se1.max() == pytest.approx(0.017, rel=0.2)
    assert np.sqrt((se1**2).mean()) == pytest.approx(0.0043, rel=0.2)


def test_ensemble_statistics_follow_their_definitions():
    prm = preset("fig11a")
    e = chaos.lyapunov_ensemble(
        prm, 5.0, 0.0, starts=12, spread=0.2, transient=300, periods=600, batches=10, seed=3
    )
    mem = [s for s in e.per_start if s["attractor"] == 0]
    E = np.array([s["exponents"] for s in mem])
    SE = np.array([s["stderr"] for s in mem])
    k = len(mem)
    assert e.members == k
    np.testing.assert_allclose(e.exponents, E.mean(axis=0), rtol=1e-14)
    np.testing.assert_allclose(e.stderr_between, E.std(axis=0, ddof=1) / math.sqrt(k), rtol=1e-12)
    np.testing.assert_allclose(e.stderr_within, np.sqrt((SE**2).mean(axis=0) / k), rtol=1e-12)
    np.testing.assert_array_equal(e.stderr, np.maximum(e.stderr_within, e.stderr_between))
    ky = np.array([chaos.kaplan_yorke(x) for x in E])
    assert e.kaplan_yorke_stderr_between == pytest.approx(ky.std(ddof=1) / math.sqrt(k))
    assert e.kaplan_yorke_stderr >= e.kaplan_yorke_stderr_between
    assert e.kaplan_yorke == chaos.kaplan_yorke(e.exponents)
    # starts: the attractor point after the transient, offsets up to R, the first exact
    centre = reduced.poincare_map(prm, 5.0, 0.0, 300)[-1]
    np.testing.assert_allclose(e.centre, centre, rtol=1e-12)
    st = np.array([s["start"] for s in e.per_start])
    np.testing.assert_array_equal(st[0], e.centre)
    assert (np.abs(st - e.centre) <= 0.2).all() and np.abs(st[1:] - e.centre).min() > 0
    # each start's numbers are those of its orbit run alone; fixed seed: same numbers
    one = chaos.lyapunov(prm, *st[5], transient=300, periods=600)
    np.testing.assert_array_equal(one.exponents, e.per_start[5]["exponents"])
    again = chaos.lyapunov_ensemble(
        prm, 5.0, 0.0, starts=12, spread=0.2, transient=300, periods=600, seed=3
    )
    np.testing.assert_array_equal(again.exponents, e.exponents)
    other = chaos.lyapunov_ensemble(
        prm, 5.0, 0.0, starts=12, spread=0.2, transient=300, periods=600, seed=4
    )
    assert not np.array_equal(other.exponents, e.exponents)
    g = chaos.lyapunov_ensemble(prm, 5.0, 0.0, starts=3, origin="given", transient=300, periods=600)
    np.testing.assert_array_equal(g.per_start[0]["start"], [5.0, 0.0])


def test_the_ensembles_json_is_the_librarys_result(capsys):
    # lyapunov --starts N --json prints EnsembleResult.to_dict(): every field, the history
    # as [periods, L1, L2] rows, each attractor by its ATTRACTOR_KEYS, the same numbers
    prm = preset("fig11a")
    e = chaos.lyapunov_ensemble(prm, 5.0, 0.0, starts=3, transient=20, periods=40, seed=2)
    d = e.to_dict()
    assert list(d) == [f.name for f in dataclasses.fields(e)]
    assert d["params"] == prm.as_dict() and d["steps"] == kernels.steps_for(prm)
    assert d["history"][-1] == [40, *e.history[-1, 1:]]
    assert all(list(a) == list(chaos.ATTRACTOR_KEYS) for a in d["attractors"])
    argv = ["lyapunov", "--preset", "fig11a", "--p0", "5", "--starts", "3", "--seed", "2"]
    assert main([*argv, "--transient", "20", "--periods", "40", "--json"]) == 0
    js = json.loads(capsys.readouterr().out)
    assert set(js) == set(d) | {"mujoco_version"}
    assert js["exponents"] == e.exponents.tolist() and js["members"] == e.members


def test_ensemble_finds_the_two_coexisting_asymmetric_attractors_fig10d():
    # Fig 10d: asymmetric chaos, so the mirror attractor coexists.  Their point sets,
    # continued 20000 periods, are 0.1 apart at least (measured); the ensemble keeps them
    # apart and averages only the main one
    prm = preset("fig10d")
    e = chaos.lyapunov_ensemble(prm, 0.5, 0.0, starts=32, transient=1000, periods=3000)
    atts = e.attractors
    assert len(atts) == 2 and all(a["regime"] == "chaotic" for a in atts)
    assert sum(a["count"] for a in atts) == 32 and sum(a["share"] for a in atts) == 1.0
    assert atts[0]["count"] == atts[1]["count"] == 16  # the README's 16/16 split
    assert np.hypot(*(atts[0]["centre"] - atts[1]["centre"])) > 0.3
    # same exponents within errors: the mirror images of one another
    assert abs(atts[0]["exponents"][0] - atts[1]["exponents"][0]) < 0.02
    mem = [s["exponents"] for s in e.per_start if s["attractor"] == 0]
    np.testing.assert_allclose(e.exponents, np.mean(mem, axis=0), rtol=1e-14)
    assert e.members == atts[0]["count"]


def test_escaped_orbits_are_counted_and_named_not_averaged():
    e = chaos.lyapunov_ensemble(
        preset("fig5a"), 0.1, 0.1, starts=5, origin="given", transient=100, periods=50
    )  # s = 0: unbounded growth
    assert e.escaped == 5 and e.escaped_starts == [0, 1, 2, 3, 4]
    assert e.members == 0 and e.regime == "escape" and np.isnan(e.exponents).all()
    assert all(s["escaped"] and s["attractor"] is None for s in e.per_start)
    with pytest.raises(reduced.DivergenceError, match="escaped during the transient"):
        chaos.lyapunov_ensemble(
            preset("fig5a"), 0.1, 0.1, starts=5, transient=200, periods=50
        )  # the orbit escapes after 123 periods
    # synthetic: escaped and non-finite orbits get no label and do not enter any mean
    tails = np.zeros((40, 2, 4))
    tails[:, :, 1] = 1.0
    ex = np.array([[-0.5, -0.5, math.nan, -0.2], [-1.0, -1.0, math.nan, -1.0]])
    labels, atts = chaos.identify_attractors(
        tails, ex, np.zeros((2, 4)), np.array([False, False, False, True])
    )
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
    ex = np.array(
        [[-0.1, -0.2, -0.1, 0.3, 0.3, 0.31, -0.1], [-0.3, -0.4, -0.3, -0.6, -0.6, -0.6, -0.3]]
    )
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
    one = charts.basins(
        prm, (-3.0, -1.0, 8), (-1.0, 0.5, 5), out=str(tmp_path / "a.npz"), workers=1, **kw
    )
    two = charts.basins(
        prm, (-3.0, -1.0, 8), (-1.0, 0.5, 5), out=str(tmp_path / "b.npz"), workers=2, **kw
    )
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
    r = chaos.lyapunov_batch(
        kernels.pack(prm)[:, None], [one["x"][i]], [one["y"][j]], batches=5, **kw
    )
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
    assert (
        main(
            [
                "lyapunov",
                "--preset",
                "fig11a",
                "--p0",
                "5",
                "--starts",
                "6",
                "--transient",
                "200",
                "--periods",
                "400",
                "--json",
            ]
        )
        == 0
    )
    js = json.loads(capsys.readouterr().out)
    for k in (
        "exponents",
        "stderr",
        "kaplan_yorke",
        "regime",
        "final_state",
        "history",
        "stderr_within",
        "stderr_between",
        "kaplan_yorke_stderr",
        "per_start",
        "attractors",
        "escaped",
        "escaped_starts",
    ):
        assert k in js, k
    assert len(js["per_start"]) == 6 and js["starts"] == 6
    assert {"exponents", "regime", "final_state", "start"} <= set(js["per_start"][0])
    assert {"share", "regime", "exponents", "point"} <= set(js["attractors"][0])
    out, png = tmp_path / "b.npz", tmp_path / "b.png"
    assert (
        main(
            [
                "chart",
                "--kind",
                "basins",
                "--preset",
                "fig10a",
                "--x",
                "p0:-1:1:4",
                "--y",
                "q0:-0.5:0.5:3",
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
    js = json.loads(capsys.readouterr().out)
    assert js["shape"] == [3, 4] and out.exists() and png.exists()
    assert sum(js["basin_fractions"].values()) == pytest.approx(1.0)
    # lyapunov and regime charts over initial conditions work too (one axis a parameter)
    assert (
        main(
            [
                "chart",
                "--kind",
                "lyapunov",
                "--preset",
                "fig10a",
                "--x",
                "p0:-1:1:3",
                "--y",
                "mu:0.7:0.8:2",
                "--transient",
                "50",
                "--periods",
                "20",
                "--out",
                str(tmp_path / "l.npz"),
                "--workers",
                "1",
                "--json",
            ]
        )
        == 0
    )
    reg = charts.chart(
        "regime",
        preset("fig10a"),
        ("p0", -1.0, 1.0, 3),
        ("q0", -0.2, 0.2, 2),
        out=str(tmp_path / "r.npz"),
        transient=300,
        periods=50,
        workers=1,
    )
    assert (reg["regime"] == 1).all()  # Fig 10a: every start reaches the fixed point
    capsys.readouterr()
    for argv, flag in (
        (["--kind", "basins", "--x", "mu:0.7:0.8:3", "--y", "q0:0:1:2"], "--kind basins"),
        (["--kind", "instability", "--x", "p0:0:1:3", "--y", "mu:0.7:0.8:2"], "--kind instability"),
        (["--kind", "basins", "--x", "p9:0:1:3", "--y", "q0:0:1:2"], "--x"),
    ):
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
    bas = charts.basins(
        prm,
        (-6.0, 6.0, 100),
        (-2.0, 2.0, 100),
        out=str(tmp_path / "b.npz"),
        transient=1000,
        periods=1000,
        workers=2,
    )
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
    end, alive = reduced.poincare_batch(
        np.repeat(kernels.pack(prm)[:, None], 307, axis=1), X[off], Y[off], periods=20000
    )
    assert alive.all()
    assert np.abs(end[-1] - np.array(atts[0]["point"])[:, None]).max() < 1e-3


# --- the attractor labelling: its candidate search against the rule it replaces ---------


def _identify_before(  # noqa: C901
    tails: np.ndarray,
    exponents: np.ndarray,
    stderr: np.ndarray,
    escaped: np.ndarray,
    *,
    codes: np.ndarray | None = None,
) -> tuple[np.ndarray, list]:
    """The rule as it was before the candidate search (the reference: every earlier
    attractor of the regime tested in order)."""
    from scipy.spatial import cKDTree

    M, _, B = tails.shape
    if codes is None:
        codes = chaos.classify_batch(tails, exponents, escaped)
    labels = np.full(B, -1, dtype=np.int64)
    groups = []
    for b in range(B):
        e, se = exponents[:, b], stderr[:, b]
        code = int(codes[b])
        if escaped[b] or code == chaos.REGIMES["escape"] or not np.isfinite(e).all():
            continue
        tail = np.asarray(tails[:, :, b], dtype=np.float64)
        period = code if 1 <= code <= chaos.MAX_PERIOD else 0
        cyc = tail[-period:] if period else None
        found = -1
        for g, G in enumerate(groups):
            if G["code"] != code:
                continue
            if cyc is not None:
                if chaos.attractors._same_cycle(cyc, G["points"]):
                    found = g
                    break
                continue
            lo, hi = G["lo"], G["hi"]
            size = float(np.hypot(*(hi - lo)))
            d = float(np.median(G["tree"].query(tail, k=1)[0]))
            if d > chaos.LOCATION_FRACTION * size:
                continue
            n = G["n"]
            mean = G["s1"] / n
            spread = np.sqrt(G["se2"] / n)
            if n >= 3:
                spread = np.maximum(
                    spread, np.sqrt(np.maximum(G["s2"] / n - mean**2, 0.0) * n / (n - 1))
                )
            if (np.abs(e - mean) <= chaos.EXPONENT_Z * np.sqrt(se**2 + spread**2)).all():
                found = g
                break
        if found < 0:
            G = {
                "code": code,
                "period": period,
                "first": b,
                "cloud": [tail],
                "n": 0,
                "s1": np.zeros(2),
                "s2": np.zeros(2),
                "se2": np.zeros(2),
            }
            if cyc is not None:
                G["points"] = cyc
            groups.append(G)
            found = len(groups) - 1
        elif cyc is None and len(groups[found]["cloud"]) < chaos.CLOUD_MEMBERS:
            groups[found]["cloud"].append(tail)
        G = groups[found]
        if cyc is None and len(G["cloud"]) != G.get("ncloud"):
            pts = np.concatenate(G["cloud"])
            G["tree"], G["ncloud"] = cKDTree(pts), len(G["cloud"])
            G["lo"], G["hi"] = pts.min(axis=0), pts.max(axis=0)
        G["n"] += 1
        G["s1"] = G["s1"] + e
        G["s2"] = G["s2"] + e * e
        G["se2"] = G["se2"] + np.where(np.isfinite(se), se, 0.0) ** 2
        labels[b] = found
    order = sorted(range(len(groups)), key=lambda g: (-groups[g]["n"], groups[g]["first"]))
    new = np.full(max(len(groups), 1), -1, dtype=np.int64)
    new[order] = np.arange(len(groups))
    labels = np.where(labels >= 0, new[np.maximum(labels, 0)], -1)
    out = []
    for g in order:
        G = groups[g]
        n = G["n"]
        mean = G["s1"] / n
        sd = (
            np.sqrt(np.maximum(G["s2"] / n - mean**2, 0.0) * n / (n - 1))
            if n > 1
            else np.full(2, np.nan)
        )
        cloud = np.concatenate(G["cloud"])
        kind = chaos.attractors._kind(G["code"])
        if "points" in G:
            pts = G["points"]
            point = pts[np.lexsort((pts[:, 1], pts[:, 0]))[0]]
            where = f"({point[0]:.4g}, {point[1]:.4g})"
            label = (
                f"fixed point {where}"
                if G["period"] == 1
                else f"period-{G['period']} through {where}"
            )
        else:
            pts = None
            point = G["cloud"][0][-1]
            c = cloud.mean(axis=0)
            label = f"{kind}, L1 = {mean[0]:.3g}, around ({c[0]:.3g}, {c[1]:.3g})"
        out.append(
            {
                "regime": kind,
                "code": int(G["code"]),
                "period": int(G["period"]),
                "count": int(n),
                "share": n / B,
                "exponents": mean,
                "exponents_spread": sd,
                "point": np.array(point, float),
                "points": pts,
                "centre": cloud.mean(axis=0),
                "extent": 0.5 * (cloud.max(axis=0) - cloud.min(axis=0)),
                "first": int(G["first"]),
                "label": label,
            }
        )
    return labels, out


def _same_labelling(a, b):
    assert np.array_equal(a[0], b[0])
    assert len(a[1]) == len(b[1])
    for x, y in zip(a[1], b[1]):
        assert x.keys() == y.keys()
        for k in x:
            if isinstance(x[k], np.ndarray) or isinstance(y[k], np.ndarray):
                assert np.array_equal(x[k], y[k], equal_nan=True), k
            else:
                assert x[k] == y[k] or (x[k] != x[k] and y[k] != y[k]), k


def _synthetic_orbits(rng, B, M=64, *, centres=6, spread=1.0):
    """Tails, codes, exponents, errors and escapes of ``B`` made-up orbits on a few
    attractors each of cycles (periods 1 and 3) and of clouds (codes 0, 17, 18), placed
    about the tolerances of the rule so that both sides of each test occur: cycle points
    moved by 0 to 2 tolerances, clouds moved by 0 to 10 % of their size and exponents by
    0 to 8 combined errors, and small clusters 0 to 12 % of a cloud's size beyond its
    bounding box."""
    tails = np.empty((M, 2, B))
    codes = np.empty(B, np.int16)
    ex = np.empty((2, B))
    se = rng.uniform(0.001, 0.01, (2, B))
    cyc_c = rng.uniform(-spread, spread, (centres, 3, 2)) * 10.0 ** rng.integers(
        -2, 3, (centres, 1, 1)
    )
    cloud_c = rng.uniform(-spread, spread, (centres, 2))
    cloud_r = rng.uniform(0.05, 0.5, centres)
    cloud_e = rng.uniform(-0.5, 0.5, (centres, 2))
    for b in range(B):
        j = rng.integers(centres)
        kind = rng.integers(6)
        if kind == 5:  # a small cluster just beyond the cloud's box: it may sit on the cloud
            codes[b] = 0
            edge = cloud_c[j] + [cloud_r[j] * (1 + rng.uniform(0, 0.25)), 0.0]
            tails[:, :, b] = edge + 0.005 * cloud_r[j] * rng.normal(size=(M, 2))
            ex[:, b] = cloud_e[j] + rng.normal(size=2) * se[:, b]
        elif kind < 2:  # a fixed point or a period-3 cycle, started at any of its points
            k = 1 if kind == 0 else 3
            pts = cyc_c[j, :k]
            tol = chaos.CYCLE_MATCH_TOL * (1 + np.abs(pts).max())
            pts = pts + rng.normal(size=(k, 2)) * tol * rng.uniform(0, 2) / 1.4
            pts = np.roll(pts, rng.integers(k), axis=0)
            tails[:, :, b] = pts[np.arange(M) % k]
            codes[b] = k
            ex[:, b] = rng.uniform(-2, -0.1, 2)
        else:
            codes[b] = (0, 17, 18)[kind - 2]
            t = rng.uniform(0, 2 * np.pi, M)
            rad = cloud_r[j] * rng.uniform(0.8, 1.0, M)
            shift = rng.normal(size=2) * cloud_r[j] * rng.uniform(0, 0.1)
            tails[:, 0, b] = cloud_c[j, 0] + shift[0] + rad * np.cos(t)
            tails[:, 1, b] = cloud_c[j, 1] + shift[1] + 0.3 * rad * np.sin(t)
            ex[:, b] = cloud_e[j] + rng.normal(size=2) * se[:, b] * rng.uniform(0, 8)
    escaped = rng.uniform(size=B) < 0.05
    ex[:, rng.uniform(size=B) < 0.02] = np.nan
    se[:, rng.uniform(size=B) < 0.02] = np.nan
    return tails, codes, ex, se, escaped


@pytest.mark.validation
def test_candidate_search_gives_the_labels_of_testing_every_attractor():
    """identify_attractors finds its candidates through an index of boxes instead of
    testing every earlier attractor of the regime; the labels and attractors are the same
    as the rule's (the function as it was, above) on made-up orbits placed about every
    tolerance of the rule and on real tails (Fig 11a and Fig 10d after short runs, many
    attractors; Fig 11b's basins)."""
    rng = np.random.default_rng(23)
    for B, centres, spread in ((300, 6, 1.0), (300, 40, 1.0), (200, 5, 1e-3), (200, 8, 1e5)):
        tails, codes, ex, se, esc = _synthetic_orbits(rng, B, centres=centres, spread=spread)
        new = chaos.identify_attractors(tails, ex, se, esc, codes=codes)
        _same_labelling(new, _identify_before(tails, ex, se, esc, codes=codes))
        assert 3 < len(new[1]) < B  # orbits both join and found attractors
    for name, p0, n, transient in (
        ("fig11a", 5.0, 300, 2),
        ("fig10d", 0.5, 200, 30),
        ("fig11b", 0.0, 200, 20),
    ):
        prm = preset(name)
        prms = np.repeat(kernels.pack(prm)[:, None], n, axis=1)
        st = np.random.default_rng(1).uniform(-3, 3, (2, n)) + [[p0], [0.0]]
        r = chaos.lyapunov_batch(prms, st[0], st[1], transient=transient, periods=10)
        tails, ok = chaos.attractor_tails(prms, r["p"], r["q"])
        esc = ~(ok & r["alive"])
        new = chaos.identify_attractors(tails, r["exponents"], r["stderr"], esc)
        _same_labelling(new, _identify_before(tails, r["exponents"], r["stderr"], esc))
        assert len(new[1]) >= 2, name


@pytest.mark.validation
def test_labelling_20000_orbits_on_many_attractors_is_near_linear(monkeypatch):
    """20000 orbits on 5000 attractors (fixed points and small clouds on a lattice): the
    rule used to test each orbit against every earlier attractor of its regime (about 2e7
    cycle comparisons and location queries here); the candidate search makes at most a
    few per orbit.  Counted, not timed (``sleigh-mj bench`` times things)."""
    rng = np.random.default_rng(2)
    B, G, M = 20000, 5000, 34
    centre = np.stack(np.meshgrid(np.arange(50.0), np.arange(G // 50.0)), -1).reshape(-1, 2)
    which = np.concatenate([np.arange(G), rng.integers(G, size=B - G)])
    tails = np.empty((M, 2, B))
    codes = np.where(which % 2 == 0, 1, 0).astype(np.int16)
    fixed = codes == 1
    tails[:, :, fixed] = centre[which[fixed]].T + 1e-6 * rng.normal(size=(2, fixed.sum()))
    t = rng.uniform(0, 2 * np.pi, (M, (~fixed).sum()))
    tails[:, 0, ~fixed] = centre[which[~fixed], 0] + 0.1 * np.cos(t)
    tails[:, 1, ~fixed] = centre[which[~fixed], 1] + 0.1 * np.sin(t)
    ex = np.vstack([np.full(B, -0.1), np.full(B, -0.2)])
    se = np.full((2, B), 0.01)
    calls = {"n": 0}
    for name in ("_same_cycle", "_median_distance"):
        real = getattr(chaos.attractors, name)

        def counted(*a, _real=real):
            calls["n"] += 1
            return _real(*a)

        monkeypatch.setattr(chaos.attractors, name, counted)
    labels, atts = chaos.identify_attractors(tails, ex, se, np.zeros(B, bool), codes=codes)
    assert G <= len(atts) <= G + 100 and (labels >= 0).all()
    # the rule's own count, at least: an orbit after the first G (which found the G
    # attractors, the regimes alternating) was tested against every attractor of its
    # regime found before its own, which // 2 of them
    assert (which[G:] // 2).sum() > 1.5e7
    assert calls["n"] <= 2 * B


def test_box_index_candidates_hold_every_box_that_meets_the_query():
    # the candidate search's index, against testing every box: random boxes of sizes over
    # ten decades, sides within a factor 10 of each other as the widened boxes of
    # attractors (a key may own several; some boxes points), random query boxes and points
    rng = np.random.default_rng(4)
    idx = chaos.attractors._BoxIndex()
    boxes = []
    for key in range(400):
        for _ in range(rng.integers(1, 3)):
            lo = rng.uniform(-10, 10, 2)
            hi = lo + 10.0 ** rng.uniform(-9, 1) * rng.uniform(0.1, 1, 2) * (rng.uniform() > 0.05)
            idx.put(key, lo, hi)
            boxes.append((key, lo, hi))
    for key in range(0, 400, 7):  # moved boxes
        idx.drop(key)
        boxes = [b for b in boxes if b[0] != key]
        lo = rng.uniform(-10, 10, 2)
        idx.put(key, lo, lo + 0.01)
        boxes.append((key, lo, lo + 0.01))
    extra = []
    for _ in range(300):
        lo = rng.uniform(-11, 11, 2)
        hi = lo + (10.0 ** rng.uniform(-6, 1, 2) if rng.uniform() < 0.7 else 0.0)
        meet = {k for k, a, b in boxes if (lo <= b).all() and (hi >= a).all()}
        got = idx.candidates(lo, hi)
        assert meet <= got
        extra.append(len(got - meet))
    assert np.median(extra) <= 40 and np.mean(extra) < 60  # a search, not all 400 keys


def test_ensemble_and_basins_work_estimates_count_tails_and_labels(tmp_path, capsys):
    # runs whose transient + periods alone were just inside the limit of 1e12 steps: with
    # every start's 255 tail periods and its label (limits.LABEL_STEPS) they are not, and
    # are refused before any work
    for argv, words in (
        (
            ["lyapunov", "--starts", "100000", "--transient", "0", "--periods", "156000"],
            "--starts/--transient/--periods: the run needs 1e+12 Runge-Kutta steps (64 a "
            "period, 1e+05 orbits, 16384 an orbit for its attractor's label)",
        ),
        (
            [
                "chart",
                "--kind",
                "basins",
                "--x",
                "p0:0:1:1000",
                "--y",
                "q0:0:1:1000",
                "--transient",
                "0",
                "--periods",
                "15300",
                "--out",
                str(tmp_path / "b.npz"),
            ],
            "16384 an orbit for its attractor's label), more than the limit 1e+12",
        ),
    ):
        assert main(argv + ["--json"]) == 2
        cap = capsys.readouterr()
        assert words in cap.err and len(cap.err.strip().splitlines()) == 1, cap.err
    assert list(tmp_path.iterdir()) == []
    assert limits.LABEL_STEPS == 256 * 64


def test_bench_ensemble_keys():
    # sleigh-mj bench's ensemble timing (its keys; what it measures is not asserted)
    from sleigh_mj import bench

    out = bench.bench_ensemble(preset("fig10g"), small=16, large=64)
    assert out["ensemble_starts_small"] == 16 and out["ensemble_starts_large"] == 64
    for k in ("ensemble_starts_per_s_small", "ensemble_starts_per_s_large", "ensemble_scaling"):
        assert out[k] > 0
