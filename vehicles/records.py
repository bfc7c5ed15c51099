"""Vehicle mechanics record of the five-mass model (EN 14067-6 Annex H structure, seed sec. 3.1).

Geometry is referred to the track: x along the track from the middle of the car, y lateral, z up from
rail level. The car is symmetric: the front running gear sits at x = +a, the rear one at x = -a; the car
body centre of gravity is at x = 0 on the centre line. Suspension values are given per element and
lumped per side of a running gear (``elements_per_side`` elements act in parallel at the running-gear
centre); lumping is exact for the five-mass degrees of freedom because bogie pitch is not modelled.
"""
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

from vehicles.multibody.records import MultibodyData, check_against_mechanics
from wind.records import FieldError, InputError, describe, load_record, spec
from wind.coefficients import AeroCoefficients


_f = spec


@dataclass(frozen=True)
class RigidBodyData:
    """Mass, principal inertias and centre-of-gravity height of a body."""

    # at least 1 kg: the bodies of a railway vehicle weigh tonnes, and a tiny mass (1e-300 kg) leaves the
    # equations of motion without meaning
    mass: float = _f("kg", "mass", min=1.0, max=1e6)
    inertia: tuple = _f("kg m^2", "principal inertias (roll Ixx, pitch Iyy, yaw Izz)", length=3,
                        min_exclusive=0.0, max=1e9)
    height_cog: float = _f("m", "centre-of-gravity height above rail", min_exclusive=0.0, max=6.0)

    def __post_init__(self):
        # principal inertias of a real body: each at most the sum of the other two (equal for a flat body)
        for i, name in enumerate(("Ixx", "Iyy", "Izz")):
            others = sum(self.inertia) - self.inertia[i]
            if self.inertia[i] > others * (1.0 + 1e-9):
                raise FieldError("inertia", f"principal inertias {describe(list(self.inertia))} kg m^2 violate the "
                                 f"triangle inequality: {name} = {self.inertia[i]:g} exceeds the sum of the other two "
                                 f"({others:g}); no rigid body has them (a unit or an axis mixed up?)")


@dataclass(frozen=True)
class WheelsetData:
    """The equivalent wheelset of one running gear (all its axles), fixed to the track."""

    mass: float = _f("kg", "mass of all wheelsets of one running gear", min=1.0, max=1e5)
    height_cog: float = _f("m", "axle height above rail (nominal rolling radius)", min_exclusive=0.0, max=1.5)


@dataclass(frozen=True)
class SpringDamper:
    """Linear stiffness with a parallel viscous damper, per element."""

    stiffness: float = _f("N/m", "stiffness per element", min=0.0, max=1e12)
    damping: float = _f("N s/m", "damping per element", min=0.0, max=1e10)


@dataclass(frozen=True)
class BumpStop:
    """A bump stop: a gap per direction, then a force-deflection characteristic.

    The characteristic is piecewise linear through the table points (deflection beyond contact, force)
    starting at (0, 0), and continues with the slope of its last segment. A gap of null means no stop in
    that direction. Positive direction: +y for lateral stops, extension (upper body moving up) for
    vertical stops.
    """

    deflection: tuple = _f("m", "deflection beyond contact", min=0.0, max=1.0, increasing=True, min_length=2)
    force: tuple = _f("N", "force at each deflection", min=0.0, max=1e8, same_length_as="deflection")
    clearance_positive: Optional[float] = _f("m", "gap in the positive direction (null: no stop)",
                                             min=0.0, max=1.0, default=None)
    clearance_negative: Optional[float] = _f("m", "gap in the negative direction (null: no stop)",
                                             min=0.0, max=1.0, default=None)

    def __post_init__(self):
        if self.deflection[0] != 0.0 or self.force[0] != 0.0:
            raise ValueError("bump stop table must start at deflection 0 with force 0")
        if any(b < a for a, b in zip(self.force, self.force[1:], strict=False)):
            raise ValueError(f"bump stop force must not decrease with deflection, found {list(self.force)}")
        if self.clearance_positive is None and self.clearance_negative is None:
            raise ValueError("bump stop needs clearance_positive or clearance_negative (or both)")


@dataclass(frozen=True)
class SuspensionStage:
    """Primary (wheelset-bogie) or secondary (bogie-car body) suspension of one running gear."""

    lateral_semi_spacing: float = _f("m", "half the lateral distance of the left and right elements",
                                     min_exclusive=0.0, max=1.8)
    height: float = _f("m", "height of the elements above rail", min=0.0, max=4.0)
    elements_per_side: int = _f("-", "elements per side of one running gear", min=1, max=8)
    vertical: SpringDamper = _f("-", "vertical spring-damper per element")
    lateral: SpringDamper = _f("-", "lateral spring-damper per element")
    vertical_bump_stop: Optional[BumpStop] = _f("-", "vertical bump stop per side (null: none)", default=None)
    lateral_bump_stop: Optional[BumpStop] = _f("-", "lateral bump stop at the running-gear centre (null: none)",
                                               default=None)


@dataclass(frozen=True)
class AntiRollBar:
    """Torsional anti-roll bar between bogie and car body, one per running gear."""

    torsional_stiffness: float = _f("N m/rad", "roll stiffness", min=0.0, max=1e10)
    torsional_damping: float = _f("N m s/rad", "roll damping", min=0.0, max=1e9)


STANDARD_GRAVITY = 9.81
"""g for the plausibility check of the static deflections [m/s^2]."""
MAX_STATIC_DEFLECTION_M = 0.5
"""Largest static deflection of a suspension stage under the vehicle's weight accepted [m]: the springs of a
running railway vehicle deflect by centimetres; half a metre means a vehicle that cannot stand on them (or a
stiffness in the wrong unit). The models put the static preload into the springs' offsets, so without this check
such a vehicle would "stand" in some models and fail in others."""


@dataclass(frozen=True)
class VehicleMechanics:
    """Masses, geometry and suspension of the five-mass model."""

    car_body: RigidBodyData = _f("-", "car body")
    bogie: RigidBodyData = _f("-", "one bogie frame with its attachments")
    wheelset: WheelsetData = _f("-", "equivalent wheelset of one running gear")
    bogie_semi_spacing: float = _f("m", "half the distance between the running-gear centres (a)",
                                   min_exclusive=0.5, max=20.0)
    contact_distance: float = _f("m", "lateral distance of the wheel-rail contact points (b)",
                                 min_exclusive=0.5, max=2.5)
    primary: SuspensionStage = _f("-", "primary suspension")
    secondary: SuspensionStage = _f("-", "secondary suspension")
    anti_roll_bar: AntiRollBar = _f("-", "anti-roll bar (secondary)")
    drag_reaction_height: Optional[float] = _f(
        "m", "height above rail at which the car body's longitudinal (drag) load is reacted: the coupler height "
        "for a coach in a train; null: at the car body's centre of gravity", min=0.0, max=6.0, default=None)

    def __post_init__(self):
        if not self.primary.height < self.secondary.height:
            raise ValueError(f"primary.height ({self.primary.height} m) must lie below secondary.height "
                             f"({self.secondary.height} m)")
        if self.primary.vertical.stiffness <= 0 or self.secondary.vertical.stiffness <= 0:
            raise ValueError("vertical stiffness of primary and secondary suspension must be > 0 N/m "
                             "(the five-mass model needs a vertical load path)")
        for stage, key, weight in (("secondary", "secondary.vertical.stiffness", 0.5 * self.car_body.mass),
                                   ("primary", "primary.vertical.stiffness", 0.5 * self.car_body.mass
                                    + self.bogie.mass)):
            s = getattr(self, stage)
            sag = weight * STANDARD_GRAVITY / (2 * s.elements_per_side * s.vertical.stiffness)
            if sag > MAX_STATIC_DEFLECTION_M:
                raise FieldError(key, f"{s.vertical.stiffness:g} N/m per element would let the {stage} springs sag by "
                                 f"{sag:.3g} m under the vehicle's weight ({2 * s.elements_per_side} elements per "
                                 f"running gear); a vehicle on them cannot stand (at most {MAX_STATIC_DEFLECTION_M} m "
                                 "accepted: is the unit N/m?)")

    @property
    def total_mass(self):
        """Mass of the whole vehicle: car body, 2 bogies, 2 equivalent wheelsets [kg]."""
        return self.car_body.mass + 2 * self.bogie.mass + 2 * self.wheelset.mass


@dataclass(frozen=True)
class Vehicle:
    """A vehicle file: mechanics plus a reference to its aerodynamic coefficient file.

    The optional ``multibody`` block adds what the multibody car needs beyond the shared ``mechanics``
    block (``vehicles/multibody/records.py``); a vehicle without it runs in the five-mass model only.
    """

    name: str = _f("-", "vehicle name")
    source: str = _f("-", "where the numbers come from")
    mechanics: VehicleMechanics = _f("-", "five-mass model data (shared with the multibody model)")
    aerodynamics_file: str = _f("-", "coefficient file, relative to this file")
    description: str = _f("-", "free text", default="")
    multibody: Optional[MultibodyData] = _f("-", "multibody model data (absent: five-mass model only)",
                                            default=None)

    def __post_init__(self):
        if self.multibody is not None:
            check_against_mechanics(self.multibody, self.mechanics)

    def referenced_files(self) -> tuple[str, ...]:
        """The files the vehicle's model blocks name, relative to the vehicle file (the multibody car's SIMPACK
        profiles; built-in profiles are no files): inputs like the vehicle file itself."""
        contact = self.multibody.contact if self.multibody is not None else None
        if contact is None:
            return ()
        return tuple(name for which, name in (("wheel", contact.wheel_profile), ("rail", contact.rail_profile))
                     if contact.is_file(which))


@dataclass(frozen=True)
class VehicleData:
    """A loaded vehicle: its record, its aerodynamics, and the files they came from."""

    vehicle: Vehicle
    aerodynamics: AeroCoefficients
    vehicle_file: str
    aerodynamics_file: str

    @property
    def mechanics(self):
        """Shortcut to the mechanics record."""
        return self.vehicle.mechanics


def load_vehicle(path, aerodynamics_path=None):
    """Load a vehicle file and its aerodynamic coefficient file.

    Parameters
    ----------
    path : str or Path
        Vehicle YAML file.
    aerodynamics_path : str or Path, optional
        Coefficient file overriding the vehicle's ``aerodynamics_file``.
    """
    path = Path(path)
    vehicle = load_record(Vehicle, path)
    aero_path = Path(aerodynamics_path) if aerodynamics_path else path.parent / vehicle.aerodynamics_file
    if not aerodynamics_path and not aero_path.is_file():
        raise InputError(f"aerodynamics file {str(aero_path)!r} not found (resolved relative to the "
                         "vehicle file)", path, "aerodynamics_file")
    aero = load_record(AeroCoefficients, aero_path)
    return VehicleData(vehicle, aero, str(path), str(aero_path))
