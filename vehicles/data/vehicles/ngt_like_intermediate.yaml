schema_version: 1
name: NGT-like light-weight double-deck intermediate car with IRW sets (five-mass and multibody models)
description: >-
  An intermediate car in the spirit of the DLR Next Generation Train coach of the seed (sec. 3.2, 5.2):
  light-weight double-deck body, two running gears with two sets of independently rotating wheels (IRW)
  each, 8 wheels. Only the static wheel load is taken from the seed; the masses are chosen to give it
  exactly (total 47 076 kg: 8 x 57 727 N / 9.81 m/s^2). Every other number is an assumption of typical
  magnitude ([A]); it describes no real vehicle (the NGT data are not public). The seed's active guidance
  of the IRW sets is not modelled: the IRW sets are guided passively by the primary yaw stiffness.
source: >-
  [S] Heckmann & Grether (2015), The DLR RailwayDynamics Library: the Crosswind Stability Problem, sec. 5.2:
  static wheel load 57 727 N per wheel; sec. 3.2: IRW sets on a wheel carrier, S1002 / UIC 60 contact.
  [A] assumption of this project, typical magnitude, not from a source.
aerodynamics_file: ../aero/illustrative_coach.yaml
mechanics:
  car_body:
    mass: 36076.0                   # [A], so that the wheel load is 57 727 N [S]: 47076 - 2 x 2700 - 4 x 1400 kg
    inertia: [9.0e4, 2.0e6, 2.0e6]  # double-deck shell [A]
    height_cog: 2.0                 # double-deck body [A]
  bogie:
    mass: 2700.0                    # running-gear frame [A]
    inertia: [1800.0, 2200.0, 3800.0]   # [A]
    height_cog: 0.60                # [A]
  wheelset:
    mass: 2800.0                    # 2 IRW sets x 1400 kg [A]
    height_cog: 0.46                # nominal rolling radius [A]
  bogie_semi_spacing: 8.75          # [A]
  contact_distance: 1.5             # standard gauge, tread data at +-0.75 m [A]
  primary:
    lateral_semi_spacing: 1.0       # [A]
    height: 0.46                    # axle height [A]
    elements_per_side: 2            # one per IRW set and side [A]
    vertical: {stiffness: 1.0e6, damping: 1.0e4}      # [A]
    lateral: {stiffness: 4.0e6, damping: 1.0e4}       # [A]
    vertical_bump_stop: null
    lateral_bump_stop: null
  secondary:
    lateral_semi_spacing: 1.0       # air springs 2.0 m apart [A]
    height: 1.0                     # [A]
    elements_per_side: 1
    vertical: {stiffness: 3.0e5, damping: 2.0e4}      # [A]
    lateral: {stiffness: 1.2e5, damping: 3.0e4}       # [A]
    vertical_bump_stop:             # emergency stop in compression [A]
      clearance_positive: null
      clearance_negative: 0.05
      deflection: [0.0, 0.005, 0.010, 0.020]
      force: [0.0, 1.0e4, 4.0e4, 2.0e5]
    lateral_bump_stop:              # progressive lateral stop at the running-gear centre, +-40 mm gap [A]
      clearance_positive: 0.04
      clearance_negative: 0.04
      deflection: [0.0, 0.010, 0.020, 0.030]
      force: [0.0, 1.0e4, 4.0e4, 1.2e5]
  anti_roll_bar:
    torsional_stiffness: 2.5e6      # [A]
    torsional_damping: 1.0e5        # [A]
multibody:
  running_gear: irw                 # IRW sets on a wheel carrier [S]
  wheelsets_per_bogie: 2            # 8 wheels, 2 running gears [A]
  semi_wheelbase: 1.25              # [A]
  wheelset:
    mass: 1400.0                    # IRW set: carrier and both wheels [A]
    inertia: [900.0, 100.0, 900.0]  # Ixx, Iyy (wheel spin axis; unused for IRW), Izz [A]
  primary_longitudinal: {stiffness: 1.0e7, damping: 5.0e3}   # per carrier bearing [A]
  primary_yaw: {stiffness: 2.0e7, damping: 1.0e4}            # passive yaw guidance of the IRW set [A]
  secondary_longitudinal: {stiffness: 5.0e6, damping: 5.0e4} # traction link [A]
  secondary_yaw: {stiffness: 2.4e5, damping: 1.0e6}          # air-spring shear and yaw dampers [A]
  track:                            # moving track body under each IRW set [A]
    mass: 250.0
    roll_inertia: 140.0             # rail masses at +-0.75 m
    lateral: {stiffness: 4.0e7, damping: 2.0e5}
    vertical: {stiffness: 1.0e8, damping: 2.0e5}
    roll: {stiffness: 2.0e7, damping: 1.0e5}
  contact:
    wheel_profile: S1002            # [S]
    rail_profile: UIC60             # [S]
    track_gauge: 1.435              # [A]
    flange_back_spacing: 1.360      # [A]
    nominal_radius: 0.46            # [A]
    rail_inclination: 0.025         # 1:40 [A]
    friction: 0.35                  # dry rail [A]
    delta0: 5.0e-6                  # eq. (9) [S], value docs/contact.md [A]
    damping: 4.0                    # Hunt-Crossley chi (docs/contact.md) [A]
    table_alpha: 5.0e-6             # eq. (8) [S], value docs/contact.md [A]
  time_step_s: 0.01                 # largest step passing the convergence check (docs/multibody.md)
  output_sample_period_s: 0.01
