"""Shen's tip factor needs the free-stream tip-speed ratio: the actuator line with BEM's induction and Shen's
correction reproduces the Shen-corrected BEM when given the free wind, and refuses to guess it."""

import numpy as np
import pytest

from fowt.alm import TipLoss
from fowt.alm.bem import bem_rotor
from fowt.alm.line import ActuatorLine, RotorState
from fowt.cases.presets import nrel5mw
from fowt.errors import InputError

OMEGA = 12.1 * np.pi / 30
V = 11.4


def _line_and_inflow(tip_loss=TipLoss.SHEN):
    t = nrel5mw()
    bem = bem_rotor(t, V, OMEGA, 0.0, tip_loss=TipLoss.SHEN, hub_loss=True)
    line = ActuatorLine(t, tip_loss=tip_loss, hub_loss=True, nacelle=False, tower=False)
    kin = line.kinematics(RotorState(azimuth=0.3, rotor_speed=OMEGA))
    u = np.tile([V, 0.0, 0.0], (line.n_points, 1)) + line.induced_velocity(kin, bem, V)
    return line, kin, u, bem


def test_shen_with_the_free_wind_reproduces_bem_at_rated():
    """BEM with tip_loss='shen' (Prandtl's F in the momentum balance, Shen's F1 on the coefficients at the
    free-stream TSR Omega R / V = 7.0); the line, fed BEM's induced velocity and the free wind, applies the same
    F1 and gets BEM's thrust and power (within 1 %; tilt and precone only spread the blades' inflow)."""
    line, kin, u, bem = _line_and_inflow()
    loads = line.forces(kin, u, wind_speed=V)
    it = line.integrals(kin, loads)
    assert loads.tsr == pytest.approx(OMEGA * line.geometry.tip_radius / V, rel=1e-12)
    assert it.thrust == pytest.approx(bem.thrust, rel=0.01)
    assert it.power == pytest.approx(bem.power, rel=0.01)


def test_shen_without_a_reference_speed_is_refused():
    """The mean sampled axial velocity is the induced one (TSR 9.2 instead of 7.0 at rated: -8 % in thrust and
    power); the line does not fall back to it."""
    line, kin, u, _ = _line_and_inflow()
    with pytest.raises(InputError, match="wind_speed"):
        line.forces(kin, u)
    # other tip-loss models do not need it
    line_p, kin_p, u_p, _ = _line_and_inflow(tip_loss=TipLoss.PRANDTL)
    assert np.isfinite(line_p.forces(kin_p, u_p).force).all()
