"""The documented examples run (so that they cannot rot), and the README names the set-up commands."""
import os
import subprocess
import sys
from pathlib import Path

import run_cwc

ROOT = Path(__file__).resolve().parents[1]
ENV = {**os.environ, "PYTHONPATH": str(ROOT), "EXUDYN_SUPPRESS_UI_WINDOW_OPEN": "1", "MPLBACKEND": "Agg"}


def test_interactive_session_example_runs():
    out = subprocess.run([sys.executable, "docs/examples/interactive_session.py"], cwd=ROOT, env=ENV,
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "'degreeOfFreedom': 17" in out.stdout.replace("np.int64(17)", "17")   # 11 + 6 bogie supports
    assert "dQ/Q0 per running gear" in out.stdout
    assert "lee      contact angle" in out.stdout and "contact figure:" in out.stdout   # the multibody part


def test_the_library_example_computes_what_the_command_line_computes(tmp_path):
    out = subprocess.run([sys.executable, "docs/examples/compute_cwc.py", str(tmp_path / "lib")], cwd=ROOT,
                         env=ENV, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert run_cwc.main(["--speeds-kmh", "160,320", "--aq", "0,1", "--no-plot", "--quiet",
                         "--out", str(tmp_path / "cli")]) == 0
    assert (tmp_path / "lib" / "cwc.csv").read_bytes() == (tmp_path / "cli" / "cwc.csv").read_bytes()
    assert "u_cr =" in out.stdout


def test_readme_names_the_two_setup_commands():
    text = (ROOT / "README.md").read_text()
    assert 'pip install . && .venv/bin/python run_cwc.py' in text or \
        'pip install -e . && .venv/bin/python run_cwc.py' in text
    assert 'pip install -e ".[test]" && .venv/bin/python -m pytest' in text
    ci = (ROOT / ".ci" / "run").read_text()
    assert '-e ".[test]"' in ci and "-m pytest" in ci
