<!--
  kinova_splat navigation scene "office": an office floor for the ground robot's online
  mapping experiments, the second indoor scene beside "indoor" (paper §IV-B; see
  docs/scenes.md, "Navigation scenes", "Office scene").

  A 16 x 7 m floor (inner faces of the outer walls at x = +-8, y = +-3.5), walls 2.7 m high
  and 0.12 m thick, no ceiling, floor plane at z = 0.  A 1.8 m corridor (inner faces at
  y = +-0.9) runs from the west wall to x = 2 between three offices on each side, every
  office with one door (0.9-1.0 m, lintel above 2.1 m) at a different place along the
  corridor; at x = 2 the corridor opens into an open-plan area with the meeting room in its
  north-east corner.  The route from the start to the goal leaves the start office through
  its door, runs the length of the corridor, crosses the open plan and turns in through the
  meeting room's door.

    S1 (start office, x in [-8, -4.5], south of the corridor): start (-7.1, -2.1), heading +x.
        Desk with monitor and drawers, swivel chair, filing cabinet, bookshelf, bin, plant.
        Door S1 x in [-6.1, -5.1].
    S2 (office, x in [-4.5, -1.5]): desk, chair, low cabinet (0.45 m), bin, plant; door
        x in [-3.9, -3.0].
    S3 (print room, x in [-1.5, 2]): copier, shelf, paper boxes (0.24 and 0.3 m), two
        recycling bins; door x in [-0.9, 0.1].
    N1 (manager's office, x in [-8, -4], north of the corridor): desk with a modesty panel,
        swivel chair, visitor chair, sofa, coffee table (0.4 m), plant; door x in [-7.4, -6.5].
    N2 (office, x in [-4, -1]): desk, chair, tall filing cabinet, bin, plant; door
        x in [-2.6, -1.6].
    N3 (kitchenette, x in [-1, 2]): counter with wall cabinets, fridge, round table, two
        stools (0.45 m), bin; door x in [0.5, 1.4].
    corridor: water cooler at the west dead end, a bin (0.35 m), a plant, a cardboard box
        (0.3 m) near its east end.
    open plan (x in [2, 8]): two clusters of four desks (tops 0.73-0.76 m, above the robot,
        with a screen, drawer pedestals and four swivel chairs each; x in [2.7, 4.5] and
        [5.5, 7.3]) in the south half with a 1.4 m screen between them; pillars at
        (3.3, 0.1) (square), (4.75, -0.5) and (7.6, -0.2) (round); filing cabinets, plant,
        bin.  A 1.5 m partition at y = 1.3 from x = 2 to 3.9 closes off a breakout area
        (sofa, low coffee table, ottoman, vending machine, plant), hidden from the corridor.
    meeting room (x in [5, 8], y in [0.6, 3.5]): door M in its south wall, x in [6.5, 7.45];
        table (top 0.72-0.76 m) with five chairs, low sideboard (0.45 m) under a TV,
        whiteboard, plant.  Goal (5.6, 1.2), in its south-west corner, out of sight of the
        start.

  Every door is at least 0.9 m clear and no geom but the walls comes within 0.45 m of a door
  opening (the nearest: 0.55 m, pillar (7.6, -0.2) beside door M).

  Custom numerics: the shared ones of the navigation scenes (plane_extent, nav_gaussians,
  nav_robot_radius, nav_v_max, nav_a_max; nav_center, nav_radius and nav_z_amplitude only
  so that load_nav_scene accepts the file: the sphere-robot circle is not used here) and
  the single start-goal pair nav_start (x, y, heading) and nav_goal (x, y).
  Primitives only, group 0, metres, radians.
-->
<mujoco model="nav_office">
  <compiler angle="radian" autolimits="true"/>
  <visual>
    <global offwidth="1280" offheight="960"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5" specular="0 0 0"/>
    <quality shadowsize="0"/>
    <map znear="0.02" zfar="40"/>
  </visual>
  <statistic center="0 0 1" extent="17"/>
  <custom>
    <numeric name="plane_extent" data="8.2"/>
    <numeric name="nav_gaussians" data="250000"/>
    <numeric name="nav_center" data="-3 0 0.4"/>
    <numeric name="nav_radius" data="0.5"/>
    <numeric name="nav_z_amplitude" data="0"/>
    <numeric name="nav_robot_radius" data="0.2"/>
    <numeric name="nav_v_max" data="0.3"/>
    <numeric name="nav_a_max" data="0.6"/>
    <numeric name="nav_start" data="-7.1 -2.1 0"/>
    <numeric name="nav_goal" data="5.6 1.2"/>
  </custom>

  <asset>
    <material name="floor" rgba="0.42 0.46 0.52 1"/>
    <material name="wall" rgba="0.9 0.88 0.82 1"/>
    <material name="wall_office" rgba="0.78 0.8 0.76 1"/>
    <material name="wall_meeting" rgba="0.7 0.76 0.82 1"/>
    <material name="partition" rgba="0.35 0.45 0.6 1"/>
    <material name="pillar" rgba="0.68 0.66 0.62 1"/>
    <material name="desk" rgba="0.72 0.55 0.36 1"/>
    <material name="desk_white" rgba="0.93 0.93 0.9 1"/>
    <material name="wood_dark" rgba="0.36 0.25 0.16 1"/>
    <material name="cabinet" rgba="0.55 0.57 0.6 1"/>
    <material name="cabinet_beige" rgba="0.78 0.72 0.6 1"/>
    <material name="steel" rgba="0.62 0.64 0.67 1"/>
    <material name="black" rgba="0.12 0.12 0.12 1"/>
    <material name="chair_blue" rgba="0.15 0.3 0.65 1"/>
    <material name="chair_red" rgba="0.7 0.2 0.18 1"/>
    <material name="chair_green" rgba="0.2 0.55 0.3 1"/>
    <material name="chair_yellow" rgba="0.85 0.7 0.15 1"/>
    <material name="sofa" rgba="0.85 0.45 0.15 1"/>
    <material name="ottoman" rgba="0.1 0.55 0.55 1"/>
    <material name="planter" rgba="0.5 0.3 0.2 1"/>
    <material name="plant" rgba="0.25 0.5 0.25 1"/>
    <material name="bin" rgba="0.25 0.27 0.3 1"/>
    <material name="bin_blue" rgba="0.2 0.4 0.8 1"/>
    <material name="bin_green" rgba="0.3 0.65 0.3 1"/>
    <material name="cardboard" rgba="0.66 0.5 0.32 1"/>
    <material name="copier" rgba="0.85 0.86 0.88 1"/>
    <material name="cooler" rgba="0.6 0.8 0.95 1"/>
    <material name="counter" rgba="0.95 0.95 0.95 1"/>
    <material name="screen" rgba="0.05 0.05 0.08 1"/>
    <material name="whiteboard" rgba="0.98 0.98 0.98 1"/>
    <material name="magenta" rgba="0.7 0.25 0.55 1"/>
  </asset>

  <worldbody>
    <light name="sun" pos="0 0 7" dir="0 0 -1" directional="true" diffuse="0.6 0.6 0.6"/>
    <camera name="overview" pos="0 -9 12" xyaxes="1 0 0 0 0.8 0.6" fovy="60"/>

    <!-- floor (a plane, sampled over +-plane_extent) and outer walls -->
    <geom name="floor" type="plane" pos="0 0 0" size="0 0 0.1" material="floor"/>
    <geom name="wall_s" type="box" pos="0 -3.56 1.35" size="8.12 0.06 1.35" material="wall"/>
    <geom name="wall_n" type="box" pos="0 3.56 1.35" size="8.12 0.06 1.35" material="wall"/>
    <geom name="wall_w" type="box" pos="-8.06 0 1.35" size="0.06 3.5 1.35" material="wall"/>
    <geom name="wall_e" type="box" pos="8.06 0 1.35" size="0.06 3.5 1.35" material="wall"/>

    <!-- corridor walls (inner faces y = -0.9 and 0.9, x in [-8, 2.06]) with the office doors -->
    <!-- south: S1 x in [-6.1, -5.1], S2 [-3.9, -3.0], S3 [-0.9, 0.1] -->
    <geom name="wall_cs_0" type="box" pos="-7.05 -0.96 1.35" size="0.95 0.06 1.35" material="wall_office"/>
    <geom name="wall_cs_1" type="box" pos="-4.5 -0.96 1.35" size="0.6 0.06 1.35" material="wall_office"/>
    <geom name="wall_cs_2" type="box" pos="-1.95 -0.96 1.35" size="1.05 0.06 1.35" material="wall_office"/>
    <geom name="wall_cs_3" type="box" pos="1.08 -0.96 1.35" size="0.98 0.06 1.35" material="wall_office"/>
    <geom name="lintel_s1" type="box" pos="-5.6 -0.96 2.4" size="0.5 0.06 0.3" material="wall_office"/>
    <geom name="lintel_s2" type="box" pos="-3.45 -0.96 2.4" size="0.45 0.06 0.3" material="wall_office"/>
    <geom name="lintel_s3" type="box" pos="-0.4 -0.96 2.4" size="0.5 0.06 0.3" material="wall_office"/>
    <!-- north: N1 x in [-7.4, -6.5], N2 [-2.6, -1.6], N3 [0.5, 1.4] -->
    <geom name="wall_cn_0" type="box" pos="-7.7 0.96 1.35" size="0.3 0.06 1.35" material="wall_office"/>
    <geom name="wall_cn_1" type="box" pos="-4.55 0.96 1.35" size="1.95 0.06 1.35" material="wall_office"/>
    <geom name="wall_cn_2" type="box" pos="-0.55 0.96 1.35" size="1.05 0.06 1.35" material="wall_office"/>
    <geom name="wall_cn_3" type="box" pos="1.73 0.96 1.35" size="0.33 0.06 1.35" material="wall_office"/>
    <geom name="lintel_n1" type="box" pos="-6.95 0.96 2.4" size="0.45 0.06 0.3" material="wall_office"/>
    <geom name="lintel_n2" type="box" pos="-2.1 0.96 2.4" size="0.5 0.06 0.3" material="wall_office"/>
    <geom name="lintel_n3" type="box" pos="0.95 0.96 2.4" size="0.45 0.06 0.3" material="wall_office"/>
    <!-- office cross walls: south at x = -4.5, -1.5, 2; north at x = -4, -1, 2 -->
    <geom name="wall_s1_s2" type="box" pos="-4.5 -2.26 1.35" size="0.06 1.24 1.35" material="wall_office"/>
    <geom name="wall_s2_s3" type="box" pos="-1.5 -2.26 1.35" size="0.06 1.24 1.35" material="wall_office"/>
    <geom name="wall_s3_open" type="box" pos="2 -2.26 1.35" size="0.06 1.24 1.35" material="wall_office"/>
    <geom name="wall_n1_n2" type="box" pos="-4 2.26 1.35" size="0.06 1.24 1.35" material="wall_office"/>
    <geom name="wall_n2_n3" type="box" pos="-1 2.26 1.35" size="0.06 1.24 1.35" material="wall_office"/>
    <geom name="wall_n3_open" type="box" pos="2 2.26 1.35" size="0.06 1.24 1.35" material="wall_office"/>
    <!-- meeting room (x in [5.06, 8], y in [0.66, 3.5]): west wall x = 5, south wall y = 0.6 with -->
    <!-- its door, x in [6.5, 7.45] -->
    <geom name="wall_m_w" type="box" pos="5 2.02 1.35" size="0.06 1.48 1.35" material="wall_meeting"/>
    <geom name="wall_m_s_0" type="box" pos="5.72 0.6 1.35" size="0.78 0.06 1.35" material="wall_meeting"/>
    <geom name="wall_m_s_1" type="box" pos="7.725 0.6 1.35" size="0.275 0.06 1.35" material="wall_meeting"/>
    <geom name="lintel_m" type="box" pos="6.975 0.6 2.4" size="0.475 0.06 0.3" material="wall_meeting"/>
    <!-- partitions (1.5 m and 1.4 m): the breakout screen y = 1.3, the screen between the clusters -->
    <geom name="partition_breakout" type="box" pos="2.98 1.3 0.75" size="0.92 0.04 0.75" material="partition"/>
    <geom name="partition_desks" type="box" pos="5.05 -2.5 0.7" size="0.04 1 0.7" material="partition"/>
    <!-- pillars (concrete, floor to the top of the walls) -->
    <geom name="pillar_0" type="box" pos="3.3 0.1 1.35" size="0.2 0.2 1.35" material="pillar"/>
    <geom name="pillar_1" type="cylinder" pos="4.75 -0.5 1.35" size="0.2 1.35" material="pillar"/>
    <geom name="pillar_2" type="cylinder" pos="7.6 -0.2 1.35" size="0.2 1.35" material="pillar"/>

    <!-- ============================ corridor ============================ -->
    <geom name="water_cooler" type="box" pos="-7.78 0.1 0.55" size="0.16 0.16 0.55" material="cooler"/>
    <geom name="water_bottle" type="cylinder" pos="-7.78 0.1 1.25" size="0.13 0.15" material="bin_blue"/>
    <geom name="bin_corridor" type="cylinder" pos="-3.4 0.72 0.175" size="0.15 0.175" material="bin"/>
    <geom name="box_corridor" type="box" pos="1.4 -0.68 0.15" size="0.25 0.2 0.15" material="cardboard"/>
    <body name="plant_corridor">
      <geom name="plant_corridor_pot" type="cylinder" pos="-0.3 0.7 0.2" size="0.18 0.2" material="planter"/>
      <geom name="plant_corridor_leaves" type="ellipsoid" pos="-0.3 0.7 0.9" size="0.3 0.3 0.35" material="plant"/>
    </body>

    <!-- ============================ S1: start office ============================ -->
    <body name="desk_s1">
      <geom name="desk_s1_top" type="box" pos="-6 -3.15 0.745" size="0.7 0.35 0.015" material="desk"/>
      <geom name="desk_s1_leg_0" type="box" pos="-6.65 -2.85 0.365" size="0.025 0.025 0.365" material="steel"/>
      <geom name="desk_s1_leg_1" type="box" pos="-6.65 -3.45 0.365" size="0.025 0.025 0.365" material="steel"/>
    </body>
    <geom name="drawers_s1" type="box" pos="-5.5 -3.15 0.3" size="0.2 0.3 0.3" material="cabinet"/>
    <geom name="monitor_s1" type="box" pos="-6 -3.38 0.95" size="0.3 0.02 0.18" material="screen"/>
    <body name="chair_s1" pos="-5.8 -2.5 0">
      <geom name="chair_s1_base" type="cylinder" pos="0 0 0.03" size="0.28 0.03" material="black"/>
      <geom name="chair_s1_column" type="cylinder" pos="0 0 0.25" size="0.03 0.19" material="steel"/>
      <geom name="chair_s1_seat" type="cylinder" pos="0 0 0.47" size="0.24 0.03" material="chair_blue"/>
      <geom name="chair_s1_back" type="box" pos="0 0.21 0.8" size="0.21 0.03 0.25" material="chair_blue"/>
    </body>
    <geom name="filing_s1" type="box" pos="-7.78 -1.32 0.5" size="0.22 0.3 0.5" material="cabinet_beige"/>
    <geom name="bookshelf_s1" type="box" pos="-4.74 -2.6 0.9" size="0.18 0.6 0.9" material="wood_dark"/>
    <geom name="bin_s1" type="cylinder" pos="-6.95 -3.2 0.16" size="0.14 0.16" material="bin"/>
    <body name="plant_s1">
      <geom name="plant_s1_pot" type="cylinder" pos="-7.6 -3.15 0.2" size="0.18 0.2" material="planter"/>
      <geom name="plant_s1_leaves" type="ellipsoid" pos="-7.6 -3.15 0.9" size="0.3 0.3 0.35" material="plant"/>
    </body>

    <!-- ============================ S2: office ============================ -->
    <body name="desk_s2">
      <geom name="desk_s2_top" type="box" pos="-1.91 -2.6 0.745" size="0.35 0.7 0.015" material="desk"/>
      <geom name="desk_s2_leg_0" type="box" pos="-2.22 -1.95 0.365" size="0.025 0.025 0.365" material="steel"/>
      <geom name="desk_s2_leg_1" type="box" pos="-1.6 -1.95 0.365" size="0.025 0.025 0.365" material="steel"/>
    </body>
    <geom name="drawers_s2" type="box" pos="-1.91 -3.1 0.3" size="0.3 0.2 0.3" material="cabinet"/>
    <geom name="monitor_s2" type="box" pos="-1.62 -2.6 0.95" size="0.02 0.3 0.18" material="screen"/>
    <body name="chair_s2" pos="-2.55 -2.6 0">
      <geom name="chair_s2_base" type="cylinder" pos="0 0 0.03" size="0.28 0.03" material="black"/>
      <geom name="chair_s2_column" type="cylinder" pos="0 0 0.25" size="0.03 0.19" material="steel"/>
      <geom name="chair_s2_seat" type="cylinder" pos="0 0 0.47" size="0.24 0.03" material="chair_red"/>
      <geom name="chair_s2_back" type="box" pos="-0.21 0 0.8" size="0.03 0.21 0.25" material="chair_red"/>
    </body>
    <geom name="lowcab_s2" type="box" pos="-4.2 -2.5 0.225" size="0.2 0.5 0.225" material="cabinet_beige"/>
    <geom name="bin_s2" type="cylinder" pos="-1.8 -1.35 0.16" size="0.14 0.16" material="bin"/>
    <body name="plant_s2">
      <geom name="plant_s2_pot" type="cylinder" pos="-4.15 -3.25 0.2" size="0.18 0.2" material="planter"/>
      <geom name="plant_s2_leaves" type="ellipsoid" pos="-4.15 -3.25 0.9" size="0.3 0.3 0.35" material="plant"/>
    </body>

    <!-- ============================ S3: print room ============================ -->
    <geom name="copier" type="box" pos="1.55 -3.1 0.55" size="0.35 0.35 0.55" material="copier"/>
    <geom name="shelf_s3" type="box" pos="0 -3.3 0.9" size="0.8 0.2 0.9" material="desk"/>
    <geom name="paper_box_0" type="box" pos="-1.1 -3.2 0.15" size="0.25 0.2 0.15" material="cardboard"/>
    <geom name="paper_box_1" type="box" pos="-1.1 -2.7 0.12" size="0.2 0.18 0.12" material="cardboard"/>
    <geom name="recycling_0" type="cylinder" pos="1.65 -1.4 0.25" size="0.2 0.25" material="bin_blue"/>
    <geom name="recycling_1" type="cylinder" pos="1.65 -1.9 0.25" size="0.2 0.25" material="bin_green"/>

    <!-- ============================ N1: manager's office ============================ -->
    <body name="desk_n1">
      <geom name="desk_n1_top" type="box" pos="-5 2.6 0.745" size="0.8 0.4 0.015" material="wood_dark"/>
      <geom name="desk_n1_front" type="box" pos="-5 2.22 0.4" size="0.78 0.015 0.33" material="wood_dark"/>
      <geom name="desk_n1_side_0" type="box" pos="-5.78 2.6 0.365" size="0.02 0.38 0.365" material="wood_dark"/>
      <geom name="desk_n1_side_1" type="box" pos="-4.22 2.6 0.365" size="0.02 0.38 0.365" material="wood_dark"/>
    </body>
    <body name="chair_n1" pos="-5 3.2 0">
      <geom name="chair_n1_base" type="cylinder" pos="0 0 0.03" size="0.28 0.03" material="black"/>
      <geom name="chair_n1_column" type="cylinder" pos="0 0 0.25" size="0.03 0.19" material="steel"/>
      <geom name="chair_n1_seat" type="cylinder" pos="0 0 0.47" size="0.24 0.03" material="black"/>
      <geom name="chair_n1_back" type="box" pos="0 0.21 0.8" size="0.21 0.03 0.25" material="black"/>
    </body>
    <body name="visitor_n1" pos="-5.3 1.75 0">
      <geom name="visitor_n1_seat" type="box" pos="0 0 0.44" size="0.2 0.2 0.02" material="chair_yellow"/>
      <geom name="visitor_n1_back" type="box" pos="0 -0.18 0.7" size="0.2 0.02 0.24" material="chair_yellow"/>
      <geom name="visitor_n1_leg_0" type="cylinder" pos="-0.17 -0.17 0.21" size="0.02 0.21" material="chair_yellow"/>
      <geom name="visitor_n1_leg_1" type="cylinder" pos="0.17 -0.17 0.21" size="0.02 0.21" material="chair_yellow"/>
      <geom name="visitor_n1_leg_2" type="cylinder" pos="-0.17 0.17 0.21" size="0.02 0.21" material="chair_yellow"/>
      <geom name="visitor_n1_leg_3" type="cylinder" pos="0.17 0.17 0.21" size="0.02 0.21" material="chair_yellow"/>
    </body>
    <body name="sofa_n1">
      <geom name="sofa_n1_base" type="box" pos="-7.64 2.6 0.21" size="0.36 0.8 0.21" material="sofa"/>
      <geom name="sofa_n1_back" type="box" pos="-7.92 2.6 0.63" size="0.08 0.8 0.21" material="sofa"/>
    </body>
    <geom name="coffee_n1" type="box" pos="-6.7 2.6 0.2" size="0.35 0.5 0.2" material="desk"/>
    <body name="plant_n1">
      <geom name="plant_n1_pot" type="cylinder" pos="-4.35 1.35 0.2" size="0.18 0.2" material="planter"/>
      <geom name="plant_n1_leaves" type="ellipsoid" pos="-4.35 1.35 0.9" size="0.3 0.3 0.35" material="plant"/>
    </body>

    <!-- ============================ N2: office ============================ -->
    <body name="desk_n2">
      <geom name="desk_n2_top" type="box" pos="-3 3.15 0.745" size="0.7 0.35 0.015" material="desk"/>
      <geom name="desk_n2_leg_0" type="box" pos="-3.65 2.85 0.365" size="0.025 0.025 0.365" material="steel"/>
      <geom name="desk_n2_leg_1" type="box" pos="-3.65 3.45 0.365" size="0.025 0.025 0.365" material="steel"/>
    </body>
    <geom name="drawers_n2" type="box" pos="-2.5 3.15 0.3" size="0.2 0.3 0.3" material="cabinet"/>
    <geom name="monitor_n2" type="box" pos="-3 3.38 0.95" size="0.3 0.02 0.18" material="screen"/>
    <body name="chair_n2" pos="-3 2.45 0">
      <geom name="chair_n2_base" type="cylinder" pos="0 0 0.03" size="0.28 0.03" material="black"/>
      <geom name="chair_n2_column" type="cylinder" pos="0 0 0.25" size="0.03 0.19" material="steel"/>
      <geom name="chair_n2_seat" type="cylinder" pos="0 0 0.47" size="0.24 0.03" material="chair_green"/>
      <geom name="chair_n2_back" type="box" pos="0 -0.21 0.8" size="0.21 0.03 0.25" material="chair_green"/>
    </body>
    <geom name="filing_n2" type="box" pos="-3.72 1.6 0.65" size="0.22 0.45 0.65" material="cabinet"/>
    <geom name="bin_n2" type="cylinder" pos="-1.35 3.2 0.16" size="0.14 0.16" material="bin"/>
    <body name="plant_n2">
      <geom name="plant_n2_pot" type="cylinder" pos="-1.3 2.4 0.2" size="0.18 0.2" material="planter"/>
      <geom name="plant_n2_leaves" type="ellipsoid" pos="-1.3 2.4 0.9" size="0.3 0.3 0.35" material="plant"/>
    </body>

    <!-- ============================ N3: kitchenette ============================ -->
    <geom name="counter_n3" type="box" pos="0.13 3.2 0.45" size="1.07 0.3 0.45" material="counter"/>
    <geom name="cabinets_n3" type="box" pos="0.13 3.35 1.8" size="1.07 0.15 0.35" material="counter"/>
    <geom name="fridge_n3" type="box" pos="1.59 3.15 0.9" size="0.35 0.35 0.9" material="steel"/>
    <body name="table_n3">
      <geom name="table_n3_top" type="cylinder" pos="0 1.9 0.74" size="0.45 0.02" material="desk_white"/>
      <geom name="table_n3_column" type="cylinder" pos="0 1.9 0.38" size="0.05 0.34" material="steel"/>
      <geom name="table_n3_base" type="cylinder" pos="0 1.9 0.02" size="0.3 0.02" material="steel"/>
    </body>
    <geom name="stool_n3_0" type="cylinder" pos="-0.6 1.9 0.225" size="0.17 0.225" material="chair_red"/>
    <geom name="stool_n3_1" type="cylinder" pos="0.6 2.05 0.225" size="0.17 0.225" material="chair_yellow"/>
    <geom name="bin_n3" type="cylinder" pos="1.7 2.4 0.2" size="0.16 0.2" material="bin_green"/>

    <!-- ============================ open plan ============================ -->
    <!-- desk cluster A (x in [2.7, 4.5], y in [-2.7, -1.5]) and B (x in [5.5, 7.3], y in [-2.5, -1.3]) -->
    <body name="cluster_a">
      <geom name="cluster_a_top" type="box" pos="3.6 -2.1 0.745" size="0.9 0.6 0.015" material="desk_white"/>
      <geom name="cluster_a_screen" type="box" pos="3.6 -2.1 0.98" size="0.9 0.015 0.22" material="partition"/>
      <geom name="cluster_a_leg_0" type="box" pos="2.73 -2.67 0.365" size="0.025 0.025 0.365" material="steel"/>
      <geom name="cluster_a_leg_1" type="box" pos="4.47 -2.67 0.365" size="0.025 0.025 0.365" material="steel"/>
      <geom name="cluster_a_leg_2" type="box" pos="2.73 -1.53 0.365" size="0.025 0.025 0.365" material="steel"/>
      <geom name="cluster_a_leg_3" type="box" pos="4.47 -1.53 0.365" size="0.025 0.025 0.365" material="steel"/>
      <geom name="cluster_a_pedestal_0" type="box" pos="3.15 -2.4 0.3" size="0.2 0.22 0.3" material="cabinet"/>
      <geom name="cluster_a_pedestal_1" type="box" pos="4.05 -2.4 0.3" size="0.2 0.22 0.3" material="cabinet"/>
      <geom name="cluster_a_pedestal_2" type="box" pos="3.15 -1.8 0.3" size="0.2 0.22 0.3" material="cabinet"/>
      <geom name="cluster_a_pedestal_3" type="box" pos="4.05 -1.8 0.3" size="0.2 0.22 0.3" material="cabinet"/>
    </body>
    <body name="cluster_a_chair_0" pos="3.15 -3.05 0">
      <geom name="cluster_a_chair_0_base" type="cylinder" pos="0 0 0.03" size="0.28 0.03" material="black"/>
      <geom name="cluster_a_chair_0_column" type="cylinder" pos="0 0 0.25" size="0.03 0.19" material="steel"/>
      <geom name="cluster_a_chair_0_seat" type="cylinder" pos="0 0 0.47" size="0.24 0.03" material="chair_blue"/>
      <geom name="cluster_a_chair_0_back" type="box" pos="0 -0.21 0.8" size="0.21 0.03 0.25" material="chair_blue"/>
    </body>
    <body name="cluster_a_chair_1" pos="4.05 -3.05 0">
      <geom name="cluster_a_chair_1_base" type="cylinder" pos="0 0 0.03" size="0.28 0.03" material="black"/>
      <geom name="cluster_a_chair_1_column" type="cylinder" pos="0 0 0.25" size="0.03 0.19" material="steel"/>
      <geom name="cluster_a_chair_1_seat" type="cylinder" pos="0 0 0.47" size="0.24 0.03" material="chair_red"/>
      <geom name="cluster_a_chair_1_back" type="box" pos="0 -0.21 0.8" size="0.21 0.03 0.25" material="chair_red"/>
    </body>
    <body name="cluster_a_chair_2" pos="3.15 -1.15 0">
      <geom name="cluster_a_chair_2_base" type="cylinder" pos="0 0 0.03" size="0.28 0.03" material="black"/>
      <geom name="cluster_a_chair_2_column" type="cylinder" pos="0 0 0.25" size="0.03 0.19" material="steel"/>
      <geom name="cluster_a_chair_2_seat" type="cylinder" pos="0 0 0.47" size="0.24 0.03" material="chair_green"/>
      <geom name="cluster_a_chair_2_back" type="box" pos="0 0.21 0.8" size="0.21 0.03 0.25" material="chair_green"/>
    </body>
    <body name="cluster_a_chair_3" pos="4.05 -1.15 0">
      <geom name="cluster_a_chair_3_base" type="cylinder" pos="0 0 0.03" size="0.28 0.03" material="black"/>
      <geom name="cluster_a_chair_3_column" type="cylinder" pos="0 0 0.25" size="0.03 0.19" material="steel"/>
      <geom name="cluster_a_chair_3_seat" type="cylinder" pos="0 0 0.47" size="0.24 0.03" material="chair_yellow"/>
      <geom name="cluster_a_chair_3_back" type="box" pos="0 0.21 0.8" size="0.21 0.03 0.25" material="chair_yellow"/>
    </body>
    <body name="cluster_b">
      <geom name="cluster_b_top" type="box" pos="6.4 -1.9 0.745" size="0.9 0.6 0.015" material="desk_white"/>
      <geom name="cluster_b_screen" type="box" pos="6.4 -1.9 0.98" size="0.9 0.015 0.22" material="partition"/>
      <geom name="cluster_b_leg_0" type="box" pos="5.53 -2.47 0.365" size="0.025 0.025 0.365" material="steel"/>
      <geom name="cluster_b_leg_1" type="box" pos="7.27 -2.47 0.365" size="0.025 0.025 0.365" material="steel"/>
      <geom name="cluster_b_leg_2" type="box" pos="5.53 -1.33 0.365" size="0.025 0.025 0.365" material="steel"/>
      <geom name="cluster_b_leg_3" type="box" pos="7.27 -1.33 0.365" size="0.025 0.025 0.365" material="steel"/>
      <geom name="cluster_b_pedestal_0" type="box" pos="5.95 -2.2 0.3" size="0.2 0.22 0.3" material="cabinet"/>
      <geom name="cluster_b_pedestal_1" type="box" pos="6.85 -2.2 0.3" size="0.2 0.22 0.3" material="cabinet"/>
      <geom name="cluster_b_pedestal_2" type="box" pos="5.95 -1.6 0.3" size="0.2 0.22 0.3" material="cabinet"/>
      <geom name="cluster_b_pedestal_3" type="box" pos="6.85 -1.6 0.3" size="0.2 0.22 0.3" material="cabinet"/>
    </body>
    <body name="cluster_b_chair_0" pos="5.95 -2.85 0">
      <geom name="cluster_b_chair_0_base" type="cylinder" pos="0 0 0.03" size="0.28 0.03" material="black"/>
      <geom name="cluster_b_chair_0_column" type="cylinder" pos="0 0 0.25" size="0.03 0.19" material="steel"/>
      <geom name="cluster_b_chair_0_seat" type="cylinder" pos="0 0 0.47" size="0.24 0.03" material="chair_green"/>
      <geom name="cluster_b_chair_0_back" type="box" pos="0 -0.21 0.8" size="0.21 0.03 0.25" material="chair_green"/>
    </body>
    <body name="cluster_b_chair_1" pos="6.85 -2.85 0">
      <geom name="cluster_b_chair_1_base" type="cylinder" pos="0 0 0.03" size="0.28 0.03" material="black"/>
      <geom name="cluster_b_chair_1_column" type="cylinder" pos="0 0 0.25" size="0.03 0.19" material="steel"/>
      <geom name="cluster_b_chair_1_seat" type="cylinder" pos="0 0 0.47" size="0.24 0.03" material="chair_blue"/>
      <geom name="cluster_b_chair_1_back" type="box" pos="0 -0.21 0.8" size="0.21 0.03 0.25" material="chair_blue"/>
    </body>
    <body name="cluster_b_chair_2" pos="5.95 -0.95 0">
      <geom name="cluster_b_chair_2_base" type="cylinder" pos="0 0 0.03" size="0.28 0.03" material="black"/>
      <geom name="cluster_b_chair_2_column" type="cylinder" pos="0 0 0.25" size="0.03 0.19" material="steel"/>
      <geom name="cluster_b_chair_2_seat" type="cylinder" pos="0 0 0.47" size="0.24 0.03" material="chair_yellow"/>
      <geom name="cluster_b_chair_2_back" type="box" pos="0 0.21 0.8" size="0.21 0.03 0.25" material="chair_yellow"/>
    </body>
    <body name="cluster_b_chair_3" pos="6.85 -0.95 0">
      <geom name="cluster_b_chair_3_base" type="cylinder" pos="0 0 0.03" size="0.28 0.03" material="black"/>
      <geom name="cluster_b_chair_3_column" type="cylinder" pos="0 0 0.25" size="0.03 0.19" material="steel"/>
      <geom name="cluster_b_chair_3_seat" type="cylinder" pos="0 0 0.47" size="0.24 0.03" material="chair_red"/>
      <geom name="cluster_b_chair_3_back" type="box" pos="0 0.21 0.8" size="0.21 0.03 0.25" material="chair_red"/>
    </body>
    <geom name="filing_open_0" type="box" pos="7.775 -3.25 0.66" size="0.225 0.25 0.66" material="cabinet"/>
    <geom name="filing_open_1" type="box" pos="7.775 -2.75 0.66" size="0.225 0.25 0.66" material="cabinet_beige"/>
    <body name="plant_open">
      <geom name="plant_open_pot" type="cylinder" pos="2.35 -3.2 0.2" size="0.18 0.2" material="planter"/>
      <geom name="plant_open_leaves" type="ellipsoid" pos="2.35 -3.2 0.9" size="0.3 0.3 0.35" material="plant"/>
    </body>
    <geom name="bin_open" type="cylinder" pos="2.35 -1.6 0.16" size="0.14 0.16" material="bin"/>
    <!-- the breakout area behind partition_breakout (x in [2.06, 4.94], y in [1.34, 3.5]) -->
    <body name="sofa_breakout">
      <geom name="sofa_breakout_base" type="box" pos="3 3.15 0.21" size="0.8 0.35 0.21" material="sofa"/>
      <geom name="sofa_breakout_back" type="box" pos="3 3.42 0.63" size="0.8 0.08 0.21" material="sofa"/>
    </body>
    <geom name="coffee_breakout" type="box" pos="3 2.25 0.19" size="0.45 0.28 0.19" material="wood_dark"/>
    <geom name="ottoman" type="cylinder" pos="3.95 2.3 0.19" size="0.22 0.19" material="ottoman"/>
    <geom name="vending" type="box" pos="4.65 3.15 0.9" size="0.28 0.33 0.9" material="magenta"/>
    <body name="plant_breakout">
      <geom name="plant_breakout_pot" type="cylinder" pos="2.35 1.65 0.2" size="0.18 0.2" material="planter"/>
      <geom name="plant_breakout_leaves" type="ellipsoid" pos="2.35 1.65 0.9" size="0.3 0.3 0.35" material="plant"/>
    </body>

    <!-- ============================ meeting room ============================ -->
    <body name="meeting_table">
      <geom name="meeting_top" type="box" pos="6.7 2.55 0.74" size="0.65 0.42 0.02" material="wood_dark"/>
      <geom name="meeting_leg_0" type="cylinder" pos="6.12 2.2 0.36" size="0.03 0.36" material="steel"/>
      <geom name="meeting_leg_1" type="cylinder" pos="7.28 2.2 0.36" size="0.03 0.36" material="steel"/>
      <geom name="meeting_leg_2" type="cylinder" pos="6.12 2.9 0.36" size="0.03 0.36" material="steel"/>
      <geom name="meeting_leg_3" type="cylinder" pos="7.28 2.9 0.36" size="0.03 0.36" material="steel"/>
    </body>
    <body name="meeting_chair_0" pos="6.4 1.9 0">
      <geom name="meeting_chair_0_seat" type="box" pos="0 0 0.44" size="0.2 0.2 0.02" material="chair_blue"/>
      <geom name="meeting_chair_0_back" type="box" pos="0 -0.18 0.7" size="0.2 0.02 0.24" material="chair_blue"/>
      <geom name="meeting_chair_0_leg_0" type="cylinder" pos="-0.17 -0.17 0.21" size="0.02 0.21" material="chair_blue"/>
      <geom name="meeting_chair_0_leg_1" type="cylinder" pos="0.17 -0.17 0.21" size="0.02 0.21" material="chair_blue"/>
      <geom name="meeting_chair_0_leg_2" type="cylinder" pos="-0.17 0.17 0.21" size="0.02 0.21" material="chair_blue"/>
      <geom name="meeting_chair_0_leg_3" type="cylinder" pos="0.17 0.17 0.21" size="0.02 0.21" material="chair_blue"/>
    </body>
    <body name="meeting_chair_1" pos="7 1.9 0">
      <geom name="meeting_chair_1_seat" type="box" pos="0 0 0.44" size="0.2 0.2 0.02" material="chair_blue"/>
      <geom name="meeting_chair_1_back" type="box" pos="0 -0.18 0.7" size="0.2 0.02 0.24" material="chair_blue"/>
      <geom name="meeting_chair_1_leg_0" type="cylinder" pos="-0.17 -0.17 0.21" size="0.02 0.21" material="chair_blue"/>
      <geom name="meeting_chair_1_leg_1" type="cylinder" pos="0.17 -0.17 0.21" size="0.02 0.21" material="chair_blue"/>
      <geom name="meeting_chair_1_leg_2" type="cylinder" pos="-0.17 0.17 0.21" size="0.02 0.21" material="chair_blue"/>
      <geom name="meeting_chair_1_leg_3" type="cylinder" pos="0.17 0.17 0.21" size="0.02 0.21" material="chair_blue"/>
    </body>
    <body name="meeting_chair_2" pos="6.4 3.2 0">
      <geom name="meeting_chair_2_seat" type="box" pos="0 0 0.44" size="0.2 0.2 0.02" material="chair_blue"/>
      <geom name="meeting_chair_2_back" type="box" pos="0 0.18 0.7" size="0.2 0.02 0.24" material="chair_blue"/>
      <geom name="meeting_chair_2_leg_0" type="cylinder" pos="-0.17 -0.17 0.21" size="0.02 0.21" material="chair_blue"/>
      <geom name="meeting_chair_2_leg_1" type="cylinder" pos="0.17 -0.17 0.21" size="0.02 0.21" material="chair_blue"/>
      <geom name="meeting_chair_2_leg_2" type="cylinder" pos="-0.17 0.17 0.21" size="0.02 0.21" material="chair_blue"/>
      <geom name="meeting_chair_2_leg_3" type="cylinder" pos="0.17 0.17 0.21" size="0.02 0.21" material="chair_blue"/>
    </body>
    <body name="meeting_chair_3" pos="7 3.2 0">
      <geom name="meeting_chair_3_seat" type="box" pos="0 0 0.44" size="0.2 0.2 0.02" material="chair_blue"/>
      <geom name="meeting_chair_3_back" type="box" pos="0 0.18 0.7" size="0.2 0.02 0.24" material="chair_blue"/>
      <geom name="meeting_chair_3_leg_0" type="cylinder" pos="-0.17 -0.17 0.21" size="0.02 0.21" material="chair_blue"/>
      <geom name="meeting_chair_3_leg_1" type="cylinder" pos="0.17 -0.17 0.21" size="0.02 0.21" material="chair_blue"/>
      <geom name="meeting_chair_3_leg_2" type="cylinder" pos="-0.17 0.17 0.21" size="0.02 0.21" material="chair_blue"/>
      <geom name="meeting_chair_3_leg_3" type="cylinder" pos="0.17 0.17 0.21" size="0.02 0.21" material="chair_blue"/>
    </body>
    <body name="meeting_chair_4" pos="7.72 2.55 0">
      <geom name="meeting_chair_4_seat" type="box" pos="0 0 0.44" size="0.2 0.2 0.02" material="chair_red"/>
      <geom name="meeting_chair_4_back" type="box" pos="0.18 0 0.7" size="0.02 0.2 0.24" material="chair_red"/>
      <geom name="meeting_chair_4_leg_0" type="cylinder" pos="-0.17 -0.17 0.21" size="0.02 0.21" material="chair_red"/>
      <geom name="meeting_chair_4_leg_1" type="cylinder" pos="0.17 -0.17 0.21" size="0.02 0.21" material="chair_red"/>
      <geom name="meeting_chair_4_leg_2" type="cylinder" pos="-0.17 0.17 0.21" size="0.02 0.21" material="chair_red"/>
      <geom name="meeting_chair_4_leg_3" type="cylinder" pos="0.17 0.17 0.21" size="0.02 0.21" material="chair_red"/>
    </body>
    <geom name="sideboard" type="box" pos="5.28 2.5 0.225" size="0.22 0.6 0.225" material="cabinet_beige"/>
    <geom name="tv" type="box" pos="5.09 2.55 1.35" size="0.03 0.6 0.35" material="screen"/>
    <geom name="whiteboard" type="box" pos="7.97 1.5 1.4" size="0.02 0.6 0.45" material="whiteboard"/>
    <body name="plant_meeting">
      <geom name="plant_meeting_pot" type="cylinder" pos="7.7 3.2 0.2" size="0.18 0.2" material="planter"/>
      <geom name="plant_meeting_leaves" type="ellipsoid" pos="7.7 3.2 0.9" size="0.3 0.3 0.35" material="plant"/>
    </body>
  </worldbody>
</mujoco>
