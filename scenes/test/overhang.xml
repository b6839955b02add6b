<!--
  Test scene "overhang": a counter with a low cabinet board above the arm.

  Hidden: a cabinet board (overhang) at z = 0.89-0.91 m above the arm, from behind the
  base to x = 0.6 m, and a rail (rail, r = 3.5 cm, on two hangers) hung under it across
  the arm's path at x = 0.34 m, z = 0.67 m: 10 cm above the forearm at home, above and
  behind the wrist camera.  The forearm rises into the rail as the arm reaches forward
  or up; the wrist camera looks forward and down from below it, so none of the three
  derived start views sees the board, the rail or its hangers.  Visible: the counter, its back splash, the objects on it (the target
  box).  Scene format: docs/scenes.md.
-->
<mujoco model="overhang">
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
    <texture name="wood" type="2d" builtin="gradient" rgb1="0.62 0.45 0.28" rgb2="0.48 0.33 0.20" width="64" height="64"/>
    <material name="wood" texture="wood" texrepeat="2 2"/>
  </asset>
  <worldbody>
    <light name="top" pos="0.5 0 2.2" dir="0 0 -1" directional="true" diffuse="0.5 0.5 0.5"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="floor"/>
    <site name="robot_mount" pos="0 0 0" size="0.01"/>
    <camera name="overview" pos="-0.9 -1.3 1.5" xyaxes="0.82 -0.57 0 0.3 0.43 0.85" fovy="55"/>

    <!-- the counter: top at z = 0.36, front edge at x = 0.55, a back splash at x = 0.98 -->
    <geom name="counter" type="box" pos="0.77 0 0.18" size="0.22 0.55 0.18" material="wood"/>
    <geom name="splash" type="box" pos="1.00 0 0.66" size="0.02 0.55 0.30" rgba="0.85 0.82 0.75 1"/>
    <geom name="tall_box" type="box" pos="0.80 0.22 0.52" size="0.05 0.07 0.16" rgba="0.85 0.12 0.10 1"/>
    <geom name="target_box" type="box" pos="0.70 -0.10 0.40" size="0.04 0.05 0.04" rgba="0.10 0.75 0.65 1"/>
    <geom name="jar" type="cylinder" pos="0.86 -0.28 0.46" size="0.05 0.10" rgba="0.55 0.20 0.75 1"/>
    <site name="target" pos="0.70 -0.10 0.50" size="0.015" rgba="1 1 0 0.5" group="5"/>

    <!-- hidden: the cabinet board above the arm and a rail hung under it, 10 cm above the
         forearm at home -->
    <geom name="overhang" type="box" pos="0.20 0 0.90" size="0.40 0.65 0.01" material="wood"/>
    <geom name="rail" type="capsule" fromto="0.34 -0.60 0.67 0.34 0.60 0.67" size="0.035" rgba="0.55 0.55 0.60 1"/>
    <geom name="rail_hanger_l" type="cylinder" fromto="0.34 0.55 0.70 0.34 0.55 0.89" size="0.01" rgba="0.55 0.55 0.60 1"/>
    <geom name="rail_hanger_r" type="cylinder" fromto="0.34 -0.55 0.70 0.34 -0.55 0.89" size="0.01" rgba="0.55 0.55 0.60 1"/>
  </worldbody>
</mujoco>
