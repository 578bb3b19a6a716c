<!-- Chaplygin sleigh with an oscillating internal mass (Bizyaev, Borisov, Kuznetsov).

Dimensionless units: total mass 1, drive frequency 1. The values in it and its parts
(models/parts/) are the Fig 2 point (mu=0.2, I0=1, a=1, s=3, nu1=0.001, nu3=0); sleigh_mj
overwrites every one of them from a SleighParams through mujoco.MjSpec (see
models/README.md). The knife edge and the prescribed motion of the mass are not expressible
in MJCF: sleigh_mj enforces them through the actuators `knife` and `drive`, whose controls
it computes at every forward evaluation.
-->
<mujoco model="sleigh">
  <include file="parts/defaults.xml"/>

  <!-- timestep = 2*pi/400: 400 RK4 steps per period of the drive -->
  <option timestep="0.015707963267948967" integrator="RK4" gravity="0 0 0">
    <flag contact="disable"/>
  </option>

  <include file="parts/sleigh_bodies.xml"/>

  <actuator>
    <!-- lateral force at R along the platform's eta axis: the knife-edge reaction -->
    <motor name="knife" site="knife" gear="0 1 0 0 0 0"/>
  </actuator>

  <include file="parts/callback.xml"/>
</mujoco>
