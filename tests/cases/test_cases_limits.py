"""Physically impossible input is refused before a run starts, naming the key, the value and the limit crossed
(issue 15); wind below cut-in runs with the coefficients undefined (NaN), not -1e19."""

import hashlib
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from fowt.cases.case import Case, load_case
from fowt.cases.limits import MAX_WIND_SPEED, breaking_amplitude, check_case_limits
from fowt.cases.platform import oc3hywind
from fowt.cases.presets import data_dir, turbine
from fowt.cli import main
from fowt.errors import InputError
from fowt.hydro.waves import GRAVITY


def snapshot(root: Path) -> dict:
    return {str(p): hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(root.rglob("*")) if p.is_file()}


def case_dir(tmp_path, **changes) -> Path:
    """OC3 case 1 (2 s) with changes {"section.key": value} or {"key": value} in file units."""
    d = tmp_path / "case"
    assert main(["new", "oc3", "--case", "1", "--duration", "2", "-o", str(d)]) == 0
    data = yaml.safe_load((d / "case.yaml").read_text())
    for k, v in changes.items():
        sec, _, key = k.rpartition(".")
        (data[sec] if sec else data)[key] = v
    (d / "case.yaml").write_text(yaml.safe_dump(data))
    return d


def refused_run(d: Path, capsys, *words) -> str:
    capsys.readouterr()
    before = snapshot(d)
    code = main(["run", str(d), "--no-progress"])
    err = capsys.readouterr().err
    assert code == 2, err
    assert "Traceback" not in err
    for w in words:
        assert w in err, (w, err)
    assert snapshot(d) == before       # nothing written, nothing changed
    return err


def test_depth_shallower_than_the_spar_draft(tmp_path, capsys):
    assert oc3hywind().draft == pytest.approx(120.0)
    refused_run(case_dir(tmp_path, **{"waves.depth_m": 100.0}), capsys, "waves.depth_m", "100", "> 120 m",
                "draft")


def test_wave_past_the_breaking_limit(tmp_path, capsys):
    err = refused_run(case_dir(tmp_path, **{"waves.amplitude_m": 60.0}), capsys, "waves.amplitude_m", "60",
                      "breaking limit")
    assert "Miche" in err


def test_breaking_limit_deep_and_finite_depth():
    # deep water: L = g T^2 / (2 pi), H_max = L / 7 (Michell 1893)
    T = 9.7
    a_max, L, s = breaking_amplitude(T, 1e4)
    assert L == pytest.approx(GRAVITY * T ** 2 / (2 * np.pi), rel=1e-9)
    assert s == pytest.approx(1 / 7, rel=1e-9) and a_max == pytest.approx(L / 14, rel=1e-9)
    # shallow water: L -> T sqrt(g d) and the limit H/L = tanh(kd)/7 -> kd/7, i.e. H_max -> 2 pi d / 7
    a_sh, L_sh, s_sh = breaking_amplitude(60.0, 5.0)
    assert L_sh == pytest.approx(60.0 * np.sqrt(GRAVITY * 5.0), rel=2e-3)
    assert 2 * a_sh == pytest.approx(2 * np.pi * 5.0 / 7, rel=2e-3)
    # the OC3 sea state is far below it
    assert 3.66 < breaking_amplitude(9.7, 320.0)[0]


def test_dt_past_the_stability_limit_of_the_blade_modes(tmp_path, capsys):
    err = refused_run(case_dir(tmp_path, dt_s=1.0), capsys, "dt_s", "1.0", "omega dt <= 2", "Hz")
    assert "flap" in err or "edge" in err


def test_dt_bound_is_two_over_omega_of_the_highest_coupled_mode():
    from fowt.struct.beam import BladeBeam

    t = turbine("nrel5mw_oc3")
    case = Case()
    f = BladeBeam(t.blade_structure, hub_radius=t.geometry.hub_radius,
                  n_elements=case.structure.n_elements).modes(3, rotor_speed=case.control.rotor_speed,
                                                            pitch=0.0).frequencies.max()
    bound = 1.0 / (np.pi * f)
    check_case_limits(case.replace(dt=0.01), t)                       # the default step passes
    n = int(np.ceil(1.0 / (1.01 * bound)))
    with pytest.raises(InputError, match="dt_s"):
        check_case_limits(Case(dt=1.01 * bound, duration=n * 1.01 * bound), t)


def test_wind_above_the_extreme_gust(tmp_path, capsys):
    refused_run(case_dir(tmp_path, **{"wind.speed_mps": 200.0}), capsys, "wind.speed_mps", "200",
                f"<= {MAX_WIND_SPEED:g} m/s", "IEC 61400-1")


def test_duplicate_yaml_key(tmp_path, capsys):
    d = tmp_path / "dup"
    d.mkdir()
    (d / "case.yaml").write_text("name: dup\nwind:\n  speed_mps: 8.0\n  shear_exponent: 0.1\n  speed_mps: 11.4\n")
    refused_run(d, capsys, "speed_mps", "line 5", "line 3", "duplicate")


@pytest.mark.parametrize("text", ["", "# only a comment\n", "---\n"])
def test_empty_case_file(tmp_path, capsys, text):
    d = tmp_path / "empty"
    d.mkdir()
    (d / "case.yaml").write_text(text)
    refused_run(d, capsys, "case.yaml", "'case'", "empty file", "fowt new")


def test_relative_turbine_path_is_taken_from_the_case_directory(tmp_path, monkeypatch):
    from fowt.coupling.components import case_turbine

    d = tmp_path / "mycase"
    shutil.copytree(data_dir("nrel5mw"), d / "deck")
    (d / "case.yaml").write_text("name: own\nturbine: deck/NREL-5MW.fst\n")
    monkeypatch.chdir(tmp_path)                  # not the case directory
    t = case_turbine(load_case(d))
    assert Path(t.source).resolve() == (d / "deck" / "NREL-5MW.fst").resolve()
    assert t.geometry.tip_radius == pytest.approx(63.0)


def test_run_at_zero_wind_idles_with_coefficients_undefined(tmp_path, capsys):
    from fowt.coupling.output import read_run

    d = case_dir(tmp_path, **{"wind.speed_mps": 0.0}, duration_s=0.2)
    assert main(["run", str(d), "--no-progress"]) == 0
    r = read_run(d / "run.h5")
    assert np.all(r["inflow_rel_mps"] < 0.1)
    for name in ("cp", "ct", "tsr"):
        assert np.isnan(r[name]).all(), name
    assert "undefined" in r.descriptions["cp"]
    # no inflow: the aerodynamic torque only brakes the rotor, which slows down
    assert np.all(r["rotor_torque_Nm"] <= 0.0)
    assert r["rotor_speed_rpm"][-1] < r["rotor_speed_rpm"][0]
    # every other channel stays finite
    for name in ("gen_power_W", "rotor_thrust_N", "platform_surge_m"):
        assert np.isfinite(r[name]).all()
