"""The flexible tower's assumed-mode model with the platform's motion at its base (issue 18, ``structure.tower:
flexible``; docs/architecture.md "The flexible tower").

Generalised coordinates y = (w_b, w'_b, q_1, q_2): the tower base's deflection and slope in the plane (the
platform's surge and pitch moved to the base, or sway and minus roll: :mod:`fowt.coupling.tower_modes`) and the
amplitudes of the two cantilevered modes phi_k(x) = sum_{i=2..6} c_ki x^i, x = (z - z_base) / L, phi_k(1) = 1
(ElastoDyn's TFA1, TFA2 or TSS1, TSS2). The tower deflects by

    u(z) = w_b + w'_b (z - z_base) + sum_k phi_k q_k,      psi(z) = (1, z - z_base, phi_1, phi_2)

and the rotor-nacelle assembly (:class:`fowt.struct.tower.TopBody`: mass M, CM at h above and x beside the top,
inertia J) moves rigidly with the top, its CM by (u_T + h theta, -x theta) with theta = u'(L). Kinetic energy
and the potential energy of the elastic bending and of gravity's axial load P(z) = g (M + int_z^top m) give
(ElastoDyn.f90 subroutine Coeff: MTFA, KTFA, KTFAGrav with FAStTunr = 1; Meirovitch, Fundamentals of
Vibrations, Sec. 8.5, Rayleigh-Ritz; the rigid base coordinates make the platform coupling terms of the design)

    M = int m psi psi^T dz + M (a a^T + x^2 r r^T) + J r r^T,   a = psi(L) + h r,  r = psi'(L) = (0, 1, s_1, s_2)
    K = int EI psi'' psi''^T dz - int P psi' psi'^T dz - M g h r r^T

and ElastoDyn's modal damping C_kl = zeta_l K_kl / (pi f_l) on the modes, f_l the mode's frequency without
gravity and top mass (ElastoDyn CTFA with FreqTFA(l, 1); TwrFADmp / TwrSSDmp in percent of critical).
With the platform reduced to the base (:func:`fowt.coupling.tower_modes.platform_at_tower_base`) the 4 x 4
system is the plane's part of the 10 x 10 mass matrix the coupled step integrates.

In the coupled step (:class:`TowerCoupling`) the modes ride on the platform's body axes: fore-aft along the body
x (w_b = v_x + omega_y z_b, w'_b = omega_y), side-side along the body y (w_b = v_y - omega_x z_b, w'_b =
-omega_x), so the plane models' base rows give the cross terms of the platform's body-axes mass matrix with the
modal accelerations, S_k = M[w_b, q_k] the mode's first moment and B_k = M[w'_b, q_k] its moment about the
base. The platform's rigid body already holds the tower and the RNA as rigid masses. Gravity in body axes
g_b = R^T (0, 0, -g) gives the modes S_k g_b (fore-aft: its x, side-side: its y) and the platform the moment
D x g_b of the first-moment shift D = (sum S_fa q_fa, sum S_ss q_ss, 0) -- together the stiffness K[w'_b, q_k]
= -g S_k of the plane model, and the mode's own P-delta stiffness is in K (ElastoDyn KTFAGrav). The rotor-nacelle
loads at the tower top and the tower drag points' forces give the generalised forces
(:func:`generalised_forces`, virtual work: Q_k = F_top . e p_k + M_top . e' s_k + sum_j f_j . e phi_k(x_j)).
Centrifugal and Coriolis terms of the modal motion in the rotating platform frame are left out (second order in
the small platform rates).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fowt import _jit
from fowt._jit import kernel
from fowt.geometry import euler_rotation_entries
from fowt.alm._kernel import TW_P, TW_PHI, TW_Q, TW_S
from fowt.struct._kernels import solve_dense
from fowt.errors import InputError

GRAVITY = 9.80665
#: the modes' order in the coupled step: fore-aft 1, 2 (ElastoDyn TFA1, TFA2), side-side 1, 2 (TSS1, TSS2)
N_MODES = 4
#: the constants block of the platform kernel (``TowerCoupling.block``): Mc (6 x 4) the cross terms with the
#: platform's body-axes accelerations, Mq, Kq, Cq (4 x 4) the modal mass, stiffness and damping, S (4) the modes'
#: first moments, B (4) their moments about the tower base
TB_MC, TB_MQ, TB_KQ, TB_CQ, TB_S, TB_B = 0, 24, 40, 56, 72, 76
TB_SIZE = 80


@dataclass(frozen=True)
class TowerPlaneModel:
    """The assumed-mode tower in one plane (module docstring): ``mass``, ``stiffness`` (4 x 4, in (w_b, w'_b,
    q_1, q_2)), ``damping`` (2 x 2, on the modes), the mode shapes' ``coefficients`` (2, 5) and the modes'
    tower-top deflection p_k = phi_k(1) (= 1) and slope s_k = phi_k'(1) / L (1/m)."""

    plane: str
    coefficients: np.ndarray
    mass: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    top_slope: np.ndarray

    def frequencies(self, base: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
        """Undamped natural frequencies (Hz, ascending): of the two modes on a clamped base (``base`` None), or
        of the four coordinates with the 2 x 2 (mass, stiffness) ``base`` of a platform under the base added."""
        from scipy.linalg import eigh

        if base is None:
            M, K = self.mass[2:, 2:], self.stiffness[2:, 2:]
        else:
            mb, kb = (np.asarray(a, dtype=float) for a in base)
            if mb.shape != (2, 2) or kb.shape != (2, 2):
                raise InputError("base", f"shapes {mb.shape}, {kb.shape}", "2 x 2 mass and stiffness in (w_b, w'_b)")
            M, K = self.mass.copy(), self.stiffness.copy()
            M[:2, :2] += mb
            K[:2, :2] += kb
        lam = eigh(K, M, eigvals_only=True)
        if lam[0] <= 0:
            raise InputError("tower", f"lowest eigenvalue {lam[0]:.4g}", "a stable tower on a stable base")
        return np.sqrt(lam) / (2.0 * np.pi)


def mode_coefficients(turbine, plane: str) -> np.ndarray:
    """(2, 5): the turbine's tower mode shapes in ``plane`` -- the deck's (``Tower.mode_shapes``) when it has
    them, else the polynomial fit of the clamped beam's first two modes with the RNA on top
    (:meth:`fowt.struct.tower.TowerBeam.mode_shape_polynomial`, as BModes and ElastoDyn's shape tools make
    them)."""
    from fowt.struct.tower import TowerBeam, rna_top_body

    shapes = getattr(turbine.tower, "mode_shapes", None)
    if shapes is not None and plane in shapes:
        return np.asarray(shapes[plane], dtype=float)
    beam = TowerBeam(turbine.tower, plane, n_elements=30, top=rna_top_body(turbine, plane))
    return np.stack([beam.mode_shape_polynomial(1), beam.mode_shape_polynomial(2)])


def tower_plane_model(turbine, plane: str = "fa", *, coefficients=None, g: float = GRAVITY,
                      n: int = 401) -> TowerPlaneModel:
    """The model of the module docstring for ``turbine`` in ``plane`` ("fa" or "ss"), its RNA from
    :func:`fowt.struct.tower.rna_top_body`, integrated by the trapezoid rule on ``n`` stations."""
    from fowt.struct.tower import polynomial_mode_shapes, rna_top_body

    if plane not in ("fa", "ss"):
        raise InputError("plane", plane, "'fa' (fore-aft) or 'ss' (side-side)")
    c = mode_coefficients(turbine, plane) if coefficients is None else np.asarray(coefficients, dtype=float)
    if c.shape != (2, 5) or not np.isfinite(c).all():
        raise InputError("coefficients", c.shape, "(2, 5) finite coefficients of x^2 .. x^6 for two modes")
    tower = turbine.tower
    z, phi, d1, d2 = polynomial_mode_shapes(tower, c, n)
    top = rna_top_body(turbine, plane)
    z0 = tower.base_elevation
    one, zero = np.ones_like(z), np.zeros_like(z)
    psi = np.vstack([one, z - z0, phi])
    dpsi = np.vstack([zero, one, d1])
    d2psi = np.vstack([zero, zero, d2])
    m = np.interp(z, tower.elevation, tower.mass)
    ei = np.interp(z, tower.elevation, tower.ei_fa if plane == "fa" else tower.ei_ss)
    w = np.full(z.size, z[1] - z[0])
    w[0] = w[-1] = 0.5 * (z[1] - z[0])
    above = np.concatenate([np.cumsum((0.5 * (m[1:] + m[:-1]) * np.diff(z))[::-1])[::-1], [0.0]])
    P = g * (top.mass + above)
    r = dpsi[:, -1]
    a = psi[:, -1] + top.cm_height * r
    M = np.einsum("z,kz,lz->kl", w * m, psi, psi) + top.mass * (np.outer(a, a) + top.cm_offset ** 2 * np.outer(r, r))
    M = M + top.inertia * np.outer(r, r)
    Ke = np.einsum("z,kz,lz->kl", w * ei, d2psi, d2psi)
    Kg = -np.einsum("z,kz,lz->kl", w * P, dpsi, dpsi) - top.mass * g * top.cm_height * np.outer(r, r)
    # ElastoDyn's damping: zeta_l K_kl / (pi f_l), f_l without gravity and top mass (FreqTFA(l, 1))
    m_tower = np.einsum("z,kz,lz->kl", w * m, phi, phi)
    f0 = np.sqrt(np.diag(Ke[2:, 2:]) / np.diag(m_tower)) / (2.0 * np.pi)
    zeta = tower.damping_ratio[0 if plane == "fa" else 1]
    C = zeta * Ke[2:, 2:] / (np.pi * f0[None, :])
    return TowerPlaneModel(plane, c, M, Ke + Kg, C, d1[:, -1].copy())


def _shape(c, x):
    """phi(x) = sum_{i=2..6} c_i x^i of one mode's five coefficients."""
    return sum(ci * x ** i for i, ci in zip(range(2, 7), c))


@dataclass(frozen=True)
class TowerCoupling:
    """The flexible tower of the coupled step (module docstring): the two planes' models, the tower actuator
    points' elevations ``z_points`` (body z), and from them the constants of the platform kernel
    (:attr:`block`) and the kinematics vector layout of :data:`fowt.alm._kernel.TW_ON` ... (:meth:`tw_vector`)."""

    fa: TowerPlaneModel
    ss: TowerPlaneModel
    z_base: float
    length: float
    z_points: np.ndarray

    @classmethod
    def build(cls, turbine, z_points) -> "TowerCoupling":
        tower = turbine.tower
        zb = float(tower.base_elevation)
        return cls(tower_plane_model(turbine, "fa"), tower_plane_model(turbine, "ss"), zb,
                   float(tower.top_elevation) - zb, np.asarray(z_points, dtype=float).copy())

    @property
    def first_moments(self) -> np.ndarray:
        """S_k (kg m / unit q): the base shear per unit modal acceleration, fa1, fa2, ss1, ss2."""
        return np.concatenate([self.fa.mass[0, 2:], self.ss.mass[0, 2:]])

    @property
    def base_moments(self) -> np.ndarray:
        """B_k (kg m^2 / unit q): the base bending moment per unit modal acceleration (in the mode's plane)."""
        return np.concatenate([self.fa.mass[1, 2:], self.ss.mass[1, 2:]])

    @property
    def block(self) -> np.ndarray:
        """The platform kernel's constants (TB_* layout)."""
        zb = self.z_base
        mc = np.zeros((6, N_MODES))
        fa, ss = self.fa.mass, self.ss.mass
        mc[0, :2] = fa[0, 2:]
        mc[4, :2] = zb * fa[0, 2:] + fa[1, 2:]
        mc[1, 2:] = ss[0, 2:]
        mc[3, 2:] = -(zb * ss[0, 2:] + ss[1, 2:])
        mq, kq, cq = (np.zeros((N_MODES, N_MODES)) for _ in range(3))
        for o, m in ((0, self.fa), (2, self.ss)):
            mq[o:o + 2, o:o + 2] = m.mass[2:, 2:]
            kq[o:o + 2, o:o + 2] = m.stiffness[2:, 2:]
            cq[o:o + 2, o:o + 2] = m.damping
        return np.concatenate([mc.ravel(), mq.ravel(), kq.ravel(), cq.ravel(), self.first_moments,
                               self.base_moments])

    def tw_vector(self) -> np.ndarray:
        """The kinematics vector (fowt.alm._kernel TW_* layout) with the modal state zero: on, q (4), q' (4), the
        tower-top deflection p_k = phi_k(1) and slope s_k = phi_k'(1) / L, the shapes at the tower points."""
        from fowt.alm import _kernel as K

        x = np.clip((self.z_points - self.z_base) / self.length, 0.0, 1.0)
        c = np.vstack([self.fa.coefficients, self.ss.coefficients])
        phi = np.stack([_shape(ck, x) for ck in c], axis=1)
        tw = np.zeros(K.TW_PHI + N_MODES * x.size)
        tw[K.TW_ON] = 1.0
        tw[K.TW_P:K.TW_P + N_MODES] = c.sum(axis=1)
        tw[K.TW_S:K.TW_S + N_MODES] = np.concatenate([self.fa.top_slope, self.ss.top_slope])
        tw[K.TW_PHI:] = phi.ravel()
        return tw


def generalised_forces(tw, pose, top, pos, force, n_rn, hs, ks, shaft, w, Q):
    """Q (4): the modes' generalised forces from the actuator points' forces at t_n (virtual work, module
    docstring): the rotor-nacelle points' (the first ``n_rn``) force and moment about the (deflected) tower top
    ``top``, less the spinning parts' angular-momentum rate ks e_s + w x (hs e_s) (w: the RNA's angular velocity,
    :func:`rna_angular_velocity`; as the platform's load), and
    the tower points' forces at their shapes; projected on the platform's body axes (pose). tw: the kinematics
    vector (fowt.alm._kernel TW_* layout)."""
    # the first two columns of R = Rz Ry Rx (body x and y in earth axes)
    r = euler_rotation_entries(pose[3], pose[4], pose[5])
    ex0, ex1, ex2 = r[0], r[3], r[6]
    ey0, ey1, ey2 = r[1], r[4], r[7]
    f0 = f1 = f2 = 0.0
    m0 = m1 = m2 = 0.0
    for i in range(4):
        Q[i] = 0.0
    for j in range(pos.shape[0]):
        g0, g1, g2 = force[j, 0], force[j, 1], force[j, 2]
        if j < n_rn:
            x0, x1, x2 = pos[j, 0] - top[0], pos[j, 1] - top[1], pos[j, 2] - top[2]
            f0 += g0
            f1 += g1
            f2 += g2
            m0 += x1 * g2 - x2 * g1
            m1 += x2 * g0 - x0 * g2
            m2 += x0 * g1 - x1 * g0
        else:
            o = TW_PHI + 4 * (j - n_rn)
            fx = ex0 * g0 + ex1 * g1 + ex2 * g2
            fy = ey0 * g0 + ey1 * g1 + ey2 * g2
            Q[0] += tw[o] * fx
            Q[1] += tw[o + 1] * fx
            Q[2] += tw[o + 2] * fy
            Q[3] += tw[o + 3] * fy
    h0, h1, h2 = hs * shaft[0], hs * shaft[1], hs * shaft[2]
    m0 -= ks * shaft[0] + (w[1] * h2 - w[2] * h1)
    m1 -= ks * shaft[1] + (w[2] * h0 - w[0] * h2)
    m2 -= ks * shaft[2] + (w[0] * h1 - w[1] * h0)
    fx = ex0 * f0 + ex1 * f1 + ex2 * f2
    fy = ey0 * f0 + ey1 * f1 + ey2 * f2
    mx = ex0 * m0 + ex1 * m1 + ex2 * m2
    my = ey0 * m0 + ey1 * m1 + ey2 * m2
    # fa: translation along x and rotation about y; ss: along y and rotation about -x
    Q[0] += tw[TW_P] * fx + tw[TW_S] * my
    Q[1] += tw[TW_P + 1] * fx + tw[TW_S + 1] * my
    Q[2] += tw[TW_P + 2] * fy - tw[TW_S + 2] * mx
    Q[3] += tw[TW_P + 3] * fy - tw[TW_S + 3] * mx


def rna_angular_velocity(tw, pose, w, out):
    """out (3): the rotor-nacelle assembly's angular velocity (earth axes), the platform's ``w`` plus the tower
    top's rotation rate R (-sum s_k q'_ss, sum s_k q'_fa, 0) (the kinematics' w_t): the rate its spinning parts'
    angular momentum turns at (the gyroscopic moment -w x H on the top and through the tower on the platform)."""
    r = euler_rotation_entries(pose[3], pose[4], pose[5])
    da_y = tw[TW_S] * tw[TW_Q + 4] + tw[TW_S + 1] * tw[TW_Q + 5]
    da_x = -(tw[TW_S + 2] * tw[TW_Q + 6] + tw[TW_S + 3] * tw[TW_Q + 7])
    out[0] = w[0] + (r[0] * da_x + r[1] * da_y)
    out[1] = w[1] + (r[3] * da_x + r[4] * da_y)
    out[2] = w[2] + (r[6] * da_x + r[7] * da_y)


def fixed_tower_step(tc, tw, Q, dt):
    """The tower's modes on a fixed base over one step (``platform: fixed``): M q'' + C q' + K q = Q with Q held,
    classical RK4 on (q, q') in place in tw[TW_Q:TW_Q + 8] (the vertical tower on a fixed base has no gravity
    coupling; its P-delta is in K). Returns False when the new state is not finite."""
    n = N_MODES
    M = np.empty((n, n))
    for k in range(n):
        for l in range(n):
            M[k, l] = tc[TB_MQ + n * k + l]
    y = np.empty(2 * n)
    for i in range(2 * n):
        y[i] = tw[TW_Q + i]
    ks = np.empty((4, 2 * n))
    ys = y.copy()
    b = np.empty(n)
    acc = np.empty(n)
    for stage in range(4):
        for k in range(n):
            s_ = Q[k]
            for l in range(n):
                s_ -= tc[TB_KQ + n * k + l] * ys[l] + tc[TB_CQ + n * k + l] * ys[n + l]
            b[k] = s_
        solve_dense(M, b, acc)
        for k in range(n):
            ks[stage, k] = ys[n + k]
            ks[stage, n + k] = acc[k]
        h = dt if stage == 2 else 0.5 * dt
        if stage < 3:
            for i in range(2 * n):
                ys[i] = y[i] + h * ks[stage, i]
    ok = True
    for i in range(2 * n):
        v = y[i] + dt / 6.0 * (ks[0, i] + 2.0 * ks[1, i] + 2.0 * ks[2, i] + ks[3, i])
        tw[TW_Q + i] = v
        if not math.isfinite(v):
            ok = False
    return ok


def static_modal_state(tw, block, pose, top, pos, force, n_rn, hs, shaft, g: float) -> np.ndarray:
    """The modal state (4,) of the tower's static deflection under the loads at start-up: K q = Q + S g_b, the
    modes' stiffness (with gravity's P-delta) against their generalised forces (:func:`generalised_forces` of
    the actuator points' ``force`` at ``pos``, the first ``n_rn`` the rotor and nacelle's, spin angular momentum
    ``hs`` along ``shaft``) and the weight's component across the tilted tower (gravity in body axes: -g R^T e_z).
    tw: the tower's kinematics vector, block: its constants (TB_*)."""
    Q = np.zeros(4)
    pose = np.asarray(pose, dtype=float)
    generalised_forces(tw, pose, top, pos, force, n_rn, hs, 0.0, shaft, np.zeros(3), Q)
    r, pt = float(pose[3]), float(pose[4])
    gx, gy = g * math.sin(pt), -g * math.cos(pt) * math.sin(r)
    S = block[TB_S:TB_S + 4]
    Q = Q + S * np.array([gx, gx, gy, gy])
    return np.linalg.solve(block[TB_KQ:TB_KQ + 16].reshape(4, 4), Q)


def deflection_weight_moment(block, modal_state, pose, g: float) -> np.ndarray:
    """The 6-vector (earth axes, about the reference point) of the weight's moment of the tower's deflection at
    ``pose``: D x (0, 0, -g), D = R (sum S_fa q_fa, sum S_ss q_ss, 0) the first-moment shift (the term the
    compiled platform step adds in body axes)."""
    from fowt.geometry import rotation_matrix

    S, q = block[TB_S:TB_S + 4], np.asarray(modal_state)[:4]
    d = rotation_matrix(*np.asarray(pose, dtype=float)[3:]) @ np.array([S[:2] @ q[:2], S[2:] @ q[2:], 0.0])
    out = np.zeros(6)
    out[3:] = np.cross(d, [0.0, 0.0, -g])
    return out


class FixedBaseTower:
    """The flexible tower of a turbine on a fixed base (``platform: fixed``, ``structure.tower: flexible``): the
    four modes alone (:func:`fixed_tower_step`), their state in the kinematics vector the rotor reads in place,
    ``state()`` / ``load_state()`` for checkpoints."""

    def __init__(self, turbine, tower_points):
        from fowt._jit import refuse_without_kernels

        refuse_without_kernels("structure.tower", "flexible", "structure.tower: rigid")
        self.tower = TowerCoupling.build(turbine, tower_points)
        self.block = self.tower.block
        self._tw = self.tower.tw_vector()

    @property
    def tower_vector(self) -> np.ndarray:
        """The kinematics vector (fowt.alm._kernel TW_* layout: on, q, q', shapes)."""
        return self._tw

    @property
    def modal_state(self) -> np.ndarray:
        """(q (4), q' (4)) (a view)."""
        from fowt.alm._kernel import TW_Q

        return self._tw[TW_Q:TW_Q + 2 * N_MODES]

    def set_modal_state(self, q, qd=None) -> None:
        v = self.modal_state
        v[:N_MODES] = np.asarray(q, dtype=float)
        v[N_MODES:] = 0.0 if qd is None else np.asarray(qd, dtype=float)

    def velocity(self) -> np.ndarray:
        """The base's velocity (fixed: zero)."""
        return np.zeros(6)

    def advance(self, Q, dt: float, t: float = 0.0) -> None:
        """One step under the held generalised forces ``Q`` (4); DivergenceError when the state is not finite."""
        if not fixed_tower_step(self.block, self._tw, np.asarray(Q, dtype=float), float(dt)):
            from fowt.errors import DivergenceError

            raise DivergenceError(f"flexible tower diverged in the step from t = {t:.4f} s (modal state "
                                  f"{self.modal_state})")

    def state(self) -> dict:
        return {"tower_modes": self.modal_state.copy()}

    def load_state(self, s: dict) -> None:
        self.modal_state[:] = np.asarray(s["tower_modes"], dtype=float)


generalised_forces = kernel(generalised_forces)
rna_angular_velocity = kernel(rna_angular_velocity)
fixed_tower_step = kernel(fixed_tower_step)

if _jit.KERNELS:     # fowt.geometry's helpers are compiled into these (numba's cache checks only this file)
    from fowt import geometry as _geometry

    _jit.flush_cache_when_callees_change((generalised_forces, rna_angular_velocity), (_geometry,), "flexible_tower")

__all__ = ["FixedBaseTower", "N_MODES", "TowerCoupling", "deflection_weight_moment", "fixed_tower_step",
           "static_modal_state", "rna_angular_velocity", "TowerPlaneModel", "generalised_forces", "mode_coefficients",
           "tower_plane_model"]
