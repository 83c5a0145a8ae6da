"""Every schema default against the preset it mirrors, in the file's unit and in SI (issue 15).

The schema (src/fowt/cases/case.py) states its defaults in file units (``rotor_speed_rpm: 12.1``) and the
dataclasses hold SI. A default that mirrors a preset -- the NREL 5-MW deck, the OC3-Hywind platform, OC3 case 1 --
is checked here against that preset read independently, both as ``fowt case show`` prints it and as the
simulation gets it; a numerical setting that mirrors no preset is named as such. A new schema key fails
``test_every_schema_key_is_covered`` until it is added here.
"""

from __future__ import annotations

import math
import re
import numpy as np
import pytest

from fowt.cases.case import SECTIONS, UNITS, Case, _file_value, _key, _schema_fields, from_dict, schema_rows
from fowt.cases.oc3 import OC3_CASES, SEA_STATES, oc3_case
from fowt.cases.platform import oc3hywind
from fowt.cases.presets import data_dir, nrel5mw_oc3
from fowt.cli import main

RPM = math.pi / 30.0
DEG = math.pi / 180.0


def _deck_value(file: str, key: str) -> float:
    """The value of ``key`` in an OpenFAST input file of the bundled NREL 5-MW deck ("value  key  - text")."""
    for line in (data_dir("nrel5mw") / file).read_text().splitlines():
        parts = line.split()
        if len(parts) >= 2 and parts[1] == key:
            return float(parts[0])
    raise AssertionError(f"{key} not in {file}")


ELASTODYN = "NRELOffshrBsline5MW_Onshore_ElastoDyn.dat"
AERODYN = "NRELOffshrBsline5MW_Onshore_AeroDyn15.dat"
CASE1_WIND, CASE1_SEA, CASE1_ON, CASE1_RPM, CASE1_PITCH = OC3_CASES[1]

#: schema key -> (value in the file's unit, the preset it mirrors); None: a numerical or model setting that
#: mirrors no preset (its default is checked for the unit round trip only)
MIRRORS = {
    "name": None, "description": None, "turbine": ("nrel5mw_oc3", "the OC3-Hywind turbine preset"),
    "model": None,
    "duration_s": (300.0, "OC3 study run length (oc3_case)"),
    "dt_s": (0.01, "OC3 study coupling step (oc3_case)"),
    "wind.speed_mps": (CASE1_WIND, "OC3 case 1 rated wind"),
    "wind.shear_exponent": (oc3_case(1).wind.shear_exponent, "OC3 power-law shear"),
    # the deck's tower top + shaft geometry give 90.0000034 m: the published 90 m to 1e-4 m
    "wind.reference_height_m": (round(nrel5mw_oc3().geometry.hub_height, 4), "NREL 5-MW hub height"),
    "wind.direction_deg": (0.0, "OC3 case 1: wind along +x"),
    "wind.tower_shadow": None, "wind.induction": None, "wind.induction_update_s": None,
    "wind.induction_time_constant_s": None, "wind.skewed_wake": None,
    # turbulent wind (issue 19): model settings; the IEC class default B mirrors no preset (OC3 is steady)
    "wind.kind": ("power_law", "OC3 study: power-law wind"), "wind.turbulence_file": None,
    "wind.turbulence_format": None, "wind.turbulence_model": None, "wind.iec_class": None,
    "wind.ti_percent": None, "wind.turbulence_seed": None, "wind.turbulence_dt_s": None,
    "wind.turbulence_duration_s": None, "wind.turbulence_spacing_m": None, "wind.mann_nx": None,
    "wind.mann_ny": None, "wind.mann_nz": None, "wind.mann_dx_m": None, "wind.mann_dy_m": None,
    "wind.mann_dz_m": None,
    "waves.kind": ("stokes2", "OC3 study: Stokes second-order regular waves"),
    "waves.period_s": (SEA_STATES[CASE1_SEA][0], "OC3 case 1 sea state 5 period"),
    "waves.amplitude_m": (SEA_STATES[CASE1_SEA][1], "OC3 case 1 sea state 5 amplitude"),
    "waves.heading_deg": (0.0, "OC3 case 1: waves along +x"),
    "waves.depth_m": (oc3hywind().water_depth, "OC3-Hywind water depth"),
    "waves.ramp_s": None,
    # irregular seas (issue 19): the reference sea state Hs 6 m, Tp 10 s; gamma the JONSWAP mean
    "waves.hs_m": None, "waves.tp_s": None,
    "waves.gamma": (3.3, "JONSWAP mean peak enhancement (Hasselmann et al. 1973; DNV-RP-C205 3.5.5)"),
    "waves.wave_seed": None, "waves.n_components": None, "waves.frequency_min_hz": None,
    "waves.frequency_max_hz": None, "waves.frequency_spacing": None, "waves.random_amplitudes": None,
    "waves.kinematics": None,
    "control.enabled": (CASE1_ON, "OC3 case 1: controllers on"),
    "control.controller": ("oc3", "OC3-Hywind controller of the turbine preset"),
    "control.rotor_speed_rpm": (_deck_value(ELASTODYN, "RotSpeed"), "ElastoDyn RotSpeed (rpm) of the deck"),
    "control.pitch_deg": (_deck_value(ELASTODYN, "BlPitch(1)"), "ElastoDyn BlPitch(1) (deg) of the deck"),
    "control.azimuth_deg": (_deck_value(ELASTODYN, "Azimuth"), "ElastoDyn Azimuth (deg) of the deck"),
    "control.discon_library": None, "control.discon_infile": None,   # paths for controller 'discon'
    "platform.name": ("oc3hywind", "the OC3-Hywind platform preset"),
    "platform.initial_surge_m": None, "platform.initial_sway_m": None, "platform.initial_heave_m": None,
    "platform.initial_roll_deg": None, "platform.initial_pitch_deg": None, "platform.initial_yaw_deg": None,
    "platform.start_at_equilibrium": None, "platform.strip_length_m": None, "platform.substeps": None,
    # mooring (issue 20): the quasi-static lines of the OC3 study by default; MoorDyn settings mirror no preset
    "mooring.model": ("quasi_static", "OC3 study: quasi-static lines (MAP++ in the OpenFAST decks)"),
    "mooring.moordyn_file": None, "mooring.dt_s": None, "mooring.segments": None, "mooring.output_nodes": None,
    # potential-flow hydrodynamics (issue 18): model settings (morison is the model fowt had before the switch;
    # ULEN 1 m and RdtnTMax 60 s are also the OC3 HydroDyn deck's values, but no repository preset holds them)
    "hydro.model": None, "hydro.wamit_root": None, "hydro.radiation_order": None, "hydro.wamit_ulen_m": None,
    "hydro.radiation_tmax_s": None,
    "aero.n_points": None, "aero.tip_loss": None, "aero.nacelle": None, "aero.tower": None,
    "aero.rho_air_kgpm3": (_deck_value(AERODYN, "AirDens"), "AeroDyn AirDens (kg/m^3) of the deck"),
    # unsteady aerodynamics (issue 18): off by default, so today's results stay (the deck itself has UA_Mod 3,
    # which fowt does not implement, and Wake_Mod 1: quasi-steady BEMT, no DBEMT)
    "aero.dynamic_stall": None, "aero.dynamic_inflow": None, "aero.dbemt_tau1_s": None,
    "structure.elastic_blades": None, "structure.n_elements": None, "structure.start_static": None,
    "structure.substeps": None,
    # drivetrain torsion (issue 18): rigid by default, so today's results stay (the OC3 deck has DrTrDOF True;
    # structure.drivetrain: torsional is ElastoDyn's)
    "structure.drivetrain": None,
    # the flexible tower (issue 18): rigid by default, so today's results stay (the OC3 deck has the four tower
    # DOFs; structure.tower: flexible is ElastoDyn's TFA1, TFA2, TSS1, TSS2)
    "structure.tower": None,
    "structure.initial_tower_top_fa_m": None, "structure.initial_tower_top_ss_m": None,
    # the blades' inertial loads of the moving rotor frame (issue 18): off by default, so today's results stay
    # and the fused path applies (ElastoDyn has them)
    "structure.blade_inertia": None,
    "output.every_n_steps": None, "output.checkpoint_every_s": None,
}


def _fields():
    """(dotted key, dataclass instance holding the default, field) for every schema key."""
    case = Case()
    out = []
    for f in _schema_fields(Case):
        if f.name in SECTIONS:
            sub = getattr(case, f.name)
            out += [(f"{_key(f)}.{_key(g)}", sub, g) for g in _schema_fields(type(sub))]
        else:
            out.append((_key(f), case, f))
    return out


def test_every_schema_key_is_covered():
    keys = [k for k, _, _ in _fields()]
    assert sorted(keys) == sorted(MIRRORS), set(keys) ^ set(MIRRORS)


@pytest.mark.parametrize("key", [k for k, v in MIRRORS.items() if v is not None])
def test_default_equals_the_preset_it_mirrors(key):
    expected, source = MIRRORS[key]
    rows = {r["key"]: r for r in schema_rows()}
    row = rows[key]
    obj, f = next((o, g) for k, o, g in _fields() if k == key)
    si = getattr(obj, f.name)
    if isinstance(expected, (str, bool)):
        assert row["default"] == expected == si, source
        return
    # as `fowt case show --schema` prints it (file unit) ...
    assert row["default"] == pytest.approx(expected, rel=1e-9, abs=1e-12), f"{key}: {source}"
    # ... and as the simulation gets it (SI: rad, rad/s)
    assert si == pytest.approx(expected * UNITS[row["unit"]], rel=1e-9, abs=1e-12), f"{key}: {source}"


def test_rotor_speed_default_is_rated_in_rad_per_s():
    """12.1 rpm = 1.2671 rad/s: the preset's rated rotor speed and the OC3 controller's rated generator speed
    through the gearbox (Jonkman 2009: 1173.7 rpm HSS / 97), not 12.1 rad/s (= 115.5 rpm)."""
    t = nrel5mw_oc3()
    omega = Case().control.rotor_speed
    assert omega == pytest.approx(t.rated_rotor_speed, rel=1e-9)
    assert omega == pytest.approx(t.controller("oc3").pc_ref_speed / t.drivetrain.gearbox_ratio, rel=1e-5)
    assert omega == pytest.approx(CASE1_RPM * RPM, rel=1e-12)


def test_units_round_trip_for_every_key():
    """For every key: file value x unit factor = the SI attribute, and a file leaving every key out is the
    default case."""
    for key, obj, f in _fields():
        unit = f.metadata.get("unit", "-")
        assert unit in UNITS, key
        x = getattr(obj, f.name)
        if isinstance(x, float):
            assert _file_value(obj, f) * UNITS[unit] == pytest.approx(x, rel=1e-12, abs=1e-15), key
    assert from_dict({}) == Case()
    assert from_dict({"control": {}}).control.rotor_speed == pytest.approx(12.1 * RPM)


def test_schema_and_a_case_without_rotor_speed_show_12_1_rpm(tmp_path, capsys):
    """`fowt case show --schema` and a case file that leaves rotor_speed_rpm out both say 12.1 rpm."""
    assert main(["case", "show", "--schema"]) == 0
    out = capsys.readouterr().out
    line = next(ln for ln in out.splitlines() if ln.startswith("control.rotor_speed_rpm"))
    assert re.split(r"\s+", line)[1:3] == ["rpm", "12.1"], line
    (tmp_path / "case.yaml").write_text("name: mine\ncontrol:\n  enabled: false\n")
    assert main(["case", "show", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert re.search(r"^\s+rotor_speed_rpm: 12\.1\s", out, re.M), out
    assert "115.5" not in out
    np.testing.assert_allclose(from_dict({"name": "x"}).control.rotor_speed, 12.1 * RPM)
