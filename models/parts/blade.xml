<!-- The knife drawn as a blade along xi at R (inside body `platform`; visual only). -->
<mujoco>
  <geom name="blade" class="blade" pos="0 0 0.015" size="0.35 0.012 0.015"/>
</mujoco>
