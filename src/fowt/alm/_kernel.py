"""Compiled (numba) kernels of the actuator line and the engineering inflow: one call per stage and step.

Measured first (``benchmarks/coupled_engineering.py``, OC3 case 1, dt = 0.01 s): the vectorised numpy path spent
about 1.1 ms per step on the point kinematics, 1.1 ms on the forces and integrals and 0.5 ms on the inflow
sampling, on arrays of only 3 blades x 50 points: dozens of small numpy calls, each a few microseconds of
call overhead. The same arithmetic in a few compiled loops takes a few microseconds per stage, so the coupled
slots (:class:`fowt.coupling.components.ActuatorRotor`, :class:`fowt.coupling.engineering.EngineeringFlow`)
call these kernels on preallocated workspaces; the numpy formulation in :mod:`fowt.alm.line`,
:mod:`fowt.alm.bem` and :mod:`fowt.coupling.engineering` stays the reference (``FOWT_KERNELS=0``,
:mod:`fowt._jit`, selects it), and ``tests/alm/test_alm_kernels.py`` checks that both agree to round-off.

The kernels are pure functions of plain float arrays (no Python objects), written in the formulas and order
of the numpy path so that they agree to round-off:

* :func:`rotor_kinematics`: positions and velocities of all actuator points from the platform pose and
  velocity, azimuth, rotor speed, pitch, nacelle yaw and the blade deflections (see :mod:`fowt.alm.line`).
* :func:`rotor_forces`: velocity triangle, polar look-up, tip/hub factors, blade-element and drag forces,
  pitch-axis moments with the Theodorsen pitch-rate term and the integrated rotor loads.
* :func:`bem_induction`: the steady BEM induction (Ning 2014 residual, bracketed Illinois solve) of
  :mod:`fowt.alm.bem` for the engineering inflow.
* :func:`engineering_sample`: power-law shear or a turbulent box (:func:`box_velocity`, Taylor's frozen
  turbulence, trilinear), tower shadow (potential flow) and BEM induction at points.

The polar look-up uses the union angle grid of :class:`fowt.alm.airfoils.AirfoilTable` plus a uniform bucket
index over it (built once), so locating an angle costs O(1) and interpolates exactly as ``searchsorted`` does.
"""

from __future__ import annotations

import math

import numpy as np

from fowt import _jit
from fowt._jit import kernel
from fowt.geometry import euler_rotation

from fowt.alm.unsteady import begin as UA_begin
from fowt.alm.unsteady import section as UA_section

_TINY = 1e-12
_TWO_PI = 2.0 * math.pi
_PRANDTL_ONE = 2.0 / math.pi * math.acos(0.0)

# ------------------------------------------------------------------------------------------- layout constants
# kinematics workspace ``rotor_vectors`` (RV_*) rows (each a 3-vector); roots, frames (x_c, y_c, z_c per blade)
# and gravity follow
RV_APEX, RV_SHAFT, RV_TOWER_TOP, RV_TOWER_AXIS, RV_REF, RV_RN = 0, 1, 2, 3, 4, 5   # RV_RN: 3 rows (R_n)
RV_MONITOR, RV_HUB_VEL, RV_TOWER_BASE = 8, 9, 10
RV_ROOTS = 11                                     # then B rows of roots, 3 B rows of frames, B rows of gravity
# constants ``kinematics_const`` (KC_*) of the kinematics
KC_TOWER_TOP, KC_TILT, KC_PRECONE, KC_HUB_RADIUS, KC_HUB_X, KC_HUB_Y, KC_HUB_Z, KC_VOFFSET, KC_TOWER_BASE = range(9)
KC_MON_X, KC_MON_Y, KC_MON_Z, KC_DEFLECTED_ALWAYS = 9, 10, 11, 12
KC_SIZE = 13
# the flexible tower's part of the kinematics ``tower_vector`` (fowt.coupling.flexible_tower): on/off, the modal
# amplitudes (fa1, fa2, ss1, ss2) and rates, the modes' tower-top deflection and slope (1/m), then per tower
# actuator point the four shapes' values there
TW_ON, TW_Q, TW_QD, TW_P, TW_S, TW_PHI = 0, 1, 5, 9, 13, 17
# per-section constants ``section_const`` (SC_*; columns): rows of the (n_sec_const, n) table
SC_DIST, SC_SPAN, SC_PREBEND, SC_SWEEP, SC_GA, SC_GB, SC_GC, SC_CHORD, SC_TWIST, SC_DR, SC_RADIUS = range(11)
SC_SIZE = 11
# section outputs ``section_out`` (SO_*) rows (n_blade_points,)
SO_PHI, SO_ALPHA, SO_W2, SO_CL, SO_CD, SO_CM, SO_FN, SO_FT, SO_FACTOR, SO_UA, SO_UT, SO_MOMENT = range(12)
SO_FLAP, SO_EDGE, SO_TORSION = 12, 13, 14        # point loads of the beams: fn dr, -ft dr, moment dr
SO_SIZE = 15
# integrals ``integral_out`` (IO_*) (scalars, then 3-vectors, then per-blade values)
IO_THRUST, IO_THRUST_X, IO_TORQUE, IO_POWER, IO_YAW, IO_TSR, IO_LSS_NORM = range(7)
IO_LSS, IO_ROTOR_FORCE, IO_TOTAL_FORCE, IO_LOAD_F, IO_LOAD_M = 7, 10, 13, 16, 19
IO_OOP = 22                                       # then B out-of-plane, B in-plane root moments
# force options ``force_options`` (FO_*)
FO_RHO, FO_TIP_MODE, FO_HUB_LOSS, FO_RATE_EFFECT, FO_TIP_RADIUS, FO_HUB_RADIUS, FO_WIND = range(7)
FO_SIZE = 7


def io_size(n_blades: int) -> int:
    return IO_OOP + 2 * n_blades


def rv_size(n_blades: int) -> int:
    return RV_ROOTS + 5 * n_blades


# ------------------------------------------------------------------------------------------------ helpers
def _locate(alpha, grid, bucket, b0, bscale):
    """Interval i of the union grid holding the wrapped angle a and the weight w (airfoils.AirfoilTable)."""
    a = alpha + math.pi
    if a < 0.0 or a >= _TWO_PI:
        a = a % _TWO_PI                              # np.mod semantics (the sign of the divisor)
    a = a - math.pi
    n = grid.shape[0]
    k = int((a - b0) * bscale)
    if k < 0:
        k = 0
    if k > bucket.shape[0] - 1:
        k = bucket.shape[0] - 1
    i = bucket[k]
    # searchsorted(side="right") - 1, clipped to [0, n - 2]
    while i < n - 1 and grid[i + 1] <= a:
        i += 1
    while i > 0 and grid[i] > a:
        i -= 1
    if i > n - 2:
        i = n - 2
    return i, (a - grid[i]) / (grid[i + 1] - grid[i])


def _prandtl(f):
    if f > 40.0:
        # exp(-f) < 1e-17 is below half an ulp of acos's pi/2: the same value as acos(0), without exp and acos
        return _PRANDTL_ONE
    if f < 0.0:
        f = 0.0
    e = math.exp(-f)
    if e > 1.0:
        e = 1.0
    return 2.0 / math.pi * math.acos(e)


def _bracket(x, xp, hint):
    """Interval index for np.interp: -1 left of xp[0] (or at it), n - 1 at or right of xp[-1], else lo with
    xp[lo] <= x < xp[lo + 1]; the search walks from ``hint`` (O(1) when the hint is close)."""
    n = xp.shape[0]
    if x <= xp[0]:
        return -1
    if x >= xp[n - 1]:
        return n - 1
    lo = min(max(hint, 0), n - 2)
    while xp[lo] > x:
        lo -= 1
    while xp[lo + 1] <= x:
        lo += 1
    return lo


def _interp_at(x, xp, fp, lo):
    """np.interp(x, xp, fp) in the interval of :func:`_bracket`."""
    if lo < 0:
        return fp[0]
    if lo >= xp.shape[0] - 1:
        return fp[xp.shape[0] - 1]
    slope = (fp[lo + 1] - fp[lo]) / (xp[lo + 1] - xp[lo])
    return slope * (x - xp[lo]) + fp[lo]


def _interp(x, xp, fp):
    """np.interp(x, xp, fp) for one x (xp increasing; constant extrapolation)."""
    n = xp.shape[0]
    if x <= xp[0]:
        return fp[0]
    if x >= xp[n - 1]:
        return fp[n - 1]
    lo, hi = 0, n - 1
    while hi - lo > 1:
        mid = (lo + hi) >> 1
        if xp[mid] <= x:
            lo = mid
        else:
            hi = mid
    slope = (fp[lo + 1] - fp[lo]) / (xp[lo + 1] - xp[lo])
    return slope * (x - xp[lo]) + fp[lo]


# --------------------------------------------------------------------------------------------- kinematics
def rotor_kinematics(kinematics_const, section_const, drag_s, n_nacelle, pose, vel, azimuth, omega, yaw_n, yaw_rate,
                     pitch, pitch_rate, flap, edge, torsion, flap_rate, edge_rate, torsion_rate, points,
                     blade_vectors, pitch_axis_state, rotor_vectors, tower_vector):
    """Point kinematics of :meth:`fowt.alm.line.ActuatorLine.kinematics` into the workspaces.

    The deflections (B, n) count only when one of flap, edge, torsion is non-zero (else the rigid blade of the
    numpy path). With the flexible tower (``tower_vector``) the nacelle frame is the platform's composed with
    the tower-top translation (u_fa, u_ss) and rotation (theta_fa about the platform's y, -theta_ss about its
    x), the rotor, nacelle and tower points move and their velocities take the modal rates.

    kinematics_const: the rotor's geometry constants (KC_* layout).
    section_const: the blade sections' constants (SC_SIZE, n) (SC_* rows).
    drag_s: the drag points' (nacelle, then tower) body-z stations (m).
    n_nacelle: the number of nacelle drag points (they come first among the drag points).
    pose, vel: the platform's pose (surge, sway, heave, roll, pitch, yaw) and its rate (6 each, earth axes).
    azimuth, omega: the rotor azimuth (rad) and speed (rad/s).
    yaw_n, yaw_rate: the nacelle yaw (rad) and its rate (rad/s).
    pitch, pitch_rate: the blade pitch angles and rates (B,).
    flap, edge, torsion, flap_rate, edge_rate, torsion_rate: the blade deflections and their rates (B, n).
    points (out, 4, N, 3): positions, velocities, velocity positions, body axis of the actuator points.
    blade_vectors (out, 3, Nb, 3): the blade points' e_n, e_t, e_b.
    pitch_axis_state (out, 4, Nb): the blade points' pitch, torsion, feather rate, (unused).
    rotor_vectors (out): the rotor's vectors (RV_* rows: apex, shaft, tower top, ..., roots, frames, gravity).
    tower_vector: the flexible tower's modal state and shapes (TW_* layout, :mod:`fowt.coupling.flexible_tower`;
    tower_vector[TW_ON] = 0: the rigid tower).

    Returns 0, 1 when an input is not finite, 2 when a deflection array is not (B, n) or tower_vector lacks
    the shapes at the tower points."""
    B = pitch.shape[0]
    n = section_const.shape[1]
    nb = B * n
    N = points.shape[1]
    for a_ in (flap, edge, torsion, flap_rate, edge_rate, torsion_rate):
        if a_.shape[0] != B or a_.shape[1] != n:
            return 2
    for k in range(6):
        if not (math.isfinite(pose[k]) and math.isfinite(vel[k])):
            return 1
    if not (math.isfinite(azimuth) and math.isfinite(omega) and math.isfinite(yaw_n) and math.isfinite(yaw_rate)):
        return 1
    elastic = False
    for b in range(B):
        if not (math.isfinite(pitch[b]) and math.isfinite(pitch_rate[b])):
            return 1
        for i in range(n):
            if flap[b, i] != 0.0 or edge[b, i] != 0.0 or torsion[b, i] != 0.0:
                elastic = True
    if elastic:
        for b in range(B):
            for i in range(n):
                if not (math.isfinite(flap[b, i]) and math.isfinite(edge[b, i]) and math.isfinite(torsion[b, i])
                        and math.isfinite(flap_rate[b, i]) and math.isfinite(edge_rate[b, i])
                        and math.isfinite(torsion_rate[b, i])):
                    return 1
    deflected = elastic or kinematics_const[KC_DEFLECTED_ALWAYS] != 0.0

    # platform and nacelle frames: R_p = Rz Ry Rx (fowt.geometry.rotation_matrix), R_n = R_p Rz(yaw_n)
    Rp = np.empty((3, 3))
    euler_rotation(pose[3], pose[4], pose[5], Rp)
    flex = tower_vector[TW_ON] != 0.0
    Rs = Rp
    vt = np.zeros(3)     # the flexible tower: tower-top velocity and angular velocity relative to the platform
    wt = np.zeros(3)
    u_fa = 0.0
    u_ss = 0.0
    if flex:
        if tower_vector.shape[0] < TW_PHI + 4 * (N - nb - n_nacelle):
            return 2            # the shapes at the tower points are missing
        for k in range(8):
            if not math.isfinite(tower_vector[TW_Q + k]):
                return 1
        # top translation and rotation in platform axes (modes fa1, fa2, ss1, ss2; ElastoDyn TTDspFA/SS)
        u_fa = tower_vector[TW_P] * tower_vector[TW_Q] + tower_vector[TW_P + 1] * tower_vector[TW_Q + 1]
        u_ss = tower_vector[TW_P + 2] * tower_vector[TW_Q + 2] + tower_vector[TW_P + 3] * tower_vector[TW_Q + 3]
        a_y = tower_vector[TW_S] * tower_vector[TW_Q] + tower_vector[TW_S + 1] * tower_vector[TW_Q + 1]
        a_x = -(tower_vector[TW_S + 2] * tower_vector[TW_Q + 2] + tower_vector[TW_S + 3] * tower_vector[TW_Q + 3])
        du_fa = tower_vector[TW_P] * tower_vector[TW_QD] + tower_vector[TW_P + 1] * tower_vector[TW_QD + 1]
        du_ss = tower_vector[TW_P + 2] * tower_vector[TW_QD + 2] + tower_vector[TW_P + 3] * tower_vector[TW_QD + 3]
        da_y = tower_vector[TW_S] * tower_vector[TW_QD] + tower_vector[TW_S + 1] * tower_vector[TW_QD + 1]
        da_x = -(tower_vector[TW_S + 2] * tower_vector[TW_QD + 2] + tower_vector[TW_S + 3] * tower_vector[TW_QD + 3])
        # R_s = R_p Ry(a_y) Rx(a_x): the tower-top frame
        ca, sa = math.cos(a_y), math.sin(a_y)
        cb, sb = math.cos(a_x), math.sin(a_x)
        Rt = np.empty((3, 3))
        Rt[0, 0], Rt[0, 1], Rt[0, 2] = ca, sa * sb, sa * cb
        Rt[1, 0], Rt[1, 1], Rt[1, 2] = 0.0, cb, -sb
        Rt[2, 0], Rt[2, 1], Rt[2, 2] = -sa, ca * sb, ca * cb
        Rs = np.empty((3, 3))
        for i in range(3):
            for j in range(3):
                Rs[i, j] = Rp[i, 0] * Rt[0, j] + Rp[i, 1] * Rt[1, j] + Rp[i, 2] * Rt[2, j]
            vt[i] = Rp[i, 0] * du_fa + Rp[i, 1] * du_ss
            wt[i] = Rp[i, 0] * da_x + Rp[i, 1] * da_y
    cn, sn = math.cos(yaw_n), math.sin(yaw_n)
    Rn = np.empty((3, 3))
    for i in range(3):
        Rn[i, 0] = Rs[i, 0] * cn + Rs[i, 1] * sn
        Rn[i, 1] = Rs[i, 0] * (-sn) + Rs[i, 1] * cn
        Rn[i, 2] = Rs[i, 2]
    ref = rotor_vectors[RV_REF]
    top = rotor_vectors[RV_TOWER_TOP]
    tax = rotor_vectors[RV_TOWER_AXIS]
    es = rotor_vectors[RV_SHAFT]
    apex = rotor_vectors[RV_APEX]
    ct, st = math.cos(kinematics_const[KC_TILT]), math.sin(kinematics_const[KC_TILT])
    eup = np.empty(3)
    ey = np.empty(3)
    for i in range(3):
        ref[i] = pose[i]
        top[i] = ref[i] + Rp[i, 2] * kinematics_const[KC_TOWER_TOP]
        if flex:
            top[i] += Rp[i, 0] * u_fa + Rp[i, 1] * u_ss
        tax[i] = Rp[i, 2]
        es[i] = Rn[i, 0] * ct + Rn[i, 2] * st
        eup[i] = Rn[i, 0] * (-st) + Rn[i, 2] * ct
        ey[i] = Rn[i, 1]
        rotor_vectors[RV_RN + i, 0] = Rn[i, 0]
        rotor_vectors[RV_RN + i, 1] = Rn[i, 1]
        rotor_vectors[RV_RN + i, 2] = Rn[i, 2]
    for i in range(3):
        apex[i] = top[i] + (Rn[i, 0] * kinematics_const[KC_HUB_X] + Rn[i, 1] * kinematics_const[KC_HUB_Y]
                            + Rn[i, 2] * kinematics_const[KC_HUB_Z])
        rotor_vectors[RV_MONITOR, i] = apex[i] - kinematics_const[KC_MON_X + i]
        rotor_vectors[RV_TOWER_BASE, i] = ref[i] + tax[i] * kinematics_const[KC_TOWER_BASE]
    cpc, spc = math.cos(kinematics_const[KC_PRECONE]), math.sin(kinematics_const[KC_PRECONE])
    positions = points[0]
    velocities = points[1]
    vpos = points[2]
    axis = points[3]
    en_all = blade_vectors[0]
    et_all = blade_vectors[1]
    eb_all = blade_vectors[2]
    voff = kinematics_const[KC_VOFFSET]
    hv0 = 0.0
    hv1 = 0.0
    hv2 = 0.0
    ox = np.empty(n)
    oy = np.empty(n)
    dox = np.empty(n)
    doy = np.empty(n)
    for b in range(B):
        psi = azimuth + _TWO_PI * b / B
        c_, s_ = math.cos(psi), math.sin(psi)
        er0 = c_ * eup[0] - s_ * ey[0]
        er1 = c_ * eup[1] - s_ * ey[1]
        er2 = c_ * eup[2] - s_ * ey[2]
        zc0, zc1, zc2 = cpc * er0 + spc * es[0], cpc * er1 + spc * es[1], cpc * er2 + spc * es[2]
        xc0, xc1, xc2 = -spc * er0 + cpc * es[0], -spc * er1 + cpc * es[1], -spc * er2 + cpc * es[2]
        yc0 = zc1 * xc2 - zc2 * xc1
        yc1 = zc2 * xc0 - zc0 * xc2
        yc2 = zc0 * xc1 - zc1 * xc0
        rr = RV_ROOTS + b
        rotor_vectors[rr, 0] = apex[0] + kinematics_const[KC_HUB_RADIUS] * zc0
        rotor_vectors[rr, 1] = apex[1] + kinematics_const[KC_HUB_RADIUS] * zc1
        rotor_vectors[rr, 2] = apex[2] + kinematics_const[KC_HUB_RADIUS] * zc2
        fr = RV_ROOTS + B + 3 * b
        rotor_vectors[fr, 0], rotor_vectors[fr, 1], rotor_vectors[fr, 2] = xc0, xc1, xc2
        rotor_vectors[fr + 1, 0], rotor_vectors[fr + 1, 1], rotor_vectors[fr + 1, 2] = yc0, yc1, yc2
        rotor_vectors[fr + 2, 0], rotor_vectors[fr + 2, 1], rotor_vectors[fr + 2, 2] = zc0, zc1, zc2
        gr = RV_ROOTS + 4 * B + b
        rotor_vectors[gr, 0] = xc2 * -9.80665
        rotor_vectors[gr, 1] = yc2 * -9.80665
        rotor_vectors[gr, 2] = zc2 * -9.80665
        th = pitch[b]
        cth, sth = math.cos(th), math.sin(th)
        prate = pitch_rate[b]
        for i in range(n):
            pb = section_const[SC_PREBEND, i]
            sw = section_const[SC_SWEEP, i]
            fl = flap[b, i] if elastic else 0.0
            ed = edge[b, i] if elastic else 0.0
            ox[i] = (pb * cth + sw * sth) + fl
            oy[i] = (sw * cth - pb * sth) + ed
            dox[i] = prate * (sw * cth - pb * sth)
            doy[i] = -prate * (sw * sth + pb * cth)
        for i in range(n):
            j = b * n + i
            d = section_const[SC_DIST, i]
            p0 = apex[0] + d * zc0 + ox[i] * xc0 + oy[i] * yc0
            p1 = apex[1] + d * zc1 + ox[i] * xc1 + oy[i] * yc1
            p2 = apex[2] + d * zc2 + ox[i] * xc2 + oy[i] * yc2
            positions[j, 0], positions[j, 1], positions[j, 2] = p0, p1, p2
            if deflected:
                # np.gradient(ox, span): second order inside, first order at the ends
                if i == 0:
                    gx = (ox[1] - ox[0]) / (section_const[SC_SPAN, 1] - section_const[SC_SPAN, 0])
                    gy = (oy[1] - oy[0]) / (section_const[SC_SPAN, 1] - section_const[SC_SPAN, 0])
                elif i == n - 1:
                    gx = (ox[n - 1] - ox[n - 2]) / (section_const[SC_SPAN, n - 1] - section_const[SC_SPAN, n - 2])
                    gy = (oy[n - 1] - oy[n - 2]) / (section_const[SC_SPAN, n - 1] - section_const[SC_SPAN, n - 2])
                else:
                    gx = (section_const[SC_GA, i] * ox[i - 1] + section_const[SC_GB, i] * ox[i]
                          + section_const[SC_GC, i] * ox[i + 1])
                    gy = (section_const[SC_GA, i] * oy[i - 1] + section_const[SC_GB, i] * oy[i]
                          + section_const[SC_GC, i] * oy[i + 1])
                b0 = zc0 + gx * xc0 + gy * yc0
                b1 = zc1 + gx * xc1 + gy * yc1
                b2 = zc2 + gx * xc2 + gy * yc2
                # (xc, yc, zc) is orthonormal: |b|^2 = 1 + gx^2 + gy^2 and xc . b/|b| = gx/|b| (the numpy
                # path normalises with the norms it computes: the same frame to round-off)
                ib = 1.0 / math.sqrt(1.0 + gx * gx + gy * gy)
                b0, b1, b2 = b0 * ib, b1 * ib, b2 * ib
                dot = gx * ib
                n0, n1, n2 = xc0 - dot * b0, xc1 - dot * b1, xc2 - dot * b2
                inn = 1.0 / math.sqrt(1.0 - dot * dot)
                n0, n1, n2 = n0 * inn, n1 * inn, n2 * inn
            else:
                b0, b1, b2 = zc0, zc1, zc2
                n0, n1, n2 = xc0, xc1, xc2
            eb_all[j, 0], eb_all[j, 1], eb_all[j, 2] = b0, b1, b2
            en_all[j, 0], en_all[j, 1], en_all[j, 2] = n0, n1, n2
            et_all[j, 0] = -(b1 * n2 - b2 * n1)
            et_all[j, 1] = -(b2 * n0 - b0 * n2)
            et_all[j, 2] = -(b0 * n1 - b1 * n0)
            axis[j, 0], axis[j, 1], axis[j, 2] = b0, b1, b2
            # rotation + deflection rates + platform rigid motion
            w0, w1, w2 = omega * es[0], omega * es[1], omega * es[2]
            r0, r1, r2 = p0 - apex[0], p1 - apex[1], p2 - apex[2]
            fr_ = (flap_rate[b, i] if elastic else 0.0) + dox[i]
            er_ = (edge_rate[b, i] if elastic else 0.0) + doy[i]
            vb0 = (w1 * r2 - w2 * r1) + fr_ * xc0 + er_ * yc0
            vb1 = (w2 * r0 - w0 * r2) + fr_ * xc1 + er_ * yc1
            vb2 = (w0 * r1 - w1 * r0) + fr_ * xc2 + er_ * yc2
            q0, q1, q2 = p0 - ref[0], p1 - ref[1], p2 - ref[2]
            v0 = vel[0] + (vel[4] * q2 - vel[5] * q1) + vb0
            v1 = vel[1] + (vel[5] * q0 - vel[3] * q2) + vb1
            v2 = vel[2] + (vel[3] * q1 - vel[4] * q0) + vb2
            if yaw_rate != 0.0:
                y0, y1, y2 = yaw_rate * tax[0], yaw_rate * tax[1], yaw_rate * tax[2]
                t0, t1, t2 = p0 - top[0], p1 - top[1], p2 - top[2]
                v0 += y1 * t2 - y2 * t1
                v1 += y2 * t0 - y0 * t2
                v2 += y0 * t1 - y1 * t0
            if flex:   # the tower top's motion relative to the platform: v_t + w_t x (p - top)
                t0, t1, t2 = p0 - top[0], p1 - top[1], p2 - top[2]
                v0 += vt[0] + (wt[1] * t2 - wt[2] * t1)
                v1 += vt[1] + (wt[2] * t0 - wt[0] * t2)
                v2 += vt[2] + (wt[0] * t1 - wt[1] * t0)
            velocities[j, 0], velocities[j, 1], velocities[j, 2] = v0, v1, v2
            vpos[j, 0] = p0 - voff * n0
            vpos[j, 1] = p1 - voff * n1
            vpos[j, 2] = p2 - voff * n2
            # apex velocity of the coupling slot: the blade velocity less the rotation about the apex
            hv0 += v0 - omega * (es[1] * r2 - es[2] * r1)
            hv1 += v1 - omega * (es[2] * r0 - es[0] * r2)
            hv2 += v2 - omega * (es[0] * r1 - es[1] * r0)
            pitch_axis_state[0, j] = th
            pitch_axis_state[1, j] = torsion[b, i] if elastic else 0.0
            pitch_axis_state[2, j] = prate + (torsion_rate[b, i] if elastic else 0.0)
    rotor_vectors[RV_HUB_VEL, 0] = hv0 / nb
    rotor_vectors[RV_HUB_VEL, 1] = hv1 / nb
    rotor_vectors[RV_HUB_VEL, 2] = hv2 / nb
    # mean elastic torsion per section (the BEM twist offset of the engineering inflow)
    for i in range(n):
        s = 0.0
        for b in range(B):
            s += pitch_axis_state[1, b * n + i]
        pitch_axis_state[3, i] = s / B
    # nacelle (along the shaft from the apex) and tower (along the tower axis from the reference point)
    for k in range(N - nb):
        j = nb + k
        s = drag_s[k]
        if k < n_nacelle:
            p0, p1, p2 = apex[0] + s * es[0], apex[1] + s * es[1], apex[2] + s * es[2]
            a0, a1, a2 = es[0], es[1], es[2]
        else:
            p0, p1, p2 = ref[0] + s * tax[0], ref[1] + s * tax[1], ref[2] + s * tax[2]
            a0, a1, a2 = tax[0], tax[1], tax[2]
            if flex:   # the tower point's modal deflection sum_k phi_k(x_j) q_k in the platform's x / y
                o = TW_PHI + 4 * (k - n_nacelle)
                d_fa = tower_vector[o] * tower_vector[TW_Q] + tower_vector[o + 1] * tower_vector[TW_Q + 1]
                d_ss = tower_vector[o + 2] * tower_vector[TW_Q + 2] + tower_vector[o + 3] * tower_vector[TW_Q + 3]
                p0 += Rp[0, 0] * d_fa + Rp[0, 1] * d_ss
                p1 += Rp[1, 0] * d_fa + Rp[1, 1] * d_ss
                p2 += Rp[2, 0] * d_fa + Rp[2, 1] * d_ss
        positions[j, 0], positions[j, 1], positions[j, 2] = p0, p1, p2
        vpos[j, 0], vpos[j, 1], vpos[j, 2] = p0, p1, p2
        axis[j, 0], axis[j, 1], axis[j, 2] = a0, a1, a2
        q0, q1, q2 = p0 - ref[0], p1 - ref[1], p2 - ref[2]
        v0 = vel[0] + (vel[4] * q2 - vel[5] * q1)
        v1 = vel[1] + (vel[5] * q0 - vel[3] * q2)
        v2 = vel[2] + (vel[3] * q1 - vel[4] * q0)
        if yaw_rate != 0.0 and k < n_nacelle:
            y0, y1, y2 = yaw_rate * tax[0], yaw_rate * tax[1], yaw_rate * tax[2]
            t0, t1, t2 = p0 - top[0], p1 - top[1], p2 - top[2]
            v0 += y1 * t2 - y2 * t1
            v1 += y2 * t0 - y0 * t2
            v2 += y0 * t1 - y1 * t0
        if flex:
            if k < n_nacelle:
                t0, t1, t2 = p0 - top[0], p1 - top[1], p2 - top[2]
                v0 += vt[0] + (wt[1] * t2 - wt[2] * t1)
                v1 += vt[1] + (wt[2] * t0 - wt[0] * t2)
                v2 += vt[2] + (wt[0] * t1 - wt[1] * t0)
            else:
                o = TW_PHI + 4 * (k - n_nacelle)
                r_fa = tower_vector[o] * tower_vector[TW_QD] + tower_vector[o + 1] * tower_vector[TW_QD + 1]
                r_ss = tower_vector[o + 2] * tower_vector[TW_QD + 2] + tower_vector[o + 3] * tower_vector[TW_QD + 3]
                v0 += Rp[0, 0] * r_fa + Rp[0, 1] * r_ss
                v1 += Rp[1, 0] * r_fa + Rp[1, 1] * r_ss
                v2 += Rp[2, 0] * r_fa + Rp[2, 1] * r_ss
        velocities[j, 0], velocities[j, 1], velocities[j, 2] = v0, v1, v2
    return 0


# ------------------------------------------------------------------------------------------------- forces
def rotor_forces(section_const, airfoil, drag, force_options, grid, bucket, bconst, polars, n_nacelle, omega, points,
                 blade_vectors, pitch_axis_state, rotor_vectors, u, force, section_out, integral_out, ua_state, ua_par,
                 ua_tab, ua_ctl):
    """Forces of :meth:`fowt.alm.line.ActuatorLine.forces` with the pitch-axis moments and integrals.

    section_const: the blade sections' constants (SC_SIZE, n) (SC_* rows).
    airfoil: each section's airfoil index into ``polars`` (n,).
    drag (3, N - Nb): cd, axial area, cross area of the drag points.
    force_options: the options (FO_* layout; FO_WIND <= 0: the TSR from the mean axial velocity).
    grid, bucket, bconst: the polars' angle-of-attack grid and its O(1) locator (:func:`polar_locator`).
    polars (3, n_airfoils, n_alpha): cl, cd, cm on ``grid``.
    n_nacelle: the number of nacelle drag points.
    omega: the rotor speed (rad/s).
    points, blade_vectors, pitch_axis_state, rotor_vectors: the workspaces of :func:`rotor_kinematics`.
    u (N, 3): the flow velocity at the actuator points' velocity positions.
    force (out, N, 3): the actuator points' forces on the flow's opposite, the loads on the rotor.
    section_out (out, SO_SIZE, Nb): the blade points' section outputs (SO_* rows).
    integral_out (out): the rotor integrals (IO_* layout: thrust, torque, power, root moments, ...).
    ua_state, ua_par, ua_tab, ua_ctl: the packed dynamic-stall model (:mod:`fowt.alm.unsteady`; ua_ctl[0] = 0:
    off, the static polars).

    Returns -1, or the index of the first point with a non-finite flow velocity."""
    N = points.shape[1]
    n = section_const.shape[1]
    nb = pitch_axis_state.shape[1]
    B = nb // n
    for j in range(N):
        if not (math.isfinite(u[j, 0]) and math.isfinite(u[j, 1]) and math.isfinite(u[j, 2])):
            return j
    positions = points[0]
    velocities = points[1]
    axis = points[3]
    en = blade_vectors[0]
    et = blade_vectors[1]
    rho = force_options[FO_RHO]
    tip_mode = int(force_options[FO_TIP_MODE])
    hub = force_options[FO_HUB_LOSS] != 0.0
    rate_effect = force_options[FO_RATE_EFFECT] != 0.0
    R = force_options[FO_TIP_RADIUS]
    Rh = force_options[FO_HUB_RADIUS]
    b0_, bscale = bconst[0], bconst[1]
    # axial / tangential relative velocity and the TSR
    s_ua = 0.0
    for j in range(nb):
        r0 = u[j, 0] - velocities[j, 0]
        r1 = u[j, 1] - velocities[j, 1]
        r2 = u[j, 2] - velocities[j, 2]
        ua = r0 * en[j, 0] + r1 * en[j, 1] + r2 * en[j, 2]
        ut = -(r0 * et[j, 0] + r1 * et[j, 1] + r2 * et[j, 2])
        section_out[SO_UA, j] = ua
        section_out[SO_UT, j] = ut
        s_ua += ua
    if force_options[FO_WIND] > 0.0:
        u_ref = force_options[FO_WIND]
    else:
        u_ref = s_ua / nb
        if u_ref < 1e-6:
            u_ref = 1e-6
    tsr = abs(omega) * R / u_ref
    g_shen = math.exp(-0.125 * (B * tsr - 21.0)) + 0.1
    cth = 1.0
    sth = 0.0
    ua_on = ua_ctl[0] != 0.0
    if ua_on:
        UA_begin(ua_state, ua_ctl)
    for j in range(nb):
        i = j % n
        ua = section_out[SO_UA, j]
        ut = section_out[SO_UT, j]
        chord = section_const[SC_CHORD, i]
        twist = section_const[SC_TWIST, i]
        th = pitch_axis_state[0, j]
        tors = pitch_axis_state[1, j]
        frate = pitch_axis_state[2, j]
        if i == 0:                                   # the pitch is per blade
            cth, sth = math.cos(th), math.sin(th)
        pb = section_const[SC_PREBEND, i]
        sw = section_const[SC_SWEEP, i]
        ox = pb * cth + sw * sth
        oy = sw * cth - pb * sth
        w2 = ua * ua + ut * ut
        w = math.sqrt(w2)
        arm = 0.0
        tors_eff = tors
        if rate_effect:
            if ox != 0.0 or oy != 0.0:
                fb = twist + th + tors
                lead = -(ox * math.sin(fb) + oy * math.cos(fb))
            else:
                lead = -0.0
            arm = 0.5 * chord - lead
            tors_eff = tors + frate * arm / max(w, 1e-6)
        phi = math.atan2(ua, ut)
        alpha = phi - (th + twist + tors_eff)
        k, wgt = _locate(alpha, grid, bucket, b0_, bscale)
        af = airfoil[i]
        cl = (1.0 - wgt) * polars[af, k, 0] + wgt * polars[af, k + 1, 0]
        cd = (1.0 - wgt) * polars[af, k, 1] + wgt * polars[af, k + 1, 1]
        cm = (1.0 - wgt) * polars[af, k, 2] + wgt * polars[af, k + 1, 2]
        if ua_on:
            cl, cd, cm = UA_section(ua_state, ua_par, ua_tab, ua_ctl, j, af, alpha, w, chord, frate, grid, bucket,
                                    bconst, polars, cl, cd, cm)
        # sin and cos of phi = atan2(ua, ut) from the triangle (round-off apart; phi = 0 at W = 0)
        if w > 0.0:
            s, c = ua / w, ut / w
        else:
            s, c = 0.0, 1.0
        f = 1.0
        d = section_const[SC_DIST, i]
        if tip_mode != 0:
            sphi = max(abs(s), _TINY)
            if tip_mode == 2:
                f = f * _prandtl(g_shen * B * (R - d) / (2.0 * max(d, _TINY) * sphi))
            else:
                f = f * _prandtl(B * (R - d) / (2.0 * max(d, _TINY) * sphi))
        if hub and Rh > 0.0:
            f = f * _prandtl(B * (d - Rh) / (2.0 * Rh * max(abs(s), _TINY)))
        clf, cdf = cl * f, cd * f
        cn = clf * c + cdf * s
        ctn = clf * s - cdf * c
        q = 0.5 * rho * w2 * chord
        fn = q * cn
        ft = q * ctn
        m = -0.5 * rho * w2 * chord ** 2 * cm + ox * ft + oy * fn
        if rate_effect:
            m = m + (-0.25 * math.pi * rho * chord ** 2 * w * arm * frate)
        section_out[SO_PHI, j] = phi
        section_out[SO_ALPHA, j] = alpha
        section_out[SO_W2, j] = w2
        section_out[SO_CL, j] = cl
        section_out[SO_CD, j] = cd
        section_out[SO_CM, j] = cm
        section_out[SO_FN, j] = fn
        section_out[SO_FT, j] = ft
        section_out[SO_FACTOR, j] = f
        section_out[SO_MOMENT, j] = m
        dr = section_const[SC_DR, i]
        section_out[SO_FLAP, j] = fn * dr
        section_out[SO_EDGE, j] = -ft * dr
        section_out[SO_TORSION, j] = m * dr
        for a in range(3):
            force[j, a] = (fn * dr) * en[j, a] + (ft * dr) * et[j, a]
    # drag points: f = 1/2 rho cd (A_axial |u_a| u_a e_axis + A_cross |u_perp| u_perp)
    for k in range(N - nb):
        j = nb + k
        r0 = u[j, 0] - velocities[j, 0]
        r1 = u[j, 1] - velocities[j, 1]
        r2 = u[j, 2] - velocities[j, 2]
        a0, a1, a2 = axis[j, 0], axis[j, 1], axis[j, 2]
        uax = r0 * a0 + r1 * a1 + r2 * a2
        p0, p1, p2 = r0 - uax * a0, r1 - uax * a1, r2 - uax * a2
        q = 0.5 * rho * drag[0, k]
        ca = q * drag[1, k] * abs(uax) * uax
        cc = q * drag[2, k] * math.sqrt(p0 * p0 + p1 * p1 + p2 * p2)
        force[j, 0] = ca * a0 + cc * p0
        force[j, 1] = ca * a1 + cc * p1
        force[j, 2] = ca * a2 + cc * p2
    # integrals (fowt.alm.line.ActuatorLine.integrals and load_about(kin, loads, kin.ref, "all"))
    apex = rotor_vectors[RV_APEX]
    es = rotor_vectors[RV_SHAFT]
    top = rotor_vectors[RV_TOWER_TOP]
    tax = rotor_vectors[RV_TOWER_AXIS]
    ref = rotor_vectors[RV_REF]
    for a in range(IO_LSS, IO_OOP + 2 * B):
        integral_out[a] = 0.0
    my0 = 0.0
    my1 = 0.0
    my2 = 0.0
    for b in range(B):
        mr0 = 0.0
        mr1 = 0.0
        mr2 = 0.0
        root = rotor_vectors[RV_ROOTS + b]
        for i in range(n):
            j = b * n + i
            f0, f1, f2 = force[j, 0], force[j, 1], force[j, 2]
            x0, x1, x2 = positions[j, 0] - apex[0], positions[j, 1] - apex[1], positions[j, 2] - apex[2]
            integral_out[IO_LSS] += x1 * f2 - x2 * f1
            integral_out[IO_LSS + 1] += x2 * f0 - x0 * f2
            integral_out[IO_LSS + 2] += x0 * f1 - x1 * f0
            integral_out[IO_ROTOR_FORCE] += f0
            integral_out[IO_ROTOR_FORCE + 1] += f1
            integral_out[IO_ROTOR_FORCE + 2] += f2
            x0, x1, x2 = positions[j, 0] - root[0], positions[j, 1] - root[1], positions[j, 2] - root[2]
            mr0 += x1 * f2 - x2 * f1
            mr1 += x2 * f0 - x0 * f2
            mr2 += x0 * f1 - x1 * f0
        xc = rotor_vectors[RV_ROOTS + B + 3 * b]
        yc = rotor_vectors[RV_ROOTS + B + 3 * b + 1]
        integral_out[IO_OOP + b] = mr0 * yc[0] + mr1 * yc[1] + mr2 * yc[2]
        integral_out[IO_OOP + B + b] = mr0 * xc[0] + mr1 * xc[1] + mr2 * xc[2]
    for j in range(N):
        f0, f1, f2 = force[j, 0], force[j, 1], force[j, 2]
        integral_out[IO_TOTAL_FORCE] += f0
        integral_out[IO_TOTAL_FORCE + 1] += f1
        integral_out[IO_TOTAL_FORCE + 2] += f2
        x0, x1, x2 = positions[j, 0] - ref[0], positions[j, 1] - ref[1], positions[j, 2] - ref[2]
        integral_out[IO_LOAD_M] += x1 * f2 - x2 * f1
        integral_out[IO_LOAD_M + 1] += x2 * f0 - x0 * f2
        integral_out[IO_LOAD_M + 2] += x0 * f1 - x1 * f0
        if j < nb + n_nacelle:
            x0, x1, x2 = positions[j, 0] - top[0], positions[j, 1] - top[1], positions[j, 2] - top[2]
            my0 += x1 * f2 - x2 * f1
            my1 += x2 * f0 - x0 * f2
            my2 += x0 * f1 - x1 * f0
    for a in range(3):
        integral_out[IO_LOAD_F + a] = integral_out[IO_TOTAL_FORCE + a]
    lss0, lss1, lss2 = integral_out[IO_LSS], integral_out[IO_LSS + 1], integral_out[IO_LSS + 2]
    torque = lss0 * es[0] + lss1 * es[1] + lss2 * es[2]
    integral_out[IO_TORQUE] = torque
    integral_out[IO_THRUST] = (integral_out[IO_ROTOR_FORCE] * es[0] + integral_out[IO_ROTOR_FORCE + 1] * es[1]
                               + integral_out[IO_ROTOR_FORCE + 2] * es[2])
    integral_out[IO_THRUST_X] = integral_out[IO_ROTOR_FORCE]
    integral_out[IO_POWER] = torque * omega
    integral_out[IO_YAW] = my0 * tax[0] + my1 * tax[1] + my2 * tax[2]
    integral_out[IO_TSR] = tsr
    l0, l1, l2 = lss0 - torque * es[0], lss1 - torque * es[1], lss2 - torque * es[2]
    integral_out[IO_LSS_NORM] = math.sqrt(l0 * l0 + l1 * l1 + l2 * l2)
    return -1


# -------------------------------------------------------------------------------------------- BEM induction
def _bem_loss(s, d, B, R, Rh, tip_mode, hub):
    """Prandtl tip x hub loss F of :func:`_bem_eval` at sin(phi) = s (Prandtl/Glauert, as fowt.alm.bem)."""
    F = 1.0
    sphi = max(abs(s), _TINY)
    if tip_mode != 0:
        F = F * _prandtl(B * (R - d) / (2.0 * max(d, _TINY) * sphi))
    if hub and Rh > 0.0:
        F = F * _prandtl(B * (d - Rh) / (2.0 * Rh * sphi))
    return max(F, 1e-12)


def bem_scan_cache(section_const, scan, B, R, Rh, tip_mode, hub, cache):
    """sin, cos and the loss F of :func:`_bem_eval` at every scan angle of every section (section_const: the
    blade sections' constants, SC_* rows), cache (n, ns, 3):
    the part of the residual that depends on the rotor's geometry only, evaluated once per rotor (the same
    operations as in :func:`_bem_eval`, so :func:`bem_induction` gives the same bits with or without it)."""
    for i in range(section_const.shape[1]):
        d = section_const[SC_DIST, i]
        for m in range(scan.shape[0]):
            s = math.sin(scan[m])
            cache[i, m, 0] = s
            cache[i, m, 1] = math.cos(scan[m])
            cache[i, m, 2] = _bem_loss(s, d, B, R, Rh, tip_mode, hub)


def _bem_eval(phi, d, chord, twist, af, vx, vy, B, R, Rh, tip_mode, hub, tsr, grid, bucket, b0_, bscale, polars,
              out):
    """Residual of Ning's phi equation with a, a', F (fowt.alm.bem._Rotor.evaluate for one section)."""
    s, c = math.sin(phi), math.cos(phi)
    return _bem_eval_at(phi, s, c, _bem_loss(s, d, B, R, Rh, tip_mode, hub), d, chord, twist, af, vx, vy, B, R,
                        tip_mode, tsr, grid, bucket, b0_, bscale, polars, out)


def _bem_eval_at(phi, s, c, F, d, chord, twist, af, vx, vy, B, R, tip_mode, tsr, grid, bucket, b0_, bscale,
                 polars, out):
    """:func:`_bem_eval` with s = sin(phi), c = cos(phi) and the loss F given."""
    F1 = 1.0
    if tip_mode == 2:
        sphi = max(abs(s), _TINY)
        g = math.exp(-0.125 * (B * tsr - 21.0)) + 0.1
        F1 = _prandtl(g * B * (R - d) / (2.0 * max(d, _TINY) * sphi))
    alpha = phi - (0.0 + twist)
    k_, w = _locate(alpha, grid, bucket, b0_, bscale)
    cl = (1.0 - w) * polars[af, k_, 0] + w * polars[af, k_ + 1, 0]
    cd = (1.0 - w) * polars[af, k_, 1] + w * polars[af, k_ + 1, 1]
    cn = cl * c + cd * s
    ct = cl * s - cd * c
    sigma = B * chord / (2.0 * math.pi * d)
    lam = vy / vx
    k = sigma * cn * F1 / (4.0 * F * s * s)
    kp = sigma * ct * F1 / (4.0 * F * s * c)
    if k <= 2.0 / 3.0:
        a = k / (1.0 + k)
    else:
        g1 = 2.0 * F * k - (10.0 / 9.0 - F)
        g2 = max(2.0 * F * k - F * (4.0 / 3.0 - F), 0.0)
        g3 = 2.0 * F * k - (25.0 / 9.0 - 2.0 * F)
        if abs(g3) < 1e-6:
            a = 1.0 - 1.0 / (2.0 * math.sqrt(max(g2, 1e-300)))
        else:
            a = (g1 - math.sqrt(g2)) / g3
    if not phi > 0:
        a = k / (k - 1.0) if k > 1.0 else 0.0
    ap = kp / (1.0 - kp)
    if phi > 0:
        res = s / (1.0 - a) - c / lam * (1.0 - kp)
    else:
        res = s * (1.0 - k) - c / lam * (1.0 - kp)
    out[0] = a
    out[1] = ap
    out[2] = F
    return res


def _sign(x):
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    if x == 0.0:
        return 0.0
    return x  # nan


def bem_induction(section_const, twist_total, airfoil, vx, vy, B, R, Rh, tip_mode, hub, tsr, grid, bucket, bconst,
                  polars, scan, best_scan, tol, max_iter, out, cache):
    """Steady BEM induction of :func:`fowt.alm.bem._solve_phi` section by section (same scan, brackets and
    Illinois iteration). section_const: the blade sections' constants (SC_SIZE, n) (SC_* rows). out (5, n):
    a, a', F, phi, converged (1/0); a, a' not finite -> 0. cache: the :func:`bem_scan_cache` of
    (section_const, scan, B, R, Rh, tip_mode, hub), or shape (0, 0, 3) to evaluate it here."""
    n = section_const.shape[1]
    b0_, bscale = bconst[0], bconst[1]
    tmp = np.empty(3)
    ns = scan.shape[0]
    res = np.empty(ns)
    eps_phi = scan[0]
    for i in range(n):
        d = section_const[SC_DIST, i]
        ch = section_const[SC_CHORD, i]
        tw = twist_total[i]
        af = airfoil[i]
        # the scan stops at the first sign change (the numpy path evaluates all angles, then takes the first)
        first = -1
        cached = cache.shape[0] == n
        for m in range(ns):
            if cached:
                res[m] = _bem_eval_at(scan[m], cache[i, m, 0], cache[i, m, 1], cache[i, m, 2], d, ch, tw, af, vx,
                                      vy[i], B, R, tip_mode, tsr, grid, bucket, b0_, bscale, polars, tmp)
            else:
                res[m] = _bem_eval(scan[m], d, ch, tw, af, vx, vy[i], B, R, Rh, tip_mode, hub, tsr, grid, bucket,
                                   b0_, bscale, polars, tmp)
            if m > 0 and math.isfinite(res[m - 1]) and math.isfinite(res[m]) and res[m - 1] * res[m] <= 0:
                first = m - 1
                break
        ok = first >= 0
        f0 = first if ok else 0
        lo = scan[f0] if ok else eps_phi
        hi = scan[min(f0 + 1, ns - 1)] if ok else math.pi / 2
        f_lo = res[f0]
        f_hi = res[min(f0 + 1, ns - 1)]
        if not ok:
            lo2, hi2 = -math.pi / 4, -eps_phi
            g_lo = _bem_eval(lo2, d, ch, tw, af, vx, vy[i], B, R, Rh, tip_mode, hub, tsr, grid, bucket, b0_, bscale,
                             polars, tmp)
            g_hi = _bem_eval(hi2, d, ch, tw, af, vx, vy[i], B, R, Rh, tip_mode, hub, tsr, grid, bucket, b0_, bscale,
                             polars, tmp)
            if math.isfinite(g_lo) and math.isfinite(g_hi) and g_lo * g_hi <= 0:
                lo, hi, f_lo, f_hi, ok = lo2, hi2, g_lo, g_hi, True
        if not ok:
            lo3, hi3 = math.pi / 2, math.pi - eps_phi
            g_lo = _bem_eval(lo3, d, ch, tw, af, vx, vy[i], B, R, Rh, tip_mode, hub, tsr, grid, bucket, b0_, bscale,
                             polars, tmp)
            g_hi = _bem_eval(hi3, d, ch, tw, af, vx, vy[i], B, R, Rh, tip_mode, hub, tsr, grid, bucket, b0_, bscale,
                             polars, tmp)
            if math.isfinite(g_lo) and math.isfinite(g_hi) and g_lo * g_hi <= 0:
                lo, hi, f_lo, f_hi, ok = lo3, hi3, g_lo, g_hi, True
        side = 0
        done = (not ok) or f_lo == 0 or f_hi == 0
        x = lo if f_lo == 0 else hi
        for _ in range(max_iter):
            if done:
                break
            xn = (lo * f_hi - hi * f_lo) / (f_hi - f_lo)
            if not (math.isfinite(xn) and xn > min(lo, hi) and xn < max(lo, hi)):
                xn = 0.5 * (lo + hi)
            x = xn
            fx = _bem_eval(x, d, ch, tw, af, vx, vy[i], B, R, Rh, tip_mode, hub, tsr, grid, bucket, b0_, bscale,
                           polars, tmp)
            if not math.isfinite(fx):
                fx = 0.0
            if _sign(fx) == _sign(f_lo):
                if side == -1:
                    f_hi = 0.5 * f_hi
                lo = x
                f_lo = fx
                side = -1
            else:
                if side == 1:
                    f_lo = 0.5 * f_lo
                hi = x
                f_hi = fx
                side = 1
            done = abs(hi - lo) < tol or fx == 0
        if ok:
            phi = x
        else:
            phi = math.nan
            best = math.inf
            for m in range(best_scan.shape[0]):
                p = best_scan[m]
                r = abs(_bem_eval(p, d, ch, tw, af, vx, vy[i], B, R, Rh, tip_mode, hub, tsr, grid, bucket, b0_,
                                  bscale, polars, tmp))
                if not math.isfinite(r):
                    r = math.inf
                if r < best:
                    phi = p
                    best = r
            if not math.isfinite(phi):
                phi = math.pi / 2
        _bem_eval(phi, d, ch, tw, af, vx, vy[i], B, R, Rh, tip_mode, hub, tsr, grid, bucket, b0_, bscale, polars, tmp)
        out[0, i] = tmp[0] if math.isfinite(tmp[0]) else 0.0
        out[1, i] = tmp[1] if math.isfinite(tmp[1]) else 0.0
        out[2, i] = tmp[2] if math.isfinite(tmp[2]) else 1.0
        out[3, i] = phi
        out[4, i] = 1.0 if (ok and done) else 0.0


# ----------------------------------------------------------------------------------------- engineering flow
#: the turbulent-box part of the engineering wind vector (fowt.wind.box.WindBox.params): flag, U, y0, z0, dy,
#: dz, dt
W_TURB, W_U, W_Y0, W_Z0, W_DY, W_DZ, W_DT = 6, 7, 8, 9, 10, 11, 12
W_SIZE = 13


def box_velocity(box, wind, t, x, y, z):
    """The wind of the full-field box (nt, ny, nz, 3) at the earth point (x, y, z) at time t (earth frame):
    Taylor's frozen turbulence tau = t - x_b / U, periodic in tau, trilinear in (tau, y_b, z), the edge value
    outside the grid (the numpy reference is :meth:`fowt.wind.box.WindBox.velocity`)."""
    d0, d1 = wind[3], wind[4]
    xb = x * d0 + y * d1
    yb = -x * d1 + y * d0
    nt, ny, nz = box.shape[0], box.shape[1], box.shape[2]
    tau = (t - xb / wind[W_U]) / wind[W_DT]
    tau = tau - nt * math.floor(tau / nt)
    i0 = min(int(math.floor(tau)), nt - 1)
    ft = tau - i0
    i1 = (i0 + 1) % nt
    fy = min(max((yb - wind[W_Y0]) / wind[W_DY], 0.0), ny - 1.0)
    j0 = min(int(fy), ny - 2)
    fy = fy - j0
    fz = min(max((z - wind[W_Z0]) / wind[W_DZ], 0.0), nz - 1.0)
    k0 = min(int(fz), nz - 2)
    fz = fz - k0
    ub = 0.0
    vb = 0.0
    wb = 0.0
    for a in range(2):
        ii = i0 if a == 0 else i1
        wt = 1.0 - ft if a == 0 else ft
        for b in range(2):
            jj = j0 + b
            wy = 1.0 - fy if b == 0 else fy
            for c in range(2):
                kk = k0 + c
                wz = 1.0 - fz if c == 0 else fz
                w_ = wt * wy * wz
                ub += w_ * box[ii, jj, kk, 0]
                vb += w_ * box[ii, jj, kk, 1]
                wb += w_ * box[ii, jj, kk, 2]
    return ub * d0 - vb * d1, ub * d1 + vb * d0, wb


def box_velocity_points(box, wind, t, points, out):
    """:func:`box_velocity` at every point of points (N, 3) into out (N, 3) (the LES inlet, OpenFOAM data)."""
    for j in range(points.shape[0]):
        v0, v1, v2 = box_velocity(box, wind, t, points[j, 0], points[j, 1], points[j, 2])
        out[j, 0] = v0
        out[j, 1] = v1
        out[j, 2] = v2


def box_rotor_average(box, wind, t, blade_points, w_sec, hub):
    """The disc average of the box wind over the actuator blade points (each weighted by its annulus r dr,
    w_sec[j % n]); at the hub when there are no blade points."""
    nbp = blade_points.shape[0]
    if nbp == 0:
        return box_velocity(box, wind, t, hub[0], hub[1], hub[2])
    n = w_sec.shape[0]
    s0 = 0.0
    s1 = 0.0
    s2 = 0.0
    sw = 0.0
    for j in range(nbp):
        wj = w_sec[j % n]
        v0, v1, v2 = box_velocity(box, wind, t, blade_points[j, 0], blade_points[j, 1], blade_points[j, 2])
        s0 += wj * v0
        s1 += wj * v1
        s2 += wj * v2
        sw += wj
    return s0 / sw, s1 / sw, s2 / sw


def engineering_sample(p, u, free_given, wind, box, t, shadow, base, top, tower_z, tower_d, induction, hub, shaft,
                       hub_velocity, un, omega, tip_radius, rotation_sign, r_sec, a, ap, F, w_sec, w_sum, blade_points):
    """Velocity at points p (M, 3) of :class:`fowt.coupling.engineering.EngineeringFlow` into u (M, 3).

    wind: (speed, reference height, shear exponent, dir x, dir y, dir z[, the box part W_TURB..W_DT]);
    box (nt, ny, nz, 3): the turbulent box when wind[W_TURB] != 0, sampled at time t; free_given: u already
    holds the free wind (a subclass's own profile). shadow / induction: 0 or 1. blade_points (Nb, 3): the
    actuator velocity points that get the BEM velocity triangle when they lead p; r_sec, a, ap, F: the BEM
    sections' radius and induction, w_sec = r dr their annulus weights (sum w_sum). un: the rotor-normal wind of
    the induction, or nan: the free wind at the hub (turbulent: its disc average over the blade points) less the
    hub velocity, along the shaft."""
    M = p.shape[0]
    speed0, zref, alpha = wind[0], wind[1], wind[2]
    turbulent = wind.shape[0] > W_TURB and wind[W_TURB] != 0.0
    if free_given == 0:
        if turbulent:
            for j in range(M):
                v0, v1, v2 = box_velocity(box, wind, t, p[j, 0], p[j, 1], p[j, 2])
                u[j, 0] = v0
                u[j, 1] = v1
                u[j, 2] = v2
        else:
            for j in range(M):
                z = max(p[j, 2], 0.0)
                s = speed0 * (z / zref) ** alpha if alpha != 0.0 else speed0
                u[j, 0] = s * wind[3]
                u[j, 1] = s * wind[4]
                u[j, 2] = s * wind[5]
    if shadow != 0:
        ax0, ax1, ax2 = top[0] - base[0], top[1] - base[1], top[2] - base[2]
        length = math.sqrt(ax0 * ax0 + ax1 * ax1 + ax2 * ax2)
        ez0, ez1, ez2 = ax0 / length, ax1 / length, ax2 / length
        scale = length / tower_z[tower_z.shape[0] - 1]
        xp = tower_z * scale
        for j in range(M):
            d0, d1, d2 = p[j, 0] - base[0], p[j, 1] - base[1], p[j, 2] - base[2]
            h = d0 * ez0 + d1 * ez1 + d2 * ez2
            if not (h >= 0.0 and h <= length):
                continue
            r0, r1, r2 = d0 - h * ez0, d1 - h * ez1, d2 - h * ez2
            uz = u[j, 0] * ez0 + u[j, 1] * ez1 + u[j, 2] * ez2
            n0, n1, n2 = u[j, 0] - uz * ez0, u[j, 1] - uz * ez1, u[j, 2] - uz * ez2
            sp = math.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
            if sp > 1e-9:
                m_ = max(sp, 1e-12)
                ex0, ex1, ex2 = n0 / m_, n1 / m_, n2 / m_
            else:
                ex0, ex1, ex2 = 0.0, 0.0, 0.0
            ey0 = ez1 * ex2 - ez2 * ex1
            ey1 = ez2 * ex0 - ez0 * ex2
            ey2 = ez0 * ex1 - ez1 * ex0
            x = r0 * ex0 + r1 * ex1 + r2 * ex2
            y = r0 * ey0 + r1 * ey1 + r2 * ey2
            radius = 0.5 * _interp(h, xp, tower_d)
            rho2 = x * x + y * y
            if h >= 0.0 and h <= length and rho2 > radius ** 2:
                k = radius ** 2 / rho2 ** 2
                du = -sp * k * (x * x - y * y)
                dv = -sp * k * 2.0 * x * y
                u[j, 0] += du * ex0 + dv * ey0
                u[j, 1] += du * ex1 + dv * ey1
                u[j, 2] += du * ex2 + dv * ey2
    if induction != 0:
        s_ = 0.0
        for i in range(a.shape[0]):
            s_ += a[i] * F[i] * w_sec[i]
        a_disc = s_ / w_sum                     # annulus average of a F
        nbp = blade_points.shape[0]
        lead = nbp > 0 and M >= nbp
        if lead:
            for j in range(nbp):
                if p[j, 0] != blade_points[j, 0] or p[j, 1] != blade_points[j, 1] or p[j, 2] != blade_points[j, 2]:
                    lead = False
                    break
        s0, s1, s2 = shaft[0], shaft[1], shaft[2]
        if not math.isfinite(un):
            if turbulent:
                ua0, ua1, ua2 = box_rotor_average(box, wind, t, blade_points, w_sec, hub)
                un = ((ua0 - hub_velocity[0]) * s0 + (ua1 - hub_velocity[1]) * s1) + (ua2 - hub_velocity[2]) * s2
            else:
                z = max(hub[2], 0.0)
                sh = speed0 * (z / zref) ** alpha if alpha != 0.0 else speed0
                un = ((sh * wind[3] - hub_velocity[0]) * s0 + (sh * wind[4] - hub_velocity[1]) * s1
                      + (sh * wind[5] - hub_velocity[2]) * s2)
        R2 = tip_radius ** 2
        for j in range(M):
            d0, d1, d2 = p[j, 0] - hub[0], p[j, 1] - hub[1], p[j, 2] - hub[2]
            x = d0 * s0 + d1 * s1 + d2 * s2
            q0, q1, q2 = d0 - x * s0, d1 - x * s1, d2 - x * s2
            r = math.sqrt(q0 * q0 + q1 * q1 + q2 * q2)
            if not r <= tip_radius:
                continue
            blade = lead and j < nbp
            if blade:
                g = 1.0
                lo = _bracket(r, r_sec, j % r_sec.shape[0])   # blade point j sits at (about) section j % n
                aa = _interp_at(r, r_sec, a, lo)
                aap = _interp_at(r, r_sec, ap, lo)
            else:
                g = 1.0 + x / math.sqrt(x * x + R2)
                aa = a_disc
                aap = _interp(r, r_sec, ap) if x > 0 else 0.0
            m_ = max(r, 1e-12)
            e0, e1, e2 = q0 / m_, q1 / m_, q2 / m_
            t0 = (s1 * e2 - s2 * e1) * rotation_sign
            t1 = (s2 * e0 - s0 * e2) * rotation_sign
            t2 = (s0 * e1 - s1 * e0) * rotation_sign
            ka = aa * un * g
            kt = aap * omega * r * g
            u[j, 0] += -ka * s0 - kt * t0
            u[j, 1] += -ka * s1 - kt * t1
            u[j, 2] += -ka * s2 - kt * t2


def induction_lag(a, ap, a_target, ap_target, k):
    """First-order lag of the induction towards its target, a += k (a_target - a) (backward Euler)."""
    for i in range(a.shape[0]):
        a[i] += k * (a_target[i] - a[i])
        ap[i] += k * (ap_target[i] - ap[i])


def _kinematics_signature(t):
    """One explicit signature of :func:`rotor_kinematics`: the deflections arrive C-ordered (zeros), F-ordered
    (static start) or strided (beam response views); any layout converts to "A" without a copy or another
    compilation."""
    a1, a2 = t.Array(t.float64, 1, "A"), t.Array(t.float64, 2, "A")
    c1, c2, c3 = (t.Array(t.float64, d, "C") for d in (1, 2, 3))
    return t.int64(c1, c2, c1, t.int64, a1, a1, t.float64, t.float64, t.float64, t.float64, c1, c1, a2, a2, a2,
                   a2, a2, a2, c3, c3, c2, c2, c1)


_opts = dict(error_model="numpy")
_locate = kernel(_locate, **_opts)
_prandtl = kernel(_prandtl, **_opts)
_interp = kernel(_interp, **_opts)
_bracket = kernel(_bracket, **_opts)
_interp_at = kernel(_interp_at, **_opts)
_sign = kernel(_sign, **_opts)
_bem_loss = kernel(_bem_loss, **_opts)
_bem_eval_at = kernel(_bem_eval_at, **_opts)
_bem_eval = kernel(_bem_eval, **_opts)
bem_scan_cache = kernel(bem_scan_cache, **_opts)
rotor_kinematics = kernel(rotor_kinematics, signature=_kinematics_signature, **_opts)
rotor_forces = kernel(rotor_forces, **_opts)
bem_induction = kernel(bem_induction, **_opts)
box_velocity = kernel(box_velocity, **_opts)
box_rotor_average = kernel(box_rotor_average, **_opts)
box_velocity_points = kernel(box_velocity_points, **_opts)
engineering_sample = kernel(engineering_sample, **_opts)
induction_lag = kernel(induction_lag, **_opts)
#: whether the kernels above are compiled: :data:`fowt._jit.KERNELS` at import (the name fowt.coupling's fused
#: step reads; new code reads ``fowt._jit.KERNELS``)
AVAILABLE = _jit.KERNELS


def _refresh_cache() -> None:
    """Flush the disk cache of the force kernel when the dynamic-stall kernels it calls changed, and of the
    kinematics when fowt.geometry's rotation changed."""
    from fowt import geometry
    from fowt._jit import flush_cache_when_callees_change
    from fowt.alm import unsteady

    flush_cache_when_callees_change((rotor_forces, rotor_kinematics), (unsteady, geometry), "_kernel")


if _jit.KERNELS:
    _refresh_cache()


def polar_locator(grid: np.ndarray, n_buckets: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """O(1) locator of the union angle grid: bucket k of a uniform partition of [grid[0], grid[-1]] holds the
    index of the grid interval its left edge lies in; the kernel then steps at most a few intervals."""
    grid = np.asarray(grid, dtype=float)
    n_buckets = int(n_buckets or max(4096, 16 * grid.size))   # ~one grid interval per bucket: no search
    b0 = float(grid[0])
    width = (float(grid[-1]) - b0) / n_buckets
    edges = b0 + width * np.arange(n_buckets)
    idx = np.clip(np.searchsorted(grid, edges, side="right") - 1, 0, grid.size - 2).astype(np.int32)
    return idx, np.array([b0, 1.0 / width])
