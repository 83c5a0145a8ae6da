"""Exchange protocol v2 (v1 plus each force point's line axis and eps_axis, issue 17) and the ExternalFlow flow
model, against the pure-Python CFD peer (no OpenFOAM)."""

from __future__ import annotations

import struct
import subprocess
import sys
import threading
import time
import zlib

import numpy as np
import pytest

from fowt.alm import TipLoss
from fowt.coupling import exchange as ex
from fowt.coupling.external import ExternalFlow
from fowt.coupling.flowmodel import FlowModel


def shear_flow(points: np.ndarray, t: float) -> np.ndarray:
    """Analytic test field: power-law-like linear shear plus a time-dependent cross flow."""
    u = np.zeros_like(points)
    u[:, 0] = 8.0 + 0.02 * points[:, 2]
    u[:, 1] = 0.5 * np.sin(t)
    u[:, 2] = 0.01 * points[:, 0]
    return u


def blade_points(t: float, n: int = 17, omega: float = 1.267, shift=(0.0, 0.0, 0.0)) -> np.ndarray:
    r = np.linspace(2.0, 63.0, n)
    ang = omega * t
    return np.column_stack([np.full(n, shift[0]), r * np.cos(ang) + shift[1], 90.0 + r * np.sin(ang) + shift[2]])


def run_peer(transport_factory, n_steps, results, velocity_of=shear_flow, hook=None):
    try:
        tr = transport_factory()
        peer = ex.CfdPeer(tr, velocity_of)
        results["done"] = peer.run(n_steps, hook)
        results["received"] = peer.received
    except Exception as exc:  # surfaced by the test
        results["error"] = exc


def drive(flow: ExternalFlow, n_steps: int, pts_of=blade_points, exact_next=False):
    """fowt side of a coupled run: sample, compute a drag-like force, spread, advance."""
    out = []
    for k in range(n_steps):
        t = flow.time
        pts = pts_of(t)
        u = flow.sample(pts)
        forces = -0.5 * 1.225 * np.abs(u) * u  # any function of u; what matters is that it arrives intact
        flow.spread(pts, forces, np.full(len(pts), 4.0))
        if exact_next:
            flow.set_next_points(pts_of(t + flow.dt))
        flow.advance(flow.dt)
        out.append((t, pts, u, forces))
    return out


def test_header_layout_is_the_documented_56_bytes():
    payload = np.arange(6, dtype="<f8").tobytes()
    raw = ex.pack_frame(ex.Kind.VELOCITY, 7, 0xABC, 1, 0, payload)
    assert ex.HEADER_SIZE == 56 and len(raw) == 56 + len(payload)
    assert raw[:8] == b"FOWTXCHG"
    version, kind, step, session, n, naux, nbytes, pcrc, hcrc = struct.unpack("<IIqQIIQII", raw[8:56])
    assert (version, kind, step, session, n, naux, nbytes) == (2, 3, 7, 0xABC, 1, 0, 48)
    assert pcrc == zlib.crc32(payload) and hcrc == zlib.crc32(raw[:52])


@pytest.mark.parametrize("kind", ["file", "tcp", "unix"])
def test_coupled_steps_deliver_velocities_and_forces(tmp_path, kind):
    n_steps, dt = 25, 0.05
    results: dict = {}
    if kind == "file":
        fowt_tr = ex.FileTransport(tmp_path / "xchg", "fowt", timeout=10, clean=True)
        factory = lambda: ex.FileTransport(tmp_path / "xchg", "cfd", timeout=10)  # noqa: E731
        server = None
    else:
        server = ex.SocketServer("tcp:127.0.0.1:0" if kind == "tcp" else f"unix:{tmp_path}/x.sock", timeout=10)
        token = ex.new_token()
        factory = lambda: ex.connect(server.address, token, timeout=10)  # noqa: E731
    th = threading.Thread(target=run_peer, args=(factory, n_steps, results), daemon=True)
    th.start()
    if server is not None:
        fowt_tr = server.accept(token)
    flow = ExternalFlow(fowt_tr, dt=dt, t0=0.0)
    assert isinstance(flow, FlowModel)
    log = drive(flow, n_steps, exact_next=(kind == "unix"))
    th.join(10)
    assert "error" not in results, results.get("error")
    assert results["done"] == n_steps
    got = results["received"]
    for k, ((t, pts, u, forces), rec) in enumerate(zip(log, got)):
        assert rec.step == k and rec.time == pytest.approx(t, abs=1e-12)
        np.testing.assert_array_equal(rec.forces, forces)         # bit-exact float64 transfer
        np.testing.assert_array_equal(rec.points, pts)
        if k == 0 or kind == "unix":                              # INIT points / exact next points
            np.testing.assert_allclose(u, shear_flow(pts, t), rtol=0, atol=1e-12)
        else:   # velocity sampled at the linearly extrapolated positions: documented lag, O((omega dt)^2 r)
            pred = 2 * log[k - 1][1] - (log[k - 2][1] if k >= 2 else log[k - 1][1])
            np.testing.assert_allclose(u, shear_flow(pred, t), atol=1e-12)
            assert np.max(np.linalg.norm(pred - pts, axis=1)) < 63 * (1.267 * dt) ** 2 * (1 if k >= 2 else 30)
    # the peer's META reports the previous step's applied force sum; fowt sees it one step later
    for k in range(1, n_steps):
        m = flow.meta[k]
        np.testing.assert_allclose([m["integral_x"], m["integral_y"], m["integral_z"]], flow.sent_force_sums[k - 1])
    flow.close()
    if server is not None:
        server.close()


def _pair(tmp_path, timeout=0.5):
    a = ex.FileTransport(tmp_path, "fowt", timeout=timeout, clean=True)
    b = ex.FileTransport(tmp_path, "cfd", timeout=timeout)
    return a, b


def test_file_reader_waits_for_expected_step_and_times_out(tmp_path):
    fowt_tr, cfd = _pair(tmp_path, timeout=0.3)
    fowt_tr.send_init(0, 0.0, 0.1, np.zeros((2, 3)))
    assert cfd.recv_init().points.shape == (2, 3)
    cfd.send_velocity(0, np.ones((2, 3)))
    assert fowt_tr.recv_velocity(0, 2).velocity[0, 0] == 1.0
    t0 = time.monotonic()
    with pytest.raises(ex.ExchangeTimeout, match="VELOCITY frame of step 1"):
        fowt_tr.recv_velocity(1, 2)          # the old step-0 frame is still there: stale, keep waiting
    assert 0.25 < time.monotonic() - t0 < 3.0
    # a delayed writer is picked up as soon as it lands
    threading.Timer(0.1, lambda: cfd.send_velocity(1, 2 * np.ones((2, 3)))).start()
    assert fowt_tr.recv_velocity(1, 2, timeout=5).velocity[1, 2] == 2.0


def test_file_refuses_wrong_step_size_version_session_and_corruption(tmp_path):
    fowt_tr, cfd = _pair(tmp_path)
    fowt_tr.send_init(0, 0.0, 0.1, np.zeros((3, 3)))
    cfd.recv_init()
    cfd.send_velocity(5, np.ones((3, 3)))
    with pytest.raises(ex.ProtocolMismatch, match="step 5, expected step 0"):
        fowt_tr.recv_velocity(0, 3)
    cfd.send_velocity(0, np.ones((4, 3)))
    with pytest.raises(ex.ProtocolMismatch, match="4 points, expected 3"):
        fowt_tr.recv_velocity(0, 3)
    raw = bytearray((tmp_path / ex.FILE_FROM_CFD).read_bytes())
    raw[70] ^= 0xFF                                  # flip a payload byte
    (tmp_path / ex.FILE_FROM_CFD).write_bytes(bytes(raw))
    with pytest.raises(ex.CorruptFrame, match="payload checksum"):
        fowt_tr.recv_velocity(0, 3)
    bad = ex.HEADER.pack(ex.MAGIC, 3, 3, 0, fowt_tr.session, 3, 0, 0, 0, 0)
    bad = bad[:-4] + struct.pack("<I", zlib.crc32(bad[:-4]))
    (tmp_path / ex.FILE_FROM_CFD).write_bytes(bad)
    with pytest.raises(ex.ProtocolMismatch, match="version 3"):
        fowt_tr.recv_velocity(0, 3)
    (tmp_path / ex.FILE_FROM_CFD).write_bytes(b"garbage" * 20)
    with pytest.raises(ex.CorruptFrame, match="bad magic"):
        fowt_tr.recv_velocity(0, 3)
    # a frame of another session (a stale file of an earlier run) is never taken for this run's
    other = ex.FileTransport(tmp_path / "other", "cfd")
    other.session = fowt_tr.session + 2
    other.send_velocity(0, np.ones((3, 3)))
    (tmp_path / ex.FILE_FROM_CFD).write_bytes((tmp_path / "other" / ex.FILE_FROM_CFD).read_bytes())
    with pytest.raises(ex.ExchangeTimeout):
        fowt_tr.recv_velocity(0, 3, timeout=0.2)


def test_file_reader_notices_a_dead_peer_before_the_timeout(tmp_path):
    fowt_tr = ex.FileTransport(tmp_path, "fowt", timeout=30, clean=True)
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    fowt_tr.peer_alive = lambda: proc.poll() is None
    t0 = time.monotonic()
    with pytest.raises(ex.PeerDied, match="CFD process ended"):
        fowt_tr.recv_velocity(0, 3)
    assert time.monotonic() - t0 < 5


def test_socket_handshake_refuses_a_wrong_token_and_bad_frames(tmp_path):
    server = ex.SocketServer("tcp:127.0.0.1:0", timeout=2)
    threading.Thread(target=lambda: ex.connect(server.address, "not-the-token", timeout=2), daemon=True).start()
    with pytest.raises(ex.ProtocolMismatch, match="token does not match"):
        server.accept("the-token")
    # corrupt length prefix, then wrong step and checksum errors on a good connection
    box: dict = {}

    def cfd_side():
        tr = ex.connect(server.address, "tok", timeout=2)
        box["tr"] = tr
        tr.recv_init()
        tr.send_velocity(3, np.zeros((2, 3)))                      # wrong step
    threading.Thread(target=cfd_side, daemon=True).start()
    tr = server.accept("tok")
    tr.send_init(0, 0.0, 0.1, np.zeros((2, 3)))
    with pytest.raises(ex.ProtocolMismatch, match="step 3, expected step 0"):
        tr.recv_velocity(0, 2)
    peer = box["tr"]
    frame = bytearray(ex.pack_frame(ex.Kind.VELOCITY, 1, tr.session, 2, 0, bytes(8 * (ex.META_LEN + 6))))
    frame[60] ^= 1
    peer.sock.sendall(ex.LENGTH_PREFIX.pack(len(frame)) + bytes(frame))
    with pytest.raises(ex.CorruptFrame, match="checksum"):
        tr.recv_velocity(1, 2)
    peer.sock.sendall(ex.LENGTH_PREFIX.pack(2 ** 40))              # absurd length: refused before allocating
    with pytest.raises(ex.CorruptFrame, match="frame length"):
        tr.recv_velocity(2, 2)
    tr.close()
    peer.close()
    server.close()


def test_socket_timeout_and_peer_close_do_not_hang():
    server = ex.SocketServer("tcp:127.0.0.1:0", timeout=0.5)
    box: dict = {}
    threading.Thread(target=lambda: box.setdefault("tr", ex.connect(server.address, "t", timeout=2)),
                     daemon=True).start()
    tr = server.accept("t")
    t0 = time.monotonic()
    with pytest.raises(ex.ExchangeTimeout, match="VELOCITY frame of step 0"):
        tr.recv_velocity(0, 4)
    box["tr"].close()
    with pytest.raises(ex.PeerDied, match="closed the connection"):
        tr.recv_velocity(0, 4, timeout=5)
    assert time.monotonic() - t0 < 5
    server.close()


def test_external_flow_state_restores_step_time_and_prediction(tmp_path):
    results: dict = {}
    fowt_tr = ex.FileTransport(tmp_path, "fowt", timeout=5, clean=True)
    th = threading.Thread(target=run_peer, args=(lambda: ex.FileTransport(tmp_path, "cfd", timeout=5), 4, results))
    th.start()
    flow = ExternalFlow(fowt_tr, dt=0.1)
    drive(flow, 4)
    th.join(5)
    st = flow.state()
    assert int(st["step"][0]) == 4 and st["time"][0] == pytest.approx(0.4)
    # restart: a new CFD run starting at step 4, a new flow model restored from the checkpoint
    results2: dict = {}
    fowt2 = ex.FileTransport(tmp_path / "r", "fowt", timeout=5, clean=True)
    th = threading.Thread(target=run_peer, args=(lambda: ex.FileTransport(tmp_path / "r", "cfd", timeout=5), 3,
                                                  results2))
    th.start()
    flow2 = ExternalFlow(fowt2, dt=1.0)
    flow2.load_state(st)
    drive(flow2, 3)
    th.join(5)
    assert [r.step for r in results2["received"]] == [4, 5, 6]
    assert results2["received"][0].time == pytest.approx(0.4)
    with pytest.raises(ex.InputError, match="deltaT"):   # the CFD's step is fixed; refuse another one
        flow2.advance(0.2)


def test_aux_group_and_kernel_widening(tmp_path):
    results: dict = {}
    th = threading.Thread(target=run_peer, args=(lambda: ex.FileTransport(tmp_path, "cfd", timeout=5), 3, results))
    th.start()
    monitor = np.array([[-10.0, 0.0, 90.0]])
    flow = ExternalFlow(ex.FileTransport(tmp_path, "fowt", timeout=5, clean=True), dt=0.1, aux_points=monitor,
                        eps_min=12.0)
    for k in range(3):
        pts = blade_points(flow.time)
        u = flow.sample(pts)
        np.testing.assert_allclose(flow.sample(monitor), shear_flow(monitor, flow.time), atol=1e-12)
        assert u.shape == pts.shape
        with pytest.raises(ex.InputError, match="point sets are fixed"):
            flow.sample(np.zeros((5, 3)))
        flow.spread(pts, np.ones_like(pts), np.full(len(pts), 2.0))
        flow.advance(0.1)
    th.join(5)
    got = results["received"]
    assert all(np.all(r.eps == 12.0) for r in got)           # widened to the grid, never narrowed
    assert all(len(r.next_points) == 17 + 1 for r in got)   # main + aux travel together


def test_loop_with_external_flow_runs_and_restarts_bit_for_bit(tmp_path):
    """The coupled loop (fowt.coupling.loop) driving ExternalFlow against the Python CFD peer (uniform wind):
    standard output rows, the inflow monitor served by the aux group, and a restart that reproduces the
    continuous run exactly."""
    import h5py

    from fowt.cases.foam import FoamCaseSpec, external_case
    from fowt.cases.presets import turbine
    from fowt.coupling.components import build_simulation
    from fowt.coupling.fllc import LoopCorrection
    from fowt.coupling.loop import run_simulation

    spec = FoamCaseSpec(dt=0.05, n_steps=8, write_interval=4)

    def uniform(points, t):
        u = np.zeros_like(points)
        u[:, 0] = 11.4
        return u

    def run(out, steps, restart=False):
        case = external_case(spec)
        # as fowt couple builds it: the lifting-line correction on the fowt side, the line kernel sent
        flow = ExternalFlow(None, dt=spec.dt, eps_min=spec.kernel_eps,
                            fllc=LoopCorrection(turbine(case.turbine), case.aero.n_points),
                            span_width=0.5 * spec.finest_cell)
        sim = build_simulation(case, flow=flow)
        kin = sim.rotor.kinematics(np.zeros(6), np.zeros(6), sim.azimuth, sim.rotor_speed, sim.pitch, sim.deform)
        flow.aux_points = kin.monitor[None, :]
        xdir = out / "x"
        flow.transport = ex.FileTransport(xdir, "fowt", timeout=10, clean=True)
        box: dict = {}
        th = threading.Thread(target=run_peer, args=(lambda: ex.FileTransport(xdir, "cfd", timeout=10), steps, box,
                                                     uniform), daemon=True)
        th.start()
        run_simulation(sim, out / "run.h5", checkpoint=out / "checkpoint.h5", duration=spec.n_steps * spec.dt,
                       restart=restart, progress=False, guard_every=spec.write_interval)
        th.join(10)
        assert "error" not in box, box.get("error")
        last.update(sim=sim, box=box)
        with h5py.File(out / "run.h5", "r") as h5:
            return {k: np.asarray(h5[k]) for k in ("rotor_thrust_N", "inflow_u_mps", "rotor_power_W")}

    last: dict = {}
    full = run(tmp_path / "full", 8)
    assert len(full["rotor_thrust_N"]) == 8
    # the correction ran (no tip factor on top of it) and the forces crossed with the line kernel: the blade
    # points along their pitch axes with eps_axis = dx/2, nacelle and tower points isotropic (eps_axis = eps)
    sim, got = last["sim"], last["box"]["received"]
    assert sim.rotor.line.tip_loss is TipLoss.NONE and np.abs(sim.flow.fllc.du).max() > 0.05
    nb = sim.rotor.n_blades * sim.rotor.n_points
    kin = sim.flow._obs.kinematics
    r = got[-1]
    np.testing.assert_allclose(r.axis[:nb], kin.axis[:nb], atol=1e-12)
    np.testing.assert_allclose(r.eps_axis[:nb], 0.5 * spec.finest_cell)
    np.testing.assert_array_equal(r.eps_axis[nb:], r.eps[nb:])
    assert np.all(r.eps_axis[:nb] < r.eps[:nb])
    np.testing.assert_allclose(full["inflow_u_mps"], 11.4)                 # the monitor, via the aux group
    assert np.all(full["rotor_thrust_N"] > 3e5)
    # run 4 steps, then restart to 8: identical to the continuous run
    part = tmp_path / "part"
    spec = spec.with_(n_steps=4)
    run(part, 4)
    spec = spec.with_(n_steps=8)
    resumed = run(part, 4, restart=True)
    for k in full:
        np.testing.assert_array_equal(resumed[k], full[k])
