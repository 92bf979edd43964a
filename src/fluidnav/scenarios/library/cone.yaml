schema_version: 1
name: cone
description: "A seamount (cone R 12 m, 16 m high, apex up) rising into the path, as in the paper's figure 3."
dims: 3
dt_s: 0.1
t_max_s: 150
seed: 0
vehicle: {model: kinematic, speed_mps: 1.5, radius_m: 0.5, max_yaw_rate_dps: 15,
          max_pitch_rate_dps: 10, max_pitch_deg: 30, yaw_time_constant_s: 0.5,
          pitch_time_constant_s: 0.5}
start: {position_m: [0, 0, 30], heading_deg: 0, pitch_deg: 0}
goal: {position_m: [100, 0, 30], tolerance_m: 1.0}
obstacles:
  - {id: seamount, shape: cone, center_m: [50, 1, 40], radius_m: 12, height_m: 16}
