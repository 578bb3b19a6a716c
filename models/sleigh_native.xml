<!-- The Chaplygin sleigh made entirely of MuJoCo's own physics (no sleigh_mj callback):
the knife edge is a lateral damper at R (a velocity actuator), the drive a Scotch yoke
turned by a servo.  Open this file in MuJoCo's viewer (`python -m mujoco.viewer`, its mjcf
flag: README.md), then load the keyframe `start` (Simulation panel: Key 0, "Load key"; the
viewer opens at rest with the servo off): eq 8's state from rest with the crank turning,
after which the sleigh accelerates along its knife.  Values are the Fig 2 point;
sleigh_mj.knives applies a SleighParams through mujoco.MjSpec (see models/README.md).  The
parts it shares with the other models are in models/parts/.
-->
<mujoco model="sleigh native">
  <include file="parts/defaults.xml"/>
  <include file="parts/damper.xml"/>

  <worldbody>
    <body name="platform" childclass="sleigh">
      <include file="parts/platform.xml"/>
      <!-- mass 0.8 - crank 1e-6, centre of mass placed so that with the crank it
           is at a; inertia I0 - crank 0.1 - particle 1e-6 - parallel-axis terms
           (sleigh_mj.knives.NativeModel computes these) -->
      <inertial pos="0.999997499997 0 0" mass="0.799999" diaginertia="0.899994999995 0.899994999995 0.899994999995"/>
      <include file="parts/blade.xml"/>
      <include file="parts/yoked_mass.xml"/>
    </body>
  </worldbody>

  <include file="parts/yoke.xml"/>

  <keyframe>
    <!-- eq 8 from rest (p = q = 0) at tau = 0: w = -mu*s*eps/J = -0.05, eta' = eps -->
    <key name="start" qvel="0 0 -0.05 0.3 0 1" ctrl="0 1 1"/>
  </keyframe>
</mujoco>
