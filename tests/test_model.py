"""Model files: the compiled MjModel matches SleighParams (one source of truth)."""

import math
import re

import mujoco
import numpy as np
import pytest

from sleigh_mj import SleighParams, preset
from sleigh_mj.fullbody import MODEL_DIR, PARTICLE_INERTIA, SleighModel

CASES = [SleighParams(), preset("fig10g"), preset("fig11c"),
         SleighParams(mu=0.4, I0=0.3, a=-0.2, s=0.7, eps=0.5, nu1=0.2, nu3=0.05)]


@pytest.mark.parametrize("prm", CASES)
def test_compiled_model_matches_params(prm):
    sm = SleighModel(prm, steps_per_period=400)
    m = sm.model
    pb, mb = sm.ids["platform"], sm.ids["mass"]
    assert m.body_subtreemass[pb] == pytest.approx(1.0, abs=1e-15)
    assert m.body_mass[pb] == pytest.approx(1 - prm.mu, abs=1e-15)
    assert m.body_mass[mb] == pytest.approx(prm.mu, abs=1e-15)
    assert np.allclose(m.body_ipos[pb], [prm.a, 0, 0], atol=1e-15)
    assert np.allclose(m.body_pos[mb], [prm.s, 0, 0], atol=1e-15)
    assert sm.inertia_about_R() == pytest.approx(prm.J, rel=1e-12)
    # platform's own inertia about C is I0 once the particle body's share is added back
    assert m.body_inertia[pb, 2] + m.body_inertia[mb, 2] == pytest.approx(prm.I0, rel=1e-12)
    assert m.body_inertia[mb, 2] == PARTICLE_INERTIA
    assert m.dof_damping[sm.dof_adr["x"]] == prm.nu1
    assert m.dof_damping[sm.dof_adr["y"]] == prm.nu1
    assert m.dof_damping[sm.dof_adr["phi"]] == prm.nu3
    assert m.dof_damping[sm.dof_adr["eta"]] == 0.0
    assert m.opt.timestep == pytest.approx(2 * math.pi / 400, rel=1e-15)
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4


def test_joint_layout_and_names():
    m = SleighModel(SleighParams()).model
    types = {m.joint(j).name: m.jnt_type[m.joint(j).id] for j in ("x", "y", "phi", "eta")}
    assert types["x"] == types["y"] == types["eta"] == mujoco.mjtJoint.mjJNT_SLIDE
    assert types["phi"] == mujoco.mjtJoint.mjJNT_HINGE
    for j in ("x", "y", "phi"):  # all anchored at R, the platform frame's origin
        assert np.allclose(m.jnt_pos[m.joint(j).id], 0)
        assert m.jnt_bodyid[m.joint(j).id] == m.body("platform").id
    assert np.allclose(m.jnt_axis[m.joint("eta").id], [0, 1, 0])
    assert np.allclose(m.site_pos[m.site("knife").id], 0)
    assert m.actuator("knife").trntype == mujoco.mjtTrn.mjTRN_SITE
    assert np.allclose(m.actuator("knife").gear, [0, 1, 0, 0, 0, 0])
    assert not m.actuator_ctrllimited.any() and not m.actuator_forcelimited.any()
    for name in ("platform", "mass"):
        assert re.fullmatch(r"[a-z_]+", name)


def test_scene_includes_the_same_sleigh():
    prm = preset("fig13b")
    a = SleighModel(prm).model
    b = SleighModel(prm, scene=True).model
    assert b.ncam >= 2 and b.geom("floor") is not None
    for field in ("body_mass", "body_inertia", "body_ipos", "body_pos", "dof_damping"):
        assert np.array_equal(getattr(a, field), getattr(b, field)[: len(getattr(a, field))])


def test_xml_files_compile_standalone():
    for f in ("sleigh.xml", "scene.xml"):
        m = mujoco.MjModel.from_xml_path(f"{MODEL_DIR}/{f}")
        assert m.nv == 4 and m.nu == 2


def test_model_rejects_bad_input():
    with pytest.raises(ValueError, match="--steps-per-period"):
        SleighModel(SleighParams(), steps_per_period=3)
    with pytest.raises(ValueError, match=r"^I0 must satisfy"):
        SleighModel(SleighParams(I0=1e-7))


def test_sim_of_params_says_to_build_the_model():
    from sleigh_mj.fullbody import SleighSim

    with pytest.raises(TypeError, match=r"SleighSim\(SleighModel\(params\)\)"):
        SleighSim(SleighParams())
