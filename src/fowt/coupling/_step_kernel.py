"""Fused compiled stages of one coupling step of the engineering model (numba).

Measured first (``benchmarks/coupled_engineering.py``): with every component compiled, a step cost ~0.47 ms of
CPU of which the kernels computed ~0.1 ms; the rest was the Python glue between ~10 compiled calls per step
(argument unboxing of many small arrays, attribute look-ups, small numpy temporaries). :func:`aero_step` runs
steps 2-5 and 7 of :meth:`fowt.coupling.loop.Simulation.step_into` for the engineering flow in one compiled call:

    point kinematics (:func:`fowt.alm._kernel.rotor_kinematics`)
    -> the sample points (actuator velocity points, then the monitor point)
    -> sampled engineering inflow (:func:`fowt.alm._kernel.engineering_sample`, the BEM induction in place)
    -> the rotor-relative reference speed at the hub (:meth:`fowt.coupling.loop.Simulation.reference_speed`;
       a turbulent box: its disc average over the blade points)
    -> actuator-line forces and integrals (:func:`fowt.alm._kernel.rotor_forces`)
    -> the blade beams advance (:func:`fowt.struct._kernels.blades_step`; elastic blades)

calling the same compiled kernels with the same arguments as the per-step path, so its results are the same
bit for bit. It returns a status; on anything but 0 the loop redoes the step on the per-step path, which names
the bad input (nothing of the simulation's state has changed by then: the workspaces are recomputed).

:func:`advance_steps` runs whole chunks of coupling steps (all ten stages, the output rows and the guard) in one
call; see :mod:`fowt.coupling.fused`, which packs its arguments and syncs the Python objects around it.
"""

from __future__ import annotations

import math

from fowt import _jit
from fowt._jit import kernel
from fowt.alm import _kernel as K
from fowt.alm import dynamic_inflow as DI
from fowt.alm import unsteady as UA
from fowt.alm.dynamic_inflow import dbemt_step as DI_step
from fowt.alm import element_bem as EB
from fowt.alm.element_bem import element_sample as EB_element_sample

UA_CTL_T = UA.CTL_T
DB_U0 = DI.P_U0

try:
    from fowt.control._kernel import baseline_update as CK_baseline_update
    from fowt.control._kernel import torsional_step as CK_torsional_step
    from fowt.coupling._platform_kernel import platform_step as PK_platform_step
    from fowt.coupling._platform_kernel import row_ok as PK_row_ok
    from fowt.coupling.tower_loads import tower_loads as TL_tower_loads
    from fowt.coupling.tower_loads import tower_loads_flexible as TL_tower_loads_flexible
    from fowt.coupling.flexible_tower import generalised_forces as FT_generalised_forces
    from fowt.coupling.flexible_tower import fixed_tower_step as FT_fixed_tower_step
    from fowt.coupling.flexible_tower import rna_angular_velocity as FT_rna_angular_velocity
    from fowt.hydro._kernel import wave_elevation as HK_wave_elevation
    from fowt.struct._kernels import blades_step as SK_blades_step
    from fowt.struct._kernels import refactorise_packed as SK_refactorise
except ImportError:  # pragma: no cover - numba missing
    SK_blades_step = None

#: status of :func:`aero_step`
OK, BAD_KINEMATICS, BAD_FLOW, BAD_FORCES, BAD_BLADES = 0, 1, 2, 3, 4


def sample_points(pts, rv, pbuf):
    """The flow's sample points (N + 1, 3): the actuator points' sampling positions, then the monitor point."""
    N = pts.shape[1]
    for j in range(N):
        pbuf[j, 0] = pts[2, j, 0]
        pbuf[j, 1] = pts[2, j, 1]
        pbuf[j, 2] = pts[2, j, 2]
    mon = rv[K.RV_MONITOR]
    pbuf[N, 0] = mon[0]
    pbuf[N, 1] = mon[1]
    pbuf[N, 2] = mon[2]


def free_reference_wind(wind, box, t, rv, blade_points, w_sec):
    """The free wind (3,) the reference speed and the BEM induction refer to: the power law at the hub, or the
    turbulent box's disc average over the blade points (:func:`fowt.alm._kernel.box_rotor_average`)."""
    if wind.shape[0] > K.W_TURB and wind[K.W_TURB] != 0.0:
        return K.box_rotor_average(box, wind, t, blade_points, w_sec, rv[K.RV_APEX])
    z = max(rv[K.RV_APEX][2], 0.0)
    speed0, zref, alpha = wind[0], wind[1], wind[2]
    s = speed0 * (z / zref) ** alpha if alpha != 0.0 else speed0
    return s * wind[3], s * wind[4], s * wind[5]


def turbulent(wind):
    return wind.shape[0] > K.W_TURB and wind[K.W_TURB] != 0.0


def box_free_wind(box, wind, t, pbuf, ubuf, nb, w_sec, rv):
    """A turbulent box's free wind at every sample point into ubuf (one look-up per point) and its disc average
    over the leading nb blade points -- the same values in the same order as
    :func:`fowt.alm._kernel.box_rotor_average`, so the per-step path's separate average is the same bits."""
    K.box_velocity_points(box, wind, t, pbuf, ubuf)
    if nb == 0:
        return K.box_velocity(box, wind, t, rv[K.RV_APEX][0], rv[K.RV_APEX][1], rv[K.RV_APEX][2])
    n = w_sec.shape[0]
    s0 = 0.0
    s1 = 0.0
    s2 = 0.0
    sw = 0.0
    for j in range(nb):
        wj = w_sec[j % n]
        s0 += wj * ubuf[j, 0]
        s1 += wj * ubuf[j, 1]
        s2 += wj * ubuf[j, 2]
        sw += wj
    return s0 / sw, s1 / sw, s2 / sw


def relative_speed(f0, f1, f2, rv, wind_dir):
    """The reference speed of :meth:`fowt.coupling.loop.Simulation.reference_speed`: the free reference wind
    (f0, f1, f2) less the hub velocity, along the wind direction (at least 1e-6)."""
    hv = rv[K.RV_HUB_VEL]
    v = ((f0 - hv[0]) * wind_dir[0] + (f1 - hv[1]) * wind_dir[1]) + (f2 - hv[2]) * wind_dir[2]
    return max(v, 1e-6)


def normal_wind(wind, f0, f1, f2, rv):
    """The rotor-normal wind of the induction for :func:`fowt.alm._kernel.engineering_sample`: a turbulent
    box's disc average less the hub velocity along the shaft (the kernel's own formula), else nan (the kernel
    takes the power law at the hub itself)."""
    if not (wind.shape[0] > K.W_TURB and wind[K.W_TURB] != 0.0):
        return math.nan
    hv = rv[K.RV_HUB_VEL]
    e = rv[K.RV_SHAFT]
    return ((f0 - hv[0]) * e[0] + (f1 - hv[1]) * e[1]) + (f2 - hv[2]) * e[2]


def aero_step(kc, sc, drag_s, n_nacelle, pose, vel, azimuth, omega, pitch, pitch_rate, flap, edge, torsion,
              flap_rate, edge_rate, torsion_rate, pts, bv, bs, rv,
              pbuf, ubuf, wind, box, t, shadow, tower_z, tower_d, induction, tip_radius, rotation_sign, r_sec, a, ap,
              F, w_sec, w_sum, wind_dir,
              airfoil, drag, fo, grid, bucket, bconst, polars, force, so, io,
              blades, fb, ib, dims, bu, bv_, ba, scal, pit, bout, uva, react, ua_state, ua_par, ua_tab, ua_ctl, tw):
    """Steps 2-5 of the coupled step (module docstring). pbuf/ubuf (N + 1, 3): sample points and velocities
    (the last row the monitor point); fo[FO_WIND] and fo[FO_RHO] as the loop sets them (rho already in fo);
    ua_*: the dynamic-stall model of the forces (:mod:`fowt.alm.unsteady`, its time set by the caller); tw:
    the flexible tower's kinematics vector (K.TW_*; [0]: rigid). Returns (status, u_ref)."""
    rc = K.rotor_kinematics(kc, sc, drag_s, n_nacelle, pose, vel, azimuth, omega, 0.0, 0.0, pitch, pitch_rate,
                            flap, edge, torsion, flap_rate, edge_rate, torsion_rate, pts, bv, bs, rv, tw)
    if rc != 0:
        return BAD_KINEMATICS, 0.0
    N = pts.shape[1]
    nb = bs.shape[1]
    sample_points(pts, rv, pbuf)
    # the free reference wind once per step (a turbulent box: its disc average, for the induction and u_ref;
    # the box's free wind at every point then goes into the sample as given)
    turb = turbulent(wind)
    if turb:
        f0, f1, f2 = box_free_wind(box, wind, t, pbuf, ubuf, nb, w_sec, rv)
    else:
        f0, f1, f2 = free_reference_wind(wind, box, t, rv, pts[2, 0:nb], w_sec)
    K.engineering_sample(pbuf, ubuf, 1 if turb else 0, wind, box, t, shadow, rv[K.RV_TOWER_BASE], rv[K.RV_TOWER_TOP], tower_z,
                         tower_d, induction, rv[K.RV_APEX], rv[K.RV_SHAFT], rv[K.RV_HUB_VEL],
                         normal_wind(wind, f0, f1, f2, rv), omega, tip_radius, rotation_sign, r_sec, a, ap, F,
                         w_sec, w_sum, pts[2, 0:nb])
    for j in range(N):
        if not (math.isfinite(ubuf[j, 0]) and math.isfinite(ubuf[j, 1]) and math.isfinite(ubuf[j, 2])):
            return BAD_FLOW, 0.0
    u_ref = relative_speed(f0, f1, f2, rv, wind_dir)
    if not (math.isfinite(u_ref) and u_ref > 0.0):
        return BAD_FLOW, u_ref
    fo[K.FO_WIND] = u_ref
    rc = K.rotor_forces(sc, airfoil, drag, fo, grid, bucket, bconst, polars, n_nacelle, omega, pts, bv, bs, rv,
                        ubuf[0:N], force, so, io, ua_state, ua_par, ua_tab, ua_ctl)
    if rc >= 0:
        return BAD_FORCES, u_ref
    if blades:
        # 7. the blade beams under the point loads and the weight in the blade frames (RotorBlades stepper)
        B = pitch.shape[0]
        n = sc.shape[1]
        r0 = K.RV_ROOTS
        ok = SK_blades_step(fb, ib, dims, bu, bv_, ba, so[K.SO_FLAP].reshape((B, n)), so[K.SO_EDGE].reshape((B, n)),
                            so[K.SO_TORSION].reshape((B, n)), rv[r0 + 4 * B:r0 + 5 * B], scal, pit, bout, uva,
                            react)
        if not ok:
            return BAD_BLADES, u_ref
    return OK, u_ref


# loop state ``ls`` (floats, synced with the Python objects at chunk ends)
L_AZ, L_OMEGA, L_PITCH, L_GEN_TORQUE, L_FLOW_TIME, L_NEXT_SOLVE = 0, 1, 2, 3, 4, 5
L_C_TIME, L_C_FILT, L_C_INT, L_C_TORQUE, L_C_PITCH, L_C_VS, L_C_PC = 6, 7, 8, 9, 10, 11, 12
L_D_OMEGA, L_D_AZ, L_D_TIME, L_D_AERO, L_D_GEN = 13, 14, 15, 16, 17
L_B_TIME, L_ETA_T, L_ETA_V, L_ETA_OK, L_STATUS, L_OMEGA_N, L_REFACTOR_PITCH, L_N_FACT = 18, 19, 20, 21, 22, 23, 24, 25
# the torsional drivetrain's shaft twist and generator speed (LSS side); L_D_OMEGA / L_D_AZ are its rotor states
L_D_TWIST, L_D_WG = 26, 27
L_SIZE = 28
# constants ``cv``
(C_DT, C_GB, C_GB_EFF, C_GEN_EFF, C_SPIN, C_RHO, C_AREA, C_TIP, C_LAG_K, C_LAG, C_D_INERTIA, C_D_GB, C_D_EFF,
 C_P_TOL, C_W_TOL, C_F_DT, C_F_OMEGA, C_F_PITCH, C_CONTROL, C_BLADES, C_PLATFORM, C_WAVES, C_BEM, C_RPM,
 C_DEG, C_BEM_ON, C_IND_UPDATE, C_COS_YAW, C_COS_TILT, C_COS_PRECONE, C_BEM_R, C_BEM_RH, C_BEM_TIP_MODE,
 C_BEM_HUB, C_BEM_NB, C_TORS, C_JR, C_JGN, C_K_SHAFT, C_C_SHAFT, C_TWR, C_N_RN, C_FLEX) = range(43)
C_SIZE = 43
#: why :func:`advance_steps` stopped
DONE, STOP_BEFORE, BAD_ROW, PLATFORM_STATUS, STOP_REFACTOR = 0, 1, 2, 3, 4


def advance_steps(n_max, step0, ls, cv, rows, bound_index, bound_value,
                  kc, sc, drag_s, n_nacelle, pitch_ws, pitch_rate, dfm, pts, bv, bs, rv, pbuf, ubuf, wind, box,
                  shadow, tower_z, tower_d, tip_radius, rotation_sign, r_sec, a, ap, F, a_t, ap_t, w_sec, w_sum, wind_dir,
                  airfoil, drag, fo, grid, bucket, bconst, polars, force, so, io,
                  kconst, fb, ib, dims, bu, bvv, ba, scal, pit, bout, uva, react, kband, kcoef, tips, root,
                  blob, iv, st, pose6, vel6, tens, comp, ws, aero6,
                  bem_sc, bem_twist, bem_airfoil, bem_radius, bem_grid, bem_bucket, bem_bconst, bem_polars, scan,
                  best_scan, bem_out, twist_w, vy_w, bem_cache, ua_state, ua_par, ua_tab, ua_ctl, db_state, db_par,
                  el_par, el_diag, el_twist, el_lam, drv_pg, drv_x, twr_tp, twr_v, tw, twc, twy):
    """Up to n_max coupling steps of the engineering model from step index step0, in the order of
    :meth:`fowt.coupling.loop.Simulation.step_into`, each output row into rows[k]. Stops before a step the
    per-step path must run (the first step, any bad input, a blade refactorisation the compiled factorisation
    refuses), after a row the guard
    rejects and after a platform step with a status other than OK. A blade refactorisation due at (Omega, new
    pitch) runs here (:func:`fowt.struct._kernels.refactorise_packed`, the call RotorBlades makes on the
    per-step path) and is counted in ls[L_N_FACT]; the new factorised point is cv[C_F_OMEGA], cv[C_F_PITCH].
    The torsional drivetrain (cv[C_TORS]): drv_pg its [Phi | Gamma] step matrix, drv_x (2, 4) scratch.
    The tower-base and tower-top loads (cv[C_TWR]; the row's last 12 values): twr_tp their parameters
    (:func:`fowt.coupling.tower_loads.tower_load_parameters`), cv[C_N_RN] the blade and nacelle points, twr_v
    (6) scratch (the platform velocity at t_n).
    The flexible tower (cv[C_FLEX]; fowt.coupling.flexible_tower): tw its kinematics vector (a view of the
    platform state st: the modal states), twc its constants block, twy (11) scratch (the modal state at t_n, the
    rotor-nacelle assembly's angular velocity);
    its tower-top displacement goes into the row before the tower loads, its generalised forces into aero6[6:10].
    Returns (steps done, why)."""
    dt = cv[C_DT]
    B = pitch_ws.shape[0]
    n = sc.shape[1]
    N = pts.shape[1]
    r0 = K.RV_ROOTS
    width = rows.shape[1]
    m_lines = tens.shape[0]
    for k in range(n_max):
        t = (step0 + k) * dt
        # re-solve of the BEM induction due (EngineeringFlow.observe); at t = 0 the per-step path does it
        solve = False
        if cv[C_BEM_ON] != 0.0:
            ft = ls[L_FLOW_TIME]
            if ft == 0.0 or cv[C_BEM] == 0.0:
                return k, STOP_BEFORE
            solve = ft >= ls[L_NEXT_SOLVE] - 1e-9
        omega = ls[L_OMEGA]
        pitch_n = ls[L_PITCH]
        # 4. controllers (into locals; committed with the step); they measure the generator speed
        tors = cv[C_TORS] != 0.0
        wg = ls[L_D_WG] if tors else omega
        gen_speed = wg * cv[C_GB]
        if cv[C_CONTROL] != 0.0:
            if not math.isfinite(gen_speed):
                return k, STOP_BEFORE
            dt_filter = t - ls[L_C_TIME]
            if dt_filter < 0:
                return k, STOP_BEFORE
            q_c, p_c, vs_c, pc_c, i_c, f_c = CK_baseline_update(
                t, dt_filter, gen_speed, ls[L_C_FILT], pitch_n, ls[L_C_TORQUE], ls[L_C_PITCH], ls[L_C_VS],
                ls[L_C_PC], ls[L_C_INT], kconst)
            gen_torque = q_c
            pitch_new = p_c
        else:
            gen_torque = ls[L_GEN_TORQUE]
            pitch_new = pitch_n
        # blade refactorisation due at (Omega, new pitch): the per-step path does it
        if cv[C_BLADES] != 0.0:
            fo_w = cv[C_F_OMEGA]
            if not math.isfinite(pitch_new) or cv[C_F_DT] != dt:
                return k, STOP_BEFORE
            w2f = fo_w * fo_w
            if abs(pitch_new - cv[C_F_PITCH]) > cv[C_P_TOL] or abs(
                    omega * omega - w2f) > cv[C_W_TOL] * max(w2f, 1e-12):
                if not (math.isfinite(omega) and SK_refactorise(fb, dims, kband, kcoef, omega, pitch_new)):
                    ls[L_REFACTOR_PITCH] = pitch_new   # the caller's refactorisation names the bad point
                    return k, STOP_REFACTOR
                cv[C_F_OMEGA] = omega
                cv[C_F_PITCH] = pitch_new
                scal[1] = omega
                scal[2] = pitch_new
                ls[L_N_FACT] += 1.0
        # 1. platform pose and velocity at t_n
        if cv[C_PLATFORM] != 0.0:
            for j in range(6):
                pose6[j] = st[j]
        # 2.-5. kinematics, inflow, reference speed, forces (the pitch at t_n)
        for j in range(B):
            pitch_ws[j] = pitch_n
        rc = K.rotor_kinematics(kc, sc, drag_s, n_nacelle, pose6, vel6, ls[L_AZ], omega, 0.0, 0.0, pitch_ws,
                                pitch_rate, dfm[0], dfm[1], dfm[2], dfm[3], dfm[4], dfm[5], pts, bv, bs, rv, tw)
        if rc != 0:
            return k, STOP_BEFORE
        nb = bs.shape[1]
        ft = ls[L_FLOW_TIME]
        # the free reference wind once per step (a turbulent box: its disc average over the blade points, from
        # the box's free wind at every sample point, which then goes into the sample as given)
        sample_points(pts, rv, pbuf)
        turb = turbulent(wind)
        if turb:
            f0, f1, f2 = box_free_wind(box, wind, ft, pbuf, ubuf, nb, w_sec, rv)
        else:
            f0, f1, f2 = free_reference_wind(wind, box, ft, rv, pts[2, 0:nb], w_sec)
        if solve:
            # EngineeringFlow._solve_bem at the observation of this step (compiled path, same operations)
            hv = rv[K.RV_HUB_VEL]
            e = rv[K.RV_SHAFT]
            un = ((f0 - hv[0]) * e[0] + (f1 - hv[1]) * e[1]) + (f2 - hv[2]) * e[2]
            db_par[DB_U0] = un
            if un <= 0.1 or omega <= 1e-3:
                for j in range(a_t.shape[0]):
                    a_t[j] = 0.0
                    ap_t[j] = 0.0
            else:
                V = un / cv[C_COS_TILT]
                pc = min(max(pitch_n, -1.5), 1.5)
                for j in range(twist_w.shape[0]):
                    off = bs[3, j]
                    if not math.isfinite(off):
                        return k, STOP_BEFORE
                    twist_w[j] = (bem_twist[j] + off) + pc
                vx = V * cv[C_COS_YAW] * cv[C_COS_TILT] * cv[C_COS_PRECONE]
                lo = 1e-9 * max(vx, 1.0)
                for j in range(vy_w.shape[0]):
                    vy_w[j] = max(omega * bem_radius[j], lo)
                tsr = omega * cv[C_BEM_R] / V
                K.bem_induction(bem_sc, twist_w, bem_airfoil, vx, vy_w, int(cv[C_BEM_NB]), cv[C_BEM_R], cv[C_BEM_RH],
                                int(cv[C_BEM_TIP_MODE]), cv[C_BEM_HUB] != 0.0, tsr, bem_grid, bem_bucket, bem_bconst,
                                bem_polars, scan, best_scan, 1e-10, 100, bem_out, bem_cache)
                for j in range(a_t.shape[0]):
                    a_t[j] = bem_out[0, j]
                    ap_t[j] = bem_out[1, j]
                    F[j] = bem_out[2, j]
            if cv[C_LAG] == 0.0:
                for j in range(a.shape[0]):
                    a[j] = a_t[j]
                    ap[j] = ap_t[j]
            ls[L_NEXT_SOLVE] = ls[L_FLOW_TIME] + cv[C_IND_UPDATE]
        if el_par[0] != 0.0 and cv[C_BEM] != 0.0:
            # per-element BEM induction at the blade points (fowt.alm.element_bem), as EngineeringFlow samples
            EB_element_sample(pbuf, ubuf, wind, box, ft, shadow, rv[K.RV_TOWER_BASE], rv[K.RV_TOWER_TOP], tower_z,
                              tower_d, rv[K.RV_APEX], rv[K.RV_SHAFT], rv[K.RV_HUB_VEL], math.nan, omega,
                              tip_radius, rotation_sign, r_sec, a, ap, F, w_sec, w_sum, nb, pts, bv, bs, rv, bem_sc,
                              bem_twist, bem_airfoil, bem_grid, bem_bucket, bem_bconst, bem_polars, scan, best_scan,
                              bem_out, bem_cache, el_twist, el_lam, el_par, el_diag)
        else:
            K.engineering_sample(pbuf, ubuf, 1 if turb else 0, wind, box, ft, shadow, rv[K.RV_TOWER_BASE],
                                 rv[K.RV_TOWER_TOP], tower_z, tower_d, cv[C_BEM] != 0.0, rv[K.RV_APEX],
                                 rv[K.RV_SHAFT], rv[K.RV_HUB_VEL], normal_wind(wind, f0, f1, f2, rv), omega,
                                 tip_radius, rotation_sign, r_sec, a, ap, F, w_sec, w_sum, pts[2, 0:nb])
        for j in range(N):
            if not (math.isfinite(ubuf[j, 0]) and math.isfinite(ubuf[j, 1]) and math.isfinite(ubuf[j, 2])):
                return k, STOP_BEFORE
        u_ref = relative_speed(f0, f1, f2, rv, wind_dir)
        if not (math.isfinite(u_ref) and u_ref > 0.0):
            return k, STOP_BEFORE
        fo[K.FO_WIND] = u_ref
        fo[K.FO_RHO] = cv[C_RHO]
        ua_ctl[UA_CTL_T] = t
        rc = K.rotor_forces(sc, airfoil, drag, fo, grid, bucket, bconst, polars, n_nacelle, omega, pts, bv, bs,
                            rv, ubuf[0:N], force, so, io, ua_state, ua_par, ua_tab, ua_ctl)
        if rc >= 0:
            return k, STOP_BEFORE
        torque = io[K.IO_TORQUE]
        if cv[C_CONTROL] == 0.0:   # prescribed speed: the generator balances the aerodynamic torque
            gen_torque = cv[C_GB_EFF] * torque / cv[C_GB]
        # 7. blades into temporaries
        if cv[C_BLADES] != 0.0:
            for j in range(B):
                pit[j] = pitch_new
            scal[0] = omega
            ok = SK_blades_step(fb, ib, dims, bu, bvv, ba, so[K.SO_FLAP].reshape((B, n)),
                                so[K.SO_EDGE].reshape((B, n)), so[K.SO_TORSION].reshape((B, n)),
                                rv[r0 + 4 * B:r0 + 5 * B], scal, pit, bout, uva, react)
            if not ok:
                return k, STOP_BEFORE
        # 8. drivetrain
        wg1 = wg
        tw1 = 0.0
        wr_n = ls[L_D_OMEGA]
        if cv[C_CONTROL] != 0.0 and tors:
            # rotor and generator on the torsional shaft (fowt.control.drivetrain.torsional_step)
            xi = drv_x[0]
            xi[0] = ls[L_D_AZ]
            xi[1] = ls[L_D_TWIST]
            xi[2] = ls[L_D_OMEGA]
            xi[3] = ls[L_D_WG]
            if not CK_torsional_step(drv_pg, xi, torque, gen_torque, drv_x[1]):
                return k, STOP_BEFORE
            az1 = drv_x[1, 0]
            tw1 = drv_x[1, 1]
            omega1 = drv_x[1, 2]
            wg1 = drv_x[1, 3]
        elif cv[C_CONTROL] != 0.0:
            omega1 = omega + dt * (torque - cv[C_D_GB] * gen_torque / cv[C_D_EFF]) / cv[C_D_INERTIA]
            if not math.isfinite(omega1):
                return k, STOP_BEFORE
            az1 = (ls[L_D_AZ] + 0.5 * dt * (omega + omega1)) % (2.0 * math.pi)
        else:
            omega1 = omega
            az1 = (ls[L_AZ] + omega * dt) % (2.0 * math.pi)
        # ---- the output row at t_n (commands of step 4, blade response at t_n)
        row = rows[k]
        q = 0.5 * cv[C_RHO] * cv[C_AREA] * (u_ref * u_ref)
        power = io[K.IO_POWER]
        thrust = io[K.IO_THRUST]
        RPM, DEG = cv[C_RPM], cv[C_DEG]
        row[0] = t
        row[1] = ubuf[N, 0]
        row[2] = ubuf[N, 1]
        row[3] = ubuf[N, 2]
        row[4] = u_ref
        row[5] = omega * RPM
        row[6] = wg * cv[C_GB] * RPM
        row[7] = ls[L_AZ] * DEG
        row[8] = pitch_new * DEG
        row[9] = torque
        row[10] = gen_torque
        row[11] = power
        row[12] = cv[C_GEN_EFF] * gen_torque * wg * cv[C_GB]
        row[13] = thrust
        row[14] = power / (q * u_ref)
        row[15] = thrust / q
        row[16] = omega * cv[C_TIP] / u_ref
        o = 17
        for j in range(n):
            row[o + j] = so[K.SO_ALPHA, j] * DEG
        o += n
        for b in range(B):
            if cv[C_BLADES] != 0.0:
                row[o + b] = root[0, b]
                row[o + B + b] = root[1, b]
            else:
                row[o + b] = io[K.IO_OOP + b]
                row[o + B + b] = io[K.IO_OOP + B + b]
        row[o + 2 * B] = io[K.IO_LSS_NORM]
        row[o + 2 * B + 1] = io[K.IO_YAW]
        o += 2 * B + 2
        for b in range(B):
            row[o + b] = tips[0, b]
            row[o + B + b] = tips[1, b]
            row[o + 2 * B + b] = tips[2, b]
        o += 3 * B
        for j in range(6):
            row[o + j] = pose6[j]
            row[o + 6 + j] = vel6[j]
        for j in range(3, 6):
            row[o + j] *= DEG
            row[o + 6 + j] *= DEG
        o += 12
        if cv[C_PLATFORM] != 0.0 and cv[C_WAVES] != 0.0:
            if ls[L_ETA_OK] != 0.0 and ls[L_ETA_T] == t:
                row[o] = ls[L_ETA_V]
            else:
                row[o] = HK_wave_elevation(comp, ws, st[0], st[1], t)
        else:
            row[o] = 0.0
        if width > o + 1:
            for j in range(m_lines):
                row[o + 1 + j] = tens[j]
        if tors:   # the low-speed-shaft torque at t_n, last in the row
            row[o + 1 + m_lines] = cv[C_K_SHAFT] * ls[L_D_TWIST] + cv[C_C_SHAFT] * (ls[L_D_OMEGA] - ls[L_D_WG])
        flex = cv[C_FLEX] != 0.0
        if flex:   # the tower-top displacement at t_n (before the tower loads)
            ot = width - 14
            row[ot] = tw[K.TW_P] * tw[K.TW_Q] + tw[K.TW_P + 1] * tw[K.TW_Q + 1]
            row[ot + 1] = tw[K.TW_P + 2] * tw[K.TW_Q + 2] + tw[K.TW_P + 3] * tw[K.TW_Q + 3]
        # ---- commit: blades, controller, drivetrain
        if cv[C_BLADES] != 0.0:
            for i_ in range(bu.shape[0]):
                for b in range(B):
                    bu[i_, b] = uva[0, i_, b]
                    bvv[i_, b] = uva[1, i_, b]
                    ba[i_, b] = uva[2, i_, b]
            ls[L_B_TIME] += dt
            nf = bu.shape[0]
            for b in range(B):
                tips[0, b] = bu[nf - 5, b]
                tips[1, b] = bu[nf - 3, b]
                tips[2, b] = bu[nf - 1, b] * (180.0 / math.pi)
                root[0, b] = react[1, b]
                root[1, b] = -react[3, b]
                for j in range(n):
                    dfm[0, b, j] = bout[b, 0, 0, j]
                    dfm[1, b, j] = bout[b, 0, 2, j]
                    dfm[2, b, j] = bout[b, 0, 4, j]
                    dfm[3, b, j] = bout[b, 1, 0, j]
                    dfm[4, b, j] = bout[b, 1, 2, j]
                    dfm[5, b, j] = bout[b, 1, 4, j]
        if cv[C_CONTROL] != 0.0:
            ls[L_C_TORQUE], ls[L_C_PITCH], ls[L_C_VS], ls[L_C_PC], ls[L_C_INT], ls[L_C_FILT] = \
                q_c, p_c, vs_c, pc_c, i_c, f_c
            ls[L_C_TIME] = t
            ls[L_D_OMEGA] = omega1
            ls[L_D_AZ] = az1
            if tors:
                ls[L_D_TWIST] = tw1
                ls[L_D_WG] = wg1
            ls[L_D_TIME] += dt
            ls[L_D_AERO] = torque
            ls[L_D_GEN] = gen_torque
        ls[L_GEN_TORQUE] = gen_torque
        ls[L_OMEGA_N] = omega
        ls[L_PITCH] = pitch_new
        ls[L_OMEGA] = omega1
        ls[L_AZ] = az1
        # 9. platform
        status = 0
        s0, s1, s2 = rv[K.RV_SHAFT, 0], rv[K.RV_SHAFT, 1], rv[K.RV_SHAFT, 2]
        if tors:   # H = J_r Omega_r + J_g N Omega_g (Simulation._finish_step, the same sums)
            jr, jgn = cv[C_JR], cv[C_JGN]
            hs = jr * wr_n + jgn * wg
            ks = (jr * (omega1 - wr_n) + jgn * (wg1 - wg)) / dt
        else:
            si = cv[C_SPIN]
            hs, ks = si * omega, si * (omega1 - omega) / dt
        for j in range(6):
            twr_v[j] = vel6[j]
        if flex:   # the modes' generalised forces, and their state at t_n for the tower loads; the RNA turns
            # at the platform's rate plus the tower top's (its gyroscopic moment: twy[8:11])
            FT_rna_angular_velocity(tw, pose6, vel6[3:6], twy[8:11])
            FT_generalised_forces(tw, pose6, rv[K.RV_TOWER_TOP], pts[0], force, int(cv[C_N_RN]), hs, ks,
                                  rv[K.RV_SHAFT], twy[8:11], aero6[6:10])
            for j in range(8):
                twy[j] = tw[K.TW_Q + j]
        if cv[C_PLATFORM] != 0.0:
            h0, h1, h2 = hs * s0, hs * s1, hs * s2
            w0, w1, w2 = vel6[3], vel6[4], vel6[5]
            if flex:
                w0, w1, w2 = twy[8], twy[9], twy[10]
            lf = K.IO_LOAD_F
            aero6[0] = io[lf]
            aero6[1] = io[lf + 1]
            aero6[2] = io[lf + 2]
            aero6[3] = io[lf + 3] - (ks * s0 + (w1 * h2 - w2 * h1))
            aero6[4] = io[lf + 4] - (ks * s1 + (w2 * h0 - w0 * h2))
            aero6[5] = io[lf + 5] - (ks * s2 + (w0 * h1 - w1 * h0))
            PK_platform_step(blob, iv, st, aero6, t, dt)
            status = int(st[16])
            ls[L_STATUS] = status
            if status == 0 or status == 3 or status == 4:
                for j in range(6):
                    vel6[j] = st[23 + j]
                ls[L_ETA_T] = t + dt
                ls[L_ETA_V] = st[35]
                ls[L_ETA_OK] = 1.0
            if status == 0:
                o2 = 36 + 2 * m_lines
                for j in range(m_lines):
                    tens[j] = st[o2 + j]
        elif flex:
            # the tower on a fixed base (fowt.coupling.flexible_tower.FixedBaseTower.advance); a non-finite state
            # stops the next step's kinematics, and the per-step path names it
            FT_fixed_tower_step(twc, tw, aero6[6:10], dt)
        if cv[C_TWR] != 0.0 and flex:
            TL_tower_loads_flexible(twr_tp, twc, tw, pose6, twr_v, vel6, dt, pts[0], force, int(cv[C_N_RN]), hs,
                                    ks, rv[K.RV_SHAFT], twy, tw[K.TW_Q:K.TW_Q + 8], row[width - 12:width])
        elif cv[C_TWR] != 0.0:
            # the tower loads at t_n (fowt.coupling.tower_loads, as Simulation._finish_step) with the platform
            # velocity at t_n and t_n+1 (vel6 holds it after a step; unchanged after a failed one or without one)
            TL_tower_loads(twr_tp, pose6, twr_v, vel6, dt, pts[0], force, int(cv[C_N_RN]), hs, ks, rv[K.RV_SHAFT],
                           row[width - 12:width])
        # 10. flow: the induction lag, the clock
        if cv[C_BEM] != 0.0:
            if db_par[0] != 0.0:      # Oye's dynamic inflow (fowt.alm.dynamic_inflow)
                DI_step(a, ap, a_t, ap_t, db_state, db_par, r_sec, w_sec, dt)
            elif cv[C_LAG] != 0.0:
                K.induction_lag(a, ap, a_t, ap_t, cv[C_LAG_K])
            else:
                for j in range(a.shape[0]):
                    a[j] = a_t[j]
                    ap[j] = ap_t[j]
        ls[L_FLOW_TIME] += dt
        if status != 0:
            return k + 1, PLATFORM_STATUS
        if not PK_row_ok(row, bound_index, bound_value):
            return k + 1, BAD_ROW
    return n_max, DONE


if _jit.KERNELS and K.AVAILABLE and SK_blades_step is not None:
    sample_points = kernel(sample_points, error_model="numpy")
    free_reference_wind = kernel(free_reference_wind, error_model="numpy")
    relative_speed = kernel(relative_speed, error_model="numpy")
    turbulent = kernel(turbulent, error_model="numpy")
    box_free_wind = kernel(box_free_wind, error_model="numpy")
    normal_wind = kernel(normal_wind, error_model="numpy")
    aero_step = kernel(aero_step, error_model="numpy")
    advance_steps = kernel(advance_steps, error_model="numpy")
    AVAILABLE = True

    def _refresh_cache() -> None:
        """Flush the on-disk cache of the fused kernels when a module they compose changed (numba checks only
        the caller's own file)."""
        from fowt._jit import flush_cache_when_callees_change
        from fowt.control import _kernel as ck
        from fowt.control import baseline as cb
        from fowt.coupling import _platform_kernel as pk
        from fowt.hydro import _kernel as hk
        from fowt.hydro import _potential_kernel as hp
        from fowt.mooring import _kernel as mk
        from fowt.struct import _kernels as sk

        from fowt.control import drivetrain as cd
        from fowt.coupling import tower_loads as tl
        from fowt.coupling import flexible_tower as ft
        from fowt import geometry as geo

        flush_cache_when_callees_change((aero_step, advance_steps),
                                        (K, ck, cb, cd, pk, hk, hp, mk, sk, UA, DI, EB, tl, ft, geo),
                                        "_step_kernel")

    _refresh_cache()
else:  # pragma: no cover
    AVAILABLE = False

__all__ = ["AVAILABLE", "aero_step", "OK", "BAD_KINEMATICS", "BAD_FLOW", "BAD_FORCES"]
