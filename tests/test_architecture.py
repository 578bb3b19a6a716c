"""The house rules of the package, checked from the source (ARCHITECTURE.md).

No import cycles; no module reaches into another module's underscore names; the
figure scripts import the helpers, never the runner that loads them; every module
opens with a docstring that names what it implements.
"""

import ast
import os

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
                cycles.append(stack[stack.index(v):] + [v])
            elif not state.get(v):
                visit(v, stack + [v])
        state[u] = 2

    for u in sorted(edges):
        if not state.get(u):
            visit(u, [u])
    assert not cycles, "import cycles: " + "; ".join(" -> ".join(c) for c in cycles)


def _sources():
    for path in MODS.values():
        yield path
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
        if isinstance(node, ast.ImportFrom) and (node.level or (node.module or "").startswith(
                "sleigh_mj")):
            for a in node.names:
                if a.name.startswith("_") and not _is_module(node, a.name, path):
                    bad.append(f"from {node.module} import {a.name}")
                modnames.add(a.asname or a.name)
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name.startswith("sleigh_mj"):
                    modnames.add(a.asname or a.name.split(".")[0])
    for node in ast.walk(tree):
        if (isinstance(node, ast.Attribute) and node.attr.startswith("_")
                and not node.attr.startswith("__") and isinstance(node.value, ast.Name)
                and node.value.id in modnames):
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
                assert target != "sleigh_mj.figures" and "figures" not in names, f


@pytest.mark.parametrize("name", sorted(MODS))
def test_every_module_says_what_it_does(name):
    doc = ast.get_docstring(ast.parse(open(MODS[name]).read()))
    assert doc and len(doc) > 40, f"{name} has no opening docstring"
