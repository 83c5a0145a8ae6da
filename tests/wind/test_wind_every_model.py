"""Issue 19's last "done when": `fowt new oc3 --case 1 --wind turbulent --ti 14 --waves jonswap --hs 6 --tp 10`
writes a case that runs in every flow model -- the engineering model, the built-in LES (a short coarse run) and
OpenFOAM (`fowt foam` writes the box as timeVaryingMappedFixedValue boundary data on the air inlet and the case
sea as ESI's irregular wave inlet; interFoam runs it) -- each seeing the same generated box (one file next to the
case) and the same sea."""

from __future__ import annotations

import shutil
import subprocess

import numpy as np
import pytest

pytest.importorskip("openfast_io.turbsim_file")
pytest.importorskip("pyconturb")

from fowt.cases.case import load_case  # noqa: E402
from fowt.cli import main  # noqa: E402
from fowt.coupling.output import read_run  # noqa: E402
from fowt.wind.box import read_bts  # noqa: E402

COMMAND = ["new", "oc3", "--case", "1", "--wind", "turbulent", "--ti", "14", "--waves", "jonswap", "--hs", "6",
           "--tp", "10"]


@pytest.fixture(scope="module")
def case_dir(tmp_path_factory):
    """The case of the issue's command (2 s long: the generated box lasts its 60 s minimum)."""
    d = tmp_path_factory.mktemp("every") / "c"
    assert main(COMMAND + ["--duration", "2", "-o", str(d)]) == 0
    c = load_case(d)
    assert (c.wind.kind, c.wind.ti_percent, c.waves.kind, c.waves.hs, c.waves.tp) == \
        ("turbulent", 14.0, "jonswap", 6.0, 10.0)
    return d


def _the_box(case_dir):
    files = sorted((case_dir / "wind").glob("turb_kaimal_seed1_*.bts"))
    assert len(files) == 1, files          # generated once, next to the case, and reused by every model
    return read_bts(files[0])


def test_engineering_model_runs_the_case_in_its_box_and_sea(case_dir):
    assert main(["run", str(case_dir), "--model", "engineering", "--no-progress", "-o",
                 str(case_dir / "eng")]) == 0
    r = read_run(case_dir / "eng" / "run.h5")
    t = np.asarray(r.time)
    assert t[-1] == pytest.approx(2.0 - 0.01)
    box = _the_box(case_dir)
    # a TI 14 % box at 11.4 m/s, and it is what the monitor wind follows (not the steady power law)
    hub = box.hub_series()[:, 0]
    assert hub.std() / hub.mean() == pytest.approx(0.14, rel=0.25)
    assert np.ptp(r["inflow_u_mps"]) > 0.5
    # the JONSWAP sea of the case at the platform's (moving) centreline
    c = load_case(case_dir)
    waves = c.waves.build()
    eta = waves.elevation(np.asarray(r["platform_surge_m"]), np.asarray(r["platform_sway_m"]), t)
    # the run takes the sea from its kinematics grid (the default for JONSWAP): within the grid's stated bound
    from fowt.hydro._kernel import grid_error_bound

    bound = grid_error_bound(waves)[0] if c.waves.kinematics == "grid" else 1e-9
    assert bound < 0.01 * c.waves.hs
    np.testing.assert_allclose(r["wave_elevation_m"], eta, rtol=0, atol=bound)


def test_builtin_les_runs_the_case_in_its_box(case_dir, tmp_path):
    """A short coarse LES run (R / 3 from an les.yaml beside the case): the inlet plane carries the case's box
    (conditioned for the grid), the rotor turns in it and the run writes its outputs."""
    d = tmp_path / "les"
    shutil.copytree(case_dir, d, ignore=shutil.ignore_patterns("eng"))
    (d / "les.yaml").write_text("cells_per_radius: 3\n")
    assert main(["run", str(d), "--model", "les", "--duration", "0.3", "--no-progress"]) == 0
    r = read_run(d / "run.h5")
    assert np.asarray(r.time)[-1] == pytest.approx(0.3 - 0.01)
    assert np.isfinite(r["rotor_thrust_N"]).all() and 1e5 < np.mean(r["rotor_thrust_N"]) < 2e6
    assert len(list((d / "wind").glob("*.bts"))) == 1          # the copied box was reused, not regenerated


def _foam_case(case_dir, out):
    (case_dir / "foam.yaml").write_text(
        "actuator: false\ndomain_box: [[-60.0, -80.0, -40.0], [60.0, 80.0, 170.0]]\ncell_size: 20.0\n"
        "rotor_refinement: 0\nsurface_refinement: 0\n")
    try:
        assert main(["foam", str(case_dir), "--variant", "vof", "--dt", "0.05", "--steps", "2", "-o", str(out)]) == 0
    finally:
        (case_dir / "foam.yaml").unlink()
    return out


def test_fowt_foam_writes_the_box_inlet_and_the_irregular_sea(case_dir, tmp_path):
    from foamlib import FoamFile

    root = _foam_case(case_dir, tmp_path / "foam")
    u = (root / "0.orig" / "U").read_text()
    assert "timeVaryingMappedFixedValue" in u
    base = root / "constant" / "boundaryData" / "inletAir"
    pts = np.asarray(FoamFile(base / "points")[None])
    box = _the_box(case_dir)
    vals = np.asarray(FoamFile(base / "0.25" / "U")[None])
    inside = (np.abs(pts[:, 1]) <= box.y[-1]) & (pts[:, 2] >= box.z[0]) & (pts[:, 2] <= box.z[-1])
    assert inside.sum() > 20
    np.testing.assert_allclose(vals[inside], box.velocity(pts[inside], 0.25), atol=1e-9)
    waves = (root / "constant" / "waveProperties").read_text()
    assert "irregularMultiDirectional" in waves
    sea = load_case(case_dir).waves
    assert sea.kind == "jonswap"


@pytest.mark.openfoam
def test_interfoam_runs_the_case_with_the_box_inlet_and_the_irregular_sea(case_dir, tmp_path):
    if shutil.which("interFoam") is None:
        pytest.skip("OpenFOAM (interFoam) is not installed")
    from foamlib import FoamFieldFile

    from fowt.coupling.openfoam import openfoam_env, run_mesh

    root = _foam_case(case_dir, tmp_path / "foam")
    assert run_mesh(root) == "Mesh OK"
    r = subprocess.run(["interFoam"], cwd=root, env=openfoam_env(), capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout[-3000:]
    assert "irregularMultiDirectional" in r.stdout and "End" in r.stdout
    last = max((p for p in root.iterdir() if p.name.replace(".", "").isdigit() and float(p.name) > 0),
               key=lambda p: float(p.name))
    u = np.asarray(FoamFieldFile(last / "U").boundary_field["inletAir"]["value"])
    assert np.ptp(u[:, 1]) > 0.5                     # the box's turbulence is on the air inlet
