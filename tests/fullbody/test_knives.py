"""Physical knife edges (sleigh_mj.fullbody.knives, models/sleigh_native.xml, _skate, _wheel)."""

import json
import math
import os
import re

import mujoco
import numpy as np
import pytest

from sleigh_mj import crossval, errors, fullbody, knives, reduced
from sleigh_mj.params import SleighParams, preset

FIG2 = SleighParams()
NEW_NOSLIP = knives.MUJOCO >= knives.NOSLIP_MUJOCO  # MuJoCo 4.2's fixed noslip (the skate's)


@pytest.mark.parametrize("knife", ["damper", "skate", "wheel"])
@pytest.mark.parametrize("prm", [FIG2, preset("fig10g")], ids=["fig2", "fig10g"])
def test_compiled_model_matches_params(knife, prm):
    sm = knives.NativeModel(prm, knife)
    assert sm.total_mass() == pytest.approx(1.0, abs=1e-12)
    # the pin block (1e-5) sits at xi = s + eps cos(theta), not s: the one uncompensated part
    mf = knives.FOLLOWER_MASS
    assert sm.centre_of_mass() == pytest.approx([prm.D + mf * prm.eps, 0.0], abs=2e-7)
    assert sm.inertia_about_R() == pytest.approx(
        prm.J
        + mf * ((prm.s + prm.eps) ** 2 - prm.s**2)
        + sm.model.body_inertia[sm.model.body("follower").id, 2],
        abs=1e-6,
    )
    m = sm.model
    assert m.dof_damping[sm.dof_adr["x"]] == m.dof_damping[sm.dof_adr["y"]] == prm.nu1
    assert m.dof_damping[sm.dof_adr["phi"]] == prm.nu3
    assert m.opt.timestep == pytest.approx(2 * math.pi / sm.steps_per_period)
    assert m.site_pos[m.site("crank_pin").id][0] == prm.eps
    if knife == "wheel":  # the uncompensated spin inertia is negligible: I_w/r^2 <= 1e-4
        b = m.body("wheel").id
        assert m.body_inertia[b, 1] / knives.WHEEL_RADIUS**2 <= 1e-4


def test_files_load_in_plain_mujoco_with_fig2_values():
    for f in knives.MODEL_FILES.values():
        m = mujoco.MjModel.from_xml_path(os.path.join(fullbody.MODEL_DIR, f))
        sm = knives.NativeModel(FIG2, next(k for k, v in knives.MODEL_FILES.items() if v == f))
        assert m.body_mass == pytest.approx(sm.model.body_mass, abs=1e-12)
        assert m.key_qvel == pytest.approx(sm.model.key_qvel, abs=1e-12)


def test_sleigh_native_runs_forward_without_callback():
    """Plain MuJoCo, keyframe start, 10 periods: momentum tracks the reduced model."""
    fullbody.uninstall_constraint()
    assert mujoco.get_mjcb_control() is None
    m = mujoco.MjModel.from_xml_path(os.path.join(fullbody.MODEL_DIR, "sleigh_native.xml"))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    spp = round(2 * math.pi / m.opt.timestep)
    mujoco.mj_step(m, d, nstep=10 * spp)
    assert mujoco.get_mjcb_control() is None
    red = reduced.trajectory(FIG2, 0.0, 0.0, 10, samples=16)
    phi = d.qpos[m.joint("phi").qposadr[0]]
    e_xi = np.array([math.cos(phi), math.sin(phi)])
    xy = d.qpos[[m.joint("x").qposadr[0], m.joint("y").qposadr[0]]]
    assert xy @ e_xi > 0.05  # moved forward along the knife
    mujoco.mj_subtreeVel(m, d)
    p = d.subtree_linvel[1, :2] @ e_xi  # total mass 1
    # measured 2.5e-5 relative (implicit, 1600 steps, k = 1000)
    assert p == pytest.approx(red.poincare_p[-1], rel=2e-4)


def test_damper_converges_at_first_order():
    """Eldering's 1/k: one decade of k above the time step's floor (6400 steps a period).

    Measured: errors 5.2e-4 and 2.6e-5 at k = 30 and 300 over 10 periods, an order of 1.30
    (1.23-1.28 between k = 30 and 1000 over 20 periods).
    """
    e = [
        knives.validate(FIG2, "damper", periods=10, knife_k=k, steps_per_period=6400).p_rel_err
        for k in (30, 300)
    ]
    order = math.log10(e[0] / e[1])
    assert 0.9 <= order <= 1.5, (e, order)
    # the levels themselves, not only the slope: within 20 % of the measured values
    assert e[0] == pytest.approx(5.2e-4, rel=0.2) and e[1] == pytest.approx(2.6e-5, rel=0.2), e


def test_wheel_holds_and_skate_with_small_friction_slides():
    w = knives.validate(FIG2, "wheel", periods=5)
    assert w.knife_verdict == "holds" and not w.sliding and not w.lifted_off
    assert w.normal_force_min > 0.05 and w.friction_saturated_fraction == 0.0
    assert w.p_rel_err < 1e-3 and w.F_rel_err < 1e-2
    # the skate's cone holds friction * N = 0.004 at N = 4, below Fig 2's largest |F| (0.0117):
    # measured saturated in 98.8 % of the samples, p error 0.65, never off the floor
    s = knives.validate(FIG2, "skate", periods=5, knife_k=0.001)
    assert s.sliding and s.friction_saturated_fraction > 0.9 and s.p_rel_err > 0.3
    assert "slides" in s.knife_verdict and s.lifted_off_fraction == 0.0


def test_repeated_runs_bit_identical():
    a = knives.simulate(FIG2, "skate", periods=2)
    b = knives.simulate(FIG2, "skate", periods=2)
    for k in ("p", "q", "F", "x", "y", "slip"):
        assert np.array_equal(a[k], b[k])


def test_validate_keys_for_ideal_and_physical():
    out = crossval.validate(FIG2, periods=2)
    for k in (
        "knife",
        "drive",
        "slip_speed_max",
        "slip_speed_rms",
        "slip_end_axis_max",
        "slip_force_consistency",
        "normal_force_min",
        "friction_saturated_fraction",
        "steps_per_period",
        "mujoco_steps_per_s",
    ):
        assert k in out.to_dict()
    assert out.knife == "ideal" and out.drive == "prescribed"
    # the ideal knife's multiplier holds the velocity on the end's axis: its slip is its
    # residual, and there is no damper to compare F/k with
    assert out.slip_speed_max == out.slip_end_axis_max == out.constraint_residual_max
    assert out.slip_force_consistency is None
    out = crossval.validate(FIG2, periods=2, knife="damper", knife_k=1000)
    assert out.drive == "yoke" and out.settings["k"] == 1000
    assert out.slip_force_consistency is not None


def test_realize_resumes_and_fits_order(tmp_path, monkeypatch):
    # interrupted after its first point, a rerun computes only the second; once the result
    # is written the parts are gone (as a chart's) and the result names both runs
    path = str(tmp_path / "r.json")
    real, calls = knives.realize_point, []

    def flaky(task):
        calls.append(task.value)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(task)

    monkeypatch.setattr(knives, "realize_point", flaky)
    with pytest.raises(KeyboardInterrupt):
        knives.realize("damper", "k:10:100:2", params=FIG2, periods=3, out=path, workers=1)
    assert sorted(os.listdir(path + ".parts")) == ["000.json", "manifest.json", "runs.json"]
    monkeypatch.setattr(knives, "realize_point", lambda t: calls.append(t.value) or real(t))
    a = knives.realize("damper", "k:10:100:2", params=FIG2, periods=3, out=path, workers=1)
    assert calls == [10.0, 100.0, 100.0]
    assert not os.path.exists(path + ".parts")
    with open(path) as f:
        saved = json.load(f)
    assert [r["chunks_todo"] for r in saved["executor_runs"]] == [2, 1]
    b = knives.realize("damper", "k:10:100:2", params=FIG2, periods=3, workers=1)
    strip = [{k: v for k, v in p.items() if not k.endswith("_per_s")} for p in a["points"]]
    assert strip == [{k: v for k, v in p.items() if not k.endswith("_per_s")} for p in b["points"]]
    assert a["points"][0]["p_rel_err"] > a["points"][1]["p_rel_err"]
    assert knives.fit_order([1, 10, 100, 1000], [1e-1, 1e-2, 1e-3, 1e-3])[:2] == (
        pytest.approx(1.0),
        2,
    )


@pytest.mark.parametrize(
    "argv, flag",
    [
        (["validate", "--knife", "damper", "--knife-k", "0"], "--knife-k"),
        (["validate", "--knife", "wheel", "--knife-k", "-1"], "--knife-k"),
        (["validate", "--knife", "sled"], "--knife"),
        (["validate", "--knife", "skate", "--drive", "prescribed"], "--drive"),
        (["validate", "--knife", "wheel", "--drive", "prescribed"], "--drive"),
        (
            ["realize", "--knife", "skate", "--drive", "prescribed", "--sweep", "friction:1:10:2"],
            "--drive",
        ),
        (["realize", "--knife", "skate", "--sweep", "friction:-1:10:3"], "--sweep"),
        (["realize", "--knife", "wheel", "--sweep", "k:1:10:3"], "--sweep"),
    ],
)
def test_bad_values_exit_2_one_line(argv, flag, capsys):
    from sleigh_mj.cli import main

    assert main(argv + ["--json"]) == 2
    cap = capsys.readouterr()
    lines = cap.err.strip().splitlines()
    assert len(lines) == 1 and flag in lines[0], cap.err
    assert cap.out == ""


def test_render_skate_with_contacts(tmp_path):
    from sleigh_mj import render

    out = str(tmp_path / "skate.mp4")
    res = render.render_video(
        FIG2,
        out=out,
        periods=0.25,
        frames_per_period=8,
        width=64,
        height=48,
        knife="skate",
        return_states=True,
    )
    assert os.path.getsize(out) > 0 and res["frames"] == 3
    assert res["states"][-1][1][0] != 0.0  # the platform moved


def test_statistics_on_a_physical_knife():
    """Fig 10g, wheel: the two-run exponent is the dynamics', not the soft constraint's."""
    from sleigh_mj import statistics

    o = statistics.validate_statistics(
        preset("fig10g"), periods=16, transient=50, workers=1, knife="wheel", knife_k=1000
    )
    assert o.knife == "wheel" and o.drive == "yoke"
    # on the same 8 segments of 2 periods the reduced model gives 0.190 and the wheel 0.665
    # (an exponent over 2 periods is mostly the tangent's alignment; on the overlapping
    # starts before 2026-12-23: 0.548 and 0.409), RMS p +1.3 % (-3.7 % there); rebuilding
    # the perturbed run from (p, q) gave 9.1 (measured): the exponent is of the dynamics'
    # size, within 1 of the reduced model's
    assert abs(o.lyap_fullbody - o.lyap_reduced) < 1.0
    assert o.p_rms_fullbody == pytest.approx(o.p_rms_reduced, rel=0.06)


@pytest.mark.validation
def test_statistics_report_a_blade_that_lifts_off_at_fig10g():
    # a skate whose cone holds far less than Fig 10g's |F| (up to 26): lateral friction 0.1
    # at N = 4 holds 0.4; it slides, lifts off, and the statistics say so instead of
    # reporting the lifted-off sleigh's exponent as the knife's (measured: lifted in 93.8 %
    # of the strobe samples, RMS p 0.32 against the reduced 1.84); at its default (friction
    # 10, N = 4) it stays down (measured: use of the cone at most 0.47)
    from sleigh_mj import statistics

    out = statistics.validate_statistics(
        preset("fig10g"), periods=80, transient=50, workers=1, knife="skate", knife_k=0.1
    )
    assert out.lifted_off and out.lifted_off_fraction > 0.5
    assert out.knife_verdict.startswith("slides") and "lifts off" in out.knife_verdict
    assert out.p_rms_fullbody < 0.25 * out.p_rms_reduced


#: Starts shifted by k*1e-13 (k = 0..4): a contact's sliding and lift-off are decided by
#: MuJoCo's solver rounding as much as by the physics, so a test of them checks the spread
#: over these starts (median and range), measured on MuJoCo 4.0.1, 4.1.0 and 4.2.0.
SHIFTS = [k * 1e-13 for k in range(5)]


def test_skate_stays_down_at_fig10g_at_its_default_load():
    # the default normal load N = 4 holds friction * N = 40 across the blade, above Fig 10g's
    # largest |F| (25.7 over 2000 periods of the reduced orbit): no lift-off, no sliding
    # (measured over 3 periods from p = 0.5: normal force >= 3.999998, cone use <= 0.40;
    # 2000 periods: 0 lifted, use <= 0.56).
    assert knives.DEFAULTS["skate"]["load"] == 4.0
    r = knives.validate(preset("fig10g"), "skate", p0=0.5, periods=3)
    assert r.lifted_off_fraction == 0.0 and not r.lifted_off and not r.sliding
    assert r.normal_force_min == pytest.approx(4.0, rel=1e-4)
    assert 0.2 < r.friction_use_max < 0.6 and r.knife_verdict == "holds"
    # the wheel's default cone (friction 10 at N = 0.1) holds 1: off the floor in 52-56 % of
    # the samples of 5 periods from p = 0.5 (5 shifted starts, every version)
    w = knives.validate(preset("fig10g"), "wheel", p0=0.5, periods=5)
    assert w.lifted_off_fraction == pytest.approx(0.5625, rel=0.2) and w.sliding


@pytest.mark.validation
@pytest.mark.parametrize("load, median, lo, hi", [(1.0, 0.0375, 0.02, 0.06), (0.01, 1.0, 0.98, 1)])
def test_a_lighter_skate_lifts_off_at_fig10g_over_shifted_starts(load, median, lo, hi):
    # over 20 periods from p = 0.5 the skate at N = 1 slides and is off the floor in 2.8-4.7 %
    # of the samples (median 3.4-4.1 % by version), at N = 0.01 in 98.8-100 % (5 starts
    # shifted by 1e-13, MuJoCo 4.0.1, 4.1.0, 4.2.0; one start alone is 1.0 on 4.0.1, 0.997 on
    # 4.2.0)
    runs = [
        knives.validate(preset("fig10g"), "skate", p0=0.5 + d, periods=20, load=load)
        for d in SHIFTS
    ]
    lifted = [r.lifted_off_fraction for r in runs]
    assert all(lo <= x <= hi for x in lifted), lifted
    assert float(np.median(lifted)) == pytest.approx(median, rel=0.25), lifted
    assert all(r.lifted_off and (r.sliding or load < 1) for r in runs)


@pytest.mark.slow
@pytest.mark.parametrize("preset_name, p0", [("fig2", 0.0), ("fig10g", 0.0), ("fig10g", 0.5)])
def test_skate_stays_down_over_2000_periods(preset_name, p0):
    """`sleigh-mj validate --knife skate [--preset fig10g [--p0 0.5]] --periods 2000`: never
    off the floor, never saturated, the normal force at least 4.00 (measured 3.999994), the
    cone's use at Fig 10g at most 0.56 (measured 0.560, 0.560); the reduced orbit's |F| there
    reaches 25.7, which the cone of 40 holds."""
    prm = preset(preset_name)
    r = knives.validate(prm, "skate", p0=p0, periods=2000)
    assert r.lifted_off_fraction == 0.0 and not r.lifted_off and not r.sliding
    assert r.normal_force_min >= 3.995
    if preset_name == "fig10g":
        assert r.friction_use_max == pytest.approx(0.56, abs=0.02)
        red = reduced.trajectory(prm, p0, 0.0, 2000, samples=16)
        assert np.abs(red.F).max() == pytest.approx(25.7, rel=0.01)


# --- the damper with the exact drive (models/sleigh_damper.xml) ---------------------------


@pytest.mark.validation
def test_damper_prescribed_converges_at_order_one():
    """Eldering's 1/k: Fig 2 from rest, 100 periods, 1600 implicit steps; k = 10 and 100 are
    both above the time step's floor (1.8e-4, reached from k ~ 3000).  Measured: p errors
    9.85e-3 and 9.60e-4, order 1.01."""
    e = [
        knives.validate(FIG2, "damper", drive="prescribed", knife_k=k, periods=100)
        for k in (10.0, 100.0)
    ]
    assert all(r.drive == "prescribed" and r.knife_verdict == "holds" for r in e)
    order = math.log10(e[0].p_rel_err / e[1].p_rel_err)
    assert 0.9 <= order <= 1.12, order
    # the levels of the README's table (prescribed, 1600 steps), within 20 %
    assert e[0].p_rel_err == pytest.approx(9.85e-3, rel=0.2)
    assert e[1].p_rel_err == pytest.approx(9.60e-4, rel=0.2)
    # the slip falls like 1/k too (measured 1.024e-3, 1.021e-4; on the end axis 1.03e-3,
    # 1.12e-4, which the platform's turn u*w*h keeps from falling as fast)
    assert 0.9 <= math.log10(e[0].slip_speed_max / e[1].slip_speed_max) <= 1.1


def test_damper_prescribed_drive_is_exact_and_runs_repeat_bit_identically():
    ideal = crossval.validate(FIG2, periods=2)
    a = knives.simulate(FIG2, "damper", drive="prescribed", periods=2, k=1000.0)
    # another model in between (its own mjData scratch), then the same run again
    knives.simulate(preset("fig10g"), "damper", drive="prescribed", periods=1, k=300.0)
    b = knives.simulate(FIG2, "damper", drive="prescribed", periods=2, k=1000.0)
    for key in ("p", "q", "x", "y", "phi", "F", "slip", "eta_error"):
        assert np.array_equal(a[key], b[key]), key
    # every step ends on eta = eps*sin(tau): at the ideal drive's level (3.9e-10 over 20
    # periods, RK4) or below (measured 3e-19)
    res = np.abs(a["eta_error"]).max()
    assert res <= max(ideal.drive_residual_max, 1e-15)
    assert res <= 3e-18


@pytest.mark.parametrize("integrator", ["mjINT_IMPLICIT", "mjINT_IMPLICITFAST"])
def test_damper_drive_uses_the_integrators_own_matrix(integrator):
    """The drive force is solved with M - h*qDeriv of the integrator in use: one step lands
    on eta = eps*sin(tau + h); with M^-1 alone (the ideal knife's multiplier) it would miss
    by h^2 * (the damper's implicit correction)."""
    sm = fullbody.SleighModel(preset("fig10g"), steps_per_period=800, knife_k=3000.0)
    sm.model.opt.integrator = getattr(mujoco.mjtIntegrator, integrator)
    sim = knives.DamperSim(sm, p0=0.5, q0=0.1)
    worst = 0.0
    for _ in range(50):
        sim.step(8)
        worst = max(worst, abs(sim.eta() - sm.params.eps * math.sin(sim.tau)))
    assert worst <= 1e-14
    assert np.isfinite(sim.momenta()).all()
    sm.model.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4  # no drive would be applied
    with pytest.raises(errors.ModelError, match="implicit"):
        sim.step(1)


# --- the documented levels at Fig 2 (README, "Physical knife edges") ---------------------


@pytest.mark.parametrize(
    "knife, p_err, q_err, F_err",
    [
        ("damper", 1.58e-5, 1.05e-2, 4.75e-3),
        ("skate", 1.56e-1, 1.61e-1, 1.07e-2 if NEW_NOSLIP else None),
        ("wheel", 3.76e-5, 1.05e-2, 2.07e-4),
    ],
)
def test_fig2_twenty_periods_at_the_recommended_settings(knife, p_err, q_err, F_err):
    # Fig 2 from rest, 20 periods, each knife at its default settings (1600 implicit steps,
    # the yoke): the measured errors, within 20 %, the same to 1e-6 of them from 5 starts
    # shifted by 1e-13 (q's 1 % is the yoke's: the exact drive reads q to 2e-3, below; the
    # skate's 16 % is its dry drag along the blade, 1e-5*N at N = 4,
    # test_skate_drag_along_the_blade_grows_with_the_load).  The skate's F before MuJoCo 4.2
    # (no noslip) is its solver's noise: test_the_skates_force_before_mujoco_4_2_is_noise
    r = knives.validate(FIG2, knife, periods=20)
    assert r.knife_verdict == "holds"
    assert r.p_rel_err == pytest.approx(p_err, rel=0.2)
    assert r.q_rel_err == pytest.approx(q_err, rel=0.2)
    if F_err is not None:
        assert r.F_rel_err == pytest.approx(F_err, rel=0.2)


@pytest.mark.skipif(NEW_NOSLIP, reason=f"MuJoCo {mujoco.__version__} has the fixed noslip")
def test_the_skates_force_before_mujoco_4_2_is_noise():
    """Without noslip (before MuJoCo 4.2) the skate's along-blade friction sits on the edge of
    its cone (1e-5 along, 10 across): its F error at Fig 2 (20 periods) is 0.064-0.36 from 5
    starts shifted by 1e-13 (median 0.10 on 4.0.1, 0.12 on 4.1.0), while p's error is the
    same to 1e-5 of it."""
    runs = [knives.validate(FIG2, "skate", p0=d, periods=20) for d in SHIFTS]
    F = [r.F_rel_err for r in runs]
    assert all(0.03 <= f <= 0.6 for f in F), F
    assert 0.05 <= float(np.median(F)) <= 0.25, F
    assert max(F) / min(F) > 1.2, F  # the scatter is there
    p = [r.p_rel_err for r in runs]
    assert max(p) - min(p) <= 1e-5 * max(p) and p[0] == pytest.approx(0.156, rel=0.02), p


# --- where the slip is read ----------------------------------------------------------------


@pytest.mark.validation
@pytest.mark.parametrize(
    "drive, steps, consistency, end_axis",
    [
        ("yoke", 1600, 4.70e-3, 2.79e-5),
        ("prescribed", 1600, 4.70e-3, 2.79e-5),
        ("yoke", 6400, 1.51e-3, 1.334e-5),
    ],
)
def test_damper_slip_equals_eq10a_force_over_k_at_fig2(drive, steps, consistency, end_axis):
    """The damper's physical slip (on the axis at the last step's start) is eq 10a's F/k:
    Fig 2 from rest, 100 periods, k = 1000.  Measured: max|slip + F/k| / max|F/k| 4.70e-3 at
    1600 steps (both drives), 1.51e-3 at 6400; the slip up to 1.021e-5 = max|F|/k, against
    2.79e-5 and 1.33e-5 on the axis at the step's end (which adds about u*w*h)."""
    r = knives.validate(FIG2, "damper", drive=drive, periods=100, steps_per_period=steps)
    assert r.slip_force_consistency <= 1e-2
    assert r.slip_force_consistency == pytest.approx(consistency, rel=0.2)
    assert r.slip_speed_max == pytest.approx(1.021e-5, rel=0.02)
    assert r.slip_end_axis_max == pytest.approx(end_axis, rel=0.05)
    # the knife is not the ideal one: its residual is the end-axis reading
    assert r.constraint_residual_max == r.slip_end_axis_max


def test_the_slip_is_read_on_the_axis_of_the_last_steps_start():
    """``slip()`` is R's velocity at the step's end on the lateral axis at the start of the
    last step (checked against a twin that stops before that step), ``lateral_slip()`` the
    same velocity on the axis at the end: they differ by the platform's turn in the step,
    -u*w*h (Fig 10g from p = 0.5, 1.3 periods: max|u*w*h| 9.5e-4, matched to 2.7e-6 of it); the
    damper's F is -k times that slip (measured to 1.1e-3 of max|k*slip| at Fig 2: the mean
    axis of damper_force is the last step's start's to about u*w'*h**2/2)."""
    sim = knives.make_sim(preset("fig10g"), knife="damper", drive="prescribed", p0=0.5)
    h = sim.model.opt.timestep
    sim.step(37)
    twin = sim.twin()
    twin.load(sim.state())
    sim.step(5)
    twin.step(4)
    e = twin.data.site_xmat[twin._site].reshape(3, 3)[:, 1].copy()
    twin.step(1)
    v = np.zeros(6)
    mujoco.mj_objectVelocity(twin.model, twin.data, mujoco.mjtObj.mjOBJ_SITE, twin._site, v, 0)
    assert sim.slip() == twin.slip() == pytest.approx(float(v[3:] @ e), rel=1e-12, abs=0)
    assert sim.lateral_slip() == twin.lateral_slip()
    diff, turn = [], []
    for _ in range(200):
        sim.step(10)
        u, _, w = sim.platform_velocity()
        diff.append(sim.lateral_slip() - sim.slip())
        turn.append(-u * w * h)
    diff, turn = np.array(diff), np.array(turn)
    assert np.abs(turn).max() > 5e-4  # the turn is there (9.5e-4 measured)
    assert np.abs(diff - turn).max() <= 1e-4 * np.abs(turn).max()
    # the sampled columns are the two readings; F is -k times the slip, to second order
    c = knives.simulate(FIG2, "damper", periods=20, k=1000.0)
    slip = c["slip"][1:]
    assert np.abs(slip + c["F"][1:] / 1000.0).max() <= 3e-3 * np.abs(slip).max()
    assert np.abs(slip + c["F"][1:] / 1000.0).max() >= 1e-4 * np.abs(slip).max()
    assert not np.array_equal(c["slip"], c["slip_end_axis"])


def _slip_per_turn(knife, prm, p0, solref):
    """The fit of a contact's slip against ``-u*w`` over samples 100-400 (4 steps apart),
    in units of the step ``h``."""
    sim = knives.make_sim(prm, knife=knife, p0=p0, solref=solref)
    slip, uw = [], []
    for _ in range(400):
        sim.step(4)
        u, _, w = sim.platform_velocity()
        slip.append(sim.slip())
        uw.append(-u * w)
    slip, uw = np.array(slip[100:]), np.array(uw[100:])
    return float(slip @ uw / (uw @ uw)) / sim.model.opt.timestep


@pytest.mark.validation
@pytest.mark.parametrize(
    "knife, prm, p0",
    [("wheel", FIG2, 0.3), ("wheel", preset("fig10g"), 0.5), ("skate", FIG2, 0.3)],
    ids=["wheel-fig2", "wheel-fig10g", "skate-fig2"],
)
def test_a_contacts_slip_is_its_time_constant_less_a_step(knife, prm, p0):
    """A contact's slip on the step-start axis is about -u*w*(tc/2 - h) (README): the fit at
    tc = 2.04, 8.15 and 32.6 steps (solref 0.008, 0.032, 0.128 at 1600 steps; tc/2 - h = 0.02,
    3.07, 15.3 h).  Measured: 0.019, 3.06, 15.0 (wheel, Fig 2); 0.030, 3.00, 13.2 (wheel,
    Fig 10g); -0.032, 2.86, 14.3 (skate, Fig 2)."""
    c = [_slip_per_turn(knife, prm, p0, sr) for sr in (0.008, 0.032, 0.128)]
    assert abs(c[0]) <= 0.1, c
    assert c[1] == pytest.approx(3.0, abs=0.2), c
    assert c[2] == pytest.approx(14.1, rel=0.1), c


@pytest.mark.validation
def test_damper_error_against_k():
    # the damper's p error against k, Fig 2, 20 periods (README's table): 1/k and faster above
    # the step's floor (1.6e-5 at 1600 steps, reached at k ~ 1000; 1e-5 at 6400); and the
    # 100-period default at k = 1000, 1600 and 4000 steps; each within 20 %
    table = {
        (3, 1600): 2.83e-2,
        (10, 1600): 3.85e-3,
        (30, 1600): 8.24e-4,
        (100, 1600): 1.97e-4,
        (1000, 1600): 1.58e-5,
        (10000, 1600): 1.66e-5,
        (30, 6400): 7.94e-4,
        (100, 6400): 1.80e-4,
        (300, 6400): 4.61e-5,
        (1000, 6400): 9.74e-6,
        (3000, 6400): 1.13e-5,
    }
    got = {
        (k, n): knives.validate(FIG2, "damper", periods=20, knife_k=k, steps_per_period=n).p_rel_err
        for k, n in table
    }
    for key, v in table.items():
        assert got[key] == pytest.approx(v, rel=0.2), (key, got)
    for n, v in ((1600, 2.77e-4), (4000, 1.53e-4)):
        r = knives.validate(FIG2, "damper", periods=100, knife_k=1000, steps_per_period=n)
        assert r.p_rel_err == pytest.approx(v, rel=0.2), (n, r.p_rel_err)


def test_damper_prescribed_at_fig10g_falls_with_k():
    # Fig 10g, 5 periods from p = 0.5, 9920 steps: 0.20, 0.099, 0.065 at k = 1000, 3162,
    # 10000 (README), each within 20 %
    got = [
        knives.validate(
            preset("fig10g"),
            "damper",
            drive="prescribed",
            p0=0.5,
            periods=5,
            knife_k=k,
            steps_per_period=9920,
        ).p_rel_err
        for k in (1000.0, 3162.0, 10000.0)
    ]
    for g, w in zip(got, (0.20, 0.099, 0.065)):
        assert g == pytest.approx(w, rel=0.2), got


@pytest.mark.validation
def test_damper_prescribed_q_error_is_first_order_in_the_step():
    # the exact drive's eta' is the secant over the step, so q is read with an error first
    # order in h: q_rel_err 2.04e-3 and 8.12e-4 at 1600 and 4000 steps (Fig 2, 100 periods,
    # k = 3162), and every step ends on eta = eps*sin(tau) (measured 3.2e-19 and 8e-20)
    r = [
        knives.validate(
            FIG2, "damper", drive="prescribed", periods=100, knife_k=3162.0, steps_per_period=n
        )
        for n in (1600, 4000)
    ]
    assert r[0].q_rel_err == pytest.approx(2.04e-3, rel=0.2)
    assert r[1].q_rel_err == pytest.approx(8.12e-4, rel=0.2)
    assert max(x.drive_residual_max for x in r) <= 3e-18


# --- long runs behind the README's tables (slow: run with -m slow) ------------------------


@pytest.mark.slow
def test_realize_damper_table_at_fig2():
    """`realize --knife damper --sweep k:1:10000:9` (Fig 2 from rest, 100 periods, 1600
    steps): the errors of the README's yoke row, its order and floor, within 20 % (order
    within 0.1)."""
    r = knives.realize("damper", "k:1:10000:9", params=FIG2, periods=100)
    got = [pt["p_rel_err"] for pt in r["points"]]
    want = [2.3e-1, 4.4e-2, 9.9e-3, 2.8e-3, 9.9e-4, 4.4e-4, 2.8e-4, 2.3e-4, 2.1e-4]
    for g, w in zip(got, want):
        assert g == pytest.approx(w, rel=0.2), (got, want)
    assert r["order"] == pytest.approx(1.18, abs=0.1) and r["order_points"] == 5
    assert r["floor"] == pytest.approx(2.1e-4, rel=0.2)


@pytest.mark.slow
@pytest.mark.parametrize(
    "steps, want, order, npts",
    [
        (
            1600,
            [2.26e-1, 4.37e-2, 9.85e-3, 2.80e-3, 9.60e-4, 4.18e-4, 2.51e-4, 1.99e-4, 1.82e-4],
            1.19,
            5,
        ),
        (
            4000,
            [2.25e-1, 4.35e-2, 9.73e-3, 2.70e-3, 8.70e-4, 3.31e-4, 1.64e-4, 1.12e-4, 9.5e-5],
            1.13,
            6,
        ),
        (
            16000,
            [2.25e-1, 4.34e-2, 9.64e-3, 2.63e-3, 8.04e-4, 2.66e-4, 1.00e-4, 4.83e-5, 3.18e-5],
            1.11,
            7,
        ),
    ],
)
def test_damper_prescribed_table_at_fig2(steps, want, order, npts):
    """The exact drive's rows of the README's table (`realize --knife damper --drive
    prescribed --sweep k:1:10000:9 --preset fig2 --steps-per-period N`, 100 periods from
    rest): each error within 20 %, the fitted order within 0.1."""
    r = knives.realize(
        "damper",
        "k:1:10000:9",
        params=FIG2,
        periods=100,
        drive="prescribed",
        steps_per_period=steps,
    )
    got = [pt["p_rel_err"] for pt in r["points"]]
    for g, w in zip(got, want):
        assert g == pytest.approx(w, rel=0.2), (got, want)
    assert r["order"] == pytest.approx(order, abs=0.1) and r["order_points"] == npts


@pytest.mark.slow
@pytest.mark.parametrize(
    "knife, settings, p_steady, p_err, F_err, slip, end_axis, normal",
    [
        ("damper", {}, 0.24531, 1.1e-3, 5.5e-3, 1.17e-5, 5.53e-5, None),
        # N = 4: its drag; from MuJoCo 4.2 with noslip (the end axis not measured there)
        ("skate", {}, 0.20609, 1.6e-1, 7.5e-2, 1.3e-6, None, 4.00)
        if NEW_NOSLIP
        else ("skate", {}, 0.20609, 1.6e-1, 8.3e-2, 9.12e-6, 3.89e-5, 4.00),
        ("skate", {"load": 0.01}, 0.24529, 1.2e-3, 1.0e-3, 1.53e-6, None, 0.0100)
        if NEW_NOSLIP
        else ("skate", {"load": 0.01}, 0.24529, 1.2e-3, 4.8e-3, 1.53e-6, 4.62e-5, 0.0100),
        ("wheel", {}, 0.24536, 8.8e-4, 1.0e-3, 8.87e-7, 4.86e-5, 0.100),
    ],
)
def test_fig2_steady_level_over_2000_periods(
    knife, settings, p_steady, p_err, F_err, slip, end_axis, normal
):
    """The README's 2000-period table (Fig 2 from rest, default settings, and the skate at
    its old load 0.01): the steady strobed p to 5e-5 (0.02 %), the errors and the slip (on
    the step-start axis, and on the end axis; the damper's slip against F/k, 4.57e-3) within
    20 %, the smallest normal force within 2 %, never saturated."""
    r = knives.validate(FIG2, knife, periods=2000, **settings)
    assert r.slip_speed_max == pytest.approx(slip, rel=0.2)
    if end_axis is not None:
        assert r.slip_end_axis_max == pytest.approx(end_axis, rel=0.2)
    if knife == "damper":
        assert r.slip_force_consistency == pytest.approx(4.57e-3, rel=0.2)
    if normal is not None:
        assert r.normal_force_min == pytest.approx(normal, rel=0.02)
        assert r.friction_saturated_fraction == 0.0
    assert r.knife_verdict == "holds"
    assert r.p_steady == pytest.approx(p_steady, abs=5e-5)
    assert r.p_steady_reduced == pytest.approx(0.24558, abs=5e-5)
    assert r.p_rel_err == pytest.approx(p_err, rel=0.2)
    assert r.F_rel_err == pytest.approx(F_err, rel=0.2)


@pytest.mark.slow
def test_realize_contacts_friction_is_a_capacity_and_solref_the_stiffness():
    """The README's contact sweeps at Fig 2 (100 periods): the wheel slides at friction 0.1
    and holds with an unchanged error from 1 to 1000; the skate (N = 4) slides at 1e-4 and
    1e-3 and holds from 0.01 with its drag's error, its lateral force noisy from 10 on; the
    skate's slip against 1/solref has order 1.24, its p error the drag's (each number within
    20 %, the order within 0.1)."""
    w = knives.realize("wheel", "friction:0.1:1000:5", params=FIG2, periods=100)["points"]
    assert w[0]["friction_saturated_fraction"] == pytest.approx(0.04, rel=0.2)
    held = [pt["p_rel_err"] for pt in w[1:]]
    assert all(pt["friction_saturated_fraction"] == 0 for pt in w[1:])
    for e in held:
        assert e == pytest.approx(2.6e-4, rel=0.2), held
    sk = knives.realize("skate", "friction:0.0001:1000:8", params=FIG2, periods=100)["points"]
    for pt, sat in zip(sk[:2], (0.9944, 0.9838)):
        assert pt["friction_saturated_fraction"] == pytest.approx(sat, abs=0.02)
    assert all(pt["friction_saturated_fraction"] == 0 for pt in sk[2:])
    for pt in sk[2:]:
        assert 0.158 * 0.8 <= pt["p_rel_err"] <= 0.161 * 1.2, pt["p_rel_err"]
    for pt, F in zip(sk[3:], (4.1e-2, 4.1e-2, 9.6e-2, 0.96, 9.9)):
        assert pt["F_rel_err"] == pytest.approx(F, rel=0.2), pt["value"]
    sr = knives.realize("skate", "solref:0.008:0.128:3", params=FIG2, periods=100)
    for pt, e, v in zip(sr["points"], (0.161, 0.162, 0.167), (9.12e-6, 5.46e-5, 2.85e-4)):
        assert pt["p_rel_err"] == pytest.approx(e, rel=0.2)
        assert pt["slip_speed_max"] == pytest.approx(v, rel=0.2)
    v = [pt["slip_speed_max"] for pt in sr["points"]]
    assert math.log(v[2] / v[0]) / math.log(16) == pytest.approx(1.24, abs=0.1)
    assert math.isnan(sr["order"]) and sr["order_against"] == "1/solref"


@pytest.mark.slow
def test_damper_prescribed_at_fig10g_statistics():
    """`validate --statistics --preset fig10g --knife damper --drive prescribed --knife-k
    100000 --steps-per-period 48000 --periods 2000` on the 8 independent segments (17 minutes
    on one core): the knives guide's numbers (exponent 0.9303 against the reduced 0.8949, RMS
    p 1.9451 and 1.9290, RMS q 0.4763 and 0.4715, sigma**2 219.0 and 125.2, energy distance
    9.21e-4, floor 7.14e-4), each value within 2 % (the energy distances within 20 %): the
    exponent and the RMS within 2 combined errors of the reduced model's (measured 1.05,
    0.83, 0.60), sigma**2 not within 3 (measured 4.2)."""
    from sleigh_mj import statistics

    o = statistics.validate_statistics(
        preset("fig10g"),
        periods=2000,
        knife="damper",
        drive="prescribed",
        knife_k=1e5,
        steps_per_period=48000,
        workers=2,
    )
    for k, fb, red in (
        ("lyap", 0.9303, 0.8949),
        ("p_rms", 1.9451, 1.9290),
        ("q_rms", 0.4763, 0.4715),
        ("sigma2", 219.03, 125.20),
    ):
        assert getattr(o, f"{k}_fullbody") == pytest.approx(fb, rel=0.02), k
        assert getattr(o, f"{k}_reduced") == pytest.approx(red, rel=0.02), k
    assert o.energy_distance == pytest.approx(9.21e-4, rel=0.2)
    assert o.energy_distance_floor == pytest.approx(7.14e-4, rel=0.2)

    def z(k):
        a, b = getattr(o, f"{k}_fullbody"), getattr(o, f"{k}_reduced")
        return abs(a - b) / math.hypot(
            getattr(o, f"{k}_fullbody_stderr"), getattr(o, f"{k}_reduced_stderr")
        )

    assert all(z(k) <= 2 for k in ("lyap", "p_rms", "q_rms")) and z("sigma2") > 3


def test_renormalise_scales_the_full_state_separation():
    # b <- a + c (b - a) in qpos, qvel and act, b's time set to a's: the separation in the
    # full state, and so (to first order) in (p, q), scales by exactly c
    sm = knives.NativeModel(preset("fig10g"), "wheel")
    A = knives.NativeSim(sm, p0=0.5, q0=0.1)
    B = knives.NativeSim(sm, p0=0.5 + 1e-6, q0=0.1 - 2e-6)
    A.step(37)
    B.step(37)
    before = {f: getattr(B.data, f) - getattr(A.data, f) for f in ("qpos", "qvel", "act")}
    dpq = np.subtract(B.momenta(), A.momenta())
    knives.renormalise(sm.model, A.data, B.data, 0.25)
    for f, d in before.items():
        np.testing.assert_allclose(
            getattr(B.data, f) - getattr(A.data, f), 0.25 * d, rtol=1e-9, atol=1e-15
        )
    assert B.data.time == A.data.time
    np.testing.assert_allclose(np.subtract(B.momenta(), A.momenta()), 0.25 * dpq, rtol=1e-4)


@pytest.mark.validation
def test_skate_drag_along_the_blade_grows_with_the_load():
    # MuJoCo's minimum friction 1e-5 along the blade drags with 1e-5 of the normal load: the
    # skate's p error after 10 periods at Fig 2 is 0.150, 3.75e-2, 3.72e-3 and 3.42e-4 at
    # N = 4 (the default), 1, 0.1 and 0.01 (models/README.md), each within 20 %: linear in N
    # (the viscous drag there is nu1*u = 2.5e-4).  At Fig 10g (nu1 = 0.35) one period from
    # p = 0.5 moves by 4.7e-5 of max |p| from N = 3 to N = 4, against the skate's own error
    # 7.7e-4 there (N = 0.1: 8.4e-4; the drag opposes it)
    for load, e in ((4.0, 0.150), (1.0, 3.75e-2), (0.1, 3.72e-3), (0.01, 3.42e-4)):
        r = knives.validate(FIG2, "skate", periods=10, load=load)
        assert r.p_rel_err == pytest.approx(e, rel=0.2), (load, r.p_rel_err)
    g = preset("fig10g")
    p3, p4 = (knives.simulate(g, "skate", p0=0.5, periods=1, load=n)["p"] for n in (3.0, 4.0))
    shift = np.abs(p4 - p3).max() / np.abs(p3).max()  # per unit of load
    assert shift == pytest.approx(4.66e-5, rel=0.2), shift
    # the drag at N = 4 (4 * 4.66e-5) is a quarter of the skate's own one-period error 7.7e-4
    red = reduced.trajectory(g, 0.5, 0.0, 1, samples=16)
    own = np.abs(p4 - red.p).max() / np.abs(red.p).max()
    assert own == pytest.approx(7.7e-4, rel=0.2) and 4 * shift < 0.3 * own, (shift, own)
    light = knives.validate(g, "skate", p0=0.5, periods=1, load=0.1).p_rel_err
    assert light == pytest.approx(8.4e-4, rel=0.2) and light > own  # the drag opposes it


def test_native_model_out_of_reach_names_the_flags_that_cause_it():
    """A geometry whose added bodies cannot fit inside any I0 of the range names the length
    that is too far (--a here) and a range of it that works, never an I0 beyond I0's range."""
    with pytest.raises(ValueError) as e:
        knives.NativeModel(SleighParams(a=-1e5), "wheel")
    msg = str(e.value)
    assert e.value.names == ("a",), e.value.names
    assert msg.startswith("a must be in [") and "I0 must be" not in msg, msg
    assert e.value.text(lambda n: f"--{n}").startswith("--a must be in [")
    lo, hi = (float(v) for v in msg.split("[", 1)[1].split("]", 1)[0].split(", "))
    assert lo < 0 < hi
    for a in (lo, hi, 0.5 * lo, 0.5 * hi):  # the bounds given are met: the model compiles
        knives.NativeModel(SleighParams(a=a), "wheel")
    # reachable by raising I0: then --I0 and the length are both offered
    with pytest.raises(ValueError, match=r"^I0 must be > [\d.e+]+ or a in \[") as e:
        knives.NativeModel(SleighParams(a=500.0), "wheel")
    need = float(str(e.value).split("> ", 1)[1].split(" ", 1)[0])
    assert need < 1e6
    knives.NativeModel(SleighParams(a=500.0, I0=need), "wheel")
    with pytest.raises(ValueError, match=r"^mu must satisfy 1e-05 < mu"):
        knives.NativeModel(SleighParams(mu=1e-6), "damper")
    with pytest.raises(ValueError, match=r"^mu must satisfy .* mu < 0.99989"):
        knives.NativeModel(SleighParams(mu=0.99995), "wheel")


def test_native_settings_and_drive_refused_in_the_librarys_words():
    with pytest.raises(
        ValueError,
        match=r"^noslip must be (0 for the skate: .*|an integer with 0 <= noslip <= 1000 for "
        r"the skate); got 1000000000000$",
    ):
        knives.NativeModel(FIG2, "skate", noslip=10**12)
    with pytest.raises(ValueError, match=r"^sweep noslip is refused for the wheel: "):
        knives.parse_sweep("wheel", "noslip:1:1e12:3")
    with pytest.raises(ValueError, match=r"^drive must be one of prescribed, yoke; got 'bogus'"):
        knives.simulate(FIG2, "damper", drive="bogus", periods=1)
    with pytest.raises(ValueError, match=r"^knife must be one of damper, skate, wheel"):
        knives.simulate(FIG2, "bogus", periods=1)
    for v in (math.inf, -math.inf, math.nan, 0.0):
        with pytest.raises(ValueError, match=r"^knife_k must be finite and satisfy 0 < k"):
            knives.check_knife("damper", None, v)
        with pytest.raises(ValueError, match=r"^knife_k must be finite and satisfy 0 < k"):
            knives.NativeModel(FIG2, "damper", k=v)


# --- hardening: a knife's k that the model can compute, MuJoCo's warnings as one line ------


@pytest.mark.parametrize(
    "knife, drive, k",
    [
        ("damper", "prescribed", 1e308),
        ("damper", "yoke", 1e13),
        ("damper", "yoke", 0.0),
        ("skate", "yoke", 1e7),
        ("wheel", "yoke", 1e-6),
        ("wheel", "yoke", math.inf),
        ("skate", "yoke", math.nan),
    ],
)
def test_knife_k_beyond_what_the_model_computes_is_refused(knife, drive, k, capsys):
    from sleigh_mj.cli import main

    lo, hi = knives.KNIFE_K_LIMITS[knife]
    with pytest.raises(
        ValueError,
        match="^knife_k must be finite and satisfy .*"
        + re.escape(f"{hi:g}")
        + f".* for knife {knife}, got",
    ):
        knives.validate(FIG2, knife, drive=drive, knife_k=k, periods=1)
    assert (
        main(
            [
                "validate",
                "--knife",
                knife,
                "--drive",
                drive,
                "--knife-k",
                repr(k),
                "--periods",
                "1",
                "--json",
            ]
        )
        == 2
    )
    cap = capsys.readouterr()
    lines = cap.err.strip().splitlines()
    assert len(lines) == 1 and "--knife-k" in lines[0] and f"{hi:g}" in lines[0], cap.err
    assert cap.out == ""


def test_knife_k_at_its_bounds_computes():
    for knife, k in (
        ("damper", knives.KNIFE_K_LIMITS["damper"][1]),
        ("wheel", knives.KNIFE_K_LIMITS["wheel"][1]),
        ("skate", knives.KNIFE_K_LIMITS["skate"][0]),
    ):
        drive = "prescribed" if knife == "damper" else "yoke"
        r = knives.validate(FIG2, knife, drive=drive, knife_k=k, periods=1)
        assert math.isfinite(r.p_rel_err), (knife, k)


def test_no_exception_escapes_the_compiled_callback(capfd):
    # k = 1e308 makes the exact drive's solve divide by inf: the callback gives nan (numba's
    # numpy error model), MuJoCo's acceleration check sees it, and the step raises one
    # MuJoCoWarning; nothing is printed ("Exception ignored" tracebacks were, at every call)
    sm = fullbody.SleighModel(FIG2, steps_per_period=400, knife_k=1e308)
    sim = knives.DamperSim(sm)
    with pytest.raises(fullbody.MuJoCoWarning, match=r"MuJoCo: Nan, Inf or huge value"):
        sim.step(400)
    out, err = capfd.readouterr()
    assert "Exception ignored" not in err and "Traceback" not in err and "WARNING" not in out


def test_mujoco_instability_is_one_line_with_mujocos_text_and_time(tmp_path):
    # a damper too stiff for the step given: MuJoCo warns of a bad acceleration and resets
    # the state; the error quotes MuJoCo's text, with the time it happened, MuJoCo's own
    # WARNING line is not printed, and no MUJOCO_LOG.TXT appears in the current folder
    import subprocess
    import sys

    p = subprocess.run(
        [
            sys.executable,
            "-m",
            "sleigh_mj.cli",
            "validate",
            "--knife",
            "damper",
            "--knife-k",
            "1e10",
            "--periods",
            "2",
            "--steps-per-period",
            "1600",
            "--json",
        ],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert p.returncode == 1, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in p.stderr, p.stderr
    m = re.search(r"MuJoCo: Nan, Inf or huge value in \w+ .*Time = ([\d.]+)", lines[0])
    assert m and 0 < float(m.group(1)) < 4 * math.pi, lines[0]
    assert "WARNING" not in p.stdout and p.stdout == ""
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()


def test_a_sleigh_that_does_not_follow_is_never_said_to_hold(monkeypatch):
    # the verdict reads the error, not only saturation and lift-off: a skate whose friction
    # is far beyond what the solver resolves "held" with p_rel_err 28.7 (1e8; refused now), so
    # a sleigh that stays at rest is made here by stopping its drive: p error 1, never "holds"
    r = knives.validate(FIG2, "skate", periods=2)
    assert r.knife_verdict == "holds" and r.p_rel_err <= knives.FOLLOW_TOL
    real = knives.sample  # the sampled run validate compares

    def frozen(*a, **kw):
        out = real(*a, **kw)
        out["p"] = np.zeros_like(out["p"])
        return out

    monkeypatch.setattr(knives, "sample", frozen)
    r = knives.validate(FIG2, "skate", periods=2)
    assert r.p_rel_err == pytest.approx(1.0)
    assert r.knife_verdict.startswith("does not follow the reduced model (p error 1 > 0.5)")


@pytest.mark.parametrize("value", [1, 5, 100, 2.5, -1, math.nan, True, "5"])
def test_noslip_is_refused_for_the_wheel_with_the_reason(value):
    # it changes the wheel's errors by under 0.1 % (measured 0.03-0.05 %) on every version
    with pytest.raises(ValueError, match=r"^noslip must be 0 for the wheel: .*does not help"):
        knives.make_sim(FIG2, knife="wheel", noslip=value)
    for zero in (0, 0.0, np.int64(0)):  # the default, given explicitly, still runs
        assert knives.NativeModel(FIG2, "wheel", noslip=zero).model.opt.noslip_iterations == 0


@pytest.mark.skipif(NEW_NOSLIP, reason=f"MuJoCo {mujoco.__version__} has the fixed noslip")
@pytest.mark.parametrize("value", [1, 5, 100, 2.5, -1, math.nan, True, "5"])
def test_the_skates_noslip_is_refused_before_mujoco_4_2_naming_the_version(value):
    # before 4.2 the post-solver returns an along-blade force of 1.3 times the normal force
    # (the cone allows 1e-5 of it) and the sleigh stops (Fig 10g, p = 0.5: p = -0.014 after
    # one step, noslip 5, 20 or 100; test_noslip_before_mujoco_4_2_stops_the_skate)
    assert knives.DEFAULTS["skate"]["noslip"] == knives.SKATE_NOSLIP == 0
    with pytest.raises(
        ValueError,
        match=rf"^noslip must be 0 for the skate: before MuJoCo 4.2 .*far outside the blade's "
        rf"1e-5 friction cone.*; this is MuJoCo {re.escape(mujoco.__version__)} \(upgrade",
    ):
        knives.make_sim(FIG2, knife="skate", noslip=value)
    assert knives.NativeModel(FIG2, "skate", noslip=0).model.opt.noslip_iterations == 0


@pytest.mark.skipif(not NEW_NOSLIP, reason=f"MuJoCo {mujoco.__version__} is before 4.2")
def test_the_skate_runs_noslip_from_mujoco_4_2():
    assert knives.DEFAULTS["skate"]["noslip"] == knives.SKATE_NOSLIP == 1
    assert knives.NativeModel(FIG2, "skate").model.opt.noslip_iterations == 1
    assert knives.NativeModel(FIG2, "skate", noslip=5.0).model.opt.noslip_iterations == 5
    assert knives.NativeModel(FIG2, "skate", noslip=0).model.opt.noslip_iterations == 0
    for bad in (-1, 2.5, math.nan, True, "5", knives.NOSLIP_MAX + 1):
        with pytest.raises(
            ValueError, match=r"^noslip must be an integer with 0 <= noslip <= 1000 for the skate"
        ):
            knives.NativeModel(FIG2, "skate", noslip=bad)


@pytest.mark.validation
@pytest.mark.skipif(not NEW_NOSLIP, reason=f"MuJoCo {mujoco.__version__} is before 4.2")
@pytest.mark.parametrize("k", range(5))
def test_the_skate_with_noslip_holds_fig2s_force_to_2_percent(k):
    """Fig 2 from rest (shifted by k*1e-13), 20 periods, the skate's defaults on MuJoCo 4.2
    (noslip 1): F error 0.01069, slip 1.57e-7, the same for every start (measured; without
    noslip 0.10-0.27 and about 1e-5, scattered by the start's rounding); p's 15.6 % is the dry
    drag along the blade, 1e-5*N, on every version."""
    r = knives.validate(FIG2, "skate", p0=k * 1e-13, periods=20)
    assert r.settings["noslip"] == 1 and r.knife_verdict == "holds"
    assert r.F_rel_err < 0.02
    assert r.F_rel_err == pytest.approx(0.01069, rel=0.02)
    assert r.slip_speed_max == pytest.approx(1.57e-7, rel=0.1)
    assert r.p_rel_err == pytest.approx(0.156, rel=0.02)


def test_noslip_before_mujoco_4_2_stops_the_skate():
    # the post-solver switched on in the compiled model itself: the skate, Fig 10g from
    # p = 0.5, noslip 5, first step.  Before 4.2 the force along the blade is 5.16 against a
    # normal force of 3.89 (the cone allows 1e-5 of it) and p falls from 0.5 to -0.014; from
    # 4.2 on, and without noslip on every version, it stays in the cone and p is 0.4975.  The
    # wheel, Fig 2, 20 periods: p moves by 1e-8 of its largest value (measured 1.06e-8)
    g = preset("fig10g")
    stops = (-0.014, (1.0, 2.0))
    holds = (0.4975, (0.0, 1.01e-5))
    for ns, (want_p, ratio) in ((0, holds), (5, holds if NEW_NOSLIP else stops)):
        sm = knives.NativeModel(g, "skate", noslip=0)
        sm.model.opt.noslip_iterations = ns
        sim = knives.NativeSim(sm, p0=0.5)
        sim.step(1)
        f6 = np.zeros(6)
        mujoco.mj_contactForce(sim.model, sim.data, 0, f6)
        assert ratio[0] <= abs(f6[1]) / f6[0] <= ratio[1], (ns, f6[:3])
        assert sim.momenta()[0] == pytest.approx(want_p, abs=2e-3), ns
    runs = []
    for ns in (0, 5):
        sm = knives.NativeModel(FIG2, "wheel")
        sm.model.opt.noslip_iterations = ns
        runs.append(knives.simulate(FIG2, "wheel", periods=20, model=sm)["p"])
    moved = np.abs(runs[1] - runs[0]).max() / np.abs(runs[0]).max()
    assert 0 < moved < 5e-8, moved


def test_a_refused_noslip_sweep_is_one_line(capsys):
    from sleigh_mj.cli import main

    knife = "skate" if not NEW_NOSLIP else "wheel"
    with pytest.raises(ValueError, match=rf"^sweep noslip is refused for the {knife}: "):
        knives.parse_sweep(knife, "noslip:5:100:3")
    argv = ["realize", "--knife", knife, "--sweep", "noslip:5:100:3", "--preset", "fig10g"]
    assert main([*argv, "--periods", "1", "--json"]) == 2
    cap = capsys.readouterr()
    lines = cap.err.strip().splitlines()
    assert len(lines) == 1 and cap.out == "", cap.err
    assert f"--sweep noslip is refused for the {knife}" in lines[0]
    assert "Traceback" not in cap.err


def test_validate_takes_a_knifes_settings_by_name(capsys):
    # --knife-set gives validate the settings the library takes by name: the same numbers as
    # knives.validate with them, and the settings it ran with in its JSON
    from sleigh_mj.cli import main

    argv = ["validate", "--knife", "wheel", "--knife-set", "load=4, solref=0.004"]
    assert main([*argv, "--periods", "2", "--json"]) == 0
    got = json.loads(capsys.readouterr().out)
    want = knives.validate(FIG2, "wheel", periods=2, load=4.0, solref=0.004)
    assert got["settings"]["load"] == 4.0 and got["settings"]["solref"] == 0.004
    assert got["p_rel_err"] == want.p_rel_err and got["F_rel_err"] == want.F_rel_err
    # a time constant in steps: 2h is two steps of 2 pi / steps_per_period
    argv = ["validate", "--knife", "skate", "--knife-set", "solref=2h,yoke_solref=2.5h"]
    assert main([*argv, "--steps-per-period", "3200", "--periods", "1", "--json"]) == 0
    got = json.loads(capsys.readouterr().out)["settings"]
    assert got["solref"] == 4 * np.pi / 3200 and got["yoke_solref"] == 5 * np.pi / 3200


@pytest.mark.parametrize(
    "args,says",
    [
        (["--knife-set", "load=4"], "--knife-set: only a physical knife"),
        (["--knife", "damper", "--knife-set", "load=4"], "--knife-set: the damper's are k, "),
        (["--knife", "skate", "--knife-set", "solref"], "--knife-set must be NAME=VALUE"),
        (["--knife", "skate", "--knife-set", "solref=nan"], "--knife-set must be NAME=VALUE"),
        (
            ["--knife", "skate", "--knife-set", "solref=-1"],
            "--knife-set solref must be a number in",
        ),
        (["--knife", "wheel", "--knife-set", "noslip=5"], "--knife-set noslip must be 0 for"),
        (["--knife", "skate", "--knife-set", "noslip=2.5"], "--knife-set noslip must be "),
        (["--knife", "wheel", "--knife-set", "friction=3", "--knife-k", "2"], "give one"),
        (["--knife", "wheel", "--knife-set", "solref=2h"], "is in steps: give --steps-per-"),
        (["--knife", "wheel", "--knife-set", "solref=2x"], "a number of steps (2h); got"),
        (["--knife", "damper", "--knife-set", "servo=0", "--statistics"], "--knife-set servo"),
        # hardening, third round: duplicates, steps for what is not a time constant, values
        # outside any meaning (load=1e300 aborted inside MuJoCo)
        (["--knife", "damper", "--knife-set", "k=1000,k=5"], "--knife-set k is given twice"),
        (
            ["--knife", "skate", "--knife-set", "load=2h", "--steps-per-period", "1600"],
            "--knife-set load=2h: only a time constant (solref, yoke_solref) is given in steps",
        ),
        (
            ["--knife", "skate", "--knife-set", "impratio=2h", "--steps-per-period", "1600"],
            "--knife-set impratio=2h: only a time constant",
        ),
        (
            ["--knife", "skate", "--knife-set", "load=1e300"],
            "--knife-set load must be a number in (0, 10000], got 1e+300",
        ),
        (
            ["--knife", "wheel", "--knife-set", "solref=1e10"],
            "--knife-set solref must be a number in (0, 10], got 10000000000.0",
        ),
        (["--knife", "wheel", "--knife-set", "servo=1e6"], "--knife-set servo must be a number in"),
    ],
)
def test_bad_knife_settings_are_one_line_naming_the_flag(tmp_path, capsys, args, says):
    from sleigh_mj.cli import main

    out = tmp_path / "v.json"
    argv = ["validate", *args, "--periods", "16"]
    if "--statistics" in args:
        argv += ["--out", str(out)]
    assert main(argv) == 2
    cap = capsys.readouterr()
    lines = cap.err.strip().splitlines()
    assert len(lines) == 1 and cap.out == "" and "Traceback" not in cap.err, cap.err
    assert says in lines[0], lines[0]
    assert not list(tmp_path.iterdir())


def test_each_setting_at_its_bound_computes_and_beyond_it_is_refused():
    # knives.SETTING_LIMITS: at the bound the model compiles and steps (MuJoCo may call the
    # run unstable, one line; it does not abort), beyond it the library says the range
    for name, hi in knives.SETTING_LIMITS.items():
        knife = "damper" if name in ("servo", "yoke_solref") else "skate"
        sim = knives.make_sim(FIG2, knife=knife, **{name: hi})
        try:
            sim.step(4)
        except errors.SimulationError as e:
            assert "unstable" in str(e), e
        with pytest.raises(ValueError, match=rf"^{name} must be a number in \(0, {hi:g}\]"):
            knives.make_sim(FIG2, knife=knife, **{name: hi * 1.001})


def test_realize_order_is_against_the_stiffness_for_every_knife(capsys):
    # a contact's solref is a time constant, its stiffness 1/solref: a contact's order is
    # positive where the error falls as it stiffens (the skate's printed "order -0.976");
    # the human output lists every case, Fig 10g's too, with a verdict where the knife fails
    from sleigh_mj.cli import main

    r = knives.realize("wheel", "solref:0.008:0.128:3", params=FIG2, periods=5)
    assert r["order_against"] == "1/solref"
    v = np.array(r["sweep"]["values"])
    e = [p["p_rel_err"] for p in r["points"]]
    assert e[0] < e[1] < e[2]  # the stiffer contact (smaller solref) errs less ...
    assert r["order"] == knives.fit_order(1 / v, e)[0] and r["order_points"] >= 2
    assert r["order"] > 0.5  # ... so the order is positive (measured 1.19)
    assert knives.realize("damper", "k:10:100:2", params=FIG2, periods=3)["order_against"] == "k"
    assert main(["realize", "--knife", "damper", "--sweep", "k:10:100:2", "--periods", "2"]) == 0
    out = capsys.readouterr().out
    assert "against k" in out and "fig2:" in out and "fig10g:" in out
    assert len([ln for ln in out.splitlines() if ln.startswith("    k=")]) == 4


@pytest.mark.validation
def test_default_steps_suit_the_damper_at_the_point():
    # the damper with k = 1000 holds its recommended 1600 steps a period at Fig 2 but not at
    # Fig 10i (MuJoCo's bad-acceleration warning within a period from 2 of the 8 segment
    # starts of validate --statistics, the third and the sixth; 5 of 8 on the overlapping
    # starts before 2026-12-23; stable from 1920, by bisection over 30 periods): the
    # automatic choice probes the run's states, keeps 1600 where it holds, else takes the
    # first doubling that holds, times 1.5
    from sleigh_mj import statistics
    from sleigh_mj.fullbody.simulation import MuJoCoWarning

    def starts(name):
        return statistics.segment_starts(
            preset(name), 0.5, 0.0, transient=200, segments=8, length=250
        )[:8]

    k = {"k": 1000.0}
    assert (
        knives.stable_steps(preset("fig2"), knife="damper", starts=[(0.0, 0.0)], settings=k) == 1600
    )
    st = starts("fig10i")
    assert knives.stable_steps(preset("fig10i"), knife="damper", starts=st, settings=k) == 4800
    sim = knives.make_sim(
        preset("fig10i"), knife="damper", steps_per_period=1600, p0=st[2][0], q0=st[2][1], k=1000.0
    )
    with pytest.raises(MuJoCoWarning, match="mjWARN_BADQACC"):
        sim.step(1600)
    # validate probes its start and the reduced orbit at a quarter, half and three quarters
    # of the run: over 40 periods from p = 0.5 the orbit reaches the states 1600 cannot hold,
    # and the run ends without a warning
    r = knives.validate(preset("fig10i"), "damper", knife_k=1000.0, p0=0.5, periods=40)
    assert r.steps_per_period == 4800 and r.periods == 40


def test_stable_steps_gives_up_with_one_line_naming_the_flag(monkeypatch):
    monkeypatch.setattr(knives, "MAX_AUTO_STEPS", 3200)
    with pytest.raises(
        ValueError, match=r"unstable at every step count up to 3200.*steps_per_period"
    ):
        knives.stable_steps(
            preset("fig10i"), knife="damper", starts=[(0.5, 0.0)], settings={"k": 1e10}
        )


@pytest.mark.validation
def test_at_knife8_the_skates_floor_is_the_cranks_servo_not_its_contact():
    """knife8, 5 periods from the reduced attractor (300 periods from p = 0.5), the skate at
    N = 4 with solref = yoke_solref = 2h at 25600 steps: p error 0.0777 with the crank servo
    at its default frequency 200 (its lag 7.6e-3 rad; 0.0769 at 51200 steps: the floor), the
    same digits without noslip; 0.0069 with the servo at 3200 (lag 3e-5), and 0.0036 at
    51200 steps (first order again).  Measured on MuJoCo 4.2.0."""
    prm = preset("knife8")
    pm = reduced.poincare_map(prm, 0.5, 0.0, 300)
    n = 25600
    kw = dict(
        p0=float(pm[-1, 0]),
        q0=float(pm[-1, 1]),
        periods=5,
        steps_per_period=n,
        solref=4 * math.pi / n,
        yoke_solref=4 * math.pi / n,
        load=4.0,
    )
    slow = knives.validate(prm, "skate", **kw)
    assert slow.p_rel_err == pytest.approx(0.0777, rel=0.1)
    assert slow.crank_lag_max == pytest.approx(7.6e-3, rel=0.1)
    fast = knives.validate(prm, "skate", servo=3200.0, **kw)
    assert fast.p_rel_err == pytest.approx(0.0069, rel=0.2)
    assert fast.crank_lag_max < 1e-4
    if NEW_NOSLIP:  # the along-blade conditioning plays no part here
        off = knives.validate(prm, "skate", noslip=0, **kw)
        assert off.p_rel_err == pytest.approx(slow.p_rel_err, rel=1e-3)


def test_contact_knives_converge_at_first_order_in_the_step_at_a_time_constant_of_2h():
    # Fig 10g, 5 periods from p = 0.5: with the contact's and the yoke pin's time constants
    # both at 2h (MuJoCo's floor), the skate's and the wheel's momentum errors fall at first
    # order in h (measured 0.254, 0.125, 0.0637 and 0.274, 0.139, 0.0717 at 1600, 3200,
    # 6400 steps; on to 5.7e-3 and 7.4e-3 at 51200).  With the yoke at its default 0.008 the
    # yoke is the floor (order 0.6-0.7 over 1600-51200)
    g = preset("fig10g")
    for knife, errs in (("skate", (0.254, 0.125, 0.0637)), ("wheel", (0.274, 0.139, 0.0717))):
        got = []
        for n in (1600, 3200, 6400):
            h = 2 * math.pi / n
            r = knives.validate(
                g,
                knife,
                p0=0.5,
                periods=5,
                steps_per_period=n,
                solref=2 * h,
                yoke_solref=2 * h,
                load=4.0,
            )
            assert r.lifted_off_fraction == 0 and r.friction_saturated_fraction == 0
            got.append(r.p_rel_err)
        np.testing.assert_allclose(got, errs, rtol=0.05)
        order = math.log(got[0] / got[2]) / math.log(4)
        assert 0.9 <= order <= 1.1, (knife, order)


def test_parse_settings_reads_values_and_steps_and_refuses_by_name():
    # the command line's --knife-set, in the library: a time constant in steps is
    # 2 * 2 pi / N; names are the knife's; knife_k and its setting are not both given
    got = knives.parse_settings("solref=2h, load=4", knife="skate", steps_per_period=6400)
    assert got == {"solref": pytest.approx(4 * math.pi / 6400, rel=1e-15), "load": 4.0}
    assert knives.parse_settings(None, knife="wheel") == {}
    for text, kw, match in (
        ("load=2h", {"steps_per_period": 1600}, "only a time constant"),
        ("solref=2h", {}, "is in steps: give"),
        ("load=4,load=5", {}, "given twice"),
        ("load", {}, "NAME=VALUE pairs"),
        ("friction=3", {"knife_k": 2.0}, "both set the skate's friction"),
        ("bogus=1", {}, "the skate's are"),
    ):
        with pytest.raises(ValueError, match=match):
            knives.parse_settings(text, knife="skate", **kw)
