<mujoco model="can_sorting">
  <!-- Table-top can sorting (the paper's first task): red and green cans, two bins.
       The robot is attached at the world origin facing +x; the table stands in front of it. -->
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
    <material name="bin_blue" rgba="0.2 0.35 0.75 1"/>
    <material name="bin_grey" rgba="0.35 0.37 0.4 1"/>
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
      <!-- two open bins, 26 cm square and 12 cm deep (a can lying on a can stays in): left (+y)
           for red cans, right (-y) for green ones (task.toml) -->
      <body name="bin_left" pos="0.02 0.42 0.88">
        <geom type="box" pos="0 0 0.004" size="0.13 0.13 0.004" material="bin_blue" contype="1" conaffinity="3"/>
        <geom type="box" pos="0.127 0 0.06" size="0.004 0.13 0.06" material="bin_blue" contype="1" conaffinity="3"/>
        <geom type="box" pos="-0.127 0 0.06" size="0.004 0.13 0.06" material="bin_blue" contype="1" conaffinity="3"/>
        <geom type="box" pos="0 0.127 0.06" size="0.13 0.004 0.06" material="bin_blue" contype="1" conaffinity="3"/>
        <geom type="box" pos="0 -0.127 0.06" size="0.13 0.004 0.06" material="bin_blue" contype="1" conaffinity="3"/>
        <site name="bin_left_center" pos="0 0 0.01" size="0.01" rgba="0 0 0 0"/>
      </body>
      <body name="bin_right" pos="0.02 -0.42 0.88">
        <geom type="box" pos="0 0 0.004" size="0.13 0.13 0.004" material="bin_grey" contype="1" conaffinity="3"/>
        <geom type="box" pos="0.127 0 0.06" size="0.004 0.13 0.06" material="bin_grey" contype="1" conaffinity="3"/>
        <geom type="box" pos="-0.127 0 0.06" size="0.004 0.13 0.06" material="bin_grey" contype="1" conaffinity="3"/>
        <geom type="box" pos="0 0.127 0.06" size="0.13 0.004 0.06" material="bin_grey" contype="1" conaffinity="3"/>
        <geom type="box" pos="0 -0.127 0.06" size="0.13 0.004 0.06" material="bin_grey" contype="1" conaffinity="3"/>
        <site name="bin_right_center" pos="0 0 0.01" size="0.01" rgba="0 0 0 0"/>
      </body>
    </body>
    <!-- Ten cans, 5.6 cm across: the task brings them onto the table one at a time (task.toml);
         the others wait in a row on the floor behind the robot, out of its camera's view.
         Without a task, one of each colour stands on the table. -->
    <body name="can_red_0" pos="0.50 0.10 0.94">
      <freejoint name="can_red_0_free"/>
      <geom name="can_red_0" type="cylinder" size="0.028 0.058" rgba="0.82 0.12 0.1 1" mass="0.12" friction="1.2 0.01 0.001" contype="1" conaffinity="3"/>
    </body>
    <body name="can_red_1" pos="-0.55 -0.16 0.06">
      <freejoint name="can_red_1_free"/>
      <geom name="can_red_1" type="cylinder" size="0.028 0.058" rgba="0.82 0.12 0.1 1" mass="0.12" friction="1.2 0.01 0.001" contype="1" conaffinity="3"/>
    </body>
    <body name="can_red_2" pos="-0.55 0.00 0.06">
      <freejoint name="can_red_2_free"/>
      <geom name="can_red_2" type="cylinder" size="0.028 0.058" rgba="0.82 0.12 0.1 1" mass="0.12" friction="1.2 0.01 0.001" contype="1" conaffinity="3"/>
    </body>
    <body name="can_red_3" pos="-0.55 0.16 0.06">
      <freejoint name="can_red_3_free"/>
      <geom name="can_red_3" type="cylinder" size="0.028 0.058" rgba="0.82 0.12 0.1 1" mass="0.12" friction="1.2 0.01 0.001" contype="1" conaffinity="3"/>
    </body>
    <body name="can_red_4" pos="-0.55 0.32 0.06">
      <freejoint name="can_red_4_free"/>
      <geom name="can_red_4" type="cylinder" size="0.028 0.058" rgba="0.82 0.12 0.1 1" mass="0.12" friction="1.2 0.01 0.001" contype="1" conaffinity="3"/>
    </body>
    <body name="can_green_0" pos="0.50 -0.10 0.94">
      <freejoint name="can_green_0_free"/>
      <geom name="can_green_0" type="cylinder" size="0.028 0.058" rgba="0.15 0.65 0.2 1" mass="0.12" friction="1.2 0.01 0.001" contype="1" conaffinity="3"/>
    </body>
    <body name="can_green_1" pos="-0.63 -0.16 0.06">
      <freejoint name="can_green_1_free"/>
      <geom name="can_green_1" type="cylinder" size="0.028 0.058" rgba="0.15 0.65 0.2 1" mass="0.12" friction="1.2 0.01 0.001" contype="1" conaffinity="3"/>
    </body>
    <body name="can_green_2" pos="-0.63 0.00 0.06">
      <freejoint name="can_green_2_free"/>
      <geom name="can_green_2" type="cylinder" size="0.028 0.058" rgba="0.15 0.65 0.2 1" mass="0.12" friction="1.2 0.01 0.001" contype="1" conaffinity="3"/>
    </body>
    <body name="can_green_3" pos="-0.63 0.16 0.06">
      <freejoint name="can_green_3_free"/>
      <geom name="can_green_3" type="cylinder" size="0.028 0.058" rgba="0.15 0.65 0.2 1" mass="0.12" friction="1.2 0.01 0.001" contype="1" conaffinity="3"/>
    </body>
    <body name="can_green_4" pos="-0.63 0.32 0.06">
      <freejoint name="can_green_4_free"/>
      <geom name="can_green_4" type="cylinder" size="0.028 0.058" rgba="0.15 0.65 0.2 1" mass="0.12" friction="1.2 0.01 0.001" contype="1" conaffinity="3"/>
    </body>
  </worldbody>
</mujoco>
