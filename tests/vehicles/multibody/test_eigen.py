"""Car-body modes of the linearised car without wind against hand estimates from the suspension data.

The model's modes come from Exudyn's ``ComputeODE2Eigenvalues`` (complex eigenvalues of the linearised
car running at 300 km/h about its static equilibrium, constraints projected out, damping and creep
included); a car-body mode is the one whose kinetic energy lies mostly in the car-body coordinate of
interest, its natural frequency |lambda| / 2 pi. The hand estimates are derived here from the vehicle
file only:

* per bogie the suspension stages in series, the wheelsets held by the rail: vertical
  k_z = 1 / (1/k_s + 1/k_p + 1/k_track); bounce omega^2 = 2 k_z / m, pitch omega^2 = 2 k_z a^2 / I_yy;
* sway and roll: the 2x2 problem in (y, phi) of the car body on both bogies. At the secondary point
  (e = h_cg - h_s below the centre of gravity) each bogie offers the series flexibility of the
  secondary (lateral 1/k_s,y, roll 1/(k_s b_s^2 + k_arb)) and of the bogie frame on its primary: a
  lateral force F and roll moment M there roll the frame by (M - F d)/k_p,phi about the primary level
  d = h_s - h_p below, which moves the secondary point by -d times that, plus F/k_p,y:
  C_b = [[1/k_p,y + d^2/k_p,phi, -d/k_p,phi], [-d/k_p,phi, 1/k_p,phi]]. With T = [[1, e], [0, 1]]
  (the secondary point moves by y + e phi): K = 2 T^T (C_s + C_b)^-1 T plus the preload term. The
  lumped elements carry the static load P = m g at the mid-point of their markers in their mid-frame
  (docs/multibody.md): for a lateral deflection of the car-side marker this adds P/2 to the sway-roll
  coupling (a spring pinned to the car would give the classical pendulum term -P e in K_22 instead).

Tolerance: 10 % (acceptance criterion), covering the neglected bogie masses, the wheelsets' lateral compliance on
the rail (gravitational stiffness about 4e6 N/m per wheelset, creep) and the damping's effect on
|lambda| (damping ratios 0.06-0.3). Observed: within 4 % for all modes of the three cars.
"""
import numpy as np
import pytest
import scipy.linalg as sl

from tests.vehicles.multibody import helpers as H
from vehicles.multibody import build as car


def _series(*k):
    return 1.0 / sum(1.0 / x for x in k)


def hand_estimates(v):
    """Natural frequencies [rad/s] of bounce, pitch, lower and upper sway from the vehicle data."""
    m, mb = v.mechanics, v.vehicle.multibody
    n = mb.wheelsets_per_bogie
    p, s = m.primary, m.secondary
    boxes = p.elements_per_side // n
    k_s = 2 * s.elements_per_side * s.vertical.stiffness
    k_p = n * 2 * boxes * p.vertical.stiffness
    k_track = n * mb.track.vertical.stiffness
    k_z = _series(k_s, k_p, k_track)             # the contact (about 4e9 N/m per wheelset) is negligible
    cb = m.car_body
    bounce = np.sqrt(2 * k_z / cb.mass)
    pitch = np.sqrt(2 * k_z * m.bogie_semi_spacing ** 2 / cb.inertia[1])
    k_s_roll = k_s * s.lateral_semi_spacing ** 2 + m.anti_roll_bar.torsional_stiffness
    k_p_lat = n * 2 * boxes * p.lateral.stiffness
    k_p_roll = k_p * p.lateral_semi_spacing ** 2
    d, e, load = s.height - p.height, cb.height_cog - s.height, cb.mass * H.G
    flex_s = np.diag([1.0 / (2 * s.elements_per_side * s.lateral.stiffness), 1.0 / k_s_roll])
    flex_b = np.array([[1.0 / k_p_lat + d * d / k_p_roll, -d / k_p_roll], [-d / k_p_roll, 1.0 / k_p_roll]])
    t = np.array([[1.0, e], [0.0, 1.0]])
    stiffness = 2 * t.T @ np.linalg.inv(flex_s + flex_b) @ t + np.array([[0.0, load / 2], [load / 2, 0.0]])
    sway = np.sqrt(sl.eigh(stiffness, np.diag([cb.mass, cb.inertia[0]]), eigvals_only=True))
    return {"bounce": bounce, "pitch": pitch, "lower_sway": sway[0], "upper_sway": sway[1]}


def model_modes(c):
    """Car-body modes of the linearised car: {name: (natural frequency [rad/s], damping ratio)}."""
    mbs, h = c.mbs, c.handles
    car.set_spin_locks(mbs, h, False)
    try:
        lam, vec = mbs.ComputeODE2Eigenvalues(computeComplexEigenvalues=True, useAbsoluteValues=False)
        mass = np.diag(mbs.ComputeLinearizedSystem()[0])
    finally:
        car.set_spin_locks(mbs, h, True)
    c0 = mbs.GetNodeODE2Index(h.nodes["car_body"])
    coordinate = {"y": c0 + 1, "z": c0 + 2, "roll": c0 + 3, "pitch": c0 + 4}
    found = {}
    for value, x in zip(lam, vec.T):
        if value.imag <= 0.0:
            continue
        energy = mass * np.abs(x) ** 2
        energy = energy / energy.sum()
        for name, j in coordinate.items():
            if energy[j] > 0.5:
                found.setdefault(name, []).append((abs(value), -value.real / abs(value), energy[j]))
    sway = sorted(found["y"] + found["roll"])
    return {"bounce": found["z"][0], "pitch": found["pitch"][0], "lower_sway": sway[0], "upper_sway": sway[-1]}


@pytest.mark.validation
@pytest.mark.parametrize("name", ["ice3", "dytsi", "ngt"])
def test_car_body_modes_match_hand_estimates(name):
    v = H.vehicle(name)
    c = H.case(v)
    try:
        modes = model_modes(c)
    finally:
        c.close()
    estimate = hand_estimates(v)
    for mode, omega in estimate.items():
        got = modes[mode][0]
        assert got == pytest.approx(omega, rel=0.10), \
            f"{mode}: model {got / 2 / np.pi:.3f} Hz, hand {omega / 2 / np.pi:.3f} Hz"
