"""Attractor statistics: full body against reduced on a chaotic and a periodic attractor."""

import json
import math

import numpy as np
import pytest
from conftest import cli

from sleigh_mj import preset, reduced
from sleigh_mj import statistics as st
from sleigh_mj.chaos import measures
from sleigh_mj.cli import main


def test_energy_distance_properties():
    rng = np.random.default_rng(0)
    X = rng.normal(size=(400, 2))
    Y = rng.normal(size=(400, 2))
    Z = rng.normal(size=(400, 2)) + [1.0, 0.0]
    assert abs(measures.energy_distance(X, Y)) < 0.05
    assert measures.energy_distance(X, Z) > 0.3
    # scaling both clouds by the same factors: same value as scaling the coordinates
    s = np.array([2.0, 0.5])
    assert measures.energy_distance(X * s, Z * s, s) == pytest.approx(
        measures.energy_distance(X, Z)
    )


def test_random_walk_statistics_on_a_known_walk():
    rng = np.random.default_rng(1)
    steps = rng.normal(scale=0.7, size=(400000, 2))
    path = np.vstack([[0, 0], np.cumsum(steps, axis=0)])
    rw = measures.random_walk(path[:, 0], path[:, 1], 20)
    # over 20 steps each component has variance 20 * 0.49; 20000 windows estimate it to
    # about 1 % (sqrt(1/20000) for the mean of two variances): 4 % here
    assert rw["sigma2"] == pytest.approx(20 * 0.49, rel=0.04)
    assert len(rw["r"]) == 20000
    assert rw["ks_rayleigh_p"] > 1e-3 and rw["ks_angle_p"] > 1e-3
    drift = path + np.arange(len(path))[:, None] * [0.5, 0.0]
    assert measures.random_walk(drift[:, 0], drift[:, 1], 20)["ks_angle_p"] < 1e-6


@pytest.mark.validation
def test_chaotic_attractor_fig10g_on_common_segments():
    """Fig 10g, 50 segments of 16 periods started on the reduced attractor (800 periods per
    engine): on segments this short the full body stays close to the reduced orbit from the
    same start, so the two engines' statistics are compared on nearly the same points and
    the comparison is not limited by the attractor's sampling noise.  Measured (1600 RK4
    steps, the independent starts, 53 periods apart): exponent +2.8 %, RMS p +1.1 %, RMS q
    +1.6 %, sigma**2 -1.3 %, energy distance 9.7e-4 against a floor of 3.5e-3 (the floor is
    four independent reduced runs' distance, on other points); on the overlapping starts
    before 2026-12-23 (37 apart) -0.24 %, +0.12 %, +0.48 %, +0.10 %, 7.0e-5: a chaotic
    orbit's 16 periods part from the reduced one's on some stretches more than on others.
    Tolerances: 5 % on the exponent, 3 % on the RMS and sigma**2, 2e-3 on the energy
    distance."""
    out = st.validate_statistics(preset("fig10g"), periods=800, segments=50, workers=2)
    assert out.regime == "chaotic" and out.segments == 50 and out.periods == 800
    assert out.lyap_fullbody == pytest.approx(out.lyap_reduced, rel=0.05)
    assert out.lyap_reduced > 0.5
    for k in ("p_rms", "q_rms", "sigma2"):
        assert getattr(out, f"{k}_fullbody") == pytest.approx(
            getattr(out, f"{k}_reduced"), rel=0.03
        ), k
    assert out.energy_distance <= 2e-3
    assert out.energy_distance_floor > out.energy_distance
    assert out.ks_angle_p > 1e-3  # no preferred direction (Fig 7)


@pytest.mark.validation
def test_periodic_window_same_cycle():
    out = st.validate_statistics(preset("fig10f"), periods=160, transient=1500, workers=2)
    assert out.regime.startswith("period") or out.regime == "fixed point"
    # measured: the same period-5 cycle to 5.2e-8; exponents -0.91244 and -0.91292
    assert out.regime == "period-5"
    assert out.cycle_distance < 5e-7
    assert out.lyap_fullbody == pytest.approx(out.lyap_reduced, abs=1e-3)


@pytest.mark.validation
def test_workers_do_not_change_numbers():
    a = st.validate_statistics(preset("fig13b"), periods=128, workers=1, steps_per_period=400)
    b = st.validate_statistics(preset("fig13b"), periods=128, workers=2, steps_per_period=400)
    assert all(np.isfinite(v) for v in a.to_dict().values() if isinstance(v, float))
    assert a == b


@pytest.mark.slow
def test_chaotic_attractor_fig10g_paper_size():
    """The guide's 8000-period run on the 8 independent segments (7 minutes on one core):
    exponents 0.9216 (full body) and 0.9139 (reduced), RMS p 1.9456 and 1.9478, RMS q 0.4775
    and 0.4805, sigma**2 144.08 and 154.74, energy distance 1.14e-4 (floor 3.89e-4): each
    value within 1 % (the energy distances within 20 %); the engines within 3 combined
    standard errors of the segments on every statistic (measured 0.35, 0.24, 0.89, 0.96 of
    one)."""
    out = st.validate_statistics(preset("fig10g"), periods=8000, workers=2)
    for k, fb, red in (
        ("lyap", 0.9216, 0.9139),
        ("p_rms", 1.9456, 1.9478),
        ("q_rms", 0.4775, 0.4805),
        ("sigma2", 144.08, 154.74),
    ):
        a, b = getattr(out, f"{k}_fullbody"), getattr(out, f"{k}_reduced")
        assert a == pytest.approx(fb, rel=0.01), k
        assert b == pytest.approx(red, rel=0.01), k
        err = math.hypot(getattr(out, f"{k}_fullbody_stderr"), getattr(out, f"{k}_reduced_stderr"))
        assert abs(a - b) <= 3 * err, (k, a, b, err)
    assert out.energy_distance == pytest.approx(1.14e-4, rel=0.2)
    assert out.energy_distance_floor == pytest.approx(3.89e-4, rel=0.2)


def test_cli_validate_statistics_keys(capsys):
    assert (
        main(
            [
                "validate",
                "--statistics",
                "--preset",
                "fig13b",
                "--periods",
                "32",
                "--steps-per-period",
                "400",
                "--workers",
                "1",
                "--json",
            ]
        )
        == 0
    )
    js = json.loads(capsys.readouterr().out)
    for k in (
        "lyap_fullbody",
        "lyap_reduced",
        "p_rms_fullbody",
        "p_rms_reduced",
        "q_rms_fullbody",
        "q_rms_reduced",
        "energy_distance",
        "energy_distance_floor",
        "sigma2_fullbody",
        "sigma2_reduced",
        "ks_angle_p",
        "params",
    ):
        assert k in js


def _orbit_index(orbit, starts):
    """Where each start lies on the orbit (exact match of both coordinates)."""
    idx = []
    for s in starts:
        hit = np.flatnonzero((orbit[:, 0] == s[0]) & (orbit[:, 1] == s[1]))
        assert hit.size == 1, s
        idx.append(int(hit[0]))
    return np.array(idx)


@pytest.mark.parametrize("name, length", [("knife8", 250), ("fig11c", 20)])
def test_no_two_segments_share_a_period_of_the_reduced_orbit(name, length):
    # from the starts themselves: each is found on the one reduced orbit after the
    # transient, and the stretches [i, i + length] of set 0's and set 1's engine segments
    # and floor clouds are pairwise disjoint (the old starts, 37 periods apart, overlapped
    # by 213 of 250)
    from sleigh_mj import reduced

    prm, segs = preset(name), 8
    sets = [
        st.segment_starts(prm, 0.5, 0.0, transient=200, segments=segs, length=length, segment_set=j)
        for j in (0, 1)
    ]
    assert all(s.shape == ((1 + st.NFLOOR) * segs, 2) for s in sets)
    first = reduced.poincare_map(prm, 0.5, 0.0, 200)[-1]
    orbit = reduced.poincare_map(prm, *first, 2 * len(sets[0]) * (length + st.START_GAP))
    idx = np.sort(np.concatenate([_orbit_index(orbit, s) for s in sets]))
    assert idx.size == 2 * (1 + st.NFLOOR) * segs
    assert (np.diff(idx) > length).all(), np.diff(idx).min()
    assert np.diff(idx).min() == length + st.START_GAP


def test_batch_means_error_sees_correlated_blocks():
    # blocks of an AR(1) series with correlation 0.9 between neighbours: the error of their
    # mean from independent blocks is too small by about sqrt((1 + 0.9)/(1 - 0.9)) = 4.4 for
    # single blocks; merging them within a segment recovers most of it
    rng = np.random.default_rng(1)
    x = np.empty(8 * 40)
    x[0] = 0.0
    for i in range(1, x.size):
        x[i] = 0.9 * x[i - 1] + rng.normal()
    m = x.reshape(8, 40)
    naive = m.std(ddof=1) / np.sqrt(m.size)
    be = measures.batch_means_stderr(m)
    assert be > 2.5 * naive
    # independent blocks: the estimate stays near the naive one
    w = rng.normal(size=(8, 40))
    assert measures.batch_means_stderr(w) == pytest.approx(w.std(ddof=1) / np.sqrt(w.size), rel=0.6)


def test_cloud_errors_are_checked_against_batch_means():
    rng = np.random.default_rng(2)
    segs = [np.column_stack([rng.normal(size=(101, 2)), np.zeros((101, 2))]) for _ in range(8)]
    out = measures.cloud_statistics(segs, window=5)
    for k in ("p_rms", "q_rms", "p_mean", "q_mean"):
        se, be, seg = out[f"{k}_stderr"], out[f"{k}_stderr_batch"], out[f"{k}_stderr_segments"]
        assert se == max(be, seg) and np.isfinite(be)
        # independent points: the mean's error is 1/sqrt(800) either way, within their noise
        if k.endswith("mean"):
            assert be == pytest.approx(1 / np.sqrt(800), rel=0.5)


def test_cloud_errors_take_the_batch_means_where_the_segments_understate_them():
    # each segment's blocks alternate +1 and -1 about a common mean (their sum cancels), so
    # the 8 segment means agree closely while the blocks scatter: the segments' error is too
    # small, and the batch means' (blocks of one) is the one reported
    rng = np.random.default_rng(3)
    segs = []
    for _ in range(8):
        off = np.repeat([1.0, -1.0, 1.0, -1.0, 0.0], 20)
        p = off + 0.01 * rng.normal(size=100)
        segs.append(np.column_stack([np.r_[0.0, p], np.zeros(101), np.zeros((101, 2))]))
    out = measures.cloud_statistics(segs, window=5)
    assert out["p_mean_stderr_batch"] > 10 * out["p_mean_stderr_segments"]
    assert out["p_mean_stderr"] == out["p_mean_stderr_batch"]


def test_sigma2_error_is_checked_by_batch_means_of_windows():
    # a random walk of independent Gaussian steps of variance v per component: over windows
    # of 5 steps dx, dy ~ N(0, 5 v), so half a window's squared displacement is sigma2 times
    # an Exp(1) variable, and the error of sigma2 over 8 x 20 windows is sigma2 / sqrt(160)
    rng = np.random.default_rng(4)
    v = 0.3
    segs = []
    for _ in range(8):
        xy = np.vstack([np.zeros(2), np.cumsum(rng.normal(scale=np.sqrt(v), size=(100, 2)), 0)])
        segs.append(np.column_stack([rng.normal(size=(101, 2)), xy]))
    out = measures.cloud_statistics(segs, window=5)
    assert out["sigma2"] == pytest.approx(5 * v, rel=0.25)
    be = out["sigma2_stderr_batch"]
    assert be == pytest.approx(5 * v / np.sqrt(160), rel=0.4)
    assert out["sigma2_stderr"] == max(be, out["sigma2_stderr_segments"])
    # fewer windows a segment than blocks: no batch check, the segments' error stands
    short = measures.cloud_statistics(segs, window=25)
    assert np.isnan(short["sigma2_stderr_batch"])
    assert short["sigma2_stderr"] == short["sigma2_stderr_segments"]


def test_exponent_error_takes_the_batch_means_where_the_segments_understate_it():
    # segments whose batch exponents alternate about a common mean agree closely as wholes:
    # the batch means' error is the one reported; independent batches leave the segments'
    blocks = np.tile([1.0, -1.0, 1.0, -1.0, 0.0], (8, 1)) + 0.5
    v = blocks.mean(axis=1) + 1e-3 * np.arange(8)
    se = float(np.std(v, ddof=1) / np.sqrt(8))
    got = measures.checked_stderr(v, blocks)
    assert got == measures.batch_means_stderr(blocks) and got > 100 * se
    rng = np.random.default_rng(5)
    b = rng.normal(size=(8, 5))
    assert measures.checked_stderr(b.mean(axis=1), b) == pytest.approx(1 / np.sqrt(40), rel=0.6)
    assert measures.checked_stderr(v[:1], blocks[:1]) != measures.checked_stderr(
        v[:1], blocks[:1]
    )  # NaN


def test_an_orbit_on_an_unstable_fixed_point_is_no_attractor(capfd):
    # Fig 5a (s = 0) from p = q = 0 stays at 0 exactly, and its statistics compared
    # "equal" (energy distance 0) although any start off it grows without bound: refused
    # before any MuJoCo work, exit 1 with one line
    with pytest.raises(reduced.DivergenceError, match="there is no attractor") as e:
        st.segment_starts(preset("fig5a"), 0.0, 0.0, transient=2, segments=8, length=2)
    assert "grows without bound (it escapes after" in str(e.value)
    code, out, err = cli(
        ["validate", "--statistics", "--preset", "fig5a", "--periods", "16", "--transient", "2"],
        capfd,
    )
    assert code == 1 and out == "" and len(err.strip().splitlines()) == 1, err
    assert "there is no attractor" in err


def test_the_summary_names_the_knife_and_says_whether_it_held():
    out = {
        "periods": 2000,
        "segments": 8,
        "steps_per_period": 1600,
        "regime": "chaotic",
        "energy_distance": 1e-3,
        "energy_distance_floor": 2e-3,
        "energy_distance_floor_sd": 5e-4,
        "ks_angle_p": 0.5,
        "ks_angle_p_reduced": 0.4,
        **{
            f"{k}_{e}": 1.0
            for k in ("lyap", "p_rms", "q_rms", "sigma2")
            for e in ("fullbody", "reduced")
        },
    }
    ideal = st.summary({**out, "knife": "ideal", "drive": "prescribed", "knife_settings": {}})
    assert "the ideal knife, RK4, 1600 steps/period" in ideal and "knife settings" not in ideal
    wheel = st.summary(
        {
            **out,
            "knife": "wheel",
            "drive": "yoke",
            "knife_settings": {"load": 4.0, "friction": 10.0},
            "knife_verdict": "holds",
            "friction_saturated_fraction": 0.0,
            "lifted_off_fraction": 0.0,
        }
    )
    assert "the wheel knife, drive yoke, implicit, 1600 steps/period" in wheel
    assert "knife settings: friction=10, load=4" in wheel
    assert "the knife holds (lateral friction saturated in 0.0% of the periods" in wheel
