schema_version: 1
name: remus-transit
description: 'The long transit (16 static obstacles, 4 crossing vessels) stretched by 5/3 along x for
  the REMUS 100 at 2.5 m/s: 300 s at dt 0.02 s, planner 10 Hz, autopilots 50 Hz, in a 0.3 m/s cross-current
  with ILOS (the remus100 episode-speed benchmark).'
dims: 3
dt_s: 0.02
dt_plan_s: 0.1
dt_control_s: 0.02
t_max_s: 300
seed: 0
vehicle:
  model: remus100
start:
  position_m:
  - 0
  - 0
  - 20
  heading_deg: 0
goal:
  position_m:
  - 758.333
  - 0
  - 20
  tolerance_m: 1.0
current:
  kind: constant
  velocity_mps:
  - 0.0
  - 0.3
  - 0.0
tracker:
  guidance: ilos
obstacles:
- id: s0
  shape: sphere
  center_m:
  - 66.666667
  - 3.28747258267156
  - 19.388784397520524
  radius_m: 4.575793759734148
- id: c1
  shape: cylinder
  center_m:
  - 108.888889
  - 2.3684163487123673
  - 15.941773478876495
  radius_m: 2.963433527455134
  height_m: 30.0
- id: b2
  shape: cuboid
  center_m:
  - 151.111111
  - 3.1336764238842356
  - 22.86064305276954
  half_extents_m:
  - 1.7562272653510917
  - 2.4007718757911345
  - 2.2415960484651625
  orientation_deg:
  - 34.14119910788814
  - 0
  - 0
- id: e3
  shape: ellipsoid
  center_m:
  - 193.333333
  - 1.726381440967975
  - 23.2276161327083
  semi_axes_m:
  - 2.6085354970683277
  - 2.068096804461942
  - 2.886461967539587
- id: s4
  shape: sphere
  center_m:
  - 235.555556
  - -5.234192926749897
  - 23.276311719925822
  radius_m: 3.8949931973661944
- id: c5
  shape: cylinder
  center_m:
  - 277.777778
  - 3.097052881024485
  - 18.545259681298685
  radius_m: 2.956047036592355
  height_m: 30.0
- id: b6
  shape: cuboid
  center_m:
  - 320.0
  - 4.717453455866373
  - 22.78383497073762
  half_extents_m:
  - 1.8892774157039351
  - 2.4334420074540684
  - 1.5876075315744576
  orientation_deg:
  - -27.656840634596172
  - 0
  - 0
- id: e7
  shape: ellipsoid
  center_m:
  - 362.222222
  - 2.1965874389094555
  - 22.447621559078172
  semi_axes_m:
  - 3.918774331085525
  - 2.31456339534538
  - 2.4261492650871723
- id: s8
  shape: sphere
  center_m:
  - 404.444444
  - -0.3653302646903054
  - 16.89471359084286
  radius_m: 2.389764516006415
- id: c9
  shape: cylinder
  center_m:
  - 446.666667
  - -0.2915408852887946
  - 17.26909349050884
  radius_m: 2.5047209920237656
  height_m: 30.0
- id: b10
  shape: cuboid
  center_m:
  - 488.888889
  - -0.7541769735320312
  - 23.326781960578373
  half_extents_m:
  - 2.9005302040044985
  - 2.1247332827640824
  - 3.164519602790402
  orientation_deg:
  - 24.38114859974415
  - 0
  - 0
- id: e11
  shape: ellipsoid
  center_m:
  - 531.111111
  - -1.350259451637907
  - 17.883281039302442
  semi_axes_m:
  - 3.2062387599374387
  - 1.8493812090232744
  - 1.9997705061877709
- id: s12
  shape: sphere
  center_m:
  - 573.333333
  - -5.911652762987934
  - 22.869243775021385
  radius_m: 3.994552569776096
- id: c13
  shape: cylinder
  center_m:
  - 615.555556
  - 2.461984543516021
  - 22.807290310219678
  radius_m: 2.1883736633075097
  height_m: 30.0
- id: b14
  shape: cuboid
  center_m:
  - 657.777778
  - 0.8248943514347253
  - 16.397969981276574
  half_extents_m:
  - 1.7290601470719469
  - 2.8368059235809433
  - 2.442192412286265
  orientation_deg:
  - 5.218888518495106
  - 0
  - 0
- id: e15
  shape: ellipsoid
  center_m:
  - 700.0
  - 3.179986288992307
  - 21.347183200005908
  semi_axes_m:
  - 2.8839485016449897
  - 2.898017901863534
  - 2.2598752451565307
- id: v0
  shape: sphere
  center_m:
  - 133.333333
  - -30.0
  - 20.0
  radius_m: 2.0
  velocity_mps:
  - 0.0
  - 0.6
  - 0.0
- id: v1
  shape: sphere
  center_m:
  - 283.333333
  - -30.0
  - 20.0
  radius_m: 2.0
  velocity_mps:
  - 0.0
  - 0.6
  - 0.0
- id: v2
  shape: sphere
  center_m:
  - 433.333333
  - -30.0
  - 20.0
  radius_m: 2.0
  velocity_mps:
  - 0.0
  - 0.6
  - 0.0
- id: v3
  shape: sphere
  center_m:
  - 583.333333
  - -30.0
  - 20.0
  radius_m: 2.0
  velocity_mps:
  - 0.0
  - 0.6
  - 0.0
