<!-- What a scene adds for rendering (scene.xml, scene_native.xml, scene_skate.xml,
scene_wheel.xml): headlight, haze, offscreen size, skybox, the sun and the cameras `top` and
`fixed` (the tracking camera is built by sleigh_mj.render). -->
<mujoco>
  <statistic center="1.5 0 0" extent="5"/>

  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <rgba haze="0.15 0.25 0.35 1"/>
    <global azimuth="120" elevation="-25" offwidth="1920" offheight="1080"/>
    <quality shadowsize="2048"/>
  </visual>

  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.3 0.5 0.7" rgb2="0 0 0" width="512" height="3072"/>
  </asset>

  <worldbody>
    <light name="sun" pos="0 0 30" dir="0 0 -1" directional="true"/>
    <camera name="top" pos="1.5 0 14" xyaxes="1 0 0 0 1 0" mode="trackcom"/>
    <camera name="fixed" pos="1.5 -9 7" xyaxes="1 0 0 0 0.6 0.8"/>
  </worldbody>
</mujoco>
