"""Gaussian projection of actuator-point forces onto meshes (and its transpose, Gaussian-weighted sampling).

Regularisation kernel (Sorensen & Shen 2002, J. Fluids Eng. 124:393):
``f_eps(x) = sum_i f_i eta_i(|x - x_i|)``, ``eta_i(d) = exp(-(d / eps_i)^2) / (eps_i^3 pi^1.5)``, whose integral
over all space is 1. Only cells within ``cutoff * eps_i`` of a point are evaluated: on Cartesian grids the
candidate cells come from index arithmetic (``searchsorted`` on the face coordinates, which also covers
stretched grids), on unstructured meshes from a KD-tree. The result is a sparse point-cell interaction (point
index, cell index, kernel value) that projection and sampling share. With ``renormalise=True`` each point's
kernel is scaled so that its discrete integral sum_c eta_ic V_c is exactly 1 (the spread force integrates
exactly to the point force even when the kernel is under-resolved or cut by the domain boundary).

The field returned is a force per unit volume (N/m^3) on the cells.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fowt.alm.grids import CartesianGrid, CellCloud
from fowt.errors import InputError

#: default truncation radius in units of eps (the kernel has fallen to exp(-12.25) = 5e-6 of its peak)
DEFAULT_CUTOFF = 3.5
_CHUNK = 4_000_000  # kernel evaluations per batch (bounds memory)


@dataclass(frozen=True, eq=False)
class Interaction:
    """Sparse point-cell kernel: ``weight[m] = eta_{point[m]}(|x_cell[m] - x_point[m]|)`` (1/m^3) with cell
    volumes ``volume[m]``; ``integral[i] = sum_c eta_ic V_c`` per point (1 for a resolved kernel)."""

    point: np.ndarray
    cell: np.ndarray
    weight: np.ndarray
    volume: np.ndarray
    integral: np.ndarray
    n_points: int
    n_cells: int
    touched: np.ndarray      # the distinct cells the kernels reach
    touched_index: np.ndarray  # position of each pair's cell in ``touched``


def _check(points, eps, n_expected=None):
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3 or not np.isfinite(p).all():
        raise InputError("points", f"array of shape {p.shape}", "(N, 3) finite positions (m)")
    e = np.broadcast_to(np.asarray(eps, dtype=float), (p.shape[0],)).copy() if np.ndim(eps) == 0 else \
        np.asarray(eps, dtype=float)
    if e.shape != (p.shape[0],) or not np.isfinite(e).all() or (e <= 0).any():
        raise InputError("eps", f"array of shape {np.shape(eps)}", f"a positive width or ({p.shape[0]},) widths (m)")
    return p, e


def kernel(d, eps) -> np.ndarray:
    """Gaussian regularisation kernel eta(d) = exp(-(d/eps)^2) / (eps^3 pi^1.5) (Sorensen & Shen 2002)."""
    eps = np.asarray(eps, dtype=float)
    return np.exp(-(np.asarray(d) / eps) ** 2) / (eps ** 3 * np.pi ** 1.5)


def line_kernel(d_perp, d_axis, eps, eps_axis) -> np.ndarray:
    """Anisotropic Gaussian of an actuator *line* element, eta = exp(-(d_perp/eps)^2 - (d_axis/eps_a)^2) /
    (eps^2 eps_a pi^1.5): width eps across the line (the regularised cross-section) and eps_a along it (the
    element's own extent), integral 1 (Churchfield et al. 2017, AIAA 2017-1998; AMR-Wind's per-direction
    epsilon). d_perp, d_axis: distances across and along the line axis."""
    eps, eps_axis = np.asarray(eps, dtype=float), np.asarray(eps_axis, dtype=float)
    return (np.exp(-(np.asarray(d_perp) / eps) ** 2 - (np.asarray(d_axis) / eps_axis) ** 2)
            / (eps ** 2 * eps_axis * np.pi ** 1.5))


def grid_interaction(grid: CartesianGrid, points, eps, cutoff: float = DEFAULT_CUTOFF, *, axis=None,
                     eps_axis=None) -> Interaction:
    """Point-cell kernel on a Cartesian grid, cells within ``cutoff * eps`` found by index arithmetic.

    Vectorised over points: each point gets an index window per axis (``searchsorted`` on the cell centres),
    padded to the largest window of its batch; the separable 1-D Gaussians are multiplied out on the window and
    cells beyond the cut-off sphere dropped. With ``axis`` ((N, 3) unit vectors) and ``eps_axis`` ((N,),
    <= eps) the kernel is :func:`line_kernel` (narrower along each point's axis), cut off at the same
    ``cutoff`` in its own metric.
    """
    if axis is not None:
        return _grid_interaction_line(grid, points, eps, axis, eps_axis, cutoff)
    p, e = _check(points, eps)
    centres = grid.centres_1d
    widths = grid.widths_1d
    nx, ny, nz = grid.shape
    R = cutoff * e
    lo, hi = [], []
    for a, c in enumerate(centres):
        lo.append(np.searchsorted(c, p[:, a] - R, side="left"))
        hi.append(np.searchsorted(c, p[:, a] + R, side="right"))
    size = [np.maximum(h - l, 0) for l, h in zip(lo, hi)]
    vol_pp = size[0] * size[1] * size[2]
    out_p, out_c, out_w, out_v = [], [], [], []
    order = np.argsort(vol_pp, kind="stable")
    n = p.shape[0]
    # batches of points with similar windows, each padded to its largest window and within the chunk budget
    w_max = max(int(np.prod([int(sz.max()) for sz in size])), 1)  # bounds every batch's padded window
    per_batch = max(1, _CHUNK // w_max)
    for start in range(0, n, per_batch):
        idx = order[start:start + per_batch]
        W = [max(int(s[idx].max()), 1) for s in size]
        cols, d2 = [], []
        for a in range(3):
            ii = lo[a][idx, None] + np.arange(W[a])[None, :]
            valid = ii < hi[a][idx, None]
            ii = np.minimum(ii, centres[a].size - 1)
            dd = np.where(valid, (centres[a][ii] - p[idx, a, None]) ** 2, np.inf)
            cols.append(ii)
            d2.append(dd)
        r2 = d2[0][:, :, None, None] + d2[1][:, None, :, None] + d2[2][:, None, None, :]
        ee = e[idx][:, None, None, None]
        inside = r2 <= (cutoff * ee) ** 2
        k_, i_, j_, l_ = np.nonzero(inside)
        r2v = r2[k_, i_, j_, l_]
        ci, cj, cl = cols[0][k_, i_], cols[1][k_, j_], cols[2][k_, l_]
        out_p.append(idx[k_])
        out_c.append((ci * ny + cj) * nz + cl)
        out_w.append(np.exp(-r2v / e[idx][k_] ** 2) / (e[idx][k_] ** 3 * np.pi ** 1.5))
        out_v.append(widths[0][ci] * widths[1][cj] * widths[2][cl])
    return _finish(out_p, out_c, out_w, out_v, n, grid.n_cells)


def _grid_interaction_line(grid: CartesianGrid, points, eps, axis, eps_axis, cutoff: float) -> Interaction:
    """:func:`grid_interaction` with the anisotropic :func:`line_kernel` (window from the isotropic eps)."""
    p, e = _check(points, eps)
    _, ea = _check(points, eps_axis)
    ax = np.asarray(axis, dtype=float)
    if ax.shape != p.shape or not np.isfinite(ax).all():
        raise InputError("axis", f"array of shape {ax.shape}", f"({p.shape[0]}, 3) unit line directions")
    ax = ax / np.maximum(np.linalg.norm(ax, axis=1, keepdims=True), 1e-300)
    ea = np.minimum(ea, e)
    centres, widths = grid.centres_1d, grid.widths_1d
    nx, ny, nz = grid.shape
    R = cutoff * e
    lo = [np.searchsorted(c, p[:, a] - R, side="left") for a, c in enumerate(centres)]
    hi = [np.searchsorted(c, p[:, a] + R, side="right") for a, c in enumerate(centres)]
    size = [np.maximum(h - l, 0) for l, h in zip(lo, hi)]
    order = np.argsort(size[0] * size[1] * size[2], kind="stable")
    w_max = max(int(np.prod([int(sz.max()) for sz in size])), 1)
    per_batch = max(1, _CHUNK // (4 * w_max))
    out_p, out_c, out_w, out_v = [], [], [], []
    for start in range(0, p.shape[0], per_batch):
        idx = order[start:start + per_batch]
        W = [max(int(s_[idx].max()), 1) for s_ in size]
        cols, dd, ok = [], [], []
        for a in range(3):
            ii = lo[a][idx, None] + np.arange(W[a])[None, :]
            ok.append(ii < hi[a][idx, None])
            ii = np.minimum(ii, centres[a].size - 1)
            cols.append(ii)
            dd.append(centres[a][ii] - p[idx, a, None])
        sh = [(slice(None), slice(None), None, None), (slice(None), None, slice(None), None),
              (slice(None), None, None, slice(None))]
        r2 = sum(dd[a][sh[a]] ** 2 for a in range(3))
        par = sum(dd[a][sh[a]] * ax[idx, a][:, None, None, None] for a in range(3))
        ee, ea_ = e[idx][:, None, None, None], ea[idx][:, None, None, None]
        q = np.maximum(r2 - par * par, 0.0) / ee ** 2 + par * par / ea_ ** 2
        inside = (q <= cutoff * cutoff) & ok[0][sh[0]] & ok[1][sh[1]] & ok[2][sh[2]]
        k_, i_, j_, l_ = np.nonzero(inside)
        ci, cj, cl = cols[0][k_, i_], cols[1][k_, j_], cols[2][k_, l_]
        pk = idx[k_]
        out_p.append(pk)
        out_c.append((ci * ny + cj) * nz + cl)
        out_w.append(np.exp(-q[k_, i_, j_, l_]) / (e[pk] ** 2 * ea[pk] * np.pi ** 1.5))
        out_v.append(widths[0][ci] * widths[1][cj] * widths[2][cl])
    return _finish(out_p, out_c, out_w, out_v, p.shape[0], grid.n_cells)


def cloud_interaction(cells: CellCloud, points, eps, cutoff: float = DEFAULT_CUTOFF) -> Interaction:
    """Point-cell kernel on arbitrary cell centres, cells within ``cutoff * eps`` found with a KD-tree."""
    from scipy.spatial import cKDTree

    p, e = _check(points, eps)
    pairs = cKDTree(p).sparse_distance_matrix(cells.tree, max_distance=cutoff * float(e.max()),
                                              output_type="ndarray")
    pi = pairs["i"].astype(np.int64)
    ci = pairs["j"].astype(np.int64)
    d = pairs["v"]
    keep = d <= cutoff * e[pi]
    # sparse_distance_matrix omits exact zero distances (a point on a cell centre): add them back
    zero_d, zero_i = cells.tree.query(p, distance_upper_bound=1e-300)
    hit = np.isfinite(zero_d)
    pi = np.concatenate([pi[keep], np.nonzero(hit)[0]])
    ci = np.concatenate([ci[keep], zero_i[hit]])
    d = np.concatenate([d[keep], np.zeros(int(hit.sum()))])
    pi, ci, d = _dedupe(pi, ci, d, cells.n_cells)
    w = kernel(d, e[pi])
    return _finish([pi], [ci], [w], [cells.volumes[ci]], p.shape[0], cells.n_cells)


def _dedupe(pi, ci, d, n_cells):
    key = pi * n_cells + ci
    _, first = np.unique(key, return_index=True)
    return pi[first], ci[first], d[first]


def _finish(out_p, out_c, out_w, out_v, n_points, n_cells) -> Interaction:
    pi = np.concatenate(out_p) if out_p else np.zeros(0, dtype=np.int64)
    ci = np.concatenate(out_c) if out_c else np.zeros(0, dtype=np.int64)
    w = np.concatenate(out_w) if out_w else np.zeros(0)
    v = np.concatenate(out_v) if out_v else np.zeros(0)
    integral = np.bincount(pi, weights=w * v, minlength=n_points)
    # distinct touched cells and each pair's slot among them, by a marker array (cheaper than a sort)
    mark = np.zeros(n_cells, dtype=bool)
    mark[ci] = True
    touched = np.flatnonzero(mark)
    slot = np.empty(n_cells, dtype=np.int64)
    slot[touched] = np.arange(touched.size)
    return Interaction(point=pi, cell=ci, weight=w, volume=v, integral=integral, n_points=n_points,
                       n_cells=n_cells, touched=touched, touched_index=slot[ci])


def interaction(mesh, points, eps, cutoff: float = DEFAULT_CUTOFF) -> Interaction:
    """:func:`grid_interaction` for a :class:`CartesianGrid`, :func:`cloud_interaction` for a :class:`CellCloud`."""
    if isinstance(mesh, CartesianGrid):
        return grid_interaction(mesh, points, eps, cutoff)
    if isinstance(mesh, CellCloud):
        return cloud_interaction(mesh, points, eps, cutoff)
    raise InputError("mesh", type(mesh).__name__, "a CartesianGrid or a CellCloud")


def spread(inter: Interaction, forces, *, renormalise: bool = False, out: np.ndarray | None = None
           ) -> np.ndarray:
    """Force density (n_cells, 3) in N/m^3 from point forces (N, 3) through an :class:`Interaction`.

    renormalise: divide each point's kernel by its discrete integral so sum_c f_c V_c = sum_i f_i exactly.
    out: an (n_cells, 3) array to add into (e.g. a solver's body-force field, flattened in C order).
    """
    f = np.asarray(forces, dtype=float)
    if f.shape != (inter.n_points, 3):
        raise InputError("forces", f"array of shape {f.shape}", f"({inter.n_points}, 3) point forces (N)")
    w = inter.weight
    if renormalise:
        if (inter.integral <= 0).any():
            i = int(np.argmax(inter.integral <= 0))
            raise InputError(f"points[{i}]", "no cell within the cut-off",
                             "points inside the mesh (the kernel must touch at least one cell)")
        w = w / inter.integral[inter.point]
    if out is None:
        out = np.zeros((inter.n_cells, 3))
    m = inter.touched.size
    local = np.stack([np.bincount(inter.touched_index, weights=w * f[inter.point, a], minlength=m)
                      for a in range(3)], axis=1)
    out[inter.touched] += local  # touched cells are distinct: plain fancy-index addition is exact
    return out


def project_to_grid(grid: CartesianGrid, points, forces, eps, *, cutoff: float = DEFAULT_CUTOFF,
                    renormalise: bool = False) -> np.ndarray:
    """Force density (nx, ny, nz, 3), N/m^3, of point forces spread on a Cartesian grid (see module doc)."""
    inter = grid_interaction(grid, points, eps, cutoff)
    return spread(inter, forces, renormalise=renormalise).reshape(grid.shape + (3,))


def project_to_cells(cells: CellCloud, points, forces, eps, *, cutoff: float = DEFAULT_CUTOFF,
                     renormalise: bool = False) -> np.ndarray:
    """Force density (M, 3), N/m^3, of point forces spread on arbitrary cell centres (see module doc)."""
    return spread(cloud_interaction(cells, points, eps, cutoff), forces, renormalise=renormalise)


def project_dense(centres, points, forces, eps, *, cutoff: float | None = None,
                  chunk: int = 2_000_000) -> np.ndarray:
    """Reference evaluation of the projection over *all* cells for every point (M, 3), in chunks of cells so
    memory stays bounded; ``cutoff`` (in eps) applies the same truncation as the fast paths. For tests and
    benchmarks only: its cost is N x M."""
    c = np.asarray(centres, dtype=float)
    p, e = _check(points, eps)
    f = np.asarray(forces, dtype=float)
    out = np.zeros((c.shape[0], 3))
    step = max(1, chunk // max(p.shape[0], 1))
    norm = 1.0 / (e ** 3 * np.pi ** 1.5)
    for s in range(0, c.shape[0], step):
        cc = c[s:s + step]
        r2 = ((cc[:, None, :] - p[None, :, :]) ** 2).sum(axis=2)          # (m, N)
        k = np.exp(-r2 / e ** 2) * norm
        if cutoff is not None:
            k[r2 > (cutoff * e) ** 2] = 0.0
        out[s:s + step] = k @ f
    return out


def default_eps(mesh, points, factor: float = 2.0) -> np.ndarray:
    """eps per point: ``factor`` (default 2) times the local cell size (cube root of the cell volume)."""
    return factor * mesh.cell_size(np.asarray(points, dtype=float))
