<!-- The Scotch yoke's pin in its slot and the crank's servo (sleigh_native.xml,
sleigh_skate.xml, sleigh_wheel.xml; the bodies are in yoked_mass.xml). -->
<mujoco>
  <equality>
    <connect name="yoke" class="sleigh" site1="follower_pin" site2="crank_pin"/>
  </equality>

  <actuator>
    <!-- the crank's servo: angle held to the integral of ctrl (Omega = 1), natural frequency
         200: kp = 0.1*200^2 ... -->
    <intvelocity name="crank" joint="theta" kp="4000" actrange="-1e9 1e9"/>
    <!-- ... damped critically about the commanded speed: kv = 2*0.1*200 -->
    <velocity name="crank_damper" joint="theta" kv="40"/>
  </actuator>
</mujoco>
