<!-- A wall cupboard written for the tests as MuJoCo's own file (MJCF): a carcass, a door on a hinge (`hinge`)
     at its left edge as the robot faces it, and a vertical bar (`grip`) near the free edge. Its root frame is
     the middle of its front at floor level, the front facing -x, z up. -->
<mujoco model="cupboard">
  <asset>
    <material name="oak" rgba="0.62 0.5 0.36 1"/>
    <material name="steel" rgba="0.72 0.72 0.74 1"/>
  </asset>
  <worldbody>
    <body name="carcass">
      <geom type="box" pos="0.2 0 1.0" size="0.18 0.3 0.4" material="oak"/>
      <body name="door" pos="0 0.29 1.0">
        <joint name="hinge" type="hinge" axis="0 0 -1" range="0 2.0"/>
        <inertial pos="0.01 -0.29 0" mass="3" diaginertia="0.2 0.2 0.1"/>
        <geom type="box" pos="0.01 -0.29 0" size="0.01 0.29 0.39" material="oak"/>
        <geom type="box" pos="-0.02 -0.52 0.07" size="0.02 0.006 0.006" material="steel" contype="0" conaffinity="0"/>
        <geom type="box" pos="-0.02 -0.52 -0.07" size="0.02 0.006 0.006" material="steel" contype="0" conaffinity="0"/>
        <body name="grip" pos="-0.046 -0.52 0">
          <inertial pos="0 0 0" mass="0.2" diaginertia="0.001 0.001 0.001"/>
          <geom type="cylinder" size="0.007 0.09" material="steel"/>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
