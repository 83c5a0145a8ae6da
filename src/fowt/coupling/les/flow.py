"""The LES flow adapter: :class:`LESFlow`, a :class:`fowt.solver.flow.FlowSolver` behind the coupled loop's
:class:`fowt.coupling.flowmodel.FlowModel` interface (sample, spread, advance, state; see :mod:`fowt.coupling.les`)."""

from __future__ import annotations

import math

import numpy as np

from fowt.coupling.fllc import LoopCorrection
from fowt.errors import InputError


class LESFlow:
    """A :class:`~fowt.solver.flow.FlowSolver` behind the coupled loop's flow-model interface.

    solver: the solver (its grid, boundaries, density); inflow: the inlet velocity callable
    ``velocity(t, x, y, z) -> (u, v, w)`` (the undisturbed wind, for :meth:`reference_wind`); eps_factor: minimum
    kernel width in local cell sizes; safety: fraction of the stable dt per sub-step; average_start: start of the
    time averages (s) or None; fllc: a :class:`fowt.coupling.fllc.LoopCorrection` for the blade points (the first
    ``fllc.n_points`` of every sample and spread, the loop's order; needs :meth:`observe`) or None; span_eps:
    the blade points of the observed kinematics are spread with the line kernel, eps_axis = span_eps x the
    local cell size along the blade (None: the isotropic kernel everywhere); nacelle and tower points keep the
    isotropic kernel.
    """

    def __init__(self, solver, *, inflow=None, eps_factor: float = 2.0, safety: float = 0.9,
                 average_start: float | None = None, renormalise: bool = True,
                 fllc: "LoopCorrection | None" = None, cutoff: float = 3.0,
                 flow_dt: float | None = None, surface: float | None = None, span_eps: float | None = 0.5):
        from fowt.alm.grids import CartesianGrid

        if not eps_factor > 0:
            raise InputError("eps_factor", eps_factor, "a positive multiple of the cell size")
        if not 0 < safety <= 1:
            raise InputError("safety", safety, "a fraction of the stable time step in (0, 1]")
        self.solver = solver
        g = solver.grid
        self.grid = g
        self.mesh = CartesianGrid(g.x0 + g.dx * np.arange(g.nx + 1), g.y0 + g.dy * np.arange(g.ny + 1),
                                  np.asarray(g.zf, dtype=float))
        # two-phase: the kernels are spread into the cells above the still-water plane only (cut there and
        # re-normalised, as at the single-phase slip bottom), so no actuator force goes into the water
        self.surface = surface
        self.wave = None        # the inlet wave (StokesWave2 or SeaInlet) of a free-surface model
        self._k_air = 0
        self.spread_mesh = self.mesh
        if surface is not None and getattr(solver, "two_phase", None) is not None:
            zf = np.asarray(g.zf, dtype=float)
            self._k_air = int(np.searchsorted(zf, float(surface) - 1e-9 * max(1.0, abs(float(surface)))))
            if self._k_air >= g.nz:
                raise InputError("surface", surface, f"a still-water level below the domain top {zf[-1]:.1f} m")
            self.spread_mesh = CartesianGrid(self.mesh.x_faces, self.mesh.y_faces, zf[self._k_air:])
        self.inflow = inflow
        self.eps_factor = float(eps_factor)
        self.safety = float(safety)
        self.average_start = average_start
        self.renormalise = bool(renormalise)
        self.rho = float(solver.rho)
        self.substeps_last = 0
        self.eps_last: np.ndarray | None = None
        self.force_total = np.zeros(3)
        self.fllc = fllc
        if span_eps is not None and not float(span_eps) > 0:
            raise InputError("span_eps", span_eps, "a positive kernel width along the blade in cell sizes, or "
                             "None (isotropic kernel)")
        self.span_eps = None if span_eps is None else float(span_eps)
        self.cutoff = float(cutoff)
        if flow_dt is not None and not flow_dt > 0:
            raise InputError("flow_dt", flow_dt, "a positive flow time step in s, or None (every coupling step)")
        self.flow_dt = flow_dt
        self._k = 0            # coupling steps per flow step (set by the first advance; 0 = not yet known)
        self._count = 0        # coupling steps since the last flow step
        self._dt_loop = 0.0
        self._uc, self._uc_key = None, None
        self._held: np.ndarray | None = None
        self._obs = None

    # -- FlowModel ---------------------------------------------------------------------------------------------
    @property
    def time(self) -> float:
        """The coupling time: the solver's time plus the coupling steps not yet handed to it."""
        return float(self.solver.time + self._count * self._dt_loop)

    def sample(self, points: np.ndarray) -> np.ndarray:
        """Velocity (N, 3) at ``points`` (N, 3): trilinear interpolation of the cell-centred velocity."""
        from fowt.alm.sampling import sample_trilinear

        p = np.asarray(points, dtype=float)
        if self._k > 1 and self._count != 0 and self._held is not None and self._held.shape == p.shape:
            # between flow steps the velocities sampled at the flow step are held, point by point (sampling the
            # held field at the moved points would read the blade's own force footprint left behind)
            return self._held.copy()
        key = (self.solver.step, self.solver.time)
        if self._uc_key != key:       # the field only changes when the solver steps (or a state is loaded)
            uc = self.solver.cell_velocity()[:, 1:-1, 1:-1, 1:-1]
            self._uc = np.ascontiguousarray(np.moveaxis(uc, 0, -1))
            self._uc_key = key
        u = sample_trilinear(self.mesh, self._uc, p)
        if self.fllc is not None:
            # the filtered lifting-line correction at the blade points (widths of the last spread)
            self.fllc.apply(self._obs, p, u, self.eps_last)
        if self.flow_dt is not None:
            self._held = u.copy()
        return u

    def observe(self, obs) -> None:
        """Rotor position and motion from the loop (``fowt.coupling.engineering.RotorObservation``)."""
        self._obs = obs

    def kernel_widths(self, points: np.ndarray, eps) -> np.ndarray:
        """The widths actually used: max(eps, eps_factor x local cell size) per point (m)."""
        p = np.asarray(points, dtype=float)
        e = np.broadcast_to(np.asarray(eps, dtype=float), (p.shape[0],))
        return np.maximum(e, self.eps_factor * self.mesh.cell_size(p))

    def spread(self, points: np.ndarray, forces: np.ndarray, eps, *, axis=None, eps_axis=None) -> None:
        """Point forces on the fluid (N, 3) in N -> body force (N/m^3) of the next :meth:`advance`.

        With ``flow_dt``, only the spread of the coupling step that starts a flow step is used (its forces,
        from the flow sampled at that step, are held over the flow step, as in the usual structure-subcycled
        CFD coupling); the others return at once. ``axis`` (N, 3) and ``eps_axis`` (N,): the anisotropic line
        kernel (:func:`fowt.alm.projection.line_kernel`), eps_axis along each point's axis."""
        from fowt.alm import projection as P

        if self._k > 1 and self._count != 0:
            return
        p = np.asarray(points, dtype=float)
        f = np.asarray(forces, dtype=float)
        if f.shape != p.shape:
            raise InputError("forces", f.shape, f"point forces of the points' shape {p.shape} (N)")
        outside = ~self.mesh.contains(p)
        if outside.any():
            i = int(np.argmax(outside))
            raise InputError(f"points[{i}]", p[i].tolist(), "actuator points inside the LES domain "
                             f"x {self.mesh.x_faces[0]:.1f}..{self.mesh.x_faces[-1]:.1f}, "
                             f"y {self.mesh.y_faces[0]:.1f}..{self.mesh.y_faces[-1]:.1f}, "
                             f"z {self.mesh.z_faces[0]:.1f}..{self.mesh.z_faces[-1]:.1f} m")
        e = self.kernel_widths(p, eps)
        mesh = self.spread_mesh
        if axis is None and self.span_eps is not None:
            axis, eps_axis = self._line_kernel_axes(p, e)
        if axis is not None:
            ea = np.minimum(np.broadcast_to(np.asarray(eps_axis, dtype=float), (p.shape[0],)), e)
            inter = P.grid_interaction(mesh, p, e, cutoff=self.cutoff, axis=axis, eps_axis=ea)
        else:
            inter = P.grid_interaction(mesh, p, e, cutoff=self.cutoff)
        density = P.spread(inter, f, renormalise=self.renormalise)
        g = self.grid
        nza = g.nz - self._k_air
        dens = np.moveaxis(density.reshape(g.nx, g.ny, nza, 3), -1, 0)
        if self._k_air:
            full = np.zeros((3, g.nx, g.ny, g.nz))
            full[..., self._k_air:] = dens
            dens = full
        self.solver.set_force(dens)
        self.eps_last = e
        self.force_total = f.sum(axis=0)
        if self.fllc is not None:
            self.fllc.observe(self._obs, p, f, self.rho)

    def _line_kernel_axes(self, p: np.ndarray, e: np.ndarray):
        """The line kernel on the blade points of the observed kinematics (eps_axis = ``span_eps`` x the local
        cell size along each blade's pitch axis), the isotropic kernel on nacelle and tower points
        (:func:`fowt.coupling.fllc.line_kernel_axes`)."""
        from fowt.coupling.fllc import line_kernel_axes

        bp = None if self._obs is None else getattr(self._obs, "blade_points", None)
        if bp is None:
            return None, None
        nb = int(bp.shape[0])
        return line_kernel_axes(self._obs, p, e, self.span_eps * self.mesh.cell_size(p[:nb]))

    def advance(self, dt: float) -> None:
        """Advance the flow by ``dt`` in ``ceil(dt / (safety dt_stable))`` equal sub-steps (forces held).

        With ``flow_dt`` (multi-rate coupling), the solver moves once every k = round(flow_dt / dt) coupling
        steps, by k dt; in between, the velocities sampled at the flow step are held point by point."""
        if not (np.isfinite(dt) and dt > 0):
            raise InputError("dt", dt, "a positive time step in s")
        if self.flow_dt is not None:
            if self._k == 0:
                self._k = max(1, int(round(self.flow_dt / dt)))
                self._dt_loop = float(dt)
            elif abs(dt - self._dt_loop) > 1e-12 * dt:
                raise InputError("dt", dt, f"the constant coupling step {self._dt_loop} s (flow_dt is set)")
            self._count += 1
            if self._count < self._k:
                return
            dt = self._k * self._dt_loop
            self._count = 0
        self._advance_solver(dt)

    def _advance_solver(self, dt: float) -> None:
        s = self.solver
        if self.average_start is not None and s.averages is None and s.time >= self.average_start - 1e-12:
            s.enable_averaging()
        dt_stable = s.stable_dt(self.safety)
        n = max(1, int(math.ceil(dt / dt_stable * (1.0 - 1e-12)))) if np.isfinite(dt_stable) else 1
        h = dt / n
        for _ in range(n):
            s.advance(h)
        self.substeps_last = n

    def state(self) -> dict[str, np.ndarray]:
        st = {"solver": self.solver.state(),
              "adapter": np.array([float(self.substeps_last), self._k, self._count, self._dt_loop])}
        if self.fllc is not None:
            st.update(self.fllc.state())
        if self.eps_last is not None:
            st["eps_last"] = self.eps_last.copy()
        if self._held is not None:
            st["held_u"] = self._held.copy()
        return st

    def load_state(self, state: dict[str, np.ndarray]) -> None:
        if "solver" not in state:
            raise InputError("flow state", sorted(state), "the state of an LES flow model (a 'solver' group)")
        self.solver.load_state(state["solver"])
        self._uc_key = None
        self._held = np.array(state["held_u"], dtype=float) if "held_u" in state else None
        if "adapter" in state:
            a = np.asarray(state["adapter"], dtype=float)
            self.substeps_last = int(a[0])
            if a.size >= 4:
                self._k, self._count, self._dt_loop = int(a[1]), int(a[2]), float(a[3])
        if "fllc_du" in state and not any(k.startswith("fllc_") and k != "fllc_du" for k in state):
            raise InputError("flow state", "fllc_du", "a checkpoint of this fowt version (the lifting-line "
                             "correction's state changed; restart the run)")
        if self.fllc is not None:
            self.fllc.load_state(state)
        self.eps_last = np.array(state["eps_last"], dtype=float) if "eps_last" in state else self.eps_last

    # -- extras the loop and the post-processing use -----------------------------------------------------------
    def reference_wind(self, point: np.ndarray) -> np.ndarray:
        """The undisturbed inflow (3,) at ``point``: the inlet profile at its height (for Cp, Ct)."""
        if self.inflow is None:
            return self.sample(np.asarray(point, dtype=float)[None, :])[0]
        x, y, z = (np.asarray(c, dtype=float) for c in np.asarray(point, dtype=float))
        u, v, w = self.inflow(self.time, x, y, z)
        return np.array([float(np.asarray(u)), float(np.asarray(v)), float(np.asarray(w))])

    def kernel_report(self, chord: np.ndarray | None = None) -> dict[str, float]:
        """eps/dx (and eps/c on the blades when ``chord`` of the blade points is given) of the last spread."""
        g = self.grid
        out = {"dx_m": float(g.dx), "dz_min_m": float(np.min(g.dz))}
        if self.eps_last is None:
            return out
        e = self.eps_last
        out.update({"eps_min_m": float(e.min()), "eps_max_m": float(e.max()),
                    "eps_over_dx_min": float(e.min() / g.dx), "eps_over_dx_max": float(e.max() / g.dx)})
        if chord is not None:
            c = np.asarray(chord, dtype=float)
            eb = e[: c.size]
            out.update({"eps_over_c_min": float((eb / c).min()), "eps_over_c_max": float((eb / c).max())})
        return out

    def fields(self):
        """The current (and, if averaging, time-mean) fields as a :class:`fowt.post.fields.RectField` on the
        cell centres: ``U`` (3), ``p``, ``alpha.water`` (free surface only), and ``UMean`` (3), ``UPrime2Mean`` (6,
        VTK order xx yy zz xy yz xz)."""
        from fowt.post.fields import RectField

        s, g = self.solver, self.grid
        xc, yc, zc = self.mesh.centres_1d
        arrays = {"U": np.moveaxis(s.cell_velocity()[:, 1:-1, 1:-1, 1:-1], 0, -1).copy(),
                  "p": s.p[1:-1, 1:-1, 1:-1].copy()}
        if getattr(s, "alpha", None) is not None:      # the water volume fraction (OpenFOAM's name)
            arrays["alpha.water"] = s.alpha[1:-1, 1:-1, 1:-1].copy()
        if s.averages is not None and s.averages["weight"][0] > 0:
            mean, stress = s.mean_and_stresses()
            arrays["UMean"] = np.moveaxis(mean, 0, -1).copy()
            # solver order xx yy zz xy xz yz -> VTK xx yy zz xy yz xz
            arrays["UPrime2Mean"] = np.moveaxis(stress[[0, 1, 2, 3, 5, 4]], 0, -1).copy()
        meta = {"time_s": self.time, "dx_m": float(g.dx)}
        if self.eps_last is not None:
            meta["eps_m"] = float(np.median(self.eps_last))
        return RectField(xc, yc, zc, arrays, meta=meta, source="fowt.solver")

    def write_vtk(self, path, meta: dict | None = None):
        """Write :meth:`fields` as a VTK RectilinearGrid (.vtr), atomically."""
        from fowt.post.fields import write_vtk_field

        fld = self.fields()
        if meta:
            fld.meta.update(meta)
        return write_vtk_field(path, fld)
