"""Multigrid-preconditioned CG (``pressure='mg'``, :mod:`fowt.solver.multigrid`) for the variable-density
pressure: the same solution as the sparse direct solve of ``pressure='direct'`` on a two-phase field with a
wavy free surface at density ratio 1000 and stretched z, for every pressure boundary type; few iterations
(a convergence property of the V-cycle, independent of the machine); a symmetric preconditioner (CG needs one);
and the same wave as ``pressure='direct'`` in a short wave-tank run."""

import numpy as np
import pytest

from fowt.errors import ConvergenceError
from fowt.solver import operators as ops
from fowt.solver.boundary import Boundaries, OpenTop, Periodic, Slip, Wall
from fowt.solver.flow import FlowSolver, TwoPhase
from fowt.solver.grid import Grid, stretched_faces
from fowt.solver.inflow import StokesWave2
from fowt.solver.multigrid import MultigridPCG

RATIO_1000 = TwoPhase(rho_liquid=1000.0, rho_gas=1.0)
SIDES = {
    "open top, walls": {"x-": Wall(), "x+": Wall(), "y-": Slip(), "y+": Slip(), "z-": Slip(), "z+": OpenTop()},
    "periodic x y, open top": {"x-": Periodic(), "x+": Periodic(), "y-": Periodic(), "y+": Periodic(),
                               "z-": Slip(), "z+": OpenTop()},
    "closed (pure Neumann)": {"x-": Slip(), "x+": Slip(), "y-": Slip(), "y+": Slip(), "z-": Slip(),
                              "z+": Wall()},
}


def _field(sides, shape=(24, 12)):
    """A 3-D two-phase box with a wavy free surface (amplitude 8 fine cells), stretched z (ratio 1.15, cells
    4x finer near the surface than dx), and its face densities."""
    nx, ny = shape
    lx, ly = 2.0, 1.0
    zf = stretched_faces(-1.0, 0.6, lx / nx / 4, -0.12, 0.12, ratio=1.15, dz_max=lx / nx)
    g = Grid(nx, ny, lx, ly, zf)
    s = FlowSolver(g, Boundaries(g, **sides), two_phase=RATIO_1000, gravity=(0.0, 0.0, -9.81),
                   pressure="direct")
    s.set_fraction(lambda x, y, z: z < 0.08 * np.sin(2 * np.pi * x / lx) * np.cos(2 * np.pi * y / ly)
                   + 0.02 * np.cos(6 * np.pi * x / lx))
    rho_f = ops.face_average(s._density_cells(s.alpha), s.m)
    return s, rho_f


def _direct(s, rho_f, b):
    """Solution of the volume-weighted -div(1/rho grad p) = b by the solver's own sparse LU (it factorises
    div(1/rho grad), hence the sign; pure Neumann: pinned in cell 0)."""
    lu = s._factorise_variable_poisson(rho_f)
    return -lu.solve(b.ravel()).reshape(b.shape)


@pytest.mark.parametrize("harmonic", [False, True], ids=["scaled-galerkin", "harmonic"])
@pytest.mark.parametrize("kind", list(SIDES))
def test_mg_pcg_equals_direct_solve(kind, harmonic):
    s, rho_f = _field(SIDES[kind])
    g = s.grid
    assert g.dz.max() / g.dz.min() > 3.5          # stretched
    bc = s.bc
    mg = MultigridPCG(g, bc.periodic[:2], bc.open_top, tol=1e-10, maxiter=40, harmonic=harmonic)
    mg.set_density(rho_f)
    assert mg.n_levels >= 3
    rng = np.random.default_rng(3)
    for rhs in ("random", "smooth"):
        if rhs == "random":
            b = rng.standard_normal(g.shape)
        else:   # the divergence of a smooth velocity field, as in a projection
            x, z = g.xc[1:-1, None, None], g.zc_g[None, None, 1:-1]
            b = np.cos(np.pi * x) * np.exp(-z ** 2) * g.cell_volumes() + 0.0 * g.yc[None, 1:-1, None]
        if not bc.open_top:
            b = b - b.mean()
        ref = _direct(s, rho_f, b)
        p = mg.solve(b)
        if not bc.open_top:                         # defined up to a constant
            p, ref = p - p.mean(), ref - ref.mean()
        err = np.abs(p - ref).max() / np.abs(ref).max()
        assert err < 1e-8, (kind, rhs, err)
        # measured 8-9 iterations for 1e-10 (random and smooth right-hand sides, all three boundary types,
        # both coarse operators; errors 3e-13 to 3e-11)
        assert mg.iterations <= 12, (kind, rhs, mg.iterations)
        res = np.linalg.norm(b - mg.apply(p)) / np.linalg.norm(b)
        assert res <= 1e-10


def test_mg_odd_sizes_and_two_dimensional():
    """Odd cell counts (one-cell aggregates at the ends, an odd periodic axis) and a 2-D tank (ny = 1)."""
    for shape, sides in (((27, 7), SIDES["periodic x y, open top"]), ((45, 1), SIDES["open top, walls"])):
        s, rho_f = _field(sides, shape)
        mg = MultigridPCG(s.grid, s.bc.periodic[:2], s.bc.open_top, tol=1e-10, maxiter=40)
        mg.set_density(rho_f)
        b = np.random.default_rng(5).standard_normal(s.grid.shape)
        p = mg.solve(b)
        ref = _direct(s, rho_f, b)
        assert np.abs(p - ref).max() / np.abs(ref).max() < 1e-8, shape
        assert mg.iterations <= 14, (shape, mg.iterations)   # measured 11 and 9


def test_vcycle_is_symmetric_positive():
    """CG needs a symmetric positive definite preconditioner: x.B y = y.B x and x.B x > 0 to round-off."""
    s, rho_f = _field(SIDES["periodic x y, open top"], (27, 6))
    mg = MultigridPCG(s.grid, (True, True), True)
    mg.set_density(rho_f)
    rng = np.random.default_rng(0)
    x, y = rng.standard_normal((2,) + s.grid.shape)
    bx, by = np.zeros_like(x), np.zeros_like(y)
    mg.vcycle(x, bx)
    mg.vcycle(y, by)
    assert abs(np.vdot(x, by) - np.vdot(y, bx)) < 1e-12 * abs(np.vdot(x, by)) + 1e-14
    assert np.vdot(x, bx) > 0 and np.vdot(y, by) > 0


def test_mg_not_converging_raises():
    s, rho_f = _field(SIDES["open top, walls"])
    mg = MultigridPCG(s.grid, (False, False), True, tol=1e-14, maxiter=2)
    mg.set_density(rho_f)
    with pytest.raises(ConvergenceError, match="multigrid.*2 iterations.*at the test"):
        mg.solve(np.random.default_rng(1).standard_normal(s.grid.shape), where="at the test")


def _tank(pressure, ny=2):
    """A thin 3-D numerical wave tank: second-order Stokes inlet (H/lambda = 0.03, kh = 2.4), wall at the end,
    sponge, open top, ~12 cells per wavelength and 5 per height, stretched z."""
    wave = StokesWave2(height=0.046, period=1.0, depth=0.6, ramp_time=1.0)
    lam = wave.wavelength
    dx = lam / 12
    zf = stretched_faces(-0.6, 0.4 * lam, wave.height / 5, -wave.height, wave.height, ratio=1.2, dz_max=dx)
    nx = 36
    g = Grid(nx, ny, nx * dx, ny * dx, zf)
    from fowt.solver.flow import Sponge
    bc = Boundaries(g, **{"x-": wave.inlet(), "x+": Wall(), "y-": Periodic(), "y+": Periodic(), "z-": Slip(),
                          "z+": OpenTop()})
    s = FlowSolver(g, bc, two_phase=RATIO_1000, gravity=(0.0, 0.0, -9.81), pressure=pressure,
                   sponge=Sponge(x_start=2.0 * lam, x_end=3.0 * lam, rate=10.0, still_water_level=0.0))
    s.set_fraction(lambda x, y, z: z < 0.0)
    s.hydrostatic_pressure()
    return s, wave


def test_wave_tank_mg_same_wave_as_direct():
    """Two wave periods of a generated wave (218 steps): surface elevation of every column and the velocity agree
    with the sparse-direct pressure to 1e-5 of the wave height and 1e-4 of the orbital velocity scale
    (measured 6e-7 and 1.1e-5: the CG tolerance 1e-6 per substep)."""
    runs = {}
    for pressure in ("direct", "mg"):
        s, wave = _tank(pressure)
        dt = 0.6 * s.stable_dt()          # fixed dt (the same steps for both), Courant ~0.4 at the crests
        iters = []
        while s.time < 2.0:
            s.advance(min(dt, 2.0 - s.time))
            iters.append(s.pcg_iterations)
        eta = np.sum(s.alpha[1:-1, 1:-1, 1:-1] * s.grid.dz, axis=2) - 0.6
        runs[pressure] = (eta, s.u.copy(), s.w.copy(), iters, s.divergence_max())
    eta_d, u_d, w_d, _, _ = runs["direct"]
    eta_m, u_m, w_m, iters, div = runs["mg"]
    H = wave.height
    assert np.abs(eta_d).max() > 0.3 * H                 # the wave has arrived in the tank
    assert np.abs(eta_m - eta_d).max() < 1e-5 * H, np.abs(eta_m - eta_d).max() / H
    vel = np.pi * H / 1.0                                 # orbital velocity scale omega a
    assert np.abs(u_m - u_d).max() < 1e-4 * vel
    assert np.abs(w_m - w_d).max() < 1e-4 * vel
    assert div < 1e-10                                    # the final FFT projection of the remainder
    assert max(iters) <= 8, max(iters)                    # measured: 1-4 per substep (mean 2) at 1e-6


def test_mg_restart_is_bit_exact():
    s, _ = _tank("mg", ny=1)
    dt = 0.9 * s.stable_dt()
    for _ in range(3):
        s.advance(dt)
    st = s.state()
    s.advance(dt)
    s.advance(dt)
    t, _ = _tank("mg", ny=1)
    t.load_state(st)
    t.advance(dt)
    t.advance(dt)
    assert np.array_equal(s.u, t.u) and np.array_equal(s.alpha, t.alpha) and np.array_equal(s.p, t.p)


def test_flow_solver_mg_non_convergence_names_time_and_step():
    s, _ = _tank("mg", ny=1)
    s.pcg_tol, s.pcg_maxiter = 1e-15, 1
    with pytest.raises(ConvergenceError, match=r"multigrid.*at t = .* s \(step 0\)"):
        s.advance(0.5 * s.stable_dt())


def test_mg_bad_options_refused():
    from fowt.errors import InputError
    s, _ = _field(SIDES["open top, walls"], (4, 2))
    for kw in ({"smoothing": 0}, {"tol": 1.5}, {"maxiter": 0}):
        with pytest.raises(InputError):
            MultigridPCG(s.grid, (False, False), True, **kw)
