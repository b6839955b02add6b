<!--
  Test scene "clutter": a table with boxes of different heights, some behind others.

  Hidden: a tall box (back_tower) and a low box (back_low) stand behind the front boxes
  (mostly occluded: the three derived start views see a sliver of each), and a floor
  lamp (lamp_post, lamp_arm, lamp_head) rises behind and beside the base with its head
  (r = 6 cm) hanging at z = 0.72 m over the forearm, 7 cm clear of it at home, above and
  behind every view of the wrist camera (no start view sees any part of the lamp).  Visible: the table, the front boxes (front_tall,
  front_wide, front_small) and the target box.  Scene format: docs/scenes.md.
-->
<mujoco model="clutter">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast"/>
  <visual>
    <global offwidth="640" offheight="480"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5" specular="0 0 0"/>
    <quality shadowsize="0"/>
    <map znear="0.01" zfar="20"/>
  </visual>
  <statistic center="0.5 0 0.5" extent="1.5"/>
  <custom>
    <numeric name="plane_extent" data="1.4"/>
  </custom>
  <asset>
    <texture name="floor" type="2d" builtin="checker" rgb1="0.55 0.55 0.55" rgb2="0.40 0.40 0.42" width="128" height="128"/>
    <material name="floor" texture="floor" texrepeat="8 8" texuniform="true"/>
    <texture name="checker_box" type="2d" builtin="checker" rgb1="0.95 0.55 0.10" rgb2="0.95 0.95 0.90" width="64" height="64"/>
    <material name="checker_box" texture="checker_box" texrepeat="3 3"/>
  </asset>
  <worldbody>
    <light name="top" pos="0.5 0 2.2" dir="0 0 -1" directional="true" diffuse="0.5 0.5 0.5"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="floor"/>
    <site name="robot_mount" pos="0 0 0" size="0.01"/>
    <camera name="overview" pos="-0.9 -1.3 1.5" xyaxes="0.82 -0.57 0 0.3 0.43 0.85" fovy="55"/>

    <!-- the table: top at z = 0.20, front edge at x = 0.55 -->
    <geom name="table" type="box" pos="0.80 0 0.10" size="0.25 0.50 0.10" rgba="0.62 0.50 0.40 1"/>
    <geom name="front_tall" type="box" pos="0.66 0.12 0.42" size="0.05 0.08 0.22" material="checker_box"/>
    <geom name="front_wide" type="box" pos="0.67 -0.22 0.30" size="0.05 0.12 0.10" rgba="0.20 0.45 0.85 1"/>
    <geom name="front_small" type="box" pos="0.63 -0.02 0.25" size="0.04 0.04 0.05" rgba="0.85 0.12 0.10 1"/>
    <geom name="target_box" type="box" pos="0.81 -0.04 0.27" size="0.04 0.04 0.07" rgba="0.10 0.75 0.65 1"/>
    <site name="target" pos="0.81 -0.04 0.40" size="0.015" rgba="1 1 0 0.5" group="5"/>

    <!-- hidden: behind the front boxes -->
    <geom name="back_tower" type="box" pos="0.84 0.14 0.50" size="0.06 0.07 0.30" rgba="0.30 0.30 0.32 1"/>
    <geom name="back_low" type="box" pos="0.85 -0.24 0.26" size="0.05 0.06 0.06" rgba="0.45 0.25 0.10 1"/>
    <!-- hidden: a floor lamp behind and beside the base, its head hanging over the forearm -->
    <geom name="lamp_post" type="cylinder" pos="-0.05 -0.34 0.52" size="0.025 0.52" rgba="0.15 0.15 0.15 1"/>
    <geom name="lamp_arm" type="capsule" fromto="-0.05 -0.34 1.04 0.30 -0.03 0.80" size="0.025" rgba="0.15 0.15 0.15 1"/>
    <geom name="lamp_head" type="sphere" pos="0.30 -0.03 0.72" size="0.06" rgba="0.95 0.90 0.60 1"/>
  </worldbody>
</mujoco>
