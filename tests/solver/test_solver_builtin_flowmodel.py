"""The built-in solver behind the FlowModel protocol: momentum given to the fluid equals the impulse of the
spread forces (Newton's second law, exact with the renormalised kernel), exact sampling of linear fields, and
bit-exact restart through state()/load_state()."""

import numpy as np

from fowt.coupling.les import LESFlow
from fowt.coupling.flowmodel import FlowModel
from fowt.solver.boundary import Boundaries, Inlet, Outlet, Periodic, Slip
from fowt.solver.flow import FlowSolver
from fowt.solver.grid import Grid, stretched_faces


def _periodic_box():
    zf = stretched_faces(0.0, 64.0, 2.0, 24.0, 40.0, ratio=1.1)
    g = Grid(16, 16, 64.0, 64.0, zf)
    bc = Boundaries(g, **{"x-": Periodic(), "x+": Periodic(), "y-": Periodic(), "y+": Periodic(),
                          "z-": Slip(), "z+": Slip()})
    return FlowSolver(g, bc, nu=1.5e-5, rho=1.225, smagorinsky=0.14)


def test_protocol_and_momentum_balance():
    flow = LESFlow(_periodic_box())
    assert isinstance(flow, FlowModel)
    pts = np.array([[30.0, 31.0, 32.0], [34.0, 30.0, 33.0]])
    forces = np.array([[-150.0, 20.0, 0.0], [-50.0, -10.0, 0.0]])
    eps = np.array([6.0, 7.0])
    dt, n = 0.5, 4
    for _ in range(n):
        flow.spread(pts, forces, eps)
        flow.advance(dt)
    s = flow.solver
    vol = s.grid.dx * s.grid.dy * s.grid.dz[None, None, :]
    # x and y momentum (periodic directions: pressure and friction exert no net force)
    px = s.rho * np.sum(s.u[1:-1, 1:-1, 1:-1] * vol)
    py = s.rho * np.sum(s.v[1:-1, 1:-1, 1:-1] * vol)
    impulse = forces.sum(axis=0) * dt * n
    np.testing.assert_allclose([px, py], impulse[:2], rtol=1e-9)
    assert flow.time == dt * n


def test_sampling_linear_field_exact():
    flow = LESFlow(_periodic_box())
    s = flow.solver
    g = s.grid
    s.u[...] = 0.1 * g.zc_g[None, None, :] + 2.0
    s.bc.fill_velocity([s.u, s.v, s.w], 0.0)
    z = np.array([5.0, 27.3, 33.3, 50.1])
    pts = np.column_stack([np.full(4, 20.3), np.full(4, 17.0), z])
    u = flow.sample(pts)
    np.testing.assert_allclose(u[:, 0], 0.1 * z + 2.0, rtol=1e-12)


def test_restart_bit_exact_with_pending_force():
    def make():
        g = Grid.uniform(24, 8, 8, 96.0, 32.0, 32.0)
        bc = Boundaries(g, **{"x-": Inlet(lambda t, x, y, z: (8.0 + 0 * z, 0.0, 0.0)), "x+": Outlet(),
                              "y-": Slip(), "y+": Slip(), "z-": Slip(), "z+": Slip()})
        s = FlowSolver(g, bc, nu=1.5e-5, smagorinsky=0.14)
        s.set_velocity(u=lambda x, y, z: 8.0 + 0 * x)
        return LESFlow(s)

    pts = np.array([[40.0, 16.0, 16.0]])
    f = np.array([[-500.0, 0.0, 30.0]])
    a = make()
    for _ in range(3):
        a.spread(pts, f, np.array([5.0]))
        a.advance(0.7)
    a.spread(pts, f, np.array([5.0]))
    st = a.state()
    a.advance(0.7)
    ref = a.sample(pts)
    b = make()
    b.load_state({k: v.copy() for k, v in st.items()})
    b.advance(0.7)
    assert np.array_equal(b.sample(pts), ref)
    assert a.substeps_last >= 1 and b.time == a.time
