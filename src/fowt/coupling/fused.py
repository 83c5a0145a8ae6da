"""The fused step of the engineering model: steps 2-5 of the coupled step in one compiled call.

:class:`FusedStep` holds the packed arguments of :func:`fowt.coupling._step_kernel.aero_step` (views of the
rotor's and the flow's own workspaces and state arrays, so ``state()``, checkpoints and restarts are those of
the per-step path) and runs one step of :meth:`fowt.coupling.loop.Simulation.step_into` with it. It applies
when the flow is the compiled :class:`fowt.coupling.engineering.EngineeringFlow` with its own power-law wind,
the rotor is the compiled :class:`fowt.coupling.components.ActuatorRotor` and its forces are not replaced; a
step at which the BEM induction is re-solved (every ``wind.induction_update`` s) or at which the kernel reports
a bad input runs on the per-step path instead (which re-solves, or names the bad input). Results are the same
bit for bit as the per-step path (same kernels, same arguments, same order: ``tests/coupling/
test_coupling_fused.py``).
"""

from __future__ import annotations

import math

import numpy as np


class FusedStep:
    """Packed arguments of the fused aero step of one :class:`fowt.coupling.loop.Simulation`."""

    @classmethod
    def build(cls, sim) -> "FusedStep | None":
        """The fused step of ``sim``, or None when one of its slots does not support it."""
        try:
            from fowt.coupling import _step_kernel as SK
        except ImportError:  # pragma: no cover
            return None
        from fowt.coupling.components import ActuatorRotor
        from fowt.coupling.engineering import EngineeringFlow

        if not SK.AVAILABLE:
            return None
        rotor, flow = sim.rotor, sim.flow
        if type(rotor) is not ActuatorRotor or rotor._fast is None:
            return None
        if type(flow) is not EngineeringFlow or not flow._fast or not flow._own_wind:
            return None
        return cls(sim, SK)

    def __init__(self, sim, SK):
        self.SK = SK
        rotor, flow = sim.rotor, sim.flow
        self.rotor, self.flow = rotor, flow
        f = rotor._fast
        self.f = f
        N = f.n_points
        self.pbuf = np.zeros((N + 1, 3))
        self.ubuf = np.zeros((N + 1, 3))
        self.zero6 = np.zeros(6)
        K = f.K
        self.K = K
        t = f.table
        self.wind_dir = np.ascontiguousarray(rotor.wind_direction, dtype=float)
        self._head = (f.kc, f.sc, f.drag_s, f.n_nacelle)
        self._flow_args = None
        self._force_args = (f.airfoil, f.drag, f.fo, t.grid, t.bucket, t.bconst, t.polars, f.force, f.so, f.io)

    def applies(self, sim) -> bool:
        """False for a step the per-step path must run: the first, a BEM re-solve, a replaced force model."""
        fl = self.flow
        if fl._obs is None or fl._obs is not self.rotor._obs or "forces" in vars(self.rotor.line):
            return False
        if fl.induction != "none" and (not fl._initialised or fl.time == 0.0
                                       or fl.time >= fl._next_solve - 1e-9):
            return False
        return True

    def step_into(self, sim, vec) -> bool:
        """One step of ``sim`` into ``vec``; False when the step must be redone on the per-step path (nothing
        has changed then)."""
        dt, t = sim.dt, sim.time
        platform = sim.platform
        if platform is not None:
            pose, vel = platform.pose(), platform.velocity()
        else:
            pose = vel = self.zero6
        if pose.dtype != np.float64 or vel.dtype != np.float64:
            return False
        rotor, flow, f = self.rotor, self.flow, self.f
        d = sim.deform
        f.pitch[:] = sim.pitch
        if f._pitch_rate_set:
            return False
        omega = float(sim.rotor_speed)
        fl = flow
        fo = f.fo
        fo[self.K.FO_RHO] = rotor.rho
        status, u_ref = self.SK.aero_step(
            f.kc, f.sc, f.drag_s, f.n_nacelle, pose, vel, float(sim.azimuth), omega, f.pitch, f.pitch_rate,
            d["flap"], d["edge"], d["torsion"], d["flap_rate"], d["edge_rate"], d["torsion_rate"],
            f.pts, f.bv, f.bs, f.rv, self.pbuf, self.ubuf, fl._wind_vec, fl._shadow_i, fl._tower_z, fl._tower_d,
            fl._bem and fl._initialised, fl._tip_f, float(fl.rotation_sign), fl._r, fl.a, fl.ap, fl._F,
            fl._w_sec, fl._w_sum, self.wind_dir, *self._force_args)
        if status != 0:
            return False
        object.__setattr__(f.kin, "rotor_speed", omega)
        rk = rotor._rk
        monitor = self.ubuf[-1].copy()
        rk.monitor = f.monitor.copy()
        # 4. controllers (the forces above do not depend on the new pitch: the kinematics hold the old one)
        gen_speed = sim.rotor_speed * rotor.gearbox_ratio
        if sim.control is not None:
            sim.gen_torque, sim.pitch = sim.control.command(t, dt, gen_speed, sim.pitch)
        loads = rotor._loads_from_io()
        sim._finish_step(vec, t, dt, pose, vel, monitor, loads, u_ref, rk)
        return True


__all__ = ["FusedStep"]
