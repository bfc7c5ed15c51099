"""CWC points: aggregation of realisations and the critical running gear."""
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]

TIE = ("from assessment.runs.points import most_frequent_gear; "
       "print(most_frequent_gear(['rear', 'front', 'rear', 'front']))")


def test_a_tie_of_critical_running_gears_does_not_depend_on_the_hash_seed():
    # set iteration order of strings follows PYTHONHASHSEED: a choice made through a set differs between
    # runs; the rule is the most frequent gear, a tie going to the gear first in running-gear order
    procs = [subprocess.Popen([sys.executable, "-c", TIE], cwd=ROOT, env={**os.environ, "PYTHONHASHSEED": str(seed)},
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for seed in range(8)]
    answers = set()
    for proc in procs:   # (the former set-based choice gave "rear" for 5 of these 8 seeds, "front" for 3)
        out, err = proc.communicate(timeout=120)
        assert proc.returncode == 0, err
        answers.add(out.strip())
    assert answers == {"front"}


def test_the_most_frequent_gear_wins():
    from assessment.runs.points import most_frequent_gear
    assert most_frequent_gear(["rear", "front", "rear"]) == "rear"
    assert most_frequent_gear(["front"]) == "front"
