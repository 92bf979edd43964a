schema_version: 1
name: harbour
description: "Harbour approach: a pier, a row of pilings, a rock, a seabed mound and a vessel crossing at 0.8 m/s."
dims: 3
dt_s: 0.1
t_max_s: 250
seed: 0
vehicle: {model: kinematic, speed_mps: 1.5, radius_m: 0.5, max_yaw_rate_dps: 15,
          max_pitch_rate_dps: 10, max_pitch_deg: 30, yaw_time_constant_s: 0.5,
          pitch_time_constant_s: 0.5}
start: {position_m: [0, -20, 8], heading_deg: 15, pitch_deg: 0}
goal: {position_m: [140, 20, 8], tolerance_m: 1.0}
depth_limits_m: [2, 40]
obstacles:
  - {id: pier, shape: cuboid, center_m: [45, -5, 5], half_extents_m: [20, 3, 10]}
  - {id: piling-1, shape: cylinder, center_m: [85, -2, 12], radius_m: 1.5, height_m: 30}
  - {id: piling-2, shape: cylinder, center_m: [85, 9, 12], radius_m: 1.5, height_m: 30}
  - {id: piling-3, shape: cylinder, center_m: [85, 20, 12], radius_m: 1.5, height_m: 30}
  - {id: rock, shape: sphere, center_m: [112, 14, 13], radius_m: 6}
  - {id: mound, shape: cone, center_m: [60, 28, 22], radius_m: 15, height_m: 11}
  - {id: vessel, shape: ellipsoid, semi_axes_m: [10, 3, 3], orientation_deg: [90, 0, 0],
     trajectory: [[0, 100, -50, 6], [150, 100, 70, 6]]}
