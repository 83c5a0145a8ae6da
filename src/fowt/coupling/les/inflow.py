"""What enters the LES at its inlet: a turbulent box through the inlet plane (:func:`box_inflow`,
:func:`box_field`), the case's wave (:func:`case_wave`: a second-order Stokes wave or an irregular sea,
:class:`SeaInlet`) and the wave under the wind (:func:`wind_over_wave_inlet`)."""

from __future__ import annotations

import numpy as np

from fowt.coupling.les.settings import LESSettings
from fowt.errors import InputError


def case_wave(waves, st: LESSettings, surface: float, x_inlet: float = 0.0):
    """The LES inlet wave of the case's sea state, or None (still water: kind 'none' or zero amplitude): a
    :class:`fowt.solver.inflow.StokesWave2` for a regular Stokes wave, a :class:`SeaInlet` (the case's JONSWAP /
    Pierson-Moskowitz components) for an irregular sea. Its kinematics use the LES layer depth
    (water_depth_wavelengths x the (peak) wavelength at the case's depth): the slip bed of the LES is where the
    wave's vertical velocity vanishes."""
    from fowt.solver.inflow import StokesWave2

    if waves is None or waves.kind == "none" or (not waves.irregular and not waves.amplitude > 0):
        return None
    if waves.kind not in ("stokes2", "jonswap", "pierson_moskowitz"):
        raise InputError("waves.kind", waves.kind, "'stokes2', 'jonswap', 'pierson_moskowitz' or 'none' with the "
                         "LES free surface (the inlet carries second-order Stokes or irregular linear kinematics)")
    if abs(float(waves.heading)) > 1e-12:
        raise InputError("waves.heading_deg", float(np.rad2deg(waves.heading)),
                         "0 with the LES free surface (the waves enter at the x- inlet)")
    if waves.irregular:
        return SeaInlet.from_case(waves, st, surface, x_inlet)
    lam = StokesWave2(height=2.0 * waves.amplitude, period=waves.period, depth=waves.depth).wavelength
    depth = min(float(waves.depth), float(st.water_depth_wavelengths) * lam)
    return StokesWave2(height=2.0 * float(waves.amplitude), period=float(waves.period), depth=depth,
                       z0=float(surface), ramp_time=float(waves.ramp))


#: gravity of the LES (its solver's), m/s^2
LES_GRAVITY = 9.81


class SeaInlet:
    """An irregular sea (:class:`fowt.hydro.waves.Waves` components) as the LES inlet wave, with the interface of
    :class:`fowt.solver.inflow.StokesWave2` that :func:`wind_over_wave_inlet` and the free-surface geometry use:
    ``elevation(t, x)`` above ``z0``, ``velocity(t, x, z) -> (u, w)`` (Wheeler-stretched linear kinematics,
    continued with the surface value above the instantaneous surface, as the regular inlet does), ``height``
    (Hs: the fine surface band holds +- Hs, P(crest > Hs) = exp(-8) for Rayleigh crests), ``period`` (Tp),
    ``wavelength`` (at Tp), ``depth`` (the LES water layer).

    The same sea as the engineering model: the components (amplitudes, frequencies, phases of the case's seed)
    are the case's; the LES layer is shallower than the case's water, so each phase is shifted by
    (k_case - k_layer) x_inlet, which makes the inlet elevation equal the case sea's at x_inlet at every t; from
    there the waves travel with the layer's dispersion."""

    def __init__(self, waves, z0: float, period: float, height: float):
        self.waves = waves
        self.z0 = float(z0)
        self.period = float(period)
        self.height = float(height)
        self.depth = float(waves.depth)
        from fowt.hydro.waves import wave_number

        self.wavelength = float(2.0 * np.pi / wave_number(2.0 * np.pi / self.period, self.depth, waves.g))

    @classmethod
    def from_case(cls, spec, st: LESSettings, surface: float, x_inlet: float) -> "SeaInlet":
        from fowt.hydro.waves import Waves, wave_number

        sea = spec.build()          # the case's sea (the engineering model's g and depth)
        lam_p = 2.0 * np.pi / float(wave_number(2.0 * np.pi / spec.tp, spec.depth, LES_GRAVITY))
        depth = min(float(spec.depth), float(st.water_depth_wavelengths) * lam_p)
        k_layer = wave_number(sea.omega, depth, LES_GRAVITY)
        phase = sea.phase + (sea.k - k_layer) * float(x_inlet)
        tank = Waves(sea.amplitude, sea.omega, 0.0, phase, depth=depth, ramp_time=sea.ramp_time,
                     g=LES_GRAVITY, stretching="wheeler")
        return cls(tank, surface, spec.tp, spec.hs)

    def elevation(self, t, x):
        x = np.asarray(x, dtype=float)
        return self.waves.elevation(x, np.zeros_like(x), np.broadcast_to(np.asarray(t, float), x.shape))

    def velocity(self, t, x, z):
        """(u, w) at height z (absolute) under the sea at x, the surface value above the surface."""
        z = np.atleast_1d(np.asarray(z, dtype=float))
        eta = float(np.asarray(self.elevation(t, float(x))))
        zz = np.minimum(z - self.z0, eta)
        pts = np.stack([np.full(zz.shape, float(x)), np.zeros(zz.shape), zz], axis=-1)
        v = self.waves.kinematics(pts, float(t)).velocity
        return v[..., 0], v[..., 2]


def wind_over_wave_inlet(wave, wind, x_inlet: float, surface: float = 0.0, z_faces=None):
    """An :class:`fowt.solver.boundary.Inlet`: the Stokes wave's kinematics (and its surface for the inflowing
    volume fraction) below the instantaneous surface at ``x_inlet``, the wind profile ``wind`` above it.

    With ``z_faces`` (the grid's), a cell is wet -- gets the water's velocity -- when its bottom face is below
    the surface: the inflowing water of a partly wet cell then moves with the wave, not with the wind (measured:
    with the cell centre deciding, the wind carried ~3x the wave's own volume flux of water in through the
    crests)."""
    from fowt.solver.boundary import Inlet

    zf = None if z_faces is None else np.asarray(z_faces, dtype=float)

    def bottom(z):
        if zf is None:
            return z
        k = np.clip(np.searchsorted(zf, z * (1 + 1e-12) + 1e-12, side="right") - 1, 0, zf.size - 2)
        return zf[k]

    def elevation(t):
        return surface + (wave.elevation(t, x_inlet) if wave is not None else 0.0)

    def surface_elevation(t, y):
        return elevation(t) + 0.0 * np.asarray(y)

    def velocity(t, x, y, z):
        z = np.asarray(z, dtype=float)
        ua = wind(t, x, y, z)[0]
        if wave is None:
            return ua + 0.0 * y, 0.0, 0.0
        uw, ww = wave.velocity(t, x_inlet, z)
        wet = bottom(z) <= elevation(t)
        return np.where(wet, uw, ua) + 0.0 * y, 0.0, np.where(wet, ww, 0.0) + 0.0 * y

    return Inlet(velocity=velocity, surface_elevation=surface_elevation)


def box_field(box, mean, t, x, y, z):
    """(u, v, w) of the turbulent box at broadcastable earth coordinates x, y, z at time t (Taylor, wind along
    +x), and the mean profile ``mean(t, x, y, z)`` outside the box's y-z grid (no turbulence there)."""
    x, y, z = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float), np.asarray(z, float))
    pts = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    out = box.velocity(pts, t, compiled=True)
    outside = (pts[:, 1] < box.y[0]) | (pts[:, 1] > box.y[-1]) | (pts[:, 2] < box.z[0]) | (pts[:, 2] > box.z[-1])
    if outside.any():
        m = np.broadcast_to(np.asarray(mean(t, pts[outside, 0], pts[outside, 1], pts[outside, 2])[0], float),
                            (int(outside.sum()),))
        out[outside] = 0.0
        out[outside, 0] = m
    return tuple(out[:, c].reshape(x.shape) for c in range(3))


def box_inflow(box, mean):
    """The LES inlet velocity(t, x, y, z) of a turbulent box (:class:`fowt.solver.boundary.Inlet`): the box at
    the inlet plane, tau = t - x_inlet / U (Taylor's frozen turbulence, as the engineering model samples it),
    trilinear; the mean profile outside the box's grid. Chosen over a forcing region upstream of the rotor:
    the inlet plane needs no extra source term or its own divergence cleaning (the solver's projection makes
    the interior divergence-free and the outlet flux correction balances the inlet's fluctuating mass flux),
    costs one lookup per inlet face per flow step, and the resolved part of the box convects to the rotor
    with the LES's own dynamics (the scales below ~2 cells are lost on the way, as in any LES inflow)."""

    def velocity(t, x, y, z):
        return box_field(box, mean, t, x, y, z)

    return velocity
