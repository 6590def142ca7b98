<mujoco model="folding">
  <!-- Towel folding (the paper's third task): a small towel, a MuJoCo 2-D flex (cloth), lies flat
       on the table in front of the robot. The robot is attached at the world origin facing +x. -->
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
      <geom name="table_top" type="box" pos="0 0 0.86" size="0.32 0.6 0.02" material="wood" contype="1" conaffinity="3" friction="0.3 0.005 0.0001"/>
      <geom type="box" pos="0.28 0.55 0.42" size="0.025 0.025 0.42" material="wood" contype="0" conaffinity="0"/>
      <geom type="box" pos="0.28 -0.55 0.42" size="0.025 0.025 0.42" material="wood" contype="0" conaffinity="0"/>
      <geom type="box" pos="-0.28 0.55 0.42" size="0.025 0.025 0.42" material="wood" contype="0" conaffinity="0"/>
      <geom type="box" pos="-0.28 -0.55 0.42" size="0.025 0.025 0.42" material="wood" contype="0" conaffinity="0"/>
    </body>
    <!-- The towel: 9 x 10 vertices 3 cm apart (24 x 27 cm, centred on pos; y fastest, as a
         flexcomp grid numbers them), listed with its triangles, since a grid's diagonals all run
         one way: a corner then lies on its quad's diagonal on one side and is the tip of a lone
         triangle (a dog-ear that folds over on its own) on the other, so the two far corners
         bunch differently in a pinch. Here the diagonals radiate from the centre: each quadrant's
         run toward its corner, so every corner lies on a diagonal and the left half mirrors the
         right (the middle column of quads goes with the right half). -->
    <flexcomp name="towel" type="direct" dim="2" pos="0.46 0 0.886" radius="0.006" mass="0.15" rgba="0.2 0.55 0.8 1"
              point="-0.12 -0.135 0  -0.12 -0.105 0  -0.12 -0.075 0  -0.12 -0.045 0  -0.12 -0.015 0  -0.12 0.015 0  -0.12 0.045 0  -0.12 0.075 0  -0.12 0.105 0  -0.12 0.135 0  -0.09 -0.135 0  -0.09 -0.105 0  -0.09 -0.075 0  -0.09 -0.045 0  -0.09 -0.015 0  -0.09 0.015 0  -0.09 0.045 0  -0.09 0.075 0  -0.09 0.105 0  -0.09 0.135 0  -0.06 -0.135 0  -0.06 -0.105 0  -0.06 -0.075 0  -0.06 -0.045 0  -0.06 -0.015 0  -0.06 0.015 0  -0.06 0.045 0  -0.06 0.075 0  -0.06 0.105 0  -0.06 0.135 0  -0.03 -0.135 0  -0.03 -0.105 0  -0.03 -0.075 0  -0.03 -0.045 0  -0.03 -0.015 0  -0.03 0.015 0  -0.03 0.045 0  -0.03 0.075 0  -0.03 0.105 0  -0.03 0.135 0  0 -0.135 0  0 -0.105 0  0 -0.075 0  0 -0.045 0  0 -0.015 0  0 0.015 0  0 0.045 0  0 0.075 0  0 0.105 0  0 0.135 0  0.03 -0.135 0  0.03 -0.105 0  0.03 -0.075 0  0.03 -0.045 0  0.03 -0.015 0  0.03 0.015 0  0.03 0.045 0  0.03 0.075 0  0.03 0.105 0  0.03 0.135 0  0.06 -0.135 0  0.06 -0.105 0  0.06 -0.075 0  0.06 -0.045 0  0.06 -0.015 0  0.06 0.015 0  0.06 0.045 0  0.06 0.075 0  0.06 0.105 0  0.06 0.135 0  0.09 -0.135 0  0.09 -0.105 0  0.09 -0.075 0  0.09 -0.045 0  0.09 -0.015 0  0.09 0.015 0  0.09 0.045 0  0.09 0.075 0  0.09 0.105 0  0.09 0.135 0  0.12 -0.135 0  0.12 -0.105 0  0.12 -0.075 0  0.12 -0.045 0  0.12 -0.015 0  0.12 0.015 0  0.12 0.045 0  0.12 0.075 0  0.12 0.105 0  0.12 0.135 0"
              element="0 10 11  0 11 1  1 11 12  1 12 2  2 12 13  2 13 3  3 13 14  3 14 4  4 14 15  4 15 5  5 15 6  15 16 6  6 16 7  16 17 7  7 17 8  17 18 8  8 18 9  18 19 9  10 20 21  10 21 11  11 21 22  11 22 12  12 22 23  12 23 13  13 23 24  13 24 14  14 24 25  14 25 15  15 25 16  25 26 16  16 26 17  26 27 17  17 27 18  27 28 18  18 28 19  28 29 19  20 30 31  20 31 21  21 31 32  21 32 22  22 32 33  22 33 23  23 33 34  23 34 24  24 34 35  24 35 25  25 35 26  35 36 26  26 36 27  36 37 27  27 37 28  37 38 28  28 38 29  38 39 29  30 40 41  30 41 31  31 41 42  31 42 32  32 42 43  32 43 33  33 43 44  33 44 34  34 44 45  34 45 35  35 45 36  45 46 36  36 46 37  46 47 37  37 47 38  47 48 38  38 48 39  48 49 39  40 50 41  50 51 41  41 51 42  51 52 42  42 52 43  52 53 43  43 53 44  53 54 44  44 54 45  54 55 45  45 55 56  45 56 46  46 56 57  46 57 47  47 57 58  47 58 48  48 58 59  48 59 49  50 60 51  60 61 51  51 61 52  61 62 52  52 62 53  62 63 53  53 63 54  63 64 54  54 64 55  64 65 55  55 65 66  55 66 56  56 66 67  56 67 57  57 67 68  57 68 58  58 68 69  58 69 59  60 70 61  70 71 61  61 71 62  71 72 62  62 72 63  72 73 63  63 73 64  73 74 64  64 74 65  74 75 65  65 75 76  65 76 66  66 76 77  66 77 67  67 77 78  67 78 68  68 78 79  68 79 69  70 80 71  80 81 71  71 81 72  81 82 72  72 82 73  82 83 73  73 83 74  83 84 74  74 84 75  84 85 75  75 85 86  75 86 76  76 86 87  76 87 77  77 87 88  77 88 78  78 88 89  78 89 79">
      <contact condim="3" solref="0.003 1" selfcollide="none" friction="0.3 0.005 0.0001" contype="1" conaffinity="3"/>
      <edge equality="true" damping="0.002"/>
    </flexcomp>
  </worldbody>
</mujoco>
