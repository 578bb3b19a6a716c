"""A user's own MJCF sleigh: the paper's parameters read from the compiled model.

:func:`from_mjcf` compiles a model file and identifies the parts of the Chaplygin sleigh
with an oscillating internal mass in it: the platform (the body that two slides and a
hinge about the floor's normal carry in the plane), the knife point R and the knife's
axis (a site on the platform and one of its axes), and the moving mass (the body on the
slide the user names).  It returns the paper's seven parameters (eqs 1-3; ``D`` and ``J``
of eq 8 follow) in stated units, with a table of where each number was read.

The units are the model's own, made dimensionless as the paper's (DESIGN.md "Units and
parameters"): mass is the total mass ``M`` of the moving system, time is ``1/omega``
(``omega`` the drive's angular frequency), length is the model's length unit.  So

* ``mu = m / M`` (``m`` the moving mass, its body and everything rigid with it);
* ``I0`` = the platform's central moment of inertia about the floor's normal plus the
  moving mass's own central one, over ``M`` (the reduced model's particle has none of
  its own, so it is counted with the platform, as ``models/sleigh.xml`` does);
* ``a``: the platform's centre of mass along the knife's axis from R; ``s``: the slide
  line's offset along that axis from R; ``eps``: the drive's amplitude;
* ``nu1 = c1 / (M*omega)`` from the slides' damping ``c1`` (a force ``-c1 v_R`` at R
  where the hinge is at R), ``nu3 = c3 / (M*omega)`` from the hinge's.

What is not the paper's system is refused (:class:`~sleigh_mj.errors.ArgumentError`, one
line naming the element and the number): a slide not perpendicular to the knife's axis,
a centre of mass or a slide's zero off that axis, a joint axis out of the plane, damping
that does not act at R (or is not isotropic), other joint properties the reduced model
has no term for (stiffness, armature, friction loss, limits on the planar joints, a mass's
slide limited inside the drive's travel), moving bodies with no place in the
reduced model, massive bodies that carry only some of the planar joints, and a knife
site that is not on the platform.  A platform on a free joint alone is held planar: level
at its reference pose, gravity (if any) along the floor's normal, its translations in the
plane and its yaw kept and its tilts held at zero (the reduced model has none).

:func:`exact_model` then runs the user's own bodies with the project's exact knife and
drive (the reference's compiled callback, added to an edited copy of their spec), so
that :func:`validate` compares them with eq 12 at the parameters read (p, q, the knife's
force of eq 10a and the path of R, as :func:`.crossval.validate` does for the reference).

A knife's or a drive's own moving parts are not refused but counted, as the project's
own realizations (:class:`.knives.NativeModel`) count theirs, and listed: a contact's
slide along the floor's normal; a wheel (a hinge in the plane through its centre of
mass, its inertia about the normal the same at every angle) and a crank (a hinge about
the normal through its centre of mass), both with the platform; a Scotch yoke's pin
block (a slide along the knife's axis inside the moving mass) with the moving mass, on
its slide line.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

import mujoco
import numpy as np

from ..errors import ArgumentError
from ..params import SleighParams
from .simulation import Simulation

__all__ = [
    "UserSleigh",
    "UserKnifeModel",
    "UserKnifeSim",
    "from_mjcf",
    "exact_model",
    "user_model",
    "user_sim",
    "default_steps",
    "check_knife",
    "check_drive",
    "validate",
    "statistics",
    "read",
    "KNIVES",
    "ANGLE_TOL",
    "LENGTH_TOL",
    "MECHANISM",
]

#: ``knife``: the project's exact knife at the user's site, or the model's own.
KNIVES = ("exact", "model")

#: Largest angle (radians) by which an axis may miss its direction (perpendicular to the
#: knife, along the floor's normal, in the floor's plane) before the model is refused.
ANGLE_TOL = 1e-9
#: Largest distance, relative to the model's size (the largest of 1 and the distances from
#: R to the centres of mass), by which a point may miss the knife's axis or R.
LENGTH_TOL = 1e-9

_SLIDE, _HINGE, _FREE, _BALL = (
    int(mujoco.mjtJoint.mjJNT_SLIDE),
    int(mujoco.mjtJoint.mjJNT_HINGE),
    int(mujoco.mjtJoint.mjJNT_FREE),
    int(mujoco.mjtJoint.mjJNT_BALL),
)
_NORMAL = np.array([0.0, 0.0, 1.0])  # the floor's normal: the world's z


@dataclass(frozen=True)
class UserSleigh:
    """A user's model read as the paper's sleigh (:func:`from_mjcf`).

    Parameters
    ----------
    params : SleighParams
        The paper's parameters in the units below.
    units : dict
        ``mass`` (kg or the model's unit: ``M``), ``time`` (``1/omega``) and ``length``
        (1: the model's unit), each a number in the model's units.
    read_from : list of dict
        One row a quantity: ``quantity``, ``element`` (what it was read from, e.g.
        ``"body 'base' (mass 2, inertia about the normal 0.3)"``) and ``value``.
    parts : dict
        The parts identified: ``platform``, ``slides`` (two joint names), ``hinge``,
        ``knife_site``, ``mass_joint``, ``mass_body``, ``rigid`` (the platform's bodies),
        ``vertical_slide`` (a contact's slide along the floor's normal, or None), ``free``
        (the platform's free joint, held planar: its translations in the plane and its
        yaw kept, its tilts held at zero; then ``slides`` and ``hinge`` name it; None
        without) and ``mechanism``: a knife's or a drive's moving parts (:data:`MECHANISM`), each
        ``part``, ``body``, ``joint``, ``mass``, ``inertia`` (its own about the normal)
        and how it is ``counted``.
    knife_point : ndarray, shape (3,)
        R in the world at the model's reference configuration (``qpos0``).
    knife_axis : ndarray, shape (3,)
        The knife's axis (``xi``) in the world, a unit vector in the floor's plane.
    path : str
        The model file.
    arguments : dict
        :func:`from_mjcf`'s arguments (``path`` included), to read it again (:func:`read`).
    """

    params: SleighParams
    units: dict
    read_from: list
    parts: dict
    knife_point: np.ndarray
    knife_axis: np.ndarray
    path: str = ""
    arguments: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """The JSON's keys and values.

        Returns
        -------
        dict
            ``params`` (the seven), ``units``, ``read_from``, ``parts``, ``knife_point``,
            ``knife_axis`` and ``path``.
        """
        return {
            "params": self.params.as_dict(),
            "units": dict(self.units),
            "read_from": [dict(r) for r in self.read_from],
            "parts": dict(self.parts),
            "knife_point": self.knife_point.tolist(),
            "knife_axis": self.knife_axis.tolist(),
            "path": self.path,
        }


def _name(model, obj, i) -> str:
    return mujoco.mj_id2name(model, obj, i) or f"#{i}"


def _id(model, obj, name: str, arg: str, what: str) -> int:
    i = mujoco.mj_name2id(model, obj, name)
    if i < 0:
        raise ArgumentError(arg, f"{{arg}} {name!r}: the model has no {what} of that name")
    return i


def _deg(x: float) -> str:
    return f"{math.degrees(x):.6g} degrees"


def _angle(u, v) -> float:
    """The angle between two directions (unit vectors), in [0, pi]."""
    return float(math.atan2(np.linalg.norm(np.cross(u, v)), float(np.dot(u, v))))


def _chain(model, body: int) -> list[int]:
    """The bodies from the world's first child down to ``body``."""
    out = []
    while body > 0:
        out.append(body)
        body = int(model.body_parentid[body])
    return out[::-1]


def _joints(model, body: int) -> list[int]:
    n, a = int(model.body_jntnum[body]), int(model.body_jntadr[body])
    return list(range(a, a + n)) if n > 0 else []


def _children(model, body: int) -> list[int]:
    return [b for b in range(1, model.nbody) if int(model.body_parentid[b]) == body and b != body]


def _rigid_subtree(model, body: int, stop: int) -> tuple[list[int], list[int]]:
    """The bodies rigidly attached to ``body`` (no joint between), and the first bodies
    below it that have joints (``stop``, the mass's body, excluded from both)."""
    rigid, jointed, todo = [body], [], list(_children(model, body))
    while todo:
        b = todo.pop(0)
        if b == stop:
            continue
        if int(model.body_jntnum[b]) > 0:
            jointed.append(b)
            continue
        rigid.append(b)
        todo += _children(model, b)
    return rigid, jointed


def _inertia_about(model, data, bodies, point, normal, at=None) -> float:
    """The moment of inertia of ``bodies`` about the axis ``normal`` through ``point``
    (a body's centre of mass at ``at[b]`` where given)."""
    at = at or {}
    total = 0.0
    for b in bodies:
        R = data.ximat[b].reshape(3, 3)
        n_local = R.T @ normal
        total += float(n_local @ (model.body_inertia[b] * n_local))
        r = at.get(b, data.xipos[b]) - point
        r_perp = r - np.dot(r, normal) * normal
        total += float(model.body_mass[b]) * float(r_perp @ r_perp)
    return total


def _centre(model, data, bodies, at=None) -> tuple[float, np.ndarray]:
    at = at or {}
    m = float(sum(model.body_mass[b] for b in bodies))
    if m <= 0:
        return 0.0, np.zeros(3)
    xs = [model.body_mass[b] * at.get(b, data.xipos[b]) for b in bodies]
    return m, np.sum(xs, axis=0) / m


def _on_slide_line(model, data, moving, mb: int, k) -> dict:
    """The moving mass's mechanism bodies (those below its own body that move on joints of
    their own, :func:`_mechanism`) placed on the slide line: at the mass body's position
    along the knife's axis (a follower's travel along it is the mechanism's, about the
    mass's)."""
    out = {}
    for b in moving:
        if b == mb or not _moves_in(model, b, mb):
            continue
        x = data.xipos[b]
        out[b] = x - float(np.dot(x - data.xipos[mb], k)) * k
    return out


def _moves_in(model, b: int, top: int) -> bool:
    """``b`` has a joint between itself and ``top`` (an ancestor)."""
    while b != top and b > 0:
        if int(model.body_jntnum[b]) > 0:
            return True
        b = int(model.body_parentid[b])
    return False


def _check_positive(v, name: str) -> float:
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise ArgumentError(name, f"{{arg}} must be a finite number > 0, got {v!r}") from None
    if not (math.isfinite(x) and x > 0):
        raise ArgumentError(name, f"{{arg}} must be a finite number > 0, got {v!r}")
    return x


def from_mjcf(
    path: str | os.PathLike,
    *,
    knife_site: str,
    mass_joint: str,
    eps: float,
    omega: float,
    platform: str | None = None,
    knife_axis: tuple[float, float, float] = (1.0, 0.0, 0.0),
) -> UserSleigh:
    """Read the paper's parameters from a user's MJCF sleigh.

    Parameters
    ----------
    path : str or PathLike
        The model file (MJCF; its includes relative to it).
    knife_site : str, keyword-only
        The site at the knife point R, on the platform.
    mass_joint : str, keyword-only
        The slide that carries the moving mass across the platform.
    eps : float, keyword-only
        The drive's amplitude, in the model's length unit (``eta = eps*sin(omega*t)``).
    omega : float, keyword-only
        The drive's angular frequency, in the model's inverse time unit.
    platform : str, optional, keyword-only
        The platform's body; by default the nearest body at or above the knife's site
        that has joints.
    knife_axis : sequence of 3 float, keyword-only
        The knife's direction (``xi``) in the site's frame (default its x axis).

    Returns
    -------
    UserSleigh
        The parameters, their units and where each was read.

    Raises
    ------
    ArgumentError
        A ``ValueError`` naming the argument (``path``, ``knife_site``, ``mass_joint``,
        ``platform``, ``eps``, ``omega``, ``knife_axis``) for a name the model lacks or a
        model that is not the paper's system, with the element and the number.
    """
    eps = _check_positive(eps, "eps")
    omega = _check_positive(omega, "omega")
    path = os.fspath(path)
    model, data = _compile(path)
    site = _id(model, mujoco.mjtObj.mjOBJ_SITE, knife_site, "knife_site", "site")
    mj = _id(model, mujoco.mjtObj.mjOBJ_JOINT, mass_joint, "mass_joint", "joint")
    if int(model.jnt_type[mj]) != _SLIDE:
        raise ArgumentError("mass_joint", f"{{arg}} {mass_joint!r} is not a slide")
    P = _find_platform(model, mj, platform, mass_joint)
    planar, slides, hinge, vertical = _planar_joints(model, data, P)
    rigid, moving, parts = _bodies(model, data, P, mj, path, mass_joint)
    if int(model.site_bodyid[site]) not in rigid:
        raise ArgumentError(
            "knife_site",
            f"{{arg}} {knife_site!r} is on body {_bn(model, int(model.site_bodyid[site]))!r}, "
            f"not on the platform {_bn(model, P)!r} (or a body rigid with it)",
        )
    R, k = data.site_xpos[site].copy(), _knife_axis(data, site, knife_site, knife_axis)
    _check_perpendicular(data, mj, k, mass_joint)
    mp, C = _centre(model, data, rigid)
    # a mechanism's body inside the moving mass (a yoke's follower) counts at the slide line
    on_line = _on_slide_line(model, data, moving, int(model.jnt_bodyid[mj]), k)
    m, X = _centre(model, data, moving, on_line)
    size = max(1.0, float(np.linalg.norm(C - R)), float(np.linalg.norm(X - R)))
    _check_on_axis(model, P, mass_joint, path, R, k, (mp, C), (m, X), size)
    c1, c3 = _damping(
        model, data, P, (planar + vertical, slides, hinge, mj), R, size, (path, knife_site)
    )
    _check_limits(model, planar + vertical, mj, eps, path)
    M = mp + m
    Jp = _inertia_about(model, data, rigid, C, _NORMAL)
    Jm = _inertia_about(model, data, moving, X, _NORMAL, on_line)
    a, s_ = float(np.dot(C - R, k)), float(np.dot(X - R, k))
    prm = SleighParams(
        mu=m / M,
        I0=(Jp + Jm) / M,
        a=a,
        s=s_,
        eps=eps,
        nu1=c1 / (M * omega),
        nu3=c3 / (M * omega),
    )
    rb = ", ".join(repr(_bn(model, b)) for b in rigid)
    mb = ", ".join(repr(_bn(model, b)) for b in moving)
    free = _is_free(model, hinge)
    sl = (
        f"the free joint {_jn(model, hinge)!r} (x, y; held planar)"
        if free
        else f"slides {_jn(model, slides[0])!r}, {_jn(model, slides[1])!r}"
    )
    hn = (
        f"the free joint {_jn(model, hinge)!r} (yaw; held planar)"
        if free
        else f"hinge {_jn(model, hinge)!r}"
    )
    rows = [
        ("M", f"bodies {rb} and {mb}", M),
        ("mu", f"moving mass {m:.9g} (bodies {mb}) / M", prm.mu),
        ("I0", f"platform about its centre {Jp:.9g} + moving mass's own {Jm:.9g}, / M", prm.I0),
        ("a", f"platform's centre of mass from site {knife_site!r}", a),
        ("s", f"the moving mass at the zero of {mass_joint!r} from the site", s_),
        ("eps", "given", eps),
        ("nu1", f"damping {c1:.9g} of {sl} / (M*omega)", prm.nu1),
        ("nu3", f"damping {c3:.9g} of {hn} / (M*omega)", prm.nu3),
    ]
    return UserSleigh(
        params=prm,
        units={"mass": M, "time": 1.0 / omega, "length": 1.0},
        read_from=[{"quantity": q, "element": e, "value": v} for q, e, v in rows],
        parts={
            "platform": _bn(model, P),
            "slides": [_jn(model, j) for j in slides],
            "hinge": _jn(model, hinge),
            "knife_site": knife_site,
            "mass_joint": mass_joint,
            "mass_body": _bn(model, int(model.jnt_bodyid[mj])),
            "rigid": [_bn(model, b) for b in rigid],
            "vertical_slide": _jn(model, vertical[0]) if vertical else None,
            "free": _jn(model, hinge) if free else None,
            "mechanism": parts,
        },
        knife_point=R,
        knife_axis=k,
        path=path,
        arguments=dict(
            path=path,
            knife_site=knife_site,
            mass_joint=mass_joint,
            eps=eps,
            omega=omega,
            platform=platform,
            knife_axis=[float(x) for x in knife_axis],
        ),
    )


def read(arguments: dict) -> UserSleigh:
    """:func:`from_mjcf` again from its recorded ``arguments`` (:attr:`UserSleigh.arguments`,
    a ``sha256`` of the file beside them checked where there is one).

    Parameters
    ----------
    arguments : dict

    Returns
    -------
    UserSleigh

    Raises
    ------
    ArgumentError
        Naming ``path`` where the file changed since (its ``sha256`` differs).
    """
    args = {k: v for k, v in arguments.items() if k != "sha256"}
    if "sha256" in arguments and _sha256(args["path"]) != arguments["sha256"]:
        raise ArgumentError(
            "path", f"{{arg}} {args['path']!r} changed while it was run; run it again"
        )
    return from_mjcf(args.pop("path"), **args)


def _sha256(path: str) -> str:
    import hashlib

    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def _bn(model, b: int) -> str:
    return _name(model, mujoco.mjtObj.mjOBJ_BODY, b)


def _jn(model, j: int) -> str:
    return _name(model, mujoco.mjtObj.mjOBJ_JOINT, j)


def _compile(path: str):
    try:
        model = mujoco.MjModel.from_xml_path(path)
    except (ValueError, FileNotFoundError) as e:  # MuJoCo's parse or compile error
        lines = [x.strip() for x in str(e).splitlines() if x.strip()]
        first = " ".join(lines[:2]) if lines else type(e).__name__  # MuJoCo's error and its place
        raise ArgumentError("path", f"{{arg}} {path!r} does not compile: {first}") from None
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)  # the reference configuration qpos0
    return model, data


def _find_platform(model, mj: int, platform: str | None, mass_joint: str) -> int:
    """The platform: given, or the nearest body with joints at or above the one that
    carries the moving mass's body."""
    if platform is not None:
        return _id(model, mujoco.mjtObj.mjOBJ_BODY, platform, "platform", "body")
    P = int(model.body_parentid[int(model.jnt_bodyid[mj])])
    while P > 0 and int(model.body_jntnum[P]) == 0:
        P = int(model.body_parentid[P])
    if P == 0:
        raise ArgumentError(
            ("mass_joint", "platform"),
            f"{{arg0}} {mass_joint!r}: no body above its body has joints, so nothing carries "
            "a platform (give {arg1})",
        )
    return P


def _planar_joints(model, data, P: int) -> tuple[list[int], list[int], int, list[int]]:
    """The joints from the world down to the platform: two slides in the floor's plane,
    perpendicular, then a hinge about its normal, and at most one slide along the normal
    (a contact's); bodies that carry only some of them massless."""
    pname = _bn(model, P)
    chain = _chain(model, P)
    planar = [j for b in chain for j in _joints(model, b)]
    if len(planar) == 1 and int(model.jnt_type[planar[0]]) == _FREE:
        _check_free(model, data, P, planar[0])
        return planar, [planar[0]] * 2, planar[0], []
    for j in planar:
        if int(model.jnt_type[j]) in (_FREE, _BALL):
            kind = "free" if int(model.jnt_type[j]) == _FREE else "ball"
            raise ArgumentError(
                "platform",
                f"{{arg}} {pname!r} moves on the {kind} joint {_jn(model, j)!r} with other "
                "joints: give it a free joint alone (held planar) or two slides and a hinge "
                "about the floor's normal",
            )
    vertical = [j for j in planar if int(model.jnt_type[j]) == _SLIDE and _along_normal(data, j)]
    planar = [j for j in planar if j not in vertical]
    slides = [j for j in planar if int(model.jnt_type[j]) == _SLIDE]
    hinges = [j for j in planar if int(model.jnt_type[j]) == _HINGE]
    if len(vertical) > 1 or len(slides) != 2 or len(hinges) != 1:
        raise ArgumentError(
            "platform",
            f"{{arg}} {pname!r} is carried by {len(slides)} slides in the plane, "
            f"{len(vertical)} along its normal and {len(hinges)} hinges from the world down: "
            "the sleigh needs two slides and one hinge (and at most one slide along the "
            "normal, a contact's)",
        )
    hinge = hinges[0]
    if planar[-1] != hinge:
        raise ArgumentError(
            "platform",
            f"{{arg}} {pname!r}: the hinge {_jn(model, hinge)!r} comes before a slide (MuJoCo "
            "applies joints in order): the slides must carry the hinge",
        )
    for b in chain[:-1]:
        if model.body_mass[b] > 0:
            raise ArgumentError(
                "platform",
                f"{{arg}} {pname!r}: body {_bn(model, b)!r} carries only some of the planar "
                f"joints and has mass {float(model.body_mass[b]):.6g}: move its mass to the "
                "platform",
            )
    _check_axes(model, data, pname, slides, hinge)
    return planar, slides, hinge, vertical


def _check_free(model, data, P: int, j: int) -> None:
    """A free joint held planar: the platform level at its reference pose (its z along the
    floor's normal) and gravity, if any, along that normal."""
    pname = _bn(model, P)
    tilt = _angle(data.xmat[P].reshape(3, 3)[:, 2], _NORMAL)
    if tilt > ANGLE_TOL:
        raise ArgumentError(
            "platform",
            f"{{arg}} {pname!r} on the free joint {_jn(model, j)!r} is tilted {_deg(tilt)} off "
            "the floor's plane at its reference pose: level it (the joint is held planar)",
        )
    g = np.asarray(model.opt.gravity, float)
    if np.linalg.norm(g) > 0 and _angle(-g, _NORMAL) > ANGLE_TOL:
        raise ArgumentError(
            "platform",
            f"{{arg}} {pname!r} on the free joint {_jn(model, j)!r}: gravity "
            f"{g.tolist()} is {_deg(_angle(-g, _NORMAL))} off the floor's normal: the motion "
            "is not planar",
        )


def _is_free(model, j: int) -> bool:
    return int(model.jnt_type[j]) == _FREE


def _along_normal(data, j: int) -> bool:
    ax = data.xaxis[j] / np.linalg.norm(data.xaxis[j])
    return min(_angle(ax, _NORMAL), _angle(-ax, _NORMAL)) <= ANGLE_TOL


def _check_axes(model, data, pname: str, slides: list[int], hinge: int) -> None:
    h = data.xaxis[hinge] / np.linalg.norm(data.xaxis[hinge])
    tilt = min(_angle(h, _NORMAL), _angle(-h, _NORMAL))
    if tilt > ANGLE_TOL:
        raise ArgumentError(
            "platform",
            f"{{arg}} {pname!r}: the hinge {_jn(model, hinge)!r} is {_deg(tilt)} off the "
            "floor's normal (the world's z): the motion is not planar",
        )
    axes = [data.xaxis[j] / np.linalg.norm(data.xaxis[j]) for j in slides]
    for j, ax in zip(slides, axes):
        off = abs(math.pi / 2 - _angle(ax, _NORMAL))
        if off > ANGLE_TOL:
            raise ArgumentError(
                "platform",
                f"{{arg}} {pname!r}: the slide {_jn(model, j)!r} is {_deg(off)} out of the "
                "floor's plane: the motion is not planar",
            )
    skew = abs(math.pi / 2 - _angle(*axes))
    if skew > ANGLE_TOL:
        raise ArgumentError(
            "platform",
            f"{{arg}} {pname!r}: the slides {_jn(model, slides[0])!r} and "
            f"{_jn(model, slides[1])!r} are {_deg(skew)} off perpendicular: their damping "
            "would not be isotropic",
        )


def _bodies(model, data, P: int, mj: int, path: str, mass_joint: str) -> tuple:
    """The platform's bodies, the moving mass's, and the mechanism parts counted with them
    (:func:`_mechanism`); any other moving body refused."""
    mb = int(model.jnt_bodyid[mj])
    rigid, jointed = _rigid_subtree(model, P, stop=mb)
    if int(model.body_parentid[mb]) not in rigid or _joints(model, mb) != [mj]:
        raise ArgumentError(
            "mass_joint",
            f"{{arg}} {mass_joint!r} moves body {_bn(model, mb)!r}, which is not carried by "
            f"the platform {_bn(model, P)!r} on that slide alone",
        )
    moving, m_jointed = _rigid_subtree(model, mb, stop=-1)
    parts = []
    k = None
    for group, where in ((jointed, rigid), (m_jointed, moving)):
        for b in group:
            if k is None:  # the slide's direction stands for the lateral axis here
                e = data.xaxis[mj] / np.linalg.norm(data.xaxis[mj])
                k = np.cross(e, _NORMAL)
            kind = _mechanism(model, data, b, k, inside_mass=where is moving)
            names = ", ".join(repr(_jn(model, j)) for j in _joints(model, b))
            if kind is None:
                raise ArgumentError(
                    "path",
                    f"{{arg}} {path!r}: body {_bn(model, b)!r} moves on its own joints "
                    f"({names}, mass {float(model.body_subtreemass[b]):.6g}): the reduced "
                    "model has no place for it",
                )
            sub, _ = _rigid_subtree(model, b, stop=-1)
            where += sub
            parts.append(
                {
                    "part": kind,
                    "body": _bn(model, b),
                    "joint": _jn(model, _joints(model, b)[0]),
                    "mass": float(sum(model.body_mass[x] for x in sub)),
                    "inertia": _inertia_about(model, data, sub, data.subtree_com[b], _NORMAL),
                    "counted": "with the moving mass, on its slide line"
                    if where is moving
                    else "with the platform",
                }
            )
    return rigid, moving, parts


#: What a mechanism part is, by its one joint (:func:`_mechanism`).
#: The mechanism part a knife's wheel is (a kind of :data:`MECHANISM`, not the knife's name).
_WHEEL = "wheel"

MECHANISM = {
    "wheel": "a hinge in the floor's plane through the body's centre of mass, its inertia "
    "about the floor's normal the same at every angle (a knife's wheel)",
    "crank": "a hinge about the floor's normal through the body's centre of mass (a drive's crank)",
    "follower": "a slide along the knife's axis inside the moving mass (a Scotch yoke's pin block)",
}


def _mechanism(model, data, b: int, k, *, inside_mass: bool) -> str | None:
    """The kind of a knife's or a drive's part (:data:`MECHANISM`), or None: one joint,
    nothing moving below it, and a motion that leaves the sleigh's mass distribution in the
    plane as it was."""
    js = _joints(model, b)
    sub, below = _rigid_subtree(model, b, stop=-1)
    if len(js) != 1 or below:
        return None
    j, t = js[0], int(model.jnt_type[js[0]])
    ax = data.xaxis[j] / np.linalg.norm(data.xaxis[j])
    if t == _SLIDE:
        along = min(_angle(ax, k), _angle(-ax, k)) <= ANGLE_TOL
        return "follower" if inside_mass and along else None
    if t != _HINGE or inside_mass:
        return None
    com, anchor = data.subtree_com[b], data.xanchor[j]
    r = com - anchor
    off = float(np.linalg.norm(r - np.dot(r, ax) * ax))
    if off > LENGTH_TOL * max(1.0, float(np.linalg.norm(r))):
        return None
    if _along_normal(data, j):
        return "crank"
    if abs(math.pi / 2 - _angle(ax, _NORMAL)) > ANGLE_TOL:
        return None
    # a wheel: its subtree's inertia about its centre, isotropic across the axle
    I = np.zeros((3, 3))
    for x in sub:
        R = data.ximat[x].reshape(3, 3)
        d = data.xipos[x] - com
        I += R @ np.diag(model.body_inertia[x]) @ R.T
        I += model.body_mass[x] * (np.dot(d, d) * np.eye(3) - np.outer(d, d))
    u = np.cross(ax, _NORMAL)
    u /= np.linalg.norm(u)
    a_, b_, c_ = float(_NORMAL @ I @ _NORMAL), float(u @ I @ u), float(u @ I @ _NORMAL)
    if abs(a_ - b_) > 1e-12 * max(1.0, a_) or abs(c_) > 1e-12 * max(1.0, a_):
        return None
    return "wheel"


def _knife_axis(data, site: int, knife_site: str, knife_axis) -> np.ndarray:
    try:
        v = np.asarray(knife_axis, dtype=float).reshape(3)
    except (TypeError, ValueError):
        raise ArgumentError(
            "knife_axis", f"{{arg}} must be 3 numbers, got {knife_axis!r}"
        ) from None
    if not (np.isfinite(v).all() and np.linalg.norm(v) > 0):
        raise ArgumentError(
            "knife_axis", f"{{arg}} must be a nonzero direction, got {knife_axis!r}"
        )
    k = data.site_xmat[site].reshape(3, 3) @ (v / np.linalg.norm(v))
    off = abs(math.pi / 2 - _angle(k, _NORMAL))
    if off > ANGLE_TOL:
        raise ArgumentError(
            "knife_axis",
            f"{{arg}}: the knife's axis at site {knife_site!r} is {_deg(off)} out of the "
            "floor's plane",
        )
    return k


def _check_perpendicular(data, mj: int, k, mass_joint: str) -> None:
    e = data.xaxis[mj] / np.linalg.norm(data.xaxis[mj])
    off = abs(math.pi / 2 - _angle(e, k))
    if off > ANGLE_TOL:
        raise ArgumentError(
            "mass_joint",
            f"{{arg}} {mass_joint!r} is {_deg(off)} off perpendicular to the knife's axis",
        )


def _check_on_axis(model, P, mass_joint, path, R, k, platform, moving, size) -> None:
    (mp, C), (m, X) = platform, moving
    if m <= 0 or mp <= 0:
        raise ArgumentError(
            "path",
            f"{{arg}} {path!r}: the platform's mass is {mp:.6g} and the moving mass's "
            f"{m:.6g}: both must be > 0",
        )
    n = np.cross(_NORMAL, k)  # the lateral axis eta
    lat = float(np.dot(C - R, n))
    if abs(lat) > LENGTH_TOL * size:
        raise ArgumentError(
            "platform",
            f"{{arg}} {_bn(model, P)!r}: its centre of mass is {lat:.6g} off the knife's axis",
        )
    lat = float(np.dot(X - R, n))
    if abs(lat) > LENGTH_TOL * size:
        raise ArgumentError(
            "mass_joint",
            f"{{arg}} {mass_joint!r}: the moving mass at the slide's zero is {lat:.6g} off "
            "the knife's axis",
        )


def _check_limits(model, planar, mj: int, eps: float, path: str) -> None:
    """The planar joints unlimited; the mass's slide, where limited, free over the drive's
    ``[-eps, eps]``."""
    for j in planar:
        if model.jnt_limited[j]:
            lo, hi = model.jnt_range[j]
            raise ArgumentError(
                "path",
                f"{{arg}} {path!r}: joint {_jn(model, j)!r} is limited to [{lo:.6g}, {hi:.6g}]: "
                "the sleigh's planar motion has no limits",
            )
    if model.jnt_limited[mj]:
        lo, hi = (float(x) for x in model.jnt_range[mj])
        if not (lo <= -eps and eps <= hi):
            raise ArgumentError(
                "eps",
                f"{{arg}} {eps:.6g}: the slide {_jn(model, mj)!r} is limited to "
                f"[{lo:.6g}, {hi:.6g}], which does not hold the drive's [-eps, eps]",
            )


def _damping(model, data, P, joints, R, size, names) -> tuple[float, float]:
    """The slides' damping ``c1`` (equal, acting at R) and the hinge's ``c3``; no other
    joint term the reduced model lacks."""
    planar, slides, hinge, mj = joints
    (model_path, knife_site), pname = names, _bn(model, P)
    free = _is_free(model, hinge)
    for j in [*planar, mj]:
        n = 6 if _is_free(model, j) else 1
        for d in range(int(model.jnt_dofadr[j]), int(model.jnt_dofadr[j]) + n):
            for what, v in (
                ("stiffness", float(model.jnt_stiffness[j])),
                ("armature", float(model.dof_armature[d])),
                ("frictionloss", float(model.dof_frictionloss[d])),
                ("damping", float(model.dof_damping[d]) if j == mj else 0.0),
            ):
                if v != 0.0:
                    raise ArgumentError(
                        "path",
                        f"{{arg}} {model_path!r}: joint {_jn(model, j)!r} has {what} {v:.6g}: "
                        "the reduced model has no term for it",
                    )
    if free:  # its translations' damping acts at the body's origin, its yaw's about it
        d0 = int(model.jnt_dofadr[hinge])
        c1s = [float(model.dof_damping[d0]), float(model.dof_damping[d0 + 1])]
        c3 = float(model.dof_damping[d0 + 5])
        anchor = data.xpos[P]
    else:
        c1s = [float(model.dof_damping[int(model.jnt_dofadr[j])]) for j in slides]
        c3 = float(model.dof_damping[int(model.jnt_dofadr[hinge])])
        anchor = data.xanchor[hinge]
    if c1s[0] != c1s[1]:
        raise ArgumentError(
            "platform",
            f"{{arg}} {pname!r}: the slides' damping differs ({_jn(model, slides[0])!r} {c1s[0]:.6g}, "
            f"{_jn(model, slides[1])!r} {c1s[1]:.6g}): the paper's friction at R is isotropic",
        )
    miss = float(np.linalg.norm((anchor - R) - np.dot(anchor - R, _NORMAL) * _NORMAL))
    if c1s[0] != 0.0 and miss > LENGTH_TOL * size:
        where = (
            f"the origin of the free joint {_jn(model, hinge)!r}'s body"
            if free
            else f"the hinge {_jn(model, hinge)!r}"
        )
        raise ArgumentError(
            "platform",
            f"{{arg}} {pname!r}: the slides' damping acts at {where}, {miss:.6g} from the "
            f"knife site {knife_site!r}: put {'the body origin' if free else 'the hinge'} at R",
        )
    return c1s[0], c3


def _rotation(data, body: int) -> np.ndarray:
    return data.xmat[body].reshape(3, 3)


def exact_model(u: UserSleigh, *, steps_per_period: int = 400):
    """The user's model with the project's exact knife and drive: a :class:`.ideal.SleighModel`
    that :class:`.ideal.SleighSim` and :func:`.crossval.simulate_fullbody` run
    (:func:`user_model` with ``knife="exact", drive="exact"``).

    Parameters
    ----------
    u : UserSleigh
        :func:`from_mjcf`'s reading of the model.
    steps_per_period : int, keyword-only
        RK4 steps a period of the drive.

    Returns
    -------
    SleighModel
        At ``u.params``.
    """
    return user_model(u, knife="exact", drive="exact", steps_per_period=steps_per_period)


def check_drive(drive: str) -> str | None:
    """The actuator ``drive`` names (``"actuator:NAME"``), None for ``"exact"``.

    Parameters
    ----------
    drive : str

    Returns
    -------
    str or None

    Raises
    ------
    ArgumentError
        Naming ``drive`` for any other value.
    """
    if drive == "exact":
        return None
    if isinstance(drive, str) and drive.startswith("actuator:") and drive[9:].strip():
        return drive[9:]
    raise ArgumentError(
        "drive",
        f"{{arg}} must be exact or actuator:NAME (the model's actuator on the mass's slide), "
        f"got {drive!r}",
    )


def check_knife(knife: str) -> str:
    """``knife`` checked: one of :data:`KNIVES`.

    Parameters
    ----------
    knife : str

    Returns
    -------
    str

    Raises
    ------
    ArgumentError
        Naming ``knife``.
    """
    if knife not in KNIVES:
        raise ArgumentError("knife", f"{{arg}} must be one of {', '.join(KNIVES)}, got {knife!r}")
    return knife


def user_model(
    u: UserSleigh, *, knife: str = "exact", drive: str = "exact", steps_per_period: int = 400
):
    """The user's model made ready to run against eq 12, with the project's exact knife or
    the model's own, and the exact drive or the model's own servo.

    The user's spec (not their file) is edited into the reference model's form, in the
    paper's units: every body's mass and inertia over ``M`` (their own distribution, as
    compiled), the slides' and the hinge's damping over ``M*omega``, time in ``1/omega``;
    the sleigh placed with R at the origin and the knife along the world's x at ``qpos0``
    (eqs 7-12 do not depend on the position or the heading), its two slides along the
    world's x and y and its hinge at R (the same motions); the joints, bodies and site
    named as the reference's (``x``, ``y``, ``phi``, ``eta``, ``platform``, ``mass``,
    ``knife``); keyframes, sensors and custom numerics taken out.

    * ``knife="exact"``: the mechanism's joints and a contact's vertical slide welded (they
      are counted as rigid, :data:`MECHANISM`), the user's other actuators, equalities,
      contacts and gravity taken out, and the velocity-equality knife at R added, through
      the compiled callback of ``models/sleigh.xml``.
    * ``knife="model"``: the model's own knife kept (its contacts, a wheel's hinge and a
      contact's vertical slide, a damper actuator, equalities, gravity, its integrator and
      solver options), its physics scaled to the paper's units (:func:`_scale_own`): a
      time constant times ``omega``, a force over ``M*omega**2``, a damping over
      ``M*omega``; a drive's crank and follower welded as above.
    * ``drive="exact"``: ``eta = eps*sin(tau)`` by the callback (with the model's own knife
      only where it is a lateral damper at R, under an implicit integrator:
      :func:`.ideal._damper_drive`, as ``models/sleigh_damper.xml``).
    * ``drive="actuator:NAME"``: the model's own actuator on the mass's slide, given
      ``ctrl = eps*sin(tau)`` by the callback, so that its lag shows; with the exact knife
      the multiplier counts the servo's force.

    Parameters
    ----------
    u : UserSleigh
        :func:`from_mjcf`'s reading of the model.
    knife : str, keyword-only
        :data:`KNIVES`.
    drive : str, keyword-only
        ``"exact"`` or ``"actuator:NAME"``.
    steps_per_period : int, keyword-only
        Steps a period of the drive (the timestep ``2*pi/steps_per_period``).

    Returns
    -------
    SleighModel or UserKnifeModel
        At ``u.params``: a :class:`.ideal.SleighModel` for the exact knife and for the
        own damper with the exact drive, else a :class:`UserKnifeModel`.

    Raises
    ------
    ArgumentError
        Naming ``knife`` or ``drive`` where the model cannot run so (the element and why).
    """
    from .ideal import SleighModel

    own = check_knife(knife) == "model"
    servo = check_drive(drive)
    spec = mujoco.MjSpec.from_file(u.path)
    model = spec.compile()  # the user's model as compiled, and the spec elements' ids
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    if servo is not None:
        _check_servo(model, u, servo, own=own)
    if own:
        _check_own(spec, model, u, servo)
    frame = _placed(spec, model, data, u)
    _scaled_inertia(spec, model, u.units["mass"])
    # a pin block welded where it is counted: on the moving mass's slide line
    mb = model.body(u.parts["mass_body"]).id
    for part in u.parts["mechanism"]:
        if part["part"] == "follower":
            b = model.body(part["body"]).id
            d = float(np.dot(data.xipos[b] - data.xipos[mb], u.knife_axis))
            parent = int(model.body_parentid[b])
            body = spec.body(part["body"])
            body.pos = body.pos - d * (_rotation(data, parent).T @ u.knife_axis)
    kept = _knife_joints(u) if own else set()
    _joints_as_reference(spec, model, u, frame, kept, own=own)
    if own:
        _scale_own(spec, u, kept)
    elif servo is not None:
        _scale_actuator(spec.actuator(servo), u.units["mass"], 1.0 / u.units["time"])
    k = _reference_parts(spec, model, u, frame, own=own, servo=servo)
    ctrl0 = {
        model.actuator(i).name: float(c)
        for i, c in enumerate(_ctrl0(model))
        if model.actuator(i).name
    }
    if not own:
        return SleighModel(
            u.params, steps_per_period=steps_per_period, spec=spec, servo=servo is not None
        )
    if servo is None:
        return SleighModel(u.params, steps_per_period=steps_per_period, spec=spec, knife_k=k)
    return UserKnifeModel(u.params, spec, steps_per_period=steps_per_period, ctrl0=ctrl0)


def _knife_joints(u: UserSleigh) -> set:
    """The joints of the model's own knife: a contact's vertical slide, a wheel's hinge."""
    out = {p["joint"] for p in u.parts["mechanism"] if p["part"] == _WHEEL}
    if u.parts["vertical_slide"]:
        out.add(u.parts["vertical_slide"])
    return out


_DYN_OK = {int(mujoco.mjtDyn.mjDYN_NONE), int(mujoco.mjtDyn.mjDYN_FILTER)}
_DYN_OK.add(int(mujoco.mjtDyn.mjDYN_FILTEREXACT))
_GAIN_OK = {int(mujoco.mjtGain.mjGAIN_FIXED), int(mujoco.mjtGain.mjGAIN_AFFINE)}
_BIAS_OK = {int(mujoco.mjtBias.mjBIAS_NONE), int(mujoco.mjtBias.mjBIAS_AFFINE)}


def _on_mass_joint(model, a: int, u: UserSleigh) -> bool:
    return int(model.actuator_trntype[a]) == int(mujoco.mjtTrn.mjTRN_JOINT) and int(
        model.actuator_trnid[a, 0]
    ) == int(model.joint(u.parts["mass_joint"]).id)


def _check_servo(model, u: UserSleigh, name: str, *, own: bool) -> None:
    """Refuse a drive actuator the run cannot give ``ctrl = eps*sin(tau)`` to."""
    names = [model.actuator(i).name for i in range(model.nu)]
    if name not in names:
        raise ArgumentError(
            "drive",
            f"{{arg}} actuator:{name}: {u.path} has no actuator {name!r} (its actuators: "
            f"{', '.join(repr(n) for n in names) or 'none'})",
        )
    a = names.index(name)
    mj = u.parts["mass_joint"]
    if not _on_mass_joint(model, a, u):
        raise ArgumentError(
            "drive",
            f"{{arg}} actuator:{name}: it does not act on the mass's slide {mj!r} alone (a "
            "joint transmission on that slide is needed)",
        )
    dyn, gain, bias = (
        int(model.actuator_dyntype[a]),
        int(model.actuator_gaintype[a]),
        int(model.actuator_biastype[a]),
    )
    exact_ok = dyn == int(mujoco.mjtDyn.mjDYN_NONE) and gain == _GAIN_FIXED and bias in _BIAS_OK
    if not own and not exact_ok:
        raise ArgumentError(
            ("drive", "knife"),
            f"{{arg0}} actuator:{name}: with {{arg1}} exact the servo must have a fixed gain, "
            "an affine or no bias and no activation dynamics (the knife's multiplier counts "
            "its force); use {arg1} model",
        )
    eps = u.params.eps
    if model.actuator_ctrllimited[a]:
        lo, hi = model.actuator_ctrlrange[a]
        if not (lo <= -eps and eps <= hi):
            raise ArgumentError(
                "drive",
                f"{{arg}} actuator:{name}: its ctrlrange [{lo:g}, {hi:g}] does not hold the "
                f"drive's +-eps = +-{eps:g}",
            )


_GAIN_FIXED = int(mujoco.mjtGain.mjGAIN_FIXED)


def _check_own(spec, model, u: UserSleigh, servo: str | None) -> None:
    """Refuse what ``knife="model"`` cannot carry to the paper's units or run, naming it."""
    o = model.opt
    for name, v in (("density", o.density), ("viscosity", o.viscosity)):
        if v:
            raise ArgumentError(
                "knife",
                f"{{arg}} model: option {name} = {v:g} in {u.path}; the reduced model has no "
                "fluid forces (set it to 0)",
            )
    if np.any(o.wind):
        raise ArgumentError(
            "knife",
            f"{{arg}} model: option wind in {u.path}; the reduced model has no fluid forces",
        )
    if model.ntendon:
        raise ArgumentError(
            "knife",
            f"{{arg}} model: {u.path} has {model.ntendon} tendons; the knife model has no term "
            "for them (take them out)",
        )
    for a in range(model.nu):
        name = model.actuator(a).name or f"#{a}"
        if _on_mass_joint(model, a, u) and model.actuator(a).name != servo:
            continue  # the user's drive, not used here (taken out)
        bad = (
            int(model.actuator_dyntype[a]) not in _DYN_OK
            or int(model.actuator_gaintype[a]) not in _GAIN_OK
            or int(model.actuator_biastype[a]) not in _BIAS_OK
        )
        sa = list(spec.actuators)[a]
        extra = sa is not None and (
            sa.delay or np.any(sa.damping[1:]) or np.any(sa.velrange) or np.any(sa.ffrange)
        )
        if bad or extra:
            raise ArgumentError(
                "knife",
                f"{{arg}} model: actuator {name!r} has dynamics, a gain or a bias that cannot "
                "be carried to the paper's units (fixed or affine gain and bias, no or filter "
                "dynamics, no delay are)",
            )
    if servo is None and not _one_damper(model, u):
        raise ArgumentError(
            ("drive", "knife"),
            "{arg0} exact with {arg1} model needs the knife to be one lateral damper "
            "actuator at R (a site transmission at the knife's site, a force across the "
            "knife, -c times its velocity at the first keyframe's control) under an "
            "implicit integrator: a contact's "
            "force is known only after MuJoCo's constraint solver, after the drive is "
            "computed; give {arg0} actuator:NAME",
        )


def _one_damper(model, u: UserSleigh) -> bool:
    """The model's actuators (less its drives) are one lateral damper at R, under an
    implicit integrator."""
    acts = [a for a in range(model.nu) if not _on_mass_joint(model, a, u)]
    return (
        len(acts) == 1
        and model.opt.integrator
        in (mujoco.mjtIntegrator.mjINT_IMPLICIT, mujoco.mjtIntegrator.mjINT_IMPLICITFAST)
        and _lateral_damper(model, u, acts[0])
    )


def _the_damper(model, u: UserSleigh) -> int | None:
    """The one lateral damper at R among the model's knife actuators (None: none, or more)."""
    acts = [
        a
        for a in range(model.nu)
        if not _on_mass_joint(model, a, u) and _lateral_damper(model, u, a)
    ]
    return acts[0] if len(acts) == 1 else None


def _lateral_damper(model, u: UserSleigh, a: int) -> bool:
    """Actuator ``a`` is a damper at R across the knife (:func:`_damping_of`)."""
    if (
        int(model.actuator_trntype[a]) != int(mujoco.mjtTrn.mjTRN_SITE)
        or _damping_of(model, a) <= 0
    ):
        return False
    site = model.site(u.parts["knife_site"]).id
    if int(model.actuator_trnid[a, 0]) != site or int(model.actuator_trnid[a, 1]) != -1:
        return False
    g = model.actuator_gear[a]
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    f = data.site_xmat[site].reshape(3, 3) @ g[:3]  # the force's direction in the world
    lateral = np.cross(_NORMAL, u.knife_axis)
    n = float(np.linalg.norm(f))
    return (
        n > 0
        and not np.any(g[3:])
        and _angle(f / n, lateral if f @ lateral > 0 else -lateral) <= 1e-6
        and int(model.actuator_dyntype[a]) == int(mujoco.mjtDyn.mjDYN_NONE)
    )


def _ctrl0(model) -> np.ndarray:
    """The controls the model's own knife holds: its first keyframe's (zero without one)."""
    return model.key_ctrl[0].copy() if model.nkey else np.zeros(model.nu)


def _damping_of(model, a: int) -> float:
    """The damping ``c`` of actuator ``a`` as a pure damper, ``force = -c*velocity`` at its
    control :func:`_ctrl0` (a bias ``(0, 0, -c)`` with no gain at that control, or MuJoCo's
    ``damper``: an affine gain ``(0, 0, -c/ctrl)`` with no bias), times ``|gear|**2``; 0 where
    it is none of these."""
    ctrl = float(_ctrl0(model)[a])
    g, b = model.actuator_gainprm[a], model.actuator_biasprm[a]
    gt, bt = int(model.actuator_gaintype[a]), int(model.actuator_biastype[a])
    gear2 = float(np.dot(model.actuator_gear[a, :3], model.actuator_gear[a, :3]))
    affine_bias = bt == int(mujoco.mjtBias.mjBIAS_AFFINE)
    if (
        affine_bias
        and b[0] == 0
        and b[1] == 0
        and b[2] < 0
        and (g[0] * ctrl == 0 or gt != _GAIN_FIXED)
    ):
        if gt == _GAIN_FIXED or not np.any(g[:3]):
            return -float(b[2]) * gear2
    if bt == int(mujoco.mjtBias.mjBIAS_NONE) and gt == int(mujoco.mjtGain.mjGAIN_AFFINE):
        if g[0] == 0 and g[1] == 0 and g[2] * ctrl < 0:
            return -float(g[2]) * ctrl * gear2
    return 0.0


def _scale_solref(ref, omega: float) -> list:
    """A ``solref`` in the paper's time: ``(timeconst*omega, dampratio)``, or the direct
    form's ``(-stiffness/omega**2, -damping/omega)``."""
    r0, r1 = float(ref[0]), float(ref[1])
    return [r0 * omega, r1] if r0 > 0 else [r0 / omega**2, r1 / omega]


def _scale_own(spec, u: UserSleigh, kept: set) -> None:
    """The model's own knife in the paper's units (length kept): a time constant times
    ``omega``, a force over ``M*omega**2``, a damping over ``M*omega``, an inertia over
    ``M``, gravity over ``omega**2``."""
    M, om = u.units["mass"], 1.0 / u.units["time"]
    Fs = M * om**2
    spec.option.gravity = np.asarray(spec.option.gravity) / om**2
    spec.option.o_solref = _scale_solref(spec.option.o_solref, om)
    for g in spec.geoms:
        g.solref = _scale_solref(g.solref, om)
    for p in spec.pairs:
        p.solref = _scale_solref(p.solref, om)
        p.solreffriction = _scale_solref(p.solreffriction, om)
    for e in spec.equalities:
        e.solref = _scale_solref(e.solref, om)
    for j in spec.joints:
        if j.name in kept:
            j.damping = [j.damping[0] / (M * om), 0.0, 0.0]
            j.armature, j.frictionloss = j.armature / M, j.frictionloss / Fs
            j.stiffness = [j.stiffness[0] / Fs, 0.0, 0.0]
            j.solref_limit = _scale_solref(j.solref_limit, om)
            j.solref_friction = _scale_solref(j.solref_friction, om)
    for a in spec.actuators:
        _scale_actuator(a, M, om)


def _scale_actuator(a, M: float, om: float) -> None:
    """An actuator in the paper's units: its force over ``M*omega**2`` (its control, a
    length or nothing, kept), a velocity term over ``M*omega``, a filter's time times
    ``omega``."""
    Fs = M * om**2
    scale = np.array([1 / Fs, 1 / Fs, 1 / (M * om)] + [1.0] * 7)
    a.gainprm = np.asarray(a.gainprm) * scale
    a.biasprm = np.asarray(a.biasprm) * scale
    a.forcerange = np.asarray(a.forcerange) / Fs
    a.damping = [a.damping[0] / (M * om), 0.0, 0.0]
    a.armature = a.armature / M
    if int(a.dyntype) != int(mujoco.mjtDyn.mjDYN_NONE):
        a.dynprm = [a.dynprm[0] * om, *list(a.dynprm)[1:]]


def _placed(spec, model, data, u: UserSleigh) -> tuple[dict, dict]:
    """Move the top bodies so that R is over the origin (at its height) and the knife along
    the world's x; each body's rotation and its origin from R in that frame at ``qpos0``."""
    k = u.knife_axis
    turn = math.atan2(k[1], k[0])
    c, s = math.cos(-turn), math.sin(-turn)
    Rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    world = {b.id: Rz @ _rotation(data, b.id) for b in spec.bodies if b.id > 0}
    origin = {b.id: Rz @ (data.xpos[b.id] - u.knife_point) for b in spec.bodies if b.id > 0}
    for b in spec.bodies:
        if b.id > 0 and model.body_parentid[b.id] == 0:
            q = np.zeros(4)
            mujoco.mju_mat2Quat(q, world[b.id].ravel())
            # R over the origin in the plane, its height kept (the floor's stays)
            b.pos, b.quat = origin[b.id] + float(u.knife_point @ _NORMAL) * _NORMAL, q
            # the quaternion, not an euler, axisangle or xyaxes written in the file
            b.alt.type = mujoco.mjtOrientation.mjORIENTATION_QUAT
    return world, origin


def _scaled_inertia(spec, model, M: float) -> None:
    """Every body's mass and inertia as compiled, over ``M``; the geoms massless."""
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    for b in spec.bodies:
        if b.id <= 0:
            continue
        b.explicitinertial = True
        b.mass = float(model.body_mass[b.id]) / M
        b.ipos, b.iquat = model.body_ipos[b.id].copy(), model.body_iquat[b.id].copy()
        b.inertia = model.body_inertia[b.id] / M
        b.fullinertia = [math.nan] * 6


def _free_as_planar(spec, model, u: UserSleigh, frame, kept) -> None:
    """The platform's free joint held planar: replaced by the slides ``x``, ``y`` along
    the world's axes and the hinge ``phi`` about the normal at R, with its damping over
    ``M*omega``; with the model's own knife (``kept`` not None) and gravity, a slide
    ``user_z`` along the normal under them (its damping along z, scaled with the knife's
    joints), so that a contact carries the load."""
    world, origin = frame
    name = u.parts["free"]
    jid = model.joint(name).id
    P = int(model.jnt_bodyid[jid])
    body = spec.body(_bn(model, P))
    d0 = int(model.jnt_dofadr[jid])
    damp = model.dof_damping[d0 : d0 + 6] / (u.units["mass"] / u.units["time"])
    spec.delete(spec.joint(name))
    Rt = world[P].T
    new = []
    if kept is not None and np.any(model.opt.gravity):
        new.append(("user_z", mujoco.mjtJoint.mjJNT_SLIDE, _NORMAL, model.dof_damping[d0 + 2]))
        kept.add("user_z")
    new += [
        ("x", mujoco.mjtJoint.mjJNT_SLIDE, np.eye(3)[0], damp[0]),
        ("y", mujoco.mjtJoint.mjJNT_SLIDE, np.eye(3)[1], damp[1]),
        ("phi", mujoco.mjtJoint.mjJNT_HINGE, _NORMAL, damp[5]),
    ]
    for jn, kind, axis, c in new:
        j = body.add_joint(name=jn, type=kind, axis=Rt @ axis)
        j.damping = [float(c), 0.0, 0.0]
        if kind == mujoco.mjtJoint.mjJNT_HINGE:
            j.pos = Rt @ -origin[P]


def _joints_as_reference(spec, model, u: UserSleigh, frame, kept: set, *, own: bool) -> None:
    """The sleigh's joints renamed and set as the reference's (slides along x and y, the
    hinge at R about z, the mass's slide along y, damping over ``M*omega``); the rest
    welded, but for ``kept`` (the model's own knife's: renamed ``user_*`` where they
    have a reference joint's name)."""
    world, origin = frame
    names, unit = u.parts, u.units["mass"] / u.units["time"]
    free = names.get("free")
    for j in list(spec.joints):
        if j.name in kept:
            if j.name in ("x", "y", "phi", "eta"):
                j.name = f"user_{j.name}"
        elif j.name != free and j.name not in {
            *names["slides"],
            names["hinge"],
            names["mass_joint"],
        }:
            spec.delete(j)
    if free:
        _free_as_planar(spec, model, u, frame, kept if own else None)
    jid = {j.name: j for j in spec.joints}

    def body_of(name):
        return int(model.jnt_bodyid[model.joint(name).id])

    if not free:
        for target, name, axis in zip(("x", "y"), names["slides"], np.eye(3)[:2]):
            j = jid[name]
            j.axis, j.name = world[body_of(name)].T @ axis, target
            j.damping = [j.damping[0] / unit, 0.0, 0.0]
        hj, hb = jid[names["hinge"]], body_of(names["hinge"])
        hj.axis, hj.pos = world[hb].T @ _NORMAL, world[hb].T @ -origin[hb]
        hj.name, hj.damping = "phi", [hj.damping[0] / unit, 0.0, 0.0]
    ej = jid[names["mass_joint"]]
    ej.axis = world[body_of(names["mass_joint"])].T @ np.eye(3)[1]
    ej.name, ej.damping = "eta", [0.0, 0.0, 0.0]


def _reference_parts(spec, model, u: UserSleigh, frame, *, own: bool, servo: str | None):
    """Bodies named as the reference's, its site, actuators and the callback's numeric; the
    user's keyframes, sensors and numerics out, and for the exact knife their actuators,
    equalities, contacts and gravity.  Returns the own damper's scaled ``k`` where the
    model's own knife has one (else None)."""
    world, origin = frame
    _renamed(spec, u)
    ours = _pruned(spec, model, u, own=own, servo=servo)
    pid = int(model.body(u.parts["platform"]).id)  # (the spec's ids go with its edits)
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, world[pid].T.ravel())
    spec.body("platform").add_site(name="knife", pos=world[pid].T @ -origin[pid], quat=q)
    spec.add_numeric(name="sleigh_constraint", size=20 if servo is not None else 12)
    k = _knife_actuator(spec, model, u, ours, own=own, servo=servo)
    if servo is None:
        drive = spec.add_actuator(name="drive", target="eta")
        drive.trntype = mujoco.mjtTrn.mjTRN_JOINT
        drive.ctrllimited, drive.forcelimited = 0, 0
    else:
        sa = ours["drive"]
        sa.name, sa.target = "drive", "eta"
    nv = int(model.nv)
    spec.nuserdata = max(12 * nv, nv * nv + 5 * nv)
    if not own:
        spec.option.gravity = [0.0, 0.0, 0.0]
        spec.option.integrator = mujoco.mjtIntegrator.mjINT_RK4
        spec.option.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    return k


def _renamed(spec, u: UserSleigh) -> None:
    """The platform and the moving mass named ``platform`` and ``mass``, the user's bodies
    and site of the reference's names renamed ``user_*``."""
    plat, mass = spec.body(u.parts["platform"]), spec.body(u.parts["mass_body"])
    for b in spec.bodies:
        if b.name in ("platform", "mass") and b.name not in (
            u.parts["platform"],
            u.parts["mass_body"],
        ):
            b.name = f"user_{b.name}"
    plat.name, mass.name = "platform", "mass"
    for site in spec.sites:
        if site.name == "knife":
            site.name = "user_knife"


def _pruned(spec, model, u: UserSleigh, *, own: bool, servo: str | None) -> dict:
    """The user's keyframes, sensors, numerics, tendons and the actuators not kept taken
    out (for the exact knife their equalities and contact pairs too); the kept actuators by
    the names they will have (:func:`_own_actuators`), the user's of the reference's
    names renamed ``user_*``."""
    gone = [*spec.keys, *spec.numerics, *spec.sensors, *spec.tendons]
    if not own:
        gone += [*spec.equalities, *spec.pairs, *spec.excludes]
    index = _own_actuators(spec, model, u, own=own, servo=servo)
    acts = list(spec.actuators)  # in the compiled model's order (the spec's ids go with edits)
    gone += [a for i, a in enumerate(acts) if i not in set(index.values())]
    ours = {name: acts[i] for name, i in index.items()}
    for el in gone:
        spec.delete(el)
    for a in spec.actuators:
        if a.name in ("knife", "drive") and ours.get(a.name) is None:
            a.name = f"user_{a.name}"
        if a.trntype == mujoco.mjtTrn.mjTRN_SITE and a.target == "knife":
            a.target = "user_knife"
    return ours


def _knife_actuator(spec, model, u: UserSleigh, ours: dict, *, own: bool, servo) -> float | None:
    """The exact knife's actuator ``knife`` at the reference's site; or the model's own
    lateral damper moved onto that site as ``knife`` (the same force, read on the step's
    axis by :func:`.knives.damper_force`), its damping in the paper's units returned."""
    if not own:
        knife = spec.add_actuator(name="knife", target="knife")
        knife.trntype, knife.gear = mujoco.mjtTrn.mjTRN_SITE, [0, 1, 0, 0, 0, 0]
        knife.ctrllimited, knife.forcelimited = 0, 0
        return None
    a = _the_damper(model, u)
    if a is None:
        return None
    k = _damping_of(model, a) / (u.units["mass"] / u.units["time"])
    damper = ours["knife"] if servo is None else ours[model.actuator(a).name or f"user_actuator{a}"]
    damper.name, damper.target = "knife", "knife"
    damper.gear = [0, 1, 0, 0, 0, 0]
    damper.gaintype, damper.gainprm = mujoco.mjtGain.mjGAIN_FIXED, [k] + [0.0] * 9
    damper.biastype, damper.biasprm = mujoco.mjtBias.mjBIAS_AFFINE, [0, 0, -k] + [0.0] * 7
    damper.ctrllimited, damper.forcelimited = 0, 0
    damper.damping, damper.armature = [0.0, 0.0, 0.0], 0.0
    return k


def _own_actuators(spec, model, u: UserSleigh, *, own: bool, servo: str | None) -> dict:
    """The user's actuators kept, by the name they will have (``drive``: the servo;
    ``knife``: the own damper where the drive is exact; the own knife's others under their
    names), to their index."""
    out: dict = {}
    for i in range(model.nu):
        name = model.actuator(i).name
        if servo is not None and name == servo:
            out["drive"] = i
        elif own and not _on_mass_joint(model, i, u):
            out["knife" if servo is None else name or f"user_actuator{i}"] = i
    return out


class UserKnifeModel:
    """A user's model with its own knife, its own servo driving ``eta``
    (:func:`user_model`'s ``knife="model"``, ``drive="actuator:NAME"``), compiled; the
    callback only gives the servo ``ctrl = eps*sin(tau)``.

    Parameters
    ----------
    params : SleighParams
    spec : mujoco.MjSpec
        In the reference's form (:func:`user_model`), its servo named ``drive``.
    steps_per_period : int, keyword-only
        Steps a period of the model's own integrator.
    ctrl0 : dict, optional, keyword-only
        The own knife's actuators' controls, held through the run (by name: the model's
        first keyframe's, :func:`user_model`).

    Attributes
    ----------
    model : mujoco.MjModel
    params : SleighParams
    steps_per_period : int
    settings : dict
        ``steps_per_period``.
    """

    def __init__(
        self, params: SleighParams, spec, *, steps_per_period: int, ctrl0: dict | None = None
    ):
        from . import ideal

        if int(steps_per_period) != steps_per_period or steps_per_period < 8:
            raise ArgumentError(
                "steps_per_period", f"{{arg}} must be an integer >= 8, got {steps_per_period!r}"
            )
        ideal.check_params(params)
        self.params, self.spec = params, spec
        self.steps_per_period = int(steps_per_period)
        self.settings = {"steps_per_period": self.steps_per_period}
        spec.option.timestep = 2 * math.pi / self.steps_per_period
        try:
            self.model = m = spec.compile()
        except ValueError as e:
            first = (str(e).strip().splitlines() or [""])[0]
            raise ArgumentError(
                "knife", f"{{arg}} model: the edited model does not compile: {first}"
            ) from None
        self.ids = {"drive": m.actuator("drive").id}
        if mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, "knife") >= 0:
            self.ids["knife"] = m.actuator("knife").id
        # the own knife's controls, held (its first keyframe's), by the names kept
        self.ctrl0 = np.zeros(m.nu)
        for name, v in (ctrl0 or {}).items():
            i = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, name)
            if i >= 0 and i != self.ids["drive"]:
                self.ctrl0[i] = v
        c = ideal.control_constants(m, self.ids["drive"], params.eps)
        a = m.numeric_adr[m.numeric("sleigh_constraint").id]
        m.numeric_data[a : a + c.size] = c
        self.constrained = True
        ideal.install_constraint()


class UserKnifeSim(Simulation):
    """A user's own knife with their own servo on ``eta``: one simulation of a
    :class:`UserKnifeModel`.

    The start sets the platform by eq 8 (:meth:`set_state`), a wheel spinning so that its
    lowest point (on the floor's plane) does not slide along the knife, and a contact's
    vertical slide at the model's reference position.  ``contact()`` reads the knife's
    lateral force as the constraint and actuator forces on the world-frame slides ``x``,
    ``y`` (the floor, a damper; the servo acts on ``eta`` alone).

    Parameters
    ----------
    model : UserKnifeModel
    p0, q0 : float, keyword-only
        The start at ``tau = 0``.
    """

    knife = "model"
    drive = "actuator"
    physical = True
    advice = "raise --steps-per-period or soften the model's knife"
    ignore = (mujoco.mjtWarning.mjWARN_CONTACTFULL,)

    def __init__(self, model: UserKnifeModel, *, p0: float = 0.0, q0: float = 0.0):
        super().__init__(model)
        m = self.model
        # a contact knife: contacts on, and a pair or a world geom that collides
        self.contact_knife = not (
            m.opt.disableflags & int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
        ) and bool(
            m.npair
            or any(
                m.geom_contype[g] or m.geom_conaffinity[g]
                for g in range(m.ngeom)
                if m.geom_bodyid[g] == 0
            )
        )
        self._wheels = self._wheel_factors()
        self.set_state(p0=p0, q0=q0)

    def _wheel_factors(self) -> list:
        """Per wheel hinge: its velocity address and the spin per unit of R's speed that
        keeps its lowest point from sliding along the knife (on the floor's plane, the
        lowest plane in the world's body)."""
        m, d = self.model, mujoco.MjData(self.model)
        mujoco.mj_forward(m, d)
        planes = [
            float(d.geom_xpos[g][2])
            for g in range(m.ngeom)
            if m.geom_bodyid[g] == 0 and m.geom_type[g] == mujoco.mjtGeom.mjGEOM_PLANE
        ]
        floor = min(planes) if planes else 0.0
        out = []
        for j in range(m.njnt):
            if int(m.jnt_type[j]) != _HINGE or m.joint(j).name in ("phi",):
                continue
            a, c = d.xaxis[j], d.xanchor[j]
            arm = np.cross(a, np.array([c[0], c[1], floor]) - c) @ np.array([1.0, 0.0, 0.0])
            if abs(arm) > 1e-12:
                out.append((int(m.jnt_dofadr[j]), -1.0 / arm))
        return out

    def set_state(
        self,
        *,
        p0: float,
        q0: float,
        tau0: float = 0.0,
        x0: float = 0.0,
        y0: float = 0.0,
        phi0: float = 0.0,
    ) -> None:
        """Set the state from ``(p0, q0)`` at phase ``tau0`` through eq 8 (the wheels
        rolling, the rest at the model's reference position and at rest)."""
        mujoco.mj_resetData(self.model, self.data)
        self._e_start = None
        u, _ = self._set_platform(p0=p0, q0=q0, tau0=tau0, x0=x0, y0=y0, phi0=phi0)
        self._velocity_change(u)
        self.data.ctrl[:] = self.sm.ctrl0
        mujoco.mj_forward(self.model, self.data)

    def _velocity_change(self, du: float) -> None:
        for adr, f in self._wheels:
            self.data.qvel[adr] += f * du

    def contact(self) -> tuple[float, float, float, int]:
        """``(F, N, use, n)``: the knife's lateral force on the platform, the contacts'
        normal force, the largest share of a friction cone in use, the number of
        contacts (``N``, ``use`` NaN without contacts)."""
        from .knives import damper_force

        d, m = self.data, self.model
        e = d.site_xmat[self._site].reshape(3, 3)[:, 1]
        fx, fy = (
            float(d.joint(j).qfrc_constraint[0] + d.joint(j).qfrc_actuator[0]) for j in ("x", "y")
        )
        F = fx * e[0] + fy * e[1]
        if "knife" in self.sm.ids:  # the damper's force on the axis its step held
            k = self.sm.ids["knife"]
            F += damper_force(m, d, self._site, k, self._e_start) - float(d.actuator_force[k])
        if not self.contact_knife:
            return F, math.nan, math.nan, 0
        N, use = 0.0, 0.0
        f6 = np.zeros(6)
        for i in range(d.ncon):
            mujoco.mj_contactForce(m, d, i, f6)
            N += max(f6[0], 0.0)
            c = d.contact[i]
            if f6[0] > 0 and c.dim >= 3:
                # the share of the friction across the knife in use: its lateral force over
                # the cone's reach across it (an elliptic cone's, axes t1, t2 of the frame)
                t1, t2 = c.frame[3:6], c.frame[6:9]
                lat = abs((f6[1] * t1 + f6[2] * t2) @ e)
                mu = max(c.friction[0], mujoco.mjMINMU), max(c.friction[1], mujoco.mjMINMU)
                reach = 1.0 / math.hypot((e @ t1) / mu[0], (e @ t2) / mu[1])
                use = max(use, lat / (reach * f6[0]))
        return F, N, use, int(d.ncon)

    def drive_force(self) -> float:
        """The servo's force on the moving mass."""
        return float(self.data.actuator_force[self.sm.ids["drive"]])

    def drive_residual(self) -> float:
        """``eta - eps*sin(tau)``: the servo's lag (and its error)."""
        return self.eta() - self.params.eps * math.sin(self.tau)


def user_sim(
    u: UserSleigh,
    *,
    knife: str = "exact",
    drive: str = "exact",
    steps_per_period: int,
    p0: float = 0.0,
    q0: float = 0.0,
) -> Simulation:
    """The simulation of :func:`user_model`'s model, set at ``(p0, q0)``, ``tau = 0``.

    Parameters
    ----------
    u : UserSleigh
    knife, drive : str, keyword-only
        As :func:`user_model`.
    steps_per_period : int, keyword-only
    p0, q0 : float, keyword-only

    Returns
    -------
    Simulation
        :class:`.ideal.SleighSim` (the exact knife), :class:`.knives.DamperSim` (the own
        damper, the exact drive) or :class:`UserKnifeSim`.
    """
    from .ideal import SleighSim
    from .knives import DamperSim

    sm = user_model(u, knife=knife, drive=drive, steps_per_period=steps_per_period)
    if isinstance(sm, UserKnifeModel):
        return UserKnifeSim(sm, p0=p0, q0=q0)
    cls = SleighSim if sm.knife_k is None else DamperSim
    sim = cls(sm, p0=p0, q0=q0)
    if drive != "exact":  # the servo's force builds up over its first steps, as a knife's
        sim.drive, sim.force_from_start = "actuator", False
    if knife == "model":
        sim.knife = "model"
    return sim


def default_steps(
    u: UserSleigh, *, knife: str, drive: str, p0: float, q0: float, periods: int, multiple: int
) -> int:
    """The steps a period where none are given: RK4's automatic count for the exact knife
    (raised for a stiff servo: ``h`` times its frequency ``sqrt(kp/mu)`` below 1/2, and its
    damping ``h*kv/mu`` below 1), the model's own timestep for its own knife; a multiple
    of ``multiple`` at or above it.

    Parameters
    ----------
    u : UserSleigh
    knife, drive : str, keyword-only
    p0, q0 : float, keyword-only
    periods, multiple : int, keyword-only

    Returns
    -------
    int
    """
    from .simulation import auto_steps

    servo = check_drive(drive)
    own = check_knife(knife) == "model"
    model, _ = _compile(u.path)
    if servo is not None:
        _check_servo(model, u, servo, own=own)
    if own:
        need = 2 * math.pi * u.units["time"] / model.opt.timestep
        return int(multiple * math.ceil(need / multiple - 1e-9))
    n = auto_steps(u.params, p0, q0, periods, multiple=multiple)
    if servo is not None:
        a = model.actuator(servo).id
        M, om = u.units["mass"], 1.0 / u.units["time"]
        kp = -model.actuator_biasprm[a, 1] / (M * om**2)
        kv = -model.actuator_biasprm[a, 2] / (M * om)
        mu = u.params.mu
        need = max(4 * math.pi * math.sqrt(max(kp, 0.0) / mu), 2 * math.pi * max(kv, 0.0) / mu)
        n = max(n, int(multiple * math.ceil(need / multiple)))
    return n


def validate(
    u: UserSleigh,
    *,
    p0: float = 0.0,
    q0: float = 0.0,
    periods: int = 20,
    samples: int = 16,
    steps_per_period: int | None = None,
    knife: str = "exact",
    drive: str = "exact",
    quiet: bool = True,
):
    """The user's bodies, with the exact knife or their own and the exact drive or their
    own servo (:func:`user_model`), against the reduced model at the parameters read,
    from the same state.

    Parameters
    ----------
    u : UserSleigh
        :func:`from_mjcf`'s reading.
    p0, q0 : float, keyword-only
        The start at ``tau = 0``, in the paper's units.
    periods, samples : int, keyword-only
        Length, and samples a period.
    steps_per_period : int, optional, keyword-only
        Steps a period; by default :func:`default_steps`.
    knife, drive : str, keyword-only
        As :func:`user_model`: ``"exact"`` or ``"model"``; ``"exact"`` or
        ``"actuator:NAME"``.
    quiet : bool, keyword-only
        No progress bar.

    Returns
    -------
    Comparison
        As :func:`.crossval.validate`'s, its ``knife`` and ``drive`` as given;
        :func:`.crossval.verdict` reads the exact knife and drive's, ``knife_verdict``
        says whether the own knife held, ``drive_residual_max`` how far a servo lags.
    """
    from ..reduced import model as reduced
    from . import knives
    from .simulation import check_fullbody_run, check_samples_divide

    prm = u.params
    check_knife(knife)
    check_drive(drive)
    periods, samples = check_fullbody_run(periods, samples, steps_per_period)
    if steps_per_period is None:
        steps_per_period = default_steps(
            u,
            knife=knife,
            drive=drive,
            p0=p0,
            q0=q0,
            periods=periods,
            multiple=math.lcm(80, int(samples)),
        )
    check_fullbody_run(periods, samples, steps_per_period)
    check_samples_divide(samples, steps_per_period)
    red = reduced.trajectory(prm, p0, q0, periods, samples=samples)
    sim = user_sim(u, knife=knife, drive=drive, steps_per_period=steps_per_period, p0=p0, q0=q0)
    return knives.compare(
        sim,
        red,
        knife=knife,
        drive=drive,
        p0=p0,
        q0=q0,
        periods=periods,
        samples=samples,
        quiet=quiet,
        desc="mujoco",
    )


def statistics(
    u: UserSleigh,
    *,
    knife: str = "exact",
    drive: str = "exact",
    p0: float = 0.5,
    q0: float = 0.0,
    periods: int = 2000,
    transient: int = 200,
    steps_per_period: int | None = None,
    segment_set: int = 0,
    workers: int | None = None,
    scheduler: str | None = None,
    out: str | None = None,
    command: str = "",
    quiet: bool = True,
):
    """The attractor statistics of the user's model (:func:`user_model`'s, ``knife`` and
    ``drive``) against the reduced model's at the parameters read:
    :func:`.statistics.validate_statistics` on independent segments, its verdict
    :func:`.statistics.verdict`.

    Parameters
    ----------
    u : UserSleigh
    knife, drive : str, keyword-only
        As :func:`user_model`.
    p0, q0, periods, transient, steps_per_period, segment_set, workers, scheduler, out
        As :func:`.statistics.validate_statistics` (``steps_per_period`` by default
        1600 for the exact knife and drive, else :func:`default_steps`).
    command, quiet
        As :func:`.statistics.validate_statistics`.

    Returns
    -------
    Statistics
        With ``knife`` and ``drive`` as given and ``params`` those read; a file ``out``
        also records the model's arguments and its file's ``sha256``, and a rerun
        resumes only with the same file.
    """
    import functools

    from . import statistics as _stats
    from .ideal import SleighSim

    check_knife(knife)
    check_drive(drive)
    if steps_per_period is None:
        steps_per_period = (
            SleighSim.steps_by_use["statistics"]
            if knife == drive == "exact"
            else default_steps(u, knife=knife, drive=drive, p0=p0, q0=q0, periods=1, multiple=16)
        )
    model = {**u.arguments, "sha256": _sha256(u.path), "knife": knife, "drive": drive}
    return _stats.validate_statistics(
        u.params,
        p0=p0,
        q0=q0,
        periods=periods,
        transient=transient,
        steps_per_period=steps_per_period,
        segment_set=segment_set,
        workers=workers,
        scheduler=scheduler,
        knife=knife,
        drive=drive,
        out=out,
        command=command,
        quiet=quiet,
        model=model,
        factory=functools.partial(user_sim, u, knife=knife, drive=drive),
    )
