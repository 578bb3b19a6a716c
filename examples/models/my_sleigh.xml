<!-- A user's own sleigh, in SI units and in its own style (not the project's): total mass
2.5 kg, turned 90 degrees in the world and off the origin, a sphere as the moving mass
with its own inertia. With its knife at site blade_tip, its mass on slide shuttle, driven
at omega = pi with eps = 0.15 m, it is the Fig 2 point with its lengths halved: sleigh-mj
check reads mu 0.2, I0 0.25, a 0.5, s 1.5, nu1 0.001, nu3 0.002 (docs/guides/your_model.md,
examples/plot_09_your_model.py). -->
<mujoco model="my_sleigh">
  <compiler angle="degree"/>
  <option gravity="0 0 -9.81"/>
  <default>
    <joint damping="0"/>
    <default class="sled">
      <!-- nu1 * M * omega = 0.001 * 2.5 * pi -->
      <joint type="slide" damping="0.007853981633974483"/>
    </default>
  </default>
  <worldbody>
    <light pos="0 0 4"/>
    <geom name="ground" type="plane" size="10 10 0.1" contype="0" conaffinity="0"/>
    <body name="base" pos="2 -1 0.05" euler="0 0 90">
      <joint name="sled_x" class="sled" axis="1 0 0"/>
      <joint name="sled_y" class="sled" axis="0 1 0"/>
      <!-- nu3 * M * omega = 0.002 * 2.5 * pi -->
      <joint name="yaw" type="hinge" axis="0 0 1" damping="0.015707963267948967"/>
      <site name="blade_tip" size="0.02"/>
      <!-- I0 * M - the ball's own 2/5 * 0.5 * 0.1^2 = 0.625 - 0.002 -->
      <inertial pos="0.5 0 0" mass="2" diaginertia="0.4 0.4 0.623"/>
      <geom type="box" pos="0.75 0 0.03" size="0.95 0.25 0.02" contype="0" conaffinity="0"
        mass="0" rgba="0.5 0.4 0.3 1"/>
      <body name="bob" pos="1.5 0 0.1">
        <joint name="shuttle" type="slide" axis="0 1 0"/>
        <geom type="sphere" size="0.1" mass="0.5" contype="0" conaffinity="0"
          rgba="0.8 0.2 0.1 1"/>
      </body>
    </body>
  </worldbody>
</mujoco>
