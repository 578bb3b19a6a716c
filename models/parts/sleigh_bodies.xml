<!-- The sleigh's bodies with the paper's masses, nothing added (sleigh.xml and
sleigh_damper.xml): platform and internal mass, at the Fig 2 point (mu=0.2, I0=1, a=1,
s=3); sleigh_mj.fullbody.SleighModel overwrites the numbers from a SleighParams. -->
<mujoco>
  <worldbody>
    <body name="platform" childclass="sleigh">
      <include file="platform.xml"/>
      <!-- diaginertia z = I0 - particle inertia (1e-6), so the total is I0 -->
      <inertial pos="1 0 0" mass="0.8" diaginertia="0.999999 0.999999 0.999999"/>
      <include file="blade.xml"/>
      <include file="rail.xml"/>
      <body name="mass" pos="3 0 0">
        <include file="particle.xml"/>
        <inertial pos="0 0 0" mass="0.2" diaginertia="1e-6 1e-6 1e-6"/>
      </body>
    </body>
  </worldbody>
</mujoco>
