"""The coupled LES with a free surface (``LESSettings.free_surface``): water below the still-water level, the
case's second-order Stokes wave entering at the inlet under the power-law wind (VOF, pressure='mg').

* the wave: at a probe near the inlet the surface moves with the case's wave (crest-to-trough height within
  10 % of the case's 2 x amplitude once the ramp is over, at R/4: 9 cells per wavelength, 4 per height);
* the water volume: changes only by what the inlet brings in (the wave's volume flux, integrated from its
  kinematics), the fraction stays in [0, 1];
* the coupled loop on the two-phase LES: rotor power and thrust within 2 % of the same run on the single-phase
  LES (the hub-height wind barely sees the waves), and a restart from the checkpoint continues bit for bit.
"""

import dataclasses

import numpy as np
import pytest

from fowt.coupling.les import LESSettings, flow_model_for_case, load_les_settings
from fowt.errors import InputError


def _surface_elevation(solver, i):
    """Height of the water column above the still-water level in x column i (1-based), mid-width."""
    g = solver.grid
    return float(np.sum(solver.alpha[i, g.ny // 2 + 1, 1:-1] * g.dz)) + float(g.zf[0])


def _inlet_volume_flux(wave, t, x, y_width, z_bed, n=400):
    """Water volume flux (m^3/s) through the inlet: y_width x the integral of the wave's u from the bed to the
    instantaneous surface (the kinematics continued above the still-water level as the inlet applies them)."""
    eta = float(wave.elevation(t, x))
    z = np.linspace(z_bed, eta, n)
    u, _ = wave.velocity(t, x, z)
    return y_width * float(np.trapezoid(u, z))


def test_free_surface_wave_at_the_inlet_and_water_volume_budget():
    from fowt.cases.presets import nrel5mw_oc3
    from fowt.coupling.les import default_les_case

    t = nrel5mw_oc3()
    case = default_les_case(duration=20.0)
    case = case.replace(waves=dataclasses.replace(case.waves, ramp=5.0))
    flow = flow_model_for_case(case, t, LESSettings(free_surface=True, cells_per_radius=4.0))
    s, g, wave = flow.solver, flow.grid, flow.wave
    assert wave.height == pytest.approx(2 * case.waves.amplitude) and wave.period == case.waves.period
    assert -g.zf[0] >= 0.5 * wave.wavelength - 1e-9          # deep water for the wave
    assert s.pressure == "mg" and s.two_phase is not None
    assert s.sponge.x_end - s.sponge.x_start >= min(1.5 * wave.wavelength, 0.3 * g.lx) - 1e-9
    v0 = s.liquid_volume()
    flux_int, ts, eta = 0.0, [], []
    q_old = _inlet_volume_flux(wave, 0.0, g.x0, g.ly, g.zf[0])
    a_min, a_max = 1.0, 0.0
    while s.time < 15.0 - 1e-9:
        t0 = s.time
        flow.advance(flow.flow_dt)
        q = _inlet_volume_flux(wave, s.time, g.x0, g.ly, g.zf[0])
        flux_int += 0.5 * (q + q_old) * (s.time - t0)
        q_old = q
        ts.append(s.time)
        eta.append(_surface_elevation(s, 1))
        a = s.alpha[1:-1, 1:-1, 1:-1]
        a_min, a_max = min(a_min, float(a.min())), max(a_max, float(a.max()))
    ts, eta = np.array(ts), np.array(eta)
    # the fraction is bounded (THINC/WLIC)
    assert a_min >= -1e-6 and a_max <= 1.0 + 1e-6
    # the water volume changes by what the wave brings in through the inlet (no wave has reached the sponge
    # or the outlet yet); the discrete inlet flux differs from the analytic one by the cell-wise fraction
    dv = s.liquid_volume() - v0
    assert abs(dv - flux_int) < 0.1 * abs(flux_int) + 1e-6 * v0, (dv, flux_int, v0)
    # the surface at the first cell moves with the case's wave after the ramp: crest-to-trough height
    w = ts >= 5.0 + 0.25 * wave.period
    height = eta[w].max() - eta[w].min()
    assert height == pytest.approx(wave.height, rel=0.10), (height, wave.height)
    # in phase with it: correlation with the analytic elevation at the cell centre
    ref = np.array([wave.elevation(tt, g.x0 + 0.5 * g.dx) for tt in ts[w]])
    assert np.corrcoef(ref, eta[w])[0, 1] > 0.95


def test_still_water_under_the_wind_keeps_its_volume():
    # sea state 'none': still water under the power-law wind; no water crosses the inlet. The VOF conserves
    # volume to round-off; what is left is exchanged by the sponge (relaxing the fraction to the still-water
    # profile) and the open outlet with the wind-driven surface drift: measured 2e-7 of the volume in 5 s
    from fowt.cases.presets import nrel5mw_oc3
    from fowt.coupling.les import default_les_case

    case = default_les_case(duration=5.0)
    case = case.replace(waves=dataclasses.replace(case.waves, kind="none"))
    flow = flow_model_for_case(case, nrel5mw_oc3(), LESSettings(free_surface=True, cells_per_radius=4.0))
    s = flow.solver
    assert flow.wave is None and s.two_phase is not None
    v0 = s.liquid_volume()
    while s.time < 5.0 - 1e-9:
        flow.advance(flow.flow_dt)
    a = s.alpha[1:-1, 1:-1, 1:-1]
    assert abs(s.liquid_volume() - v0) < 1e-6 * v0
    assert a.min() >= -1e-6 and a.max() <= 1.0 + 1e-6
    assert np.abs(s.u[1:-1, 1:-1, -2]).max() > 10.0          # the wind blows above it


def test_free_surface_settings_are_validated(tmp_path):
    from fowt.cases.presets import nrel5mw_oc3
    from fowt.coupling.les import default_les_case

    (tmp_path / "les.yaml").write_text("free_surface: true\nwater_depth_wavelengths: 0.2\n")
    with pytest.raises(InputError, match="water_depth_wavelengths"):
        load_les_settings(tmp_path / "les.yaml")
    for bad in ({"surface_cells_per_height": 0.5}, {"surface_stretch": 2.0}, {"wave_sponge_wavelengths": -1}):
        with pytest.raises(InputError, match=next(iter(bad))):
            flow_model_for_case(default_les_case(1.0), nrel5mw_oc3(),
                                LESSettings(free_surface=True, cells_per_radius=3, **bad))
    case = default_les_case(1.0)
    with pytest.raises(InputError, match="waves.kind"):
        flow_model_for_case(case.replace(waves=dataclasses.replace(case.waves, kind="airy")), nrel5mw_oc3(),
                            LESSettings(free_surface=True, cells_per_radius=3))


def _coupled_case(tmp_path, name, free_surface, duration=2.0):
    from fowt.cases.oc3 import oc3_case

    c = oc3_case(1, model="les", duration=duration)
    c = dataclasses.replace(c, dt=0.1, platform=dataclasses.replace(c.platform, name="fixed"),
                            structure=dataclasses.replace(c.structure, elastic_blades=False),
                            aero=dataclasses.replace(c.aero, n_points=12),
                            output=dataclasses.replace(c.output, checkpoint_every=1.0))
    d = tmp_path / name
    c.write(d)
    (d / "les.yaml").write_text(f"cells_per_radius: 3\naverage_start: 0.5\nfree_surface: {str(free_surface).lower()}\n")
    return d


def test_coupled_loop_on_the_free_surface_les_matches_single_phase_and_restarts_bit_for_bit(tmp_path):
    from fowt.cases.case import load_case
    from fowt.coupling.les import write_les_outputs
    from fowt.coupling.components import build_simulation
    from fowt.coupling.loop import run_simulation
    from fowt.coupling.output import read_run
    from fowt.post.fields import read_vtk_field

    runs = {}
    for name, fs in (("air", False), ("fs", True)):
        d = _coupled_case(tmp_path, name, fs)
        sim = build_simulation(load_case(d))
        assert (sim.flow.solver.two_phase is not None) == fs
        run_simulation(sim, d / "run.h5", progress=False)
        runs[name] = (sim, read_run(d / "run.h5"))
    sim, r = runs["fs"]
    _, r0 = runs["air"]
    # no actuator force in the water: the spread force field is zero below the still-water level
    k_air = sim.flow._k_air
    assert k_air > 0 and not np.any(sim.flow.solver.force[:, :, :, 1:k_air + 1])
    a = sim.flow.solver.alpha[1:-1, 1:-1, 1:-1]
    assert a.min() >= -1e-6 and a.max() <= 1 + 1e-6
    for ch in ("rotor_power_W", "rotor_thrust_N"):
        x, x0 = np.asarray(r[ch]), np.asarray(r0[ch])
        assert np.isfinite(x).all()
        late = r.time > 1.0
        assert abs(x[late].mean() / x0[late].mean() - 1.0) < 0.02, (ch, x[late].mean(), x0[late].mean())
    # restart from the checkpoint at 1 s continues bit for bit (the fraction is in the flow state)
    d = _coupled_case(tmp_path, "fs_b", True)
    run_simulation(build_simulation(load_case(d)), d / "run.h5", duration=1.0, progress=False)
    run_simulation(build_simulation(load_case(d)), d / "run.h5", duration=2.0, restart=True, progress=False)
    b = read_run(d / "run.h5")
    assert b.time.size == r.time.size
    for name in r.channels:
        assert np.array_equal(r[name], b[name]), name
    # the VTK output carries the volume fraction
    out = write_les_outputs(sim, tmp_path / "fs")
    fld = read_vtk_field(out["vtk"])
    assert fld.has("alpha.water") and fld.arrays["alpha.water"].shape[:3] == sim.flow.grid.shape


def test_free_surface_flow_state_restarts_bit_for_bit_with_the_fraction():
    # the flow model alone: forces spread, three flow steps, state -> a new model -> three more steps each; the
    # velocity, pressure and volume fraction arrays are identical (the fraction is part of the solver state)
    from fowt.cases.presets import nrel5mw_oc3
    from fowt.coupling.les import default_les_case

    t = nrel5mw_oc3()
    case = default_les_case(duration=5.0)
    case = case.replace(waves=dataclasses.replace(case.waves, ramp=1.0))
    st = LESSettings(free_surface=True, cells_per_radius=3.0, average_start=0.0, flow_dt=0.0)

    def make():
        return flow_model_for_case(case, t, st)

    pts = np.array([[-5.0, 0.0, 90.0], [-5.0, 30.0, 40.0]])
    f = np.array([[2e4, 0.0, 0.0], [1e4, 3e3, 0.0]])
    a = make()
    for _ in range(3):
        a.spread(pts, f, 5.0)
        a.advance(0.3)
    st_a = {k: ({kk: vv.copy() for kk, vv in v.items()} if isinstance(v, dict) else v.copy())
            for k, v in a.state().items()}
    assert "alpha" in st_a["solver"]
    b = make()
    b.load_state(st_a)
    for flow in (a, b):
        for _ in range(3):
            flow.spread(pts, f, 5.0)
            flow.advance(0.3)
    for name in ("u", "v", "w", "p", "alpha"):
        assert np.array_equal(getattr(a.solver, name), getattr(b.solver, name)), name
    assert a.time == b.time
    # sampling works on the two-phase field: in the air the wind, at depth the (slow) water
    u = a.sample(np.array([[-100.0, 0.0, 90.0], [-100.0, 0.0, -40.0]]))
    assert 8.0 < u[0, 0] < 14.0 and abs(u[1, 0]) < 1.0
