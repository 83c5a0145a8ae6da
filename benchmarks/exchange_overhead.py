"""Time per coupled step spent in the fowt <-> CFD exchange (protocol v1) for ~170 actuator points, file vs
socket transport, against the flow-solve time of the same case. Prints JSON.

1. ``python_peer``: round trip with a CFD stand-in process (fowt.coupling.exchange.CfdPeer) that answers
   immediately, so the whole step is exchange: the transport's own cost (framing, checksums, rename or
   socket I/O, polling latency).
2. ``openfoam`` (when OpenFOAM and the adapter are installed): the small coupled case (pimpleFoam, coarse box,
   NREL 5-MW, fixed speed and pitch, rigid) run through ``fowt couple`` (the coupled loop). Per step the
   adapter reports its wall time of the step and the time it waited for fowt's forces; fowt measures its own
   compute time. Exchange = CFD wait - fowt compute (mean; single steps can go negative on a loaded machine
   when the CFD is descheduled right after it sent its frame); flow solve = CFD step - CFD wait; the whole
   CFD wait over the step is an upper bound of the exchange fraction. Target: exchange under 5 % of the step.

The machine is shared and noisy: both transports are measured side by side in one run and reported as ratios.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import multiprocessing as mp
import resource
import shutil
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from fowt.coupling import exchange as ex  # noqa: E402
from fowt.coupling.external import ExternalFlow  # noqa: E402

N_PER_BLADE = 47          # 3 x 47 blade points + nacelle and tower points = 169 (OpenFOAM runs)


def _uniform(points, t):
    u = np.zeros_like(points)
    u[:, 0] = 11.4
    return u


def _peer_file(directory, steps):
    ex.CfdPeer(ex.FileTransport(directory, "cfd", timeout=30), _uniform).run(steps)


def _peer_socket(address, token, steps):
    ex.CfdPeer(ex.connect(address, token, timeout=30), _uniform).run(steps)


def python_peer(transport: str, steps: int, n_points: int) -> dict:
    tmp = Path(tempfile.mkdtemp(prefix="fowt-xbench-"))
    ctx = mp.get_context("fork")
    try:
        if transport == "file":
            tr = ex.FileTransport(tmp, "fowt", timeout=30, clean=True)
            proc = ctx.Process(target=_peer_file, args=(tmp, steps + 1))
            proc.start()
        else:
            server = ex.SocketServer("tcp:127.0.0.1:0", timeout=30)
            token = ex.new_token()
            proc = ctx.Process(target=_peer_socket, args=(server.address, token, steps + 1))
            proc.start()
            tr = server.accept(token)
        flow = ExternalFlow(tr, dt=0.05)
        pts = np.random.default_rng(0).uniform(-63, 63, (n_points, 3))
        forces = np.ones((n_points, 3))
        eps = np.full(n_points, 4.0)
        times = []
        for k in range(steps + 1):
            t0 = time.perf_counter()
            flow.sample(pts)
            flow.spread(pts, forces, eps)
            flow.advance(0.05)
            if k:               # the first step includes the peer's start-up
                times.append(time.perf_counter() - t0)
        proc.join(30)
        tr.close()
        if transport == "socket":
            server.close()
        t = np.array(times)
        return {"round_trip_ms_median": 1e3 * float(np.median(t)), "round_trip_ms_p95": 1e3 * float(np.percentile(t, 95)),
                "steps": steps}
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def openfoam_case(transport: str, steps: int, workdir: Path, meshed: Path | None) -> tuple[dict, Path]:
    import h5py

    from fowt.cases.case import load_case
    from fowt.cases.foam import FoamCaseSpec, write_foam_case
    from fowt.coupling.openfoam import run_coupled, run_mesh

    if meshed is None:
        spec = FoamCaseSpec(scale=0.5, cell_size=24.0, rotor_refinement=1, dt=0.1, n_steps=steps,
                            write_interval=1000, timeout=60.0)
        meshed = write_foam_case(spec, workdir / "meshed")
        case = load_case(meshed)   # 47 points per blade + nacelle + tower = 169 actuator points
        case.replace(aero=dataclasses.replace(case.aero, n_points=N_PER_BLADE)).write(meshed)
        run_mesh(meshed)
    case = workdir / transport
    shutil.copytree(meshed, case)
    summary = run_coupled(case, transport=transport, n_steps=steps, progress=False)
    if summary["status"] != "ok":
        raise RuntimeError(summary["message"])
    with h5py.File(case / "fowt_out/exchange.h5", "r") as h5:
        wait = np.asarray(h5["cfd/wait_time"])[2:]       # META of step k+1 describes CFD step k
        step = np.asarray(h5["cfd/step_time"])[2:]
        compute = np.asarray(h5["steps/fowt_time"])[1:-1]
        n_points = int(h5["steps/velocity"].shape[1])
    exchange = wait - compute
    solve = step - wait
    return ({"points": n_points,
             "exchange_ms_mean": 1e3 * float(np.mean(exchange)),
             "cfd_wait_ms_median": 1e3 * float(np.median(wait)),
             "flow_solve_ms_median": 1e3 * float(np.median(solve)),
             "fowt_compute_ms_median": 1e3 * float(np.median(compute)),
             "cfd_step_ms_median": 1e3 * float(np.median(step)),
             "exchange_fraction_of_step": float(max(np.mean(exchange), 0.0) / np.mean(step)),
             # the CFD's whole wait (exchange + fowt's compute) bounds the exchange from above
             "exchange_fraction_upper_bound": float(np.mean(wait) / np.mean(step)),
             "steps": int(len(step))}, meshed)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=200, help="round trips for the Python peer")
    ap.add_argument("--foam-steps", type=int, default=30, help="coupled OpenFOAM steps per transport")
    ap.add_argument("--no-openfoam", action="store_true")
    args = ap.parse_args()
    tracemalloc.start()
    n_points = 170
    result: dict = {"points": n_points, "python_peer": {}}
    for transport in ("file", "socket"):
        result["python_peer"][transport] = python_peer(transport, args.steps, n_points)
    pp = result["python_peer"]
    result["python_peer"]["file_over_socket"] = pp["file"]["round_trip_ms_median"] / pp["socket"]["round_trip_ms_median"]
    if not args.no_openfoam:
        try:
            from fowt.coupling.openfoam import adapter_info

            adapter_info()
            have = shutil.which("pimpleFoam") is not None
        except Exception as exc:  # noqa: BLE001 - report why it was skipped
            have, why = False, str(exc)
        if have:
            work = Path(tempfile.mkdtemp(prefix="fowt-xbench-foam-"))
            try:
                meshed = None
                result["openfoam"] = {}
                for transport in ("file", "socket"):
                    result["openfoam"][transport], meshed = openfoam_case(transport, args.foam_steps, work, meshed)
                of = result["openfoam"]
                result["openfoam"]["target_exchange_fraction"] = 0.05
                result["openfoam"]["meets_target"] = all(of[t]["exchange_fraction_of_step"] < 0.05
                                                         for t in ("file", "socket"))
            finally:
                shutil.rmtree(work, ignore_errors=True)
        else:
            result["openfoam"] = {"skipped": why if "why" in locals() else "pimpleFoam not on PATH"}
    _, peak = tracemalloc.get_traced_memory()
    result["peak_python_heap_mb"] = peak / 2 ** 20
    result["max_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
