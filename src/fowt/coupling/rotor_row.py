"""The rotor's channels at the head of the output row (time, monitor wind, reference speed, speeds, azimuth,
pitch, torques, power, thrust, Cp, Ct, tip-speed ratio) and the flexible tower's top displacement: one
function each for the per-step path (:meth:`fowt.coupling.loop.Simulation._fill_row`) and the fused chunk
(:func:`fowt.coupling._step_kernel.advance_steps`), so both write the same bits by construction.

Cp = P / (1/2 rho A U^3), Ct = T / (1/2 rho A U^2), TSR = Omega R / U with U the rotor-relative reference speed
(IEC 61400-12-1's power and thrust coefficients; AeroDyn's RtAeroCp / RtAeroCt / RtTSR)."""

from __future__ import annotations

import math

from fowt._jit import helper

#: rad/s -> rpm, rad -> deg
RPM = 30.0 / math.pi
DEG = 180.0 / math.pi
#: the number of values :func:`rotor_head` writes
N_HEAD = 17


@helper
def rotor_head(row, t, monitor, u_ref, omega, gen_speed, azimuth, pitch, torque, gen_torque, power, thrust,
               rotor_const):
    """row[0:17]: the rotor's channels at t_n. monitor (3): the wind at the monitor point; omega, gen_speed: the
    rotor's and the generator's speed on the low-speed side (rad/s); rotor_const: (rho, swept area, gearbox
    ratio, generator efficiency, tip radius)."""
    rho, area, gearbox, gen_eff, tip = rotor_const[0], rotor_const[1], rotor_const[2], rotor_const[3], \
        rotor_const[4]
    q = 0.5 * rho * area * (u_ref * u_ref)       # a product: pow may differ by 1 ulp
    row[0] = t
    row[1] = monitor[0]
    row[2] = monitor[1]
    row[3] = monitor[2]
    row[4] = u_ref
    row[5] = omega * RPM
    row[6] = gen_speed * gearbox * RPM
    row[7] = azimuth * DEG
    row[8] = pitch * DEG
    row[9] = torque
    row[10] = gen_torque
    row[11] = power
    row[12] = gen_eff * gen_torque * gen_speed * gearbox
    row[13] = thrust
    row[14] = power / (q * u_ref)
    row[15] = thrust / q
    row[16] = omega * tip / u_ref


@helper
def tower_top_displacement(tw, p, q, out):
    """out[0:2]: the flexible tower's top displacement fore-aft and side-side (ElastoDyn TTDspFA / TTDspSS),
    sum_k phi_k(1) q_k over its two modes per plane; tw: its kinematics vector, p / q: the offsets of the mode
    shapes' top values and of the modal amplitudes in it (fowt.alm._kernel.TW_P / TW_Q)."""
    out[0] = tw[p] * tw[q] + tw[p + 1] * tw[q + 1]
    out[1] = tw[p + 2] * tw[q + 2] + tw[p + 3] * tw[q + 3]


__all__ = ["DEG", "N_HEAD", "RPM", "rotor_head", "tower_top_displacement"]
