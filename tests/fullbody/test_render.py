"""Rendering: both headless backends, decoded frames, and physics untouched by rendering."""

import json
import os
import subprocess
import sys

import av
import numpy as np
import pytest

from sleigh_mj import preset
from sleigh_mj.fullbody import SleighModel, SleighSim


def _decode(path):
    with av.open(str(path)) as c:
        return [f.to_ndarray(format="rgb24") for f in c.decode(video=0)]


def _red_centroid(img):
    m = (img[..., 0] > 150) & (img[..., 1] < 90) & (img[..., 2] < 90)
    ys, xs = np.nonzero(m)
    return np.array([xs.mean(), ys.mean()]) if len(xs) > 20 else None


@pytest.mark.validation
@pytest.mark.parametrize("backend", ["egl", "osmesa"])
def test_render_clip_with_each_backend(tmp_path, backend):
    needs_system(backend)  # Debian's libegl1 or libosmesa6
    out = tmp_path / f"clip_{backend}.mp4"
    env = {**os.environ, "MUJOCO_GL": backend, "PYOPENGL_PLATFORM": backend}
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "sleigh_mj.cli",
            "render",
            "--preset",
            "fig13b",
            "--p0",
            "0.5",
            "--periods",
            "1",
            "--frames-per-period",
            "12",
            "--fps",
            "12",
            "--width",
            "320",
            "--height",
            "240",
            "--camera",
            "track",
            "--trail",
            "--out",
            str(out),
            "--json",
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    js = json.loads(r.stdout)
    assert js["frames"] == 13 and js["fps"] == 12 and js["backend"] == backend
    frames = _decode(out)
    assert len(frames) == 13
    with av.open(str(out)) as c:  # the parameters and the command line travel in the file
        meta = json.loads(c.metadata["comment"])
    assert meta["params"]["mu"] == 0.6 and "render" in meta["command"]
    assert frames[0].shape == (240, 320, 3)
    for f in frames:
        assert f.std() > 10  # not blank
    # the internal mass (the red sphere) moves between frames: eta = sin(tau) over a period
    cents = [_red_centroid(f) for f in frames]
    cents = np.array([c for c in cents if c is not None])
    assert len(cents) >= 10
    assert np.ptp(cents, axis=0).max() > 5  # pixels
    assert np.abs(np.diff(cents, axis=0)).max() > 1


def test_rendering_does_not_change_the_physics(tmp_path):
    from sleigh_mj.fullbody.render import render_video

    prm = preset("fig5c")
    res = render_video(
        prm,
        out=str(tmp_path / "x.mp4"),
        p0=0.1,
        q0=0.1,
        periods=0.5,
        frames_per_period=8,
        width=160,
        height=120,
        steps_per_period=640,
        camera="top",
        return_states=True,
    )
    sim = SleighSim(SleighModel(prm, steps_per_period=640), p0=0.1, q0=0.1)
    per = 640 // 8
    chunks = [per // 8] * 8
    for k, (qpos, qvel) in enumerate(res["states"]):
        if k:
            for c in chunks:
                sim.step(c)
        assert np.array_equal(qpos, sim.data.qpos) and np.array_equal(qvel, sim.data.qvel)


def test_trail_is_bounded():
    from sleigh_mj.fullbody.render import Trail

    t = Trail(max_points=64)
    for i in range(100000):
        t.add(float(i), 0.0)
    assert len(t.points) < 64 and t.points[0] == (0.0, 0.0)
    assert t.points[-1][0] > 90000  # the whole path is kept, coarsely


def test_render_bad_input(tmp_path, capsys):
    from sleigh_mj.cli import main

    out = tmp_path / "x.mp4"
    assert main(["render", "--periods", "1", "--width", "15", "--out", str(out)]) == 2
    assert "--width" in capsys.readouterr().err
    assert main(["render", "--periods", "1", "--out", str(tmp_path / "x.avi")]) == 2
    assert "--out" in capsys.readouterr().err
    assert not list(tmp_path.iterdir())


@pytest.mark.validation
def test_missing_backend_is_one_clear_line(tmp_path):
    env = {**os.environ, "MUJOCO_GL": "osmesa", "PYOPENGL_PLATFORM": "osmesa"}
    r = subprocess.run(
        [
            sys.executable,
            "-c",
            "import sys\n"
            "sys.modules['OpenGL'] = None  # as if PyOpenGL's GL libraries were absent\n"
            "from sleigh_mj.cli import main\n"
            f"sys.exit(main(['render', '--periods', '0.1', '--out', r'{tmp_path}/y.mp4']))",
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    assert r.returncode == 1
    assert r.stderr.count("\n") == 1 and "libosmesa6" in r.stderr
    assert not (tmp_path / "y.mp4").exists()


@pytest.mark.parametrize("cmd", [["render", "--periods", "0.1"], ["simulate", "--periods", "1"]])
def test_bad_mujoco_gl_is_one_line_naming_it(tmp_path, cmd):
    env = {**os.environ, "MUJOCO_GL": "bogus"}
    out = tmp_path / ("v.mp4" if cmd[0] == "render" else "s.npz")
    r = subprocess.run(
        [sys.executable, "-m", "sleigh_mj.cli", *cmd, "--out", str(out)],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    assert r.returncode == 2, r.stderr
    assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr, r.stderr
    assert "MUJOCO_GL must be one of egl, osmesa, glfw" in r.stderr and "'bogus'" in r.stderr
    assert not list(tmp_path.iterdir())


def test_render_periods_may_be_a_fraction_on_the_command_line_and_in_the_readme(capsys):
    from conftest import docs_text

    from sleigh_mj.cli import build_parser, main

    args = build_parser().parse_args(["render", "--periods", "0.25", "--out", "v.mp4"])
    assert args.periods == 0.25
    assert main(["render", "--periods", "-1", "--out", "v.mp4"]) == 2
    assert "--periods must be a finite number > 0" in capsys.readouterr().err
    assert "for `render` any number `> 0` (fractions of a period)" in docs_text()


def test_contact_force_arrow_fits_the_frame():
    # the wheel's contact-force arrow dominated the frame (map.force = 5/load drew the load
    # 50 long): the largest force expected over the run, the load or eq 10a's reaction force,
    # is now drawn a fifth of the model's extent long, at Fig 2 and at Fig 10g
    from sleigh_mj import knives, reduced, render

    for name, p0 in (("fig2", 0.0), ("fig10g", 0.5)):
        prm = preset(name)
        sm = knives.NativeModel(prm, "wheel", scene=True)
        scale = render.force_scale(sm.model, prm, p0, 0.0, 2, sm.settings["load"])
        F = np.abs(reduced.trajectory(prm, p0, 0.0, 2, samples=16).F).max()
        longest = max(F, sm.settings["load"]) * scale / sm.model.stat.meanmass
        assert longest == pytest.approx(render.FORCE_ARROW * sm.model.stat.extent, rel=1e-12)


def test_knife_scene_renders_with_the_shared_view_and_the_same_physics(tmp_path):
    # a physical knife renders from models/scene_native.xml (its model, the floor and
    # parts/view.xml: the scene's own `fixed` camera), and rendering leaves its physics as
    # the plain model's, to the bit
    from sleigh_mj import knives
    from sleigh_mj.fullbody.render import render_video

    prm = preset("fig2")
    res = render_video(
        prm,
        out=str(tmp_path / "k.mp4"),
        p0=0.2,
        periods=0.5,
        frames_per_period=4,
        width=160,
        height=120,
        camera="fixed",
        knife="damper",
        return_states=True,
    )
    frames = _decode(tmp_path / "k.mp4")
    assert len(frames) == res["frames"] == 3
    assert all(f.std() > 10 for f in frames)  # not blank
    spp = res["steps_per_period"]
    sim = knives.NativeSim(knives.NativeModel(prm, "damper", steps_per_period=spp), p0=0.2)
    per = spp // 4
    chunks = [per // 8 + (1 if i < per % 8 else 0) for i in range(8)]
    for k, (qpos, qvel) in enumerate(res["states"]):
        if k:
            for c in chunks:
                sim.step(c)
        assert np.array_equal(qpos, sim.data.qpos) and np.array_equal(qvel, sim.data.qvel)


# --- hostile input (moved from test_hostile_input.py) ---

from conftest import (  # noqa: E402
    NO_MOUNT,
    PY,
    REQUIRE_SYSTEM,
    cli,
    files,
    needs_system,
    refused,
    sigterm_when,
    tmpfs,
)


def _render_ok():
    """None where a short video can be rendered here, else why not."""
    import tempfile

    try:
        from sleigh_mj import SleighParams, render

        with tempfile.TemporaryDirectory() as d:
            render.render_video(
                SleighParams(),
                out=os.path.join(d, "t.mp4"),
                periods=0.1,
                frames_per_period=10,
                width=16,
                height=16,
                steps_per_period=400,
            )
        return None
    except Exception as e:  # no GL backend here
        why = f"offscreen rendering unavailable: {type(e).__name__}: {e}"
        if REQUIRE_SYSTEM:  # .ci/run installs Debian's libegl1: this may not skip there
            pytest.fail(f"{why}; SLEIGH_MJ_REQUIRE_SYSTEM is set, so this may not skip")
        return why


@pytest.mark.validation
@pytest.mark.skipif(NO_MOUNT is not None, reason=str(NO_MOUNT))
def test_render_into_a_full_disk_is_an_error(capfd, monkeypatch):
    """Row 2: ffmpeg's failure to write (a full disk past the free-space check) is exit 1,
    one line, and no file."""
    why = _render_ok()
    if why:
        pytest.skip(why)
    from sleigh_mj.runtime import io as _io

    with tmpfs("128k", leave=12 * 1024) as d:
        before = files(d)
        monkeypatch.setattr(_io, "free_bytes", lambda folder: 10**12)  # past the pre-check
        code, out, err = cli(
            [
                "render",
                "--preset",
                "fig13b",
                "--p0",
                "0.5",
                "--periods",
                "2",
                "--width",
                "320",
                "--height",
                "240",
                "--out",
                d / "v.mp4",
                "--json",
            ],
            capfd,
        )
        refused(
            (code, out, err),
            status=1,
            match=r"error: the video encoder \(ffmpeg\) could not "
            r"write .*no file was written",
        )
        assert files(d) == before


@pytest.mark.validation
def test_sigterm_during_render_removes_its_temporary_files(tmp_path):
    """Row 14: SIGTERM while a video is being written is status 143 and one line, and no
    temporary file stays."""
    why = _render_ok()
    if why:
        pytest.skip(why)
    code, out, err = sigterm_when(
        PY
        + [
            "render",
            "--preset",
            "fig13b",
            "--p0",
            "0.5",
            "--periods",
            "200",
            "--width",
            "64",
            "--height",
            "48",
            "--out",
            "v.mp4",
            "--json",
        ],
        tmp_path,
        lambda p: any(".tmp-" in f for f in os.listdir(tmp_path)),
    )
    refused((code, out, err), status=143, match=r"terminated \(SIGTERM\); temporary files removed")
    assert files(tmp_path) == []


def _render_cli(tmp_path, env):
    return subprocess.run(
        [sys.executable, "-m", "sleigh_mj.cli", "render", "--periods", "0.1"]
        + ["--width", "64", "--height", "48", "--out", str(tmp_path / "v.mp4")],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )


@pytest.mark.validation  # (EGL's start and a clip: 6-13 s)
def test_an_empty_mujoco_gl_means_the_headless_default(tmp_path):
    needs_system("egl")  # Debian's libegl1
    r = _render_cli(tmp_path, {**os.environ, "MUJOCO_GL": ""})
    assert r.returncode == 0 and r.stderr == "", r.stderr
    assert (tmp_path / "v.mp4").stat().st_size > 0


def test_glfw_without_a_display_is_one_line(tmp_path):
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    r = _render_cli(tmp_path, {**env, "MUJOCO_GL": "glfw"})
    assert r.returncode == 1 and r.stderr.count("\n") == 1, r.stderr
    assert "MUJOCO_GL=glfw needs a display" in r.stderr and "libegl1" not in r.stderr
    assert not list(tmp_path.iterdir())
