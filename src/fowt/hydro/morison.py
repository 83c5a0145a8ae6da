"""Morison strip theory on an axisymmetric hull with relative motion, plus the platform's additional loads.

The hull (body z axis, keel to top) is cut into strips. For a pose q = (x, y, z, roll, pitch, yaw) of the body
reference point, body velocity (translational velocity of the reference point and angular velocity, both in
earth axes) and time t, each strip's wetted part (below the instantaneous incident-wave surface) gets
(Morison et al. 1950; relative-motion form, e.g. Faltinsen 1990 ch. 7, as in HydroDyn's strip theory):

* fluid inertia  (1 + Ca) rho V a_n                     (Froude-Krylov + diffraction, normal components)
* drag           1/2 rho Cd D l |u_n - v_n| (u_n - v_n)  (normal components of the relative velocity)
* axial pressure p_dyn dA along the axis (keel disc and taper), axial diffraction Ca_ax rho V_ax a_ax and
  axial drag 1/2 rho Cd_ax A_keel |u_a - v_a| (u_a - v_a) at the keel

with V = strip volume, a_n, u_n the incident-wave acceleration and velocity normal to the hull axis and v the
body velocity at the strip. The structure's added mass, Ca rho V on the normal directions of every wetted strip
and Ca_ax rho V_ax axially at the keel, is *not* applied as a force: :meth:`MorisonHull.added_mass` returns it
as a 6 x 6 matrix about the reference point so the rigid body keeps it on the mass side (stable explicit
coupling). Loads are 6-vectors (force, moment about the reference point at its current position), earth axes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fowt.errors import InputError
from fowt.geometry import cross as _cross
from fowt.geometry import rotation_matrix
from fowt.geometry import skew as _skew


def point_mass_matrix(M: np.ndarray, r: np.ndarray) -> np.ndarray:
    """6 x 6 matrices about the reference point of 3 x 3 translational masses M (..., 3, 3) acting at arms
    r (..., 3): [[M, -M S(r)], [S(r) M, -S(r) M S(r)]], summed over the leading axes."""
    S = _skew(r)
    A = np.zeros((6, 6))
    A[:3, :3] = M.sum(0) if M.ndim == 3 else M
    MS = M @ S
    A[:3, 3:] = -MS.sum(0) if M.ndim == 3 else -MS
    SM = S @ M
    A[3:, :3] = SM.sum(0) if M.ndim == 3 else SM
    A[3:, 3:] = -(SM @ S).sum(0) if M.ndim == 3 else -(SM @ S)
    return A


@dataclass(frozen=True)
class MorisonLoads:
    """Morison result at one instant: ``force`` 6-vector (N, N m) about the reference point, earth axes,
    ``added_mass`` 6 x 6 (kg, kg m, kg m^2) about the reference point, earth axes, and the wetted hull length."""

    force: np.ndarray
    added_mass: np.ndarray
    wetted_length: float


class MorisonHull:
    """Strip model of an axisymmetric hull (:class:`fowt.cases.platform.Platform`).

    ``strip_length``: target strip length (m); station boundaries are kept so the taper is exact.
    ``waves``: any object with ``kinematics(points, t)`` and ``elevation(x, y, t)`` like
    :class:`fowt.hydro.waves.Waves` (None = still water).
    ``inertia=False``: drag only -- no fluid inertia, axial pressure nor added mass (HydroDyn's hybrid model:
    potential flow for inertia, radiation, excitation; :mod:`fowt.hydro.potential`); ``drag=False``: no drag.
    """

    def __init__(self, platform, waves=None, *, strip_length: float = 1.0, inertia: bool = True,
                 drag: bool = True):
        if not strip_length > 0:
            raise InputError("strip_length", strip_length, "> 0 (m)")
        self.platform = platform
        self.waves = waves
        self.rho = platform.rho
        z = np.asarray(platform.hull_z, dtype=float)
        edges = [z[0]]
        for a, b in zip(z[:-1], z[1:]):
            n = max(int(np.ceil((b - a) / strip_length - 1e-9)), 1)
            edges.extend(list(a + (b - a) * np.arange(1, n + 1) / n))
        e = np.array(edges)
        self.z_lo, self.z_hi = e[:-1], e[1:]
        self.length = self.z_hi - self.z_lo
        d_lo, d_hi = platform.diameter_at(self.z_lo + 1e-12), platform.diameter_at(self.z_hi - 1e-12)
        self.diameter = 0.5 * (d_lo + d_hi)
        self.volume = np.pi / 12.0 * self.length * (d_lo ** 2 + d_lo * d_hi + d_hi ** 2)   # frustum
        self.d_area = np.pi / 4.0 * (d_hi ** 2 - d_lo ** 2)   # axial area change over the strip (taper)
        self.keel_z = float(z[0])
        self.keel_radius = 0.5 * float(platform.hull_diameter[0])
        self.keel_area = np.pi * self.keel_radius ** 2
        self.keel_volume = 2.0 / 3.0 * np.pi * self.keel_radius ** 3
        self.cd, self.ca = float(platform.cd), float(platform.ca)
        #: 1.0 (Morison) or 0.0 (drag only): factor on the Froude-Krylov parts (the 1 of 1 + Ca, p dA)
        self.froude_krylov = 1.0 if inertia else 0.0
        if waves is None:
            self._eta_bound = 0.0
        else:
            # linear amplitudes plus a generous second-order allowance (k a^2 per component, Stokes crest);
            # a wave object without amplitudes gets no bound (every strip asks for the elevation)
            amp = getattr(waves, "amplitude", None)
            k = getattr(waves, "k", None)
            bound = np.inf
            if amp is not None and k is not None:
                amp, k = np.asarray(amp, dtype=float), np.asarray(k, dtype=float)
                bound = float(np.sum(amp) + 3.0 * np.sum(k * amp * amp) + 1e-6)
            self._eta_bound = bound if np.isfinite(bound) else np.inf
        self.cd_axial, self.ca_axial = float(platform.cd_axial), float(platform.ca_axial)
        if not inertia:
            self.ca = self.ca_axial = 0.0
        if not drag:
            self.cd = self.cd_axial = 0.0

    # -- geometry at a pose --------------------------------------------------------------------------------
    def _wet(self, q: np.ndarray, t: float):
        R = rotation_matrix(q[3], q[4], q[5])
        e3 = R[:, 2]
        lo = q[:3] + np.outer(self.z_lo, e3)
        hi = q[:3] + np.outer(self.z_hi, e3)
        mid = 0.5 * (lo + hi)
        eta = np.zeros(len(mid))
        if self.waves is not None:
            # only strips that can reach the surface need the elevation: |eta| <= sum of amplitudes (+ 2nd order)
            bound = self._eta_bound
            near = (np.maximum(lo[:, 2], hi[:, 2]) >= -bound) & (np.minimum(lo[:, 2], hi[:, 2]) <= bound)
            if near.any():
                eta[near] = self.waves.elevation(mid[near, 0], mid[near, 1], t)
            eta[~near] = np.where(np.maximum(lo[~near, 2], hi[~near, 2]) < -bound, np.inf, -np.inf)
        dz = hi[:, 2] - lo[:, 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            frac = np.where(np.abs(dz) > 1e-12, (eta - lo[:, 2]) / dz, (eta >= lo[:, 2]).astype(float))
        frac = np.clip(np.nan_to_num(frac, nan=0.0, posinf=1.0, neginf=0.0), 0.0, 1.0)
        centre = lo + (0.5 * frac * self.length)[:, None] * e3
        return R, e3, frac, centre, eta

    def added_mass(self, pose, t: float = 0.0) -> np.ndarray:
        """Added-mass matrix (6 x 6, earth axes, about the reference point) of the wetted hull at ``pose``."""
        q = np.asarray(pose, dtype=float)
        R, e3, frac, centre, _ = self._wet(q, t)
        return self._added_mass(q, e3, frac, centre)

    def _added_mass(self, q, e3, frac, centre):
        P = np.eye(3) - np.outer(e3, e3)
        m = self.ca * self.rho * self.volume * frac
        arms = centre - q[:3]
        keep = m > 0
        A = point_mass_matrix(m[keep, None, None] * P, arms[keep]) if keep.any() else np.zeros((6, 6))
        if frac[0] > 0 and self.ca_axial > 0:
            keel = q[:3] + self.keel_z * e3
            A += point_mass_matrix(self.ca_axial * self.rho * self.keel_volume * np.outer(e3, e3), keel - q[:3])
        return A

    def loads(self, pose, velocity, t: float = 0.0, *, with_added_mass: bool = True) -> MorisonLoads:
        """Wave excitation (inertia + axial pressure) and drag on the wetted hull at ``pose`` moving with
        ``velocity`` = (reference-point velocity, angular velocity), earth axes; plus the added-mass matrix."""
        q = np.asarray(pose, dtype=float)
        nu = np.asarray(velocity, dtype=float)
        if q.shape != (6,) or nu.shape != (6,):
            raise InputError("pose/velocity", (q.shape, nu.shape), "two 6-vectors")
        R, e3, frac, centre, eta = self._wet(q, t)
        wet = frac > 0
        arms = centre - q[:3]
        vb = nu[:3] + _cross(nu[3:], arms)
        keel = q[:3] + self.keel_z * e3
        u = np.zeros_like(centre)
        a = np.zeros_like(centre)
        p = np.zeros(len(centre))
        uk, ak, pk = np.zeros(3), np.zeros(3), 0.0
        if self.waves is not None and wet.any():
            kin = self.waves.kinematics(np.vstack([centre[wet], keel[None, :]]), t)
            u[wet], a[wet], p[wet] = kin.velocity[:-1], kin.acceleration[:-1], kin.pressure[:-1]
            uk, ak, pk = kin.velocity[-1], kin.acceleration[-1], float(kin.pressure[-1])
        P = np.eye(3) - np.outer(e3, e3)
        rel_n = (u - vb) @ P
        a_n = a @ P
        L = self.length * frac
        f = (self.froude_krylov + self.ca) * self.rho * (self.volume * frac)[:, None] * a_n
        f += 0.5 * self.rho * self.cd * (self.diameter * L)[:, None] * np.linalg.norm(rel_n, axis=1)[:, None] * rel_n
        # axial dynamic pressure on the taper (area change inside each wetted strip, at its centre)
        f += ((p * self.d_area * wet) * self.froude_krylov)[:, None] * e3
        f[~wet] = 0.0
        F = f.sum(0)
        M = _cross(arms, f).sum(0)
        if wet[0]:
            vk = nu[:3] + _cross(nu[3:], keel - q[:3])
            w_rel = float((uk - vk) @ e3)
            fk = (pk * self.keel_area * self.froude_krylov + self.ca_axial * self.rho * self.keel_volume * float(ak @ e3)
                  + 0.5 * self.rho * self.cd_axial * self.keel_area * abs(w_rel) * w_rel) * e3
            F = F + fk
            M = M + _cross(keel - q[:3], fk)
        A = self._added_mass(q, e3, frac, centre) if with_added_mass else None
        return MorisonLoads(force=np.concatenate([F, M]), added_mass=A, wetted_length=float(L.sum()))


    # -- compiled path ----------------------------------------------------------------------------------------
    #: an irregular sea's kinematics come from the interpolated grid of fowt.hydro._kernel.pack_grid (error bound
    #: grid_error_bound, docs/platform.md); False: every component summed at every strip (the reference)
    kinematics_grid = True

    def compiled_arrays(self):
        """Packed arrays (comp, ws, strips, hp) of :mod:`fowt.hydro._kernel`, or None when the waves are not a
        :class:`fowt.hydro.waves.Waves` (or ``FOWT_KERNELS=0``): then only the numpy :meth:`loads` applies."""
        from fowt import _jit
        from fowt.hydro import _kernel
        from fowt.hydro.waves import Waves

        if not _jit.KERNELS or not (self.waves is None or isinstance(self.waves, Waves)):
            return None
        cached = getattr(self, "_packed", None)
        if cached is None:
            comp, ws = _kernel.pack_waves(self.waves, grid=self.kinematics_grid)
            strips, hp = _kernel.pack_hull(self)
            cached = self._packed = (comp, ws, strips, hp)
        return cached

    def fast_loads(self, pose, velocity, t: float = 0.0, *, with_added_mass: bool = True) -> MorisonLoads:
        """:meth:`loads` evaluated by the compiled kernel (:func:`fowt.hydro._kernel.morison_loads`; same formulas,
        agreement to round-off is tested); falls back to :meth:`loads` when there is no compiled path."""
        packed = self.compiled_arrays()
        if packed is None:
            return self.loads(pose, velocity, t, with_added_mass=with_added_mass)
        from fowt.hydro import _kernel

        q = np.ascontiguousarray(pose, dtype=float)
        nu = np.ascontiguousarray(velocity, dtype=float)
        if q.shape != (6,) or nu.shape != (6,):
            raise InputError("pose/velocity", (q.shape, nu.shape), "two 6-vectors")
        force = np.empty(6)
        A = np.empty((6, 6))
        wl = _kernel.morison_loads(*packed, q, nu, float(t), force, A, bool(with_added_mass))
        return MorisonLoads(force=force, added_mass=A if with_added_mass else None, wetted_length=float(wl))


def additional_load(platform, pose, velocity) -> np.ndarray:
    """The platform's additional loads about the reference point (HydroDyn AddF0 - AddCLin q - AddBLin q_dot):
    constant force, linear stiffness (e.g. OC3's yaw spring) and linear damping on (translation, rotation)."""
    q = np.asarray(pose, dtype=float)
    nu = np.asarray(velocity, dtype=float)
    return platform.additional_force - platform.additional_stiffness @ q - platform.additional_damping @ nu
