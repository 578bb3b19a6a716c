"""Physical knife edges and drives: the sleigh made by MuJoCo's own physics.

The reference model (``models/sleigh.xml`` with the compiled callback of
:mod:`.fullbody`) imposes the knife edge and the drive exactly.  Here both are
realized by MuJoCo elements instead, with no sleigh_mj code in the step (the ideal
knife's callback, where installed, returns at once for these models):

* ``knife="damper"``: a velocity actuator at R along the platform's lateral axis,
  force ``-k * v_lat`` (``models/sleigh_native.xml``), integrated by
  ``implicit``, which treats the actuator's velocity derivative (and the rotating
  frame's) implicitly;
* ``knife="skate"``: a tilted capsule whose lower end touches the floor at R
  (``models/sleigh_skate.xml``); one contact, an explicit ``<pair>`` with an
  elliptic cone, lateral friction ``friction`` and MuJoCo's minimum 1e-5 along
  the blade; pressed by gravity through a vertical slide;
* ``knife="wheel"``: a sphere at R on an axle along the lateral axis rolling on
  the floor (``models/sleigh_wheel.xml``), isotropic friction, condim 3;
* ``drive="yoke"``: a Scotch yoke: a crank at ``(s, 0)`` held at ``theta = tau``
  by a servo (an ``intvelocity`` actuator with ``ctrl = 1`` plus a critically
  damping ``velocity`` actuator), a pin block sliding along xi on the mass, and a
  ``connect`` equality pin-to-crank, so that ``eta = eps*sin(theta)``.

* ``knife="damper", drive="prescribed"``: the damper with the exact drive of
  :mod:`.fullbody` (``models/sleigh_damper.xml``): the compiled control callback
  computes the drive force from the implicit integrator's own matrix ``M - h*qDeriv``
  and adds the damper's force, which MuJoCo computes only after the callback, so that
  each step ends on ``eta = eps*sin(tau)`` (:func:`.fullbody.SleighModel`,
  ``knife_k``).  The skate and the wheel run with the yoke only: their forces come
  from the constraint solver, after the control callback, so a drive computed there
  cannot be consistent with them.

The crank's rotational inertia, the crank's,
pin block's and wheel's masses are taken off the platform and the mass so that
total mass, centre of mass and inertia about R are those of the
:class:`SleighParams` (eqs 7-8); what cannot be compensated (the pin block's
motion along xi, ``1e-5``; the wheel's spin inertia, ``I_w/r**2 = 4e-5`` of the
longitudinal mass) is below the errors measured.  Momenta are read from MuJoCo
(``mj_subtreeVel``) as in :mod:`.fullbody`, less the crank's own spin
``I_c*theta'`` (eq 4's ``q`` is the angular momentum of the paper's bodies).
The reaction ``F`` (eq 10a) is the damper's actuator force, or the floor's force on
the platform (the constraint force on the world-frame slides ``x, y``) along the
knife's lateral axis; ``mj_contactForce`` gives the share of the friction cone in
use.  States are set from ``(p, q)`` by eq 8.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

import mujoco
import numpy as np

from ..errors import ArgumentError, ModelError
from ..params import PARAM_LIMITS, SleighParams
from ..reduced import model as reduced
from ..runtime import io as _io
from ..runtime import limits
from .ideal import MODEL_DIR, PARTICLE_INERTIA, MuJoCoWarning, SleighModel, SleighSim, check_params
from .simulation import (
    HW_MAX,
    Simulation,
    auto_steps,
    check_fullbody_run,
    check_samples_divide,
    renormalise,
    sample,
)

__all__ = [
    "KNIVES",
    "DRIVES",
    "KNIFE_K_LIMITS",
    "FOLLOW_TOL",
    "SWEEPS",
    "MODEL_FILES",
    "NativeModel",
    "NativeSim",
    "simulate",
    "validate",
    "check_knife",
    "check_run",
    "realize",
    "parse_sweep",
    "fit_order",
    "DEFAULTS",
    "K_NAMES",
    "SATURATION",
    "REALIZE_CASES",
    "realize_point",
    "renormalise",
    "settings_for",
    "DamperSim",
    "DamperYokeSim",
    "SkateSim",
    "WheelSim",
    "damper_model",
    "YOKE_SIMS",
    "parse_settings",
    "REALIZATIONS",
    "knife_class",
    "make_sim",
    "summarize",
    "Comparison",
    "compare",
    "separation",
    "default_steps",
    "stable_steps",
    "probe_states",
    "RealizeTask",
    "NOSLIP_MUJOCO",
    "SKATE_NOSLIP",
    "NOSLIP_MAX",
    "noslip_refusal",
    "SETTING_LIMITS",
    "TIME_CONSTANTS",
]

#: The first MuJoCo whose noslip post-solver keeps an elliptic cone's forces inside the cone
#: (4.2.0: "Fixed the elliptic cone friction solver in PGS and noslip returning forces far
#: outside the cone for badly scaled contacts").  The skate's cone (1e-5 along the blade, 10
#: across) is such a contact.
NOSLIP_MUJOCO = (4, 2)
#: The MuJoCo this process runs (major, minor).
MUJOCO = tuple(int(x) for x in mujoco.__version__.split(".")[:2])
#: The skate's noslip iterations: 1 where MuJoCo's noslip is fixed (docs/guides/knives.md,
#: "MuJoCo versions"), else 0 (the unconverged legacy contact).
SKATE_NOSLIP = 1 if MUJOCO >= NOSLIP_MUJOCO else 0
#: The most noslip iterations a setting may ask for.
NOSLIP_MAX = 1000
#: The largest value each of the physical knives' other settings may take (each must be > 0):
#: the normal load ``N`` (gravity on the total mass 1), the contact's and the yoke's time
#: constants (10 is 1.6 periods of the drive), the elliptic cone's impedance ratio and the
#: crank servo's natural frequency.  Beyond them a setting has no meaning for the sleigh (and
#: a load of 1e300 aborts inside MuJoCo).
SETTING_LIMITS = {
    "load": 1e4,
    "solref": 10.0,
    "yoke_solref": 10.0,
    "impratio": 1e4,
    "servo": 1e5,
}
#: The settings that are time constants: the command line's ``--knife-set NAME=2h`` (two
#: steps) is offered for these alone.
TIME_CONSTANTS = ("solref", "yoke_solref")
# the skate's and the wheel's common settings (DEFAULTS)
_CONTACT = dict(
    friction=10.0,
    solref=0.008,
    impratio=1.0,
    noslip=0,
    load=4.0,
    steps_per_period=1600,
    servo=200.0,
    yoke_solref=0.008,
)
#: The settings of the Scotch-yoke drive (every physical knife on ``drive="yoke"``).
YOKE_SETTINGS = ("servo", "yoke_solref")
#: A contact is counted as sliding when its lateral friction uses this share of the cone.
SATURATION = 0.99
#: Why the skate's noslip needs MuJoCo 4.2 (:data:`NOSLIP_MUJOCO`).
NOSLIP_OLD = (
    "before MuJoCo 4.2 the noslip post-solver returns an along-blade force far outside the "
    "blade's 1e-5 friction cone (1.3 times the normal force, in the first step at Fig 10g) "
    "and the sleigh stops"
)


def noslip_refusal(knife: str) -> str | None:
    """Why ``knife`` may not run MuJoCo's noslip post-solver here (its class's
    :meth:`~.simulation.Simulation.noslip_refusal`).

    Parameters
    ----------
    knife : str

    Returns
    -------
    str or None
        None where it may (the skate on MuJoCo >= 4.2).
    """
    return _KNIFE[knife].noslip_refusal()


#: A knife "holds" only if its sleigh follows the reduced model: ``p_rel_err`` at most this
#: (a sleigh that does not move at all has 1; the damper at ``k = 1`` has 0.23 at Fig 2).
FOLLOW_TOL = 0.5

CRANK_INERTIA = 0.1  # about its own axis (at most I0/2); compensated in the platform's inertia
CRANK_MASS = 1e-6
FOLLOWER_MASS = 1e-5
WHEEL_MASS = 1e-4
WHEEL_RADIUS = 0.05
SERVO_OMEGA = 200.0  # the servo's natural frequency (the setting servo): kp = I_c*servo**2


def _inner(x: float, up: bool) -> float:
    """``x`` to 4 significant digits, rounded up (``up``) or down: a printed bound that
    still lies inside a strict range."""
    if x == 0 or not math.isfinite(x):
        return x
    step = 10.0 ** (math.floor(math.log10(abs(x))) - 3)
    return (math.ceil if up else math.floor)(x / step) * step


def _quad_interval(A: float, B: float, C: float) -> tuple | None:
    """The open interval where ``A x**2 + B x + C < 0`` (``A > 0``), rounded inwards and
    clipped to the lengths' range; None if empty."""
    disc = B * B - 4 * A * C
    if disc <= 0:
        return None
    r = math.sqrt(disc)
    lo, hi = (-B - r) / (2 * A), (-B + r) / (2 * A)
    lim = PARAM_LIMITS["a"][1]
    lo, hi = max(_inner(lo, True), -lim), min(_inner(hi, False), lim)
    return (lo, hi) if lo < hi else None


def _native_misfit(knife: str, prm: SleighParams, mw: float, iw: float) -> ArgumentError:
    """The refusal of a geometry whose added bodies do not fit inside ``I0``.

    The platform's own inertia is what is left of ``I0`` after the crank's inertia
    (``min(CRANK_INERTIA, I0/2)``), the particle's, the crank mass at ``s``, the
    wheel at ``R`` and the platform's shifted centre: a quadratic in ``a`` and in ``s``.
    It names ``I0`` only when an ``I0`` of its range fits, and the lengths (``a``,
    ``s``) with the interval in which each fits at the other values as given.
    """
    mu, I0, a, s = prm.mu, prm.I0, prm.a, prm.s
    cm = CRANK_MASS
    mp = 1.0 - mu - cm - mw
    const = PARTICLE_INERTIA + iw
    # rest(a, s) = cm (s - a)^2 + ((cm + mw) a - cm s)^2 / mp + mw a^2 + const
    rest = cm * (s - a) ** 2 + ((cm + mw) * a - cm * s) ** 2 / mp + mw * a**2 + const
    need = rest + CRANK_INERTIA if rest > CRANK_INERTIA else 2.0 * rest  # I0 > need
    room = I0 - min(CRANK_INERTIA, I0 / 2)  # rest < room fits
    ka = cm + (cm + mw) ** 2 / mp + mw
    a_int = _quad_interval(
        ka, -2 * cm * s * (1 + (cm + mw) / mp), cm * s * s * (1 + cm / mp) + const - room
    )
    ks = cm * (1 + cm / mp)
    s_int = _quad_interval(ks, -2 * cm * a * (1 + (cm + mw) / mp), ka * a * a + const - room)
    i0_max = PARAM_LIMITS["I0"][1]
    offers = []
    if need < i0_max:
        offers.append(("I0", f"> {_inner(need, True):.4g}"))
    for name, iv in (("a", a_int), ("s", s_int)):
        if iv is not None:
            offers.append((name, f"in [{iv[0]:.4g}, {iv[1]:.4g}]"))
    where = f"at I0={I0:g}, a={a:g}, s={s:g}, mu={mu:g}"
    why = (
        f"the crank's inertia ({min(CRANK_INERTIA, I0 / 2):g}) and the "
        f"{'wheel, ' if mw else ''}crank and follower masses sit inside I0, which "
        f"would have to be > {need:.6g}"
    )
    if need >= i0_max:
        why += f", beyond its range (I0 <= {i0_max:g})"
    if not offers:
        return ArgumentError(
            ("a", "s"),
            f"{{arg0}} and {{arg1}} are too far from C for the "
            f"native {knife} model {where}: {why}; bring both towards 0",
        )
    text = " or ".join(f"{{arg{i}}} {r}" for i, (_, r) in enumerate(offers))
    return ArgumentError(
        tuple(n for n, _ in offers),
        f"{text.replace(' ', ' must be ', 1)} for the native {knife} model "
        f"{where} (each with the others as given): {why}",
    )


def check_knife(knife: str, drive: str | None = None, knife_k: float | None = None) -> str:
    """Validate a ``(knife, drive, knife_k)`` choice; return the drive (defaulted).

    Parameters
    ----------
    knife : str
    drive : str, optional
        Default: the knife's (:data:`REALIZATIONS`).
    knife_k : float, optional
        Checked against the knife's range.

    Returns
    -------
    str
        The drive.

    Raises
    ------
    ArgumentError
        Naming the argument (``knife``, ``drive``, ``knife_k``) and the allowed values.
    """
    if knife not in KNIVES:
        raise ArgumentError("knife", f"{{arg}} must be one of {', '.join(KNIVES)}; got {knife!r}")
    cls = _KNIFE[knife]
    if drive is None:
        drive = cls.drive
    if drive not in DRIVES:
        raise ArgumentError("drive", f"{{arg}} must be one of {', '.join(DRIVES)}; got {drive!r}")
    if (knife, drive) not in REALIZATIONS:
        raise ArgumentError(("drive", "knife"), cls.drive_refusals[drive])
    if knife_k is not None:
        if not cls.physical:
            raise ArgumentError("knife_k", "{arg} needs a physical knife (damper, skate or wheel)")
        rng = cls.check_k(knife_k)
        if rng is not None:
            raise ArgumentError(
                ("knife_k", "knife"),
                f"{{arg0}} must be finite and satisfy {rng} for {{arg1}} {knife}, got {knife_k!r}",
            )
    return drive


def _k_name(knife: str) -> str:
    return str(_KNIFE[knife].k_name)


def settings_for(knife: str, knife_k: float | None = None, given: dict | None = None) -> dict:
    """The recommended settings of a physical knife (:data:`DEFAULTS`), less the steps per
    period, with ``given`` (other settings by name) and ``knife_k`` (damping ``k`` of the
    damper, friction of a contact) applied.

    Parameters
    ----------
    knife : str
    knife_k : float, optional
    given : dict, optional
        Other settings by name.

    Returns
    -------
    dict
        ``{}`` for ``ideal``.

    Raises
    ------
    ArgumentError
        As :func:`check_knife`, and naming ``settings`` for a name the knife does not have.
    """
    check_knife(knife, None, knife_k)
    if not _KNIFE[knife].physical:
        if given:
            raise ArgumentError(
                "settings", "{arg}: only a physical knife (damper, skate or wheel) has settings"
            )
        return {}
    st = {n: v for n, v in DEFAULTS[knife].items() if n != "steps_per_period"}
    unknown = sorted(set(given or {}) - set(st))
    if unknown:
        raise ArgumentError(
            "settings",
            f"{{arg}}: the {knife}'s are {', '.join(sorted(st))}; got {', '.join(unknown)}",
        )
    st.update(given or {})
    if knife_k is not None:
        st[_k_name(knife)] = float(knife_k)
    return st


def parse_settings(
    text: str | None,
    *,
    knife: str,
    drive: str | None = None,
    knife_k: float | None = None,
    steps_per_period: int | None = None,
) -> dict:
    """A knife's settings from their text: ``"solref=5e-4,load=4"`` -> ``{"solref": 5e-4,
    "load": 4.0}`` (the command line's ``--knife-set``).

    A time constant (:data:`TIME_CONSTANTS`) may be given in steps: ``2h`` is two steps,
    ``2 * 2 pi / steps_per_period``.  The names are checked against the knife's settings
    (:func:`settings_for`).

    Parameters
    ----------
    text : str or None
        ``NAME=VALUE`` pairs separated by commas; None: no settings.
    knife, drive, knife_k
        As :func:`check_knife`; ``knife_k`` and a setting of the same name are refused.
    steps_per_period : int, optional
        The run's steps, needed for a value in steps.

    Returns
    -------
    dict
        ``{name: float}``.

    Raises
    ------
    ArgumentError
        Naming ``settings`` (and ``steps_per_period`` or ``knife_k`` where they are the
        cause).
    """
    check_knife(knife, drive, knife_k)
    if text is None:
        return {}
    given: dict[str, float] = {}
    for item in text.split(","):
        name, eq, value = (t.strip() for t in item.partition("="))
        if name in given:
            raise ArgumentError("settings", f"{{arg}} {name} is given twice; got {item!r}")
        steps = re.fullmatch(r"(\d+(?:\.\d*)?)h", value)
        if steps and name not in TIME_CONSTANTS:
            raise ArgumentError(
                "settings",
                f"{{arg}} {name}={value}: only a time constant "
                f"({', '.join(TIME_CONSTANTS)}) is given in steps",
            )
        if steps and steps_per_period is None:
            raise ArgumentError(
                ("settings", "steps_per_period"),
                f"{{arg0}} {name}={value} is in steps: give {{arg1}}",
            )
        try:
            v = (
                float(steps[1]) * 2 * math.pi / steps_per_period
                if steps and steps_per_period
                else float(value)
            )
        except ValueError:
            v = math.nan
        if not (eq and name and math.isfinite(v)):
            raise ArgumentError(
                "settings",
                f"{{arg}} must be NAME=VALUE pairs separated by commas, VALUE a number or a "
                f"number of steps (2h); got {item!r}",
            )
        given[name] = v
    k_name = _KNIFE[knife].k_name
    if knife_k is not None and k_name in given:
        raise ArgumentError(
            ("settings", "knife_k"),
            f"{{arg0}} and {{arg1}} both set the {knife}'s {k_name}: give one",
        )
    settings_for(knife, knife_k, given)
    return given


def _noslip(knife: str, v) -> int:
    """``v`` as the knife's noslip iterations: 0 where :func:`noslip_refusal` gives a reason,
    else an integer ``0 <= v <= NOSLIP_MAX``; an :class:`ArgumentError` naming ``noslip``."""
    why = noslip_refusal(knife)
    integral = isinstance(v, numbers.Real) and not isinstance(v, bool) and float(v).is_integer()
    if why is not None:
        if not (integral and v == 0):
            raise ArgumentError("noslip", f"{{arg}} must be 0 for the {knife}: {why}; got {v!r}")
        return 0
    if not (integral and 0 <= v <= NOSLIP_MAX):
        raise ArgumentError(
            "noslip",
            f"{{arg}} must be an integer with 0 <= noslip <= {NOSLIP_MAX} for the {knife}; "
            f"got {v!r}",
        )
    return int(v)


def _positive(name, v, integer=False, zero=False, hi=None):
    """``v`` if it is a finite number > 0 (``zero``: >= 0; ``integer``; ``<= hi``), else an
    :class:`ArgumentError` naming the setting ``name``."""
    try:
        ok = (
            v is not None
            and not isinstance(v, bool)
            and math.isfinite(v)
            and (v >= 0 if zero else v > 0)
            and (hi is None or v <= hi)
        )
    except TypeError:
        ok = False
    if ok and integer:
        ok = float(v).is_integer()
    if not ok:
        if hi is not None:
            raise ArgumentError(
                name,
                f"{{arg}} must be {'an integer' if integer else 'a number'} "
                f"in {'0..' if zero else '(0, '}{hi:g}{'' if zero else ']'}, "
                f"got {v!r}",
            )
        raise ArgumentError(
            name,
            f"{{arg}} must be finite and {'>= 0' if zero else '> 0'}"
            f"{' (an integer)' if integer else ''}, got {v!r}",
        )
    return v


class NativeModel:
    """A compiled physical-knife model for one :class:`SleighParams`.

    Parameters
    ----------
    params : SleighParams
    knife : {"damper", "skate", "wheel"}
    k : float, keyword-only
        Damper: lateral damping ``k`` (force ``-k*v_lat``).
    friction : float, keyword-only
        Skate: lateral friction coefficient (the longitudinal one is MuJoCo's
        minimum, 1e-5); wheel: the isotropic coefficient.
    solref : float, keyword-only
        Contact time constant (damping ratio 1).
    impratio : float, keyword-only
        Ratio of frictional to normal constraint impedance (elliptic cones).
    noslip : int, keyword-only
        ``noslip_iterations`` of MuJoCo's post-solver.  The skate: 1 by default on MuJoCo
        >= 4.2 (:data:`SKATE_NOSLIP`), an integer from 0 to :data:`NOSLIP_MAX`; before 4.2
        0 only.  The wheel: 0 only.  A refused value names the reason
        (:func:`noslip_refusal`).
    load : float, keyword-only
        Normal load ``N`` (gravity on the total mass 1).  The skate's dry drag along the
        blade is ``1e-5*N`` (MuJoCo's minimum friction coefficient ``mjMINMU``).
    servo : float, keyword-only
        The crank servo's natural frequency (critically damped; default 200).
    yoke_solref : float, keyword-only
        The Scotch yoke's pin constraint time constant (damping ratio 1; default 0.008).
    steps_per_period : int, keyword-only
        ``implicit`` steps per period of the drive.
    scene : bool, keyword-only
        Add lights, sky and cameras (``render``).

    Attributes
    ----------
    model : mujoco.MjModel
    spec : mujoco.MjSpec
    settings : dict
        The knife's settings, as used.
    """

    def __init__(
        self,
        params: SleighParams,
        knife: str = "damper",
        *,
        k: float | None = None,
        friction: float | None = None,
        solref: float | None = None,
        impratio: float | None = None,
        noslip: int | None = None,
        load: float | None = None,
        steps_per_period: int | None = None,
        servo: float | None = None,
        yoke_solref: float | None = None,
        scene: bool = False,
    ):
        if knife not in MODEL_FILES:
            raise ArgumentError(
                "knife",
                f"{{arg}} must be one of {', '.join(MODEL_FILES)} for "
                f"a native model; got {knife!r}",
            )
        cls = YOKE_SIMS[knife]
        st: dict = dict(cls.defaults)
        for name, v in (
            ("k", k),
            ("friction", friction),
            ("solref", solref),
            ("impratio", impratio),
            ("noslip", noslip),
            ("load", load),
            ("steps_per_period", steps_per_period),
            ("servo", servo),
            ("yoke_solref", yoke_solref),
        ):
            if v is not None:
                st[name] = v
        _positive("steps_per_period", st["steps_per_period"], integer=True)
        if st["steps_per_period"] < 16:
            raise ArgumentError(
                "steps_per_period", f"{{arg}} must be >= 16, got {st['steps_per_period']!r}"
            )
        st["steps_per_period"] = int(st["steps_per_period"])
        _positive("servo", st["servo"], hi=SETTING_LIMITS["servo"])
        _positive("yoke_solref", st["yoke_solref"], hi=SETTING_LIMITS["yoke_solref"])
        if not cls.contact_knife:
            check_knife(knife, None, st["k"])  # the range of KNIFE_K_LIMITS
        else:
            check_knife(knife, None, st["friction"])
            _positive("solref", st["solref"], hi=SETTING_LIMITS["solref"])
            _positive("impratio", st["impratio"], hi=SETTING_LIMITS["impratio"])
            _positive("load", st["load"], hi=SETTING_LIMITS["load"])
            st["noslip"] = _noslip(knife, st["noslip"])
        self.params, self.knife, self.settings, self.sim_class = params, knife, st, cls
        self.steps_per_period = st["steps_per_period"]
        name = MODEL_FILES[knife]  # scene: models/scene_<model>.xml includes it, lights, cameras
        self.spec = mujoco.MjSpec.from_file(
            os.path.join(MODEL_DIR, name.replace("sleigh_", "scene_") if scene else name)
        )
        self._apply(self.spec, params)
        self.model = self.spec.compile()
        m = self.model
        self.qpos_adr = {m.joint(j).name: int(m.joint(j).qposadr[0]) for j in range(m.njnt)}
        self.dof_adr = {m.joint(j).name: int(m.joint(j).dofadr[0]) for j in range(m.njnt)}
        self.ids = {
            "platform": m.body("platform").id,
            "knife_site": m.site("knife").id,
            "crank": m.body("crank").id,
            "servo": m.actuator("crank").id,
        }
        if not cls.contact_knife:
            self.ids["knife"] = m.actuator("knife").id

    def _apply(self, spec, prm: SleighParams) -> None:
        st = self.settings
        spec.option.timestep = 2 * math.pi / st["steps_per_period"]
        mu, a, s, eps = prm.mu, prm.a, prm.s, prm.eps
        ic = self.crank_inertia = min(CRANK_INERTIA, prm.I0 / 2)
        mw = self.sim_class.wheel_mass
        iw = 0.4 * mw * WHEEL_RADIUS**2
        mp = 1.0 - mu - CRANK_MASS - mw
        cp = ((1.0 - mu) * a - CRANK_MASS * s) / mp
        # inertia about C of everything rigid with the platform equals I0 (the particle's
        # own 1e-6 counted in, as in models/sleigh.xml)
        ip = (
            prm.I0
            - PARTICLE_INERTIA
            - ic
            - CRANK_MASS * (s - a) ** 2
            - mp * (cp - a) ** 2
            - mw * a**2
            - iw
        )
        if mp <= 0 or mu <= FOLLOWER_MASS:
            raise ArgumentError(
                "mu",
                f"{{arg}} must satisfy {FOLLOWER_MASS:g} < mu < "
                f"{1.0 - CRANK_MASS - mw:.6g} for the native {self.knife} model "
                f"(its follower, crank{' and wheel' if mw else ''} masses), "
                f"got mu={mu!r}",
            )
        if ip <= 0:
            raise _native_misfit(self.knife, prm, mw, iw)
        plat = spec.body("platform")
        plat.mass, plat.ipos, plat.inertia = mp, [cp, 0.0, 0.0], [ip] * 3
        body = spec.body("mass")
        body.pos, body.mass, body.inertia = (
            [s, 0.0, 0.0],
            mu - FOLLOWER_MASS,
            [PARTICLE_INERTIA] * 3,
        )
        fol = spec.body("follower")
        fol.pos, fol.mass = [eps, 0.0, 0.0], FOLLOWER_MASS
        crank = spec.body("crank")
        crank.pos, crank.mass, crank.inertia = [s, 0.0, 0.0], CRANK_MASS, [ic] * 3
        spec.site("crank_pin").pos = [eps, 0.0, 0.0]
        spec.geom("crank_arm").fromto = [0, 0, 0.2, max(eps, 1e-3), 0, 0.2]
        for j in ("x", "y"):
            spec.joint(j).damping = [prm.nu1, 0.0, 0.0]
        spec.joint("phi").damping = [prm.nu3, 0.0, 0.0]
        om = st["servo"]
        kp, kv = ic * om**2, 2 * ic * om  # critically damped
        spec.equality("yoke").solref = [st["yoke_solref"], 1.0]
        servo, damp = spec.actuator("crank"), spec.actuator("crank_damper")
        servo.gainprm[0], servo.biasprm[1] = kp, -kp
        damp.gainprm[0], damp.biasprm[2] = kv, -kv
        if not self.sim_class.contact_knife:
            act = spec.actuator("knife")
            act.gainprm[0], act.biasprm[2] = st["k"], -st["k"]
        else:
            spec.option.gravity = [0.0, 0.0, -st["load"]]  # total mass 1: N = load
            spec.option.impratio = st["impratio"]
            spec.option.noslip_iterations = st["noslip"]
            pair = spec.pair(self.knife)
            f = st["friction"]
            pair.friction = self.sim_class.pair_friction(f)
            pair.solref = [st["solref"], 1.0]
        if mw:
            w = spec.body("wheel")
            w.mass, w.inertia = mw, [iw] * 3
        lo, hi = min(0.0, a, s) - 0.4, max(0.0, a, s) + 0.4
        width = max(0.45, 1.15 * eps + 0.15)
        deck = spec.geom("deck")
        deck.pos, deck.size = [(lo + hi) / 2, 0.0, 0.06], [(hi - lo) / 2, width, 0.03]
        half = max(eps, 0.05) + 0.1
        spec.geom("rail").fromto = [s, -half, 0.1, s, half, 0.1]
        # the keyframe: eq 8 from rest at tau = 0
        key = spec.key("start")
        w0 = float(reduced.velocities(0.0, 0.0, 0.0, prm)[1])
        names = [j.name for j in spec.joints]  # every joint has one degree of freedom
        qvel = np.zeros(len(names))
        qvel[names.index("phi")], qvel[names.index("eta")] = w0, eps
        qvel[names.index("theta")] = 1.0
        key.qvel = qvel

    def total_mass(self) -> float:
        """Total mass of the moving bodies (1 for every :class:`SleighParams`)."""
        return float(self.model.body_subtreemass[self.ids["platform"]])

    def inertia_about_R(self) -> float:
        """Moment of inertia about R of the compiled model at ``eta = 0`` (should be ``J``)."""
        m = self.model
        d = mujoco.MjData(m)
        mujoco.mj_forward(m, d)
        tot = 0.0
        for b in range(1, m.nbody):
            r = d.xipos[b] - d.site_xpos[self.ids["knife_site"]]
            tot += m.body_inertia[b, 2] + m.body_mass[b] * (r[0] ** 2 + r[1] ** 2)
        return float(tot)

    def centre_of_mass(self) -> np.ndarray:
        """xi, eta of the centre of mass at ``eta = 0`` (should be ``(D, 0)``)."""
        m = self.model
        d = mujoco.MjData(m)
        mujoco.mj_forward(m, d)
        return d.subtree_com[self.ids["platform"], :2].copy()


class NativeSim(Simulation):
    """A physical knife with the Scotch yoke: one simulation of a :class:`NativeModel`.

    A :class:`.simulation.Simulation`; ``NativeSim(model)`` gives the knife's own subclass
    (:data:`YOKE_SIMS`: :class:`DamperYokeSim`, :class:`SkateSim`, :class:`WheelSim`).

    Parameters
    ----------
    model : NativeModel
        The compiled model.
    p0, q0, tau0, x0, y0, phi0 : float, keyword-only
        The start (:meth:`set_state`): momenta at phase ``tau0`` through eq 8, as
        :class:`.ideal.SleighSim`.
    """

    drive = "yoke"
    advice = "raise --steps-per-period or soften the knife"
    #: The mass of the knife's own rolling part (the wheel's), taken off the platform.
    wheel_mass = 0.0

    @classmethod
    def pair_friction(cls, f: float) -> list:
        """A contact knife's ``<pair>`` friction for the setting ``friction = f``."""
        raise NotImplementedError(f"{cls.__name__} has no contact")

    @classmethod
    def build(cls, params, *, steps_per_period=None, scene=False, **settings) -> Simulation:
        """The knife's native model at ``params`` (:class:`NativeModel`: its settings,
        :attr:`defaults` where not given) and its simulation."""
        return cls(
            NativeModel(
                params, cls.knife, steps_per_period=steps_per_period, scene=scene, **settings
            )
        )

    ignore = (mujoco.mjtWarning.mjWARN_CONTACTFULL,)

    def __new__(cls, model=None, *, p0=0.0, q0=0.0, tau0=0.0, x0=0.0, y0=0.0, phi0=0.0):
        if cls is NativeSim:
            if not isinstance(model, NativeModel):
                raise TypeError(
                    f"NativeSim needs a compiled NativeModel, got {type(model).__name__}"
                )
            cls = YOKE_SIMS[model.knife]
        return super().__new__(cls)

    def __init__(
        self,
        model: NativeModel,
        *,
        p0: float = 0.0,
        q0: float = 0.0,
        tau0: float = 0.0,
        x0: float = 0.0,
        y0: float = 0.0,
        phi0: float = 0.0,
    ):
        super().__init__(model)
        self._servo_act = self.model.actuator_actadr[model.ids["servo"]]
        self.set_state(p0=p0, q0=q0, tau0=tau0, x0=x0, y0=y0, phi0=phi0, fresh=True)

    def set_state(
        self,
        *,
        p0: float,
        q0: float,
        tau0: float = 0.0,
        x0: float = 0.0,
        y0: float = 0.0,
        phi0: float = 0.0,
        fresh: bool = False,
    ) -> None:
        """Set the state from ``(p0, q0)`` at ``tau0`` (eq 8) and the yoke at ``theta = tau0``.

        With ``fresh=False`` the vertical slide (contact settling) is kept as it is; with
        ``fresh=True`` it starts at 0, the contact touching but not loaded (the load builds up
        within a contact time constant; docs/guides/knives.md, "Choices in the code", says why).
        """
        eps = self.params.eps
        d, qj, vj = self.data, self._q, self._v
        z = (float(qj["z"][0]), float(vj["z"][0])) if "z" in qj and not fresh else None
        if fresh:
            mujoco.mj_resetData(self.model, d)
        else:
            d.qpos[:] = 0.0
            d.qvel[:] = 0.0
            d.act[:] = 0.0
        self._e_start = None
        u, _ = self._set_platform(p0=p0, q0=q0, tau0=tau0, x0=x0, y0=y0, phi0=phi0)
        S, C = math.sin(tau0), math.cos(tau0)
        qj["follow"][0], vj["follow"][0] = eps * (C - 1.0), -eps * S
        qj["theta"][0], vj["theta"][0] = tau0, 1.0
        self._velocity_change(u)
        if z is not None:
            qj["z"][0], vj["z"][0] = z
        d.act[self._servo_act] = tau0
        d.ctrl[:] = self.model.key_ctrl[0]
        mujoco.mj_forward(self.model, d)

    def _spin(self) -> float:
        """The crank's own spin ``I_c*theta'`` (eq 4's ``q`` is the paper's bodies')."""
        return self.sm.crank_inertia * self._v["theta"][0]

    def crank(self) -> float:
        """Crank angle ``theta`` (should follow ``tau``)."""
        return float(self._q["theta"][0])

    def crank_lag(self) -> float:
        """``theta - tau``: how far the yoke's servo lags the drive's phase."""
        return self.crank() - self.tau


class _DamperKnife:
    """The lateral damper's facts, shared by its two drives (:class:`DamperYokeSim`,
    :class:`DamperSim`)."""

    knife = "damper"
    physical = True
    #: Recommended settings (README): the lateral damping ``k``, the steps per period; the
    #: yoke's servo and pin time constant.
    defaults: Mapping[str, float] = MappingProxyType(
        dict(k=1000.0, steps_per_period=1600, servo=200.0, yoke_solref=0.008)
    )
    sweeps: tuple[str, ...] = ("k",)
    k_name: str | None = "k"
    #: ``knife_k``'s range ``(lo, hi)``, ``lo < k <= hi``: any ``k > 0``; up to 1e12 the exact
    #: drive's matrix ``M - h*qDeriv`` stays far from overflow, at 1e308 its solve divides by
    #: inf.
    k_limits: tuple[float, float] | None = (0.0, 1e12)
    drive_refusals: Mapping[str, str] = MappingProxyType({})

    @classmethod
    def check_k(cls, k) -> str | None:
        lo, hi = _DamperKnife.k_limits or (0.0, 0.0)
        ok = isinstance(k, (int, float)) and math.isfinite(k) and lo < k <= hi
        return None if ok else f"{lo:g} < k <= {hi:g} (the damping k)"


#: Why a contact knife is not built with the exact drive (``{arg0}``: the drive, ``{arg1}``:
#: the knife; ``{knife}`` filled in by each class).
_CONTACT_PRESCRIBED = (
    "{{arg0}} prescribed works with {{arg1}} ideal or damper, not {knife}: its contact force "
    "is known only after MuJoCo's constraint solver, after the drive is computed (use "
    "{{arg0}} yoke)"
)


class DamperYokeSim(_DamperKnife, NativeSim):
    """The native lateral damper with the yoke (``models/sleigh_native.xml``).

    Parameters
    ----------
    model : NativeModel
    p0, q0, tau0, x0, y0, phi0 : float, keyword-only
        The start, as :class:`NativeSim`.
    """

    model_file = "sleigh_native.xml"

    def contact(self) -> tuple[float, float, float, int]:
        """``(F, nan, nan, 0)``: the damper's lateral force over the last step
        (:func:`damper_force`)."""
        # -k*v_lat with v_R at the step's end and the lateral axis of the last step's start
        # (the mean of the axes at the second-to-last step's start and at the end: the
        # implicit step's force is exactly -k times the slip on that axis; the other axes'
        # errors: docs/guides/knives.md, "Choices in the code")
        F = damper_force(self.model, self.data, self._site, self.sm.ids["knife"], self._e_start)
        return F, math.nan, math.nan, 0


class SkateSim(NativeSim):
    """The skate: a tilted capsule on the floor, lateral friction (``models/sleigh_skate.xml``).

    Parameters
    ----------
    model : NativeModel
    p0, q0, tau0, x0, y0, phi0 : float, keyword-only
        The start, as :class:`NativeSim`.
    """

    knife = "skate"
    contact_knife = True
    model_file = "sleigh_skate.xml"
    #: Recommended settings (README).  The normal load 4 lets the cone hold
    #: ``friction * load = 40`` across the blade, above Fig 10g's largest ``|F|`` (26), so
    #: that it never slides nor lifts off there; its dry drag along the blade, ``1e-5 *
    #: load``, makes Fig 2's steady ``p`` 16 % low (README).
    defaults = MappingProxyType(dict(_CONTACT, noslip=SKATE_NOSLIP))
    sweeps: tuple[str, ...] = ("friction", "solref", "impratio")
    k_name = "friction"
    #: ``knife_k``'s range ``(lo, hi)``, ``lo <= f <= hi``: MuJoCo clamps a friction
    #: coefficient below ``mjMINMU``; above 1e6 the cone's anisotropy is beyond what the
    #: solver resolves at tolerance 1e-15.
    k_limits = (mujoco.mjMINMU, 1e6)
    drive_refusals = MappingProxyType({"prescribed": _CONTACT_PRESCRIBED.format(knife="skate")})

    @classmethod
    def check_k(cls, k) -> str | None:
        lo, hi = cls.k_limits or (0.0, 0.0)
        ok = isinstance(k, (int, float)) and math.isfinite(k) and lo <= k <= hi
        return None if ok else f"{lo:g} <= friction <= {hi:g}"

    @classmethod
    def pair_friction(cls, f: float) -> list:
        """Lateral ``f``, along the blade MuJoCo's minimum ``mjMINMU``."""
        return [mujoco.mjMINMU, f, 0, 0, 0]

    @classmethod
    def noslip_refusal(cls) -> str | None:
        """Before MuJoCo 4.2 (:data:`NOSLIP_MUJOCO`) the noslip post-solver leaves the
        skate's cone (docs/guides/knives.md, "MuJoCo versions")."""
        if MUJOCO < NOSLIP_MUJOCO:
            return f"{NOSLIP_OLD}; this is MuJoCo {mujoco.__version__} (upgrade to 4.2 or newer)"
        return None

    def _cone_use(self, f6, c) -> float:
        """The share of the lateral friction in use: ``|f_lat| / mu_lat``, per unit normal."""
        return abs(f6[2]) / c.friction[1]

    def contact(self) -> tuple[float, float, float, int]:
        """``(F, N, use, n)``: the floor's lateral force on the platform, its normal force,
        the largest share of the lateral friction cone in use, the number of contacts."""
        d, m = self.data, self.model
        # the floor is the only external body: its force on the platform is the constraint
        # force on the world-frame slides x, y, z (the yoke's connect is internal)
        e_eta = d.site_xmat[self._site].reshape(3, 3)[:, 1]
        fx, fy, N = (float(d.joint(j).qfrc_constraint[0]) for j in ("x", "y", "z"))
        F = fx * e_eta[0] + fy * e_eta[1]
        use = 0.0
        f6 = np.zeros(6)
        for i in range(d.ncon):
            mujoco.mj_contactForce(m, d, i, f6)
            if f6[0] > 0:
                use = max(use, self._cone_use(f6, d.contact[i]) / f6[0])
        return F, N, use, int(d.ncon)


class WheelSim(SkateSim):
    """The wheel: a sphere rolling on an axle along the lateral axis
    (``models/sleigh_wheel.xml``), isotropic friction.

    Parameters
    ----------
    model : NativeModel
    p0, q0, tau0, x0, y0, phi0 : float, keyword-only
        The start, as :class:`NativeSim`.
    """

    knife = "wheel"
    model_file = "sleigh_wheel.xml"
    wheel_mass = WHEEL_MASS
    defaults = MappingProxyType(dict(_CONTACT, load=0.1))
    sweeps = ("friction", "solref")
    drive_refusals = MappingProxyType({"prescribed": _CONTACT_PRESCRIBED.format(knife="wheel")})

    @classmethod
    def pair_friction(cls, f: float) -> list:
        """Isotropic ``f``."""
        return [f, f, 0, 0, 0]

    @classmethod
    def noslip_refusal(cls) -> str | None:
        """Always (docs/guides/knives.md, "MuJoCo versions")."""
        return (
            "MuJoCo's noslip post-solver changes the wheel's errors by under 0.1 % (Fig 2, "
            "Fig 10g): it does not help"
        )

    def _cone_use(self, f6, c) -> float:
        return math.hypot(f6[1], f6[2]) / c.friction[0]

    def _velocity_change(self, du: float) -> None:
        """Rolling: the wheel's spin follows R's longitudinal speed."""
        self._v["spin"][0] += du / WHEEL_RADIUS


def damper_model(
    params: SleighParams, *, k: float | None = None, steps_per_period: int | None = None
) -> SleighModel:
    """The damper with the exact drive: :class:`.fullbody.SleighModel` with ``knife_k``
    (``models/sleigh_damper.xml``), at the recommended settings where not given.

    Parameters
    ----------
    params : SleighParams
    k : float, optional, keyword-only
        The lateral damping.
    steps_per_period : int, optional, keyword-only

    Returns
    -------
    SleighModel

    Raises
    ------
    ValueError
        ``k`` out of :data:`KNIFE_K_LIMITS`, fewer than 16 steps a period.
    """
    st = dict(_DamperKnife.defaults)
    if k is not None:
        st["k"] = k
    if steps_per_period is not None:
        st["steps_per_period"] = steps_per_period
    check_knife("damper", "prescribed", st["k"])
    _positive("steps_per_period", st["steps_per_period"], integer=True)
    if st["steps_per_period"] < 16:
        raise ArgumentError(
            "steps_per_period", f"{{arg}} must be >= 16, got {st['steps_per_period']!r}"
        )
    return SleighModel(params, steps_per_period=int(st["steps_per_period"]), knife_k=float(st["k"]))


class DamperSim(_DamperKnife, SleighSim):
    """The damper with the exact drive: one simulation of :func:`damper_model`'s model.

    The drive force comes from the compiled callback's second branch (``_damper_drive``:
    the implicit integrator's own matrix), so each step ends on ``eta = eps*sin(tau)``.

    Parameters
    ----------
    model : SleighModel
    p0, q0, tau0, x0, y0, phi0 : float, keyword-only
        The start, as :class:`.ideal.SleighSim`.
    """

    force_from_start = False
    model_file = "sleigh_damper.xml"
    default_drive = False

    @classmethod
    def build(cls, params, *, steps_per_period=None, scene=False, **settings) -> Simulation:
        """The damper with the exact drive at ``params`` (:func:`damper_model`).

        Raises
        ------
        ArgumentError
            ``scene`` (the model has no scene to render), a yoke setting other than its
            default.
        """
        if scene:
            raise ArgumentError(
                ("drive", "knife"),
                "{arg0} prescribed with {arg1} damper cannot be rendered: use {arg0} yoke",
            )
        for n in YOKE_SETTINGS:  # the exact drive has no yoke: its defaults pass, others not
            if n in settings and settings.pop(n) != cls.defaults[n]:
                raise ArgumentError(
                    (n, "drive"), "{arg0} is a setting of the Scotch yoke: use {arg1} yoke"
                )
        return cls(damper_model(params, steps_per_period=steps_per_period, **settings))

    def _check_step(self) -> None:
        """The callback installed, and an implicit integrator (the drive is solved for it).

        Raises
        ------
        ConstraintLost
        errors.ModelError
            The integrator was set to another one in Python.
        """
        super()._check_step()
        if self.model.opt.integrator not in (
            mujoco.mjtIntegrator.mjINT_IMPLICIT,
            mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
        ):
            raise ModelError(
                "the damper model's exact drive is solved for the implicit "
                "integrators: set opt.integrator to implicit or implicitfast"
            )

    def contact(self) -> tuple[float, float, float, int]:
        """``(F, nan, nan, 0)``: the damper's lateral force over the last step
        (:func:`damper_force`)."""
        return (
            damper_force(self.model, self.data, self._site, self.sm.ids["knife"], self._e_start),
            math.nan,
            math.nan,
            0,
        )


def damper_force(m, d, site: int, act: int, e_start) -> float:
    """The damper's lateral force over the last step, ``-k*v_lat``: ``v_lat`` is R's world
    velocity now (the step's end) on the mean of ``e_start`` and the lateral axis now, or the
    actuator's own force when ``e_start`` is None.

    :meth:`.simulation.Simulation.step` saves ``e_start`` after all but the last of its
    ``n`` steps, when ``site_xmat`` still holds the kinematics of the START of the step just
    taken (``mj_step`` evaluates, then integrates): for ``n > 1`` it is the axis at the start
    of the second-to-last step, so the mean is the axis at the start of the last step to
    second order in ``w*h``.  That is the axis the implicit step holds the damper along: its
    force over the step is exactly ``-k`` times :meth:`.simulation.Simulation.slip`, which
    this equals to ``O(k*u*(w*h)**2)``.  (Not halfway through the step; for ``n = 1`` the
    mean is halfway, off the slip by about ``k*u*w*h/2``.)

    Parameters
    ----------
    m, d : mujoco.MjModel, mujoco.MjData
    site, act : int
        Ids of the knife site and of the damper actuator (its ``gainprm[0]`` is ``k``).
    e_start : ndarray, shape (3,), or None
    """
    if e_start is None:
        return float(d.actuator_force[act])
    v = np.zeros(6)
    mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_SITE, site, v, 0)
    e_mid = e_start + d.site_xmat[site].reshape(3, 3)[:, 1]
    e_mid /= np.linalg.norm(e_mid)
    return -float(m.actuator_gainprm[act, 0]) * float(v[3:] @ e_mid)


#: The realizations: ``(knife, drive)`` to its simulation class, the one table the knives'
#: facts are read from (each class carries its model file, defaults, sweeps, ``knife_k``
#: and its range, its refusals and its builder; as scipy's ``METHODS`` maps a name to an
#: ``OdeSolver`` class).  The tables below are views of it.
REALIZATIONS: dict[tuple[str, str], type[Simulation]] = {
    (c.knife, c.drive): c for c in (SleighSim, DamperSim, DamperYokeSim, SkateSim, WheelSim)
}
#: Each knife's class with its default drive.
_KNIFE = {c.knife: c for c in REALIZATIONS.values() if c.default_drive}
#: Knife-edge realizations (``ideal`` is :mod:`.ideal`'s exact multiplier).
KNIVES = tuple(_KNIFE)
#: Drive realizations.
DRIVES = tuple(dict.fromkeys(d for _, d in REALIZATIONS))
_PHYSICAL = [k for k, c in _KNIFE.items() if c.physical]
#: Sweepable stiffness parameters of each physical knife.
SWEEPS = {k: _KNIFE[k].sweeps for k in _PHYSICAL}
#: The MJCF file of each physical knife (with the yoke).
MODEL_FILES = {k: c.model_file for (k, d), c in REALIZATIONS.items() if d == "yoke"}
#: Recommended settings of each physical knife (its class's ``defaults``; README).
DEFAULTS: dict[str, dict] = {k: dict(_KNIFE[k].defaults) for k in _PHYSICAL}
#: The setting each physical knife's ``knife_k`` gives: the damper's ``k``, a contact's
#: friction.
K_NAMES = {k: _KNIFE[k].k_name for k in _PHYSICAL}
#: ``knife_k``'s range ``(lo, hi)`` of each physical knife (its class's ``k_limits``).
KNIFE_K_LIMITS = {k: _KNIFE[k].k_limits for k in _PHYSICAL}
#: The simulation class of each physical knife with the yoke.
YOKE_SIMS: dict[str, type[NativeSim]] = {
    k: c for (k, _), c in REALIZATIONS.items() if issubclass(c, NativeSim)
}


def knife_class(knife: str) -> type[Simulation]:
    """The class of ``knife`` with its default drive (:data:`REALIZATIONS`), whose
    attributes hold the knife's facts.

    Parameters
    ----------
    knife : str

    Returns
    -------
    type

    Raises
    ------
    ArgumentError
        An unknown knife, naming ``knife``.
    """
    check_knife(knife)
    return _KNIFE[knife]


def make_sim(
    params: SleighParams,
    *,
    knife: str = "ideal",
    drive: str | None = None,
    steps_per_period: int | None = None,
    scene: bool = False,
    knife_k: float | None = None,
    p0: float = 0.0,
    q0: float = 0.0,
    tau0: float = 0.0,
    x0: float = 0.0,
    y0: float = 0.0,
    phi0: float = 0.0,
    **settings,
) -> Simulation:
    """The one factory: a (knife, drive) pair to its simulation, built and set at ``(p0, q0)``.

    Parameters
    ----------
    params : SleighParams
    knife : {"ideal", "damper", "skate", "wheel"}, keyword-only
    drive : {"prescribed", "yoke"}, optional, keyword-only
        Default ``prescribed`` for ``ideal``, ``yoke`` otherwise.
    steps_per_period : int, optional, keyword-only
        Steps per period of the drive (default: 400 for the ideal knife, the physical knife's
        recommended :data:`DEFAULTS`).
    scene : bool, keyword-only
        Floor, lights and cameras for rendering (not with ``damper, prescribed``).
    knife_k : float, optional, keyword-only
        The damper's ``k`` or a contact's friction coefficient (shorthand for ``k=`` or
        ``friction=``).
    p0, q0, tau0 : float, keyword-only
        Initial momenta and phase (eq 8).
    x0, y0, phi0 : float, keyword-only
        Initial position of R and heading.
    **settings
        A physical knife's settings (:class:`NativeModel`'s keywords: ``k``,
        ``friction``, ``solref``, ``impratio``, ``noslip``, ``load``).

    Returns
    -------
    Simulation

    Raises
    ------
    ValueError
        An unknown or impossible pair, settings the realization does not have or out of
        range, parameters the MuJoCo model cannot hold.
    """
    drive = check_knife(knife, drive, knife_k)
    cls = REALIZATIONS[(knife, drive)]
    if knife_k is not None:
        settings[str(cls.k_name)] = knife_k
    sim = cls.build(params, steps_per_period=steps_per_period, scene=scene, **settings)
    sim.set_state(p0=p0, q0=q0, tau0=tau0, x0=x0, y0=y0, phi0=phi0)
    return sim


def simulate(
    params: SleighParams,
    knife: str,
    *,
    p0: float = 0.0,
    q0: float = 0.0,
    periods: int = 1,
    samples: int = 16,
    quiet: bool = True,
    model: NativeModel | None = None,
    drive: str = "yoke",
    **settings,
) -> dict:
    """Run a physical-knife model and sample it like :func:`reduced.trajectory`.

    Parameters
    ----------
    params : SleighParams
    knife : {"damper", "skate", "wheel"}
    p0, q0 : float
        Momenta from which it starts at ``tau = 0``.
    periods, samples : int
        Length, and samples per period (must divide the steps per period).
    quiet : bool
        No progress bar.
    model : NativeModel, optional
        Reuse a compiled model (``drive="yoke"`` only).
    drive : {"yoke", "prescribed"}
        ``prescribed`` (damper only): :class:`DamperSim`.
    **settings
        :class:`NativeModel`'s keywords (``k``, ``friction``, ``solref``, ...).

    Returns
    -------
    dict
        :func:`.simulation.sample`'s columns (``tau, p, q, x, y, phi, F, N, use, ncon,
        slip, eta_error, crank_error`` of shape ``(periods*samples + 1,)``, ``poincare_p,
        poincare_q`` of shape ``(periods + 1,)``, ``steps_per_period``,
        ``mujoco_steps_per_s``) and ``settings`` (as used).

    Raises
    ------
    ValueError
        A knife other than damper, skate, wheel, a drive other than yoke, prescribed (or
        one the knife cannot run), ``model`` with the exact drive, or settings out of
        range.
    """
    if knife not in MODEL_FILES:
        raise ArgumentError(
            "knife",
            f"{{arg}} must be one of {', '.join(MODEL_FILES)} for a physical knife; got {knife!r}",
        )
    check_knife(knife, drive)
    if model is not None and drive != "yoke":
        raise ValueError("model= reuses a yoke model: it works with drive='yoke' only")
    periods = check_run(
        periods,
        samples,
        (
            model.steps_per_period
            if model
            else int(settings.get("steps_per_period") or DEFAULTS[knife]["steps_per_period"])
        ),
    )
    if model is not None:
        sim = NativeSim(model, p0=p0, q0=q0)
    else:
        sim = make_sim(params, knife=knife, drive=drive, p0=p0, q0=q0, **settings)
    check_samples_divide(samples, sim.steps_per_period)
    desc = f"mujoco {knife}" + ("+prescribed" if drive == "prescribed" else "")
    cols = sample(sim, periods=periods, samples=samples, quiet=quiet, desc=desc)
    cols["settings"] = sim.settings
    return cols


def check_run(periods, samples: int = 16, steps_per_period: int = 1600, *, names="periods") -> int:
    """Refuse a native run beyond :mod:`.limits` (MuJoCo steps, sampled memory), in O(1).

    Parameters
    ----------
    periods, samples, steps_per_period : int
        The run.
    names : str or tuple of str, keyword-only
        The argument(s) that set the periods, named in the refusal (an
        :class:`ArgumentError`).

    Returns
    -------
    int
        ``periods``.
    """
    if not (float(periods) >= 1 and float(periods).is_integer()):
        raise ArgumentError(names, f"{{arg}} must be an integer >= 1, got {periods!r}")
    limits.check_work(
        float(periods) * steps_per_period,
        names=names,
        what="MuJoCo steps",
        limit=limits.MAX_MUJOCO_STEPS,
        detail=f"{steps_per_period} a period",
    )
    limits.check_memory(8.0 * 30 * (float(periods) * samples + 1), names=names)
    return int(periods)


def _rel(a, b):
    scale = np.abs(b).max()
    return float(np.abs(a - b).max() / scale) if scale > 0 else float(np.abs(a - b).max())


def summarize(
    full: dict, red, *, contact: bool, force_from_start: bool = False, k: float | None = None
) -> dict:
    """The comparison keys of one full-body run (:func:`.simulation.sample`) against the
    reduced trajectory ``red``.

    Parameters
    ----------
    full : dict
        :func:`.simulation.sample`'s columns.
    red : Trajectory
        The reduced run at the same samples.
    contact : bool, keyword-only
        The knife is a contact (normal force and friction cone are reported).
    force_from_start : bool, keyword-only
        The reaction force is compared from the first sample (an exact multiplier) rather
        than the second (a physical knife's force builds up in the first step).
    k : float, optional, keyword-only
        The damper's gain, for ``slip_force_consistency``.

    Returns
    -------
    dict
        The keys below and the errors of :func:`validate`.

    The slip keys: ``slip_speed_max``, ``slip_speed_rms`` of the physical slip (the sample's
    ``slip``: R's velocity on the lateral axis at the start of the last step,
    :meth:`.simulation.Simulation.slip`); ``slip_end_axis_max`` on the axis at its end, which
    adds about ``u*w*h`` (the ideal knife's ``constraint_residual_max``: its multiplier holds
    the velocity there); for the damper (``k`` given) ``slip_force_consistency``,
    ``max|slip + F_ref/k| / max|F_ref/k|`` from the second sample on, ``F_ref`` eq 10a's
    reaction force along the reduced run (``red.F``) at the same phases (the damper's force
    over a step is ``-k`` times that slip), else None.
    """
    slip = np.abs(full["slip"])
    slip_end = np.abs(full["slip_end_axis"])
    late = slice(1, None)  # contact statistics after the first step (the contact loads then)
    tail = max(1, (len(full["poincare_p"]) - 1) // 10)
    out = {
        "p_rel_err": _rel(full["p"], red.p),
        "q_rel_err": _rel(full["q"], red.q),
        # from the second sample on: a physical knife's force builds up from 0 in the first step
        "F_rel_err": _rel(full["F"], red.F) if force_from_start else _rel(full["F"][1:], red.F[1:]),
        "xy_rel_err": _rel(np.concatenate([full["x"], full["y"]]), np.concatenate([red.x, red.y])),
        "p_end": float(full["p"][-1]),
        "p_end_reduced": float(red.p[-1]),
        # the strobed p averaged over the last tenth of the run (the steady level at Fig 2)
        "p_steady": float(full["poincare_p"][-tail:].mean()),
        "p_steady_reduced": float(red.poincare_p[-tail:].mean()),
        "slip_speed_max": float(slip.max()),
        "slip_speed_rms": float(np.sqrt((slip**2).mean())),
        "slip_end_axis_max": float(slip_end.max()),
        "slip_force_consistency": _rel(full["slip"][1:], -red.F[1:] / k) if k else None,
        "constraint_residual_max": float(slip_end.max()),
        "drive_residual_max": float(np.abs(full["eta_error"]).max()),
        "crank_lag_max": float(np.abs(full["crank_error"]).max()),
        "normal_force_min": float(np.where(full["ncon"] > 0, full["N"], 0.0)[late].min())
        if contact
        else None,
        "friction_saturated_fraction": float((full["use"][late] >= SATURATION).mean())
        if contact
        else None,
        "friction_use_max": float(np.nanmax(full["use"][late])) if contact else None,
        "steps_per_period": int(full["steps_per_period"]),
        "mujoco_steps_per_s": float(full["mujoco_steps_per_s"]),
    }
    lifted = contact and bool((full["ncon"][late] == 0).any() or out["normal_force_min"] <= 0)
    # the share of the samples after the first with the blade off the floor: no contact, or
    # a normal force <= 0
    out["lifted_off_fraction"] = (
        float(((full["ncon"][late] == 0) | (full["N"][late] <= 0)).mean()) if contact else None
    )
    sliding = contact and out["friction_saturated_fraction"] > 0
    out["lifted_off"] = lifted
    out["sliding"] = sliding
    bad = []
    if sliding:
        bad.append(
            f"slides (lateral friction saturated in "
            f"{out['friction_saturated_fraction']:.1%} of samples)"
        )
    if lifted:
        bad.append(
            f"lifts off (no contact in {(full['ncon'][late] == 0).mean():.1%} of "
            f"samples, normal force down to {out['normal_force_min']:.3g})"
        )
    if not out["p_rel_err"] <= FOLLOW_TOL:  # nan included
        bad.insert(
            0,
            f"does not follow the reduced model (p error {out['p_rel_err']:.3g} > {FOLLOW_TOL:g})",
        )
    out["knife_verdict"] = " and ".join(bad) if bad else "holds"
    return out


@dataclass(frozen=True)
class Comparison:
    """One full-body run against the reduced model from the same state (:func:`validate`).

    The relative errors are the largest absolute difference over the run divided by the
    largest magnitude of that quantity in the reduced run.  :meth:`to_dict` gives the
    JSON of ``validate --json``; :func:`.crossval.verdict` reads the ideal knife's.

    Parameters
    ----------
    p_rel_err, q_rel_err, F_rel_err, xy_rel_err : float
        The errors of ``p``, ``q``, the knife's reaction force (eq 10a's; from the second
        sample on for a physical knife, whose force builds up in the first step) and the
        path of R.
    p_end, p_end_reduced : float
        ``p`` at the end of the run, full body and reduced model.
    p_steady, p_steady_reduced : float
        The strobed ``p`` averaged over the last tenth of the run (the steady level at
        Fig 2), full body and reduced model.
    slip_speed_max, slip_speed_rms : float
        The physical slip: R's velocity on the knife's lateral axis at the start of the
        last step (:meth:`.simulation.Simulation.slip`).
    slip_end_axis_max : float
        The same on the axis at the step's end, which adds about ``u*w*h``.
    slip_force_consistency : float or None
        Damper only (else None): ``max|slip + F_ref/k| / max|F_ref/k|``, ``F_ref`` eq 10a's
        force along the reduced run (:func:`summarize`).
    constraint_residual_max : float
        The largest lateral speed of R on the knife's axis at the step's end.
    drive_residual_max : float
        The largest ``|eta - eps*sin(tau)|``.
    crank_lag_max : float
        The largest lag of the yoke's crank behind the drive (0 for a prescribed drive).
    normal_force_min, friction_saturated_fraction, friction_use_max : float or None
        Contacts only (else None): the smallest normal force, the share of the samples
        with the lateral friction saturated (use ``>=`` :data:`SATURATION`) and the
        largest use of the friction cone, after the first step.
    steps_per_period : int
        MuJoCo's steps a period.
    mujoco_steps_per_s : float
        Steps over the seconds spent stepping.
    lifted_off_fraction : float or None
        Contacts only: the share of the samples after the first with the blade off the
        floor (no contact, or a normal force ``<= 0``).
    lifted_off, sliding : bool
        The blade left the floor / the lateral friction saturated somewhere.
    knife_verdict : str
        ``"holds"``, or how the knife fails (follows not, slides, lifts off).
    knife, drive : str
        The realization (:data:`REALIZATIONS`).
    settings : dict
        The realization's settings as used (:attr:`.simulation.Simulation.settings`).
    periods : int
        Length of the run.
    p0, q0 : float
        The start, at ``tau = 0``.
    params : dict
        :meth:`SleighParams.as_dict`.
    separation_period : float or None
        The first sample, in periods, where ``p`` or ``q`` differs from the reduced run by
        more than :data:`SEPARATION` of its largest value (None where they never do).
    agreement_before_separation : float
        The largest such deviation over the first half of the time before it (the whole
        run where they never part).
    lyapunov_reduced : float or None
        Where the runs part, the reduced model's largest exponent from the same start
        (ideal knife only; None otherwise or where the orbit escapes).
    """

    p_rel_err: float
    q_rel_err: float
    F_rel_err: float
    xy_rel_err: float
    p_end: float
    p_end_reduced: float
    p_steady: float
    p_steady_reduced: float
    slip_speed_max: float
    slip_speed_rms: float
    slip_end_axis_max: float
    slip_force_consistency: float | None
    constraint_residual_max: float
    drive_residual_max: float
    crank_lag_max: float
    normal_force_min: float | None
    friction_saturated_fraction: float | None
    friction_use_max: float | None
    steps_per_period: int
    mujoco_steps_per_s: float
    lifted_off_fraction: float | None
    lifted_off: bool
    sliding: bool
    knife_verdict: str
    knife: str
    drive: str
    settings: dict
    periods: int
    p0: float
    q0: float
    params: dict
    separation_period: float | None
    agreement_before_separation: float
    lyapunov_reduced: float | None

    def to_dict(self) -> dict:
        """The keys and values, for the JSON (``validate --json``).

        Returns
        -------
        dict
            Every field by name (a copy: ``settings`` and ``params`` are copied too).
        """
        out = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        out["settings"], out["params"] = dict(self.settings), dict(self.params)
        return out


#: The automatic step choice of a physical knife (:func:`stable_steps`): probes of this many
#: periods from each probe state.
PROBE_PERIODS = 2
#: Where the recommended steps fail a probe, the first doubling that passes is raised by this
#: factor (to a multiple of 160): the margin over the probed states.
PROBE_MARGIN = 1.5
#: :func:`stable_steps` gives up above this many steps a period.
MAX_AUTO_STEPS = 204800


def _probe_ok(params, knife, drive, steps, p0, q0, settings) -> bool:
    sim = make_sim(
        params, knife=knife, drive=drive, steps_per_period=steps, p0=p0, q0=q0, **settings
    )
    try:
        for _ in range(PROBE_PERIODS):
            sim.step(steps)
    except MuJoCoWarning:
        return False
    return True


def stable_steps(
    params: SleighParams,
    *,
    knife: str,
    starts,
    drive: str | None = None,
    settings: dict | None = None,
    steps: int | None = None,
) -> int:
    """Steps per period at which a physical knife runs stably at a point.

    A knife's stiffness (the damper's ``k``, a contact's time constant) and the point's
    rates (how fast the platform turns and slides) together bound MuJoCo's step: the damper
    with ``k = 1000`` holds 1600 steps a period at Fig 10g but not at Fig 10i.  Starting
    from ``steps`` (default: the knife's recommended :data:`DEFAULTS`), the count is
    doubled until a probe of :data:`PROBE_PERIODS` periods from every state of ``starts``
    runs without a MuJoCo warning; where the recommended count already passes it is kept,
    otherwise the passing count is raised by :data:`PROBE_MARGIN`.

    Parameters
    ----------
    params : SleighParams
    knife : {"damper", "skate", "wheel"}
    starts : sequence of (float, float)
        States ``(p, q)`` at ``tau = 0`` that the run will pass (its start, points of the
        reduced orbit).
    drive, settings
        As :func:`make_sim`.
    steps : int, optional
        The first count tried.

    Returns
    -------
    int
        A multiple of 160 (or ``steps`` itself).

    Raises
    ------
    ArgumentError
        Naming ``steps_per_period`` when no count up to :data:`MAX_AUTO_STEPS` passes.
    """
    settings = dict(settings or {})
    settings.pop("steps_per_period", None)
    base = int(steps or DEFAULTS[knife]["steps_per_period"])
    n = base
    while not all(
        _probe_ok(params, knife, drive, n, float(p), float(q), settings) for p, q in starts
    ):
        n *= 2
        if n > MAX_AUTO_STEPS:
            raise ArgumentError(
                "steps_per_period",
                f"the {knife} is unstable at every step count up to {MAX_AUTO_STEPS} a period "
                "at this point: soften the knife or give {arg}",
            )
    return base if n == base else int(160 * math.ceil(PROBE_MARGIN * n / 160))


def probe_states(params: SleighParams, p0: float, q0: float, periods: int, trajectory=None) -> list:
    """States a run of ``periods`` from ``(p0, q0)`` passes, for :func:`stable_steps`: its
    start and the reduced orbit at a quarter, half and three quarters of the run (at
    ``tau = 0``; from ``trajectory``'s strobe points, a :func:`.reduced.trajectory` of that
    run, where the caller has one).

    Parameters
    ----------
    params : SleighParams
    p0, q0 : float
    periods : int
    trajectory : Trajectory, optional

    Returns
    -------
    list of tuple
        ``(p, q)`` each.
    """
    if trajectory is not None:
        pts = np.column_stack([trajectory.poincare_p, trajectory.poincare_q])
    else:
        pts = reduced.poincare_map(params, p0, q0, max(int(periods), 1), on_escape="truncate")
    idx = sorted({0, *(len(pts) * f // 4 for f in (1, 2, 3))})
    return [(float(pts[i][0]), float(pts[i][1])) for i in idx if i < len(pts)]


def default_steps(
    params: SleighParams,
    *,
    knife: str,
    p0: float,
    q0: float,
    periods: int,
    samples: int = 16,
    trajectory=None,
    multiple: int | None = None,
    drive: str | None = None,
    settings: dict | None = None,
) -> int:
    """Steps per period of a run when none are given: :func:`auto_steps` for the ideal
    knife (from the run itself, a multiple of ``multiple``, by default of
    ``lcm(80, samples)``); for a physical knife its recommended ones (:data:`DEFAULTS`),
    raised by :func:`stable_steps` where they are unstable at the run's states.

    Parameters
    ----------
    params : SleighParams
    knife : str, keyword-only
    p0, q0 : float, keyword-only
    periods, samples : int, keyword-only
        The run.
    trajectory : Trajectory, optional, keyword-only
        The run's reduced trajectory, where the caller has one.
    multiple : int, optional, keyword-only
    drive : str, optional, keyword-only
    settings : dict, optional, keyword-only

    Returns
    -------
    int
    """
    check_knife(knife, drive)
    if not _KNIFE[knife].physical:
        return auto_steps(
            params,
            p0,
            q0,
            periods,
            multiple=multiple or math.lcm(80, samples),
            trajectory=trajectory if samples == 16 else None,
        )
    return stable_steps(
        params,
        knife=knife,
        starts=probe_states(params, p0, q0, periods, trajectory),
        drive=drive,
        settings=settings,
    )


def validate(
    params: SleighParams,
    knife: str = "ideal",
    *,
    p0: float = 0.0,
    q0: float = 0.0,
    periods: int = 100,
    samples: int = 16,
    steps_per_period: int | None = None,
    quiet: bool = True,
    knife_k: float | None = None,
    drive: str | None = None,
    **settings,
) -> Comparison:
    """Run the full body and the reduced model from the same state and compare them.

    Parameters
    ----------
    params : SleighParams
    knife : {"ideal", "damper", "skate", "wheel"}
        The realization with ``drive`` (:func:`make_sim`): the exact multiplier, or a
        physical knife.
    p0, q0 : float, keyword-only
        The start, at ``tau = 0``.
    periods, samples : int, keyword-only
        Length, and samples a period.
    steps_per_period : int, optional, keyword-only
        Default :func:`default_steps`.
    quiet : bool, keyword-only
        No progress bar.
    knife_k : float, optional, keyword-only
        A physical knife's damping or friction.
    drive : {"prescribed", "yoke"}, optional, keyword-only
        ``prescribed`` for ``ideal``; ``yoke``, the default, or for ``damper`` also
        ``prescribed``.
    **settings
        A physical knife's other settings.

    Returns
    -------
    Comparison
        The errors against the reduced model, the residuals, the slip and the contact's
        numbers, the knife's verdict and where the two runs part; ``steps_per_period`` is
        by default :func:`default_steps`.
    """
    periods, samples = check_fullbody_run(periods, samples, steps_per_period)
    check_params(params)
    drive = check_knife(knife, drive, knife_k)
    steps = settings.pop("steps_per_period", None) or steps_per_period
    if steps is not None:
        check_run(periods, samples, steps)
    red = reduced.trajectory(params, p0, q0, periods, samples=samples)
    if steps is None:  # reuse the reduced run for the step choice
        steps = default_steps(
            params,
            knife=knife,
            p0=p0,
            q0=q0,
            periods=periods,
            samples=samples,
            trajectory=red,
            drive=drive,
            settings=dict(settings, **({} if knife_k is None else {_k_name(knife): knife_k})),
        )
        check_run(periods, samples, steps)
    sim = make_sim(
        params,
        knife=knife,
        drive=drive,
        knife_k=knife_k,
        steps_per_period=steps,
        p0=p0,
        q0=q0,
        **settings,
    )
    check_samples_divide(samples, sim.steps_per_period)
    return compare(
        sim,
        red,
        knife=knife,
        drive=drive,
        p0=p0,
        q0=q0,
        periods=periods,
        samples=samples,
        quiet=quiet,
    )


def compare(
    sim: Simulation,
    red,
    *,
    knife: str,
    drive: str,
    p0: float,
    q0: float,
    periods: int,
    samples: int,
    quiet: bool = True,
    desc: str | None = None,
) -> Comparison:
    """Run ``sim`` from its start and compare it with the reduced run ``red`` from the same
    state: :func:`summarize` and :func:`separation` of the sampled run.

    Parameters
    ----------
    sim : Simulation
        A realization set at ``(p0, q0)``, ``tau = 0``.
    red : Trajectory
        The reduced run at the same samples.
    knife, drive : str
        The realization's names, as the result reports them.
    p0, q0 : float, keyword-only
        The start.
    periods, samples : int, keyword-only
        The run.
    quiet : bool, keyword-only
        No progress bar.
    desc : str, optional, keyword-only
        The progress bar's label.

    Returns
    -------
    Comparison
    """
    params = sim.params
    full = sample(sim, periods=periods, samples=samples, quiet=quiet, desc=desc)
    out = summarize(
        full,
        red,
        contact=sim.contact_knife,
        force_from_start=sim.force_from_start,
        k=sim.settings.get("k"),
    )
    out.update(
        knife=knife,
        drive=drive,
        settings=sim.settings,
        periods=int(periods),
        p0=float(p0),
        q0=float(q0),
        params=params.as_dict(),
        **separation(full, red, params, p0, q0, periods, samples, exponent=not sim.physical),
    )
    return Comparison(**out)


#: The relative deviation of p or q beyond which the two runs count as separated.
SEPARATION = 1e-6


def separation(full, red, params, p0, q0, periods, samples, *, exponent=True) -> dict:
    """Where the two runs part: ``separation_period`` (the first sample where ``p`` or
    ``q`` differs from the reduced run by more than :data:`SEPARATION` of its largest
    value, in periods; None where they never do), ``agreement_before_separation`` (the
    largest such deviation over the first half of the time before it, or over the whole
    run where they never part) and, where they part,
    ``lyapunov_reduced``: the reduced model's largest exponent from the same start
    (:func:`.chaos.lyapunov` over the run, at most 400 periods), whose chaos parts any two
    runs that differ by rounding (None where the orbit escapes, and without ``exponent``:
    a physical knife's runs part by its own error, and ``realize`` runs this at every
    point of its sweep).

    Parameters
    ----------
    full : dict
        The full body's samples (:func:`.simulation.sample`).
    red : Trajectory
        The reduced run at the same samples.
    params : SleighParams
    p0, q0 : float
        The start.
    periods, samples : int
        The run.
    exponent : bool, keyword-only
        Compute ``lyapunov_reduced`` where the runs part.

    Returns
    -------
    dict
        ``separation_period``, ``agreement_before_separation``, ``lyapunov_reduced``.
    """
    dev = np.maximum(
        np.abs(full["p"] - red.p) / max(float(np.abs(red.p).max()), 1e-300),
        np.abs(full["q"] - red.q) / max(float(np.abs(red.q).max()), 1e-300),
    )
    beyond = np.flatnonzero(dev > SEPARATION)
    if not beyond.size:
        return {
            "separation_period": None,
            "agreement_before_separation": float(dev.max()),
            "lyapunov_reduced": None,
        }
    from .. import chaos

    L1 = None
    if exponent:
        try:
            n = max(20, min(int(periods), 400))
            ly = chaos.lyapunov(params, p0, q0, transient=0, periods=n)
            L1 = float(ly.exponents[0]) if np.isfinite(ly.exponents[0]) else None
        except reduced.DivergenceError:
            pass
    return {
        "separation_period": float(beyond[0] / samples),
        "agreement_before_separation": float(dev[: beyond[0] // 2 + 1].max()),
        "lyapunov_reduced": L1,
    }


def parse_sweep(knife: str, text: str) -> tuple[str, np.ndarray]:
    """``NAME:LO:HI:N`` -> ``(name, values)`` on a log grid.

    Parameters
    ----------
    knife : str
        The knife whose settings (:data:`SWEEPS`) may be swept.
    text : str
        ``NAME:LO:HI:N``.

    Returns
    -------
    name : str
    values : ndarray, shape (N,)

    Raises
    ------
    ValueError
        Unknown name for that knife (``noslip`` with the reason it is refused,
        :func:`noslip_refusal`), a bound <= 0 or ``N < 2``.
    """
    if knife not in SWEEPS:
        raise ArgumentError(
            ("knife", "sweep"),
            f"{{arg0}} must be one of {', '.join(SWEEPS)} for {{arg1}}; got {knife!r}",
        )
    parts = str(text).split(":")
    if len(parts) != 4:
        raise ArgumentError("sweep", f"{{arg}} must be NAME:LO:HI:N, got {text!r}")
    name = parts[0]
    why = noslip_refusal(knife) if name == "noslip" else None
    if why:
        raise ArgumentError(
            "sweep", f"{{arg}} noslip is refused for the {knife}: {why}; got {text!r}"
        )
    if name not in SWEEPS[knife]:
        raise ArgumentError(
            ("sweep", "knife"),
            f"{{arg0}} NAME must be one of "
            f"{', '.join(SWEEPS[knife])} for {{arg1}} {knife}; got {name!r}",
        )
    try:
        lo, hi, n = float(parts[1]), float(parts[2]), int(parts[3])
    except ValueError:
        raise ArgumentError(
            "sweep", f"{{arg}} must be NAME:LO:HI:N with numbers, got {text!r}"
        ) from None
    if not (math.isfinite(lo) and math.isfinite(hi) and hi > lo and lo > 0 and 2 <= n <= 64):
        raise ArgumentError("sweep", f"{{arg}} needs 0 < LO < HI and 2 <= N <= 64, got {text!r}")
    return name, np.geomspace(lo, hi, n)


#: The two cases of a convergence study: Fig 2 from rest, Fig 10g from p = 0.5.
REALIZE_CASES = {"fig2": (0.0, 0.0, 100), "fig10g": (0.5, 0.0, 5)}

_POINT_KEYS = (
    "p_rel_err",
    "q_rel_err",
    "F_rel_err",
    "slip_speed_max",
    "slip_speed_rms",
    "normal_force_min",
    "friction_saturated_fraction",
    "knife_verdict",
    "drive_residual_max",
    "p_end",
    "p_end_reduced",
    "steps_per_period",
    "mujoco_steps_per_s",
)


def fit_order(values, errors, *, floor_factor: float = 3.0) -> tuple[float, int, float]:
    """Slope of ``-log(error)`` against ``log(value)`` over the points above the floor.

    The floor is the smallest error of the sweep; points within ``floor_factor`` of it
    are left out (they have reached MuJoCo's own error, the time step's).

    Parameters
    ----------
    values, errors : array_like, shape (n,)
        The swept values and their errors.
    floor_factor : float, keyword-only

    Returns
    -------
    order : float
        NaN when fewer than two points are left.
    used : int
    floor : float
    """
    v, e = np.asarray(values, float), np.asarray(errors, float)
    ok = np.isfinite(e) & (e > 0)
    if ok.sum() < 2:
        return math.nan, 0, math.nan
    floor = float(e[ok].min())
    use = ok & (e > floor_factor * floor)
    # a point above the floor that follows a floor point is noise, not convergence
    if use.sum() < 2:
        return math.nan, int(use.sum()), floor
    slope = np.polyfit(np.log(v[use]), np.log(e[use]), 1)[0]
    return float(-slope), int(use.sum()), floor


@dataclass(frozen=True)
class RealizeTask:
    """One point of :func:`realize`, a chunk of the sweep executor (picklable).

    Parameters
    ----------
    knife : str
        ``damper``, ``skate`` or ``wheel``.
    name : str
        The swept setting (``sweep``'s NAME).
    key : str
        The model setting it sets (the same name).
    value : float
        Its value at this point.
    cases : dict
        Case name -> ``(params, p0, q0, periods)``; ``fig2`` or ``run`` is the point's top
        level, any other case a key of its own.
    drive : str
        ``yoke`` or ``prescribed``.
    steps_per_period : int or None
        Steps of every case (None: the knife's recommended ones, or more where the
        platform turns fast).
    """

    knife: str
    name: str
    key: str
    value: float
    cases: dict
    drive: str = "yoke"
    steps_per_period: int | None = None


def realize_point(task: RealizeTask) -> dict:
    """One point of :func:`realize`: every case of ``task`` run with the knife's setting
    ``task.key = task.value``.

    Parameters
    ----------
    task : RealizeTask

    Returns
    -------
    dict
        The point's keys (:func:`realize`'s ``points``).
    """
    knife, key, v, cases = task.knife, task.key, task.value, task.cases
    drive, spp = task.drive, task.steps_per_period
    pt = {"value": float(v), "drive": drive, "steps": spp}
    for cname, (prm, p0, q0, per) in cases.items():
        settings: dict = {key: float(v)}
        if spp:
            steps = int(spp)
        else:
            steps = stable_steps(
                prm,
                knife=knife,
                starts=probe_states(prm, p0, q0, per),
                drive=drive,
                settings=settings,
                steps=max(DEFAULTS[knife]["steps_per_period"], _steps_for(prm, p0, q0, per)),
            )
        settings["steps_per_period"] = steps
        try:
            r = validate(prm, knife, p0=p0, q0=q0, periods=per, drive=drive, **settings)
            res: dict = {k: getattr(r, k) for k in _POINT_KEYS}
        except MuJoCoWarning as e:
            res = {k: math.nan for k in _POINT_KEYS}
            res["knife_verdict"] = f"unstable: {e}"
        if cname in ("fig2", "run"):
            pt.update(res)
        else:
            pt[cname] = res
    return pt


def realize(  # noqa: C901
    knife: str,
    sweep: str,
    *,
    params: SleighParams | None = None,
    periods: int | None = None,
    out: str | None = None,
    quiet: bool = True,
    command: str = "",
    workers: int | None = None,
    scheduler: str | None = None,
    drive: str | None = None,
    steps_per_period: int | None = None,
) -> dict:
    """Convergence study: one stiffness parameter of a physical knife on a log grid.

    Each point runs the knife's native model and the reduced model from the same
    state, by default at the Fig 2 point from rest over 100 periods (keys at the top
    of each point) and at Fig 10g over 5 periods from ``p = 0.5, q = 0`` (the
    point's ``fig10g``); with ``params`` only that one case, from rest (or
    ``p = 0.5`` if the parameters are those of Fig 10g).  The points are chunks of the
    sweep executor (:mod:`executor`: ``workers`` local processes or the Dask
    ``scheduler``); the numbers do not depend on which runs them.

    With ``out`` (a ``.json`` file, checked before any work as every output is) the
    study is resumable like a chart (:class:`.store.SweepStore`): every point is saved
    atomically in ``<out>.parts/`` as it finishes, under a lock and a manifest whose
    digest covers the knife, the drive, the sweep, the steps, the cases (parameters or
    preset, starts, periods) and the code (kernels, MuJoCo); a rerun after an
    interruption skips the points found there, a damaged or foreign point is recomputed
    with a note naming its file, and a rerun with other arguments into the same ``out``
    is refused (one line; remove the folder or choose another ``out``), never mixed.
    Once the result is written the parts are removed, and the result keeps every run's
    executor (``executor_runs``, from ``<out>.parts/runs.json``).
    ``drive`` is ``yoke`` (default) or ``prescribed`` (damper only);
    ``steps_per_period`` fixes the steps of every point (default: the knife's
    recommended steps, or more where the platform turns fast).

    Parameters
    ----------
    knife : {"damper", "skate", "wheel"}
    sweep : str
        ``NAME:LO:HI:N`` (:func:`parse_sweep`).
    params : SleighParams, optional, keyword-only
        One case instead of the two default ones.
    periods : int, optional, keyword-only
        Every case's length (default its own).
    out : str, optional, keyword-only
        The ``.json`` result, resumable.
    quiet : bool, keyword-only
        No progress bar.
    command : str, keyword-only
        The command line stored with the result.
    workers : int, optional, keyword-only
        Local processes.
    scheduler : str, optional, keyword-only
        A Dask scheduler.
    drive : {"yoke", "prescribed"}, optional, keyword-only
    steps_per_period : int, optional, keyword-only

    Returns
    -------
    dict
        ``knife``, ``sweep`` (``name``, ``values``), ``points`` (list of dicts with
        ``p_rel_err, q_rel_err, F_rel_err, slip_speed_max,
        friction_saturated_fraction, steps_per_period, mujoco_steps_per_s`` ...),
        ``order`` (fitted slope of ``-log p_rel_err`` against the log of the stiffness,
        ``1/solref`` for a ``solref`` sweep and the value otherwise: positive where the error
        falls as the knife stiffens), ``order_against``, ``order_points``, ``floor``,
        ``cases``, ``command``.

    Raises
    ------
    ValueError
        Bad arguments, a bad ``out`` (empty, a folder, not ``.json``, not writable, too
        little room), ``out`` in use by another process, or its parts made by another
        study.
    """
    from ..params import PRESETS
    from ..runtime import store

    name, values = parse_sweep(knife, sweep)
    drive = check_knife(knife, drive)
    if steps_per_period is not None:
        _positive("steps_per_period", steps_per_period, integer=True)
        if not 16 <= steps_per_period <= limits.MAX_MUJOCO_STEPS_PER_PERIOD:
            raise ArgumentError(
                "steps_per_period",
                f"{{arg}} must satisfy 16 <= steps <= "
                f"{limits.MAX_MUJOCO_STEPS_PER_PERIOD}, got {steps_per_period!r}",
            )
    if periods is not None:
        # Fig 10g's step count is about 6400
        check_run(periods, 16, (steps_per_period or 6400) * len(values))
    if out is not None:
        out = store.check_out(out, suffix=".json", what="realize study")
    if params is None:
        cases = {c: (PRESETS[c], *REALIZE_CASES[c]) for c in REALIZE_CASES}
    else:
        c = next((k for k in REALIZE_CASES if PRESETS[k] == params), "fig2")
        cases = {"run": (params, *REALIZE_CASES[c])}
    if periods is not None:
        cases = {c: (v[0], v[1], v[2], int(periods)) for c, v in cases.items()}
    from ..runtime import executor as _executor

    key = "k" if name == "k" else name
    spec = {
        c: {"params": v[0].as_dict(), "p0": v[1], "q0": v[2], "periods": v[3]}
        for c, v in cases.items()
    }
    tasks = {
        i: RealizeTask(knife, name, key, float(v), cases, drive, steps_per_period)
        for i, v in enumerate(values)
    }

    def check(i, pt):  # a point of this sweep with every case's numbers
        if pt.get("value") != float(values[i]):
            raise ValueError(f"its value {pt.get('value')!r} is not {name} = {float(values[i])!r}")
        for c in cases:
            r = pt if c in ("fig2", "run") else pt.get(c)
            miss = [k for k in _POINT_KEYS if k not in r] if isinstance(r, dict) else ["all"]
            if miss:
                raise ValueError(f"no {', '.join(miss)} of case {c}")

    st: store.SweepStore | store.NoStore = store.NoStore()
    if out is not None:
        sig = {
            "command": "realize",
            "knife": knife,
            "drive": drive,
            "sweep": {"name": name, "values": values.tolist()},
            "steps_per_period": steps_per_period,
            "defaults": DEFAULTS[knife],
            "cases": spec,
            "mujoco": mujoco.__version__,
        }
        st = store.SweepStore(out, sig, what="realize study", part="{:03d}.json")
    # the executor opens first: a bad or unreachable scheduler leaves nothing behind
    with _executor.executor(workers=workers, scheduler=scheduler) as ex, st:
        got = st.done(len(values), check)
        todo = {i: t for i, t in tasks.items() if i not in got}

        def done(i, pt):
            st.save(i, pt)
            got[i] = pt

        with _io.progress(len(values), desc=f"realize {knife}", quiet=quiet) as bar:
            bar.update(len(got))
            runs = (
                st.record_run(ex, todo=len(todo), total=len(values), command=command)
                if todo
                else st.runs
            )
            if len(todo) == 1 and not ex.is_dask:
                ex = _executor.executor(workers=1)
            _executor.run_chunks(ex, realize_point, todo, done, bar=bar)
        points = [got[i] for i in range(len(values))]
        # the order against the knife's stiffness: a contact's time constant solref is its
        # inverse, so the order is positive where the error falls as the knife stiffens
        against = "1/solref" if name == "solref" else name
        stiffness = 1.0 / values if name == "solref" else values
        order, used, floor = fit_order(stiffness, [p["p_rel_err"] for p in points])
        result = {
            "knife": knife,
            "drive": drive,
            "sweep": {"name": name, "values": values.tolist()},
            "points": points,
            "order": order,
            "order_against": against,
            "order_points": used,
            "floor": floor,
            "cases": spec,
            "command": command,
            "mujoco_version": _io.mujoco_version(),
        }
        if out is not None:
            # like a chart: the finished file keeps every run's executor, the parts go
            result["executor_runs"] = runs
            _io.write_json(out, result, default=float)
    st.finish()
    return result


def _steps_for(prm, p0, q0, periods) -> int:
    """Steps per period that keep ``h*max|w| <= HW_MAX`` (:data:`.simulation.HW_MAX`, as the
    ideal model's :func:`.simulation.auto_steps`) along the reduced run (multiple of 160)."""
    tr = reduced.trajectory(prm, p0, q0, min(int(periods), 50), samples=16)
    _, w = reduced.velocities(tr.tau, tr.p, tr.q, prm)
    return int(160 * math.ceil(2 * math.pi * float(np.abs(w).max()) / HW_MAX / 160))
