"""Real-time factor of the coupled engineering model (OC3 case 1 at dt = 0.01 s, one core) and the cost of each
component, measured side by side in one run. Prints JSON.

real_time_factor (the headline, ``full_case``) = simulated seconds / wall seconds of OC3 case 1 for its whole
300 s as ``fowt run`` runs it (start-up equilibrium, HDF5 output and final checkpoint included; periodic
checkpoints off), on the default path -- the fused compiled step of :mod:`fowt.coupling.fused` (chunks of
coupling steps in one numba call, the same output bit for bit) -- best of three; real_time_factor_cpu the same
against the process's CPU time (robust on a shared, loaded machine). ``full_case.fused_kernels``: the CPU cost
per step of each compiled kernel inside a chunk (kinematics, sampling, forces, blades, platform, BEM re-solve,
the rest of the chunk). ``breakdown_run`` (default 60 s; first argument): ``fused_vs_per_step`` compares it with the per-step path (fused=False) side by side;
per-component costs are wall milliseconds per coupling step from the loop's own timers (the slots that are
part of the run: rotor kinematics and forces, flow sampling incl. the BEM induction update, controllers and
drivetrain, blade beams, platform). Peak memory from tracemalloc. The target of issue 6 is >= 100.

``unsteady_aero`` (issue 18): the case with the dynamic-stall model, Oye's dynamic inflow and both, and with the
per-element BEM induction + skewed wake (alone and with dynamic stall), side by side with all off (CPU ratios);
run alone with ``--unsteady-only [duration]``.

``drivetrain`` (issue 18): OC3 case 1 with ``structure.drivetrain`` rigid and torsional side by side (CPU real-time
factors, best of two, alternately in one process, default fused path, 300 s). Run alone with
``--drivetrain-only [duration]``.

``tower`` (issue 18): OC3 case 1 with ``structure.tower`` rigid and flexible side by side (CPU real-time factors,
best of three, 300 s, and the compiled platform step's cost per call). Run alone with ``--tower-only [duration]``.

``turbulent_case``: the same 300 s case in a generated TI 14 % Kaimal box (issue 19) side by side with the
power-law wind, and the one-off box generation time.

``aero``: the aero slots measured twice in the same process (wall ms from the loop's timers, and CPU us per step
from a replay of one step's aero calls on the thread clock, which a loaded machine disturbs much less), on the compiled kernels (numba; chosen because the
numpy path spent ~2.7 ms per step in call overhead on 3 x 50-point arrays) and on the numpy path, with the
ratios; ``aero_first_run_compile_s`` is the first-run time of those kernels with an empty numba cache (each
later process loads them from the cache: ``aero_first_run_cached_s``). FOWT_BENCH_COMPILE=0 skips that probe.

``potential_flow`` (issue 18): OC3 case 1 with hydro.model morison, hybrid and potential side by side (WAMIT
files of the OpenFAST reference), CPU real-time factors, ratios to Morison and the compiled platform step's cost
per call. Run alone: ``python3 benchmarks/coupled_engineering.py --potential-only [duration]``.

``irregular_sea`` (issue 19): OC3 case 1 with its regular Stokes wave and with JONSWAP seas (Hs 6 m, Tp 10 s,
100 and 200 components; 200 also in a TI 14 % turbulent wind) side by side, each sea with its kinematics on
the interpolated grid (the default) and summed directly at every strip (``waves.kinematics: direct``),
real-time factors and the compiled Morison evaluation's cost per sea on the grid, the strip recurrences and
with every strip's cos / sin / exp direct (W_DIRECT) in the same process, over the full 300 s. Run alone:
``PYTHONPATH=src python3 benchmarks/coupled_engineering.py --irregular-only``.
"""

from __future__ import annotations

import dataclasses
import json
import math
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
        run_simulation(build_simulation(dataclasses.replace(case, duration=0.1), fused=False), Path(d) / "w.h5",
                       progress=False)
        # the default path (the fused compiled step where it applies) and the per-step path, alternately,
        # twice each, best of two (a shared machine): whole runs incl. start-up and output
        runs = {True: [], False: []}
        n_fused = 0
        for _ in range(2):
            for fused in (True, False):
                s_ = build_simulation(case, fused=fused)
                t0, c0 = time.perf_counter(), time.process_time()
                run_simulation(s_, Path(d) / "run.h5", progress=False)
                runs[fused].append((time.perf_counter() - t0, time.process_time() - c0))
                if fused and s_._fused is not None:
                    n_fused = s_._fused.n_steps
        wall, cpu = min(w for w, _ in runs[True]), min(c for _, c in runs[True])
        wall_p, cpu_p = min(w for w, _ in runs[False]), min(c for _, c in runs[False])
        # the per-slot costs: the per-step path with the loop's timers (the fused step has no slot boundaries)
        sim = build_simulation(case, timing=True)
        t0, c0 = time.perf_counter(), time.process_time()
        run_simulation(sim, Path(d) / "run.h5", progress=False)
        wall_t, cpu_t = time.perf_counter() - t0, time.process_time() - c0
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
    per["loop_output_guard"] = 1e3 * wall_t / steps - sum(per.values())
    setup = dict(sim.timing.setup)
    setup_total, setup_cpu_total = sum(setup.values()), sum(sim.timing.setup_cpu.values())
    per_cpu = {k: 1e3 * v / steps for k, v in sorted(sim.timing.cpu_totals.items())}
    per_cpu["loop_output_guard_excl_setup"] = 1e3 * cpu_t / steps - sum(per_cpu.values()) - 1e3 * \
        setup_cpu_total / steps
    fused_vs_per_step = {
        "note": "whole runs of the same case in this process, best of two each, alternating; the fused path "
                "(fowt.coupling.fused: chunks of coupling steps in one compiled call, bit for bit the per-step "
                "output) is the default; the per-step path is Simulation(fused=False). excl_setup: less the "
                "one-off start-up equilibrium, output opening and final write (measured in the timed run)",
        "fused_steps_share": n_fused / steps,
        "fused_cpu_ms_per_step": 1e3 * cpu / steps, "per_step_cpu_ms_per_step": 1e3 * cpu_p / steps,
        "cpu_ratio_per_step_over_fused": cpu_p / cpu,
        "fused_wall_ms_per_step": 1e3 * wall / steps, "per_step_wall_ms_per_step": 1e3 * wall_p / steps,
        "wall_ratio_per_step_over_fused": wall_p / wall,
        "fused_real_time_factor_cpu": duration / cpu, "per_step_real_time_factor_cpu": duration / cpu_p,
        "fused_real_time_factor_cpu_excl_setup": duration / max(cpu - setup_cpu_total, 1e-9),
        "per_step_real_time_factor_cpu_excl_setup": duration / max(cpu_p - setup_cpu_total, 1e-9),
        "fused_cpu_ms_per_step_excl_setup": 1e3 * (cpu - setup_cpu_total) / steps,
        "per_step_cpu_ms_per_step_excl_setup": 1e3 * (cpu_p - setup_cpu_total) / steps,
    }
    return {
        "case": case.name, "dt_s": case.dt, "simulated_s": duration, "wall_s": wall, "cpu_s": cpu,
        "real_time_factor": duration / wall, "real_time_factor_cpu": duration / cpu,
        "target_real_time_factor": 100.0, "load_average_1min": os.getloadavg()[0],
        "ms_per_step": 1e3 * wall / steps, "fused_vs_per_step": fused_vs_per_step,
        # per slot: the per-step path with timers (wall ms per step of that run)
        "component_ms_per_step": per,
        "component_share": {k: v / (1e3 * wall_t / steps) for k, v in per.items()},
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
        "real_time_factor_excl_setup": duration / (wall - setup_total),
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


def _arrays_copy(args):
    """A copy of a chunk's arguments: arrays copied, the components' records field by field."""
    import numpy as np

    def copy(x):
        if isinstance(x, np.ndarray):
            return x.copy()
        if isinstance(x, tuple) and hasattr(x, "_fields"):
            return type(x)(*(copy(v) for v in x))
        return x

    return [copy(x) for x in args]


def fused_kernel_costs(case, t_record: float = 20.0, reps: int = 2000) -> dict:
    """CPU microseconds per step of each compiled kernel inside the fused chunk, called in a compiled loop
    with the very arguments of a real chunk (recorded at t ~ t_record s of ``case``): point kinematics,
    engineering sampling (incl. induction), forces, the blade Newmark step, the platform step (Morison + RK4 +
    mooring), the tower loads, the BEM re-solve (every ``induction_update``, per solve and amortised), against a
    whole chunk of the same state (the rest: controller, output row, commits, guard)."""
    import numba
    import numpy as np

    from fowt.alm import _kernel as K
    from fowt.coupling import _step_kernel as SK
    from fowt.coupling._platform_kernel import platform_step
    from fowt.coupling.components import build_simulation
    from fowt.coupling.loop import run_simulation
    from fowt.coupling.tower_loads import tower_loads
    from fowt.struct._kernels import blades_step

    rec = {}
    real = SK.advance_steps
    step_rec = int(round(t_record / case.dt))

    def wrap(*a):
        c = _arrays_copy(a) if "a" not in rec and a[1] >= step_rec else None
        k, why = real(*a)
        if c is not None and k == a[0]:
            rec["a"] = c
        return k, why

    SK.advance_steps = wrap
    try:
        with tempfile.TemporaryDirectory() as d:
            run_simulation(build_simulation(dataclasses.replace(case, duration=t_record + 10.0)),
                           Path(d) / "r.h5", progress=False)
    finally:
        SK.advance_steps = real
    if "a" not in rec:
        return {"note": "no full chunk recorded"}
    a = rec["a"]
    # advance_steps(n_max, step0, loop_state, chunk_const, rows, chunk, rotor, inflow, blades, platform, control,
    #               tower)
    ls, cv = a[2][0], a[3][0]     # the loop state and the chunk's constants (records)
    chunk, R, I, Bl, P, _C, T = (_arrays_copy([x])[0] for x in a[5:12])

    @numba.njit
    def loop_kin(n, R, pose6, vel6, az, om, dfm):
        for i in range(n):
            K.rotor_kinematics(R.kinematics_const, R.section_const, R.drag_stations, R.n_nacelle, pose6, vel6,
                               az + 1e-4 * i, om, 0.0, 0.0, R.pitch, R.pitch_rate, dfm[0], dfm[1], dfm[2], dfm[3],
                               dfm[4], dfm[5], R.points, R.blade_axes, R.blade_state, R.rotor_vectors,
                               R.tower_kinematics)

    @numba.njit
    def loop_sample(n, pbuf, ubuf, I, R, om, nb):
        rv = R.rotor_vectors
        for i in range(n):
            K.engineering_sample(pbuf, ubuf, 0, I.wind, I.box, 0.0, I.shadow, rv[K.RV_TOWER_BASE],
                                 rv[K.RV_TOWER_TOP], I.tower_z, I.tower_d, True, rv[K.RV_APEX], rv[K.RV_SHAFT],
                                 rv[K.RV_HUB_VEL], np.nan, om, I.tip_radius, I.rotation_sign, I.radius, I.a, I.ap,
                                 I.tip_factor, I.section_weights, I.weight_sum, R.points[2, 0:nb])

    @numba.njit
    def loop_forces(n, R, om, u):
        for i in range(n):
            K.rotor_forces(R.section_const, R.airfoil, R.drag, R.force_options, R.polar_grid, R.polar_bucket,
                           R.polar_bconst, R.polars, R.n_nacelle, om, R.points, R.blade_axes, R.blade_state,
                           R.rotor_vectors, u, R.forces, R.section_out, R.integral_out, R.stall_state,
                           R.stall_params, R.stall_table, R.stall_control)

    @numba.njit
    def loop_blades(n, Bl, f1, f2, f3, g):
        for i in range(n):
            blades_step(Bl.packed, Bl.index, Bl.dims, Bl.u, Bl.v, Bl.a, f1, f2, f3, g, Bl.scalars, Bl.pitch, Bl.out,
                        Bl.uva, Bl.reactions)

    @numba.njit
    def loop_platform(n, P, st0, aero6, t, dt):
        st = P.state
        for i in range(n):
            for j in range(st.shape[0]):
                st[j] = st0[j]
            platform_step(P.packed, P.index, st, aero6, t, dt)

    @numba.njit
    def loop_tower(n, T, pose6, vel0, vel1, dt, R, n_rn, out):
        for i in range(n):
            tower_loads(T.load_params, pose6, vel0, vel1, dt, R.points[0], R.forces, n_rn, 4.0e7, 1.0e5,
                        R.rotor_vectors[K.RV_SHAFT], out)

    @numba.njit
    def loop_bem(n, I, tw, vx, vy, nb_, R, Rh, tsr):
        for i in range(n):
            K.bem_induction(I.bem_section_const, tw, I.bem_airfoil, vx, vy, nb_, R, Rh, 1, True, tsr, I.bem_grid,
                            I.bem_bucket, I.bem_bconst, I.bem_polars, I.bem_scan, I.bem_best_scan, 1e-10, 100,
                            I.bem_out, I.bem_cache)

    def cpu_us(f, *args, n=reps):
        f(1, *args)
        best = math.inf
        for _ in range(5):
            c0 = time.process_time()
            f(n, *args)
            best = min(best, (time.process_time() - c0) / n)
        return 1e6 * best

    om, az = ls["rotor_speed"], ls["azimuth"]
    pose6, vel6 = P.state[:6].copy(), chunk.velocity.copy()
    out = {}
    out["rotor_kinematics"] = cpu_us(loop_kin, R, pose6, vel6, az, om, chunk.deform)
    SK.sample_points(R.points, R.rotor_vectors, chunk.sample_xyz)
    nb = R.blade_state.shape[1]
    N = R.points.shape[1]
    out["flow_sample"] = cpu_us(loop_sample, chunk.sample_xyz, chunk.sample_uvw, I, R, om, nb)
    out["rotor_forces"] = cpu_us(loop_forces, R, om, chunk.sample_uvw[:N])
    B, n = R.pitch.shape[0], R.section_const.shape[1]
    so, r0 = R.section_out, K.RV_ROOTS
    out["blades"] = cpu_us(loop_blades, Bl, so[K.SO_FLAP].reshape((B, n)).copy(),
                           so[K.SO_EDGE].reshape((B, n)).copy(), so[K.SO_TORSION].reshape((B, n)).copy(),
                           R.rotor_vectors[r0 + 4 * B:r0 + 5 * B].copy())
    out["platform"] = cpu_us(loop_platform, P, P.state.copy(), chunk.platform_loads, float(a[1]) * case.dt, case.dt)
    if cv["tower_loads_on"] != 0.0:
        out["tower_loads"] = cpu_us(loop_tower, T, pose6, vel6, vel6.copy(), case.dt, R, int(cv["n_rotor_nacelle"]),
                                    np.zeros(12))
    V = 11.4
    bem = cpu_us(loop_bem, I, I.bem_twist + ls["pitch"], V, np.maximum(om * I.bem_radius, 1e-9),
                 int(cv["bem_n_blades"]), cv["bem_tip_radius"], cv["bem_hub_radius"], om * cv["bem_tip_radius"] / V,
                 n=200)
    out["bem_resolve_per_solve"] = bem
    out["bem_resolve"] = bem * case.dt / case.wind.induction_update
    best = math.inf
    for _ in range(5):
        args = _arrays_copy(a)
        c0 = time.process_time()
        k, _why = real(*args)
        best = min(best, (time.process_time() - c0) / max(k, 1))
    chunk_us = 1e6 * best
    parts = sum(v for key, v in out.items() if key != "bem_resolve_per_solve")
    out["whole_chunk"] = chunk_us
    out["rest_of_chunk"] = chunk_us - parts
    return {"cpu_us_per_step": out, "chunk_steps": int(a[0]), "actuator_points": int(N),
            "blade_dofs": int(Bl.dims[0]), "morison_strips": int(P.index[1]),
            "note": "each kernel run alone in a compiled loop on the arguments of a chunk recorded at t = "
                    f"{t_record:g} s (its inputs held: a steady-state cost), best of 5 x {reps}; rest_of_chunk = "
                    "controller, output row, commits and guard inside advance_steps"}


def irregular_sea(duration: float = 300.0, n_components=(100, 200)) -> dict:
    """OC3 case 1 with its regular Stokes wave and with JONSWAP seas (Hs 6 m, Tp 10 s, gamma 3.3, jittered
    components, issue 19), in power-law and in turbulent wind (a generated TI 14 % Kaimal box), each irregular
    sea with its kinematics on the grid (``waves.kinematics: grid``, the default) and summed directly at every
    strip (``direct``), side by side in this process, alternately, same duration, default fused path; CPU
    real-time factor (robust on a loaded machine) and wall, best of two each, plus the compiled Morison
    evaluation's cost per sea on the three kernels: grid, direct sums with the strip recurrences, and the direct
    sums with every strip's cos / sin / exp (W_DIRECT)."""
    import numpy as np

    from fowt.cases.oc3 import oc3_case
    from fowt.cases.presets import nrel5mw_oc3
    from fowt.cases.turbulence import box_for_case
    from fowt.cases.presets import turbine
    from fowt.coupling.components import build_simulation
    from fowt.coupling.loop import run_simulation
    from fowt.coupling.platform_slot import FloatingPlatform
    from fowt.hydro import _kernel as HK

    base = oc3_case(1, duration=duration)
    base = dataclasses.replace(base, output=dataclasses.replace(base.output, checkpoint_every=0.0))
    cases = {"stokes2": base}
    out = {}
    with tempfile.TemporaryDirectory() as d:
        wind = dataclasses.replace(base.wind, kind="turbulent", ti_percent=14.0, turbulence_seed=1,
                                   turbulence_duration=base.duration)
        turb = base.replace(wind=wind, file=str(Path(d) / "case.yaml"))
        box_for_case(turb, turbine(turb.turbine))        # generated once, reused by every turbulent run
        for n in n_components:
            for kin in ("grid", "direct"):
                sea = dataclasses.replace(base.waves, kind="jonswap", hs=6.0, tp=10.0, gamma=3.3, n_components=n,
                                          kinematics=kin)
                cases[f"jonswap_{n}_{kin}"] = dataclasses.replace(base, waves=sea)
                if n == max(n_components):
                    cases[f"turbulent_jonswap_{n}_{kin}"] = dataclasses.replace(turb, waves=sea)
        for name, c in cases.items():
            run_simulation(build_simulation(dataclasses.replace(c, duration=0.1)), Path(d) / "w.h5", progress=False)
        best = {k: (math.inf, math.inf) for k in cases}
        for _ in range(2):
            for name, c in cases.items():
                sim = build_simulation(c)
                t0, c0 = time.perf_counter(), time.process_time()
                run_simulation(sim, Path(d) / f"{name}.h5", progress=False)
                w, cp = time.perf_counter() - t0, time.process_time() - c0
                best[name] = (min(best[name][0], w), min(best[name][1], cp))
        tb = nrel5mw_oc3()

        def eval_us(comp, ws, strips, hp, reps=1000):
            # consecutive coupling steps (dt = 0.01 s): what a run asks of the kernel
            q, nu, f, A = np.array([5.0, 0, 0, 0, 0.05, 0]), np.zeros(6), np.zeros(6), np.zeros((6, 6))
            ws = ws.copy()
            HK.morison_loads(comp, ws, strips, hp, q, nu, 30.0, f, A, True)
            best_us = math.inf
            for k in range(5):
                c0 = time.process_time()
                for i in range(reps):
                    HK.morison_loads(comp, ws, strips, hp, q, nu, 30.0 + 0.01 * (i + k * reps), f, A, True)
                best_us = min(best_us, 1e6 * (time.process_time() - c0) / reps)
            return best_us

        for name, c in cases.items():
            comp, ws, strips, hp = FloatingPlatform(c, tb).morison.compiled_arrays()
            ws_rec = ws[:HK.N_WS].copy()
            ws_rec[HK.W_GRID] = 0.0
            ws_direct = ws_rec.copy()
            ws_direct[HK.W_DIRECT] = 1.0
            w, cp = best[name]
            out[name] = {"simulated_s": c.duration, "wall_s": w, "cpu_s": cp, "real_time_factor": c.duration / w,
                         "real_time_factor_cpu": c.duration / cp, "n_components": int(comp.shape[0]),
                         "n_strips": int(strips.shape[0]), "kinematics": c.waves.kinematics,
                         "grid_active": bool(ws[HK.W_GRID] != 0.0), "wind": c.wind.kind}
            if name.endswith("_grid") and not name.startswith("turbulent"):
                g = int(ws[HK.W_GRID])
                out[name].update({
                    "morison_eval_grid_cpu_us": eval_us(comp, ws, strips, hp),
                    "morison_eval_recurrence_cpu_us": eval_us(comp, ws_rec, strips, hp),
                    "morison_eval_direct_cpu_us": eval_us(comp, ws_direct, strips, hp),
                    "grid_levels": int(ws[g + HK.G_NZ]), "grid_time_step_s": float(ws[g + HK.G_HT]),
                    "grid_surface_spacing_m": float(ws[g + HK.G_H0]),
                    "grid_floats": int(ws.size - HK.N_WS)})
            elif name == "stokes2":
                out[name]["morison_eval_cpu_us"] = eval_us(comp, ws, strips, hp)
    reg = out["stokes2"]["cpu_s"]
    for name in out:
        out[name]["cpu_ratio_over_regular"] = out[name]["cpu_s"] / reg
        if name.endswith("_grid"):
            out[name]["cpu_ratio_direct_over_grid"] = out[name[:-5] + "_direct"]["cpu_s"] / out[name]["cpu_s"]
    return {"note": "same case and path; only the sea (and the wind where named) differs. Target of issue 19: "
                    ">= 100 with the irregular sea. *_grid: waves.kinematics = grid (the default: every "
                    "component tabulated in time, along the heading and in depth, cubic Hermite, nodes filled "
                    "lazily; error bound fowt.hydro._kernel.grid_error_bound); *_direct: every component summed "
                    "at every strip (strip phases and exp(k ze) by recurrence up the hull, exact to ~1e-14). "
                    "morison_eval_*_cpu_us: one compiled Morison evaluation on the grid, on the recurrences and "
                    "with every strip's cos, sin and exp evaluated directly (W_DIRECT), consecutive steps of "
                    "0.01 s, same process, best of 5 x 1000",
            "load_average_1min": os.getloadavg()[0], "cases": out}


def full_case(duration: float | None = None, repeats: int = 3) -> dict:
    """The headline: OC3 case 1 for its whole duration (300 s, the controller study's length) as ``fowt run``
    runs it on the default (fused) path -- start-up equilibrium, output file and final checkpoint included,
    periodic checkpoints off -- best of ``repeats`` runs (a shared machine), wall and CPU."""
    from fowt.cases.oc3 import oc3_case
    from fowt.coupling.components import build_simulation
    from fowt.coupling.loop import run_simulation

    case = oc3_case(1) if duration is None else oc3_case(1, duration=duration)
    case = dataclasses.replace(case, output=dataclasses.replace(case.output, checkpoint_every=0.0))
    runs = []
    with tempfile.TemporaryDirectory() as d:
        run_simulation(build_simulation(dataclasses.replace(case, duration=0.1)), Path(d) / "w.h5", progress=False)
        for _ in range(repeats):
            sim = build_simulation(case, timing=False)
            t0, c0 = time.perf_counter(), time.process_time()
            run_simulation(sim, Path(d) / "run.h5", progress=False)
            runs.append((time.perf_counter() - t0, time.process_time() - c0))
        fused_share = sim._fused.n_steps / case.n_steps if sim._fused is not None else 0.0
    wall, cpu = min(w for w, _ in runs), min(c for _, c in runs)
    return {"case": case.name, "simulated_s": case.duration, "dt_s": case.dt, "wall_s": wall, "cpu_s": cpu,
            "real_time_factor": case.duration / wall, "real_time_factor_cpu": case.duration / cpu,
            "ms_per_step": 1e3 * wall / case.n_steps, "cpu_ms_per_step": 1e3 * cpu / case.n_steps,
            "fused_steps_share": fused_share, "runs_wall_cpu_s": runs, "load_average_1min": os.getloadavg()[0],
            "fused_kernels": fused_kernel_costs(case)}


def turbulent_case(duration: float | None = None, repeats: int = 2) -> dict:
    """OC3 case 1 in turbulent wind (issue 19): a generated IEC Kaimal box at TI 14 % (pyconturb, the default
    grid and dt of fowt.cases.turbulence, written as a .bts next to the case and read back), sampled at every
    actuator point in the fused step; side by side with the same case in power-law wind, alternately, best of
    ``repeats`` each (whole ``fowt run`` loops incl. start-up and output; the box generation, a one-off reused
    by later runs, is timed separately)."""
    from fowt.cases.oc3 import oc3_case
    from fowt.cases.turbulence import box_for_case
    from fowt.cases.presets import turbine
    from fowt.coupling.components import build_simulation
    from fowt.coupling.loop import run_simulation

    base = oc3_case(1) if duration is None else oc3_case(1, duration=duration)
    base = dataclasses.replace(base, output=dataclasses.replace(base.output, checkpoint_every=0.0))
    out = {}
    with tempfile.TemporaryDirectory() as d:
        wind = dataclasses.replace(base.wind, kind="turbulent", ti_percent=14.0, turbulence_seed=1,
                                   turbulence_duration=base.duration)
        turb = base.replace(wind=wind, file=str(Path(d) / "case.yaml"))
        t0, c0 = time.perf_counter(), time.process_time()
        box = box_for_case(turb, turbine(turb.turbine))
        out["box_generation_wall_s"], out["box_generation_cpu_s"] = time.perf_counter() - t0, \
            time.process_time() - c0
        out["box_shape_nt_ny_nz"] = list(box.u.shape[:3])
        out["box_dt_s"], out["box_spacing_m"] = box.dt, box.dy
        run_simulation(build_simulation(turb.replace(duration=0.1)), Path(d) / "w.h5", progress=False)
        runs = {"turbulent": [], "power_law": []}
        for _ in range(repeats):
            for name, case in (("turbulent", turb), ("power_law", base)):
                sim = build_simulation(case)
                t0, c0 = time.perf_counter(), time.process_time()
                run_simulation(sim, Path(d) / f"{name}.h5", progress=False)
                runs[name].append((time.perf_counter() - t0, time.process_time() - c0))
                if name == "turbulent":
                    out["fused_steps_share"] = sim._fused.n_steps / case.n_steps if sim._fused else 0.0
    for name, r in runs.items():
        wall, cpu = min(w for w, _ in r), min(c for _, c in r)
        out[name] = {"wall_s": wall, "cpu_s": cpu, "real_time_factor": base.duration / wall,
                     "real_time_factor_cpu": base.duration / cpu, "cpu_ms_per_step": 1e3 * cpu / base.n_steps}
    out["cpu_ratio_turbulent_over_power_law"] = out["turbulent"]["cpu_s"] / out["power_law"]["cpu_s"]
    out["simulated_s"], out["dt_s"], out["target_real_time_factor"] = base.duration, base.dt, 100.0
    out["load_average_1min"] = os.getloadavg()[0]
    return out


def unsteady_aero(duration: float = 60.0, repeats: int = 2) -> dict:
    """Issue 18: OC3 case 1 with the dynamic-stall model (aero.dynamic_stall: hgm), Oye's dynamic inflow
    (aero.dynamic_inflow: oye) and both, side by side with both off, alternately in one process, best of
    ``repeats`` (whole ``fowt run`` loops incl. start-up and output, default fused path). Ratios of CPU time
    against the run with both off; and the fused-kernel CPU cost per step of the force kernel with and without
    the dynamic-stall model (the same recorded chunk arguments)."""
    from fowt.cases.oc3 import oc3_case
    from fowt.coupling.components import build_simulation
    from fowt.coupling.loop import run_simulation

    base = oc3_case(1, duration=duration)
    base = dataclasses.replace(base, output=dataclasses.replace(base.output, checkpoint_every=0.0))
    variants = {"off": {}, "dynamic_stall": dict(dynamic_stall="hgm"), "dynamic_inflow": dict(dynamic_inflow="oye"),
                "both": dict(dynamic_stall="hgm", dynamic_inflow="oye")}
    cases = {k: dataclasses.replace(base, aero=dataclasses.replace(base.aero, **v)) for k, v in variants.items()}
    # the per-element BEM induction with the skewed-wake correction (wind.induction: element), alone and with
    # dynamic stall (AeroDyn's setting of the OC3 deck: BEMT per element, skew, unsteady aerodynamics)
    el = dataclasses.replace(base.wind, induction="element", skewed_wake=True)
    cases["element_skew"] = dataclasses.replace(base, wind=el)
    cases["element_skew_dynamic_stall"] = dataclasses.replace(base, wind=el, aero=dataclasses.replace(
        base.aero, dynamic_stall="hgm"))
    runs = {k: [] for k in cases}
    share = {}
    with tempfile.TemporaryDirectory() as d:
        for k, c in cases.items():       # warm-up: compilation and caches outside the measurement
            run_simulation(build_simulation(dataclasses.replace(c, duration=0.1)), Path(d) / "w.h5",
                           progress=False)
        for _ in range(repeats):
            for k, c in cases.items():
                sim = build_simulation(c)
                t0, c0 = time.perf_counter(), time.process_time()
                run_simulation(sim, Path(d) / f"{k}.h5", progress=False)
                runs[k].append((time.perf_counter() - t0, time.process_time() - c0))
                share[k] = sim._fused.n_steps / c.n_steps if sim._fused is not None else 0.0
    out = {"simulated_s": duration, "dt_s": base.dt, "load_average_1min": os.getloadavg()[0]}
    for k, r in runs.items():
        wall, cpu = min(w for w, _ in r), min(c for _, c in r)
        out[k] = {"wall_s": wall, "cpu_s": cpu, "real_time_factor": duration / wall,
                  "real_time_factor_cpu": duration / cpu, "cpu_ms_per_step": 1e3 * cpu / base.n_steps,
                  "fused_steps_share": share[k]}
    for k in cases:
        if k != "off":
            out[f"cpu_ratio_{k}_over_off"] = out[k]["cpu_s"] / out["off"]["cpu_s"]
    out["note"] = ("OpenFAST reference point (issue 18): OpenFAST v5.0.0 with WAMIT hydrodynamics ran this case "
                   "at 0.29x real time; AeroDyn in that deck has UA_Mod 3 and no DBEMT")


def drivetrain(duration: float = 300.0, repeats: int = 2) -> dict:
    """Issue 18: OC3 case 1 with the rigid and the torsional drivetrain (structure.drivetrain), alternately in one
    process, best of ``repeats`` whole ``fowt run`` loops (start-up and output included, default fused path):
    wall and CPU real-time factors, the CPU ratio torsional / rigid and the share of steps that ran fused."""
    from fowt.cases.oc3 import oc3_case
    from fowt.coupling.components import build_simulation
    from fowt.coupling.loop import run_simulation

    base = oc3_case(1, duration=duration)
    base = dataclasses.replace(base, output=dataclasses.replace(base.output, checkpoint_every=0.0))
    cases = {k: dataclasses.replace(base, structure=dataclasses.replace(base.structure, drivetrain=k))
             for k in ("rigid", "torsional")}
    runs = {k: [] for k in cases}
    share = {}
    with tempfile.TemporaryDirectory() as d:
        for k, c in cases.items():       # warm-up: compilation and caches outside the measurement
            run_simulation(build_simulation(dataclasses.replace(c, duration=0.1)), Path(d) / "w.h5",
                           progress=False)
        for _ in range(repeats):
            for k, c in cases.items():
                sim = build_simulation(c)
                t0, c0 = time.perf_counter(), time.process_time()
                run_simulation(sim, Path(d) / f"{k}.h5", progress=False)
                runs[k].append((time.perf_counter() - t0, time.process_time() - c0))
                share[k] = sim._fused.n_steps / c.n_steps if sim._fused is not None else 0.0
    out = {"simulated_s": duration, "dt_s": base.dt, "load_average_1min": os.getloadavg()[0]}
    for k, r in runs.items():
        wall, cpu = min(w for w, _ in r), min(c for _, c in r)
        out[k] = {"wall_s": wall, "cpu_s": cpu, "real_time_factor": duration / wall,
                  "real_time_factor_cpu": duration / cpu, "cpu_ms_per_step": 1e3 * cpu / base.n_steps,
                  "fused_steps_share": share[k]}
    out["cpu_ratio_torsional_over_rigid"] = out["torsional"]["cpu_s"] / out["rigid"]["cpu_s"]
    out["note"] = ("same case and path; only structure.drivetrain differs. OpenFAST v5.0.0 (ElastoDyn with the "
                   "drivetrain DOF, WAMIT hydrodynamics) ran this case at 0.29x real time. Target: >= 100.")
    return out


def tower(duration: float = 300.0, repeats: int = 3) -> dict:
    """Issue 18: OC3 case 1 with ``structure.tower`` rigid and flexible (two fore-aft and two side-side modes in
    the platform's compiled step) side by side, alternately in one process, best of ``repeats`` whole ``fowt
    run`` loops (start-up and output included, default fused path): wall and CPU real-time factors, the CPU ratio
    flexible / rigid, the share of steps that ran fused, and the compiled platform step's CPU cost per call
    (6 DoFs with a 6 x 6 solve against 10 DoFs with a 10 x 10 solve per RK4 stage)."""
    from fowt.cases.oc3 import oc3_case
    from fowt.coupling.components import build_simulation
    from fowt.coupling.loop import run_simulation

    base = oc3_case(1, duration=duration)
    base = dataclasses.replace(base, output=dataclasses.replace(base.output, checkpoint_every=0.0))
    cases = {k: dataclasses.replace(base, structure=dataclasses.replace(base.structure, tower=k))
             for k in ("rigid", "flexible")}
    runs = {k: [] for k in cases}
    share, step_us = {}, {}
    with tempfile.TemporaryDirectory() as d:
        for k, c in cases.items():       # warm-up: compilation and caches outside the measurement
            run_simulation(build_simulation(dataclasses.replace(c, duration=0.1)), Path(d) / "w.h5",
                           progress=False)
        for _ in range(repeats):
            for k, c in cases.items():
                sim = build_simulation(c)
                t0, c0 = time.perf_counter(), time.process_time()
                run_simulation(sim, Path(d) / f"{k}.h5", progress=False)
                runs[k].append((time.perf_counter() - t0, time.process_time() - c0))
                share[k] = sim._fused.n_steps / c.n_steps if sim._fused is not None else 0.0
        for k, c in cases.items():      # the platform step alone, on a live state
            sim = build_simulation(dataclasses.replace(c, duration=1.0))
            run_simulation(sim, Path(d) / f"p{k}.h5", progress=False)
            pk, blob, iv, st, _, _ = sim.platform._packed
            aero = np.zeros(10 if k == "flexible" else 6)
            aero[:6] = [8e5, 0, 0, 0, 5e7, 0.0]
            x0 = st.copy()
            best = math.inf
            for _ in range(5):
                st[:] = x0
                c0 = time.process_time()
                for i in range(500):
                    pk.platform_step(blob, iv, st, aero, 30.0 + c.dt * i, c.dt)
                best = min(best, 1e6 * (time.process_time() - c0) / 500)
            step_us[k] = best
    out = {"simulated_s": duration, "dt_s": base.dt, "load_average_1min": os.getloadavg()[0]}
    for k, r in runs.items():
        wall, cpu = min(w for w, _ in r), min(c for _, c in r)
        out[k] = {"wall_s": wall, "cpu_s": cpu, "real_time_factor": duration / wall,
                  "real_time_factor_cpu": duration / cpu, "cpu_ms_per_step": 1e3 * cpu / base.n_steps,
                  "fused_steps_share": share[k], "platform_step_cpu_us": step_us[k]}
    out["cpu_ratio_flexible_over_rigid"] = out["flexible"]["cpu_s"] / out["rigid"]["cpu_s"]
    out["platform_step_ratio_flexible_over_rigid"] = step_us["flexible"] / step_us["rigid"]
    out["note"] = ("same case and path; only structure.tower differs. OpenFAST v5.0.0 (ElastoDyn with the four "
                   "tower DOFs, WAMIT hydrodynamics) ran this case at 0.29x real time. Target: >= 100.")
    return out


#: the OC3 WAMIT files of the OpenFAST reference (the potential-flow benchmark's hull); FOWT_WAMIT_ROOT overrides
OC3_WAMIT_ROOT = "/work/shared/reference/openfast_oc3/model/5MW_Baseline/HydroData/Spar"


def potential_flow(duration: float = 60.0, repeats: int = 2) -> dict:
    """OC3 case 1 (default fused path) with ``hydro.model`` morison, hybrid (WAMIT potential flow + strip drag,
    HydroDyn's OC3 model) and potential side by side in this process: CPU real-time factors (best of
    ``repeats``), the ratio to Morison, and the compiled platform step's CPU cost per call for each (the
    potential part: 54 radiation states, the excitation sum, A_inf). Needs the WAMIT files (OC3_WAMIT_ROOT or
    $FOWT_WAMIT_ROOT); without them: a note, no numbers."""
    from fowt.cases.oc3 import oc3_case
    from fowt.cases.presets import nrel5mw_oc3
    from fowt.coupling.components import build_simulation
    from fowt.coupling.loop import run_simulation
    from fowt.coupling.platform_slot import FloatingPlatform

    root = os.environ.get("FOWT_WAMIT_ROOT", OC3_WAMIT_ROOT)
    if not Path(root + ".1").is_file():
        return {"note": f"no WAMIT files at {root}.*: potential-flow benchmark not run"}
    base = oc3_case(1, duration=duration)
    base = dataclasses.replace(base, output=dataclasses.replace(base.output, checkpoint_every=0.0))
    cases = {m: dataclasses.replace(base, hydro=dataclasses.replace(base.hydro, model=m, wamit_root=root))
             for m in ("morison", "hybrid", "potential")}
    out = {}
    with tempfile.TemporaryDirectory() as d:
        for name, c in cases.items():
            run_simulation(build_simulation(dataclasses.replace(c, duration=0.1)), Path(d) / "w.h5", progress=False)
        best = {k: (math.inf, math.inf) for k in cases}
        for _ in range(repeats):
            for name, c in cases.items():
                sim = build_simulation(c)
                t0, c0 = time.perf_counter(), time.process_time()
                run_simulation(sim, Path(d) / f"{name}.h5", progress=False)
                w, cp = time.perf_counter() - t0, time.process_time() - c0
                best[name] = (min(best[name][0], w), min(best[name][1], cp))
    tb = nrel5mw_oc3()
    for name, c in cases.items():
        slot = FloatingPlatform(c, tb)
        pk, blob, iv, st, _, _ = slot._packed
        slot._seat_compiled()
        aero = np.array([8e5, 0, 0, 0, 5e7, 0.0])
        x0 = st.copy()
        pk.platform_step(blob, iv, st, aero, 30.0, c.dt)
        step_us = math.inf
        for _ in range(5):
            st[:] = x0
            c0 = time.process_time()
            for i in range(500):
                pk.platform_step(blob, iv, st, aero, 30.0 + c.dt * i, c.dt)
            step_us = min(step_us, 1e6 * (time.process_time() - c0) / 500)
        w, cp = best[name]
        out[name] = {"simulated_s": c.duration, "wall_s": w, "cpu_s": cp, "real_time_factor": c.duration / w,
                     "real_time_factor_cpu": c.duration / cp, "cpu_ms_per_step": 1e3 * cp / c.n_steps,
                     "platform_step_cpu_us": step_us,
                     "radiation_states": 0 if slot.potential is None else int(slot.potential.z.size)}
    for name in out:
        out[name]["cpu_ratio_over_morison"] = out[name]["cpu_s"] / out["morison"]["cpu_s"]
        out[name]["platform_step_ratio_over_morison"] = (out[name]["platform_step_cpu_us"]
                                                         / out["morison"]["platform_step_cpu_us"])
    out["note"] = ("same case and path; only hydro.model differs. OpenFAST with WAMIT hydrodynamics on the same "
                   "case: 0.29x real time (issue 18, the reference run). Target: >= 100.")
    out["load_average_1min"] = os.getloadavg()[0]
    return out


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    if "--irregular-only" in sys.argv:
        print(json.dumps({"irregular_sea": irregular_sea()}, indent=2))
        sys.exit(0)
    if "--unsteady-only" in sys.argv:
        print(json.dumps({"unsteady_aero": unsteady_aero(float(args[0]) if args else 60.0)}, indent=2))
        sys.exit(0)
    if "--turbulent-only" in sys.argv:
        print(json.dumps({"turbulent_case": turbulent_case()}, indent=2))
        sys.exit(0)
    if "--drivetrain-only" in sys.argv:
        print(json.dumps({"drivetrain": drivetrain(float(args[0]) if args else 300.0)}, indent=2))
        sys.exit(0)
    if "--tower-only" in sys.argv:
        print(json.dumps({"tower": tower(float(args[0]) if args else 300.0)}, indent=2))
        sys.exit(0)
    if "--potential-only" in sys.argv:
        print(json.dumps({"potential_flow": potential_flow(float(args[0]) if args else 60.0)}, indent=2))
        sys.exit(0)
    full = full_case()
    res = {"real_time_factor": full["real_time_factor"], "real_time_factor_cpu": full["real_time_factor_cpu"],
           "target_real_time_factor": 100.0, "headline": "OC3 case 1, its full 300 s at dt = 0.01 s, one core, "
           "whole `fowt run` loop incl. start-up and output (full_case); breakdown_run: the same on a shorter "
           "run with the per-slot timers, the per-step path and the numpy path side by side",
           "full_case": full, "irregular_sea": irregular_sea()}
    res["turbulent_case"] = turbulent_case()
    res["unsteady_aero"] = unsteady_aero()
    res["potential_flow"] = potential_flow()
    res["drivetrain"] = drivetrain()
    res["tower"] = tower()
    res["breakdown_run"] = main(float(args[0]) if args else 60.0)
    res["hydro_structure_old_vs_new"] = hydro_structure_old_vs_new()
    if "--no-compile-time" not in sys.argv:
        res["numba_first_run"] = numba_compile_time()
    print(json.dumps(res, indent=2))
