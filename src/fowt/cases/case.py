"""Case definition: what one coupled simulation runs, as frozen dataclasses validated against a schema.

A case file (``case.yaml`` in a case directory) holds sections ``wind``, ``waves``, ``control``, ``platform``,
``aero``, ``structure``, ``output`` and a few top-level keys. Keys carry their unit as a suffix (``speed_mps``,
``pitch_deg``, ``period_s``) and the schema knows each key's unit, default, bounds and meaning; values are
converted to SI with angles in radians on loading, and back on writing. Unknown keys are rejected naming the
nearest valid key (``difflib``); ``fowt case show`` prints every key with its unit and default.

Only the keys a user sets need to be in the file: everything else takes the default shown by
``fowt case show``.
"""

from __future__ import annotations

import dataclasses
import difflib
import enum
import os
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np

from fowt.cases.tiploss import TipLoss
from fowt.errors import InputError

CASE_FILE = "case.yaml"

_DEG = np.pi / 180.0
_RPM = np.pi / 30.0

#: units the schema knows: name -> factor to SI (value_SI = factor * value_in_file)
UNITS = {"m/s": 1.0, "m": 1.0, "s": 1.0, "deg": _DEG, "rpm": _RPM, "-": 1.0, "kg/m^3": 1.0, "Hz": 1.0}


def spec(key: str, default: Any, unit: str = "-", doc: str = "", *, minimum: float | None = None,
         maximum: float | None = None, choices: tuple | None = None, exclusive_minimum: bool = False,
         auto: bool = False):
    """A schema field: ``key`` is the file key (with unit suffix), the dataclass attribute holds SI values.
    ``auto``: a number field that also takes the string "auto" (held as None: the physics chooses).

    ``default`` is given in the file's unit (``12.1`` for ``rotor_speed_rpm``, as ``fowt case show`` prints it)
    and converted to SI here, once: a default written in SI by hand is the bug this rules out (12.1 rpm once
    stood as 12.1 rad/s = 115.5 rpm)."""
    if unit not in UNITS:
        raise ValueError(f"schema key {key!r}: unknown unit {unit!r}")
    if isinstance(default, enum.Enum):      # an enum field: the file holds its members' strings
        choices = tuple(m.value for m in type(default))
    if isinstance(default, float) and not isinstance(default, bool):
        default = default * UNITS[unit]
    return field(default=default, metadata={"key": key, "unit": unit, "doc": doc, "minimum": minimum,
                                            "maximum": maximum, "choices": choices,
                                            "exclusive_minimum": exclusive_minimum, "auto": auto})


@dataclass(frozen=True)
class WindSpec:
    """Inflow along +x (rotated by ``direction``): power law u(z) = u0 (z / z_ref)^alpha, uniform, or turbulent."""

    kind: str = spec("kind", "power_law", "-", "power_law: u0 (z / z_ref)^alpha; steady: uniform speed_mps (the "
                     "shear exponent is set to 0); turbulent: a full-field box (file or generated) convected with "
                     "the mean wind", choices=("steady", "power_law", "turbulent"))
    speed: float = spec("speed_mps", 11.4, "m/s", "mean wind speed at the reference height", minimum=0.0)
    shear_exponent: float = spec("shear_exponent", 0.14, "-", "power-law exponent alpha; 0 = uniform",
                                 minimum=0.0, maximum=1.0)
    reference_height: float = spec("reference_height_m", 90.0, "m", "height z_ref of speed_mps above still water",
                                   minimum=0.0, exclusive_minimum=True)
    direction: float = spec("direction_deg", 0.0, "deg", "direction the wind blows towards, from +x towards +y",
                            minimum=-180.0, maximum=180.0)
    tower_shadow: bool = spec("tower_shadow", False, "-", "potential-flow tower shadow upstream of the tower")
    induction: str = spec("induction", "bem", "-", "induced velocity at the actuator points (engineering model): "
                          "bem = one axisymmetric BEM at the hub wind (a(r) frozen over the revolution); element = "
                          "a quasi-steady BEM per blade element on its own relative wind every step (AeroDyn "
                          "Wake_Mod 1); none", choices=("bem", "element", "none"))
    skewed_wake: bool = spec("skewed_wake", False, "-", "Pitt/Peters skewed-wake redistribution of the "
                             "per-element induction (AeroDyn Skew_Mod 1; induction: element)")
    induction_update: float = spec("induction_update_s", 0.25, "s",
                                   "interval between BEM induction updates (engineering model)", minimum=0.0,
                                   exclusive_minimum=True)
    induction_time_constant: float = spec("induction_time_constant_s", 0.25, "s",
                                          "first-order lag of the induction towards each new BEM solution "
                                          "(smooths the updates; seconds for dynamic inflow; 0 = steps)",
                                          minimum=0.0)
    # -- turbulent wind (kind: turbulent); speed_mps / shear_exponent / reference_height_m are the box's mean wind
    turbulence_file: str = spec("turbulence_file", "", "-", "TurbSim .bts or Mann u-component file (v, w files "
                                "next to it), relative to the case directory; empty = generate one into "
                                "<case>/wind/ (reused when it exists)")
    turbulence_format: str = spec("turbulence_format", "auto", "-", "format of turbulence_file (auto: .bts is "
                                  "TurbSim, anything else a HAWC2 Mann box)", choices=("auto", "bts", "mann"))
    turbulence_model: str = spec("turbulence_model", "kaimal", "-", "generator spectrum (IEC 61400-1 Ed. 3): "
                                 "Kaimal with exponential coherence (pyconturb) or Mann (hipersim)",
                                 choices=("kaimal", "mann"))
    iec_class: str = spec("iec_class", "B", "-", "IEC turbulence class of the normal turbulence model "
                          "(I_ref 0.16 / 0.14 / 0.12); used when ti_percent is 0", choices=("A", "B", "C", "none"))
    ti_percent: float = spec("ti_percent", 0.0, "-", "hub-height turbulence intensity in %; > 0 overrides "
                             "iec_class", minimum=0.0, maximum=100.0)
    turbulence_seed: int = spec("turbulence_seed", 1, "-", "random seed of the generated box", minimum=0)
    turbulence_dt: float = spec("turbulence_dt_s", 0.25, "s", "time step of the generated box", minimum=0.0,
                                exclusive_minimum=True)
    turbulence_duration: float = spec("turbulence_duration_s", 0.0, "s", "period of the generated box; 0 = the "
                                      "run's duration", minimum=0.0)
    turbulence_spacing: float = spec("turbulence_spacing_m", 0.0, "m", "y and z spacing of the generated grid; "
                                     "0 = tip radius / 6", minimum=0.0)
    mann_nx: int = spec("mann_nx", 0, "-", "Mann file points along x (0 = from the file name)", minimum=0)
    mann_ny: int = spec("mann_ny", 0, "-", "Mann file points along y (0 = from the file name)", minimum=0)
    mann_nz: int = spec("mann_nz", 0, "-", "Mann file points along z (0 = from the file name)", minimum=0)
    mann_dx: float = spec("mann_dx_m", 0.0, "m", "Mann file spacing along x (0 = from the file name)", minimum=0.0)
    mann_dy: float = spec("mann_dy_m", 0.0, "m", "Mann file spacing along y (0 = from the file name)", minimum=0.0)
    mann_dz: float = spec("mann_dz_m", 0.0, "m", "Mann file spacing along z (0 = from the file name)", minimum=0.0)

    def __post_init__(self):
        if self.kind == "steady" and self.shear_exponent != 0.0:
            object.__setattr__(self, "shear_exponent", 0.0)   # steady: uniform speed_mps at every height

    @property
    def turbulent(self) -> bool:
        return self.kind == "turbulent"


#: wave kinds of the case file: regular (one component) and irregular (a discretised spectrum)
REGULAR_WAVES = ("airy", "stokes2")
IRREGULAR_WAVES = ("jonswap", "pierson_moskowitz")
#: finest frequency bin of a discretised spectrum, in peak frequencies (the JONSWAP peak's width is
#: sigma = 0.07 wp: a coarser bin does not resolve it)
MAX_BIN_FP = 0.05


@dataclass(frozen=True)
class WaveSpec:
    """Regular (Airy, Stokes 2nd order) or irregular (JONSWAP, Pierson-Moskowitz) long-crested waves along
    ``heading`` in water of ``depth``."""

    kind: str = spec("kind", "stokes2", "-", "wave theory or spectrum",
                     choices=("none",) + REGULAR_WAVES + IRREGULAR_WAVES)
    period: float = spec("period_s", 9.7, "s", "wave period (regular waves)", minimum=0.0, exclusive_minimum=True)
    amplitude: float = spec("amplitude_m", 3.66, "m", "first-order amplitude (half the first-order height; "
                            "regular waves)", minimum=0.0)
    heading: float = spec("heading_deg", 0.0, "deg", "direction of propagation, from +x towards +y",
                          minimum=-180.0, maximum=180.0)
    depth: float = spec("depth_m", 320.0, "m", "water depth", minimum=0.0, exclusive_minimum=True)
    ramp: float = spec("ramp_s", 20.0, "s", "start-up ramp of the wave amplitude", minimum=0.0)
    hs: float = spec("hs_m", 6.0, "m", "significant wave height 4 sqrt(m0) (irregular waves)", minimum=0.0,
                     exclusive_minimum=True)
    tp: float = spec("tp_s", 10.0, "s", "spectral peak period (irregular waves)", minimum=0.0,
                     exclusive_minimum=True)
    gamma: float | None = spec("gamma", 3.3, "-", "JONSWAP peak-enhancement factor; auto = DNV-RP-C205 / "
                               "IEC 61400-3 from Tp / sqrt(Hs)", minimum=1.0, maximum=7.0, auto=True)
    seed: int = spec("wave_seed", 1, "-", "seed of the random phases (and jitter, amplitudes): the same seed "
                     "gives the same sea in every flow model", minimum=0)
    n_components: int = spec("n_components", 200, "-", "frequency components of the discretised spectrum",
                             minimum=1)
    frequency_min: float = spec("frequency_min_hz", 0.0, "Hz", "lowest frequency of the discretised spectrum "
                                "(0 = 0.25 fp)", minimum=0.0)
    frequency_max: float = spec("frequency_max_hz", 0.0, "Hz", "highest frequency of the discretised spectrum "
                                "(0 = 5 fp)", minimum=0.0)
    frequency_spacing: str = spec("frequency_spacing", "jittered", "-",
                                  "component frequencies: jittered = random inside equal bins (never repeats), "
                                  "uniform = bin centres (repeats after 1 / bin width, checked against the run)",
                                  choices=("jittered", "uniform"))
    random_amplitudes: bool = spec("random_amplitudes", False, "-",
                                   "Rayleigh-distributed amplitudes (HydroDyn WaveNDAmp) instead of sqrt(2 S dw)")
    kinematics: str = spec("kinematics", "grid", "-", "irregular seas in the engineering model: grid = each "
                           "component tabulated in time, along the heading and in depth and interpolated (cubic "
                           "Hermite, error bound in docs/platform.md; the faster), direct = every component "
                           "summed at every strip", choices=("grid", "direct"))

    @property
    def irregular(self) -> bool:
        return self.kind in IRREGULAR_WAVES

    @property
    def omega_range(self) -> tuple[float, float]:
        """(lowest, highest) circular frequency of the discretised spectrum (rad/s)."""
        wp = 2.0 * np.pi / self.tp
        lo = 2.0 * np.pi * self.frequency_min if self.frequency_min > 0 else 0.25 * wp
        hi = 2.0 * np.pi * self.frequency_max if self.frequency_max > 0 else 5.0 * wp
        return lo, hi

    def check(self, duration: float, file: str | None = None) -> None:
        """The discretisation of an irregular sea: a range holding the peak, bins that resolve it, and (uniform
        spacing) a repeat period 1 / bin width no shorter than the run."""
        if not self.irregular:
            return
        lo, hi = self.omega_range
        wp = 2.0 * np.pi / self.tp
        if not lo < wp < hi:
            raise InputError("waves.frequency_min_hz/frequency_max_hz", (lo / (2 * np.pi), hi / (2 * np.pi)),
                             f"a range around the peak frequency fp = {wp / (2 * np.pi):.4g} Hz", file=file)
        dw = (hi - lo) / self.n_components
        if dw > MAX_BIN_FP * wp:
            need = int(np.ceil((hi - lo) / (MAX_BIN_FP * wp)))
            raise InputError("waves.n_components", self.n_components,
                             f">= {need} (bins of at most {MAX_BIN_FP:g} fp resolve the spectral peak)", file=file)
        if self.frequency_spacing == "uniform" and 2.0 * np.pi / dw < duration:
            need = int(np.ceil(duration * (hi - lo) / (2.0 * np.pi)))
            raise InputError("waves.n_components", self.n_components,
                             f">= {need}: uniformly spaced components repeat after 1 / bin width = "
                             f"{2 * np.pi / dw:.1f} s < duration_s = {duration:g} s (or frequency_spacing: "
                             "jittered)", file=file)

    def build(self, *, g: float = 9.80665, rho: float = 1025.0, depth: float | None = None, **kw):
        """The :class:`fowt.hydro.waves.Waves` of this section (None: still water), ``depth`` overriding
        the section's (a CFD tank's water layer); ``kw`` go to the constructor (stretching, ...)."""
        from fowt.hydro.waves import Waves

        d = self.depth if depth is None else float(depth)
        common = dict(heading=self.heading, depth=d, ramp_time=self.ramp, g=g, rho=rho, **kw)
        if self.kind == "none":
            return None
        if self.irregular:
            gamma = 1.0 if self.kind == "pierson_moskowitz" else self.gamma
            return Waves.jonswap(self.hs, self.tp, gamma=gamma, n_components=self.n_components,
                                 omega_range=self.omega_range, seed=self.seed, spacing=self.frequency_spacing,
                                 random_amplitudes=self.random_amplitudes, **common)
        if self.amplitude == 0.0:
            return None
        ctor = Waves.stokes2 if self.kind == "stokes2" else Waves.airy
        return ctor(self.amplitude, self.period, **common)


@dataclass(frozen=True)
class ControlSpec:
    """Controllers on (generator torque + blade pitch + drivetrain DOF) or off (prescribed speed and pitch)."""

    enabled: bool = spec("enabled", True, "-", "controllers on; off = fixed rotor speed and blade pitch")
    controller: str = spec("controller", "oc3", "-", "controller constants of the turbine definition, or "
                           "'discon': an external Bladed-style DISCON library (e.g. ROSCO) named by discon_library",
                           choices=("oc3", "baseline", "discon"))
    discon_library: str = spec("discon_library", "", "-", "DISCON shared library (.so/.dll) for controller "
                               "'discon'; a relative path is taken from the case directory")
    discon_infile: str = spec("discon_infile", "", "-", "the DISCON's input file (ROSCO: DISCON.IN) for controller "
                              "'discon'; a relative path is taken from the case directory")
    rotor_speed: float = spec("rotor_speed_rpm", 12.1, "rpm",
                              "fixed rotor speed when off; initial rotor speed when on", minimum=0.0)
    pitch: float = spec("pitch_deg", 0.0, "deg", "fixed collective pitch when off; initial pitch when on",
                        minimum=-10.0, maximum=90.0)
    azimuth: float = spec("azimuth_deg", 0.0, "deg", "initial azimuth of blade 1 (0 = up)",
                          minimum=-360.0, maximum=360.0)


@dataclass(frozen=True)
class PlatformSpec:
    """Floating platform (6 DoF, hydrodynamics, mooring) or ``fixed`` (rigid, no motion)."""

    name: str = spec("name", "oc3hywind", "-", "platform preset (oc3hywind, oc4semi), 'fixed' for a bottom-fixed "
                     "turbine, or a platform file (.yaml, written by 'fowt new --from-openfast') relative to the "
                     "case directory")
    surge: float = spec("initial_surge_m", 0.0, "m", "initial surge offset")
    sway: float = spec("initial_sway_m", 0.0, "m", "initial sway offset")
    heave: float = spec("initial_heave_m", 0.0, "m", "initial heave offset")
    roll: float = spec("initial_roll_deg", 0.0, "deg", "initial roll angle", minimum=-30.0, maximum=30.0)
    pitch: float = spec("initial_pitch_deg", 0.0, "deg", "initial pitch angle", minimum=-30.0, maximum=30.0)
    yaw: float = spec("initial_yaw_deg", 0.0, "deg", "initial yaw angle", minimum=-180.0, maximum=180.0)
    start_at_equilibrium: bool = spec("start_at_equilibrium", True, "-",
                                      "start from the static equilibrium under the initial aerodynamic load "
                                      "(plus the initial offsets as the first guess)")
    strip_length: float = spec("strip_length_m", 2.0, "m", "Morison strip length along the hull", minimum=0.0,
                               exclusive_minimum=True)
    substeps: int = spec("substeps", 1, "-", "platform sub-steps per coupling step", minimum=1)

    @property
    def initial_pose(self) -> np.ndarray:
        return np.array([self.surge, self.sway, self.heave, self.roll, self.pitch, self.yaw])


@dataclass(frozen=True)
class MooringSpec:
    """Mooring model of a floating platform: quasi-static lines (default, the fast path) or MoorDyn v2."""

    model: str = spec("model", "quasi_static", "-", "quasi_static: piecewise-extrapolation catenary lines solved "
                      "at each pose (fowt.mooring); moordyn: MoorDyn v2 lumped-mass line dynamics (the moordyn "
                      "package), coupled each step, with its own time step dt_s", choices=("quasi_static", "moordyn"))
    moordyn_file: str = spec("moordyn_file", "", "-", "a MoorDyn input file (v1 or v2) whose lines replace the "
                             "platform preset's, in either model; a relative path is taken from the case directory")
    dt: float = spec("dt_s", 0.005, "s", "MoorDyn's internal time step dtM (model moordyn); the coupling step "
                     "dt_s of the case must be a whole multiple of it", minimum=0.0, exclusive_minimum=True)
    segments: int = spec("segments", 20, "-", "lumped-mass segments per line (model moordyn)", minimum=1)
    output_nodes: bool = spec("output_nodes", True, "-", "write every line's node positions each output "
                              "sample (model moordyn; run.h5 mooring_node_position_m)")

    @property
    def dynamic(self) -> bool:
        return self.model == "moordyn"


@dataclass(frozen=True)
class HydroSpec:
    """Platform hydrodynamics (:mod:`fowt.hydro.potential`, HydroDyn's PotMod): Morison strips, linear potential
    flow from WAMIT files (or computed with Capytaine), or both as HydroDyn combines them."""

    model: str = spec("model", "morison", "-", "morison: strip theory (inertia, Froude-Krylov, drag, added mass); "
                      "potential: WAMIT potential flow only (A_inf, radiation states, first-order excitation, "
                      "WAMIT hydrostatics); hybrid: potential flow + the strips' viscous drag (HydroDyn PotMod = 1 "
                      "with Morison drag)", choices=("morison", "potential", "hybrid"))
    wamit_root: str = spec("wamit_root", "", "-", "WAMIT output root (relative to the case file; root.1, root.3, "
                           "root.hst next to it, no extension); empty = computed with Capytaine for the hull's "
                           "axisymmetric mesh (cached)")
    wamit_ulen: float = spec("wamit_ulen_m", 1.0, "m", "WAMIT's ULEN, the length that non-dimensionalises the files "
                             "(HydroDyn WAMITULEN)", minimum=0.0, exclusive_minimum=True)
    radiation_order: int = spec("radiation_order", 6, "-", "radiation states per DoF pair (ERA fit of the "
                                "retardation kernel)", minimum=2)
    radiation_tmax: float = spec("radiation_tmax_s", 60.0, "s", "length of the retardation kernel that is fitted "
                                 "(HydroDyn RdtnTMax)", minimum=0.0, exclusive_minimum=True)


@dataclass(frozen=True)
class AeroSpec:
    """Actuator line."""

    n_points: int = spec("n_points", 50, "-", "actuator points per blade", minimum=4)
    tip_loss: TipLoss = spec("tip_loss", TipLoss.AUTO, "-",
                         "tip/hub-loss factors on the actuator-line forces (CFD models; the engineering model's "
                         "BEM induction already holds them): auto = none with the flow model's filtered "
                         "lifting-line correction, Shen + Prandtl hub without it (fowt.alm.tiploss."
                         "actuator_tip_loss); shen/prandtl only without the correction")
    nacelle: bool = spec("nacelle", True, "-", "nacelle drag points")
    tower: bool = spec("tower", True, "-", "tower drag points")
    rho_air: float = spec("rho_air_kgpm3", 1.225, "kg/m^3", "air density", minimum=0.0, exclusive_minimum=True)
    dynamic_stall: str = spec("dynamic_stall", "none", "-", "unsteady aerodynamics of the blade sections: hgm = "
                              "Hansen-Gaunaa-Madsen 4-state dynamic stall (AeroDyn UA_Mod 4; constants from the "
                              "polars' AeroDyn UA blocks); none = the static polars", choices=("none", "hgm"))
    dynamic_inflow: str = spec("dynamic_inflow", "none", "-", "dynamic inflow of the engineering model's BEM "
                               "induction: oye = Oye's two-filter model (AeroDyn DBEMT; replaces "
                               "wind.induction_time_constant_s); none = the single lag", choices=("none", "oye"))
    dbemt_tau1: float = spec("dbemt_tau1_s", 0.0, "s", "Oye's tau1: 0 = time-dependent 1.1 / (1 - 1.3 a) R / U0 "
                             "(AeroDyn DBEMT_Mod 2), > 0 = this constant (DBEMT_Mod 1)", minimum=0.0)


@dataclass(frozen=True)
class StructureSpec:
    """Blade beams, the drivetrain and the tower."""

    elastic_blades: bool = spec("elastic_blades", True, "-", "Euler-Bernoulli blade beams; false = rigid blades")
    n_elements: int = spec("n_elements", 20, "-", "beam elements per blade", minimum=2)
    start_static: bool = spec("start_static", True, "-", "start from the static deflection under the initial "
                              "aerodynamic loads")
    substeps: int = spec("substeps", 1, "-", "beam sub-steps per coupling step", minimum=1)
    drivetrain: str = spec("drivetrain", "rigid", "-", "rigid: one rotational DoF (rotor and generator on a "
                           "rigid shaft); torsional: rotor and generator azimuths on the low-speed shaft's "
                           "torsional spring and damper of the turbine's ElastoDyn deck (DTTorSpr, DTTorDmp; "
                           "ElastoDyn DrTrDOF), the controllers read the generator speed; needs "
                           "control.enabled", choices=("rigid", "torsional"))
    tower: str = spec("tower", "rigid", "-", "rigid: the tower moves with the platform; flexible: fore-aft and "
                      "side-side bending, two modes each (ElastoDyn TFA1, TFA2, TSS1, TSS2; the deck's TwFAM*Sh / "
                      "TwSSM*Sh shapes, else the clamped beam's fitted ones) coupled to the platform and the rotor "
                      "loads, the rotor-nacelle assembly its top mass; needs the engineering model and the compiled "
                      "kernels", choices=("rigid", "flexible"))
    blade_inertia: bool = spec("blade_inertia", False, "-", "the elastic blades also carry the inertial loads of "
                               "the moving rotor frame: the platform's acceleration and angular acceleration, the "
                               "Coriolis loads of its rotation on the spinning blades (their share of the "
                               "gyroscopic moment) and the rotor's acceleration (fowt.coupling.blade_inertia; "
                               "ElastoDyn has them); runs on the per-step path")
    tower_top_fa: float = spec("initial_tower_top_fa_m", 0.0, "m", "initial fore-aft tower-top displacement of the "
                               "flexible tower in its first mode (ElastoDyn TTDspFA), added to the static start's "
                               "(start_static) or to the undeflected tower: a free decay", minimum=-10.0,
                               maximum=10.0)
    tower_top_ss: float = spec("initial_tower_top_ss_m", 0.0, "m", "initial side-side tower-top displacement of the "
                               "flexible tower in its first mode (ElastoDyn TTDspSS), as initial_tower_top_fa_m",
                               minimum=-10.0, maximum=10.0)


@dataclass(frozen=True)
class OutputSpec:
    """Output and checkpoints."""

    every: int = spec("every_n_steps", 1, "-", "write one output sample every n coupling steps", minimum=1)
    checkpoint_every: float = spec("checkpoint_every_s", 50.0, "s", "checkpoint interval; 0 = only at the end "
                                   "and on interrupt/error", minimum=0.0)


SECTIONS = {"wind": WindSpec, "waves": WaveSpec, "control": ControlSpec, "platform": PlatformSpec,
            "mooring": MooringSpec, "hydro": HydroSpec, "aero": AeroSpec, "structure": StructureSpec,
            "output": OutputSpec}


@dataclass(frozen=True)
class Case:
    """One coupled simulation."""

    name: str = spec("name", "case", "-", "case name (stored in the output)")
    description: str = spec("description", "", "-", "free text")
    turbine: str = spec("turbine", "nrel5mw_oc3", "-", "turbine preset or path to an OpenFAST .fst deck")
    model: str = spec("model", "engineering", "-", "flow model", choices=("engineering", "les", "external"))
    duration: float = spec("duration_s", 300.0, "s", "simulated time", minimum=0.0, exclusive_minimum=True)
    dt: float = spec("dt_s", 0.01, "s", "coupling time step", minimum=0.0, exclusive_minimum=True)
    wind: WindSpec = field(default_factory=WindSpec)
    waves: WaveSpec = field(default_factory=WaveSpec)
    control: ControlSpec = field(default_factory=ControlSpec)
    platform: PlatformSpec = field(default_factory=PlatformSpec)
    mooring: MooringSpec = field(default_factory=MooringSpec)
    hydro: HydroSpec = field(default_factory=HydroSpec)
    aero: AeroSpec = field(default_factory=AeroSpec)
    structure: StructureSpec = field(default_factory=StructureSpec)
    output: OutputSpec = field(default_factory=OutputSpec)
    #: file the case was read from (not part of the schema)
    file: str | None = field(default=None, compare=False, metadata={"internal": True})

    def __post_init__(self):
        n = self.duration / self.dt
        if abs(n - round(n)) > 1e-6 * max(1.0, n):
            raise InputError("duration_s", self.duration, f"a whole number of steps dt_s = {self.dt}",
                             file=self.file)
        self.waves.check(self.duration, file=self.file)
        if self.platform.name == "fixed" and (self.mooring.dynamic or self.mooring.moordyn_file):
            raise InputError("mooring.model" if self.mooring.dynamic else "mooring.moordyn_file",
                             self.mooring.model if self.mooring.dynamic else self.mooring.moordyn_file,
                             "a floating platform (platform.name 'fixed' has no mooring lines)", file=self.file)
        if self.mooring.dynamic:
            k = self.dt / self.mooring.dt
            if k < 1.0 - 1e-9 or abs(k - round(k)) > 1e-6 * max(1.0, k):
                raise InputError("mooring.dt_s", self.mooring.dt, f"a MoorDyn time step that divides the coupling "
                                 f"step dt_s = {self.dt} s into whole sub-steps", file=self.file)

    @property
    def n_steps(self) -> int:
        return int(round(self.duration / self.dt))

    def resolve(self, value: str) -> str:
        """A path named in the case file: relative paths are taken from the case file's directory (as OpenFAST
        resolves the files a deck names), absolute ones and cases without a file are left as they are."""
        p = Path(value)
        if self.file and value and not p.is_absolute():
            p = Path(self.file).parent / p
        return str(p)

    @property
    def turbine_source(self) -> str:
        """``turbine`` as a preset name or a deck path resolved by :meth:`resolve`."""
        from fowt.cases.presets import TURBINES

        return self.turbine if self.turbine in TURBINES else self.resolve(self.turbine)

    @property
    def platform_source(self) -> str:
        """``platform.name`` as a preset name or a platform-file path resolved by :meth:`resolve`."""
        from fowt.cases.platform import PLATFORMS

        name = self.platform.name
        return name if name in PLATFORMS or name == "fixed" else self.resolve(name)

    def replace(self, **changes) -> "Case":
        return dataclasses.replace(self, **changes)

    # -- files ------------------------------------------------------------------------------------------------
    def to_dict(self) -> dict:
        """The case in file units (keys with unit suffixes), every key present."""
        return _to_dict(self)

    def to_yaml(self, comments: bool = True) -> str:
        return dump_yaml(self, comments=comments)

    def write(self, directory: str | os.PathLike) -> Path:
        """Write ``case.yaml`` into ``directory`` (created), atomically."""
        d = Path(directory)
        d.mkdir(parents=True, exist_ok=True)
        path = d / CASE_FILE
        from fowt.io import atomic_write

        atomic_write(path, self.to_yaml())
        return path


# -- schema machinery ----------------------------------------------------------------------------------------
def _schema_fields(cls) -> list:
    return [f for f in fields(cls) if not f.metadata.get("internal")]


def _key(f) -> str:
    return f.metadata.get("key", f.name)


def _is_section(f) -> bool:
    return f.name in SECTIONS


def _convert(value: Any, f, where: str, file: str | None) -> Any:
    meta = f.metadata
    typ = type(f.default) if f.default is not dataclasses.MISSING else str
    if isinstance(f.default, bool):
        if not isinstance(value, bool):
            raise InputError(where, value, "true or false", file=file)
        return value
    if isinstance(f.default, (str, enum.Enum)):
        if not isinstance(value, str):
            raise InputError(where, value, "a string", file=file)
        choices = meta.get("choices")
        if choices and value not in choices:
            near = difflib.get_close_matches(value, choices, n=1)
            raise InputError(where, value, f"one of {', '.join(choices)}", file=file,
                             hint=f"did you mean '{near[0]}'?" if near else "")
        return type(f.default)(value) if isinstance(f.default, enum.Enum) else value
    if meta.get("auto") and value == "auto":
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(where, value, f"a number in {meta.get('unit', '-')}"
                         + (" or auto" if meta.get("auto") else ""), file=file)
    x = float(value)
    if not np.isfinite(x):
        raise InputError(where, value, "a finite number", file=file)
    if typ is int and x != round(x):
        raise InputError(where, value, "an integer", file=file)
    lo, hi = meta.get("minimum"), meta.get("maximum")
    unit = meta.get("unit", "-")
    if lo is not None and (x < lo or (meta.get("exclusive_minimum") and x == lo)):
        raise InputError(where, value, f"{'>' if meta.get('exclusive_minimum') else '>='} {lo:g} {unit}",
                         file=file)
    if hi is not None and x > hi:
        raise InputError(where, value, f"<= {hi:g} {unit}", file=file)
    if typ is int:
        return int(round(x))
    return x * UNITS[unit]


def _from_dict(cls, data: Any, prefix: str, file: str | None):
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise InputError(prefix.rstrip(".") or "case", data, "a mapping of keys to values", file=file)
    flds = {_key(f): f for f in _schema_fields(cls)}
    for key in data:
        if key not in flds:
            near = difflib.get_close_matches(str(key), list(flds), n=1, cutoff=0.5)
            raise InputError(f"{prefix}{key}", None, f"one of the keys of {'section ' + prefix.rstrip('.') if prefix else 'the case'}",
                             file=file, hint=f"unknown key; did you mean '{near[0]}'?" if near
                             else f"unknown key; valid keys: {', '.join(flds)}")
    kwargs = {}
    for key, f in flds.items():
        if key not in data:
            continue
        if _is_section(f) and cls is Case:
            kwargs[f.name] = _from_dict(SECTIONS[f.name], data[key], f"{key}.", file)
        else:
            kwargs[f.name] = _convert(data[key], f, f"{prefix}{key}", file)
    return cls(**kwargs)


def _file_value(obj, f) -> Any:
    x = getattr(obj, f.name)
    if x is None and f.metadata.get("auto"):
        return "auto"
    if isinstance(x, enum.Enum):
        return x.value
    if isinstance(x, (bool, str, int)):
        return x
    unit = f.metadata.get("unit", "-")
    y = float(x) / UNITS[unit]
    return round(y, 10)


def _to_dict(obj) -> dict:
    out = {}
    for f in _schema_fields(type(obj)):
        if type(obj) is Case and _is_section(f):
            out[_key(f)] = _to_dict(getattr(obj, f.name))
        else:
            out[_key(f)] = _file_value(obj, f)
    return out


def from_dict(data: dict, *, file: str | None = None) -> Case:
    """Validate a case mapping (file units) against the schema and build the :class:`Case`."""
    case = _from_dict(Case, data, "", file)
    return dataclasses.replace(case, file=file) if file else case


def load_yaml(text: str, *, file: str | None = None) -> Any:
    """``yaml.safe_load`` that refuses a key given twice in one mapping (YAML 1.2 requires unique keys; PyYAML
    would silently keep the last), naming the key and both lines."""
    import yaml

    class UniqueKeyLoader(yaml.SafeLoader):
        pass

    def construct_mapping(loader, node, deep=False):
        seen: dict = {}
        for key_node, _ in node.value:
            key = loader.construct_object(key_node, deep=deep)
            try:
                first = seen.get(key)
            except TypeError:  # an unhashable key: PyYAML's own constructor reports it
                break
            if first is not None:
                raise InputError(f"line {key_node.start_mark.line + 1}", key,
                                 f"each key once per section (first given on line {first})", file=file,
                                 hint="duplicate key: YAML keeps only one of them")
            seen[key] = key_node.start_mark.line + 1
        return loader.construct_mapping_plain(node, deep=deep)

    UniqueKeyLoader.construct_mapping_plain = yaml.SafeLoader.construct_mapping
    UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, construct_mapping)
    return yaml.load(text, Loader=UniqueKeyLoader)  # noqa: S506 - a SafeLoader subclass


def load_case(path: str | os.PathLike) -> Case:
    """Read a case file (YAML), or the ``case.yaml`` of a case directory."""
    import yaml

    p = Path(path)
    if p.is_dir():
        p = p / CASE_FILE
    if not p.is_file():
        raise InputError("case", str(path), f"a case directory holding {CASE_FILE} or a case file "
                         "(write one with 'fowt new oc3 --case 1 -o case1/')")
    try:
        data = load_yaml(p.read_text(), file=str(p))
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}" if mark else "file"
        raise InputError(where, None, "valid YAML", file=str(p), hint=str(getattr(exc, "problem", exc))) from None
    if data is None:
        raise InputError("case", "empty file", "a mapping of case keys (name, wind, waves, ...); write a complete "
                         "one with 'fowt new oc3 --case 1 -o case1/' and see 'fowt case show --schema'",
                         file=str(p))
    return from_dict(data, file=str(p))


def schema_rows(cls=Case, prefix: str = "") -> list[dict]:
    """Every schema key as rows {key, unit, default, doc, allowed} (for ``fowt case show --schema``)."""
    rows = []
    default = cls()
    for f in _schema_fields(cls):
        if cls is Case and _is_section(f):
            rows.extend(schema_rows(SECTIONS[f.name], prefix=f"{_key(f)}."))
            continue
        m = f.metadata
        allowed = ""
        if m.get("choices"):
            allowed = " | ".join(m["choices"])
        elif m.get("minimum") is not None or m.get("maximum") is not None:
            lo = "" if m.get("minimum") is None else f"{'>' if m.get('exclusive_minimum') else '>='} {m['minimum']:g}"
            hi = "" if m.get("maximum") is None else f"<= {m['maximum']:g}"
            allowed = ", ".join(x for x in (lo, hi) if x)
        if m.get("auto"):
            allowed += " (or auto)"
        rows.append({"key": prefix + _key(f), "unit": m.get("unit", "-"), "default": _file_value(default, f),
                     "doc": m.get("doc", ""), "allowed": allowed})
    return rows


def dump_yaml(case: Case, comments: bool = True) -> str:
    """The case as YAML with every key; with ``comments`` each line carries its unit and meaning."""
    import yaml

    def scalar(x):
        return yaml.safe_dump(x, default_flow_style=True, width=1_000_000).strip().removesuffix("\n...").removesuffix("...").strip()

    lines = ["# fowt case file: every key with its unit; delete a key to take its default"] if comments else []

    def emit(obj, indent: str):
        for f in _schema_fields(type(obj)):
            if type(obj) is Case and _is_section(f):
                sub = getattr(obj, f.name)
                lines.append(f"{indent}{_key(f)}:" + (f"  # {type(sub).__doc__.splitlines()[0]}" if comments else ""))
                emit(sub, indent + "  ")
                continue
            m = f.metadata
            text = f"{indent}{_key(f)}: {scalar(_file_value(obj, f))}"
            if comments:
                note = m.get("doc", "")
                if m.get("unit", "-") != "-":
                    note = f"[{m['unit']}] {note}"
                if m.get("choices"):
                    note += f" ({' | '.join(m['choices'])})"
                text = f"{text:<44s} # {note}"
            lines.append(text)

    emit(case, "")
    return "\n".join(lines) + "\n"
