"""One-degree-of-freedom rigid drivetrain (rotor + gearbox + generator on the low-speed shaft).

Equation of motion (Jonkman et al. 2009, NREL/TP-500-38060 eq. 7-2, with gearbox losses on the generator side)::

    I_D dOmega/dt = M_aero - N M_gen / eta_gb,      I_D = I_rotor + N^2 I_gen

with Omega the rotor (low-speed shaft) speed, M_aero the aerodynamic rotor torque, M_gen the generator
(high-speed shaft) torque, N the gearbox ratio and eta_gb the gearbox efficiency. The generator speed is
Omega_gen = N Omega and the electrical power P_G = eta_gen M_gen Omega_gen.

The drivetrain is integrated with the torques held constant over a step (zero-order hold, as a sampled
controller delivers them), which is exact for that input. A "locked" drivetrain (controllers off, fixed
speed) keeps its speed and reports the generator torque that balances the aerodynamic torque.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fowt.cases import validate as v
from fowt.errors import InputError


@dataclass(frozen=True)
class DrivetrainParameters:
    """Parameters of the rigid drivetrain: I_D (kg m^2, low-speed side), N, eta_gb, eta_gen (fractions)."""

    inertia: float
    gearbox_ratio: float
    gearbox_efficiency: float = 1.0
    generator_efficiency: float = 0.944

    def __post_init__(self):
        v.positive(self.inertia, "drivetrain.inertia")
        v.positive(self.gearbox_ratio, "drivetrain.gearbox_ratio")
        for name in ("gearbox_efficiency", "generator_efficiency"):
            x = v.finite(getattr(self, name), f"drivetrain.{name}")
            if not 0 < x <= 1:
                raise InputError(f"drivetrain.{name}", x, "a fraction in (0, 1] (not a percentage)")

    @classmethod
    def from_turbine(cls, turbine) -> "DrivetrainParameters":
        """From a :class:`fowt.cases.turbine.Turbine`: I_D = rotor inertia + N^2 generator inertia."""
        d = turbine.drivetrain
        return cls(inertia=turbine.drivetrain_inertia, gearbox_ratio=d.gearbox_ratio,
                   gearbox_efficiency=d.gearbox_efficiency, generator_efficiency=d.generator_efficiency)

    def generator_torque_balancing(self, aero_torque):
        """Generator torque (HSS, N m) that holds the rotor speed: M_gen = eta_gb M_aero / N."""
        return self.gearbox_efficiency * np.asarray(aero_torque, dtype=float) / self.gearbox_ratio

    def rotor_acceleration(self, aero_torque, generator_torque):
        """dOmega/dt = (M_aero - N M_gen / eta_gb) / I_D (rad/s^2)."""
        return (np.asarray(aero_torque, dtype=float)
                - self.gearbox_ratio * np.asarray(generator_torque, dtype=float) / self.gearbox_efficiency
                ) / self.inertia

    def generator_power(self, generator_torque, generator_speed):
        """Electrical power P_G = eta_gen M_gen Omega_gen (W)."""
        return self.generator_efficiency * np.asarray(generator_torque, dtype=float) * np.asarray(
            generator_speed, dtype=float)


class Drivetrain:
    """State of the rigid drivetrain: rotor speed Omega (rad/s) and azimuth (rad), plus the last outputs.

    ``advance(dt, aero_torque, generator_torque)`` integrates one step with the torques held over the step;
    ``locked=True`` (controllers off) keeps the speed fixed and sets the generator torque to balance.
    """

    def __init__(self, params: DrivetrainParameters, rotor_speed: float, azimuth: float = 0.0,
                 locked: bool = False):
        self.params = params
        self.rotor_speed = v.finite(rotor_speed, "rotor_speed")
        if self.rotor_speed < 0:
            raise InputError("rotor_speed", rotor_speed, "a non-negative rotor speed (rad/s)")
        self.azimuth = float(azimuth)
        self.locked = bool(locked)
        self.time = 0.0
        self.aero_torque = 0.0
        self.generator_torque = 0.0

    @property
    def generator_speed(self) -> float:
        return self.params.gearbox_ratio * self.rotor_speed

    def advance(self, dt: float, aero_torque: float, generator_torque: float | None = None) -> dict:
        """Advance by ``dt`` with ``aero_torque`` (N m, LSS) and ``generator_torque`` (N m, HSS) held over
        the step; returns :meth:`outputs` at the end of the step. ``generator_torque`` may be None only when
        the drivetrain is locked."""
        self.step(dt, aero_torque, generator_torque)
        return self.outputs()

    def step(self, dt: float, aero_torque: float, generator_torque: float | None = None) -> None:
        """:meth:`advance` without building the outputs (the coupled loop's per-step call)."""
        if not dt > 0:
            raise InputError("dt", dt, "a positive time step (s)")
        p = self.params
        if self.locked:
            generator_torque = float(p.generator_torque_balancing(aero_torque))
        elif generator_torque is None:
            raise InputError("generator_torque", None, "a generator torque (N m) for a free drivetrain")
        omega0 = self.rotor_speed
        omega1 = omega0 if self.locked else omega0 + dt * (
            aero_torque - p.gearbox_ratio * generator_torque / p.gearbox_efficiency) / p.inertia
        if not math.isfinite(omega1):
            from fowt.errors import DivergenceError

            raise DivergenceError(f"drivetrain rotor speed became {omega1} at t = {self.time + dt:.4f} s")
        self.rotor_speed = omega1
        self.azimuth = (self.azimuth + 0.5 * dt * (omega0 + omega1)) % (2.0 * math.pi)
        self.time += dt
        self.aero_torque = float(aero_torque)
        self.generator_torque = float(generator_torque)

    def outputs(self) -> dict:
        """Rotor/generator speed (rad/s), rotor/generator torque (N m) and power (W) at the current state."""
        p = self.params
        return {
            "rotor_speed": self.rotor_speed,
            "generator_speed": self.generator_speed,
            "azimuth": self.azimuth,
            "rotor_torque": self.aero_torque,
            "generator_torque": self.generator_torque,
            "rotor_power": self.aero_torque * self.rotor_speed,
            "generator_power": float(p.generator_power(self.generator_torque, self.generator_speed)),
        }

    def state(self) -> dict:
        return {k: np.array(getattr(self, k), dtype=float)
                for k in ("rotor_speed", "azimuth", "time", "aero_torque", "generator_torque")} | {
            "locked": np.array(self.locked)}

    def load_state(self, state: dict) -> None:
        for k in ("rotor_speed", "azimuth", "time", "aero_torque", "generator_torque"):
            if k not in state:
                raise InputError(f"drivetrain state '{k}'", None, "a drivetrain checkpoint from state()")
            setattr(self, k, float(state[k]))
        self.locked = bool(state.get("locked", self.locked))
