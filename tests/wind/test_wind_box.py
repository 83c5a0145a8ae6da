"""Wind boxes: TurbSim .bts through openfast-io, Mann binaries, Taylor-convected trilinear sampling, the
points-inside check."""

import numpy as np
import pytest

from fowt.errors import InputError
from fowt.wind.box import WindBox, check_points_inside, read_bts, read_mann, write_bts

openfast_io = pytest.importorskip("openfast_io.turbsim_file")


def _field(nt=40, ny=9, nz=11, seed=0):
    rng = np.random.default_rng(seed)
    u = rng.normal(0.0, 1.0, (nt, ny, nz, 3))
    u[..., 0] += 11.4
    return u


def test_bts_written_by_openfast_io_round_trips_within_its_int16_quantisation(tmp_path):
    u = _field()
    ts = openfast_io.TurbSimFile()
    ts["u"] = np.moveaxis(u, -1, 0)
    ts["t"] = 0.1 * np.arange(u.shape[0])
    ts["y"] = 10.0 * (np.arange(u.shape[1]) - 4)
    ts["z"] = 20.0 + 10.0 * np.arange(u.shape[2])
    ts["zRef"], ts["uRef"] = 90.0, 11.4
    # a tower line below the grid, as TurbSim writes it (first point at the grid bottom)
    ts["uTwr"] = np.stack([np.full((u.shape[0], 3), 7.0 + c) for c in range(3)])
    ts["uTwr"][:, :, 0] = ts["u"][:, :, 4, 0]
    ts.write(str(tmp_path / "box.bts"))
    box = read_bts(tmp_path / "box.bts")
    assert box.dt == pytest.approx(0.1) and box.mean_speed == pytest.approx(11.4)
    assert box.reference_height == pytest.approx(90.0)
    # the tower line became two levels below the bottom (z 0 and 10 m), uniform in y
    np.testing.assert_allclose(box.z, np.arange(13) * 10.0, atol=1e-4)
    # int16 step of each component over the grid and the tower line (the writer truncates: one step at most)
    lo = np.minimum(u.min(axis=(0, 1, 2)), ts["uTwr"].min(axis=(1, 2)))
    hi = np.maximum(u.max(axis=(0, 1, 2)), ts["uTwr"].max(axis=(1, 2)))
    q = (hi - lo) / 65535.0
    for c in range(3):
        np.testing.assert_allclose(box.u[:, :, 2:, c], u[..., c], atol=q[c] * 1.01 + 1e-5)
        np.testing.assert_allclose(box.u[:, :, :2, c], 7.0 + c, atol=0.01)
    # and fowt's writer round-trips through the same reader
    write_bts(box, tmp_path / "again.bts")
    again = read_bts(tmp_path / "again.bts")
    np.testing.assert_allclose(again.u, box.u, atol=float(q.max()) * 2.1)
    np.testing.assert_allclose(again.z, box.z, atol=1e-4)


def test_box_velocity_is_taylor_convected_trilinear_as_scipy_interpolates_it():
    from scipy.interpolate import RegularGridInterpolator

    u = _field(nt=30, ny=6, nz=7, seed=3)
    y, z = 12.0 * (np.arange(6) - 2.5), 30.0 + 8.0 * np.arange(7)
    box = WindBox(u, y, z, 0.2, 10.0, 54.0)
    direction = np.deg2rad(20.0)
    rng = np.random.default_rng(1)
    pts = np.column_stack([rng.uniform(-30, 30, 50), rng.uniform(-25, 25, 50), rng.uniform(31, 77, 50)])
    t = 4.37
    # by hand: box coordinates, tau = t - x_b / U wrapped into the period, a periodic time axis
    c, s = np.cos(direction), np.sin(direction)
    xb, yb = pts[:, 0] * c + pts[:, 1] * s, -pts[:, 0] * s + pts[:, 1] * c
    tau = np.mod(t - xb / 10.0, box.duration)
    up = np.concatenate([u, u[:1]], axis=0)
    interp = RegularGridInterpolator((0.2 * np.arange(31), y, z), up)
    ub = interp(np.column_stack([tau, yb, pts[:, 2]]))
    expect = np.column_stack([ub[:, 0] * c - ub[:, 1] * s, ub[:, 0] * s + ub[:, 1] * c, ub[:, 2]])
    np.testing.assert_allclose(box.velocity(pts, t, direction), expect, rtol=0, atol=1e-12)
    # the compiled kernel the engineering model samples with gives the same
    from fowt.alm import _kernel as K

    if K.AVAILABLE:
        wind = np.zeros(K.W_SIZE)
        wind[:6] = [10.0, 54.0, 0.0, c, s, 0.0]
        wind[K.W_TURB] = 1.0
        wind[K.W_U:K.W_DT + 1] = box.params()
        got = np.array([K.box_velocity(box.u, wind, t, *p) for p in pts])
        np.testing.assert_allclose(got, expect, rtol=0, atol=1e-12)
        np.testing.assert_allclose(box.velocity(pts, t, direction, compiled=True), expect, rtol=0, atol=1e-12)


def test_points_outside_the_box_are_named_with_the_distance():
    box = WindBox(_field(nt=4, ny=5, nz=5), 10.0 * (np.arange(5) - 2), 70.0 + 10.0 * np.arange(5), 0.5, 11.0, 90.0,
                  source="b.bts")
    check_points_inside(box, {"hub": np.array([[5.0, 0.0, 90.0]])})
    with pytest.raises(InputError, match=r"tower point at \(y 0.00, z 40.00\) m lies 30.00 m below the box bottom"):
        check_points_inside(box, {"hub": np.array([[0.0, 0.0, 90.0]]),
                                  "tower point": np.array([[0.0, 0.0, 80.0], [0.0, 0.0, 40.0]])})
    with pytest.raises(InputError, match="blade tip .* 3.00 m right of the highest y"):
        check_points_inside(box, {"blade tip": np.array([[0.0, 23.0, 90.0]])})


def test_mann_box_written_by_hipersim_reads_back_with_the_mean_wind_added(tmp_path):
    hipersim = pytest.importorskip("hipersim")
    m = hipersim.MannTurbulenceField.generate(alphaepsilon=0.1, L=33.6, Gamma=3.9, Nxyz=(64, 8, 8),
                                              dxyz=(2.0, 4.0, 4.0), seed=5, HighFreqComp=0)
    m.to_hawc2(folder=str(tmp_path))
    u_file = next(tmp_path.glob("*u.turb"))
    box = read_mann(u_file, mean_speed=10.0, reference_height=90.0, shear_exponent=0.0)   # grid from the name
    assert box.u.shape == (64, 8, 8, 3) and box.dt == pytest.approx(0.2)
    np.testing.assert_allclose(box.u[..., 0] - 10.0, m.uvw[0], atol=1e-5)
    np.testing.assert_allclose(box.u[..., 2], m.uvw[2], atol=1e-6)
    np.testing.assert_allclose(box.z, 90.0 + 4.0 * (np.arange(8) - 3.5))
    with pytest.raises(InputError, match="float32 values"):
        read_mann(u_file, n=(64, 8, 9), d=(2.0, 4.0, 4.0), mean_speed=10.0, reference_height=90.0)
