"""Thin wrappers around the compiled kernels of :mod:`fowt.alm._kernel`: constants packed once, workspaces
preallocated once, one kernel call per stage and step.

:class:`CompiledLine` serves one :class:`fowt.alm.line.ActuatorLine`: :meth:`CompiledLine.kinematics` fills a
:class:`~fowt.alm.line.Kinematics` whose arrays are views of its workspace, :meth:`CompiledLine.loads` the point
forces, section quantities, pitch-axis moments and integrated loads. The workspaces are overwritten by the next
call: copy what must outlive the step. :class:`PolarTable` packs an :class:`~fowt.alm.airfoils.AirfoilTable`
for the kernels (with the O(1) angle locator); :func:`bem_induction` is the compiled steady-BEM induction of
:func:`fowt.alm.bem.bem_rotor` (a, a', Prandtl's F per section).
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np

from fowt import _jit
from fowt.alm import _kernel as K
from fowt.alm import unsteady
from fowt.alm.line import BLADE, ActuatorLine, Kinematics
from fowt.alm.tiploss import BEM_DEFAULT, FACTORS, TipLoss
from fowt.errors import InputError

#: the compiled kernels are on (:data:`fowt._jit.KERNELS` at import; callers choose the numpy ActuatorLine
#: path when False)
AVAILABLE = K.AVAILABLE
_SIX = (6,)

#: inflow angles of the first bracket scan and of the best-effort scan (fowt.alm.bem._SCAN, _solve_phi)
_EPS_PHI = 1e-6
_SCAN = np.concatenate([[_EPS_PHI], np.geomspace(0.005, np.pi / 2, 21)])
_BEST_SCAN = np.linspace(-np.pi / 4, np.pi - _EPS_PHI, 181)
#: the kernels' tip-loss mode (FO_TIP_MODE, the BEM's ``mode``) of each factor
_TIP_MODE = {TipLoss.NONE: 0, TipLoss.PRANDTL: 1, TipLoss.SHEN: 2}


class PolarTable:
    """The polars of an AirfoilTable as kernel arrays: grid (n_alpha,), polars (n_airfoils, n_alpha, 3) of cl,
    cd, cm, and the bucket locator (:func:`fowt.alm._kernel.polar_locator`)."""

    def __init__(self, table):
        self.grid = np.ascontiguousarray(table.alpha, dtype=float)
        self.polars = np.ascontiguousarray(np.stack([table.cl, table.cd, table.cm], axis=-1), dtype=float)
        self.bucket, self.bconst = K.polar_locator(self.grid)

    @classmethod
    def of(cls, table) -> "PolarTable":
        cached = getattr(table, "_fowt_compiled", None)
        if cached is None:
            cached = cls(table)
            table._fowt_compiled = cached
        return cached


def section_constants(sections, blade_aero) -> np.ndarray:
    """(SC_SIZE, n) per-section constants: dist, span, prebend, sweep (at the sections), np.gradient's
    second-order weights on the span, chord, twist, dr, radius."""
    span = np.asarray(sections.span, dtype=float)
    n = span.size
    sc = np.zeros((K.SC_SIZE, n))
    sc[K.SC_DIST] = sections.dist
    sc[K.SC_SPAN] = span
    sc[K.SC_PREBEND] = np.interp(span, blade_aero.span, blade_aero.prebend)
    sc[K.SC_SWEEP] = np.interp(span, blade_aero.span, blade_aero.sweep)
    if n > 2:
        d1 = span[1:-1] - span[:-2]
        d2 = span[2:] - span[1:-1]
        sc[K.SC_GA, 1:-1] = -d2 / (d1 * (d1 + d2))
        sc[K.SC_GB, 1:-1] = (d2 - d1) / (d1 * d2)
        sc[K.SC_GC, 1:-1] = d1 / (d2 * (d1 + d2))
    sc[K.SC_CHORD] = sections.chord
    sc[K.SC_TWIST] = sections.twist
    sc[K.SC_DR] = sections.dr
    sc[K.SC_RADIUS] = sections.radius
    return sc


#: the compiled rotor's arrays as one record for the fused coupled step (:func:`fowt.coupling._step_kernel.
#: advance_steps`; built by :meth:`CompiledLine.fused_arrays`): the kinematics and section constants, the drag
#: points' stations and the number of nacelle points, the blades' pitch and pitch rate (B), the point workspaces
#: (points (4, N, 3): positions, velocities, velocity positions, body axis; blade_axes (3, Nb, 3); blade_state
#: (4, Nb); rotor_vectors (RV_* rows)), the airfoil index and drag data, the force options (FO_*), the polar
#: table, the outputs (forces (N, 3), section_out (SO_*, Nb), integral_out (IO_*)), the packed dynamic-stall
#: model (fowt.alm.unsteady) and the flexible tower's kinematics vector (TW_*; [0] = 0: rigid)
RotorArrays = namedtuple("RotorArrays", (
    "kinematics_const", "section_const", "drag_stations", "n_nacelle", "pitch", "pitch_rate", "points",
    "blade_axes", "blade_state", "rotor_vectors", "airfoil", "drag", "force_options", "polar_grid",
    "polar_bucket", "polar_bconst", "polars", "forces", "section_out", "integral_out", "stall_state",
    "stall_params", "stall_table", "stall_control", "tower_kinematics"))


class CompiledLine:
    """Compiled kinematics and loads of one :class:`ActuatorLine` (see the module docstring).

    monitor_offset (3,): the inflow monitor point is ``apex - monitor_offset``.
    """

    K = K  # the kernel module (its layout constants name the workspace rows)

    def __init__(self, line: ActuatorLine, monitor_offset=(0.0, 0.0, 0.0)):
        _jit.refuse_without_kernels("compiled", True, "the numpy path, compiled=False")
        if line.n_per_blade < 2:
            raise InputError("n_per_blade", line.n_per_blade, ">= 2 blade points for the compiled path")
        self.line = line
        t, g = line.turbine, line.geometry
        B, n, N = line.n_blades, line.n_per_blade, line.n_points
        nb = B * n
        self.n_blades, self.n_per_blade, self.n_points, self.n_blade_points = B, n, N, nb
        aero = t.blade_aero
        kc = np.zeros(K.KC_SIZE)
        kc[K.KC_TOWER_TOP] = g.tower_top_elevation
        kc[K.KC_TILT] = g.shaft_tilt
        kc[K.KC_PRECONE] = g.precone
        kc[K.KC_HUB_RADIUS] = g.hub_radius
        kc[K.KC_HUB_X:K.KC_HUB_Z + 1] = np.asarray(g.hub_centre, dtype=float)
        kc[K.KC_VOFFSET] = line.velocity_offset
        kc[K.KC_TOWER_BASE] = t.tower.base_elevation
        kc[K.KC_MON_X:K.KC_MON_Z + 1] = np.asarray(monitor_offset, dtype=float)
        kc[K.KC_DEFLECTED_ALWAYS] = float(bool(np.any(aero.prebend) or np.any(aero.sweep)))
        self.kc = kc
        self.sc = section_constants(line.sections, aero)
        self.airfoil = np.ascontiguousarray(line.sections.airfoil, dtype=np.int64)
        self.drag_s = np.ascontiguousarray(np.concatenate([line.nacelle_s, line.tower_z]), dtype=float)
        self.n_nacelle = int(line.nacelle_s.size)
        d = slice(nb, N)
        self.drag = np.ascontiguousarray(np.stack([line._cd[d], line._area_axial[d], line._area_cross[d]]))
        self.table = PolarTable.of(line.table)
        self.fo = np.zeros(K.FO_SIZE)
        self.fo[K.FO_TIP_MODE] = _TIP_MODE[line.tip_loss]
        self.fo[K.FO_HUB_LOSS] = float(line.hub_loss)
        self.fo[K.FO_RATE_EFFECT] = float(line.pitch_rate_effect)
        self.fo[K.FO_TIP_RADIUS] = g.tip_radius
        self.fo[K.FO_HUB_RADIUS] = g.hub_radius
        self.zero = np.zeros((B, n))
        self.pitch = np.zeros(B)
        self.pitch_rate = np.zeros(B)
        self._pitch_rate_set = False
        #: the flexible tower's kinematics vector (K.TW_* layout; a view of the platform step's state when the
        #: tower is flexible: fowt.coupling.platform_slot); [0]: the rigid tower
        self.tw = np.zeros(1)
        # workspaces
        self.pts = np.zeros((4, N, 3))
        self.bv = np.zeros((3, nb, 3))
        self.bs = np.zeros((4, nb))
        self.rv = np.zeros((K.rv_size(B), 3))
        self.force = np.zeros((N, 3))
        self.so = np.zeros((K.SO_SIZE, nb))
        self.io = np.zeros(K.io_size(B))
        #: the packed dynamic-stall model (fowt.alm.unsteady: state, constants, tables, control); off by default
        self.ua = unsteady.off()
        rv = self.rv
        r0 = K.RV_ROOTS
        #: the Kinematics whose arrays are views of the workspace (rotor_speed set per call)
        self.kin = Kinematics(
            positions=self.pts[0], velocities=self.pts[1], velocity_positions=self.pts[2], axis=self.pts[3],
            e_n=self.bv[0], e_t=self.bv[1], e_b=self.bv[2], pitch=self.bs[0], torsion=self.bs[1],
            feather_rate=self.bs[2], apex=rv[K.RV_APEX], shaft=rv[K.RV_SHAFT], rotor_speed=0.0,
            roots=rv[r0:r0 + B], root_frames=rv[r0 + B:r0 + 4 * B].reshape(B, 3, 3),
            tower_top=rv[K.RV_TOWER_TOP], tower_axis=rv[K.RV_TOWER_AXIS],
            nacelle_rotation=rv[K.RV_RN:K.RV_RN + 3], ref=rv[K.RV_REF])
        self.gravity = rv[r0 + 4 * B:r0 + 5 * B]
        self.monitor = rv[K.RV_MONITOR]
        self.hub_velocity = rv[K.RV_HUB_VEL]
        self.tower_base = rv[K.RV_TOWER_BASE]
        self.mean_torsion = self.bs[3, :n]
        so = self.so
        self.flap = so[K.SO_FLAP].reshape(B, n)
        self.edge = so[K.SO_EDGE].reshape(B, n)
        self.torsion_load = so[K.SO_TORSION].reshape(B, n)
        self.aoa = so[K.SO_ALPHA].reshape(B, n)
        self.platform_load = self.io[K.IO_LOAD_F:K.IO_LOAD_F + 6]

    def fused_arrays(self) -> RotorArrays:
        """This rotor's arrays for the fused coupled step (views: the kernel works in this rotor's workspaces)."""
        t = self.table
        return RotorArrays(self.kc, self.sc, self.drag_s, self.n_nacelle, self.pitch, self.pitch_rate, self.pts,
                           self.bv, self.bs, self.rv, self.airfoil, self.drag, self.fo, t.grid, t.bucket, t.bconst,
                           t.polars, self.force, self.so, self.io, *self.ua, self.tw)

    # ------------------------------------------------------------------------------------------------ stages
    def kinematics(self, pose, vel, azimuth, rotor_speed, pitch, deform=None, *, pitch_rate=0.0,
                   nacelle_yaw=0.0, nacelle_yaw_rate=0.0) -> Kinematics:
        """Fill the workspace; deform: dict of (B, n) flap, edge, torsion and their rates (or None).
        Returns the (shared) Kinematics; InputError on non-finite or malformed input."""
        self.pitch[:] = pitch
        if pitch_rate.__class__ is not float or pitch_rate != 0.0 or self._pitch_rate_set:
            self.pitch_rate[:] = pitch_rate
            self._pitch_rate_set = pitch_rate.__class__ is not float or pitch_rate != 0.0
        if deform is None:
            f = e = t = fr = er = tr = self.zero
        else:
            f, e, t = deform["flap"], deform["edge"], deform["torsion"]
            fr, er, tr = deform["flap_rate"], deform["edge_rate"], deform["torsion_rate"]
        pose = np.asarray(pose, dtype=float)
        vel = np.asarray(vel, dtype=float)
        if pose.shape != _SIX or vel.shape != _SIX:
            raise InputError("platform_pose / platform_velocity", f"shapes {pose.shape}, {vel.shape}", "(6,) each")
        if f.ndim != 2 or e.ndim != 2 or t.ndim != 2 or fr.ndim != 2 or er.ndim != 2 or tr.ndim != 2:
            raise InputError("deform", "arrays of other dimension", f"shape {self.zero.shape} (blades x points)")
        try:
            rc = K.rotor_kinematics(self.kc, self.sc, self.drag_s, self.n_nacelle, pose, vel, float(azimuth),
                                    float(rotor_speed), float(nacelle_yaw), float(nacelle_yaw_rate), self.pitch,
                                    self.pitch_rate, f, e, t, fr, er, tr, self.pts, self.bv, self.bs, self.rv,
                                    self.tw)
        except TypeError:
            raise InputError("deform", f"arrays of dtypes {[a.dtype for a in (f, e, t, fr, er, tr)]}",
                             "float arrays (blades x points)") from None
        if rc == 2 and self.tw[K.TW_ON] != 0.0 and self.tw.size < K.TW_PHI + 4 * (self.n_points - self.n_blade_points
                                                                                 - self.n_nacelle):
            raise InputError("tw", f"{self.tw.size} values", "the flexible tower's shapes at every tower point "
                             "(fowt.coupling.flexible_tower.TowerCoupling built with the rotor's tower points)")
        if rc == 2:
            raise InputError("deform", f"arrays of shapes {[a.shape for a in (f, e, t, fr, er, tr)]}",
                             f"shape {self.zero.shape} (blades x points)")
        if rc:
            self._raise_kinematics(pose, vel, azimuth, rotor_speed, pitch, deform, pitch_rate, nacelle_yaw,
                                   nacelle_yaw_rate)
        object.__setattr__(self.kin, "rotor_speed", float(rotor_speed))
        return self.kin

    def _raise_kinematics(self, pose, vel, azimuth, rotor_speed, pitch, deform, pitch_rate, yaw, yaw_rate):
        """The numpy path names the bad input (InputError)."""
        from fowt.alm.line import RotorState

        d = deform or {}
        self.line.kinematics(RotorState(azimuth=azimuth, rotor_speed=rotor_speed, pitch=pitch,
                                        pitch_rate=pitch_rate, platform_pose=pose, platform_velocity=vel,
                                        nacelle_yaw=yaw, nacelle_yaw_rate=yaw_rate, **d))
        raise InputError("rotor state", "non-finite values", "finite pose, velocity, speeds and deflections")

    def enable_dynamic_stall(self, constants: dict | None = None) -> None:
        """Switch the Hansen-Gaunaa-Madsen dynamic-stall model (:mod:`fowt.alm.unsteady`) on for the blade
        points, with the polars' AeroDyn UA constants (``constants`` overrides them); its time is
        ``self.ua[3][unsteady.CTL_T]``, set by the caller before each :meth:`loads`."""
        ua = unsteady.pack(self.line.turbine.polars, self.table.grid, self.n_blade_points, constants)
        if not ua[1][:, unsteady.P_ON].any():
            raise InputError("aero.dynamic_stall", "hgm", "polars with AeroDyn UA constants (InclUAdata true, "
                             "C_nalpha > 0) for at least one blade airfoil")
        self.ua = ua

    def loads(self, u, *, rho: float, wind_speed: float | None = None) -> None:
        """Forces, section quantities, pitch-axis moments and integrals at the flow velocities ``u`` (N, 3)
        for the kinematics of the last :meth:`kinematics` call (results in the workspace)."""
        u = np.asarray(u, dtype=float)
        if u.shape != (self.n_points, 3):
            raise InputError("u", f"array of shape {u.shape}", f"({self.n_points}, 3) flow velocities")
        fo = self.fo
        if wind_speed is None:
            if self.line.tip_loss is TipLoss.SHEN:
                raise InputError("wind_speed", None, "the free-stream reference speed (m/s) for Shen's tip-speed "
                                 "ratio (tip_loss='shen')")
            fo[K.FO_WIND] = -1.0
        else:
            w = float(wind_speed)
            if not math.isfinite(w) or w <= 0:
                raise InputError("wind_speed", wind_speed, "a wind speed > 0 m/s")
            fo[K.FO_WIND] = w
        fo[K.FO_RHO] = rho
        t = self.table
        rc = K.rotor_forces(self.sc, self.airfoil, self.drag, fo, t.grid, t.bucket, t.bconst, t.polars,
                            self.n_nacelle, self.kin.rotor_speed, self.pts, self.bv, self.bs, self.rv, u,
                            self.force, self.so, self.io, *self.ua)
        if rc >= 0:
            raise InputError(f"u[{rc}]", u[rc].tolist(), "a finite flow velocity (m/s)")


def bem_induction(sections, table, n_blades: int, tip_radius: float, hub_radius: float, wind_speed: float,
                  rotor_speed: float, pitch: float, *, shaft_tilt: float = 0.0, precone: float = 0.0,
                  yaw: float = 0.0, twist_offset=None, tip_loss: TipLoss = BEM_DEFAULT, hub_loss: bool = True,
                  sc: np.ndarray | None = None, out: np.ndarray | None = None,
                  cache: np.ndarray | None = None) -> np.ndarray:
    """Compiled steady-BEM induction of :func:`fowt.alm.bem.bem_rotor` (same residual, scan, brackets and
    Illinois iteration): returns out (5, n) = a, a', F (Prandtl tip x hub), phi, converged (1/0). ``cache``: the
    rotor's :func:`bem_scan_cache` (the residual's geometry-only part at the scan angles; same result, faster
    repeated solves)."""
    n = len(sections)
    if sc is None:
        sc = np.zeros((K.SC_SIZE, n))
        sc[K.SC_DIST] = sections.dist
        sc[K.SC_CHORD] = sections.chord
    twist = np.asarray(sections.twist, dtype=float)
    if twist_offset is not None:
        off = np.asarray(twist_offset, dtype=float)
        if off.shape != twist.shape or not np.isfinite(off).all():
            raise InputError("twist_offset", f"array of shape {off.shape}", f"{twist.size} finite section twists (rad)")
        twist = twist + off
    twist = twist + float(pitch)
    V, W = float(wind_speed), float(rotor_speed)
    vx = float(np.float64(V) * np.cos(yaw) * np.cos(shaft_tilt) * np.cos(precone))
    vy = np.maximum(W * np.asarray(sections.radius, dtype=float), 1e-9 * max(vx, 1.0))
    tsr = W * tip_radius / V
    mode = _TIP_MODE[TipLoss.check(tip_loss, allowed=FACTORS)]
    t = PolarTable.of(table)
    if out is None:
        out = np.zeros((5, n))
    K.bem_induction(sc, twist, np.ascontiguousarray(sections.airfoil, dtype=np.int64), vx, vy, int(n_blades),
                    float(tip_radius), float(hub_radius), mode, bool(hub_loss), tsr, t.grid, t.bucket, t.bconst,
                    t.polars, _SCAN, _BEST_SCAN, 1e-10, 100, out, _NO_CACHE if cache is None else cache)
    return out


_NO_CACHE = np.zeros((0, 0, 3))


def bem_scan_cache(sc: np.ndarray, n_blades: int, tip_radius: float, hub_radius: float,
                   tip_loss: TipLoss = BEM_DEFAULT, hub_loss: bool = True) -> np.ndarray:
    """The (n, n_scan, 3) scan cache of :func:`bem_induction` for section constants ``sc`` (sin, cos and the
    Prandtl tip x hub loss at every scan angle of every section)."""
    mode = _TIP_MODE[TipLoss.check(tip_loss, allowed=FACTORS)]
    cache = np.empty((sc.shape[1], _SCAN.size, 3))
    K.bem_scan_cache(sc, _SCAN, int(n_blades), float(tip_radius), float(hub_radius), mode, bool(hub_loss), cache)
    return cache


__all__ = ["AVAILABLE", "BLADE", "CompiledLine", "PolarTable", "RotorArrays", "bem_induction", "bem_scan_cache",
           "section_constants"]
