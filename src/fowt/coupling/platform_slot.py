"""Platform slot of the coupled loop: the floating turbine as one 6-DoF rigid body with its hydro loads.

Assembled from the physics packages, which know nothing of each other:

* rigid body (:class:`fowt.struct.rigid.RigidBody6DOF`) of the platform, tower, nacelle, hub and blades
  (:func:`fowt.cases.platform.rigid_components`), gravity through its centre of mass;
* linear hydrostatics about the undisplaced hull (HydroDyn-style, :func:`fowt.hydro.hydrostatics.
  linear_hydrostatic_load`);
* Morison strip loads with relative motion under the incident waves (:class:`fowt.hydro.morison.MorisonHull`),
  the structure's added mass kept on the mass side of the rigid body;
* the platform's additional linear damping and yaw spring (:func:`fowt.hydro.morison.additional_load`);
* the quasi-static mooring system (:class:`fowt.mooring.MooringSystem`, warm-started each step), or with
  ``mooring.model: moordyn`` MoorDyn v2 lines (:class:`fowt.mooring.dynamic.MoorDynSystem`, docs/mooring.md;
  the deck written from the platform's mooring definition by :mod:`fowt.cases.moordyn_deck`);
* with ``hydro.model`` potential or hybrid (:mod:`fowt.hydro.potential`, HydroDyn's WAMIT model): the
  infinite-frequency added mass on the mass side, radiation states (z' = A z + B x', F = -C z, advanced once
  per step with the first-order hold of the velocity), first-order wave excitation at the mean position and
  the WAMIT hydrostatic restoring (buoyancy from the hull mesh); hybrid keeps the strips' viscous drag only,
  potential no strip loads at all;
* waves (:class:`fowt.hydro.waves.Waves`, Airy, Stokes second order or a JONSWAP / Pierson-Moskowitz sum of
  components (:meth:`fowt.cases.case.WaveSpec.build`), with the case's start-up ramp).

Explicit coupling: every load is evaluated once per coupling step at (t_n, pose_n, velocity_n) and held over
the step, which the rigid body integrates with RK4 (``substeps`` sub-steps).

``backend``: "numba" runs a whole step (loads, RK4 sub-steps, the mooring at the new pose) in one compiled
call (:func:`fowt.coupling._platform_kernel.platform_step`, the packages' own kernels composed; same formulas,
tested against this module's numpy path to round-off); "numpy" is that numpy path (the reference); "auto"
(default) is numba when the waves are :class:`fowt.hydro.waves.Waves` and the kernels are on (not
``FOWT_KERNELS=0``, :mod:`fowt._jit`).
"""

from __future__ import annotations

from collections import namedtuple
from pathlib import Path

import numpy as np

from fowt.cases.case import Case
from fowt.hydro._kernel import wave_elevation as _wave_elevation


#: the platform's arrays as one record for the fused coupled step (fowt.coupling._step_kernel): the compiled
#: platform step's packed constants and index and its state vector (fowt.coupling._platform_kernel), the row
#: tail it writes (mooring tensions ...), the sea's components and workspace (fowt.hydro._kernel)
PlatformArrays = namedtuple("PlatformArrays", ("packed", "index", "state", "row_tail", "wave_components",
                                               "wave_work"))


def platform_arrays_off() -> PlatformArrays:
    """The record of a coupled step without a floating platform (placeholders of the kernel's types)."""
    z1 = np.zeros(1)
    return PlatformArrays(z1, np.zeros(5, dtype=np.int64), np.zeros(40), np.zeros(0), np.zeros((1, 1)), z1)


class FloatingPlatform:
    """Platform slot (see the module docstring)."""

    def __init__(self, case: Case, turbine, *, backend: str = "auto", tower_points=None):
        from fowt.cases.platform import platform as get_platform
        from fowt.cases.platform import rigid_components
        from fowt.hydro.hydrostatics import Hull, hydrostatics
        from fowt.hydro.members import strip_model
        from fowt.mooring import MooringSystem
        from fowt.struct.rigid import RigidBody6DOF, combine_mass

        self.definition = p = _with_mooring_file(get_platform(case.platform_source), case)
        # regular (Airy, Stokes 2nd order) or irregular (JONSWAP, PM components) waves of the case file
        self.waves = case.waves.build(g=p.g, rho=p.rho)
        self.mass = combine_mass(rigid_components(turbine, p, case.control.azimuth))
        self.body = RigidBody6DOF(self.mass, g=p.g, pose=case.platform.initial_pose)
        self.hull = Hull.from_platform(p)
        self.hs = hydrostatics(self.hull, p.rho, p.g)
        self.hydro_model = hm = case.hydro.model
        #: potential-flow part (hydro.model potential / hybrid), or None (Morison)
        self.potential = None
        if hm != "morison":
            import dataclasses

            from fowt.hydro.potential import PotentialFlow, potential_data

            head = float(np.degrees(self.waves.heading[0])) if self.waves is not None else 0.0
            data = potential_data(case.hydro, p, resolve=case.resolve, headings_deg=(head,))
            self.potential = PotentialFlow(data, self.waves, case.dt, order=case.hydro.radiation_order,
                                           t_max=case.hydro.radiation_tmax)
            self.hs = dataclasses.replace(self.hs, restoring=np.array(data.restoring, dtype=float))
        self.morison = strip_model(p, self.waves, strip_length=case.platform.strip_length,
                                   inertia=hm == "morison", drag=hm != "potential")
        if hasattr(self.morison, "kinematics_grid"):     # an irregular sea's kinematics (fowt.hydro._kernel)
            self.morison.kinematics_grid = case.waves.kinematics == "grid"
        # the quasi-static lines: the mooring of every step (model quasi_static), and the statics (equilibrium,
        # start-up) in both models
        self.mooring = MooringSystem.from_definition(p.mooring) if p.mooring is not None else None
        self.n_lines = 0 if self.mooring is None else int(p.mooring.n_lines)
        #: MoorDyn lines (case mooring.model: moordyn), created at the pose of the first step
        self.dynamic = _moordyn_system(p.mooring, case) if (case.mooring.dynamic and p.mooring is not None) \
            else None
        self.n_nodes = int(case.mooring.segments) + 1 if self.dynamic is not None else 0
        self._output_nodes = bool(case.mooring.output_nodes) and self.dynamic is not None
        self._md_seated = False   # the compiled step's MoorDyn scratch holds the system's current state
        self.substeps = int(case.platform.substeps)
        #: the flexible tower (structure.tower: flexible; fowt.coupling.flexible_tower): its modes are states of
        #: the compiled step, coupled to the rigid body in one mass matrix; None = the rigid tower
        self.tower = None
        if case.structure.tower == "flexible":
            from fowt._jit import refuse_without_kernels
            from fowt.coupling.flexible_tower import TowerCoupling

            refuse_without_kernels("structure.tower", "flexible", "structure.tower: rigid")
            if backend == "numpy":
                from fowt.errors import InputError

                raise InputError("backend", backend, "the compiled platform step (structure.tower: flexible has no "
                                 "numpy formulation)")
            self.tower = TowerCoupling.build(turbine, np.zeros(0) if tower_points is None else tower_points)
        self._tension = np.zeros(self.n_lines)
        self._mooring_force = np.zeros(6)
        self._solve_mooring()
        self._vel = None
        self._eta_cache = None
        if backend not in ("auto", "numba", "numpy"):
            from fowt.errors import InputError

            raise InputError("backend", backend, "'auto', 'numba' or 'numpy'")
        self._packed = pack_platform_step(self) if backend != "numpy" else None
        if self.tower is not None and self._packed is None:
            from fowt.errors import InputError

            raise InputError("structure.tower", "flexible", "the compiled platform step (incident waves of "
                             "fowt.hydro.waves and MoorDyn's C library when mooring.model is moordyn), or "
                             "structure.tower: rigid")
        if backend == "numba" and self._packed is None:
            from fowt.errors import InputError

            raise InputError("backend", backend, "the compiled kernels (not FOWT_KERNELS=0) and Waves incident "
                             "waves, or backend='numpy'")
        self.backend = "numpy" if self._packed is None else "numba"
        #: capability: the whole platform step runs inside the fused compiled chunk (fowt.coupling.fused). The
        #: quasi-static lines and MoorDyn through its C API (pk.moordyn_step) do; MoorDyn through its Python
        #: package (the numpy backend, or no C library found) does not, and the run takes the per-step path
        self.fusable = self.dynamic is None or self._packed is not None
        self._fused_tail = None

    @property
    def row_tail_width(self) -> int:
        """Values of the output row after the wave elevation: the fairlead tensions, and with MoorDyn the anchor
        tensions and (mooring.output_nodes) the node positions."""
        if self.dynamic is None:
            return self.n_lines
        return 2 * self.n_lines + (3 * self.n_lines * self.n_nodes if self._output_nodes else 0)

    def fused_arrays(self) -> PlatformArrays:
        """This platform's arrays for the fused coupled step (views of the compiled step's own state; the row
        tail's buffer is the fused step's)."""
        _, blob, iv, st, comp, ws = self._packed
        if self._fused_tail is None:
            self._fused_tail = np.zeros(self.row_tail_width)
        return PlatformArrays(blob, iv, st, self._fused_tail, comp, ws)

    def row_tail(self) -> np.ndarray:
        """The output row's tail (:attr:`row_tail_width` values) at the current pose."""
        if self.dynamic is None:
            return self._tension
        self._ensure_dynamic()
        if self._packed is not None and self._md_seated:
            return self._views["tail"].copy()
        d = self.dynamic
        parts = [d.fairlead_tension, d.anchor_tension]
        if self._output_nodes:
            # the compiled step reads them itself after this: one Python read here, no compiled reader
            parts.append(d.node_positions(compiled=self._packed is None).ravel())
        return np.concatenate(parts)

    def _solve_mooring(self) -> None:
        if self.mooring is None:
            return
        if self.dynamic is not None and self.dynamic.initialised:
            return                    # MoorDyn's forces come with its step (_step_dynamic)
        res = self.mooring.solve(self.body.pose)
        self._tension = np.asarray(res.fairlead_tension, dtype=float)
        self._mooring_force = np.asarray(res.force, dtype=float)

    # -- what the loop reads ----------------------------------------------------------------------------------
    @property
    def tower_vector(self) -> np.ndarray | None:
        """The flexible tower's kinematics vector (a view of the compiled step's state: the modal amplitudes
        fa1, fa2, ss1, ss2 and their rates, then the shapes; fowt.alm._kernel TW_* layout), or None (rigid)."""
        return None if self.tower is None else self._views["tw"]

    @property
    def modal_state(self) -> np.ndarray | None:
        """The flexible tower's (q (4), q' (4)) (a view), or None."""
        return None if self.tower is None else self._views["modal"]

    def set_modal_state(self, q, qd=None) -> None:
        """Put the flexible tower's modal amplitudes (fa1, fa2, ss1, ss2) and rates (default 0) in place (the
        start of a free decay, a static deflection)."""
        if self.tower is None:
            from fowt.errors import InputError

            raise InputError("structure.tower", "rigid", "structure.tower: flexible (a tower with modal states)")
        v = self._views["modal"]
        v[:4] = np.asarray(q, dtype=float)
        v[4:] = 0.0 if qd is None else np.asarray(qd, dtype=float)

    def pose(self) -> np.ndarray:
        return self.body.pose

    def velocity(self) -> np.ndarray:
        """(reference-point velocity, angular velocity), earth axes."""
        if self._vel is not None:
            return self._vel.copy()
        if self._packed is not None:   # the compiled step's own formula: a restart continues bit for bit
            self._vel = np.empty(6)
            self._packed[0].earth_velocity(self.body.x, np.empty((3, 3)), self._vel)
            return self._vel.copy()
        return self.body.velocity

    def tensions(self) -> np.ndarray:
        """Fairlead tension of every line (N) at the current pose."""
        if self.dynamic is not None:
            self._ensure_dynamic()
        return self._tension.copy()

    def dynamic_channels(self, out: np.ndarray) -> None:
        """MoorDyn's anchor tensions (n_lines) then (mooring.output_nodes) every line's node positions
        (n_lines x n_nodes x 3), written into ``out`` (the tail of an output row after the fairlead tensions)."""
        out[:] = self.row_tail()[self.n_lines:]

    def _ensure_dynamic(self) -> None:
        """Create MoorDyn at the current pose (its static initial condition) before the first step."""
        d = self.dynamic
        if d.initialised:
            return
        d.initialise(self.body.pose, self.body.time)
        self._tension = d.fairlead_tension.copy()
        self._mooring_force = d.force6.copy()
        self._md_seated = False

    def _step_dynamic(self, t: float, dt: float) -> None:
        d = self.dynamic
        d.step(self.body.pose, t, dt)
        self._tension = d.fairlead_tension.copy()
        if self._packed is not None:
            self._mooring_force[:] = d.force6   # the held force of the next compiled step (its state vector)
        else:
            self._mooring_force = d.force6.copy()

    def wave_elevation(self, t: float) -> float:
        if self.waves is None:
            return 0.0
        q = self.body.x
        if self._packed is not None:
            c = self._eta_cache
            if c is not None and c[0] == t:   # computed by the last step at this pose and time (same function)
                return c[1]
            comp, ws = self._packed[4], self._packed[5]
            return _wave_elevation(comp, ws, float(q[0]), float(q[1]), float(t))
        return float(np.asarray(self.waves.elevation(np.array([q[0]]), np.array([q[1]]), t)).ravel()[0])

    def hydro_load(self, t: float, pose: np.ndarray, velocity: np.ndarray):
        """Gravity + hydrostatics + Morison + additional + mooring 6-vector and the added mass at ``pose``."""
        from fowt.hydro.hydrostatics import linear_hydrostatic_load
        from fowt.hydro.morison import additional_load

        m = self.morison.loads(pose, velocity, t)
        f = (self.body.gravity_load(pose) + linear_hydrostatic_load(self.hs, pose) + m.force
             + additional_load(self.definition, pose, velocity) + self._mooring_force)
        if self.potential is not None:
            return f + self.potential.force(t), m.added_mass + self.potential.added_mass_inf
        return f, m.added_mass

    def static_load(self, pose: np.ndarray) -> np.ndarray:
        """Gravity + hydrostatics + additional stiffness/force + mooring at ``pose`` in still water at rest."""
        from fowt.hydro.hydrostatics import linear_hydrostatic_load
        from fowt.hydro.morison import additional_load

        q = np.asarray(pose, dtype=float)
        f = self.body.gravity_load(q) + linear_hydrostatic_load(self.hs, q) + additional_load(
            self.definition, q, np.zeros(6))
        if self.mooring is not None:
            f = f + self.mooring.force(q)
        return f

    def equilibrium(self, external: np.ndarray, pose: np.ndarray | None = None, *, tol: float = 1e-3,
                    max_iter: int = 30) -> np.ndarray:
        """Static equilibrium pose under a constant ``external`` 6-vector (e.g. the mean aerodynamic load):
        Newton iteration with a central-difference Jacobian of the static loads."""
        from fowt.errors import ConvergenceError

        q = np.zeros(6) if pose is None else np.array(pose, dtype=float)
        ext = np.asarray(external, dtype=float)
        steps = np.array([1e-2, 1e-2, 1e-2, 1e-5, 1e-5, 1e-5])
        scale = np.array([1.0, 1.0, 1.0, 100.0, 100.0, 100.0])
        q, _, ok = static_equilibrium(lambda x: self.static_load(x) + ext, q, steps,
                                      lambda f: np.abs(f / scale).max() < tol * 1e3, max_iter)
        if ok:
            return q
        raise ConvergenceError(f"platform static equilibrium under the mean aerodynamic load not found "
                               f"(residual {np.round(self.static_load(q) + ext, 1)})")

    def set_pose(self, pose: np.ndarray) -> None:
        """Put the body at ``pose`` at rest (start-up)."""
        self.body.x[:] = 0.0
        self.body.x[:6] = np.asarray(pose, dtype=float)
        self._vel = None
        self._eta_cache = None
        if self.dynamic is not None:
            self.dynamic.close()      # re-created at this pose on the first step
        if self.potential is not None:
            self.potential.z[:] = 0.0
        self._solve_mooring()

    # -- stepping ---------------------------------------------------------------------------------------------
    def advance(self, dt: float, t: float, aero_load: np.ndarray) -> None:
        """Advance t -> t + dt under the aerodynamic load (6-vector about the reference point, earth axes) and the
        hydro, gravity and mooring loads, all held over the step."""
        if self.potential is not None and abs(dt - self.potential.dt) > 1e-12 * self.potential.dt:
            from fowt.errors import InputError

            raise InputError("dt", dt, f"the step the radiation states were discretised at, "
                             f"{self.potential.dt} s (the case's dt_s)")
        if self.dynamic is not None:
            self._ensure_dynamic()
        if self._packed is not None:
            self._advance_compiled(dt, t, aero_load)
        else:
            v0 = self.body.velocity
            f, added = self.hydro_load(t, self.body.pose, v0)
            load = f + np.asarray(aero_load, dtype=float)
            h = dt / self.substeps
            for _ in range(self.substeps):
                self.body.advance(h, load, added_mass=added)
            if self.potential is not None:
                self.potential.advance(v0, self.body.velocity)
            self._solve_mooring()
        if self.dynamic is not None and self._packed is None:
            self._step_dynamic(t, dt)     # the numpy backend: MoorDyn through its Python package

    def _advance_compiled(self, dt: float, t: float, aero_load) -> None:
        pk, blob, iv, st, _, _ = self._packed
        if not dt > 0:
            from fowt.errors import InputError

            raise InputError("dt", dt, "> 0 (s)")
        self._seat_compiled()
        aero = aero_load if type(aero_load) is np.ndarray else np.asarray(aero_load, dtype=float)
        pk.platform_step(blob, iv, st, aero, float(t), float(dt))
        self._after_compiled_step(t, dt)

    def _seat_compiled(self) -> None:
        """Make the slot's arrays views into the compiled step's state vector (again): re-seat any that was
        rebound (RigidBody6DOF.load_state, set_spin, the Python mooring solve), cold-start the mooring."""
        pk, blob, iv, st, _, _ = self._packed
        b = self.body
        m = int(iv[pk.I_M])
        v = self._views
        if b.x is not v["x"]:
            v["x"][:] = b.x
            b.x = v["x"]
        if b.spin_momentum is not v["spin"]:
            v["spin"][:] = b.spin_momentum
            b.spin_momentum = v["spin"]
        if self._mooring_force is not v["mf"]:
            v["mf"][:] = self._mooring_force
            self._mooring_force = v["mf"]
        if self.potential is not None and self.potential.z is not v["rad"]:
            v["rad"][:] = self.potential.z
            self.potential.z = v["rad"]
        st[pk.S_TIME] = b.time
        if self.dynamic is not None and not self._md_seated:
            seat_moordyn(self)
        if m:
            mo = self.mooring
            if mo._guess is None:
                mo.solve(b.pose)          # cold start in Python, then warm in the kernel
            g = mo._guess
            if g[0] is not v["H"] or g[1] is not v["V"]:
                v["H"][:], v["V"][:] = g
                mo._guess = (v["H"], v["V"])

    def _after_compiled_step(self, t: float, dt: float) -> None:
        """The slot's part after a compiled step: raise on a failed step, take the time, velocity, wave
        elevation and tensions, or solve the mooring in Python (fallback statuses)."""
        pk, blob, iv, st, _, _ = self._packed
        b = self.body
        m = int(iv[pk.I_M])
        v = self._views
        status = int(st[pk.S_STATUS])
        if status == pk.SINGULAR or status == pk.DIVERGED:
            from fowt.errors import DivergenceError

            if status == pk.SINGULAR:
                raise DivergenceError(f"Euler-angle singularity (pitch near +-90 deg) in the platform step at "
                                      f"t = {st[pk.S_TIME]:.4f} s")
            raise DivergenceError(f"rigid body diverged at t = {st[pk.S_TIME] + dt / self.substeps:.4f} s "
                                  f"(pose {st[pk.S_FAIL:pk.S_FAIL + 6]})")
        if status == pk.MOORDYN_FAILED:
            from fowt.errors import ConvergenceError

            raise ConvergenceError(f"MoorDyn failed in the step from t = {t:.4f} s (non-finite node states); a "
                                   "smaller mooring.dt_s (MoorDyn time step) or more segments may help")
        b.time = float(st[pk.S_TIME])
        self._vel = v["vel"]
        self._eta_cache = (float(t) + float(dt), float(st[pk.S_ETA]))
        if status == pk.OK and self.dynamic is not None:
            self._tension = v["tension"]
            self.dynamic.adopt(v["x0"], v["force"], v["anchor"], b.time, v["mf"])
        elif status == pk.OK:
            if m:
                self._tension = v["tension"]
            else:
                self._solve_mooring()
        elif status == pk.OVERSTRETCH:
            self.mooring.check_stretch(b.pose)   # raises ConvergenceError naming the line and the pose
            self._solve_mooring()
        else:                                     # the compiled Newton failed: solve in Python (cold retry inside)
            self._solve_mooring()

    def state(self) -> dict:
        s = {"body": self.body.state(), "tension": self._tension.copy(), "mooring_force": self._mooring_force.copy()}
        if self.mooring is not None:
            s["mooring"] = self.mooring.state()
        if self.dynamic is not None and self.dynamic.initialised:
            s["moordyn"] = self.dynamic.state()
        if self.potential is not None:
            s["radiation"] = self.potential.z.copy()
        if self.tower is not None:
            s["tower_modes"] = self._views["modal"].copy()
        return s

    def load_state(self, s: dict) -> None:
        self.body.load_state(s["body"])
        self._vel = None
        self._eta_cache = None
        self._tension = np.array(s["tension"], dtype=float)
        self._mooring_force = np.array(s["mooring_force"], dtype=float)
        if self.mooring is not None:
            self.mooring.load_state(s["mooring"])
        if self.dynamic is not None:
            if "moordyn" in s:
                self.dynamic.load_state(s["moordyn"], self.body.pose)
            else:
                self.dynamic.close()
            self._md_seated = False

        if self.potential is not None:
            self.potential.z[:] = np.asarray(s["radiation"], dtype=float)
        if self.tower is not None:
            if "tower_modes" not in s:
                from fowt.errors import InputError

                raise InputError("checkpoint", "no flexible-tower state", "a checkpoint of a run with "
                                 "structure.tower: flexible")
            self._views["modal"][:] = np.asarray(s["tower_modes"], dtype=float)

def _with_mooring_file(p, case: Case):
    """The platform preset with the lines of ``case.mooring.moordyn_file`` (a user's MoorDyn input), if any."""
    if not case.mooring.moordyn_file:
        return p
    import dataclasses

    from fowt.cases.moordyn_deck import read_moordyn_input

    return dataclasses.replace(p, mooring=read_moordyn_input(case.resolve(case.mooring.moordyn_file)))


def _moordyn_system(defn, case: Case):
    """MoorDyn lines of ``defn``: the MoorDyn input written from it (fowt.cases.moordyn_deck) in a private
    temporary directory that goes with the object."""
    import shutil
    import tempfile
    import weakref

    from fowt.cases.moordyn_deck import write_moordyn_input
    from fowt.mooring.dynamic import RUNTIME_OPTIONS, MoorDynSystem

    work = Path(tempfile.mkdtemp(prefix="fowt-moordyn-"))
    deck = write_moordyn_input(defn, work / "mooring.dat", dt=case.mooring.dt, n_segments=case.mooring.segments,
                               options=RUNTIME_OPTIONS, title=f"case {case.name}")
    sys_ = MoorDynSystem(deck, defn.fairleads, log=work / "moordyn.log")
    weakref.finalize(sys_, shutil.rmtree, str(work), True)
    return sys_


def static_equilibrium(residual, q0: np.ndarray, steps: np.ndarray, converged, max_iter: int = 30):
    """Newton iteration on a 6-DoF static residual (load 6-vector) with a central-difference Jacobian of
    per-DoF steps ``steps``; stops when ``converged(residual)``. Returns (pose, last residual, converged).
    The external load is constant, so the Jacobian of ``residual`` is that of the static loads."""
    q = np.array(q0, dtype=float)
    f = np.full(6, np.nan)
    for _ in range(max_iter):
        f = residual(q)
        if converged(f):
            return q, f, True
        J = np.empty((6, 6))
        for j in range(6):  # 6 columns of a 6 x 6 Jacobian: not a hot path
            dq = np.zeros(6)
            dq[j] = steps[j]
            J[:, j] = (residual(q + dq) - residual(q - dq)) / (2 * steps[j])
        q = q - np.linalg.solve(J, f)
    return q, f, False


def pack_platform_step(platform: "FloatingPlatform"):
    """(kernel module, blob, iv, state vector, sea components, sea workspace) of the platform's compiled step
    (fowt.coupling._platform_kernel; it sets the platform's views of the state vector), or None when it does not
    apply (``FOWT_KERNELS=0``, other wave objects: :meth:`fowt.hydro.morison.MorisonHull.compiled_arrays` is
    None)."""
    from fowt.coupling import _platform_kernel as pk

    hyd = platform.morison.compiled_arrays()
    if hyd is None:
        return None
    d = platform.definition
    b = platform.body
    mats = np.stack([b.mass_matrix + b.added_mass_body, platform.hs.restoring,
                     np.asarray(d.additional_stiffness, float), np.asarray(d.additional_damping, float)])
    F0 = np.array([0.0, 0.0, platform.hs.buoyancy, platform.hs.buoyancy * platform.hs.centre_of_buoyancy[1],
                   -platform.hs.buoyancy * platform.hs.centre_of_buoyancy[0], 0.0])
    vecs = np.stack([F0, np.asarray(d.additional_force, float)])
    mo = platform.mooring
    if mo is not None and mo._compiled() and platform.dynamic is None:
        p = mo.props
        moor = (mo.fairleads_body, mo.anchors, p.L, p.w, p.EA, p.cb, int(mo.n_segments), float(mo.tol),
                float(mo.max_strain))
    else:
        z = np.zeros(0)
        moor = (np.zeros((0, 3)), np.zeros((0, 3)), z, z, z, z, 1, 1e-9, 1.0)
    md = None
    K = platform.row_tail_width
    if platform.dynamic is not None:
        from fowt.mooring.dynamic import c_functions

        if c_functions() is None:   # MoorDyn's C library not found: MoorDyn from Python, numpy platform step
            return None
        n = platform.n_lines
        # outputs where the fused kernel reads the row tail (st[S_LINES + 2 K:], K = the row-tail width),
        # then the scratch of pk.moordyn_step
        md = (platform.definition.mooring.fairleads, platform.n_nodes if platform._output_nodes else 0,
              pk.S_LINES + 2 * K, pk.S_LINES + 3 * K)
    pot = None if platform.potential is None else platform.potential.packed()
    nr = 0 if platform.potential is None else platform.potential.z.size
    o_rad = pk.S_LINES + 3 * K + (12 * platform.n_lines + 5 if md is not None else 0)   # after the mooring's
    o_tw = o_rad + nr        # the flexible tower's kinematics vector (its modal state) after the radiation's
    tw = None if platform.tower is None else platform.tower.tw_vector()
    blob, iv = pk.pack(*hyd, mats, vecs, b.mass, b.g, b.cm, b.inertia_o, *moor, platform.substeps, pot=pot,
                       moordyn=md, rad_offset=o_rad, tower=None if tw is None else (platform.tower.block, o_tw))
    m = moor[2].size
    st = np.zeros(o_tw + (0 if tw is None else tw.size))
    o = pk.S_LINES
    platform._views = {"x": st[pk.S_X:pk.S_X + 12], "spin": st[pk.S_SPIN:pk.S_SPIN + 3], "mf": st[pk.S_MF:pk.S_MF + 6],
                   "vel": st[pk.S_VEL:pk.S_VEL + 6], "H": st[o:o + m], "V": st[o + m:o + 2 * m],
                   "tension": st[o + 2 * m:o + 3 * m], "rad": st[o_rad:o_rad + nr]}
    if md is not None:
        n, out, scr = platform.n_lines, md[2], md[3]
        platform._views.update(tension=st[out:out + n], anchor=st[out + n:out + 2 * n], tail=st[out:out + K],
                           nodes=st[out + 2 * n:out + K], x0=st[scr:scr + 3 * n],
                           force=st[scr + 9 * n:scr + 12 * n])
    if tw is not None:
        from fowt.alm._kernel import TW_Q

        st[o_tw:] = tw
        platform._views["tw"] = st[o_tw:]
        platform._views["modal"] = st[o_tw + TW_Q:o_tw + TW_Q + 8]
    if platform.potential is not None:       # the radiation state lives in the compiled step's state vector
        platform._views["rad"][:] = platform.potential.z
        platform.potential.z = platform._views["rad"]
    return pk, blob, iv, st, hyd[0], hyd[1]


def seat_moordyn(platform: "FloatingPlatform") -> None:
    """Put the platform's MoorDyn system's addresses and current state (fairleads, forces, outputs) into the compiled
    step's iv and scratch (after it was created, re-created or restored)."""
    pk, blob, iv, st, _, _ = platform._packed
    from fowt.mooring.dynamic import c_functions

    d = platform.dynamic
    v = platform._views
    system, lines = d.pointers()
    iv[pk.I_MD_STEP], iv[pk.I_MD_POS], iv[pk.I_MD_TEN] = c_functions()
    iv[pk.I_MD_SYS] = system
    iv[pk.I_MD_LINES:pk.I_MD_LINES + platform.n_lines] = lines
    v["x0"][:] = d._x
    v["force"][:] = d.fairlead_force.ravel()
    v["tail"][:] = platform.row_tail()
    platform._md_seated = True
