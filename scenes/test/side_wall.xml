<!--
  Test scene "side_wall": a table in front, a wall and a cabinet beside the base.

  Hidden: a wall (side_wall) parallel to the arm's forward axis 0.21 m to its left, from
  behind the base to x = 0.48 m (just short of the table), with a shelf board on it
  (wall_shelf, z = 0.62 m, reaching to 0.135 m from the arm's plane, x < 0.35 m), and a
  waist-high cabinet (side_cabinet, top at z = 0.62 m) 0.20 m to the right of the base:
  the forearm and wrist swing into them (the shelf's edge, the wall's end, the cabinet's
  top edge) when the arm turns toward the ends of the wide table.  The three derived
  start views see only the wall's end below the table top's height (x > 0.4 m,
  z < 0.43 m); the shelf and the cabinet, above and beside the forward cone, stay unseen.  Visible: the table and the objects on it (the target can).
  Scene format: docs/scenes.md.
-->
<mujoco model="side_wall">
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
    <texture name="brick" type="2d" builtin="checker" rgb1="0.70 0.35 0.25" rgb2="0.60 0.28 0.20" width="64" height="64"/>
    <material name="brick" texture="brick" texrepeat="6 6"/>
  </asset>
  <worldbody>
    <light name="top" pos="0.5 0 2.2" dir="0 0 -1" directional="true" diffuse="0.5 0.5 0.5"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="floor"/>
    <site name="robot_mount" pos="0 0 0" size="0.01"/>
    <camera name="overview" pos="-0.9 -1.3 1.5" xyaxes="0.82 -0.57 0 0.3 0.43 0.85" fovy="55"/>

    <!-- the table: top at z = 0.25, front edge at x = 0.50, wide (|y| < 0.7) -->
    <geom name="table" type="box" pos="0.70 0 0.125" size="0.20 0.70 0.125" rgba="0.75 0.75 0.70 1"/>
    <geom name="can" type="cylinder" pos="0.66 0.05 0.31" size="0.035 0.06" rgba="0.10 0.55 0.85 1"/>
    <geom name="block" type="box" pos="0.72 -0.34 0.33" size="0.06 0.06 0.08" rgba="0.85 0.40 0.65 1"/>
    <geom name="dome" type="ellipsoid" pos="0.70 0.52 0.30" size="0.06 0.06 0.05" rgba="0.95 0.85 0.10 1"/>
    <geom name="plate" type="cylinder" pos="0.62 0.30 0.26" size="0.07 0.01" rgba="0.90 0.90 0.95 1"/>
    <site name="target" pos="0.66 0.05 0.41" size="0.015" rgba="1 1 0 0.5" group="5"/>

    <!-- hidden: beside the base, out of the forward cone -->
    <geom name="side_wall" type="box" pos="0.015 0.22 0.65" size="0.465 0.01 0.65" material="brick"/>
    <geom name="wall_shelf" type="box" pos="0.025 0.175 0.62" size="0.325 0.04 0.01" rgba="0.62 0.45 0.28 1"/>
    <geom name="side_cabinet" type="box" pos="0.12 -0.32 0.31" size="0.22 0.12 0.31" rgba="0.45 0.50 0.55 1"/>
  </worldbody>
</mujoco>
