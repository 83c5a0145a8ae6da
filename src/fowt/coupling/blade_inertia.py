"""Inertial loads of the moving rotor frame on the elastic blades (issue 18, ``structure.blade_inertia``).

The blade beams (:mod:`fowt.struct.blades`) hold the centrifugal stiffening and in-plane softening of the spin
and take every other inertial load of the rotating frame as point loads. This module gives those loads at the
actuator points: minus the mass times the acceleration of a point carried by the rotor (rigid blades) on the
moving platform, less the spin's centripetal part (the beam's own),

    f_j = -m_j (a_O + alpha x d_j + w x (w x d_j) + 2 w x (Omega e_s x rho_j) + Omega' e_s x rho_j)

(acceleration of a point moving in a rotating frame: Goldstein, Classical Mechanics, 3rd ed., Sec. 4.10, the
platform w the frame's rate and the rotor spin the relative motion), with a_O, alpha, w the platform's
reference-point acceleration, angular acceleration and angular velocity (earth axes), d_j = r_j - r_O,
rho_j = r_j - r_apex, e_s the shaft axis, Omega and Omega' the rotor speed and its rate. The term
2 w x (Omega e_s x rho) is the blades' share of the gyroscopic moment: for three blades in the rotor plane the
moment of these loads about the apex is exactly -w x H, H = sum m rho^2 Omega e_s, the moment the coupled loop
applies to the platform (:meth:`fowt.coupling.loop.Simulation._finish_step`, step 9). Without these loads the
blades flap only under the aerodynamic and gravity loads, while the platform's pitching (1.3 m/s^2 fore-aft at
the hub in OC3 case 1's wave) and the Coriolis loads of its pitch rate act on them in ElastoDyn.

The loads are projected on each blade's coned frame (flap x_c, edge y_c; the beams take no axial point loads).
Accelerations are the backward differences of the platform velocity and rotor speed over the last coupling step
(the loads at t_n use the motion of t_n-1 -> t_n: the explicit coupling's one-step lag).
"""

from __future__ import annotations

import numpy as np

from fowt.errors import InputError


def point_masses(turbine, sections) -> np.ndarray:
    """(n,) mass of each actuator point's span element (kg): the blade's mass per length at the element centre
    times its length (``sections``: :func:`fowt.alm.blade.blade_sections`)."""
    s = turbine.blade_structure
    m = np.interp(np.asarray(sections.span, dtype=float), s.span, s.mass) * np.asarray(sections.dr, dtype=float)
    if not (np.isfinite(m).all() and (m >= 0).all()):
        raise InputError("blade_structure.mass", "non-finite or negative", "a mass per length >= 0 (kg/m)")
    return m


def inertial_point_loads(masses, positions, ref, apex, shaft, root_frames, omega_p, accel_ref, alpha_p,
                         rotor_speed, rotor_accel):
    """Flap and edge point loads (each (B, n), N) of the rotating frame's inertia (module docstring).

    masses: (n,) kg per point; positions: (B, n, 3) earth-frame points; ref: platform reference point; apex:
    rotor apex; shaft: unit shaft axis (the spin's direction); root_frames: (B, 3, 3) rows x_c, y_c, z_c;
    omega_p / accel_ref / alpha_p: platform angular velocity, reference-point acceleration and angular
    acceleration (earth axes, rad/s, m/s^2, rad/s^2); rotor_speed (rad/s) and rotor_accel (rad/s^2) about
    ``shaft``."""
    P = np.asarray(positions, dtype=float)
    if P.ndim != 3 or P.shape[2] != 3:
        raise InputError("positions", P.shape, "(n_blades, n_points, 3)")
    m = np.asarray(masses, dtype=float)
    if m.shape != (P.shape[1],):
        raise InputError("masses", m.shape, f"({P.shape[1]},) one mass per point")
    w = np.asarray(omega_p, dtype=float)
    es = np.asarray(shaft, dtype=float)
    d = P - np.asarray(ref, dtype=float)
    rho = P - np.asarray(apex, dtype=float)
    spin = np.cross(es, rho)                                          # e_s x rho
    a = (np.asarray(accel_ref, dtype=float) + np.cross(np.asarray(alpha_p, dtype=float), d)
         + np.cross(w, np.cross(w, d)) + (2.0 * float(rotor_speed)) * np.cross(w, spin)
         + float(rotor_accel) * spin)
    f = -m[None, :, None] * a
    fr = np.asarray(root_frames, dtype=float)
    flap = np.einsum("bnk,bk->bn", f, fr[:, 0])
    edge = np.einsum("bnk,bk->bn", f, fr[:, 1])
    return flap, edge


class BladeInertia:
    """The coupled loop's state for :func:`inertial_point_loads`: the point masses and the platform velocity
    and rotor speed of the previous step (their backward differences are the accelerations)."""

    def __init__(self, masses):
        self.masses = np.asarray(masses, dtype=float)
        self.prev_velocity: np.ndarray | None = None
        self.prev_rotor_speed = 0.0

    def loads(self, kin, vel, rotor_speed: float, dt: float, n_blades: int):
        """(flap, edge) inertial point loads at the state of ``kin`` (the loop's rotor kinematics) with the
        platform velocity ``vel`` (6, earth axes) and ``rotor_speed``; then remembers them for the next step."""
        vel = np.asarray(vel, dtype=float)
        if self.prev_velocity is None:
            acc = np.zeros(6)
            om_dot = 0.0
        else:
            acc = (vel - self.prev_velocity) / dt
            om_dot = (float(rotor_speed) - self.prev_rotor_speed) / dt
        alm = kin.alm
        n = self.masses.size
        P = np.asarray(alm.positions)[:n_blades * n].reshape(n_blades, n, 3)
        out = inertial_point_loads(self.masses, P, alm.ref, alm.apex, alm.shaft, alm.root_frames, vel[3:], acc[:3],
                                   acc[3:], rotor_speed, om_dot)
        self.prev_velocity = vel.copy()
        self.prev_rotor_speed = float(rotor_speed)
        return out

    def state(self) -> dict:
        have = self.prev_velocity is not None
        return {"have_prev": np.int64(have),
                "prev_velocity": self.prev_velocity.copy() if have else np.zeros(6),
                "prev_rotor_speed": np.float64(self.prev_rotor_speed)}

    def load_state(self, s: dict) -> None:
        self.prev_velocity = np.array(s["prev_velocity"], dtype=float) if int(s["have_prev"]) else None
        self.prev_rotor_speed = float(s["prev_rotor_speed"])


__all__ = ["BladeInertia", "inertial_point_loads", "point_masses"]
