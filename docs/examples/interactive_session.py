"""A short interactive debugging session with the five-mass model and the multibody car (run it, or paste
it into IPython).

    python docs/examples/interactive_session.py            # everything headless
    python docs/examples/interactive_session.py --viewer   # and replay the multibody run in Exudyn's viewer

It builds the default coach, prints what Exudyn sees, solves one steady-wind equilibrium and reads
wheel loads, spring forces and eigenfrequencies; then it runs the multibody car of the same coach under
steady wind with Exudyn's solution file switched on, draws the wheel-rail contact figure (seed Fig. 18)
and, with --viewer on a machine with a display, replays the run with ``mbs.SolutionViewer``.
tests/test_docs.py runs this file (without --viewer).
"""
import os
import sys
import tempfile
from pathlib import Path

VIEWER = "--viewer" in sys.argv
if VIEWER:   # Exudyn reads the variable when it is imported: set, it opens no renderer and no viewer
    os.environ["EXUDYN_SUPPRESS_UI_WINDOW_OPEN"] = "0"
else:
    os.environ.setdefault("EXUDYN_SUPPRESS_UI_WINDOW_OPEN", "1")  # no renderer without a display

import numpy as np
import exudyn as exu

from assessment.settings.resources import default_scenario_file, default_vehicle_file
from wind.records import load_record
from assessment.settings.scenario import Scenario
from vehicles.records import load_vehicle
from assessment.criterion.unloading import gear_unloading
from vehicles.contract import CaseSettings
from vehicles.registry import open_case
from wind.loads import steady_loads

vehicle = load_vehicle(default_vehicle_file())
scenario = load_record(Scenario, default_scenario_file())

settings = CaseSettings(train_speed_ms=300 / 3.6, a_q_ms2=0.5, wind_side="right", solver=scenario.solver)
case = open_case("five_mass", vehicle, settings)   # the model contract (vehicles/contract.py)
mbs, h = case.mbs, case.handles              # the Exudyn system and the item numbers of the model
print(mbs)                                   # counts of nodes, objects, markers, loads, sensors
print(mbs.ComputeSystemDegreeOfFreedom())    # 17: the model's 11 and each bogie's x, pitch, yaw on stiff supports
print("Q0 [N] (front/rear x windward/lee):\n", case.static_wheel_loads)

loads = steady_loads(vehicle.aerodynamics, 300 / 3.6, 30.0, np.pi / 2)   # Fx, Fy, Fz, Mx, My, Mz [N, N m]
q = case.static_wheel_forces(loads / 2, loads / 2)  # [front, rear] x [windward, lee] [N]
print("dQ/Q0 per running gear:", gear_unloading(q, case.static_wheel_loads))
car = mbs.GetObject(h.car_body)["nodeNumber"]
print("car body [x, y, z, roll, pitch, yaw]:", mbs.GetNodeOutput(car, exu.OutputVariableType.Coordinates))
for name, items in h.springs.items():        # stage elements (6D, bump stops in their law), both gears
    print(name, [np.round(mbs.GetObjectOutput(i, exu.OutputVariableType.ForceLocal), 0) for i in items])
print(mbs.Inspect(h.springs["secondary"][0]))  # what a stage spring can report

eig = mbs.ComputeODE2Eigenvalues(computeComplexEigenvalues=True, useAbsoluteValues=False)[0]
freq = sorted({round(abs(v.imag) / (2 * np.pi), 2) for v in np.asarray(eig) if v.imag > 1e-6})
print("damped natural frequencies [Hz] (linearised at this state):", freq)
case.close()                                 # SC.Reset(): frees the symbolic user functions

# -- the multibody car: a run to watch (docs/multibody.md, "What you see") -----------------------------------
import matplotlib

if not VIEWER:
    matplotlib.use("Agg")
from exudyn.utilities import LoadSolutionFile

from assessment.plots.multibody import plot_contact_view
from wind.histories import steady_history, time_grid

mb_case = open_case("multibody", vehicle, CaseSettings(train_speed_ms=200 / 3.6, a_q_ms2=0.0, wind_side="right",
                                                       solver=scenario.solver), graphics=True)
folder = Path(tempfile.mkdtemp(prefix="cwc_session_"))
mb_case.solution_file = folder / "solution.txt"   # Exudyn's coordinates solution file (batch runs never write one)
mb_case.solution_write_period_s = 0.02
end = 8.0                                           # short, for the example; the assessment runs 60 s
t = time_grid(end, mb_case.time_step_s)
history = steady_history(vehicle.aerodynamics, 200 / 3.6, 30.0, np.pi / 2, t, 2.0, "right")
result = mb_case.transient(history, end)
print("dQ/Q0 at the end (front, rear):", gear_unloading(result.wheel_loads[-1], result.static_wheel_loads))
for w in mb_case.contact_configuration(end)[:2]:    # the leading wheelset: windward, lee
    print(f"{w.side:8s} contact angle {w.contact_angle:.4f} rad at y = {1e3 * w.point_track[0]:.1f} mm, "
          f"Q = {w.vertical_force / 1e3:.1f} kN")
view = mb_case.contact_view(end, mb_case.leading_wheelset(0))   # numbers only: profiles, points, forces
plot_contact_view(view).savefig(folder / "contact.png")
print("contact figure:", folder / "contact.png")
if VIEWER:   # the bodies carry boxes and cylinders (graphics=True); the viewer replays the file on this system
    mb_case.SC.visualizationSettings.general.autoFitScene = False
    mb_case.mbs.SolutionViewer(LoadSolutionFile(str(mb_case.solution_file)))   # starts the renderer itself
mb_case.close()
