"""Cross-validation: MuJoCo full body against the reduced model, with stated tolerances."""

import dataclasses
import json

import numpy as np
import pytest

from sleigh_mj import SleighParams, averaging, chaos, crossval, kernels, preset, reduced
from sleigh_mj.cli import main
from sleigh_mj.params import PRESETS
from sleigh_mj.runtime import io as _io

# measured on the cases below: every *_rel_err 3.9e-15 .. 5.0e-9 (fig2, 100 periods: 5.0e-9),
# constraint residual <= 3.1e-10, drive residual <= 4.0e-10 (README, "Does the derivation
# hold"): the tolerances are 10x the largest
REL = 5e-8
RES = 4e-9


def _assert_agree(r):
    for k in ("p_rel_err", "q_rel_err", "F_rel_err", "xy_rel_err"):
        assert getattr(r, k) <= REL, (k, getattr(r, k))
    assert r.constraint_residual_max <= RES
    assert r.drive_residual_max <= RES


@pytest.mark.validation
def test_regular_regime_100_periods():
    prm = SleighParams(mu=0.2, I0=1, a=1, s=3, eps=0.3, nu1=0.001, nu3=0)
    r = crossval.validate(prm, p0=0.0, q0=0.0, periods=100)
    _assert_agree(r)
    # and not smaller than measured by more than 10x (1.9e-9 .. 5.0e-9; residuals 3.5e-13,
    # 4.0e-10): an error that reads zero is a broken comparison, not a perfect one
    for k in ("p_rel_err", "q_rel_err", "F_rel_err", "xy_rel_err"):
        assert getattr(r, k) >= 1.9e-10, (k, getattr(r, k))
    assert r.drive_residual_max >= 4e-11 and r.constraint_residual_max >= 3.5e-14


@pytest.mark.parametrize(
    "name,p0,q0,periods",
    [
        ("fig10g", 1.0, 0.2, 5),  # chaotic attractor, short horizon
        ("fig11c", 5.0, 0.0, 3),  # frictionless, thin chaotic attractor
        ("fig13b", 1.0, 0.0, 5),
        ("fig5b", 0.3, 0.1, 5),
    ],
)
def test_chaotic_and_other_regimes_short_horizon(name, p0, q0, periods):
    _assert_agree(crossval.validate(preset(name), p0=p0, q0=q0, periods=periods))


def test_strong_friction_steps_keep_rk4_stable():
    # nu1 = nu3 = 30: at 400 RK4 steps MuJoCo is unstable (h*rho = 3.0 > 2.79) and errs
    # by O(1); auto_steps adds the friction's rate and the engines agree again
    prm = preset("fig10a").replace(nu1=30.0, nu3=30.0)
    assert crossval.auto_steps(prm, 0.5, 0.1, 1) == 24000
    # for every preset the friction needs fewer than the 400-step minimum: unchanged
    rho = max(float(kernels.damping_rate(p)) for p in PRESETS.values())
    assert 2 * np.pi * rho / crossval.RK4_H_RHO_MAX < 400
    _assert_agree(crossval.validate(prm, p0=0.5, q0=0.1, periods=1))


@pytest.mark.validation
def test_parametric_growth_rate_is_the_monodromy_multiplier():
    # s = 0 (D = 0): the reduced system is linear (eq 23); MuJoCo's momentum must grow by
    # the dominant multiplier of eq 25 per period.
    prm = preset("fig5a")
    lam = chaos.monodromy(prm)["multipliers"]
    assert abs(lam[0]) > 1 > abs(lam[1])
    full = crossval.simulate_fullbody(prm, p0=0.1, q0=0.1, periods=20)  # steps: auto_steps
    pp = full["poincare_p"]
    ratio = pp[3:] / pp[2:-1]  # the second multiplier, 1.6e-4, is gone after two periods
    assert np.abs(ratio - lam[0].real).max() < 1e-6 * abs(lam[0])


@pytest.mark.validation
def test_parametric_growth_saturates_off_the_centre_line():
    # s = 0.01 (Fig 5c): the same start stays bounded, as in the reduced model
    prm = preset("fig5c")
    full = crossval.simulate_fullbody(prm, p0=0.1, q0=0.1, periods=40, steps_per_period=4000)
    red = reduced.poincare_map(prm, 0.1, 0.1, 3000)
    bound = np.abs(red[:, 0]).max()
    assert np.abs(full["p"]).max() < 1.2 * bound
    assert np.abs(full["poincare_p"][20:]).max() > 0.3 * bound  # it did accelerate
    # ... whereas s = 0 from there is past 100x that bound within 60 periods
    lin = reduced.poincare_map(preset("fig5a"), 0.1, 0.1, 60)
    assert np.abs(lin[:, 0]).max() > 100 * bound


@pytest.mark.validation
def test_long_run_has_no_mujoco_warnings():
    # 1000 periods (400k RK4 steps) of the Fig 2 regime: stepping raises on any warning
    full = crossval.simulate_fullbody(SleighParams(), p0=0.0, q0=0.0, periods=1000, samples=2)
    assert np.isfinite(full["p"]).all()
    p22 = averaging.steady_momentum(SleighParams())
    assert abs(full["p"][-1] - p22) < 0.03 * p22


def test_validate_cli_json_keys(capsys):
    code = main(["validate", "--preset", "fig13b", "--p0", "1", "--periods", "3", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0
    for k in (
        "p_rel_err",
        "q_rel_err",
        "F_rel_err",
        "xy_rel_err",
        "constraint_residual_max",
        "drive_residual_max",
        "periods",
        "params",
    ):
        assert k in out
    assert out["params"] == preset("fig13b").as_dict()
    # the JSON is the library's Comparison, key for key and number for number
    want = crossval.validate(preset("fig13b"), p0=1.0, periods=3)
    assert set(out) == {f.name for f in dataclasses.fields(want)} | {"mujoco_version"}
    assert out["p_rel_err"] == want.p_rel_err and out["F_rel_err"] == want.F_rel_err
    assert crossval.Comparison(**want.to_dict()) == want


def test_validate_default_prints_summary(capsys):
    assert main(["validate", "--periods", "20"]) == 0
    out = capsys.readouterr().out
    assert "verdict: agree" in out


def test_simulate_mujoco_has_the_reduced_arrays_plus_drive_force(tmp_path, capsys):
    fa, fb = tmp_path / "a.npz", tmp_path / "b.npz"
    for eng, f in (("reduced", fa), ("mujoco", fb)):
        assert (
            main(
                [
                    "simulate",
                    "--engine",
                    eng,
                    "--preset",
                    "fig13b",
                    "--p0",
                    "1",
                    "--periods",
                    "2",
                    "--out",
                    str(f),
                ]
            )
            == 0
        )
    a, b = _io.load_npz(fa), _io.load_npz(fb)
    keys = {"tau", "p", "q", "x", "y", "phi", "F", "poincare_p", "poincare_q"}
    assert keys <= set(a) and keys | {"drive_force"} <= set(b)
    assert np.array_equal(a["tau"], b["tau"])
    assert np.abs(a["p"] - b["p"]).max() < REL * np.abs(a["p"]).max()
    assert b["meta"]["engine"] == "mujoco" and b["meta"]["steps_per_period"] >= 400


def test_auto_steps_and_default_steps_refuse_bad_arguments_by_name():
    P = preset("fig10g")
    with pytest.raises(ValueError, match="multiple must be an integer >= 1, got 0"):
        crossval.auto_steps(P, 0.5, 0.0, 10, multiple=0)
    with pytest.raises(ValueError, match="minimum must be an integer >= 1, got 0.5"):
        crossval.auto_steps(P, 0.5, 0.0, 10, minimum=0.5)
    from sleigh_mj import knives

    with pytest.raises(ValueError, match="knife must be one of ideal, damper, skate, wheel"):
        knives.default_steps(P, knife="bogus", p0=0.5, q0=0.0, periods=2)


def test_the_separation_of_two_runs_is_located_and_a_chaotic_one_explained():
    # synthetic runs that differ by 1e-10 growing by e per period (16 samples a period):
    # they part past 1e-6 at period ln(1e4) = 9.2; the verdict then explains the chaos
    from types import SimpleNamespace

    from sleigh_mj import crossval, knives

    t = np.arange(16 * 20 + 1) / 16
    p_red = np.cos(t) + 2.0
    full = {"p": p_red + 1e-10 * np.exp(t) * np.abs(p_red).max(), "q": np.ones_like(t)}
    red = SimpleNamespace(p=p_red, q=np.ones_like(t))
    sep = knives.separation(full, red, preset("fig10g"), 0.5, 0.0, 20, 16)
    assert sep["separation_period"] == pytest.approx(np.log(1e4), abs=1 / 16 + 0.02)
    assert sep["agreement_before_separation"] < 1e-7 and sep["lyapunov_reduced"] > 0.5
    big = {k: 1e-3 for k in ("p_rel_err", "q_rel_err", "F_rel_err", "xy_rel_err")}
    out = dataclasses.replace(
        crossval.validate(preset("fig2"), periods=1),
        **sep,
        **big,
        drive_residual_max=1e-11,
        constraint_residual_max=1e-12,
    )
    line = crossval.verdict(out)
    assert "part by chaos" in line and "validate --statistics" in line
    assert f"at period {sep['separation_period']:g}" in line
    assert crossval.verdict(dataclasses.replace(out, lyapunov_reduced=-0.1)).startswith("DIFFER")
    small = {k: 1e-8 for k in ("p_rel_err", "q_rel_err", "F_rel_err", "xy_rel_err")}
    assert crossval.verdict(dataclasses.replace(out, **small)).startswith(
        "agree (errors <= 1e-6, residuals <= 1e-9)"
    )
    same = knives.separation({"p": p_red, "q": red.q}, red, preset("fig2"), 0.0, 0.0, 20, 16)
    assert same == {
        "separation_period": None,
        "agreement_before_separation": 0.0,
        "lyapunov_reduced": None,
    }
