"""The simulation type: every realization of the knife edge and the drive behind one interface.

A *realization* is a pair ``(knife, drive)``: the knife edge made exact by the compiled
multiplier (``ideal``) or by MuJoCo's own physics (``damper``, ``skate``, ``wheel``), and the
drive ``eta = eps*sin(tau)`` made exact (``prescribed``) or by a Scotch yoke (``yoke``).  Each
is one subclass of :class:`Simulation` (scipy's ``OdeSolver`` is the model: one base, the
realization in the subclass):

============================  ==============================  ================================
``(knife, drive)``            class                           model
============================  ==============================  ================================
``ideal, prescribed``         :class:`.fullbody.SleighSim`    ``models/sleigh.xml``
``damper, prescribed``        :class:`.knives.DamperSim`      ``models/sleigh_damper.xml``
``damper|skate|wheel, yoke``  :class:`.knives.NativeSim`      ``models/sleigh_{native,skate,wheel}.xml``
============================  ==============================  ================================

:func:`make_sim` is the only place that maps a pair to a class and a model; everything that
simulates (``validate``, ``validate --statistics``, full-body charts, ``realize``, ``render``,
``bench``) takes its object.  A state is set from ``(p, q)`` at a phase through eq 8
(:func:`.reduced.velocities`, the one place eq 8 is written) and read back through MuJoCo's
own momenta (``mj_subtreeVel``); joints and sites are read by name (``data.joint(name)``,
``model.site(name)``).

:func:`sample` is the one sampled run (every realization sampled like
:func:`.reduced.trajectory`).  The two-trajectory Lyapunov estimator that runs on these
objects is :func:`.estimator.pair_lyapunov`.
"""

from __future__ import annotations

import math
import time

import mujoco
import numpy as np

from . import _io, reduced
from .params import SleighParams

__all__ = ["Simulation", "make_sim", "renormalise", "realization", "REALIZATIONS", "sample", "SAMPLE_KEYS"]

#: Every ``(knife, drive)`` pair :func:`make_sim` builds.
REALIZATIONS = (("ideal", "prescribed"), ("damper", "prescribed"), ("damper", "yoke"),
                ("skate", "yoke"), ("wheel", "yoke"))

_FULL = mujoco.mjtState.mjSTATE_FULLPHYSICS


class Simulation:
    """One MuJoCo simulation of the sleigh, whatever realizes its knife edge and drive.

    Subclasses set the class attributes and implement :meth:`set_state` and
    :meth:`contact`; the rest reads MuJoCo by name and is shared.

    Parameters
    ----------
    sm : object
        The compiled model: ``.model`` (``mujoco.MjModel``), ``.params``
        (:class:`SleighParams`), ``.steps_per_period``, ``.settings`` (dict).

    Attributes
    ----------
    knife, drive : str
        The realization.
    contact_knife : bool
        The knife is a MuJoCo contact (``contact()`` reports a normal force and a friction
        cone); class attribute.
    params : SleighParams
    model : mujoco.MjModel
    data : mujoco.MjData
    steps_per_period : int
    settings : dict
        The realization's settings as used (``{}`` for the ideal knife).
    """

    knife: str = ""
    drive: str = ""
    contact_knife: bool = False
    #: The reaction force is there from the first sample (an exact multiplier) rather than
    #: built up over the first step (a physical knife): whether ``F`` is compared from it.
    force_from_start: bool = False
    #: What :meth:`health_check` advises after a warning.
    advice: str = "reduce the timestep (--steps-per-period) or the horizon"
    #: MuJoCo warnings that are not an instability for this realization.
    ignore: tuple = ()

    def __init__(self, sm):
        self.sm = sm
        self.params: SleighParams = sm.params
        self.model = sm.model
        self.data = mujoco.MjData(self.model)
        self.steps_per_period = int(sm.steps_per_period)
        m, d = self.model, self.data
        # views into qpos/qvel by joint name (they stay valid: MuJoCo never reallocates them)
        names = [m.joint(j).name for j in range(m.njnt)]
        self._q = {n: d.joint(n).qpos for n in names}
        self._v = {n: d.joint(n).qvel for n in names}
        self._site = m.site("knife").id
        self._platform = m.body("platform").id
        self._e_start = None  # the lateral axis at the start of the last step

    # --- the realization ------------------------------------------------------------
    @property
    def settings(self) -> dict:
        return dict(getattr(self.sm, "settings", {}))

    def set_state(self, *, p0: float, q0: float, tau0: float = 0.0, x0: float = 0.0,
                  y0: float = 0.0, phi0: float = 0.0) -> None:
        """Set the state from ``(p0, q0)`` at phase ``tau0`` through eq 8, R at ``(x0, y0)``
        with heading ``phi0``."""
        raise NotImplementedError

    def contact(self) -> tuple[float, float, float, int]:
        """``(F, N, use, n)``: the knife's lateral force on the platform (eq 10a's ``F``),
        the normal force, the share of the lateral friction cone in use and the number of
        contacts (``nan, nan, 0`` for a knife that is not a contact)."""
        raise NotImplementedError

    def twin(self) -> "Simulation":
        """A new simulation on the same compiled model (its own ``MjData``, at rest)."""
        return type(self)(self.sm)

    def _check_step(self) -> None:
        """Refuse to step a model whose realization is not in place (hook)."""

    def _spin(self) -> float:
        """Angular momentum about R of parts that are not the paper's bodies (hook)."""
        return 0.0

    def _velocity_change(self, du: float) -> None:
        """Extra velocities a change ``du`` of R's longitudinal speed implies (hook)."""

    # --- stepping ---------------------------------------------------------------------
    def step(self, n: int = 1) -> None:
        """Advance ``n`` native MuJoCo steps, then evaluate the state (``mj_forward``).

        Raises
        ------
        ConstraintLost
            The ideal knife's callback is not installed (checked before stepping).
        MuJoCoWarning
            If MuJoCo reported a warning or the state is not finite.
        """
        from .fullbody import mujoco_warnings

        self._check_step()
        m, d, n = self.model, self.data, int(n)
        with mujoco_warnings():
            if n > 1:
                mujoco.mj_step(m, d, nstep=n - 1)
                self.health_check()  # MuJoCo's own text and time, before more steps
            # the lateral axis at the start of the last step: the implicit step holds the
            # slip along it (the platform turns by w*h during the step)
            self._e_start = d.site_xmat[self._site].reshape(3, 3)[:, 1].copy()
            mujoco.mj_step(m, d)
            mujoco.mj_forward(m, d)
            self.health_check()

    def health_check(self) -> None:
        """Raise :class:`.fullbody.MuJoCoWarning` if MuJoCo warned or the state is not
        finite."""
        from .fullbody import check_health

        check_health(self.data, advice=self.advice, ignore=self.ignore)

    # --- state out, by name -----------------------------------------------------------
    @property
    def tau(self) -> float:
        """Current phase ``tau`` (MuJoCo time)."""
        return float(self.data.time)

    def position(self) -> tuple[float, float, float]:
        """``(x, y, phi)``: position of R and heading, from the joints."""
        return float(self._q["x"][0]), float(self._q["y"][0]), float(self._q["phi"][0])

    def eta(self) -> float:
        """Position of the internal mass along the platform's eta axis."""
        return float(self._q["eta"][0])

    def platform_velocity(self) -> tuple[float, float, float]:
        """``(u1, u2, w)``: velocity of R along and across the knife, and angular velocity."""
        vel = np.zeros(6)
        mujoco.mj_objectVelocity(self.model, self.data, mujoco.mjtObj.mjOBJ_SITE, self._site,
                                 vel, 1)
        return float(vel[3]), float(vel[4]), float(vel[2])

    def lateral_slip(self) -> float:
        """Lateral velocity of R (``u2``): zero for the ideal knife."""
        return self.platform_velocity()[1]

    def angular_velocity(self) -> float:
        """``w = phi'``, from the joint."""
        return float(self._v["phi"][0])

    def momenta(self) -> tuple[float, float]:
        """``(p, q)`` from MuJoCo's momenta: linear momentum along the knife, angular about R
        (less the spin of parts that are not the paper's bodies)."""
        m, d = self.model, self.data
        mujoco.mj_subtreeVel(m, d)
        b, sid = self._platform, self._site
        P = m.body_subtreemass[b] * d.subtree_linvel[b]
        e_xi = d.site_xmat[sid].reshape(3, 3)[:, 0]
        L = d.subtree_angmom[b] + np.cross(d.subtree_com[b] - d.site_xpos[sid], P)
        return float(P @ e_xi), float(L[2] - self._spin())

    def drive_residual(self) -> float:
        """``eta - eps*sin(tau)``: how far the drive is off its law."""
        return self.eta() - self.params.eps * math.sin(self.tau)

    def crank_lag(self) -> float:
        """``theta - tau`` of the yoke's crank (0 for a prescribed drive: there is no crank)."""
        return 0.0

    def drive_force(self) -> float:
        """Force of the `drive` actuator on the internal mass (nan without one)."""
        return math.nan

    # --- full state (for the two-trajectory estimator) ----------------------------------
    def state(self) -> np.ndarray:
        """The full physics state (``mjSTATE_FULLPHYSICS``), shape ``(mj_stateSize,)``."""
        s = np.empty(mujoco.mj_stateSize(self.model, _FULL))
        mujoco.mj_getState(self.model, self.data, s, _FULL)
        return s

    def load(self, s: np.ndarray) -> None:
        """Set the full physics state ``s`` (from :meth:`state`) and evaluate it."""
        mujoco.mj_setState(self.model, self.data, s, _FULL)
        mujoco.mj_forward(self.model, self.data)

    def renormalise(self, ref: "Simulation", c: float) -> None:
        """Put this run back ``c`` times its distance from ``ref`` in the full state, in place.

        ``self <- ref + c (self - ref)`` in ``qpos``, ``qvel`` and ``act``, the time set to
        ``ref``'s, then ``mj_forward``.  In the full state rather than from ``(p, q)``: a
        physical knife's state is not eq 8's (yoke crank, vertical slide, wheel spin, the
        soft knife's lateral slip), and rebuilding the copy from ``(p, q)`` would put it on
        the ideal constraint manifold, off the soft one the reference run is on (measured at
        Fig 10g: exponent 9.1 against 0.93).
        """
        self.align(ref)
        renormalise(self.model, ref.data, self.data, c)

    def align(self, ref: "Simulation") -> None:
        """Move this run onto ``ref``'s position and heading, its world-frame velocity of R
        turned with it: the same state up to the sleigh's symmetry (eqs 7-12 do not depend
        on ``x, y, phi``), in place.

        Done before :meth:`renormalise` scales the separation: in a contracting regime the
        scale ``d0/d`` exceeds 1 every period, and position and heading differences
        (neutral directions, which ``(p, q)`` does not see) would grow without bound and
        turn the world-frame velocities apart (measured in the periodic window of
        Fig 10g: exponent -0.22 against the reduced -0.913; aligned: -0.9124).
        """
        dphi = self._q["phi"][0] - ref._q["phi"][0]
        if dphi:
            c, s = math.cos(dphi), math.sin(dphi)
            vx, vy = self._v["x"][0], self._v["y"][0]
            self._v["x"][0], self._v["y"][0] = c * vx + s * vy, -s * vx + c * vy
        for j in ("x", "y", "phi"):
            self._q[j][0] = ref._q[j][0]

    def perturb(self, ref: "Simulation", dp: float) -> None:
        """Start this run as ``ref``'s full state with the momentum ``p`` raised by ``dp``
        (``q`` kept): the platform's velocities change as eq 8 says for ``(p + dp, q)``.

        The one seeding rule of the pair estimator, for every realization.
        """
        self.load(ref.state())
        p, q = ref.momenta()
        u0, w0 = map(float, reduced.velocities(ref.tau, p, q, self.params))
        u1, w1 = map(float, reduced.velocities(ref.tau, p + dp, q, self.params))
        du, dw = u1 - u0, w1 - w0
        phi = self._q["phi"][0]
        self._v["x"][0] += du * math.cos(phi)
        self._v["y"][0] += du * math.sin(phi)
        self._v["phi"][0] += dw
        self._velocity_change(du)
        mujoco.mj_forward(self.model, self.data)

    # shared by the subclasses' set_state: eq 8 onto the platform's joints
    def _set_platform(self, *, p0, q0, tau0, x0, y0, phi0) -> tuple[float, float]:
        u, w = map(float, reduced.velocities(tau0, p0, q0, self.params))
        eps = self.params.eps
        d = self.data
        d.time = tau0
        self._q["x"][0], self._q["y"][0], self._q["phi"][0] = x0, y0, phi0
        self._q["eta"][0] = eps * math.sin(tau0)
        self._v["x"][0], self._v["y"][0] = u * math.cos(phi0), u * math.sin(phi0)
        self._v["phi"][0], self._v["eta"][0] = w, eps * math.cos(tau0)
        return u, w


def renormalise(model, a, b, c: float) -> None:
    """Put ``b`` back ``c`` times its distance from ``a`` in the full state, in place.

    ``b <- a + c (b - a)`` in ``qpos``, ``qvel`` and ``act``, ``b``'s time set to ``a``'s,
    then ``mj_forward`` (the rule of :meth:`Simulation.renormalise`, for bare ``mjData``).

    Parameters
    ----------
    model : mujoco.MjModel
    a, b : mujoco.MjData
        Reference and perturbed runs of ``model``.
    c : float
        Scale of the separation (``d0 / d``).
    """
    for f in ("qpos", "qvel", "act"):
        x, y = getattr(a, f), getattr(b, f)
        y[:] = x + (y - x) * c
    b.time = a.time
    mujoco.mj_forward(model, b)


def realization(knife: str, drive: str | None = None) -> tuple[str, str]:
    """Check a ``(knife, drive)`` pair and default the drive (``prescribed`` for the ideal
    knife, ``yoke`` for a physical one).

    Raises
    ------
    ValueError
        An unknown knife or drive, or a pair that cannot run (see :func:`.knives.check_knife`).
    """
    from .knives import check_knife

    return knife, check_knife(knife, drive)


def make_sim(params: SleighParams, *, knife: str = "ideal", drive: str | None = None,
             steps_per_period: int | None = None, scene: bool = False,
             knife_k: float | None = None, p0: float = 0.0, q0: float = 0.0,
             tau0: float = 0.0, **settings) -> Simulation:
    """The one factory: a (knife, drive) pair to its simulation, built and set at ``(p0, q0)``.

    Parameters
    ----------
    params : SleighParams
    knife : {"ideal", "damper", "skate", "wheel"}, keyword-only
    drive : {"prescribed", "yoke"}, optional, keyword-only
        Default ``prescribed`` for ``ideal``, ``yoke`` otherwise.
    steps_per_period : int, optional, keyword-only
        Steps per period of the drive (default: 400 for the ideal knife, the physical knife's
        recommended :data:`.knives.DEFAULTS`).
    scene : bool, keyword-only
        Floor, lights and cameras for rendering (not with ``damper, prescribed``).
    knife_k : float, optional, keyword-only
        The damper's ``k`` or a contact's friction coefficient (shorthand for ``k=`` or
        ``friction=``).
    p0, q0, tau0 : float, keyword-only
        Initial momenta and phase (eq 8).
    **settings
        A physical knife's settings (:class:`.knives.NativeModel`'s keywords: ``k``,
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
    from . import knives

    drive = knives.check_knife(knife, drive, knife_k)
    if knife_k is not None:
        settings["k" if knife == "damper" else "friction"] = knife_k
    if knife == "ideal":
        from .fullbody import SleighModel, SleighSim

        if settings:
            raise ValueError("--knife-k needs a physical knife (damper, skate or wheel)")
        sm = SleighModel(params, steps_per_period=steps_per_period or 400, scene=scene)
        sim: Simulation = SleighSim(sm)
    elif drive == "prescribed":
        if scene:
            raise ValueError("--drive prescribed with --knife damper cannot be rendered: use "
                             "--drive yoke")
        sim = knives.DamperSim(knives.damper_model(params, steps_per_period=steps_per_period,
                                                   **settings))
    else:
        sim = knives.NativeSim(knives.NativeModel(params, knife,
                                                  steps_per_period=steps_per_period,
                                                  scene=scene, **settings))
    sim.set_state(p0=p0, q0=q0, tau0=tau0)
    return sim


#: The columns of :func:`sample`.
SAMPLE_KEYS = ("p", "q", "x", "y", "phi", "F", "N", "use", "ncon", "slip", "eta_error",
               "crank_error", "drive_force")


def sample(sim: Simulation, *, periods: int, samples: int, quiet: bool = True,
           desc: str | None = None) -> dict:
    """Step ``sim`` ``periods`` periods from its state, sampled ``samples`` times a period.

    The one sampled run: the steps between samples run natively (:meth:`Simulation.step`).

    Parameters
    ----------
    sim : Simulation
    periods, samples : int
        ``samples`` must divide ``sim.steps_per_period``.

    Returns
    -------
    dict
        :data:`SAMPLE_KEYS` of shape ``(periods*samples + 1,)``, ``tau`` (the same),
        ``poincare_p, poincare_q`` of shape ``(periods + 1,)``, ``steps_per_period`` and
        ``mujoco_steps_per_s`` (steps over the seconds spent in :meth:`Simulation.step`).
    """
    steps = sim.steps_per_period
    if samples < 2 or steps % samples:
        raise ValueError(f"samples must divide steps_per_period={steps}, got {samples}")
    n = periods * samples + 1
    per = steps // samples
    cols = {k: np.empty(n) for k in SAMPLE_KEYS}
    tau0 = sim.tau

    def record(i):
        cols["p"][i], cols["q"][i] = sim.momenta()
        cols["x"][i], cols["y"][i], cols["phi"][i] = sim.position()
        cols["F"][i], cols["N"][i], cols["use"][i], cols["ncon"][i] = sim.contact()
        cols["slip"][i] = sim.lateral_slip()
        cols["eta_error"][i] = sim.drive_residual()
        cols["crank_error"][i] = sim.crank_lag()
        cols["drive_force"][i] = sim.drive_force()

    record(0)
    spent = 0.0
    with _io.progress(n - 1, desc=desc or f"mujoco {sim.knife}+{sim.drive}",
                      quiet=quiet) as bar:
        for i in range(1, n):
            t0 = time.perf_counter()
            sim.step(per)
            spent += time.perf_counter() - t0
            record(i)
            bar.update()
    cols["tau"] = tau0 + 2 * np.pi * np.arange(n) / samples
    cols["poincare_p"] = cols["p"][::samples].copy()
    cols["poincare_q"] = cols["q"][::samples].copy()
    cols["steps_per_period"] = steps
    cols["mujoco_steps_per_s"] = periods * steps / spent if spent > 0 else math.nan
    return cols
