<!-- The floor (scene.xml, scene_native.xml, and sleigh_skate.xml and sleigh_wheel.xml, whose
knife touches it through an explicit <pair>): a plane with no collisions of its own. -->
<mujoco>
  <asset>
    <texture type="2d" name="groundplane" builtin="checker" mark="edge" rgb1="0.2 0.3 0.4"
      rgb2="0.1 0.2 0.3" markrgb="0.8 0.8 0.8" width="300" height="300"/>
    <material name="groundplane" texture="groundplane" texuniform="true" texrepeat="1 1"
      reflectance="0.1"/>
  </asset>

  <worldbody>
    <geom name="floor" size="0 0 0.05" type="plane" material="groundplane" contype="0"
      conaffinity="0"/>
  </worldbody>
</mujoco>
