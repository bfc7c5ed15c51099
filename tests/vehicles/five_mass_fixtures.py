"""Shared inputs for the five-mass tests: the shipped vehicle, variants of it, and cases of it."""
import dataclasses

from assessment.settings.resources import data_file
from assessment.settings.scenario import Scenario
from assessment.criterion.unloading import gear_unloading
from vehicles.five_mass.case import FiveMassCase
from vehicles.contract import CaseSettings, SolverSettings
from vehicles.records import load_vehicle
from wind.records import load_record

VEHICLE_FILE = data_file("vehicles", "ice3_intermediate.yaml")
SCENARIO_FILE = data_file("scenarios", "default.yaml")


def default_vehicle():
    return load_vehicle(VEHICLE_FILE)


def default_scenario():
    return load_record(Scenario, SCENARIO_FILE)


def with_mechanics(vehicle, mech):
    """The loaded vehicle with its five-mass block replaced."""
    return dataclasses.replace(vehicle, vehicle=dataclasses.replace(vehicle.vehicle, mechanics=mech))


def five_mass_case(mech=None, a_q_ms2=0.0, wind_side="right", solver=None, gravity=9.81, symbolic=True,
                   train_speed_ms=300 / 3.6, wheelset_bodies=False, separate_anti_roll_bars=False):
    """A FiveMassCase of the default vehicle, or of it with the mechanics ``mech``."""
    vehicle = default_vehicle()
    if mech is not None:
        vehicle = with_mechanics(vehicle, mech)
    settings = CaseSettings(train_speed_ms=train_speed_ms, a_q_ms2=a_q_ms2, wind_side=wind_side,
                            solver=solver or SolverSettings(), gravity=gravity)
    return FiveMassCase(vehicle, settings, symbolic=symbolic, wheelset_bodies=wheelset_bodies,
                        separate_anti_roll_bars=separate_anti_roll_bars)


def unloading_under(case, front, rear):
    """dQ/Q0 per running gear of the static equilibrium under half-car loads."""
    return gear_unloading(case.static_wheel_forces(front, rear), case.static_wheel_loads)


def without_bump_stops(mech):
    """The same mechanics with every bump stop removed."""
    stages = {s: dataclasses.replace(getattr(mech, s), vertical_bump_stop=None, lateral_bump_stop=None)
              for s in ("primary", "secondary")}
    return dataclasses.replace(mech, **stages)


def scaled_stiffness(mech, factor):
    """Every suspension stiffness (and the anti-roll bar) multiplied by ``factor``; no bump stops."""
    mech = without_bump_stops(mech)

    def stage(s):
        return dataclasses.replace(
            s, vertical=dataclasses.replace(s.vertical, stiffness=s.vertical.stiffness * factor),
            lateral=dataclasses.replace(s.lateral, stiffness=s.lateral.stiffness * factor))
    arb = dataclasses.replace(mech.anti_roll_bar, torsional_stiffness=mech.anti_roll_bar.torsional_stiffness * factor)
    return dataclasses.replace(mech, primary=stage(mech.primary), secondary=stage(mech.secondary), anti_roll_bar=arb)
