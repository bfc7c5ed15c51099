"""The files a vehicle's model blocks name are inputs like the vehicle file: a stored point's inputs carry their
sha256 (``assessment.runs.points``), found without the assessment naming a model (``Vehicle.referenced_files``)."""
import dataclasses
import hashlib

from assessment.runs.points import _profile_hashes
from assessment.settings.resources import data_file
from vehicles.records import VehicleData, load_vehicle


def _with_profiles(vehicle, wheel, rail):
    mb = vehicle.multibody
    contact = dataclasses.replace(mb.contact, wheel_profile=wheel, rail_profile=rail)
    return dataclasses.replace(vehicle, multibody=dataclasses.replace(mb, contact=contact))


def test_built_in_profiles_are_no_files_and_a_five_mass_vehicle_names_none():
    data = load_vehicle(data_file("vehicles", "ice3_intermediate.yaml"))
    assert data.vehicle.referenced_files() == ()
    assert dataclasses.replace(data.vehicle, multibody=None).referenced_files() == ()


def test_simpack_profile_files_are_named_and_hashed(tmp_path):
    data = load_vehicle(data_file("vehicles", "ice3_intermediate.yaml"))
    vehicle = _with_profiles(data.vehicle, "wheel.prw", "rail.prr")
    assert vehicle.referenced_files() == ("wheel.prw", "rail.prr")
    (tmp_path / "wheel.prw").write_bytes(b"wheel")
    hashes = _profile_hashes(VehicleData(vehicle, data.aerodynamics, str(tmp_path / "v.yaml"), data.aerodynamics_file))
    assert hashes == {"wheel.prw": hashlib.sha256(b"wheel").hexdigest(),
                      "rail.prr": None}        # named but missing: recorded as such, not skipped
