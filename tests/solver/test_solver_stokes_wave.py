"""Regular-wave propagation in the numerical wave tank: a second-order Stokes wave generated at the inlet
(Dean & Dalrymple 1991 kinematics) travels three wavelengths at ~20 cells per wavelength and 8 cells per wave
height; its phase speed must match the dispersion relation within 2 % and its height may change by less than
5 % (loss or gain) between the probes at 1 and 4 wavelengths.

The 1.5-wavelength sponge begins 2 wavelengths past the far probe: its reflection (~7 % of the height with this
sponge) then reaches the probe only after the measurement window, so the height change is the propagation's."""

import numpy as np
import pytest

from fowt.solver.boundary import Boundaries, OpenTop, Periodic, Slip, Wall
from fowt.solver.flow import FlowSolver, Sponge, TwoPhase
from fowt.solver.grid import Grid, stretched_faces
from fowt.solver.inflow import StokesWave2

PERIOD, DEPTH, STEEPNESS = 1.0, 0.6, 0.03
PRESSURE = "mg"      # the wave-accurate fast mode (multigrid-preconditioned CG); "direct" passes as well


def wave_tank(cells_per_length=20, cells_per_height=8):
    wave0 = StokesWave2(height=1.0, period=PERIOD, depth=DEPTH)
    lam = wave0.wavelength
    wave = StokesWave2(height=STEEPNESS * lam, period=PERIOD, depth=DEPTH, ramp_time=2 * PERIOD)
    H = wave.height
    dx = lam / cells_per_length
    dz = H / cells_per_height
    zf = stretched_faces(-DEPTH, 0.5 * lam, dz, -1.0 * H, 1.0 * H, ratio=1.15, dz_max=dx)
    nx = int(round(7.5 * lam / dx))
    g = Grid(nx, 1, nx * dx, dx, zf)
    bc = Boundaries(g, **{"x-": wave.inlet(), "x+": Wall(), "y-": Periodic(), "y+": Periodic(),
                          "z-": Slip(), "z+": OpenTop()})
    sponge = Sponge(x_start=6.0 * lam, x_end=7.5 * lam, rate=10.0, still_water_level=0.0)
    s = FlowSolver(g, bc, two_phase=TwoPhase(), gravity=(0.0, 0.0, -9.81), sponge=sponge, pressure=PRESSURE)
    s.set_fraction(lambda x, y, z: z < 0.0)
    s.hydrostatic_pressure()
    return s, wave


def surface_elevation(s, x):
    """Water column height above the still-water level at the cells containing x."""
    g = s.grid
    i = int((np.atleast_1d(x)[0] - g.x0) // g.dx) + 1
    return float(np.sum(s.alpha[i, 1, 1:-1] * g.dz)) - DEPTH


def _crossings(t, eta):
    """Zero up-crossing times (linear interpolation)."""
    e = eta - eta.mean()
    idx = np.nonzero((e[:-1] < 0) & (e[1:] >= 0))[0]
    return t[idx] - e[idx] * (t[idx + 1] - t[idx]) / (e[idx + 1] - e[idx])


def mean_wave_height(t, eta):
    """Mean zero-up-crossing wave height (crest-to-trough of each complete wave)."""
    e = eta - eta.mean()
    idx = np.nonzero((e[:-1] < 0) & (e[1:] >= 0))[0]
    return float(np.mean([eta[a:b + 1].max() - eta[a:b + 1].min() for a, b in zip(idx[:-1], idx[1:])]))


def run_wave(t_end=14.5):
    s, wave = wave_tank()
    lam = wave.wavelength
    x1, x2 = 1.0 * lam, 4.0 * lam
    ts, e1, e2 = [], [], []
    while s.time < t_end * PERIOD:
        s.advance(s.stable_dt(0.9))
        ts.append(s.time)
        e1.append(surface_elevation(s, x1))
        e2.append(surface_elevation(s, x2))
    return s, wave, np.array(ts), np.array(e1), np.array(e2)


@pytest.mark.slow
def test_stokes_wave_phase_speed_and_height():
    s, wave, t, e1, e2 = run_wave(14.5)
    lam = wave.wavelength
    # both probes in the fully developed train (group velocity ~0.54 c: the front passes 4 wavelengths at
    # ~8.5 periods) and before the sponge's reflection returns to the far probe (~16 periods)
    win = t >= 10.5 * PERIOD
    c1 = _crossings(t[win], e1[win])
    c2 = _crossings(t[win], e2[win])
    # travel time over 3 wavelengths: phase lag of the up-crossings (mod one period) plus whole periods,
    # the whole number taken from the dispersion relation's estimate (3 periods +- half a period)
    frac = np.angle(np.mean(np.exp(2j * np.pi * (c2[:, None] - c1[None, :]).ravel() / PERIOD))) / (2 * np.pi)
    lag = PERIOD * (3 + ((frac + 0.5) % 1.0 - 0.5))
    speed = 3 * lam / lag
    assert abs(speed - wave.celerity) / wave.celerity < 0.02, (speed, wave.celerity)
    h1 = mean_wave_height(t[win], e1[win])
    h2 = mean_wave_height(t[win], e2[win])
    assert abs(h1 - wave.height) / wave.height < 0.10, (h1, wave.height)
    assert abs(h2 / h1 - 1.0) < 0.05, (h1, h2)
