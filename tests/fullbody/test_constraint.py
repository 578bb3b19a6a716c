"""The knife edge and the drive: multiplier = eq 10a, MuJoCo momenta = eq 4, safety."""

import math
import threading

import mujoco
import numpy as np
import pytest

from sleigh_mj import SleighParams, preset, reduced
from sleigh_mj.fullbody import MuJoCoWarning, SleighModel, SleighSim


def _run(prm, p0, q0, n_samples, per):
    sim = SleighSim(SleighModel(prm, steps_per_period=per * 16), p0=p0, q0=q0)
    rows = []
    for _ in range(n_samples):
        sim.step(per)
        u1, u2, w = sim.platform_velocity()
        rows.append(
            (
                sim.tau,
                *sim.momenta(),
                sim.knife_force(),
                u1,
                u2,
                w,
                sim.eta(),
                sim.data.qvel[sim.sm.dof_adr["eta"]],
            )
        )
    return np.array(rows)


@pytest.mark.validation
def test_multiplier_is_the_reaction_force_eq10a():
    # parametric regime (Fig 6b) and a regular one: F from MuJoCo's multiplier against
    # eq 10a evaluated on MuJoCo's own state
    for prm, p0, q0 in ((preset("fig6b"), 0.3, 0.1), (SleighParams(), 0.5, 0.02)):
        r = _run(prm, p0, q0, 64, 50)
        tau, p, q, F = r[:, 0], r[:, 1], r[:, 2], r[:, 3]
        F10a = reduced.reaction_force(tau, p, q, prm)
        assert np.abs(F - F10a).max() <= 1e-6 * np.abs(F10a).max()


def test_momenta_eq4_from_joint_velocities():
    # MuJoCo's momenta (subtree momentum along the knife, angular momentum about R)
    # against eq 4 written with the joint velocities: checks eq 4 itself
    prm = preset("fig13b")
    r = _run(prm, 1.0, -0.3, 32, 50)
    p, q, u1, u2, w, eta, etad = r[:, 1], r[:, 2], r[:, 4], r[:, 5], r[:, 6], r[:, 7], r[:, 8]
    mu, s, a, I0 = prm.mu, prm.s, prm.a, prm.I0
    P = u1 + mu * (0.0 - eta * w)
    M = ((1 - mu) * a**2 + I0 + mu * (s**2 + eta**2)) * w - mu * u1 * eta + mu * (s * etad)
    # eq 4 is dT/domega at u2 = 0; MuJoCo's u2 is ~1e-10, not 0, and adds D*u2 to dT/domega
    M = M + prm.D * u2
    assert np.abs(P - p).max() < 1e-12 * max(1, np.abs(p).max())
    assert np.abs(M - q).max() < 1e-12 * max(1, np.abs(q).max())
    assert np.abs(u2).max() < 1e-9  # the knife holds


def test_models_and_data_in_threads_are_independent():
    cases = [(preset("fig10g"), 1.0, 0.2), (SleighParams(), 0.1, 0.0), (preset("fig13b"), 1, 0)]

    def trace(prm, p0, q0):
        sim = SleighSim(SleighModel(prm, steps_per_period=800), p0=p0, q0=q0)
        out = []
        for _ in range(40):
            sim.step(40)
            out.append(sim.momenta())
        return np.array(out)

    serial = [trace(*c) for c in cases]
    results = [None] * (2 * len(cases))

    def work(i):
        results[i] = trace(*cases[i % len(cases)])

    threads = [threading.Thread(target=work, args=(i,)) for i in range(len(results))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for i, r in enumerate(results):
        assert np.array_equal(r, serial[i % len(cases)])


def test_other_models_are_untouched_by_the_callback():
    SleighModel(SleighParams())  # installs the callback
    xml = """<mujoco><worldbody><body><joint type='hinge' axis='0 1 0'/>
      <geom type='capsule' fromto='0 0 0 0 0 -1' size='.05'/></body></worldbody>
      <actuator><motor joint='0' name='m'/></actuator></mujoco>""".replace("joint='0'", "joint='j'")
    xml = xml.replace("<joint type", "<joint name='j' type")
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    d.qpos[0] = 0.3
    d.ctrl[0] = 0.123
    mujoco.mj_step(m, d, nstep=100)
    assert d.ctrl[0] == 0.123  # not overwritten
    cb = mujoco.get_mjcb_control()
    mujoco.set_mjcb_control(None)
    try:
        d2 = mujoco.MjData(m)
        d2.qpos[0] = 0.3
        d2.ctrl[0] = 0.123
        mujoco.mj_step(m, d2, nstep=100)
    finally:
        mujoco.set_mjcb_control(cb)
    assert np.array_equal(d.qpos, d2.qpos)


def test_unconstrained_model_slides_freely():
    # the same model without the constraint: the mass is not driven and R may slide sideways
    sm = SleighModel(preset("fig13b"), constrained=False)
    sim = SleighSim(sm, p0=1.0, q0=0.5)
    sim.step(200)
    assert sim.knife_force() == 0.0 and sim.drive_force() == 0.0
    assert abs(sim.platform_velocity()[1]) > 1e-3


def test_instability_raises_instead_of_carrying_nans():
    sim = SleighSim(SleighModel(SleighParams()), p0=0.1, q0=0.0)
    sim.data.qvel[0] = np.nan
    with pytest.raises(MuJoCoWarning, match="MuJoCo warning|non-finite"):
        sim.step(10)


def test_native_multithreaded_rollout_keeps_the_constraint():
    # mujoco.rollout steps in its own threads; the compiled callback runs there too
    from mujoco import rollout

    sm = SleighModel(preset("fig13b"), steps_per_period=800)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    starts = []
    for i in range(4):
        sim = SleighSim(sm, p0=0.5 + 0.1 * i, q0=0.0)
        s = np.empty(mujoco.mj_stateSize(sm.model, spec))
        mujoco.mj_getState(sm.model, sim.data, s, spec)
        starts.append(s)
    datas = [mujoco.MjData(sm.model) for _ in range(2)]
    state, _ = rollout.rollout(sm.model, datas, np.array(starts), nstep=800)
    for i in range(4):
        ref = SleighSim(sm, p0=0.5 + 0.1 * i, q0=0.0)
        ref.step(800)
        s = np.empty(mujoco.mj_stateSize(sm.model, spec))
        mujoco.mj_getState(sm.model, ref.data, s, spec)
        assert np.array_equal(state[i, -1], s)


@pytest.mark.validation
def test_the_callback_is_compiled_where_a_model_needs_it_not_on_import():
    # compiling the cfunc takes about 1.5 s: importing the full body (and the physical knives,
    # which run with the yoke and need no callback) does not compile it; building a model with
    # the constraint does, once
    import subprocess
    import sys

    code = (
        "import sleigh_mj.fullbody.ideal as f, sleigh_mj.fullbody.knives as k\n"
        "from sleigh_mj import SleighParams\n"
        "k.NativeSim(k.NativeModel(SleighParams(), 'damper')).step(10)\n"
        "print(len(f._compiled))\n"
        "f.SleighModel(SleighParams()); f.SleighModel(SleighParams())\n"
        "print(len(f._compiled), f._is_ours(__import__('mujoco').get_mjcb_control()))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["0", "1", "True"]


# --- hostile input (moved from test_hostile_input.py) ---


def test_step_checks_the_constraint_is_live():
    """Row 13: a step with the knife-edge callback removed raises ``ConstraintLost`` before
    stepping unconstrained; reinstalled, the knife edge holds again."""
    from sleigh_mj import fullbody

    sim = fullbody.SleighSim(fullbody.SleighModel(preset("fig10g"), steps_per_period=400), p0=0.5)
    sim.step(10)
    mujoco.set_mjcb_control(None)
    try:
        with pytest.raises(fullbody.ConstraintLost, match=r"install_constraint\(\)"):
            sim.step(400)
        assert sim.data.time < 11 * 2 * math.pi / 400  # it did not step unconstrained
    finally:
        fullbody.install_constraint()
    sim.step(400)
    assert abs(sim.platform_velocity()[1]) < 1e-9  # the knife edge holds again
