schema_version: 1
name: overtaking
description: "A slower vehicle (ellipsoid 10 x 4 x 4 m, 0.5 m/s) ahead on the path, moving the same way."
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
  - {id: slow-auv, shape: ellipsoid, center_m: [25, 0, 20], semi_axes_m: [5, 2, 2],
     velocity_mps: [0.5, 0, 0]}
