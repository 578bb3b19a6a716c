"""Offscreen videos of the full-body simulation (the only module that touches OpenGL).

Renders a :class:`~sleigh_mj.fullbody.SleighSim` of ``models/scene.xml`` (a physical
knife's :class:`~sleigh_mj.fullbody.knives.NativeSim` of ``models/scene_native.xml``, ``_skate``,
``_wheel``: the same floor, lights and cameras) with ``mujoco.Renderer`` and encodes
H.264 MP4 through ``imageio-ffmpeg``.  Frames are taken at fixed instants of simulation
time, ``frames_per_period`` per period of the drive, while the physics advances with its
own RK4 step (a whole number of steps per frame), so the video's speed is exact:
``fps/frames_per_period`` periods per second of video.  Rendering only reads ``mjData``:
a run with and without rendering gives bit-identical states.

The encoder's result is checked: a video that ffmpeg could not finish (disk
full, folder removed) is an error (:class:`RenderError`), and neither it nor
its temporary file is left behind.

Headless by default: ``MUJOCO_GL`` is set to ``egl`` unless the caller set it to
something (empty counts as unset; ``osmesa`` works too, ``glfw`` with a display) -- it
must be set before MuJoCo is first imported.
"""

from __future__ import annotations

import functools
import json
import math
import os
import platform
import warnings

if not os.environ.get("MUJOCO_GL", "").strip():  # unset or empty: the headless default
    os.environ["MUJOCO_GL"] = "egl"
if os.environ["MUJOCO_GL"] in ("egl", "osmesa"):  # PyOpenGL must agree with MuJoCo
    os.environ["PYOPENGL_PLATFORM"] = os.environ["MUJOCO_GL"]

import numpy as np

from ..errors import ArgumentError, RenderError
from ..params import SleighParams
from ..runtime import io as _io
from ..runtime import limits

__all__ = [
    "render_video",
    "Trail",
    "RenderError",
    "CAMERAS",
    "BACKENDS",
    "check_backend",
    "force_scale",
    "FORCE_ARROW",
]

CAMERAS = ("track", "top", "fixed")

#: The ``MUJOCO_GL`` values that render on this system (egl and osmesa headless, glfw
#: with a display; cgl, wgl on macOS, Windows).
BACKENDS = {
    "Linux": ("egl", "osmesa", "glfw"),
    "Darwin": ("cgl", "glfw"),
    "Windows": ("wgl", "glfw"),
}.get(platform.system(), ("glfw",))
# what MuJoCo also accepts: its names for its default (glfw) and for no rendering at all
_GL_DEFAULT = ("", "enable", "enabled", "on", "true", "1") + (
    ("glx",) if platform.system() == "Linux" else ()
)
_GL_OFF = ("disable", "disabled", "off", "false", "0")


_BACKEND_HELP = (
    "no OpenGL backend for offscreen rendering (MUJOCO_GL={gl}): on Debian "
    "install libegl1 libegl-mesa0 for MUJOCO_GL=egl, or libosmesa6 for "
    "MUJOCO_GL=osmesa"
)


class Trail:
    """Path of R on the floor, bounded in memory.

    Keeps at most ``max_points`` points: when full, every second point is dropped
    and the sampling stride doubles, so the whole path stays drawn, more coarsely.

    Parameters
    ----------
    max_points : int
    """

    def __init__(self, max_points: int = 1024):
        self.max_points = int(max_points)
        self.points: list[tuple[float, float]] = []
        self.stride = 1
        self._count = 0

    def add(self, x: float, y: float) -> None:
        self._count += 1
        if (self._count - 1) % self.stride:
            return
        self.points.append((x, y))
        if len(self.points) >= self.max_points:
            self.points = self.points[::2]
            self.stride *= 2

    def bounds(self):
        a = np.asarray(self.points)
        return a.min(axis=0), a.max(axis=0)


def check_backend(*, rendering: bool = True) -> str:
    """Check ``MUJOCO_GL`` before MuJoCo is imported (it refuses unknown values at import).

    Parameters
    ----------
    rendering : bool
        The run renders: a value that turns rendering off is refused too.

    Returns
    -------
    str
        The value, lower case.

    Raises
    ------
    ValueError
        Naming ``MUJOCO_GL`` and the values that work here.
    """
    raw = os.environ.get("MUJOCO_GL", "")
    gl = raw.lower().strip()
    if gl in BACKENDS or gl in _GL_DEFAULT or (gl in _GL_OFF and not rendering):
        return gl
    off = "" if rendering else ", or disable (no rendering)"
    raise ValueError(
        f"MUJOCO_GL must be one of {', '.join(BACKENDS)} (egl and osmesa render "
        f"headless, glfw needs a display){off}, got {raw!r}"
    )


def _check_display(gl: str) -> None:
    """``MUJOCO_GL=glfw`` opens a window: refused, in one line, where there is no display."""
    if (
        gl.strip().lower() == "glfw"
        and platform.system() == "Linux"
        and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    ):
        raise RenderError(
            "MUJOCO_GL=glfw needs a display, and neither DISPLAY nor WAYLAND_DISPLAY is set: "
            "unset MUJOCO_GL (EGL renders headless) or set MUJOCO_GL=egl or osmesa"
        )


def _check_size(name, v):
    if int(v) != v or v < 16 or v > 3840 or v % 2:
        raise ArgumentError(name, f"{{arg}} must be an even integer in 16..3840, got {v!r}")
    return int(v)


@functools.lru_cache(maxsize=4)
def _font(size: int):
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow < 10.1
        return ImageFont.load_default()


def _overlay(img: np.ndarray, lines: list[str]) -> np.ndarray:
    from PIL import Image, ImageDraw

    im = Image.fromarray(img)
    draw = ImageDraw.Draw(im)
    size = max(12, img.shape[0] // 30)
    font = _font(size)
    x, y = 8, 6
    for ln in lines:
        draw.text((x + 1, y + 1), ln, fill=(0, 0, 0), font=font)
        draw.text((x, y), ln, fill=(255, 255, 255), font=font)
        y += int(size * 1.25)
    return np.asarray(im)


def _add_trail(scene, trail: Trail, mujoco):
    pts = trail.points
    n = min(len(pts) - 1, scene.maxgeom - scene.ngeom)
    rgba = np.array([1.0, 0.85, 0.1, 1.0], dtype=np.float32)
    for i in range(max(0, n)):
        g = scene.geoms[scene.ngeom]
        mujoco.mjv_initGeom(
            g, mujoco.mjtGeom.mjGEOM_LINE, np.zeros(3), np.zeros(3), np.zeros(9), rgba
        )
        a = np.array([pts[i][0], pts[i][1], 0.004])
        b = np.array([pts[i + 1][0], pts[i + 1][1], 0.004])
        mujoco.mjv_connector(g, mujoco.mjtGeom.mjGEOM_LINE, 3.0, a, b)
        scene.ngeom += 1


def _complete_mp4(path) -> bool:
    """Whether ``path`` is a whole MP4: its top-level boxes tile the file and include the
    ``moov`` index, which ffmpeg writes last (a disk-full or killed encoder leaves none,
    or a box cut short)."""
    try:
        size = os.path.getsize(path)
        seen, pos = set(), 0
        with open(path, "rb") as f:
            while pos < size:
                f.seek(pos)
                head = f.read(16)
                if len(head) < 8:
                    return False
                n, kind = int.from_bytes(head[:4], "big"), head[4:8]
                if n == 1:
                    n = int.from_bytes(head[8:16], "big")
                elif n == 0:
                    n = size - pos
                if n < 8 or pos + n > size:
                    return False
                seen.add(kind)
                pos += n
        return b"moov" in seen and b"mdat" in seen
    except OSError:
        return False


def _encoder_failed(out, folder) -> str:
    try:
        free = _io.free_bytes(folder)
        room = f"{limits.size_text(free)} free in {folder!r}"
    except OSError:
        room = f"{folder!r} is not readable"
    return f"the video encoder (ffmpeg) could not write {out!r} ({room}); no file was written"


#: Length of the largest contact force drawn, as a share of the model's extent.
FORCE_ARROW = 0.2


def force_scale(model, params, p0: float, q0: float, periods: float, load: float) -> float:
    """``vis.map.force`` for a contact knife's video: the largest force expected over the run
    (the normal load, or the knife's reaction force of eq 10a along the reduced orbit,
    whichever is larger) is drawn :data:`FORCE_ARROW` of the model's extent long (MuJoCo
    draws a force ``f`` as ``f * map.force / stat.meanmass``).

    Parameters
    ----------
    model : mujoco.MjModel
    params : SleighParams
    p0, q0 : float
        The run's start.
    periods : float
    load : float
        The normal load.

    Returns
    -------
    float
    """
    from ..reduced import model as reduced

    tr = reduced.trajectory(params, p0, q0, max(1, math.ceil(periods)), samples=16)
    fmax = max(float(load), float(np.nanmax(np.abs(tr.F))))
    return FORCE_ARROW * float(model.stat.extent) * float(model.stat.meanmass) / fmax


def render_video(  # noqa: C901
    params: SleighParams,
    *,
    out: str,
    p0: float = 0.0,
    q0: float = 0.0,
    periods: float = 5,
    fps: int = 30,
    frames_per_period: int = 30,
    width: int = 640,
    height: int = 480,
    camera: str = "track",
    trail: bool = True,
    steps_per_period: int | None = None,
    quiet: bool = True,
    return_states: bool = False,
    command: str = "",
    knife: str = "ideal",
) -> dict:
    """Render the full-body run to an MP4 file.

    Parameters
    ----------
    params : SleighParams
    out : str
        ``.mp4`` path, written atomically.
    p0, q0 : float
        Initial momenta (eq 8 gives the velocities).
    periods : float
        Length in periods of the drive; ``periods*frames_per_period`` frames.
    fps : int
        Frames per second of video.
    frames_per_period : int
        Frames per period of the drive (video speed: ``fps/frames_per_period``
        periods per second).
    width, height : int
        Even, 16..3840.
    camera : {"track", "top", "fixed"}
        ``track`` follows the platform; ``top`` looks down and zooms out to keep the
        whole path in view; ``fixed`` is the scene's fixed camera.
    trail : bool
        Draw the path of R on the floor (bounded, see :class:`Trail`).
    steps_per_period : int, optional
        RK4 steps per period (default: :func:`crossval.auto_steps`, rounded up to a
        multiple of ``frames_per_period``).
    return_states : bool
        Also return the state ``(qpos, qvel)`` after each frame (for tests).
    command : str
        Command line stored, with the parameters, in the file's ``comment`` metadata.
    knife : str
        ``ideal`` (the exact constraint) or a physical knife of :mod:`.knives`
        (``damper``, ``skate``, ``wheel``, with the Scotch yoke, at their recommended
        settings); for ``skate`` and ``wheel`` the contact points and forces are drawn
        (MuJoCo's ``mjVIS_CONTACTPOINT`` and ``mjVIS_CONTACTFORCE``).
    quiet : bool
        No progress bar.

    Returns
    -------
    dict
        ``frames``, ``seconds`` (of video), ``fps``, ``path``, ``periods``,
        ``periods_per_second``, ``backend``, ``steps_per_period``.
    """
    import mujoco

    from . import knives
    from .crossval import default_steps
    from .knives import make_sim

    knives.check_knife(knife)
    width, height = _check_size("width", width), _check_size("height", height)
    if camera not in CAMERAS:
        raise ArgumentError(
            "camera", f"{{arg}} must be one of {', '.join(CAMERAS)}, got {camera!r}"
        )
    if int(fps) != fps or not 1 <= fps <= 240:
        raise ArgumentError("fps", f"{{arg}} must be an integer in 1..240, got {fps!r}")
    if not (periods > 0 and math.isfinite(periods)):
        raise ArgumentError("periods", f"{{arg}} must be > 0, got {periods!r}")
    if int(frames_per_period) != frames_per_period or not 1 <= frames_per_period <= 1000:
        raise ArgumentError(
            "frames_per_period", f"{{arg}} must be an integer in 1..1000, got {frames_per_period!r}"
        )
    fpp = int(frames_per_period)
    limits.check_work(
        float(periods) * fpp,
        names=("periods", "frames_per_period"),
        what="video frames",
        limit=limits.MAX_FRAMES,
    )
    from .ideal import check_params

    check_params(params)
    _io.check_writable(out, "out", suffix=".mp4")
    nframes = max(1, int(round(periods * fpp)))
    if steps_per_period is None:
        steps_per_period = default_steps(
            params, knife=knife, p0=p0, q0=q0, periods=max(1, math.ceil(periods)), multiple=fpp
        )
    steps_per_period = fpp * math.ceil(steps_per_period / fpp)
    limits.check_work(
        float(periods) * steps_per_period,
        names="periods",
        what="MuJoCo steps",
        limit=limits.MAX_MUJOCO_STEPS,
        detail=f"{steps_per_period} a period",
    )
    _check_display(os.environ.get("MUJOCO_GL", ""))  # before any work
    opt = mujoco.MjvOption()
    sim = make_sim(params, knife=knife, steps_per_period=steps_per_period, scene=True, p0=p0, q0=q0)
    sm = sim.sm

    def force():  # the knife's reaction force F (eq 10a)
        return sim.contact()[0]

    if sim.contact_knife:
        opt.flags[mujoco.mjtVisFlag.mjVIS_CONTACTPOINT] = True
        opt.flags[mujoco.mjtVisFlag.mjVIS_CONTACTFORCE] = True
        sm.model.vis.map.force = force_scale(sm.model, params, p0, q0, periods, sm.settings["load"])
    m = sm.model
    m.vis.global_.offwidth = max(m.vis.global_.offwidth, width)
    m.vis.global_.offheight = max(m.vis.global_.offheight, height)
    gl = os.environ.get("MUJOCO_GL", "")
    try:
        with warnings.catch_warnings():  # (glfw warns on stderr before it fails: one line)
            warnings.simplefilter("ignore")
            renderer = mujoco.Renderer(m, height, width, max_geom=4000)
    except Exception as e:  # the GL libraries are missing or broken
        raise RenderError(
            _BACKEND_HELP.format(gl=gl or "unset") + f" ({type(e).__name__})"
        ) from None
    import imageio_ffmpeg

    cam = mujoco.MjvCamera()
    if camera == "track":
        cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
        cam.trackbodyid = sm.ids["platform"]
        cam.distance = 3.0 + 1.5 * max(abs(params.s), abs(params.a), 1.0)
        cam.elevation, cam.azimuth = -35.0, 120.0
    elif camera == "top":
        cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        cam.elevation, cam.azimuth = -89.9, 90.0
    tr = Trail()
    per = steps_per_period // fpp
    sub = min(8, per)
    folder = os.path.dirname(os.path.abspath(out))
    os.makedirs(folder, exist_ok=True)
    tmp = os.path.join(folder, f".tmp-{os.getpid()}-{os.path.basename(out)}")
    states = []
    writer = imageio_ffmpeg.write_frames(
        tmp,
        (width, height),
        fps=int(fps),
        codec="libx264",
        pix_fmt_in="rgb24",
        pix_fmt_out="yuv420p",
        quality=7,
        macro_block_size=2,
        ffmpeg_log_level="quiet",
        output_params=[
            "-metadata",
            "comment="
            + json.dumps(
                {
                    "params": params.as_dict(),
                    "p0": p0,
                    "q0": q0,
                    "command": command,
                    "mujoco_version": _io.mujoco_version(),
                }
            ),
        ],
    )
    try:
        writer.send(None)
        with _io.progress(nframes, desc="render", quiet=quiet) as bar:
            chunks = [per // sub + (1 if i < per % sub else 0) for i in range(sub)]
            for k in range(nframes + 1):
                if k:
                    for c in chunks:  # trail points between frames too
                        if c:
                            sim.step(c)
                            x, y, _ = sim.position()
                            tr.add(x, y)
                else:
                    x, y, _ = sim.position()
                    tr.add(x, y)
                if return_states:
                    states.append((sim.data.qpos.copy(), sim.data.qvel.copy()))
                if camera == "top":
                    lo, hi = tr.bounds()
                    c = (lo + hi) / 2
                    cam.lookat[:] = [c[0], c[1], 0.0]
                    cam.distance = 6.0 + 1.3 * float(np.max(hi - lo))
                renderer.update_scene(
                    sim.data, camera=cam if camera != "fixed" else "fixed", scene_option=opt
                )
                if trail and len(tr.points) > 1:
                    _add_trail(renderer.scene, tr, mujoco)
                img = renderer.render()
                pq = sim.momenta()
                img = _overlay(
                    img,
                    [
                        f"tau = {sim.tau:9.3f}   ({sim.tau / (2 * math.pi):.2f} periods)",
                        f"p = {pq[0]: .4f}   q = {pq[1]: .4f}",
                        f"F = {force(): .4f}",
                    ],
                )
                try:
                    writer.send(np.ascontiguousarray(img))
                except OSError:  # ffmpeg has stopped (its pipe is closed)
                    raise RenderError(_encoder_failed(out, folder)) from None
                bar.update()
        writer.close()
        if not _complete_mp4(tmp):
            raise RenderError(_encoder_failed(out, folder))
        os.replace(tmp, out)
    except BaseException:
        writer.close()
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    finally:
        renderer.close()
    res = {
        "frames": nframes + 1,
        "seconds": (nframes + 1) / fps,
        "fps": int(fps),
        "path": out,
        "periods": nframes / fpp,
        "periods_per_second": fps / fpp,
        "backend": gl,
        "steps_per_period": steps_per_period,
        "camera": camera,
    }
    if return_states:
        res["states"] = states
    return res
