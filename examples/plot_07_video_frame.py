"""
A frame of a rendered video
===========================

``sleigh_mj.fullbody.render`` renders the full-body run offscreen (EGL or OSMesa, no display) and
encodes an MP4. Here a short video of the Fig 5c point is rendered from above with the path
of R drawn on the floor, and its last frame is read back and shown beside the momenta the
overlay prints. Full size: 2 periods at 320 x 240 (about 6 s).
"""

import math
import os
import tempfile

os.environ.setdefault("MUJOCO_GL", "egl")  # before MuJoCo is first imported

import imageio.v2 as imageio
import matplotlib.pyplot as plt

from sleigh_mj import crossval, preset, render

PERIODS = 0.5 if os.environ.get("SLEIGH_MJ_EXAMPLES") == "small" else 2

prm = preset("fig5c")
with tempfile.TemporaryDirectory() as tmp:
    path = os.path.join(tmp, "walk.mp4")
    info = render.render_video(
        prm, out=path, p0=0.1, q0=0.1, periods=PERIODS, width=320, height=240, camera="top"
    )
    frame = imageio.mimread(path)[-1]
print(f"{info['frames']} frames, {info['seconds']:.1f} s of video, backend {info['backend']}")
fb = crossval.simulate_fullbody(prm, p0=0.1, q0=0.1, periods=math.ceil(PERIODS), samples=16)
shown = fb["tau"] <= 2 * math.pi * PERIODS + 1e-9  # the span the video covers

# %%
fig, (a0, a1) = plt.subplots(1, 2, figsize=(9.5, 3.6), gridspec_kw={"width_ratios": [1.3, 1]})
a0.imshow(frame)
a0.plot([], [], color="yellow", label="path of R on the floor")
a0.set_xlabel("pixel")
a0.set_ylabel("pixel")
a0.set_title(f"last frame, after {PERIODS:g} periods (camera: top)")
a0.legend(loc="lower left", fontsize=7)
a1.plot(fb["tau"][shown], fb["p"][shown], label="p")
a1.plot(fb["tau"][shown], fb["q"][shown], label="q")
a1.set_xlabel(r"$\tau$")
a1.set_ylabel("momenta (MuJoCo full body)")
a1.set_title("the run the video shows")
a1.legend()
fig.tight_layout()
plt.show()
