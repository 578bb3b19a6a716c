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

:func:`.knives.make_sim` is the only place that maps a pair to a class and a model; everything that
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

import contextlib
import math
import time
from collections.abc import Mapping
from types import MappingProxyType

import mujoco
import numpy as np

from ..errors import ArgumentError, SimulationError
from ..params import SleighParams
from ..reduced import kernels
from ..reduced import model as reduced
from ..runtime import io as _io
from ..runtime import limits

__all__ = [
    "Simulation",
    "renormalise",
    "sample",
    "SAMPLE_KEYS",
    "MuJoCoWarning",
    "mujoco_warnings",
    "check_health",
    "auto_steps",
    "check_fullbody_run",
    "check_samples_divide",
    "HW_MAX",
    "RK4_H_RHO_MAX",
]


_FULL = mujoco.mjtState.mjSTATE_FULLPHYSICS


# --- MuJoCo's warnings, as one-line errors ----------------------------------------------


class MuJoCoWarning(SimulationError):
    """MuJoCo reported a warning (instability, bad values) during stepping."""


_captured: list[str] = []
_capture_depth = [0]


def _record_warning(text) -> None:  # never raises: an exception here would abort MuJoCo
    if len(_captured) < 64:
        _captured.append(" ".join(str(text).split()))


@contextlib.contextmanager
def mujoco_warnings():
    """While sleigh_mj steps MuJoCo, MuJoCo's warnings are kept instead of printed.

    MuJoCo's default handler prints ``WARNING: ...`` and appends it to ``MUJOCO_LOG.TXT``
    in the current folder, and after a bad acceleration it resets the state, so the time
    read afterwards is not the time of the warning.  Inside this context the handler only
    records the text (which carries MuJoCo's own ``Time = ...``), and :func:`check_health`
    puts the first such text into its one-line :class:`MuJoCoWarning`.  The previous
    handler is restored on leaving; the texts are cleared on entering.

    Yields
    ------
    None
    """
    if _capture_depth[0]:  # nested: the outer context keeps the texts
        _capture_depth[0] += 1
        try:
            yield _captured
        finally:
            _capture_depth[0] -= 1
        return
    prev = mujoco.get_mju_user_warning()
    _captured.clear()
    mujoco.set_mju_user_warning(_record_warning)
    _capture_depth[0] = 1
    try:
        yield _captured
    finally:
        _capture_depth[0] = 0
        mujoco.set_mju_user_warning(prev)


def check_health(d, *, advice: str, ignore=()) -> None:
    """Raise :class:`MuJoCoWarning` if MuJoCo warned (other than ``ignore``) or the state of
    ``d`` is not finite.  Where MuJoCo's own text was kept (:func:`mujoco_warnings`) the
    message quotes it, with the time of the warning (MuJoCo resets the state after an
    instability, so ``d.time`` is later).

    Parameters
    ----------
    d : mujoco.MjData
    advice : str, keyword-only
        What to change, in the message.
    ignore : tuple of mujoco.mjtWarning, keyword-only
        Warnings that are not failures (a contact knife's full contact buffer).
    """
    for i, w in enumerate(d.warning):
        if w.number > 0 and mujoco.mjtWarning(i) not in ignore:
            name = mujoco.mjtWarning(i).name
            said = next((t for t in _captured if t), "")
            where = f"MuJoCo: {said.rstrip('.')}" if said else f"at tau = {d.time:.6g}"
            raise MuJoCoWarning(f"MuJoCo warning {name} ({where}); the run is unstable, {advice}")
    if not (np.isfinite(d.qpos).all() and np.isfinite(d.qvel).all()):
        raise MuJoCoWarning(f"non-finite state at tau = {d.time:.6g}")


# --- how many steps a period a run needs --------------------------------------------------

#: Largest ``h*|w|`` (timestep times angular speed) allowed by :func:`auto_steps`.
HW_MAX = 0.005

#: Largest ``h*rho`` (timestep times the friction's decay rate) allowed by :func:`auto_steps`
#: for MuJoCo's RK4 (the reduced kernels' DOP853 has its own, ``kernels.H_RHO_MAX``).
RK4_H_RHO_MAX = 0.05


def auto_steps(
    params: SleighParams,
    p0: float,
    q0: float,
    periods: int,
    *,
    tau0: float = 0.0,
    minimum: int = 400,
    multiple: int = 80,
    trajectory: reduced.Trajectory | None = None,
) -> int:
    """RK4 steps per period for the full body, from the platform's angular speed.

    MuJoCo integrates world-frame velocities, which turn with the platform, so
    RK4's error scales with ``(h*w)**4``.  The reduced model is run first (it is cheap) to
    find ``max |w|``, and the step is chosen so that ``h*max|w| <= HW_MAX``.  The drive's
    own RK4 error grows like ``eps*h**4``, so the step is also kept below the one that gives
    5e-10.  Strong friction makes the equations stiff: ``h*rho <= RK4_H_RHO_MAX`` too,
    ``rho`` the friction's decay rate (:func:`sleigh_mj.reduced.kernels.damping_rate`).  The
    measurements behind the rule: docs/guides/knives.md, "Choices in the code".

    Parameters
    ----------
    params : SleighParams
    p0, q0 : float
        The run's start.
    periods : int
    tau0 : float, keyword-only
    minimum, multiple : int, keyword-only
    trajectory : Trajectory, optional, keyword-only
        That reduced run (16 samples per period), not computed again.

    Returns
    -------
    int
        A multiple of ``multiple``, at least ``minimum``.

    Raises
    ------
    ArgumentError
        If that is more than :data:`limits.MAX_MUJOCO_STEPS_PER_PERIOD` (checked for the
        friction before the reduced run, and again after it).
    """
    minimum = kernels.check_count(minimum, 1, "minimum")
    multiple = kernels.check_count(multiple, 1, "multiple")
    rho = float(kernels.damping_rate(params))
    _check_steps(
        max(2 * math.pi * rho / RK4_H_RHO_MAX, 400 * (params.eps * 2.63) ** 0.25),
        f"friction decay rate {rho:.3g}; lower {{arg1}} or {{arg2}}",
        names=("steps_per_period", "nu1", "nu3"),
    )
    pts = trajectory or reduced.trajectory(params, p0, q0, periods, tau0=tau0, samples=16)
    _, w = reduced.velocities(pts.tau, pts.p, pts.q, params)
    wmax = float(np.abs(w).max())
    need = max(
        2 * math.pi * wmax / HW_MAX,
        400 * (params.eps * 2.63) ** 0.25,
        2 * math.pi * rho / RK4_H_RHO_MAX,
        minimum,
    )
    _check_steps(
        need,
        f"angular speed up to {wmax:.3g}; lower {{arg1}} or start slower",
        names=("steps_per_period", "eps"),
    )
    return int(multiple * math.ceil(need / multiple))


def _check_steps(need, why, *, names):
    """Refuse ``need`` steps a period beyond the limit: an :class:`ArgumentError` naming
    ``names`` (``steps_per_period`` first, then what sets the need, ``{arg1}``... in ``why``)."""
    if not need <= limits.MAX_MUJOCO_STEPS_PER_PERIOD:
        raise ArgumentError(
            names,
            f"{{arg0}}: the MuJoCo run would need {need:.3g} RK4 steps "
            f"a period ({why}), more than the limit "
            f"{limits.MAX_MUJOCO_STEPS_PER_PERIOD}",
        )


def check_fullbody_run(periods, samples, steps_per_period=None):
    """Refuse a full-body run beyond the limits, before any work (O(1)).

    Parameters
    ----------
    periods, samples : int
    steps_per_period : int, optional

    Returns
    -------
    tuple of int
        ``(periods, samples)``.

    Raises
    ------
    ArgumentError
        For ``periods < 1``, ``samples`` not even and ``>= 2``, ``steps_per_period`` out of
        ``8..MAX_MUJOCO_STEPS_PER_PERIOD``, more than :data:`limits.MAX_MUJOCO_STEPS` steps or
        more memory than :data:`limits.MAX_BYTES`.
    """
    periods = kernels.check_count(periods, 1, "periods")
    samples = kernels.check_count(samples, 2, "samples")
    if samples % 2:
        raise ArgumentError("samples", f"{{arg}} must be even, got {samples}")
    if steps_per_period is not None:
        spp = kernels.check_count(steps_per_period, 8, "steps_per_period")
        if spp > limits.MAX_MUJOCO_STEPS_PER_PERIOD:
            raise ArgumentError(
                "steps_per_period",
                f"{{arg}} must be <= {limits.MAX_MUJOCO_STEPS_PER_PERIOD}, got {spp}",
            )
        limits.check_work(
            float(periods) * spp,
            names=("periods", "steps_per_period"),
            what="MuJoCo steps",
            limit=limits.MAX_MUJOCO_STEPS,
            detail=f"{spp} a period",
        )
    else:  # at least the default 400 a period
        limits.check_work(
            float(periods) * 400,
            names="periods",
            what="MuJoCo steps",
            limit=limits.MAX_MUJOCO_STEPS,
            detail="at least 400 a period",
        )
    # eleven sampled columns, and the reduced run beside them
    limits.check_memory(8.0 * 25 * (float(periods) * samples + 1), names="periods")
    return periods, samples


def check_samples_divide(samples: int, steps_per_period: int) -> None:
    """Refuse ``samples`` a period that do not divide a run's steps a period.

    Parameters
    ----------
    samples, steps_per_period : int

    Raises
    ------
    ArgumentError
        Naming ``samples`` and ``steps_per_period`` where ``samples < 2`` or does not
        divide ``steps_per_period``.
    """
    if samples < 2 or steps_per_period % samples:
        raise ArgumentError(
            ("samples", "steps_per_period"),
            f"{{arg0}} must divide {{arg1}}={steps_per_period}, got {samples}",
        )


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
    # --- the realization's facts, read through the registry (:data:`.knives.REALIZATIONS`)
    # in place of tables keyed by the knife's name
    #: Its MJCF file under ``models/``.
    model_file: str = ""
    #: A physical knife (False: the ideal knife, the exact multiplier).
    physical: bool = True
    #: This class's drive is the knife's default.
    default_drive: bool = True
    #: Recommended settings, ``steps_per_period`` included.
    defaults: Mapping[str, float] = MappingProxyType({})
    #: The settings :func:`.knives.realize` may sweep.
    sweeps: tuple[str, ...] = ()
    #: The setting ``knife_k`` gives (None: the knife has none), and its range ``(lo, hi)``.
    k_name: str | None = None
    k_limits: tuple[float, float] | None = None
    #: Why a drive this knife is not built with is refused, by drive (``{arg0}`` names the
    #: drive, ``{arg1}`` the knife).
    drive_refusals: Mapping[str, str] = MappingProxyType({})
    #: The ideal knife's steps per period by use (``run``: a simulation, ``chart``: a
    #: full-body chart point, ``statistics``: a statistics segment); a physical knife's are
    #: its ``defaults``' raised where a probe is unstable (:func:`.knives.stable_steps`).
    steps_by_use: Mapping[str, int] | None = None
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
        # the lateral axis after the first n-1 steps of the last step(n) call (the start of
        # its second-to-last step; the damper's F, knives.damper_force), and at the start of
        # its last step (the true slip, slip())
        self._e_start = None
        self._e_last = None

    # --- the realization ------------------------------------------------------------
    @property
    def settings(self) -> dict:
        return dict(getattr(self.sm, "settings", {}))

    @classmethod
    def check_k(cls, k: float) -> str | None:
        """The range ``knife_k`` must satisfy for this knife, as text, where ``k`` is outside
        it (None: inside, or the knife has no ``knife_k``)."""
        return None

    @classmethod
    def noslip_refusal(cls) -> str | None:
        """Why this knife may not run MuJoCo's noslip post-solver here (None: it may, or it
        has no contact)."""
        return None

    @classmethod
    def build(
        cls, params: SleighParams, *, steps_per_period: int | None, scene: bool, **settings
    ) -> Simulation:
        """This realization's model and simulation at ``params`` (:func:`.knives.make_sim`
        sets its state)."""
        raise NotImplementedError(f"{cls.__name__} has no model builder")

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
        """Set the state from ``(p0, q0)`` at phase ``tau0`` through eq 8, R at ``(x0, y0)``
        with heading ``phi0``."""
        raise NotImplementedError

    def contact(self) -> tuple[float, float, float, int]:
        """``(F, N, use, n)``: the knife's lateral force on the platform (eq 10a's ``F``),
        the normal force, the share of the lateral friction cone in use and the number of
        contacts (``nan, nan, 0`` for a knife that is not a contact)."""
        raise NotImplementedError

    def twin(self) -> Simulation:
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
        self._check_step()
        m, d, n = self.model, self.data, int(n)
        with mujoco_warnings():
            if n > 1:  # (a warning in these steps is kept: MuJoCo counts it past its reset,
                # and mujoco_warnings keeps its text with MuJoCo's time)
                mujoco.mj_step(m, d, nstep=n - 1)
            # mj_step evaluates the kinematics, then integrates qpos: when it returns,
            # site_xmat is still the state's at the START of the step it took.  Here that is
            # the start of the second-to-last step (n > 1; for n = 1 the last's), the axis
            # knives.damper_force averages with the end's
            self._e_start = d.site_xmat[self._site].reshape(3, 3)[:, 1].copy()
            mujoco.mj_step(m, d)
            # the axis at the start of the last step: the implicit step holds the slip along
            # it (the damper's force over the step is -k times v_R(end) . e_last), while the
            # platform turns by w*h during the step (slip())
            self._e_last = d.site_xmat[self._site].reshape(3, 3)[:, 1].copy()
            mujoco.mj_forward(m, d)
            self.health_check()

    def health_check(self) -> None:
        """Raise :class:`.fullbody.MuJoCoWarning` if MuJoCo warned or the state is not
        finite."""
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
        mujoco.mj_objectVelocity(
            self.model, self.data, mujoco.mjtObj.mjOBJ_SITE, self._site, vel, 1
        )
        return float(vel[3]), float(vel[4]), float(vel[2])

    def lateral_slip(self) -> float:
        """Lateral velocity of R (``u2``) on the knife's axis now, at the end of the last
        step: zero for the ideal knife (its equality holds there).

        For a physical knife this is not the slip: the platform turns by ``w*h`` during a
        step, so the end's axis adds about ``u*w*h`` to it (:meth:`slip`).
        """
        return self.platform_velocity()[1]

    def slip(self) -> float:
        """The physical slip: R's world velocity now (the end of the last step) on the
        lateral axis at the START of the last step.

        That axis is the one MuJoCo's step holds the knife along (the step evaluates the
        kinematics, then integrates): the implicit damper's force over the step is exactly
        ``-k`` times this slip, and a contact's friction rows hold it.  The reading on the
        axis at the end (:meth:`lateral_slip`) differs from it by about ``u*w*h``.  Before
        any step (just set or loaded) the two axes are the same, and this is
        :meth:`lateral_slip`; so it is for the ideal knife, whose multiplier holds the
        velocity on the end's axis (its slip there is its residual, below 1e-9).
        """
        if self._e_last is None or not self.physical:
            return self.lateral_slip()
        v = np.zeros(6)
        mujoco.mj_objectVelocity(self.model, self.data, mujoco.mjtObj.mjOBJ_SITE, self._site, v, 0)
        return float(v[3:] @ self._e_last)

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
        self._e_last = None  # no step led here: slip() reads the axis now
        mujoco.mj_setState(self.model, self.data, s, _FULL)
        mujoco.mj_forward(self.model, self.data)

    def renormalise(self, ref: Simulation, c: float) -> None:
        """Put this run back ``c`` times its distance from ``ref`` in the full state, in place.

        ``self <- ref + c (self - ref)`` in ``qpos``, ``qvel`` and ``act``, the time set to
        ``ref``'s, then ``mj_forward``.  In the full state rather than from ``(p, q)``: a
        physical knife's state is not eq 8's (yoke crank, vertical slide, wheel spin, the
        soft knife's lateral slip), and rebuilding the copy from ``(p, q)`` would put it on
        the ideal constraint manifold, off the soft one the reference run is on
        (docs/guides/knives.md, "Choices in the code").
        """
        self._e_last = None  # no step led here: slip() reads the axis now
        self.align(ref)
        renormalise(self.model, ref.data, self.data, c)

    def align(self, ref: Simulation) -> None:
        """Move this run onto ``ref``'s position and heading, its world-frame velocity of R
        turned with it: the same state up to the sleigh's symmetry (eqs 7-12 do not depend
        on ``x, y, phi``), in place.

        Done before :meth:`renormalise` scales the separation: in a contracting regime the
        scale ``d0/d`` exceeds 1 every period, and position and heading differences
        (neutral directions, which ``(p, q)`` does not see) would grow without bound and
        turn the world-frame velocities apart (docs/guides/knives.md, "Choices in the code").
        """
        dphi = self._q["phi"][0] - ref._q["phi"][0]
        if dphi:
            c, s = math.cos(dphi), math.sin(dphi)
            vx, vy = self._v["x"][0], self._v["y"][0]
            self._v["x"][0], self._v["y"][0] = c * vx + s * vy, -s * vx + c * vy
        for j in ("x", "y", "phi"):
            self._q[j][0] = ref._q[j][0]

    def perturb(self, ref: Simulation, dp: float) -> None:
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
        self._e_last = None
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


#: The columns of :func:`sample`: ``slip`` is the physical slip (:meth:`Simulation.slip`, on
#: the axis at the start of the last step), ``slip_end_axis`` the lateral velocity on the axis
#: at its end (:meth:`Simulation.lateral_slip`, the ideal knife's residual).
SAMPLE_KEYS = (
    "p",
    "q",
    "x",
    "y",
    "phi",
    "F",
    "N",
    "use",
    "ncon",
    "slip",
    "slip_end_axis",
    "eta_error",
    "crank_error",
    "drive_force",
)


def sample(
    sim: Simulation, *, periods: int, samples: int, quiet: bool = True, desc: str | None = None
) -> dict:
    """Step ``sim`` ``periods`` periods from its state, sampled ``samples`` times a period.

    The one sampled run: the steps between samples run natively (:meth:`Simulation.step`).

    Parameters
    ----------
    sim : Simulation
    periods, samples : int
        ``samples`` must divide ``sim.steps_per_period``.
    quiet : bool
        No progress bar.
    desc : str, optional
        The progress bar's label.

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
    cols: dict = {k: np.empty(n) for k in SAMPLE_KEYS}
    tau0 = sim.tau

    def record(i):
        cols["p"][i], cols["q"][i] = sim.momenta()
        cols["x"][i], cols["y"][i], cols["phi"][i] = sim.position()
        cols["F"][i], cols["N"][i], cols["use"][i], cols["ncon"][i] = sim.contact()
        cols["slip"][i] = sim.slip()
        cols["slip_end_axis"][i] = sim.lateral_slip()
        cols["eta_error"][i] = sim.drive_residual()
        cols["crank_error"][i] = sim.crank_lag()
        cols["drive_force"][i] = sim.drive_force()

    record(0)
    spent = 0.0
    with _io.progress(n - 1, desc=desc or f"mujoco {sim.knife}+{sim.drive}", quiet=quiet) as bar:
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
