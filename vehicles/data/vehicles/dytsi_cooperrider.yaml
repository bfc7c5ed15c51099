schema_version: 1
name: DYTSI Cooperrider passenger car (five-mass and multibody models)
description: >-
  The conventional passenger car with two bogies and four rigid wheelsets of the DTU nonlinear railway
  dynamics work, as parameterised in the open code DYTSI. Masses, inertias, heights, spacings,
  stiffnesses and the secondary and yaw dampers come from that source (marked [D]); values derived
  from its element positions are marked [D derived] with the formula. Anti-roll bar, bump stops,
  primary damping, the wheel/rail profiles and the contact regularisation are assumptions of typical
  magnitude (marked [A]); the aerodynamics are the project's illustrative coach coefficients.
source: >-
  [D] D. Bigoni et al., DYTSI (DYnamics Train SImulation), Technical University of Denmark, repository
  daniele-bigoni/dytsi (LGPL-3.0): input/InputFiles/inputTransient-Cooperrider.xml (geometry r0, h1, h2,
  a, u1, u2, s1-s4, v1-v4, l1-l3, x1; stiffness k1-k5; damping D1-D6) and src/Models/CooperriderModel.cpp
  (masses, inertias, friction, the secondary shear stiffness of 150 kN/m, where each element sits).
  [A] assumption of this project, typical magnitude, not from a source.
aerodynamics_file: ../aero/illustrative_coach.yaml
mechanics:
  car_body:
    mass: 44388.0                   # [D]
    inertia: [2.80e5, 5.6e6, 5.6e6] # Ixx, Iyy, Izz [D]
    height_cog: 2.0596              # r0 + h1 + h2 = 0.425 + 0.0762 + 1.5584 [D]
  bogie:
    mass: 2918.9                    # [D]
    inertia: [6780.0, 6780.0, 6780.0]   # [D]
    height_cog: 0.5012              # r0 + h1 [D]
  wheelset:
    mass: 2044.0                    # 2 wheelsets x 1022 kg [D]
    height_cog: 0.425               # nominal rolling radius r0 [D]
  bogie_semi_spacing: 7.5           # u1 (bogie pivot distance 15 m) [D]
  contact_distance: 1.5             # 2 a, a = 0.75 m [D]
  primary:
    lateral_semi_spacing: 0.62      # s1, vertical and longitudinal axle-box springs [D]
    height: 0.425                   # axle height: the lateral springs act at the axle centre (z = -h1 from the frame CoG) [D]
    elements_per_side: 2            # one axle box per wheelset and side [D]
    vertical: {stiffness: 3.646e6, damping: 1.0e4}    # k3 [D]; damping [A] (the source has D4 = 0)
    lateral: {stiffness: 1.823e6, damping: 5.0e3}     # k1 [D]; damping [A] (the source has D5 = 0)
    vertical_bump_stop: null
    lateral_bump_stop: null
  secondary:
    lateral_semi_spacing: 0.68      # s3, vertical springs [D]
    # lateral springs k4 at r0 + h1 + s2 = 1.160 m [D] and the shear of the vertical springs between their seats at
    # 1.450 m and 1.750 m [D]: one stage height, the stiffness-weighted mean with the shear at mid-seat 1.60 m
    # [D derived, lumping assumption]: (182300 x 1.160 + 150000 x 1.60) / 332300
    height: 1.358
    elements_per_side: 1
    vertical: {stiffness: 3.333e5, damping: 2.0e4}    # k5, D1 [D]
    lateral: {stiffness: 3.323e5, damping: 2.92e4}    # k4 + 150 kN/m shear of the vertical spring [D]; D2 [D]
    vertical_bump_stop:             # emergency stop in compression [A]
      clearance_positive: null
      clearance_negative: 0.05
      deflection: [0.0, 0.005, 0.010, 0.020]
      force: [0.0, 1.0e4, 4.0e4, 2.0e5]
    lateral_bump_stop:              # progressive lateral stop at the bogie centre, +-40 mm gap [A]
      clearance_positive: 0.04
      clearance_negative: 0.04
      deflection: [0.0, 0.010, 0.020, 0.030]
      force: [0.0, 1.0e4, 4.0e4, 1.2e5]
  anti_roll_bar:
    # [A]: the source has none; without it the secondary roll stiffness (2 k5 s3^2 = 0.31 MN m/rad) barely
    # exceeds the car body's gravity term m g (h_cg - h_s) = 0.31 MN m/rad
    torsional_stiffness: 2.5e6
    torsional_damping: 1.0e5
multibody:
  running_gear: rigid               # [D]
  wheelsets_per_bogie: 2            # [D]
  semi_wheelbase: 1.074             # u2 (wheelbase 2.148 m) [D]
  wheelset:
    mass: 1022.0                    # [D]
    inertia: [678.0, 80.0, 678.0]   # Ixx, Iyy (spin axis), Izz [D]
  primary_longitudinal: {stiffness: 3.646e6, damping: 5.0e3}   # k2 per axle box [D]; damping [A] (the source has D3 = 0)
  # 2 k2 s1^2 = 2 x 3.646e6 x 0.62^2 [D derived]; damping 2 x 5e3 x 0.62^2 [A]
  primary_yaw: {stiffness: 2.803e6, damping: 3.844e3}
  # no traction link in the source: the longitudinal shear of the two vertical springs, 2 x 150 kN/m [D];
  # damping: the yaw dampers' longitudinal share, 2 D6 cos^2(21.6 deg) = 2 x 166669 x 0.865 [D derived]
  # (each damper runs from the frame at (0, +-1.35, 0) to the car body at (s4 = 0.759, +-1.65, 0) m; their lateral
  # share, 2 D6 sin^2 = 45 kN s/m, is left out [lumping assumption])
  secondary_longitudinal: {stiffness: 3.0e5, damping: 2.883e5}
  # stiffness: 2 x 150 kN/m x s3^2 [D derived]; damping: 2 D6 (1.35 m x 0.759 / 0.816)^2, the yaw dampers' lever arm
  # about the bogie centre [D derived]
  secondary_yaw: {stiffness: 1.387e5, damping: 5.255e5}
  track:                            # moving track body under each wheelset [A]
    mass: 250.0
    roll_inertia: 140.0             # rail masses at +-0.75 m
    lateral: {stiffness: 4.0e7, damping: 2.0e5}
    vertical: {stiffness: 1.0e8, damping: 2.0e5}
    roll: {stiffness: 2.0e7, damping: 1.0e5}
  contact:
    wheel_profile: S1002            # [A] (the source uses a tabulated 1:40 geometry, RSGEO/1o40)
    rail_profile: UIC60             # [A]
    track_gauge: 1.435              # standard gauge [A]
    flange_back_spacing: 1.360      # [A]; tread data at +-0.75 m = a [D]
    nominal_radius: 0.425           # r0 [D]
    rail_inclination: 0.025         # 1:40 [D]
    friction: 0.15                  # mu [D]
    delta0: 5.0e-6                  # eq. (9) (docs/contact.md) [A]
    damping: 4.0                    # Hunt-Crossley chi (docs/contact.md) [A]
    table_alpha: 5.0e-6             # eq. (8) (docs/contact.md) [A]
  time_step_s: 0.01                 # largest step passing the convergence check (docs/multibody.md)
  output_sample_period_s: 0.01
