"""The comparison of runs: exactly the differing inputs, one figure of all the curves, the command line."""
import shutil

import pytest

import run_cwc
from assessment.report import input_differences, write_comparison
from assessment.report.compare import ABSENT
from assessment.settings.resources import data_file
from tests.report.page_check import parse
from wind.records import InputError

CHANGES = {"mass: 47800.0": "mass: 52000.0",                       # vehicle.mechanics.car_body.mass
           "torsional_stiffness: 2.0e6": "torsional_stiffness: 2.5e6"}   # ...anti_roll_bar.torsional_stiffness


@pytest.fixture(scope="module")
def variant_runs(tmp_path_factory):
    """The shipped vehicle and a copy that differs in two values, each run at one point."""
    root = tmp_path_factory.mktemp("variants")
    (root / "vehicles").mkdir()
    (root / "aero").mkdir()
    shutil.copy(data_file("aero", "illustrative_coach.yaml"), root / "aero" / "illustrative_coach.yaml")
    text = data_file("vehicles", "ice3_intermediate.yaml").read_text()
    base, variant = root / "vehicles" / "base.yaml", root / "vehicles" / "variant.yaml"
    base.write_text(text)
    for old, new in CHANGES.items():
        assert text.count(old) == 1
        text = text.replace(old, new)
    variant.write_text(text)
    folders = []
    for name, vehicle in (("base", base), ("variant", variant)):
        folder = root / name
        assert run_cwc.main(["--vehicle", str(vehicle), "--speeds-kmh", "240", "--aq", "0", "--quiet",
                             "--out", str(folder)]) == 0
        folders.append(folder)
    return folders


def test_compare_lists_exactly_the_two_differing_vehicle_values(variant_runs, tmp_path):
    out = write_comparison(variant_runs, tmp_path / "cmp.html")
    html = out.read_text()
    page = parse(html)
    differences = html.split('caption>Input values that differ')[1].split("</table>")[0]
    values = parse(differences).diffs
    assert values == ["vehicle.mechanics.car_body.mass", "vehicle.mechanics.anti_roll_bar.torsional_stiffness"]
    files = parse(html.split('caption>Input files that differ by name')[1].split("</table>")[0]).diffs
    assert files == ["vehicle_file"]
    assert "2 input values differ" in page.text
    assert "47800" in differences and "52000" in differences and "2000000" in differences and "2500000" in differences
    assert len(page.images) == 1 and page.sections == ["verdict", "curves", "differences", "provenance"]
    assert "variant − base [m/s]" in page.text


def test_input_differences_walks_nested_values_lists_and_missing_blocks():
    a = {"vehicle": {"mechanics": {"m": 1.0, "i": [1, 2, 3]}, "name": "x"}, "scenario": {"model": "five_mass",
                                                                                        "speeds": [100, 200]}}
    b = {"vehicle": {"mechanics": {"m": 1, "i": [1, 2, 4]}, "name": "x", "multibody": {"k": 1.0, "n": 2}},
         "scenario": {"model": "multibody", "speeds": [100]}}
    found = {d.path: d.values for d in input_differences([a, b])}
    assert found == {"vehicle.mechanics.i[2]": (3, 4), "vehicle.multibody": (ABSENT, {"k": 1.0, "n": 2}),
                     "scenario.model": ("five_mass", "multibody"), "scenario.speeds": ([100, 200], [100])}
    assert input_differences([a, a]) == []


def test_compare_command_line(variant_runs, tmp_path, capsys):
    out = tmp_path / "c.html"
    assert run_cwc.main(["compare", *map(str, variant_runs), "--labels", "shipped,heavier", "--out", str(out)]) == 0
    text = parse(out.read_text()).text
    assert "shipped: u_cr [m/s]" in text and "heavier − shipped [m/s]" in text
    assert run_cwc.main(["compare", str(variant_runs[0])]) == 2
    assert "two or more run folders" in capsys.readouterr().err
    assert run_cwc.main(["compare", *map(str, variant_runs), "--labels", "one", "--out", str(out)]) == 2
    with pytest.raises(InputError, match="not the folder of a run"):
        write_comparison([variant_runs[0], tmp_path], tmp_path / "x.html")
