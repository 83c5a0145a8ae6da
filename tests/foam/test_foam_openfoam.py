"""Coupled runs on real OpenFOAM (Debian's v1912 + fowt's adapter): serial and MPI, file and socket, faults,
restart, and the VOF case. Skipped when OpenFOAM or the adapter is not installed
(`.ci/setup.d/openfoam.sh` / `fowt foam build-adapter`)."""

from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from fowt.cases.foam import FoamCaseSpec, write_foam_case
from fowt.coupling.openfoam import openfoam_adapter

pytestmark = [pytest.mark.openfoam, pytest.mark.slow]

SRC = str(Path(__file__).resolve().parents[2] / "src")


INFO, WHY = openfoam_adapter()
if INFO is None:
    pytest.skip(f"OpenFOAM or the fowt adapter is not installed ({WHY})", allow_module_level=True)

# two ranks split at y = 0, through the rotor: blade points and their kernels straddle the ranks
SPEC = FoamCaseSpec(scale=0.5, cell_size=24.0, rotor_refinement=1, dt=0.1, n_steps=20, write_interval=10,
                    timeout=30.0, decomposition_n=(1, 2, 1))


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = SRC + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    return env


@pytest.fixture(scope="module")
def meshed(tmp_path_factory):
    from fowt.coupling.openfoam import run_mesh

    root = write_foam_case(SPEC, tmp_path_factory.mktemp("foam") / "base")
    assert run_mesh(root) == "Mesh OK"
    return root


def _copy(meshed, tmp_path, name="case"):
    dst = tmp_path / name
    shutil.copytree(meshed, dst, ignore=shutil.ignore_patterns("processor*", "fowt_out", "fowt_exchange"))
    return dst


def _series(case):
    """exchange.h5 (what crossed the boundary each step) and the loop's run.h5 channels."""
    import h5py

    with h5py.File(case / "fowt_out/exchange.h5", "r") as h5:
        s = {f"{g}/{k}": np.asarray(h5[g][k]) for g in ("steps", "cfd") for k in h5[g]}
        attrs = dict(h5.attrs)
    run = case / "fowt_out/run.h5"
    if run.exists():
        with h5py.File(run, "r") as h5:
            for k in ("rotor_thrust_N", "rotor_power_W", "time_s", "inflow_u_mps"):
                s[f"run/{k}"] = np.asarray(h5[k])
    return s, attrs


def _logged_integrals(case, solver="pimpleFoam"):
    pat = re.compile(r"fowtActuatorSource: step (\d+) time \S+ integral \(([^)]*)\) pointsum \(([^)]*)\)")
    out = {}
    for m in pat.finditer((case / f"log.{solver}").read_text()):
        out[int(m.group(1))] = (np.array(m.group(2).split(), float), np.array(m.group(3).split(), float))
    return out


def _probe_u(case):
    """(n_times, n_probes, 3) velocity history of the probes function object."""
    rows = [ln.split(None, 1) for ln in (case / "postProcessing/probes/0/U").read_text().splitlines()
            if ln.strip() and not ln.startswith("#")]
    vals = [np.array(r[1].replace("(", " ").replace(")", " ").split(), float).reshape(-1, 3) for r in rows]
    return np.array(vals)


def _couple(case, *args, timeout=240, env=None):
    return subprocess.run([sys.executable, "-m", "fowt", "couple", str(case), "--json", *args],
                          env=env or _env(), capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def runs(meshed, tmp_path_factory):
    """The four coupled runs of the done-when list: serial/parallel x file/socket."""
    from fowt.coupling.openfoam import run_coupled

    out = {}
    base = tmp_path_factory.mktemp("runs")
    for np_, transport in ((1, "file"), (1, "socket"), (2, "file"), (2, "socket")):
        case = _copy(meshed, base, f"np{np_}_{transport}")
        summary = run_coupled(case, transport=transport, n_procs=np_, progress=False)
        assert summary["status"] == "ok", summary
        out[(np_, transport)] = (case, summary, *_series(case))
    return out


def test_forces_arrive_and_the_logged_integral_equals_the_point_forces(runs):
    for (np_, transport), (case, summary, s, _) in runs.items():
        sent = s["steps/forces"].sum(axis=1)                         # (K, 3) sum of the point forces sent
        logged = _logged_integrals(case)
        assert sorted(logged) == list(range(SPEC.n_steps)), (np_, transport)
        for k, (integral, pointsum) in logged.items():
            np.testing.assert_allclose(pointsum, sent[k], rtol=1e-9, atol=1e-6)
            assert np.linalg.norm(integral - sent[k]) <= 1e-3 * np.linalg.norm(sent[k]), (np_, transport, k)
        # and the same integral came back to fowt one step later in the VELOCITY frame
        back = np.column_stack([s[f"cfd/integral_{c}"] for c in "xyz"])
        np.testing.assert_allclose(back[1:], sent[:-1], rtol=1e-3, atol=1.0)
        assert np.linalg.norm(sent[0]) > 1e5                         # a real rotor load (hundreds of kN)


def test_velocities_come_back_every_step_and_decelerate_at_the_rotor(runs):
    for key, (case, summary, s, attrs) in runs.items():
        u = s["steps/velocity"]
        assert u.shape[0] == SPEC.n_steps and u.shape[2] == 3 and np.all(np.isfinite(u)), key
        np.testing.assert_allclose(u[0, :, 0], SPEC.wind_speed, atol=1e-6)   # initial uniform field
        np.testing.assert_allclose(s["cfd/time"], np.arange(SPEC.n_steps) * SPEC.dt, atol=1e-9)
        ux = u[:, :90, 0].mean(axis=1)                               # the 3 x 30 blade points
        # induction builds up over the run; the lifting-line correction (fowt side, relaxed 0.3 per step) ramps
        # in over the first steps and may lift the mean by a few cm/s for a step or two
        assert np.all(np.diff(ux[1:]) < 0.03) and ux[-1] < ux[1] - 0.3, key
        assert ux[-1] < SPEC.wind_speed - 0.2, key
        assert attrs["status"] == "ok" and attrs["n_procs"] == key[0]
        assert len(s["run/rotor_thrust_N"]) == SPEC.n_steps         # the loop's standard output


def test_wake_deficit_behind_the_rotor(runs):
    case = runs[(1, "file")][0]
    u = _probe_u(case)[:, :, 0]     # probes: monitor (upstream), 0.5 D and 1 D downstream, outside the wake
    half_d, outside = u[:, 1], u[:, 3]
    assert half_d[-1] < SPEC.wind_speed - 0.2                # deficit behind the rotor ...
    assert np.all(np.diff(half_d) < 0)                       # ... growing as the wake develops
    assert outside[-1] > SPEC.wind_speed                     # flow speeds up around the wake (continuity)
    assert half_d[-1] < outside[-1] - 0.3


def test_serial_and_parallel_agree_within_solver_tolerance(runs):
    for transport in ("file", "socket"):
        s1, s2 = runs[(1, transport)][2], runs[(2, transport)][2]
        np.testing.assert_allclose(s2["steps/velocity"], s1["steps/velocity"], atol=1e-4)
        np.testing.assert_allclose(s2["run/rotor_thrust_N"], s1["run/rotor_thrust_N"], rtol=1e-5)
    # and the transports do not change the physics
    np.testing.assert_array_equal(runs[(1, "file")][2]["steps/velocity"], runs[(1, "socket")][2]["steps/velocity"])


def _wait_for_step(case, step, proc, timeout=120.0):
    deadline = time.monotonic() + timeout
    log = case / "log.pimpleFoam"
    while time.monotonic() < deadline:
        if log.exists() and f"fowtActuatorSource: step {step} " in log.read_text(errors="replace"):
            return
        if proc.poll() is not None:
            raise AssertionError(f"fowt couple ended early: {proc.communicate()}")
        time.sleep(0.05)
    raise AssertionError(f"step {step} not reached")


def _fault_run(meshed, tmp_path, action, transport="file", extra_env=None, timeout_s=4):
    case = _copy(meshed, tmp_path)
    env = _env()
    env.update(extra_env or {})
    proc = subprocess.Popen([sys.executable, "-m", "fowt", "couple", str(case), "--json", "--transport", transport,
                             "--timeout", str(timeout_s)], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        if action is not None:
            _wait_for_step(case, 12, proc)
            cfd = int((case / "fowt_out/cfd.pid").read_text())
            action(cfd)
        out, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    return case, proc.returncode, out, err


def _checkpoint_step(case):
    from fowt.coupling.checkpoint import read_checkpoint

    states, _ = read_checkpoint(case / "fowt_out/checkpoint.h5")
    return int(np.ravel(states["flow"]["step"])[0])


def _assert_clean_fault(case, rc, err, pattern):
    assert rc == 3, err
    assert re.search(pattern, err), err
    assert "checkpoint" in err
    assert _checkpoint_step(case) in (0, 10)
    assert (case / "fowt_out/exchange.h5").exists()
    pid = int((case / "fowt_out/cfd.pid").read_text())
    with pytest.raises(ProcessLookupError):     # OpenFOAM is gone, nothing left hanging
        os.kill(pid, 0)


def test_fault_openfoam_killed_then_restart_continues(meshed, tmp_path, runs):
    case, rc, out, err = _fault_run(meshed, tmp_path, lambda pid: os.kill(pid, signal.SIGKILL))
    _assert_clean_fault(case, rc, err, r"CFD process ended|exited with status")
    assert _checkpoint_step(case) == 10
    # restart: OpenFOAM from its time directory 1 (step 10), fowt from the checkpoint, 10 more steps
    r = _couple(case, "--restart")
    assert r.returncode == 0, r.stderr
    s, attrs = _series(case)
    assert attrs["first_step"] == 10
    ref = runs[(1, "file")][2]
    np.testing.assert_allclose(s["steps/velocity"], ref["steps/velocity"][10:], atol=1e-6)
    np.testing.assert_allclose(s["run/rotor_thrust_N"], ref["run/rotor_thrust_N"], rtol=1e-7)  # whole record


def test_fault_openfoam_stalls_past_the_timeout(meshed, tmp_path):
    t0 = time.monotonic()
    case, rc, out, err = _fault_run(meshed, tmp_path, lambda pid: os.kill(pid, signal.SIGSTOP),
                                    transport="socket", timeout_s=3)
    _assert_clean_fault(case, rc, err, r"within 3 s")
    assert time.monotonic() - t0 < 100


@pytest.mark.parametrize("fault,pattern", [("corrupt", r"checksum mismatch"),
                                           ("wrongstep", r"frame for step 13, expected step 12")])
@pytest.mark.parametrize("transport", ["file", "socket"])
def test_fault_corrupt_and_wrong_step_frames(meshed, tmp_path, fault, pattern, transport):
    case, rc, out, err = _fault_run(meshed, tmp_path, None, transport=transport,
                                    extra_env={"FOWT_EXCHANGE_FAULT": f"{fault}:12"})
    _assert_clean_fault(case, rc, err, pattern)


def test_vof_case_passes_checkmesh_and_runs_interfoam_with_waves(tmp_path):
    from fowt.coupling.openfoam import run_coupled, run_mesh

    spec = SPEC.with_(variant="vof", surface_refinement=1, n_steps=5, wave_height=2.0, wave_period=8.0,
                      wave_ramp=0.25)
    case = write_foam_case(spec, tmp_path / "vof")
    assert run_mesh(case) == "Mesh OK"
    summary = run_coupled(case, transport="socket", progress=False)
    assert summary["status"] == "ok", summary
    log = (case / "log.interFoam").read_text()
    assert "StokesII" in log and "End" in log
    logged = _logged_integrals(case, "interFoam")
    s, _ = _series(case)
    sent = s["steps/forces"].sum(axis=1)
    for k, (integral, _) in logged.items():
        assert np.linalg.norm(integral - sent[k]) <= 1e-3 * np.linalg.norm(sent[k])
    # the inlet's free surface follows the ramped StokesII elevation at every step:
    # eta(t) = min(t / rampTime, 1) [H/2 cos(phi) + k H^2/4 (3 - s^2)/(4 s^3) cos(2 phi)], phi = k x - w t + 3pi/2
    # (s = tanh(k h), x the inlet, h the still-water depth), measured as integral(alpha dA) / width + z_bottom
    lo, hi = spec.domain
    h, H, T = -lo[2], spec.wave_height, spec.wave_period
    w, L = 2 * np.pi / T, 9.81 * T ** 2 / (2 * np.pi)
    for _ in range(200):                                      # linear dispersion L = g T^2/(2 pi) tanh(2 pi h/L)
        L = 9.81 * T ** 2 / (2 * np.pi) * np.tanh(2 * np.pi * h / L)
    k, sig = 2 * np.pi / L, np.tanh(2 * np.pi * h / L)
    rows = np.loadtxt(case / "postProcessing/inletWaterColumn/0/surfaceFieldValue.dat", comments="#", ndmin=2)
    t, column = rows[:, 0], rows[:, -1]
    assert len(t) == spec.n_steps
    phi = k * lo[0] - w * t + 1.5 * np.pi
    eta = np.minimum(t / spec.wave_ramp, 1.0) * (
        0.5 * H * np.cos(phi) + k * H ** 2 / 4 * (3 - sig ** 2) / (4 * sig ** 3) * np.cos(2 * phi))
    measured = column / (hi[1] - lo[1]) + lo[2]
    assert np.ptp(eta) > 0.1 * H                              # the wave moves the surface (0.3 m here)
    np.testing.assert_allclose(measured, eta, atol=2e-3 * H)   # 4 mm on a 2 m wave
    # inside, the water starts still at z = 0: the alpha probes above the crest are dry
    alpha = np.loadtxt(case / "postProcessing/probes/0/alpha.water", comments="#", ndmin=2)
    assert np.all(alpha[:, 1:] < 1e-6)


def test_ctrl_c_stops_both_sides_cleanly(meshed, tmp_path):
    case = _copy(meshed, tmp_path)
    proc = subprocess.Popen([sys.executable, "-m", "fowt", "couple", str(case), "--json", "--steps", "200"],
                            env=_env(), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        _wait_for_step(case, 5, proc)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 130, err
    log = (case / "log.pimpleFoam").read_text()
    assert "STOP from fowt" in log and "\nEnd" in log          # OpenFOAM wrote its fields and ended
    step = _checkpoint_step(case)                                # ... at the time of fowt's checkpoint
    assert step > 5 and any(abs(float(p.name) - step * SPEC.dt) < 1e-9 for p in case.iterdir()
                            if p.name[0].isdigit() and p.name != "0.orig")
    pid = int((case / "fowt_out/cfd.pid").read_text())
    with pytest.raises(ProcessLookupError):
        os.kill(pid, 0)


@pytest.mark.parametrize("fault,pattern", [("corrupt", "payload checksum mismatch"),
                                           ("wrongstep", "frame for step 1, expected step 0"),
                                           ("badsize", "must carry")])
def test_adapter_refuses_bad_frames_from_fowt(meshed, tmp_path, fault, pattern):
    """The C++ side's checks: fowt's side is played by hand here, sending one bad FORCES frame."""
    from fowt.coupling.openfoam import foam_env, prepare_case, stop_process
    from fowt.coupling import exchange as ex

    case = _copy(meshed, tmp_path)
    env = foam_env(INFO)
    prepare_case(case, SPEC, 1, 0.0, 5, env)
    xdir = case / "fowt_exchange"
    tr = ex.FileTransport(xdir, "fowt", timeout=20, clean=True)
    env.update(FOWT_EXCHANGE_TRANSPORT="file", FOWT_EXCHANGE_DIR=str(xdir), FOWT_EXCHANGE_TIMEOUT="20")
    log = open(case / "log.pimpleFoam", "wb")
    proc = subprocess.Popen(["pimpleFoam", "-case", str(case)], env=env, stdout=log, stderr=subprocess.STDOUT,
                            start_new_session=True)
    try:
        tr.peer_alive = lambda: proc.poll() is None
        pts = np.array([[0.0, 0.0, 90.0 + r] for r in (10.0, 30.0, 50.0)])
        tr.send_init(0, 0.0, SPEC.dt, pts)
        tr.recv_velocity(0, 3)
        payload = ex._f8(np.array([0.0, SPEC.dt]), pts, np.ones((3, 3)), np.full(3, 24.0), pts)
        step, n_aux = (1, 3) if fault == "wrongstep" else (0, 3)
        if fault == "badsize":
            n_aux = 4
        frame = bytearray(ex.pack_frame(ex.Kind.FORCES, step, tr.session, 3, n_aux, payload))
        if fault == "corrupt":
            frame[ex.HEADER_SIZE + 20] ^= 0xFF
        tmp = xdir / "bad.tmp"
        tmp.write_bytes(bytes(frame))
        os.replace(tmp, xdir / ex.FILE_TO_CFD)                 # atomically, as a real writer would
        rc = proc.wait(60)
    finally:
        stop_process(proc)
        log.close()
    assert rc != 0
    text = (case / "log.pimpleFoam").read_text()
    assert "fowt exchange failed" in text and pattern in text, text[-1500:]


@pytest.mark.parametrize("home", ["adapter", "debian"])
def test_allrun_pre_runs_on_its_own_without_an_openfoam_environment(tmp_path, home):
    """``./Allrun.pre`` from a bare environment (no WM_PROJECT_DIR): it sources fowt's adapter env.sh, or
    Debian's bashrc when there is none, and blockMesh finds etc/controlDict (the mesh has the spec's cells)."""
    spec = FoamCaseSpec(scale=0.5, cell_size=24.0, rotor_refinement=0)
    case = write_foam_case(spec, tmp_path / "c")
    env = {"PATH": "/usr/bin:/bin", "FOWT_NP": "1",
           "HOME": os.environ.get("HOME", "/root") if home == "adapter" else str(tmp_path / "nohome")}
    if home == "debian" and not Path("/usr/share/openfoam/etc/bashrc").exists():
        pytest.skip("no Debian OpenFOAM bashrc")
    r = subprocess.run([str(case / "Allrun.pre")], env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    owner = (case / "constant/polyMesh/owner").read_bytes()
    assert f"nCells:{int(np.prod(spec.cells))}".encode() in owner.replace(b" ", b"")
    assert "Mesh OK." in (case / "log.checkMesh.0").read_text()
