"""The multibody block of the vehicle file and the model's registry entry (no simulation)."""
import dataclasses

import pytest
import yaml

from assessment.settings.resources import data_file
from assessment.settings.scenario import Scenario
from vehicles import registry
from vehicles.contract import CaseSettings
from vehicles.records import load_vehicle
from wind.records import InputError, load_record

SHIPPED = ("ice3_intermediate.yaml", "dytsi_cooperrider.yaml", "ngt_like_intermediate.yaml")


def _variant(tmp_path, name, edit):
    """A copy of a shipped vehicle file (next to its aerodynamics file) with ``edit`` applied to its YAML."""
    src = data_file("vehicles", name)
    data = yaml.safe_load(src.read_text())
    edit(data)
    folder = tmp_path / "vehicles"
    folder.mkdir(exist_ok=True)
    (tmp_path / "aero").mkdir(exist_ok=True)
    (tmp_path / "aero" / "illustrative_coach.yaml").write_text(data_file("aero", "illustrative_coach.yaml").read_text())
    path = folder / name
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_vehicles_load_with_their_multibody_block(name):
    v = load_vehicle(data_file("vehicles", name))
    mb = v.vehicle.multibody
    assert mb is not None
    assert mb.wheelsets_per_bogie * mb.wheelset.mass == pytest.approx(v.mechanics.wheelset.mass, rel=1e-12)
    assert mb.contact.nominal_radius == pytest.approx(v.mechanics.wheelset.height_cog, abs=1e-9)


def test_ngt_like_car_has_the_seed_wheel_load():
    """Seed sec. 5.2: 57 727 N per wheel; the file's masses are chosen to give it (8 wheels, g = 9.81)."""
    v = load_vehicle(data_file("vehicles", "ngt_like_intermediate.yaml"))
    assert v.mechanics.total_mass * 9.81 / 8 == pytest.approx(57727.0, abs=0.5)   # printed to 1 N
    assert v.vehicle.multibody.running_gear == "irw"


def test_unknown_key_in_the_block_is_refused_naming_block_and_key(tmp_path):
    path = _variant(tmp_path, "ice3_intermediate.yaml", lambda d: d["multibody"]["track"].update(stiffnes=1.0))
    with pytest.raises(InputError) as err:
        load_vehicle(path)
    assert "multibody.track" in str(err.value) and "stiffnes" in str(err.value)


def test_out_of_range_value_is_refused_naming_its_key_path(tmp_path):
    path = _variant(tmp_path, "ice3_intermediate.yaml", lambda d: d["multibody"]["wheelset"].update(mass=-5.0))
    with pytest.raises(InputError) as err:
        load_vehicle(path)
    assert "multibody.wheelset.mass" in str(err.value)


def test_bad_running_gear_kind_lists_the_valid_ones(tmp_path):
    path = _variant(tmp_path, "ice3_intermediate.yaml", lambda d: d["multibody"].update(running_gear="maglev"))
    with pytest.raises(InputError) as err:
        load_vehicle(path)
    assert "multibody.running_gear" in str(err.value) and "irw" in str(err.value)


def test_wheelset_mass_contradicting_the_mechanics_block_names_both_keys(tmp_path):
    path = _variant(tmp_path, "ice3_intermediate.yaml", lambda d: d["multibody"]["wheelset"].update(mass=1700.0))
    with pytest.raises(InputError) as err:
        load_vehicle(path)
    text = str(err.value)
    assert "multibody.wheelset.mass" in text and "multibody.wheelsets_per_bogie" in text
    assert "mechanics.wheelset.mass" in text


def test_nominal_radius_must_be_the_axle_height(tmp_path):
    path = _variant(tmp_path, "ice3_intermediate.yaml",
                    lambda d: d["multibody"]["contact"].update(nominal_radius=0.45))
    with pytest.raises(InputError) as err:
        load_vehicle(path)
    assert "multibody.contact.nominal_radius" in str(err.value)
    assert "mechanics.wheelset.height_cog" in str(err.value)


def test_sample_period_must_be_a_multiple_of_the_time_step(tmp_path):
    path = _variant(tmp_path, "ice3_intermediate.yaml", lambda d: d["multibody"].update(output_sample_period_s=0.015))
    with pytest.raises(InputError) as err:
        load_vehicle(path)
    assert "multibody.output_sample_period_s" in str(err.value) and "multibody.time_step_s" in str(err.value)


def test_vehicle_without_the_block_is_refused_by_the_multibody_model():
    v = load_vehicle(data_file("vehicles", "ice3_intermediate.yaml"))
    bare = dataclasses.replace(v, vehicle=dataclasses.replace(v.vehicle, multibody=None))
    assert registry.missing_blocks("multibody", bare.vehicle) == ["multibody"]
    assert registry.missing_blocks("five_mass", bare.vehicle) == []
    with pytest.raises(ValueError, match="multibody"):
        registry.open_case("multibody", bare, CaseSettings(train_speed_ms=80.0, a_q_ms2=0.0, wind_side="right"))


def test_registry_says_the_multibody_model_has_no_static_path():
    entry = registry.model("multibody")
    assert entry.static_path is False and entry.blocks[0] == "multibody"
    scenario = load_record(Scenario, data_file("scenarios", "default.yaml"))
    with pytest.raises(ValueError, match="no static solution path"):
        dataclasses.replace(scenario, model="multibody")          # default scenario: solver.method static
    transient = dataclasses.replace(scenario.solver, method="transient")
    ok = dataclasses.replace(scenario, model="multibody", solver=transient)
    assert ok.model == "multibody"
