"""Real-time factor of the coupled engineering model (OC3 case 1 at dt = 0.01 s, one core) and the cost of each
component, measured side by side in one run. Prints JSON.

real_time_factor = simulated seconds / wall seconds of the whole loop (output writing included), and
real_time_factor_cpu the same against the process's CPU time (robust on a shared, loaded machine);
per-component costs are wall milliseconds per coupling step from the loop's own timers (the slots that are
part of the run: rotor kinematics and forces, flow sampling incl. the BEM induction update, controllers and
drivetrain, blade beams, platform). Peak memory from tracemalloc. The target of issue 6 is >= 100.

``aero``: the aero slots measured twice in the same process (wall ms from the loop's timers, and CPU us per step
from a replay of one step's aero calls on the thread clock, which a loaded machine disturbs much less), on the compiled kernels (numba; chosen because the
numpy path spent ~2.7 ms per step in call overhead on 3 x 50-point arrays) and on the numpy path, with the
ratios; ``aero_first_run_compile_s`` is the first-run time of those kernels with an empty numba cache (each
later process loads them from the cache: ``aero_first_run_cached_s``). FOWT_BENCH_COMPILE=0 skips that probe.
"""

from __future__ import annotations

import dataclasses
import json
import os
import resource
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")


AERO_SLOTS = ("rotor_kinematics", "flow_sample", "control", "rotor_forces", "flow_spread", "flow_advance")


def _timed_run(case, d: Path, compiled: bool) -> tuple[float, dict]:
    """Wall time and per-slot totals of one run with the aero slots on the compiled or the numpy path."""
    from fowt.coupling.components import ActuatorRotor, build_simulation
    from fowt.coupling.engineering import EngineeringFlow
    from fowt.coupling.loop import run_simulation

    old = ActuatorRotor.compiled, EngineeringFlow.compiled
    ActuatorRotor.compiled = EngineeringFlow.compiled = compiled
    try:
        sim = build_simulation(case, timing=True)
    finally:
        ActuatorRotor.compiled, EngineeringFlow.compiled = old
    t0 = time.perf_counter()
    run_simulation(sim, d / f"aero_{compiled}.h5", progress=False)
    return time.perf_counter() - t0, dict(sim.timing.totals)


_COMPILE_PROBE = """
import sys, time
t0 = time.perf_counter()
import numpy as np
from fowt.cases.case import WindSpec
from fowt.cases.presets import nrel5mw_oc3
from fowt.coupling.components import ActuatorRotor
from fowt.coupling.engineering import EngineeringFlow
t = nrel5mw_oc3()
rotor, flow = ActuatorRotor(t), EngineeringFlow(WindSpec(tower_shadow=True), t)
d = rotor.zero_deformation()
kin = rotor.kinematics(np.zeros(6), np.zeros(6), 0.0, 1.2, 0.0, d)
flow.observe(rotor.observation(kin, 1.2, 0.0, d))
u = flow.sample(np.concatenate([kin.velocity_points, kin.monitor[None, :]]))
rotor.loads(kin, u[:-1], 1.2, 0.0, d, wind_speed=11.4)
flow.advance(0.01)
print(time.perf_counter() - t0)
"""


def compile_times() -> dict:
    """First-run time (s) of the aero kernels (import, build, one step) with an empty numba cache, and the same
    with the cache just written (what every later process pays), each in a fresh process."""
    import subprocess

    env = dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parents[1] / "src"))
    out = {}
    with tempfile.TemporaryDirectory() as cache:
        env["NUMBA_CACHE_DIR"] = cache
        for key in ("aero_first_run_compile_s", "aero_first_run_cached_s"):
            r = subprocess.run([sys.executable, "-c", _COMPILE_PROBE], env=env, capture_output=True, text=True,
                               check=True)
            out[key] = float(r.stdout.strip().splitlines()[-1])
    return out


def aero_slot_cpu(case, compiled: bool, warm_steps: int = 30, reps: int = 1500) -> dict:
    """CPU time (us, thread clock: robust on a shared, loaded machine where the loop's wall-clock slot timers
    catch preemptions) of the aero slots, replaying the calls of one Simulation.step in its order
    (kinematics; observation, observe, sample and the loop's finiteness check; controller; hub velocity,
    reference speed and forces; spread; drivetrain; flow advance) on a live state after ``warm_steps`` steps.
    The controller, drivetrain and flow clocks move on with every replay, as in a run."""
    from fowt.coupling.components import ActuatorRotor, build_simulation
    from fowt.coupling.engineering import EngineeringFlow

    old = ActuatorRotor.compiled, EngineeringFlow.compiled
    ActuatorRotor.compiled = EngineeringFlow.compiled = compiled
    try:
        sim = build_simulation(dataclasses.replace(case, duration=1.0))
    finally:
        ActuatorRotor.compiled, EngineeringFlow.compiled = old
    sim.initialise()
    for _ in range(warm_steps):
        sim.step()
    rotor, flow, ctrl, dt = sim.rotor, sim.flow, sim.control, sim.dt
    pose, vel = sim.platform.pose(), sim.platform.velocity()
    clock = time.thread_time
    tot = dict.fromkeys(AERO_SLOTS, 0.0)
    overhead = 0.0
    for _ in range(200):
        a = clock()
        overhead += clock() - a
    overhead /= 200
    t = sim.time
    for _ in range(reps):
        c0 = clock()
        kin = rotor.kinematics(pose, vel, sim.azimuth, sim.rotor_speed, sim.pitch, sim.deform)
        c1 = clock()
        flow.observe(rotor.observation(kin, sim.rotor_speed, sim.pitch, sim.deform))
        u_all = flow.sample(np.concatenate([kin.velocity_points, kin.monitor[None, :]]))
        u, monitor = u_all[:-1], u_all[-1]
        np.isfinite(u).all()
        c2 = clock()
        gen_torque, pitch = ctrl.command(t, dt, sim.rotor_speed * rotor.gearbox_ratio, sim.pitch)
        c3 = clock()
        hub_velocity = rotor.hub_velocity(kin)
        loads = rotor.loads(kin, u, sim.rotor_speed, pitch, sim.deform,
                            wind_speed=sim.reference_speed(kin.alm.apex, hub_velocity, monitor))
        c4 = clock()
        flow.spread(kin.force_points, -loads.forces, kin.eps)
        c5 = clock()
        ctrl.drivetrain(dt, loads.torque, gen_torque)
        c6 = clock()
        flow.advance(dt)
        c7 = clock()
        t += dt
        for k, (x, y) in zip(AERO_SLOTS, ((c0, c1), (c1, c2), (c2, c3), (c3, c4), (c4, c5), (c6, c7))):
            tot[k] += y - x - overhead
        tot["control"] += c6 - c5 - overhead
    return {k: 1e6 * v / reps for k, v in tot.items()}


def aero_comparison(case, steps: int) -> dict:
    """The aero slots (rotor kinematics and forces, flow sampling incl. BEM induction, control, spreading, flow
    advance) on the compiled kernels and on the numpy path, in the same process one after the other: ms per
    step and the ratio numpy / compiled."""
    with tempfile.TemporaryDirectory() as d:
        wall_c, tot_c = _timed_run(case, Path(d), True)
        wall_n, tot_n = _timed_run(case, Path(d), False)
    cpu_c, cpu_n = aero_slot_cpu(case, True), aero_slot_cpu(case, False)
    per_c = {k: 1e3 * tot_c.get(k, 0.0) / steps for k in AERO_SLOTS}
    per_n = {k: 1e3 * tot_n.get(k, 0.0) / steps for k in AERO_SLOTS}
    sum_c, sum_n = sum(per_c.values()), sum(per_n.values())
    return {
        "compiled_ms_per_step": per_c, "numpy_ms_per_step": per_n,
        "speedup": {k: per_n[k] / per_c[k] if per_c[k] > 0 else None for k in AERO_SLOTS},
        "aero_total_ms_compiled": sum_c, "aero_total_ms_numpy": sum_n, "aero_total_speedup": sum_n / sum_c,
        "aero_budget_ms": 0.04,
        "whole_step_ms_compiled": 1e3 * wall_c / steps, "whole_step_ms_numpy": 1e3 * wall_n / steps,
        "cpu_us_per_step_compiled": cpu_c, "cpu_us_per_step_numpy": cpu_n,
        "cpu_speedup": {k: cpu_n[k] / cpu_c[k] if cpu_c[k] > 0 else None for k in AERO_SLOTS},
        "cpu_aero_total_us_compiled": sum(cpu_c.values()), "cpu_aero_total_us_numpy": sum(cpu_n.values()),
        "cpu_aero_total_speedup": sum(cpu_n.values()) / sum(cpu_c.values()),
    }


def main(duration: float = 10.0) -> dict:
    from fowt.cases.oc3 import oc3_case
    from fowt.coupling.components import build_simulation
    from fowt.coupling.loop import run_simulation

    case = oc3_case(1, duration=duration)
    case = dataclasses.replace(case, output=dataclasses.replace(case.output, checkpoint_every=0.0))
    # warm-up (imports, numba compilation, first factorisations) outside the measurement
    warm = build_simulation(dataclasses.replace(case, duration=0.1))
    with tempfile.TemporaryDirectory() as d:
        run_simulation(warm, Path(d) / "run.h5", progress=False)
        sim = build_simulation(case, timing=True)
        t0, c0 = time.perf_counter(), time.process_time()
        run_simulation(sim, Path(d) / "run.h5", progress=False)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        # peak memory in a separate short run (tracemalloc slows Python down several-fold)
        tracemalloc.start()
        run_simulation(build_simulation(dataclasses.replace(case, duration=1.0)), Path(d) / "m.h5",
                       progress=False)
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
    steps = case.n_steps
    aero = aero_comparison(case, steps)
    if os.environ.get("FOWT_BENCH_COMPILE", "1") != "0":
        aero.update(compile_times())
    per = {k: 1e3 * v / steps for k, v in sorted(sim.timing.totals.items())}
    per["loop_output_guard"] = 1e3 * wall / steps - sum(per.values())
    setup = dict(sim.timing.setup)
    per_cpu = {k: 1e3 * v / steps for k, v in sorted(sim.timing.cpu_totals.items())}
    per_cpu["loop_output_guard_excl_setup"] = 1e3 * cpu / steps - sum(per_cpu.values()) - 1e3 * sum(
        sim.timing.setup_cpu.values()) / steps
    return {
        "case": case.name, "dt_s": case.dt, "simulated_s": duration, "wall_s": wall, "cpu_s": cpu,
        "real_time_factor": duration / wall, "real_time_factor_cpu": duration / cpu,
        "target_real_time_factor": 100.0, "load_average_1min": os.getloadavg()[0],
        "ms_per_step": 1e3 * wall / steps, "component_ms_per_step": per,
        "component_share": {k: v / (1e3 * wall / steps) for k, v in per.items()},
        "slots": {"platform": sim.platform is not None, "blades": sim.blades is not None,
                  "controllers": sim.control is not None},
        "induction_update_s": case.wind.induction_update,
        # one-off costs inside the measured wall time (start-up equilibrium, opening the HDF5 file, final
        # checkpoint and output), and the per-step loop overhead without them
        "setup_s": setup,
        # per slot in CPU time (thread_time): on a loaded shared machine the wall times above include the
        # time the process waited for a core
        "component_cpu_ms_per_step": per_cpu,
        "loop_output_guard_excl_setup_ms_per_step": per["loop_output_guard"] - 1e3 * sum(setup.values()) / steps,
        "real_time_factor_excl_setup": duration / (wall - sum(setup.values())),
        "peak_traced_memory_MB": peak / 2**20,
        "max_rss_MB": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        # the aero slots on the compiled kernels (fowt.alm._kernel, numba) and on the numpy path, side by side
        "aero": aero,
    }


def hydro_structure_old_vs_new(n_steps: int = 300) -> dict:
    """Side by side in this process: the platform slot's numpy path (backend="numpy", the pre-compiled
    implementation) against its compiled step, and the blades' general RotorBlades.advance against the
    per-step BladeStepper (one kernel call), on the same OC3 case 1 states; CPU microseconds per step."""
    import numpy as np

    from fowt.cases.oc3 import oc3_case
    from fowt.cases.presets import turbine as get_turbine
    from fowt.coupling.components import build_simulation
    from fowt.coupling.platform_slot import FloatingPlatform

    case = oc3_case(1, duration=10.0)
    tb = get_turbine(case.turbine)
    aero = np.array([8.0e5, 1.0e4, -2.0e4, 1.0e6, 6.0e7, -3.0e5])
    out = {}
    for backend in ("numpy", "numba"):
        p = FloatingPlatform(case, tb, backend=backend)
        p.advance(0.01, 0.0, aero)
        n = n_steps if backend == "numba" else max(n_steps // 10, 20)
        c0 = time.process_time()
        for k in range(n):
            p.pose(), p.velocity(), p.tensions(), p.wave_elevation(0.01 * k)
            p.advance(0.01, 0.01 * k, aero)
        out[f"platform_{backend}_us_per_step"] = 1e6 * (time.process_time() - c0) / n
    sim = build_simulation(case)
    sim.initialise()
    kin = sim.rotor.kinematics(sim.platform.pose(), sim.platform.velocity(), sim.azimuth, sim.rotor_speed,
                               sim.pitch, sim.deform)
    u = sim.flow.sample(np.concatenate([kin.velocity_points, kin.monitor[None, :]]))
    loads = sim.rotor.loads(kin, u[:-1], sim.rotor_speed, sim.pitch, sim.deform, wind_speed=11.4)
    g = sim.rotor.gravity_in_blade_frames(kin)
    bl = sim.blades
    for label, step in (
            ("blades_advance_us_per_step", lambda: bl.model.advance(0.01, loads.flap, loads.edge, loads.torsion,
                                                                    radius=bl.radius, rotor_speed=sim.rotor_speed,
                                                                    pitch=sim.pitch, gravity=g)),
            ("blades_stepper_us_per_step", lambda: bl.advance(0.01, loads, sim.rotor_speed, sim.pitch, gravity=g))):
        step()
        c0 = time.process_time()
        for _ in range(n_steps):
            step()
        out[label] = 1e6 * (time.process_time() - c0) / n_steps
    out["platform_speedup"] = out["platform_numpy_us_per_step"] / out["platform_numba_us_per_step"]
    out["blades_speedup"] = out["blades_advance_us_per_step"] / out["blades_stepper_us_per_step"]
    return out


def numba_compile_time() -> dict:
    """First-run cost of the compiled kernels: a 0.05 s run in a fresh process with an empty numba cache
    (compiling every kernel) and again with that cache filled (loading them); wall and CPU seconds."""
    import subprocess

    code = ("import dataclasses, tempfile, pathlib, time; t = time.perf_counter();"
            "from fowt.cases.oc3 import oc3_case; from fowt.coupling.components import build_simulation;"
            "from fowt.coupling.loop import run_simulation; c = oc3_case(1, duration=0.05);"
            "c = dataclasses.replace(c, output=dataclasses.replace(c.output, checkpoint_every=0.0));"
            "d = tempfile.mkdtemp(); run_simulation(build_simulation(c), pathlib.Path(d) / 'r.h5', progress=False);"
            "print(time.perf_counter() - t)")
    src = str(Path(__file__).resolve().parents[1] / "src")
    res = {}
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache, PYTHONPATH=src)
        for label in ("first_run", "cached_run"):
            c0 = resource.getrusage(resource.RUSAGE_CHILDREN)
            out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
            c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
            res[f"{label}_s"] = float(out.stdout.split()[-1])
            res[f"{label}_cpu_s"] = (c1.ru_utime + c1.ru_stime) - (c0.ru_utime + c0.ru_stime)
    res["compile_s"] = res["first_run_s"] - res["cached_run_s"]
    res["compile_cpu_s"] = res["first_run_cpu_s"] - res["cached_run_cpu_s"]
    res["note"] = ("every numba kernel of the run (aero, mooring, beams, platform), compiled once and cached on "
                   "disk by numba (cache=True)")
    return res


if __name__ == "__main__":
    res = main(float(sys.argv[1]) if len(sys.argv) > 1 else 10.0)
    res["hydro_structure_old_vs_new"] = hydro_structure_old_vs_new()
    if "--no-compile-time" not in sys.argv:
        res["numba_first_run"] = numba_compile_time()
    print(json.dumps(res, indent=2))
