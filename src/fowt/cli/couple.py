"""``fowt couple CASE_FOAM``: run a case written by ``fowt foam`` with OpenFOAM solving the flow.

fowt starts OpenFOAM itself (serial, or decomposed under ``mpirun -np N ... -parallel``), talks to the
``fowtActuatorSource`` fvOption through the file or socket transport (docs/exchange_protocol.md) and runs
the coupled loop (:mod:`fowt.coupling.loop`) of the case's ``case.yaml`` with
:class:`fowt.coupling.external.ExternalFlow` as its flow model. Output: ``fowt_out/run.h5`` (the same HDF5
channels as every other run), ``fowt_out/checkpoint.h5`` (aligned with OpenFOAM's write interval) and
``fowt_out/exchange.h5`` (what crossed the boundary each step). Any fault (OpenFOAM died, stalled past the
timeout, sent a corrupt frame or a frame for another step) stops both sides: fowt prints the reason, keeps
the last consistent checkpoint, and exits with status 3. ``--restart`` continues from the checkpoint with
OpenFOAM restarted from the matching time directory. Ctrl-C: OpenFOAM writes the fields of fowt's checkpoint
time and ends; exit status 130.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np

from fowt.errors import InputError

EXIT_FAULT = 3


# --------------------------------------------------------------------------------------------- runtime


def adapter_info() -> dict:
    """Where ``fowt foam build-adapter`` put the library (``$FOWT_OPENFOAM_HOME/adapter.json``)."""
    home = Path(os.environ.get("FOWT_OPENFOAM_HOME")
                or Path(os.environ.get("XDG_DATA_HOME", Path.home() / ".local/share")) / "fowt/openfoam")
    info_file = home / "adapter.json"
    if not info_file.exists():
        raise InputError("adapter", str(info_file), "a built adapter (run `fowt foam build-adapter`)")
    info = json.loads(info_file.read_text())
    if not Path(info["library"]).exists():
        raise InputError("adapter", info["library"], "an existing libfowtFoamAdapter.so (rebuild it)")
    from fowt.coupling.exchange import PROTOCOL_VERSION

    built = info.get("protocol_version")
    if built != PROTOCOL_VERSION:
        raise InputError("adapter", f"{info['library']} (exchange protocol v{built})",
                         f"an adapter of exchange protocol v{PROTOCOL_VERSION}, the one this fowt speaks "
                         "(rebuild it: fowt foam build-adapter)")
    return info


def openfoam_adapter(solver: str = "pimpleFoam") -> tuple[dict | None, str]:
    """(:func:`adapter_info`, "") when ``solver`` is on the PATH and the adapter is built, else (None, why not)."""
    import shutil

    if shutil.which(solver) is None:
        return None, f"{solver} not on the PATH"
    try:
        return adapter_info(), ""
    except InputError as exc:
        return None, str(exc)


def foam_env(info: dict) -> dict:
    env = dict(os.environ)
    env["WM_PROJECT_DIR"] = info["wm_project_dir"]
    env["LD_LIBRARY_PATH"] = info["lib_dir"] + (":" + env["LD_LIBRARY_PATH"] if env.get("LD_LIBRARY_PATH") else "")
    return env


def _set_dict(path: Path, **entries) -> None:
    from foamlib import FoamFile

    with FoamFile(path) as f:
        for k, v in entries.items():
            f[k] = v


def prepare_case(case: Path, spec, n_procs: int, start_time: float, n_steps: int, env: dict) -> None:
    """Mesh (Allrun.pre) when missing, run controls for this run, decomposition for n_procs."""
    from fowt.cases.foam import decomposition_for

    if not (case / "constant/polyMesh/owner").exists():
        r = subprocess.run(["bash", str(case / "Allrun.pre")], env=dict(env, FOWT_NP="1"), capture_output=True,
                           text=True, timeout=600)
        if r.returncode != 0:
            raise InputError("CASE", str(case), f"a case whose Allrun.pre succeeds:\n{r.stdout[-2000:]}")
    end = start_time + n_steps * spec.dt
    _set_dict(case / "system/controlDict", startFrom="startTime", startTime=start_time, endTime=end)
    if n_procs > 1:
        n = decomposition_for(spec, n_procs)
        _set_dict(case / "system/decomposeParDict", numberOfSubdomains=n_procs,
                  simpleCoeffs={"n": n, "delta": 0.001}, hierarchicalCoeffs={"n": n, "delta": 0.001, "order": "xyz"})
        procs = sorted(case.glob("processor[0-9]*"))
        if len(procs) != n_procs:
            cmd = ["decomposePar", "-case", str(case), "-force"]
            if start_time > 0:
                cmd += ["-time", _fmt_time(case, start_time)]
            r = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=600)
            if r.returncode != 0:
                raise InputError("--np", n_procs, f"a decomposable case (decomposePar failed:\n{r.stdout[-1500:]})")
    elif start_time > 0:
        _fmt_time(case, start_time)  # the serial restart needs the time directory


def _fmt_time(case: Path, t: float) -> str:
    if t == 0:
        return "0"
    for p in list(case.iterdir()) + list(case.glob("processor0/*")):
        try:
            if abs(float(p.name) - t) < 1e-9 * max(1.0, t):
                return p.name
        except ValueError:
            continue
    raise InputError("--restart", t, "a time directory of OpenFOAM at the checkpoint time")


def _write_h5_atomic(path: Path, groups: dict[str, dict[str, np.ndarray]], attrs: dict) -> None:
    import h5py

    from fowt.io import atomic_write

    def write(tmp):
        with h5py.File(tmp, "w") as h5:
            for key, value in attrs.items():
                h5.attrs[key] = value
            for gname, data in groups.items():
                g = h5.require_group(gname)
                for k, v in data.items():
                    g.create_dataset(k, data=np.asarray(v))

    atomic_write(path, write)


def stop_process(proc: subprocess.Popen, grace: float = 10.0) -> None:
    """End the OpenFOAM process group we started: SIGCONT + SIGTERM, then SIGKILL after ``grace``."""
    if proc.poll() is not None:
        return
    try:
        pgid = os.getpgid(proc.pid)
        os.killpg(pgid, signal.SIGCONT)
        os.killpg(pgid, signal.SIGTERM)
    except ProcessLookupError:
        return
    try:
        proc.wait(grace)
    except subprocess.TimeoutExpired:
        try:
            os.killpg(pgid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        proc.wait(grace)


def run_coupled(case: str | os.PathLike, transport: str = "file", n_procs: int = 1, n_steps: int | None = None,
                timeout: float | None = None, restart: bool = False, out_dir: str | os.PathLike | None = None,
                progress: bool = True, address: str | None = None, overwrite: bool = False) -> dict:
    """Run OpenFOAM coupled to fowt's loop (:mod:`fowt.coupling.loop`) on the case's ``case.yaml``.

    ``n_steps`` is the total number of steps of the run (the end time is ``n_steps * dt``; a restart continues
    to it). Returns a summary dict; exchange faults give ``status == "fault"`` (nothing raised), Ctrl-C raises
    KeyboardInterrupt after both sides stopped. An output directory holding a run is refused
    (:class:`fowt.errors.ResultExistsError`) unless ``restart`` continues it or ``overwrite`` replaces it."""
    from fowt.cases.case import load_case
    from fowt.cases.foam import FoamCaseSpec, external_case
    from fowt.coupling import exchange as ex
    from fowt.coupling.checkpoint import read_checkpoint
    from fowt.coupling.components import build_simulation
    from fowt.coupling.external import ExternalFlow
    from fowt.coupling.loop import run_simulation
    from fowt.errors import FowtError

    case = Path(case).resolve()
    meta_file = case / "fowt_case.json"
    if not meta_file.exists() or not (case / "case.yaml").exists():
        raise InputError("CASE", str(case), "a case directory written by `fowt foam` (fowt_case.json, case.yaml)")
    raw = json.loads(meta_file.read_text())
    raw["monitor_point"] = tuple(raw.get("monitor_point") or ())
    raw["decomposition_n"] = tuple(raw.get("decomposition_n") or ())
    spec = FoamCaseSpec(**raw)
    if transport not in ("file", "socket"):
        raise InputError("--transport", transport, "file or socket")
    if n_procs < 1:
        raise InputError("--np", n_procs, "a positive number of MPI ranks")
    timeout = float(timeout or spec.timeout)
    total = int(n_steps or spec.n_steps)
    spec = spec.with_(n_steps=total)
    out = Path(out_dir) if out_dir else case / "fowt_out"
    if restart and overwrite:
        raise InputError("--overwrite", "with --restart", "one of them: --restart continues the run in place, "
                         "--overwrite replaces it")
    if not restart:   # never replace a coupled run (and OpenFOAM's time directories of it) silently
        from fowt.coupling.output import RUN_FILES, existing_run
        from fowt.errors import ResultExistsError

        held = existing_run(out)
        if held and not overwrite:
            raise ResultExistsError(f"{out} already holds a run: {held}; --overwrite replaces it (and "
                                    "OpenFOAM's time directories), --restart continues it")
        for name in RUN_FILES if held else ():
            (out / name).unlink(missing_ok=True)
    out.mkdir(parents=True, exist_ok=True)
    ckpt_path = out / "checkpoint.h5"
    info = adapter_info()
    env = foam_env(info)

    fcase = external_case(spec, load_case(case / "case.yaml"))
    from fowt.coupling.components import case_turbine
    from fowt.coupling.fllc import LoopCorrection

    # the filtered lifting-line correction runs on the fowt side (the fvOption only spreads the forces)
    from fowt.coupling.les import LESSettings

    # and the line kernel of the built-in LES: eps_axis = span_eps x the finest cell along the blades
    flow = ExternalFlow(None, dt=spec.dt, eps_min=spec.kernel_eps,
                        fllc=LoopCorrection(case_turbine(fcase), fcase.aero.n_points),
                        span_width=LESSettings().span_eps * spec.finest_cell)
    flow.rho = float(fcase.aero.rho_air)
    sim = build_simulation(fcase, flow=flow)
    pose = sim.platform.pose() if sim.platform is not None else np.zeros(6)
    kin = sim.rotor.kinematics(pose, np.zeros(6), sim.azimuth, sim.rotor_speed, sim.pitch, sim.deform)
    flow.aux_points = np.asarray(kin.monitor, dtype=float)[None, :]   # the loop's inflow monitor
    t0, k0 = 0.0, 0
    if restart:
        if not ckpt_path.exists():
            raise InputError("--restart", str(ckpt_path), "a checkpoint written by an earlier fowt couple")
        states, _ = read_checkpoint(ckpt_path)
        t0, k0 = float(np.ravel(states["flow"]["time"])[0]), int(np.ravel(states["flow"]["step"])[0])
    if k0 >= total:
        raise InputError("--steps", total, f"more than the {k0} steps already done")
    prepare_case(case, spec, n_procs, t0, total - k0, env)

    # ---- transport and launch
    server = None
    xdir = case / "fowt_exchange"
    env.update(FOWT_EXCHANGE_TRANSPORT=transport, FOWT_EXCHANGE_TIMEOUT=str(timeout))
    if transport == "file":
        tr = ex.FileTransport(xdir, "fowt", timeout=timeout, clean=True)
        env["FOWT_EXCHANGE_DIR"] = str(xdir)
    else:
        server = ex.SocketServer(address or "tcp:127.0.0.1:0", timeout=timeout)
        token = ex.new_token()
        env.update(FOWT_EXCHANGE_ADDRESS=server.address, FOWT_EXCHANGE_TOKEN=token)
    cmd = [spec.solver, "-case", str(case)]
    if n_procs > 1:
        mpi = ["mpirun", "-np", str(n_procs), "--oversubscribe", "--mca", "mpi_yield_when_idle", "1"]
        if os.geteuid() == 0:
            mpi.insert(1, "--allow-run-as-root")
        for var in ("FOWT_EXCHANGE_TRANSPORT", "FOWT_EXCHANGE_TIMEOUT", "FOWT_EXCHANGE_DIR", "FOWT_EXCHANGE_ADDRESS",
                    "FOWT_EXCHANGE_TOKEN", "FOWT_EXCHANGE_FAULT", "WM_PROJECT_DIR", "LD_LIBRARY_PATH"):
            if var in env:
                mpi += ["-x", var]
        cmd = mpi + cmd + ["-parallel"]
    log_path = case / f"log.{spec.solver}"
    log = open(log_path, "ab" if restart else "wb")
    proc = subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    (out / "cfd.pid").write_text(f"{proc.pid}\n")
    alive = lambda: proc.poll() is None  # noqa: E731
    status, message = "ok", ""
    interrupted = False
    try:
        if server is not None:
            tr = server.accept(token, peer_alive=alive)
        tr.peer_alive = alive
        flow.transport = tr
        run_simulation(sim, out / "run.h5", checkpoint=ckpt_path, duration=total * spec.dt, restart=restart,
                       progress=progress, guard_every=spec.write_interval)
        try:
            rc = proc.wait(timeout)
        except subprocess.TimeoutExpired:
            raise ex.ExchangeTimeout(f"{spec.solver} did not finish within {timeout:g} s after the last step")
        if rc != 0:
            raise ex.PeerDied(f"{spec.solver} exited with status {rc} after the last step (see {log_path})")
    except FowtError as exc:   # exchange faults, divergence: the loop already wrote its last good checkpoint
        status, message = "fault", str(exc)
    except KeyboardInterrupt:
        status, message, interrupted = "interrupted", "interrupted by the user", True
        if alive() and flow.transport is not None:
            try:
                flow.stop()          # OpenFOAM writes the fields of fowt's checkpoint time and ends
                proc.wait(min(timeout, 60))
            except Exception:  # noqa: BLE001 - best effort on the way out
                pass
    finally:
        stop_process(proc)
        log.close()
        flow.close()
        if server is not None:
            server.close()
        _write_exchange_log(out / "exchange.h5", flow, {"solver": spec.solver, "n_procs": n_procs,
                                                        "transport": transport, "status": status,
                                                        "message": message, "first_step": k0,
                                                        "protocol_version": ex.PROTOCOL_VERSION})
    ck_step = None
    if ckpt_path.exists():
        ck_step = int(np.ravel(read_checkpoint(ckpt_path)[0]["flow"]["step"])[0])
    if status == "fault" and ck_step is not None:
        message += f"; last consistent checkpoint: step {ck_step} (t = {ck_step * spec.dt:g} s)"
    summary = {"status": status, "message": message, "steps_done": len(flow.record["time"]), "first_step": k0,
               "checkpoint": str(ckpt_path) if ckpt_path.exists() else None, "checkpoint_step": ck_step,
               "output": str(out / "run.h5"), "exchange_log": str(out / "exchange.h5"), "log": str(log_path),
               "returncode": proc.returncode}
    if interrupted:
        raise KeyboardInterrupt
    return summary


def _write_exchange_log(path: Path, flow, attrs: dict) -> None:
    """What crossed the boundary each step (velocity points and velocities, force points, forces, eps) and
    the CFD's META (applied force integral of the previous step, timings)."""
    from fowt.coupling.exchange import META_FIELDS

    rec = flow.record
    if not rec["time"]:
        return
    meta = {k: np.array([m[k] for m in flow.meta[: len(rec["time"])]]) for k in META_FIELDS}
    _write_h5_atomic(path, {"steps": {k: np.asarray(v) for k, v in rec.items()}, "cfd": meta}, attrs)


# --------------------------------------------------------------------------------------------- CLI


def register(subparsers) -> None:
    p = subparsers.add_parser("couple", help="run an OpenFOAM case (from `fowt foam`) coupled to fowt",
                              description=__doc__.split("\n\n")[0])
    p.add_argument("case", metavar="CASE_FOAM", help="case directory written by `fowt foam`")
    p.add_argument("--transport", choices=("file", "socket"), default=None, help="exchange transport "
                   "(default: the case's)")
    p.add_argument("--address", default=None, help="socket address, tcp:127.0.0.1:PORT or unix:/path "
                   "(default: a free TCP port on 127.0.0.1)")
    p.add_argument("--np", type=int, default=1, dest="n_procs", help="MPI ranks (decomposes the case; "
                   "method simple)")
    p.add_argument("--steps", type=int, default=None, help="total coupled steps of the run, end time = steps x "
                   "dt (default: the case's; a restart continues to it)")
    p.add_argument("--timeout", type=float, default=None, help="seconds any exchange wait may take")
    p.add_argument("--restart", action="store_true", help="continue from fowt_out/checkpoint.h5 (OpenFOAM "
                   "restarts from the matching time directory)")
    p.add_argument("--out", default=None, help="output directory (default CASE_FOAM/fowt_out)")
    p.add_argument("--overwrite", action="store_true", help="replace the run already in the output directory "
                   "(without it fowt refuses to)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=_main)


def resume_command(args) -> str:
    """The exact ``fowt couple`` command that continues this run from its checkpoint."""
    import shlex

    cmd = ["fowt", "couple", str(args.case), "--restart"]
    for flag, value in (("--transport", args.transport), ("--np", args.n_procs if args.n_procs != 1 else None),
                        ("--steps", args.steps), ("--timeout", args.timeout), ("--out", args.out),
                        ("--address", args.address)):
        if value is not None:
            cmd += [flag, f"{value:g}" if isinstance(value, float) else str(value)]
    return " ".join(shlex.quote(c) for c in cmd)


def _main(args) -> int:
    from fowt.cli import print_json

    case = Path(args.case)
    transport = args.transport
    if transport is None:
        meta = case / "fowt_case.json"
        transport = json.loads(meta.read_text()).get("transport", "file") if meta.exists() else "file"
    ckpt = (Path(args.out) if args.out else case / "fowt_out") / "checkpoint.h5"
    try:
        summary = run_coupled(case, transport=transport, n_procs=args.n_procs, n_steps=args.steps,
                              timeout=args.timeout, restart=args.restart, out_dir=args.out,
                                  progress=not args.json, address=args.address, overwrite=args.overwrite)
    except KeyboardInterrupt:
        if ckpt.exists():
            print(f"fowt couple: checkpoint {ckpt}; resume with: {resume_command(args)}", file=sys.stderr)
        raise
    if args.json:
        print_json(summary)
    elif summary["status"] == "ok":
        print(f"fowt couple: {summary['steps_done']} steps -> {summary['output']} (exchange log "
              f"{summary['exchange_log']})")
    if summary["status"] != "ok":
        print(f"fowt couple: error: {summary['message']}", file=sys.stderr)
        print(f"fowt couple: checkpoint {summary['checkpoint']}, time series {summary['output']}, "
              f"OpenFOAM log {summary['log']}", file=sys.stderr)
        if summary["checkpoint"]:
            print(f"fowt couple: resume with: {resume_command(args)}", file=sys.stderr)
        return EXIT_FAULT
    return 0


__all__ = ["run_coupled", "adapter_info", "EXIT_FAULT"]
