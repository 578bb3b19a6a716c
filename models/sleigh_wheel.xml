<!-- The Chaplygin sleigh on a wheel: the knife edge is a sphere at R on an axle along the
platform's lateral axis, rolling on the floor with isotropic friction (condim 3: no torsional
friction, so yaw is free), pressed by gravity through the platform's vertical slide (N = g);
the drive is the Scotch yoke of sleigh_native.xml.  Fig 2 values; sleigh_mj.knives applies a
SleighParams through mujoco.MjSpec (see models/README.md).
-->
<mujoco model="sleigh wheel">
  <compiler angle="radian" autolimits="true"/>

  <!-- timestep = 2*pi/1600 -->
  <!-- gravity 0.1: the normal load N = 0.1 (a rolling wheel has no dry drag); the solver's
       tolerance as the skate's -->
  <option timestep="0.003926990816987241" integrator="implicit" gravity="0 0 -0.1"
    cone="elliptic" impratio="1" noslip_iterations="0" tolerance="1e-15" iterations="1000"/>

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
      <default class="wheel">
        <geom type="sphere" contype="0" conaffinity="0" group="0" rgba="0.2 0.2 0.22 1"/>
      </default>
      <default class="crank">
        <geom type="capsule" rgba="0.9 0.75 0.1 1"/>
      </default>
      <!-- pin in the yoke's slot: as stiff as MuJoCo allows (impedance 0.9999) -->
      <equality solref="0.008 1" solimp="0.9999 0.9999 0.001"/>
    </default>
  </default>

  <worldbody>
    <geom name="floor" type="plane" size="0 0 0.05" contype="0" conaffinity="0"
      rgba="0.2 0.3 0.4 1"/>
    <body name="platform" childclass="sleigh">
      <joint name="x" class="planar" axis="1 0 0"/>
      <joint name="y" class="planar" axis="0 1 0"/>
      <joint name="phi" class="yaw"/>
      <joint name="z" type="slide" axis="0 0 1"/>
      <!-- mass 0.8 - crank 1e-6 - wheel 1e-4, centre of mass placed so that with the crank and wheel it
           is at a; inertia I0 - crank 0.1 - particle 1e-6 - parallel-axis terms
           (sleigh_mj.knives.NativeModel computes these) -->
      <inertial pos="1.00012251547 0 0" mass="0.799899" diaginertia="0.899894887993 0.899894887993 0.899894887993"/>
      <site name="knife" pos="0 0 0" size="0.02"/>
      <geom name="deck" class="deck" pos="1.5 0 0.06" size="1.9 0.45 0.03"/>
      <!-- axle along eta at height r, so the wheel touches the floor at R -->
      <body name="wheel" pos="0 0 0.05">
        <joint name="spin" type="hinge" axis="0 1 0"/>
        <!-- mass 1e-4 (taken off the platform), inertia 2/5*m*r^2 -->
        <inertial pos="0 0 0" mass="1e-4" diaginertia="1e-7 1e-7 1e-7"/>
        <geom name="wheel" class="wheel" size="0.05"/>
      </body>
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

  <contact>
    <!-- isotropic friction, condim 3: no torsional friction, so yaw is free; impedance 0.9999
         (at the default 0.9 the momentum error at Fig 10g was 4.6 times larger, measured) -->
    <pair name="wheel" geom1="wheel" geom2="floor" condim="3" friction="10 10 0 0 0"
      solimp="0.9999 0.9999 0.001"/>
  </contact>

  <equality>
    <connect name="yoke" class="sleigh" site1="follower_pin" site2="crank_pin"/>
  </equality>

  <actuator>
    <!-- the crank's servo: angle held to the integral of ctrl (Omega = 1), natural frequency
         200: kp = 0.1*200^2 ... -->
    <intvelocity name="crank" joint="theta" kp="4000" actrange="-1e9 1e9"/>
    <!-- ... damped critically about the commanded speed: kv = 2*0.1*200 -->
    <velocity name="crank_damper" joint="theta" kv="40"/>
  </actuator>

  <keyframe>
    <!-- eq 8 from rest (p = q = 0) at tau = 0: w = -mu*s*eps/J = -0.05, eta' = eps -->
    <key name="start" qvel="0 0 -0.05 0 0 0.3 0 1" ctrl="1 1"/>
  </keyframe>
</mujoco>
