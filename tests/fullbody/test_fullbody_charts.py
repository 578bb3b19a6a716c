"""Full-body (MuJoCo) charts: deterministic, and in agreement with the reduced charts."""

import json
import math
import re

import numpy as np
import pytest

from sleigh_mj import chaos, charts, knives
from sleigh_mj.cli import main
from sleigh_mj.fullbody import charts as fullbody_charts
from sleigh_mj.params import preset


def _same(a, b):
    assert a.keys() == b.keys()
    for k in a:
        assert np.array_equal(a[k], b[k], equal_nan=True), k


@pytest.mark.validation
def test_fullbody_chart_of_a_few_points_runs_and_is_deterministic(tmp_path):
    # 9 points = 2 chunks of FULLBODY_CHUNK: one process, two processes, two rollout threads
    args = ("regime", preset("fig10g"), ("mu", 0.85, 0.93, 3), ("nu1", 0.3, 0.4, 3))
    kw = dict(engine="mujoco", transient=10, periods=10, steps_per_period=400)
    one = charts.chart(*args, out=str(tmp_path / "a.npz"), workers=1, **kw)
    two = charts.chart(*args, out=str(tmp_path / "b.npz"), workers=2, **kw)
    thr = charts.chart(*args, out=str(tmp_path / "c.npz"), workers=1, threads=2, **kw)
    _same(one, two)
    _same(one, thr)
    assert np.isfinite(one["L1"]).all() and np.isnan(one["L2"]).all()
    assert np.isfinite(one["L1_err"]).all() and (one["L1_err"] > 0).all()
    assert not one["escaped"].any() and not one["warned"].any()
    with np.load(tmp_path / "a.npz") as z:
        meta = json.loads(str(z["meta_json"]))
    assert meta["engine"] == "mujoco" and meta["knife"] == "ideal"
    assert meta["steps_per_period"] == 400


@pytest.mark.validation
def test_engines_agree_on_regime_and_exponent_sign(tmp_path):
    # nu1 = 0.35 across Fig 10: a fixed point (mu 0.80), a period-5 cycle (0.83), chaos
    args = ("regime", preset("fig10g"), ("mu", 0.80, 0.89, 4), ("nu1", 0.35, 0.35, 1))
    kw = dict(transient=300, periods=100, workers=1)
    red = charts.chart(*args, out=str(tmp_path / "r.npz"), **kw)
    fb = charts.chart(
        *args, out=str(tmp_path / "m.npz"), engine="mujoco", steps_per_period=400, **kw
    )
    assert red["regime"].tolist() == [[1, 5, 0, 0]]  # the reduced chart's own regimes
    assert np.array_equal(fb["regime"], red["regime"])
    clear = np.abs(red["L1"]) > 3 * red["L1_err"] + 0.05
    assert clear.all()
    assert np.array_equal(np.sign(fb["L1"][clear]), np.sign(red["L1"][clear]))


@pytest.mark.validation
def test_fullbody_chart_exponents_agree_with_the_reduced_chart(tmp_path):
    # 3 x 3 chaotic points around Fig 10g, both charts from (1.0, 0.2) and aligned from the
    # first period (transient 2 < WARM), 10 measured periods: the MuJoCo orbit follows the
    # reduced one (1600 steps a period), so the pair's exponent and the tangent's are the
    # same number up to the engines' small difference, not two samples of the attractor.
    # Measured: largest difference 0.021, mean 0.002 (the exponents 0.04-1.34); the
    # tolerances 0.05 a point, 0.01 in the mean, would catch a 20 % bias (0.17 in the mean)
    args = ("lyapunov", preset("fig10g"), ("mu", 0.86, 0.92, 3), ("nu1", 0.3, 0.4, 3))
    kw = dict(transient=2, periods=10, workers=1, p0=1.0, q0=0.2)
    red = charts.chart(*args, out=str(tmp_path / "r.npz"), **kw)
    fb = charts.chart(
        *args, out=str(tmp_path / "m.npz"), engine="mujoco", steps_per_period=1600, **kw
    )
    assert (red["L1"] > 0).all() and np.isfinite(fb["L1"]).all()
    d = fb["L1"] - red["L1"]
    assert (np.abs(d) <= 3 * np.hypot(fb["L1_err"], red["L1_err"])).all(), d
    assert np.abs(d).max() <= 0.05, d
    assert abs(d.mean()) < 0.01, d.mean()


def test_fullbody_escape_and_warning_are_categories():
    # s = 0 (Fig 5a): unbounded growth (the reduced orbit passes 1e8 in 124 periods), an
    # escape once the platform turns faster than the RK4 step resolves; a NaN start:
    # MuJoCo stops the run
    prm = preset("fig5a")
    opts = dict(p0=0.1, q0=0.1, transient=5, periods=4, steps_per_period=400, threads=1)
    grow = prm.replace(s=0.0, nu1=0.35)
    assert len(charts.reduced.poincare_map(grow, 0.1, 0.1, 300, on_escape="truncate")) < 300
    r = fullbody_charts.chunk("regime", [grow.as_dict()], dict(opts, transient=100))
    assert r["escaped"].tolist() == [True] and r["regime"].tolist() == [chaos.REGIMES["escape"]]
    r = fullbody_charts.chunk("lyapunov", [prm.as_dict()], dict(opts, p0=float("nan")))
    assert r["warned"].tolist() == [True] and r["regime"].tolist() == [fullbody_charts.WARNED]
    assert np.isnan(r["exponents"]).all()


def test_cli_fullbody_chart_and_its_bad_input(tmp_path, capsys):
    out, png = tmp_path / "f.npz", tmp_path / "f.png"
    assert (
        main(
            [
                "chart",
                "--engine",
                "mujoco",
                "--kind",
                "lyapunov",
                "--preset",
                "fig10g",
                "--x",
                "mu:0.85:0.9:2",
                "--y",
                "nu1:0.3:0.4:2",
                "--transient",
                "5",
                "--periods",
                "5",
                "--steps-per-period",
                "200",
                "--workers",
                "1",
                "--out",
                str(out),
                "--png",
                str(png),
                "--json",
            ]
        )
        == 0
    )
    js = json.loads(capsys.readouterr().out)
    assert js["engine"] == "mujoco" and js["shape"] == [2, 2] and js["warned"] == 0
    assert out.exists() and png.stat().st_size > 1000
    for extra, words in (
        (["--kind", "instability"], "--kind instability"),
        (["--kind", "lyapunov", "--knife", "blade"], "--knife"),
        (["--kind", "lyapunov", "--threads", "0"], "--threads"),
    ):
        bad = tmp_path / "bad.npz"
        assert (
            main(
                [
                    "chart",
                    "--engine",
                    "mujoco",
                    *extra,
                    "--x",
                    "mu:0.85:0.9:2",
                    "--y",
                    "nu1:0.3:0.4:1",
                    "--out",
                    str(bad),
                ]
            )
            == 2
        )
        err = capsys.readouterr().err
        assert words in err and len(err.strip().splitlines()) == 1
        assert not bad.exists() and not (tmp_path / "bad.npz.parts").exists()


@pytest.mark.validation
def test_physical_knife_charts_are_deterministic_and_record_their_settings(tmp_path):
    # damper (implicit, 1600 steps a period) at two chaotic points; skate (a contact) at one:
    # twice the same, 1 and 2 rollout threads the same, the knife's settings in the file
    kw = dict(engine="mujoco", transient=10, periods=10, workers=1)
    for knife, ys, nx in (
        ("damper", ("nu1", 0.35, 0.35, 1), 2),
        ("skate", ("nu1", 0.35, 0.35, 1), 1),
    ):
        args = ("lyapunov", preset("fig10g"), ("mu", 0.86, 0.89, nx), ys)
        one = charts.chart(*args, out=str(tmp_path / f"{knife}1.npz"), knife=knife, **kw)
        again = charts.chart(*args, out=str(tmp_path / f"{knife}2.npz"), knife=knife, **kw)
        thr = charts.chart(*args, out=str(tmp_path / f"{knife}3.npz"), knife=knife, threads=2, **kw)
        _same(one, again)
        _same(one, thr)
        assert np.isfinite(one["L1"]).all() and (one["L1_err"] > 0).all()
        assert not one["escaped"].any() and not one["warned"].any()
        with np.load(tmp_path / f"{knife}1.npz") as z:
            meta = json.loads(str(z["meta_json"]))
        assert meta["knife"] == knife and meta["steps_per_period"] == 1600
        assert meta["knife_settings"] == {
            k: v for k, v in knives.DEFAULTS[knife].items() if k != "steps_per_period"
        }
    # another k is another chart: the resume signature holds the settings
    other = charts.chart(*args, out=str(tmp_path / "skate1.npz"), knife="skate", knife_k=5.0, **kw)
    assert not np.array_equal(other["L1"], one["L1"])


@pytest.mark.validation
def test_damper_chart_exponent_sign_agrees_with_the_reduced_chart(tmp_path):
    # Fig 10g's neighbourhood, mu 0.89, nu1 0.35: chaos on the reduced chart (L1 ~ 0.9); the
    # damper's exponent from the pair renormalised in the full state has the same sign
    # (and, measured, 0.92 +- 0.05 from 100 periods)
    args = ("lyapunov", preset("fig10g"), ("mu", 0.89, 0.89, 1), ("nu1", 0.35, 0.35, 1))
    kw = dict(transient=100, periods=100, workers=1)
    red = charts.chart(*args, out=str(tmp_path / "r.npz"), **kw)
    fb = charts.chart(*args, out=str(tmp_path / "d.npz"), engine="mujoco", knife="damper", **kw)
    assert red["L1"][0, 0] > 3 * red["L1_err"][0, 0] + 0.05
    assert fb["L1"][0, 0] > 3 * fb["L1_err"][0, 0]
    assert (
        abs(fb["L1"][0, 0] - red["L1"][0, 0])
        < 3 * math.hypot(fb["L1_err"][0, 0], red["L1_err"][0, 0]) + 0.1
    )


def test_cli_physical_knife_chart_bad_combinations(tmp_path, capsys):
    for extra, words in (
        (["--knife", "damper"], "--knife damper needs --engine mujoco"),
        (["--engine", "mujoco", "--knife", "blade"], "--knife must be one of"),
        (["--engine", "mujoco", "--knife-k", "5"], "--knife-k needs a physical"),
        (
            ["--engine", "mujoco", "--knife", "damper", "--knife-k", "-1"],
            "--knife-k must be finite and satisfy 0 < k <= 1e+12",
        ),
    ):
        bad = tmp_path / "bad.npz"
        assert (
            main(
                [
                    "chart",
                    "--kind",
                    "lyapunov",
                    *extra,
                    "--x",
                    "mu:0.85:0.9:2",
                    "--y",
                    "nu1:0.3:0.4:1",
                    "--out",
                    str(bad),
                ]
            )
            == 2
        ), extra
        err = capsys.readouterr().err
        assert words in err and len(err.strip().splitlines()) == 1, err
        assert not bad.exists() and not (tmp_path / "bad.npz.parts").exists()


def test_cli_chart_prints_the_counts_of_each_category(tmp_path, capsys):
    # a chart's human output says how many points are chaotic, regular, escaped and stopped
    # by a MuJoCo warning (the full-body chart printed only "wrote ..."); --json has them too
    base = [
        "chart",
        "--kind",
        "lyapunov",
        "--preset",
        "fig10g",
        "--x",
        "mu:0.80:0.89:2",
        "--y",
        "nu1:0.35:0.35:1",
        "--transient",
        "5",
        "--periods",
        "5",
        "--workers",
        "1",
    ]
    for engine in ("mujoco", "reduced"):
        extra = ["--engine", engine] + (["--steps-per-period", "200"] if engine == "mujoco" else [])
        assert main(base + extra + ["--out", str(tmp_path / f"{engine}.npz")]) == 0
        out = capsys.readouterr().out
        m = re.search(
            r"points: (\d+) chaotic, (\d+) regular, (\d+) undecided, (\d+) escaped, (\d+) warned",
            out,
        )
        assert m and sum(map(int, m.groups())) == 2, out
        assert main(base + extra + ["--out", str(tmp_path / f"{engine}2.npz"), "--json"]) == 0
        js = json.loads(capsys.readouterr().out)
        assert list(js["counts"].values()) == [int(g) for g in m.groups()]


def test_short_fullbody_regime_chart_classifies_the_orbit(tmp_path, capsys):
    # transient + periods (2 + 5 after rounding) < CLASSIFY_TAIL = 34: the reference run goes
    # on alone to 34 periods for its tail (it used to classify a tail of NaN: every point
    # "escape" while escaped was False).  At the Fig 2 point both engines call the slowly
    # contracting orbit "periodic" (unconverged), and the exponents are the pair's over the
    # 5 periods asked for
    out = tmp_path / "r.npz"
    assert (
        main(
            [
                "chart",
                "--engine",
                "mujoco",
                "--kind",
                "regime",
                "--x",
                "mu:0.2:0.25:2",
                "--y",
                "nu1:0.001:0.002:1",
                "--transient",
                "2",
                "--periods",
                "2",
                "--steps-per-period",
                "400",
                "--workers",
                "1",
                "--out",
                str(out),
                "--json",
            ]
        )
        == 0
    )
    js = json.loads(capsys.readouterr().out)
    assert js["escaped"] == 0 and js["warned"] == 0
    with np.load(out) as z:
        regime, escaped, L1 = z["regime"], z["escaped"], z["L1"]
    red = charts.chart(
        "regime",
        preset("fig2"),
        ("mu", 0.2, 0.25, 2),
        ("nu1", 0.001, 0.002, 1),
        out=str(tmp_path / "red.npz"),
        transient=2,
        periods=2,
        workers=1,
    )
    assert not escaped.any() and (regime != chaos.REGIMES["escape"]).all()
    # the full body by its exponent's sign; the reduced model by the convergence rule, which
    # 5 periods cannot satisfy (fewer than 8: undecided, never a guess)
    assert regime.tolist() == [[chaos.REGIMES["periodic"]] * 2]
    assert red["regime"].tolist() == [[chaos.REGIMES["undecided"]] * 2]
    assert np.isfinite(L1).all()
    assert fullbody_charts.run_periods("regime", 2, 2) == (7, 34)
    assert fullbody_charts.run_periods("lyapunov", 2, 2) == (7, 7)
    assert fullbody_charts.run_periods("regime", 30, 10) == (40, 40)  # long enough: as before
