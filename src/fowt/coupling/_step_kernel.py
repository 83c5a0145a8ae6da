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
from collections import namedtuple

import numpy as np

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

from fowt.control._kernel import baseline_update as CK_baseline_update
from fowt.control._kernel import torsional_step as CK_torsional_step
from fowt.control.drivetrain import rigid_step as CD_rigid_step
from fowt.coupling._platform_kernel import platform_step as PK_platform_step
from fowt.coupling._platform_kernel import row_ok as PK_row_ok
from fowt.coupling.rotor_row import DEG
from fowt.coupling.rotor_row import rotor_head as RR_rotor_head
from fowt.coupling.rotor_row import tower_top_displacement as RR_tower_top_displacement
from fowt.coupling.spin import carried_load as SP_carried_load
from fowt.coupling.spin import spin_momentum as SP_spin_momentum
from fowt.coupling.tower_loads import tower_loads as TL_tower_loads
from fowt.coupling.tower_loads import tower_loads_flexible as TL_tower_loads_flexible
from fowt.coupling.flexible_tower import generalised_forces as FT_generalised_forces
from fowt.coupling.flexible_tower import fixed_tower_step as FT_fixed_tower_step
from fowt.coupling.flexible_tower import rna_angular_velocity as FT_rna_angular_velocity
from fowt.hydro._kernel import wave_elevation as HK_wave_elevation
from fowt.struct._kernels import blades_step as SK_blades_step
from fowt.struct._kernels import refactorise_packed as SK_refactorise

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


def aero_step(rotor, inflow, elastic, blades, pose, vel, azimuth, omega, deform, samples, t, induction):
    """Steps 2-5 and 7 of the coupled step (module docstring) in the records of :func:`advance_steps`
    (``rotor``: :class:`fowt.alm.compiled.RotorArrays`, ``inflow``: :class:`fowt.coupling.engineering.InflowArrays`,
    ``blades``: :class:`fowt.struct.blades.BladeArrays`, advanced when ``elastic``). deform: the blades'
    flap, edge, torsion (B, n) and their rates (a tuple of six arrays). samples: (sample_xyz, sample_uvw,
    wind_direction), the sample points and velocities (N + 1, 3; the last row the monitor point) and the unit wind
    direction; the rotor's force options
    (FO_WIND, FO_RHO) and its dynamic-stall time as the loop sets them; induction: whether the BEM induction
    applies. Returns (status, u_ref)."""
    sample_xyz, sample_uvw, wind_direction = samples
    rc = K.rotor_kinematics(rotor.kinematics_const, rotor.section_const, rotor.drag_stations, rotor.n_nacelle, pose,
                            vel, azimuth, omega, 0.0, 0.0, rotor.pitch, rotor.pitch_rate, deform[0], deform[1],
                            deform[2], deform[3], deform[4], deform[5], rotor.points, rotor.blade_axes,
                            rotor.blade_state, rotor.rotor_vectors, rotor.tower_kinematics)
    if rc != 0:
        return BAD_KINEMATICS, 0.0
    N = rotor.points.shape[1]
    nb = rotor.blade_state.shape[1]
    sample_points(rotor.points, rotor.rotor_vectors, sample_xyz)
    # the free reference wind once per step (a turbulent box: its disc average, for the induction and u_ref;
    # the box's free wind at every point then goes into the sample as given)
    turb = turbulent(inflow.wind)
    if turb:
        f0, f1, f2 = box_free_wind(inflow.box, inflow.wind, t, sample_xyz, sample_uvw, nb, inflow.section_weights,
                                   rotor.rotor_vectors)
    else:
        f0, f1, f2 = free_reference_wind(inflow.wind, inflow.box, t, rotor.rotor_vectors, rotor.points[2, 0:nb],
                                         inflow.section_weights)
    K.engineering_sample(sample_xyz, sample_uvw, 1 if turb else 0, inflow.wind, inflow.box, t, inflow.shadow,
                         rotor.rotor_vectors[K.RV_TOWER_BASE], rotor.rotor_vectors[K.RV_TOWER_TOP], inflow.tower_z,
                         inflow.tower_d, induction, rotor.rotor_vectors[K.RV_APEX], rotor.rotor_vectors[K.RV_SHAFT],
                         rotor.rotor_vectors[K.RV_HUB_VEL], normal_wind(inflow.wind, f0, f1, f2, rotor.rotor_vectors),
                         omega, inflow.tip_radius, inflow.rotation_sign, inflow.radius, inflow.a, inflow.ap,
                         inflow.tip_factor, inflow.section_weights, inflow.weight_sum, rotor.points[2, 0:nb])
    for j in range(N):
        if not (math.isfinite(sample_uvw[j, 0]) and math.isfinite(sample_uvw[j, 1])
                and math.isfinite(sample_uvw[j, 2])):
            return BAD_FLOW, 0.0
    u_ref = relative_speed(f0, f1, f2, rotor.rotor_vectors, wind_direction)
    if not (math.isfinite(u_ref) and u_ref > 0.0):
        return BAD_FLOW, u_ref
    rotor.force_options[K.FO_WIND] = u_ref
    rc = K.rotor_forces(rotor.section_const, rotor.airfoil, rotor.drag, rotor.force_options, rotor.polar_grid,
                        rotor.polar_bucket, rotor.polar_bconst, rotor.polars, rotor.n_nacelle, omega, rotor.points,
                        rotor.blade_axes, rotor.blade_state, rotor.rotor_vectors, sample_uvw[0:N], rotor.forces,
                        rotor.section_out, rotor.integral_out, rotor.stall_state, rotor.stall_params,
                        rotor.stall_table, rotor.stall_control)
    if rc >= 0:
        return BAD_FORCES, u_ref
    if elastic:
        # 7. the blade beams under the point loads and the weight in the blade frames (RotorBlades stepper)
        B = rotor.pitch.shape[0]
        n = rotor.section_const.shape[1]
        r0 = K.RV_ROOTS
        ok = SK_blades_step(blades.packed, blades.index, blades.dims, blades.u, blades.v, blades.a,
                            rotor.section_out[K.SO_FLAP].reshape((B, n)),
                            rotor.section_out[K.SO_EDGE].reshape((B, n)),
                            rotor.section_out[K.SO_TORSION].reshape((B, n)),
                            rotor.rotor_vectors[r0 + 4 * B:r0 + 5 * B], blades.scalars, blades.pitch, blades.out,
                            blades.uva, blades.reactions)
        if not ok:
            return BAD_BLADES, u_ref
    return OK, u_ref


#: the loop state of a chunk (:func:`advance_steps`; floats, synced with the Python objects at chunk ends by
#: fowt.coupling.fused.FusedChunks): the rotor azimuth, speed and blade pitch, the generator torque, the flow's
#: clock and next BEM re-solve, the baseline controller's state (ctrl_*), the drivetrain's (drive_*: the rotor's
#: speed and azimuth, clock, last torques; torsional: the shaft twist and the generator speed on the LSS side),
#: the blades' clock, the wave elevation cached for the next row, the last platform status, the rotor speed at
#: t_n, the pitch a refused refactorisation was due at and the number of in-chunk refactorisations
LOOP_STATE = np.dtype([(name, np.float64) for name in (
    "azimuth", "rotor_speed", "pitch", "gen_torque", "flow_time", "next_solve", "ctrl_time", "ctrl_filtered_speed",
    "ctrl_integrator", "ctrl_last_torque", "ctrl_last_pitch", "ctrl_last_time_vs", "ctrl_last_time_pc",
    "drive_rotor_speed", "drive_azimuth", "drive_time", "drive_aero_torque", "drive_gen_torque", "blade_time",
    "eta_time", "eta_value", "eta_known", "platform_status", "rotor_speed_n", "refactor_pitch",
    "n_factorisations", "drive_twist", "drive_gen_speed")])
#: the chunk's constants (:func:`advance_steps`; set by fowt.coupling.fused.FusedChunks): the step, the rotor's
#: gearbox, efficiencies, spin inertia, air density, area and tip radius, the induction lag, the drivetrain's,
#: the blades' refactorisation tolerances and factorised point, which components are on, the BEM re-solve's
#: geometry, the torsional shaft, the tower loads and the flexible tower
CHUNK_CONST = np.dtype([(name, np.float64) for name in (
    "dt", "gearbox_ratio", "gearbox_efficiency", "generator_efficiency", "spin_inertia", "rho", "rotor_area",
    "tip_radius", "lag_gain", "lag_on", "drive_inertia", "drive_gearbox_ratio", "drive_gearbox_efficiency",
    "pitch_tolerance", "speed_tolerance", "factorised_dt", "factorised_speed", "factorised_pitch", "control_on",
    "blades_on", "platform_on", "waves_on", "bem_active", "induction_on", "induction_update",
    "cos_yaw", "cos_tilt", "cos_precone", "bem_tip_radius", "bem_hub_radius", "bem_tip_mode", "bem_hub_loss",
    "bem_n_blades", "torsional", "rotor_inertia", "generator_inertia_lss", "shaft_stiffness", "shaft_damping",
    "tower_loads_on", "n_rotor_nacelle", "flexible_tower")])
#: why :func:`advance_steps` stopped
DONE, STOP_BEFORE, BAD_ROW, PLATFORM_STATUS, STOP_REFACTOR = 0, 1, 2, 3, 4

#: the coupled loop's own buffers between the components inside a chunk (:func:`advance_steps`): the flow's
#: sample points and velocities (N + 1, 3; the last row the monitor point), the unit wind direction (3), the blade
#: response the next step's kinematics take (deform (6, B, n): flap, edge, torsion and their rates; tips (3, B):
#: flap, edge, torsion in degrees; root_moments (2, B): out-of-plane, in-plane), the platform pose and velocity at
#: t_n (6) and the loads on it (6; 10 with the flexible tower: its generalised forces last), and the guard's
#: bounds on the row (the row indices and their largest magnitudes, fowt.coupling.loop.RowLayout)
ChunkBuffers = namedtuple("ChunkBuffers", ("sample_xyz", "sample_uvw", "wind_direction", "deform", "tips",
                                           "root_moments", "pose", "velocity", "platform_loads", "bound_index",
                                           "bound_value"))


def advance_steps(n_max, step0, loop_state, chunk_const, rows, chunk, rotor, inflow, blades, platform, control,
                  tower):
    """Up to n_max coupling steps of the engineering model from step index step0, in the order of
    :meth:`fowt.coupling.loop.Simulation.step_into`, each output row into rows[k].

    Each component passes its own record of arrays, built by the component (its ``fused_arrays()``):
    ``rotor`` (:class:`fowt.alm.compiled.RotorArrays`), ``inflow`` (:class:`fowt.coupling.engineering.InflowArrays`),
    ``blades`` (:class:`fowt.struct.blades.BladeArrays`), ``platform``
    (:class:`fowt.coupling.platform_slot.PlatformArrays`), ``control`` (:class:`fowt.control._kernel.ControlArrays`),
    ``tower`` (:class:`fowt.coupling.tower_loads.TowerArrays`); ``chunk`` (:class:`ChunkBuffers`) holds the loop's
    buffers between them (sample points and velocities, the blade response, the platform pose, velocity and loads).
    loop_state (1,) :data:`LOOP_STATE` and chunk_const (1,) :data:`CHUNK_CONST`: the loop state and the chunk's
    constants; chunk.bound_index / bound_value: the guard's bounds on the row.

    Stops before a step the per-step path must run (the first step, any bad input, a blade refactorisation the
    compiled factorisation refuses), after a row the guard rejects and after a platform step with a status other
    than OK. A blade refactorisation due at (Omega, new pitch) runs here
    (:func:`fowt.struct._kernels.refactorise_packed`, the call RotorBlades makes on the per-step path) and is
    counted in state.n_factorisations; the new factorised point is const.factorised_speed / factorised_pitch.
    The torsional drivetrain (const.torsional): control.drivetrain_step its [Phi | Gamma] step matrix,
    drivetrain_work (2, 4) scratch. The tower-base and tower-top loads (const.tower_loads_on; the row's last 12
    values): tower.load_params their parameters (:func:`fowt.coupling.tower_loads.tower_load_parameters`),
    const.n_rotor_nacelle the blade and nacelle points, tower.velocity_n (6) scratch (the platform velocity at t_n).
    The flexible tower (const.flexible_tower; fowt.coupling.flexible_tower): rotor.tower_kinematics its kinematics
    vector (a view of the platform state: the modal states), tower.modal_block its constants block, tower.work (11)
    scratch (the modal state at t_n, the rotor-nacelle assembly's angular velocity); its tower-top displacement
    goes into the row before the tower loads, its generalised forces into chunk.platform_loads[6:10].
    Returns (steps done, why)."""
    state = loop_state[0]
    const = chunk_const[0]
    dt = const.dt
    B = rotor.pitch.shape[0]
    n = rotor.section_const.shape[1]
    N = rotor.points.shape[1]
    r0 = K.RV_ROOTS
    width = rows.shape[1]
    m_lines = platform.row_tail.shape[0]
    vectors = rotor.rotor_vectors
    uvw = chunk.sample_uvw
    tower_state = rotor.tower_kinematics
    for k in range(n_max):
        t = (step0 + k) * dt
        # re-solve of the BEM induction due (EngineeringFlow.observe); at t = 0 the per-step path does it
        solve = False
        if const.induction_on != 0.0:
            ft = state.flow_time
            if ft == 0.0 or const.bem_active == 0.0:
                return k, STOP_BEFORE
            solve = ft >= state.next_solve - 1e-9
        omega = state.rotor_speed
        pitch_n = state.pitch
        # 4. controllers (into locals; committed with the step); they measure the generator speed
        tors = const.torsional != 0.0
        wg = state.drive_gen_speed if tors else omega
        gen_speed = wg * const.gearbox_ratio
        if const.control_on != 0.0:
            if not math.isfinite(gen_speed):
                return k, STOP_BEFORE
            dt_filter = t - state.ctrl_time
            if dt_filter < 0:
                return k, STOP_BEFORE
            q_c, p_c, vs_c, pc_c, i_c, f_c = CK_baseline_update(
                t, dt_filter, gen_speed, state.ctrl_filtered_speed, pitch_n, state.ctrl_last_torque,
                state.ctrl_last_pitch, state.ctrl_last_time_vs, state.ctrl_last_time_pc, state.ctrl_integrator,
                control.constants)
            gen_torque = q_c
            pitch_new = p_c
        else:
            gen_torque = state.gen_torque
            pitch_new = pitch_n
        # blade refactorisation due at (Omega, new pitch): the per-step path does it
        if const.blades_on != 0.0:
            fo_w = const.factorised_speed
            if not math.isfinite(pitch_new) or const.factorised_dt != dt:
                return k, STOP_BEFORE
            w2f = fo_w * fo_w
            if abs(pitch_new - const.factorised_pitch) > const.pitch_tolerance or abs(
                    omega * omega - w2f) > const.speed_tolerance * max(w2f, 1e-12):
                if not (math.isfinite(omega) and SK_refactorise(blades.packed, blades.dims, blades.k_band,
                                                                blades.k_coef, omega, pitch_new)):
                    state.refactor_pitch = pitch_new   # the caller's refactorisation names the bad point
                    return k, STOP_REFACTOR
                const.factorised_speed = omega
                const.factorised_pitch = pitch_new
                blades.scalars[1] = omega
                blades.scalars[2] = pitch_new
                state.n_factorisations += 1.0
        # 1. platform pose and velocity at t_n
        if const.platform_on != 0.0:
            for j in range(6):
                chunk.pose[j] = platform.state[j]
        # 2.-5. kinematics, inflow, reference speed, forces (the pitch at t_n)
        for j in range(B):
            rotor.pitch[j] = pitch_n
        rc = K.rotor_kinematics(rotor.kinematics_const, rotor.section_const, rotor.drag_stations, rotor.n_nacelle,
                                chunk.pose, chunk.velocity, state.azimuth, omega, 0.0, 0.0, rotor.pitch,
                                rotor.pitch_rate,
                                chunk.deform[0], chunk.deform[1], chunk.deform[2], chunk.deform[3], chunk.deform[4],
                                chunk.deform[5], rotor.points, rotor.blade_axes, rotor.blade_state,
                                vectors, tower_state)
        if rc != 0:
            return k, STOP_BEFORE
        nb = rotor.blade_state.shape[1]
        ft = state.flow_time
        # the free reference wind once per step (a turbulent box: its disc average over the blade points, from
        # the box's free wind at every sample point, which then goes into the sample as given)
        sample_points(rotor.points, vectors, chunk.sample_xyz)
        turb = turbulent(inflow.wind)
        if turb:
            f0, f1, f2 = box_free_wind(inflow.box, inflow.wind, ft, chunk.sample_xyz, uvw, nb,
                                       inflow.section_weights, vectors)
        else:
            f0, f1, f2 = free_reference_wind(inflow.wind, inflow.box, ft, vectors, rotor.points[2, 0:nb],
                                             inflow.section_weights)
        if solve:
            # EngineeringFlow._solve_bem at the observation of this step (compiled path, same operations)
            hv = vectors[K.RV_HUB_VEL]
            e = vectors[K.RV_SHAFT]
            un = ((f0 - hv[0]) * e[0] + (f1 - hv[1]) * e[1]) + (f2 - hv[2]) * e[2]
            inflow.dbemt_params[DB_U0] = un
            if un <= 0.1 or omega <= 1e-3:
                for j in range(inflow.a_target.shape[0]):
                    inflow.a_target[j] = 0.0
                    inflow.ap_target[j] = 0.0
            else:
                V = un / const.cos_tilt
                pc = min(max(pitch_n, -1.5), 1.5)
                for j in range(inflow.bem_twist_work.shape[0]):
                    off = rotor.blade_state[3, j]
                    if not math.isfinite(off):
                        return k, STOP_BEFORE
                    inflow.bem_twist_work[j] = (inflow.bem_twist[j] + off) + pc
                vx = V * const.cos_yaw * const.cos_tilt * const.cos_precone
                lo = 1e-9 * max(vx, 1.0)
                for j in range(inflow.bem_vy_work.shape[0]):
                    inflow.bem_vy_work[j] = max(omega * inflow.bem_radius[j], lo)
                tsr = omega * const.bem_tip_radius / V
                K.bem_induction(inflow.bem_section_const, inflow.bem_twist_work, inflow.bem_airfoil, vx,
                                inflow.bem_vy_work, int(const.bem_n_blades), const.bem_tip_radius, const.bem_hub_radius,
                                int(const.bem_tip_mode), const.bem_hub_loss != 0.0, tsr, inflow.bem_grid,
                                inflow.bem_bucket, inflow.bem_bconst, inflow.bem_polars, inflow.bem_scan,
                                inflow.bem_best_scan, 1e-10, 100, inflow.bem_out, inflow.bem_cache)
                for j in range(inflow.a_target.shape[0]):
                    inflow.a_target[j] = inflow.bem_out[0, j]
                    inflow.ap_target[j] = inflow.bem_out[1, j]
                    inflow.tip_factor[j] = inflow.bem_out[2, j]
            if const.lag_on == 0.0:
                for j in range(inflow.a.shape[0]):
                    inflow.a[j] = inflow.a_target[j]
                    inflow.ap[j] = inflow.ap_target[j]
            state.next_solve = state.flow_time + const.induction_update
        if inflow.element_params[0] != 0.0 and const.bem_active != 0.0:
            # per-element BEM induction at the blade points (fowt.alm.element_bem), as EngineeringFlow samples
            EB_element_sample(chunk.sample_xyz, uvw, inflow.wind, inflow.box, ft, inflow.shadow,
                              vectors[K.RV_TOWER_BASE], vectors[K.RV_TOWER_TOP],
                              inflow.tower_z, inflow.tower_d, vectors[K.RV_APEX],
                              vectors[K.RV_SHAFT], vectors[K.RV_HUB_VEL], math.nan, omega,
                              inflow.tip_radius, inflow.rotation_sign, inflow.radius, inflow.a, inflow.ap,
                              inflow.tip_factor, inflow.section_weights, inflow.weight_sum, nb, rotor.points,
                              rotor.blade_axes, rotor.blade_state, vectors, inflow.bem_section_const,
                              inflow.bem_twist, inflow.bem_airfoil, inflow.bem_grid, inflow.bem_bucket,
                              inflow.bem_bconst, inflow.bem_polars, inflow.bem_scan, inflow.bem_best_scan,
                              inflow.bem_out, inflow.bem_cache, inflow.element_twist, inflow.element_lambda,
                              inflow.element_params, inflow.element_diag)
        else:
            K.engineering_sample(chunk.sample_xyz, uvw, 1 if turb else 0, inflow.wind, inflow.box, ft,
                                 inflow.shadow, vectors[K.RV_TOWER_BASE],
                                 vectors[K.RV_TOWER_TOP], inflow.tower_z, inflow.tower_d,
                                 const.bem_active != 0.0, vectors[K.RV_APEX], vectors[K.RV_SHAFT],
                                 vectors[K.RV_HUB_VEL],
                                 normal_wind(inflow.wind, f0, f1, f2, vectors), omega, inflow.tip_radius,
                                 inflow.rotation_sign, inflow.radius, inflow.a, inflow.ap, inflow.tip_factor,
                                 inflow.section_weights, inflow.weight_sum, rotor.points[2, 0:nb])
        for j in range(N):
            if not (math.isfinite(uvw[j, 0]) and math.isfinite(uvw[j, 1]) and math.isfinite(uvw[j, 2])):
                return k, STOP_BEFORE
        u_ref = relative_speed(f0, f1, f2, vectors, chunk.wind_direction)
        if not (math.isfinite(u_ref) and u_ref > 0.0):
            return k, STOP_BEFORE
        rotor.force_options[K.FO_WIND] = u_ref
        rotor.force_options[K.FO_RHO] = const.rho
        rotor.stall_control[UA_CTL_T] = t
        rc = K.rotor_forces(rotor.section_const, rotor.airfoil, rotor.drag, rotor.force_options, rotor.polar_grid,
                            rotor.polar_bucket, rotor.polar_bconst, rotor.polars, rotor.n_nacelle, omega,
                            rotor.points, rotor.blade_axes, rotor.blade_state, vectors,
                            uvw[0:N], rotor.forces, rotor.section_out, rotor.integral_out,
                            rotor.stall_state, rotor.stall_params, rotor.stall_table, rotor.stall_control)
        if rc >= 0:
            return k, STOP_BEFORE
        torque = rotor.integral_out[K.IO_TORQUE]
        if const.control_on == 0.0:   # prescribed speed: the generator balances the aerodynamic torque
            gen_torque = const.gearbox_efficiency * torque / const.gearbox_ratio
        # 7. blades into temporaries
        if const.blades_on != 0.0:
            for j in range(B):
                blades.pitch[j] = pitch_new
            blades.scalars[0] = omega
            ok = SK_blades_step(blades.packed, blades.index, blades.dims, blades.u, blades.v, blades.a,
                                rotor.section_out[K.SO_FLAP].reshape((B, n)),
                                rotor.section_out[K.SO_EDGE].reshape((B, n)),
                                rotor.section_out[K.SO_TORSION].reshape((B, n)),
                                vectors[r0 + 4 * B:r0 + 5 * B], blades.scalars, blades.pitch, blades.out,
                                blades.uva, blades.reactions)
            if not ok:
                return k, STOP_BEFORE
        # 8. drivetrain
        wg1 = wg
        tw1 = 0.0
        wr_n = state.drive_rotor_speed
        if const.control_on != 0.0 and tors:
            # rotor and generator on the torsional shaft (fowt.control.drivetrain.torsional_step)
            xi = control.drivetrain_work[0]
            xi[0] = state.drive_azimuth
            xi[1] = state.drive_twist
            xi[2] = state.drive_rotor_speed
            xi[3] = state.drive_gen_speed
            if not CK_torsional_step(control.drivetrain_step, xi, torque, gen_torque, control.drivetrain_work[1]):
                return k, STOP_BEFORE
            az1 = control.drivetrain_work[1, 0]
            tw1 = control.drivetrain_work[1, 1]
            omega1 = control.drivetrain_work[1, 2]
            wg1 = control.drivetrain_work[1, 3]
        elif const.control_on != 0.0:
            # the rigid drivetrain (fowt.control.drivetrain.rigid_step, Drivetrain.step's function)
            omega1, az1 = CD_rigid_step(False, omega, state.drive_azimuth, torque, gen_torque, dt,
                                        const.drive_inertia, const.drive_gearbox_ratio, const.drive_gearbox_efficiency)
            if not math.isfinite(omega1):
                return k, STOP_BEFORE
        else:
            omega1 = omega
            az1 = (state.azimuth + omega * dt) % (2.0 * math.pi)
        # ---- the output row at t_n (commands of step 4, blade response at t_n)
        row = rows[k]
        # the rotor's channels (fowt.coupling.rotor_row, the per-step path's function)
        RR_rotor_head(row, t, uvw[N], u_ref, omega, wg, state.azimuth, pitch_new, torque, gen_torque,
                      rotor.integral_out[K.IO_POWER], rotor.integral_out[K.IO_THRUST],
                      (const.rho, const.rotor_area, const.gearbox_ratio, const.generator_efficiency, const.tip_radius))
        o = 17
        for j in range(n):
            row[o + j] = rotor.section_out[K.SO_ALPHA, j] * DEG
        o += n
        for b in range(B):
            if const.blades_on != 0.0:
                row[o + b] = chunk.root_moments[0, b]
                row[o + B + b] = chunk.root_moments[1, b]
            else:
                row[o + b] = rotor.integral_out[K.IO_OOP + b]
                row[o + B + b] = rotor.integral_out[K.IO_OOP + B + b]
        row[o + 2 * B] = rotor.integral_out[K.IO_LSS_NORM]
        row[o + 2 * B + 1] = rotor.integral_out[K.IO_YAW]
        o += 2 * B + 2
        for b in range(B):
            row[o + b] = chunk.tips[0, b]
            row[o + B + b] = chunk.tips[1, b]
            row[o + 2 * B + b] = chunk.tips[2, b]
        o += 3 * B
        for j in range(6):
            row[o + j] = chunk.pose[j]
            row[o + 6 + j] = chunk.velocity[j]
        for j in range(3, 6):
            row[o + j] *= DEG
            row[o + 6 + j] *= DEG
        o += 12
        if const.platform_on != 0.0 and const.waves_on != 0.0:
            if state.eta_known != 0.0 and state.eta_time == t:
                row[o] = state.eta_value
            else:
                row[o] = HK_wave_elevation(platform.wave_components, platform.wave_work, platform.state[0],
                                           platform.state[1], t)
        else:
            row[o] = 0.0
        if width > o + 1:
            for j in range(m_lines):
                row[o + 1 + j] = platform.row_tail[j]
        if tors:   # the low-speed-shaft torque at t_n, last in the row
            row[o + 1 + m_lines] = const.shaft_stiffness * state.drive_twist + const.shaft_damping * (
                state.drive_rotor_speed - state.drive_gen_speed)
        flex = const.flexible_tower != 0.0
        if flex:   # the tower-top displacement at t_n (before the tower loads)
            ot = width - 14
            RR_tower_top_displacement(tower_state, K.TW_P, K.TW_Q, row[ot:ot + 2])
        # ---- commit: blades, controller, drivetrain
        if const.blades_on != 0.0:
            for i_ in range(blades.u.shape[0]):
                for b in range(B):
                    blades.u[i_, b] = blades.uva[0, i_, b]
                    blades.v[i_, b] = blades.uva[1, i_, b]
                    blades.a[i_, b] = blades.uva[2, i_, b]
            state.blade_time += dt
            nf = blades.u.shape[0]
            for b in range(B):
                chunk.tips[0, b] = blades.u[nf - 5, b]
                chunk.tips[1, b] = blades.u[nf - 3, b]
                chunk.tips[2, b] = blades.u[nf - 1, b] * (180.0 / math.pi)
                chunk.root_moments[0, b] = blades.reactions[1, b]
                chunk.root_moments[1, b] = -blades.reactions[3, b]
                for j in range(n):
                    chunk.deform[0, b, j] = blades.out[b, 0, 0, j]
                    chunk.deform[1, b, j] = blades.out[b, 0, 2, j]
                    chunk.deform[2, b, j] = blades.out[b, 0, 4, j]
                    chunk.deform[3, b, j] = blades.out[b, 1, 0, j]
                    chunk.deform[4, b, j] = blades.out[b, 1, 2, j]
                    chunk.deform[5, b, j] = blades.out[b, 1, 4, j]
        if const.control_on != 0.0:
            state.ctrl_last_torque = q_c
            state.ctrl_last_pitch = p_c
            state.ctrl_last_time_vs = vs_c
            state.ctrl_last_time_pc = pc_c
            state.ctrl_integrator = i_c
            state.ctrl_filtered_speed = f_c
            state.ctrl_time = t
            state.drive_rotor_speed = omega1
            state.drive_azimuth = az1
            if tors:
                state.drive_twist = tw1
                state.drive_gen_speed = wg1
            state.drive_time += dt
            state.drive_aero_torque = torque
            state.drive_gen_torque = gen_torque
        state.gen_torque = gen_torque
        state.rotor_speed_n = omega
        state.pitch = pitch_new
        state.rotor_speed = omega1
        state.azimuth = az1
        # 9. platform
        status = 0
        # the spinning parts' angular momentum and its rate (fowt.coupling.spin, the per-step path's function)
        hs, ks = SP_spin_momentum(tors, const.rotor_inertia, const.generator_inertia_lss, const.spin_inertia,
                                  wr_n if tors else omega, wg, omega1, wg1, dt)
        for j in range(6):
            tower.velocity_n[j] = chunk.velocity[j]
        if flex:   # the modes' generalised forces, and their state at t_n for the tower loads; the RNA turns
            # at the platform's rate plus the tower top's (its gyroscopic moment: tower.work[8:11])
            FT_rna_angular_velocity(tower_state, chunk.pose, chunk.velocity[3:6], tower.work[8:11])
            FT_generalised_forces(tower_state, chunk.pose, vectors[K.RV_TOWER_TOP],
                                  rotor.points[0], rotor.forces, int(const.n_rotor_nacelle), hs, ks,
                                  vectors[K.RV_SHAFT], tower.work[8:11], chunk.platform_loads[6:10])
            for j in range(8):
                tower.work[j] = tower_state[K.TW_Q + j]
        if const.platform_on != 0.0:
            # the aerodynamic load less the spinning parts' angular-momentum rate; the RNA turns with the
            # platform, or with the flexible tower's top
            SP_carried_load(rotor.integral_out[K.IO_LOAD_F:K.IO_LOAD_F + 6], vectors[K.RV_SHAFT], hs, ks,
                            tower.work[8:11] if flex else chunk.velocity[3:6], chunk.platform_loads)
            PK_platform_step(platform.packed, platform.index, platform.state, chunk.platform_loads, t, dt)
            status = int(platform.state[16])
            state.platform_status = status
            if status == 0 or status == 3 or status == 4:
                for j in range(6):
                    chunk.velocity[j] = platform.state[23 + j]
                state.eta_time = t + dt
                state.eta_value = platform.state[35]
                state.eta_known = 1.0
            if status == 0:
                o2 = 36 + 2 * m_lines
                for j in range(m_lines):
                    platform.row_tail[j] = platform.state[o2 + j]
        elif flex:
            # the tower on a fixed base (fowt.coupling.flexible_tower.FixedBaseTower.advance); a non-finite state
            # stops the next step's kinematics, and the per-step path names it
            FT_fixed_tower_step(tower.modal_block, tower_state, chunk.platform_loads[6:10], dt)
        if const.tower_loads_on != 0.0 and flex:
            TL_tower_loads_flexible(tower.load_params, tower.modal_block, tower_state, chunk.pose,
                                    tower.velocity_n, chunk.velocity, dt, rotor.points[0], rotor.forces,
                                    int(const.n_rotor_nacelle), hs, ks, vectors[K.RV_SHAFT], tower.work,
                                    tower_state[K.TW_Q:K.TW_Q + 8], row[width - 12:width])
        elif const.tower_loads_on != 0.0:
            # the tower loads at t_n (fowt.coupling.tower_loads, as Simulation._finish_step) with the platform
            # velocity at t_n and t_n+1 (chunk.velocity holds it after a step; unchanged after a failed one or
            # without one)
            TL_tower_loads(tower.load_params, chunk.pose, tower.velocity_n, chunk.velocity, dt, rotor.points[0],
                           rotor.forces, int(const.n_rotor_nacelle), hs, ks, vectors[K.RV_SHAFT],
                           row[width - 12:width])
        # 10. flow: the induction lag, the clock
        if const.bem_active != 0.0:
            if inflow.dbemt_params[0] != 0.0:      # Oye's dynamic inflow (fowt.alm.dynamic_inflow)
                DI_step(inflow.a, inflow.ap, inflow.a_target, inflow.ap_target, inflow.dbemt_state,
                        inflow.dbemt_params, inflow.radius, inflow.section_weights, dt)
            elif const.lag_on != 0.0:
                K.induction_lag(inflow.a, inflow.ap, inflow.a_target, inflow.ap_target, const.lag_gain)
            else:
                for j in range(inflow.a.shape[0]):
                    inflow.a[j] = inflow.a_target[j]
                    inflow.ap[j] = inflow.ap_target[j]
        state.flow_time += dt
        if status != 0:
            return k + 1, PLATFORM_STATUS
        if not PK_row_ok(row, chunk.bound_index, chunk.bound_value):
            return k + 1, BAD_ROW
    return n_max, DONE


if _jit.KERNELS and K.AVAILABLE:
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
        from fowt.coupling import rotor_row as rr
        from fowt.coupling import spin as sp
        from fowt import geometry as geo

        flush_cache_when_callees_change((aero_step, advance_steps),
                                        (K, ck, cb, cd, pk, hk, hp, mk, sk, UA, DI, EB, tl, ft, geo, sp, rr),
                                        "_step_kernel")

    _refresh_cache()
else:  # pragma: no cover
    AVAILABLE = False

__all__ = ["AVAILABLE", "ChunkBuffers", "aero_step", "advance_steps", "OK", "BAD_KINEMATICS", "BAD_FLOW",
           "BAD_FORCES"]
