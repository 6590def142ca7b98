<mujoco model="gr1_gripper">
  <!-- imported by `studio robots import` from gr1t1.urdf: see NOTICE.md and import.toml -->
  <compiler angle="radian" meshdir="meshes" />
  <default>
    <default class="left_gripper">
      <site group="3" />
      <default class="left_gripper_visual">
        <geom type="box" contype="0" conaffinity="0" group="1" rgba="0.85 0.85 0.88 1" density="0" />
      </default>
      <default class="left_gripper_collision">
        <geom type="box" condim="4" group="3" friction="1.2 0.02" solref="0.004" rgba="0.8 0.3 0.3 0.4" />
      </default>
      <default class="left_gripper_finger">
        <joint type="slide" range="0 0.04" armature="0.01" damping="2" frictionloss="0.05" />
        <geom type="box" condim="4" group="3" friction="1.5 0.02" solref="0.004" rgba="0.8 0.3 0.3 0.4" />
      </default>
    </default>
    <default class="right_gripper">
      <site group="3" />
      <default class="right_gripper_visual">
        <geom type="box" contype="0" conaffinity="0" group="1" rgba="0.85 0.85 0.88 1" density="0" />
      </default>
      <default class="right_gripper_collision">
        <geom type="box" condim="4" group="3" friction="1.2 0.02" solref="0.004" rgba="0.8 0.3 0.3 0.4" />
      </default>
      <default class="right_gripper_finger">
        <joint type="slide" range="0 0.04" armature="0.01" damping="2" frictionloss="0.05" />
        <geom type="box" condim="4" group="3" friction="1.5 0.02" solref="0.004" rgba="0.8 0.3 0.3 0.4" />
      </default>
    </default>
  </default>
  <asset>
    <mesh name="base_link" content_type="model/stl" file="base_link.stl" />
    <mesh name="left_thigh_roll_link" content_type="model/stl" file="left_thigh_roll_link.stl" />
    <mesh name="left_thigh_yaw_link" content_type="model/stl" file="left_thigh_yaw_link.stl" />
    <mesh name="left_thigh_pitch_link" content_type="model/stl" file="left_thigh_pitch_link.stl" />
    <mesh name="left_shank_pitch_link" content_type="model/stl" file="left_shank_pitch_link.stl" />
    <mesh name="left_foot_pitch_link" content_type="model/stl" file="left_foot_pitch_link.stl" />
    <mesh name="left_foot_roll_link" content_type="model/stl" file="left_foot_roll_link.stl" />
    <mesh name="right_thigh_roll_link" content_type="model/stl" file="right_thigh_roll_link.stl" />
    <mesh name="right_thigh_yaw_link" content_type="model/stl" file="right_thigh_yaw_link.stl" />
    <mesh name="right_thigh_pitch_link" content_type="model/stl" file="right_thigh_pitch_link.stl" />
    <mesh name="right_shank_pitch_link" content_type="model/stl" file="right_shank_pitch_link.stl" />
    <mesh name="right_foot_pitch_link" content_type="model/stl" file="right_foot_pitch_link.stl" />
    <mesh name="right_foot_roll_link" content_type="model/stl" file="right_foot_roll_link.stl" />
    <mesh name="waist_yaw_link" content_type="model/stl" file="waist_yaw_link.stl" />
    <mesh name="waist_pitch_link" content_type="model/stl" file="waist_pitch_link.stl" />
    <mesh name="waist_roll_link" content_type="model/stl" file="waist_roll_link.stl" />
    <mesh name="torso_link" content_type="model/stl" file="torso_link.stl" />
    <mesh name="left_upper_arm_pitch_link" content_type="model/stl" file="left_upper_arm_pitch_link.stl" />
    <mesh name="left_upper_arm_roll_link" content_type="model/stl" file="left_upper_arm_roll_link.stl" />
    <mesh name="left_upper_arm_yaw_link" content_type="model/stl" file="left_upper_arm_yaw_link.stl" />
    <mesh name="left_lower_arm_pitch_link" content_type="model/stl" file="left_lower_arm_pitch_link.stl" />
    <mesh name="left_hand_yaw_link" content_type="model/stl" file="left_hand_yaw_link.stl" />
    <mesh name="left_hand_roll_link" content_type="model/stl" file="left_hand_roll_link.stl" />
    <mesh name="left_hand_pitch_link" content_type="model/stl" file="left_hand_pitch_link.stl" />
    <mesh name="right_upper_arm_pitch_link" content_type="model/stl" file="right_upper_arm_pitch_link.stl" />
    <mesh name="right_upper_arm_roll_link" content_type="model/stl" file="right_upper_arm_roll_link.stl" />
    <mesh name="right_upper_arm_yaw_link" content_type="model/stl" file="right_upper_arm_yaw_link.stl" />
    <mesh name="right_lower_arm_pitch_link" content_type="model/stl" file="right_lower_arm_pitch_link.stl" />
    <mesh name="right_hand_yaw_link" content_type="model/stl" file="right_hand_yaw_link.stl" />
    <mesh name="right_hand_roll_link" content_type="model/stl" file="right_hand_roll_link.stl" />
    <mesh name="right_hand_pitch_link" content_type="model/stl" file="right_hand_pitch_link.stl" />
    <mesh name="head_yaw_link" content_type="model/stl" file="head_yaw_link.stl" />
    <mesh name="head_roll_link" content_type="model/stl" file="head_roll_link.stl" />
    <mesh name="head_pitch_link" content_type="model/stl" file="head_pitch_link.stl" />
    <mesh name="IMU_link" content_type="model/stl" file="IMU_link.stl" />
  </asset>
  <worldbody>
    <body name="base">
      <body name="base_link" pos="0 0 0.9231" quat="1 0 0 0">
        <inertial pos="-0.06584 -9.765e-05 -0.01434" quat="0.384086 0.384189 -0.593878 0.593453" mass="3.84" diaginertia="0.0357335 0.0311265 0.01048" />
        <geom pos="4.16334e-16 1.95156e-18 9.19403e-17" quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.752941 0.752941 0.752941 1" density="0" mesh="base_link" />
        <geom name="base_link.STL" size="0.122394 0.0685504" pos="-0.0425829 0.000370042 0.00921009" quat="0.706838 -0.707359 0.00477667 0" type="cylinder" group="3" rgba="0.8 0.3 0.3 0.4" />
        <body name="left_thigh_roll_link" pos="-0.0025 0.105 -0.0276">
          <inertial pos="-0.0327 9.169e-05 0.002323" quat="-0.0333879 0.695218 -0.0328247 0.717272" mass="1.45" diaginertia="0.00250664 0.0024263 0.00154406" />
          <geom pos="2.70617e-16 -1.6263e-18 -5.37764e-17" quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.752941 0.752941 0.752941 1" density="0" mesh="left_thigh_roll_link" />
          <body name="left_thigh_yaw_link">
            <inertial pos="-0.00019288 0.03547 -0.1073" quat="0.695263 0.0885308 -0.105597 0.705422" mass="3.17" diaginertia="0.0187495 0.0155538 0.00552366" />
            <geom pos="1.19262e-18 -1.52656e-16 4.30211e-16" quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.752941 0.752941 0.752941 1" density="0" mesh="left_thigh_yaw_link" />
            <body name="left_thigh_pitch_link" pos="0 0.0223 -0.1405">
              <inertial pos="0.001419 -0.02869 -0.05999" quat="0.563486 -0.0288779 0.0157908 0.82547" mass="7.99" diaginertia="0.0726805 0.0722025 0.021167" />
              <geom pos="-7.37257e-18 1.59595e-16 2.498e-16" quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.752941 0.752941 0.752941 1" density="0" mesh="left_thigh_pitch_link" />
              <geom name="left_thigh_pitch_link.STL" size="0.0858769 0.124914" pos="0.000700051 -0.0301597 -0.167056" type="cylinder" group="3" rgba="0.8 0.3 0.3 0.4" />
              <body name="left_shank_pitch_link" pos="0 -0.0213 -0.36">
                <inertial pos="0.001724 -3.024e-05 -0.1128" quat="0.933705 -0.00658704 -0.00149894 -0.357979" mass="1.93" diaginertia="0.00991684 0.0099128 0.000948263" />
                <geom type="mesh" contype="0" conaffinity="0" group="1" rgba="0.752941 0.752941 0.752941 1" density="0" mesh="left_shank_pitch_link" />
                <geom name="left_shank_pitch_link.STL" size="0.0533214 0.090385" pos="-1.65901e-05 -0.000842547 -0.174691" quat="0.00125538 -0.202712 0.979238 0" type="cylinder" group="3" rgba="0.8 0.3 0.3 0.4" />
                <body name="left_foot_pitch_link" pos="0 0 -0.34">
                  <inertial pos="0.0284 0.00121 -0.0293" quat="0.00525616 0.735579 0.00949942 0.677352" mass="0.538" diaginertia="0.00248837 0.00231998 0.000379658" />
                  <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.752941 0.752941 0.752941 1" density="0" mesh="left_foot_pitch_link" />
                  <body name="left_foot_roll_link">
                    <inertial pos="0.0284 0.00121 -0.0293" quat="0.00525616 0.735579 0.00949942 0.677352" mass="0.538" diaginertia="0.00248837 0.00231998 0.000379658" />
                    <geom pos="-2.5327e-16 -1.06252e-17 2.77556e-16" quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.752941 0.752941 0.752941 1" density="0" mesh="left_foot_roll_link" />
                    <geom name="l_foot_1" size="0.02 0.12" pos="0.05 0.02 -0.035" quat="0.707105 0 0.707108 0" type="cylinder" group="3" rgba="0.8 0.3 0.3 0.4" />
                    <geom name="l_foot_2" size="0.02 0.12" pos="0.05 -0.02 -0.035" quat="0.707105 0 0.707108 0" type="cylinder" group="3" rgba="0.8 0.3 0.3 0.4" />
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
        <body name="right_thigh_roll_link" pos="-0.0025 -0.105 -0.0276">
          <inertial pos="-0.0325 -7.432e-05 0.002322" quat="0.0358186 0.695351 0.0278322 0.717238" mass="1.45" diaginertia="0.00252461 0.00244444 0.00154395" />
          <geom pos="2.63678e-16 5.20417e-18 -5.37764e-17" quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.752941 0.752941 0.752941 1" density="0" mesh="right_thigh_roll_link" />
          <body name="right_thigh_yaw_link">
            <inertial pos="-0.0001289 -0.03547 -0.1132" quat="0.707179 -0.100752 0.0934146 0.693557" mass="3.17" diaginertia="0.0187501 0.0155492 0.00552367" />
            <geom pos="7.15573e-18 1.52656e-16 4.30211e-16" quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.752941 0.752941 0.752941 1" density="0" mesh="right_thigh_yaw_link" />
            <body name="right_thigh_pitch_link" pos="0 -0.0223 -0.1405">
              <inertial pos="0.00151 0.02868 -0.0598" quat="0.818776 0.0150828 -0.0284695 0.573208" mass="7.99" diaginertia="0.0727223 0.0722714 0.0211863" />
              <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.752941 0.752941 0.752941 1" density="0" mesh="right_thigh_pitch_link" />
              <geom name="right_thigh_pitch_link.STL" size="0.085878 0.124911" pos="-0.00212327 0.0301596 -0.167056" quat="0.999971 0.00269833 0.00706272 0" type="cylinder" group="3" rgba="0.8 0.3 0.3 0.4" />
              <body name="right_shank_pitch_link" pos="0 0.0213 -0.36">
                <inertial pos="0.00172 3.024e-05 -0.1128" quat="0.770863 0.00710629 -0.00190193 0.636959" mass="1.93" diaginertia="0.00991496 0.00990498 0.000958362" />
                <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.752941 0.752941 0.752941 1" density="0" mesh="right_shank_pitch_link" />
                <geom name="right_shank_pitch_link.STL" size="0.0533211 0.0903841" pos="-1.65901e-05 -0.000842557 -0.174699" type="cylinder" group="3" rgba="0.8 0.3 0.3 0.4" />
                <body name="right_foot_pitch_link" pos="0 0 -0.34">
                  <inertial pos="0.0284 -0.00121 -0.0293" quat="-0.00543905 0.735629 -0.00968427 0.677293" mass="0.538" diaginertia="0.00248439 0.00231997 0.000379631" />
                  <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.752941 0.752941 0.752941 1" density="0" mesh="right_foot_pitch_link" />
                  <body name="right_foot_roll_link">
                    <inertial pos="0.0284 -0.00121 -0.0293" quat="-0.00543905 0.735629 -0.00968427 0.677293" mass="0.538" diaginertia="0.00248439 0.00231997 0.000379631" />
                    <geom pos="-2.498e-16 9.32414e-18 2.63678e-16" quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.752941 0.752941 0.752941 1" density="0" mesh="right_foot_roll_link" />
                    <geom name="r_foot_1" size="0.02 0.12" pos="0.05 0.02 -0.035" quat="0.707105 0 0.707108 0" type="cylinder" group="3" rgba="0.8 0.3 0.3 0.4" />
                    <geom name="r_foot_2" size="0.02 0.12" pos="0.05 -0.02 -0.035" quat="0.707105 0 0.707108 0" type="cylinder" group="3" rgba="0.8 0.3 0.3 0.4" />
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
        <body name="waist_yaw_link">
          <inertial pos="-0.002641 -0.009332 0.05066" quat="0.967239 0.191378 -0.0307135 0.163948" mass="1.49" diaginertia="0.00303371 0.00290717 0.00146913" />
          <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.752941 0.752941 0.752941 1" density="0" mesh="waist_yaw_link" />
          <body name="waist_pitch_link" pos="0 0 0.0873">
            <inertial pos="0.00451 -0.00439 0.0406" quat="0.531996 0.0125456 0.0669515 0.844003" mass="1.62" diaginertia="0.0045927 0.00458165 0.00180365" />
            <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.752941 0.752941 0.752941 1" density="0" mesh="waist_pitch_link" />
            <body name="waist_roll_link" pos="0 0 0.081">
              <inertial pos="0.01038 -1.48e-06 0.01312" quat="0.31535 0.63338 0.631998 0.31617" mass="0.91" diaginertia="0.001226 0.00120045 0.000886551" />
              <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.752941 0.752941 0.752941 1" density="0" mesh="waist_roll_link" />
              <body name="torso_link" pos="-0.00414 0 0.16071">
                <inertial pos="-0.00667 0.0001533 0.01837" quat="0.998658 0.00114289 0.0517712 0.000838221" mass="6.4" diaginertia="0.0417958 0.03127 0.0253542" />
                <geom type="mesh" contype="0" conaffinity="0" group="1" rgba="0.752941 0.752941 0.752941 1" density="0" mesh="torso_link" />
                <geom name="torso_link.STL" size="0.127427 0.080193" pos="-0.0158159 0.00519537 -0.0125205" type="cylinder" group="3" rgba="0.8 0.3 0.3 0.4" />
                <site name="head_anchor" size="0.008" pos="0.12 0 0.295" group="4" />
                <body name="left_upper_arm_pitch_link" pos="0 0.10111 0.047149" quat="0.976296 0.216438 0 0">
                  <inertial pos="0.00323 0.05324 0.000192" quat="0.707075 0.706425 -0.0197517 -0.0248717" mass="0.81" diaginertia="0.00203012 0.001957 0.000493887" />
                  <joint name="left_shoulder_pitch_joint" range="-2.79 1.92" actuatorfrcrange="-38 38" armature="0.02" damping="1" axis="0 1 0" />
                  <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.752941 0.752941 0.752941 1" density="0" mesh="left_upper_arm_pitch_link" />
                  <body name="left_upper_arm_roll_link" pos="0 0.09515 0" quat="0.976296 -0.216438 0 0">
                    <inertial pos="0.003427 0.01466 -0.02316" quat="0.893873 0.258142 0.0928721 -0.354583" mass="0.5" diaginertia="0.000886251 0.000862243 0.000234106" />
                    <joint name="left_shoulder_roll_joint" range="-0.57 3.27" actuatorfrcrange="-38 38" armature="0.02" damping="1" axis="1 0 0" />
                    <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.752941 0.752941 0.752941 1" density="0" mesh="left_upper_arm_roll_link" />
                    <body name="left_upper_arm_yaw_link" pos="0 0.04 -0.07095">
                      <inertial pos="5.47e-05 0.002013 -0.0852" quat="0.999468 0.0150745 0.000700881 -0.0289205" mass="0.55" diaginertia="0.00354401 0.00353998 0.000248202" />
                      <joint name="left_shoulder_yaw_joint" range="-2.97 2.97" actuatorfrcrange="-30 30" armature="0.02" damping="1" />
                      <geom pos="1.89735e-19 -3.46945e-18 3.46945e-16" quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.752941 0.752941 0.752941 1" density="0" mesh="left_upper_arm_yaw_link" />
                      <geom name="left_upper_arm_yaw_link.STL" size="0.0362332 0.084942" pos="3.94854e-05 -0.00089429 -0.07934" quat="0.00803418 -0.995528 0.0941277 0" type="cylinder" group="3" rgba="0.8 0.3 0.3 0.4" />
                      <body name="left_lower_arm_pitch_link" pos="0 0 -0.1751">
                        <inertial pos="3.31e-06 0.007846 -0.02549" quat="0.703002 -0.0891082 0.0889249 0.699957" mass="0.32" diaginertia="0.000297331 0.0002916 9.64688e-05" />
                        <joint name="left_elbow_pitch_joint" range="-2.27 2.27" actuatorfrcrange="-30 30" armature="0.02" damping="1" axis="0 1 0" />
                        <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.752941 0.752941 0.752941 1" density="0" mesh="left_lower_arm_pitch_link" />
                        <body name="left_hand_yaw_link" pos="0 5.033e-05 -0.05395">
                          <inertial pos="-2.923e-05 0.002124 -0.06117" quat="0.998548 0.00515378 -0.00372054 0.0534915" mass="0.89" diaginertia="0.00186712 0.00186313 0.00032085" />
                          <joint name="left_wrist_yaw_joint" range="-2.97 2.97" actuatorfrcrange="-10.2 10.2" armature="0.02" damping="1" />
                          <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.752941 0.752941 0.752941 1" density="0" mesh="left_hand_yaw_link" />
                          <geom name="left_hand_yaw_link.STL" size="0.0415719 0.0695937" pos="0.00108925 -0.00154111 -0.0760429" type="cylinder" group="3" rgba="0.8 0.3 0.3 0.4" />
                          <body name="left_hand_roll_link" pos="0 0 -0.18765">
                            <inertial pos="0 0.001292 -0.01174" quat="0.579981 0.404502 0.579981 0.404502" mass="0.02955" diaginertia="1.01694e-05 8.75063e-06 5.38e-06" />
                            <joint name="left_wrist_roll_joint" range="-0.87 0.96" actuatorfrcrange="-3.95 3.95" armature="0.02" damping="1" axis="1 0 0" />
                            <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.752941 0.752941 0.752941 1" density="0" mesh="left_hand_roll_link" />
                            <body name="left_hand_pitch_link">
                              <inertial pos="0 0.001292 -0.01174" quat="0.579981 0.404502 0.579981 0.404502" mass="0.02955" diaginertia="1.01694e-05 8.75063e-06 5.38e-06" />
                              <joint name="left_wrist_pitch_joint" range="-0.61 0.61" actuatorfrcrange="-3.95 3.95" armature="0.02" damping="1" axis="0 1 0" />
                              <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.752941 0.752941 0.752941 1" density="0" mesh="left_hand_pitch_link" />
                              <site name="left_end_effector_link" pos="0 0 -0.023" group="4" />
                              <site name="left_ee" size="0.008" pos="0 0 -0.023" quat="0.5 -0.5 0.5 0.5" group="4" />
                              <body name="left_gripper_link" childclass="left_gripper" pos="0 0 -0.023" quat="0.5 -0.5 0.5 0.5">
                                <geom name="left_flange_visual" class="left_gripper_visual" size="0.03 0.004" pos="0.004 0 0" quat="0.707107 0 0.707107 0" type="cylinder" rgba="0.3 0.3 0.32 1" />
                                <geom name="left_palm_visual" class="left_gripper_visual" size="0.04 0.05 0.022" pos="0.048 0 0" />
                                <geom name="left_rail_visual" class="left_gripper_visual" size="0.002 0.055 0.01" pos="0.09 0 0" rgba="0.3 0.3 0.32 1" />
                                <geom name="left_palm" class="left_gripper_collision" size="0.046 0.055 0.022" pos="0.046 0 0" mass="0.42" />
                                <site name="left_grasp" size="0.006" pos="0.13 0 0" rgba="0 0.8 1 1" />
                                <body name="left_finger_a_link" pos="0.092 0 0">
                                  <joint name="left_gripper_joint" class="left_gripper_finger" axis="0 1 0" />
                                  <geom name="left_finger_a_visual" class="left_gripper_visual" size="0.03 0.006 0.012" pos="0.03 0.006 0" rgba="0.12 0.12 0.14 1" />
                                  <geom name="left_finger_a" class="left_gripper_finger" size="0.03 0.006 0.012" pos="0.03 0.006 0" mass="0.055" />
                                  <site name="left_jaw_a_pad" pos="0.038 0 0" rgba="1 0.3 0.3 1" />
                                </body>
                                <body name="left_finger_b_link" pos="0.092 0 0">
                                  <joint name="left_gripper_mimic_joint" class="left_gripper_finger" axis="0 -1 0" />
                                  <geom name="left_finger_b_visual" class="left_gripper_visual" size="0.03 0.006 0.012" pos="0.03 -0.006 0" rgba="0.12 0.12 0.14 1" />
                                  <geom name="left_finger_b" class="left_gripper_finger" size="0.03 0.006 0.012" pos="0.03 -0.006 0" mass="0.055" />
                                  <site name="left_jaw_b_pad" pos="0.038 0 0" rgba="1 0.3 0.3 1" />
                                </body>
                              </body>
                            </body>
                          </body>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
                <body name="right_upper_arm_pitch_link" pos="0 -0.10111 0.047149" quat="0.976296 -0.216438 0 0">
                  <inertial pos="0.00324 -0.0533 0.000185" quat="0.7064 0.707006 0.0228605 0.0248708" mass="0.81" diaginertia="0.00203703 0.00196 0.000491967" />
                  <joint name="right_shoulder_pitch_joint" range="-2.79 1.92" actuatorfrcrange="-38 38" armature="0.02" damping="1" axis="0 1 0" />
                  <geom pos="1.0842e-18 2.77556e-16 -1.46367e-18" quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.752941 0.752941 0.752941 1" density="0" mesh="right_upper_arm_pitch_link" />
                  <body name="right_upper_arm_roll_link" pos="0 -0.09515 0" quat="0.976296 0.216438 0 0">
                    <inertial pos="0.00342 -0.0147 -0.0232" quat="0.892464 -0.257881 0.09389 0.358036" mass="0.5" diaginertia="0.000886565 0.000862499 0.000234036" />
                    <joint name="right_shoulder_roll_joint" range="-3.27 0.57" actuatorfrcrange="-38 38" armature="0.02" damping="1" axis="1 0 0" />
                    <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.752941 0.752941 0.752941 1" density="0" mesh="right_upper_arm_roll_link" />
                    <body name="right_upper_arm_yaw_link" pos="0 -0.04 -0.07095">
                      <inertial pos="7.6e-05 -0.002032 -0.08519" quat="0.999725 -0.0150371 -4.36927e-05 -0.0179929" mass="0.55" diaginertia="0.00354301 0.00353897 0.000248224" />
                      <joint name="right_shoulder_yaw_joint" range="-2.97 2.97" actuatorfrcrange="-30 30" armature="0.02" damping="1" />
                      <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.752941 0.752941 0.752941 1" density="0" mesh="right_upper_arm_yaw_link" />
                      <geom name="right_upper_arm_yaw_link.STL" size="0.0362332 0.084942" pos="3.94854e-05 0.00089429 -0.07934" type="cylinder" group="3" rgba="0.8 0.3 0.3 0.4" />
                      <body name="right_lower_arm_pitch_link" pos="0 0 -0.1751">
                        <inertial pos="-1.69e-06 -0.007855 -0.02549" quat="0.702814 0.0890956 -0.0887771 0.700167" mass="0.32" diaginertia="0.000297199 0.0002914 9.65012e-05" />
                        <joint name="right_elbow_pitch_joint" range="-2.27 2.27" actuatorfrcrange="-30 30" armature="0.02" damping="1" axis="0 1 0" />
                        <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.752941 0.752941 0.752941 1" density="0" mesh="right_lower_arm_pitch_link" />
                        <body name="right_hand_yaw_link" pos="0 -5.033e-05 -0.05395">
                          <inertial pos="3.9e-05 -0.00212 -0.06117" quat="0.998577 -0.00525175 0.0038124 0.0529257" mass="0.89" diaginertia="0.00186612 0.00186214 0.00032084" />
                          <joint name="right_wrist_yaw_joint" range="-2.97 2.97" actuatorfrcrange="-10.2 10.2" armature="0.02" damping="1" />
                          <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.752941 0.752941 0.752941 1" density="0" mesh="right_hand_yaw_link" />
                          <geom name="right_hand_yaw_link.STL" size="0.0415719 0.0695937" pos="0.00108925 0.000641114 -0.0760429" type="cylinder" group="3" rgba="0.8 0.3 0.3 0.4" />
                          <body name="right_hand_roll_link" pos="0 0 -0.18765">
                            <inertial pos="0 -0.00129 -0.0117" quat="0.404502 0.579981 0.404502 0.579981" mass="0.0295" diaginertia="1.01694e-05 8.75063e-06 5.38e-06" />
                            <joint name="right_wrist_roll_joint" range="-0.96 0.87" actuatorfrcrange="-3.95 3.95" armature="0.02" damping="1" axis="1 0 0" />
                            <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.752941 0.752941 0.752941 1" density="0" mesh="right_hand_roll_link" />
                            <body name="right_hand_pitch_link">
                              <inertial pos="0 -0.00129 -0.0117" quat="0.404502 0.579981 0.404502 0.579981" mass="0.0295" diaginertia="1.01694e-05 8.75063e-06 5.38e-06" />
                              <joint name="right_wrist_pitch_joint" range="-0.61 0.61" actuatorfrcrange="-3.95 3.95" armature="0.02" damping="1" axis="0 1 0" />
                              <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.752941 0.752941 0.752941 1" density="0" mesh="right_hand_pitch_link" />
                              <site name="right_end_effector_link" pos="0 0 -0.023" group="4" />
                              <site name="right_ee" size="0.008" pos="0 0 -0.023" quat="0.5 0.5 0.5 -0.5" group="4" />
                              <body name="right_gripper_link" childclass="right_gripper" pos="0 0 -0.023" quat="0.5 0.5 0.5 -0.5">
                                <geom name="right_flange_visual" class="right_gripper_visual" size="0.03 0.004" pos="0.004 0 0" quat="0.707107 0 0.707107 0" type="cylinder" rgba="0.3 0.3 0.32 1" />
                                <geom name="right_palm_visual" class="right_gripper_visual" size="0.04 0.05 0.022" pos="0.048 0 0" />
                                <geom name="right_rail_visual" class="right_gripper_visual" size="0.002 0.055 0.01" pos="0.09 0 0" rgba="0.3 0.3 0.32 1" />
                                <geom name="right_palm" class="right_gripper_collision" size="0.046 0.055 0.022" pos="0.046 0 0" mass="0.42" />
                                <site name="right_grasp" size="0.006" pos="0.13 0 0" rgba="0 0.8 1 1" />
                                <body name="right_finger_a_link" pos="0.092 0 0">
                                  <joint name="right_gripper_joint" class="right_gripper_finger" axis="0 1 0" />
                                  <geom name="right_finger_a_visual" class="right_gripper_visual" size="0.03 0.006 0.012" pos="0.03 0.006 0" rgba="0.12 0.12 0.14 1" />
                                  <geom name="right_finger_a" class="right_gripper_finger" size="0.03 0.006 0.012" pos="0.03 0.006 0" mass="0.055" />
                                  <site name="right_jaw_a_pad" pos="0.038 0 0" rgba="1 0.3 0.3 1" />
                                </body>
                                <body name="right_finger_b_link" pos="0.092 0 0">
                                  <joint name="right_gripper_mimic_joint" class="right_gripper_finger" axis="0 -1 0" />
                                  <geom name="right_finger_b_visual" class="right_gripper_visual" size="0.03 0.006 0.012" pos="0.03 -0.006 0" rgba="0.12 0.12 0.14 1" />
                                  <geom name="right_finger_b" class="right_gripper_finger" size="0.03 0.006 0.012" pos="0.03 -0.006 0" mass="0.055" />
                                  <site name="right_jaw_b_pad" pos="0.038 0 0" rgba="1 0.3 0.3 1" />
                                </body>
                              </body>
                            </body>
                          </body>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
                <body name="head_yaw_link" pos="0 0 0.17339">
                  <inertial pos="-0.0001367 -0.000134 0.05313" quat="0.698092 -0.00588511 -0.00754882 0.715944" mass="0.45" diaginertia="0.000769225 0.000735883 0.000168892" />
                  <joint name="head_yaw_joint" range="-2.71 2.71" actuatorfrcrange="-3.95 3.95" armature="0.01" damping="0.5" />
                  <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.752941 0.752941 0.752941 1" density="0" mesh="head_yaw_link" />
                  <body name="head_roll_link" pos="0 -0.00105 0.14195">
                    <inertial pos="-3e-05 0.01418 -0.00267" quat="0.351424 0.150118 -0.834883 0.396152" mass="0.1267" diaginertia="2.08875e-05 2.00047e-05 1.56779e-05" />
                    <joint name="head_roll_joint" range="-0.35 0.35" actuatorfrcrange="-3.95 3.95" armature="0.01" damping="0.5" axis="1 0 0" />
                    <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.752941 0.752941 0.752941 1" density="0" mesh="head_roll_link" />
                    <body name="head_pitch_link">
                      <inertial pos="0.02654 0.002225 -0.01063" quat="0.0180722 0.851262 -0.0107447 0.52432" mass="0.45" diaginertia="0.00165781 0.00141479 0.000966401" />
                      <joint name="head_pitch_joint" range="-0.87 0.87" actuatorfrcrange="-3.95 3.95" armature="0.01" damping="0.5" axis="0 1 0" />
                      <geom pos="-3.26128e-16 4.55365e-18 1.38778e-16" quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.752941 0.752941 0.752941 1" density="0" mesh="head_pitch_link" />
                      <geom name="head_pitch_link.STL" size="0.108687" pos="0.0182811 0 -0.013362" group="3" rgba="0.8 0.3 0.3 0.4" />
                      <site name="head_camera" size="0.008" pos="0.12 0 -0.02" group="4" />
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
        <body name="IMU_link" pos="-0.064772 0 -0.0596">
          <inertial pos="-0.0003275 0 -0.005737" quat="0 0.687028 0 0.726631" mass="0.05" diaginertia="1.44301e-05 1.199e-05 1.12099e-05" />
          <geom quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" group="1" rgba="0.752941 0.752941 0.752941 1" density="0" mesh="IMU_link" />
        </body>
      </body>
    </body>
  </worldbody>
  <contact>
    <exclude body1="left_finger_a_link" body2="left_finger_b_link" />
    <exclude body1="right_finger_a_link" body2="right_finger_b_link" />
  </contact>
</mujoco>
