"""Fused compiled stages of one coupling step of the engineering model (numba).

Measured first (``benchmarks/coupled_engineering.py``): with every component compiled, a step cost ~0.47 ms of
CPU of which the kernels computed ~0.1 ms; the rest was the Python glue between ~10 compiled calls per step
(argument unboxing of many small arrays, attribute look-ups, small numpy temporaries). :func:`aero_step` runs
steps 2-5 and 7 of :meth:`fowt.coupling.loop.Simulation.step_into` for the engineering flow in one compiled call:

    point kinematics (:func:`fowt.alm._kernel.rotor_kinematics`)
    -> the sample points (actuator velocity points, then the monitor point)
    -> sampled engineering inflow (:func:`fowt.alm._kernel.engineering_sample`, the BEM induction in place)
    -> the rotor-relative reference speed at the hub (:meth:`fowt.coupling.loop.Simulation.reference_speed`)
    -> actuator-line forces and integrals (:func:`fowt.alm._kernel.rotor_forces`)
    -> the blade beams advance (:func:`fowt.struct._kernels.blades_step`; elastic blades)

calling the same compiled kernels with the same arguments as the per-step path, so its results are the same
bit for bit. It returns a status; on anything but 0 the loop redoes the step on the per-step path, which names
the bad input (nothing of the simulation's state has changed by then: the workspaces are recomputed).
"""

from __future__ import annotations

import math

import numpy as np

from fowt.alm import _kernel as K

try:
    from fowt.struct._kernels import blades_step as SK_blades_step
except ImportError:  # pragma: no cover - numba missing
    SK_blades_step = None

#: status of :func:`aero_step`
OK, BAD_KINEMATICS, BAD_FLOW, BAD_FORCES, BAD_BLADES = 0, 1, 2, 3, 4


def aero_step(kc, sc, drag_s, n_nacelle, pose, vel, azimuth, omega, pitch, pitch_rate, flap, edge, torsion,
              flap_rate, edge_rate, torsion_rate, pts, bv, bs, rv,
              pbuf, ubuf, wind, shadow, tower_z, tower_d, induction, tip_radius, rotation_sign, r_sec, a, ap, F,
              w_sec, w_sum, wind_dir,
              airfoil, drag, fo, grid, bucket, bconst, polars, force, so, io,
              blades, fb, ib, dims, bu, bv_, ba, scal, pit, bout, uva, react):
    """Steps 2-5 of the coupled step (module docstring). pbuf/ubuf (N + 1, 3): sample points and velocities
    (the last row the monitor point); fo[FO_WIND] and fo[FO_RHO] as the loop sets them (rho already in fo).
    Returns (status, u_ref)."""
    rc = K.rotor_kinematics(kc, sc, drag_s, n_nacelle, pose, vel, azimuth, omega, 0.0, 0.0, pitch, pitch_rate,
                            flap, edge, torsion, flap_rate, edge_rate, torsion_rate, pts, bv, bs, rv)
    if rc != 0:
        return BAD_KINEMATICS, 0.0
    N = pts.shape[1]
    nb = bs.shape[1]
    for j in range(N):
        pbuf[j, 0] = pts[2, j, 0]
        pbuf[j, 1] = pts[2, j, 1]
        pbuf[j, 2] = pts[2, j, 2]
    mon = rv[K.RV_MONITOR]
    pbuf[N, 0] = mon[0]
    pbuf[N, 1] = mon[1]
    pbuf[N, 2] = mon[2]
    K.engineering_sample(pbuf, ubuf, 0, wind, shadow, rv[K.RV_TOWER_BASE], rv[K.RV_TOWER_TOP], tower_z, tower_d,
                         induction, rv[K.RV_APEX], rv[K.RV_SHAFT], rv[K.RV_HUB_VEL], math.nan, omega, tip_radius,
                         rotation_sign, r_sec, a, ap, F, w_sec, w_sum, pts[2, 0:nb])
    for j in range(N):
        if not (math.isfinite(ubuf[j, 0]) and math.isfinite(ubuf[j, 1]) and math.isfinite(ubuf[j, 2])):
            return BAD_FLOW, 0.0
    # reference speed: the power-law wind at the hub less the hub velocity, along the wind direction
    hub = rv[K.RV_APEX]
    hv = rv[K.RV_HUB_VEL]
    z = max(hub[2], 0.0)
    speed0, zref, alpha = wind[0], wind[1], wind[2]
    s = speed0 * (z / zref) ** alpha if alpha != 0.0 else speed0
    v = ((s * wind[3] - hv[0]) * wind_dir[0] + (s * wind[4] - hv[1]) * wind_dir[1]) + (s * wind[5] - hv[2]) * \
        wind_dir[2]
    u_ref = max(v, 1e-6)
    if not (math.isfinite(u_ref) and u_ref > 0.0):
        return BAD_FLOW, u_ref
    fo[K.FO_WIND] = u_ref
    rc = K.rotor_forces(sc, airfoil, drag, fo, grid, bucket, bconst, polars, n_nacelle, omega, pts, bv, bs, rv,
                        ubuf[0:N], force, so, io)
    if rc >= 0:
        return BAD_FORCES, u_ref
    if blades:
        # 7. the blade beams under the point loads and the weight in the blade frames (RotorBlades stepper)
        B = pitch.shape[0]
        n = sc.shape[1]
        r0 = K.RV_ROOTS
        ok = SK_blades_step(fb, ib, dims, bu, bv_, ba, so[K.SO_FLAP].reshape((B, n)), so[K.SO_EDGE].reshape((B, n)),
                            so[K.SO_TORSION].reshape((B, n)), rv[r0 + 4 * B:r0 + 5 * B], scal, pit, bout, uva,
                            react)
        if not ok:
            return BAD_BLADES, u_ref
    return OK, u_ref


try:
    import numba
except ImportError:  # pragma: no cover
    numba = None

if numba is not None and K.AVAILABLE and SK_blades_step is not None:
    aero_step = numba.njit(cache=True, fastmath=False, error_model="numpy")(aero_step)
    AVAILABLE = True
else:  # pragma: no cover
    AVAILABLE = False

__all__ = ["AVAILABLE", "aero_step", "OK", "BAD_KINEMATICS", "BAD_FLOW", "BAD_FORCES"]
