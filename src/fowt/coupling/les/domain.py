"""The LES domain of a case: the box (the reference study's cross-section scaled by the rotor diameter), its
z faces (fine around the rotor and, two-phase, at the sea surface; stretched elsewhere), boundaries, sponge and
solver (:func:`build_les_flow`, :func:`flow_model_for_case`; see :mod:`fowt.coupling.les`)."""

from __future__ import annotations

import math

import numpy as np

from fowt.coupling.fllc import LoopCorrection
from fowt.coupling.les.flow import LESFlow
from fowt.coupling.les.inflow import box_field, box_inflow, case_wave, wind_over_wave_inlet
from fowt.coupling.les.settings import (REFERENCE_DIAMETER, REFERENCE_DOMAIN, ROTOR_FROM_INLET_D, SETTINGS_FILE,
                                        WAKE_LENGTH_D, LESSettings, case_settings, check_les_memory,
                                        validate_free_surface_settings)
from fowt.errors import InputError


def _z_faces(z0: float, z1: float, h: float, fine_top: float, stretch: float) -> np.ndarray:
    """Uniform h from z0 to fine_top, then geometric growth by ``stretch`` (capped at 4 h) up to z1."""
    n_fine = max(1, int(math.ceil((fine_top - z0) / h - 1e-9)))
    zf = list(z0 + h * np.arange(n_fine + 1))
    d = h
    while zf[-1] < z1 - 1e-9:
        d = min(d * stretch, 4.0 * h) if stretch > 1 else h
        zf.append(zf[-1] + d)
    zf = np.array(zf)
    if zf.size > n_fine + 2 and (zf[-1] - z1) > 0.5 * (zf[-1] - zf[-2]):
        zf = zf[:-1]
    # squeeze the stretched part so the top is exactly z1
    top = zf[n_fine:]
    if top.size > 1:
        zf[n_fine:] = top[0] + (top - top[0]) * (z1 - top[0]) / (top[-1] - top[0])
    else:   # the fine band reaches the top (fine_top = z1): its last cell ends at z1
        zf[-1] = z1
    return zf


def _z_faces_centred(zc: float, z0: float, z1: float, h: float, half: float, stretch: float) -> np.ndarray:
    """Uniform h in zc +- half (whole cells), geometric growth by ``stretch`` (capped at 4 h) towards z0 and z1."""
    up = _z_faces(zc, z1, h, min(zc + half, z1), stretch)
    down = zc - _z_faces(0.0, zc - z0, h, min(half, zc - z0), stretch)
    return np.concatenate([down[::-1], up[1:]])


def _growth(d0: float, d_max: float, ratio: float, length: float | None = None, until: float | None = None):
    """Spacings growing geometrically from d0 * ratio by ``ratio`` (capped at d_max): either until they reach
    ``until`` (returned unscaled) or summing to ``length`` exactly (the last cells rescaled, as in
    :func:`fowt.solver.grid.stretched_faces`)."""
    out, d = [], d0
    if until is not None:
        while d * ratio < until * (1 - 1e-9):
            d *= ratio
            out.append(d)
        return np.array(out)
    total = 0.0
    while total < length - 1e-9 * max(1.0, length):
        d = min(d * ratio, d_max)
        out.append(d)
        total += d
    out = np.array(out)
    if out.size > 1 and (total - length) > 0.5 * out[-1]:
        out = out[:-1]
    return out * (length / out.sum())


def free_surface_z_faces(depth: float, top: float, h: float, dz_s: float, band: float, fine_top: float,
                         stretch: float, surface_stretch: float, surface: float = 0.0) -> np.ndarray:
    """z faces of the two-phase domain: uniform ``dz_s`` in surface +- ``band`` (whole cells), growing by
    ``surface_stretch`` downwards to at most 4 h at the bed (surface - ``depth``) and upwards to h, then
    uniform h to ``fine_top`` (the rotor) and growing by ``stretch`` (at most 4 h) to ``top``."""
    n_b = max(1, int(math.ceil(band / dz_s - 1e-9)))
    zb = surface + dz_s * np.arange(-n_b, n_b + 1)
    down = _growth(dz_s, 4.0 * h, surface_stretch, length=zb[0] - (surface - depth))
    up = _growth(dz_s, h, surface_stretch, until=h)
    z_lo = zb[0] - np.cumsum(down)[::-1]
    z_tr = zb[-1] + np.cumsum(up)
    z_start = z_tr[-1] if z_tr.size else zb[-1]
    upper = _z_faces(z_start, top, h, max(fine_top, z_start + h), stretch)
    zf = np.concatenate([z_lo, zb, z_tr, upper[1:]])
    zf[0] = surface - depth
    return zf


def build_les_flow(turbine, *, wind_speed: float, shear_exponent: float = 0.14, reference_height: float = 90.0,
                   rho: float = 1.225, nu: float = 1.5e-5, settings: LESSettings | None = None,
                   domain: tuple[float, float, float] | None = None, x0: float | None = None,
                   hub: tuple[float, float, float] | None = None, uniform: bool = False,
                   surface: float = 0.0, n_points: int | None = None,
                   fine_half_height: float | None = None, waves=None,
                   settings_file: str | None = None, box=None) -> LESFlow:
    """An :class:`LESFlow` for ``turbine``: domain (lx, ly, lz) in m (default: the reference study's, scaled by
    the rotor diameter), inlet at ``x0`` (default 2 D upstream of the rotor), slip bottom at ``surface``.

    ``uniform``: uniform inflow and a box centred on the hub (slip on all four sides) instead of the sea-surface
    setup (for the rotor validation); with ``fine_half_height`` (m) its z spacing is dx only within hub +- that
    height and grows by ``settings.stretch`` per cell (to at most 4 dx) above and below (a tall, cheap box: less
    blockage). ``n_points``: actuator points per blade of the loop (for the in-model filtered lifting-line
    correction, ``settings.fllc``).

    ``settings.free_surface``: a two-phase domain (:func:`_free_surface_flow`) with ``waves`` (the case's
    :class:`fowt.cases.case.WaveSpec`: kind, period, amplitude, ramp) entering at the inlet.

    ``box``: a turbulent wind box (:class:`fowt.wind.box.WindBox`), first conditioned for this grid
    (:func:`fowt.wind.resolve.les_inflow_box`: solenoidal, filtered to the resolvable scales, its u variance
    restored), entering through the inlet plane (:func:`box_inflow`); the initial field is the same box
    convected through the domain (Taylor); the outlet sponge relaxes to the mean profile."""
    from fowt.solver.boundary import Boundaries, Inlet, Outlet, Slip
    from fowt.solver.flow import FlowSolver, Sponge
    from fowt.solver.grid import Grid
    from fowt.solver.inflow import power_law_wind
    from fowt.wind.resolve import les_inflow_box

    st = settings or LESSettings()
    validate_free_surface_settings(st)
    if st.free_surface and uniform:
        raise InputError("free_surface", True, "false for the uniform-inflow box (no sea surface)")
    R = float(turbine.geometry.tip_radius)
    D = 2.0 * R
    scale = D / REFERENCE_DIAMETER
    lx, ly, lz = domain if domain is not None else tuple(scale * v for v in REFERENCE_DOMAIN)
    if domain is None:
        lx = float(st.domain_length_d) * D if st.domain_length_d is not None else \
            (ROTOR_FROM_INLET_D + WAKE_LENGTH_D) * D + _sponge_length(st, D, waves, surface)
    h = R / float(st.cells_per_radius)
    if hub is None:
        hub = (0.0, 0.0, float(turbine.hub_height) if hasattr(turbine, "hub_height") else reference_height)
    hx, hy, hz = (float(v) for v in hub)
    x_start = hx - ROTOR_FROM_INLET_D * D if x0 is None else float(x0)
    nx = max(4, int(round(lx / h)))
    ny = max(4, int(round(ly / h)))
    if uniform and fine_half_height is not None:
        zf = _z_faces_centred(hz, hz - 0.5 * lz, hz + 0.5 * lz, h, float(fine_half_height), st.stretch)
        y0 = hy - 0.5 * ny * h
    elif uniform:
        z0 = hz - 0.5 * lz
        nz = max(4, int(round(lz / h)))
        zf = z0 + h * np.arange(nz + 1)
        y0 = hy - 0.5 * ny * h
    elif st.free_surface:
        wave = case_wave(waves, st, surface, x_start)
        fs = _free_surface_geometry(wave, st, h, surface)
        zf = free_surface_z_faces(fs["depth"], surface + lz, h, fs["dz_surface"], fs["band"],
                                  min(surface + lz, hz + 1.5 * R), st.stretch, st.surface_stretch, surface)
        y0 = hy - 0.5 * ny * h
    else:
        z0 = surface
        fine_top = min(z0 + lz, hz + 1.5 * R)
        zf = _z_faces(z0, z0 + lz, h, fine_top, st.stretch)
        y0 = hy - 0.5 * ny * h
    grid = Grid(nx, ny, nx * h, ny * h, zf, x_start, y0)
    check_les_memory(grid, st, file=settings_file)
    if box is not None:     # the box as this grid carries it: solenoidal, resolvable scales, variance restored
        box = les_inflow_box(box, h, surface, float(wind_speed) if uniform else
                             power_law_wind(float(wind_speed), float(reference_height), float(shear_exponent), surface))
    if st.free_surface:
        return _free_surface_flow(turbine, grid, st, wave, fs, wind_speed=wind_speed,
                                  shear_exponent=shear_exponent, reference_height=reference_height, rho=rho, nu=nu,
                                  surface=surface, n_points=n_points, D=D, box=box)
    if uniform:
        u0 = float(wind_speed)

        def inflow(t, x, y, z):
            return u0 + 0.0 * np.asarray(y) * np.asarray(z), 0.0, 0.0
    else:
        inflow = power_law_wind(float(wind_speed), float(reference_height), float(shear_exponent), surface)
    mean_inflow = inflow
    if box is not None:
        inflow = box_inflow(box, inflow)
    bc = Boundaries(grid, **{"x-": Inlet(inflow), "x+": Outlet(), "y-": Slip(), "y+": Slip(), "z-": Slip(),
                             "z+": Slip()})
    sponge = None
    if st.sponge_length_d > 0:
        x_end = x_start + nx * h
        length = min(st.sponge_length_d * D, 0.3 * nx * h)
        # relaxation rate: a few e-foldings while the flow crosses the layer
        sponge = Sponge(x_start=x_end - length, x_end=x_end, rate=3.0 * max(wind_speed, 1.0) / length,
                        velocity=mean_inflow)
    solver = FlowSolver(grid, bc, nu=nu, rho=rho, smagorinsky=st.smagorinsky, sponge=sponge, scheme=st.scheme)
    if box is None:
        solver.set_velocity(u=lambda x, y, z: inflow(0.0, x, y, z)[0] + 0.0 * x)
    else:   # the box convected through the domain at t = 0, projected divergence-free by set_velocity
        solver.set_velocity(*(lambda x, y, z, c=c: box_field(box, mean_inflow, 0.0, x, y, z)[c] for c in range(3)))
    fllc = None
    if st.fllc and n_points is not None:
        fllc = LoopCorrection(turbine, n_points, relaxation=st.fllc_relaxation)
    return LESFlow(solver, inflow=inflow, eps_factor=st.eps_factor, safety=st.safety,
                   average_start=st.average_start, fllc=fllc, cutoff=st.cutoff, flow_dt=st.flow_dt,
                   span_eps=st.span_eps)


#: sea water of the LES water layer (kg/m^3, OC3) and its kinematic viscosity (m^2/s)
RHO_SEA_WATER = 1025.0
NU_SEA_WATER = 1.0e-6


def _sponge_length(st: LESSettings, D: float, waves, surface: float) -> float:
    """The outlet sponge's length (m) in a box long enough for it (see :func:`_free_surface_flow`)."""
    length = st.sponge_length_d * D
    if st.free_surface and st.wave_sponge_wavelengths > 0:
        wave = case_wave(waves, st, surface)
        if wave is not None:
            length = max(length, st.wave_sponge_wavelengths * wave.wavelength)
    return length


def _free_surface_geometry(wave, st: LESSettings, h: float, surface: float) -> dict:
    """Water depth, surface dz and the half height of the fine surface band (1.5 amplitudes + one cell)."""
    if wave is None:
        return {"depth": 4.0 * h, "dz_surface": h, "band": h, "wavelength": None, "period": None}
    H = wave.height
    dz_s = min(h, H / float(st.surface_cells_per_height))
    return {"depth": wave.depth, "dz_surface": dz_s, "band": 0.75 * H + dz_s, "wavelength": wave.wavelength,
            "period": wave.period}


def _free_surface_flow(turbine, grid, st: LESSettings, wave, fs: dict, *, wind_speed, shear_exponent,
                       reference_height, rho, nu, surface, n_points, D, box=None) -> LESFlow:
    """The two-phase LES: water below ``surface`` (slip bed), the wave and wind at the inlet, convective
    outlet behind a sponge (velocity to the wind profile, fraction to still water), slip sides and top,
    pressure='mg' (multigrid-preconditioned CG of the variable-density equation: the split mode over-damps
    gravity waves at density ratio 1000, docs/solver.md)."""
    from fowt.solver.boundary import Boundaries, Outlet, Slip
    from fowt.solver.flow import FlowSolver, Sponge, TwoPhase
    from fowt.solver.inflow import power_law_wind

    wind = power_law_wind(float(wind_speed), float(reference_height), float(shear_exponent), surface)
    inlet = wind_over_wave_inlet(wave, box_inflow(box, wind) if box is not None else wind, grid.x0, surface,
                                 z_faces=grid.zf)
    bc = Boundaries(grid, **{"x-": inlet, "x+": Outlet(), "y-": Slip(), "y+": Slip(), "z-": Slip(),
                             "z+": Slip()})
    lx = grid.lx
    length = st.sponge_length_d * D
    rate = 3.0 * max(wind_speed, 1.0) / max(length, 1e-9)
    if wave is not None and st.wave_sponge_wavelengths > 0:
        length = max(length, st.wave_sponge_wavelengths * fs["wavelength"])
        rate = max(3.0 * max(wind_speed, 1.0) / length, 10.0 / fs["period"])
    sponge = None
    if length > 0:
        length = min(length, 0.3 * lx)
        x_end = grid.x0 + lx
        sponge = Sponge(x_start=x_end - length, x_end=x_end, rate=rate, velocity=wind,
                        still_water_level=float(surface))
    tp = TwoPhase(rho_liquid=RHO_SEA_WATER, rho_gas=float(rho), mu_liquid=RHO_SEA_WATER * NU_SEA_WATER,
                  mu_gas=float(rho) * float(nu))
    # eddy viscosity at the air's density: the LES is of the air; with the mixture density ~1000 nu_t of water
    # viscosity lands on the sheared interface's stress edges, divided there by the air's face density
    # (measured: the coupled case blew up in its first step, |u| 14 -> 5e9 m/s); the water side's eddy
    # viscosity does not matter for the wind
    solver = FlowSolver(grid, bc, rho=float(rho), nu=float(nu), two_phase=tp, smagorinsky=st.smagorinsky,
                        gravity=(0.0, 0.0, -9.81), sponge=sponge, scheme=st.scheme, pressure="mg",
                        eddy_density="gas")
    solver.set_fraction(lambda x, y, z: z < surface)
    solver.set_velocity(u=lambda x, y, z: wind(0.0, x, y, z)[0] + 0.0 * x)
    solver.hydrostatic_pressure()
    fllc = None
    if st.fllc and n_points is not None:
        fllc = LoopCorrection(turbine, n_points, relaxation=st.fllc_relaxation)
    flow = LESFlow(solver, inflow=wind, eps_factor=st.eps_factor, safety=st.safety,
                   average_start=st.average_start, fllc=fllc, cutoff=st.cutoff, flow_dt=st.flow_dt,
                   surface=float(surface), span_eps=st.span_eps)
    flow.wave = wave
    return flow


def flow_model_for_case(case, turbine, settings: LESSettings | None = None) -> LESFlow:
    """``model: les``: the built-in LES flow model for ``case`` (see the module docstring)."""
    if case.wind.direction != 0.0:
        raise InputError("wind.direction_deg", np.rad2deg(case.wind.direction),
                         "0 for the built-in LES (its inlet is the x- side)")
    st = settings or case_settings(case)
    if st.flow_dt is None:
        import dataclasses

        R = float(turbine.geometry.tip_radius)
        omega = max(float(case.control.rotor_speed), 1e-6)
        tip = (R / st.cells_per_radius) / (omega * R)
        st = dataclasses.replace(st, flow_dt=tip if tip >= 2 * case.dt else 0.0)
    if st.flow_dt == 0.0:
        import dataclasses

        st = dataclasses.replace(st, flow_dt=None)
    hub_height = _hub_height(turbine)
    box = None
    if case.wind.turbulent:
        from fowt.cases.turbulence import box_for_case

        box = box_for_case(case, turbine)
    settings_file = None
    if case.file:
        from pathlib import Path

        p = Path(case.file).parent / SETTINGS_FILE
        settings_file = str(p) if p.is_file() else None
    return build_les_flow(turbine, wind_speed=case.wind.speed, shear_exponent=case.wind.shear_exponent,
                          reference_height=case.wind.reference_height, rho=case.aero.rho_air, settings=st,
                          hub=(0.0, 0.0, hub_height), n_points=case.aero.n_points,
                          waves=case.waves if st.free_surface else None, settings_file=settings_file, box=box)


def _hub_height(turbine) -> float:
    g = turbine.geometry
    for name in ("hub_height",):
        if hasattr(g, name):
            return float(getattr(g, name))
    if hasattr(turbine, "hub_height"):
        return float(turbine.hub_height)
    return 90.0
