"""convection='consistent': the momentum is transported with the VOF's own mass fluxes (Rudman 1998;
Arrufat et al. 2021), so (1) the recorded mass fluxes reproduce the density change of every cell to round-off,
and (2) a dense blob carried by a sheared, rotational flow at density ratio 833 in a periodic box keeps the total
momentum (the velocity-form TVD convection loses 3e-4 of it in the same run)."""

import numpy as np

from fowt.solver import operators as ops
from fowt.solver.boundary import Boundaries, Periodic, Slip
from fowt.solver.flow import FlowSolver, TwoPhase
from fowt.solver.grid import Grid

I = slice(1, -1)
U = 0.7


def _box():
    g = Grid(24, 1, 1.0, 1.0 / 24, np.linspace(0.0, 1.0, 25))
    bc = Boundaries(g, **{"x-": Periodic(), "x+": Periodic(), "y-": Periodic(), "y+": Periodic(),
                          "z-": Slip(), "z+": Slip()})
    s = FlowSolver(g, bc, two_phase=TwoPhase(mu_liquid=0.0, mu_gas=0.0), convection="consistent",
                   pressure="direct")
    s.set_fraction(lambda x, y, z: (x - 0.5) ** 2 + (z - 0.5) ** 2 < 0.2**2, subsamples=6)
    s.set_velocity(u=lambda x, y, z: U + 0 * x)
    return s


def test_mass_fluxes_reproduce_the_density_change():
    s = _box()
    for _ in range(5):
        rho0 = s._density_cells(s.alpha)[I, I, I]
        dt = s.stable_dt(0.8)
        s.advance(dt)
        rho1 = s._density_cells(s.alpha)[I, I, I]
        div = ops.divergence(*s._mass_flux, s.m)
        assert np.abs(rho1 - rho0 + dt * div).max() < 1e-10 * 1000.0


def test_total_momentum_is_conserved_across_the_density_jump():
    s = _box()
    s.set_velocity(u=lambda x, y, z: 0.5 + 0.3 * np.sin(2 * np.pi * z) + 0 * x,
                   w=lambda x, y, z: 0.2 * np.sin(2 * np.pi * x) * np.sin(np.pi * z))
    g = s.grid
    v0 = s.liquid_volume()

    def momentum():
        ru, _, _ = ops.face_average(s._density_cells(s.alpha), s.m)
        return float(np.sum(ru * s.u[I, I, I]) * g.dx * g.dy * g.dz[0])

    m0 = momentum()
    while s.time < 0.5:
        s.advance(min(s.stable_dt(0.8), 0.5 - s.time))
    assert abs(momentum() - m0) / abs(m0) < 1e-5          # measured 5e-7 (the round-off remainder projection)
    assert abs(s.liquid_volume() - v0) / v0 < 1e-12


def test_height_function_line_flux_geometry():
    """The straight-interface flux of the horizontal sweeps: the line placed by the closed-form inverse holds
    the cell's fraction, and the swept volumes are the exact areas under the line."""
    from fowt.solver.vof import _line_fluxes, _line_height, _line_integral

    rng = np.random.default_rng(3)
    a = rng.uniform(0.0, 1.0, 20000)
    b = np.concatenate([rng.uniform(-0.5, 0.5, 10000), rng.uniform(-8.0, 8.0, 10000)])
    assert np.abs(_line_integral(_line_height(a, b), b, 0.0, 1.0) - a).max() < 1e-9
    # diagonal line through the centre (slope 1, half full): right half holds int_0.5^1 x dx = 3/8
    fr, fl = _line_fluxes(np.array([0.5]), np.array([1.0]), np.array([0.5]), np.array([0.5]))
    assert abs(fr[0] - 0.375) < 1e-14 and abs(fl[0] - 0.125) < 1e-14
    # level interface: swept volume = fraction x swept width
    fr, fl = _line_fluxes(np.array([0.3]), np.array([0.0]), np.array([0.4]), np.array([0.2]))
    assert abs(fr[0] - 0.12) < 1e-14 and abs(fl[0] - 0.06) < 1e-14


def test_two_phase_eddy_viscosity_density_option():
    """eddy_density='gas': the Smagorinsky eddy viscosity of a two-phase LES is rho_gas nu_t in every cell (the
    air's LES over a laminar liquid), 'mixture' rho nu_t; other values are refused by name."""
    import numpy as np
    import pytest as _pytest

    from fowt.errors import InputError
    from fowt.solver.boundary import Boundaries, Slip
    from fowt.solver.flow import FlowSolver, TwoPhase
    from fowt.solver.grid import Grid

    g = Grid(8, 4, 8.0, 4.0, np.linspace(-2.0, 2.0, 9))
    bc = Boundaries(g, **{k: Slip() for k in ("x-", "x+", "y-", "y+", "z-", "z+")})
    rng = np.random.default_rng(3)
    out = {}
    for mode in ("mixture", "gas"):
        s = FlowSolver(g, bc, two_phase=TwoPhase(), smagorinsky=0.14, eddy_density=mode, pressure="split")
        s.set_fraction(lambda x, y, z: z < 0.0)
        s.set_velocity(u=lambda x, y, z: 1.0 + 0.3 * np.sin(x) * np.cos(z))
        u, v, w = s.u, s.v, s.w
        rho_c = s._density_cells(s.alpha)
        mu_c = s._viscosity_cells(s.alpha)
        out[mode] = [np.array(x) for x in s._stress_divergence(u, v, w, rho_c, mu_c)]
    # in the air (top half) both models agree; in the water the gas-density eddy viscosity is ~1000x smaller
    top = slice(g.nz // 2 + 1, None)
    assert np.allclose(out["gas"][0][..., top], out["mixture"][0][..., top], rtol=1e-6, atol=1e-12)
    assert not np.allclose(out["gas"][0], out["mixture"][0])
    with _pytest.raises(InputError, match="eddy_density"):
        FlowSolver(g, bc, two_phase=TwoPhase(), smagorinsky=0.14, eddy_density="liquid")
