"""Compiled kernel of one Newmark step of all blades on the sparse/banded blade matrices (numba).

Why numba: a step of three 30-element blades is ~25 000 floating-point operations on sparse banded matrices
(half bandwidth 9), but with numpy/scipy it is a dozen dense BLAS calls on 150 x 150 matrices with three
columns each, for which call and small-matrix overheads dominate (~0.3-0.4 ms in total on the 2-core test
machine, benchmarks/blade_step.py). One compiled loop does the load mapping, the right-hand side (CSR
products with the mass and reference stiffness), the banded Cholesky substitutions, the Newmark update, the
sampling at the actuator points and the root reactions. The dense numpy path of :mod:`fowt.struct.blades`
(``backend='numpy'``, or every blade with ``FOWT_KERNELS=0``, :mod:`fowt._jit`) is the reference (same results
to round-off; tested).
"""

from __future__ import annotations

import numpy as np

from fowt import _jit
from fowt._jit import kernel
from fowt.geometry import euler_rotation


def csr_arrays(mats) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(indptr, indices, data) of the horizontal stack [A_0 | A_1 | ...] of dense square matrices (exact
    zeros dropped)."""
    import scipy.sparse as sp

    m = sp.csr_matrix(np.hstack(mats))
    m.eliminate_zeros()
    m.sort_indices()
    return m.indptr.astype(np.int64), m.indices.astype(np.int64), m.data.astype(float)


def csr_pattern_values(mats) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(indptr, indices, values (nnz, k)) of k dense square matrices on the union of their sparsity patterns:
    one pass over the pattern applies any linear combination of them."""
    import scipy.sparse as sp

    pat = sp.csr_matrix(sum(np.abs(m) for m in mats))
    pat.eliminate_zeros()
    pat.sort_indices()
    rows = np.repeat(np.arange(pat.shape[0]), np.diff(pat.indptr))
    vals = np.stack([m[rows, pat.indices] for m in mats], axis=1)
    return pat.indptr.astype(np.int64), pat.indices.astype(np.int64), np.ascontiguousarray(vals, dtype=float)


#: local element DOFs of each output field (w, w', v, v', phi): 4 Hermite DOFs, 2 linear for the torsion
_FIELD_DOF = np.array([[0, 1, 5, 6], [0, 1, 5, 6], [2, 3, 7, 8], [2, 3, 7, 8], [4, 9, -1, -1]], dtype=np.int64)


@kernel
def _chol_solve3(cb, rhs, n, p):  # pragma: no cover - compiled
    """U^T U x = rhs in place for three right-hand sides (columns of rhs), U upper banded (cb)."""
    for j in range(n):
        i0 = j - p if j - p > 0 else 0
        s0, s1, s2 = rhs[j, 0], rhs[j, 1], rhs[j, 2]
        for i in range(i0, j):
            c = cb[p + i - j, j]
            s0 -= c * rhs[i, 0]
            s1 -= c * rhs[i, 1]
            s2 -= c * rhs[i, 2]
        d = cb[p, j]
        rhs[j, 0], rhs[j, 1], rhs[j, 2] = s0 / d, s1 / d, s2 / d
    for i in range(n - 1, -1, -1):
        j1 = i + p if i + p < n - 1 else n - 1
        s0, s1, s2 = rhs[i, 0], rhs[i, 1], rhs[i, 2]
        for j in range(i + 1, j1 + 1):
            c = cb[p + i - j, j]
            s0 -= c * rhs[j, 0]
            s1 -= c * rhs[j, 1]
            s2 -= c * rhs[j, 2]
        d = cb[p, i]
        rhs[i, 0], rhs[i, 1], rhs[i, 2] = s0 / d, s1 / d, s2 / d


@kernel
def advance_kernel(u, v, a, flap, edge, tors, pidx, pval, a_ptr, a_idx, a_val, d_ptr, d_idx, d_val, dcoef,
                   zc, cb, newmark, qidx, qval, root, rcoef, extra, extra_root,
                   out, u1, v1, a1, react):  # pragma: no cover - compiled
    """One Newmark step for all blades; returns False if the new displacement is not finite.

    u, v, a: (n, nb) free-DOF displacement, velocity, acceleration at t. flap, edge, tors: (nb, np) point
    loads; pidx: (np, 10) full-DOF index (root DOFs 0..4) of each point's element DOFs; pval: (3, np, 10)
    shape values of the flap, edge and torsion loads. rhs = F + [M | K_ref] [z1; z2] - [K_w|K_c|K_s|K_g]
    (dcoef * u) with CSR (a_*) and (d_*), z1 = zc[0:3] . (u, v, a), z2 = zc[3:6] . (u, v, a); dcoef:
    (nb, 4) explicit stiffness coefficients (all zero: skipped). cb: (p+1, n) upper banded Cholesky
    factor of the effective matrix (scipy cholesky_banded layout). newmark: (c0, c2, c3, dt, gamma).
    qidx/qval: output points as pidx/(5, nq, 10) for (w, w', v, v', phi). root: (7, 5, 5) root rows on the
    first free node [M, C, k0, kc, ks, kcf, kgr], rcoef: (nb, 4) = (cos 2p, sin 2p, Omega^2, g_axial).
    extra: (n, nb) / extra_root: (5, nb) further loads (weight). Writes out (nb, 2, 5, nq) and u1, v1, a1;
    react (5, nb) = loads on the hub = -(M_r a1 + C_r v1 + K_r u1 - F_root).
    """
    n, nb = u.shape
    p = cb.shape[0] - 1
    npnt = pidx.shape[0]
    c0, c2, c3, dt, gamma = newmark[0], newmark[1], newmark[2], newmark[3], newmark[4]
    froot = extra_root.copy()
    rhs = extra.copy()
    # point loads -> consistent nodal loads: local DOFs 0,1,5,6 flap; 2,3,7,8 edge; 4,9 torsion
    for ip in range(npnt):
        for l in range(10):
            j = pidx[ip, l]
            if l == 4 or l == 9:
                w = pval[2, ip, l]
                src = tors
            elif l == 2 or l == 3 or l == 7 or l == 8:
                w = pval[1, ip, l]
                src = edge
            else:
                w = pval[0, ip, l]
                src = flap
            if j < 5:
                for b in range(nb):
                    froot[j, b] += w * src[b, ip]
            else:
                for b in range(nb):
                    rhs[j - 5, b] += w * src[b, ip]
    # z = [z1; z2] (2n, nb)
    z = np.empty((2 * n, nb))
    for i in range(n):
        for b in range(nb):
            z[i, b] = zc[0] * u[i, b] + zc[1] * v[i, b] + zc[2] * a[i, b]
            z[n + i, b] = zc[3] * u[i, b] + zc[4] * v[i, b] + zc[5] * a[i, b]
    for i in range(n):
        if nb == 3:   # scalar accumulators, the same order of additions
            s0, s1, s2 = rhs[i, 0], rhs[i, 1], rhs[i, 2]
            for k in range(a_ptr[i], a_ptr[i + 1]):
                c = a_idx[k]
                w = a_val[k]
                s0 += w * z[c, 0]
                s1 += w * z[c, 1]
                s2 += w * z[c, 2]
            rhs[i, 0], rhs[i, 1], rhs[i, 2] = s0, s1, s2
            continue
        for k in range(a_ptr[i], a_ptr[i + 1]):
            c = a_idx[k]
            w = a_val[k]
            for b in range(nb):
                rhs[i, b] += w * z[c, b]
    any_d = False
    for b in range(nb):
        for m in range(4):
            if dcoef[b, m] != 0.0:
                any_d = True
    if any_d:
        for i in range(n):
            for k in range(d_ptr[i], d_ptr[i + 1]):
                cc = d_idx[k]
                blk = 0
                while cc >= n:       # block of [K_w | K_c | K_s | K_g] (cheaper than an integer division)
                    cc -= n
                    blk += 1
                w = d_val[k]
                for b in range(nb):
                    rhs[i, b] -= w * dcoef[b, blk] * u[cc, b]
    # banded Cholesky U^T U x = rhs; U[i, j] = cb[p + i - j, j], j >= i. The blades are the inner loop:
    # independent accumulators (the same subtraction order per blade as one blade at a time)
    acc = np.empty(nb)
    if nb == 3:   # three blades: scalar accumulators (registers), the same arithmetic
        _chol_solve3(cb, rhs, n, p)
    for j in range(n if nb != 3 else 0):
        i0 = j - p if j - p > 0 else 0
        d = cb[p, j]
        for b in range(nb):
            acc[b] = rhs[j, b]
        for i in range(i0, j):
            c = cb[p + i - j, j]
            for b in range(nb):
                acc[b] -= c * rhs[i, b]
        for b in range(nb):
            rhs[j, b] = acc[b] / d
    for i in range(n - 1 if nb != 3 else -1, -1, -1):
        j1 = i + p if i + p < n - 1 else n - 1
        d = cb[p, i]
        for b in range(nb):
            acc[b] = rhs[i, b]
        for j in range(i + 1, j1 + 1):
            c = cb[p + i - j, j]
            for b in range(nb):
                acc[b] -= c * rhs[j, b]
        for b in range(nb):
            rhs[i, b] = acc[b] / d
    # Newmark update
    finite = True
    for i in range(n):
        for b in range(nb):
            un = rhs[i, b]
            if not np.isfinite(un):
                finite = False
            an = c0 * (un - u[i, b]) - c2 * v[i, b] - c3 * a[i, b]
            u1[i, b] = un
            a1[i, b] = an
            v1[i, b] = v[i, b] + dt * ((1.0 - gamma) * a[i, b] + gamma * an)
    # outputs at the sampling points: fields 0, 1 (w, w') on local DOFs 0,1,5,6; 2, 3 (v, v') on
    # 2,3,7,8; 4 (phi) on 4, 9 (_FIELD_DOF)
    nq = qidx.shape[0]
    for iq in range(nq if nb == 3 else 0):
        # three blades: the six sums in registers (the same additions in the same order as below)
        for f in range(5):
            su0 = su1 = su2 = sv0 = sv1 = sv2 = 0.0
            nt = 4 if f < 4 else 2
            for t in range(nt):
                l = _FIELD_DOF[f, t]
                j = qidx[iq, l]
                if j >= 5:
                    w = qval[f, iq, l]
                    su0 += w * u1[j - 5, 0]
                    sv0 += w * v1[j - 5, 0]
                    su1 += w * u1[j - 5, 1]
                    sv1 += w * v1[j - 5, 1]
                    su2 += w * u1[j - 5, 2]
                    sv2 += w * v1[j - 5, 2]
            out[0, 0, f, iq], out[0, 1, f, iq] = su0, sv0
            out[1, 0, f, iq], out[1, 1, f, iq] = su1, sv1
            out[2, 0, f, iq], out[2, 1, f, iq] = su2, sv2
    for iq in range(nq if nb != 3 else 0):
        for f in range(5):
            for b in range(nb):
                out[b, 0, f, iq] = 0.0
                out[b, 1, f, iq] = 0.0
            nt = 4 if f < 4 else 2
            for t in range(nt):
                l = _FIELD_DOF[f, t]
                j = qidx[iq, l]
                if j >= 5:
                    w = qval[f, iq, l]
                    for b in range(nb):
                        out[b, 0, f, iq] += w * u1[j - 5, b]
                        out[b, 1, f, iq] += w * v1[j - 5, b]
    # root reactions (root rows couple only with the first free node)
    for r in range(5):
        for b in range(nb):
            s = -froot[r, b]
            for c in range(5):
                kr = root[2, r, c] + rcoef[b, 0] * root[3, r, c] + rcoef[b, 1] * root[4, r, c] \
                    + rcoef[b, 2] * root[5, r, c] + rcoef[b, 3] * root[6, r, c]
                s += root[0, r, c] * a1[c, b] + root[1, r, c] * v1[c, b] + kr * u1[c, b]
            react[r, b] = -s
    return finite


@kernel
def effective_cholesky(kb, omega, pitch, c0, c1, cb):  # pragma: no cover - compiled
    """Upper banded Cholesky factor cb (scipy cholesky_banded layout, U[i, j] = cb[p + i - j, j]) of the
    Newmark effective matrix K_eff = K0 + cos(2 pitch) Kc + sin(2 pitch) Ks + Omega^2 Kw + c1 C + c0 M,
    kb (6, p + 1, n) = the upper bands of [K0, Kc, Ks, Kw, C, M] (Newmark 1959 with the blade stiffness
    of RotorBlades.stiffness; Golub & Van Loan 2013 Alg. 4.3.5, band Cholesky). Returns False, cb
    unchanged, when K_eff is not positive definite."""
    q = kb.shape[1]
    n = kb.shape[2]
    p = q - 1
    c2p, s2p, w2 = np.cos(2.0 * pitch), np.sin(2.0 * pitch), omega * omega
    u = np.empty((q, n))
    for r in range(q):
        for j in range(n):
            u[r, j] = ((((kb[0, r, j] + c2p * kb[1, r, j]) + s2p * kb[2, r, j]) + w2 * kb[3, r, j])
                       + c1 * kb[4, r, j]) + c0 * kb[5, r, j]
    for j in range(n):
        i0 = j - p if j - p > 0 else 0
        # row j of U: U[j, j] = sqrt(A[j, j] - sum_k U[k, j]^2), U[j, i] = (A[j, i] - sum_k U[k, j] U[k, i])
        # / U[j, j] for i = j + 1 .. j + p, sums over the rows k above j inside both bands
        s = u[p, j]
        for k in range(i0, j):
            c = u[p + k - j, j]
            s -= c * c
        if not (s > 0.0) or not np.isfinite(s):
            return False
        d = np.sqrt(s)
        u[p, j] = d
        i1 = j + p if j + p < n - 1 else n - 1
        for i in range(j + 1, i1 + 1):
            k0 = i - p if i - p > 0 else 0
            if k0 < i0:
                k0 = i0
            t = u[p + j - i, i]
            for k in range(k0, j):
                t -= u[p + k - j, j] * u[p + k - i, i]
            u[p + j - i, i] = t / d
    for r in range(q):
        for j in range(n):
            cb[r, j] = u[r, j]
    return True


@kernel
def refactorise_packed(float_blob, dims, kb, kcoef, omega, pitch):  # pragma: no cover - compiled
    """:func:`effective_cholesky` at (omega, pitch) into the factor held in ``float_blob``, the float constants
    of :func:`blades_step` (RotorBlades._pack_step); kb: the matrices' upper bands (as effective_cholesky),
    kcoef = (c0, c1). Returns False (float_blob unchanged) when the effective matrix is not positive
    definite."""
    n, p = dims[0], dims[6]
    o = packed_factor_offset(dims)
    cb = float_blob[o:o + (p + 1) * n].reshape((p + 1, n))
    return effective_cholesky(kb, omega, pitch, kcoef[0], kcoef[1], cb)


@kernel
def packed_factor_offset(dims):  # pragma: no cover - compiled
    """Offset of the Cholesky factor in the float blob of :func:`blades_step` (after the point shape
    values, the CSR values of [M | K_ref] and of the four explicit matrices, and zc)."""
    return 30 * dims[2] + dims[4] + 4 * dims[5] + 6


@kernel
def blades_step(float_blob, int_blob, dims, u, v, a, flap, edge, torsion, gravity, operating_point, pitch, out,
                new_state, react):  # pragma: no cover
    """One Newmark step of all blades with every constant packed (see ``RotorBlades._pack_step``): the
    explicit stiffness and load coefficients of ``RotorBlades._advance_numba`` (rotor speed, pitch, weight
    and axial gravity, centrifugal precone load) formed here, then :func:`advance_kernel`.

    float_blob, int_blob: the packed float and integer constants (point shapes, CSR matrices, factor, ...).
    dims: n, nb, np, nq, nnz_a, nnz_d, p, has_cf, has_g.
    u, v, a: (n, nb) free-DOF displacement, velocity, acceleration at t.
    flap, edge, torsion: (nb, np) point loads.
    gravity: (nb, 3) gravity in the blade frames (ignored unless has_g).
    operating_point: (Omega, Omega_f, pitch_f): the rotor speed, and the speed and pitch the factor is at.
    pitch: (nb,) the blade pitch angles (rad).
    out: (nb, 2, 5, nq) the output points' responses (as :func:`advance_kernel`).
    new_state: (3, n, nb) output u1, v1, a1.
    react: (5, nb) the loads on the hub (as :func:`advance_kernel`)."""
    n, nb, npt, nq, na, nd, p, has_cf, has_g = (dims[0], dims[1], dims[2], dims[3], dims[4], dims[5],
                                                dims[6], dims[7], dims[8])
    o = 0
    pval = float_blob[o:o + 30 * npt].reshape((3, npt, 10))
    o += 30 * npt
    a_val = float_blob[o:o + na]
    o += na
    d_val = float_blob[o:o + 4 * nd].reshape((nd, 4))
    o += 4 * nd
    zc = float_blob[o:o + 6]
    o += 6
    cb = float_blob[o:o + (p + 1) * n].reshape((p + 1, n))
    o += (p + 1) * n
    newmark = float_blob[o:o + 5]
    o += 5
    qval = float_blob[o:o + 50 * nq].reshape((5, nq, 10))
    o += 50 * nq
    root = float_blob[o:o + 175].reshape((7, 5, 5))
    o += 175
    cf_free = float_blob[o:o + n]
    o += n
    cf_root = float_blob[o:o + 5]
    o += 5
    grav_free = float_blob[o:o + 2 * n].reshape((n, 2))
    o += 2 * n
    grav_root = float_blob[o:o + 10].reshape((5, 2))
    o = 0
    pidx = int_blob[o:o + 10 * npt].reshape((npt, 10))
    o += 10 * npt
    a_ptr = int_blob[o:o + n + 1]
    o += n + 1
    a_idx = int_blob[o:o + na]
    o += na
    d_ptr = int_blob[o:o + n + 1]
    o += n + 1
    d_idx = int_blob[o:o + nd]
    o += nd
    qidx = int_blob[o:o + 10 * nq].reshape((nq, 10))
    omega, wf, pf = operating_point[0], operating_point[1], operating_point[2]
    w2 = omega * omega
    dcoef = np.empty((nb, 4))
    rcoef = np.empty((nb, 4))
    c2f, s2f = np.cos(2 * pf), np.sin(2 * pf)
    for b in range(nb):
        c2p, s2p = np.cos(2 * pitch[b]), np.sin(2 * pitch[b])
        dcoef[b, 0] = w2 - wf * wf
        dcoef[b, 1] = c2p - c2f
        dcoef[b, 2] = s2p - s2f
        rcoef[b, 0], rcoef[b, 1], rcoef[b, 2] = c2p, s2p, w2
        gax = gravity[b, 2] if has_g else 0.0
        dcoef[b, 3] = gax
        rcoef[b, 3] = gax
    extra = np.zeros((n, nb))
    extra_root = np.zeros((5, nb))
    if has_g:
        for i in range(n):
            for b in range(nb):
                extra[i, b] = grav_free[i, 0] * gravity[b, 0] + grav_free[i, 1] * gravity[b, 1]
        for i in range(5):
            for b in range(nb):
                extra_root[i, b] = grav_root[i, 0] * gravity[b, 0] + grav_root[i, 1] * gravity[b, 1]
    if has_cf:
        for i in range(n):
            for b in range(nb):
                extra[i, b] += w2 * cf_free[i]
        for i in range(5):
            for b in range(nb):
                extra_root[i, b] += w2 * cf_root[i]
    # explicit stiffness differences -(dcoef . [K_w, K_c, K_s, K_g]) u in one pass over their common pattern
    same = nb == 3 and dcoef[1, 0] == dcoef[0, 0] and dcoef[2, 0] == dcoef[0, 0] and \
        dcoef[1, 1] == dcoef[0, 1] and dcoef[2, 1] == dcoef[0, 1] and dcoef[1, 2] == dcoef[0, 2] and \
        dcoef[2, 2] == dcoef[0, 2]
    if same:
        # collective pitch: the (Omega, pitch) part of the coefficient is the blades' common factor, formed
        # once per entry (the same additions in the same order as below)
        d0, d1, d2 = dcoef[0, 0], dcoef[0, 1], dcoef[0, 2]
        g0, g1, g2 = dcoef[0, 3], dcoef[1, 3], dcoef[2, 3]
        for i in range(n):
            s0, s1, s2 = extra[i, 0], extra[i, 1], extra[i, 2]
            for k in range(d_ptr[i], d_ptr[i + 1]):
                c = d_idx[k]
                k3 = d_val[k, 3]
                cm = d0 * d_val[k, 0] + d1 * d_val[k, 1] + d2 * d_val[k, 2]
                s0 -= (cm + g0 * k3) * u[c, 0]
                s1 -= (cm + g1 * k3) * u[c, 1]
                s2 -= (cm + g2 * k3) * u[c, 2]
            extra[i, 0], extra[i, 1], extra[i, 2] = s0, s1, s2
    for i in range(n if not same else 0):
        if nb == 3:   # scalar accumulators, the same order of operations
            s0, s1, s2 = extra[i, 0], extra[i, 1], extra[i, 2]
            for k in range(d_ptr[i], d_ptr[i + 1]):
                c = d_idx[k]
                k0, k1, k2, k3 = d_val[k, 0], d_val[k, 1], d_val[k, 2], d_val[k, 3]
                s0 -= (dcoef[0, 0] * k0 + dcoef[0, 1] * k1 + dcoef[0, 2] * k2 + dcoef[0, 3] * k3) * u[c, 0]
                s1 -= (dcoef[1, 0] * k0 + dcoef[1, 1] * k1 + dcoef[1, 2] * k2 + dcoef[1, 3] * k3) * u[c, 1]
                s2 -= (dcoef[2, 0] * k0 + dcoef[2, 1] * k1 + dcoef[2, 2] * k2 + dcoef[2, 3] * k3) * u[c, 2]
            extra[i, 0], extra[i, 1], extra[i, 2] = s0, s1, s2
            continue
        for k in range(d_ptr[i], d_ptr[i + 1]):
            c = d_idx[k]
            k0, k1, k2, k3 = d_val[k, 0], d_val[k, 1], d_val[k, 2], d_val[k, 3]
            for b in range(nb):
                extra[i, b] -= (dcoef[b, 0] * k0 + dcoef[b, 1] * k1 + dcoef[b, 2] * k2
                                + dcoef[b, 3] * k3) * u[c, b]
    return advance_kernel(u, v, a, flap, edge, torsion, pidx, pval, a_ptr, a_idx, a_val, d_ptr, d_idx, a_val,
                          np.zeros((nb, 4)), zc, cb, newmark, qidx, qval, root, rcoef, extra, extra_root, out,
                          new_state[0], new_state[1], new_state[2], react)


@kernel
def _solve6(M, b, x):  # pragma: no cover - compiled
    """x = M^-1 b for a 6 x 6 M by Gaussian elimination with partial pivoting (LAPACK getrf's pivoting)."""
    A = M.copy()
    y = b.copy()
    n = 6
    for c in range(n):
        piv = c
        big = abs(A[c, c])
        for r in range(c + 1, n):
            if abs(A[r, c]) > big:
                big = abs(A[r, c])
                piv = r
        if piv != c:
            for j in range(n):
                A[c, j], A[piv, j] = A[piv, j], A[c, j]
            y[c], y[piv] = y[piv], y[c]
        for r in range(c + 1, n):
            f = A[r, c] / A[c, c]
            for j in range(c, n):
                A[r, j] -= f * A[c, j]
            y[r] -= f * y[c]
    for r in range(n - 1, -1, -1):
        s = y[r]
        for j in range(r + 1, n):
            s -= A[r, j] * x[j]
        x[r] = s / A[r, r]


@kernel
def rigid_rhs(x, load, A_earth, M0, mass, rg, Io, spin, dx):  # pragma: no cover - compiled
    """dx/dt of the 12 rigid-body states (fowt.struct.rigid.RigidBody6DOF._rhs: Fossen 2011 eqs.
    2.40-2.41 and 3.42-3.47) under a held load (earth axes) and earth-axes added mass A_earth; M0 = mass
    matrix + constant body-axes added mass. Returns False at the Euler-angle singularity (|cos pitch| <
    1e-6)."""
    rhs = np.empty(6)
    M = np.empty((6, 6))
    if not rigid_terms(x, load, A_earth, M0, mass, rg, Io, spin, rhs, M, dx):
        return False
    acc = np.empty(6)
    _solve6(M, rhs, acc)
    for i in range(6):
        dx[6 + i] = acc[i]
    return True


@kernel
def rigid_terms(x, load, A_earth, M0, mass, rg, Io, spin, rhs, M, dx):  # pragma: no cover - compiled
    """The parts of :func:`rigid_rhs` before the solve: the body-axes right-hand side ``rhs`` (6), the mass
    matrix ``M`` (6 x 6, with the added mass) and the pose rates dx[0:6]. Returns False at the singularity."""
    R = np.empty((3, 3))
    euler_rotation(x[3], x[4], x[5], R)
    cr, sr = np.cos(x[3]), np.sin(x[3])
    cp, tp = np.cos(x[4]), np.tan(x[4])
    if abs(cp) < 1e-6:
        return False
    v0, v1, v2 = x[6], x[7], x[8]
    w0, w1, w2 = x[9], x[10], x[11]
    for i in range(3):
        rhs[i] = R[0, i] * load[0] + R[1, i] * load[1] + R[2, i] * load[2]
        rhs[3 + i] = R[0, i] * load[3] + R[1, i] * load[4] + R[2, i] * load[5]
    # w x v, w x (w x rg), Io w + h_s
    wv0, wv1, wv2 = w1 * v2 - w2 * v1, w2 * v0 - w0 * v2, w0 * v1 - w1 * v0
    wr0, wr1, wr2 = w1 * rg[2] - w2 * rg[1], w2 * rg[0] - w0 * rg[2], w0 * rg[1] - w1 * rg[0]
    rhs[0] -= mass * (wv0 + (w1 * wr2 - w2 * wr1))
    rhs[1] -= mass * (wv1 + (w2 * wr0 - w0 * wr2))
    rhs[2] -= mass * (wv2 + (w0 * wr1 - w1 * wr0))
    h0 = Io[0, 0] * w0 + Io[0, 1] * w1 + Io[0, 2] * w2 + spin[0]
    h1 = Io[1, 0] * w0 + Io[1, 1] * w1 + Io[1, 2] * w2 + spin[1]
    h2 = Io[2, 0] * w0 + Io[2, 1] * w1 + Io[2, 2] * w2 + spin[2]
    rhs[3] -= (w1 * h2 - w2 * h1) + mass * (rg[1] * wv2 - rg[2] * wv1)
    rhs[4] -= (w2 * h0 - w0 * h2) + mass * (rg[2] * wv0 - rg[0] * wv2)
    rhs[5] -= (w0 * h1 - w1 * h0) + mass * (rg[0] * wv1 - rg[1] * wv0)
    for i in range(6):
        for j in range(6):
            M[i, j] = M0[i, j]
    # + Tb^T A Tb, Tb = diag(R, R): block (I, J) gets R^T A_IJ R
    for bi in range(2):
        for bj in range(2):
            for i in range(3):
                for j in range(3):
                    s = 0.0
                    for k in range(3):
                        for l in range(3):
                            s += R[k, i] * A_earth[3 * bi + k, 3 * bj + l] * R[l, j]
                    M[3 * bi + i, 3 * bj + j] += s
    for i in range(3):
        dx[i] = R[i, 0] * v0 + R[i, 1] * v1 + R[i, 2] * v2
    dx[3] = w0 + sr * tp * w1 + cr * tp * w2
    dx[4] = cr * w1 - sr * w2
    dx[5] = sr / cp * w1 + cr / cp * w2
    return True


@kernel
def solve_dense(M, b, x):  # pragma: no cover - compiled
    """x = M^-1 b for a square M by Gaussian elimination with partial pivoting (as :func:`_solve6`)."""
    A = M.copy()
    y = b.copy()
    n = M.shape[0]
    for c in range(n):
        piv = c
        big = abs(A[c, c])
        for r in range(c + 1, n):
            if abs(A[r, c]) > big:
                big = abs(A[r, c])
                piv = r
        if piv != c:
            for j in range(n):
                A[c, j], A[piv, j] = A[piv, j], A[c, j]
            y[c], y[piv] = y[piv], y[c]
        for r in range(c + 1, n):
            f = A[r, c] / A[c, c]
            for j in range(c, n):
                A[r, j] -= f * A[c, j]
            y[r] -= f * y[c]
    for r in range(n - 1, -1, -1):
        s = y[r]
        for j in range(r + 1, n):
            s -= A[r, j] * x[j]
        x[r] = s / A[r, r]


@kernel
def rigid_rk4(x, load, A_earth, M0, mass, rg, Io, spin, dt, x1):  # pragma: no cover - compiled
    """One classical RK4 step of rigid_rhs with the load and added mass held (RigidBody6DOF.advance).
    Returns 0, 1 at the Euler-angle singularity, 2 when the new state is not finite or |pitch| >= 90 deg."""
    k1, k2, k3, k4 = np.empty(12), np.empty(12), np.empty(12), np.empty(12)
    xs = np.empty(12)
    if not rigid_rhs(x, load, A_earth, M0, mass, rg, Io, spin, k1):
        return 1
    for i in range(12):
        xs[i] = x[i] + 0.5 * dt * k1[i]
    if not rigid_rhs(xs, load, A_earth, M0, mass, rg, Io, spin, k2):
        return 1
    for i in range(12):
        xs[i] = x[i] + 0.5 * dt * k2[i]
    if not rigid_rhs(xs, load, A_earth, M0, mass, rg, Io, spin, k3):
        return 1
    for i in range(12):
        xs[i] = x[i] + dt * k3[i]
    if not rigid_rhs(xs, load, A_earth, M0, mass, rg, Io, spin, k4):
        return 1
    ok = True
    for i in range(12):
        x1[i] = x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        if not np.isfinite(x1[i]):
            ok = False
    if not ok or abs(x1[4]) >= 0.5 * np.pi:
        return 2
    return 0


if _jit.KERNELS:     # fowt.geometry's helpers are compiled into these (numba's cache checks only this file)
    from fowt import geometry as _geometry

    _jit.flush_cache_when_callees_change((rigid_terms, rigid_rhs, rigid_rk4), (_geometry,), "_kernels")
