"""Geometry shared by every physics package (the floor below them, like :mod:`fowt.errors`).

Platform attitude: roll, pitch, yaw Euler angles (rad), body to earth R = Rz(yaw) Ry(pitch) Rx(roll)
(Fossen 2011, *Handbook of Marine Craft Hydrodynamics and Motion Control*, eq. 2.18), so that
x_earth = x_ref + R x_body.

The rotation is written once, in :func:`euler_rotation_entries`: a :func:`fowt._jit.helper`, so numpy code
calls it as plain Python and the compiled kernels (fowt.alm, fowt.hydro, fowt.mooring, fowt.struct,
fowt.coupling, fowt.reduced) compile it into their own code, the same arithmetic in the same order everywhere.
A kernel module that calls it lists this module in its ``fowt._jit.flush_cache_when_callees_change`` call.
"""

from __future__ import annotations

import math

import numpy as np

from fowt._jit import helper


@helper
def euler_rotation_entries(roll, pitch, yaw):
    """The nine entries of R = Rz(yaw) Ry(pitch) Rx(roll) row by row, (R00, R01, ..., R22) (Fossen 2011
    eq. 2.18); for kernels that need only some of them, with no array to fill."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return (cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,
            sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,
            -sp, cp * sr, cp * cr)


@helper
def euler_rotation(roll, pitch, yaw, R):
    """R (3, 3) <- Rz(yaw) Ry(pitch) Rx(roll) in place (:func:`euler_rotation_entries`)."""
    (R[0, 0], R[0, 1], R[0, 2],
     R[1, 0], R[1, 1], R[1, 2],
     R[2, 0], R[2, 1], R[2, 2]) = euler_rotation_entries(roll, pitch, yaw)


def rotation_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Body-to-earth rotation R = Rz(yaw) Ry(pitch) Rx(roll) (Fossen 2011 eq. 2.18), a new (3, 3) array."""
    R = np.empty((3, 3))
    euler_rotation(roll, pitch, yaw, R)
    return R


def cross(a, b) -> np.ndarray:
    """a x b over the last axis of (..., 3) arrays (np.cross is slow on small arrays)."""
    a = np.asarray(a)
    b = np.asarray(b)
    if a.ndim == 1 and b.ndim == 1:       # two 3-vectors: the same products, without the stacking
        return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
                     a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


def skew(r) -> np.ndarray:
    """Cross-product matrices S(r) with S(r) b = r x b, for r of shape (..., 3): shape (..., 3, 3)."""
    r = np.asarray(r)
    S = np.zeros(r.shape[:-1] + (3, 3))
    S[..., 0, 1], S[..., 0, 2] = -r[..., 2], r[..., 1]
    S[..., 1, 0], S[..., 1, 2] = r[..., 2], -r[..., 0]
    S[..., 2, 0], S[..., 2, 1] = -r[..., 1], r[..., 0]
    return S
