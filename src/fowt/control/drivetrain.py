"""Drivetrain: the one-degree-of-freedom rigid drivetrain (rotor + gearbox + generator on the low-speed shaft)
and the two-inertia torsional drivetrain of ElastoDyn (:class:`TorsionalDrivetrain`; in the coupled loop with
``structure.drivetrain: torsional``).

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

from fowt._jit import helper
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

    def generator_power(self, generator_torque, generator_speed):
        """Electrical power P_G = eta_gen M_gen Omega_gen (W)."""
        return self.generator_efficiency * np.asarray(generator_torque, dtype=float) * np.asarray(
            generator_speed, dtype=float)


@helper
def rigid_step(locked, omega0, azimuth0, aero_torque, generator_torque, dt, inertia, gearbox_ratio,
               gearbox_efficiency):
    """(Omega, azimuth) of the rigid drivetrain after one step with the torques held over it:
    I_D dOmega/dt = Q_aero - N Q_gen / eta_gb (explicit Euler), the azimuth by the trapezoidal rule of the two
    speeds, in [0, 2 pi); ``locked``: the speed held. One function for :meth:`Drivetrain.step` and the fused
    chunk (fowt.coupling._step_kernel), which then agree bit for bit."""
    omega1 = omega0 if locked else omega0 + dt * (
        aero_torque - gearbox_ratio * generator_torque / gearbox_efficiency) / inertia
    return omega1, (azimuth0 + 0.5 * dt * (omega0 + omega1)) % (2.0 * math.pi)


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
        omega1, azimuth1 = rigid_step(self.locked, self.rotor_speed, self.azimuth, aero_torque, generator_torque, dt,
                                      p.inertia, p.gearbox_ratio, p.gearbox_efficiency)
        if not math.isfinite(omega1):
            from fowt.errors import DivergenceError

            raise DivergenceError(f"drivetrain rotor speed became {omega1} at t = {self.time + dt:.4f} s")
        self.rotor_speed = omega1
        self.azimuth = azimuth1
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


@dataclass(frozen=True)
class TorsionalDrivetrainParameters:
    """Two-inertia drivetrain with a torsional low-speed shaft (ElastoDyn's DrTrDOF + GenDOF).

    rotor_inertia J_r (kg m^2, rotor about the shaft), generator_inertia J_g (kg m^2, about the high-speed
    shaft), gearbox_ratio N, shaft_stiffness k (N m/rad, ElastoDyn DTTorSpr) and shaft_damping c (N m s/rad,
    DTTorDmp) on the low-speed side, efficiencies as :class:`DrivetrainParameters`."""

    rotor_inertia: float
    generator_inertia: float
    gearbox_ratio: float
    shaft_stiffness: float
    shaft_damping: float = 0.0
    gearbox_efficiency: float = 1.0
    generator_efficiency: float = 0.944

    def __post_init__(self):
        v.positive(self.rotor_inertia, "drivetrain.rotor_inertia")
        v.positive(self.generator_inertia, "drivetrain.generator_inertia")
        v.positive(self.gearbox_ratio, "drivetrain.gearbox_ratio")
        k = float(self.shaft_stiffness)
        if not (math.isfinite(k) and k > 0):
            raise InputError("drivetrain.shaft_stiffness", k, "a finite torsional spring > 0 (N m/rad; ElastoDyn "
                             "DTTorSpr), or the rigid Drivetrain")
        v.positive(self.shaft_damping, "drivetrain.shaft_damping", allow_zero=True)
        for name in ("gearbox_efficiency", "generator_efficiency"):
            x = v.finite(getattr(self, name), f"drivetrain.{name}")
            if not 0 < x <= 1:
                raise InputError(f"drivetrain.{name}", x, "a fraction in (0, 1] (not a percentage)")

    @classmethod
    def from_turbine(cls, turbine) -> "TorsionalDrivetrainParameters":
        """From a :class:`fowt.cases.turbine.Turbine` (its ElastoDyn DTTorSpr / DTTorDmp / GenIner)."""
        d = turbine.drivetrain
        return cls(rotor_inertia=turbine.rotor_inertia, generator_inertia=d.generator_inertia,
                   gearbox_ratio=d.gearbox_ratio, shaft_stiffness=d.shaft_stiffness, shaft_damping=d.shaft_damping,
                   gearbox_efficiency=d.gearbox_efficiency, generator_efficiency=d.generator_efficiency)

    @property
    def generator_inertia_lss(self) -> float:
        """N^2 J_g: the generator inertia seen from the low-speed shaft (kg m^2)."""
        return self.gearbox_ratio ** 2 * self.generator_inertia

    @property
    def natural_frequency(self) -> float:
        """Undamped free-free torsional frequency sqrt(k (1/J_r + 1/(N^2 J_g))) (rad/s) of the two inertias on
        the shaft spring (the rotor's rigid-body rotation is the other, zero, eigenvalue)."""
        return math.sqrt(self.shaft_stiffness * (1.0 / self.rotor_inertia + 1.0 / self.generator_inertia_lss))

    @property
    def damping_ratio(self) -> float:
        """c (1/J_r + 1/(N^2 J_g)) / (2 omega_n): the shaft damper's fraction of critical."""
        mu = 1.0 / self.rotor_inertia + 1.0 / self.generator_inertia_lss
        return self.shaft_damping * mu / (2.0 * self.natural_frequency)


def torsional_step(pg, x, m_aero, m_gen, out):
    """One held-torque step of the torsional drivetrain: out = Phi x + Gamma (m_aero, m_gen), pg = [Phi | Gamma]
    (4 x 6), the azimuth out[0] wrapped to [0, 2 pi). Scalar sums in a fixed order: the per-step path and the
    fused chunk (:mod:`fowt.coupling._step_kernel`) call this one function (compiled in
    :mod:`fowt.control._kernel`) and get the same bits. Returns False when the new state is not finite."""
    for i in range(4):
        s = ((pg[i, 0] * x[0] + pg[i, 1] * x[1]) + pg[i, 2] * x[2]) + pg[i, 3] * x[3]
        out[i] = s + (pg[i, 4] * m_aero + pg[i, 5] * m_gen)
    ok = True
    for i in range(4):
        if not math.isfinite(out[i]):
            ok = False
    if ok:
        out[0] = out[0] % (2.0 * math.pi)
    return ok


class TorsionalDrivetrain:
    """Rotor and generator on a torsional low-speed shaft (ElastoDyn's drivetrain DOFs; Jonkman et al. 2009,
    NREL/TP-500-38060 Sec. 5)::

        J_r dOmega_r/dt         = M_aero - M_lss
        N^2 J_g dOmega_g/dt     = M_lss - N M_gen / eta_gb
        M_lss = k delta + c (Omega_r - Omega_g),   d delta/dt = Omega_r - Omega_g

    with Omega_g the generator speed on the low-speed side (the high-speed shaft turns at N Omega_g) and delta
    the shaft twist. The torques are held over a step (zero-order hold, as the loop delivers them) and the
    linear system is advanced by its exact discretisation (augmented matrix exponential, Van Loan 1978), so the
    step is exact for held torques at any dt and unconditionally stable. ``lss_torque`` is ElastoDyn's RotTorq.
    Same interface as :class:`Drivetrain` (``rotor_speed``, ``azimuth``, ``generator_speed``, ``step``).
    """

    def __init__(self, params: TorsionalDrivetrainParameters, rotor_speed: float, azimuth: float = 0.0,
                 twist: float = 0.0):
        self.params = params
        omega = v.finite(rotor_speed, "rotor_speed")
        if omega < 0:
            raise InputError("rotor_speed", rotor_speed, "a non-negative rotor speed (rad/s)")
        #: state (azimuth, shaft twist, rotor speed, generator speed on the LSS side)
        self.x = np.array([float(azimuth), v.finite(twist, "twist"), omega, omega])
        self.time = 0.0
        self.aero_torque = 0.0
        self.generator_torque = 0.0
        self._dt = None
        self._phi = self._gam = None
        self._pg = None

    #: never locked (the prescribed-speed case keeps the rigid drivetrain); the same attribute as Drivetrain's
    locked = False

    # -- the linear system x' = A x + B u, u = (M_aero, M_gen) ------------------------------------------------
    def matrices(self) -> tuple[np.ndarray, np.ndarray]:
        p = self.params
        jr, jg = p.rotor_inertia, p.generator_inertia_lss
        k, c, n = p.shaft_stiffness, p.shaft_damping, p.gearbox_ratio
        A = np.array([[0.0, 0.0, 1.0, 0.0],
                      [0.0, 0.0, 1.0, -1.0],
                      [0.0, -k / jr, -c / jr, c / jr],
                      [0.0, k / jg, c / jg, -c / jg]])
        B = np.array([[0.0, 0.0], [0.0, 0.0], [1.0 / jr, 0.0], [0.0, -n / (p.gearbox_efficiency * jg)]])
        return A, B

    def _discrete(self, dt: float):
        if self._dt != dt:
            from scipy.linalg import expm

            A, B = self.matrices()
            M = np.zeros((6, 6))
            M[:4, :4], M[:4, 4:] = A * dt, B * dt
            E = expm(M)
            self._phi, self._gam, self._dt = E[:4, :4], E[:4, 4:], dt
            self._pg = np.ascontiguousarray(E[:4, :])
        return self._phi, self._gam

    def step_matrix(self, dt: float) -> np.ndarray:
        """[Phi | Gamma] (4 x 6) of the exact held-torque step over ``dt`` (:func:`torsional_step`)."""
        self._discrete(float(dt))
        return self._pg

    # -- state ------------------------------------------------------------------------------------------------
    @property
    def rotor_speed(self) -> float:
        return float(self.x[2])

    @property
    def azimuth(self) -> float:
        return float(self.x[0] % (2.0 * math.pi))

    @property
    def twist(self) -> float:
        return float(self.x[1])

    @property
    def generator_speed(self) -> float:
        """High-speed-shaft speed N Omega_g (rad/s)."""
        return self.params.gearbox_ratio * float(self.x[3])

    @property
    def lss_torque(self) -> float:
        """Low-speed-shaft torque k delta + c (Omega_r - Omega_g) (N m; ElastoDyn RotTorq)."""
        p = self.params
        return p.shaft_stiffness * float(self.x[1]) + p.shaft_damping * float(self.x[2] - self.x[3])

    def set_static_twist(self, aero_torque: float) -> None:
        """Start twisted under a steady torque: delta = M_aero / k, both speeds equal."""
        self.x[1] = float(aero_torque) / self.params.shaft_stiffness
        self.x[3] = self.x[2]

    def step(self, dt: float, aero_torque: float, generator_torque: float) -> None:
        """Advance by ``dt`` with the aerodynamic (LSS) and generator (HSS) torques held over the step."""
        if not dt > 0:
            raise InputError("dt", dt, "a positive time step (s)")
        pg = self.step_matrix(dt)
        x = np.empty(4)
        if not _select_step()(pg, self.x, float(aero_torque), float(generator_torque), x):
            from fowt.errors import DivergenceError

            raise DivergenceError(f"torsional drivetrain state became {x} at t = {self.time + dt:.4f} s")
        self.x = x
        self.time += dt
        self.aero_torque = float(aero_torque)
        self.generator_torque = float(generator_torque)

    @property
    def generator_omega(self) -> float:
        """Generator speed seen from the low-speed shaft, Omega_g (rad/s): the high-speed shaft turns at N Omega_g."""
        return float(self.x[3])

    def outputs(self) -> dict:
        p = self.params
        return {"rotor_speed": self.rotor_speed, "generator_speed": self.generator_speed, "azimuth": self.azimuth,
                "rotor_torque": self.aero_torque, "lss_torque": self.lss_torque, "twist": self.twist,
                "generator_torque": self.generator_torque, "rotor_power": self.aero_torque * self.rotor_speed,
                "generator_power": p.generator_efficiency * self.generator_torque * self.generator_speed}

    def state(self) -> dict:
        return {"x": self.x.copy(), "time": np.array(self.time), "aero_torque": np.array(self.aero_torque),
                "generator_torque": np.array(self.generator_torque)}

    def load_state(self, state: dict) -> None:
        for k in ("x", "time", "aero_torque", "generator_torque"):
            if k not in state:
                raise InputError(f"drivetrain state '{k}'", None, "a torsional-drivetrain checkpoint from state()")
        self.x = np.array(state["x"], dtype=float)
        self.time = float(state["time"])
        self.aero_torque = float(state["aero_torque"])
        self.generator_torque = float(state["generator_torque"])


def _select_step():
    """The compiled :func:`torsional_step` unless ``FOWT_KERNELS=0`` (then this module's Python function)."""
    from fowt import _jit

    if not _jit.KERNELS:
        return torsional_step
    from fowt.control._kernel import torsional_step as compiled

    return compiled
