<!-- The compiler settings and default classes of every sleigh model (models/*.xml include
this file first).  Every geom is a massless visual: each body's mass and inertia are its
<inertial>, written by sleigh_mj from a SleighParams. -->
<mujoco>
  <compiler angle="radian" autolimits="true"/>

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
      <default class="skate">
        <geom type="capsule" contype="0" conaffinity="0" group="0" rgba="0.75 0.78 0.82 1"/>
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
</mujoco>
