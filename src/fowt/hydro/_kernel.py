"""Compiled (numba) incident-wave kinematics and Morison strip loads, the same formulas as
:mod:`fowt.hydro.waves` and :mod:`fowt.hydro.morison` evaluated point by point.

Why compiled: measured first (cProfile of the OC3 case 1 coupled loop at dt = 0.01 s), one Morison evaluation of
the ~60-strip OC3 hull under Stokes second-order waves costs ~1.3 ms in numpy, almost all of it call overhead
on arrays of a few dozen elements (elevation, stretching, ratios, the per-strip projections, the 6 x 6 added
mass). The same arithmetic in one compiled loop is a few microseconds. The numpy implementation stays the
reference (``tests/hydro/test_hydro_kernel.py`` checks agreement to 1e-10 relative) and the fallback for wave
objects other than :class:`fowt.hydro.waves.Waves`.

Packed data (built once by :func:`pack_waves` / :func:`pack_hull`):

* ``comp`` (n_components, 10): amplitude a, circular frequency w, wave number k, phase, cos / sin of the heading,
  exp(-2 k d) and exp(2 k d) (finite depth; zero in deep water), 1 / (1 - exp(-2 k d)), 1 / (1 + exp(-2 k d));
* ``ws`` (N_WS,): scalars, slots ``W_*`` below (depth, order, stretching, ramp, g, rho, return current,
  the Stokes second-order constants of Dean & Dalrymple 1991 Sec. 11.2, and W_DIRECT: 1 turns the irregular
  sea's strip recurrences of :func:`morison_loads` off, for the benchmark's and the tests' side-by-side);
* ``strips`` (n_strips, 6): z_lo, z_hi, length, mean diameter, frustum volume, axial area change;
* ``hp`` (N_HP,): hull scalars, slots ``H_*``.
"""

from __future__ import annotations

import math

import numpy as np

from fowt import _jit
from fowt._jit import kernel
from fowt.geometry import euler_rotation_entries

STRETCH_CODES = {"wheeler": 0, "vertical": 1, "extrapolation": 2, "none": 3}

W_DEPTH, W_FINITE, W_ORDER, W_STRETCH, W_RAMP, W_G, W_RHO = 0, 1, 2, 3, 4, 5, 6
W_CURX, W_CURY, W_CURRENT, W_ETA2, W_S4, W_S2, W_C2, W_Q = 7, 8, 9, 10, 11, 12, 13, 14
W_DIRECT = 15   # 1: morison_loads evaluates every strip's phases and exponentials directly (benchmark, tests)
W_GRID = 16     # offset in ws of the irregular sea's kinematics grid (0: none; see pack_grid)
N_WS = 17
N_COMP = 10     # columns of comp (pack_waves)

H_RHO, H_CD, H_CA, H_CD_AX, H_CA_AX, H_KEEL_Z, H_KEEL_AREA, H_KEEL_VOL, H_BOUND, H_WAVES = range(10)
H_FK = 10       # 1: Froude-Krylov (the 1 of 1 + Ca, the axial pressure) on; 0: drag only (potential-flow hybrid)
N_HP = 11


def pack_waves(waves, grid: bool = True):
    """(comp, ws) of a :class:`fowt.hydro.waves.Waves` (None: still water, zero components); with ``grid`` and an
    eligible sea (:func:`grid_eligible`: an irregular long-crested linear sea) ws carries the kinematics grid
    (:func:`pack_grid`) after its N_WS scalars, and morison_loads interpolates it."""
    ws = np.zeros(N_WS)
    if waves is None:
        return np.zeros((0, N_COMP)), ws
    d = waves.depth
    e3 = np.exp(-2.0 * waves.k * d) if np.isfinite(d) else np.zeros_like(waves.k)
    comp = np.ascontiguousarray(np.stack([waves.amplitude, waves.omega, waves.k, waves.phase, waves._cb,
                                          waves._sb, e3, np.exp(2.0 * waves.k * d) if np.isfinite(d) else e3,
                                          1.0 / (1.0 - e3), 1.0 / (1.0 + e3)], axis=1), dtype=float)
    ws[W_DEPTH] = d if np.isfinite(d) else 0.0
    ws[W_FINITE] = 1.0 if np.isfinite(d) else 0.0
    ws[W_ORDER] = waves.order
    ws[W_STRETCH] = STRETCH_CODES[waves.stretching]
    ws[W_RAMP] = waves.ramp_time
    ws[W_G], ws[W_RHO] = waves.g, waves.rho
    ws[W_CURX], ws[W_CURY] = waves.current_vector
    ws[W_CURRENT] = 1.0 if waves.return_current else 0.0
    if waves.order == 2:
        a1, w1, k1 = waves.amplitude[0], waves.omega[0], waves.k[0]
        ws[W_ETA2] = waves._eta2_coef()
        if np.isfinite(d):
            ws[W_S4] = np.sinh(k1 * d) ** 4
            ws[W_S2] = np.sinh(k1 * d) ** 2
            ws[W_C2] = 0.75 * a1 * a1 * w1 * k1 / ws[W_S4]
            ws[W_Q] = 0.25 * (a1 * w1) ** 2 / ws[W_S2]
    if grid and grid_eligible(waves):
        ws[W_GRID] = N_WS
        ws = np.concatenate([ws, pack_grid(waves)])
    return comp, ws


# -- SeaState-like kinematics grid (irregular seas) ------------------------------------------------------------
# An irregular sea's Morison kinematics summed over every component at every strip cost ~150-300 us per
# evaluation (200 components x 65 strips, strip recurrences), 1-2x the whole rest of a coupling step; the grid
# brings it to ~35 us (benchmarks/coupled_engineering.py, irregular_sea). Like OpenFAST's SeaState, the fields
# are tabulated on a grid and interpolated: time t_n = n ht, propagation coordinate xi = x cos b + y sin b,
# (Wheeler-stretched) depth ze. The nodes are filled lazily, when a strip first needs them, into small ring
# caches inside the ws array (memory bounded whatever the record length), and every node's value is a pure
# function of its indices (n, j, level) -- the same arithmetic whenever and by whichever path it is filled --
# so the fused and per-step paths stay bit-equal and a restart (empty caches) continues bit for bit.
# Interpolation (per component, relative to its own amplitude): cubic Hermite in t (value + d/dt, both summed
# at the node: ht = (pi/4) / w_max gives (w ht)^4 / 384 <= 1e-3), cubic Hermite in xi (d/dxi summed; spacing
# h0 = (pi/4) / k_max at the surface, doubled level by level with depth while (k h)^4/384 R(ze) <= 1e-3) and
# cubic Hermite in ze (d/dz summed; levels spaced from the spectrum, grid_levels, error <= 1e-3).
# grid_error_bound states the resulting worst-case bound per field (incl. Wheeler stretching on the grid's eta);
# tests/hydro/test_seagrid.py checks the grid against the direct sum with it. waves.kinematics: direct (case
# file) or MorisonHull.kinematics_grid = False selects the direct sums.
GRID_TOL = 1e-3          # per-component interpolation tolerance of each direction (relative to its amplitude)
GRID_TRUNC = 1e-6        # components whose depth ratio at a level is below this are left out of its sums (error <= 1e-6 of their amplitude)
G_NC, G_NZ, G_HT, G_H0, G_CB, G_SB = 0, 1, 2, 3, 4, 5
G_OC, G_OZ, G_OP, G_ONE, G_OR, G_OQ, G_OS, G_ON, G_OE, G_OSL, G_OSE, G_OLW = range(6, 18)
G_FILLS, G_SUMS = 18, 19  # counters (diagnostics for the benchmark): nodes filled, component terms summed
N_GH = 20
G_NCOL = 11              # a, w, k, phi, a w, a w^2, a w^3, a k, a w k, a w^2 k, a w^3 k (sorted by k)
G_NT, G_NJ, G_NQ, G_NS = 4, 4, 4, 61   # ring sizes: time nodes, columns per level, time phasors, column phasors
G_NJE = 32               # surface columns (a tilted hull's strips span several: Wheeler needs eta at each)
G_NV, G_NSL = 40, 20     # values per node (_grid_node: 20 values, then their time derivatives), per time slice


def grid_levels(k, d, finite, tol=GRID_TOL):
    """Depth levels 0 = z_0 > z_1 > ... of the grid for wave numbers k: cubic Hermite in depth between two
    levels errs by at most (k dz)^4 / 384 R(upper level) of a component's amplitude (R its largest depth ratio,
    exp(k z) in deep water), so each spacing is the largest with that <= tol for every component; down to the
    seabed (infinite depth: where every ratio is below exp(-40))."""
    kmin = float(np.min(k))
    bottom = -d if finite else -40.0 / kmin
    zs = [0.0]
    while zs[-1] > bottom:
        z = zs[-1]
        R = np.exp(k * z) if not finite else _np_ratios(k, z, d)[0]
        dz = float(np.min((384.0 * tol / np.maximum(R, 1e-300)) ** 0.25 / k))
        zs.append(max(z - dz, bottom))
    return np.array(zs)


def _np_ratios(k, z, d):
    e1 = np.exp(k * z)
    e3 = np.exp(-2.0 * k * d)
    e2 = np.exp(-k * (z + 2.0 * d))
    return (e1 + e2) / (1.0 - e3), (e1 - e2) / (1.0 - e3), (e1 + e2) / (1.0 + e3)


def grid_eligible(waves) -> bool:
    """The grid applies to linear multi-component long-crested seas with Wheeler or vertical stretching."""
    return (waves is not None and waves.order == 1 and waves.amplitude.size >= RECURRENCE_MIN_COMPONENTS
            and waves.stretching in ("wheeler", "vertical") and np.ptp(waves.heading) == 0.0)


def pack_grid(waves, tol=GRID_TOL):
    """The grid tail of ws (header, sorted components, levels, ratios, empty ring caches)."""
    order = np.argsort(waves.k, kind="stable")
    a, w, k, ph = (np.asarray(v, float)[order] for v in (waves.amplitude, waves.omega, waves.k, waves.phase))
    d = waves.depth
    finite = np.isfinite(d)
    nc = a.size
    ht = 0.25 * np.pi / float(np.max(w))
    h0 = 0.25 * np.pi / float(np.max(k))
    zs = grid_levels(k, d, finite, tol)
    nz = zs.size
    R = np.empty((nz, nc, 6))
    pw = np.empty(nz)
    ne = np.empty(nz)
    for m, z in enumerate(zs):
        if finite:
            R[m, :, 0], R[m, :, 1], R[m, :, 2] = _np_ratios(k, z, d)
            # d/dz: cosh' = k sinh, sinh' = k cosh; cosh(k(z+d))/cosh(kd)' = k sinh(k(z+d))/sinh(kd) tanh(kd)
            R[m, :, 3], R[m, :, 4], R[m, :, 5] = k * R[m, :, 1], k * R[m, :, 0], k * R[m, :, 1] * np.tanh(k * d)
        else:
            R[m, :, :3] = np.exp(k * z)[:, None]
            R[m, :, 3:] = (k * np.exp(k * z))[:, None]
        rmax = R[m, :, :3].max(axis=1)
        p = 0
        while p < 20 and np.max((k * h0 * 2.0 ** (p + 1)) ** 4 / 384.0 * rmax) <= tol:
            p += 1
        pw[m] = 2.0 ** p
        keep = np.nonzero(rmax >= GRID_TRUNC)[0]
        ne[m] = (keep[-1] + 1) if keep.size else 0     # ratios fall with k: a prefix of the sorted components
    cols = np.stack([a, w, k, ph, a * w, a * w ** 2, a * w ** 3, a * k, a * w * k, a * w ** 2 * k,
                     a * w ** 3 * k], axis=1)
    sizes = [("c", nc * G_NCOL), ("z", nz), ("p", nz), ("ne", nz), ("r", nz * nc * 6),
             ("q", G_NQ * (1 + 2 * nc)), ("s", G_NS * (1 + 2 * nc)), ("n", nz * G_NT * G_NJ * (2 + G_NV)),
             ("e", G_NT * G_NJE * (2 + 4)), ("sl", nz * G_NJ * (2 + G_NSL)), ("se", G_NJE * (2 + 2)),
             ("lw", 0)]
    head = np.zeros(N_GH)
    head[G_NC], head[G_NZ], head[G_HT], head[G_H0] = nc, nz, ht, h0
    head[G_CB], head[G_SB] = waves._cb[0], waves._sb[0]
    off = N_GH
    slots = (G_OC, G_OZ, G_OP, G_ONE, G_OR, G_OQ, G_OS, G_ON, G_OE, G_OSL, G_OSE, G_OLW)
    for slot, (_, n) in zip(slots, sizes):
        head[slot] = off
        off += n
    tail = np.zeros(off)
    tail[:N_GH] = head
    tail[int(head[G_OC]):int(head[G_OC]) + nc * G_NCOL] = cols.T.ravel()     # coefficient-major (SIMD)
    tail[int(head[G_OZ]):int(head[G_OZ]) + nz] = zs
    tail[int(head[G_OP]):int(head[G_OP]) + nz] = pw
    tail[int(head[G_ONE]):int(head[G_ONE]) + nz] = ne
    tail[int(head[G_OR]):int(head[G_OR]) + nz * nc * 6] = R.transpose(0, 2, 1).ravel()   # [level, ratio, comp]

    # cache tags: nan = empty
    for slot, stride, count in ((G_OQ, 1 + 2 * nc, G_NQ), (G_OS, 1 + 2 * nc, G_NS)):
        o = int(head[slot])
        tail[o:o + stride * count:stride] = np.nan
    for slot, stride, count in ((G_ON, 2 + G_NV, nz * G_NT * G_NJ), (G_OE, 6, G_NT * G_NJE),
                                (G_OSL, 2 + G_NSL, nz * G_NJ), (G_OSE, 4, G_NJE)):
        o = int(head[slot])
        tail[o:o + stride * count:stride] = np.nan
    return tail


def grid_error_bound(waves, tol=GRID_TOL):
    """Bounds on the grid's interpolation error (absolute, SI) of (elevation, velocity x, y, z, acceleration x, y,
    z, dynamic pressure) for the sea ``waves``: the worst case over every point, time and ramp factor.

    The scheme is linear in the components, so each one is interpolated on its own and the bounds add up. Per
    component, relative to that field's surface amplitude (a, a w, a w^2, rho g a): cubic Hermite interpolation
    of a function with exact end values and slopes errs by <= h^4 / 384 max |d4f| (Burden & Faires, Numerical
    Analysis, Thm 3.9), which the spacings hold to <= tol: in time (w ht)^4 / 384, along the heading
    (k h)^4 / 384 R, in depth (k dz)^4 / 384 R(upper level). A step's slope data carry the previous step's
    error k (or w) times larger, weighted by |h10| + |h11| = s (1 - s) <= 1/4 of the spacing, i.e. at most
    f = 1 + (384 tol)^(1/4) / 4 = 1.197 times: elevation tol (1 + f), the fields below the surface
    tol (1 + f (1 + f)) = 3.6 tol, plus the components a level leaves out (depth ratio < GRID_TRUNC) f GRID_TRUNC.
    Wheeler stretching in finite depth evaluates at ze = d (z - eta)/(d + eta) with the grid's eta, off by the
    elevation bound E: the fields move by at most their depth slope (k a w, ...) times |dze/deta| E, with
    |dze/deta| = d (d + z) / (d + eta)^2 <= d / (d - sum a). The ramp's rate dr <= pi / (2 T) adds dr times
    the velocity bound to the acceleration."""
    a, w, k = (np.asarray(v, float) for v in (waves.amplitude, waves.omega, waves.k))
    f = 1.0 + 0.25 * (384.0 * tol) ** 0.25
    b_eta = tol * (1.0 + f)
    b_sub = tol * (1.0 + f * (1.0 + f)) + f * GRID_TRUNC
    E = b_eta * a.sum()
    wheeler = 0.0
    if waves.stretching == "wheeler" and np.isfinite(waves.depth):
        wheeler = E * waves.depth / max(waves.depth - a.sum(), 1e-300)
    rg = waves.rho * waves.g
    vel = b_sub * (a * w).sum() + wheeler * (a * w * k).sum()
    acc = b_sub * (a * w * w).sum() + wheeler * (a * w * w * k).sum()
    if waves.ramp_time > 0.0:
        acc += 0.5 * np.pi / waves.ramp_time * vel
    pd = rg * (b_sub * a.sum() + wheeler * (a * k).sum())
    return np.array([E, vel, vel, vel, acc, acc, acc, pd])


def pack_hull(hull):
    """(strips, hp) of a :class:`fowt.hydro.morison.MorisonHull`."""
    strips = np.ascontiguousarray(np.stack([hull.z_lo, hull.z_hi, hull.length, hull.diameter, hull.volume,
                                            hull.d_area], axis=1), dtype=float)
    hp = np.zeros(N_HP)
    hp[H_RHO], hp[H_CD], hp[H_CA] = hull.rho, hull.cd, hull.ca
    hp[H_CD_AX], hp[H_CA_AX] = hull.cd_axial, hull.ca_axial
    hp[H_KEEL_Z], hp[H_KEEL_AREA], hp[H_KEEL_VOL] = hull.keel_z, hull.keel_area, hull.keel_volume
    hp[H_BOUND] = hull._eta_bound
    hp[H_WAVES] = 0.0 if hull.waves is None else 1.0
    hp[H_FK] = hull.froude_krylov
    return strips, hp


@kernel
def wave_ramp(ws, t):
    """Start-up ramp r = (1 - cos(pi t / T)) / 2 and dr/dt (waves.Waves.ramp)."""
    T = ws[W_RAMP]
    if T <= 0.0 or t >= T:
        return 1.0, 0.0              # after the ramp: 0.5 (1 - cos(pi)) is 1.0 exactly
    s = min(max(t / T, 0.0), 1.0)
    r = 0.5 * (1.0 - math.cos(math.pi * s))
    dr = 0.5 * math.pi / T * math.sin(math.pi * s) if (t > 0.0 and t < T) else 0.0
    return r, dr


@kernel
def wave_elevation(comp, ws, x, y, t):
    """Ramped free-surface elevation at (x, y, t): linear sum plus the Stokes second harmonic; an irregular sea
    with its kinematics grid (ws[W_GRID]) interpolates it (the same value for every caller: fused and per-step
    output rows agree bit for bit)."""
    r, _ = wave_ramp(ws, t)
    if ws.shape[0] > W_GRID and ws[W_GRID] != 0.0 and ws[W_DIRECT] == 0.0:
        g = int(ws[W_GRID])
        return r * grid_elevation(ws, g, x * ws[g + G_CB] + y * ws[g + G_SB], t)
    eta = 0.0
    c0 = 1.0
    for i in range(comp.shape[0]):
        c = math.cos(comp[i, 2] * (x * comp[i, 4] + y * comp[i, 5]) - comp[i, 1] * t + comp[i, 3])
        if i == 0:
            c0 = c
        eta += comp[i, 0] * c
    if ws[W_ORDER] == 2.0:
        eta += ws[W_ETA2] * (2.0 * c0 * c0 - 1.0)
    return r * eta


@kernel(inline="always")   # inlined into the strip loop: ~6 % of a Morison evaluation
def _ratios(k, z, e3, finite):
    """cosh(k(z+d))/sinh(kd), sinh(k(z+d))/sinh(kd), cosh(k(z+d))/cosh(kd) (waves._ratios) and e1 = exp(kz),
    with exp(-k(z+2d)) = e3 / e1 (e3 = exp(-2kd)): one exponential."""
    e1 = math.exp(k * z)
    if finite == 0.0:
        return e1, e1, e1, e1
    e2 = e3 / e1
    return (e1 + e2) / (1.0 - e3), (e1 - e2) / (1.0 - e3), (e1 + e2) / (1.0 + e3), e1


@kernel(inline="always")
def _ratios_of(e1, e3, im, ip, finite):
    """:func:`_ratios` from e1 = exp(kz) given, with the reciprocals im = 1/(1 - e3), ip = 1/(1 + e3) (comp
    columns 8, 9: multiplications instead of divisions). Where e2 = e3/e1 < 2^-55 e1, e1 +- e2 rounds to e1 and
    the division is skipped (the same result; most components of a sea in deep-ish water)."""
    if finite == 0.0:
        return e1, e1, e1, e1
    if e3 < 2.7755575615628914e-17 * e1 * e1:
        return e1 * im, e1 * im, e1 * ip, e1
    e2 = e3 / e1
    return (e1 + e2) * im, (e1 - e2) * im, (e1 + e2) * ip, e1


@kernel
def wave_kinematics(comp, ws, x, y, z, t, out):
    """Velocity out[0:3], local acceleration out[3:6] and dynamic pressure out[6] at one point (zero above the
    instantaneous surface); returns the ramped elevation at (x, y). Formulas of waves.Waves.kinematics."""
    r, dr = wave_ramp(ws, t)
    return wave_kinematics_ramped(comp, ws, r, dr, x, y, z, t, out)


@kernel(inline="always")   # inlined into the strip loop: ~6 % of a Morison evaluation
def wave_kinematics_ramped(comp, ws, r, dr, x, y, z, t, out):
    """:func:`wave_kinematics` with the ramp factor r and its rate dr given (one ramp per time instant)."""
    nc = comp.shape[0]
    # cos / sin of every component's phase, once: the elevation sum and the kinematics below share them
    # (an irregular sea has hundreds of components; measured on the OC3 hull with 200 JONSWAP components,
    # evaluating them twice made the Morison loads ~1.6x dearer)
    cs = np.empty((nc, 2))
    for i in range(nc):
        th = comp[i, 2] * (x * comp[i, 4] + y * comp[i, 5]) - comp[i, 1] * t + comp[i, 3]
        cs[i, 0] = math.cos(th)
        cs[i, 1] = math.sin(th)
    return wave_kinematics_phased(comp, ws, r, dr, z, cs, out)


@kernel(inline="always")
def wave_kinematics_phased(comp, ws, r, dr, z, cs, out):
    """:func:`wave_kinematics_ramped` at a point whose component phases theta_i = k_i (x cos b_i + y sin b_i)
    - w_i t + phi_i are given as cs[i] = (cos theta_i, sin theta_i): elevation (the Wheeler stretching's eta
    at this point), then the kinematics at z."""
    none = cs[0:0, 0]              # empty views (no allocation): direct exponentials
    return wave_kinematics_depth(comp, ws, r, dr, z, cs, none, none, none, 0.0, out)


# exp(k_i ze) by recurrence from the previous strip (wave_kinematics_depth): restarted with direct exponentials
# every DEPTH_RESTART strips (bounds the rounding growth of the products to ~DEPTH_RESTART^2 / 2 ulp, ~1e-14)
DEPTH_RESTART = 16
DEPTH_TAYLOR_MAX = 0.02     # |k dD| below which exp(k dD) is its 8th-order Taylor polynomial (error < 1.5e-21)


@kernel(inline="always")
def _depth_factors(comp, ze, ex, exs, dstate, kmax):
    """ex[i] = exp(k_i ze) for the strips of one Morison evaluation, taken in order up the hull.

    State dstate = (ze of the previous strip, its step D, strips since the last restart). The strips' evaluation
    depths ze_s are nearly equally spaced (exactly on an upright hull; Wheeler's ze = d (z - eta)/(d + eta) with
    each strip's own eta bends them slightly on a tilted one), so exp(k ze_s) = exp(k ze_{s-1}) exp(k D_s) and
    exp(k D_s) = exp(k D_{s-1}) exp(k (D_s - D_{s-1})), the last factor a Taylor polynomial of its tiny argument
    (|x| <= DEPTH_TAYLOR_MAX: truncation x^9 / 9! < 1.5e-21); otherwise, and every DEPTH_RESTART strips, the
    exponentials are evaluated directly. Same values as exp(k_i ze) to ~1e-14 relative."""
    nc = comp.shape[0]
    if not dstate[0] == dstate[0] or dstate[2] >= DEPTH_RESTART:     # no previous strip (nan) or restart
        for i in range(nc):
            ex[i] = math.exp(comp[i, 2] * ze)
        dstate[1] = math.nan
        dstate[2] = 0.0
    else:
        D = ze - dstate[0]
        dd = D - dstate[1]
        if abs(dd) * kmax <= DEPTH_TAYLOR_MAX:
            for i in range(nc):
                x = comp[i, 2] * dd
                p = 1.0 + x * (1.0 + x * (0.5 + x * (1.0 / 6.0 + x * (1.0 / 24.0 + x * (1.0 / 120.0 + x * (
                    1.0 / 720.0 + x * (1.0 / 5040.0 + x * (1.0 / 40320.0))))))))
                exs[i] *= p
                ex[i] *= exs[i]
        else:
            for i in range(nc):
                exs[i] = math.exp(comp[i, 2] * D)
                ex[i] *= exs[i]
        dstate[1] = D
        dstate[2] += 1.0
    dstate[0] = ze


@kernel(inline="always")
def wave_kinematics_depth(comp, ws, r, dr, z, cs, ex, exs, dstate, kmax, out):
    """:func:`wave_kinematics_phased`; with ex, exs, dstate of length nc, nc, 3 the depth factors exp(k_i ze)
    come from :func:`_depth_factors` (strips taken in order), with empty ones they are evaluated directly."""
    nc = comp.shape[0]
    eta0 = 0.0
    for i in range(nc):
        eta0 += comp[i, 0] * cs[i, 0]
    c0 = cs[0, 0] if nc > 0 else 1.0
    s0 = cs[0, 1] if nc > 0 else 0.0
    order2 = ws[W_ORDER] == 2.0
    # double angle of the first component (Stokes second harmonic)
    c2t = 2.0 * c0 * c0 - 1.0
    s2t = 2.0 * s0 * c0
    if order2:
        eta0 += ws[W_ETA2] * c2t
    eta = r * eta0
    for j in range(7):
        out[j] = 0.0
    if not z <= eta:
        return eta
    d = ws[W_DEPTH]
    finite = ws[W_FINITE]
    st = ws[W_STRETCH]
    if st == 0.0 and finite != 0.0:
        ze = d * (z - eta) / (d + eta)
    elif st == 3.0:
        ze = z
    else:
        ze = min(z, 0.0)
    if st != 3.0:
        ze = min(ze, 0.0)
    rho, g = ws[W_RHO], ws[W_G]
    above = max(z, 0.0)
    ux = uy = ax = ay = uz = duz = pd = pd2 = 0.0
    recur = ex.shape[0] == nc and nc > 0
    if recur:
        _depth_factors(comp, ze, ex, exs, dstate, kmax)
    for i in range(nc):
        a, w, k = comp[i, 0], comp[i, 1], comp[i, 2]
        cth, sth = cs[i, 0], cs[i, 1]
        if recur:
            c_s, s_s, c_c, e1 = _ratios_of(ex[i], comp[i, 6], comp[i, 8], comp[i, 9], finite)
        else:
            c_s, s_s, c_c, e1 = _ratios(k, ze, comp[i, 6], finite)
        hc = a * w * c_s * cth
        dhc = a * w * w * c_s * sth
        uzi = a * w * s_s * sth
        duzi = -a * w * w * s_s * cth
        pdi = a * c_c * cth
        if st == 2.0:
            cz0, sz0, _, _ = _ratios(k, 0.0, comp[i, 6], finite)
            hc += above * (a * w * k * sz0 * cth)
            dhc += above * (a * w * w * k * sz0 * sth)
            uzi += above * (a * w * k * cz0 * sth)
            duzi += above * (-a * w * w * k * cz0 * cth)
            tk = math.tanh(k * d) if finite != 0.0 else 1.0
            pdi += above * (a * k * tk * cth)
        if i == 0 and order2 and finite != 0.0:
            # cosh / sinh of 2k(ze + d) from E = exp(2k(ze + d)) = e1^2 exp(2kd)
            E = e1 * e1 * comp[i, 7]
            ch2 = 0.5 * (E + 1.0 / E)
            sh2 = 0.5 * (E - 1.0 / E)
            c2 = ws[W_C2]
            hc += c2 * ch2 * c2t
            dhc += 2.0 * w * c2 * ch2 * s2t
            uz += c2 * sh2 * s2t
            duz -= 2.0 * w * c2 * sh2 * c2t
            q = ws[W_Q]
            pd2 += (0.75 * a * a * w * w * ch2 / ws[W_S4] * c2t - q * (ch2 + c2t) + q)
        elif i == 0 and order2:
            pd2 -= 0.5 * (a * w) ** 2 * (e1 * e1)
        ux += hc * comp[i, 4]
        uy += hc * comp[i, 5]
        ax += dhc * comp[i, 4]
        ay += dhc * comp[i, 5]
        uz += uzi
        duz += duzi
        pd += pdi
    out[0], out[1], out[2] = r * ux, r * uy, r * uz
    out[3], out[4], out[5] = r * ax + dr * ux, r * ay + dr * uy, r * duz + dr * uz
    if ws[W_CURRENT] != 0.0:
        out[0] += ws[W_CURX]
        out[1] += ws[W_CURY]
    out[6] = r * (rho * g * pd + rho * pd2)
    return eta



# component count from which morison_loads takes the strip phases by recurrence along the hull (below it the
# direct cos / sin per strip is as cheap: a regular wave keeps the direct path, bit for bit)
RECURRENCE_MIN_COMPONENTS = 8


@kernel(inline="always")
def _strip_phase_direct(comp, strips, s, q, e0, e1, t, cs):
    """cs[i] = (cos, sin) of component i's phase at the centre of the whole strip s (hull axis e)."""
    zc = 0.5 * (strips[s, 0] + strips[s, 1])
    x, y = q[0] + zc * e0, q[1] + zc * e1
    for i in range(comp.shape[0]):
        th = comp[i, 2] * (x * comp[i, 4] + y * comp[i, 5]) - comp[i, 1] * t + comp[i, 3]
        cs[i, 0] = math.cos(th)
        cs[i, 1] = math.sin(th)


@kernel(inline="always")
def _strip_phase_advance(comp, strips, s, s_from, q, e0, e1, t, cs, step, gk, spacing):
    """Move the strip-centre phases cs from strip s_from to strip s (> s_from): the centres lie on the hull axis,
    theta_i(z_c + D) = theta_i(z_c) + k_i (e_x cos b_i + e_y sin b_i) D, so each strip's e^{i theta} is its
    neighbour's times e^{i gk_i D}: one complex multiply per component instead of a cos and a sin. step holds
    e^{i gk D} for the spacing D = spacing (recomputed where the spacing changes, at the stations). Returns the
    spacing in step. s_from < 0: direct evaluation at s."""
    if s_from < 0:
        _strip_phase_direct(comp, strips, s, q, e0, e1, t, cs)
        return spacing
    nc = comp.shape[0]
    for p in range(s_from + 1, s + 1):
        D = 0.5 * (strips[p, 0] + strips[p, 1]) - 0.5 * (strips[p - 1, 0] + strips[p - 1, 1])
        if not abs(D - spacing) <= 1e-12 * abs(D):
            # edges a + (b - a) i / n are equal to ~1e-15 m: one step factor per station interval (the phase
            # error of reusing it, k * 1e-12 m per strip at most, is far below the 1e-10 agreement)
            spacing = D
            for i in range(nc):
                a = gk[i] * D
                step[i, 0] = math.cos(a)
                step[i, 1] = math.sin(a)
        for i in range(nc):
            c, sn = cs[i, 0], cs[i, 1]
            cs[i, 0] = c * step[i, 0] - sn * step[i, 1]
            cs[i, 1] = sn * step[i, 0] + c * step[i, 1]
    return spacing


@kernel
def morison_loads(comp, ws, strips, hp, q, nu, t, force, A, with_added_mass):
    """Morison strip loads of morison.MorisonHull.loads at pose q, velocity nu (earth axes) and time t:
    writes force (6) and, if with_added_mass, the added mass A (6, 6) about the reference point; returns the
    wetted length.

    The added mass of the strips, sum of point_mass_matrix(m_i P, r_i) with P = I - e e^T, is assembled from
    the moments sum m_i, sum m_i r_i and Q = sum m_i r_i r_i^T: [[m P, -P S(m r)], [S(m r) P, -(Q - tr(Q) I
    + S(e) Q S(e)^T)]] (S(r) P S(r) = r r^T - |r|^2 I + (r x e)(r x e)^T)."""
    # third column of R = Rz Ry Rx (fowt.geometry.euler_rotation_entries): the hull axis
    r = euler_rotation_entries(q[3], q[4], q[5])
    e0, e1, e2 = r[2], r[5], r[8]
    rho, cd, ca = hp[H_RHO], hp[H_CD], hp[H_CA]
    fk = hp[H_FK]
    bound = hp[H_BOUND]
    waves = hp[H_WAVES] != 0.0
    r_t, dr_t = wave_ramp(ws, t)
    n = strips.shape[0]
    kin = np.zeros(7)
    nc = comp.shape[0]
    # irregular sea: strip-centre phases by recurrence along the hull axis (_strip_phase_advance); the depth
    # dependence exp(k ze) stays evaluated per strip, because the Wheeler-stretched ze = d (z - eta) / (d + eta)
    # uses each strip's own eta (a tilted hull's strips stand at different x, y)
    # irregular sea with its kinematics grid (pack_grid): every strip, the keel and the surface interpolate it
    grid = waves and ws[W_GRID] != 0.0 and ws[W_DIRECT] == 0.0
    if grid:
        gh = int(ws[W_GRID])
        gcb, gsb = ws[gh + G_CB], ws[gh + G_SB]
    rec = waves and nc >= RECURRENCE_MIN_COMPONENTS and ws[W_ORDER] != 2.0 and ws[W_DIRECT] == 0.0 and not grid
    ncr = nc if rec else 0
    cs = np.empty((ncr, 2))
    step = np.empty((ncr, 2))
    gk = np.empty(ncr)
    ex = np.empty(ncr)
    exs = np.empty(ncr)
    dstate = np.full(3 if rec else 0, math.nan)
    kmax = 0.0
    for i in range(ncr):
        gk[i] = comp[i, 2] * (e0 * comp[i, 4] + e1 * comp[i, 5])
        kmax = max(kmax, comp[i, 2])
    cs_strip = -1          # the strip whose whole-strip centre phases cs holds
    spacing = math.nan
    f0 = f1 = f2 = m0 = m1 = m2 = 0.0
    sm = smx = smy = smz = 0.0
    qxx = qyy = qzz = qxy = qxz = qyz = 0.0
    wet_len = 0.0
    frac0 = 0.0
    for s in range(n):
        zlo, zhi, ln = strips[s, 0], strips[s, 1], strips[s, 2]
        lox, loy, loz = q[0] + zlo * e0, q[1] + zlo * e1, q[2] + zlo * e2
        hiz = q[2] + zhi * e2
        eta = 0.0
        if waves:
            top, bot = max(loz, hiz), min(loz, hiz)
            if top >= -bound and bot <= bound:
                if grid:
                    zc = 0.5 * (zlo + zhi)
                    eta = r_t * grid_elevation(ws, gh, (q[0] + zc * e0) * gcb + (q[1] + zc * e1) * gsb, t)
                elif rec:
                    spacing = _strip_phase_advance(comp, strips, s, cs_strip, q, e0, e1, t, cs, step, gk, spacing)
                    cs_strip = s
                    eta = 0.0
                    for i in range(nc):
                        eta += comp[i, 0] * cs[i, 0]
                    eta *= r_t
                else:
                    eta = wave_elevation(comp, ws, 0.5 * (lox + q[0] + zhi * e0), 0.5 * (loy + q[1] + zhi * e1),
                                         t)
            elif top < -bound:
                eta = math.inf
            else:
                eta = -math.inf
        dz = hiz - loz
        if abs(dz) > 1e-12:
            frac = (eta - loz) / dz
        else:
            frac = 1.0 if eta >= loz else 0.0
        if math.isnan(frac):
            frac = 0.0
        frac = min(max(frac, 0.0), 1.0)
        if s == 0:
            frac0 = frac
        if frac <= 0.0:
            continue
        hl = 0.5 * frac * ln
        cx, cyy, cz = lox + hl * e0, loy + hl * e1, loz + hl * e2
        rx, ry, rz = cx - q[0], cyy - q[1], cz - q[2]
        vbx = nu[0] + nu[4] * rz - nu[5] * ry
        vby = nu[1] + nu[5] * rx - nu[3] * rz
        vbz = nu[2] + nu[3] * ry - nu[4] * rx
        if grid:
            grid_kinematics(ws, r_t, dr_t, cx, cyy, cz, t, kin)
        elif rec and frac == 1.0:
            if cs_strip != s:
                spacing = _strip_phase_advance(comp, strips, s, cs_strip, q, e0, e1, t, cs, step, gk, spacing)
                cs_strip = s
            wave_kinematics_depth(comp, ws, r_t, dr_t, cz, cs, ex, exs, dstate, kmax, kin)
        elif waves:
            wave_kinematics_ramped(comp, ws, r_t, dr_t, cx, cyy, cz, t, kin)
        wx, wy, wz = kin[0] - vbx, kin[1] - vby, kin[2] - vbz
        wa = wx * e0 + wy * e1 + wz * e2
        nx, ny, nz = wx - wa * e0, wy - wa * e1, wz - wa * e2
        aa = kin[3] * e0 + kin[4] * e1 + kin[5] * e2
        anx, any_, anz = kin[3] - aa * e0, kin[4] - aa * e1, kin[5] - aa * e2
        L = ln * frac
        wet_len += L
        ci = (fk + ca) * rho * (strips[s, 4] * frac)
        cdr = 0.5 * rho * cd * (strips[s, 3] * L) * math.sqrt(nx * nx + ny * ny + nz * nz)
        pa = kin[6] * strips[s, 5] * fk
        fx = ci * anx + cdr * nx + pa * e0
        fy = ci * any_ + cdr * ny + pa * e1
        fz = ci * anz + cdr * nz + pa * e2
        f0 += fx
        f1 += fy
        f2 += fz
        m0 += ry * fz - rz * fy
        m1 += rz * fx - rx * fz
        m2 += rx * fy - ry * fx
        m = ca * rho * strips[s, 4] * frac
        if m > 0.0:
            sm += m
            smx += m * rx
            smy += m * ry
            smz += m * rz
            qxx += m * rx * rx
            qyy += m * ry * ry
            qzz += m * rz * rz
            qxy += m * rx * ry
            qxz += m * rx * rz
            qyz += m * ry * rz
    if with_added_mass:
        ev = (e0, e1, e2)
        mr = (smx, smy, smz)
        Sm = np.empty((3, 3))
        Sm[0, 0], Sm[0, 1], Sm[0, 2] = 0.0, -smz, smy
        Sm[1, 0], Sm[1, 1], Sm[1, 2] = smz, 0.0, -smx
        Sm[2, 0], Sm[2, 1], Sm[2, 2] = -smy, smx, 0.0
        Se = np.empty((3, 3))
        Se[0, 0], Se[0, 1], Se[0, 2] = 0.0, -e2, e1
        Se[1, 0], Se[1, 1], Se[1, 2] = e2, 0.0, -e0
        Se[2, 0], Se[2, 1], Se[2, 2] = -e1, e0, 0.0
        Q = np.empty((3, 3))
        Q[0, 0], Q[1, 1], Q[2, 2] = qxx, qyy, qzz
        Q[0, 1] = Q[1, 0] = qxy
        Q[0, 2] = Q[2, 0] = qxz
        Q[1, 2] = Q[2, 1] = qyz
        trq = qxx + qyy + qzz
        # e^T S(a) = -(a x e)^T, so P S(a) = S(a) + e c^T and S(a) P = S(a) - c e^T, with a = sum m r, c = a x e
        c = (smy * e2 - smz * e1, smz * e0 - smx * e2, smx * e1 - smy * e0)
        for i in range(3):
            for j in range(3):
                P = (1.0 if i == j else 0.0) - ev[i] * ev[j]
                A[i, j] = sm * P
                A[i, 3 + j] = -(Sm[i, j] + ev[i] * c[j])
                A[3 + i, j] = Sm[i, j] - c[i] * ev[j]
                seqs = 0.0
                for k in range(3):
                    for l in range(3):
                        seqs += Se[i, k] * Q[k, l] * Se[j, l]
                A[3 + i, 3 + j] = -(Q[i, j] - (trq if i == j else 0.0) + seqs)
    if frac0 > 0.0:
        kz = hp[H_KEEL_Z]
        rx, ry, rz = kz * e0, kz * e1, kz * e2
        kx, ky, kzz = q[0] + rx, q[1] + ry, q[2] + rz
        if grid:
            grid_kinematics(ws, r_t, dr_t, kx, ky, kzz, t, kin)
        elif waves:
            wave_kinematics_ramped(comp, ws, r_t, dr_t, kx, ky, kzz, t, kin)
        else:
            for j in range(7):
                kin[j] = 0.0
        vkx = nu[0] + nu[4] * rz - nu[5] * ry
        vky = nu[1] + nu[5] * rx - nu[3] * rz
        vkz = nu[2] + nu[3] * ry - nu[4] * rx
        w_rel = (kin[0] - vkx) * e0 + (kin[1] - vky) * e1 + (kin[2] - vkz) * e2
        ak = kin[3] * e0 + kin[4] * e1 + kin[5] * e2
        mag = (kin[6] * hp[H_KEEL_AREA] * fk + hp[H_CA_AX] * rho * hp[H_KEEL_VOL] * ak
               + 0.5 * rho * hp[H_CD_AX] * hp[H_KEEL_AREA] * abs(w_rel) * w_rel)
        fx, fy, fz = mag * e0, mag * e1, mag * e2
        f0 += fx
        f1 += fy
        f2 += fz
        m0 += ry * fz - rz * fy
        m1 += rz * fx - rx * fz
        m2 += rx * fy - ry * fx
        mk = hp[H_CA_AX] * rho * hp[H_KEEL_VOL]
        if with_added_mass and hp[H_CA_AX] > 0.0:
            # point mass mk e e^T at r: [[M, -M S(r)], [S(r) M, -S(r) M S(r)]] = mk [[e e^T, e c^T],
            # [c e^T, c c^T]] with c = r x e (e^T S(r) = -c^T, S(r) e = c)
            ev = (e0, e1, e2)
            c = (ry * e2 - rz * e1, rz * e0 - rx * e2, rx * e1 - ry * e0)
            for i in range(3):
                for j in range(3):
                    A[i, j] += mk * ev[i] * ev[j]
                    A[i, 3 + j] += mk * ev[i] * c[j]
                    A[3 + i, j] += mk * c[i] * ev[j]
                    A[3 + i, 3 + j] += mk * c[i] * c[j]
    force[0], force[1], force[2] = f0, f1, f2
    force[3], force[4], force[5] = m0, m1, m2
    return wet_len


@kernel(inline="always")
def _hermite(s):
    """Cubic Hermite basis on [0, 1]: weights of f0, f0' h, f1, f1' h."""
    s2 = s * s
    s3 = s2 * s
    return 2.0 * s3 - 3.0 * s2 + 1.0, s3 - 2.0 * s2 + s, 3.0 * s2 - 2.0 * s3, s3 - s2


@kernel
def _grid_q(ws, g, n):
    """Offset of the time phasors e^{i (phi_i - w_i t_n)} of time node n in their ring (filled if empty)."""
    nc = int(ws[g + G_NC])
    stride = 1 + 2 * nc
    o = g + int(ws[g + G_OQ]) + (n % G_NQ) * stride
    if ws[o] != n:
        oc = g + int(ws[g + G_OC])
        tn = n * ws[g + G_HT]
        for i in range(nc):
            th = ws[oc + 3 * nc + i] - ws[oc + nc + i] * tn
            ws[o + 1 + i] = math.cos(th)
            ws[o + 1 + nc + i] = math.sin(th)
        ws[o] = n
    return o + 1


@kernel
def _grid_s(ws, g, jb):
    """Offset of the space phasors e^{i k_i xi_jb} of base column jb (xi = jb h0) in their ring."""
    nc = int(ws[g + G_NC])
    stride = 1 + 2 * nc
    o = g + int(ws[g + G_OS]) + (jb % G_NS) * stride
    if ws[o] != jb:
        oc = g + int(ws[g + G_OC])
        xi = jb * ws[g + G_H0]
        for i in range(nc):
            th = ws[oc + 2 * nc + i] * xi
            ws[o + 1 + i] = math.cos(th)
            ws[o + 1 + nc + i] = math.sin(th)
        ws[o] = jb
    return o + 1


@kernel
def _grid_sums(qc, qs, sc, ss, cf, R, ne):
    """The 16 node sums over the first ne components (see _grid_node), in component order: a pure function of
    the node (fowt's kernels compile without fast-math, fowt._jit)."""
    u = a = at = ux = ax = atx = 0.0
    w = aw = awt = wx = awx = awtx = 0.0
    p = pt = px = ptx = 0.0
    for i in range(ne):
        c = sc[i] * qc[i] - ss[i] * qs[i]
        s = ss[i] * qc[i] + sc[i] * qs[i]
        F, G, C = R[0, i], R[1, i], R[2, i]
        fc, fs, gc, gs, cc, cs = F * c, F * s, G * c, G * s, C * c, C * s
        a1, a2, a3, a1k, a2k, a3k = cf[4, i], cf[5, i], cf[6, i], cf[8, i], cf[9, i], cf[10, i]
        u += a1 * fc
        a += a2 * fs
        at -= a3 * fc
        ux -= a1k * fs
        ax += a2k * fc
        atx += a3k * fs
        w += a1 * gs
        aw -= a2 * gc
        awt -= a3 * gs
        wx += a1k * gc
        awx += a2k * gs
        awtx -= a3k * gc
        p += cf[0, i] * cc
        pt += a1 * cs
        px -= cf[7, i] * cs
        ptx += a1k * cc
    return u, a, at, ux, ax, atx, w, aw, awt, wx, awx, awtx, p, pt, px, ptx


@kernel
def _grid_node(ws, g, n, j, m):
    """Offset of the G_NV values of node (t_n, xi_j at level m, z_m), summed over the level's components:
    horizontal U, dU/dt, d2U/dt2 and their d/dxi; vertical W, dW/dt, d2W/dt2 and d/dxi; P = p_d / (rho g),
    dP/dt and d/dxi. U, W, P are the linear-theory sums of waves.Waves.kinematics (along the heading)."""
    nz = int(ws[g + G_NZ])
    o = g + int(ws[g + G_ON]) + ((m * G_NT + n % G_NT) * G_NJ + j % G_NJ) * (2 + G_NV)
    if ws[o] == n and ws[o + 1] == j:
        return o + 2
    nc = int(ws[g + G_NC])
    jb = j * int(ws[g + int(ws[g + G_OP]) + m])
    oq = _grid_q(ws, g, n)
    os_ = _grid_s(ws, g, jb)
    oc = g + int(ws[g + G_OC])
    orr = g + int(ws[g + G_OR]) + m * nc * 6
    ne = int(ws[g + int(ws[g + G_ONE]) + m])
    qc, qs, sc, ss = ws[oq:oq + nc], ws[oq + nc:oq + 2 * nc], ws[os_:os_ + nc], ws[os_ + nc:os_ + 2 * nc]
    cf = ws[oc:oc + G_NCOL * nc].reshape((G_NCOL, nc))
    v = o + 2
    for half in range(2):       # the sums with the depth ratios, then with their d/dz
        u, a, at, ux, ax, atx, w, aw, awt, wx, awx, awtx, p, pt, px, ptx = _grid_sums(
            qc, qs, sc, ss, cf, ws[orr + 3 * nc * half:orr + 3 * nc * (half + 1)].reshape((3, nc)), ne)
        vv = v + 10 * half       # values: U, dU/dxi, A, dA/dxi, W, dW/dxi, AW, dAW/dxi, P, dP/dxi
        ws[vv], ws[vv + 1], ws[vv + 2], ws[vv + 3], ws[vv + 4] = u, ux, a, ax, w
        ws[vv + 5], ws[vv + 6], ws[vv + 7], ws[vv + 8], ws[vv + 9] = wx, aw, awx, p, px
        vv += 20                 # their time derivatives
        ws[vv], ws[vv + 1], ws[vv + 2], ws[vv + 3], ws[vv + 4] = a, ax, at, atx, aw
        ws[vv + 5], ws[vv + 6], ws[vv + 7], ws[vv + 8], ws[vv + 9] = awx, awt, awtx, pt, ptx
    ws[o], ws[o + 1] = n, j
    ws[g + G_FILLS] += 1.0
    ws[g + G_SUMS] += ne
    return v


@kernel
def _grid_eta_node(ws, g, n, j):
    """Offset of the surface node (t_n, xi_j = j h0): elevation E, dE/dt, dE/dxi, d2E/dt dxi."""
    o = g + int(ws[g + G_OE]) + ((n % G_NT) * G_NJE + j % G_NJE) * 6
    if ws[o] == n and ws[o + 1] == j:
        return o + 2
    nc = int(ws[g + G_NC])
    oq = _grid_q(ws, g, n)
    os_ = _grid_s(ws, g, j)
    oc = g + int(ws[g + G_OC])
    e = et = ex = etx = 0.0
    for i in range(nc):
        qc, qs = ws[oq + i], ws[oq + nc + i]
        sc, ss = ws[os_ + i], ws[os_ + nc + i]
        c = sc * qc - ss * qs
        s = ss * qc + sc * qs
        e += ws[oc + i] * c
        et += ws[oc + 4 * nc + i] * s
        ex -= ws[oc + 7 * nc + i] * s
        etx += ws[oc + 8 * nc + i] * c
    v = o + 2
    ws[v], ws[v + 1], ws[v + 2], ws[v + 3] = e, et, ex, etx
    ws[o], ws[o + 1] = n, j
    ws[g + G_FILLS] += 1.0
    ws[g + G_SUMS] += 0.25 * nc
    return v


@kernel
def _grid_slice(ws, g, t, j, m):
    """Offset of (U, dU/dxi, dU/dt, d/dxi, W, dW/dxi, dW/dt, d/dxi, P, dP/dxi) at column j of level m and time t
    (cubic Hermite in time between the nodes bracketing t), cached per step."""
    o = g + int(ws[g + G_OSL]) + (m * G_NJ + j % G_NJ) * (2 + G_NSL)
    if ws[o] == t and ws[o + 1] == j:
        return o + 2
    ht = ws[g + G_HT]
    n = int(math.floor(t / ht))
    s = t / ht - n
    h00, h10, h01, h11 = _hermite(s)
    h10 *= ht
    h11 *= ht
    p0 = _grid_node(ws, g, n, j, m)
    p1 = _grid_node(ws, g, n + 1, j, m)
    v = o + 2
    # (value, its time derivative) pairs of the node values: U, dU/dxi, A, dA/dxi, W, dW/dxi, AW, dAW/dxi, P, dP/dxi
    for i in range(G_NSL):
        ws[v + i] = h00 * ws[p0 + i] + h10 * ws[p0 + G_NSL + i] + h01 * ws[p1 + i] + h11 * ws[p1 + G_NSL + i]
    ws[o], ws[o + 1] = t, j
    return v


@kernel
def grid_elevation(ws, g, xi, t):
    """Unramped elevation at propagation coordinate xi and time t from the grid (Hermite in t and xi)."""
    o = g + int(ws[g + G_OSE])
    h0 = ws[g + G_H0]
    j = int(math.floor(xi / h0))
    sx = xi / h0 - j
    out = 0.0
    wx = _hermite(sx)
    for c in range(2):
        jj = j + c
        so = o + (jj % G_NJE) * 4
        if not (ws[so] == t and ws[so + 1] == jj):
            ht = ws[g + G_HT]
            n = int(math.floor(t / ht))
            h00, h10, h01, h11 = _hermite(t / ht - n)
            p0 = _grid_eta_node(ws, g, n, jj)
            p1 = _grid_eta_node(ws, g, n + 1, jj)
            ws[so + 2] = h00 * ws[p0] + h10 * ht * ws[p0 + 1] + h01 * ws[p1] + h11 * ht * ws[p1 + 1]
            ws[so + 3] = h00 * ws[p0 + 2] + h10 * ht * ws[p0 + 3] + h01 * ws[p1 + 2] + h11 * ht * ws[p1 + 3]
            ws[so], ws[so + 1] = t, jj
        out += wx[2 * c] * ws[so + 2] + wx[2 * c + 1] * h0 * ws[so + 3]
    return out


@kernel
def grid_kinematics(ws, r, dr, x, y, z, t, out):
    """:func:`wave_kinematics_ramped` from the grid (interpolated, error bound in grid_error_bound); returns the
    ramped elevation at (x, y)."""
    g = int(ws[W_GRID])
    cb, sb = ws[g + G_CB], ws[g + G_SB]
    xi = x * cb + y * sb
    eta = r * grid_elevation(ws, g, xi, t)
    for j in range(7):
        out[j] = 0.0
    if not z <= eta:
        return eta
    d = ws[W_DEPTH]
    if ws[W_STRETCH] == 0.0 and ws[W_FINITE] != 0.0:
        ze = d * (z - eta) / (d + eta)
    else:
        ze = min(z, 0.0)
    ze = min(ze, 0.0)
    nz = int(ws[g + G_NZ])
    oz = g + int(ws[g + G_OZ])
    ze = max(ze, ws[oz + nz - 1])
    lo, hi = 0, nz - 1          # levels descend: find m with z_{m+1} <= ze <= z_m
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if ws[oz + mid] >= ze:
            lo = mid
        else:
            hi = mid
    # cubic Hermite in depth between level lo (upper) and hi = lo + 1 (lower), with the d/dz sums
    zu, zl = ws[oz + lo], ws[oz + lo + 1]
    dz = zu - zl
    v00, v10, v01, v11 = _hermite((ze - zl) / dz)
    wz = (v01, v00)              # value weights of the upper, lower level
    wzd = (v11 * dz, v10 * dz)   # d/dz weights
    op = g + int(ws[g + G_OP])
    h0 = ws[g + G_H0]
    U = A = W = AW = P = 0.0
    for L in range(2):
        m = lo + L
        h = h0 * ws[op + m]
        j = int(math.floor(xi / h))
        w00, w10, w01, w11 = _hermite(xi / h - j)
        w10 *= h
        w11 *= h
        for c in range(2):
            sl = _grid_slice(ws, g, t, j + c, m)
            f = w00 if c == 0 else w01
            fd = w10 if c == 0 else w11
            a0, a1, a2, a3 = wz[L] * f, wz[L] * fd, wzd[L] * f, wzd[L] * fd
            U += a0 * ws[sl] + a1 * ws[sl + 1] + a2 * ws[sl + 10] + a3 * ws[sl + 11]
            A += a0 * ws[sl + 2] + a1 * ws[sl + 3] + a2 * ws[sl + 12] + a3 * ws[sl + 13]
            W += a0 * ws[sl + 4] + a1 * ws[sl + 5] + a2 * ws[sl + 14] + a3 * ws[sl + 15]
            AW += a0 * ws[sl + 6] + a1 * ws[sl + 7] + a2 * ws[sl + 16] + a3 * ws[sl + 17]
            P += a0 * ws[sl + 8] + a1 * ws[sl + 9] + a2 * ws[sl + 18] + a3 * ws[sl + 19]
    out[0], out[1], out[2] = r * cb * U, r * sb * U, r * W
    out[3], out[4], out[5] = r * cb * A + dr * cb * U, r * sb * A + dr * sb * U, r * AW + dr * W
    if ws[W_CURRENT] != 0.0:
        out[0] += ws[W_CURX]
        out[1] += ws[W_CURY]
    out[6] = r * (ws[W_RHO] * ws[W_G] * P)
    return eta


if _jit.KERNELS:     # fowt.geometry's helpers are compiled into these (numba's cache checks only this file)
    from fowt import geometry as _geometry

    _jit.flush_cache_when_callees_change((morison_loads,), (_geometry,), "_kernel")
