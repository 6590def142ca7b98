<mujoco model="folding">
  <!-- Towel folding (the paper's third task): a hand towel, a MuJoCo 2-D flex (cloth), lies flat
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
       shoulders stand 0.40-0.42 m above it (the low end of the band the scripted operators were
       made in, 0.40-0.52: a towel's far corners are farther out than a can, and an arm reaches
       farther forward the less it must reach down; the real H1, 0.59 m, gets the table 17 cm
       higher, the stand-in 8 cm); a taller robot gets the table (and all on it) raised, a
       shorter one lowered -->
  <custom>
    <numeric name="studio_work" data="0.88 0.40 0.42"/>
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
    <!-- The towel: 9 x 12 vertices 3.5 cm apart (28 x 38.5 cm, centred on pos; y fastest, as a
         flexcomp grid numbers them), listed with its triangles, since a grid's diagonals all run
         one way: a corner then lies on its quad's diagonal on one side and is the tip of a lone
         triangle (a dog-ear that folds over on its own) on the other, so the two far corners
         bunch differently in a pinch. Here the diagonals radiate from the centre: each quadrant's
         run toward its corner, so every corner lies on a diagonal and the left half mirrors the
         right (the middle column of quads goes with the right half). A hand towel's size, not the
         small 24 x 27 cm one before it: folded once it is 14 cm deep, so the second fold turns a
         7 cm flap, and its corners lie 19 cm out to each side, where the H1's hands reach both
         the near and the far ones. 150 g; friction 0.5 (cotton on wood; it was 0.3, and a towel
         that slid under 0.44 N followed any hand near it). -->
    <flexcomp name="towel" type="direct" dim="2" pos="0.48 0 0.886" radius="0.006" mass="0.15" rgba="0.2 0.55 0.8 1"
              point="-0.14 -0.1925 0  -0.14 -0.1575 0  -0.14 -0.1225 0  -0.14 -0.0875 0  -0.14 -0.0525 0  -0.14 -0.0175 0  -0.14 0.0175 0  -0.14 0.0525 0  -0.14 0.0875 0  -0.14 0.1225 0  -0.14 0.1575 0  -0.14 0.1925 0  -0.105 -0.1925 0  -0.105 -0.1575 0  -0.105 -0.1225 0  -0.105 -0.0875 0  -0.105 -0.0525 0  -0.105 -0.0175 0  -0.105 0.0175 0  -0.105 0.0525 0  -0.105 0.0875 0  -0.105 0.1225 0  -0.105 0.1575 0  -0.105 0.1925 0  -0.07 -0.1925 0  -0.07 -0.1575 0  -0.07 -0.1225 0  -0.07 -0.0875 0  -0.07 -0.0525 0  -0.07 -0.0175 0  -0.07 0.0175 0  -0.07 0.0525 0  -0.07 0.0875 0  -0.07 0.1225 0  -0.07 0.1575 0  -0.07 0.1925 0  -0.035 -0.1925 0  -0.035 -0.1575 0  -0.035 -0.1225 0  -0.035 -0.0875 0  -0.035 -0.0525 0  -0.035 -0.0175 0  -0.035 0.0175 0  -0.035 0.0525 0  -0.035 0.0875 0  -0.035 0.1225 0  -0.035 0.1575 0  -0.035 0.1925 0  0 -0.1925 0  0 -0.1575 0  0 -0.1225 0  0 -0.0875 0  0 -0.0525 0  0 -0.0175 0  0 0.0175 0  0 0.0525 0  0 0.0875 0  0 0.1225 0  0 0.1575 0  0 0.1925 0  0.035 -0.1925 0  0.035 -0.1575 0  0.035 -0.1225 0  0.035 -0.0875 0  0.035 -0.0525 0  0.035 -0.0175 0  0.035 0.0175 0  0.035 0.0525 0  0.035 0.0875 0  0.035 0.1225 0  0.035 0.1575 0  0.035 0.1925 0  0.07 -0.1925 0  0.07 -0.1575 0  0.07 -0.1225 0  0.07 -0.0875 0  0.07 -0.0525 0  0.07 -0.0175 0  0.07 0.0175 0  0.07 0.0525 0  0.07 0.0875 0  0.07 0.1225 0  0.07 0.1575 0  0.07 0.1925 0  0.105 -0.1925 0  0.105 -0.1575 0  0.105 -0.1225 0  0.105 -0.0875 0  0.105 -0.0525 0  0.105 -0.0175 0  0.105 0.0175 0  0.105 0.0525 0  0.105 0.0875 0  0.105 0.1225 0  0.105 0.1575 0  0.105 0.1925 0  0.14 -0.1925 0  0.14 -0.1575 0  0.14 -0.1225 0  0.14 -0.0875 0  0.14 -0.0525 0  0.14 -0.0175 0  0.14 0.0175 0  0.14 0.0525 0  0.14 0.0875 0  0.14 0.1225 0  0.14 0.1575 0  0.14 0.1925 0"
              element="0 12 13  0 13 1  1 13 14  1 14 2  2 14 15  2 15 3  3 15 16  3 16 4  4 16 17  4 17 5  5 17 18  5 18 6  6 18 7  18 19 7  7 19 8  19 20 8  8 20 9  20 21 9  9 21 10  21 22 10  10 22 11  22 23 11  12 24 25  12 25 13  13 25 26  13 26 14  14 26 27  14 27 15  15 27 28  15 28 16  16 28 29  16 29 17  17 29 30  17 30 18  18 30 19  30 31 19  19 31 20  31 32 20  20 32 21  32 33 21  21 33 22  33 34 22  22 34 23  34 35 23  24 36 37  24 37 25  25 37 38  25 38 26  26 38 39  26 39 27  27 39 40  27 40 28  28 40 41  28 41 29  29 41 42  29 42 30  30 42 31  42 43 31  31 43 32  43 44 32  32 44 33  44 45 33  33 45 34  45 46 34  34 46 35  46 47 35  36 48 49  36 49 37  37 49 50  37 50 38  38 50 51  38 51 39  39 51 52  39 52 40  40 52 53  40 53 41  41 53 54  41 54 42  42 54 43  54 55 43  43 55 44  55 56 44  44 56 45  56 57 45  45 57 46  57 58 46  46 58 47  58 59 47  48 60 49  60 61 49  49 61 50  61 62 50  50 62 51  62 63 51  51 63 52  63 64 52  52 64 53  64 65 53  53 65 54  65 66 54  54 66 67  54 67 55  55 67 68  55 68 56  56 68 69  56 69 57  57 69 70  57 70 58  58 70 71  58 71 59  60 72 61  72 73 61  61 73 62  73 74 62  62 74 63  74 75 63  63 75 64  75 76 64  64 76 65  76 77 65  65 77 66  77 78 66  66 78 79  66 79 67  67 79 80  67 80 68  68 80 81  68 81 69  69 81 82  69 82 70  70 82 83  70 83 71  72 84 73  84 85 73  73 85 74  85 86 74  74 86 75  86 87 75  75 87 76  87 88 76  76 88 77  88 89 77  77 89 78  89 90 78  78 90 91  78 91 79  79 91 92  79 92 80  80 92 93  80 93 81  81 93 94  81 94 82  82 94 95  82 95 83  84 96 85  96 97 85  85 97 86  97 98 86  86 98 87  98 99 87  87 99 88  99 100 88  88 100 89  100 101 89  89 101 90  101 102 90  90 102 103  90 103 91  91 103 104  91 104 92  92 104 105  92 105 93  93 105 106  93 106 94  94 106 107  94 107 95">
      <contact condim="3" solref="0.003 1" selfcollide="none" friction="0.5 0.005 0.0001" contype="1" conaffinity="3"/>
      <edge equality="true" damping="0.002"/>
    </flexcomp>
  </worldbody>
</mujoco>
