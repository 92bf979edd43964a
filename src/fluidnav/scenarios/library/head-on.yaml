schema_version: 1
name: head-on
description: "A sphere (R 4 m) coming head-on at 0.8 m/s along the path."
dims: 3
dt_s: 0.1
t_max_s: 200
seed: 0
vehicle: {model: kinematic, speed_mps: 1.5, radius_m: 0.5, max_yaw_rate_dps: 15,
          max_pitch_rate_dps: 10, max_pitch_deg: 30, yaw_time_constant_s: 0.5,
          pitch_time_constant_s: 0.5}
start: {position_m: [0, 0, 20], heading_deg: 0, pitch_deg: 0}
goal: {position_m: [150, 0, 20], tolerance_m: 1.0}
obstacles:
  - {id: oncoming, shape: sphere, center_m: [130, 1, 20], radius_m: 4, velocity_mps: [-0.8, 0, 0]}
