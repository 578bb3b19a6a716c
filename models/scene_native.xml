<!-- sleigh_native.xml with lights and cameras, for rendering (sleigh_mj.knives.NativeModel with
scene=True). -->
<mujoco model="sleigh native scene">
  <include file="sleigh_native.xml"/>
  <include file="parts/view.xml"/>
  <include file="parts/floor.xml"/>
</mujoco>
