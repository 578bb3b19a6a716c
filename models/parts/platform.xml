<!-- The platform's joints, the knife point R and the deck (inside body `platform`, whose
frame origin is R): slides `x`, `y` and hinge `phi`, all anchored at R. -->
<mujoco>
  <joint name="x" class="planar" axis="1 0 0"/>
  <joint name="y" class="planar" axis="0 1 0"/>
  <joint name="phi" class="yaw"/>
  <site name="knife" pos="0 0 0" size="0.02"/>
  <geom name="deck" class="deck" pos="1.5 0 0.06" size="1.9 0.45 0.03"/>
</mujoco>
