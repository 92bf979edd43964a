schema_version: 1
name: crossing
description: "Another vehicle (ellipsoid 12 x 4 x 4 m) crossing the path from the west at 1 m/s, on a collision course."
dims: 3
dt_s: 0.1
t_max_s: 180
seed: 0
vehicle: {model: kinematic, speed_mps: 1.5, radius_m: 0.5, max_yaw_rate_dps: 15,
          max_pitch_rate_dps: 10, max_pitch_deg: 30, yaw_time_constant_s: 0.5,
          pitch_time_constant_s: 0.5}
start: {position_m: [0, 0, 20], heading_deg: 0, pitch_deg: 0}
goal: {position_m: [120, 0, 20], tolerance_m: 1.0}
obstacles:
  - {id: crosser, shape: ellipsoid, center_m: [60, -40, 20], semi_axes_m: [6, 2, 2],
     orientation_deg: [90, 0, 0], velocity_mps: [0, 1.0, 0]}
