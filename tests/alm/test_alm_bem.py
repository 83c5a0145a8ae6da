"""Steady BEM rotor: published NREL 5-MW values, ROSCO's Cp/Ct/Cq table, momentum consistency, robustness."""

import dataclasses
import warnings
import numpy as np
import pytest

from fowt.alm import TipLoss
from fowt.alm import bem
from fowt.alm.bem import BEMConvergenceWarning, bem_rotor, cp_surface
from fowt.alm.performance import read_rotor_performance
from fowt.cases.presets import data_dir, nrel5mw
from fowt.errors import InputError

RPM = np.pi / 30


@pytest.fixture(scope="module")
def turbine():
    return nrel5mw()


def test_peak_cp_at_zero_pitch(turbine):
    """Peak Cp 0.46-0.49 at TSR 7-8 (Jonkman et al. 2009 report 0.482 at TSR 7.55)."""
    tsr = np.arange(5.0, 11.01, 0.25)
    cp, ct, cq = cp_surface(turbine, tsr, [0.0])
    i = int(np.argmax(cp[0]))
    assert 0.46 <= cp[0, i] <= 0.49
    assert 7.0 <= tsr[i] <= 8.0
    np.testing.assert_allclose(cq[0] * tsr, cp[0], rtol=1e-12)  # Cp = lambda Cq


def test_rated_thrust_and_power(turbine):
    """11.4 m/s, 12.1 rpm, 0 deg: thrust 0.70-0.82 MN; aerodynamic power about rated (5.3-5.6 MW)."""
    r = bem_rotor(turbine, 11.4, 12.1 * RPM, 0.0)
    assert r.converged and r.section_converged.all()
    assert 0.70e6 <= r.thrust <= 0.82e6
    assert 5.2e6 <= r.power <= 5.7e6
    assert r.tsr == pytest.approx(12.1 * RPM * 63.0 / 11.4)
    assert r.power == pytest.approx(r.torque * 12.1 * RPM, rel=1e-12)
    q = 0.5 * turbine.rho_air * 11.4 ** 2 * np.pi * 63.0 ** 2
    assert r.ct == pytest.approx(r.thrust / q, rel=1e-12)
    # per-section arrays: thrust and torque are their integrals
    assert r.thrust == pytest.approx(3 * np.sum(r.fn * r.dr), rel=1e-12)
    assert r.torque == pytest.approx(3 * np.sum(r.ft * r.r * r.dr), rel=1e-12)
    assert r.r.shape == r.alpha.shape == r.a.shape == (50,)
    # root flap moment: thrust per blade acting at about 2/3 of the span
    arm = r.root_flap_moment / (r.thrust / 3 / np.cos(turbine.geometry.precone))
    assert 0.55 * 61.5 < arm < 0.75 * 61.5


def test_matches_rosco_rotor_performance_table(turbine):
    """Cross-check against ROSCO's CCBlade table shipped with the preset, in the operating envelope.

    The tables differ in airfoil interpolation (CCBlade smooths the polars with splines) and discretisation;
    where the rotor produces power (Cp > 0.2) they agree within 0.04 (rms 0.015) in Cp and 0.03 (rms 0.01) in
    Ct; the peaks within 5 % (this BEM peaks at 0.483, Jonkman et al. 2009 report 0.482, ROSCO's table 0.466).
    """
    pitch, tsr, wind, (cp_ref, ct_ref, cq_ref) = read_rotor_performance(data_dir("nrel5mw") / "Cp_Ct_Cq.NREL5MW.txt")
    assert wind[0] == 11.4
    cp, ct, cq = cp_surface(turbine, tsr, np.deg2rad(pitch), 11.4)
    mask = cp_ref > 0.2
    assert mask.sum() > 100
    rms = lambda e: np.sqrt(np.mean(e[mask] ** 2))  # noqa: E731
    assert np.abs(cp.T - cp_ref)[mask].max() < 0.04 and rms(cp.T - cp_ref) < 0.015
    assert np.abs(ct.T - ct_ref)[mask].max() < 0.03 and rms(ct.T - ct_ref) < 0.01
    assert np.abs(cq.T - cq_ref)[mask].max() < 0.008
    assert cp.max() == pytest.approx(cp_ref.max(), rel=0.05)


def test_momentum_balance_and_buhl_correction(turbine):
    """Converged sections satisfy the annulus momentum balance dT = 4 pi r rho V^2 F a (1 - a) dr (a <= 0.4)
    and Buhl's empirical Ct(a) above it (Buhl 2005, NREL/TP-500-36834 eq. 15)."""
    g = dataclasses.replace(turbine.geometry, precone=0.0, shaft_tilt=0.0)
    t = dataclasses.replace(turbine, geometry=g)
    V = 8.0
    for tsr in (7.0, 13.0):
        r = bem_rotor(t, V, tsr * V / 63.0, 0.0)
        F = r.tip_loss
        ct_local = 3 * r.fn / (0.5 * t.rho_air * V ** 2 * 2 * np.pi * r.r)
        a = r.a
        mom = np.where(a <= 0.4, 4 * F * a * (1 - a),
                       8 / 9 + (4 * F - 40 / 9) * a + (50 / 9 - 4 * F) * a ** 2)
        blade = r.chord > 0  # all
        sel = blade & (r.r > 5.0)  # the cylinder root carries drag only
        np.testing.assert_allclose(ct_local[sel], mom[sel], rtol=2e-3, atol=1e-4)
    assert (r.a > 0.4).any(), "TSR 13 should load some sections into the empirical (Buhl) region"


def test_twist_offset_is_pitch(turbine):
    """Adding the same twist to every section is the same as pitching the blade."""
    d = np.deg2rad(3.0)
    r1 = bem_rotor(turbine, 10.0, 11.0 * RPM, d)
    r2 = bem_rotor(turbine, 10.0, 11.0 * RPM, 0.0, twist_offset=np.full(50, d))
    assert r1.power == pytest.approx(r2.power, rel=1e-10)
    assert r1.thrust == pytest.approx(r2.thrust, rel=1e-10)
    r3 = bem_rotor(turbine, 10.0, 11.0 * RPM, 0.0, n_sections=30, twist_offset=np.zeros(30))
    assert r3.r.shape == (30,)


def test_losses_reduce_power_and_betz(turbine):
    r = bem_rotor(turbine, 9.0, 9.0 * 7.5 / 63.0, 0.0)
    r_notip = bem_rotor(turbine, 9.0, 9.0 * 7.5 / 63.0, 0.0, tip_loss=TipLoss.NONE, hub_loss=False)
    assert r.cp < r_notip.cp < 16 / 27
    # Prandtl's F -> 0 at the tip, -> 1 mid-span
    assert r.tip_loss[-1] < 0.5 < r.tip_loss[25]
    assert r.tip_loss[25] > 0.98


def test_robust_over_envelope(turbine):
    """No NaN and no convergence warning for TSR 2-15 and pitch -5..30 deg."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", BEMConvergenceWarning)
        cp, ct, cq = cp_surface(turbine, np.linspace(2, 15, 27), np.deg2rad(np.arange(-5, 31, 1.0)))
    assert np.isfinite(cp).all() and np.isfinite(ct).all() and np.isfinite(cq).all()
    assert cp.max() < 16 / 27
    # parked (zero rotor speed) rotor: finite drag, no power
    r = bem_rotor(turbine, 20.0, 0.0, np.deg2rad(80.0))
    assert np.isfinite(r.thrust) and r.power == 0.0


def test_non_converged_sections_warn(turbine, monkeypatch):
    monkeypatch.setattr(bem, "_MAXITER", 1)
    with pytest.warns(BEMConvergenceWarning, match="radii"):
        r = bem_rotor(turbine, 11.4, 12.1 * RPM, 0.0)
    assert not r.converged
    assert np.isfinite(r.power)


def test_bad_input(turbine):
    with pytest.raises(InputError, match="wind_speed"):
        bem_rotor(turbine, -1.0, 1.0, 0.0)
    with pytest.raises(InputError, match="pitch"):
        bem_rotor(turbine, 10.0, 1.0, 10.0)  # degrees by mistake
    with pytest.raises(InputError, match="twist_offset"):
        bem_rotor(turbine, 10.0, 1.0, 0.0, twist_offset=np.zeros(7))
    with pytest.raises(InputError, match="tip_loss"):
        bem_rotor(turbine, 10.0, 1.0, 0.0, tip_loss="glauert")


def test_yaw_cosine_model(turbine):
    """Yaw enters as the normal wind component: the yawed rotor at V is the aligned rotor at V cos(yaw)."""
    yaw = np.deg2rad(20.0)
    W = 10.0 * RPM
    r = bem_rotor(turbine, 10.0, W, 0.0, yaw=yaw)
    r0 = bem_rotor(turbine, 10.0 * np.cos(yaw), W, 0.0)
    assert r.power == pytest.approx(r0.power, rel=1e-9)
    assert r.thrust == pytest.approx(r0.thrust, rel=1e-9)
    assert r.cp == pytest.approx(r0.cp * np.cos(yaw) ** 3, rel=1e-9)
