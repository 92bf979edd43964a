schema_version: 1
name: planning-20
description: '12 static obstacles beside the track and 8 vessels crossing it: 20 known
  obstacles in every planning cycle (the planning-cycle benchmark).'
dims: 3
dt_s: 0.1
t_max_s: 150
seed: 0
start:
  position_m: [0, 0, 20]
  heading_deg: 0
goal:
  position_m: [120, 0, 20]
  tolerance_m: 1.0
obstacles:
- id: p0
  shape: cylinder
  center_m: [20, 5.894484052768798, 20.0]
  radius_m: 2.0
  height_m: 30.0
- id: r1
  shape: sphere
  center_m: [27, -8.657296288514942, 15.12954370688479]
  radius_m: 2.1496904103547108
- id: b2
  shape: cuboid
  center_m: [34, 5.2779113170966285, 22.814925816910574]
  half_extents_m: [2.0, 1.5, 1.5]
  orientation_deg: [30, 0, 0]
- id: p3
  shape: cylinder
  center_m: [41, -4.909376159371227, 20.0]
  radius_m: 2.0
  height_m: 30.0
- id: r4
  shape: sphere
  center_m: [48, 7.445024163313422, 21.041582857257687]
  radius_m: 2.6067566809382403
- id: b5
  shape: cuboid
  center_m: [55, 11.650138038688787, 17.410413964985498]
  half_extents_m: [2.0, 1.5, 1.5]
  orientation_deg: [30, 0, 0]
- id: p6
  shape: cylinder
  center_m: [62, -9.569727973361243, 20.0]
  radius_m: 2.0
  height_m: 30.0
- id: r7
  shape: sphere
  center_m: [69, 4.011920668070689, 25.681523297196954]
  radius_m: 1.9476018345253134
- id: b8
  shape: cuboid
  center_m: [76, -11.133688563561257, 21.021955278690896]
  half_extents_m: [2.0, 1.5, 1.5]
  orientation_deg: [30, 0, 0]
- id: p9
  shape: cylinder
  center_m: [83, -7.770477321454651, 20.0]
  radius_m: 2.0
  height_m: 30.0
- id: r10
  shape: sphere
  center_m: [90, -9.655720765244988, 18.49092600174165]
  radius_m: 1.6362790702563867
- id: b11
  shape: cuboid
  center_m: [97, -9.284000539423158, 25.177566256896256]
  half_extents_m: [2.0, 1.5, 1.5]
  orientation_deg: [30, 0, 0]
- id: v0
  shape: sphere
  center_m: [30, 35.0, 20.0]
  radius_m: 1.5
  velocity_mps: [0.0, -0.7, 0.0]
- id: v1
  shape: sphere
  center_m: [39, -35.0, 20.0]
  radius_m: 1.5
  velocity_mps: [0.0, 0.7, 0.0]
- id: v2
  shape: sphere
  center_m: [48, 35.0, 20.0]
  radius_m: 1.5
  velocity_mps: [0.0, -0.7, 0.0]
- id: v3
  shape: sphere
  center_m: [57, -35.0, 20.0]
  radius_m: 1.5
  velocity_mps: [0.0, 0.7, 0.0]
- id: v4
  shape: sphere
  center_m: [66, 35.0, 20.0]
  radius_m: 1.5
  velocity_mps: [0.0, -0.7, 0.0]
- id: v5
  shape: sphere
  center_m: [75, -35.0, 20.0]
  radius_m: 1.5
  velocity_mps: [0.0, 0.7, 0.0]
- id: v6
  shape: sphere
  center_m: [84, 35.0, 20.0]
  radius_m: 1.5
  velocity_mps: [0.0, -0.7, 0.0]
- id: v7
  shape: sphere
  center_m: [93, -35.0, 20.0]
  radius_m: 1.5
  velocity_mps: [0.0, 0.7, 0.0]
