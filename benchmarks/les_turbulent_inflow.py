"""Cost of the turbulent inflow of the built-in LES (issue 19): the box's inlet plane (fowt.coupling.les.
box_inflow: three staggered face sets per flow step) against a whole flow step, side by side in one process, on
the default LES grid of OC3 case 1 (cells_per_radius 8 unless given as the first argument). Prints JSON.

share = inlet evaluation / flow step with the turbulent inlet (the target of issue 19 is < 10 %); the one-off
conditioning of the box for the grid (solenoidal, resolvable scales, variance restored) is timed apart; the power-law
step is measured alongside, with the CFL sub-steps each flow step takes (the turbulent field's velocity peaks
need more) and the cost per sub-step."""

from __future__ import annotations

import dataclasses
import json
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))
os.environ.setdefault("OMP_NUM_THREADS", "1")


def main(cells_per_radius: float = 8.0, steps: int = 10) -> dict:
    from fowt.cases.oc3 import oc3_case
    from fowt.cases.presets import turbine as get_turbine
    from fowt.cases.turbulence import box_for_case
    from fowt.coupling.les import LESSettings, build_les_flow

    with tempfile.TemporaryDirectory() as d:
        c = oc3_case(1, duration=60.0)
        c = c.replace(wind=dataclasses.replace(c.wind, kind="turbulent", ti_percent=10.0),
                      file=str(Path(d) / "case.yaml"))
        t = get_turbine(c.turbine)
        box = box_for_case(c, t)
    st = LESSettings(cells_per_radius=cells_per_radius, average_start=0.0)
    out = {"cells_per_radius": cells_per_radius, "box_shape_nt_ny_nz": list(box.u.shape[:3])}
    # the one-off conditioning of the box for the grid (fowt.wind.resolve.les_inflow_box, inside build_les_flow)
    from fowt.solver.inflow import power_law_wind
    from fowt.wind.resolve import les_inflow_box

    c0 = time.process_time()
    lbox = les_inflow_box(box, t.geometry.tip_radius / cells_per_radius, 0.0, power_law_wind(11.4, 90.0, 0.14))
    out["box_conditioning_cpu_s"] = time.process_time() - c0
    out["conditioned_box_shape_nt_ny_nz"] = list(lbox.u.shape[:3])
    flows = {"turbulent": build_les_flow(t, wind_speed=11.4, settings=st, hub=(0.0, 0.0, 90.0), box=box),
             "power_law": build_les_flow(t, wind_speed=11.4, settings=st, hub=(0.0, 0.0, 90.0))}
    g = flows["turbulent"].solver.grid
    out["grid"] = [g.nx, g.ny, g.nz]
    dt = 0.9 * g.dx / 20.0
    import fowt.coupling.les.inflow as B

    calls = [0]
    real_field = B.box_field

    def counted(*a, **k):
        calls[0] += 1
        return real_field(*a, **k)

    B.box_field = counted
    cost = {k: [] for k in flows}
    subs = {k: [] for k in flows}
    for _ in range(2):
        for name, fl in flows.items():
            fl.advance(dt)                          # warm
            n0 = fl.solver.step
            c0 = time.process_time()
            for _ in range(steps):
                fl.advance(dt)
            cost[name].append((time.process_time() - c0) / steps)
            subs[name].append((fl.solver.step - n0) / steps)
    B.box_field = real_field
    n_timed = 2 * (steps + 1)
    evals_per_step = calls[0] / 3 / n_timed    # inlet evaluations (3 face sets each, one per new time) per step
    bc = flows["turbulent"].solver.bc
    c0 = time.process_time()
    for k in range(steps):
        bc._inlet_cache = None
        bc._inlet_values(1000.0 + k * dt)
    inlet = (time.process_time() - c0) / steps
    sub = flows["turbulent"].solver
    n_eval = getattr(sub, "scheme", "rk3")
    out.update({"flow_step_cpu_s": {k: min(v) for k, v in cost.items()}, "inlet_evaluation_cpu_s": inlet,
                "scheme": n_eval, "flow_dt_s": dt})
    # every solver sub-step (and RK stage) at a new time evaluates the inlet once (three face sets): counted
    out["inlet_evaluations_per_flow_step"] = evals_per_step
    out["inlet_share_of_turbulent_step"] = evals_per_step * inlet / out["flow_step_cpu_s"]["turbulent"]
    out["step_ratio_turbulent_over_power_law"] = out["flow_step_cpu_s"]["turbulent"] / \
        out["flow_step_cpu_s"]["power_law"]
    # the turbulent field's velocity peaks take more CFL-limited solver sub-steps per flow step: per sub-step
    out["solver_substeps_per_flow_step"] = {k: float(np.mean(v)) for k, v in subs.items()}
    per_sub = {k: out["flow_step_cpu_s"][k] / out["solver_substeps_per_flow_step"][k] for k in flows}
    out["cpu_s_per_solver_substep"] = per_sub
    out["substep_ratio_turbulent_over_power_law"] = per_sub["turbulent"] / per_sub["power_law"]
    out["load_average_1min"] = os.getloadavg()[0]
    return out


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    print(json.dumps(main(float(args[0]) if args else 8.0), indent=2))
