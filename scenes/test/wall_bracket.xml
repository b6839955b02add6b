<!--
  Test scene "wall_bracket": the arm on a wall bracket 0.45 m above the floor, turned to
  face -x, reaching over a workbench whose target stands behind a screen.

  Mount: robot_mount at (0, 0, 0.45) with yaw 180 degrees (quat 0 0 0 1): the base stands
  on a cantilevered bracket (bracket_plate, brace) fixed to a tiled wall 0.20 m behind the
  base axis, so the robot's forward is the world's -x and its base is 0.45 m above the
  floor (the shoulder at z 0.735 m, the bench top 0.15 m above the mount).
  Hidden: the target mug (mug, z 0.60-0.71 m) stands (its axis) 0.10 m behind a 0.85 x 0.35 m screen
  (screen, x -0.62 to -0.64 m, top z 0.95 m, 0.24 m above the mug) across the bench's
  middle: none of the six derived start views of the shelf protocol (nor any of the
  candidates the rule kept) sees the mug (one sees the top of the jar, further behind,
  over the screen), and the task pose (camera 0.3 m in front of the target) faces the
  screen.  The arm sees the mug only by reaching over the screen and looking down
  behind it.  The base stands on bracket_plate: true_clearance leaves out the fixed
  base's distance to static scene geometry, as for the floor.
  Visible: the bench, the screen (checker texture), two objects in front of the screen,
  the wall and the bracket.  Scene format: docs/scenes.md.  Angles in radians.
-->
<mujoco model="wall_bracket">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast"/>
  <visual>
    <global offwidth="640" offheight="480"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5" specular="0 0 0"/>
    <quality shadowsize="0"/>
    <map znear="0.01" zfar="20"/>
  </visual>
  <statistic center="-0.5 0 0.7" extent="1.5"/>
  <custom>
    <numeric name="plane_extent" data="1.4"/>
  </custom>
  <asset>
    <texture name="floor" type="2d" builtin="checker" rgb1="0.55 0.55 0.55" rgb2="0.40 0.40 0.42" width="128" height="128"/>
    <material name="floor" texture="floor" texrepeat="8 8" texuniform="true"/>
    <texture name="tiles" type="2d" builtin="checker" rgb1="0.86 0.84 0.78" rgb2="0.70 0.72 0.76" width="64" height="64"/>
    <material name="tiles" texture="tiles" texrepeat="6 6" texuniform="true"/>
    <texture name="bench" type="2d" builtin="gradient" rgb1="0.62 0.45 0.28" rgb2="0.48 0.33 0.20" width="64" height="64"/>
    <material name="bench" texture="bench" texrepeat="2 2"/>
    <texture name="screen" type="2d" builtin="checker" rgb1="0.20 0.45 0.75" rgb2="0.92 0.92 0.88" width="64" height="64"/>
    <material name="screen" texture="screen" texrepeat="4 4"/>
  </asset>
  <worldbody>
    <light name="top" pos="-0.5 0 2.2" dir="0 0 -1" directional="true" diffuse="0.5 0.5 0.5"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="floor"/>
    <site name="robot_mount" pos="0 0 0.45" quat="0 0 0 1" size="0.01"/>
    <camera name="overview" pos="0.3 -1.5 1.6" xyaxes="0.98 0.21 0 -0.12 0.55 0.83" fovy="55"/>

    <!-- the wall behind the robot (face at x = 0.20) and the bracket the base stands on -->
    <geom name="wall" type="box" pos="0.22 0 0.80" size="0.02 1.0 0.80" material="tiles"/>
    <geom name="bracket_plate" type="box" pos="0.05 0 0.435" size="0.15 0.12 0.015" rgba="0.35 0.36 0.40 1"/>
    <geom name="brace" type="capsule" fromto="0.19 0 0.12 -0.06 0 0.41000000000000003" size="0.02" rgba="0.35 0.36 0.40 1"/>

    <!-- the workbench: top at z = 0.60, front edge at x = -0.38 -->
    <geom name="bench_top" type="box" pos="-0.765 0 0.585" size="0.385 0.60 0.015" material="bench"/>
    <geom name="bench_leg_fl" type="box" pos="-0.42 0.56 0.285" size="0.025 0.025 0.285" material="bench"/>
    <geom name="bench_leg_fr" type="box" pos="-0.42 -0.56 0.285" size="0.025 0.025 0.285" material="bench"/>
    <geom name="bench_leg_bl" type="box" pos="-1.11 0.56 0.285" size="0.025 0.025 0.285" material="bench"/>
    <geom name="bench_leg_br" type="box" pos="-1.11 -0.56 0.285" size="0.025 0.025 0.285" material="bench"/>

    <!-- visible: in front of the screen -->
    <geom name="carton" type="box" pos="-0.50 0.36 0.68" size="0.05 0.06 0.08" rgba="0.85 0.12 0.10 1"/>
    <geom name="ball" type="sphere" pos="-0.48 -0.36 0.65" size="0.05" rgba="0.20 0.70 0.15 1"/>

    <!-- the screen (occluder) and, behind it, the target mug and a jar (hidden) -->
    <geom name="screen" type="box" pos="-0.63 0.02 0.775" size="0.01 0.425 0.175" material="screen"/>
    <geom name="screen_foot" type="box" pos="-0.63 0.02 0.61" size="0.06 0.40 0.01" rgba="0.30 0.30 0.35 1"/>
    <geom name="mug" type="cylinder" pos="-0.74 0.05 0.655" size="0.045 0.055" rgba="0.10 0.75 0.65 1"/>
    <geom name="mug_handle" type="box" pos="-0.74 0.105 0.655" size="0.012 0.008 0.03" rgba="0.10 0.75 0.65 1"/>
    <geom name="jar" type="cylinder" pos="-0.82 -0.18 0.67" size="0.05 0.07" rgba="0.95 0.85 0.10 1"/>
    <site name="target" pos="-0.74 0.05 0.76" size="0.015" rgba="1 1 0 0.5" group="5"/>
  </worldbody>
</mujoco>
