<mujoco model="h1_neck">
  <!-- The paper's 2-DoF active neck for the H1 (yaw, then pitch) carrying a ZED Mini-sized
       stereo camera (63 mm baseline), on top of the head. Authored for studio: attached to
       torso_link by robots/h1_inspire/import.toml. -->
  <compiler angle="radian"/>
  <worldbody>
    <body name="neck_yaw_link" pos="0.07 0 0.752">
      <joint name="neck_yaw_joint" type="hinge" axis="0 0 1" range="-1.4 1.4" armature="0.01" damping="0.5"/>
      <geom type="cylinder" pos="0 0 0.008" size="0.025 0.008" mass="0.15" rgba="0.2 0.2 0.22 1" contype="0" conaffinity="0" group="1"/>
      <body name="neck_pitch_link" pos="0 0 0.03">
        <joint name="neck_pitch_joint" type="hinge" axis="0 1 0" range="-0.7 1.3" armature="0.01" damping="0.5"/>
        <geom type="box" pos="0 0.03 0" size="0.012 0.004 0.018" mass="0.03" rgba="0.2 0.2 0.22 1" contype="0" conaffinity="0" group="1"/>
        <geom type="box" pos="0 -0.03 0" size="0.012 0.004 0.018" mass="0.03" rgba="0.2 0.2 0.22 1" contype="0" conaffinity="0" group="1"/>
        <geom type="box" pos="0.06 0 0.028" size="0.0135 0.062 0.015" mass="0.06" rgba="0.08 0.08 0.09 1" contype="0" conaffinity="0" group="1"/>
        <geom type="cylinder" pos="0.0745 0.0315 0.028" quat="0.7071068 0 0.7071068 0" size="0.008 0.002" rgba="0.15 0.3 0.55 1" contype="0" conaffinity="0" group="1" mass="0.002"/>
        <geom type="cylinder" pos="0.0745 -0.0315 0.028" quat="0.7071068 0 0.7071068 0" size="0.008 0.002" rgba="0.15 0.3 0.55 1" contype="0" conaffinity="0" group="1" mass="0.002"/>
        <site name="head_camera" pos="0.077 0 0.028" size="0.008" group="4"/>
      </body>
    </body>
  </worldbody>
</mujoco>
