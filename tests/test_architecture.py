"""The house rules of the package, checked from the source (ARCHITECTURE.md).

No import cycles; no module reaches into another module's underscore names; the
figure scripts import the helpers, never the runner that loads them; every module
opens with a docstring that names what it implements.
"""

import ast
import io
import json
import os
import re
import shutil
import subprocess
import sys
import tokenize

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PKG = os.path.join(ROOT, "sleigh_mj")


def _modules():
    mods = {}
    for dp, _, files in os.walk(PKG):
        for f in files:
            if f.endswith(".py"):
                path = os.path.join(dp, f)
                name = os.path.relpath(path[:-3], ROOT).replace(os.sep, ".")
                mods[name.removesuffix(".__init__")] = path
    return mods


MODS = _modules()


def _imports(name, path):
    """``(target module, imported names)`` of every import in the file, lazy ones too."""
    pkg = name if path.endswith("__init__.py") else name.rsplit(".", 1)[0]
    for node in ast.walk(ast.parse(open(path).read())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg.split(".")[: len(pkg.split(".")) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            yield target, [a.name for a in node.names]
        elif isinstance(node, ast.Import):
            for a in node.names:
                yield a.name, []


def _graph():
    edges = {}
    for name, path in MODS.items():
        out = set()
        for target, names in _imports(name, path):
            for n in names or [None]:
                cand = f"{target}.{n}" if n else target
                out.add(cand if cand in MODS else target)
        edges[name] = {m for m in out if m in MODS and m not in (name, "sleigh_mj")}
    return edges


def test_no_import_cycles():
    edges, state, cycles = _graph(), {}, []

    def visit(u, stack):
        state[u] = 1
        for v in sorted(edges[u]):
            if state.get(v) == 1:
                cycles.append(stack[stack.index(v) :] + [v])
            elif not state.get(v):
                visit(v, stack + [v])
        state[u] = 2

    for u in sorted(edges):
        if not state.get(u):
            visit(u, [u])
    assert not cycles, "import cycles: " + "; ".join(" -> ".join(c) for c in cycles)


#: The layers, bottom up, and what each may import (its own modules too): a layer
#: imports only layers before it.  ``sleigh_mj`` itself (its ``__init__``) reaches the
#: public modules by their short names on first use and is not a layer.
LAYERS = {
    "errors": set(),
    "params": {"errors"},
    "runtime": {"errors"},
    "reduced": {"errors", "params", "runtime"},
    "chaos": {"errors", "params", "runtime", "reduced"},
    "fullbody": {"errors", "params", "runtime", "reduced", "chaos"},
    "claims": {"errors", "params", "runtime", "reduced", "chaos", "fullbody"},
    "report": {"errors", "params", "runtime", "reduced", "chaos", "fullbody", "claims"},
    "bench": {"errors", "params", "runtime", "reduced", "chaos", "fullbody", "claims"},
    "testing": {"errors", "params", "runtime", "reduced", "chaos", "fullbody"},
    "_pytest_plugin": {"testing"},
    "cli": {
        "errors",
        "params",
        "runtime",
        "reduced",
        "chaos",
        "fullbody",
        "claims",
        "report",
        "bench",
    },
}
#: The imports by name (``importlib.import_module``) a module may make, and of what: the
#: package's short names, and the one chart engine that chaos reads without importing.
PLUGINS = {
    "sleigh_mj": "every public module (ALIASES)",
    "sleigh_mj.chaos.charts": {"sleigh_mj.fullbody.charts"},
}
#: Layers that never import MuJoCo, not even lazily.
NO_MUJOCO = ("errors", "params", "runtime", "reduced", "chaos")


def _layer(mod):
    return mod.split(".")[1] if mod != "sleigh_mj" else None


def test_every_module_belongs_to_a_declared_layer():
    assert {_layer(m) for m in MODS if m != "sleigh_mj"} == set(LAYERS)
    for i, (layer, allowed) in enumerate(LAYERS.items()):  # the table is an order
        assert allowed <= set(list(LAYERS)[:i]), layer


def test_layers_import_only_the_layers_below_them():
    bad = []
    for u, targets in _graph().items():
        if u == "sleigh_mj":
            continue
        for v in targets:
            if _layer(v) != _layer(u) and _layer(v) not in LAYERS[_layer(u)]:
                bad.append(f"{u} -> {v}")
    assert not bad, "imports against the layer table: " + "; ".join(sorted(bad))


def _calls(path, name):
    for node in ast.walk(ast.parse(open(path).read())):
        if isinstance(node, ast.Call):
            f = node.func
            if (isinstance(f, ast.Attribute) and f.attr == name) or (
                isinstance(f, ast.Name) and f.id == name
            ):
                yield node


def test_imports_by_name_are_the_declared_plugins_only():
    from sleigh_mj.chaos import charts

    users = {m for m, path in MODS.items() if list(_calls(path, "import_module"))}
    assert users == set(PLUGINS)
    assert set(charts.ENGINE_MODULES.values()) == PLUGINS["sleigh_mj.chaos.charts"]
    for target in charts.ENGINE_MODULES.values():  # the plugin really is a higher layer
        assert _layer(target) not in LAYERS["chaos"] and target in MODS


def test_the_lower_layers_never_import_mujoco():
    bad = [
        f"{m}: {t}"
        for m, path in MODS.items()
        if m != "sleigh_mj" and _layer(m) in NO_MUJOCO
        for t, _ in _imports(m, path)
        if t.split(".")[0] == "mujoco"
    ]
    assert not bad
    # (at run time: test_only_render_touches_gl)


_GL = ("OpenGL", "glfw", "mujoco.egl", "mujoco.osmesa", "mujoco.glfw", "mujoco.gl_context")


def _sets_gl(path):
    """Lines that write ``MUJOCO_GL`` or ``PYOPENGL_PLATFORM`` into the environment."""
    for node in ast.walk(ast.parse(open(path).read())):
        keys = []
        if isinstance(node, ast.Assign):
            keys = [t.slice for t in node.targets if isinstance(t, ast.Subscript)]
        elif isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute):
            if node.func.attr in ("setdefault", "putenv", "update") and node.args:
                keys = [node.args[0]]
        for k in keys:
            if isinstance(k, ast.Constant) and k.value in ("MUJOCO_GL", "PYOPENGL_PLATFORM"):
                yield node.lineno


def test_only_render_touches_gl():
    gl = {
        m
        for m, path in MODS.items()
        if list(_sets_gl(path))
        or any(t == g or t.startswith(g + ".") for t, _ in _imports(m, path) for g in _GL)
    }
    assert gl == {"sleigh_mj.fullbody.render"}
    # and at run time, in one interpreter: the reduced model and the chaos tools load
    # without MuJoCo; then everything else but render (and bench, which imports it), the
    # command line included, leaves MUJOCO_GL as it was
    low = sorted(m for m in MODS if _layer(m) in NO_MUJOCO and not m.endswith("codegen"))
    others = sorted(
        m
        for m in MODS
        if m not in ("sleigh_mj.fullbody.render", "sleigh_mj.bench")
        and not m.endswith(("__main__", "codegen"))
    )
    code = (
        "import importlib, os, sys\n"
        f"for m in {low!r}: importlib.import_module(m)\n"
        "print(sorted(m for m in sys.modules if m.split('.')[0] == 'mujoco'))\n"
        f"for m in {others!r}: importlib.import_module(m)\n"
        "print(os.environ.get('MUJOCO_GL'), 'sleigh_mj.fullbody.render' in sys.modules)"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM")}
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, env=env
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.splitlines() == ["[]", "None False"]


def _sources():
    yield from MODS.values()
    for f in sorted(os.listdir(os.path.join(ROOT, "analysis"))):
        if f.endswith(".py"):
            yield os.path.join(ROOT, "analysis", f)


@pytest.mark.parametrize("path", list(_sources()), ids=lambda p: os.path.relpath(p, ROOT))
def test_no_module_uses_another_modules_private_names(path):
    # `from .x import _y` and `x._y` where x is a module of the package; private *modules*
    # (_io, _layout, kernels._generated) may be imported, their own names are public
    tree = ast.parse(open(path).read())
    modnames = set()
    bad = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and (
            node.level or (node.module or "").startswith("sleigh_mj")
        ):
            for a in node.names:
                if (
                    a.name.startswith("_")
                    and not a.name.startswith("__")
                    and not _is_module(node, a.name, path)
                ):
                    bad.append(f"from {node.module} import {a.name}")
                modnames.add(a.asname or a.name)
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name.startswith("sleigh_mj"):
                    modnames.add(a.asname or a.name.split(".")[0])
    for node in ast.walk(tree):
        if (
            isinstance(node, ast.Attribute)
            and node.attr.startswith("_")
            and not node.attr.startswith("__")
            and isinstance(node.value, ast.Name)
            and node.value.id in modnames
        ):
            bad.append(f"{node.value.id}.{node.attr} (line {node.lineno})")
    assert not bad, f"{os.path.relpath(path, ROOT)} uses private names: {bad}"


def _is_module(node, name, path):
    if node.level:
        here = os.path.dirname(path)
        for _ in range(node.level - 1):
            here = os.path.dirname(here)
        base = os.path.join(here, *(node.module or "").split(".")) if node.module else here
    else:
        base = os.path.join(ROOT, *node.module.split("."))
    return os.path.exists(os.path.join(base, name + ".py"))


def test_figure_scripts_do_not_import_the_runner():
    for f in os.listdir(os.path.join(ROOT, "analysis")):
        if f.endswith(".py"):
            for target, names in _imports("analysis." + f[:-3], os.path.join(ROOT, "analysis", f)):
                assert target != "sleigh_mj.report.figures" and "figures" not in names, f


@pytest.mark.parametrize("name", sorted(MODS))
def test_every_module_says_what_it_does(name):
    doc = ast.get_docstring(ast.parse(open(MODS[name]).read()))
    assert doc and len(doc) > 40, f"{name} has no opening docstring"


# --- the complexity exceptions (pyproject.toml's [tool.sleigh-mj.complexity-exceptions]) ---

#: The number of exceptions when the table was written; the list may only shrink.
MAX_COMPLEXITY_EXCEPTIONS = 13
# what `ruff check` lints (.ci/run)
_LINT_DIRS = ("sleigh_mj", "tests", "analysis", "examples", "docs")
_GENERATED = os.path.join("sleigh_mj", "kernels", "_generated.py")
_NOQA_C901 = re.compile(r"#\s*noqa:[^#]*\bC901\b")


def _complexity_table():
    """``{"path::qualname": complexity}`` from pyproject.toml (tomllib, or a plain parse)."""
    path = os.path.join(ROOT, "pyproject.toml")
    try:
        import tomllib
    except ImportError:  # Python 3.10: the table is flat `"key" = int` lines
        text = open(path).read()
        body = text.split("[tool.sleigh-mj.complexity-exceptions]", 1)[1].split("\n[", 1)[0]
        return {k: int(v) for k, v in re.findall(r'^"([^"]+)"\s*=\s*(\d+)', body, re.M)}
    with open(path, "rb") as f:
        return tomllib.load(f)["tool"]["sleigh-mj"]["complexity-exceptions"]


def _functions(tree):
    """``(qualname, def node)`` of every function, methods and nested ones included."""

    def walk(node, prefix):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                name = prefix + child.name
                if not isinstance(child, ast.ClassDef):
                    yield name, child
                yield from walk(child, name + ".")
            else:
                yield from walk(child, prefix)

    yield from walk(tree, "")


def _noqa_c901():
    """``{"path::qualname"}`` of the functions whose ``def`` line says ``# noqa: C901``."""
    marked, stray = set(), []
    for top in _LINT_DIRS:
        for dp, dirs, files in os.walk(os.path.join(ROOT, top)):
            dirs[:] = [d for d in dirs if d not in ("_build", "auto_examples")]  # the docs' build
            for f in sorted(files):
                rel = os.path.relpath(os.path.join(dp, f), ROOT)
                if not f.endswith(".py") or rel == _GENERATED:
                    continue
                src = open(os.path.join(ROOT, rel)).read()
                defs = {}
                for qual, node in _functions(ast.parse(src)):
                    defs[node.lineno] = f"{rel.replace(os.sep, '/')}::{qual}"
                for tok in tokenize.generate_tokens(io.StringIO(src).readline):
                    if tok.type == tokenize.COMMENT and _NOQA_C901.search(tok.string):
                        i = tok.start[0]
                        (marked.add(defs[i]) if i in defs else stray.append(f"{rel}:{i}"))
    return marked, stray


def test_complexity_exceptions_only_shrink():
    table = _complexity_table()
    marked, stray = _noqa_c901()
    assert not stray, f"`# noqa: C901` off a def line (ruff reports C901 there): {stray}"
    new = sorted(marked - set(table))
    assert not new, (
        f"{new} exceed the complexity limit (C901): split them; the exceptions "
        "in pyproject.toml may only shrink"
    )
    gone = sorted(set(table) - marked)
    assert not gone, (
        f"{gone} no longer carry `# noqa: C901`: delete their lines from "
        "[tool.sleigh-mj.complexity-exceptions] in pyproject.toml"
    )
    assert len(table) <= MAX_COMPLEXITY_EXCEPTIONS, "the complexity exceptions grew"
    assert all(isinstance(v, int) and v > 10 for v in table.values()), table


def test_complexity_table_matches_ruff():
    # with ruff at hand: no listed function got more complex than the table says, and
    # ruff's own offenders (noqa ignored) are exactly the table's functions
    ruff = shutil.which("ruff") or shutil.which("ruff", path=os.path.dirname(sys.executable))
    if ruff is None:
        pytest.skip("ruff is not installed (the dev extra)")
    out = subprocess.run(
        [
            ruff,
            "check",
            "--select",
            "C901",
            "--ignore-noqa",
            "--exit-zero",
            "--output-format",
            "json",
            *_LINT_DIRS,
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    found = {}
    for d in json.loads(out):
        rel = os.path.relpath(d["filename"], ROOT).replace(os.sep, "/")
        name, value = re.match(r"`(.+)` is too complex \((\d+) > \d+\)", d["message"]).groups()
        found[(rel, name)] = int(value)
    table = _complexity_table()
    listed = {(k.split("::")[0], k.split("::")[1].rsplit(".", 1)[-1]): v for k, v in table.items()}
    assert set(found) == set(listed), sorted(set(found) ^ set(listed))
    grew = {k: (listed[k], v) for k, v in found.items() if v > listed[k]}
    assert not grew, f"more complex than the table says (table, now): {grew}"


def test_the_full_bodys_lazy_api_is_the_reference_models():
    import sleigh_mj.fullbody as fb
    from sleigh_mj.fullbody import ideal

    assert fb.__all__ == ideal.__all__
    assert all(getattr(fb, n) is getattr(ideal, n) for n in fb.__all__)


def test_every_public_submodule_is_reachable_from_the_package():
    # ``import sleigh_mj`` stays light (its submodules load on first use); every public
    # subpackage and module of the top is an attribute of it, and so is every short name
    # of ALIASES (``sleigh_mj.knives`` is ``sleigh_mj.fullbody.knives``), not an
    # AttributeError
    code = (
        "import sys, sleigh_mj\n"
        "assert 'mujoco' not in sys.modules, 'import sleigh_mj imported mujoco'\n"
        "names = [n for n in dir(sleigh_mj) if n in sleigh_mj._submodules()]\n"
        "for n in names:\n"
        "    assert getattr(sleigh_mj, n).__name__ == 'sleigh_mj.' + n, n\n"
        "for n, m in sleigh_mj.ALIASES.items():\n"
        "    assert n in dir(sleigh_mj) and getattr(sleigh_mj, n).__name__ == 'sleigh_mj.' + m, n\n"
        "print(len(names))\n"
        "try:\n"
        "    sleigh_mj.no_such_module\n"
        "except AttributeError as e:\n"
        "    print(e)\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    n, msg = r.stdout.strip().splitlines()
    public = {
        f[:-3] if f.endswith(".py") else f
        for f in os.listdir(PKG)
        if not f.startswith("_")
        and (f.endswith(".py") or os.path.isfile(os.path.join(PKG, f, "__init__.py")))
    }
    assert int(n) == len(public) and {"fullbody", "runtime", "cli"} <= public
    assert msg == "module 'sleigh_mj' has no attribute 'no_such_module'"


_KNIFE_NAMES = {"ideal", "damper", "skate", "wheel"}


def _knife_branches(path):
    """Comparisons with a knife's name, lookups by it and loops over knives named in the
    source, outside a class body: what the registry's classes answer instead."""
    tree = ast.parse(open(path).read())
    classes = [(n.lineno, n.end_lineno) for n in ast.walk(tree) if isinstance(n, ast.ClassDef)]

    def names(nodes):
        for c in nodes:
            for e in c.elts if isinstance(c, (ast.Tuple, ast.List, ast.Set)) else [c]:
                if isinstance(e, ast.Constant) and e.value in _KNIFE_NAMES:
                    yield e.value

    for n in ast.walk(tree):
        found = []
        if isinstance(n, ast.Compare):
            found = list(names([n.left, *n.comparators]))
        elif isinstance(n, ast.Subscript):
            found = list(names([n.slice]))
        elif isinstance(n, (ast.For, ast.comprehension)):
            found = list(names([n.iter]))
        if found and not any(a <= n.lineno <= b for a, b in classes):
            yield f"{os.path.relpath(path, ROOT)}:{n.lineno}: {ast.unparse(n).splitlines()[0]}"


def test_no_knife_name_branch_outside_the_realizations():
    # the registry (fullbody.knives.REALIZATIONS) holds each knife's facts on its class;
    # nothing branches on a knife's name (the reduced engine's one knife is a named
    # constant, chaos.charts.REDUCED_KNIFE)
    found = [b for m, path in MODS.items() for b in _knife_branches(path)]
    assert found == [], found
    # the scan sees what it looks for
    probe = os.path.join(ROOT, "tests", "test_architecture.py")
    assert len(list(_knife_branches(probe))) == 0
    code = 'if knife == "skate":\n    x = DEFAULTS["damper"]\nfor k in ("wheel",):\n    pass\n'
    tmp = os.path.join(ROOT, "tests", ".knife_probe.py")
    try:
        with open(tmp, "w") as f:
            f.write(code)
        assert len(list(_knife_branches(tmp))) == 3
    finally:
        os.remove(tmp)
