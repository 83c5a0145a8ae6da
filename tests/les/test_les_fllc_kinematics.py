"""The coupled LES's lifting-line correction sees the full relative velocities of the actuator points (issue 17):
under a prescribed platform pitch oscillation (3 deg, 10 s) its W is the relative velocity the forces use, and
differs from the rigid-rotor W = u - (v_hub + Omega x r) by the platform's rotation omega_p x (x - x_hub)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from fowt.alm import TipLoss

AMPLITUDE = np.deg2rad(3.0)
PERIOD = 10.0


class PrescribedPitch:
    """A platform slot moving in pitch only, theta(t) = A sin(2 pi t / T) about the still-water reference point
    (the loop's platform interface: pose, velocity, advance, wave_elevation, tensions)."""

    n_lines = 0

    def __init__(self):
        self.t = 0.0

    def pose(self):
        return np.array([0.0, 0.0, 0.0, 0.0, AMPLITUDE * np.sin(2 * np.pi * self.t / PERIOD), 0.0])

    def velocity(self):
        w = 2 * np.pi / PERIOD
        return np.array([0.0, 0.0, 0.0, 0.0, AMPLITUDE * w * np.cos(w * self.t), 0.0])

    def advance(self, dt, t, load):
        self.t = t + dt

    def wave_elevation(self, t):
        return 0.0

    def tensions(self):
        return np.zeros(0)


def test_correction_uses_the_force_relative_velocities_under_platform_pitch(tmp_path):
    from fowt.alm import _kernel as K
    from fowt.cases.case import load_case
    from fowt.cases.oc3 import oc3_case
    from fowt.coupling.components import build_simulation

    c = oc3_case(1, model="les", duration=2.0)
    c = dataclasses.replace(c, dt=0.05, platform=dataclasses.replace(c.platform, name="fixed"),
                            structure=dataclasses.replace(c.structure, elastic_blades=False),
                            control=dataclasses.replace(c.control, enabled=False),
                            aero=dataclasses.replace(c.aero, n_points=12))
    c.write(tmp_path)
    (tmp_path / "les.yaml").write_text("cells_per_radius: 3\nflow_dt: 0\n")     # R/3, the flow every step
    sim = build_simulation(load_case(tmp_path))
    sim.platform = PrescribedPitch()
    flow, rotor = sim.flow, sim.rotor
    nb = rotor.n_blades * rotor.n_points
    checked = 0
    for _ in range(20):                                   # 1 s: platform pitch rate 0.033 .. 0.027 rad/s
        omega_p = sim.platform.velocity()[3:]
        sim.step()
        obs = flow._obs
        kin = obs.kinematics
        w = flow.fllc.relative_velocity
        if flow.fllc.du is None:
            continue
        # the relative velocities the force kernel used: its axial and tangential components per section
        so = rotor._fast.so
        ua = np.einsum("ij,ij->i", w, kin.e_n[:nb])
        ut = -np.einsum("ij,ij->i", w, kin.e_t[:nb])
        scale = np.abs(so[K.SO_UT]).max()
        assert np.abs(ua - so[K.SO_UA]).max() < 1e-12 * scale
        assert np.abs(ut - so[K.SO_UT]).max() < 1e-12 * scale
        # the rigid-rotor relative velocity (hub velocity + Omega x r) misses the platform's rotation about the hub
        p = kin.positions[:nb]
        u = w + kin.velocities[:nb]                       # the corrected sample at the blade points
        v_hub = np.cross(omega_p, obs.hub)                # the apex's velocity (reference point at rest, origin)
        v_rigid = v_hub + obs.rotor_speed * np.cross(obs.shaft, p - obs.hub)
        rot = np.cross(omega_p, p - obs.hub)
        assert np.abs((u - v_rigid) - w - rot).max() < 1e-12 * scale
        assert np.abs(rot).max() > 1.5                    # ~0.03 rad/s x 63 m at the tips: not negligible
        checked += 1
    assert checked >= 15
    assert np.abs(flow.fllc.du).max() > 0.05              # the correction is on (m/s)
    assert sim.rotor.line.tip_loss is TipLoss.NONE        # ... and no tip factor on top of it
