"""The built-in VOF tank under the case's irregular sea (issue 19): the LES free-surface inlet carries the case's
JONSWAP components (:class:`fowt.coupling.les.SeaInlet`, the same seed as the engineering model).

The tank's spectrum test (slow, ~3.5 CPU minutes) compares the elevation spectrum at a probe with the target --
the case's sea at the probe over the same 320 s record. A record of this length scatters a JONSWAP spectrum
estimate by ~+-40 % per band (measured: the target sea's own 320-s spectrum against the JONSWAP formula, L1
misfit 0.6); comparing with the target sea's record removes that scatter, which is the same in both, and leaves
what the tank does to the sea. That the case's components are JONSWAP's is proven on 3-hour records
(tests/hydro/test_hydro_irregular_sea.py)."""

import dataclasses

import numpy as np
import pytest

from fowt.coupling.les import LESSettings, SeaInlet, build_les_flow, flow_model_for_case


def test_les_free_surface_model_takes_the_case_sea_at_its_inlet():
    from fowt.cases.presets import nrel5mw_oc3
    from fowt.coupling.les import default_les_case

    case = default_les_case(duration=20.0)
    case = case.replace(waves=dataclasses.replace(case.waves, kind="jonswap", hs=6.0, tp=10.0, seed=4))
    flow = flow_model_for_case(case, nrel5mw_oc3(), LESSettings(free_surface=True, cells_per_radius=4.0))
    wave, g = flow.wave, flow.grid
    assert isinstance(wave, SeaInlet) and wave.height == 6.0 and wave.period == 10.0
    assert -g.zf[0] >= 0.5 * wave.wavelength - 1e-9            # deep water for the peak
    t = np.linspace(25.0, 45.0, 81)
    sea = case.waves.build()
    np.testing.assert_allclose(wave.elevation(t, np.full_like(t, g.x0)), sea.elevation(g.x0, 0.0, t), atol=1e-9)
    # the solver's inlet boundary applies it: its surface is the case sea's, the water below moves with the sea's
    # Wheeler-stretched kinematics (the surface value above the surface), the air above with the wind
    inlet = flow.solver.bc.sides["x-"]
    assert float(np.ravel(inlet.surface_elevation(30.0, np.zeros(1)))[0]) == pytest.approx(
        float(sea.elevation(g.x0, 0.0, 30.0)), abs=1e-9)
    eta = float(wave.elevation(30.0, g.x0))
    z = np.array([eta - 30.0, eta - 3.0])
    u, _, w = inlet.velocity(30.0, g.x0, np.zeros(2), z)
    ref = wave.waves.kinematics(np.stack([np.full(2, g.x0), np.zeros(2), z], axis=-1), 30.0).velocity
    np.testing.assert_allclose(np.ravel(u), ref[:, 0], rtol=1e-12)
    np.testing.assert_allclose(np.ravel(w), ref[:, 2], rtol=1e-12)


#: the 2-D tank: 800 m long (sponge over its last 1.5 peak wavelengths), 4 cells wide, water 0.5 peak wavelengths
#: deep, dx = 3.94 m (40 cells per peak wavelength, 17 at 1.5 fp), dz = Hs / 6 = 1 m at the surface; still air
TANK = dict(domain=(800.0, 8.0, 48.0), x0=0.0)
PROBE_X_M = 40.0       # m behind the inlet: about a quarter of the peak wavelength
T_START, T_END = 60.0, 380.0   # s: after the 20 s ramp and the slowest band's transit; 320 s of record


@pytest.mark.slow
def test_vof_tank_elevation_spectrum_at_a_probe_matches_the_target_over_half_to_one_and_a_half_fp():
    from fowt.cases.case import WaveSpec
    from fowt.cases.presets import nrel5mw_oc3
    from scipy.signal import welch

    # Hs 6 m, Tp 10 s, gamma 3.3; 320 components over 0.4-2 fp (bins of 0.005 fp: the band estimates below
    # hold ~50 components each)
    spec = WaveSpec(kind="jonswap", hs=6.0, tp=10.0, gamma=3.3, seed=1, n_components=320, frequency_min=0.04,
                    frequency_max=0.2, ramp=20.0)
    st = LESSettings(free_surface=True, cells_per_radius=16.0, sponge_length_d=0.0, surface_cells_per_height=6.0)
    flow = build_les_flow(nrel5mw_oc3(), wind_speed=0.0, settings=st, waves=spec, **TANK)
    s, g, wave = flow.solver, flow.grid, flow.wave
    i = int(round(PROBE_X_M / g.dx))            # column i (0-based interior) has its centre at (i + 1/2) dx
    x_probe = g.x0 + (i + 0.5) * g.dx
    assert s.sponge.x_start > x_probe + wave.wavelength
    ts, eta = [], []
    while s.time < T_END - 1e-9:
        flow.advance(0.2)
        ts.append(s.time)
        eta.append(float(np.sum(s.alpha[i + 1, g.ny // 2 + 1, 1:-1] * g.dz)) + float(g.zf[0]))
    ts, eta = np.array(ts), np.array(eta)
    w = ts >= T_START                            # after the ramp and the slowest band's transit to the probe
    # the target: the case's sea (its JONSWAP components, linear, the tank's dispersion) at the probe over the same
    # window -- a record of this length holds the same sampling scatter of the spectrum as the tank's
    ref = wave.elevation(ts, np.full_like(ts, x_probe))
    f, s_tank = welch(eta[w], fs=5.0, nperseg=800)     # 160 s segments: df = 1/160 Hz, 16 bins over the band
    _, s_ref = welch(ref[w], fs=5.0, nperseg=800)
    band = (f >= 0.05) & (f <= 0.15)                    # 0.5-1.5 fp
    # the spectrum over the band: L1 misfit relative to the target's energy there, and the band's energy
    # (measured at the probe, 40 m: 0.108 and 0.896; at the first cell 0.045 and 0.962, at 156 m 0.126 and 0.877:
    # the VOF damps the shortest waves of the band)
    misfit = np.abs(s_tank[band] - s_ref[band]).sum() / s_ref[band].sum()
    assert misfit <= 0.15, misfit
    assert s_tank[band].sum() == pytest.approx(s_ref[band].sum(), rel=0.15)
    assert np.corrcoef(eta[w], ref[w])[0, 1] > 0.95
