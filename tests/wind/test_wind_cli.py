"""`fowt new ... --wind turbulent --ti 14 --iec-class B --seed 3` writes the agreed case keys (SCHEMA.md)."""

import pytest

from fowt.cases.case import WindSpec, load_case
from fowt.cli import main


def test_fowt_new_writes_the_turbulent_wind_keys(tmp_path):
    assert main(["new", "oc3", "--case", "1", "--wind", "turbulent", "--ti", "14", "--iec-class", "B",
                 "--turbulence-model", "mann", "--seed", "3", "-o", str(tmp_path / "c")]) == 0
    w = load_case(tmp_path / "c").wind
    assert (w.kind, w.ti_percent, w.iec_class, w.turbulence_model, w.turbulence_seed) == \
        ("turbulent", 14.0, "B", "mann", 3)
    assert w.speed == pytest.approx(11.4) and w.turbulence_file == ""


def test_turbulence_options_need_turbulent_wind_and_steady_is_uniform(tmp_path, capsys):
    assert main(["new", "oc3", "--ti", "14", "-o", str(tmp_path / "d")]) != 0
    assert "field '--wind' = 'power_law'; expected turbulent" in capsys.readouterr().err
    assert WindSpec(kind="steady", shear_exponent=0.2).shear_exponent == 0.0
    assert main(["new", "oc3", "--wind", "steady", "-o", str(tmp_path / "e")]) == 0
    assert load_case(tmp_path / "e").wind.shear_exponent == 0.0
