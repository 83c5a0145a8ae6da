"""The coupled static start (``structure.start_static``) is the blade's aeroelastic steady state: it matches
``fowt blade-static`` (BEM loads <-> the same beam) at the same operating point."""

import json

import numpy as np
import pytest

pytest.importorskip("fowt.alm.line")
pytest.importorskip("fowt.struct.blades")

from fowt.alm import TipLoss  # noqa: E402
from fowt.cases.case import AeroSpec, Case, ControlSpec, PlatformSpec, StructureSpec, WindSpec  # noqa: E402
from fowt.cli import main  # noqa: E402
from fowt.coupling.components import build_simulation  # noqa: E402


def test_coupled_static_start_matches_blade_static(capsys):
    """NREL 5-MW, fixed, uniform 11.4 m/s, 12.1 rpm, pitch 0, 30 elements. The actuator line with the BEM
    induction carries the BEM loads, so the tip deflections agree with ``blade-static`` (edge along y_c,
    against the rotation: negative under the driving torque) to the effects the coupled model adds and
    blade-static leaves out: the deflected section frame and the 5 deg shaft tilt (blade-to-blade spread ~2 %;
    the blade mean is compared)."""
    rpm = 12.1
    case = Case(turbine="nrel5mw", wind=WindSpec(speed=11.4, shear_exponent=0.0),
                control=ControlSpec(enabled=False, rotor_speed=rpm * np.pi / 30, pitch=0.0),
                platform=PlatformSpec(name="fixed"), aero=AeroSpec(nacelle=False, tower=False),
                structure=StructureSpec(n_elements=30, start_static=True))
    sim = build_simulation(case)
    sim.initialise()
    assert main(["blade-static", "--turbine", "nrel5mw", "--wind", "11.4", "--rpm", str(rpm), "--pitch", "0",
                 "--elements", "30", "--json"]) == 0
    ref = json.loads(capsys.readouterr().out)
    tips = sim.tips
    assert ref["tip_edge_m"] < -0.1
    assert np.mean(tips["tip_flap"]) == pytest.approx(ref["tip_flap_m"], rel=0.03)
    assert np.mean(tips["tip_edge"]) == pytest.approx(ref["tip_edge_m"], rel=0.03)
    assert np.mean(tips["tip_torsion_deg"]) == pytest.approx(ref["tip_torsion_deg"], abs=0.1)


def test_blade_gravity_is_given_in_the_coned_frame():
    """At azimuth 90 deg blade 1 is horizontal and moving down (the rotor turns clockwise seen from upwind):
    gravity points along the rotation, i.e. along -y_c, so the beam's edge (y_c) component is -g cos(tilt)."""
    from fowt.cases.presets import nrel5mw
    from fowt.coupling.components import ActuatorRotor

    t = nrel5mw()
    rotor = ActuatorRotor(t, nacelle=False, tower=False)
    kin = rotor.kinematics(np.zeros(6), np.zeros(6), np.pi / 2, 1.2, 0.0, rotor.zero_deformation())
    g = rotor.gravity_in_blade_frames(kin)
    assert g[0, 1] == pytest.approx(-9.80665 * np.cos(t.geometry.shaft_tilt), rel=1e-9)
    assert np.linalg.norm(g, axis=1) == pytest.approx(np.full(3, 9.80665), rel=1e-12)


class _UniformFlow:
    """A CFD stand-in: the sampled wind is slowed by 'induction' (2/3 of the free stream everywhere but at the
    monitor point), while reference_wind (if given) is the undisturbed inflow."""

    def __init__(self, speed, with_reference):
        self.speed = speed
        if with_reference:
            self.reference_wind = lambda point: np.array([speed, 0.0, 0.0])

    def sample(self, points):
        u = np.zeros((len(points), 3))
        u[:, 0] = self.speed * 2.0 / 3.0
        u[-1, 0] = 0.9 * self.speed                 # the monitor point (sampled last by the loop)
        return u

    def spread(self, points, forces, eps):
        return None

    def advance(self, dt):
        return None

    def state(self):
        return {}

    def load_state(self, state):
        return None


@pytest.mark.parametrize("with_reference, expected", [(True, 11.4), (False, 0.9 * 11.4)])
def test_cfd_rotor_gets_the_free_wind_for_shen(with_reference, expected):
    """With a CFD flow model the actuator line uses Shen's tip factor; its tip-speed ratio refers to the flow
    model's reference_wind (else the monitor point), never to the induced velocities sampled at the blades."""
    case = Case(turbine="nrel5mw", model="les", wind=WindSpec(speed=11.4, shear_exponent=0.0),
                control=ControlSpec(enabled=False, rotor_speed=12.1 * np.pi / 30, pitch=0.0),
                platform=PlatformSpec(name="fixed"), aero=AeroSpec(tip_loss=TipLoss.SHEN, nacelle=False, tower=False),
                structure=StructureSpec(elastic_blades=False))
    sim = build_simulation(case, flow=_UniformFlow(11.4, with_reference))
    assert sim.rotor.line.tip_loss is TipLoss.SHEN
    seen = []
    loads = sim.rotor.loads

    def spy(rk, u, rotor_speed, pitch, deform, wind_speed=None):
        seen.append((rotor_speed, wind_speed))
        return loads(rk, u, rotor_speed, pitch, deform, wind_speed=wind_speed)

    sim.rotor.loads = spy        # the CFD flow runs the per-step path, which calls the rotor slot
    sim.step()
    omega_r = 12.1 * np.pi / 30 * sim.rotor.tip_radius
    # Shen's tip-speed ratio Omega R / U from the wind speed the rotor is given
    assert [w * sim.rotor.tip_radius / u for w, u in seen] == [pytest.approx(omega_r / expected, rel=1e-12)]
