"""Hostile inputs of ``run_cwc.py contact-geometry`` (class 9 of docs/production-runs.md, "Input checking").

Damaged SIMPACK headers, splines and points, and implausible options: each ends in exit 2 with a message
naming the profile file or the option and what was expected, without a traceback and without a CSV. The
base profiles are written from the generated S1002 and UIC 60 (they give exit 0: the mutations alone
make a case hostile). A share of the generated cases runs in the default suite, the rest under -m slow.
"""
import math

import numpy as np
import pytest

from tests.hostile_cases import REFUSED, judge, record, run
from vehicles.wheel_rail import profiles

CLASS = "9 contact geometry"
SPLINE_KEYS = {"shift.y": "0", "shift.z": "0", "rotate": "0", "bound.y.min": "1", "bound.y.max": "0",
               "bound.z.min": "1", "bound.z.max": "0", "mirror.y": "0", "mirror.z": "0", "units.len.f": "1000",
               "units.ang.f": "1"}


def _points(kind):
    prof = profiles.s1002() if kind == "wheel" else profiles.uic60()
    keep = slice(None, None, 20)     # 1 mm spacing
    return [(1000 * y, -1000 * z) for y, z in zip(prof.y[keep], prof.z[keep], strict=True)]   # SIMPACK: z down


def simpack(kind, header=None, spline=None, points=None, drop=()):
    """A SIMPACK profile file (.prw for a wheel, .prr for a rail) of the generated profile, with changes."""
    head = {"version": "1", "type": "1" if kind == "wheel" else "0", **(header or {})}
    keys = {**SPLINE_KEYS, "comment": f"'generated {kind}'", **(spline or {})}
    pts = _points(kind) if points is None else points
    lines = ["header.begin"] + [f"  {k} = {v}" for k, v in head.items() if k not in drop] + ["header.end",
                                                                                           "spline.begin"]
    lines += [f"  {k} = {v}" for k, v in keys.items() if k not in drop]
    lines += ["  point.begin"] + [p if isinstance(p, str) else f"    {p[0]:.6f} {p[1]:.6f}" for p in pts]
    lines += ["  point.end", "spline.end"]
    return "\n".join(lines) + "\n"


def _cases():
    wheel, rail = _points("wheel"), _points("rail")
    cases = []   # (name, kind, file text or None, options, names, expectation)
    for value in ("nan", "inf", "2", "-1", "0.5", "wheel", ""):
        cases.append((f"header type = {value!r}", "wheel", simpack("wheel", header={"type": value}), [],
                      ["type"], "expected"))
    cases.append(("no header type", "wheel", simpack("wheel", drop=("type",)), [], ["type"], "missing"))
    for key, values, expect in [
            ("units.len.f", ("0", "-1000", "nan", "inf", "-inf"), "expected"),
            ("units.len.f", ("1e-3", "1"), "from the profile origin"),
            ("units.len.f", ("1e9",), "mm wide"),
            ("units.ang.f", ("0", "-1", "nan", "inf"), "expected"),
            ("shift.y", ("inf", "nan", "-inf"), "finite"),
            ("shift.y", ("1e300", "1e6"), "from the profile origin"),
            ("shift.z", ("inf",), "finite"), ("shift.z", ("1e300",), "from the profile origin"),
            ("rotate", ("inf", "nan"), "finite"),
            ("mirror.y", ("2", "0.5", "-1"), "expected one of"), ("mirror.y", ("nan",), "finite"),
            ("mirror.z", ("3",), "expected one of"),
            ("bound.y.min", ("nan",), "finite")]:
        for value in values:
            for kind in ("wheel", "rail"):
                names = ["points reach"] if expect == "from the profile origin" else [key]
                cases.append((f"{kind} {key} = {value}", kind, simpack(kind, spline={key: value}), [],
                              names, expect))
    for kind in ("wheel", "rail"):
        pts = wheel if kind == "wheel" else rail
        y0, z0 = pts[len(pts) // 2]
        cases += [
            (f"{kind}: bounds exclude every point", kind, simpack(kind, spline={"bound.y.min": "1000",
                                                                              "bound.y.max": "2000"}), [],
             ["bound.y"], "at least 4"),
            (f"{kind}: bounds keep 2 points", kind, simpack(kind, spline={"bound.y.min": str(y0 - 0.5),
                                                                        "bound.y.max": str(y0 + 1.5)}), [],
             ["bound.y"], "at least 4"),
            (f"{kind}: all points at one y", kind, simpack(kind, points=[(5.0, z) for _, z in pts]), [],
             [kind == "wheel" and "distinct lateral" or "graph"], "at least 4"),
            (f"{kind}: three points", kind, simpack(kind, points=pts[:3]), [], [">= 4"], "point.begin"),
            (f"{kind}: no points", kind, simpack(kind, points=[]), [], [">= 4"], "point.begin"),
        ]
        for bad in (f"inf {z0}", f"{y0} inf", f"nan {z0}", f"{y0} -inf", f"1e300 {z0}", f"{y0} 1e300", "x 1",
                    f"{y0}", "1e999 0"):
            expect = "from the profile origin" if "1e300" in bad else "expected"
            cases.append((f"{kind}: point {bad!r}", kind, simpack(kind, points=pts[:40] + [bad] + pts[41:]), [],
                          [bad[:10]] if expect == "expected" else ["points reach"], expect))
    mid = len(rail) // 2
    cases.append(("rail of five points", "rail", simpack("rail", points=rail[mid - 2:mid + 3]), [],
                  ["rail"], "mm wide"))
    cases.append(("wheel of five points", "wheel", simpack("wheel", points=wheel[60:65]), [],
                  ["wheel"], "mm wide"))
    cases.append(("binary garbage", "wheel", "\x00\xff" * 1000, [], ["point.begin"], "expected"))
    # options (default profiles)
    for option, value, expect in [
            ("--y-mm", "nan", "finite"), ("--y-mm", "inf", "finite"), ("--y-mm", "0:inf:1", "finite"),
            ("--y-mm", "1e300", "within +-100 mm"), ("--y-mm", "-1e308:1e308:1e-308", "within +-100 mm"),
            ("--y-mm", "-100:100:1e-6", "at most 20001"), ("--y-mm", "1:2", "START:STOP:STEP"),
            ("--y-mm", "", "START:STOP:STEP"), ("--y-mm", "1:2:3:4", "one value or START:STOP:STEP"),
            ("--y-mm", "0:10:0", "STEP > 0"), ("--y-mm", "5:0:1", "STOP >= START"), ("--y-mm", "150", "within"),
            ("--alpha-mm", "nan", "finite"), ("--alpha-mm", "inf", "finite"), ("--alpha-mm", "-1", "0 <= alpha"),
            ("--alpha-mm", "11", "<= 10"), ("--alpha-mm", "1e300", "<= 10"),
            ("--gauge-mm", "nan", "finite"), ("--gauge-mm", "inf", "finite"), ("--gauge-mm", "0", "outside"),
            ("--gauge-mm", "1e300", "outside"), ("--gauge-mm", "-1435", "outside"),
            ("--flange-back-mm", "1500", "smaller than track_gauge"),
            ("--flange-back-mm", "1435", "smaller than track_gauge"), ("--flange-back-mm", "nan", "finite"),
            ("--flange-back-mm", "1000", "does not reach its rail"),
            ("--radius-mm", "nan", "finite"), ("--radius-mm", "0", "outside"), ("--radius-mm", "1e9", "outside"),
            ("--rail-cant", "nan", "finite"), ("--rail-cant", "inf", "finite"), ("--rail-cant", "1", "outside")]:
        cases.append((f"option {option} {value!r}", None, None, [f"{option}={value}"], [option], expect))
    return cases


CASES = _cases()
FAST = [c for i, c in enumerate(CASES) if i % 4 == 0 or c[1] is None]
SLOW = [c for i, c in enumerate(CASES) if not (i % 4 == 0 or c[1] is None)]


def _refused(tmp_path, case):
    name, kind, text, options, names, expect = case
    argv = ["contact-geometry", "--y-mm", "-3:3:1", "--no-plot"] + options
    files = []
    if kind is not None:
        path = tmp_path / ("w.prw" if kind == "wheel" else "r.prr")
        path.write_bytes(text.encode("utf-8", "surrogateescape"))
        argv += [f"--{kind}", path]
        files = [path.name]
    out = tmp_path / "geometry.csv"
    code, err = run(argv + ["--out", out])
    outcome = judge(code, err, None, files + names, [expect])
    if outcome == REFUSED and out.exists():
        outcome = "exit 2, but a CSV was written"
    record(CLASS, name, outcome, err)
    assert outcome == REFUSED, f"{name}: {outcome}: {err[-1500:]}"


def test_the_generated_profile_files_are_accepted(tmp_path):
    wheel, rail = tmp_path / "w.prw", tmp_path / "r.prr"
    wheel.write_text(simpack("wheel"))
    rail.write_text(simpack("rail"))
    out = tmp_path / "g.csv"
    code, err = run(["contact-geometry", "--wheel", wheel, "--rail", rail, "--y-mm", "-3:3:1", "--no-plot",
                     "--out", out])
    assert code == 0, err
    rows = out.read_text().splitlines()
    assert len(rows) == 8 and all(math.isfinite(float(v)) for row in rows[1:] for v in row.split(","))
    delta_r = np.array([float(r.split(",")[2]) for r in rows[1:]])
    assert delta_r[0] < 0 < delta_r[-1]      # the rolling-radius difference changes sign at y = 0


@pytest.mark.parametrize("case", FAST, ids=lambda c: c[0])
def test_hostile_contact_geometry_inputs(tmp_path, case):
    _refused(tmp_path, case)


@pytest.mark.slow
@pytest.mark.parametrize("case", SLOW, ids=lambda c: c[0])
def test_hostile_contact_geometry_inputs_all(tmp_path, case):
    _refused(tmp_path, case)


@pytest.mark.parametrize("how", ["a folder", "below a file", "missing folder below a file", "name of 300 bytes",
                                 "in /proc",
                                 "png is the csv"])
def test_unusable_out_is_refused(tmp_path, how):
    (tmp_path / "file").write_text("x")
    out, extra, expect = {"a folder": (tmp_path, [], "is a folder"),
                          "below a file": (tmp_path / "file" / "g.csv", [], "not a folder"),
                          # (a missing folder elsewhere is created: tests/test_run_cwc.py)
                          "missing folder below a file": (tmp_path / "file" / "nope" / "g.csv", [], "which is a file"),
                          "name of 300 bytes": (tmp_path / ("g" * 300 + ".csv"), [], "at most 255 bytes"),
                          "in /proc": (__import__("pathlib").Path("/proc/g.csv"), [], "pseudo file system"),
                          "png is the csv": (tmp_path / "g.png", [], "overwrite the CSV")}[how]
    code, err = run(["contact-geometry", "--y-mm", "0", "--out", out] + extra)
    outcome = judge(code, err, None, ["--out"], [expect])
    record(CLASS, f"--out {how}", outcome, err)
    assert outcome == REFUSED, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"] or how == "a folder"
