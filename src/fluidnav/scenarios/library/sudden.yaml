schema_version: 1
name: sudden
description: "A sphere (R 6 m) appears on the path at t = 25 s, its surface 6 m ahead of the vehicle: too close for fixed coefficients."
dims: 3
dt_s: 0.1
t_max_s: 150
seed: 0
vehicle: {model: kinematic, speed_mps: 1.5, radius_m: 0.5, max_yaw_rate_dps: 15,
          max_pitch_rate_dps: 10, max_pitch_deg: 30, yaw_time_constant_s: 0.5,
          pitch_time_constant_s: 0.5}
start: {position_m: [0, 0, 20], heading_deg: 0, pitch_deg: 0}
goal: {position_m: [100, 0, 20], tolerance_m: 1.0}
obstacles:
  - {id: surprise, shape: sphere, center_m: [50, 0.5, 20], radius_m: 6, appear_at_s: 25}
