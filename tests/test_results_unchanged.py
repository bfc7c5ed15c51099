"""Results do not move when the code is reorganised: three runs compared, to the byte, with the files they wrote
before (``tests/data/golden/``, written by ``python -m tests.test_results_unchanged --write`` from the checkout
at the commit named in ``tests/data/golden/README.md``).

* the README's main job on the shipped default vehicle and scenario (five-mass, static, steady: 15 speeds);
* a short stochastic run (two realisations on a coarse turbulence grid, the report tests' scenario);
* a multibody point under steady wind (transient path, the wheel-rail contact).

A change that is meant to move results rewrites the files with ``--write`` in the same commit and says why.
"""
import sys
from pathlib import Path

import pytest

import run_cwc

HERE = Path(__file__).resolve().parent
GOLDEN = HERE / "data" / "golden"
STOCHASTIC = HERE / "report" / "data" / "short_stochastic.yaml"
RUNS = {
    "default": ([], ("cwc.csv",)),
    "stochastic": (["--scenario", str(STOCHASTIC), "--jobs", "1"], ("cwc.csv", "realisations.csv")),
    "multibody": (["--model", "multibody", "--wind", "steady", "--speeds-kmh", "200", "--aq", "0", "--jobs", "1"],
                  ("cwc.csv",)),
}


def _run(name: str, out: Path) -> None:
    options, _ = RUNS[name]
    assert run_cwc.main([*options, "--no-plot", "--quiet", "--out", str(out)]) == 0


@pytest.mark.parametrize("name", sorted(RUNS))
def test_results_are_the_files_written_before(name, tmp_path):
    _run(name, tmp_path / name)
    for file in RUNS[name][1]:
        expected = (GOLDEN / f"{name}_{file}").read_text()
        assert (tmp_path / name / file).read_text() == expected, f"{name}: {file} differs from {GOLDEN}"


if __name__ == "__main__" and sys.argv[1:] == ["--write"]:
    import tempfile
    with tempfile.TemporaryDirectory() as folder:
        for name, (_, files) in RUNS.items():
            _run(name, Path(folder) / name)
            for file in files:
                (GOLDEN / f"{name}_{file}").write_text((Path(folder) / name / file).read_text())
                print(GOLDEN / f"{name}_{file}")
