<!-- Chaplygin sleigh with an oscillating internal mass: lateral damper + prescribed drive.

models/sleigh.xml with the knife edge made by MuJoCo's physics: the `knife` actuator is a
native velocity actuator at R across the knife (force -k*v_lat, kv = k), integrated by
implicit, which treats it, the joint damping and the bias forces implicitly.  The drive stays exact:
sleigh_mj's compiled control callback computes the `drive` force from the integrator's own
matrix M - h*qDeriv (MuJoCo's mjd_smooth_vel), the damper's force included, so that every step ends
with eta = eps*sin(tau) (sleigh_mj/fullbody.py).  Without sleigh_mj the mass is not driven.

Dimensionless units: total mass 1, drive frequency 1. The values in it and its parts
(models/parts/) are the Fig 2 point (mu=0.2, I0=1, a=1, s=3, nu1=0.001, nu3=0); sleigh_mj
overwrites every one of them from a SleighParams through mujoco.MjSpec (see
models/README.md). The prescribed motion of the mass is not expressible in MJCF: sleigh_mj
enforces it through the actuator `drive`, whose control it computes at every forward
evaluation.
-->
<mujoco model="sleigh">
  <include file="parts/defaults.xml"/>
  <include file="parts/damper.xml"/>
  <include file="parts/sleigh_bodies.xml"/>
  <include file="parts/callback.xml"/>
</mujoco>
