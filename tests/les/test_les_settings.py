"""LES settings of a case (``les.yaml``): the box length in rotor diameters and its validation."""

import pytest

from fowt.cases.presets import nrel5mw
from fowt.coupling.les import LESSettings, build_les_flow, load_les_settings
from fowt.errors import InputError


def test_domain_length_sets_the_box_from_inlet_to_outlet_in_rotor_diameters():
    t = nrel5mw()
    D = 2.0 * t.geometry.tip_radius
    flow = build_les_flow(t, wind_speed=11.4, settings=LESSettings(cells_per_radius=2.0, domain_length_d=9.0))
    g = flow.solver.grid
    assert g.nx * g.dx == pytest.approx(9.0 * D, rel=0.02)
    ref = build_les_flow(t, wind_speed=11.4, settings=LESSettings(cells_per_radius=2.0))
    # default: the rotor 2 D behind the inlet, 8.5 D of wake, the 0.5 D sponge
    assert ref.solver.grid.nx * ref.solver.grid.dx == pytest.approx(11.0 * D, rel=0.02)
    # the outlet relaxation layer sits at the end of the longer box
    assert flow.solver.sponge.x_end == pytest.approx(g.x0 + g.nx * g.dx)


def test_a_box_too_short_for_the_rotor_is_refused_naming_the_field(tmp_path):
    p = tmp_path / "les.yaml"
    p.write_text("domain_length_d: 2.5\n")
    with pytest.raises(InputError, match="domain_length_d"):
        load_les_settings(p)
    p.write_text("domain_lenght_d: 9\n")
    with pytest.raises(InputError, match="domain_length_d"):
        load_les_settings(p)


def test_one_tip_loss_rule_refuses_a_tip_factor_on_top_of_the_correction(tmp_path):
    """fowt.alm.tiploss.actuator_tip_loss: no factors with the filtered lifting-line correction (it models the tip
    vortex), Shen + Prandtl hub without it; shen/prandtl with the correction is an InputError saying why."""
    import dataclasses

    from fowt.alm.tiploss import TipLoss, actuator_tip_loss
    from fowt.cases.case import load_case
    from fowt.coupling.les import default_les_case
    from fowt.coupling.components import build_simulation

    assert actuator_tip_loss(TipLoss.AUTO, True) == (TipLoss.NONE, False)
    assert actuator_tip_loss(TipLoss.AUTO, False) == (TipLoss.SHEN, True)
    assert actuator_tip_loss(TipLoss.NONE, False) == (TipLoss.NONE, False)
    assert actuator_tip_loss(TipLoss.PRANDTL, False) == (TipLoss.PRANDTL, True)
    for tip in TipLoss:          # the engineering model's BEM induction holds the losses: no factor, whatever asked
        assert actuator_tip_loss(tip, False, induction=True) == (TipLoss.NONE, False)
    for tip in (TipLoss.SHEN, TipLoss.PRANDTL):
        with pytest.raises(InputError, match="counts the tip loss twice"):
            actuator_tip_loss(tip, True)
    with pytest.raises(InputError, match="aero.tip_loss.*TipLoss.AUTO"):      # a string is parsed where it is read
        actuator_tip_loss("shen", False)
    c = default_les_case(duration=1.0)
    assert c.aero.tip_loss is TipLoss.AUTO
    c = dataclasses.replace(c, aero=dataclasses.replace(c.aero, tip_loss=TipLoss.SHEN, n_points=8),
                            platform=dataclasses.replace(c.platform, name="fixed"),
                            structure=dataclasses.replace(c.structure, elastic_blades=False))
    c.write(tmp_path)
    (tmp_path / "les.yaml").write_text("cells_per_radius: 2\n")
    with pytest.raises(InputError, match="aero.tip_loss.*shen.*fllc: false"):
        build_simulation(load_case(tmp_path))
    (tmp_path / "les.yaml").write_text("cells_per_radius: 2\nfllc: false\n")     # coarse, no correction: Shen
    sim = build_simulation(load_case(tmp_path))
    assert sim.flow.fllc is None and sim.rotor.line.tip_loss is TipLoss.SHEN and sim.rotor.line.hub_loss
