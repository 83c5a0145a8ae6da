"""The fused step of the engineering model: chunks of coupling steps in one compiled call (the default).

:meth:`FusedStep.advance` (used by :func:`fowt.coupling.loop.run_simulation`) runs up to 400 whole steps in
:func:`fowt.coupling._step_kernel.advance_steps` (controllers, kinematics, BEM re-solve, inflow, forces, output
row, blades, drivetrain -- rigid or torsional --, platform, induction lag, guard), syncing the slots' Python state before and after;
:meth:`FusedStep.step_into` (used by :meth:`Simulation.step`) fuses steps 2-5 and 7 of one step.

:class:`FusedStep` holds the packed arguments of :func:`fowt.coupling._step_kernel.aero_step` (views of the
rotor's and the flow's own workspaces and state arrays, so ``state()``, checkpoints and restarts are those of
the per-step path) and runs one step of :meth:`fowt.coupling.loop.Simulation.step_into` with it.

Fusability is each slot's own capability: ``slot.fusable`` (the compiled rotor, the engineering flow with its own
wind, the built-in controllers, the elastic blades on the compiled backend with one sub-step, the floating
platform's compiled step) and ``slot.fused_arrays()``, the record of arrays the slot's kernels work in (see
:func:`fowt.coupling._step_kernel.advance_steps`). A slot without the capability (another flow model, the DISCON
controller, a user's slot) keeps the run on the per-step path; so does ``build_simulation(case, fused=False)``,
which tests that replace a slot's method (fault injection) use. A step at which the BEM induction is re-solved
(every ``wind.induction_update`` s) or at which the kernel reports a bad input runs on the per-step path instead (which re-solves, or names the bad input). Results are the same
bit for bit as the per-step path (same kernels, same arguments, same order: ``tests/coupling/
test_coupling_fused.py``).
"""

from __future__ import annotations

import math

import numpy as np

from fowt.coupling import _step_kernel as SK
from fowt.control._kernel import ControlArrays
from fowt.coupling.platform_slot import platform_arrays_off
from fowt.coupling.tower_loads import TowerArrays
from fowt.struct.blades import BladeArrays, blade_arrays_off

#: the blade response's arrays in the loop's ``deform`` dict, in the order of the chunk's ``deform`` rows
_DEFORM = ("flap", "edge", "torsion", "flap_rate", "edge_rate", "torsion_rate")


class FusedStep:
    """The fused aero step (steps 2-5 and 7 in one compiled call) of one :class:`fowt.coupling.loop.Simulation`,
    on the components' records."""

    @classmethod
    def build(cls, sim) -> "FusedStep | None":
        """The fused step of ``sim``, or None when one of its slots lacks the capability (``slot.fusable``; the
        rotor and the flow must have it, the controller, blades and platform when present) or the kernels are
        off (``FOWT_KERNELS=0``)."""
        if not SK.AVAILABLE:
            return None
        if not (getattr(sim.rotor, "fusable", False) and getattr(sim.flow, "fusable", False)):
            return None
        for slot in (sim.control, sim.blades, sim.platform):
            if slot is not None and not getattr(slot, "fusable", False):
                return None
        return cls(sim)

    def __init__(self, sim):
        self.SK = SK
        rotor, flow = sim.rotor, sim.flow
        self.rotor, self.flow = rotor, flow
        f = rotor._fast
        self.f = f
        N = f.n_points
        self.pbuf = np.zeros((N + 1, 3))
        self.ubuf = np.zeros((N + 1, 3))
        self.zero6 = np.zeros(6)
        self.K = f.K
        self.wind_dir = np.ascontiguousarray(rotor.wind_direction, dtype=float)
        # elastic blades through the fused call: one Newmark step per coupling step (ElasticBlades.fusable)
        bl = sim.blades
        self.blades = bl is not None
        self._no_blades = blade_arrays_off()
        self._no_platform = platform_arrays_off()
        self._B = f.n_blades
        self.sim_blades = bl
        self.sim_blades_stepper = bl._stepper if self.blades else None
        self._pending = None
        #: steps run on the fused path (the others ran on the per-step path)
        self.n_steps = 0

    def applies(self, sim, solve: bool = False) -> bool:
        """False for a step the per-step path must run: the first, a BEM re-solve (unless ``solve``: the
        chunk kernel re-solves itself)."""
        fl = self.flow
        if fl._obs is None or fl._obs is not self.rotor._obs:
            return False
        if fl.induction != "none" and (not fl._initialised or fl.time == 0.0
                                       or (not solve and fl.time >= fl._next_solve - 1e-9)):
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
        if f._pitch_rate_set or flow.element:
            return False        # (the per-element induction runs in the chunks and on the per-step path)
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
            sim.gen_torque, sim.pitch = ctrl.command(t, dt, sim.generator_omega() * rotor.gearbox_ratio, pitch_n)
        bargs = self._blade_args(dt, omega, sim.pitch) if self.blades else self._no_blades
        if bargs is None:
            return self._undo(sim, snap, gen_torque_n, pitch_n)
        fl = flow
        f.fo[self.K.FO_RHO] = rotor.rho
        f.ua[3][self.SK.UA_CTL_T] = t
        status, u_ref = self.SK.aero_step(
            f.fused_arrays(), fl.fused_arrays(), self.blades, bargs, pose, vel, float(sim.azimuth), omega,
            tuple(d[name] for name in _DEFORM), (self.pbuf, self.ubuf, self.wind_dir), float(fl.time),
            fl._bem and fl._initialised)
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
        if not m._factorisation_serves(dt, omega, pitch):
            return None
        fact = m._fact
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
        return BladeArrays(st._fb, st._ib, st._dims, m.u, m.v, m.a, s, pit, out, uva, react, m._kband,
                           m._keff_coef)

    def _blade_response(self):
        """The tail of :meth:`fowt.struct.blades.BladeStepper.advance` and :meth:`ElasticBlades.advance` for
        the step the fused call computed."""
        from fowt.struct.blades import commit_step

        dt, omega, pit, out, uva, react = self._pending
        bl = self.sim_blades
        r = commit_step(bl.model, dt, omega, pit, out, uva, react)
        bl.root_oop = r.root_moment_oop
        bl.root_ip = r.root_moment_ip
        return r


class FusedChunks(FusedStep):
    """The fused step of a :class:`fowt.coupling.loop.Simulation` and chunks of whole coupling steps in one
    compiled call (:func:`fowt.coupling._step_kernel.advance_steps`): the buffers between the components, the
    sync of each component's Python state before and after a chunk."""

    def chunk_ready(self, sim) -> bool:
        """Whether :meth:`advance` can run the next steps (else the per-step path runs the next one)."""
        if not self.applies(sim, solve=True) or self.rotor._fast._pitch_rate_set:
            return False
        ctrl = sim.control
        if ctrl is not None and (not ctrl.controller.initialized or ctrl.drive.locked):
            return False
        if self.blades:
            st = self.sim_blades_stepper
            m = st.model
            if m._fact is None or st._packed_for is not m._fact:
                return False
        pl = sim.platform
        if pl is not None and (pl._packed is None or type(pl.pose()) is not np.ndarray):
            return False
        return True

    def _setup_chunk(self, sim):
        """Buffers of :func:`fowt.coupling._step_kernel.advance_steps` (built once)."""
        SK, f, fl = self.SK, self.f, self.flow
        B, n = f.n_blades, f.n_per_blade
        # the loop state and the chunk's constants: one record each (views of the arrays the kernel takes)
        self._loop_state = np.zeros(1, dtype=SK.LOOP_STATE)
        self._chunk_const = np.zeros(1, dtype=SK.CHUNK_CONST)
        self.ls = self._loop_state[0]
        cv = self.cv = self._chunk_const[0]
        rotor = self.rotor
        cv["dt"] = sim.dt
        cv["gearbox_ratio"] = rotor.gearbox_ratio
        cv["gearbox_efficiency"] = rotor.gearbox_efficiency
        cv["generator_efficiency"] = rotor.generator_efficiency
        cv["spin_inertia"] = rotor.spin_inertia
        cv["rho"] = rotor.rho
        cv["rotor_area"] = rotor.area
        cv["tip_radius"] = rotor.tip_radius
        tau = fl.wind.induction_time_constant
        # Oye's dynamic inflow replaces the single lag (the chunk's step 10 runs it when lag_on is set)
        cv["lag_on"] = float(tau > 0.0 or fl.dynamic_inflow)
        cv["lag_gain"] = sim.dt / (tau + sim.dt) if tau > 0.0 else 0.0
        # the BEM induction re-solve (EngineeringFlow._solve_bem, compiled path)
        if fl._bem:
            g = fl.turbine.geometry
            cv["induction_update"] = fl.wind.induction_update
            cv["cos_yaw"], cv["cos_tilt"], cv["cos_precone"] = np.cos(0.0), np.cos(g.shaft_tilt), \
                np.cos(g.precone)
            cv["bem_tip_radius"], cv["bem_hub_radius"], cv["bem_n_blades"] = g.tip_radius, g.hub_radius, g.n_blades
            cv["bem_tip_mode"], cv["bem_hub_loss"] = 1.0, 1.0
        self.dfm = np.zeros((6, B, n))
        self.tips = np.zeros((3, B))
        self.root = np.zeros((2, B))
        self.pose6 = np.zeros(6)
        self.vel6 = np.zeros(6)
        # the flexible tower: its generalised forces follow the platform's load (platform_loads[6:10])
        flex = sim.flexible_tower
        cv["flexible_tower"] = float(flex)
        self.aero6 = np.zeros(10 if flex else 6)
        self.twc = np.ascontiguousarray(sim._tower_owner.tower.block) if flex else np.zeros(1)
        self.twy = np.zeros(11)
        if self.blades:
            m = self.sim_blades.model
            self.bu, self.bvv, self.ba = (np.zeros(m.u.shape) for _ in range(3))
            self.uva = np.empty((3,) + m.u.shape)
            self.bout = np.empty((B, 2, 5, self.sim_blades_stepper.outp.n))
            self.react = np.empty((5, B))
            self.pit = np.zeros(B)
        self._no_k = np.zeros(32)
        # the torsional drivetrain: its exact held-torque step matrix [Phi | Gamma] and the shaft constants
        self.drv_x = np.zeros((2, 4))
        self.drv_pg = np.zeros((4, 6))
        cv["torsional"] = float(sim.torsional)
        if sim.torsional:
            d = sim.control.drive
            self.drv_pg = d.step_matrix(sim.dt)
            p = d.params
            cv["rotor_inertia"], cv["generator_inertia_lss"] = rotor.rotor_inertia, rotor.generator_spin_inertia
            cv["shaft_stiffness"], cv["shaft_damping"] = p.shaft_stiffness, p.shaft_damping
        # the tower-base and tower-top loads (the row's last 12 values; fowt.coupling.tower_loads)
        L = sim.row_layout()
        cv["tower_loads_on"] = float(L.tower is not None)
        if L.tower is not None and L.tower != L.width - 12:
            raise AssertionError("the tower loads are not the last 12 values of the row")
        cv["n_rotor_nacelle"] = float(sim.n_rotor_nacelle)
        self.twr_tp = np.ascontiguousarray(sim.tower_parameters, dtype=float)
        self.twr_v = np.zeros(6)
        self._tower = TowerArrays(self.twr_tp, self.twr_v, self.twc, self.twy)
        self._chunk = SK.ChunkBuffers(self.pbuf, self.ubuf, self.wind_dir, self.dfm, self.tips, self.root, self.pose6,
                                      self.vel6, self.aero6, L.bound_index, L.bound_value)
        self._chunk_ready = True

    def advance(self, sim, rows: np.ndarray) -> tuple[int, int]:
        """Up to len(rows) steps of ``sim`` in one compiled call, the output rows into ``rows``; the Python
        objects' state is synced before and after. Returns (steps done, why it stopped:
        :data:`fowt.coupling._step_kernel.DONE` ...); 0 steps: run the next one on the per-step path."""
        SK = self.SK
        if not getattr(self, "_chunk_ready", False):
            self._setup_chunk(sim)
        ls, cv, f, fl = self.ls, self.cv, self.f, self.flow
        # -- Python state -> kernel buffers
        ls["azimuth"], ls["rotor_speed"], ls["pitch"], ls["gen_torque"] = (
            sim.azimuth, sim.rotor_speed, sim.pitch, sim.gen_torque)
        ls["flow_time"], ls["next_solve"] = fl.time, fl._next_solve
        cv["bem_active"] = float(fl._bem and fl._initialised)
        cv["induction_on"] = float(fl.induction != "none")
        control = self._control_in(sim)
        blades = self._blades_in(sim)
        platform = self._platform_in(sim)
        k, why = SK.advance_steps(rows.shape[0], sim.step_index, self._loop_state, self._chunk_const, rows,
                                  self._chunk, f.fused_arrays(), fl.fused_arrays(), blades, platform, control,
                                  self._tower)
        if self.blades and ls["n_factorisations"]:
            self._take_factorisation(int(ls["n_factorisations"]))
        if k == 0:
            if why == SK.STOP_REFACTOR:
                self._refactorise(sim)
            return 0, why
        self.n_steps += k
        # -- kernel buffers -> Python state
        dt = sim.dt
        t_last = (sim.step_index + k - 1) * dt
        sim.step_index += k
        sim.azimuth, sim.rotor_speed, sim.pitch, sim.gen_torque = (
            float(ls["azimuth"]), float(ls["rotor_speed"]), float(ls["pitch"]), float(ls["gen_torque"]))
        fl.time = float(ls["flow_time"])
        fl._next_solve = float(ls["next_solve"])
        self._control_out(sim)
        self._blades_out(sim)
        object.__setattr__(f.kin, "rotor_speed", float(ls["rotor_speed_n"]))
        self.rotor._rk.monitor = f.monitor.copy()
        sim._last_vec = rows[k - 1]
        self._t_last = t_last
        pl = sim.platform
        if pl is not None:
            pk = pl._packed[0]
            if int(platform.state[pk.S_STATUS]) == pk.OK:
                pl._after_compiled_step(t_last, dt)
        if why == SK.STOP_REFACTOR:
            self._refactorise(sim)
        return k, why

    def _control_in(self, sim):
        """The controller's and drivetrain's state into the loop state; their record."""
        SK, ls, cv = self.SK, self.ls, self.cv
        ctrl = sim.control
        cv["control_on"] = float(ctrl is not None)
        if ctrl is None:
            return ControlArrays(self._no_k, self.drv_pg, self.drv_x)
        c, d = ctrl.controller, ctrl.drive
        ls["ctrl_time"], ls["ctrl_filtered_speed"], ls["ctrl_integrator"], ls["ctrl_last_torque"], ls["ctrl_last_pitch"] = (
            c.time, c.filtered_speed, c.integrator, c.last_torque, c.last_pitch)
        ls["ctrl_last_time_vs"], ls["ctrl_last_time_pc"] = c.last_time_vs, c.last_time_pc
        p = d.params
        if sim.torsional:
            ls["drive_azimuth"], ls["drive_twist"], ls["drive_rotor_speed"], ls["drive_gen_speed"] = d.x.tolist()
            ls["drive_time"], ls["drive_aero_torque"], ls["drive_gen_torque"] = d.time, d.aero_torque, d.generator_torque
            self.drv_pg = d.step_matrix(sim.dt)     # (cached for the step size)
        else:
            ls["drive_rotor_speed"], ls["drive_azimuth"], ls["drive_time"], ls["drive_aero_torque"], ls["drive_gen_torque"] = (
                d.rotor_speed, d.azimuth, d.time, d.aero_torque, d.generator_torque)
            cv["drive_inertia"] = p.inertia
        cv["drive_gearbox_ratio"], cv["drive_gearbox_efficiency"] = p.gearbox_ratio, p.gearbox_efficiency
        return ctrl.fused_arrays(self.drv_pg, self.drv_x)

    def _control_out(self, sim) -> None:
        """The loop state after a chunk back into the controller and drivetrain."""
        SK, ls = self.SK, self.ls
        ctrl = sim.control
        if ctrl is None:
            return
        c, d = ctrl.controller, ctrl.drive
        (c.time, c.filtered_speed, c.integrator, c.last_torque, c.last_pitch, c.last_time_vs,
         c.last_time_pc) = (float(ls[i]) for i in ("ctrl_time", "ctrl_filtered_speed", "ctrl_integrator", "ctrl_last_torque",
                                                   "ctrl_last_pitch", "ctrl_last_time_vs", "ctrl_last_time_pc"))
        if sim.torsional:
            d.x = np.array([ls["drive_azimuth"], ls["drive_twist"], ls["drive_rotor_speed"], ls["drive_gen_speed"]])
            d.time, d.aero_torque, d.generator_torque = (
                float(ls[i]) for i in ("drive_time", "drive_aero_torque", "drive_gen_torque"))
        else:
            d.rotor_speed, d.azimuth, d.time, d.aero_torque, d.generator_torque = (
                float(ls[i]) for i in ("drive_rotor_speed", "drive_azimuth", "drive_time", "drive_aero_torque", "drive_gen_torque"))

    def _blades_in(self, sim):
        """The blade response the kinematics take and the blades' Newmark state into the chunk's buffers; the
        blades' record (placeholders without elastic blades)."""
        SK, ls, cv = self.SK, self.ls, self.cv
        dfm = self.dfm
        dd = sim.deform
        for i, name in enumerate(_DEFORM):
            dfm[i] = dd[name]
        tips = self.tips
        tips[0], tips[1], tips[2] = sim.tips["tip_flap"], sim.tips["tip_edge"], sim.tips["tip_torsion_deg"]
        cv["blades_on"] = float(self.blades)
        ls["n_factorisations"] = 0.0
        if not self.blades:
            return self._no_blades
        bl = self.sim_blades
        st_ = self.sim_blades_stepper
        m = bl.model
        fact = m._fact
        self.root[0], self.root[1] = bl.root_oop, bl.root_ip
        self.bu[:], self.bvv[:], self.ba[:] = m.u, m.v, m.a
        ls["blade_time"] = m.time
        cv["pitch_tolerance"], cv["speed_tolerance"] = m.pitch_tolerance, m.rotor_speed_tolerance
        cv["factorised_dt"], cv["factorised_speed"], cv["factorised_pitch"] = fact
        sc_ = st_._scal
        sc_[1], sc_[2] = fact[1], fact[2]
        st_._dims[8] = 1
        return BladeArrays(st_._fb, st_._ib, st_._dims, self.bu, self.bvv, self.ba, sc_, self.pit, self.bout,
                           self.uva, self.react, m._kband, m._keff_coef)

    def _blades_out(self, sim) -> None:
        """The chunk's blade state and response back into the blades and the loop."""
        if not self.blades:
            return
        ls, SK = self.ls, self.SK
        bl = self.sim_blades
        m = bl.model
        m.u, m.v, m.a = self.bu.copy(), self.bvv.copy(), self.ba.copy()
        m.time = float(ls["blade_time"])
        m.rotor_speed = float(ls["rotor_speed_n"])
        m.pitch = np.full(self._B, sim.pitch)
        bl.root_oop, bl.root_ip = self.root[0].copy(), self.root[1].copy()
        sim.deform = {name: self.dfm[i].copy() for i, name in enumerate(_DEFORM)}
        tips = self.tips
        sim.tips = {"tip_flap": tips[0].copy(), "tip_edge": tips[1].copy(), "tip_torsion_deg": tips[2].copy()}

    def _platform_in(self, sim):
        """The platform's velocity, row tail and wave-elevation cache into the chunk; its record."""
        SK, ls, cv = self.SK, self.ls, self.cv
        pl = sim.platform
        cv["platform_on"] = float(pl is not None)
        if pl is None:
            self.vel6[:] = 0.0
            self.pose6[:] = 0.0
            return self._no_platform
        pl._seat_compiled()
        platform = pl.fused_arrays()
        cv["waves_on"] = float(pl.waves is not None)
        self.vel6[:] = pl.velocity()
        platform.row_tail[:] = pl.row_tail()
        c_ = pl._eta_cache
        ls["eta_known"] = 0.0 if c_ is None else 1.0
        if c_ is not None:
            ls["eta_time"], ls["eta_value"] = c_
        return platform

    def _take_factorisation(self, n_fact: int) -> None:
        """After a chunk that refactorised the blades in place (the factor in the packed blob): the model takes
        the new factorised point and factor, as its own refactorisation would have left them."""
        from fowt.struct._kernels import packed_factor_offset

        cv, SK = self.cv, self.SK
        st_ = self.sim_blades_stepper
        d = st_._dims
        p1, n_ = int(d[6]) + 1, int(d[0])
        o = int(packed_factor_offset(d))
        st_.model._adopt_factorisation(float(cv["factorised_dt"]), float(cv["factorised_speed"]), float(cv["factorised_pitch"]),
                                       st_._fb[o:o + p1 * n_].reshape((p1, n_)).copy(), n_fact)
        st_._packed_for = st_.model._fact

    def _refactorise(self, sim) -> None:
        """The blades' refactorisation at the next step's rotor speed and pitch, exactly as
        :meth:`fowt.struct.blades.BladeStepper.advance` does it (then the chunk resumes). Reached only when the
        chunk's own compiled refactorisation refused the point (not positive definite, non-finite): the model's
        refactorisation then names it."""
        st_ = self.sim_blades_stepper
        m = st_.model
        p = float(self.ls["refactor_pitch"])
        if st_._pit is None or st_._pit_value != p:
            st_._pit, st_._pit_value = np.full(m.n_blades, p), p
        m._ensure_factorised(float(sim.dt), float(sim.rotor_speed), st_._pit)
        if st_._packed_for is not m._fact:
            st_._fb, st_._ib, st_._dims = m._pack_step(st_.pts, st_.outp)
            st_._packed_for = m._fact

    def finish_platform(self, sim) -> None:
        """After a chunk that stopped on a platform status: the slot's Python part of that step (raises on a
        failed step, or solves the mooring in Python), as the per-step path does it."""
        sim.platform._after_compiled_step(self._t_last, sim.dt)


__all__ = ["FusedChunks", "FusedStep"]
