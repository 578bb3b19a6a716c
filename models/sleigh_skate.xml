<!-- The Chaplygin sleigh on a skate: the knife edge is a blade at R pressed on the floor by
gravity (the platform has a vertical slide, so the normal force is the weight, N = g), with
anisotropic contact friction (an explicit pair: elliptic cone, large lateral, MuJoCo's minimum
1e-5 longitudinal); the drive is the Scotch yoke of sleigh_native.xml.  The blade is a capsule
tilted in the xi-z plane so that only its lower end touches: one contact point, at R, whose
first friction direction is the capsule's axis (so along xi).  Fig 2 values; sleigh_mj.knives
applies a SleighParams through mujoco.MjSpec (see models/README.md).
-->
<mujoco model="sleigh skate">
  <include file="parts/defaults.xml"/>

  <!-- timestep = 2*pi/1600 -->
  <!-- gravity 4: the normal load N = 4 lets the lateral cone hold friction*N = 40, above Fig 10g's
       largest |F| (26), so the blade never slides nor lifts off; the price is the dry drag of
       MuJoCo's minimum friction along the blade, 1e-5*N = 4e-5, 16 % of the viscous drag
       nu1*u at Fig 2's steady speed (sleigh_mj.knives.DEFAULTS, README); the solver's tolerance
       1e-15: the cone is 1e6 times longer across than along the blade, and at the default
       1e-8 the lateral force chatters (measured: 30 times eq 10a's amplitude) -->
  <option timestep="0.003926990816987241" integrator="implicit" gravity="0 0 -4"
    cone="elliptic" impratio="1" noslip_iterations="0" tolerance="1e-15" iterations="1000"/>

  <include file="parts/floor.xml"/>

  <worldbody>
    <body name="platform" childclass="sleigh">
      <include file="parts/platform.xml"/>
      <include file="parts/slide_z.xml"/>
      <!-- mass 0.8 - crank 1e-6, centre of mass placed so that with the crank it
           is at a; inertia I0 - crank 0.1 - particle 1e-6 - parallel-axis terms
           (sleigh_mj.knives.NativeModel computes these) -->
      <inertial pos="0.999997499997 0 0" mass="0.799999" diaginertia="0.899994999995 0.899994999995 0.899994999995"/>
      <!-- lower end's centre 0.03 above R: the contact point is R -->
      <geom name="skate" class="skate" fromto="0 0 0.03 -0.35 0 0.15" size="0.03"/>
      <include file="parts/yoked_mass.xml"/>
    </body>
  </worldbody>

  <contact>
    <!-- friction: along the blade (xi), across (eta), no torsion or rolling (condim 3) -->
    <pair name="skate" geom1="skate" geom2="floor" condim="3" friction="1e-5 10 0 0 0"/>
  </contact>

  <include file="parts/yoke.xml"/>

  <keyframe>
    <!-- eq 8 from rest (p = q = 0) at tau = 0: w = -mu*s*eps/J = -0.05, eta' = eps -->
    <key name="start" qvel="0 0 -0.05 0 0.3 0 1" ctrl="1 1"/>
  </keyframe>
</mujoco>
