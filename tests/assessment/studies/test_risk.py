"""Risk of a line under a wind climate (assessment/studies/risk.py, run_cwc.py risk)."""
import json
import math

import numpy as np
import pytest
from scipy import integrate

import run_cwc
from assessment.settings.resources import data_file
from assessment.studies.risk import (CriticalCurve, WindClimate, exceedance_probability, line_risk, load_climate,
                                     read_critical_curve)
from wind.records import InputError, from_mapping

SHIPPED = data_file("climates", "illustrative_climate.yaml")


def climate(**changes):
    data = dict(name="test", source="test", illustrative=True, reference_height_m=10.0, cwc_height_m=4.0,
                roughness_length_m=0.03, line_bearing_deg=30.0,
                sectors=[dict(direction_deg=120.0, probability=1.0, weibull_scale_ms=9.0, weibull_shape=1.8)],
                running_speed_kmh=250.0)
    data.update(changes)
    return from_mapping(WindClimate, data, file="test.yaml")


def curve(beta=90.0):
    return CriticalCurve(np.array([120.0, 200.0, 300.0]), np.array([40.0, 34.0, 30.0]), 0.0, beta, "cwc.csv")


def test_single_sector_constant_speed_equals_the_closed_form():
    """One sector normal to the line (|sin| = 1), one speed: P = exp(-(u_cr / c')^k), c' = c ln(4/z0)/ln(10/z0)."""
    c = climate()
    result = line_risk(curve(), c)
    u_cr = 34.0 + (250 - 200) / 100 * (30.0 - 34.0)            # linear between 200 and 300 km/h
    scale = 9.0 * math.log(4.0 / 0.03) / math.log(10.0 / 0.03)
    expected = math.exp(-(u_cr / scale) ** 1.8)
    assert result.segments[0].critical_wind_speed_ms == pytest.approx(u_cr, rel=1e-12)
    assert result.segments[0].probability == pytest.approx(expected, rel=1e-12)
    assert result.line_correlated == result.line_independent == pytest.approx(expected, rel=1e-12)


def test_oblique_sector_equals_the_quadrature_of_the_weibull_density():
    """The same probability by integrating the Weibull density of U above u_cr / (c'-factor |sin|), at a
    wind 40 degrees off the line and a run at a wind angle of 80 degrees (quadrature tolerance 1e-10)."""
    c = climate(line_bearing_deg=80.0)            # sector at 120: 40 degrees off the line
    beta = 80.0
    u_cr, k = 12.0, 1.8
    scale = 9.0 * c.height_factor
    threshold = u_cr * math.sin(math.radians(beta)) / math.sin(math.radians(40.0))
    density = lambda u: k / scale * (u / scale) ** (k - 1) * math.exp(-(u / scale) ** k)   # noqa: E731
    expected, error = integrate.quad(density, threshold, np.inf, epsabs=0, epsrel=1e-10)
    got, _ = exceedance_probability(c, u_cr * math.sin(math.radians(beta)))
    assert got == pytest.approx(expected, rel=1e-8)
    assert 1e-6 < got < 0.5        # a probability the quadrature resolves


def test_several_sectors_agree_with_a_monte_carlo_sample():
    """Draw (sector, U) from the climate, take the normal component U |sin(theta - line)| at the CWC's
    height, count exceedances: within 4 binomial standard deviations of (R1)."""
    c = load_climate(SHIPPED)
    threshold = 12.0
    p, share = exceedance_probability(c, threshold)
    rng = np.random.default_rng(7)
    n = 400_000
    probs = np.array([s.probability for s in c.sectors])
    sector = rng.choice(len(c.sectors), size=n, p=probs / probs.sum())
    scale = np.array([s.weibull_scale_ms for s in c.sectors])[sector] * c.height_factor
    shape = np.array([s.weibull_shape for s in c.sectors])[sector]
    u = scale * rng.weibull(shape)
    theta = np.radians([s.direction_deg for s in c.sectors])[sector]
    normal = u * np.abs(np.sin(theta - math.radians(c.line_bearing_deg)))
    sampled = float(np.mean(normal > threshold))
    sigma = math.sqrt(p * (1 - p) / n)
    assert 0.005 < p < 0.5
    assert abs(sampled - p) < 4 * sigma
    assert share.sum() == pytest.approx(p, rel=1e-12)


def test_wind_along_the_line_never_exceeds():
    c = climate(line_bearing_deg=120.0)           # the only sector blows along the track (both ways)
    assert exceedance_probability(c, 1.0)[0] == 0.0
    c = climate(line_bearing_deg=300.0)
    assert exceedance_probability(c, 1.0)[0] == pytest.approx(0.0, abs=1e-300)


def test_segments_combine_as_worst_and_as_independent():
    c = climate(running_speed_kmh=None, segments=[dict(length_km=5.0, speed_kmh=150.0, name="a"),
                                                   dict(length_km=5.0, speed_kmh=300.0, name="b")])
    result = line_risk(curve(), c)
    p = [s.probability for s in result.segments]
    assert p[1] > p[0] > 0
    assert result.line_correlated == p[1]
    assert result.line_independent == pytest.approx(1 - (1 - p[0]) * (1 - p[1]), rel=1e-12)


def test_speeds_outside_the_curve_are_refused():
    with pytest.raises(InputError, match="not extrapolated"):
        line_risk(curve(), climate(running_speed_kmh=350.0), "c.yaml")


@pytest.mark.parametrize("change, key", [
    (dict(sectors=[dict(direction_deg=0.0, probability=0.6, weibull_scale_ms=9.0, weibull_shape=2.0)]), "sectors"),
    (dict(segments=[dict(length_km=1.0, speed_kmh=200.0)]), "segments"),
    (dict(running_speed_kmh=None), "segments"),
    (dict(roughness_length_m=5.0), "cwc_height_m"),
    (dict(sectors=[dict(direction_deg=0.0, probability=1.0, weibull_scale_ms=-1.0, weibull_shape=2.0)]),
     "sectors[0].weibull_scale_ms"),
])
def test_bad_climates_name_the_key(change, key):
    with pytest.raises(InputError) as err:
        climate(**change)
    assert err.value.key_path == key
    assert err.value.file == "test.yaml"


def write_run(folder, rows, complete=True):
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "run.json").write_text(json.dumps({"complete": complete}))
    lines = ["train_speed_kmh,a_q_ms2,wind_angle_deg,critical_wind_speed_ms,status,wind_speed_definition"]
    lines += [f"{v},{a},90,{u},{s},steady wind speed" for v, a, u, s in rows]
    (folder / "cwc.csv").write_text("\n".join(lines) + "\n")
    return folder


def test_the_curve_of_a_run_is_read_at_one_a_q(tmp_path):
    run = write_run(tmp_path / "run", [(120, 0, 40.0, "ok"), (200, 0, 34.0, "ok"), (300, 0, "", "failed"),
                                       (120, 1, 30.0, "ok"), (200, 1, 25.0, "ok")])
    c = read_critical_curve(run, 0.0)
    assert list(c.train_speed_kmh) == [120.0, 200.0] and list(c.critical_wind_speed_ms) == [40.0, 34.0]
    assert read_critical_curve(run, 1.0).critical_wind_speed_ms[1] == 25.0
    with pytest.raises(InputError, match="a_q = 0.5"):
        read_critical_curve(run, 0.5)
    with pytest.raises(InputError, match="not complete"):
        read_critical_curve(write_run(tmp_path / "open", [(120, 0, 40.0, "ok")], complete=False), 0.0)


def test_the_command_line_writes_the_risk_files(tmp_path, capsys):
    run = write_run(tmp_path / "run", [(v, 0, 45.0 - 0.05 * (v - 120), "ok") for v in range(120, 401, 20)])
    out = tmp_path / "risk"
    assert run_cwc.main(["risk", str(run), "--climate", str(SHIPPED), "--out", str(out)]) == 0
    assert {p.name for p in out.iterdir()} == {"risk.csv", "risk.json", "risk.png"}
    record = json.loads((out / "risk.json").read_text())
    assert record["climate"]["illustrative"] is True and "ILLUSTRATIVE" in record["note"]
    assert "ILLUSTRATIVE" in capsys.readouterr().err
    rows = (out / "risk.csv").read_text().splitlines()
    assert len(rows) == 1 + 4 + 2 and rows[1].endswith(",true")
    expected = line_risk(read_critical_curve(run, 0.0), load_climate(SHIPPED))
    assert record["line"]["probability_correlated"] == pytest.approx(expected.line_correlated, rel=1e-12)


@pytest.mark.parametrize("text, where", [
    ("schema_version: 1\nname: x\n", "missing key"),
    (SHIPPED.read_text().replace("probability: 0.050", "probability: 0.150", 1), "sectors"),
    (SHIPPED.read_text().replace("line_bearing_deg: 150.0", "line_bearing_deg: 150.0\nline_bearing_deg: 10"),
     "line_bearing_deg"),
    (SHIPPED.read_text().replace("speed_kmh: 300.0", "speed_kmh: 420.0"), "segments[2].speed_kmh"),
    (SHIPPED.read_text().replace("weibull_shape: 1.9}", "weibull_shape: two}", 1), "sectors[0].weibull_shape"),
])
def test_bad_climate_files_exit_2_naming_file_and_key(tmp_path, capsys, text, where):
    run = write_run(tmp_path / "run", [(120, 0, 40.0, "ok"), (400, 0, 26.0, "ok")])
    bad = tmp_path / "bad_climate.yaml"
    bad.write_text(text)
    assert run_cwc.main(["risk", str(run), "--climate", str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "input error" in err and "bad_climate.yaml" in err and where in err
    assert not (tmp_path / "o").exists()


def test_a_folder_without_a_run_exits_2(tmp_path, capsys):
    assert run_cwc.main(["risk", str(tmp_path), "--climate", str(SHIPPED)]) == 2
    assert "run.json" in capsys.readouterr().err


def write_grid(folder, speeds, angles, u_of, max_wind=80.0):
    folder.mkdir(parents=True, exist_ok=True)
    lines = ["train_speed_kmh,a_q_ms2,wind_angle_deg,critical_wind_speed_ms,search_max_wind_speed_ms"]
    lines += [f"{v},0,{b},{u_of(v, b)},{max_wind}" for v in speeds for b in angles]
    (folder / "worst_angle_grid.csv").write_text("\n".join(lines) + "\n")
    return folder


def normal_law(v, b):
    """u_cr(beta) = u_cr(90) / sin(beta): the loads depend on the normal component only."""
    return (45.0 - 0.05 * (v - 120)) / math.sin(math.radians(b))


def test_the_wind_angle_method_equals_the_normal_component_rule_for_the_normal_component_law(tmp_path):
    """With u_cr(beta) sin(beta) constant, (R2) is (R1) for every sector that meets the line at a grid angle
    (sectors every 30 degrees, none along the track; both running directions then alike)."""
    from assessment.studies.risk import read_angle_grid
    folder = write_grid(tmp_path / "g", (120, 260, 400), range(30, 151, 10), normal_law)
    sectors = [dict(direction_deg=d, probability=1 / 8, weibull_scale_ms=9.0 + d / 100, weibull_shape=1.8)
               for d in (30.0, 60.0, 120.0, 150.0, 210.0, 240.0, 300.0, 330.0)]
    c = climate(line_bearing_deg=0.0, sectors=sectors, running_speed_kmh=None,
                segments=[dict(length_km=1.0, speed_kmh=v) for v in (120.0, 260.0, 400.0)])
    by_angle = line_risk(read_angle_grid(folder, 0.0), c)
    curve_ = CriticalCurve(np.array([120.0, 400.0]), np.array([normal_law(120, 90), normal_law(400, 90)]), 0.0, 90.0,
                           "cwc.csv")
    by_normal = line_risk(curve_, c)
    assert by_angle.method == "wind-angle" and by_normal.method == "normal-component"
    for a, b in zip(by_angle.segments, by_normal.segments, strict=True):
        assert a.probability == pytest.approx(b.probability, rel=1e-9)
        assert b.probability > 1e-12


def test_the_wind_angle_method_takes_the_worse_running_direction(tmp_path):
    """One sector 60 degrees off the line: the train meets it at 60 degrees running one way and at 120 the
    other; u_cr(60) < u_cr(120) here, so P = exp(-(u_cr(60)/c')^k). Outside the grid's angles the smallest
    u_cr of the grid counts, and u_cr not reached counts as the search's upper end."""
    from assessment.studies.risk import read_angle_grid
    u = {60: 30.0, 90: 34.0, 120: 40.0}
    folder = write_grid(tmp_path / "g", (100, 300), (60, 90, 120), lambda v, b: u[b])
    grid = read_angle_grid(folder, 0.0)
    c = climate(line_bearing_deg=0.0, sectors=[dict(direction_deg=60.0, probability=1.0, weibull_scale_ms=9.0,
                                                    weibull_shape=1.8)])
    p = line_risk(grid, c).segments[0].probability
    assert p == pytest.approx(math.exp(-(30.0 / (9.0 * c.height_factor)) ** 1.8), rel=1e-12)
    assert grid.at(200.0, 10.0, ("", "")) == 30.0 and grid.at(200.0, 170.0, ("", "")) == 30.0
    folder = write_grid(tmp_path / "n", (100, 300), (60, 90, 120), lambda v, b: "nan" if b == 60 else u[b], 77.0)
    assert read_angle_grid(folder, 0.0).at(100.0, 60.0, ("", "")) == 77.0


def test_the_command_line_wind_angle_method(tmp_path, capsys):
    folder = write_grid(tmp_path / "g", range(120, 401, 20), range(30, 151, 10), normal_law)
    out = tmp_path / "r"
    assert run_cwc.main(["risk", str(folder), "--method", "wind-angle", "--climate", str(SHIPPED), "--out",
                         str(out), "--no-plot"]) == 0
    record = json.loads((out / "risk.json").read_text())
    assert record["method"] == "wind-angle" and "running direction" in record["assumptions"][0]
    capsys.readouterr()
    assert run_cwc.main(["risk", str(tmp_path), "--method", "wind-angle", "--climate", str(SHIPPED)]) == 2
    assert "worst_angle_grid.csv" in capsys.readouterr().err
