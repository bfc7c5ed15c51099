"""What the tool prints works where it runs: the program name as started, the documentation paths that --help and
error messages print, the shipped inputs by name (``copy-inputs --list``). ``.ci/run`` runs
``tests/installed_checks.py`` on the plain install and on the wheel, from a folder outside the checkout; these tests
check the same on the checkout."""
import subprocess
import sys
from pathlib import Path

import pytest

import run_cwc
from assessment.commands.copy_inputs import SHIPPED_OPTIONS
from assessment.settings.resources import doc, docs_dir, resolve_doc_paths, shipped_inputs
from tests.installed_checks import SUBCOMMANDS, main as installed_checks, paths_in

ROOT = Path(__file__).resolve().parents[1]


def _help(capsys, *argv) -> str:
    assert run_cwc.main([*argv, "--help"]) == 0
    return capsys.readouterr().out


def test_the_check_list_names_every_subcommand():
    assert set(SUBCOMMANDS) == set(run_cwc.SUBCOMMANDS)


def test_every_path_that_help_prints_exists(capsys, monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)            # away from the checkout: relative docs/ paths would not resolve here
    found = []
    for sub in ("", *SUBCOMMANDS):
        text = _help(capsys, *([sub] if sub else []))
        for path in paths_in(text):
            assert Path(path).exists(), f"{sub or 'main'} --help names {path!r}"
            found.append(path)
    assert len(found) >= 10 and all(Path(p).is_absolute() for p in found)
    assert {Path(p).name for p in found} >= {"production-runs.md", "report.md", "studies.md", "vehicles.md"}


def test_a_help_line_never_breaks_a_path(capsys):
    text = _help(capsys)
    assert "docs/production-runs.md" in text and "production-\n" not in text


def test_the_program_name_is_the_one_started(capsys, monkeypatch):
    monkeypatch.setattr(sys, "argv", ["/venv/bin/run-cwc"])
    assert _help(capsys, "report").startswith("usage: run-cwc report")
    assert run_cwc.main(["--version"]) == 0
    assert capsys.readouterr().out.startswith("run-cwc ")
    assert run_cwc.main(["reprot"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("run-cwc: unknown subcommand 'reprot' (did you mean 'report'?)") and "run-cwc --help" in err
    monkeypatch.setattr(sys, "argv", ["run_cwc.py"])
    assert _help(capsys, "risk").startswith("usage: run_cwc.py risk")


def test_error_messages_point_to_documentation_that_exists(monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)
    text = resolve_doc_paths("see docs/production-runs.md, 'Dask', and docs/examples/compute_cwc.py")
    for path in paths_in(text):
        assert Path(path).is_file()
    assert "docs/missing.md of the crosswind-cwc source" in resolve_doc_paths("docs/missing.md")
    assert docs_dir() == ROOT / "docs" and doc("report.md") == str(ROOT / "docs" / "report.md")


def test_shipped_inputs_by_name(tmp_path, capsys):
    out = tmp_path / "o"
    assert run_cwc.main(["--vehicle", "ngt_like_intermediate", "--scenario", "default", "--reference",
                         "illustrative_aq0", "--speeds-kmh", "200", "--aq", "0", "--no-plot", "--quiet",
                         "--out", str(out)]) == 0
    run = (out / "run.json").read_text()
    assert str(shipped_inputs("vehicles")["ngt_like_intermediate"]) in run
    assert run_cwc.main(["--vehicle", "ice4", "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert "no file 'ice4', and no shipped vehicle of that name" in err and "ice3_intermediate" in err
    assert "copy-inputs --list" in err and not (tmp_path / "x").exists()


def test_a_file_of_a_shipped_name_in_the_folder_wins(tmp_path, monkeypatch):
    """An existing file is taken as it is: a shipped name never hides the user's own file."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "default").write_text("not yaml: [")
    assert run_cwc.main(["--scenario", "default", "--out", "o"]) == 2      # the user's file, refused as bad YAML


def test_copy_inputs_lists_what_can_be_named(capsys):
    assert run_cwc.main(["copy-inputs", "--list"]) == 0
    listing = capsys.readouterr().out
    for kind, option in SHIPPED_OPTIONS.items():
        assert f"({option} NAME):" in listing
        for name, path in shipped_inputs(kind).items():
            assert f"  {name:28s} {path}" in listing and path.is_file()
    assert run_cwc.main(["copy-inputs"]) == 2
    assert "--list" in capsys.readouterr().err


@pytest.mark.slow
def test_the_installed_checks_pass_on_the_checkout(tmp_path, monkeypatch):
    """The script .ci/run runs on the plain install, here on ``python run_cwc.py`` (about 30 s)."""
    monkeypatch.chdir(tmp_path)
    program = f"{sys.executable} {ROOT / 'run_cwc.py'}"
    subprocess.run([sys.executable, str(ROOT / "run_cwc.py"), "--quiet", "--out", "results"], check=True)
    assert installed_checks([program, "results"]) == 0
