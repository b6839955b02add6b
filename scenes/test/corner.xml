<!--
  Test scene "corner": the arm mounted facing +y (world) in a room corner, a shelf in
  front of it.

  The robot base is turned by +90 degrees about z (robot_mount quat), so the scene's
  "forward" is the world's +y: nothing here is tuned to a forward +x.  A room wall
  (corner_wall) stands 0.20 m to the arm's right (world +x), from behind the base almost
  to the shelf: the three derived start views see its lower part (z < 0.64 m).
  Hidden: a pipe (corner_pipe, r = 3.5 cm) leaving the wall across the arm's path at
  y = 0.31 m, z = 0.66 m, above and behind the wrist camera (7 cm above the forearm at
  home), which no start view sees.  Visible: the two-board shelf and its objects (the
  target cup).  Scene format: docs/scenes.md.
-->
<mujoco model="corner">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast"/>
  <visual>
    <global offwidth="640" offheight="480"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5" specular="0 0 0"/>
    <quality shadowsize="0"/>
    <map znear="0.01" zfar="20"/>
  </visual>
  <statistic center="0 0.5 0.5" extent="1.5"/>
  <custom>
    <numeric name="plane_extent" data="1.4"/>
  </custom>
  <asset>
    <texture name="floor" type="2d" builtin="checker" rgb1="0.55 0.55 0.55" rgb2="0.40 0.40 0.42" width="128" height="128"/>
    <material name="floor" texture="floor" texrepeat="8 8" texuniform="true"/>
    <texture name="wood" type="2d" builtin="gradient" rgb1="0.62 0.45 0.28" rgb2="0.48 0.33 0.20" width="64" height="64"/>
    <material name="wood" texture="wood" texrepeat="2 2"/>
  </asset>
  <worldbody>
    <light name="top" pos="0 0.5 2.2" dir="0 0 -1" directional="true" diffuse="0.5 0.5 0.5"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="floor"/>
    <site name="robot_mount" pos="0 0 0" quat="0.7071068 0 0 0.7071068" size="0.01"/>
    <camera name="overview" pos="-1.3 -0.5 1.5" xyaxes="0.61 -0.79 0 0.43 0.33 0.84" fovy="55"/>

    <!-- the shelf, front edge at y = 0.58: boards at z = 0.25 and 0.60, sides, back -->
    <geom name="shelf_low" type="box" pos="0 0.72 0.24" size="0.42 0.14 0.01" material="wood"/>
    <geom name="shelf_high" type="box" pos="0 0.72 0.59" size="0.42 0.14 0.01" material="wood"/>
    <geom name="shelf_back" type="box" pos="0 0.87 0.45" size="0.43 0.01 0.45" rgba="0.85 0.82 0.75 1"/>
    <geom name="shelf_side_l" type="box" pos="-0.43 0.72 0.45" size="0.01 0.15 0.45" material="wood"/>
    <geom name="shelf_side_r" type="box" pos="0.43 0.72 0.45" size="0.01 0.15 0.45" material="wood"/>
    <geom name="cup" type="cylinder" pos="0.05 0.68 0.30" size="0.04 0.05" rgba="0.10 0.75 0.65 1"/>
    <geom name="carton" type="box" pos="-0.22 0.70 0.35" size="0.06 0.05 0.10" rgba="0.85 0.12 0.10 1"/>
    <geom name="tin" type="cylinder" pos="0.24 0.74 0.66" size="0.05 0.06" rgba="0.10 0.55 0.85 1"/>
    <site name="target" pos="0.05 0.68 0.40" size="0.015" rgba="1 1 0 0.5" group="5"/>

    <!-- the room wall to the arm's right (partly seen) and a pipe leaving it across the
         arm's path (hidden) -->
    <geom name="corner_wall" type="box" pos="0.21 0.00 0.70" size="0.01 0.56 0.70" rgba="0.80 0.78 0.70 1"/>
    <geom name="corner_pipe" type="capsule" fromto="0.20 0.31 0.66 -0.60 0.31 0.66" size="0.035" rgba="0.55 0.55 0.60 1"/>
    <geom name="corner_pipe_hanger" type="cylinder" fromto="-0.55 0.31 0.69 -0.55 0.31 1.30" size="0.01" rgba="0.55 0.55 0.60 1"/>
  </worldbody>
</mujoco>
