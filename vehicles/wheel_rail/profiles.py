"""Wheel and rail profiles: S1002 and UIC 60 (60E1) from their geometric definitions, SIMPACK reader.

Every profile is a :class:`Profile` in its own profile frame, SI units:

* ``y`` lateral [m], positive towards the *field side* (away from the track centre);
* ``z`` height [m], positive up.

Wheel profiles have their origin at the tread datum (nominal rolling circle), so ``z = -(r - r0)``
and the flange lies at negative ``y``. Rail profiles have the origin at the crown of the upright
rail; the inclination (cant) is applied by :func:`cant_rail`. SIMPACK files use z positive down;
the reader converts.
"""
from __future__ import annotations

import logging
import math
import os
import stat
from dataclasses import dataclass
from pathlib import Path

import numpy as np

log = logging.getLogger(__name__)

MM = 1e-3

# --- S1002 (EN 13715 / UIC 510-2) --------------------------------------------------------------
# Section bounds and polynomial / circle coefficients of the S1002 wheel profile, in mm, with the
# abscissa S along the axle (origin at the tread datum, positive towards the field side) and the
# ordinate F(S) = r(S) - r0 (positive = larger radius, towards the flange tip). Values as published
# in EN 13715 / UIC 510-2 and reproduced, e.g., in the DLR (H. Netter) teaching implementation of
# the profile; transcribed here, code written independently.
_S1002_BOUNDS = (-70.0, -62.764705882, -49.662510381, -39.764473993, -38.426669071,
                 -35.0, -26.0, 32.15796, 60.0)
_S1002_A = (1.364323640, 0.066666667)
_S1002_B = (0.0, 3.358537058e-02, 1.565681624e-03, 2.810427944e-05, 5.844240864e-08,
            1.562379023e-08, 5.309217349e-15, 5.957839843e-12, 2.646656573e-13)
_S1002_C = (4.320221063e+03, 1.038384026e+03, 1.065501873e+02, 6.051367875, 2.054332446e-01,
            4.169739389e-03, 4.687195829e-05, 2.252755540e-07)
_S1002_D = (16.446, 13.0, 26.210665)
_S1002_E = (93.576667419, 2.747477419)
_S1002_F = (8.834924130, 20.0, 58.558326413)
_S1002_G = (16.0, 12.0, 55.0)
_S1002_H = (9.519259302, 20.5, 49.5)

# --- UIC 60 / 60E1 (EN 13674-1) head -------------------------------------------------------------
# Crown arc R300 up to the width 20.456 mm, R80 up to the width 52.053 mm, gauge-corner arc R13
# tangent to the 1:20 head side; all arcs tangent to each other (EN 13674-1, profile 60E1; the two
# widths as encoded in the public package rohrbecka/EN13674, P60E1.swift).
UIC60_R = (300.0, 80.0, 13.0)
UIC60_WIDTHS = (20.456, 52.053)
UIC60_SIDE_SLOPE = 20.0


@dataclass(frozen=True, eq=False)
class Profile:
    """A wheel or rail profile as a graph z(y) in its profile frame.

    Parameters
    ----------
    y : numpy.ndarray
        Lateral coordinates, strictly increasing, positive towards the field side [m].
    z : numpy.ndarray
        Heights, positive up [m].
    kind : str
        ``"wheel"`` or ``"rail"``.
    name : str
        Label for reports.
    source : str
        Provenance of the data (standard, file).
    """

    y: np.ndarray
    z: np.ndarray
    kind: str
    name: str
    source: str

    def __post_init__(self) -> None:
        if self.kind not in ("wheel", "rail"):
            raise ValueError(f"Profile.kind must be 'wheel' or 'rail', got {self.kind!r}")
        if self.y.shape != self.z.shape or self.y.ndim != 1 or self.y.size < 4:
            raise ValueError(f"profile {self.name!r}: y and z must be 1-D arrays of equal length >= 4")
        if np.any(np.diff(self.y) <= 0.0):
            raise ValueError(f"profile {self.name!r}: y must be strictly increasing")


# ------------------------------------------------------------------------------------------------
def s1002_ordinate_mm(s_mm: np.ndarray) -> np.ndarray:
    """Ordinate F(S) of the S1002 wheel profile.

    Parameters
    ----------
    s_mm : numpy.ndarray
        Abscissa from the tread datum, positive towards the field side, -70 <= S <= 60 [mm].

    Returns
    -------
    numpy.ndarray
        F = r(S) - r0, positive towards the flange tip [mm].

    Notes
    -----
    Sections (from the field side): A straight line, B and C polynomials of degree 8 and 7,
    D circle R13 (concave), E straight line, F, G, H circles R20, R12, R20.5 (flange).

    References
    ----------
    EN 13715 (wheel profile S1002) and UIC 510-2; coefficients as published there.
    """
    s = np.asarray(s_mm, dtype=float)
    b = _S1002_BOUNDS

    def circle_up(p):
        return p[0] + np.sqrt(np.maximum(p[1] ** 2 - (s + p[2]) ** 2, 0.0))

    sec_a = _S1002_A[0] - _S1002_A[1] * s
    sb = np.array(_S1002_B) * np.array([1, -1, 1, -1, 1, -1, 1, -1, 1])
    sec_b = np.polynomial.polynomial.polyval(s, sb)
    sec_c = -np.polynomial.polynomial.polyval(s, np.array(_S1002_C))
    sec_d = _S1002_D[0] - np.sqrt(np.maximum(_S1002_D[1] ** 2 - (s + _S1002_D[2]) ** 2, 0.0))
    sec_e = -_S1002_E[0] - _S1002_E[1] * s
    conds = [s < b[1], s < b[2], s < b[3], s < b[4], s < b[5], s < b[6], s < b[7]]
    values = [circle_up(_S1002_H), circle_up(_S1002_G), circle_up(_S1002_F), sec_e, sec_d, sec_c, sec_b]
    return np.select(conds, values, default=sec_a)


def s1002(step: float = 0.05 * MM, s_min_mm: float = -69.9, s_max_mm: float = 60.0) -> Profile:
    """The S1002 wheel profile sampled from its definition.

    Parameters
    ----------
    step : float
        Lateral sample spacing [m].
    s_min_mm, s_max_mm : float
        Range of the abscissa; -70 is the inner face, where the flange back turns vertical [mm].

    Returns
    -------
    Profile
        Wheel profile (origin at the tread datum, z = -(r - r0)).

    References
    ----------
    EN 13715 / UIC 510-2, S1002; see :func:`s1002_ordinate_mm`.
    """
    n = int(round((s_max_mm - s_min_mm) * MM / step)) + 1
    s = np.linspace(s_min_mm, s_max_mm, n)
    return Profile(s * MM, -s1002_ordinate_mm(s) * MM, "wheel", "S1002",
                   "EN 13715 / UIC 510-2 S1002 definition (sections A-H), generated")


# ------------------------------------------------------------------------------------------------
def _arc_points(center, radius, ang0, ang1, step):
    n = max(int(abs(ang1 - ang0) * radius / step) + 1, 2)
    ang = np.linspace(ang0, ang1, n)
    return center[0] + radius * np.cos(ang), center[1] + radius * np.sin(ang)


def uic60_half_mm(step_mm: float = 0.05, depth_mm: float = 40.0):
    """Field half of the upright UIC 60 (60E1) rail head, from the crown outwards.

    Parameters
    ----------
    step_mm : float
        Approximate point spacing [mm].
    depth_mm : float
        Depth below the crown down to which the 1:20 head side is continued [mm].

    Returns
    -------
    tuple of numpy.ndarray
        y >= 0 and z <= 0 of the head contour, crown at (0, 0) [mm].

    Notes
    -----
    Tangent arcs R300 (centre (0, -300)), R80 and R13, then the straight head side of slope 1:20
    against the vertical. The R80 centre lies on the line from the R300 centre through the R300/R80
    junction, the R13 centre on the line from the R80 centre through the R80/R13 junction.

    References
    ----------
    EN 13674-1, profile 60E1 (former UIC 60): radii 300, 80, 13 mm, widths 20.456 and 52.053 mm.
    """
    r1, r2, r3 = UIC60_R
    c1 = np.array([0.0, -r1])
    y1 = 0.5 * UIC60_WIDTHS[0]
    a1 = math.asin(y1 / r1)
    p1 = c1 + r1 * np.array([math.sin(a1), math.cos(a1)])
    u1 = (p1 - c1) / r1
    c2 = p1 - r2 * u1
    y2 = 0.5 * UIC60_WIDTHS[1]
    a2 = math.asin((y2 - c2[0]) / r2)
    p2 = c2 + r2 * np.array([math.sin(a2), math.cos(a2)])
    u2 = (p2 - c2) / r2
    c3 = p2 - r3 * u2
    n_side = np.array([UIC60_SIDE_SLOPE, 1.0]) / math.hypot(UIC60_SIDE_SLOPE, 1.0)
    a3 = math.atan2(n_side[0], n_side[1])
    p3 = c3 + r3 * n_side
    parts = [_arc_points(c1, r1, math.pi / 2, math.pi / 2 - a1, step_mm),
             _arc_points(c2, r2, math.pi / 2 - a1, math.pi / 2 - a2, step_mm),
             _arc_points(c3, r3, math.pi / 2 - a2, math.pi / 2 - a3, step_mm)]
    z_side = np.arange(p3[1], -depth_mm, -step_mm)[1:]
    side = (p3[0] + (p3[1] - z_side) / UIC60_SIDE_SLOPE, z_side)
    y = np.concatenate([p[0][1:] if i else p[0] for i, p in enumerate(parts)] + [side[0]])
    z = np.concatenate([p[1][1:] if i else p[1] for i, p in enumerate(parts)] + [side[1]])
    return y, z


def uic60(rail_inclination: float = 0.0, step: float = 0.05 * MM, depth: float = 40 * MM) -> Profile:
    """The UIC 60 (60E1) rail head, optionally inclined towards the track centre.

    Parameters
    ----------
    rail_inclination : float
        Cant as a ratio (tangent of the angle), 1:40 = 0.025; 0 for the upright rail [-].
    step : float
        Approximate point spacing [m].
    depth : float
        Depth of the head side below the crown [m].

    Returns
    -------
    Profile
        Rail profile in field-positive coordinates.

    References
    ----------
    EN 13674-1, 60E1; see :func:`uic60_half_mm`.
    """
    yh, zh = uic60_half_mm(step / MM, depth / MM)
    y = np.concatenate([-yh[:0:-1], yh]) * MM
    z = np.concatenate([zh[:0:-1], zh]) * MM
    prof = Profile(y, z, "rail", "UIC60", "EN 13674-1 60E1 head (R300, R80, R13, 1:20 side), generated")
    return cant_rail(prof, rail_inclination) if rail_inclination else prof


def cant_rail(rail: Profile, inclination: float) -> Profile:
    """Incline a rail profile towards the track centre.

    Parameters
    ----------
    rail : Profile
        Rail profile in field-positive coordinates.
    inclination : float
        Cant ratio, tangent of the cant angle (1:40 = 0.025) [-].

    Returns
    -------
    Profile
        The rotated profile, restricted to the part that is still a graph z(y).

    Notes
    -----
    Rotation by theta = atan(inclination) about the profile origin, counter-clockwise in the
    (y_field, z) plane, so that a horizontal crown tangent gets the slope +inclination (rising
    towards the field side, matching the 1:40 cone of the wheel tread).
    """
    th = math.atan(inclination)
    c, s = math.cos(th), math.sin(th)
    y = c * rail.y - s * rail.z
    z = s * rail.y + c * rail.z
    y, z = graph_part(y, z)
    return Profile(y, z, "rail", rail.name, f"{rail.source}; inclined {inclination:g}")


def graph_part(y: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Longest run of strictly increasing y containing the highest point (drops overhangs)."""
    if y[0] > y[-1]:
        y, z = y[::-1], z[::-1]
    top = int(np.argmax(z))
    inc = np.diff(y) > 0.0
    lo = top
    while lo > 0 and inc[lo - 1]:
        lo -= 1
    hi = top
    while hi < len(y) - 1 and inc[hi]:
        hi += 1
    return y[lo:hi + 1].copy(), z[lo:hi + 1].copy()


# --- SIMPACK .prw / .prr reader ------------------------------------------------------------------
class ProfileFormatError(ValueError):
    """A profile file could not be read; the message names the file and the problem."""


MAX_PROFILE_BYTES = 4 * 1024 * 1024
"""Largest profile file read (a profile has a few hundred to a few thousand points)."""
MAX_PROFILE_POINTS = 100_000
MAX_PROFILE_EXTENT = 0.5
"""Largest |y| or |z| of a profile point in its profile frame [m]: wheel and rail profiles span
centimetres; a point further out is a wrong unit or a damaged file."""
MIN_PROFILE_WIDTH = 0.02
"""Smallest lateral extent of a profile [m]: a rail head is some 70 mm wide, a wheel tread some 130 mm."""


def _parse_simpack(path: Path) -> tuple[dict, np.ndarray]:
    try:
        if not stat.S_ISREG(os.stat(path).st_mode):     # a FIFO would block the open
            raise ProfileFormatError(f"{path}: not a regular file (a folder, FIFO, device or socket); expected a "
                                     "profile file")
        with open(path, "rb") as fh:
            raw = fh.read(MAX_PROFILE_BYTES + 1)
    except OSError as exc:
        raise ProfileFormatError(f"{path}: cannot read profile file ({exc.strerror or exc})") from exc
    if len(raw) > MAX_PROFILE_BYTES:
        raise ProfileFormatError(f"{path}: larger than {MAX_PROFILE_BYTES} bytes; expected a profile file")
    text = raw.decode("utf-8", errors="replace")
    keys, pts, in_pts, block = {}, [], False, ""
    for raw in text.splitlines():
        line = raw.split("!", 1)[0].strip()
        if not line:
            continue
        if line in ("header.begin", "spline.begin"):
            block = line.split(".")[0] + "."
        elif line in ("header.end", "spline.end"):
            block = ""
        elif line == "point.begin":
            in_pts = True
        elif line == "point.end":
            in_pts = False
        elif in_pts:
            parts = line.replace(",", " ").split()
            try:
                point = (float(parts[0]), float(parts[1]))
            except (ValueError, IndexError) as exc:
                raise ProfileFormatError(f"{path}: bad point line {line[:60]!r}, expected 'y z'") from exc
            if not (math.isfinite(point[0]) and math.isfinite(point[1])):
                raise ProfileFormatError(f"{path}: point line {line[:60]!r}: expected finite numbers 'y z'")
            if len(pts) >= MAX_PROFILE_POINTS:
                raise ProfileFormatError(f"{path}: more than {MAX_PROFILE_POINTS} points")
            pts.append(point)
        elif "=" in line:
            k, v = line.split("=", 1)
            keys[block + k.strip()] = v.strip().strip("'")
    if len(pts) < 4:
        raise ProfileFormatError(f"{path}: expected a point.begin ... point.end block with >= 4 'y z' pairs")
    return keys, np.array(pts)


def _num(keys: dict, name: str, default: float, path: Path, positive: bool = False) -> float:
    try:
        value = float(keys.get(name, default))
    except ValueError as exc:
        raise ProfileFormatError(f"{path}: {name} = {keys[name][:40]!r}: expected a number") from exc
    if not math.isfinite(value):
        raise ProfileFormatError(f"{path}: {name} = {keys[name][:40]!r}: expected a finite number")
    if positive and not value > 0.0:
        raise ProfileFormatError(f"{path}: {name} = {keys[name][:40]!r}: expected a number > 0 (a unit factor; "
                                 "a negative one would mirror the profile: use mirror.y / mirror.z for that)")
    return value


def _flag(keys: dict, name: str, choices: tuple, default: int, path: Path) -> int:
    value = _num(keys, name, default, path)
    if value not in choices:
        raise ProfileFormatError(f"{path}: {name} = {keys[name][:40]!r}: expected one of {list(choices)}")
    return int(value)


def read_simpack(path: str | Path, rail_gauge_side: str = "-y") -> Profile:
    """Read a SIMPACK wheel (``.prw``) or rail (``.prr``) profile.

    Parameters
    ----------
    path : str or Path
        Profile file.
    rail_gauge_side : str
        For rail files: which side of the file's y axis faces the track centre, ``"-y"`` or
        ``"+y"``. The default fits the Manchester benchmark file (see docs/contact.md).

    Returns
    -------
    Profile
        Profile in the project convention (field-positive y, z up, SI).

    Notes
    -----
    Processing options are applied in SIMPACK's numbered order: shift.y/z, rotate, bounds,
    mirror.y/z, units.len.f (file length unit per metre). Wheel profiles are oriented with the
    flange (largest radius) at negative y; the origin is kept (it must be the tread datum).
    """
    path = Path(path)
    keys, pts = _parse_simpack(path)
    if "header.type" not in keys:
        raise ProfileFormatError(f"{path}: header 'type' missing: expected 0 (rail) or 1 (wheel)")
    kind_code = _flag(keys, "header.type", (0, 1), -1, path)
    y = pts[:, 0] + _num(keys, "spline.shift.y", 0.0, path)
    z = pts[:, 1] + _num(keys, "spline.shift.z", 0.0, path)
    rot = _num(keys, "spline.rotate", 0.0, path) / _num(keys, "spline.units.ang.f", 1.0, path, positive=True)
    if rot:
        y, z = math.cos(rot) * y - math.sin(rot) * z, math.sin(rot) * y + math.cos(rot) * z
    for ax in ("y", "z"):
        lo, hi = _num(keys, f"spline.bound.{ax}.min", 1.0, path), _num(keys, f"spline.bound.{ax}.max", 0.0, path)
        if lo < hi:
            keep = ((y if ax == "y" else z) >= lo) & ((y if ax == "y" else z) <= hi)
            y, z = y[keep], z[keep]
            if y.size < 4:
                raise ProfileFormatError(f"{path}: bound.{ax}.min/max = {lo:g}/{hi:g} keep {y.size} of "
                                         f"{pts.shape[0]} points; at least 4 needed")
    if _flag(keys, "spline.mirror.y", (0, 1), 0, path):
        y = -y
    if _flag(keys, "spline.mirror.z", (0, 1), 0, path):
        z = -z
    scale = _num(keys, "spline.units.len.f", 1.0, path, positive=True)
    y, z_up = y / scale, -z / scale
    extent = float(max(np.abs(y).max(), np.abs(z_up).max()))
    if not extent <= MAX_PROFILE_EXTENT:
        raise ProfileFormatError(f"{path}: points reach {extent:.3g} m from the profile origin (units.len.f = "
                                 f"{scale:g} file units per metre); a wheel or rail profile lies within "
                                 f"{MAX_PROFILE_EXTENT} m of it: check the unit and the points")
    kind = "rail" if kind_code == 0 else "wheel"
    if kind == "wheel":
        flip = y[np.argmin(z_up)] > np.median(y)
    else:
        if rail_gauge_side not in ("-y", "+y"):
            raise ValueError(f"rail_gauge_side must be '-y' or '+y', got {rail_gauge_side!r}")
        flip = rail_gauge_side == "+y"
    if flip:
        y = -y
    order = np.argsort(y)
    y, z_up = y[order], z_up[order]
    y, z_up = graph_part(y, z_up) if kind == "rail" else _unique(y, z_up)
    if y.size < 4:
        what = "on the graph z(y) around the rail's crown" if kind == "rail" else "at distinct lateral positions"
        raise ProfileFormatError(f"{path}: {y.size} of its {pts.shape[0]} points lie {what}; at least 4 needed")
    if y[-1] - y[0] < MIN_PROFILE_WIDTH:
        raise ProfileFormatError(f"{path}: the {kind} profile is {1000 * (y[-1] - y[0]):.3g} mm wide; expected at "
                                 f"least {1000 * MIN_PROFILE_WIDTH:g} mm (units.len.f = {scale:g} file units per "
                                 "metre)")
    log.debug("read %s profile %s: %d points", kind, path, y.size)
    return Profile(y, z_up, kind, keys.get("spline.comment", path.stem) or path.stem, f"SIMPACK file {path.name}")


def _unique(y, z):
    keep = np.concatenate([[True], np.diff(y) > 0.0])
    return y[keep], z[keep]


PROFILES = {"S1002": s1002, "UIC60": uic60}


def builtin(name: str, **kwargs) -> Profile:
    """Built-in profile by name; raises with the list of valid names."""
    try:
        return PROFILES[name](**kwargs)
    except KeyError:
        raise ValueError(f"unknown profile {name!r}; valid: {sorted(PROFILES)}") from None
