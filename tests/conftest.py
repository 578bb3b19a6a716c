"""Test set-up: headless rendering (must be set before MuJoCo is first imported)."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")
