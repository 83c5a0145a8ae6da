"""Slots of the coupled loop: small adapters, each around one physics package, and the builder of a run.

The physics packages know nothing of each other; these adapters translate between their plain-data APIs and
the loop (:mod:`fowt.coupling.loop`). A slot whose package is not part of the run (a fixed platform, rigid
blades, prescribed rotor speed and pitch) is None: nothing stands in for missing physics.

``ActuatorRotor`` (rotor slot) wraps :class:`fowt.alm.line.ActuatorLine`: point kinematics from the platform
pose and velocity, rotor azimuth and speed, pitch and the blade deflections; forces from the sampled flow; the
integrals the loop writes (thrust, torque, power, root moments, LSS and yaw moments) and the 6-vector load on
the platform about its displaced reference point. ``BaselineControl`` wraps :mod:`fowt.control` (torque and
pitch controllers, drivetrain); ``ElasticBlades`` wraps :class:`fowt.struct.blades.RotorBlades`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fowt.cases.case import Case
from fowt.cases.foam import MONITOR_UPSTREAM, monitor_point
from fowt.cases.tiploss import TipLoss, actuator_tip_loss
from fowt.errors import InputError
from fowt.geometry import cross

GRAVITY = 9.80665


@dataclass
class RotorKinematics:
    """The actuator line's kinematics plus what the loop needs: the velocity and force points, the inflow
    monitor point (:func:`fowt.cases.foam.monitor_point`, 10 m upstream of the hub) and the Gaussian widths for
    CFD spreading."""

    alm: object
    velocity_points: np.ndarray
    force_points: np.ndarray
    monitor: np.ndarray
    eps: np.ndarray


@dataclass
class RotorLoads:
    """Aerodynamic loads at one instant, in the loop's terms. forces: (N, 3) on the turbine (earth frame)."""

    forces: np.ndarray
    flap: np.ndarray           # (n_blades, n_points) point forces along e_n (out of plane, downwind) (N)
    edge: np.ndarray           # along y_c (against the rotation; a driving force is negative) (N)
    torsion: np.ndarray        # point moments towards feather (N m)
    aoa: np.ndarray            # (n_blades, n_points) rad
    thrust: float
    torque: float
    power: float
    root_oop: np.ndarray       # (n_blades,) N m, rigid-blade integral
    root_ip: np.ndarray
    lss_moment: float
    yaw_moment: float
    platform_load: np.ndarray  # (6,) force and moment about the displaced platform reference point
    hub: np.ndarray
    shaft: np.ndarray


class ActuatorRotor:
    """Rotor slot around :class:`fowt.alm.line.ActuatorLine` (see the module docstring).

    The beams (:mod:`fowt.struct.blades`) and the actuator line share ElastoDyn's coned frame (edge along y_c,
    against the rotation), so deflections pass unchanged; the edge point loads are minus the force along
    the rotation.

    tip_loss / hub_loss: the factors on the line's forces (:class:`fowt.alm.TipLoss`); AUTO (the default) is the
    rule of :func:`fowt.alm.tiploss.actuator_tip_loss` for the slot on its own, which drives the engineering model
    (its BEM induction holds the losses): NONE. :func:`build_simulation` resolves a case's ``aero.tip_loss`` for
    its flow model with the same rule.
    """

    #: use the compiled kernels (:mod:`fowt.alm.compiled`) unless ``FOWT_KERNELS=0``; False: the numpy path
    compiled: bool = True

    def __init__(self, turbine, *, n_points: int = 50, rho: float | None = None,
                 tip_loss: TipLoss = TipLoss.AUTO, hub_loss: bool = False, nacelle: bool = True, tower: bool = True,
                 wind_direction: float = 0.0, compiled: bool | None = None, dynamic_stall: str = "none"):
        from fowt.alm.line import ActuatorLine

        self.turbine = turbine
        if TipLoss.check(tip_loss) is TipLoss.AUTO:     # the slot on its own drives the engineering model
            tip_loss = actuator_tip_loss(tip_loss, False, induction=True, field="tip_loss")[0]
        self.line = ActuatorLine(turbine, n_points, tip_loss=tip_loss, hub_loss=hub_loss, nacelle=nacelle,
                                 tower=tower)
        self.n_blades = int(self.line.n_blades)
        self.n_points = int(self.line.n_per_blade)
        self.sections = self.line.sections
        self.rho = turbine.rho_air if rho is None else float(rho)
        g = turbine.geometry
        self.area = np.pi * g.tip_radius ** 2
        self.gearbox_ratio = float(turbine.drivetrain.gearbox_ratio)
        self.gearbox_efficiency = float(turbine.drivetrain.gearbox_efficiency)
        self.generator_efficiency = float(turbine.drivetrain.generator_efficiency)
        self.radius = np.asarray(self.sections.radius, dtype=float)
        #: angular momentum of the spinning parts per rotor rad/s about the shaft: rotor + N x generator
        self.spin_inertia = float(turbine.rotor_inertia + self.gearbox_ratio * turbine.drivetrain.generator_inertia)
        #: its two parts for the torsional drivetrain, whose rotor and generator speeds differ: J_r and N J_g
        self.rotor_inertia = float(turbine.rotor_inertia)
        self.generator_spin_inertia = float(self.gearbox_ratio * turbine.drivetrain.generator_inertia)
        self._span = np.asarray(self.sections.span, dtype=float)
        self._wind_dir = np.array([np.cos(wind_direction), np.sin(wind_direction), 0.0])
        self.wind_direction = self._wind_dir
        self.tip_radius = float(g.tip_radius)
        # Gaussian widths for CFD spreading: a quarter chord on the blades (Martinez-Tossas et al. 2015), half
        # the width on drag points; CFD flow models may widen them to their grid (eps >= 2 dx)
        w = self.line.width
        self.eps = np.where(self.line.kind == 0, 0.25 * w, 0.5 * w)
        self._fast = None
        if self.compiled if compiled is None else compiled:
            from fowt.alm import compiled as fast

            if fast.AVAILABLE:
                w = np.asarray(self._wind_dir, dtype=float)
                self._fast = fast.CompiledLine(self.line, monitor_offset=MONITOR_UPSTREAM * w / np.linalg.norm(w))
                f = self._fast
                self._rk = RotorKinematics(alm=f.kin, velocity_points=f.kin.velocity_positions,
                                           force_points=f.kin.positions, monitor=f.monitor, eps=self.eps)
                self._loads = RotorLoads(forces=f.force, flap=f.flap, edge=f.edge, torsion=f.torsion_load,
                                         aoa=f.aoa, thrust=0.0, torque=0.0, power=0.0, root_oop=None, root_ip=None,
                                         lss_moment=0.0, yaw_moment=0.0, platform_load=f.platform_load,
                                         hub=f.kin.apex, shaft=f.kin.shaft)
                self._obs = None
        if dynamic_stall not in ("none", "hgm"):
            raise InputError("aero.dynamic_stall", dynamic_stall, "'none' or 'hgm'")
        #: the dynamic-stall model of the blade sections (fowt.alm.unsteady) or "none"
        self.dynamic_stall = dynamic_stall
        if dynamic_stall != "none":
            if self._fast is None:
                raise InputError("aero.dynamic_stall", dynamic_stall, "the compiled rotor (numba installed, "
                                 "ActuatorRotor(compiled=True)): the dynamic-stall model runs in the compiled "
                                 "force kernel only")
            self._fast.enable_dynamic_stall()
            # its states go into the checkpoints (instance attributes: without the model the checkpoint stays
            # as it was)
            self.state = self._unsteady_state
            self.load_state = self._load_unsteady_state

    def set_time(self, t: float) -> None:
        """The time of the next :meth:`loads` (the dynamic-stall states advance from the last completed time
        level to it; the same time again recomputes)."""
        if self.dynamic_stall != "none":
            from fowt.alm.unsteady import CTL_T

            self._fast.ua[3][CTL_T] = t

    def _unsteady_state(self):
        st, _, _, ctl = self._fast.ua
        return {"dynamic_stall_state": st.copy(), "dynamic_stall_control": ctl.copy()}

    def _load_unsteady_state(self, s):
        st, _, _, ctl = self._fast.ua
        st[:] = s["dynamic_stall_state"]
        ctl[:] = s["dynamic_stall_control"]

    # -- deformation ------------------------------------------------------------------------------------------
    def zero_deformation(self) -> dict[str, np.ndarray]:
        z = np.zeros((self.n_blades, self.n_points))
        return {k: z.copy() for k in ("flap", "edge", "torsion", "flap_rate", "edge_rate", "torsion_rate")}

    @staticmethod
    def deformation(resp) -> dict[str, np.ndarray]:
        """Beam response -> deflections at the actuator points (beam signs)."""
        return {"flap": resp.flap, "edge": resp.edge, "torsion": resp.torsion, "flap_rate": resp.flap_rate,
                "edge_rate": resp.edge_rate, "torsion_rate": resp.torsion_rate}

    # -- kinematics -------------------------------------------------------------------------------------------
    @property
    def fusable(self) -> bool:
        """Capability: the fused compiled step (fowt.coupling.fused) runs this rotor (its compiled kinematics
        and forces; a subclass that changes :meth:`kinematics` or :meth:`loads` sets it False)."""
        return self._fast is not None

    def kinematics(self, pose, vel, azimuth, rotor_speed, pitch, deform):
        """Point kinematics (:meth:`fowt.alm.line.ActuatorLine.kinematics`). On the compiled path the arrays of
        the result are views of the slot's workspace, overwritten by the next call (the monitor point is a
        copy): copy what must outlive the step."""
        f = self._fast
        if f is not None:
            f.kinematics(pose, vel, azimuth, rotor_speed, pitch, deform)
            rk = self._rk
            rk.monitor = f.monitor.copy()
            return rk
        from fowt.alm.line import RotorState

        elastic = bool(np.any(deform["flap"]) or np.any(deform["edge"]) or np.any(deform["torsion"]))
        if elastic:
            state = RotorState(azimuth=azimuth, rotor_speed=rotor_speed, pitch=pitch, platform_pose=pose,
                               platform_velocity=vel, flap=deform["flap"], edge=deform["edge"],
                               torsion=deform["torsion"], flap_rate=deform["flap_rate"],
                               edge_rate=deform["edge_rate"], torsion_rate=deform["torsion_rate"])
        else:
            state = RotorState(azimuth=azimuth, rotor_speed=rotor_speed, pitch=pitch, platform_pose=pose,
                               platform_velocity=vel)
        kin = self.line.kinematics(state)
        return RotorKinematics(alm=kin, velocity_points=kin.velocity_positions, force_points=kin.positions,
                               monitor=monitor_point(kin.apex, self._wind_dir), eps=self.eps)

    def observation(self, rk: RotorKinematics, rotor_speed, pitch, deform):
        from fowt.coupling.engineering import RotorObservation

        kin = rk.alm
        f = self._fast
        if f is not None and kin is f.kin:
            obs = self._obs
            if obs is None:
                obs = self._obs = RotorObservation(
                    hub=kin.apex, shaft=kin.shaft, hub_velocity=f.hub_velocity, rotor_speed=0.0, pitch=0.0,
                    tower_base=f.tower_base, tower_top=kin.tower_top, torsion=f.mean_torsion,
                    blade_points=kin.velocity_positions[self.line.blade], kinematics=kin)
            object.__setattr__(obs, "rotor_speed", float(rotor_speed))
            object.__setattr__(obs, "pitch", float(pitch))
            return obs
        return RotorObservation(hub=kin.apex, shaft=kin.shaft, hub_velocity=self._apex_velocity(kin),
                                rotor_speed=float(rotor_speed), pitch=float(pitch),
                                tower_base=kin.ref + kin.tower_axis * self.turbine.tower.base_elevation,
                                tower_top=kin.tower_top, torsion=deform["torsion"].mean(axis=0),
                                blade_points=kin.velocity_positions[self.line.blade], kinematics=kin)

    def hub_velocity(self, rk: RotorKinematics) -> np.ndarray:
        """Velocity (3,) of the rotor apex from the platform motion."""
        f = self._fast
        if f is not None and rk.alm is f.kin:
            return f.hub_velocity
        return self._apex_velocity(rk.alm)

    def _apex_velocity(self, kin) -> np.ndarray:
        """Velocity of the rotor apex from the platform motion (the blade velocities less the rotation)."""
        vb = kin.velocities[self.line.blade]
        rot = kin.rotor_speed * cross(kin.shaft, kin.positions[self.line.blade] - kin.apex)
        return (vb - rot).mean(axis=0)

    # -- forces -----------------------------------------------------------------------------------------------
    def loads(self, rk: RotorKinematics, u: np.ndarray, rotor_speed, pitch, deform, wind_speed=None) -> RotorLoads:
        """wind_speed: the rotor-relative free-stream speed (m/s) of Shen's tip-speed ratio (needed with
        tip_loss=TipLoss.SHEN; the loop passes :meth:`fowt.coupling.loop.Simulation.reference_speed`).

        On the compiled path one kernel computes the forces, section loads, pitch-axis moments and integrals;
        the arrays of the result are views of the slot's workspace (root moments are copies), valid until the next
        call."""
        kin = rk.alm
        f = self._fast
        if f is not None and kin is f.kin:
            f.loads(u, rho=self.rho, wind_speed=wind_speed)
            return self._loads_from_io()
        nb, n = self.n_blades, self.n_points
        pl = self.line.forces(kin, u, rho=self.rho, wind_speed=wind_speed)
        it = self.line.integrals(kin, pl)
        sec = pl.sections
        dr = np.tile(self.sections.dr, nb)
        flap = (sec.fn * dr).reshape(nb, n)
        edge = (-sec.ft * dr).reshape(nb, n)
        torsion = (self.line.pitch_axis_moment(kin, pl, self.rho) * dr).reshape(nb, n)
        force, moment = self.line.load_about(kin, pl, kin.ref, "all")
        lss = it.lss_moment - it.torque * kin.shaft
        return RotorLoads(forces=pl.force, flap=flap, edge=edge, torsion=torsion, aoa=sec.alpha.reshape(nb, n),
                          thrust=it.thrust, torque=it.torque, power=it.power, root_oop=it.root_out_of_plane,
                          root_ip=it.root_in_plane, lss_moment=float(np.linalg.norm(lss)),
                          yaw_moment=it.yaw_moment, platform_load=np.concatenate([force, moment]), hub=kin.apex,
                          shaft=kin.shaft)

    def _loads_from_io(self) -> RotorLoads:
        """The compiled path's RotorLoads from the kernel's integrals (the workspace of the last force call)."""
        f = self._fast
        io = f.io
        K_IO = f.K
        vals = io.tolist()
        out = self._loads
        B = self.n_blades
        out.thrust = vals[K_IO.IO_THRUST]
        out.torque = vals[K_IO.IO_TORQUE]
        out.power = vals[K_IO.IO_POWER]
        out.lss_moment = vals[K_IO.IO_LSS_NORM]
        out.yaw_moment = vals[K_IO.IO_YAW]
        out.root_oop = io[K_IO.IO_OOP:K_IO.IO_OOP + B].copy()
        out.root_ip = io[K_IO.IO_OOP + B:K_IO.IO_OOP + 2 * B].copy()
        return out

    def balancing_generator_torque(self, aero_torque: float) -> float:
        """Generator torque (HSS) that holds a prescribed rotor speed: M_gen = eta_gb M_aero / N."""
        return self.gearbox_efficiency * float(aero_torque) / self.gearbox_ratio

    def gravity_in_blade_frames(self, rk: RotorKinematics) -> np.ndarray:
        """(n_blades, 3) gravitational acceleration in each blade's coned frame (flap x_c, edge y_c against
        the rotation, axial z_c outward), for the beams' weight and axial-tension terms."""
        f = self._fast
        if f is not None and rk.alm is f.kin:
            return f.gravity
        gvec = np.array([0.0, 0.0, -GRAVITY])
        fr = rk.alm.root_frames                                # (B, 3, 3) rows x_c, y_c, z_c
        return np.stack([fr[:, 0] @ gvec, fr[:, 1] @ gvec, fr[:, 2] @ gvec], axis=1)


def make_drivetrain(turbine, kind: str, rotor_speed: float, azimuth: float):
    """The drivetrain of ``structure.drivetrain``: the rigid one (:class:`fowt.control.drivetrain.Drivetrain`)
    or rotor and generator on the torsional shaft of the turbine's ElastoDyn deck
    (:class:`fowt.control.drivetrain.TorsionalDrivetrain`, DTTorSpr / DTTorDmp / GenIner / rotor inertia)."""
    from fowt.control.drivetrain import (Drivetrain, DrivetrainParameters, TorsionalDrivetrain,
                                         TorsionalDrivetrainParameters)

    if kind == "rigid":
        return Drivetrain(DrivetrainParameters.from_turbine(turbine), rotor_speed, azimuth)
    if kind != "torsional":
        raise InputError("structure.drivetrain", kind, "rigid or torsional")
    d = turbine.drivetrain
    if not (np.isfinite(d.shaft_stiffness) and d.shaft_stiffness > 0):
        raise InputError("structure.drivetrain", kind, f"a turbine with a drivetrain torsional spring (ElastoDyn "
                         f"DTTorSpr; turbine '{turbine.name}' has {d.shaft_stiffness}), or drivetrain: rigid")
    return TorsionalDrivetrain(TorsionalDrivetrainParameters.from_turbine(turbine), rotor_speed, azimuth)


class BaselineControl:
    """Control slot: generator-torque and PI pitch controllers (:mod:`fowt.control.baseline`) and the
    drivetrain (:mod:`fowt.control.drivetrain`: rigid, or torsional with ``drivetrain="torsional"``)."""

    def __init__(self, turbine, constants, rotor_speed: float, azimuth: float, drivetrain: str = "rigid"):
        from fowt.control.baseline import BaselineController

        self.controller = BaselineController(constants)
        self.drive = make_drivetrain(turbine, drivetrain, rotor_speed, azimuth)
        #: rotor and generator on the torsional shaft (two rotational DoFs and the twist)
        self.torsional = drivetrain == "torsional"

    #: capability: the fused compiled step (fowt.coupling.fused) runs this controller (its compiled update,
    #: :func:`fowt.control._kernel.baseline_update`, and the drivetrain step); a subclass that changes
    #: :meth:`command` or :meth:`drivetrain` sets it False
    fusable = True

    def command(self, t, dt, gen_speed, pitch):
        cmd = self.controller.step(t, dt, gen_speed, blade_pitch=pitch)
        return float(cmd.generator_torque), float(cmd.pitch)

    def fused_arrays(self, drivetrain_step, drivetrain_work):
        """The controller's arrays for the fused coupled step (its kernel constants; the drivetrain's step
        matrix and scratch are the fused step's)."""
        from fowt.control._kernel import ControlArrays

        return ControlArrays(self.controller._kernel_constants, drivetrain_step, drivetrain_work)

    def drivetrain(self, dt, aero_torque, gen_torque):
        self.drive.step(dt, aero_torque, gen_torque)
        return self.drive.rotor_speed, self.drive.azimuth

    def state(self):
        return {"controller": self.controller.state(), "drivetrain": self.drive.state()}

    def load_state(self, s):
        self.controller.load_state(s["controller"])
        self.drive.load_state(s["drivetrain"])


class DisconControl(BaselineControl):
    """Control slot with an external Bladed-style DISCON library (:class:`fowt.control.discon.DisconController`,
    e.g. ROSCO) in place of the built-in controllers, and the same drivetrain. The library is called
    every coupling step (communication interval dt) with the generator speed, the measured pitch and the
    hub-height wind of the case; with the torsional drivetrain the rotor speed (avrSWAP record 21) is the
    rotor's own, as ServoDyn passes it, not the generator speed over the gearbox ratio."""

    fusable = False   # the controller is the DISCON library's, called from Python every step

    def __init__(self, case: Case, turbine):
        from pathlib import Path

        from fowt.control.discon import DisconController
        from fowt.control.drivetrain import DrivetrainParameters

        c = case.control
        if not c.discon_library:
            raise InputError("control.discon_library", "", "the path of a DISCON shared library for controller "
                             "'discon' (ROSCO's lib/libdiscon.so, for example)", file=case.file)
        library = case.resolve(c.discon_library)
        if not Path(library).is_file():
            raise InputError("control.discon_library", c.discon_library, "an existing DISCON shared library "
                             f"(looked for {library})", file=case.file)
        infile = case.resolve(c.discon_infile) if c.discon_infile else ""
        if infile and not Path(infile).is_file():
            raise InputError("control.discon_infile", c.discon_infile, f"an existing DISCON input file (looked "
                             f"for {infile})", file=case.file)
        self.controller = DisconController(library, infile, n_blades=turbine.geometry.n_blades,
                                           constants=turbine.controllers.get("baseline"),
                                           generator_efficiency=turbine.drivetrain.generator_efficiency)
        self.params = DrivetrainParameters.from_turbine(turbine)
        self.drive = make_drivetrain(turbine, case.structure.drivetrain, c.rotor_speed, c.azimuth)
        self.torsional = case.structure.drivetrain == "torsional"
        self.wind_speed = float(case.wind.speed)

    def command(self, t, dt, gen_speed, pitch):
        extra = {"rotor_speed": self.drive.rotor_speed} if self.torsional else {}
        cmd = self.controller.step(t, dt, gen_speed, blade_pitch=pitch, gearbox_ratio=self.params.gearbox_ratio,
                                   wind_speed=self.wind_speed, **extra)
        return float(cmd.generator_torque), float(cmd.pitch)


class ElasticBlades:
    """Blades slot: Euler-Bernoulli blade beams advanced together (:class:`fowt.struct.blades.RotorBlades`)."""

    def __init__(self, turbine, rotor: ActuatorRotor, *, n_elements: int, rotor_speed: float, pitch: float,
                 substeps: int = 1):
        from fowt.struct.beam import BladeBeam
        from fowt.struct.blades import RotorBlades

        beam = BladeBeam.from_turbine(turbine, n_elements)
        self.model = RotorBlades(beam, rotor.n_blades, rotor_speed=rotor_speed, pitch=pitch)
        self.radius = turbine.geometry.hub_radius + rotor.sections.span
        self.substeps = int(substeps)
        self.root_oop = np.zeros(rotor.n_blades)
        self.root_ip = np.zeros(rotor.n_blades)
        self.rotor = rotor
        self._kin = None
        self._stepper = self.model.stepper(self.radius)   # radius validated once, one kernel call per step

    @property
    def fusable(self) -> bool:
        """Capability: the fused compiled step (fowt.coupling.fused) advances these blades -- one Newmark step
        per coupling step on the compiled backend, the response at the actuator points (a subclass that
        changes :meth:`advance` sets it False)."""
        return self.substeps == 1 and self.model.backend == "numba" and self._stepper.output_radius is None

    def advance(self, dt, loads: RotorLoads, rotor_speed, pitch, gravity=None):
        h = dt / self.substeps
        for _ in range(self.substeps):
            resp = self._stepper.advance(h, loads.flap, loads.edge, loads.torsion, rotor_speed=rotor_speed,
                                         pitch=pitch, gravity=gravity)
        self.root_oop = resp.root_moment_oop
        self.root_ip = resp.root_moment_ip
        return resp

    def set_static(self, loads: RotorLoads, rotor_speed, pitch) -> tuple[dict, dict]:
        """Start from the static deflection under ``loads`` (centrifugal stiffening at ``rotor_speed``); returns
        (deflections at the actuator points, tip deflections) of that state, rates zero."""
        self.model.set_static(loads.flap, loads.edge, loads.torsion, radius=self.radius, rotor_speed=rotor_speed,
                              pitch=pitch)
        beam = self.model.beam
        u = self.model.u                                        # (n_free, n_blades)
        span = self.radius - beam.hub_radius
        ends = np.array([beam.length])
        deform, tips = {}, {}
        for name in ("flap", "edge", "torsion"):
            deform[name] = (beam.interpolation(span, name) @ u).T
            deform[name + "_rate"] = np.zeros_like(deform[name])
            tips[name] = (beam.interpolation(ends, name) @ u)[0]
        tips = {"tip_flap": tips["flap"], "tip_edge": tips["edge"], "tip_torsion_deg": np.rad2deg(tips["torsion"])}
        return deform, tips

    def set_root_loads(self, loads: RotorLoads, gravity=None) -> None:
        """Root moments of the present (initial) state under ``loads``: the t = 0 output has the blade-root
        loads of the start, not zeros (each step sets them from the beam's response afterwards)."""
        reac = self.model.root_reactions(loads.flap, loads.edge, loads.torsion, radius=self.radius,
                                         gravity=gravity)
        self.root_oop = np.asarray(reac["moment_oop"], dtype=float).copy()
        self.root_ip = np.asarray(reac["moment_ip"], dtype=float).copy()

    def state(self):
        return {"beam": self.model.state(), "root_oop": self.root_oop.copy(), "root_ip": self.root_ip.copy()}

    def load_state(self, s):
        self.model.load_state(s["beam"])
        self.root_oop = np.array(s["root_oop"])
        self.root_ip = np.array(s["root_ip"])


def case_turbine(case: Case):
    """The turbine of ``case``: a preset by name, or an OpenFAST ``.fst`` deck; a relative deck path is taken
    from the case file's directory (as OpenFAST resolves the files a deck names)."""
    from fowt.cases.presets import turbine as get_turbine

    return get_turbine(case.turbine_source)


def build_simulation(case: Case, *, model: str | None = None, timing: bool = False, flow=None,
                     fused: bool = True):
    """Assemble the slots of ``case`` into a :class:`fowt.coupling.loop.Simulation`.

    ``model`` overrides ``case.model``; ``flow`` passes a ready FlowModel (CFD models are built by their own
    modules); ``fused=False`` keeps every step on the per-step path (:mod:`fowt.coupling.fused` is the default
    where it applies). Every part the case asks for is built from its package; a package that fails to import
    raises its ImportError (no part is left out or replaced by a simpler one).
    """
    from fowt.coupling.loop import Simulation

    from fowt.cases.limits import check_case_limits
    from fowt.cases.platform import platform as get_platform

    model = model or case.model
    turbine = case_turbine(case)
    check_case_limits(case, turbine, None if case.platform.name == "fixed" else get_platform(case.platform_source))
    st = case.structure
    if st.tower == "rigid" and (st.tower_top_fa != 0.0 or st.tower_top_ss != 0.0):
        raise InputError("structure.initial_tower_top_fa_m / initial_tower_top_ss_m",
                         f"{st.tower_top_fa:g} / {st.tower_top_ss:g} m", "0 with structure.tower: rigid (a rigid tower "
                         "does not deflect), or structure.tower: flexible", file=case.file)
    if st.blade_inertia and (st.tower == "flexible" or not st.elastic_blades):
        # fowt.coupling.blade_inertia takes the platform's motion as the rotor frame's: the flexible tower's top
        # adds its own acceleration and rotation, not carried yet
        raise InputError("structure.blade_inertia", True, "elastic_blades: true with tower: rigid (the blades' "
                         "inertial loads of the flexible tower's top motion are not modelled yet)", file=case.file)
    if case.structure.tower == "flexible" and model != "engineering":
        raise InputError("structure.tower", "flexible", "model: engineering (the compiled rotor kinematics carry "
                         "the tower's deflection)", file=case.file)
    if model != "engineering" and flow is None:
        flow = _cfd_flow(case, model, turbine)
    # one rule: no factors on the engineering model (its BEM induction already holds tip and hub loss) or where
    # the flow model runs the filtered lifting-line correction, Shen's without
    tip_loss, hub_loss = actuator_tip_loss(case.aero.tip_loss, getattr(flow, "fllc", None) is not None,
                                           induction=model == "engineering", file=case.file)
    rotor = ActuatorRotor(turbine, n_points=case.aero.n_points, rho=case.aero.rho_air,
                          tip_loss=tip_loss, hub_loss=hub_loss, nacelle=case.aero.nacelle,
                          tower=case.aero.tower, wind_direction=case.wind.direction,
                          dynamic_stall=case.aero.dynamic_stall)
    if flow is None:
        from fowt.coupling.engineering import EngineeringFlow

        box = None
        if case.wind.turbulent:
            from fowt.cases.turbulence import box_for_case

            box = box_for_case(case, turbine)
        flow = EngineeringFlow(case.wind, turbine, n_points=case.aero.n_points, rho=case.aero.rho_air, box=box,
                               dynamic_inflow=case.aero.dynamic_inflow, dbemt_tau1=case.aero.dbemt_tau1)
        flow.attach_rotor(rotor._fast)
    control = None
    if case.structure.drivetrain != "rigid" and not case.control.enabled:
        raise InputError("structure.drivetrain", case.structure.drivetrain, "control.enabled: true (with the "
                         "controllers off the rotor speed is prescribed and the drivetrain held; drivetrain: rigid)",
                         file=case.file)
    if case.control.enabled:
        if case.control.controller == "discon":
            control = DisconControl(case, turbine)
        elif case.control.controller not in turbine.controllers:
            known = ", ".join(sorted(turbine.controllers)) or "none"
            raise InputError("control.controller", case.control.controller,
                             f"a controller of turbine '{turbine.name}' (built-in constants: {known}), or 'discon' "
                             "with control.discon_library (and discon_infile), or control.enabled: false",
                             file=case.file)
        else:
            control = BaselineControl(turbine, turbine.controller(case.control.controller),
                                      case.control.rotor_speed, case.control.azimuth,
                                      drivetrain=case.structure.drivetrain)
    blades = None
    if case.structure.elastic_blades:
        blades = ElasticBlades(turbine, rotor, n_elements=case.structure.n_elements,
                               rotor_speed=case.control.rotor_speed, pitch=case.control.pitch,
                               substeps=case.structure.substeps)
    platform = tower = None
    if case.platform.name != "fixed":
        from fowt.coupling.platform_slot import FloatingPlatform

        f = rotor._fast
        pts = None if f is None else f.drag_s[f.n_nacelle:]
        platform = FloatingPlatform(case, turbine, tower_points=pts)
        if platform.tower is not None:
            if f is None:
                raise InputError("structure.tower", "flexible", "the compiled rotor kinematics (FOWT_KERNELS on)",
                                 file=case.file)
            f.tw = platform.tower_vector      # the kinematics read the tower's modal state in place
    elif case.structure.tower == "flexible":
        # a fixed base: the tower's four modes alone (fowt.coupling.flexible_tower.FixedBaseTower)
        from fowt.coupling.flexible_tower import FixedBaseTower

        f = rotor._fast
        if f is None:
            raise InputError("structure.tower", "flexible", "the compiled rotor kinematics (FOWT_KERNELS on)",
                             file=case.file)
        tower = FixedBaseTower(turbine, f.drag_s[f.n_nacelle:])
        f.tw = tower.tower_vector
    return Simulation(case, rotor=rotor, flow=flow, control=control, blades=blades, platform=platform,
                      tower=tower, timing=timing, fused=fused)


def _cfd_flow(case: Case, model: str, turbine):
    if model == "les":
        from fowt.coupling.les import flow_model_for_case

        return flow_model_for_case(case, turbine)
    if model == "external":
        from fowt.coupling.external import flow_model_for_case

        return flow_model_for_case(case, turbine)
    raise InputError("model", model, "engineering, les or external")
