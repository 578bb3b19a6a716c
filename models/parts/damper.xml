<!-- The knife edge as a lateral damper at R (sleigh_damper.xml, sleigh_native.xml): a
velocity actuator across the knife, integrated by implicit, which treats it, the joint
damping and the bias forces implicitly; no gravity, no contacts. -->
<mujoco>
  <!-- timestep = 2*pi/1600: 1600 implicit steps per period of the drive -->
  <option timestep="0.003926990816987241" integrator="implicit" gravity="0 0 0">
    <flag contact="disable"/>
  </option>

  <actuator>
    <!-- the knife edge: force -k*v_lat along the platform's eta axis at R -->
    <velocity name="knife" site="knife" gear="0 1 0 0 0 0" kv="1000"/>
  </actuator>
</mujoco>
