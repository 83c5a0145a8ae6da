"""Inertial loads of the moving rotor frame on the elastic blades (issue 18, ``structure.blade_inertia``,
:mod:`fowt.coupling.blade_inertia`): the Coriolis loads of a platform rotation on the spinning blades are the
gyroscopic moment -w x H, a translation and an angular acceleration give -m a at each point, the point masses
are the blade's, and in the coupled loop the option leaves a motionless rotor alone and restarts bit for bit."""

import dataclasses

import numpy as np
import pytest

from fowt.coupling.blade_inertia import BladeInertia, inertial_point_loads, point_masses


def _rotor(azimuth, n=12, B=3, radius=63.0):
    """Points of B blades in the plane normal to the shaft e_x (no precone), apex at (-5, 0, 90), and their
    frames: x_c = e_s (flap), y_c against the rotation Omega e_s, z_c radial."""
    es = np.array([1.0, 0.0, 0.0])
    apex = np.array([-5.0, 0.0, 90.0])
    r = np.linspace(3.0, radius, n)
    P, F = [], []
    for b in range(B):
        psi = azimuth + 2.0 * np.pi * b / B
        er = np.array([0.0, -np.sin(psi), np.cos(psi)])
        yc = -np.cross(es, er)
        P.append(apex + r[:, None] * er)
        F.append(np.stack([es, yc, er]))
    m = 300.0 * (1.0 - 0.6 * r / radius) * (r[1] - r[0])        # tapered mass per point (kg)
    return np.array(P), np.array(F), apex, es, m, r


def _moment_about(P, F, flap, edge, point):
    f = flap[..., None] * F[:, None, 0, :] + edge[..., None] * F[:, None, 1, :]
    return np.cross(P - point, f).sum(axis=(0, 1))


@pytest.mark.parametrize("azimuth", [0.0, 0.4, 1.3, 2.9])
def test_coriolis_loads_are_the_gyroscopic_moment(azimuth):
    # a rotor spinning at Omega about e_s in a frame turning at w: the Coriolis loads -2 m w x (Omega e_s x rho)
    # have the moment -w x H about the apex, H = sum m rho^2 Omega e_s (three blades: at every azimuth)
    P, F, apex, es, m, r = _rotor(azimuth)
    ref = np.zeros(3)
    w = np.array([0.004, 0.0105, -0.0031])     # roll, pitch and yaw rates (rad/s)
    Om = 1.267
    args = (m, P, ref, apex, es, F, w, np.zeros(3), np.zeros(3))
    fl1, ed1 = inertial_point_loads(*args, Om, 0.0)
    fl0, ed0 = inertial_point_loads(*args, 0.0, 0.0)           # the w x (w x d) part, without the spin
    M = _moment_about(P, F, fl1 - fl0, ed1 - ed0, apex)
    H = 3.0 * np.sum(m * r ** 2) * Om * es
    expect = -np.cross(w, H)
    assert np.allclose(M, expect, rtol=0.0, atol=1e-12 * np.abs(expect).max())
    # the gyroscopic loads are flapwise only (rotor plane normal to the shaft) and reverse with the spin
    assert np.abs(ed1 - ed0).max() < 1e-9 * np.abs(fl1 - fl0).max()
    fl_rev, _ = inertial_point_loads(*args, -Om, 0.0)
    assert np.allclose(fl_rev - fl0, -(fl1 - fl0), rtol=1e-12, atol=0.0)


def test_translation_and_angular_acceleration_give_minus_m_a():
    P, F, apex, es, m, r = _rotor(0.7)
    ref = np.array([0.5, -0.2, 0.0])
    zero = np.zeros(3)
    # a fore-aft acceleration of the platform (along the shaft): each point carries -m a flapwise, no edge load
    a = 1.3
    fl, ed = inertial_point_loads(m, P, ref, apex, es, F, zero, a * es, zero, 0.0, 0.0)
    assert np.allclose(fl, -m[None, :] * a, rtol=1e-14, atol=0.0) and np.abs(ed).max() < 1e-12
    # a yaw angular acceleration alpha e_z: -m alpha e_z x d, whose flapwise part is m alpha (y - y_ref)
    al = 0.002
    fl, ed = inertial_point_loads(m, P, ref, apex, es, F, zero, zero, al * np.array([0.0, 0.0, 1.0]), 0.0, 0.0)
    assert np.allclose(fl, m[None, :] * al * (P[..., 1] - ref[1]), rtol=1e-12, atol=1e-12)
    # the rotor accelerating: -m Omega' e_s x rho is against the rotation, +m Omega' r along y_c
    fl, ed = inertial_point_loads(m, P, ref, apex, es, F, zero, zero, zero, 1.2, 0.05)
    assert np.allclose(ed, m[None, :] * 0.05 * r[None, :], rtol=1e-12) and np.abs(fl).max() < 1e-12


def test_point_masses_are_the_blade_mass():
    from fowt.alm.blade import blade_sections
    from fowt.cases.presets import turbine as get_turbine

    t = get_turbine("nrel5mw_oc3")
    m = point_masses(t, blade_sections(t, 50))
    s, mpl = t.blade_structure.elastodyn_elements()
    assert m.sum() == pytest.approx(mpl.sum() * s[0] * 2.0, rel=0.01)     # ElastoDyn's blade mass, 1 %
    assert m.sum() == pytest.approx(17740.0, rel=0.01)                    # Jonkman et al. 2009, Table 2-1


def test_state_round_trip_keeps_the_accelerations():
    bi = BladeInertia(np.ones(3))
    assert int(bi.state()["have_prev"]) == 0
    bi.prev_velocity, bi.prev_rotor_speed = np.arange(6.0), 1.25
    other = BladeInertia(np.ones(3))
    other.load_state(bi.state())
    assert np.array_equal(other.prev_velocity, np.arange(6.0)) and other.prev_rotor_speed == 1.25


pytest.importorskip("numba")


def _case(duration, **structure):
    from fowt.cases.oc3 import oc3_case

    c = oc3_case(1, duration=duration)
    return dataclasses.replace(c, output=dataclasses.replace(c.output, checkpoint_every=0.25),
                               structure=dataclasses.replace(c.structure, **structure))


def test_a_fixed_rotor_at_constant_speed_gets_no_inertial_loads(tmp_path):
    # bottom-fixed turbine at a prescribed rotor speed: every term is zero, the run is the same to the bit as
    # without the option (which runs on the fused path: the per-step path is its bit-for-bit equal)
    from fowt.coupling.components import build_simulation
    from fowt.coupling.loop import run_simulation
    from fowt.coupling.output import read_run

    def case(on):
        c = _case(0.3, blade_inertia=on)
        return dataclasses.replace(c, platform=dataclasses.replace(c.platform, name="fixed"),
                                   control=dataclasses.replace(c.control, enabled=False))

    runs = {}
    for on in (False, True):
        sim = build_simulation(case(on))
        assert (sim._fused is None) == on and (sim.blade_inertia is not None) == on
        runs[on] = read_run(run_simulation(sim, tmp_path / f"{on}" / "run.h5", progress=False))
    for name in runs[False].channels:
        assert np.array_equal(runs[False][name], runs[True][name]), name


def test_floating_run_restarts_bit_for_bit_and_moves_the_blades(tmp_path):
    from fowt.coupling.components import build_simulation
    from fowt.coupling.loop import run_simulation
    from fowt.coupling.output import read_run

    case = _case(0.5, blade_inertia=True)
    run_simulation(build_simulation(case), tmp_path / "a" / "run.h5", progress=False)
    run_simulation(build_simulation(case), tmp_path / "b" / "run.h5", progress=False, duration=0.25)
    restarted = build_simulation(case)
    run_simulation(restarted, tmp_path / "b" / "run.h5", progress=False, duration=0.5, restart=True)
    assert restarted.blade_inertia.prev_velocity is not None
    off = _case(0.5, blade_inertia=False)
    run_simulation(build_simulation(off), tmp_path / "c" / "run.h5", progress=False)
    a, b, c = (read_run(tmp_path / k / "run.h5") for k in "abc")
    for name in a.channels:
        assert np.array_equal(a[name], b[name]), name
    # the platform moves, so the blades carry loads they did not: the root flap moments differ
    assert not np.array_equal(a["root_oop_moment_Nm"], c["root_oop_moment_Nm"])


def test_the_flexible_tower_or_rigid_blades_with_blade_inertia_is_an_input_error():
    from fowt.coupling.components import build_simulation
    from fowt.errors import InputError

    for kw in ({"tower": "flexible"}, {"elastic_blades": False}):
        with pytest.raises(InputError, match="blade_inertia"):
            build_simulation(_case(0.1, blade_inertia=True, **kw))
