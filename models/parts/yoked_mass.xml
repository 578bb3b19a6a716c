<!-- The internal mass on its rail driven by the Scotch yoke (inside body `platform` of
sleigh_native.xml, sleigh_skate.xml, sleigh_wheel.xml): the rail, body `mass` with the pin
block `follower` sliding along xi on it, and body `crank` on hinge `theta` at (s, 0) with
its pin at radius eps; the equality and the servo are in yoke.xml. -->
<mujoco>
  <include file="rail.xml"/>
  <body name="mass" pos="3 0 0">
    <include file="particle.xml"/>
    <!-- mu - follower mass -->
    <inertial pos="0 0 0" mass="0.19999" diaginertia="1e-6 1e-6 1e-6"/>
    <!-- the yoke's slot: the pin block slides along xi on the mass; at xi = eps -->
    <body name="follower" pos="0.3 0 0">
      <joint name="follow" type="slide" axis="1 0 0"/>
      <inertial pos="0 0 0" mass="1e-5" diaginertia="1e-9 1e-9 1e-9"/>
      <site name="follower_pin"/>
    </body>
  </body>
  <body name="crank" pos="3 0 0">
    <joint name="theta" type="hinge" axis="0 0 1"/>
    <inertial pos="0 0 0" mass="1e-6" diaginertia="0.1 0.1 0.1"/>
    <!-- crank pin at radius eps -->
    <site name="crank_pin" pos="0.3 0 0"/>
    <geom name="crank_arm" class="crank" fromto="0 0 0.2 0.3 0 0.2" size="0.02"/>
  </body>
</mujoco>
