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
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from fowt.errors import DivergenceError, InputError
from fowt.solver import operators as ops
from fowt.solver import vof
from fowt.solver.boundary import Boundaries
from fowt.solver.grid import Grid
from fowt.solver.poisson import PoissonSolver

I = slice(1, -1)


def _sl(ax: int, i) -> tuple:
    s = [slice(None)] * 3
    s[ax] = i
    return tuple(s)


RK3_GAMMA = (8.0 / 15.0, 5.0 / 12.0, 3.0 / 4.0)
RK3_ZETA = (0.0, -17.0 / 60.0, -5.0 / 12.0)


@dataclass(frozen=True)
class TwoPhase:
    """Liquid (volume fraction 1) and gas properties: densities kg/m^3, dynamic viscosities Pa s."""

    rho_liquid: float = 1000.0
    rho_gas: float = 1.2
    mu_liquid: float = 1.0e-3
    mu_gas: float = 1.8e-5


@dataclass(frozen=True)
class Sponge:
    """Relaxation layer on ``x_start <= x <= x_end``: d q / dt += -rate (xi^2) (q - q_target), xi from 0 to 1
    across the layer (quadratic ramp; e.g. Jacobsen, Fuhrman & Fredsoe 2012 use a similar relaxation zone).

    ``velocity``: target (u, v, w) as a tuple or callable (t, x, y, z) -> (u, v, w); ``still_water_level``:
    the liquid fraction relaxes towards the still-water fraction (two-phase only)."""

    x_start: float
    x_end: float
    rate: float
    velocity: tuple | Callable = (0.0, 0.0, 0.0)
    still_water_level: float | None = None


class FlowSolver:
    """The built-in incompressible LES / two-phase VOF solver.

    Parameters: ``grid``, ``boundaries`` (:class:`~fowt.solver.boundary.Boundaries`), ``nu`` kinematic
    viscosity and ``rho`` density of a single-phase fluid (ignored when ``two_phase`` is given),
    ``smagorinsky`` the Smagorinsky constant (None: no LES model), ``gravity`` (m/s^2 vector), ``sponge``,
    ``scheme`` 'rk3' or 'ab2', ``courant_max`` (default 1.3 for rk3, 0.4 for ab2; 0.5 per direction with VOF),
    ``convection`` 'central' (energy-conserving, default single-phase) or 'tvd' (van Leer-limited upwind-biased,
    default two-phase), ``pressure`` for two-phase flow: 'split' (Dodd & Ferrante 2014 constant-coefficient
    splitting, one FFT solve; right for violent flows such as a dam break), 'mg' (the variable-coefficient
    equation by CG preconditioned with a compiled geometric-multigrid V-cycle, :mod:`fowt.solver.multigrid`,
    warm-started from the extrapolated pressure, then the exact FFT projection of the remainder: the mode for
    gravity waves, where the splitting error (rho_l/rho_g)(omega dt)^2 over-damps the wave at practical dt),
    'pcg' (the same equation by CG preconditioned with the FFT solver: 5-10x more iterations than 'mg') or
    'direct' (sparse LU, small 2-D grids). ``pcg_tol`` / ``pcg_maxiter``: relative residual and iteration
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
                 pressure: str = "split", pcg_tol: float = 1e-6, pcg_maxiter: int = 500,
                 mg_smoothing: int = 2, eddy_density: str = "mixture"):
        if scheme not in ("rk3", "ab2"):
            raise InputError("scheme", scheme, "'rk3' or 'ab2'")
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
        if pressure not in ("mg", "pcg", "split", "direct"):
            raise InputError("pressure", pressure, "'mg' (variable-coefficient, multigrid-preconditioned CG), "
                             "'pcg' (variable-coefficient, FFT-preconditioned CG), "
                             "'direct' (variable-coefficient, sparse LU; small grids) or "
                             "'split' (Dodd-Ferrante constant-coefficient splitting only)")
        self.pressure = pressure
        if eddy_density not in ("mixture", "gas"):
            raise InputError("eddy_density", eddy_density, "'mixture' (rho of each cell) or 'gas' (rho_gas)")
        self.eddy_density = eddy_density
        self.pcg_tol, self.pcg_maxiter = pcg_tol, pcg_maxiter
        self.pcg_iterations = 0
        self._mg, self._mg_rho = None, None     # multigrid hierarchy and the face densities it was built for
        self.mg_smoothing = mg_smoothing
        if pressure == "mg" and two_phase:
            self._mg = self._new_multigrid()    # validates the options now; the hierarchy follows the density
        self._lu, self._pinned = None, False    # variable-coefficient LU of the current step (pressure='direct')
        # density of the momentum step: 'new' (fraction after this step's advection; the scheme) or 'mid'
        # (mean of old and new, the earlier choice, kept only so benchmarks/solver_wave_energy.py can compare)
        self._alpha_time = "new"
        # VOF: WLIC weighting of the THINC fluxes, and height-function line fluxes for the along-interface part
        # of the horizontal sweeps (both on; switches kept for the energy diagnostics of docs/solver.md)
        self._wlic = True
        self._hf = True
        self._conv = ops.convection if self.convection == "central" else ops.convection_tvd
        self._mass_flux = None
        self.courant_max = courant_max if courant_max is not None else (1.3 if scheme == "rk3" else 0.4)
        self.rho0 = two_phase.rho_gas if two_phase else self.rho
        self.poisson = PoissonSolver(grid, *boundaries.poisson_bcs())
        shp = grid.padded
        self.u, self.v, self.w, self.p = (np.zeros(shp) for _ in range(4))
        self.alpha = np.zeros(shp) if two_phase else None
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
        self._sponge_setup()
        self.bc.fill_velocity([self.u, self.v, self.w], 0.0)

    # ------------------------------------------------------------------ set-up helpers
    def _sponge_setup(self):
        g, sp = self.grid, self.sponge
        if sp is None:
            self._sig = None
            return
        if not (sp.x_end > sp.x_start) or sp.rate < 0:
            raise InputError("sponge", (sp.x_start, sp.x_end, sp.rate), "x_end > x_start and rate >= 0")

        def sigma(x):
            xi = np.clip((x - sp.x_start) / (sp.x_end - sp.x_start), 0.0, 1.0)
            return sp.rate * xi**2

        self._sig = (sigma(g.xf[1:-1])[:, None, None], sigma(g.xc[1:-1])[:, None, None])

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
        if self.alpha is None:
            raise InputError("two_phase", None, "a TwoPhase definition to set a volume fraction")
        g = self.grid
        if callable(alpha):
            acc = np.zeros(g.shape)
            n = subsamples
            offs = (np.arange(n) + 0.5) / n
            zf = g.zf
            for ox in offs:
                for oy in offs:
                    for oz in offs:
                        x = g.x0 + (np.arange(g.nx) + ox) * g.dx
                        y = g.y0 + (np.arange(g.ny) + oy) * g.dy
                        z = zf[:-1] + oz * g.dz
                        acc += np.asarray(alpha(x[:, None, None], y[None, :, None], z[None, None, :]),
                                          dtype=float)
            self.alpha[I, I, I] = acc / n**3
        else:
            self.alpha[I, I, I] = np.clip(np.asarray(alpha, dtype=float), 0.0, 1.0)
        self.bc.fill_fraction(self.alpha, self.time)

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
        _, _, rw = ops.face_average(rho_c, self.m)
        # discrete hydrostatic balance (p[k+1] - p[k]) / dzc[k] = rho_face g_z, integrated down from the top
        gz = self.gravity[2]
        p = np.zeros(self.grid.padded)
        dzc = self.grid.dzc
        nz = self.grid.nz
        if self.bc.open_top:   # p = 0 on the top face (ghost mirrors)
            p[I, I, nz] = -0.5 * rho_c[I, I, nz] * gz * self.grid.dz[-1]
        for k in range(nz - 1, 0, -1):
            p[I, I, k] = p[I, I, k + 1] - rw[:, :, k - 1] * gz * dzc[k]
        self.bc.fill_pressure(p)
        self.p[...] = p
        self.p_prev[...] = p

    # ------------------------------------------------------------------ material fields
    def _density_cells(self, a: np.ndarray) -> np.ndarray:
        tp = self.two_phase
        return tp.rho_gas + (tp.rho_liquid - tp.rho_gas) * a

    def _viscosity_cells(self, a: np.ndarray) -> np.ndarray:
        tp = self.two_phase
        return tp.mu_gas + (tp.mu_liquid - tp.mu_gas) * a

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
        if self._sig is not None:
            su, sc = self._sig
            tu, tv, tw = self._sponge_target(t)
            nu_ -= su * (u[I, I, I] - tu)
            nv_ -= sc * (v[I, I, I] - tv)
            nw_ -= sc * (w[I, I, I] - tw)
        return [nu_, nv_, nw_]

    def _sponge_target(self, t):
        tgt = self.sponge.velocity
        if callable(tgt):
            g = self.grid
            return (tgt(t, g.xf[I, None, None], g.yc[None, I, None], g.zc_g[None, None, I])[0],
                    tgt(t, g.xc[I, None, None], g.yf[None, I, None], g.zc_g[None, None, I])[1],
                    tgt(t, g.xc[I, None, None], g.yc[None, I, None], g.zf_g[None, None, I])[2])
        return tgt

    # ------------------------------------------------------------------ stability
    def stability_numbers(self, dt: float) -> dict[str, float]:
        """Courant number (sum over directions, with the gravity term of Kang et al. 2000), per-direction
        maximum Courant number, diffusion number
        dt nu_max sum(1/h^2), and sponge number dt rate for time step ``dt``."""
        m = self.m
        cu = np.abs(self.u[:-1, I, I]).max() / m.dx
        cv = np.abs(self.v[I, :-1, I]).max() / m.dy
        cw = (np.abs(self.w[I, I, :-1]) / m.dzc).max()
        if self.two_phase:
            tp = self.two_phase
            nu = max(tp.mu_liquid / tp.rho_liquid, tp.mu_gas / tp.rho_gas)
        else:
            nu = self.nu
        nu += self.nut_max
        dzmin = float(self.grid.dz.min())
        inv_h2 = 1.0 / m.dx**2 + 1.0 / m.dy**2 + 1.0 / dzmin**2
        # body accelerations (gravity) enter as in Kang, Fedkiw & Liu (2000): rate = (c + sqrt(c^2 + 4|g|/h))/2
        hmin = min(m.dx, m.dy, float(self.grid.dz.min()))
        ga = 4.0 * float(np.linalg.norm(self.gravity)) / hmin
        c_sum, c_ax = cu + cv + cw, max(cu, cv, cw)
        c_sum = 0.5 * (c_sum + np.sqrt(c_sum**2 + ga))
        c_ax = 0.5 * (c_ax + np.sqrt(c_ax**2 + ga))
        return {"courant": dt * c_sum, "courant_axis": dt * c_ax,
                "diffusion": dt * nu * inv_h2, "sponge": dt * (self.sponge.rate if self.sponge else 0.0)}

    def _limits(self) -> dict[str, float]:
        lim = {"courant": self.courant_max, "diffusion": 0.6 if self.scheme == "rk3" else 0.25,
               "sponge": 1.0}
        if self.two_phase:
            lim["courant_axis"] = 0.5
        return lim

    def stable_dt(self, safety: float = 1.0) -> float:
        """Largest dt satisfying every stability limit (times ``safety``)."""
        nums = self.stability_numbers(1.0)
        dt = np.inf
        for key, lim in self._limits().items():
            if nums[key] > 0:
                dt = min(dt, lim / nums[key])
        return float(safety * dt)

    def check_dt(self, dt: float) -> None:
        if not (np.isfinite(dt) and dt > 0):
            raise InputError("dt", dt, "a positive time step in s")
        nums = self.stability_numbers(dt)
        for key, lim in self._limits().items():
            if nums[key] > lim * (1.0 + 1e-9):
                raise InputError("dt", dt, f"<= {self.stable_dt():.4g} s",
                                 hint=f"{key} number {nums[key]:.3g} exceeds the stable limit {lim} of the "
                                      f"{self.scheme} scheme; reduce dt or use advance_to() with CFL control")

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
            self._advect_fraction(dt)
            a_mom = self.alpha if a_old is None else 0.5 * (a_old + self.alpha)
            rho_c = self._density_cells(a_mom)
            mu_c = self._viscosity_cells(a_mom)
            rho_f = ops.face_average(rho_c, m)
            self._lu = None                   # new densities: refactorise on first use
        else:
            rho_c = np.full(self.grid.padded, self.rho) if self.cs is not None else None
            mu_c = np.full(self.grid.padded, self.rho * self.nu)
            rho_f = (self.rho,) * 3
        vel = [self.u, self.v, self.w]
        self._vel_start = vel                 # step-start velocity (mass-consistent convection); not modified
        if self.scheme == "rk3":
            n_prev = None
            t = t0
            for k in range(3):
                h = (RK3_GAMMA[k] + RK3_ZETA[k]) * dt
                n_new = self._rhs(*vel, t, rho_c, rho_f, mu_c)
                new = [q.copy() for q in vel]
                for c in range(3):
                    upd = RK3_GAMMA[k] * n_new[c]
                    if n_prev is not None:
                        upd += RK3_ZETA[k] * n_prev[c]
                    new[c][I, I, I] += dt * upd
                t = t + h
                self._project(new, vel, t, h, rho_f)
                vel = new
                n_prev = n_new
        else:
            n_new = self._rhs(*vel, t0, rho_c, rho_f, mu_c)
            new = [q.copy() for q in vel]
            if self.n_old is None:
                coef = (1.0, 0.0)
            else:
                beta = dt / (2.0 * self.dt_old)
                coef = (1.0 + beta, -beta)
            for c in range(3):
                upd = coef[0] * n_new[c]
                if self.n_old is not None:
                    upd += coef[1] * self.n_old[c]
                new[c][I, I, I] += dt * upd
            self._project(new, vel, t0 + dt, dt, rho_f)
            vel = new
            self.n_old = n_new
        self.u, self.v, self.w = vel
        bc.fill_velocity(vel, t0 + dt)
        self.time = t0 + dt
        self.dt_old = dt
        self.step += 1
        if not (np.isfinite(self.u).all() and np.isfinite(self.w).all() and np.isfinite(self.v).all()):
            raise DivergenceError(f"flow solver velocity became non-finite at t = {self.time:.6g} s "
                                  f"(step {self.step}); reduce dt or check the boundary conditions")
        if self.averages is not None:
            self._accumulate(dt)

    def _project(self, new, old, t, h, rho_f):
        """Boundary faces, Dodd-Ferrante split term, constant-coefficient projection over (sub)step ``h``."""
        m, bc = self.m, self.bc
        if self.two_phase:
            r = 1.0 if self.h_old <= 0 else min(h / self.h_old, 1.0)
            p_hat = self.p + r * (self.p - self.p_prev)
            if self.pressure == "split":
                gp = ops.gradient(p_hat, m)
                for c in range(3):
                    new[c][I, I, I] -= h * (1.0 / rho_f[c] - 1.0 / self.rho0) * gp[c]
        bc.set_normal_faces(new, old, t, h)
        if self.two_phase and self.pressure in ("mg", "pcg", "direct"):
            # solve div(1/rho grad p) = div(u*)/h exactly (PCG warm-started from p_hat)
            if self.pressure == "mg":
                p = self._mg_pressure(new, h, rho_f, p_hat)
            elif self.pressure == "pcg":
                p = self._pcg_pressure(new, h, rho_f, p_hat)
            else:
                p = self._direct_pressure(new, h, rho_f)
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

    def _new_multigrid(self):
        from fowt.solver.multigrid import MultigridPCG
        return MultigridPCG(self.grid, self.bc.periodic[:2], self.bc.open_top, tol=self.pcg_tol,
                            maxiter=self.pcg_maxiter, smoothing=self.mg_smoothing)

    def _mg_pressure(self, vel, h, rho_f, p0):
        """Variable-coefficient pressure by multigrid-preconditioned CG (:mod:`fowt.solver.multigrid`),
        warm-started from the extrapolated pressure ``p0``. The hierarchy is built once per time step: the face
        densities of a step are one tuple shared by its substeps (kept referenced, so its identity is a safe
        test)."""
        g, mg = self.grid, self._mg
        mg.tol, mg.maxiter = self.pcg_tol, self.pcg_maxiter    # the solver's attributes stay the settings
        if self._mg_rho is not rho_f:
            mg.set_density(rho_f)
            self._mg_rho = rho_f
        b = -ops.divergence(*vel, self.m) / h * g.cell_volumes()
        x = mg.solve(b, p0[I, I, I], where=f"at t = {self.time:.6g} s (step {self.step})")
        self.pcg_iterations = mg.iterations
        p = np.zeros(g.padded)
        p[I, I, I] = x
        self.bc.fill_pressure(p)
        return p

    def _pcg_pressure(self, vel, h, rho_f, p0):
        """Variable-coefficient pressure by conjugate gradients preconditioned with the fast constant-coefficient
        solver (the Dodd-Ferrante split solve is the preconditioner; Krylov fallback of the issue)."""
        from scipy.sparse.linalg import LinearOperator, cg

        g, m, bc = self.grid, self.m, self.bc
        shp = g.shape
        n = g.ncells
        vol = g.cell_volumes()
        work = np.zeros(g.padded)
        inv_r = [1.0 / r for r in rho_f]

        def amul(x):   # -div(1/rho grad p), volume-weighted so the operator is symmetric positive (semi)definite
            work[I, I, I] = x.reshape(shp)
            bc.fill_pressure(work)
            gx, gy, gz = ops.gradient(work, m)
            fx, fy, fz = np.zeros(self.u.shape), np.zeros(self.v.shape), np.zeros(self.w.shape)
            fx[I, I, I], fy[I, I, I], fz[I, I, I] = gx * inv_r[0], gy * inv_r[1], gz * inv_r[2]
            self._zero_wall_fluxes(fx, fy, fz)
            return (-ops.divergence(fx, fy, fz, m) * vol).ravel()

        def prec(r):
            return -self.poisson.solve((r.reshape(shp) / vol)).ravel() * self.rho_ref

        b = (-ops.divergence(*vel, m) / h * vol).ravel()
        A = LinearOperator((n, n), matvec=amul, dtype=float)
        M = LinearOperator((n, n), matvec=prec, dtype=float)
        count = [0]

        def cb(_):
            count[0] += 1

        x, info = cg(A, b, x0=p0[I, I, I].ravel(), rtol=self.pcg_tol, atol=0.0, maxiter=self.pcg_maxiter,
                     M=M, callback=cb)
        self.pcg_iterations = count[0]
        if info != 0:
            from fowt.errors import ConvergenceError
            raise ConvergenceError(f"variable-density pressure (PCG) did not converge in {self.pcg_maxiter} "
                                   f"iterations at t = {self.time:.6g} s")
        p = np.zeros(g.padded)
        p[I, I, I] = x.reshape(shp)
        bc.fill_pressure(p)
        return p

    def _direct_pressure(self, vel, h, rho_f):
        """Variable-coefficient pressure by a sparse direct solve (SuperLU) of the volume-weighted
        div(1/rho grad p) = div(u*)/h, assembled vectorised from the face densities (small grids). The density
        is fixed over a time step, so the factorisation is computed once per step and reused by the RK3
        substeps (only the right-hand side changes)."""
        g = self.grid
        if self._lu is None:
            self._lu = self._factorise_variable_poisson(rho_f)
        b = (ops.divergence(*vel, self.m) / h * g.cell_volumes()).ravel()
        x = self._lu.solve(b)
        p = np.zeros(g.padded)
        p[I, I, I] = x.reshape(g.shape)
        self.bc.fill_pressure(p)
        return p

    def _factorise_variable_poisson(self, rho_f):
        """Sparse LU (SuperLU, minimum-degree ordering on A + A^T for this symmetric matrix) of the
        volume-weighted variable-coefficient Laplacian div(1/rho grad .) with the pressure boundary conditions."""
        import scipy.sparse as sp
        from scipy.sparse.linalg import splu

        g, bc = self.grid, self.bc
        nx, ny, nz = g.shape
        n = g.ncells
        idx = np.arange(n).reshape(g.shape)
        dz = g.dz
        rows, cols, vals = [], [], []
        diag = np.zeros(g.shape)

        def couple(a, b, t, sl_a, sl_b):
            rows.extend([a.ravel(), b.ravel()])
            cols.extend([b.ravel(), a.ravel()])
            vals.extend([t.ravel(), t.ravel()])
            diag[sl_a] -= t
            diag[sl_b] -= t

        ru, rv, rw = (np.broadcast_to(r, g.shape) for r in rho_f)
        tx = g.dy * dz[None, None, :] / g.dx / ru          # face east of each cell
        ty = g.dx * dz[None, None, :] / g.dy / rv
        tz = g.dx * g.dy / g.dzc[None, None, 1:] / rw       # face above each cell (1..nz)
        s_ = np.s_
        if nx > 1:
            couple(idx[:-1], idx[1:], tx[:-1], s_[:-1], s_[1:])
            if bc.periodic[0]:
                couple(idx[-1:], idx[:1], tx[-1:], s_[-1:], s_[:1])
        if ny > 1:
            couple(idx[:, :-1], idx[:, 1:], ty[:, :-1], s_[:, :-1], s_[:, 1:])
            if bc.periodic[1]:
                couple(idx[:, -1:], idx[:, :1], ty[:, -1:], s_[:, -1:], s_[:, :1])
        if nz > 1:
            couple(idx[:, :, :-1], idx[:, :, 1:], tz[:, :, :-1], s_[:, :, :-1], s_[:, :, 1:])
        if bc.open_top:
            diag[:, :, -1] -= 2.0 * tz[:, :, -1]
        self._pinned = not bc.open_top
        if self._pinned:
            # pure Neumann: one extra diagonal term c in cell 0; summing all equations gives c p_0 = sum(b) = 0
            # for a compatible right-hand side, so p_0 = 0 and every original equation holds
            diag.flat[0] -= abs(diag.flat[0])
        rows.append(idx.ravel())
        cols.append(idx.ravel())
        vals.append(diag.ravel())
        A = sp.csc_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n))
        return splu(A, permc_spec="MMD_AT_PLUS_A", options={"SymmetricMode": True})

    def _periodic_faces(self, vel):
        """Copy the last interior face of a periodic axis onto face 0 (the west/south face of the first cell),
        which the interior corrections do not update."""
        g, bc = self.grid, self.bc
        if bc.periodic[0]:
            vel[0][0] = vel[0][g.nx]
        if bc.periodic[1]:
            vel[1][:, 0] = vel[1][:, g.ny]

    def _zero_wall_fluxes(self, fx, fy, fz):
        """Homogeneous Neumann pressure: no gradient flux through non-periodic, non-open boundary faces."""
        g, bc = self.grid, self.bc
        if not bc.periodic[0]:
            fx[0] = 0.0
            fx[g.nx] = 0.0
        else:
            fx[0] = fx[g.nx]
        if not bc.periodic[1]:
            fy[:, 0] = 0.0
            fy[:, g.ny] = 0.0
        else:
            fy[:, 0] = fy[:, g.ny]
        fz[:, :, 0] = 0.0
        if not bc.open_top:
            fz[:, :, g.nz] = 0.0

    @property
    def rho_ref(self) -> float:
        tp = self.two_phase
        return np.sqrt(tp.rho_liquid * tp.rho_gas) if tp else self.rho

    def _advect_fraction(self, dt: float) -> None:
        g, bc = self.grid, self.bc
        a = self.alpha
        c = (a[I, I, I] >= 0.5).astype(float)
        wlic = self._wlic_weights(a) if self._wlic else [None] * 3
        slopes = self._height_function_slopes(a) if self._wlic and self._hf else [None] * 3
        order = (0, 1, 2) if self.step % 2 == 0 else (2, 1, 0)
        vel = (self.u, self.v, self.w)
        widths = (np.full(g.nx + 2, g.dx), np.full(g.ny + 2, g.dy), g.dz_g)
        # mass fluxes of the step through every cell face, laid out like u, v, w (kg/m^2/s): the air moves
        # with the face velocity, the liquid with the THINC flux; the WY compression terms sum to c div(u) = 0
        # (recorded only for convection='consistent')
        tp = self.two_phase
        record = self.convection == "consistent"
        mflux = [tp.rho_gas * q for q in vel] if record else None
        for ax in order:
            if (g.nx, g.ny, g.nz)[ax] == 1 and not np.any(vel[ax]):
                continue
            bc.fill_fraction(a, self.time)
            a[I, I, I], vol = vof.sweep(a, vel[ax], ax, dt, widths[ax], c, return_flux=True,
                                        periodic=ax < 2 and bc.periodic[ax], weight=wlic[ax],
                                        tangent_slope=slopes[ax])
            if record:
                sl = [I, I, I]
                sl[ax] = slice(0, -1)
                mflux[ax][tuple(sl)] += ((tp.rho_liquid - tp.rho_gas) / dt) * vol
        if record:
            self._fill_flux_ghosts(mflux)
            self._mass_flux = mflux
        sp = self.sponge
        if sp is not None and sp.still_water_level is not None:
            zf = g.zf
            target = np.clip((sp.still_water_level - zf[:-1]) / g.dz, 0.0, 1.0)[None, None, :]
            sc = self._sig[1]
            a[I, I, I] -= dt * sc * (a[I, I, I] - target)
        bc.fill_fraction(a, self.time + dt)

    def _wlic_weights(self, a):
        """WLIC weights of the interface normal (:func:`fowt.solver.vof.wlic_weights`)."""
        self.bc.fill_fraction(a, self.time)
        return vof.wlic_weights(a, self.grid)

    def _height_function_slopes(self, a, half_width: int = 3):
        """Height-function slopes of the horizontal sweeps (:func:`fowt.solver.vof.height_function_slopes`)."""
        self.bc.fill_fraction(a, self.time)
        return vof.height_function_slopes(a, self.grid, half_width)

    def _fill_flux_ghosts(self, f):
        """Ghost values of staggered face fluxes: periodic copies, else zero-gradient copies (the boundary faces
        themselves are the VOF's fluxes and stay)."""
        g = self.grid
        for ax in range(3):
            n = (g.nx, g.ny, g.nz)[ax]
            for c, q in enumerate(f):
                if ax < 2 and self.bc.periodic[ax]:
                    q[_sl(ax, 0)] = q[_sl(ax, n)]
                    q[_sl(ax, n + 1)] = q[_sl(ax, 1)]
                elif c == ax:
                    q[_sl(ax, n + 1)] = q[_sl(ax, n)]
                else:
                    q[_sl(ax, 0)] = q[_sl(ax, 1)]
                    q[_sl(ax, n + 1)] = q[_sl(ax, n)]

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
        return float(np.sum(self.alpha[I, I, I] * self.grid.cell_volumes()))

    def sample(self, points: np.ndarray) -> np.ndarray:
        """Velocity (N, 3) at ``points`` (N, 3): trilinear interpolation of the cell-centred velocity
        (constant extrapolation within half a cell of the boundary)."""
        return trilinear(self.grid, self.cell_velocity(), points)

    def enable_averaging(self) -> None:
        """Start on-the-fly time averages of the cell-centred velocity and its products."""
        shp = self.grid.shape
        self.averages = {"weight": np.zeros(1), "u": np.zeros((3,) + shp), "uu": np.zeros((6,) + shp)}

    def _accumulate(self, dt: float) -> None:
        uc = self.cell_velocity()[:, I, I, I]
        av = self.averages
        av["weight"] += dt
        av["u"] += dt * uc
        for n, (a, b) in enumerate(_PAIRS):
            av["uu"][n] += dt * uc[a] * uc[b]

    def mean_and_stresses(self) -> tuple[np.ndarray, np.ndarray]:
        """Time-mean velocity (3, nx, ny, nz) and Reynolds stresses <u_i' u_j'> (6: xx, yy, zz, xy, xz, yz)."""
        av = self.averages
        if av is None or av["weight"][0] <= 0:
            raise InputError("averages", None, "enable_averaging() and at least one step")
        wgt = av["weight"][0]
        mean = av["u"] / wgt
        stress = np.empty_like(av["uu"])
        for n, (a, b) in enumerate(_PAIRS):
            stress[n] = av["uu"][n] / wgt - mean[a] * mean[b]
        return mean, stress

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


_PAIRS = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))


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
