"""Compute a characteristic wind curve from Python with the library calls the command line makes.

    python docs/examples/compute_cwc.py [OUT_DIR]

``run_cwc.py --speeds-kmh 160,320 --aq 0,1 --out OUT_DIR`` does exactly this: load the inputs with the
command-line overrides, compute the curve through the sweep engine, write the files. tests/test_docs.py
runs this file and compares its cwc.csv with the command line's, byte for byte.
"""
import sys
import time
from pathlib import Path

from assessment.runs.cwc import characteristic_wind_curve
from assessment.io.inputs import Overrides, load_inputs
from assessment.io.outputs import write_outputs

t0 = time.perf_counter()
# the shipped vehicle and scenario, two train speeds and two a_q values (any option of run_cwc.py is a field)
inputs = load_inputs(overrides=Overrides(train_speeds_kmh=(160.0, 320.0), a_q_ms2=(0.0, 1.0)))
print(inputs.vehicle.vehicle.name, "|", inputs.scenario.model, inputs.scenario.wind_model,
      inputs.scenario.solver.method)

result = characteristic_wind_curve(inputs)        # jobs, store, resume, progress: as on the command line
print(result.to_csv())                             # the table of cwc.csv
for point in result.points:                        # or the points themselves
    print(f"v = {point.train_speed_kmh:5.0f} km/h, a_q = {point.a_q_ms2:3.1f} m/s^2: "
          f"u_cr = {point.critical_wind_speed_ms:6.3f} m/s ({point.status}, {point.evaluations} evaluations)")

if len(sys.argv) > 1:                              # the files of a run folder, as run_cwc.py writes them
    out = Path(sys.argv[1])
    print("wrote", write_outputs(out, result, inputs, time.perf_counter() - t0))
