"""Torsional drivetrain (ElastoDyn DrTrDOF): the free torsional vibration of the NREL 5-MW drivetrain against its
closed-form solution, angular momentum, the rigid-drivetrain limit of the mean motion, the static twist."""

import math

import numpy as np
import pytest

from fowt.cases.presets import turbine
from fowt.control.drivetrain import (Drivetrain, DrivetrainParameters, TorsionalDrivetrain,
                                     TorsionalDrivetrainParameters)
from fowt.errors import InputError


@pytest.fixture(scope="module")
def params():
    return TorsionalDrivetrainParameters.from_turbine(turbine("nrel5mw_oc3"))


def test_parameters_from_the_elastodyn_deck(params):
    # NREL/TP-500-38060 Table 5-1 / ElastoDyn: DTTorSpr 867,637,000 N m/rad, DTTorDmp 6,215,000 N m s/rad, GenIner 534.116
    assert params.shaft_stiffness == pytest.approx(867.637e6) and params.shaft_damping == pytest.approx(6.215e6)
    assert params.generator_inertia_lss == pytest.approx(97.0 ** 2 * 534.116)
    mu = 1 / params.rotor_inertia + 1 / params.generator_inertia_lss
    assert params.natural_frequency == pytest.approx(math.sqrt(867.637e6 * mu))
    # free-free torsion of rotor and generator on the shaft: 2.2 Hz, 5 % of critical for the NREL 5-MW
    assert params.natural_frequency / (2 * math.pi) == pytest.approx(2.22, abs=0.01)
    assert params.damping_ratio == pytest.approx(0.050, abs=0.001)


def test_free_torsional_vibration_is_the_closed_form_damped_oscillator(params):
    """Released from a twist delta0 with no torques: delta(t) = delta0 e^{-zeta w t} (cos w_d t + zeta w / w_d
    sin w_d t), w_d = w sqrt(1 - zeta^2); the held-torque step is exact at the loop's dt = 0.01 s."""
    d0, dt = 1e-3, 0.01
    dtr = TorsionalDrivetrain(params, rotor_speed=1.2, twist=d0)
    w, z = params.natural_frequency, params.damping_ratio
    wd = w * math.sqrt(1 - z * z)
    t = np.arange(1, 301) * dt
    twist = np.empty(t.size)
    for i in range(t.size):
        dtr.step(dt, 0.0, 0.0)
        twist[i] = dtr.twist
    exact = d0 * np.exp(-z * w * t) * (np.cos(wd * t) + z * w / wd * np.sin(wd * t))
    assert np.max(np.abs(twist - exact)) < 1e-9 * d0
    # and the period measured from the zero crossings of the LSS-torque oscillation
    crossings = t[1:][np.diff(np.sign(twist)) != 0]
    assert np.mean(np.diff(crossings)) * 2 == pytest.approx(2 * math.pi / wd, rel=0.01)


def test_angular_momentum_and_the_rigid_limit_of_the_mean_motion(params):
    """With net torque M_aero - N M_gen / eta, J_r W_r + N^2 J_g W_g grows exactly as I_D W of the rigid
    drivetrain; with balanced torques it is conserved while the shaft vibrates."""
    dt, n = 0.01, 500
    rigid = Drivetrain(DrivetrainParameters(inertia=params.rotor_inertia + params.generator_inertia_lss,
                                            gearbox_ratio=params.gearbox_ratio), rotor_speed=1.2)
    tors = TorsionalDrivetrain(params, rotor_speed=1.2)
    jr, jg = params.rotor_inertia, params.generator_inertia_lss
    rng = np.random.default_rng(3)
    for _ in range(n):
        m_aero, m_gen = 4.0e6 + 5e5 * rng.standard_normal(), 43e3 + 3e3 * rng.standard_normal()
        rigid.step(dt, m_aero, m_gen)
        tors.step(dt, m_aero, m_gen)
        mean_speed = (jr * tors.rotor_speed + jg * tors.x[3]) / (jr + jg)
        assert mean_speed == pytest.approx(rigid.rotor_speed, rel=1e-12)
    h0 = jr * tors.rotor_speed + jg * tors.x[3]
    for _ in range(200):
        tors.step(dt, 4.0e6, 4.0e6 / params.gearbox_ratio)
    assert jr * tors.rotor_speed + jg * tors.x[3] == pytest.approx(h0, rel=1e-12)


def test_steady_torque_twists_the_shaft_by_m_over_k(params):
    tors = TorsionalDrivetrain(params, rotor_speed=1.267)
    m = 4.0e6
    for _ in range(3000):       # 30 s >> the 1/(zeta w) = 1.4 s decay
        tors.step(0.01, m, m / params.gearbox_ratio)
    assert tors.twist == pytest.approx(m / params.shaft_stiffness, rel=1e-6)
    assert tors.lss_torque == pytest.approx(m, rel=1e-6)
    assert tors.generator_speed == pytest.approx(params.gearbox_ratio * tors.rotor_speed, rel=1e-9)
    # restart bit for bit
    s = tors.state()
    other = TorsionalDrivetrain(params, rotor_speed=0.0)
    other.load_state(s)
    tors.step(0.01, 3e6, 40e3)
    other.step(0.01, 3e6, 40e3)
    assert np.array_equal(tors.x, other.x)


def test_a_rigid_shaft_is_refused_with_a_clear_error():
    with pytest.raises(InputError, match="DTTorSpr"):
        TorsionalDrivetrainParameters(rotor_inertia=3.9e7, generator_inertia=534.116, gearbox_ratio=97.0,
                                      shaft_stiffness=float("inf"))
