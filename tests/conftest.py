"""Test set-up: headless rendering (must be set before MuJoCo is first imported)."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")


import contextlib  # noqa: E402

import pytest  # noqa: E402


@pytest.fixture
def interrupt_second_chunk(monkeypatch):
    """A context manager inside which a chart's second chunk raises KeyboardInterrupt (Ctrl-C
    after one finished chunk); the chunk worker is restored on leaving it."""
    from sleigh_mj import charts

    real = charts._chunk_work

    @contextlib.contextmanager
    def interrupted():
        calls = {"n": 0}

        def flaky(task):
            calls["n"] += 1
            if calls["n"] == 2:
                raise KeyboardInterrupt
            return real(task)

        monkeypatch.setattr(charts, "_chunk_work", flaky)
        try:
            yield
        finally:
            monkeypatch.setattr(charts, "_chunk_work", real)

    return interrupted
