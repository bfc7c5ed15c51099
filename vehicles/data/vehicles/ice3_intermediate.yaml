schema_version: 1
name: ICE3-like high-speed intermediate coach
description: >-
  Default vehicle of the tool: a high-speed intermediate car of the AVE S-103 / ICE 3 (Velaro E) kind
  in the five-mass model structure of EN 14067-6 Annex H. Masses, pitch inertias, bogie spacing and the
  vertical suspension come from a public source; everything lateral, all roll data, heights, spacings
  and bump stops are assumptions of typical magnitude (marked "assumption" below).
source: >-
  [G] J. Goicolea (2014), "Simplified Mechanical Description of AVE S-103 - ICE3 Velaro E High Speed
  Train", UPM, https://oa.upm.es/43946/ , values as read from DanielCanteroNTNU/TTB-2D
  TrainProp_AVE_S103_ICE3_Velaro_E_C2367.m (per-element values: the 2-D model's doubled properties halved).
  [A] assumption of this project, typical magnitude for a high-speed coach, not from a source.
aerodynamics_file: ../aero/illustrative_coach.yaml
mechanics:
  car_body:
    mass: 47800.0                   # [G]
    inertia: [80000.0, 1957888.0, 1960000.0]   # Ixx [A] (box estimate with underfloor mass), Iyy [G], Izz [A] ~ Iyy
    height_cog: 1.70                # [A]
  bogie:
    mass: 3500.0                    # [G]
    inertia: [1900.0, 1715.0, 3600.0]          # Ixx [A], Iyy [G], Izz [A] ~ Ixx + Iyy
    height_cog: 0.60                # [A]
  wheelset:
    mass: 3600.0                    # 2 wheelsets x 1800 kg [G]
    height_cog: 0.46                # nominal rolling radius 460 mm [A]
  bogie_semi_spacing: 8.6875        # half of 17.375 m bogie-centre distance [G]
  contact_distance: 1.5             # standard gauge, contact points ~1.5 m apart (domain notes)
  primary:
    lateral_semi_spacing: 1.0       # axle-box springs 2.0 m apart [A]
    height: 0.46                    # axle level [A]
    elements_per_side: 2            # one per axle box, two axles per bogie
    vertical: {stiffness: 1.2e6, damping: 1.0e4}      # per axle box [G]
    lateral: {stiffness: 5.0e6, damping: 1.0e4}       # wheelset guidance [A]
    vertical_bump_stop: null
    lateral_bump_stop: null
  secondary:
    lateral_semi_spacing: 1.0       # air springs 2.0 m apart [A]
    height: 0.95                    # effective air-spring height [A]
    elements_per_side: 1
    vertical: {stiffness: 3.5e5, damping: 2.0e4}      # per air spring [G]
    lateral: {stiffness: 1.2e5, damping: 3.0e4}       # air-spring shear stiffness, lateral damper [A]
    vertical_bump_stop:             # air-spring emergency stop in compression [A]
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
    torsional_stiffness: 2.0e6      # [A]
    torsional_damping: 1.0e5        # roll damping of air-spring throttles and vertical dampers, lumped here [A]
multibody:                          # the multibody car (docs/multibody.md); shares the mechanics block above
  running_gear: rigid               # conventional rigid wheelsets [A]
  wheelsets_per_bogie: 2            # [G]
  semi_wheelbase: 1.25              # half of the 2.5 m bogie wheelbase [G]
  wheelset:
    mass: 1800.0                    # [G] (mechanics.wheelset.mass = 2 x 1800 kg)
    inertia: [1000.0, 120.0, 1000.0]   # Ixx, Iyy (spin axis), Izz [A]
  primary_longitudinal: {stiffness: 1.5e7, damping: 5.0e3}   # per axle box, stiff guidance of a high-speed bogie [A]
  primary_yaw: {stiffness: 3.0e7, damping: 1.0e4}            # per wheelset: 2 k_x b_p^2 with b_p = 1.0 m [A]
  secondary_longitudinal: {stiffness: 5.0e6, damping: 5.0e4} # per bogie: traction link [A]
  secondary_yaw: {stiffness: 2.4e5, damping: 1.35e6}         # per bogie: air-spring shear 2 k_y b_s^2; yaw dampers 2 x 4e5 N s/m at 1.3 m [A]
  track:                            # moving track body under each wheelset [A]
    mass: 250.0
    roll_inertia: 140.0             # rail masses at +-0.75 m
    lateral: {stiffness: 4.0e7, damping: 2.0e5}
    vertical: {stiffness: 1.0e8, damping: 2.0e5}
    roll: {stiffness: 2.0e7, damping: 1.0e5}
  contact:
    wheel_profile: S1002            # EN 13715 profile [A]
    rail_profile: UIC60             # EN 13674-1 (60E1) [A]
    track_gauge: 1.435              # standard gauge [A]
    flange_back_spacing: 1.360      # nominal for standard-gauge wheelsets [A]
    nominal_radius: 0.46            # = mechanics.wheelset.height_cog [A]
    rail_inclination: 0.025         # 1:40 [A]
    friction: 0.35                  # dry rail [A]
    delta0: 5.0e-6                  # eq. (9), well below the static penetration (docs/contact.md) [A]
    damping: 4.0                    # Hunt-Crossley chi (docs/contact.md) [A]
    table_alpha: 5.0e-6             # eq. (8) (docs/contact.md) [A]
  time_step_s: 0.01                 # largest step passing the convergence check (docs/multibody.md)
  output_sample_period_s: 0.01
