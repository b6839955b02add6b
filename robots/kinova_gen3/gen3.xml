<!--
  Kinova Gen3 7-DoF (with the vision module), kinova_splat's own model.

  Kinematics (joint origins and axes), position limits, masses, centres of mass and
  inertias are the facts of Kinova's published description of the arm.  The geometry
  is the project's own: capsules (and one cylinder for the base) that cover each link
  conservatively; tools/fit_collision.py fitted them and
  tests/robot/test_official_reference.py checks that every vertex of Kinova's link
  meshes lies inside them.

  This one file is the single source of truth for MuJoCo and Pinocchio
  (pin.buildModelFromMJCF).  Velocity limits, the collision spheres of the barriers,
  the self-collision pairs and the named configurations live beside it in robot.toml.

  Conventions: angles in radians; quaternions (w, x, y, z).  Sites that become
  Pinocchio frames: end_effector, camera_color_frame and camera_depth_frame (OpenCV
  optical axes: x right, y down, z forward).  The MuJoCo camera "wrist" sits at
  camera_color_frame and looks down its own -z (MuJoCo convention).
  Geom group 1 = robot (hidden in wrist-camera renders).
-->
<mujoco model="kinova_gen3">
  <compiler angle="radian" autolimits="true"/>
  <option integrator="implicitfast"/>

  <default>
    <default class="gen3">
      <joint damping="0.5" armature="0.05"/>
      <geom group="1" contype="1" conaffinity="1" condim="3" rgba="0.72 0.74 0.78 1"/>
      <site group="4" size="0.004" rgba="1 0.2 0.2 0.6"/>
      <default class="large_actuator">
        <position kp="3000" kv="120" forcerange="-105 105"/>
      </default>
      <default class="small_actuator">
        <position kp="800" kv="40" forcerange="-52 52"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="base_link" childclass="gen3">
      <inertial pos="-0.000648 -0.000166 0.084487" mass="1.697"
        fullinertia="0.004622 0.004495 0.002079 9e-06 6e-05 9e-06"/>
      <geom name="base_link_c0" type="cylinder" pos="0 0 0.08575" size="0.0553 0.08575"/>
      <body name="shoulder_link" pos="0 0 0.15643" quat="0 1 0 0" gravcomp="1">
        <inertial pos="-2.3e-05 -0.010364 -0.07336" mass="1.3773"
          fullinertia="0.00457 0.004831 0.001409 1e-06 2e-06 0.000448"/>
        <joint name="joint_1"/>
        <geom name="shoulder_link_c0" type="capsule" fromto="0 -0.0078 -0.1284 0 0 -0.0326" size="0.0543"/>
        <body name="half_arm_1_link" pos="0 0.005375 -0.12838" quat="1 1 0 0" gravcomp="1">
          <inertial pos="-4.4e-05 -0.09958 -0.013278" mass="1.1636"
            fullinertia="0.011088 0.001072 0.011255 5e-06 0 -0.000691"/>
          <joint name="joint_2" range="-2.24 2.24"/>
          <geom name="half_arm_1_link_c0" type="capsule" fromto="-0.0004 0.0033 -0.0197 0 -0.2125 -0.0063" size="0.0485"/>
          <body name="half_arm_2_link" pos="0 -0.21038 -0.006375" quat="1 -1 0 0" gravcomp="1">
            <inertial pos="-4.4e-05 -0.006641 -0.117892" mass="1.1636"
              fullinertia="0.010932 0.011127 0.001043 0 -7e-06 0.000606"/>
            <joint name="joint_3"/>
            <geom name="half_arm_2_link_c0" type="capsule" fromto="0 -0.0043 -0.2154 0.0011 -0.0004 -0.0279" size="0.0528"/>
            <body name="forearm_link" pos="0 0.006375 -0.21038" quat="1 1 0 0" gravcomp="1">
              <inertial pos="-1.8e-05 -0.075478 -0.015006" mass="0.9302"
                fullinertia="0.008147 0.000631 0.008316 -1e-06 0 -0.0005"/>
              <joint name="joint_4" range="-2.57 2.57"/>
              <geom name="forearm_link_c0" type="capsule" fromto="0 0.0038 -0.0194 0 -0.0566 -0.0293" size="0.0483"/>
              <geom name="forearm_link_c1" type="capsule" fromto="0 -0.2078 -0.0064 0 -0.1152 -0.0148" size="0.0382"/>
              <body name="spherical_wrist_1_link" pos="0 -0.20843 -0.006375" quat="1 -1 0 0" gravcomp="1">
                <inertial pos="1e-06 -0.009432 -0.063883" mass="0.6781"
                  fullinertia="0.001596 0.001607 0.000399 0 0 0.000256"/>
                <joint name="joint_5"/>
                <geom name="spherical_wrist_1_link_c0" type="capsule" fromto="0 -0.0129 -0.1059 0 0 -0.0298" size="0.0440"/>
                <body name="spherical_wrist_2_link" pos="0 0.00017505 -0.10593" quat="1 1 0 0" gravcomp="1">
                  <inertial pos="1e-06 -0.045483 -0.00965" mass="0.6781"
                    fullinertia="0.001641 0.00041 0.001641 0 0 -0.000278"/>
                  <joint name="joint_6" range="-2.09 2.09"/>
                  <geom name="spherical_wrist_2_link_c0" type="capsule" fromto="0 -0.001 -0.0197 0 -0.1006 -0.0001" size="0.0400"/>
                  <body name="bracelet_link" pos="0 -0.10593 -0.00017505" quat="1 -1 0 0" gravcomp="1">
                    <inertial pos="-0.000281 -0.011402 -0.029798" mass="0.5006"
                      fullinertia="0.000587 0.000369 0.000609 3e-06 3e-06 0.000118"/>
                    <joint name="joint_7"/>
                    <geom name="bracelet_link_c0" type="capsule" fromto="0.0001 -0.0558 -0.0532 0 0.0003 -0.0358" size="0.0481"/>
                    <site name="end_effector" pos="0 0 -0.061525" quat="0 1 0 0"/>
                    <site name="camera_color_frame" pos="0 -0.05639 -0.058475" quat="0 0 1 0"/>
                    <site name="camera_depth_frame" pos="0.0275 -0.066 -0.058475" quat="0 0 1 0"/>
                    <camera name="wrist" pos="0 -0.05639 -0.058475" quat="0 0 0 1" fovy="41.83792730009236"
                      resolution="640 480"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <contact>
    <!-- Kinova's SRDF: link pairs that are adjacent or can never collide. -->
    <exclude body1="bracelet_link" body2="forearm_link"/>
    <exclude body1="bracelet_link" body2="spherical_wrist_1_link"/>
    <exclude body1="bracelet_link" body2="spherical_wrist_2_link"/>
    <exclude body1="forearm_link" body2="half_arm_1_link"/>
    <exclude body1="forearm_link" body2="half_arm_2_link"/>
    <exclude body1="forearm_link" body2="shoulder_link"/>
    <exclude body1="forearm_link" body2="spherical_wrist_1_link"/>
    <exclude body1="forearm_link" body2="spherical_wrist_2_link"/>
    <exclude body1="forearm_link" body2="base_link"/>
    <exclude body1="half_arm_1_link" body2="half_arm_2_link"/>
    <exclude body1="half_arm_1_link" body2="shoulder_link"/>
    <exclude body1="half_arm_1_link" body2="spherical_wrist_1_link"/>
    <exclude body1="half_arm_1_link" body2="spherical_wrist_2_link"/>
    <exclude body1="half_arm_1_link" body2="base_link"/>
    <exclude body1="half_arm_2_link" body2="shoulder_link"/>
    <exclude body1="half_arm_2_link" body2="spherical_wrist_1_link"/>
    <exclude body1="half_arm_2_link" body2="spherical_wrist_2_link"/>
    <exclude body1="half_arm_2_link" body2="base_link"/>
    <exclude body1="shoulder_link" body2="spherical_wrist_1_link"/>
    <exclude body1="shoulder_link" body2="spherical_wrist_2_link"/>
    <exclude body1="shoulder_link" body2="base_link"/>
    <exclude body1="spherical_wrist_1_link" body2="spherical_wrist_2_link"/>
  </contact>

  <actuator>
    <position class="large_actuator" name="joint_1" joint="joint_1"/>
    <position class="large_actuator" name="joint_2" joint="joint_2" ctrlrange="-2.24 2.24"/>
    <position class="large_actuator" name="joint_3" joint="joint_3"/>
    <position class="large_actuator" name="joint_4" joint="joint_4" ctrlrange="-2.57 2.57"/>
    <position class="small_actuator" name="joint_5" joint="joint_5"/>
    <position class="small_actuator" name="joint_6" joint="joint_6" ctrlrange="-2.09 2.09"/>
    <position class="small_actuator" name="joint_7" joint="joint_7"/>
  </actuator>
</mujoco>
