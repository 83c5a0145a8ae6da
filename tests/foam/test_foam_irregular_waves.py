"""interFoam with the case's irregular sea at its inlet (issue 19): the VOF case written from a JONSWAP case runs
ESI's irregularMultiDirectional inlet, and the inlet's free surface follows the case sea's elevation there (the
same components and seed as the engineering model and the built-in LES), ramped linearly as OpenFOAM ramps."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from fowt.cases.foam import spec_from_case, write_foam_case
from fowt.cases.oc3 import oc3_case
from fowt.coupling.openfoam import openfoam_adapter

pytestmark = [pytest.mark.openfoam, pytest.mark.slow]

INFO, WHY = openfoam_adapter()
if INFO is None:
    pytest.skip(f"OpenFOAM or the fowt adapter is not installed ({WHY})", allow_module_level=True)


def test_interfoam_runs_the_irregular_inlet_with_the_case_sea(tmp_path):
    from fowt.coupling.openfoam import run_coupled, run_mesh

    case = oc3_case(1, duration=0.5)
    case = case.replace(dt=0.1, waves=dataclasses.replace(case.waves, kind="jonswap", hs=6.0, tp=10.0, gamma=3.3,
                                                            seed=2, n_components=100, ramp=0.25))
    spec = spec_from_case(case).with_(variant="vof", scale=0.5, cell_size=24.0, rotor_refinement=1,
                                      surface_refinement=1, n_steps=5, write_interval=5, timeout=30.0)
    root = write_foam_case(spec, tmp_path / "vof")
    assert run_mesh(root) == "Mesh OK"
    summary = run_coupled(root, transport="socket", progress=False)
    assert summary["status"] == "ok", summary
    log = (root / "log.interFoam").read_text()
    assert "irregularMultiDirectional" in log and "End" in log
    rows = np.loadtxt(root / "postProcessing/inletWaterColumn/0/surfaceFieldValue.dat", comments="#", ndmin=2)
    t, column = rows[:, 0], rows[:, -1]
    lo, hi = spec.domain
    measured = column / (hi[1] - lo[1]) + lo[2]
    sea = dataclasses.replace(case.waves, ramp=0.0).build()
    eta = np.minimum(t / spec.wave_ramp_time, 1.0) * sea.elevation(lo[0], 0.0, t)
    assert np.ptp(eta) > 0.05 * case.waves.hs                   # the sea moves the inlet surface
    np.testing.assert_allclose(measured, eta, atol=2e-3 * case.waves.hs)
