"""Numerical settings of the built-in LES flow model (``les.yaml``): :class:`LESSettings`, the YAML loader
(:func:`load_les_settings`, :func:`case_settings`), the memory estimate that refuses a grid that will not fit
(:func:`check_les_memory`) and the checks of the free-surface settings."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fowt.errors import InputError

#: domain of the reference study (m) for its rotor diameter (m)
REFERENCE_DOMAIN = (784.0, 384.0, 504.0)
REFERENCE_DIAMETER = 126.0
#: inlet-to-rotor distance in rotor diameters
ROTOR_FROM_INLET_D = 2.0
#: wake length of the default box, rotor to the start of the outlet sponge, in rotor diameters: 8 D for the
#: wake post-processing (x/D = 1..8) plus half a diameter for the floating rotor's mean surge (~20-30 m)
WAKE_LENGTH_D = 8.5


@dataclass(frozen=True)
class LESSettings:
    """Numerical settings of the LES flow model.

    cells_per_radius: R / dx (uniform dx = dy; dz the same in the fine band around the rotor);
    eps_factor: minimum Gaussian width in local cell sizes; smagorinsky: Cs; scheme: 'ab2' (one pressure solve
    per step; the actuator line's tip-crossing limit keeps its Courant number far below the AB2 limit) or
    'rk3'; safety: fraction of the solver's stable dt for sub-steps; stretch: geometric growth of dz above the
    fine band (1 = uniform); sponge_length_d: relaxation layer before the outlet (rotor diameters; 0 = none);
    average_start: time (s) from which time averages are accumulated (None: never); fllc: the filtered
    lifting-line correction at the blade points (coupled loop); fllc_relaxation: its under-relaxation; cutoff:
    kernel truncation radius in eps (3: 0.04 % of the kernel's mass lies beyond, restored by re-normalisation);
    flow_dt: the flow's own step when it is longer than the coupling step (multi-rate coupling); None: the time
    in which the blade tip crosses one cell at the case's rotor speed, dx / (Omega R) (for a case; the flow
    advances every coupling step when that is shorter than the coupling step); 0: every coupling step;
    domain_length_d: box length (inlet to outlet) in rotor diameters (None: the rotor ``ROTOR_FROM_INLET_D`` = 2 D
    from the inlet, ``WAKE_LENGTH_D`` = 8 D of wake before the outlet sponge, then the sponge); span_eps: the
    blade forces are spread with the line kernel (:func:`fowt.alm.projection.line_kernel`), eps = eps_factor dx
    across the blade and span_eps x dx along it (None: the isotropic kernel; validated: docs/les.md).

    Free surface (two-phase VOF, off by default): free_surface: a water layer below the still-water level with
    the case's second-order Stokes wave or irregular sea entering at the inlet under the power-law wind (pressure='mg', the
    wave-accurate variable-density solve); water_depth_wavelengths: depth of the LES water layer in wavelengths
    (>= 0.5: deep water for the wave's kinematics; the bed is a slip plane); surface_cells_per_height: dz at
    the surface = wave height / this (capped at dx); surface_stretch: geometric growth of dz away from the
    surface band (above to dx, below to 4 dx); wave_sponge_wavelengths: the outlet relaxation layer is at least
    this many wavelengths long (and at least sponge_length_d), its rate at least 10 / T.
    """

    cells_per_radius: float = 8.0
    eps_factor: float = 2.0
    smagorinsky: float = 0.14
    scheme: str = "ab2"
    safety: float = 0.9
    stretch: float = 1.12
    sponge_length_d: float = 0.5
    average_start: float | None = None
    fllc: bool = True
    fllc_relaxation: float = 0.3
    cutoff: float = 3.0
    flow_dt: float | None = None
    domain_length_d: float | None = None
    span_eps: float | None = 0.5
    free_surface: bool = False
    water_depth_wavelengths: float = 0.5
    surface_cells_per_height: float = 4.0
    surface_stretch: float = 1.3
    wave_sponge_wavelengths: float = 1.5


#: peak memory of the LES per stored cell (ghost layers included), bytes: 286 measured with tracemalloc for the
#: single-phase NREL 5-MW box at cells_per_radius 8 (213 k cells, time averages on, one spread, two steps and a
#: sample), rounded up to 320; the two-phase VOF solver holds about ten more fields (volume fraction, density,
#: viscosity and their VOF work arrays): 400
LES_BYTES_PER_CELL = {False: 320, True: 400}


def available_memory() -> int | None:
    """Memory the process can still take, bytes: MemAvailable of /proc/meminfo (Linux), else free physical
    pages (POSIX sysconf), else None (unknown)."""
    import os

    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return int(os.sysconf("SC_AVPHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return None


def check_les_memory(grid, st: "LESSettings", file: str | None = None, available: int | None = None) -> int:
    """Estimate the LES's memory before allocating it and refuse a grid that will not fit; returns the estimate
    (bytes). available: bytes free (default :func:`available_memory`)."""
    cells = int(np.prod(grid.padded, dtype=np.int64))
    need = cells * LES_BYTES_PER_CELL[bool(st.free_surface)]
    free = available_memory() if available is None else int(available)
    if free is not None and need > free:
        nx, ny, nz = grid.shape
        raise InputError("cells_per_radius", st.cells_per_radius,
                         f"a grid that fits in memory: {nx} x {ny} x {nz} = {nx * ny * nz:.3g} cells need about "
                         f"{need / 2**30:.3g} GiB, {free / 2**30:.3g} GiB available", file=file,
                         hint="lower cells_per_radius or the domain size in les.yaml")
    return need


def validate_free_surface_settings(st: LESSettings, file: str | None = None) -> None:
    """InputError naming the field, value and what was expected for a bad free-surface setting."""
    if not isinstance(st.free_surface, bool):
        raise InputError("free_surface", st.free_surface, "true or false", file=file)
    for name in ("water_depth_wavelengths", "surface_cells_per_height", "surface_stretch",
                 "wave_sponge_wavelengths"):
        v = getattr(st, name)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v):
            raise InputError(name, v, "a finite number", file=file)
    if not float(st.water_depth_wavelengths) >= 0.5:
        raise InputError("water_depth_wavelengths", st.water_depth_wavelengths,
                         "a water-layer depth >= 0.5 wavelengths (deep water for the wave kinematics)", file=file)
    if not float(st.surface_cells_per_height) >= 1.0:
        raise InputError("surface_cells_per_height", st.surface_cells_per_height,
                         "at least 1 cell per wave height (4-8 to carry the wave)", file=file)
    if not 1.0 < float(st.surface_stretch) <= 1.5:
        raise InputError("surface_stretch", st.surface_stretch, "a growth factor of dz in (1, 1.5]", file=file)
    if not float(st.wave_sponge_wavelengths) >= 0.0:
        raise InputError("wave_sponge_wavelengths", st.wave_sponge_wavelengths,
                         "a sponge length >= 0 wavelengths (1-2 absorb the wave)", file=file)


SETTINGS_FILE = "les.yaml"


def load_les_settings(path, defaults: dict | None = None) -> LESSettings:
    """LES settings from a YAML mapping of :class:`LESSettings` fields (unknown keys rejected naming the nearest);
    ``defaults``: values of the fields the file does not set (a case's: time averages over its second half)."""
    import dataclasses
    import difflib
    from pathlib import Path

    import yaml

    from fowt.cases.case import load_yaml

    p = Path(path)
    try:
        data = load_yaml(p.read_text(), file=str(p)) or {}
    except yaml.YAMLError as exc:
        raise InputError("les settings", None, "valid YAML", file=str(p), hint=str(exc)[:160]) from None
    if not isinstance(data, dict):
        raise InputError("les settings", type(data).__name__, "a mapping of LES settings", file=str(p))
    names = [f.name for f in dataclasses.fields(LESSettings)]
    for key in data:
        if key not in names:
            near = difflib.get_close_matches(str(key), names, n=1)
            raise InputError(str(key), data[key], f"one of {', '.join(names)}", file=str(p),
                             hint=f"unknown key; did you mean '{near[0]}'?" if near else "unknown key")
    st = LESSettings(**{**(defaults or {}), **data})
    if st.scheme not in ("ab2", "rk3"):
        raise InputError("scheme", st.scheme, "'ab2' or 'rk3'", file=str(p))
    if not st.cells_per_radius > 0 or not st.eps_factor > 0:
        raise InputError("cells_per_radius/eps_factor", (st.cells_per_radius, st.eps_factor), "positive values",
                         file=str(p))
    validate_free_surface_settings(st, file=str(p))
    if st.domain_length_d is not None and not float(st.domain_length_d) > ROTOR_FROM_INLET_D + 1.0:
        raise InputError("domain_length_d", st.domain_length_d,
                         f"a box length in rotor diameters > {ROTOR_FROM_INLET_D + 1.0:g} (the rotor sits "
                         f"{ROTOR_FROM_INLET_D:g} D from the inlet)", file=str(p))
    return st


def case_settings(case) -> LESSettings:
    """The LES settings of a case: ``les.yaml`` beside its case file if there is one, over the defaults (time
    averages over the second half of the run unless the file sets ``average_start``)."""
    from pathlib import Path

    defaults = {"average_start": 0.5 * case.duration}
    if case.file:
        p = Path(case.file).parent / SETTINGS_FILE
        if p.is_file():
            return load_les_settings(p, defaults)
    return LESSettings(**defaults)
