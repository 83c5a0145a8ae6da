"""Steady blade-element momentum (BEM) rotor, vectorised over sections and operating points.

The induction is found from a single residual in the inflow angle phi, solved by a bracketed root finder
in the three regions of Ning (2014, "A simple solution method for the blade element momentum equations with
guaranteed convergence", Wind Energy 17:1327): momentum/empirical (0, pi/2], propeller brake [-pi/4, 0) and
(pi/2, pi). Prandtl tip and hub losses (Glauert), Buhl's (2005, NREL/TP-500-36834) high-induction correction,
drag included in the induction, an azimuth-averaged rotor (precone, shaft tilt and yaw enter through the
normal wind component V cos(yaw) cos(tilt) cos(precone), as in Ning's CCBlade). With ``tip_loss=TipLoss.SHEN`` the
Shen et al. (2005) factor F1 multiplies the force coefficients while Prandtl's F stays in the momentum balance.

The velocity triangle and blade-element forces are those of :mod:`fowt.alm.aero` (shared with the actuator
line); the sections default to the actuator-line blade points of :mod:`fowt.alm.blade`.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from fowt.alm.aero import (aerodynamic_centre_offsets, angle_of_attack, normal_tangential_coefficients,
                           pitch_axis_moment, section_loads)
from fowt.alm.airfoils import airfoil_table
from fowt.alm.blade import BladeSections, blade_sections
from fowt.alm.tiploss import BEM_DEFAULT, FACTORS, TipLoss, hub_loss_prandtl, tip_loss_prandtl, tip_loss_shen
from fowt.cases.turbine import Turbine
from fowt.errors import InputError

_EPS_PHI = 1e-6
_TOL = 1e-10
_MAXITER = 100


class BEMConvergenceWarning(RuntimeWarning):
    """Some BEM sections had no bracketed solution of the phi residual; their values are best-effort."""


@dataclass(frozen=True, eq=False)
class BEMResult:
    """Steady BEM solution of a rotor at one operating point.

    Integrals: power [W], thrust [N, along the shaft], torque [N m], cp, ct, tsr; root_flap_moment and
    root_edge_moment [N m] per blade (moments about the blade root of the out-of-plane force, positive bending
    the tip downwind, and of the in-plane force, positive along the rotation).
    Per section (arrays of length n_sections): r [m, radius from the rotor axis], dr [m, element length along
    the pitch axis], chord [m], alpha, phi [rad], a, ap, fn [N/m per unit span, normal to the rotor plane,
    downwind positive], ft [N/m, in the rotor plane, positive in the direction of rotation], cl, cd, cm,
    w2 [m^2/s^2, |U_rel|^2 of the velocity triangle], pitch_moment [N m/m, aerodynamic moment about the pitch
    axis, positive to feather: airfoil pitching moment plus the force at the aerodynamic-centre offsets,
    :func:`fowt.alm.aero.pitch_axis_moment`], tip_loss (momentum factor F), section_converged. ``converged`` is
    True when every section converged.
    """

    power: float
    thrust: float
    torque: float
    cp: float
    ct: float
    tsr: float
    r: np.ndarray
    dr: np.ndarray
    chord: np.ndarray
    alpha: np.ndarray
    phi: np.ndarray
    a: np.ndarray
    ap: np.ndarray
    fn: np.ndarray
    ft: np.ndarray
    cl: np.ndarray
    cd: np.ndarray
    tip_loss: np.ndarray
    section_converged: np.ndarray
    converged: bool
    root_flap_moment: float
    root_edge_moment: float
    wind_speed: float
    rotor_speed: float
    pitch: float
    cm: np.ndarray | None = None
    w2: np.ndarray | None = None
    pitch_moment: np.ndarray | None = None


def _buhl(k, F):
    g1 = 2.0 * F * k - (10.0 / 9.0 - F)
    g2 = np.maximum(2.0 * F * k - F * (4.0 / 3.0 - F), 0.0)
    g3 = 2.0 * F * k - (25.0 / 9.0 - 2.0 * F)
    small = np.abs(g3) < 1e-6
    with np.errstate(divide="ignore", invalid="ignore"):
        a = np.where(small, 1.0 - 1.0 / (2.0 * np.sqrt(np.maximum(g2, 1e-300))), (g1 - np.sqrt(g2)) / g3)
    return a


class _Rotor:
    """Everything the residual needs, broadcast to one shape (..., n_sections)."""

    def __init__(self, table, n_blades, dist, chord, twist_total, airfoil, vx, vy, tip_radius, hub_radius,
                 tip_loss, hub_loss, tsr):
        self.table = table
        self.B = n_blades
        self.dist = dist
        self.chord = chord
        self.twist = twist_total
        self.airfoil = airfoil
        self.vx = vx
        self.vy = vy
        self.lam = vy / vx
        self.sigma = n_blades * chord / (2.0 * np.pi * dist)
        self.R = tip_radius
        self.Rh = hub_radius
        self.tip_loss = tip_loss
        self.hub_loss = hub_loss
        self.tsr = tsr

    def expanded(self) -> "_Rotor":
        """The same rotor with a trailing axis on every array (to evaluate many phi per section at once)."""
        e = lambda x: np.asarray(x)[..., None]  # noqa: E731
        return _Rotor(self.table, self.B, e(self.dist), e(self.chord), e(self.twist), e(self.airfoil), e(self.vx),
                      e(self.vy), self.R, self.Rh, self.tip_loss, self.hub_loss, e(self.tsr))

    def factors(self, phi):
        """(F, F1): Prandtl's tip x hub loss of the momentum balance, and the factor on the force
        coefficients (1, or Shen's F1 with ``tip_loss=TipLoss.SHEN``)."""
        F = np.ones_like(phi)
        F1 = np.ones_like(phi)
        if self.tip_loss is not TipLoss.NONE:
            F = F * tip_loss_prandtl(self.dist, phi, self.B, self.R)
            if self.tip_loss is TipLoss.SHEN:
                F1 = tip_loss_shen(self.dist, phi, self.B, self.R, self.tsr)
        if self.hub_loss:
            F = F * hub_loss_prandtl(self.dist, phi, self.B, self.Rh)
        return np.maximum(F, 1e-12), F1

    def evaluate(self, phi):
        """(residual, a, ap, F) at phi."""
        F, F1 = self.factors(phi)
        alpha = angle_of_attack(phi, 0.0, self.twist)
        cl, cd = self.table.lift_drag(alpha, self.airfoil)
        cn, ct = normal_tangential_coefficients(cl, cd, phi)
        s, c = np.sin(phi), np.cos(phi)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            k = self.sigma * cn * F1 / (4.0 * F * s * s)
            kp = self.sigma * ct * F1 / (4.0 * F * s * c)
            a = np.where(k <= 2.0 / 3.0, k / (1.0 + k), _buhl(k, F))
            a = np.where(phi > 0, a, np.where(k > 1.0, k / (k - 1.0), 0.0))
            ap = kp / (1.0 - kp)
            res = np.where(phi > 0, s / (1.0 - a) - c / self.lam * (1.0 - kp),
                           s * (1.0 - k) - c / self.lam * (1.0 - kp))
        return res, a, ap, F


#: inflow angles scanned for the first sign change of the residual in (0, pi/2] (tightens Ning's bracket)
_SCAN = np.concatenate([[_EPS_PHI], np.geomspace(0.005, np.pi / 2, 21)])


def _solve_phi(rotor: _Rotor, shape):
    """Bracketed Illinois (modified regula falsi) solve of the residual, vectorised over all sections.

    Ning's momentum/empirical bracket (0, pi/2] is first narrowed to the first sign change on a scan of 22
    angles (one vectorised evaluation); the propeller-brake [-pi/4, 0) and (pi/2, pi) regions follow where it
    holds no root."""
    res = rotor.expanded().evaluate(np.broadcast_to(_SCAN, shape + _SCAN.shape))[0]
    change = np.isfinite(res[..., :-1]) & np.isfinite(res[..., 1:]) & (res[..., :-1] * res[..., 1:] <= 0)
    ok = change.any(axis=-1)
    first = np.argmax(change, axis=-1)
    lo = np.where(ok, _SCAN[first], _EPS_PHI)
    hi = np.where(ok, _SCAN[np.minimum(first + 1, _SCAN.size - 1)], np.pi / 2)
    f_lo = np.take_along_axis(res, first[..., None], axis=-1)[..., 0]
    f_hi = np.take_along_axis(res, np.minimum(first + 1, _SCAN.size - 1)[..., None], axis=-1)[..., 0]
    if not ok.all():
        # propeller-brake region
        lo2, hi2 = np.full(shape, -np.pi / 4), np.full(shape, -_EPS_PHI)
        g_lo, g_hi = rotor.evaluate(lo2)[0], rotor.evaluate(hi2)[0]
        ok2 = ~ok & np.isfinite(g_lo) & np.isfinite(g_hi) & (g_lo * g_hi <= 0)
        lo, hi = np.where(ok2, lo2, lo), np.where(ok2, hi2, hi)
        f_lo, f_hi = np.where(ok2, g_lo, f_lo), np.where(ok2, g_hi, f_hi)
        ok = ok | ok2
    if not ok.all():
        lo3, hi3 = np.full(shape, np.pi / 2), np.full(shape, np.pi - _EPS_PHI)
        g_lo, g_hi = rotor.evaluate(lo3)[0], rotor.evaluate(hi3)[0]
        ok3 = ~ok & np.isfinite(g_lo) & np.isfinite(g_hi) & (g_lo * g_hi <= 0)
        lo, hi = np.where(ok3, lo3, lo), np.where(ok3, hi3, hi)
        f_lo, f_hi = np.where(ok3, g_lo, f_lo), np.where(ok3, g_hi, f_hi)
        ok = ok | ok3
    bracketed = ok

    side = np.zeros(shape, dtype=int)
    done = ~bracketed | (f_lo == 0) | (f_hi == 0)
    x = np.where(f_lo == 0, lo, hi)
    for _ in range(_MAXITER):
        if done.all():
            break
        active = ~done
        with np.errstate(divide="ignore", invalid="ignore"):
            xn = (lo * f_hi - hi * f_lo) / (f_hi - f_lo)
        xn = np.where(np.isfinite(xn) & (xn > np.minimum(lo, hi)) & (xn < np.maximum(lo, hi)), xn,
                      0.5 * (lo + hi))
        x = np.where(active, xn, x)  # finished sections keep their root
        fx = rotor.evaluate(x)[0]
        fx = np.where(np.isfinite(fx), fx, 0.0)
        same_lo = np.sign(fx) == np.sign(f_lo)
        # replace the end point with the same sign; Illinois: halve the kept end's value if kept twice
        new_lo = active & same_lo
        new_hi = active & ~same_lo
        f_hi = np.where(new_lo & (side == -1), 0.5 * f_hi, f_hi)
        f_lo = np.where(new_hi & (side == 1), 0.5 * f_lo, f_lo)
        lo = np.where(new_lo, x, lo)
        f_lo = np.where(new_lo, fx, f_lo)
        hi = np.where(new_hi, x, hi)
        f_hi = np.where(new_hi, fx, f_hi)
        side = np.where(new_lo, -1, np.where(new_hi, 1, side))
        done = done | (np.abs(hi - lo) < _TOL) | (fx == 0)
    phi = np.where(bracketed, x, np.nan)
    converged = bracketed & done
    if (~bracketed).any():
        # best effort where no bracket exists: the phi of smallest |residual| on a scan
        scan = np.linspace(-np.pi / 4, np.pi - _EPS_PHI, 181)
        best = np.full(shape, np.inf)
        for p in scan:
            r = np.abs(rotor.evaluate(np.full(shape, p))[0])
            r = np.where(np.isfinite(r), r, np.inf)
            better = (r < best) & ~bracketed
            phi = np.where(better, p, phi)
            best = np.where(better, r, best)
        phi = np.where(np.isfinite(phi), phi, np.pi / 2)
    return phi, converged


def _prepare(turbine: Turbine, n_sections, twist_offset):
    sec = blade_sections(turbine, n_sections)
    twist = sec.twist
    if twist_offset is not None:
        off = np.asarray(twist_offset, dtype=float)
        if off.shape != twist.shape or not np.isfinite(off).all():
            raise InputError("twist_offset", f"array of shape {off.shape}",
                             f"{twist.size} finite section twists (rad)")
        twist = twist + off
    return sec, twist


def _solve(turbine, sec: BladeSections, twist, wind_speed, rotor_speed, pitch, rho, tip_loss, hub_loss, yaw):
    """Broadcast solve: wind_speed, rotor_speed, pitch are arrays of shape S; returns dict of (S + (n,))."""
    tip_loss = TipLoss.check(tip_loss, allowed=FACTORS)
    g = turbine.geometry
    V = np.asarray(wind_speed, dtype=float)[..., None]
    W = np.asarray(rotor_speed, dtype=float)[..., None]
    P = np.asarray(pitch, dtype=float)[..., None]
    shape = np.broadcast_shapes(V.shape, W.shape, P.shape, sec.span.shape)
    vx = np.broadcast_to(V * np.cos(yaw) * np.cos(g.shaft_tilt) * np.cos(g.precone), shape)
    vy = np.broadcast_to(W * sec.radius, shape)
    vy = np.maximum(vy, 1e-9 * np.maximum(vx, 1.0))  # a parked rotor: phi -> pi/2, handled by the bracket
    tsr = W * g.tip_radius / V
    rot = _Rotor(airfoil_table(turbine), g.n_blades, np.broadcast_to(sec.dist, shape),
                 np.broadcast_to(sec.chord, shape), np.broadcast_to(twist + P, shape),
                 np.broadcast_to(sec.airfoil, shape), vx, vy, g.tip_radius, g.hub_radius,
                 tip_loss, hub_loss, np.broadcast_to(tsr, shape))
    phi, conv = _solve_phi(rot, shape)
    _, a, ap, F = rot.evaluate(phi)
    a = np.where(np.isfinite(a), a, 0.0)
    ap = np.where(np.isfinite(ap), ap, 0.0)
    # loads from the shared velocity triangle, at the induced velocities
    F1 = rot.factors(phi)[1]
    loads = section_loads(vx * (1.0 - a), vy * (1.0 + ap), rot.chord, 0.0, rot.twist, rot.airfoil, rot.table,
                          rho, factor=F1)
    # the converged phi satisfies tan(phi) = vx (1 - a) / (vy (1 + a')) except in the propeller-brake region,
    # whose momentum closure differs: use the solved phi there
    if not np.allclose(loads.phi[conv], phi[conv], atol=1e-6):
        loads = _loads_at_phi(rot, phi, vx, vy, a, ap, F1, rho)
    B = g.n_blades
    fn_blade = loads.fn            # normal to the blade in the plane of blade and shaft
    fn = fn_blade * np.cos(g.precone)  # normal to the rotor plane
    ft = loads.ft
    dr = sec.dr
    thrust = B * np.sum(fn * dr, axis=-1)
    torque = B * np.sum(ft * sec.radius * dr, axis=-1)
    power = torque * W[..., 0]
    area = np.pi * g.tip_radius ** 2
    qdyn = 0.5 * rho * V[..., 0] ** 2 * area
    aero = turbine.blade_aero
    ox, oy = aerodynamic_centre_offsets(np.interp(sec.span, aero.span, aero.prebend),
                                        np.interp(sec.span, aero.span, aero.sweep), P)
    # about the coned pitch axis: the force normal to the blade (fn_blade, along x_c) and ft
    moment = pitch_axis_moment(fn_blade, ft, loads.cm, loads.w2, rot.chord, rho, ox, oy)
    return dict(
        power=power, thrust=thrust, torque=torque, cp=power / (qdyn * V[..., 0]), ct=thrust / qdyn,
        cq=torque / (qdyn * g.tip_radius), tsr=tsr[..., 0], alpha=loads.alpha, phi=phi, a=a, ap=ap, fn=fn,
        ft=ft, cl=loads.cl, cd=loads.cd, cm=loads.cm, w2=loads.w2, pitch_moment=moment, F=F, conv=conv,
        root_flap=np.sum(fn_blade * sec.span * dr, axis=-1), root_edge=np.sum(ft * sec.span * dr, axis=-1),
    )


def _loads_at_phi(rot, phi, vx, vy, a, ap, F1, rho):
    from fowt.alm.aero import SectionLoads

    alpha = angle_of_attack(phi, 0.0, rot.twist)
    cl, cd, cm = rot.table.coefficients(alpha, rot.airfoil)
    s = np.sin(phi)
    with np.errstate(divide="ignore", invalid="ignore"):
        w2 = np.where(np.abs(s) > 1e-3, (vx * (1.0 - a) / s) ** 2,
                      (vy * (1.0 + ap) / np.cos(phi)) ** 2)
    cn, ct = normal_tangential_coefficients(cl * F1, cd * F1, phi)
    q = 0.5 * rho * w2 * rot.chord
    return SectionLoads(phi=phi, alpha=alpha, w2=w2, cl=cl, cd=cd, cm=cm, fn=q * cn, ft=q * ct, factor=F1)


def _check_operating_point(wind_speed, rotor_speed, pitch, yaw):
    V = np.asarray(wind_speed, dtype=float)
    if not np.isfinite(V).all() or (V <= 0).any():
        raise InputError("wind_speed", wind_speed, "a wind speed > 0 m/s")
    W = np.asarray(rotor_speed, dtype=float)
    if not np.isfinite(W).all() or (W < 0).any():
        raise InputError("rotor_speed", rotor_speed, "a rotor speed >= 0 rad/s")
    p = np.asarray(pitch, dtype=float)
    if not np.isfinite(p).all() or (np.abs(p) > np.pi / 2).any():
        raise InputError("pitch", pitch, "a pitch angle within +-pi/2 rad (radians, not degrees)")
    if not np.isfinite(yaw) or abs(yaw) >= np.pi / 2:
        raise InputError("yaw", yaw, "a yaw misalignment within +-pi/2 rad")


def _warn(conv, radius, what):
    if not conv.all():
        bad = np.unique(np.nonzero(~conv)[-1])
        warnings.warn(BEMConvergenceWarning(
            f"BEM: no converged induction at {int((~conv).sum())} section(s) {what} (radii "
            f"{', '.join(f'{radius[i]:.2f}' for i in bad[:8])}{' ...' if bad.size > 8 else ''} m); "
            "values there are best effort (last iterate, or the least residual where no root is bracketed)"),
            stacklevel=3)


def bem_rotor(turbine: Turbine, wind_speed: float, rotor_speed: float, pitch: float, *,
              n_sections: int | None = None, twist_offset=None, rho: float | None = None,
              tip_loss: TipLoss = BEM_DEFAULT, hub_loss: bool = True, yaw: float = 0.0) -> BEMResult:
    """Steady BEM of ``turbine`` at wind speed (m/s), rotor speed (rad/s) and collective pitch (rad).

    n_sections: sections per blade (default: the actuator-line blade points, 50); twist_offset: extra section
    twist (rad, positive to feather, e.g. elastic torsion), shape (n_sections,); rho: air density (default
    ``turbine.rho_air``); tip_loss: a :class:`fowt.alm.TipLoss`, PRANDTL (default), SHEN or NONE; hub_loss:
    Prandtl hub loss; yaw: yaw
    misalignment (rad, cosine model). Warns with :class:`BEMConvergenceWarning` where a section does not
    converge.
    """
    _check_operating_point(wind_speed, rotor_speed, pitch, yaw)
    rho = turbine.rho_air if rho is None else float(rho)
    sec, twist = _prepare(turbine, n_sections, twist_offset)
    out = _solve(turbine, sec, twist, float(wind_speed), float(rotor_speed), float(pitch), rho, tip_loss,
                 hub_loss, float(yaw))
    _warn(out["conv"], sec.radius,
          f"at V={float(wind_speed):.2f} m/s, Omega={float(rotor_speed):.4f} rad/s, "
          f"pitch={np.rad2deg(float(pitch)):.2f} deg")
    return BEMResult(
        power=float(out["power"]), thrust=float(out["thrust"]), torque=float(out["torque"]),
        cp=float(out["cp"]), ct=float(out["ct"]), tsr=float(out["tsr"]), r=sec.radius, dr=sec.dr,
        chord=sec.chord, alpha=out["alpha"], phi=out["phi"], a=out["a"], ap=out["ap"], fn=out["fn"],
        ft=out["ft"], cl=out["cl"], cd=out["cd"], tip_loss=out["F"], section_converged=out["conv"],
        converged=bool(out["conv"].all()), root_flap_moment=float(out["root_flap"]),
        root_edge_moment=float(out["root_edge"]), wind_speed=float(wind_speed),
        rotor_speed=float(rotor_speed), pitch=float(pitch), cm=out["cm"], w2=out["w2"],
        pitch_moment=out["pitch_moment"],
    )


def cp_surface(turbine: Turbine, tsr, pitch, wind_speed: float = 11.4, *, n_sections: int | None = None,
               rho: float | None = None, tip_loss: TipLoss = BEM_DEFAULT, hub_loss: bool = True
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Power, thrust and torque coefficients (cp, ct, cq), each of shape (len(pitch), len(tsr)).

    tsr: tip-speed ratios Omega R / V; pitch: collective pitch angles (rad); the rotor speed at each point is
    tsr * wind_speed / tip_radius. cq = Q / (1/2 rho V^2 pi R^3). One vectorised solve over the whole grid.
    """
    tsr = np.atleast_1d(np.asarray(tsr, dtype=float))
    pitch = np.atleast_1d(np.asarray(pitch, dtype=float))
    if tsr.ndim != 1 or not np.isfinite(tsr).all() or (tsr <= 0).any():
        raise InputError("tsr", tsr.tolist(), "positive tip-speed ratios")
    R = turbine.geometry.tip_radius
    omega = tsr[None, :] * wind_speed / R
    _check_operating_point(wind_speed, omega, pitch, 0.0)
    rho = turbine.rho_air if rho is None else float(rho)
    sec, twist = _prepare(turbine, n_sections, None)
    out = _solve(turbine, sec, twist, float(wind_speed), np.broadcast_to(omega, (pitch.size, tsr.size)),
                 pitch[:, None], rho, tip_loss, hub_loss, 0.0)
    _warn(out["conv"], sec.radius, f"in the Cp surface at V={wind_speed:.2f} m/s")
    return out["cp"], out["ct"], out["cq"]
