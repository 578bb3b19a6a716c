"""Model files: the compiled MjModel matches SleighParams (one source of truth), every model
file loads alone, and the parts the models share live in one file each (models/parts/)."""

import math
import os
import re
import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pytest

from sleigh_mj import SleighParams, knives, preset
from sleigh_mj.fullbody.ideal import MODEL_DIR, PARTICLE_INERTIA, SleighModel

CASES = [
    SleighParams(),
    preset("fig10g"),
    preset("fig11c"),
    SleighParams(mu=0.4, I0=0.3, a=-0.2, s=0.7, eps=0.5, nu1=0.2, nu3=0.05),
]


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


PARTS_DIR = os.path.join(MODEL_DIR, "parts")
FIG2 = SleighParams()
# every model file, and how sleigh_mj builds the same model: (builder, nv, nu)
MODELS = {
    "sleigh.xml": (lambda: SleighModel(FIG2), 4, 2),
    "scene.xml": (lambda: SleighModel(FIG2, scene=True), 4, 2),
    "sleigh_damper.xml": (lambda: SleighModel(FIG2, knife_k=1000.0, steps_per_period=1600), 4, 2),
    "sleigh_native.xml": (lambda: knives.NativeModel(FIG2, "damper"), 6, 3),
    "scene_native.xml": (lambda: knives.NativeModel(FIG2, "damper", scene=True), 6, 3),
    "sleigh_skate.xml": (lambda: knives.NativeModel(FIG2, "skate"), 7, 2),
    "scene_skate.xml": (lambda: knives.NativeModel(FIG2, "skate", scene=True), 7, 2),
    "sleigh_wheel.xml": (lambda: knives.NativeModel(FIG2, "wheel"), 8, 2),
    "scene_wheel.xml": (lambda: knives.NativeModel(FIG2, "wheel", scene=True), 8, 2),
}


def _xml_files(folder):
    return sorted(f for f in os.listdir(folder) if f.endswith(".xml"))


def test_every_model_file_is_listed():
    assert _xml_files(MODEL_DIR) == sorted(MODELS)


@pytest.mark.parametrize("name", sorted(MODELS))
def test_model_file_loads_alone_and_matches_params(name):
    """Each file compiles alone (Fig 2 values) to what sleigh_mj builds from SleighParams()."""
    path = os.path.join(MODEL_DIR, name)
    m = mujoco.MjModel.from_xml_path(path)
    build, nv, nu = MODELS[name]
    assert (m.nv, m.nu) == (nv, nu)
    via_spec = mujoco.MjSpec.from_file(path).compile()
    for f in (
        "body_mass",
        "body_inertia",
        "body_ipos",
        "body_pos",
        "jnt_type",
        "dof_damping",
        "geom_size",
        "actuator_gainprm",
        "actuator_biasprm",
    ):
        assert np.array_equal(getattr(m, f), getattr(via_spec, f)), f
    assert m.opt.timestep == via_spec.opt.timestep
    # the file's own numbers: total mass 1, centre of mass at (D, 0), inertia J about R
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    pb, R = m.body("platform").id, d.site_xpos[m.site("knife").id]
    yoke = "follower" in [m.body(b).name for b in range(m.nbody)]
    mf = m.body("follower").mass[0] if yoke else 0.0
    assert m.body_subtreemass[pb] == pytest.approx(1.0, abs=1e-11)
    # the yoke's pin block sits at xi = s + eps: the one uncompensated part (models/README.md)
    assert d.subtree_com[pb, :2] - R[:2] == pytest.approx([FIG2.D + mf * FIG2.eps, 0.0], abs=1e-11)
    J = sum(
        m.body_inertia[b, 2] + m.body_mass[b] * np.sum((d.xipos[b, :2] - R[:2]) ** 2)
        for b in range(1, m.nbody)
    )
    Jf = mf * ((FIG2.s + FIG2.eps) ** 2 - FIG2.s**2) + (
        m.body_inertia[m.body("follower").id, 2] if yoke else 0.0
    )
    assert J == pytest.approx(FIG2.J + Jf, rel=1e-11)
    damping = {j: m.dof_damping[m.joint(j).dofadr[0]] for j in ("x", "y", "phi")}
    assert damping == {"x": FIG2.nu1, "y": FIG2.nu1, "phi": FIG2.nu3}
    # ... and sleigh_mj's model from SleighParams() has the same inertial values and keyframe
    b = build().model
    for f in ("body_mass", "body_inertia", "body_ipos", "body_pos", "key_qvel"):
        assert getattr(m, f) == pytest.approx(getattr(b, f), abs=1e-11), f
    assert m.opt.timestep == pytest.approx(b.opt.timestep, rel=1e-15)
    assert m.opt.integrator == b.opt.integrator


@pytest.mark.parametrize("name", [f for f in MODELS if f.startswith("scene")])
def test_scene_file_is_its_model_with_the_view(name):
    """A scene file compiles to its model's physics plus lights, cameras and a floor."""
    base = "sleigh.xml" if name == "scene.xml" else name.replace("scene_", "sleigh_")
    a = mujoco.MjModel.from_xml_path(os.path.join(MODEL_DIR, base))
    b = mujoco.MjModel.from_xml_path(os.path.join(MODEL_DIR, name))
    for f in (
        "body_mass",
        "body_inertia",
        "body_ipos",
        "body_pos",
        "jnt_type",
        "jnt_axis",
        "dof_damping",
        "actuator_gainprm",
        "actuator_biasprm",
        "eq_data",
        "pair_friction",
        "key_qvel",
    ):
        assert np.array_equal(getattr(a, f), getattr(b, f)), f
    for f in (
        "timestep",
        "integrator",
        "gravity",
        "cone",
        "tolerance",
        "iterations",
        "disableflags",
    ):
        assert np.array_equal(getattr(a.opt, f), getattr(b.opt, f)), f
    assert [b.camera(i).name for i in range(b.ncam)] == ["top", "fixed"]
    assert b.nlight == 1 and b.geom("floor").type == mujoco.mjtGeom.mjGEOM_PLANE
    assert (b.vis.global_.offwidth, b.vis.global_.offheight) == (1920, 1080)


def _includes(path):
    """Files ``path`` includes, directly or through its includes (relative to the includer)."""
    out = []
    for inc in ET.parse(path).getroot().iter("include"):
        f = os.path.normpath(os.path.join(os.path.dirname(path), inc.get("file")))
        out += [f] + _includes(f)
    return out


def _canonical(el):
    """An element with its subtree, comments and includes left out (what a copy would match)."""
    kids = tuple(_canonical(c) for c in el if isinstance(c.tag, str) and c.tag != "include")
    return el.tag, tuple(sorted(el.attrib.items())), kids


def test_shared_parts_live_in_one_file():
    models = [os.path.join(MODEL_DIR, f) for f in _xml_files(MODEL_DIR)]
    parts = [os.path.join(PARTS_DIR, f) for f in _xml_files(PARTS_DIR)]
    defaults = os.path.join(PARTS_DIR, "defaults.xml")
    users = {p: [f for f in models + parts if p in _includes(f)] for p in parts}
    for f in models:  # every model has the one set of default classes, and none of its own
        assert defaults in _includes(f), f
        assert _includes(f).count(defaults) == 1, f
    for f in models + parts:
        if f != defaults:
            text = open(f).read()
            assert "<default" not in text and "<compiler" not in text, f
    for p, fs in users.items():  # a part is shared: at least two files include it
        assert len(fs) >= 2, (p, fs)
    # no named element (body, joint, geom, site, actuator, equality, asset, camera, ...) and no
    # option, size or visual block is copied: each appears, as it is, in one file only
    seen = {}
    for f in models + parts:
        for el in ET.parse(f).getroot().iter():
            if el.get("name") is not None or el.tag in ("option", "size", "visual", "statistic"):
                seen.setdefault(_canonical(el), set()).add(os.path.relpath(f, MODEL_DIR))
    copies = {k[:2]: v for k, v in seen.items() if len(v) > 1}
    assert not copies, copies


def test_model_rejects_bad_input():
    with pytest.raises(ValueError, match=r"^steps_per_period must be an integer >= 8"):
        SleighModel(SleighParams(), steps_per_period=3)
    with pytest.raises(ValueError, match=r"^I0 must satisfy"):
        SleighModel(SleighParams(I0=1e-7))


def test_sim_of_params_says_to_build_the_model():
    from sleigh_mj.fullbody import SleighSim

    with pytest.raises(TypeError, match=r"SleighSim\(SleighModel\(params\)\)"):
        SleighSim(SleighParams())


# --- hostile input (moved from test_hostile_input.py) ---


def test_mujoco_mass_range_is_one_line_and_computed_at_its_ends(capfd):
    """Row 6: a mass ratio beyond MuJoCo's own range is refused in one line (not MuJoCo's
    mjMINVAL text); at the ends of that range the model compiles and steps."""
    from conftest import cli, refused

    from sleigh_mj.fullbody import SleighSim
    from sleigh_mj.params import MUJOCO_LIMITS

    lo, hi = MUJOCO_LIMITS["mu"][:2]
    for v in ("1e-300", repr(float(np.nextafter(lo, 0))), repr(float(np.nextafter(hi, 1)))):
        line = refused(
            cli(["validate", "--mu", v, "--json"], capfd),
            match=r"--mu must satisfy "
            r"1e-06 <= mu <= 0\.999999 for the MuJoCo model",
        )
        assert "mjMINVAL" not in line
    refused(
        cli(
            [
                "simulate",
                "--engine",
                "mujoco",
                "--mu",
                "1e-300",
                "--periods",
                "1",
                "--out",
                "/nonexistent-dir-x/s.npz",
            ],
            capfd,
        ),
        match="--out|--mu",
    )
    for v in (lo, hi):  # at the ends: compiles and steps
        sim = SleighSim(SleighModel(SleighParams(mu=v), steps_per_period=80))
        sim.step(80)
        assert np.isfinite(sim.momenta()).all()
