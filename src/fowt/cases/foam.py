"""OpenFOAM case writing for a coupled fowt run (every dictionary through foamlib).

:func:`write_foam_case` turns a :class:`FoamCaseSpec` into a complete case directory: blockMesh box (the
reference study's 784 x 384 x 504 m, times ``scale``), topoSet + refineMesh refinement around rotor and wake
(and the free surface for VOF), LES (Smagorinsky), PIMPLE, the single-phase (pimpleFoam) or VOF (interFoam,
setFields, StokesII wave inlet of the waves library, shallow-water absorption at the outlet) variant,
function objects (probes at the monitor point, fieldAverage mean + variance, Q), the fowt actuator-line
fvOption, decomposeParDict and the Allrun / Allrun.pre scripts.

Everything that depends on the OpenFOAM release (file names, keyword spellings, BC and model names) is in
:class:`Dialect`; :data:`ESI_V1912` is the one the Debian package ships. A newer ESI release or a
Foundation release is a new Dialect instance, not edits scattered through the writer.

Frame: x downwind, y to port, z up; the rotor apex is at x = y = 0, z = hub height; z = 0 is still water.
"""

from __future__ import annotations

import math
import os
import stat
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from fowt.errors import InputError

#: the reference study's domain (m): length (x), width (y), height (z)
REFERENCE_DOMAIN = (784.0, 384.0, 504.0)

#: distance (m) of the inflow monitor point upstream of the rotor apex, along the wind
MONITOR_UPSTREAM = 10.0


def monitor_point(apex, wind_direction) -> np.ndarray:
    """The inflow monitor point: ``MONITOR_UPSTREAM`` upstream of the rotor apex along the wind direction
    (unit vector). The one definition used by the coupled loop and by the OpenFOAM probes."""
    w = np.asarray(wind_direction, dtype=float)
    return np.asarray(apex, dtype=float) - MONITOR_UPSTREAM * w / np.linalg.norm(w)


# --------------------------------------------------------------------------------------------- release dialect


@dataclass(frozen=True)
class Dialect:
    """Version-specific spellings of an OpenFOAM release."""

    name: str
    turbulence_file: str = "turbulenceProperties"      # Foundation >= 8: momentumTransport
    les_model_key: str = "LESModel"                     # Foundation >= 8: model
    fvoptions_location: str = "constant"                # where fvOptions is read from
    fvoption_coeffs_subdict: bool = True                # v1912 reads <type>Coeffs
    wave_velocity_bc: str = "waveVelocity"
    wave_alpha_bc: str = "waveAlpha"
    wave_inlet_model: str = "StokesII"
    wave_outlet_model: str = "shallowWaterAbsorption"
    alpha_name: str = "alpha.water"
    function_libs: dict = field(default_factory=lambda: {
        "probes": "sampling", "fieldAverage": "fieldFunctionObjects", "Q": "fieldFunctionObjects"})
    banner_version: float = 2.0

    def fvoption_entry(self, coeffs: dict) -> dict:
        body = {"type": "fowtActuatorSource", "active": True}
        if self.fvoption_coeffs_subdict:
            body["fowtActuatorSourceCoeffs"] = coeffs
        else:
            body.update(coeffs)
        return body


ESI_V1912 = Dialect("ESI OpenFOAM v1912 (Debian openfoam 1912.200626)")
DIALECTS = {"esi-v1912": ESI_V1912}


# --------------------------------------------------------------------------------------------- specification


@dataclass(frozen=True)
class FoamCaseSpec:
    """What the OpenFOAM case of a coupled run needs. SI units, radians; rpm/deg only in YAML files."""

    variant: str = "single"            # "single" (pimpleFoam) or "vof" (interFoam)
    turbine: str = "nrel5mw"
    hub_height: float = 90.0           # m, rotor apex elevation above still water
    rotor_radius: float = 63.0         # m
    wind_speed: float = 11.4           # m/s, inflow along +x at reference_height
    shear_exponent: float = 0.0        # power law u(z) = wind_speed (z / reference_height)^alpha at the inlet
    reference_height: float = 90.0     # m
    rotor_speed: float = 12.1 * math.pi / 30   # rad/s
    pitch: float = 0.0                 # rad
    scale: float = 1.0                 # multiplies the reference domain
    domain_length: float = 0.0         # m, along the wind; 0: scale x the reference 784 m (a quarter upstream)
    domain_box: tuple = ()             # m, ((x0, y0, z0), (x1, y1, z1)); overrides scale and domain_length
    actuator: bool = True              # False: a bare flow case (no actuator-line fvOption, no adapter library)
    cell_size: float = 16.0            # m, background (blockMesh) cell size
    rotor_refinement: int = 1          # refineMesh levels in the rotor/wake box
    surface_refinement: int = 1        # refineMesh levels around the free surface (VOF)
    wake_length: float = 3.0           # refinement box length downstream, rotor diameters
    dt: float = 0.05                   # s, fixed CFD step
    n_steps: int = 20
    write_interval: int = 10           # steps between written fields = fowt's checkpoint interval
    average_start: float = 0.0         # s, start of the fieldAverage means (UMean, UPrime2Mean); 0: from t = 0
    keep_writes: int = 3               # time directories OpenFOAM keeps (purgeWrite); restart needs the last
    eps: float = 0.0                   # m, Gaussian width; 0: twice the finest cell size
    cutoff: float = 3.0                # kernel truncation in eps
    rho_air: float = 1.225
    nu_air: float = 1.5e-5
    rho_water: float = 1025.0
    nu_water: float = 1.0e-6
    wave_height: float = 2.0           # m (VOF)
    wave_period: float = 8.0           # s (VOF)
    wave_ramp: float = 0.0             # s, start-up ramp of the wave inlet (VOF); 0: one wave period
    # irregular sea (VOF): ((height m, period s, phase rad), ...) of the case's JONSWAP / PM components, written
    # as interFoam's irregularMultiDirectional inlet; phases refer to x = 0 in water of wave_depth (the case's),
    # shifted at writing so the inlet elevation equals the case sea's there. Empty: the regular StokesII wave
    wave_components: tuple = ()
    wave_depth: float = 0.0            # m, depth the component phases refer to; 0: the CFD water depth
    water_fraction: float = 0.25       # part of the domain height below still water (VOF)
    monitor_point: tuple = ()          # m; empty: the coupled loop's, MONITOR_UPSTREAM upstream of the apex
    n_procs: int = 1
    decomposition: str = "simple"      # simple | hierarchical (Debian's scotch is a stub)
    decomposition_n: tuple = ()        # (nx, ny, nz) ranks per axis; empty: x first, then y
    transport: str = "file"            # file | socket
    timeout: float = 60.0              # s, every exchange wait
    smagorinsky_ck: float = 0.094
    smagorinsky_ce: float = 1.048
    dialect: str = "esi-v1912"

    def __post_init__(self):
        if self.variant not in ("single", "vof"):
            raise InputError("variant", self.variant, "'single' (pimpleFoam) or 'vof' (interFoam)")
        for name in ("hub_height", "rotor_radius", "wind_speed", "scale", "cell_size", "dt", "rho_air",
                     "nu_air", "cutoff", "timeout", "wake_length", "wave_period"):
            if not float(getattr(self, name)) > 0:
                raise InputError(name, getattr(self, name), "a positive number")
        for name in ("n_steps", "write_interval", "n_procs", "keep_writes"):
            if int(getattr(self, name)) != getattr(self, name) or getattr(self, name) < 1:
                raise InputError(name, getattr(self, name), "a positive integer")
        for name in ("rotor_refinement", "surface_refinement"):
            if int(getattr(self, name)) != getattr(self, name) or not 0 <= getattr(self, name) <= 4:
                raise InputError(name, getattr(self, name), "an integer 0..4")
        if self.decomposition not in ("simple", "hierarchical"):
            raise InputError("decomposition", self.decomposition,
                             "'simple' or 'hierarchical' (Debian's scotch decomposition is a stub)")
        if self.transport not in ("file", "socket"):
            raise InputError("transport", self.transport, "'file' or 'socket'")
        if self.dialect not in DIALECTS:
            raise InputError("dialect", self.dialect, f"one of {sorted(DIALECTS)}")
        if not float(self.domain_length) >= 0:
            raise InputError("domain_length", self.domain_length, "a domain length >= 0 m (0: scale x 784 m)")
        if not 0.0 <= float(self.average_start) < self.n_steps * self.dt:
            raise InputError("average_start", self.average_start,
                             f"a start time of the time averages in [0, {self.n_steps * self.dt:g}) s (the run's end)")
        if not float(self.wave_ramp) >= 0:
            raise InputError("wave_ramp", self.wave_ramp, "a ramp time >= 0 s (0: one wave period)")
        comps = np.asarray(self.wave_components, dtype=float) if len(self.wave_components) else np.zeros((0, 3))
        if comps.ndim != 2 or comps.shape[1] != 3 or not np.isfinite(comps).all() or (comps[:, 0] < 0).any() \
                or (comps[:, 1] <= 0).any():
            raise InputError("wave_components", self.wave_components,
                             "rows of (height >= 0 m, period > 0 s, phase rad)")
        if not float(self.wave_depth) >= 0:
            raise InputError("wave_depth", self.wave_depth, "a depth >= 0 m (0: the CFD water depth)")
        if not 0.0 <= self.shear_exponent <= 1.0:
            raise InputError("shear_exponent", self.shear_exponent, "between 0 and 1")
        if not 0.05 <= self.water_fraction <= 0.6:
            raise InputError("water_fraction", self.water_fraction, "between 0.05 and 0.6")
        if self.domain_box:
            box = np.asarray(self.domain_box, dtype=float)
            if box.shape != (2, 3) or not np.all(box[1] > box[0]):
                raise InputError("domain_box", self.domain_box, "((x0, y0, z0), (x1, y1, z1)) with x1 > x0, "
                                 "y1 > y0, z1 > z0 (m)")
            if self.variant == "vof" and not box[0][2] < 0.0 < box[1][2]:
                raise InputError("domain_box", self.domain_box, "z0 < 0 < z1: still water at z = 0 inside")
        lo, hi = self.domain
        if not self.actuator:
            pass   # no rotor in the box: nothing to fit
        elif lo[2] > self.hub_height - self.rotor_radius - self.cell_size or (
                hi[2] < self.hub_height + self.rotor_radius + self.cell_size) or (
                hi[1] < self.rotor_radius + self.cell_size):
            raise InputError("scale", self.scale, f"a domain that holds the rotor (radius {self.rotor_radius} m, "
                             f"hub at {self.hub_height} m) with a cell to spare; domain {lo} .. {hi}")
        if self.decomposition_n and (len(self.decomposition_n) != 3 or min(self.decomposition_n) < 1):
            raise InputError("decomposition_n", self.decomposition_n, "three positive rank counts (nx, ny, nz)")
        if self.monitor_point and len(self.monitor_point) != 3:
            raise InputError("monitor_point", self.monitor_point, "three coordinates (m)")

    # -- geometry
    @property
    def domain(self) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) corners: a quarter of the length (``domain_length``, else ``scale`` x 784 m) upstream
        of the rotor, centred in y; single
        phase from the sea surface up, VOF with ``water_fraction`` of the height below still water."""
        if self.domain_box:
            box = np.asarray(self.domain_box, dtype=float)
            return box[0].copy(), box[1].copy()
        lx, ly, lz = (self.scale * d for d in REFERENCE_DOMAIN)
        if self.domain_length > 0:       # a longer (or shorter) box for the far wake, same cross-section
            lx = float(self.domain_length)
        z0 = -self.water_fraction * lz if self.variant == "vof" else 0.0
        return np.array([-0.25 * lx, -0.5 * ly, z0]), np.array([0.75 * lx, 0.5 * ly, z0 + lz])

    @property
    def cells(self) -> tuple[int, int, int]:
        lo, hi = self.domain
        return tuple(max(2, int(round((hi[i] - lo[i]) / self.cell_size))) for i in range(3))

    @property
    def finest_cell(self) -> float:
        return self.cell_size / 2 ** self.rotor_refinement

    @property
    def kernel_eps(self) -> float:
        return self.eps if self.eps > 0 else 2.0 * self.finest_cell

    @property
    def hub(self) -> np.ndarray:
        return np.array([0.0, 0.0, self.hub_height])

    @property
    def rotor_apex(self) -> np.ndarray:
        """Rotor apex at rest in the earth frame (m): the turbine's overhang along x (the actuator line puts the
        rotor there), ``hub_height`` in z."""
        from fowt.cases.presets import turbine as load_turbine

        try:
            x = float(load_turbine(self.turbine).geometry.hub_centre[0])
        except InputError:
            x = 0.0
        return np.array([x, 0.0, self.hub_height])

    @property
    def probe(self) -> np.ndarray:
        """Inflow monitor point: ``monitor_point``, else the coupled loop's (:func:`monitor_point`)."""
        if self.monitor_point:
            return np.asarray(self.monitor_point, dtype=float)
        return monitor_point(self.rotor_apex, [1.0, 0.0, 0.0])

    @property
    def probe_points(self) -> np.ndarray:
        """Monitor point, then wake points at 0.5 D and 1 D downstream (half a radius above the hub) and a
        point outside the wake (1.6 R above the hub at 0.5 D); points outside the domain are dropped."""
        r, h = self.rotor_radius, self.hub_height
        pts = [self.probe, [r, 0.0, h + 0.5 * r], [2 * r, 0.0, h + 0.5 * r], [r, 0.0, h + 1.6 * r]]
        lo, hi = self.domain
        return np.array([p for p in pts if np.all(np.asarray(p) > lo) and np.all(np.asarray(p) < hi)])

    @property
    def wave_ramp_time(self) -> float:
        """rampTime of the StokesII inlet (s): ``wave_ramp``, or one wave period when unset."""
        return self.wave_ramp if self.wave_ramp > 0 else self.wave_period

    @property
    def solver(self) -> str:
        return "interFoam" if self.variant == "vof" else "pimpleFoam"

    def with_(self, **changes) -> "FoamCaseSpec":
        return replace(self, **changes)


def spec_from_mapping(data: dict, file: str | None = None) -> FoamCaseSpec:
    """Case-file mapping -> spec; degrees and rpm at the edges (``rotor_speed_rpm``, ``pitch_deg``)."""
    data = dict(data or {})
    data = dict(data.get("foam", data))
    if "rotor_speed_rpm" in data:
        data["rotor_speed"] = float(data.pop("rotor_speed_rpm")) * math.pi / 30
    if "pitch_deg" in data:
        data["pitch"] = math.radians(float(data.pop("pitch_deg")))
    if "monitor_point" in data:
        data["monitor_point"] = tuple(float(v) for v in data["monitor_point"])
    if data.get("wave_components"):
        try:
            data["wave_components"] = tuple(tuple(float(v) for v in row) for row in data["wave_components"])
        except (TypeError, ValueError):
            raise InputError("wave_components", data["wave_components"], "rows of (height m, period s, phase rad)",
                             file=file) from None
    if data.get("domain_box"):
        try:
            data["domain_box"] = tuple(tuple(float(v) for v in corner) for corner in data["domain_box"])
        except (TypeError, ValueError):
            raise InputError("domain_box", data["domain_box"], "two corners of three coordinates (m)",
                             file=file) from None
    known = set(FoamCaseSpec.__dataclass_fields__)
    unknown = sorted(set(data) - known)
    if unknown:
        raise InputError(unknown[0], data[unknown[0]], f"one of {sorted(known | {'rotor_speed_rpm', 'pitch_deg'})}",
                         file=file)
    return FoamCaseSpec(**data)


def _read_yaml(p: Path) -> dict:
    import yaml

    try:
        data = yaml.safe_load(p.read_text()) or {}
    except yaml.YAMLError as exc:
        raise InputError("CASE", str(p), f"valid YAML ({exc})") from None
    if not isinstance(data, dict):
        raise InputError("CASE", type(data).__name__, "a mapping of case fields", file=str(p))
    return data


def spec_from_case(case, base: FoamCaseSpec | None = None) -> FoamCaseSpec:
    """The CFD side of a fowt :class:`~fowt.cases.case.Case`: turbine, wind, rotor speed and pitch, dt and
    duration, air density, and the wave height, period and ramp of its regular waves (mapped whatever the
    variant, so ``--variant vof`` applied afterwards still sees the case's sea state)."""
    from fowt.cases.presets import turbine as load_turbine

    base = base or FoamCaseSpec()
    turb = load_turbine(case.turbine_source)
    changes = dict(turbine=case.turbine_source, hub_height=float(turb.geometry.hub_height),
                   rotor_radius=float(turb.geometry.tip_radius), wind_speed=case.wind.speed,
                   rotor_speed=case.control.rotor_speed, pitch=case.control.pitch, dt=case.dt,
                   n_steps=case.n_steps, rho_air=case.aero.rho_air, shear_exponent=case.wind.shear_exponent,
                   reference_height=case.wind.reference_height,
                   write_interval=_checkpoint_steps(case))
    if case.waves.irregular:
        # the case's components (same seed: the same sea as the engineering model and the built-in LES); the
        # mesh's surface band and the default ramp follow Hs and Tp
        sea = case.waves.build()
        comps = tuple((2.0 * float(a), 2.0 * math.pi / float(w), float(p))
                      for a, w, p in zip(sea.amplitude, sea.omega, sea.phase))
        changes.update(wave_height=case.waves.hs, wave_period=case.waves.tp, wave_components=comps,
                       wave_depth=float(case.waves.depth), wave_ramp=max(float(case.waves.ramp), case.dt))
    elif case.waves.kind != "none" and case.waves.amplitude > 0:
        # a zero ramp means none: the waves library divides by rampTime, so one CFD step stands for it
        changes.update(wave_height=2 * case.waves.amplitude, wave_period=case.waves.period,
                       wave_ramp=max(float(case.waves.ramp), case.dt), wave_components=())
    return base.with_(**changes)


def _checkpoint_steps(case) -> int:
    """The case's checkpoint interval in CFD steps (fields are written only there): ``checkpoint_every`` over
    ``dt``, rounded, at least one step; ``checkpoint_every = 0`` (only at the end) gives the whole run."""
    every = float(case.output.checkpoint_every)
    n = int(case.n_steps)
    if every <= 0:
        return max(n, 1)
    return int(min(max(round(every / case.dt), 1), max(n, 1)))


def external_case(spec: FoamCaseSpec, case=None):
    """The fowt case ``fowt couple`` runs against this OpenFOAM case (``model: external``, the CFD's dt and
    duration, checkpoints at OpenFOAM's write interval). Without ``case``: the turbine of ``spec`` on a fixed
    foundation, rigid blades, controllers off (fixed rotor speed and pitch), uniform inflow like the inlet."""
    from dataclasses import replace as dc_replace

    from fowt.cases.case import (AeroSpec, Case, ControlSpec, PlatformSpec, StructureSpec,
                                 WindSpec)

    if case is None:
        case = Case(name="foam", turbine=spec.turbine,
                    wind=WindSpec(speed=spec.wind_speed, shear_exponent=spec.shear_exponent,
                                  reference_height=spec.reference_height),
                    control=ControlSpec(enabled=False, rotor_speed=spec.rotor_speed, pitch=spec.pitch),
                    platform=PlatformSpec(name="fixed"), structure=StructureSpec(elastic_blades=False),
                    aero=AeroSpec(n_points=30, rho_air=spec.rho_air))
    return case.replace(model="external", dt=spec.dt, duration=spec.n_steps * spec.dt,
                        wind=dc_replace(case.wind, speed=spec.wind_speed, shear_exponent=spec.shear_exponent,
                                        reference_height=spec.reference_height),
                        control=dc_replace(case.control, rotor_speed=spec.rotor_speed, pitch=spec.pitch),
                        output=dc_replace(case.output, checkpoint_every=spec.write_interval * spec.dt))


def load_spec(path: str | os.PathLike | None) -> tuple[FoamCaseSpec, object]:
    """CASE -> (spec, fowt Case or None). CASE is a fowt case directory or ``case.yaml`` (mapped with
    :func:`spec_from_case`; a ``foam.yaml`` next to it sets the CFD-only fields), a YAML file of spec fields
    (top level or under ``foam:``), or None (defaults)."""
    if path is None:
        return FoamCaseSpec(), None
    p = Path(path)
    if not p.exists():
        raise InputError("CASE", str(path), "an existing fowt case directory or YAML file")
    folder = p if p.is_dir() else p.parent
    base = FoamCaseSpec()
    if (folder / "foam.yaml").exists():
        base = spec_from_mapping(_read_yaml(folder / "foam.yaml"), file=str(folder / "foam.yaml"))
    case_file = p / "case.yaml" if p.is_dir() else p
    if p.is_file() and p.name == "foam.yaml":
        return base, None
    if not case_file.exists():
        raise InputError("CASE", str(path), "a fowt case directory (case.yaml) or a YAML file")
    data = _read_yaml(case_file)
    if "foam" in data:
        return spec_from_mapping(data, file=str(case_file)), None
    from fowt.cases.case import load_case

    case = load_case(case_file)
    return spec_from_case(case, base), case


# --------------------------------------------------------------------------------------------- writers


def _foamfile(path: Path, cls: str, obj: str, entries: dict, location: str | None = None) -> None:
    from foamlib import FoamFile

    path.parent.mkdir(parents=True, exist_ok=True)
    if path.exists():
        path.unlink()
    head = {"version": 2.0, "format": "ascii", "class": cls, "object": obj}
    if location:
        head["location"] = f'"{location}"'
    with FoamFile(path) as f:
        f["FoamFile"] = head
        for key, value in entries.items():
            f[key] = value


def _field(path: Path, cls: str, dims: dict, internal: Any, boundary: dict) -> None:
    from foamlib import DimensionSet, FoamFieldFile

    path.parent.mkdir(parents=True, exist_ok=True)
    if path.exists():
        path.unlink()
    with FoamFieldFile(path) as f:
        f["FoamFile"] = {"version": 2.0, "format": "ascii", "class": cls, "object": path.name}
        f.dimensions = DimensionSet(**dims)
        f.internal_field = internal
        f.boundary_field = boundary


def _vec(v) -> list[float]:
    return [float(x) for x in v]


def _block_mesh(spec: FoamCaseSpec) -> dict:
    lo, hi = spec.domain
    nx, ny, nz = spec.cells
    if spec.variant == "single":
        zs, nzs = [lo[2], hi[2]], [nz]
    else:  # split at one wave height above still water: water-side inlet/outlet patches below, air above
        dz = (hi[2] - lo[2]) / nz
        n_low = min(max(int(math.ceil((spec.wave_height - lo[2]) / dz - 1e-9)), 1), nz - 1)
        zs, nzs = [lo[2], lo[2] + n_low * dz, hi[2]], [n_low, nz - n_low]
    verts = []
    for z in zs:
        verts += [[lo[0], lo[1], z], [hi[0], lo[1], z], [hi[0], hi[1], z], [lo[0], hi[1], z]]
    blocks: list = []
    faces: dict[str, list] = {k: [] for k in ("inlet", "outlet", "inletWater", "outletWater", "inletAir",
                                              "outletAir", "sides", "bottom", "top")}
    for b, n in enumerate(nzs):
        o = 4 * b
        v = [o, o + 1, o + 2, o + 3, o + 4, o + 5, o + 6, o + 7]
        blocks += ["hex", v, [nx, ny, n], "simpleGrading", [1, 1, 1]]
        inlet, outlet = [o, o + 4, o + 7, o + 3], [o + 1, o + 2, o + 6, o + 5]
        if spec.variant == "single":
            faces["inlet"].append(inlet)
            faces["outlet"].append(outlet)
        else:
            faces["inletWater" if b == 0 else "inletAir"].append(inlet)
            faces["outletWater" if b == 0 else "outletAir"].append(outlet)
        faces["sides"] += [[o, o + 1, o + 5, o + 4], [o + 3, o + 7, o + 6, o + 2]]
    faces["bottom"].append([0, 3, 2, 1])
    t = 4 * len(nzs)
    faces["top"].append([t, t + 1, t + 2, t + 3])
    types = {"bottom": "wall" if spec.variant == "vof" else "patch"}
    boundary = [(name, {"type": types.get(name, "patch"), "faces": fl}) for name, fl in faces.items() if fl]
    return {"scale": 1, "vertices": verts, "blocks": blocks, "edges": [], "boundary": boundary,
            "mergePatchPairs": []}


def _refinement_boxes(spec: FoamCaseSpec) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """(name, lower, upper) of each refineMesh pass, coarse to fine; nested boxes shrink per level."""
    lo, hi = spec.domain
    r, d = spec.rotor_radius, 2 * spec.rotor_radius
    boxes = []
    for level in range(spec.rotor_refinement):
        grow = (spec.rotor_refinement - level) * spec.cell_size / 2 ** level
        blo = np.array([-0.5 * d - grow, -r - grow, spec.hub_height - r - grow])
        bhi = np.array([spec.wake_length * d + grow, r + grow, spec.hub_height + r + grow])
        boxes.append((f"rotor{level + 1}", np.maximum(blo, lo + 1e-6), np.minimum(bhi, hi - 1e-6)))
    if spec.variant == "vof":
        for level in range(spec.surface_refinement):
            band = 2 * spec.wave_height + spec.cell_size / 2 ** level
            boxes.append((f"surface{level + 1}", np.array([lo[0] - 1, lo[1] - 1, -band]),
                          np.array([hi[0] + 1, hi[1] + 1, band])))
    return boxes


def decomposition_for(spec: FoamCaseSpec, n: int) -> list[int]:
    """Ranks per axis for n ranks: ``spec.decomposition_n`` when it multiplies to n, else automatic."""
    if spec.decomposition_n and math.prod(spec.decomposition_n) == n:
        return [int(v) for v in spec.decomposition_n]
    return _decompose_n(n)


def _decompose_n(n: int) -> list[int]:
    """Split n ranks over x first (the long axis), then y: e.g. 2 -> (2 1 1), 4 -> (2 2 1), 6 -> (3 2 1)."""
    nx = max(f for f in range(1, n + 1) if n % f == 0 and f * f >= n and (n // f) <= f) if n > 1 else 1
    return [nx, n // nx, 1]


def _write_control_dict(spec: FoamCaseSpec, d: Dialect, root: Path) -> None:
    """system/controlDict: run times, writes and the function objects (probes, averages, Q, inlet water column)."""
    vof = spec.variant == "vof"
    end = spec.n_steps * spec.dt
    fields = ["U", "p_rgh" if vof else "p"] + ([d.alpha_name] if vof else [])
    functions = {
        "probes": {"type": "probes", "libs": [d.function_libs["probes"]], "writeControl": "timeStep",
                   "writeInterval": 1, "probeLocations": [_vec(p) for p in spec.probe_points], "fields": fields},
        "fieldAverage1": {"type": "fieldAverage", "libs": [d.function_libs["fieldAverage"]],
                          "writeControl": "writeTime", "restartOnRestart": False,
                          **({"timeStart": spec.average_start} if spec.average_start > 0 else {}),
                          "fields": [("U", {"mean": True, "prime2Mean": True, "base": "time"}),
                                     (fields[1], {"mean": True, "prime2Mean": True, "base": "time"})]},
        "Q1": {"type": "Q", "libs": [d.function_libs["Q"]], "writeControl": "writeTime"},
    }
    if vof:   # water column at the wave inlet: eta = integral(alpha dA) / width + z_bottom, every step
        functions["inletWaterColumn"] = {
            "type": "surfaceFieldValue", "libs": [d.function_libs["fieldAverage"]], "regionType": "patch",
            "name": "inletWater", "operation": "areaIntegrate", "fields": [d.alpha_name], "writeFields": False,
            "writeControl": "timeStep", "writeInterval": 1, "log": False}
    _foamfile(root / "system/controlDict", "dictionary", "controlDict", {
        "application": spec.solver, "libs": ['"libfowtFoamAdapter.so"'] if spec.actuator else [],
        "startFrom": "latestTime", "startTime": 0, "stopAt": "endTime", "endTime": end, "deltaT": spec.dt,
        "writeControl": "timeStep", "writeInterval": spec.write_interval, "purgeWrite": spec.keep_writes,
        "writeFormat": "binary", "writePrecision": 17, "writeCompression": False, "timeFormat": "general",
        "timePrecision": 12, "runTimeModifiable": False, "adjustTimeStep": False, "maxCo": 1.0,
        "maxAlphaCo": 1.0, "functions": functions}, location="system")


def _write_schemes_and_solution(spec: FoamCaseSpec, d: Dialect, root: Path) -> None:
    """system/fvSchemes and system/fvSolution (single-phase LES or VOF interFoam settings)."""
    vof = spec.variant == "vof"
    div = {"default": "none", "div(phi,U)": ("Gauss", "LUST", "grad(U)"),
           "div((nuEff*dev2(T(grad(U)))))": ("Gauss", "linear"), "div(phi,k)": ("Gauss", "limitedLinear", 1)}
    if vof:
        div = {"default": "none", "div(rhoPhi,U)": ("Gauss", "linearUpwind", "grad(U)"),
               "div(phi,alpha)": ("Gauss", "vanLeer"), "div(phirb,alpha)": ("Gauss", "linear"),
               "div(((rho*nuEff)*dev2(T(grad(U)))))": ("Gauss", "linear")}
    _foamfile(root / "system/fvSchemes", "dictionary", "fvSchemes", {
        "ddtSchemes": {"default": "backward" if not vof else "Euler"},
        "gradSchemes": {"default": ("Gauss", "linear")}, "divSchemes": div,
        "laplacianSchemes": {"default": ("Gauss", "linear", "corrected")},
        "interpolationSchemes": {"default": "linear"}, "snGradSchemes": {"default": "corrected"}},
        location="system")
    p = "p_rgh" if vof else "p"
    solvers = {
        p: {"solver": "GAMG", "smoother": "GaussSeidel", "tolerance": 1e-7, "relTol": 0.01},
        f"{p}Final": {"solver": "GAMG", "smoother": "GaussSeidel", "tolerance": 1e-8, "relTol": 0},
        '"(U|k)"': {"solver": "smoothSolver", "smoother": "symGaussSeidel", "tolerance": 1e-8, "relTol": 0.1},
        '"(U|k)Final"': {"solver": "smoothSolver", "smoother": "symGaussSeidel", "tolerance": 1e-8, "relTol": 0},
    }
    pimple = {"momentumPredictor": True, "nOuterCorrectors": 1, "nCorrectors": 2,
              "nNonOrthogonalCorrectors": 1}
    if vof:
        solvers[f'"{d.alpha_name}.*"'] = {"nAlphaCorr": 2, "nAlphaSubCycles": 1, "cAlpha": 1, "MULESCorr": True,
                                          "nLimiterIter": 3, "solver": "smoothSolver",
                                          "smoother": "symGaussSeidel", "tolerance": 1e-8, "relTol": 0}
        solvers['"pcorr.*"'] = {"solver": "PCG", "preconditioner": "DIC", "tolerance": 1e-6, "relTol": 0}
        pimple["momentumPredictor"] = False
    _foamfile(root / "system/fvSolution", "dictionary", "fvSolution", {"solvers": solvers, "PIMPLE": pimple},
              location="system")


def _write_mesh_dicts(spec: FoamCaseSpec, root: Path) -> list:
    """blockMeshDict, the topoSet/refineMesh pair of each refinement box and decomposeParDict; returns the boxes."""
    _foamfile(root / "system/blockMeshDict", "dictionary", "blockMeshDict", _block_mesh(spec), location="system")
    boxes = _refinement_boxes(spec)
    for name, blo, bhi in boxes:
        _foamfile(root / f"system/topoSetDict.{name}", "dictionary", "topoSetDict", {"actions": [
            {"name": name, "type": "cellSet", "action": "new", "source": "boxToCell",
             "box": (_vec(blo), _vec(bhi))}]}, location="system")
        _foamfile(root / f"system/refineMeshDict.{name}", "dictionary", "refineMeshDict", {
            "set": name, "coordinateSystem": "global",
            "globalCoeffs": {"tan1": [1, 0, 0], "tan2": [0, 1, 0]},
            "directions": ["tan1", "tan2", "normal"], "useHexTopology": True, "geometricCut": False,
            "writeMesh": False}, location="system")
    n = decomposition_for(spec, spec.n_procs)
    _foamfile(root / "system/decomposeParDict", "dictionary", "decomposeParDict", {
        "numberOfSubdomains": spec.n_procs, "method": spec.decomposition,
        "simpleCoeffs": {"n": n, "delta": 0.001},
        "hierarchicalCoeffs": {"n": n, "delta": 0.001, "order": "xyz"}}, location="system")
    return boxes


def _write_physics(spec: FoamCaseSpec, d: Dialect, root: Path) -> None:
    """Turbulence model, transport properties and, for VOF, gravity, wave boundary properties and setFields."""
    vof = spec.variant == "vof"
    les = {"simulationType": "LES", "LES": {
        d.les_model_key: "Smagorinsky", "turbulence": True, "printCoeffs": True, "delta": "cubeRootVol",
        "cubeRootVolCoeffs": {"deltaCoeff": 1},
        "SmagorinskyCoeffs": {"Ck": spec.smagorinsky_ck, "Ce": spec.smagorinsky_ce}}}
    _foamfile(root / f"constant/{d.turbulence_file}", "dictionary", d.turbulence_file, les, location="constant")
    if vof:
        _foamfile(root / "constant/transportProperties", "dictionary", "transportProperties", {
            "phases": ["water", "air"],
            "water": {"transportModel": "Newtonian", "nu": spec.nu_water, "rho": spec.rho_water},
            "air": {"transportModel": "Newtonian", "nu": spec.nu_air, "rho": spec.rho_air},
            "sigma": 0.07}, location="constant")
        from foamlib import DimensionSet

        _foamfile(root / "constant/g", "uniformDimensionedVectorField", "g", {
            "dimensions": DimensionSet(length=1, time=-2), "value": [0, 0, -9.81]}, location="constant")
        _foamfile(root / "constant/waveProperties", "dictionary", "waveProperties", {
            "inletWater": inlet_wave_properties(spec, d),
            "outletWater": {"alpha": d.alpha_name, "waveModel": d.wave_outlet_model, "nPaddle": 1,
                            "waterDepthRef": -float(spec.domain[0][2])}},
            location="constant")
        _foamfile(root / "system/setFieldsDict", "dictionary", "setFieldsDict", {
            "defaultFieldValues": ["volScalarFieldValue", d.alpha_name, 0,
                                   "volVectorFieldValue", "U", [spec.wind_speed, 0.0, 0.0]],
            "regions": _shear_regions(spec) + [("boxToCell", {"box": (_vec(spec.domain[0] - 1), [spec.domain[1][0] + 1,
                                                                          spec.domain[1][1] + 1, 0.0]),
                                       "fieldValues": ["volScalarFieldValue", d.alpha_name, 1,
                                                       "volVectorFieldValue", "U", [0.0, 0.0, 0.0]]})]},
            location="system")
    else:
        _foamfile(root / "constant/transportProperties", "dictionary", "transportProperties", {
            "transportModel": "Newtonian", "nu": spec.nu_air}, location="constant")
        if spec.shear_exponent > 0:
            _foamfile(root / "system/setFieldsDict", "dictionary", "setFieldsDict", {
                "defaultFieldValues": ["volVectorFieldValue", "U", [spec.wind_speed, 0.0, 0.0]],
                "regions": _shear_regions(spec)}, location="system")


def _write_actuator_options(spec: FoamCaseSpec, d: Dialect, root: Path) -> None:
    """fvOptions of the fowt actuator-line source (when the case has an actuator)."""
    coeffs = {"selectionMode": "all", "fields": ["U"], "transport": spec.transport,
              "directory": '"<case>/fowt_exchange"', "address": '"tcp:127.0.0.1:0"', "timeout": spec.timeout,
              "cutoff": spec.cutoff, "rhoRef": spec.rho_air, "normalise": True}
    if spec.actuator:
        _foamfile(root / f"{d.fvoptions_location}/fvOptions", "dictionary", "fvOptions",
                  {"fowtActuatorLine": d.fvoption_entry(coeffs)}, location=d.fvoptions_location)


def _write_initial_fields(spec: FoamCaseSpec, d: Dialect, root: Path, case) -> None:
    """0.orig fields and, for a turbulent case, the turbulence box's inlet boundary data."""
    box = None
    if case is not None and case.wind.turbulent:
        from fowt.cases.presets import turbine as load_turbine
        from fowt.cases.turbulence import box_for_case

        box = box_for_case(case, load_turbine(case.turbine))
    _write_fields(spec, d, root / "0.orig", turbulent=box is not None)
    if box is not None:
        write_inlet_boundary_data(spec, box, root, "inletAir" if spec.variant == "vof" else "inlet")


def write_foam_case(spec: FoamCaseSpec, out: str | os.PathLike, overwrite: bool = False, case=None) -> Path:
    """Write the OpenFOAM case for ``spec`` into ``out`` (plus ``case.yaml``, the fowt side of the coupled run:
    ``case`` made external, see :func:`external_case`); returns the path."""
    d = DIALECTS[spec.dialect]
    root = Path(out)
    if root.exists() and any(root.iterdir()) and not overwrite:
        raise InputError("-o", str(root), "a new or empty directory (pass --overwrite to replace it)")
    for sub in ("system", "constant", "0.orig"):
        (root / sub).mkdir(parents=True, exist_ok=True)
    _write_control_dict(spec, d, root)
    _write_schemes_and_solution(spec, d, root)
    boxes = _write_mesh_dicts(spec, root)
    _write_physics(spec, d, root)
    _write_actuator_options(spec, d, root)
    _write_initial_fields(spec, d, root, case)

    # ---- scripts and the fowt side's record of the case
    _write_scripts(spec, d, root, boxes)
    import json

    external_case(spec, case).write(root)
    (root / "fowt_case.json").write_text(json.dumps(
        {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(spec).items()}, indent=2) + "\n")
    return root


def irregular_inlet_phases(spec: FoamCaseSpec) -> np.ndarray:
    """Phases (rad) of the irregularMultiDirectional components at the CFD inlet: the case sea's phases shifted by
    (k_case - k_cfd) x_inlet, k from the linear dispersion at the case's depth (g of the platform, 9.80665) and
    at the CFD water depth (OpenFOAM's g, 9.81), so that H/2 cos(k_cfd x_inlet - w t + phase) sums to the case
    sea's elevation at the inlet at every time."""
    from fowt.hydro.waves import GRAVITY, wave_number

    comps = np.asarray(spec.wave_components, dtype=float)
    lo, _ = spec.domain
    h = -float(lo[2])
    w = 2.0 * np.pi / comps[:, 1]
    k_case = wave_number(w, float(spec.wave_depth) or h, GRAVITY if spec.wave_depth else 9.81)
    return comps[:, 2] + (k_case - wave_number(w, h, 9.81)) * float(lo[0])


def inlet_wave_properties(spec: FoamCaseSpec, d: Dialect) -> dict:
    """waveProperties of the inlet patch: StokesII of (wave_height, wave_period), or for an irregular sea
    (``wave_components``) ESI's irregularMultiDirectional (one direction, +x): eta = sum H_i/2 cos(k_i x - w_i t
    + phase_i), linear kinematics per component, linear rampTime, active absorption as for the regular inlet."""
    depth = -float(spec.domain[0][2])   # still water at z = 0, exactly
    common = {"alpha": d.alpha_name, "nPaddle": 1, "waveAngle": 0.0, "rampTime": spec.wave_ramp_time,
              "activeAbsorption": True, "waterDepthRef": depth}
    if not len(spec.wave_components):
        return {**common, "waveModel": d.wave_inlet_model, "waveHeight": spec.wave_height,
                "wavePeriod": spec.wave_period}
    comps = np.asarray(spec.wave_components, dtype=float)
    return {**common, "waveModel": "irregularMultiDirectional",
            "wavePeriods": [[float(v) for v in comps[:, 1]]], "waveHeights": [[float(v) for v in comps[:, 0]]],
            "wavePhases": [[float(v) for v in irregular_inlet_phases(spec)]],
            "waveDirs": [[0.0] * comps.shape[0]]}


def inlet_velocity(spec: FoamCaseSpec, d: Dialect, z_min: float) -> dict:
    """Inlet BC: uniform, or the power law u(z) = U (z / z_ref)^alpha as a fixedProfile table in z (above
    ``z_min``; zero at and below still water)."""
    u_in = [spec.wind_speed, 0.0, 0.0]
    if spec.shear_exponent == 0.0:
        return {"type": "fixedValue", "value": u_in}
    top = spec.domain[1][2]
    z = np.concatenate([[max(z_min, 0.0)], np.geomspace(0.5, top + 1.0, 60)])
    z = np.unique(z[z >= max(z_min, 0.0)])
    u = spec.wind_speed * (np.maximum(z, 0.0) / spec.reference_height) ** spec.shear_exponent
    table = [[float(zi), [float(ui), 0.0, 0.0]] for zi, ui in zip(z, u)]
    return {"type": "fixedProfile", "profile": ("table", table), "direction": [0, 0, 1], "origin": 0,
            "value": u_in}


def _shear_regions(spec: FoamCaseSpec) -> list:
    """setFields bands, one per background (blockMesh) cell layer above still water, each at the power-law
    speed of its mid-height: the air starts at the inlet's profile. Bands end on blockMesh faces, so every
    cell, refined or not, falls in exactly one band (boxToCell selects by cell centre)."""
    if spec.shear_exponent == 0.0:
        return []
    lo, hi = spec.domain
    faces = np.linspace(lo[2], hi[2], spec.cells[2] + 1)
    edges = np.concatenate([[0.0], faces[faces > 1e-9 * (hi[2] - lo[2])]])
    out = []
    for z0, z1 in zip(edges[:-1], edges[1:]):
        u = spec.wind_speed * (0.5 * (z0 + z1) / spec.reference_height) ** spec.shear_exponent
        out.append(("boxToCell", {"box": ([lo[0] - 1, lo[1] - 1, float(z0)], [hi[0] + 1, hi[1] + 1, float(z1)]),
                                  "fieldValues": ["volVectorFieldValue", "U", [float(u), 0.0, 0.0]]}))
    return out


#: the inlet of a turbulent case: the box's boundary data, mapped (ESI v1912 timeVaryingMappedFixedValue)
TURBULENT_INLET = {"type": "timeVaryingMappedFixedValue", "offset": [0, 0, 0], "setAverage": False,
                   "mapMethod": "planarInterpolation"}


def write_inlet_boundary_data(spec: FoamCaseSpec, box, root: Path, patch: str = "inlet") -> Path:
    """``constant/boundaryData/<patch>``: the turbulent box at the inlet plane for timeVaryingMappedFixedValue,
    so the OpenFOAM case sees the wind the engineering model and the built-in LES see. Points: the box's own
    y-z grid extended by whole spacings to the inlet face's edges (mapped with planarInterpolation); values at
    times k dt_box over the run (plus one sample): the box at tau = t - x_inlet / U (Taylor), and outside the
    box's grid the power-law mean wind of the spec (no turbulence there). Written through foamlib."""
    lo, hi = spec.domain
    x_in = float(lo[0])
    z_min = max(float(lo[2]), 0.0)
    dy, dz = box.dy, box.dz
    y = box.y[0] + dy * np.arange(np.floor((lo[1] - box.y[0]) / dy), np.ceil((hi[1] - box.y[0]) / dy) + 1)
    z = box.z[0] + dz * np.arange(np.floor((z_min - box.z[0]) / dz), np.ceil((hi[2] - box.z[0]) / dz) + 1)
    y = np.unique(np.clip(y, lo[1], hi[1]))
    z = np.unique(np.clip(z, z_min, hi[2]))
    Y, Z = np.meshgrid(y, z, indexing="ij")
    pts = np.column_stack([np.full(Y.size, x_in), Y.ravel(), Z.ravel()])
    tol = 1e-9
    inside = (pts[:, 1] >= box.y[0] - tol) & (pts[:, 1] <= box.y[-1] + tol) & (pts[:, 2] >= box.z[0] - tol) & \
        (pts[:, 2] <= box.z[-1] + tol)
    mean = spec.wind_speed * (np.maximum(pts[:, 2], 0.0) / spec.reference_height) ** spec.shear_exponent \
        if spec.shear_exponent else np.full(pts.shape[0], spec.wind_speed)
    base = Path(root) / "constant" / "boundaryData" / patch
    base.mkdir(parents=True, exist_ok=True)
    # no FoamFile header: v1912 reads boundaryData raw (a header is refused: "expected <int> or '('")
    _raw_list(base / "points", pts)
    n = int(np.ceil(spec.n_steps * spec.dt / box.dt - 1e-9)) + 1
    for k in range(n + 1):
        t = k * box.dt
        u = np.zeros_like(pts)
        u[:, 0] = mean
        u[inside] = box.velocity(pts[inside], t, compiled=True)
        (base / f"{t:.10g}").mkdir(exist_ok=True)
        _raw_list(base / f"{t:.10g}" / "U", u)
    return base


def _raw_list(path: Path, values: np.ndarray) -> None:
    """A headerless OpenFOAM list file (foamlib), as boundaryData is read."""
    from foamlib import FoamFile

    if path.exists():
        path.unlink()
    with FoamFile(path) as f:
        f[None] = values
        del f["FoamFile"]


def _write_fields(spec: FoamCaseSpec, d: Dialect, zero: Path, turbulent: bool = False) -> None:
    u_in = [spec.wind_speed, 0.0, 0.0]
    vel = {"length": 1, "time": -1}
    nut_dims = {"length": 2, "time": -1}
    if spec.variant == "single":
        _field(zero / "U", "volVectorField", vel, u_in, {
            "inlet": dict(TURBULENT_INLET, value=u_in) if turbulent else inlet_velocity(spec, d, spec.domain[0][2]),
            "outlet": {"type": "inletOutlet", "inletValue": [0, 0, 0], "value": u_in},
            '"(sides|top|bottom)"': {"type": "slip"}})
        _field(zero / "p", "volScalarField", {"length": 2, "time": -2}, 0.0, {
            "inlet": {"type": "zeroGradient"}, "outlet": {"type": "fixedValue", "value": 0.0},
            '"(sides|top|bottom)"': {"type": "zeroGradient"}})
        _field(zero / "nut", "volScalarField", nut_dims, 0.0, {
            "inlet": {"type": "calculated", "value": 0.0}, "outlet": {"type": "calculated", "value": 0.0},
            '"(sides|top|bottom)"': {"type": "calculated", "value": 0.0}})
        return
    a = d.alpha_name
    _field(zero / "U", "volVectorField", vel, u_in, {   # setFields puts still water below z = 0
        "inletWater": {"type": d.wave_velocity_bc, "value": [0, 0, 0]},
        "outletWater": {"type": d.wave_velocity_bc, "value": [0, 0, 0]},
        "inletAir": dict(TURBULENT_INLET, value=u_in) if turbulent else inlet_velocity(spec, d, 0.0),
        "outletAir": {"type": "pressureInletOutletVelocity", "value": [0, 0, 0]},
        "sides": {"type": "slip"}, "bottom": {"type": "fixedValue", "value": [0, 0, 0]},
        "top": {"type": "slip"}})
    _field(zero / a, "volScalarField", {}, 0.0, {
        "inletWater": {"type": d.wave_alpha_bc, "value": 0.0}, "inletAir": {"type": "fixedValue", "value": 0.0},
        '"(outletWater|outletAir|sides|bottom|top)"': {"type": "zeroGradient"}})
    _field(zero / "p_rgh", "volScalarField", {"mass": 1, "length": -1, "time": -2}, 0.0, {
        '"(inletWater|outletWater|inletAir|sides|bottom|top)"': {"type": "fixedFluxPressure", "value": 0.0},
        "outletAir": {"type": "totalPressure", "p0": ("uniform", 0.0), "value": 0.0}})   # p0 is a scalarField entry
    _field(zero / "nut", "volScalarField", nut_dims, 0.0, {
        '".*"': {"type": "calculated", "value": 0.0}})


#: sh lines that make OpenFOAM runnable when no environment is sourced (Debian's binaries need
#: WM_PROJECT_DIR for etc/controlDict): fowt's adapter environment if built, else Debian's bashrc
_FOAM_ENV = """if [ -z "${WM_PROJECT_DIR:-}" ]; then
    if [ -f "${FOWT_FOAM_ENV:-$HOME/.local/share/fowt/openfoam/env.sh}" ]; then
        . "${FOWT_FOAM_ENV:-$HOME/.local/share/fowt/openfoam/env.sh}"
    elif [ -f /usr/share/openfoam/etc/bashrc ]; then
        . /usr/share/openfoam/etc/bashrc
    fi
fi
"""

_ALLRUN_PRE = """#!/bin/bash
# Mesh and initial fields for the fowt coupled case (written by `fowt foam`).
cd "${0%/*}" || exit 1
""" + _FOAM_ENV + """set -e
run() { echo "== $*"; "$@" > "log.$1.${STAGE:-0}" 2>&1 || { tail -20 "log.$1.${STAGE:-0}"; exit 1; }; }
rm -rf 0 processor* constant/polyMesh
cp -r 0.orig 0
run blockMesh
"""


def _write_scripts(spec: FoamCaseSpec, d: Dialect, root: Path, boxes) -> None:
    lines = [_ALLRUN_PRE]
    for name, _, _ in boxes:
        lines.append(f"STAGE={name} run topoSet -dict system/topoSetDict.{name}\n")
        lines.append(f"STAGE={name} run refineMesh -dict system/refineMeshDict.{name} -overwrite\n")
    if spec.variant == "vof" or spec.shear_exponent > 0:
        lines.append("run setFields\n")
    lines.append("run checkMesh\n")
    lines.append(f'if [ "${{FOWT_NP:-{spec.n_procs}}}" -gt 1 ]; then run decomposePar -force; fi\n')
    _script(root / "Allrun.pre", "".join(lines))
    _script(root / "Allrun", f"""#!/bin/bash
# Build the mesh, then run {spec.solver} coupled to fowt (fowt starts OpenFOAM; see `fowt couple --help`).
cd "${{0%/*}}" || exit 1
""" + _FOAM_ENV + """./Allrun.pre || exit 1
""" + f"""exec fowt couple . --np "${{FOWT_NP:-{spec.n_procs}}}" \\
    --transport "${{FOWT_TRANSPORT:-{spec.transport}}}" "$@"
""")
    _script(root / "Allclean", """#!/bin/sh
cd "${0%/*}" || exit 1
rm -rf 0 [1-9]* 0.[0-9]* processor* constant/polyMesh postProcessing log.* fowt_exchange fowt_out
""")


def _script(path: Path, text: str) -> None:
    path.write_text(text)
    path.chmod(path.stat().st_mode | stat.S_IXUSR | stat.S_IXGRP | stat.S_IXOTH)
