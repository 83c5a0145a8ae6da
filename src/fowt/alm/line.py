"""The modified actuator line: actuator points, their kinematics, forces and integrated loads.

Build an :class:`ActuatorLine` once from a :class:`~fowt.cases.turbine.Turbine`; each step call

1. ``kin = line.kinematics(state)`` with a :class:`RotorState` (platform pose and velocity, azimuth, rotor
   speed, pitch, blade deflections and rates) -> positions and velocities of the force and velocity points;
2. ``u = flow.sample(kin.velocity_positions)`` (any flow model; see :mod:`fowt.alm.sampling`);
3. ``loads = line.forces(kin, u)`` -> the aerodynamic force on each point (earth frame, N);
4. ``flow.spread(kin.positions, -loads.force, eps)`` (the force on the fluid is minus the force on the turbine;
   see :mod:`fowt.alm.projection`), and ``line.integrals(kin, loads)`` / ``line.load_about(...)``.

:mod:`fowt.alm.pipeline` chains these with correction stages.

Geometry and signs (ElastoDyn, see :mod:`fowt.cases.turbine`): the nacelle frame sits on the tower top and
turns with the platform (and ``nacelle_yaw``); the shaft ``e_s = (cos tilt, 0, sin tilt)`` points downwind; the
rotor turns positively about ``e_s`` (clockwise seen from upwind), so the rotor angular velocity is
``Omega e_s``. Azimuth 0 puts blade 1 straight up; blade k (0-based) is at ``azimuth + 2 pi k / B``. The radial
unit vector is ``e_r = cos(psi) e_up - sin(psi) e_y`` and the pitch axis ``z_c = cos(pc) e_r + sin(pc) e_s``.
The coned blade frame (ElastoDyn ``x_c, y_c, z_c``): ``x_c = -sin(pc) e_r + cos(pc) e_s`` (out of plane,
downwind), ``y_c = z_c x x_c`` (in plane, pointing *against* the rotation). Blade deflections are given in
this frame: ``flap`` along ``x_c`` (ElastoDyn OoPDefl), ``edge`` along ``y_c`` (IPDefl), ``torsion`` positive
to feather like pitch and twist. AeroDyn's aerodynamic-centre offsets (BlCrvAC along ``x_c``, BlSwpAC along
``y_c``, given at zero pitch) turn with the pitch about the pitch axis. The velocity-triangle frame of a blade
point is ``e_n = x_c`` (rotated by the flap/edge slopes) and ``e_t = -y_c`` (the direction of rotation).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from fowt.alm.aero import (SectionLoads, aerodynamic_centre_offsets, pitch_axis_moment, pitch_rate_moment,
                           section_loads, three_quarter_chord_arm)
from fowt.alm.airfoils import airfoil_table
from fowt.alm.blade import blade_sections
from fowt.alm.frames import rotation_matrix, unit
from fowt.alm.tiploss import FACTORS, TipLoss, actuator_tip_loss, hub_loss_prandtl, tip_loss_prandtl, tip_loss_shen
from fowt.cases.turbine import Turbine
from fowt.errors import InputError

BLADE, NACELLE, TOWER = 0, 1, 2


@dataclass(frozen=True, eq=False)
class RotorState:
    """Inputs of the kinematics at one instant (SI, radians).

    platform_pose: (surge, sway, heave, roll, pitch, yaw) of the platform reference point (still water on the
    centreline when undisplaced); platform_velocity: (u, v, w, omega_x, omega_y, omega_z) -- the reference
    point's velocity and the angular velocity, both in the earth frame (use
    :func:`fowt.alm.frames.euler_rates_to_angular_velocity` to convert Euler-angle rates).
    azimuth, rotor_speed: rotor azimuth (rad) and speed (rad/s) about the shaft; pitch, pitch_rate: collective
    (scalar) or individual (B,) blade pitch (rad, positive to feather) and its rate; nacelle_yaw,
    nacelle_yaw_rate: nacelle yaw relative to the platform about the tower axis (rad, rad/s). flap, edge,
    torsion and their rates: (B, n) blade deflections at the blade points in the coned frame (see the module
    docstring), None for a rigid blade.
    """

    azimuth: float = 0.0
    rotor_speed: float = 0.0
    pitch: float | np.ndarray = 0.0
    pitch_rate: float | np.ndarray = 0.0
    platform_pose: np.ndarray = field(default_factory=lambda: np.zeros(6))
    platform_velocity: np.ndarray = field(default_factory=lambda: np.zeros(6))
    nacelle_yaw: float = 0.0
    nacelle_yaw_rate: float = 0.0
    flap: np.ndarray | None = None
    edge: np.ndarray | None = None
    torsion: np.ndarray | None = None
    flap_rate: np.ndarray | None = None
    edge_rate: np.ndarray | None = None
    torsion_rate: np.ndarray | None = None


@dataclass(frozen=True, eq=False)
class Kinematics:
    """Positions and velocities (earth frame) of all actuator points at one instant, and the frames used.

    positions, velocities: (N, 3) force points and their velocities; velocity_positions: (N, 3) where the flow
    is sampled. Blade-point arrays (B * n, ...): e_n, e_t, e_b (velocity-triangle normal, tangential and
    spanwise unit vectors), pitch (rad, incl. individual pitch), torsion, feather_rate (pitch + torsion rate).
    Rotor: apex (3,), shaft (3,) unit vector, rotor_speed (rad/s), roots (B, 3), root_frames (B, 3, 3) rows
    x_c, y_c, z_c. Nacelle frame: tower_top (3,), tower_axis (3,), nacelle_rotation (3, 3); platform
    reference point ref (3,). axis: (N, 3) body axis of every point (pitch axis, shaft, tower axis).
    """

    positions: np.ndarray
    velocities: np.ndarray
    velocity_positions: np.ndarray
    axis: np.ndarray
    e_n: np.ndarray
    e_t: np.ndarray
    e_b: np.ndarray
    pitch: np.ndarray
    torsion: np.ndarray
    feather_rate: np.ndarray
    apex: np.ndarray
    shaft: np.ndarray
    rotor_speed: float
    roots: np.ndarray
    root_frames: np.ndarray
    tower_top: np.ndarray
    tower_axis: np.ndarray
    nacelle_rotation: np.ndarray
    ref: np.ndarray


@dataclass(frozen=True, eq=False)
class PointLoads:
    """Aerodynamic loads on the actuator points (on the turbine; the fluid gets minus these).

    force: (N, 3) N, earth frame. Blade points (B * n,): ``sections`` (the velocity triangle: phi, alpha, w2,
    cl, cd, cm, fn, ft per unit span, the tip/hub factor), u_axial, u_tangential (m/s). tsr: the tip-speed
    ratio used by Shen's correction.
    """

    force: np.ndarray
    sections: SectionLoads
    u_axial: np.ndarray
    u_tangential: np.ndarray
    tsr: float


@dataclass(frozen=True)
class RotorIntegrals:
    """Integrated rotor loads (SI, earth frame vectors).

    thrust: blade forces along the shaft (N); thrust_x: along earth x (N); torque: aerodynamic torque about
    the shaft (N m, positive driving the rotor); power = sum((r_i x f_i) . Omega) (W);
    root_out_of_plane / root_in_plane: (B,) blade-root bending moments about y_c (tip bent downwind positive)
    and x_c (driven by forces along the rotation positive), like ElastoDyn RootMyc / RootMxc (N m);
    lss_moment: (3,) moment of the blade forces about the rotor apex (its shaft component is the torque);
    yaw_moment: moment of rotor and nacelle loads about the tower axis through the tower top (N m);
    rotor_force: (3,) sum of the blade forces; total_force: (3,) sum of all point forces (N).
    """

    thrust: float
    thrust_x: float
    torque: float
    power: float
    root_out_of_plane: np.ndarray
    root_in_plane: np.ndarray
    lss_moment: np.ndarray
    yaw_moment: float
    rotor_force: np.ndarray
    total_force: np.ndarray


class ActuatorLine:
    """Actuator points of one turbine: B x n blade points, nacelle and tower drag points.

    n_per_blade: blade points per blade (default 50) at the centres of equal span elements (see
    :mod:`fowt.alm.blade`); nacelle: a hemispherical cap of ``n_cap`` slices (upwind of the rotor apex,
    radius D/2) and a cylinder of ``n_nacelle`` segments (from the apex ``nacelle.length`` downwind along the
    shaft); tower: ``n_tower`` equal segments from the tower base to its top with the tower's diameter and drag
    coefficient. Drag points take f = 1/2 rho cd (A_axial |u_a| u_a e_axis + A_cross |u_perp| u_perp).
    velocity_offset: blade velocity points sit this far upwind (along -e_n) of the force points (default 0:
    they coincide). tip_loss: a :class:`fowt.alm.TipLoss`, SHEN (Shen et al. 2005 on the force coefficients),
    PRANDTL or NONE; AUTO (the default) is the rule of :func:`fowt.alm.tiploss.actuator_tip_loss` for a line on
    its own (no lifting-line correction): SHEN; hub_loss: Prandtl's hub factor on the forces; pitch_rate_effect:
    the quasi-steady 3/4-chord angle -theta' c / (2 |W|) of a feathering section (Leishman, Principles of
    Helicopter Aerodynamics, 2006, 8.4).
    """

    def __init__(self, turbine: Turbine, n_per_blade: int | None = None, *, n_cap: int = 3, n_nacelle: int = 5,
                 n_tower: int = 20, nacelle: bool = True, tower: bool = True, velocity_offset: float = 0.0,
                 tip_loss: TipLoss = TipLoss.AUTO, hub_loss: bool = True, pitch_rate_effect: bool = True):
        if TipLoss.check(tip_loss, allowed=(TipLoss.AUTO,) + FACTORS) is TipLoss.AUTO:
            tip_loss = actuator_tip_loss(tip_loss, False, field="tip_loss")[0]
        for name, n in (("n_cap", n_cap), ("n_nacelle", n_nacelle), ("n_tower", n_tower)):
            if int(n) != n or n < 1:
                raise InputError(name, n, "a positive integer")
        self.turbine = turbine
        self.geometry = g = turbine.geometry
        self.n_blades = g.n_blades
        self.sections = blade_sections(turbine, n_per_blade)
        self.n_per_blade = len(self.sections)
        self.table = airfoil_table(turbine)
        self.tip_loss = tip_loss
        self.hub_loss = bool(hub_loss)
        self.pitch_rate_effect = bool(pitch_rate_effect)
        self.velocity_offset = float(velocity_offset)

        # nacelle: hemispherical cap (s in [-a, 0] from the apex along the shaft) + cylinder (s in [0, L])
        if nacelle:
            nac = turbine.nacelle
            a = nac.diameter / 2.0
            sc = np.linspace(-a, 0.0, int(n_cap) + 1)
            rho2 = a * a - sc * sc
            side = sc * np.sqrt(np.maximum(rho2, 0.0)) + a * a * np.arcsin(np.clip(sc / a, -1, 1))
            s_cyl = np.linspace(0.0, nac.length, int(n_nacelle) + 1)
            self.nacelle_s = np.concatenate([0.5 * (sc[1:] + sc[:-1]), 0.5 * (s_cyl[1:] + s_cyl[:-1])])
            self.nacelle_area_axial = np.concatenate([np.pi * np.diff(rho2), np.zeros(int(n_nacelle))])
            self.nacelle_area_cross = np.concatenate([np.diff(side), nac.diameter * np.diff(s_cyl)])
            self.nacelle_width = np.concatenate([2.0 * np.sqrt(np.maximum(a * a - self.nacelle_s[:n_cap] ** 2,
                                                                          0.0)),
                                                 np.full(int(n_nacelle), nac.diameter)])
            self.nacelle_cd = np.full(self.nacelle_s.size, nac.cd)
        else:
            self.nacelle_s = self.nacelle_area_axial = self.nacelle_area_cross = np.zeros(0)
            self.nacelle_width = self.nacelle_cd = np.zeros(0)
        if tower:
            tw = turbine.tower
            zt = np.linspace(tw.base_elevation, tw.top_elevation, int(n_tower) + 1)
            self.tower_z = 0.5 * (zt[1:] + zt[:-1])
            self.tower_dz = np.diff(zt)
            self.tower_width = np.interp(self.tower_z, tw.elevation, tw.diameter)
            self.tower_cd = np.interp(self.tower_z, tw.elevation, tw.cd)
        else:
            self.tower_z = self.tower_dz = self.tower_width = self.tower_cd = np.zeros(0)

        nb = self.n_blades * self.n_per_blade
        nn = self.nacelle_s.size
        nt = self.tower_z.size
        self.blade = slice(0, nb)
        self.nacelle = slice(nb, nb + nn)
        self.tower = slice(nb + nn, nb + nn + nt)
        self.n_points = nb + nn + nt
        self.kind = np.concatenate([np.full(nb, BLADE), np.full(nn, NACELLE), np.full(nt, TOWER)])
        #: blade index of each point (-1 for drag points)
        self.blade_index = np.concatenate([np.repeat(np.arange(self.n_blades), self.n_per_blade),
                                           np.full(nn + nt, -1)])
        #: chord of blade points, width of drag points (m): the length eps is compared with
        self.width = np.concatenate([np.tile(self.sections.chord, self.n_blades), self.nacelle_width,
                                     self.tower_width])
        self._area_axial = np.concatenate([np.zeros(nb), self.nacelle_area_axial, np.zeros(nt)])
        self._area_cross = np.concatenate([np.zeros(nb), self.nacelle_area_cross, self.tower_width * self.tower_dz])
        self._cd = np.concatenate([np.zeros(nb), self.nacelle_cd, self.tower_cd])

    # ------------------------------------------------------------------------------------------------ kinematics
    def _blade_array(self, x, name: str) -> np.ndarray:
        shape = (self.n_blades, self.n_per_blade)
        if x is None:
            return np.zeros(shape)
        arr = np.asarray(x, dtype=float)
        try:
            arr = np.broadcast_to(arr, shape)
        except ValueError:
            raise InputError(name, f"array of shape {arr.shape}", f"shape {shape} (blades x points)") from None
        if not np.isfinite(arr).all():
            raise InputError(name, "non-finite values", "finite deflections")
        return arr

    def _per_blade(self, x, name: str) -> np.ndarray:
        arr = np.asarray(x, dtype=float)
        if arr.ndim == 0:
            arr = np.full(self.n_blades, float(arr))
        if arr.shape != (self.n_blades,) or not np.isfinite(arr).all():
            raise InputError(name, x, f"a finite scalar or {self.n_blades} values (one per blade)")
        return arr

    def kinematics(self, state: RotorState) -> Kinematics:
        """Positions and velocities of every point from the platform motion, the rotor rotation, the blade
        deflections and the pitch (vectorised over all points)."""
        g = self.geometry
        B, n = self.n_blades, self.n_per_blade
        pose = np.asarray(state.platform_pose, dtype=float)
        vel = np.asarray(state.platform_velocity, dtype=float)
        if pose.shape != (6,) or not np.isfinite(pose).all():
            raise InputError("platform_pose", state.platform_pose, "6 finite numbers (m, m, m, rad, rad, rad)")
        if vel.shape != (6,) or not np.isfinite(vel).all():
            raise InputError("platform_velocity", state.platform_velocity, "6 finite numbers (m/s, rad/s)")
        for name in ("azimuth", "rotor_speed", "nacelle_yaw", "nacelle_yaw_rate"):
            x = getattr(state, name)
            if np.ndim(x) != 0 or not np.isfinite(x):
                raise InputError(name, x, "a finite number (rad or rad/s)")
        ref = pose[:3]
        v_ref, omega_p = vel[:3], vel[3:]
        Rp = rotation_matrix(*pose[3:])
        Rn = Rp @ rotation_matrix(0.0, 0.0, float(state.nacelle_yaw))
        tower_top = ref + Rp @ np.array([0.0, 0.0, g.tower_top_elevation])
        tower_axis = Rp[:, 2]
        ct, st = np.cos(g.shaft_tilt), np.sin(g.shaft_tilt)
        e_s = Rn @ np.array([ct, 0.0, st])
        e_up = Rn @ np.array([-st, 0.0, ct])
        e_y = Rn[:, 1]
        apex = tower_top + Rn @ g.hub_centre
        omega_r = float(state.rotor_speed)

        psi = float(state.azimuth) + 2.0 * np.pi * np.arange(B) / B
        e_r = np.cos(psi)[:, None] * e_up - np.sin(psi)[:, None] * e_y        # (B, 3)
        cpc, spc = np.cos(g.precone), np.sin(g.precone)
        zc = cpc * e_r + spc * e_s
        xc = -spc * e_r + cpc * e_s
        yc = np.cross(zc, xc)
        roots = apex + g.hub_radius * zc

        sec = self.sections
        flap = self._blade_array(state.flap, "flap")
        edge = self._blade_array(state.edge, "edge")
        torsion = self._blade_array(state.torsion, "torsion")
        flap_rate = self._blade_array(state.flap_rate, "flap_rate")
        edge_rate = self._blade_array(state.edge_rate, "edge_rate")
        torsion_rate = self._blade_array(state.torsion_rate, "torsion_rate")
        pitch = self._per_blade(state.pitch, "pitch")
        pitch_rate = self._per_blade(state.pitch_rate, "pitch_rate")

        aero = self.turbine.blade_aero
        prebend = np.interp(sec.span, aero.span, aero.prebend)
        sweep = np.interp(sec.span, aero.span, aero.sweep)
        # AeroDyn's aerodynamic-centre offsets are given at zero pitch and turn with the pitch about -z_c
        cth, sth = np.cos(pitch)[:, None], np.sin(pitch)[:, None]
        acx, acy = aerodynamic_centre_offsets(prebend[None, :], sweep[None, :], pitch[:, None])
        ox = acx + flap                                                  # (B, n) along x_c
        oy = acy + edge                                                  # along y_c
        dox = pitch_rate[:, None] * (sweep[None, :] * cth - prebend[None, :] * sth)
        doy = -pitch_rate[:, None] * (sweep[None, :] * sth + prebend[None, :] * cth)
        pos = (apex[None, None, :] + sec.dist[None, :, None] * zc[:, None, :]
               + ox[..., None] * xc[:, None, :] + oy[..., None] * yc[:, None, :])
        # deflected frame: the pitch axis tilts with the slopes of the deflection
        if state.flap is not None or state.edge is not None or aero.prebend.any() or aero.sweep.any():
            sx = np.gradient(ox, sec.span, axis=1)
            sy = np.gradient(oy, sec.span, axis=1)
            eb = unit(zc[:, None, :] + sx[..., None] * xc[:, None, :] + sy[..., None] * yc[:, None, :])
            en = unit(xc[:, None, :] - np.sum(xc[:, None, :] * eb, axis=-1, keepdims=True) * eb)
        else:
            eb = np.broadcast_to(zc[:, None, :], (B, n, 3))
            en = np.broadcast_to(xc[:, None, :], (B, n, 3))
        et = -np.cross(eb, en)                                           # -(y_c) = direction of rotation
        v_blade = (np.cross(omega_r * e_s, pos - apex) + (flap_rate + dox)[..., None] * xc[:, None, :]
                   + (edge_rate + doy)[..., None] * yc[:, None, :])

        # nacelle and tower drag points
        pos_n = apex + self.nacelle_s[:, None] * e_s
        pos_t = ref + (self.tower_z[:, None] * tower_axis)
        positions = np.concatenate([pos.reshape(-1, 3), pos_n, pos_t])
        velocities = v_ref + np.cross(omega_p, positions - ref)
        velocities[self.blade] += v_blade.reshape(-1, 3)
        if state.nacelle_yaw_rate:
            ry = slice(0, self.nacelle.stop)
            velocities[ry] += np.cross(float(state.nacelle_yaw_rate) * tower_axis, positions[ry] - tower_top)
        axis = np.concatenate([eb.reshape(-1, 3), np.broadcast_to(e_s, pos_n.shape),
                               np.broadcast_to(tower_axis, pos_t.shape)])
        e_n = en.reshape(-1, 3)
        vpos = positions.copy()
        if self.velocity_offset:
            vpos[self.blade] -= self.velocity_offset * e_n
        return Kinematics(
            positions=positions, velocities=velocities, velocity_positions=vpos, axis=axis, e_n=e_n,
            e_t=et.reshape(-1, 3), e_b=eb.reshape(-1, 3), pitch=np.repeat(pitch, n), torsion=torsion.reshape(-1),
            feather_rate=(pitch_rate[:, None] + torsion_rate).reshape(-1), apex=apex, shaft=e_s,
            rotor_speed=omega_r, roots=roots, root_frames=np.stack([xc, yc, zc], axis=1), tower_top=tower_top,
            tower_axis=tower_axis, nacelle_rotation=Rn, ref=ref,
        )

    # ---------------------------------------------------------------------------------------------------- forces
    def forces(self, kin: Kinematics, u: np.ndarray, *, wind_speed: float | None = None,
               rho: float | None = None) -> PointLoads:
        """Aerodynamic force on every point from the flow velocity ``u`` (N, 3) sampled at
        ``kin.velocity_positions``.

        Blade points: the velocity triangle of :mod:`fowt.alm.aero` on U_rel = u - v_point, f = 1/2 rho |W|^2 c
        dr F (cl e_L + cd e_D) with the tip/hub factor F. wind_speed: the free-stream (undisturbed) speed of
        Shen's tip-speed ratio Omega R / V, required with ``tip_loss=TipLoss.SHEN`` (InputError without it; for other
        tip losses it only sets the reported ``tsr``, by default from the mean axial relative velocity).
        rho: default turbine.rho_air.
        """
        u = np.asarray(u, dtype=float)
        if u.shape != (self.n_points, 3):
            raise InputError("u", f"array of shape {u.shape}", f"({self.n_points}, 3) flow velocities")
        if not np.isfinite(u).all():
            i = int(np.argmax(~np.isfinite(u).all(axis=1)))
            raise InputError(f"u[{i}]", u[i].tolist(), "a finite flow velocity (m/s)")
        rho = self.turbine.rho_air if rho is None else float(rho)
        g = self.geometry
        B = self.n_blades
        sec = self.sections
        rel = u - kin.velocities
        rb = rel[self.blade]
        ua = np.einsum("ij,ij->i", rb, kin.e_n)
        ut = -np.einsum("ij,ij->i", rb, kin.e_t)
        dist = np.tile(sec.dist, B)
        if wind_speed is None:
            if self.tip_loss is TipLoss.SHEN:
                # the sampled axial velocity is the induced one (~2/3 of the free stream at rated): a TSR from it
                # biases Shen's F1 (thrust and power -8 % at rated), so the free-stream speed must be given
                raise InputError("wind_speed", None, "the free-stream reference speed (m/s) for Shen's tip-speed "
                                 "ratio (tip_loss='shen')")
            u_ref = max(float(np.mean(ua)), 1e-6)
        else:
            u_ref = float(wind_speed)
            if not np.isfinite(u_ref) or u_ref <= 0:
                raise InputError("wind_speed", wind_speed, "a wind speed > 0 m/s")
        tsr = abs(kin.rotor_speed) * g.tip_radius / u_ref

        def factor(phi):
            f = np.ones_like(phi)
            if self.tip_loss is TipLoss.SHEN:
                f = f * tip_loss_shen(dist, phi, B, g.tip_radius, tsr)
            elif self.tip_loss is TipLoss.PRANDTL:
                f = f * tip_loss_prandtl(dist, phi, B, g.tip_radius)
            if self.hub_loss:
                f = f * hub_loss_prandtl(dist, phi, B, g.hub_radius)
            return f

        chord = np.tile(sec.chord, B)
        torsion = kin.torsion
        if self.pitch_rate_effect:
            w = np.sqrt(ua * ua + ut * ut)
            torsion = torsion + kin.feather_rate * self._rate_arm(kin) / np.maximum(w, 1e-6)
        loads = section_loads(ua, ut, chord, kin.pitch, np.tile(sec.twist, B), np.tile(sec.airfoil, B),
                              self.table, rho, torsion=torsion, factor=factor)
        dr = np.tile(sec.dr, B)
        force = np.zeros((self.n_points, 3))
        force[self.blade] = (loads.fn * dr)[:, None] * kin.e_n + (loads.ft * dr)[:, None] * kin.e_t
        # drag points
        d = slice(self.blade.stop, self.n_points)
        rd = rel[d]
        ax = kin.axis[d]
        u_ax = np.einsum("ij,ij->i", rd, ax)
        u_perp = rd - u_ax[:, None] * ax
        q = 0.5 * rho * self._cd[d]
        force[d] = (q * self._area_axial[d] * np.abs(u_ax) * u_ax)[:, None] * ax + \
            (q * self._area_cross[d] * np.linalg.norm(u_perp, axis=1))[:, None] * u_perp
        return PointLoads(force=force, sections=loads, u_axial=ua, u_tangential=ut, tsr=tsr)

    def pitch_axis_moment(self, kin: Kinematics, loads: PointLoads, rho: float | None = None) -> np.ndarray:
        """Aerodynamic moment per unit span about each blade point's pitch axis (B * n,), positive to feather
        (N m/m): the airfoil pitching moment plus the sectional force at the pitched aerodynamic-centre offset
        (:func:`fowt.alm.aero.pitch_axis_moment`); times ``sections.dr`` it is the beams' torsion load."""
        rho = self.turbine.rho_air if rho is None else float(rho)
        sec, aero, B = self.sections, self.turbine.blade_aero, self.n_blades
        ox, oy = aerodynamic_centre_offsets(np.tile(np.interp(sec.span, aero.span, aero.prebend), B),
                                            np.tile(np.interp(sec.span, aero.span, aero.sweep), B), kin.pitch)
        s = loads.sections
        chord = np.tile(sec.chord, B)
        m = pitch_axis_moment(s.fn, s.ft, s.cm, s.w2, chord, rho, ox, oy)
        if self.pitch_rate_effect:
            m = m + pitch_rate_moment(chord, s.w2, rho, self._rate_arm(kin), kin.feather_rate)
        return m

    def _rate_arm(self, kin: Kinematics) -> np.ndarray:
        """(B * n,) chordwise distance from each pitch axis to its 3/4-chord point (m), at the pitched AC
        offsets and the section's feather angle twist + pitch + torsion (:func:`three_quarter_chord_arm`)."""
        sec, aero, B = self.sections, self.turbine.blade_aero, self.n_blades
        ox, oy = aerodynamic_centre_offsets(np.tile(np.interp(sec.span, aero.span, aero.prebend), B),
                                            np.tile(np.interp(sec.span, aero.span, aero.sweep), B), kin.pitch)
        return three_quarter_chord_arm(np.tile(sec.chord, B), np.tile(sec.twist, B) + kin.pitch + kin.torsion,
                                       ox, oy)

    # ------------------------------------------------------------------------------------------------- integrals
    def integrals(self, kin: Kinematics, loads: PointLoads) -> RotorIntegrals:
        """Thrust, torque, power, blade-root, low-speed-shaft and yaw moments (see :class:`RotorIntegrals`)."""
        B, n = self.n_blades, self.n_per_blade
        fb = loads.force[self.blade]
        xb = kin.positions[self.blade]
        m_apex = np.cross(xb - kin.apex, fb)
        lss = m_apex.sum(axis=0)
        torque = float(lss @ kin.shaft)
        rotor_force = fb.sum(axis=0)
        # blade-root moments in the coned frame of each blade
        m_root = np.cross(xb - np.repeat(kin.roots, n, axis=0), fb).reshape(B, n, 3).sum(axis=1)
        oop = np.einsum("bj,bj->b", m_root, kin.root_frames[:, 1])
        ip = np.einsum("bj,bj->b", m_root, kin.root_frames[:, 0])
        ry = slice(0, self.nacelle.stop)
        m_yaw = np.cross(kin.positions[ry] - kin.tower_top, loads.force[ry]).sum(axis=0)
        return RotorIntegrals(
            thrust=float(rotor_force @ kin.shaft), thrust_x=float(rotor_force[0]), torque=torque,
            power=torque * kin.rotor_speed, root_out_of_plane=oop, root_in_plane=ip, lss_moment=lss,
            yaw_moment=float(m_yaw @ kin.tower_axis), rotor_force=rotor_force,
            total_force=loads.force.sum(axis=0),
        )

    def load_about(self, kin: Kinematics, loads: PointLoads, point, which: str = "all"
                   ) -> tuple[np.ndarray, np.ndarray]:
        """Total force (3,) and moment (3,) about ``point`` (earth frame) of the ``which`` points: "all",
        "blades", "nacelle", "tower" or "rotor_nacelle" -- e.g. the aerodynamic load on the platform equations."""
        sel = {"all": slice(0, self.n_points), "blades": self.blade, "nacelle": self.nacelle, "tower": self.tower,
               "rotor_nacelle": slice(0, self.nacelle.stop)}.get(which)
        if sel is None:
            raise InputError("which", which, "'all', 'blades', 'nacelle', 'tower' or 'rotor_nacelle'")
        p = np.asarray(point, dtype=float)
        f = loads.force[sel]
        return f.sum(axis=0), np.cross(kin.positions[sel] - p, f).sum(axis=0)

    # ------------------------------------------------------------------------------------------------ smearing
    def kernel_report(self, eps, cell_size) -> dict:
        """eps/dx and eps/c (blade chord, drag-point width) ranges: Martinez-Tossas et al. (2015) recommend
        eps/c about 0.25 for the optimum kernel, and eps/dx >= 2 for a resolved Gaussian (Troldborg 2008)."""
        eps = np.broadcast_to(np.asarray(eps, dtype=float), (self.n_points,))
        dx = np.broadcast_to(np.asarray(cell_size, dtype=float), (self.n_points,))
        b = self.blade
        return {"eps_over_dx_min": float(np.min(eps / dx)), "eps_over_dx_max": float(np.max(eps / dx)),
                "eps_over_chord_min": float(np.min(eps[b] / self.width[b])),
                "eps_over_chord_max": float(np.max(eps[b] / self.width[b]))}

    def induced_velocity(self, kin: Kinematics, bem_result, wind_speed: float) -> np.ndarray:
        """Induced velocity (N, 3) at the velocity points from a BEM solution on the same blade sections
        (engineering mode, no CFD): -a V_n e_n - a' Omega r e_t on the blade points, zero on drag points.
        V_n is BEM's normal wind component V cos(tilt) cos(precone)."""
        if bem_result.a.shape != (self.n_per_blade,):
            raise InputError("bem_result", f"{bem_result.a.size} sections", f"{self.n_per_blade} (n_per_blade)")
        g = self.geometry
        vn = wind_speed * np.cos(g.shaft_tilt) * np.cos(g.precone)
        a = np.tile(bem_result.a, self.n_blades)
        ap = np.tile(bem_result.ap, self.n_blades)
        r = np.tile(self.sections.radius, self.n_blades)
        out = np.zeros((self.n_points, 3))
        out[self.blade] = -(a * vn)[:, None] * kin.e_n - (ap * kin.rotor_speed * r)[:, None] * kin.e_t
        return out
