"""Time integration of all blades of a rotor: Newmark average acceleration on the Euler-Bernoulli blade beams.

:class:`RotorBlades` advances every blade of the rotor by one coupling step in one call, from point loads at
the actuator points (mapped onto the nodes by the transpose of the shape-function interpolation: consistent,
virtual-work equivalent), and returns what the actuator line needs (deflection, slope, torsion and their
rates at the actuator points) and the root loads. Signs and DOFs are those of :mod:`fowt.struct.beam`,
ElastoDyn's coned blade frame as in :mod:`fowt.alm.line`: flap along x_c (out of the rotor plane, positive
downwind); edge along y_c (in the rotor plane, positive *against* the rotation); torsion positive towards
feather. Root loads carry ElastoDyn's signs (RootFxc, RootFyc, RootMxc, RootMyc; torsion = -RootMzc).
Blade loads, deflections and rates are in the rotating blade frame (the beam is linear; inertial loads of
the rotating frame other than the centrifugal stiffening and in-plane softening - Coriolis, hub and platform
accelerations - are not modelled here: pass them as loads).

All blades share one model and one factorised operating point (rotor speed Omega, mean pitch), so one
factorised effective matrix serves every blade: the blades are the columns of one right-hand side.
Individual pitch enters through the explicit per-blade stiffness difference (below).

Newmark average acceleration (gamma = 1/2, beta = 1/4; Newmark 1959, ASCE J. Eng. Mech. 85(3); Chopra 2012,
*Dynamics of Structures*, Table 5.4.2) is unconditionally stable and adds no numerical damping. The effective
matrix K + 2/dt C + 4/dt^2 M is factorised once per (dt, Omega, pitch). While Omega and pitch stay within
``rotor_speed_tolerance`` / ``pitch_tolerance`` of the factorised values the small stiffness difference
K(Omega, pitch) - K(Omega_f, pitch_f) (and the gravity tension) is applied explicitly from the previous
displacement; beyond them the matrix is refactorised.

Damping is Rayleigh, C = a0 M + a1 K_ref, with K_ref the stiffness at the reference operating point (the one
the rotor was built at) and a0, a1 placing the structure's damping ratios at the first two natural
frequencies there (:func:`fowt.struct.beam.rayleigh_coefficients`). C is kept when Omega changes (material
damping does not spin up).
"""

from __future__ import annotations

from collections import namedtuple
from dataclasses import dataclass

import math

import numpy as np
import scipy.linalg as sla

from fowt import _jit
from fowt.errors import DivergenceError, InputError
from fowt.struct import _kernels
from fowt.struct.beam import _IP, _IV, _IW, _NDOF, BladeBeam, hermite_shape, reactions_from_root_dofs

GAMMA = 0.5
BETA = 0.25


@dataclass(frozen=True, eq=False)
class BladeResponse:
    """Result of one step for all blades. Arrays are (n_blades,) or (n_blades, n_points).

    tip_flap / tip_edge (m, along x_c / y_c), tip_torsion_deg (deg, towards feather); at the output points:
    flap, edge (m), flap_slope, edge_slope (-), torsion (rad) and their time rates (m/s, 1/s, rad/s); root
    loads on the hub: root_moment_oop / root_moment_ip (N m, out-of-plane / in-plane bending moments, positive
    when the blade is bent downwind / in the direction of rotation: RootMyc / RootMxc), root_shear_oop /
    root_shear_ip (N, along x_c / y_c), root_torsion (N m, towards feather).
    """

    time: float
    tip_flap: np.ndarray
    tip_edge: np.ndarray
    tip_torsion_deg: np.ndarray
    flap: np.ndarray
    flap_slope: np.ndarray
    edge: np.ndarray
    edge_slope: np.ndarray
    torsion: np.ndarray
    flap_rate: np.ndarray
    flap_slope_rate: np.ndarray
    edge_rate: np.ndarray
    edge_slope_rate: np.ndarray
    torsion_rate: np.ndarray
    root_moment_oop: np.ndarray
    root_moment_ip: np.ndarray
    root_shear_oop: np.ndarray
    root_shear_ip: np.ndarray
    root_torsion: np.ndarray


_OUT_FIELDS = (("flap", "flap", 0), ("flap_slope", "flap", 1), ("edge", "edge", 0), ("edge_slope", "edge", 1),
               ("torsion", "torsion", 0))


class _Points:
    """Cached interpolation at one set of actuator points (hub_radius + span, m)."""

    def __init__(self, beam: BladeBeam, radius: np.ndarray, field: str):
        radius = np.atleast_1d(np.asarray(radius, dtype=float))
        s = radius - beam.hub_radius
        tol = 1e-9 * max(1.0, beam.length)
        if radius.ndim != 1 or not np.isfinite(radius).all() or (s < -tol).any() or (s > beam.length + tol).any():
            raise InputError(field, radius, f"positions hub_radius + span within [{beam.hub_radius}, "
                             f"{beam.hub_radius + beam.length}] m (the blade)")
        self.key = radius.tobytes()
        self.n = len(radius)
        s = np.clip(s, 0.0, beam.length)
        # loads: columns (flap, edge, torsion) x points -> free DOFs and root DOFs
        p_all = [beam.interpolation(s, f, include_root=True).toarray() for f in ("flap", "edge", "torsion")]
        p_all = np.concatenate(p_all, axis=0)              # (3 n, n_dof_all)
        self.load_free = np.ascontiguousarray(p_all[:, _NDOF:].T)   # (n_free, 3 n)
        self.load_root = np.ascontiguousarray(p_all[:, :_NDOF].T)   # (5, 3 n)
        q = [beam.interpolation(s, f, d).toarray() for _, f, d in _OUT_FIELDS]
        self.out = np.ascontiguousarray(np.concatenate(q, axis=0))  # (5 n, n_free)
        # element-local form for the compiled kernel: full-DOF indices and shape values per point
        e = np.clip(np.searchsorted(beam.nodes, s, side="right") - 1, 0, beam.n_elements - 1)
        h = np.diff(beam.nodes)[e]
        xi = (s - beam.nodes[e]) / h
        self.idx = (_NDOF * e[:, None] + np.arange(10)[None, :]).astype(np.int64)
        h0, h1 = hermite_shape(xi, h, 0), hermite_shape(xi, h, 1)
        lin = np.stack([1 - xi, xi], -1)
        pv = np.zeros((3, self.n, 10))
        pv[0][:, _IW] = h0
        pv[1][:, _IV] = h0
        pv[2][:, _IP] = lin
        qv = np.zeros((5, self.n, 10))
        qv[0][:, _IW] = h0
        qv[1][:, _IW] = h1
        qv[2][:, _IV] = h0
        qv[3][:, _IV] = h1
        qv[4][:, _IP] = lin
        self.pval, self.qval = pv, qv


def _upper_band(a: np.ndarray, p: int) -> np.ndarray:
    """Upper band of a symmetric matrix in scipy's cholesky_banded layout: ab[p - k, j] = A[j - k, j]."""
    ab = np.zeros((p + 1, a.shape[0]))
    for k in range(p + 1):
        ab[p - k, k:] = np.diagonal(a, k)
    return ab


def _stacked_loads(n_blades: int, pts: _Points, flap, edge, torsion) -> np.ndarray:
    """(3 n_points, n_blades) stacked point loads (flap, edge, torsion rows; None rows zero)."""
    nb, n = n_blades, pts.n
    out = np.zeros((3 * n, nb))
    for i, (name, f) in enumerate((("flap", flap), ("edge", edge), ("torsion", torsion))):
        if f is None:
            continue
        f = np.asarray(f, dtype=float)
        if f.shape != (nb, n):
            raise InputError(name, f.shape, f"point loads of shape (n_blades, n_points) = ({nb}, {n})")
        out[i * n:(i + 1) * n] = f.T
    return out


def _response(time: float, n_blades: int, outp: _Points, u, v, r) -> BladeResponse:
    """The response of state (u, v) (n_free, n_blades) at the output points, with root DOF loads ``r``."""
    n = outp.n
    y = (outp.out @ np.concatenate([u, v], axis=1)).T    # (2 nb, 5 n)
    nb = n_blades
    disp, rate = y[:nb], y[nb:]
    vals = {}
    for i, (name, _, _) in enumerate(_OUT_FIELDS):
        vals[name] = disp[:, i * n:(i + 1) * n]
        vals[name + "_rate"] = rate[:, i * n:(i + 1) * n]
    tip = u[-_NDOF:]
    reac = reactions_from_root_dofs(r)
    return BladeResponse(time=time, tip_flap=tip[0].copy(), tip_edge=tip[2].copy(),
                         tip_torsion_deg=np.rad2deg(tip[4]), **vals,
                         root_moment_oop=reac["moment_oop"], root_moment_ip=reac["moment_ip"],
                         root_shear_oop=reac["shear_oop"], root_shear_ip=reac["shear_ip"],
                         root_torsion=reac["torsion"])


def _damping_coefficients(beam: BladeBeam, damping, rotor_speed: float, pitch: float):
    """Rayleigh coefficients (a0, a1) and the two frequencies they were placed at (None unless 'rayleigh')
    of ``damping``: 'rayleigh', None (no damping) or a pair (a0, a1)."""
    if damping == "rayleigh":
        a0, a1, f1, f2 = beam.rayleigh(rotor_speed, pitch)
        return a0, a1, (f1, f2)
    if damping is None:
        return 0.0, 0.0, None
    try:
        a0, a1 = (float(x) for x in damping)
    except (TypeError, ValueError):
        raise InputError("damping", damping, "'rayleigh', None or a pair (a0, a1)") from None
    return a0, a1, None


def _root_operators(beam: BladeBeam, a0: float, a1: float, rotor_speed: float, pitch: float):
    """The root rows (clamped DOFs x free DOFs) of the full matrices, the root damping rows and the compiled
    kernel's stack of their first-node blocks: (dict by name, C_root, (7, 5, 5))."""
    f = beam._full
    root = {k: f[k][:_NDOF, _NDOF:].toarray() for k in ("mass", "k0", "kc", "ks", "kcf", "kgr")}
    root_C = a0 * root["mass"] + a1 * (
        root["k0"] + np.cos(2 * pitch) * root["kc"] + np.sin(2 * pitch) * root["ks"]
        + rotor_speed ** 2 * root["kcf"])
    rs = np.zeros((8, _NDOF, _NDOF))
    for i, key in enumerate(("mass", None, "k0", "kc", "ks", "kcf", "kgr")):
        if key is not None:
            rs[i] = root[key][:, :_NDOF]
    rs[1] = root_C[:, :_NDOF]
    return root, root_C, np.ascontiguousarray(rs[:7])


def _gravity_operators(beam: BladeBeam) -> tuple[np.ndarray, np.ndarray]:
    """Free-DOF loads and root loads of unit gravitational accelerations along x_c and y_c (columns)."""
    grav_free = np.stack([beam.gravity_loads(1.0, 0.0), beam.gravity_loads(0.0, 1.0)], axis=1)
    r = np.zeros((_NDOF * beam.n_nodes, 2))
    r[0::_NDOF, 0] = 1.0
    r[2::_NDOF, 1] = 1.0
    return grav_free, np.asarray(beam._full["mass"][:_NDOF, :] @ r)


def _premultiplied(keff_inv: np.ndarray, M: np.ndarray, C: np.ndarray, stiffness_parts, coef):
    """The numpy backend's operators pre-multiplied by Keff^-1: the Newmark history matrix
    [c0 M + c1 C, c2 M + c4 C, c3 M + c5 C] (rhs = F + that @ [u; v; a]) and each stiffness part (Kw, Kc, Ks, Kg)."""
    c0, c1, c2, c3, c4, c5 = coef
    b = np.concatenate([c0 * M + c1 * C, c2 * M + c4 * C, c3 * M + c5 * C], axis=1)
    return (keff_inv @ b,) + tuple(keff_inv @ k for k in stiffness_parts)


class RotorBlades:
    """All blades of a rotor as Euler-Bernoulli beams, advanced together (Newmark average acceleration).

    Parameters
    ----------
    beam: the blade model (:class:`~fowt.struct.beam.BladeBeam`).
    n_blades: number of blades.
    rotor_speed, pitch: reference operating point (rad/s, rad) for damping and the first factorisation.
    damping: "rayleigh" (the structure's ratios at the first two modes, see the module docstring), or a pair
        (a0, a1), or None for no damping.
    rotor_speed_tolerance: relative change of Omega^2 tolerated before refactorising (explicit correction
        below); pitch_tolerance (rad) likewise for the pitch.
    backend: "numba" (compiled banded kernel, :mod:`fowt.struct._kernels`), "numpy" (dense products with the
        pre-computed inverse of the effective matrix) or "auto" (numba unless ``FOWT_KERNELS=0``, :mod:`fowt._jit`).
    """

    def __init__(self, beam: BladeBeam, n_blades: int = 3, *, rotor_speed: float = 0.0, pitch: float = 0.0,
                 damping="rayleigh", rotor_speed_tolerance: float = 0.02, pitch_tolerance: float = np.deg2rad(1.0),
                 backend: str = "auto"):
        if not isinstance(beam, BladeBeam):
            raise InputError("beam", type(beam).__name__, "a fowt.struct.beam.BladeBeam")
        if int(n_blades) != n_blades or n_blades < 1:
            raise InputError("n_blades", n_blades, "a positive integer")
        for name, val in (("rotor_speed", rotor_speed), ("pitch", pitch)):
            if not np.isfinite(val):
                raise InputError(name, val, "a finite number (rad/s, rad)")
        if backend not in ("auto", "numba", "numpy"):
            raise InputError("backend", backend, "'auto', 'numba' or 'numpy'")
        if backend == "numba":
            _jit.refuse_without_kernels("backend", backend, "backend='numpy'")
        self.backend = "numba" if backend == "auto" and _jit.KERNELS else (
            "numpy" if backend == "auto" else backend)
        self.beam = beam
        self.n_blades = int(n_blades)
        self.rotor_speed_tolerance = float(rotor_speed_tolerance)
        self.pitch_tolerance = float(pitch_tolerance)
        self.reference = (float(rotor_speed), float(pitch))
        a0, a1, self.damping_frequencies = _damping_coefficients(beam, damping, rotor_speed, pitch)
        self.rayleigh = (float(a0), float(a1))
        self._M = beam.mass.toarray()
        self._K_ref = beam.stiffness(rotor_speed, pitch).toarray()
        self._C = a0 * self._M + a1 * self._K_ref
        self._K0 = beam._free("k0").toarray()
        self._Kc = beam._free("kc").toarray()
        self._Ks = beam._free("ks").toarray()
        self._Kw = beam.rotational_stiffness.toarray()
        self._Kg = beam.gravity_stiffness.toarray()
        self._root, self._root_C, self._root_small = _root_operators(beam, a0, a1, rotor_speed, pitch)
        self._zero_extra = np.zeros((beam.n_free, self.n_blades))
        self._zero_extra_root = np.zeros((_NDOF, self.n_blades))
        cf = beam.centrifugal_loads(1.0, include_root=True)
        self._cf_free, self._cf_root = cf[_NDOF:].copy(), cf[:_NDOF].copy()
        self._has_cf_load = bool(np.any(cf))
        # upper bands of [K0, Kc, Ks, Kw, C, M] for the compiled refactorisation (_kernels.effective_cholesky)
        p = 2 * _NDOF - 1
        self._kband = np.ascontiguousarray(np.stack([
            _upper_band(x, p) for x in (self._K0, self._Kc, self._Ks, self._Kw, self._C, self._M)]))
        self._csr_a = _kernels.csr_arrays([self._M, self._K_ref])
        self._csr_d = _kernels.csr_arrays([self._Kw, self._Kc, self._Ks, self._Kg])
        self._csr_d4 = _kernels.csr_pattern_values([self._Kw, self._Kc, self._Ks, self._Kg])
        self._grav_free, self._grav_root = _gravity_operators(beam)
        n = beam.n_free
        self.u = np.zeros((n, self.n_blades))
        self.v = np.zeros((n, self.n_blades))
        self.a = np.zeros((n, self.n_blades))
        self.time = 0.0
        self.rotor_speed = float(rotor_speed)
        self.pitch = np.full(self.n_blades, float(pitch))
        self._fact = None          # (dt, omega, pitch)
        self._points: dict[bytes, _Points] = {}
        self._zero_loads: dict[tuple, np.ndarray] = {}
        self.n_factorisations = 0

    @classmethod
    def from_turbine(cls, turbine, n_elements: int = 30, *, rotor_speed: float | None = None, pitch: float = 0.0,
                     **kwargs) -> "RotorBlades":
        """All blades of ``turbine`` (30 elements each by default) with the rotor's precone, damping placed at
        ``rotor_speed`` (default the rated rotor speed)."""
        omega = turbine.rated_rotor_speed if rotor_speed is None else rotor_speed
        return cls(BladeBeam.from_turbine(turbine, n_elements), turbine.geometry.n_blades, rotor_speed=omega,
                   pitch=pitch, **kwargs)

    # ------------------------------------------------------------------ operating point
    def stiffness(self, rotor_speed: float, pitch: float) -> np.ndarray:
        """Dense free-DOF stiffness at (Omega, pitch), without gravity."""
        return (self._K0 + np.cos(2 * pitch) * self._Kc + np.sin(2 * pitch) * self._Ks
                + rotor_speed ** 2 * self._Kw)

    def _factorise(self, dt: float, omega: float, pitch: float) -> None:
        c0 = 1.0 / (BETA * dt * dt)
        c1 = GAMMA / (BETA * dt)
        not_pd = InputError("rotor_speed", omega, "an operating point where the effective matrix is positive "
                            "definite (below in-plane divergence)")
        if self.backend == "numba":
            # the compiled band assembly and Cholesky, the same call the fused loop makes when it refactorises
            # inside a chunk (fowt.coupling._step_kernel), so both paths hold the same factor bit for bit
            cb = np.empty_like(self._kband[0])
            if not (math.isfinite(omega) and math.isfinite(pitch)) or not _kernels.effective_cholesky(
                    self._kband, float(omega), float(pitch), c0, c1, cb):
                raise not_pd
            self._chol_band = cb
            self._keff_coef = np.array([c0, c1])
        else:
            keff = self.stiffness(omega, pitch) + c1 * self._C + c0 * self._M
            try:
                cf = sla.cho_factor(keff, lower=False, check_finite=True)
            except (sla.LinAlgError, ValueError):
                raise not_pd from None
        c2 = 1.0 / (BETA * dt)
        c3 = 1.0 / (2 * BETA) - 1.0
        c4 = GAMMA / BETA - 1.0
        c5 = dt * (GAMMA / (2 * BETA) - 1.0)
        if self.backend == "numpy":
            # The effective matrix is small (5 N x 5 N) and shared by every blade: its inverse is computed
            # once from the Cholesky factor and a step is a few dense products (benchmarks/blade_step.py).
            self._keff_inv = sla.cho_solve(cf, np.eye(keff.shape[0]))
            self._kb, self._k_omega, self._k_c, self._k_s, self._k_g = _premultiplied(
                self._keff_inv, self._M, self._C, (self._Kw, self._Kc, self._Ks, self._Kg), (c0, c1, c2, c3, c4, c5))
        self._coef = (c0, c2, c3)
        p = 2 * _NDOF - 1
        a0, a1 = self.rayleigh
        # compiled path: rhs = M z1 + K_ref z2 (C = a0 M + a1 K_ref), z = zc . (u, v, a)
        self._zc = np.array([c0 + a0 * c1, c2 + a0 * c4, c3 + a0 * c5, a1 * c1, a1 * c4, a1 * c5])
        if self.backend != "numba":
            self._chol_band = np.ascontiguousarray(sla.cholesky_banded(_upper_band(keff, p), lower=False))
        self._newmark = np.array([c0, c2, c3, dt, GAMMA])
        self._fact = (float(dt), float(omega), float(pitch))
        self._points_kinv: dict[bytes, np.ndarray] = {}
        self.n_factorisations += 1

    def _adopt_factorisation(self, dt: float, omega: float, pitch: float, chol_band: np.ndarray,
                             count: int = 1) -> None:
        """Take a factorisation made elsewhere by :func:`fowt.struct._kernels.effective_cholesky` at the
        current dt (the fused loop refactorises inside its compiled chunk): the state :meth:`_factorise` leaves
        on the numba backend at (dt, omega, pitch); ``count`` factorisations are counted."""
        if self.backend != "numba" or self._fact is None or self._fact[0] != dt:
            raise InputError("dt", dt, "the dt of the current factorisation, on the numba backend")
        self._chol_band = chol_band
        self._fact = (float(dt), float(omega), float(pitch))
        self._points_kinv = {}
        self.n_factorisations += int(count)

    def _factorisation_serves(self, dt: float, omega: float, pitch) -> bool:
        """Whether the current factorisation serves a step of ``dt`` at rotor speed ``omega`` and ``pitch``
        (collective float or per blade): the same dt, Omega^2 within ``rotor_speed_tolerance`` and the pitch
        within ``pitch_tolerance`` of the factorised point (the compiled fused chunk checks the same)."""
        f = self._fact
        if f is None or f[0] != dt:
            return False
        w2f = f[1] * f[1]              # products, as the compiled fused step forms them (no pow: same rounding)
        if abs(omega * omega - w2f) > self.rotor_speed_tolerance * max(w2f, 1e-12):
            return False
        dev = abs(pitch - f[2]) if isinstance(pitch, float) else float(np.max(np.abs(pitch - f[2])))
        return dev <= self.pitch_tolerance

    def _ensure_factorised(self, dt: float, omega: float, pitch: float) -> None:
        if self._factorisation_serves(dt, omega, pitch):
            return
        p = np.asarray(pitch, dtype=float)
        self._factorise(dt, omega, float(p.flat[0]) if np.all(p == p.flat[0]) else float(np.mean(p)))

    def _pitch_array(self, pitch) -> np.ndarray:
        """Collective (scalar) or individual (n_blades,) pitch as an (n_blades,) array."""
        p = np.asarray(pitch, dtype=float)
        if p.ndim == 0:
            return np.full(self.n_blades, float(p))
        if p.shape != (self.n_blades,) or not np.isfinite(p).all():
            raise InputError("pitch", p, f"a finite collective pitch or {self.n_blades} blade pitches (rad)")
        return p.copy()

    def points(self, radius: np.ndarray, field: str = "radius") -> _Points:
        key = np.ascontiguousarray(np.atleast_1d(np.asarray(radius, dtype=float))).tobytes()
        pts = self._points.get(key)
        if pts is None:
            pts = _Points(self.beam, radius, field)
            if len(self._points) > 8:
                self._points.clear()
            self._points[key] = pts
        return pts

    # ------------------------------------------------------------------ stepping
    def _load_arrays(self, pts: _Points, flap, edge, torsion):
        """The three (n_blades, n_points) contiguous load arrays (zeros for None)."""
        shape = (self.n_blades, pts.n)
        zero = self._zero_loads.get(shape)
        if zero is None:
            zero = self._zero_loads.setdefault(shape, np.zeros(shape))
        out = []
        for name, f in (("flap", flap), ("edge", edge), ("torsion", torsion)):
            if f is None:
                out.append(zero)
                continue
            f = np.ascontiguousarray(f, dtype=float)
            if f.shape != shape:
                raise InputError(name, f.shape, f"point loads of shape (n_blades, n_points) = {shape}")
            out.append(f)
        return out

    def advance(self, dt: float, flap=None, edge=None, torsion=None, *, radius, output_radius=None,
                rotor_speed: float | None = None, pitch: float | None = None, gravity=None) -> BladeResponse:
        """Advance all blades from t to t + dt under point loads applied at t + dt.

        flap / edge: (n_blades, n_points) point forces (N) along x_c (out of plane, downwind) / y_c (in plane,
        against the rotation: a driving aerodynamic force is negative); torsion: point moments (N m, towards
        feather) about the pitch axis; radius: (n_points,) their distances from the rotor apex along the pitch
        axis, hub_radius + span (m): the radius from the rotor axis without precone; with precone divide that
        radius by cos(precone). output_radius: where to report the deformation (default ``radius``).
        rotor_speed (rad/s), pitch (rad, collective or (n_blades,) individual): operating point at t + dt
        (default unchanged); the factorisation is at the mean pitch, each blade's difference explicit.
        gravity: optional (n_blades, 3) gravitational acceleration in each blade's coned frame (x_c, y_c, z_c
        outward; m/s^2): adds the blade weight and the axial-tension stiffness.
        """
        dt = float(dt)
        if not (np.isfinite(dt) and dt > 0):
            raise InputError("dt", dt, "a positive time step (s)")
        omega = self.rotor_speed if rotor_speed is None else float(rotor_speed)
        pit = self.pitch if pitch is None else self._pitch_array(pitch)
        if not (np.isfinite(omega) and np.isfinite(pit).all()):
            raise InputError("rotor_speed/pitch", (omega, pit), "finite values (rad/s, rad)")
        self._ensure_factorised(dt, omega, pit)
        pts = self.points(radius)
        outp = pts if output_radius is None else self.points(output_radius, "output_radius")
        fact = self._fact
        g = self._gravity(gravity)
        if self.backend == "numba":
            return self._advance_numba(dt, pts, outp, *self._load_arrays(pts, flap, edge, torsion), omega, pit, g)
        loads = _stacked_loads(self.n_blades, pts, flap, edge, torsion)
        u, v, a = self.u, self.v, self.a
        x = np.concatenate([u, v, a], axis=0)
        f_free = pts.load_free @ loads
        if self._has_cf_load:
            f_free = f_free + (omega * omega) * self._cf_free[:, None]
        g_ax = None
        if g is not None:
            f_free = f_free + self._grav_free @ g[:, :2].T
            g_ax = g[:, 2]
        u1 = self._keff_inv @ f_free + self._kb @ x
        dw2 = omega ** 2 - fact[1] ** 2
        if dw2:
            u1 -= dw2 * (self._k_omega @ u)
        if np.any(pit != fact[2]):
            u1 -= (self._k_c @ u) * (np.cos(2 * pit) - np.cos(2 * fact[2]))[None, :]
            u1 -= (self._k_s @ u) * (np.sin(2 * pit) - np.sin(2 * fact[2]))[None, :]
        if g_ax is not None and g_ax.any():
            u1 -= (self._k_g @ u) * g_ax[None, :]
        c0, c2, c3 = self._coef
        a1 = c0 * (u1 - u) - c2 * v - c3 * a
        v1 = v + dt * ((1.0 - GAMMA) * a + GAMMA * a1)
        if not np.isfinite(u1).all():
            raise DivergenceError(f"blade deflection is not finite at t = {self.time + dt:.6g} s")
        self.u, self.v, self.a = u1, v1, a1
        self.time += dt
        self.rotor_speed, self.pitch = omega, pit
        r = self._root_dof_loads(u1, v1, a1, omega, pit, pts.load_root @ loads, g)
        return _response(self.time, self.n_blades, outp, u1, v1, r)

    def _gravity(self, gravity) -> np.ndarray | None:
        """The (n_blades, 3) gravitational accelerations as an array (None stays None); an InputError otherwise."""
        if gravity is None:
            return None
        g = np.asarray(gravity, dtype=float)
        if g.shape != (self.n_blades, 3) or not np.isfinite(g).all():
            raise InputError("gravity", g.shape, f"finite accelerations of shape ({self.n_blades}, 3)")
        return g

    def _root_dof_loads(self, u, v, a, omega, pit, point_root, g) -> np.ndarray:
        """The loads on the clamped root DOFs from the full equilibrium of state (u, v, a) at (omega, pitch)
        under the point loads' root part ``point_root``, the centrifugal load and gravity ``g`` (or None)."""
        rt = self._root
        r = ((rt["k0"] + omega ** 2 * rt["kcf"]) @ u + (rt["kc"] @ u) * np.cos(2 * pit)[None, :]
             + (rt["ks"] @ u) * np.sin(2 * pit)[None, :] + rt["mass"] @ a + self._root_C @ v
             - point_root)
        if self._has_cf_load:
            r -= (omega * omega) * self._cf_root[:, None]
        if g is not None:
            r -= self._grav_root @ g[:, :2].T
            r += (rt["kgr"] @ u) * g[:, 2][None, :]
        return r

    def _advance_numba(self, dt, pts: _Points, outp: _Points, flap, edge, torsion, omega, pit, g
                       ) -> BladeResponse:
        nb = self.n_blades
        fact = self._fact
        c2p, s2p = np.cos(2 * pit), np.sin(2 * pit)
        dcoef = np.empty((nb, 4))
        dcoef[:, 0] = omega * omega - fact[1] * fact[1]
        dcoef[:, 1] = c2p - math.cos(2 * fact[2])
        dcoef[:, 2] = s2p - math.sin(2 * fact[2])
        rcoef = np.empty((nb, 4))
        rcoef[:, 0], rcoef[:, 1], rcoef[:, 2] = c2p, s2p, omega * omega
        if g is None:
            dcoef[:, 3] = 0.0
            rcoef[:, 3] = 0.0
            extra, extra_root = self._zero_extra, self._zero_extra_root
        else:
            dcoef[:, 3] = g[:, 2]
            rcoef[:, 3] = g[:, 2]
            extra = np.ascontiguousarray(self._grav_free @ g[:, :2].T)
            extra_root = np.ascontiguousarray(self._grav_root @ g[:, :2].T)
        if self._has_cf_load:
            w2 = omega * omega
            extra = extra + w2 * self._cf_free[:, None]
            extra_root = extra_root + w2 * self._cf_root[:, None]
        buf = np.empty((3,) + self.u.shape)
        u1, v1, a1 = buf[0], buf[1], buf[2]
        out = np.empty((nb, 2, 5, outp.n))
        react = np.empty((_NDOF, nb))
        ok = _kernels.advance_kernel(
            self.u, self.v, self.a, flap, edge, torsion, pts.idx, pts.pval, *self._csr_a, *self._csr_d, dcoef,
            self._zc, self._chol_band, self._newmark, outp.idx, outp.qval, self._root_small, rcoef, extra,
            extra_root, out, u1, v1, a1, react)
        if not ok:
            raise DivergenceError(f"blade deflection is not finite at t = {self.time + dt:.6g} s")
        self.u, self.v, self.a = u1, v1, a1
        self.time += dt
        self.rotor_speed, self.pitch = omega, pit
        return BladeResponse(
            self.time, u1[-5].copy(), u1[-3].copy(), u1[-1] * (180.0 / math.pi),
            out[:, 0, 0], out[:, 0, 1], out[:, 0, 2], out[:, 0, 3], out[:, 0, 4],
            out[:, 1, 0], out[:, 1, 1], out[:, 1, 2], out[:, 1, 3], out[:, 1, 4],
            react[1], -react[3], react[0], react[2], react[4])

    # ------------------------------------------------------------------ lean stepping (coupled loop)
    def stepper(self, radius, output_radius=None) -> "BladeStepper":
        """A :class:`BladeStepper` for point loads at fixed ``radius`` (validated once here): the coupled
        loop's per-step call, one compiled kernel call per step (numba backend; else plain :meth:`advance`)."""
        return BladeStepper(self, radius, output_radius)

    def _pack_step(self, pts: _Points, outp: _Points):
        """Float and int blobs and the dims of :func:`fowt.struct._kernels.blades_step` at the current
        factorisation."""
        fl = [pts.pval, self._csr_a[2], self._csr_d4[2], self._zc, self._chol_band, self._newmark, outp.qval,
              self._root_small, self._cf_free, self._cf_root, self._grav_free, self._grav_root]
        it = [pts.idx, self._csr_a[0], self._csr_a[1], self._csr_d4[0], self._csr_d4[1], outp.idx]
        fb = np.ascontiguousarray(np.concatenate([np.ravel(np.asarray(x, dtype=float)) for x in fl]))
        ib = np.ascontiguousarray(np.concatenate([np.ravel(np.asarray(x, dtype=np.int64)) for x in it]))
        dims = np.array([self.beam.n_free, self.n_blades, pts.n, outp.n, self._csr_a[2].size, self._csr_d4[1].size,
                         self._chol_band.shape[0] - 1, int(self._has_cf_load), 0], dtype=np.int64)
        return fb, ib, dims

    def root_reactions(self, flap=None, edge=None, torsion=None, *, radius, gravity=None) -> dict[str, np.ndarray]:
        """The root loads on the hub (:func:`fowt.struct.beam.reactions_from_root_dofs`: moment_oop, moment_ip,
        ...) of the present state (u, v, a at the present rotor speed and pitch) under these point loads and
        ``gravity`` ((n_blades, 3) in the coned frames): the equilibrium of the clamped DOFs that
        :meth:`advance` evaluates after each step, here for a state no step has produced (the start)."""
        pts = self.points(radius)
        loads = _stacked_loads(self.n_blades, pts, flap, edge, torsion)
        g = self._gravity(gravity)
        return reactions_from_root_dofs(self._root_dof_loads(self.u, self.v, self.a, self.rotor_speed, self.pitch,
                                                             pts.load_root @ loads, g))

    def set_static(self, flap=None, edge=None, torsion=None, *, radius, rotor_speed: float | None = None,
                   pitch: float | None = None) -> None:
        """Start from static equilibrium under these point loads and the precone's centrifugal body load
        (velocities and accelerations zero; no gravity)."""
        omega = self.rotor_speed if rotor_speed is None else float(rotor_speed)
        pit = self.pitch if pitch is None else self._pitch_array(pitch)
        pts = self.points(radius)
        f = pts.load_free @ _stacked_loads(self.n_blades, pts, flap, edge, torsion) + (omega * omega) * self._cf_free[:, None]
        self.u = np.stack([sla.solve(self.stiffness(omega, p), f[:, b], assume_a="sym")
                           for b, p in enumerate(pit)], axis=1)
        self.v = np.zeros_like(self.u)
        self.a = np.zeros_like(self.u)
        self.rotor_speed, self.pitch = omega, pit

    # ------------------------------------------------------------------ checkpoints
    def state(self) -> dict[str, np.ndarray]:
        """Displacements, velocities, accelerations (n_free, n_blades), time and the operating point, including
        the factorised one (a restart refactorises there and continues bit for bit)."""
        f = self._fact if self._fact is not None else (np.nan, np.nan, np.nan)
        return {"u": self.u.copy(), "v": self.v.copy(), "a": self.a.copy(), "time": np.array(self.time),
                "rotor_speed": np.array(self.rotor_speed), "pitch": self.pitch.copy(),
                "factorised": np.array(f, dtype=float)}

    def load_state(self, state: dict) -> None:
        shape = (self.beam.n_free, self.n_blades)
        for key in ("u", "v", "a"):
            if key not in state:
                raise InputError(f"state[{key!r}]", "missing", "a state from RotorBlades.state()")
            if np.shape(state[key]) != shape:
                raise InputError(f"state[{key!r}]", np.shape(state[key]), f"an array of shape {shape}")
        self.u = np.array(state["u"], dtype=float)
        self.v = np.array(state["v"], dtype=float)
        self.a = np.array(state["a"], dtype=float)
        self.time = float(state["time"])
        self.rotor_speed = float(state["rotor_speed"])
        self.pitch = np.broadcast_to(np.asarray(state["pitch"], dtype=float), (self.n_blades,)).copy()
        f = np.asarray(state.get("factorised", [np.nan] * 3), dtype=float)
        if np.isfinite(f).all():
            self._factorise(float(f[0]), float(f[1]), float(f[2]))
        else:
            self._fact = None


#: the elastic blades' arrays as one record for a fused coupled step (fowt.coupling._step_kernel): the stepper's
#: packed matrices, index and dims (:meth:`BladeStepper` packing, fowt.struct._kernels.blades_step), the Newmark
#: state u, v, a (n_dof, B), the scalars (rotor speed, factorised speed and pitch), the blades' pitch (B), the
#: step's outputs (out (B, 2, 5, n): displacements and rates at the points; uva (3, n_dof, B): the new state;
#: reactions (5, B)) and the banded stiffness terms of the in-place refactorisation
BladeArrays = namedtuple("BladeArrays", ("packed", "index", "dims", "u", "v", "a", "scalars", "pitch", "out", "uva",
                                         "reactions", "k_band", "k_coef"))


def blade_arrays_off() -> BladeArrays:
    """The record of a coupled step without elastic blades (placeholders of the kernel's types)."""
    z1, z2 = np.zeros(1), np.zeros((1, 1))
    return BladeArrays(z1, np.zeros(1, dtype=np.int64), np.zeros(9, dtype=np.int64), z2, z2, z2, z1, z1,
                       np.zeros((1, 2, 5, 1)), np.zeros((3, 1, 1)), z2, np.zeros((6, 1, 1)), np.zeros(2))


class BladeStepper:
    """Per-step advance of :class:`RotorBlades` at fixed load points (``RotorBlades.stepper``): the same step as
    :meth:`RotorBlades.advance` (Newmark average acceleration, explicit stiffness differences, weight and
    centrifugal loads, root reactions) with the radius validated once and, on the numba backend, every
    constant packed into two arrays so a step is one compiled call (:func:`fowt.struct._kernels.blades_step`).
    Refactorises like :meth:`RotorBlades.advance` when Omega or the pitch leave the tolerances."""

    def __init__(self, model: RotorBlades, radius, output_radius=None):
        self.model = model
        self.radius = np.ascontiguousarray(np.atleast_1d(np.asarray(radius, dtype=float)))
        self.output_radius = None if output_radius is None else np.ascontiguousarray(output_radius, dtype=float)
        self.pts = model.points(self.radius)
        self.outp = self.pts if output_radius is None else model.points(self.output_radius, "output_radius")
        self.shape = (model.n_blades, self.pts.n)
        self._packed_for = None
        self._zero_g = np.zeros((model.n_blades, 3))
        self._scal = np.empty(3)
        self._pit, self._pit_value = None, None

    def advance(self, dt: float, flap, edge, torsion, *, rotor_speed: float, pitch, gravity=None) -> BladeResponse:
        """As :meth:`RotorBlades.advance` (all three load arrays (n_blades, n_points) required)."""
        m = self.model
        if m.backend != "numba":
            return m.advance(dt, flap, edge, torsion, radius=self.radius, output_radius=self.output_radius,
                             rotor_speed=rotor_speed, pitch=pitch, gravity=gravity)
        dt = float(dt)
        omega = float(rotor_speed)
        if isinstance(pitch, (float, int)) or np.ndim(pitch) == 0:
            p = float(pitch)
            if not math.isfinite(p):
                raise InputError("pitch", p, "a finite pitch (rad)")
            if self._pit is None or self._pit_value != p:
                self._pit, self._pit_value = np.full(m.n_blades, p), p
            pit, p_dev = self._pit, p
        else:
            pit = m._pitch_array(pitch)
            if not np.isfinite(pit).all():
                raise InputError("pitch", pit, "finite blade pitches (rad)")
            p_dev = None
        if not (dt > 0 and math.isfinite(dt) and math.isfinite(omega)):
            raise InputError("dt/rotor_speed", (dt, omega), "a positive dt and a finite rotor speed")
        if p_dev is None or not m._factorisation_serves(dt, omega, p_dev):
            m._ensure_factorised(dt, omega, pit)
        fact = m._fact
        if self._packed_for is not fact:
            self._fb, self._ib, self._dims = m._pack_step(self.pts, self.outp)
            self._packed_for = fact
        loads = []
        for name, f in (("flap", flap), ("edge", edge), ("torsion", torsion)):
            if type(f) is not np.ndarray or f.dtype is not _F64:   # (numba compiles other layouts itself)
                f = np.ascontiguousarray(f, dtype=float)
            if f.shape != self.shape:
                raise InputError(name, f.shape, f"point loads of shape (n_blades, n_points) = {self.shape}")
            loads.append(f)
        if gravity is None:
            g = self._zero_g
            self._dims[8] = 0
        else:
            g = gravity if (type(gravity) is np.ndarray and gravity.dtype is _F64) else np.ascontiguousarray(
                gravity, dtype=float)
            if g.shape != (m.n_blades, 3):   # (a non-finite value makes the step non-finite: DivergenceError)
                raise InputError("gravity", g.shape, f"accelerations of shape ({m.n_blades}, 3)")
            self._dims[8] = 1
        s = self._scal
        s[0], s[1], s[2] = omega, fact[1], fact[2]
        nb = m.n_blades
        uva = np.empty((3,) + m.u.shape)
        out = np.empty((nb, 2, 5, self.outp.n))
        react = np.empty((_NDOF, nb))
        ok = _kernels.blades_step(self._fb, self._ib, self._dims, m.u, m.v, m.a, loads[0], loads[1], loads[2], g,
                                  s, pit, out, uva, react)
        if not ok:
            raise DivergenceError(f"blade deflection is not finite at t = {m.time + dt:.6g} s")
        return commit_step(m, dt, omega, pit, out, uva, react)


def commit_step(m, dt, omega, pit, out, uva, react) -> "BladeResponse":
    """Commit a compiled Newmark step of ``blades_step`` to the model ``m`` (displacement, velocity,
    acceleration, time, operating point) and return its :class:`BladeResponse` (used by
    :meth:`BladeStepper.advance` and by the coupled loop's fused step, which runs the same kernel)."""
    u1 = uva[0]
    m.u, m.v, m.a = u1, uva[1], uva[2]
    m.time += dt
    m.rotor_speed, m.pitch = omega, pit
    # the frozen dataclass's __init__ (one object.__setattr__ per field) costs more than the step's Python
    r = object.__new__(BladeResponse)
    r.__dict__.update(zip(_RESPONSE_FIELDS, (
        m.time, u1[-5].copy(), u1[-3].copy(), u1[-1] * (180.0 / math.pi),
        out[:, 0, 0], out[:, 0, 1], out[:, 0, 2], out[:, 0, 3], out[:, 0, 4],
        out[:, 1, 0], out[:, 1, 1], out[:, 1, 2], out[:, 1, 3], out[:, 1, 4],
        react[1], -react[3], react[0], react[2], react[4])))
    return r


_F64 = np.dtype(np.float64)
_RESPONSE_FIELDS = tuple(f.name for f in __import__("dataclasses").fields(BladeResponse))
