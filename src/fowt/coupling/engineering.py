"""Engineering flow model: steady sheared wind, BEM induction at the actuator points, optional tower shadow.

No CFD: the flow velocity at a point is the free wind plus the rotor's induced velocity plus the tower's
potential-flow disturbance.

* Free wind, power law u(z) = u0 (z / z_ref)^alpha along the wind direction (IEC 61400-1 normal wind profile;
  alpha = 0 gives uniform inflow); zero below still water.
* Induction from the steady BEM rotor (:func:`fowt.alm.bem.bem_rotor`) solved for the rotor-relative normal
  wind (free wind at the hub minus the hub velocity along the shaft), the current rotor speed and pitch, on the
  actuator-line blade sections. At a point at radius r from the shaft axis and axial distance x from the rotor
  plane the induced velocity is ``-a(r) U_n g(x) e_shaft - a'(r) Omega r g(x) e_theta`` with
  g(x) = 1 + x / sqrt(x^2 + R^2), the axial decay of a vortex-cylinder (actuator-disc) wake on its axis
  (g = 0 far upstream, 1 in the rotor plane, 2 far downstream), and zero outside the wake radius R; away
  from the actuator points (the monitor point, tower points) a is the annulus average a F (Prandtl's F) over
  the disc and the swirl is only
  downstream. At the actuator points
  plane (at the actuator points the loop names in :meth:`observe`) g = 1 and this is exactly the BEM
  velocity triangle, so actuator-line forces computed without a further tip-loss
  factor reproduce the BEM loads (the BEM induction already holds Prandtl's tip and hub losses). The BEM is
  re-solved every ``induction_update`` seconds and, optionally, lagged with a first-order filter of time
  constant ``induction_time_constant`` (a single-time-constant dynamic-inflow model in the spirit of
  Oye/DBEMT); 0 gives the quasi-steady BEM of AeroDyn's default. ``dynamic_inflow="oye"`` (case key
  ``aero.dynamic_inflow``) replaces that lag by Oye's two-filter dynamic-inflow model
  (:mod:`fowt.alm.dynamic_inflow`, AeroDyn DBEMT_Mod 1/2), its tau1 from the disc-averaged induction and the
  rotor-normal wind of the last solve.
* Tower shadow: potential flow about a cylinder of the local tower diameter, along the instantaneous tower axis
  (Bak et al. 2001 / AeroDyn TwrPotent): u = U (1 - (D/2)^2 (x^2 - y^2) / (x^2 + y^2)^2),
  v = -U (D/2)^2 2 x y / (x^2 + y^2)^2 in the tower's section plane.

The loop tells the model where the rotor and the tower are with :meth:`EngineeringFlow.observe` before it
samples; :meth:`spread` is a no-op (there is no flow field to receive the forces) and :meth:`advance` moves the
clock and the induction filter on.
"""

from __future__ import annotations

import math
import warnings
from collections import namedtuple
from dataclasses import dataclass

import numpy as np

from fowt.cases.case import WindSpec
from fowt.cases.turbine import Turbine
from fowt.errors import InputError
from fowt.geometry import cross

#: monitor point distance upstream of the hub (m)
MONITOR_UPSTREAM = 10.0


@dataclass(frozen=True)
class RotorObservation:
    """Where the rotor and tower are, as the flow model needs them (earth frame, SI).

    hub: rotor apex (3,); shaft: unit vector along the shaft, downwind (3,); hub_velocity (3,);
    rotor_speed (rad/s); pitch (rad); tower_base, tower_top: points on the tower axis (3,);
    torsion: elastic section twist per blade point (n_points,) or None; blade_points: the
    actuator velocity points (N, 3) the loop will sample (they get the BEM velocity triangle exactly);
    kinematics: the step's :class:`fowt.alm.line.Kinematics` of all actuator points (positions, full point
    velocities, blade frames and axes: what the CFD flow models' lifting-line correction and line kernel use),
    or None."""

    hub: np.ndarray
    shaft: np.ndarray
    hub_velocity: np.ndarray
    rotor_speed: float
    pitch: float
    tower_base: np.ndarray
    tower_top: np.ndarray
    torsion: np.ndarray | None = None
    blade_points: np.ndarray | None = None
    kinematics: object | None = None


#: the engineering inflow's arrays as one record for the fused coupled step (:func:`fowt.coupling._step_kernel.
#: advance_steps`; built by :meth:`EngineeringFlow.fused_arrays`): the wind vector (W_*) and turbulent box, the
#: tower shadow switch and the tower's stations and diameters, the tip radius and rotation sign, the BEM annuli
#: (radius, induction a and a', tip factor, the targets of the induction lag, weights r dr and their sum), the
#: BEM re-solve's sections, polar table, scan workspaces and cache (fowt.alm.compiled.bem_induction), Oye's
#: dynamic-inflow state and parameters (fowt.alm.dynamic_inflow) and the per-element BEM's (fowt.alm.element_bem;
#: element_params[0] = 0: off)
InflowArrays = namedtuple("InflowArrays", (
    "wind", "box", "shadow", "tower_z", "tower_d", "tip_radius", "rotation_sign", "radius", "a", "ap",
    "tip_factor", "a_target", "ap_target", "section_weights", "weight_sum", "bem_section_const", "bem_twist",
    "bem_airfoil", "bem_radius", "bem_grid", "bem_bucket", "bem_bconst", "bem_polars", "bem_scan",
    "bem_best_scan", "bem_out", "bem_twist_work", "bem_vy_work", "bem_cache", "dbemt_state", "dbemt_params",
    "element_params", "element_diag", "element_twist", "element_lambda"))


class EngineeringFlow:
    """Engineering inflow (see the module docstring); implements :class:`fowt.coupling.flowmodel.FlowModel`.

    compiled: sample, induction lag and BEM re-solve through the numba kernels of :mod:`fowt.alm._kernel`
    (default unless ``FOWT_KERNELS=0``; the same formulas as the numpy methods below, which stay the reference).
    A subclass that overrides :meth:`free_wind` keeps its profile: the kernels then add shadow and induction
    to it. ``last_bem`` (the last :class:`fowt.alm.bem.BEMResult`) is only kept on the numpy path.
    """

    #: default of the ``compiled`` argument
    compiled: bool = True

    def __init__(self, wind: WindSpec, turbine: Turbine, *, n_points: int = 50, rho: float | None = None,
                 shadow: bool | None = None, induction: str | None = None, compiled: bool | None = None,
                 box=None, dynamic_inflow: str = "none", dbemt_tau1: float = 0.0):
        self.wind = wind
        if wind.turbulent and box is None:
            raise InputError("wind.kind", "turbulent", "a wind box (fowt.cases.turbulence.box_for_case builds it "
                             "from the case)")
        #: the turbulent wind box (:class:`fowt.wind.box.WindBox`) or None (power law / uniform)
        self.box = box if wind.turbulent else None
        self._box_checked = False
        self.turbine = turbine
        self.n_points = int(n_points)
        self.rho = turbine.rho_air if rho is None else float(rho)
        self.shadow = wind.tower_shadow if shadow is None else bool(shadow)
        self.induction = wind.induction if induction is None else induction
        if self.induction not in ("bem", "element", "none"):
            raise InputError("wind.induction", self.induction, "'bem', 'element' or 'none'")
        #: per-element BEM induction at the blade points (fowt.alm.element_bem), the axisymmetric BEM elsewhere
        self.element = self.induction == "element"
        if self.element:
            self.induction = "bem"
            if wind.turbulent:
                raise InputError("wind.induction", "element", "power-law or steady wind (the per-element BEM "
                                 "with a turbulent box is not implemented yet)")
        self.skewed_wake = bool(getattr(wind, "skewed_wake", False))
        if self.skewed_wake and not self.element:
            raise InputError("wind.skewed_wake", True, "wind.induction: element (the skewed-wake correction "
                             "redistributes the per-element induction)")
        self._element_ws = None
        self.direction = np.array([np.cos(wind.direction), np.sin(wind.direction), 0.0])
        self.tip_radius = turbine.geometry.tip_radius
        self.time = 0.0
        self._obs: RotorObservation | None = None
        # induction state: a, a' on the BEM sections, the time of the last solve
        if self.induction == "bem" or self.box is not None:
            # (a turbulent box: the sections' annulus weights r dr average it over the blade points)
            from fowt.alm.blade import blade_sections

            sec = blade_sections(turbine, self.n_points)
            self._r = np.asarray(sec.radius, dtype=float)
            self._dr = np.asarray(sec.dr, dtype=float)
        else:
            self._r = self._dr = np.zeros(1)
        self.a = np.zeros(self._r.size)
        self.ap = np.zeros(self._r.size)
        self._a_target = np.zeros(self._r.size)
        self._ap_target = np.zeros(self._r.size)
        self._F = np.ones(self._r.size)
        self._next_solve = 0.0
        self._initialised = False
        self.last_bem = None
        # Oye's dynamic inflow (fowt.alm.dynamic_inflow) in place of the single lag
        from fowt.alm import dynamic_inflow as _di

        if dynamic_inflow not in ("none", "oye"):
            raise InputError("aero.dynamic_inflow", dynamic_inflow, "'none' or 'oye'")
        self.dynamic_inflow = dynamic_inflow == "oye" and self.induction == "bem"
        if dynamic_inflow == "oye" and self.element:
            raise InputError("aero.dynamic_inflow", "oye", "wind.induction: bem (the filters act on the "
                             "axisymmetric BEM induction; per element they are not implemented)")
        if dynamic_inflow == "oye" and self.induction != "bem":
            raise InputError("aero.dynamic_inflow", "oye", "wind.induction: bem (the filters act on the BEM "
                             "induction)")
        self._di = _di
        if self.dynamic_inflow:
            self._db, self._dbp = _di.pack(self._r.size, turbine.geometry.tip_radius, tau1=dbemt_tau1)
        else:
            self._db, self._dbp = _di.off(self._r.size)
        tower = turbine.tower
        self._tower_z = np.asarray(tower.elevation, dtype=float) - tower.elevation[0]
        self._tower_d = np.asarray(tower.diameter, dtype=float)
        self._un = 0.0
        self._fast = False
        if self.compiled if compiled is None else compiled:
            from fowt.alm import compiled as fast

            self._fast = fast.AVAILABLE
        if self._fast:
            _setup_compiled(self, wind, turbine)

    @property
    def fusable(self) -> bool:
        """Capability: the fused compiled step (fowt.coupling.fused) can run this flow -- the compiled kernels
        with the flow's own wind (a subclass that redefines :meth:`free_wind` samples it in Python)."""
        return bool(self._fast) and self._own_wind

    def fused_arrays(self) -> InflowArrays:
        """This flow's arrays for the fused coupled step (views of its own state and workspaces; the BEM
        re-solve's are built on the first call)."""
        bem = getattr(self, "_fused_bem", None)
        if bem is None:
            bem = self._fused_bem = _bem_resolve_arrays(self)
        if self._element_ws is not None:
            _, par, diag, tw, lam = self._element_ws[:5]
            element = (par, diag, tw, lam)
        else:
            from fowt.alm import element_bem

            element = element_bem.off()
        return InflowArrays(self._wind_vec, self._box_arr, self._shadow_i, self._tower_z, self._tower_d, self._tip_f,
                            float(self.rotation_sign), self._r, self.a, self.ap, self._F, self._a_target,
                            self._ap_target, self._w_sec, self._w_sum, *bem, self._db, self._dbp, *element)

    # -- the free wind ---------------------------------------------------------------------------------------
    def free_wind(self, points: np.ndarray) -> np.ndarray:
        """Power-law wind (N, 3) at ``points`` (N, 3), zero at and below still water; or the turbulent box's
        (:meth:`fowt.wind.box.WindBox.velocity` at the flow's time)."""
        if self.box is not None:
            p = np.asarray(points, dtype=float)
            return self.box.velocity(p.reshape(-1, 3), self.time, self.wind.direction).reshape(p.shape)
        z = np.maximum(np.asarray(points, dtype=float)[..., 2], 0.0)
        w = self.wind
        speed = w.speed * (z / w.reference_height) ** w.shear_exponent if w.shear_exponent else \
            np.full(z.shape, w.speed)
        return speed[..., None] * self.direction

    def reference_wind(self, point: np.ndarray) -> np.ndarray:
        """Undisturbed wind (3,) at ``point`` (the hub): what Cp and Ct refer to, less the hub's own velocity.
        A turbulent box: its disc average over the actuator blade points (each weighted by its annulus r dr)
        at the flow's time, or the box at ``point`` before the rotor is observed."""
        if self.box is not None:
            return self.rotor_average_wind(point)
        if self._fast and self._own_wind:
            return self._free_speed(float(point[2])) * self.direction
        return self.free_wind(np.asarray(point, dtype=float)[None, :])[0]

    def rotor_average_wind(self, hub=None) -> np.ndarray:
        """The turbulent box's free wind (3,) averaged over the observed blade points with weights r dr (the
        wind the BEM induction and the reference speed refer to); at ``hub`` (or the observed hub) when no
        blade points are known."""
        obs = self._obs
        bp = obs.blade_points if obs is not None and obs.blade_points is not None else np.zeros((0, 3))
        h = np.asarray(hub if hub is not None else (obs.hub if obs is not None else
                                                      [0.0, 0.0, self.wind.reference_height]), dtype=float)
        if self._fast:
            return np.array(self._kernels.K.box_rotor_average(self._box_arr, self._wind_vec, self.time,
                                                              np.ascontiguousarray(bp, dtype=float), self._w_sec,
                                                              h))
        if bp.shape[0] == 0:
            return self.box.velocity(h[None, :], self.time, self.wind.direction)[0]
        w = (self._r * self._dr)[np.arange(bp.shape[0]) % self._r.size]
        return w @ self.box.velocity(bp, self.time, self.wind.direction) / w.sum()

    def _free_speed(self, z: float) -> float:
        """The power-law speed at height z (scalar form of :meth:`free_wind`)."""
        w = self.wind
        z = max(z, 0.0)
        return w.speed * (z / w.reference_height) ** w.shear_exponent if w.shear_exponent else float(w.speed)

    # -- rotor coupling --------------------------------------------------------------------------------------
    def observe(self, obs: RotorObservation) -> None:
        """Where the rotor is now; re-solves the BEM induction when it is due."""
        self._obs = obs
        if self.induction == "none":
            return
        # at t = 0 (the static start-up passes and the first step) every observation re-solves without lag
        start = self.time == 0.0
        if not self._initialised or start or self.time >= self._next_solve - 1e-9:
            self._solve_bem(obs)
            if not self._initialised or start or (self.wind.induction_time_constant == 0.0 and
                                                  not self.dynamic_inflow):
                self.a[:] = self._a_target
                self.ap[:] = self._ap_target
                self._initialised = True
                if self.dynamic_inflow:
                    self._di_reset()
            self._next_solve = self.time + self.wind.induction_update

    def _normal_wind(self, obs: RotorObservation) -> float:
        if self.box is not None:
            u = self.rotor_average_wind(obs.hub)
            v, e = obs.hub_velocity, obs.shaft
            return float(((u[0] - v[0]) * e[0] + (u[1] - v[1]) * e[1]) + (u[2] - v[2]) * e[2])
        if self._fast and self._own_wind:
            s = self._free_speed(float(obs.hub[2]))
            d, v, e = self.direction, obs.hub_velocity, obs.shaft
            return float((s * d[0] - v[0]) * e[0] + (s * d[1] - v[1]) * e[1] + (s * d[2] - v[2]) * e[2])
        u = self.free_wind(obs.hub[None, :])[0] - obs.hub_velocity
        return float(u @ obs.shaft)

    def _solve_bem(self, obs: RotorObservation) -> None:
        from fowt.alm.bem import BEMConvergenceWarning, bem_rotor

        un = self._normal_wind(obs)
        self._dbp[self._di.P_U0] = un
        if un <= 0.1 or obs.rotor_speed <= 1e-3:
            self._a_target[:] = 0.0
            self._ap_target[:] = 0.0
            return
        if self._fast:
            g = self.turbine.geometry
            out = self._kernels.bem_induction(
                self._sections, self._table, g.n_blades, g.tip_radius, g.hub_radius,
                un / np.cos(g.shaft_tilt), obs.rotor_speed, float(np.clip(obs.pitch, -1.5, 1.5)),
                shaft_tilt=g.shaft_tilt, precone=g.precone, twist_offset=obs.torsion, sc=self._bem_sc,
                out=self._bem_out, cache=self._bem_cache)
            self._a_target[:] = out[0]
            self._ap_target[:] = out[1]
            self._F[:] = out[2]
            return
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", BEMConvergenceWarning)
            # bem_rotor takes the wind V and resolves V cos(tilt) normal to the rotor itself
            res = bem_rotor(self.turbine, un / np.cos(self.turbine.geometry.shaft_tilt), obs.rotor_speed, float(np.clip(obs.pitch, -1.5, 1.5)),
                            n_sections=self.n_points, rho=self.rho, twist_offset=obs.torsion)
        self.last_bem = res
        a = np.nan_to_num(np.asarray(res.a, dtype=float))
        ap = np.nan_to_num(np.asarray(res.ap, dtype=float))
        self._a_target[:] = a
        self._ap_target[:] = ap
        self._F[:] = np.nan_to_num(np.asarray(res.tip_loss, dtype=float), nan=1.0)

    # -- FlowModel -------------------------------------------------------------------------------------------
    def sample(self, points: np.ndarray) -> np.ndarray:
        if self.box is not None and not self._box_checked and self._obs is not None:
            self._check_box(points)
        if self._fast:
            return self._sample_compiled(points)
        p = np.asarray(points, dtype=float)
        u = self.free_wind(p)
        obs = self._obs
        if obs is None:
            return u
        if self.shadow:
            u = u + tower_shadow_potential(self, p, u, obs)
        if self.induction == "bem" and self._initialised:
            u = u + bem_induced_velocity(self, p, obs)
        return u

    def _check_box(self, points) -> None:
        """The first sample with the rotor observed: every point must lie inside the box's y-z grid
        (:func:`fowt.wind.box.check_points_inside` names the one that falls out and by how much)."""
        from fowt.wind.box import check_points_inside

        p = np.asarray(points, dtype=float).reshape(-1, 3)
        bp = self._obs.blade_points
        nb = 0 if bp is None else bp.shape[0]
        named = {}
        n = max(self.n_points, 1)
        for j in range(nb):
            named[f"blade {j // n + 1} actuator point {j % n + 1}"] = p[j:j + 1]
        named["nacelle/tower actuator points"] = p[nb:-1]
        named["monitor point"] = p[-1:]
        check_points_inside(self.box, named, self.wind.direction)
        self._box_checked = True

    def attach_rotor(self, compiled_line) -> None:
        """The rotor's compiled workspace (:class:`fowt.alm.compiled.CompiledLine`: point positions, velocities
        and blade frames of the current step) for the per-element induction (``wind.induction: element``)."""
        if not self.element:
            return
        if not self._fast or compiled_line is None:
            raise InputError("wind.induction", "element", "the compiled rotor and flow (numba installed)")
        from fowt.alm import compiled as ac
        from fowt.alm import element_bem as EB

        f = compiled_line
        n = self._r.size
        par, diag, tw, lam = EB.pack(self.turbine, n, f.n_blade_points, self.skewed_wake)
        tb = ac.PolarTable.of(self._table)
        self._element_ws = (f, par, diag, tw, lam, np.ascontiguousarray(self._sections.twist, dtype=float),
                            np.ascontiguousarray(self._sections.airfoil, dtype=np.int64), tb, np.zeros((5, n)))
        self._element = EB

    def _sample_compiled(self, points) -> np.ndarray:
        p = np.asarray(points, dtype=float)
        if p.ndim != 2 or p.shape[1] != 3:
            raise InputError("points", f"array of shape {p.shape}", "(M, 3) points (m)")
        if self.element and self._obs is not None and self._initialised:
            if not self._own_wind:
                raise InputError("wind.induction", "element", "the engineering model's own power-law wind (a "
                                 "subclass's free_wind is not sampled by the per-element kernel)")
            if self._element_ws is None:
                raise InputError("wind.induction", "element", "a flow attached to the rotor's workspace "
                                 "(EngineeringFlow.attach_rotor; build_simulation does it)")
            from fowt.alm import compiled as ac

            f, par, diag, tw, lam, twist, airfoil, tb, out = self._element_ws
            obs = self._obs
            u = np.empty(p.shape)
            self._element.element_sample(
                p, u, self._wind_vec, self._box_arr, self.time, self._shadow_i, obs.tower_base, obs.tower_top,
                self._tower_z, self._tower_d, obs.hub, obs.shaft, obs.hub_velocity, math.nan, obs.rotor_speed,
                self._tip_f, float(self.rotation_sign), self._r, self.a, self.ap, self._F, self._w_sec,
                self._w_sum, f.n_blade_points, f.pts, f.bv, f.bs, f.rv, self._bem_sc, twist, airfoil, tb.grid,
                tb.bucket, tb.bconst, tb.polars, ac._SCAN, ac._BEST_SCAN, out, self._bem_cache, tw, lam, par, diag)
            return u
        if self._own_wind:
            u = np.empty(p.shape)
            given = 0
        else:
            u = np.array(self.free_wind(p), dtype=float)
            given = 1
        obs = self._obs
        w = self._w_sec
        if obs is None:
            if given == 0:
                self._kernels.K.engineering_sample(p, u, 0, self._wind_vec, self._box_arr, self.time, 0, w, w,
                                                   self._tower_z, self._tower_d,
                                                   False, w, w, w, 0.0, 0.0, 1.0, 1.0, self._r, self.a, self.ap,
                                                   self._F, w, 1.0, self._no_points)
            return u
        induction = self._bem and self._initialised
        # the rotor-normal wind: in the kernel from the power law, else from the subclass's free wind
        un = self._normal_wind(obs) if induction and given else math.nan
        bp = obs.blade_points
        self._kernels.K.engineering_sample(
            p, u, given, self._wind_vec, self._box_arr, self.time, self._shadow_i, obs.tower_base, obs.tower_top, self._tower_z,
            self._tower_d, induction, obs.hub, obs.shaft, obs.hub_velocity, un, obs.rotor_speed, self._tip_f,
            float(self.rotation_sign), self._r, self.a, self.ap, self._F, w, self._w_sum,
            self._no_points if bp is None else bp)
        return u

    #: +1 when the rotor's angular velocity points along +e_shaft (set by the loop from the actuator line)
    rotation_sign: float = 1.0

    def spread(self, points: np.ndarray, forces: np.ndarray, eps: np.ndarray) -> None:
        """No flow field to receive the forces: the BEM induction stands for their effect."""
        return None

    def _di_reset(self) -> None:
        if self._fast:
            self._di.dbemt_reset(self.a, self.ap, self._db)
        else:
            self._db[:] = [self.a, self.ap, self.a, self.ap]

    def advance(self, dt: float) -> None:
        if self.dynamic_inflow and self._initialised:
            # Oye's two filters towards the last BEM solution (the same call as the fused chunk's step 10)
            if self._fast:
                self._di.dbemt_step(self.a, self.ap, self._a_target, self._ap_target, self._db, self._dbp,
                                    self._r, self._w_sec, dt)
            else:
                self._di.dbemt_step_numpy(self.a, self.ap, self._a_target, self._ap_target, self._db, self._dbp,
                                          self._r, self._r * self._dr, dt)
            self.time += dt
            return
        if self.induction == "bem" and self._initialised:
            tau = self.wind.induction_time_constant
            if tau > 0.0:
                k = dt / (tau + dt)                          # backward-Euler first-order lag
                if self._fast:
                    self._kernels.K.induction_lag(self.a, self.ap, self._a_target, self._ap_target, k)
                    self.time += dt
                    return
                self.a += k * (self._a_target - self.a)
                self.ap += k * (self._ap_target - self.ap)
            else:
                self.a[:] = self._a_target
                self.ap[:] = self._ap_target
        self.time += dt

    def state(self) -> dict[str, np.ndarray]:
        s = {"time": np.float64(self.time), "a": self.a.copy(), "ap": self.ap.copy(),
             "a_target": self._a_target.copy(), "ap_target": self._ap_target.copy(), "tip_loss": self._F.copy(),
             "next_solve": np.float64(self._next_solve), "initialised": np.bool_(self._initialised)}
        if self.dynamic_inflow:
            s["dbemt_state"] = self._db.copy()
            s["dbemt_par"] = self._dbp.copy()
        return s

    def load_state(self, state: dict[str, np.ndarray]) -> None:
        self.time = float(state["time"])
        self.a[:] = state["a"]
        self.ap[:] = state["ap"]
        self._a_target[:] = state["a_target"]
        self._ap_target[:] = state["ap_target"]
        self._F[:] = state["tip_loss"]
        self._next_solve = float(state["next_solve"])
        self._initialised = bool(state["initialised"])
        if self.dynamic_inflow:
            if "dbemt_state" not in state:
                raise InputError("checkpoint", "no dynamic-inflow state", "a checkpoint of a case with "
                                 "aero.dynamic_inflow: oye")
            self._db[:] = state["dbemt_state"]
            self._dbp[:] = state["dbemt_par"]

    def monitor_point(self, obs: RotorObservation | None = None) -> np.ndarray:
        """The inflow monitor point, MONITOR_UPSTREAM m upstream of the hub along the wind direction."""
        obs = obs or self._obs
        hub = obs.hub if obs is not None else np.array([0.0, 0.0, self.wind.reference_height])
        return hub - MONITOR_UPSTREAM * self.direction


def bem_induced_velocity(flow: "EngineeringFlow", p: np.ndarray, obs: RotorObservation) -> np.ndarray:
    """The BEM induction's velocity (N, 3) at the points ``p`` of the rotor ``obs`` (numpy path of
    :func:`fowt.alm._kernel.engineering_sample`): the blade points (the leading rows) the BEM velocity triangle
    of their annulus, every other point inside the tip radius the disc-averaged axial induction a F with the
    vortex-cylinder axial decay 1 + x / sqrt(x^2 + R^2) (module docstring), swirl only on the blades and in the
    wake."""
    d = p - obs.hub
    x = d @ obs.shaft                                   # axial distance, downwind positive
    radial = d - x[:, None] * obs.shaft
    r = np.linalg.norm(radial, axis=1)
    inside = r <= flow.tip_radius
    un = flow._normal_wind(obs)
    omega = obs.rotor_speed
    # the actuator blade points (the leading rows, as the loop samples them) get the BEM velocity triangle
    # exactly; every other point the disc-averaged induction with the vortex-cylinder axial decay
    blade = np.zeros(p.shape[0], dtype=bool)
    bp = obs.blade_points
    if bp is not None and p.shape[0] >= bp.shape[0] and np.array_equal(p[:bp.shape[0]], bp):
        blade[:bp.shape[0]] = True
    ap = np.interp(r, flow._r, flow.ap, left=flow.ap[0], right=flow.ap[-1])
    a_local = np.interp(r, flow._r, flow.a, left=flow.a[0], right=flow.a[-1])
    w = flow._r * flow._dr
    a_disc = float((flow.a * flow._F) @ w / w.sum())     # annulus average a F
    g = np.where(blade, 1.0, 1.0 + x / np.sqrt(x * x + flow.tip_radius ** 2))
    a = np.where(blade, a_local, a_disc)
    ap = np.where(blade | (x > 0), ap, 0.0)             # swirl only on the blades and in the wake
    # the rotor's angular velocity is +omega along the downwind shaft axis: e_theta = e_shaft x e_r
    e_r = radial / np.maximum(r, 1e-12)[:, None]
    e_theta = cross(obs.shaft, e_r) * flow.rotation_sign
    ind = (-(a * un * g)[:, None] * obs.shaft) - ((ap * omega * r * g)[:, None] * e_theta)
    return np.where(inside[:, None], ind, 0.0)


def tower_shadow_potential(flow: "EngineeringFlow", p: np.ndarray, u: np.ndarray,
                           obs: RotorObservation) -> np.ndarray:
    """The tower's potential-flow disturbance (N, 3) of the wind ``u`` at the points ``p``: a doublet of the local
    tower radius in the plane normal to the tower axis, -U R^2 (x^2 - y^2) / rho^4, -U R^2 2 x y / rho^4 (Bak et al.
    2001 / AeroDyn TwrPotent, module docstring), zero inside the tower and beyond its ends (numpy path of the
    compiled sample)."""
    axis = obs.tower_top - obs.tower_base
    length = float(np.linalg.norm(axis))
    e_z = axis / length
    d = p - obs.tower_base
    h = d @ e_z
    rel = d - h[:, None] * e_z
    # section frame: x along the local wind component normal to the tower axis
    un = u - (u @ e_z)[:, None] * e_z
    speed = np.linalg.norm(un, axis=1)
    e_x = np.where(speed[:, None] > 1e-9, un / np.maximum(speed, 1e-12)[:, None], 0.0)
    e_y = cross(e_z, e_x)
    x = np.einsum("ij,ij->i", rel, e_x)
    y = np.einsum("ij,ij->i", rel, e_y)
    radius = 0.5 * np.interp(h, flow._tower_z * (length / flow._tower_z[-1]), flow._tower_d)
    rho2 = x * x + y * y
    ok = (h >= 0.0) & (h <= length) & (rho2 > radius ** 2)
    rho2 = np.where(ok, rho2, 1.0)
    k = radius ** 2 / rho2 ** 2
    du = -speed * k * (x * x - y * y)
    dv = -speed * k * 2.0 * x * y
    out = du[:, None] * e_x + dv[:, None] * e_y
    return np.where(ok[:, None], out, 0.0)


def _bem_resolve_arrays(flow: "EngineeringFlow") -> tuple:
    """The BEM re-solve's arrays of :class:`InflowArrays` (sections, polar table, scan workspaces and cache of
    :func:`fowt.alm.compiled.bem_induction`); placeholders of the kernel's types without the BEM induction."""
    fast = flow._kernels
    if not flow._bem:
        z = np.zeros(1)
        return (np.zeros((11, 1)), z, np.zeros(1, dtype=np.int64), z, z, np.zeros(1, dtype=np.int32), np.zeros(2),
                np.zeros((1, 1, 3)), z, z, np.zeros((5, 1)), z, z, np.zeros((0, 0, 3)))
    sec = flow._sections
    tb = fast.PolarTable.of(flow._table)
    return (flow._bem_sc, np.ascontiguousarray(sec.twist, dtype=float),
            np.ascontiguousarray(sec.airfoil, dtype=np.int64), np.ascontiguousarray(sec.radius, dtype=float), tb.grid,
            tb.bucket, tb.bconst, tb.polars, fast._SCAN, fast._BEST_SCAN, flow._bem_out, np.zeros(len(sec)),
            np.zeros(len(sec)), flow._bem_cache)


def _setup_compiled(flow: "EngineeringFlow", wind: WindSpec, turbine: Turbine) -> None:
    """The compiled path's arrays of ``flow``: the wind vector (W_*) and box, the tower shadow switch, the BEM
    annuli's weights and the BEM re-solve's sections, polar table and scan cache."""
    from fowt.alm import compiled as fast
    from fowt.alm.airfoils import airfoil_table
    from fowt.alm.blade import blade_sections

    flow._kernels = fast
    flow._own_wind = type(flow).free_wind is EngineeringFlow.free_wind
    flow._wind_vec = np.zeros(fast.K.W_SIZE)
    flow._wind_vec[:6] = [wind.speed, wind.reference_height, wind.shear_exponent, *flow.direction]
    if flow.box is not None:
        flow._wind_vec[fast.K.W_TURB] = 1.0
        flow._wind_vec[fast.K.W_U:fast.K.W_DT + 1] = flow.box.params()
        flow._box_arr = flow.box.u
    else:
        flow._box_arr = np.zeros((1, 1, 1, 3))
    flow._w_sec = flow._r * flow._dr
    flow._w_sum = float(flow._w_sec.sum())
    flow._no_points = np.zeros((0, 3))
    flow._shadow_i = int(flow.shadow)
    flow._tip_f = float(flow.tip_radius)
    flow._bem = flow.induction == "bem"
    if flow.induction == "bem":
        flow._sections = blade_sections(turbine, flow.n_points)
        flow._table = airfoil_table(turbine)
        flow._bem_sc = fast.section_constants(flow._sections, turbine.blade_aero)
        flow._bem_out = np.zeros((5, flow._r.size))
        g_ = turbine.geometry
        flow._bem_cache = fast.bem_scan_cache(flow._bem_sc, g_.n_blades, g_.tip_radius, g_.hub_radius)
