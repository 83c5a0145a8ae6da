"""Reduced-order model of a floating wind turbine: x' = f(x, u, d) with a handful of degrees of freedom.

Degrees of freedom (any subset of the platform's six, chosen by ``dofs``): surge, sway, heave, roll, pitch, yaw
of the rigid floating system; tower fore-aft and side-side first bending modes (optional); rotor speed (rigid
drivetrain); blade pitch through a second-order actuator theta'' = w_a^2 (theta_cmd - theta) - 2 zeta_a w_a
theta' (or an ideal actuator, w_a = 0). Inputs u = (generator torque, pitch command); disturbances d = (wind
speed at hub height, wave elevation at the origin (undisplaced centreline), its rate, and an external 6-vector
load on the platform, e.g. measured on a hardware-in-the-loop rig).

Equations of motion in generalised coordinates g = (q_platform, eta_fa, eta_ss):

    M g'' = F_gravity(q) + F0 - K g - C g' + F_morison(g', eta, eta') + F_mooring(q) + F_aero(x, u, d)
            - (quadratic rigid-body inertia terms m w x (w x r_g), w x I_O w)

* M: rigid-body mass matrix of platform + tower + nacelle + hub + blades about the reference point
  (:func:`fowt.cases.platform.rigid_components`, :func:`fowt.struct.rigid.combine_mass`), plus the Morison
  added mass of the undisplaced wetted hull (:meth:`fowt.hydro.morison.MorisonHull.added_mass`), plus the tower
  modes by an assumed-mode Rayleigh-Ritz model (:mod:`fowt.reduced.tower`). Constant: rotations are small,
  the Euler-angle rates stand for the angular velocity (Fossen 2011 eq. 2.41 at small angles).
* Gravity through the centre of mass at the actual attitude (nonlinear); linear hydrostatics about the
  undisplaced hull (HydroDyn-style, :func:`fowt.hydro.hydrostatics.hydrostatics`), the additional damping and
  yaw spring of the platform definition; the tower's P-delta softening and gravity coupling to roll/pitch.
* Morison strips of :class:`fowt.hydro.morison.MorisonHull` at their *undisplaced* depths (wetted up to the
  still-water line) under the displaced centreline (the wave phase follows surge/sway): inertia
  (1 + Ca) rho V a_n, drag 1/2 rho Cd D dz |u_n - v_n| (u_n - v_n) with the strip velocity v from the platform
  motion, taper and keel dynamic pressure, keel axial diffraction. Incident
  kinematics: linear Airy at those positions from (eta, eta') at x = y = 0 of one regular wave component
  (:class:`fowt.hydro.waves.Waves` with stretching "none" gives the depth profiles) -- the full model evaluates
  Wheeler-stretched (optionally second-order) kinematics on the displaced, instantaneously wetted hull.
* Mooring: :class:`fowt.mooring.MooringSystem` tabulated once on a (surge, heave, pitch) grid with trilinear
  interpolation, plus its linear stiffness about the undisplaced pose for sway, roll and yaw.
* Rotor: thrust T = 1/2 rho A V |V| Ct(theta, lambda) along the shaft and torque Q = 1/2 rho A R V |V|
  Cq(theta, lambda) from the BEM surfaces (:mod:`fowt.reduced.rotor`) at the rotor-relative wind V =
  (U - v_hub) . e_shaft / cos(tilt) (the normal wind the full model's BEM induction is solved for), with v_hub
  from platform motion and both tower modes; drivetrain I_D Omega' = Q - N M_gen / eta_gb
  (:class:`fowt.control.DrivetrainParameters`); on the platform the shaft passes Q - I_spin Omega' (generator
  reaction, incl. roll) and the gyroscopic moment -w x (I_spin Omega e_shaft), as the full model's loop does.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from fowt.errors import InputError
from fowt.reduced import _kernel as kr

PLATFORM_DOFS = ("surge", "sway", "heave", "roll", "pitch", "yaw")
TOWER_MODES = ("fa", "ss")
STATE_NAMES = ("surge", "sway", "heave", "roll", "pitch", "yaw", "surge_rate", "sway_rate", "heave_rate",
               "roll_rate", "pitch_rate", "yaw_rate", "tower_fa", "tower_fa_rate", "tower_ss", "tower_ss_rate",
               "rotor_speed", "blade_pitch", "blade_pitch_rate")
OUTPUT_NAMES = ("surge", "pitch", "rotor_speed", "thrust", "aero_torque", "tower_top_fa")

#: default mooring table: surge, heave (m), pitch (rad)
MOORING_GRID = ((-20.0, 60.0, 2.0), (-6.0, 4.0, 1.0), (np.deg2rad(-6.0), np.deg2rad(14.0), np.deg2rad(1.0)))


@dataclass(frozen=True)
class ReducedOptions:
    """What the reduced model includes. dofs: platform DoFs; tower: tower modes ("fa", "ss"); actuator:
    (natural frequency rad/s, damping ratio) of the pitch actuator, or None for an ideal one; locked: rotor
    speed held fixed (controllers off: the generator balances the aerodynamic torque); aero: rotor loads on."""

    dofs: tuple[str, ...] = PLATFORM_DOFS
    tower: tuple[str, ...] = ("fa", "ss")
    actuator: tuple[float, float] | None = (2.0 * np.pi * 1.0, 0.7)
    locked: bool = False
    aero: bool = True
    strip_length: float = 2.0

    def __post_init__(self):
        for d in self.dofs:
            if d not in PLATFORM_DOFS:
                raise InputError("dofs", d, f"a subset of {PLATFORM_DOFS}")
        for m in self.tower:
            if m not in TOWER_MODES:
                raise InputError("tower", m, f"a subset of {TOWER_MODES}")
        if self.actuator is not None and not (self.actuator[0] > 0 and self.actuator[1] >= 0):
            raise InputError("actuator", self.actuator, "(natural frequency > 0 rad/s, damping ratio >= 0) or None")


@dataclass
class ReducedParameters:
    """Flat arrays the compiled kernel reads (see :mod:`fowt.reduced._kernel`), assembled once."""

    S: np.ndarray
    Minv: np.ndarray
    M: np.ndarray
    K: np.ndarray
    C: np.ndarray
    F0: np.ndarray
    Io: np.ndarray
    strips: np.ndarray
    moor_axes: np.ndarray
    moor: np.ndarray
    rot_axes: np.ndarray
    ct: np.ndarray
    cq: np.ndarray
    active: np.ndarray                     # indices of the active states in the full state vector
    Ar: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    Br: np.ndarray = field(default_factory=lambda: np.zeros((0, kr.N_GEN)))
    Cr: np.ndarray = field(default_factory=lambda: np.zeros((kr.N_GEN, 0)))
    info: dict = field(default_factory=dict)

    @property
    def n_state(self) -> int:
        return kr.N_STATE + self.Ar.shape[0]

    def arrays(self):
        return (self.S, self.Minv, self.K, self.C, self.F0, self.Io, self.strips, self.moor_axes, self.moor,
                self.rot_axes, self.ct, self.cq, self.Ar, self.Br, self.Cr)


@lru_cache(maxsize=8)
def mooring_table(platform_name: str, grid=MOORING_GRID) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mooring 6-vector on a (surge, heave, pitch) grid (other DoFs zero) and the linear stiffness at zero.

    Returns (axes (3, 3): start, step, count; table (ns, nh, np, 6); K (6, 6))."""
    from fowt.cases.platform import platform as get_platform
    from fowt.mooring import MooringSystem

    p = get_platform(platform_name)
    ms = MooringSystem.from_definition(p.mooring)
    axes = np.array([[lo, st, int(round((hi - lo) / st)) + 1] for lo, hi, st in grid], dtype=float)
    vals = [lo + st * np.arange(int(n)) for lo, st, n in axes]
    table = np.empty((len(vals[0]), len(vals[1]), len(vals[2]), 6))
    for i, s in enumerate(vals[0]):
        for j, h in enumerate(vals[1]):                 # warm-started sweep along pitch
            for k, th in enumerate(vals[2]):
                table[i, j, k] = ms.force(np.array([s, 0.0, h, 0.0, th, 0.0]))
    K = ms.stiffness(np.zeros(6))
    return axes, table, K


def _wave_profiles(z: np.ndarray, omega: float, depth: float, g: float, rho: float):
    """Depth profiles (c_s, s_s, c_c) of linear Airy kinematics at elevations z (<= 0) for frequency omega:
    u = omega c_s eta, w = s_s eta', p = rho g c_c eta (at the crest line x = 0), from the waves package."""
    from fowt.hydro.waves import Waves

    z = np.asarray(z, dtype=float)
    pts = np.column_stack([np.zeros_like(z), np.zeros_like(z), z])
    crest = Waves(1.0, omega, 0.0, 0.0, depth=depth, stretching="none", g=g, rho=rho).kinematics(pts, 0.0)
    quad = Waves(1.0, omega, 0.0, 0.5 * np.pi, depth=depth, stretching="none", g=g, rho=rho).kinematics(pts, 0.0)
    c_s = crest.velocity[:, 0] / omega
    s_s = quad.velocity[:, 2] / omega
    c_c = crest.pressure / (rho * g)
    return c_s, s_s, c_c


def _rigid_body_matrices(turbine, p, options: ReducedOptions):
    """Mass (rigid + added), hydrostatic restoring, additional stiffness/damping and still-water loads of the
    platform DoFs in the generalised matrices; returns (comps, mass properties, Io, hull, A, hs, M, K, C, F0)."""
    from fowt.cases.platform import rigid_components
    from fowt.hydro.hydrostatics import Hull, hydrostatics
    from fowt.hydro.morison import MorisonHull
    from fowt.geometry import skew as _skew
    from fowt.struct.rigid import combine_mass

    comps = rigid_components(turbine, p, 0.0)
    mp = combine_mass(comps)
    Io = mp.inertia_about(np.zeros(3))
    M6 = np.zeros((6, 6))
    M6[:3, :3] = mp.mass * np.eye(3)
    M6[:3, 3:] = -mp.mass * _skew(mp.cm)
    M6[3:, :3] = mp.mass * _skew(mp.cm)
    M6[3:, 3:] = Io
    hull = MorisonHull(p, None, strip_length=options.strip_length)
    A = hull.added_mass(np.zeros(6))
    hs = hydrostatics(Hull.from_platform(p), p.rho, p.g)
    n = kr.N_GEN
    M = np.zeros((n, n))
    K = np.zeros((n, n))
    C = np.zeros((n, n))
    F0 = np.zeros(n)
    M[:6, :6] = M6 + A
    K[:6, :6] = hs.restoring + np.asarray(p.additional_stiffness, dtype=float)
    C[:6, :6] = np.asarray(p.additional_damping, dtype=float)
    B = hs.buoyancy
    F0[:6] = np.array([0.0, 0.0, B, B * hs.centre_of_buoyancy[1], -B * hs.centre_of_buoyancy[0], 0.0])
    F0[:6] += np.asarray(p.additional_force, dtype=float)
    return comps, mp, Io, hull, A, hs, M, K, C, F0


def _mooring_part(p, K: np.ndarray, mooring_grid) -> tuple[np.ndarray, np.ndarray]:
    """The mooring table (surge, heave, pitch) and its linear stiffness for the other DoFs added to K;
    returns (table axes, table) (a zero table without mooring)."""
    if p.mooring is not None:
        moor_axes, moor, Km = mooring_table(p.name, mooring_grid)
        for c in (1, 3, 5):
            K[:6, c] += Km[:, c]
    else:
        moor_axes = np.array([[0.0, 1.0, 2], [0.0, 1.0, 2], [0.0, 1.0, 2]], dtype=float)
        moor = np.zeros((2, 2, 2, 6))
    return moor_axes, moor


def _tower_mode_part(turbine, comps, g: float, M: np.ndarray, K: np.ndarray, C: np.ndarray) -> dict:
    """The fore-aft and side-side tower modes in M, K, C with their inertial and P-delta coupling to the
    platform; returns the modes."""
    from fowt.reduced.tower import tower_modes

    tw = tower_modes(turbine, comps, g=g)
    for k, mode in enumerate(("fa", "ss")):
        r = 6 + k
        md = tw[mode]
        M[r, r] = md.generalised_mass
        K[r, r] = md.generalised_stiffness
        C[r, r] = md.damping
        # inertial coupling to the platform (translation, rotation) and gravity coupling (P-delta)
        M[r, :6] = M[:6, r] = md.coupling
        K[r, 4 if mode == "fa" else 3] = K[4 if mode == "fa" else 3, r] = md.gravity_coupling
    return tw


def _strip_table(hull, p, wave_omega: float):
    """The wetted strips (undisplaced, to z = 0): rows z, inertia, drag, Airy profiles and Froude-Krylov
    pressure; returns (strips (6, n), the profiles c_s, s_s, c_c with the keel's last)."""
    frac = np.clip((0.0 - hull.z_lo) / hull.length, 0.0, 1.0)
    keep = frac > 0
    zc = (hull.z_lo + 0.5 * frac * hull.length)[keep]
    c_s, s_s, c_c = _wave_profiles(np.append(zc, hull.keel_z), wave_omega, p.water_depth, p.g, p.rho)
    strips = np.empty((6, keep.sum()))
    strips[0] = zc
    strips[1] = ((1.0 + hull.ca) * p.rho * hull.volume * frac)[keep]
    strips[2] = (0.5 * p.rho * hull.cd * hull.diameter * hull.length * frac)[keep]
    strips[3] = c_s[:-1]
    strips[4] = s_s[:-1]
    strips[5] = p.rho * p.g * c_c[:-1] * hull.d_area[keep] * (frac[keep] >= 1.0)
    return strips, c_s, s_s, c_c


def _rotor_axes(tab) -> np.ndarray:
    """(start, step, count) of the rotor table's pitch and tip-speed-ratio axes; an InputError unless uniform."""
    for name, arr in (("tsr", tab.tsr), ("pitch", tab.pitch)):
        if not np.allclose(np.diff(arr), arr[1] - arr[0], rtol=1e-6, atol=1e-12):
            raise InputError(f"rotor.{name}", "a non-uniform grid", "uniformly spaced table axes")
    return np.array([tab.pitch[0], tab.pitch[1] - tab.pitch[0], tab.pitch.size,
                     tab.tsr[0], tab.tsr[1] - tab.tsr[0], tab.tsr.size], dtype=float)


def _scalars(turbine, p, *, mp, tab, tw, dp, hull, profiles, options: ReducedOptions, wave_omega: float,
             wave_heading: float, wind_direction: float) -> np.ndarray:
    """The kernel's scalar vector S (mass, rotor and drivetrain, tower tip, waves, keel, wind, switches)."""
    from fowt.hydro.waves import wave_number

    c_s, s_s, c_c = profiles
    geo = turbine.geometry
    S = np.zeros(kr.N_SCALARS)
    S[kr.S_MASS], (S[kr.S_CMX], S[kr.S_CMY], S[kr.S_CMZ]), S[kr.S_G] = mp.mass, mp.cm, p.g
    S[kr.S_RHO_AIR], S[kr.S_AREA], S[kr.S_RADIUS] = tab.rho, np.pi * geo.tip_radius ** 2, geo.tip_radius
    S[kr.S_COS_TILT] = np.cos(geo.shaft_tilt)
    S[kr.S_SHX:kr.S_SHZ + 1] = geo.shaft_axis
    S[kr.S_HUBX:kr.S_HUBZ + 1] = geo.hub_centre
    S[kr.S_TOPZ] = geo.tower_top_elevation
    S[kr.S_ISPIN] = turbine.rotor_inertia + dp.gearbox_ratio * turbine.drivetrain.generator_inertia
    S[kr.S_ID], S[kr.S_NGB], S[kr.S_ETAGB] = dp.inertia, dp.gearbox_ratio, dp.gearbox_efficiency
    S[kr.S_PHI_FA], S[kr.S_DPHI_FA] = tw["fa"].tip, tw["fa"].tip_slope
    S[kr.S_PHI_SS], S[kr.S_DPHI_SS] = tw["ss"].tip, tw["ss"].tip_slope
    if options.actuator is not None:
        S[kr.S_WA], S[kr.S_ZA] = options.actuator
    S[kr.S_WAVE_W], S[kr.S_WAVE_C], S[kr.S_WAVE_S] = wave_omega, np.cos(wave_heading), np.sin(wave_heading)
    S[kr.S_WAVE_K] = float(np.atleast_1d(wave_number(wave_omega, p.water_depth, p.g))[0])
    S[kr.S_KEEL_P] = p.rho * p.g * c_c[-1] * hull.keel_area
    S[kr.S_KEEL_AX] = hull.ca_axial * p.rho * hull.keel_volume * (-wave_omega ** 2 * s_s[-1])
    S[kr.S_KEEL_CD] = 0.5 * p.rho * hull.cd_axial * hull.keel_area
    S[kr.S_KEEL_W] = s_s[-1]
    S[kr.S_WIND_C], S[kr.S_WIND_S] = np.cos(wind_direction), np.sin(wind_direction)
    S[kr.S_AERO] = 1.0 if options.aero else 0.0
    S[kr.S_LOCKED] = 1.0 if options.locked else 0.0
    return S


def _active_states(options: ReducedOptions, M: np.ndarray, radiation):
    """The inverse mass matrix on the active generalised coordinates, the active state indices and the
    radiation state-space blocks; returns (Minv, active (list), Ar, Br, Cr)."""
    n = kr.N_GEN
    gen = [PLATFORM_DOFS.index(d) for d in PLATFORM_DOFS if d in options.dofs]
    gen += [6 + TOWER_MODES.index(m) for m in TOWER_MODES if m in options.tower]
    gen = np.array(gen, dtype=int)
    Minv = np.zeros((n, n))
    Minv[np.ix_(gen, gen)] = np.linalg.inv(M[np.ix_(gen, gen)])
    active = []
    for gi in gen:
        active.append(gi if gi < 6 else (12 if gi == 6 else 14))
    for gi in gen:
        active.append(gi + 6 if gi < 6 else (13 if gi == 6 else 15))
    if not options.locked:
        active.append(kr.I_OMEGA)
    if options.actuator is not None:
        active += [kr.I_PITCH, kr.I_PITCH_RATE]
    Ar, Br, Cr = np.zeros((0, 0)), np.zeros((0, n)), np.zeros((n, 0))
    if radiation is not None:
        Ar, Br, Cr = radiation.A, radiation.B, radiation.C
        active += list(range(kr.N_STATE, kr.N_STATE + Ar.shape[0]))
    return Minv, active, Ar, Br, Cr


def build_parameters(turbine, platform, options: ReducedOptions = ReducedOptions(), *, wave_omega: float = 0.6,
                     wave_heading: float = 0.0, wind_direction: float = 0.0, rotor=None,
                     mooring_grid=MOORING_GRID, radiation=None) -> ReducedParameters:
    """Assemble the reduced model's parameters from the same data the full model uses. ``radiation``: a
    :class:`fowt.reduced.radiation.RadiationBlocks` (potential-flow radiation damping as extra states)."""
    from fowt.control import DrivetrainParameters
    from fowt.reduced.rotor import rotor_table

    if not wave_omega > 0:
        raise InputError("wave_omega", wave_omega, "a wave frequency > 0 rad/s")
    p = platform
    comps, mp, Io, hull, A, hs, M, K, C, F0 = _rigid_body_matrices(turbine, p, options)
    moor_axes, moor = _mooring_part(p, K, mooring_grid)
    tw = _tower_mode_part(turbine, comps, p.g, M, K, C)
    strips, c_s, s_s, c_c = _strip_table(hull, p, wave_omega)
    tab = rotor if rotor is not None else rotor_table(turbine)
    rot_axes = _rotor_axes(tab)
    dp = DrivetrainParameters.from_turbine(turbine)
    S = _scalars(turbine, p, mp=mp, tab=tab, tw=tw, dp=dp, hull=hull, profiles=(c_s, s_s, c_c), options=options,
                 wave_omega=wave_omega, wave_heading=wave_heading, wind_direction=wind_direction)
    Minv, active, Ar, Br, Cr = _active_states(options, M, radiation)
    info = {"mass": mp.mass, "cm": mp.cm, "added_mass": A, "tower": tw, "drivetrain": dp, "turbine": turbine,
            "platform": p, "rotor": tab, "options": options, "hydrostatics": hs}
    return ReducedParameters(S=S, Minv=Minv, M=M, K=K, C=C, F0=F0, Io=Io, strips=strips, moor_axes=moor_axes,
                             moor=np.ascontiguousarray(moor), rot_axes=rot_axes, ct=np.ascontiguousarray(tab.ct),
                             cq=np.ascontiguousarray(tab.cq), active=np.array(sorted(active), dtype=int),
                             Ar=np.ascontiguousarray(Ar, dtype=float), Br=np.ascontiguousarray(Br, dtype=float),
                             Cr=np.ascontiguousarray(Cr, dtype=float), info=info)


@dataclass
class SimulationResult:
    """Time series of a reduced-model run (SI, rad): time (n,), states (n, 19) in :data:`STATE_NAMES` order,
    inputs (n, 2) generator torque and pitch command, aux (n, 6) thrust, aero torque, rotor-normal relative
    wind, ct, cq, tsr; disturbances (n, 9) wind, eta, eta_dot, external load (6)."""

    time: np.ndarray
    states: np.ndarray
    inputs: np.ndarray
    aux: np.ndarray
    disturbances: np.ndarray

    def channel(self, name: str) -> np.ndarray:
        if name in STATE_NAMES:
            return self.states[:, STATE_NAMES.index(name)]
        extra = {"generator_torque": self.inputs[:, 0], "pitch_command": self.inputs[:, 1],
                 "thrust": self.aux[:, 0], "aero_torque": self.aux[:, 1], "relative_wind": self.aux[:, 2],
                 "ct": self.aux[:, 3], "cq": self.aux[:, 4], "tsr": self.aux[:, 5], "wind": self.disturbances[:, 0],
                 "wave_elevation": self.disturbances[:, 1]}
        if name not in extra:
            raise InputError("channel", name, f"one of {STATE_NAMES + tuple(extra)}")
        return extra[name]


class ReducedModel:
    """The reduced-order model (module docstring) with its controller: x' = f(x, u, d).

    Build with :func:`reduced_model`. ``controller``: "baseline" / "oc3" (the turbine's constants, run by the
    same update function as :class:`fowt.control.BaselineController`, compiled), "fixed" (u held at
    ``fixed_inputs``) or any object with ``step(t, dt, generator_speed, blade_pitch=...)`` returning
    (generator torque, pitch) -- e.g. :class:`fowt.control.discon.DisconController` (called from Python each
    step: slower).
    """

    def __init__(self, params: ReducedParameters, *, controller="oc3", fixed_inputs=(0.0, 0.0)):
        self.p = params
        self.turbine = params.info["turbine"]
        self.options: ReducedOptions = params.info["options"]
        self.fixed_inputs = np.asarray(fixed_inputs, dtype=float).copy()
        self.controller = controller
        self._py_controller = None
        if isinstance(controller, str):
            if controller == "fixed":
                self.mode = 0
                self.kc = np.zeros(24)
            else:
                from fowt.control.baseline import kernel_constants

                self.mode = 1
                self.constants = self.turbine.controller(controller)
                self.kc = np.array(kernel_constants(self.constants) + (float(params.S[kr.S_NGB]),))
        else:
            if not hasattr(controller, "step"):
                raise InputError("controller", controller, "'baseline', 'oc3', 'fixed' or an object with step()")
            self.mode = 0
            self.kc = np.zeros(24)
            self._py_controller = controller
        self.cstate = np.zeros(8)
        self.last_aux = np.zeros(kr.N_AUX)      # thrust, aero torque, ... at the start of the last step
        self.n_state = params.n_state
        self.x = np.zeros(self.n_state)
        self.time = 0.0
        names = STATE_NAMES + tuple(f"radiation_{k}" for k in range(params.Ar.shape[0]))
        self.state_names = tuple(names[i] for i in params.active)

    # -- dynamics on the active states -----------------------------------------------------------------------
    def _full(self, xa: np.ndarray, base: np.ndarray | None = None) -> np.ndarray:
        x = (self.x if base is None else base).copy()
        x[self.p.active] = xa
        return x

    def f(self, xa, u, d) -> np.ndarray:
        """x' of the active states (numpy in, numpy out; for linearisation and tests)."""
        x = self._full(np.asarray(xa, dtype=float))
        dx = np.empty(self.n_state)
        aux = np.empty(kr.N_AUX)
        kr.rhs(x, np.asarray(u, dtype=float), np.asarray(d, dtype=float), *self.p.arrays(), dx, aux)
        return dx[self.p.active]

    def outputs(self, xa, u, d) -> np.ndarray:
        """y = (surge, pitch, rotor speed, thrust, aero torque, tower-top fore-aft deflection)."""
        x = self._full(np.asarray(xa, dtype=float))
        dx = np.empty(self.n_state)
        aux = np.empty(kr.N_AUX)
        kr.rhs(x, np.asarray(u, dtype=float), np.asarray(d, dtype=float), *self.p.arrays(), dx, aux)
        return np.array([x[0], x[4], x[16], aux[0], aux[1], x[12] * self.p.S[kr.S_PHI_FA]])

    def loads(self, x=None, u=None, d=(0.0,) * kr.N_DIST) -> dict:
        """Thrust, aerodynamic torque, relative wind, ct, cq, tsr at a full state."""
        x = self.x if x is None else np.asarray(x, dtype=float)
        u = self.fixed_inputs if u is None else np.asarray(u, dtype=float)
        dx = np.empty(self.n_state)
        aux = np.empty(kr.N_AUX)
        kr.rhs(x, u, np.asarray(d, dtype=float), *self.p.arrays(), dx, aux)
        return dict(zip(("thrust", "aero_torque", "relative_wind", "ct", "cq", "tsr"), aux.tolist()))

    # -- operating point ---------------------------------------------------------------------------------------
    def operating_point(self, wind_speed: float):
        """Steady rotor speed, pitch and generator torque of the controller at ``wind_speed`` on the rotor
        tables (:func:`fowt.control.steady_operating_point`)."""
        from fowt.control import steady_operating_point

        tab = self.p.info["rotor"]
        R = tab.radius
        area = np.pi * R ** 2

        def aero_torque(V, omega, theta):
            ct, cq = tab.lookup(omega * R / V, theta)
            return 0.5 * tab.rho * area * R * V * V * cq

        return steady_operating_point(aero_torque, self.constants, self.p.info["drivetrain"], wind_speed)

    def equilibrium(self, wind_speed: float = 0.0, *, rotor_speed: float | None = None,
                    pitch: float | None = None, generator_torque: float | None = None) -> np.ndarray:
        """Full state at static equilibrium under the steady rotor loads at ``wind_speed`` (velocities zero).
        Rotor speed, pitch and generator torque default to the controller's steady operating point (or zero
        wind: rotor at rest). Sets the model's state and inputs and returns the full state."""
        from scipy.optimize import fsolve

        from fowt.errors import ConvergenceError

        x = np.zeros(self.n_state)
        if wind_speed > 0 and self.mode == 1 and (rotor_speed is None or pitch is None):
            op = self.operating_point(wind_speed)
            rotor_speed = op.rotor_speed if rotor_speed is None else rotor_speed
            pitch = op.pitch if pitch is None else pitch
            generator_torque = op.generator_torque if generator_torque is None else generator_torque
        x[kr.I_OMEGA] = 0.0 if rotor_speed is None else float(rotor_speed)
        x[kr.I_PITCH] = 0.0 if pitch is None else float(pitch)
        if generator_torque is None:
            generator_torque = 0.0
            if self.options.aero and wind_speed > 0:
                aux = self.loads(x, np.array([0.0, x[kr.I_PITCH]]), (wind_speed,) + (0.0,) * (kr.N_DIST - 1))
                generator_torque = aux["aero_torque"] * self.p.S[kr.S_ETAGB] / self.p.S[kr.S_NGB]
        u = np.array([float(generator_torque), x[kr.I_PITCH]])
        self.fixed_inputs = u.copy()
        pos = [i for i in (0, 1, 2, 3, 4, 5, 12, 14) if i in self.p.active]
        acc = [i + 6 if i < 6 else i + 1 for i in pos]
        d = np.zeros(kr.N_DIST)
        d[0] = wind_speed
        scale = np.array([1.0 if i in (0, 1, 2, 12, 14) else 0.01 for i in pos])

        def res(y):
            xx = x.copy()
            xx[pos] = y * scale
            dx = np.empty(self.n_state)
            aux = np.empty(kr.N_AUX)
            kr.rhs(xx, u, d, *self.p.arrays(), dx, aux)
            return dx[acc]

        y, info, ok, msg = fsolve(res, np.zeros(len(pos)), full_output=True, xtol=1e-12)
        if ok != 1 and np.abs(res(y)).max() > 1e-8:
            raise ConvergenceError(f"reduced-model static equilibrium at {wind_speed} m/s: {msg}")
        x[pos] = y * scale
        self.x = x
        self.time = 0.0
        self._init_controller(x)
        return x.copy()

    def _init_controller(self, x, t: float = 0.0, dt: float = 0.01) -> None:
        """Start the controller at the state's generator speed and pitch, as BaselineController.initialize."""
        if self.mode != 1:
            return
        from fowt.control import BaselineController

        c = BaselineController(self.constants)
        w = x[kr.I_OMEGA] * self.p.S[kr.S_NGB]
        c.initialize(t - dt, w, x[kr.I_PITCH])
        self.cstate[:] = [c.time, c.filtered_speed, c.integrator, c.last_torque, c.last_pitch, c.last_time_vs,
                          c.last_time_pc, 1.0]

    def set_state(self, x, *, time: float = 0.0, dt: float = 0.01) -> None:
        """Set the full state (restart the controller from it)."""
        x = np.asarray(x, dtype=float)
        if x.shape != (self.n_state,):
            raise InputError("x", f"shape {x.shape}", f"({self.n_state},) full state")
        self.x = x.copy()
        self.time = float(time)
        self._init_controller(self.x, self.time, dt)

    # -- time marching -----------------------------------------------------------------------------------------
    def disturbances(self, times, wind, waves=None) -> np.ndarray:
        """(n, 9) disturbances at ``times``: wind (float, callable of t, or array), eta and eta_dot at the
        platform centreline from a :class:`fowt.hydro.waves.Waves` (one regular component) or None, and a
        zero external load (columns 3..8)."""
        t = np.asarray(times, dtype=float)
        d = np.zeros((t.size, kr.N_DIST))
        d[:, 0] = wind(t) if callable(wind) else np.broadcast_to(np.asarray(wind, dtype=float), t.shape)
        if waves is not None:
            if np.size(waves.omega) != 1 or waves.order != 1:
                raise InputError("waves", f"{np.size(waves.omega)} components, order {waves.order}",
                                 "one regular linear (Airy) component (the reduced model's kinematics)")
            if abs(float(waves.omega[0]) - self.p.S[kr.S_WAVE_W]) > 1e-9 * float(waves.omega[0]):
                raise InputError("waves.omega", float(waves.omega[0]),
                                 f"the wave frequency the model was built for ({self.p.S[kr.S_WAVE_W]:.6g} rad/s)")
            z = np.zeros_like(t)
            h = 1e-3
            d[:, 1] = waves.elevation(z, z, t)
            d[:, 2] = (waves.elevation(z, z, t + h) - waves.elevation(z, z, t - h)) / (2 * h)
        return d

    def simulate(self, duration: float, dt: float = 0.01, *, wind=0.0, waves=None, x0=None,
                 dist: np.ndarray | None = None) -> SimulationResult:
        """March ``duration`` seconds at fixed ``dt`` from the current state (or ``x0``, full state) with the
        compiled RK4 step and controller. Returns the time series; the model keeps the final state."""
        if not dt > 0:
            raise InputError("dt", dt, "a positive step (s)")
        if not duration > 0:
            raise InputError("duration", duration, "a positive duration (s)")
        n = int(round(duration / dt))
        if x0 is not None:
            self.set_state(x0, time=self.time, dt=dt)
        times = self.time + dt * np.arange(n + 1)
        dist = self.disturbances(times, wind, waves) if dist is None else np.asarray(dist, dtype=float)
        out_x = np.empty((n, self.n_state))
        out_u = np.empty((n, 2))
        out_a = np.empty((n, kr.N_AUX))
        if self._py_controller is None:
            x, done = kr.march(self.x, self.time, dt, n, dist, self.mode, self.cstate, self.kc, self.fixed_inputs,
                               *self.p.arrays(), out_x, out_u, out_a)
        else:
            x, done = self._march_python(n, dt, dist, out_x, out_u, out_a)
        if done < n:
            from fowt.errors import DivergenceError

            raise DivergenceError(f"reduced model diverged at t = {times[done]:.2f} s (state {np.round(x, 4)})")
        self.x = np.asarray(x).copy()
        self.time = float(times[-1])
        return SimulationResult(times[:-1], out_x, out_u, out_a, dist[:-1])

    def _march_python(self, n, dt, dist, out_x, out_u, out_a):
        x = self.x.copy()
        xn = np.empty(self.n_state)
        aux = np.empty(kr.N_AUX)
        for k in range(n):
            t = self.time + k * dt
            u = self.command(t, dt, x)
            if self.options.actuator is None:
                x[kr.I_PITCH] = u[1]
            kr.rk4_step(x, u, dist[k], dist[k + 1], dt, *self.p.arrays(), xn, aux)
            out_x[k], out_u[k], out_a[k] = x, u, aux
            x = xn.copy()
        return x, n

    def command(self, t: float, dt: float, x=None) -> np.ndarray:
        """Controller output (generator torque, pitch command) at time t for state x (default: current)."""
        x = self.x if x is None else x
        if self._py_controller is not None:
            cmd = self._py_controller.step(t, dt, float(x[kr.I_OMEGA] * self.p.S[kr.S_NGB]),
                                           blade_pitch=float(x[kr.I_PITCH]))
            return np.array([float(cmd[0]), float(cmd[1])])
        u = np.zeros(2)
        kr.controller_call(t, dt, x, self.cstate, self.kc, self.mode, self.fixed_inputs, u)
        return u

    def advance(self, dt: float, d0, d1=None, u=None) -> np.ndarray:
        """One RK4 step of ``dt`` with disturbances d0 (at t) and d1 (at t + dt; default d0); ``u`` overrides
        the controller (set points from outside, e.g. a rig). Returns the inputs used."""
        d0 = np.asarray(d0, dtype=float)
        d1 = d0 if d1 is None else np.asarray(d1, dtype=float)
        u = self.command(self.time, dt) if u is None else np.asarray(u, dtype=float)
        if self.options.actuator is None:
            self.x[kr.I_PITCH] = u[1]
        xn = np.empty(self.n_state)
        kr.rk4_step(self.x, u, d0, d1, dt, *self.p.arrays(), xn, self.last_aux)
        self.x = xn
        self.time += dt
        return u

    # -- checkpoint --------------------------------------------------------------------------------------------
    def state(self) -> dict[str, np.ndarray]:
        return {"x": self.x.copy(), "time": np.float64(self.time), "controller": self.cstate.copy(),
                "fixed_inputs": self.fixed_inputs.copy()}

    def load_state(self, s: dict) -> None:
        x = np.asarray(s["x"], dtype=float)
        if x.shape != (self.n_state,):
            raise InputError("state.x", f"shape {x.shape}", f"({self.n_state},)")
        self.x = x.copy()
        self.time = float(s["time"])
        self.cstate[:] = np.asarray(s["controller"], dtype=float)
        self.fixed_inputs[:] = np.asarray(s["fixed_inputs"], dtype=float)


def reduced_model(turbine="nrel5mw_oc3", platform="oc3hywind", *, controller="oc3", waves=None,
                  wave_omega: float | None = None, radiation=None, **options) -> ReducedModel:
    """A reduced model of ``turbine`` on ``platform`` (preset names or objects). ``waves``: the
    :class:`fowt.hydro.waves.Waves` it will be driven with (sets the kinematics' frequency and heading), or
    ``wave_omega`` (rad/s). Keywords: :class:`ReducedOptions` fields."""
    from fowt.cases.platform import platform as get_platform
    from fowt.cases.presets import turbine as get_turbine

    tb = get_turbine(turbine) if isinstance(turbine, str) else turbine
    pf = get_platform(platform) if isinstance(platform, str) else platform
    if getattr(pf, "members", ()):
        from fowt.errors import InputError

        raise InputError("platform", pf.name, "an axisymmetric platform (the reduced model's strips lie on one "
                         "vertical axis; multi-member platforms such as oc4semi run in the coupled models)")
    opts = ReducedOptions(**options)
    heading = 0.0
    if waves is not None:
        wave_omega = float(np.atleast_1d(waves.omega)[0])
        heading = float(np.atleast_1d(waves.heading)[0])
    params = build_parameters(tb, pf, opts, wave_omega=wave_omega or 2 * np.pi / 10.0, wave_heading=heading,
                              radiation=radiation)
    return ReducedModel(params, controller=controller)
