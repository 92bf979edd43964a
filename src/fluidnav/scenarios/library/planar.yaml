schema_version: 1
name: planar
description: "A 2-D scene: circle, ellipse, rectangle and superellipse in the horizontal plane."
dims: 2
dt_s: 0.1
t_max_s: 220
seed: 0
vehicle: {model: kinematic, speed_mps: 1.5, radius_m: 0.5, max_yaw_rate_dps: 15,
          max_pitch_rate_dps: 10, max_pitch_deg: 30, yaw_time_constant_s: 0.5,
          pitch_time_constant_s: 0.5}
start: {position_m: [0, 0], heading_deg: 0}
goal: {position_m: [150, 10], tolerance_m: 1.0}
obstacles:
  - {id: islet, shape: circle, center_m: [35, 2], radius_m: 8}
  - {id: shoal, shape: ellipse, center_m: [70, -4], semi_axes_m: [12, 5], orientation_deg: 30}
  - {id: quay, shape: rectangle, center_m: [100, 14], half_extents_m: [6, 10],
     orientation_deg: -15}
  - {id: caisson, shape: superellipse, center_m: [128, 6], semi_axes_m: [6, 6],
     exponents: [2, 2]}
