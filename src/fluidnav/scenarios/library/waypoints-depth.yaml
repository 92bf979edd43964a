schema_version: 1
name: waypoints-depth
description: "A route of waypoints changing depth inside depth limits [5, 50] m, past a rock and a wreck."
dims: 3
dt_s: 0.1
t_max_s: 250
seed: 0
vehicle: {model: kinematic, speed_mps: 1.5, radius_m: 0.5, max_yaw_rate_dps: 15,
          max_pitch_rate_dps: 10, max_pitch_deg: 30, yaw_time_constant_s: 0.5,
          pitch_time_constant_s: 0.5}
start: {position_m: [0, 0, 10], heading_deg: 0, pitch_deg: 0}
goal: {position_m: [130, 0, 15], tolerance_m: 1.0}
waypoints_m:
  - [40, 20, 25]
  - [85, -10, 35]
depth_limits_m: [5, 50]
obstacles:
  - {id: rock, shape: sphere, center_m: [62, 8, 30], radius_m: 6}
  - {id: wreck, shape: cuboid, center_m: [108, -6, 28], half_extents_m: [9, 3, 3],
     orientation_deg: [-20, 0, 0]}
