<!--
  Test scene "pillar": a workbench in front of the arm and two posts beside it.

  Hidden: two floor-to-ceiling posts (pillar_left, pillar_right, r = 4 cm) beside the
  shoulder and elbow, at x = 0.15-0.20 m and 0.17-0.19 m either side of the arm's plane
  at home (7-10 cm clear of it), behind the wrist camera: the elbow and forearm swing
  into them when the arm turns toward either half of the wide bench.  Of the three
  derived start views (kinova_splat.experiments.start_views) none sees pillar_right and
  one sees a 13 cm band (z 0.52-0.65 m) of pillar_left's far side.  Visible: the bench
  and the objects on it (the target mug).
  Scene format: docs/scenes.md.  Angles in radians.
-->
<mujoco model="pillar">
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
    <texture name="bench" type="2d" builtin="gradient" rgb1="0.55 0.60 0.66" rgb2="0.35 0.40 0.46" width="64" height="64"/>
    <material name="bench" texture="bench" texrepeat="2 2"/>
  </asset>
  <worldbody>
    <light name="top" pos="0.5 0 2.2" dir="0 0 -1" directional="true" diffuse="0.5 0.5 0.5"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="floor"/>
    <site name="robot_mount" pos="0 0 0" size="0.01"/>
    <camera name="overview" pos="-0.9 -1.3 1.5" xyaxes="0.82 -0.57 0 0.3 0.43 0.85" fovy="55"/>

    <!-- the workbench: top at z = 0.30, front edge at x = 0.52 -->
    <geom name="bench" type="box" pos="0.72 0 0.15" size="0.20 0.65 0.15" material="bench"/>
    <geom name="mug" type="cylinder" pos="0.68 -0.06 0.355" size="0.04 0.055" rgba="0.10 0.75 0.65 1"/>
    <geom name="crate" type="box" pos="0.72 0.42 0.38" size="0.06 0.07 0.08" rgba="0.85 0.45 0.10 1"/>
    <geom name="ball" type="sphere" pos="0.64 -0.42 0.35" size="0.05" rgba="0.20 0.70 0.15 1"/>
    <geom name="tray" type="box" pos="0.62 0.18 0.31" size="0.06 0.08 0.01" rgba="0.30 0.30 0.35 1"/>
    <geom name="bottle" type="capsule" pos="0.84 0.02 0.42" size="0.03 0.09" rgba="0.95 0.85 0.10 1"/>
    <site name="target" pos="0.68 -0.06 0.46" size="0.015" rgba="1 1 0 0.5" group="5"/>

    <!-- hidden: two floor-to-ceiling posts beside the shoulder and elbow -->
    <geom name="pillar_left" type="cylinder" pos="0.20 0.17 0.65" size="0.04 0.65" rgba="0.80 0.80 0.78 1"/>
    <geom name="pillar_right" type="cylinder" pos="0.15 -0.19 0.65" size="0.04 0.65" rgba="0.80 0.80 0.78 1"/>
  </worldbody>
</mujoco>
