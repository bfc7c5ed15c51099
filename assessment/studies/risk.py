"""Risk of a line under a site wind climate: how often the crosswind exceeds the vehicle's CWC.

Inputs: the CWC of a finished run (its ``cwc.csv``: u_cr over train speed at one a_q, interpolated
linearly between the computed speeds, never extrapolated) and a wind climate file
(:class:`WindClimate`): per direction sector s the probability p_s that the wind comes from it and the
Weibull scale c_s and shape k_s of the mean wind speed U at the reference height, the bearing of the
line and its running speeds (segments of a length and a speed, or one speed).

For a segment running at v, with u_cr(v) the critical wind speed of the run at its wind angle beta_run,
the probability that the mean wind's component normal to the track exceeds the normal component of the
critical wind is

    P(v) = sum_s p_s exp(-(u_cr(v) sin(beta_run) / (c_s' |sin(theta_s - line)|))^k_s)        (R1)

with c_s' the scale converted from the reference height to the height the CWC's wind speed refers to
(logarithmic profile) and theta_s the direction the sector's wind comes from. |sin| makes both sides of
the track count (the vehicle is taken as symmetric: the CWC of one wind side holds for the other). The
assumption behind (R1), that the normal component governs, and when it is conservative, are discussed in
docs/studies.md. P is the fraction of the climate's averaging periods (e.g. hours) in which a train at
speed v would meet a crosswind above its CWC: a passage, shorter than one averaging period, meets one
wind state, so P is also the probability per passage.

With ``method="wind-angle"`` the CWC over the wind angle of a worst-angle study replaces the
normal-component rule (docs/studies.md, "The wind-angle method"): for each running direction the wind
of sector s meets the train at the angle beta_s between the direction of travel and the direction the wind
comes from, and

    P_d(v) = sum_s p_s exp(-(u_cr(v, beta_s) / c_s')^k_s)                                    (R2)

with u_cr(v, beta) interpolated linearly in v and beta on the study's grid; P is the larger of the two
running directions.

Over the segments of one passage the wind state is one and the same (one site climate, one bearing),
so the passage exceeds somewhere when the worst segment does: P_line = max_i P_i (the "correlated"
combination). ``1 - prod(1 - P_i)`` (independent segments) is reported beside it as an upper estimate
for a line long enough that its segments see different winds.
"""
from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from wind.records import FieldError, InputError, load_record, spec

HOURS_PER_YEAR = 8766.0
"""365.25 days of 24 h."""
PROBABILITY_SUM_TOLERANCE = 1e-6
"""|sum of the sector probabilities - 1| accepted (rounding of the probabilities in a file)."""


@dataclass(frozen=True)
class Sector:
    """One direction sector of the wind climate."""

    direction_deg: float = spec("deg", "direction the wind comes from (bearing, clockwise from north), "
                                "sector centre", min=0.0, max_exclusive=360.0)
    probability: float = spec("-", "probability that the wind comes from this sector", min=0.0, max=1.0)
    weibull_scale_ms: float = spec("m/s", "Weibull scale c of the mean wind speed at reference_height_m",
                                   min_exclusive=0.0, max=100.0)
    weibull_shape: float = spec("-", "Weibull shape k", min_exclusive=0.0, max=20.0)


@dataclass(frozen=True)
class Segment:
    """A stretch of the line run at one speed."""

    length_km: float = spec("km", "length", min_exclusive=0.0, max=10000.0)
    speed_kmh: float = spec("km/h", "running speed", min_exclusive=0.0, max=600.0)
    name: str = spec("-", "label", "")


@dataclass(frozen=True)
class WindClimate:
    """A site wind climate and the line it applies to (a ``--climate`` file, docs/studies.md)."""

    name: str = spec("-", "climate name")
    source: str = spec("-", "where the numbers come from (record, fit, period)")
    illustrative: bool = spec("-", "true when the numbers describe no real site")
    reference_height_m: float = spec("m", "height of the Weibull parameters above ground", min_exclusive=0.0,
                                     max=500.0)
    cwc_height_m: float = spec("m", "height the CWC's wind speed refers to", min_exclusive=0.0, max=500.0)
    roughness_length_m: float = spec("m", "z0 of the logarithmic profile converting the Weibull scales "
                                     "between the two heights", min_exclusive=0.0, max=5.0)
    line_bearing_deg: float = spec("deg", "direction of the track (bearing; 60 and 240 are the same line)",
                                   min=0.0, max_exclusive=360.0)
    sectors: tuple[Sector, ...] = spec("-", "direction sectors", min_length=1, max_length=360)
    segments: tuple[Segment, ...] | None = spec("-", "the line's segments (or give running_speed_kmh)", None,
                                                min_length=1, max_length=10000)
    running_speed_kmh: float | None = spec("km/h", "one running speed for the whole line (instead of "
                                           "segments)", None, min_exclusive=0.0, max=600.0)
    description: str = spec("-", "free text", "")

    def __post_init__(self):
        total = sum(s.probability for s in self.sectors)
        if abs(total - 1.0) > PROBABILITY_SUM_TOLERANCE:
            raise FieldError("sectors", f"the sector probabilities sum to {total:.6g}; expected 1 (within "
                             f"{PROBABILITY_SUM_TOLERANCE})")
        directions = [s.direction_deg for s in self.sectors]
        if len(set(directions)) != len(directions):
            raise FieldError("sectors", "two sectors have the same direction_deg")
        if (self.segments is None) == (self.running_speed_kmh is None):
            raise FieldError("segments", "give either segments or running_speed_kmh (exactly one of them)")
        for key, height in (("cwc_height_m", self.cwc_height_m), ("reference_height_m", self.reference_height_m)):
            if height <= self.roughness_length_m:
                raise FieldError(key, f"{height} m lies within the roughness length {self.roughness_length_m} m")

    @property
    def line_segments(self) -> tuple[Segment, ...]:
        """The segments (one of unit length for a single running speed)."""
        if self.segments is not None:
            return self.segments
        return (Segment(length_km=1.0, speed_kmh=self.running_speed_kmh, name="line"),)

    @property
    def height_factor(self) -> float:
        """c' / c: the logarithmic profile from reference_height_m to cwc_height_m."""
        z0 = self.roughness_length_m
        return math.log(self.cwc_height_m / z0) / math.log(self.reference_height_m / z0)


def load_climate(path: str | Path) -> WindClimate:
    """Read a climate file strictly (errors name the file and the key path)."""
    return load_record(WindClimate, path)


def crosswind_factors(climate: WindClimate) -> np.ndarray:
    """|sin(theta_s - line)| per sector: the share of the sector's wind normal to the track."""
    theta = np.radians([s.direction_deg for s in climate.sectors])
    return np.abs(np.sin(theta - math.radians(climate.line_bearing_deg)))


def exceedance_probability(climate: WindClimate, critical_normal_ms: float) -> tuple[float, np.ndarray]:
    """(R1): P(normal component of the mean wind > critical_normal_ms), and each sector's share of it.

    Parameters
    ----------
    climate : WindClimate
    critical_normal_ms : float
        u_cr sin(beta_run): the normal component of the critical wind [m/s], > 0.
    """
    factor = crosswind_factors(climate)
    scale = np.array([s.weibull_scale_ms for s in climate.sectors]) * climate.height_factor
    shape = np.array([s.weibull_shape for s in climate.sectors])
    p = np.array([s.probability for s in climate.sectors])
    normal_scale = scale * factor
    with np.errstate(divide="ignore"):
        ratio = np.where(normal_scale > 0, critical_normal_ms / np.where(normal_scale > 0, normal_scale, 1.0), np.inf)
    share = p * np.exp(-ratio ** shape)
    return float(share.sum()), share


@dataclass(frozen=True)
class CriticalCurve:
    """u_cr over train speed of one a_q of a run (the ok points)."""

    train_speed_kmh: np.ndarray
    critical_wind_speed_ms: np.ndarray
    a_q_ms2: float
    wind_angle_deg: float
    file: str
    wind_speed_definition: str = ""

    def at(self, speed_kmh: float, where: str) -> float:
        """u_cr at a train speed (linear interpolation; outside the computed range an input error)."""
        v = self.train_speed_kmh
        if not v[0] - 1e-9 <= speed_kmh <= v[-1] + 1e-9:
            raise InputError(f"running speed {speed_kmh:g} km/h lies outside the CWC's valid train speeds "
                             f"{v[0]:g}-{v[-1]:g} km/h (a_q = {self.a_q_ms2:g}); the risk is not extrapolated",
                             *where)
        return float(np.interp(speed_kmh, v, self.critical_wind_speed_ms))


def read_critical_curve(results_dir: str | Path, a_q_ms2: float) -> CriticalCurve:
    """The CWC of a finished run (``cwc.csv``) at one a_q.

    Raises
    ------
    wind.records.InputError
        No complete run there, no such a_q, fewer than two valid points, or several wind angles.
    """
    folder = Path(results_dir)
    run_file, csv_file = folder / "run.json", folder / "cwc.csv"
    try:
        run = json.loads(run_file.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError("no run.json: not the folder of a run of this tool", folder) from None
    except (OSError, ValueError) as err:
        raise InputError(f"cannot read run.json: {err}", run_file) from None
    if not isinstance(run, dict) or run.get("complete") is not True:
        raise InputError("the run is not complete (finish it with --resume)", run_file, "complete")
    try:
        with csv_file.open(newline="", encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
    except OSError as err:
        raise InputError(f"cannot read cwc.csv: {err}", csv_file) from None
    try:
        values = [(float(r["a_q_ms2"]), float(r["train_speed_kmh"]), float(r["wind_angle_deg"]),
                   float(r["critical_wind_speed_ms"] or "nan"), r["status"]) for r in rows]
    except (KeyError, ValueError, TypeError) as err:
        raise InputError(f"not a CWC table of this tool ({type(err).__name__}: {err})", csv_file) from None
    a_qs = sorted({a for a, *_ in values})
    mine = [(v, beta, u) for a, v, beta, u, status in values
            if abs(a - a_q_ms2) <= 1e-9 and status == "ok" and math.isfinite(u)]
    if not any(abs(a - a_q_ms2) <= 1e-9 for a in a_qs):
        raise InputError(f"the run has no points at a_q = {a_q_ms2:g} m/s^2 (it has {a_qs}); choose one with --aq",
                         csv_file, "a_q_ms2")
    if len(mine) < 2:
        raise InputError(f"fewer than two valid points at a_q = {a_q_ms2:g} m/s^2: no curve to interpolate",
                         csv_file, "critical_wind_speed_ms")
    angles = {beta for _, beta, _ in mine}
    if len(angles) != 1:
        raise InputError(f"points at several wind angles {sorted(angles)}; the risk needs the CWC of one",
                         csv_file, "wind_angle_deg")
    mine.sort()
    definition = next((r.get("wind_speed_definition") or "" for r in rows), "")
    return CriticalCurve(np.array([m[0] for m in mine]), np.array([m[2] for m in mine]), float(a_q_ms2),
                         angles.pop(), str(csv_file), definition)


@dataclass(frozen=True)
class AngleGrid:
    """u_cr over (train speed, wind angle) at one a_q, from a worst-angle study's worst_angle_grid.csv.

    NaN grid values (the limit not reached below the search's upper end) are stored as that upper end, a
    lower bound of u_cr: the risk they give is an upper bound.
    """

    train_speed_kmh: np.ndarray     # (n_speeds,)
    wind_angle_deg: np.ndarray      # (n_angles,)
    critical_wind_speed_ms: np.ndarray   # (n_speeds, n_angles)
    a_q_ms2: float
    file: str

    def at(self, speed_kmh: float, beta_deg: float, where: tuple) -> float:
        """u_cr at (v, beta): linear in both; beta outside the grid's angles takes the smallest u_cr of the
        grid at that speed (conservative when u_cr rises away from its minimum, which the study's range is
        chosen to contain)."""
        v = self.train_speed_kmh
        if not v[0] - 1e-9 <= speed_kmh <= v[-1] + 1e-9:
            raise InputError(f"running speed {speed_kmh:g} km/h lies outside the worst-angle study's train speeds "
                             f"{v[0]:g}-{v[-1]:g} km/h (a_q = {self.a_q_ms2:g}); the risk is not extrapolated",
                             *where)
        row = np.array([np.interp(speed_kmh, v, self.critical_wind_speed_ms[:, j])
                        for j in range(len(self.wind_angle_deg))])
        b = self.wind_angle_deg
        if b[0] - 1e-9 <= beta_deg <= b[-1] + 1e-9:
            return float(np.interp(beta_deg, b, row))
        return float(row.min())

    def curve(self) -> CriticalCurve:
        """u_cr over train speed at 90 degrees (or the smallest over the angles when 90 is not on the grid)."""
        b = self.wind_angle_deg
        hit = np.flatnonzero(np.abs(b - 90.0) < 1e-9)
        u = self.critical_wind_speed_ms[:, hit[0]] if hit.size else self.critical_wind_speed_ms.min(axis=1)
        return CriticalCurve(self.train_speed_kmh, u, self.a_q_ms2, 90.0, self.file, "steady wind speed")


def read_angle_grid(results_dir: str | Path, a_q_ms2: float) -> AngleGrid:
    """The u_cr grid of a worst-angle study (``run_cwc.py worst-angle --out DIR``) at one a_q."""
    csv_file = Path(results_dir) / "worst_angle_grid.csv"
    try:
        with csv_file.open(newline="", encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
        values = [(float(r["a_q_ms2"]), float(r["train_speed_kmh"]), float(r["wind_angle_deg"]),
                   float(r["critical_wind_speed_ms"]), float(r["search_max_wind_speed_ms"])) for r in rows]
    except FileNotFoundError:
        raise InputError("no worst_angle_grid.csv: not the folder of a worst-angle study (run_cwc.py worst-angle)",
                         Path(results_dir)) from None
    except (OSError, KeyError, ValueError, TypeError) as err:
        raise InputError(f"not a worst-angle grid of this tool ({type(err).__name__}: {err})", csv_file) from None
    mine = [x for x in values if abs(x[0] - a_q_ms2) <= 1e-9]
    if not mine:
        raise InputError(f"the study has no points at a_q = {a_q_ms2:g} m/s^2 (it has "
                         f"{sorted({x[0] for x in values})}); choose one with --aq", csv_file, "a_q_ms2")
    speeds = sorted({x[1] for x in mine})
    angles = sorted({x[2] for x in mine})
    table = {(x[1], x[2]): (x[3] if math.isfinite(x[3]) else x[4]) for x in mine}
    if len(speeds) < 2 or len(table) != len(speeds) * len(angles) or not all(
            math.isfinite(u) for u in table.values()):
        raise InputError("the grid needs at least two train speeds, the same angles at every speed and an upper "
                         "end of the search where u_cr was not reached", csv_file, "critical_wind_speed_ms")
    u = np.array([[table[(v, b)] for b in angles] for v in speeds])
    return AngleGrid(np.array(speeds), np.array(angles), u, float(a_q_ms2), str(csv_file))


def travel_angles(climate: WindClimate, travel_bearing_deg: float) -> np.ndarray:
    """beta_s in [0, 180]: the angle between the direction of travel and the direction each sector's wind
    comes from (0: head wind; 90: normal; the two sides alike)."""
    delta = (np.array([s.direction_deg for s in climate.sectors]) - travel_bearing_deg) % 360.0
    return np.where(delta > 180.0, 360.0 - delta, delta)


def exceedance_by_angle(climate: WindClimate, grid: AngleGrid, speed_kmh: float, travel_bearing_deg: float,
                        where: tuple) -> tuple[float, np.ndarray]:
    """(R2) for one running direction: P and each sector's share."""
    scale = np.array([s.weibull_scale_ms for s in climate.sectors]) * climate.height_factor
    shape = np.array([s.weibull_shape for s in climate.sectors])
    p = np.array([s.probability for s in climate.sectors])
    u = np.array([grid.at(speed_kmh, b, where) for b in travel_angles(climate, travel_bearing_deg)])
    share = p * np.exp(-(u / scale) ** shape)
    return float(share.sum()), share


@dataclass(frozen=True)
class SegmentRisk:
    """The risk of one segment."""

    name: str
    length_km: float
    speed_kmh: float
    critical_wind_speed_ms: float
    probability: float
    sector_shares: tuple

    @property
    def hours_per_year(self) -> float:
        """Expected hours per year in which a train at this speed would meet a crosswind above its CWC."""
        return self.probability * HOURS_PER_YEAR


@dataclass(frozen=True)
class RiskResult:
    """Per segment and for the line (see the module docstring for the two combinations)."""

    segments: tuple
    line_correlated: float
    line_independent: float
    curve: CriticalCurve
    climate: WindClimate
    climate_file: str
    method: str = "normal-component"


def line_risk(curve: CriticalCurve | AngleGrid, climate: WindClimate, climate_file: str = "") -> RiskResult:
    """Apply (R1) (a CWC) or (R2) (an angle grid: the worse running direction) to every segment and
    combine them."""
    grid = curve if isinstance(curve, AngleGrid) else None
    if grid is not None:
        curve = grid.curve()
    sin_beta = math.sin(math.radians(curve.wind_angle_deg))
    out = []
    for i, seg in enumerate(climate.line_segments):
        where = (climate_file, f"segments[{i}].speed_kmh" if climate.segments is not None else "running_speed_kmh")
        if grid is None:
            u_cr = curve.at(seg.speed_kmh, where)
            p, share = exceedance_probability(climate, u_cr * sin_beta)
        else:
            u_cr = float(np.interp(seg.speed_kmh, curve.train_speed_kmh, curve.critical_wind_speed_ms))
            p, share = max((exceedance_by_angle(climate, grid, seg.speed_kmh, climate.line_bearing_deg + d, where)
                            for d in (0.0, 180.0)), key=lambda x: x[0])
        out.append(SegmentRisk(seg.name or f"segment {i + 1}", seg.length_km, seg.speed_kmh, u_cr, p,
                               tuple(float(s) for s in share)))
    probabilities = np.array([s.probability for s in out])
    return RiskResult(tuple(out), float(probabilities.max()), float(-np.expm1(np.log1p(-probabilities).sum())), curve,
                      climate, str(climate_file), "normal-component" if grid is None else "wind-angle")


ASSUMPTIONS = (
    "P per segment = sum over sectors p_s exp(-(u_cr(v) sin(beta_run) / (c_s' |sin(theta_s - line)|))^k_s): "
    "the mean wind's component normal to the track is compared with the normal component of the critical "
    "wind of the run's wind angle beta_run (docs/studies.md says when this is conservative)",
    "both sides of the track count alike (|sin|): the CWC of the run's wind side holds for the other",
    "each sector's wind comes from its centre direction",
    "Weibull scales converted from reference_height_m to cwc_height_m by the logarithmic profile of "
    "roughness_length_m; shapes unchanged",
    "one wind state per passage (a passage is shorter than the climate's averaging period): P is the "
    "probability per passage and the fraction of averaging periods; line (correlated) = the worst segment",
    "u_cr interpolated linearly over train speed between the run's valid points, never extrapolated",
    "the climate's wind speeds must have the definition of the CWC's wind speed (a steady-wind CWC against "
    "mean wind speeds; a gust CWC against gust speeds)",
)


ANGLE_ASSUMPTIONS = (
    "P per segment and running direction = sum over sectors p_s exp(-(u_cr(v, beta_s) / c_s')^k_s), beta_s the "
    "angle between the direction of travel and the direction the sector's wind comes from; the worse of the two "
    "running directions is reported",
    "u_cr(v, beta) interpolated linearly on the worst-angle study's grid; angles outside the grid take the "
    "smallest u_cr of the grid at that speed; u_cr not reached below the search's upper end is taken as that end",
) + ASSUMPTIONS[1:]


def write_risk(out: str | Path, result: RiskResult, plot: bool = True) -> list[Path]:
    """risk.csv, risk.json and risk.png in ``out``; returns the files written."""
    from assessment.io.outputs import save_figure, write_text_atomic
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    label = "ILLUSTRATIVE climate - not a site assessment" if result.climate.illustrative else ""
    lines = ["segment,length_km,speed_kmh,critical_wind_speed_ms,probability_per_passage,hours_per_year,"
             "climate_illustrative"]
    for s in result.segments:
        lines.append(f"{_csv_text(s.name)},{s.length_km:g},{s.speed_kmh:g},{s.critical_wind_speed_ms:.6g},"
                     f"{s.probability:.6e},{s.hours_per_year:.6g},{str(result.climate.illustrative).lower()}")
    for name, p in (("line (correlated: worst segment)", result.line_correlated),
                    ("line (independent segments)", result.line_independent)):
        lines.append(f"{_csv_text(name)},{sum(s.length_km for s in result.segments):g},,,{p:.6e},"
                     f"{p * HOURS_PER_YEAR:.6g},{str(result.climate.illustrative).lower()}")
    files = [out / "risk.csv", out / "risk.json"]
    write_text_atomic(files[0], "\n".join(lines) + "\n")
    c = result.climate
    record = {
        "tool": "crosswind-cwc", "study": "risk", "note": label,
        "climate": {"file": result.climate_file, "name": c.name, "source": c.source, "illustrative": c.illustrative,
                    "line_bearing_deg": c.line_bearing_deg, "height_factor": c.height_factor},
        "cwc": {"file": result.curve.file, "a_q_ms2": result.curve.a_q_ms2,
                "wind_angle_deg": result.curve.wind_angle_deg,
                "wind_speed_definition": result.curve.wind_speed_definition},
        "method": result.method,
        "assumptions": list(ASSUMPTIONS if result.method == "normal-component" else ANGLE_ASSUMPTIONS),
        "segments": [{"name": s.name, "length_km": s.length_km, "speed_kmh": s.speed_kmh,
                      "critical_wind_speed_ms": s.critical_wind_speed_ms, "probability_per_passage": s.probability,
                      "hours_per_year": s.hours_per_year,
                      "sector_shares": dict(zip((f"{x.direction_deg:g}" for x in c.sectors), s.sector_shares,
                                                strict=True))} for s in result.segments],
        "line": {"probability_correlated": result.line_correlated,
                 "probability_independent": result.line_independent,
                 "hours_per_year_correlated": result.line_correlated * HOURS_PER_YEAR},
    }
    write_text_atomic(files[1], json.dumps(record, indent=2) + "\n")
    if plot:
        from assessment.plots.studies import plot_risk
        files.append(out / "risk.png")
        save_figure(plot_risk(result, label), files[-1])
    return files


def _csv_text(text: str) -> str:
    return '"' + text.replace('"', '""') + '"' if any(ch in text for ch in ',"\n') else text
