schema_version: 1
name: pillars
description: "A dense field of 23 vertical pillars (R 2.5 m) with 9 m gaps, across the whole path."
dims: 3
dt_s: 0.1
t_max_s: 220
seed: 0
vehicle: {model: kinematic, speed_mps: 1.5, radius_m: 0.5, max_yaw_rate_dps: 15,
          max_pitch_rate_dps: 10, max_pitch_deg: 30, yaw_time_constant_s: 0.5,
          pitch_time_constant_s: 0.5}
start: {position_m: [0, 0, 20], heading_deg: 0, pitch_deg: 0}
goal: {position_m: [130, 0, 20], tolerance_m: 1.0}
obstacles:
  - {id: p01, shape: cylinder, center_m: [30, -28, 20], radius_m: 2.5, height_m: 60}
  - {id: p02, shape: cylinder, center_m: [30, -14, 20], radius_m: 2.5, height_m: 60}
  - {id: p03, shape: cylinder, center_m: [30, 0, 20], radius_m: 2.5, height_m: 60}
  - {id: p04, shape: cylinder, center_m: [30, 14, 20], radius_m: 2.5, height_m: 60}
  - {id: p05, shape: cylinder, center_m: [30, 28, 20], radius_m: 2.5, height_m: 60}
  - {id: p06, shape: cylinder, center_m: [45, -21, 20], radius_m: 2.5, height_m: 60}
  - {id: p07, shape: cylinder, center_m: [45, -7, 20], radius_m: 2.5, height_m: 60}
  - {id: p08, shape: cylinder, center_m: [45, 7, 20], radius_m: 2.5, height_m: 60}
  - {id: p09, shape: cylinder, center_m: [45, 21, 20], radius_m: 2.5, height_m: 60}
  - {id: p10, shape: cylinder, center_m: [60, -28, 20], radius_m: 2.5, height_m: 60}
  - {id: p11, shape: cylinder, center_m: [60, -14, 20], radius_m: 2.5, height_m: 60}
  - {id: p12, shape: cylinder, center_m: [60, 0, 20], radius_m: 2.5, height_m: 60}
  - {id: p13, shape: cylinder, center_m: [60, 14, 20], radius_m: 2.5, height_m: 60}
  - {id: p14, shape: cylinder, center_m: [60, 28, 20], radius_m: 2.5, height_m: 60}
  - {id: p15, shape: cylinder, center_m: [75, -21, 20], radius_m: 2.5, height_m: 60}
  - {id: p16, shape: cylinder, center_m: [75, -7, 20], radius_m: 2.5, height_m: 60}
  - {id: p17, shape: cylinder, center_m: [75, 7, 20], radius_m: 2.5, height_m: 60}
  - {id: p18, shape: cylinder, center_m: [75, 21, 20], radius_m: 2.5, height_m: 60}
  - {id: p19, shape: cylinder, center_m: [90, -28, 20], radius_m: 2.5, height_m: 60}
  - {id: p20, shape: cylinder, center_m: [90, -14, 20], radius_m: 2.5, height_m: 60}
  - {id: p21, shape: cylinder, center_m: [90, 0, 20], radius_m: 2.5, height_m: 60}
  - {id: p22, shape: cylinder, center_m: [90, 14, 20], radius_m: 2.5, height_m: 60}
  - {id: p23, shape: cylinder, center_m: [90, 28, 20], radius_m: 2.5, height_m: 60}
