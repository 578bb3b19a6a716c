<!-- The internal mass's slide `eta` along the platform's eta axis, and its sphere (inside
body `mass`). -->
<mujoco>
  <joint name="eta" type="slide" axis="0 1 0"/>
  <geom name="particle" class="particle" pos="0 0 0.14" size="0.08"/>
</mujoco>
