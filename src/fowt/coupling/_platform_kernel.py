"""One compiled call per coupling step for the platform slot (numba): hydro loads, rigid-body RK4, mooring.

Composes the packages' own compiled kernels -- :func:`fowt.hydro._kernel.morison_loads` (Stokes / Airy wave
kinematics at the strip points, Morison strips, added mass), :func:`fowt.struct._kernels.rigid_rk4` (the
6-DoF Newton-Euler RK4 step) and :func:`fowt.mooring._kernel._system` (warm-started quasi-static lines) -- with
gravity, linear hydrostatics and the additional linear loads, in the order and with the formulas of
:meth:`fowt.coupling.platform_slot.FloatingPlatform.advance` (its numpy path stays the reference;
``tests/coupling/test_coupling_platform_kernel.py``). Why compiled: measured, the numpy slot costs ~1.8 ms per
step of numpy call overhead on small arrays; the compiled step is a few microseconds.

Note on numba's on-disk cache: a cached caller is not recompiled when a callee in another module changes;
after editing one of the composed kernels, clear ``__pycache__`` (users never edit them).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from fowt.hydro._kernel import morison_loads
from fowt.mooring._kernel import _system
from fowt.struct._kernels import rigid_rk4

#: info slots
I_STATUS, I_PITCH, I_TIME = 0, 1, 2
OK, SINGULAR, DIVERGED, MOORING_FALLBACK, OVERSTRETCH = 0, 1, 2, 3, 4


@njit(cache=True)
def platform_step(x, t, dt, substeps, aero, comp, ws, strips, hp, mats, vecs, mass, g, rg, Io, spin,
                  fair_b, anchors, L, w, EA, cb, n_seg, tol, max_strain, H, V, moor_force, tension, x_new,
                  vel, info):  # pragma: no cover - compiled
    """Advance the platform state x (12) from t by dt under the held loads at (t, x): gravity + linear
    hydrostatics + Morison + additional + moor_force (held from the previous solve) + aero; RK4 in
    ``substeps`` sub-steps with the Morison added mass; then the mooring at the new pose (if L.size > 0).

    mats (4, 6, 6): rigid mass matrix (+ body added mass), hydrostatic restoring, additional stiffness,
    additional damping; vecs (2, 6): hydrostatic F0, additional constant force. Writes x_new, the earth-axes
    velocity vel (6), and on a mooring success H, V (warm start, in place), moor_force, tension. info:
    [status, pitch at a singular stage, body time after the sub-steps (info[2] in: body time)]."""
    # -- loads at (t, x) --------------------------------------------------------------------------------------
    q = x[:6].copy()
    R = np.empty((3, 3))
    cr, sr = math.cos(q[3]), math.sin(q[3])
    cp, sp = math.cos(q[4]), math.sin(q[4])
    cy, sy = math.cos(q[5]), math.sin(q[5])
    R[0, 0], R[0, 1], R[0, 2] = cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr
    R[1, 0], R[1, 1], R[1, 2] = sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr
    R[2, 0], R[2, 1], R[2, 2] = -sp, cp * sr, cp * cr
    nu = np.empty(6)
    for i in range(3):
        nu[i] = R[i, 0] * x[6] + R[i, 1] * x[7] + R[i, 2] * x[8]
        nu[3 + i] = R[i, 0] * x[9] + R[i, 1] * x[10] + R[i, 2] * x[11]
    fm = np.empty(6)
    A = np.empty((6, 6))
    morison_loads(comp, ws, strips, hp, q, nu, t, fm, A, True)
    load = np.empty(6)
    # gravity m g through the centre of mass
    fzg = -mass * g
    rcx = R[0, 0] * rg[0] + R[0, 1] * rg[1] + R[0, 2] * rg[2]
    rcy = R[1, 0] * rg[0] + R[1, 1] * rg[1] + R[1, 2] * rg[2]
    grav = (0.0, 0.0, fzg, rcy * fzg, -rcx * fzg, 0.0)
    for i in range(6):
        hs = vecs[0, i]
        ad = vecs[1, i]
        for j in range(6):
            hs -= mats[1, i, j] * q[j]
            ad -= mats[2, i, j] * q[j]
        for j in range(6):
            ad -= mats[3, i, j] * nu[j]
        load[i] = (((grav[i] + hs) + fm[i]) + ad + moor_force[i]) + aero[i]
    # -- rigid body --------------------------------------------------------------------------------------------
    h = dt / substeps
    xa = x.copy()
    tb = info[I_TIME]
    for _ in range(substeps):
        st = rigid_rk4(xa, load, A, mats[0], mass, rg, Io, spin, h, x_new)
        if st != 0:
            info[I_STATUS] = st
            info[I_TIME] = tb
            return
        tb = tb + h
        for i in range(12):
            xa[i] = x_new[i]
    info[I_TIME] = tb
    info[I_STATUS] = OK
    q1 = x_new[:6].copy()
    cr, sr = math.cos(q1[3]), math.sin(q1[3])
    cp, sp = math.cos(q1[4]), math.sin(q1[4])
    cy, sy = math.cos(q1[5]), math.sin(q1[5])
    R[0, 0], R[0, 1], R[0, 2] = cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr
    R[1, 0], R[1, 1], R[1, 2] = sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr
    R[2, 0], R[2, 1], R[2, 2] = -sp, cp * sr, cp * cr
    for i in range(3):
        vel[i] = R[i, 0] * x_new[6] + R[i, 1] * x_new[7] + R[i, 2] * x_new[8]
        vel[3 + i] = R[i, 0] * x_new[9] + R[i, 1] * x_new[10] + R[i, 2] * x_new[11]
    # -- mooring at the new pose -------------------------------------------------------------------------------
    m = L.shape[0]
    if m == 0:
        return
    for j in range(m):
        d2 = 0.0
        for k in range(3):
            p = q1[k] + R[k, 0] * fair_b[j, 0] + R[k, 1] * fair_b[j, 1] + R[k, 2] * fair_b[j, 2]
            d2 += (p - anchors[j, k]) ** 2
        if math.sqrt(d2) > L[j] * (1.0 + max_strain):
            info[I_STATUS] = OVERSTRETCH
            return
    Hw = H.copy()
    Vw = V.copy()
    f = np.empty(6)
    out = np.zeros((m, 2))
    geo = np.empty((m, 6))
    _system(q1, fair_b, anchors, L, w, EA, cb, n_seg, Hw, Vw, tol, 50, f, out, geo)
    for j in range(m):
        if out[j, 0] < 0.0:
            info[I_STATUS] = MOORING_FALLBACK
            return
    for j in range(m):
        H[j] = Hw[j]
        V[j] = Vw[j]
        tension[j] = math.hypot(Hw[j], Vw[j])
    for k in range(6):
        moor_force[k] = f[k]
