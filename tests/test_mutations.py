"""The mutation harness (``tests/mutations.py``) still fits the source.

Each mutation edits one exact line of the package: when that line moves or changes, the
harness stops with a LookupError at CI's last step.  This checks every edit and every named
first test from the source, in the default tier, so that a move shows up with the change
that made it.
"""

import importlib.util
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _harness():
    spec = importlib.util.spec_from_file_location(
        "mutations", os.path.join(ROOT, "tests", "mutations.py")
    )
    mod = importlib.util.module_from_spec(spec)
    sys.modules["mutations"] = mod  # dataclasses look their module up there
    spec.loader.exec_module(mod)
    return mod


def test_every_mutation_edits_one_line_of_the_source_and_names_existing_tests():
    m = _harness()
    assert len({x.name for x in m.MUTATIONS}) == len(m.MUTATIONS)  # names are unique
    for mut in m.MUTATIONS:
        for path, old, new in mut.edits:
            with open(os.path.join(ROOT, path)) as fh:
                n = fh.read().count(old)
            assert n == 1, f"mutation {mut.name}: {path} holds {n} copies of {old!r}"
            assert new != old, mut.name
        for test in mut.first:
            path, _, name = test.partition("::")
            name = name.split("[", 1)[0]
            with open(os.path.join(ROOT, path)) as fh:  # a whole file, or one test of it
                src = fh.read()
            assert not name or re.search(rf"^def {re.escape(name)}\(", src, re.M), (mut.name, test)
