"""The coupled time loop: one explicit, two-way aero-hydro-servo-elastic step, checkpoints, divergence guard.

Each step from t_n to t_n+1 = t_n + dt, in this order (issue 6, ``design.md``)::

    1. platform pose and velocity at t_n                          platform slot (struct.rigid)   [fixed: zero]
    2. actuator points: positions, velocities (rigid + elastic)   rotor slot (alm kinematics + blade deflections)
    3. sampled inflow at the velocity points and the monitor      FlowModel.sample
    4. controllers: generator torque and blade pitch from the     control slot (torque + PI pitch); off: fixed
       measured generator speed at t_n
    5. actuator-line forces with that pitch                       rotor slot (alm forces)
    6. spread the forces into the flow (CFD models)               FlowModel.spread (minus the blade forces)
    7. blades advance under the point loads                       blades slot (struct.blades)    [rigid: none]
    8. drivetrain advances (rotor speed, azimuth; torsional:      control slot (drivetrain)      [off: locked]
       also the shaft twist and the generator speed)
    9. platform loads: aero reaction (less d/dt of the spinning rotor's angular momentum: gyroscopic moment
       and drivetrain reaction) + mooring + hydrostatics + hydrodynamics + gravity -> platform advances
   10. flow advances                                              FlowModel.advance

Output is written at t_n from the quantities of steps 1-5 (and the tip deflections / root moments of the
blades at t_n). Each slot is a small adapter (:mod:`fowt.coupling.components`) around one physics package;
a slot whose package is not part of the run (a fixed platform, rigid blades) is simply absent.

Checkpoints hold the union of the slots' ``state()`` plus the loop's own (step index, azimuth, rotor speed,
pitch, the last blade response) and the number of output rows; they are written atomically every
``output.checkpoint_every_s``, at the end, on Ctrl-C and on error. Restarting from one and running to the same
end gives the same output bit for bit (every quantity is a deterministic function of the checkpointed state).

Divergence guard: after each step every output channel is checked for NaN/Inf and against blow-up bounds
(:data:`BLOWUP_BOUNDS`); on failure the last good state (kept in memory every ``guard_every`` steps) is written
as the checkpoint and :class:`fowt.errors.DivergenceError` names the channel and the time.
"""

from __future__ import annotations

import math
import signal
import time as _time
from dataclasses import dataclass, field
from dataclasses import replace as _replace
from pathlib import Path
from typing import Any

import numpy as np

from fowt import _jit
from fowt._jit import compile_count, restart_eta_after_compile
from fowt.cases.case import Case
from fowt.coupling.checkpoint import read_checkpoint, write_checkpoint
from fowt.coupling.output import RunWriter, standard_channels
from fowt.coupling.rotor_row import DEG as _DEG
from fowt.coupling.rotor_row import rotor_head as _rotor_head
from fowt.coupling.rotor_row import tower_top_displacement as _tower_top_displacement
from fowt.coupling.spin import carried_load as _carried_load
from fowt.coupling.spin import spin_momentum as _spin_momentum
from fowt.coupling.tower_loads import tower_loads as _tower_loads
from fowt.coupling.tower_loads import tower_loads_numpy as _tower_loads_numpy
from fowt.coupling.tower_loads import tower_loads_flexible as _tower_loads_flexible
from fowt.coupling.flexible_tower import generalised_forces as _generalised_forces
from fowt.coupling.flexible_tower import rna_angular_velocity as _rna_angular_velocity
from fowt.coupling.flexible_tower import deflection_weight_moment as _deflection_weight_moment
from fowt.coupling.flexible_tower import static_modal_state as _static_modal_state
from fowt.alm._kernel import TW_P as _TW_P
from fowt.alm._kernel import TW_Q as _TW_Q
from fowt.errors import DivergenceError, FowtError, InputError

try:
    from fowt.coupling._platform_kernel import row_ok as _row_ok
except ImportError:  # pragma: no cover - numba missing
    _row_ok = None

#: most steps of one fused compiled call (fowt.coupling.fused): rows buffered per call
_CHUNK = 400
_POSE_CHANNELS = tuple(f"platform_{n}" for n in ("surge_m", "sway_m", "heave_m", "roll_deg", "pitch_deg", "yaw_deg"))
from fowt.coupling.tower_loads import CHANNELS as _TOWER_CHANNELS  # noqa: E402

_VEL_CHANNELS = tuple(f"platform_{n}" for n in ("surge_vel_mps", "sway_vel_mps", "heave_vel_mps", "roll_vel_degps",
                                                "pitch_vel_degps", "yaw_vel_degps"))

#: |channel| above which a run is declared blown up (physically impossible for a 5-15 MW FOWT)
BLOWUP_BOUNDS = {
    "rotor_speed_rpm": 100.0, "platform_surge_m": 500.0, "platform_sway_m": 500.0, "platform_heave_m": 200.0,
    "platform_roll_deg": 60.0, "platform_pitch_deg": 60.0, "platform_yaw_deg": 180.0, "tip_flap_m": 60.0,
    "tip_edge_m": 60.0, "tip_torsion_deg": 15.0, "rotor_power_W": 1e9, "rotor_thrust_N": 1e8,
    "mooring_tension_N": 1e9, "tower_top_fa_m": 30.0, "tower_top_ss_m": 30.0,
}

#: what a blown-up channel usually means, appended to the DivergenceError
BLOWUP_HINTS = {
    "tip_torsion_deg": "elastic tip torsion beyond 15 deg is not physical for a pitch-regulated blade (the NREL "
                       "5-MW's is ~0 deg at rated, a few tenths of a degree at most): a torsion flutter of the "
                       "explicit aero-elastic coupling (first torsion mode ~5.5 Hz); the torsion load needs its "
                       "aerodynamic damping (the actuator line's pitch_rate_effect) and dt well below the torsion "
                       "period",
}


@dataclass
class StepTimes:
    """Wall time spent per slot (s), summed over the run: the benchmark's cost per component."""

    totals: dict[str, float] = field(default_factory=dict)
    #: one-off costs of a run outside the steps (s): start-up equilibrium, opening the output, final write
    setup: dict[str, float] = field(default_factory=dict)

    #: the same per slot in this thread's CPU time (s): robust when a shared machine deschedules the run
    cpu_totals: dict[str, float] = field(default_factory=dict)
    setup_cpu: dict[str, float] = field(default_factory=dict)

    def add(self, name: str, dt: float, dt_cpu: float = 0.0) -> None:
        self.totals[name] = self.totals.get(name, 0.0) + dt
        self.cpu_totals[name] = self.cpu_totals.get(name, 0.0) + dt_cpu


class Simulation:
    """A coupled run of one case. Build with :func:`fowt.coupling.components.build_simulation`.

    slots: ``rotor`` (required), ``flow`` (a FlowModel, required), ``control`` (controllers and drivetrain;
    None = prescribed rotor speed and pitch), ``blades`` (None = rigid), ``platform`` (None = fixed).
    """

    def __init__(self, case: Case, *, rotor, flow, control=None, blades=None, platform=None, tower=None,
                 timing=False, fused=True):
        self.case = case
        self.rotor = rotor
        self.flow = flow
        self.control = control
        self.blades = blades
        self.platform = platform
        #: the flexible tower on a fixed base (fowt.coupling.flexible_tower.FixedBaseTower), or None (on a floating
        #: platform the tower's modes are the platform slot's)
        self.tower = tower
        self.dt = case.dt
        self.step_index = 0
        self.azimuth = float(case.control.azimuth)
        self.rotor_speed = float(case.control.rotor_speed)
        self.pitch = float(case.control.pitch)
        self.gen_torque = 0.0
        self.n_blades = rotor.n_blades
        self.deform = rotor.zero_deformation()
        self.tips = {k: np.zeros(self.n_blades) for k in ("tip_flap", "tip_edge", "tip_torsion_deg")}
        #: the torsional drivetrain (structure.drivetrain torsional): generator speed and shaft twist are states
        self.torsional = bool(getattr(control, "torsional", False))
        self.timing = StepTimes() if timing else None
        #: the tower-base and tower-top loads (fowt.coupling.tower_loads): the turbine's mass above the base and
        #: the number of blade and nacelle actuator points (the tower's follow)
        from fowt.coupling.components import GRAVITY
        from fowt.coupling.tower_loads import tower_load_parameters

        g = float(platform.body.g) if platform is not None else GRAVITY
        self.tower_parameters = tower_load_parameters(rotor.turbine, g)
        self.n_rotor_nacelle = int(rotor.line.nacelle.stop)
        #: the flexible tower (structure.tower: flexible): its modes are states of the platform's compiled step
        self.flexible_tower = tower is not None or (platform is not None and getattr(platform, "tower", None)
                                                    is not None)
        #: the slot holding the flexible tower's modal state (the platform, or the fixed-base tower)
        self._tower_owner = tower if tower is not None else (platform if self.flexible_tower else None)
        self._stop = False
        self._last_vec: np.ndarray | None = None
        self._layout: RowLayout | None = None
        #: the fused compiled step (:mod:`fowt.coupling._step_kernel`) when every slot supports it
        self.fused = bool(fused)
        self._fused = None
        #: the blades' inertial loads of the moving rotor frame (structure.blade_inertia,
        #: fowt.coupling.blade_inertia); the fused chunk does not have them yet, so such a run takes the
        #: per-step path
        self.blade_inertia = None
        if blades is not None and case.structure.blade_inertia:
            from fowt.coupling.blade_inertia import BladeInertia, point_masses

            self.blade_inertia = BladeInertia(point_masses(rotor.turbine, rotor.sections))
        if self.fused and self.blade_inertia is None:
            from fowt.coupling.fused import FusedChunks

            self._fused = FusedChunks.build(self)

    # -- state ------------------------------------------------------------------------------------------------
    @property
    def time(self) -> float:
        return self.step_index * self.dt

    def state(self) -> dict[str, dict]:
        s = {"loop": {"step_index": np.int64(self.step_index), "azimuth": np.float64(self.azimuth),
                      "rotor_speed": np.float64(self.rotor_speed), "pitch": np.float64(self.pitch),
                      "gen_torque": np.float64(self.gen_torque),
                      "deform": {k: np.array(v) for k, v in self.deform.items()},
                      "tips": {k: np.array(v) for k, v in self.tips.items()}},
             "flow": self.flow.state()}
        if self.blade_inertia is not None:
            s["loop"]["blade_inertia"] = self.blade_inertia.state()
        for name in ("control", "blades", "platform", "rotor", "tower"):
            slot = getattr(self, name)
            if slot is not None and hasattr(slot, "state"):
                s[name] = slot.state()
        return s

    def load_state(self, s: dict[str, dict]) -> None:
        lp = s["loop"]
        self.step_index = int(lp["step_index"])
        self.azimuth = float(lp["azimuth"])
        self.rotor_speed = float(lp["rotor_speed"])
        self.pitch = float(lp["pitch"])
        self.gen_torque = float(lp["gen_torque"])
        self.deform = {k: np.array(v) for k, v in lp["deform"].items()}
        self.tips = {k: np.array(v) for k, v in lp["tips"].items()}
        if self.blade_inertia is not None:
            if "blade_inertia" not in lp:
                raise InputError("checkpoint", "no 'blade_inertia' state", "a checkpoint of the same case "
                                 "(structure.blade_inertia: true)")
            self.blade_inertia.load_state(lp["blade_inertia"])
        self.flow.load_state(s["flow"])
        for name in ("control", "blades", "platform", "rotor", "tower"):
            slot = getattr(self, name)
            if slot is not None and hasattr(slot, "load_state"):
                if name not in s:
                    raise InputError("checkpoint", f"no '{name}' state", "a checkpoint of the same case")
                slot.load_state(s[name])

    # -- start-up ---------------------------------------------------------------------------------------------
    def initialise(self, iterations: int = 3) -> None:
        """Start from the static equilibrium of the platform and the blades under the initial aerodynamic
        loads (``platform.start_at_equilibrium``): a few fixed-point passes of loads -> platform equilibrium
        -> static blade deflection, which removes the slow start-up transient of the spar (surge period
        about 125 s) that would otherwise dominate the statistics of a 300 s run."""
        case = self.case
        if self.step_index != 0:
            return
        pose = self.platform.pose() if self.platform is not None else np.zeros(6)
        for _ in range(iterations):
            kin = self.rotor.kinematics(pose, np.zeros(6), self.azimuth, self.rotor_speed, self.pitch, self.deform)
            if hasattr(self.flow, "observe"):
                self.flow.observe(self.rotor.observation(kin, self.rotor_speed, self.pitch, self.deform))
            u_all = self.flow.sample(np.concatenate([kin.velocity_points, kin.monitor[None, :]]))
            u_ref = self.reference_speed(kin.alm.apex, np.zeros(3), u_all[-1])
            loads = self.rotor.loads(kin, u_all[:-1], self.rotor_speed, self.pitch, self.deform, wind_speed=u_ref)
            if self.blades is not None and case.structure.start_static:
                self.deform, self.tips = self.blades.set_static(loads, self.rotor_speed, self.pitch)
            if self.platform is not None and case.platform.start_at_equilibrium:
                ext = loads.platform_load
                if self.flexible_tower:   # the weight's moment of the tower's (static) deflection
                    p = self.platform
                    ext = ext + _deflection_weight_moment(p.tower.block, p.modal_state, pose, float(p.body.g))
                pose = self.platform.equilibrium(ext, pose)
                self.platform.set_pose(pose)
            if self.flexible_tower and case.structure.start_static:
                from fowt.coupling.components import GRAVITY

                own = self._tower_owner
                g = float(self.platform.body.g) if self.platform is not None else GRAVITY
                own.set_modal_state(_static_modal_state(
                    own.tower_vector, own.tower.block, pose, kin.alm.tower_top, kin.force_points, loads.forces,
                    self.n_rotor_nacelle, self.rotor.spin_inertia * self.rotor_speed, loads.shaft, g))
        st = case.structure
        if self.flexible_tower and (st.tower_top_fa != 0.0 or st.tower_top_ss != 0.0):
            # the initial tower-top displacement (ElastoDyn TTDspFA / TTDspSS) in the first modes, on top of the start
            from fowt.alm._kernel import TW_P

            own = self._tower_owner
            p = own.tower_vector[TW_P:TW_P + 4]
            q = own.modal_state
            q[0] += st.tower_top_fa / p[0]
            q[2] += st.tower_top_ss / p[2]
        if self.torsional and iterations > 0 and case.structure.start_static:
            # the shaft starts twisted under the initial aerodynamic torque (no start-up ringing of the ~2 Hz
            # drivetrain mode), both inertias at the initial rotor speed
            self.control.drive.set_static_twist(loads.torque)
        if self.blades is not None and iterations > 0:
            # the blade-root moments of the start (the t = 0 output row): the initial state's root equilibrium
            # under the initial loads and the blades' weight (a step sets them from the beam response after)
            self.blades.set_root_loads(loads, gravity=self.rotor.gravity_in_blade_frames(kin))

    # -- one step ---------------------------------------------------------------------------------------------
    def _tic(self):
        if self.timing is None:
            return 0.0
        self._cpu = _time.thread_time()
        return _time.perf_counter()

    def _toc(self, name, t0):
        if self.timing is not None:
            t1 = _time.perf_counter()
            c1 = _time.thread_time()
            self.timing.add(name, t1 - t0, c1 - self._cpu)
            self._cpu = c1
            return t1
        return 0.0

    def step(self) -> dict[str, Any]:
        """Advance t_n -> t_n+1 in the documented order; returns the output row at t_n (channel -> value)."""
        vec = np.empty(self.row_layout().width)
        self.step_into(vec)
        return self.row_dict(vec)

    def step_into(self, vec: np.ndarray) -> None:
        """:meth:`step`, writing the output row at t_n into the flat vector ``vec`` (:meth:`row_layout`)."""
        fz = self._fused
        if fz is not None and self.timing is None and fz.applies(self):
            if fz.step_into(self, vec):
                return
        self._step_into(vec)

    def _step_into(self, vec: np.ndarray) -> None:
        """The per-step path of :meth:`step_into` (every slot through its own interface)."""
        dt, t = self.dt, self.time
        c = self._tic()
        # 1. platform pose and velocity
        if self.platform is not None:
            pose, vel = self.platform.pose(), self.platform.velocity()
        else:
            pose, vel = np.zeros(6), np.zeros(6)
        c = self._toc("platform", c)
        # 2. actuator points
        kin = self.rotor.kinematics(pose, vel, self.azimuth, self.rotor_speed, self.pitch, self.deform)
        c = self._toc("rotor_kinematics", c)
        # 3. inflow
        if hasattr(self.flow, "observe"):
            self.flow.observe(self.rotor.observation(kin, self.rotor_speed, self.pitch, self.deform))
        # one sample call per step (an external CFD fixes its point set at the first call): the actuator
        # velocity points, then the monitor point
        u_all = self.flow.sample(np.concatenate([kin.velocity_points, kin.monitor[None, :]]))
        u, monitor = u_all[:-1], u_all[-1]
        if not np.isfinite(u).all():
            i = int(np.argmax(~np.isfinite(u).all(axis=1)))
            raise DivergenceError(f"channel 'flow velocity at actuator point {i}' is not finite at t = {t:.4f} s")
        c = self._toc("flow_sample", c)
        # 4. controllers (they measure the generator speed; torsional: the generator's own, as ServoDyn gives it)
        gen_speed = self.generator_omega() * self.rotor.gearbox_ratio
        if self.control is not None:
            self.gen_torque, self.pitch = self.control.command(t, dt, gen_speed, self.pitch)
        c = self._toc("control", c)
        # 5. actuator-line forces with that pitch
        hub_velocity = self.rotor.hub_velocity(kin)
        u_ref = self.reference_speed(kin.alm.apex, hub_velocity, monitor)
        if getattr(self.rotor, "dynamic_stall", "none") != "none":
            self.rotor.set_time(t)     # the dynamic-stall states advance to t_n (fowt.alm.unsteady)
        loads = self.rotor.loads(kin, u, self.rotor_speed, self.pitch, self.deform, wind_speed=u_ref)
        c = self._toc("rotor_forces", c)
        # 6. spread
        self.flow.spread(kin.force_points, -loads.forces, kin.eps)
        c = self._toc("flow_spread", c)
        self._finish_step(vec, t, dt, pose, vel, monitor, loads, u_ref, kin, c)

    def _finish_step(self, vec, t, dt, pose, vel, monitor, loads, u_ref, kin, c=0.0, blades=None) -> None:
        """Steps 7-10 and the output row (shared by the per-step and the fused path); ``blades``: a callable
        returning the blade response of step 7 already computed by the fused step."""
        if self.control is None:  # prescribed speed: the generator balances the aerodynamic torque
            self.gen_torque = self.rotor.balancing_generator_torque(loads.torque)
        self._fill_row(vec, t, pose, vel, monitor, loads, u_ref)
        c = self._toc("output_row", c)
        # 7. blades
        if self.blades is not None:
            bl_loads = loads
            if self.blade_inertia is not None:     # structure.blade_inertia (fowt.coupling.blade_inertia)
                ff, fe = self.blade_inertia.loads(kin, vel, self.rotor_speed, dt, self.n_blades)
                bl_loads = _replace(loads, flap=loads.flap + ff, edge=loads.edge + fe)
            resp = blades() if blades is not None else self.blades.advance(
                dt, bl_loads, self.rotor_speed, self.pitch, gravity=self.rotor.gravity_in_blade_frames(kin))
            self.deform = self.rotor.deformation(resp)
            self.tips = {"tip_flap": resp.tip_flap, "tip_edge": resp.tip_edge,
                         "tip_torsion_deg": resp.tip_torsion_deg}
        c = self._toc("blades", c)
        # 8. drivetrain
        omega_n = self.rotor_speed
        if self.torsional:
            x_n = self.control.drive.x
        if self.control is not None:
            self.rotor_speed, self.azimuth = self.control.drivetrain(dt, loads.torque, self.gen_torque)
        else:
            self.azimuth = float(np.mod(self.azimuth + self.rotor_speed * dt, 2.0 * np.pi))
        c = self._toc("control", c)
        # 9. platform: aerodynamic load less the rate of change of the spinning parts' angular momentum
        #    H = I_spin Omega e_shaft (gyroscopic omega_p x H and the drivetrain's acceleration reaction)
        # (fowt.coupling.spin: the functions the fused chunk calls, so both paths give the same bits)
        if self.torsional:   # H = J_r Omega_r + J_g N Omega_g (the generator turns at N Omega_g)
            x1 = self.control.drive.x
            hs, ks = _spin_momentum(True, self.rotor.rotor_inertia, self.rotor.generator_spin_inertia, 0.0,
                                    float(x_n[2]), float(x_n[3]), float(x1[2]), float(x1[3]), dt)
        else:
            hs, ks = _spin_momentum(False, 0.0, 0.0, self.rotor.spin_inertia, omega_n, 0.0, self.rotor_speed, 0.0, dt)
        if self.flexible_tower:
            # the tower modes' generalised forces (fowt.coupling.flexible_tower), and their state at t_n
            own = self._tower_owner
            Q = np.zeros(4)
            w_rna = np.empty(3)    # the RNA's angular velocity: the platform's and the tower top's
            _rna_angular_velocity(own.tower_vector, pose, vel[3:], w_rna)
            _generalised_forces(own.tower_vector, pose, kin.alm.tower_top, kin.force_points, loads.forces,
                                self.n_rotor_nacelle, hs, ks, loads.shaft, w_rna, Q)
            modal_n = own.modal_state.copy()
        if self.platform is not None:
            load = np.empty(10 if self.flexible_tower else 6)
            _carried_load(np.asarray(loads.platform_load, dtype=float).tolist(),
                          np.asarray(loads.shaft, dtype=float).tolist(), hs, ks,
                          (w_rna if self.flexible_tower else vel[3:]).tolist(), load)
            if self.flexible_tower:     # ... after the platform's load: one 10-DoF step
                load[6:] = Q
            self.platform.advance(dt, t, load)
        elif self.flexible_tower:       # the tower on a fixed base
            self.tower.advance(Q, dt, t)
        c = self._toc("platform", c)
        # the tower-base and tower-top loads at t_n, with the platform's acceleration over the step
        # (fowt.coupling.tower_loads; the fused chunk calls the same function)
        L = self._layout if self._layout is not None else self.row_layout()
        if L.tower is not None and self.flexible_tower:
            p = self._tower_owner
            _tower_loads_flexible(self.tower_parameters, p.tower.block, p.tower_vector, pose, vel, p.velocity(), dt,
                                  kin.force_points, loads.forces, self.n_rotor_nacelle, hs, ks, loads.shaft, modal_n,
                                  p.modal_state, vec[L.tower:L.tower + 12])
            c = self._toc("tower_loads", c)
        elif L.tower is not None:
            v1 = self.platform.velocity() if self.platform is not None else vel
            tl = _tower_loads if _jit.KERNELS else _tower_loads_numpy
            tl(self.tower_parameters, pose, vel, v1, dt, kin.force_points, loads.forces, self.n_rotor_nacelle, hs,
               ks, loads.shaft, vec[L.tower:L.tower + 12])
            c = self._toc("tower_loads", c)
        # 10. flow
        self.flow.advance(dt)
        self._toc("flow_advance", c)
        self.step_index += 1

    def generator_omega(self) -> float:
        """The generator speed seen from the low-speed shaft (rad/s; the high-speed shaft turns at N times it):
        the rotor speed on a rigid drivetrain, the torsional drivetrain's generator state otherwise."""
        if self.torsional:
            return float(self.control.drive.x[3])
        return self.rotor_speed

    def reference_speed(self, hub, hub_velocity, monitor) -> float:
        """The rotor-relative free-stream speed (m/s) that Cp, Ct, the TSR and Shen's tip factor refer to: the
        undisturbed wind at the hub (the flow model's ``reference_wind``: the engineering model's free wind, an
        LES inlet profile) or else the monitor-point wind, less the hub's own velocity, along the wind
        direction."""
        fl = self.flow
        if getattr(fl, "box", None) is not None:
            # a turbulent box: its disc average over the blade points, in the fused kernel's order
            u0, u1, u2 = fl.reference_wind(hub).tolist()
            wd = self.rotor.wind_direction.tolist()
            h0, h1, h2 = np.asarray(hub_velocity, dtype=float).tolist()
            return max(((u0 - h0) * wd[0] + (u1 - h1) * wd[1]) + (u2 - h2) * wd[2], 1e-6)
        if getattr(fl, "_fast", False) and getattr(fl, "_own_wind", False):
            # scalar arithmetic in a fixed order: the fused step (coupling._step_kernel) computes the same bits
            s = fl._free_speed(float(hub[2]))
            d, wd = fl.direction.tolist(), self.rotor.wind_direction.tolist()
            h0, h1, h2 = np.asarray(hub_velocity, dtype=float).tolist()
            return max(((s * d[0] - h0) * wd[0] + (s * d[1] - h1) * wd[1]) + (s * d[2] - h2) * wd[2], 1e-6)
        u_wind = fl.reference_wind(hub) if hasattr(fl, "reference_wind") else monitor
        return max(float((u_wind - hub_velocity) @ self.rotor.wind_direction), 1e-6)

    def row_layout(self) -> "RowLayout":
        """Offsets of the output channels in the flat row vector (built once)."""
        if self._layout is None:
            self._layout = RowLayout(_channels(self))
        return self._layout

    def row_dict(self, vec: np.ndarray) -> dict[str, Any]:
        """The row vector as channel -> value (float, or an array for per-blade / per-line channels)."""
        return self.row_layout().to_dict(vec)

    def _fill_row(self, vec, t, pose, vel, monitor, loads, u_ref) -> None:
        """The output row at t_n; u_ref is :meth:`reference_speed` at the hub (loads.hub, the rotor apex)."""
        r = self.rotor
        L = self._layout if self._layout is not None else self.row_layout()
        # the rotor's channels (fowt.coupling.rotor_row: the function the fused chunk calls)
        _rotor_head(vec, t, monitor, u_ref, self.rotor_speed, self.generator_omega(), self.azimuth, self.pitch,
                    loads.torque, self.gen_torque, loads.power, loads.thrust,
                    (r.rho, r.area, r.gearbox_ratio, r.generator_efficiency, r.tip_radius))
        a, n = L.aoa
        np.multiply(loads.aoa[0], _DEG, out=vec[a:a + n])
        nb = self.n_blades
        o = L.root
        vec[o:o + nb] = loads.root_oop if self.blades is None else self.blades.root_oop
        vec[o + nb:o + 2 * nb] = loads.root_ip if self.blades is None else self.blades.root_ip
        vec[o + 2 * nb] = loads.lss_moment
        vec[o + 2 * nb + 1] = loads.yaw_moment
        o += 2 * nb + 2
        tips = self.tips
        vec[o:o + nb] = tips["tip_flap"]
        vec[o + nb:o + 2 * nb] = tips["tip_edge"]
        vec[o + 2 * nb:o + 3 * nb] = tips["tip_torsion_deg"]
        o += 3 * nb
        vec[o:o + 6] = pose
        vec[o + 3:o + 6] *= _DEG
        vec[o + 6:o + 12] = vel
        vec[o + 9:o + 12] *= _DEG
        o += 12
        if self.platform is not None:
            vec[o] = self.platform.wave_elevation(t)
            if L.mooring_width:
                n = self.platform.n_lines
                vec[o + 1:o + 1 + n] = self.platform.tensions()
                if L.mooring_width > n:    # MoorDyn: anchor tensions (and node positions)
                    self.platform.dynamic_channels(vec[o + 1 + n:o + 1 + L.mooring_width])
        else:
            vec[o] = 0.0
        if L.lss is not None:              # the torsional drivetrain's shaft torque at t_n
            vec[L.lss] = self.control.drive.lss_torque
        if L.ttd is not None:              # the flexible tower's top displacement at t_n
            _tower_top_displacement(self._tower_owner.tower_vector, _TW_P, _TW_Q, vec[L.ttd:L.ttd + 2])

    # -- guard ------------------------------------------------------------------------------------------------
    def check_vector(self, vec: np.ndarray) -> None:
        """:func:`check_row` on a row vector: one vectorised test; the channel is named from the dict form."""
        L = self._layout if self._layout is not None else self.row_layout()
        if _row_ok is not None:
            if _row_ok(vec, L.bound_index, L.bound_value):
                return
        elif np.isfinite(vec).all() and not (np.abs(vec[L.bound_index]) > L.bound_value).any():
            return
        check_row(self.row_dict(vec))


def check_row(row: dict[str, Any]) -> None:
    """Raise DivergenceError naming the first non-finite or blown-up channel."""
    ok = True
    for name, val in row.items():
        if isinstance(val, float):
            if not math.isfinite(val):
                ok = False
                break
        elif not np.isfinite(val).all():
            ok = False
            break
    if ok:
        for name, bound in BLOWUP_BOUNDS.items():
            val = row.get(name)
            if val is None:
                continue
            big = abs(val) > bound if isinstance(val, float) else (np.size(val) and np.abs(val).max() > bound)
            if big:
                ok = False
                break
    if ok:
        return
    for name, val in row.items():
        x = np.asarray(val, dtype=float)
        if not np.isfinite(x).all():
            raise DivergenceError(f"channel '{name}' is not finite ({x.ravel()[~np.isfinite(x.ravel())][0]}) "
                                  f"at t = {row['time_s']:.4f} s")
        bound = BLOWUP_BOUNDS.get(name)
        if bound is not None and x.size and np.abs(x).max() > bound:
            hint = BLOWUP_HINTS.get(name)
            raise DivergenceError(f"channel '{name}' blew up (|value| = {np.abs(x).max():.4g} > {bound:g}) "
                                  f"at t = {row['time_s']:.4f} s" + (f": {hint}" if hint else ""))


class RowLayout:
    """Offsets of the channels of :func:`fowt.coupling.output.standard_channels` in one flat float row (the
    loop fills it in place, the guard tests it in one call, the writer buffers it)."""

    def __init__(self, channels):
        self.channels = list(channels)
        self.slices: dict[str, tuple[int, int, tuple]] = {}
        o = 0
        for c in self.channels:
            size = int(np.prod(c.shape)) if c.shape else 1
            self.slices[c.name] = (o, size, c.shape)
            o += size
        self.width = o
        names = [c.name for c in self.channels]
        head = ("time_s", "inflow_u_mps", "inflow_v_mps", "inflow_w_mps", "inflow_rel_mps", "rotor_speed_rpm",
                "gen_speed_rpm", "azimuth_deg", "blade_pitch_deg", "rotor_torque_Nm", "gen_torque_Nm",
                "rotor_power_W", "gen_power_W", "rotor_thrust_N", "cp", "ct", "tsr")
        tail = ("aoa_blade1_deg", "root_oop_moment_Nm", "root_ip_moment_Nm", "lss_moment_Nm", "yaw_moment_Nm",
                "tip_flap_m", "tip_edge_m", "tip_torsion_deg") + _POSE_CHANNELS + _VEL_CHANNELS + (
                "wave_elevation_m", "mooring_tension_N")
        expect = head + tail + tuple(n for n in ("mooring_anchor_tension_N", "mooring_node_position_m")
                                     if n in names)   # MoorDyn lines (output.standard_channels)
        if "mooring_tension_N" not in names:     # no lines: no mooring channel (output.standard_channels)
            expect = head + tail[:-1]
        if "lss_torque_Nm" in names:             # the torsional drivetrain
            expect = expect + ("lss_torque_Nm",)
        if "tower_top_fa_m" in names:            # the flexible tower's top displacement
            expect = expect + ("tower_top_fa_m", "tower_top_ss_m")
        if "tower_base_fx_N" in names:           # the tower-base and tower-top loads, last
            expect = expect + _TOWER_CHANNELS
        if tuple(names) != expect:
            raise InputError("channels", names, "the standard channels in their standard order")
        self.n_head = len(head)
        self.aoa = self.slices["aoa_blade1_deg"][:2]
        self.root = self.slices["root_oop_moment_Nm"][0]
        #: values of the mooring channels after the wave elevation (0 without lines)
        self.mooring_width = sum(self.slices[n][1] for n in ("mooring_tension_N", "mooring_anchor_tension_N",
                                                             "mooring_node_position_m") if n in self.slices)
        #: offset of the low-speed-shaft torque (torsional drivetrain), or None
        self.lss = self.slices["lss_torque_Nm"][0] if "lss_torque_Nm" in self.slices else None
        #: offset of the flexible tower's top displacement (fore-aft, side-side), or None
        self.ttd = self.slices["tower_top_fa_m"][0] if "tower_top_fa_m" in self.slices else None
        #: offset of the 12 tower-base and tower-top loads (the last values of the row), or None
        self.tower = self.slices["tower_base_fx_N"][0] if "tower_base_fx_N" in self.slices else None
        idx, val = [], []
        for name, bound in BLOWUP_BOUNDS.items():
            if name in self.slices:
                o, size, _ = self.slices[name]
                idx.extend(range(o, o + size))
                val.extend([bound] * size)
        self.bound_index = np.array(idx, dtype=np.int64)
        self.bound_value = np.array(val, dtype=float)

    def to_dict(self, vec: np.ndarray) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for name, (o, size, shape) in self.slices.items():
            out[name] = float(vec[o]) if not shape else vec[o:o + size].reshape(shape).copy()
        return out


def _channels(sim: Simulation):
    p = sim.platform
    n_lines = p.n_lines if p is not None else 0
    dyn = getattr(p, "dynamic", None) is not None
    nodes = p.n_nodes if dyn and sim.case.mooring.output_nodes else 0
    return standard_channels(sim.n_blades, sim.rotor.n_points, n_lines, anchor_tension=dyn, n_nodes=nodes,
                             lss_torque=sim.torsional, tower_loads=True, flexible_tower=sim.flexible_tower)


def _resume(sim: Simulation, checkpoint: Path, duration: float, n_end: int) -> int:
    """Load the state of ``checkpoint`` into ``sim`` (refused for another case or step, or a checkpoint at or
    after the end); returns the number of output rows it recorded."""
    case = sim.case
    states, attrs = read_checkpoint(checkpoint)
    if attrs.get("case_name") != case.name or float(attrs.get("dt", -1)) != sim.dt:
        raise InputError("checkpoint", str(checkpoint), f"a checkpoint of case '{case.name}' with dt = {sim.dt}")
    sim.load_state(states)
    if sim.step_index >= n_end:
        raise InputError("duration", duration, f"> {sim.time:g} s, the time of the checkpoint")
    return int(attrs["output_rows"])


def _initialise(sim: Simulation) -> None:
    """The start-up of a new run (:meth:`Simulation.initialise`), timed when the simulation is."""
    t_setup, c_setup = _time.perf_counter(), _time.thread_time()
    sim.initialise()
    if sim.timing is not None:
        sim.timing.setup["initialise"] = _time.perf_counter() - t_setup
        sim.timing.setup_cpu["initialise"] = _time.thread_time() - c_setup


def _next_steps(sim: Simulation, fz, block, vec, spare, writer, every: int):
    """The next steps of a run: a chunk of up to len(block) steps in one compiled call where the fused path can
    run it (``fz``, :class:`fowt.coupling.fused.FusedChunks`), else one step on the per-step path; each recorded
    row (every ``every``-th step) to ``writer``. Returns the two row buffers (vec, spare), spare holding the last
    row (the simulation's ``_last_vec``)."""
    from fowt.coupling import _step_kernel as _sk

    n = sim.step_index
    k = 0
    if fz is not None:
        for _ in range(2):    # after a blade refactorisation for the next step the chunk resumes once
            if not fz.chunk_ready(sim):
                break
            k, why = fz.advance(sim, block)
            if not (k == 0 and why == _sk.STOP_REFACTOR):
                break
    if k == 0:
        # the per-step path for this step (the single-step fused call of step_into is not needed here: the
        # chunk kernel resumes next step; saves compiling it on a first run)
        (sim._step_into if fz is not None else sim.step_into)(vec)
        sim.check_vector(vec)
        if n % every == 0:
            writer.append_vector(vec)
        vec, spare = spare, vec          # two row buffers: the one just filled is the last row
        sim._last_vec = spare
        return vec, spare
    if k > 1:   # the rows of steps n .. n + k - 2 that are recorded (every ``every``-th step)
        writer.append_rows(block[(-n) % every:k - 1:every])
    last = block[k - 1]
    if why == _sk.PLATFORM_STATUS:
        fz.finish_platform(sim)       # raises like the per-step path, or solves the mooring
    if why != _sk.DONE:
        sim.check_vector(last)
    if (n + k - 1) % every == 0:
        writer.append_vector(last)
    spare[:] = last
    sim._last_vec = spare
    return vec, spare


def run_simulation(sim: Simulation, output: str | Path, *, checkpoint: str | Path | None = None,
                   duration: float | None = None, restart: bool = False, progress: bool = True,
                   guard_every: int = 400) -> Path:
    """Run ``sim`` to ``duration`` (default: the case's), writing ``output`` (HDF5) and checkpoints.

    With ``restart`` the run continues from ``checkpoint`` (state and output rows). Returns the output path.
    """
    case = sim.case
    output = Path(output)
    checkpoint = Path(checkpoint) if checkpoint is not None else output.with_name("checkpoint.h5")
    duration = case.duration if duration is None else float(duration)
    n_end = int(round(duration / sim.dt))
    if n_end < 1:
        raise InputError("duration", duration, f">= one step dt = {sim.dt:g} s")
    every = case.output.every
    restart_rows = _resume(sim, checkpoint, duration, n_end) if restart else _initialise(sim)
    t_setup, c_setup = _time.perf_counter(), _time.thread_time()
    # up to 16384 buffered rows (~12 MB for OC3): each HDF5 flush costs ~20-30 ms of per-dataset work almost
    # whatever its size (measured: 17 ms at 1024 rows, 29 ms at 16384), i.e. ~40 us per row at the writer's
    # default 512 rows, more than the fused step itself; a 300 s run at dt = 0.01 s flushes twice (checkpoints
    # flush too)
    rows_expected = (n_end - (sim.step_index if restart else 0)) // max(every, 1) + 2
    # the record states what was run: the case with the duration of this run (``--duration 60`` -> 60 s)
    ran = case if n_end * sim.dt == case.duration else case.replace(duration=n_end * sim.dt)
    record = {"case": ran.to_yaml(comments=False), "case_name": case.name, "model": case.model,
              "dt_s": sim.dt, "duration_s": n_end * sim.dt}
    writer = RunWriter(output, _channels(sim), restart_rows=restart_rows, buffer_rows=min(16384, rows_expected),
                       attrs=record,
                       constants={"aoa_radius_m": (sim.rotor.radius, "m",
                                                   "radius of the blade actuator points from the rotor axis")})
    if restart_rows is not None:   # a restart may run to another end: the record follows it
        writer.set_attrs(**record)

    def save(states=None, rows=None):
        writer.flush()
        states = states if states is not None else sim.state()
        write_checkpoint(checkpoint, states,
                         {"case_name": case.name, "dt": sim.dt,
                          "time_s": int(states["loop"]["step_index"]) * sim.dt,
                          "output_rows": writer.rows if rows is None else rows})

    if sim.timing is not None:
        sim.timing.setup["open_output"] = _time.perf_counter() - t_setup
        sim.timing.setup_cpu["open_output"] = _time.thread_time() - c_setup
    ck_steps = int(round(case.output.checkpoint_every / sim.dt)) if case.output.checkpoint_every > 0 else 0
    width = sim.row_layout().width
    if writer.width != width:
        raise InputError("channels", writer.width, f"{width} row values (the simulation's channels)")
    vec, spare = np.empty(width), np.empty(width)
    good = (sim.state(), writer.rows_total)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=n_end, initial=sim.step_index, unit="step", desc=case.name, mininterval=0.5,
                   smoothing=0.05, bar_format="{l_bar}{bar}| {n_fmt}/{total_fmt} [{elapsed}<{remaining}, "
                                             "{rate_fmt}]")
    interrupted = []
    old = None
    try:
        old = signal.signal(signal.SIGINT, lambda *_: interrupted.append(True))
    except ValueError:  # not in the main thread
        pass
    compiles = compile_count()
    try:
        last_bar = sim.step_index
        # the fused chunks unless timing (the per-slot timers run on the per-step path) or fused=False
        fz = sim._fused if sim.timing is None else None
        block = np.empty((_CHUNK, width)) if fz is not None else None
        while sim.step_index < n_end:
            n = sim.step_index
            # a chunk ends at the next guard, checkpoint or progress point
            limit = min(n_end - n, _CHUNK)
            for period in (guard_every, ck_steps):
                if period:
                    limit = min(limit, period - n % period)
            vec, spare = _next_steps(sim, fz, block[:limit] if fz is not None else None, vec, spare, writer, every)
            n = sim.step_index - 1
            if (n + 1) % guard_every == 0:
                good = (sim.state(), writer.rows_total)
            if ck_steps and (n + 1) % ck_steps == 0:
                save()
            if bar is not None and (n + 1 - last_bar >= 50 or n + 1 == n_end):
                compiles = restart_eta_after_compile(bar, compiles, n + 1 - last_bar)  # ETA without the compile
                bar.update(n + 1 - last_bar)
                last_bar = n + 1
            if interrupted:
                save()
                writer.close()
                raise KeyboardInterrupt
        t_setup, c_setup = _time.perf_counter(), _time.thread_time()
        save()
        path = writer.finalise()
        if sim.timing is not None:
            sim.timing.setup["final_checkpoint_and_output"] = _time.perf_counter() - t_setup
            sim.timing.setup_cpu["final_checkpoint_and_output"] = _time.thread_time() - c_setup
        return path
    except KeyboardInterrupt:
        writer.close()
        raise
    except (FowtError, FloatingPointError, ValueError, ArithmeticError) as exc:
        # write the last good state and keep the part file for a restart
        try:
            writer.flush()
            save(states=good[0], rows=min(good[1], writer.rows))
        finally:
            writer.close()
        if isinstance(exc, DivergenceError):
            raise DivergenceError(f"{exc}; last good checkpoint at t = {int(good[0]['loop']['step_index']) * sim.dt:.2f} s "
                                  f"written to {checkpoint}") from None
        raise
    finally:
        if bar is not None:
            bar.close()
        if old is not None:
            signal.signal(signal.SIGINT, old)
