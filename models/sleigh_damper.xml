<!-- Chaplygin sleigh with an oscillating internal mass: lateral damper + prescribed drive.

models/sleigh.xml with the knife edge made by MuJoCo's physics: the `knife` actuator is a
native velocity actuator at R across the knife (force -k*v_lat, kv = k), integrated by
implicit, which treats it, the joint damping and the bias forces implicitly.  The drive stays exact:
sleigh_mj's compiled control callback computes the `drive` force from the integrator's own
matrix M - h*qDeriv (MuJoCo's mjd_smooth_vel), the damper's force included, so that every step ends
with eta = eps*sin(tau) (sleigh_mj/fullbody.py).  Without sleigh_mj the mass is not driven.

Dimensionless units: total mass 1, drive frequency 1.  The values below are the Fig 2
point (mu=0.2, I0=1, a=1, s=3, nu1=0.001, nu3=0); sleigh_mj overwrites every one of them
from a SleighParams through mujoco.MjSpec (see models/README.md).  The prescribed motion
of the mass is not expressible in MJCF: sleigh_mj enforces it through the actuator `drive`,
whose control it computes at every forward evaluation.
-->
<mujoco model="sleigh">
  <compiler angle="radian" autolimits="true"/>

  <!-- timestep = 2*pi/1600: 1600 implicit steps per period of the drive -->
  <option timestep="0.003926990816987241" integrator="implicit" gravity="0 0 0">
    <flag contact="disable"/>
  </option>

  <!-- scratch for the constraint solve (12*nv doubles) -->
  <size nuserdata="48"/>

  <custom>
    <!-- read by the compiled constraint; layout in sleigh_mj/fullbody.py (_C_*) -->
    <numeric name="sleigh_constraint" size="12"/>
  </custom>

  <default>
    <default class="sleigh">
      <joint damping="0" armature="0" frictionloss="0" limited="false"/>
      <geom contype="0" conaffinity="0" group="1"/>
      <site group="5"/>
      <default class="planar">
        <joint type="slide" damping="0.001"/>
      </default>
      <default class="yaw">
        <joint type="hinge" axis="0 0 1" damping="0"/>
      </default>
      <default class="deck">
        <geom type="box" rgba="0.55 0.42 0.28 1"/>
      </default>
      <default class="blade">
        <geom type="box" rgba="0.75 0.78 0.82 1"/>
      </default>
      <default class="particle">
        <geom type="sphere" rgba="0.85 0.15 0.12 1"/>
      </default>
      <default class="rail">
        <geom type="capsule" rgba="0.2 0.2 0.22 1"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="platform" childclass="sleigh">
      <joint name="x" class="planar" axis="1 0 0"/>
      <joint name="y" class="planar" axis="0 1 0"/>
      <joint name="phi" class="yaw"/>
      <!-- diaginertia z = I0 - particle inertia (1e-6), so the total is I0 -->
      <inertial pos="1 0 0" mass="0.8" diaginertia="0.999999 0.999999 0.999999"/>
      <site name="knife" pos="0 0 0" size="0.02"/>
      <geom name="deck" class="deck" pos="1.5 0 0.06" size="1.9 0.45 0.03"/>
      <geom name="blade" class="blade" pos="0 0 0.015" size="0.35 0.012 0.015"/>
      <geom name="rail" class="rail" fromto="3 -0.4 0.1 3 0.4 0.1" size="0.015"/>
      <body name="mass" pos="3 0 0">
        <joint name="eta" type="slide" axis="0 1 0"/>
        <inertial pos="0 0 0" mass="0.2" diaginertia="1e-6 1e-6 1e-6"/>
        <geom name="particle" class="particle" pos="0 0 0.14" size="0.08"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <!-- the knife edge: force -k*v_lat along the platform's eta axis at R (ctrl 0) -->
    <velocity name="knife" site="knife" gear="0 1 0 0 0 0" kv="1000"/>
    <!-- force on the internal mass along eta that prescribes eta = eps*sin(tau) -->
    <motor name="drive" joint="eta"/>
  </actuator>
</mujoco>
