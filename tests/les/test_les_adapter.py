"""The LES flow model of the coupled loop (fowt.coupling.les): momentum of the spread forces, sampling,
sub-cycling, bit-exact state, and the case -> grid mapping."""

import numpy as np
import pytest

from fowt.alm import TipLoss
from fowt.coupling.les import LESFlow, LESSettings, build_les_flow, flow_model_for_case
from fowt.coupling.flowmodel import FlowModel
from fowt.errors import InputError
from fowt.solver.boundary import Boundaries, Periodic, Slip
from fowt.solver.flow import FlowSolver
from fowt.solver.grid import Grid


def _box(rho=1.225, n=(24, 18, 10), h=2.0):
    g = Grid.uniform(*n, n[0] * h, n[1] * h, n[2] * h, x0=-n[0] * h / 2, y0=-n[1] * h / 2)
    bc = Boundaries(g, **{"x-": Periodic(), "x+": Periodic(), "y-": Periodic(), "y+": Periodic(),
                          "z-": Slip(), "z+": Slip()})
    return LESFlow(FlowSolver(g, bc, nu=1e-3, rho=rho, smagorinsky=0.14))


def _momentum(flow):
    s, g = flow.solver, flow.grid
    uc = s.cell_velocity()[:, 1:-1, 1:-1, 1:-1]
    return s.rho * np.array([np.sum(uc[c] * g.cell_volumes()) for c in range(3)])


def test_spread_force_changes_the_fluid_momentum_by_force_times_dt():
    # periodic in x and y, slip in z: the pressure exerts no net horizontal force, so the x/y momentum of the
    # fluid grows by exactly F dt whatever rho is (the body force is N/m^3 and the solver divides by rho)
    for rho in (1.225, 1000.0):
        flow = _box(rho)
        assert isinstance(flow, FlowModel)
        pts = np.array([[0.3, -0.4, 10.2], [-3.0, 2.0, 9.0]])
        forces = np.array([[120.0, -40.0, 5.0], [30.0, 10.0, 0.0]])
        flow.spread(pts, forces, eps=np.array([2.0, 2.5]))   # kernels clear of the x, y ends
        dt = 0.05
        m0 = _momentum(flow)
        flow.advance(dt)
        dm = _momentum(flow) - m0
        total = forces.sum(axis=0)
        assert dm[0] == pytest.approx(total[0] * dt, rel=1e-9)
        assert dm[1] == pytest.approx(total[1] * dt, rel=1e-9)


def test_spread_widens_kernels_to_the_grid_and_integrates_to_the_point_force():
    flow = _box()
    pts = np.array([[0.0, 0.0, 10.0]])
    flow.spread(pts, np.array([[1.0, 2.0, 3.0]]), eps=np.array([0.1]))   # far below the 2 dx floor
    assert flow.eps_last[0] == pytest.approx(2.0 * 2.0)
    f = flow.solver.force[:, 1:-1, 1:-1, 1:-1]
    vol = flow.grid.cell_volumes()
    assert np.array([np.sum(f[c] * vol) for c in range(3)]) == pytest.approx([1.0, 2.0, 3.0], rel=1e-12)
    rep = flow.kernel_report(chord=np.array([2.0]))
    assert rep["eps_over_dx_min"] == pytest.approx(2.0) and rep["eps_over_c_max"] == pytest.approx(2.0)


def test_sample_interpolates_the_cell_centred_velocity_and_rejects_outside_points():
    flow = _box()
    rng = np.random.default_rng(1)
    s = flow.solver
    for q in (s.u, s.v, s.w):
        q[...] = rng.normal(size=q.shape)
    pts = np.column_stack([rng.uniform(-22, 22, 40), rng.uniform(-16, 16, 40), rng.uniform(1.5, 18.5, 40)])
    assert flow.sample(pts) == pytest.approx(s.sample(pts), abs=1e-12)
    # at a cell centre the sample is that cell's centred velocity
    g = flow.grid
    uc = s.cell_velocity()
    i, j, k = 5, 4, 3
    c = np.array([[g.xc[i], g.yc[j], g.zc_g[k]]])
    assert flow.sample(c)[0] == pytest.approx(uc[:, i, j, k], abs=1e-12)
    with pytest.raises(InputError):
        flow.sample(np.array([[0.0, 0.0, 50.0]]))
    with pytest.raises(InputError):
        flow.spread(np.array([[100.0, 0.0, 5.0]]), np.ones((1, 3)), 1.0)


def test_advance_subcycles_a_long_step_into_equal_stable_substeps():
    a, b = _box(), _box()
    for f in (a, b):
        f.solver.set_velocity(u=lambda x, y, z: 3.0 + np.sin(2 * np.pi * y / 24.0) + 0 * x)
        f.spread(np.array([[0.0, 0.0, 10.0]]), np.array([[50.0, 0.0, 0.0]]), 3.0)
    dt_stable = a.solver.stable_dt(a.safety)
    dt = 3.4 * dt_stable
    a.advance(dt)
    assert a.substeps_last == 4
    assert a.time == pytest.approx(dt, rel=1e-14)
    for _ in range(4):
        b.solver.advance(dt / 4)
    assert np.array_equal(a.solver.u, b.solver.u) and np.array_equal(a.solver.w, b.solver.w)


def test_multirate_flow_steps_once_per_flow_dt_with_the_forces_of_its_first_coupling_step():
    def make(flow_dt):
        f = _box()
        f.flow_dt = flow_dt
        f.solver.set_velocity(u=lambda x, y, z: 3.0 + np.sin(2 * np.pi * y / 36.0) + 0 * x)
        return f

    a, b = make(0.1), make(None)
    pts = np.array([[0.0, 0.0, 10.0]])
    held = None
    for k in range(10):
        moved = pts + np.array([0.0, 1.5 * k, 0.0])
        u = a.sample(moved)
        if k % 5 == 0:
            held = u                     # sampled at the flow step ...
            assert np.array_equal(u, b.sample(moved))
        else:                            # ... and held over it, point by point
            assert np.array_equal(u, held)
        f = np.array([[50.0 + k, 0.0, 0.0]])
        a.spread(pts, f, 3.0)
        if k % 5 == 0:
            b.spread(pts, f, 3.0)
        a.advance(0.02)
        assert a.time == pytest.approx(0.02 * (k + 1))
        if k % 5 == 4:
            b.advance(0.1)
            assert np.array_equal(a.solver.u, b.solver.u)
    assert a.solver.time == pytest.approx(0.2) and a.solver.step == b.solver.step


def _case_flow(tmp_seed=0):
    from fowt.cases.presets import nrel5mw_oc3

    t = nrel5mw_oc3()
    flow = build_les_flow(t, wind_speed=11.4, settings=LESSettings(cells_per_radius=3, average_start=0.0),
                          hub=(0.0, 0.0, t.geometry.hub_height))
    return t, flow


def test_state_restart_continues_bit_for_bit():
    _, a = _case_flow()
    pts = np.array([[-5.0, 0.0, 90.0], [-5.0, 30.0, 120.0]])
    f = np.array([[2e4, 0.0, 0.0], [1e4, 3e3, 0.0]])
    for _ in range(3):
        a.spread(pts, f, 5.0)
        a.advance(0.4)
    st = {k: (v.copy() if not isinstance(v, dict) else {kk: vv.copy() for kk, vv in v.items()})
          for k, v in a.state().items()}
    _, b = _case_flow()
    b.load_state(st)
    for flow in (a, b):
        for _ in range(3):
            flow.spread(pts, f, 5.0)
            flow.advance(0.4)
    for name in ("u", "v", "w", "p"):
        assert np.array_equal(getattr(a.solver, name), getattr(b.solver, name)), name
    assert a.time == b.time
    ma, sa = a.solver.mean_and_stresses()
    mb, sb = b.solver.mean_and_stresses()
    assert np.array_equal(ma, mb) and np.array_equal(sa, sb)


def test_case_domain_is_the_reference_domain_scaled_by_the_rotor_and_the_inlet_holds_the_power_law():
    from fowt.cases.oc3 import oc3_case
    from fowt.cases.presets import nrel5mw_oc3

    t = nrel5mw_oc3()
    case = oc3_case(1, model="les", duration=10.0)
    flow = flow_model_for_case(case, t, LESSettings())
    g = flow.grid
    R = t.geometry.tip_radius
    assert g.dx == pytest.approx(R / 8) and g.dy == pytest.approx(R / 8)
    scale = 2 * R / 126.0
    # the box: 2 D of inflow, 8.5 D of wake before the 0.5 D outlet sponge (the wake to x/D = 8 and the surge)
    assert g.lx == pytest.approx(11.0 * 2 * R, abs=g.dx)
    assert flow.solver.sponge.x_start - 0.0 >= 8.0 * 2 * R
    assert g.ly == pytest.approx(384.0 * scale, abs=g.dy)
    assert g.zf[-1] - g.zf[0] == pytest.approx(504.0 * scale, rel=1e-12)
    assert g.zf[0] == 0.0                                   # the still-water plane
    # the dz below the top of the rotor is the fine spacing
    fine = g.zf[1:] <= t.geometry.hub_height + R
    assert np.allclose(g.dz[fine], R / 8)
    # the inflow at the inlet: u0 (z / z_ref)^0.14
    z = np.array([30.0, 90.0, 150.0])
    u = np.array([flow.reference_wind(np.array([g.x0, 0.0, zz]))[0] for zz in z])
    assert u == pytest.approx(11.4 * (z / 90.0) ** 0.14, rel=1e-12)
    # the whole actuator line is inside
    assert flow.mesh.contains(np.array([[-5.0, 0.0, 90.0 + R], [-5.0, R, 90.0], [0.0, 0.0, 10.0]])).all()
    with pytest.raises(InputError):
        flow_model_for_case(case.replace(wind=case.wind.__class__(direction=0.3)), t)


def test_fllc_circulation_from_the_forces_is_kutta_joukowski_of_the_section_lift():
    # the one FLLC takes G = L' / (rho |W|) from the blade forces and the relative velocities the forces used;
    # that is 1/2 |W| c cl F of the sections (Kutta-Joukowski) to round-off, tip factor included
    from fowt.alm.line import ActuatorLine, RotorState
    from fowt.alm.pipeline import FilteredLiftingLineCorrection
    from fowt.cases.presets import nrel5mw

    t = nrel5mw()
    line = ActuatorLine(t, 30, nacelle=False, tower=False, tip_loss=TipLoss.SHEN)
    kin = line.kinematics(RotorState(azimuth=0.4, rotor_speed=1.2, pitch=0.02,
                                     platform_velocity=np.array([0.3, 0.0, 0.1, 0.0, 0.03, 0.0])))
    rng = np.random.default_rng(3)
    u = np.tile([8.5, 0.0, 0.0], (line.n_points, 1)) + rng.normal(scale=0.3, size=(line.n_points, 3))
    loads = line.forces(kin, u, wind_speed=11.4)
    c = FilteredLiftingLineCorrection(relaxation=1.0)
    c.observe(line, kin, u, loads.force, t.rho_air)
    s = loads.sections
    g_ref = 0.5 * np.sqrt(s.w2) * np.tile(line.sections.chord, line.n_blades) * s.cl * s.factor
    assert np.abs(c.circulation.ravel() - g_ref).max() < 1e-10 * np.abs(g_ref).max()
    assert np.allclose(c.relative_velocity, (u - kin.velocities)[line.blade], rtol=0, atol=0)
    du = c(line, kin, u, loads, np.full(line.n_points, 8.0))
    assert np.abs(du).max() > 0.1                      # a real correction (m/s)


def test_coupled_loop_on_the_les_restarts_bit_for_bit(tmp_path):
    # a coarse (R/3) LES case through the whole loop, with its les.yaml; stopped and restarted from the
    # checkpoint, the output equals the continuous run (flow arrays, FLLC state and time averages included)
    import dataclasses

    from fowt.cases.case import load_case
    from fowt.cases.oc3 import oc3_case
    from fowt.coupling.components import build_simulation
    from fowt.coupling.loop import run_simulation
    from fowt.coupling.output import read_run

    c = oc3_case(1, model="les", duration=0.6)
    c = dataclasses.replace(c, dt=0.1, platform=dataclasses.replace(c.platform, name="fixed"),
                            structure=dataclasses.replace(c.structure, elastic_blades=False),
                            aero=dataclasses.replace(c.aero, n_points=12),
                            output=dataclasses.replace(c.output, checkpoint_every=0.2))
    for d in ("a", "b"):
        c.write(tmp_path / d)
        (tmp_path / d / "les.yaml").write_text("cells_per_radius: 3\naverage_start: 0.2\n")
    with pytest.raises(InputError, match="cells_per_radius"):
        (tmp_path / "bad").mkdir()
        c.write(tmp_path / "bad")
        (tmp_path / "bad" / "les.yaml").write_text("cells_per_radiu: 3\n")
        build_simulation(load_case(tmp_path / "bad"))
    sim = build_simulation(load_case(tmp_path / "a"))
    assert sim.flow.grid.dx == pytest.approx(63.0 / 3) and sim.flow.fllc is not None
    run_simulation(sim, tmp_path / "a" / "run.h5", progress=False)
    # flow_dt = dx / (Omega R) = 0.26 s -> the LES steps every 3 coupling steps; stop in the middle of one
    assert sim.flow.flow_dt == pytest.approx(21.0 / (12.1 * np.pi / 30 * 63.0))
    run_simulation(build_simulation(load_case(tmp_path / "b")), tmp_path / "b" / "run.h5", duration=0.4,
                   progress=False)
    run_simulation(build_simulation(load_case(tmp_path / "b")), tmp_path / "b" / "run.h5", duration=0.6,
                   restart=True, progress=False)
    a, b = read_run(tmp_path / "a" / "run.h5"), read_run(tmp_path / "b" / "run.h5")
    assert a.time.size == b.time.size == 6
    assert sim.flow.solver.time == pytest.approx(0.6)
    for name in a.channels:
        assert np.array_equal(a[name], b[name]), name
    assert np.isfinite(a["rotor_power_W"]).all() and (a["rotor_thrust_N"] > 3e5).all()
    assert sim.flow.fllc.du is not None and np.abs(sim.flow.fllc.du).max() > 0.1
    assert sim.rotor.line.tip_loss is TipLoss.NONE and not sim.rotor.line.hub_loss    # the one tip-loss rule
    # outputs: VTK field (time means since 0.2 s) readable by fowt.post, PNG summary, kernel report
    from fowt.coupling.les import write_les_outputs
    from fowt.post.fields import read_vtk_field

    out = write_les_outputs(sim, tmp_path / "a")
    fld = read_vtk_field(out["vtk"])
    assert fld.has("UMean") and fld.has("UPrime2Mean") and fld.arrays["U"].shape[:3] == sim.flow.grid.shape
    assert fld.meta["rotor_diameter_m"] == pytest.approx(126.0)
    assert (tmp_path / "a" / "summary.png").stat().st_size > 10_000
    assert out["kernel"]["eps_over_dx_min"] == pytest.approx(2.0)
    assert out["kernel"]["eps_over_c_min"] == pytest.approx(2 * 21.0 / sim.rotor.sections.chord.max())
