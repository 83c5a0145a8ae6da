"""Rainflow fatigue: damage-equivalent loads (DEL) of load channels, lifetime DELs over a wind distribution, and
load roses.

Cycles are counted by the ``rainflow`` package (ASTM E1049-85 rainflow counting, 5.4.4: the residue counted
as half cycles), with no binning of the signal. ``fatpack`` (the counter under NREL's pCrunch) was measured
side by side and is ~5x faster, but its reversal detection quantises the signal into ``k`` bins (64 by
default, the DEL of a random 60,000-sample signal moved by 0.6 % at m = 4); counting is a few percent of a
case's cost either way, so the exact counter is used.

The DEL of a channel over a record of length T at the equivalent frequency f_eq (1 Hz) is
``DEL = (sum_i n_i S_i^m / (f_eq T))^(1/m)`` (S_i the ranges, n_i 1 or 1/2, m the Wohler exponent;
Hayman 2012, MLife Theory Manual, NREL, without the mean-load correction). The damage rate
``d = sum_i n_i S_i^m / T`` is kept per case, so the lifetime DEL over conditions j with time fractions p_j is
``DEL_life = (sum_j p_j d_j / f_eq)^(1/m)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fowt.errors import InputError

#: default Wohler (S-N) slopes by load group: composite blades 10, welded/steel tower and shaft 4, chain and
#: wire 3 (DNV-ST-0126 / DNV-OS-E301 S-N curves; the values OpenFAST DLC post-processing commonly uses)
DEFAULT_WOHLER = {"blade": 10.0, "tower": 4.0, "shaft": 4.0, "mooring": 3.0}


@dataclass(frozen=True)
class LoadSensor:
    """A fatigue/extreme load channel: a label, the run channel (first present of ``channels``) and column,
    its load group (for the Wohler exponent), unit and description."""

    label: str
    channels: tuple
    column: int | None
    group: str
    unit: str
    description: str


def load_sensors(n_blades: int = 3, n_lines: int = 3) -> list[LoadSensor]:
    """The standard fatigue channels: blade-root flap/edge (out-of-plane / in-plane) of every blade, tower-base
    fore-aft / side-side moment (present once the tower is flexible; the names the flexible tower writes, or
    OpenFAST's), low-speed-shaft torque (``lss_torque_Nm``, else the aerodynamic rotor torque) and the fairlead
    tension of every mooring line."""
    out = []
    for b in range(n_blades):
        out.append(LoadSensor(f"root_flap_b{b + 1}", ("root_oop_moment_Nm",), b, "blade", "N m",
                              f"blade {b + 1} root out-of-plane (flapwise) bending moment"))
    for b in range(n_blades):
        out.append(LoadSensor(f"root_edge_b{b + 1}", ("root_ip_moment_Nm",), b, "blade", "N m",
                              f"blade {b + 1} root in-plane (edgewise) bending moment"))
    out.append(LoadSensor("tower_base_fa", ("tower_base_fa_moment_Nm", "tower_base_my_Nm", "TwrBsMyt"), None,
                          "tower", "N m", "tower-base fore-aft bending moment"))
    out.append(LoadSensor("tower_base_ss", ("tower_base_ss_moment_Nm", "tower_base_mx_Nm", "TwrBsMxt"), None,
                          "tower", "N m", "tower-base side-side bending moment"))
    out.append(LoadSensor("lss_torque", ("lss_torque_Nm", "rotor_torque_Nm"), None, "shaft", "N m",
                          "low-speed-shaft torque"))
    for i in range(n_lines):
        out.append(LoadSensor(f"fairlead_tension_l{i + 1}", ("mooring_tension_N",), i, "mooring", "N",
                              f"fairlead tension of mooring line {i + 1}"))
    return out


def sensor_signal(run_channels: dict, sensor: LoadSensor) -> tuple[np.ndarray, str] | None:
    """(signal, channel name) of ``sensor`` in a run's channels, or None when the run has no such channel."""
    for name in sensor.channels:
        if name in run_channels:
            x = np.asarray(run_channels[name], dtype=float)
            if sensor.column is not None:
                if x.ndim < 2 or x.shape[1] <= sensor.column:
                    return None
                x = x[:, sensor.column]
            elif x.ndim > 1:
                return None
            return x, name
    return None


def rainflow_cycles(signal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(ranges, counts) of the rainflow cycles of ``signal`` (counts 1 or 0.5), ASTM E1049-85 via ``rainflow``."""
    import rainflow

    x = np.asarray(signal, dtype=float)
    if x.ndim != 1 or x.size < 2 or not np.all(np.isfinite(x)):
        raise InputError("signal", f"shape {x.shape}", "a finite 1-D signal of at least two samples")
    pairs = [(r, n) for r, n in rainflow.count_cycles(x)]
    if not pairs:
        return np.zeros(0), np.zeros(0)
    a = np.asarray(pairs, dtype=float)
    return a[:, 0], a[:, 1]


def damage_rate(signal: np.ndarray, duration: float, m: float) -> float:
    """sum_i n_i S_i^m / T: the Palmgren-Miner damage per second with unit S-N intercept."""
    if duration <= 0:
        raise InputError("duration", duration, "> 0 s")
    if m <= 0:
        raise InputError("wohler exponent", m, "> 0")
    ranges, counts = rainflow_cycles(signal)
    return float(np.sum(counts * ranges ** m) / duration)


def del_from_rate(rate: float, m: float, f_eq: float = 1.0) -> float:
    """DEL at ``f_eq`` from a damage rate (see the module docstring)."""
    return float((rate / f_eq) ** (1.0 / m))


def damage_equivalent_load(signal: np.ndarray, duration: float, m: float, f_eq: float = 1.0) -> float:
    """DEL = (sum n_i S_i^m / (f_eq T))^(1/m) of ``signal`` over a record of ``duration`` seconds."""
    return del_from_rate(damage_rate(signal, duration, m), m, f_eq)


def lifetime_del(rates, fractions, m: float, f_eq: float = 1.0) -> float:
    """DEL over the lifetime from damage rates of conditions j and their time fractions p_j:
    (sum p_j d_j / f_eq)^(1/m) (the same for any lifetime length, 100 % availability)."""
    rates, fractions = np.asarray(rates, float), np.asarray(fractions, float)
    if rates.shape != fractions.shape:
        raise InputError("fractions", fractions.shape, f"one time fraction per damage rate {rates.shape}")
    return float((np.sum(fractions * rates) / f_eq) ** (1.0 / m))


def load_rose(mx: np.ndarray, my: np.ndarray, duration: float, m: float, *, n_directions: int = 12,
              f_eq: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """(directions rad, damage rates) of the moment resolved on ``n_directions`` directions theta in [0, pi)
    (M_theta = M_x cos theta + M_y sin theta; the rose of a load is symmetric over pi)."""
    theta = np.arange(n_directions) * np.pi / n_directions
    rates = np.array([damage_rate(np.cos(t) * mx + np.sin(t) * my, duration, m) for t in theta])
    return theta, rates


def weibull_bin_probability(speeds, scale: float, shape: float) -> np.ndarray:
    """Probability of each wind-speed bin (bins centred on ``speeds``, edges halfway between neighbours, the
    outer bins as wide as their inner half) under a Weibull(scale, shape) distribution."""
    u = np.asarray(sorted(speeds), dtype=float)
    if u.size == 0:
        return np.zeros(0)
    if scale <= 0 or shape <= 0:
        raise InputError("weibull", (scale, shape), "scale > 0 m/s and shape > 0")
    if u.size == 1:
        edges = np.array([u[0] - 1.0, u[0] + 1.0])
    else:
        mid = 0.5 * (u[1:] + u[:-1])
        edges = np.concatenate([[u[0] - (mid[0] - u[0])], mid, [u[-1] + (u[-1] - mid[-1])]])
    edges = np.maximum(edges, 0.0)
    cdf = 1.0 - np.exp(-(edges / scale) ** shape)
    return np.diff(cdf)


def rayleigh_for_class(vref: float) -> tuple[float, float]:
    """Weibull (scale, shape) of the IEC class wind distribution: Rayleigh with V_ave = 0.2 V_ref at hub height
    (IEC 61400-1:2019 6.3.2.1, 6.3.2.2): scale = 2 V_ave / sqrt(pi), shape 2."""
    vave = 0.2 * vref
    return 2.0 * vave / np.sqrt(np.pi), 2.0
