"""A user's own MJCF sleigh read as the paper's (sleigh_mj.fullbody.user.from_mjcf): the
parameters from the compiled model against the numbers the model was written with, and
every refusal naming its element and number."""

import math

import numpy as np
import pytest

from sleigh_mj import SleighParams
from sleigh_mj.fullbody import user
from sleigh_mj.fullbody.ideal import MODEL_DIR

#: The user's model: SI units, total mass 2.5 kg, omega = pi, the Fig 2 geometry with its
#: lengths halved (a = 0.5 m, s = 1.5 m, eps = 0.15 m, I0 = 1/4 of Fig 2's), its own names,
#: turned 90 degrees in the world and off the origin, a sphere (radius 0.1 m, 0.5 kg) as
#: the moving mass with its own inertia 2/5 m r^2 = 0.002 kg m^2.
M, MASS, OMEGA, R_BALL = 2.5, 0.5, math.pi, 0.1
J_BALL = 0.4 * MASS * R_BALL**2
I0, NU1, NU3 = 0.25, 0.001, 0.002  # I0 in M m^2 / M; nu1, nu3 in M*omega
WANT = SleighParams(mu=MASS / M, I0=I0, a=0.5, s=1.5, eps=0.15, nu1=NU1, nu3=NU3)

SI = """<mujoco model="my_sleigh">
  <compiler angle="degree"/>
  <option gravity="0 0 -9.81"{option}/>
  <worldbody>
    <body name="base" pos="{x0} {y0} 0.05" euler="0 0 {turn}">
      <joint name="sled_x" type="slide" axis="{ax}" damping="{c1}"/>
      <joint name="sled_y" type="slide" axis="{ay}" damping="{c1}"/>
      <joint name="yaw" type="hinge" axis="0 0 1" pos="{hinge}" damping="{c3}"/>
      <site name="blade_tip" pos="0 0 0"/>
      <inertial pos="0.5 {lat} 0" mass="{mp}" diaginertia="0.4 0.4 {Jp}"/>
      <body name="bob" pos="1.5 {bob_lat} 0.1">
        <joint name="shuttle" type="slide" axis="{shuttle}"/>
        <geom type="sphere" size="{r}" mass="{m}"/>
        {bob_extra}
      </body>
      {extra}
    </body>
  </worldbody>
  {top}
</mujoco>
"""


def _write(tmp_path, name="my.xml", **kw):
    v = dict(
        x0=2.0,
        y0=-1.0,
        turn=90,
        ax="1 0 0",
        ay="0 1 0",
        c1=NU1 * M * OMEGA,
        c3=NU3 * M * OMEGA,
        hinge="0 0 0",
        lat=0,
        mp=M - MASS,
        Jp=I0 * M - J_BALL,
        bob_lat=0,
        shuttle="0 1 0",
        r=R_BALL,
        m=MASS,
        extra="",
        bob_extra="",
        option="",
        top="",
    )
    v.update(kw)
    p = tmp_path / name
    p.write_text(SI.format(**v))
    return p


def _read(path, **kw):
    args = dict(knife_site="blade_tip", mass_joint="shuttle", eps=0.15, omega=OMEGA)
    args.update(kw)
    return user.from_mjcf(path, **args)


def test_an_si_model_in_its_own_names_gives_the_parameters_it_was_written_with(tmp_path):
    u = _read(_write(tmp_path))
    for k, want in WANT.as_dict().items():
        assert getattr(u.params, k) == pytest.approx(want, abs=1e-9), k
    assert u.units == pytest.approx({"mass": M, "time": 1 / OMEGA, "length": 1.0})
    assert u.parts["platform"] == "base" and u.parts["slides"] == ["sled_x", "sled_y"]
    assert u.parts["hinge"] == "yaw" and u.parts["mass_body"] == "bob"
    # R where the site is, the knife's axis the platform's x turned 90 degrees: world y
    np.testing.assert_allclose(u.knife_point, [2.0, -1.0, 0.05], atol=1e-12)
    np.testing.assert_allclose(u.knife_axis, [0.0, 1.0, 0.0], atol=1e-12)
    rows = {r["quantity"]: r for r in u.read_from}
    assert set(rows) == {"M", "mu", "I0", "a", "s", "eps", "nu1", "nu3"}
    assert "'bob'" in rows["mu"]["element"] and "'yaw'" in rows["nu3"]["element"]
    assert u.to_dict()["params"] == u.params.as_dict()


def test_a_moved_and_turned_copy_reads_the_same(tmp_path):
    a = _read(_write(tmp_path, "a.xml"))
    b = _read(_write(tmp_path, "b.xml", x0=-7.5, y0=3.25, turn=-37))
    for k in WANT.as_dict():
        assert getattr(b.params, k) == pytest.approx(getattr(a.params, k), abs=1e-12), k


def test_the_projects_own_model_reads_as_its_parameters():
    # models/sleigh.xml is written at the Fig 2 point: SleighParams() (eps as given)
    u = user.from_mjcf(
        f"{MODEL_DIR}/sleigh.xml", knife_site="knife", mass_joint="eta", eps=0.3, omega=1.0
    )
    for k, want in SleighParams().as_dict().items():
        assert getattr(u.params, k) == pytest.approx(want, abs=1e-12), k
    assert u.parts["mechanism"] == [] and u.parts["vertical_slide"] is None


@pytest.mark.parametrize(
    "name,mechanism",
    [
        ("sleigh_wheel.xml", ["wheel", "crank", "follower"]),
        ("sleigh_skate.xml", ["crank", "follower"]),
        ("sleigh_native.xml", ["crank", "follower"]),
    ],
)
def test_the_physical_knives_models_read_with_their_parts_listed(name, mechanism):
    # the wheel, the yoke's crank and pin block counted as the project's own realizations
    # count them (knives.NativeModel): the wheel and the crank with the platform, the pin
    # block with the moving mass on its slide line.  I0 reads 1e-9 above Fig 2's: the pin
    # block's own inertia, which NativeModel leaves out; a reads the file's 12 decimals.
    u = user.from_mjcf(
        f"{MODEL_DIR}/{name}", knife_site="knife", mass_joint="eta", eps=0.3, omega=1.0
    )
    for k, want in SleighParams().as_dict().items():
        assert getattr(u.params, k) == pytest.approx(want, abs=1.1e-9), k
    assert u.params.I0 - 1.0 == pytest.approx(1e-9, rel=1e-3)
    assert [p["part"] for p in u.parts["mechanism"]] == mechanism
    masses = {p["part"]: p["mass"] for p in u.parts["mechanism"]}
    assert masses["crank"] == 1e-6 and masses["follower"] == 1e-5
    if "wheel" in masses:
        assert masses["wheel"] == 1e-4
    assert u.parts["vertical_slide"] == (None if name == "sleigh_native.xml" else "z")


@pytest.mark.parametrize(
    "extra,says",
    [
        (  # a crank whose centre of mass is off its hinge: its motion moves the mass
            '<body name="crank" pos="1 0 0"><joint name="turn" type="hinge"/>'
            '<geom type="box" size="0.1 0.1 0.1" pos="0.2 0 0" mass="0.01"/></body>',
            "body 'crank' moves on its own joints",
        ),
        (  # a wheel whose inertia about the normal changes as it turns
            '<body name="wheel" pos="0 0 0"><joint name="spin" type="hinge" axis="0 1 0"/>'
            '<inertial pos="0 0 0" mass="0.01" diaginertia="1e-4 2e-4 3e-4"/></body>',
            "body 'wheel' moves on its own joints",
        ),
    ],
)
def test_a_mechanism_that_moves_the_mass_distribution_is_refused(tmp_path, extra, says):
    with pytest.raises(ValueError, match=says):
        _read(_write(tmp_path, extra=extra))


def test_a_symmetric_wheel_and_a_balanced_crank_are_counted_with_the_platform(tmp_path):
    extra = (
        '<body name="wheel" pos="0 0 0"><joint name="spin" type="hinge" axis="0 1 0"/>'
        '<geom type="sphere" size="0.05" mass="0.02"/></body>'
        '<body name="crank" pos="1.5 0 0.2"><joint name="turn" type="hinge"/>'
        '<inertial pos="0 0 0" mass="0.01" diaginertia="1e-3 1e-3 2e-3"/></body>'
    )
    base = _read(_write(tmp_path, "a.xml"))
    u = _read(_write(tmp_path, "b.xml", extra=extra))
    M2 = M + 0.03
    # the wheel at R and the crank at 1.5 m along the knife: the platform's centre moves,
    # and its inertia gains the parts' own and their parallel-axis terms
    mp = M - MASS
    a = (mp * 0.5 + 0.01 * 1.5) / (mp + 0.03)
    Jw = 0.4 * 0.02 * 0.05**2
    Jp = (I0 * M - J_BALL) + mp * (0.5 - a) ** 2 + Jw + 0.02 * a**2 + 2e-3 + 0.01 * (1.5 - a) ** 2
    assert u.params.mu == pytest.approx(MASS / M2, abs=1e-12)
    assert u.params.a == pytest.approx(a, abs=1e-12)
    assert u.params.I0 == pytest.approx((Jp + J_BALL) / M2, abs=1e-12)
    assert u.params.s == pytest.approx(base.params.s, abs=1e-12)
    assert [p["part"] for p in u.parts["mechanism"]] == ["wheel", "crank"]


@pytest.mark.parametrize(
    "kw,read,says",
    [
        (
            {"shuttle": f"{math.sin(math.radians(30))} {math.cos(math.radians(30))} 0"},
            {},
            r"^mass_joint 'shuttle' is 30 degrees off perpendicular to the knife's axis$",
        ),
        ({"lat": 0.1}, {}, r"^platform 'base': its centre of mass is 0.1 off the knife's axis$"),
        (
            {"bob_lat": 0.2},
            {},
            r"^mass_joint 'shuttle': the moving mass at the slide's zero is 0.2",
        ),
        ({}, {"mass_joint": "yaw"}, r"^mass_joint 'yaw' is not a slide$"),
        ({}, {"mass_joint": "nope"}, r"^mass_joint 'nope': the model has no joint of that name$"),
        ({}, {"knife_site": "nope"}, r"^knife_site 'nope': the model has no site of that name$"),
        (
            {"hinge": "0.2 0 0"},
            {},
            r"^platform 'base': the slides' damping acts at the hinge 'yaw', 0.2 from the knife",
        ),
        (
            {"ay": "0.1 1 0"},
            {},
            r"^platform 'base': the slides 'sled_x' and 'sled_y' are 5.71059 degrees off perp",
        ),
        (
            {
                "extra": '<body name="flap" pos="1 0 0"><joint name="flip" type="hinge"/>'
                '<geom type="box" size="0.1 0.1 0.1" pos="0.3 0 0" mass="0.3"/></body>'
            },
            {},
            r"body 'flap' moves on its own joints \('flip', mass 0.3\): the reduced model has no",
        ),
        (
            {"bob_extra": '<site name="tip3"/>'},
            {"knife_site": "tip3"},
            r"^knife_site 'tip3' is on body 'bob', not on the platform 'base'",
        ),
        (
            {
                "extra": '<body name="hanger" pos="1 0 0"><joint name="swing" type="slide"/>'
                '<geom type="box" size="0.1 0.1 0.1" mass="0.1"/></body>'
            },
            {},
            r"body 'hanger' moves on its own joints \('swing', mass 0.1\): the reduced model",
        ),
        (  # a site on a body rigid with the platform, away from the hinge
            {"extra": '<body name="pod" pos="1 0 0"><site name="tip2"/></body>'},
            {"knife_site": "tip2"},
            r"^platform 'base': the slides' damping acts at the hinge 'yaw', 1 from the knife "
            r"site 'tip2': put the hinge at R$",
        ),
        (
            {"shuttle": '0 1 0" range="-0.1 0.1" limited="true'},
            {},
            r"^eps 0.15: the slide 'shuttle' is limited to \[-0.1, 0.1\], which does not hold",
        ),
        (
            {"hinge": '0 0 0" range="-90 90" limited="true'},
            {},
            r"joint 'yaw' is limited to \[-1.5708, 1.5708\]: the sleigh's planar motion has",
        ),
        ({}, {"eps": -1}, r"^eps must be a finite number > 0, got -1$"),
        ({}, {"omega": math.inf}, r"^omega must be a finite number > 0, got inf$"),
    ],
)
def test_what_is_not_the_papers_sleigh_is_refused_naming_the_element(tmp_path, kw, read, says):
    with pytest.raises(ValueError, match=says) as e:
        _read(_write(tmp_path, **kw), **read)
    assert "\n" not in str(e.value)


#: The SI sleigh on a free joint: its damping on every one of its six directions.
FREE = '<joint name="root" type="free" damping="{c}"/>'


def _free(tmp_path, name="free.xml", c=NU1 * M * OMEGA, **kw):
    text = _write(tmp_path, name, **kw).read_text()
    head, rest = text.split('<joint name="sled_x"', 1)
    tail = rest.split("/>", 3)[3]  # the two slides and the hinge
    (tmp_path / name).write_text(head + FREE.format(c=c) + tail)
    return tmp_path / name


def test_a_platform_on_a_free_joint_is_held_planar(tmp_path):
    # its x, y damping read as nu1 at R (the body's origin), its yaw's as nu3 (a free
    # joint has one damping for its six directions, so nu1 = nu3 here); its tilts held at
    # zero: with the exact knife it agrees with eq 12 as the planar joints do (measured
    # 7.1e-10, F's, over 20 periods from p = 0.5, q = 0.1)
    u = _read(_free(tmp_path))
    assert u.parts["free"] == "root" and u.parts["hinge"] == "root"
    assert u.params.as_dict() == pytest.approx(WANT.replace(nu3=NU1).as_dict(), abs=1e-9)
    assert "free joint 'root' (x, y; held planar)" in u.read_from[-2]["element"]
    errs = _agreement(u)
    assert max(errs.values()) <= 7e-9, errs
    # a tilted body, gravity off the normal, a free joint with others: refused
    with pytest.raises(ValueError, match=r"^platform 'base' on the free joint 'root' is tilted 5"):
        text = _free(tmp_path).read_text().replace('euler="0 0 90"', 'euler="5 0 90"')
        (tmp_path / "tilt.xml").write_text(text)
        _read(tmp_path / "tilt.xml")
    with pytest.raises(ValueError, match=r"gravity \[1.0, 0.0, -9.81\] is 5.82"):
        text = _free(tmp_path).read_text().replace('gravity="0 0 -9.81"', 'gravity="1 0 -9.81"')
        (tmp_path / "g.xml").write_text(text)
        _read(tmp_path / "g.xml")
    with pytest.raises(ValueError, match=r"damping acts at the origin of the free joint 'root'"):
        # the body's origin off R: its translations' damping does not act at the knife
        text = _free(tmp_path).read_text().replace('<site name="blade_tip" pos="0 0 0"/>', "")
        text = text.replace(
            '<inertial pos="0.5', '<site name="blade_tip" pos="0.1 0 0"/><inertial pos="0.5'
        )
        (tmp_path / "off.xml").write_text(text)
        _read(tmp_path / "off.xml")


def test_a_tilted_hinge_and_a_massive_carrier_are_refused(tmp_path):
    free = tmp_path / "free.xml"
    free.write_text(
        '<mujoco><worldbody><body name="cart"><freejoint name="loose"/><geom size=".1" mass="1"/>'
        '<body name="base"><joint name="extra" type="hinge" axis="0 0 1"/><site name="t"/>'
        '<geom type="box" size="1 .2 .1" mass="2"/><body name="bob" pos="1 0 0">'
        '<joint name="sh" type="slide" axis="0 1 0"/><geom type="sphere" size=".1" mass=".5"/>'
        "</body></body></body></worldbody></mujoco>"
    )
    with pytest.raises(ValueError, match=r"^platform 'base' moves on the free joint 'loose' with"):
        user.from_mjcf(free, knife_site="t", mass_joint="sh", eps=0.1, omega=1.0)
    with pytest.raises(ValueError, match=r"the hinge 'yaw' is 5.71059 degrees off the floor"):
        text = _write(tmp_path).read_text().replace('axis="0 0 1" pos', 'axis="0 0.1 1" pos')
        (tmp_path / "tilt.xml").write_text(text)
        _read(tmp_path / "tilt.xml")
    carrier = tmp_path / "carrier.xml"
    carrier.write_text(
        '<mujoco><worldbody><body name="cart"><joint name="x" type="slide" axis="1 0 0"/>'
        '<geom type="box" size=".1 .1 .1" mass="1"/><body name="base">'
        '<joint name="y" type="slide" axis="0 1 0"/><joint name="h" type="hinge" axis="0 0 1"/>'
        '<site name="t"/><geom type="box" size="1 .2 .1" pos="0.5 0 0" mass="2"/>'
        '<body name="bob" pos="1 0 0"><joint name="sh" type="slide" axis="0 1 0"/>'
        '<geom type="sphere" size=".1" mass=".5"/></body></body></body></worldbody></mujoco>'
    )
    with pytest.raises(ValueError, match=r"body 'cart' carries only some of the planar joints"):
        user.from_mjcf(carrier, knife_site="t", mass_joint="sh", eps=0.1, omega=1.0)
    with pytest.raises(ValueError, match=r"^path '.*nope.xml' does not compile"):
        user.from_mjcf(tmp_path / "nope.xml", knife_site="t", mass_joint="sh", eps=0.1, omega=1)


def _agreement(u, p0=0.5, q0=0.1, periods=20, params=None):
    """u's bodies with the exact knife against eq 12 at ``params`` (default: those read)."""
    from sleigh_mj import reduced
    from sleigh_mj.fullbody import crossval

    params = params or u.params
    em = user.exact_model(u)
    full = crossval.simulate_fullbody(params, p0=p0, q0=q0, periods=periods, model=em)
    red = reduced.trajectory(params, p0, q0, periods, samples=16)
    return {
        k: float(np.abs(full[k] - getattr(red, k)).max() / np.abs(getattr(red, k)).max())
        for k in ("p", "q", "F", "x", "y")
    }


def test_the_users_model_with_the_exact_knife_agrees_with_the_reduced_model(tmp_path):
    # the user's own bodies and inertias (as compiled, over M), turned and moved into the
    # reference's frame, with the velocity-equality knife at their site and the exact
    # drive: p, q, F and the path of R agree with eq 12 at the parameters read, over 20
    # periods (measured: at most 2.6e-8 from rest, the path's y; 7.1e-10 from p = 0.5,
    # q = 0.1, F's); a copy moved and turned agrees to the same digits
    for name, kw in (("a.xml", {}), ("b.xml", dict(x0=-7.5, y0=3.25, turn=-37))):
        u = _read(_write(tmp_path, name, **kw))
        for p0, q0 in ((0.0, 0.0), (0.5, 0.1)):
            errs = _agreement(u, p0, q0)
            assert max(errs.values()) <= 2e-7, (name, p0, errs)
    # the check sees the inertia read: the same model read with a wrong I0 disagrees
    wrong = u.params.replace(I0=u.params.I0 * 1.01)
    assert _agreement(u, 0.5, 0.1, params=wrong)["q"] > 1e-4


@pytest.mark.parametrize("name", ["sleigh_wheel.xml", "sleigh_native.xml"])
def test_the_projects_physical_models_with_the_exact_knife_agree(name):
    # the wheel's and the yoke's parts welded where they are counted: as close as the
    # reference model itself (measured 1.4e-10, q's, from p = 0.5, q = 0.1)
    u = user.from_mjcf(
        f"{MODEL_DIR}/{name}", knife_site="knife", mass_joint="eta", eps=0.3, omega=1.0
    )
    errs = _agreement(u)
    assert max(errs.values()) <= 1.4e-9, errs


def test_the_check_command_prints_the_reading_and_the_verdict(tmp_path, capsys):
    import json

    from sleigh_mj.cli import main

    path = _write(tmp_path)
    argv = ["check", str(path), "--knife-site", "blade_tip", "--mass-joint", "shuttle"]
    argv += ["--eps", "0.15", "--omega", repr(OMEGA), "--periods", "5"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "read as the Chaplygin sleigh" in out and "'sled_x', 'sled_y'" in out
    assert "verdict: agree (errors <= 1e-6, residuals <= 1e-9)" in out
    assert main([*argv, "--json"]) == 0
    js = json.loads(capsys.readouterr().out)
    for k in ("params", "units", "read_from", "p_rel_err", "q_rel_err", "F_rel_err"):
        assert k in js, k
    assert js["verdict"].startswith("agree") and "mujoco_version" in js
    assert js["params"] == pytest.approx(WANT.as_dict(), abs=1e-9)
    assert max(js[k] for k in ("p_rel_err", "q_rel_err", "F_rel_err", "xy_rel_err")) <= 2e-7
    # refusals: exit 2, one line, the arguments as the command's flags
    bad = _write(tmp_path, "bad.xml", lat=0.1)
    assert main(["check", str(bad), *argv[2:]]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--platform 'base': its centre of mass is 0.1 off" in err
    assert main(["check", str(tmp_path / "nope.xml"), *argv[2:]]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "MODEL '" in err and "does not compile" in err
    assert main([*argv[:2], "--knife-site", "nope", *argv[4:]]) == 2
    assert "--knife-site 'nope': the model has no site of that name" in capsys.readouterr().err


def test_the_testing_api_passes_a_sleigh_and_names_what_parts(tmp_path, sleigh_agrees):
    from sleigh_mj.testing import assert_agrees

    assert sleigh_agrees is assert_agrees  # the plugin's fixture
    path = _write(tmp_path)
    kw = dict(knife_site="blade_tip", mass_joint="shuttle", eps=0.15, omega=OMEGA, periods=5)
    res = assert_agrees(path, rtol=2e-7, params=WANT, **kw)
    assert res.p_rel_err <= 2e-7
    # a reading off the meant parameters: the parameter, its value and the tolerance
    with pytest.raises(AssertionError, match=r"^I0 reads 0\.25\d* from .* not 0\.3 within 1e-09$"):
        assert_agrees(path, params=WANT.replace(I0=0.3), **kw)
    # a run that parts: the quantity, its error and the tolerance
    with pytest.raises(AssertionError, match=r"^p_rel_err \S+ > rtol 1e-12: the momentum p"):
        assert_agrees(path, rtol=1e-12, **kw)


def test_the_example_model_is_the_test_sleigh():
    # examples/models/my_sleigh.xml (the guide's and the gallery's) reads as the SI sleigh
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "examples" / "models" / "my_sleigh.xml"
    u = _read(path)
    for k, want in WANT.as_dict().items():
        assert getattr(u.params, k) == pytest.approx(want, abs=1e-9), k


# --- the model's own knife and its own servo -------------------------------------------


def _damper(k: float) -> str:
    """A lateral damper at R of damping ``k`` (paper units: ``k*M*omega`` in SI), MuJoCo's
    ``damper`` at control 1 (the keyframe's)."""
    return (
        f'<damper name="side" site="blade_tip" gear="0 1 0 0 0 0" kv="{k * M * OMEGA!r}" '
        'ctrlrange="0 1"/>'
    )


def _servo(kp: float, name: str = "servo", extra: str = "") -> str:
    """A critically damped position servo on the shuttle, natural frequency ``sqrt(kp)``
    in the paper's time (``kp*m*omega**2`` in SI)."""
    return (
        f'<position name="{name}" joint="shuttle" kp="{kp * MASS * OMEGA**2!r}" '
        f'kv="{2 * math.sqrt(kp) * MASS * OMEGA!r}" {extra}/>'
    )


def _with(tmp_path, name, *actuators, ctrl=None, **kw):
    top = "<actuator>" + "".join(actuators) + "</actuator>"
    if ctrl is not None:
        top += f'<keyframe><key ctrl="{ctrl}"/></keyframe>'
    return _read(_write(tmp_path, name, option=' integrator="implicitfast"', top=top, **kw))


def test_the_models_own_damper_converges_as_the_projects_own(tmp_path):
    # --knife model with a lateral damper actuator at R and the exact drive: over 10 periods
    # from p = 0.5, q = 0.1 at 6400 implicit steps, its slip falls like 1/k (2.31e-4,
    # 2.31e-5, 2.31e-6 at k = 100, 1000, 10000; the same digits as models/sleigh_damper.xml
    # at the parameters read), its q and F errors are the project's damper's (measured
    # within 7 % and 0.6 %) and its p error falls with k (1.8e-4, 2.2e-5, 1.0e-5)
    from sleigh_mj.fullbody import knives

    p = []
    for k in (100.0, 1000.0, 10000.0):
        u = _with(tmp_path, f"d{k:g}.xml", _damper(k), ctrl="1")
        run = dict(p0=0.5, q0=0.1, periods=10, steps_per_period=6400)
        r = user.validate(u, knife="model", drive="exact", **run)
        ref = knives.validate(u.params, "damper", drive="prescribed", knife_k=k, **run)
        assert r.knife == "model" and r.knife_verdict == "holds"
        assert r.slip_speed_max == pytest.approx(ref.slip_speed_max, rel=1e-2)
        assert r.slip_speed_max * k == pytest.approx(0.0231, rel=2e-2)
        assert r.q_rel_err == pytest.approx(ref.q_rel_err, rel=0.1)
        assert r.F_rel_err == pytest.approx(ref.F_rel_err, rel=0.01)
        assert r.drive_residual_max <= 1e-12  # the exact drive, with the damper's matrix
        p.append(r.p_rel_err)
    assert p[0] > 5 * p[1] and p[1] > 1.8 * p[2], p


def test_a_servo_lags_as_a_critically_damped_second_order_system(tmp_path):
    # --drive actuator:servo with the exact knife: the servo tracks eps*sin(tau) with the
    # lag of its closed form, eps*sqrt(1 + 4 wn**2)/(1 + wn**2) at the drive's frequency
    # (measured within 0.14 % at wn = 31.6, 1e-4 at 100); the sleigh's errors fall with it
    # (p 3.6e-4, 1.1e-4)
    errs = []
    for kp in (1e3, 1e4):
        u = _with(tmp_path, f"s{kp:g}.xml", _servo(kp))
        r = user.validate(u, drive="actuator:servo", p0=0.5, q0=0.1, periods=10)
        wn = math.sqrt(kp)
        assert r.drive_residual_max == pytest.approx(
            0.15 * math.sqrt(1 + 4 * wn**2) / (1 + wn**2), rel=1.4e-2
        )
        assert r.constraint_residual_max <= 1e-8  # the exact knife holds (measured 3.1e-9)
        errs.append(r.p_rel_err)
    assert errs[0] > 2.5 * errs[1], errs
    # its own knife with its own servo: the damper's and the servo's errors together
    u = _with(tmp_path, "both.xml", _damper(1000.0), _servo(1e4), ctrl="1 0")
    r = user.validate(u, knife="model", drive="actuator:servo", p0=0.5, q0=0.1, periods=10)
    assert r.knife_verdict == "holds" and r.drive_residual_max == pytest.approx(3e-3, rel=1e-2)
    assert 1e-5 < r.p_rel_err < 1e-3


@pytest.mark.parametrize(
    "acts, knife, drive, says",
    [
        ((), "exact", "actuator:nope", r"has no actuator 'nope' \(its actuators: none\)"),
        (
            ('<motor name="push" site="blade_tip" gear="0 1 0 0 0 0"/>',),
            "exact",
            "actuator:push",
            r"does not act on the mass's slide 'shuttle' alone",
        ),
        (
            (_servo(1e4, extra='ctrlrange="-0.1 0.1"'),),
            "exact",
            "actuator:servo",
            r"ctrlrange \[-0.1, 0.1\] does not hold the drive's \+-eps = \+-0.15",
        ),
        (
            (_servo(1e4, extra='timeconst="0.01"'),),
            "exact",
            "actuator:servo",
            r"with knife exact the servo must have a fixed gain",
        ),
        ((_servo(1e4),), "model", "exact", r"needs the knife to be one lateral damper"),
        ((), "blunt", "exact", r"^knife must be one of exact, model, got 'blunt'$"),
        ((), "exact", "servo", r"^drive must be exact or actuator:NAME"),
    ],
)
def test_a_drive_or_knife_the_run_cannot_use_is_refused(tmp_path, acts, knife, drive, says):
    u = _with(tmp_path, "r.xml", *acts) if acts else _read(_write(tmp_path))
    with pytest.raises(ValueError, match=says) as e:
        user.validate(u, knife=knife, drive=drive, periods=2)
    assert "\n" not in str(e.value)


def test_a_free_joint_with_its_own_knife_keeps_a_vertical_slide(tmp_path):
    # with the model's own knife and gravity the free joint keeps its vertical motion (a
    # slide under the planar joints) and is held planar otherwise; no contact here, so the
    # body falls freely and the planar run is the damper's
    path = _free(
        tmp_path,
        "fk.xml",
        option=' integrator="implicitfast"',
        top=("<actuator>" + _damper(1000.0) + "</actuator><keyframe><key ctrl='1'/></keyframe>"),
    )
    u = _read(path)
    m = user.user_model(u, knife="model", steps_per_period=1600).model
    assert [m.joint(i).name for i in range(m.njnt)] == ["user_z", "x", "y", "phi", "eta"]
    r = user.validate(u, knife="model", p0=0.5, q0=0.1, periods=5, steps_per_period=1600)
    assert r.slip_speed_max * 1000 == pytest.approx(0.0231, rel=0.1) and r.p_rel_err < 1e-3


def test_the_statistics_of_a_users_model_and_its_file_guarded(tmp_path):
    # the exact knife and drive: the engines' attractors agree to rounding (Fig 2's point
    # is a cycle; 64 periods in 8 segments), and the result resumes only with the same file
    from sleigh_mj.fullbody import statistics

    path = _write(tmp_path)
    u = _read(path)
    out = tmp_path / "st.json"
    kw = dict(periods=32, transient=20, workers=1, p0=0.5, out=str(out))
    res = user.statistics(u, **kw)
    assert res.knife == "exact" and res.steps_per_period == 1600
    assert res.energy_distance <= 1e-9 * res.energy_distance_floor
    assert statistics.verdict(res).startswith("agree")
    assert abs(res.lyap_fullbody - res.lyap_reduced) <= 1e-9
    again = user.statistics(u, **kw)  # the file written: the same numbers again
    assert again.lyap_fullbody == res.lyap_fullbody
    path.write_text(path.read_text().replace("</mujoco>", "<!-- edited --></mujoco>"))
    with pytest.raises(ValueError, match=r"changed while it was run"):
        user.read({**u.arguments, "sha256": "0" * 64})


def test_the_testing_api_bounds_the_models_own_knife_and_servo(tmp_path):
    from sleigh_mj.testing import assert_agrees

    path = _write(
        tmp_path,
        option=' integrator="implicitfast"',
        top="<actuator>" + _damper(1000.0) + _servo(1e4) + "</actuator>"
        "<keyframe><key ctrl='1 0'/></keyframe>",
    )
    kw = dict(knife_site="blade_tip", mass_joint="shuttle", eps=0.15, omega=OMEGA, periods=5)
    kw.update(knife="model", drive="actuator:servo", p0=0.5, q0=0.1, steps_per_period=1600)
    res = assert_agrees(path, rtol=0.05, **kw)  # measured: F 1.1e-2 over 20 periods
    assert res.knife == "model" and res.drive == "actuator:servo"
    with pytest.raises(AssertionError, match=r"^p_rel_err \S+ > rtol 0.0001: the momentum"):
        assert_agrees(path, rtol=1e-4, **kw)


def test_the_check_command_runs_the_models_own_knife_and_statistics(tmp_path, capsys):
    import json

    from sleigh_mj.cli import main

    path = _write(
        tmp_path,
        option=' integrator="implicitfast"',
        top="<actuator>" + _damper(1000.0) + _servo(1e4) + "</actuator>"
        "<keyframe><key ctrl='1 0'/></keyframe>",
    )
    argv = ["check", str(path), "--knife-site", "blade_tip", "--mass-joint", "shuttle"]
    argv += ["--eps", "0.15", "--omega", repr(OMEGA), "--p0", "0.5", "--q0", "0.1"]
    own = ["--knife", "model", "--drive", "actuator:servo", "--steps-per-period", "1600"]
    assert main([*argv, *own, "--periods", "5", "--json"]) == 0
    js = json.loads(capsys.readouterr().out)
    assert js["knife"] == "model" and js["drive"] == "actuator:servo"
    assert js["verdict"].startswith("the model's knife holds; its servo misses")
    assert js["drive_residual_max"] == pytest.approx(3e-3, rel=1e-2)
    assert main([*argv, *own, "--periods", "5"]) == 0
    out = capsys.readouterr().out
    assert "with the model's own knife and its actuator 'servo'" in out
    assert "drive: largest |eta - eps sin tau|" in out
    assert "knife reaction F (its force vs eq 10a)" in out  # the damper's, not a multiplier
    # --statistics: the attractors, with their verdict (the cycle of Fig 2's point)
    st = [*argv, "--statistics", "--periods", "32", "--transient", "20", "--workers", "1"]
    assert main([*st, "--json"]) == 0
    js = json.loads(capsys.readouterr().out)
    assert js["verdict"].startswith("agree") and js["params"]["mu"] == pytest.approx(0.2)
    assert js["energy_distance"] <= 1e-9 * js["energy_distance_floor"]
    # flags of one mode refused in the other; a drive that is not an actuator
    assert main([*argv, "--out", str(tmp_path / "x.json")]) == 2
    assert "--out is used only with --statistics" in capsys.readouterr().err
    assert main([*argv, "--drive", "servo"]) == 2
    assert "--drive must be exact or actuator:NAME" in capsys.readouterr().err
    # the exact drive with the model's own damper at control 0 (no keyframe): no damper
    bare = _write(
        tmp_path,
        "bare.xml",
        option=' integrator="implicitfast"',
        top="<actuator>" + _damper(1000.0) + "</actuator>",
    )
    assert main([argv[0], str(bare), *argv[2:], "--knife", "model"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--drive exact with --knife model needs" in err


def test_the_example_model_with_its_own_knife_and_servo():
    # examples/models/my_sleigh_servo.xml (the guide's command): the SI sleigh with its
    # damper (k = 1000) and its servo (wn = 100) at 1600 implicit steps, its own timestep;
    # over 20 periods from p = 0.5, q = 0.1 the servo lags by 3.0e-3 (the closed form) and
    # F parts by 1.1e-2
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "examples" / "models" / "my_sleigh_servo.xml"
    u = _read(path)
    assert u.params.as_dict() == pytest.approx(WANT.as_dict(), abs=1e-9)
    r = user.validate(u, knife="model", drive="actuator:servo", p0=0.5, q0=0.1, periods=20)
    assert r.steps_per_period == 1600 and r.knife_verdict == "holds"
    assert r.drive_residual_max == pytest.approx(0.15 * math.sqrt(40001) / 10001, rel=1e-3)
    assert r.F_rel_err == pytest.approx(1.1e-2, rel=0.1)


#: A skate of the user's own, written in units of mass ``a`` kg and time ``b`` s (the SI
#: sleigh's numbers carried over): a tilted capsule at R on an ice plane, lateral friction
#: 10 and 1e-5 along the blade, pressed by gravity on a vertical slide, driven by a
#: position servo of natural frequency 31.6 (in ``1/omega``).
SKATE = """<mujoco model="skate_sleigh">
  <option gravity="0 0 {g!r}" integrator="implicit" cone="elliptic" tolerance="1e-15"
    iterations="1000" timestep="{dt!r}"/>
  <worldbody>
    <geom name="ice" type="plane" size="20 20 0.1"/>
    <body name="base" pos="2 -1 0.05" euler="0 0 90">
      <joint name="sled_x" type="slide" axis="1 0 0" damping="{c1!r}"/>
      <joint name="sled_y" type="slide" axis="0 1 0" damping="{c1!r}"/>
      <joint name="lift" type="slide" axis="0 0 1"/>
      <joint name="yaw" type="hinge" axis="0 0 1" damping="{c3!r}"/>
      <site name="blade_tip"/>
      <inertial pos="0.5 0 0" mass="{mp!r}" diaginertia="{Jp!r} {Jp!r} {Jp!r}"/>
      <geom name="blade" type="capsule" fromto="0 0 -0.02 -0.35 0 0.1" size="0.03" mass="0"/>
      <body name="bob" pos="1.5 0 0.1">
        <joint name="shuttle" type="slide" axis="0 1 0"/>
        <geom type="sphere" size="0.1" mass="{m!r}" contype="0" conaffinity="0"/>
      </body>
    </body>
  </worldbody>
  <contact>
    <pair geom1="blade" geom2="ice" condim="3" friction="1e-5 10 0 0 0" solref="{tc!r} 1"/>
  </contact>
  <actuator>
    <position name="servo" joint="shuttle" kp="{kp!r}" kv="{kv!r}"/>
  </actuator>
</mujoco>
"""


def _skate(tmp_path, name, a=1.0, b=1.0, wn=31.6, steps=1600):
    om, Mt, m = OMEGA / b, M * a, MASS * a
    v = dict(
        g=-9.81 / b**2,
        dt=2 * math.pi / om / steps,
        c1=NU1 * Mt * om,
        c3=NU3 * Mt * om,
        mp=Mt - m,
        Jp=I0 * Mt - 0.4 * m * R_BALL**2,
        m=m,
        tc=0.02 * b,
        kp=wn**2 * m * om**2,
        kv=2 * wn * m * om,
    )
    (tmp_path / name).write_text(SKATE.format(**v))
    return user.from_mjcf(
        tmp_path / name, knife_site="blade_tip", mass_joint="shuttle", eps=0.15, omega=om
    )


def test_the_models_own_contact_knife_in_any_units(tmp_path):
    # its own skate and servo, 5 periods from p = 0.5, q = 0.1 at its own 1600 implicit
    # steps: the blade holds (never off the ice, its lateral friction at most 7 % of its
    # reach at the start), the normal force is the weight g/omega**2 = 9.81/pi**2 in the
    # paper's units (mass M), and the errors against eq 12 are the contact's and the
    # servo's (measured p 1.12e-3, F 4.7e-2); the same skate written in units of 4 kg and
    # 3 s (every mass, time constant, gain, damping and gravity carried over) runs the
    # same dimensionless numbers (measured: equal to 10 digits on MuJoCo 4.2.0, within
    # 1.6e-5 on 4.0.1, whose contact solver stops a little apart in the two units)
    runs = []
    for a, b in ((1.0, 1.0), (4.0, 3.0)):
        u = _skate(tmp_path, f"skate{a:g}.xml", a, b)
        assert u.parts["vertical_slide"] == "lift"
        assert u.params.as_dict() == pytest.approx(WANT.as_dict(), abs=1e-9)
        r = user.validate(u, knife="model", drive="actuator:servo", p0=0.5, q0=0.1, periods=5)
        assert r.steps_per_period == 1600 and r.knife_verdict == "holds"
        assert r.normal_force_min == pytest.approx(9.81 / math.pi**2, rel=1e-3)
        assert r.friction_use_max < 0.1
        assert r.p_rel_err < 2e-3 and r.F_rel_err < 0.1
        runs.append(r)
    for k in ("p_rel_err", "q_rel_err", "F_rel_err", "slip_speed_max", "drive_residual_max"):
        assert getattr(runs[1], k) == pytest.approx(getattr(runs[0], k), rel=1e-4), k


def test_the_check_command_takes_the_knifes_axis(tmp_path, capsys):
    # a site turned 90 degrees about the normal: its y axis is the knife (--knife-axis
    # 0,1,0), and the reading is the SI sleigh's
    from sleigh_mj.cli import main

    path = _write(tmp_path)
    path.write_text(
        path.read_text().replace(
            '<site name="blade_tip" pos="0 0 0"/>',
            '<site name="blade_tip" pos="0 0 0" euler="0 0 -90"/>',
        )
    )
    argv = ["check", str(path), "--knife-site", "blade_tip", "--mass-joint", "shuttle"]
    argv += ["--eps", "0.15", "--omega", repr(OMEGA), "--periods", "2", "--json"]
    assert main([*argv, "--knife-axis", "0,1,0"]) == 0
    import json

    js = json.loads(capsys.readouterr().out)
    assert js["params"] == pytest.approx(WANT.as_dict(), abs=1e-9)
    assert main(argv) == 2  # the site's x axis is now across the knife: the slide along it
    assert "--mass-joint 'shuttle' is 90 degrees off perpendicular" in capsys.readouterr().err
    assert main([*argv, "--knife-axis", "0,0"]) == 2
    assert "--knife-axis must be three finite numbers X,Y,Z" in capsys.readouterr().err


def test_the_models_own_wheel_starts_rolling_and_holds(tmp_path):
    # the skate's capsule replaced by a wheel: a sphere of radius 0.05 m and 0.01 kg on an
    # axle across the knife at R, isotropic friction 10 (counted with the platform: I0 and
    # a read with it); the run starts with the wheel rolling (its spin u/r = 0.5/0.05 = 10)
    # and the wheel holds over 5 periods (measured p 6.0e-4, F 4.8e-2)
    wheel = SKATE.replace(
        '      <geom name="blade" type="capsule" fromto="0 0 -0.02 -0.35 0 0.1" size="0.03" '
        'mass="0"/>',
        '      <body name="hub"><joint name="axle" type="hinge" axis="0 1 0"/>'
        '<geom name="blade" type="sphere" size="0.05" mass="0.01"/></body>',
    ).replace('friction="1e-5 10 0 0 0"', 'friction="10 10 0 0 0"')
    mw, jw = 0.01, 0.4 * 0.01 * 0.05**2
    v = dict(
        g=-9.81,
        dt=2 / 1600,
        c1=NU1 * M * OMEGA,
        c3=NU3 * M * OMEGA,
        mp=M - MASS - mw,
        Jp=I0 * M - 0.4 * MASS * R_BALL**2 - jw,
        m=MASS,
        tc=0.02,
        kp=31.6**2 * MASS * OMEGA**2,
        kv=2 * 31.6 * MASS * OMEGA,
    )
    (tmp_path / "wheel.xml").write_text(wheel.format(**v))
    u = user.from_mjcf(
        tmp_path / "wheel.xml", knife_site="blade_tip", mass_joint="shuttle", eps=0.15, omega=OMEGA
    )
    assert [p["part"] for p in u.parts["mechanism"]] == ["wheel"]
    # the wheel's mass at R: the platform's centre of mass moves to 0.5 * 1.99 / 2.0
    assert u.params.a == pytest.approx(0.5 * (M - MASS - mw) / (M - MASS), abs=1e-9)
    sim = user.user_sim(u, knife="model", drive="actuator:servo", steps_per_period=1600, p0=0.5)
    assert float(sim.data.joint("axle").qvel[0]) == pytest.approx(0.5 / 0.05, rel=1e-9)
    r = user.validate(u, knife="model", drive="actuator:servo", p0=0.5, q0=0.1, periods=5)
    assert r.knife_verdict == "holds" and r.p_rel_err < 2e-3 and r.F_rel_err < 0.1
    assert r.normal_force_min == pytest.approx(9.81 / math.pi**2, rel=1e-2)
