"""Regression: blade torsion of the explicitly coupled elastic blades stays small in OC3 case 1.

The torsion load is the aerodynamic moment about the pitch axis (airfoil cm plus the lift at AeroDyn's
aerodynamic-centre offsets). Fed explicitly to the beams at dt = 0.01 s without the matching pitch-rate
moment, the first torsion mode (~5.5 Hz) flutters within a few seconds and grows to tens of degrees,
dropping the power to 2 MW. Physically the torsion stays near its static value (about 0 deg at rated: the
lift at the AC nearly cancels the cm moment) and the controller holds 5 MW. Coarse discretisation (12
actuator points, 8 beam elements) keeps the instability (it appears at 20/10 and 50/20 alike) at ~1/5 of
the cost.
"""

import dataclasses

import numpy as np
import pytest

pytest.importorskip("fowt.alm.line")
pytest.importorskip("fowt.struct.blades")
pytest.importorskip("fowt.control.baseline")

from fowt.cases.oc3 import oc3_case  # noqa: E402
from fowt.coupling.components import build_simulation  # noqa: E402
from fowt.coupling.loop import run_simulation  # noqa: E402
from fowt.coupling.output import read_run  # noqa: E402

DURATION = 10.0
START = 2.0          # s: after the start transient (static start, controller settling)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    case = oc3_case(1, duration=DURATION)
    case = dataclasses.replace(case, aero=dataclasses.replace(case.aero, n_points=12),
                               structure=dataclasses.replace(case.structure, elastic_blades=True, n_elements=8))
    sim = build_simulation(case)
    assert sim.blades is not None
    path = run_simulation(sim, tmp_path_factory.mktemp("torsion") / "run.h5", progress=False)
    return read_run(path)


def _window(run):
    t = run.time
    return (t >= START) & (t <= DURATION + 1e-9)


def test_tip_torsion_stays_small(run):
    tors = np.asarray(run.channels["tip_torsion_deg"])[_window(run)]     # (n, n_blades)
    assert np.isfinite(tors).all()
    assert tors.std(axis=0).max() < 1.0
    assert np.abs(tors).max() < 3.0


def test_generator_power_near_rated(run):
    p = np.asarray(run.channels["gen_power_W"])[_window(run)]
    assert p.mean() == pytest.approx(5.0e6, rel=0.10)
    assert p.min() > 0.8 * 5.0e6


def test_divergence_guard_stops_unphysical_torsion():
    """Tip torsion of 20 deg (what the flutter reached) is a divergence with an explanation; 5 deg is not."""
    from fowt.coupling.loop import check_row
    from fowt.errors import DivergenceError

    row = {"time_s": 6.5, "tip_torsion_deg": np.array([0.5, -20.0, 3.0])}
    with pytest.raises(DivergenceError, match="tip_torsion_deg.*flutter"):
        check_row(row)
    check_row({"time_s": 6.5, "tip_torsion_deg": np.array([0.5, -5.0, 3.0])})
