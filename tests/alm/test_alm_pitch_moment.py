"""The aerodynamic moment about the pitch axis: airfoil pitching moment plus the sectional force at AeroDyn's
aerodynamic-centre offsets (BlCrvAC, BlSwpAC), one function shared by the BEM rotor and the actuator line."""

import dataclasses

import numpy as np
import pytest

from fowt.alm import TipLoss
from fowt.alm.aero import pitch_axis_moment
from fowt.alm.bem import bem_rotor
from fowt.alm.line import ActuatorLine, RotorState
from fowt.cases.presets import nrel5mw

OMEGA = 12.1 * np.pi / 30


def _constant_offsets(t, prebend=-0.1, sweep=-0.4):
    """Straight AC line parallel to the pitch axis (the NREL 5-MW's offsets with zero span slope: the section
    frames are not tilted, so the line's sections are BEM's exactly)."""
    a = t.blade_aero
    n = a.span.size
    return dataclasses.replace(t, blade_aero=dataclasses.replace(a, prebend=np.full(n, prebend),
                                                                 sweep=np.full(n, sweep)))


def test_offset_force_moment_signs():
    """Lift along x_c at an AC ahead of the pitch axis (towards the rotation, -y_c) is nose-up: negative to
    feather; a driving force along the rotation at an AC downwind (+x_c) turns the section to feather."""
    assert pitch_axis_moment(fn=100.0, ft=0.0, cm=0.0, w2=0.0, chord=1.0, rho=1.2, offset_y=-0.5) == -50.0
    assert pitch_axis_moment(fn=0.0, ft=100.0, cm=0.0, w2=0.0, chord=1.0, rho=1.2, offset_x=0.5) == 50.0
    # nose-down cm < 0 is a moment to feather, 1/2 rho W^2 c^2 |cm|
    assert pitch_axis_moment(0.0, 0.0, cm=-0.1, w2=100.0, chord=2.0, rho=1.0) == pytest.approx(20.0)


@pytest.mark.parametrize("pitch_deg", [0.0, 12.0])
def test_actuator_line_moment_is_the_moment_of_its_forces_about_the_pitch_axis(pitch_deg):
    """The line's force points sit at the pitched AC offsets: the moment of their forces about each pitch axis
    (computed from positions, not from the formula) plus the airfoil moment equals pitch_axis_moment."""
    t = _constant_offsets(nrel5mw())
    line = ActuatorLine(t, tip_loss=TipLoss.NONE, hub_loss=False, nacelle=False, tower=False)
    pitch = np.deg2rad(pitch_deg)
    kin = line.kinematics(RotorState(azimuth=0.4, rotor_speed=OMEGA, pitch=pitch))
    loads = line.forces(kin, np.tile([11.4, 0.0, 0.0], (line.n_points, 1)))
    sec = line.sections
    B = line.n_blades
    zc = np.repeat(kin.root_frames[:, 2], line.n_per_blade, axis=0)
    on_axis = kin.apex + np.tile(sec.dist, B)[:, None] * zc
    arm = kin.positions[line.blade] - on_axis
    m_force = -np.einsum("ij,ij->i", np.cross(arm, loads.force[line.blade]), zc) / np.tile(sec.dr, B)
    s = loads.sections
    m_cm = -0.5 * t.rho_air * s.w2 * np.tile(sec.chord, B) ** 2 * s.cm
    got = line.pitch_axis_moment(kin, loads)
    np.testing.assert_allclose(got, m_cm + m_force, rtol=1e-10, atol=1e-9 * np.abs(got).max())
    assert np.abs(m_force).max() > 0.2 * np.abs(m_cm).max()          # the offsets matter


def test_bem_and_actuator_line_give_the_same_moment():
    """With BEM's induction the line reproduces the BEM sections, moment included (no tilt, no precone)."""
    t = _constant_offsets(nrel5mw())
    t = dataclasses.replace(t, geometry=dataclasses.replace(t.geometry, shaft_tilt=0.0, precone=0.0))
    pitch = np.deg2rad(4.0)
    b = bem_rotor(t, 13.0, OMEGA, pitch, tip_loss=TipLoss.NONE, hub_loss=False)
    line = ActuatorLine(t, tip_loss=TipLoss.NONE, hub_loss=False, nacelle=False, tower=False)
    kin = line.kinematics(RotorState(azimuth=0.2, rotor_speed=OMEGA, pitch=pitch))
    u = np.tile([13.0, 0.0, 0.0], (line.n_points, 1)) + line.induced_velocity(kin, b, 13.0)
    m = line.pitch_axis_moment(kin, line.forces(kin, u)).reshape(line.n_blades, -1)
    for k in range(line.n_blades):
        np.testing.assert_allclose(m[k], b.pitch_moment, rtol=1e-8, atol=1e-8 * np.abs(b.pitch_moment).max())
