<!-- The rail of the internal mass, across the platform at xi = s (inside body `platform`). -->
<mujoco>
  <geom name="rail" class="rail" fromto="3 -0.4 0.1 3 0.4 0.1" size="0.015"/>
</mujoco>
