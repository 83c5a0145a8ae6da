"""Issue 7 validation: NREL 5-MW rotor in uniform inflow (11.4 m/s, 12.1 rpm, 0 deg, rigid, no tower/nacelle) on
the built-in LES with the actuator line (line kernel: eps = 2 dx across the blade, dx/2 along it; filtered
lifting-line correction; no tip factor on top of it), against the BEM rotor (Prandtl tip and hub loss).

The LES box is a slip-walled channel (a closed wind tunnel): the walls speed up the flow through the rotor
(Glauert 1935). The comparison is with the BEM rotor at the box's free-stream equivalent speed U' (Glauert's
closed-channel momentum balance with the LES thrust, :func:`fowt.coupling.les.validation.glauert_blockage`); the raw
numbers against the open-air BEM, and the larger-box / R/16 runs that back the blockage model up, are in
docs/les.md (``benchmarks/les_rotor.py``).

Grids as the issue states them: R/8 and R/16 (393 k cells) in a 3 D x 2 D x 2 D box (rotor 1 D from the inlet),
16 s (3.2 revolutions); about 4-5 min on an idle 2-core machine, the longest test of the suite.
"""

import numpy as np
import pytest

from fowt.cases.presets import nrel5mw
from fowt.coupling.les.validation import glauert_blockage, uniform_inflow_rotor


def test_glauert_blockage_tends_to_glauerts_first_order_formula():
    """U'/U - 1 -> sigma C_T / (4 sqrt(1 - C_T)) for a small blockage sigma (Glauert 1935), 1 without walls,
    and grows with the blockage."""
    A, U, rho = 1.0, 10.0, 1.225
    for ct in (0.3, 0.75, 0.89):
        T = 0.5 * rho * A * U * U * ct
        sigma = 1e-3
        r = glauert_blockage(T, U, A, A / sigma, rho)
        assert (r - 1.0) / sigma == pytest.approx(ct / (4.0 * np.sqrt(1.0 - ct)), rel=0.01)
        assert glauert_blockage(T, U, A, np.inf, rho) == 1.0
        assert glauert_blockage(T, U, A, A / 0.2, rho) > glauert_blockage(T, U, A, A / 0.05, rho) > r


@pytest.fixture(scope="module")
def runs():
    t = nrel5mw()
    return {n: uniform_inflow_rotor(t, cells_per_radius=n, duration=16.0) for n in (8.0, 16.0)}


@pytest.mark.slow
def test_runs_are_statistically_converged(runs):
    for r in runs.values():
        assert abs(r["power_W"] / r["power_prev_rev_W"] - 1) < 0.02
        assert abs(r["thrust_N"] / r["thrust_prev_rev_N"] - 1) < 0.01
        assert r["eps_over_dx"] == pytest.approx(2.0)


@pytest.mark.slow
def test_power_and_thrust_change_less_than_5_percent_from_R8_to_R16_with_the_fllc(runs):
    a, b = runs[8.0], runs[16.0]
    assert abs(b["power_W"] / a["power_W"] - 1) < 0.05
    assert abs(b["thrust_N"] / a["thrust_N"] - 1) < 0.05


@pytest.mark.slow
@pytest.mark.parametrize("n", [8.0, 16.0])
def test_power_and_thrust_within_10_percent_of_the_bem_rotor_in_the_same_channel(runs, n):
    r = runs[n]
    assert 1.03 < r["glauert_speed_ratio"] < 1.10       # blockage 0.196 at C_T ~ 0.8
    assert abs(r["power_W"] / r["bem_power_blocked_W"] - 1) < 0.10
    assert abs(r["thrust_N"] / r["bem_thrust_blocked_N"] - 1) < 0.10
