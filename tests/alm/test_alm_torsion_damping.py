"""Aerodynamic damping of blade torsion: the quasi-steady 3/4-chord angle in the lift at the aerodynamic centre
together with the non-circulatory pitch-rate moment (Theodorsen 1935)."""

import numpy as np
import pytest

from fowt.alm import TipLoss
from fowt.alm.aero import pitch_rate_moment, three_quarter_chord_arm
from fowt.alm.line import ActuatorLine, RotorState
from fowt.cases.presets import nrel5mw

OMEGA = 12.1 * np.pi / 30


def test_three_quarter_chord_arm():
    """Pitch axis at the AC (quarter chord): c/2; AC a distance d ahead along the (feathered) chord: c/2 - d."""
    assert three_quarter_chord_arm(2.0, 0.3) == pytest.approx(1.0)
    b, d = 0.3, 0.25
    # leading edge along -(sin b x_c + cos b y_c)
    assert three_quarter_chord_arm(2.0, b, -d * np.sin(b), -d * np.cos(b)) == pytest.approx(1.0 - d)


def test_pitch_rate_moment_is_theodorsens_quarter_chord_damping():
    """About the quarter chord, Theodorsen's quasi-steady moment is cm = -pi c alpha' / (4 V); feathering
    (theta' = -alpha' > 0) is resisted."""
    c, w, rho, rate = 2.0, 50.0, 1.2, 0.3
    m = pitch_rate_moment(c, w * w, rho, three_quarter_chord_arm(c, 0.0), rate)
    cm = -np.pi * c * (-rate) / (4 * w)
    assert m == pytest.approx(-0.5 * rho * w * w * c * c * cm)
    assert m < 0


def _moment_rate_derivative(line, rate=0.05):
    out = []
    for r in (rate, -rate):
        kin = line.kinematics(RotorState(azimuth=0.3, rotor_speed=OMEGA, pitch=0.0,
                                         torsion_rate=np.full((line.n_blades, line.n_per_blade), r)))
        loads = line.forces(kin, np.tile([8.0, 0.0, 0.0], (line.n_points, 1)))
        out.append(line.pitch_axis_moment(kin, loads))
    return (out[0] - out[1]) / (2 * rate)


def test_torsion_is_aerodynamically_damped_on_the_nrel5mw():
    """The NREL 5-MW's AC is ahead of the pitch axis by less than c/4: the moment to feather falls with the
    feather rate at every attached-flow section (positive damping), whereas the 3/4-chord lift term alone
    (what drove the coupled blades' torsion flutter) raises it."""
    t = nrel5mw()
    line = ActuatorLine(t, tip_loss=TipLoss.NONE, hub_loss=False, nacelle=False, tower=False)
    dm = _moment_rate_derivative(line)
    outboard = np.tile(line.sections.span > 15.0, line.n_blades)       # attached flow on the thin airfoils
    assert (dm[outboard] < 0).all()

    class LiftTermOnly(ActuatorLine):
        def pitch_axis_moment(self, kin, loads, rho=None):
            self.pitch_rate_effect = False
            try:
                return super().pitch_axis_moment(kin, loads, rho)
            finally:
                self.pitch_rate_effect = True

    old = LiftTermOnly(t, tip_loss=TipLoss.NONE, hub_loss=False, nacelle=False, tower=False)
    assert (_moment_rate_derivative(old)[outboard] > 0).all()
