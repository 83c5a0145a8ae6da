"""Explicit stability limits of :class:`fowt.solver.flow.FlowSolver`: the numbers of a time step and the
largest stable step.

Courant number summed over the directions and per direction, with body accelerations entering as in Kang,
Fedkiw & Liu (2000), J. Sci. Comput. 15, 323-360: rate = (c + sqrt(c^2 + 4 |g| / h)) / 2; the
diffusion number dt nu_max sum(1/h^2); the sponge number dt rate. The limits: the scheme's Courant and
diffusion limits (:mod:`fowt.solver.time_schemes`), 0.5 per direction with VOF, 1 for the sponge.
"""

from __future__ import annotations

import numpy as np

from fowt.errors import InputError

I = slice(1, -1)


def stability_numbers(flow, dt: float) -> dict[str, float]:
    """Courant (sum over directions, per-direction maximum), diffusion and sponge numbers of ``flow`` for ``dt``."""
    m = flow.m
    cu = np.abs(flow.u[:-1, I, I]).max() / m.dx
    cv = np.abs(flow.v[I, :-1, I]).max() / m.dy
    cw = (np.abs(flow.w[I, I, :-1]) / m.dzc).max()
    if flow.two_phase:
        tp = flow.two_phase
        nu = max(tp.mu_liquid / tp.rho_liquid, tp.mu_gas / tp.rho_gas)
    else:
        nu = flow.nu
    nu += flow.nut_max
    dzmin = float(flow.grid.dz.min())
    inv_h2 = 1.0 / m.dx**2 + 1.0 / m.dy**2 + 1.0 / dzmin**2
    # body accelerations (gravity) enter as in Kang, Fedkiw & Liu (2000): rate = (c + sqrt(c^2 + 4|g|/h))/2
    hmin = min(m.dx, m.dy, float(flow.grid.dz.min()))
    ga = 4.0 * float(np.linalg.norm(flow.gravity)) / hmin
    c_sum, c_ax = cu + cv + cw, max(cu, cv, cw)
    c_sum = 0.5 * (c_sum + np.sqrt(c_sum**2 + ga))
    c_ax = 0.5 * (c_ax + np.sqrt(c_ax**2 + ga))
    return {"courant": dt * c_sum, "courant_axis": dt * c_ax,
            "diffusion": dt * nu * inv_h2, "sponge": dt * (flow.sponge.rate if flow.sponge else 0.0)}


def limits(flow) -> dict[str, float]:
    """The stable limit of each number for ``flow``'s scheme (and VOF's per-direction Courant limit)."""
    lim = {"courant": flow.courant_max, "diffusion": flow.time_scheme.diffusion_max, "sponge": 1.0}
    if flow.two_phase:
        lim["courant_axis"] = 0.5
    return lim


def stable_dt(flow, safety: float = 1.0) -> float:
    """Largest dt satisfying every stability limit of ``flow`` (times ``safety``)."""
    nums = stability_numbers(flow, 1.0)
    dt = np.inf
    for key, lim in limits(flow).items():
        if nums[key] > 0:
            dt = min(dt, lim / nums[key])
    return float(safety * dt)


def check_dt(flow, dt: float) -> None:
    """An InputError naming the number over its limit unless ``dt`` is a stable step of ``flow``."""
    if not (np.isfinite(dt) and dt > 0):
        raise InputError("dt", dt, "a positive time step in s")
    nums = stability_numbers(flow, dt)
    for key, lim in limits(flow).items():
        if nums[key] > lim * (1.0 + 1e-9):
            raise InputError("dt", dt, f"<= {stable_dt(flow):.4g} s",
                             hint=f"{key} number {nums[key]:.3g} exceeds the stable limit {lim} of the "
                                  f"{flow.scheme} scheme; reduce dt or use advance_to() with CFL control")
