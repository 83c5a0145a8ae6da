"""The filtered lifting-line correction inside a CFD flow model of the coupled loop.

The coupled loop computes the actuator-line forces in its rotor slot (:class:`fowt.coupling.components.
ActuatorRotor`), not through :class:`fowt.alm.pipeline.ForcePipeline`, so the CFD flow models (the built-in LES,
:class:`fowt.coupling.les.LESFlow`, and the external CFD, :class:`fowt.coupling.external.ExternalFlow`) run
the correction on the fowt side: :class:`LoopCorrection` holds the one correction of fowt
(:class:`fowt.alm.pipeline.FilteredLiftingLineCorrection`, Martinez-Tossas & Meneveau 2019) and

* :meth:`LoopCorrection.apply` adds its velocity to the samples at the blade points (from the circulation of the
  forces last spread, along the lift direction of the current blade frame);
* :meth:`LoopCorrection.observe` hands it the forces spread and the velocities those forces were computed with:
  the correction's relative velocities are the full ones of the actuator points, W = u - v_point with v_point
  the :class:`fowt.alm.line.Kinematics` velocities the forces use (platform translation and rotation, rotor
  rotation, pitch rate, blade deflection rates), taken from the loop's observation (``RotorObservation.
  kinematics``).

The correction is one coupling step behind the forces (the pipeline applies it within the step); with
under-relaxation 0.3 the lag is immaterial (the converged correction is the same).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fowt.errors import InputError


@dataclass(frozen=True)
class BladeRows:
    """The blade rows of an actuator line's point set, as :class:`FilteredLiftingLineCorrection` needs them."""

    n_blades: int
    n_per_blade: int
    sections: object
    blade: slice


class LoopCorrection:
    """:class:`fowt.alm.pipeline.FilteredLiftingLineCorrection` for the blade points of the coupled loop.

    The blade points are the first ``n_points`` = B x n of every sample and spread (the loop's order); a
    sample or spread whose first rows are not the observed blade points is left alone."""

    def __init__(self, turbine, n_points: int, *, relaxation: float = 0.3, optimal_factor: float = 0.25):
        from fowt.alm.blade import blade_sections
        from fowt.alm.pipeline import FilteredLiftingLineCorrection

        sections = blade_sections(turbine, n_points)
        B = int(turbine.geometry.n_blades)
        n = len(sections.chord)
        self.rows = BladeRows(B, n, sections, slice(0, B * n))
        self.n_points = B * n
        self.correction = FilteredLiftingLineCorrection(optimal_factor=optimal_factor, relaxation=relaxation)
        #: the correction (B * n, 3) added by the last :meth:`apply` (m/s), or None
        self.du: np.ndarray | None = None
        self._u: np.ndarray | None = None      # the corrected samples at the blade points of this step
        self._kin = None

    def _kinematics(self, obs, points: np.ndarray, name: str):
        kin = None if obs is None else getattr(obs, "kinematics", None)
        nb = self.n_points
        if kin is None or points.shape[0] < nb:
            return None
        vp = kin.velocity_positions if name == "velocity" else kin.positions
        if vp.shape[0] < nb or not np.array_equal(points[:nb], vp[:nb]):
            return None
        return kin

    def apply(self, obs, points: np.ndarray, u: np.ndarray, eps) -> None:
        """Add the correction to ``u`` (N, 3, in place) at the blade velocity points of ``obs``; ``eps``: the
        kernel widths (m) the flow model spreads the blade points with (the last spread's)."""
        kin = self._kinematics(obs, points, "velocity")
        if kin is None:
            return
        nb = self.n_points
        if eps is not None:
            du = self.correction.velocity(self.rows, kin, np.asarray(eps, dtype=float)[:nb])
            u[:nb] += du
            self.du = du
        self._u = u[:nb].copy()
        self._kin = kin

    def observe(self, obs, points: np.ndarray, forces_on_fluid: np.ndarray, rho: float) -> None:
        """The forces spread at the blade points of the step (on the fluid: minus those on the blades), whose
        velocities :meth:`apply` saw: their circulation drives the next correction."""
        kin = self._kinematics(obs, points, "force")
        if kin is None or self._u is None or kin is not self._kin:
            return
        nb = self.n_points
        f = -np.asarray(forces_on_fluid, dtype=float)[:nb]
        if f.shape != (nb, 3):
            raise InputError("forces", f.shape, f"({nb}, 3) blade point forces")
        self.correction.observe(self.rows, kin, self._u, f, rho)
        self._u = None

    @property
    def relative_velocity(self) -> np.ndarray | None:
        """W (B * n, 3) of the last :meth:`observe`: the corrected sample minus the point velocity."""
        return self.correction.relative_velocity

    def state(self) -> dict[str, np.ndarray]:
        return {f"fllc_{k}": v for k, v in self.correction.state().items()}

    def load_state(self, state: dict[str, np.ndarray]) -> None:
        self.correction.load_state({k[5:]: v for k, v in state.items() if k.startswith("fllc_")})


def line_kernel_axes(obs, points: np.ndarray, eps: np.ndarray, eps_along_blade):
    """(axis (N, 3), eps_axis (N,)) of the line kernel (:func:`fowt.alm.projection.line_kernel`) for the loop's
    force points: on the blade points of the observed kinematics the pitch axis (deflected) and eps_axis =
    min(eps, ``eps_along_blade``) (m, scalar or per blade point), on the nacelle and tower points their own axis
    and eps_axis = eps (the isotropic kernel); (None, None) for a point set that is not the observed one."""
    kin = None if obs is None else getattr(obs, "kinematics", None)
    bp = None if obs is None else getattr(obs, "blade_points", None)
    p = np.asarray(points, dtype=float)
    if kin is None or bp is None:
        return None, None
    nb = int(bp.shape[0])
    if p.shape[0] < nb or kin.positions.shape[0] < nb or not np.array_equal(p[:nb], kin.positions[:nb]):
        return None, None
    e = np.broadcast_to(np.asarray(eps, dtype=float), (p.shape[0],))
    axis = np.zeros_like(p)
    axis[:, 0] = 1.0
    m = min(p.shape[0], kin.axis.shape[0])
    axis[:m] = kin.axis[:m]
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    ea = e.copy()
    ea[:nb] = np.minimum(e[:nb], np.broadcast_to(np.asarray(eps_along_blade, dtype=float), (nb,)))
    return axis, ea
