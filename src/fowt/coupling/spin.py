"""The spinning rotor-generator's reaction on the structure that carries it, one formulation for the per-step
path (:meth:`fowt.coupling.loop.Simulation._finish_step`) and the fused chunk
(:func:`fowt.coupling._step_kernel.advance_steps`), so both compute the same bits by construction.

The rotor (and with the torsional drivetrain the generator, turning at N Omega_g) spin about the shaft axis
e_s with angular momentum H e_s, H = J_r Omega_r + J_g N Omega_g (rigid drivetrain: H = I_spin Omega). The
platform carrying them (angular velocity w) takes, besides the aerodynamic load, the moment
-dH/dt e_s - w x (H e_s): the drivetrain's acceleration reaction and the gyroscopic moment (the rate of change
of the spinning parts' angular momentum seen from the rotating carrier, Euler's rigid-body equations; ElastoDyn
keeps the same terms through its rotor and generator DOFs).
"""

from __future__ import annotations

from fowt._jit import helper


@helper
def spin_momentum(torsional, rotor_inertia, generator_inertia_lss, spin_inertia, rotor_speed_n, gen_speed_n,
                  rotor_speed_1, gen_speed_1, dt):
    """(H, dH/dt) of the spinning parts over a step from t_n to t_n+1 (module docstring): torsional, the rotor
    and generator inertias J_r and J_g N (the generator's on the LSS side) and the two speeds (LSS side) at t_n
    and t_n+1; rigid, I_spin and the rotor speed alone."""
    if torsional:
        return (rotor_inertia * rotor_speed_n + generator_inertia_lss * gen_speed_n,
                (rotor_inertia * (rotor_speed_1 - rotor_speed_n)
                 + generator_inertia_lss * (gen_speed_1 - gen_speed_n)) / dt)
    return spin_inertia * rotor_speed_n, spin_inertia * (rotor_speed_1 - rotor_speed_n) / dt


@helper
def carried_load(aero, shaft, h, h_rate, w, out):
    """out (6,): the aerodynamic force and moment ``aero`` (6,) on the carrying structure less the spinning
    parts' angular-momentum rate, -dH/dt e_s - w x (H e_s) (module docstring); shaft: e_s (3,), w: the
    structure's angular velocity (3,)."""
    s0, s1, s2 = shaft[0], shaft[1], shaft[2]
    h0, h1, h2 = h * s0, h * s1, h * s2
    w0, w1, w2 = w[0], w[1], w[2]
    out[0] = aero[0]
    out[1] = aero[1]
    out[2] = aero[2]
    out[3] = aero[3] - (h_rate * s0 + (w1 * h2 - w2 * h1))
    out[4] = aero[4] - (h_rate * s1 + (w2 * h0 - w0 * h2))
    out[5] = aero[5] - (h_rate * s2 + (w0 * h1 - w1 * h0))


__all__ = ["carried_load", "spin_momentum"]
