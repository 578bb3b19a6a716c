"""The documentation's sources against the code, without building it (no Sphinx needed).

- The API pages (``docs/api/*.rst``) describe exactly each public module's ``__all__``:
  every name once, either with an autodoc directive or as a link to the module that
  describes it, and every link's target is described there.
- The command-line pages, generated at build time from the parser
  (``docs/_ext/sleigh_docs.py``), have one page per sub-command naming every flag with its
  default, and the command index includes them.
- The gallery (``examples/plot_*.py``) has 6 to 10 examples that use the public API only,
  read the size variable, and end in a figure with labelled axes and a legend.
- The docs extra, CI's docs step, and the documentation's words (no session's history).
"""

import ast
import importlib
import re
import sys
from pathlib import Path

import pytest
from conftest import doc_pages, docs_text

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
sys.path.insert(0, str(DOCS / "_ext"))

import apigen  # noqa: E402
import sleigh_docs  # noqa: E402

# a name the page describes (autodoc, or by hand), or one it links to its home
DESCRIBED = re.compile(r"^\.\. (?:auto(?:function|class|data|module)|py:data)::\s+(\S+)", re.M)
LINKED = re.compile(r"^- :(?:obj|mod):`(\w+) <([\w.]+)>`", re.M)


def _page(mod: str) -> str:
    return (DOCS / "api" / f"{mod}.rst").read_text()


def test_the_public_modules_are_the_package_modules_without_an_underscore():
    # from the files, not from pkgutil: every .py file or package whose path has no part
    # starting with "_" below sleigh_mj (a package by its __init__)
    pkg = ROOT / "sleigh_mj"
    want = set()
    for f in pkg.rglob("*.py"):
        parts = f.relative_to(ROOT).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        if "__pycache__" in parts or any(x.startswith("_") for x in parts[1:]):
            continue
        want.add(".".join(parts))
    mods = apigen.public_modules()
    assert mods[0] == "sleigh_mj" and set(mods) == want
    assert {"sleigh_mj.reduced.kernels", "sleigh_mj.cli", "sleigh_mj.runtime.executor"} <= want


@pytest.mark.parametrize("mod", apigen.public_modules())
def test_api_page_lists_exactly_the_modules_all(mod):
    text = _page(mod)
    assert f".. automodule:: {mod}" in text
    described = DESCRIBED.findall(text.split(".. currentmodule::", 1)[1])
    linked = [n for n, _ in LINKED.findall(text)]
    names = described + linked
    assert len(names) == len(set(names)), [n for n in names if names.count(n) > 1]
    exported = importlib.import_module(mod).__all__
    assert sorted(names) == sorted(exported), (
        sorted(set(exported) - set(names)),
        sorted(set(names) - set(exported)),
    )


def test_every_linked_name_is_described_in_its_home():
    for mod in apigen.public_modules():
        for name, target in LINKED.findall(_page(mod)):
            if target in apigen.public_modules():  # a module: its own page
                assert getattr(importlib.import_module(mod), name).__name__ == target
                continue
            home, short = target.rsplit(".", 1)
            assert short == name, (mod, name, target)
            assert name in DESCRIBED.findall(_page(home)), (mod, name, home)
            assert getattr(importlib.import_module(home), name) is getattr(
                importlib.import_module(mod), name
            )


def test_api_index_includes_every_module_page():
    index = (DOCS / "api" / "index.rst").read_text()
    listed = re.findall(r"^   (sleigh_mj\S*)$", index, re.M)
    assert listed == apigen.public_modules()
    pages = sorted(p.stem for p in (DOCS / "api").glob("*.rst") if p.stem != "index")
    assert pages == sorted(listed)


def test_every_sub_command_has_a_page_naming_every_flag_and_its_default():
    pages = sleigh_docs.cli_pages()
    commands = sleigh_docs.subcommands()
    assert list(pages) == list(commands) and len(pages) >= 14
    for name, parser in commands.items():
        page = pages[name]
        assert page.startswith(f"# `sleigh-mj {name}`"), name
        for action in sleigh_docs.flags(parser):
            row = next(
                (r for r in page.splitlines() if r.startswith(f"| `{action.option_strings[0]}`")),
                None,
            )
            assert row is not None, (name, action.option_strings)
            for flag in action.option_strings:
                assert f"`{flag}`" in row, (name, flag)
            default = action.default
            if default not in (None, False) and not action.required and action.nargs != 0:
                assert f"`{default}`" in row, (name, action.option_strings, row)
    # the command index picks every generated page up
    index = (DOCS / "cli" / "index.md").read_text()
    assert ":glob:" in index and "commands/*" in index


def test_the_generated_tables_cover_the_code():
    from sleigh_mj import chaos, knives, limits, params

    text = {name: fn() for name, fn in sleigh_docs.TABLES.items()}
    for name in params.PARAM_NAMES:
        assert f"| `{name}` | `{params.range_text(name)}` |" in text["params"], name
    for name in (n for n in limits.__all__ if n.startswith("MAX_")):
        assert f"| `{name}` |" in text["limits"], name
    for name in params.PRESETS:
        assert f"| `{name}` |" in text["presets"], name
    for code in chaos.REGIME_NAMES:
        if not 2 < code <= chaos.MAX_PERIOD:
            assert f"| `{code if code != 2 else f'2..{chaos.MAX_PERIOD}'}` |" in text["regimes"]
    for knife, settings in knives.DEFAULTS.items():
        row = next(r for r in text["knives"].splitlines() if r.startswith(f"| `{knife}` |"))
        assert all(f"{k}={v:g}" in row for k, v in settings.items()), row
    # each table is included by a page
    sources = " ".join(p.read_text() for p in DOCS.rglob("*.md") if "_build" not in p.parts)
    for name in sleigh_docs.TABLES:
        assert f"_generated/{name}.md" in sources, name


EXAMPLES = sorted((ROOT / "examples").glob("plot_*.py"))


def test_the_gallery_has_six_to_ten_examples_with_a_title():
    assert 6 <= len(EXAMPLES) <= 10
    assert (ROOT / "examples" / "GALLERY_HEADER.rst").exists()
    for path in EXAMPLES:
        doc = ast.get_docstring(ast.parse(path.read_text()))
        lines = (doc or "").strip().splitlines()
        assert len(lines) >= 3 and set(lines[1]) == {"="} and len(lines[1]) >= len(lines[0]), path


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_an_example_uses_the_public_api_and_ends_in_a_labelled_figure(path):
    text = path.read_text()
    tree = ast.parse(text)
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("sleigh_mj"):
            assert not [p for p in node.module.split(".") if p.startswith("_")], node.module
            assert not [a.name for a in node.names if a.name.startswith("_")], path
        if isinstance(node, ast.Import):
            assert not [a.name for a in node.names if "._" in a.name], path
        if isinstance(node, ast.Attribute) and node.attr.startswith("_"):
            raise AssertionError(f"{path.name}: private name {node.attr}")
    assert 'os.environ.get("SLEIGH_MJ_EXAMPLES")' in text, path  # the documented size switch
    for call in ("set_xlabel(", "set_ylabel(", "legend("):
        assert call in text, (path.name, call)
    assert text.rstrip().endswith("plt.show()"), path
    assert "seed" not in text or "default_rng(" in text  # a random example fixes its seed


def test_the_docs_extra_and_ci_build_the_docs_with_warnings_as_errors():
    pyproject = (ROOT / "pyproject.toml").read_text()
    extra = re.search(r"^docs = \[(.*)\]$", pyproject, re.M).group(1)  # no tomllib in 3.10
    for pkg in ("sphinx>=9", "pydata-sphinx-theme", "numpydoc", "myst-parser", "sphinx-gallery"):
        assert f'"{pkg}"' in extra, pkg
    ci = (ROOT / ".ci" / "run").read_text()
    assert "pip install -q -e '.[docs]'" in ci
    assert "SLEIGH_MJ_EXAMPLES=small python -m sphinx -W -b html docs docs/_build/html" in ci
    assert "/docs/_build/" in (ROOT / ".gitignore").read_text()


# a session's or an issue's history is not documentation
HISTORY = re.compile(
    r"\bissue \d+|\brow \d+\b|\bsince then\b|\bafter the restructure\b|\bnow (?:is|are|has)\b"
    r"|\bwe (?:found|changed|fixed)\b|\bthis session\b",
    re.I,
)


def test_the_docs_describe_the_software_not_its_history():
    for page in doc_pages():
        found = HISTORY.findall(page.read_text())
        assert not found, (page.relative_to(ROOT), found)


def test_the_readme_is_short_with_a_table_of_contents_and_its_links_exist():
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 250
    assert "## Contents" in text
    for heading in re.findall(r"^## (.+)$", text, re.M)[1:]:
        anchor = re.sub(r"[^\w\- ]", "", heading.lower()).replace(" ", "-")
        assert f"](#{anchor})" in text, heading
    for target in re.findall(r"\]\(((?!https?:|#)[^)#]+)", text):
        assert (ROOT / target).exists(), target
    assert (ROOT / "docs" / "_static" / "fig02.png").stat().st_size < 200_000
    # the two quick-start commands, unchanged
    assert "pip install -e . && sleigh-mj validate" in text
    assert "pip install -e '.[test]' && python -m pytest -q" in text


def test_the_citation_names_the_paper_and_eldering():
    cff = (ROOT / "CITATION.cff").read_text()
    for words in ("Bizyaev", "Borisov", "Kuznetsov", "Nonlinear Dynamics", "1807.06340", "699"):
        assert words in cff, words
    text = docs_text()
    for words in ("Nonlinear Dynamics 95 (2019) 699-714", "arXiv:1807.06340", "Eldering"):
        assert words in text, words
    assert "Regular and Chaotic Dynamics 21(4) (2016)" in text


def _code_imports(tree: ast.AST) -> list[tuple[str, str | None]]:
    """``(module, name)`` of every ``from sleigh_mj... import name`` and ``(module, None)``
    of every ``import sleigh_mj...`` in a parsed source."""
    out: list[tuple[str, str | None]] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("sleigh_mj"):
            out += [(node.module, a.name) for a in node.names]
        elif isinstance(node, ast.Import):
            out += [(a.name, None) for a in node.names if a.name.startswith("sleigh_mj")]
    return out


def _resolves(dotted: str) -> bool:
    """``sleigh_mj.a.b.c`` names a module or an attribute reachable from one."""
    parts = dotted.split(".")
    for i in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:i]))
        except ImportError:
            continue
        for name in parts[i:]:
            if not hasattr(obj, name):
                return False
            obj = getattr(obj, name)
        return True
    return False


def test_every_import_path_in_the_docs_examples_and_analysis_works():
    # the statements of the examples, analysis/ and the Python blocks of the docs, and every
    # dotted sleigh_mj.* name the docs write, import or resolve where they say
    sources = {p: p.read_text() for p in [*ROOT.glob("examples/*.py"), *ROOT.glob("analysis/*.py")]}
    for page in [*doc_pages(), ROOT / "ARCHITECTURE.md"]:
        text = page.read_text()
        for i, block in enumerate(re.findall(r"```python\n(.*?)```", text, re.S)):
            sources[Path(f"{page.name}[{i}]")] = block
        for dotted in set(re.findall(r"\bsleigh_mj(?:\.[A-Za-z_]\w*)+", text)):
            assert _resolves(dotted), (page.name, dotted)
    checked = 0
    for path, src in sources.items():
        for mod, name in _code_imports(ast.parse(src)):
            m = importlib.import_module(mod)
            assert name is None or hasattr(m, name), (path.name, f"from {mod} import {name}")
            checked += 1
    assert checked > 100  # 120 in the examples and analysis/ alone (2026-12-24)
