"""Energy of a linear standing gravity wave in a closed periodic tank (no forcing, inviscid to within
mu = 1e-3 Pa s): the discrete kinetic + potential energy must neither grow nor be damped.

This is the diagnostic that found the two-phase energy gain behind the Stokes-wave height growth (docs/solver.md):
the earlier density of the momentum step (mean of old and new fractions) amplified this wave by ~9 % per period
(energy ~ +19 %/period), and the 1-D THINC compression along the gently sloping surface by another ~1 %/period."""

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))

from solver_wave_energy import run  # noqa: E402


def test_standing_wave_energy_neither_grows_nor_decays():
    r = run("new", "tvd", 0.9, 3.0)
    # measured over 4 periods: energy +2.0 %/period, amplitude +0.77 %/period at 114 steps per period (a time
    # error: +1.0 % and +0.27 % at half the step); the old coupling: +18.5 % and +8.6 %
    assert abs(r["energy_growth_per_period"]) < 0.03, r
    assert abs(r["amplitude_growth_per_period"]) < 0.015, r


def test_mid_step_density_gains_energy():
    """The old coupling (density of the mean fraction) as the control: the same wave gains energy at the
    rate of the linear analysis, amplitude x (1 + (omega dt)^2 / 4) per step."""
    r = run("mid", "tvd", 0.9, 2.0)
    n = r["steps_per_period"]
    predicted = np.exp(np.pi**2 / n) - 1.0          # (omega dt)^2 / 4 per step, omega dt = 2 pi / n
    assert 0.5 * predicted < r["amplitude_growth_per_period"] < 1.5 * predicted, (r, predicted)
