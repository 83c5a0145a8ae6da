"""Tower-base and tower-top (yaw-bearing) loads of the coupled model (issue 18): ElastoDyn's TwrBsFxt ... TwrBsMzt
and YawBrFxp ... YawBrMzp.

The load the part above a section puts on the part below, in that section's frame (ElastoDyn: the tower-base
frame t and the tower-top frame p; both are the platform's body axes while the tower is rigid): the external
loads above the section (aerodynamic forces of the blade, nacelle and, for the base, tower actuator points, and
the weight) less the inertia of the mass above it and the rate of change of the spinning parts' angular
momentum,

    F = sum f_j + m g - (m a_P + alpha x s + w x (w x s))
    M = sum (r_j - r_P) x f_j + s x g - (s x a_P + J_P alpha + w x (J_P w)) - (dH_spin/dt)

(Newton-Euler about a moving point P of a rigid body: s = m (r_cm - r_P) its first moment, J_P its inertia
about P; e.g. Greenwood, Principles of Dynamics, Sec. 7.2), with dH_spin/dt = (dJ Omega/dt) e_shaft + w x H
as the platform equations use it (:meth:`fowt.coupling.loop.Simulation._finish_step`). Mass properties: the
tower, nacelle, hub and (undeflected) blades of :func:`fowt.cases.platform.turbine_components`, the ones the
platform's rigid body holds; the blades' elastic deflection moves their forces' points but not their mass.

The platform's linear and angular acceleration are its velocity change over the coupling step,
(v_n+1 - v_n) / dt (the rotor's acceleration reaction uses the same difference), so the row at t_n holds them
once the platform has stepped. One function (:func:`tower_loads`, compiled with :func:`fowt._jit.kernel`)
serves the per-step path and the fused chunk (:mod:`fowt.coupling._step_kernel`), which then agree bit for bit.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np

from fowt import _jit
from fowt._jit import kernel
from fowt.geometry import euler_rotation
from fowt.alm._kernel import TW_P, TW_S
from fowt.coupling.flexible_tower import TB_B, TB_S

#: layout of the parameter vector ``tp``: gravity, base and top elevation (body z), then for the whole turbine
#: above the base (about the base) and for the rotor-nacelle assembly (about the tower top): mass, first moment
#: (3), inertia (3 x 3, row-major), body axes
TP_G, TP_ZB, TP_ZT, TP_ALL, TP_RNA = 0, 1, 2, 3, 16
TP_SIZE = 29
#: the tower's arrays as one record for the fused coupled step (fowt.coupling._step_kernel): the load
#: parameters (TP_SIZE; :func:`tower_load_parameters`), the platform velocity at t_n (6, scratch), the flexible
#: tower's constants block (fowt.coupling.flexible_tower; (1,) for the rigid tower) and its scratch (11: the modal
#: state at t_n, the rotor-nacelle assembly's angular velocity)
TowerArrays = namedtuple("TowerArrays", ("load_params", "velocity_n", "modal_block", "work"))
#: the channels, in the order of the 12 values :func:`tower_loads` writes
CHANNELS = tuple(f"tower_base_{c}" for c in ("fx_N", "fy_N", "fz_N", "mx_Nm", "my_Nm", "mz_Nm")) + tuple(
    f"tower_top_{c}" for c in ("fx_N", "fy_N", "fz_N", "mx_Nm", "my_Nm", "mz_Nm"))


def _about(props, point) -> tuple[float, np.ndarray, np.ndarray]:
    """(mass, first moment m (c - P), inertia about P) of :class:`fowt.struct.rigid.MassProperties` (parallel
    axes)."""
    m = float(props.mass)
    d = np.asarray(props.cm, dtype=float) - np.asarray(point, dtype=float)
    J = np.asarray(props.inertia, dtype=float) + m * ((d @ d) * np.eye(3) - np.outer(d, d))
    return m, m * d, J


def tower_load_parameters(turbine, g: float) -> np.ndarray:
    """The vector ``tp`` of :func:`tower_loads` for ``turbine`` (gravity ``g``, m/s^2)."""
    from fowt.cases.platform import turbine_components
    from fowt.struct.rigid import combine_mass

    comps = turbine_components(turbine)
    zb, zt = turbine.tower.base_elevation, turbine.geometry.tower_top_elevation
    tp = np.zeros(TP_SIZE)
    tp[TP_G], tp[TP_ZB], tp[TP_ZT] = g, zb, zt
    for o, parts, z in ((TP_ALL, comps, zb), (TP_RNA, comps[1:], zt)):
        m, s, J = _about(combine_mass(parts), (0.0, 0.0, z))
        tp[o] = m
        tp[o + 1:o + 4] = s
        tp[o + 4:o + 13] = J.ravel()
    return tp


def _section(tp, o, R, P, ref, a0, al, w, F, M, dH, out, k):
    """The load of the body at tp[o:o + 13] on the part below P (earth F, M about P of the external point
    loads above P) into out[k:k + 6], body axes."""
    m = tp[o]
    c = np.empty(3)
    Jw = np.empty(3)
    Ja = np.empty(3)
    for i in range(3):   # the first moment and J_P w, J_P alpha in earth axes: R (J_b (R^T v))
        c[i] = R[i, 0] * tp[o + 1] + R[i, 1] * tp[o + 2] + R[i, 2] * tp[o + 3]
    wb = np.empty(3)
    ab = np.empty(3)
    for i in range(3):
        wb[i] = R[0, i] * w[0] + R[1, i] * w[1] + R[2, i] * w[2]
        ab[i] = R[0, i] * al[0] + R[1, i] * al[1] + R[2, i] * al[2]
    jwb = np.empty(3)
    jab = np.empty(3)
    for i in range(3):
        j = o + 4 + 3 * i
        jwb[i] = tp[j] * wb[0] + tp[j + 1] * wb[1] + tp[j + 2] * wb[2]
        jab[i] = tp[j] * ab[0] + tp[j + 1] * ab[1] + tp[j + 2] * ab[2]
    for i in range(3):
        Jw[i] = R[i, 0] * jwb[0] + R[i, 1] * jwb[1] + R[i, 2] * jwb[2]
        Ja[i] = R[i, 0] * jab[0] + R[i, 1] * jab[1] + R[i, 2] * jab[2]
    # acceleration of P: a_ref + alpha x d + w x (w x d), d = P - ref
    d0, d1, d2 = P[0] - ref[0], P[1] - ref[1], P[2] - ref[2]
    wd0, wd1, wd2 = w[1] * d2 - w[2] * d1, w[2] * d0 - w[0] * d2, w[0] * d1 - w[1] * d0
    a_0 = a0[0] + (al[1] * d2 - al[2] * d1) + (w[1] * wd2 - w[2] * wd1)
    a_1 = a0[1] + (al[2] * d0 - al[0] * d2) + (w[2] * wd0 - w[0] * wd2)
    a_2 = a0[2] + (al[0] * d1 - al[1] * d0) + (w[0] * wd1 - w[1] * wd0)
    wc0, wc1, wc2 = w[1] * c[2] - w[2] * c[1], w[2] * c[0] - w[0] * c[2], w[0] * c[1] - w[1] * c[0]
    g = tp[TP_G]
    # the external load with the weight, less m a_cm
    f0 = F[0] - (m * a_0 + (al[1] * c[2] - al[2] * c[1]) + (w[1] * wc2 - w[2] * wc1))
    f1 = F[1] - (m * a_1 + (al[2] * c[0] - al[0] * c[2]) + (w[2] * wc0 - w[0] * wc2))
    f2 = (F[2] - m * g) - (m * a_2 + (al[0] * c[1] - al[1] * c[0]) + (w[0] * wc1 - w[1] * wc0))
    # the moment with the weight's (s x g, g = (0, 0, -g)), less s x a_P + J alpha + w x J w and dH_spin/dt
    m0 = (M[0] - c[1] * g) - ((c[1] * a_2 - c[2] * a_1) + Ja[0] + (w[1] * Jw[2] - w[2] * Jw[1])) - dH[0]
    m1 = (M[1] + c[0] * g) - ((c[2] * a_0 - c[0] * a_2) + Ja[1] + (w[2] * Jw[0] - w[0] * Jw[2])) - dH[1]
    m2 = M[2] - ((c[0] * a_1 - c[1] * a_0) + Ja[2] + (w[0] * Jw[1] - w[1] * Jw[0])) - dH[2]
    for i in range(3):   # into the section's (body) axes: R^T
        out[k + i] = R[0, i] * f0 + R[1, i] * f1 + R[2, i] * f2
        out[k + 3 + i] = R[0, i] * m0 + R[1, i] * m1 + R[2, i] * m2


def _loads(tp, pose, v0, v1, dt, sums, hs, ks, shaft, out):
    """:func:`tower_loads` from the point sums ``sums`` (12: rotor-nacelle force, its moment about the tower
    top, tower-point force, its moment about the tower base; earth axes)."""
    R = np.empty((3, 3))
    euler_rotation(pose[3], pose[4], pose[5], R)
    ref = np.empty(3)
    base = np.empty(3)
    top = np.empty(3)
    for i in range(3):
        ref[i] = pose[i]
        base[i] = pose[i] + R[i, 2] * tp[TP_ZB]
        top[i] = pose[i] + R[i, 2] * tp[TP_ZT]
    a0 = np.empty(3)
    al = np.empty(3)
    w = np.empty(3)
    dH = np.empty(3)
    for i in range(3):
        a0[i] = (v1[i] - v0[i]) / dt
        al[i] = (v1[3 + i] - v0[3 + i]) / dt
        w[i] = v0[3 + i]
    h0, h1, h2 = hs * shaft[0], hs * shaft[1], hs * shaft[2]
    dH[0] = ks * shaft[0] + (w[1] * h2 - w[2] * h1)
    dH[1] = ks * shaft[1] + (w[2] * h0 - w[0] * h2)
    dH[2] = ks * shaft[2] + (w[0] * h1 - w[1] * h0)
    F = np.empty(3)
    M = np.empty(3)
    for i in range(3):
        F[i] = sums[i]
        M[i] = sums[3 + i]
    _section(tp, TP_RNA, R, top, ref, a0, al, w, F, M, dH, out, 6)
    # the base: the rotor-nacelle load moved from the top to the base, and the tower points'
    e0, e1, e2 = top[0] - base[0], top[1] - base[1], top[2] - base[2]
    M[0] = (sums[3] + (e1 * sums[2] - e2 * sums[1])) + sums[9]
    M[1] = (sums[4] + (e2 * sums[0] - e0 * sums[2])) + sums[10]
    M[2] = (sums[5] + (e0 * sums[1] - e1 * sums[0])) + sums[11]
    for i in range(3):
        F[i] = sums[i] + sums[6 + i]
    _section(tp, TP_ALL, R, base, ref, a0, al, w, F, M, dH, out, 0)


def tower_loads(tp, pose, v0, v1, dt, pos, force, n_rn, hs, ks, shaft, out):
    """out[0:6]: tower-base force and moment, out[6:12]: tower-top force and moment (body axes; see the module
    docstring). pose: the platform pose at t_n; v0, v1: its earth-axes velocity (reference point, angular) at
    t_n and t_n+1; pos, force (N, 3): the actuator points at t_n and their forces, the first n_rn the blades'
    and the nacelle's, the rest the tower's; hs, ks: the spinning parts' angular momentum about the shaft and
    its rate; shaft: the shaft axis (earth)."""
    R = np.empty((3, 3))
    euler_rotation(pose[3], pose[4], pose[5], R)
    sums = np.zeros(12)
    t0, t1, t2 = pose[0] + R[0, 2] * tp[TP_ZT], pose[1] + R[1, 2] * tp[TP_ZT], pose[2] + R[2, 2] * tp[TP_ZT]
    b0, b1, b2 = pose[0] + R[0, 2] * tp[TP_ZB], pose[1] + R[1, 2] * tp[TP_ZB], pose[2] + R[2, 2] * tp[TP_ZB]
    for j in range(pos.shape[0]):
        f0, f1, f2 = force[j, 0], force[j, 1], force[j, 2]
        if j < n_rn:
            x0, x1, x2 = pos[j, 0] - t0, pos[j, 1] - t1, pos[j, 2] - t2
            o = 0
        else:
            x0, x1, x2 = pos[j, 0] - b0, pos[j, 1] - b1, pos[j, 2] - b2
            o = 6
        sums[o] += f0
        sums[o + 1] += f1
        sums[o + 2] += f2
        sums[o + 3] += x1 * f2 - x2 * f1
        sums[o + 4] += x2 * f0 - x0 * f2
        sums[o + 5] += x0 * f1 - x1 * f0
    _loads(tp, pose, v0, v1, dt, sums, hs, ks, shaft, out)


def tower_loads_numpy(tp, pose, v0, v1, dt, pos, force, n_rn, hs, ks, shaft, out):
    """:func:`tower_loads` with the point sums in numpy (the ``FOWT_KERNELS=0`` path; equal to round-off)."""
    R = np.empty((3, 3))
    euler_rotation(pose[3], pose[4], pose[5], R)
    p = np.asarray(pose[:3], dtype=float)
    top, base = p + R[:, 2] * tp[TP_ZT], p + R[:, 2] * tp[TP_ZB]
    pos, force = np.asarray(pos, dtype=float), np.asarray(force, dtype=float)
    sums = np.concatenate([force[:n_rn].sum(0), np.cross(pos[:n_rn] - top, force[:n_rn]).sum(0),
                           force[n_rn:].sum(0), np.cross(pos[n_rn:] - base, force[n_rn:]).sum(0)])
    _loads(tp, pose, v0, v1, dt, sums, hs, ks, shaft, out)


def tower_loads_flexible(tp, tc, tw, pose, v0, v1, dt, pos, force, n_rn, hs, ks, shaft, y0, y1, out):
    """:func:`tower_loads` of the flexible tower (``structure.tower: flexible``, :mod:`fowt.coupling.
    flexible_tower`): the top section about the deflected tower top with the rotor-nacelle assembly turned by the
    top's rotation (its weight's arm grows by h theta), the rotor-nacelle assembly's acceleration
    with the top's elastic acceleration a_el = R (sum p_k q''_fa, sum p_k q''_ss, 0) and angular acceleration
    R (-sum s_k q''_ss, sum s_k q''_fa, 0); the base section with the modes' inertia -S_k q''_k (shear) and
    -B_k q''_k (bending, in the mode's plane) and the weight's moment of the first-moment shift D = (sum S_fa q,
    sum S_ss q, 0), D x g_b (ElastoDyn's TwrBs* hold the tower's elastic inertia and its P-delta). Body axes of the
    platform (ElastoDyn's tower-top frame differs by the top's rotation, about 0.01 rad at rated).
    tc: the constants block (TB_* layout), tw: the kinematics vector (TW_* layout: p_k, s_k), y0 / y1 the modal
    amplitudes and rates (8) at t_n and t_n+1; the modal accelerations (q'_n+1 - q'_n) / dt."""
    R = np.empty((3, 3))
    euler_rotation(pose[3], pose[4], pose[5], R)
    u_fa = tw[TW_P] * y0[0] + tw[TW_P + 1] * y0[1]
    u_ss = tw[TW_P + 2] * y0[2] + tw[TW_P + 3] * y0[3]
    ref = np.empty(3)
    base = np.empty(3)
    top = np.empty(3)
    for i in range(3):
        ref[i] = pose[i]
        base[i] = pose[i] + R[i, 2] * tp[TP_ZB]
        top[i] = (pose[i] + R[i, 2] * tp[TP_ZT]) + (R[i, 0] * u_fa + R[i, 1] * u_ss)
    sums = np.zeros(12)
    for j in range(pos.shape[0]):
        f0, f1, f2 = force[j, 0], force[j, 1], force[j, 2]
        if j < n_rn:
            x0, x1, x2 = pos[j, 0] - top[0], pos[j, 1] - top[1], pos[j, 2] - top[2]
            o = 0
        else:
            x0, x1, x2 = pos[j, 0] - base[0], pos[j, 1] - base[1], pos[j, 2] - base[2]
            o = 6
        sums[o] += f0
        sums[o + 1] += f1
        sums[o + 2] += f2
        sums[o + 3] += x1 * f2 - x2 * f1
        sums[o + 4] += x2 * f0 - x0 * f2
        sums[o + 5] += x0 * f1 - x1 * f0
    qdd = np.empty(4)
    for k in range(4):
        qdd[k] = (y1[4 + k] - y0[4 + k]) / dt
    ax = tw[TW_P] * qdd[0] + tw[TW_P + 1] * qdd[1]
    ay = tw[TW_P + 2] * qdd[2] + tw[TW_P + 3] * qdd[3]
    bx = -(tw[TW_S + 2] * qdd[2] + tw[TW_S + 3] * qdd[3])
    by = tw[TW_S] * qdd[0] + tw[TW_S + 1] * qdd[1]
    a0 = np.empty(3)
    al = np.empty(3)
    w = np.empty(3)
    dH = np.empty(3)
    for i in range(3):
        a0[i] = (v1[i] - v0[i]) / dt
        al[i] = (v1[3 + i] - v0[3 + i]) / dt
        w[i] = v0[3 + i]
    # the spinning parts' angular momentum turns with the RNA: the platform's rate plus the tower top's
    da_y = tw[TW_S] * y0[4] + tw[TW_S + 1] * y0[5]
    da_x = -(tw[TW_S + 2] * y0[6] + tw[TW_S + 3] * y0[7])
    wr = np.empty(3)
    for i in range(3):
        wr[i] = w[i] + (R[i, 0] * da_x + R[i, 1] * da_y)
    h0, h1, h2 = hs * shaft[0], hs * shaft[1], hs * shaft[2]
    dH[0] = ks * shaft[0] + (wr[1] * h2 - wr[2] * h1)
    dH[1] = ks * shaft[1] + (wr[2] * h0 - wr[0] * h2)
    dH[2] = ks * shaft[2] + (wr[0] * h1 - wr[1] * h0)
    F = np.empty(3)
    M = np.empty(3)
    for i in range(3):
        F[i] = sums[i]
        M[i] = sums[3 + i]
    # the top: P's acceleration a_ref + alpha x d + w x (w x d) + a_el with alpha + alpha_el (a0 and alpha
    # shifted so that _section's rigid-body formula gives it)
    ae = np.empty(3)
    be = np.empty(3)
    for i in range(3):
        ae[i] = R[i, 0] * ax + R[i, 1] * ay
        be[i] = R[i, 0] * bx + R[i, 1] * by
    d0, d1, d2 = top[0] - ref[0], top[1] - ref[1], top[2] - ref[2]
    a0t = np.empty(3)
    alt = np.empty(3)
    a0t[0] = a0[0] + ae[0] - (be[1] * d2 - be[2] * d1)
    a0t[1] = a0[1] + ae[1] - (be[2] * d0 - be[0] * d2)
    a0t[2] = a0[2] + ae[2] - (be[0] * d1 - be[1] * d0)
    for i in range(3):
        alt[i] = al[i] + be[i]
    # the rotor-nacelle assembly turns with the tower top: its first moment and inertia (body axes) by
    # Rt = Ry(a_y) Rx(a_x), the kinematics' tower-top rotation (fowt.alm._kernel.rotor_kinematics)
    a_y = tw[TW_S] * y0[0] + tw[TW_S + 1] * y0[1]
    a_x = -(tw[TW_S + 2] * y0[2] + tw[TW_S + 3] * y0[3])
    ca, sa = math.cos(a_y), math.sin(a_y)
    cb, sb = math.cos(a_x), math.sin(a_x)
    Rt = np.empty((3, 3))
    Rt[0, 0], Rt[0, 1], Rt[0, 2] = ca, sa * sb, sa * cb
    Rt[1, 0], Rt[1, 1], Rt[1, 2] = 0.0, cb, -sb
    Rt[2, 0], Rt[2, 1], Rt[2, 2] = -sa, ca * sb, ca * cb
    tpt = tp.copy()
    o = TP_RNA
    for i in range(3):
        tpt[o + 1 + i] = Rt[i, 0] * tp[o + 1] + Rt[i, 1] * tp[o + 2] + Rt[i, 2] * tp[o + 3]
        for j in range(3):
            v = 0.0
            for k in range(3):
                for l in range(3):
                    v += Rt[i, k] * tp[o + 4 + 3 * k + l] * Rt[j, l]
            tpt[o + 4 + 3 * i + j] = v
    _section(tpt, TP_RNA, R, top, ref, a0t, alt, w, F, M, dH, out, 6)
    e0, e1, e2 = top[0] - base[0], top[1] - base[1], top[2] - base[2]
    M[0] = (sums[3] + (e1 * sums[2] - e2 * sums[1])) + sums[9]
    M[1] = (sums[4] + (e2 * sums[0] - e0 * sums[2])) + sums[10]
    M[2] = (sums[5] + (e0 * sums[1] - e1 * sums[0])) + sums[11]
    for i in range(3):
        F[i] = sums[i] + sums[6 + i]
    _section(tp, TP_ALL, R, base, ref, a0, al, w, F, M, dH, out, 0)
    # the modes' inertia and the weight of the deflection at the base (body axes)
    g = tp[TP_G]
    sx = tc[TB_S] * qdd[0] + tc[TB_S + 1] * qdd[1]
    sy = tc[TB_S + 2] * qdd[2] + tc[TB_S + 3] * qdd[3]
    mb_fa = tc[TB_B] * qdd[0] + tc[TB_B + 1] * qdd[1]
    mb_ss = tc[TB_B + 2] * qdd[2] + tc[TB_B + 3] * qdd[3]
    Dx = tc[TB_S] * y0[0] + tc[TB_S + 1] * y0[1]
    Dy = tc[TB_S + 2] * y0[2] + tc[TB_S + 3] * y0[3]
    gx, gy, gz = -g * R[2, 0], -g * R[2, 1], -g * R[2, 2]
    out[0] -= sx
    out[1] -= sy
    out[3] += mb_ss + Dy * gz
    out[4] += -mb_fa - Dx * gz
    out[5] += Dx * gy - Dy * gx


_section = kernel(_section)
_loads = kernel(_loads)
tower_loads = kernel(tower_loads)
tower_loads_flexible = kernel(tower_loads_flexible)

if _jit.KERNELS:     # fowt.geometry's helpers are compiled into these (numba's cache checks only this file)
    from fowt import geometry as _geometry

    _jit.flush_cache_when_callees_change((_loads, tower_loads, tower_loads_flexible), (_geometry,), "tower_loads")
