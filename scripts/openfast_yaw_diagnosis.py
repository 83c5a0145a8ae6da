#!/usr/bin/env python3
"""Reproduce finding 1 of docs/validation_openfast.md: where the engineering model's mean platform yaw on OC3 case 1
comes from (0.32 deg against OpenFAST's 0.02 deg).

    PYTHONPATH=src python3 scripts/openfast_yaw_diagnosis.py variants     # coupled runs with parts switched off
    PYTHONPATH=src python3 scripts/openfast_yaw_diagnosis.py induction    # frozen vs per-element BEM, same states
    PYTHONPATH=src python3 scripts/openfast_yaw_diagnosis.py local-run -o DIR   # whole run with per-element BEM
                                                                          # (numpy per-step path: ~15 min)
    PYTHONPATH=src python3 scripts/openfast_yaw_diagnosis.py local-skew-run -o DIR   # the same + skewed wake

"Per-element BEM" is AeroDyn's quasi-steady BEMT (Wake_Mod = 1, no skew correction) on fowt's sections: the
momentum residual of :mod:`fowt.alm.bem` solved for each blade element on its own normal / tangential relative
velocity at every step, instead of the engineering model's azimuth-uniform induction from one axisymmetric BEM at
the hub wind. An experiment, not a library model: the option belongs in the compiled induction kernel.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import tempfile

import numpy as np

from fowt.alm.airfoils import airfoil_table
from fowt.alm.bem import _Rotor, _solve_phi
from fowt.alm.blade import blade_sections
from fowt.alm.line import RotorState
from fowt.cases.oc3 import openfast_reference_case
from fowt.coupling.components import ActuatorRotor, build_simulation
from fowt.coupling.engineering import EngineeringFlow
from fowt.coupling.loop import run_simulation
from fowt.coupling.output import read_run


#: Pitt/Peters skewed-wake factor of AeroDyn (SkewRedistrFactor default 15 pi / 32)
SKEW_FACTOR = 15.0 * np.pi / 32.0


def local_induction(turbine, sections, table, kin, free_wind, nb, skew=False):
    """Induced velocity (nb, 3) of a per-element quasi-steady BEM at the blade points of ``kin``; ``skew``: the
    Glauert/Pitt-Peters redistribution of the axial induction (AeroDyn Skew_Mod = 1, SkewRedistr_Mod = 1):
    a (1 + 15 pi/32 (r/R) tan(chi/2) cos psi_s), chi = (0.6 a + 1) chi_0 the wake skew (Burton et al.), chi_0 the
    angle of the hub's relative wind to the shaft, psi_s the azimuth from the direction the in-plane wind blows to."""
    g = turbine.geometry
    B = g.n_blades
    rel = free_wind(kin.positions[:nb]) - kin.velocities[:nb]
    vx = np.einsum("ij,ij->i", rel, kin.e_n[:nb])
    vy = np.maximum(-np.einsum("ij,ij->i", rel, kin.e_t[:nb]), 1e-3)
    rot = _Rotor(table, B, np.tile(sections.dist, B), np.tile(sections.chord, B),
                 np.tile(sections.twist, B) + kin.pitch[:nb] + kin.torsion[:nb], np.tile(sections.airfoil, B), vx, vy,
                 g.tip_radius, g.hub_radius, True, True, np.full(nb, 7.0))
    phi, _ = _solve_phi(rot, vx.shape)
    _, a, ap, _ = rot.evaluate(phi)
    if skew:
        hub_rel = free_wind(kin.apex[None])[0] - (kin.velocities[:nb] - np.cross(kin.rotor_speed * kin.shaft,
                                                                                 kin.positions[:nb] - kin.apex)).mean(0)
        axial = hub_rel @ kin.shaft
        inplane = hub_rel - axial * kin.shaft
        chi0 = np.arctan2(np.linalg.norm(inplane), axial)
        a_mean = float(np.nanmean(a))
        d = kin.positions[:nb] - kin.apex
        radial = d - (d @ kin.shaft)[:, None] * kin.shaft
        r = np.linalg.norm(radial, axis=1)
        cos_psi = (radial @ (inplane / max(np.linalg.norm(inplane), 1e-12))) / np.maximum(r, 1e-9)
        a = a * (1.0 + SKEW_FACTOR * r / g.tip_radius * np.tan(0.5 * (0.6 * a_mean + 1.0) * chi0) * cos_psi)
    return -(np.nan_to_num(a) * vx)[:, None] * kin.e_n[:nb] - (np.nan_to_num(ap) * vy)[:, None] * kin.e_t[:nb]


class PerElementBEMFlow(EngineeringFlow):
    """The engineering flow with the blade points' induction from :func:`local_induction` (numpy path)."""

    kin = None
    skew = False

    def __init__(self, wind, turbine, **kw):
        super().__init__(wind, turbine, compiled=False, **kw)
        self._secs = blade_sections(turbine, self.n_points)
        self._tab = airfoil_table(turbine)

    def _induced(self, p, obs):
        out = super()._induced(p, obs)
        bp = obs.blade_points
        if self.kin is not None and bp is not None and np.array_equal(p[:bp.shape[0]], bp):
            out[:bp.shape[0]] = local_induction(self.turbine, self._secs, self._tab, self.kin, self.free_wind,
                                                bp.shape[0], skew=self.skew)
        return out


def _summary(name, path):
    r = read_run(path)
    m = r.time >= 100
    f = lambda k: float(np.mean(r[k][m]))  # noqa: E731
    print(f"{name:24s} yaw moment {f('yaw_moment_Nm') / 1e3:7.1f} kN m  PtfmYaw {f('platform_yaw_deg'):6.3f} "
          f"(STD {np.std(r['platform_yaw_deg'][m]):.3f})  PtfmRoll {f('platform_roll_deg'):6.3f}  pitch "
          f"{f('blade_pitch_deg'):5.2f} deg  GenPwr {f('gen_power_W') / 1e3:6.0f} kW", flush=True)


def variants(out):
    base = openfast_reference_case()
    R = dataclasses.replace
    cases = {"reference case": base, "no shear": base.replace(wind=R(base.wind, shear_exponent=0.0)),
             "rigid blades": base.replace(structure=R(base.structure, elastic_blades=False)),
             "no waves": base.replace(waves=R(base.waves, kind="none")),
             "no waves, rigid blades": base.replace(waves=R(base.waves, kind="none"),
                                                    structure=R(base.structure, elastic_blades=False))}
    for name, case in cases.items():
        d = tempfile.mkdtemp(dir=out)
        _summary(name, run_simulation(build_simulation(case), os.path.join(d, "run.h5"), progress=False))


def induction(out):
    """Mean yaw moment over one revolution of the no-wave coupled run, recomputed from the same states with the
    frozen (fowt) and the per-element induction."""
    base = openfast_reference_case(duration=200.0)
    R = dataclasses.replace
    for elastic in (False, True):
        case = base.replace(waves=R(base.waves, kind="none"), structure=R(base.structure, elastic_blades=elastic))
        sim = build_simulation(case)
        run_simulation(sim, os.path.join(tempfile.mkdtemp(dir=out), "run.h5"), progress=False)
        sim._fused = None                    # the per-step path from here, to read the state at every step
        rot, line = sim.rotor, sim.rotor.line
        secs, table = line.sections, airfoil_table(rot.turbine)
        nb = line.n_blades * line.n_per_blade
        res = {"frozen": [], "per-element": []}
        vec = np.empty(sim.row_layout().width)
        for _ in range(int(5.2 / sim.dt)):   # one revolution
            pose, vel = sim.platform.pose().copy(), sim.platform.velocity().copy()
            dfm = {k: v.copy() for k, v in sim.deform.items()} if elastic else {}
            kin = line.kinematics(RotorState(azimuth=sim.azimuth, rotor_speed=sim.rotor_speed, pitch=sim.pitch,
                                             platform_pose=pose, platform_velocity=vel, **dfm))
            uf = sim.flow.free_wind(kin.positions)
            hub_v = rot.hub_velocity(rot.kinematics(pose, vel, sim.azimuth, sim.rotor_speed, sim.pitch, sim.deform))
            un = float((sim.flow.free_wind(kin.apex[None])[0] - hub_v) @ kin.shaft)
            B = line.n_blades
            frozen = np.zeros_like(uf)
            frozen[:nb] = (-(np.tile(sim.flow.a, B) * un)[:, None] * kin.shaft
                           - (np.tile(sim.flow.ap, B) * sim.rotor_speed * np.tile(secs.radius, B))[:, None] * kin.e_t)
            local = np.zeros_like(uf)
            local[:nb] = local_induction(rot.turbine, secs, table, kin, sim.flow.free_wind, nb)
            for name, ind in (("frozen", frozen), ("per-element", local)):
                it = line.integrals(kin, line.forces(kin, uf + ind, wind_speed=un))
                res[name].append(it.yaw_moment)
            sim.step_into(vec)
        print(f"no-wave run, {'elastic' if elastic else 'rigid'} blades: yaw moment about the tower axis "
              + ", ".join(f"{k} {np.mean(v) / 1e3:+.1f} kN m" for k, v in res.items()), flush=True)


def local_run(out, skew=False):
    case = openfast_reference_case()
    ActuatorRotor.compiled = False
    from fowt.cases.presets import turbine as get_turbine

    flow = PerElementBEMFlow(case.wind, get_turbine(case.turbine), n_points=case.aero.n_points,
                             rho=case.aero.rho_air)
    flow.skew = skew
    sim = build_simulation(case, flow=flow, fused=False)
    kinematics = sim.rotor.kinematics

    def observed(*a, **kw):
        rk = kinematics(*a, **kw)
        flow.kin = rk.alm
        return rk

    sim.rotor.kinematics = observed
    os.makedirs(out, exist_ok=True)
    path = run_simulation(sim, os.path.join(out, "run.h5"), progress=False)
    _summary("per-element BEM run" + (" + skew" if skew else ""), path)
    print(f"compare: fowt compare-openfast {path} <shared/reference/openfast_oc3>")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("what", choices=("variants", "induction", "local-run", "local-skew-run"))
    p.add_argument("-o", "--output", default=None, help="folder for the runs (default: a temporary one)")
    a = p.parse_args()
    out = a.output or tempfile.mkdtemp(prefix="fowt_yaw_")
    if a.what == "local-skew-run":
        local_run(out, skew=True)
    else:
        {"variants": variants, "induction": induction, "local-run": local_run}[a.what](out)


if __name__ == "__main__":
    main()
