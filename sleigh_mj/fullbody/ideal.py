"""Full-body MuJoCo model of the sleigh, with the knife edge as a velocity equality.

MuJoCo sees only bodies, joints, damping and two actuators (``models/sleigh.xml``):

* the platform on slides ``x``, ``y`` and hinge ``phi``, all anchored at the knife
  point R (frame origin of the platform); damping ``nu1`` on the slides is a force
  ``-nu1 * v_R`` at R, damping ``nu3`` on the hinge a torque ``-nu3 * omega``
  (the Rayleigh function of eq 2 with ``c2 = c1``; ``c2`` does no work since
  ``u2 = 0``);
* the internal mass on slide ``eta`` at ``xi = s``.

Two constraints are added by a compiled MuJoCo control callback, at every
forward evaluation (so at every RK4 stage):

* the knife edge, "lateral velocity of R is zero": ``G1 qvel = 0`` with
  ``G1 = e_eta^T Jp(knife)`` from MuJoCo's site Jacobian;
* the drive, ``eta = eps*sin(tau)``: ``G2 qvel = eps*cos(tau)``.

(A user's model may instead drive ``eta`` by its own servo: the callback then sets the
servo's control to ``eps*sin(tau)`` and holds the knife alone, counting the servo's force;
or, with the model's own knife, only sets that control; :mod:`.user`.)

They are imposed at acceleration level with stabilisation (``G1 qacc =
-dG1/dt qvel - beta*G1 qvel`` and a critically damped correction of ``eta``),
from MuJoCo's own factorised mass matrix (``mj_solveM``), bias force
``qfrc_bias`` and passive force ``qfrc_passive``:
``(G M^-1 G^T) lambda = b - G M^-1 f``, ``f = qfrc_passive - qfrc_bias +
qfrc_applied``.  ``lambda_1`` goes to the actuator ``knife`` (a force along the
platform's eta axis at R, so its moment arm is ``G1``) and is the reaction force
``F`` of eq 10a; ``lambda_2`` goes to the actuator ``drive``.  ``xfrc_applied``
is not included and must stay zero.

The callback is a numba ``cfunc`` handed to ``mujoco.set_mjcb_control``; it
reads ``mjModel``/``mjData`` through byte offsets from :mod:`._layout`, keeps
its scratch in ``mjData.userdata`` (so any number of models and data may be
used at once, in threads), and returns at once for any model whose first
custom numeric is not ``sleigh_constraint`` with its magic number.

Momenta are read back through MuJoCo's own quantities (``mj_subtreeVel``):
``p`` is the total linear momentum along the knife, ``q`` the angular momentum
about R, so eq 4 is checked rather than assumed.
"""

from __future__ import annotations

import ctypes
import glob
import math
import os
import threading
from collections.abc import Mapping
from types import MappingProxyType

import mujoco
import numba as nb
import numpy as np
from numba import types
from numba.extending import intrinsic

from ..errors import ArgumentError
from ..params import MUJOCO_LIMITS, SleighParams, in_range, range_text
from . import _layout
from .simulation import MuJoCoWarning, Simulation, check_health, mujoco_warnings

__all__ = [
    "SleighModel",
    "SleighSim",
    "MODEL_DIR",
    "MuJoCoWarning",
    "ConstraintLost",
    "check_health",
    "check_params",
    "mujoco_warnings",
    "install_constraint",
    "uninstall_constraint",
]

MODEL_DIR = os.path.join(
    os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "models"
)

#: Inertia given to the particle body (MuJoCo needs a positive one); taken off the platform.
PARTICLE_INERTIA = 1e-6
#: Knife-edge stabilisation rate ``beta`` (1/tau) and drive correction frequency.
KNIFE_BETA = 2.0
DRIVE_OMEGA_C = 1.0  # larger gains raise the RK4 error of the corrected eta (measured)

# Layout of the `sleigh_constraint` custom numeric.
_MAGIC = 7105.1917  # marks a model whose constraint is live
_MAGIC_DAMPER = 7105.2917  # ... a model with a native lateral damper: the drive only
_MAGIC_SERVO = 7105.3917  # ... the exact knife, the drive by a servo actuator on eta
_MAGIC_CONTROL = 7105.4917  # ... the model's own knife: only the servo's control eps*sin
(
    _C_MAGIC,
    _C_EPS,
    _C_BETA,
    _C_KP,
    _C_KD,
    _C_SITE,
    _C_ACT_KNIFE,
    _C_ACT_DRIVE,
    _C_ETA_Q,
    _C_ETA_V,
    _C_OMEGA,
    _C_NV,
) = range(12)
_NCONST = 12
# the servo's actuator (gain, bias and force range, as compiled) after them, for the two
# servo branches (:data:`_MAGIC_SERVO`, :data:`_MAGIC_CONTROL`; their numeric has 20 entries)
(_C_SERVO_G, _C_SERVO_B0, _C_SERVO_B1, _C_SERVO_B2, _C_SERVO_GEAR, _C_SERVO_FLO, _C_SERVO_FHI) = (
    range(12, 19)
)
_NCONST_SERVO = 20


class ConstraintLost(MuJoCoWarning):
    """The knife-edge callback is no longer MuJoCo's control callback (someone called
    ``mujoco.set_mjcb_control``): stepping would run the sleigh unconstrained."""


_LOST = (
    "the knife-edge constraint is not MuJoCo's control callback any more "
    "(mujoco.set_mjcb_control was called): the sleigh would slide sideways; restore it "
    "with sleigh_mj.fullbody.install_constraint() (after mujoco.set_mjcb_control(None) "
    "if another callback is set)"
)


# --- pointer helpers for the compiled callback ------------------------------------------


def _pointer_cast(ty):
    """A numba intrinsic that turns an integer address into a ``ty*`` (for ``nb.carray``)."""

    @intrinsic
    def cast(typingctx, addr):
        sig = types.CPointer(ty)(types.int64)

        def codegen(context, builder, signature, args):
            return builder.inttoptr(args[0], context.get_value_type(types.CPointer(ty)))

        return sig, codegen

    return cast


_f64p = _pointer_cast(types.float64)
_i64p = _pointer_cast(types.int64)
_i32p = _pointer_cast(types.int32)


def _libmujoco():
    here = os.path.dirname(mujoco.__file__)
    cands = sorted(
        glob.glob(os.path.join(here, "libmujoco.so*"))
        + glob.glob(os.path.join(here, "libmujoco*.dylib"))
        + glob.glob(os.path.join(here, "mujoco.dll"))
    )
    if not cands:
        raise ImportError(f"libmujoco not found beside {mujoco.__file__}; reinstall mujoco")
    return ctypes.CDLL(cands[0])


_lib = _libmujoco()
_mj_solveM = _lib.mj_solveM
_mj_solveM.argtypes = [ctypes.c_int64] * 4 + [ctypes.c_int]
_mj_solveM.restype = None
_mj_jacSite = _lib.mj_jacSite
_mj_jacSite.argtypes = [ctypes.c_int64] * 4 + [ctypes.c_int]
_mj_jacSite.restype = None
_mj_mulM = _lib.mj_mulM
_mj_mulM.argtypes = [ctypes.c_int64] * 4
_mj_mulM.restype = None
_mjd_smooth_vel = _lib.mjd_smooth_vel
_mjd_smooth_vel.argtypes = [ctypes.c_int64, ctypes.c_int64, ctypes.c_int]
_mjd_smooth_vel.restype = None

_OM, _OD = _layout.offsets()
_M_NV, _M_NNUM, _M_NUMADR, _M_NUMDATA = (
    _OM["nv"],
    _OM["nnumeric"],
    _OM["numeric_adr"],
    _OM["numeric_data"],
)
_M_NUD = _OM["nuserdata"]
_M_NU = _OM["nu"]
_M_GAIN, _M_BIASP, _M_TSTEP, _M_INTEG = (
    _OM["actuator_gainprm"],
    _OM["actuator_biasprm"],
    _OM["opt.timestep"],
    _OM["opt.integrator"],
)
_M_DNNZ, _M_DADR, _M_DCOL, _D_QDERIV = (
    _OM["D_rownnz"],
    _OM["D_rowadr"],
    _OM["D_colind"],
    _OD["qDeriv"],
)
_INT_IMPLICIT = int(mujoco.mjtIntegrator.mjINT_IMPLICIT)
_INT_IMPLICITFAST = int(mujoco.mjtIntegrator.mjINT_IMPLICITFAST)
(_D_QPOS, _D_QVEL, _D_CTRL, _D_BIAS, _D_PASS, _D_APPL, _D_SXMAT, _D_UD, _D_TIME) = (
    _OD["qpos"],
    _OD["qvel"],
    _OD["ctrl"],
    _OD["qfrc_bias"],
    _OD["qfrc_passive"],
    _OD["qfrc_applied"],
    _OD["site_xmat"],
    _OD["userdata"],
    _OD["time"],
)


# error_model="numpy": a division by zero in the callback gives inf/nan (which MuJoCo's
# acceleration check then reports as one warning) instead of a Python exception, which a
# cfunc cannot raise and numba would print as "Exception ignored" at every call
@nb.njit(nogil=True, error_model="numpy")
def _damper_drive(m, d, c):  # noqa: C901
    """The exact drive of a model whose knife edge is a native lateral damper, solved with
    the implicit integrator's own matrix (``models/sleigh_damper.xml``).

    ``implicit`` and ``implicitfast`` advance ``v' = v + h*Mt^-1 f``, ``qpos' = qpos +
    h*v'`` with ``Mt = M - h*qDeriv`` and ``f = qfrc_passive - qfrc_bias + qfrc_applied +
    qfrc_actuator`` (MuJoCo's ``mj_implicitSkip``).  ``qDeriv`` is MuJoCo's own
    ``mjd_smooth_vel`` at this state (the damper's ``-k*G1^T G1``, the joint damping and,
    for ``implicit``, the bias forces' derivative), called here as the integrator will call
    it.  The damper's force ``(gain*ctrl + bias_v*G1 v) G1^T`` is not in any ``qfrc`` yet
    when the control callback runs (actuation comes after it), so it is added here.  The
    drive force ``lambda`` along ``eta`` makes the step end exactly on the drive,
    ``eta' = eps*sin(Omega*(tau + h))``: ``(Mt^-1 (f + lambda e_eta))_eta =
    (eps*sin(Omega*(tau+h)) - eta - h*eta_dot)/h**2``.  ``Mt`` (``nv x nv``, dense, from
    ``mj_mulM`` and ``qDeriv``) is LU-factorised without pivoting (as MuJoCo's own
    ``implicit``) in ``mjData.userdata``.  Other integrators: nothing is done.
    """
    nv = nb.carray(_i64p(m + _M_NV), 1)[0]
    integ = nb.carray(_i32p(m + _M_INTEG), 1)[0]
    if (
        nv != c[_C_NV]
        or nb.carray(_i64p(m + _M_NUD), 1)[0] < nv * nv + 5 * nv
        or nb.carray(_i64p(m + _M_NUD), 1)[0] < 3 * nv
        or (integ != _INT_IMPLICIT and integ != _INT_IMPLICITFAST)
    ):
        return
    qpos = nb.carray(_f64p(nb.carray(_i64p(d + _D_QPOS), 1)[0]), nv + 1)
    qvel = nb.carray(_f64p(nb.carray(_i64p(d + _D_QVEL), 1)[0]), nv)
    ctrl = nb.carray(_f64p(nb.carray(_i64p(d + _D_CTRL), 1)[0]), nb.carray(_i64p(m + _M_NU), 1)[0])
    bias = nb.carray(_f64p(nb.carray(_i64p(d + _D_BIAS), 1)[0]), nv)
    pasv = nb.carray(_f64p(nb.carray(_i64p(d + _D_PASS), 1)[0]), nv)
    appl = nb.carray(_f64p(nb.carray(_i64p(d + _D_APPL), 1)[0]), nv)
    ka = int(c[_C_ACT_KNIFE])
    kd = int(c[_C_ACT_DRIVE])
    gain = nb.carray(_f64p(nb.carray(_i64p(m + _M_GAIN), 1)[0] + 8 * 10 * ka), 1)[0]
    bv = nb.carray(_f64p(nb.carray(_i64p(m + _M_BIASP), 1)[0] + 8 * (10 * ka + 2)), 1)[0]
    h = nb.carray(_f64p(m + _M_TSTEP), 1)[0]
    site = int(c[_C_SITE])
    xmat = nb.carray(_f64p(nb.carray(_i64p(d + _D_SXMAT), 1)[0] + 72 * site), 9)
    udp = nb.carray(_i64p(d + _D_UD), 1)[0]
    ud = nb.carray(_f64p(udp), nv * nv + 5 * nv)
    tau = nb.carray(_f64p(d + _D_TIME), 1)[0]
    # G1 = e_eta^T Jp(knife) into ud[0:nv] (over the Jacobian's first row, read first)
    _mj_jacSite(m, d, udp, 0, site)
    ey0, ey1, ey2 = xmat[1], xmat[4], xmat[7]
    vlat = 0.0
    for j in range(nv):
        g = ey0 * ud[j] + ey1 * ud[nv + j] + ey2 * ud[2 * nv + j]
        ud[j] = g
        vlat += g * qvel[j]
    fk = gain * ctrl[ka] + bv * vlat  # the damper's force, as mj_fwdActuation will compute it
    # f in ud[nv:2nv], e_eta in ud[2nv:3nv]
    iev = int(c[_C_ETA_V])
    for j in range(nv):
        ud[nv + j] = pasv[j] - bias[j] + appl[j] + fk * ud[j]
        ud[2 * nv + j] = 0.0
    ud[2 * nv + iev] = 1.0
    # Mt = M - h*qDeriv in ud[3nv:3nv+nv^2] (row-major): M column by column, then qDeriv
    _mjd_smooth_vel(m, d, 1 if integ == _INT_IMPLICIT else 0)
    a0 = 3 * nv
    u0 = a0 + nv * nv
    for j in range(nv):
        for i in range(nv):
            ud[u0 + i] = 0.0
        ud[u0 + j] = 1.0
        _mj_mulM(m, d, udp + 8 * (u0 + nv), udp + 8 * u0)
        for i in range(nv):
            ud[a0 + i * nv + j] = ud[u0 + nv + i]
    rownnz = nb.carray(_i32p(nb.carray(_i64p(m + _M_DNNZ), 1)[0]), nv)
    rowadr = nb.carray(_i32p(nb.carray(_i64p(m + _M_DADR), 1)[0]), nv)
    nD = rowadr[nv - 1] + rownnz[nv - 1]
    colind = nb.carray(_i32p(nb.carray(_i64p(m + _M_DCOL), 1)[0]), nD)
    qd = nb.carray(_f64p(nb.carray(_i64p(d + _D_QDERIV), 1)[0]), nD)
    for i in range(nv):
        for p in range(rowadr[i], rowadr[i] + rownnz[i]):
            ud[a0 + i * nv + colind[p]] -= h * qd[p]
    # LU without pivoting, in place (unit lower L below the diagonal, U on and above)
    for j in range(nv):
        piv = ud[a0 + j * nv + j]
        for i in range(j + 1, nv):
            l = ud[a0 + i * nv + j] / piv
            ud[a0 + i * nv + j] = l
            for p in range(j + 1, nv):
                ud[a0 + i * nv + p] -= l * ud[a0 + j * nv + p]
    # solve for f and e_eta (forward, then backward substitution)
    for r in (nv, 2 * nv):
        for i in range(nv):
            s = ud[r + i]
            for p in range(i):
                s -= ud[a0 + i * nv + p] * ud[r + p]
            ud[r + i] = s
        for i in range(nv - 1, -1, -1):
            s = ud[r + i]
            for p in range(i + 1, nv):
                s -= ud[a0 + i * nv + p] * ud[r + p]
            ud[r + i] = s / ud[a0 + i * nv + i]
    om = c[_C_OMEGA]
    ieq = int(c[_C_ETA_Q])
    b2 = (c[_C_EPS] * math.sin(om * (tau + h)) - qpos[ieq] - h * qvel[iev]) / (h * h)
    ctrl[kd] = (b2 - ud[nv + iev]) / ud[2 * nv + iev]


def _constraint_body(m, d):
    if nb.carray(_i64p(m + _M_NNUM), 1)[0] < 1:
        return
    adr = nb.carray(_i32p(nb.carray(_i64p(m + _M_NUMADR), 1)[0]), 1)[0]
    c = nb.carray(_f64p(nb.carray(_i64p(m + _M_NUMDATA), 1)[0] + 8 * adr), _NCONST)
    magic = c[_C_MAGIC]
    if magic == _MAGIC_DAMPER:
        _damper_drive(m, d, c)
        return
    if magic == _MAGIC_CONTROL or magic == _MAGIC_SERVO:
        c = nb.carray(_f64p(nb.carray(_i64p(m + _M_NUMDATA), 1)[0] + 8 * adr), _NCONST_SERVO)
        nu = nb.carray(_i64p(m + _M_NU), 1)[0]
        ctrl = nb.carray(_f64p(nb.carray(_i64p(d + _D_CTRL), 1)[0]), nu)
        tau = nb.carray(_f64p(d + _D_TIME), 1)[0]
        ctrl[int(c[_C_ACT_DRIVE])] = c[_C_EPS] * math.sin(c[_C_OMEGA] * tau)
    if magic == _MAGIC or magic == _MAGIC_SERVO:
        _ideal_knife(m, d, c, magic == _MAGIC_SERVO)


@nb.njit(nogil=True, error_model="numpy")
def _servo_knife(m, d, c, ud, udp, nv, qpos, qvel, ctrl, b1) -> None:
    """The exact knife beside the user's servo: the servo's force, as mj_fwdActuation will
    compute it (clamped to its force range), added to ``f``; one multiplier."""
    ieq, iev = int(c[_C_ETA_Q]), int(c[_C_ETA_V])
    g = c[_C_SERVO_GEAR]
    fs = (
        c[_C_SERVO_G] * ctrl[int(c[_C_ACT_DRIVE])]
        + c[_C_SERVO_B0]
        + c[_C_SERVO_B1] * g * qpos[ieq]
        + c[_C_SERVO_B2] * g * qvel[iev]
    )
    fs = min(max(fs, c[_C_SERVO_FLO]), c[_C_SERVO_FHI])
    ud[6 * nv + iev] += g * fs
    _mj_solveM(m, d, udp + 8 * 9 * nv, udp + 8 * 6 * nv, 2)
    a11 = 0.0
    g1f = 0.0
    for j in range(nv):
        a11 += ud[7 * nv + j] * ud[10 * nv + j]
        g1f += ud[7 * nv + j] * ud[9 * nv + j]
    ctrl[int(c[_C_ACT_KNIFE])] = (b1 - g1f) / a11


@nb.njit(nogil=True, error_model="numpy")
def _ideal_knife(m, d, c, servo) -> None:
    """The exact knife and drive (or, with ``servo``, the knife beside the user's servo)."""
    nv = nb.carray(_i64p(m + _M_NV), 1)[0]
    if nv != c[_C_NV] or nb.carray(_i64p(m + _M_NUD), 1)[0] < 12 * nv:
        return
    qpos = nb.carray(_f64p(nb.carray(_i64p(d + _D_QPOS), 1)[0]), nv + 1)
    qvel = nb.carray(_f64p(nb.carray(_i64p(d + _D_QVEL), 1)[0]), nv)
    nu = nb.carray(_i64p(m + _M_NU), 1)[0]
    ctrl = nb.carray(_f64p(nb.carray(_i64p(d + _D_CTRL), 1)[0]), nu)
    bias = nb.carray(_f64p(nb.carray(_i64p(d + _D_BIAS), 1)[0]), nv)
    pasv = nb.carray(_f64p(nb.carray(_i64p(d + _D_PASS), 1)[0]), nv)
    appl = nb.carray(_f64p(nb.carray(_i64p(d + _D_APPL), 1)[0]), nv)
    site = int(c[_C_SITE])
    xmat = nb.carray(_f64p(nb.carray(_i64p(d + _D_SXMAT), 1)[0] + 72 * site), 9)
    udp = nb.carray(_i64p(d + _D_UD), 1)[0]
    ud = nb.carray(_f64p(udp), 12 * nv)
    tau = nb.carray(_f64p(d + _D_TIME), 1)[0]
    # site Jacobian: jacp = ud[0:3nv], jacr = ud[3nv:6nv] (row-major 3 x nv)
    _mj_jacSite(m, d, udp, udp + 8 * 3 * nv, site)
    # e_eta: second column of the site frame (the knife's lateral direction)
    ey0, ey1, ey2 = xmat[1], xmat[4], xmat[7]
    v0 = 0.0
    v1 = 0.0
    v2 = 0.0
    w0 = 0.0
    w1 = 0.0
    w2 = 0.0
    for j in range(nv):
        v0 += ud[j] * qvel[j]
        v1 += ud[nv + j] * qvel[j]
        v2 += ud[2 * nv + j] * qvel[j]
        w0 += ud[3 * nv + j] * qvel[j]
        w1 += ud[4 * nv + j] * qvel[j]
        w2 += ud[5 * nv + j] * qvel[j]
    vlat = ey0 * v0 + ey1 * v1 + ey2 * v2
    # d(e_eta)/dt = omega x e_eta; R is the frame origin of the body that carries it, so the
    # velocity-product part of its acceleration, omega x (omega x r), vanishes (r = 0).
    dey0 = w1 * ey2 - w2 * ey1
    dey1 = w2 * ey0 - w0 * ey2
    dey2 = w0 * ey1 - w1 * ey0
    b1 = -(dey0 * v0 + dey1 * v1 + dey2 * v2) - c[_C_BETA] * vlat
    eps = c[_C_EPS]
    om = c[_C_OMEGA]
    ieq = int(c[_C_ETA_Q])
    iev = int(c[_C_ETA_V])
    sn = math.sin(om * tau)
    cs = math.cos(om * tau)
    b2 = (
        -eps * om * om * sn
        - c[_C_KD] * (qvel[iev] - eps * om * cs)
        - c[_C_KP] * (qpos[ieq] - eps * sn)
    )
    # right-hand sides [f, G1^T, G2^T] in ud[6nv:9nv]; M^-1 of them in ud[9nv:12nv]
    for j in range(nv):
        ud[6 * nv + j] = pasv[j] - bias[j] + appl[j]
        ud[7 * nv + j] = ey0 * ud[j] + ey1 * ud[nv + j] + ey2 * ud[2 * nv + j]
        ud[8 * nv + j] = 0.0
    ud[8 * nv + iev] = 1.0
    if servo:  # the drive is the servo's force
        _servo_knife(m, d, c, ud, udp, nv, qpos, qvel, ctrl, b1)
        return
    _mj_solveM(m, d, udp + 8 * 9 * nv, udp + 8 * 6 * nv, 3)
    a11 = 0.0
    a12 = 0.0
    a22 = 0.0
    g1f = 0.0
    for j in range(nv):
        g1 = ud[7 * nv + j]
        a11 += g1 * ud[10 * nv + j]
        a12 += g1 * ud[11 * nv + j]
        g1f += g1 * ud[9 * nv + j]
    a22 = ud[11 * nv + iev]
    g2f = ud[9 * nv + iev]
    r1 = b1 - g1f
    r2 = b2 - g2f
    det = a11 * a22 - a12 * a12
    ctrl[int(c[_C_ACT_KNIFE])] = (a22 * r1 - a12 * r2) / det
    ctrl[int(c[_C_ACT_DRIVE])] = (a11 * r2 - a12 * r1) / det


_install_lock = threading.Lock()


_compiled: list = []
_compile_lock = threading.Lock()


def _callback():
    """The compiled control callback (a numba ``cfunc``), compiled on first use.

    Compiling it takes about 1.5 s, so it is done where a model that needs it is built
    (:class:`SleighModel` with the constraint or the exact drive), not when the module is
    imported: the physical knives with the yoke, a refused command and a Dask worker that
    steps nothing never pay it.
    """
    if not _compiled:
        with _compile_lock:
            if not _compiled:
                _compiled.append(
                    nb.cfunc(
                        types.void(types.int64, types.int64), nopython=True, error_model="numpy"
                    )(_constraint_body)
                )
    return _compiled[0]


def install_constraint() -> None:
    """Make the compiled constraint MuJoCo's control callback (idempotent).

    Raises
    ------
    RuntimeError
        If another control callback is installed; sleigh_mj will not replace it.
    """
    with _install_lock:
        cur = mujoco.get_mjcb_control()
        if cur is None:
            mujoco.set_mjcb_control(_callback().ctypes)
        elif not _is_ours(cur):
            raise RuntimeError(
                "another mjcb_control callback is installed; sleigh_mj needs the "
                "control callback for the knife edge: call "
                "mujoco.set_mjcb_control(None) first"
            )


def uninstall_constraint() -> None:
    """Remove the compiled constraint from MuJoCo's control callback (bare MuJoCo)."""
    with _install_lock:
        if _is_ours(mujoco.get_mjcb_control()):
            mujoco.set_mjcb_control(None)


def _is_ours(cb) -> bool:
    if cb is None or not _compiled:  # never compiled here: it cannot be ours
        return False
    if cb is _compiled[0].ctypes:
        return True
    try:
        return ctypes.cast(cb, ctypes.c_void_p).value == _compiled[0].address
    except (TypeError, ctypes.ArgumentError):
        return False


# --- the model -----------------------------------------------------------------------


def check_params(params: SleighParams) -> None:
    """Refuse parameters the MuJoCo model cannot hold (:data:`params.MUJOCO_LIMITS`: its
    compiler needs every moving mass above ``mjMINVAL``), before any work.

    Parameters
    ----------
    params : SleighParams

    Raises
    ------
    ValueError
        ``"--mu must satisfy 1e-06 <= mu <= 0.999999 for the MuJoCo model, got ..."``.
    """
    for name in MUJOCO_LIMITS:
        if not in_range(name, getattr(params, name), MUJOCO_LIMITS):
            raise ArgumentError(
                name,
                f"{{arg}} must satisfy {range_text(name, MUJOCO_LIMITS)} "
                f"for the MuJoCo model, got {getattr(params, name)!r}",
            )


def _check_model_args(steps_per_period, scene, knife_k, spec, servo) -> None:
    """:class:`SleighModel`'s arguments checked, before any work."""
    if int(steps_per_period) != steps_per_period or steps_per_period < 8:
        raise ArgumentError(
            "steps_per_period", f"{{arg}} must be an integer >= 8, got {steps_per_period!r}"
        )
    if knife_k is not None and not (math.isfinite(knife_k) and knife_k > 0):
        raise ArgumentError(
            "knife_k", f"{{arg}} must be finite and > 0 (damping k), got {knife_k!r}"
        )
    if knife_k is not None and scene:
        raise ValueError("scene=True needs the ideal knife (knife_k=None)")
    if servo and (spec is None or knife_k is not None):
        raise ValueError("servo=True takes a spec= with the ideal knife")
    if spec is not None and scene:
        raise ValueError("spec= takes no scene")


def _magic(constrained: bool, servo: bool, knife_k) -> float:
    """The callback's branch for a model: none, the exact knife and drive, the knife beside
    a servo, the damper's drive."""
    if not constrained:
        return 0.0
    if servo:
        return _MAGIC_SERVO
    return _MAGIC if knife_k is None else _MAGIC_DAMPER


def control_constants(m, act: int, eps: float) -> np.ndarray:
    """The callback's constants for a model whose own knife runs beside its own servo: only
    ``ctrl[act] = eps*sin(tau)`` is set (the ``sleigh_constraint`` numeric's 20 entries,
    :mod:`.user`'s :class:`~.user.UserKnifeModel`).

    Parameters
    ----------
    m : mujoco.MjModel
    act : int
        The servo actuator.
    eps : float
        The drive's amplitude.

    Returns
    -------
    ndarray, shape (20,)
    """
    c = np.zeros(_NCONST_SERVO)
    c[_C_MAGIC], c[_C_EPS], c[_C_OMEGA] = _MAGIC_CONTROL, eps, 1.0
    _servo_params(m, act, c)
    return c


def _servo_params(m, act: int, c) -> None:
    """Copy actuator ``act``'s gain, bias, gear and force range (as compiled in ``m``) into
    the servo entries of the callback's constants ``c`` (:data:`_NCONST_SERVO`), its index
    into the drive's; ``c`` in place."""
    c[_C_ACT_DRIVE] = act
    c[_C_SERVO_G] = m.actuator_gainprm[act, 0]
    c[_C_SERVO_B0], c[_C_SERVO_B1], c[_C_SERVO_B2] = m.actuator_biasprm[act, :3]
    c[_C_SERVO_GEAR] = m.actuator_gear[act, 0]
    limited = bool(m.actuator_forcelimited[act])
    lo, hi = m.actuator_forcerange[act] if limited else (-math.inf, math.inf)
    c[_C_SERVO_FLO], c[_C_SERVO_FHI] = lo, hi


class SleighModel:
    """The compiled MJCF model of the sleigh for one :class:`SleighParams`.

    Parameters
    ----------
    params : SleighParams
    steps_per_period : int, keyword-only
        RK4 steps per period of the drive (timestep ``2*pi/steps_per_period``).
    scene : bool, keyword-only
        Compile ``models/scene.xml`` (floor, lights, cameras) instead of
        ``models/sleigh.xml``; the physics is the same.
    constrained : bool, keyword-only
        Mark the model for the knife-edge callback (``False`` gives the same model
        with free lateral sliding and an undriven mass).
    knife_k : float, optional, keyword-only
        A physical knife instead of the exact one: ``models/sleigh_damper.xml``, a
        native lateral damper at R (force ``-knife_k * v_lat``) integrated by
        ``implicitfast``, with the drive still exact (computed with implicitfast's own
        matrix, see :func:`_damper_drive`); ``steps_per_period`` are then
        ``implicit`` steps.
    spec : mujoco.MjSpec, optional, keyword-only
        A spec already in the reference model's form (its bodies ``platform`` and
        ``mass``, joints ``x``, ``y``, ``phi``, ``eta``, site and actuators ``knife``,
        actuator ``drive``, the numeric ``sleigh_constraint`` first), in the paper's
        units, written by :func:`.user.exact_model`; it is compiled as it is (only the
        timestep set).  With ``knife_k`` its ``knife`` actuator is a lateral damper of
        that damping and its integrator implicit (:func:`.user.user_model`).
    servo : bool, keyword-only
        With ``spec``: the ``drive`` actuator is the model's own servo on ``eta`` (fixed
        gain, affine or no bias, no activation), given ``ctrl = eps*sin(tau)`` by the
        callback, which then holds only the knife (its multiplier counts the servo's
        force as MuJoCo will compute it, clamped to its force range).

    Attributes
    ----------
    model : mujoco.MjModel
    params : SleighParams
    """

    def __init__(
        self,
        params: SleighParams,
        *,
        steps_per_period: int = 400,
        scene: bool = False,
        constrained: bool = True,
        knife_k: float | None = None,
        spec: mujoco.MjSpec | None = None,
        servo: bool = False,
    ):
        _check_model_args(steps_per_period, scene, knife_k, spec, servo)
        self.params = params
        self.knife_k = None if knife_k is None else float(knife_k)
        self.steps_per_period = int(steps_per_period)
        self.settings = (
            {}
            if knife_k is None
            else {"k": self.knife_k, "steps_per_period": self.steps_per_period}
        )
        if spec is not None:  # a model already in the reference's form (user.user_model)
            check_params(params)
            self.spec = spec
            self.spec.option.timestep = 2 * math.pi / self.steps_per_period
        else:
            self.spec = mujoco.MjSpec.from_file(
                os.path.join(
                    MODEL_DIR,
                    "scene.xml"
                    if scene
                    else "sleigh.xml"
                    if knife_k is None
                    else "sleigh_damper.xml",
                )
            )
            self._apply(self.spec, params)
        if self.knife_k is not None and spec is None:
            act = self.spec.actuator("knife")
            act.gainprm[0], act.biasprm[2] = self.knife_k, -self.knife_k
        try:
            self.model = self.spec.compile()
        except ValueError as e:  # MuJoCo's compiler text is several lines: keep the first
            first = (str(e).strip().splitlines() or [""])[0]
            raise ValueError(
                f"the MuJoCo model does not compile for these parameters: {first}"
            ) from None
        m = self.model
        self.ids = {
            "platform": m.body("platform").id,
            "mass": m.body("mass").id,
            "knife_site": m.site("knife").id,
            "knife": m.actuator("knife").id,
            "drive": m.actuator("drive").id,
        }
        self.qpos_adr = {j: int(m.joint(j).qposadr[0]) for j in ("x", "y", "phi", "eta")}
        self.dof_adr = {j: int(m.joint(j).dofadr[0]) for j in ("x", "y", "phi", "eta")}
        n = _NCONST_SERVO if servo else _NCONST
        c = np.zeros(n)
        c[_C_MAGIC] = _magic(constrained, servo, knife_k)
        c[_C_EPS] = params.eps
        c[_C_BETA] = KNIFE_BETA
        c[_C_KP] = DRIVE_OMEGA_C**2
        c[_C_KD] = 2 * DRIVE_OMEGA_C
        c[_C_SITE] = self.ids["knife_site"]
        c[_C_ACT_KNIFE] = self.ids["knife"]
        c[_C_ACT_DRIVE] = self.ids["drive"]
        c[_C_ETA_Q] = self.qpos_adr["eta"]
        c[_C_ETA_V] = self.dof_adr["eta"]
        c[_C_OMEGA] = 1.0
        c[_C_NV] = m.nv
        if servo:
            _servo_params(m, self.ids["drive"], c)
        nid = m.numeric("sleigh_constraint").id
        if nid != 0 or m.numeric_size[0] != n:
            raise ValueError(
                "models/sleigh.xml: `sleigh_constraint` must be the first custom "
                f"numeric, of size {n}"
            )
        a = m.numeric_adr[0]
        m.numeric_data[a : a + n] = c
        self.constrained = constrained
        if constrained:
            install_constraint()

    def _apply(self, spec, prm: SleighParams) -> None:
        spec.option.timestep = 2 * math.pi / self.steps_per_period
        ip = PARTICLE_INERTIA
        check_params(prm)
        plat = spec.body("platform")
        plat.mass = 1.0 - prm.mu
        plat.ipos = [prm.a, 0.0, 0.0]
        plat.inertia = [prm.I0 - ip] * 3
        part = spec.body("mass")
        part.pos = [prm.s, 0.0, 0.0]
        part.mass = prm.mu
        part.inertia = [ip] * 3
        for j in ("x", "y"):
            spec.joint(j).damping = [prm.nu1, 0.0, 0.0]  # linear term only
        spec.joint("phi").damping = [prm.nu3, 0.0, 0.0]
        # geometry only (massless): deck over the span of R, C and the rail, rail over +-eps
        lo, hi = min(0.0, prm.a, prm.s) - 0.4, max(0.0, prm.a, prm.s) + 0.4
        width = max(0.45, 1.15 * prm.eps + 0.15)
        deck = spec.geom("deck")
        deck.pos = [(lo + hi) / 2, 0.0, 0.06]
        deck.size = [(hi - lo) / 2, width, 0.03]
        rail = spec.geom("rail")
        half = max(prm.eps, 0.05) + 0.1
        rail.fromto = [prm.s, -half, 0.1, prm.s, half, 0.1]

    def inertia_about_R(self, eta: float = 0.0) -> float:
        """Total moment of inertia about R (vertical axis) of the compiled model."""
        m = self.model
        pb, mb = self.ids["platform"], self.ids["mass"]
        a = m.body_ipos[pb]
        s = m.body_pos[mb] + m.body_ipos[mb]
        return float(
            m.body_inertia[pb, 2]
            + m.body_mass[pb] * (a[0] ** 2 + a[1] ** 2)
            + m.body_inertia[mb, 2]
            + m.body_mass[mb] * (s[0] ** 2 + (s[1] + eta) ** 2)
        )


class SleighSim(Simulation):
    """The ideal knife with the exact drive: one simulation of a :class:`SleighModel`.

    A :class:`.simulation.Simulation` (build it with :func:`.knives.make_sim`, or from a
    model here).

    Parameters
    ----------
    model : SleighModel
    p0, q0 : float, keyword-only
        Momenta at phase ``tau0``, mapped to platform velocities by eq 8.
    tau0 : float, keyword-only
    x0, y0, phi0 : float, keyword-only
        Initial position of R and heading.
    """

    knife, drive = "ideal", "prescribed"
    force_from_start = True
    model_file = "sleigh.xml"
    physical = False
    defaults: Mapping[str, float] = MappingProxyType({"steps_per_period": 400})
    steps_by_use: Mapping[str, int] = MappingProxyType(
        {"run": 400, "chart": 800, "statistics": 1600}
    )
    drive_refusals: Mapping[str, str] = MappingProxyType(
        {"yoke": "{arg0} yoke needs a physical knife ({arg1} damper, skate or wheel)"}
    )

    @classmethod
    def build(cls, params, *, steps_per_period=None, scene=False, **settings) -> Simulation:
        """The reference model at ``params`` (:class:`SleighModel`), ``defaults``' steps
        where none are given.

        Raises
        ------
        ArgumentError
            A setting given: the ideal knife has none.
        """
        if settings:
            raise ArgumentError("knife_k", "{arg} needs a physical knife (damper, skate or wheel)")
        spp = steps_per_period or cls.steps_by_use["run"]
        return cls(SleighModel(params, steps_per_period=spp, scene=scene))

    def __init__(
        self,
        model: SleighModel,
        *,
        p0: float = 0.0,
        q0: float = 0.0,
        tau0: float = 0.0,
        x0: float = 0.0,
        y0: float = 0.0,
        phi0: float = 0.0,
    ):
        if not isinstance(model, SleighModel):
            raise TypeError(
                f"SleighSim needs a compiled SleighModel, got "
                f"{type(model).__name__}: use SleighSim(SleighModel(params))"
            )
        if model.knife_k is not None and type(self) is SleighSim:
            raise TypeError(
                "a SleighModel with knife_k is the damper with the exact drive: "
                "use sleigh_mj.fullbody.knives.DamperSim(model) or "
                "sleigh_mj.fullbody.knives.make_sim(params, knife='damper', "
                "drive='prescribed')"
            )
        super().__init__(model)
        self.set_state(p0=p0, q0=q0, tau0=tau0, x0=x0, y0=y0, phi0=phi0)

    # state in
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
        """Set the state from ``(p0, q0)`` at phase ``tau0`` through eq 8."""
        mujoco.mj_resetData(self.model, self.data)
        self._e_start = None
        self._set_platform(p0=p0, q0=q0, tau0=tau0, x0=x0, y0=y0, phi0=phi0)
        mujoco.mj_forward(self.model, self.data)

    def _check_step(self) -> None:
        """Raise :class:`ConstraintLost` if the model is constrained and the knife-edge
        callback is not installed (an identity test, ~0.1 us)."""
        if self.sm.constrained and not _is_ours(mujoco.get_mjcb_control()):
            raise ConstraintLost(_LOST)

    def contact(self) -> tuple[float, float, float, int]:
        """``(F, nan, nan, 0)``: the multiplier ``F`` of eq 10a (the knife is not a contact)."""
        return self.knife_force(), math.nan, math.nan, 0

    def knife_force(self) -> float:
        """Reaction force ``F`` of the knife: the multiplier, as the `knife` actuator's force."""
        return float(self.data.actuator_force[self.sm.ids["knife"]])

    def drive_force(self) -> float:
        """Force of the `drive` actuator on the internal mass."""
        return float(self.data.actuator_force[self.sm.ids["drive"]])
