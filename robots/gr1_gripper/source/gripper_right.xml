<mujoco model="right_gripper">
  <!-- A 1-DoF parallel-jaw gripper for the Fourier GR-1's right wrist (the paper's GR-1 carries
       grippers; fourier-robot-descriptions ships none). Authored for studio: attached to
       right_hand_pitch_link by robots/gr1_gripper/import.toml, where the URDF's
       right_end_effector_link sits (0.023 m below the wrist axes).
       Frame of right_gripper_link: the studio's hand convention (x toward the fingers, down the
       forearm; z out of the back of the hand; the recipe puts right_ee here). The jaws slide
       along y: right_gripper_joint drives jaw a, right_gripper_mimic_joint follows it (the
       equality becomes robot.toml's [hand] coupling on import), so the opening is 2 q, 0..0.08 m.
       Visual boxes (contype 0, conaffinity 0) are drawn; the collision boxes carry the mass and
       are hidden (group 3). -->
  <compiler angle="radian" autolimits="true"/>
  <default>
    <default class="right_gripper">
      <default class="right_gripper_visual">
        <geom type="box" contype="0" conaffinity="0" group="1" density="0" rgba="0.85 0.85 0.88 1"/>
      </default>
      <default class="right_gripper_collision">
        <geom type="box" group="3" condim="4" friction="1.2 0.02 0.0001" solref="0.004 1" rgba="0.8 0.3 0.3 0.4"/>
      </default>
      <default class="right_gripper_finger">
        <joint type="slide" range="0 0.04" armature="0.01" damping="2" frictionloss="0.05"/>
        <geom type="box" group="3" condim="4" friction="1.5 0.02 0.0001" solref="0.004 1" rgba="0.8 0.3 0.3 0.4"/>
      </default>
      <site type="sphere" size="0.005" group="3"/>
    </default>
  </default>
  <worldbody>
    <body name="right_gripper_link" childclass="right_gripper" pos="0 0 -0.023" quat="0.5 0.5 0.5 -0.5">
      <geom name="right_flange_visual" class="right_gripper_visual" type="cylinder" pos="0.004 0 0" quat="0.7071068 0 0.7071068 0" size="0.03 0.004" rgba="0.3 0.3 0.32 1"/>
      <geom name="right_palm_visual" class="right_gripper_visual" pos="0.048 0 0" size="0.04 0.05 0.022"/>
      <geom name="right_rail_visual" class="right_gripper_visual" pos="0.09 0 0" size="0.002 0.055 0.01" rgba="0.3 0.3 0.32 1"/>
      <geom name="right_palm" class="right_gripper_collision" pos="0.046 0 0" size="0.046 0.055 0.022" mass="0.42"/>
      <body name="right_finger_a_link" pos="0.092 0 0">
        <joint name="right_gripper_joint" class="right_gripper_finger" axis="0 1 0"/>
        <geom name="right_finger_a_visual" class="right_gripper_visual" pos="0.03 0.006 0" size="0.03 0.006 0.012" rgba="0.12 0.12 0.14 1"/>
        <geom name="right_finger_a" class="right_gripper_finger" pos="0.03 0.006 0" size="0.03 0.006 0.012" mass="0.055"/>
        <!-- on the inner face of the pad, 0.13 m from the flange like the stand-in's -->
        <site name="right_jaw_a_pad" pos="0.038 0 0" rgba="1 0.3 0.3 1"/>
      </body>
      <body name="right_finger_b_link" pos="0.092 0 0">
        <joint name="right_gripper_mimic_joint" class="right_gripper_finger" axis="0 -1 0"/>
        <geom name="right_finger_b_visual" class="right_gripper_visual" pos="0.03 -0.006 0" size="0.03 0.006 0.012" rgba="0.12 0.12 0.14 1"/>
        <geom name="right_finger_b" class="right_gripper_finger" pos="0.03 -0.006 0" size="0.03 0.006 0.012" mass="0.055"/>
        <site name="right_jaw_b_pad" pos="0.038 0 0" rgba="1 0.3 0.3 1"/>
      </body>
      <!-- midway between the pads -->
      <site name="right_grasp" pos="0.13 0 0" size="0.006" rgba="0 0.8 1 1"/>
    </body>
  </worldbody>
  <contact>
    <!-- the fingers meet at q = 0 -->
    <exclude body1="right_finger_a_link" body2="right_finger_b_link"/>
  </contact>
  <equality>
    <joint name="right_gripper_coupling" joint1="right_gripper_mimic_joint" joint2="right_gripper_joint" polycoef="0 1 0 0 0" solref="0.005 1"/>
  </equality>
</mujoco>
