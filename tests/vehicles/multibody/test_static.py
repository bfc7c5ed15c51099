"""Structure and static equilibrium of the multibody car on straight track without wind.

References: the masses of the vehicle files (weight shares), symmetry (no lateral resultant), the
seed's static wheel load of the NGT-like car (sec. 5.2), the DOF count derived in docs/multibody.md.
"""
import numpy as np
import pytest

from tests.vehicles.multibody import helpers as H
from vehicles.multibody import build as car
from vehicles.wheel_rail.fast import OUTPUTS

FY, FZ, YR, YL = OUTPUTS.index("fy"), OUTPUTS.index("fz"), OUTPUTS.index("y_right"), OUTPUTS.index("y_left")


@pytest.fixture(scope="module", params=["ice3", "dytsi", "ngt"])
def built(request):
    v = H.vehicle(request.param)
    c = H.case(v)
    yield request.param, v, c
    c.close()


def _dof(c):
    car.set_spin_locks(c.mbs, c.handles, False)      # as in the transient run
    try:
        return c.mbs.ComputeSystemDegreeOfFreedom()
    finally:
        car.set_spin_locks(c.mbs, c.handles, True)


def test_degrees_of_freedom(built):
    """Car body 5 + 2 bogies x 6 + per wheelset 4 (+1 spin for rigid ones) + per track body 3."""
    name, v, c = built
    n_ws = 2 * v.vehicle.multibody.wheelsets_per_bogie
    per_ws = 4 + (1 if v.vehicle.multibody.running_gear == "rigid" else 0) + 3
    dof = _dof(c)
    assert dof["degreeOfFreedom"] == 5 + 12 + n_ws * per_ws
    assert dof["redundantConstraints"] == 0
    assert dof["degreeOfFreedom"] == (49 if name != "ngt" else 45)


def test_each_wheel_carries_its_weight_share(built):
    """Symmetric car: a quarter of the car body, half a bogie per wheelset of the bogie, half a wheelset."""
    _, v, c = built
    m, mb = v.mechanics, v.vehicle.multibody
    n = mb.wheelsets_per_bogie
    share = (m.car_body.mass / (4 * n) + m.bogie.mass / (2 * n) + mb.wheelset.mass / 2) * H.G
    np.testing.assert_allclose(c.static_wheel_forces_, share, rtol=5e-3)   # acceptance criterion
    # and summed per running gear and side, as the contract's Q0
    np.testing.assert_allclose(c.static_wheel_loads, n * share, rtol=5e-3)


def test_vertical_contact_forces_sum_to_the_vehicle_weight(built):
    """Sum of Q over all wheels = (car body + 2 bogies + all wheelsets) g: everything the wheels carry; the
    track bodies' own weight is below the contact (carried by the track springs), the spin coordinates
    have no weight of their own. Tolerance: the static solver's relative tolerance (1e-9) with margin."""
    _, v, c = built
    total = v.mechanics.total_mass * H.G
    assert c.static_wheel_forces_.sum() == pytest.approx(total, rel=1e-6)
    loads, _ = c._contact_now()
    assert loads[:, FZ].sum() == pytest.approx(total, rel=1e-6)


def test_no_lateral_contact_force_on_straight_track_without_wind(built):
    """Per wheelset the lateral resultant vanishes; each wheel's lateral force (N sin gamma on the inclined
    rail) is balanced by the other wheel's. Bound: round-off of forces of order Q0 (1e-6 Q0)."""
    _, v, c = built
    loads, states = c._contact_now()
    q0 = c.static_wheel_forces_.mean()
    assert np.abs(loads[:, FY]).max() < 1e-6 * q0
    assert np.abs(loads[:, YR]).min() > 1e-3 * q0                 # the wheels do push sideways
    np.testing.assert_allclose(loads[:, YR], -loads[:, YL], atol=1e-6 * q0)
    assert np.abs(states[:, 1]).max() < 1e-9                     # centred on the track


def test_ngt_like_static_wheel_load_is_the_seed_value():
    """Seed sec. 5.2 / Fig. 17: 57 727 N per wheel (printed to 1 N) for the NGT coach."""
    c = H.case(H.vehicle("ngt"))
    try:
        np.testing.assert_allclose(c.static_wheel_forces_, 57727.0, atol=1.0)
    finally:
        c.close()


@pytest.mark.validation
def test_drag_is_reacted_at_the_drag_reaction_height():
    """As in the five-mass model, the car body's longitudinal support reacts the drag at its centre of gravity
    or at ``mechanics.drag_reaction_height``; a drag F acting at rail level then moves F h / (2 a) from the
    rear to the front running gear (pitch balance), h the reaction height. Static equilibrium under a pure
    drag; h is measured from the drag's point at rail level to the support, both in the start position (the
    car lowered by the track sag and contact compression). Tolerance 1e-3 with the support at the centre
    of gravity; 5e-3 at a lower support, where the car's pitch theta moves its centre of gravity by
    (h_cg - h_r) theta against the bogies and the lumped elements' preload P, acting at the mid-point of
    their markers, adds a couple of about P (h_cg - h_r) theta / 2 per bogie (+0.3 % here). Without the
    secondary's longitudinal
    (traction) stiffness, which otherwise passes part of the drag through the bogies to the rails when the
    car pitches (4.6 % of the transfer on this car with the support at the centre of gravity)."""
    import dataclasses
    v = H.vehicle("ice3")
    mb = v.vehicle.multibody
    v = dataclasses.replace(v, vehicle=dataclasses.replace(v.vehicle, multibody=dataclasses.replace(
        mb, secondary_longitudinal=dataclasses.replace(mb.secondary_longitudinal, stiffness=0.0, damping=0.0))))
    transfer, arm = {}, {}
    for h_r in (None, 1.05):
        mech = dataclasses.replace(v.mechanics, drag_reaction_height=h_r)
        vv = dataclasses.replace(v, vehicle=dataclasses.replace(v.vehicle, mechanics=mech))
        c = H.case(vv)
        try:
            drag = np.array([-20e3, 0.0, 0.0, 0.0, 0.0, 0.0])
            car.set_car_loads(c.mbs, c.handles, drag / 2, drag / 2)
            c.solve_static(c.static_settings, update_initial_values=False)
            q = c._per_gear(c._current_wheel_forces()).sum(axis=1)      # per running gear, both sides
            transfer[h_r] = 0.5 * (q[0] - q[1])
            arm[h_r] = (v.mechanics.car_body.height_cog if h_r is None else h_r) + c.handles.z_shift
        finally:
            c.close()
    a = v.mechanics.bogie_semi_spacing
    # the drag backwards at rail level and the support's reaction forwards at h: a nose-down couple 20 kN x h
    assert transfer[None] == pytest.approx(20e3 * arm[None] / (2 * a), rel=1e-3), transfer
    assert transfer[1.05] == pytest.approx(20e3 * arm[1.05] / (2 * a), rel=5e-3), transfer
