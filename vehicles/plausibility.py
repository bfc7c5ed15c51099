"""Plausibility of vehicle data: values a railway vehicle can have, to catch a wrong unit before a run.

The records (``vehicles.records``) refuse what no model can run (a negative mass, a spring on which the car
cannot stand). A car-body mass of 47.8 passes them, and the model then computes a critical wind speed for a
47.8 kg car body: a result without a word, when the data meant 47.8 t. This module holds the second line:
a table of physical envelopes (:data:`ENVELOPE`), each with its reason, and :func:`check_vehicle`, which lists
every value outside its envelope. The assessment warns about each (``assessment.io.inputs``); ``--strict``
makes them errors.

The envelopes are a choice of this tool, not limits of a standard: wide enough for every main-line vehicle we
know of (light two-axle wagons to six-axle locomotives, metre to broad gauge), narrow enough that the usual
unit mistakes fall outside (kg for t is a factor 1000 in a mass; N/mm or kN/m for N/m a factor 1000 in a
stiffness, 31.6 in a natural frequency; mm for m a factor 1000 in a length). A value outside an envelope may
still be right (a vehicle unlike any we considered): the warning names the key, the value and the envelope,
and the run goes on unless ``--strict`` is given. docs/vehicles.md lists the envelopes with their reasons.
"""
from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from vehicles.records import STANDARD_GRAVITY


ENVELOPE_SOURCE = ("crosswind-cwc plausibility envelope: a choice of this tool (not a standard's limit), "
                   "wide enough for main-line railway vehicles, narrow enough to catch a wrong unit")
"""The ``source`` of every envelope, echoed in the warnings, run.json and the report."""


@dataclass(frozen=True)
class Envelope:
    """The plausible range of one quantity of a vehicle file.

    Attributes
    ----------
    key : str
        The key path of the value in the vehicle file; for a derived quantity the keys it comes from.
    quantity : str
        What is checked, in words.
    unit : str
        Unit of ``low``, ``high`` and the value.
    low, high : float
        The envelope (inclusive).
    reason : str
        Why these edges (which vehicles lie inside, which mistake falls outside).
    value : callable
        ``value(vehicle) -> float or None`` (None: the quantity does not exist for this vehicle).
    """

    key: str
    quantity: str
    unit: str
    low: float
    high: float
    reason: str
    value: Callable


@dataclass(frozen=True)
class Implausible:
    """A value outside its envelope."""

    envelope: Envelope
    value: float

    @property
    def message(self) -> str:
        e = self.envelope
        side = "below" if self.value < e.low else "above"
        return (f"{e.quantity} is {self.value:.4g} {e.unit}, {side} the plausible range {e.low:g} to {e.high:g} "
                f"{e.unit} ({e.reason}): is the unit right?")

    @property
    def short(self) -> str:
        """Key and value, for a list."""
        return f"{self.envelope.key} ({self.envelope.quantity} {self.value:.4g} {self.envelope.unit})"

    def as_dict(self, file: str = "") -> dict:
        e = self.envelope
        return {"file": file, "key": e.key, "quantity": e.quantity, "value": self.value, "unit": e.unit,
                "low": e.low, "high": e.high, "reason": e.reason, "source": ENVELOPE_SOURCE, "message": self.message}


def _mech(path: str):
    """The value at a dotted key path below ``mechanics``."""
    def get(vehicle):
        value = vehicle.mechanics
        for name in path.split("."):
            value = getattr(value, name)
        return value
    return get


def _per_gear_mass(vehicle) -> float:
    """Static load of one running gear: the whole vehicle's mass over its two running gears [t]."""
    return vehicle.mechanics.total_mass / 2 / 1000.0


def _wheel_load_kn(vehicle) -> float | None:
    """Static load of one wheel, the vehicle's weight over all its wheels [kN]; the multibody block gives the
    number of wheelsets (the five-mass model lumps them: None without it)."""
    if vehicle.multibody is None:
        return None
    wheels = 2 * 2 * vehicle.multibody.wheelsets_per_bogie
    return vehicle.mechanics.total_mass * STANDARD_GRAVITY / wheels / 1000.0


def _frequency(stiffness: float, mass: float) -> float:
    return math.sqrt(stiffness / mass) / (2 * math.pi) if stiffness > 0 and mass > 0 else 0.0


def _body_bounce_hz(vehicle) -> float:
    """Car body on the secondary springs of both running gears, vertical [Hz]."""
    m = vehicle.mechanics
    k = 2 * 2 * m.secondary.elements_per_side * m.secondary.vertical.stiffness
    return _frequency(k, m.car_body.mass)


def _body_lateral_hz(vehicle) -> float:
    """Car body on the secondary springs of both running gears, lateral (roll coupling left out) [Hz]."""
    m = vehicle.mechanics
    k = 2 * 2 * m.secondary.elements_per_side * m.secondary.lateral.stiffness
    return _frequency(k, m.car_body.mass)


def _bogie_bounce_hz(vehicle) -> float:
    """One bogie frame between its primary springs and the secondary springs, vertical [Hz]."""
    m = vehicle.mechanics
    k = 2 * (m.primary.elements_per_side * m.primary.vertical.stiffness
             + m.secondary.elements_per_side * m.secondary.vertical.stiffness)
    return _frequency(k, m.bogie.mass)


def _clearance(stage: str, which: str):
    """The smaller of a bump stop's two clearances (None: no such stop)."""
    def get(vehicle):
        stop = getattr(getattr(vehicle.mechanics, stage), f"{which}_bump_stop")
        if stop is None:
            return None
        gaps = [g for g in (stop.clearance_positive, stop.clearance_negative) if g is not None]
        return min(gaps) if gaps else None
    return get


def _multibody(get):
    def value(vehicle):
        return None if vehicle.multibody is None else get(vehicle.multibody)
    return value


_UNIT_MASS = "kg for t is a factor 1000"
_UNIT_FREQUENCY = "N/mm or kN/m for N/m divides a frequency by 31.6"
_UNIT_LENGTH = "mm for m is a factor 1000"

ENVELOPE: tuple[Envelope, ...] = (
    Envelope("mechanics.car_body.mass", "car-body mass", "kg", 3_000.0, 150_000.0,
             f"an empty wagon body of a few tonnes to a six-axle locomotive's body; {_UNIT_MASS}",
             _mech("car_body.mass")),
    Envelope("mechanics.bogie.mass", "bogie frame mass", "kg", 300.0, 20_000.0,
             f"a light frame to a motor bogie with its traction motors; {_UNIT_MASS}", _mech("bogie.mass")),
    Envelope("mechanics.wheelset.mass", "wheelset mass per running gear", "kg", 500.0, 15_000.0,
             f"one light wheelset to three motored ones; {_UNIT_MASS}", _mech("wheelset.mass")),
    Envelope("mechanics (all masses)", "static load per running gear (vehicle mass / 2)", "t", 3.0, 80.0,
             "a light two-axle wagon to a six-axle locomotive at 25 t per axle", _per_gear_mass),
    Envelope("mechanics (all masses), multibody.wheelsets_per_bogie", "static wheel load", "kN", 10.0, 140.0,
             "an empty wagon at 2 t per axle to 25 t per axle (123 kN), with a margin", _wheel_load_kn),
    Envelope("mechanics.car_body.height_cog", "car-body centre of gravity above rail", "m", 0.8, 3.2,
             f"a low-floor wagon to a double-deck coach or a high load, below a loading gauge's 4-5 m; "
             f"{_UNIT_LENGTH}", _mech("car_body.height_cog")),
    Envelope("mechanics.bogie.height_cog", "bogie centre of gravity above rail", "m", 0.2, 1.5,
             "between the axle and the car-body floor", _mech("bogie.height_cog")),
    Envelope("mechanics.wheelset.height_cog", "rolling radius (axle height)", "m", 0.15, 0.65,
             f"small wheels of low-floor wagons (about 0.35 m diameter) to locomotive wheels (1.25 m); {_UNIT_LENGTH}",
             _mech("wheelset.height_cog")),
    Envelope("mechanics.contact_distance", "distance of the wheel-rail contact points", "m", 0.9, 1.85,
             f"metre gauge to 1676 mm broad gauge; {_UNIT_LENGTH}", _mech("contact_distance")),
    Envelope("mechanics.bogie_semi_spacing", "half the running-gear spacing", "m", 1.0, 15.0,
             f"a short two-axle wagon to a 30 m car; {_UNIT_LENGTH}", _mech("bogie_semi_spacing")),
    Envelope("mechanics.secondary.vertical.stiffness", "car-body bounce frequency on the secondary springs", "Hz",
             0.3, 10.0, f"air springs (about 1 Hz) to a wagon's stiff single stage; {_UNIT_FREQUENCY}",
             _body_bounce_hz),
    Envelope("mechanics.secondary.lateral.stiffness", "car-body lateral frequency on the secondary springs", "Hz",
             0.1, 10.0, f"soft air-spring shear (about 0.5 Hz) to a wagon's stiff single stage; {_UNIT_FREQUENCY}",
             _body_lateral_hz),
    Envelope("mechanics.primary.vertical.stiffness", "bogie-frame bounce frequency on the primary springs", "Hz",
             1.0, 60.0, f"soft primary springs to a stiff freight primary stage; {_UNIT_FREQUENCY}", _bogie_bounce_hz),
    Envelope("mechanics.secondary.lateral_bump_stop", "smallest lateral bump-stop clearance", "m", 0.0, 0.15,
             f"a stop in contact to a wide lateral play; {_UNIT_LENGTH}", _clearance("secondary", "lateral")),
    Envelope("mechanics.secondary.vertical_bump_stop", "smallest vertical bump-stop clearance", "m", 0.0, 0.15,
             f"a stop in contact to a long air-spring stroke; {_UNIT_LENGTH}", _clearance("secondary", "vertical")),
    Envelope("mechanics.primary.lateral_bump_stop", "smallest primary lateral bump-stop clearance", "m", 0.0, 0.15,
             _UNIT_LENGTH, _clearance("primary", "lateral")),
    Envelope("mechanics.primary.vertical_bump_stop", "smallest primary vertical bump-stop clearance", "m", 0.0, 0.15,
             _UNIT_LENGTH, _clearance("primary", "vertical")),
    Envelope("multibody.contact.track_gauge", "track gauge", "m", 0.95, 1.7,
             f"metre gauge to 1676 mm broad gauge; {_UNIT_LENGTH}", _multibody(lambda mb: mb.contact.track_gauge)),
    Envelope("multibody.contact.flange_back_spacing", "flange-back spacing", "m", 0.9, 1.65,
             f"the wheelsets of metre to broad gauge; {_UNIT_LENGTH}",
             _multibody(lambda mb: mb.contact.flange_back_spacing)),
)
"""The envelopes, one per checked quantity (docs/vehicles.md shows this table)."""


def check_vehicle(vehicle) -> list[Implausible]:
    """Every value of a vehicle record (``vehicles.records.Vehicle``) outside its :data:`ENVELOPE`."""
    out = []
    for envelope in ENVELOPE:
        value = envelope.value(vehicle)
        if value is None:
            continue
        value = float(value)
        if not envelope.low <= value <= envelope.high:
            out.append(Implausible(envelope, value))
    return out

