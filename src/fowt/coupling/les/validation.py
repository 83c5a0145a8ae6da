"""Validation harness of the built-in LES (not used by a run): a rotor at fixed speed and pitch in uniform
inflow through the force pipeline (:func:`uniform_inflow_rotor`) and through the coupled loop of the default case
(:func:`coupled_uniform_inflow_rotor`), with the closed-channel blockage of the box (:func:`glauert_blockage`).
The tests of tests/les, benchmarks/les_rotor.py and docs/les.md ("Validation") use it."""

from __future__ import annotations

import math

import numpy as np

from fowt.cases.tiploss import TipLoss
from fowt.coupling.les.default import default_les_case
from fowt.coupling.les.domain import build_les_flow
from fowt.coupling.les.settings import LESSettings, case_settings
from fowt.errors import InputError


def glauert_blockage(thrust: float, wind_speed: float, rotor_area: float, channel_area: float,
                     rho: float) -> float:
    """Free-stream equivalent speed ratio U'/U of a rotor of thrust T in a closed channel of cross-section C
    (Glauert 1935, Aerodynamic Theory vol. IV; the actuator-disc channel balance as in Mikkelsen & Sorensen 2002,
    Garrad Hassan/DTU, and Bahaj et al. 2007, Renewable Energy 32:407): continuity, Bernoulli inside and
    outside the wake, T = 1/2 rho A (u_b^2 - u_w^2) and the channel momentum balance give the rotor-plane speed
    u_1; the open rotor with the same T and u_1 sees U' = u_1 + T / (2 rho A u_1). U'/U > 1: the walls speed up
    the flow through the rotor. Returns 1 for an unbounded channel (C = inf)."""
    from scipy.optimize import brentq

    T, U, A, C = float(thrust), float(wind_speed), float(rotor_area), float(channel_area)
    if not (U > 0 and A > 0 and C > A and T >= 0 and rho > 0):
        raise InputError("glauert_blockage", (T, U, A, C), "T >= 0, U > 0, 0 < rotor area < channel area")
    if T == 0.0 or not np.isfinite(C):
        return 1.0
    k = 2.0 * T / (rho * A)

    def wake(ub):
        u4 = math.sqrt(max(ub * ub - k, 0.0))
        a4 = C * (ub - U) / max(ub - u4, 1e-300)
        return u4, a4

    def residual(ub):
        u4, a4 = wake(ub)
        return 0.5 * rho * (ub * ub - U * U) * C - T - rho * (a4 * u4 * u4 + (C - a4) * ub * ub - C * U * U)

    lo = max(U, math.sqrt(k)) * (1 + 1e-12)
    hi = lo + 2.0 * U
    while residual(hi) < 0:
        hi += 2.0 * U
    ub = brentq(residual, lo, hi, xtol=1e-12)
    u4, a4 = wake(ub)
    u1 = a4 * u4 / A
    return (u1 + T / (2.0 * rho * A * u1)) / U


def uniform_inflow_rotor(turbine, *, cells_per_radius: float, wind_speed: float = 11.4,
                         rotor_speed: float = 12.1 * np.pi / 30.0, pitch: float = 0.0, duration: float = 16.0,
                         fllc: bool = True, tip_loss: TipLoss = TipLoss.NONE, n_points: int = 50,
                         box=(3.0, 2.0, 2.0), inlet_distance: float = 1.0, tip_cells_per_step: float = 1.0,
                         stretched: bool = False, span_eps: float | None = 0.5, fllc_eps: str = "cross",
                         progress: bool = False) -> dict:
    """A rigid rotor at fixed speed and pitch in uniform inflow on the built-in LES (no tower, nacelle or
    platform): the actuator line through :class:`fowt.alm.pipeline.ForcePipeline` (filtered lifting-line
    correction with the cross-section eps = 2 dx when ``fllc``), the box ``box`` (length, width, height in D)
    with the rotor ``inlet_distance`` D from the inlet, slip sides, convective outlet, dt such that the tip moves
    ``tip_cells_per_step`` cells per step.

    ``span_eps``: the blade forces are spread with the anisotropic line kernel
    (:func:`fowt.alm.projection.line_kernel`), eps = 2 dx across the blade and ``span_eps`` x dx along it
    (None: the isotropic 2 dx Gaussian, which smears the tip load by R/4 at R/8 beyond the tip and lowers the
    outer-span induction). ``tip_loss``: NONE by default -- with the FLLC the trailing tip vortex is in the
    model, a Shen/Prandtl factor on top counts the tip loss twice (AMR-Wind runs its ALM + FLLC without one).
    ``fllc_eps``: the eps whose induced velocity the FLLC removes, "cross" (2 dx) or "span".
    ``stretched``: dz = dx only within hub +- (R + 3 eps), growing above and below (a taller box for the same
    cost). Returns power, thrust (means over the last revolution), the previous revolution's means
    (convergence), the BEM values at the same operating point and at the box's free-stream equivalent speed
    (:func:`glauert_blockage` with the LES thrust), the kernel report and cost."""
    import time as _time

    from fowt.alm.bem import bem_rotor
    from fowt.alm.line import ActuatorLine, RotorState
    from fowt.alm.pipeline import FilteredLiftingLineCorrection, ForcePipeline

    line = ActuatorLine(turbine, n_points, nacelle=False, tower=False, tip_loss=tip_loss,
                        hub_loss=TipLoss.check(tip_loss) is not TipLoss.NONE)
    hub = line.kinematics(RotorState(azimuth=0.0, rotor_speed=rotor_speed, pitch=pitch)).apex
    R = float(turbine.geometry.tip_radius)
    D = 2.0 * R
    st = LESSettings(cells_per_radius=cells_per_radius, sponge_length_d=0.0, fllc=False)
    dx0 = R / float(cells_per_radius)
    flow = build_les_flow(turbine, wind_speed=wind_speed, rho=turbine.rho_air, settings=st,
                          domain=tuple(b * D for b in box), x0=float(hub[0]) - inlet_distance * D,
                          hub=tuple(hub), uniform=True,
                          fine_half_height=R + 3.0 * st.eps_factor * dx0 if stretched else None)
    dx = flow.grid.dx
    eps = st.eps_factor * dx
    eps_axis = None if span_eps is None else float(span_eps) * dx
    pipe = ForcePipeline(line, eps if (span_eps is None or fllc_eps == "cross") else eps_axis,
                         corrections=[FilteredLiftingLineCorrection()] if fllc else [], rho=turbine.rho_air)
    dt = tip_cells_per_step * dx / (abs(rotor_speed) * R)
    n_steps = int(round(duration / dt))
    hist = np.zeros((n_steps, 3))
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=n_steps, desc=f"rotor R/{cells_per_radius:g}", leave=False)
    t0 = _time.perf_counter()
    psi = 0.0
    res = None
    for k in range(n_steps):
        if span_eps is None:
            res = pipe.step(RotorState(azimuth=psi, rotor_speed=rotor_speed, pitch=pitch), flow,
                            wind_speed=wind_speed)
        else:
            res = pipe.step(RotorState(azimuth=psi, rotor_speed=rotor_speed, pitch=pitch), flow,
                            wind_speed=wind_speed, spread=False)
            kin = res.kinematics
            flow.spread(kin.positions, -res.loads.force, eps, axis=kin.axis, eps_axis=eps_axis)
        hist[k] = (flow.time, res.integrals.power, res.integrals.thrust)
        flow.advance(dt)
        psi += rotor_speed * dt
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    wall = _time.perf_counter() - t0
    rev = 2.0 * np.pi / abs(rotor_speed)
    last = hist[:, 0] > hist[-1, 0] - rev
    prev = (hist[:, 0] > hist[-1, 0] - 2 * rev) & ~last
    bem = bem_rotor(turbine, wind_speed, rotor_speed, pitch, n_sections=n_points)
    chord = np.tile(line.sections.chord, line.n_blades)
    zf = np.asarray(flow.grid.zf, dtype=float)
    channel = float(flow.grid.ny * flow.grid.dy * (zf[-1] - zf[0]))
    thrust = float(hist[last, 2].mean())
    ratio = glauert_blockage(thrust, wind_speed, np.pi * R * R, channel, turbine.rho_air)
    bem_b = bem_rotor(turbine, wind_speed * ratio, rotor_speed, pitch, n_sections=n_points)
    return {"cells_per_radius": float(cells_per_radius), "dx_m": dx, "eps_m": eps, "eps_over_dx": eps / dx,
            "eps_over_c_min": float(eps / chord.max()), "eps_over_c_max": float(eps / chord.min()),
            "cells": int(flow.grid.ncells), "shape": list(flow.grid.shape), "dt_s": dt, "steps": n_steps,
            "duration_s": n_steps * dt, "wall_s": wall, "fllc": bool(fllc), "tip_loss": tip_loss.value,
            "box_D": list(box), "inlet_distance_D": inlet_distance,
            "stretched": bool(stretched), "span_eps_over_dx": None if span_eps is None else float(span_eps),
            "fllc_eps": fllc_eps, "blockage": float(np.pi * R * R / channel),
            "power_W": float(hist[last, 1].mean()), "thrust_N": thrust,
            "power_prev_rev_W": float(hist[prev, 1].mean()), "thrust_prev_rev_N": float(hist[prev, 2].mean()),
            "bem_power_W": float(bem.power), "bem_thrust_N": float(bem.thrust),
            "glauert_speed_ratio": float(ratio), "bem_power_blocked_W": float(bem_b.power),
            "bem_thrust_blocked_N": float(bem_b.thrust)}


def coupled_uniform_inflow_rotor(case=None, *, cells_per_radius: float = 8.0, wind_speed: float = 11.4,
                                 rotor_speed: float = 12.1 * np.pi / 30.0, pitch: float = 0.0,
                                 duration: float = 16.0, box=(3.0, 2.0, 2.0), inlet_distance: float = 1.0,
                                 progress: bool = False) -> dict:
    """The default LES case (:func:`default_les_case`: the coupled loop, its dt, multi-rate flow step, line
    kernel, filtered lifting-line correction and tip-loss rule) on a fixed platform with rigid blades, prescribed
    rotor speed and pitch, in uniform inflow, without tower and nacelle, in the box of
    :func:`uniform_inflow_rotor` (``box``, ``inlet_distance``, slip walls) -- the validation harness's operating
    point through the loop users run. Returns power and thrust (means over the last revolution, from the loop's
    output rows), the previous revolution's, grid and cost."""
    import dataclasses
    import time as _time

    from fowt.coupling.components import build_simulation, case_turbine

    c = case if case is not None else default_les_case(duration=duration)
    c = dataclasses.replace(
        c, duration=float(duration),
        wind=dataclasses.replace(c.wind, speed=float(wind_speed), shear_exponent=0.0),
        platform=dataclasses.replace(c.platform, name="fixed"),
        structure=dataclasses.replace(c.structure, elastic_blades=False),
        control=dataclasses.replace(c.control, enabled=False, rotor_speed=float(rotor_speed), pitch=float(pitch),
                                    azimuth=0.0),
        aero=dataclasses.replace(c.aero, nacelle=False, tower=False))
    turbine = case_turbine(c)
    st = case_settings(c)
    R = float(turbine.geometry.tip_radius)
    D = 2.0 * R
    omega = abs(float(rotor_speed))
    # the case's flow step rule (flow_model_for_case): the tip crosses one cell per flow step
    st = dataclasses.replace(st, cells_per_radius=float(cells_per_radius), sponge_length_d=0.0,
                             average_start=None,
                             flow_dt=(R / float(cells_per_radius)) / (omega * R) if st.flow_dt is None else st.flow_dt)
    if st.flow_dt is not None and st.flow_dt < 2 * c.dt:
        st = dataclasses.replace(st, flow_dt=None)
    from fowt.alm.line import ActuatorLine, RotorState

    hub = ActuatorLine(turbine, c.aero.n_points, nacelle=False, tower=False).kinematics(
        RotorState(azimuth=0.0, rotor_speed=rotor_speed, pitch=pitch)).apex
    flow = build_les_flow(turbine, wind_speed=wind_speed, rho=c.aero.rho_air, settings=st,
                          domain=tuple(b * D for b in box), x0=float(hub[0]) - inlet_distance * D,
                          hub=tuple(hub), uniform=True, n_points=c.aero.n_points)
    sim = build_simulation(c, flow=flow)
    n = int(round(duration / c.dt))
    hist = np.zeros((n, 3))
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=n, desc=f"coupled R/{cells_per_radius:g}", leave=False)
    t0 = _time.perf_counter()
    for k in range(n):
        row = sim.step()
        hist[k] = (row["time_s"], row["rotor_power_W"], row["rotor_thrust_N"])
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    wall = _time.perf_counter() - t0
    rev = 2.0 * np.pi / omega
    last = hist[:, 0] > hist[-1, 0] - rev
    prev = (hist[:, 0] > hist[-1, 0] - 2 * rev) & ~last
    return {"cells_per_radius": float(cells_per_radius), "dx_m": float(flow.grid.dx), "cells": int(flow.grid.ncells),
            "dt_s": float(c.dt), "flow_dt_s": None if flow.flow_dt is None else float(flow.flow_dt),
            "duration_s": n * c.dt, "wall_s": wall, "tip_loss": sim.rotor.line.tip_loss.value,
            "hub_loss": bool(sim.rotor.line.hub_loss), "fllc": flow.fllc is not None, "span_eps": flow.span_eps,
            "power_W": float(hist[last, 1].mean()), "thrust_N": float(hist[last, 2].mean()),
            "power_prev_rev_W": float(hist[prev, 1].mean()), "thrust_prev_rev_N": float(hist[prev, 2].mean())}
