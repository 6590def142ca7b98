<mujoco model="can_insertion">
  <!-- Can insertion (the paper's second task): six small cans, a holder with six slots.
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
    <material name="holder" rgba="0.25 0.3 0.38 1"/>
    <material name="can" rgba="0.85 0.55 0.12 1"/>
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
      <!-- the holder: a 1 cm base and 4 cm walls around six square slots, 7.6 cm inside (2 rows of
           3, pitch 8.6 cm); each slot_k body sits at the centre of its slot's floor (task.toml) -->
      <body name="holder" pos="-0.04 0 0.88">
        <geom type="box" pos="0 0 0.005" size="0.091 0.134 0.005" material="holder" contype="1" conaffinity="3"/>
        <geom type="box" pos="-0.086 0 0.03" size="0.005 0.134 0.02" material="holder" contype="1" conaffinity="3"/>
        <geom type="box" pos="0 0 0.03" size="0.005 0.134 0.02" material="holder" contype="1" conaffinity="3"/>
        <geom type="box" pos="0.086 0 0.03" size="0.005 0.134 0.02" material="holder" contype="1" conaffinity="3"/>
        <geom type="box" pos="0 -0.129 0.03" size="0.091 0.005 0.02" material="holder" contype="1" conaffinity="3"/>
        <geom type="box" pos="0 -0.043 0.03" size="0.091 0.005 0.02" material="holder" contype="1" conaffinity="3"/>
        <geom type="box" pos="0 0.043 0.03" size="0.091 0.005 0.02" material="holder" contype="1" conaffinity="3"/>
        <geom type="box" pos="0 0.129 0.03" size="0.091 0.005 0.02" material="holder" contype="1" conaffinity="3"/>
        <body name="slot_0" pos="0.043 0.086 0.01"><site name="slot_0" size="0.006" rgba="0.9 0.8 0.2 1"/></body>
        <body name="slot_1" pos="0.043 0 0.01"><site name="slot_1" size="0.006" rgba="0.9 0.8 0.2 1"/></body>
        <body name="slot_2" pos="0.043 -0.086 0.01"><site name="slot_2" size="0.006" rgba="0.9 0.8 0.2 1"/></body>
        <body name="slot_3" pos="-0.043 0.086 0.01"><site name="slot_3" size="0.006" rgba="0.9 0.8 0.2 1"/></body>
        <body name="slot_4" pos="-0.043 0 0.01"><site name="slot_4" size="0.006" rgba="0.9 0.8 0.2 1"/></body>
        <body name="slot_5" pos="-0.043 -0.086 0.01"><site name="slot_5" size="0.006" rgba="0.9 0.8 0.2 1"/></body>
      </body>
    </body>
    <!-- Six slim cans, 5.6 cm across and 14 cm tall, 60 g: light enough for a thumb-index pinch. The task
         brings them onto the table one at a time (task.toml); the others wait on the floor
         behind the robot, out of its camera's view. Without a task, one stands on the table. -->
    <body name="can_0" pos="0.41 0 0.95">
      <freejoint name="can_0_free"/>
      <geom name="can_0" type="cylinder" size="0.028 0.07" material="can" mass="0.06" friction="1.5 0.05 0.001" condim="4" contype="1" conaffinity="3"/>
    </body>
    <body name="can_1" pos="-0.55 -0.20 0.071">
      <freejoint name="can_1_free"/>
      <geom name="can_1" type="cylinder" size="0.028 0.07" material="can" mass="0.06" friction="1.5 0.05 0.001" condim="4" contype="1" conaffinity="3"/>
    </body>
    <body name="can_2" pos="-0.55 -0.08 0.071">
      <freejoint name="can_2_free"/>
      <geom name="can_2" type="cylinder" size="0.028 0.07" material="can" mass="0.06" friction="1.5 0.05 0.001" condim="4" contype="1" conaffinity="3"/>
    </body>
    <body name="can_3" pos="-0.55 0.04 0.071">
      <freejoint name="can_3_free"/>
      <geom name="can_3" type="cylinder" size="0.028 0.07" material="can" mass="0.06" friction="1.5 0.05 0.001" condim="4" contype="1" conaffinity="3"/>
    </body>
    <body name="can_4" pos="-0.55 0.16 0.071">
      <freejoint name="can_4_free"/>
      <geom name="can_4" type="cylinder" size="0.028 0.07" material="can" mass="0.06" friction="1.5 0.05 0.001" condim="4" contype="1" conaffinity="3"/>
    </body>
    <body name="can_5" pos="-0.55 0.28 0.071">
      <freejoint name="can_5_free"/>
      <geom name="can_5" type="cylinder" size="0.028 0.07" material="can" mass="0.06" friction="1.5 0.05 0.001" condim="4" contype="1" conaffinity="3"/>
    </body>
  </worldbody>
</mujoco>
