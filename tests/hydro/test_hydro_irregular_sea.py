"""Irregular seas from the case file (issue 19, Sea): JONSWAP / Pierson-Moskowitz components, their
discretisation (jittered frequencies never repeat, uniform ones repeat after 1 / bin width and are checked
against the run), the same seed giving the same sea in the engineering model, the built-in LES inlet and the
OpenFOAM VOF inlet.

* a 3-hour record (Hs 6 m, Tp 10 s, gamma 3.3) of the engineering model's elevation -- the compiled
  ``wave_elevation`` kernel on the platform slot's packed sea, the function that writes the run's
  ``wave_elevation_m`` -- has 4 std(eta) within 3 % of Hs and its Welch spectral peak within one frequency bin
  (1/256 Hz) of 1/Tp, for three seeds;
* the VOF tank's spectrum: tests/les/test_les_irregular_tank.py (slow).
"""

import dataclasses

import numpy as np
import pytest
from scipy.signal import welch

from fowt.cases.case import WaveSpec, from_dict
from fowt.cases.oc3 import oc3_case
from fowt.errors import InputError
from fowt.hydro.waves import Waves, irregular_components, jonswap_spectrum, repeat_period


def _jonswap_case(duration=10800.0, **kw):
    c = oc3_case(1, duration=duration)
    return c.replace(waves=dataclasses.replace(c.waves, kind="jonswap", hs=6.0, tp=10.0, gamma=3.3, **kw))


def _engineering_record(case, dt=0.25):
    """The engineering model's elevation at the platform centreline over [ramp, ramp + duration]."""
    from fowt.cases.presets import nrel5mw_oc3
    from fowt.coupling.platform_slot import FloatingPlatform
    from fowt.hydro._kernel import wave_elevation

    p = FloatingPlatform(case, nrel5mw_oc3())
    assert p.backend == "numba"
    comp, ws = p._packed[4], p._packed[5]
    t = case.waves.ramp + np.arange(0.0, case.duration, dt)
    eta = np.array([wave_elevation(comp, ws, 0.0, 0.0, float(tt)) for tt in t])
    # the slot's own elevation (the output channel) is this function
    assert p.wave_elevation(float(t[7])) == eta[7]
    return t, eta


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_three_hour_jonswap_record_reproduces_hs_and_tp(seed):
    case = _jonswap_case(seed=seed)
    t, eta = _engineering_record(case)
    hs = 4.0 * np.std(eta)
    assert hs == pytest.approx(6.0, rel=0.03), hs
    f, s = welch(eta, fs=1.0 / (t[1] - t[0]), nperseg=1024)    # 256 s segments: df = 1/256 Hz, ~83 segments
    df = f[1] - f[0]
    fp = f[np.argmax(s)]
    assert abs(fp - 0.1) <= df, (fp, df)
    # and the spectrum is JONSWAP's (band 0.5-1.5 fp, one-sided in Hz: S_f = 2 pi S_w)
    band = (f >= 0.05) & (f <= 0.15)
    target = 2 * np.pi * jonswap_spectrum(2 * np.pi * f[band], 6.0, 10.0, 3.3)
    assert np.trapezoid(s[band], f[band]) == pytest.approx(np.trapezoid(target, f[band]), rel=0.05)


def test_discretised_spectrum_holds_the_energy_and_pm_is_gamma_one():
    for spacing in ("uniform", "jittered"):
        a, w, _ = irregular_components(6.0, 10.0, gamma=3.3, n_components=400, spacing=spacing)
        # sum a^2 / 2 = m0 = Hs^2 / 16 less the tail above 5 wp (< 0.2 %), to the ~1 % of DNV's normalising
        # factor 1 - 0.287 ln gamma (DNV-RP-C205 3.5.5.4) and the 400-bin discretisation of the peak
        assert np.sum(a * a / 2) == pytest.approx(6.0 ** 2 / 16, rel=1e-2)
    pm = Waves.pierson_moskowitz(6.0, 10.0, n_components=50)
    js = Waves.jonswap(6.0, 10.0, gamma=1.0, n_components=50)
    np.testing.assert_array_equal(pm.amplitude, js.amplitude)
    # Rayleigh amplitudes: the same mean energy (400 components: within ~3 standard errors)
    a0, _, p0 = irregular_components(6.0, 10.0, n_components=400)
    a1, _, p1 = irregular_components(6.0, 10.0, n_components=400, random_amplitudes=True)
    np.testing.assert_array_equal(p0, p1)                 # a seed's phases whatever the options
    assert np.sum(a1 ** 2) == pytest.approx(np.sum(a0 ** 2), rel=0.15)
    assert np.std(a1 / a0) > 0.3                           # Rayleigh factor sqrt(-ln U): std 0.52


def test_uniform_spacing_repeats_after_one_over_the_bin_width_and_jittered_does_not():
    wr = (0.25 * 2 * np.pi / 10, 5 * 2 * np.pi / 10)
    T = repeat_period(wr, 200, "uniform")
    assert T == pytest.approx(2 * np.pi * 200 / (wr[1] - wr[0]))
    t = np.arange(0.0, 600.0, 0.5)
    for spacing, repeats in (("uniform", True), ("jittered", False)):
        w = Waves.jonswap(6.0, 10.0, n_components=200, spacing=spacing, depth=320.0)

        def envelope(tt):   # |sum a exp(i theta)|: the wave groups (the elevation is its real part)
            return np.abs((w.amplitude * np.exp(1j * (w.phase - w.omega * tt[:, None]))).sum(-1))

        e0, e1 = envelope(t), envelope(t + T)
        if repeats:
            # the same groups after 2 pi / dw (each component's phase has moved by the same 2 pi (lo/dw + 1/2))
            np.testing.assert_allclose(e1, e0, atol=1e-9 * e0.max())
        else:
            assert abs(np.corrcoef(e0, e1)[0, 1]) < 0.3
    # the case check: uniform spacing must not repeat within the run
    with pytest.raises(InputError, match="n_components.*repeat"):
        _jonswap_case(duration=3600.0, frequency_spacing="uniform")
    _jonswap_case(duration=3600.0, frequency_spacing="uniform", n_components=1710)
    _jonswap_case(duration=3600.0)                         # jittered: fine
    with pytest.raises(InputError, match="n_components.*resolve"):
        _jonswap_case(n_components=50)
    with pytest.raises(InputError, match="frequency_min_hz"):
        _jonswap_case(frequency_min=0.2, frequency_max=0.3)


def test_case_file_keys_round_trip_with_gamma_auto():
    c = _jonswap_case(duration=600.0, seed=7)
    d = c.to_dict()
    d["waves"]["gamma"] = "auto"
    c2 = from_dict(d)
    assert c2.waves.gamma is None and c2.to_dict()["waves"]["gamma"] == "auto"
    import yaml

    assert yaml.safe_load(c2.to_yaml())["waves"]["gamma"] == "auto"
    with pytest.raises(InputError, match="waves.gamma"):
        d["waves"]["gamma"] = "big"
        from_dict(d)
    # gamma auto: DNV-RP-C205 from Tp / sqrt(Hs) = 4.08 -> exp(5.75 - 1.15 x 4.08)
    w = WaveSpec(kind="jonswap", hs=6.0, tp=10.0, gamma=None).build()
    ref = Waves.jonswap(6.0, 10.0, gamma=float(np.exp(5.75 - 1.15 * 10 / np.sqrt(6))), spacing="jittered")
    np.testing.assert_allclose(w.amplitude, ref.amplitude, rtol=1e-12)


def test_cli_new_writes_the_sea_and_the_same_seed_is_the_same_sea_in_every_model(tmp_path):
    from fowt.cases.case import load_case
    from fowt.cli import main
    from fowt.cases.foam import irregular_inlet_phases, spec_from_case
    from fowt.coupling.les import LESSettings, SeaInlet

    out = tmp_path / "c"
    assert main(["new", "oc3", "--case", "1", "--waves", "jonswap", "--hs", "6", "--tp", "10", "--gamma", "3.3",
                 "--wave-seed", "5", "-o", str(out)]) == 0
    case = load_case(out)
    assert (case.waves.kind, case.waves.hs, case.waves.tp, case.waves.gamma, case.waves.seed) == \
        ("jonswap", 6.0, 10.0, 3.3, 5)
    sea = case.waves.build()
    t = np.linspace(30.0, 90.0, 241)
    # built-in LES inlet (shallower layer, phases shifted): the case sea's elevation at the inlet
    x_in = -252.0
    inlet = SeaInlet.from_case(case.waves, LESSettings(free_surface=True), 0.0, x_in)
    assert inlet.depth < case.waves.depth
    np.testing.assert_allclose(inlet.elevation(t, np.full_like(t, x_in)), sea.elevation(x_in, 0.0, t), atol=1e-9)
    # OpenFOAM VOF inlet: irregularMultiDirectional's H/2 cos(k x - w t + phase) with its own depth and g
    from fowt.hydro.waves import wave_number

    spec = spec_from_case(case).with_(variant="vof")
    comps = np.asarray(spec.wave_components)
    lo, _ = spec.domain
    ph = irregular_inlet_phases(spec)
    w = 2 * np.pi / comps[:, 1]
    k = wave_number(w, -lo[2], 9.81)
    eta_foam = (0.5 * comps[:, 0] * np.cos(k * lo[0] - w * t[:, None] + ph)).sum(-1)
    np.testing.assert_allclose(eta_foam, sea.elevation(lo[0], 0.0, t), atol=1e-9)
    # a different seed: a different sea
    other = dataclasses.replace(case.waves, seed=6).build()
    assert np.corrcoef(other.elevation(0.0, 0.0, t), sea.elevation(0.0, 0.0, t))[0, 1] < 0.9


def test_foam_case_writes_irregular_multidirectional(tmp_path):
    from foamlib import FoamFile

    from fowt.cases.foam import irregular_inlet_phases, spec_from_case, write_foam_case

    case = _jonswap_case(duration=2.0, n_components=100)
    spec = spec_from_case(case).with_(variant="vof", scale=0.5, cell_size=24.0, n_steps=5)
    root = write_foam_case(spec, tmp_path / "vof")
    inlet = FoamFile(root / "constant/waveProperties")["inletWater"]
    assert inlet["waveModel"] == "irregularMultiDirectional"
    sea = case.waves.build()
    np.testing.assert_allclose(np.asarray(inlet["waveHeights"]).ravel(), 2 * sea.amplitude, rtol=1e-12)
    np.testing.assert_allclose(np.asarray(inlet["wavePeriods"]).ravel(), 2 * np.pi / sea.omega, rtol=1e-12)
    np.testing.assert_allclose(np.asarray(inlet["wavePhases"]).ravel(), irregular_inlet_phases(spec), rtol=1e-12)
    assert np.asarray(inlet["waveDirs"]).shape == (1, 100)
    assert inlet["rampTime"] == pytest.approx(case.waves.ramp)
    # a regular case still writes StokesII
    reg = spec_from_case(oc3_case(1, duration=2.0)).with_(variant="vof", scale=0.5, cell_size=24.0, n_steps=5)
    r2 = write_foam_case(reg, tmp_path / "reg")
    assert FoamFile(r2 / "constant/waveProperties")["inletWater"]["waveModel"] == "StokesII"
