"""One compiled call per coupling step for the platform slot (numba): hydro loads, rigid-body RK4, mooring.

Composes the packages' own compiled kernels -- :func:`fowt.hydro._kernel.morison_loads` (Stokes / Airy wave
kinematics at the strip points, Morison strips, added mass), :func:`fowt.struct._kernels.rigid_rk4` (the
6-DoF Newton-Euler RK4 step) and :func:`fowt.mooring._kernel._system` (warm-started quasi-static lines) -- with
gravity, linear hydrostatics and the additional linear loads, in the order and with the formulas of
:meth:`fowt.coupling.platform_slot.FloatingPlatform.advance` (its numpy path stays the reference;
``tests/coupling/test_coupling_platform_kernel.py``). Why compiled: measured, the numpy slot costs ~1.8 ms per
step of numpy call overhead on small arrays; the compiled step is a few microseconds.

Note on numba's on-disk cache: a cached caller is not recompiled when a callee in another module changes.
:func:`_refresh_cache` (run at import) keeps a hash of the composed modules' sources next to the cache and
flushes the cached :func:`platform_step` when they changed.
"""

from __future__ import annotations

import math

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic

from fowt.hydro._kernel import H_WAVES, N_COMP, N_HP, morison_loads, wave_elevation, wave_ramp
from fowt.hydro._potential_kernel import excitation_force, radiation_advance, radiation_force
from fowt.mooring._kernel import _system
from fowt.struct._kernels import rigid_rk4, rigid_terms, solve_dense
from fowt.geometry import euler_rotation
from fowt.coupling.flexible_tower import (TB_B, TB_CQ, TB_KQ, TB_MC, TB_MQ, TB_S, TB_SIZE,  # noqa: F401
                                          N_MODES)
from fowt.alm._kernel import TW_Q

#: integer slots of ``layout`` (:func:`pack`'s ``iv``)
I_NC, I_NS, I_M, I_NSEG, I_SUB = 0, 1, 2, 3, 4
#: potential-flow slots (:mod:`fowt.hydro.potential`): on/off, excitation components, radiation states, and the
#: st offset of the radiation states (after the mooring's outputs and scratch)
I_POT, I_NE, I_NR, I_OR = 5, 6, 7, 8
I_NWS = 9       # the length of ws: N_WS scalars, then an irregular sea's kinematics grid (fowt.hydro._kernel)
#: MoorDyn slots (``layout``): lines (0 = no MoorDyn), nodes per line written to the output (0 = none), st offsets of
#: the outputs (fairlead tension, anchor tension, node positions) and of the scratch (fairleads at the start and
#: end of the step, their chord velocity, the point forces, t, dt, one 3-vector), the addresses of MoorDyn's C
#: functions MoorDyn_Step, MoorDyn_GetLineNodePos, MoorDyn_GetLineNodeTen and of the system, then of each line
I_MD, I_MD_NN, I_MD_OUT, I_MD_SCR, I_MD_STEP, I_MD_POS, I_MD_TEN, I_MD_SYS = 10, 11, 12, 13, 14, 15, 16, 17
#: the flexible tower (structure.tower: flexible; 0 = rigid): the st offset of its kinematics vector (fowt.alm.
#: _kernel TW_* layout: the modal amplitudes and rates are states) and the blob offset of its constants
#: (fowt.coupling.flexible_tower TB_* layout); then the MoorDyn lines' addresses
I_TW, I_TWB, I_MD_LINES = 18, 19, 20
#: status codes
OK, SINGULAR, DIVERGED, MOORING_FALLBACK, OVERSTRETCH, MOORDYN_FAILED = 0, 1, 2, 3, 4, 5
#: state-vector layout: x (12), spin momentum (3), body time, status, held mooring force (6), earth-axes
#: velocity (6), the pose of a failed step (6), the wave elevation at the new pose and t + dt, then H, V,
#: tension (n_lines each), then MoorDyn's outputs and scratch, then the radiation states (potential flow)
S_X, S_SPIN, S_TIME, S_STATUS, S_MF, S_VEL, S_FAIL, S_ETA, S_LINES = 0, 12, 15, 16, 17, 23, 29, 35, 36


def pack(comp, ws, strips, hp, mats, vecs, mass, g, rg, Io, fair_b, anchors, L, w, EA, cb, n_seg, tol,
         max_strain, substeps, pot=None, moordyn=None, rad_offset=None, tower=None):
    """(blob, iv): every constant of :func:`platform_step` in one float array and one int array (a few
    arguments per call instead of thirty: numba's per-argument unboxing is most of a small kernel's cost).
    ``pot``: None (Morison hydrodynamics) or the potential-flow arrays (A_inf (6, 6), exc (ne, 13), Phi (nr,
    nr), G0 (nr, 6), G1 (nr, 6), C (6, nr)) of :mod:`fowt.hydro._potential_kernel`, its nr states at
    st[rad_offset:rad_offset + nr] (default: right after the quasi-static lines' H, V, tension; with MoorDyn the
    slot places them after MoorDyn's outputs and scratch).
    ``moordyn``: (body-frame fairleads (n, 3), nodes per line written, output offset, scratch offset) of MoorDyn
    lines (the C addresses are set in iv by the slot once the MoorDyn system exists); the fairleads are the
    blob's last 3 n values. ``tower``: None (rigid) or (the flexible tower's constants, TB_SIZE, the st offset
    of its kinematics vector)."""
    md_fair = np.zeros((0, 3)) if moordyn is None else np.asarray(moordyn[0], float).reshape(-1, 3)
    parts = [np.array([mass, g, tol, max_strain], float), np.ravel(rg), np.ravel(Io), np.ravel(mats), np.ravel(vecs),
             np.ravel(comp), np.ravel(ws), np.ravel(strips), np.ravel(hp), np.ravel(fair_b), np.ravel(anchors),
             np.ravel(L), np.ravel(w), np.ravel(EA), np.ravel(cb)]
    if pot is None:        # the block is there (zero sizes) so the kernel's layout is one
        pot = (np.zeros((6, 6)), np.zeros((0, 13)), np.zeros((0, 0)), np.zeros((0, 6)), np.zeros((0, 6)),
               np.zeros((6, 0)))
        on = 0
    else:
        on = 1
    a_inf, exc, Phi, G0, G1, C = pot
    ne, nr = exc.shape[0], Phi.shape[0]
    parts += [np.ravel(a_inf), np.ravel(exc), np.ravel(Phi), np.ravel(G0), np.ravel(G1), np.ravel(C)]
    o_tb = sum(np.size(x) for x in parts)
    if tower is not None:
        parts.append(np.ravel(tower[0]))
    parts.append(np.ravel(md_fair))
    blob = np.ascontiguousarray(np.concatenate([np.asarray(x, float) for x in parts]))
    n_md = md_fair.shape[0]
    if rad_offset is None:
        rad_offset = S_LINES + 3 * L.shape[0]
    iv = np.zeros(I_MD_LINES + n_md, dtype=np.int64)
    iv[:I_NWS + 1] = (comp.shape[0], strips.shape[0], L.shape[0], n_seg, substeps, on, ne, nr, rad_offset,
                      ws.shape[0])
    if moordyn is not None:
        iv[I_MD], iv[I_MD_NN], iv[I_MD_OUT], iv[I_MD_SCR] = n_md, moordyn[1], moordyn[2], moordyn[3]
    if tower is not None:
        iv[I_TW], iv[I_TWB] = tower[1], o_tb
    return blob, iv


@intrinsic
def _c_step(typingctx, fn, system, x, xd, f, t, dt):
    """``int MoorDyn_Step(MoorDyn, const double* x, const double* xd, double* f, double* t, double* dt)``
    called at the address ``fn``; every argument an address (integer). The addresses are run-time data, so the
    kernels that call it stay in numba's on-disk cache (a ctypes function would bake its address in)."""
    sig = types.int32(fn, system, x, xd, f, t, dt)

    def codegen(context, builder, signature, args):
        i8p, dp = ir.IntType(8).as_pointer(), ir.DoubleType().as_pointer()
        fnty = ir.FunctionType(ir.IntType(32), [i8p, dp, dp, dp, dp, dp])
        fptr = builder.inttoptr(args[0], fnty.as_pointer())
        return builder.call(fptr, [builder.inttoptr(args[1], i8p)] + [builder.inttoptr(a, dp) for a in args[2:]])

    return sig, codegen


@intrinsic
def _c_line_vec(typingctx, fn, line, i, out):
    """``int f(MoorDynLine, unsigned int i, double out[3])`` (MoorDyn_GetLineNodePos / ...NodeTen) at ``fn``."""
    sig = types.int32(fn, line, i, out)

    def codegen(context, builder, signature, args):
        i8p, dp = ir.IntType(8).as_pointer(), ir.DoubleType().as_pointer()
        fnty = ir.FunctionType(ir.IntType(32), [i8p, ir.IntType(32), dp])
        fptr = builder.inttoptr(args[0], fnty.as_pointer())
        return builder.call(fptr, [builder.inttoptr(args[1], i8p), builder.trunc(args[2], ir.IntType(32)),
                                   builder.inttoptr(args[3], dp)])

    return sig, codegen


@njit(cache=True)
def moordyn_step(layout, state, fairleads_body, x, R, t, dt, moor_force):  # pragma: no cover - compiled
    """MoorDyn over t -> t + dt (its own sub-steps) with the fairleads on the chord from their positions at the
    start (scratch) to those at the new pose x (rotation R); the point forces summed into the held mooring force
    about the reference point (earth axes); fairlead tensions |f|, anchor tensions (first segment) and node
    positions into the outputs. The formulas of :meth:`fowt.mooring.dynamic.MoorDynSystem.step`.

    layout, state: as :func:`platform_step` (the I_MD_* slots, the MoorDyn outputs and scratch in state).
    fairleads_body: (n, 3) the fairleads in body axes. x, R: the new pose and its rotation. t, dt: the step.
    moor_force: (out, 6) the mooring force and moment about the reference point (earth axes)."""
    n, nn, out, scr = layout[I_MD], layout[I_MD_NN], layout[I_MD_OUT], layout[I_MD_SCR]
    x0, x1, v, f, tt, buf = scr, scr + 3 * n, scr + 6 * n, scr + 9 * n, scr + 12 * n, scr + 12 * n + 2
    arm = np.empty((n, 3))
    for j in range(n):
        for k in range(3):
            a = R[k, 0] * fairleads_body[j, 0] + R[k, 1] * fairleads_body[j, 1] + R[k, 2] * fairleads_body[j, 2]
            arm[j, k] = a
            p = x[k] + a
            state[x1 + 3 * j + k] = p
            state[v + 3 * j + k] = (p - state[x0 + 3 * j + k]) / dt
    state[tt] = t
    state[tt + 1] = dt
    base = state.ctypes.data
    err = _c_step(layout[I_MD_STEP], layout[I_MD_SYS], base + 8 * x0, base + 8 * v, base + 8 * f, base + 8 * tt,
                  base + 8 * (tt + 1))
    if err != 0:
        state[S_STATUS] = MOORDYN_FAILED
        return
    F = np.zeros(6)
    for j in range(n):
        fx, fy, fz = state[f + 3 * j], state[f + 3 * j + 1], state[f + 3 * j + 2]
        F[0] += fx
        F[1] += fy
        F[2] += fz
        F[3] += arm[j, 1] * fz - arm[j, 2] * fy
        F[4] += arm[j, 2] * fx - arm[j, 0] * fz
        F[5] += arm[j, 0] * fy - arm[j, 1] * fx
        state[out + j] = math.sqrt(fx * fx + fy * fy + fz * fz)
        _c_line_vec(layout[I_MD_TEN], layout[I_MD_LINES + j], 0, base + 8 * buf)
        state[out + n + j] = math.sqrt(state[buf] * state[buf] + state[buf + 1] * state[buf + 1]
                                       + state[buf + 2] * state[buf + 2])
        for k in range(nn):
            _c_line_vec(layout[I_MD_POS], layout[I_MD_LINES + j], k, base + 8 * (out + 2 * n + 3 * (j * nn + k)))
    for i in range(3 * n):
        state[x0 + i] = state[x1 + i]
    for k in range(6):
        moor_force[k] = F[k]


@njit(cache=True)
def earth_velocity(x, R, vel):  # pragma: no cover - compiled
    """R (3, 3) at the pose of the rigid-body state x and the earth-axes velocity vel = (R v, R omega)."""
    euler_rotation(x[3], x[4], x[5], R)
    for i in range(3):
        vel[i] = R[i, 0] * x[6] + R[i, 1] * x[7] + R[i, 2] * x[8]
        vel[3 + i] = R[i, 0] * x[9] + R[i, 1] * x[10] + R[i, 2] * x[11]


@njit(cache=True)
def flex_rhs(y, load, Q, A_earth, M0, mass, g, rg, Io, spin, tower_const, dy):  # pragma: no cover - compiled
    """dy/dt of the platform's 12 states and the tower's 4 modal amplitudes and rates (y: x, q, q'; the
    equations of :mod:`fowt.coupling.flexible_tower`): the rigid body's right-hand side and mass matrix
    (:func:`fowt.struct._kernels.rigid_terms`) bordered with the modal cross terms Mc and the modal mass, the
    held load and generalised forces Q, gravity's coupling at the current attitude, the modal stiffness and
    damping. tower_const: the flexible tower's constants (fowt.coupling.flexible_tower TB_* layout). Returns
    False at the Euler-angle singularity."""
    nq = N_MODES
    rhs = np.empty(6)
    M6 = np.empty((6, 6))
    if not rigid_terms(y[:12], load, A_earth, M0, mass, rg, Io, spin, rhs, M6, dy):
        return False
    R = np.empty((3, 3))
    euler_rotation(y[3], y[4], y[5], R)
    gx, gy, gz = -g * R[2, 0], -g * R[2, 1], -g * R[2, 2]     # gravity in body axes
    n = 6 + nq
    M = np.empty((n, n))
    b = np.empty(n)
    for i in range(6):
        for j in range(6):
            M[i, j] = M6[i, j]
        for k in range(nq):
            M[i, 6 + k] = tower_const[TB_MC + nq * i + k]
            M[6 + k, i] = tower_const[TB_MC + nq * i + k]
        b[i] = rhs[i]
    dx_ = 0.0
    dy_ = 0.0
    for k in range(nq):
        for l in range(nq):
            M[6 + k, 6 + l] = tower_const[TB_MQ + nq * k + l]
        if k < 2:
            dx_ += tower_const[TB_S + k] * y[12 + k]
        else:
            dy_ += tower_const[TB_S + k] * y[12 + k]
    # the weight's moment of the first-moment shift D = (dx_, dy_, 0): D x g_b
    b[3] += dy_ * gz
    b[4] -= dx_ * gz
    b[5] += dx_ * gy - dy_ * gx
    for k in range(nq):
        s = Q[k] + tower_const[TB_S + k] * (gx if k < 2 else gy)
        for l in range(nq):
            s -= tower_const[TB_KQ + nq * k + l] * y[12 + l] + tower_const[TB_CQ + nq * k + l] * y[12 + nq + l]
        b[6 + k] = s
    acc = np.empty(n)
    solve_dense(M, b, acc)
    for i in range(6):
        dy[6 + i] = acc[i]
    for k in range(nq):
        dy[12 + k] = y[12 + nq + k]
        dy[12 + nq + k] = acc[6 + k]
    return True


@njit(cache=True)
def flex_rk4(y, load, Q, A_earth, M0, mass, g, rg, Io, spin, tower_const, dt, y1):  # pragma: no cover - compiled
    """One classical RK4 step of :func:`flex_rhs` (loads held), as :func:`fowt.struct._kernels.rigid_rk4`:
    returns 0, 1 at the Euler-angle singularity, 2 when the new state is not finite or |pitch| >= 90 deg."""
    n = y.shape[0]
    k1, k2, k3, k4 = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    ys = np.empty(n)
    if not flex_rhs(y, load, Q, A_earth, M0, mass, g, rg, Io, spin, tower_const, k1):
        return 1
    for i in range(n):
        ys[i] = y[i] + 0.5 * dt * k1[i]
    if not flex_rhs(ys, load, Q, A_earth, M0, mass, g, rg, Io, spin, tower_const, k2):
        return 1
    for i in range(n):
        ys[i] = y[i] + 0.5 * dt * k2[i]
    if not flex_rhs(ys, load, Q, A_earth, M0, mass, g, rg, Io, spin, tower_const, k3):
        return 1
    for i in range(n):
        ys[i] = y[i] + dt * k3[i]
    if not flex_rhs(ys, load, Q, A_earth, M0, mass, g, rg, Io, spin, tower_const, k4):
        return 1
    ok = True
    for i in range(n):
        y1[i] = y[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        if not math.isfinite(y1[i]):
            ok = False
    if not ok or abs(y1[4]) >= 0.5 * np.pi:
        return 2
    return 0


@njit(cache=True)
def platform_step(constants, layout, state, aero_load, t, dt):  # pragma: no cover - compiled
    """Advance the platform state state[S_X:S_X+12] from t by dt under the held loads at (t, x): gravity +
    linear hydrostatics + Morison + additional + the held mooring force + aero; RK4 in ``substeps`` sub-steps
    with the Morison added mass; then the mooring at the new pose (if there are lines).

    constants: the float constants of :func:`pack` (its ``blob``): mass, g, tol, max_strain, rg (3), Io (3 x 3),
    mats (4, 6, 6) = rigid mass matrix (+ body added mass), hydrostatic restoring, additional stiffness,
    additional damping; vecs (2, 6) = hydrostatic F0, additional constant force; the Morison arrays, the
    mooring lines, the potential-flow and flexible-tower blocks, MoorDyn's body-frame fairleads.
    layout: the integer sizes, offsets and addresses of :func:`pack` (its ``iv``; I_* slots).
    state: the state vector (S_* layout), advanced in place.
    aero_load: the held aerodynamic load (6-vector about the reference point, earth axes), then (flexible
    tower) the tower modes' generalised forces.
    t, dt: the time at the start of the step and the step (s).

    On status OK or a mooring status, state holds the new x, the body time, the earth-axes velocity and (status
    OK) the mooring warm start H, V, the mooring force and the tensions; on SINGULAR / DIVERGED, x is unchanged
    and state[S_FAIL:S_FAIL+6] holds the failed pose, state[S_TIME] the time of the failing sub-step."""
    nc, ns, m, n_seg, substeps = layout[I_NC], layout[I_NS], layout[I_M], layout[I_NSEG], layout[I_SUB]
    mass, g, tol, max_strain = constants[0], constants[1], constants[2], constants[3]
    o = 4
    rg = constants[o:o + 3]
    o += 3
    Io = constants[o:o + 9].reshape((3, 3))
    o += 9
    mats = constants[o:o + 144].reshape((4, 6, 6))
    o += 144
    vecs = constants[o:o + 12].reshape((2, 6))
    o += 12
    comp = constants[o:o + N_COMP * nc].reshape((nc, N_COMP))
    o += N_COMP * nc
    ws = constants[o:o + layout[I_NWS]]    # N_WS scalars, then an irregular sea's kinematics grid (caches in place)
    o += layout[I_NWS]
    strips = constants[o:o + 6 * ns].reshape((ns, 6))
    o += 6 * ns
    hp = constants[o:o + N_HP]
    o += N_HP
    fair_b = constants[o:o + 3 * m].reshape((m, 3))
    o += 3 * m
    anchors = constants[o:o + 3 * m].reshape((m, 3))
    o += 3 * m
    L = constants[o:o + m]
    w = constants[o + m:o + 2 * m]
    EA = constants[o + 2 * m:o + 3 * m]
    cb = constants[o + 3 * m:o + 4 * m]
    o += 4 * m
    pot = layout[I_POT] != 0
    ne, nr = layout[I_NE], layout[I_NR]
    a_inf = constants[o:o + 36].reshape((6, 6))
    o += 36
    exc = constants[o:o + 13 * ne].reshape((ne, 13))
    o += 13 * ne
    Phi = constants[o:o + nr * nr].reshape((nr, nr))
    o += nr * nr
    G0 = constants[o:o + 6 * nr].reshape((nr, 6))
    o += 6 * nr
    G1 = constants[o:o + 6 * nr].reshape((nr, 6))
    o += 6 * nr
    Cr = constants[o:o + 6 * nr].reshape((6, nr))
    zr = state[layout[I_OR]:layout[I_OR] + nr]
    x = state[S_X:S_X + 12]
    spin = state[S_SPIN:S_SPIN + 3]
    moor_force = state[S_MF:S_MF + 6]
    vel = state[S_VEL:S_VEL + 6]
    H = state[S_LINES:S_LINES + m]
    V = state[S_LINES + m:S_LINES + 2 * m]
    tension = state[S_LINES + 2 * m:S_LINES + 3 * m]
    # -- loads at (t, x) --------------------------------------------------------------------------------------
    q = x[:6].copy()
    R = np.empty((3, 3))
    nu = np.empty(6)
    earth_velocity(x, R, nu)
    fm = np.empty(6)
    A = np.empty((6, 6))
    morison_loads(comp, ws, strips, hp, q, nu, t, fm, A, True)
    load = np.empty(6)
    fp = np.zeros(6)
    if pot:
        # potential flow: wave excitation at the mean position (the sea's ramp) - radiation states; A_inf
        fr = np.empty(6)
        r_t, _ = wave_ramp(ws, t)
        excitation_force(exc, r_t, t, fp)
        radiation_force(Cr, zr, fr)
        for i in range(6):
            fp[i] += fr[i]
            for j in range(6):
                A[i, j] += a_inf[i, j]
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
        load[i] = (((grav[i] + hs) + fm[i]) + ad + moor_force[i]) + aero_load[i]
        if pot:
            load[i] += fp[i]
    # -- rigid body --------------------------------------------------------------------------------------------
    h = dt / substeps
    x_new = np.empty(12)
    tb = state[S_TIME]
    if layout.shape[0] > I_TW and layout[I_TW] != 0:
        # with the flexible tower: 6 + 4 DoFs in one mass matrix (fowt.coupling.flexible_tower)
        o_tw = layout[I_TW]
        tcon = constants[layout[I_TWB]:layout[I_TWB] + TB_SIZE]
        n_y = 12 + 2 * N_MODES
        ya = np.empty(n_y)
        for i in range(12):
            ya[i] = x[i]
        for i in range(2 * N_MODES):
            ya[12 + i] = state[o_tw + TW_Q + i]
        y_new = np.empty(n_y)
        for _ in range(substeps):
            status = flex_rk4(ya, load, aero_load[6:6 + N_MODES], A, mats[0], mass, g, rg, Io, spin, tcon, h, y_new)
            if status != 0:
                state[S_STATUS] = status
                state[S_TIME] = tb
                for i in range(6):
                    state[S_FAIL + i] = y_new[i]
                return
            tb = tb + h
            for i in range(n_y):
                ya[i] = y_new[i]
        for i in range(12):
            x_new[i] = ya[i]
        for i in range(2 * N_MODES):
            state[o_tw + TW_Q + i] = ya[12 + i]
        substeps = 0
    xa = x.copy()
    for _ in range(substeps):
        status = rigid_rk4(xa, load, A, mats[0], mass, rg, Io, spin, h, x_new)
        if status != 0:
            state[S_STATUS] = status
            state[S_TIME] = tb
            for i in range(6):
                state[S_FAIL + i] = x_new[i]          # the failed pose, for the message
            return
        tb = tb + h
        for i in range(12):
            xa[i] = x_new[i]
    state[S_TIME] = tb
    state[S_STATUS] = OK
    for i in range(12):
        x[i] = x_new[i]
    earth_velocity(x, R, vel)
    if pot:
        radiation_advance(Phi, G0, G1, zr, nu, vel)
    # the wave elevation at the new pose and t + dt (the next output row's, read back by the slot)
    state[S_ETA] = wave_elevation(comp, ws, x[0], x[1], t + dt) if hp[H_WAVES] != 0.0 else 0.0
    # -- mooring at the new pose -------------------------------------------------------------------------------
    if layout.shape[0] > I_MD and layout[I_MD] != 0:
        n_md = layout[I_MD]
        moordyn_step(layout, state, constants[constants.shape[0] - 3 * n_md:].reshape((n_md, 3)), x, R, t, dt,
                     moor_force)
        return
    if m == 0:
        return
    q1 = x[:6].copy()
    for j in range(m):
        d2 = 0.0
        for k in range(3):
            p = q1[k] + R[k, 0] * fair_b[j, 0] + R[k, 1] * fair_b[j, 1] + R[k, 2] * fair_b[j, 2]
            d2 += (p - anchors[j, k]) ** 2
        if math.sqrt(d2) > L[j] * (1.0 + max_strain):
            state[S_STATUS] = OVERSTRETCH
            return
    Hw = H.copy()
    Vw = V.copy()
    f = np.empty(6)
    out = np.zeros((m, 2))
    geo = np.empty((m, 6))
    _system(q1, fair_b, anchors, L, w, EA, cb, n_seg, Hw, Vw, tol, 50, f, out, geo)
    for j in range(m):
        if out[j, 0] < 0.0:
            state[S_STATUS] = MOORING_FALLBACK
            return
    for j in range(m):
        H[j] = Hw[j]
        V[j] = Vw[j]
        tension[j] = math.hypot(Hw[j], Vw[j])
    for k in range(6):
        moor_force[k] = f[k]


@njit(cache=True)
def row_ok(vec, bound_index, bound_value):  # pragma: no cover - compiled
    """True when every value of the output row is finite and none exceeds its blow-up bound (loop guard)."""
    for i in range(vec.shape[0]):
        if not math.isfinite(vec[i]):
            return False
    for k in range(bound_index.shape[0]):
        if abs(vec[bound_index[k]]) > bound_value[k]:
            return False
    return True


def _refresh_cache() -> None:
    """Flush the on-disk cache of :func:`platform_step` when the source of a module it composes changed (numba
    only checks the caller's own file)."""
    from fowt._jit import flush_cache_when_callees_change
    from fowt.hydro import _kernel as hk
    from fowt.hydro import _potential_kernel as hp
    from fowt.mooring import _kernel as mk
    from fowt.struct import _kernels as sk
    from fowt.coupling import flexible_tower as ft
    from fowt import geometry

    flush_cache_when_callees_change((platform_step, flex_rk4, flex_rhs, earth_velocity), (hk, hp, mk, sk, ft, geometry),
                                    "_platform_kernel")


_refresh_cache()
