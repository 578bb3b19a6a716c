<!-- my_sleigh.xml with its own knife and its own drive: a lateral damper at R (damping
k = 1000 in the paper's units) held on by the keyframe's control 1, and a critically damped
position servo on the shuttle (natural frequency 100 in the paper's time), under
implicitfast at 1600 steps a period. sleigh-mj check --knife model --drive actuator:servo
runs them against eq 12 (docs/guides/your_model.md). -->
<mujoco model="my_sleigh_servo">
  <compiler angle="degree"/>
  <!-- the period 2 s over 1600 -->
  <option gravity="0 0 -9.81" integrator="implicitfast" timestep="0.00125"/>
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
  <actuator>
    <!-- k * M * omega = 1000 * 2.5 * pi -->
    <damper name="side" site="blade_tip" gear="0 1 0 0 0 0" kv="7853.981633974483" ctrlrange="0 1"/>
    <!-- wn**2 * m * omega**2 = 1e4 * 0.5 * pi**2; 2 * wn * m * omega = 2 * 100 * 0.5 * pi -->
    <position name="servo" joint="shuttle" kp="49348.022005446786" kv="314.1592653589793"/>
  </actuator>
  <keyframe>
    <key ctrl="1 0"/>
  </keyframe>
</mujoco>
