"""The built-in LES in turbulent wind (issue 19): the box, conditioned for the grid (fowt.wind.resolve.les_box:
solenoidal, resolvable scales, u variance restored), enters through the inlet plane (Taylor, trilinear, the mean
profile outside the box's grid), the initial field is the box convected through the domain and projected
divergence-free, and the turbulence reaches the rotor plane (no rotor) with the box's TI, Kaimal and Mann alike.
The wake behind the coupled rotor in this inflow: test_les_turbulent_wake.py."""

import dataclasses
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("openfast_io.turbsim_file")

from fowt.cases.presets import turbine as get_turbine  # noqa: E402
from fowt.coupling.les import LESSettings, box_inflow, build_les_flow  # noqa: E402
from fowt.solver.inflow import power_law_wind  # noqa: E402
from fowt.wind.box import read_bts  # noqa: E402
from fowt.wind.resolve import les_inflow_box  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "coupling"))
from test_coupling_turbulent import _write_bts  # noqa: E402


def test_inlet_plane_carries_the_conditioned_box_and_the_initial_field_is_divergence_free(tmp_path):
    box = read_bts(_write_bts(tmp_path / "box.bts", 11.4))
    t = get_turbine("nrel5mw_oc3")
    flow = build_les_flow(t, wind_speed=11.4, settings=LESSettings(cells_per_radius=3, average_start=0.0),
                          hub=(0.0, 0.0, 90.0), box=box)
    s = flow.solver
    g = s.grid
    vals = s.bc._inlet_values(3.7)
    # the box the LES takes: conditioned for its cell (solenoidal, resolvable scales, u variance restored)
    mean = power_law_wind(11.4, 90.0, 0.14)
    lbox = les_inflow_box(box, g.dx, 0.0, mean)
    assert lbox.y[0] < box.y[0] and lbox.z[-1] > box.z[-1]
    # u at the inlet faces (x0, yc, zc): that box at tau = t - x0 / U inside its grid, the power law outside
    Y, Z = np.meshgrid(g.yc, g.zc_g, indexing="ij")
    pts = np.column_stack([np.full(Y.size, g.x0), Y.ravel(), Z.ravel()])
    inside = (pts[:, 1] >= lbox.y[0]) & (pts[:, 1] <= lbox.y[-1]) & (pts[:, 2] >= lbox.z[0]) & \
        (pts[:, 2] <= lbox.z[-1])
    assert inside.sum() > 20
    np.testing.assert_allclose(vals[0].ravel()[inside], lbox.velocity(pts[inside], 3.7)[:, 0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(vals[0].ravel()[~inside], mean(0.0, 0.0, 0.0, pts[~inside, 2])[0], rtol=0,
                               atol=1e-12)
    # the box's turbulence is there (it correlates with the raw box on the inlet plane)
    core = inside & (np.abs(pts[:, 1]) < 60.0) & (pts[:, 2] > 30.0) & (pts[:, 2] < 150.0)
    raw = box.velocity(pts[core], 3.7)[:, 0]
    assert np.corrcoef(vals[0].ravel()[core], raw)[0, 1] > 0.5
    # the initial field: turbulent (the box convected through the domain) and divergence-free
    v = s.cell_velocity()[1, 1:-1, 1:-1, 1:-1]
    zc = g.zc_g[1:-1]
    core = v[:, np.abs(g.yc[1:-1] if g.yc.size == v.shape[1] + 2 else g.yc) < 60, :][:, :, (zc > 40) & (zc < 150)]
    assert np.std(core) > 0.2
    assert s.divergence_max() < 1e-8 * 11.4 / g.dx
    # the callable is what the LES inlet holds
    f = box_inflow(lbox, mean)
    np.testing.assert_array_equal(f(3.7, g.x0, g.yc[:, None], g.zc_g[None, :])[0], vals[0])


#: LES resolution of the TI check: R / 8 (the default of the coupled LES case). Measured (seed 1, 200 s, five
#: rotor-plane points 2 D from the inlet), TI at the rotor / the box's own TI there: with the box taken raw, a
#: Kaimal (Veers) box 0.85 and a Mann box 0.90 (the projection removed their divergent parts: a Veers box's
#: u, v, w are independent, a Mann box read first plane first is mirrored against its generator); with the box
#: conditioned for the grid (fowt.wind.resolve.les_box: solenoidal, filtered to 4 cells, u variance restored),
#: Kaimal 0.99 and Mann 1.00 (points 0.83-1.10).
CELLS_PER_RADIUS = 8.0


def _generated_box(tmp_path_factory, model):
    """A generated box at TI 10 % (uniform mean 11.4 m/s, 240 s), as a case with these keys gets it."""
    pytest.importorskip("hipersim" if model == "mann" else "pyconturb")
    from fowt.cases.oc3 import oc3_case
    from fowt.cases.turbulence import box_for_case

    d = tmp_path_factory.mktemp(model)
    c = oc3_case(1, duration=240.0)
    w = dataclasses.replace(c.wind, kind="turbulent", ti_percent=10.0, shear_exponent=0.0, turbulence_model=model)
    c = c.replace(wind=w, file=str(d / "case.yaml"))
    return box_for_case(c, get_turbine(c.turbine))


@pytest.fixture(scope="module")
def mann_box(tmp_path_factory):
    return _generated_box(tmp_path_factory, "mann")


@pytest.fixture(scope="module")
def kaimal_box(tmp_path_factory):
    return _generated_box(tmp_path_factory, "kaimal")


@pytest.mark.slow
@pytest.mark.parametrize("model", ["kaimal", "mann"])
def test_rotor_plane_ti_without_a_rotor_is_the_box_ti(model, request):
    """A generated box at TI 10 % (Kaimal: pyconturb's Veers method; Mann: hipersim) through the LES inlet: over
    200 s the TI at five rotor-plane points 2 D downstream of the inlet is within 10 % of the box's own TI at
    those points and times (the issue's bar is 15 %; measured 0.99 and 1.00 of it), and the signals
    correlate (the same realisation: the box convected by Taylor's hypothesis)."""
    box = request.getfixturevalue(f"{model}_box")
    t = get_turbine("nrel5mw_oc3")
    flow = build_les_flow(t, wind_speed=11.4, shear_exponent=0.0, hub=(0.0, 0.0, 90.0), box=box,
                          settings=LESSettings(cells_per_radius=CELLS_PER_RADIUS, average_start=0.0))
    pts = np.array([[0.0, 0.0, 90.0], [0.0, 30.0, 90.0], [0.0, -30.0, 90.0], [0.0, 0.0, 120.0], [0.0, 0.0, 60.0]])
    les, ref = [], []
    while flow.time < 230.0:
        flow.advance(0.5)
        if flow.time >= 30.0:
            les.append(flow.sample(pts)[:, 0])
            ref.append(box.velocity(pts, flow.time)[:, 0])
    les, ref = np.array(les), np.array(ref)
    ti_les, ti_box = les.std(0) / les.mean(0), ref.std(0) / ref.mean(0)
    assert 0.06 < ti_box.mean() < 0.13                          # a TI 10 % box over this 200 s window
    assert ti_les.mean() == pytest.approx(ti_box.mean(), rel=0.10), (ti_les, ti_box)
    assert np.corrcoef(les[:, 0], ref[:, 0])[0, 1] > 0.6
