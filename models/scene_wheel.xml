<!-- sleigh_wheel.xml with lights and cameras, for rendering (sleigh_mj.knives.NativeModel with
scene=True). -->
<mujoco model="sleigh wheel scene">
  <include file="sleigh_wheel.xml"/>
  <include file="parts/view.xml"/>
</mujoco>
