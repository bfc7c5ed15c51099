"""Small real runs for the report tests, made once per test session through the command line.

* ``steady_run``: 160 and 320 km/h, a_q 0 and 1, the shipped (illustrative) reference curve, ``--report``;
* ``gust_run``: one Chinese-hat point at 300 km/h with time histories (a 20 s gust run), against a copy of the
  illustrative curve declared for gust peak wind speeds;
* ``stochastic_run``: one point at 300 km/h, 2 realisations on a coarse turbulence grid, time histories, against
  a copy declared for the stochastic mean wind speed;
* ``unlike_run``: the stochastic point against the shipped curve, which holds steady wind speeds (not comparable);
* ``failed_run``: a search range too small for 200 km/h (that point fails, exit 3) against a reference
  curve that is not marked illustrative, with the standard edition and the curve's source declared.
"""
from pathlib import Path

import pytest

import run_cwc
from assessment.settings.resources import data_file

DATA = Path(__file__).parent / "data"
ILLUSTRATIVE = data_file("reference_curves", "illustrative_aq0.yaml")


def _run(folder: Path, *options: str, expect: int = 0) -> Path:
    code = run_cwc.main([*options, "--quiet", "--out", str(folder)])
    assert code == expect, f"run {options} ended with exit code {code}"
    return folder


@pytest.fixture(scope="session")
def runs_root(tmp_path_factory):
    return tmp_path_factory.mktemp("report-runs")


@pytest.fixture(scope="session")
def steady_run(runs_root):
    return _run(runs_root / "steady", "--speeds-kmh", "160,320", "--aq", "0,1", "--report")


@pytest.fixture(scope="session")
def gust_run(runs_root):
    return _run(runs_root / "gust", "--scenario", str(DATA / "short_gust.yaml"), "--reference",
                str(DATA / "gust_peak_reference.yaml"), "--time-histories", "--jobs", "1")


@pytest.fixture(scope="session")
def stochastic_run(runs_root):
    return _run(runs_root / "stochastic", "--scenario", str(DATA / "short_stochastic.yaml"), "--reference",
                str(DATA / "stochastic_mean_reference.yaml"), "--time-histories", "--jobs", "1")


@pytest.fixture(scope="session")
def unlike_run(runs_root):
    return _run(runs_root / "unlike", "--scenario", str(DATA / "short_stochastic.yaml"), "--reference",
                str(ILLUSTRATIVE), "--jobs", "1")


@pytest.fixture(scope="session")
def failed_run(runs_root):
    return _run(runs_root / "failed", "--scenario", str(DATA / "weak.yaml"), "--reference",
                str(DATA / "declared_reference.yaml"), "--report", expect=3)


@pytest.fixture(scope="session")
def run_folders(steady_run, gust_run, stochastic_run):
    return {"steady": steady_run, "gust": gust_run, "stochastic": stochastic_run}


@pytest.fixture(scope="session")
def report_of():
    """The report page of a run folder, built once per folder (for tests that only read it)."""
    from assessment.report import build_report
    from assessment.report.run_folder import read_run
    cache = {}

    def make(folder):
        if folder not in cache:
            cache[folder] = build_report(read_run(folder))
        return cache[folder]
    return make
