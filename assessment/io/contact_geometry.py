"""The rigid wheel-rail contact geometry characteristic of a profile pair, as CSV and PNG
(``run_cwc.py contact-geometry``).

:func:`contact_geometry` is the library call; the command line only parses its options. Conventions
(y positive towards the right rail, roll and yaw of the vehicle frame) are those of docs/contact.md.
"""
from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np

from assessment.io.outputs import check_output_file, write_text_atomic
from vehicles.wheel_rail import geometry, profiles
from vehicles.wheel_rail.parameters import ContactSetup
from wind.records import InputError
from wind.units import m_to_mm, mm_to_m

COLUMNS = ("y_mm", "roll_rad", "delta_r_mm", "contact_angle_right_rad", "contact_angle_left_rad",
           "rolling_radius_right_mm", "rolling_radius_left_mm", "z_axle_mm",
           "y_contact_right_mm", "y_contact_left_mm")
MAX_POINTS = 20001
"""Most lateral displacements one call evaluates (a 20 um grid over +-20 cm)."""
MAX_LATERAL_MM = 100.0
"""Largest |y| of the wheelset [mm]: the flangeway clearance is some 5-10 mm, a wheel more than 100 mm
off the track centre is off its rail."""
MAX_ALPHA_MM = 10.0
"""Largest regularisation alpha [mm] (eq. (8) uses micrometres to tenths of a millimetre)."""
_SETUP_OPTIONS = {"track_gauge": "--gauge-mm", "flange_back_spacing": "--flange-back-mm",
                  "nominal_radius": "--radius-mm", "rail_inclination": "--rail-cant"}


def lateral_range_mm(text: str) -> np.ndarray:
    """``"START:STOP:STEP"`` (inclusive stop) or one value, in mm, for the ``--y-mm`` option.

    Values must be finite and within +-:data:`MAX_LATERAL_MM`; a range gives at most :data:`MAX_POINTS`.
    """
    shown = text if len(text) <= 60 else text[:57] + "..."
    parts = text.split(":")
    try:
        vals = [float(p) for p in parts]
    except ValueError:
        raise InputError(f"--y-mm {shown!r}: expected START:STOP:STEP in mm, e.g. -10:10:0.5") from None
    if not all(np.isfinite(vals)):
        raise InputError(f"--y-mm {shown!r}: expected finite numbers")
    if len(vals) not in (1, 3):
        raise InputError(f"--y-mm {shown!r}: expected one value or START:STOP:STEP in mm, e.g. -10:10:0.5")
    if any(abs(v) > MAX_LATERAL_MM for v in vals[:2]):
        raise InputError(f"--y-mm {shown!r}: expected lateral displacements within +-{MAX_LATERAL_MM:g} mm "
                         "(a wheelset further off the track centre is off its rails)")
    if len(vals) == 1:
        return np.array(vals)
    if vals[2] <= 0 or vals[1] < vals[0]:
        raise InputError(f"--y-mm {shown!r}: expected START:STOP:STEP with STOP >= START and STEP > 0")
    span = (vals[1] - vals[0]) / vals[2]
    if span > MAX_POINTS:
        raise InputError(f"--y-mm {shown!r}: more than {MAX_POINTS} points, at most {MAX_POINTS} allowed")
    n = int(np.floor(span + 1e-9)) + 1
    if n > MAX_POINTS:
        raise InputError(f"--y-mm {shown!r}: {n} points, at most {MAX_POINTS} allowed")
    return vals[0] + vals[2] * np.arange(n)


def _check_options(gauge_mm, flange_back_mm, radius_mm, rail_cant, alpha_mm) -> None:
    for option, value in (("--gauge-mm", gauge_mm), ("--flange-back-mm", flange_back_mm),
                          ("--radius-mm", radius_mm), ("--rail-cant", rail_cant), ("--alpha-mm", alpha_mm)):
        if isinstance(value, bool) or not isinstance(value, (int, float, np.floating)) or not np.isfinite(value):
            raise InputError(f"{option} {value!r}: expected a finite number")
    if not 0.0 <= alpha_mm <= MAX_ALPHA_MM:
        raise InputError(f"--alpha-mm {alpha_mm!r}: expected 0 <= alpha <= {MAX_ALPHA_MM:g} mm (0: the rigid "
                         "contact point)")


def _check_on_rails(pair, ch, y_mm) -> None:
    """Both wheels must touch their rail at every lateral displacement: a contact point outside the rail
    profile (or a non-finite result) means that the wheel misses the rail."""
    values = np.column_stack([ch.roll_rad, ch.z, ch.delta_r, ch.y_contact_right, ch.y_contact_left])
    lo, hi = pair.rail_y[0], pair.rail_y[-1]
    for i, y in enumerate(y_mm):
        on_right = lo < ch.y_contact_right[i] < hi
        on_left = lo < -ch.y_contact_left[i] < hi
        if not (np.isfinite(values[i]).all() and on_right and on_left):
            side = "right" if not on_right else "left"
            raise InputError(f"at y = {y:g} mm the {side} wheel does not reach its rail (no contact point on the "
                             "rail profile): check --y-mm, --gauge-mm, --flange-back-mm and the profiles")


def _load(path: Path | None, kind: str, gauge_side: str):
    if path is None:
        return profiles.s1002() if kind == "wheel" else profiles.uic60()
    try:
        prof = profiles.read_simpack(path, rail_gauge_side=gauge_side)
    except ValueError as exc:   # ProfileFormatError, or a Profile that its own checks refuse
        raise InputError(f"{exc}" if str(path) in str(exc) else f"{path}: {exc}") from None
    if prof.kind != kind:
        raise InputError(f"{path}: expected a {kind} profile (header type {1 if kind == 'wheel' else 0}), "
                         f"found a {prof.kind} profile")
    return prof


def contact_geometry(out: str | Path, y_mm, *, wheel: str | Path | None = None, rail: str | Path | None = None,
                     rail_gauge_side: str = "-y", gauge_mm: float = 1435.0,
                     flange_back_mm: float = 1360.0, radius_mm: float = 460.0, rail_cant: float = 0.025,
                     alpha_mm: float = 0.0, plot: bool = True) -> dict:
    """Compute the rigid contact geometry characteristic and write it as CSV (and PNG).

    Parameters
    ----------
    out : str or Path
        CSV file to write (a missing folder is created, as the main command creates its ``--out``); the PNG gets the
        same stem.
    y_mm : array_like
        Lateral wheelset displacements, positive towards the right rail [mm].
    wheel, rail : str or Path, optional
        SIMPACK profiles (.prw, .prr); default: the generated S1002 wheel and UIC 60 rail.
    rail_gauge_side : {"-y", "+y"}
        Side of the rail file's y axis that faces the track centre.
    gauge_mm, flange_back_mm, radius_mm : float
        Track gauge, flange-back spacing, nominal rolling radius [mm].
    rail_cant : float
        Rail inclination as a ratio (1:40 = 0.025); 0 for an already canted rail file [-].
    alpha_mm : float
        Regularisation alpha of eq. (8) for the reported contact point; 0 = rigid [mm].
    plot : bool
        Also write the PNG.

    Returns
    -------
    dict
        Summary: files, number of points, setup, profile sources, equivalent conicity at 3 mm.
    """
    out = Path(out)
    _check_options(gauge_mm, flange_back_mm, radius_mm, rail_cant, alpha_mm)
    try:
        setup = ContactSetup(track_gauge=mm_to_m(gauge_mm), flange_back_spacing=mm_to_m(flange_back_mm),
                             nominal_radius=mm_to_m(radius_mm), rail_inclination=rail_cant)
    except ValueError as exc:
        options = [o for f, o in _SETUP_OPTIONS.items() if f"ContactSetup.{f} " in str(exc)]
        raise InputError(f"{options[0] if options else 'setup option'} out of range: {exc}") from None
    y_mm = np.asarray(y_mm, dtype=float)
    if y_mm.ndim != 1 or y_mm.size == 0 or not np.isfinite(y_mm).all() or np.abs(y_mm).max() > MAX_LATERAL_MM:
        raise InputError(f"y_mm: expected finite lateral displacements within +-{MAX_LATERAL_MM:g} mm")
    check_output_file(out, also=() if not plot else (out.with_suffix(".png"),), create_folder=True)
    if plot and out.with_suffix(".png") == out:
        raise InputError(f"--out {str(out)!r}: the figure would overwrite the CSV (it takes the name with .png); "
                         "give the CSV another name or add --no-plot")
    pair = geometry.WheelRailPair(_load(wheel, "wheel", rail_gauge_side), _load(rail, "rail", rail_gauge_side), setup)
    try:
        with np.errstate(all="ignore"):
            ch = geometry.characteristic(pair, mm_to_m(y_mm), alpha=mm_to_m(alpha_mm))
    except (RuntimeError, ValueError) as exc:
        raise InputError(f"no rigid contact solution ({exc}); check gauge, flange-back spacing and profiles") from None
    _check_on_rails(pair, ch, y_mm)
    rows = np.column_stack([y_mm, ch.roll_rad, m_to_mm(ch.delta_r), ch.contact_angle_right_rad,
                            ch.contact_angle_left_rad, m_to_mm(ch.rolling_radius_right),
                            m_to_mm(ch.rolling_radius_left), m_to_mm(ch.z), m_to_mm(ch.y_contact_right),
                            m_to_mm(ch.y_contact_left)])
    text = io.StringIO(newline="")
    w = csv.writer(text)
    w.writerow(COLUMNS)
    w.writerows([[f"{v:.9g}" for v in row] for row in rows])
    out.parent.mkdir(parents=True, exist_ok=True)      # checked above; created once there is something to write
    write_text_atomic(out, text.getvalue())
    summary = {"csv": str(out), "points": int(y_mm.size), "setup": setup.as_dict(),
               "wheel": pair.wheel.source, "rail": pair.rail_profile.source}
    if y_mm.min() <= -3.0 and y_mm.max() >= 3.0:
        summary["equivalent_conicity_3mm"] = geometry.equivalent_conicity(ch.y, ch.delta_r, 3e-3)
    if plot:
        from assessment.io.outputs import save_figure
        from assessment.plots.contact import plot_contact_characteristic
        fig = plot_contact_characteristic(y_mm, m_to_mm(ch.delta_r), ch.contact_angle_right_rad,
                                          ch.contact_angle_left_rad,
                                          title=f"{pair.wheel.name} on {pair.rail_profile.name}")
        png = out.with_suffix(".png")
        save_figure(fig, png, dpi=120)
        summary["png"] = str(png)
    return summary
