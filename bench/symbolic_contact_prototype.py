"""Benchmark prototype (not used by the product): the contact law as an Exudyn symbolic function.

Measured alternative to the Python user function (see docs/contact.md, performance). Exudyn 1.13
symbolic expressions are trees without common-subexpression reuse: every reference to an
intermediate (the normal force in the creep saturation, the saturation factor in all six load
components) re-evaluates its whole subtree, so this law costs far more per call than the Python law
(docs/benchmarks.md, "Wheel-rail contact element").

The law written once for Python floats and for Exudyn symbolic expressions:

The table lookup (a computed index) cannot be recorded symbolically, so this form evaluates each
wheel from a *local expansion* of the table about a point u0 of the right-wheel-view lateral
displacement: quadratic in (u - u0) for the gap and the contact angle, linear for radius, arm and
rigid roll, constant Hertz and creep coefficients. The expansion is refreshed outside the Newton
iteration (once per time step at most, only when u has moved by more than a tolerance), see
:class:`Expansion`. The law itself (normal force of eq. (9) with damping, creepages, Kalker/SHE
creep forces, resultants) is the same as in :func:`vehicles.wheel_rail.fast.make_evaluator`.

``ops`` supplies sin, cos, exp, sqrt, pow, max and ite (if-then-else): :data:`PYTHON_OPS` here,
the exudyn.symbolic functions in :mod:`vehicles.wheel_rail.element`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from types import SimpleNamespace

from vehicles.wheel_rail.fast import ElementParameters
from vehicles.wheel_rail.tables import ContactTable

EXPANSION_NAMES = ("u0", "g0", "g1", "g2", "a0", "a1", "a2", "r0", "r1", "b0", "b1", "p0", "p1",
                   "ch", "k11", "k22")

PYTHON_OPS = SimpleNamespace(sin=math.sin, cos=math.cos, exp=math.exp, sqrt=math.sqrt,
                             pow=lambda x, y: x ** y, max=max,
                             ite=lambda cond, a, b: a if cond else b)


def expand(table: ContactTable, u0: float, half_width: float = 20e-6) -> dict:
    """Local expansion of the right-wheel table about u0 (three-point fit, piecewise-linear data).

    Parameters
    ----------
    table : ContactTable
        Contact table.
    u0 : float
        Expansion point, clamped to the table range [m].
    half_width : float
        Half distance of the fit points (one table interval) [m].

    Returns
    -------
    dict
        Coefficients named as in :data:`EXPANSION_NAMES`.
    """
    lo, hi = float(table.u[0]) + half_width, float(table.u[-1]) - half_width
    u0 = min(max(u0, lo), hi)
    m, c, p = table.evaluate(u0 - half_width), table.evaluate(u0), table.evaluate(u0 + half_width)
    w = half_width

    def d1(k):
        return (p[k] - m[k]) / (2.0 * w)

    def d2(k):
        return (p[k] - 2.0 * c[k] + m[k]) / (2.0 * w * w)

    return {"u0": u0, "g0": c["gap"], "g1": d1("gap"), "g2": d2("gap"),
            "a0": c["angle"], "a1": d1("angle"), "a2": d2("angle"),
            "r0": c["radius"], "r1": d1("radius"), "b0": c["arm"], "b1": d1("arm"),
            "p0": c["roll"], "p1": d1("roll"), "ch": c["c_h"], "k11": c["k11"], "k22": c["k22"]}


@dataclass(frozen=True)
class LawConstants:
    """Scalar constants of the law (frozen into a symbolic recording)."""

    r_c: float
    delta0: float
    damping: float
    friction: float
    inv_speed: float
    long_on: float

    @classmethod
    def of(cls, table: ContactTable, params: ElementParameters) -> "LawConstants":
        return cls(table.evaluate(0.0)["radius"], params.delta0, params.damping, params.friction,
                   1.0 / params.speed_ms, 0.0 if params.wheels == "irw" else 1.0)


def wheelset_law(ops, k: LawConstants, coeffs, disp, rot, vel, angvel):
    """Force and moment of both wheels on the wheelset (track frame, about the wheelset centre).

    Parameters
    ----------
    ops : namespace
        Math functions (Python or symbolic).
    k : LawConstants
        Scalar constants.
    coeffs : sequence of two mappings
        Expansion coefficients of the right and the left wheel (right-wheel view), Python floats
        or symbolic variables.
    disp, rot, vel, angvel : sequence
        Relative displacement, rotation, velocity, angular velocity (track frame, x forward,
        y left, z up) [m, rad, m/s, rad/s].

    Returns
    -------
    list
        The 12 outputs of :data:`vehicles.wheel_rail.fast.OUTPUTS`: [fx, fy, fz, mx, my, mz]
        [N, N m], [n_right, n_left], [q_right, q_left], [y_right, y_left] [N].

    Notes
    -----
    Same formulas as :func:`vehicles.wheel_rail.fast.make_evaluator` with the columns replaced by
    their local expansions: gap = g0 + g1 d + g2 d^2, angle = a0 + a1 d + a2 d^2, radius, arm and
    roll linear in d = u - u0.
    """
    yc, ydc, zr, zd = -disp[1], -vel[1], disp[2], vel[2]
    phi, phid, psi, psid, omy = rot[0], angvel[0], rot[2], angvel[2], angvel[1]
    cpsi, spsi = ops.cos(psi), ops.sin(psi)
    d0 = k.delta0
    a_fac, b_fac = math.exp(0.75) * d0 ** 1.5, 0.75 / (d0 * d0)
    out = [0.0] * 12
    for j, side in enumerate((1.0, -1.0)):
        c = coeffs[j]
        du = side * yc - c["u0"]
        gap = c["g0"] + du * (c["g1"] + du * c["g2"])
        gam = c["a0"] + du * (c["a1"] + du * c["a2"])
        r = c["r0"] + du * c["r1"]
        arm = c["b0"] + du * c["b1"]
        dphi = side * phi - (c["p0"] + du * c["p1"])
        cg, sg = ops.cos(gam), ops.sin(gam)
        sarm = side * arm
        vz = zd - sarm * phid
        delta = (gap - zr + (arm - r * sg / cg) * dphi) * cg
        fn = ops.ite(delta < d0, c["ch"] * a_fac * ops.exp(-b_fac * (delta - 2.0 * d0) * (delta - 2.0 * d0)),
                     c["ch"] * ops.pow(ops.max(delta, d0), 1.5))
        n = fn * ops.max(1.0 + k.damping * (sg * side * (ydc - r * phid) - cg * vz), 0.0)
        rr = r / k.r_c
        xi_x = k.long_on * (1.0 - rr * cpsi + sarm * psid * k.inv_speed - r * omy * k.inv_speed)
        xi_t = ((ydc - r * phid) * k.inv_speed + rr * spsi) * cg + side * sg * vz * k.inv_speed
        n23 = ops.pow(n, 2.0 / 3.0)
        fx, ft = -c["k11"] * n23 * xi_x, -c["k22"] * n23 * xi_t
        ratio = ops.sqrt(fx * fx + ft * ft) / (k.friction * n + 1e-9)
        eps = ops.ite(ratio < 3.0, 1.0 - ratio / 3.0 + ratio * ratio / 27.0, 1.0 / ops.max(ratio, 3.0))
        fx, ft = eps * fx, eps * ft
        fy = side * sg * n - cg * ft
        fz = cg * n + side * sg * ft
        out[0] = out[0] + fx
        out[1] = out[1] + fy
        out[2] = out[2] + fz
        out[3] = out[3] - sarm * fz + r * fy
        out[4] = out[4] - r * fx
        out[5] = out[5] + sarm * fx
        out[6 + j] = n
        out[8 + j] = fz
        out[10 + j] = fy
    return out


class Expansion:
    """Expansion state of one wheelset (both wheels) with its refresh rule.

    Parameters
    ----------
    table : ContactTable
        Contact table.
    tolerance : float
        Refresh a wheel's expansion when its u has moved further than this from u0 [m]. The
        three-point quadratic is exact to third order; with 5 um the gap error from the
        expansion stays well below 0.1 um except inside the regularised jumps.
    """

    def __init__(self, table: ContactTable, tolerance: float = 5e-6) -> None:
        self.table, self.tolerance = table, tolerance
        self.coeffs = [expand(table, 0.0), expand(table, 0.0)]
        self.refreshes = 0

    def update(self, lateral_y: float) -> list[int]:
        """Refresh for the wheelset lateral displacement (track frame y, to the left) [m].

        Returns the indices of the wheels (0 right, 1 left) whose coefficients changed.
        """
        changed = []
        for j, side in enumerate((1.0, -1.0)):
            u = -side * lateral_y
            if abs(u - self.coeffs[j]["u0"]) > self.tolerance:
                self.coeffs[j] = expand(self.table, u)
                changed.append(j)
        self.refreshes += len(changed)
        return changed


def make_expanded_evaluator(table: ContactTable, params: ElementParameters, expansion: Expansion):
    """Python-float version of the expanded law (reference for the symbolic one)."""
    k = LawConstants.of(table, params)

    def evaluate(disp, rot, vel, angvel):
        return wheelset_law(PYTHON_OPS, k, expansion.coeffs, disp, rot, vel, angvel)

    return evaluate


def measure_symbolic_law(table: ContactTable, params: ElementParameters, end_time: float = 2.0) -> dict:
    """Per-call cost of the expanded law as an Exudyn symbolic user function (static centred run).

    The one-wheelset test model is built with the Python element, whose user function is then
    replaced by the symbolic recording of :func:`wheelset_law` with the expansion fixed at u0 = 0
    (exact for the centred static case, so no refresh is needed). Returns wall times and calls.
    """
    import time

    import exudyn as exu
    from exudyn.advancedUtilities import CreateSymbolicUserFunction

    from vehicles import wheelset_test_model as model

    esym = exu.symbolic
    ops = SimpleNamespace(sin=esym.sin, cos=esym.cos, exp=esym.exp, sqrt=esym.sqrt, pow=esym.pow,
                          max=esym.max, ite=esym.IfThenElse)
    out = {}
    for variant in ("python", "symbolic"):
        sc = exu.SystemContainer()
        mbs = sc.AddSystem()
        h = model.build(mbs, table, params)
        keep = None
        if variant == "symbolic":
            coeffs = [expand(table, 0.0), expand(table, 0.0)]
            consts = LawConstants.of(table, params)

            def law(mbs_, t, itemNumber, displacement, rotation, velocity, angularVelocity,
                    stiffness, damping, rotJ0, rotJ1, offset, consts=consts, coeffs=coeffs):
                f = wheelset_law(ops, consts, coeffs, displacement, rotation, velocity, angularVelocity)
                return [-f[0], -f[1], -f[2], -f[3], -f[4], -f[5]]
            keep = CreateSymbolicUserFunction(mbs, law, "springForceTorqueUserFunction", h.contact.connector)
            mbs.SetObjectParameter(h.contact.connector, "springForceTorqueUserFunction", keep)
        mbs.Assemble()
        s = exu.SimulationSettings()
        s.timeIntegration.endTime, s.timeIntegration.numberOfSteps = end_time, int(end_time * 1000)
        s.timeIntegration.newton.relativeTolerance, s.timeIntegration.newton.absoluteTolerance = 1e-6, 1e-2
        s.solution.file.write = False
        s.timeIntegration.verboseMode = 0
        t0 = time.perf_counter()
        mbs.SolveDynamic(s)
        out[variant] = time.perf_counter() - t0
        q = mbs.GetNodeOutput(h.wheelset_node, exu.OutputVariableType.Coordinates)
        out[variant + "_final_z"] = float(q[2])
        del keep
        sc.Reset()
    return out
