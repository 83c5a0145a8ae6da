"""OpenFOAM as the flow of a coupled run: the adapter and OpenFOAM's environment, a case of
:func:`fowt.cases.foam.write_foam_case` prepared for one run, the solver launched and the exchange supervised.

:func:`run_coupled` starts OpenFOAM itself (serial, or decomposed under ``mpirun -np N ... -parallel``), talks to
the ``fowtActuatorSource`` fvOption through the file or socket transport (docs/exchange_protocol.md) and runs
the coupled loop (:mod:`fowt.coupling.loop`) of the case's ``case.yaml`` with
:class:`fowt.coupling.external.ExternalFlow` as its flow model. Output: ``fowt_out/run.h5`` (the same HDF5
channels as every other run), ``fowt_out/checkpoint.h5`` (aligned with OpenFOAM's write interval) and
``fowt_out/exchange.h5`` (what crossed the boundary each step). Any fault (OpenFOAM died, stalled past the
timeout, sent a corrupt frame or a frame for another step) stops both sides and is reported in the summary with
the last consistent checkpoint. A restart continues from the checkpoint with OpenFOAM restarted from the
matching time directory. Ctrl-C: OpenFOAM writes the fields of fowt's checkpoint time and ends. ``fowt couple``
and ``fowt foam`` call this module.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from fowt.errors import InputError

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
    """This process's environment with the OpenFOAM installation the adapter was built against."""
    env = dict(os.environ)
    env["WM_PROJECT_DIR"] = info["wm_project_dir"]
    env["LD_LIBRARY_PATH"] = info["lib_dir"] + (":" + env["LD_LIBRARY_PATH"] if env.get("LD_LIBRARY_PATH") else "")
    return env


def openfoam_env() -> dict:
    """Environment to run Debian's OpenFOAM binaries (they need WM_PROJECT_DIR/etc)."""
    env = dict(os.environ)
    try:
        return foam_env(adapter_info())
    except InputError:
        pass
    if not env.get("WM_PROJECT_DIR") and Path("/usr/share/openfoam/etc/controlDict").exists():
        env["WM_PROJECT_DIR"] = "/usr/share/openfoam"
    return env


def run_mesh(root: Path) -> str:
    """Run the case's ``Allrun.pre`` (blockMesh, refineMesh, checkMesh); checkMesh's verdict."""
    r = subprocess.run(["bash", str(Path(root) / "Allrun.pre")], env=dict(openfoam_env(), FOWT_NP="1"),
                       capture_output=True, text=True, timeout=900)
    if r.returncode != 0:
        raise InputError("--mesh", str(root), f"a mesh that builds; Allrun.pre failed:\n{r.stdout[-2000:]}")
    text = (Path(root) / "log.checkMesh.0").read_text()
    return "Mesh OK" if "Mesh OK." in text else "checkMesh reported problems"


def build_adapter(prefix: str | None, jobs: int | None) -> int:
    """Compile the fowtActuatorSource fvOption (``adapter/build.sh``); the script's exit status."""
    script = Path(__file__).resolve().parent / "adapter" / "build.sh"
    cmd = ["bash", str(script)]
    if prefix:
        cmd += ["--prefix", prefix]
    if jobs:
        cmd += ["--jobs", str(jobs)]
    return subprocess.call(cmd, stdout=sys.stdout, stderr=sys.stderr)


# --------------------------------------------------------------------------------------------- the case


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


# --------------------------------------------------------------------------------------------- the process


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


#: the environment every MPI rank needs (``mpirun -x``)
_MPI_EXPORTS = ("FOWT_EXCHANGE_TRANSPORT", "FOWT_EXCHANGE_TIMEOUT", "FOWT_EXCHANGE_DIR", "FOWT_EXCHANGE_ADDRESS",
                "FOWT_EXCHANGE_TOKEN", "FOWT_EXCHANGE_FAULT", "WM_PROJECT_DIR", "LD_LIBRARY_PATH")


def _solver_command(solver: str, case: Path, n_procs: int, env: dict) -> list[str]:
    """The solver on the case, serial or under ``mpirun -np n_procs ... -parallel``."""
    cmd = [solver, "-case", str(case)]
    if n_procs > 1:
        mpi = ["mpirun", "-np", str(n_procs), "--oversubscribe", "--mca", "mpi_yield_when_idle", "1"]
        if os.geteuid() == 0:
            mpi.insert(1, "--allow-run-as-root")
        for var in _MPI_EXPORTS:
            if var in env:
                mpi += ["-x", var]
        cmd = mpi + cmd + ["-parallel"]
    return cmd


# --------------------------------------------------------------------------------------------- the coupled run


@dataclass
class _CoupledRun:
    """What the parts of :func:`run_coupled` share: the settings, then what set-up and launch made."""

    case: Path
    spec: Any                 # fowt.cases.foam.FoamCaseSpec, n_steps = the run's total
    out: Path
    transport: str
    n_procs: int
    timeout: float
    restart: bool
    progress: bool
    address: str | None
    env: dict = field(default_factory=dict)
    flow: Any = None          # fowt.coupling.external.ExternalFlow
    sim: Any = None           # fowt.coupling.loop.Simulation
    t0: float = 0.0           # time and step the run starts from (a restart: the checkpoint's)
    k0: int = 0
    proc: subprocess.Popen | None = None
    log: Any = None
    server: Any = None        # fowt.coupling.exchange.SocketServer (socket transport)
    token: str = ""
    channel: Any = None       # the file transport, or the socket's once accepted

    @property
    def total(self) -> int:
        return int(self.spec.n_steps)

    @property
    def ckpt_path(self) -> Path:
        return self.out / "checkpoint.h5"

    @property
    def log_path(self) -> Path:
        return self.case / f"log.{self.spec.solver}"

    def alive(self) -> bool:
        return self.proc.poll() is None


def run_coupled(case: str | os.PathLike, transport: str | None = "file", n_procs: int = 1,
                n_steps: int | None = None, timeout: float | None = None, restart: bool = False,
                out_dir: str | os.PathLike | None = None, progress: bool = True, address: str | None = None,
                overwrite: bool = False) -> dict:
    """Run OpenFOAM coupled to fowt's loop (:mod:`fowt.coupling.loop`) on the case's ``case.yaml``.

    ``transport`` None: the case's (``fowt_case.json``). ``n_steps`` is the total number of steps of the run
    (the end time is ``n_steps * dt``; a restart continues to it). Returns a summary dict; exchange faults give
    ``status == "fault"`` (nothing raised), Ctrl-C raises KeyboardInterrupt after both sides stopped. An output
    directory holding a run is refused (:class:`fowt.errors.ResultExistsError`) unless ``restart`` continues it
    or ``overwrite`` replaces it."""
    run = _set_up(Path(case).resolve(), transport, n_procs, n_steps, timeout, restart=restart, out_dir=out_dir,
                  progress=progress, address=address, overwrite=overwrite)
    _launch(run)
    status, message, interrupted = _exchange(run)
    summary = _summary(run, status, message)
    if interrupted:
        raise KeyboardInterrupt
    return summary


def _read_spec(case: Path, transport: str | None, n_procs: int, n_steps: int | None, timeout: float | None):
    """The case's FoamCaseSpec (``fowt_case.json``) for this run, the transport and the exchange timeout."""
    from fowt.cases.foam import FoamCaseSpec

    meta_file = case / "fowt_case.json"
    if not meta_file.exists() or not (case / "case.yaml").exists():
        raise InputError("CASE", str(case), "a case directory written by `fowt foam` (fowt_case.json, case.yaml)")
    raw = json.loads(meta_file.read_text())
    raw["monitor_point"] = tuple(raw.get("monitor_point") or ())
    raw["decomposition_n"] = tuple(raw.get("decomposition_n") or ())
    spec = FoamCaseSpec(**raw)
    transport = spec.transport if transport is None else transport
    if transport not in ("file", "socket"):
        raise InputError("--transport", transport, "file or socket")
    if n_procs < 1:
        raise InputError("--np", n_procs, "a positive number of MPI ranks")
    timeout = float(timeout or spec.timeout)
    return spec.with_(n_steps=int(n_steps or spec.n_steps)), transport, timeout


def _claim_output(out: Path, restart: bool, overwrite: bool) -> None:
    """The output directory, emptied of an earlier run only when ``overwrite`` says so."""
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


def _coupled_simulation(case: Path, spec):
    """The fowt side: the case's simulation with an :class:`ExternalFlow` as its flow; (flow, simulation)."""
    from fowt.cases.case import load_case
    from fowt.cases.foam import external_case
    from fowt.coupling.les import LESSettings
    from fowt.coupling.components import build_simulation, case_turbine
    from fowt.coupling.external import ExternalFlow
    from fowt.coupling.fllc import LoopCorrection

    fcase = external_case(spec, load_case(case / "case.yaml"))
    # the filtered lifting-line correction runs on the fowt side (the fvOption only spreads the forces), and the
    # line kernel of the built-in LES: eps_axis = span_eps x the finest cell along the blades
    flow = ExternalFlow(None, dt=spec.dt, eps_min=spec.kernel_eps,
                        fllc=LoopCorrection(case_turbine(fcase), fcase.aero.n_points),
                        span_width=LESSettings().span_eps * spec.finest_cell)
    flow.rho = float(fcase.aero.rho_air)
    sim = build_simulation(fcase, flow=flow)
    pose = sim.platform.pose() if sim.platform is not None else np.zeros(6)
    kin = sim.rotor.kinematics(pose, np.zeros(6), sim.azimuth, sim.rotor_speed, sim.pitch, sim.deform)
    flow.aux_points = np.asarray(kin.monitor, dtype=float)[None, :]   # the loop's inflow monitor
    return flow, sim


def _set_up(case: Path, transport: str | None, n_procs: int, n_steps: int | None, timeout: float | None, *,
            restart: bool, out_dir, progress: bool, address: str | None, overwrite: bool) -> _CoupledRun:
    """Everything before OpenFOAM starts: the spec, the output directory, the simulation, the start point and
    the OpenFOAM case prepared for it."""
    from fowt.coupling.checkpoint import read_checkpoint

    spec, transport, timeout = _read_spec(case, transport, n_procs, n_steps, timeout)
    out = Path(out_dir) if out_dir else case / "fowt_out"
    _claim_output(out, restart, overwrite)
    run = _CoupledRun(case=case, spec=spec, out=out, transport=transport, n_procs=n_procs, timeout=timeout,
                      restart=restart, progress=progress, address=address, env=foam_env(adapter_info()))
    run.flow, run.sim = _coupled_simulation(case, spec)
    if restart:
        if not run.ckpt_path.exists():
            raise InputError("--restart", str(run.ckpt_path), "a checkpoint written by an earlier fowt couple")
        states, _ = read_checkpoint(run.ckpt_path)
        run.t0, run.k0 = float(np.ravel(states["flow"]["time"])[0]), int(np.ravel(states["flow"]["step"])[0])
    if run.k0 >= run.total:
        raise InputError("--steps", run.total, f"more than the {run.k0} steps already done")
    prepare_case(case, spec, n_procs, run.t0, run.total - run.k0, run.env)
    return run


def _launch(run: _CoupledRun) -> None:
    """The transport opened and the solver started in its own process group (its pid in ``cfd.pid``)."""
    from fowt.coupling import exchange as ex

    env = run.env
    xdir = run.case / "fowt_exchange"
    env.update(FOWT_EXCHANGE_TRANSPORT=run.transport, FOWT_EXCHANGE_TIMEOUT=str(run.timeout))
    if run.transport == "file":
        run.channel = ex.FileTransport(xdir, "fowt", timeout=run.timeout, clean=True)
        env["FOWT_EXCHANGE_DIR"] = str(xdir)
    else:
        run.server = ex.SocketServer(run.address or "tcp:127.0.0.1:0", timeout=run.timeout)
        run.token = ex.new_token()
        env.update(FOWT_EXCHANGE_ADDRESS=run.server.address, FOWT_EXCHANGE_TOKEN=run.token)
    cmd = _solver_command(run.spec.solver, run.case, run.n_procs, env)
    run.log = open(run.log_path, "ab" if run.restart else "wb")
    run.proc = subprocess.Popen(cmd, env=env, stdout=run.log, stderr=subprocess.STDOUT, start_new_session=True)
    (run.out / "cfd.pid").write_text(f"{run.proc.pid}\n")


def _exchange(run: _CoupledRun) -> tuple[str, str, bool]:
    """The coupled loop against the running solver, then both sides stopped and the exchange log written;
    (status, message, interrupted)."""
    from fowt.coupling import exchange as ex
    from fowt.coupling.loop import run_simulation
    from fowt.errors import FowtError

    spec, flow, proc = run.spec, run.flow, run.proc
    status, message = "ok", ""
    interrupted = False
    try:
        if run.server is not None:
            run.channel = run.server.accept(run.token, peer_alive=run.alive)
        run.channel.peer_alive = run.alive
        flow.transport = run.channel
        run_simulation(run.sim, run.out / "run.h5", checkpoint=run.ckpt_path, duration=run.total * spec.dt,
                       restart=run.restart, progress=run.progress, guard_every=spec.write_interval)
        try:
            rc = proc.wait(run.timeout)
        except subprocess.TimeoutExpired:
            raise ex.ExchangeTimeout(f"{spec.solver} did not finish within {run.timeout:g} s after the last step")
        if rc != 0:
            raise ex.PeerDied(f"{spec.solver} exited with status {rc} after the last step (see {run.log_path})")
    except FowtError as exc:   # exchange faults, divergence: the loop already wrote its last good checkpoint
        status, message = "fault", str(exc)
    except KeyboardInterrupt:
        status, message, interrupted = "interrupted", "interrupted by the user", True
        if run.alive() and flow.transport is not None:
            try:
                flow.stop()          # OpenFOAM writes the fields of fowt's checkpoint time and ends
                proc.wait(min(run.timeout, 60))
            except Exception:  # noqa: BLE001 - best effort on the way out
                pass
    finally:
        stop_process(proc)
        run.log.close()
        flow.close()
        if run.server is not None:
            run.server.close()
        _write_exchange_log(run.out / "exchange.h5", flow, {"solver": spec.solver, "n_procs": run.n_procs,
                                                            "transport": run.transport, "status": status,
                                                            "message": message, "first_step": run.k0,
                                                            "protocol_version": ex.PROTOCOL_VERSION})
    return status, message, interrupted


def _summary(run: _CoupledRun, status: str, message: str) -> dict:
    """What the run did and where it left its files (a fault: with the last consistent checkpoint)."""
    from fowt.coupling.checkpoint import read_checkpoint

    ckpt_path = run.ckpt_path
    ck_step = None
    if ckpt_path.exists():
        ck_step = int(np.ravel(read_checkpoint(ckpt_path)[0]["flow"]["step"])[0])
    if status == "fault" and ck_step is not None:
        message += f"; last consistent checkpoint: step {ck_step} (t = {ck_step * run.spec.dt:g} s)"
    return {"status": status, "message": message, "steps_done": len(run.flow.record["time"]), "first_step": run.k0,
            "checkpoint": str(ckpt_path) if ckpt_path.exists() else None, "checkpoint_step": ck_step,
            "output": str(run.out / "run.h5"), "exchange_log": str(run.out / "exchange.h5"),
            "log": str(run.log_path), "returncode": run.proc.returncode}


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


def _write_exchange_log(path: Path, flow, attrs: dict) -> None:
    """What crossed the boundary each step (velocity points and velocities, force points, forces, eps) and
    the CFD's META (applied force integral of the previous step, timings)."""
    from fowt.coupling.exchange import META_FIELDS

    rec = flow.record
    if not rec["time"]:
        return
    meta = {k: np.array([m[k] for m in flow.meta[: len(rec["time"])]]) for k in META_FIELDS}
    _write_h5_atomic(path, {"steps": {k: np.asarray(v) for k, v in rec.items()}, "cfd": meta}, attrs)
