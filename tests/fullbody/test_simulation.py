"""The simulation type: one interface for every (knife, drive), one factory, one estimator."""

import math
import os

import mujoco
import numpy as np
import pytest

from sleigh_mj import errors, fullbody, knives
from sleigh_mj.fullbody.estimator import D0, pair_lyapunov
from sleigh_mj.fullbody.knives import REALIZATIONS, make_sim
from sleigh_mj.fullbody.simulation import Simulation
from sleigh_mj.params import preset

FIG10G = preset("fig10g")

# set_state then momenta(): eq 8 read back through MuJoCo's own momenta.  The exact-drive
# models hold the paper's bodies exactly; the yoke's pin block moves along xi with the
# crank (1e-5 of the mass, not compensated: measured 6.4e-6 in p, 2.2e-5 in q at tau = 0.7)
ROUND_TRIP = {"prescribed": 1e-15, "yoke": 5e-5}
CLASSES = {
    ("ideal", "prescribed"): "SleighSim",
    ("damper", "prescribed"): "DamperSim",
    ("damper", "yoke"): "DamperYokeSim",
    ("skate", "yoke"): "SkateSim",
    ("wheel", "yoke"): "WheelSim",
}


@pytest.mark.parametrize("knife,drive", REALIZATIONS)
def test_every_realization_is_one_simulation_type(knife, drive):
    sim = make_sim(FIG10G, knife=knife, drive=drive, p0=0.5, q0=0.1, tau0=0.7)
    assert isinstance(sim, Simulation) and type(sim).__name__ == CLASSES[knife, drive]
    assert (sim.knife, sim.drive) == (knife, drive)
    assert sim.contact_knife == (knife in ("skate", "wheel"))
    p, q = sim.momenta()
    assert abs(p - 0.5) <= ROUND_TRIP[drive] and abs(q - 0.1) <= ROUND_TRIP[drive]
    assert sim.tau == 0.7
    # read by name: the same numbers as MuJoCo's named accessors
    d = sim.data
    assert sim.position() == (d.joint("x").qpos[0], d.joint("y").qpos[0], d.joint("phi").qpos[0])
    assert sim.eta() == pytest.approx(FIG10G.eps * math.sin(0.7), abs=1e-15)
    assert abs(sim.lateral_slip()) <= 1e-12  # eq 8 puts R on the knife's axis
    F, N, use, n = sim.contact()
    assert math.isfinite(F) and (n >= 0)
    sim.step(sim.steps_per_period // 16)
    sim.health_check()
    # the yoke's servo lags the crank: measured 2.0e-3 after a sixteenth of a period
    assert abs(sim.drive_residual()) <= (1e-9 if drive == "prescribed" else 4e-3)
    assert abs(sim.crank_lag()) <= (0.0 if drive == "prescribed" else 1e-3)
    twin = sim.twin()
    assert type(twin) is type(sim) and twin.model is sim.model and twin.data is not sim.data


def test_factory_refuses_what_no_realization_has():
    with pytest.raises(ValueError, match="^drive yoke needs a physical knife"):
        make_sim(FIG10G, knife="ideal", drive="yoke")
    with pytest.raises(ValueError, match="^drive prescribed works with knife ideal or damper"):
        make_sim(FIG10G, knife="skate", drive="prescribed")
    with pytest.raises(ValueError, match="^knife_k needs a physical knife"):
        make_sim(FIG10G, knife="ideal", knife_k=10.0)
    with pytest.raises(ValueError, match="^knife must be one of"):
        make_sim(FIG10G, knife="bogus")
    with pytest.raises(ValueError, match="cannot be rendered"):
        make_sim(FIG10G, knife="damper", drive="prescribed", scene=True)
    with pytest.raises(TypeError, match="DamperSim"):  # the damper's model is not the ideal
        fullbody.SleighSim(fullbody.SleighModel(FIG10G, knife_k=1000.0))


def test_settings_reach_the_compiled_model():
    sim = make_sim(FIG10G, knife="skate", knife_k=3.0, solref=0.01, steps_per_period=800)
    assert sim.settings["friction"] == 3.0 and sim.settings["solref"] == 0.01
    assert sim.model.pair_friction[0, 1] == 3.0 and sim.model.pair_solref[0, 0] == 0.01
    assert sim.model.opt.timestep == pytest.approx(2 * math.pi / 800, rel=1e-15)
    damper = make_sim(FIG10G, knife="damper", drive="prescribed", k=300.0)
    assert damper.settings["k"] == 300.0
    assert damper.model.actuator_gainprm[damper.sm.ids["knife"], 0] == 300.0


def test_a_physical_knife_leaves_the_ideal_knifes_callback_installed():
    # building a physical knife once uninstalled the callback, and the ideal simulation
    # built before it then refused to step (ConstraintLost blaming set_mjcb_control)
    ideal = make_sim(FIG10G, p0=0.5)
    ideal.step(10)
    for knife in ("damper", "skate", "wheel"):
        make_sim(FIG10G, knife=knife).step(2)
    ideal.step(10)  # no ConstraintLost
    assert abs(ideal.lateral_slip()) <= 5e-9  # the knife holds: 1.4e-9 measured


def test_perturb_raises_p_by_d0_and_keeps_q():
    for knife, drive in (("ideal", "prescribed"), ("wheel", "yoke")):
        a = make_sim(FIG10G, knife=knife, drive=drive, p0=0.5, q0=0.1)
        a.step(a.steps_per_period // 3)
        b = a.twin()
        b.perturb(a, D0)
        (pa, qa), (pb, qb) = a.momenta(), b.momenta()
        # eq 8's velocity change for dp = D0 on A's state, which the stabilised knife keeps
        # only near eq 8 (measured: 6e-4 D0 off in p for the ideal knife a third of a
        # period in; the yoke adds the pin block's uncompensated motion, 2e-5 D0 in q)
        assert abs((pb - pa) - D0) <= 2e-3 * D0 and abs(qb - qa) <= 2e-3 * D0
        assert b.tau == a.tau and b.position() == a.position()


def test_align_and_renormalise_keep_the_momenta_and_scale_the_separation():
    a = make_sim(FIG10G, p0=0.5, q0=0.1)
    b = make_sim(FIG10G, p0=0.5 + 1e-3, q0=0.1, x0=0.3, y0=-0.2, phi0=1.1)
    pb, qb = b.momenta()
    b.align(a)  # the sleigh's symmetry: x, y, phi do not enter (p, q)
    assert b.position() == a.position()
    assert b.momenta() == pytest.approx((pb, qb), abs=1e-15)
    assert abs(b.lateral_slip()) <= 1e-15
    (pa, qa) = a.momenta()
    d = math.hypot(pb - pa, qb - qa)
    b.renormalise(a, 0.25)
    (pb2, qb2) = b.momenta()
    assert math.hypot(pb2 - pa, qb2 - qa) == pytest.approx(0.25 * d, rel=1e-9)


def test_pair_lyapunov_steppers_agree():
    # the ideal knife has no constraint rows in MuJoCo's solver, so a cold warmstart in the
    # rollout changes nothing: the two steppers give the same numbers
    out = {}
    for stepper in ("sequential", "rollout"):
        A = make_sim(FIG10G, p0=0.5, steps_per_period=400)
        out[stepper] = pair_lyapunov(
            [A], periods=6, transient=2, warm=1, batches=3, stepper=stepper, on_warning="flag"
        )
    s, r = out["sequential"], out["rollout"]
    assert np.array_equal(s["logs"], r["logs"]) and np.array_equal(s["batch_logs"], r["batch_logs"])
    assert s["exponent"][0] == pytest.approx(s["logs"][0] / 6, rel=1e-15)
    assert s["batch_logs"].sum() == pytest.approx(s["logs"][0], rel=1e-12)
    assert not s["warned"].any() and not s["escaped"].any()


def test_pair_lyapunov_flags_or_raises_a_warning():
    def unstable():  # k = 1e308 (beyond the factory's range) makes the drive's solve nan
        return knives.DamperSim(fullbody.SleighModel(FIG10G, steps_per_period=400, knife_k=1e308))

    r = pair_lyapunov([unstable()], periods=2, on_warning="flag")
    assert r["warned"][0] and math.isnan(r["exponent"][0])
    A = unstable()
    with pytest.raises(fullbody.MuJoCoWarning):
        pair_lyapunov([A], periods=2)
    with pytest.raises(ValueError, match="multiple of batches"):
        pair_lyapunov([A], periods=5, batches=2)
    with pytest.raises(ValueError, match="stepper must be one of"):
        pair_lyapunov([A], periods=2, stepper="threads")


def test_the_damper_step_refuses_an_explicit_integrator():
    sim = make_sim(FIG10G, knife="damper", drive="prescribed")
    sim.model.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    with pytest.raises(errors.ModelError, match="implicit"):
        sim.step(1)
    assert isinstance(sim, knives.DamperSim)


def test_the_registry_holds_each_realizations_facts():
    # every class of the registry carries what the tables used to say: its model file, its
    # defaults (the steps included), its knife_k and range, its sweeps and refusals
    from sleigh_mj.fullbody.ideal import MODEL_DIR

    assert list(knives.REALIZATIONS) == [
        ("ideal", "prescribed"),
        ("damper", "prescribed"),
        ("damper", "yoke"),
        ("skate", "yoke"),
        ("wheel", "yoke"),
    ]
    for (knife, drive), cls in knives.REALIZATIONS.items():
        assert (cls.knife, cls.drive) == (knife, drive)
        assert os.path.isfile(os.path.join(MODEL_DIR, cls.model_file)), cls
        assert cls.defaults["steps_per_period"] >= 16
        if cls.physical:
            assert cls.k_name in cls.defaults and set(cls.sweeps) <= set(cls.defaults)
            lo, hi = cls.k_limits
            assert cls.check_k(cls.defaults[cls.k_name]) is None
            assert cls.check_k(2 * hi) is not None and cls.check_k(float("nan")) is not None
        else:
            assert cls.k_name is None and set(cls.steps_by_use) == {"run", "chart", "statistics"}
        for other in knives.DRIVES:
            if (knife, other) not in knives.REALIZATIONS:  # refused, with the class's reason
                with pytest.raises(ValueError, match="drive"):
                    knives.check_knife(knife, other)
    # one class a knife is its default, and make_sim is a lookup of the registry
    assert [c.knife for c in knives.REALIZATIONS.values() if c.default_drive] == list(knives.KNIVES)
    assert knives.DEFAULTS == {k: dict(knives.knife_class(k).defaults) for k in knives.KNIVES[1:]}
    sim = knives.make_sim(preset("fig2"), knife="damper", drive="prescribed")
    assert type(sim) is knives.REALIZATIONS[("damper", "prescribed")]
