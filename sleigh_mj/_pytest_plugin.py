"""The package's pytest plugin (registered under ``pytest11``): the fixture
``sleigh_agrees``, :func:`sleigh_mj.testing.assert_agrees` for users' own test suites."""

import pytest


@pytest.fixture
def sleigh_agrees():
    """:func:`sleigh_mj.testing.assert_agrees`, as a fixture."""
    from sleigh_mj.testing import assert_agrees

    return assert_agrees
