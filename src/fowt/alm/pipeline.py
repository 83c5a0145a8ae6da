"""The actuator-line force pipeline: sample -> forces -> corrections -> spread.

One step (``ForcePipeline.step``) runs the stages in this order::

    kin  = line.kinematics(state)                 # positions / velocities of force and velocity points
    u    = flow.sample(kin.velocity_positions)    # any object with sample(points) and spread(points, f, eps)
    load = line.forces(kin, u)                    # blade elements (shared velocity triangle) + drag points
    for c in corrections:                         # e.g. the filtered lifting-line correction
        u    = u + c(line, kin, u, load, eps)     # a velocity correction at the points ...
        load = line.forces(kin, u)                # ... and the forces again
    flow.spread(kin.positions, -load.force, eps)  # the body force on the fluid is minus the force on the turbine

A correction is any callable ``(line, kin, u, loads, eps) -> du (N, 3)``; stateful corrections also expose
``state()`` / ``load_state()`` (the pipeline collects them for checkpoints), and those that need the final
loads of the step (the forces spread) expose ``observe_loads(line, loads)``, called once per step.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numpy as np

from fowt.alm.line import ActuatorLine, Kinematics, PointLoads, RotorIntegrals, RotorState
from fowt.errors import InputError


@dataclass(frozen=True, eq=False)
class StepResult:
    """What one pipeline step produced: kinematics, sampled and corrected velocities (N, 3), loads, integrals
    and the kernel widths used (N,)."""

    kinematics: Kinematics
    u_sampled: np.ndarray
    u: np.ndarray
    loads: PointLoads
    integrals: RotorIntegrals
    eps: np.ndarray


class FilteredLiftingLineCorrection:
    """Filtered lifting-line correction of the actuator line (Martinez-Tossas & Meneveau 2019, J. Fluid Mech.
    863:269, eqs. 4.5-4.8): the velocity induced at each blade point by the trailing vorticity of a Gaussian
    lifting line of width eps, ``u^eps(z) = -1/(4 pi) sum_b dG_b / (z - z_b) [1 - exp(-(z - z_b)^2 / eps^2)]``,
    is computed for the kernel actually used and for the optimal one (``eps_opt = optimal_factor * chord``); the
    difference is added along the lift direction. Trailing vortices of strength dG_b leave the element
    boundaries (G = 0 beyond root and tip). ``relaxation`` under-relaxes the correction's magnitude from step to
    step (their section 5 uses 0.1-0.3); its direction is the lift direction of the current blade frame.

    The one correction of fowt: the validation harness (a :class:`ForcePipeline` stage), the coupled built-in LES
    (:class:`fowt.coupling.les.LESFlow`) and the external-CFD path (:class:`fowt.coupling.external.
    ExternalFlow`) all call :meth:`observe` with the forces spread and :meth:`velocity` for the next sample.

    :meth:`observe` takes the *full* relative velocities of the actuator points, W = u - v_point with v_point the
    :class:`~fowt.alm.line.Kinematics` velocities the forces use (platform translation and rotation, rotor
    rotation, pitch rate, blade deflection rates), and the blade forces of those W: the lift per unit span
    L' = f . e_L / dr (e_L normal to W in the blade cross-section), the bound circulation G = L' / (rho |W|)
    (Kutta-Joukowski; equal to 1/2 |W| c cl F of the section) and the inflow angle phi = atan2(W_n, W_t).
    The circulation is that of the *corrected* forces of the previous step (the forces actually spread, as in
    the paper's algorithm and AMR-Wind's FLLC). Taking G from the uncorrected loads of the current step instead
    (G before the correction's own downwash) over-estimates G where the correction is large, so the converged
    correction is too strong (measured: -1.4 % power, -0.8 % thrust at eps = 2 R/8 on the NREL 5-MW).
    State: the relaxed correction magnitude, that circulation and inflow angle.
    """

    def __init__(self, optimal_factor: float = 0.25, relaxation: float = 0.3):
        if not 0 < relaxation <= 1:
            raise InputError("relaxation", relaxation, "a factor in (0, 1]")
        if optimal_factor <= 0:
            raise InputError("optimal_factor", optimal_factor, "> 0 (eps_opt / chord, about 0.25)")
        self.optimal_factor = float(optimal_factor)
        self.relaxation = float(relaxation)
        self._du: np.ndarray | None = None        # relaxed magnitude along the lift direction (B * n,)
        self._gamma: np.ndarray | None = None     # (B, n)
        self._phi: np.ndarray | None = None       # (B * n,)
        #: the relative velocities (B * n, 3) of the last :meth:`observe` (what the circulation was computed with)
        self.relative_velocity: np.ndarray | None = None

    @staticmethod
    def lift_direction(kin: Kinematics, phi: np.ndarray, blade: slice) -> np.ndarray:
        """Unit lift direction (B * n, 3) of the blade points for inflow angles phi: cos(phi) e_n + sin(phi) e_t,
        normal to W = W_n e_n - W_t e_t and to the span."""
        return np.cos(phi)[:, None] * kin.e_n[blade] + np.sin(phi)[:, None] * kin.e_t[blade]

    def observe(self, line: ActuatorLine, kin: Kinematics, u: np.ndarray, force: np.ndarray, rho: float) -> None:
        """Circulation and inflow angle from the velocities ``u`` the forces were computed with (N, 3 or B * n, 3:
        the corrected samples at the velocity points) and the forces ON the blades ``force`` (same rows)."""
        b = line.blade
        nb = b.stop
        w = np.asarray(u, dtype=float)[:nb] - kin.velocities[b]
        e_n, e_t = kin.e_n[b], kin.e_t[b]
        ua = np.einsum("ij,ij->i", w, e_n)
        ut = -np.einsum("ij,ij->i", w, e_t)
        wmag = np.maximum(np.hypot(ua, ut), 1e-9)
        phi = np.arctan2(ua, ut)
        e_l = (ut[:, None] * e_n + ua[:, None] * e_t) / wmag[:, None]
        dr = np.tile(line.sections.dr, line.n_blades)
        lift_per_span = np.einsum("ij,ij->i", np.asarray(force, dtype=float)[:nb], e_l) / dr
        self._gamma = (lift_per_span / (float(rho) * wmag)).reshape(line.n_blades, line.n_per_blade)
        self._phi = phi
        self.relative_velocity = w

    def observe_loads(self, line: ActuatorLine, loads: PointLoads, kin: Kinematics, u: np.ndarray,
                      rho: float) -> None:
        """The final (corrected) loads of a pipeline step and the velocities they were computed with: their
        circulation drives the next step's correction."""
        self.observe(line, kin, u, loads.force, rho)

    @property
    def circulation(self) -> np.ndarray | None:
        """Bound circulation (B, n) of the last :meth:`observe` (m^2/s), or None."""
        return self._gamma

    @staticmethod
    def induced_velocity(z: np.ndarray, dz: np.ndarray, gamma: np.ndarray, eps: np.ndarray) -> np.ndarray:
        """Velocity along the lift direction induced at the points z (B, n) by the smoothed trailing
        vorticity of the circulation gamma (B, n); elements of length dz (n,); eps (B, n) per point."""
        B, n = gamma.shape
        zb = np.concatenate([z[:1] - dz[:1] / 2, z + dz / 2])                      # (n + 1,) boundaries
        g_ext = np.concatenate([np.zeros((B, 1)), gamma, np.zeros((B, 1))], axis=1)
        dG = np.diff(g_ext, axis=1)                                                # (B, n + 1)
        r = z[:, None] - zb[None, :]                                               # (n, n + 1)
        smooth = 1.0 - np.exp(-(r[None, :, :] / eps[:, :, None]) ** 2)
        return -np.einsum("bj,bij->bi", dG, smooth / r[None, :, :]) / (4.0 * np.pi)

    def velocity(self, line: ActuatorLine, kin: Kinematics, eps) -> np.ndarray:
        """The (relaxed) correction (B * n, 3) at the blade points of ``kin`` for the kernel widths ``eps`` used
        at the blade points ((N,) or (B * n,), m); zeros before the first :meth:`observe`."""
        B, n = line.n_blades, line.n_per_blade
        nb = B * n
        if self._gamma is None or self._gamma.shape != (B, n):
            return np.zeros((nb, 3))
        eps_b = np.broadcast_to(np.asarray(eps, dtype=float), (max(nb, np.size(eps)),))[:nb].reshape(B, n)
        chord = np.broadcast_to(line.sections.chord, (B, n))
        z, dz = line.sections.dist, line.sections.dr
        du = (self.induced_velocity(z, dz, self._gamma, self.optimal_factor * chord)
              - self.induced_velocity(z, dz, self._gamma, eps_b)).reshape(-1)
        if self._du is None or self._du.shape != du.shape:
            self._du = self.relaxation * du
        else:
            self._du = self._du + self.relaxation * (du - self._du)
        return self._du[:, None] * self.lift_direction(kin, self._phi, line.blade)

    def __call__(self, line: ActuatorLine, kin: Kinematics, u: np.ndarray, loads: PointLoads,
                 eps: np.ndarray, rho: float | None = None) -> np.ndarray:
        """The pipeline stage: du (N, 3), zero on drag points. Before any :meth:`observe` the circulation of
        ``loads`` (computed from ``u``) starts the correction."""
        B, n = line.n_blades, line.n_per_blade
        if self._gamma is None or self._gamma.shape != (B, n):
            self.observe(line, kin, u, loads.force, line.turbine.rho_air if rho is None else rho)
        du = np.zeros((line.n_points, 3))
        du[line.blade] = self.velocity(line, kin, eps)
        return du

    def state(self) -> dict[str, np.ndarray]:
        out = {} if self._du is None else {"du": self._du.copy()}
        if self._gamma is not None:
            out["gamma"] = self._gamma.copy()
            out["phi"] = self._phi.copy()
        return out

    def load_state(self, state: dict[str, np.ndarray]) -> None:
        self._du = None if "du" not in state else np.array(state["du"], dtype=float)
        self._gamma = None if "gamma" not in state else np.array(state["gamma"], dtype=float)
        self._phi = None if "phi" not in state else np.array(state["phi"], dtype=float)


Correction = Callable[[ActuatorLine, Kinematics, np.ndarray, PointLoads, np.ndarray], np.ndarray]


class ForcePipeline:
    """sample -> forces -> corrections -> spread for one :class:`ActuatorLine` (see the module docstring).

    eps: kernel width per point (scalar or (N,), m); or leave it None and give ``mesh`` (a
    :class:`~fowt.alm.grids.CartesianGrid` or :class:`~fowt.alm.grids.CellCloud`): each step then uses
    ``eps_factor`` (default 2) times the local cell size at the points' current positions.
    corrections: velocity-correction stages run in order. rho: air density (default the turbine's).
    """

    def __init__(self, line: ActuatorLine, eps=None, *, mesh=None, eps_factor: float = 2.0,
                 corrections: Sequence[Correction] = (), rho: float | None = None):
        self.line = line
        self.mesh = mesh
        self.eps_factor = float(eps_factor)
        if eps is None:
            if mesh is None:
                raise InputError("eps", None, "kernel widths (m) or a mesh to derive them from")
            self.eps = None
        else:
            e = np.broadcast_to(np.asarray(eps, dtype=float), (line.n_points,)).copy()
            if not np.isfinite(e).all() or (e <= 0).any():
                raise InputError("eps", eps, f"a positive kernel width or {line.n_points} of them (m)")
            self.eps = e
        self.corrections = list(corrections)
        self.rho = rho

    def kernel_widths(self, kin: Kinematics) -> np.ndarray:
        """The eps (N,) used for these kinematics."""
        if self.eps is not None:
            return self.eps
        return self.eps_factor * self.mesh.cell_size(kin.positions)

    def step(self, state: RotorState, flow: Any, *, wind_speed: float | None = None,
             spread: bool = True) -> StepResult:
        """Run one step against ``flow`` (``sample(points)``, ``spread(points, forces, eps)``)."""
        line = self.line
        kin = line.kinematics(state)
        eps = self.kernel_widths(kin)
        u0 = np.asarray(flow.sample(kin.velocity_positions), dtype=float)
        loads, u = self.loads(kin, u0, wind_speed=wind_speed, eps=eps)
        if spread:
            flow.spread(kin.positions, -loads.force, eps)
        return StepResult(kinematics=kin, u_sampled=u0, u=u, loads=loads, integrals=line.integrals(kin, loads),
                          eps=eps)

    def loads(self, kin: Kinematics, u: np.ndarray, *, wind_speed: float | None = None, eps=None
              ) -> tuple[PointLoads, np.ndarray]:
        """The forces and correction stages on sampled velocities ``u``; returns (loads, corrected u)."""
        eps = self.kernel_widths(kin) if eps is None else eps
        rho = self.line.turbine.rho_air if self.rho is None else float(self.rho)
        loads = self.line.forces(kin, u, wind_speed=wind_speed, rho=rho)
        for correction in self.corrections:
            u = u + correction(self.line, kin, u, loads, eps)
            loads = self.line.forces(kin, u, wind_speed=wind_speed, rho=rho)
        for correction in self.corrections:
            if hasattr(correction, "observe_loads"):
                correction.observe_loads(self.line, loads, kin, u, rho)
        return loads, u

    def state(self) -> dict[str, np.ndarray]:
        out = {}
        for i, c in enumerate(self.corrections):
            if hasattr(c, "state"):
                out.update({f"correction{i}/{k}": v for k, v in c.state().items()})
        return out

    def load_state(self, state: dict[str, np.ndarray]) -> None:
        for i, c in enumerate(self.corrections):
            if hasattr(c, "load_state"):
                prefix = f"correction{i}/"
                c.load_state({k[len(prefix):]: v for k, v in state.items() if k.startswith(prefix)})
