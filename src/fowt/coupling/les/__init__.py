"""The built-in LES solver (:mod:`fowt.solver`) as a flow model of the coupled loop (``model: les``).

Modules: ``settings`` (:class:`LESSettings` and the ``les.yaml`` loader), ``flow`` (the adapter
:class:`LESFlow`), ``inflow`` (turbulent box, waves and the wind over them at the inlet), ``domain`` (grid,
boundaries and solver of a case), ``default`` (the default case), ``outputs`` (VTK and PNG after a run); the
public names are re-exported here. ``validation`` (the uniform-inflow rotor harness and Glauert's channel
blockage) is not imported by a run: ``from fowt.coupling.les.validation import uniform_inflow_rotor``.

:class:`LESFlow` wraps a :class:`fowt.solver.flow.FlowSolver` and implements
:class:`fowt.coupling.flowmodel.FlowModel`:

* ``sample(points)``: trilinear interpolation of the cell-centred velocity (:func:`fowt.alm.sampling.
  sample_trilinear` on the solver's cell centres);
* ``spread(points, forces, eps)``: Gaussian projection of the point forces (Sorensen & Shen 2002,
  :mod:`fowt.alm.projection`; the line kernel on the blade points of the observed kinematics) onto the cells,
  N/m^3; the solver averages it to its staggered faces and divides by
  the face density, so the momentum equations see a force per unit mass. The kernel width is never smaller than
  ``eps_factor`` (default 2) times the local cell size (Troldborg 2008; Martinez-Tossas et al. 2015: a kernel
  below ~2 dx is not resolved and the actuator line oscillates); each kernel is re-normalised to integrate to
  its point force (kernels cut by the sea surface or a side);
* ``advance(dt)``: the solver takes ``ceil(dt / dt_stable)`` equal sub-steps with the forces held, dt_stable from
  the solver's CFL/diffusion limits times ``safety``;
* ``state()`` / ``load_state()``: the solver's arrays plus the adapter's scalars, so a restart is bit-exact.

:func:`flow_model_for_case` builds the grid, boundaries and solver for a case: the cross-section of the reference
study (384 x 504 m for the 126 m rotor) scaled by the rotor diameter, the rotor 2 D downstream of the inlet and
8.5 D of wake before the outlet sponge (11 D in all), the power-law wind profile at the inlet, a convective outlet behind a relaxation layer, slip sides and
bottom (the still-water plane), a slip top; single-phase air by default. With ``LESSettings.free_surface`` the
domain is two-phase (VOF): a water layer below the still-water level (half a wavelength deep by default, dz
fine at the surface and stretched coarse downwards), the case's second-order Stokes wave or irregular sea
(:class:`SeaInlet`, the case's JONSWAP / PM components) entering at the inlet
under the wind, a sponge of at least 1.5 wavelengths before the outlet, pressure='mg' (see ``docs/les.md``).
Either way the platform's hydrodynamics come from the Morison / potential-flow model (the spar is not a body
in the LES): the LES waves are what the wind sees.
"""

from fowt.coupling.les.default import DEFAULT_LES_DT, DEFAULT_LES_DURATION, default_les_case
from fowt.coupling.les.domain import NU_SEA_WATER, RHO_SEA_WATER, build_les_flow, flow_model_for_case, \
    free_surface_z_faces
from fowt.coupling.les.flow import LESFlow
from fowt.coupling.les.inflow import LES_GRAVITY, SeaInlet, box_field, box_inflow, case_wave, wind_over_wave_inlet
from fowt.coupling.les.outputs import summary_figure, write_les_outputs
from fowt.coupling.les.settings import (LES_BYTES_PER_CELL, REFERENCE_DIAMETER, REFERENCE_DOMAIN,
                                        ROTOR_FROM_INLET_D, SETTINGS_FILE, WAKE_LENGTH_D, LESSettings,
                                        available_memory, case_settings, check_les_memory, load_les_settings,
                                        validate_free_surface_settings)

__all__ = ["DEFAULT_LES_DT", "DEFAULT_LES_DURATION", "LES_BYTES_PER_CELL", "LES_GRAVITY", "LESFlow", "LESSettings",
           "NU_SEA_WATER", "REFERENCE_DIAMETER", "REFERENCE_DOMAIN", "RHO_SEA_WATER", "ROTOR_FROM_INLET_D",
           "SETTINGS_FILE", "SeaInlet", "WAKE_LENGTH_D", "available_memory", "box_field", "box_inflow",
           "build_les_flow", "case_settings", "case_wave", "check_les_memory", "default_les_case",
           "flow_model_for_case", "free_surface_z_faces", "load_les_settings", "summary_figure",
           "validate_free_surface_settings", "wind_over_wave_inlet", "write_les_outputs"]
