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
        # elastic blades through the fused call: one Newmark step per coupling step on the numba backend
        from fowt.coupling.components import ElasticBlades

        bl = sim.blades
        self.blades = bl is not None and type(bl) is ElasticBlades and bl.substeps == 1 and \
            bl.model.backend == "numba" and bl._stepper.output_radius is None
        self.supported = bl is None or self.blades
        B = f.n_blades
        z1, z2 = np.zeros(1), np.zeros((1, 1))
        self._no_blades = (False, z1, np.zeros(1, dtype=np.int64), np.zeros(9, dtype=np.int64), z2, z2, z2, z1, z1,
                           np.zeros((1, 2, 5, 1)), np.zeros((3, 1, 1)), np.zeros((1, 1)))
        self._B = B
        self.sim_blades = bl
        self.sim_blades_stepper = bl._stepper if self.blades else None
        self._pending = None
        #: steps run on the fused path (the others ran on the per-step path)
        self.n_steps = 0

    def applies(self, sim) -> bool:
        """False for a step the per-step path must run: the first, a BEM re-solve, a replaced force model."""
        fl = self.flow
        if not self.supported or fl._obs is None or fl._obs is not self.rotor._obs or \
                "forces" in vars(self.rotor.line):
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
        if f._pitch_rate_set:
            return False
        d = sim.deform
        pitch_n = sim.pitch
        omega = float(sim.rotor_speed)
        f.pitch[:] = pitch_n
        # 4. controllers first: nothing of steps 2-5 depends on the new commands (the kinematics and forces use
        # the pitch at t_n); their state is restored when the step falls back to the per-step path
        ctrl = sim.control
        snap = None
        gen_torque_n = sim.gen_torque
        if ctrl is not None:
            snap = ctrl.controller.__dict__.copy()
            sim.gen_torque, sim.pitch = ctrl.command(t, dt, omega * rotor.gearbox_ratio, pitch_n)
        bargs = self._blade_args(dt, omega, sim.pitch) if self.blades else self._no_blades
        if bargs is None:
            return self._undo(sim, snap, gen_torque_n, pitch_n)
        fl = flow
        f.fo[self.K.FO_RHO] = rotor.rho
        status, u_ref = self.SK.aero_step(
            f.kc, f.sc, f.drag_s, f.n_nacelle, pose, vel, float(sim.azimuth), omega, f.pitch, f.pitch_rate,
            d["flap"], d["edge"], d["torsion"], d["flap_rate"], d["edge_rate"], d["torsion_rate"],
            f.pts, f.bv, f.bs, f.rv, self.pbuf, self.ubuf, fl._wind_vec, fl._shadow_i, fl._tower_z, fl._tower_d,
            fl._bem and fl._initialised, fl._tip_f, float(fl.rotation_sign), fl._r, fl.a, fl.ap, fl._F,
            fl._w_sec, fl._w_sum, self.wind_dir, *self._force_args, *bargs)
        if status != 0:
            return self._undo(sim, snap, gen_torque_n, pitch_n)
        object.__setattr__(f.kin, "rotor_speed", omega)
        self.n_steps += 1
        rk = rotor._rk
        monitor = self.ubuf[-1].copy()
        rk.monitor = f.monitor.copy()
        loads = rotor._loads_from_io()
        sim._finish_step(vec, t, dt, pose, vel, monitor, loads, u_ref, rk,
                         blades=self._blade_response if self.blades else None)
        return True

    @staticmethod
    def _undo(sim, snap, gen_torque, pitch) -> bool:
        if snap is not None:
            sim.control.controller.__dict__.update(snap)
        sim.gen_torque, sim.pitch = gen_torque, pitch
        return False

    def _blade_args(self, dt, omega, pitch):
        """The arguments of the blade step (as :meth:`fowt.struct.blades.BladeStepper.advance` forms them), or
        None when the step must run on the per-step path (a refactorisation is due, a non-scalar pitch)."""
        st = self.sim_blades_stepper
        m = st.model
        if not isinstance(pitch, float) or not math.isfinite(pitch) or not (dt > 0 and math.isfinite(omega)):
            return None
        fact = m._fact
        if fact is None or fact[0] != dt or abs(pitch - fact[2]) > m.pitch_tolerance or abs(
                omega * omega - fact[1] ** 2) > m.rotor_speed_tolerance * max(fact[1] ** 2, 1e-12):
            return None
        if st._packed_for is not fact:
            return None
        if st._pit is None or st._pit_value != pitch:
            st._pit, st._pit_value = np.full(m.n_blades, pitch), pitch
        pit = st._pit
        st._dims[8] = 1
        s = st._scal
        s[0], s[1], s[2] = omega, fact[1], fact[2]
        nb = m.n_blades
        uva = np.empty((3,) + m.u.shape)
        out = np.empty((nb, 2, 5, st.outp.n))
        react = np.empty((5, nb))
        self._pending = (dt, omega, pit, out, uva, react)
        return (True, st._fb, st._ib, st._dims, m.u, m.v, m.a, s, pit, out, uva, react)

    def _blade_response(self):
        """The tail of :meth:`fowt.struct.blades.BladeStepper.advance` and :meth:`ElasticBlades.advance` for
        the step the fused call computed."""
        from fowt.struct.blades import BladeResponse, _RESPONSE_FIELDS

        dt, omega, pit, out, uva, react = self._pending
        bl = self.sim_blades
        m = bl.model
        u1 = uva[0]
        m.u, m.v, m.a = u1, uva[1], uva[2]
        m.time += dt
        m.rotor_speed, m.pitch = omega, pit
        r = object.__new__(BladeResponse)
        r.__dict__.update(zip(_RESPONSE_FIELDS, (
            m.time, u1[-5].copy(), u1[-3].copy(), u1[-1] * (180.0 / math.pi),
            out[:, 0, 0], out[:, 0, 1], out[:, 0, 2], out[:, 0, 3], out[:, 0, 4],
            out[:, 1, 0], out[:, 1, 1], out[:, 1, 2], out[:, 1, 3], out[:, 1, 4],
            react[1], -react[3], react[0], react[2], react[4])))
        bl.root_oop = r.root_moment_oop
        bl.root_ip = r.root_moment_ip
        return r


__all__ = ["FusedStep"]
