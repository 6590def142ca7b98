<mujoco model="handover">
  <!-- Two robots across a narrow table, handing over a can (the paper's two-operator setup:
       an H1 and a GR-1 in one room). The first robot (robots.toml) stands at the world origin
       facing +x, the second across the table facing it. -->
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
    <material name="mark" rgba="0.95 0.8 0.1 1"/>
  </asset>
  <!-- where the work is (studio/sim.py): as in can sorting, the table (and the can) rise or sink
       for the first robot's shoulders -->
  <custom>
    <numeric name="studio_work" data="0.88 0.40 0.52"/>
  </custom>
  <worldbody>
    <light name="key" pos="0.55 -0.8 2.6" dir="0 0.3 -1" diffuse="0.6 0.6 0.6" castshadow="false"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="floor" contype="1" conaffinity="3"/>
    <body name="table" pos="0.55 0 0">
      <geom name="table_top" type="box" pos="0 0 0.86" size="0.2 0.5 0.02" material="wood" contype="1" conaffinity="3" friction="1 0.01 0.001"/>
      <geom type="box" pos="0.17 0.45 0.42" size="0.025 0.025 0.42" material="wood" contype="0" conaffinity="0"/>
      <geom type="box" pos="0.17 -0.45 0.42" size="0.025 0.025 0.42" material="wood" contype="0" conaffinity="0"/>
      <geom type="box" pos="-0.17 0.45 0.42" size="0.025 0.025 0.42" material="wood" contype="0" conaffinity="0"/>
      <geom type="box" pos="-0.17 -0.45 0.42" size="0.025 0.025 0.42" material="wood" contype="0" conaffinity="0"/>
    </body>
    <!-- where the second robot sets the can down: a marked disc on its side (no collision) -->
    <body name="mark" pos="0.68 0.10 0.88">
      <geom name="mark" type="cylinder" pos="0 0 0.0005" size="0.04 0.0005" material="mark" contype="0" conaffinity="0"/>
    </body>
    <!-- the can starts on the first robot's side, a little to its left -->
    <body name="can_red_0" pos="0.44 0.12 0.94">
      <freejoint name="can_red_0_free"/>
      <geom name="can_red_0" type="cylinder" size="0.028 0.058" rgba="0.82 0.12 0.1 1" mass="0.12" friction="1.2 0.01 0.001" contype="1" conaffinity="3"/>
    </body>
  </worldbody>
</mujoco>
