"""The per-element BEM induction of the engineering model (wind.induction: element, fowt.alm.element_bem) and
its skewed-wake correction (wind.skewed_wake): the axisymmetric BEM where the flow is axisymmetric, Pitt and
Peters' redistribution where the wake is skewed, the same bits on the fused and the per-step path."""

import dataclasses

import numpy as np
import pytest

pytest.importorskip("numba")

from fowt.alm import TipLoss  # noqa: E402
from fowt.cases.case import Case  # noqa: E402
from fowt.cases.oc3 import oc3_case  # noqa: E402
from fowt.cases.presets import nrel5mw_oc3  # noqa: E402
from fowt.coupling.components import ActuatorRotor, build_simulation  # noqa: E402
from fowt.coupling.engineering import EngineeringFlow  # noqa: E402
from fowt.coupling.loop import Simulation  # noqa: E402
from fowt.errors import InputError  # noqa: E402


def _axisymmetric(induction, skew=False):
    """A rotor without shaft tilt, precone and prebend in uniform axial wind, rigid, fixed speed and platform
    (every element's normal along the wind)."""
    t = nrel5mw_oc3()
    ba = t.blade_aero
    t = dataclasses.replace(t, geometry=dataclasses.replace(t.geometry, shaft_tilt=0.0, precone=0.0),
                            blade_aero=dataclasses.replace(ba, prebend=np.zeros_like(ba.prebend),
                                                           sweep=np.zeros_like(ba.sweep)))
    case = Case()
    case = dataclasses.replace(case, wind=dataclasses.replace(case.wind, kind="steady", speed=10.0,
                                                              induction=induction, skewed_wake=skew),
                               control=dataclasses.replace(case.control, enabled=False, pitch=0.0))
    rotor = ActuatorRotor(t, n_points=case.aero.n_points, tip_loss=TipLoss.NONE, hub_loss=False, nacelle=False,
                          tower=False)
    flow = EngineeringFlow(case.wind, t, n_points=case.aero.n_points)
    flow.attach_rotor(rotor._fast)
    return Simulation(case, rotor=rotor, flow=flow), flow


def test_per_element_bem_is_the_axisymmetric_bem_in_axisymmetric_flow():
    sims = {}
    for ind in ("bem", "element"):
        sim, flow = _axisymmetric(ind)
        rows = [sim.step() for _ in range(3)]
        sims[ind] = (sim, flow, rows[-1])
    sim, flow, row = sims["element"]
    a_el = flow._element_ws[2][:2]                    # a, a' of every blade point
    B = sim.n_blades
    np.testing.assert_allclose(a_el[0], np.tile(sims["bem"][1].a, B), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(a_el[1], np.tile(sims["bem"][1].ap, B), rtol=1e-9, atol=1e-12)
    for k in ("rotor_thrust_N", "rotor_torque_Nm"):
        assert row[k] == pytest.approx(sims["bem"][2][k], rel=1e-9)
    # and the skew correction is inert without skew (the shaft along the wind: chi = 0)
    sim_s, flow_s = _axisymmetric("element", skew=True)
    r_s = [sim_s.step() for _ in range(3)][-1]
    assert r_s["rotor_thrust_N"] == pytest.approx(row["rotor_thrust_N"], rel=1e-12)
    assert np.all(flow_s._element_ws[2][2] == 1.0)


def test_skewed_wake_redistributes_the_induction_as_pitt_and_peters():
    # the OC3 rotor (5 deg shaft tilt) in steady wind: chi_0 = 5 deg between the hub's relative wind and the
    # shaft, a (1 + 15 pi / 32 (r / R) tan(chi / 2) cos psi), chi = (1 + 0.6 a_mean) chi_0, psi from the
    # direction the in-plane wind blows to
    c = oc3_case(1, duration=1.0)
    c = dataclasses.replace(c, platform=dataclasses.replace(c.platform, name="fixed"),
                            structure=dataclasses.replace(c.structure, elastic_blades=False),
                            control=dataclasses.replace(c.control, enabled=False),
                            wind=dataclasses.replace(c.wind, induction="element", skewed_wake=True))
    sim = build_simulation(c)
    for _ in range(3):
        sim.step()
    f = sim.rotor._fast
    fac = sim.flow._element_ws[2][2]
    nb = f.n_blade_points
    shaft, apex = f.rv[0], f.rv[0 + 0]
    from fowt.alm import _kernel as K

    shaft, apex, hv = f.rv[K.RV_SHAFT], f.rv[K.RV_APEX], f.rv[K.RV_HUB_VEL]
    u_hub = sim.flow._free_speed(float(apex[2])) * sim.flow.direction - hv
    ax = u_hub @ shaft
    inplane = u_hub - ax * shaft
    chi0 = np.arctan2(np.linalg.norm(inplane), ax)
    assert np.degrees(chi0) == pytest.approx(5.0, abs=1e-6)
    a_skewed = sim.flow._element_ws[2][0]
    a_mean = np.mean(a_skewed / fac)
    d = f.pts[0, :nb] - apex
    q = d - (d @ shaft)[:, None] * shaft
    r = np.linalg.norm(q, axis=1)
    cos_psi = q @ (inplane / np.linalg.norm(inplane)) / r
    expected = 1 + 15 * np.pi / 32 * (r / 63.0) * np.tan(0.5 * (1 + 0.6 * a_mean) * chi0) * cos_psi
    np.testing.assert_allclose(fac, expected, rtol=1e-9)
    # the wake of the up-tilted rotor is skewed upwards: more induction on the upper half of the disc
    up = d[:, 2] > 0.5 * r
    assert np.all(fac[up] > 1.0) and np.all(fac[d[:, 2] < -0.5 * r] < 1.0)


def test_fused_path_runs_the_per_element_induction_bit_for_bit():
    c = oc3_case(1, duration=1.0)
    c = dataclasses.replace(c, wind=dataclasses.replace(c.wind, induction="element", skewed_wake=True))
    a, b = build_simulation(c, fused=False), build_simulation(c, fused=True)
    rows_a = [a.step() for _ in range(50)]
    buf = np.empty((50, b.row_layout().width))
    done = 0
    while done < 50:
        k, _ = b._fused.advance(b, buf[done:]) if b._fused.chunk_ready(b) else (0, 0)
        if k == 0:
            b._step_into(buf[done])
            k = 1
        done += k
    assert b._fused.n_steps > 40
    for ra, vb in zip(rows_a, buf):
        rb = b.row_dict(vb)
        for name in ra:
            assert np.array_equal(ra[name], rb[name]), name


def test_unsupported_combinations_are_named():
    c = Case()
    w = dataclasses.replace(c.wind, induction="element")
    with pytest.raises(InputError, match="dynamic_inflow"):
        EngineeringFlow(w, nrel5mw_oc3(), dynamic_inflow="oye")
    with pytest.raises(InputError, match="skewed_wake"):
        EngineeringFlow(dataclasses.replace(c.wind, skewed_wake=True), nrel5mw_oc3())
    flow = EngineeringFlow(w, nrel5mw_oc3(), compiled=False)
    with pytest.raises(InputError, match="compiled"):
        flow.attach_rotor(None)
