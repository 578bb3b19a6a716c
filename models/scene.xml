<!-- The sleigh on a floor, with lights and cameras, for rendering. -->
<mujoco model="sleigh scene">
  <include file="sleigh.xml"/>
  <include file="parts/view.xml"/>
  <include file="parts/floor.xml"/>
</mujoco>
