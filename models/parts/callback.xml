<!-- What sleigh_mj's compiled control callback reads and drives (sleigh.xml,
sleigh_damper.xml): its constants, its scratch and the actuator `drive`. -->
<mujoco>
  <!-- scratch for the constraint solve (12*nv doubles) -->
  <size nuserdata="48"/>

  <custom>
    <!-- read by the compiled constraint; layout in sleigh_mj/fullbody.py (_C_*) -->
    <numeric name="sleigh_constraint" size="12"/>
  </custom>

  <actuator>
    <!-- force on the internal mass along eta that prescribes eta = eps*sin(tau) -->
    <motor name="drive" joint="eta"/>
  </actuator>
</mujoco>
