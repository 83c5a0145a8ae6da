"""Six-degree-of-freedom rigid body: Newton-Euler equations in the body frame with gyroscopic terms.

State: position p of the body reference point (earth frame), Euler angles Theta = (roll, pitch, yaw) with
R = Rz(yaw) Ry(pitch) Rx(roll), and body-frame velocities nu = (v, omega) at the reference point. Kinematics
(Fossen 2011, eqs. 2.40-2.41): p_dot = R v, Theta_dot = T(Theta) omega. Kinetics about the reference point O
with the centre of mass at r_g (body frame) and inertia I_O about O (Fossen 2011, eqs. 3.42-3.47):

    m (v_dot + omega x v + omega_dot x r_g + omega x (omega x r_g)) = F
    I_O omega_dot + omega x I_O omega + m r_g x (v_dot + omega x v) = M_O

plus an added-mass matrix A (earth axes, rotated into the body frame) on the left-hand side; its Coriolis
(Munk) terms are neglected. An internal spinning part (the rotor) with constant body-frame angular momentum
h_s = I_D Omega e_shaft adds its gyroscopic moment -omega x h_s (set ``spin_momentum``). External loads are 6-vectors (force, moment about the reference point at its
current position) in earth axes; :meth:`RigidBody6DOF.gravity_load` gives the weight. Integration: classical
fourth-order Runge-Kutta on the 12 states with the load either held constant over the step (explicit coupling,
what the coupled loop does at dt = 0.01 s) or re-evaluated at every stage by a callable.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from fowt.errors import DivergenceError, InputError
from fowt.geometry import cross as _cross
from fowt.geometry import rotation_matrix  # noqa: F401 (re-exported)
from fowt.geometry import skew as _skew


def euler_rate_matrix(roll: float, pitch: float) -> np.ndarray:
    """T(Theta) with Theta_dot = T omega_body (Fossen 2011 eq. 2.41); singular at pitch = +-90 deg."""
    cr, sr = np.cos(roll), np.sin(roll)
    cp, tp = np.cos(pitch), np.tan(pitch)
    if abs(cp) < 1e-6:
        raise DivergenceError(f"Euler-angle singularity: pitch = {np.rad2deg(pitch):.2f} deg")
    return np.array([[1.0, sr * tp, cr * tp], [0.0, cr, -sr], [0.0, sr / cp, cr / cp]])


@dataclass(frozen=True)
class MassProperties:
    """Mass (kg), centre of mass (m, body frame) and inertia about the centre of mass (kg m^2, body axes)."""

    mass: float
    cm: np.ndarray
    inertia: np.ndarray

    def inertia_about(self, point) -> np.ndarray:
        """Inertia about another body-frame point (parallel-axis theorem)."""
        d = self.cm - np.asarray(point, dtype=float)
        return self.inertia + self.mass * ((d @ d) * np.eye(3) - np.outer(d, d))


def combine_mass(components: Sequence) -> MassProperties:
    """Assemble mass, centre of mass and inertia about it from components with attributes (or tuples)
    ``mass``, ``cm`` (3) and ``inertia`` (3 x 3 about their own centre of mass) -- parallel-axis theorem."""
    ms, cms, ins = [], [], []
    for c in components:
        m, cm, inertia = (c.mass, c.cm, c.inertia) if hasattr(c, "mass") else (c[-3], c[-2], c[-1])
        ms.append(float(m))
        cms.append(np.asarray(cm, dtype=float))
        ins.append(np.asarray(inertia, dtype=float).reshape(3, 3))
    mass = sum(ms)
    if not mass > 0:
        raise InputError("components.mass", mass, "a positive total mass")
    cm = sum(m * c for m, c in zip(ms, cms)) / mass
    inertia = np.zeros((3, 3))
    for m, c, i in zip(ms, cms, ins):
        d = c - cm
        inertia += i + m * ((d @ d) * np.eye(3) - np.outer(d, d))
    return MassProperties(mass=mass, cm=cm, inertia=inertia)


class RigidBody6DOF:
    """Rigid body with 6 DoF about a reference point (body-frame origin).

    mass_properties: :class:`MassProperties` (centre of mass relative to the reference point);
    added_mass: optional constant 6 x 6 about the reference point in body axes (e.g. a potential-flow matrix);
    a pose-dependent added mass (earth axes, e.g. :meth:`fowt.hydro.morison.MorisonHull.added_mass`) can be
    passed to each :meth:`advance`. ``g``: gravity (m/s^2) for :meth:`gravity_load`.
    """

    def __init__(self, mass_properties: MassProperties, *, added_mass=None, g: float = 9.80665,
                 pose=None, velocity=None, time: float = 0.0):
        mp = mass_properties
        self.mass = float(mp.mass)
        self.cm = np.asarray(mp.cm, dtype=float).copy()
        self.inertia_o = mp.inertia_about(np.zeros(3))
        Sg = _skew(self.cm)
        M = np.zeros((6, 6))
        M[:3, :3] = self.mass * np.eye(3)
        M[:3, 3:] = -self.mass * Sg
        M[3:, :3] = self.mass * Sg
        M[3:, 3:] = self.inertia_o
        self.mass_matrix = M
        self.added_mass_body = np.zeros((6, 6)) if added_mass is None else np.asarray(added_mass, float).reshape(6, 6)
        self.g = float(g)
        self.spin_momentum = np.zeros(3)   # body-frame angular momentum of spinning internal parts (kg m^2/s)
        self.x = np.zeros(12)   # p (3), Theta (3), nu (6)
        self.time = float(time)
        if pose is not None:
            self.x[:6] = np.asarray(pose, dtype=float)
        if velocity is not None:
            self.set_velocity(velocity)

    # -- state views -----------------------------------------------------------------------------------------
    @property
    def pose(self) -> np.ndarray:
        """(x, y, z, roll, pitch, yaw) of the reference point: m and rad."""
        return self.x[:6].copy()

    @property
    def body_velocity(self) -> np.ndarray:
        """(v, omega) in body axes."""
        return self.x[6:].copy()

    @property
    def velocity(self) -> np.ndarray:
        """(reference-point velocity, angular velocity), earth axes: what loads models take."""
        R = rotation_matrix(*self.x[3:6])
        return np.concatenate([R @ self.x[6:9], R @ self.x[9:12]])

    def set_velocity(self, velocity) -> None:
        """Set from (reference-point velocity, angular velocity) in earth axes."""
        v = np.asarray(velocity, dtype=float)
        R = rotation_matrix(*self.x[3:6])
        self.x[6:9] = R.T @ v[:3]
        self.x[9:12] = R.T @ v[3:]

    def transfer_load(self, load, point) -> np.ndarray:
        """A load 6-vector given about the earth point ``point`` (e.g. the rotor apex), moved to the reference
        point at its current position: same force, M_ref = M_point + (point - p) x F."""
        f = np.asarray(load, dtype=float)
        arm = np.asarray(point, dtype=float) - self.x[:3]
        return np.concatenate([f[:3], f[3:] + _cross(arm, f[:3])])

    def gravity_load(self, pose=None) -> np.ndarray:
        """Weight m g (downward, through the centre of mass) as a 6-vector about the reference point."""
        q = self.x[:6] if pose is None else np.asarray(pose, dtype=float)
        R = rotation_matrix(*q[3:6])
        F = np.array([0.0, 0.0, -self.mass * self.g])
        return np.concatenate([F, _cross(R @ self.cm, F)])

    # -- dynamics ----------------------------------------------------------------------------------------------
    def _rhs(self, x: np.ndarray, load: np.ndarray, A_earth) -> np.ndarray:
        R = rotation_matrix(*x[3:6])
        T = euler_rate_matrix(x[3], x[4])
        v, w = x[6:9], x[9:12]
        Fb = R.T @ load[:3]
        Mb = R.T @ load[3:]
        m, rg, Io = self.mass, self.cm, self.inertia_o
        rhs = np.empty(6)
        rhs[:3] = Fb - m * (_cross(w, v) + _cross(w, _cross(w, rg)))
        rhs[3:] = Mb - _cross(w, Io @ w + self.spin_momentum) - m * _cross(rg, _cross(w, v))
        M = self.mass_matrix + self.added_mass_body
        if A_earth is not None:
            Tb = np.zeros((6, 6))
            Tb[:3, :3] = Tb[3:, 3:] = R
            M = M + Tb.T @ A_earth @ Tb
        dx = np.empty(12)
        dx[:3] = R @ v
        dx[3:6] = T @ w
        dx[6:] = np.linalg.solve(M, rhs)
        return dx

    def accelerations(self, load, added_mass=None) -> np.ndarray:
        """Body-frame accelerations nu_dot for a load 6-vector (earth axes) at the current state."""
        return self._rhs(self.x, np.asarray(load, dtype=float), added_mass)[6:]

    def advance(self, dt: float, load: np.ndarray | Callable, added_mass=None) -> None:
        """Advance by ``dt`` (RK4). ``load``: 6-vector (earth axes, about the reference point) held over the
        step, or ``load(t, pose, velocity) -> 6-vector`` (velocity in earth axes) evaluated at every stage.
        ``added_mass``: 6 x 6 earth-axes matrix about the reference point for this step (or a callable of
        (t, pose) evaluated at each stage)."""
        if not dt > 0:
            raise InputError("dt", dt, "> 0 (s)")
        t0 = self.time
        x0 = self.x

        def f(t, x):
            if callable(load):
                R = rotation_matrix(*x[3:6])
                vel = np.concatenate([R @ x[6:9], R @ x[9:12]])
                F = np.asarray(load(t, x[:6].copy(), vel), dtype=float)
            else:
                F = np.asarray(load, dtype=float)
            A = added_mass(t, x[:6].copy()) if callable(added_mass) else added_mass
            return self._rhs(x, F, A)

        k1 = f(t0, x0)
        k2 = f(t0 + 0.5 * dt, x0 + 0.5 * dt * k1)
        k3 = f(t0 + 0.5 * dt, x0 + 0.5 * dt * k2)
        k4 = f(t0 + dt, x0 + dt * k3)
        x1 = x0 + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        if not np.isfinite(x1).all() or abs(x1[4]) >= 0.5 * np.pi:
            raise DivergenceError(f"rigid body diverged at t = {t0 + dt:.4f} s (pose {x1[:6]})")
        self.x = x1
        self.time = t0 + dt

    # -- checkpoint ------------------------------------------------------------------------------------------
    def set_spin(self, inertia: float, speed: float, axis) -> None:
        """Gyroscopic part of a spinning rotor: h_s = inertia * speed * axis (body frame; e.g. the drivetrain
        inertia, the rotor speed in rad/s and the shaft axis). Its moment -omega x h_s acts from the next step."""
        a = np.asarray(axis, dtype=float)
        self.spin_momentum = float(inertia) * float(speed) * a / np.linalg.norm(a)

    def state(self) -> dict:
        return {"x": self.x.copy(), "time": np.array(self.time), "spin_momentum": self.spin_momentum.copy()}

    def load_state(self, state: dict) -> None:
        x = np.asarray(state["x"], dtype=float)
        if x.shape != (12,):
            raise InputError("state.x", f"shape {x.shape}", "12 rigid-body states")
        self.x = x.copy()
        self.time = float(state["time"])
        self.spin_momentum = np.asarray(state.get("spin_momentum", np.zeros(3)), dtype=float).copy()
