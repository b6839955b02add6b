<!--
  kinova_splat default scene: a shelf with objects in front of a floor-mounted arm.

  Scene format (what kinova_splat expects; see docs/scenes.md):
    * site  "robot_mount": pose of the robot base in the world (the robot is attached here)
    * site  "target":      the point near which the arm should end its task
    * scene geometry in geom group 0 (the ground-truth Gaussian sampler and the
      contact check use it); planes are sampled within the "plane_extent" numeric
    * optional camera "overview" for external renders
  The robot itself is not part of this file: ShelfEnv attaches robots/<robot>/ at
  robot_mount.  Angles in radians.
-->
<mujoco model="shelf">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast"/>
  <visual>
    <global offwidth="1280" offheight="960"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5" specular="0 0 0"/>
    <quality shadowsize="0"/>
    <map znear="0.01" zfar="20"/>
  </visual>
  <statistic center="0.5 0 0.5" extent="1.5"/>
  <custom>
    <numeric name="plane_extent" data="1.6"/>
  </custom>

  <asset>
    <texture name="wood" type="2d" builtin="gradient" rgb1="0.62 0.45 0.28" rgb2="0.48 0.33 0.20" width="64" height="64"/>
    <material name="wood" texture="wood" texrepeat="2 2" rgba="1 1 1 1"/>
    <texture name="floor" type="2d" builtin="checker" rgb1="0.55 0.55 0.55" rgb2="0.40 0.40 0.42" width="128" height="128"/>
    <material name="floor" texture="floor" texrepeat="8 8" texuniform="true"/>
    <texture name="checker_box" type="2d" builtin="checker" rgb1="0.95 0.55 0.10" rgb2="0.95 0.95 0.90" width="64" height="64"/>
    <material name="checker_box" texture="checker_box" texrepeat="3 3"/>
    <texture name="stripes" type="2d" builtin="checker" rgb1="0.10 0.55 0.85" rgb2="0.05 0.20 0.45" width="32" height="256"/>
    <material name="can" texture="stripes" texrepeat="1 4"/>
  </asset>

  <worldbody>
    <light name="top" pos="0.6 0 2.2" dir="0 0 -1" directional="true" diffuse="0.5 0.5 0.5"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="floor" group="0"/>
    <site name="robot_mount" pos="0 0 0" quat="1 0 0 0" size="0.01"/>
    <camera name="overview" pos="-0.6 -1.4 1.4" xyaxes="0.92 -0.39 0 0.2 0.47 0.86" fovy="55"/>

    <!-- The shelf: 4 boards, 2 sides, a back; front edge at x = 0.60 m. -->
    <body name="shelf" pos="0.75 0 0">
      <geom name="board_0" type="box" pos="0 0 0.09" size="0.15 0.44 0.01" material="wood"/>
      <geom name="board_1" type="box" pos="0 0 0.39" size="0.15 0.44 0.01" material="wood"/>
      <geom name="board_2" type="box" pos="0 0 0.69" size="0.15 0.44 0.01" material="wood"/>
      <geom name="board_3" type="box" pos="0 0 0.99" size="0.15 0.44 0.01" material="wood"/>
      <geom name="side_left" type="box" pos="0 0.45 0.5" size="0.15 0.01 0.5" material="wood"/>
      <geom name="side_right" type="box" pos="0 -0.45 0.5" size="0.15 0.01 0.5" material="wood"/>
      <geom name="back" type="box" pos="0.16 0 0.5" size="0.01 0.46 0.5" rgba="0.85 0.82 0.75 1"/>
    </body>

    <!-- Objects (static).  Middle board top at z = 0.40, bottom board at 0.10, upper at 0.70. -->
    <body name="cereal_box" pos="0.70 0.22 0.50">
      <geom name="cereal_box" type="box" size="0.035 0.07 0.10" rgba="0.85 0.12 0.10 1"/>
    </body>
    <body name="can" pos="0.80 0.20 0.46">
      <!-- partly hidden behind the cereal box -->
      <geom name="can" type="cylinder" size="0.035 0.06" material="can"/>
    </body>
    <body name="target_object" pos="0.72 -0.08 0.455">
      <geom name="mug" type="cylinder" size="0.045 0.055" rgba="0.10 0.75 0.65 1"/>
      <geom name="mug_handle" type="box" pos="0 -0.055 0" size="0.008 0.012 0.03" rgba="0.10 0.75 0.65 1"/>
    </body>
    <site name="target" pos="0.72 -0.08 0.56" size="0.015" rgba="1 1 0 0.5" group="5"/>
    <!-- the look-at region of the candidate views (docs/scenes.md; hidden: group 5) -->
    <site name="view_region" type="box" pos="0.75 0 0.52" size="0.13 0.38 0.4" rgba="0 0 1 0.1" group="5"/>
    <body name="ball" pos="0.72 0.25 0.16">
      <geom name="ball" type="sphere" size="0.06" rgba="0.20 0.70 0.15 1"/>
    </body>
    <body name="checker_box" pos="0.70 -0.18 0.18">
      <geom name="checker_box" type="box" size="0.06 0.08 0.08" material="checker_box"/>
    </body>
    <body name="hidden_box" pos="0.84 -0.20 0.14">
      <!-- behind the checker box -->
      <geom name="hidden_box" type="box" size="0.04 0.05 0.04" rgba="0.45 0.25 0.10 1"/>
    </body>
    <body name="bottle" pos="0.74 0.05 0.80" quat="0.7071068 0.7071068 0 0">
      <geom name="bottle" type="capsule" size="0.03 0.10" rgba="0.95 0.85 0.10 1"/>
    </body>
    <body name="egg" pos="0.76 0.30 0.78">
      <geom name="egg" type="ellipsoid" size="0.05 0.04 0.07" rgba="0.55 0.20 0.75 1"/>
    </body>
    <body name="book" pos="0.80 -0.28 0.80">
      <geom name="book" type="box" size="0.07 0.015 0.10" euler="0 0 0.3" rgba="0.95 0.40 0.65 1"/>
    </body>
  </worldbody>
</mujoco>
