<!-- The platform's vertical slide (inside body `platform` of the models pressed on the floor
by gravity, sleigh_skate.xml and sleigh_wheel.xml): the normal force is the weight at
equilibrium, and the platform has no roll or pitch, so no other support. -->
<mujoco>
  <joint name="z" type="slide" axis="0 0 1"/>
</mujoco>
