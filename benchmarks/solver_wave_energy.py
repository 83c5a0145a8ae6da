"""Energy budget of a linear standing gravity wave in a closed periodic tank: the diagnostic behind the time
coupling of the VOF and the momentum step of the built-in solver (docs/solver.md, "two-phase time coupling").

Tank: one wavelength (1.56 m, deep-water period ~1 s) periodic in x, depth 0.6 m, air 0.78 m above, slip bottom
and lid, water/air at density ratio 833, 20 cells per wavelength, 8 cells per wave height (H/lambda = 0.03),
stretched z as in the Stokes-wave test, variable-coefficient pressure (direct), dt from stable_dt(0.9).
No forcing, so the discrete wave energy E = KE + PE - PE_still must not grow.

Reported per variant: steps per period, growth of the mode-1 surface amplitude per period and of E per period
(least-squares fit of log E over the run), the fraction of steps in which E increased, CPU s per step.
Variants: the density of the momentum step from the mean of old and new fractions ('mid', the earlier scheme)
or from the new fraction ('new', the scheme), the convection schemes, and half the time step.
Usage: python benchmarks/solver_wave_energy.py [--periods N] [--quick]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from fowt.solver import operators as ops  # noqa: E402
from fowt.solver.boundary import Boundaries, Periodic, Slip  # noqa: E402
from fowt.solver.flow import FlowSolver, TwoPhase  # noqa: E402
from fowt.solver.grid import Grid, stretched_faces  # noqa: E402

I = slice(1, -1)
G, LAM, DEPTH, STEEP = 9.81, 1.56, 0.6, 0.03


def tank(convection="tvd", pressure="direct", cells_per_length=20, cells_per_height=8):
    H = STEEP * LAM
    dx = LAM / cells_per_length
    zf = stretched_faces(-DEPTH, 0.5 * LAM, H / cells_per_height, -H, H, ratio=1.15, dz_max=dx)
    g = Grid(cells_per_length, 1, LAM, dx, zf)
    bc = Boundaries(g, **{"x-": Periodic(), "x+": Periodic(), "y-": Periodic(), "y+": Periodic(),
                          "z-": Slip(), "z+": Slip()})
    s = FlowSolver(g, bc, two_phase=TwoPhase(), gravity=(0.0, 0.0, -G), pressure=pressure,
                   convection=convection)
    k = 2 * np.pi / LAM
    s.set_fraction(lambda x, y, z: z < 0.5 * H * np.cos(k * x), subsamples=8)
    s.hydrostatic_pressure()
    return s, np.sqrt(G * k * np.tanh(k * DEPTH)), H


def energy(s, pe_still):
    """Discrete kinetic energy on the faces (face densities as in the momentum equation) plus the potential
    energy of the cells, minus that of still water."""
    g, tp = s.grid, s.two_phase
    ru, _, rw = ops.face_average(s._density_cells(s.alpha), s.m)
    ke = 0.5 * np.sum(ru * s.u[I, I, I] ** 2 * g.cell_volumes())
    ke += 0.5 * np.sum(rw * s.w[I, I, I] ** 2 * g.dx * g.dy * g.dzc[None, None, 1:])
    return ke + potential(s) - pe_still


def potential(s, alpha=None):
    g, tp = s.grid, s.two_phase
    a = s.alpha[I, I, I] if alpha is None else alpha
    return float(np.sum((tp.rho_liquid - tp.rho_gas) * a * G * g.zc_g[None, None, I] * g.cell_volumes()))


def amplitude(s):
    g = s.grid
    eta = np.sum(s.alpha[I, 1, I] * g.dz, axis=1) - DEPTH
    return abs(2.0 / g.nx * np.sum(eta * np.cos(2 * np.pi * (g.xc[I] - g.x0) / g.lx)))


def run(alpha_time, convection, safety, periods):
    s, omega, H = tank(convection)
    s._alpha_time = alpha_time
    g = s.grid
    still = np.clip((0.0 - g.zf[:-1]) / g.dz, 0.0, 1.0)[None, None, :] * np.ones(g.shape)
    pe_still = potential(s, still)
    period = 2 * np.pi / omega
    ts, es, amps = [0.0], [energy(s, pe_still)], [amplitude(s)]
    t0 = time.process_time()
    while s.time < periods * period:
        s.advance(s.stable_dt(safety))
        ts.append(s.time)
        es.append(energy(s, pe_still))
        amps.append(amplitude(s))
    cpu = (time.process_time() - t0) / s.step
    ts, es, amps = np.array(ts) / period, np.array(es), np.array(amps)
    # amplitude at the crests of the standing wave (integer periods), growth per period by a log fit
    crest = [np.interp(p, ts, amps) for p in range(int(periods) + 1)]
    amp_rate = np.exp(np.polyfit(np.arange(len(crest)), np.log(crest), 1)[0]) - 1.0
    e_rate = np.exp(np.polyfit(ts, np.log(es), 1)[0]) - 1.0
    return {"alpha_time": alpha_time, "convection": convection, "dt_safety": safety,
            "steps_per_period": round(s.step / periods), "amplitude_growth_per_period": round(amp_rate, 5),
            "energy_growth_per_period": round(e_rate, 5),
            "energy_end_over_start": round(float(es[ts >= periods - 1].mean() / es[ts <= 1].mean()), 4),
            "fraction_of_steps_energy_up": round(float(np.mean(np.diff(es) > 0)), 3),
            "cpu_s_per_step": round(cpu, 4)}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--periods", type=float, default=4.0)
    ap.add_argument("--quick", action="store_true", help="only the old and the new scheme, 2 periods")
    a = ap.parse_args(argv)
    variants = [("mid", "tvd", 0.9), ("new", "tvd", 0.9)]
    if not a.quick:
        variants += [("new", "tvd", 0.45), ("new", "central", 0.9), ("new", "consistent", 0.9)]
    periods = 2.0 if a.quick else a.periods
    out = {"case": "standing wave, periodic closed tank, 20 cells/wavelength, 8 cells/height, density ratio 833",
           "periods": periods, "runs": [run(*v, periods) for v in variants]}
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
