"""fowt.geometry: the roll-pitch-yaw rotation (Fossen 2011 eq. 2.18) against the product of the three
elementary rotations, its compiled form (a fowt._jit.helper inside a kernel) against the Python one to the
bit, and the cross-product helpers against numpy's."""

import numpy as np
import pytest
from scipy.linalg import expm

from fowt import _jit
from fowt.geometry import cross, euler_rotation, euler_rotation_entries, rotation_matrix, skew

E = np.eye(3)


def _angles(n=50, seed=4):
    rng = np.random.default_rng(seed)
    return rng.uniform(-np.pi, np.pi, (n, 3)) * np.array([1.0, 0.5, 1.0])


def test_rotation_is_yaw_pitch_roll_composed_and_orthonormal():
    """R = Rz(yaw) Ry(pitch) Rx(roll), each elementary rotation expm(theta S(e_k)), to 1e-14; R^T R = I,
    det R = 1; a pure pitch turns the body x axis down (x_earth z-component -sin(pitch))."""
    for roll, pitch, yaw in _angles():
        ref = expm(yaw * skew(E[2])) @ expm(pitch * skew(E[1])) @ expm(roll * skew(E[0]))
        R = rotation_matrix(roll, pitch, yaw)
        np.testing.assert_allclose(R, ref, rtol=0, atol=1e-14)
        np.testing.assert_allclose(R.T @ R, E, rtol=0, atol=1e-14)
        assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-14)
    assert rotation_matrix(0.0, 0.3, 0.0)[2, 0] == -np.sin(0.3)


def test_entries_are_the_matrix_row_by_row():
    for roll, pitch, yaw in _angles(10):
        R = np.empty((3, 3))
        euler_rotation(roll, pitch, yaw, R)
        assert np.array_equal(np.array(euler_rotation_entries(roll, pitch, yaw)).reshape(3, 3), R)
        assert np.array_equal(rotation_matrix(roll, pitch, yaw), R)


@pytest.mark.skipif(not _jit.KERNELS, reason="the compiled kernels are off (FOWT_KERNELS=0)")
def test_compiled_helper_gives_the_python_bits():
    """The helper compiled into a kernel (as the alm, hydro, mooring, struct and coupling kernels use it) and
    called from Python give the same bits: one formula for the numpy and the compiled paths."""
    import numba

    @numba.njit(cache=False)
    def fill(angles, out):
        for i in range(angles.shape[0]):
            euler_rotation(angles[i, 0], angles[i, 1], angles[i, 2], out[i])

    @numba.njit(cache=False)
    def third_column(angles, out):
        for i in range(angles.shape[0]):
            r = euler_rotation_entries(angles[i, 0], angles[i, 1], angles[i, 2])
            out[i, 0], out[i, 1], out[i, 2] = r[2], r[5], r[8]

    a = _angles(200, seed=9)
    got = np.empty((a.shape[0], 3, 3))
    fill(a, got)
    col = np.empty((a.shape[0], 3))
    third_column(a, col)
    ref = np.array([rotation_matrix(*x) for x in a])
    assert got.tobytes() == ref.tobytes()
    assert col.tobytes() == np.ascontiguousarray(ref[:, :, 2]).tobytes()


def test_cross_and_skew_are_the_cross_product():
    rng = np.random.default_rng(2)
    a, b = rng.standard_normal((7, 3)), rng.standard_normal((7, 3))
    np.testing.assert_allclose(cross(a, b), np.cross(a, b), rtol=0, atol=1e-15)
    np.testing.assert_allclose(cross(a[0], b), np.cross(a[0], b), rtol=0, atol=1e-15)     # broadcasting
    assert np.array_equal(cross(a[0], b[0]), cross(a[:1], b[:1])[0])                       # 3-vector case
    np.testing.assert_allclose(np.einsum("nij,nj->ni", skew(a), b), np.cross(a, b), rtol=0, atol=1e-15)
    assert skew(a).shape == (7, 3, 3) and np.array_equal(skew(a[0]), skew(a)[0])
