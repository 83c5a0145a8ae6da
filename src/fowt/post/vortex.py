"""Vortex identification: the Q-criterion, its iso-surfaces and off-screen renders.

``Q = 1/2 (|Omega|^2 - |S|^2)`` with ``S`` and ``Omega`` the symmetric and antisymmetric parts of the velocity
gradient ``G_ij = du_i/dx_j`` (Hunt, Wray & Moin 1988, CTR-S88); equivalently ``Q = -1/2 G_ij G_ji``.
Gradients are second-order central differences on the rectilinear grid, one-sided second order at the
boundaries (``numpy.gradient(..., edge_order=2)``, exact for quadratics also on non-uniform spacing), so the
discrete Q converges to the exact one as O(h^2).

Analytic references for tests: :func:`lamb_oseen_q` and :func:`burgers_q`.
Iso-surfaces are extracted with VTK's contour filter (:func:`q_isosurface`), coloured by velocity magnitude,
rendered off-screen to PNG with the free surface (the alpha = 0.5 iso-surface of the VOF field, when present;
:func:`render_q`) and saved as VTK PolyData for ParaView.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fowt.errors import InputError
from fowt.post.fields import RectField

ALPHA_NAMES = ("alpha.water", "alpha", "alpha_water")


def velocity_gradient(fld: RectField, name: str | tuple[str, ...] = ("U", "UMean")) -> np.ndarray:
    """G[..., i, j] = du_i/dx_j (nx, ny, nz, 3, 3) in 1/s; zero along a degenerate (single-node) axis."""
    names = (name,) if isinstance(name, str) else name
    u = fld.get(*names)
    if u.ndim != 4 or u.shape[3] != 3:
        raise InputError("velocity", f"shape {u.shape}", "a 3-component vector field")
    G = np.zeros(u.shape[:3] + (3, 3))
    live = [j for j, ax in enumerate(fld.axes) if ax.size > 1]
    for j in live:
        if fld.axes[j].size < 3:
            raise InputError(f"{'xyz'[j]} axis", fld.axes[j].size, "at least 3 nodes for second-order gradients")
    for i in range(3):
        for j in live:
            G[..., i, j] = np.gradient(u[..., i], fld.axes[j], axis=j, edge_order=2)
    return G


def q_from_gradient(G: np.ndarray) -> np.ndarray:
    """Q = 1/2 (|Omega|^2 - |S|^2) = -1/2 G_ij G_ji (Hunt, Wray & Moin 1988)."""
    return -0.5 * np.einsum("...ij,...ji->...", G, G)


def q_criterion(fld: RectField, name: str | tuple[str, ...] = ("U", "UMean")) -> np.ndarray:
    """Q (nx, ny, nz) in 1/s^2 of the velocity ``name`` (instantaneous U by default, else UMean)."""
    return q_from_gradient(velocity_gradient(fld, name))


def lamb_oseen_velocity(x, y, gamma: float, rc: float) -> np.ndarray:
    """Lamb-Oseen vortex about the z axis: u_theta = Gamma/(2 pi r) (1 - exp(-r^2/rc^2)) (Oseen 1912)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    eta = (x * x + y * y) / rc**2
    f = _f(eta)
    omega = gamma / (2 * np.pi * rc**2) * f  # u_theta / r
    return np.stack([-omega * y, omega * x, np.zeros_like(x)], axis=-1)


def _f(eta: np.ndarray) -> np.ndarray:
    """(1 - exp(-eta)) / eta, 1 at eta = 0, without cancellation."""
    eta = np.asarray(eta, float)
    out = np.ones_like(eta)
    nz = eta > 0
    out[nz] = -np.expm1(-eta[nz]) / eta[nz]
    return out


def lamb_oseen_q(x, y, gamma: float, rc: float) -> np.ndarray:
    """Analytic Q of the Lamb-Oseen vortex: Q = (u_theta/r) du_theta/dr (any planar axisymmetric vortex),
    = (Gamma/(2 pi rc^2))^2 f (2 e^-eta - f), f = (1 - e^-eta)/eta, eta = r^2/rc^2."""
    eta = (np.asarray(x, float) ** 2 + np.asarray(y, float) ** 2) / rc**2
    f = _f(eta)
    return (gamma / (2 * np.pi * rc**2)) ** 2 * f * (2 * np.exp(-eta) - f)


def burgers_velocity(x, y, z, gamma: float, alpha: float, nu: float) -> np.ndarray:
    """Burgers vortex: Lamb-Oseen swirl with rc^2 = 4 nu/alpha plus axial strain u_r = -alpha r/2, w = alpha z
    (Burgers 1948)."""
    rc = np.sqrt(4 * nu / alpha)
    u = lamb_oseen_velocity(x, y, gamma, rc)
    u[..., 0] += -0.5 * alpha * np.asarray(x, float)
    u[..., 1] += -0.5 * alpha * np.asarray(y, float)
    u[..., 2] += alpha * np.asarray(z, float)
    return u


def burgers_q(x, y, gamma: float, alpha: float, nu: float) -> np.ndarray:
    """Analytic Q of the Burgers vortex: the Lamb-Oseen Q minus 3 alpha^2 / 4 of the axisymmetric strain
    (the cross term vanishes because the swirl gradient is traceless)."""
    return lamb_oseen_q(x, y, gamma, np.sqrt(4 * nu / alpha)) - 0.75 * alpha**2


# --------------------------------------------------------------------------------------------------------------
# pyvista: iso-surfaces, renders, VTK output
# --------------------------------------------------------------------------------------------------------------


def to_pyvista(fld: RectField, extra: dict[str, np.ndarray] | None = None):
    """A pyvista RectilinearGrid with the field's arrays (and ``extra`` ones) as point data."""
    import pyvista as pv

    grid = pv.RectilinearGrid(fld.x, fld.y, fld.z)
    for name, arr in {**fld.arrays, **(extra or {})}.items():
        comp = arr.shape[3:]
        grid.point_data[name] = np.asarray(arr).transpose((2, 1, 0) + tuple(range(3, 3 + len(comp)))).reshape(
            (-1,) + comp)
    for key, val in fld.meta.items():
        try:
            grid.field_data[key] = np.atleast_1d(val)
        except Exception:  # noqa: BLE001 - metadata that VTK cannot hold is skipped
            pass
    return grid


def default_q_level(q: np.ndarray) -> float:
    """A level showing the coherent vortices: 2 % of the 99.9th percentile of the positive Q."""
    pos = q[q > 0]
    if pos.size == 0:
        raise InputError("Q", "no positive values", "a flow with vortices (Q > 0 somewhere)")
    return float(0.02 * np.percentile(pos, 99.9))


def q_isosurface(fld: RectField, level: float | None = None, velocity: str | tuple[str, ...] = ("U", "UMean")):
    """Iso-surface Q = level (pyvista PolyData) with point arrays ``Q`` and ``U_magnitude`` (m/s)."""
    names = (velocity,) if isinstance(velocity, str) else velocity
    q = q_criterion(fld, names)
    level = default_q_level(q) if level is None else float(level)
    u = fld.get(*names)
    grid = to_pyvista(RectField(fld.x, fld.y, fld.z, {"Q": q, "U_magnitude": np.linalg.norm(u, axis=-1)},
                                meta=dict(fld.meta)))
    surf = grid.contour([level], scalars="Q")
    surf.field_data["q_level_per_s2"] = np.array([level])
    return surf, level


def free_surface(fld: RectField, level: float = 0.5):
    """The free surface as the alpha = level iso-surface of the VOF field, or None without one."""
    name = next((n for n in ALPHA_NAMES if fld.has(n)), None)
    if name is None:
        return None
    grid = to_pyvista(RectField(fld.x, fld.y, fld.z, {"alpha": np.asarray(fld.arrays[name], float)}))
    surf = grid.contour([level], scalars="alpha")
    return surf if surf.n_points else None


def headless_render_window() -> str | None:
    """Choose VTK's off-screen OpenGL window on a machine without a display, before the first render window.

    VTK's default on Linux is the X window; with no ``DISPLAY`` it first tries X, prints "bad X server
    connection" and only then falls back. Without ``DISPLAY``/``WAYLAND_DISPLAY`` (and unless the user set
    ``VTK_DEFAULT_OPENGL_WINDOW``) this selects EGL, or OSMesa when only that library is installed (VTK's
    documented switch, read when a render window is created). Returns the window class chosen, or None."""
    import ctypes.util
    import os

    if os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY") or os.environ.get("VTK_DEFAULT_OPENGL_WINDOW"):
        return None
    for lib, window in (("EGL", "vtkEGLRenderWindow"), ("OSMesa", "vtkOSOpenGLRenderWindow")):
        if ctypes.util.find_library(lib):
            os.environ["VTK_DEFAULT_OPENGL_WINDOW"] = window
            return window
    return None


def render_q(fld: RectField, png: str | Path, vtk: str | Path | None = None, level: float | None = None,
             title: str = "", window_size: tuple[int, int] = (1400, 900)) -> dict:
    """Render Q iso-surfaces coloured by |U| (and the free surface) off-screen to ``png``; save the
    iso-surface as VTK PolyData to ``vtk`` (.vtp or .vtk). Returns {"level", "n_points", "png", "vtk"}."""
    import pyvista as pv

    surf, level = q_isosurface(fld, level)
    png = Path(png)
    png.parent.mkdir(parents=True, exist_ok=True)
    if vtk is not None:
        from fowt.io import atomic_write

        vtk = Path(vtk)
        atomic_write(vtk, lambda tmp: surf.save(str(tmp)))
    headless_render_window()   # no "bad X server connection" warning on a machine without a display
    plotter = pv.Plotter(off_screen=True, window_size=list(window_size))
    plotter.set_background("white")
    if surf.n_points:
        plotter.add_mesh(surf, scalars="U_magnitude", cmap="viridis",
                         scalar_bar_args={"title": "speed (m/s)", "color": "black", "vertical": True,
                                          "position_x": 0.86, "position_y": 0.1, "width": 0.06, "height": 0.5})
    fs = free_surface(fld)
    if fs is not None:
        plotter.add_mesh(fs, color="steelblue", opacity=0.35, label="free surface (alpha = 0.5)")
        plotter.add_legend(bcolor="white", size=(0.22, 0.06), loc="upper right")
    outline = pv.RectilinearGrid(fld.x, fld.y, fld.z).outline()
    plotter.add_mesh(outline, color="grey")
    head = title or "Q-criterion iso-surfaces"
    plotter.add_text(f"{head}\niso-surface Q = {level:.3g} 1/s^2, coloured by velocity magnitude; "
                     "x downwind (left to right), z up", font_size=12, color="black")
    plotter.show_bounds(xtitle="x (m)", ytitle="y (m)", ztitle="z (m)", color="black", font_size=10)
    # seen from starboard (-y), a little upstream and above: x runs left to right, z up; the whole box in view
    plotter.view_vector((-0.35, -1.0, 0.5), viewup=(0.0, 0.0, 1.0))
    plotter.camera.zoom(1.05)
    from fowt.io import atomic_write

    try:
        atomic_write(png, lambda tmp: plotter.screenshot(str(tmp)))
    finally:
        plotter.close()
    return {"level": level, "n_points": int(surf.n_points), "png": str(png),
            "vtk": None if vtk is None else str(vtk)}
