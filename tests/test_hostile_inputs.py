"""Hostile inputs through the command line: every one ends in exit 2 with a message naming the file, the key
path or the option and what was expected, without a traceback and without a result-like output folder.

Classes (numbered as in docs/production-runs.md, "Input checking"): 1 parser and number limits, 2 alias
bombs, 3 strict YAML (duplicate keys, YAML 1.1 numbers and booleans), 4 the output folder, 10 smaller
ones (repeated points, empty names, two reference curves for one case, impossible inertias, --quiet,
--time-histories on the static path, record permissions). The generated cases are split: a share runs
in the default suite, the rest under ``-m slow``.
"""
import os
import re
import resource
import subprocess
import sys
from pathlib import Path

import pytest

from tests.hostile_cases import (AERO, FAST, REFERENCE, ROOT_ENV, refused, sample, scenario_text, skip_before,
                                 vehicle_text)

ROOT = Path(__file__).resolve().parents[1]


# --------------------------------------------------------------------------------------------------
# helpers: a line-based view of the YAML files (key path of every "key: value" line)

def keyed_lines(text):
    """[(line index, key path, key, value text)] of the block-style 'key: value' lines of a YAML text."""
    stack, found = [], []
    for i, line in enumerate(text.splitlines()):
        m = re.match(r"^(\s*)([A-Za-z_][\w]*):(.*)$", line)
        if not m:
            continue
        indent, key, rest = len(m.group(1)), m.group(2), m.group(3)
        while stack and stack[-1][0] >= indent:
            stack.pop()
        path = ".".join([k for _, k in stack] + [key])
        found.append((i, path, key, rest.split("#", 1)[0].strip()))
        stack.append((indent, key))
    return found


def replace_value(text, index, raw):
    lines = text.splitlines()
    key, _, _ = lines[index].partition(":")
    lines[index] = f"{key}: {raw}"
    return "\n".join(lines) + "\n"


NUMBER = re.compile(r"^[-+]?[0-9.]+(e[-+]?[0-9]+)?$", re.I)
VEHICLE_NUMBERS = [(i, path) for i, path, _, v in keyed_lines(vehicle_text()) if NUMBER.match(v)
                   and path != "schema_version"]
SCENARIO_NUMBERS = [(i, path) for i, path, _, v in keyed_lines(scenario_text()) if NUMBER.match(v)
                    and path != "schema_version"]


def _files(tmp_path, vehicle=None, scenario=None):
    v, s = tmp_path / "vehicle.yaml", tmp_path / "scenario.yaml"
    v.write_text(vehicle if vehicle is not None else vehicle_text(), encoding="utf-8")
    s.write_text(scenario if scenario is not None else scenario_text(), encoding="utf-8")
    return ["--vehicle", v, "--scenario", s]


# --------------------------------------------------------------------------------------------------
# class 1: parser and number limits

OPTION_CASES = [
    (["--speeds-kmh", "120:inf:20"], "--speeds-kmh", "finite"),
    (["--speeds-kmh", "0:600:1e-9"], "--speeds-kmh", "at most 10000"),
    (["--speeds-kmh", "0:1e308:1e-308"], "--speeds-kmh", "at most 10000"),
    (["--speeds-kmh=-inf:0:1"], "--speeds-kmh", "finite"),
    (["--speeds-kmh", "nan"], "--speeds-kmh", "finite"),
    (["--speeds-kmh", "1e999"], "--speeds-kmh", "finite"),
    (["--speeds-kmh", "400:120:20"], "--speeds-kmh", "stop >= start"),
    (["--speeds-kmh", "120:400:0"], "--speeds-kmh", "positive step"),
    (["--speeds-kmh", "120:400:-20"], "--speeds-kmh", "positive step"),
    (["--speeds-kmh", "120:400"], "--speeds-kmh", "start:stop:step"),
    (["--speeds-kmh", ",,,"], "--speeds-kmh", "finite numbers"),
    (["--speeds-kmh", ",".join(["300"] * 10001)], "--speeds-kmh", "at most 10000"),
    (["--speeds-kmh", "0:600:0.01"], "--speeds-kmh", "at most 10000"),
    (["--speeds-kmh", "700"], "--speeds-kmh", "<= 600"),
    (["--speeds-kmh=-5"], "--speeds-kmh", ">= 0"),
    (["--speeds-kmh", "300,200"], "--speeds-kmh", "increasing"),
    (["--aq", "0:1:1e-300"], "--aq", "at most 10000"),
    (["--aq", "nan"], "--aq", "finite"),
    (["--aq", "5"], "--aq", "<= 3.0"),
    (["--aq", "1.5"], "--aq", "outside the standard's range"),
    (["--seed", "9" * 400], "--seed", "beyond the range"),
    (["--seed", "9" * 20], "--seed", "<= 9223372036854775807"),
    (["--seed", "9" * 5000], "--seed", "expected an integer"),
    (["--seed=-1"], "--seed", ">= 0"),
    (["--seed", "1e3"], "--seed", "expected an integer"),
    (["--realisations", "9" * 400], "--realisations", "expected an integer >= 1"),
    (["--realisations", "0"], "--realisations", "expected an integer >= 1"),
    (["--wind", "stochastic", "--realisations", "10000", "--speeds-kmh", "300,400"], "--speeds-kmh",
     "at most 10000 points"),
    (["--jobs", "9" * 400], "--jobs", "from 1 to 1024"),
    (["--jobs", "100000"], "--jobs", "from 1 to 1024"),
    (["--jobs", "0"], "--jobs", "from 1 to 1024"),
    (["--point-timeout", "1e999"], "--point-timeout", "seconds > 0"),
    (["--wind-angle-deg", "nan"], "--wind-angle-deg", "finite"),
    (["--wind-angle-deg", "1e999"], "--wind-angle-deg", "finite"),
    (["--wind-angle-deg", "181"], "--wind-angle-deg", "<= 180"),
    (["--wind-angle-deg", "9" * 400], "--wind-angle-deg", "finite"),
    (["--model", "nine_mass"], "--model", "invalid choice"),
]


@pytest.mark.parametrize("index", range(len(OPTION_CASES)))
def test_option_limits(tmp_path, index):
    options, option, expect = OPTION_CASES[index]
    out = tmp_path / "o"
    text = " ".join(options)
    name = f"option {text[:40]}" + (f"... ({len(text)} characters)" if len(text) > 40 else "")
    if "10000" in options:
        skip_before("1 parser and number limits", name, "would start a 20000-point run")
    refused("1 parser and number limits", name, FAST + options + ["--out", out], out, [option], [expect])


def _nesting_cases():
    cases = []
    for depth in (51, 60, 100, 1000, 5000):
        cases.append((f"flow list {depth}", "description: " + "[" * depth + "]" * depth))
        cases.append((f"flow map {depth}", "description: " + "{a: " * depth + "1" + "}" * depth))
    block = "".join("  " * k + "a:\n" for k in range(60)) + "  " * 60 + "b: 1\n"
    cases.append(("block map 60", "description:\n" + "".join("  " + line + "\n" for line in block.splitlines())))
    return cases


NESTING = _nesting_cases()


@pytest.mark.parametrize("index", range(len(NESTING)))
def test_deep_nesting_is_refused(tmp_path, index):
    name, line = NESTING[index]
    scenario = "schema_version: 1\nname: x\nsource: y\n" + line + "\n"
    out = tmp_path / "o"
    refused("1 parser and number limits", f"nesting {name}", FAST + _files(tmp_path, scenario=scenario) +
            ["--out", out], out, ["scenario.yaml"], ["nested deeper than 50 levels"])


BIG_NUMBERS = [("9" * 400, "beyond the range"), ("-" + "9" * 400, "beyond the range"),
               ("9" * 5000, "expected"), ("1e400", "finite"), ("-1e400", "finite")]
BIG_CASES = [(which, i, path, raw, expect) for which, lines in (("vehicle", VEHICLE_NUMBERS),
                                                                 ("scenario", SCENARIO_NUMBERS))
             for i, path in lines for raw, expect in BIG_NUMBERS]
BIG_FAST, BIG_SLOW = sample(BIG_CASES, 12)


def _big_number(tmp_path, case):
    which, index, path, raw, expect = case
    vehicle, scenario = vehicle_text(), scenario_text()
    if which == "vehicle":
        vehicle = replace_value(vehicle, index, raw)
    else:
        scenario = replace_value(scenario, index, raw)
    out = tmp_path / "o"
    refused("1 parser and number limits", f"{which} {path} = {raw[:8]}... ({len(raw)} characters)",
            FAST + _files(tmp_path, vehicle, scenario) + ["--out", out], out, [f"{which}.yaml", path], [expect])


@pytest.mark.parametrize("case", BIG_FAST, ids=lambda c: f"{c[0]}-{c[2]}-{c[3][:6]}")
def test_numbers_beyond_the_float_range(tmp_path, case):
    _big_number(tmp_path, case)


@pytest.mark.slow
@pytest.mark.parametrize("case", BIG_SLOW, ids=lambda c: f"{c[0]}-{c[2]}-{c[3][:6]}")
def test_numbers_beyond_the_float_range_all(tmp_path, case):
    _big_number(tmp_path, case)


LIST_CASES = [
    ("train_speeds_kmh", "[" + ", ".join(str(0.05 * k) for k in range(10001)) + "]", "at most 10000 entries"),
    ("a_q_ms2", "[" + ", ".join(str(round(-1 + 0.0001 * k, 4)) for k in range(10001)) + "]",
     "at most 10000 entries"),
    ("train_speeds_kmh", "[" + ", ".join(str(100 + k) for k in range(201)) + "]", "at most 10000 points"),
]


@pytest.mark.parametrize("index", [pytest.param(0, marks=pytest.mark.slow), pytest.param(1, marks=pytest.mark.slow),
                                   2])
def test_scenario_lists_and_point_count_are_bounded(tmp_path, index):
    key, value, expect = LIST_CASES[index]
    skip_before("1 parser and number limits", f"scenario list {key} {expect}", "would start a run of over 10000 points")
    text = scenario_text()
    text = re.sub(rf"^{key}:.*$", f"{key}: {value}", text, flags=re.M)
    if expect.endswith("points"):
        text = re.sub(r"^a_q_ms2:.*$", "a_q_ms2: [" + ", ".join(f"{k / 50 - 1:.2f}" for k in range(51)) + "]",
                      text, flags=re.M)
    out = tmp_path / "o"
    refused("1 parser and number limits", f"scenario list {key} {expect}",
            ["--no-plot", "--quiet"] + _files(tmp_path, scenario=text) + ["--out", out], out,
            ["scenario.yaml", key], [expect])


# --------------------------------------------------------------------------------------------------
# class 2: alias bombs (a subprocess: its peak memory is measured on its own)

def alias_bomb(levels, fan_out, leaf='"lol"'):
    """A flow list of ``levels`` anchors, each a list of ``fan_out`` aliases of the one before: it expands to
    fan_out ** levels values, and its text is a few hundred bytes."""
    parts = [f"&l0 [{', '.join([leaf] * fan_out)}]"]
    parts += [f"&l{k} [{', '.join([f'*l{k - 1}'] * fan_out)}]" for k in range(1, levels)]
    return "[" + ", ".join(parts) + "]"


BOMBS = [(9, 9, "description"), (9, 9, "name"), (5, 30, "description"), (30, 3, "source"),
         (9, 9, "train_speeds_kmh"), (12, 5, "reference_curves"), (9, 9, "search")]
BOMB_SCRIPT = """
import contextlib, io, json, os, resource, sys, time
import run_cwc
cases = json.loads(sys.argv[1])
# imports (a refusal after the default vehicle is read), so that the times below are those of the refusals
run_cwc.main(["--scenario", os.path.join(sys.argv[2], "none.yaml"), "--out", os.path.join(sys.argv[2], "w")])
print(json.dumps({"baseline_kb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss}), flush=True)
for i, (argv, text) in enumerate(cases):
    path = os.path.join(sys.argv[2], f"bomb{i}.yaml")
    open(path, "w").write(text)
    err = io.StringIO()
    t0 = time.perf_counter()
    with contextlib.redirect_stderr(err):
        code = run_cwc.main(["--scenario", path] + argv + ["--out", os.path.join(sys.argv[2], f"o{i}")])
    print(json.dumps([code, time.perf_counter() - t0, err.getvalue()]), flush=True)
"""


def _bomb_text(levels, fan_out, key):
    bomb = alias_bomb(levels, fan_out, "120.0" if key == "train_speeds_kmh" else '"lol"')
    head = {"name": "x", "source": "y"}
    head.pop(key, None)
    return "schema_version: 1\n" + "".join(f"{k}: {v}\n" for k, v in head.items()) + f"{key}: {bomb}\n"


def test_alias_bombs_fail_fast_in_little_memory(tmp_path):
    import json

    from tests.hostile_cases import judge, record
    cases = [(["--no-plot", "--quiet"], _bomb_text(*b)) for b in BOMBS]
    assert all(len(text) < 2000 for _, text in cases)   # each a small file

    def limits():   # a regression must not take the machine down: 2 GiB, 2 CPU minutes
        resource.setrlimit(resource.RLIMIT_AS, (2 << 30, 2 << 30))
        resource.setrlimit(resource.RLIMIT_CPU, (120, 120))

    with open(tmp_path / "stdout", "w") as fo, open(tmp_path / "stderr", "w") as fe:
        proc = subprocess.Popen([sys.executable, "-c", BOMB_SCRIPT, json.dumps(cases), str(tmp_path)], cwd=ROOT,
                                env={**os.environ, **ROOT_ENV}, stdout=fo, stderr=fe, preexec_fn=limits)
        _, status, usage = os.wait4(proc.pid, 0)     # the rusage of this child alone
        proc.returncode = os.waitstatus_to_exitcode(status)
    stderr = (tmp_path / "stderr").read_text()
    peak_mb = usage.ru_maxrss / 1024
    lines = (tmp_path / "stdout").read_text().splitlines()
    report = [json.loads(line) for line in lines if line.startswith("[")]
    baseline_mb = next((json.loads(line)["baseline_kb"] / 1024 for line in lines if line.startswith("{")), 0.0)
    for k, (levels, fan_out, key) in enumerate(BOMBS):
        case = f"{levels} levels of {fan_out} aliases in {key}"
        if k < len(report):
            code, seconds, err = report[k]
            outcome = judge(code, err, None, [f"bomb{k}.yaml"], ["aliases are expanded"])
            if outcome == "refused" and seconds > 1.0:
                outcome = f"refused, but after {seconds:.1f} s"
            record("2 alias bomb", case, outcome, f"{err[-200:]} ({seconds:.1f} s)")
        else:
            record("2 alias bomb", case, f"killed by the test's limits (2 GiB, 120 CPU s; process exit "
                   f"{proc.returncode}, peak {peak_mb:.0f} MB)", stderr[-300:])
    assert len(report) == len(BOMBS), stderr[-2000:]
    assert [c for c, _, _ in report] == [2] * len(BOMBS), report
    assert all("aliases are expanded" in e and "Traceback" not in e for _, _, e in report), report
    assert max(s for _, s, _ in report) < 1.0, report
    # the refusals add nothing measurable to the process's own footprint (imports, default vehicle); one
    # expanded bomb is 9**9 values, gigabytes
    assert peak_mb - baseline_mb < 50, f"peak memory {peak_mb:.0f} MB, {baseline_mb:.0f} MB after the imports"
    assert max(len(e) for _, _, e in report) < 500    # bounded error texts
    assert not any(tmp_path.glob("o*"))


CHAIN = "\n".join(f"  - &a{i} [{'*a%d' % (i - 1) if i else 0}]" for i in range(80))


@pytest.mark.parametrize("name, body, expect", [
    ("an alias inside its own value", "description: &d [*d]", "contains it"),
    ("a chain of 80 aliases, 3 levels deep as written", f"anchors:\n{CHAIN}\ndescription: *a79",
     "nested deeper than 50")])
def test_self_referring_alias_and_expanded_depth(tmp_path, name, body, expect):
    out = tmp_path / "o"
    scenario = "schema_version: 1\nname: x\nsource: y\n" + body + "\n"
    refused("2 alias bomb", name, FAST + _files(tmp_path, scenario=scenario) + ["--out", out], out,
            ["scenario.yaml"], [expect])


# --------------------------------------------------------------------------------------------------
# class 3: strict YAML

def _duplicates(which):
    text = vehicle_text() if which == "vehicle" else scenario_text()
    return [(which, i, path, key) for i, path, key, _ in keyed_lines(text) if path != "schema_version"]


DUPLICATES = _duplicates("vehicle") + _duplicates("scenario")
DUP_FAST, DUP_SLOW = sample(DUPLICATES, 6)


def _duplicate(tmp_path, case):
    which, index, path, key = case
    text = vehicle_text() if which == "vehicle" else scenario_text()
    lines = text.splitlines()
    lines.insert(index + 1, lines[index])
    text = "\n".join(lines) + "\n"
    vehicle, scenario = (text, None) if which == "vehicle" else (None, text)
    out = tmp_path / "o"
    refused("3 strict YAML", f"duplicate {which} {path}", FAST + _files(tmp_path, vehicle, scenario) + ["--out", out],
            out, [f"{which}.yaml", f"duplicate key '{key}'", f"line {index + 1}", f"line {index + 2}"], [])


@pytest.mark.parametrize("case", DUP_FAST, ids=lambda c: f"{c[0]}-{c[2]}")
def test_duplicate_keys_are_refused_with_both_lines(tmp_path, case):
    _duplicate(tmp_path, case)


@pytest.mark.slow
@pytest.mark.parametrize("case", DUP_SLOW, ids=lambda c: f"{c[0]}-{c[2]}")
def test_duplicate_keys_are_refused_with_both_lines_all(tmp_path, case):
    _duplicate(tmp_path, case)


YAML11_NUMBERS = ["13:16:40", "47_800", "0x1F", "0o17", "017", "0b101", "1_000.5", "1:30"]
YAML11_CASES = [(which, i, path, raw) for which, lines in (("vehicle", VEHICLE_NUMBERS),
                                                            ("scenario", SCENARIO_NUMBERS))
                for i, path in lines for raw in YAML11_NUMBERS]
Y11_FAST, Y11_SLOW = sample(YAML11_CASES, 15)


def _yaml11(tmp_path, case):
    which, index, path, raw = case
    vehicle, scenario = vehicle_text(), scenario_text()
    if which == "vehicle":
        vehicle = replace_value(vehicle, index, raw)
    else:
        scenario = replace_value(scenario, index, raw)
    out = tmp_path / "o"
    expect = ("expected an integer" if path.endswith(("max_evaluations", "elements_per_side", "wheelsets_per_bogie"))
              else "expected a number")
    refused("3 strict YAML", f"YAML 1.1 number {which} {path} = {raw}", FAST + _files(tmp_path, vehicle, scenario)
            + ["--out", out], out, [f"{which}.yaml", path, repr(raw)], [expect, "plain decimal"])


@pytest.mark.parametrize("case", Y11_FAST, ids=lambda c: f"{c[0]}-{c[2]}-{c[3]}")
def test_yaml_1_1_numbers_stay_strings(tmp_path, case):
    _yaml11(tmp_path, case)


@pytest.mark.slow
@pytest.mark.parametrize("case", Y11_SLOW, ids=lambda c: f"{c[0]}-{c[2]}-{c[3]}")
def test_yaml_1_1_numbers_stay_strings_all(tmp_path, case):
    _yaml11(tmp_path, case)


BOOLEANS = ["yes", "no", "on", "off", "y", "n", "Yes", "OFF"]
BOOL_FIELDS = [("scenario", "allow_a_q_outside_standard_range"), ("scenario", "search.bracket_from_static_estimate"),
               ("aero", "illustrative"), ("reference", "illustrative")]
BOOL_CASES = [(which, key, raw) for which, key in BOOL_FIELDS for raw in BOOLEANS]
BOOL_FAST, BOOL_SLOW = sample(BOOL_CASES, 3)


@pytest.mark.parametrize("case", BOOL_FAST, ids=lambda c: f"{c[0]}-{c[1]}-{c[2]}")
def test_yaml_1_1_booleans_stay_strings(tmp_path, case):
    _boolean(tmp_path, case)


@pytest.mark.slow
@pytest.mark.parametrize("case", BOOL_SLOW, ids=lambda c: f"{c[0]}-{c[1]}-{c[2]}")
def test_yaml_1_1_booleans_stay_strings_all(tmp_path, case):
    _boolean(tmp_path, case)


def _boolean(tmp_path, case):
    which, key, raw = case
    vehicle, scenario, extra = vehicle_text(), scenario_text(), []
    names = [key]
    if which == "scenario" and "." in key:
        scenario = scenario.replace("search:\n", f"search:\n  {key.split('.')[1]}: {raw}\n")
        names.append("scenario.yaml")
    elif which == "scenario":
        scenario += f"{key}: {raw}\n"
        names.append("scenario.yaml")
    elif which == "aero":
        aero = tmp_path / "aero.yaml"
        aero.write_text(AERO.read_text().replace("illustrative: true", f"illustrative: {raw}"))
        vehicle = vehicle.replace(str(AERO), str(aero))
        names.append("aero.yaml")
    else:
        ref = tmp_path / "ref.yaml"
        ref.write_text(REFERENCE.read_text().replace("illustrative: true", f"illustrative: {raw}"))
        extra = ["--reference", ref]
        names.append("ref.yaml")
    out = tmp_path / "o"
    refused("3 strict YAML", f"YAML 1.1 boolean {which} {key} = {raw}", FAST + _files(tmp_path, vehicle, scenario)
            + extra + ["--out", out], out, names, ["expected true or false", repr(raw), "only true and false"])


# --------------------------------------------------------------------------------------------------
# class 4: the output folder

def _folder_cases(tmp):
    """(name, argv extra, out, expect) of output folders that a run cannot use."""
    (tmp / "file").write_text("x")
    (tmp / "dangling").symlink_to(tmp / "nowhere")
    (tmp / "dangling_parent").symlink_to(tmp / "nowhere2")
    long_name = "a" * 256
    cases = [
        ("below a file", [], tmp / "file" / "o", "which is a file"),
        ("two below a file", [], tmp / "file" / "a" / "b", "which is a file"),
        ("is a file", [], tmp / "file", "is a file"),
        ("/dev/null", [], Path("/dev/null"), "is a file"),
        ("in /proc", [], Path("/proc/cwc-out"), "pseudo file system"),
        ("in /proc/self", [], Path("/proc/self/cwc-out"), "pseudo file system"),
        ("in /sys", [], Path("/sys/cwc-out"), "pseudo file system"),
        ("in /sys/kernel", [], Path("/sys/kernel/cwc-out"), "pseudo file system"),
        ("dangling link", [], tmp / "dangling", "does not exist"),
        ("below a dangling link", [], tmp / "dangling_parent" / "o", "does not exist"),
        ("name of 256 bytes", [], tmp / long_name, "at most 255 bytes"),
        ("name of 300 multi-byte characters", [], tmp / ("\u00e9" * 150), "at most 255 bytes"),
        ("path of 5000 bytes", [], tmp / "/".join(["b" * 100] * 50), "at most 4095 bytes"),
    ]
    for name in ("cwc.csv", "run.json", "inputs.yaml", "cwc.png", ".run.lock"):
        for mode in ("--force", "--resume"):
            out = tmp / f"with_{name}_{mode[2:]}"
            (out / name).mkdir(parents=True)
            cases.append((f"{name} is a folder ({mode})", [mode], out, "is a folder"))
    for mode in ("--force", "--resume"):
        out = tmp / f"points_link_{mode[2:]}"
        out.mkdir()
        (tmp / f"elsewhere_{mode[2:]}").mkdir()
        (out / "points").symlink_to(tmp / f"elsewhere_{mode[2:]}")
        cases.append((f"points/ is a link ({mode})", [mode], out, "symbolic link"))
        out = tmp / f"points_file_{mode[2:]}"
        out.mkdir()
        (out / "points").write_text("x")
        cases.append((f"points is a file ({mode})", [mode], out, "is a file"))
    out = tmp / "record_folder"
    (out / "points" / "aq0.500_v0300.00.json").mkdir(parents=True)
    cases.append(("a record path is a folder (--resume)", ["--resume"], out, "is a folder"))
    out = tmp / "tmp_folder"
    (out / "points" / ".aq0.500_v0300.00.x.tmp").mkdir(parents=True)
    cases.append(("a temp file name is a folder (--resume)", ["--resume"], out, "temporary file"))
    out = tmp / "histories_file"
    out.mkdir()
    (out / "time_histories").write_text("x")
    cases.append(("time_histories is a file (--time-histories)", ["--force", "--time-histories", "--method",
                                                                   "transient"], out, "time_histories"))
    return cases


def _count_folder_cases():
    import tempfile
    with tempfile.TemporaryDirectory() as folder:
        return len(_folder_cases(Path(folder)))


@pytest.mark.parametrize("index", range(_count_folder_cases()))
def test_unusable_output_folder_is_refused_before_any_work(tmp_path, index):
    name, extra, out, expect = _folder_cases(tmp_path)[index]
    try:
        before = sorted(p.name for p in out.iterdir()) if out.is_dir() else None
    except OSError:     # a name too long
        before = None
    refused("4 output folder", name, FAST + extra + ["--out", out], out, ["--out"], [expect])
    if before is not None:      # nothing written or deleted
        assert sorted(p.name for p in out.iterdir()) == before, name
    assert not list(tmp_path.rglob(".cwc-probe-*"))


def test_output_folder_nul_character(tmp_path):
    refused("4 output folder", "NUL character", FAST + ["--out", f"{tmp_path}/a\0b"], None, ["--out"], ["NUL"])


def _as_nobody(fn):
    """Run fn() in a forked child as the unprivileged user 'nobody' (root ignores permission bits);
    returns its exit status and stderr."""
    import tempfile
    with tempfile.TemporaryFile("w+") as err:    # opened before the fork: the child writes to it as it is
        pid = os.fork()
        if pid == 0:   # child
            code = 99
            try:
                if os.geteuid() == 0:
                    os.setgroups([])
                    os.setgid(65534)
                    os.setuid(65534)
                sys.stderr = err
                code = fn()
                err.flush()
            finally:
                os._exit(code if isinstance(code, int) else 98)
        _, status = os.waitpid(pid, 0)
        err.seek(0)
        return os.waitstatus_to_exitcode(status), err.read()


@pytest.fixture
def shared_tmp():
    """A temp folder that the user 'nobody' may enter (pytest's tmp_path is private to its user)."""
    import shutil
    import tempfile
    folder = Path(tempfile.mkdtemp(prefix="cwc-hostile-"))
    os.chmod(folder, 0o755)
    yield folder
    for p in [folder, *folder.rglob("*")]:
        if p.is_dir() and not p.is_symlink():
            os.chmod(p, 0o755)
    shutil.rmtree(folder)


@pytest.mark.parametrize("where", ["out", "parent", "points", "contact-geometry --out"])
def test_read_only_folders_are_refused(shared_tmp, where):
    from tests.hostile_cases import judge, record
    out = shared_tmp / "o"
    extra = []
    argv = FAST
    if where == "contact-geometry --out":
        out.mkdir()
        os.chmod(out, 0o555)
        argv, out = ["contact-geometry", "--y-mm", "0", "--no-plot"], out / "g.csv"
    elif where == "out":
        out.mkdir()
        extra = ["--force"]
        os.chmod(out, 0o555)
    elif where == "parent":
        out = shared_tmp / "ro" / "o"
        out.parent.mkdir()
        os.chmod(out.parent, 0o555)
    else:
        (out / "points").mkdir(parents=True)
        os.chmod(out, 0o777)
        os.chmod(out / "points", 0o555)
        extra = ["--resume"]
    # the child cannot import what it lacks (the interpreter's library lies in root's home): a refused run
    # in this process imports everything up to the folder check first
    _main_code(argv + extra + ["--out", "/proc/cwc-warm-up" + ("/g.csv" if where.startswith("contact") else "")])
    code, err = _as_nobody(lambda: _main_code(argv + extra + ["--out", out]))
    outcome = judge(code, err, out, ["--out"], ["cannot"])
    if where.startswith("contact") and out.exists():
        outcome = "exit 2, but a CSV was written"
    record("4 output folder", f"read-only {where} (as an unprivileged user)", outcome, err)
    assert outcome == "refused", err


def _main_code(argv):
    import run_cwc
    return run_cwc.main([str(a) for a in argv])


def test_a_failed_write_leaves_no_temp_file(tmp_path, monkeypatch):
    from assessment.io import outputs
    target = tmp_path / "cwc.csv"
    target.write_text("old")

    def fail(*args):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(outputs.os, "replace", fail)
    with pytest.raises(OSError):
        outputs.write_text_atomic(target, "new")
    monkeypatch.undo()

    def interrupt(*args):
        raise KeyboardInterrupt

    monkeypatch.setattr(outputs.os, "replace", interrupt)
    with pytest.raises(KeyboardInterrupt):
        outputs.write_text_atomic(target, "new")
    assert target.read_text() == "old" and sorted(p.name for p in tmp_path.iterdir()) == ["cwc.csv"]


# --------------------------------------------------------------------------------------------------
# class 10: smaller ones

REPEATS = [
    ("--aq", "0,0", "give each value once"), ("--aq", "0,0.0004", "give each value once"),
    ("--aq=-0.0,0", None, "give each value once"), ("--aq", "0.5,0.5001", "give each value once"),
    ("--speeds-kmh", "120,120.001", "give each value once"), ("--speeds-kmh", "120,120.004", "give each value once"),
    ("--speeds-kmh", "300,300", "increasing"),
]


@pytest.mark.parametrize("index", range(len(REPEATS)))
def test_repeated_points_name_the_option(tmp_path, index):
    option, value, expect = REPEATS[index]
    out = tmp_path / "o"
    options = [option] if value is None else [option, value]
    refused("10 smaller", f"repeat {' '.join(options)}", FAST + options + ["--out", out], out,
            [option.split("=")[0]], [expect])


@pytest.mark.parametrize("key, value", [("a_q_ms2", "[0.0, 0.0]"), ("a_q_ms2", "[0.5, 0.5001]"),
                                        ("train_speeds_kmh", "[120, 120.001]")])
def test_repeated_scenario_entries_name_the_key(tmp_path, key, value):
    text = re.sub(rf"^{key}:.*$", f"{key}: {value}", scenario_text(), flags=re.M)
    out = tmp_path / "o"
    refused("10 smaller", f"scenario repeat {key} {value}", ["--no-plot", "--quiet"] + _files(tmp_path, scenario=text)
            + ["--out", out], out, ["scenario.yaml", key], ["give each value once"])


@pytest.mark.parametrize("option", ["--vehicle", "--scenario", "--aero", "--reference", "--out"])
@pytest.mark.parametrize("value", ["", " "])
def test_empty_file_names_are_refused(tmp_path, option, value):
    argv = FAST + ([option, value] if option == "--out" else [option, value, "--out", tmp_path / "o"])
    refused("10 smaller", f"empty {option} {value!r}", argv, tmp_path / "o", [option], ["expected a file or folder"])


def test_a_folder_as_input_file(tmp_path):
    refused("10 smaller", "folder as --scenario", FAST + ["--scenario", tmp_path, "--out", tmp_path / "o"],
            tmp_path / "o", [str(tmp_path)], ["is a folder"])


@pytest.mark.parametrize("how", ["same file twice", "two files"])
def test_two_reference_curves_for_one_case(tmp_path, how):
    other = tmp_path / "other.yaml"
    other.write_text(REFERENCE.read_text().replace("name:", "name: other"))
    refs = ["--reference", REFERENCE, "--reference", REFERENCE if how == "same file twice" else other]
    out = tmp_path / "o"
    refused("10 smaller", f"two reference curves, {how}", FAST + refs + ["--out", out], out,
            [str(REFERENCE), "a_q_ms2"] + ([str(other)] if how == "two files" else []),
            ["one reference curve per (a_q, wind angle)"])


INERTIAS = [("car_body", "[1.0e7, 1957888.0, 1960000.0]"), ("car_body", "[80000.0, 5.0e6, 1960000.0]"),
            ("car_body", "[80000.0, 1957888.0, 9.0e6]"), ("bogie", "[1900.0, 1715.0, 9600.0]"),
            ("bogie", "[19000.0, 1715.0, 3600.0]")]


@pytest.mark.parametrize("index", range(len(INERTIAS)))
def test_inertias_violating_the_triangle_inequality(tmp_path, index):
    body, value = INERTIAS[index]
    text = vehicle_text()
    start = text.index(f"  {body}:")
    line_start = text.index("    inertia:", start)
    line_end = text.index("\n", line_start)
    text = text[:line_start] + f"    inertia: {value}" + text[line_end:]
    out = tmp_path / "o"
    refused("10 smaller", f"inertia {body} {value}", FAST + _files(tmp_path, vehicle=text) + ["--out", out], out,
            ["vehicle.yaml", f"mechanics.{body}.inertia"], ["triangle inequality"])


def test_time_histories_on_the_static_path_are_refused(tmp_path):
    out = tmp_path / "o"
    refused("10 smaller", "--time-histories with --method static", FAST + ["--time-histories", "--out", out], out,
            ["--time-histories"], ["static path", "--method transient"])


def test_quiet_prints_nothing_and_records_have_the_mode_of_the_other_outputs(tmp_path):
    from tests.hostile_cases import record
    env = {**os.environ, **ROOT_ENV}
    env.pop("EXUDYN_MODULE", None)
    out = tmp_path / "o"
    proc = subprocess.run([sys.executable, "run_cwc.py"] + FAST + ["--out", str(out)], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=300)
    quiet = proc.returncode == 0 and proc.stderr == "" and proc.stdout == ""
    record("10 smaller", "--quiet prints nothing", "refused" if quiet else f"printed {proc.stderr[:80]!r}")
    modes = {p.name: p.stat().st_mode & 0o777 for p in [out / "cwc.csv", out / "run.json",
                                                       *(out / "points").glob("*.json")]}
    same = len(set(modes.values())) == 1
    record("10 smaller", "point records have the mode of the other outputs",
           "refused" if same else f"modes {sorted(set(map(oct, modes.values())))}")
    assert quiet, proc.stderr
    assert same, modes


@pytest.mark.slow
def test_quiet_spawned_workers_print_nothing(tmp_path):
    env = {**os.environ, **ROOT_ENV}
    env.pop("EXUDYN_MODULE", None)
    proc = subprocess.run([sys.executable, "run_cwc.py", "--speeds-kmh", "300,400", "--aq", "0.5", "--no-plot",
                           "--quiet", "--jobs", "2", "--start-method", "spawn", "--out", str(tmp_path / "o")],
                          cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0 and proc.stderr == "" and proc.stdout == "", proc.stderr
