"""Compiled (numba) Morison loads of a multi-member platform: the formulas of
:meth:`fowt.hydro.members.MemberHull.loads` point by point, the wave kinematics of :mod:`fowt.hydro._kernel`.

Why compiled: measured, the numpy MemberHull of the OC4 semi (261 strips, 41 joints) costs ~6 ms per evaluation,
mostly numpy call overhead on small arrays; the same loops compiled take tens of microseconds.
``tests/cases/test_oc4semi.py`` checks agreement with the numpy path to 1e-10 relative.

Packed data (:func:`pack_members`):

* ``strips`` (n, 15): lo (3), hi (3), axis e (3) in the body frame, length, mean diameter, frustum volume, axial
  area change, Cd, Ca;
* ``joints`` (m, 11): position (3), net area vector (3), net volume vector (3) in the body frame, axial Cd, Ca
  (joints whose vectors cancel are left out).
"""

from __future__ import annotations

import math

import numpy as np

from fowt import _jit
from fowt._jit import kernel
from fowt.geometry import euler_rotation
from fowt.hydro._kernel import wave_elevation, wave_kinematics_ramped, wave_ramp


def pack_members(hull):
    """(strips, joints) of a :class:`fowt.hydro.members.MemberHull`."""
    strips = np.ascontiguousarray(np.column_stack([hull.lo, hull.hi, hull.axis, hull.length, hull.diameter,
                                                   hull.volume, hull.d_area, hull.cd, hull.ca]), dtype=float)
    live = hull._joint_live
    joints = np.ascontiguousarray(np.column_stack([hull.joint_pos[live], hull.joint_area[live],
                                                   hull.joint_volume[live], hull.joint_cd[live],
                                                   hull.joint_ca[live]]), dtype=float).reshape(-1, 11)
    return strips, joints


@kernel(inline="always")
def _add_point_mass(A, M, rx, ry, rz, S, MS):
    """A += [[M, -M S(r)], [S(r) M, -S(r) M S(r)]] for a symmetric 3 x 3 mass M at arm r
    (morison.point_mass_matrix); S, MS are 3 x 3 scratch. With M symmetric, S(r) M = -(M S(r))^T."""
    S[0, 0], S[0, 1], S[0, 2] = 0.0, -rz, ry
    S[1, 0], S[1, 1], S[1, 2] = rz, 0.0, -rx
    S[2, 0], S[2, 1], S[2, 2] = -ry, rx, 0.0
    for i in range(3):
        for j in range(3):
            MS[i, j] = M[i, 0] * S[0, j] + M[i, 1] * S[1, j] + M[i, 2] * S[2, j]
    for i in range(3):
        for j in range(3):
            A[i, j] += M[i, j]
            A[i, 3 + j] -= MS[i, j]
            A[3 + i, j] -= MS[j, i]
            # S M S = -(M S)^T S
            A[3 + i, 3 + j] += MS[0, i] * S[0, j] + MS[1, i] * S[1, j] + MS[2, i] * S[2, j]


@kernel
def member_loads(comp, ws, strips, joints, rho, waves, q, nu, t, force, A, with_added_mass):
    """Strip and joint loads at pose q, velocity nu (earth axes), time t: writes force (6) and, if
    with_added_mass, A (6, 6) about the reference point; returns the wetted length."""
    R = np.empty((3, 3))
    euler_rotation(q[3], q[4], q[5], R)
    r_t, dr_t = wave_ramp(ws, t)
    kin = np.zeros(7)
    for i in range(6):
        force[i] = 0.0
        for j in range(6):
            A[i, j] = 0.0
    lo = np.empty(3)
    hi = np.empty(3)
    e = np.empty(3)
    c = np.empty(3)
    M3 = np.empty((3, 3))
    S3 = np.empty((3, 3))
    MS3 = np.empty((3, 3))
    an = np.empty(3)
    vn = np.empty(3)
    wet_len = 0.0
    for s in range(strips.shape[0]):
        for k in range(3):
            lo[k] = q[k] + R[k, 0] * strips[s, 0] + R[k, 1] * strips[s, 1] + R[k, 2] * strips[s, 2]
            hi[k] = q[k] + R[k, 0] * strips[s, 3] + R[k, 1] * strips[s, 4] + R[k, 2] * strips[s, 5]
            e[k] = R[k, 0] * strips[s, 6] + R[k, 1] * strips[s, 7] + R[k, 2] * strips[s, 8]
        eta = wave_elevation(comp, ws, 0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), t) if waves else 0.0
        dz = hi[2] - lo[2]
        if abs(dz) > 1e-12:
            f = (eta - lo[2]) / dz
            if math.isnan(f):
                f = 0.0
            f = min(max(f, 0.0), 1.0)
            if dz > 0:
                s0, s1 = 0.0, f
            else:
                s0, s1 = f, 1.0
        else:
            s0, s1 = 0.0, (1.0 if eta >= lo[2] else 0.0)
        frac = max(s1 - s0, 0.0)
        if frac <= 0.0:
            continue
        ln = strips[s, 9]
        hl = 0.5 * (s0 + s1) * ln
        for k in range(3):
            c[k] = lo[k] + hl * e[k]
        rx, ry, rz = c[0] - q[0], c[1] - q[1], c[2] - q[2]
        vbx = nu[0] + nu[4] * rz - nu[5] * ry
        vby = nu[1] + nu[5] * rx - nu[3] * rz
        vbz = nu[2] + nu[3] * ry - nu[4] * rx
        if waves:
            wave_kinematics_ramped(comp, ws, r_t, dr_t, c[0], c[1], c[2], t, kin)
        wx, wy, wz = kin[0] - vbx, kin[1] - vby, kin[2] - vbz
        wa = wx * e[0] + wy * e[1] + wz * e[2]
        nx, ny, nz = wx - wa * e[0], wy - wa * e[1], wz - wa * e[2]
        aa = kin[3] * e[0] + kin[4] * e[1] + kin[5] * e[2]
        anx, any_, anz = kin[3] - aa * e[0], kin[4] - aa * e[1], kin[5] - aa * e[2]
        L = ln * frac
        wet_len += L
        ca = strips[s, 14]
        ci = (1.0 + ca) * rho * (strips[s, 11] * frac)
        cdr = 0.5 * rho * strips[s, 13] * (strips[s, 10] * L) * math.sqrt(nx * nx + ny * ny + nz * nz)
        pa = kin[6] * strips[s, 12]
        fx = ci * anx + cdr * nx + pa * e[0]
        fy = ci * any_ + cdr * ny + pa * e[1]
        fz = ci * anz + cdr * nz + pa * e[2]
        force[0] += fx
        force[1] += fy
        force[2] += fz
        force[3] += ry * fz - rz * fy
        force[4] += rz * fx - rx * fz
        force[5] += rx * fy - ry * fx
        m = ca * rho * strips[s, 11] * frac
        if with_added_mass and m > 0.0:
            for i in range(3):
                for j in range(3):
                    M3[i, j] = m * ((1.0 if i == j else 0.0) - e[i] * e[j])
            _add_point_mass(A, M3, rx, ry, rz, S3, MS3)
        if waves:
            for j in range(7):
                kin[j] = 0.0
    for jn in range(joints.shape[0]):
        px = q[0] + R[0, 0] * joints[jn, 0] + R[0, 1] * joints[jn, 1] + R[0, 2] * joints[jn, 2]
        py = q[1] + R[1, 0] * joints[jn, 0] + R[1, 1] * joints[jn, 1] + R[1, 2] * joints[jn, 2]
        pz = q[2] + R[2, 0] * joints[jn, 0] + R[2, 1] * joints[jn, 1] + R[2, 2] * joints[jn, 2]
        eta = wave_elevation(comp, ws, px, py, t) if waves else 0.0
        if not pz < eta:
            continue
        for k in range(3):
            an[k] = R[k, 0] * joints[jn, 3] + R[k, 1] * joints[jn, 4] + R[k, 2] * joints[jn, 5]
            vn[k] = R[k, 0] * joints[jn, 6] + R[k, 1] * joints[jn, 7] + R[k, 2] * joints[jn, 8]
        amag = math.sqrt(an[0] ** 2 + an[1] ** 2 + an[2] ** 2)
        vmag = math.sqrt(vn[0] ** 2 + vn[1] ** 2 + vn[2] ** 2)
        if amag > 0.0:
            nrm = (an[0] / amag, an[1] / amag, an[2] / amag)
        else:
            nrm = (vn[0] / vmag, vn[1] / vmag, vn[2] / vmag)
        if waves:
            wave_kinematics_ramped(comp, ws, r_t, dr_t, px, py, pz, t, kin)
        else:
            for j in range(7):
                kin[j] = 0.0
        rx, ry, rz = px - q[0], py - q[1], pz - q[2]
        vjx = nu[0] + nu[4] * rz - nu[5] * ry
        vjy = nu[1] + nu[5] * rx - nu[3] * rz
        vjz = nu[2] + nu[3] * ry - nu[4] * rx
        wn = (kin[0] - vjx) * nrm[0] + (kin[1] - vjy) * nrm[1] + (kin[2] - vjz) * nrm[2]
        a_n = kin[3] * nrm[0] + kin[4] * nrm[1] + kin[5] * nrm[2]
        mag = joints[jn, 10] * rho * vmag * a_n + 0.5 * rho * joints[jn, 9] * amag * abs(wn) * wn
        fx = kin[6] * an[0] + mag * nrm[0]
        fy = kin[6] * an[1] + mag * nrm[1]
        fz = kin[6] * an[2] + mag * nrm[2]
        force[0] += fx
        force[1] += fy
        force[2] += fz
        force[3] += ry * fz - rz * fy
        force[4] += rz * fx - rx * fz
        force[5] += rx * fy - ry * fx
        mj = joints[jn, 10] * rho * vmag
        if with_added_mass and mj > 0.0:
            for i in range(3):
                for j in range(3):
                    M3[i, j] = mj * nrm[i] * nrm[j]
            _add_point_mass(A, M3, rx, ry, rz, S3, MS3)
    return wet_len


if _jit.KERNELS:     # fowt.geometry's helpers are compiled into these (numba's cache checks only this file)
    from fowt import geometry as _geometry

    _jit.flush_cache_when_callees_change((member_loads,), (_geometry,), "_members_kernel")


__all__ = ["member_loads", "pack_members"]
