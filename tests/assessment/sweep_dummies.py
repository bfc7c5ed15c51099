"""Dummy ``evaluate`` functions for the sweep-engine tests (importable by spawned workers).

Each dummy reads only its point, so results are a pure function of the inputs. Behaviour is chosen
per point by the key ``"mode"``: ``"ok"`` (default), ``"raise"``, ``"nan"``, ``"inf_nested"``,
``"exit"`` (kills its worker with ``os._exit``), ``"chatty"`` (prints to stdout), ``"list"`` (returns a
non-dict), ``"object"``
(returns a non-JSON value), ``"hang_while_flag"`` (waits while the file ``point["flag"]`` exists),
``"record_pid"`` (appends its process id to the file ``point["pid_file"]`` before its pause).
``"enospc"`` (raises the write error of a full disk), ``"sleep_s"`` adds a pause. [s]
"""
import math
import os
import time


def polynomial(point):
    """Deterministic floats from the point: y = a x^2 + b x + c and its derivative at x."""
    mode = point.get("mode", "ok")
    if mode == "record_pid":
        with open(point["pid_file"], "a", encoding="utf-8") as fh:
            fh.write(f"{os.getpid()}\n")
    time.sleep(point.get("sleep_s", 0.0))
    if mode == "hang_while_flag":
        while os.path.exists(point["flag"]):
            time.sleep(0.02)
    a, b, c, x = point["a"], point["b"], point["c"], point["x"]
    y = a * x * x + b * x + c
    if mode == "raise":
        raise ValueError(f"impossible search range for {point['point_id']}")
    if mode == "nan":
        y = math.nan
    if mode == "exit":
        os._exit(7)
    if mode == "enospc":
        raise OSError(28, "No space left on device", f"out/{point['point_id']}.csv")
    if mode == "chatty":
        print(f"chatter from {point['point_id']}", flush=True)
    if mode == "list":
        return [y]
    if mode == "object":
        return {"y": object()}
    out = {"y": y, "dy_dx": 2.0 * a * x + b, "third": y / 3.0,
           "series": [y / k for k in (1.0, 7.0, 11.0)]}
    if mode == "inf_nested":
        out["series"][1] = math.inf
    return out


def make_points(n, sleep_s=0.0, modes=None):
    """``n`` points with awkward floats (not exactly representable), optional per-index modes."""
    modes = modes or {}
    return [{"point_id": f"p{i:03d}", "a": 0.1 * (i + 1), "b": -1.0 / 3.0, "c": math.pi * i,
             "x": 1.0 + i / 7.0, "sleep_s": sleep_s, "mode": modes.get(i, "ok")}
            for i in range(n)]


def records_csv(result):
    """A tiny CSV of a SweepResult, the way a caller would write one (floats by repr)."""
    lines = ["point_id,status,y,dy_dx,reason"]
    for r in result.records:
        y = repr(r.result["y"]) if r.ok else ""
        d = repr(r.result["dy_dx"]) if r.ok else ""
        lines.append(f"{r.point_id},{r.status},{y},{d},{r.reason or ''}")
    return "\n".join(lines) + "\n"
