schema_version: 1
name: test reference curve (declared official)
illustrative: false
source: written by the report tests; stands for a curve the user transcribed from the TSI
a_q_ms2: 1.0
wind_angle_deg: 90.0
wind_speed_definition: steady
train_speed_kmh: [120.0, 400.0]
wind_speed_ms: [30.0, 18.0]
