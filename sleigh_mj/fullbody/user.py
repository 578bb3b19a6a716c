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
site that is not on the platform.  A free joint is refused too: give the platform two
slides and a hinge.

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
from dataclasses import dataclass

import mujoco
import numpy as np

from ..errors import ArgumentError
from ..params import SleighParams

__all__ = [
    "UserSleigh",
    "from_mjcf",
    "exact_model",
    "validate",
    "ANGLE_TOL",
    "LENGTH_TOL",
    "MECHANISM",
]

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
        ``vertical_slide`` (a contact's slide along the floor's normal, or None) and
        ``mechanism``: a knife's or a drive's moving parts (:data:`MECHANISM`), each
        ``part``, ``body``, ``joint``, ``mass``, ``inertia`` (its own about the normal)
        and how it is ``counted``.
    knife_point : ndarray, shape (3,)
        R in the world at the model's reference configuration (``qpos0``).
    knife_axis : ndarray, shape (3,)
        The knife's axis (``xi``) in the world, a unit vector in the floor's plane.
    path : str
        The model file.
    """

    params: SleighParams
    units: dict
    read_from: list
    parts: dict
    knife_point: np.ndarray
    knife_axis: np.ndarray
    path: str = ""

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
    sl = f"{_jn(model, slides[0])!r}, {_jn(model, slides[1])!r}"
    rows = [
        ("M", f"bodies {rb} and {mb}", M),
        ("mu", f"moving mass {m:.9g} (bodies {mb}) / M", prm.mu),
        ("I0", f"platform about its centre {Jp:.9g} + moving mass's own {Jm:.9g}, / M", prm.I0),
        ("a", f"platform's centre of mass from site {knife_site!r}", a),
        ("s", f"the moving mass at the zero of {mass_joint!r} from the site", s_),
        ("eps", "given", eps),
        ("nu1", f"damping {c1:.9g} of slides {sl} / (M*omega)", prm.nu1),
        ("nu3", f"damping {c3:.9g} of hinge {_jn(model, hinge)!r} / (M*omega)", prm.nu3),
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
            "mechanism": parts,
        },
        knife_point=R,
        knife_axis=k,
        path=path,
    )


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
    for j in planar:
        if int(model.jnt_type[j]) in (_FREE, _BALL):
            kind = "free" if int(model.jnt_type[j]) == _FREE else "ball"
            raise ArgumentError(
                "platform",
                f"{{arg}} {pname!r} moves on the {kind} joint {_jn(model, j)!r}: give it two "
                "slides and a hinge about the floor's normal (planar motion)",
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
    for j in [*planar, mj]:
        d = int(model.jnt_dofadr[j])
        for what, v in (
            ("stiffness", float(model.jnt_stiffness[j])),
            ("armature", float(model.dof_armature[d])),
            ("frictionloss", float(model.dof_frictionloss[d])),
            ("damping", float(model.dof_damping[d]) if j == mj else 0.0),
        ):
            if v != 0.0:
                raise ArgumentError(
                    "path",
                    f"{{arg}} {model_path!r}: joint {_jn(model, j)!r} has {what} {v:.6g}: the reduced model "
                    "has no term for it",
                )
    c1s = [float(model.dof_damping[int(model.jnt_dofadr[j])]) for j in slides]
    if c1s[0] != c1s[1]:
        raise ArgumentError(
            "platform",
            f"{{arg}} {pname!r}: the slides' damping differs ({_jn(model, slides[0])!r} {c1s[0]:.6g}, "
            f"{_jn(model, slides[1])!r} {c1s[1]:.6g}): the paper's friction at R is isotropic",
        )
    anchor = data.xanchor[hinge]
    miss = float(np.linalg.norm((anchor - R) - np.dot(anchor - R, _NORMAL) * _NORMAL))
    if c1s[0] != 0.0 and miss > LENGTH_TOL * size:
        raise ArgumentError(
            "platform",
            f"{{arg}} {pname!r}: the slides' damping acts at the hinge {_jn(model, hinge)!r}, "
            f"{miss:.6g} from the knife site {knife_site!r}: put the hinge at R",
        )
    return c1s[0], float(model.dof_damping[int(model.jnt_dofadr[hinge])])


def _rotation(data, body: int) -> np.ndarray:
    return data.xmat[body].reshape(3, 3)


def exact_model(u: UserSleigh, *, steps_per_period: int = 400):
    """The user's model with the project's exact knife and drive: a :class:`.ideal.SleighModel`
    that :class:`.ideal.SleighSim` and :func:`.crossval.simulate_fullbody` run.

    The user's spec (not their file) is edited into the reference model's form, in the
    paper's units: every body's mass and inertia over ``M`` (their own distribution, as
    compiled), the slides' and the hinge's damping over ``M*omega``, time in ``1/omega``;
    the sleigh placed with R at the origin and the knife along the world's x at ``qpos0``
    (eqs 7-12 do not depend on the position or the heading), its two slides along the
    world's x and y and its hinge at R (the same motions); the joints, bodies and site
    named as the reference's (``x``, ``y``, ``phi``, ``eta``, ``platform``, ``mass``,
    ``knife``); the mechanism's joints and a contact's vertical slide welded (they are
    counted as rigid, :data:`MECHANISM`); the user's actuators, equalities, contacts,
    gravity, keyframes and custom numerics taken out; and the velocity-equality knife at R
    and the exact drive of the mass added, through the compiled callback of
    ``models/sleigh.xml``.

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
    from .ideal import SleighModel

    spec = mujoco.MjSpec.from_file(u.path)
    model = spec.compile()  # the user's model as compiled, and the spec elements' ids
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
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
    _joints_as_reference(spec, model, u, frame)
    _reference_parts(spec, u, frame)
    return SleighModel(u.params, steps_per_period=steps_per_period, spec=spec)


def _placed(spec, model, data, u: UserSleigh) -> tuple[dict, dict]:
    """Move the top bodies so that R is at the origin and the knife along the world's x;
    each body's rotation and origin in that frame at ``qpos0``."""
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
            b.pos, b.quat = origin[b.id], q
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


def _joints_as_reference(spec, model, u: UserSleigh, frame) -> None:
    """The sleigh's joints renamed and set as the reference's (slides along x and y, the
    hinge at R about z, the mass's slide along y, damping over ``M*omega``); the rest
    welded."""
    world, origin = frame
    names, unit = u.parts, u.units["mass"] / u.units["time"]
    jid = {j.name: j for j in spec.joints}
    keep = {*names["slides"], names["hinge"], names["mass_joint"]}
    for j in list(spec.joints):
        if j.name not in keep:
            spec.delete(j)

    def body_of(name):
        return int(model.jnt_bodyid[model.joint(name).id])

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


def _reference_parts(spec, u: UserSleigh, frame) -> None:
    """Bodies named as the reference's, its site, actuators and the callback's numeric;
    the user's actuators, equalities, contacts, keyframes and numerics out."""
    world, origin = frame
    plat, mass = spec.body(u.parts["platform"]), spec.body(u.parts["mass_body"])
    for b in spec.bodies:
        if b.name in ("platform", "mass") and b.id not in (plat.id, mass.id):
            b.name = f"user_{b.name}"
    plat.name, mass.name = "platform", "mass"
    for site in spec.sites:
        if site.name == "knife":
            site.name = "user_knife"
    for el in (
        *spec.actuators,
        *spec.equalities,
        *spec.keys,
        *spec.numerics,
        *spec.pairs,
        *spec.excludes,
        *spec.tendons,
    ):
        spec.delete(el)
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, world[plat.id].T.ravel())
    plat.add_site(name="knife", pos=world[plat.id].T @ -origin[plat.id], quat=q)
    spec.add_numeric(name="sleigh_constraint", size=12)
    knife = spec.add_actuator(name="knife", target="knife")
    knife.trntype, knife.gear = mujoco.mjtTrn.mjTRN_SITE, [0, 1, 0, 0, 0, 0]
    drive = spec.add_actuator(name="drive", target="eta")
    drive.trntype = mujoco.mjtTrn.mjTRN_JOINT
    for a in (knife, drive):
        a.ctrllimited, a.forcelimited = 0, 0
    spec.nuserdata = 12 * 4
    spec.option.gravity = [0.0, 0.0, 0.0]
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_RK4
    spec.option.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)


def validate(
    u: UserSleigh,
    *,
    p0: float = 0.0,
    q0: float = 0.0,
    periods: int = 20,
    samples: int = 16,
    steps_per_period: int | None = None,
    quiet: bool = True,
):
    """The user's bodies with the exact knife and drive (:func:`exact_model`) against the
    reduced model at the parameters read, from the same state.

    Parameters
    ----------
    u : UserSleigh
        :func:`from_mjcf`'s reading.
    p0, q0 : float, keyword-only
        The start at ``tau = 0``, in the paper's units.
    periods, samples : int, keyword-only
        Length, and samples a period.
    steps_per_period : int, optional, keyword-only
        RK4 steps a period; by default :func:`.simulation.auto_steps`.
    quiet : bool, keyword-only
        No progress bar.

    Returns
    -------
    Comparison
        As :func:`.crossval.validate`'s for the ideal knife (``knife`` ``"ideal"``,
        ``drive`` ``"prescribed"``), :func:`.crossval.verdict` reads it.
    """
    from ..reduced import model as reduced
    from . import knives
    from .ideal import SleighSim
    from .simulation import auto_steps, check_fullbody_run

    prm = u.params
    periods, samples = check_fullbody_run(periods, samples, steps_per_period)
    if steps_per_period is None:
        steps_per_period = auto_steps(prm, p0, q0, periods, multiple=math.lcm(80, int(samples)))
    check_fullbody_run(periods, samples, steps_per_period)
    if steps_per_period % samples:
        raise ArgumentError(
            ("samples", "steps_per_period"),
            f"{{arg0}} must divide {{arg1}}={steps_per_period}, got {samples}",
        )
    red = reduced.trajectory(prm, p0, q0, periods, samples=samples)
    sim = SleighSim(exact_model(u, steps_per_period=steps_per_period), p0=p0, q0=q0)
    return knives.compare(
        sim,
        red,
        knife="ideal",
        drive="prescribed",
        p0=p0,
        q0=q0,
        periods=periods,
        samples=samples,
        quiet=quiet,
        desc="mujoco",
    )
