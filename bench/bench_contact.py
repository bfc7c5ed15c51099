"""Benchmark of the wheel-rail contact element (JSON on stdout).

Measures (median of ``--repeats`` runs, all in one process so ratios are comparable):

* the pure contact function (both wheels, normal and creep forces) called from Python, for the
  Python law and for its compiled twin (``_contact_c``);
* the cost per contact evaluation inside Exudyn, two ways:

  - marginal cost (the figure of the 5 us target; compiled law): the test model carries, besides
    its contact element, "shadow" elements that evaluate the complete law at the same state with
    c_H scaled by 1e-12 (same code path, forces of 1e-7 N that leave the trajectory unchanged).
    The wall time of the model with 1 + SHADOWS shadows minus the one with 1 shadow, over the
    difference of the evaluations counted by the compiled evaluators themselves, is the cost of
    one evaluation inside Exudyn, interface included. (The first extra connector of any kind raises
    the Newton iterations of this model per step (docs/benchmarks.md), hence one shadow in both
    runs; 8 more shadows add a few per cent of Newton iterations, whose other system work is
    charged to the contact, so the figure errs on the high side);
  - share of the run: the test model minus the same model with the contact replaced by a built-in
    linear RigidBodySpringDamper, divided by the number of user-function calls; this also charges
    the solver work that the nonlinear contact causes (extra Newton iterations, Jacobians);
* the wall time of a 20 s run of the test model (h = 1 ms, generalized-alpha), per backend;
* the vehicle element (one ObjectGenericODE2 for several wheelsets): marginal cost per wheelset
  evaluation with 1 and with 4 wheelsets per element (shadow elements as below, counted calls),
  for the compiled element and for its Python twin (``vehicle_element.py``, simulated time
  ``--twin-end-time``), and the 4-wheelset 110 s run with one vehicle element;
* the symbolic piecewise-linear ("hinge") alternative measured on a 1-body prototype with the
  same number of table columns and breakpoints as a reduced table would need;
* the complete law as a symbolic user function (bench/symbolic_contact_prototype.py) on a static
  1 s run of the test model, against the Python user function on the same run.

Usage: python bench/bench_contact.py [--repeats 3] [--end-time 20] [--twin-end-time 5]
       python bench/bench_contact.py --vehicle-only --repeats 5 --end-time 5   (vehicle element
       only, compiled and Python twin interleaved per repeat, same simulated time)
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path

os.environ.setdefault("EXUDYN_SUPPRESS_UI_WINDOW_OPEN", "1")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np
import contextlib

with contextlib.redirect_stdout(sys.stderr):  # Exudyn's import note: stdout stays JSON
    import exudyn as exu

from vehicles import wheelset_test_model as model
from vehicles.wheel_rail import geometry, profiles, tables
from vehicles.wheel_rail.element import add_vehicle_contact
from vehicles.wheel_rail.fast import ElementParameters, compiled_available, make_evaluator


def _pure_call_cost(ev, n=200_000):
    a, b, c, d = [0.0, 1e-3, -2.3e-4], [1e-4, 0.0, 1e-3], [0.0, 0.02, 0.0], [0.01, 0.0, 0.02]
    t0 = time.perf_counter()
    for _ in range(n):
        ev(a, b, c, d)
    return (time.perf_counter() - t0) / n * 1e6


SHADOWS = 8


def _shadow_table(table):
    """The table of a shadow element: the complete law at c_H * 1e-12 (see the docstring)."""
    cols = dict(table.columns)
    cols["c_h"] = 1e-12 * np.asarray(cols["c_h"])
    return tables.ContactTable(table.u, cols, table.nominal_radius, table.alpha, table.meta)


def _run(table, params, end_time, linear_stiffness=None, count=False, backend="python", shadows=0,
         count_all=False):
    """One run of the test model.

    Returns (wall time of SolveDynamic, calls counted by a Python wrapper on the contact element
    (``count``) or on every element (``count_all``, shadows included), steps, Newton iterations,
    evaluations of all compiled elements (their own counters)).
    """
    calls = [0]
    handles = []
    orig = model.add_wheelset_contact

    def patched(mbs, track, ws, table_, params_, track_position=(0.0, 0.0, 0.0), backend="python"):
        h = orig(mbs, track, ws, table_, params_, track_position, backend)
        handles.append(h)
        shadow = _shadow_table(table_) if shadows else None
        for _ in range(shadows):
            handles.append(orig(mbs, track, ws, shadow, params_, track_position, backend))
        if linear_stiffness is not None:     # built-in linear connector, no user function
            k = np.diag([0.0, linear_stiffness[0], linear_stiffness[1], linear_stiffness[2], 0.0, 0.0])
            mbs.SetObjectParameter(h.connector, "springForceTorqueUserFunction", 0)
            mbs.SetObjectParameter(h.connector, "stiffness", k)
            mbs.SetObjectParameter(h.connector, "damping", 1e-3 * k)
        elif count or count_all:
            for hh in (handles[-1 - shadows:] if count_all else [h]):
                uf = hh.user_function

                def counting(*args, _uf=uf):
                    calls[0] += 1
                    return _uf(*args)
                mbs.SetObjectParameter(hh.connector, "springForceTorqueUserFunction", counting)
                object.__setattr__(hh, "user_function", counting)
        return h

    model.add_wheelset_contact = patched
    try:
        res = model.simulate_wheelset(table, params, model.WheelsetModelData(lateral_force=20e3),
                                      end_time=end_time, initial_lateral=1e-3, sample_period=0.1,
                                      backend=backend)
    finally:
        model.add_wheelset_contact = orig
    evals = sum(getattr(h.evaluate, "calls", 0) for h in handles)
    return res.wall_time, calls[0], res.steps, res.newton_steps, evals


def _solve(mbs, end_time):
    """Generalized-alpha at h = 1 ms with the test model's settings; wall time [s]."""
    s = exu.SimulationSettings()
    ti = s.timeIntegration
    ti.endTime, ti.numberOfSteps = end_time, int(round(end_time / 1e-3))
    ti.newton.relativeTolerance, ti.newton.absoluteTolerance = 1e-6, 1e-2
    ti.generalizedAlpha.spectralRadius = 0.8
    ti.verboseMode = 0
    s.solution.file.write = False
    t0 = time.perf_counter()
    with contextlib.redirect_stdout(sys.stderr):   # Exudyn's allocation warning: not into the JSON
        mbs.SolveDynamic(s)
    return time.perf_counter() - t0


def _vehicle_element_marginal(table, params, end_time, n_units, backend="compiled"):
    """Marginal cost of one wheelset evaluation in the vehicle element (ObjectGenericODE2).

    ``n_units`` one-wheelset test models in one system whose contact is one vehicle element over
    all of them, plus 1 or 1 + SHADOWS shadow vehicle elements (c_H * 1e-12); the extra wall time
    over the extra force-function calls times the wheelsets per call (the shadows' Jacobian calls
    are part of the extra time). ``backend``: the compiled element or its Python twin. Returns (us
    per wheelset evaluation, force calls per step, Jacobian calls, Newton iterations per step).
    """
    shadow = _shadow_table(table)
    out = []
    for n_shadows in (1, 1 + SHADOWS):
        sc = exu.SystemContainer()
        try:
            mbs = sc.AddSystem()
            units = [model.build(mbs, table, params, model.WheelsetModelData(lateral_force=20e3), 1e-3,
                                 backend, element="vehicle") for _ in range(n_units)]
            pairs = [(h.track_body, h.wheelset_body) for h in units]
            # the units' own elements carry one wheelset each: replace them by one over all units
            for h in units:
                mbs.SetObjectParameter(h.contact.item, "forceUserFunction", 0)
                mbs.SetObjectParameter(h.contact.item, "jacobianUserFunction", 0)
            main = add_vehicle_contact(mbs, pairs, table, params, backend=backend)
            shadows = [add_vehicle_contact(mbs, pairs, shadow, params, backend=backend) for _ in range(n_shadows)]
            mbs.Assemble()
            wall = _solve(mbs, end_time)
            it = mbs.sys["dynamicSolver"].it
            out.append((wall, sum(v.contact.calls for v in shadows), main.contact.calls,
                        main.contact.jacobian_calls, it.newtonStepsCount))
        finally:
            sc.Reset()
    (t1, c1, calls, jacs, newton), (tn, cn, _, _, _) = out
    steps = end_time / 1e-3
    return (tn - t1) / ((cn - c1) * n_units) * 1e6, calls / steps, jacs, newton / steps


def _four_wheelsets(table, params, end_time, backend, element="wheelset"):
    """Wall time of 4 one-wheelset test models in one system (the 8 wheels of a car) [s].

    A proxy of the multibody car's contact load on the solver: 4 wheelsets with their track bodies
    (40 DOF), 20 kN lateral load each, h = 1 ms, the test model's solver settings; contact by 4
    RigidBodySpringDamper elements (``element="wheelset"``) or one vehicle element over all four
    (``"vehicle"``). The car's own bodies and suspension are not in it.
    """
    sc = exu.SystemContainer()
    try:
        mbs = sc.AddSystem()
        units = [model.build(mbs, table, params, model.WheelsetModelData(lateral_force=20e3), 1e-3, backend,
                             element=element) for _ in range(4)]
        if element == "vehicle":
            for h in units:
                mbs.SetObjectParameter(h.contact.item, "forceUserFunction", 0)
                mbs.SetObjectParameter(h.contact.item, "jacobianUserFunction", 0)
            add_vehicle_contact(mbs, [(h.track_body, h.wheelset_body) for h in units], table, params, backend=backend)
        mbs.Assemble()
        return _solve(mbs, end_time)
    finally:
        sc.Reset()


def _symbolic_hinge_cost(n_breaks=48, n_cols=4, steps=5000):
    """Per-call cost of a symbolic RigidBodySpringDamper UF made of hinge sums (prototype)."""
    from exudyn.advancedUtilities import CreateSymbolicUserFunction
    from exudyn.rigidBodyUtilities import InertiaCuboid
    esym = exu.symbolic
    ub = np.linspace(-0.01, 0.01, n_breaks)
    coef = np.random.default_rng(0).normal(size=(n_cols, n_breaks)) * 1e3

    def uf(mbs, t, item, disp, rot, vel, angvel, stiffness, damping, rotJ0, rotJ1, offset):
        acc = 0.0
        for side in (1.0, -1.0):
            u = side * disp[1]
            h = [esym.max(u - ub[i], 0.0) for i in range(n_breaks)]
            for k in range(n_cols):
                acc = acc + sum((coef[k, i] * h[i] for i in range(n_breaks)), 0.0)
        return [0, 1e5 * disp[1] + 1e-9 * acc, 1e5 * disp[2], 1e3 * rot[0], 1e3 * rot[1], 1e3 * rot[2]]

    def run(sym):
        sc = exu.SystemContainer()
        mbs = sc.AddSystem()
        g = mbs.CreateGround()
        b = mbs.CreateRigidBody(inertia=InertiaCuboid(1000, [1, 1, 1]), referencePosition=[0, 0, 0],
                                initialVelocity=[0, 0.1, 0.1], nodeType=exu.NodeType.RotationRxyz)
        rb = mbs.CreateRigidBodySpringDamper(itemNumbers=[g, b], stiffness=np.eye(6) * 1e5,
                                             damping=np.eye(6) * 10, useIntrinsicFormulation=False)
        keep = None
        if sym:
            keep = CreateSymbolicUserFunction(mbs, uf, "springForceTorqueUserFunction", rb)
            mbs.SetObjectParameter(rb, "springForceTorqueUserFunction", keep)
        mbs.Assemble()
        s = exu.SimulationSettings()
        s.timeIntegration.endTime, s.timeIntegration.numberOfSteps = steps * 1e-3, steps
        s.solution.file.write = False
        s.timeIntegration.verboseMode = 0
        t0 = time.perf_counter()
        mbs.SolveDynamic(s)
        dt = time.perf_counter() - t0
        n_newton = mbs.sys["dynamicSolver"].it.newtonStepsCount
        del keep
        sc.Reset()
        return dt, n_newton
    t_base, _ = run(False)
    t_sym, n_newton = run(True)
    return (t_sym - t_base) / (steps + n_newton) * 1e6


def _vehicle_direct_calls(table, params, backend, n=200):
    """Direct calls (outside Exudyn) of a one-wheelset vehicle element on a loaded state:
    us per force call and per Jacobian call."""
    sc = exu.SystemContainer()
    try:
        mbs = sc.AddSystem()
        h = model.build(mbs, table, params, model.WheelsetModelData(lateral_force=20e3), 1e-3, backend,
                        element="vehicle")
        vc = h.contact.contact
        q = [0.0, 1e-4, -2e-5, 1e-4, 0.0, 1e-4] * 2
        qt = [0.0, 0.01, 0.001, 0.01, 0.0, 0.01] * 2
        t0 = time.perf_counter()
        for _ in range(n):
            vc(None, 0.0, 0, q, qt)
        force = (time.perf_counter() - t0) / n * 1e6
        m = max(1, n // 20)
        t0 = time.perf_counter()
        for _ in range(m):
            vc.jacobian(None, 0.0, 0, q, qt, 1.0, 1.0)
        jac = (time.perf_counter() - t0) / m * 1e6
        return force, jac
    finally:
        sc.Reset()


def _vehicle_backends_marginal(table, params, repeats, plan):
    """Per backend and wheelsets per element: median and all repeats of the marginal cost.

    ``plan``: backend -> (simulated time, wheelsets per element to measure). The backends run
    interleaved within each repeat (a slow phase of the host hits both alike).
    """
    runs = {(b, n): [] for b, (_, units) in plan.items() for n in units}
    direct = {b: [] for b in plan}
    for _ in range(repeats):
        for n_units in (1, 4):
            for b, (end_time, units) in plan.items():
                if n_units in units:
                    runs[(b, n_units)].append(_vehicle_element_marginal(table, params, end_time, n_units, b))
        for b in plan:
            direct[b].append(_vehicle_direct_calls(table, params, b))
    out = {b: {"simulated_s": plan[b][0],
               "direct_force_call_us": round(statistics.median(d[0] for d in direct[b]), 2),
               "direct_jacobian_call_us": round(statistics.median(d[1] for d in direct[b]), 1)} for b in plan}
    for (b, n_units), r in runs.items():
        out[b][f"{n_units}_wheelsets_per_element"] = {
            "us_per_wheelset_evaluation_marginal": round(statistics.median(x[0] for x in r), 3),
            "all_repeats_us": [round(x[0], 3) for x in r],
            "force_calls_per_step": round(r[0][1], 3), "jacobian_calls": r[0][2],
            "newton_iterations_per_step": round(r[0][3], 3)}
    return out


def _machine():
    return {"python": platform.python_version(), "processor": platform.processor() or platform.machine(),
            "cpus": os.cpu_count(), "exudyn": exu.__version__}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--end-time", type=float, default=20.0)
    ap.add_argument("--twin-end-time", type=float, default=5.0,
                    help="simulated time of the Python twin's vehicle-element runs [s]")
    ap.add_argument("--vehicle-only", action="store_true",
                    help="only the vehicle element's marginal cost, compiled (1 and 4 wheelsets per element) "
                         "and Python twin (1), both over --end-time")
    ap.add_argument("--car-end-time", type=float, default=110.0,
                    help="simulated time of the 4-wheelset proxy (0: skip)")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    pair = geometry.WheelRailPair(profiles.s1002(), profiles.uic60())
    table = tables.build_table(pair)
    build_s = time.perf_counter() - t0
    params = ElementParameters(speed_ms=40.0)
    if args.vehicle_only:
        plan = {"python": (args.end_time, (1,))}
        if compiled_available():
            plan = {"compiled": (args.end_time, (1, 4)), **plan}
        print(json.dumps({"machine": _machine(), "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
                          "repeats": args.repeats, "marginal_shadow_elements": SHADOWS,
                          "vehicle_element": _vehicle_backends_marginal(table, params, args.repeats, plan),
                          "target_us_per_wheelset_evaluation": 5.0}, indent=1))
        return 0
    backends = ("python", "compiled") if compiled_available() else ("python",)
    pure = {b: statistics.median(_pure_call_cost(make_evaluator(table, params, b))
                                 for _ in range(args.repeats)) for b in backends}
    _, calls, steps, newton, _ = _run(table, params, args.end_time, count=True)
    k_lin = (4e9, 2.0e9, 1.0e9)       # order of the contact stiffness (lateral via creep, vertical)
    t_uf = {b: [] for b in backends}
    marginal_runs = {b: [] for b in backends}
    newton_sh = {}
    t_lin = []
    for _ in range(args.repeats):     # interleaved, so that a slow phase of the host hits all alike
        for b in backends:
            t_uf[b].append(_run(table, params, args.end_time, backend=b)[0])
            # compiled: the evaluators count themselves; Python: a counting wrapper on every
            # element (it adds about 0.1 us per call to the Python figure)
            py = b == "python"
            t1, c1, _, n1, e1 = _run(table, params, args.end_time, backend=b, shadows=1, count_all=py)
            tn, cn, _, nn, en = _run(table, params, args.end_time, backend=b, shadows=1 + SHADOWS,
                                     count_all=py)
            extra = (cn - c1) if py else (en - e1)
            marginal_runs[b].append((tn - t1) / extra * 1e6)
            newton_sh[b] = (n1, nn)
        t_lin.append(_run(table, params, args.end_time, linear_stiffness=k_lin)[0])
    car = {b: round(_four_wheelsets(table, params, args.car_end_time, b), 2) for b in backends} \
        if args.car_end_time > 0 else {}
    plan = {"python": (args.twin_end_time, (1,))}
    if compiled_available():
        plan = {"compiled": (args.end_time, (1, 4)), **plan}
    vehicle = _vehicle_backends_marginal(table, params, args.repeats, plan)
    if compiled_available():
        if args.car_end_time > 0:
            vehicle["four_wheelset_proxy_run_wall_s"] = round(
                _four_wheelsets(table, params, args.car_end_time, "compiled", "vehicle"), 2)
    # per repeat from a pair of adjacent runs, then the median
    marginal = {b: statistics.median(v) for b, v in marginal_runs.items() if v}
    per_call = {b: (statistics.median(t_uf[b]) - statistics.median(t_lin)) / calls * 1e6 for b in backends}
    # the 8-wheel car: 4 wheelsets, 110 s at h = 1 ms, the calls per step of this model
    car_contact_s = {b: per_call[b] * 1e-6 * 4 * 110_000 * calls / steps for b in backends}
    hinge = statistics.median(_symbolic_hinge_cost() for _ in range(args.repeats))
    from symbolic_contact_prototype import measure_symbolic_law
    sym = measure_symbolic_law(table, params, end_time=1.0)

    out = {
        "machine": _machine(),
        "date": time.strftime("%Y-%m-%d"),
        "table_build_s": round(build_s, 3), "table_points": int(table.u.size),
        "backends": list(backends),
        "pure_contact_us_per_call": {b: round(v, 3) for b, v in pure.items()},
        "exudyn_contact_us_per_evaluation_marginal": {b: round(v, 3) for b, v in marginal.items()},
        "marginal_shadow_elements": SHADOWS,
        "marginal_all_repeats_us": {b: [round(x, 3) for x in v] for b, v in marginal_runs.items() if v},
        "shadow_runs_newton_iterations_per_step": {b: [round(n / steps, 4) for n in v]
                                                   for b, v in newton_sh.items()},
        "exudyn_contact_us_per_call_share_of_run": {b: round(v, 3) for b, v in per_call.items()},
        "car_4_wheelsets_110s_contact_s": {b: round(v, 2) for b, v in car_contact_s.items()},
        "four_wheelset_proxy_run": {"end_time_s": args.car_end_time, "wall_s": car},
        "vehicle_element": vehicle,
        "uf_calls": calls, "steps": steps, "uf_calls_per_step": round(calls / steps, 3),
        "newton_iterations_per_step": round(newton / steps, 3),
        "test_model_run_s": {"end_time_s": args.end_time, "step_s": 1e-3,
                             "median_wall_s": {b: round(statistics.median(v), 3) for b, v in t_uf.items()},
                             "all_wall_s": {b: [round(t, 3) for t in v] for b, v in t_uf.items()}},
        "same_model_linear_connector_wall_s": round(statistics.median(t_lin), 3),
        "symbolic_hinge_prototype_us_per_call": {"breakpoints": 48, "columns": 4, "wheels": 2,
                                                 "us_per_call": round(hinge, 2)},
        "symbolic_expanded_law": {"slowdown_vs_python_uf": round(sym["symbolic"] / sym["python"], 1),
                                              "wall_s_1s_static_python": round(sym["python"], 3),
                                              "wall_s_1s_static_symbolic": round(sym["symbolic"], 3),
                                              "final_z_python": sym["python_final_z"],
                                              "final_z_symbolic": sym["symbolic_final_z"]},
        "target_us_per_wheelset_evaluation": 5.0,
    }
    print(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
