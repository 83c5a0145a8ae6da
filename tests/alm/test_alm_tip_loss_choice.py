"""The tip-loss choice is one enum (fowt.alm.TipLoss) with one rule (actuator_tip_loss): file strings are parsed
where they are read (the case schema, the command line), every default resolves through the rule to the factors
each API applied before the enum (a line alone: Shen + hub; the rotor slot alone: none; a case: auto)."""

import numpy as np
import pytest

from fowt.alm import TipLoss
from fowt.alm.bem import bem_rotor
from fowt.alm.line import ActuatorLine
from fowt.cases.case import AeroSpec, from_dict, load_case
from fowt.cases.presets import nrel5mw
from fowt.errors import InputError


def test_the_case_file_string_is_parsed_into_the_enum_and_written_back_as_the_string(tmp_path):
    assert AeroSpec().tip_loss is TipLoss.AUTO
    for m in TipLoss:
        c = from_dict({"aero": {"tip_loss": m.value}})
        assert c.aero.tip_loss is m
        c.write(tmp_path)
        assert f"tip_loss: {m.value} " in (tmp_path / "case.yaml").read_text()
        assert load_case(tmp_path).aero.tip_loss is m
    with pytest.raises(InputError, match=r"aero.tip_loss.*'shenn'.*auto, shen, prandtl, none.*did you mean 'shen'"):
        from_dict({"aero": {"tip_loss": "shenn"}})
    with pytest.raises(InputError, match="aero.tip_loss.*a string"):
        from_dict({"aero": {"tip_loss": False}})


def test_parse_names_field_value_and_the_allowed_strings():
    assert TipLoss.parse("prandtl") is TipLoss.PRANDTL
    with pytest.raises(InputError, match=r"--tip-loss.*'auto'.*prandtl, none"):
        TipLoss.parse("auto", field="--tip-loss", allowed=(TipLoss.PRANDTL, TipLoss.NONE))


def test_defaults_resolve_as_before_and_strings_or_bools_are_refused_by_the_library():
    t = nrel5mw()
    line = ActuatorLine(t, 10)
    assert line.tip_loss is TipLoss.SHEN and line.hub_loss         # AUTO for a line alone: Shen + Prandtl hub
    assert ActuatorLine(t, 10, tip_loss=TipLoss.NONE).tip_loss is TipLoss.NONE
    for bad in ("shen", None, True):
        with pytest.raises(InputError, match="tip_loss.*TipLoss.SHEN"):
            ActuatorLine(t, 10, tip_loss=bad)
    with pytest.raises(InputError, match="tip_loss"):
        bem_rotor(t, 11.4, 1.2, 0.0, tip_loss=TipLoss.AUTO)           # the BEM rotor takes a factor, not the rule
    a = bem_rotor(t, 11.4, 1.2, 0.0, n_sections=20)
    b = bem_rotor(t, 11.4, 1.2, 0.0, n_sections=20, tip_loss=TipLoss.PRANDTL)
    c = bem_rotor(t, 11.4, 1.2, 0.0, n_sections=20, tip_loss=TipLoss.NONE)
    assert a.power == b.power and np.array_equal(a.tip_loss, b.tip_loss)   # the default is Prandtl's factor
    assert c.tip_loss[-1] == 1.0 > 0.9 > a.tip_loss[-1]               # no tip factor: F = 1 at the tip (hub kept)
    assert c.power > a.power                                           # and more power without the tip loss


def test_the_rotor_slot_alone_runs_without_factors():
    from fowt.coupling.components import ActuatorRotor

    r = ActuatorRotor(nrel5mw(), n_points=10, compiled=False)
    assert r.line.tip_loss is TipLoss.NONE and not r.line.hub_loss   # the engineering model's induction holds them
