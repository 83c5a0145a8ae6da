"""Compiled piecewise-extrapolation kernel (numba) for lines without fluid forces.

Measured first: the vectorised numpy march and Newton (:func:`fowt.mooring.line.solve_lines`) take about
0.75 ms for the 3-line OC3 system per warm-started solve, dominated by numpy call overhead on small
(3 lines x 50 segments) arrays. The same arithmetic in one compiled loop takes a few microseconds, so the
coupled loop's per-step solve uses this kernel, and the numpy path with current or ``FOWT_KERNELS=0``
(:mod:`fowt._jit`). Both evaluate identical formulas; ``tests/mooring`` checks they agree.
"""

from __future__ import annotations

import math

import numpy as np

from fowt import _jit
from fowt._jit import kernel
from fowt.geometry import euler_rotation


def _march(H, V, L, w, EA, cb, n):
    dl = L / n
    ls = V / w
    if ls < 0.0:
        ls = 0.0
    if ls > L:
        ls = L
    xs = 0.0
    zs = 0.0
    for i in range(n):
        sa = i * dl
        seg = ls - sa
        if seg <= 0.0:
            break
        if seg > dl:
            seg = dl
        vm = V - w * (sa + 0.5 * seg)
        tm = math.sqrt(H * H + vm * vm)
        ds = seg * (1.0 + tm / EA)
        xs += ds * H / tm
        zs += ds * vm / tm
    lb = L - ls
    fric = cb * w
    if fric * lb <= H:
        stretch = (H * lb - 0.5 * fric * lb * lb) / EA
    else:
        stretch = H * H / (2.0 * fric) / EA
    return xs + lb + stretch, zs, lb


def _solve(X, Z, L, w, EA, cb, n, H, V, tol, max_iter, out):
    """Newton on (H, V) for each line in place; out[:, 0] = iterations (or -1), out[:, 1] = laid length."""
    m = X.shape[0]
    for j in range(m):
        h, v = H[j], V[j]
        ok = -1
        for it in range(1, max_iter + 1):
            x0, z0, lb = _march(h, v, L[j], w[j], EA[j], cb[j], n)
            rx, rz = x0 - X[j], z0 - Z[j]
            if abs(rx) < tol * L[j] and abs(rz) < tol * L[j]:
                ok = it
                out[j, 1] = lb
                break
            dh = 1e-7 * max(h, 1.0)
            dv = 1e-7 * max(abs(v), 1.0)
            x1, z1, _ = _march(h + dh, v, L[j], w[j], EA[j], cb[j], n)
            x2, z2, _ = _march(h, v + dv, L[j], w[j], EA[j], cb[j], n)
            a = (x1 - x0) / dh
            c = (z1 - z0) / dh
            b = (x2 - x0) / dv
            d = (z2 - z0) / dv
            det = a * d - b * c
            if det == 0.0 or not math.isfinite(det):
                break
            sh = -(d * rx - b * rz) / det
            sv = -(-c * rx + a * rz) / det
            lim = 1.0
            for _ in range(30):
                if h + lim * sh > 0.0 and v + lim * sv > 0.0:
                    break
                lim *= 0.5
            h += lim * sh
            v += lim * sv
        H[j], V[j] = h, v
        out[j, 0] = ok


def _system(q, fair_b, anchors, L, w, EA, cb, n, H, V, tol, max_iter, force, out, geo):
    """Whole system at pose q: fairleads p + R r_f, spans, line solve, 6-vector force about the reference point.
    geo[:, 0:3] = fairlead (earth), geo[:, 3:6] = line force on the body at the fairlead."""
    R = np.empty((3, 3))
    euler_rotation(q[3], q[4], q[5], R)
    m = fair_b.shape[0]
    X = np.empty(m)
    Z = np.empty(m)
    arm = np.empty((m, 3))
    eh = np.zeros((m, 2))
    for j in range(m):
        for k in range(3):
            arm[j, k] = R[k, 0] * fair_b[j, 0] + R[k, 1] * fair_b[j, 1] + R[k, 2] * fair_b[j, 2]
            geo[j, k] = q[k] + arm[j, k]
        dx = anchors[j, 0] - geo[j, 0]
        dy = anchors[j, 1] - geo[j, 1]
        X[j] = math.sqrt(dx * dx + dy * dy)
        Z[j] = geo[j, 2] - anchors[j, 2]
        if X[j] > 0.0:
            eh[j, 0] = dx / X[j]
            eh[j, 1] = dy / X[j]
        if Z[j] <= 0.0:
            out[j, 0] = -2.0
            return
    _solve(X, Z, L, w, EA, cb, n, H, V, tol, max_iter, out)
    for k in range(6):
        force[k] = 0.0
    for j in range(m):
        fx, fy, fz = H[j] * eh[j, 0], H[j] * eh[j, 1], -V[j]
        geo[j, 3], geo[j, 4], geo[j, 5] = fx, fy, fz
        force[0] += fx
        force[1] += fy
        force[2] += fz
        force[3] += arm[j, 1] * fz - arm[j, 2] * fy
        force[4] += arm[j, 2] * fx - arm[j, 0] * fz
        force[5] += arm[j, 0] * fy - arm[j, 1] * fx


_march = kernel(_march)
_solve = kernel(_solve)
_system = kernel(_system)

if _jit.KERNELS:     # fowt.geometry's helpers are compiled into these (numba's cache checks only this file)
    from fowt import geometry as _geometry

    _jit.flush_cache_when_callees_change((_system,), (_geometry,), "_kernel")


def solve_still(X, Z, L, w, EA, cb, n, H, V, tol=1e-9, max_iter=50):
    """Compiled solve; returns (H, V, iterations per line (-1 = failed), laid length)."""
    H = np.array(H, dtype=float)
    V = np.array(V, dtype=float)
    out = np.zeros((X.shape[0], 2))
    _solve(np.ascontiguousarray(X, dtype=float), np.ascontiguousarray(Z, dtype=float), L, w, EA, cb, int(n), H, V,
           float(tol), int(max_iter), out)
    return H, V, out[:, 0].astype(int), out[:, 1]
