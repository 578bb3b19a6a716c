<!-- sleigh_skate.xml with lights and cameras, for rendering (sleigh_mj.knives.NativeModel with
scene=True). -->
<mujoco model="sleigh skate scene">
  <include file="sleigh_skate.xml"/>
  <include file="parts/view.xml"/>
</mujoco>
