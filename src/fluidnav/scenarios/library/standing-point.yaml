schema_version: 1
name: standing-point
description: "Goal straight behind a sphere, no tangential term (sigma0 = 0): fixed coefficients meet the standing point."
dims: 3
dt_s: 0.1
t_max_s: 150
seed: 0
vehicle: {model: kinematic, speed_mps: 1.5, radius_m: 0.5, max_yaw_rate_dps: 15,
          max_pitch_rate_dps: 10, max_pitch_deg: 30, yaw_time_constant_s: 0.5,
          pitch_time_constant_s: 0.5}
start: {position_m: [0, 0, 20], heading_deg: 0, pitch_deg: 0}
goal: {position_m: [100, 0, 20], tolerance_m: 1.0}
planner: {sigma0: 0.0}
obstacles:
  - {id: rock, shape: sphere, center_m: [50, 0, 20], radius_m: 8}
