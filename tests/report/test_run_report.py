"""The report of a run: every section, every value of inputs.yaml and run.json, the warnings, the labels
read from the vehicle file, the refusal of an unfinished run, the command line."""
import json
import shutil
from html import unescape

import pytest
import yaml

import run_cwc
from assessment.io.outputs import begin_outputs
from assessment.report import build_report, write_report
from assessment.report.run_folder import read_run
from assessment.settings.resources import data_file
from tests.report.page_check import parse, value_problems
from wind.records import InputError

COMMON = ["verdict", "results", "time-histories", "vehicle", "aerodynamics", "scenario", "reference-curves",
          "constants", "assumptions", "provenance", "other-values"]
SECTIONS = {"steady": COMMON, "gust": COMMON,
            "stochastic": COMMON[:3] + ["stochastic-wind"] + COMMON[3:]}


def _folder(request, kind):
    return request.getfixturevalue(f"{kind}_run")


def _files(folder):
    return (yaml.safe_load((folder / "inputs.yaml").read_text()), json.loads((folder / "run.json").read_text()))


@pytest.mark.parametrize("kind", ["steady", "gust", "stochastic"])
def test_the_report_has_every_section_in_order(request, report_of, kind):
    page = parse(report_of(_folder(request, kind)))
    assert page.sections == SECTIONS[kind]


@pytest.mark.parametrize("kind", ["steady", "gust", "stochastic"])
def test_every_value_of_inputs_yaml_and_run_json_is_shown_as_the_rule_says(request, report_of, kind):
    folder = _folder(request, kind)
    page = parse(report_of(folder))
    inputs, run = _files(folder)
    assert value_problems(page, inputs, run) == []
    assert "None: every value of inputs.yaml and run.json is shown" in page.text  # no leftovers appendix needed


def test_the_value_check_sees_a_value_missing_or_shown_wrongly(steady_run, report_of):
    html = report_of(steady_run)
    inputs, run = _files(steady_run)
    mass = 'data-path="vehicle.mechanics.car_body.mass">47800<'
    assert mass in html
    wrong = parse(html.replace(mass, 'data-path="vehicle.mechanics.car_body.mass">47801<'))
    assert value_problems(wrong, inputs, run) == [
        "vehicle.mechanics.car_body.mass: shown as ['47801'], expected '47800'"]
    gone = parse(html.replace('data-path="run.exudyn_version"', 'data-path="run.something_else"'))
    assert value_problems(gone, inputs, run) == [f"run.exudyn_version: not in the page (expected "
                                                 f"{run['exudyn_version']!r})"]


def test_the_main_command_writes_the_report_with_report(steady_run):
    assert (steady_run / "report.html").stat().st_size > 50_000
    assert parse((steady_run / "report.html").read_text()).sections == SECTIONS["steady"]


@pytest.mark.parametrize("kind", ["steady", "gust", "stochastic"])
def test_the_verdict_names_the_margin_and_where(request, report_of, kind):
    folder = _folder(request, kind)
    page = parse(report_of(folder))
    rows = [r for r in _csv(folder) if r["margin_ms"]]
    worst = min(rows, key=lambda r: float(r["margin_ms"]))
    summary = page.texts["verdict-summary"]
    state = "FAIL" if float(worst["margin_ms"]) < 0 else "PASS"
    assert summary.startswith(state)
    assert f"minimum margin {float(worst['margin_ms']):.2f}".replace("-", "−") in summary
    assert f"at {worst['train_speed_kmh']} km/h" in summary
    assert "Against an illustrative curve: no normative meaning." in summary


def _csv(folder):
    import csv
    return list(csv.DictReader((folder / "cwc.csv").open()))


def test_stochastic_report_has_ci_realisations_spectra_and_admittance(stochastic_run, report_of):
    html = report_of(stochastic_run)
    page = parse(html)
    row = _csv(stochastic_run)[0]
    for column in ("ci_low_ms", "ci_high_ms", "critical_wind_speed_ms"):
        assert f"<td>{row[column]}</td>" in html
    assert "Critical mean wind speed of each realisation (realisations.csv)" in page.text
    assert "wind_spectra.png" in page.text and "admittance.png" in page.text
    # cwc, two time histories, spectra, the run's admittance figure and the report's own one
    assert len(page.images) == 6 and all(src.startswith("data:image/png;base64,") for src in page.images)


def test_gust_report_shows_its_time_history_and_which_constants_it_uses(gust_run, report_of):
    html = report_of(gust_run)
    page = parse(html)
    assert len(page.images) == 2      # the CWC and the one time history
    assert "Chinese-hat gust (EN 14067-6 Annex I structure) used by this run" in page.text
    assert "Turbulence: Cooper spectrum and synthesis grid (Annex J) not used by this run" in page.text
    assert "origin" in page.text and "command line" not in _row_text(page, "scenario.gust.peak_factor")


def _row_text(page, path):
    return " ".join(page.values.get(path, []))


def test_warnings_of_the_illustrative_curve_and_the_undeclared_edition(steady_run, report_of):
    page = parse(report_of(steady_run))
    text = " ".join(page.warnings)
    assert "Illustrative reference curve: “illustrative reference curve” is marked illustrative: true: it is the " \
           "demonstration curve shipped with the tool, NOT the TSI values" in text
    assert "Illustrative aerodynamic coefficients" in text
    assert "Standard edition not declared" in text and "Reference-curve source not declared" in text
    assert "without a valid critical wind speed" not in text


def test_failed_points_are_named_with_their_reason_and_a_declared_curve_gets_no_illustrative_warning(failed_run):
    page = parse((failed_run / "report.html").read_text())     # written by --report although the run exits 3
    text = " ".join(page.warnings)
    assert "1 of 2 points without a valid critical wind speed" in text
    assert "Illustrative reference curve" not in text
    assert "Standard edition not declared" not in text and "Reference-curve source not declared" not in text
    assert page.texts["verdict-summary"].startswith("NOT ESTABLISHED: 1 point without a result")
    assert "not_reached unloading only 0.730 at the upper end of the physical range 25.0 m/s" in page.text
    assert "EN 14067-6 (edition declared by the test)" in page.text


def test_vehicle_values_carry_the_labels_and_comments_of_the_vehicle_file(steady_run, report_of):
    html = report_of(steady_run)
    row = _table_row(html, "mechanics.car_body.mass")
    assert "[G] source" in row and "[A]" not in row
    assert "[A] assumption" in _table_row(html, "mechanics.car_body.height_cog")
    inertia = _table_row(html, "mechanics.car_body.inertia")       # Ixx [A], Iyy [G], Izz [A]
    assert inertia.index("[0]") < inertia.index("[A] assumption") < inertia.index("[1]") \
        < inertia.index("[G] source") < inertia.index("[2]")
    assert "not labelled" in _table_row(html, "mechanics.contact_distance")
    stop = _table_row(html, "mechanics.secondary.vertical_bump_stop.deflection")
    assert "[A] assumption" in stop and "label of mechanics.secondary.vertical_bump_stop" in stop
    assert "J. Goicolea (2014)" in parse(html).text       # the legend of [G], from the file's source text


def _table_row(html, path):
    start = html.index(f'<code class="path">{path}</code>')
    return parse(html[start:html.index("</tr>", start)]).text


MARKUP = "<script>alert('x')</script> & <b>"


@pytest.fixture(scope="module")
def own_vehicle_run(tmp_path_factory):
    """A run with a copy of the shipped vehicle (and its coefficients), whose file the tests then change."""
    root = tmp_path_factory.mktemp("own-vehicle")
    (root / "vehicles").mkdir()
    (root / "aero").mkdir()
    vehicle = root / "vehicles" / "coach.yaml"
    text = data_file("vehicles", "ice3_intermediate.yaml").read_text()
    name = "ICE3-like high-speed intermediate coach"
    vehicle.write_text(text.replace(f"name: {name}", f"name: {json.dumps(MARKUP + ' ' + name)}", 1))
    shutil.copy(data_file("aero", "illustrative_coach.yaml"), root / "aero" / "illustrative_coach.yaml")
    assert run_cwc.main(["--vehicle", str(vehicle), "--speeds-kmh", "200", "--aq", "0", "--quiet", "--no-plot",
                         "--out", str(root / "run")]) == 0
    return root / "run", vehicle


def test_text_from_the_inputs_is_escaped(own_vehicle_run):
    run, _ = own_vehicle_run
    html = build_report(read_run(run))
    assert "<script" not in html and "<b>" not in html
    assert "&lt;script&gt;alert(&#x27;x&#x27;)&lt;/script&gt; &amp; &lt;b&gt;" in html
    assert parse(html).values["vehicle.name"] == [f"{MARKUP} ICE3-like high-speed intermediate coach"]


def test_a_changed_vehicle_file_is_flagged_and_its_new_value_shown(own_vehicle_run):
    run, vehicle = own_vehicle_run
    original = vehicle.read_text()
    try:
        vehicle.write_text(original.replace("mass: 47800.0", "mass: 49000.0"))
        html = build_report(read_run(run))
        assert "changed since the run (sha256 differs)" in " ".join(parse(html).warnings)
        assert "file now: 49000" in _table_row(html, "mechanics.car_body.mass")
        assert "file now" not in _table_row(html, "mechanics.bogie.mass")
        assert len(parse(html).images) == 1      # no cwc.png (--no-plot): the report drew the CWC itself
        assert "drawn by the report from cwc.csv" in parse(html).text
    finally:
        vehicle.write_text(original)


def test_a_vehicle_file_that_is_gone_is_said_to_be_gone(own_vehicle_run):
    run, vehicle = own_vehicle_run
    original = vehicle.read_text()
    vehicle.unlink()
    try:
        html = build_report(read_run(run))
        page = parse(html)
        assert "The vehicle file named in inputs.yaml is gone" in page.text
        assert "unknown: file gone" in _table_row(html, "mechanics.car_body.mass")
        inputs, run_json = _files(run)
        assert value_problems(page, inputs, run_json) == []     # the values are the run's, all still shown
    finally:
        vehicle.write_text(original)


def test_scenario_values_say_where_they_came_from(steady_run, report_of):
    html = report_of(steady_run)
    assert "command line (file: [120, 140," in _table_row(html, "train_speeds_kmh")    # --speeds-kmh 160,320
    assert "scenario file" in _table_row(html, "wind_angle_deg")
    assert "tool default" in _table_row(html, "search.bracket_from_static_estimate")   # not in default.yaml


def test_an_unfinished_run_is_refused_or_marked_incomplete(tmp_path, capsys):
    folder = tmp_path / "unfinished"
    folder.mkdir()
    begin_outputs(folder)     # what a run leaves before its first point
    with pytest.raises(InputError, match="not complete"):
        write_report(folder)
    assert run_cwc.main(["report", str(folder)]) == 2
    assert "finish it with --resume" in capsys.readouterr().err
    assert not (folder / "report.html").exists()
    assert run_cwc.main(["report", str(folder), "--incomplete"]) == 0
    page = parse((folder / "report.html").read_text())
    assert page.texts["verdict-summary"] == "NO VERDICT: the run is incomplete."
    assert page.warnings[0].startswith("Incomplete run")
    assert "(INCOMPLETE RUN)" in (folder / "report.html").read_text().split("</title>")[0]


def test_report_subcommand_options(steady_run, tmp_path, capsys):
    out = tmp_path / "elsewhere" / "r.html"
    assert run_cwc.main(["report", str(steady_run), "--out", str(out)]) == 0
    assert out.read_text().startswith("<!DOCTYPE html>") and str(out) in capsys.readouterr().out
    assert run_cwc.main(["report", str(tmp_path)]) == 2           # no run.json
    assert "not the folder of a run" in capsys.readouterr().err


def test_the_page_loads_nothing_from_elsewhere(stochastic_run, report_of):
    html = report_of(stochastic_run)
    head = unescape(html.split("</head>")[0])
    assert '<meta http-equiv="Content-Security-Policy" content="default-src \'none\'; img-src data:; ' \
           'style-src \'unsafe-inline\'">' in head
    body = html.split("<body>")[1]
    for needle in ("http://", "https://", "<script", "<link", "@import", "url("):
        hits = [i for i in range(len(body)) if body.startswith(needle, i)]
        # the only web addresses are texts of the inputs (e.g. the vehicle's source), never attributes
        for i in hits:
            assert needle.startswith("http") and body.rfind(">", 0, i) > body.rfind("<", 0, i), body[i - 80:i + 40]
