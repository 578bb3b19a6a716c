<!-- The Chaplygin sleigh on a wheel: the knife edge is a sphere at R on an axle along the
platform's lateral axis, rolling on the floor with isotropic friction (condim 3: no torsional
friction, so yaw is free), pressed by gravity through the platform's vertical slide (N = g);
the drive is the Scotch yoke of sleigh_native.xml.  Fig 2 values; sleigh_mj.knives applies a
SleighParams through mujoco.MjSpec (see models/README.md).
-->
<mujoco model="sleigh wheel">
  <include file="parts/defaults.xml"/>

  <!-- timestep = 2*pi/1600 -->
  <!-- gravity 0.1: the normal load N = 0.1 (a rolling wheel has no dry drag); the solver's
       tolerance as the skate's -->
  <option timestep="0.003926990816987241" integrator="implicit" gravity="0 0 -0.1"
    cone="elliptic" impratio="1" noslip_iterations="0" tolerance="1e-15" iterations="1000"/>

  <include file="parts/floor.xml"/>

  <worldbody>
    <body name="platform" childclass="sleigh">
      <include file="parts/platform.xml"/>
      <include file="parts/slide_z.xml"/>
      <!-- mass 0.8 - crank 1e-6 - wheel 1e-4, centre of mass placed so that with the crank and wheel it
           is at a; inertia I0 - crank 0.1 - particle 1e-6 - parallel-axis terms
           (sleigh_mj.knives.NativeModel computes these) -->
      <inertial pos="1.00012251547 0 0" mass="0.799899" diaginertia="0.899894887993 0.899894887993 0.899894887993"/>
      <!-- axle along eta at height r, so the wheel touches the floor at R -->
      <body name="wheel" pos="0 0 0.05">
        <joint name="spin" type="hinge" axis="0 1 0"/>
        <!-- mass 1e-4 (taken off the platform), inertia 2/5*m*r^2 -->
        <inertial pos="0 0 0" mass="1e-4" diaginertia="1e-7 1e-7 1e-7"/>
        <geom name="wheel" class="wheel" size="0.05"/>
      </body>
      <include file="parts/yoked_mass.xml"/>
    </body>
  </worldbody>

  <contact>
    <!-- isotropic friction, condim 3: no torsional friction, so yaw is free; impedance 0.9999
         (at the default 0.9 the momentum error at Fig 10g was 4.6 times larger, measured) -->
    <pair name="wheel" geom1="wheel" geom2="floor" condim="3" friction="10 10 0 0 0"
      solimp="0.9999 0.9999 0.001"/>
  </contact>

  <include file="parts/yoke.xml"/>

  <keyframe>
    <!-- eq 8 from rest (p = q = 0) at tau = 0: w = -mu*s*eps/J = -0.05, eta' = eps -->
    <key name="start" qvel="0 0 -0.05 0 0 0.3 0 1" ctrl="1 1"/>
  </keyframe>
</mujoco>
