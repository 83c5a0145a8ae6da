"""The default LES case is the validated actuator line (issue 17): on a fixed platform in uniform inflow (rigid
blades, prescribed 12.1 rpm and 0 deg, no tower or nacelle: the harness's operating point) the coupled loop with
the default case's settings -- dt 0.01 s, the multi-rate flow step, the line kernel, the filtered lifting-line
correction and the tip-loss rule -- gives the rotor power and thrust of the validation harness
(:func:`fowt.coupling.les.validation.uniform_inflow_rotor`, ForcePipeline) at the same grid (R/8) and box within 1 %."""

from __future__ import annotations

import pytest

pytestmark = pytest.mark.slow


def test_default_case_in_uniform_inflow_matches_the_validation_harness():
    from fowt.cases.presets import turbine
    from fowt.coupling.les import default_les_case
    from fowt.coupling.les.validation import coupled_uniform_inflow_rotor, uniform_inflow_rotor

    case = default_les_case(duration=16.0)
    t = turbine(case.turbine)
    ref = uniform_inflow_rotor(t, cells_per_radius=8, n_points=case.aero.n_points)
    got = coupled_uniform_inflow_rotor(case, cells_per_radius=8, duration=16.0)
    print({k: got[k] for k in ("power_W", "thrust_N", "wall_s")}, {k: ref[k] for k in ("power_W", "thrust_N")})
    assert got["fllc"] and got["span_eps"] == ref["span_eps_over_dx"] and got["tip_loss"] == "none"
    assert not got["hub_loss"] and ref["tip_loss"] == "none"
    assert got["cells"] == ref["cells"]
    # both statistically settled: the last two revolutions agree
    assert got["power_W"] == pytest.approx(got["power_prev_rev_W"], rel=0.03)
    assert got["power_W"] == pytest.approx(ref["power_W"], rel=0.01)
    assert got["thrust_N"] == pytest.approx(ref["thrust_N"], rel=0.01)
