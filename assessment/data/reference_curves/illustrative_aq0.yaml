schema_version: 1
name: illustrative reference curve
illustrative: true
source: >-
  ILLUSTRATIVE - NOT THE TSI VALUES. Invented by this project to demonstrate the comparison; it has no
  normative meaning. Replace it with the characteristic reference wind curve (CRWC) you hold, transcribed
  from the TSI in force (see docs/reference-curves.md for how).
description: A smooth decreasing curve of plausible magnitude for a_q = 0 and a 90 deg wind angle.
a_q_ms2: 0.0
wind_angle_deg: 90.0
wind_speed_definition: steady       # invented for the default (steady-wind) run; a gust or stochastic CWC is not judged against it
train_speed_kmh: [120.0, 160.0, 200.0, 250.0, 300.0, 350.0, 400.0]
wind_speed_ms: [40.0, 37.5, 35.5, 33.0, 31.0, 29.0, 27.0]
