"""Rainflow DELs against signals whose cycles are known exactly (analytic DELs), lifetime weighting, load rose,
wind-bin probabilities."""

import numpy as np
import pytest

from fowt.errors import InputError
from fowt.post.fatigue import (damage_equivalent_load, damage_rate, lifetime_del, load_rose, rayleigh_for_class,
                               weibull_bin_probability)


def _cosine(amplitude, freq, periods, samples_per_period=40, mean=0.0):
    t = np.arange(periods * samples_per_period + 1) / (samples_per_period * freq)
    return t, mean + amplitude * np.cos(2 * np.pi * freq * t)


@pytest.mark.parametrize("m", [3.0, 4.0, 10.0])
def test_del_of_a_cosine_is_its_range_times_the_cycle_rate(m):
    # A cos(2 pi f t) over N whole periods: N cycles of range 2A; DEL_1Hz = 2A (N / T)^(1/m) = 2A f^(1/m)
    A, f, N = 3.7e6, 0.1, 60
    t, y = _cosine(A, f, N, mean=5e6)
    T = N / f
    analytic = 2 * A * (N / T) ** (1 / m)
    assert damage_equivalent_load(y, T, m) == pytest.approx(analytic, rel=1e-3)


def _two_level_blocks(R, r, n_small, blocks, points_per_segment=7):
    """Blocks of one big cycle 0 -> R -> 0 carrying n_small cycles R -> R - r -> R at its top: per block exactly
    one cycle of range R and n_small of range r; sampled linearly between the turning points."""
    turning = []
    for _ in range(blocks):
        turning += [0.0, R] + [R - r, R] * n_small
    turning.append(0.0)
    segs = [np.linspace(a, b, points_per_segment, endpoint=False) for a, b in zip(turning[:-1], turning[1:])]
    return np.concatenate(segs + [[turning[-1]]])


@pytest.mark.parametrize("m", [3.0, 4.0, 10.0])
def test_del_of_block_loading_with_nested_cycles(m):
    # a sum of two known cycle populations: D = N (R^m + n r^m); DEL over T at 1 Hz = (D / T)^(1/m)
    R, r, n, N, T = 2.0e6, 0.35e6, 5, 40, 400.0
    y = _two_level_blocks(R, r, n, N)
    analytic = (N * (R ** m + n * r ** m) / T) ** (1 / m)
    assert damage_equivalent_load(y, T, m) == pytest.approx(analytic, rel=1e-3)
    # the DEL does not depend on how densely the same load history is sampled
    y2 = _two_level_blocks(R, r, n, N, points_per_segment=2)
    assert damage_equivalent_load(y2, T, m) == pytest.approx(analytic, rel=1e-3)


def test_lifetime_del_equals_the_del_of_the_joined_histories():
    # two conditions, each half the time: the lifetime DEL is the DEL of the two records joined
    m, T = 4.0, 300.0
    a = _two_level_blocks(1.0, 0.2, 3, 30)
    b = _two_level_blocks(2.5, 0.6, 2, 20)
    joined = np.concatenate([a, b[1:]])
    life = lifetime_del([damage_rate(a, T, m), damage_rate(b, T, m)], [0.5, 0.5], m)
    assert life == pytest.approx(damage_equivalent_load(joined, 2 * T, m), rel=1e-3)


def test_load_rose_of_a_moment_along_x_scales_with_cos_theta():
    m, T = 4.0, 600.0
    _, mx = _cosine(1.0e6, 0.1, 60)
    theta, rates = load_rose(mx, np.zeros_like(mx), T, m, n_directions=6)
    dels = rates ** (1 / m)
    assert dels[0] == pytest.approx(damage_equivalent_load(mx, T, m), rel=1e-9)
    assert dels[1:] == pytest.approx(dels[0] * np.abs(np.cos(theta[1:])), rel=1e-3, abs=1e-6 * dels[0])


def test_weibull_bins_and_the_iec_rayleigh():
    scale, shape = rayleigh_for_class(50.0)            # V_ave = 10 m/s
    assert scale * 0.886227 == pytest.approx(10.0, rel=1e-5)  # Rayleigh mean = scale * Gamma(1.5)
    assert shape == 2.0
    p = weibull_bin_probability(np.arange(1.0, 60.0, 2.0), scale, shape)   # bins 0..61 m/s cover it all
    assert p.sum() == pytest.approx(1.0, abs=1e-9)
    u = np.arange(4.0, 25.0, 2.0)
    p = weibull_bin_probability(u, scale, shape)
    edges = np.arange(3.0, 26.0, 2.0)
    assert p == pytest.approx(np.diff(1 - np.exp(-(edges / scale) ** 2)), rel=1e-12)


def test_bad_signals_and_exponents_are_input_errors():
    with pytest.raises(InputError, match="finite 1-D signal"):
        damage_rate(np.array([1.0, np.nan, 2.0]), 10.0, 4.0)
    with pytest.raises(InputError, match="wohler"):
        damage_rate(np.array([0.0, 1.0, 0.0]), 10.0, 0.0)
