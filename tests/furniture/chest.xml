<!-- A one-drawer chest written for the tests as MuJoCo's own file (MJCF), the twin of chest.urdf: a carcass, a
     drawer on a slide (`slide`), a round bar (`pull`) on the drawer. Its world frame is the middle of its front
     at floor level, the front facing -x, z up. -->
<mujoco model="chest">
  <asset>
    <material name="wood" rgba="0.6 0.45 0.3 1"/>
    <material name="steel" rgba="0.7 0.7 0.72 1"/>
  </asset>
  <worldbody>
    <body name="carcass">
      <geom type="box" pos="0.27 0 0.52" size="0.25 0.3 0.52" material="wood"/>
      <body name="drawer" pos="0 0 0.95">
        <joint name="slide" type="slide" axis="-1 0 0" range="0 0.35"/>
        <inertial pos="0.01 0 0" mass="2" diaginertia="0.05 0.05 0.05"/>
        <geom type="box" pos="0.01 0 0" size="0.01 0.28 0.08" material="wood"/>
        <geom type="box" pos="-0.015 0.068 0" size="0.015 0.006 0.006" material="steel" contype="0" conaffinity="0"/>
        <geom type="box" pos="-0.015 -0.068 0" size="0.015 0.006 0.006" material="steel" contype="0" conaffinity="0"/>
        <body name="pull" pos="-0.036 0 0" euler="0 0 3.14159">
          <inertial pos="0 0 0" mass="0.2" diaginertia="0.001 0.001 0.001"/>
          <geom type="cylinder" size="0.006 0.08" euler="1.5708 0 0" material="steel"/>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
