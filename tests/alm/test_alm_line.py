"""Actuator-line points, kinematics, forces and integrals."""

import dataclasses

import numpy as np
import pytest

from fowt.alm import TipLoss
from fowt.alm.bem import bem_rotor
from fowt.alm.frames import euler_rates_to_angular_velocity, rotation_matrix
from fowt.alm.line import ActuatorLine, RotorState
from fowt.alm.tiploss import hub_loss_prandtl, tip_loss_prandtl, tip_loss_shen
from fowt.cases.presets import nrel5mw
from fowt.errors import InputError

RPM = np.pi / 30


@pytest.fixture(scope="module")
def turbine():
    return nrel5mw()


def straight_blades(turbine):
    """The turbine with its aerodynamic centres on the pitch axis (no BlCrvAC / BlSwpAC offsets)."""
    a = turbine.blade_aero
    z = np.zeros_like(a.span)
    return dataclasses.replace(turbine, blade_aero=dataclasses.replace(a, prebend=z, sweep=z))


@pytest.fixture(scope="module")
def straight(turbine):
    return straight_blades(turbine)


@pytest.fixture(scope="module")
def untilted(turbine):
    """NREL 5-MW without shaft tilt and precone and with straight blades: the rotor axis is earth x."""
    g = dataclasses.replace(turbine.geometry, shaft_tilt=0.0, precone=0.0)
    return straight_blades(dataclasses.replace(turbine, geometry=g))


def moving_state(t, base):
    """A state at time t with every motion linear in time (for finite differences)."""
    pose = base["pose"] + base["pose_rate"] * t
    omega = euler_rates_to_angular_velocity(pose[3:], base["pose_rate"][3:])
    vel = np.r_[base["pose_rate"][:3], omega]
    return RotorState(azimuth=0.4 + base["speed"] * t, rotor_speed=base["speed"],
                      nacelle_yaw=0.1 + base["yaw_rate"] * t, nacelle_yaw_rate=base["yaw_rate"],
                      pitch=base["pitch"] + base["pitch_rate"] * t, pitch_rate=base["pitch_rate"],
                      platform_pose=pose, platform_velocity=vel,
                      flap=base["flap"] + base["flap_rate"] * t, flap_rate=base["flap_rate"],
                      edge=base["edge"] + base["edge_rate"] * t, edge_rate=base["edge_rate"])


def test_velocities_are_time_derivatives_of_positions(turbine):
    """Platform translation + rotation, nacelle yaw, rotor rotation, pitch and blade deflection rates at once."""
    line = ActuatorLine(turbine)
    span = line.sections.span / 61.5
    base = dict(pose=np.array([3.0, -1.0, 0.5, 0.03, 0.08, -0.05]), pitch=0.2, pitch_rate=0.3, yaw_rate=0.04,
                pose_rate=np.array([0.8, -0.3, 0.2, 0.02, -0.05, 0.03]), speed=1.2,
                flap=np.outer([1.0, 2.0, 0.5], span ** 2), flap_rate=np.outer([0.3, -0.2, 0.1], span ** 2),
                edge=np.outer([0.2, -0.1, 0.3], span ** 2), edge_rate=np.outer([-0.1, 0.2, 0.05], span ** 2))
    h = 1e-5
    kp = line.kinematics(moving_state(h, base))
    km = line.kinematics(moving_state(-h, base))
    k0 = line.kinematics(moving_state(0.0, base))
    fd = (kp.positions - km.positions) / (2 * h)
    np.testing.assert_allclose(k0.velocities, fd, rtol=0, atol=1e-6 * np.abs(fd).max())


def test_surging_platform_subtracts_its_velocity(untilted):
    """A platform surging at v subtracts v from the axial relative velocity at every point."""
    line = ActuatorLine(untilted)
    v = 1.7
    u = np.tile([10.0, 0.0, 0.0], (line.n_points, 1))
    still = line.forces(line.kinematics(RotorState(azimuth=0.2, rotor_speed=1.0)), u, wind_speed=10.0)
    kin = line.kinematics(RotorState(azimuth=0.2, rotor_speed=1.0, platform_velocity=[v, 0, 0, 0, 0, 0]))
    moving = line.forces(kin, u, wind_speed=10.0)
    np.testing.assert_allclose(moving.u_axial, still.u_axial - v, rtol=0, atol=1e-12)
    np.testing.assert_allclose(moving.u_tangential, still.u_tangential, atol=1e-12)
    k0 = line.kinematics(RotorState(azimuth=0.2, rotor_speed=1.0))
    np.testing.assert_allclose(kin.velocities - k0.velocities, np.tile([v, 0, 0], (line.n_points, 1)), atol=1e-12)


def test_pitching_platform_tilts_rotor_and_adds_omega_cross_r(straight):
    line = ActuatorLine(straight)
    g = straight.geometry
    theta, q = 0.1, 0.07
    kin = line.kinematics(RotorState(azimuth=1.0, rotor_speed=0.0, platform_pose=[0, 0, 0, 0, theta, 0],
                                     platform_velocity=[0, 0, 0, 0, q, 0]))
    # the shaft tilts by the platform pitch: e_s = (cos(tilt - theta), 0, sin(tilt - theta))
    np.testing.assert_allclose(kin.shaft, [np.cos(g.shaft_tilt - theta), 0, np.sin(g.shaft_tilt - theta)],
                               atol=1e-14)
    # every blade point stays on the (coned) rotor surface about the tilted shaft
    rel = kin.positions[line.blade] - kin.apex
    dist = np.tile(line.sections.dist, 3)
    np.testing.assert_allclose(rel @ kin.shaft, dist * np.sin(g.precone), atol=1e-10)
    # the tower top moves downwind for positive pitch, and the velocity is omega x r about the platform point
    assert kin.tower_top[0] == pytest.approx(g.tower_top_elevation * np.sin(theta))
    np.testing.assert_allclose(kin.velocities, np.cross([0, q, 0], kin.positions), atol=1e-12)
    np.testing.assert_allclose(rotation_matrix(0, theta, 0) @ [0, 0, 1], [np.sin(theta), 0, np.cos(theta)])


def test_pure_rotation_gives_omega_r(straight):
    line = ActuatorLine(straight)
    W = 1.3
    kin = line.kinematics(RotorState(azimuth=0.7, rotor_speed=W))
    loads = line.forces(kin, np.zeros((line.n_points, 3)), wind_speed=10.0)
    r = np.tile(line.sections.radius, 3)
    np.testing.assert_allclose(loads.u_tangential, W * r, rtol=1e-12)
    np.testing.assert_allclose(loads.u_axial, 0.0, atol=1e-12)
    # e_t is the direction of rotation: Omega e_s x (x - apex) / |.|
    v = np.cross(W * kin.shaft, kin.positions[line.blade] - kin.apex)
    np.testing.assert_allclose(np.einsum("ij,ij->i", v, kin.e_t), np.linalg.norm(v, axis=1), rtol=1e-12)
    # azimuth 0 puts blade 1 up; rotation is clockwise seen from upwind (blade 1 moves to -y)
    k0 = line.kinematics(RotorState(azimuth=0.0, rotor_speed=W))
    tip = k0.positions[line.n_per_blade - 1] - k0.apex
    assert tip[2] > 60 and abs(tip[1]) < 1e-9
    assert k0.e_t[line.n_per_blade - 1][1] < -0.99


def test_tip_loss_limits():
    phi = np.deg2rad(5.0)
    for F in (lambda r: tip_loss_prandtl(r, phi, 3, 63.0), lambda r: tip_loss_shen(r, phi, 3, 63.0, 7.0)):
        assert F(63.0) == 0.0
        assert F(20.0) == pytest.approx(1.0, abs=1e-9)
        r = np.linspace(30, 63, 50)
        assert (np.diff(F(r)) <= 1e-15).all()
    assert hub_loss_prandtl(1.5, phi, 3, 1.5) == 0.0
    assert hub_loss_prandtl(20.0, phi, 3, 1.5) == pytest.approx(1.0)
    # Shen's g = exp(-0.125 (B lambda - 21)) + 0.1 is 1 near lambda = 7.28: a milder correction than Prandtl's
    # below (g > 1), a stronger one above
    assert tip_loss_shen(62.0, phi, 3, 63.0, 5.0) > tip_loss_prandtl(62.0, phi, 3, 63.0)
    assert tip_loss_shen(62.0, phi, 3, 63.0, 10.0) < tip_loss_prandtl(62.0, phi, 3, 63.0)
    lam1 = (21 - 8 * np.log(0.9)) / 3
    assert tip_loss_shen(62.0, phi, 3, 63.0, lam1) == pytest.approx(tip_loss_prandtl(62.0, phi, 3, 63.0))


def test_sectional_forces_vanish_at_the_tip(turbine):
    """With Shen's correction the load per unit span falls to zero at the tip as the points reach it."""
    tip = []
    for n in (50, 200, 800):
        line = ActuatorLine(turbine, n)
        kin = line.kinematics(RotorState(rotor_speed=12.1 * RPM))
        r = bem_rotor(turbine, 11.4, 12.1 * RPM, 0.0, n_sections=n)
        u = np.array([11.4, 0, 0]) + line.induced_velocity(kin, r, 11.4)
        s = line.forces(kin, u, wind_speed=11.4).sections
        fn = s.fn[:n]
        tip.append(fn[-1] / fn.max())
        assert s.factor[n - 1] < s.factor[n // 2] and s.factor[n // 2] > 0.99
    assert tip[0] > tip[1] > tip[2]
    assert tip[2] < 0.1


def test_alm_with_bem_induction_reproduces_bem(untilted):
    """Engineering mode: the actuator line fed with the BEM's own induced velocity gives the BEM loads."""
    t = dataclasses.replace(untilted, geometry=dataclasses.replace(untilted.geometry, precone=np.deg2rad(-2.5)))
    W, V = 11.0 * RPM, 9.0
    r = bem_rotor(t, V, W, 0.02)
    line = ActuatorLine(t, tip_loss=TipLoss.NONE, hub_loss=False)  # BEM puts the losses in the induction only
    kin = line.kinematics(RotorState(azimuth=0.3, rotor_speed=W, pitch=0.02))
    u = np.array([V, 0, 0]) + line.induced_velocity(kin, r, V)
    loads = line.forces(kin, u)
    integ = line.integrals(kin, loads)
    n = line.n_per_blade
    np.testing.assert_allclose(loads.sections.phi[:n], r.phi, atol=1e-9)
    np.testing.assert_allclose(loads.sections.ft[:n], r.ft, rtol=1e-8, atol=1e-6)
    assert integ.thrust == pytest.approx(r.thrust, rel=1e-9)
    assert integ.torque == pytest.approx(r.torque, rel=1e-9)
    assert integ.power == pytest.approx(r.power, rel=1e-9)
    np.testing.assert_allclose(integ.root_out_of_plane, r.root_flap_moment, rtol=1e-9)
    np.testing.assert_allclose(integ.root_in_plane, r.root_edge_moment, rtol=1e-9)


def test_integrals_and_moments_about_points(turbine):
    line = ActuatorLine(turbine)
    W = 12.1 * RPM
    kin = line.kinematics(RotorState(azimuth=0.5, rotor_speed=W, platform_pose=[1, 0, -0.5, 0.01, 0.05, 0.02]))
    rng = np.random.default_rng(2)
    u = np.array([11.4, 0.5, -0.3]) + 0.5 * rng.normal(size=(line.n_points, 3))
    loads = line.forces(kin, u, wind_speed=11.4)
    I = line.integrals(kin, loads)
    assert I.power == pytest.approx(I.torque * W)
    F, M = line.load_about(kin, loads, kin.apex, "blades")
    np.testing.assert_allclose(F, I.rotor_force)
    np.testing.assert_allclose(M, I.lss_moment)
    assert I.torque == pytest.approx(M @ kin.shaft)
    assert I.thrust == pytest.approx(F @ kin.shaft) and I.thrust_x == pytest.approx(F[0])
    # moment transfer: M_p = M_a + (a - p) x F
    p = np.array([0.0, 0.0, -20.0])
    Fp, Mp = line.load_about(kin, loads, p)
    Fa, Ma = line.load_about(kin, loads, kin.apex)
    np.testing.assert_allclose(Mp, Ma + np.cross(kin.apex - p, Fa), rtol=1e-10)
    np.testing.assert_allclose(Fp, I.total_force)
    # yaw moment: rotor + nacelle moment about the tower axis through the tower top
    _, Mt = line.load_about(kin, loads, kin.tower_top, "rotor_nacelle")
    assert I.yaw_moment == pytest.approx(Mt @ kin.tower_axis)


def test_pitch_twist_torsion_equivalence_and_deflection(straight):
    line = ActuatorLine(straight, pitch_rate_effect=False)
    W = 1.0
    u = np.tile([10.0, 0, 0], (line.n_points, 1))
    a = line.forces(line.kinematics(RotorState(rotor_speed=W, pitch=0.03)), u, wind_speed=10.0)
    b = line.forces(line.kinematics(RotorState(rotor_speed=W, pitch=0.0, torsion=np.full((3, 50), 0.03))), u,
                    wind_speed=10.0)
    c = line.forces(line.kinematics(RotorState(rotor_speed=W, pitch=[0.03, 0.03, 0.03])), u, wind_speed=10.0)
    np.testing.assert_allclose(a.force, b.force, rtol=1e-12)
    np.testing.assert_allclose(a.force, c.force, rtol=1e-12)
    np.testing.assert_allclose(a.sections.alpha, b.sections.alpha)
    # a uniform flap deflection d moves the blade points by d x_c (out of plane) and leaves the frame alone
    k0 = line.kinematics(RotorState())
    k1 = line.kinematics(RotorState(flap=np.full((3, 50), 0.8)))
    np.testing.assert_allclose(k1.positions[:50] - k0.positions[:50], np.tile(0.8 * k0.root_frames[0, 0], (50, 1)),
                               atol=1e-12)
    np.testing.assert_allclose(k1.e_n, k0.e_n, atol=1e-12)
    # a feathering rate lowers the 3/4-chord angle of attack
    line2 = ActuatorLine(straight)
    d = line2.forces(line2.kinematics(RotorState(rotor_speed=W, pitch_rate=0.1)), u, wind_speed=10.0)
    e = line2.forces(line2.kinematics(RotorState(rotor_speed=W)), u, wind_speed=10.0)
    assert (d.sections.alpha < e.sections.alpha).all()


def test_nacelle_and_tower_drag(untilted):
    line = ActuatorLine(untilted)
    nac, tw = untilted.nacelle, untilted.tower
    U, rho = 10.0, untilted.rho_air
    kin = line.kinematics(RotorState())
    loads = line.forces(kin, np.tile([U, 0, 0], (line.n_points, 1)), wind_speed=U)
    Fn = loads.force[line.nacelle].sum(axis=0)
    assert Fn[0] == pytest.approx(0.5 * rho * nac.cd * np.pi * nac.diameter ** 2 / 4 * U ** 2, rel=1e-12)
    Ft = loads.force[line.tower].sum(axis=0)
    z = np.linspace(tw.base_elevation, tw.top_elevation, 2001)
    exact = 0.5 * rho * U ** 2 * np.trapezoid(np.interp(z, tw.elevation, tw.diameter * tw.cd), z)
    assert Ft[0] == pytest.approx(exact, rel=2e-3)
    # crossflow on the nacelle: side area = cylinder + half disc of the cap
    loads = line.forces(kin, np.tile([0, U, 0], (line.n_points, 1)), wind_speed=U)
    side = nac.diameter * nac.length + np.pi * nac.diameter ** 2 / 8
    assert loads.force[line.nacelle].sum(axis=0)[1] == pytest.approx(0.5 * rho * nac.cd * side * U ** 2)


def test_aerodynamic_centre_offsets_turn_with_pitch(turbine):
    """AeroDyn's BlCrvAC (out of plane) and BlSwpAC (in plane, against the rotation) at zero pitch; a
    90 deg pitch turns the in-plane offset out of plane."""
    line = ActuatorLine(turbine)
    bare = ActuatorLine(straight_blades(turbine))
    a = turbine.blade_aero
    cv = np.interp(line.sections.span, a.span, a.prebend)
    sw = np.interp(line.sections.span, a.span, a.sweep)
    for pitch, ex, ey in ((0.0, cv, sw), (np.pi / 2, sw, -cv)):
        k = line.kinematics(RotorState(azimuth=0.3, pitch=pitch))
        k0 = bare.kinematics(RotorState(azimuth=0.3, pitch=pitch))
        xc, yc, _ = k.root_frames[1]
        d = (k.positions - k0.positions)[line.n_per_blade:2 * line.n_per_blade]
        np.testing.assert_allclose(d, ex[:, None] * xc + ey[:, None] * yc, atol=1e-12)
    assert np.abs(sw).max() > 0.5  # the NREL 5-MW deck has a 0.57 m in-plane offset


def test_velocity_points_separate(turbine):
    line = ActuatorLine(turbine, velocity_offset=2.0)
    kin = line.kinematics(RotorState(azimuth=0.1))
    d = kin.positions[line.blade] - kin.velocity_positions[line.blade]
    np.testing.assert_allclose(d, 2.0 * kin.e_n, atol=1e-12)
    np.testing.assert_array_equal(kin.positions[line.tower], kin.velocity_positions[line.tower])


def test_bad_input(turbine):
    line = ActuatorLine(turbine)
    with pytest.raises(InputError, match="flap"):
        line.kinematics(RotorState(flap=np.zeros((2, 50))))
    with pytest.raises(InputError, match="platform_pose"):
        line.kinematics(RotorState(platform_pose=[0, 0, 0]))
    with pytest.raises(InputError, match="pitch"):
        line.kinematics(RotorState(pitch=[0.0, 0.1]))
    with pytest.raises(InputError, match="rotor_speed"):
        line.kinematics(RotorState(rotor_speed=float("nan")))
    kin = line.kinematics(RotorState())
    with pytest.raises(InputError, match="u"):
        line.forces(kin, np.zeros((3, 3)))
    bad = np.zeros((line.n_points, 3))
    bad[7, 1] = np.nan
    with pytest.raises(InputError, match=r"u\[7\]"):
        line.forces(kin, bad)
