"""LES settings of a case (``les.yaml``): the box length in rotor diameters and its validation."""

import pytest

from fowt.cases.presets import nrel5mw
from fowt.coupling.builtin import LESSettings, build_les_flow, load_les_settings
from fowt.errors import InputError


def test_domain_length_sets_the_box_from_inlet_to_outlet_in_rotor_diameters():
    t = nrel5mw()
    D = 2.0 * t.geometry.tip_radius
    flow = build_les_flow(t, wind_speed=11.4, settings=LESSettings(cells_per_radius=2.0, domain_length_d=9.0))
    g = flow.solver.grid
    assert g.nx * g.dx == pytest.approx(9.0 * D, rel=0.02)
    ref = build_les_flow(t, wind_speed=11.4, settings=LESSettings(cells_per_radius=2.0))
    assert ref.solver.grid.nx * ref.solver.grid.dx == pytest.approx(784.0 * D / 126.0, rel=0.02)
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
