"""Boundary conditions of the MAC solver and the ghost-cell filling that imposes them.

Each side ('x-', 'x+', 'y-', 'y+', 'z-', 'z+') takes one condition:

* :class:`Periodic` (both sides of x or y), :class:`Wall` (no-slip, optionally moving tangentially, e.g. a
  lid), :class:`Slip` (free-slip / symmetry: zero normal velocity, zero normal gradient of the tangential
  velocity and of every scalar), :class:`Inlet` (Dirichlet velocity and, for two-phase flow, the volume fraction
  from a surface elevation; x- only), :class:`Outlet` (convective, Orlanski-type, with a global flux correction
  when no open boundary exists; x+ only), :class:`OpenTop` (pressure p = 0, zero-gradient velocity; z+ only).

Pressure is homogeneous Neumann on every non-periodic side except an :class:`OpenTop` (Dirichlet), which is
what the fast Poisson solver needs (DCT in x and y). No wall model is applied at no-slip walls.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from fowt.errors import InputError
from fowt.solver.grid import Grid

SIDES = ("x-", "x+", "y-", "y+", "z-", "z+")


@dataclass(frozen=True)
class Periodic:
    """Periodic pair (give it on both sides of the axis)."""


@dataclass(frozen=True)
class Wall:
    """No-slip wall moving with ``velocity`` (m/s; only the tangential components are used)."""

    velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Slip:
    """Free-slip wall = symmetry plane."""


@dataclass(frozen=True)
class Inlet:
    """Dirichlet inflow on x-.

    ``velocity(t, x, y, z) -> (u, v, w)``: arrays broadcastable to the shape of y/z, evaluated at the
    boundary-face positions of each component. ``surface_elevation(t, y) -> eta`` (optional, two-phase):
    the inflowing liquid fraction of each ghost cell is the part of it below ``eta``. The velocity callable is
    evaluated once per time value (cached), so it must depend on its arguments only.
    """

    velocity: Callable
    surface_elevation: Callable | None = None


@dataclass(frozen=True)
class Outlet:
    """Convective outflow on x+: du/dt + Uc du/dx = 0 with Uc = ``convective_speed`` or the mean outflow."""

    convective_speed: float | None = None


@dataclass(frozen=True)
class OpenTop:
    """Open top (z+): p = 0 on the boundary, zero-gradient velocity and volume fraction."""


_ALLOWED = {
    "x-": (Periodic, Wall, Slip, Inlet), "x+": (Periodic, Wall, Slip, Outlet),
    "y-": (Periodic, Wall, Slip), "y+": (Periodic, Wall, Slip),
    "z-": (Wall, Slip), "z+": (Wall, Slip, OpenTop),
}


def _sl(ax: int, i) -> tuple:
    s = [slice(None)] * 3
    s[ax] = i
    return tuple(s)


class Boundaries:
    """The six side conditions plus the ghost-cell filling for velocity, pressure and scalars."""

    def __init__(self, grid: Grid, **sides):
        """``sides``: one condition per side key 'x-', 'x+', 'y-', 'y+', 'z-', 'z+' (pass as ``**{...}``)."""
        unknown = sorted(set(sides) - set(SIDES))
        if unknown:
            raise InputError("boundary side", unknown, "keys among " + ", ".join(SIDES))
        conds = dict(sides)
        self.grid = grid
        self.sides: dict = {}
        for side in SIDES:
            if side not in conds:
                raise InputError(f"boundary {side}", None, "a condition for every side "
                                 "(Periodic, Wall, Slip, Inlet, Outlet, OpenTop)")
            cond = conds[side]
            if not isinstance(cond, _ALLOWED[side]):
                raise InputError(f"boundary {side}", type(cond).__name__,
                                 "one of " + ", ".join(c.__name__ for c in _ALLOWED[side]))
            self.sides[side] = cond
        for ax, name in enumerate("xyz"):
            lo, hi = self.sides[name + "-"], self.sides[name + "+"]
            if isinstance(lo, Periodic) != isinstance(hi, Periodic):
                raise InputError(f"boundary {name}", (type(lo).__name__, type(hi).__name__),
                                 "Periodic on both sides or on neither")
        self.periodic = tuple(isinstance(self.sides[a + "-"], Periodic) for a in "xyz")
        self.open_top = isinstance(self.sides["z+"], OpenTop)
        self.has_outlet = isinstance(self.sides["x+"], Outlet)
        self.has_inlet = isinstance(self.sides["x-"], Inlet)
        self._inlet_cache: tuple | None = None     # (t, values): the inlet callable is evaluated once per time
        if self.has_inlet and not (self.has_outlet or self.open_top):
            raise InputError("boundary x+", type(self.sides["x+"]).__name__,
                             "an Outlet (or an OpenTop) so the inflow can leave the domain")

    # ------------------------------------------------------------------ pressure solver settings
    def poisson_bcs(self) -> tuple[str, str, tuple[str, str]]:
        bx = "periodic" if self.periodic[0] else "neumann"
        by = "periodic" if self.periodic[1] else "neumann"
        return bx, by, ("neumann", "dirichlet" if self.open_top else "neumann")

    # ------------------------------------------------------------------ ghost filling
    def fill_velocity(self, vel: list[np.ndarray], t: float) -> None:
        """Fill the ghost (and fixed boundary-face) values of ``vel = [u, v, w]`` for time ``t``."""
        g = self.grid
        for ax, name in enumerate("xyz"):
            n = (g.nx, g.ny, g.nz)[ax]
            lo, hi = self.sides[name + "-"], self.sides[name + "+"]
            if isinstance(lo, Periodic):
                for q in vel:
                    q[_sl(ax, 0)] = q[_sl(ax, n)]
                    q[_sl(ax, n + 1)] = q[_sl(ax, 1)]
                continue
            inlet_vals = self._inlet_values(t) if isinstance(lo, Inlet) else None
            for c, q in enumerate(vel):
                normal = c == ax
                # ---- low side
                if normal:
                    q[_sl(ax, 0)] = 0.0 if inlet_vals is None else inlet_vals[c]
                elif isinstance(lo, Wall):
                    q[_sl(ax, 0)] = 2.0 * lo.velocity[c] - q[_sl(ax, 1)]
                elif isinstance(lo, Slip):
                    q[_sl(ax, 0)] = q[_sl(ax, 1)]
                else:  # inlet
                    q[_sl(ax, 0)] = 2.0 * inlet_vals[c] - q[_sl(ax, 1)]
                # ---- high side
                if normal:
                    if isinstance(hi, (Wall, Slip)):
                        q[_sl(ax, n)] = 0.0
                        q[_sl(ax, n + 1)] = -q[_sl(ax, n - 1)]
                    else:  # outlet / open: the face value is an unknown
                        q[_sl(ax, n + 1)] = q[_sl(ax, n)]
                elif isinstance(hi, Wall):
                    q[_sl(ax, n + 1)] = 2.0 * hi.velocity[c] - q[_sl(ax, n)]
                else:
                    q[_sl(ax, n + 1)] = q[_sl(ax, n)]

    def _inlet_values(self, t: float) -> list[np.ndarray]:
        """Inlet velocity components at their boundary positions, shape (ny+2, nz+2) each (read-only)."""
        if self._inlet_cache is not None and self._inlet_cache[0] == t:
            return self._inlet_cache[1]
        g = self.grid
        f = self.sides["x-"].velocity
        x = np.full(1, g.x0)
        pos = [(g.yc[:, None], g.zc_g[None, :]), (g.yf[:, None], g.zc_g[None, :]),
               (g.yc[:, None], g.zf_g[None, :])]
        out = []
        for c, (yy, zz) in enumerate(pos):
            val = f(t, x[0], yy, zz)[c]
            out.append(np.broadcast_to(np.asarray(val, dtype=float), (g.ny + 2, g.nz + 2)))
        self._inlet_cache = (t, out)
        return out

    def set_normal_faces(self, vel: list[np.ndarray], vel_old: list[np.ndarray], t: float,
                         dt: float) -> None:
        """Boundary-face normal velocities at the end of a (sub)step: walls 0, inlet Dirichlet at ``t``,
        convective outlet from the old field over ``dt``, then a global flux correction at the outlet when
        the domain has no open boundary (so the Neumann pressure problem is compatible)."""
        g = self.grid
        self.fill_velocity_normals_only(vel, t)
        if self.has_outlet:
            u, uo = vel[0], vel_old[0]
            n = g.nx
            cond = self.sides["x+"]
            uc = cond.convective_speed
            if uc is None:
                uc = max(float(np.mean(uo[n, 1:-1, 1:-1])), 0.0)
            u[n] = uo[n] - dt * uc * (uo[n] - uo[n - 1]) / g.dx
            if not self.open_top:
                area = g.dy * g.dz[None, :]
                qin = np.sum(u[0, 1:-1, 1:-1] * area)
                qout = np.sum(u[n, 1:-1, 1:-1] * area)
                u[n, 1:-1, 1:-1] += (qin - qout) / (g.ly * (g.zf[-1] - g.zf[0]))

    def fill_velocity_normals_only(self, vel: list[np.ndarray], t: float) -> None:
        g = self.grid
        for ax, name in enumerate("xyz"):
            n = (g.nx, g.ny, g.nz)[ax]
            lo, hi = self.sides[name + "-"], self.sides[name + "+"]
            q = vel[ax]
            if isinstance(lo, Periodic):
                q[_sl(ax, 0)] = q[_sl(ax, n)]
                continue
            if isinstance(lo, Inlet):
                q[_sl(ax, 0)] = self._inlet_values(t)[ax]
            else:
                q[_sl(ax, 0)] = 0.0
            if isinstance(hi, (Wall, Slip)):
                q[_sl(ax, n)] = 0.0

    def fill_pressure(self, p: np.ndarray) -> None:
        """Ghost pressure: periodic copy, homogeneous Neumann, or p = 0 on an open top."""
        self.fill_scalar(p)
        if self.open_top:
            p[:, :, -1] = -p[:, :, -2]

    def fill_scalar(self, q: np.ndarray) -> None:
        """Periodic copy or zero normal gradient on every side."""
        for ax in range(3):
            if self.periodic[ax]:
                q[_sl(ax, 0)] = q[_sl(ax, -2)]
                q[_sl(ax, -1)] = q[_sl(ax, 1)]
            else:
                q[_sl(ax, 0)] = q[_sl(ax, 1)]
                q[_sl(ax, -1)] = q[_sl(ax, -2)]

    def fill_fraction(self, a: np.ndarray, t: float) -> None:
        """Volume-fraction ghosts: zero gradient, periodic, or the inflow fraction below the inlet elevation."""
        self.fill_scalar(a)
        lo = self.sides["x-"]
        if isinstance(lo, Inlet) and lo.surface_elevation is not None:
            g = self.grid
            eta = np.broadcast_to(np.asarray(lo.surface_elevation(t, g.yc), dtype=float), (g.ny + 2,))
            zf = np.concatenate([[g.zf[0] - g.dz_g[0]], g.zf, [g.zf[-1] + g.dz_g[-1]]])
            a[0] = np.clip((eta[:, None] - zf[None, :-1]) / np.diff(zf)[None, :], 0.0, 1.0)
