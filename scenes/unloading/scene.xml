<mujoco model="unloading">
  <!-- Tube unloading (issue 6): a tube stands in one of the four slots of a rack on the right of
       the table; the right hand pulls it out, hands it to the left, which sets it on the marked
       spot on the left. Same table, lighting and robot conventions as can_sorting: the robot is
       attached at the world origin facing +x. Positions here are world coordinates (task.toml
       uses the same numbers). -->
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"/>
  <visual>
    <global offwidth="1280" offheight="960"/>
    <quality shadowsize="0" offsamples="0"/>
    <headlight ambient="0.45 0.45 0.45" diffuse="0.5 0.5 0.5" specular="0.1 0.1 0.1"/>
  </visual>
  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.78 0.84 0.9" rgb2="0.36 0.42 0.5" width="256" height="256"/>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.82 0.84 0.86" rgb2="0.74 0.76 0.79" width="256" height="256"/>
    <material name="floor" texture="grid" texrepeat="6 6" reflectance="0"/>
    <material name="wood" rgba="0.62 0.47 0.33 1"/>
    <material name="rack" rgba="0.2 0.35 0.75 1"/>
    <material name="tube" rgba="0.85 0.88 0.92 1"/>
    <material name="cap" rgba="0.9 0.45 0.1 1"/>
    <material name="spot" rgba="0.95 0.8 0.1 1"/>
  </asset>
  <!-- where the work is for a robot (studio/sim.py): the table top is 0.88 m up, and a robot's
       shoulders stand 0.40-0.52 m above it (the band the scripted operators were made in); a
       taller robot gets the table (and all on it) raised, a shorter one lowered -->
  <custom>
    <numeric name="studio_work" data="0.88 0.40 0.52"/>
  </custom>
  <worldbody>
    <light name="key" pos="0.6 -0.8 2.6" dir="-0.2 0.3 -1" diffuse="0.6 0.6 0.6" castshadow="false"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="floor" contype="1" conaffinity="3"/>
    <body name="table" pos="0.62 0 0">
      <geom name="table_top" type="box" pos="0 0 0.86" size="0.32 0.6 0.02" material="wood" contype="1" conaffinity="3" friction="1 0.01 0.001"/>
      <geom type="box" pos="0.28 0.55 0.42" size="0.025 0.025 0.42" material="wood" contype="0" conaffinity="0"/>
      <geom type="box" pos="0.28 -0.55 0.42" size="0.025 0.025 0.42" material="wood" contype="0" conaffinity="0"/>
      <geom type="box" pos="-0.28 0.55 0.42" size="0.025 0.025 0.42" material="wood" contype="0" conaffinity="0"/>
      <geom type="box" pos="-0.28 -0.55 0.42" size="0.025 0.025 0.42" material="wood" contype="0" conaffinity="0"/>
    </body>
    <!-- The rack: four slots in a row along x, 4.4 x 3.8 cm inside, 7 cm deep (tubes stand on its
         6 mm floor and stick out 8.6 cm above its top at z 0.95). Its origin is on the table. -->
    <body name="rack" pos="0.45 -0.16 0.88">
      <geom type="box" pos="0 0 0.003" size="0.103 0.025 0.003" material="rack" contype="1" conaffinity="3"/>
      <geom type="box" pos="0 0.022 0.035" size="0.103 0.003 0.035" material="rack" contype="1" conaffinity="3"/>
      <geom type="box" pos="0 -0.022 0.035" size="0.103 0.003 0.035" material="rack" contype="1" conaffinity="3"/>
      <geom type="box" pos="-0.1 0 0.035" size="0.003 0.025 0.035" material="rack" contype="1" conaffinity="3"/>
      <geom type="box" pos="-0.05 0 0.035" size="0.003 0.025 0.035" material="rack" contype="1" conaffinity="3"/>
      <geom type="box" pos="0.0 0 0.035" size="0.003 0.025 0.035" material="rack" contype="1" conaffinity="3"/>
      <geom type="box" pos="0.05 0 0.035" size="0.003 0.025 0.035" material="rack" contype="1" conaffinity="3"/>
      <geom type="box" pos="0.1 0 0.035" size="0.003 0.025 0.035" material="rack" contype="1" conaffinity="3"/>
    </body>
    <!-- The placement spot on the left of the table: a marked disc (no collision). -->
    <body name="spot" pos="0.42 0.22 0.88">
      <geom name="spot_mark" type="cylinder" pos="0 0 0.0005" size="0.035 0.0005" material="spot" contype="0" conaffinity="0"/>
    </body>
    <!-- Four tubes, 3 cm across and 15 cm long, 50 g: the task brings one at a time into a slot
         (task.toml); the others stand in a row on the floor behind the robot, out of view.
         Without a task, they all wait there. -->
    <body name="tube_0" pos="-0.55 -0.24 0.08">
      <freejoint name="tube_0_free"/>
      <geom name="tube_0" type="cylinder" size="0.015 0.075" material="tube" mass="0.05" friction="1.2 0.01 0.001" contype="1" conaffinity="3"/>
      <geom name="tube_0_cap" type="cylinder" pos="0 0 0.068" size="0.0155 0.008" material="cap" contype="0" conaffinity="0" mass="0.001"/>
    </body>
    <body name="tube_1" pos="-0.55 -0.08 0.08">
      <freejoint name="tube_1_free"/>
      <geom name="tube_1" type="cylinder" size="0.015 0.075" material="tube" mass="0.05" friction="1.2 0.01 0.001" contype="1" conaffinity="3"/>
      <geom name="tube_1_cap" type="cylinder" pos="0 0 0.068" size="0.0155 0.008" material="cap" contype="0" conaffinity="0" mass="0.001"/>
    </body>
    <body name="tube_2" pos="-0.55 0.08 0.08">
      <freejoint name="tube_2_free"/>
      <geom name="tube_2" type="cylinder" size="0.015 0.075" material="tube" mass="0.05" friction="1.2 0.01 0.001" contype="1" conaffinity="3"/>
      <geom name="tube_2_cap" type="cylinder" pos="0 0 0.068" size="0.0155 0.008" material="cap" contype="0" conaffinity="0" mass="0.001"/>
    </body>
    <body name="tube_3" pos="-0.55 0.24 0.08">
      <freejoint name="tube_3_free"/>
      <geom name="tube_3" type="cylinder" size="0.015 0.075" material="tube" mass="0.05" friction="1.2 0.01 0.001" contype="1" conaffinity="3"/>
      <geom name="tube_3_cap" type="cylinder" pos="0 0 0.068" size="0.0155 0.008" material="cap" contype="0" conaffinity="0" mass="0.001"/>
    </body>
  </worldbody>
</mujoco>
