"""Compiled right-hand side, RK4 step and time march of the reduced-order model (numba, nopython).

Why compiled: the issue's target is a real-time factor >= 1000 at dt = 0.01 s, i.e. 10 us per step for four
right-hand-side evaluations (each: ~60 Morison strips, a trilinear mooring lookup, two bilinear rotor-table
lookups, an 8 x 8 mass solve) plus one controller call; one call of the Python controller alone costs more
than that (``benchmarks/reduced_rtf.py`` measures both). The equations are documented in
:mod:`fowt.reduced.model`; this module only evaluates them on flat arrays.

State x (N_STATE = 19, then the radiation states if any): platform q (6: surge, sway, heave, roll, pitch,
yaw), q_dot (6), tower fore-aft modal coordinate and rate, tower side-side modal coordinate and rate, rotor
speed, blade pitch and pitch rate.
Inputs u: generator torque (N m, HSS), pitch command (rad). Disturbances d (N_DIST = 9): hub-height wind speed
(m/s), wave elevation eta (m) at the origin x = y = 0 (the undisplaced centreline) and its rate (m/s), and an
external load on the platform (force N, moment N m about the reference point, earth axes), e.g. loads measured on a rig.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numba.extending import register_jitable

from fowt import _jit
from fowt.control.baseline import baseline_update, torque_law_scalar
from fowt.geometry import euler_rotation_entries

N_STATE = 19
N_GEN = 8          # generalised coordinates: 6 platform + tower fore-aft + tower side-side
N_DIST = 9
N_AUX = 6          # thrust, aero torque, rotor-normal relative wind, ct, cq, tsr
I_TFA, I_TSS, I_OMEGA, I_PITCH, I_PITCH_RATE = 12, 14, 16, 17, 18

# scalar parameter slots (S array)
S_MASS, S_CMX, S_CMY, S_CMZ, S_G = 0, 1, 2, 3, 4
S_RHO_AIR, S_AREA, S_RADIUS, S_COS_TILT = 5, 6, 7, 8
S_SHX, S_SHY, S_SHZ = 9, 10, 11                      # shaft unit vector, nacelle frame
S_HUBX, S_HUBY, S_HUBZ = 12, 13, 14                  # rotor apex relative to the tower top, nacelle frame
S_TOPZ = 15                                          # tower-top elevation in the body frame
S_ISPIN, S_ID, S_NGB, S_ETAGB = 16, 17, 18, 19
S_PHI_FA, S_DPHI_FA, S_PHI_SS, S_DPHI_SS = 20, 21, 22, 23
S_WA, S_ZA = 24, 25                                  # pitch actuator natural frequency (rad/s), damping
S_WAVE_W, S_WAVE_C, S_WAVE_S = 26, 27, 28            # wave frequency, cos / sin of the heading
S_KEEL_P, S_KEEL_AX, S_KEEL_CD, S_KEEL_W = 29, 30, 31, 32
S_WIND_C, S_WIND_S = 33, 34
S_AERO, S_LOCKED = 35, 36
S_WAVE_K = 37                                        # wave number (rad/m)
N_SCALARS = 40


# the controller package's pure update functions, compiled here (fowt.control itself does not need numba)
register_jitable(torque_law_scalar)
if not _jit.KERNELS:    # these kernels compile even with FOWT_KERNELS=0, so they need fowt.geometry's helper too
    register_jitable(euler_rotation_entries)
_baseline_update = njit(cache=True)(baseline_update)


@njit(cache=True, fastmath=True)
def _bilinear(table, x0, dx, nx, y0, dy, ny, x, y):
    """Bilinear interpolation on a uniform grid, clamped to it (x: rows, y: columns)."""
    fx = (x - x0) / dx
    fy = (y - y0) / dy
    fx = min(max(fx, 0.0), nx - 1.0)
    fy = min(max(fy, 0.0), ny - 1.0)
    i = min(int(fx), nx - 2)
    j = min(int(fy), ny - 2)
    a = fx - i
    b = fy - j
    return ((1 - a) * (1 - b) * table[i, j] + a * (1 - b) * table[i + 1, j] + (1 - a) * b * table[i, j + 1]
            + a * b * table[i + 1, j + 1])


@njit(cache=True, fastmath=True)
def _cell(v, start, step, count):
    s = (v - start) / step
    i = min(max(int(math.floor(s)), 0), int(count) - 2)
    return i, s - i


@njit(cache=True, fastmath=True)
def _trilinear6(table, axes, x, y, z, out):
    """6-vector trilinear interpolation on a uniform grid; linear extrapolation from the edge cells.
    axes: (3, 3) rows (start, step, count). Adds into ``out``."""
    i, fi = _cell(x, axes[0, 0], axes[0, 1], axes[0, 2])
    j, fj = _cell(y, axes[1, 0], axes[1, 1], axes[1, 2])
    k, fk = _cell(z, axes[2, 0], axes[2, 1], axes[2, 2])
    for di in range(2):
        wi = fi if di else 1.0 - fi
        for dj in range(2):
            wj = fj if dj else 1.0 - fj
            for dk in range(2):
                w = wi * wj * (fk if dk else 1.0 - fk)
                for c in range(6):
                    out[c] += w * table[i + di, j + dj, k + dk, c]


@njit(cache=True, fastmath=True)
def rhs(x, u, d, S, Minv, K, C, F0, Io, strips, moor_axes, moor, rot_axes, ct_tab, cq_tab, Ar, Br, Cr, dx,
        aux):
    """dx/dt of the reduced model (see the module docstring); aux <- thrust, torque, wind, ct, cq, tsr."""
    q0, q1, q2, q3, q4, q5 = x[0], x[1], x[2], x[3], x[4], x[5]
    w0, w1, w2 = x[9], x[10], x[11]                 # angular velocity ~ Euler rates (small rotations)
    et, etd, es, esd = x[12], x[13], x[14], x[15]
    omega = x[16]
    pitch = x[17] if S[S_WA] > 0.0 else u[1]
    Q = np.zeros(N_GEN)     # (small fixed-size temporaries: numba keeps them cheap)
    # rotation body -> earth, R = Rz(yaw) Ry(pitch) Rx(roll)
    R00, R01, R02, R10, R11, R12, R20, R21, R22 = euler_rotation_entries(q3, q4, q5)
    # gravity through the (rigid) centre of mass: F = -m g e_z, M = (R r_g) x F
    m = S[S_MASS]
    W = m * S[S_G]
    rgx = R00 * S[S_CMX] + R01 * S[S_CMY] + R02 * S[S_CMZ]
    rgy = R10 * S[S_CMX] + R11 * S[S_CMY] + R12 * S[S_CMZ]
    rgz = R20 * S[S_CMX] + R21 * S[S_CMY] + R22 * S[S_CMZ]
    Q[2] -= W
    Q[3] += -rgy * W
    Q[4] += rgx * W
    # quadratic rigid-body inertia terms: -m w x (w x r_g), -w x (I_O w)
    wr0 = w1 * rgz - w2 * rgy
    wr1 = w2 * rgx - w0 * rgz
    wr2 = w0 * rgy - w1 * rgx
    Q[0] -= m * (w1 * wr2 - w2 * wr1)
    Q[1] -= m * (w2 * wr0 - w0 * wr2)
    Q[2] -= m * (w0 * wr1 - w1 * wr0)
    Iw0 = Io[0, 0] * w0 + Io[0, 1] * w1 + Io[0, 2] * w2
    Iw1 = Io[1, 0] * w0 + Io[1, 1] * w1 + Io[1, 2] * w2
    Iw2 = Io[2, 0] * w0 + Io[2, 1] * w1 + Io[2, 2] * w2
    Q[3] -= w1 * Iw2 - w2 * Iw1
    Q[4] -= w2 * Iw0 - w0 * Iw2
    Q[5] -= w0 * Iw1 - w1 * Iw0
    # Morison strips at their undisplaced depths under the platform's displaced centreline; the wave there from
    # (eta, eta_dot) at x = y = 0 by the phase shift k p of the one regular component (p: offset along the
    # heading): eta(p) = cos(kp) eta - sin(kp) eta' / w, eta'(p) = w sin(kp) eta + cos(kp) eta'
    ww = S[S_WAVE_W]
    cb, sb = S[S_WAVE_C], S[S_WAVE_S]
    kp = S[S_WAVE_K] * (q0 * cb + q1 * sb)
    ckp, skp = math.cos(kp), math.sin(kp)
    eta = ckp * d[1] - skp * d[2] / ww
    etad = ww * skp * d[1] + ckp * d[2]
    for i in range(strips.shape[1]):
        z = strips[0, i]
        uh = ww * strips[3, i] * eta
        ah = ww * strips[3, i] * etad
        rx = uh * cb - (x[6] + x[10] * z)
        ry = uh * sb - (x[7] - x[9] * z)
        speed = math.sqrt(rx * rx + ry * ry)
        fx = strips[1, i] * ah * cb + strips[2, i] * speed * rx
        fy = strips[1, i] * ah * sb + strips[2, i] * speed * ry
        fz = strips[5, i] * eta
        Q[0] += fx
        Q[1] += fy
        Q[2] += fz
        Q[3] -= z * fy
        Q[4] += z * fx
    # keel: dynamic pressure, axial diffraction and axial drag
    wk = S[S_KEEL_W] * etad - x[8]
    Q[2] += S[S_KEEL_P] * eta + S[S_KEEL_AX] * eta + S[S_KEEL_CD] * abs(wk) * wk
    # mooring: table on (surge, heave, pitch); the other DoFs through the linear stiffness in K
    _trilinear6(moor, moor_axes, q0, q2, q4, Q)
    # external (measured) loads
    for c in range(6):
        Q[c] += d[3 + c]
    # rotor geometry: shaft and hub from the platform attitude and the tower-top deflection and rotation
    ax, ay = -S[S_DPHI_SS] * es, S[S_DPHI_FA] * et          # tower-top rotation (small), nacelle -> body
    axd, ayd = -S[S_DPHI_SS] * esd, S[S_DPHI_FA] * etd
    shx, shy, shz = S[S_SHX], S[S_SHY], S[S_SHZ]
    hx, hy, hz = S[S_HUBX], S[S_HUBY], S[S_HUBZ]
    ebx = shx + ay * shz                                    # e_b = e_n + a x e_n
    eby = shy - ax * shz
    ebz = shz + ax * shy - ay * shx
    htx = hx + ay * hz                                      # hub relative to the tower top, body axes
    hty = hy - ax * hz
    htz = hz + ax * hy - ay * hx
    hvx = ayd * hz
    hvy = -axd * hz
    hvz = axd * hy - ayd * hx
    rbx = S[S_PHI_FA] * et + htx
    rby = S[S_PHI_SS] * es + hty
    rbz = S[S_TOPZ] + htz
    vbx = S[S_PHI_FA] * etd + hvx
    vby = S[S_PHI_SS] * esd + hvy
    vbz = hvz
    ex = R00 * ebx + R01 * eby + R02 * ebz                  # to earth axes
    ey = R10 * ebx + R11 * eby + R12 * ebz
    ez = R20 * ebx + R21 * eby + R22 * ebz
    rx = R00 * rbx + R01 * rby + R02 * rbz
    ry = R10 * rbx + R11 * rby + R12 * rbz
    rz = R20 * rbx + R21 * rby + R22 * rbz
    # rotor: relative wind normal to the rotor, thrust and torque from the Ct/Cq tables
    thrust = 0.0
    torque = 0.0
    un = 0.0
    ct = 0.0
    cq = 0.0
    tsr = 0.0
    if S[S_AERO] > 0.0:
        vx = x[6] + (w1 * rz - w2 * ry) + R00 * vbx + R01 * vby + R02 * vbz
        vy = x[7] + (w2 * rx - w0 * rz) + R10 * vbx + R11 * vby + R12 * vbz
        vz = x[8] + (w0 * ry - w1 * rx) + R20 * vbx + R21 * vby + R22 * vbz
        U = d[0]
        un = (U * S[S_WIND_C] - vx) * ex + (U * S[S_WIND_S] - vy) * ey - vz * ez
        vb = un / S[S_COS_TILT]                         # the wind the BEM tables refer to (as the full model)
        tsr = omega * S[S_RADIUS] / max(abs(vb), 0.1)
        ct = _bilinear(ct_tab, rot_axes[0], rot_axes[1], int(rot_axes[2]), rot_axes[3], rot_axes[4],
                       int(rot_axes[5]), pitch, tsr)
        cq = _bilinear(cq_tab, rot_axes[0], rot_axes[1], int(rot_axes[2]), rot_axes[3], rot_axes[4],
                       int(rot_axes[5]), pitch, tsr)
        qdyn = 0.5 * S[S_RHO_AIR] * S[S_AREA] * vb * abs(vb)
        thrust = qdyn * ct
        torque = qdyn * S[S_RADIUS] * cq
    # drivetrain I_D Omega' = Q - N M_gen / eta_gb (locked: Omega fixed, the generator balances Q)
    if S[S_LOCKED] > 0.0:
        domega = 0.0
    else:
        domega = (torque - S[S_NGB] * u[0] / S[S_ETAGB]) / S[S_ID]
    shaft_moment = torque - S[S_ISPIN] * domega          # what the drivetrain passes to the nacelle
    fx, fy, fz = thrust * ex, thrust * ey, thrust * ez
    h = S[S_ISPIN] * omega                              # spinning rotor: -w x (H e_shaft)
    Q[0] += fx
    Q[1] += fy
    Q[2] += fz
    Q[3] += ry * fz - rz * fy + shaft_moment * ex - h * (w1 * ez - w2 * ey)
    Q[4] += rz * fx - rx * fz + shaft_moment * ey - h * (w2 * ex - w0 * ez)
    Q[5] += rx * fy - ry * fx + shaft_moment * ez - h * (w0 * ey - w1 * ex)
    # tower modes: generalised forces of the hub load (body axes) at the tower top
    fbx = R00 * fx + R10 * fy + R20 * fz
    fby = R01 * fx + R11 * fy + R21 * fz
    fbz = R02 * fx + R12 * fy + R22 * fz
    mtx = hty * fbz - htz * fby + shaft_moment * ebx
    mty = htz * fbx - htx * fbz + shaft_moment * eby
    Q[6] += S[S_PHI_FA] * fbx + S[S_DPHI_FA] * mty
    Q[7] += S[S_PHI_SS] * fby - S[S_DPHI_SS] * mtx
    spin = domega
    # linear terms: hydrostatics, additional stiffness and damping, linear mooring (sway, roll, yaw), tower
    g = np.empty(N_GEN)
    gd = np.empty(N_GEN)
    for c in range(6):
        g[c] = x[c]
        gd[c] = x[6 + c]
    g[6], g[7], gd[6], gd[7] = et, es, etd, esd
    # radiation (Cummins convolution as fitted state space): z' = Ar z + Br g', F = -Cr z
    nr = Ar.shape[0]
    for r in range(nr):
        acc = 0.0
        for c in range(nr):
            acc += Ar[r, c] * x[N_STATE + c]
        for c in range(N_GEN):
            acc += Br[r, c] * gd[c]
        dx[N_STATE + r] = acc
    for r in range(N_GEN):
        for c in range(nr):
            Q[r] -= Cr[r, c] * x[N_STATE + c]
    for r in range(N_GEN):
        acc = F0[r] + Q[r]
        for c in range(N_GEN):
            acc -= K[r, c] * g[c] + C[r, c] * gd[c]
        Q[r] = acc
    for r in range(N_GEN):
        acc = 0.0
        for c in range(N_GEN):
            acc += Minv[r, c] * Q[c]
        if r < 6:
            dx[6 + r] = acc
        elif r == 6:
            dx[13] = acc
        else:
            dx[15] = acc
    for c in range(6):
        dx[c] = x[6 + c]
    dx[12] = etd
    dx[14] = esd
    dx[16] = spin
    if S[S_WA] > 0.0:
        dx[17] = x[18]
        dx[18] = S[S_WA] ** 2 * (u[1] - x[17]) - 2.0 * S[S_ZA] * S[S_WA] * x[18]
    else:
        dx[17] = 0.0
        dx[18] = 0.0
    aux[0], aux[1], aux[2], aux[3], aux[4], aux[5] = thrust, torque, un, ct, cq, tsr


@njit(cache=True, fastmath=True)
def rk4_step(x, u, d0, d1, dt, S, Minv, K, C, F0, Io, strips, moor_axes, moor, rot_axes, ct_tab, cq_tab,
             Ar, Br, Cr, xout, aux):
    """Classical RK4 over one step with u held; disturbances d0 at t and d1 at t + dt (linear in between).
    aux: the auxiliary outputs at the start of the step."""
    n = x.size
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    xs = np.empty(n)
    dm = 0.5 * (d0 + d1)
    tmp = np.empty(N_AUX)
    rhs(x, u, d0, S, Minv, K, C, F0, Io, strips, moor_axes, moor, rot_axes, ct_tab, cq_tab, Ar, Br, Cr, k1, aux)
    for i in range(n):
        xs[i] = x[i] + 0.5 * dt * k1[i]
    rhs(xs, u, dm, S, Minv, K, C, F0, Io, strips, moor_axes, moor, rot_axes, ct_tab, cq_tab, Ar, Br, Cr, k2, tmp)
    for i in range(n):
        xs[i] = x[i] + 0.5 * dt * k2[i]
    rhs(xs, u, dm, S, Minv, K, C, F0, Io, strips, moor_axes, moor, rot_axes, ct_tab, cq_tab, Ar, Br, Cr, k3, tmp)
    for i in range(n):
        xs[i] = x[i] + dt * k3[i]
    rhs(xs, u, d1, S, Minv, K, C, F0, Io, strips, moor_axes, moor, rot_axes, ct_tab, cq_tab, Ar, Br, Cr, k4, tmp)
    for i in range(n):
        xout[i] = x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    if S[S_WA] <= 0.0:
        xout[I_PITCH] = u[1]


@njit(cache=True)
def controller_call(t, dt, x, cstate, kc, mode, u_fixed, u):
    """Controller at time t: mode 0 fixed (u = u_fixed), 1 baseline (cstate: time, filtered speed,
    integrator, last torque, last pitch, last_time_vs, last_time_pc, initialised flag; kc: kernel constants)."""
    if mode == 0:
        u[0] = u_fixed[0]
        u[1] = u_fixed[1]
        return
    w = x[I_OMEGA] * kc_ngb(kc)
    pitch_meas = x[I_PITCH]
    if cstate[7] < 0.5:
        dt_filter = 0.0
        cstate[0] = t - dt
        cstate[1] = w
        cstate[7] = 1.0
    else:
        dt_filter = t - cstate[0]
    torque, pitch, tvs, tpc, integ, filt = _baseline_update(
        t, dt_filter, w, cstate[1], pitch_meas, cstate[3], cstate[4], cstate[5], cstate[6], cstate[2],
        (kc[0], kc[1], kc[2], kc[3], kc[4], kc[5], kc[6], kc[7], kc[8], kc[9], kc[10], kc[11], kc[12], kc[13],
         kc[14], kc[15], kc[16], kc[17], kc[18], kc[19], kc[20], kc[21], kc[22]))
    cstate[0] = t
    cstate[1] = filt
    cstate[2] = integ
    cstate[3] = torque
    cstate[4] = pitch
    cstate[5] = tvs
    cstate[6] = tpc
    u[0] = torque
    u[1] = pitch


@njit(cache=True)
def kc_ngb(kc):
    """Gearbox ratio stored after the controller constants."""
    return kc[23]


@njit(cache=True)
def march(x0, t0, dt, n, dist, mode, cstate, kc, u_fixed, S, Minv, K, C, F0, Io, strips, moor_axes, moor,
          rot_axes, ct_tab, cq_tab, Ar, Br, Cr, out_x, out_u, out_aux):
    """n fixed steps from x0 at t0; dist (n + 1, 3) disturbances at the step times. Writes the state, inputs
    and auxiliary outputs at the start of every step (rows 0..n-1) and returns the final state."""
    x = x0.copy()
    xn = np.empty(x.size)
    u = np.zeros(2)
    aux = np.empty(N_AUX)
    for k in range(n):
        t = t0 + k * dt
        controller_call(t, dt, x, cstate, kc, mode, u_fixed, u)
        if S[S_WA] <= 0.0:
            x[I_PITCH] = u[1]
        rk4_step(x, u, dist[k], dist[k + 1], dt, S, Minv, K, C, F0, Io, strips, moor_axes, moor, rot_axes,
                 ct_tab, cq_tab, Ar, Br, Cr, xn, aux)
        for i in range(x.size):
            out_x[k, i] = x[i]
        out_u[k, 0] = u[0]
        out_u[k, 1] = u[1]
        for i in range(N_AUX):
            out_aux[k, i] = aux[i]
        for i in range(x.size):
            x[i] = xn[i]
        if not (abs(x[4]) < 1.0 and abs(x[3]) < 1.0 and math.isfinite(x[0]) and math.isfinite(x[16])):
            return x, k + 1
    return x, n


def _refresh_cache() -> None:
    """Flush the disk cache of the kernels that compile other modules' functions into themselves (the rotation
    of fowt.geometry, the controller of fowt.control.baseline) when those changed (numba checks only this
    file)."""
    from fowt import geometry
    from fowt._jit import flush_cache_when_callees_change
    from fowt.control import baseline

    flush_cache_when_callees_change((rhs, rk4_step, march, controller_call), (geometry, baseline), "_kernel")


_refresh_cache()
