<!-- The Chaplygin sleigh made entirely of MuJoCo's own physics (no sleigh_mj callback):
the knife edge is a lateral damper at R (a velocity actuator), the drive a Scotch yoke
turned by a servo.  `python -m mujoco.viewer --mjcf models/sleigh_native.xml`, then load
the keyframe `start` (Simulation panel: Key 0, "Load key"; the viewer opens at rest with the
servo off): eq 8's state from rest with the crank turning, after which the sleigh
accelerates along its knife.  Values are the Fig 2 point; sleigh_mj.knives applies a SleighParams through
mujoco.MjSpec (see models/README.md).
-->
<mujoco model="sleigh native">
  <compiler angle="radian" autolimits="true"/>

  <!-- timestep = 2*pi/1600 -->
  <option timestep="0.003926990816987241" integrator="implicit" gravity="0 0 0">
    <flag contact="disable"/>
  </option>

  <default>
    <default class="sleigh">
      <joint damping="0" armature="0" frictionloss="0" limited="false"/>
      <geom contype="0" conaffinity="0" group="1" mass="0"/>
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
      <default class="crank">
        <geom type="capsule" rgba="0.9 0.75 0.1 1"/>
      </default>
      <!-- pin in the yoke's slot: as stiff as MuJoCo allows (impedance 0.9999) -->
      <equality solref="0.008 1" solimp="0.9999 0.9999 0.001"/>
    </default>
  </default>

  <worldbody>
    <body name="platform" childclass="sleigh">
      <joint name="x" class="planar" axis="1 0 0"/>
      <joint name="y" class="planar" axis="0 1 0"/>
      <joint name="phi" class="yaw"/>
      <!-- mass 0.8 - crank 1e-6, centre of mass placed so that with the crank it
           is at a; inertia I0 - crank 0.1 - particle 1e-6 - parallel-axis terms
           (sleigh_mj.knives.NativeModel computes these) -->
      <inertial pos="0.999997499997 0 0" mass="0.799999" diaginertia="0.899994999995 0.899994999995 0.899994999995"/>
      <site name="knife" pos="0 0 0" size="0.02"/>
      <geom name="deck" class="deck" pos="1.5 0 0.06" size="1.9 0.45 0.03"/>
      <geom name="blade" class="blade" pos="0 0 0.015" size="0.35 0.012 0.015"/>
      <geom name="rail" class="rail" fromto="3 -0.4 0.1 3 0.4 0.1" size="0.015"/>
      <body name="mass" pos="3 0 0">
        <joint name="eta" type="slide" axis="0 1 0"/>
        <!-- mu - follower mass -->
        <inertial pos="0 0 0" mass="0.19999" diaginertia="1e-6 1e-6 1e-6"/>
        <geom name="particle" class="particle" pos="0 0 0.14" size="0.08"/>
        <!-- the yoke's slot: the pin block slides along xi on the mass; at xi = eps -->
        <body name="follower" pos="0.3 0 0">
          <joint name="follow" type="slide" axis="1 0 0"/>
          <inertial pos="0 0 0" mass="1e-5" diaginertia="1e-9 1e-9 1e-9"/>
          <site name="follower_pin"/>
        </body>
      </body>
      <body name="crank" pos="3 0 0">
        <joint name="theta" type="hinge" axis="0 0 1"/>
        <inertial pos="0 0 0" mass="1e-6" diaginertia="0.1 0.1 0.1"/>
        <!-- crank pin at radius eps -->
        <site name="crank_pin" pos="0.3 0 0"/>
        <geom name="crank_arm" class="crank" fromto="0 0 0.2 0.3 0 0.2" size="0.02"/>
      </body>
    </body>
  </worldbody>

  <equality>
    <connect name="yoke" class="sleigh" site1="follower_pin" site2="crank_pin"/>
  </equality>

  <actuator>
    <!-- the knife edge: force -k*v_lat along the platform's eta axis at R -->
    <velocity name="knife" site="knife" gear="0 1 0 0 0 0" kv="1000"/>
    <!-- the crank's servo: angle held to the integral of ctrl (Omega = 1), natural frequency
         200: kp = 0.1*200^2 ... -->
    <intvelocity name="crank" joint="theta" kp="4000" actrange="-1e9 1e9"/>
    <!-- ... damped critically about the commanded speed: kv = 2*0.1*200 -->
    <velocity name="crank_damper" joint="theta" kv="40"/>
  </actuator>

  <keyframe>
    <!-- eq 8 from rest (p = q = 0) at tau = 0: w = -mu*s*eps/J = -0.05, eta' = eps -->
    <key name="start" qvel="0 0 -0.05 0.3 0 1" ctrl="0 1 1"/>
  </keyframe>
</mujoco>
