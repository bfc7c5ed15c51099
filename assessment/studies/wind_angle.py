"""The worst wind angle: for each train speed, the wind angle beta_w with the lowest critical wind speed.

The CWC is normally computed at beta_w = 90 degrees (wind normal to the track). For a moving train the
along-track component of the wind adds to (wind from ahead, beta_w < 90) or subtracts from (from behind)
the train speed, so another angle can be more critical. For each (train speed, a_q) this module

1. evaluates u_cr on a grid of wind angles over the range (the figure's curve, and a safeguard against a
   second local minimum), then
2. refines the best grid angle by a bounded scalar search (``scipy.optimize.minimize_scalar``,
   method "bounded") between its two grid neighbours.

Every u_cr is a full critical-wind search of the scenario's model and path
(``assessment.search.evaluation.evaluate_point``), so each carries the search tolerance delta_u
(``search.wind_speed_tolerance_ms``). The bounded search stops at ``xatol`` in the angle; near the
minimum u_cr(beta) = u_min + u''/2 (beta - beta*)^2, so the search noise delta_u limits the angle to
about sqrt(2 delta_u / u'') and the minimum value to about delta_u (docs/studies.md gives the numbers).
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import minimize_scalar

from assessment.settings.wind_models import wind_model
from wind.records import InputError

DEFAULT_RANGE_DEG = (30.0, 150.0)
"""Default wind-angle range: every angle whose normal component is at least half the wind speed
(sin beta >= 0.5). Outside it u_cr grows roughly as 1/sin beta; on the default coach u_cr at the range
ends lies well above the minimum (tested), so the minimum is interior."""
DEFAULT_GRID_STEP_DEG = 10.0
REFERENCE_ANGLE_DEG = 90.0
"""Always on the grid when in the range: the CWC's usual angle, for comparison."""
DEFAULT_ANGLE_TOLERANCE_DEG = 0.25
"""xatol of the bounded search: below the angle resolution the search noise allows (docs/studies.md)."""


@dataclass(frozen=True)
class WorstAngle:
    """The worst wind angle of one (train speed, a_q)."""

    train_speed_kmh: float
    a_q_ms2: float
    wind_angle_deg: float
    critical_wind_speed_ms: float
    evaluations: int
    grid_deg: tuple
    grid_ms: tuple
    status: str = "ok"

    @property
    def normal_component_min_ms(self) -> float:
        """min over the evaluated angles of u_cr(beta) sin(beta): the smallest critical normal component
        (the conservative input of the risk study, docs/studies.md)."""
        values = [u * math.sin(math.radians(b)) for b, u in zip(self.grid_deg, self.grid_ms, strict=True)
                  if math.isfinite(u)]
        return min(values) if values else math.nan


def worst_angle(u_cr: Callable[[float], float], lo_deg: float, hi_deg: float,
                grid_step_deg: float = DEFAULT_GRID_STEP_DEG, xatol_deg: float = DEFAULT_ANGLE_TOLERANCE_DEG,
                include: tuple = ()) -> tuple[float, float, int, list, list]:
    """The angle in [lo, hi] with the lowest u_cr: grid, then a bounded search around the best grid angle.

    Parameters
    ----------
    u_cr : callable
        Critical wind speed [m/s] at a wind angle [deg]; NaN where no valid result (ignored).
    lo_deg, hi_deg : float
        Range of the wind angle [deg].
    grid_step_deg : float
        Largest spacing of the grid (the range is divided evenly).
    xatol_deg : float
        Angle tolerance of the bounded search [deg].
    include : tuple of float
        Angles added to the grid where they lie in the range (e.g. 90, the CWC's usual angle).

    Returns
    -------
    (angle_deg, u_cr_ms, evaluations, grid_deg, grid_ms)
        NaN angle and value when no grid point has a valid result.
    """
    n = max(2, int(math.ceil((hi_deg - lo_deg) / grid_step_deg - 1e-9)) + 1)
    grid = sorted(set(np.linspace(lo_deg, hi_deg, n).tolist()) | {float(x) for x in include if lo_deg <= x <= hi_deg})
    n = len(grid)
    seen = {}

    def f(beta):
        beta = float(beta)
        if beta not in seen:
            seen[beta] = float(u_cr(beta))
        return seen[beta]

    values = [f(b) for b in grid]
    finite = [i for i, v in enumerate(values) if math.isfinite(v)]
    if not finite:
        return math.nan, math.nan, len(seen), grid, values
    best = min(finite, key=lambda i: values[i])
    a, b = grid[max(best - 1, 0)], grid[min(best + 1, n - 1)]
    minimize_scalar(lambda x: f(x) if math.isfinite(f(x)) else math.inf, bounds=(a, b), method="bounded",
                    options={"xatol": xatol_deg})
    # the best evaluated angle is the answer (the search's last iterate need not be the best one)
    value, angle = min((v, k) for k, v in seen.items() if math.isfinite(v))
    return angle, value, len(seen), grid, values


def check_angle_coverage(vehicle, scenario, lo_deg: float, hi_deg: float, option: str = "--angles-deg") -> None:
    """The coefficient table must cover the yaw angles of every wind angle of the range (the yaw-coverage
    rule of ``assessment.io.inputs.check_yaw_coverage``, at the range's angles 1 degree apart and its ends)."""
    from assessment.io.inputs import check_yaw_coverage
    if not 0.0 <= lo_deg < hi_deg <= 180.0:
        raise InputError(f"expected a wind-angle range 0 <= lo < hi <= 180 deg, found {lo_deg:g}:{hi_deg:g}",
                         "command line", option)
    for beta in sorted(set(np.append(np.arange(lo_deg, hi_deg, 1.0), hi_deg))):
        try:
            check_yaw_coverage(vehicle, dataclasses.replace(scenario, wind_angle_deg=float(beta)))
        except InputError as err:
            raise InputError(f"{err.detail}; the wind-angle range {lo_deg:g}-{hi_deg:g} deg ({option}) needs it",
                             err.file, err.key_path) from None


def worst_angle_study(inputs, lo_deg: float = DEFAULT_RANGE_DEG[0], hi_deg: float = DEFAULT_RANGE_DEG[1],
                      grid_step_deg: float = DEFAULT_GRID_STEP_DEG,
                      xatol_deg: float = DEFAULT_ANGLE_TOLERANCE_DEG, progress=None) -> list[WorstAngle]:
    """The worst wind angle of every (train speed, a_q) of the inputs' scenario (steady wind)."""
    from assessment.search.evaluation import evaluate_point
    scenario, vehicle = inputs.scenario, inputs.vehicle
    if wind_model(scenario.wind_model).transient_only:
        raise InputError("the worst-angle study needs steady wind (wind_model: steady): every angle is a full "
                         "critical-wind search", inputs.scenario_file or "scenario", "wind_model")
    check_angle_coverage(vehicle, scenario, lo_deg, hi_deg)
    out = []
    for a_q in scenario.a_q_ms2:
        for speed in scenario.train_speeds_kmh:
            def u_cr(beta, speed=speed, a_q=a_q):
                p = evaluate_point(vehicle, dataclasses.replace(scenario, wind_angle_deg=beta), speed, a_q)
                return p.critical_wind_speed_ms if p.status == "ok" else math.nan
            angle, value, count, grid, values = worst_angle(u_cr, lo_deg, hi_deg, grid_step_deg, xatol_deg,
                                                            include=(REFERENCE_ANGLE_DEG,))
            out.append(WorstAngle(float(speed), float(a_q), angle, value, count, tuple(grid), tuple(values),
                                  "ok" if math.isfinite(value) else "failed"))
            if progress is not None:
                progress(out[-1])
    return out


def write_worst_angle(out: str | Path, results: list[WorstAngle], reference_deg: float, note: str = "",
                      plot: bool = True, max_wind_speed_ms: float = math.nan) -> list[Path]:
    """worst_angle.csv (one row per point), worst_angle_grid.csv (u_cr over the grid), worst_angle.png.

    ``max_wind_speed_ms`` (the search's upper end) is written beside every grid value: where u_cr is NaN
    the limit was not reached below it (``run_cwc.py risk --method wind-angle`` reads it so).
    """
    from assessment.io.outputs import save_figure, write_text_atomic
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    rows = ["train_speed_kmh,a_q_ms2,worst_wind_angle_deg,critical_wind_speed_ms,critical_wind_speed_at_"
            f"{reference_deg:g}deg_ms,normal_component_min_ms,evaluations,status"]
    grid_rows = ["train_speed_kmh,a_q_ms2,wind_angle_deg,critical_wind_speed_ms,search_max_wind_speed_ms"]
    for r in results:
        at_ref = _value_at(r, reference_deg)
        rows.append(f"{r.train_speed_kmh:g},{r.a_q_ms2:g},{r.wind_angle_deg:.3f},{r.critical_wind_speed_ms:.5f},"
                    f"{at_ref:.5f},{r.normal_component_min_ms:.5f},{r.evaluations},{r.status}")
        grid_rows += [f"{r.train_speed_kmh:g},{r.a_q_ms2:g},{b:.3f},{u:.5f},{max_wind_speed_ms:g}"
                      for b, u in zip(r.grid_deg, r.grid_ms, strict=True)]
    files = [out / "worst_angle.csv", out / "worst_angle_grid.csv"]
    write_text_atomic(files[0], "\n".join(rows) + "\n")
    write_text_atomic(files[1], "\n".join(grid_rows) + "\n")
    if plot:
        from assessment.plots.studies import plot_wind_angle
        first_aq = results[0].a_q_ms2 if results else 0.0
        mine = [r for r in results if r.a_q_ms2 == first_aq]
        curves = {r.train_speed_kmh: (r.grid_deg, r.grid_ms) for r in mine}
        best = {r.train_speed_kmh: (r.wind_angle_deg, r.critical_wind_speed_ms) for r in mine}
        files.append(out / "worst_angle.png")
        title = f"a_q = {first_aq:g} m/s²" + (f"; {note}" if note else "")
        save_figure(plot_wind_angle(curves, best, title), files[-1])
    return files


def _value_at(result: WorstAngle, beta: float) -> float:
    for b, u in zip(result.grid_deg, result.grid_ms, strict=True):
        if abs(b - beta) < 1e-9:
            return u
    return math.nan
