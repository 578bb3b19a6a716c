"""Attractor statistics: full body against reduced on a chaotic and a periodic attractor."""

import json
import math

import numpy as np
import pytest

from sleigh_mj import preset
from sleigh_mj import statistics as st
from sleigh_mj.cli import main


def test_energy_distance_properties():
    rng = np.random.default_rng(0)
    X = rng.normal(size=(400, 2))
    Y = rng.normal(size=(400, 2))
    Z = rng.normal(size=(400, 2)) + [1.0, 0.0]
    assert abs(st.energy_distance(X, Y)) < 0.05
    assert st.energy_distance(X, Z) > 0.3
    # scaling both clouds by the same factors: same value as scaling the coordinates
    s = np.array([2.0, 0.5])
    assert st.energy_distance(X * s, Z * s, s) == pytest.approx(st.energy_distance(X, Z))


def test_random_walk_statistics_on_a_known_walk():
    rng = np.random.default_rng(1)
    steps = rng.normal(scale=0.7, size=(20000, 2))
    path = np.vstack([[0, 0], np.cumsum(steps, axis=0)])
    rw = st.random_walk(path[:, 0], path[:, 1], 20)
    # over 20 steps each component has variance 20 * 0.49
    assert rw["sigma2"] == pytest.approx(20 * 0.49, rel=0.1)
    assert rw["ks_rayleigh_p"] > 1e-3 and rw["ks_angle_p"] > 1e-3
    drift = path + np.arange(len(path))[:, None] * [0.5, 0.0]
    assert st.random_walk(drift[:, 0], drift[:, 1], 20)["ks_angle_p"] < 1e-6


def test_chaotic_attractor_fig10g_ci_size():
    out = st.validate_statistics(preset("fig10g"), periods=800, workers=2)
    assert out["regime"] == "chaotic"
    for k in ("p_rms", "q_rms"):
        assert out[f"{k}_fullbody"] == pytest.approx(out[f"{k}_reduced"], rel=0.05)
    # energy distance at the noise floor (four independent reduced runs)
    assert out["energy_distance"] <= out["energy_distance_floor"] + 3 * out["energy_distance_floor_sd"]
    # exponents: statistically compatible at this size (the 5 % target needs longer runs)
    se = math.hypot(out["lyap_fullbody_stderr"], out["lyap_reduced_stderr"])
    assert abs(out["lyap_fullbody"] - out["lyap_reduced"]) < 3 * se + 0.02
    assert out["lyap_fullbody"] > 0.5 and out["lyap_reduced"] > 0.5
    assert out["ks_angle_p"] > 1e-3  # no preferred direction (Fig 7)


def test_periodic_window_same_cycle():
    out = st.validate_statistics(preset("fig10f"), periods=160, transient=1500, workers=2)
    assert out["regime"].startswith("period") or out["regime"] == "fixed point"
    assert out["cycle_distance"] < 1e-6
    assert out["lyap_fullbody"] == pytest.approx(out["lyap_reduced"], abs=1e-3)


def test_workers_do_not_change_numbers():
    a = st.validate_statistics(preset("fig13b"), periods=128, workers=1, steps_per_period=400)
    b = st.validate_statistics(preset("fig13b"), periods=128, workers=2, steps_per_period=400)
    assert all(np.isfinite(v) for v in a.values() if isinstance(v, float))
    assert a == b


@pytest.mark.slow
def test_chaotic_attractor_fig10g_paper_size():
    # the targets: exponents within 5 %, RMS within 5 %, energy distance at the floor
    out = st.validate_statistics(preset("fig10g"), periods=8000, workers=2)
    assert out["lyap_fullbody"] == pytest.approx(out["lyap_reduced"], rel=0.05)
    for k in ("p_rms", "q_rms"):
        assert out[f"{k}_fullbody"] == pytest.approx(out[f"{k}_reduced"], rel=0.05)
    assert out["energy_distance"] <= out["energy_distance_floor"] + 3 * out["energy_distance_floor_sd"]


def test_cli_validate_statistics_keys(capsys):
    assert main(["validate", "--statistics", "--preset", "fig13b", "--periods", "32",
                 "--steps-per-period", "400", "--workers", "1", "--json"]) == 0
    js = json.loads(capsys.readouterr().out)
    for k in ("lyap_fullbody", "lyap_reduced", "p_rms_fullbody", "p_rms_reduced",
              "q_rms_fullbody", "q_rms_reduced", "energy_distance", "energy_distance_floor",
              "sigma2_fullbody", "sigma2_reduced", "ks_angle_p", "params"):
        assert k in js
