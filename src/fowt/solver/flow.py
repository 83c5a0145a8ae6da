"""Incompressible (optionally two-phase) Navier-Stokes on the MAC grid: the built-in LES/VOF solver.

Time stepping: low-storage third-order Runge-Kutta of Wray (1990) (as in Spalart, Moser & Rogers 1991) or
second-order Adams-Bashforth, both fully explicit (convection + diffusion + body forces), with a
(non-incremental) pressure projection after every (sub)step, so the velocity is discretely divergence-free to
round-off. Pressure from the fast direct solver of :mod:`fowt.solver.poisson`.

Two-phase flow: the liquid fraction is advected by THINC/Weymouth-Yue (:mod:`fowt.solver.vof`) with the
divergence-free velocity of the step start, then the whole momentum step uses the density of the advected
fraction (time-staggered coupling: leapfrog for the kinetic/potential energy exchange of gravity waves, see
docs/solver.md); mixture density and viscosity are linear in the fraction. The
variable-coefficient pressure equation is split as in Dodd & Ferrante (2014):
``(1/rho) grad p ~ (1/rho0) grad p + (1/rho - 1/rho0) grad p_hat`` with ``rho0 = rho_gas`` and ``p_hat``
extrapolated from the two previous pressures, so the constant-coefficient FFT solver applies at density
ratio 1000.

The solver is assembled from components, each in its own module: the pressure methods
(:mod:`fowt.solver.pressure`, one class per method; the default follows from the flow,
:func:`fowt.solver.pressure.default_pressure`), the liquid fraction (:mod:`fowt.solver.free_surface`), the
relaxation layer (:mod:`fowt.solver.sponge`), the time averages (:mod:`fowt.solver.averaging`), the time
schemes (:mod:`fowt.solver.time_schemes`, one class per scheme) and the stability limits
(:mod:`fowt.solver.stability`). This module holds the momentum equation and the projection.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from fowt.errors import DivergenceError, InputError
from fowt.solver import averaging
from fowt.solver import operators as ops
from fowt.solver.boundary import Boundaries
from fowt.solver.free_surface import TwoPhase, VolumeOfFluid, require
from fowt.solver.grid import Grid
from fowt.solver.poisson import PoissonSolver
from fowt.solver.pressure import default_pressure, pressure_method
from fowt.solver import stability
from fowt.solver.sponge import Sponge, SpongeLayer
from fowt.solver.time_schemes import time_scheme

__all__ = ["FlowSolver", "Sponge", "TwoPhase", "trilinear"]

I = slice(1, -1)


class FlowSolver:
    """The built-in incompressible LES / two-phase VOF solver.

    Parameters: ``grid``, ``boundaries`` (:class:`~fowt.solver.boundary.Boundaries`), ``nu`` kinematic
    viscosity and ``rho`` density of a single-phase fluid (ignored when ``two_phase`` is given),
    ``smagorinsky`` the Smagorinsky constant (None: no LES model), ``gravity`` (m/s^2 vector), ``sponge``,
    ``scheme`` 'rk3' or 'ab2', ``courant_max`` (default 1.3 for rk3, 0.4 for ab2; 0.5 per direction with VOF),
    ``convection`` 'central' (energy-conserving, default single-phase) or 'tvd' (van Leer-limited upwind-biased,
    default two-phase), ``pressure``: the method of :mod:`fowt.solver.pressure` for two-phase flow, 'split'
    (Dodd & Ferrante 2014 constant-coefficient splitting, one FFT solve; right for violent flows such as a dam
    break), 'mg' (the variable-coefficient equation by CG preconditioned with a compiled geometric-multigrid
    V-cycle, warm-started from the extrapolated pressure, then the exact FFT projection of the remainder: the
    method for gravity waves, where the splitting error (rho_l/rho_g)(omega dt)^2 over-damps the wave at
    practical dt), 'pcg' (the same equation by CG preconditioned with the FFT solver: 5-10x more iterations
    than 'mg') or 'direct' (sparse LU, small 2-D grids); single-phase flow has one method, the FFT projection
    ('fft'). None (default): :func:`fowt.solver.pressure.default_pressure` chooses from the flow, 'mg' for a
    two-phase flow with gravity waves (a wave inlet or a still-water sponge), 'split' for other two-phase flows. ``pcg_tol`` / ``pcg_maxiter``: relative residual and iteration
    limit of 'mg' and 'pcg' (ConvergenceError beyond); ``mg_smoothing``: z-line sweeps before and after each
    coarse correction. ``eddy_density`` (two-phase LES): the density that turns the Smagorinsky nu_t into the
    eddy dynamic viscosity, 'mixture' (rho of each cell) or 'gas' (rho_gas everywhere: an LES of the air over
    a laminar liquid; the mixture's 1000:1 factor puts ~1000 x the air's eddy viscosity on the air side of a
    sheared wind-over-water interface, far beyond the explicit diffusion limit).
    """

    def __init__(self, grid: Grid, boundaries: Boundaries, *, nu: float = 1.5e-5, rho: float = 1.225,
                 two_phase: TwoPhase | None = None, smagorinsky: float | None = None,
                 gravity=(0.0, 0.0, 0.0), sponge: Sponge | None = None, scheme: str = "rk3",
                 courant_max: float | None = None, convection: str | None = None,
                 pressure: str | None = None, pcg_tol: float = 1e-6, pcg_maxiter: int = 500,
                 mg_smoothing: int = 2, eddy_density: str = "mixture"):
        self.time_scheme = time_scheme(scheme)
        if boundaries.grid is not grid:
            raise InputError("boundaries", "grid mismatch", "Boundaries built on the same Grid")
        if nu < 0 or rho <= 0:
            raise InputError("nu/rho", (nu, rho), "nu >= 0 and rho > 0")
        if smagorinsky is not None and not (0.0 < smagorinsky < 0.5):
            raise InputError("smagorinsky", smagorinsky, "a constant in (0, 0.5), typically 0.1-0.17")
        self.grid, self.bc = grid, boundaries
        self.m = ops.Metrics(grid)
        self.nu, self.rho = float(nu), float(rho)
        self.two_phase = two_phase
        self.cs = smagorinsky
        self.gravity = np.asarray(gravity, dtype=float)
        self.sponge = sponge
        self.scheme = scheme
        self.convection = convection or ("tvd" if two_phase else "central")
        if self.convection not in ("central", "tvd", "consistent"):
            raise InputError("convection", convection, "'central', 'tvd' or 'consistent' (two-phase: momentum "
                             "transported by the VOF mass fluxes)")
        if self.convection == "consistent" and not two_phase:
            self.convection = "tvd"
        if pressure is None:
            pressure = default_pressure(two_phase, boundaries, sponge)
        self.pressure = pressure
        if eddy_density not in ("mixture", "gas"):
            raise InputError("eddy_density", eddy_density, "'mixture' (rho of each cell) or 'gas' (rho_gas)")
        self.eddy_density = eddy_density
        self.pcg_tol, self.pcg_maxiter = pcg_tol, pcg_maxiter
        self.pcg_iterations = 0
        self.mg_smoothing = mg_smoothing
        self.rho0 = two_phase.rho_gas if two_phase else self.rho
        self.poisson = PoissonSolver(grid, *boundaries.poisson_bcs())
        self.pressure_method = pressure_method(pressure, self)
        # density of the momentum step: 'new' (fraction after this step's advection; the scheme) or 'mid'
        # (mean of old and new, the earlier choice, kept only so benchmarks/solver_wave_energy.py can compare)
        self._alpha_time = "new"
        self._conv = ops.convection if self.convection == "central" else ops.convection_tvd
        self.courant_max = courant_max if courant_max is not None else self.time_scheme.courant_max
        shp = grid.padded
        self.u, self.v, self.w, self.p = (np.zeros(shp) for _ in range(4))
        #: the liquid fraction (two-phase only; :class:`fowt.solver.free_surface.VolumeOfFluid`)
        self.vof = VolumeOfFluid(two_phase, grid, boundaries, record_mass_flux=self.convection == "consistent") \
            if two_phase else None
        self.p_prev = np.zeros(shp)          # pressure before the last one (Dodd-Ferrante extrapolation)
        self.n_old = None                    # AB2 history
        self.dt_old = 0.0
        self.h_old = 0.0                     # last (sub)step length (pressure extrapolation)
        self.force = np.zeros((3,) + shp)    # body force N/m^3 at cell centres (zero ghosts)
        self._force_on = False
        self.time = 0.0
        self.step = 0
        self.nut_max = 0.0
        self.averages: dict[str, np.ndarray] | None = None
        self.sponge_layer = SpongeLayer(sponge, grid) if sponge is not None else None
        self.bc.fill_velocity([self.u, self.v, self.w], 0.0)

    # ------------------------------------------------------------------ the components' state, by name
    @property
    def alpha(self) -> np.ndarray | None:
        """Liquid volume fraction (padded; None for single-phase flow)."""
        return None if self.vof is None else self.vof.alpha

    @alpha.setter
    def alpha(self, value) -> None:
        require(self.vof).alpha = value

    @property
    def _mass_flux(self):
        return None if self.vof is None else self.vof.mass_flux

    def set_velocity(self, u=None, v=None, w=None) -> None:
        """Initial velocity from callables f(x, y, z) evaluated at each component's face positions."""
        g = self.grid
        pos = [(g.xf, g.yc, g.zc_g), (g.xc, g.yf, g.zc_g), (g.xc, g.yc, g.zf_g)]
        for f, q, (x, y, z) in zip((u, v, w), (self.u, self.v, self.w), pos):
            if f is not None:
                q[...] = np.broadcast_to(f(x[:, None, None], y[None, :, None], z[None, None, :]), q.shape)
        self.bc.fill_velocity([self.u, self.v, self.w], self.time)
        self.project_initial()

    def set_fraction(self, alpha: Callable | np.ndarray, subsamples: int = 4) -> None:
        """Liquid volume fraction: an interior array, or an indicator f(x, y, z) -> bool integrated by
        ``subsamples``^3 sub-cell sampling."""
        require(self.vof).set_fraction(alpha, self.time, subsamples)

    def project_initial(self) -> None:
        """Make the current velocity discretely divergence-free (no time-step scaling)."""
        vel = [self.u, self.v, self.w]
        self.bc.set_normal_faces(vel, [q.copy() for q in vel], self.time, 0.0)
        phi = np.zeros(self.grid.padded)
        phi[I, I, I] = self.poisson.solve(ops.divergence(*vel, self.m))
        self.bc.fill_pressure(phi)
        for q, gq in zip(vel, ops.gradient(phi, self.m)):
            q[I, I, I] -= gq
        self.bc.fill_velocity(vel, self.time)

    def hydrostatic_pressure(self) -> None:
        """Initialise p (and its history) with the hydrostatic pressure of the current fraction field, so the
        Dodd-Ferrante extrapolation starts from a balanced state."""
        rho_c = self._density_cells(self.alpha) if self.alpha is not None else np.full(self.grid.padded,
                                                                                        self.rho)
        p = hydrostatic_field(self.grid, self.bc, self.m, rho_c, self.gravity[2])
        self.p[...] = p
        self.p_prev[...] = p

    # ------------------------------------------------------------------ material fields
    def _density_cells(self, a: np.ndarray) -> np.ndarray:
        return self.vof.density(a)

    def _viscosity_cells(self, a: np.ndarray) -> np.ndarray:
        return self.vof.viscosity(a)

    # ------------------------------------------------------------------ body force
    @property
    def _has_force(self) -> bool:
        return bool(self._force_on)

    def set_force(self, force: np.ndarray | None) -> None:
        """Body force on the fluid, N/m^3, at the interior cell centres (3, nx, ny, nz); None clears it."""
        self.force[...] = 0.0
        self._force_on = force is not None
        if force is not None:
            f = np.asarray(force, dtype=float)
            if f.shape != (3,) + self.grid.shape:
                raise InputError("force", f.shape, f"(3, {self.grid.nx}, {self.grid.ny}, {self.grid.nz})")
            self.force[:, I, I, I] = f

    # ------------------------------------------------------------------ right-hand side
    def _stress_divergence(self, u, v, w, rho_c, mu_c):
        """div(tau) with molecular + Smagorinsky viscosity."""
        m = self.m
        edges = ops.strain_edges(u, v, w, m)
        if self.cs is not None:
            nut = ops.smagorinsky_nu(u, v, w, edges, m, self.cs)
            self.nut_max = float(nut.max())
            mu = mu_c.copy()
            if self.two_phase is not None and self.eddy_density == "gas":
                mu[I, I, I] += self.two_phase.rho_gas * nut
            else:
                mu[I, I, I] += rho_c[I, I, I] * nut
            self.bc.fill_scalar(mu)
        else:
            mu = mu_c
        return ops.viscous(u, v, w, mu, edges, m)

    def _rhs(self, u, v, w, t, rho_c, rho_f, mu_c):
        """Explicit terms (no pressure): -div(u u) + div(tau)/rho + f/rho + g + sponge."""
        m = self.m
        self.bc.fill_velocity([u, v, w], t)
        if self.convection == "consistent" and self.two_phase:
            ru, rv, rw = rho_f
            cu, cv, cw = ops.convection_mass_consistent(u, v, w, *self._mass_flux, m, old=self._vel_start)
            au, av, aw = cu / ru, cv / rv, cw / rw
        else:
            au, av, aw = self._conv(u, v, w, m)
        if self.cs is None and not self.two_phase:
            du, dv, dw = (self.nu * self.rho * q for q in ops.laplacian(u, v, w, m))
        else:
            du, dv, dw = self._stress_divergence(u, v, w, rho_c, mu_c)
        if self._has_force:
            fu, fv, fw = ops.face_average(self.force[0], m)[0], ops.face_average(self.force[1], m)[1], \
                ops.face_average(self.force[2], m)[2]
        else:
            fu = fv = fw = 0.0
        ru, rv, rw = rho_f
        g = self.gravity
        nu_ = (du + fu) / ru - au + g[0]
        nv_ = (dv + fv) / rv - av + g[1]
        nw_ = (dw + fw) / rw - aw + g[2]
        rhs = [nu_, nv_, nw_]
        if self.sponge_layer is not None:
            self.sponge_layer.relax_velocity(rhs, u, v, w, t)
        return rhs

    # ------------------------------------------------------------------ stability (fowt.solver.stability)
    def stability_numbers(self, dt: float) -> dict[str, float]:
        """Courant number (sum over directions, with the gravity term of Kang et al. 2000), per-direction
        maximum Courant number, diffusion number
        dt nu_max sum(1/h^2), and sponge number dt rate for time step ``dt``."""
        return stability.stability_numbers(self, dt)

    def stable_dt(self, safety: float = 1.0) -> float:
        """Largest dt satisfying every stability limit (times ``safety``)."""
        return stability.stable_dt(self, safety)

    def check_dt(self, dt: float) -> None:
        """An InputError unless ``dt`` satisfies every stability limit."""
        stability.check_dt(self, dt)

    # ------------------------------------------------------------------ time stepping
    def advance(self, dt: float) -> None:
        """Advance by one step ``dt`` (refused with InputError when it violates the stability limits)."""
        self.check_dt(dt)
        t0 = self.time
        m, bc = self.m, self.bc
        if self.two_phase:
            # time-staggered (leapfrog) coupling: the fraction is advected with u^n first, and the momentum
            # step uses the density of the NEW fraction. Read as a fraction living half a step ahead of the
            # velocity, this is Stormer-Verlet for the gravity-wave exchange of kinetic and potential energy
            # (no growth); the old choice, the mean of old and new fractions, amplifies a linear wave by
            # (1 + (omega dt)^2 / 4) per step (measured: +9 % amplitude per period at 115 steps per period).
            a_old = self.alpha.copy() if self._alpha_time == "mid" else None
            self.vof.advect((self.u, self.v, self.w), dt, self.time, self.step, self.sponge_layer)
            a_mom = self.alpha if a_old is None else 0.5 * (a_old + self.alpha)
            rho_c = self.vof.density(a_mom)
            mu_c = self.vof.viscosity(a_mom)
            rho_f = ops.face_average(rho_c, m)
            self.pressure_method.new_step()
        else:
            rho_c = np.full(self.grid.padded, self.rho) if self.cs is not None else None
            mu_c = np.full(self.grid.padded, self.rho * self.nu)
            rho_f = (self.rho,) * 3
        vel = [self.u, self.v, self.w]
        self._vel_start = vel                 # step-start velocity (mass-consistent convection); not modified
        vel = self.time_scheme.step(self, vel, t0, dt, rho_c, rho_f, mu_c)
        self.u, self.v, self.w = vel
        bc.fill_velocity(vel, t0 + dt)
        self.time = t0 + dt
        self.dt_old = dt
        self.step += 1
        if not (np.isfinite(self.u).all() and np.isfinite(self.w).all() and np.isfinite(self.v).all()):
            raise DivergenceError(f"flow solver velocity became non-finite at t = {self.time:.6g} s "
                                  f"(step {self.step}); reduce dt or check the boundary conditions")
        if self.averages is not None:
            averaging.accumulate(self.averages, self.cell_velocity()[:, I, I, I], dt)

    def _project(self, new, old, t, h, rho_f):
        """Boundary faces, the pressure method's part (:mod:`fowt.solver.pressure`), constant-coefficient
        projection over (sub)step ``h``."""
        m, bc = self.m, self.bc
        method = self.pressure_method
        p_hat = None
        if self.two_phase:
            r = 1.0 if self.h_old <= 0 else min(h / self.h_old, 1.0)
            p_hat = self.p + r * (self.p - self.p_prev)
            method.split_correction(new, h, rho_f, p_hat)
        bc.set_normal_faces(new, old, t, h)
        p = method.solve(new, h, rho_f, p_hat) if method.variable_coefficient else None
        if p is not None:
            # div(1/rho grad p) = div(u*)/h solved (warm-started from p_hat): its velocity correction
            for q, gq, rf in zip(new, ops.gradient(p, m), rho_f):
                q[I, I, I] -= (h / rf) * gq
            self._periodic_faces(new)
        else:
            p = np.zeros(self.grid.padded)
        # constant-coefficient projection: the whole pressure (single-phase / split) or the round-off
        # remainder of the Krylov solve, so the velocity is divergence-free to machine precision
        rhs = ops.divergence(*new, m) * (self.rho0 / h)
        dp = np.empty(self.grid.padded)
        dp[I, I, I] = self.poisson.solve(rhs)
        bc.fill_pressure(dp)
        for q, gq in zip(new, ops.gradient(dp, m)):
            q[I, I, I] -= (h / self.rho0) * gq
        p += dp
        self.p_prev = self.p
        self.p = p
        self.h_old = h

    def _factorise_variable_poisson(self, rho_f):
        """Sparse LU of the volume-weighted div(1/rho grad .) (:meth:`fowt.solver.pressure.SparseDirect.factorise`;
        kept here for the tests that compare it with the multigrid operator)."""
        from fowt.solver.pressure import SparseDirect

        return SparseDirect(self).factorise(rho_f)

    def _periodic_faces(self, vel):
        """Copy the last interior face of a periodic axis onto face 0 (the west/south face of the first cell),
        which the interior corrections do not update."""
        g, bc = self.grid, self.bc
        if bc.periodic[0]:
            vel[0][0] = vel[0][g.nx]
        if bc.periodic[1]:
            vel[1][:, 0] = vel[1][:, g.ny]

    @property
    def rho_ref(self) -> float:
        tp = self.two_phase
        return np.sqrt(tp.rho_liquid * tp.rho_gas) if tp else self.rho

    def advance_to(self, t_end: float, courant: float = 0.8, dt_max: float = np.inf,
                   progress: bool = False) -> int:
        """March to ``t_end`` with CFL-controlled steps (``courant`` times the stable dt); returns the number
        of steps."""
        n = 0
        bar = None
        if progress:
            from tqdm import tqdm
            bar = tqdm(total=t_end - self.time, unit="s", leave=False)
        while self.time < t_end - 1e-12 * max(1.0, abs(t_end)):
            dt = min(self.stable_dt(courant), dt_max, t_end - self.time)
            self.advance(dt)
            n += 1
            if bar is not None:
                bar.update(dt)
        if bar is not None:
            bar.close()
        return n

    # ------------------------------------------------------------------ diagnostics and outputs
    def cell_velocity(self) -> np.ndarray:
        """Cell-centred velocity (3, nx+2, ny+2, nz+2) with zero-gradient ghosts."""
        out = np.empty((3,) + self.grid.padded)
        out[0, I] = 0.5 * (self.u[:-2] + self.u[1:-1])[:, :, :]
        out[1, :, I] = 0.5 * (self.v[:, :-2] + self.v[:, 1:-1])
        out[2, :, :, I] = 0.5 * (self.w[:, :, :-2] + self.w[:, :, 1:-1])
        for c in range(3):
            self.bc.fill_scalar(out[c])
        return out

    def divergence_max(self) -> float:
        return float(np.abs(ops.divergence(self.u, self.v, self.w, self.m)).max())

    def liquid_volume(self) -> float:
        return require(self.vof).liquid_volume()

    def sample(self, points: np.ndarray) -> np.ndarray:
        """Velocity (N, 3) at ``points`` (N, 3): trilinear interpolation of the cell-centred velocity
        (constant extrapolation within half a cell of the boundary)."""
        return trilinear(self.grid, self.cell_velocity(), points)

    def enable_averaging(self) -> None:
        """Start on-the-fly time averages of the cell-centred velocity and its products
        (:mod:`fowt.solver.averaging`)."""
        self.averages = averaging.new_averages(self.grid.shape)

    def mean_and_stresses(self) -> tuple[np.ndarray, np.ndarray]:
        """Time-mean velocity (3, nx, ny, nz) and Reynolds stresses <u_i' u_j'> (6: xx, yy, zz, xy, xz, yz)."""
        return averaging.mean_and_stresses(self.averages)

    # ------------------------------------------------------------------ checkpointing
    def state(self) -> dict[str, np.ndarray]:
        st = {"u": self.u.copy(), "v": self.v.copy(), "w": self.w.copy(), "p": self.p.copy(),
              "p_prev": self.p_prev.copy(), "force": self.force.copy(),
              "scalars": np.array([self.time, self.step, self.dt_old, self.h_old, self.nut_max])}
        if self.alpha is not None:
            st["alpha"] = self.alpha.copy()
        if self.n_old is not None:
            st["n_old"] = np.stack(self.n_old)
        if self.averages is not None:
            for key, val in self.averages.items():
                st["avg_" + key] = val.copy()
        return st

    def load_state(self, st: dict[str, np.ndarray]) -> None:
        shp = self.grid.padded
        for key in ("u", "v", "w", "p", "p_prev"):
            arr = np.asarray(st[key], dtype=float)
            if arr.shape != shp:
                raise InputError(f"state['{key}']", arr.shape, f"shape {shp} of this grid")
            setattr(self, key, arr.copy())
        self.force = np.asarray(st["force"], dtype=float).copy()
        self._force_on = bool(np.any(self.force))
        sc = np.asarray(st["scalars"], dtype=float)
        self.time, self.step, self.dt_old, self.h_old, self.nut_max = (float(sc[0]), int(sc[1]),
                                                                       float(sc[2]), float(sc[3]),
                                                                       float(sc[4]))
        if self.alpha is not None:
            self.alpha = np.asarray(st["alpha"], dtype=float).copy()
        self.n_old = list(np.asarray(st["n_old"]).copy()) if "n_old" in st else None
        if "avg_weight" in st:
            self.averages = {k[4:]: np.asarray(v, dtype=float).copy() for k, v in st.items()
                             if k.startswith("avg_")}
        else:
            self.averages = None


def hydrostatic_field(grid: Grid, bc: Boundaries, m, rho_c: np.ndarray, gz: float) -> np.ndarray:
    """The discrete hydrostatic pressure (padded, ghosts filled) of the cell densities ``rho_c`` under
    gravity ``gz``: (p[k+1] - p[k]) / dzc[k] = rho_face g_z integrated down from the top (p = 0 on an open top)."""
    _, _, rw = ops.face_average(rho_c, m)
    p = np.zeros(grid.padded)
    dzc = grid.dzc
    nz = grid.nz
    if bc.open_top:   # p = 0 on the top face (ghost mirrors)
        p[I, I, nz] = -0.5 * rho_c[I, I, nz] * gz * grid.dz[-1]
    for k in range(nz - 1, 0, -1):
        p[I, I, k] = p[I, I, k + 1] - rw[:, :, k - 1] * gz * dzc[k]
    bc.fill_pressure(p)
    return p


def trilinear(grid: Grid, field: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Trilinear interpolation of a padded cell-centred field (C, nx+2, ny+2, nz+2) at points (N, 3)."""
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    if pts.ndim != 2 or pts.shape[1] != 3 or not np.isfinite(pts).all():
        raise InputError("points", pts.shape, "finite coordinates of shape (N, 3)")
    g = grid
    fx = np.clip((pts[:, 0] - g.x0) / g.dx + 0.5, 0.5, g.nx + 0.5)
    fy = np.clip((pts[:, 1] - g.y0) / g.dy + 0.5, 0.5, g.ny + 0.5)
    zc = g.zc_g
    z = np.clip(pts[:, 2], zc[1], zc[-2])
    kz = np.clip(np.searchsorted(zc, z, side="right") - 1, 0, g.nz)
    tz = (z - zc[kz]) / (zc[kz + 1] - zc[kz])
    ix = np.minimum(np.floor(fx).astype(int), g.nx)
    iy = np.minimum(np.floor(fy).astype(int), g.ny)
    tx, ty = fx - ix, fy - iy
    out = np.zeros((pts.shape[0], field.shape[0]))
    for dx_, wx in ((0, 1.0 - tx), (1, tx)):
        for dy_, wy in ((0, 1.0 - ty), (1, ty)):
            for dz_, wz in ((0, 1.0 - tz), (1, tz)):
                out += (wx * wy * wz)[:, None] * field[:, ix + dx_, iy + dy_, kz + dz_].T
    return out
