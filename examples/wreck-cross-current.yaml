schema_version: 1
name: wreck-cross-current
description: "A REMUS 100 in a 0.3 m/s cross-current past a rotated wreck, two rocks and a survey vessel crossing far ahead (README, Known limits: the rolling optimiser's flips beside a box)."
dims: 3
dt_s: 0.05
t_max_s: 300
vehicle: {model: remus100}
current: {kind: constant, velocity_mps: [0.0, 0.3, 0.0]}
start: {position_m: [0, 0, 12], heading_deg: 0}
goal: {position_m: [220, 15, 14], tolerance_m: 3.0}
depth_limits_m: [3, 45]
obstacles:
  - {id: wreck, shape: cuboid, center_m: [70, 4, 18], half_extents_m: [18, 5, 7], orientation_deg: [25, 0, 0]}
  - {id: rock-a, shape: sphere, center_m: [120, -10, 14], radius_m: 7}
  - {id: rock-b, shape: ellipsoid, center_m: [160, 22, 16], semi_axes_m: [9, 6, 5]}
  - {id: vessel, shape: ellipsoid, semi_axes_m: [12, 4, 3], orientation_deg: [90, 0, 0],
     trajectory: [[0, 185, -80, 8], [200, 185, 80, 8]]}
