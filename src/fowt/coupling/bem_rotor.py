"""fowt's steady BEM rotor (:mod:`fowt.alm.bem`) wired into the control and structure packages (``fowt operate``,
``fowt tune``, ``fowt blade-static``). Those packages take rotor aerodynamics as callables; this module builds
them (it lives in :mod:`fowt.coupling` because it combines packages that know nothing of each other).

* :func:`bem_aero`: torque / power / thrust callables of the steady BEM rotor.
* :func:`bem_table`: the BEM Cp/Ct surface as a :class:`fowt.control.RotorPerformance` (one vectorised solve),
  used to seed the exact steady solves and for cheap time marching.
* :func:`frozen_wake_power_sensitivity`: dP/dtheta with the induction held at its equilibrium value (the
  "frozen wake" derivative that FAST's linearisation gives and Jonkman 2009 sec. 7.2 tuned the baseline with).
* :func:`bem_operating_curve`: steady operating points with the exact BEM torque;
  :func:`marched_operating_curve`: the same by marching the controlled rotor in time to steady state.
* :func:`bem_section_loads`, :func:`blade_static_state`: the BEM loads on the blade beam and the aeroelastic
  steady state of the rotating blade (torsion fed back as a twist offset).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from fowt.control import (DrivetrainParameters, OperatingPoint, RotorPerformance, steady_operating_point)
from fowt.errors import InputError


@dataclass
class BEMAero:
    """Steady-BEM rotor callables: ``torque(V, Omega, theta)`` N m, ``power`` W, ``result`` the BEMResult."""

    turbine: object
    n_sections: int | None = None

    def result(self, wind_speed, rotor_speed, pitch):
        from fowt.alm.bem import bem_rotor

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")       # section convergence is reported by the BEM result
            return bem_rotor(self.turbine, float(wind_speed), float(rotor_speed), float(pitch),
                             n_sections=self.n_sections)

    def torque(self, wind_speed, rotor_speed, pitch):
        return self.result(wind_speed, rotor_speed, pitch).torque

    def power(self, wind_speed, rotor_speed, pitch):
        return self.result(wind_speed, rotor_speed, pitch).power


def bem_aero(turbine, n_sections=None) -> BEMAero:
    return BEMAero(turbine, n_sections)


def bem_table(turbine, *, pitch_deg=np.arange(-2.0, 35.01, 1.0), tsr=np.arange(1.5, 17.01, 0.5),
              n_sections=None) -> RotorPerformance:
    """Tabulate the BEM rotor's Cp and Ct over pitch (deg) and TSR (the BEM has no Reynolds-number
    dependence, so the coefficients depend on TSR and pitch only)."""
    from fowt.alm.bem import cp_surface

    pitch = np.deg2rad(np.asarray(pitch_deg, dtype=float))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        cp, ct, _ = cp_surface(turbine, tsr, pitch, n_sections=n_sections)
    return RotorPerformance(pitch=pitch, tsr=np.asarray(tsr, dtype=float), cp=cp, ct=ct,
                            radius=turbine.rotor_radius, rho=turbine.rho_air, source=f"BEM of {turbine.name}")


def frozen_wake_power(turbine, result, pitch, *, n_sections=None) -> float:
    """Rotor power (W) of the BEM solution ``result`` re-evaluated at another collective ``pitch`` with its
    axial and tangential induction factors, hence its inflow velocities, held fixed (frozen wake)."""
    from fowt.alm.aero import section_loads
    from fowt.alm.airfoils import airfoil_table
    from fowt.alm.blade import blade_sections

    g = turbine.geometry
    sec = blade_sections(turbine, n_sections)
    u_axial = result.wind_speed * np.cos(g.shaft_tilt) * np.cos(g.precone) * (1.0 - result.a)
    u_tangential = result.rotor_speed * sec.radius * (1.0 + result.ap)
    loads = section_loads(u_axial, u_tangential, sec.chord, pitch, sec.twist, sec.airfoil, airfoil_table(turbine),
                          turbine.rho_air)
    return float(g.n_blades * np.sum(loads.ft * sec.radius * sec.dr) * result.rotor_speed)


def frozen_wake_power_sensitivity(turbine, wind_speed, rotor_speed, pitch, *, n_sections=None,
                                  dtheta=np.deg2rad(0.05)) -> float:
    """dP/dtheta (W/rad) at an operating point with the induction frozen at the equilibrium BEM solution
    (central difference of :func:`frozen_wake_power`). This is the sensitivity a linearisation with frozen
    wake gives; the equilibrium-wake value (induction re-solved) is much smaller near fine pitch, where the
    rotor is at its optimum loading."""
    res = BEMAero(turbine, n_sections).result(wind_speed, rotor_speed, pitch)
    p_plus = frozen_wake_power(turbine, res, pitch + dtheta, n_sections=n_sections)
    p_minus = frozen_wake_power(turbine, res, pitch - dtheta, n_sections=n_sections)
    return (p_plus - p_minus) / (2.0 * dtheta)


def bem_operating_curve(turbine, constants, winds, *, n_sections=None, progress=None) -> list[dict]:
    """Steady operating points (direct solve, see :mod:`fowt.control.steady`) with the exact BEM torque,
    each seeded by the solve on the tabulated BEM; returns rows with the CLI's keys (SI, deg, rpm)."""
    aero = bem_aero(turbine, n_sections)
    table = bem_table(turbine, n_sections=n_sections)
    params = DrivetrainParameters.from_turbine(turbine)
    rows = []
    for V in winds:
        seed = steady_operating_point(table.torque, constants, params, V)
        op: OperatingPoint = steady_operating_point(aero.torque, constants, params, V, guess=seed)
        res = aero.result(V, op.rotor_speed, op.pitch)
        rows.append(operating_row(op, res.thrust, res.cp, turbine.rotor_radius, res.converged))
        if progress is not None:
            progress.update(1)
    return rows


def marched_operating_curve(turbine, constants, winds, *, t_end, dt, n_sections=None,
                            progress=None) -> list[dict]:
    """Time-march rotor + drivetrain + controller (tabulated BEM rotor) to steady state at each wind; thrust
    and Cp of the final state from the exact BEM; the rows of :func:`bem_operating_curve` plus ``settled``."""
    from fowt.control import REGIONS, BaselineController, Drivetrain, simulate

    if t_end <= 0 or dt <= 0:
        raise InputError("--t-end/--dt", (t_end, dt), "positive times (s)")
    table = bem_table(turbine, n_sections=n_sections)
    aero = bem_aero(turbine, n_sections)
    params = DrivetrainParameters.from_turbine(turbine)
    rows = []
    for V in winds:
        ctrl = BaselineController(constants)
        ctrl.initialize(0.0, constants.pc_ref_speed, constants.pc_min_pitch)
        dtr = Drivetrain(params, constants.pc_ref_speed / params.gearbox_ratio)
        res = simulate(table.torque, ctrl, dtr, V, t_end, dt, record_every=max(1, int(round(1.0 / dt))))
        omega, pitch, q = res["rotor_speed"][-1], res["pitch"][-1], res["generator_torque"][-1]
        m = res["aero_torque"][-1]
        op = OperatingPoint(wind_speed=V, rotor_speed=omega, pitch=pitch, generator_torque=q, aero_torque=m,
                            generator_speed=params.gearbox_ratio * omega,
                            generator_power=float(params.generator_power(q, params.gearbox_ratio * omega)),
                            rotor_power=m * omega,
                            region=REGIONS[int(ctrl.law.region(params.gearbox_ratio * omega, pitch))])
        r = aero.result(V, omega, pitch)
        row = operating_row(op, r.thrust, r.cp, turbine.rotor_radius, r.converged)
        tail = res["time"] > res["time"][-1] - 30.0
        row["settled"] = bool(np.ptp(res["rotor_speed"][tail]) < 1e-3 * omega)
        rows.append(row)
        if progress is not None:
            progress.update(1)
    return rows


def operating_row(op: OperatingPoint, thrust: float, cp: float, radius: float, converged: bool = True) -> dict:
    return {
        "wind_mps": op.wind_speed,
        "rpm": op.rotor_speed * 30.0 / np.pi,
        "pitch_deg": float(np.rad2deg(op.pitch)),
        "gen_power_W": op.generator_power,
        "rotor_power_W": op.rotor_power,
        "thrust_N": float(thrust),
        "cp": float(cp),
        "tsr": op.rotor_speed * radius / op.wind_speed,
        "gen_torque_Nm": op.generator_torque,
        "rotor_torque_Nm": op.aero_torque,
        "region": op.region,
        "bem_converged": bool(converged),
    }


def bem_section_loads(turbine, wind_speed: float, rotor_speed: float, pitch: float, *, n_sections=None,
                      pitching_moment: bool = True):
    """The loads callable of :func:`fowt.struct.aeroelastic.aeroelastic_steady_state` from the steady BEM.

    The BEM's radius r is the distance from the rotor axis, (hub_radius + span) cos(precone); the beam is
    given hub_radius + span, and the flapwise load normal to the coned blade, fn / cos(precone). The torsion
    load (positive to feather) is the BEM's ``pitch_moment``: minus the airfoil's nose-up moment
    1/2 rho W^2 c^2 cm plus the moment of the sectional force at AeroDyn's aerodynamic-centre offsets
    (BlCrvAC, BlSwpAC, turned by the pitch) about the pitch axis (:func:`fowt.alm.aero.pitch_axis_moment`).
    """
    from fowt.alm.bem import bem_rotor
    from fowt.struct.aeroelastic import SectionLoads

    g = turbine.geometry

    def aero(offset):
        res = bem_rotor(turbine, wind_speed, rotor_speed, pitch, n_sections=n_sections, twist_offset=offset)
        span = res.r / np.cos(g.precone) - g.hub_radius
        torsion = res.pitch_moment if pitching_moment else None
        return SectionLoads(radius=g.hub_radius + span, dr=res.dr, fn=res.fn / np.cos(g.precone), ft=res.ft,
                            torsion=torsion,
                            extra=res)

    return aero


def blade_static_state(turbine, wind_speed: float, rotor_speed: float, pitch: float, *, n_elements: int = 30,
                       n_sections=None, tol: float = 1e-6, pitching_moment: bool = True,
                       precone: bool = True) -> dict:
    """Aeroelastic steady state of the rotating blade in uniform wind (``fowt blade-static``): the BEM loads of
    :func:`bem_section_loads` deflect the beam (:func:`fowt.struct.aeroelastic.aeroelastic_steady_state`), its
    torsion fed back as a twist offset until it changes by less than ``tol`` rad. Returns tip deflections,
    root loads (ElastoDyn's signs), iterations, and the BEM power and thrust with and without the deflection."""
    from fowt.struct.aeroelastic import aeroelastic_steady_state
    from fowt.struct.beam import BladeBeam

    beam = BladeBeam.from_turbine(turbine, n_elements, precone=precone)
    aero = bem_section_loads(turbine, wind_speed, rotor_speed, pitch, n_sections=n_sections,
                             pitching_moment=pitching_moment)
    rigid = aero(None).extra
    res = aeroelastic_steady_state(beam, aero, rotor_speed=rotor_speed, pitch=pitch, tol=tol)
    bem = res.loads.extra
    return {
        "tip_flap_m": res.tip_flap_m, "tip_edge_m": res.tip_edge_m, "tip_torsion_deg": res.tip_torsion_deg,
        "root_moment_oop_Nm": res.root["moment_oop"], "root_moment_ip_Nm": res.root["moment_ip"],
        "root_shear_oop_N": res.root["shear_oop"], "root_shear_ip_N": res.root["shear_ip"],
        "root_torsion_Nm": res.root["torsion"],
        "iterations": res.iterations, "twist_change_rad": res.residuals[-1],
        "power_W": bem.power, "thrust_N": bem.thrust, "rigid_power_W": rigid.power, "rigid_thrust_N": rigid.thrust,
    }
