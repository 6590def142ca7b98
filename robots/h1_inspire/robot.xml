<mujoco model="h1_inspire">
  <!-- imported by `studio robots import` from h1_inspire.urdf: see NOTICE.md and import.toml -->
  <compiler angle="radian" meshdir="meshes" />
  <asset>
    <mesh name="pelvis" content_type="model/stl" file="pelvis.stl" />
    <mesh name="left_hip_yaw_link" content_type="model/stl" file="left_hip_yaw_link.stl" />
    <mesh name="left_hip_roll_link" content_type="model/stl" file="left_hip_roll_link.stl" />
    <mesh name="left_hip_pitch_link" content_type="model/stl" file="left_hip_pitch_link.stl" />
    <mesh name="left_knee_link" content_type="model/stl" file="left_knee_link.stl" />
    <mesh name="left_ankle_pitch_link" content_type="model/stl" file="left_ankle_pitch_link.stl" />
    <mesh name="left_ankle_roll_link" content_type="model/stl" file="left_ankle_roll_link.stl" />
    <mesh name="right_hip_yaw_link" content_type="model/stl" file="right_hip_yaw_link.stl" />
    <mesh name="right_hip_roll_link" content_type="model/stl" file="right_hip_roll_link.stl" />
    <mesh name="right_hip_pitch_link" content_type="model/stl" file="right_hip_pitch_link.stl" />
    <mesh name="right_knee_link" content_type="model/stl" file="right_knee_link.stl" />
    <mesh name="right_ankle_pitch_link" content_type="model/stl" file="right_ankle_pitch_link.stl" />
    <mesh name="right_ankle_roll_link" content_type="model/stl" file="right_ankle_roll_link.stl" />
    <mesh name="torso_link" content_type="model/stl" file="torso_link.stl" />
    <mesh name="left_shoulder_pitch_link" content_type="model/stl" file="left_shoulder_pitch_link.stl" />
    <mesh name="left_shoulder_roll_link" content_type="model/stl" file="left_shoulder_roll_link.stl" />
    <mesh name="left_shoulder_yaw_link" content_type="model/stl" file="left_shoulder_yaw_link.stl" />
    <mesh name="left_elbow_pitch_link" content_type="model/stl" file="left_elbow_pitch_link.stl" />
    <mesh name="left_elbow_roll_link" content_type="model/stl" file="left_elbow_roll_link.stl" />
    <mesh name="left_wrist_pitch_link" content_type="model/stl" file="left_wrist_pitch_link.stl" />
    <mesh name="wrist_yaw_link" content_type="model/stl" file="wrist_yaw_link.stl" />
    <mesh name="L_hand_base_link" content_type="model/stl" file="L_hand_base_link.stl" />
    <mesh name="Link11_L" content_type="model/stl" file="Link11_L.stl" />
    <mesh name="Link12_L" content_type="model/stl" file="Link12_L.stl" />
    <mesh name="Link13_L" content_type="model/stl" file="Link13_L.stl" />
    <mesh name="Link14_L" content_type="model/stl" file="Link14_L.stl" />
    <mesh name="Link15_L" content_type="model/stl" file="Link15_L.stl" />
    <mesh name="Link16_L" content_type="model/stl" file="Link16_L.stl" />
    <mesh name="Link17_L" content_type="model/stl" file="Link17_L.stl" />
    <mesh name="Link18_L" content_type="model/stl" file="Link18_L.stl" />
    <mesh name="Link19_L" content_type="model/stl" file="Link19_L.stl" />
    <mesh name="Link20_L" content_type="model/stl" file="Link20_L.stl" />
    <mesh name="Link21_L" content_type="model/stl" file="Link21_L.stl" />
    <mesh name="Link22_L" content_type="model/stl" file="Link22_L.stl" />
    <mesh name="right_shoulder_pitch_link" content_type="model/stl" file="right_shoulder_pitch_link.stl" />
    <mesh name="right_shoulder_roll_link" content_type="model/stl" file="right_shoulder_roll_link.stl" />
    <mesh name="right_shoulder_yaw_link" content_type="model/stl" file="right_shoulder_yaw_link.stl" />
    <mesh name="right_elbow_pitch_link" content_type="model/stl" file="right_elbow_pitch_link.stl" />
    <mesh name="right_elbow_roll_link" content_type="model/stl" file="right_elbow_roll_link.stl" />
    <mesh name="right_wrist_pitch_link" content_type="model/stl" file="right_wrist_pitch_link.stl" />
    <mesh name="R_hand_base_link" content_type="model/stl" file="R_hand_base_link.stl" />
    <mesh name="Link11_R" content_type="model/stl" file="Link11_R.stl" />
    <mesh name="Link12_R" content_type="model/stl" file="Link12_R.stl" />
    <mesh name="Link13_R" content_type="model/stl" file="Link13_R.stl" />
    <mesh name="Link14_R" content_type="model/stl" file="Link14_R.stl" />
    <mesh name="Link15_R" content_type="model/stl" file="Link15_R.stl" />
    <mesh name="Link16_R" content_type="model/stl" file="Link16_R.stl" />
    <mesh name="Link17_R" content_type="model/stl" file="Link17_R.stl" />
    <mesh name="Link18_R" content_type="model/stl" file="Link18_R.stl" />
    <mesh name="Link19_R" content_type="model/stl" file="Link19_R.stl" />
    <mesh name="Link20_R" content_type="model/stl" file="Link20_R.stl" />
    <mesh name="Link21_R" content_type="model/stl" file="Link21_R.stl" />
    <mesh name="Link22_R" content_type="model/stl" file="Link22_R.stl" />
    <mesh name="logo_link" content_type="model/stl" file="logo_link.stl" />
  </asset>
  <worldbody>
    <body name="base">
      <body name="pelvis" pos="0 0 1.0442" quat="1 0 0 0">
        <inertial pos="-0.0002 4e-05 -0.04522" quat="0.498303 0.499454 -0.500496 0.501741" mass="5.39" diaginertia="0.0490211 0.0445821 0.00824619" />
        <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="pelvis" />
        <geom size="0.05" group="3" rgba="0.8 0.3 0.3 0.4" />
        <body name="left_hip_yaw_link" pos="0 0.0875 -0.1742">
          <inertial pos="-0.04923 0.0001 0.0072" quat="0.69699 0.219193 0.233287 0.641667" mass="2.244" diaginertia="0.00304494 0.00296885 0.00189201" />
          <geom type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="left_hip_yaw_link" />
          <geom size="0.01 0.01" pos="0.02 0 0" quat="0.707107 0 0.707107 0" type="cylinder" group="3" rgba="0.8 0.3 0.3 0.4" />
          <body name="left_hip_roll_link" pos="0.039468 0 0">
            <inertial pos="-0.0058 -0.00319 -9e-05" quat="0.0438242 0.70721 -0.0729075 0.701867" mass="2.232" diaginertia="0.00243264 0.00225325 0.00205492" />
            <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="left_hip_roll_link" />
            <geom size="0.02 0.005" pos="0 0.06 0" quat="0.707107 0.707107 0 0" type="cylinder" group="3" rgba="0.8 0.3 0.3 0.4" />
            <body name="left_hip_pitch_link" pos="0 0.11536 0">
              <inertial pos="0.00746 -0.02346 -0.08193" quat="0.979828 0.0513522 -0.0169854 -0.192383" mass="4.152" diaginertia="0.0829503 0.0821457 0.00510909" />
              <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="left_hip_pitch_link" />
              <geom size="0.05 0.1" pos="0 0 -0.2" type="cylinder" group="3" rgba="0.8 0.3 0.3 0.4" />
              <body name="left_knee_link" pos="0 0 -0.4">
                <inertial pos="0.000923 -0.00042 -0.183981" quat="0.928174 0.00315799 0.00730448 0.37206" mass="3.768" diaginertia="0.0336133 0.0334995 0.00470388" />
                <geom pos="-2.81893e-18 -1.0842e-19 3.05311e-16" quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="left_knee_link" />
                <geom size="0.05 0.1" pos="0 0 -0.2" type="cylinder" group="3" rgba="0.8 0.3 0.3 0.4" />
                <body name="left_ankle_pitch_link" pos="0 0 -0.4">
                  <inertial pos="-0.000294 0 -0.010794" quat="0.999984 0 -0.00574445 0" mass="0.102" diaginertia="2.39454e-05 2.1837e-05 1.34126e-05" />
                  <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="left_ankle_pitch_link" />
                  <geom quat="1 0 0 0" type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="left_ankle_pitch_link" />
                  <body name="left_ankle_roll_link" pos="0 0 -0.02">
                    <inertial pos="0.033731 0.000501 -0.018756" quat="-0.00440553 0.72363 -0.00249977 0.69017" mass="1.768" diaginertia="0.0128811 0.0119853 0.00194229" />
                    <geom pos="-3.26128e-16 -3.04932e-19 2.11636e-16" quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="left_ankle_roll_link" />
                    <geom pos="-3.26128e-16 -3.04932e-19 2.11636e-16" quat="1 0 0 0" type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="left_ankle_roll_link" />
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
        <body name="right_hip_yaw_link" pos="0 -0.0875 -0.1742">
          <inertial pos="-0.04923 -0.0001 0.0072" quat="0.641667 0.233287 0.219193 0.69699" mass="2.244" diaginertia="0.00304494 0.00296885 0.00189201" />
          <geom type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="right_hip_yaw_link" />
          <geom size="0.01 0.01" pos="0.02 0 0" quat="0.707107 0 0.707107 0" type="cylinder" group="3" rgba="0.8 0.3 0.3 0.4" />
          <body name="right_hip_roll_link" pos="0.039468 0 0">
            <inertial pos="-0.0058 0.00319 -9e-05" quat="-0.0438242 0.70721 0.0729075 0.701867" mass="2.232" diaginertia="0.00243264 0.00225325 0.00205492" />
            <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="right_hip_roll_link" />
            <geom size="0.02 0.005" pos="0 -0.06 0" quat="0.707107 0.707107 0 0" type="cylinder" group="3" rgba="0.8 0.3 0.3 0.4" />
            <body name="right_hip_pitch_link" pos="0 -0.11536 0">
              <inertial pos="0.00746 0.02346 -0.08193" quat="0.979828 -0.0513522 -0.0169854 0.192383" mass="4.152" diaginertia="0.0829503 0.0821457 0.00510909" />
              <geom pos="-5.0307e-17 -9.02056e-17 4.44089e-16" quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="right_hip_pitch_link" />
              <geom size="0.05 0.1" pos="0 0 -0.2" type="cylinder" group="3" rgba="0.8 0.3 0.3 0.4" />
              <body name="right_knee_link" pos="0 0 -0.4">
                <inertial pos="0.000923 0.00042 -0.183981" quat="0.928174 -0.00315799 0.00730448 -0.37206" mass="3.768" diaginertia="0.0336133 0.0334995 0.00470388" />
                <geom pos="-2.81893e-18 -1.0842e-19 3.05311e-16" quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="right_knee_link" />
                <geom size="0.05 0.1" pos="0 0 -0.2" type="cylinder" group="3" rgba="0.8 0.3 0.3 0.4" />
                <body name="right_ankle_pitch_link" pos="0 0 -0.4">
                  <inertial pos="-0.000294 0 -0.010794" quat="0.999984 0 -0.00574445 0" mass="0.102" diaginertia="2.39454e-05 2.1837e-05 1.34126e-05" />
                  <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="right_ankle_pitch_link" />
                  <geom quat="1 0 0 0" type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="right_ankle_pitch_link" />
                  <body name="right_ankle_roll_link" pos="0 0 -0.02">
                    <inertial pos="0.033731 -0.000501 -0.018756" quat="0.00440553 0.72363 0.00249977 0.69017" mass="1.768" diaginertia="0.0128811 0.0119853 0.00194229" />
                    <geom pos="-3.26128e-16 -3.04932e-19 2.11636e-16" quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="right_ankle_roll_link" />
                    <geom pos="-3.26128e-16 -3.04932e-19 2.11636e-16" quat="1 0 0 0" type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="right_ankle_roll_link" />
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
        <body name="torso_link">
          <inertial pos="0.000489 0.002797 0.20484" quat="0.999989 -0.0013081 -0.00282289 -0.00349105" mass="17.789" diaginertia="0.487315 0.409628 0.127837" />
          <geom pos="-1.38778e-17 -1.6263e-19 -3.33067e-16" quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="torso_link" />
          <geom size="0.04 0.08 0.05" pos="0 0 0.15" type="box" group="3" rgba="0.8 0.3 0.3 0.4" />
          <site name="head_anchor" size="0.008" pos="0.1 0 0.81" group="4" />
          <body name="left_shoulder_pitch_link" pos="0.0055 0.15535 0.42999" quat="0.976296 0.216438 0 0">
            <inertial pos="0.005045 0.053657 -0.015715" quat="0.814858 0.579236 -0.0201072 -0.00936488" mass="1.033" diaginertia="0.00129936 0.000987113 0.000858198" />
            <joint name="left_shoulder_pitch_joint" range="-2.44 1.44" actuatorfrcrange="-40 40" armature="0.02" damping="1" axis="0 1 0" />
            <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="left_shoulder_pitch_link" />
            <geom size="0.03 0.02" pos="0 -0.05 0" quat="0.707107 0.707107 0 0" type="cylinder" group="3" rgba="0.8 0.3 0.3 0.4" />
            <body name="left_shoulder_roll_link" pos="-0.0055 0.0565 -0.0165" quat="0.976296 -0.216438 0 0">
              <inertial pos="0.000679 0.00115 -0.094076" quat="0.732492 0.00917175 0.0766656 0.676383" mass="0.793" diaginertia="0.00170388 0.00158256 0.00100336" />
              <joint name="left_shoulder_roll_joint" range="-0.17 3.11" actuatorfrcrange="-40 40" armature="0.02" damping="1" axis="1 0 0" />
              <geom pos="-9.36751e-17 -2.0383e-17 9.57567e-16" quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="left_shoulder_roll_link" />
              <geom size="0.04 0.005" pos="0 0 -0.04" type="cylinder" group="3" rgba="0.8 0.3 0.3 0.4" />
              <body name="left_shoulder_yaw_link" pos="0 0 -0.1343">
                <inertial pos="0.01365 0.002767 -0.16266" quat="0.703042 -0.033123 -0.0473362 0.708798" mass="0.839" diaginertia="0.00408038 0.00370367 0.000622687" />
                <joint name="left_shoulder_yaw_joint" range="-1.3 1.3" actuatorfrcrange="-18 18" armature="0.02" damping="1" />
                <geom pos="-3.64292e-17 -5.63785e-18 4.71845e-16" quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="left_shoulder_yaw_link" />
                <geom size="0.04 0.005" pos="0 0 -0.11" type="cylinder" group="3" rgba="0.8 0.3 0.3 0.4" />
                <body name="left_elbow_pitch_link" pos="0.0185 0 -0.198">
                  <inertial pos="0.075854 0.0002 -0.013485" quat="-0.0192585 0.75458 -0.00746182 0.655882" mass="0.676" diaginertia="0.000918659 0.000891047 0.000302417" />
                  <joint name="left_elbow_pitch_joint" range="-1.25 1.57" actuatorfrcrange="-18 18" armature="0.02" damping="1" axis="0 1 0" />
                  <geom pos="-3.67761e-16 9.32414e-18 7.80626e-17" quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="left_elbow_pitch_link" />
                  <geom pos="-3.67761e-16 9.32414e-18 7.80626e-17" quat="1 0 0 0" type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="left_elbow_pitch_link" />
                  <body name="left_elbow_roll_link" pos="0.121 0 -0.015">
                    <inertial pos="0.035281 -0.00232 0.000337" quat="0.334998 0.622198 -0.240131 0.66557" mass="0.683" diaginertia="0.00034681 0.000328248 0.000294628" />
                    <joint name="left_elbow_roll_joint" range="-1.57 1.57" actuatorfrcrange="-19 19" armature="0.02" damping="1" axis="1 0 0" />
                    <geom pos="-2.28983e-16 1.27394e-18 -1.38778e-17" quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="left_elbow_roll_link" />
                    <geom pos="-2.28983e-16 1.27394e-18 -1.38778e-17" quat="1 0 0 0" type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="left_elbow_roll_link" />
                    <body name="left_wrist_pitch_link" pos="0.085 0 0">
                      <inertial pos="0.020395 3.6e-05 -0.002973" quat="0.915893 -0.228405 -0.327262 -0.0432528" mass="0.484" diaginertia="7.25675e-05 7.00325e-05 6.9381e-05" />
                      <joint name="left_wrist_pitch_joint" range="-0.471 0.349" actuatorfrcrange="-19 19" armature="0.02" damping="1" axis="0 1 0" />
                      <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="left_wrist_pitch_link" />
                      <geom quat="1 0 0 0" type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="left_wrist_pitch_link" />
                      <body name="left_wrist_yaw_link" pos="0.02 0 0">
                        <inertial pos="0.02609 0 0" mass="0.086" diaginertia="7.3879e-05 6.8528e-05 4.1945e-05" />
                        <joint name="left_wrist_yaw_joint" range="-1.012 1.012" actuatorfrcrange="-19 19" armature="0.02" damping="1" />
                        <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="wrist_yaw_link" />
                        <geom quat="1 0 0 0" type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="wrist_yaw_link" />
                        <body name="L_hand_base_link" pos="0.0365 0 0" quat="0.707107 0 0 0.707107">
                          <inertial pos="-0.002551 -0.066047 -0.0019357" quat="0.992433 0.118422 0.021189 0.0245586" mass="0.14143" diaginertia="0.000123583 8.41243e-05 7.6759e-05" />
                          <geom pos="-2.05998e-18 2.63678e-16 3.79471e-18" quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="L_hand_base_link" />
                          <geom pos="-2.05998e-18 2.63678e-16 3.79471e-18" quat="1 0 0 0" type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="L_hand_base_link" />
                          <site name="left_ee" size="0.008" quat="0.5 -0.5 0.5 -0.5" group="4" />
                          <body name="L_thumb_proximal_base" pos="-0.01696 -0.0691 0.02045" quat="0.499998 0.5 -0.5 0.500002">
                            <inertial pos="0.0048817 0.00038782 -0.00722" quat="0.445981 0.352284 0.495833 0.656617" mass="0.0018869" diaginertia="8.66031e-08 6.87331e-08 4.94199e-08" />
                            <joint name="L_thumb_proximal_yaw_joint" range="-0.1 1.3" actuatorfrcrange="-1 1" armature="0.001" damping="0.02" />
                            <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="Link11_L" />
                            <geom quat="1 0 0 0" type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="Link11_L" />
                            <body name="L_thumb_proximal" pos="0.0099867 0.0098242 -0.0089" quat="0.704571 -0.704573 -0.0598169 0.0598167">
                              <inertial pos="0.021936 -0.01279 -0.0080386" quat="0.25452 0.660687 -0.251949 0.659723" mass="0.0066101" diaginertia="2.78701e-06 2.44024e-06 8.6466e-07" />
                              <joint name="L_thumb_proximal_pitch_joint" range="0 0.5" actuatorfrcrange="-1 1" armature="0.001" damping="0.02" axis="0 0 -1" />
                              <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="Link12_L" />
                              <geom quat="1 0 0 0" type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="Link12_L" />
                              <body name="L_thumb_intermediate" pos="0.04407 -0.034553 -0.0008">
                                <inertial pos="0.0095531 0.0016282 -0.0072002" quat="0.30738 0.636733 -0.307526 0.636802" mass="0.0037844" diaginertia="4.6532e-07 4.48114e-07 2.45646e-07" />
                                <joint name="L_thumb_intermediate_joint" range="0 0.8" actuatorfrcrange="-1 1" armature="0.001" damping="0.02" axis="0 0 -1" />
                                <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="Link13_L" />
                                <geom quat="1 0 0 0" type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="Link13_L" />
                                <body name="L_thumb_distal" pos="0.020248 -0.010156 -0.0012">
                                  <inertial pos="0.0092888 -0.004953 -0.0060033" quat="0.266264 0.65596 -0.262836 0.655544" mass="0.003344" diaginertia="2.0026e-07 1.95246e-07 8.1594e-08" />
                                  <joint name="L_thumb_distal_joint" range="0 1.2" actuatorfrcrange="-1 1" armature="0.001" damping="0.02" axis="0 0 -1" />
                                  <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="Link14_L" />
                                  <geom quat="1 0 0 0" type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="Link14_L" />
                                  <site name="L_thumb_tip" pos="0.015 -0.013 -0.004" group="4" />
                                </body>
                              </body>
                            </body>
                          </body>
                          <body name="L_index_proximal" pos="0.00028533 -0.13653 0.032268" quat="0.999848 -0.0174526 0 0">
                            <inertial pos="0.0012971 -0.011934 -0.0059998" quat="0.489683 0.510121 -0.489686 0.510093" mass="0.0042405" diaginertia="6.9402e-07 6.62904e-07 2.10916e-07" />
                            <joint name="L_index_proximal_joint" range="0 1.7" actuatorfrcrange="-1 1" armature="0.001" damping="0.02" axis="0 0 -1" />
                            <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="Link15_L" />
                            <geom quat="1 0 0 0" type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="Link15_L" />
                            <body name="L_index_intermediate" pos="-0.0024229 -0.032041 -0.001">
                              <inertial pos="0.0021753 -0.019567 -0.005" quat="0.528703 0.469565 -0.528686 0.469546" mass="0.0045682" diaginertia="7.8176e-07 7.72427e-07 8.47209e-08" />
                              <joint name="L_index_intermediate_joint" range="0 1.7" actuatorfrcrange="-1 1" armature="0.001" damping="0.02" axis="0 0 -1" />
                              <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="Link16_L" />
                              <geom quat="1 0 0 0" type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="Link16_L" />
                              <site name="L_index_tip" pos="-0.005 -0.04 -0.004" group="4" />
                            </body>
                          </body>
                          <body name="L_middle_proximal" pos="0.00028533 -0.1371 0.01295">
                            <inertial pos="0.0012971 -0.011934 -0.0059999" quat="0.489682 0.51012 -0.489687 0.510094" mass="0.0042405" diaginertia="6.9402e-07 6.62904e-07 2.10916e-07" />
                            <joint name="L_middle_proximal_joint" range="0 1.7" actuatorfrcrange="-1 1" armature="0.001" damping="0.02" axis="0 0 -1" />
                            <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="Link17_L" />
                            <geom quat="1 0 0 0" type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="Link17_L" />
                            <body name="L_middle_intermediate" pos="-0.0024229 -0.032041 -0.001">
                              <inertial pos="0.001921 -0.020796 -0.0049999" quat="0.531603 0.466115 -0.531728 0.466262" mass="0.0050397" diaginertia="9.8385e-07 9.73288e-07 9.14016e-08" />
                              <joint name="L_middle_intermediate_joint" range="0 1.7" actuatorfrcrange="-1 1" armature="0.001" damping="0.02" axis="0 0 -1" />
                              <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="Link18_L" />
                              <geom quat="1 0 0 0" type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="Link18_L" />
                              <site name="L_middle_tip" pos="-0.005 -0.045 -0.004" group="4" />
                            </body>
                          </body>
                          <body name="L_ring_proximal" pos="0.00028533 -0.13691 -0.0062872" quat="0.999657 0.026177 0 0">
                            <inertial pos="0.0012971 -0.011934 -0.0059999" quat="0.489681 0.510117 -0.489689 0.510096" mass="0.0042405" diaginertia="6.9402e-07 6.62904e-07 2.10916e-07" />
                            <joint name="L_ring_proximal_joint" range="0 1.7" actuatorfrcrange="-1 1" armature="0.001" damping="0.02" axis="0 0 -1" />
                            <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="Link19_L" />
                            <geom quat="1 0 0 0" type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="Link19_L" />
                            <body name="L_ring_intermediate" pos="-0.0024229 -0.032041 -0.001">
                              <inertial pos="0.0021753 -0.019567 -0.005" quat="0.528696 0.469558 -0.528692 0.469553" mass="0.0045682" diaginertia="7.8176e-07 7.72437e-07 8.47208e-08" />
                              <joint name="L_ring_intermediate_joint" range="0 1.7" actuatorfrcrange="-1 1" armature="0.001" damping="0.02" axis="0 0 -1" />
                              <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="Link20_L" />
                              <geom quat="1 0 0 0" type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="Link20_L" />
                              <site name="L_ring_tip" pos="-0.002 -0.04 -0.004" group="4" />
                            </body>
                          </body>
                          <body name="L_pinky_proximal" pos="0.00028533 -0.13571 -0.025488" quat="0.99863 0.0523361 0 0">
                            <inertial pos="0.0012971 -0.011934 -0.0059999" quat="0.489681 0.510118 -0.489688 0.510096" mass="0.0042405" diaginertia="6.9402e-07 6.62904e-07 2.10916e-07" />
                            <joint name="L_pinky_proximal_joint" range="0 1.7" actuatorfrcrange="-1 1" armature="0.001" damping="0.02" axis="0 0 -1" />
                            <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="Link21_L" />
                            <geom quat="1 0 0 0" type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="Link21_L" />
                            <body name="L_pinky_intermediate" pos="-0.0024229 -0.032041 -0.001">
                              <inertial pos="0.0024788 -0.016208 -0.0050001" quat="0.526839 0.471729 -0.526752 0.471641" mass="0.0036036" diaginertia="4.4881e-07 4.43809e-07 6.5736e-08" />
                              <joint name="L_pinky_intermediate_joint" range="0 1.7" actuatorfrcrange="-1 1" armature="0.001" damping="0.02" axis="0 0 -1" />
                              <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="Link22_L" />
                              <geom quat="1 0 0 0" type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="Link22_L" />
                              <site name="L_pinky_tip" pos="-0.002 -0.032 -0.004" group="4" />
                            </body>
                          </body>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
          <body name="right_shoulder_pitch_link" pos="0.0055 -0.15535 0.42999" quat="0.976296 -0.216438 0 0">
            <inertial pos="0.005045 -0.053657 -0.015715" quat="0.579236 0.814858 0.00936488 0.0201072" mass="1.033" diaginertia="0.00129936 0.000987113 0.000858198" />
            <joint name="right_shoulder_pitch_joint" range="-2.44 1.44" actuatorfrcrange="-40 40" armature="0.02" damping="1" axis="0 1 0" />
            <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="right_shoulder_pitch_link" />
            <geom size="0.03 0.02" pos="0 0.05 0" quat="0.707107 -0.707107 0 0" type="cylinder" group="3" rgba="0.8 0.3 0.3 0.4" />
            <body name="right_shoulder_roll_link" pos="-0.0055 -0.0565 -0.0165" quat="0.976296 0.216438 0 0">
              <inertial pos="0.000679 -0.00115 -0.094076" quat="0.676383 0.0766656 0.00917175 0.732492" mass="0.793" diaginertia="0.00170388 0.00158256 0.00100336" />
              <joint name="right_shoulder_roll_joint" range="-3.11 0.17" actuatorfrcrange="-40 40" armature="0.02" damping="1" axis="1 0 0" />
              <geom type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="right_shoulder_roll_link" />
              <geom size="0.04 0.005" pos="0 0 -0.04" type="cylinder" group="3" rgba="0.8 0.3 0.3 0.4" />
              <body name="right_shoulder_yaw_link" pos="0 0 -0.1343">
                <inertial pos="0.01365 -0.002767 -0.16266" quat="0.708798 -0.0473362 -0.033123 0.703042" mass="0.839" diaginertia="0.00408038 0.00370367 0.000622687" />
                <joint name="right_shoulder_yaw_joint" range="-1.3 1.3" actuatorfrcrange="-18 18" armature="0.02" damping="1" />
                <geom pos="-1.249e-16 1.9082e-17 1.27676e-15" quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="right_shoulder_yaw_link" />
                <geom size="0.04 0.005" pos="0 0 -0.11" type="cylinder" group="3" rgba="0.8 0.3 0.3 0.4" />
                <body name="right_elbow_pitch_link" pos="0.0185 0 -0.198">
                  <inertial pos="0.075854 0.0002 -0.013485" quat="-0.0192585 0.75458 -0.00746182 0.655882" mass="0.676" diaginertia="0.000918659 0.000891047 0.000302417" />
                  <joint name="right_elbow_pitch_joint" range="-1.25 1.57" actuatorfrcrange="-18 18" armature="0.02" damping="1" axis="0 1 0" />
                  <geom pos="-3.81639e-16 1.65341e-18 8.1532e-17" quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="right_elbow_pitch_link" />
                  <geom pos="-3.81639e-16 1.65341e-18 8.1532e-17" quat="1 0 0 0" type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="right_elbow_pitch_link" />
                  <body name="right_elbow_roll_link" pos="0.121 0 -0.015">
                    <inertial pos="0.035281 -0.00232 0.000337" quat="0.334998 0.622198 -0.240131 0.66557" mass="0.683" diaginertia="0.00034681 0.000328248 0.000294628" />
                    <joint name="right_elbow_roll_joint" range="-1.57 1.57" actuatorfrcrange="-19 19" armature="0.02" damping="1" axis="1 0 0" />
                    <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="right_elbow_roll_link" />
                    <geom quat="1 0 0 0" type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="right_elbow_roll_link" />
                    <body name="right_wrist_pitch_link" pos="0.085 0 0">
                      <inertial pos="0.020395 3.6e-05 -0.002973" quat="0.915893 -0.228405 -0.327262 -0.0432528" mass="0.484" diaginertia="7.25675e-05 7.00325e-05 6.9381e-05" />
                      <joint name="right_wrist_pitch_joint" range="-0.471 0.349" actuatorfrcrange="-19 19" armature="0.02" damping="1" axis="0 1 0" />
                      <geom type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="right_wrist_pitch_link" />
                      <geom type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="right_wrist_pitch_link" />
                      <body name="right_wrist_yaw_link" pos="0.02 0 0">
                        <inertial pos="0.02609 0 0" mass="0.086" diaginertia="7.3879e-05 6.8528e-05 4.1945e-05" />
                        <joint name="right_wrist_yaw_joint" range="-1.012 1.012" actuatorfrcrange="-19 19" armature="0.02" damping="1" />
                        <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="wrist_yaw_link" />
                        <geom quat="1 0 0 0" type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="wrist_yaw_link" />
                        <body name="R_hand_base_link" pos="0.0365 0 0" quat="0 0.707107 -0.707107 0">
                          <inertial pos="-0.0025264 -0.066047 0.0019598" quat="0.993005 -0.113528 -0.0210604 0.0246792" mass="0.14143" diaginertia="0.000122991 8.41186e-05 7.61951e-05" />
                          <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="R_hand_base_link" />
                          <geom quat="1 0 0 0" type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="R_hand_base_link" />
                          <site name="right_ee" size="0.008" quat="0.5 -0.5 0.5 -0.5" group="4" />
                          <body name="R_thumb_proximal_base" pos="-0.01696 -0.0691 -0.02045" quat="0.499998 0.5 -0.5 0.500002">
                            <inertial pos="-0.0048064 0.0009382 -0.00757" quat="0.515015 0.680854 0.408023 0.323596" mass="0.0018869" diaginertia="8.66026e-08 6.8732e-08 4.94194e-08" />
                            <joint name="R_thumb_proximal_yaw_joint" range="-0.1 1.3" actuatorfrcrange="-1 1" armature="0.001" damping="0.02" axis="0 0 -1" />
                            <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="Link11_R" />
                            <geom quat="1 0 0 0" type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="Link11_R" />
                            <body name="R_thumb_proximal" pos="-0.0088099 0.010892 -0.00925" quat="0.0996843 0.0996847 0.700046 0.700044">
                              <inertial pos="0.021932 0.012785 -0.0080386" quat="-0.254474 0.660716 0.251893 0.659733" mass="0.0066075" diaginertia="2.78601e-06 2.43933e-06 8.64566e-07" />
                              <joint name="R_thumb_proximal_pitch_joint" range="0 0.5" actuatorfrcrange="-1 1" armature="0.001" damping="0.02" />
                              <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="Link12_R" />
                              <geom quat="1 0 0 0" type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="Link12_R" />
                              <body name="R_thumb_intermediate" pos="0.04407 0.034553 -0.0008">
                                <inertial pos="0.0095544 -0.0016282 -0.0071997" quat="0.636718 0.307389 -0.636802 0.307548" mass="0.0037847" diaginertia="4.6531e-07 4.48089e-07 2.45661e-07" />
                                <joint name="R_thumb_intermediate_joint" range="0 0.8" actuatorfrcrange="-1 1" armature="0.001" damping="0.02" />
                                <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="Link13_R" />
                                <geom quat="1 0 0 0" type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="Link13_R" />
                                <body name="R_thumb_distal" pos="0.020248 0.010156 -0.0012">
                                  <inertial pos="0.0092888 0.0049529 -0.0060033" quat="-0.266294 0.655967 0.262806 0.655537" mass="0.0033441" diaginertia="2.0026e-07 1.95247e-07 8.1593e-08" />
                                  <joint name="R_thumb_distal_joint" range="0 1.2" actuatorfrcrange="-1 1" armature="0.001" damping="0.02" />
                                  <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="Link14_R" />
                                  <geom quat="1 0 0 0" type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="Link14_R" />
                                  <site name="R_thumb_tip" pos="0.015 0.013 -0.004" group="4" />
                                </body>
                              </body>
                            </body>
                          </body>
                          <body name="R_index_proximal" pos="0.00028533 -0.13653 -0.032268" quat="0.0174454 -0.999848 0 0">
                            <inertial pos="0.0012259 0.011942 -0.0060001" quat="0.50867 0.49121 -0.508643 0.491172" mass="0.0042403" diaginertia="6.9398e-07 6.62871e-07 2.10909e-07" />
                            <joint name="R_index_proximal_joint" range="0 1.7" actuatorfrcrange="-1 1" armature="0.001" damping="0.02" />
                            <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="Link15_R" />
                            <geom quat="1 0 0 0" type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="Link15_R" />
                            <body name="R_index_intermediate" pos="-0.0026138 0.032026 -0.001">
                              <inertial pos="0.0019697 0.019589 -0.005" quat="0.466766 0.531146 -0.46678 0.531159" mass="0.0045683" diaginertia="7.8179e-07 7.72465e-07 8.47212e-08" />
                              <joint name="R_index_intermediate_joint" range="0 1.7" actuatorfrcrange="-1 1" armature="0.001" damping="0.02" />
                              <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="Link16_R" />
                              <geom quat="1 0 0 0" type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="Link16_R" />
                              <site name="R_index_tip" pos="-0.005 0.04 -0.004" group="4" />
                            </body>
                          </body>
                          <body name="R_middle_proximal" pos="0.00028533 -0.1371 -0.01295" quat="-3.67321e-06 -1 0 0">
                            <inertial pos="0.001297 0.011934 -0.0060001" quat="0.510131 0.489693 -0.510105 0.489653" mass="0.0042403" diaginertia="6.9397e-07 6.62865e-07 2.10915e-07" />
                            <joint name="R_middle_proximal_joint" range="0 1.7" actuatorfrcrange="-1 1" armature="0.001" damping="0.02" />
                            <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="Link17_R" />
                            <geom quat="1 0 0 0" type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="Link17_R" />
                            <body name="R_middle_intermediate" pos="-0.0024229 0.032041 -0.001">
                              <inertial pos="0.001921 0.020796 -0.005" quat="0.466148 0.531627 -0.466229 0.531705" mass="0.0050396" diaginertia="9.8384e-07 9.73279e-07 9.14014e-08" />
                              <joint name="R_middle_intermediate_joint" range="0 1.7" actuatorfrcrange="-1 1" armature="0.001" damping="0.02" />
                              <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="Link18_R" />
                              <geom quat="1 0 0 0" type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="Link18_R" />
                              <site name="R_middle_tip" pos="-0.005 0.045 -0.004" group="4" />
                            </body>
                          </body>
                          <body name="R_ring_proximal" pos="0.00028533 -0.13691 0.0062872" quat="0.0261933 0.999657 0 0">
                            <inertial pos="0.001297 0.011934 -0.0060002" quat="0.510129 0.489691 -0.510107 0.489654" mass="0.0042403" diaginertia="6.9397e-07 6.62865e-07 2.10915e-07" />
                            <joint name="R_ring_proximal_joint" range="0 1.7" actuatorfrcrange="-1 1" armature="0.001" damping="0.02" />
                            <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="Link19_R" />
                            <geom quat="1 0 0 0" type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="Link19_R" />
                            <body name="R_ring_intermediate" pos="-0.0024229 0.032041 -0.001">
                              <inertial pos="0.0021753 0.019567 -0.005" quat="0.469539 0.528681 -0.46957 0.528709" mass="0.0045683" diaginertia="7.8177e-07 7.72448e-07 8.4722e-08" />
                              <joint name="R_ring_intermediate_joint" range="0 1.7" actuatorfrcrange="-1 1" armature="0.001" damping="0.02" />
                              <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="Link20_R" />
                              <geom quat="1 0 0 0" type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="Link20_R" />
                              <site name="R_ring_tip" pos="-0.002 0.04 -0.004" group="4" />
                            </body>
                          </body>
                          <body name="R_pinky_proximal" pos="0.00028533 -0.13571 0.025488" quat="0.0523224 0.99863 0 0">
                            <inertial pos="0.001297 0.011934 -0.0060001" quat="0.51013 0.489693 -0.510106 0.489653" mass="0.0042403" diaginertia="6.9397e-07 6.62865e-07 2.10915e-07" />
                            <joint name="R_pinky_proximal_joint" range="0 1.7" actuatorfrcrange="-1 1" armature="0.001" damping="0.02" />
                            <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="Link21_R" />
                            <geom quat="1 0 0 0" type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="Link21_R" />
                            <body name="R_pinky_intermediate" pos="-0.0024229 0.032041 -0.001">
                              <inertial pos="0.0024748 0.016203 -0.0050031" quat="0.47398 0.528862 -0.469291 0.524799" mass="0.0035996" diaginertia="4.4867e-07 4.43723e-07 6.56538e-08" />
                              <joint name="R_pinky_intermediate_joint" range="0 1.7" actuatorfrcrange="-1 1" armature="0.001" damping="0.02" />
                              <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1" density="0" mesh="Link22_R" />
                              <geom quat="1 0 0 0" type="mesh" group="3" rgba="0.8 0.3 0.3 0.4" mesh="Link22_R" />
                              <site name="R_pinky_tip" pos="-0.002 0.032 -0.004" group="4" />
                            </body>
                          </body>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
          <body name="logo_link">
            <geom pos="2.12504e-17 3.72966e-17 -3.44169e-15" quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="1 1 1 1" density="0" mesh="logo_link" />
          </body>
          <body name="neck_yaw_link" pos="0.07 0 0.752">
            <joint name="neck_yaw_joint" range="-1.4 1.4" armature="0.01" damping="0.5" />
            <geom size="0.025 0.008" pos="0 0 0.008" type="cylinder" contype="0" conaffinity="0" group="1" rgba="0.2 0.2 0.22 1" mass="0.15" />
            <body name="neck_pitch_link" pos="0 0 0.03">
              <joint name="neck_pitch_joint" range="-0.7 1.3" armature="0.01" damping="0.5" axis="0 1 0" />
              <geom size="0.012 0.004 0.018" pos="0 0.03 0" type="box" contype="0" conaffinity="0" group="1" rgba="0.2 0.2 0.22 1" mass="0.03" />
              <geom size="0.012 0.004 0.018" pos="0 -0.03 0" type="box" contype="0" conaffinity="0" group="1" rgba="0.2 0.2 0.22 1" mass="0.03" />
              <geom size="0.0135 0.062 0.015" pos="0.06 0 0.028" type="box" contype="0" conaffinity="0" group="1" rgba="0.08 0.08 0.09 1" mass="0.06" />
              <geom size="0.008 0.002" pos="0.0745 0.0315 0.028" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" group="1" rgba="0.15 0.3 0.55 1" mass="0.002" />
              <geom size="0.008 0.002" pos="0.0745 -0.0315 0.028" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" group="1" rgba="0.15 0.3 0.55 1" mass="0.002" />
              <site name="head_camera" size="0.008" pos="0.077 0 0.028" group="4" />
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
