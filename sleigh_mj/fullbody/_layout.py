"""Byte offsets of ``mjModel`` and ``mjData`` fields, for the compiled constraint.

The layouts are rebuilt at import from MuJoCo's own declarations
(:mod:`mujoco.introspect`) as ctypes structures, so they follow the installed
MuJoCo version, and are then checked against live objects (pointer fields must
hold the addresses of the corresponding numpy arrays, size fields their
values).  A mismatch raises ``ImportError`` with the versions involved.
"""

from __future__ import annotations

import ctypes

import mujoco
from mujoco.introspect import ast_nodes as _ast
from mujoco.introspect import structs as _structs

__all__ = ["offsets"]

_SCALARS = {
    "mjtNum": ctypes.c_double,
    "double": ctypes.c_double,
    "float": ctypes.c_float,
    "int": ctypes.c_int,
    "unsigned int": ctypes.c_uint,
    "mjtSize": ctypes.c_int64,
    "size_t": ctypes.c_size_t,
    "uintptr_t": ctypes.c_size_t,
    "uint64_t": ctypes.c_uint64,
    "mjtBool": ctypes.c_ubyte,
    "mjtByte": ctypes.c_ubyte,
    "char": ctypes.c_char,
}
_cache: dict = {}


def _ctype(t):
    if isinstance(t, _ast.ArrayType):
        inner = _ctype(t.inner_type)
        for n in reversed(t.extents):
            inner = inner * n
        return inner
    if isinstance(t, _ast.PointerType):
        return ctypes.c_void_p
    if isinstance(t, (_ast.AnonymousStructDecl, _ast.AnonymousUnionDecl)):
        return _build(t, union=isinstance(t, _ast.AnonymousUnionDecl))
    name = t.name
    if name in _SCALARS:
        return _SCALARS[name]
    if name in _structs.STRUCTS:
        return _struct(name)
    if name.startswith("mjt"):  # enums
        return ctypes.c_int
    raise TypeError(f"unknown MuJoCo field type {name!r}")


def _build(decl, union=False):
    fields = []
    for i, f in enumerate(decl.fields):
        if isinstance(f, (_ast.AnonymousUnionDecl, _ast.AnonymousStructDecl)):
            fields.append((f"_anon{i}", _ctype(f)))
        else:
            fields.append((f.name, _ctype(f.type)))
    base = ctypes.Union if union else ctypes.Structure
    return type(f"_{id(decl)}", (base,), {"_fields_": fields})


def _struct(name):
    if name not in _cache:
        _cache[name] = _build(_structs.STRUCTS[name])
    return _cache[name]


def _verify(off_m, off_d):
    m = mujoco.MjModel.from_xml_string(
        "<mujoco><custom><numeric name='n' data='1 2 3'/></custom><worldbody><body>"
        "<joint name='j0' type='slide'/><joint type='hinge'/><geom size='.1'/><site name='s'/></body>"
        "</worldbody><actuator><motor joint='j0'/></actuator>"
        "<size nuserdata='3'/><option timestep='0.00123' integrator='implicitfast'/></mujoco>"
    )
    d = mujoco.MjData(m)
    d.time = 1.25

    def ptr(base, off):
        return ctypes.c_void_p.from_address(base + off).value

    def i64(base, off):
        return ctypes.c_int64.from_address(base + off).value

    checks = [
        (ptr(d._address, off_d["qpos"]), d.qpos.ctypes.data),
        (ptr(d._address, off_d["qvel"]), d.qvel.ctypes.data),
        (ptr(d._address, off_d["ctrl"]), d.ctrl.ctypes.data),
        (ptr(d._address, off_d["qfrc_bias"]), d.qfrc_bias.ctypes.data),
        (ptr(d._address, off_d["qfrc_passive"]), d.qfrc_passive.ctypes.data),
        (ptr(d._address, off_d["qfrc_applied"]), d.qfrc_applied.ctypes.data),
        (ptr(d._address, off_d["site_xmat"]), d.site_xmat.ctypes.data),
        (ptr(d._address, off_d["userdata"]), d.userdata.ctypes.data),
        (ctypes.c_double.from_address(d._address + off_d["time"]).value, 1.25),
        (i64(m._address, off_m["nv"]), m.nv),
        (i64(m._address, off_m["nu"]), m.nu),
        (i64(m._address, off_m["nnumeric"]), m.nnumeric),
        (i64(m._address, off_m["nuserdata"]), m.nuserdata),
        (ptr(m._address, off_m["numeric_adr"]), m.numeric_adr.ctypes.data),
        (ptr(m._address, off_m["numeric_data"]), m.numeric_data.ctypes.data),
        (ptr(m._address, off_m["actuator_gainprm"]), m.actuator_gainprm.ctypes.data),
        (ptr(m._address, off_m["actuator_biasprm"]), m.actuator_biasprm.ctypes.data),
        (ptr(m._address, off_m["D_rownnz"]), m.D_rownnz.ctypes.data),
        (ptr(m._address, off_m["D_rowadr"]), m.D_rowadr.ctypes.data),
        (ptr(m._address, off_m["D_colind"]), m.D_colind.ctypes.data),
        (ptr(d._address, off_d["qDeriv"]), d.qDeriv.ctypes.data),
        (ctypes.c_double.from_address(m._address + off_m["opt.timestep"]).value, m.opt.timestep),
        (
            ctypes.c_int.from_address(m._address + off_m["opt.integrator"]).value,
            int(m.opt.integrator),
        ),
    ]
    bad = [i for i, (a, b) in enumerate(checks) if a != b]
    if bad:
        raise ImportError(
            f"sleigh_mj could not map the memory layout of MuJoCo {mujoco.__version__} "
            f"(checks {bad} failed); install a MuJoCo 4.x release supported by this version "
            "of sleigh-mj"
        )


def offsets() -> tuple[dict, dict]:
    """Byte offsets of every field, ``(mjModel, mjData)``, verified on live objects.

    ``mjModel``'s options appear as ``"opt.<name>"`` (e.g. ``"opt.timestep"``)."""
    if "offsets" not in _cache:
        M, Dt = _struct("mjModel"), _struct("mjData")
        off_m = {f[0]: getattr(M, f[0]).offset for f in M._fields_}
        off_d = {f[0]: getattr(Dt, f[0]).offset for f in Dt._fields_}
        # nested: the physics options (``opt.timestep`` ...)
        O = _struct("mjOption")
        off_m.update({f"opt.{f[0]}": off_m["opt"] + getattr(O, f[0]).offset for f in O._fields_})
        _verify(off_m, off_d)
        _cache["offsets"] = (off_m, off_d)
    return _cache["offsets"]
