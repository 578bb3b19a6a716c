"""Write the API reference pages ``docs/api/*.rst`` from the public modules' ``__all__``.

Run ``python docs/_ext/apigen.py`` after a module's ``__all__`` changes, and commit the
pages: ``tests/test_docs.py`` checks that every page lists exactly its module's ``__all__``.
Each name is described once, in the module that defines it; a module that re-exports a
name lists it with a link to that home.  The pages are plain reStructuredText (autodoc
directives), so they can also be edited by hand (an added sentence stays until the next run).
"""

from __future__ import annotations

import ast
import importlib
import inspect
import pkgutil
import sys
import types
from pathlib import Path

DOCS = Path(__file__).resolve().parents[1]
ROOT = DOCS.parent


def public_modules() -> list[str]:
    """``sleigh_mj`` and every module and subpackage below it whose own name and whose
    packages' names do not start with ``_`` (the command line's ``cli`` included), in
    alphabetical order of their dotted names."""
    import sleigh_mj

    names = ["sleigh_mj"]
    for m in pkgutil.walk_packages(sleigh_mj.__path__, "sleigh_mj."):
        if not any(part.startswith("_") for part in m.name.split(".")[1:]):
            names.append(m.name)
    return sorted(names)


def _defined_here(module: types.ModuleType) -> set[str]:
    """Names bound at the top level of a module's source by assignment, def or class."""
    tree = ast.parse(Path(inspect.getfile(module)).read_text())
    out: set[str] = set()
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef, ast.AsyncFunctionDef)):
            out.add(node.name)
        elif isinstance(node, ast.Assign):
            for t in node.targets:
                for n in ast.walk(t):
                    if isinstance(n, ast.Name):
                        out.add(n.id)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            out.add(node.target.id)
    return out


def home(modname: str, name: str, mods: list[str]) -> str:
    """The public module that describes ``modname.name``: where it is defined, or, for a
    name defined in a private module, the first public module that exports it."""
    mod = importlib.import_module(modname)
    obj = getattr(mod, name)
    if isinstance(obj, types.ModuleType):
        return obj.__name__
    if name in _defined_here(mod):
        return modname
    for other in mods:
        m = importlib.import_module(other)
        if other != modname and name in getattr(m, "__all__", ()) and name in _defined_here(m):
            if getattr(m, name) is obj:
                return other
    return modname  # defined in a private module: described where it is exported


def kind(obj) -> str:
    if isinstance(obj, types.ModuleType):
        return "module"
    if isinstance(obj, types.GenericAlias):  # a type alias such as claims.Outcome
        return "data"
    if inspect.isclass(obj):
        return "class"
    if callable(obj):
        return "function"
    return "data"


def page(modname: str, mods: list[str]) -> str:
    mod = importlib.import_module(modname)
    title = f"``{modname}``"
    lines = [title, "=" * len(title), "", f".. automodule:: {modname}", "   :no-members:", ""]
    lines += [f".. currentmodule:: {modname}", ""]
    children = [m for m in mods if m.rsplit(".", 1)[0] == modname and m != modname]
    if children:  # a package: its modules first
        lines += [".. rubric:: Modules", ""]
        lines += [f"- :mod:`{m}`" for m in children] + [""]
    own, elsewhere = [], []
    for name in getattr(mod, "__all__", ()):
        where = home(modname, name, mods)
        (own if where == modname else elsewhere).append((name, where))
    if own:
        lines += [".. autosummary::", "   :nosignatures:", ""]
        # a type alias (a GenericAlias) has no signature for autosummary's table
        lines += [f"   {n}" for n, _ in own if not isinstance(getattr(mod, n), types.GenericAlias)]
        lines.append("")
    if elsewhere:
        lines += [".. rubric:: Exported here, described in their own module", ""]
        for n, where in elsewhere:
            obj = getattr(mod, n)
            target = where if kind(obj) == "module" else f"{where}.{n}"
            role = "mod" if kind(obj) == "module" else "obj"
            lines.append(f"- :{role}:`{n} <{target}>`")
        lines.append("")
    for n, _ in own:
        obj = getattr(mod, n)
        k = kind(obj)
        if k == "class":
            lines += [f".. autoclass:: {n}", "   :members:", ""]
        elif k == "function":
            lines += [f".. autofunction:: {n}", ""]
        elif isinstance(obj, types.GenericAlias):  # autodoc cannot sign an alias: by hand
            from sphinx.pycode import ModuleAnalyzer

            doc = ModuleAnalyzer.for_module(modname).find_attr_docs().get(("", n), [])
            lines += [f".. py:data:: {n}", f"   :value: {obj!r}", ""]
            lines += [f"   {t}".rstrip() for t in doc] + [""]
        else:
            lines += [f".. autodata:: {n}", "   :no-value:", ""]
    return "\n".join(lines).rstrip() + "\n"


def index(mods: list[str]) -> str:
    lines = [
        "Python API",
        "==========",
        "",
        "Every public module and every name in its ``__all__``, from the numpydoc docstrings.",
        "A name is described in the module that defines it; a module that re-exports it links",
        "there.  ``import sleigh_mj`` is light: the modules that need MuJoCo are imported on",
        "first use.",
        "",
        ".. toctree::",
        "   :maxdepth: 1",
        "",
    ]
    lines += [f"   {m}" for m in mods]
    return "\n".join(lines) + "\n"


def main() -> None:
    sys.path.insert(0, str(ROOT))
    mods = public_modules()
    out = DOCS / "api"
    out.mkdir(exist_ok=True)
    for old in out.glob("sleigh_mj*.rst"):  # (a moved or removed module's page goes)
        old.unlink()
    for m in mods:
        (out / f"{m}.rst").write_text(page(m, mods))
    (out / "index.rst").write_text(index(mods))


if __name__ == "__main__":
    main()
